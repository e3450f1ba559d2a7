"""BVH files a hostile or careless user gives: deep nesting, other encodings, binary data."""
import codecs
import sys

import numpy as np
import pytest

from creator_nb.errors import MotionFileError
from creator_nb.io.bvh import MAX_JOINTS, parse_bvh, read_bvh, write_bvh


def chain_bvh(depth: int, frames: int = 2) -> str:
    """A chain ``depth`` joints deep, each nested in the one before (no End Site)."""
    head = ["HIERARCHY"]
    for i in range(depth):
        kw = "ROOT" if i == 0 else "JOINT"
        chans = "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation" if i == 0 \
            else "CHANNELS 3 Zrotation Yrotation Xrotation"
        head += [f"{kw} j{i}", "{", "OFFSET 0 1 0", chans]
    head += ["}"] * depth
    n = 6 + 3 * (depth - 1)
    rows = [" ".join(["0"] * n)] + [" ".join(["1"] * n)] * (frames - 1)
    return "\n".join(head + ["MOTION", f"Frames: {frames}", "Frame Time: 0.04"] + rows) + "\n"


@pytest.mark.parametrize("depth", [1, 50, sys.getrecursionlimit() + 500])
def test_a_hierarchy_nested_deeper_than_the_recursion_limit_reads_and_writes(depth, tmp_path):
    m = parse_bvh(chain_bvh(depth))
    assert m.n_joints == depth
    assert list(m.parents) == [-1] + list(range(depth - 1))
    back = read_bvh(write_bvh(m, tmp_path / "chain.bvh"))
    assert back.names == m.names and list(back.parents) == list(m.parents)
    np.testing.assert_allclose(back.rotations, m.rotations, atol=1e-6)


def test_more_joints_than_any_skeleton_is_refused_by_name():
    with pytest.raises(MotionFileError, match=f"more than {MAX_JOINTS} joints"):
        parse_bvh(chain_bvh(MAX_JOINTS + 1, frames=1))


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16", "utf-16-le", "utf-16-be", "utf-32", "latin-1"])
def test_text_in_other_encodings_reads_as_the_same_motion(encoding, tmp_path):
    text = chain_bvh(4).replace("j2", "jé2")
    path = tmp_path / "m.bvh"
    path.write_bytes(text.encode(encoding))
    m = read_bvh(path)
    assert m.names == ["j0", "j1", "jé2", "j3"]


def test_binary_data_is_refused_as_not_text(tmp_path):
    rng = np.random.default_rng(0)
    path = tmp_path / "garbage.bvh"
    path.write_bytes(rng.integers(0, 256, 5000, dtype=np.uint8).tobytes())
    with pytest.raises(MotionFileError, match="not a text file") as info:
        read_bvh(path)
    assert "\ufffd" not in str(info.value)


def test_a_broken_utf16_file_says_its_encoding(tmp_path):
    path = tmp_path / "half.bvh"
    path.write_bytes(codecs.BOM_UTF16_LE + "HIERARCHY\nROOT a".encode("utf-16-le") + b"\x00\xd8")
    with pytest.raises(MotionFileError, match="UTF-16-LE"):
        read_bvh(path)
