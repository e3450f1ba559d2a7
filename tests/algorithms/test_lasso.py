"""Lasso geometry: projection as three.js does it, the non-zero inside test, visibility, selection modes."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path
from scipy.ndimage import distance_transform_edt
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.pick.lasso import (
    _winding_banded,
    combine_selection,
    in_lasso,
    lasso_polygon,
    screen_project,
    unproject,
    visible_points,
)
from creator_nb.algorithms.sketch.winding import winding_number
from creator_nb.errors import SelectionError
from creator_nb.pictures.render import visible_faces
from creator_nb.pictures.view_setup import Camera


# -- a three.js r97 PerspectiveCamera, written after three's own matrices -------------------------
def _three_look_at(eye, target, up):
    """Matrix4.lookAt: the rotation whose columns are the camera's x, y, z axes."""
    z = np.asarray(eye, float) - np.asarray(target, float)
    z = z / np.linalg.norm(z)
    x = np.cross(up, z)
    x = x / np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _three_screen(X, position, quaternion, fov, zoom, width, height, near=0.01, far=100.0):
    """Vector3.project(camera) then the usual NDC -> canvas pixels, in homogeneous coordinates."""
    world = np.eye(4)                                   # Matrix4.compose(position, quaternion, 1)
    world[:3, :3] = Rotation.from_quat(quaternion).as_matrix()
    world[:3, 3] = position
    inverse = np.linalg.inv(world)                      # camera.matrixWorldInverse
    top = near * np.tan(np.radians(0.5 * fov)) / zoom   # PerspectiveCamera.updateProjectionMatrix
    h = 2 * top
    w = (width / height) * h
    left, right, bottom = -0.5 * w, 0.5 * w, top - h
    P = np.zeros((4, 4))                                # Matrix4.makePerspective
    P[0, 0] = 2 * near / (right - left)
    P[1, 1] = 2 * near / (top - bottom)
    P[0, 2] = (right + left) / (right - left)
    P[1, 2] = (top + bottom) / (top - bottom)
    P[2, 2] = -(far + near) / (far - near)
    P[2, 3] = -2 * far * near / (far - near)
    P[3, 2] = -1
    H = np.c_[X, np.ones(len(X))] @ (P @ inverse).T
    ndc = H[:, :3] / H[:, 3:]
    return np.stack([(ndc[:, 0] + 1) / 2 * width, (1 - ndc[:, 1]) / 2 * height], axis=1)


