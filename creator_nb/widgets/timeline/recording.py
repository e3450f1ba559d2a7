"""The timeline's recording: while it plays, a dragged joint or ANIMA handle is keyed at every frame.

Monster Mash (Dvorožňák et al., *Monster Mash: a single-view approach to
casual 3D modeling and animation*) records animation by performance: while
the animation plays, the user drags a part and the drag is recorded, frame by
frame, into the loop; the parts not dragged go on playing what was recorded
before. Here, with *record* on and *play* pressed, the kernel plays the clip
(the browser's mixer would not see the drags) and a ticker in the browser
beats at the scene's frame rate. At each beat:

* the joints dragged in the last :data:`HOLD_SECONDS` (the rig view's drag
  turns them) keep the dragged rotation and are keyed at that frame, the other
  joints show the clip's rotations there; keys between the last recorded frame
  and this one are dropped, so the recording replaces what was there;
* the shape of an ANIMA handle drag (``timeline.live_shape(model)``: the app
  gives the Open-mesh tab's live shape) is kept for that frame; when recording
  stops, the frames become a :class:`~creator_nb.model.deform_clip.DeformClip`
  (frames not dragged over hold the nearest recorded shape).

Recorded keys are ordinary keys of the clip: they play back, save and export.
"""
from __future__ import annotations

import time as _time

import numpy as np

from creator_nb.model.clip import Clip
from creator_nb.errors import AnimationError, CreatorError
from creator_nb.widgets.timeline.facts import KEYING_LENGTH

__all__ = ["RecordingMixin", "HOLD_SECONDS"]

#: A dragged joint (or handle) counts as held this long after the last drag event: a drag reaches
#: the kernel ~10 times a second, the frames come 24 times a second.
HOLD_SECONDS = 0.4


