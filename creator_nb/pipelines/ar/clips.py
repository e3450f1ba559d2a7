"""Which clip each model placed in a photo plays: copies of one model, each animated on its own.

MagicToon copies a model with a double tap ("a forest can be created by making a few copies of a
tree model", Feng et al., Sec. 4.3); here each copy (:class:`~creator_nb.model.placement.Placement`)
may play its own clip of the scene (``Placement.clip``, a clip's name) while walking its own path
(``Placement.walk``). A copy that names no clip plays the scene's playing clip, as the 3-D view
does; one naming ``""`` stands still. Every view of the photo, its PNG and GIF, and the AR GLB take
the clip of each placement from :func:`placement_clip`.
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import PhotoARError

__all__ = ["clip_choices", "placement_clip", "set_placement_clip", "placement_shapes", "FOLLOW", "STILL"]

#: ``Placement.clip`` values that name no clip: follow the scene's playing clip / stand still.
FOLLOW, STILL = None, ""


def clip_choices(scene, model) -> list:
    """The names of the scene's clips that can play on ``model`` (keys, and animating it), in order,
    each once."""
    from creator_nb.model.clip import Clip
    out = []
    for c in scene.clips:
        if isinstance(c, Clip) and not c.is_empty and c.animates(model) and c.name not in out:
            out.append(c.name)
    return out


def placement_clip(scene, p):
    """The clip placement ``p`` plays: the one its ``clip`` names (the first of that name animating
    its model), the scene's playing clip when it names none, None when it stands still (or the named
    clip is gone)."""
    from creator_nb.model.clip import Clip
    from creator_nb.pipelines.animate.playback import clip_for
    if not 0 <= p.model < len(scene.models):
        return None
    model = scene.models[p.model]
    if p.clip is FOLLOW:
        return clip_for(scene, model)
    if p.clip == STILL:
        return None
    for c in scene.clips:
        if isinstance(c, Clip) and c.name == p.clip and not c.is_empty and c.animates(model):
            return c
    return None


def set_placement_clip(scene, index, name):
    """Make placement ``index`` of ``scene.ar`` play the clip called ``name`` (None: the scene's, ''
    none); refuses a name no clip of its model has."""
    ar = scene.ar
    if ar is None or not 0 <= index < len(ar.placements):
        raise PhotoARError(f"There is no placed model {index}.", hint="Select a placed model first.")
    p = ar.placements[index]
    if name not in (FOLLOW, STILL) and name not in clip_choices(scene, scene.models[p.model]):
        raise PhotoARError(f"The model has no clip called {name!r}.",
                           hint="Make a clip for it first (Animate), or choose one of its clips.")
    p.clip = name
    return p


def placement_shapes(scene, t=None, poses=None) -> list:
    """Each placement's vertices ``(n, 3)`` (its model's frame) at time ``t`` (default the scene's)
    of its own clip, or None for one that shows what its model shows (it follows the scene's clip):
    the ``instance_shapes`` of :func:`creator_nb.pictures.ar_render.compose`. ``poses``: one pose per
    model being edited by hand (or None), used by the placements that follow the scene's clip."""
    from creator_nb.pipelines.animate.playback import vertices_at
    t = float(scene.current_time if t is None else t)
    out = []
    for p in (scene.ar.placements if scene.ar is not None else ()):
        if p.clip is FOLLOW or not 0 <= p.model < len(scene.models):
            out.append(None)
            continue
        clip = placement_clip(scene, p)
        model = scene.models[p.model]
        out.append(np.asarray(vertices_at(model, clip, float(clip.local_time(t)) if clip is not None else t,
                                          pose=None if clip is not None else model.pose), float))
    return out
