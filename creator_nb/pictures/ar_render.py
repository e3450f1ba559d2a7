"""Pictures of models placed in a photo: the photo, contact shadows, the models, real occluders.

A still of what the AR view shows (for notebooks, figures and the PNG export), composited in
numpy: the models are drawn by :func:`creator_nb.pictures.render.render_models` with the photo's camera
(position and orientation from the plane's pose, vertical field of view from ``fy``), the
photo is darkened under each model by a soft contact shadow, and, where the photo has depth,
the depth-only mesh of :func:`creator_nb.algorithms.camera.occluder.depth_mesh` hides the parts of the
models behind real objects (CREATOR, Fig. 9 bottom).

The renderer's camera, like three.js r97's, has a centred principal point and square pixels. A
photo whose principal point is off its centre or whose pixels are not square (``fx != fy``) is
drawn exactly all the same: the geometry handed to the renderer is first mapped, in the camera
frame, by the linear map :func:`image_shear` (``x' = (fx/fy) x + (ox/fy) d``, ``y' = y - (oy/fy) d``
with ``d = -z`` the depth and ``o`` the principal point's offset from the centre), under which the
centred camera of focal ``fy`` puts every point on the pixel the photo's intrinsics give it. Depths
are unchanged, so the z-buffer, the near/far clipping and the perspective-correct texture
interpolation are those of the true projection; only the shading normals come from the mapped
mesh (a change of the order of the offset over the focal length).
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.occluder import depth_mesh, shadow_factor
from creator_nb.errors import PhotoARError

__all__ = ["photo_camera", "image_shear", "to_render", "instance_models", "compose", "plane_overlay", "shadow_footprint",
           "SHADOW_STRENGTH"]

#: Darkening at the centre of a contact shadow.
SHADOW_STRENGTH = 0.55
#: Footprint half-size multiplier of the shadow disc.
SHADOW_SPREAD = 1.6
#: Smallest radius of a shadow disc (world units), so a flat model still casts one.
SHADOW_MIN_RADIUS = 1e-3


def shadow_footprint(Vw):
    """Centre and radii of the contact shadow under a placed model (the static picture's and the AR view's).

    Parameters
    ----------
    Vw : (n, 3) float64
        The model's vertices in the world (the plane is y = 0).

    Returns
    -------
    centre : (2,) float64
        x and z of the footprint's centre.
    radii : (2,) float64
        Half-sizes along x and z, widened by :data:`SHADOW_SPREAD`, at least :data:`SHADOW_MIN_RADIUS`.
    """
    Vw = np.asarray(Vw, dtype=np.float64)
    lo, hi = Vw[:, [0, 2]].min(axis=0), Vw[:, [0, 2]].max(axis=0)
    return (lo + hi) / 2, np.maximum((hi - lo) / 2 * SHADOW_SPREAD, SHADOW_MIN_RADIUS)


def photo_camera(plane):
    """The :class:`creator_nb.pictures.view_setup.Camera` of an :class:`~creator_nb.model.placement.ARPlane`'s photo:
    its pose, and a centred principal point with square pixels of focal ``fy`` (vertical field of
    view ``2 atan(H / (2 fy))``). Geometry drawn with it goes through :func:`to_render` first."""
    from creator_nb.pictures.view_setup import Camera

    w, h = plane.size
    c = cam.three_camera(plane.K, w, h)
    T = plane.camera_pose
    pos = T[:3, 3]
    return Camera(position=tuple(pos), target=tuple(pos - T[:3, 2]), up=tuple(T[:3, 1]),
                  fov=c["fov"], near=0.01, far=1000.0)


def image_shear(K, width, height) -> np.ndarray:
    """The linear map ``(3, 3)`` of the camera frame (OpenGL: x right, y up, looking down -z)
    under which a centred, square-pixel camera of focal ``K[1, 1]`` projects every point where
    intrinsics ``K`` project the original one (identity for a centred ``K`` with ``fx = fy``).

    With ``o = (cx - (W-1)/2, cy - (H-1)/2)`` and depth ``d = -z``: ``x' = (fx/fy) x + (ox/fy) d``,
    ``y' = y - (oy/fy) d``, ``z' = z``.
    """
    K = cam.check_intrinsics(K)
    fx, fy = K[0, 0], K[1, 1]
    ox, oy = K[0, 2] - (width - 1) / 2.0, K[1, 2] - (height - 1) / 2.0
    return np.array([[fx / fy, 0.0, -ox / fy],
                     [0.0, 1.0, oy / fy],
                     [0.0, 0.0, 1.0]])


def to_render(plane, Xw) -> np.ndarray:
    """World points ``(n, 3)`` as handed to the renderer for the photo of ``plane`` (mapped by
    :func:`image_shear` in the camera frame; unchanged for a centred, square-pixel photo)."""
    w, h = plane.size
    S = image_shear(plane.K, w, h)
    Xw = np.asarray(Xw, float).reshape(-1, 3)
    if np.allclose(S, np.eye(3), rtol=0, atol=1e-12):
        return Xw
    T = plane.camera_pose
    A = T[:3, :3] @ S @ T[:3, :3].T  # the same map, in the world: about the camera's centre
    return (Xw - T[:3, 3]) @ A.T + T[:3, 3]


def instance_models(ar, models, shapes=None, instance_shapes=None):
    """One light model-like object per placement, in world coordinates (the renderer's input).

    Copies share their model's faces, UVs and texture arrays (not duplicated). ``shapes`` (one
    ``(n, 3)`` array or None per model, e.g. :func:`creator_nb.pipelines.animate.playback.shown_vertices`) draws a
    model posed or moved: it is placed by its rest vertices, so a pose moves the model and not
    where it stands. ``instance_shapes`` (one ``(n, 3)`` array or None per placement) draws a copy
    playing a clip of its own (:func:`creator_nb.pipelines.ar.clips.placement_shapes`); None falls
    back to its model's shape."""
    out = []
    if instance_shapes is not None and len(instance_shapes) != len(ar.placements):
        raise PhotoARError(f"{len(instance_shapes)} shapes were given for {len(ar.placements)} placed models.",
                           hint="Give one (n, 3) array or None per placement, in order.")
    for i, p in enumerate(ar.placements):
        if not 0 <= p.model < len(models):
            raise PhotoARError(f"Placed model {i} refers to model {p.model}, but the scene has {len(models)}.",
                               hint="Remove that placement or add the model back.")
        m = models[p.model]
        U = None if shapes is None else shapes[p.model]
        if instance_shapes is not None and instance_shapes[i] is not None:
            U = instance_shapes[i]
        if U is None:
            Vw = p.world_vertices(m.V)
        else:
            U = np.asarray(U, float)
            if U.shape != np.shape(m.V):
                raise PhotoARError(f"The shape given for model {p.model} has {len(U)} vertices, the model {len(m.V)}.",
                                   hint="Pass one (n, 3) array per model, in the model's vertex order.")
            M = p.matrix(m.V)
            Vw = U @ M[:3, :3].T + M[:3, 3]
        out.append(SimpleNamespace(V=Vw, F=m.F, UV=m.UV, texture=m.texture,
                                   meta=dict(getattr(m, "meta", None) or {}), name=getattr(m, "name", "")))
    return out


