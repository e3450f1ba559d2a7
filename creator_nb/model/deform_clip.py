"""DeformClip: a clip of solved per-vertex frames (ANIMA's keyframed ARAP animation).

ANIMA (Lean and Setiadi, "ANIMA - AI-Driven Natural Interpolation for Mesh
ARAP-ing") keys labelled handles and solves an as-rigid-as-possible shape for
every frame in between. A :class:`DeformClip` stores both: the handle keys it
was solved from (``handle_times``, ``handle_positions``, ``handle_vertices``) and
the solved frames (``vertex_frames``), so a scene file keeps exactly what was
shown, and every view plays the same frames (the 3-D view as three.js morph
targets, a glTF file as morph targets with a ``weights`` channel, the AR photo
through :func:`creator_nb.pipelines.animate.playback.vertices_at`).

Between frames the shape is linear in time (what three.js and glTF do with
one morph target per frame and LINEAR weights keys). Frame ``i`` shows time
``i * frame_step`` seconds; ``frame_step`` is ``1 / fps`` unless the frames were
thinned to keep the clip under :data:`MAX_VERTEX_FRAMES`.
"""
from __future__ import annotations

import numpy as np
import traitlets
from traitlets import Float

from creator_nb.model.clip import Clip, ClipError
from creator_nb.model.traits import Array

__all__ = ["DeformClip", "MAX_VERTEX_FRAMES", "thin_frames"]

#: At most this many vertex-frames (frames x vertices) are kept in one clip: 2M vertex-frames are
#: 24 MB of float32 positions, what the browser receives once as morph targets and a GLB holds.
#: Longer or denser animations keep every ``s``-th frame (linear in between), see :func:`thin_frames`.
MAX_VERTEX_FRAMES = 2_000_000


