"""Static matplotlib pictures of sketches, outlines, triangulations and models.

For notebooks that reproduce the papers' figures (and for nbval, which cannot
see WebGL): the live widgets sit beside these.
"""
from __future__ import annotations

import numpy as np

__all__ = ["plot_strokes", "plot_loops", "plot_triangulation", "plot_model", "sample_texture"]


def plot_strokes(ax, strokes, image=None):
    """Draw the input sketch (its rendered image when given, else the polylines)."""
    if image is not None:
        ax.imshow(image)
    else:
        for s in strokes:
            P = getattr(s, "points", np.asarray(s, float))
            ax.plot(P[:, 0], P[:, 1], "-", color=getattr(s, "color", "#222222"),
                    lw=getattr(s, "width", 2.0) / 2)
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_axis_off()
    return ax


def plot_loops(ax, loops, **kw):
    """Draw outline loops (outer solid, holes dashed) in pixel coordinates."""
    from creator_nb.algorithms.sketch.winding import signed_area
    for L in loops:
        C = np.vstack([L, L[:1]])
        ax.plot(C[:, 0], C[:, 1], "-" if signed_area(L) > 0 else "--", **{"color": "k", "lw": 1.5, **kw})
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_axis_off()
    return ax


def plot_triangulation(ax, V2, F, lw=0.3):
    """Draw a 2-D triangulation (pixel coordinates, y down)."""
    ax.triplot(V2[:, 0], V2[:, 1], F, lw=lw, color="#1f4e79")
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_axis_off()
    return ax


def sample_texture(model, points_uv):
    """Colours (k, 3) in 0..1 of the model's texture at UVs (k, 2) (nearest pixel)."""
    tex = model.texture
    h, w = tex.shape[:2]
    x = np.clip((points_uv[:, 0] * w).astype(int), 0, w - 1)
    y = np.clip(((1.0 - points_uv[:, 1]) * h).astype(int), 0, h - 1)
    return tex[y, x, :3] / 255.0


def plot_model(ax, model, view=(0.0, 0.0), toon=None, fit=True, **kw):
    """Draw a model (or several) into a 2-D axes, as the viewport shows it.

    A thin wrapper of :func:`creator_nb.pictures.render.show_models` (per-pixel texture,
    the viewport's camera and lights).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        A plain 2-D axes.
    model : Model or list of Model
    view : (elevation, azimuth) in degrees
        How far the viewport's camera is turned (:meth:`Camera.orbit`).
    toon : bool, optional
        Toon shading (MagicToon's tone-based shading) for every model (True) or
        none (False); by default as the viewport (``model.meta['shading']``).
    fit : bool
        Frame the models (else the viewport's camera distance).
    **kw
        Passed to :func:`creator_nb.pictures.render.render_models`.
    """
    from creator_nb.pictures.render import show_models
    from creator_nb.pictures.view_setup import DEFAULT_CAMERA
    cam = DEFAULT_CAMERA.orbit(*view)
    if fit:
        w, h = kw.get("width", 480), kw.get("height", 480)
        cam = cam.fit(model, aspect=w / h)
    shading = None if toon is None else ("toon" if toon else "lambert")
    return show_models(model, ax=ax, camera=cam, shading=shading, **kw)
