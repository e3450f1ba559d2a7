"""Several characters on one sheet: each is kept (wherever it is), specks are not, parts close
together are one character; over generated sheets of 1-4 characters with specks."""
from __future__ import annotations

import numpy as np
import pytest
from skimage.draw import disk, ellipse

from creator_nb.algorithms.photo.characters import CHARACTER_FRACTION, group_characters, significant_parts
from creator_nb.algorithms.photo.foreground import character_mask

H, W = 600, 800


def sheet(n_chars, seed, *, specks=120, line=5):
    """A page with ``n_chars`` outlined, filled cartoon characters (body and head; some small, like a
    sun beside a house) in separate cells of the page, and ``specks`` dark dots of 1-4 px radius.

    Returns the RGB picture and the characters' true masks (the lines included)."""
    rng = np.random.default_rng(seed)
    img = np.full((H, W, 3), (246, 243, 236), float)
    cells = [(r, c) for r in range(2) for c in range(2)]
    rng.shuffle(cells)
    truth = []
    for k in range(n_chars):
        r, c = cells[k]
        cy, cx = (r + 0.5) * H / 2 + rng.uniform(-30, 30), (c + 0.5) * W / 2 + rng.uniform(-40, 40)
        s = rng.uniform(0.35, 1.0)            # some are small: a sun beside a house
        body = (cy + 40 * s, cx, 80 * s, 60 * s)
        head = (cy - 60 * s, cx, 40 * s)
        m = np.zeros((H, W), bool)
        for (kind, p), col in (((0, body), rng.integers(60, 230, 3)), ((1, head), rng.integers(60, 230, 3))):
            outer = np.zeros((H, W), bool)
            inner = np.zeros((H, W), bool)
            if kind == 0:
                outer[ellipse(p[0], p[1], p[2] + line / 2, p[3] + line / 2, shape=(H, W))] = True
                inner[ellipse(p[0], p[1], p[2] - line / 2, p[3] - line / 2, shape=(H, W))] = True
            else:
                outer[disk(p[:2], p[2] + line / 2, shape=(H, W))] = True
                inner[disk(p[:2], p[2] - line / 2, shape=(H, W))] = True
            img[inner] = col
            img[outer & ~inner] = (25, 22, 20)
            m |= outer
        truth.append(m)
    taken = np.any(truth, axis=0) if truth else np.zeros((H, W), bool)
    for _ in range(specks):
        y, x, r = rng.uniform(0, H), rng.uniform(0, W), rng.uniform(1, 4)
        rr, cc = disk((y, x), r, shape=(H, W))
        keep = ~taken[rr, cc]
        img[rr[keep], cc[keep]] = (40, 40, 45)
    img += rng.normal(0, 4, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8), truth


@pytest.mark.parametrize("seed", range(12))
def test_every_character_is_kept_and_no_speck(seed):
    n = 1 + seed % 4
    rgb, truth = sheet(n, seed)
    mask, _ = character_mask(rgb)
    labels, count = group_characters(mask)
    assert count == n
    for t in truth:                            # each true character is one found character
        found = np.unique(labels[t & mask])
        found = found[found > 0]
        assert len(found) == 1 and (labels == found[0])[t].mean() > 0.9
    assert not (mask & ~np.any(truth, axis=0)).sum() > 0.02 * mask.sum()   # specks stay out


def test_the_threshold_is_relative_to_the_page():
    lab = np.zeros((100, 200), int)
    lab[:5, :5] = 1                            # 25 px of 20 000: a speck
    lab[50:70, 50:70] = 2                      # 400 px: a character
    keep = significant_parts(lab)
    assert keep.tolist() == [False, False, True]
    big = np.kron(lab, np.ones((3, 3), int))   # the same page photographed larger
    assert significant_parts(big).tolist() == keep.tolist()
    assert CHARACTER_FRACTION * H * W > np.pi * 4 ** 2 * 10   # far above the largest speck


def test_parts_close_together_are_one_character_numbered_by_size():
    m = np.zeros((200, 300), bool)
    m[20:60, 20:60] = True                     # a head
    m[62:120, 25:55] = True                    # its body, 2 px below: one character
    m[30:50, 200:220] = True                   # a small sun far away
    labels, count = group_characters(m)
    assert count == 2
    assert labels[30, 30] == labels[100, 40] == 1 and labels[40, 210] == 2
    assert group_characters(np.zeros((5, 5), bool))[1] == 0


@pytest.mark.parametrize("n, seed", [(1, 100), (2, 101), (3, 102), (4, 103)])
def test_from_drawing_makes_models_of_every_character_and_says_how_many(n, seed):
    from creator_nb.pipelines.photo.drawing import characters_of, from_drawing
    rgb, truth = sheet(n, seed)
    with pytest.warns(UserWarning) if n > 1 else _nothing():
        result = from_drawing(rgb)
    chars = characters_of(result.models)
    assert len(chars) == n and sorted(i for ix in chars.values() for i in ix) == list(range(len(result.models)))
    if n > 1:
        assert any(f"{n} characters" in w for w in result.warnings)


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
