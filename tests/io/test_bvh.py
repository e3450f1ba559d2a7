import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import creator_nb
from creator_nb.model.motion import Motion
from creator_nb.errors import CreatorError, MotionFileError
from creator_nb.io.bvh import parse_bvh, read_bvh, write_bvh

SMALL = """HIERARCHY
ROOT hip
{{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition {root}
  JOINT spine
  {{
    OFFSET 0 1 0
    CHANNELS 3 {spine}
    JOINT head
    {{
      OFFSET 0 1 0
      CHANNELS 3 {spine}
      End Site
      {{
        OFFSET 0 0.5 0
      }}
    }}
  }}
  JOINT leg
  {{
    OFFSET 0.5 0 0
    CHANNELS 3 {spine}
    End Site
    {{
      OFFSET 0 -1 0
    }}
  }}
}}
MOTION
Frames: {n}
Frame Time: 0.04
{frames}
"""


def small_bvh(order_root="Zrotation Yrotation Xrotation", order="Zrotation Yrotation Xrotation",
              frames=None):
    if frames is None:
        frames = ["1 2 3 0 0 0 0 0 0 0 0 0 0 0 0", "1 2 3 90 0 0 0 0 0 0 0 0 0 0 0"]
    return SMALL.format(root=order_root, spine=order, n=len(frames), frames="\n".join(frames))


def test_jumping_jacks_counts(shared_data):
    path = shared_data / "bvh" / "jumping_jacks.bvh"
    m = creator_nb.read_bvh(path)
    text = path.read_text()
    n_joints = len(re.findall(r"^\s*(ROOT|JOINT)\s", text, re.M))
    n_frames = int(re.search(r"Frames:\s*(\d+)", text).group(1))
    assert m.n_joints == n_joints == len(m.names)
    assert "End Site" not in " ".join(m.names) and "Site" not in m.names
    assert m.n_frames == n_frames
    assert np.isclose(m.frame_time, float(re.search(r"Frame Time:\s*([\d.]+)", text).group(1)))
    X = m.world_positions()
    assert X.shape == (n_frames, n_joints, 3)
    # frame 0's root sits at the root's position channels
    assert np.allclose(X[:, 0], m.root_translation + m.offsets[0])
    # bone lengths are the offsets' lengths in every frame (rigid hierarchy)
    for j, p in enumerate(m.parents):
        if p >= 0:
            L = np.linalg.norm(X[:, j] - X[:, p], axis=1)
            assert np.allclose(L, np.linalg.norm(m.offsets[j]))
    # the figure is upright in y: head above the feet
    assert np.all(X[:, m.index("Head"), 1] > X[:, m.index("LeftToe"), 1])


def test_rotation_semantics_zyx_intrinsic():
    m = parse_bvh(small_bvh())
    assert m.names == ["hip", "spine", "head", "leg"]
    assert list(m.parents) == [-1, 0, 1, 0]
    X = m.world_positions()
    assert np.allclose(X[0], [[1, 2, 3], [1, 3, 3], [1, 4, 3], [1.5, 2, 3]])
    # a 90 degree Z rotation of the root turns +y into -x
    assert np.allclose(X[1, 1], [1 - 1, 2, 3])
    assert np.allclose(X[1, 3], [1, 2.5, 3])


@pytest.mark.parametrize("order", ["XYZ", "YXZ", "ZXY", "XZY"])
def test_any_channel_order_gives_the_same_motion(tmp_path, order):
    rng = np.random.default_rng(1)
    base = parse_bvh(small_bvh())
    n = 6
    rots = Rotation.random(n * 4, random_state=2).as_quat().reshape(n, 4, 4)
    ref = Motion(base.names, base.parents, base.offsets, 0.04, rots,
                                   rng.normal(size=(n, 3)), end_sites=base.end_sites)
    p = write_bvh(ref, tmp_path / f"m_{order}.bvh", order=order)
    assert f"{order[0]}rotation {order[1]}rotation {order[2]}rotation" in p.read_text()
    back = read_bvh(p)
    assert np.allclose(back.world_positions(), ref.world_positions(), atol=1e-5)


