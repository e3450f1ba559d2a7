"""Static pictures of models as the viewport shows them: a small numpy z-buffer renderer.

For notebooks and figures (nbval and paper figures cannot see WebGL). The
camera and the lights are the viewport's (:mod:`creator_nb.pictures.view_setup`), so a
figure shows what the app shows: per-pixel, perspective-correct texture
coordinates with a bilinear texture lookup (three.js ``LinearFilter``, clamped
at the edges), Lambert or toon shading from interpolated vertex normals,
supersampled edges.

How it works: triangles are projected, back faces culled (three.js
``FrontSide``), and each triangle's bounding box enumerated as candidate pixels
in large vectorised batches; a z-buffer (``np.maximum.at`` on 1/w) keeps the
nearest triangle per pixel with its screen-space barycentrics. Shading is then
done once per covered pixel (deferred), so its cost does not depend on how
many triangles were hidden.

Differences from three.js r97: Lambert lighting is evaluated per pixel here
(three evaluates it per vertex and interpolates the colour); the two agree on
smooth meshes. Triangles crossing the near plane are dropped, not clipped.
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import MAX_IMAGE_SIDE, ZERO_NORM
from creator_nb.algorithms.mesh.normals import vertex_normals
from creator_nb.errors import RenderError
from creator_nb.pictures.view_setup import (
    BACKGROUND,
    DEFAULT_CAMERA,
    DEFAULT_LIGHTS,
    PLAIN_COLOR,
    TOON_SHININESS,
    TOON_SPECULAR,
    Camera,
    Lights,
)

__all__ = ["render_models", "show_models", "visible_faces", "SHADINGS"]

#: Shading modes: ``'lambert'`` (smooth diffuse, the viewport's default) and
#: ``'toon'`` (three.js MeshToonMaterial: two tones per light plus a soft
#: highlight). ``shading=None`` shades as the viewport does: toon for models
#: whose ``meta['shading']`` is ``'toon'`` (MagicToon's regions), else Lambert.
SHADINGS = ("lambert", "toon")

#: Colour of a model without a texture or vertex colours.
_PLAIN = np.array([int(PLAIN_COLOR[i:i + 2], 16) / 255.0 for i in (1, 3, 5)])
#: Candidate pixels handled per batch (bounds the memory of one batch to ~100 MB).
_BATCH = 1 << 20
#: Samples (width x height x supersample^2) one picture may take: about 50 bytes each.
_MAX_SAMPLES = 1 << 24


def _rgba(color, name: str) -> np.ndarray | None:
    """'#rrggbb', '#rrggbbaa', an RGB(A) tuple in 0..1, or None -> (4,) float or None."""
    if color is None:
        return None
    try:
        from matplotlib.colors import to_rgba
        return np.array(to_rgba(color), dtype=float)
    except (ValueError, TypeError):
        raise RenderError(f"{name}={color!r} is not a colour.",
                          "Use a colour such as '#f6f5ef', a name such as 'white', an RGB tuple "
                          "in 0..1, or None (transparent).") from None


def _as_models(models) -> list:
    if hasattr(models, "models") and not hasattr(models, "V"):   # a Scene
        models = models.models
    if hasattr(models, "V"):
        models = [models]
    try:
        models = list(models)
    except TypeError:
        raise RenderError(f"models={type(models).__name__} is not a model or a list of models.",
                          "Pass a Model, a list of Models, or a Scene.") from None
    for i, m in enumerate(models):
        if not (hasattr(m, "V") and hasattr(m, "F")):
            raise RenderError(f"models[{i}] is a {type(m).__name__}, not a model.",
                              "Pass creator_nb Models (with V and F).")
    return models


def _int_option(value, name, lo, hi) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise RenderError(f"{name}={value!r} must be a whole number from {lo} to {hi}.",
                          f"Pass for example {name}={min(max(lo, 2), hi)}.")
    return int(value)


def _vertex_color_list(vertex_colors, models) -> list:
    if vertex_colors is None:
        return [None] * len(models)
    if isinstance(vertex_colors, np.ndarray) or (len(models) == 1 and not isinstance(vertex_colors, (list, tuple))):
        vertex_colors = [vertex_colors]
    elif len(models) == 1 and isinstance(vertex_colors, (list, tuple)) and len(vertex_colors) != 1:
        vertex_colors = [vertex_colors]
    vertex_colors = list(vertex_colors)
    if len(vertex_colors) != len(models):
        raise RenderError(f"vertex_colors has {len(vertex_colors)} entries for {len(models)} models.",
                          "Give one array (or None) per model.")
    out = []
    for i, (C, m) in enumerate(zip(vertex_colors, models)):
        if C is None:
            out.append(None)
            continue
        try:
            C = np.asarray(C)
            ok = C.dtype.kind in "biuf"
        except (ValueError, TypeError):
            ok = False
        n = len(m.V)
        if not ok or C.shape[:1] != (n,) or C.ndim > 2 or (C.ndim == 2 and C.shape[1] not in (3, 4)):
            raise RenderError(f"vertex_colors[{i}] has shape {getattr(C, 'shape', '?')}; model "
                              f"{getattr(m, 'name', i)!r} has {n} vertices.",
                              f"Give a ({n},) array of values (mapped through cmap) or ({n}, 3) "
                              "RGB colours in 0..1 (or uint8).")
        C = C.astype(float) / 255.0 if C.dtype == np.uint8 else C.astype(float)
        if not np.all(np.isfinite(C)):
            raise RenderError(f"vertex_colors[{i}] holds NaN or infinite values.",
                              "Replace them (e.g. with np.nan_to_num) before rendering.")
        out.append(C)
    return out


def _project(V, M, f, aspect, Ws, Hs):
    """Camera-space depth w (n,) and supersampled pixel coordinates (n, 2)."""
    Vc = V @ M[:3, :3].T + M[:3, 3]
    w = -Vc[:, 2]
    ws = np.where(np.abs(w) < 1e-12, 1e-12, w)
    x = (Vc[:, 0] / ws * (f / aspect) + 1.0) * 0.5 * Ws
    y = (1.0 - Vc[:, 1] / ws * f) * 0.5 * Hs
    return w, np.stack([x, y], axis=1)


def _rasterize(tris_xy, tris_w, Ws, Hs, zbuf, face_buf, l0_buf, l1_buf, face_offset):
    """Z-buffer the triangles (t, 3, 2) pixel coordinates with depths (t, 3) into the buffers."""
    x, y = tris_xy[..., 0], tris_xy[..., 1]
    x0 = np.clip(np.ceil(x.min(1) - 0.5), 0, Ws).astype(np.int64)
    x1 = np.clip(np.floor(x.max(1) - 0.5), -1, Ws - 1).astype(np.int64)
    y0 = np.clip(np.ceil(y.min(1) - 0.5), 0, Hs).astype(np.int64)
    y1 = np.clip(np.floor(y.max(1) - 0.5), -1, Hs - 1).astype(np.int64)
    bw, bh = x1 - x0 + 1, y1 - y0 + 1
    keep = (bw > 0) & (bh > 0)
    t_ids = np.flatnonzero(keep)
    if not len(t_ids):
        return
    bw, bh, x0, y0, y1 = bw[t_ids], bh[t_ids], x0[t_ids], y0[t_ids], y1[t_ids]
    # barycentrics as affine functions of the pixel centre: l_i = a_i x + b_i y + c_i
    X, Y, iw = x[t_ids], y[t_ids], 1.0 / tris_w[t_ids]
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    coef = []
    for i, j in ((1, 2), (2, 0)):
        a = -(Y[:, j] - Y[:, i]) / area
        b = (X[:, j] - X[:, i]) / area
        c = -(a * X[:, i] + b * Y[:, i])
        coef.append((a, b, c))
    (a0, b0, c0), (a1, b1, c1) = coef
    # split tall boxes into bands so that one batch never exceeds _BATCH candidates
    band = np.maximum(1, _BATCH // bw)
    nb = -(-bh // band)
    job_t = np.repeat(np.arange(len(t_ids)), nb)
    first = np.repeat(np.cumsum(nb) - nb, nb)
    job_y0 = y0[job_t] + (np.arange(len(job_t)) - first) * band[job_t]
    job_h = np.minimum(band[job_t], y1[job_t] - job_y0 + 1)
    job_n = bw[job_t] * job_h
    ends = np.cumsum(job_n)
    start = 0
    while start < len(job_t):
        stop = int(np.searchsorted(ends, (ends[start - 1] if start else 0) + _BATCH, side="right"))
        stop = max(stop, start + 1)
        jt, jy0, jn = job_t[start:stop], job_y0[start:stop], job_n[start:stop]
        tt = np.repeat(jt, jn)
        local = np.arange(int(jn.sum())) - np.repeat(np.cumsum(jn) - jn, jn)
        bwt = bw[tt]
        py = np.repeat(jy0, jn) + local // bwt
        px = x0[tt] + local % bwt
        cx, cy = px + 0.5, py + 0.5
        l0 = a0[tt] * cx + b0[tt] * cy + c0[tt]
        l1 = a1[tt] * cx + b1[tt] * cy + c1[tt]
        l2 = 1.0 - l0 - l1
        eps = -1e-9
        inside = (l0 >= eps) & (l1 >= eps) & (l2 >= eps)
        tt, l0, l1, l2 = tt[inside], l0[inside], l1[inside], l2[inside]
        pix = py[inside] * Ws + px[inside]
        depth = l0 * iw[tt, 0] + l1 * iw[tt, 1] + l2 * iw[tt, 2]   # 1/w, larger is nearer
        np.maximum.at(zbuf, pix, depth)
        win = depth >= zbuf[pix]
        pw = pix[win]
        face_buf[pw] = face_offset[t_ids[tt[win]]]
        l0_buf[pw] = l0[win]
        l1_buf[pw] = l1[win]
        start = stop


def _bilinear(tex, uv):
    """Texture (h, w, c) float sampled at uv (k, 2), OpenGL convention, clamped, bilinear."""
    h, w = tex.shape[:2]
    x = np.clip(uv[:, 0] * w - 0.5, 0.0, w - 1.0)
    y = np.clip((1.0 - uv[:, 1]) * h - 0.5, 0.0, h - 1.0)
    xi, yi = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = (x - xi)[:, None], (y - yi)[:, None]
    xj, yj = np.minimum(xi + 1, w - 1), np.minimum(yi + 1, h - 1)
    top = tex[yi, xi] * (1 - fx) + tex[yi, xj] * fx
    bottom = tex[yj, xi] * (1 - fx) + tex[yj, xj] * fx
    return top * (1 - fy) + bottom * fy


def _light(albedo, N, P, eye, lights: Lights, toon: bool):
    """Shaded colour (k, 3) of surface points P (k, 3) with unit normals N and albedo (k, 3)."""
    amb = _rgba(lights.ambient_color, "ambient_color")[:3] * lights.ambient
    diffuse = np.broadcast_to(amb, albedo.shape).copy()
    spec = np.zeros_like(albedo)
    view = None
    for L in lights.directional:
        ld = L.direction
        col = _rgba(L.color, "light colour")[:3] * L.intensity
        dot = N @ ld
        if toon:
            # three.js getGradientIrradiance without a gradient map
            irr = np.where(dot * 0.5 + 0.5 < 0.7, 0.7, 1.0)[:, None] * col
            if view is None:
                view = eye - P
                view /= np.maximum(np.linalg.norm(view, axis=1, keepdims=True), ZERO_NORM)
            half = view + ld
            half /= np.maximum(np.linalg.norm(half, axis=1, keepdims=True), ZERO_NORM)
            dnh = np.clip(np.einsum("ij,ij->i", N, half), 0, 1)
            dlh = np.clip(half @ ld, 0, 1)
            fresnel = np.exp2((-5.55473 * dlh - 6.98316) * dlh)
            F = (1 - TOON_SPECULAR) * fresnel + TOON_SPECULAR
            # BRDF_Specular_BlinnPhong: F * G(1/4) * D, D = (s/2 + 1) pow(dnh, s) / pi; times pi (punctual light)
            spec += irr * (F * 0.25 * (TOON_SHININESS * 0.5 + 1.0) * dnh ** TOON_SHININESS)[:, None]
        else:
            irr = np.clip(dot, 0, None)[:, None] * col
        diffuse += irr
    return albedo * diffuse + spec


def _zbuffer(models, Ws, Hs, camera, aspect, cull):
    """Nearest face per pixel (global index, -1 for none) and its screen barycentrics l0, l1."""
    M = camera.view_matrix()
    f = 1.0 / np.tan(np.radians(camera.fov) / 2)
    zbuf = np.full(Ws * Hs, -np.inf)
    face_buf = np.full(Ws * Hs, -1, dtype=np.int64)
    l0_buf = np.zeros(Ws * Hs)
    l1_buf = np.zeros(Ws * Hs)
    prepared, offset = [], 0
    for mi, m in enumerate(models):
        if m.V is None or m.F is None or not len(m.V) or not len(m.F):   # nothing to draw
            prepared.append((m, np.zeros((0, 3)), np.zeros((0, 3), np.int64), np.zeros(0), offset))
            continue
        try:
            V = np.asarray(m.V, dtype=float)
            F = np.asarray(m.F, dtype=np.int64)
        except (TypeError, ValueError):
            raise RenderError(f"model {getattr(m, 'name', mi)!r} has non-numeric V or F.",
                              "V must be (n, 3) numbers and F (m, 3) indices into V.") from None
        if V.ndim != 2 or V.shape[1] != 3 or F.ndim != 2 or F.shape[1] != 3 or \
                (F.size and (F.min() < 0 or F.max() >= len(V))):
            raise RenderError(f"model {getattr(m, 'name', mi)!r} is not a triangle mesh "
                              f"(V {V.shape}, F {F.shape}).", "V must be (n, 3) and F (m, 3) indices into V.")
        w, xy = _project(V, M, f, aspect, Ws, Hs)
        prepared.append((m, V, F, w, offset))
        if not len(F):
            continue
        tw, txy = w[F], xy[F]
        ok = (tw > camera.near).all(1) & (tw < camera.far).all(1) & np.isfinite(txy).all((1, 2))
        area = ((txy[:, 1, 0] - txy[:, 0, 0]) * (txy[:, 2, 1] - txy[:, 0, 1])
                - (txy[:, 2, 0] - txy[:, 0, 0]) * (txy[:, 1, 1] - txy[:, 0, 1]))
        # y points down on screen, so a front (counter-clockwise) face has negative area here
        ok &= (area < -1e-12) if cull else (np.abs(area) > 1e-12)
        ids = np.flatnonzero(ok)
        _rasterize(txy[ids], tw[ids], Ws, Hs, zbuf, face_buf, l0_buf, l1_buf, offset + ids)
        offset += len(F)
    return face_buf, l0_buf, l1_buf, prepared


def visible_faces(models, *, width: int = 480, height: int = 480, camera: Camera | None = None,
                  cull: bool = True) -> np.ndarray:
    """Which triangle is seen at each pixel centre (the renderer's z-buffer, one sample per pixel).

    Parameters
    ----------
    models : Model, list of Model, or Scene
    width, height : int
    camera : Camera, optional
        Default the viewport's.
    cull : bool
        Skip back faces.

    Returns
    -------
    (height, width) int64 array
        Index of the face into the models' faces taken in order (model 0's
        faces first, then model 1's, ...), -1 where no model is.
    """
    models = _as_models(models)
    width = _int_option(width, "width", 1, MAX_IMAGE_SIDE)
    height = _int_option(height, "height", 1, MAX_IMAGE_SIDE)
    camera = DEFAULT_CAMERA if camera is None else camera
    if not isinstance(camera, Camera):
        raise RenderError(f"camera={camera!r} is not a Camera.",
                          "Use creator_nb.pictures.view_setup.DEFAULT_CAMERA or DEFAULT_CAMERA.orbit(elevation, azimuth).")
    face_buf = _zbuffer(models, width, height, camera, width / height, cull)[0]
    return face_buf.reshape(height, width)


def render_models(models, *, width: int = 480, height: int = 480, camera: Camera | None = None,
                  shading: str | None = None, lights: Lights | None = None, background=BACKGROUND,
                  supersample: int = 2, wireframe: bool = False, wireframe_color="#1d2b3a",
                  wireframe_width: float = 1.0, vertex_colors=None, cmap="viridis", vmin=None, vmax=None,
                  cull: bool = True) -> np.ndarray:
    """Render models to an RGBA image, as the viewport shows them.

    Parameters
    ----------
    models : Model, list of Model, or Scene
        Each needs ``V (n, 3)``, ``F (m, 3)`` counter-clockwise seen from
        outside, and optionally ``UV (n, 2)`` with ``texture (h, w, 4) uint8``.
    width, height : int
        Output size in pixels.
    camera : Camera, optional
        Default: the viewport's (:data:`creator_nb.pictures.view_setup.DEFAULT_CAMERA`);
        ``DEFAULT_CAMERA.orbit(elevation, azimuth)`` turns it.
    shading : {None, 'lambert', 'toon'}
        For every model; None (default) as the viewport: toon where a model's
        ``meta['shading']`` is ``'toon'``, Lambert elsewhere.
    lights : Lights, optional
        Default: the viewport's; :data:`creator_nb.pictures.view_setup.AMBIENT_ONLY`
        shows plain albedo.
    background : colour or None
        Default the viewport's clear colour; None for a transparent background.
    supersample : int
        Samples per pixel along each axis (1 to 4), box-filtered.
    wireframe : bool
        Draw the visible triangle edges over the shading.
    wireframe_color, wireframe_width
        Edge colour and width in output pixels.
    vertex_colors : array or list of (array or None), optional
        Per model, instead of the texture: ``(n,)`` values mapped through
        ``cmap`` between ``vmin`` and ``vmax`` (default: their range over all
        models) after per-pixel interpolation, or ``(n, 3)``/``(n, 4)`` colours in
        0..1 (or uint8). Lit like a texture.
    cull : bool
        Skip triangles facing away from the camera (as three.js does).

    Returns
    -------
    (height, width, 4) uint8 array
        RGBA; alpha 255 where a model or an opaque background is.
    """
    models = _as_models(models)
    width = _int_option(width, "width", 1, MAX_IMAGE_SIDE)
    height = _int_option(height, "height", 1, MAX_IMAGE_SIDE)
    s = _int_option(supersample, "supersample", 1, 4)
    if width * height * s * s > _MAX_SAMPLES:
        raise RenderError(f"a {width} x {height} picture with supersample={s} needs "
                          f"{width * height * s * s / 1e6:.0f} million samples (at most {_MAX_SAMPLES / 1e6:.0f}).",
                          "Lower supersample or the picture size.")
    if shading is not None and shading not in SHADINGS:
        raise RenderError(f"shading={shading!r} is not a shading mode.", f"Use one of {SHADINGS}.")
    camera = DEFAULT_CAMERA if camera is None else camera
    if not isinstance(camera, Camera):
        raise RenderError(f"camera={camera!r} is not a Camera.",
                          "Use creator_nb.pictures.view_setup.DEFAULT_CAMERA or DEFAULT_CAMERA.orbit(elevation, azimuth).")
    lights = DEFAULT_LIGHTS if lights is None else lights
    if not isinstance(lights, Lights):
        raise RenderError(f"lights={lights!r} is not a Lights.", "Use creator_nb.pictures.view_setup.Lights(...).")
    bg = _rgba(background, "background")
    wire_rgb = _rgba(wireframe_color, "wireframe_color")[:3] if wireframe else None
    colors = _vertex_color_list(vertex_colors, models)
    scalars = [c for c in colors if c is not None and c.ndim == 1]
    if scalars:
        allv = np.concatenate(scalars)
        lo = float(allv.min()) if vmin is None else float(vmin)
        hi = float(allv.max()) if vmax is None else float(vmax)
        import matplotlib
        colormap = matplotlib.colormaps[cmap] if isinstance(cmap, str) else cmap

    Ws, Hs = width * s, height * s
    face_buf, l0_buf, l1_buf, prepared = _zbuffer(models, Ws, Hs, camera, width / height, cull)
    M = camera.view_matrix()
    f = 1.0 / np.tan(np.radians(camera.fov) / 2)
    aspect = width / height

    # deferred shading of the covered pixels
    # premultiplied RGBA, float32: background first, then the covered pixels
    bg4 = np.zeros(4) if bg is None else np.concatenate([bg[:3] * bg[3], bg[3:]])
    rgba = np.empty((Ws * Hs, 4), dtype=np.float32)
    rgba[:] = bg4
    covered = face_buf >= 0
    for mi, (m, V, F, w, off) in enumerate(prepared):
        sel = np.flatnonzero(covered & (face_buf >= off) & (face_buf < off + len(F)))
        if not len(sel):
            continue
        fid = face_buf[sel] - off
        tri = F[fid]
        lam = np.stack([l0_buf[sel], l1_buf[sel], 1.0 - l0_buf[sel] - l1_buf[sel]], axis=1)
        mu = lam / w[tri]
        mu /= mu.sum(1, keepdims=True)                         # perspective-correct barycentrics
        N = np.einsum("kj,kjc->kc", mu, vertex_normals(V, F)[tri])
        N /= np.maximum(np.linalg.norm(N, axis=1, keepdims=True), ZERO_NORM)
        P = np.einsum("kj,kjc->kc", mu, V[tri])
        C = colors[mi]
        if C is not None:
            val = np.einsum("kj,kj...->k...", mu, C[tri])
            if C.ndim == 1:
                t = (val - lo) / (hi - lo) if hi > lo else np.full_like(val, 0.5)
                albedo = np.asarray(colormap(np.clip(t, 0, 1)))[:, :3]
            else:
                albedo = np.clip(val[:, :3], 0, 1)
        elif getattr(m, "texture", None) is not None and getattr(m, "UV", None) is not None \
                and len(m.UV) == len(V) and np.asarray(m.texture).size:
            tex = np.asarray(m.texture)
            tex = tex[..., :3].astype(float) / 255.0 if tex.ndim == 3 else \
                np.repeat(tex[..., None].astype(float) / 255.0, 3, axis=2)
            uv = np.einsum("kj,kjc->kc", mu, np.asarray(m.UV, float)[tri])
            albedo = _bilinear(tex, uv)
        else:
            albedo = np.broadcast_to(_PLAIN, (len(sel), 3))
        toon = shading == "toon" if shading is not None else \
            (getattr(m, "meta", None) or {}).get("shading") == "toon"
        col = _light(albedo, N, P, np.asarray(camera.position, float), lights, toon)
        if wireframe:
            _, xy = _project(V, M, f, aspect, Ws, Hs)
            T = xy[tri]                                        # (k, 3, 2)
            area2 = np.abs((T[:, 1, 0] - T[:, 0, 0]) * (T[:, 2, 1] - T[:, 0, 1])
                           - (T[:, 2, 0] - T[:, 0, 0]) * (T[:, 1, 1] - T[:, 0, 1]))
            edge = np.stack([np.linalg.norm(T[:, 2] - T[:, 1], axis=1),
                             np.linalg.norm(T[:, 0] - T[:, 2], axis=1),
                             np.linalg.norm(T[:, 1] - T[:, 0], axis=1)], axis=1)
            dist = (lam * (area2[:, None] / np.maximum(edge, 1e-12))).min(1)   # pixels to the nearest edge
            col[dist < 0.5 * wireframe_width * s] = wire_rgb
        rgba[sel, :3] = np.clip(col, 0, 1)
        rgba[sel, 3] = 1.0

    img = rgba.reshape(height, s, width, s, 4)
    acc = np.zeros((height, width, 4), dtype=np.float32)
    for i in range(s):                                           # box filter
        for j in range(s):
            acc += img[:, i, :, j, :]
    img = acc / (s * s)
    a = img[..., 3:]
    img[..., :3] = np.where(a > 0, img[..., :3] / np.maximum(a, 1e-12), 0.0)
    return np.round(np.clip(img, 0, 1) * 255).astype(np.uint8)


def show_models(models, ax=None, title=None, **kw):
    """Render models (see :func:`render_models`) into a matplotlib axes.

    Parameters
    ----------
    models : Model, list of Model, or Scene
    ax : matplotlib.axes.Axes, optional
        A new figure sized to the image when omitted.
    title : str, optional
    **kw
        Passed to :func:`render_models` (``width``, ``camera``, ``shading``, ...).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt
    img = render_models(models, **kw)
    if ax is None:
        _, ax = plt.subplots(figsize=(img.shape[1] / 100, img.shape[0] / 100))
    ax.imshow(img, interpolation="antialiased")
    ax.set_axis_off()
    if title is not None:
        ax.set_title(title)
    return ax
