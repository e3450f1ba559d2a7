"""creator_nb: sketch-to-3D modeling, rigging and animation in Jupyter.

Reimplements CREATOR (strokes -> textured 3D model), MagicToon (a photo of a
paper drawing -> multi-region models) and ANIMA (mesh deformation and
animation) as numpy algorithms, one observable scene model and thin widgets.

>>> import creator_nb
>>> model = creator_nb.from_strokes([circle_points])        # doctest: +SKIP
>>> model.V.shape, model.F.shape, model.UV.shape, model.texture.shape  # doctest: +SKIP
"""
from __future__ import annotations

from creator_nb import moved as _moved
from creator_nb.errors import CreatorError
from creator_nb.pipelines.sketch.modeling import Frame, from_strokes, model_from_loops
from creator_nb.pipelines.rig.rigging import human_skeleton
from creator_nb.model.scene import Model, Scene, Stroke

__version__ = "0.1.0"

_moved.install()   # old module paths (creator_nb.animation, ...) still import

#: Names imported on first use (the photo pipeline, mesh import, animation), so that
#: ``import creator_nb`` stays quick: name -> (module, attribute).
_LAZY = {
    "from_drawing": (".pipelines.photo.drawing", "from_drawing"),
    "merge_regions": (".pipelines.photo.drawing", "merge"),
    "DrawingResult": (".model.drawing", "DrawingResult"),
    "load_mesh": (".io.meshes", "load_mesh"), "repair_mesh": (".io.meshes", "repair_mesh"),
    "read_bvh": (".io.bvh", "read_bvh"), "Motion": (".model.motion", "Motion"),
    "Clip": (".model.clip", "Clip"), "retarget": (".pipelines.animate.retarget", "retarget"),
    "builtin_motion": (".pipelines.animate.motions", "builtin_motion"),
    "animate_drawing": (".pipelines.animate.animate_drawing", "animate_drawing"),
    "export_glb": (".io.gltf", "export_glb"),
}

__all__ = ["CreatorError", "Frame", "Model", "Scene", "Stroke", "from_strokes", "human_skeleton",
           "model_from_loops", "__version__", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib
        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module, __name__), attr)
    raise AttributeError(f"module 'creator_nb' has no attribute {name!r}")
