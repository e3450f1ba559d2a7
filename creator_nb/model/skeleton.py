"""Skeletons and poses: the rig a model is deformed with.

A :class:`Skeleton` is a tree of joints in the model's rest pose: positions
``J (k, 3)``, parents ``P (k,)`` (``-1`` for the one root), unique ``names`` and
each joint's ``kind`` as CREATOR defines them: the ``"root"`` is fixed, a
``"parent"`` joint rotates, a ``"child"`` joint translates and rotates.
A :class:`Pose` holds one local rotation per joint (quaternions ``(x, y, z, w)``,
scalar last, identity = rest pose) and the root's translation.

Both validate as a whole: a rejected value raises
:class:`creator_nb.errors.RigError` and leaves the object as it was. To change
the number of joints, assign J, P, names and kinds together with
:meth:`Skeleton.set_rig` (or inside ``hold_trait_notifications``).
"""
from __future__ import annotations

import numpy as np
import traitlets

from creator_nb.constants import SAME_POINT, TINY, ZERO_NORM
from creator_nb.errors import RigError
from creator_nb.model.traits import Array

from creator_nb.model.stored import Stored

__all__ = ["Skeleton", "Pose", "JOINT_KINDS", "check_rig"]

#: CREATOR's joint kinds: the root is fixed, a parent rotates, a child translates and rotates.
JOINT_KINDS = ("root", "parent", "child")



def _raise(message, hint=""):
    raise RigError(message, hint)  # also a TraitError: held assignments roll back


def default_kinds(P):
    """CREATOR kinds from the tree alone: the root, joints with children rotate, leaves translate too."""
    P = np.asarray(P)
    has_child = np.zeros(len(P), bool)
    has_child[P[(P >= 0) & (P < len(P))]] = True
    return ["root" if p < 0 else ("parent" if c else "child") for p, c in zip(P, has_child)]


def check_rig(J, P, names=None, kinds=None):
    """Check a skeleton's arrays; raise :class:`RigError` saying what is wrong.

    Parameters
    ----------
    J : (k, 3) float64
        Joint positions.
    P : (k,) int64
        Parent of each joint, ``-1`` for the root.
    names : list of k str, optional
    kinds : list of k str in ``JOINT_KINDS``, optional
    """
    J = np.asarray(J, dtype=float)
    P = np.asarray(P)
    if J.ndim != 2 or J.shape[1] != 3:
        _raise(f"Joint positions J must have shape (k, 3), got {J.shape}.")
    k = len(J)
    if P.shape != (k,):
        _raise(f"There are {k} joints but {P.size} parents.",
               "Give one parent index per joint (-1 for the root).")
    if names is not None and len(names) != k:
        _raise(f"There are {k} joints but {len(names)} names.", "Give one name per joint.")
    if kinds is not None and len(kinds) != k:
        _raise(f"There are {k} joints but {len(kinds)} kinds.", "Give one kind per joint.")
    if k < 2:
        _raise("The skeleton has no bones: it needs at least two joints.",
               "Add a joint and link it to the first one.")
    if names is not None:
        seen = {}
        for i, n in enumerate(names):
            if not isinstance(n, str) or not n:
                _raise(f"Joint {i}'s name must be a non-empty string, got {n!r}.")
            if n in seen:
                _raise(f"Two joints ({seen[n]} and {i}) are both named {n!r}.",
                       "Give every joint its own name.")
            seen[n] = i
    if kinds is not None:
        for i, kd in enumerate(kinds):
            if kd not in JOINT_KINDS:
                _raise(f"Joint {i}'s kind is {kd!r}.", f"Use one of {', '.join(JOINT_KINDS)}.")
    bad = np.flatnonzero((P < -1) | (P >= k))
    if bad.size:
        _raise(f"Joint {bad[0]}'s parent {P[bad[0]]} is not a joint index.",
               f"Use 0..{k - 1} for a parent joint, or -1 for the root.")
    roots = np.flatnonzero(P < 0)
    label = (lambda j: repr(names[j])) if names is not None else (lambda j: f"joint {j}")
    if roots.size == 0:
        _raise("The skeleton has no root: every joint has a parent, so the parents make a loop.",
               "Set the parent of the joint that should stay fixed to -1.")
    if roots.size > 1:
        _raise(f"The skeleton has {roots.size} roots ({', '.join(label(j) for j in roots[:4])}).",
               "Give every joint but one a parent, so the joints make one tree.")
    self_parent = np.flatnonzero(P == np.arange(k))
    if self_parent.size:
        _raise(f"{label(self_parent[0])} is its own parent.", "Pick another parent.")
    # every joint must reach the root within k steps, or it sits on a cycle
    depth_ok = np.zeros(k, bool)
    depth_ok[roots] = True
    cur = P.copy()
    for _ in range(k):
        reached = cur < 0
        depth_ok |= reached
        cur = np.where(reached, -1, P[np.maximum(cur, 0)])
        cur[reached] = -1
    if not depth_ok.all():
        j = int(np.flatnonzero(~depth_ok)[0])
        cycle, x = [], j
        while x not in cycle:
            cycle.append(x)
            x = int(P[x])
        start = cycle.index(x)
        loop = cycle[start:] + [x]
        _raise("The skeleton's parents make a cycle: " + " -> ".join(label(c) for c in loop) + ".",
               "Break the loop by giving one of these joints another parent.")
    if not np.isfinite(J).all():
        _raise("Joint positions must be finite numbers.")
    child = np.flatnonzero(P >= 0)
    lengths = np.linalg.norm(J[child] - J[P[child]], axis=1)
    size = max(float(np.ptp(J, axis=0).max()), TINY)
    short = child[lengths <= SAME_POINT * size]   # a zero-length bone
    if short.size:
        c = int(short[0])
        _raise(f"The bone from {label(int(P[c]))} to {label(c)} has zero length.",
               "Move one of the two joints, or merge them into one joint.")


