"""The timeline's clips: the clip menu, the clip's length and frame rate, the time label."""
from __future__ import annotations

from creator_nb.model.clip import Clip

__all__ = ["ClipsMixin"]


class ClipsMixin:
    """The timeline's clips: the clip menu, the clip's length and frame rate, the time label (a part of :class:`~creator_nb.widgets.timeline.panel.Timeline`)."""

    # ------------------------------------------------------------ display
    def _on_fps(self, change=None):
        fps = int(round(self.scene.fps))
        if self.fps.value != fps:
            self.fps.value = fps
        self.slider.step = 1.0 / self.scene.fps
        self._label()

    def _on_clips(self, change=None):
        clips = [c for c in self.scene.clips if isinstance(c, Clip)]
        for c in getattr(self, "_watched_clips", []):
            c.unobserve(self._on_clip_edit, ["times", "model_times", "duration", "loop"])
        self._watched_clips = clips
        for c in clips:
            c.observe(self._on_clip_edit, ["times", "model_times", "duration", "loop"])
        for m in self._watched_models:
            m.unobserve(self._on_pose, "pose")
            m.unobserve(self._watch_handles, "handles")
        self._watched_models = list(self.scene.models)
        for m in self._watched_models:
            m.observe(self._on_pose, "pose")
            m.observe(self._watch_handles, "handles")
        self._watch_handles()
        index = min(self.clip_index, max(len(clips) - 1, 0))
        opts = [(f"{c.name} ({c.end_time:.1f} s)", i) for i, c in enumerate(clips)]
        self._setting = True
        try:
            self.clip_menu.options = opts
            self.clip_menu.value = index if clips else None
        finally:
            self._setting = False
        if index != self.clip_index:
            self.clip_index = index     # _on_clip_index shows it
        self._refresh()

    def _select_clip(self, i: int) -> None:
        """Make clip ``i`` the one played and keyed; the clip menu shows it."""
        self.clip_index = i
        self._setting = True
        try:
            self.clip_menu.value = i if self.clip is not None else None
        finally:
            self._setting = False

    def _on_clip_index(self, change=None):
        """Another clip plays (this timeline's menu, another timeline's, or code)."""
        if self.clip is not None and self.clip_index not in [v for _, v in self.clip_menu.options]:
            self._on_clips()    # the clips changed with the index (a file opened): the menu first
        self._setting = True
        try:
            self.clip_menu.value = self.clip_index if self.clip is not None else None
        finally:
            self._setting = False
        self._reset_actions()
        self._refresh()
        self.apply(self.scene.current_time)

    def _on_models(self, change=None):
        self._stop_browser()
        self._on_clips()

    def _on_clip_edit(self, change=None):
        self._refresh()

    def _refresh(self):
        clip = self.clip
        self._setting = True
        try:
            self.slider.max = self.length
            self.slider.step = 1.0 / self.scene.fps
            self.slider.value = min(self.scene.current_time, self.slider.max)
            if clip is not None and self.loop.value != clip.loop:
                self.loop.value = clip.loop
        finally:
            self._setting = False
        self._label()
        self.markers.value = self._markers_svg()
        self._refresh_slots()
        if not self.playing:
            self._sync_model_sliders()

    def _label(self, t=None):
        """Show time ``t`` (default: the scene's current time) in the label."""
        end = self.length   # what the slider spans (a clip being keyed: CREATOR's keying span)
        t = self.scene.current_time if t is None else float(t)
        frame = int(round(t * self.scene.fps))
        self.time_label.value = (f"<span class='creator-timeline-time'>{t:.2f} s / {end:.2f} s &nbsp; "
                                 f"frame {frame}</span>")
