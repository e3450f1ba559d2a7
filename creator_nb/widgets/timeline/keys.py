"""The timeline's keys: CREATOR's six slots, set / delete key, recording a pose, the marker row."""
from __future__ import annotations

import html

import numpy as np

from creator_nb.model.clip import Clip
from creator_nb.errors import AnimationError, CreatorError
from creator_nb.widgets.mixer import has_morphs

__all__ = ["KeysMixin"]


class KeysMixin:
    """The timeline's keys: CREATOR's six slots, set / delete key, recording a pose, the marker row (a part of :class:`~creator_nb.widgets.timeline.panel.Timeline`)."""

    # ------------------------------------------------------------ keys
    def _key_model(self):
        models = self.targets()
        if models:
            return models[0]
        sel = self.scene.models[self.scene.selection] if 0 <= self.scene.selection < len(self.scene.models) else None
        return sel

    def set_key(self) -> int:
        """Key the model at the current time: the pose of the clip's (first) model's bones and, when
        the whole-model sliders say something (or the clip has whole-model keys), its transform.

        Makes a clip for the selected model when the scene has none (rigged, or moved by the sliders).

        Returns
        -------
        int
            The bone key's index (the whole-model key's when only that was keyed).
        """
        clip = self.clip
        m = self._key_model()
        if m is None:
            raise AnimationError("There is no model to key.", "Make a 3D model first.")
        state = self._slider_state()          # before a new clip or a bone key refreshes the sliders
        if clip is None:
            if m.skeleton is None and not state[1]:
                raise AnimationError("There is no rigged model to key.",
                                     "Rig a model first, or move it with x, y, z, turn or size.")
            clip = Clip(name=f"{m.name} keys", target=m.name,
                        joint_names=list(m.skeleton.names) if m.skeleton is not None else [],
                        fps=self.scene.fps).aim_at(m)
            self.scene.clips = list(self.scene.clips) + [clip]
            self._select_clip(len([c for c in self.scene.clips if isinstance(c, Clip)]) - 1)
        bone = m.skeleton is not None and m.pose is not None and \
            (not clip.joint_names or list(clip.joint_names) == list(m.skeleton.names))
        i = None
        if bone:
            pose = self._current_pose(m, clip)
            i = clip.set_key(self.scene.current_time, pose)
        keyed_model = self._key_model_transform(clip, m, state)
        if i is None and not keyed_model:
            raise AnimationError("The model has no pose to key.", "Rig the model, or move it with the sliders.")
        if i is None:
            i = int(np.argmin(np.abs(clip.model_times - self.scene.current_time)))
        self._after_edit()
        what = " and ".join(w for w, on in (("pose", bone), ("place, turn and size", keyed_model)) if on)
        self._say(f"Key {i + 1} set at {clip.snap(self.scene.current_time):.2f} s ({what}).")
        return i

    def _current_pose(self, m, clip):
        """The model's pose as the user sees it (the clip's when the browser plays it)."""
        if self._browser_ready() and not self._editing and clip.n_keys:
            return clip.sample(self.scene.current_time)
        return m.pose

    def delete_key(self) -> None:
        """Delete the bone key nearest the current time (within half a frame)."""
        clip = self.clip
        if clip is None or not clip.n_keys:
            raise AnimationError("There is no key to delete.")
        i = int(np.argmin(np.abs(clip.times - self.scene.current_time)))
        if abs(clip.times[i] - self.scene.current_time) > 0.5 / clip.fps:
            raise AnimationError(f"there is no key at {self.scene.current_time:.2f} s.",
                                 "Move the slider onto a key marker first.")
        clip.delete_key(i)
        self._after_edit()
        self._say(f"Key deleted; {clip.n_keys} left.")

    def _after_edit(self):
        self._editing = False
        self._reset_actions()
        self._refresh()

    def _on_pose(self, change):
        if self._setting:
            return
        if self.recording_live:
            self._record_drag(change["old"], change["new"])   # keyed at the next frames (recording.py)
            return
        # the user moved a joint: the kernel drives the bones until the next play or scrub
        self._stop_browser()
        self._editing = True
        if self._recording and self.clip is not None:
            try:
                self.clip.set_key(self.scene.current_time, change["new"])
                self._after_edit()
                self._editing = True
            except CreatorError as exc:
                self._say(exc.user_message(), "error")

    def _watch_handles(self, change=None):
        for h in getattr(self, "_watched_handles", []):
            h.unobserve(self._on_handles_edit, "bc")
        self._watched_handles = [m.handles for m in self._watched_models if m.handles is not None]
        for h in self._watched_handles:
            h.observe(self._on_handles_edit, "bc")

    def _on_handles_edit(self, change):
        """A handle was dragged (ANIMA): the live shape shows, so morph playback lets go of the mesh."""
        if self._setting:
            return
        if self.recording_live:
            self._record_shape_drag()
            return
        if any(has_morphs(entry[3]) for entry in self._actions.values()):
            self._stop_browser()        # stopped actions give the morph weights back (all 0)
            self._editing = True

    def _refresh_slots(self):
        times, keys = self.slot_times(), self.key_times()
        half = 0.5 / self.scene.fps
        filled = [bool(np.any(np.abs(keys - t) <= half)) for t in times]
        opts = [(("\u25cf " if f else "") + str(i + 1), i) for i, f in enumerate(filled)]
        here = [i for i, t in enumerate(times) if abs(t - self.scene.current_time) <= half]
        self._setting = True
        try:
            if list(self.slots.options) != opts:
                self.slots.options = opts
                self.slots.tooltips = [f"key slot {i + 1}: {t:.2f} s" for i, t in enumerate(times)]
            self.slots.value = here[0] if here else None
        finally:
            self._setting = False

    def slot_times(self) -> np.ndarray:
        """Times of CREATOR's key slots (six by default), spread over the slider, on the frame grid."""
        clip = self.clip
        n = clip.slots if clip is not None else 6
        return np.round(np.linspace(0.0, self.length, n) * self.scene.fps) / self.scene.fps

    def key_times(self) -> np.ndarray:
        """Times of the markers shown (bone and whole-model keys of the current clip)."""
        clip = self.clip
        return np.zeros(0) if clip is None else clip.key_times()

    def _markers_svg(self, width=320, height=18):
        clip = self.clip
        if clip is None:
            return "<span style='color:#888'>no clip yet: pose the model and press <b>set key</b></span>"
        end = self.length
        slots = "".join(f"<line x1='{x:.1f}' y1='12' x2='{x:.1f}' y2='18' stroke='#bbb'/>"
                        for x in clip.slot_times() / end * (width - 8) + 4)
        marks = "".join(f"<polygon class='creator-key' points='{x:.1f},1 {x + 4:.1f},8 {x:.1f},15 {x - 4:.1f},8' "
                        f"fill='#ff7a00'/>" for x in self.key_times() / end * (width - 8) + 4)
        idle = ""
        if not clip.is_empty and self.scene.models and not self.targets(clip):
            why = (f"its joints are not {'any model' if not clip.target else repr(clip.target)}'s"
                   if clip.n_keys else "its model is not in the scene")
            idle = (f" <span class='creator-timeline-idle' style='color:#8a5a00'>{html.escape(clip.name)!s} "
                    f"moves no model here: {html.escape(why)}.</span>")
        return (f"<svg width='{width}' height='{height}' class='creator-timeline-keys'>"
                f"<line x1='4' y1='8' x2='{width - 4}' y2='8' stroke='#ccc'/>{slots}{marks}</svg>{idle}")
