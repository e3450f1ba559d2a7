"""AnimatedDrawings char_cfg.yaml, libigl TGF and DMAT."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from creator_nb.errors import RigError
from creator_nb.io.rig_files import read_char_cfg, read_dmat, read_tgf, write_dmat, write_tgf
from creator_nb.model.skeleton import Skeleton


def write_cfg(tmp_path, joints, **top):
    p = tmp_path / "char_cfg.yaml"
    p.write_text(yaml.safe_dump({"width": 100, "height": 80, **top, "skeleton": joints}))
    return p


def test_char_cfg_merges_joints_on_their_parent(tmp_path):
    p = write_cfg(tmp_path, [
        {"name": "root", "parent": None, "loc": [50, 40]},
        {"name": "hip", "parent": "root", "loc": [50, 40]},
        {"name": "torso", "parent": "hip", "loc": [50, 20]},
        {"name": "left_hip", "parent": "root", "loc": [60, 45]},
    ])
    s, extra = read_char_cfg(p)
    assert s.names == ["root", "torso", "left_hip"]
    assert s.P.tolist() == [-1, 0, 0]
    np.testing.assert_array_equal(s.J[1], [50, 20, 0])
    assert extra["aliases"] == {"hip": "root"} and extra["width"] == 100


@pytest.mark.parametrize("joints, words", [
    ([{"name": "a", "parent": None, "loc": [1, 2]}, {"name": "b", "parent": "zz", "loc": [3, 4]}], "not a joint"),
    ([{"name": "a", "parent": None, "loc": [1]}], "expected"),
    ([{"name": "a", "parent": None, "loc": [1, 2]}, {"name": "a", "parent": "a", "loc": [3, 4]}], "two joints"),
    ([{"name": "a", "parent": None, "loc": [1, 2]}, {"name": "b", "parent": None, "loc": [3, 4]}], "2 roots"),
])
def test_char_cfg_bad(tmp_path, joints, words):
    with pytest.raises(RigError, match=words):
        read_char_cfg(write_cfg(tmp_path, joints))


def test_char_cfg_missing_and_not_yaml(tmp_path):
    with pytest.raises(RigError, match="(?i)cannot read"):
        read_char_cfg(tmp_path / "nope.yaml")
    (tmp_path / "x.yaml").write_text("width: [1, 2\n")
    with pytest.raises(RigError, match="YAML"):
        read_char_cfg(tmp_path / "x.yaml")
    (tmp_path / "y.yaml").write_text("width: 3\n")
    with pytest.raises(RigError, match="skeleton"):
        read_char_cfg(tmp_path / "y.yaml")


def test_shared_biped_and_quadruped(shared_data):
    s1, e1 = read_char_cfg(shared_data / "drawings" / "char1" / "char_cfg.yaml")
    assert s1.k == 15 and e1["aliases"] == {"hip": "root"}
    assert {"left_elbow", "right_knee", "neck"} <= set(s1.names)
    assert e1["mask"].name == "mask.png"
    # the biped's spine goes up the picture (y down): neck above the root
    assert s1.J[s1.index("neck"), 1] < s1.J[s1.index("root"), 1]
    s6, e6 = read_char_cfg(shared_data / "drawings" / "char6" / "char_cfg.yaml")
    assert s6.k == 15 and "left_foot_f" in s6.names
    spine = s6.J[s6.index("torso")] - s6.J[s6.index("root")]
    assert abs(spine[0]) > abs(spine[1])  # the pig's spine is horizontal
    assert (s6.J[:, 0] <= e6["width"]).all() and (s6.J[:, 1] <= e6["height"]).all()


def test_tgf_roundtrip(tmp_path):
    J = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [2, 0, 0.5]])
    s = Skeleton(J, np.array([-1, 0, 1, 0]))
    write_tgf(tmp_path / "s.tgf", s)
    s2, BE = read_tgf(tmp_path / "s.tgf", return_edges=True)
    np.testing.assert_array_equal(s2.J, J)
    assert s2.P.tolist() == s.P.tolist() and BE.tolist() == s.bones().tolist()


def test_tgf_bad(tmp_path):
    (tmp_path / "a.tgf").write_text("1 0 0 0\n2 1 0 0\n#\n1 3\n#\n")
    with pytest.raises(RigError, match="only 2 joints"):
        read_tgf(tmp_path / "a.tgf")
    (tmp_path / "b.tgf").write_text("1 0 0 0\n2 1 0 0\n3 2 0 0\n#\n1 3\n2 3\n#\n")
    with pytest.raises(RigError, match="two parents"):
        read_tgf(tmp_path / "b.tgf")
    (tmp_path / "c.tgf").write_text("hello\n")
    with pytest.raises(RigError, match="TGF"):
        read_tgf(tmp_path / "c.tgf")


def test_shared_arm_tgf(shared_data):
    s, BE = read_tgf(shared_data / "meshes" / "arm.tgf", return_edges=True)
    assert s.k == 5 and s.P.tolist() == [-1, 0, 1, 2, 3] and len(BE) == 4
    np.testing.assert_allclose(s.J[0], [-0.72962893, 0.011729617, -0.1327604])


@pytest.mark.parametrize("binary", [False, True])
def test_dmat_roundtrip(tmp_path, binary):
    M = np.random.default_rng(0).random((7, 3))
    write_dmat(tmp_path / "m.dmat", M, binary=binary)
    np.testing.assert_array_equal(read_dmat(tmp_path / "m.dmat"), M)


def test_dmat_bad(tmp_path):
    (tmp_path / "m.dmat").write_text("2 3\n1 2 3\n")
    with pytest.raises(RigError, match="holds 3 values"):
        read_dmat(tmp_path / "m.dmat")
    (tmp_path / "n.dmat").write_text("x y\n")
    with pytest.raises(RigError, match="DMAT"):
        read_dmat(tmp_path / "n.dmat")


def test_shared_dmat(shared_data):
    A = read_dmat(shared_data / "meshes" / "armadillo-weights.dmat")  # binary
    assert A.shape == (43243, 5)
    W = read_dmat(shared_data / "meshes" / "arm-weights.dmat")  # ascii
    assert W.shape == (8311, 4)
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-6)
