"""Outline gaps (algorithms/photo/gaps): narrow ones closed, wider ones reported, strokes left alone.

Drawn here as exact ink masks (skimage.draw), so what holds is the geometry of the rule, over
rings of any size, line width and gap, not one photo.
"""
import numpy as np
from hypothesis import given, settings, strategies as st
from scipy import ndimage as ndi
from skimage.draw import line

from creator_nb.algorithms.photo import gaps as G
from creator_nb.algorithms.photo.masks import dilate, erode

SHAPE = (480, 560)


def ring(r, width, gaps_deg, centre=(240, 280), start=0.0):
    """(ink, inside): a ring of radius ``r`` with openings of the given angles, spread evenly."""
    yy, xx = np.mgrid[:SHAPE[0], :SHAPE[1]]
    rad = np.hypot(yy - centre[0], xx - centre[1])
    ang = np.rad2deg(np.arctan2(yy - centre[0], xx - centre[1])) % 360
    ink = np.abs(rad - r) <= width / 2
    for k, g in enumerate(gaps_deg):
        mid = (start + 360 * k / len(gaps_deg)) % 360
        ink &= np.abs((ang - mid + 180) % 360 - 180) > g / 2
    return ink, rad <= r + width / 2


def strokes(segments, width):
    ink = np.zeros(SHAPE, bool)
    for (r0, c0), (r1, c1) in segments:
        rr, cc = line(int(r0), int(c0), int(r1), int(c1))
        ink[rr, cc] = True
    return dilate(ink, max(width // 2, 0))


def closed_shape(ink, links, bridge=4):
    """What the silhouette's fill makes of the ink and the links (as foreground.character_mask)."""
    return erode(ndi.binary_fill_holes(dilate(ink, bridge) | links), bridge) | ink


def chord(r, deg):
    return 2 * r * np.sin(np.deg2rad(deg) / 2)


@settings(max_examples=25, deadline=None)
@given(r=st.floats(100, 200), width=st.integers(2, 9), frac=st.floats(0.03, 0.09), start=st.floats(0, 360))
def test_a_gap_narrow_next_to_its_shape_is_closed(r, width, frac, start):
    # the gap between the (butt) line ends is frac of the ring's size, and wider than the silhouette's
    # bridge closes by itself (12 px)
    gap = max(frac * (2 * r + width), 12.0)
    deg = np.rad2deg(2 * np.arcsin(gap / (2 * r)))
    ink, inside = ring(r, width, [deg], start=start)
    links, gaps = G.outline_gaps(ink, bridge=4)
    filled = closed_shape(ink, links)
    assert filled[inside].mean() > 0.97
    assert (filled & ~dilate(inside, 4)).sum() == 0       # the link stays on the line
    assert [g.closed for g in gaps] == ([True] if gap > 16 else [True] * len(gaps))   # or the bridge did it
    if gaps:
        g = gaps[0]
        true_mid = np.array([280 + r * np.cos(np.deg2rad(start)), 240 + r * np.sin(np.deg2rad(start))])
        assert np.hypot(*(np.array(g.where) - true_mid)) < max(0.1 * r, width + 6)
        assert abs(g.width - gap) < 3


@settings(max_examples=25, deadline=None)
@given(r=st.floats(80, 200), width=st.integers(2, 9), deg=st.floats(25, 45), start=st.floats(0, 360))
def test_a_wider_gap_of_a_nearly_closed_outline_is_reported_not_closed(r, width, deg, start):
    ink, inside = ring(r, width, [deg], start=start)
    links, gaps = G.outline_gaps(ink, bridge=4, min_room=100)
    assert not links.any()
    assert len(gaps) == 1 and not gaps[0].closed
    true_mid = np.array([280 + r * np.cos(np.deg2rad(start)), 240 + r * np.sin(np.deg2rad(start))])
    assert np.hypot(*(np.array(gaps[0].where) - true_mid)) < 0.1 * r + width + 4
    assert gaps[0].room_area > 0.8 * np.pi * (r - width) ** 2


@settings(max_examples=15, deadline=None)
@given(r=st.floats(80, 200), width=st.integers(2, 6), deg=st.floats(130, 240), start=st.floats(0, 360))
def test_a_c_or_a_u_is_a_stroke(r, width, deg, start):
    ink, _ = ring(r, width, [deg], start=start)
    links, gaps = G.outline_gaps(ink, bridge=4, min_room=100)
    assert not links.any() and gaps == []


def test_an_outline_broken_twice_is_closed_at_both_gaps():
    ink, inside = ring(150, 4, [6, 7], start=30)
    links, gaps = G.outline_gaps(ink, bridge=2)
    assert sum(g.closed for g in gaps) == 2
    assert closed_shape(ink, links, 2)[inside].mean() > 0.97


@settings(max_examples=20, deadline=None)
@given(n=st.integers(3, 6), width=st.integers(2, 7), a0=st.floats(0, np.pi), length=st.floats(120, 220))
def test_crossing_strokes_enclose_nothing(n, width, a0, length):
    segs = [((240 - length * np.sin(a), 280 - length * np.cos(a)), (240 + length * np.sin(a), 280 + length * np.cos(a)))
            for a in a0 + np.arange(n) * np.pi / n]
    links, gaps = G.outline_gaps(strokes(segs, width), bridge=4, min_room=100)
    assert not links.any() and gaps == []


@settings(max_examples=15, deadline=None)
@given(spacing=st.floats(18, 45), turns=st.floats(1.5, 3.5), width=st.integers(2, 6), phase=st.floats(0, 6.3))
def test_a_spiral_stays_a_line(spacing, turns, width, phase):
    t = np.linspace(0, 2 * np.pi * turns, 1500)
    rad = 12 + spacing * t / (2 * np.pi)
    P = np.column_stack([240 + rad * np.sin(t + phase), 280 + rad * np.cos(t + phase)])
    P = P[(P[:, 0] > 2) & (P[:, 0] < SHAPE[0] - 3) & (P[:, 1] > 2) & (P[:, 1] < SHAPE[1] - 3)]
    links, gaps = G.outline_gaps(strokes(list(zip(P[:-1], P[1:])), width), bridge=4, min_room=100)
    assert not links.any() and gaps == []


@settings(max_examples=15, deadline=None)
@given(arm=st.floats(60, 110), drop=st.floats(-40, 60), leg=st.floats(30, 70), width=st.integers(2, 6))
def test_a_stick_figure_stays_lines(arm, drop, leg, width):
    head_ink, _ = ring(30, width, [], centre=(90, 280))
    neck, hip, sh = (120, 280), (300, 282), (150, 280)
    segs = [(neck, hip)]
    for side in (-1, 1):
        segs.append((sh, (sh[0] + drop, sh[1] + side * arm)))
        segs.append((hip, (hip[0] + 150, hip[1] + side * leg)))
    links, gaps = G.outline_gaps(head_ink | strokes(segs, width), bridge=4, min_room=100)
    assert not links.any() and gaps == []


def test_no_ink_and_zero_fraction_do_nothing():
    links, gaps = G.outline_gaps(np.zeros(SHAPE, bool))
    assert not links.any() and gaps == []
    ink, _ = ring(150, 4, [8])
    links, gaps = G.outline_gaps(ink, close_fraction=0)
    assert not links.any() and gaps == []
