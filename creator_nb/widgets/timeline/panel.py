"""Timeline: play, pause, loop, scrub and key the scene's animation clips.

The timeline follows ``scene.current_time`` (seconds) and sets it, so two
timelines on one scene, and every view, stay in step. CREATOR's keyframe UI
(Zhou et al., *CREATOR*, Fig. 7: six key positions at 24 fps) is the row of
key markers with *set key* / *delete key*; more keys are allowed.

Playing runs in the browser: each animated model's three.js object gets an
``AnimationMixer`` with the clip as keyframe tracks (one quaternion track per
bone, the root's position, the whole model's position/rotation/scale), so it
keeps playing at display rate while the kernel is busy. Scrubbing sets the
actions' ``time`` (one number per model and frame, with ``timeScale = 0``)
instead of sending vertices or bones. Without a viewport, or while the user
edits a pose, the kernel samples the clip and sets ``model.pose``. A clip of
solved per-vertex frames (:class:`~creator_nb.model.deform_clip.DeformClip`, ANIMA)
plays as three.js morph targets (:func:`creator_nb.widgets.mixer.clip_action`).

While the browser plays, an ipywidgets ``Play`` (hidden; its timer runs in the
browser) ticks every :data:`TICK_MS` ms; each tick moves the slider and the time
label to where playback has got to (one message from the browser and two to it
per tick). ``scene.current_time`` stays put while playing, so the views that
follow it do no work per tick; *pause* sets it to where playback got to.

All front-end events go through :meth:`Timeline.handle` with a payload, so
tests drive the widget without a browser.
"""
from __future__ import annotations

import time as _time

import ipywidgets as W
import numpy as np

from creator_nb.model.clip import Clip
from creator_nb.widgets.timeline.facts import EVENTS, KEYING_LENGTH, TICK_MS
from creator_nb.errors import CreatorError
from creator_nb.widgets.timeline.browser import BrowserMixin
from creator_nb.widgets.timeline.clips import ClipsMixin
from creator_nb.widgets.timeline.keys import KeysMixin
from creator_nb.widgets.timeline.model_keys import ModelKeysMixin
from creator_nb.widgets.timeline.recording import RecordingMixin

__all__ = ["Timeline", "KEYING_LENGTH", "TICK_MS"]


