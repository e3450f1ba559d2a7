"""Prompt to animation (ANIMA, Lean and Setiadi, Sec. 2.3.9): handles' labels and coordinates plus a prompt -> a plan.

A *plan* is the handles' absolute positions (one point per label: the centroid
of its vertices) at a few key times. :meth:`Plan.apply` turns it into
deltas from the rest positions and stores them as the handles' keyframes, which
:class:`~creator_nb.model.handles.HandleDeformer` turns into ARAP frames.

Two planners behind one interface (``planner.plan(request, progress=, cancel=)``):

* :class:`OfflinePlanner` needs no network: it reads verbs (clap, wave, raise,
  lower, kick, jump, walk, nod, turn, move ... forward/back/up/down) applied to body
  parts (hands, arms, legs, feet, head, torso, tail) and sides (left, right) from the
  prompt, finds the labels naming those parts (the side from the label, else from
  the position: the character faces the viewer, so its left is +x), and moves them by
  amounts relative to the model's size.
* :class:`LLMPlanner` asks any OpenAI-compatible chat-completions server (through
  the ``openai`` client) and reads its answer only as data: JSON, validated
  against :data:`PLAN_SCHEMA`, with labels, times and coordinates checked.
  Timeout, retries, cancel and progress; with ``fallback=True`` a failure (server
  down, too slow, a garbage answer) is reported in ``plan.notes`` and the offline
  plan is used instead.
"""
from __future__ import annotations

import json
import os
import re
import threading
import time as _time
from dataclasses import dataclass, field

import numpy as np

from creator_nb.constants import ZERO_NORM
from creator_nb.errors import PlannerError

__all__ = ["PlanRequest", "Plan", "OfflinePlanner", "LLMPlanner", "plan_animation", "animate",
           "PLAN_SCHEMA", "PARTS", "VERBS", "PlannerCancelled"]

#: Body parts the offline planner knows, and the words (in prompts and labels) that name them.
PARTS = {
    "hand": ("hand", "hands", "wrist", "wrists", "palm", "palms", "fist", "fists", "finger", "fingers", "paw", "paws"),
    "arm": ("arm", "arms", "elbow", "elbows", "shoulder", "shoulders", "forearm", "forearms"),
    "leg": ("leg", "legs", "knee", "knees", "thigh", "thighs", "shin", "shins"),
    "foot": ("foot", "feet", "toe", "toes", "ankle", "ankles", "hoof", "hooves"),
    "head": ("head", "neck", "face", "nose", "chin", "skull", "snout", "muzzle"),
    "torso": ("torso", "body", "chest", "belly", "hip", "hips", "waist", "trunk", "spine", "pelvis", "stomach"),
    "tail": ("tail",),
    "ear": ("ear", "ears"),
    "wing": ("wing", "wings"),
}
#: A part no label names falls back to these neighbours (hands -> the arms' labels, ...).
PART_FALLBACK = {"hand": ("arm",), "arm": ("hand",), "leg": ("foot",), "foot": ("leg",), "head": (), "torso": ()}
#: Verbs the offline planner knows, and their word forms.
VERBS = {
    "clap": ("clap", "claps", "clapping", "clapped"),
    "wave": ("wave", "waves", "waving", "waved", "wag", "wags", "wagging", "shake", "shakes", "shaking"),
    "raise": ("raise", "raises", "raising", "raised", "lift", "lifts", "lifting", "lifted"),
    "lower": ("lower", "lowers", "lowering", "lowered", "drop", "drops", "dropping"),
    "kick": ("kick", "kicks", "kicking", "kicked"),
    "jump": ("jump", "jumps", "jumping", "jumped", "hop", "hops", "hopping", "bounce", "bounces"),
    "walk": ("walk", "walks", "walking", "walked", "march", "marches", "marching", "stroll", "strolls"),
    "nod": ("nod", "nods", "nodding", "nodded"),
    "turn": ("turn", "turns", "turning", "turned", "rotate", "rotates", "rotating", "look", "looks", "looking"),
    "move": ("move", "moves", "moving", "moved", "put", "puts", "bring", "brings", "swing", "swings",
             "step", "steps", "stretch", "stretches", "reach", "reaches", "go", "goes", "push", "pushes",
             "pull", "pulls", "shift", "shifts", "slide", "slides"),
}
#: Direction words of "move" clauses: unit vectors in the world (x right, y up, z towards the viewer).
DIRECTIONS = {
    "forward": (0, 0, 1), "forwards": (0, 0, 1), "ahead": (0, 0, 1), "front": (0, 0, 1),
    "backward": (0, 0, -1), "backwards": (0, 0, -1), "back": (0, 0, -1), "behind": (0, 0, -1),
    "up": (0, 1, 0), "upward": (0, 1, 0), "upwards": (0, 1, 0), "high": (0, 1, 0),
    "down": (0, -1, 0), "downward": (0, -1, 0), "downwards": (0, -1, 0),
    "outward": "out", "outwards": "out", "out": "out", "apart": "out", "sideways": "out",
    "inward": "in", "inwards": "in", "in": "in", "together": "in",
}
SIDES = {"left": ("left", "l"), "right": ("right", "r")}
_BOTH = ("both", "two", "all", "each")

