"""Rig files a hostile or careless user gives: aliases, binary data, non-finite and absurd values."""
import time

import numpy as np
import pytest

from creator_nb.errors import RigError
from creator_nb.io.rig_files import read_char_cfg, read_dmat, read_tgf, write_dmat

CFG = """width: 100
height: 100
skeleton:
- {name: root, parent: null, loc: [50, 50]}
- {name: hip, parent: root, loc: [50, 50]}
- {name: torso, parent: hip, loc: [50, 30]}
- {name: head, parent: torso, loc: [X, Y]}
"""


def cfg(tmp_path, x="50", y="10", text=CFG):
    p = tmp_path / "char_cfg.yaml"
    p.write_text(text.replace("X", x).replace("Y", y))
    return p


def test_a_plain_char_cfg_reads(tmp_path):
    sk, extra = read_char_cfg(cfg(tmp_path))
    assert sk.names == ["root", "torso", "head"] and extra["aliases"] == {"hip": "root"}


def test_a_chain_of_aliases_is_refused_before_anything_expands(tmp_path):
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, 12):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    text = "\n".join(lines) + "\nwidth: 100\nheight: 100\nskeleton:\n- {name: root, parent: null, loc: *a11}\n"
    t0 = time.perf_counter()
    with pytest.raises(RigError, match="alias"):
        read_char_cfg(cfg(tmp_path, text=text))
    assert time.perf_counter() - t0 < 5


@pytest.mark.parametrize("x, y", [("1e9", "10"), ("50", "-1e9"), ("1e300", "1e300")])
def test_joints_far_outside_the_picture_are_named(tmp_path, x, y):
    with pytest.raises(RigError, match="'head'.*far outside"):
        read_char_cfg(cfg(tmp_path, x, y))


@pytest.mark.parametrize("x, y", [(".nan", "10"), (".inf", "3"), ("[1, 2]", "3"), ("true", "3"), ("'a'", "1")])
def test_a_loc_that_is_not_two_finite_numbers_is_named(tmp_path, x, y):
    with pytest.raises(RigError, match="'head'.*expected \\[x, y\\]"):
        read_char_cfg(cfg(tmp_path, x, y))


def test_a_joint_a_little_outside_the_picture_is_kept(tmp_path):
    sk, _ = read_char_cfg(cfg(tmp_path, "50", "-20"))
    assert sk.J[-1, 1] == -20


def test_binary_garbage_as_tgf_is_not_text(tmp_path):
    p = tmp_path / "s.tgf"
    p.write_bytes(np.random.default_rng(1).integers(0, 256, 4000, dtype=np.uint8).tobytes())
    with pytest.raises(RigError, match="not a text file"):
        read_tgf(p)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_tgf_joints_are_named(tmp_path, value):
    p = tmp_path / "s.tgf"
    p.write_text(f"1 0 0 0\n2 0 1 {value}\n#\n1 2\n#\n")
    with pytest.raises(RigError, match="Joint 2 .* not a finite point"):
        read_tgf(p)


@pytest.mark.parametrize("header", ["-3 2", "3 -2", "-1 -1"])
def test_negative_dmat_sizes_are_named(tmp_path, header):
    p = tmp_path / "m.dmat"
    p.write_text(header + "\n" + "\n".join(["1.0"] * 6) + "\n")
    with pytest.raises(RigError, match="cannot be negative"):
        read_dmat(p)


def test_huge_dmat_sizes_do_not_allocate(tmp_path):
    p = tmp_path / "m.dmat"
    p.write_bytes(b"0 0\n1000000000 1000000000\n" + np.ones(4).tobytes())
    with pytest.raises(RigError, match="says 1000000000 x 1000000000 but holds 4 values"):
        read_dmat(p)


@pytest.mark.parametrize("binary", [False, True])
def test_dmat_round_trips_and_refuses_nan(tmp_path, binary):
    M = np.arange(6.0).reshape(3, 2)
    assert np.array_equal(read_dmat(write_dmat(tmp_path / "a.dmat", M, binary) or tmp_path / "a.dmat"), M)
    M[1, 1] = np.nan
    write_dmat(tmp_path / "b.dmat", M, binary)
    with pytest.raises(RigError, match="not finite"):
        read_dmat(tmp_path / "b.dmat")
