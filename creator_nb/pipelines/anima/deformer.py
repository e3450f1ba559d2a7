"""HandleDeformer: ARAP driven by a model's labelled handles (ANIMA, Lean and Setiadi).

It precomputes ARAP once per handle set, solves warm-started per drag or frame, and caches
frames (any edit of the handles, the keys or the mesh empties the cache). The handles and
their keys are data on the model (:class:`creator_nb.model.handles.Handles`).
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import DeformationError
from creator_nb.model.handles import Handles

__all__ = ["handle_influence", "HandleDeformer", "deformer_for", "solve_clip"]


class HandleDeformer:
    """ARAP driven by a model's handles: live solves for drags and cached frames for keyframes.

    Parameters
    ----------
    model : Model
        With ``model.handles`` set (a :class:`Handles`). ``model.V`` is the rest shape.
    mode : {'iterative', 'linear'}
        ANIMA's two modes (see :func:`creator_nb.algorithms.deform.arap.solve`).
    tol : float
        Relative energy tolerance of the iterative mode.
    max_iter : int
    """

    def __init__(self, model, mode: str = "iterative", tol: float | None = None, max_iter: int | None = None):
        from creator_nb.algorithms.deform import arap
        self.model = model
        self.mode = mode
        self.tol = arap.TOL if tol is None else tol
        self.max_iter = arap.MAX_ITER if max_iter is None else max_iter
        self._data = None
        self._key = None
        self._last = None          # last solution (warm start for the next drag)
        self._history: list = []   # the last two (bc, U) of solves without an explicit start
        self._rotations = None     # the last solve's rotations (warm start of the next local step)
        self._frames: dict[int, np.ndarray] = {}
        self.last_energy = None
        self.last_iterations = 0
        self._watched = None
        model.observe(self._on_model, ["V", "F", "handles"])
        self._watch(model.handles)

    # -- cache invalidation ---------------------------------------------------
    def _watch(self, handles):
        if self._watched is not None:
            self._watched.unobserve(self._on_keys, ["key_times", "key_bc"])
            self._watched.unobserve(self._on_handles, ["b"])
            self._watched.unobserve(self._on_positions, ["bc"])
        self._watched = handles
        if handles is not None:
            handles.observe(self._on_keys, ["key_times", "key_bc"])
            handles.observe(self._on_handles, ["b"])
            handles.observe(self._on_positions, ["bc"])

    def _on_model(self, change):
        if change["name"] == "handles":
            self._watch(change["new"])
        self.invalidate(factorisation=True)

    def _on_handles(self, change):
        self.invalidate(factorisation=True)

    def _on_keys(self, change):
        self._frames.clear()

    def _on_positions(self, change):
        if not len(change["owner"].key_times):   # without keys every frame shows the current positions
            self._frames.clear()

    def invalidate(self, factorisation: bool = False) -> None:
        """Forget cached frames (and the ARAP factorisation)."""
        self._frames.clear()
        if factorisation:
            self._data = None
            self._key = None
            self._last = None
            self._history = []
            self._rotations = None

    def close(self) -> None:
        """Stop observing the model."""
        self.model.unobserve(self._on_model, ["V", "F", "handles"])
        self._watch(None)

    # -- solving ---------------------------------------------------------------
    @property
    def handles(self) -> Handles:
        h = self.model.handles
        if h is None or not len(h.b):
            raise DeformationError("The model has no handles yet.",
                                   "Pick vertices on the mesh and label them (e.g. 'left hand') first.")
        return h

    def data(self):
        """The ARAP precomputation for the current handle set (made on first use)."""
        from creator_nb.algorithms.deform import arap
        h = self.handles
        key = (id(self.model.V), id(self.model.F), h.b.tobytes())
        if self._data is None or self._key != key:
            self._data = arap.precompute(self.model.V, self.model.F, h.b)
            self._key = key
            self._last = None
            self._history = []
            self._rotations = None
        return self._data

    def solve(self, bc=None, initial=None) -> np.ndarray:
        """Vertices for handle positions ``bc`` (current by default), warm started.

        Without ``initial``, the start is predicted from the last two solves (a secant
        step along the drag, :func:`creator_nb.algorithms.deform.arap.extrapolate`; the rest
        shape counts as the solve of the handles at rest), or is the last solution.

        Returns
        -------
        U : (n, 3) float64
        """
        from creator_nb.algorithms.deform import arap
        data = self.data()
        bc = np.array(self.handles.bc if bc is None else bc, dtype=np.float64)
        if not self._history and self._last is None:   # the rest shape solves the handles at rest
            V = np.asarray(self.model.V, dtype=np.float64)
            self._history = [(V[data.b], V)]
        if initial is not None:
            start = initial
            self._history = []
        elif len(self._history) == 2:
            (bc0, U0), (bc1, U1) = self._history
            start = arap.extrapolate(U0, U1, bc0, bc1, bc) if bc.shape == bc1.shape else U1
        else:
            start = self._last
        R0 = self._rotations if start is not None and self.mode == "iterative" else None
        U, info = arap.solve(data, bc, initial=start, mode=self.mode, tol=self.tol,
                             max_iter=self.max_iter, return_info=True, initial_rotations=R0)
        self._rotations = info.rotations
        self._last = U
        self._history = (self._history + [(bc, U)])[-2:]
        self.last_energy = info.energies[-1]
        self.last_iterations = info.iterations
        return U

    def vertex_energy(self, U) -> np.ndarray:
        """Per-vertex ARAP energy of ``U``, (n,)."""
        from creator_nb.algorithms.deform import arap
        return arap.vertex_energy(self.data(), U)

    def frame(self, index: int, fps: float) -> np.ndarray:
        """The deformed vertices of frame ``index`` (time ``index / fps``), cached.

        Returns
        -------
        U : (n, 3) float64
        """
        from creator_nb.algorithms.deform import arap
        index = int(index)
        if index not in self._frames:
            positions = lambda j: np.asarray(self.handles.positions_at(j / float(fps)), dtype=np.float64)
            bc = positions(index)
            before = [j for j in (index - 2, index - 1) if j in self._frames]
            if len(before) == 2:                  # playing forward: predict from the two frames before
                start = arap.extrapolate(self._frames[index - 2], self._frames[index - 1],
                                         positions(index - 2), positions(index - 1), bc)
            else:
                near = min(self._frames, key=lambda j: abs(j - index)) if self._frames else None
                start = self._frames[near] if near is not None else None
            self._frames[index] = self.solve(bc, initial=start)
        return self._frames[index]

    def at_time(self, time: float, fps: float) -> np.ndarray:
        """The deformed vertices at ``time`` seconds (the frame ``round(time * fps)``)."""
        return self.frame(int(round(float(time) * fps)), fps)

    def frames(self, fps: float, start: float = 0.0, stop: float | None = None, progress=None) -> list:
        """All frames from ``start`` to ``stop`` seconds (default: the last key), in order.

        Parameters
        ----------
        progress : callable, optional
            ``progress(fraction, message)``.

        Returns
        -------
        list of (n, 3) float64
        """
        stop = self.handles.duration if stop is None else stop
        first, last = int(round(start * fps)), int(round(stop * fps))
        out = []
        for i in range(first, last + 1):
            out.append(self.frame(i, fps))
            if progress is not None:
                progress((i - first + 1) / (last - first + 1), f"frame {i}")
        return out

    @property
    def cached_frames(self) -> list:
        """Indices of the frames in the cache."""
        return sorted(self._frames)


_DEFORMERS: "weakref.WeakKeyDictionary" = None


def deformer_for(model, mode: str = "iterative", max_iter: int | None = None) -> HandleDeformer:
    """The model's HandleDeformer: a cache derived from ``model.handles`` (made on first use, shared).

    Every view and panel of one model solves with the same factorisation; it is rebuilt when
    the mesh or the handle set changes (see :meth:`HandleDeformer.invalidate`). Nothing here is
    stored: the handles, keys and solved clips are on the model and the scene.

    Parameters
    ----------
    model : Model
    mode : {'iterative', 'linear'}
        Set on the shared deformer.
    max_iter : int, optional
        Set on the shared deformer.
    """
    global _DEFORMERS
    import weakref
    if _DEFORMERS is None:
        _DEFORMERS = weakref.WeakKeyDictionary()
    d = _DEFORMERS.get(model)
    if d is None:
        d = _DEFORMERS[model] = HandleDeformer(model, mode=mode, max_iter=max_iter)
    d.mode = mode
    if max_iter is not None:
        d.max_iter = max_iter
    return d


def solve_clip(model, fps: float, name: str | None = None, progress=None, deformer=None):
    """Solve every frame of ``model``'s handle keys and return them as a DeformClip.

    Parameters
    ----------
    model : Model
        With keyed handles (``model.handles.key_times``).
    fps : float
    progress : callable, optional
        ``progress(fraction, message)``; may raise to stop.
    deformer : HandleDeformer, optional
        Default :func:`deformer_for`.

    Returns
    -------
    DeformClip
    """
    from creator_nb.model.deform_clip import DeformClip
    h = model.handles
    if h is None or not len(h.key_times):
        raise DeformationError("The handles have no keys to solve.",
                               "Set keys (or Animate from a prompt) first.")
    d = deformer if deformer is not None else deformer_for(model)
    frames = d.frames(fps, progress=progress)
    return DeformClip.from_frames(model, frames, fps, handles=h, name=name or f"{model.name} ANIMA")


def handle_influence(deformer: "HandleDeformer", label: str) -> np.ndarray:
    """Per-vertex influence of one handle, (n,) in [0, 1]: the harmonic function that is 1 on the
    handle's vertices and 0 on the other handles' (what the ARAP system's Laplacian spreads)."""
    h = deformer.handles
    data = deformer.data()
    ind = np.zeros((len(h.b), 1))
    ind[h.indices(label)] = 1.0
    w = np.zeros(len(data.V))
    w[data.b] = ind[:, 0]
    if len(data.free):
        w[data.free] = data.solve_free(-(data.L_fb @ ind))[:, 0]
    return np.clip(w, 0.0, 1.0)