#: The plan an LLM must answer with (validated before anything is read from it).
PLAN_SCHEMA = {
    "type": "object",
    "required": ["keys"],
    "properties": {
        "keys": {
            "type": "array", "minItems": 1, "maxItems": 240,
            "items": {
                "type": "object",
                "required": ["time", "positions"],
                "properties": {
                    "time": {"type": "number", "minimum": 0, "maximum": 600},
                    "positions": {
                        "type": "object",
                        "additionalProperties": {"type": "array", "minItems": 3, "maxItems": 3,
                                                 "items": {"type": "number"}},
                    },
                },
            },
        },
        "notes": {"type": "string"},
    },
}


#: Longest LLM answer read (characters): 240 keys of a few dozen handles fit in well under this.
MAX_ANSWER_CHARS = 1_000_000


def _no_constants(name):
    raise PlannerError(f"The LLM's answer holds {name}, not a finite number.", "Try again, or use the offline planner.")


class PlannerCancelled(PlannerError):
    """The user cancelled planning."""


@dataclass
class PlanRequest:
    """What a planner is given: the handles' labels and coordinates, the prompt, the model's size.

    Attributes
    ----------
    labels : list of str
    positions : (h, 3) float64
        One point per label (the rest centroid of its vertices), world units.
    prompt : str
    size : float
        The model's height (its largest bounding-box side), world units.
    center : (3,) float64
        Centre of the model's bounding box.
    duration : float
        Suggested length of the animation, seconds.
    extent : (3,) float64, optional
        The bounding box's sides (default: a cube of ``size``).
    """

    labels: list
    positions: np.ndarray
    prompt: str
    size: float
    center: np.ndarray
    duration: float = 2.0
    extent: np.ndarray | None = None

    def __post_init__(self):
        self.positions = np.asarray(self.positions, dtype=np.float64).reshape(-1, 3)
        self.center = np.asarray(self.center, dtype=np.float64).reshape(3)
        self.extent = (np.full(3, float(self.size)) if self.extent is None
                       else np.asarray(self.extent, dtype=np.float64).reshape(3))

    @classmethod
    def from_model(cls, model, prompt: str, duration: float = 2.0) -> "PlanRequest":
        """A request for ``model.handles`` (rest centroids) and ``model.V``'s size."""
        h = model.handles
        if h is None or not len(h.labels):
            raise PlannerError("The model has no labelled handles.",
                               "Pick vertices and label them ('left hand', 'head', ...) before writing a prompt.")
        V = np.asarray(model.V)
        lo, hi = V.min(axis=0), V.max(axis=0)
        pos = np.array([h.centroid(lab, rest=True) for lab in h.labels])
        return cls(list(h.labels), pos, str(prompt), float((hi - lo).max()), 0.5 * (lo + hi), float(duration),
                   hi - lo)

    def to_json(self) -> dict:
        """The structured prompt of ANIMA Sec. 2.3.9 (labels with coordinates, the user prompt)."""
        return {"control_points": [{"label": lab, "position": [round(float(c), 5) for c in p]}
                                   for lab, p in zip(self.labels, self.positions)],
                "prompt": self.prompt, "model_height": round(self.size, 5),
                "model_center": [round(float(c), 5) for c in self.center],
                "model_extent": [round(float(c), 5) for c in self.extent],
                "duration_seconds": self.duration,
                "frame": "x right, y up, z towards the viewer; the character faces +z, so its left is +x"}


@dataclass
class Plan:
    """Absolute positions of the handles (one point per label) at key times.

    Attributes
    ----------
    times : (s,) float64
        Increasing, seconds.
    positions : dict of str -> (s, 3) float64
        Labels absent stay at rest.
    source : str
        ``'offline'`` or ``'llm:<model>'``.
    notes : list of str
        What the planner understood, and any fallback.
    seconds : float
        Time spent planning.
    """

    times: np.ndarray
    positions: dict
    source: str
    notes: list = field(default_factory=list)
    seconds: float = 0.0

    def deltas(self, handles) -> np.ndarray:
        """Per-key displacement of every handle vertex from its rest position, ``(s, k, 3)``.

        A label moves all its vertices by its centroid's displacement (ANIMA's
        "post-processed into local deltas").
        """
        s = len(self.times)
        D = np.zeros((s, len(handles.b), 3))
        for lab, P in self.positions.items():
            rows = handles.indices(lab)
            D[:, rows] = (np.asarray(P) - handles.centroid(lab, rest=True))[:, None, :]
        return D

    def apply(self, handles) -> None:
        """Replace the handles' keyframes by this plan (rest + deltas at each key time)."""
        D = self.deltas(handles)
        keys = handles.rest[None] + D
        with handles.hold_trait_notifications():
            handles.key_times = np.asarray(self.times, dtype=np.float64)
            handles.key_bc = keys
            handles.bc = keys[0]

    def to_dict(self) -> dict:
        return {"keys": [{"time": float(t), "positions": {lab: [float(c) for c in P[i]]
                                                           for lab, P in self.positions.items()}}
                         for i, t in enumerate(self.times)], "source": self.source, "notes": self.notes}


