"""Keys, the scene's time and playback, and the prompt (ANIMA): the frames become a clip in the scene."""
from __future__ import annotations

import threading

import numpy as np
import pythreejs as p3

from creator_nb.errors import CreatorError
from creator_nb.pipelines.anima.deformer import solve_clip

__all__ = ["PlayingMixin"]


class PlayingMixin:
    """Keys, the scene's time and playback, and the prompt (ANIMA): the frames become a clip in the scene. (a part of :class:`~creator_nb.widgets.anima.panel.AnimaPanel`)."""

    # -- keys and time ---------------------------------------------------------------------------
    def set_key(self, time: float | None = None) -> bool:
        """Store the handles' current positions as a key at ``time`` (default: the scene's current time)."""
        h = self.handles
        if h is None or not len(h.b):
            self._set_status("Add handles before setting keys.", "warn")
            return False
        t = self.scene.current_time if time is None else float(time)
        h.set_key(t)
        self.keys_info.value = self._keys_text()
        self._set_status(f"Key set at {t:.2f} s ({len(h.key_times)} keys).", "ok")
        return True

    def _on_time(self, change) -> None:
        """The scene's time moved (scrub, pause, a timeline): show its frame, the markers follow."""
        if self.scene.playing:
            return          # the browser plays the clip; the markers follow when it stops
        self.show_time(change["new"])

    def _on_playing(self, change) -> None:
        if change["new"]:
            self._play_markers()
        else:
            self._stop_markers()
            self.show_time(self.scene.current_time)

    _marker_action = None

    def _play_markers(self) -> None:
        """While the browser plays a solved clip, the markers ride along: one position track each
        (their world centroids per frame) on a mixer of the markers' group, at display rate."""
        from creator_nb.pipelines.animate.playback import play_position
        clip, h = self.deform_clip(), self.handles
        if clip is None or h is None or not self._marker_of:
            return
        times = np.asarray(clip.frame_times, np.float32)
        tracks = []
        for lab, obj in self._marker_of.items():
            if any(c in lab for c in ".[]/:"):
                continue        # three's track names cannot name it: that marker waits for the pause
            P = self._to_world(clip.vertex_frames[:, h.vertices(lab)].mean(axis=1))
            tracks.append(p3.VectorKeyframeTrack(name=f"{lab}.position", times=times,
                                                 values=P.astype(np.float32).reshape(-1)))
        if not tracks:
            return
        aclip = p3.AnimationClip(name="markers", duration=float(clip.end_time), tracks=tracks)
        mixer = p3.AnimationMixer(rootObject=self.markers)
        action = p3.AnimationAction(mixer=mixer, clip=aclip, localRoot=self.markers,
                                    loop="LoopRepeat" if clip.loop else "LoopOnce", clampWhenFinished=True)
        action.time = float(clip.local_time(play_position(self.scene)))
        action.play()
        self._marker_action = action

    def _stop_markers(self) -> None:
        action, self._marker_action = self._marker_action, None
        if action is not None:
            action.stop()          # three puts the markers back; show_time then places them

    def show_time(self, t: float) -> bool:
        """Show the model at scene time ``t``: the solved clip's frame, else the keys' ARAP frame.

        The handle markers (and the gizmo on the selected one) move to the handles in that frame.
        Returns whether a frame was shown.
        """
        h, clip = self.handles, self.deform_clip()
        try:
            if clip is not None:
                self.U = clip.vertices_at(t)
            elif h is not None and len(h.key_times) and self.deformer is not None:
                self.U = self.deformer.at_time(t, self.scene.fps)
            else:
                return False
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        self._showing_frames = True
        self._place_markers()
        self._show()
        return True

    def _place_markers(self) -> None:
        for lab, obj in self._marker_of.items():
            p = tuple(float(c) for c in self._marker_world(lab))
            if tuple(obj.position) != p:
                obj.position = p

    # -- prompt --------------------------------------------------------------------------------------
    def _planner(self):
        from creator_nb.pipelines.anima.planner import LLMPlanner, OfflinePlanner
        if self.planner.value == "offline":
            return OfflinePlanner()
        return LLMPlanner(base_url=self.llm_url.value.strip() or None, model=self.llm_model.value.strip() or None)

    def animate(self, prompt: str | None = None, background: bool = False) -> bool:
        """Plan from the prompt (offline or LLM), store the keys, solve the frames into a clip.

        The clip (a :class:`~creator_nb.model.deform_clip.DeformClip`) joins ``scene.clips`` in
        place of the model's earlier one and becomes the clip the timeline plays. With
        ``background=True`` (the button) the work runs in a thread so *Cancel* works.
        """
        from creator_nb.pipelines.anima.planner import PlannerCancelled, animate
        m = self.model
        prompt = self.prompt.value if prompt is None else prompt
        if m is None:
            self._set_status("Open a mesh and label its handles first.", "warn")
            return False
        self._cancel = cancel = threading.Event()      # one per run: a late run sees its own
        self.animate_button.disabled, self.cancel_button.disabled = True, False
        self.progress.value = 0.0
        result = {}

        def progress(fraction, message):
            if cancel.is_set():
                return
            self.progress.value = float(fraction)
            self.progress.description = message[:18]

        def work():
            try:
                plan = animate(m, prompt, self._planner(), fallback=self.fallback.value,
                               progress=progress, cancel=cancel)

                def frame_progress(fraction, message):
                    progress(fraction, message)
                    if cancel.is_set():
                        raise PlannerCancelled("Cancelled while computing frames (the keys are kept).",
                                               "Press Solve clip, or Animate again.")

                clip = solve_clip(m, self.scene.fps, progress=frame_progress, deformer=self.deformer)
                if cancel.is_set():
                    raise PlannerCancelled("Cancelled (the keys are kept).", "Press Solve clip, or Animate again.")
                self._store_clip(clip)
                result["plan"], result["clip"] = plan, clip
                notes = "; ".join(plan.notes)
                self._set_status(f"{plan.source} plan: {len(plan.times)} keys, {clip.n_vertex_frames} frames. "
                                 f"Press play to see it. {notes}", "warn" if "failed" in notes else "ok")
            except CreatorError as exc:
                if not (cancel.is_set() and self._cancel is not cancel):   # a newer run speaks for itself
                    self._set_status("⚠ " + exc.user_message(), "error")
                result["error"] = exc
            finally:
                if self._cancel is cancel:
                    self.animate_button.disabled, self.cancel_button.disabled = False, True
                    self._sync_markers()

        if background:
            self._worker = threading.Thread(target=work, daemon=True, name="creator-nb-anima")
            self._worker.start()
            return True
        work()
        return "plan" in result

    def cancel(self) -> None:
        """Stop the running Animate at once: the buttons come back now, a late plan is dropped."""
        if self.cancel_button.disabled:
            return
        self._cancel.set()
        self.animate_button.disabled, self.cancel_button.disabled = False, True
        self.progress.value = 0.0
        self._set_status("Cancelled: nothing from this run is kept beyond the keys already made.", "info")

    def solve(self) -> bool:
        """Solve every frame of the handles' keys into the model's clip (see :meth:`animate`)."""
        m = self.model
        try:
            clip = solve_clip(m, self.scene.fps, deformer=self.deformer) if m is not None else None
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        if clip is None:
            self._set_status("Open a mesh first.", "warn")
            return False
        self._store_clip(clip)
        self._set_status(f"Solved {clip.n_vertex_frames} frames into clip {clip.name!r}: press play.", "ok")
        return True

    def _store_clip(self, clip) -> None:
        """Put ``clip`` in the scene in place of the model's earlier solved clip; the timeline plays it."""
        from creator_nb.model.clip import Clip
        from creator_nb.model.deform_clip import DeformClip
        m = self.model
        kept = [c for c in self.scene.clips if not (isinstance(c, DeformClip) and c.drives(m))]
        self.scene.clips = kept + [clip]
        self.scene.clip_index = [c for c in self.scene.clips if isinstance(c, Clip)].index(clip)
        self.show_time(self.scene.current_time)

