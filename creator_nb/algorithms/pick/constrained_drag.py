"""Constrained dragging: rays, drag planes and projections onto an axis or a plane.

The geometry behind a translate gizmo (as in every 3-D editor, e.g. the
"axis-constrained movement" of the gizmo in Lean and Setiadi, *ANIMA*): a drag
along a world axis happens on a plane that *contains* the axis and faces the
camera as much as possible (so the mouse ray always meets it at a useful
angle), and the point the ray meets is projected onto the axis; a drag in a
plane uses that plane itself. The handle moves by the constrained difference
between the point under the mouse now and the point where the drag started, so
it does not jump to the mouse when the gizmo was grabbed off centre.

Every function takes and returns float64 arrays and never mutates its inputs.
Points and vectors are ``(3,)`` or stacks ``(..., 3)`` where noted.
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "KINDS",
    "axis_drag_plane_normal",
    "constrained_position",
    "drag_plane_normal",
    "project_onto_axis",
    "project_onto_plane",
    "ray_plane_intersection",
    "ray_point_distance",
    "unit",
]

#: The kinds of constraint: along a line (``direction`` is the axis) or in a plane
#: (``direction`` is its normal); ``free`` leaves the point as it is.
KINDS = ("axis", "plane", "free")

#: Below this length a vector counts as zero (world units are ~1).
EPS = 1e-9


def unit(v) -> np.ndarray:
    """``v`` scaled to length 1.

    Parameters
    ----------
    v : (3,) array_like
        A non-zero vector.

    Returns
    -------
    (3,) float64

    Raises
    ------
    ValueError
        When ``v`` is (numerically) zero or not finite.
    """
    v = np.asarray(v, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(v))
    if not np.isfinite(n) or n < EPS:
        raise ValueError(f"a direction must be a finite non-zero vector, got {v.tolist()}")
    return v / n


def ray_plane_intersection(ray_origin, ray_direction, plane_point, plane_normal) -> np.ndarray | None:
    """Where the ray ``ray_origin + t * ray_direction`` (t >= 0) meets a plane.

    This is what a browser's picker reports for an invisible drag plane.

    Parameters
    ----------
    ray_origin, ray_direction : (3,) array_like
        The camera position and the direction through the pixel under the mouse.
    plane_point, plane_normal : (3,) array_like
        Any point of the plane and its normal (any length).

    Returns
    -------
    (3,) float64 or None
        None when the ray is parallel to the plane or the plane is behind it.
    """
    o = np.asarray(ray_origin, dtype=np.float64).reshape(3)
    d = unit(ray_direction)
    n = unit(plane_normal)
    denom = float(d @ n)
    if abs(denom) < EPS:
        return None
    t = float((np.asarray(plane_point, dtype=np.float64).reshape(3) - o) @ n) / denom
    if t < 0:
        return None
    return o + t * d


def ray_point_distance(ray_origin, ray_direction, point) -> float:
    """Distance from ``point`` to the line of a ray (how far the mouse ray passes from it).

    Parameters
    ----------
    ray_origin, ray_direction : (3,) array_like
    point : (3,) array_like

    Returns
    -------
    float
        The distance to the ray's supporting line; to ``ray_origin`` when the
        point is behind it.
    """
    o = np.asarray(ray_origin, dtype=np.float64).reshape(3)
    d = unit(ray_direction)
    w = np.asarray(point, dtype=np.float64).reshape(3) - o
    t = max(0.0, float(w @ d))
    return float(np.linalg.norm(w - t * d))


def _perpendicular(a) -> np.ndarray:
    """A unit vector perpendicular to the unit vector ``a`` (the least aligned world axis, made orthogonal)."""
    e = np.zeros(3)
    e[int(np.argmin(np.abs(a)))] = 1.0
    p = e - (e @ a) * a
    return p / np.linalg.norm(p)


def axis_drag_plane_normal(axis, view_direction) -> np.ndarray:
    """Normal of the plane that contains ``axis`` and faces the viewer as much as possible.

    Among the planes containing the axis, the one whose normal is closest to the
    view direction: the view direction with its component along the axis removed.

    Parameters
    ----------
    axis : (3,) array_like
        The drag axis (any length).
    view_direction : (3,) array_like
        From the camera towards the dragged point (any length).

    Returns
    -------
    (3,) float64
        A unit normal, perpendicular to ``axis``, pointing back at the camera
        (``normal @ view_direction <= 0``). When the view is along the axis
        (degenerate: every plane containing it is seen edge on) any
        perpendicular is returned, never NaN.
    """
    a = unit(axis)
    v = np.asarray(view_direction, dtype=np.float64).reshape(3)
    vn = float(np.linalg.norm(v))
    if not np.isfinite(vn) or vn < EPS:
        return _perpendicular(a)
    v = v / vn
    n = v - (v @ a) * a
    length = float(np.linalg.norm(n))
    if length < 1e-6:
        return _perpendicular(a)
    return -n / length


def drag_plane_normal(kind: str, direction, view_direction) -> np.ndarray:
    """Normal of the plane a constrained drag happens on.

    Parameters
    ----------
    kind : {'axis', 'plane', 'free'}
    direction : (3,) array_like
        The axis (``'axis'``) or the plane's normal (``'plane'``); ignored for ``'free'``.
    view_direction : (3,) array_like
        From the camera towards the dragged point.

    Returns
    -------
    (3,) float64
        Unit normal: the axis plane facing the camera (:func:`axis_drag_plane_normal`),
        the constraint plane's own normal, or the reversed view direction (free).
    """
    if kind == "axis":
        return axis_drag_plane_normal(direction, view_direction)
    if kind == "plane":
        return unit(direction)
    if kind == "free":
        return -unit(view_direction)
    raise ValueError(f"unknown constraint kind {kind!r}; expected one of {KINDS}")


def project_onto_axis(point, origin, axis) -> np.ndarray:
    """Orthogonal projection of points onto the line through ``origin`` along ``axis``.

    Parameters
    ----------
    point : (..., 3) array_like
    origin, axis : (3,) array_like

    Returns
    -------
    (..., 3) float64
    """
    a = unit(axis)
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    d = np.asarray(point, dtype=np.float64) - o
    return o + (d @ a)[..., None] * a


def project_onto_plane(point, origin, normal) -> np.ndarray:
    """Orthogonal projection of points onto the plane through ``origin`` with ``normal``.

    Parameters
    ----------
    point : (..., 3) array_like
    origin, normal : (3,) array_like

    Returns
    -------
    (..., 3) float64
    """
    n = unit(normal)
    p = np.asarray(point, dtype=np.float64)
    d = p - np.asarray(origin, dtype=np.float64).reshape(3)
    return p - (d @ n)[..., None] * n


def constrained_position(origin, grab, point, kind: str, direction) -> np.ndarray:
    """Where a constrained drag puts the handle.

    The handle at ``origin`` was grabbed at ``grab`` (a point of the gizmo) and the
    mouse is now over ``point`` (on the drag plane). The handle moves by the
    difference of the two points' projections onto the constraint, so only the
    allowed component of the mouse motion counts.

    Parameters
    ----------
    origin : (3,) array_like
        The handle's position when the drag started.
    grab : (3,) array_like
        The point where the gizmo was grabbed.
    point : (..., 3) array_like
        The point(s) under the mouse.
    kind : {'axis', 'plane', 'free'}
    direction : (3,) array_like
        The axis or the plane's normal (ignored for ``'free'``).

    Returns
    -------
    (..., 3) float64
        ``origin + P(point) - P(grab)``, with P the projection onto the axis or
        plane through ``origin``: along the axis (``'axis'``), in the plane
        (``'plane'``), or ``point`` itself (``'free'``, no offset).
    """
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    p = np.asarray(point, dtype=np.float64)
    if kind == "free":
        return p.copy()
    if kind == "axis":
        project = project_onto_axis
    elif kind == "plane":
        project = project_onto_plane
    else:
        raise ValueError(f"unknown constraint kind {kind!r}; expected one of {KINDS}")
    return o + project(p, o, direction) - project(grab, o, direction)
