"""Exporting models placed in a photo: a composited PNG, an AR-ready GLB, a model-viewer page.

* :func:`export_png`: the picture of :func:`creator_nb.ar_render.compose` (photo, shadows,
  models, depth occlusion).
* :func:`glb_bytes` / :func:`export_glb`: the placed models in metres, y up, the plane's frame
  (the plane at ``y = 0``, so an AR viewer's floor placement puts them on the real floor).
  Copies stay instances: one mesh per model, one node per placement referring to it. The
  material is explicit (base colour texture, metallic 0, roughness 1): trimesh's default one
  renders dark.
* :func:`export_model_viewer`: a folder with ``index.html``, the GLB and Google's
  ``model-viewer.min.js`` beside it (the bundle carries three.js; served over HTTP the page
  works offline, with ``ar`` for phones). The bundle is not shipped here: pass its path or have
  ``@google/model-viewer`` installed by npm where :func:`find_model_viewer_js` looks.
"""
from __future__ import annotations

import html
import os
import shutil
from pathlib import Path

import numpy as np
from PIL import Image

from ..errors import PhotoARError

__all__ = ["export_png", "glb_bytes", "export_glb", "export_model_viewer", "find_model_viewer_js"]

_MV_REL = Path("node_modules") / "@google" / "model-viewer" / "dist" / "model-viewer.min.js"


def export_png(ar, models, path, **compose_options) -> Path:
    """Write the composited view (see :func:`creator_nb.ar_render.compose`) as a PNG."""
    from ..ar_render import compose

    img = compose(ar, models, **compose_options)
    path = Path(path)
    Image.fromarray(img).save(path, format="PNG")
    return path


def _trimesh_of(model):
    import trimesh
    from trimesh.visual.material import PBRMaterial
    from trimesh.visual.texture import TextureVisuals

    mesh = trimesh.Trimesh(vertices=np.asarray(model.V), faces=np.asarray(model.F), process=False)
    tex = getattr(model, "texture", None)
    if tex is not None and model.UV is not None and len(model.UV) == len(model.V):
        mat = PBRMaterial(baseColorTexture=Image.fromarray(np.asarray(tex, np.uint8), "RGBA"),
                          metallicFactor=0.0, roughnessFactor=1.0, doubleSided=True)
        mesh.visual = TextureVisuals(uv=np.asarray(model.UV), material=mat)
    else:
        mesh.visual = TextureVisuals(material=PBRMaterial(baseColorFactor=[200, 200, 200, 255],
                                                          metallicFactor=0.0, roughnessFactor=1.0))
    return mesh


def glb_bytes(ar, models) -> bytes:
    """The placed models as a binary glTF (see the module docstring)."""
    import trimesh

    if not ar.placements:
        raise PhotoARError("No model is placed in the photo.", hint="Click on the plane to place one first.")
    scene = trimesh.Scene()
    names = {}
    for i, p in enumerate(ar.placements):
        if not 0 <= p.model < len(models):
            raise PhotoARError(f"Placed model {i} refers to model {p.model}, but the scene has {len(models)}.",
                               hint="Remove that placement or add the model back.")
        m = models[p.model]
        if p.model not in names:
            names[p.model] = f"model{p.model}_" + "".join(ch if ch.isalnum() else "_" for ch in getattr(m, "name", "model"))
            scene.add_geometry(_trimesh_of(m), geom_name=names[p.model], node_name=f"placement{i}",
                               transform=p.matrix(m.V))
        else:
            scene.graph.update(frame_to=f"placement{i}", frame_from=scene.graph.base_frame,
                               matrix=p.matrix(m.V), geometry=names[p.model])
    return scene.export(file_type="glb")


def export_glb(ar, models, path) -> Path:
    """Write :func:`glb_bytes` to ``path``."""
    path = Path(path)
    path.write_bytes(glb_bytes(ar, models))
    return path


def find_model_viewer_js(extra=()) -> Path | None:
    """``model-viewer.min.js`` from ``extra`` paths, ``$MODEL_VIEWER_JS``, or an npm install in the
    current folder, its parents, or the home folder; None when there is none."""
    cands = [Path(p) for p in extra]
    if os.environ.get("MODEL_VIEWER_JS"):
        cands.append(Path(os.environ["MODEL_VIEWER_JS"]))
    here = Path.cwd()
    cands += [d / _MV_REL for d in (here, *here.parents)] + [Path.home() / _MV_REL]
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
<model-viewer src="{glb}" alt="{title}" camera-controls touch-action="pan-y" shadow-intensity="1"
  ar ar-modes="webxr scene-viewer quick-look" ar-placement="floor" poster="{poster}"></model-viewer>
<p>{title}: {n} placed model(s) in metres. Serve this folder over HTTP (for example
<code>python -m http.server</code>) and open it; on a phone, the AR button puts them on your floor.</p>
</body>
</html>
"""


def export_model_viewer(ar, models, folder, *, title="creator_nb scene", model_viewer_js=None,
                        poster=True) -> Path:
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
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    export_glb(ar, models, folder / "scene.glb")
    shutil.copyfile(js, folder / "model-viewer.min.js")
    poster_name = ""
    if poster and ar.plane is not None:
        try:
            export_png(ar, models, folder / "poster.png")
            poster_name = "poster.png"
        except PhotoARError:
            poster_name = ""
    page = _PAGE.format(title=html.escape(title), glb="scene.glb", poster=poster_name, n=len(ar.placements))
    (folder / "index.html").write_text(page, encoding="utf-8")
    return folder / "index.html"
