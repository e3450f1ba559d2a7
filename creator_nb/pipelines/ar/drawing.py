"""A drawing's characters in the photo: each its own group, laid over the drawing on its sheet.

MagicToon registers the models made from a drawing on the drawing card itself (Feng et al.,
*MagicToon*, Sec. 4.3: the model overlays the drawing, Fig. 2b), and places several registered
drawings at once (Fig. 2d). Here the models of one character of a drawing (its region and its parts,
``model.meta["character"]``) are placed as one group (:meth:`~creator_nb.model.placement.ARScene.add_group`):
they move, turn, scale and walk together, and each character of a sheet is a group of its own,
selected, moved and animated on its own as MagicToon's copies are.

When the photo of the AR view is the drawing's own photo (the sheet is in view: the AR plane is the
sheet's, :func:`drawing_on_photo`), a character is fitted over the drawing: lying on the sheet, front
up, at the place and size of its outline in the photo (:func:`fit_over_drawing`): the model's
points, mapped back to the drawing's pixels, are matched to where those pixels' rays meet the sheet
by a least-squares similarity (rotation about the normal, scale, translation; Umeyama, *Least-squares
estimation of transformation parameters between two point patterns*, 1991).
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import PhotoARError
from creator_nb.model.placement import LYING, Placement, model_base

__all__ = ["character_of", "characters", "drawing_on_photo", "fit_over_drawing", "place_character",
           "place_drawing", "drawing_photo", "SAME_PHOTO_CORRELATION"]

#: The AR photo is the drawing's photo when, at the drawing's working size, their pixels correlate
#: at least this well (a sheet is mostly blank paper: a mean difference says little).
SAME_PHOTO_CORRELATION = 0.9


def _character(model):
    c = (getattr(model, "meta", None) or {}).get("character")
    return None if c is None else int(c)


def character_of(scene, index) -> list:
    """Indices of the scene's models of the same drawn character as model ``index`` (its region
    and parts, ``meta["character"]``), in order; ``[index]`` for a model of no character."""
    c = _character(scene.models[index])
    if c is None:
        return [int(index)]
    return [i for i, m in enumerate(scene.models) if _character(m) == c]


def characters(scene) -> list:
    """The scene's drawn characters, each a list of model indices, in order of their first model."""
    out, seen = [], set()
    for i in range(len(scene.models)):
        if i not in seen:
            group = character_of(scene, i)
            seen.update(group)
            out.append(group)
    return out


def drawing_on_photo(scene) -> bool:
    """Whether the AR photo is the drawing's own photo: the scene has a drawing, the AR plane was
    found from a sheet of paper, and the photo, at the drawing's working size, is the drawing's
    picture (:data:`SAME_PHOTO_CORRELATION`). The AR photo may be a smaller or larger copy (a photo
    is shrunk when it is read, :func:`creator_nb.io.rgbd.load_photo`)."""
    d, ar = getattr(scene, "drawing", None), scene.ar
    if d is None or ar is None or ar.plane is None or d.picture is None or not len(d.input_size) \
            or ar.plane.source != "sheet":
        return False
    photo = ar.plane.photo[..., :3]
    w0, h0 = (float(v) for v in d.input_size)
    if abs(photo.shape[1] / photo.shape[0] - w0 / h0) > 0.01 * w0 / h0:    # another shape: another photo
        return False
    from PIL import Image
    h, w = d.picture.shape[:2]
    small = np.asarray(Image.fromarray(np.ascontiguousarray(photo)).resize((w, h), Image.BILINEAR), float)
    a, b = small.ravel(), d.picture.astype(float).ravel()
    if a.std() < 1e-6 or b.std() < 1e-6:
        return bool(np.abs(a - b).mean() < 1.0)
    return float(np.corrcoef(a, b)[0, 1]) >= SAME_PHOTO_CORRELATION


def _photo_pixels(scene, V) -> np.ndarray:
    """AR photo pixels ``(n, 2)`` of model points ``V (n, 3)`` (their place in the drawing; the AR
    photo is the drawing's input photo, perhaps resized)."""
    d = scene.drawing
    k = scene.ar.plane.photo.shape[1] / float(d.input_size[0])
    return k * d.image.to_input(d.frame.to_pixels(np.asarray(V, float)))


