"""Built-in example drawings, made procedurally (fixed seed), so the app opens on something."""
from __future__ import annotations

import numpy as np

from creator_nb.model.scene import Stroke

__all__ = ["example_strokes", "EXAMPLES", "ellipse", "star"]


def ellipse(cx, cy, rx, ry, n=90, start=0.0, wobble=0.0, rng=None, turns=1.0):
    """Points of a hand-drawn-looking ellipse, (n, 2) canvas pixels."""
    t = start + np.linspace(0.0, 2 * np.pi * turns, n, endpoint=False)
    r = 1.0
    if wobble and rng is not None:
        phase = rng.uniform(0, 2 * np.pi, 3)
        r = 1.0 + wobble * (np.sin(3 * t + phase[0]) + 0.5 * np.sin(5 * t + phase[1])
                            + 0.25 * np.sin(7 * t + phase[2])) / 1.75
    return np.column_stack([cx + rx * r * np.cos(t), cy + ry * r * np.sin(t)])


def star(cx, cy, r_out, r_in, points=5, n_per_edge=8, rotation=-np.pi / 2):
    """A star outline, (2 * points * n_per_edge, 2) canvas pixels."""
    ang = rotation + np.arange(2 * points) * np.pi / points
    rad = np.where(np.arange(2 * points) % 2 == 0, r_out, r_in)
    corners = np.column_stack([cx + rad * np.cos(ang), cy + rad * np.sin(ang)])
    nxt = np.roll(corners, -1, axis=0)
    s = np.linspace(0, 1, n_per_edge, endpoint=False)[:, None, None]
    return (corners[None] * (1 - s) + nxt[None] * s).transpose(1, 0, 2).reshape(-1, 2)


def _bear(rng, parts=True):
    """The bear; with ``parts`` its arms and feet are parts drawn in front of the body (Monster Mash)."""
    ink = "#3b2a1e"
    arm_r, arm_l, foot_r, foot_l = (1, 2, 3, 4) if parts else (0, 0, 0, 0)
    strokes = [
        Stroke(ellipse(300, 290, 105, 120, 110, wobble=0.02, rng=rng), ink, 5),     # body
        Stroke(ellipse(300, 150, 78, 70, 100, wobble=0.02, rng=rng), ink, 5),       # head
        Stroke(ellipse(240, 88, 28, 26, 50, wobble=0.03, rng=rng), ink, 5),         # ears
        Stroke(ellipse(360, 88, 28, 26, 50, wobble=0.03, rng=rng), ink, 5),
        Stroke(ellipse(200, 270, 30, 58, 60, wobble=0.03, rng=rng, start=0.3), ink, 5, part=arm_r),  # arms
        Stroke(ellipse(400, 270, 30, 58, 60, wobble=0.03, rng=rng, start=0.3), ink, 5, part=arm_l),
        Stroke(ellipse(245, 400, 42, 28, 60, wobble=0.03, rng=rng), ink, 5, part=foot_r),        # feet
        Stroke(ellipse(355, 400, 42, 28, 60, wobble=0.03, rng=rng), ink, 5, part=foot_l),
    ]
    fills = [((300, 300), "#c98b52", 0), ((300, 160), "#d99a5e", 0), ((240, 84), "#e8a0a8", 0),
             ((360, 84), "#e8a0a8", 0), ((190, 270), "#b87a45", arm_r), ((410, 270), "#b87a45", arm_l),
             ((240, 410), "#8c5a33", foot_r), ((360, 410), "#8c5a33", foot_l),
             # the lens-shaped overlaps between parts
             ((300, 200), "#d99a5e", 0), ((214, 270), "#b87a45", arm_r), ((386, 270), "#b87a45", arm_l),
             ((245, 383), "#8c5a33", foot_r), ((355, 383), "#8c5a33", foot_l), ((252, 104), "#e8a0a8", 0),
             ((348, 104), "#e8a0a8", 0)]
    if parts:   # the arms no longer close the gaps at the ends of the body's outline: close every outline
        strokes = [Stroke(np.vstack([s.points, s.points[:1]]), s.color, s.width, part=s.part) for s in strokes]
    strokes += [Stroke([p], c, 1, tool="fill", part=k) for p, c, k in fills]
    strokes += [
        Stroke(ellipse(300, 300, 55, 65, 60), "#f3dcc0", 3),                        # belly
        Stroke([(300, 300)], "#f3dcc0", 1, tool="fill"),
        Stroke(ellipse(272, 140, 7, 9, 16), "#111111", 4),                          # eyes
        Stroke(ellipse(328, 140, 7, 9, 16), "#111111", 4),
        Stroke([(272, 140)], "#111111", 1, tool="fill"),
        Stroke([(328, 140)], "#111111", 1, tool="fill"),
        Stroke(ellipse(300, 172, 12, 8, 20), "#2a1a10", 4),                         # nose
        Stroke([(300, 172)], "#2a1a10", 1, tool="fill"),
    ]
    return strokes


def _fish(rng):
    ink = "#1d3557"
    body = ellipse(280, 225, 150, 85, 120, wobble=0.015, rng=rng)
    tail = np.array([(400, 225), (520, 140), (500, 225), (520, 310)], float)
    tail = np.vstack([np.linspace(tail[i], tail[(i + 1) % 4], 15, endpoint=False) for i in range(4)] + [tail[:1]])
    return [
        Stroke(body, ink, 5), Stroke(tail, ink, 5),
        Stroke([(280, 225)], "#f4a261", 1, tool="fill"), Stroke([(480, 225)], "#e76f51", 1, tool="fill"),
        Stroke(ellipse(190, 205, 10, 10, 20), ink, 4), Stroke([(190, 205)], ink, 1, tool="fill"),
    ]


def _star(rng):
    outline = star(300, 230, 190, 85)
    return [Stroke(np.vstack([outline, outline[:1]]), "#6a4c93", 5),
            Stroke([(300, 230)], "#ffca3a", 1, tool="fill")]


EXAMPLES = {"bear": _bear, "fish": _fish, "star": _star}


def example_strokes(name: str = "bear", seed: int = 7, parts: bool = True):
    """Strokes of a built-in example drawing on a 600 x 450 canvas.

    Parameters
    ----------
    name : {'bear', 'fish', 'star'}
    seed : int
        Seed of the hand-drawn wobble.
    parts : bool
        The bear's arms and feet as parts drawn in front of its body (each its
        own surface, Monster Mash's layers); False fuses them into one outline
        as CREATOR does.

    Returns
    -------
    list of :class:`creator_nb.model.scene.Stroke`
    """
    if name not in EXAMPLES:
        raise KeyError(f"unknown example {name!r}; choose one of {sorted(EXAMPLES)}")
    rng = np.random.default_rng(seed)
    return EXAMPLES[name](rng, parts=parts) if name == "bear" else EXAMPLES[name](rng)