def _check_cancel(cancel):
    if cancel is not None and (cancel.is_set() if hasattr(cancel, "is_set") else cancel()):
        raise PlannerCancelled("Planning was cancelled.", "Press Animate again to start over.")


# -- the offline planner ---------------------------------------------------------
def _words(text: str) -> list:
    return re.findall(r"[a-z]+", text.lower())


def _label_part(label: str):
    words = _words(label)
    for part, names in PARTS.items():
        if any(w in names for w in words):
            return part
    return None


def _label_side(label: str):
    words = _words(label)
    for side, names in SIDES.items():
        if any(w in names for w in words):
            return side
    return None


@dataclass
class _Clause:
    verb: str
    part: str | None
    side: str | None       # 'left', 'right', or None (both / unnamed)
    direction: object      # a vector, 'in', 'out' or None
    text: str


def parse_prompt(prompt: str) -> list:
    """The prompt's clauses as (verb, body part, side, direction), in order.

    Raises
    ------
    PlannerError
        No verb the offline planner knows.
    """
    text = prompt.lower()
    pieces = re.split(r"\bwhile\b|\bthen\b|\band\b|[,;.]|\bas\b", text)
    clauses = []
    last_verb = None
    for piece in pieces:
        words = _words(piece)
        if not words:
            continue
        verb = next((v for w in words for v, forms in VERBS.items() if w in forms), None)
        part = next((p for w in words for p, names in PARTS.items() if w in names), None)
        side = next((s for w in words for s, names in SIDES.items() if w == names[0]), None)
        if any(w in _BOTH for w in words):
            side = None
        direction = next((DIRECTIONS[w] for w in words if w in DIRECTIONS), None)
        if verb is None and part is not None and direction is not None:
            verb = "move"
        if verb is None and part is not None and last_verb is not None:
            verb = last_verb          # "raise the left hand and the right hand"
        if verb is None:
            continue
        if verb == "move" and direction is None and part is None:
            continue
        clauses.append(_Clause(verb, part, side, direction, piece.strip()))
        last_verb = verb
    if not clauses:
        raise PlannerError(f"The offline planner found no motion it knows in {prompt!r}.",
                           "Use verbs such as clap, wave, raise, lower, kick, jump, walk, nod, turn, or "
                           "'move the left leg forward'; or choose the LLM planner.")
    return clauses


#: Where the offline planner puts a shoulder: this fraction of the way from the body's axis to
#: the hand at rest (the arm's root is not among the handles). A figure drawn with its arms out
#: (ANIMA's, the example person) has its shoulders at about 0.3 of the reach.
SHOULDER_REACH = 0.3

#: Largest turn of an arm about its shoulder between two keys of an offline plan. Handles move
#: linearly between keys (ANIMA, Sec. 2.3.8), so a hand swung from its rest to a clap in one step
#: cuts the chord of its arc: its arm was 0.57 of its length mid-swing, and ARAP squeezed the arm
#: into the chest. With keys at most this angle apart the chord is within 1 - cos(7.5 deg) < 0.9 %
#: of the arc.
MAX_ARM_TURN = np.radians(15.0)


def shoulder_of(req: PlanRequest, hand) -> np.ndarray:
    """Where the offline planner puts the shoulder of a hand at rest position ``hand`` (3,).

    :data:`SHOULDER_REACH` of the way from the body's axis to the hand, at the hand's height and
    depth (the arm's root is not among the handles).

    Returns
    -------
    (3,) float64
    """
    hand = np.asarray(hand, dtype=np.float64)
    return np.array([req.center[0] + SHOULDER_REACH * (hand[0] - req.center[0]), hand[1], hand[2]])


def _slerp_dirs(u, v, f):
    """Unit directions ``f`` of the way from unit ``u`` (3,) to unit ``v`` (3,) along the great circle."""
    c = float(np.clip(u @ v, -1.0, 1.0))
    ang = np.arccos(c)
    if ang < 1e-9:
        return u.copy()
    return (np.sin((1 - f) * ang) * u + np.sin(f * ang) * v) / np.sin(ang)