def test_mixed_orders_per_joint():
    rows = ["0 0 0 10 20 30 40 50 60 0 0 0 0 0 0"]
    a = parse_bvh(small_bvh("Zrotation Yrotation Xrotation", "Xrotation Yrotation Zrotation", rows))
    # root: Z=10, Y=20, X=30 ; spine: X=40, Y=50, Z=60
    assert np.allclose(Rotation.from_quat(a.rotations[0, 0]).as_matrix(),
                       Rotation.from_euler("ZYX", [10, 20, 30], degrees=True).as_matrix())
    assert np.allclose(Rotation.from_quat(a.rotations[0, 1]).as_matrix(),
                       Rotation.from_euler("XYZ", [40, 50, 60], degrees=True).as_matrix())


@pytest.mark.parametrize("mutate,line,msg", [
    (lambda s: s.replace("OFFSET 0 1 0\n    CHANNELS", "OFFSET 0 1 0\n    WIGGLE 3\n    CHANNELS", 1),
     9, "unknown keyword 'WIGGLE'"),
    (lambda s: s.replace("CHANNELS 3 Zrotation Yrotation Xrotation", "CHANNELS 4 Zrotation Yrotation Xrotation", 1),
     9, "declares CHANNELS 4 but lists 3"),
    (lambda s: s.replace("Frames: 2", "Frames: 0"), 31, "0 frames"),
    (lambda s: s.replace("90 0 0", "nan 0 0"), 34, "not a finite number"),
    (lambda s: s.replace("1 2 3 90 0 0 0 0 0 0 0 0 0 0 0", "1 2 3 90 0 0 0 0 0 0 0 0 0"), 34, "has 13 values"),
    (lambda s: s.replace("Frames: 2", "Frames: 3"), 34, "3 frame lines|2 frame lines"),
    (lambda s: s.replace("JOINT leg", "JOINT spine"), 20, "used twice"),
    (lambda s: s.replace("OFFSET 0.5 0 0", "OFFSET 0.5 zero 0"), 22, "not a number"),
])
def test_bad_files_name_the_line(mutate, line, msg):
    text = mutate(small_bvh())
    with pytest.raises(MotionFileError, match=msg) as e:
        parse_bvh(text, source="bad.bvh")
    assert f"line {line}:" in str(e.value)
    assert isinstance(e.value, CreatorError) and e.value.hint


def test_truncated_and_missing_files(tmp_path):
    with pytest.raises(MotionFileError, match="ends where"):
        parse_bvh(small_bvh().split("MOTION")[0][:120])
    with pytest.raises(MotionFileError, match="(?i)cannot read"):
        read_bvh(tmp_path / "nope.bvh")
    with pytest.raises(MotionFileError, match="empty"):
        parse_bvh("")


def test_write_bvh_unwritable_leaves_nothing(tmp_path):
    m = parse_bvh(small_bvh())
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    with pytest.raises(MotionFileError, match="(?i)(could not|cannot) write"):
        write_bvh(m, blocker / "x.bvh")        # a file where a folder should be: unwritable even as root
    assert blocker.read_text() == "not a folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
    target = tmp_path / "keep.bvh"
    target.write_text("old")
    with pytest.raises(CreatorError):
        write_bvh(m, target, order="XXY")
    assert target.read_text() == "old"


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 9), st.integers(1, 6), st.sampled_from(["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]),
       st.integers(0, 10_000))
def test_any_hierarchy_and_order_round_trips(tmp_path_factory, k, n, order, seed):
    rng = np.random.default_rng(seed)
    parents = [-1] + [int(rng.integers(0, j)) for j in range(1, k)]     # parents before children
    offsets = rng.normal(size=(k, 3))
    rots = Rotation.random(n * k, random_state=seed).as_quat().reshape(n, k, 4)
    m = Motion([f"j{i}" for i in range(k)], parents, offsets, 1 / 30, rots, rng.normal(size=(n, 3)))
    back = read_bvh(write_bvh(m, tmp_path_factory.mktemp("bvh") / "m.bvh", order=order, precision=9))
    # a BVH file nests joints depth-first: the same joints, maybe in another order
    assert sorted(back.names) == sorted(m.names) and back.n_frames == n
    idx = [back.index(name) for name in m.names]
    assert [back.names[back.parents[i]] if back.parents[i] >= 0 else None for i in idx] == \
        [m.names[p] if p >= 0 else None for p in parents]
    assert np.allclose(back.world_positions()[:, idx], m.world_positions(), atol=1e-6)
