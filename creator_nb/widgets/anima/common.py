"""Constants and helpers the ANIMA panel's modules share."""
from __future__ import annotations

import html

import numpy as np

__all__ = ["VISUAL_MODES", "LIVE_ITERATIONS", "RELEASE_ITERATIONS", "MARKER_RADIUS", "MARKER_COLORS",
           "colormap", "status_html"]

#: Visual modes (ANIMA Sec. 2.2: "surface normals, vertex weights, or wireframes", plus ARAP energy).
VISUAL_MODES = ("texture", "normals", "influence", "wireframe", "energy")
#: Iteration cap per drag event (the next event warm starts from this one).
LIVE_ITERATIONS = 4
#: Iteration cap of the solve when the mouse is released (to the tolerance, as far as this allows).
RELEASE_ITERATIONS = 40
#: Radius (world units) of a handle's marker sphere.
MARKER_RADIUS = 0.045
#: Colours of the handles' markers, in creation order.
MARKER_COLORS = ("#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6", "#9a6324")


def colormap(values, cmap="viridis"):
    """Per-value RGB colours ``(n, 3) float32`` of ``values`` (n,), spread over their range."""
    from matplotlib import colormaps
    v = np.asarray(values, dtype=np.float64)
    lo, hi = float(np.min(v)), float(np.max(v))
    t = (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v)
    return colormaps[cmap](t)[:, :3].astype(np.float32)



def status_html(text: str, kind: str = "info") -> str:
    """The status line's HTML for ``text`` of ``kind`` ('info', 'ok', 'error', 'warn')."""
    color = {"info": "#333", "ok": "#1b7f3b", "error": "#b00020", "warn": "#8a5a00"}[kind]
    return f"<span style='color:{color}' data-kind='{kind}'>{html.escape(text)}</span>"
