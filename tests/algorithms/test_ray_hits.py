"""Ray hits of spheres, capped cylinders and rectangles: hit points lie on the shapes, misses pass clear."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from creator_nb.algorithms.pick.ray_hits import ray_capped_cylinder_hits, ray_rectangle_hits, ray_sphere_hits

coord = st.floats(-3.0, 3.0, allow_nan=False)
vec = st.tuples(coord, coord, coord)
radius = st.floats(0.05, 1.5)


def _unit(d):
    d = np.asarray(d, float)
    return d / np.linalg.norm(d)


def _sampled_first_hit(o, d, inside, t_max=20.0, n=40001):
    """The first ray parameter where ``inside`` holds, by dense sampling (inf: never)."""
    t = np.linspace(0.0, t_max, n)
    P = o + t[:, None] * d
    ok = inside(P)
    return t[np.argmax(ok)] if ok.any() else np.inf


@settings(max_examples=60, deadline=None)
@given(o=vec, d=vec, c=vec, r=radius)
def test_sphere_hit_agrees_with_sampling(o, d, c, r):
    if np.linalg.norm(d) < 1e-3:
        return
    o, d, c = np.asarray(o), _unit(d), np.asarray(c)
    t = ray_sphere_hits(o, d, [c], r)[0]
    ref = _sampled_first_hit(o, d, lambda P: np.linalg.norm(P - c, axis=1) <= r)
    if np.isfinite(t):
        assert abs(np.linalg.norm(o + t * d - c) - r) < 1e-9 or t == 0.0
        assert ref <= t + 1e-3
    # a ray grazing the sphere may be a hit for one and a miss for the other only within the sampling step
    w = c - o
    closest = np.linalg.norm(w - (w @ d) * d)      # the ray line's closest approach to the centre
    if np.isfinite(ref) and not np.isfinite(t):
        assert closest > r - 1e-9                  # only a ray that touches the sphere (rounding decides)
    elif np.isfinite(ref):
        assert abs(t - ref) < 2e-3
    elif np.isfinite(t):
        assert closest > r - 1e-3


@settings(max_examples=60, deadline=None)
@given(o=vec, d=vec, a=vec, b=vec, r=radius)
def test_capped_cylinder_hit_agrees_with_sampling(o, d, a, b, r):
    a, b = np.asarray(a), np.asarray(b)
    if np.linalg.norm(d) < 1e-3 or np.linalg.norm(b - a) < 0.05:
        return
    o, d = np.asarray(o), _unit(d)
    u = (b - a) / np.linalg.norm(b - a)
    length = np.linalg.norm(b - a)

    def inside(P):
        s = (P - a) @ u
        q = np.linalg.norm((P - a) - s[:, None] * u, axis=1)
        return (s >= 0) & (s <= length) & (q <= r)

    t = ray_capped_cylinder_hits(o, d, [a], [b], r)[0]
    ref = _sampled_first_hit(o, d, inside)
    if np.isfinite(ref):
        assert np.isfinite(t) and abs(t - ref) < 2e-3
    if np.isfinite(t) and t > 0:
        P = o + t * d
        s = (P - a) @ u
        q = np.linalg.norm((P - a) - s * u)
        on_side = abs(q - r) < 1e-7 and -1e-7 <= s <= length + 1e-7
        on_cap = (abs(s) < 1e-7 or abs(s - length) < 1e-7) and q <= r + 1e-7
        assert on_side or on_cap


@settings(max_examples=60, deadline=None)
@given(o=vec, d=vec, c=vec, hu=st.floats(0.05, 1.0), hv=st.floats(0.05, 1.0), turn=st.floats(0, np.pi))
def test_rectangle_hit_lies_inside_it(o, d, c, hu, hv, turn):
    if np.linalg.norm(d) < 1e-3:
        return
    o, d, c = np.asarray(o), _unit(d), np.asarray(c)
    U = hu * np.array([np.cos(turn), np.sin(turn), 0.0])
    V = hv * np.array([-np.sin(turn) * 0.6, np.cos(turn) * 0.6, 0.8])
    V = V - (V @ U) / (U @ U) * U
    t = ray_rectangle_hits(o, d, [c], [U], [V])[0]
    n = np.cross(U, V)
    if np.isfinite(t):
        P = o + t * d - c
        assert abs(P @ n) < 1e-7 * np.linalg.norm(n) + 1e-9
        assert abs(P @ U) / (U @ U) <= 1 + 1e-9 and abs(P @ V) / (V @ V) <= 1 + 1e-9
    else:
        den = d @ n
        if abs(den) > 1e-6:
            tt = ((c - o) @ n) / den
            P = o + tt * d - c
            assert tt < 0 or abs(P @ U) / (U @ U) > 1 - 1e-9 or abs(P @ V) / (V @ V) > 1 - 1e-9


def test_nearest_of_several_and_inside():
    o, d = np.zeros(3), np.array([0.0, 0.0, -1.0])
    t = ray_sphere_hits(o, d, [[0, 0, -5], [0, 0, -2], [3, 0, -2], [0, 0, 0]], [1.0, 0.5, 0.5, 0.1])
    np.testing.assert_allclose(t[:2], [4.0, 1.5])
    assert np.isinf(t[2]) and t[3] == 0.0        # missed; origin inside
    assert np.isinf(ray_sphere_hits(o, d, [[0, 0, 5]], 1.0)[0])   # behind the ray
    # a cylinder seen end on is hit on its cap, one seen side on on its side
    t = ray_capped_cylinder_hits(o, d, [[0, 0, -3], [-1, 0, -4]], [[0, 0, -6], [1, 0, -4]], 0.25)
    np.testing.assert_allclose(t, [3.0, 3.75])
    with pytest.raises(ValueError):
        ray_sphere_hits(o, (0, 0, 0), [[0, 0, -1]], 1.0)