def thin_frames(n_frames: int, n_vertices: int, limit: int = MAX_VERTEX_FRAMES) -> int:
    """The frame stride that keeps ``frames x vertices`` within ``limit`` (1: keep every frame).

    Parameters
    ----------
    n_frames, n_vertices : int
    limit : int

    Returns
    -------
    int
        ``s >= 1`` such that ``ceil((n_frames - 1) / s) + 1`` frames of ``n_vertices`` fit.
    """
    if n_frames <= 2 or n_frames * n_vertices <= limit:
        return 1
    keep = max(2, limit // max(n_vertices, 1))
    return int(np.ceil((n_frames - 1) / (keep - 1)))


class DeformClip(Clip):
    """A clip whose frames are solved vertex positions of one model (see the module docstring).

    Parameters
    ----------
    vertex_frames : (f, n, 3) float32
        Vertex positions of each frame, in the model's own coordinates (as ``model.V``).
    frame_step : float
        Seconds between two stored frames (``1 / fps`` unless thinned).
    handle_times : (s,) float64
        The handle key times the frames were solved from.
    handle_positions : (s, k, 3) float64
        The handle vertices' positions at each key.
    handle_vertices : (k,) int64
        The handle vertices (rows of ``handle_positions``).
    """

    vertex_frames = Array(np.zeros((0, 0, 3), np.float32), dtype=np.float32,
                          shape=(None, None, 3)).tag(stored=True)
    frame_step = Float(1.0 / 24.0).tag(stored=True)
    handle_times = Array(np.zeros(0), dtype=np.float64, shape=(None,)).tag(stored=True)
    handle_positions = Array(np.zeros((0, 0, 3)), dtype=np.float64, shape=(None, None, 3)).tag(stored=True)
    handle_vertices = Array(np.zeros(0, np.int64), dtype=np.int64, shape=(None,)).tag(stored=True)

    @classmethod
    def from_frames(cls, model, frames, fps: float, handles=None, name: str | None = None,
                    limit: int = MAX_VERTEX_FRAMES) -> "DeformClip":
        """A clip of ``frames`` (frame ``i`` at ``i / fps`` s) for ``model``, thinned to ``limit``.

        Parameters
        ----------
        model : Model
        frames : sequence of (n, 3) float
        fps : float
        handles : Handles, optional
            Its keys are kept with the frames.
        limit : int
            See :data:`MAX_VERTEX_FRAMES`.
        """
        U = np.asarray(frames, dtype=np.float32)
        n = model.n_vertices
        if U.ndim != 3 or U.shape[1:] != (n, 3) or not len(U):
            raise ClipError(f"deformation frames must be (f, {n}, 3) for {model.name!r}, got {U.shape}.",
                             "Solve the frames for this model (HandleDeformer.frames).")
        step = thin_frames(len(U), n, limit)
        keep = np.arange(0, len(U), step)
        if keep[-1] != len(U) - 1:     # the last frame stays (the clip ends where the keys end)
            keep = np.append(keep, len(U) - 1)
        times = keep / float(fps)
        clip = cls(name=name or f"{model.name} ANIMA", fps=float(fps), loop=True)
        clip.aim_at(model)
        clip.duration = float(times[-1])       # the timeline spans the frames, not a keying span
        if step == 1:
            clip.frame_step = 1.0 / float(fps)
            clip.vertex_frames = U
        else:   # resample on an even grid of the kept spacing (the last frame may be closer)
            clip.frame_step = float(step) / float(fps)
            grid = np.arange(int(np.ceil(times[-1] / clip.frame_step - 1e-9)) + 1) * clip.frame_step
            grid[-1] = min(grid[-1], times[-1])
            clip.vertex_frames = np.stack([_lerp(times, U[keep], t) for t in grid]).astype(np.float32)
        if handles is not None and len(handles.key_times):
            clip.handle_times = handles.key_times
            clip.handle_positions = handles.key_bc
            clip.handle_vertices = handles.b
        return clip

    @traitlets.validate("frame_step")
    def _valid_step(self, proposal):
        s = float(proposal["value"])
        if not np.isfinite(s) or s <= 0:
            raise ClipError(f"frame_step must be a positive number of seconds, got {proposal['value']!r}.")
        return s

    @traitlets.validate("handle_positions")
    def _valid_handles(self, proposal):
        v = proposal["value"]
        if len(v) != len(self.handle_times) and len(self.handle_times):
            raise ClipError("handle_positions needs one row of positions per handle time.")
        return v

    @traitlets.observe("vertex_frames", "frame_step")
    def _frames_changed(self, change):
        self._invalidate()

    # ------------------------------------------------------------------ queries
    @property
    def n_vertex_frames(self) -> int:
        """Number of stored frames."""
        return len(self.vertex_frames)

    @property
    def frame_times(self) -> np.ndarray:
        """(f,) seconds of the stored frames."""
        t = np.arange(self.n_vertex_frames) * self.frame_step
        if self.duration > 0 and len(t):
            t[-1] = min(t[-1], self.duration)     # a thinned clip's last frame ends it
        return t

    @property
    def end_time(self) -> float:
        if self.duration > 0:
            return float(self.duration)
        own = (self.n_vertex_frames - 1) * self.frame_step if self.n_vertex_frames else 0.0
        return max(float(own), super().end_time)

    @property
    def is_empty(self) -> bool:
        return not self.n_vertex_frames and super().is_empty

    def key_times(self) -> np.ndarray:
        """(u,) the handle key times (and any bone or whole-model keys), for the timeline's markers."""
        return np.unique(np.concatenate([self.handle_times, super().key_times()]))

    def animates(self, model) -> bool:
        """Whether the clip moves ``model``: it drives it and its frames have its vertex count."""
        if not self.drives(model):
            return False
        return not self.n_vertex_frames or self.vertex_frames.shape[1] == model.n_vertices

    def vertices_at(self, t: float) -> np.ndarray:
        """The shape at scene time ``t`` (wrapped or held like the clip), linear between frames.

        Returns
        -------
        (n, 3) float64
        """
        if not self.n_vertex_frames:
            raise ClipError(f"clip {self.name!r} has no frames.", "Animate the handles first.")
        return _lerp(self.frame_times, self.vertex_frames, float(self.local_time(t)))

    def handle_centroids_at(self, t: float, handles) -> dict:
        """``{label: (3,) model-frame centroid}`` of ``handles``' vertices in the shape at ``t``."""
        U = self.vertices_at(t)
        return {lab: U[handles.vertices(lab)].mean(axis=0) for lab in handles.labels}

    def morph_weights(self) -> tuple:
        """Keyframe times and weights that play the frames as morph targets (one per frame).

        Returns
        -------
        times : (f,) float64
        weights : (f, f) float64
            Row ``j`` is frame ``j``'s one-hot weights: LINEAR interpolation between rows is
            the linear blend of two neighbouring frames, as :meth:`vertices_at`.
        """
        return self.frame_times, np.eye(self.n_vertex_frames)

    def __repr__(self):
        return (f"<DeformClip {self.name!r}: {self.n_vertex_frames} frames of "
                f"{self.vertex_frames.shape[1]} vertices, {len(self.handle_times)} handle keys>")


def _lerp(times, values, t):
    times = np.asarray(times, dtype=np.float64)
    if len(times) == 1 or t <= times[0]:
        return np.asarray(values[0], dtype=np.float64)
    if t >= times[-1]:
        return np.asarray(values[-1], dtype=np.float64)
    k = int(np.searchsorted(times, t, side="right")) - 1
    a = (t - times[k]) / (times[k + 1] - times[k])
    return (1.0 - a) * np.asarray(values[k], np.float64) + a * np.asarray(values[k + 1], np.float64)
