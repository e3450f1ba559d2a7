"""DragController: drag small handle objects in a Viewport with the mouse.

pythreejs has no DragControls, so a drag is built from three
:class:`pythreejs.Picker` s (the pattern measured on three r97):

* a ``mousedown`` Picker over the handles says which handle was grabbed;
* a ``mousemove`` Picker over an invisible plane through the grabbed handle,
  facing the camera, gives the points the handle is dragged to;
* a ``mouseup`` Picker over that plane and an invisible backdrop sphere around
  the scene ends the drag wherever the button is released.

The plane exists (``visible``) only during a drag, so moving the mouse at
other times sends nothing. Orbiting and dragging would fight over the same
mouse button, so the viewport has an explicit *orbit / edit* mode (its
``mode`` toggle): in edit mode the orbit controls do not rotate
(``enableRotate``; toggling ``enabled`` mid-drag loses three's mouse-up) and
handles can be dragged; in orbit mode presses on handles are ignored.

The browser only sets the Pickers' ``point`` / ``object`` traits; every such
change goes through :meth:`DragController.handle`, so tests drive a drag with
``controller.handle({"type": "press", "object": handle, "point": (x, y, z)})``
or with ``picker.set_state({...})`` exactly as a browser would.

Pickers do not see the pointer outside the view, nor whether a button is held, so a
release outside the view never arrives. The viewport's
:class:`~creator_nb.widgets.view.pointer.PointerWatch` adds those DOM events
(``{"type": "pointer", ...}`` through the same handler): a drag also ends, exactly as
on a release, when the pointer leaves the view or is seen over the view with no
button held (``ended_by`` says which). On leaving, the handle goes to where the
pointer crossed the view's edge (the leave event's pixel on the drag plane): the move
picker's last pick may still be held back in the browser (ipywidgets sends a model's
next state only once the kernel has taken the last, while ipyevents' messages go at
once). Nothing of the user's drag is lost, and the handle never follows a pointer
whose button is up. The same watch highlights the handle a press would grab while the
pointer hovers in edit mode (``on_hover``; the shapes are hit in the kernel, ``hits``).

A drag can be *constrained* (``constrain``): a :class:`DragConstraint` chosen when
the handle is grabbed keeps it on a line or a plane (a translate gizmo's arrows and
squares, :mod:`creator_nb.widgets.view.gizmo`). The drag plane then contains the axis
(or is the constraint plane) instead of facing the camera, and every picked point
is projected (:class:`creator_nb.pipelines.pick.DragConstraint`) before it is reported.
"""
from __future__ import annotations

from typing import Callable, Hashable, Mapping

import numpy as np
import pythreejs as p3

from creator_nb.pipelines.pick import (
    DragConstraint,
    Sphere,
    drag_plane_quaternion,
    ray_hits,
    ray_on_plane,
)
from creator_nb.widgets.three import SENTINEL, same_point

__all__ = ["DragController", "END_REASONS"]

#: Half the side of the drag plane and the backdrop's radius (world units; models are ~2).
_REACH = 200.0

#: How a drag ended (:attr:`DragController.ended_by`): a release seen by the pickers, the
#: pointer leaving the view, the pointer seen with no button held, a new press (a release
#: the browser never sent).
END_REASONS = ("release", "leave", "buttons", "press")


