"""From a photo: outlines with a gap (creator_nb.testsets.gapped_outlines), in pencil, pen and crayon.

What a person expects, for every shape, tool and gap drawn: a gap small next to the drawing is closed
and the model is the filled shape; a wider one is said, with where it is (the photo is refused, as
MagicToon's pipeline does, when the open outline is most of the drawing; a warning when it is one
part); open stroke drawings (a stick figure, a spiral, crossing strokes, a zigzag, a C, a looping
line) have no gap and stay lines.
"""
import itertools
import warnings

import numpy as np
import pytest
from PIL import Image, ImageDraw
from scipy import ndimage as ndi

from creator_nb.algorithms.photo.gaps import CLOSE_FRACTION
from creator_nb.errors import OpenOutlineError
from creator_nb.pipelines.photo.drawing import from_drawing
from creator_nb.testsets import gapped_outlines as T

CASES = list(itertools.product(T.SHAPES, sorted(T.STYLES)))


def _fraction(seed, lo, hi):
    return float(np.random.default_rng(seed).uniform(lo, hi))


def _run(jpeg):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = from_drawing(jpeg)
    return r, [str(w.message) for w in caught]


# gaps from 1.5 % to 8 % of the drawing's size (CLOSE_FRACTION is 12 %): closed
@pytest.mark.parametrize("k,shape,style", [(k, *c) for k, c in enumerate(CASES)])
def test_a_small_gap_is_closed_and_the_model_is_the_shape(k, shape, style):
    p = T.gapped(shape, k, gap=_fraction(k, 0.015, 0.08), style=style)
    assert p.gap < 0.09 * p.size
    r, said = _run(p.jpeg)
    cover = (r.foreground & p.mask).sum() / p.mask.sum()
    assert cover >= 0.9, (p.name, cover)
    extra = (r.foreground & ~ndi.binary_dilation(p.mask, iterations=3)).sum() / p.mask.sum()
    assert extra < 0.05, (p.name, extra)
    assert r.kinds[0] == "region"
    assert not any("not closed" in s for s in said)


# gaps from 18 % to 30 % of the drawing's size, at most 0.42 of the shape's width: said, with where
@pytest.mark.parametrize("k,shape,style", [(k, *c) for k, c in enumerate(CASES)])
def test_a_wide_gap_is_said_with_where_it_is(k, shape, style):
    p = T.gapped(shape, 100 + k, gap=_fraction(100 + k, 0.18, 0.3), style=style)
    assert CLOSE_FRACTION * p.size < p.gap <= 0.42 * p.inscribed
    with pytest.raises(OpenOutlineError, match="not closed near") as e:
        _run(p.jpeg)
    assert "Close the outline near" in e.value.hint
    assert np.hypot(*np.subtract(e.value.where, p.where)) < 0.06 * p.size, (e.value.where, p.where)


@pytest.mark.parametrize("kind,style", list(itertools.product(T.STROKES, sorted(T.STYLES))))
def test_open_stroke_drawings_stay_lines(kind, style):
    p = T.strokes(kind, 3, style=style)
    r, said = _run(p.jpeg)
    assert r.segmentation.outline_gaps == []             # nothing linked: the same as without gap closing
    assert not any("gap" in s for s in said)
    cover = (r.foreground & p.mask).sum() / p.mask.sum()
    assert cover >= 0.9, (p.name, cover)
    # nothing filled in: what is added lies along the lines
    far = ndi.distance_transform_edt(~p.mask)[r.foreground]
    assert far.max(initial=0) <= 6, (p.name, far.max())


def test_a_wide_gap_in_one_part_is_a_warning_that_says_where():
    im = Image.new("RGB", (800, 600), (244, 241, 234))
    d = ImageDraw.Draw(im)
    d.ellipse((200, 220, 600, 560), outline=(30, 30, 34), width=5)        # the body, closed
    d.arc((330, 60, 470, 200), 295, 245, fill=(30, 30, 34), width=5)       # the head, open at its top (50 degrees)
    r, said = _run(np.asarray(im))
    note = [s for s in said if "not closed near" in s]
    assert len(note) == 1 and "thin line" in note[0]
    x, y = (float(v) for v in note[0].split("not closed near (")[1].split(")")[0].split(","))
    assert abs(x - 400) < 25 and abs(y - 60) < 25
    assert r.foreground[300:500, 250:550].all()                           # the body is modelled filled
