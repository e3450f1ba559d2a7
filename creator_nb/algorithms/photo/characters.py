"""Several characters on one sheet: which drawn parts are characters, which are specks, and which
parts belong together.

Children draw a sun beside the house, or three friends in a row. MagicToon (Feng et al.,
"MagicToon", IEEE VR 2017, Sec. 4.1) segments the whole photo into regions; a silhouette that kept
only the largest drawing and the parts near it would drop every other character without a word.
Here every solid part of the drawing (its lines with the areas they enclose) that covers at least
:data:`CHARACTER_FRACTION` of the page is kept, wherever it is on the page: the threshold is
relative to the page, not to the largest drawing, so a small sun beside a big house is a character
while paper grain, dust and stray pencil dots (a few pixels to a few dozen at the working height)
are not. Parts whose boxes come within :data:`JOIN_GAP` of the page height of each other (a halo
above a head, a detached hand) form one character.

Pure numpy / scipy.ndimage.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

__all__ = ["CHARACTER_FRACTION", "JOIN_GAP", "significant_parts", "group_characters"]

#: A drawn part covering this fraction of the page or more is a character (or a piece of one);
#: smaller ones are specks. At the 600-px working height (600 x 450 to 600 x 800) that is 540-960
#: px, a disc of 13-17 px radius: a child's smallest sun is well above it, grain and dots far below.
CHARACTER_FRACTION = 0.002
#: Parts whose bounding boxes are closer than this fraction of the page height belong to one
#: character.
JOIN_GAP = 0.04


def significant_parts(labels, n=None, *, fraction=CHARACTER_FRACTION) -> np.ndarray:
    """Which labelled parts are large enough to be characters.

    Parameters
    ----------
    labels : (H, W) int
        Connected parts of the solid drawing, 0 the paper (``scipy.ndimage.label``).
    n : int, optional
        The number of labels (default ``labels.max()``).
    fraction : float
        Smallest part, as a fraction of the page's pixels.

    Returns
    -------
    keep : (n + 1,) bool
        ``keep[i]`` for label ``i`` (``keep[0]`` is False).
    """
    labels = np.asarray(labels)
    n = int(labels.max()) if n is None else int(n)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    keep = sizes >= float(fraction) * labels.size
    keep[0] = False
    return keep


def group_characters(mask, *, gap=JOIN_GAP) -> tuple:
    """The characters of a drawing's silhouette: its parts, those close together joined.

    Parameters
    ----------
    mask : (H, W) bool
        The drawing's silhouette (every kept part).
    gap : float
        Parts whose boxes are nearer than ``gap`` x the page height are one character.

    Returns
    -------
    labels : (H, W) int32
        0 off the drawing, else the character, numbered 1.. from the largest.
    count : int
    """
    mask = np.asarray(mask, bool)
    lab, n = ndi.label(mask, structure=np.ones((3, 3), bool))
    if n == 0:
        return np.zeros(mask.shape, np.int32), 0
    boxes = ndi.find_objects(lab)
    d = float(gap) * mask.shape[0]
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            a, b = boxes[i], boxes[j]
            dy = max(a[0].start - b[0].stop, b[0].start - a[0].stop, 0)
            dx = max(a[1].start - b[1].stop, b[1].start - a[1].stop, 0)
            if np.hypot(dx, dy) < d:
                parent[find(i)] = find(j)
    roots = np.array([find(i) for i in range(n)])
    sizes = np.bincount(lab.ravel(), minlength=n + 1)[1:]
    total = np.bincount(roots, weights=sizes, minlength=n)
    order = [r for r in np.argsort(-total, kind="stable") if total[r] > 0]
    number = np.zeros(n, np.int32)
    for k, r in enumerate(order, start=1):
        number[roots == r] = k
    lut = np.concatenate([[0], number]).astype(np.int32)
    return lut[lab], len(order)
