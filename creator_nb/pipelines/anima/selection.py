"""Selecting mesh vertices by what the user sees: the viewport's camera and a lasso on the screen.

:class:`ScreenView` is the camera the user looks through, read from a
:class:`~creator_nb.widgets.view.viewport.Viewport`: pythreejs sends the camera's
``position`` and ``zoom`` and the orbit controls' ``target`` back to the kernel at
the end of every orbit, pan or wheel zoom (three.js ``OrbitControls`` fires
``end``), and the orbit controls keep the camera looking at that target
(``camera.lookAt(target)`` in ``OrbitControls.update``). The orientation is taken
from position, target and up rather than from the synced ``quaternion``, which
goes stale when the kernel moves the camera (``Viewport.reset_view``). The aspect
is the renderer's width over its height, as pythreejs's renderer sets it on the
three.js camera whatever the camera's own ``aspect`` trait says.

:func:`lasso_select` projects the shown vertices with that camera, keeps those
inside the lasso (non-zero winding rule) and, unless selecting *through*, drops
those hidden behind the mesh: the static renderer's z-buffer
(:func:`creator_nb.pictures.render.visible_faces`, back faces culled like three.js's
``FrontSide`` materials) at the viewport's own resolution says which triangle is
seen at each pixel (:func:`creator_nb.algorithms.pick.lasso.visible_points`).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from creator_nb.algorithms.pick.lasso import (
    in_lasso,
    lasso_polygon,
    screen_project,
    unproject,
    visible_points,
)
from creator_nb.pictures.view_setup import Camera

__all__ = ["ScreenView", "lasso_select"]


@dataclass(frozen=True)
class ScreenView:
    """A camera and the size of the picture it makes: what the user sees.

    Parameters
    ----------
    camera : creator_nb.pictures.view_setup.Camera
        Pose and vertical field of view (any zoom already folded into ``fov``).
    width, height : int
        Drawing-buffer pixels; ``width / height`` is the aspect.
    """

    camera: Camera
    width: int
    height: int

    @classmethod
    def of_viewport(cls, viewport) -> ScreenView:
        """The camera a :class:`~creator_nb.widgets.view.viewport.Viewport` shows, as the browser last reported it."""
        cam, renderer = viewport.camera, viewport.renderer
        zoom = float(getattr(cam, "zoom", 1.0) or 1.0)
        fov = float(np.degrees(2.0 * np.arctan(np.tan(np.radians(float(cam.fov)) / 2.0) / zoom)))
        target = getattr(viewport.controls, "target", (0.0, 0.0, 0.0))
        camera = Camera(position=tuple(float(c) for c in cam.position), target=tuple(float(c) for c in target),
                        up=tuple(float(c) for c in cam.up), fov=fov, near=float(cam.near), far=float(cam.far))
        return cls(camera=camera, width=int(renderer.width), height=int(renderer.height))

    @property
    def view(self) -> np.ndarray:
        """(4, 4) world-to-camera matrix."""
        return self.camera.view_matrix()

    def project(self, X):
        """Screen pixels (n, 2) and depths (n,) of world points (see :func:`~.algorithms.lasso.screen_project`)."""
        return screen_project(X, self.view, self.camera.fov, self.width, self.height)

    def unproject(self, xy, depth) -> np.ndarray:
        """World points (n, 3) at screen pixels ``xy`` and distances ``depth`` in front of the camera."""
        return unproject(xy, depth, self.view, self.camera.fov, self.width, self.height)

    def face_buffer(self, V, F) -> np.ndarray:
        """(height, width) index of the triangle of ``(V, F)`` seen at each pixel, -1 for none."""
        from creator_nb.pictures.render import visible_faces
        return visible_faces(SimpleNamespace(V=np.asarray(V, dtype=np.float64), F=np.asarray(F, dtype=np.int64)),
                             width=self.width, height=self.height, camera=self.camera, cull=True)


def lasso_select(V, F, view: ScreenView, polygon, *, through: bool = False) -> np.ndarray:
    """Vertices of a mesh that a lasso drawn on the screen encloses.

    Parameters
    ----------
    V : (n, 3) float array
        World positions of the vertices as shown.
    F : (m, 3) int array
        Triangles (counter-clockwise seen from outside); they hide what is behind them.
    view : ScreenView
        The camera the lasso was drawn through.
    polygon : (k, 2) float array
        The lasso in screen pixels, in drawing order (may cross itself: non-zero rule).
    through : bool
        Also select vertices hidden behind the mesh.

    Returns
    -------
    (s,) int64
        Sorted vertex indices (possibly empty).

    Raises
    ------
    creator_nb.errors.SelectionError
        The lasso has fewer than 3 distinct points or no area.
    """
    P = lasso_polygon(polygon)
    V = np.asarray(V, dtype=np.float64).reshape(-1, 3)
    xy, depth = view.project(V)
    cam = view.camera
    inside = in_lasso(xy, P) & (depth > cam.near) & (depth < cam.far)
    cand = np.flatnonzero(inside)
    if through or not len(cand):
        return cand.astype(np.int64)
    seen = visible_points(V, F, view.view, cam.fov, view.face_buffer(V, F), near=cam.near, which=cand)
    return cand[seen].astype(np.int64)