def _rays_on_plane(plane, uv) -> np.ndarray:
    """World points ``(n, 3)`` where the rays of photo pixels ``uv (n, 2)`` meet the plane (NaN rows
    above its horizon)."""
    from creator_nb.algorithms.camera.pinhole import pixel_ray
    T = np.asarray(plane.camera_pose, float)
    o, D = T[:3, 3], pixel_ray(np.asarray(uv, float).reshape(-1, 2), plane.K) @ T[:3, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[1] / D[:, 1]
    t[~(t > 0)] = np.nan
    return o + t[:, None] * D


def fit_over_drawing(scene, indices) -> dict:
    """Where the models ``indices`` (one character) lie over their drawing on the sheet:
    ``{"position", "yaw", "tilt", "scale"}`` for :meth:`~creator_nb.model.placement.ARScene.add_group`.

    Lying on the sheet, front up (``tilt =`` :data:`~creator_nb.model.placement.LYING`); the model's
    points ``(x, y)`` go to the sheet at ``(x, -y)`` turned by the yaw and scaled, so a similarity of
    the plane fitted to where the points' drawing pixels meet the sheet gives the yaw and scale, and
    the footprint's centre the position.

    Raises
    ------
    PhotoARError
        The photo is not the drawing's (:func:`drawing_on_photo`), or the drawing is not seen on the plane.
    """
    if not drawing_on_photo(scene):
        raise PhotoARError("The photo in this view is not the drawing's photo on its sheet of paper.",
                           hint="Load the drawing's own photo here (the sheet is found in it), or click to place.")
    ar = scene.ar
    V = np.concatenate([np.asarray(scene.models[i].V, float) for i in indices])
    X = _rays_on_plane(ar.plane, _photo_pixels(scene, V))
    ok = np.all(np.isfinite(X), axis=1)
    if ok.sum() < 3:
        raise PhotoARError("The drawing is not seen on the sheet's plane.", hint="Click on the plane to place it.")
    q = np.column_stack([V[ok, 0], -V[ok, 1]])        # the model lying front up, as seen from above
    p = X[ok][:, [0, 2]]
    qc, pc = q - q.mean(0), p - p.mean(0)
    U, S, Vt = np.linalg.svd(pc.T @ qc)
    Dm = np.diag([1.0, np.sign(np.linalg.det(U @ Vt)) or 1.0])
    R = U @ Dm @ Vt                                   # proper rotation: (X, Z) = s R q + t
    s = float(np.trace(np.diag(S) @ Dm) / max((qc ** 2).sum(), 1e-12))
    yaw = float(-np.arctan2(R[1, 0], R[0, 0]))        # R_y(yaw) turns (X, Z) by -yaw
    trial = Placement(position=np.zeros(3), yaw=yaw, tilt=LYING, scale=s,
                      base=model_base(V, LYING))
    W = trial.world_vertices(V[ok])
    off = (p - W[:, [0, 2]]).mean(0)
    return {"position": np.array([off[0], 0.0, off[1]]), "yaw": yaw, "tilt": LYING, "scale": s}


def place_character(scene, index, position=None, *, like=None) -> list:
    """Place model ``index``'s character (:func:`character_of`) as one group: at world ``position`` on
    the plane (``like``: a placement whose turn and scale it takes, for a copy), or, with no
    position, over its drawing on the sheet (:func:`fit_over_drawing`). Returns the new placements."""
    ar = scene.ar
    if ar is None or ar.plane is None:
        raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
    group = character_of(scene, index)
    Vs = [scene.models[i].V for i in group]
    if position is None:
        fit = fit_over_drawing(scene, group)
        return ar.add_group(group, Vs, fit.pop("position"), **fit)
    kw = {} if like is None else {"yaw": like.yaw, "tilt": like.tilt, "scale": like.scale}
    return ar.add_group(group, Vs, np.asarray(position, float), **kw)


def place_drawing(scene) -> list:
    """Every drawn character of the scene in the photo, each its own group: over the drawing on its
    sheet when the photo is the drawing's (:func:`drawing_on_photo`), else side by side across the
    middle of the plane's rectangle. Replaces the placements of those models; returns the groups
    (lists of placements)."""
    ar = scene.ar
    if ar is None or ar.plane is None:
        raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
    chars = characters(scene)
    if not chars:
        raise PhotoARError("The scene has no models to place.", hint="Make a model from a drawing first.")
    mine = {i for c in chars for i in c}
    before = list(ar.placements)
    ar.placements = [p for p in before if p.model not in mine]
    try:
        if drawing_on_photo(scene):
            groups = [place_character(scene, c[0]) for c in chars]
        else:
            a, b = ar.plane.corners[0], ar.plane.corners[1]
            mid = ar.plane.corners.mean(0)
            along = (b - a) / max(np.linalg.norm(b - a), 1e-9)
            width = 0.8 * np.linalg.norm(b - a)
            offs = (np.arange(len(chars)) - (len(chars) - 1) / 2) * (width / max(len(chars), 1))
            groups = [place_character(scene, c[0], mid + o * along) for c, o in zip(chars, offs)]
    except PhotoARError:
        ar.placements = before
        raise
    return groups


def drawing_photo(scene):
    """The scene's drawing's photo, as the AR view takes photos (an :class:`~creator_nb.io.rgbd.ARPhoto`
    at the drawing's working size, the focal length of a default field of view): to find its sheet
    and lay the characters over the drawing without uploading the photo again.

    Raises
    ------
    PhotoARError
        The scene has no drawing (its models were not made from a photo).
    """
    d = getattr(scene, "drawing", None)
    if d is None or d.picture is None:
        raise PhotoARError("The scene has no drawing made from a photo.",
                           hint="Make the models from a photo of the drawing first (From photo).")
    from creator_nb.io.rgbd import load_photo
    return load_photo(np.ascontiguousarray(d.picture), name=(d.source or "drawing"))
