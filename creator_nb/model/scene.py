"""The scene model: the one observable source of truth.

Widgets observe a :class:`Scene` and set its traits; pipeline steps read it and
write results back. Nothing else holds drawing or model state, so two widgets
on one scene stay in step, and saving the scene saves everything.

Vocabulary (see ``design.md``): ``V (n, 3) float64``, ``F (m, 3) int64``,
``UV (n, 2) float64``, ``W (n, k)`` skinning weights.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import traitlets
from traitlets import Bool, Dict, Float, Instance, Int, List, Unicode

from creator_nb.constants import FPS, MAX_FPS, MIN_FPS
from creator_nb.errors import InvalidModelError, InvalidStrokeError, RigError
from creator_nb.model.skeleton import Pose, Skeleton
from creator_nb.model.stored import Stored, register_value
from creator_nb.model.traits import Array

__all__ = ["Stroke", "Model", "Scene", "TOOLS", "SIDES", "BODY_PART", "MAX_PARTS"]

#: Stroke tools. ``pen`` draws an outline (and colour); ``fill`` colours the
#: enclosed area under its single point, like a paint bucket.
TOOLS = ("pen", "fill")

#: Where a part drawn over the body goes in depth (Dvorožňák et al., "Monster Mash: a
#: single-view approach to casual 3D modeling and animation": the drawn depth order).
SIDES = ("front", "back")

#: The part number of the body: strokes of part 0 make one outline, as CREATOR's union does.
BODY_PART = 0

#: Most parts a drawing may have.
MAX_PARTS = 64

_COLOR = re.compile(r"^#[0-9a-fA-F]{6}$")


def _check_color(color: str) -> str:
    if not isinstance(color, str) or not _COLOR.match(color):
        raise InvalidStrokeError(
            f"colour {color!r} is not a '#rrggbb' colour.",
            "Use a hex colour such as '#1f77b4'.")
    return color.lower()


@dataclass(frozen=True, eq=False)
class Stroke:
    """One stroke of the drawing, immutable.

    Parameters
    ----------
    points : (k, 2) array_like of float
        Canvas pixel coordinates (x right, y down), in drawing order.
    color : str
        ``'#rrggbb'``.
    width : float
        Pen width in canvas pixels.
    tool : {'pen', 'fill'}
        A pen stroke adds outline; a fill is one point that paints the region
        around it.
    part : int
        The part the stroke belongs to: 0 (:data:`BODY_PART`) is the body; the
        strokes of part ``p > 0`` make their own outline, inflated apart and
        joined to the body in front of it or behind it (``side``), as in
        Dvorožňák et al.'s Monster Mash. An arm drawn over the body as a part
        keeps its own surface, so its bones do not move the belly.
    side : {'front', 'back'}
        For a part, whether it lies in front of the body or behind it.
    """

    points: np.ndarray
    color: str = "#222222"
    width: float = 4.0
    tool: str = "pen"
    part: int = BODY_PART
    side: str = "front"

    def __post_init__(self):
        try:
            pts = np.array(self.points, dtype=float)
        except (TypeError, ValueError):
            raise InvalidStrokeError(f"a stroke's points must be (x, y) numbers, not {type(self.points).__name__} "
                                     f"{self.points!r:.40}.", "Pass a list of (x, y) pairs in canvas pixels.") from None
        if pts.ndim == 1 and pts.size == 2:
            pts = pts.reshape(1, 2)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise InvalidStrokeError(
                f"a stroke's points must be a (k, 2) array of x, y; got shape {pts.shape}.",
                "Pass a list of (x, y) pairs in canvas pixels.")
        pts.flags.writeable = False
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "color", _check_color(self.color))
        if self.tool not in TOOLS:
            raise InvalidStrokeError(f"unknown stroke tool {self.tool!r}.", f"Use one of {TOOLS}.")
        w = float(self.width) if isinstance(self.width, (int, float, np.number)) else float("nan")
        if not np.isfinite(w) or w <= 0:
            raise InvalidStrokeError(f"stroke width {self.width!r} must be a positive number.")
        object.__setattr__(self, "width", w)
        part = self.part
        if isinstance(part, (bool, np.bool_)) or not isinstance(part, (int, np.integer)) \
                or not 0 <= int(part) < MAX_PARTS:
            raise InvalidStrokeError(f"stroke part {part!r} must be a whole number from 0 to {MAX_PARTS - 1}.",
                                     "Use 0 for the body, 1, 2, ... for parts drawn over it.")
        object.__setattr__(self, "part", int(part))
        if self.side not in SIDES:
            raise InvalidStrokeError(f"unknown part side {self.side!r}.", f"Use one of {SIDES}.")

    def __eq__(self, other):
        return (isinstance(other, Stroke) and self.color == other.color
                and self.width == other.width and self.tool == other.tool
                and self.part == other.part and self.side == other.side
                and self.points.shape == other.points.shape
                and np.array_equal(self.points, other.points, equal_nan=True))

    __hash__ = object.__hash__

    def to_dict(self) -> dict:
        """JSON-ready description (points are stored separately, losslessly)."""
        return {"color": self.color, "width": self.width, "tool": self.tool, "part": self.part, "side": self.side}


register_value("stroke", Stroke,
               lambda s: {"points": s.points, **s.to_dict()},
               lambda d: Stroke(d["points"], color=d["color"], width=d["width"], tool=d["tool"],
                                part=int(d.get("part", BODY_PART)), side=d.get("side", "front")))


class Model(Stored):
    """A textured triangle mesh in world units (x right, y up, z towards the viewer).

    ``V``, ``F``, ``UV`` and ``W`` are checked against each other when they are
    assigned: a rejected assignment raises :class:`~creator_nb.errors.InvalidModelError`
    and leaves the model as it was. To change the vertex count, assign the
    arrays together with :meth:`set_geometry` (or inside
    ``hold_trait_notifications()``, which validates them at the end).
    """

    name = Unicode("model", help="Display name of the model.").tag(stored=True)
    V = Array(dtype=np.float64, shape=(None, 3), help="Vertex positions, (n, 3) float64, world units.").tag(stored=True)
    F = Array(dtype=np.int64, shape=(None, 3), help="Triangles, (m, 3) int64 indices into V, counter-clockwise seen from outside.").tag(stored=True)
    UV = Array(dtype=np.float64, shape=(None, 2), help="Texture coordinates, (n, 2) float64, OpenGL convention (v = 0 at the image bottom).").tag(stored=True)
    texture = Array(dtype=np.uint8, shape=(None, None, 4), help="Texture image, (h, w, 4) uint8 RGBA, top row first.").tag(stored="png")
    W = Array(dtype=np.float64, shape=(None, None), help="Skinning weights, (n, k) float64 rows summing to one (filled by rigging).").tag(stored=True)
    meta = Dict(help="Provenance and frame: px_per_unit, origin_px, the options used, step timings.").tag(stored=True)
    handles = Instance("creator_nb.model.handles.Handles", allow_none=True,
                       help="Labelled control points and their keyframes (ANIMA), or None.").tag(stored=True)
    skeleton = Instance(Skeleton, allow_none=True, help="The rig in the rest pose (set by rigging), or None.").tag(stored=True)
    pose = Instance(Pose, allow_none=True, help="The skeleton's current pose (local joint rotations, root translation).").tag(stored=True)
    rig_draft = Instance("creator_nb.model.rig_draft.RigDraft", allow_none=True,
                         help="The Rig step's input so far: placed template joints, spheres and linked chains, or None.").tag(stored=True)
    parts = Array(dtype=np.int64, shape=(None,), help="The drawn part of each vertex, (n,) int64 (0: the body; "
                                                       "parts drawn over it, Monster Mash's layers, 1, 2, ...), "
                                                       "or None for one surface. Rigging keeps a bone's weight "
                                                       "on the parts its chain belongs to.").tag(stored=True)
    part_sides = Dict(help="Part number (as text) -> 'front' or 'back': where each part drawn over the body "
                           "lies in depth.").tag(stored=True)

    @traitlets.validate("V", "F", "UV", "W", "parts")
    def _valid_geometry(self, proposal):
        value = proposal["value"]
        arrays = {k: getattr(self, k) for k in ("V", "F", "UV", "W", "parts")}
        arrays[proposal["trait"].name] = value
        problem = _geometry_problem(**arrays)
        if problem:
            raise InvalidModelError(problem, "Assign V, F, UV and W together with Model.set_geometry.")
        return value

    def set_geometry(self, V, F, UV=None, W=None, parts=None) -> None:
        """Replace the mesh at once (validated together; on error nothing changes).

        Parameters
        ----------
        V : (n, 3) array_like of float
        F : (m, 3) array_like of int
        UV : (n, 2) array_like of float, optional
        W : (n, k) array_like of float, optional
            Dropped (set to None) when not given and the vertex count changes.
        parts : (n,) array_like of int, optional
            The drawn part of each vertex; kept when not given and the vertex
            count stays, dropped when it changes.
        """
        if W is None and self.W is not None and len(self.W) != len(np.asarray(V)):
            W = None
        elif W is None:
            W = self.W
        if parts is None and self.parts is not None and len(self.parts) == len(np.asarray(V)):
            parts = self.parts
        with self.hold_trait_notifications():
            self.V, self.F, self.UV, self.W, self.parts = V, F, UV, W, parts

    @property
    def n_vertices(self) -> int:
        return 0 if self.V is None else len(self.V)

    @property
    def n_faces(self) -> int:
        return 0 if self.F is None else len(self.F)

    def to_trimesh(self):
        """The mesh as a :class:`trimesh.Trimesh` (no processing, same vertex order)."""
        import trimesh
        return trimesh.Trimesh(vertices=np.array(self.V), faces=np.array(self.F), process=False)

    # -- rig: pose, skinning, pose undo -----------------------------------------
    @traitlets.validate("pose")
    def _valid_pose(self, proposal):
        pose = proposal["value"]
        if pose is not None and self.skeleton is not None and pose.k != self.skeleton.k:
            raise RigError(
                f"The pose has {pose.k} rotations but the skeleton has {self.skeleton.k} joints.",
                "Make the pose with Pose.identity(model.skeleton).")
        return pose

    @property
    def is_rigged(self) -> bool:
        """True when the model has a skeleton and one weight column per joint."""
        return (self.skeleton is not None and self.skeleton.k > 0 and self.W is not None
                and self.W.shape == (self.n_vertices, self.skeleton.k))

    def posed_vertices(self, method: str = "lbs") -> np.ndarray:
        """The vertices deformed by the current pose.

        Parameters
        ----------
        method : {'lbs', 'dqs'}
            Linear blend skinning or dual-quaternion skinning (Kavan et al.).

        Returns
        -------
        U : (n, 3) float64
            ``V`` itself (a copy) when the model is not rigged or is at rest.
        """
        from creator_nb.algorithms.rig.skinning import dqs, forward_kinematics, lbs
        if method not in ("lbs", "dqs"):
            raise ValueError(f"method must be 'lbs' or 'dqs', not {method!r}")
        if not self.is_rigged or self.pose is None or self.pose.rotations is None:
            return np.array(self.V)
        R, t = forward_kinematics(self.skeleton.J, self.skeleton.P, self.pose.rotations,
                                  self.pose.root_translation)
        return (lbs if method == "lbs" else dqs)(self.V, self.W, R, t)

    def _pose_history(self):
        if not hasattr(self, "_pose_undo"):
            self._pose_undo, self._pose_redo = [], []
        return self._pose_undo, self._pose_redo

    def set_pose(self, pose, undoable: bool = True) -> None:
        """Assign a pose; undoable by :meth:`undo_pose` unless ``undoable`` is False.

        A drag assigns poses with ``undoable=False`` while the mouse moves and
        records the pose it started from once (:meth:`record_pose`).
        """
        before = self.pose
        self.pose = pose
        if undoable:
            self.record_pose(before)

    def record_pose(self, before) -> None:
        """Put ``before`` (a pose the model had) on the pose undo stack."""
        undo, redo = self._pose_history()
        undo.append(None if before is None else before.copy())
        redo.clear()

    @property
    def can_undo_pose(self) -> bool:
        return bool(self._pose_history()[0])

    @property
    def can_redo_pose(self) -> bool:
        return bool(self._pose_history()[1])

    def undo_pose(self) -> bool:
        """Go back to the pose before the last pose change. False when there is none."""
        undo, redo = self._pose_history()
        if not undo:
            return False
        redo.append(None if self.pose is None else self.pose.copy())
        self.pose = undo.pop()
        return True

    def redo_pose(self) -> bool:
        """Redo the last undone pose change. False when there is none."""
        undo, redo = self._pose_history()
        if not redo:
            return False
        undo.append(None if self.pose is None else self.pose.copy())
        self.pose = redo.pop()
        return True

    def __repr__(self):
        return f"<Model {self.name!r}: {self.n_vertices} vertices, {self.n_faces} triangles>"


def _geometry_problem(V, F, UV, W, parts=None) -> str:
    """What is inconsistent between a model's arrays, or '' when they fit together."""
    if V is None:
        return "" if F is None or not F.size else "F has triangles but there is no V"
    n = len(V)
    if F is not None and F.size and (F.min() < 0 or F.max() >= n):
        bad = int(F.max()) if F.max() >= n else int(F.min())
        return f"F indexes vertex {bad} but V has only {n} vertices"
    if UV is not None and UV.size and len(UV) != n:
        return f"UV has {len(UV)} rows but V has {n}"
    if W is not None and W.size and len(W) != n:
        return f"W has {len(W)} rows but V has {n}"
    if parts is not None and parts.size and len(parts) != n:
        return f"parts has {len(parts)} entries but V has {n}"
    if parts is not None and parts.size and (parts.min() < 0 or parts.max() >= MAX_PARTS):
        return f"parts holds part {int(parts.min() if parts.min() < 0 else parts.max())}, not 0 to {MAX_PARTS - 1}"
    return ""