def _arm_arcs(req, times, body, arm, arms):
    """Key times and positions with the arms turning about their shoulders, at their length.

    Parameters
    ----------
    req : PlanRequest
    times : (s,) float64
    body : (s, h, 3) float64
        Offsets of every handle from rest that move the body (jump, turn) and the other limbs:
        linear between keys.
    arm : (s, h, 3) float64
        Offsets of the ``arms`` handles from the arm motions (clap, wave, raise, ...): each key's
        hand goes to its arm's length from the shoulder, the same way, and between keys the hand
        turns about the shoulder (keys are added so that no step turns more than
        :data:`MAX_ARM_TURN`).
    arms : list of int
        The handles that are hands or arms.

    Returns
    -------
    times : (t,) float64
    offsets : (t, h, 3) float64
    """
    rest = np.asarray(req.positions, dtype=np.float64)
    s = len(times)
    dirs, length, shoulder = {}, {}, {}
    for i in arms:
        shoulder[i] = shoulder_of(req, rest[i])
        length[i] = float(np.linalg.norm(rest[i] - shoulder[i]))
        d = rest[i] + arm[:, i] - shoulder[i]
        n = np.linalg.norm(d, axis=1, keepdims=True)
        dirs[i] = np.where(n > ZERO_NORM * max(length[i], 1.0), d / np.maximum(n, ZERO_NORM),
                           (rest[i] - shoulder[i]) / max(length[i], ZERO_NORM))
    out_t, out = [], []
    for k in range(s):
        last = k == s - 1
        turn = 0.0 if last else max((float(np.arccos(np.clip(dirs[i][k] @ dirs[i][k + 1], -1, 1))) for i in arms),
                                    default=0.0)
        steps = 1 if last else max(1, int(np.ceil(turn / MAX_ARM_TURN - 1e-9)))
        for j in range(steps):
            f = j / steps
            t = times[k] if last else (1 - f) * times[k] + f * times[k + 1]
            row = body[k] if last else (1 - f) * body[k] + f * body[k + 1]
            row = row + (arm[k] if last else (1 - f) * arm[k] + f * arm[k + 1])
            for i in arms:
                u = dirs[i][k] if last else _slerp_dirs(dirs[i][k], dirs[i][k + 1], f)
                row[i] = (body[k, i] if last else (1 - f) * body[k, i] + f * body[k + 1, i]) \
                    + shoulder[i] + length[i] * u - rest[i]
            out_t.append(t)
            out.append(row)
    return np.asarray(out_t), np.asarray(out)