class DragController:
    """Drag ``handles`` in ``viewport``; report the dragged points to callbacks.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
    handles : mapping key -> pythreejs.Object3D, or sequence of Object3D
        The grabbable objects (keys default to their indices). They must be
        descendants of ``root``.
    on_drag : callable(key, point)
        Called for every point the handle is dragged to (``point`` (3,) float64).
    on_release : callable(key, point), optional
        Called once when the drag ends, with the last point (None when the
        mouse never moved).
    on_press : callable(key, point) -> bool, optional
        Called when a handle is grabbed in edit mode; returning False refuses
        the drag (e.g. a fixed joint). Presses in orbit mode only select
        (see ``on_select``).
    on_select : callable(key), optional
        Called on every press on a handle (either mode), e.g. to highlight it.
    root : pythreejs.Object3D, optional
        The object whose descendants the press picker tests. By default the
        handles are put into a new Group added to the viewport's scene.
    position_of : callable(key) -> (3,), optional
        World position of a handle (the drag plane goes through it); by
        default the point where the handle was grabbed.
    key_for : callable(obj, point) -> key or None, optional
        Asked when a press hits an object that is not a handle (e.g. a gizmo's
        arrow drawn in front of a handle): the handle it stands for, or None.
    constrain : callable(key, point) -> DragConstraint or None, optional
        Called when a drag starts (``point``: where the handle was grabbed); a
        constraint keeps the drag on its line or plane and ``on_drag`` /
        ``on_release`` receive constrained points. None: a free drag on the
        camera-facing plane.
    can_grab : callable(key, point) -> bool, optional
        Whether a press there would start a drag, without side effects (what
        ``on_press`` would answer); asked for the hover highlight.
    on_hover : callable(key or None), optional
        Called when the handle a press would grab changes while the pointer
        hovers in edit mode (None: none any more). Without it nothing is hovered.
    hit_test : callable(origin, direction) -> list of (t, obj), optional
        Where the ray from ``origin`` along the unit ``direction`` meets the
        handles (distance ``t``, the object a press would pick); by default
        spheres of the handles' geometry radius at ``position_of(key)`` (or the
        object's position).
    """

    def __init__(self, viewport, handles, on_drag: Callable, on_release: Callable | None = None, *,
                 on_press: Callable | None = None, on_select: Callable | None = None,
                 root=None, position_of: Callable | None = None, key_for: Callable | None = None,
                 constrain: Callable | None = None, can_grab: Callable | None = None,
                 on_hover: Callable | None = None, hit_test: Callable | None = None):
        from creator_nb.widgets.view.pointer import PointerWatch
        self.viewport = viewport
        self.can_grab, self.on_hover, self.hit_test = can_grab, on_hover, hit_test
        self.hovered: Hashable | None = None   # key of the handle under the pointer (edit mode)
        self.ended_by: str | None = None       # how the last drag ended (END_REASONS)
        self._held_seen = False                # the pointer watch saw the button held in this drag
        self.on_drag, self.on_release = on_drag, on_release
        self.on_press, self.on_select = on_press, on_select
        self.position_of = position_of
        self.constrain, self.key_for = constrain, key_for
        self.constraint: DragConstraint | None = None   # the current drag's, if any
        self._handles: dict[Hashable, object] = {}
        self._key_of: dict[int, Hashable] = {}
        self.active: Hashable | None = None   # key of the handle being dragged
        self.last_point: np.ndarray | None = None
        self.n_moves = 0
        self._quiet = False
        if root is None:
            root = p3.Group()
            viewport.three.children = tuple(viewport.three.children) + (root,)
            self._own_root = True
        else:
            self._own_root = False
        self.root = root
        self.plane = p3.Mesh(p3.PlaneBufferGeometry(width=2 * _REACH, height=2 * _REACH),
                             p3.MeshBasicMaterial(visible=False, side="DoubleSide"), visible=False)
        self.backdrop = p3.Mesh(p3.SphereBufferGeometry(radius=_REACH, widthSegments=16, heightSegments=8),
                                p3.MeshBasicMaterial(visible=False, side="BackSide"))
        self.surface = p3.Group(children=[self.plane, self.backdrop])
        viewport.three.children = tuple(viewport.three.children) + (self.surface,)
        self.press_picker = p3.Picker(controlling=root, event="mousedown", all=False,
                                      lineThreshold=0.0, pointThreshold=0.0)
        self.move_picker = p3.Picker(controlling=self.plane, event="mousemove", all=False)
        self.up_picker = p3.Picker(controlling=self.surface, event="mouseup", all=False)
        for picker in (self.press_picker, self.move_picker, self.up_picker):
            picker.point = SENTINEL   # so even a first pick at the origin is a change
        self.press_picker.observe(lambda c: self._picked("press", self.press_picker), "point")
        self.move_picker.observe(lambda c: self._picked("move", self.move_picker), "point")
        self.up_picker.observe(lambda c: self._picked("release", self.up_picker), "point")
        viewport.renderer.controls = list(viewport.renderer.controls) + [
            self.press_picker, self.move_picker, self.up_picker]
        self.set_handles(handles)
        mode = getattr(viewport, "mode", None)
        if mode is not None:
            mode.layout.display = None   # the viewport shows its orbit/edit toggle once it can edit
        self.watch = PointerWatch.of(viewport)
        self.watch.add(self)

    # -- handles -------------------------------------------------------------------
    def set_handles(self, handles) -> None:
        """Replace the grabbable handles (a mapping key -> object or a sequence)."""
        if not isinstance(handles, Mapping):
            handles = dict(enumerate(handles))
        self._handles = dict(handles)
        self._key_of = {id(obj): key for key, obj in self._handles.items()}
        if self._own_root:
            self.root.children = tuple(self._handles.values())
        if self.active is not None and self.active not in self._handles:
            self._end(None)
        if self.hovered is not None and self.hovered not in self._handles:
            self.set_hover(None)
        if getattr(self, "watch", None) is not None:
            self.watch.refresh()

    @property
    def handles(self) -> dict:
        return dict(self._handles)

    def key_of(self, obj):
        """The key of a handle object (None when ``obj`` is not a handle)."""
        return None if obj is None else self._key_of.get(id(obj))

    @property
    def editing(self) -> bool:
        """True in the viewport's edit mode (or when the viewport has no mode toggle)."""
        mode = getattr(self.viewport, "mode", None)
        return True if mode is None else mode.value == "edit"

    # -- events ----------------------------------------------------------------------
    def _picked(self, kind: str, picker) -> None:
        if self._quiet:
            return
        point = tuple(picker.point)
        if same_point(point, SENTINEL):
            return
        self.handle({"type": kind, "point": point, "object": picker.object})

    def handle(self, event: dict) -> None:
        """Route one pointer event: ``{"type": "press"|"move"|"release", "point": (3,), "object": obj}``.

        ``object`` is the picked pythreejs object (None when nothing was hit).
        """
        kind, obj = event.get("type"), event.get("object")
        point = event.get("point")
        point = None if point is None else np.asarray(point, dtype=float).reshape(3)
        if kind == "pointer":
            self._pointer(event)
        elif kind == "press":
            self._press(obj, point)
        elif kind == "move":
            if self.active is not None and obj is not None and point is not None:
                point = self._constrained(point)
                self.last_point = point
                self.n_moves += 1
                self.on_drag(self.active, point)
        elif kind == "release":
            if self.active is not None:
                on_plane = obj is self.plane and point is not None
                if on_plane:
                    point = self._constrained(point)
                if on_plane and not same_point(point, self.last_point):
                    self.last_point = point
                    self.on_drag(self.active, point)
                self._end(self.last_point)
        else:
            raise ValueError(f"unknown drag event type {kind!r}")

    def _pointer(self, event: dict) -> None:
        """A DOM pointer event (see :mod:`~creator_nb.widgets.view.pointer`): end a drag the pickers cannot end."""
        if self.active is None:
            return
        phase, buttons = event.get("phase"), event.get("buttons")
        fresh = self.watch.fresh(event)
        if fresh is False:
            return                         # sent late by the throttle: from before this drag's press
        if phase == "leave":
            # ipywidgets holds a model's next state until the kernel took the last one, while ipyevents'
            # messages go at once: the move picker's last pick may still be on its way. The leave's own
            # pixel says where the pointer crossed the edge; that is where the drag ends.
            point = self._point_at(event)
            if point is not None and not same_point(point, self.last_point):
                self.last_point = point
                self.n_moves += 1
                self.on_drag(self.active, point)
            self._end(self.last_point, "leave")
        elif phase in ("move", "enter") and buttons is not None:
            if int(buttons) & 1:
                self._held_seen = True
            elif fresh or self._held_seen:
                self._end(self.last_point, "buttons")   # the button went up where no picker saw it
        elif phase == "up":
            self._end(self.last_point, "release")

    def _press(self, obj, point) -> None:
        if self.active is not None:      # a release the browser never sent: end that drag first
            self._end(self.last_point, "press")
        key = self.key_of(obj)
        if key is None and obj is not None and point is not None and self.key_for is not None:
            key = self.key_for(obj, point)
            key = key if key in self._handles else None
        if key is None or point is None:
            return
        self._reset(self.press_picker)   # so a second press at the same pixel registers
        if self.on_select is not None:
            self.on_select(key)
        if not self.editing:
            return
        if self.on_press is not None and self.on_press(key, point) is False:
            return
        self.active, self.last_point, self.n_moves = key, None, 0
        self._held_seen = False
        through = point if self.position_of is None else np.asarray(self.position_of(key), float)
        self.constraint = None if self.constrain is None else self.constrain(key, point)
        if self.constraint is not None:
            through = np.asarray(self.constraint.origin, float)
        self._place_plane(through, self.constraint)
        self._reset(self.move_picker)
        self._reset(self.up_picker)
        self.watch.set_hover(None)      # the held part shows as held, not hovered
        self.watch.refresh()             # listen for the pointer leaving or its button going up

    def _point_at(self, event: dict) -> np.ndarray | None:
        """Where the mouse ray through the event's pixel meets the drag plane (constrained), if it does."""
        if event.get("x") is None or event.get("y") is None or not self.plane.visible:
            return None
        origin, direction = self.watch.ray(float(event["x"]), float(event["y"]))
        hit = ray_on_plane(origin, direction, self.plane.position, self.plane.quaternion)
        return None if hit is None else self._constrained(hit)

    def _constrained(self, point) -> np.ndarray:
        return point if self.constraint is None else np.asarray(self.constraint(point), float)

    def _end(self, point, reason: str = "release") -> None:
        key, self.active, self.constraint = self.active, None, None
        if key is not None:
            self.ended_by = reason
        with self.plane.hold_sync():
            self.plane.visible = False
        if key is not None and self.on_release is not None:
            self.on_release(key, point)
        if getattr(self, "watch", None) is not None:
            self.watch.refresh()

    def cancel(self) -> None:
        """End a drag without a release callback."""
        self.active, self.constraint = None, None
        self.plane.visible = False
        self.watch.refresh()

    # -- hover ---------------------------------------------------------------------------
    @property
    def hoverable(self) -> bool:
        """Whether this controller highlights the handle under the pointer."""
        return self.on_hover is not None and bool(self._handles)

    def hits(self, origin, direction) -> list:
        """``[(t, obj), ...]``: where the ray from ``origin`` along unit ``direction`` meets the handles."""
        if self.hit_test is not None:
            return list(self.hit_test(origin, direction))
        spheres = {}
        for key, obj in self._handles.items():
            radius = getattr(getattr(obj, "geometry", None), "radius", None)
            if radius is None or not obj.visible:
                continue
            at = obj.position if self.position_of is None else self.position_of(key)
            spheres[key] = Sphere(tuple(np.asarray(at, dtype=np.float64).reshape(3)),
                                  float(radius) * float(max(np.abs(obj.scale))))
        return [(t, self._handles[k]) for t, k in ray_hits(origin, direction, spheres)]

    def grab_key(self, obj, point, check: bool = False):
        """The handle a press on ``obj`` at ``point`` would select (None: none).

        With ``check``, only one it would also start dragging (edit mode, ``can_grab``).
        """
        key = self.key_of(obj)
        if key is None and obj is not None and point is not None and self.key_for is not None:
            key = self.key_for(obj, point)
            key = key if key in self._handles else None
        if key is None or not check:
            return key
        if not self.editing or (self.can_grab is not None and not self.can_grab(key, point)):
            return None
        return key

    def set_hover(self, key) -> None:
        """Mark ``key`` as the handle under the pointer (None: none); tells ``on_hover`` on a change."""
        if self.on_hover is None:
            key = None
        if key == self.hovered:
            return
        self.hovered = key
        if self.on_hover is not None:
            self.on_hover(key)

    def _reset(self, picker) -> None:
        self._quiet = True
        try:
            picker.point = SENTINEL
        finally:
            self._quiet = False

    def _place_plane(self, through, constraint: DragConstraint | None = None) -> None:
        """Put the drag plane through ``through``, facing the camera (or as the constraint wants)."""
        cam = self.viewport.camera
        q = drag_plane_quaternion(through, cam.position, cam.quaternion,
                                  getattr(self.viewport.controls, "target", (0, 0, 0)), constraint)
        with self.plane.hold_sync():
            self.plane.position = tuple(float(v) for v in through)
            self.plane.quaternion = tuple(float(v) for v in q)
            self.plane.visible = True

    #: The callbacks :meth:`reuse` may replace.
    CALLBACKS = ("on_drag", "on_release", "on_press", "on_select", "position_of", "key_for", "constrain",
                 "can_grab", "on_hover", "hit_test")

    def park(self) -> None:
        """Grab nothing for now, keeping the pickers and the drag surface in the page for :meth:`reuse`.

        Every widget is a message and an object for the browser to make, and each change of the
        scene or of the renderer's controls is a redraw there: a rig made again (unrigged and
        rigged, a new skeleton) reuses its viewport's controller instead of replacing them.
        """
        self.set_hover(None)
        self.set_handles({})
        self.watch.remove(self)
        if self._own_root:
            return
        idle = getattr(self, "_idle", None)
        if idle is None:
            idle = self._idle = p3.Group()   # a press picker tests its descendants: none
        self.root = idle
        self.press_picker.controlling = idle

    def reuse(self, handles, *, root=None, **callbacks) -> None:
        """Drag ``handles`` under ``root`` with new callbacks (the parameters of the constructor)."""
        unknown = set(callbacks) - set(self.CALLBACKS)
        if unknown:
            raise TypeError(f"unknown callbacks: {sorted(unknown)}")
        for name in self.CALLBACKS:
            setattr(self, name, callbacks.get(name))
        if root is not None and not self._own_root and root is not self.root:
            self.root = root
            self.press_picker.controlling = root
        self.set_handles(handles)
        self.watch.add(self)

    def close(self) -> None:
        """Remove the pickers and the drag surface from the viewport."""
        self.set_hover(None)
        self.watch.remove(self)
        ours = {id(self.press_picker), id(self.move_picker), id(self.up_picker)}
        vp = self.viewport
        vp.renderer.controls = [c for c in vp.renderer.controls if id(c) not in ours]
        drop = {id(self.surface)} | ({id(self.root)} if self._own_root else set())
        vp.three.children = tuple(c for c in vp.three.children if id(c) not in drop)

