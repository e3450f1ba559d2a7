"""The timeline in the browser: three.js actions per animated model, and the ticker that moves the label while they play."""
from __future__ import annotations

from creator_nb.widgets.mixer import clip_action
from creator_nb.widgets.timeline.facts import TICK_MS

__all__ = ["BrowserMixin"]


class BrowserMixin:
    """The timeline in the browser: three.js actions per animated model, and the ticker that moves the label while they play (a part of :class:`~creator_nb.widgets.timeline.panel.Timeline`)."""

    def _start_ticker(self):
        clip = self.clip
        self._ticked = -1.0
        self._setting = True
        try:
            # recording beats at the frame rate (a key a frame); playing, ten times a second (the label)
            beat = max(int(round(1000.0 / self.scene.fps)), 1) if self._recording else TICK_MS
            with self.ticker.hold_sync():
                self.ticker.interval, self.ticker.step = beat, beat
                self.ticker.max = max(int(round(self.length * 1000)), beat)
                self.ticker.repeat = bool(clip is not None and clip.loop)
                self.ticker.value = int(round(self.play_position() * 1000)) % (self.ticker.max + 1)
                self.ticker.playing = True
        finally:
            self._setting = False

    def _stop_ticker(self):
        if self.ticker.playing:
            self.ticker.playing = False

    def _on_tick(self, change=None):
        """The browser's timer ticked: move the slider and label to where playback is (no view redraws)."""
        if self._setting or not self.playing:
            return
        self.ticks += 1
        t = self.play_position()
        self._setting = True
        try:
            self._ticked = min(t, self.slider.max)
            self.slider.value = self._ticked
        finally:
            self._setting = False
        self._label(t)
        self.messages += 2
        if self._recording:
            self._record_tick(t)

    # ------------------------------------------------------------ browser playback
    def _browser_ready(self) -> bool:
        """Whether the browser plays the clip: actions exist and still drive the shown meshes."""
        if not self._actions:
            return False
        shown = {id(m): self.viewport.mesh_of(m) for m in self.targets()} if self.viewport else {}
        if any(shown.get(key) is not entry[3] for key, entry in self._actions.items()):
            # a model was rebuilt (re-rigged, new topology) or removed: start again on the new meshes
            self._stop_browser()
            return False
        return True

    def _build_actions(self) -> bool:
        """Mixers and actions for the clip's models in the viewport (reused until the clip changes)."""
        if self.viewport is None:
            return False
        clip = self.clip
        if clip is None:
            return False
        alive = {}
        for m in self.targets(clip):
            mesh = self.viewport.mesh_of(m)
            if mesh is None:
                continue
            old = self._actions.get(id(m))
            if old is not None and old[2] == (id(clip), clip.n_keys, id(mesh)):
                alive[id(m)] = old
                continue
            made = clip_action(mesh, m, clip)    # bone tracks named as the rig view's bones
            if made is None:
                continue
            mixer, action = made
            alive[id(m)] = (mixer, action, (id(clip), clip.n_keys, id(mesh)), mesh)
        for key, (mixer, action, _, _) in self._actions.items():
            if key not in alive:
                action.stop()
        self._actions = alive
        return bool(alive)

    def _refresh_actions(self, loop_only=False):
        clip = self.clip
        for mixer, action, _, _ in self._actions.values():
            action.loop = "LoopRepeat" if clip.loop else "LoopOnce"

    def _stop_actions_only(self):
        """Stop the browser's actions without stopping the scene (the kernel plays on)."""
        actions, self._actions = self._actions, {}
        for mixer, action, _, _ in actions.values():
            action.stop()
            self.messages += 1

    def _stop_browser(self):
        actions, self._actions = self._actions, {}
        if self.playing:
            self.scene.playing = False     # every view stops (_on_playing)
        for mixer, action, _, _ in actions.values():
            action.stop()
            self.messages += 1

    def _reset_actions(self):
        was = bool(self._actions)
        self._stop_browser()
        if was:
            self._build_actions()
            for mixer, action, _, _ in self._actions.values():
                action.play()
            self.apply(self.scene.current_time)
