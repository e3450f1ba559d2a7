"""TranslateGizmo: arrows and plane squares that move one handle along world axes.

pythreejs has no TransformControls, so this is a translate gizmo of our own,
built on :class:`~creator_nb.widgets.view.drag.DragController` (the "3D transformation
gizmo ... using axis-constrained movement" of Lean and Setiadi, *ANIMA*):

* three arrows, X red, Y green, Z blue (three.js' convention): dragging one moves
  the handle along that world axis only;
* three small squares (XY, YZ, ZX, coloured by the axis they keep fixed): dragging
  one moves the handle in that plane;
* the centre is the handle's own marker, dragged freely on the camera-facing plane
  by its owner's controller. Markers are drawn over the gizmo, and a press whose
  ray passes through the marker (``clearance``) is the marker's even where an arrow
  pointing at the camera is nearer (:meth:`TranslateGizmo.centre_key`, given to the
  owner's controller as its ``key_for``).

The constraint math is :class:`creator_nb.pipelines.pick.DragConstraint`. The gizmo
keeps about the same size on screen (rescaled whenever the browser reports a new
camera pose, never smaller than ``clearance`` needs so the arrows stay clear of
the marker), follows the marker it is attached to, hides arrows seen end on and
squares seen edge on (where a drag would be ill-conditioned), shows only in the
viewport's *edit* mode, and highlights the part being dragged together with a
line along the active axis. In edit mode the part a press would grab is lightened
while the pointer hovers over it (:mod:`creator_nb.widgets.view.pointer`; the kernel casts
the pointer's ray against the parts' shapes, :meth:`TranslateGizmo.hits`).

Each arrow is an invisible, fatter *pick* cylinder (what the mouse grabs: a thin
shaft is hard to hit) around the visible shaft and cone; the pick cylinder
encloses them, so a ray always meets it first.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable

import numpy as np
import pythreejs as p3

from creator_nb.pipelines.pick import (
    Cylinder,
    DragConstraint,
    Rectangle,
    ray_hits,
    ray_passes_near,
    view_direction,
)
from creator_nb.widgets.three import HANDLE_RENDER_ORDER, handle_material, hover_color, line_geometry
from creator_nb.widgets.view.drag import DragController

__all__ = ["ACTIVE_COLOR", "AXES", "AXIS_COLORS", "PLANES", "TranslateGizmo"]

#: World axes of the arrows.
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
#: The squares: the plane's two axes; the drag keeps the third coordinate.
PLANES = {"xy": ("x", "y"), "yz": ("y", "z"), "zx": ("z", "x")}
#: three.js' convention: X red, Y green, Z blue (a square takes its normal's colour).
AXIS_COLORS = {"x": "#e8302c", "y": "#2fbf3a", "z": "#2f6bf0"}
#: The part being dragged.
ACTIVE_COLOR = "#ffe600"

# Local geometry (the gizmo's unit: the arrow's length is 1).
_PICK_FROM, _PICK_TO, _PICK_RADIUS = 0.2, 1.06, 0.1
_SHAFT_FROM, _SHAFT_TO, _SHAFT_RADIUS = 0.24, 0.8, 0.022
_CONE_LENGTH, _CONE_RADIUS = 0.22, 0.075
_SQUARE_AT, _SQUARE_SIZE = 0.36, 0.2
#: Hide an arrow whose axis is within this angle of the view direction, a square seen within it of edge on.
_HIDE_DEGREES = 9.0
#: Half the length of the active-axis line (gizmo units).
_LINE_REACH = 60.0


def _quat_y_to(axis: str) -> tuple:
    """Quaternion (x, y, z, w) turning +y (a cylinder's axis) to the world ``axis``."""
    h = np.sqrt(0.5)
    return {"x": (0.0, 0.0, -h, h), "y": (0.0, 0.0, 0.0, 1.0), "z": (h, 0.0, 0.0, h)}[axis]


def _quat_z_to(axis: str) -> tuple:
    """Quaternion turning +z (a PlaneGeometry's normal) to the world ``axis``."""
    h = np.sqrt(0.5)
    return {"x": (0.0, h, 0.0, h), "y": (-h, 0.0, 0.0, h), "z": (0.0, 0.0, 0.0, 1.0)}[axis]


def _normal_axis(plane: str) -> str:
    return ({"x", "y", "z"} - set(PLANES[plane])).pop()


class TranslateGizmo:
    """A translate gizmo for one handle at a time.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
    on_drag : callable(label, point)
        Called with the attached handle's label and its new world position for
        every move of an arrow or a square (the point is already constrained).
    on_release : callable(label, point), optional
        Called once when such a drag ends (``point`` None when nothing moved).
    root : pythreejs.Group, optional
        The group the presses are picked in. Give the group that holds the
        handles' markers, and put :attr:`group` among its children: then a press
        picks whichever is nearest, a marker or a part of the gizmo, and exactly
        one of the two controllers drags. By default the gizmo adds its group to
        the scene and picks only its own parts.
    planes : bool
        Show the three plane squares.
    clearance : float
        World radius around the centre the arrows and squares leave free (the
        marker's radius).
    screen_fraction : float
        The arrows' length as a fraction of the viewport's height.
    """

    def __init__(self, viewport, on_drag: Callable, on_release: Callable | None = None, *, root=None,
                 planes: bool = True, clearance: float = 0.0, screen_fraction: float = 0.16):
        self.viewport = viewport
        self.on_drag, self.on_release = on_drag, on_release
        self.clearance = float(clearance)
        self.screen_fraction = float(screen_fraction)
        self.label: Hashable | None = None
        self._marker = None
        self._enabled = True
        self._held: str | None = None       # the part being dragged
        self.hovered: str | None = None     # the part under the pointer (edit mode)
        self.parts: dict[str, p3.Mesh] = {}
        self._looks: dict[str, list] = {}      # part -> the materials it colours
        self._colors: dict[str, str] = {}
        children = []
        for axis in AXES:
            pick, looks = self._arrow(axis)
            self.parts[axis], self._looks[axis], self._colors[axis] = pick, looks, AXIS_COLORS[axis]
            children.append(pick)
        if planes:
            for name in PLANES:
                square = self._square(name)
                self.parts[name], self._looks[name] = square, [square.material]
                self._colors[name] = AXIS_COLORS[_normal_axis(name)]
                children.append(square)
        self.axis_line = p3.Line(
            line_geometry([[0, -_LINE_REACH, 0], [0, _LINE_REACH, 0]]),
            p3.LineBasicMaterial(color=ACTIVE_COLOR, depthTest=False, transparent=True, opacity=0.8),
            visible=False)
        self.axis_line.renderOrder = HANDLE_RENDER_ORDER - 3
        children.append(self.axis_line)
        self.group = p3.Group(children=children, visible=False)
        self.group.name = "translate gizmo"
        self._own_root = root is None
        if root is None:
            viewport.three.children = tuple(viewport.three.children) + (self.group,)
            root = self.group
        self.controller = DragController(viewport, self.parts, on_drag=self._drag, on_release=self._release,
                                         on_press=self._press, root=root, position_of=lambda part: self.origin,
                                         constrain=self.constraint_for, can_grab=self.can_grab,
                                         on_hover=self._on_hover, hit_test=self.hits)
        viewport.camera.observe(lambda c: self._fit_view(), ["position", "quaternion", "fov", "zoom"])
        mode = getattr(viewport, "mode", None)
        if mode is not None:
            mode.observe(lambda c: self._show(), "value")

    # -- three.js objects ---------------------------------------------------------------
    def _arrow(self, axis: str):
        color = AXIS_COLORS[axis]
        mid = 0.5 * (_PICK_FROM + _PICK_TO)
        shaft_mat, cone_mat = handle_material(color, opacity=1.0), handle_material(color, opacity=1.0)
        shaft = p3.Mesh(p3.CylinderBufferGeometry(radiusTop=_SHAFT_RADIUS, radiusBottom=_SHAFT_RADIUS,
                                                  height=_SHAFT_TO - _SHAFT_FROM, radialSegments=8),
                        shaft_mat, position=(0.0, 0.5 * (_SHAFT_FROM + _SHAFT_TO) - mid, 0.0))
        cone = p3.Mesh(p3.CylinderBufferGeometry(radiusTop=0.0, radiusBottom=_CONE_RADIUS, height=_CONE_LENGTH,
                                                 radialSegments=12),
                       cone_mat, position=(0.0, _SHAFT_TO + 0.5 * _CONE_LENGTH - mid, 0.0))
        for m in (shaft, cone):
            m.renderOrder = HANDLE_RENDER_ORDER - 1    # under the markers (the centre stays on top)
        pick = p3.Mesh(p3.CylinderBufferGeometry(radiusTop=_PICK_RADIUS, radiusBottom=_PICK_RADIUS,
                                                 height=_PICK_TO - _PICK_FROM, radialSegments=8),
                       p3.MeshBasicMaterial(visible=False), children=[shaft, cone],
                       position=tuple(mid * np.asarray(AXES[axis])), quaternion=_quat_y_to(axis))
        pick.name = f"gizmo {axis}"
        return pick, [shaft_mat, cone_mat]

    def _square(self, name: str):
        a, b = PLANES[name]
        centre = (_SQUARE_AT + 0.5 * _SQUARE_SIZE) * (np.asarray(AXES[a]) + np.asarray(AXES[b]))
        square = p3.Mesh(p3.PlaneBufferGeometry(width=_SQUARE_SIZE, height=_SQUARE_SIZE),
                         handle_material(AXIS_COLORS[_normal_axis(name)], opacity=0.5, side="DoubleSide"),
                         position=tuple(float(c) for c in centre), quaternion=_quat_z_to(_normal_axis(name)))
        square.renderOrder = HANDLE_RENDER_ORDER - 2
        square.name = f"gizmo {name}"
        return square

    # -- attaching ------------------------------------------------------------------------
    def attach(self, label: Hashable | None, marker=None) -> None:
        """Put the gizmo on handle ``label``, following ``marker`` (an Object3D); None detaches."""
        if self._marker is not None:
            self._marker.unobserve(self._follow, "position")
        if self.controller.active is not None:
            self.controller.cancel()
            self._highlight(None)
        self.label = None if marker is None else label
        self._marker = marker
        if marker is not None:
            marker.observe(self._follow, "position")
            self._follow()
        self._show()

    def detach(self) -> None:
        self.attach(None, None)

    @property
    def marker(self):
        """The Object3D the gizmo follows (None when detached)."""
        return self._marker

    @property
    def origin(self) -> np.ndarray:
        """World position of the gizmo's centre (the attached handle's), (3,)."""
        return np.asarray(self.group.position, dtype=np.float64)

    @property
    def active_part(self) -> str | None:
        """The arrow or square being dragged (None between drags)."""
        return self.controller.active

    def _follow(self, change=None) -> None:
        if self._marker is None:
            return
        with self.group.hold_sync():
            self.group.position = tuple(float(c) for c in self._marker.position)
            self._fit_view()

    @property
    def enabled(self) -> bool:
        """Whether the gizmo shows (in edit mode, when attached); its owner clears it while another tool is in use."""
        return self._enabled

    @enabled.setter
    def enabled(self, value) -> None:
        self._enabled = bool(value)
        if not self._enabled and self.controller.active is not None:
            self.controller.cancel()
            self._highlight(None)
        self._show()

    def _show(self) -> None:
        mode = getattr(self.viewport, "mode", None)
        editing = mode is None or mode.value == "edit"
        self.group.visible = self._marker is not None and editing and self._enabled
        if self.group.visible:
            self._fit_view()
        else:
            self.controller.set_hover(None)

    def scale_for_view(self) -> float:
        """The gizmo's scale (world length of an arrow) for the current camera.

        About ``screen_fraction`` of the viewport's height at the gizmo's depth,
        but never so small that the arrows would reach into ``clearance``.
        """
        cam = self.viewport.camera
        depth = float(np.linalg.norm(self.origin - np.asarray(cam.position, dtype=np.float64)))
        zoom = float(getattr(cam, "zoom", 1.0) or 1.0)
        on_screen = 2.0 * depth * np.tan(np.radians(cam.fov) / 2.0) * self.screen_fraction / zoom
        return max(on_screen, 1.25 * self.clearance / min(_PICK_FROM, _SQUARE_AT))

    def _fit_view(self) -> None:
        """Rescale for the camera; hide the arrows seen end on and the squares seen edge on."""
        if self._marker is None:
            return
        s = self.scale_for_view()
        view = view_direction(self.viewport.camera.position, self.origin)
        limit = np.sin(np.radians(_HIDE_DEGREES))
        with self.group.hold_sync():
            self.group.scale = (s, s, s)
        for name, part in self.parts.items():
            if view is None:
                seen = True
            elif name in AXES:    # end on: the axis is almost the view direction
                seen = np.sqrt(max(0.0, 1.0 - float(view @ np.asarray(AXES[name])) ** 2)) > limit
            else:                 # edge on: the normal is almost perpendicular to the view
                seen = abs(float(view @ np.asarray(AXES[_normal_axis(name)]))) > limit
            seen = bool(seen) or name == self.active_part   # never hide what the mouse is holding
            if part.visible != seen:
                part.visible = seen

    # -- dragging ---------------------------------------------------------------------------
    def constraint_for(self, part: str, grab) -> DragConstraint:
        """The constraint of a drag started on ``part`` at the point ``grab``."""
        if part in AXES:
            kind, direction = "axis", AXES[part]
        else:
            kind, direction = "plane", AXES[_normal_axis(part)]
        return DragConstraint(kind=kind, direction=tuple(direction), origin=tuple(self.origin.tolist()),
                              grab=tuple(float(c) for c in np.asarray(grab, dtype=np.float64).reshape(3)))

    def over_centre(self, point) -> bool:
        """Whether the mouse ray through the picked ``point`` passes through the centre (the marker)."""
        if self._marker is None or self.clearance <= 0:
            return False
        return ray_passes_near(self.viewport.camera.position, point, self.origin, self.clearance)

    def centre_key(self, obj, point):
        """The attached handle's label when a press on a gizmo part ``obj`` is really on the centre, else None."""
        if self.label is None or not any(obj is part for part in self.parts.values()):
            return None
        return self.label if self.over_centre(point) else None

    def can_grab(self, part, point) -> bool:
        """Whether a press on ``part`` at ``point`` drags it (shown and attached, not over the centre)."""
        return self.label is not None and bool(self.group.visible) and not self.over_centre(point)

    def _press(self, part, point) -> bool:
        if not self.can_grab(part, point):
            return False
        self._highlight(part)
        return True

    def hits(self, origin, direction) -> list:
        """``[(t, part), ...]``: where the ray from ``origin`` along ``direction`` meets the shown parts.

        The arrows' pick cylinders and the squares, in world coordinates (what the
        press picker tests in the browser).
        """
        if self._marker is None or not self.group.visible:
            return []
        s, o = float(self.group.scale[0]), self.origin
        shapes = {}
        for a in AXES:
            if self.parts[a].visible:
                ax = np.asarray(AXES[a])
                shapes[a] = Cylinder(tuple(o + s * _PICK_FROM * ax), tuple(o + s * _PICK_TO * ax), s * _PICK_RADIUS)
        half = 0.5 * s * _SQUARE_SIZE
        for q in PLANES:
            if q in self.parts and self.parts[q].visible:
                U, V = np.asarray(AXES[PLANES[q][0]]), np.asarray(AXES[PLANES[q][1]])
                shapes[q] = Rectangle(tuple(o + s * (_SQUARE_AT + 0.5 * _SQUARE_SIZE) * (U + V)),
                                      tuple(half * U), tuple(half * V))
        return [(t, self.parts[name]) for t, name in ray_hits(origin, direction, shapes)]

    def _on_hover(self, part) -> None:
        self.hovered = part
        self._paint()

    def _drag(self, part, point) -> None:
        if self.label is not None:
            self.on_drag(self.label, point)

    def _release(self, part, point) -> None:
        self._highlight(None)
        if self.label is not None and self.on_release is not None:
            self.on_release(self.label, point)

    def _paint(self) -> None:
        """The parts' colours: the held one in the active colour, the hovered one lightened."""
        for name, looks in self._looks.items():
            if name == self._held:
                color = ACTIVE_COLOR
            elif name == self.hovered:
                color = hover_color(self._colors[name])
            else:
                color = self._colors[name]
            for mat in looks:
                if mat.color != color:
                    mat.color = color

    def _highlight(self, part: str | None) -> None:
        self._held = part
        self._paint()
        with self.axis_line.hold_sync():
            if part in AXES:
                self.axis_line.quaternion = _quat_y_to(part)
                self.axis_line.material.color = AXIS_COLORS[part]
                self.axis_line.visible = True
            else:
                self.axis_line.visible = False

    def close(self) -> None:
        """Remove the gizmo and its pickers from the viewport."""
        self.detach()
        self.controller.close()
        if self._own_root:
            vp = self.viewport
            vp.three.children = tuple(c for c in vp.three.children if c is not self.group)
