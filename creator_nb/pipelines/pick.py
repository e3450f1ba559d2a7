"""Pointing in a 3-D view: mouse rays, drag planes, what a ray hits, and lasso selections.

pythreejs has no DragControls or TransformControls; the view's drags are built from
Pickers on an invisible plane (see :mod:`creator_nb.widgets.view.drag`). The widgets ask
this module the geometric questions of such a drag and of hovering, with plain arrays:

* :class:`DragConstraint` keeps a drag on an axis or a plane (a translate gizmo's
  arrows and squares, "axis-constrained movement" in Lean and Setiadi, *ANIMA*);
* :func:`drag_plane_quaternion` turns the drag plane to face the camera (or as the
  constraint wants), :func:`ray_on_plane` says where a mouse ray meets it;
* :func:`pointer_ray` is the ray through a pixel of the view, :func:`ray_hits` where it
  meets handle shapes (spheres, capped cylinders, rectangles): what a press *would* grab;
* :func:`sphere_aimed_at` picks, of overlapping spheres, the one a pointer aims at;
* :func:`lasso_selection` is the selection after a lasso drawn on the screen.

The arithmetic is in :mod:`creator_nb.algorithms.pick`; everything here returns new values.
"""
from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.pick.constrained_drag import (
    EPS,
    constrained_position,
    drag_plane_normal,
    ray_plane_intersection,
    ray_point_distance,
)
from creator_nb.algorithms.pick.lasso import SELECTION_MODES, combine_selection
from creator_nb.algorithms.pick.ray_hits import ray_capped_cylinder_hits, ray_rectangle_hits, ray_sphere_hits
from creator_nb.pipelines.anima.selection import ScreenView, lasso_select

__all__ = ["DragConstraint", "LASSO_MODES", "LassoOutcome", "Sphere", "Cylinder", "Rectangle",
           "drag_plane_quaternion", "facing_quaternion", "lasso_selection", "pointer_ray",
           "ray_hits", "ray_on_plane", "ray_passes_near", "sphere_aimed_at", "view_direction"]

#: How a lasso combines with the current selection.
LASSO_MODES = SELECTION_MODES


@dataclass(frozen=True)
class DragConstraint:
    """Keep one drag on a line or a plane through the handle.

    Parameters
    ----------
    kind : {'axis', 'plane', 'free'}
    direction : (3,) tuple of float
        The axis (``'axis'``) or the plane's normal (``'plane'``), world frame.
    origin : (3,) tuple of float
        The handle's position when it was grabbed (the drag plane goes through it).
    grab : (3,) tuple of float
        Where it was grabbed; the handle moves by the constrained motion from there.
    """

    kind: str
    direction: tuple
    origin: tuple
    grab: tuple

    def plane_normal(self, view_direction) -> np.ndarray:
        """(3,) normal of the drag plane for a camera looking along ``view_direction`` (3,)."""
        return drag_plane_normal(self.kind, self.direction, view_direction)

    def __call__(self, point) -> np.ndarray:
        """(3,) the handle position for the picked ``point`` (3,)."""
        return constrained_position(self.origin, self.grab, point, self.kind, self.direction)


# -- the drag plane ---------------------------------------------------------------------
def facing_quaternion(d) -> np.ndarray:
    """(4,) quaternion ``(x, y, z, w)`` turning +z (a PlaneGeometry's normal) to direction ``d`` (3,).

    The identity for a zero ``d``.
    """
    d = np.asarray(d, float)
    n = np.linalg.norm(d)
    if n == 0:
        return np.array([0.0, 0.0, 0.0, 1.0])
    rot, _ = Rotation.align_vectors([d / n], [[0.0, 0.0, 1.0]])
    return rot.as_quat()


def drag_plane_quaternion(through, camera_position, camera_quaternion, target=(0.0, 0.0, 0.0),
                          constraint: DragConstraint | None = None) -> np.ndarray:
    """(4,) the turn of a drag plane through ``through`` (3,): facing the camera, or as ``constraint`` wants.

    Parameters
    ----------
    through : (3,) array_like
        A point of the plane (the grabbed handle).
    camera_position : (3,) array_like
    camera_quaternion : (4,) array_like
        The camera's turn as the browser last reported it; the identity means it was never
        reported, and the camera is taken to look from ``camera_position`` at ``target``.
    target : (3,) array_like
        What the orbit controls look at.
    constraint : DragConstraint, optional
    """
    q = np.asarray(camera_quaternion, dtype=float)
    cam = np.asarray(camera_position, float)
    if constraint is not None:
        return facing_quaternion(constraint.plane_normal(np.asarray(through, float) - cam))
    if not np.any(q[:3]) and q[3] == 1.0:
        return facing_quaternion(cam - np.asarray(target, float))
    return q


def ray_on_plane(origin, direction, plane_position, plane_quaternion) -> np.ndarray | None:
    """(3,) where a ray meets the plane at ``plane_position`` turned by ``plane_quaternion`` (+z normal).

    None when the ray is parallel to the plane or points away from it.
    """
    normal = Rotation.from_quat(np.asarray(plane_quaternion, dtype=float)).apply([0.0, 0.0, 1.0])
    return ray_plane_intersection(origin, direction, np.asarray(plane_position, dtype=float), normal)


def view_direction(frm, to) -> np.ndarray | None:
    """(3,) the unit direction from ``frm`` (3,) to ``to`` (3,); None when they (nearly) coincide."""
    d = np.asarray(to, dtype=np.float64).reshape(3) - np.asarray(frm, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(d))
    if not np.isfinite(n) or n < EPS:
        return None
    return d / n


