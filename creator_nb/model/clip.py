"""Keyframe animation: clips of joint rotations, root and whole-model transforms.

A :class:`Clip` holds keys for one model:

* **bone animation** (CREATOR, Zhou et al., *CREATOR: sketch-based 3D modeling
  and animation in augmented reality*, "Keyframe Animation"): at each key time a
  local rotation per joint (quaternions ``(x, y, z, w)``) and the root's
  translation;
* **whole-model transform** (CREATOR's "normal deformation animation", and
  MagicToon's two-endpoint animation, Feng et al., *MagicToon: A 2D-to-3D
  creative cartoon modeling system with mobile AR*, Sec. 4.3): position,
  rotation and scale of the whole model at its own key times.

Rotations interpolate by slerp, positions and scales linearly (or Catmull-Rom
with ``interpolation='catmull_rom'``). CREATOR's UI has six key slots at 24 fps;
more keys are allowed. The in-between frames are computed once, on first use,
and cached (CREATOR stores them after the first loop); editing a key drops the
cache.
"""
from __future__ import annotations

import uuid

import numpy as np
import traitlets
from traitlets import Bool, Float, Int, List, Unicode

from creator_nb.algorithms.motion import interpolate
from creator_nb.constants import FPS, KEY_TIME_TOLERANCE, MAX_FPS, MIN_FPS, ZERO_NORM
from creator_nb.errors import AnimationError
from creator_nb.model.skeleton import Pose
from creator_nb.model.stored import Stored
from creator_nb.model.traits import Array

__all__ = ["Clip", "CLIP_INTERPOLATIONS", "SAMPLE_TRAITS", "Recorder", "model_uid"]


def model_uid(model) -> str:
    """The id a clip uses to find its model again: ``model.meta['uid']``, made on first use.

    Names are not enough: Make 3D makes a new model with the old one's name,
    and a clip made for the old model must not drive the new one. The id lives
    in the model's stored ``meta``, so it survives a scene file.
    """
    uid = model.meta.get("uid")
    if not uid:
        uid = model.meta["uid"] = uuid.uuid4().hex   # in place: no redraw for a bookkeeping key
    return uid

#: Interpolations a clip offers for positions and scales (rotations use slerp,
#: or a normalised Catmull-Rom on quaternions for ``catmull_rom``).
CLIP_INTERPOLATIONS = ("linear", "catmull_rom")

#: The traits that change a clip's samples (baked frames, sampled poses, the model transform):
#: a change to one clears the clip's cache, and a view showing the clip redraws on them.
SAMPLE_TRAITS = ("joint_names", "times", "rotations", "root_translation", "model_times", "model_position",
                 "model_rotation", "model_scale", "pivot", "interpolation", "fps", "duration", "loop")



class ClipError(AnimationError, traitlets.TraitError):
    """An AnimationError traitlets also recognises, so held assignments roll back."""


_IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


