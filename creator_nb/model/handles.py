"""Labelled control points on a model, their keyframes, and the ARAP frames they drive (ANIMA).

ANIMA (Lean and Setiadi, "ANIMA - AI-Driven Natural Interpolation for Mesh
ARAP-ing") lets a user pick vertices as control points with semantic roles
("left hand", "head"), move them, and store states of them at chosen times;
between keyframes the handle positions are interpolated linearly (Sec. 2.3.8,
Fig. 4) and every frame is an as-rigid-as-possible deformation
(:mod:`creator_nb.algorithms.deform.arap`).

* :class:`Handles` (stored in the scene, on ``Model.handles``) is the data: which
  vertices each label holds, their rest and current positions, and the keyframes.
* :class:`creator_nb.pipelines.anima.deformer.HandleDeformer` turns it into vertices.

The model's ``V`` stays the rest shape; deformed vertices are derived (and shown
by the views), so saving a scene keeps the rest shape, the handles and the keys.
"""
from __future__ import annotations

import numpy as np
import traitlets
from traitlets import List, Unicode

from creator_nb.constants import KEY_TIME_TOLERANCE
from creator_nb.errors import DeformationError
from creator_nb.model.stored import Stored
from creator_nb.model.traits import Array

__all__ = ["Handles", "HandleError", "lerp_keys"]



class HandleError(DeformationError):
    """A handle edit that cannot be made (unknown or repeated label, a vertex in two handles)."""


