"""Exporting models placed in a photo: a composited PNG, an AR-ready GLB, a model-viewer page.

* :func:`export_png`: the picture of :func:`creator_nb.ar_render.compose` (photo, shadows,
  models, depth occlusion).
* :func:`glb_bytes` / :func:`export_glb`: the placed models in metres, y up, the plane's frame
  (the plane at ``y = 0``, so an AR viewer's floor placement puts them on the real floor).
  Copies stay instances: one mesh per model, one node per placement referring to it. The
  material is explicit (base colour texture, metallic 0: the default metallic 1 renders dark).
  Models walking their motion paths (:mod:`creator_nb.ar_walk`) get a glTF animation ``walk``
  with translation and rotation channels on their placement nodes, so an AR viewer plays it.
* :func:`export_model_viewer`: a folder with ``index.html``, the GLB and Google's
  ``model-viewer.min.js`` beside it (the bundle carries three.js; served over HTTP the page
  works offline, with ``ar`` for phones). The bundle is the npm package ``@google/model-viewer``
  (pinned in the repository's ``package.json``, installed by ``npm ci``) or a path you give;
  :func:`find_model_viewer_js` says where it is looked for.
"""
from __future__ import annotations

import html
import os
import shutil
from pathlib import Path

import numpy as np
import pygltflib as gl
from PIL import Image

from ..errors import PhotoARError
from ..placement import model_base
from .atomic import write_atomic

__all__ = ["export_png", "glb_bytes", "export_glb", "export_model_viewer", "find_model_viewer_js", "WALK_ANIMATION"]

#: The name of the glTF animation in which placed models walk their paths.
WALK_ANIMATION = "walk"

#: The checkout this package runs from (an editable install), where ``npm ci`` puts node_modules.
_CHECKOUT = Path(__file__).resolve().parents[2]
_MV_REL = Path("node_modules") / "@google" / "model-viewer" / "dist" / "model-viewer.min.js"


def export_png(ar, models, path, **compose_options) -> Path:
    """Write the composited view (see :func:`creator_nb.ar_render.compose`) as a PNG."""
    from ..ar_render import compose

    img = compose(ar, models, **compose_options)
    path = Path(path)
    Image.fromarray(img).save(path, format="PNG")
    return path


def _walk_keys(clip, fps=24.0):
    """Key times ``(k,)``, positions on the plane ``(k, 3)`` (``y = 0``) and rotations about the
    normal ``(k, 4)`` xyzw of a walk clip, as :func:`creator_nb.ar_walk.placement_at` poses the
    model: the keys themselves for a linear clip, else the clip sampled at ``fps``."""
    times = np.asarray(clip.model_times, float)
    if len(times) < 2:
        raise PhotoARError(f"The walk {clip.name!r} has no path keys to write.",
                           hint="Draw a path of two or more clicks and press Walk.")
    if clip.interpolation == "linear":
        pos, rot = np.asarray(clip.model_position, float), np.asarray(clip.model_rotation, float)
    else:
        times = np.linspace(times[0], times[-1], max(2, int(np.ceil((times[-1] - times[0]) * fps)) + 1))
        samples = [clip.sample_transform(t) for t in times]
        pos, rot = np.array([s[0] for s in samples]), np.array([s[1] for s in samples])
    pos = pos.copy()
    pos[:, 1] = 0.0  # the model walks on the plane
    q = np.zeros((len(rot), 4))
    q[:, 1], q[:, 3] = rot[:, 1], rot[:, 3]  # the turn about the plane's normal (placement_at's yaw)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return times, pos, q


def glb_bytes(ar, models, walks=None) -> bytes:
    """The placed models as a binary glTF (see the module docstring).

    Parameters
    ----------
    ar : ARScene
    models : list of Model
    walks : dict, optional
        ``{placement index: Clip}`` (e.g. :func:`creator_nb.ar_walk.walk_clip`, or ``ARView.walks``):
        those placements walk their paths in one glTF animation named ``walk`` (translation and
        rotation channels, LINEAR, on the placement's node), posed at every time as
        :func:`creator_nb.ar_walk.placement_at` poses them in the photo.

    Each placement is a node on the plane (translation = where its base stands, rotation about
    the normal) with a child node holding the model's shared mesh, scaled and shifted so the
    model's base is at the parent's origin.
    """
    from .gltf import _ELEMENT, _Builder, _material

    if not ar.placements:
        raise PhotoARError("No model is placed in the photo.", hint="Click on the plane to place one first.")
    walks = dict(walks or {})
    for i in walks:
        if not (isinstance(i, (int, np.integer)) and 0 <= i < len(ar.placements)):
            raise PhotoARError(f"There is no placed model {i} to walk.", hint="Walk a placed model (its index).")
    b = _Builder()
    b.g.asset.generator = "creator_nb AR"
    meshes = {}
    samplers, channels = [], []
    for i, p in enumerate(ar.placements):
        if not 0 <= p.model < len(models):
            raise PhotoARError(f"Placed model {i} refers to model {p.model}, but the scene has {len(models)}.",
                               hint="Remove that placement or add the model back.")
        m = models[p.model]
        V = np.asarray(m.V, float)
        if p.model not in meshes:  # one mesh per model, shared by its copies
            F = np.asarray(m.F)
            attrs = _mesh_attributes(b, V, F, m.UV)
            idx_dtype = np.uint16 if len(V) < 65535 else np.uint32
            prim = gl.Primitive(attributes=attrs, indices=b.accessor(F.astype(idx_dtype).reshape(-1), "SCALAR", _ELEMENT),
                                material=_material(b, m), mode=4)
            b.g.meshes.append(gl.Mesh(name=getattr(m, "name", "") or f"model{p.model}", primitives=[prim]))
            meshes[p.model] = len(b.g.meshes) - 1
        base = model_base(V) if p.base is None else np.asarray(p.base, float)
        child = b.node(name=f"model {p.model} of placement {i}", mesh=meshes[p.model],
                       translation=[float(x) for x in -p.scale * base], scale=[float(p.scale)] * 3)
        node = b.node(name=f"placement{i}", children=[child], translation=[float(x) for x in p.position],
                      rotation=[float(x) for x in p.quaternion()])
        b.g.scenes[0].nodes.append(node)
        if i in walks:
            times, pos, rot = _walk_keys(walks[i])
            ti = b.accessor(times.astype(np.float32), "SCALAR", minmax=True)
            for path, values in (("translation", pos), ("rotation", rot)):
                out = b.accessor(values.astype(np.float32), f"VEC{values.shape[1]}")
                samplers.append(gl.AnimationSampler(input=ti, output=out, interpolation="LINEAR"))
                channels.append(gl.AnimationChannel(sampler=len(samplers) - 1,
                                                    target=gl.AnimationChannelTarget(node=node, path=path)))
    if channels:
        b.g.animations.append(gl.Animation(name=WALK_ANIMATION, samplers=samplers, channels=channels))
    return b.finish()