class Scene(Stored):
    """Everything a creator_nb session holds: the drawing, the models, the selection.

    Strokes change only through :meth:`add_stroke`, :meth:`set_strokes`,
    :meth:`undo`, :meth:`redo` and :meth:`clear_strokes`, each of which
    assigns a new list (so observers fire) and records undo history.
    """

    canvas_width = Int(600, help="Width of the drawing surface in pixels.").tag(stored=True)
    canvas_height = Int(450, help="Height of the drawing surface in pixels.").tag(stored=True)
    strokes = List(Instance(Stroke), help="The drawing: pen strokes and fills, in order.").tag(stored=True)
    models = List(Instance(Model), help="3D models made from the drawing or loaded.").tag(stored=True)
    selection = Int(-1, help="Index into models of the selected model, -1 for none.").tag(stored=True)
    tool = Unicode("pen", help="Current drawing tool: 'pen', 'fill' or 'eraser' (the eraser removes strokes it touches).").tag(stored=True)
    pen_color = Unicode("#222222", help="Current pen colour, '#rrggbb'.").tag(stored=True)
    pen_width = Float(4.0, help="Current pen width in canvas pixels.").tag(stored=True)
    part = Int(BODY_PART, help="The part new strokes belong to: 0 the body, 1, 2, ... parts drawn over it "
                               "(Monster Mash's layers; see Stroke.part).").tag(stored=True)
    part_side = Unicode("front", help="Where the current part lies: 'front' (in front of the body) or "
                                      "'back' (behind it).").tag(stored=True)
    # Room for later capabilities (animation, AR); empty until they are used.
    clips = List(traitlets.Union([Instance("creator_nb.model.clip.Clip"), Dict()]),
                 help="Animation clips (creator_nb.model.clip.Clip; plain dicts from older files).").tag(stored=True)
    clip_index = Int(0, help="Which clip plays: an index among the Clip objects of clips (the timeline's "
                             "clip menu); every view shows that clip at current_time.").tag(stored=True)
    current_time = Float(0.0, help="Current animation time in seconds; every view follows it "
                                   "(frame = round(current_time * fps)).").tag(stored=True)
    fps = Float(FPS, help="Animation frame rate in frames per second (CREATOR uses 24).").tag(stored=True)
    playing = Bool(False, help="True while the animation plays (every timeline and view shows it; "
                               "not stored: a scene opens paused).")
    play_start = traitlets.Tuple(Float(), Float(), default_value=(0.0, 0.0),
                                 help="(time.monotonic() s, current_time s) when playing began.")
    ar = Instance("creator_nb.model.placement.ARScene", allow_none=True,
                  help="A photo with its plane and the models placed on it (CREATOR's AR plane, MagicToon's copies), or None.").tag(stored=True)
    busy = Bool(False, help="True while a long step (make 3D) runs.")
    drawing = Instance(object, allow_none=True,
                       help="The photographed drawing behind the current models (a "
                            "creator_nb.pipelines.photo.drawing.DrawingResult: regions, masks, maps), for merging; "
                            "stored in scene files.").tag(stored=True)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._undo: list[list[Stroke]] = []
        self._redo: list[list[Stroke]] = []

    # -- validation -----------------------------------------------------
    @traitlets.validate("pen_color")
    def _valid_color(self, proposal):
        return _check_color(proposal["value"])

    @traitlets.validate("part")
    def _valid_part(self, proposal):
        value = proposal["value"]
        if not 0 <= value < MAX_PARTS:
            raise traitlets.TraitError(f"part must be from 0 to {MAX_PARTS - 1}, got {value!r}")
        return value

    @traitlets.validate("part_side")
    def _valid_part_side(self, proposal):
        if proposal["value"] not in SIDES:
            raise traitlets.TraitError(f"part_side must be one of {SIDES}, got {proposal['value']!r}")
        return proposal["value"]

    def new_part(self, side: str = "front") -> int:
        """Start a new part (Monster Mash's layer): later strokes belong to it. Returns its number.

        Parameters
        ----------
        side : {'front', 'back'}
            In front of the body or behind it.
        """
        if side not in SIDES:
            raise InvalidStrokeError(f"unknown part side {side!r}.", f"Use one of {SIDES}.")
        used = {s.part for s in self.strokes}
        if self.part != BODY_PART and self.part not in used:   # a new part with nothing drawn yet: re-side it
            number = self.part
        else:
            number = max(used | {self.part}) + 1
        if number >= MAX_PARTS:
            raise InvalidStrokeError(f"The drawing already has {MAX_PARTS - 1} parts.",
                                     "Draw more strokes into an existing part.")
        with self.hold_trait_notifications():
            self.part = number
            self.part_side = side
        return self.part

    def body_part(self) -> None:
        """Draw on the body again (part 0)."""
        with self.hold_trait_notifications():
            self.part = BODY_PART
            self.part_side = "front"

    @traitlets.validate("tool")
    def _valid_tool(self, proposal):
        if proposal["value"] not in ("pen", "fill", "eraser"):
            raise traitlets.TraitError("tool must be 'pen', 'fill' or 'eraser'")
        return proposal["value"]

    @traitlets.validate("fps")
    def _valid_fps(self, proposal):
        value = float(proposal["value"])
        if not np.isfinite(value) or not MIN_FPS <= value <= MAX_FPS:
            raise traitlets.TraitError(f"fps must be between {MIN_FPS} and {MAX_FPS}, got {proposal['value']!r}")
        return value

    @traitlets.validate("current_time")
    def _valid_time(self, proposal):
        value = float(proposal["value"])
        if not np.isfinite(value) or value < 0:
            raise traitlets.TraitError(f"current_time must be a finite time >= 0 s, got {proposal['value']!r}")
        return value

    @traitlets.validate("clips")
    def _valid_clips(self, proposal):
        # clips joining the scene are bound to their model by id (creator_nb.model.binding);
        # while a file opens, the models may not be there yet: they are bound by _bind_waiting
        if not getattr(self, "_opening", False):
            from creator_nb.model.binding import bind_added
            before = {id(c) for c in self.clips}
            bind_added([c for c in proposal["value"] if id(c) not in before], self.models)
        return proposal["value"]

    @traitlets.observe("models")
    def _bind_waiting(self, change=None):
        from creator_nb.model.binding import bind_waiting
        bind_waiting(self.clips, self.models)

    def add_clip(self, clip, model=None):
        """Add an animation clip bound to ``model`` (default: the one model it fits); return it.

        Raises
        ------
        ClipTargetError
            ``model`` lacks the clip's joints, or no model or several fit; the
            scene and the clip stay as they were.
        """
        from creator_nb.model.binding import bind_clip
        if not any(c is clip for c in self.clips):
            bind_clip(clip, self.models, model)
            self.clips = list(self.clips) + [clip]
        return clip

    def remove_clips(self, clips) -> list:
        """Take ``clips`` out of the scene; the clip playing stays the one playing when it is kept
        (else the first plays). Returns ``[(index in clips, clip)]`` for :meth:`restore_clips`."""
        from creator_nb.model.clip import Clip
        drop = {id(c) for c in clips}
        removed = [(i, c) for i, c in enumerate(self.clips) if id(c) in drop]
        if removed:
            shown = [c for c in self.clips if isinstance(c, Clip)]
            playing = shown[min(max(self.clip_index, 0), len(shown) - 1)]
            kept = [c for c in self.clips if id(c) not in drop]
            with self.hold_trait_notifications():
                self.clips = kept
                self.clip_index = next((k for k, c in enumerate(c for c in kept if isinstance(c, Clip))
                                        if c is playing), 0)
        return removed

    def restore_clips(self, removed, clip_index=None) -> None:
        """Put back clips taken out by :meth:`remove_clips` at their places (those not in the scene
        again), and make clip ``clip_index`` play (when given)."""
        clips = list(self.clips)
        for i, clip in sorted(removed, key=lambda r: r[0]):
            if not any(c is clip for c in clips):
                clips.insert(min(i, len(clips)), clip)
        with self.hold_trait_notifications():
            self.clips = clips
            if clip_index is not None:
                self.clip_index = int(clip_index)

    def set_stored_state(self, state) -> None:
        self._opening = True      # the clips are bound once the models are in (a scene file)
        try:
            super().set_stored_state(state)
        finally:
            self._opening = False
        self._bind_waiting()

    @property
    def current_frame(self) -> int:
        """The frame shown now: ``round(current_time * fps)``."""
        return int(round(self.current_time * self.fps))

    @traitlets.validate("selection")
    def _valid_selection(self, proposal):
        value = proposal["value"]
        if value < -1 or value >= max(len(self.models), 0) and value != -1:
            raise traitlets.TraitError(f"selection {value} is not a model index")
        return value

    # -- strokes, with undo ---------------------------------------------
    def _commit(self, new):
        self._undo.append(list(self.strokes))
        self._redo.clear()
        self.strokes = list(new)

    def add_stroke(self, points, color=None, width=None, tool="pen") -> Stroke:
        """Append a stroke (undoable) and return it.

        Parameters
        ----------
        points : (k, 2) array_like
            Canvas pixels.
        color, width : optional
            Default to the scene's current pen.
        tool : {'pen', 'fill'}
        """
        stroke = Stroke(points, color=color or self.pen_color,
                        width=self.pen_width if width is None else width, tool=tool,
                        part=self.part, side=self.part_side)
        self._commit(self.strokes + [stroke])
        return stroke

    def set_strokes(self, strokes) -> None:
        """Replace the drawing (undoable)."""
        self._commit([s if isinstance(s, Stroke) else Stroke(s) for s in strokes])

    def remove_strokes(self, indices) -> None:
        """Remove the strokes at ``indices`` (undoable; the eraser uses this)."""
        drop = set(int(i) for i in indices)
        if drop:
            self._commit([s for i, s in enumerate(self.strokes) if i not in drop])

    def clear_strokes(self) -> None:
        """Remove every stroke (undoable: the drawing is not lost)."""
        if self.strokes:
            self._commit([])

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def undo(self) -> bool:
        """Go back one drawing step. Returns False when there is nothing to undo."""
        if not self._undo:
            return False
        self._redo.append(list(self.strokes))
        self.strokes = self._undo.pop()
        return True

    def redo(self) -> bool:
        """Redo the last undone step. Returns False when there is nothing to redo."""
        if not self._redo:
            return False
        self._undo.append(list(self.strokes))
        self.strokes = self._redo.pop()
        return True

    # -- models -----------------------------------------------------------
    def add_model(self, model: Model, select: bool = True) -> Model:
        """Append a model and (by default) select it."""
        self.models = self.models + [model]
        if select:
            self.selection = len(self.models) - 1
        return model

    def set_models(self, models, select: int = 0) -> None:
        """Replace all models."""
        with self.hold_trait_notifications():
            self.selection = -1
            self.models = list(models)
            self.selection = select if 0 <= select < len(self.models) else -1

    @property
    def selected(self) -> Model | None:
        """The selected model, or None."""
        return self.models[self.selection] if 0 <= self.selection < len(self.models) else None

    def replace_with(self, other: "Scene") -> None:
        """Take over another scene's content (opening a file into a live app).

        The drawing change is undoable; widgets observing this scene update.
        """
        keep = [n for n in self.stored_traits() if n not in ("strokes", "models", "selection")]
        self._opening = True      # the other scene's clips belong to its models, set below
        try:
            with self.hold_trait_notifications():
                for name in keep + ["drawing"]:
                    setattr(self, name, getattr(other, name))
        finally:
            self._opening = False
        self.set_strokes(other.strokes)
        self.set_models(other.models, select=other.selection)

    # -- files ------------------------------------------------------------
    def save(self, path):
        """Save the whole scene to one ``.creator.zip`` file (JSON + npz + PNG, no pickle)."""
        from creator_nb.model.archive import save_scene
        return save_scene(self, path)

    @classmethod
    def load(cls, path) -> "Scene":
        """Load a scene written by :meth:`save`."""
        from creator_nb.model.archive import load_scene
        return load_scene(path)
