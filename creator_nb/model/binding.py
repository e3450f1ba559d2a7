"""Which model a clip animates: bound by id when the clip joins a scene, not found by name.

A clip that knows its model's :func:`~creator_nb.model.clip.model_uid` drives
that model only, whatever it is called and however many models share its
name. Clips made without a model (:func:`creator_nb.pipelines.animate.retarget.retarget`,
:func:`creator_nb.pipelines.animate.motions.builtin_motion`, an older scene file) name their
model, or none; they are bound when they are added to a scene:

* a clip naming a model binds to the one model of that name whose joints fit
  its keys; when two models of that name fit, it is refused with
  :class:`~creator_nb.errors.ClipTargetError` (say which with
  ``scene.add_clip(clip, model=...)``, which also refuses a model lacking the
  clip's joints);
* a clip naming none binds to the one model its keys fit; when several fit
  (the pieces of one drawing rigged with one skeleton) it drives them all,
  as before;
* a clip that fits no model yet waits and is bound when a model it fits
  joins the scene.

A clip belongs to the model it plays on or is bound to by id (:func:`belongs_to`); when a step
replaces the scene's models and no new model takes a replaced one's place, its clips are
:func:`left_behind` and leave the scene with it (:func:`creator_nb.pipelines.remake.replace_models`,
undoably).

Scene files keep the binding (``target_uid``); files written before it
existed open as they did (their clips are bound when they are unambiguous).
"""
from __future__ import annotations

from creator_nb.errors import ClipTargetError

__all__ = ["fitting_models", "bind_clip", "bind_added", "bind_waiting", "belongs_to", "left_behind"]


def _joints_fit(clip, model) -> bool:
    sk = model.skeleton
    return not clip.n_keys or (sk is not None and list(sk.names) == list(clip.joint_names))


def fitting_models(clip, models) -> list:
    """The models an unbound clip could mean: its named model(s) (any, when it names none)
    whose skeleton has the clip's joints."""
    named = [m for m in models if not clip.target or m.name == clip.target]
    return [m for m in named if _joints_fit(clip, m)]


def _names(models):
    return ", ".join(repr(m.name) for m in models)


def bind_clip(clip, models, model=None):
    """Aim ``clip`` at ``model`` (one of ``models``), or at the one model it fits; return it.

    Raises
    ------
    ClipTargetError
        ``model`` is not among ``models`` or lacks the clip's joints; or, with no
        ``model``, none or several models fit. The clip is left as it was.
    """
    models = list(models)
    if model is not None:
        if not any(m is model for m in models):
            raise ClipTargetError(f"model {model.name!r} is not in the scene, so clip {clip.name!r} "
                                  "cannot play on it.", "Add the model to the scene first.")
        if not _joints_fit(clip, model):
            have = "no skeleton" if model.skeleton is None else \
                f"the joints {', '.join(list(model.skeleton.names)[:4])}…"
            raise ClipTargetError(
                f"clip {clip.name!r} moves the joints {', '.join(list(clip.joint_names)[:4])}… but "
                f"model {model.name!r} has {have}.",
                "Rig the model with those joints, or retarget the motion onto its skeleton "
                "(creator_nb.pipelines.animate.retarget).")
        return clip.aim_at(model)
    fits = fitting_models(clip, models)
    if len(fits) == 1:
        return clip.aim_at(fits[0])
    what = f"model {clip.target!r}" if clip.target else "a model"
    if not fits:
        named = [m for m in models if m.name == clip.target]
        if named:
            return bind_clip(clip, models, named[0])     # says which joints are missing
        raise ClipTargetError(f"clip {clip.name!r} is for {what}, but no model in the scene fits it"
                              + (f" (the models are {_names(models)})." if models else " (it has none)."),
                              "Add the model first, or say which: scene.add_clip(clip, model=...).")
    raise ClipTargetError(f"clip {clip.name!r} is for {what}, and {len(fits)} models fit it "
                          f"({_names(fits)}).",
                          "Say which: scene.add_clip(clip, model=scene.models[i]) or clip.aim_at(model).")


def bind_added(added, models) -> None:
    """Bind clips joining a scene (``scene.clips = ...``): see the module docstring.

    All are checked before any is aimed, so a refusal changes no clip.

    Raises
    ------
    ClipTargetError
        A clip names a model that two models of the scene answer to.
    """
    from creator_nb.model.clip import Clip
    models = list(models)
    aims = []
    for clip in added:
        if not isinstance(clip, Clip) or clip.target_uid:
            continue
        fits = fitting_models(clip, models)
        if len(fits) == 1:
            aims.append((clip, fits[0]))
        elif clip.target and fits:
            bind_clip(clip, models)                      # raises: two models answer to its name
    for clip, model in aims:
        clip.aim_at(model)


def bind_waiting(clips, models) -> None:
    """Bind the unbound clips that now fit exactly one model (models joined the scene); never raises."""
    from creator_nb.model.clip import Clip
    models = list(models)
    for clip in clips:
        if isinstance(clip, Clip) and not clip.target_uid:
            fits = fitting_models(clip, models)
            if len(fits) == 1:
                clip.aim_at(fits[0])


def belongs_to(clip, model) -> bool:
    """Whether ``clip`` is ``model``'s: it plays on it, or it is bound to it by id (bone keys
    waiting for a rig with their joints)."""
    return clip.animates(model) or bool(clip.target_uid) and clip.drives(model)


def left_behind(clips, gone, models) -> list:
    """The clips (Clip objects of ``clips``, in order) that belong to a model of ``gone``
    (:func:`belongs_to`) and that no model of ``models`` (the scene's models from now on) answers
    to: they would move no model in the scene."""
    from creator_nb.model.clip import Clip
    gone, models = list(gone), list(models)
    return [c for c in clips if isinstance(c, Clip) and any(belongs_to(c, m) for m in gone)
            and not any(c.drives(m) for m in models)]
