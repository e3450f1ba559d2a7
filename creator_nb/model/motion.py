"""A motion: a joint hierarchy with per-frame local rotations (as in BVH files).

:class:`Motion` is what :func:`creator_nb.read_bvh` returns and what the
retargeting step reads. Joint ``j``'s local transform at frame ``f`` is a
translation by ``offsets[j]`` (plus the root translation for the root, plus
``translations[f, j]`` when a joint has position channels) followed by the
rotation ``rotations[f, j]``; world transforms compose from the root down, so a
joint's world position is its parent's world transform applied to its offset.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.errors import AnimationError

__all__ = ["Motion"]


@dataclass(eq=False)
class Motion:
    """Per-frame local joint rotations on a joint hierarchy.

    Parameters
    ----------
    names : list of str
        ``k`` unique joint names (BVH End Sites are not joints).
    parents : (k,) int64
        Parent index, -1 for the root; parents come before their children.
    offsets : (k, 3) float64
        Each joint's rest offset from its parent (the root's from the origin).
    frame_time : float
        Seconds per frame.
    rotations : (n_frames, k, 4) float64
        Local rotations, quaternions ``(x, y, z, w)``.
    root_translation : (n_frames, 3) float64
        The root's position channels (added to its offset).
    translations : (n_frames, k, 3) float64, optional
        Position channels of the other joints, added to their offsets
        (zeros when only the root has them).
    end_sites : dict, optional
        ``{joint index: (3,) offset}`` of the BVH End Site below a joint, used
        to give leaf joints a direction.
    """

    names: list
    parents: np.ndarray
    offsets: np.ndarray
    frame_time: float
    rotations: np.ndarray
    root_translation: np.ndarray
    translations: np.ndarray = None
    end_sites: dict = field(default_factory=dict)

    def __post_init__(self):
        self.names = [str(n) for n in self.names]
        self.parents = np.asarray(self.parents, dtype=np.int64)
        self.offsets = np.asarray(self.offsets, dtype=float).reshape(-1, 3)
        self.rotations = np.asarray(self.rotations, dtype=float)
        self.root_translation = np.asarray(self.root_translation, dtype=float).reshape(-1, 3)
        k = len(self.names)
        if self.translations is None:
            self.translations = np.zeros((self.rotations.shape[0], k, 3))
        self.translations = np.asarray(self.translations, dtype=float)
        if len(set(self.names)) != k:
            raise AnimationError("a motion's joint names must be unique.")
        if self.parents.shape != (k,) or self.offsets.shape != (k, 3):
            raise AnimationError(f"a motion with {k} joints needs {k} parents and {k} offsets.")
        if np.sum(self.parents < 0) != 1 or any(p >= j for j, p in enumerate(self.parents) if p >= 0):
            raise AnimationError("a motion needs exactly one root and parents listed before children.")
        n = self.rotations.shape[0]
        if n == 0:
            raise AnimationError("the motion has no frames.", "Give at least one frame.")
        if self.rotations.shape != (n, k, 4) or self.root_translation.shape != (n, 3) \
                or self.translations.shape != (n, k, 3):
            raise AnimationError("a motion's rotations must be (n_frames, k, 4), its root translation "
                                 "(n_frames, 3) and its translations (n_frames, k, 3).")
        if not (np.isfinite(self.frame_time) and self.frame_time > 0):
            raise AnimationError(f"frame time {self.frame_time!r} must be a positive number of seconds.")
        for a in (self.offsets, self.rotations, self.root_translation, self.translations):
            if not np.all(np.isfinite(a)):
                raise AnimationError("a motion holds a value that is not a finite number.")

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.rotations.shape[0])

    @property
    def n_joints(self) -> int:
        """Number of joints ``k``."""
        return len(self.names)

    @property
    def fps(self) -> float:
        """Frames per second, ``1 / frame_time``."""
        return 1.0 / self.frame_time

    @property
    def duration(self) -> float:
        """Seconds from the first frame to the last."""
        return (self.n_frames - 1) * self.frame_time

    @property
    def times(self) -> np.ndarray:
        """(n_frames,) frame times in seconds, from 0."""
        return np.arange(self.n_frames) * self.frame_time

    def index(self, name: str) -> int:
        """Index of the joint called ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise AnimationError(f"the motion has no joint called {name!r}.",
                                 f"Its joints are: {', '.join(self.names)}.") from None

    def local_translations(self) -> np.ndarray:
        """(n_frames, k, 3) each joint's translation from its parent, per frame."""
        t = self.offsets[None] + self.translations
        root = int(np.flatnonzero(self.parents < 0)[0])
        t[:, root] += self.root_translation
        return t

    def world_transforms(self, rest=False):
        """World rotations and positions of every joint, every frame.

        Parameters
        ----------
        rest : bool
            The rest pose instead (identity rotations, no translation
            channels): shapes then have ``n_frames = 1``.

        Returns
        -------
        R : (n_frames, k, 3, 3) float64
        X : (n_frames, k, 3) float64
            In the file's units.
        """
        if rest:
            rot = np.broadcast_to(np.eye(3), (1, self.n_joints, 3, 3))
            tr = self.offsets[None].copy()
        else:
            rot = Rotation.from_quat(self.rotations.reshape(-1, 4)).as_matrix().reshape(
                self.n_frames, self.n_joints, 3, 3)
            tr = self.local_translations()
        n = rot.shape[0]
        R = np.empty((n, self.n_joints, 3, 3))
        X = np.empty((n, self.n_joints, 3))
        for j, p in enumerate(self.parents):
            if p < 0:
                R[:, j] = rot[:, j]
                X[:, j] = tr[:, j]
            else:
                R[:, j] = R[:, p] @ rot[:, j]
                X[:, j] = X[:, p] + np.einsum("fab,fb->fa", R[:, p], tr[:, j])
        return R, X

    def world_positions(self) -> np.ndarray:
        """(n_frames, k, 3) joint positions in the world, in the file's units."""
        return self.world_transforms()[1]

    def subset(self, start=0, stop=None, step=1) -> "Motion":
        """The frames ``start:stop:step`` as a new motion."""
        sl = slice(start, stop, step)
        return Motion(list(self.names), self.parents.copy(), self.offsets.copy(),
                      self.frame_time * step, self.rotations[sl].copy(),
                      self.root_translation[sl].copy(), self.translations[sl].copy(),
                      dict(self.end_sites))