class OfflinePlanner:
    """Rule-based plans from verbs x body parts x sides; needs no network.

    Parameters
    ----------
    cycles : int
        Repetitions of periodic motions (clap, wave, walk, nod, jump).
    amplitude : float
        Scale of every motion (1 = the default magnitudes, fractions of the model's height).
    """

    name = "offline"

    def __init__(self, cycles: int = 2, amplitude: float = 1.0):
        self.cycles = int(cycles)
        self.amplitude = float(amplitude)

    # which labels a clause moves
    def _targets(self, req: PlanRequest, part, side, verb) -> list:
        labels = req.labels
        if part is None:
            if verb in ("jump", "turn"):
                return list(range(len(labels)))
            part = {"clap": "hand", "wave": "hand", "kick": "leg", "nod": "head", "walk": "leg",
                    "raise": "hand", "lower": "hand"}.get(verb)
            if part is None:
                return []
        tried = (part,) + PART_FALLBACK.get(part, ())
        for p in tried:
            hits = [i for i, lab in enumerate(labels) if _label_part(lab) == p]
            if hits:
                break
        else:
            known = ", ".join(repr(x) for x in labels)
            raise PlannerError(f"The prompt names the {part}, but no handle is labelled as one "
                               f"(handles: {known}).",
                               f"Add a handle labelled e.g. 'left {part}' or '{part}', or rephrase the prompt.")
        if side is None:
            return hits
        chosen = [i for i in hits if _label_side(labels[i]) == side]
        if chosen:
            return chosen
        unsided = [i for i in hits if _label_side(labels[i]) is None]
        if len(unsided) >= 2:      # the side from the position: the character's left is +x
            xs = req.positions[unsided, 0]
            return [unsided[int(np.argmax(xs) if side == "left" else np.argmin(xs))]]
        if len(unsided) == 1:
            return unsided
        raise PlannerError(f"The prompt names the {side} {part}, but no handle is labelled so "
                           f"(handles: {', '.join(repr(x) for x in labels)}).",
                           f"Label a handle '{side} {part}', or rephrase the prompt.")

    def plan(self, req: PlanRequest, progress=None, cancel=None) -> Plan:
        """Plan the motion for ``req`` (see the module docstring).

        Returns
        -------
        Plan
        """
        t0 = _time.perf_counter()
        if not req.labels:
            raise PlannerError("There are no labelled handles to animate.", "Label some handles first.")
        clauses = parse_prompt(req.prompt)
        H = req.size * self.amplitude
        n_keys = 2 * self.cycles + 1
        times = np.linspace(0.0, req.duration, n_keys)
        rest = np.asarray(req.positions, dtype=np.float64)
        offsets = np.zeros((n_keys, len(req.labels), 3))
        arm_offsets = np.zeros_like(offsets)     # the arms' own motions, turned about the shoulders below
        phase = np.array([0.0 if k % 2 == 0 else 1.0 for k in range(n_keys)])   # rest, act, rest, act ...
        swing = np.array([0.0] + [(-1.0) ** k for k in range(n_keys - 1)])     # 0, +1, -1, +1 ...
        notes = []
        moved = set()
        for ci, c in enumerate(clauses):
            _check_cancel(cancel)
            targets = self._targets(req, c.part, c.side, c.verb)
            if not targets:
                continue
            moved.update(targets)
            before = offsets.copy()
            names = [req.labels[i] for i in targets]
            notes.append(f"{c.verb} {', '.join(names)}")
            P = rest[targets]
            mid = P.mean(axis=0)
            if c.verb == "clap":
                if len(targets) < 2:
                    raise PlannerError(f"Clapping needs two hands, but only {names} matched.",
                                       "Label both hands ('left hand', 'right hand').")
                # the hands meet in front of the body (clear of its front), a small gap between them,
                # each at its arm's length from its shoulder: meeting closer than that (at the
                # hands' midpoint) squeezes the arms, and ARAP pushes the squeeze into the torso
                side = P - mid
                side /= np.maximum(np.linalg.norm(side, axis=1, keepdims=True), ZERO_NORM)
                meet = mid + 0.02 * H * side
                shoulder = np.array([shoulder_of(req, p) for p in P])
                arm = np.linalg.norm(P - shoulder, axis=1)
                across = np.abs(meet[:, 0] - shoulder[:, 0])
                forward = np.sqrt(np.maximum(arm ** 2 - across ** 2, 0.0))
                front = req.center[2] + 0.5 * req.extent[2] + 0.1 * H
                meet[:, 2] = np.maximum(shoulder[:, 2] + forward, front)
                offsets[:, targets] += phase[:, None, None] * (meet - P)[None]
            elif c.verb == "wave":
                up = np.array([0, 0.3 * H, 0])
                side = np.array([0.08 * H, 0, 0])
                for i in targets:
                    offsets[1:, i] += up + swing[1:, None] * side
            elif c.verb in ("raise", "lower"):
                amount = (0.3 if c.verb == "raise" else -0.15) * H
                if c.part in ("leg", "foot"):
                    amount *= 0.6
                ramp = np.minimum(times / (times[-1] * 0.5), 1.0)
                offsets[:, targets] += ramp[:, None, None] * np.array([0, amount, 0])
            elif c.verb == "kick":
                kick = np.array([0, 0.12 * H, 0.3 * H])
                offsets[:, targets] += phase[:, None, None] * kick
            elif c.verb == "jump":
                offsets[:, targets] += phase[:, None, None] * np.array([0, 0.2 * H, 0])
            elif c.verb == "walk":
                legs = targets
                xs = rest[legs, 0]
                sign = np.where(xs >= np.median(xs), 1.0, -1.0) if len(legs) > 1 else np.ones(1)
                for s_, i in zip(sign, legs):
                    offsets[:, i] += swing[:, None] * s_ * np.array([0, 0.03 * H, 0.15 * H]) * [0, 1, 1]
                    offsets[:, i, 1] = np.abs(offsets[:, i, 1])
                # arms swing against the legs, when labelled
                for j, lab in enumerate(req.labels):
                    if _label_part(lab) in ("hand", "arm") and j not in moved:
                        s_ = 1.0 if rest[j, 0] >= req.center[0] else -1.0
                        offsets[:, j, 2] += -swing * s_ * 0.08 * H
                        moved.add(j)
            elif c.verb == "nod":
                offsets[:, targets] += phase[:, None, None] * np.array([0, -0.05 * H, 0.06 * H])
            elif c.verb == "turn":
                ang = np.deg2rad(40.0) * (-1.0 if c.side == "right" else 1.0)
                ramp = np.minimum(times / (times[-1] * 0.5), 1.0)
                if len(targets) == 1:      # one point cannot turn about itself: it leans that way
                    lean = np.array([0.08 * H * np.sign(ang), 0.0, 0.03 * H])
                    offsets[:, targets] += ramp[:, None, None] * lean
                    continue
                pivot = req.center
                for k in range(n_keys):
                    a = ang * ramp[k]
                    R = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
                    offsets[k, targets] += (P - pivot) @ R.T + pivot - P
            elif c.verb == "move":
                d = c.direction
                if d is None:
                    d = (0, 0, 1)
                amount = 0.2 * H
                if isinstance(d, str):          # in / out: towards or away from the targets' midpoint
                    vec = P - (mid if len(targets) > 1 else req.center)
                    vec = vec / np.maximum(np.linalg.norm(vec, axis=1, keepdims=True), ZERO_NORM)
                    vec = vec * (amount if d == "out" else -amount)
                else:
                    vec = np.broadcast_to(np.asarray(d, float) * amount, P.shape)
                ramp = np.minimum(times / (times[-1] * 0.5), 1.0)
                offsets[:, targets] += ramp[:, None, None] * vec[None]
            if c.verb not in ("jump", "turn"):     # an arm's own motion turns about its shoulder
                arms_here = [i for i in range(len(req.labels)) if _label_part(req.labels[i]) in ("hand", "arm")]
                arm_offsets[:, arms_here] += offsets[:, arms_here] - before[:, arms_here]
                offsets[:, arms_here] = before[:, arms_here]
            if progress is not None:
                progress((ci + 1) / len(clauses), f"planned: {c.text}")
        if not moved:
            raise PlannerError(f"Nothing in {req.prompt!r} moves a labelled handle.",
                               "Name a labelled body part in the prompt.")
        still = [lab for i, lab in enumerate(req.labels) if i not in moved]
        if still:
            notes.append(f"held still: {', '.join(still)}")
        arms = [i for i in range(len(req.labels)) if np.abs(arm_offsets[:, i]).max(initial=0.0) > 0]
        if arms:
            times, offsets = _arm_arcs(req, times, offsets, arm_offsets, arms)
        positions = {lab: rest[i] + offsets[:, i] for i, lab in enumerate(req.labels)}
        return Plan(times, positions, self.name, notes, _time.perf_counter() - t0)


