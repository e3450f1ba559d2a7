"""What the AR view draws, as arrays: the photo's camera, the grid, the occluder, shadows, walks.

The AR view (:mod:`creator_nb.widgets.ar`) turns these into pythreejs objects; every number it
draws comes from here, so the view holds no geometry of its own and a test can check the arrays
without a browser.

* the camera from the intrinsics (vertical fov from ``fy``, aspect ``(W/H)(fy/fx)``) at the
  photo's pose, and the photo on a camera-facing rectangle at distance ``D`` in front of it, sized
  ``D W / fx`` by ``D H / fy``, shifted for the principal point;
* the plane's grid as line segments;
* a depth-only mesh of the depth map that hides the parts of models behind real objects
  (CREATOR's occlusion), leaving the plane's own pixels out (:meth:`ARPlane.pixel_hits`);
* each model's soft contact shadow: a footprint on the plane;
* a walk's keys (CREATOR's motion path) as positions and rotations of the placed model.
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.occluder import depth_mesh, shadow_disc
from creator_nb.pictures.ar_render import shadow_footprint as picture_footprint

__all__ = ["PHOTO_DISTANCE", "camera_setup", "view_to_photo", "grid_segments", "occluder_mesh", "path_segments",
           "path_points", "walk_segments", "walk_in_model_frame", "shadow_texture", "shadow_footprint", "walk_keys", "LIFT"]

#: Distance of the photo rectangle from the camera, as a fraction of the far plane.
PHOTO_DISTANCE = 0.9
#: Heights (metres) above the plane of the grid, the contact shadows and the drawn path, so they
#: do not fight with it in the depth buffer.
LIFT = {"grid": 0.001, "shadow": 0.002, "path": 0.003}


def camera_setup(plane, width) -> dict:
    """The three.js camera and photo rectangle of ``plane``'s photo in a view ``width`` pixels wide.

    Returns
    -------
    dict
        ``fov, aspect, near, far`` (three's PerspectiveCamera), ``position (3,)``, ``quaternion (4,)``
        xyzw (the camera's pose), ``height`` (view pixels), ``photo_size (2,)`` (metres),
        ``photo_position (3,)`` (its centre, world), ``exact`` (False when the principal point is off
        centre: the photo is shifted, leaving a thin border) and ``offset_px (2,)``.
    """
    w, h = plane.size
    c = cam.three_camera(plane.K, w, h, near=0.01, far=max(50.0, 20 * plane.camera_pose[1, 3]))
    pos, quat = cam.pose_to_position_quaternion(plane.camera_pose)
    D = PHOTO_DISTANCE * c["far"]
    sx, sy = D * w / plane.K[0, 0], D * h / plane.K[1, 1]
    local = np.array([c["photo_shift"][0] * sx / 2, c["photo_shift"][1] * sy / 2, -D])
    return {"fov": c["fov"], "aspect": c["aspect"], "near": c["near"], "far": c["far"],
            "position": np.asarray(pos, float), "quaternion": np.asarray(quat, float),
            "height": int(round(int(width) * h / w)), "photo_size": (float(sx), float(sy)),
            "photo_position": np.asarray(pos, float) + plane.camera_pose[:3, :3] @ local,
            "photo_offset": (float(local[0]), float(local[1])), "distance": float(D), "width": int(width),
            "exact": bool(c["exact"]), "offset_px": np.asarray(c["offset_px"], float)}


def view_to_photo(plane, setup, x, y) -> tuple:
    """The photo pixel ``(u, v)`` (pixel centres at integers) under view pixel ``(x, y)`` (CSS pixels
    from the view's top-left corner, as a DOM mouse event's ``relativeX``/``relativeY`` give them),
    for the camera and photo rectangle ``setup`` of :func:`camera_setup`."""
    w, h = plane.size
    vw, vh = float(setup["width"]), float(setup["height"])
    t = np.tan(np.radians(setup["fov"]) / 2)
    D = setup["distance"]
    X = (2.0 * float(x) / vw - 1.0) * D * t * setup["aspect"]
    Y = (1.0 - 2.0 * float(y) / vh) * D * t
    sx, sy = setup["photo_size"]
    ox, oy = setup["photo_offset"]
    return (float(((X - ox) / sx + 0.5) * w - 0.5), float((0.5 - (Y - oy) / sy) * h - 0.5))


def grid_segments(plane, lines=6) -> np.ndarray:
    """Line segments ``(2k, 3) float32`` (pairs of end points) of the grid over ``plane.grid``,
    spaced a ``lines``-th of the supporting rectangle's sides."""
    c = plane.grid
    e1, e2 = c[1] - c[0], c[3] - c[0]
    n1 = max(2, int(round(np.linalg.norm(e1) / (np.linalg.norm(plane.corners[1] - plane.corners[0]) / lines))))
    n2 = max(2, int(round(np.linalg.norm(e2) / (np.linalg.norm(plane.corners[3] - plane.corners[0]) / lines))))
    seg = []
    for k in np.linspace(0, 1, n1 + 1):
        seg += [c[0] + k * e1, c[0] + k * e1 + e2]
    for k in np.linspace(0, 1, n2 + 1):
        seg += [c[0] + k * e2, c[0] + k * e2 + e1]
    return np.asarray(seg, np.float32) + np.float32([0, LIFT["grid"], 0])


def occluder_mesh(plane, step=2):
    """The depth-only mesh of the photo's depth map in the world, without the plane's own pixels
    (they would fight with the shadows): ``(V (n, 3) float32, F (m, 3) uint32)``; None without a
    depth map."""
    if plane.depth is None:
        return None
    hits = plane.pixel_hits()
    Vc, F = depth_mesh(plane.occluder_depth, plane.K, step=step, exclude=hits.on_plane)
    T = plane.camera_pose
    return (Vc @ T[:3, :3].T + T[:3, 3]).astype(np.float32), np.asarray(F, np.uint32)


def path_points(plane, pixels) -> np.ndarray:
    """World points ``(k, 3)`` of the drawn path's clicks (``[u, v]`` on the plane, ``[u, v, height]``
    above it), anywhere on the plane (the grid's bounds are checked when the path is walked)."""
    return np.array([plane.hit_at_height(uv[:2], uv[2], on_grid=False) if len(uv) == 3 else
                     plane.hit(uv, on_grid=False) for uv in pixels], float).reshape(-1, 3)


def path_segments(plane, pixels) -> np.ndarray | None:
    """The drawn motion path as line segments ``(2k, 3) float32`` just above the plane (None for no
    clicks); a single click is a zero-length segment. A point above the plane (a path in the air)
    also gets a vertical drop line to the plane, so its height reads in the photo."""
    if not len(pixels):
        return None
    X = path_points(plane, pixels).astype(np.float32) + np.float32([0, LIFT["path"], 0])
    if len(X) == 1:
        X = np.vstack([X, X])
    seg = [np.repeat(X, 2, axis=0)[1:-1]]
    up = X[:, 1] > 2 * LIFT["path"]
    if up.any():
        foot = X[up].copy()
        foot[:, 1] = LIFT["path"]
        seg.append(np.stack([X[up], foot], axis=1).reshape(-1, 3))
    return np.concatenate(seg).astype(np.float32)


def walk_in_model_frame(p, V) -> np.ndarray | None:
    """Placement ``p``'s walk in its model's own frame (rest vertices ``V (n, 3)``): line segments
    ``(2k, 3) float32`` of where the model's base goes, relative to where it stands, at the path's
    heights, as the 3-D view draws the path around the model; None without a walk."""
    clip = p.walk
    if clip is None or len(clip.model_times) < 2:
        return None
    P = np.asarray(clip.model_position, float).copy()
    P[:, 1] = np.maximum(P[:, 1], 0.0)
    Minv = np.linalg.inv(p.matrix(V))
    Q = P @ Minv[:3, :3].T + Minv[:3, 3]
    return np.repeat(Q, 2, axis=0)[1:-1].astype(np.float32)


def walk_segments(p) -> np.ndarray | None:
    """Placement ``p``'s walk as line segments ``(2k, 3) float32`` (its path as walked: smoothed, at
    its heights), with drop lines from the points in the air; None without a walk."""
    clip = p.walk
    if clip is None or len(clip.model_times) < 2:
        return None
    P = np.asarray(clip.model_position, float).copy()
    P[:, 1] = np.maximum(P[:, 1], 0.0) + LIFT["path"]
    seg = [np.repeat(P, 2, axis=0)[1:-1]]
    up = np.flatnonzero(P[:, 1] > 2 * LIFT["path"])[::max(1, len(P) // 12)]
    if len(up):
        foot = P[up].copy()
        foot[:, 1] = LIFT["path"]
        seg.append(np.stack([P[up], foot], axis=1).reshape(-1, 3))
    return np.concatenate(seg).astype(np.float32)


def shadow_texture(size=64) -> np.ndarray:
    """The contact-shadow texture ``(size, size, 4) uint8``: dark, alpha carrying the fall-off."""
    return np.ascontiguousarray(shadow_disc(size))


def shadow_footprint(p, V_rest, V_shown=None):
    """Centre ``(x, z)`` ``(2,)`` and half-sizes ``(2,)`` of placement ``p``'s contact shadow on the
    plane, for the model of rest vertices ``V_rest (n, 3)`` shown as ``V_shown (n, 3)`` (posed,
    moved by its clip; default the rest shape). The model is placed by its rest shape: a pose moves
    the model, not where it stands."""
    M = p.matrix(V_rest)
    V = np.asarray(V_rest if V_shown is None else V_shown, float)
    return picture_footprint(V @ M[:3, :3].T + M[:3, 3])


def walk_keys(p, V):
    """Key times ``(k,) float32``, positions ``(k, 3) float32`` and rotations ``(k, 4) float32`` xyzw
    of placement ``p``'s mesh (model-to-world of rest vertices ``V``) as it walks ``p.walk``."""
    from creator_nb.pipelines.ar.walk import placement_at

    clip = p.walk
    times = np.asarray(clip.model_times, dtype=np.float32)
    pos, quat = [], []
    for t in times:
        q = placement_at(p, clip, float(t))
        pos.append(q.matrix(V)[:3, 3])
        quat.append(q.quaternion())
    return times, np.asarray(pos, np.float32), np.asarray(quat, np.float32)
