"""A small example character for ANIMA (handles, ARAP, prompt to animation), made by the project.

:func:`person_outline` is a gingerbread-person outline drawn procedurally (arms out,
legs apart); :func:`person_model` inflates it with the sketch pipeline
(:func:`creator_nb.from_strokes`) and :func:`label_person` adds ANIMA's control points:
both hands, both feet, the torso and the head (ANIMA Fig. 3 selects "both legs,
hands, and torso").
"""
from __future__ import annotations

import numpy as np

__all__ = ["person_outline", "person_model", "label_person", "PERSON_LABELS"]

#: The labels :func:`label_person` adds (the character faces the viewer: its left is +x).
PERSON_LABELS = ("left hand", "right hand", "left foot", "right foot", "torso", "head")


def _segment(a, b, step):
    a, b = np.asarray(a, float), np.asarray(b, float)
    k = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
    return a + (b - a) * np.arange(k)[:, None] / k


def person_outline(step: float = 4.0) -> np.ndarray:
    """A closed outline of a standing person, canvas pixels (x right, y down), ``(p, 2)``."""
    cx, cy, r = 300.0, 70.0, 40.0
    neck = 18.0
    y0 = cy + np.sqrt(r * r - neck * neck)
    a0 = np.arctan2(y0 - cy, -neck)
    a1 = np.arctan2(y0 - cy, neck) + 2 * np.pi     # over the top (y points down)
    arc_n = int(np.ceil(r * abs(a1 - a0) / step))
    ang = np.linspace(a0, a1, arc_n, endpoint=False)
    head = np.column_stack([cx + r * np.cos(ang), cy + r * np.sin(ang)])
    corners = [(cx + neck, y0), (cx + neck, 125), (490, 125), (490, 165), (355, 165), (355, 430), (310, 430),
               (310, 300), (290, 300), (290, 430), (245, 430), (245, 165), (110, 165), (110, 125),
               (cx - neck, 125), (cx - neck, y0)]
    body = [_segment(corners[i], corners[i + 1], step) for i in range(len(corners) - 1)]
    return np.concatenate([head] + body)


def person_model(target_vertices: int = 2500):
    """The example person as a textured, closed model (about 2 units tall), ``Model``."""
    from creator_nb.pipelines.sketch.modeling import from_strokes
    model = from_strokes([person_outline()], target_vertices=target_vertices, name="person")
    return model


def label_person(model, radius: float = 0.12):
    """Add the :data:`PERSON_LABELS` handles to ``model`` (regions of vertices near landmarks).

    Parameters
    ----------
    model : Model
    radius : float
        Region radius of the hands, feet and head, as a fraction of the
        model's height; the torso's region is the torso (from below the
        armpits to above the legs), so it stays whole when the limbs move.

    Returns
    -------
    Handles
        Also set as ``model.handles``.
    """
    from creator_nb.model.handles import Handles
    V = np.asarray(model.V)
    lo, hi = V.min(axis=0), V.max(axis=0)
    H = float((hi - lo).max())
    mid = 0.5 * (lo + hi)
    landmarks = {
        "left hand": V[np.argmax(V[:, 0])], "right hand": V[np.argmin(V[:, 0])],
        "left foot": np.array([mid[0] + 0.11 * H, lo[1], mid[2]]),
        "right foot": np.array([mid[0] - 0.11 * H, lo[1], mid[2]]),
        "torso": np.array([mid[0], mid[1] - 0.05 * H, mid[2]]),
        "head": np.array([mid[0], hi[1], mid[2]]),
    }
    h = Handles()
    for label in PERSON_LABELS:
        d = np.linalg.norm((V - landmarks[label])[:, :2], axis=1)    # front and back alike
        if label == "torso":
            # the whole torso, from below the armpits to above the legs: a small patch at the belly
            # left the chest free, and ARAP crumpled it when the hands moved far (a clap)
            region = np.flatnonzero((np.abs(V[:, 0] - mid[0]) < 0.1 * H)
                                    & (V[:, 1] < hi[1] - 0.37 * H) & (V[:, 1] > lo[1] + 0.36 * H))
        else:
            region = np.flatnonzero(d < radius * H)
        if not len(region):
            region = np.array([int(np.argmin(d))])
        h.add(label, region, V)
    model.handles = h
    return h
