"""A photographed drawing's regions as one character model in parts, as the sketch's parts are.

MagicToon (Feng et al., "MagicToon: A 2D-to-3D creative cartoon modeling
system with mobile AR") makes one model per region; rigged one by one, each
region takes weight from every bone near it, so a belly under an arm drawn
over it moves with the arm. Here a character's regions become the parts of one
model (:attr:`~creator_nb.model.scene.Model.parts`), as the sketch's strokes
do (Dvorožňák et al., "Monster Mash: a single-view approach to casual 3D
modeling and animation"): the largest region is the body (part 0), the others
are parts drawn in front of it or behind it
(:func:`creator_nb.algorithms.photo.layers.drawn_over`), and bone-heat rigging
keeps each bone's weight on the parts its chain runs through
(:mod:`creator_nb.algorithms.rig.part_weights`). Given the skeleton, a region
that holds a limb's bones besides the trunk's (arms drawn in one line with the
torso) is split at the limb (:func:`~creator_nb.algorithms.rig.part_weights.split_chains`).

The regions' meshes are kept as they are (their places, depths, textures,
packed into one image), so the model looks as the regions do; the
:class:`~creator_nb.model.drawing.DrawingResult` keeps its per-region models
for merging.
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.photo import layers as _layers
from creator_nb.algorithms.rig import part_weights as _pw
from creator_nb.errors import ModelingError
from creator_nb.model.scene import BODY_PART, MAX_PARTS, Model

__all__ = ["character_model", "character_models", "region_layers", "split_limbs", "SPARE_PARTS"]

#: Part numbers left free for limbs split off a region (:func:`split_limbs`).
SPARE_PARTS = 8


def region_layers(masks):
    """The body and each region's part number and side.

    Parameters
    ----------
    masks : list of (H, W) bool
        One character's regions.

    Returns
    -------
    body : int
        The index of the body: the largest region not drawn over another
        (the largest region when every one is).
    sides : list of str
        Per region, ``'front'`` or ``'back'`` of the body (the body's own: ``'front'``).
    over : (r, r) bool
        From :func:`~creator_nb.algorithms.photo.layers.drawn_over`.
    """
    over = _layers.drawn_over(masks)
    area = np.array([int(np.asarray(m).sum()) for m in masks])
    base = np.flatnonzero(~over.any(axis=1))
    body = int(base[np.argmax(area[base])]) if len(base) else int(np.argmax(area))
    return body, _layers.sides(over, body), over


def character_model(result, indices=None, *, skeleton=None, name=None) -> Model:
    """One model whose parts are a drawing's regions.

    Parameters
    ----------
    result : DrawingResult
        What :func:`creator_nb.pipelines.photo.drawing.from_drawing` made.
    indices : list of int, optional
        The regions (0-based model indices) that make the character (default: all).
    skeleton : Skeleton, optional
        In the models' world frame; a region holding the bones of a limb and of
        the trunk is split at the limb (a part of its own).
    name : str, optional
        Default: the drawing's name (``options['name']``).

    Returns
    -------
    Model
        ``parts`` (n,) each vertex's part (0 the body; past
        ``MAX_PARTS - SPARE_PARTS`` regions the smallest ones are the body's too), ``part_sides`` the
        others' sides, ``meta['regions']`` each region's vertex range, part
        and number, ``meta['split']`` the limbs split off a region; the
        regions' textures packed into one.
    """
    models = list(result.models)
    indices = list(range(len(models))) if indices is None else [int(i) for i in indices]
    if not indices:
        raise ModelingError("There is no region to make the character of.", hint="Upload a photo of a drawing.")
    ms = [models[i] for i in indices]
    body, region_sides, _ = region_layers([result.masks[i] for i in indices])
    order = [body] + [k for k in range(len(ms)) if k != body]       # the body is part 0
    number = {k: BODY_PART + order.index(k) for k in range(len(ms))}
    if len(ms) > MAX_PARTS - SPARE_PARTS:     # a speckled photo: its smallest regions go with the body
        area = [int(np.asarray(result.masks[i]).sum()) for i in indices]
        keep = set(sorted(order[1:], key=lambda k: -area[k])[:MAX_PARTS - SPARE_PARTS - 1])
        small = [k for k in order[1:] if k not in keep]
        kept = [k for k in order[1:] if k in keep]
        number = {body: BODY_PART, **{k: 1 + i for i, k in enumerate(kept)}, **{k: BODY_PART for k in small}}
    atlas, places = _layers.pack_textures([m.texture for m in ms])
    starts = np.cumsum([0] + [len(m.V) for m in ms])
    V = np.vstack([m.V for m in ms])
    F = np.vstack([np.asarray(m.F) + starts[k] for k, m in enumerate(ms)])
    UV = np.vstack([_layers.atlas_uv(m.UV, places[k], atlas.shape) for k, m in enumerate(ms)])
    labels = np.concatenate([np.full(len(m.V), number[k], np.int64) for k, m in enumerate(ms)])
    part_sides = {str(number[k]): region_sides[k] for k in range(len(ms)) if number[k] != BODY_PART}
    meta = dict(ms[0].meta)
    meta.pop("region", None)
    meta.pop("region_area_px", None)
    meta["boundary"] = [int(b) + int(starts[k]) for k, m in enumerate(ms) for b in m.meta.get("boundary", [])]
    meta["regions"] = [{"region": int(m.meta.get("region", indices[k] + 1)), "part": int(number[k]),
                        "side": region_sides[k], "start": int(starts[k]), "stop": int(starts[k + 1])}
                       for k, m in enumerate(ms)]
    meta["split"] = []
    meta["kind"] = "character"
    timings = {}
    for m in ms:
        for step, t in m.meta.get("timings", {}).items():
            timings[step] = timings.get(step, 0.0) + t
    meta["timings"] = timings
    if name is None:
        name = str(result.options.get("name", "drawing"))
    model = Model(name=name, V=V, F=F, UV=UV, texture=atlas, meta=meta, parts=labels, part_sides=part_sides)
    if skeleton is not None:
        split_limbs(model, skeleton)
    return model


def split_limbs(model, skeleton):
    """Give the limbs drawn in one region with the trunk parts of their own (in place).

    :func:`~creator_nb.algorithms.rig.part_weights.split_chains` on the
    model's parts: a part holding the bones of the trunk and of a limb (an arm
    drawn in one line with the torso) gives the limb's nearest vertices a new
    part on the split part's side.

    Parameters
    ----------
    model : Model
        With ``parts`` (from :func:`character_model`).
    skeleton : Skeleton
        In the model's world frame.

    Returns
    -------
    list of dict
        ``meta['split']``: each new part, the part it came from and the limb's first joint.
    """
    labels, split = _pw.split_chains(model.V, model.F, model.parts, skeleton.J, skeleton.P,
                                     _pw.limb_chains(list(skeleton.names), skeleton.P), body=BODY_PART,
                                     max_parts=MAX_PARTS)
    if not split:
        return []
    sides = dict(model.part_sides)
    for new, (part, _limb) in split.items():
        sides[str(new)] = sides.get(str(part), "front")
    done = list(model.meta.get("split", [])) + [
        {"part": int(new), "from_part": int(p), "limb": str(skeleton.names[c])} for new, (p, c) in split.items()]
    with model.hold_trait_notifications():
        model.parts = labels
        model.part_sides = sides
        model.meta = {**model.meta, "split": done}
    return done


def character_models(result, *, skeleton=None):
    """One model in parts per character on the sheet (:func:`characters_of`), the largest first."""
    from creator_nb.pipelines.photo.drawing import characters_of

    chars = characters_of(result.models)
    base = str(result.options.get("name", "drawing"))
    out = []
    for c, idx in chars.items():
        name = base if len(chars) == 1 else f"{base}-character{c}"
        m = character_model(result, idx, skeleton=skeleton, name=name)
        m.meta = {**m.meta, "character": int(c)}
        out.append(m)
    return out