class Timeline(KeysMixin, ModelKeysMixin, RecordingMixin, ClipsMixin, BrowserMixin, W.VBox):
    """Transport and keyframe controls bound to a scene.

    Parameters
    ----------
    scene : Scene
    viewport : creator_nb.widgets.view.viewport.Viewport, optional
        Where to play in the browser (its rigged models' SkinnedMeshes).
    """

    def __init__(self, scene, viewport=None, **kwargs):
        self.scene = scene
        self.viewport = viewport
        self._actions = {}                 # id(model) -> (mixer, action, clip identity, mesh)
        self._setting = False              # we are writing scene/model traits
        self._editing = False              # the user changed a pose: the kernel drives bones
        self._recording = False
        self._init_recording()
        self.messages = 0                  # widget messages sent for the animation (benchmarks)
        self.play_button = W.ToggleButton(value=False, description="play", icon="play",
                                          layout=W.Layout(width="90px"), tooltip="Play / pause")
        self.play_button.add_class("creator-timeline-play")
        self.loop = W.Checkbox(value=True, description="loop", indent=False, layout=W.Layout(width="70px"),
                                tooltip="Start again at the end")
        self.slider = W.FloatSlider(value=0.0, min=0.0, max=1.0, step=1 / 24, readout=False,
                                    continuous_update=True, layout=W.Layout(width="320px"))
        self.slider.add_class("creator-timeline-slider")
        self.fps = W.BoundedIntText(value=int(round(scene.fps)), min=1, max=240, description="speed", tooltip="Frames per second",
                                    layout=W.Layout(width="130px"))
        self.clip_menu = W.Dropdown(options=[], description="clip", layout=W.Layout(width="200px"),
                                    tooltip="Which animation plays")
        self.set_key_button = W.Button(description="set key", icon="key", layout=W.Layout(width="95px"),
                                       tooltip="Key the current pose at the current time")
        self.delete_key_button = W.Button(description="delete key", icon="trash",
                                          layout=W.Layout(width="105px"),
                                          tooltip="Delete the key at the current time")
        self.record_button = W.ToggleButton(value=False, description="record", icon="circle",
                                            layout=W.Layout(width="90px"),
                                            tooltip="Monster Mash's recording: with play on, what you drag (a joint, "
                                                    "a handle) is keyed at every frame; paused, a drag is one key")
        # CREATOR's key positions: one button per slot; a filled dot marks a slot with a key
        self.slots = W.ToggleButtons(options=[], value=None, style={"button_width": "50px"},
                                     tooltips=[], layout=W.Layout(width="auto"))
        self.slots.add_class("creator-timeline-slots")
        self.slots.observe(lambda c: self._setting or c["new"] is None
                           or self.handle({"type": "slot", "value": c["new"]}), "value")
        self.time_label = W.HTML()
        # the browser's clock for the label while playing: its timer runs in the page, not the kernel
        self.ticker = W.Play(value=0, min=0, max=1000, step=TICK_MS, interval=TICK_MS, show_repeat=False,
                             layout=W.Layout(display="none"))
        self.ticker.add_class("creator-timeline-ticker")
        self.ticker.observe(self._on_tick, "value")
        self.ticks = 0                     # ticks received while playing (benchmarks)
        self.markers = W.HTML()
        self.status = W.HTML(layout=W.Layout(display="none"))   # shown while it says something
        self.play_button.observe(lambda c: self.handle({"type": "play" if c["new"] else "pause"}), "value")
        self.loop.observe(lambda c: self._setting or self.handle({"type": "loop", "value": c["new"]}),
                          "value")
        self.slider.observe(self._on_slider, "value")
        self.fps.observe(lambda c: self.handle({"type": "fps", "value": c["new"]}), "value")
        self.clip_menu.observe(lambda c: self._setting or c["new"] is None
                               or self.handle({"type": "clip", "value": c["new"]}), "value")
        self.set_key_button.on_click(lambda _: self.handle({"type": "set_key"}))
        self.delete_key_button.on_click(lambda _: self.handle({"type": "delete_key"}))
        self.record_button.observe(lambda c: self.handle({"type": "record", "value": c["new"]}), "value")
        scene.observe(self._on_time, "current_time")
        scene.observe(self._on_fps, "fps")
        scene.observe(self._on_clips, "clips")
        scene.observe(self._on_models, "models")
        scene.observe(self._on_clip_index, "clip_index")
        scene.observe(self._on_playing, "playing")
        self._watched_models = []
        model_keys = self._build_model_keys()
        self._on_clips()
        bar = W.HBox([self.play_button, self.loop, self.slider, self.time_label, self.ticker],
                     layout=W.Layout(align_items="center"))
        keys = W.HBox([self.clip_menu, self.set_key_button, self.delete_key_button, self.record_button,
                       self.model_keys_toggle, self.fps], layout=W.Layout(flex_flow="row wrap", align_items="center"))
        super().__init__([bar, W.HBox([self.slots, self.markers], layout=W.Layout(align_items="center")),
                          model_keys, keys, self.status], **kwargs)
        self.add_class("creator-timeline")
        if scene.playing:                  # a timeline made while the scene plays plays too
            self._on_playing()

    # ------------------------------------------------------------ state
    @property
    def playing(self) -> bool:
        """Whether the scene plays (``scene.playing``: one fact for every timeline and view)."""
        return self.scene.playing

    @property
    def clip_index(self) -> int:
        """The playing clip's index among the scene's clips (``scene.clip_index``: one for every view)."""
        return self.scene.clip_index

    @clip_index.setter
    def clip_index(self, i: int) -> None:
        self.scene.clip_index = int(i)

    @property
    def clip(self) -> Clip | None:
        clips = [c for c in self.scene.clips if isinstance(c, Clip)]
        if not clips:
            return None
        return clips[min(self.clip_index, len(clips) - 1)]

    @property
    def length(self) -> float:
        """Seconds the slider spans: the clip's duration, else CREATOR's keying span (or the last key).

        The span stays put while keys are added, so the key slots do not move;
        set ``clip.duration`` for a longer clip.
        """
        clip = self.clip
        if clip is None:
            return KEYING_LENGTH
        if clip.duration > 0:
            return float(clip.duration)
        return max(KEYING_LENGTH, clip.end_time)

    def targets(self, clip=None):
        """The scene's models the clip animates (its target, or every model with its joints)."""
        clip = clip or self.clip
        if clip is None:
            return []
        out = []
        for m in self.scene.models:
            if clip.animates(m):
                out.append(m)
        return out

    def _say(self, text, kind="info"):
        color = {"info": "#555", "error": "#b00020"}[kind]
        self.status.value = f"<span style='color:{color}'>{text}</span>" if text else ""
        self.status.layout.display = "block" if text else "none"   # no empty line under the timeline

    # ------------------------------------------------------------ events
    def handle(self, event: dict):
        """Route one front-end event: ``{"type": ..., "value": ...}``.

        Types: ``play``, ``pause``, ``toggle``, ``scrub`` (value: seconds),
        ``step`` (value: frames), ``slot`` (value: key slot index),
        ``key_step`` (value: +1 / -1, to the next / previous key), ``loop``
        (bool), ``fps`` (int), ``clip`` (index), ``set_key``, ``delete_key``,
        ``record`` (bool).
        """
        kind = event.get("type")
        if kind not in EVENTS:
            raise ValueError(f"unknown timeline event {kind!r}")
        try:
            if kind == "toggle":
                return self.handle({"type": "pause" if self.playing else "play"})
            if kind == "play":
                return self.play()
            if kind == "pause":
                return self.pause()
            if kind == "scrub":
                self.seek(float(event["value"]))
            elif kind == "step":
                self.seek(self.scene.current_time + int(event.get("value", 1)) / self.scene.fps)
            elif kind == "slot":
                self.seek(float(self.slot_times()[int(event["value"])]))
            elif kind == "key_step":
                keys = self.key_times()
                t, d = self.scene.current_time, int(event.get("value", 1))
                ahead = keys[keys > t + 1e-9] if d > 0 else keys[keys < t - 1e-9]
                if ahead.size:
                    self.seek(float(ahead[0] if d > 0 else ahead[-1]))
            elif kind == "loop":
                if self.clip is not None:
                    self.clip.loop = bool(event["value"])
                    self._refresh_actions(loop_only=True)
            elif kind == "fps":
                self.scene.fps = float(event["value"])
            elif kind == "clip":
                i = int(event["value"])
                if i == self.clip_index:
                    self._on_clip_index()            # the same index, maybe a new clip there
                else:
                    self._select_clip(i)             # _on_clip_index shows it
            elif kind == "set_key":
                self.set_key()
            elif kind == "delete_key":
                self.delete_key()
            elif kind == "record":
                self._recording = bool(event["value"])
                if self.record_button.value != self._recording:
                    self.record_button.value = self._recording
                if self._recording:
                    was_playing = self.playing
                    self._stop_browser()
                    if was_playing:              # record from here on: the kernel plays, drags are keyed
                        self.play()
                    self._say("Recording: press play and drag a joint (or a handle): it is keyed at every "
                              "frame. Paused, each drag is one key at the current time.")
                else:                            # playing on, in the browser again
                    was_playing = self.playing
                    if was_playing:
                        self.pause()
                    self._say("")
                    self._finish_recording()
                    if was_playing:
                        self.play()
        except CreatorError as exc:
            self._say(exc.user_message(), "error")
        return None

    # ------------------------------------------------------------ time
    def seek(self, t: float) -> None:
        """Go to time ``t`` (seconds, clamped to the clip)."""
        if self.playing:
            self.pause()
        t = float(np.clip(t, 0.0, self.length))
        self.scene.current_time = t          # every timeline and view follows (see _on_time)

    def _on_time(self, change=None):
        t = self.scene.current_time
        if abs(self.slider.value - t) > 1e-9:
            self._setting = True
            try:
                self.slider.value = min(t, self.slider.max)
            finally:
                self._setting = False
        self._label()
        self._refresh_slots()
        if not self.playing:
            self.apply(t)
            self._sync_model_sliders()

    def apply(self, t: float) -> None:
        """Show time ``t``: in the browser (action.time) or by setting the models' poses."""
        clip = self.clip
        if clip is None or clip.is_empty:
            return
        if self._browser_ready() and not self._editing and not self._recording:
            for mixer, action, _, _ in self._actions.values():
                if action.timeScale != 0:
                    action.timeScale = 0
                    self.messages += 1
                action.time = float(clip.local_time(t)) if clip.loop else float(min(t, clip.end_time))
                self.messages += 1
            return
        self._setting = True
        try:
            for m in self.targets(clip):
                if clip.n_keys:
                    m.pose = clip.sample(t)
                if len(clip.model_times) and self.viewport is not None:
                    mesh = self.viewport.mesh_of(m)
                    if mesh is not None:
                        pos, rot, sc = clip.node_transform(t)
                        mesh.position = tuple(map(float, pos))
                        mesh.quaternion = tuple(map(float, rot))
                        mesh.scale = tuple(map(float, sc))
        finally:
            self._setting = False

    def play(self) -> None:
        """Start playing from the current time, in every view of the scene (in the browser where
        a timeline has a viewport)."""
        if self._recording and not self.playing:
            self._record_clip()              # recording fills a clip, even an empty one
        clip = self.clip
        if clip is None or (clip.is_empty and not self._recording):
            self._say("There is no clip with keys to play.", "error")
            self._set_button(False)
            return
        if self.playing:
            return
        self.scene.play_start = (_time.monotonic(), self.scene.current_time)
        self.scene.playing = True          # every timeline starts its view (_on_playing)

    def play_position(self) -> float:
        """Where playback has got to now (seconds, wrapped or held at the clip's end)."""
        from creator_nb.pipelines.animate.playback import play_position
        return play_position(self.scene)

    def pause(self) -> None:
        """Stop playing everywhere; the scene's time becomes where playback got to."""
        if not self.playing:
            return
        t = self.play_position()
        self.scene.playing = False         # every timeline stops its view (_on_playing)
        if self.scene.current_time != t:
            self.scene.current_time = t    # every timeline and view shows it (_on_time)
        else:
            self.apply(t)

    def _on_playing(self, change=None):
        """The scene started or stopped playing (this timeline, another one, or code)."""
        if self.scene.playing:
            self._set_button(True)
            self._editing = False
            clip = self.clip
            if self._recording:
                # the kernel plays (a drag must show and be keyed), beating at the frame rate
                self._stop_actions_only()
                self._editing = True
                self._start_recording_pass()
                self._say("Recording: drag a joint or a handle while it plays.")
            elif clip is not None and not clip.is_empty and self._build_actions():
                t = self.play_position()
                for mixer, action, _, _ in self._actions.values():
                    action.time = float(clip.local_time(t))
                    action.timeScale = 1.0
                    action.paused = False
                    action.play()
                    self.messages += 4
                self._say("Playing in the browser.")
            else:
                self._say("Playing (no viewport: the kernel shows frames when you scrub).")
            self._start_ticker()
        else:
            self._set_button(False)
            self._stop_ticker()
            for mixer, action, _, _ in self._actions.values():
                action.timeScale = 0.0
                self.messages += 1
            self._say("")
            if self._recording:
                self._finish_recording()     # says what it recorded

    def _on_slider(self, change):
        if self._setting:
            return
        if abs(change["new"] - self._ticked) <= 0.5 / self.scene.fps + 1e-9:
            # the browser's slider snapped a tick's time to its step and echoed it (it can arrive
            # just after a pause, too: it must not move the paused time)
            return
        self.handle({"type": "scrub", "value": change["new"]})

    _ticked = -1.0          # the time the last tick put on the slider

    def _set_button(self, on):
        if self.play_button.value != on:
            self.play_button.value = on
        self.play_button.description = "pause" if on else "play"
        self.play_button.icon = "pause" if on else "play"

    def close(self):
        self._stop_browser()
        self.scene.unobserve(self._on_time, "current_time")
        self.scene.unobserve(self._on_fps, "fps")
        self.scene.unobserve(self._on_clips, "clips")
        self.scene.unobserve(self._on_models, "models")
        self.scene.unobserve(self._on_clip_index, "clip_index")
        self.scene.unobserve(self._on_playing, "playing")
        for m in self._watched_models:
            m.unobserve(self._on_pose, "pose")
            m.unobserve(self._watch_handles, "handles")
        self._watched_models = []
        self._watch_handles()
        self._stop_ticker()
        super().close()
