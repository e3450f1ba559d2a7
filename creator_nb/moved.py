"""Where the modules of the first layout live now, so that old imports and scene files still work.

Up to version 0.1 the package kept 32 modules at its top level; they now live in homes named
for their stage (:mod:`creator_nb.model`, :mod:`creator_nb.pipelines`, :mod:`creator_nb.pictures`,
:mod:`creator_nb.algorithms` by stage). ``import creator_nb.animation`` or
``from creator_nb.algorithms import arap`` still work: the old name is a module that forwards
attribute lookups to the new homes (a name split out of a module is found in its new one too)
and warns once with a :class:`DeprecationWarning` that says where to import from.
Scene files name the module of each stored class; files written before the move name the old
modules, and open through the same table.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

__all__ = ["MOVED", "install", "new_name"]

#: Old module (relative to ``creator_nb``) -> the modules that hold its names now, the main one first.
MOVED = {
    "algorithms.strokes": ('algorithms.sketch.strokes',),
    "algorithms.contour": ('algorithms.sketch.contour',),
    "algorithms.winding": ('algorithms.sketch.winding',),
    "algorithms.triangulate": ('algorithms.sketch.triangulate',),
    "algorithms.inflate": ('algorithms.sketch.inflate',),
    "algorithms.smooth": ('algorithms.sketch.smooth',),
    "algorithms.texture": ('algorithms.sketch.texture',),
    "algorithms.normals": ('algorithms.mesh.normals',),
    "algorithms.mesh_check": ('algorithms.mesh.check',),
    "algorithms.mesh_repair": ('algorithms.mesh.repair',),
    "algorithms.masks": ('algorithms.photo.masks',),
    "algorithms.outline": ('algorithms.photo.outline',),
    "algorithms.enclosed": ('algorithms.photo.enclosed',),
    "algorithms.foreground": ('algorithms.photo.foreground',),
    "algorithms.segment": ('algorithms.photo.segment',),
    "algorithms.merge": ('algorithms.photo.merge',),
    "algorithms.regions": ('algorithms.photo.regions',),
    "algorithms.character_regions": ('algorithms.photo.character_regions',),
    "algorithms.camera": ('algorithms.camera.pinhole',),
    "algorithms.plane": ('algorithms.camera.plane',),
    "algorithms.sheet": ('algorithms.camera.sheet',),
    "algorithms.occluder": ('algorithms.camera.occluder',),
    "algorithms.bone_heat": ('algorithms.rig.bone_heat',),
    "algorithms.human_template": ('algorithms.rig.human_template',),
    "algorithms.sqem": ('algorithms.rig.sqem',),
    "algorithms.skinning": ('algorithms.rig.skinning',),
    "algorithms.interpolate": ('algorithms.motion.interpolate',),
    "algorithms.paths": ('algorithms.motion.paths',),
    "algorithms.arap": ('algorithms.deform.arap',),
    "algorithms.rotation_fit": ('algorithms.deform.rotation_fit',),
    "algorithms.ray_hits": ('algorithms.pick.ray_hits',),
    "algorithms.constrained_drag": ('algorithms.pick.constrained_drag',),
    "algorithms.lasso": ('algorithms.pick.lasso',),
    "scene": ('model.scene',),
    "skeleton": ('model.skeleton',),
    "animation": ('model.clip', 'pipelines.animate.clips'),
    "handles": ('model.handles', 'pipelines.anima.deformer'),
    "placement": ('model.placement', 'pipelines.ar.plane'),
    "motion": ('model.motion',),
    "rig_draft": ('model.rig_draft', 'pipelines.rig.draft'),
    "traits": ('model.traits',),
    "stored": ('model.stored',),
    "clip_binding": ('model.binding',),
    "io.scene_file": ('model.archive',),
    "checks": ('pipelines.checks',),
    "modeling": ('pipelines.sketch.modeling',),
    "raster": ('pipelines.sketch.raster',),
    "examples": ('pipelines.sketch.examples',),
    "drawing": ('pipelines.photo.drawing', 'model.drawing'),
    "rigging": ('pipelines.rig.rigging',),
    "posing": ('pipelines.rig.posing',),
    "motions": ('pipelines.animate.motions',),
    "retarget": ('pipelines.animate.retarget',),
    "animate": ('pipelines.animate.animate_drawing',),
    "playback": ('pipelines.animate.playback',),
    "io.preview": ('pipelines.animate.preview',),
    "remake": ('pipelines.remake',),
    "planner": ('pipelines.anima.planner',),
    "anima_examples": ('pipelines.anima.examples',),
    "screen_selection": ('pipelines.anima.selection',),
    "ar_walk": ('pipelines.ar.walk',),
    "io.ar_export": ('pipelines.ar.export',),
    "render": ('pictures.render',),
    "plotting": ('pictures.plotting',),
    "rig_figures": ('pictures.rig_figures',),
    "ar_render": ('pictures.ar_render',),
    "view_setup": ('pictures.view_setup',),
    "magictoon_paper_data": ('testsets.magictoon_tables',),
    "widgets.sketch_canvas": ('widgets.sketch.canvas',),
    "widgets.photo_panel": ('widgets.photo.panel',),
    "widgets.region_picker": ('widgets.photo.region_picker',),
    "widgets.rig_panel": ('widgets.rig.panel',),
    "widgets.rig_view": ('widgets.view.rig_view', 'widgets.three', 'widgets.view.pose_bar', 'pipelines.view'),
    "widgets.sphere_linker": ('widgets.rig.sphere_linker',),
    "widgets.animate_panel": ('widgets.animate.panel', 'pipelines.animate.drawn_path'),
    "widgets.viewport": ('widgets.view.viewport', 'widgets.three'),
    "widgets.drag": ('widgets.view.drag', 'widgets.three', 'pipelines.pick'),
    "widgets.gizmo": ('widgets.view.gizmo',),
    "widgets.pointer": ('widgets.view.pointer',),
    "widgets.lasso_tool": ('widgets.view.lasso',),
    "widgets.anima_panel": ('widgets.anima',),
    "widgets.ar_view": ('widgets.ar',),
}


def new_name(module: str) -> str:
    """The module that holds what ``module`` (a full dotted name) held, or ``module`` itself."""
    rel = module[len("creator_nb."):] if module.startswith("creator_nb.") else None
    return "creator_nb." + MOVED[rel][0] if rel in MOVED else module


class _Forward(types.ModuleType):
    """An old module name: attribute lookups go to the new homes."""

    def __init__(self, name: str, targets: tuple):
        super().__init__(name, f"Moved: see {', '.join('creator_nb.' + t for t in targets)}.")
        self.__targets = ["creator_nb." + t for t in targets]

    def __getattr__(self, attr):
        if attr.startswith("__"):
            raise AttributeError(attr)
        for target in self.__targets:
            mod = importlib.import_module(target)
            if hasattr(mod, attr):
                return getattr(mod, attr)
        raise AttributeError(f"module {self.__name__!r} (moved to {self.__targets[0]}) has no attribute {attr!r}")

    def __dir__(self):
        return sorted({n for t in self.__targets for n in dir(importlib.import_module(t))})


class _Loader(importlib.abc.Loader):
    def __init__(self, targets):
        self.targets = targets

    def create_module(self, spec):
        warnings.warn(f"{spec.name} moved to creator_nb.{self.targets[0]}; import it from there.",
                      DeprecationWarning, stacklevel=3)
        return _Forward(spec.name, self.targets)

    def exec_module(self, module):
        return None


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        if not fullname.startswith("creator_nb."):
            return None
        targets = MOVED.get(fullname[len("creator_nb."):])
        if targets is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Loader(targets))


def install() -> None:
    """Put the finder of old module names on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())
