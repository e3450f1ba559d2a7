"""The character's silhouette in a photo of a paper drawing: every enclosed area, the lines, open strokes.

:func:`animated_drawings_mask` is the segmentation of Smith et al., "A Method for Animating
Children's Drawings of the Human Figure" (AnimatedDrawings, ACM TOG 2023), redone with
scikit-image: an adaptive mean threshold of the darkest colour channel, a morphological
closing and a dilation (3x3, two iterations each), a fill from the picture's border, and the
largest component. It is the reference the benchmark compares against.

:func:`ink_map` and :func:`character_mask` are the same idea made robust for the default
pipeline: the threshold works on a slightly smoothed darkest channel with a contrast floor
scaled to the paper's noise (pencil, blue ball pen, crayon, marker all darken the darkest
channel), the dilation that bridges gaps is taken back after the fill (so lines keep their
width and stick limbs stay thin), and separate parts near the main one (a halo, a detached
hand) are kept, as is every other character on the sheet (any part of a page-relative size,
:mod:`.characters`; specks are not). A page with no drawing, pure noise, or a blurred photo raises
:class:`~creator_nb.algorithms.photo.masks.SegmentationFailure`.

Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.filters import threshold_local
from skimage.morphology import closing, dilation, footprint_rectangle

from creator_nb.algorithms.photo.masks import SegmentationFailure, close, dilate, erode, fill_holes
from creator_nb.algorithms.photo.characters import CHARACTER_FRACTION, significant_parts
from creator_nb.algorithms.photo.gaps import CLOSE_FRACTION, outline_gaps

__all__ = ["darkest_channel", "animated_drawings_mask", "ink_map", "character_mask", "blur_ratio",
           "check_sharp", "NOT_A_DRAWING", "BLUR_LIMIT"]

#: :func:`blur_ratio` above this means a blurred photo (about a 4-5 px blur at 600 px high;
#: sharp photos of pencil, pen, marker and crayon measure 0.3-0.6).
BLUR_LIMIT = 0.86

#: Failure hint shared by the "no drawing here" cases.
NOT_A_DRAWING = ("Photograph a drawing on plain paper, filling most of the picture, in even light; "
                 "draw with a pencil or pen that shows clearly.")


def darkest_channel(rgb):
    """(H, W) uint8: the minimum over R, G, B (dark for any ink colour, bright for paper)."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] < 3 or min(rgb.shape[:2]) < 8:
        raise SegmentationFailure(f"Segmentation needs an (H, W, 3) RGB picture, got shape {rgb.shape}.",
                                  hint="Load the picture with creator_nb.io.image.load_drawing first.")
    return np.minimum(np.minimum(rgb[..., 0], rgb[..., 1]), rgb[..., 2])


def blur_ratio(rgb):
    """How blurred the strongest edges are: peak gradient at a 2.5-px scale over that at 1 px.

    A step edge blurred by ``s`` px gives ``sqrt(s^2 + 1) / sqrt(s^2 + 6.25)``: 0.4 sharp,
    near 1 for a strong blur (the 99.5th percentiles of ``gaussian_gradient_magnitude`` of
    the darkest channel).
    """
    g = darkest_channel(rgb).astype(np.float32)
    a = np.percentile(ndi.gaussian_gradient_magnitude(g, 1.0), 99.5)
    b = np.percentile(ndi.gaussian_gradient_magnitude(g, 2.5), 99.5)
    return float(b / max(a, 1e-3))


def check_sharp(rgb, limit=BLUR_LIMIT):
    """Raise SegmentationFailure when the photo is blurred (:func:`blur_ratio` above ``limit``)."""
    r = blur_ratio(rgb)
    if r > limit:
        raise SegmentationFailure(
            f"The photo is too blurred to find the lines (edge blur ratio {r:.2f}, sharp photos are below {limit}).",
            hint="Hold the camera steady, let it focus on the paper (tap the screen), and take the photo again.")
    return r


def _square(radius):
    return footprint_rectangle((2 * radius + 1, 2 * radius + 1))


