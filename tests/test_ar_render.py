"""Pictures of placed models: a model behind a real wall is hidden, shadows darken the floor."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.occluder import depth_mesh, shadow_disc
from creator_nb.algorithms.camera.plane import ransac_plane
from creator_nb.pictures.ar_render import compose, plane_overlay
from creator_nb.errors import PhotoARError
from creator_nb.io.rgbd import ARPhoto
from creator_nb.model.placement import ARPlane, ARScene
from creator_nb.model.scene import Model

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


# --- photos whose principal point is off centre or whose pixels are not square ----------------
def _plane_for(Kx, pose):
    from creator_nb.algorithms.camera.plane import PlaneFit

    Ti = np.linalg.inv(pose)
    corners = np.array([[-3, 0, -6], [3, 0, -6], [3, 0, -0.5], [-3, 0, -0.5]], float)
    cc = (np.column_stack([corners, np.ones(4)]) @ Ti.T)[:, :3]
    fit = PlaneFit(normal=Ti[:3, :3] @ [0, 1, 0], offset=float(pose[1, 3]), point=cc.mean(axis=0), corners=cc,
                   area=39.0, source="clicks")
    return ARPlane.from_fit(ARPhoto(rgb=np.full((H, W, 3), 90, np.uint8), K=Kx), fit)


def _projected_mask(plane, Vw, F):
    """Pixels (centres) inside the projection of the mesh's triangles, by the photo's intrinsics."""
    from skimage.draw import polygon

    uv, _ = plane.project(Vw)
    mask = np.zeros((H, W), bool)
    for f in F:
        rr, cc = polygon(uv[f, 1], uv[f, 0], shape=mask.shape)
        mask[rr, cc] = True
    return mask


def _drawn(img):
    """Pixels more than half covered by the model (the photo is flat grey 90)."""
    return np.abs(img.astype(int) - 90).max(axis=2) > 30


def _iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


OFF_CENTRE = [cam.intrinsic_matrix(150.0, 150.0, (W - 1) / 2 + 17.0, (H - 1) / 2 + 11.5),
              cam.intrinsic_matrix(170.0, 140.0, (W - 1) / 2 - 12.3, (H - 1) / 2 - 8.0),
              cam.intrinsic_matrix(140.0, 165.0, (W - 1) / 2, (H - 1) / 2)]


@pytest.mark.parametrize("Kx", OFF_CENTRE, ids=["shifted", "shifted-nonsquare", "nonsquare"])
def test_off_centre_and_non_square_photos_are_drawn_where_the_mesh_projects(Kx):
    pose = cam.look_at_pose([0, HEIGHT, 0], [0, HEIGHT - np.tan(np.radians(PITCH)), -1.0])
    plane = _plane_for(Kx, pose)
    plane.model_height = 0.5
    ar = ARScene(plane=plane)
    m = cube()
    ar.click((70, 75), 0, m.V)
    ar.update(0, m.V, yaw=0.6)
    seen = _drawn(compose(ar, [m], shadows=False))
    want = _projected_mask(plane, ar.placements[0].world_vertices(m.V), m.F)
    assert want.sum() > 200
    assert _iou(seen, want) > 0.9
    ys, xs = np.nonzero(seen)
    wy, wx = np.nonzero(want)
    for a, b in ((xs.min(), wx.min()), (xs.max(), wx.max()), (ys.min(), wy.min()), (ys.max(), wy.max())):
        assert abs(int(a) - int(b)) <= 1
    # the centred camera alone (what the renderer's camera is) would miss by the offset: the test can fail
    centred = _plane_for(cam.intrinsic_matrix(Kx[1, 1], Kx[1, 1], (W - 1) / 2, (H - 1) / 2), pose)
    ny, nx = np.nonzero(_projected_mask(centred, ar.placements[0].world_vertices(m.V), m.F))
    assert max(abs(int(nx.min()) - int(wx.min())), abs(int(nx.max()) - int(wx.max())),
               abs(int(ny.min()) - int(wy.min())), abs(int(ny.max()) - int(wy.max()))) >= 3


def test_occluders_of_an_off_centre_photo_hide_the_right_pixels():
    Kx = OFF_CENTRE[1]
    pose = cam.look_at_pose([0, HEIGHT, 0], [0, HEIGHT - np.tan(np.radians(PITCH)), -1.0])
    plane = _plane_for(Kx, pose)
    plane.model_height = 0.5
    ar = ARScene(plane=plane)
    m = cube()
    ar.click((80, 80), 0, m.V)
    Vw = ar.placements[0].world_vertices(m.V)
    # a wall half way to the model, on its left half only (world x < the model's centre)
    # (the world is the plane's frame: y up, the camera above the origin's plane)
    T = plane.camera_pose
    o = T[:3, 3]
    n = (ar.placements[0].position - o) * [1, 0, 1]
    n /= np.linalg.norm(n)
    mid, side = (ar.placements[0].position + o) / 2, np.cross([0, 1, 0], n)
    rays = cam.pixel_rays(Kx, W, H).reshape(-1, 3) @ T[:3, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(rays[:, 1] < 0, -o[1] / rays[:, 1], np.inf)
        tw = ((mid - o) @ n) / (rays @ n)
    wall = (tw > 0) & (((o + tw[:, None] * rays) - mid) @ side < 0) & (tw < t)
    depth = np.where(wall, tw, np.where(np.isfinite(t), t, 0)).reshape(H, W)
    plane.depth = depth.astype(np.float32)
    seen = _drawn(compose(ar, [m], shadows=False))
    want = _projected_mask(plane, Vw, m.F) & ~wall.reshape(H, W)
    assert want.sum() > 50 and (_projected_mask(plane, Vw, m.F) & wall.reshape(H, W)).sum() > 50
    assert _iou(seen, want) > 0.85
