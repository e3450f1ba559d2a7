"""Pictures of placed models: a model behind a real wall is hidden, shadows darken the floor."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.algorithms import camera as cam
from creator_nb.algorithms.occluder import depth_mesh, shadow_disc
from creator_nb.algorithms.plane import ransac_plane
from creator_nb.ar_render import compose, plane_overlay
from creator_nb.errors import PhotoARError
from creator_nb.io.rgbd import ARPhoto
from creator_nb.placement import ARPlane, ARScene
from creator_nb.scene import Model

W, H = 160, 120
K = cam.intrinsic_matrix(150.0, 150.0, (W - 1) / 2, (H - 1) / 2)
HEIGHT, PITCH = 1.2, 25.0


def room(wall_z=None, wall_x=(-10, 10), wall_top=3.0):
    """Depth of a floor (and optionally a wall across x in ``wall_x`` at z = wall_z) seen from
    a camera ``HEIGHT`` above the floor at the origin, looking down -z with a pitch."""
    T = cam.look_at_pose([0, HEIGHT, 0], [0, HEIGHT - np.tan(np.radians(PITCH)), -1.0])
    rays = cam.pixel_rays(K, W, H).reshape(-1, 3) @ T[:3, :3].T
    o = T[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[1] / rays[:, 1]
        t[t <= 0] = np.inf
        if wall_z is not None:
            tw = (wall_z - o[2]) / rays[:, 2]
            hit = o + tw[:, None] * rays
            ok = (tw > 0) & (hit[:, 0] > wall_x[0]) & (hit[:, 0] < wall_x[1]) & (hit[:, 1] < wall_top)
            t = np.where(ok & (tw < t), tw, t)
    depth = t.reshape(H, W)  # the rays have unit depth
    depth[~np.isfinite(depth)] = 0
    return depth


def cube():
    import trimesh

    m = trimesh.creation.box(extents=(1, 1, 1))
    V = np.asarray(m.vertices)
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[...] = (200, 40, 40, 255)
    return Model(V=V, F=np.asarray(m.faces), UV=np.full((len(V), 2), 0.5), texture=tex)


def scene_with(depth, u=80, v=70, height=0.4):
    photo = ARPhoto(rgb=np.full((H, W, 3), 90, np.uint8), K=K, depth=depth)
    fit = ransac_plane(cam.back_project(depth, K), min_area=0.05)
    plane = ARPlane.from_fit(photo, fit)
    plane.model_height = height
    ar = ARScene(plane=plane)
    m = cube()
    ar.click((u, v), 0, m.V)
    return ar, [m]


def red(img):
    return (img[..., 0] > 150) & (img[..., 1] < 100)


def test_a_model_behind_a_depth_wall_is_hidden():
    ar, models = scene_with(room())
    uv, depth_of_model = ar.plane.project(ar.placements[0].position[None])
    seen = red(compose(ar, models, shadows=False))
    assert seen.sum() > 50
    # now a low wall between the camera and the model (half way there)
    Xc = ar.plane.to_camera(ar.placements[0].position)[0]
    world_z = -0.5 * np.hypot(Xc[2], 0) * np.cos(np.radians(PITCH))
    ar.plane.depth = room(wall_z=world_z, wall_top=HEIGHT - 0.3).astype(np.float32)
    hidden = red(compose(ar, models, shadows=False))
    assert hidden.sum() < 0.5 * seen.sum()
    # without occlusion it shows again
    assert red(compose(ar, models, shadows=False, occlusion=False)).sum() == seen.sum()


def test_contact_shadow_darkens_the_floor_under_the_model():
    ar, models = scene_with(room())
    plain = compose(ar, models, shadows=False, occlusion=False)
    shaded = compose(ar, models, shadows=True, occlusion=False)
    # on the floor just in front of the cube's footprint (towards the camera: world +z)
    p = ar.placements[0].position + [0, 0, 0.23]
    uv, _ = ar.plane.project(p[None])
    u, v = np.round(uv[0]).astype(int)
    assert not red(shaded)[v - 1:v + 2, u - 1:u + 2].any()
    assert shaded[v - 1:v + 2, u - 1:u + 2].mean() < plain[v - 1:v + 2, u - 1:u + 2].mean() - 5
    # far away the floor is untouched
    assert np.array_equal(shaded[-3:, :5], plain[-3:, :5])


def test_depth_mesh_cuts_discontinuities_and_faces_the_camera():
    depth = np.full((20, 20), 2.0)
    depth[:, 10:] = 4.0
    V, F = depth_mesh(depth, K, step=1)
    assert len(F) == 2 * (19 * 9 + 19 * 9)  # no triangle bridges the jump
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    assert np.all(n[:, 2] > 0)  # counter-clockwise seen from the camera (+z side)
    with pytest.raises(PhotoARError):
        depth_mesh(depth, K, exclude=np.zeros((3, 3), bool))
    disc = shadow_disc(32)
    assert disc[16, 16, 3] > 240 and disc[0, 0, 3] == 0


def test_plane_overlay_draws_the_grid_on_the_floor_only():
    ar, _ = scene_with(room(wall_z=-4.0))
    img = plane_overlay(ar.plane)
    changed = np.any(img != ar.plane.photo[..., :3], axis=2)
    wall = ar.plane.depth < 0.97 * room()  # a wall is where the floor would be farther
    assert wall[:10].all() and changed[wall].sum() == 0  # no grid on the wall
    assert changed[~wall].mean() > 0.3