# -- the LLM planner ---------------------------------------------------------------
_SYSTEM = (
    "You animate a 3D mesh through labelled control points. You are given the control points' labels "
    "and 3D rest coordinates, the model's size and a user prompt. Answer with JSON only, no prose: "
    '{"keys": [{"time": <seconds>, "positions": {"<label>": [x, y, z], ...}}, ...], "notes": "<short>"}. '
    "Give absolute positions in the same frame and units, for every label, at 3 to 12 key times starting at 0 "
    "with the rest pose. Keep motions plausible: a hand moves at most about half the model's height. "
    "Control points not involved stay at their rest coordinates."
)


def _extract_json(text: str):
    """The first JSON object in a model's answer (bare, or inside a ```json fence)."""
    if not isinstance(text, str) or not text.strip():
        raise PlannerError("The LLM answered with nothing.", "Try again, or use the offline planner.")
    if len(text) > MAX_ANSWER_CHARS:
        raise PlannerError(f"The LLM's answer is {len(text):,} characters long, more than a plan ever needs "
                           f"({MAX_ANSWER_CHARS:,}).", "Try again, or use the offline planner.")
    fence = re.search(r"```(?:json)?\s*(\{.*?\})\s*```", text, re.S)
    candidates = [fence.group(1)] if fence else []
    start = text.find("{")
    if start >= 0:
        candidates.append(text[start:text.rfind("}") + 1])
    for cand in candidates:
        try:
            return json.loads(cand, parse_constant=_no_constants)   # NaN, Infinity: refused
        except (ValueError, RecursionError):
            continue
    raise PlannerError("The LLM's answer is not JSON.", "Try again, or use the offline planner.")


