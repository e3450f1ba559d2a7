"""The plane to place models on, found from whatever a photo offers (CREATOR's AR plane).

Four clicked corners of a rectangle, the depth map (RANSAC), or a sheet of paper in the picture
(MagicToon registers its models on the drawing card).
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.camera.plane import DEFAULT_CAMERA_HEIGHT, PlaneFit, plane_from_quad, ransac_plane
from creator_nb.algorithms.camera.sheet import detect_sheet, sheet_plane
from creator_nb.errors import PhotoARError

__all__ = ["plane_from_photo", "stand_in_plane", "plane_from_corners", "photo_of", "CORNER_OPTIONS"]

#: Options of :func:`plane_from_photo` that four corner clicks use too.
CORNER_OPTIONS = ("known_length", "camera_height")


def plane_from_photo(photo, *, clicks=None, paper="A4", prefer="largest", known_length=None,
                     camera_height=None, seed=0) -> PlaneFit:
    """The plane to place models on, from whatever the photo offers, in this order: four
    ``clicks`` on a rectangle, the depth map (RANSAC), a sheet of paper in the picture.

    Raises
    ------
    PhotoARError
        Neither depth, nor clicks, nor a visible sheet (the message says what to provide), or the
        chosen route fails (its own message).
    """
    if clicks is not None:
        return plane_from_quad(clicks, photo.K, known_length=known_length,
                               camera_height=camera_height if known_length is None else None)
    if photo.depth is not None:
        return ransac_plane(photo.points(), up=photo.up, prefer=prefer, seed=seed)
    try:
        det = detect_sheet(photo.rgb, seed=seed)
    except PhotoARError as exc:
        raise PhotoARError(
            "The photo has no depth map, no clicked rectangle, and no sheet of paper was found in it "
            f"({exc.message[0].lower() + exc.message[1:].rstrip('.')}).",
            hint="Click the four corners of a rectangle on the floor or table, load the depth map, "
                 "or photograph the drawing on its sheet of paper.") from None
    return sheet_plane(det, photo.K, paper)


def stand_in_plane(photo):
    """An :class:`~creator_nb.model.placement.ARPlane` showing ``photo`` from a level camera
    :data:`~creator_nb.algorithms.camera.plane.DEFAULT_CAMERA_HEIGHT` above a floor: what the AR
    view shows while it waits for four corner clicks (no plane was found)."""
    from creator_nb.model.placement import ARPlane

    n = np.array([0.0, 1.0, 0.0])
    fit = PlaneFit(normal=n, offset=DEFAULT_CAMERA_HEIGHT, point=np.array([0, -DEFAULT_CAMERA_HEIGHT, -3.0]),
                   corners=np.array([[-1, -1.5, -4], [1, -1.5, -4], [1, -1.5, -2], [-1, -1.5, -2]], float),
                   area=4.0, source="clicks")
    return ARPlane.from_fit(photo, fit)


def plane_from_corners(photo, clicks, **options):
    """The :class:`~creator_nb.model.placement.ARPlane` of four clicked corners ``clicks (4, 2)`` of a
    rectangle on the floor of ``photo`` (``options``: those of :data:`CORNER_OPTIONS`; others are
    ignored).

    Raises
    ------
    PhotoARError
        The clicks do not make a convex rectangle seen in perspective (the message says why).
    """
    from creator_nb.model.placement import ARPlane

    opts = {k: v for k, v in options.items() if k in CORNER_OPTIONS}
    return ARPlane.from_fit(photo, plane_from_quad(clicks, photo.K, **opts))


def photo_of(plane):
    """The :class:`~creator_nb.io.rgbd.ARPhoto` a plane was found in, as the scene stores it (the
    photo, its depth map and intrinsics in ``plane``): to find the plane again from it."""
    from creator_nb.io.rgbd import ARPhoto

    depth = None if plane.depth is None else np.asarray(plane.depth, np.float64)
    return ARPhoto(rgb=np.ascontiguousarray(plane.photo[..., :3]), K=np.array(plane.K), depth=depth,
                   name=plane.name, focal_source=plane.focal_source)
