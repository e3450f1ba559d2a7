"""Facts declared once in creator_nb/constants.py are the ones the package uses."""
from __future__ import annotations

import inspect

import numpy as np
import pytest
from traitlets import TraitError

from creator_nb import constants
from creator_nb.constants import FPS, KEY_TIME_TOLERANCE, MAX_FPS, MIN_FPS, PREVIEW_FPS
from creator_nb.errors import AnimationError
from creator_nb.model.clip import SAMPLE_TRAITS, Clip
from creator_nb.model.handles import Handles
from creator_nb.model.scene import Scene


def test_the_frame_rate_of_a_new_scene_clip_and_motion_is_the_one_declared():
    from creator_nb.pipelines.animate.motions import builtin_motion

    assert Scene().fps == Clip().fps == FPS
    assert builtin_motion("walk").fps == FPS
    assert inspect.signature(builtin_motion).parameters["fps"].default == FPS


def test_gif_previews_default_to_the_preview_rate():
    from creator_nb.pipelines.animate.preview import write_gif
    from creator_nb.pipelines.ar.walk import export_gif

    for fn in (write_gif, export_gif):
        assert inspect.signature(fn).parameters["fps"].default == PREVIEW_FPS


@pytest.mark.parametrize("fps", [MIN_FPS, MAX_FPS])
def test_a_clip_takes_the_frame_rates_at_the_limits(fps):
    assert Clip(fps=fps).fps == fps


@pytest.mark.parametrize("fps", [MIN_FPS - 0.5, MAX_FPS + 1])
def test_a_clip_refuses_a_frame_rate_past_the_limits(fps):
    with pytest.raises(AnimationError, match=f"between {MIN_FPS} and {MAX_FPS}"):
        Clip(fps=fps)


@pytest.mark.parametrize("fps", [MIN_FPS, MAX_FPS])
def test_a_scene_takes_the_same_frame_rates_as_a_clip(fps):
    assert Scene(fps=fps).fps == fps
    for bad in (MIN_FPS - 0.5, MAX_FPS + 1):
        with pytest.raises(TraitError, match=f"between {MIN_FPS} and {MAX_FPS}"):
            Scene(fps=bad)


def test_clip_and_handle_keys_closer_than_the_key_tolerance_are_one_key():
    near, far = 0.5 + KEY_TIME_TOLERANCE / 2, 0.5 + 10 * KEY_TIME_TOLERANCE
    clip = Clip(joint_names=["root"])
    clip.set_key(0.5, np.array([[0.0, 0.0, 0.0, 1.0]]), snap=False)
    clip.set_key(near, np.array([[0.0, 0.0, 0.0, 1.0]]), snap=False)
    assert clip.n_keys == 1
    clip.set_key(far, np.array([[0.0, 0.0, 0.0, 1.0]]), snap=False)
    assert clip.n_keys == 2
    clip.set_transform_key(0.5, snap=False)
    clip.set_transform_key(near, snap=False)
    assert len(clip.model_times) == 1

    handles = Handles(labels=["a"], b=np.array([0]), group=np.array([0]), rest=np.zeros((1, 3)), bc=np.zeros((1, 3)))
    handles.set_key(0.5)
    handles.set_key(near)
    assert len(handles.key_times) == 1
    handles.set_key(far)
    assert len(handles.key_times) == 2


def _clip():
    clip = Clip(joint_names=["root", "arm"])
    clip.set_keys([0.0, 1.0], np.tile([0.0, 0.0, 0.0, 1.0], (2, 2, 1)))
    clip.set_transform_key(0.0)
    clip.set_transform_key(1.0, position=(1.0, 0.0, 0.0))
    return clip


_CHANGES = {
    "joint_names": lambda c: setattr(c, "joint_names", ["hip", "hand"]),
    "times": lambda c: setattr(c, "times", np.array([0.0, 2.0])),
    "rotations": lambda c: setattr(c, "rotations", np.tile([0.0, 0.0, 0.6, 0.8], (2, 2, 1))),
    "root_translation": lambda c: setattr(c, "root_translation", np.ones((2, 3))),
    "model_times": lambda c: setattr(c, "model_times", np.array([0.0, 2.0])),
    "model_position": lambda c: setattr(c, "model_position", np.ones((2, 3))),
    "model_rotation": lambda c: setattr(c, "model_rotation", np.tile([0.0, 0.6, 0.0, 0.8], (2, 1))),
    "model_scale": lambda c: setattr(c, "model_scale", np.full((2, 3), 2.0)),
    "pivot": lambda c: setattr(c, "pivot", np.ones(3)),
    "interpolation": lambda c: setattr(c, "interpolation", "catmull_rom"),
    "fps": lambda c: setattr(c, "fps", 30.0),
    "duration": lambda c: setattr(c, "duration", 3.0),
    "loop": lambda c: setattr(c, "loop", False),
}


def test_every_sample_trait_is_exercised_here():
    assert set(_CHANGES) == set(SAMPLE_TRAITS)


@pytest.mark.parametrize("name", SAMPLE_TRAITS)
def test_changing_a_sample_trait_clears_the_clip_cache(name):
    clip = _clip()
    baked = clip.bake()
    assert clip.cached("probe", lambda: 1) == 1
    _CHANGES[name](clip)
    assert clip.cached("probe", lambda: 2) == 2      # recomputed: the cache was cleared
    assert clip.bake() is not baked


def test_a_trait_outside_the_sample_traits_keeps_the_cache():
    clip = _clip()
    baked = clip.bake()
    clip.name = "renamed"
    assert clip.bake() is baked


def test_the_constants_module_lists_what_it_declares():
    public = {n for n in vars(constants) if n.isupper()}
    assert public == set(constants.__all__)
