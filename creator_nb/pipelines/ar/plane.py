"""The plane to place models on, found from whatever a photo offers (CREATOR's AR plane).

Four clicked corners of a rectangle, the depth map (RANSAC), or a sheet of paper in the picture
(MagicToon registers its models on the drawing card).
"""
from __future__ import annotations

from creator_nb.algorithms.camera.plane import PlaneFit, plane_from_quad, ransac_plane
from creator_nb.algorithms.camera.sheet import detect_sheet, sheet_plane
from creator_nb.errors import PhotoARError

__all__ = ["plane_from_photo"]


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