def read_plan_answer(answer, req: PlanRequest, source: str) -> Plan:
    """Validate a planner's JSON answer against :data:`PLAN_SCHEMA` and the request; read it as data.

    Raises
    ------
    PlannerError
        Schema violations, unknown labels, repeated times, non-finite or far-away coordinates.
    """
    import jsonschema
    # the sizes first, so that validation never walks a huge answer
    limit = PLAN_SCHEMA["properties"]["keys"]["maxItems"]
    keys = answer.get("keys") if isinstance(answer, dict) else None
    if isinstance(keys, list) and len(keys) > limit:
        raise PlannerError(f"The LLM's plan has {len(keys):,} keys; at most {limit} are read.",
                           "Try again, or use the offline planner.")
    if isinstance(keys, list) and any(isinstance(k, dict) and isinstance(k.get("positions"), dict)
                                      and len(k["positions"]) > len(req.labels) + 64 for k in keys):
        raise PlannerError(f"The LLM's plan moves more handles than the model's {len(req.labels)}.",
                           "Try again, or use the offline planner.")
    try:
        jsonschema.validate(answer, PLAN_SCHEMA)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path) or "the answer"
        raise PlannerError(f"The LLM's plan does not fit the expected form at {where}: {exc.message[:160]}.",
                           "Try again, or use the offline planner.") from None
    keys = sorted(answer["keys"], key=lambda k: float(k["time"]))
    times = np.array([float(k["time"]) for k in keys])
    if not np.isfinite(times).all():
        raise PlannerError("The LLM's plan has a key time that is not a finite number.",
                           "Try again, or use the offline planner.")
    if np.any(np.diff(times) <= 0):
        raise PlannerError("The LLM's plan has two keys at the same time.", "Try again, or use the offline planner.")
    unknown = sorted({lab for k in keys for lab in k["positions"]} - set(req.labels))
    if unknown:
        raise PlannerError(f"The LLM's plan moves handles that do not exist: {unknown[:5]}.",
                           "Try again, or use the offline planner.")
    rest = {lab: np.asarray(p, float) for lab, p in zip(req.labels, req.positions)}
    positions = {}
    for lab in req.labels:
        rows, last = [], rest[lab]
        for k in keys:
            p = k["positions"].get(lab)
            if p is not None:
                p = np.asarray(p, dtype=np.float64)
                if not np.isfinite(p).all() or np.linalg.norm(p - rest[lab]) > 3.0 * req.size:
                    raise PlannerError(f"The LLM put {lab!r} implausibly far away ({list(np.round(p, 3))}).",
                                       "Try again, or use the offline planner.")
                last = p
            rows.append(last)          # a label missing at a key keeps its previous position
        positions[lab] = np.array(rows)
    notes = [str(answer.get("notes", ""))[:500]] if answer.get("notes") else []
    return Plan(times, positions, source, notes)


class LLMPlanner:
    """Plans from an OpenAI-compatible chat-completions server (ANIMA used GPT-4.1).

    Parameters
    ----------
    base_url : str, optional
        Default ``$OPENAI_BASE_URL`` (the openai client's own default when unset).
    model : str, optional
        Default ``$CREATOR_NB_LLM_MODEL``, else ``'gpt-4.1'``.
    api_key : str, optional
        Default ``$OPENAI_API_KEY``; a local server without keys gets a placeholder.
    timeout : float
        Seconds the whole call may take, every attempt and the validation included.
    retries : int
        Further attempts after a failed request or an invalid answer, while time is left.
    temperature : float
    """

    def __init__(self, base_url=None, model=None, api_key=None, timeout: float = 90.0, retries: int = 1,
                 temperature: float = 0.2):
        self.base_url = base_url or os.environ.get("OPENAI_BASE_URL") or None
        self.model = model or os.environ.get("CREATOR_NB_LLM_MODEL") or "gpt-4.1"
        self.api_key = api_key or os.environ.get("OPENAI_API_KEY") or None
        self.timeout = float(timeout)
        self.retries = int(retries)
        self.temperature = float(temperature)
        self.name = f"llm:{self.model}"

    def _configured(self):
        if self.api_key is None and self.base_url is None:
            raise PlannerError("No LLM server is configured.",
                               "Set OPENAI_BASE_URL (and OPENAI_API_KEY) or pass base_url=, or use the offline planner.")

    def _client(self):
        self._configured()
        try:
            import openai
        except ImportError:
            raise PlannerError("The LLM planner needs the openai package.",
                               "pip install openai, or use the offline planner.") from None
        return openai, openai.OpenAI(base_url=self.base_url, api_key=self.api_key or "not-needed",
                                     timeout=self.timeout, max_retries=0)

    def messages(self, req: PlanRequest) -> list:
        """The chat messages sent (ANIMA's structured prompt, as JSON)."""
        return [{"role": "system", "content": _SYSTEM},
                {"role": "user", "content": json.dumps(req.to_json())}]

    def _ask(self, openai, client, req, timeout=None):
        """One request; returns the answer's text. Runs in a worker thread."""
        try:
            resp = client.chat.completions.create(model=self.model, messages=self.messages(req),
                                                  temperature=self.temperature,
                                                  timeout=self.timeout if timeout is None else timeout)
        except openai.APITimeoutError:
            raise PlannerError(f"The LLM server did not answer within {self.timeout:g} s.",
                               "Try again later, raise the timeout, or use the offline planner.") from None
        except openai.APIConnectionError:
            raise PlannerError(f"The LLM server at {self.base_url or 'the default address'} cannot be reached.",
                               "Check the address and that the server runs, or use the offline planner.") from None
        except openai.APIStatusError as exc:
            raise PlannerError(f"The LLM server refused the request (HTTP {exc.status_code}).",
                               "Check the model name and the API key, or use the offline planner.") from None
        except openai.OpenAIError as exc:
            raise PlannerError(f"The LLM request failed ({type(exc).__name__}).",
                               "Try again, or use the offline planner.") from None
        try:
            return resp.choices[0].message.content
        except (AttributeError, IndexError, TypeError):
            raise PlannerError("The LLM server's reply has no message.", "Try again, or use the offline planner.") from None

    def plan(self, req: PlanRequest, progress=None, cancel=None) -> Plan:
        """Ask the server, validate the answer, return the plan.

        Raises
        ------
        PlannerError
            Not configured, unreachable, too slow, refused, or a garbage answer (after the retries).
        PlannerCancelled
            ``cancel`` was set while waiting.
        """
        self._configured()
        t0 = _time.perf_counter()
        deadline = t0 + self.timeout
        last_error = None
        for attempt in range(self.retries + 1):
            _check_cancel(cancel)
            left = deadline - _time.perf_counter()
            if left <= 0.05:
                break
            if progress is not None:
                progress(attempt / (self.retries + 1),
                         f"asking {self.model}" + (f" (attempt {attempt + 1})" if attempt else ""))
            box = {}

            def work(box=box, left=left):
                # the worker owns its client (importing openai, asking, closing): a cancel never
                # waits for any of it, and its late answer lands in a box nobody reads
                client = None
                try:
                    openai, client = self._client()
                    box["text"] = self._ask(openai, client, req, timeout=left)
                except PlannerError as exc:
                    box["error"] = exc
                finally:
                    if client is not None:
                        client.close()

            worker = threading.Thread(target=work, daemon=True, name="creator-nb-llm")
            worker.start()
            while worker.is_alive():
                worker.join(0.05)
                _check_cancel(cancel)      # at once: the worker's late answer is dropped
                if _time.perf_counter() > deadline + 1.0:
                    break                  # its own timeout did not fire: stop waiting
            try:
                if "error" in box:
                    raise box["error"]
                if "text" not in box:
                    raise PlannerError(f"The LLM server did not answer within {self.timeout:g} s.",
                                       "Try again later, raise the timeout, or use the offline planner.")
                plan = read_plan_answer(_extract_json(box["text"]), req, self.name)
            except PlannerError as exc:
                last_error = exc
                continue
            plan.seconds = _time.perf_counter() - t0
            if progress is not None:
                progress(1.0, "plan received")
            return plan
        raise last_error or PlannerError(f"The LLM server did not answer within {self.timeout:g} s.",
                                         "Try again later, raise the timeout, or use the offline planner.")


