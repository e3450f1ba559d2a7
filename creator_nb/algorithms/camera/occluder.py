"""Real objects in front of virtual ones: a depth-only mesh from a depth map, and contact shadows.

CREATOR's AR occlusion (ARCore's Depth API) hides the parts of a model behind real objects. With
a photo and its depth map the same effect is a triangle mesh of the depth pixels drawn into the
depth buffer only (no colour): the grid of back-projected pixels, two triangles per 2x2 cell,
with every triangle that spans a depth discontinuity dropped (it would be a curtain between a
chair and the wall behind it). The plane's own pixels can be left out, so the mesh does not
fight with the plane's shadow.

The contact shadow is a soft dark disc under each model's footprint, drawn on the plane (a
texture with a Gaussian fall-off), as AR viewers do without a shadow map.
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import PhotoARError
from creator_nb.algorithms.camera import pinhole as cam

__all__ = ["depth_mesh", "shadow_disc", "shadow_factor", "MAX_JUMP"]

#: Relative depth jump between neighbouring pixels above which they are not connected.
MAX_JUMP = 0.05


def depth_mesh(depth, K, *, step=2, max_jump=MAX_JUMP, exclude=None, max_depth=None):
    """Triangle mesh of a depth map, cut at depth discontinuities.

    Parameters
    ----------
    depth : (H, W) float
        Metres along the optical axis, 0 / non-finite where missing.
    K : (3, 3)
    step : int
        Grid spacing in pixels (2 keeps a 640x480 map at ~150k triangles).
    max_jump : float
        A triangle is kept only if its largest depth differs from its smallest by at most this
        fraction of the smallest.
    exclude : (H, W) bool, optional
        Pixels to leave out (the plane's inliers).
    max_depth : float, optional
        Drop pixels farther than this (far walls cannot hide anything placed nearer).

    Returns
    -------
    V : (n, 3) float64
        Camera-frame vertices (only those used).
    F : (m, 3) int64
        Triangles, counter-clockwise seen from the camera.
    """
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2:
        raise PhotoARError(f"A depth map has one value per pixel, not shape {depth.shape}.", hint="")
    if not (isinstance(step, (int, np.integer)) and step >= 1):
        raise PhotoARError(f"step must be a whole number >= 1, not {step!r}.", hint="")
    if exclude is not None and np.shape(exclude) != depth.shape:
        raise PhotoARError("The mask to leave out has another size than the depth map.", hint="")
    H, W = depth.shape
    P = cam.back_project(depth, K)
    ok = np.all(np.isfinite(P), axis=2)
    if exclude is not None:
        ok &= ~np.asarray(exclude, bool)
    if max_depth is not None:
        ok &= depth <= max_depth
    ys, xs = np.arange(0, H, step), np.arange(0, W, step)
    Pg, okg, dg = P[np.ix_(ys, xs)], ok[np.ix_(ys, xs)], depth[np.ix_(ys, xs)]
    h, w = okg.shape
    idx = np.arange(h * w).reshape(h, w)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    # image rows go down and camera y goes up: (a, c, b) is counter-clockwise seen from the camera
    T = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)])
    okf = okg.ravel()[T].all(axis=1)
    T = T[okf]
    dz = dg.ravel()[T]
    T = T[(dz.max(axis=1) - dz.min(axis=1)) <= max_jump * dz.min(axis=1)]
    used, F = np.unique(T, return_inverse=True)
    return Pg.reshape(-1, 3)[used], F.reshape(-1, 3).astype(np.int64)


def shadow_disc(size=128, softness=0.35) -> np.ndarray:
    """A soft contact-shadow texture ``(size, size, 4)`` uint8: black, alpha falling off from the
    centre (1 at the centre, 0 at the rim) with a Gaussian of ``softness`` times the radius."""
    r = np.hypot(*np.meshgrid(np.linspace(-1, 1, size), np.linspace(-1, 1, size)))
    a = np.exp(-0.5 * (r / max(softness, 1e-3)) ** 2)
    a = np.clip((a - np.exp(-0.5 / max(softness, 1e-3) ** 2)) / (1 - np.exp(-0.5 / max(softness, 1e-3) ** 2)), 0, 1)
    a[r > 1] = 0
    out = np.zeros((size, size, 4), np.uint8)
    out[..., 3] = np.round(255 * a).astype(np.uint8)
    return out


def shadow_factor(points_xz, centers_xz, radii, *, strength=0.55, softness=0.35) -> np.ndarray:
    """How much light reaches plane points ``points_xz (n, 2)`` under contact shadows of discs at
    ``centers_xz (k, 2)`` with ``radii (k, 2)`` (x and z half-axes): ``(n,)`` in ``[1 - strength, 1]``."""
    p = np.asarray(points_xz, float).reshape(-1, 2)
    light = np.ones(len(p))
    for c, r in zip(np.asarray(centers_xz, float).reshape(-1, 2), np.asarray(radii, float).reshape(-1, 2)):
        q = np.hypot((p[:, 0] - c[0]) / r[0], (p[:, 1] - c[1]) / r[1])
        a = np.exp(-0.5 * (q / softness) ** 2)
        a0 = np.exp(-0.5 / softness ** 2)
        a = np.clip((a - a0) / (1 - a0), 0, 1)
        a[q > 1] = 0
        light *= 1 - strength * a
    return light