def _mesh_attributes(b, V, F, UV):
    """Positions (with min/max), normals and texture coordinates (V flipped: glTF's origin is the
    top left) of one mesh, as accessors of builder ``b``."""
    from .gltf import _ARRAY as target
    from .gltf import _normals as normals

    attrs = gl.Attributes(POSITION=b.accessor(V.astype(np.float32), "VEC3", target, minmax=True),
                          NORMAL=b.accessor(normals(V, F), "VEC3", target))
    if UV is not None and len(UV) == len(V):
        uv = np.asarray(UV, float).copy()
        uv[:, 1] = 1.0 - uv[:, 1]
        attrs.TEXCOORD_0 = b.accessor(uv.astype(np.float32), "VEC2", target)
    return attrs


def export_glb(ar, models, path, walks=None) -> Path:
    """Write :func:`glb_bytes` to ``path`` (atomically: a refused export leaves an old file as it was)."""
    return write_atomic(path, glb_bytes(ar, models, walks), PhotoARError)


def find_model_viewer_js(extra=()) -> Path | None:
    """``model-viewer.min.js`` from ``extra`` paths, ``$MODEL_VIEWER_JS``, or an npm install in the
    current folder or its parents, in the checkout this package runs from (``npm ci`` there), or
    in the home folder; None when there is none."""
    cands = [Path(p) for p in extra]
    if os.environ.get("MODEL_VIEWER_JS"):
        cands.append(Path(os.environ["MODEL_VIEWER_JS"]))
    here = Path.cwd()
    cands += [d / _MV_REL for d in (here, *here.parents)] + [_CHECKOUT / _MV_REL, Path.home() / _MV_REL]
    for c in cands:
        if c.is_file():
            return c
    return None


_PAGE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<script type="module" src="model-viewer.min.js"></script>
<style>
  html, body {{ margin: 0; height: 100%; background: #f6f5ef; font-family: sans-serif; }}
  model-viewer {{ width: 100%; height: 90vh; }}
  p {{ margin: 0.5em 1em; color: #444; }}
</style>
</head>
<body>
<model-viewer src="{glb}" alt="{title}" camera-controls touch-action="pan-y" shadow-intensity="1"{anim}
  ar ar-modes="webxr scene-viewer quick-look" ar-placement="floor" poster="{poster}"></model-viewer>
<p>{title}: {n} placed model(s) in metres{walking}. Serve this folder over HTTP (for example
<code>python -m http.server</code>) and open it; on a phone, the AR button puts them on your floor.</p>
</body>
</html>
"""


def export_model_viewer(ar, models, folder, *, title="creator_nb scene", model_viewer_js=None,
                        poster=True, walks=None) -> Path:
    """Write a page that shows the placed models with Google's model-viewer, offline.

    Parameters
    ----------
    ar : ARScene
    models : list of Model
    folder : path
        Created if needed; receives ``index.html``, ``scene.glb``, ``model-viewer.min.js`` and,
        with ``poster``, ``poster.png`` (the composited photo view).
    model_viewer_js : path, optional
        The bundle to copy (default: :func:`find_model_viewer_js`).
    walks : dict, optional
        ``{placement index: Clip}``: those models walk their paths, looping (see :func:`glb_bytes`).

    Raises
    ------
    PhotoARError
        No bundle is found (a page fetching it from the internet would not work offline).
    """
    js = Path(model_viewer_js) if model_viewer_js is not None else find_model_viewer_js()
    if js is None or not js.is_file():
        raise PhotoARError("model-viewer.min.js was not found, so the page could not work offline.",
                           hint="Run `npm install @google/model-viewer` here, or pass model_viewer_js= its path "
                                "(node_modules/@google/model-viewer/dist/model-viewer.min.js).")
    data = glb_bytes(ar, models, walks)  # refusals come before anything is written
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "scene.glb", data, PhotoARError)
    shutil.copyfile(js, folder / "model-viewer.min.js")
    poster_name = ""
    if poster and ar.plane is not None:
        try:
            export_png(ar, models, folder / "poster.png")
            poster_name = "poster.png"
        except PhotoARError:
            poster_name = ""
    anim = f' autoplay animation-name="{WALK_ANIMATION}"' if walks else ""
    walking = f", {len(walks)} of them walking their paths" if walks else ""
    page = _PAGE.format(title=html.escape(title), glb="scene.glb", poster=poster_name, n=len(ar.placements),
                        anim=anim, walking=walking)
    (folder / "index.html").write_text(page, encoding="utf-8")
    return folder / "index.html"