class Clip(Stored):
    """Keys of one model's animation (see the module docstring).

    Parameters
    ----------
    name : str
    target : str
        Name of the model the clip animates.
    target_uid : str
        :func:`model_uid` of that model: the clip drives that model only. A clip
        joining a scene without one is bound then (:mod:`creator_nb.model.binding`);
        until it is (no model fits yet, an older file), the name decides.
    joint_names : list of k str
        The skeleton's joint names the rotation columns follow.
    times : (m,) float64
        Bone key times in seconds, strictly increasing.
    rotations : (m, k, 4) float64
        Local joint rotations at each key.
    root_translation : (m, 3) float64
        Root translation at each key.
    model_times : (q,) float64
        Whole-model key times.
    model_position, model_scale : (q, 3) float64
    model_rotation : (q, 4) float64
        The whole model turns and scales about ``pivot`` and is then moved
        by the position: ``x -> R (S (x - pivot)) + pivot + position``.
    pivot : (3,) float64
        The point the whole model turns and scales about (its centre).
    fps : float
        Frames per second (24, as CREATOR).
    duration : float
        Seconds; 0 means "until the last key".
    loop : bool
    interpolation : {'linear', 'catmull_rom'}
    slots : int
        Number of key slots the keyframe UI shows (CREATOR: 6).
    speed : float
        The speed the keys were retimed to (1: as made); informational, the keys carry it.
    """

    name = Unicode("clip").tag(stored=True)
    target = Unicode("").tag(stored=True)
    target_uid = Unicode("").tag(stored=True)
    joint_names = List(Unicode()).tag(stored=True)
    times = Array(np.zeros(0), dtype=np.float64, shape=(None,)).tag(stored=True)
    rotations = Array(np.zeros((0, 0, 4)), dtype=np.float64, shape=(None, None, 4)).tag(stored=True)
    root_translation = Array(np.zeros((0, 3)), dtype=np.float64, shape=(None, 3)).tag(stored=True)
    model_times = Array(np.zeros(0), dtype=np.float64, shape=(None,)).tag(stored=True)
    model_position = Array(np.zeros((0, 3)), dtype=np.float64, shape=(None, 3)).tag(stored=True)
    model_rotation = Array(np.zeros((0, 4)), dtype=np.float64, shape=(None, 4)).tag(stored=True)
    model_scale = Array(np.zeros((0, 3)), dtype=np.float64, shape=(None, 3)).tag(stored=True)
    pivot = Array(np.zeros(3), dtype=np.float64, shape=(3,)).tag(stored=True)
    fps = Float(FPS).tag(stored=True)
    duration = Float(0.0).tag(stored=True)
    loop = Bool(True).tag(stored=True)
    interpolation = Unicode("linear").tag(stored=True)
    slots = Int(6).tag(stored=True)
    speed = Float(1.0, help="How fast the clip plays compared with how it was made (its keys are retimed by "
                  "creator_nb.pipelines.animate.motion_files.set_speed; this remembers the factor).").tag(stored=True)

    _KEY_TRAITS = ("joint_names", "times", "rotations", "root_translation", "model_times",
                   "model_position", "model_rotation", "model_scale", "interpolation", "fps")

    def __init__(self, **kwargs):
        self._cache = {}
        super().__init__(**kwargs)
        self.observe(self._invalidate, names=list(SAMPLE_TRAITS))

    # ------------------------------------------------------------------ target
    def aim_at(self, model) -> "Clip":
        """Make this clip animate ``model`` (by name and by :func:`model_uid`)."""
        self.target, self.target_uid = model.name, model_uid(model)
        return self

    def drives(self, model) -> bool:
        """Whether the clip's target is ``model`` (joint names are checked by the player).

        A clip with an id drives only the model with that id, even when
        another model has the same name; one without a target drives any model.
        """
        if self.target_uid:
            return model.meta.get("uid") == self.target_uid
        return not self.target or self.target == model.name

    def animates(self, model) -> bool:
        """Whether the clip moves ``model``: it drives it and its bone keys fit its skeleton."""
        if not self.drives(model):
            return False
        sk = model.skeleton
        return not self.n_keys or (sk is not None and list(sk.names) == list(self.joint_names))

    # ------------------------------------------------------------------ checks
    def _check(self, **proposed):
        v = {n: proposed.get(n, getattr(self, n)) for n in self._KEY_TRAITS}
        m = len(v["times"])
        k = len(v["joint_names"])
        if v["rotations"].shape[0] != m or v["root_translation"].shape[0] != m:
            raise ClipError(f"{m} bone key times but {v['rotations'].shape[0]} rotation keys and "
                             f"{v['root_translation'].shape[0]} root keys.",
                             "Set keys with Clip.set_key or Clip.set_keys.")
        if m and v["rotations"].shape[1] != k:
            raise ClipError(f"the rotation keys have {v['rotations'].shape[1]} joints but the clip "
                             f"names {k}.", "Give one joint name per rotation column.")
        q = len(v["model_times"])
        if not (len(v["model_position"]) == len(v["model_rotation"]) == len(v["model_scale"]) == q):
            raise ClipError("the whole-model keys need one position, rotation and scale per time.")
        for name in ("times", "model_times"):
            t = v[name]
            if len(t) and (not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0) or t[0] < 0):
                raise ClipError(f"{name} must be finite, >= 0 and strictly increasing.")
        for name in ("rotations", "root_translation", "model_position", "model_rotation",
                     "model_scale"):
            if not np.all(np.isfinite(v[name])):
                raise ClipError(f"a {name.replace('_', ' ')} key is not a finite number.")
        for name in ("rotations", "model_rotation"):
            if v[name].size and np.any(np.linalg.norm(v[name], axis=-1) < ZERO_NORM):
                raise ClipError(f"a {name.replace('_', ' ')} key is the zero quaternion.",
                                 "Use (0, 0, 0, 1) for no rotation.")
        if v["interpolation"] not in CLIP_INTERPOLATIONS:
            raise ClipError(f"interpolation {v['interpolation']!r} is unknown.",
                             f"Use one of {CLIP_INTERPOLATIONS}.")
        if not (np.isfinite(v["fps"]) and MIN_FPS <= v["fps"] <= MAX_FPS):
            raise ClipError(f"fps must be between {MIN_FPS} and {MAX_FPS}, got {v['fps']!r}.")

    @traitlets.validate(*_KEY_TRAITS)
    def _valid_keys(self, proposal):
        value = proposal["value"]
        name = proposal["trait"].name
        if name in ("rotations", "model_rotation") and value.size:
            n = np.linalg.norm(value, axis=-1, keepdims=True)
            if np.all(n > ZERO_NORM) and np.all(np.isfinite(value)):
                value = value / n
        self._check(**{name: value})
        return value

    @traitlets.validate("duration")
    def _valid_duration(self, proposal):
        d = float(proposal["value"])
        if not np.isfinite(d) or d < 0:
            raise ClipError(f"duration must be a number of seconds >= 0, got {proposal['value']!r}.")
        return d

    def _invalidate(self, change=None):
        self._cache.clear()

    # -------------------------------------------------------------- queries
    @property
    def k(self) -> int:
        """Number of joints the clip animates."""
        return len(self.joint_names)

    @property
    def n_keys(self) -> int:
        """Number of bone keys."""
        return len(self.times)

    @property
    def end_time(self) -> float:
        """Length in seconds: ``duration``, or the last key when it is 0."""
        if self.duration > 0:
            return float(self.duration)
        last = [t[-1] for t in (self.times, self.model_times) if len(t)]
        return float(max(last)) if last else 0.0

    @property
    def n_frames(self) -> int:
        """Frames in one playthrough at ``fps`` (both ends included)."""
        return int(round(self.end_time * self.fps)) + 1

    @property
    def is_empty(self) -> bool:
        return not len(self.times) and not len(self.model_times)

    def key_times(self) -> np.ndarray:
        """(u,) all key times (bone and whole-model), sorted, for the timeline's markers."""
        return np.unique(np.concatenate([self.times, self.model_times]))

    def slot_times(self) -> np.ndarray:
        """(slots,) evenly spread times for CREATOR's key slots over the clip's length.

        The length is ``duration`` (or one second per slot gap when 0).
        """
        end = self.end_time if self.end_time > 0 else float(self.slots - 1) / 2
        return np.round(np.linspace(0.0, end, self.slots) * self.fps) / self.fps

    def local_time(self, t):
        """Map scene time to clip time: wrap around when looping, else hold the ends."""
        t = np.asarray(t, dtype=float)
        end = self.end_time
        if end <= 0:
            return np.zeros_like(t)
        if self.loop:   # the end itself shows the last key; just after it, the clip starts again
            m = np.mod(t, end)
            return np.where((t > 0) & (m == 0), end, m)
        return np.clip(t, 0.0, end)

    def _require_keys(self):
        if not len(self.times):
            raise AnimationError(f"clip {self.name!r} has no bone keys.",
                                 "Set a key from the current pose first (Clip.set_key).")

    def _rot_kind(self):
        return "catmull_rom" if self.interpolation == "catmull_rom" else "slerp"

    def sample(self, t) -> Pose:
        """The pose at time ``t`` (seconds, wrapped or clamped by :meth:`local_time`).

        Raises
        ------
        AnimationError
            The clip has no bone keys.
        """
        self._require_keys()
        lt = float(self.local_time(t))
        q = interpolate.sample_keys(self.times, self.rotations, lt, self._rot_kind())
        r = interpolate.sample_keys(self.times, self.root_translation, lt, self.interpolation)
        return Pose(rotations=q, root_translation=r)

    def sample_transform(self, t):
        """Whole-model transform at time ``t``.

        Returns
        -------
        position : (3,) float64
        rotation : (4,) float64
        scale : (3,) float64
            Identity when the clip has no whole-model keys.
        """
        if not len(self.model_times):
            return np.zeros(3), _IDENTITY.copy(), np.ones(3)
        lt = float(self.local_time(t))
        return (interpolate.sample_keys(self.model_times, self.model_position, lt, self.interpolation),
                interpolate.sample_keys(self.model_times, self.model_rotation, lt, self._rot_kind()),
                interpolate.sample_keys(self.model_times, self.model_scale, lt, self.interpolation))

    def transform_points(self, V, t):
        """Points ``V (n, 3)`` moved by the whole-model transform at time ``t``."""
        V = np.asarray(V, dtype=float)
        if not len(self.model_times):
            return V.copy()
        from scipy.spatial.transform import Rotation
        pos, rot, sc = self.sample_transform(t)
        return Rotation.from_quat(rot).apply((V - self.pivot) * sc) + self.pivot + pos

    def node_transform(self, t):
        """The whole-model transform as a node's TRS about the origin (three.js, glTF).

        Returns
        -------
        position : (3,) ``pivot + position - R (S pivot)``
        rotation : (4,)
        scale : (3,)
        """
        from scipy.spatial.transform import Rotation
        pos, rot, sc = self.sample_transform(t)
        return self.pivot + pos - Rotation.from_quat(rot).apply(self.pivot * sc), rot, sc

    def bake(self):
        """Every frame's pose, computed once and cached until a key changes.

        Returns
        -------
        dict
            ``times (f,)``, ``rotations (f, k, 4)``, ``root_translation (f, 3)``,
            ``position (f, 3)``, ``rotation (f, 4)``, ``scale (f, 3)``.
        """
        if "bake" not in self._cache:
            t = np.arange(self.n_frames) / self.fps
            out = {"times": t}
            if len(self.times):
                out["rotations"] = interpolate.sample_keys(self.times, self.rotations, t,
                                                           self._rot_kind())
                out["root_translation"] = interpolate.sample_keys(self.times, self.root_translation,
                                                                  t, self.interpolation)
            if len(self.model_times):
                out["position"] = interpolate.sample_keys(self.model_times, self.model_position, t,
                                                          self.interpolation)
                out["rotation"] = interpolate.sample_keys(self.model_times, self.model_rotation, t,
                                                          self._rot_kind())
                out["scale"] = interpolate.sample_keys(self.model_times, self.model_scale, t,
                                                       self.interpolation)
            for v in out.values():
                v.flags.writeable = False
            self._cache["bake"] = out
        return self._cache["bake"]

    def frame_pose(self, frame: int) -> Pose:
        """The cached pose of frame ``frame`` (wrapped when looping)."""
        b = self.bake()
        self._require_keys()
        f = int(frame) % self.n_frames if self.loop else int(np.clip(frame, 0, self.n_frames - 1))
        return Pose(rotations=b["rotations"][f], root_translation=b["root_translation"][f])

    def cached(self, key, compute):
        """A value cached with the baked frames (e.g. skinned vertices per frame).

        ``compute()`` runs once per ``key`` until a key of the clip changes.
        """
        store = self._cache.setdefault("user", {})
        if key not in store:
            store[key] = compute()
        return store[key]

    # -------------------------------------------------------------- editing
    def snap(self, t) -> float:
        """``t`` rounded to the clip's frame grid."""
        return float(np.round(float(t) * self.fps) / self.fps)

    def set_keys(self, times, rotations, root_translation=None, joint_names=None):
        """Replace all bone keys at once (validated together; on error nothing changes)."""
        times = np.asarray(times, dtype=float).reshape(-1)
        rotations = np.asarray(rotations, dtype=float)
        if rotations.ndim == 2:
            rotations = rotations[None]
        if root_translation is None:
            root_translation = np.zeros((len(times), 3))
        root_translation = np.asarray(root_translation, dtype=float).reshape(-1, 3)
        names = list(self.joint_names if joint_names is None else joint_names)
        self._check(times=times, rotations=rotations, root_translation=root_translation,
                    joint_names=names)
        with self.hold_trait_notifications():
            self.joint_names = names
            self.times, self.rotations, self.root_translation = times, rotations, root_translation

    def _key_index(self, t):
        hit = np.flatnonzero(np.abs(self.times - t) <= KEY_TIME_TOLERANCE)
        return int(hit[0]) if hit.size else None

    def set_key(self, t, pose, snap=True) -> int:
        """Set (or replace) the bone key at time ``t`` from a pose.

        Parameters
        ----------
        t : float
            Seconds (snapped to the frame grid unless ``snap=False``).
        pose : Pose, or (k, 4) rotations

        Returns
        -------
        int
            The key's index.
        """
        t = self.snap(t) if snap else float(t)
        if not np.isfinite(t) or t < 0:
            raise AnimationError(f"a key time must be a number of seconds >= 0, got {t!r}.")
        if isinstance(pose, Pose):
            q, r = np.asarray(pose.rotations, float), np.asarray(pose.root_translation, float)
        else:
            q, r = np.asarray(pose, float), np.zeros(3)
        if q.ndim != 2 or q.shape[1] != 4:
            raise AnimationError(f"a key's rotations must be (k, 4) quaternions, got {q.shape}.")
        if self.k and len(q) != self.k:
            raise AnimationError(f"the pose has {len(q)} joints but the clip animates {self.k}.",
                                 "Key a pose of the clip's own skeleton.")
        names = self.joint_names or [f"joint{i}" for i in range(len(q))]
        i = self._key_index(t)
        times, rots, roots = self.times.copy(), self.rotations.copy(), self.root_translation.copy()
        if i is not None:
            rots[i], roots[i] = q, r
        else:
            i = int(np.searchsorted(times, t))
            if rots.shape[1] != len(q):
                rots = np.zeros((0, len(q), 4))
            times = np.insert(times, i, t)
            rots = np.insert(rots, i, q, axis=0)
            roots = np.insert(roots, i, r, axis=0)
        self.set_keys(times, rots, roots, names)
        return i

    def delete_key(self, i) -> None:
        """Delete bone key ``i`` (an index)."""
        i = self._index(i)
        self.set_keys(np.delete(self.times, i), np.delete(self.rotations, i, axis=0),
                      np.delete(self.root_translation, i, axis=0))

    def _index(self, i):
        n = self.n_keys
        if not isinstance(i, (int, np.integer)) or not -n <= i < n:
            raise AnimationError(f"there is no key {i!r}; the clip has {n} keys.")
        return int(i) % n

    def move_key(self, i, t, snap=True) -> int:
        """Move bone key ``i`` to time ``t``; returns its new index.

        Raises
        ------
        AnimationError
            Another key already sits at ``t``.
        """
        i = self._index(i)
        t = self.snap(t) if snap else float(t)
        j = self._key_index(t)
        if j is not None and j != i:
            raise AnimationError(f"a key already sits at {t:.3f} s.",
                                 "Delete that key first, or move this one elsewhere.")
        if not np.isfinite(t) or t < 0:
            raise AnimationError(f"a key time must be a number of seconds >= 0, got {t!r}.")
        times = self.times.copy()
        times[i] = t
        order = np.argsort(times, kind="stable")
        self.set_keys(times[order], self.rotations[order], self.root_translation[order])
        return int(np.flatnonzero(order == i)[0])

    def set_transform_key(self, t, position=(0, 0, 0), rotation=(0, 0, 0, 1), scale=(1, 1, 1),
                          snap=True) -> int:
        """Set (or replace) a whole-model key: position, rotation (quaternion) and scale."""
        t = self.snap(t) if snap else float(t)
        pos = np.asarray(position, float).reshape(3)
        rot = np.asarray(rotation, float).reshape(4)
        sc = np.asarray(scale, float).reshape(-1)
        sc = np.repeat(sc, 3) if sc.size == 1 else sc.reshape(3)
        if np.any(sc <= 0):
            raise AnimationError(f"scale {sc.tolist()} must be positive.",
                                 "A model cannot shrink to nothing or turn inside out.")
        mt = self.model_times
        hit = np.flatnonzero(np.abs(mt - t) <= KEY_TIME_TOLERANCE)
        P, R, S = self.model_position.copy(), self.model_rotation.copy(), self.model_scale.copy()
        if hit.size:
            i = int(hit[0])
            P[i], R[i], S[i] = pos, rot, sc
        else:
            i = int(np.searchsorted(mt, t))
            mt = np.insert(mt, i, t)
            P, R, S = np.insert(P, i, pos, 0), np.insert(R, i, rot, 0), np.insert(S, i, sc, 0)
        self._check(model_times=mt, model_position=P, model_rotation=R, model_scale=S)
        with self.hold_trait_notifications():
            self.model_times, self.model_position, self.model_rotation, self.model_scale = mt, P, R, S
        return i

    def copy(self) -> "Clip":
        """An independent copy."""
        return type(self)(**{k: (v.copy() if hasattr(v, "copy") else v)
                       for k, v in self.stored_state().items()})

    def __repr__(self):
        return (f"<Clip {self.name!r}: {self.n_keys} bone keys, {len(self.model_times)} model keys, "
                f"{self.end_time:.2f} s at {self.fps:g} fps>")

    # ---------------------------------------------------------- recording
    def record(self, get_pose, get_time):
        """A :class:`Recorder` that keys ``get_pose()`` at ``get_time()`` on each drag.

        Monster Mash (Dvorožňák et al., *Monster Mash: a single-view approach to
        casual 3D modeling and animation*) records animation by performance:
        while recording, each joint drag becomes a key at the current time.
        """
        return Recorder(self, get_pose, get_time)


class Recorder:
    """Turns joint drags into keys while recording (see :meth:`Clip.record`)."""

    def __init__(self, clip, get_pose, get_time):
        self.clip, self.get_pose, self.get_time = clip, get_pose, get_time
        self.recording = False

    def start(self):
        self.recording = True

    def stop(self):
        self.recording = False

    def on_drag(self, *args, **kwargs):
        """Call after each drag step (a DragController's on_drag or on_release)."""
        if self.recording:
            return self.clip.set_key(self.get_time(), self.get_pose())
        return None