def plane_overlay(plane, rgb=None, *, spacing=None, color=(0.35, 0.85, 1.0), opacity=0.55):
    """The photo with the plane's supporting rectangle drawn as a grid (MagicToon's grid plane).

    ``spacing`` defaults to a tenth of the rectangle's longer side. Returns ``(H, W, 3)`` uint8."""
    img = (plane.photo[..., :3] if rgb is None else rgb).astype(np.float64) / 255.0
    X, t, _, in_front = plane.pixel_hits()
    c = plane.corners
    e1, e2 = c[1] - c[0], c[3] - c[0]
    L1, L2 = np.linalg.norm(e1), np.linalg.norm(e2)
    spacing = spacing or max(L1, L2) / 10
    rel = np.nan_to_num(X - c[0])
    s1, s2 = rel @ (e1 / L1), rel @ (e2 / L2)
    inside = np.isfinite(t) & (s1 >= 0) & (s1 <= L1) & (s2 >= 0) & (s2 <= L2)
    inside &= ~in_front  # real things in front of the plane hide it
    # half a line width in metres: about one pixel's footprint
    foot = np.nan_to_num(t) / plane.K[0, 0] * 1.2
    on = (np.minimum(np.abs((s1 + spacing / 2) % spacing - spacing / 2),
                     np.abs((s2 + spacing / 2) % spacing - spacing / 2)) < foot) | \
         (np.minimum.reduce([s1, L1 - s1, s2, L2 - s2]) < 2 * foot)
    a = np.where(inside, 0.12, 0.0) + np.where(inside & on, opacity, 0.0)
    out = img * (1 - a[..., None]) + np.asarray(color) * a[..., None]
    return np.round(np.clip(out, 0, 1) * 255).astype(np.uint8)


