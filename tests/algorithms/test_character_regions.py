"""Regions with their outlines and open strokes as attached parts (character_regions)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from skimage.draw import disk, line

from creator_nb.algorithms.photo import character_regions as C
from creator_nb.algorithms.photo.masks import label_map


def _figure(width=3):
    """A drawn ring (the head) with a stick arm: silhouette, ink, the region inside the ring."""
    ink = np.zeros((200, 240), bool)
    outer, inner = np.zeros_like(ink), np.zeros_like(ink)
    outer[disk((100, 100), 50 + width / 2, shape=ink.shape)] = True
    inner[disk((100, 100), 50 - width / 2, shape=ink.shape)] = True
    ink |= outer & ~inner
    for d in range(-(width // 2), width - width // 2):
        rr, cc = line(100 + d, 150, 60 + d, 230)
        ink[rr, cc] = True
    fg = ink | inner
    return fg, ink, [inner & ~ink]


@settings(max_examples=10, deadline=None)
@given(st.integers(2, 6))
def test_outline_joins_its_region_and_the_stroke_is_an_attached_part(width):
    fg, ink, regions = _figure(width)
    masks, kinds, w = C.split_character(fg, ink, regions, min_area=50, region_fraction=0)
    assert kinds == ["region", "part"]
    assert abs(w - width) <= 1.5
    lab = label_map(masks, fg.shape)
    assert ((lab > 0) == fg).all()                     # every pixel of the character is modelled
    ring = ink & (np.hypot(*np.mgrid[:200, :240] - np.array([100, 100])[:, None, None]) < 60)
    assert masks[0][ring].mean() > 0.95                # the outline belongs to the head
    assert (masks[1] & masks[0]).any()                 # the arm overlaps the head: attached
    assert masks[1][80, 190] and masks[1][61, 228]     # and lies along the stroke


def test_line_width_ignores_fills():
    ink = np.zeros((200, 200), bool)
    ink[20:23, 10:190] = True
    ink[40:43, 10:190] = True
    ink[100:160, 100:160] = True                       # a filled patch
    assert C.line_width(ink) == pytest.approx(3, abs=1)


def test_areas_the_ink_encloses_become_regions_without_magictoon_regions():
    fg, ink, _ = _figure(3)
    masks, kinds, _ = C.split_character(fg, ink, [], min_area=50, region_fraction=0)
    assert kinds == ["region", "part"]
