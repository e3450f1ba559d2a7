"""The nine template joints guessed from a drawing's silhouette, for a batch run without joint files.

MagicToon (Feng et al., *MagicToon: A 2D-to-3D creative cartoon modeling system with mobile
AR*, Sec. 4.4) has a person place nine joints; AnimatedDrawings (Smith et al., *A method for
animating children's drawings of the human figure*) finds them with a pose estimator or reads
them from ``char_cfg.yaml``. A batch of photos has neither person nor (here) a pose model, so
:func:`auto_joints` places the nine joints by the proportions of a standing figure facing the
viewer, measured on the silhouette: the head in the top band, the hands at the widest reach
of the arm band, the feet at the bottom either side of the pelvis. Elbows, knees and hips are
then put on the limbs' medial axis by :func:`creator_nb.pipelines.rig.rigging.human_skeleton`.
A joint file (``char_cfg.yaml``) beside a photo, or in the CSV, is always preferred.
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import RigError

__all__ = ["auto_joints", "BANDS"]

#: Fractions of the silhouette's height (from its top) of the bands each joint is measured in.
BANDS = {"head": (0.0, 0.18), "neck": (0.22, 0.28), "shoulders": (0.28, 0.34), "arms": (0.25, 0.6),
         "pelvis": (0.55, 0.65), "feet": (0.9, 1.0)}


def _band(ys, xs, y0, h, band):
    lo, hi = y0 + band[0] * h, y0 + band[1] * h
    keep = (ys >= lo) & (ys <= hi)
    return ys[keep], xs[keep]


def auto_joints(mask) -> dict:
    """The nine template joints of a standing figure, from its silhouette.

    Parameters
    ----------
    mask : (H, W) bool
        The character in the photo's pixels (``DrawingResult.foreground``).

    Returns
    -------
    dict of str -> (2,) float
        ``head, neck, pelvis, left/right_shoulder, left/right_hand, left/right_foot`` in image
        pixels (x right, y down); "left" is the character's own left (the viewer's right).

    Raises
    ------
    RigError
        The mask is empty or is a line (no height or no width to place joints in).
    """
    mask = np.asarray(mask) > 0
    if mask.ndim != 2 or not mask.any():
        raise RigError("The drawing has no silhouette to place joints on.",
                       "Give the joints in a char_cfg.yaml file beside the photo (or in the CSV).")
    ys, xs = np.nonzero(mask)
    ys, xs = ys.astype(float), xs.astype(float)
    y0, y1, x0, x1 = ys.min(), ys.max(), xs.min(), xs.max()
    h, w = y1 - y0, x1 - x0
    if h < 4 or w < 4:
        raise RigError(f"The drawing is {w + 1:.0f} x {h + 1:.0f} px: too thin to place joints on.",
                       "Give the joints in a char_cfg.yaml file beside the photo (or in the CSV).")

    def centre(band):
        by, bx = _band(ys, xs, y0, h, BANDS[band])
        if not len(by):
            return np.array([0.5 * (x0 + x1), y0 + h * float(np.mean(BANDS[band]))])
        return np.array([bx.mean(), by.mean()])

    head, neck, pelvis = centre("head"), centre("neck"), centre("pelvis")
    sy, sx = _band(ys, xs, y0, h, BANDS["shoulders"])
    half = 0.5 * (np.ptp(sx) if len(sx) else w) * 0.5      # shoulders half-way to the band's edge
    shoulder_y = y0 + h * float(np.mean(BANDS["shoulders"]))
    ay, ax = _band(ys, xs, y0, h, BANDS["arms"])
    i_r, i_l = int(np.argmin(ax)), int(np.argmax(ax))        # the viewer's left = the figure's right
    fy, fx = _band(ys, xs, y0, h, BANDS["feet"])

    def foot(side):
        sel = (fx < pelvis[0]) if side == "right" else (fx >= pelvis[0])
        if not sel.any():
            sel = np.ones_like(fx, bool)
        return np.array([fx[sel].mean(), fy[sel].mean()])

    return {
        "head": head, "neck": neck, "pelvis": pelvis,
        "left_shoulder": np.array([neck[0] + half, shoulder_y]),
        "right_shoulder": np.array([neck[0] - half, shoulder_y]),
        "left_hand": np.array([ax[i_l], ay[i_l]]), "right_hand": np.array([ax[i_r], ay[i_r]]),
        "left_foot": foot("left"), "right_foot": foot("right"),
    }