def _largest(mask):
    lab, n = ndi.label(mask, structure=np.ones((3, 3), bool))
    if n == 0:
        return mask.copy()
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    return lab == int(np.argmax(sizes))


def animated_drawings_mask(rgb, *, block_size=115, offset=8, close_radius=2, dilate_radius=2):
    """AnimatedDrawings' character mask, redone with scikit-image.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The drawing (AnimatedDrawings runs it on the character's bounding-box crop).
    block_size : int
        Adaptive-threshold window (odd), px.
    offset : float
        A pixel is ink when its darkest channel is at least ``offset`` levels below the window mean.
    close_radius, dilate_radius : int
        Square radii of the closing and the dilation (3x3 applied twice = radius 2).

    Returns
    -------
    (H, W) bool
        The largest border-unreachable component (empty when there is no ink).
    """
    g = darkest_channel(rgb).astype(np.float64)
    t = threshold_local(g, block_size, method="mean", offset=offset, mode="nearest")
    ink = g <= t
    ink = closing(ink, _square(close_radius))
    ink = dilation(ink, _square(dilate_radius))
    return fill_holes(_largest(fill_holes(ink)))


def ink_map(rgb, *, block_size=None, contrast=None, smooth=1.0):
    """Pixels darker than the paper around them: the drawn lines and fills.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
    block_size : int, optional
        Adaptive-threshold window (default: a twentieth of the picture height, odd, as
        MagicToon's; small enough that soft shadows and uneven light stay below the contrast).
    contrast : float, optional
        Levels (0-255) below the local mean that count as ink (default: 8, raised on noisy
        paper to four times the noise level of the darkest channel).
    smooth : float
        Gaussian sigma (px) applied before the threshold (paper grain, JPEG blocks).

    Returns
    -------
    ink : (H, W) bool
    contrast : float
        The contrast threshold used.
    """
    g = darkest_channel(rgb).astype(np.float32)
    h = g.shape[0]
    if block_size is None:
        block_size = max(15, int(h / 20) | 1)
    block_size = int(block_size) | 1
    gs = ndi.gaussian_filter(g, smooth) if smooth > 0 else g
    if contrast is None:
        # the paper's noise: median absolute difference between neighbours on the smoothed channel
        noise = float(np.median(np.abs(np.diff(gs[::2], axis=1)))) * 1.4826 / np.sqrt(2)
        contrast = max(8.0, 4.0 * noise)
    mean = ndi.uniform_filter(gs, block_size, mode="nearest")
    # the smoothed map finds the lines; the pixel itself must be dark too (no halo from the smoothing)
    return (gs <= mean - contrast) & (g <= mean - 0.5 * contrast), float(contrast)