class Skeleton(Stored):
    """A tree of joints in the model's rest pose (see the module docstring).

    Parameters
    ----------
    J : (k, 3) float64
        Joint positions, model (or image) frame.
    P : (k,) int64
        Parent index of each joint, ``-1`` for the root. Parents need not
        come before their children.
    names : list of k str, optional
        Unique joint names; ``joint0``, ``joint1``... by default.
    kinds : list of k str, optional
        ``"root"``, ``"parent"`` or ``"child"``; by default the root, joints
        with children are parents, leaves are children.
    """

    J = Array(dtype=np.float64, shape=(None, 3), allow_none=True,
              help="Joint positions, (k, 3) float64.").tag(stored=True)
    P = Array(dtype=np.int64, shape=(None,), allow_none=True,
              help="Parent of each joint, (k,) int64, -1 for the root.").tag(stored=True)
    names = traitlets.List(traitlets.Unicode(), help="k unique joint names.").tag(stored=True)
    kinds = traitlets.List(traitlets.Unicode(), help="k joint kinds (root, parent, child).").tag(stored=True)

    def __init__(self, J=None, P=None, names=None, kinds=None, **kwargs):
        if J is not None or P is not None:
            k = 0 if J is None else len(np.asarray(J))
            if names is None:
                names = [f"joint{i}" for i in range(k)]
            if kinds is None and P is not None and np.asarray(P).shape == (k,):
                kinds = default_kinds(P)
            kwargs.update(J=J, P=P, names=list(names), kinds=list(kinds or []))
        super().__init__(**kwargs)

    # -- validation (cross-validated, so held assignments are checked together) --
    def _check(self, **proposed):
        vals = {n: proposed.get(n, getattr(self, n)) for n in ("J", "P", "names", "kinds")}
        if vals["J"] is None and vals["P"] is None and not vals["names"] and not vals["kinds"]:
            return  # the empty skeleton a file loader starts from
        if vals["J"] is None or vals["P"] is None:
            _raise("A skeleton needs both joint positions J and parents P.")
        check_rig(vals["J"], vals["P"], vals["names"], vals["kinds"])

    @traitlets.validate("J")
    def _valid_J(self, proposal):
        self._check(J=proposal["value"])
        return proposal["value"]

    @traitlets.validate("P")
    def _valid_P(self, proposal):
        self._check(P=proposal["value"])
        return proposal["value"]

    @traitlets.validate("names")
    def _valid_names(self, proposal):
        self._check(names=proposal["value"])
        return proposal["value"]

    @traitlets.validate("kinds")
    def _valid_kinds(self, proposal):
        self._check(kinds=proposal["value"])
        return proposal["value"]

    def set_rig(self, J, P, names=None, kinds=None):
        """Replace the whole skeleton at once (the number of joints may change).

        Raises :class:`RigError` and keeps the old skeleton if the new one is invalid.
        """
        k = len(np.asarray(J))
        names = [f"joint{i}" for i in range(k)] if names is None else list(names)
        kinds = default_kinds(P) if kinds is None and np.asarray(P).shape == (k,) else list(kinds or [])
        check_rig(J, P, names, kinds)  # fail before touching anything
        with self.hold_trait_notifications():
            self.J, self.P, self.names, self.kinds = J, P, names, kinds

    # -- queries --
    @property
    def k(self) -> int:
        """Number of joints."""
        return 0 if self.J is None else len(self.J)

    def __len__(self):
        return self.k

    def __repr__(self):
        return f"Skeleton({self.k} joints, root {self.names[self.root]!r})" if self.k else "Skeleton(empty)"

    @property
    def root(self) -> int:
        """Index of the root joint."""
        return int(np.flatnonzero(self.P < 0)[0])

    def index(self, name: str) -> int:
        """Index of the joint called ``name`` (RigError naming the known joints if absent)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise RigError(f"There is no joint named {name!r}.",
                           f"Known joints: {', '.join(self.names)}.") from None

    def children(self, j) -> np.ndarray:
        """Indices of joint ``j``'s children (``j`` an index or a name)."""
        if isinstance(j, str):
            j = self.index(j)
        return np.flatnonzero(self.P == int(j))

    def bones(self) -> np.ndarray:
        """(b, 2) int64 ``(parent, child)`` pairs, one per non-root joint."""
        child = np.flatnonzero(self.P >= 0)
        return np.stack([self.P[child], child], axis=1).astype(np.int64)

    def order(self) -> np.ndarray:
        """A topological order of the joints (every parent before its children), from the root."""
        order = [self.root]
        i = 0
        while i < len(order):
            order.extend(self.children(order[i]).tolist())
            i += 1
        return np.asarray(order, dtype=np.int64)

    def copy(self) -> "Skeleton":
        """An independent copy."""
        return Skeleton(self.J.copy(), self.P.copy(), list(self.names), list(self.kinds))

    def transformed(self, scale=1.0, offset=(0.0, 0.0, 0.0)) -> "Skeleton":
        """A copy with joints at ``J * scale + offset``."""
        return Skeleton(self.J * scale + np.asarray(offset, float), self.P.copy(),
                        list(self.names), list(self.kinds))


