"""The timeline's whole-model keys: move, turn and size the model into CREATOR's key slots.

CREATOR (Zhou et al., *CREATOR*, "Keyframe Animation" and its "normal
deformation animation") keys the whole model's translation, rotation and
scale at the six key positions, beside the bone keys. Here five sliders
(*x*, *y*, *z*, *turn*, *size*) show the playing clip's whole-model
transform at the current time and move the model in the 3-D view as they are
dragged; *set key* then keys that transform together with the bone pose
(:meth:`~creator_nb.widgets.timeline.keys.KeysMixin.set_key`). The keys are the
clip's ``model_*`` traits: saved with the scene, played in every view, and
exported to glTF as the model node's TRS animation.
"""
from __future__ import annotations

import ipywidgets as W
import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.model.clip import Clip

__all__ = ["ModelKeysMixin"]

#: How far the move sliders reach, in model sizes either way.
REACH_SIZES = 3.0


class ModelKeysMixin:
    """Whole-model keys (a part of :class:`~creator_nb.widgets.timeline.panel.Timeline`)."""

    def _build_model_keys(self):
        lay = W.Layout(width="230px")
        tip = ("CREATOR's whole-model keys: {}. Set key keys it with the pose, at the current time.")
        self.move_x = W.FloatSlider(value=0.0, min=-3, max=3, step=0.01, description="x", layout=lay,
                                    continuous_update=True, tooltip=tip.format("move the whole model left / right"))
        self.move_y = W.FloatSlider(value=0.0, min=-3, max=3, step=0.01, description="y", layout=lay,
                                    continuous_update=True, tooltip=tip.format("move the whole model up / down"))
        self.move_z = W.FloatSlider(value=0.0, min=-3, max=3, step=0.01, description="z", layout=lay,
                                    continuous_update=True, tooltip=tip.format("move the whole model nearer / further"))
        self.key_turn = W.FloatSlider(value=0.0, min=-180, max=180, step=5, description="turn", layout=lay,
                                  continuous_update=True, tooltip=tip.format("turn the whole model around"))
        self.grow = W.FloatLogSlider(value=1.0, base=2, min=-2, max=2, step=0.05, description="size", layout=lay,
                                     continuous_update=True, tooltip=tip.format("grow or shrink the whole model"))
        self.model_sliders = (self.move_x, self.move_y, self.move_z, self.key_turn, self.grow)
        for s in self.model_sliders:
            s.add_class("creator-model-key")
            s.observe(self._on_model_slider, "value")
        self._model_moved = False      # the sliders were moved since the last key or time change
        # two or three sliders a row: the timeline stays as narrow as the 3-D view above it
        box = W.HBox(list(self.model_sliders), layout=W.Layout(flex_flow="row wrap", align_items="center",
                                                               max_width="480px"))
        box.add_class("creator-timeline-model-keys")
        # shown on demand: the timeline stays short enough to fit under the 3-D view in a 768 px window
        box.layout.display = "none"
        self.model_keys_toggle = W.ToggleButton(
            value=False, description="move model", icon="arrows",
            tooltip="Move, turn or grow the whole model for a key (CREATOR's whole-model keys: "
                    "translation, rotation and scale keyed with the pose)")
        self.model_keys_toggle.add_class("creator-model-keys-toggle")
        self.model_keys_toggle.observe(
            lambda c: setattr(box.layout, "display", "flex" if c["new"] else "none"), "value")
        return box

    # ------------------------------------------------------------ state
    def model_transform(self):
        """The sliders' transform: ``position (3,)``, ``rotation (4,)`` xyzw, ``scale (3,)``."""
        pos = np.array([self.move_x.value, self.move_y.value, self.move_z.value], float)
        rot = Rotation.from_euler("y", self.key_turn.value, degrees=True).as_quat()
        return pos, rot, np.full(3, float(self.grow.value))

    def _sliders_at_rest(self) -> bool:
        pos, rot, sc = self.model_transform()
        return bool(np.allclose(pos, 0) and abs(self.key_turn.value) < 1e-9 and np.allclose(sc, 1))

    def _sync_model_sliders(self):
        """Show the clip's whole-model transform at the current time on the sliders."""
        clip = self.clip
        m = self._key_model()
        pos, rot, sc = (np.zeros(3), np.array([0, 0, 0, 1.0]), np.ones(3)) if clip is None \
            else clip.sample_transform(self.scene.current_time)
        yaw = float(np.degrees(2.0 * np.arctan2(rot[1], rot[3])))
        yaw = (yaw + 180.0) % 360.0 - 180.0
        if m is not None and m.V is not None and len(m.V):
            reach = REACH_SIZES * max(float(np.ptp(np.asarray(m.V), axis=0).max()), 1e-3)
        else:
            reach = 3.0
        self._setting = True
        try:
            for s, v in zip((self.move_x, self.move_y, self.move_z), pos):
                s.min, s.max, s.step = -reach, reach, reach / 300
                s.value = float(np.clip(v, -reach, reach))
            self.key_turn.value = yaw
            self.grow.value = float(np.clip(np.mean(sc), 0.25, 4.0))
        finally:
            self._setting = False
        self._model_moved = False
        if getattr(self, "_previewed", None) is not None and (clip is None or not len(clip.model_times)):
            mesh = self.viewport.mesh_of(self._previewed) if self.viewport is not None else None
            if mesh is not None:        # a move that was not keyed goes when the time changes
                with mesh.hold_sync():
                    mesh.position, mesh.quaternion, mesh.scale = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0)
            self._previewed = None

    def _on_model_slider(self, change):
        """A slider moved: the model moves in the 3-D view (keyed on *set key*)."""
        if self._setting:
            return
        self._model_moved = True
        m = self._key_model()
        if m is None or self.viewport is None:
            return
        self._stop_browser()              # the kernel shows the model while it is being moved
        self._editing = True
        mesh = self.viewport.mesh_of(m)
        if mesh is None:
            return
        self._previewed = m
        probe = Clip(pivot=self._pivot_for(m))
        pos, rot, sc = self.model_transform()
        probe.set_transform_key(0.0, position=pos, rotation=rot, scale=sc)
        p, q, s = probe.node_transform(0.0)
        with mesh.hold_sync():
            mesh.position = tuple(map(float, p))
            mesh.quaternion = tuple(map(float, q))
            mesh.scale = tuple(map(float, s))

    def _pivot_for(self, m):
        clip = self.clip
        if clip is not None and (len(clip.model_times) or np.any(clip.pivot != 0)):
            return np.asarray(clip.pivot, float)
        return np.asarray(m.V, float).mean(axis=0)

    def _slider_state(self):
        """What the sliders say now: ``(transform, moved)``, read before a key changes the clip."""
        return self.model_transform(), self._model_moved or not self._sliders_at_rest()

    def _key_model_transform(self, clip, m, state=None) -> bool:
        """Key the sliders' transform (``state`` from :meth:`_slider_state`) at the current time when
        it says something or the clip has whole-model keys (True when keyed)."""
        (pos, rot, sc), moved = state if state is not None else self._slider_state()
        if not len(clip.model_times) and not moved:
            return False
        if not len(clip.model_times):
            if not np.any(clip.pivot != 0):
                clip.pivot = np.asarray(m.V, float).mean(axis=0)
            if clip.snap(self.scene.current_time) > 0:
                clip.set_transform_key(0.0)      # the first move starts from where the model stands
        clip.set_transform_key(self.scene.current_time, position=pos, rotation=rot, scale=sc)
        self._model_moved = False
        return True
