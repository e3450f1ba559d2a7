"""Making a model again without losing its animation: carry the rig and clips over, or undo.

Pressing *Make 3D* again builds a new model from the drawing. The old model's
work must not be lost with it:

* its **rig** is carried over when the old model had one: the same skeleton
  (joint positions in the world, the same joint names) is rigged onto the new
  mesh with fresh bone-heat weights (:func:`creator_nb.pipelines.rig.rigging.rig_model`), its
  pose is kept, and so are the joints placed in the Rig step (to adjust them and
  rig again);
* its **clips** are aimed at the new model (by :func:`creator_nb.model.clip.model_uid`).
  Whole-model keys (MagicToon's two endpoints, CREATOR's motion path) play at
  once, turning about the new model's centre; bone keys play when the new
  model's skeleton has their joints, otherwise they are kept, waiting for a
  rig with those joints, and the status says so;
* the **joints placed** in the Rig step on the old model but not rigged yet
  (``model.rig_draft``) move to the new model where they still fall on it (their
  place in the drawing, at the new model's depth; :func:`creator_nb.model.rig_draft.carry_placed`);
* when no new model takes the replaced models' place (a new photo's regions), their **clips leave
  the scene with them** (:func:`creator_nb.model.binding.left_behind`): a clip that moves no model
  in the scene neither plays nor sets the timeline's length;
* the **placements in the AR photo** follow their models: a kept model's to its new index, a
  replaced model's to the model taking its place, and those of a model nothing replaces leave;
* :func:`undo_remake` puts the previous models, drawing, clips, clip targets and placements back.

The same record serves every step that replaces the scene's models: *Make 3D*,
*From photo* (a photo's regions, merging them) and *Open mesh*.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from creator_nb.errors import CreatorError, RemakeError

__all__ = ["Remake", "replace_models", "undo_remake", "can_undo_remake", "UNDO_DEPTH"]

#: How many Make 3D steps can be undone (each keeps the models it replaced in memory).
UNDO_DEPTH = 8


@dataclass
class Remake:
    """What one step that replaced the scene's models replaced, what it kept, and how to put it back.

    The steps: *Make 3D* (one model from the sketch), *From photo* (a photo's region models,
    regions merged), *Open mesh* (a mesh file).

    Attributes
    ----------
    new : Model or None
        The model that takes the replaced models' place (their rig, clips and placed joints go
        to it); None when the step made several new models (a new photo): clips are detached then.
    models, selection, drawing
        The scene's models, selection and drawing before.
    after : list of Model
        The scene's models after (models kept, such as unmerged regions, and the new ones).
    action : str
        The step's name, for the status line and the undo button ("Make 3D", "From photo", "Open mesh").
    aims : list of (Clip, target, target_uid, pivot)
        Each clip carried over, as it was aimed before.
    playing : list of Clip
        Clips that play on the new model.
    waiting : list of Clip
        Clips kept whose bone keys need a rig with their joints.
    detached : list of Clip
        Clips of replaced models that no model took over: removed from the scene (undoing brings
        them back).
    removed : list of (int, Clip)
        Where each detached clip was in ``scene.clips`` (:meth:`Scene.remove_clips`).
    clip_index : int
        ``scene.clip_index`` before.
    placements : tuple or None
        ``(ar, placements, their model indices, selected)``: ``scene.ar`` and its placements
        before, when it had any.
    rigged_from : str
        Name of the model whose rig the new model got ('' for none).
    rig_problem : str
        Why the rig could not be carried over ('' when it was, or there was none).
    rig_warnings : list of str
    joints_carried, joints_dropped : list of str
        Template joints placed on a replaced model (not rigged yet) that now are on the new
        model, and those that do not fall on it.
    """

    new: object
    models: list
    selection: int
    drawing: object
    after: list = None
    action: str = "Make 3D"
    aims: list = field(default_factory=list)
    playing: list = field(default_factory=list)
    waiting: list = field(default_factory=list)
    detached: list = field(default_factory=list)
    removed: list = field(default_factory=list)
    clip_index: int = 0
    placements: tuple = None
    rigged_from: str = ""
    rig_problem: str = ""
    rig_warnings: list = field(default_factory=list)
    joints_carried: list = field(default_factory=list)
    joints_dropped: list = field(default_factory=list)

    def __post_init__(self):
        if self.after is None:
            self.after = [] if self.new is None else [self.new]

    def describe(self) -> str:
        """One or two sentences for the status line (plain text)."""
        out = []
        if self.rigged_from:
            out.append(f"The new model has {self.rigged_from!r}'s rig (the same joints, new weights)"
                       + (f": {' '.join(self.rig_warnings)}" if self.rig_warnings else "."))
        elif self.rig_problem:
            out.append(f"The previous rig did not fit the new model ({self.rig_problem}).")
        if self.joints_carried:
            out.append(f"Kept {len(self.joints_carried)} placed joint(s) on it"
                       + (f"; {_names(self.joints_dropped)} did not fall on the new model: place "
                          f"{'it' if len(self.joints_dropped) == 1 else 'them'} again in the Rig tab."
                          if self.joints_dropped else "."))
        elif self.joints_dropped:
            out.append(f"The placed joints ({_names(self.joints_dropped)}) do not fall on the new model: "
                       "place them again in the Rig tab.")
        if self.playing:
            out.append(f"Kept {len(self.playing)} animation clip(s) on it ("
                       + ", ".join(c.name for c in self.playing) + ").")
        if self.waiting:
            out.append(f"Kept {len(self.waiting)} clip(s) that move joints ("
                       + ", ".join(c.name for c in self.waiting) + "): they play once the new model is "
                       "rigged with the same joints.")
        if self.detached:
            out.append(f"Removed {len(self.detached)} clip(s) (" + ", ".join(c.name for c in self.detached)
                       + ") with the replaced model(s): they moved none of the new ones.")
        if self.models:
            out.append(f"Undo {self.action} brings the previous model"
                       + ("s" if len(self.models) > 1 else "") + " back.")
        return " ".join(out)


def _names(joints):
    return ", ".join(j.replace("_", " ") for j in joints)


def _centre(V):
    V = np.asarray(V, float)
    return 0.5 * (V.min(axis=0) + V.max(axis=0))


def _rig_source(models):
    """The old model whose rig to carry over: the only rigged one (None when none or several)."""
    rigged = [m for m in models if m.is_rigged]
    return rigged[0] if len(rigged) == 1 else None


def _same(a, b) -> bool:
    """The same model, or a copy of it (a renumbered region keeps its model's id)."""
    uid = a.meta.get("uid")
    return a is b or bool(uid) and uid == b.meta.get("uid")


def _in(model, models) -> bool:
    return any(model is m for m in models)


def _same_drawing(old, was_drawing, drawing) -> bool:
    """Whether ``old`` was made from the drawing the new models come from (``drawing``: a photo's
    DrawingResult, or None for the sketch)."""
    from_photo = was_drawing is not None and _in(old, was_drawing.models)
    if drawing is None:
        return not from_photo and "work_frame" in (old.meta or {})
    a, b = was_drawing.picture if from_photo else None, drawing.picture
    return from_photo and (a is b or a is not None and b is not None and a.shape == b.shape
                           and np.array_equal(a, b))


def replace_models(scene, new, *, drawing=None, action="Make 3D", carry_rig=True) -> Remake:
    """Put ``new`` in place of the scene's models, carrying the rig, placed joints and clips over.

    Parameters
    ----------
    scene : Scene
    new : Model or list of Model
        The scene's models from now on. Models of the old list found again (the same object, or a
        copy with the same :func:`~creator_nb.model.clip.model_uid`) are kept as they are. When
        exactly one model is new, it takes the replaced models' place: it may get the replaced
        model's skeleton, weights, pose and placed joints here, and their clips are aimed at it.
    drawing : DrawingResult, optional
        The photo the new models come from (``scene.drawing`` after); None: the sketch or a file.
    action : str
        The step's name for the status line and the undo button.
    carry_rig : bool
        Carry the rig and the placed joints over (Make 3D, From photo); False for a model that
        brings its own (Open mesh). Clips are carried either way.

    Returns
    -------
    Remake
        What was kept; give it to :func:`undo_remake` to go back.
    """
    from creator_nb.model.binding import belongs_to, left_behind
    from creator_nb.model.clip import Clip
    from creator_nb.model.rig_draft import RigDraft
    from creator_nb.pipelines.rig.draft import carry_placed
    from creator_nb.pipelines.rig.rigging import rig_model
    after = list(new) if isinstance(new, (list, tuple)) else [new]
    old = list(scene.models)
    gone = [m for m in old if not any(_same(m, n) for n in after)]
    fresh = [n for n in after if not any(_same(m, n) for m in old)]
    heir = fresh[0] if len(fresh) == 1 and gone else None
    rec = Remake(new=heir, models=old, selection=scene.selection, drawing=scene.drawing, after=after,
                 action=action, clip_index=scene.clip_index)
    src = _rig_source(gone) if heir is not None and carry_rig and not heir.is_rigged else None
    if src is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")       # rig_model returns its warnings too
                rec.rig_warnings = list(rig_model(heir, src.skeleton.copy()) or [])
            if src.pose is not None:
                heir.pose = src.pose.copy()
            rec.rigged_from = src.name
            draft = getattr(src, "rig_draft", None)
            if draft is not None and draft.placed:
                # the placed joints (on the model in the world, or on the photo), to adjust and rig again
                carried = RigDraft()
                carried.set_placed(draft.placed, draft.placed_on)
                carried.rigged = draft.rigged
                heir.rig_draft = carried
        except CreatorError as exc:
            rec.rig_problem = exc.message
    if heir is not None and carry_rig and heir.rig_draft is None:
        # joints placed in the Rig step but not rigged yet: onto the new model where they fall on it
        drafts = [m for m in gone if m.rig_draft is not None and m.rig_draft.placed]
        sel = scene.selected
        was = next((m for m in drafts if m is sel), drafts[0] if len(drafts) == 1 else None)
        if was is not None:
            carried, dropped = carry_placed(was.rig_draft, was, heir,
                                            _same_drawing(was, rec.drawing, drawing))
            if carried is not None:
                heir.rig_draft = carried
                rec.joints_carried = list(carried.placed)
            rec.joints_dropped = dropped
    moved = []
    if heir is None:
        rec.detached = left_behind(scene.clips, gone, after)
    else:
        for clip in scene.clips:
            was = next((m for m in gone if belongs_to(clip, m)), None) if isinstance(clip, Clip) else None
            if was is not None:
                rec.aims.append((clip, clip.target, clip.target_uid, clip.pivot.copy()))
                moved.append((clip, was))
    with scene.hold_trait_notifications():
        for clip, was in moved:
            with clip.hold_trait_notifications():
                if len(clip.model_times) and heir.V is not None and len(heir.V) and was.V is not None \
                        and len(was.V):
                    clip.pivot = clip.pivot + (_centre(heir.V) - _centre(was.V))
                clip.aim_at(heir)
            (rec.playing if clip.animates(heir) else rec.waiting).append(clip)
        rec.removed = scene.remove_clips(rec.detached)
        scene.set_models(after)
        scene.drawing = drawing   # where the models come from now: a photo, or not one
        rec.placements = _follow_models(scene.ar, old, after, heir)
    return rec


def _follow_models(ar, old, after, heir):
    """Point the AR placements of ``old`` models at the same models in ``after`` (a replaced one's
    at ``heir``), dropping those of models nothing replaces; returns what :func:`undo_remake` needs
    to put them back (None when there are none)."""
    if ar is None or not ar.placements:
        return None
    before = (ar, list(ar.placements), [p.model for p in ar.placements], ar.selected)
    keep = []
    for p in ar.placements:
        m = old[p.model] if 0 <= p.model < len(old) else None
        k = next((k for k, n in enumerate(after) if m is not None and _same(m, n)), None)
        if k is None and m is not None and heir is not None:
            k = next(k for k, n in enumerate(after) if n is heir)
        if k is not None:
            p.model = k
            keep.append(p)
    with ar.hold_trait_notifications():
        sel = before[1][ar.selected] if 0 <= ar.selected < len(before[1]) else None
        ar.placements = keep
        ar.selected = next((i for i, p in enumerate(keep) if p is sel), len(keep) - 1 if keep else -1)
    return before


def can_undo_remake(scene, rec) -> bool:
    """Whether ``rec`` can still be undone: the scene shows the models it left, and no other."""
    return rec is not None and len(scene.models) == len(rec.after) \
        and all(a is b for a, b in zip(scene.models, rec.after))


def undo_remake(scene, rec) -> None:
    """Put back the models, selection, drawing, clip targets, the clips that left with the models
    and the AR placements that ``rec`` replaced or changed.

    Clips made since stay in the scene. Raises :class:`~creator_nb.errors.RemakeError`
    when the scene no longer shows the models ``rec`` left (another model was made or opened).
    """
    if not can_undo_remake(scene, rec):
        raise RemakeError(f"The model that {rec.action} made is no longer the scene's model, so "
                          "the previous one cannot come back.",
                          "Open a saved scene to get an older model back.")
    with scene.hold_trait_notifications():
        for clip, target, uid, pivot in rec.aims:
            with clip.hold_trait_notifications():
                clip.target, clip.target_uid, clip.pivot = target, uid, pivot
        scene.set_models(rec.models, select=rec.selection)
        scene.restore_clips(rec.removed, rec.clip_index if rec.removed else None)
        scene.drawing = rec.drawing
        if rec.placements is not None and rec.placements[0] is scene.ar:   # the same photo
            ar, placements, indices, selected = rec.placements
            with ar.hold_trait_notifications():
                for p, k in zip(placements, indices):
                    p.model = k
                ar.placements = placements
                ar.selected = selected