def ray_passes_near(eye, through, point, clearance: float) -> bool:
    """Whether the ray from ``eye`` (3,) through ``through`` (3,) passes within ``clearance`` of ``point`` (3,)."""
    eye = np.asarray(eye, dtype=np.float64).reshape(3)
    p = np.asarray(through, dtype=np.float64).reshape(3)
    if np.linalg.norm(p - eye) < 1e-12:
        return False
    return ray_point_distance(eye, p - eye, np.asarray(point, dtype=np.float64)) <= clearance


# -- what the pointer's ray hits ------------------------------------------------------------
def pointer_ray(view: ScreenView, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
    """The mouse ray through drawing-buffer pixel ``(x, y)`` of ``view``: origin (3,), unit direction (3,)."""
    eye = np.asarray(view.camera.position, dtype=np.float64)
    far = view.unproject(np.array([[x, y]], dtype=np.float64), 1.0)[0]
    d = far - eye
    return eye, d / np.linalg.norm(d)


@dataclass(frozen=True)
class Sphere:
    """A handle's sphere: ``centre`` (3,), ``radius``."""
    centre: tuple
    radius: float


@dataclass(frozen=True)
class Cylinder:
    """A closed cylinder (three.js ``CylinderGeometry``) from cap centre ``a`` (3,) to ``b`` (3,)."""
    a: tuple
    b: tuple
    radius: float


@dataclass(frozen=True)
class Rectangle:
    """A flat rectangle seen from either side: ``centre`` (3,), half sides ``u`` (3,) and ``v`` (3,)."""
    centre: tuple
    u: tuple
    v: tuple


def ray_hits(origin, direction, shapes: Mapping[Hashable, Sphere | Cylinder | Rectangle]) -> list:
    """``[(t, key), ...]``: the shapes the ray from ``origin`` along unit ``direction`` meets.

    Parameters
    ----------
    origin, direction : (3,) array_like
    shapes : mapping key -> Sphere, Cylinder or Rectangle

    Returns
    -------
    list of (float, key)
        Distance along the ray of each shape's first hit (0 from inside), misses left out;
        in the order of ``shapes``.
    """
    kinds = {Sphere: [], Cylinder: [], Rectangle: []}
    for key, shape in shapes.items():
        kinds[type(shape)].append((key, shape))
    t_of = {}
    if kinds[Sphere]:
        keys, s = zip(*kinds[Sphere])
        t = ray_sphere_hits(origin, direction, np.array([c.centre for c in s], float),
                            np.array([c.radius for c in s], float))
        t_of.update(zip(keys, t))
    if kinds[Cylinder]:
        keys, s = zip(*kinds[Cylinder])
        t = ray_capped_cylinder_hits(origin, direction, np.array([c.a for c in s], float),
                                     np.array([c.b for c in s], float), np.array([c.radius for c in s], float))
        t_of.update(zip(keys, t))
    if kinds[Rectangle]:
        keys, s = zip(*kinds[Rectangle])
        t = ray_rectangle_hits(origin, direction, np.array([r.centre for r in s], float),
                               np.array([r.u for r in s], float), np.array([r.v for r in s], float))
        t_of.update(zip(keys, t))
    return [(float(t_of[k]), k) for k in shapes if np.isfinite(t_of[k])]


def sphere_aimed_at(eye, point, centres, radii) -> int | None:
    """The sphere a pointer aims at: the ray from ``eye`` (3,) through ``point`` (3,) passes through it.

    Of overlapping spheres, the one whose centre is nearest the ray (not the one in
    front, nor the biggest). ``centres`` (k, 3), ``radii`` (k,) (at least 1e-3). None: none.
    """
    eye = np.asarray(eye, float)
    d = np.asarray(point, float) - eye
    d /= np.linalg.norm(d) or 1.0
    rel = np.asarray(centres, float) - eye
    dist = np.linalg.norm(np.cross(rel, d), axis=1)
    along = rel @ d
    r = np.maximum(np.asarray(radii, float), 1e-3)
    hit = np.flatnonzero((dist <= r) & (along > 0))
    return None if hit.size == 0 else int(hit[np.argmin(dist[hit])])


# -- lasso ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class LassoOutcome:
    """What a lasso did: the vertices it enclosed and the selection after it."""
    picked: np.ndarray      # (s,) int64, sorted
    selection: list         # list of int


def lasso_selection(V, F, view: ScreenView, polygon, current, mode: str = "replace", *,
                    through: bool = False) -> LassoOutcome:
    """The selection after a lasso ``polygon`` (k, 2) drawn in screen pixels of ``view``.

    Parameters
    ----------
    V : (n, 3) array_like
        The mesh's vertices as shown, world frame.
    F : (m, 3) array_like of int
    view : ScreenView
        The camera the lasso was drawn through.
    polygon : (k, 2) array_like
    current : sequence of int
        The selection before the lasso.
    mode : {'replace', 'add', 'subtract'}
    through : bool
        Also enclose vertices hidden behind the mesh.

    Raises
    ------
    creator_nb.errors.SelectionError
        The lasso has fewer than 3 distinct points or no area.
    """
    picked = lasso_select(V, F, view, polygon, through=through)
    new = combine_selection(current, picked, mode) if len(picked) else list(dict.fromkeys(map(int, current)))
    return LassoOutcome(picked=picked, selection=new)
