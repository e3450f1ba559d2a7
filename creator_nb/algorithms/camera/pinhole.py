"""Pinhole cameras: intrinsics, back-projection, projection, and the matching three.js camera.

Conventions (declared once here, used by every photo/AR module):

* **Pixels** ``(u, v)``: u to the right, v down, the centre of the top-left pixel at ``(0, 0)``
  (so the centre of a ``W x H`` image is ``((W - 1) / 2, (H - 1) / 2)``, e.g. 319.5, 239.5).
* **Intrinsics** ``K (3, 3)``: ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in those pixels.
* **Camera frame**: the OpenGL / three.js one, x right, y up, the camera looking down -z.
  A point in front of the camera has ``z < 0``; depth ``d`` is the distance along the
  optical axis, ``d = -z``.
* **Poses** ``T (4, 4)`` are camera-to-world in that camera frame. :func:`opencv_to_gl_pose`
  converts poses written for the OpenCV frame (y down, looking down +z), as RGB-D
  trajectories are.

three.js r97's ``PerspectiveCamera`` has a vertical field of view, an aspect ratio and no
principal point: :func:`three_camera` reports the principal-point offset in pixels and as a
shift of the photo plane so that the photo and the virtual camera agree (the photo then leaves
a border of that many pixels).
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import PhotoARError

__all__ = [
    "intrinsic_matrix",
    "intrinsics_from_fov",
    "check_intrinsics",
    "pixel_rays",
    "back_project",
    "project",
    "pixel_ray",
    "opencv_to_gl_pose",
    "three_camera",
    "projection_matrix",
    "pose_to_position_quaternion",
    "look_at_pose",
]

#: Flip between the OpenCV camera frame (y down, +z forward) and the OpenGL one (y up, -z forward).
CV_TO_GL = np.diag([1.0, -1.0, -1.0])


def intrinsic_matrix(fx, fy, cx, cy) -> np.ndarray:
    """``K (3, 3)`` float64 from focal lengths and principal point (pixels)."""
    K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]], dtype=np.float64)
    return check_intrinsics(K)


def intrinsics_from_fov(width, height, fov_x_deg) -> np.ndarray:
    """Intrinsics of a ``width x height`` photo with square pixels, centred principal point and
    horizontal field of view ``fov_x_deg`` degrees (a default when nothing better is known)."""
    if not 1.0 < float(fov_x_deg) < 179.0:
        raise PhotoARError(f"A field of view of {fov_x_deg} degrees is not possible.",
                           hint="Give a horizontal field of view between 1 and 179 degrees (phones: about 65).")
    f = (width / 2.0) / np.tan(np.radians(fov_x_deg) / 2.0)
    return intrinsic_matrix(f, f, (width - 1) / 2.0, (height - 1) / 2.0)


def check_intrinsics(K) -> np.ndarray:
    """Validate ``K`` (3, 3): finite, positive focal lengths, no skew. Returns a float64 copy."""
    K = np.array(K, dtype=np.float64)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise PhotoARError(f"The camera intrinsics must be a finite 3x3 matrix, not shape {K.shape}.",
                           hint="Give fx, fy, cx, cy in pixels (or a 3x3 matrix [[fx,0,cx],[0,fy,cy],[0,0,1]]).")
    if K[0, 0] <= 0 or K[1, 1] <= 0 or abs(K[2, 2] - 1.0) > 1e-9 or np.any(K[2, :2] != 0) or K[1, 0] != 0:
        raise PhotoARError("The camera intrinsics are not a pinhole matrix with positive focal lengths.",
                           hint="Use [[fx,0,cx],[0,fy,cy],[0,0,1]] with fx, fy > 0 in pixels.")
    if abs(K[0, 1]) > 1e-9 * K[0, 0]:
        raise PhotoARError("Skewed pixels (K[0, 1] != 0) are not supported.",
                           hint="Set the skew to 0; real cameras have none.")
    return K


def pixel_rays(K, width, height) -> np.ndarray:
    """Camera-frame directions with ``z = -1`` through every pixel centre, ``(height, width, 3)``."""
    K = check_intrinsics(K)
    u = np.arange(width, dtype=np.float64)
    v = np.arange(height, dtype=np.float64)
    R = np.empty((height, width, 3))
    R[..., 0] = ((u - K[0, 2]) / K[0, 0])[None, :]
    R[..., 1] = (-(v - K[1, 2]) / K[1, 1])[:, None]
    R[..., 2] = -1.0
    return R


def back_project(depth, K) -> np.ndarray:
    """Camera-frame points of a depth map.

    Parameters
    ----------
    depth : (H, W) float
        Distance along the optical axis in metres; 0 or non-finite where missing.
    K : (3, 3)

    Returns
    -------
    P : (H, W, 3) float64
        ``P[v, u]`` is the point seen at pixel ``(u, v)``; NaN where the depth is missing.
    """
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2:
        raise PhotoARError(f"A depth map has one value per pixel, not shape {depth.shape}.",
                           hint="Pass an (H, W) array of metres.")
    d = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan)
    return pixel_rays(K, depth.shape[1], depth.shape[0]) * d[..., None]


def project(X, K):
    """Pixels of camera-frame points.

    Parameters
    ----------
    X : (n, 3) float
        Camera-frame points (in front of the camera when ``z < 0``).
    K : (3, 3)

    Returns
    -------
    uv : (n, 2) float64
        Pixel coordinates (NaN for points at or behind the camera's plane, ``z >= 0``).
    depth : (n,) float64
        ``-z``, the distance along the optical axis.
    """
    K = check_intrinsics(K)
    X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
    d = -X[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 2] + K[0, 0] * X[:, 0] / d
        v = K[1, 2] - K[1, 1] * X[:, 1] / d
    uv = np.column_stack([u, v])
    uv[d <= 0] = np.nan
    return uv, d


def pixel_ray(uv, K) -> np.ndarray:
    """Unit camera-frame directions ``(n, 3)`` through pixels ``uv (n, 2)`` (or one ``(2,)``)."""
    K = check_intrinsics(K)
    uv = np.asarray(uv, dtype=np.float64)
    one = uv.ndim == 1
    uv = uv.reshape(-1, 2)
    r = np.column_stack([(uv[:, 0] - K[0, 2]) / K[0, 0], -(uv[:, 1] - K[1, 2]) / K[1, 1],
                         -np.ones(len(uv))])
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    return r[0] if one else r


def opencv_to_gl_pose(T_cv) -> np.ndarray:
    """A camera-to-world pose written for the OpenCV camera frame, for the OpenGL frame."""
    T = np.array(T_cv, dtype=np.float64)
    if T.shape != (4, 4):
        raise PhotoARError(f"A camera pose is a 4x4 matrix, not shape {T.shape}.", hint="Pass a 4x4 camera-to-world matrix.")
    out = T.copy()
    out[:3, :3] = T[:3, :3] @ CV_TO_GL
    return out


def projection_matrix(K, width, height, near=0.01, far=100.0) -> np.ndarray:
    """The exact OpenGL projection ``(4, 4)`` of intrinsics ``K`` for a ``width x height`` image
    (principal point included), mapping camera-frame points to clip space."""
    K = check_intrinsics(K)
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    # pixel u's centre sits at NDC x = (2 (u + 0.5) / W) - 1
    P = np.zeros((4, 4))
    P[0, 0] = 2 * fx / width
    P[0, 2] = -(2 * (cx + 0.5) / width - 1.0)
    P[1, 1] = 2 * fy / height
    P[1, 2] = 2 * (cy + 0.5) / height - 1.0
    P[2, 2] = -(far + near) / (far - near)
    P[2, 3] = -2 * far * near / (far - near)
    P[3, 2] = -1.0
    return P


def three_camera(K, width, height, near=0.01, far=100.0) -> dict:
    """Parameters of a three.js ``PerspectiveCamera`` matching intrinsics ``K``.

    Returns
    -------
    dict
        ``fov`` (vertical, degrees), ``aspect`` (``(W / H) * (fy / fx)``: non-square pixels are
        absorbed into the aspect), ``near``, ``far``; ``offset_px (2,)``: principal point minus
        image centre (``cx - (W-1)/2``, ``cy - (H-1)/2``), which r97's camera cannot express;
        ``photo_shift (2,)``: shift of the photo plane, in units of the plane's half size
        (``2 * offset / size``, x right and y up), that keeps the photo aligned with the
        centred virtual camera; ``exact (bool)``: True when the offset is below 0.5 px.
    """
    K = check_intrinsics(K)
    fx, fy = K[0, 0], K[1, 1]
    off = np.array([K[0, 2] - (width - 1) / 2.0, K[1, 2] - (height - 1) / 2.0])
    return {
        "fov": float(np.degrees(2.0 * np.arctan(height / (2.0 * fy)))),
        "aspect": float((width / height) * (fy / fx)),
        "near": float(near),
        "far": float(far),
        "offset_px": off,
        # the photo's pixel (cx, cy) must land on the view's centre: move it by -offset
        "photo_shift": np.array([-2.0 * off[0] / width, 2.0 * off[1] / height]),
        "exact": bool(np.all(np.abs(off) < 0.5)),
    }


def pose_to_position_quaternion(T):
    """``position (3,)`` and ``quaternion (4,)`` (x, y, z, w) of a camera-to-world pose."""
    from scipy.spatial.transform import Rotation

    T = np.asarray(T, dtype=np.float64)
    return T[:3, 3].copy(), Rotation.from_matrix(T[:3, :3]).as_quat()


def look_at_pose(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """Camera-to-world pose ``(4, 4)`` of a camera at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, float)
    f = np.asarray(target, float) - eye
    f /= np.linalg.norm(f)
    x = np.cross(f, up)
    if np.linalg.norm(x) < 1e-9:
        raise PhotoARError("The camera looks along its own 'up' direction.", hint="Choose another up vector.")
    x /= np.linalg.norm(x)
    y = np.cross(x, f)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, -f, eye
    return T