coords = st.floats(-3, 3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(eye=st.tuples(coords, coords, coords), target=st.tuples(coords, coords, coords),
       fov=st.floats(10, 90), zoom=st.floats(0.5, 3), width=st.integers(50, 900), height=st.integers(50, 900),
       seed=st.integers(0, 2**31 - 1))
def test_projection_agrees_with_three(eye, target, fov, zoom, width, height, seed):
    eye, target = np.asarray(eye), np.asarray(target)
    d = eye - target
    if np.linalg.norm(d) < 0.5 or np.linalg.norm(np.cross(d / np.linalg.norm(d), [0, 1, 0])) < 0.05:
        return                                        # no view direction, or looking straight along up
    R = _three_look_at(eye, target, np.array([0.0, 1.0, 0.0]))
    q = Rotation.from_matrix(R).as_quat()             # what pythreejs syncs back: position + quaternion
    rng = np.random.default_rng(seed)
    # points in front of the camera, in and around the view
    Xc = np.c_[rng.uniform(-1, 1, (40, 2)) * 3, -rng.uniform(0.2, 10, 40)]
    X = Xc @ R.T + eye
    cam = Camera(position=tuple(eye), target=tuple(target), fov=fov)
    xy, depth = screen_project(X, cam.view_matrix(), fov, width, height, zoom)
    np.testing.assert_allclose(xy, _three_screen(X, eye, q, fov, zoom, width, height), rtol=1e-7, atol=1e-6)
    np.testing.assert_allclose(depth, -Xc[:, 2], rtol=1e-9)
    back = unproject(xy, depth, cam.view_matrix(), fov, width, height, zoom)
    np.testing.assert_allclose(back, X, atol=1e-8)


def test_the_default_camera_sees_its_target_at_the_centre():
    cam = Camera()
    xy, depth = screen_project([cam.target], cam.view_matrix(), cam.fov, 420, 300)
    np.testing.assert_allclose(xy[0], [210, 150])
    assert depth[0] == pytest.approx(np.linalg.norm(np.subtract(cam.position, cam.target)))


# -- the outline ------------------------------------------------------------------------------------
@pytest.mark.parametrize("points, words", [
    ([], "only 0"),
    ([(5, 5)], "only 1"),
    ([(5, 5), (5.2, 5.1), (40, 40), (40.3, 40), (5, 5)], "only 2"),     # repeats and the closing point collapse
    ([(0, 0), (10, 10), (20, 20), (30, 30.2)], "is a line"),
    ([(0, 0), (10, np.nan), (20, 5)], "NaN"),
])
def test_bad_lassos_are_refused(points, words):
    with pytest.raises(SelectionError, match=words) as err:
        lasso_polygon(points)
    assert err.value.hint


def test_lasso_polygon_drops_repeats_and_the_closing_point():
    P = lasso_polygon([(0, 0), (0, 0.1), (10, 0), (10, 10), (0, 10), (0.2, 0.1)])
    np.testing.assert_allclose(P, [(0, 0), (10, 0), (10, 10), (0, 10)])


@st.composite
def star_polygons(draw):
    """Simple (non-crossing) polygons: star-shaped around a centre, random radii."""
    n = draw(st.integers(3, 30))
    angles = np.sort(np.asarray(draw(st.lists(st.floats(0, 2 * np.pi, exclude_max=True), min_size=n,
                                              max_size=n, unique=True))))
    if np.min(np.diff(np.r_[angles, angles[0] + 2 * np.pi])) < 1e-3:
        angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    radii = np.asarray(draw(st.lists(st.floats(5, 100), min_size=n, max_size=n)))
    c = np.asarray(draw(st.tuples(st.floats(100, 300), st.floats(100, 300))))
    return c + np.c_[np.cos(angles), np.sin(angles)] * radii[:, None]


@settings(max_examples=80, deadline=None)
@given(P=star_polygons(), seed=st.integers(0, 2**31 - 1))
def test_inside_agrees_with_matplotlib_on_simple_polygons(P, seed):
    Q = np.random.default_rng(seed).uniform(0, 400, (300, 2))
    path = Path(np.r_[P, P[:1]], closed=True)
    # points too close to an edge may go either way
    seg_a, seg_b = P, np.roll(P, -1, axis=0)
    ab = seg_b - seg_a
    t = np.clip(np.einsum("qkd,kd->qk", Q[:, None] - seg_a, ab) / np.einsum("kd,kd->k", ab, ab), 0, 1)
    dist = np.linalg.norm(Q[:, None] - (seg_a + t[..., None] * ab), axis=2).min(1)
    far = dist > 1e-6
    np.testing.assert_array_equal(in_lasso(Q, P)[far], path.contains_points(Q)[far])


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), k=st.integers(3, 60), grid=st.booleans())
def test_banded_winding_numbers_are_the_project_ones(seed, k, grid):
    rng = np.random.default_rng(seed)
    P = rng.uniform(0, 100, (k, 2))                   # any polygon: crossing itself, repeated turns
    if grid:                                           # integer points: on vertices and edges too
        P = np.round(P / 10) * 10
        Q = np.stack(np.meshgrid(np.arange(0, 101, 5.0), np.arange(0, 101, 5.0)), -1).reshape(-1, 2)
    else:
        Q = rng.uniform(-10, 110, (400, 2))
    np.testing.assert_array_equal(_winding_banded(Q, P), winding_number(Q, P))


def test_self_crossing_lassos_use_the_nonzero_rule():
    eight = np.array([(0, 0), (100, 100), (100, 0), (0, 100)], float)      # two lobes, opposite turns
    Q = np.array([(10, 50), (90, 50), (50, 10), (50, 90)], float)
    np.testing.assert_array_equal(in_lasso(Q, eight), [True, True, False, False])
    square = [(0, 0), (100, 0), (100, 100), (0, 100)]
    twice = np.array(square + square, float)                                 # circled twice: still inside
    assert in_lasso([(50, 50)], twice).all()


# -- visibility --------------------------------------------------------------------------------------
def _sphere(sub=3):
    m = trimesh.creation.icosphere(subdivisions=sub, radius=0.8)
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.mark.parametrize("elevation, azimuth, size", [(0, 0, (420, 420)), (35, -60, (400, 250)), (-20, 150, (300, 500))])
def test_the_near_side_of_a_sphere_is_visible_and_the_far_side_hidden(elevation, azimuth, size):
    V, F = _sphere()
    cam = Camera().orbit(elevation, azimuth)
    W, H = size
    fb = visible_faces(SimpleNamespace(V=V, F=F), width=W, height=H, camera=cam)
    seen = visible_points(V, F, cam.view_matrix(), cam.fov, fb, near=cam.near)
    to_eye = np.asarray(cam.position) - V
    facing = np.einsum("ij,ij->i", V / np.linalg.norm(V, axis=1, keepdims=True),
                       to_eye / np.linalg.norm(to_eye, axis=1, keepdims=True))
    # the test is exact to a pixel: judge vertices on the screen and away from the outline only
    xy, _ = screen_project(V, cam.view_matrix(), cam.fov, W, H)
    on = np.all((xy >= 0) & (xy < [W, H]), axis=1)
    px = np.minimum(np.floor(xy[on]).astype(int), [W - 1, H - 1])
    inner = np.zeros(len(V))
    inner[on] = distance_transform_edt(fb >= 0)[px[:, 1], px[:, 0]]
    clear = on & (inner > 2)
    assert clear.sum() > len(V) / 4
    assert seen[clear & (facing > 0)].all()
    assert not seen[clear & (facing < 0)].any()
    assert not seen[~on].any()