def lerp_keys(times: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    """Linear interpolation of keyed arrays (ANIMA Fig. 4), held constant before the first and after the last key.

    Parameters
    ----------
    times : (s,) float64, increasing
    values : (s, ...) float64
    t : float

    Returns
    -------
    (...) float64
    """
    times = np.asarray(times, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if len(times) == 1 or t <= times[0]:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()
    k = int(np.searchsorted(times, t, side="right")) - 1
    a = (t - times[k]) / (times[k + 1] - times[k])
    return (1.0 - a) * values[k] + a * values[k + 1]


class Handles(Stored):
    """Labelled control points of one model: regions of vertices, their positions and keyframes.

    Every vertex belongs to at most one handle. Arrays are parallel over the ``k``
    handle vertices, grouped by label (``group[i]`` indexes ``labels``).
    """

    labels = List(Unicode(), help="Handle names, e.g. 'left hand', 'head', in creation order.").tag(stored=True)
    b = Array(dtype=np.int64, shape=(None,), help="Handle vertices, (k,) int64, each once.").tag(stored=True)
    group = Array(dtype=np.int64, shape=(None,), help="Label of each handle vertex, (k,) int64 into labels.").tag(stored=True)
    rest = Array(dtype=np.float64, shape=(None, 3), help="Rest positions of the handle vertices, (k, 3).").tag(stored=True)
    bc = Array(dtype=np.float64, shape=(None, 3), help="Current positions of the handle vertices, (k, 3).").tag(stored=True)
    key_times = Array(dtype=np.float64, shape=(None,), help="Keyframe times in seconds, (s,) increasing.").tag(stored=True)
    key_bc = Array(dtype=np.float64, shape=(None, None, 3), help="Handle positions at each key, (s, k, 3).").tag(stored=True)
    picked = Array(dtype=np.int64, shape=(None,),
                   help="Vertices picked for the next handle (the pick, lasso or brush), (p,) int64.").tag(stored=True)
    active = Unicode("", help="The selected handle's label (the one the list and the gizmo show); '' for none."
                     ).tag(stored=True)

    def __init__(self, **kwargs):
        empty = {"b": np.zeros(0, np.int64), "group": np.zeros(0, np.int64), "rest": np.zeros((0, 3)),
                 "bc": np.zeros((0, 3)), "key_times": np.zeros(0), "key_bc": np.zeros((0, 0, 3)),
                 "picked": np.zeros(0, np.int64)}
        for k, v in empty.items():
            kwargs.setdefault(k, v)
        super().__init__(**kwargs)

    # -- validation (cross-checked; a rejected edit leaves the handles as they were) --
    @traitlets.validate("labels", "b", "group", "rest", "bc", "key_times", "key_bc")
    def _valid(self, proposal):
        state = {k: getattr(self, k, None) for k in ("labels", "b", "group", "rest", "bc", "key_times", "key_bc")}
        state[proposal["trait"].name] = proposal["value"]
        problem = _problem(**state)
        if problem:
            raise HandleError(problem, "Edit handles with add/remove/move, which keep the arrays in step.")
        return proposal["value"]

    # -- reading -----------------------------------------------------------------
    def __len__(self):
        return len(self.labels)

    def __contains__(self, label):
        return label in self.labels

    def _label_index(self, label) -> int:
        if isinstance(label, (int, np.integer)):
            if 0 <= label < len(self.labels):
                return int(label)
        elif label in self.labels:
            return self.labels.index(label)
        raise HandleError(f"There is no handle {label!r}.",
                          f"Handles are: {', '.join(map(repr, self.labels)) or 'none yet'}.")

    def indices(self, label) -> np.ndarray:
        """Positions in ``b`` (and rows of ``bc``) of the vertices of one handle, (r,) int64."""
        return np.flatnonzero(self.group == self._label_index(label))

    def vertices(self, label) -> np.ndarray:
        """Mesh vertices of one handle, (r,) int64."""
        return self.b[self.indices(label)]

    def centroid(self, label, rest: bool = False) -> np.ndarray:
        """Mean current (or rest) position of one handle, (3,)."""
        rows = self.indices(label)
        return (self.rest if rest else self.bc)[rows].mean(axis=0)

    def centroids(self, rest: bool = False) -> dict:
        """``{label: (3,) position}`` for every handle."""
        return {lab: self.centroid(lab, rest=rest) for lab in self.labels}

    # -- editing -------------------------------------------------------------------
    def _assign(self, **new) -> None:
        with self.hold_trait_notifications():
            for k, v in new.items():
                setattr(self, k, v)

    def add(self, label: str, vertices, V) -> None:
        """Add a handle: ``vertices`` of the mesh with rest positions ``V[vertices]``.

        Parameters
        ----------
        label : str
            A new, non-empty name ("left hand").
        vertices : int or (r,) int
            One picked vertex, or a region from a brush or lasso.
        V : (n, 3) float64
            The model's rest vertices.
        """
        label = str(label).strip()
        if not label:
            raise HandleError("A handle needs a name.", "Type a label such as 'left hand' or 'head'.")
        if label in self.labels:
            raise HandleError(f"There is already a handle {label!r}.", "Choose another name, or remove that handle first.")
        verts = np.unique(np.atleast_1d(np.asarray(vertices, dtype=np.int64)))
        V = np.asarray(V, dtype=np.float64)
        if not len(verts):
            raise HandleError(f"Handle {label!r} has no vertices.", "Pick at least one vertex on the mesh.")
        if verts.min() < 0 or verts.max() >= len(V):
            raise HandleError(f"Handle {label!r} names vertex {int(verts.max())}, but the mesh has {len(V)} vertices.")
        taken = np.intersect1d(verts, self.b)
        if len(taken):
            owner = self.labels[int(self.group[np.flatnonzero(self.b == taken[0])[0]])]
            raise HandleError(f"Vertex {int(taken[0])} already belongs to handle {owner!r}.",
                              "A vertex can be in one handle only: pick another vertex or remove it from the other handle.")
        g = len(self.labels)
        pos = V[verts]
        keys = self.key_bc
        if len(self.key_times):  # the new handle sits still at its rest position in every key
            keys = np.concatenate([keys, np.broadcast_to(pos, (len(keys),) + pos.shape)], axis=1)
        self._assign(labels=self.labels + [label], b=np.concatenate([self.b, verts]),
                     group=np.concatenate([self.group, np.full(len(verts), g)]),
                     rest=np.concatenate([self.rest, pos]), bc=np.concatenate([self.bc, pos]),
                     key_bc=keys if len(self.key_times) else np.zeros((0, len(self.b) + len(verts), 3)))

    def remove(self, label) -> None:
        """Remove one handle (its rows in the keys too)."""
        g = self._label_index(label)
        keep = self.group != g
        group = self.group[keep]
        group = group - (group > g)
        self._assign(labels=[x for i, x in enumerate(self.labels) if i != g], b=self.b[keep], group=group,
                     rest=self.rest[keep], bc=self.bc[keep], key_bc=self.key_bc[:, keep])

    def rename(self, label, new: str) -> None:
        """Give a handle another name."""
        g = self._label_index(label)
        new = str(new).strip()
        if not new or (new in self.labels and self.labels.index(new) != g):
            raise HandleError(f"Cannot rename {label!r} to {new!r}.", "Use a new, non-empty name.")
        labels = list(self.labels)
        labels[g] = new
        self.labels = labels

    def move(self, label, delta) -> None:
        """Translate one handle's vertices by ``delta`` (3,)."""
        try:
            delta = np.asarray(delta, dtype=np.float64).reshape(3)
        except (TypeError, ValueError):
            raise HandleError(f"A move needs three numbers (x, y, z), got {str(delta)[:40]}.") from None
        bc = np.array(self.bc)
        with np.errstate(over="ignore", invalid="ignore"):
            moved = bc[self.indices(label)] + delta
        if not np.isfinite(moved).all():
            raise HandleError(f"Moving {label!r} by {str(delta.tolist())[:60]} leaves no finite position.",
                              "Give finite coordinates.")
        bc[self.indices(label)] += delta
        self.bc = bc

    def move_to(self, label, point) -> None:
        """Translate one handle so its centroid is at ``point`` (3,)."""
        self.move(label, np.asarray(point, dtype=np.float64).reshape(3) - self.centroid(label))

    def reset(self) -> None:
        """Put every handle back at its rest position."""
        self.bc = self.rest.copy()

    # -- keyframes ----------------------------------------------------------------
    def set_key(self, time: float, bc=None) -> None:
        """Store the handles' positions (current by default) as the key at ``time`` seconds."""
        time = float(time)
        if not np.isfinite(time) or time < 0:
            raise HandleError(f"A key time must be a finite time >= 0 s, got {time!r}.")
        bc = self.bc if bc is None else np.asarray(bc, dtype=np.float64)
        if bc.shape != self.bc.shape:
            raise HandleError(f"Key positions must have shape {self.bc.shape}, got {bc.shape}.")
        times, keys = list(self.key_times), list(self.key_bc) if len(self.key_times) else []
        for i, t in enumerate(times):
            if abs(t - time) < KEY_TIME_TOLERANCE:
                keys[i] = bc
                break
        else:
            times.append(time)
            keys.append(bc)
        order = np.argsort(times)
        self._assign(key_times=np.asarray(times)[order], key_bc=np.asarray(keys)[order])

    def remove_key(self, time: float) -> None:
        """Remove the key at ``time`` (seconds)."""
        hit = np.flatnonzero(np.abs(self.key_times - float(time)) < KEY_TIME_TOLERANCE)
        if not len(hit):
            raise HandleError(f"There is no key at {time} s.", f"Keys are at {list(np.round(self.key_times, 3))} s.")
        keep = np.ones(len(self.key_times), bool)
        keep[hit] = False
        self._assign(key_times=self.key_times[keep],
                     key_bc=self.key_bc[keep] if keep.any() else np.zeros((0, len(self.b), 3)))

    @property
    def duration(self) -> float:
        """Time of the last key (0 without keys)."""
        return float(self.key_times[-1]) if len(self.key_times) else 0.0

    def positions_at(self, time: float) -> np.ndarray:
        """Handle positions at ``time``: linear between keys (ANIMA Fig. 4), held outside; current without keys.

        Returns
        -------
        (k, 3) float64
        """
        if not len(self.key_times):
            return np.array(self.bc)
        return lerp_keys(self.key_times, self.key_bc, float(time))

    def __repr__(self):
        return f"<Handles {self.labels}: {len(self.b)} vertices, {len(self.key_times)} keys>"


def _problem(labels, b, group, rest, bc, key_times, key_bc) -> str:
    if any(x is None for x in (b, group, rest, bc, key_times, key_bc)):
        return ""
    k = len(b)
    if len(set(labels)) != len(labels):
        return "handle labels must be unique"
    if len(group) != k or len(rest) != k or len(bc) != k:
        return f"b, group, rest and bc must have one row per handle vertex ({k})"
    if len(np.unique(b)) != k:
        return "a vertex is in two handles"
    if k and (group.min() < 0 or group.max() >= len(labels)):
        return "group indexes a label that does not exist"
    if len(key_times):
        if key_bc.shape != (len(key_times), k, 3):
            return f"key_bc must have shape ({len(key_times)}, {k}, 3), got {key_bc.shape}"
        if np.any(np.diff(key_times) <= 0):
            return "key times must increase"
    return ""