def _unit_quaternions(q, name="rotations"):
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if (n < ZERO_NORM).any():
        j = int(np.flatnonzero(n[..., 0] < ZERO_NORM)[0])
        _raise(f"Rotation {j} is the zero quaternion.", "Use (0, 0, 0, 1) for no rotation.")
    return q / n


class Pose(Stored):
    """One local rotation per joint and the root's translation.

    Parameters
    ----------
    rotations : (k, 4) float64
        Local joint rotations as quaternions ``(x, y, z, w)`` about each joint's
        rest position, in the rest pose's axes; normalised on assignment.
        ``(0, 0, 0, 1)`` is the rest pose.
    root_translation : (3,) float64
        Translation of the whole skeleton.
    """

    rotations = Array(dtype=np.float64, shape=(None, 4), allow_none=True,
                      help="Local joint rotations, (k, 4) quaternions (x, y, z, w).").tag(stored=True)
    root_translation = Array(np.zeros(3), dtype=np.float64, shape=(3,), allow_none=False,
                             help="Root translation, (3,) float64.").tag(stored=True)

    @traitlets.validate("rotations")
    def _valid_rotations(self, proposal):
        q = proposal["value"]
        return None if q is None else _unit_quaternions(q)

    @classmethod
    def identity(cls, k) -> "Pose":
        """The rest pose of a ``k``-joint skeleton (or of a Skeleton)."""
        if isinstance(k, Skeleton):
            k = k.k
        q = np.zeros((int(k), 4))
        q[:, 3] = 1.0
        return cls(rotations=q, root_translation=np.zeros(3))

    @property
    def k(self) -> int:
        return 0 if self.rotations is None else len(self.rotations)

    def is_identity(self) -> bool:
        """Whether this is exactly the rest pose."""
        q = self.rotations
        return bool((q is None or (np.abs(q[:, :3]).max(initial=0) == 0 and (q[:, 3] > 0).all()))
                    and not self.root_translation.any())

    def copy(self) -> "Pose":
        return Pose(rotations=None if self.rotations is None else self.rotations.copy(),
                    root_translation=self.root_translation.copy())

    def with_rotation(self, j, rotation) -> "Pose":
        """A copy with joint ``j``'s local rotation replaced (a quaternion or a scipy Rotation)."""
        q = self.rotations.copy()
        q[int(j)] = rotation.as_quat() if hasattr(rotation, "as_quat") else np.asarray(rotation, float)
        return Pose(rotations=q, root_translation=self.root_translation.copy())