def test_a_plate_hides_what_is_behind_it_but_not_beside_it():
    g = np.linspace(-0.5, 0.5, 11)
    gx, gy = np.meshgrid(g, g)
    grid = np.c_[gx.ravel(), gy.ravel()]
    tris = []
    for i in range(10):
        for j in range(10):
            a = i * 11 + j
            tris += [(a, a + 1, a + 12), (a, a + 12, a + 11)]
    T = np.asarray(tris)
    front = np.c_[grid * 0.6, np.full(len(grid), 0.3)]          # small plate in front
    back = np.c_[grid * 2.0, np.full(len(grid), -0.3)]          # big plate behind
    V = np.vstack([front, back])
    F = np.vstack([T, T + len(grid)])
    # make every triangle face +z (the camera)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    F[n[:, 2] < 0] = F[n[:, 2] < 0][:, ::-1]
    cam = Camera()
    fb = visible_faces(SimpleNamespace(V=V, F=F), width=420, height=420, camera=cam)
    seen = visible_points(V, F, cam.view_matrix(), cam.fov, fb, near=cam.near)
    assert seen[:len(grid)].all()                              # the front plate
    xy, _ = screen_project(V, cam.view_matrix(), cam.fov, 420, 420)
    fxy = xy[:len(grid)]
    lo, hi = fxy.min(0), fxy.max(0)
    bxy = xy[len(grid):]
    behind = np.all((bxy > lo + 2) & (bxy < hi - 2), axis=1)
    beside = np.any((bxy < lo - 2) | (bxy > hi + 2), axis=1)
    assert behind.any() and beside.any()
    assert not seen[len(grid):][behind].any()
    assert seen[len(grid):][beside].all()
    # only the vertices asked about
    which = np.flatnonzero(behind) + len(grid)
    assert not visible_points(V, F, cam.view_matrix(), cam.fov, fb, which=which).any()


@pytest.mark.parametrize("thickness", [0.02, 0.002])
def test_the_far_side_of_a_thin_plate_is_hidden(thickness):
    m = trimesh.creation.box(extents=(1.2, 0.8, thickness))
    for _ in range(4):
        m = m.subdivide()
    V, F = np.asarray(m.vertices), np.asarray(m.faces)
    cam = Camera().orbit(10, 20)
    fb = visible_faces(SimpleNamespace(V=V, F=F), width=420, height=420, camera=cam)
    seen = visible_points(V, F, cam.view_matrix(), cam.fov, fb, near=cam.near)
    xy, _ = screen_project(V, cam.view_matrix(), cam.fov, 420, 420)
    px = np.floor(xy).astype(int)
    inner = distance_transform_edt(fb >= 0)[px[:, 1], px[:, 0]] > 2      # away from the outline
    front, back = np.isclose(V[:, 2], thickness / 2), np.isclose(V[:, 2], -thickness / 2)
    assert (inner & back).sum() > 100
    assert seen[inner & front].all() and not seen[inner & back].any()


def test_vertices_behind_the_camera_or_off_screen_are_not_seen():
    V, F = _sphere(1)
    cam = Camera()
    fb = visible_faces(SimpleNamespace(V=V, F=F), width=100, height=100, camera=cam)
    X = np.vstack([V, [[0, 0, 5.0], [50, 0, 0]]])            # behind the camera; far off to the side
    seen = visible_points(X, F, cam.view_matrix(), cam.fov, fb, near=cam.near)
    assert not seen[-2:].any()


# -- combining ----------------------------------------------------------------------------------------
ids = st.lists(st.integers(0, 50), max_size=30)


@given(current=ids, picked=ids)
def test_selection_modes(current, picked):
    cur = list(dict.fromkeys(current))
    add = combine_selection(current, picked, "add")
    assert add[:len(cur)] == cur and set(add) == set(cur) | set(picked) and len(add) == len(set(add))
    sub = combine_selection(current, picked, "subtract")
    assert sub == [i for i in cur if i not in set(picked)]
    assert combine_selection(current, picked, "replace") == sorted(set(picked))


def test_unknown_mode_is_refused():
    with pytest.raises(SelectionError, match="not a selection mode"):
        combine_selection([1], [2], "xor")