def _planner(planner):
    if planner is None or planner == "offline":
        return OfflinePlanner()
    if planner == "llm":
        return LLMPlanner()
    if hasattr(planner, "plan"):
        return planner
    raise PlannerError(f"Unknown planner {planner!r}.", "Use 'offline', 'llm' or a planner object.")


def plan_animation(model, prompt: str, planner="offline", *, fallback: bool = False, duration: float = 2.0,
                   progress=None, cancel=None) -> Plan:
    """Turn a prompt into a plan for ``model``'s labelled handles.

    Parameters
    ----------
    model : Model
        With labelled ``model.handles``.
    prompt : str
        E.g. "make the model's hands clap while having his left leg move forward and right leg move backwards".
    planner : 'offline', 'llm', or an object with ``plan(request, progress=, cancel=)``
    fallback : bool
        When the planner fails (not a cancel), plan offline instead and say why in ``plan.notes``.
    duration : float
        Suggested animation length, seconds.
    progress : callable, optional
        ``progress(fraction, message)``.
    cancel : threading.Event or callable, optional

    Returns
    -------
    Plan
    """
    if not isinstance(prompt, str) or not prompt.strip():
        raise PlannerError("The prompt is empty.", "Describe the motion, e.g. 'wave the right hand'.")
    req = PlanRequest.from_model(model, prompt, duration)
    chosen = _planner(planner)
    try:
        return chosen.plan(req, progress=progress, cancel=cancel)
    except PlannerCancelled:
        raise
    except PlannerError as exc:
        if not fallback or isinstance(chosen, OfflinePlanner):
            raise
        plan = OfflinePlanner().plan(req, progress=progress, cancel=cancel)
        plan.notes.insert(0, f"{getattr(chosen, 'name', 'planner')} failed ({exc.message}); used the offline planner")
        return plan


def animate(model, prompt: str, planner="offline", **kwargs) -> Plan:
    """Plan from a prompt and store the plan as the handles' keyframes (the mesh is not changed).

    Keyword arguments go to :func:`plan_animation`. Returns the plan.
    """
    plan = plan_animation(model, prompt, planner, **kwargs)
    plan.apply(model.handles)
    return plan