def character_mask(rgb, *, block_size=None, contrast=None, bridge=4, close_radius=1,
                   min_fraction=0.002, keep_near=0.25, keep_fraction=0.02, character_fraction=CHARACTER_FRACTION,
                   gap_fraction=CLOSE_FRACTION, return_gaps=False):
    """The character as a person sees it: enclosed areas, the lines and open strokes.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The drawing at the working height (600 px).
    block_size, contrast : optional
        See :func:`ink_map`.
    bridge : int
        Gaps in the outline up to about ``2 * bridge`` px are closed for the fill; the
        bridge is taken back afterwards, so lines keep their drawn width.
    gap_fraction : float
        Wider gaps, up to this fraction of the size of the shape they open and narrow next to
        the area they open onto, are closed by linking the open line's end to the line across
        (:func:`.gaps.outline_gaps`); 0 closes none.
    return_gaps : bool
        Also return the gaps (:class:`.gaps.Gap`: the closed ones and those too wide to close).
    close_radius : int
        Radius of the closing that joins broken pencil grain before anything else.
    min_fraction : float
        A drawing smaller than this fraction of the picture is not a drawing.
    keep_near, keep_fraction : float
        Besides the largest part, keep parts within ``keep_near`` x the picture height of it
        and of at least ``keep_fraction`` of its area (a halo above a head, a detached hand),
        unless they run off the picture (the table or the paper's edge).
    character_fraction : float
        Every other part of at least this fraction of the picture is kept too, wherever it is:
        another character on the sheet (:mod:`.characters`; specks are smaller).

    Returns
    -------
    mask : (H, W) bool
    ink : (H, W) bool
        The ink map after the small closing (the lines, inside ``mask``).
    gaps : list of Gap
        Only with ``return_gaps``: the outline's gaps on the kept drawing, in ``(x, y)`` px.

    Raises
    ------
    SegmentationFailure
        Blank page, no drawing, pure noise, a blurred photo.
    """
    ink, contrast = ink_map(rgb, block_size=block_size, contrast=contrast)
    h, w = ink.shape
    n_px = h * w
    if ink.sum() < 0.5 * min_fraction * n_px:
        raise SegmentationFailure(
            "No drawing was found: the page looks blank or the lines are too faint.",
            hint="Draw with a darker pencil or a pen, press harder, and photograph the drawing in even light.")
    ink = close(ink, close_radius)
    # drop specks (paper grain, JPEG noise) before bridging so they cannot join up
    lab, n = ndi.label(ink, structure=np.ones((3, 3), bool))
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    speck = max(12, int(2e-5 * n_px))
    keep = sizes >= speck
    keep[0] = False
    n_kept = int(keep.sum())
    in_specks = int(sizes[~keep].sum())
    if (n > 400 and in_specks > 0.5 * sizes.sum()) or (n_kept > 400 and sizes[keep].max() < 0.02 * n_px):
        raise SegmentationFailure(
            f"The picture looks like noise or texture ({n} separate specks), not a drawing.",
            hint=NOT_A_DRAWING)
    ink = keep[lab]
    # gaps wider than the bridge: linked across where they are narrow next to the area they close
    links, gaps = outline_gaps(ink, bridge=bridge, close_fraction=gap_fraction, min_room=character_fraction * n_px)
    p = bridge + 1
    # bridge the gaps, fill, take the bridge back (what the dilation added outside the enclosed areas)
    solid = erode(fill_holes(dilate(np.pad(ink, p), bridge) | np.pad(links, p)), bridge)[p:-p, p:-p] | ink
    lab, n = ndi.label(solid, structure=np.ones((3, 3), bool))
    if n == 0:
        raise SegmentationFailure("No drawing was found.", hint=NOT_A_DRAWING)
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    main = int(np.argmax(sizes))
    if sizes[main] < min_fraction * n_px:
        raise SegmentationFailure(
            f"The largest drawn part covers only {100 * sizes[main] / n_px:.2f} % of the picture.",
            hint="Photograph the drawing closer, so it fills most of the picture. " + NOT_A_DRAWING)
    # every part near the main one (its box within keep_near x h of the main box) and not a speck
    boxes = ndi.find_objects(lab)
    mb, d = boxes[main - 1], keep_near * h
    ok = np.zeros(n + 1, bool)
    for i, b in enumerate(boxes, start=1):
        ok[i] = (b[0].start < mb[0].stop + d and b[0].stop > mb[0].start - d
                 and b[1].start < mb[1].stop + d and b[1].stop > mb[1].start - d)
    ok &= sizes >= keep_fraction * sizes[main]
    # and every other character on the sheet, wherever it is (a sun beside the house): a part of
    # at least a page-relative size (specks stay out)
    ok |= significant_parts(lab, n, fraction=character_fraction)
    ok[0] = False
    ok[main] = True
    border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    border = border[border > 0]
    if int(ok[border].sum()) >= 3:
        raise SegmentationFailure(
            f"{int(ok[border].sum())} separate patterns run off the picture's edges: this looks like a "
            "texture or a photo of something other than a drawing on paper.", hint=NOT_A_DRAWING)
    # besides the main part, what runs off the picture is the table, the paper's edge or a shadow
    ok[border] = False
    ok[main] = True
    mask = ok[lab]
    if not return_gaps:
        return mask, ink & mask
    near = dilate(mask, bridge + 2)      # the gap's end lies on the kept drawing's (bridged) lines
    on = [g for g in gaps if near[int(round(g.end[1])), int(round(g.end[0]))]]
    return mask, ink & mask, on
