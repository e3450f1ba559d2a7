"""ScreenView (the camera as the browser reports it) and lasso_select on meshes."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from creator_nb.errors import SelectionError
from creator_nb.model.scene import Scene
from creator_nb.pipelines.anima.selection import ScreenView, lasso_select
from creator_nb.pictures.view_setup import DEFAULT_CAMERA
from creator_nb.widgets.view.viewport import Viewport


def _bar():
    m = trimesh.creation.box(extents=(2.0, 0.4, 0.4))
    for _ in range(3):
        m = m.subdivide()
    return np.asarray(m.vertices), np.asarray(m.faces)


def _browser_orbit(vp, position, target=(0.0, 0.0, 0.0)):
    """What pythreejs sends when an orbit ends: camera position, quaternion (lookAt) and the target."""
    p, t = np.asarray(position, float), np.asarray(target, float)
    z = (p - t) / np.linalg.norm(p - t)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    q = Rotation.from_matrix(np.stack([x, np.cross(z, x), z], axis=1)).as_quat()
    vp.camera.set_state({"position": list(map(float, p)), "quaternion": list(map(float, q)), "zoom": 1.0})
    vp.controls.set_state({"target": list(map(float, t))})


def _ndc_from_quaternion(vp, X):
    """NDC through the synced quaternion, as three.js's Vector3.project does (aspect from the renderer)."""
    c = vp.camera
    R = Rotation.from_quat(c.quaternion).as_matrix()
    q = (np.asarray(X, float) - np.asarray(c.position, float)) @ R
    t = np.tan(np.radians(c.fov / 2)) / c.zoom
    aspect = vp.renderer.width / vp.renderer.height
    return np.stack([q[:, 0] / (-q[:, 2] * t * aspect), q[:, 1] / (-q[:, 2] * t)], axis=1)


def test_the_view_follows_the_browsers_camera_and_the_renderer_size():
    vp = Viewport(Scene(), width=400, height=300)
    view = ScreenView.of_viewport(vp)
    assert (view.width, view.height) == (400, 300)
    assert view.camera.position == DEFAULT_CAMERA.position and view.camera.fov == DEFAULT_CAMERA.fov
    _browser_orbit(vp, (2.0, 1.5, 2.5), target=(0.1, -0.2, 0.0))
    X = np.random.default_rng(0).uniform(-0.6, 0.6, (50, 3))
    xy, _ = ScreenView.of_viewport(vp).project(X)
    ndc = _ndc_from_quaternion(vp, X)
    np.testing.assert_allclose(xy, np.c_[(ndc[:, 0] + 1) * 200, (1 - ndc[:, 1]) * 150], atol=1e-6)
    # the camera's own aspect trait is not what three.js uses (pythreejs's renderer sets it)
    vp.camera.aspect = 3.0
    np.testing.assert_allclose(ScreenView.of_viewport(vp).project(X)[0], xy)


def test_zoom_narrows_the_view():
    vp = Viewport(Scene())
    X = np.array([[0.3, 0.2, 0.0]])
    before = ScreenView.of_viewport(vp).project(X)[0] - 210
    vp.camera.zoom = 2.0
    after = ScreenView.of_viewport(vp).project(X)[0] - 210
    np.testing.assert_allclose(after, 2 * before)


def test_a_kernel_side_reset_is_followed_although_the_quaternion_is_stale():
    vp = Viewport(Scene())
    _browser_orbit(vp, (3.0, 0.0, 1.0))
    vp.reset_view()               # the browser turns the camera; only the position is known here
    view = ScreenView.of_viewport(vp)
    np.testing.assert_allclose(view.project([[0, 0, 0]])[0], [[210, 210]])
    assert view.camera.position == DEFAULT_CAMERA.position


def _screen_box(view, X, margin=6.0):
    """A lasso: the screen bounding box of points, grown by ``margin`` pixels."""
    xy, _ = view.project(X)
    (x0, y0), (x1, y1) = xy.min(0) - margin, xy.max(0) + margin
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def test_lasso_around_the_right_end_selects_what_is_seen():
    V, F = _bar()
    vp = Viewport(Scene())
    view = ScreenView.of_viewport(vp)
    right = V[:, 0] >= 0.5 - 1e-9
    poly = _screen_box(view, V[right])
    xy, _ = view.project(V)
    enclosed = set(np.flatnonzero(np.all((xy >= poly[0]) & (xy <= poly[2]), axis=1)))
    seen = lasso_select(V, F, view, poly)
    front = np.isclose(V[:, 2], V[:, 2].max())
    assert len(seen) and set(seen) <= enclosed and front[seen].all()        # only the face the camera sees
    assert set(np.flatnonzero(front & (V[:, 0] > 0.6))) <= set(seen)
    through = lasso_select(V, F, view, poly, through=True)
    assert set(through) == enclosed and (V[through, 2] < 0).any()         # the hidden ones too


def test_after_an_orbit_the_side_comes_into_the_selection():
    V, F = _bar()
    vp = Viewport(Scene())
    _browser_orbit(vp, DEFAULT_CAMERA.orbit(elevation=20, azimuth=55).position)
    view = ScreenView.of_viewport(vp)
    end = V[:, 0] >= 0.75 - 1e-9
    seen = lasso_select(V, F, view, _screen_box(view, V[end]))
    side = np.isclose(V[:, 0], 1.0)
    eye = np.asarray(view.camera.position)
    # the right side and the top face the camera now; the bottom and the back do not
    assert side[seen].sum() >= 0.9 * side.sum()
    assert not (np.isclose(V[seen, 2], -0.2) & (V[seen, 0] < 0.99) & (V[seen, 1] < 0.19)).any()
    assert not (np.isclose(V[seen, 1], -0.2) & (V[seen, 2] < 0.19) & (V[seen, 0] < 0.99)).any()
    assert eye[0] > 1 and eye[1] > 0.2


def test_bad_lassos_and_empty_ones():
    V, F = _bar()
    view = ScreenView.of_viewport(Viewport(Scene()))
    with pytest.raises(SelectionError, match="at least 3"):
        lasso_select(V, F, view, [(10, 10), (50, 50)])
    with pytest.raises(SelectionError, match="line"):
        lasso_select(V, F, view, [(10, 10), (50, 50), (90, 90)])
    assert len(lasso_select(V, F, view, [(5, 5), (40, 5), (40, 40), (5, 40)])) == 0   # a corner: nothing there
