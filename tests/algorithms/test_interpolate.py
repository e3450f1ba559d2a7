import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation, Slerp

from creator_nb.algorithms.motion.interpolate import (
    catmull_rom,
    lerp,
    normalize_quaternions,
    sample_keys,
    slerp,
)
from creator_nb.errors import AnimationError, CreatorError

quats = arrays(np.float64, (4,), elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1)


def same_rotation(a, b, atol=1e-9):
    return np.allclose(np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1)), 1.0, atol=atol)


@settings(max_examples=200, deadline=None)
@given(quats, quats, st.floats(0, 1))
def test_slerp_endpoints_unit_and_short_path(a, b, t):
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    assert np.allclose(slerp(a, b, 0.0), a)
    assert same_rotation(slerp(a, b, 1.0), b)
    q = slerp(a, b, t)
    assert np.isclose(np.linalg.norm(q), 1.0)
    # the angle covered is t times the (short) angle between the endpoints
    full = (Rotation.from_quat(a).inv() * Rotation.from_quat(b)).magnitude()
    part = (Rotation.from_quat(a).inv() * Rotation.from_quat(q)).magnitude()
    assert full <= np.pi + 1e-9
    assert np.isclose(part, t * full, atol=1e-6)


def test_slerp_matches_scipy():
    rng = np.random.default_rng(0)
    R = Rotation.random(2, random_state=1)
    ts = rng.uniform(0, 1, 50)
    ref = Slerp([0, 1], R)(ts).as_quat()
    ours = slerp(R[0].as_quat(), R[1].as_quat(), ts)
    assert same_rotation(ours, ref, atol=1e-9)


def test_slerp_takes_short_way_for_opposite_hemisphere():
    a = Rotation.from_euler("y", 10, degrees=True).as_quat()
    b = -Rotation.from_euler("y", 30, degrees=True).as_quat()   # same rotation, far hemisphere
    mid = slerp(a, b, 0.5)
    assert np.isclose(Rotation.from_quat(mid).as_euler("xyz", degrees=True)[1], 20.0)


def test_slerp_nearly_equal_is_finite():
    a = np.array([0, 0, 0, 1.0])
    b = normalize_quaternions([1e-9, 0, 0, 1.0])
    q = slerp(a, b, np.linspace(0, 1, 5))
    assert np.all(np.isfinite(q)) and np.allclose(np.linalg.norm(q, axis=1), 1)


def test_lerp_and_catmull_rom_pass_through_keys():
    p = np.array([[0, 0.0], [1, 2], [3, 1], [4, 4]])
    assert np.allclose(lerp(p[0], p[1], 0.25), [0.25, 0.5])
    assert np.allclose(catmull_rom(*p, 0.0), p[1])
    assert np.allclose(catmull_rom(*p, 1.0), p[2])
    # a line stays a line at uniform speed
    line = np.array([[0.0], [1], [2], [3]])
    assert np.allclose(catmull_rom(*line, 0.3), [1.3])


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 8), st.sampled_from(["linear", "catmull_rom", "step"]), st.integers(0, 10_000))
def test_sample_keys_hits_keys_and_holds_ends(m, kind, seed):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.1, 1.0, m))
    values = rng.normal(size=(m, 2, 3))
    assert np.allclose(sample_keys(times, values, times, kind), values)
    assert np.allclose(sample_keys(times, values, times[0] - 5, kind), values[0])
    assert np.allclose(sample_keys(times, values, times[-1] + 5, kind), values[-1])
    out = sample_keys(times, values, np.linspace(times[0], times[-1], 17), kind)
    assert out.shape == (17, 2, 3)


def test_sample_keys_slerp_per_joint_and_cr_unit():
    R = Rotation.random(3 * 4, random_state=3).as_quat().reshape(3, 4, 4)
    times = np.array([0.0, 0.5, 2.0])
    for kind in ("slerp", "catmull_rom"):
        out = sample_keys(times, R, np.linspace(-1, 3, 41), kind)
        assert out.shape == (41, 4, 4)
        assert np.allclose(np.linalg.norm(out, axis=-1), 1.0)
        assert same_rotation(sample_keys(times, R, 0.5, kind), R[1])
    # slerp per joint equals scipy's Slerp per joint
    ts = np.linspace(0, 2, 9)
    for j in range(4):
        ref = Slerp(times, Rotation.from_quat(R[:, j]))(ts).as_quat()
        assert same_rotation(sample_keys(times, R, ts, "slerp")[:, j], ref)


def test_sample_keys_scalar_values_and_one_key():
    assert np.isclose(sample_keys([0, 1], [0.0, 10.0], 0.3), 3.0)
    assert np.allclose(sample_keys([1.0], [[1, 2, 3]], [0, 5]), [[1, 2, 3], [1, 2, 3]])


@pytest.mark.parametrize("times,values,msg", [
    ([], np.zeros((0, 3)), "no keys"),
    ([0, 0], np.zeros((2, 3)), "increase"),
    ([0, 1], np.zeros((3, 3)), "key values"),
    ([0, np.nan], np.zeros((2, 3)), "finite"),
])
def test_sample_keys_bad_input(times, values, msg):
    with pytest.raises(AnimationError, match=msg) as e:
        sample_keys(times, values, 0.5)
    assert isinstance(e.value, CreatorError)


def test_bad_kind_and_zero_quaternion():
    with pytest.raises(AnimationError, match="unknown interpolation"):
        sample_keys([0, 1], np.zeros((2, 3)), 0.5, kind="cubic")
    with pytest.raises(AnimationError, match="zero"):
        sample_keys([0, 1], np.zeros((2, 4)), 0.5, kind="slerp")


def test_slerp_refuses_nan_and_zero_quaternions():
    import pytest as _pytest

    from creator_nb.algorithms.motion.interpolate import slerp
    from creator_nb.errors import AnimationError
    with _pytest.raises(AnimationError, match="q1"):
        slerp([0, 0, 0, 1], [np.nan, 0, 0, 1], 0.5)
    with _pytest.raises(AnimationError, match="q0"):
        slerp([0, 0, 0, 0], [0, 0, 0, 1], 0.5)