def compose(ar, models, *, occlusion=True, shadows=True, grid=False, supersample=2, step=2,
            background=None, occluder_margin=0.0, shapes=None, instance_shapes=None):
    """The photo with the placed models, as the AR view shows it.

    Parameters
    ----------
    ar : ARScene
    models : list of Model
        ``scene.models`` (placements refer to them by index).
    occlusion : bool
        Hide model parts behind real objects (needs the photo's depth map; ignored without).
    shadows : bool
        Soft contact shadows under the models.
    grid : bool
        Draw the plane as a grid.
    supersample, step : int
        Renderer supersampling; occluder grid spacing in pixels.
    background : (H, W, 3) uint8, optional
        Draw over this instead of the photo.
    occluder_margin : float
        Metres the occluder is pushed back along the view rays (0: exact depth).
    shapes : list of ((n, 3) array or None), optional
        Each model's vertices as shown (posed, moved by its clip; see :func:`instance_models`);
        None: the rest shapes.
    instance_shapes : list of ((n, 3) array or None), optional
        One per placement: a copy playing its own clip (see :func:`instance_models`).

    Returns
    -------
    (H, W, 3) uint8
    """
    from creator_nb.pictures.render import render_models
    from creator_nb.pictures.view_setup import AMBIENT_ONLY

    plane = ar.require_plane()
    w, h = plane.size
    camera = photo_camera(plane)
    img = (plane.photo[..., :3] if background is None else background).astype(np.float64) / 255.0
    if grid:
        img = plane_overlay(plane, np.round(img * 255).astype(np.uint8)).astype(np.float64) / 255.0
    inst = instance_models(ar, models, shapes, instance_shapes)
    if not inst:
        return np.round(img * 255).astype(np.uint8)
    if shadows:
        X, t, _, in_front = plane.pixel_hits()
        centres, radii = [], []
        for m in inst:
            centre, radius = shadow_footprint(m.V)
            centres.append(centre)
            radii.append(radius)
        ok = np.isfinite(t) & ~in_front
        light = np.ones((h, w))
        light[ok] = shadow_factor(X[ok][:, [0, 2]], centres, radii, strength=SHADOW_STRENGTH, softness=0.5)
        img = img * light[..., None]
    drawn = [SimpleNamespace(**{**vars(m), "V": to_render(plane, m.V)}) for m in inst]
    rgba = render_models(drawn, width=w, height=h, camera=camera, background=None, supersample=supersample).astype(np.float64) / 255.0
    alpha = rgba[..., 3]
    if occlusion and plane.depth is not None and alpha.any():
        # depth-only mesh near the models' pixels, in the world, drawn black; the models white
        ys, xs = np.nonzero(alpha > 0)
        pad = 4 * step
        box = np.zeros((h, w), bool)
        box[max(ys.min() - pad, 0):ys.max() + pad + 1, max(xs.min() - pad, 0):xs.max() + pad + 1] = True
        far = max(float(np.max(-plane.to_camera(m.V)[:, 2])) for m in inst)
        Vc, Fo = depth_mesh(np.where(box, plane.occluder_depth, 0.0), plane.K, step=step,
                            max_depth=far)   # the depth with its holes filled (ARPlane.fill_holes)
        if len(Fo):
            if occluder_margin:
                Vc = Vc * (1 + occluder_margin / np.maximum(np.linalg.norm(Vc, axis=1, keepdims=True), 1e-9))
            Vw = to_render(plane, Vc @ plane.camera_pose[:3, :3].T + plane.camera_pose[:3, 3])
            occ = SimpleNamespace(V=Vw, F=Fo, UV=None, texture=None, meta={})
            colors = [np.ones((len(m.V), 3)) for m in inst] + [np.zeros((len(Vw), 3))]
            vis = render_models(drawn + [occ], width=w, height=h, camera=camera, background=None,
                                supersample=supersample, lights=AMBIENT_ONLY, vertex_colors=colors,
                                cull=False).astype(np.float64) / 255.0
            alpha = alpha * vis[..., 0]
    out = img * (1 - alpha[..., None]) + rgba[..., :3] * alpha[..., None]
    return np.round(np.clip(out, 0, 1) * 255).astype(np.uint8)