class RecordingMixin:
    """Recording while playing (a part of :class:`~creator_nb.widgets.timeline.panel.Timeline`)."""

    def _init_recording(self):
        self._held: set = set()          # joints of the key model dragged lately
        self._drag_pose = None           # the user's latest pose of that model
        self._last_drag = -np.inf        # monotonic time of the last joint drag event
        self._last_frame = None          # the last frame keyed in this pass
        self._shape_drag = -np.inf       # monotonic time of the last ANIMA handle drag
        self._shape_frames: dict = {}    # frame -> (n, 3) recorded ANIMA shape
        self.live_shape = None           # callable(model) -> (n, 3) array or None (the app sets it)
        self.recorded_frames = 0         # frames keyed (tests, benchmarks)

    @property
    def recording_live(self) -> bool:
        """Whether the timeline records a performance now (record on, playing)."""
        return self._recording and self.scene.playing

    def _record_clip(self):
        """The clip recording goes into (made for the rigged model when there is none); it gets a length."""
        clip = self.clip
        if clip is None:
            m = self._key_model()
            if m is None or (m.skeleton is None and self.live_shape is None):
                raise AnimationError("There is nothing to record: no rigged model.",
                                     "Rig a model first (Rig tab), or open a mesh with handles.")
            clip = Clip(name=f"{m.name} recording", target=m.name,
                        joint_names=list(m.skeleton.names) if m.skeleton is not None else [],
                        fps=self.scene.fps, duration=KEYING_LENGTH).aim_at(m)
            self.scene.clips = list(self.scene.clips) + [clip]
            self._select_clip(len([c for c in self.scene.clips if isinstance(c, Clip)]) - 1)
        elif clip.duration <= 0:
            clip.duration = self.length          # the loop keeps its length while keys come in
        return clip

    def _start_recording_pass(self):
        self._held, self._drag_pose, self._last_frame = set(), None, None
        self._shape_frames = {}

    # ------------------------------------------------------------ input
    def _record_drag(self, old, new):
        """A joint drag while recording: remember which joints it turned and the pose it made."""
        if new is None:
            return
        moved = set(range(len(new.rotations)))
        if old is not None and old.rotations is not None and len(old.rotations) == len(new.rotations):
            d = np.abs(np.asarray(new.rotations) - np.asarray(old.rotations)).max(axis=1)
            moved = set(np.flatnonzero(d > 1e-9).tolist())
            if np.abs(np.asarray(new.root_translation) - np.asarray(old.root_translation)).max() > 1e-12:
                moved.add(-1)                  # the root was moved
        self._held |= moved
        self._drag_pose = new
        self._last_drag = _time.monotonic()

    def _record_shape_drag(self):
        self._shape_drag = _time.monotonic()

    # ------------------------------------------------------------ the beat
    def _record_tick(self, t):
        """One frame of a recording pass at time ``t`` (seconds): key what is dragged, show the rest."""
        clip = self.clip
        m = self._key_model()
        if clip is None or m is None:
            return
        fps = clip.fps
        f = int(round(t * fps))
        tf = f / fps
        if self._last_frame is not None and f < self._last_frame:
            self._last_frame = None              # the loop wrapped: a new pass
        now = _time.monotonic()
        dragging = bool(self._held) and now - self._last_drag <= HOLD_SECONDS and self._drag_pose is not None
        if not dragging:
            self._held, self._last_frame = set(), None
        try:
            pose = None
            if m.skeleton is not None and m.pose is not None:
                pose = clip.sample(tf) if clip.n_keys and list(clip.joint_names) == list(m.skeleton.names) \
                    else m.pose.copy()
                if dragging:
                    pose = self._held_pose(pose)
                    self._key_frame(clip, f, pose)
            self._setting = True
            try:
                if pose is not None:
                    m.pose = pose
            finally:
                self._setting = False
            if self.live_shape is not None and now - self._shape_drag <= HOLD_SECONDS:
                U = self.live_shape(m)
                if U is not None:
                    self._shape_frames[f] = np.array(U, np.float32)
        except CreatorError as exc:
            self._say(exc.user_message(), "error")

    def _held_pose(self, pose):
        from creator_nb.model.skeleton import Pose
        q = np.array(pose.rotations, float)
        r = np.array(pose.root_translation, float)
        src = self._drag_pose
        for j in self._held:
            if j == -1:
                r = np.array(src.root_translation, float)
            elif j < len(q):
                q[j] = src.rotations[j]
        return Pose(rotations=q, root_translation=r)

    def _key_frame(self, clip, f, pose):
        fps = clip.fps
        if clip.n_keys and self._last_frame is not None and f - self._last_frame > 1:
            # the recording replaces what was between its last frame and this one
            keep = ~((clip.times > (self._last_frame + 0.5) / fps) & (clip.times < (f - 0.5) / fps))
            if not keep.all():
                clip.set_keys(clip.times[keep], clip.rotations[keep], clip.root_translation[keep])
        clip.set_key(f / fps, pose)
        self._last_frame = f
        self.recorded_frames += 1

    def _finish_recording(self):
        """Recording stopped (or playing did): ANIMA shapes recorded become a clip of solved frames."""
        frames, self._shape_frames = self._shape_frames, {}
        self._held, self._last_frame = set(), None
        if not frames:
            return None
        from creator_nb.model.deform_clip import DeformClip
        m = self._key_model()
        if m is None:
            return None
        clip = self.clip
        last = max(int(round(self.length * self.scene.fps)), max(frames))
        have = np.array(sorted(frames))
        # every frame of the loop: the nearest recorded shape (a frame not dragged over holds it)
        seq = [frames[int(have[np.argmin(np.abs(have - f))])] for f in range(last + 1)]
        deform = DeformClip.from_frames(m, seq, self.scene.fps, name=f"{m.name} recorded")
        deform.loop = True if clip is None else clip.loop
        self.scene.clips = list(self.scene.clips) + [deform]
        self._select_clip(len([c for c in self.scene.clips if isinstance(c, Clip)]) - 1)
        self._say(f"Recorded {len(frames)} frames of the handle drag into {deform.name!r}.")
        return deform
