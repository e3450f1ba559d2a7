"""LassoTool: draw a closed outline over a Viewport to select the mesh vertices inside it.

While the *lasso* toggle is on, pressing the left button in the 3-D view and
dragging draws an outline (a three.js line drawn over everything); releasing
selects the vertices whose screen projections fall inside it
(:func:`creator_nb.pipelines.anima.selection.lasso_select`): by default only those the
camera sees, with *through* also those hidden behind the mesh. The outline may
cross itself; the non-zero winding rule decides what is inside, so both lobes of
a figure of eight count and circling a region twice keeps it.

The lasso closes where the pointer leaves the view and selects with what was drawn
(the browser tells nothing outside it, and a lasso that overshoots the edge is most
often meant to reach it; the status says it closed there, and a lasso that selects
nothing leaves the selection as it was). Another button pressed while drawing (or a
second finger) cancels it.

How it combines with the current selection: the *new / add / subtract* buttons,
or for one lasso Shift (add) and Ctrl, Alt or Cmd (subtract) held when the
button goes down. A lasso that selects nothing, or has too few points or no area,
leaves the selection as it was and says so.

The view does not turn while the lasso is on: the orbit controls' ``enableRotate``
is off (toggling ``enabled`` during a drag loses three r97's mouse-up), and the
viewport's *edit* mode (dragging handles) and the lasso exclude each other. Panning
(right button) and wheel zoom still work.

Pointer positions come from :mod:`ipyevents` listening on the renderer's element
(``relativeX``/``relativeY``: CSS pixels from its corner, where the canvas sits at
its drawing-buffer size; the element can be wider than the canvas, so its bounding
rect is not the canvas's). The move, release and leave listeners exist only while
the lasso is on, so hovering costs nothing otherwise; the press listeners
(``PRESS_EVENTS``) are always on (one message per press on the view, ignored while the
lasso is off). The listeners that the toggle turns on reach the browser one round
trip later; a press in that moment still reaches the kernel after the toggle did
(messages keep their order), so a lasso drawn right after turning it on starts at
its press, and only moves before the listeners arrived are missed (its first edge is
then straight). Such an early press may also have reached the browser before the orbit
controls' ``enableRotate = False`` did, and the view then turns until it arrives; the
camera is put back to where it was at the press when the browser reports the turn, so
the view matches the selection, made with the camera the user pressed in. Every event
goes through one
handler, ``route`` (by default :meth:`LassoTool.handle`), as a dict
``{"type": "lasso", "phase": "down"|"move"|"up"|"leave"|"cancel", "x", "y", "button",
"buttons", "time", "shift", "ctrl", "alt", "meta"}``, so tests drive it without a browser.
``time`` is the DOM ``timeStamp``: the throttle sends a move up to ``wait_ms`` late, so a
move made just before the press (no button held) can arrive after it; events older than
the press are ignored.
"""
from __future__ import annotations

from collections.abc import Callable

import ipywidgets as W
import numpy as np
import pythreejs as p3
from ipyevents import Event

from creator_nb.errors import SelectionError
from creator_nb.pipelines.anima.selection import ScreenView
from creator_nb.pipelines.pick import LASSO_MODES, lasso_selection
from creator_nb.widgets.three import line_geometry

__all__ = ["LASSO_EVENTS", "LassoTool", "PRESS_EVENTS"]

#: The DOM events watched on the renderer while the lasso is on (a finger draws like the mouse).
LASSO_EVENTS = ("mousedown", "mousemove", "mouseup", "mouseleave",
                "touchstart", "touchmove", "touchend", "touchcancel")
#: Watched whatever the toggle, so the first press after turning the lasso on is never missed.
PRESS_EVENTS = ("mousedown", "touchstart")
_PHASE = {"mousedown": "down", "mousemove": "move", "mouseup": "up", "mouseleave": "leave",
          "touchstart": "down", "touchmove": "move", "touchend": "up", "touchcancel": "cancel"}
#: Points of the outline drawn in three.js (a longer lasso is shown decimated; all its points count).
_OUTLINE_POINTS = 256
_OUTLINE_COLOR = "#d6336c"


class LassoTool(W.HBox):
    """A lasso for selecting vertices in ``viewport``.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
    shape : callable() -> (V (n, 3), F (m, 3)) or None
        The mesh as shown, vertices in world coordinates; None when there is none.
    get_selection : callable() -> list of int
    set_selection : callable(list of int)
        Read and replace the selected vertices (the owner shows them).
    status : callable(text, kind)
        Report to the user (``kind`` in ``'info'``, ``'ok'``, ``'warn'``, ``'error'``).
    enabled : callable() -> bool, optional
        Whether presses count now (e.g. only while the owner's tab is open).
    see_through : callable() -> bool, optional
        Whether the view shows hidden vertices anyway (a wireframe), which then
        count as with *through*.
    note : callable(list of int) -> str, optional
        A remark on a new selection for the status (e.g. vertices already taken); a
        non-empty one makes the status a warning.
    route : callable(event), optional
        The owner's one event handler; it must pass ``{"type": "lasso", ...}``
        events to :meth:`handle`. Default :meth:`handle` itself.
    wait_ms : int
        Throttle of the pointer moves sent by the browser.
    """

    def __init__(self, viewport, shape: Callable, get_selection: Callable, set_selection: Callable,
                 status: Callable, *, enabled: Callable | None = None, see_through: Callable | None = None,
                 note: Callable | None = None, route: Callable | None = None, wait_ms: int = 20):
        self.viewport = viewport
        self.shape, self.get_selection, self.set_selection = shape, get_selection, set_selection
        self.status = status
        self.enabled = enabled or (lambda: True)
        self.see_through = see_through or (lambda: False)
        self.note = note or (lambda selection: "")
        self.route = route or self.handle
        self.points: list[tuple[float, float]] = []   # the lasso being drawn, screen pixels
        self.drawing = False
        self.last_polygon: np.ndarray | None = None
        self.n_events = 0                              # pointer events received from the browser
        self._heard_moves = False      # a move since the lasso went on: its listeners (and enableRotate) arrived
        self._turn_back = None         # camera position to return to if an early press turned the view
        self.n_turned_back = 0         # turns undone
        self._lasso_mode = "replace"
        self.toggle = W.ToggleButton(value=False, description="lasso", icon="pencil",
                                     tooltip="Draw around vertices in the view to select them "
                                             "(the view does not turn while this is on)",
                                     layout=W.Layout(width="80px"))
        self.toggle.add_class("creator-lasso-toggle")
        self.mode = W.ToggleButtons(options=[("new", "replace"), ("add", "add"), ("subtract", "subtract")],
                                    value="replace",
                                    tooltips=["The lasso's vertices replace the selection",
                                              "Add the lasso's vertices (or hold Shift)",
                                              "Remove the lasso's vertices (or hold Ctrl / Alt)"],
                                    style={"button_width": "68px"})
        self.mode.add_class("creator-lasso-mode")
        self.through = W.Checkbox(value=False, description="also the hidden side", indent=False,
                                  tooltip="See-through lasso: also select vertices hidden behind the mesh",
                                  layout=W.Layout(width="80px"))
        self.line = p3.LineLoop(
            line_geometry(np.zeros((_OUTLINE_POINTS, 3))),
            p3.LineBasicMaterial(color=_OUTLINE_COLOR, depthTest=False, depthWrite=False, transparent=True),
            visible=False, frustumCulled=False, renderOrder=2000)
        viewport.three.children = tuple(viewport.three.children) + (self.line,)
        self.events = Event(source=viewport.renderer, watched_events=list(PRESS_EVENTS), wait=int(wait_ms),
                            throttle_or_debounce="throttle")
        self.events.on_dom_event(self._on_dom_event)
        self.toggle.observe(lambda c: self._switch(c["new"]), "value")
        mode = getattr(viewport, "mode", None)
        if mode is not None:
            mode.observe(self._on_view_mode, "value")
        viewport.camera.observe(self._on_camera, "position")
        super().__init__([self.toggle, self.mode, self.through],
                         layout=W.Layout(align_items="center", flex_flow="row wrap"))
        self.add_class("creator-lasso")

    # -- on / off ---------------------------------------------------------------------
    @property
    def on(self) -> bool:
        """Whether the lasso is on (the mouse draws outlines instead of turning the view)."""
        return bool(self.toggle.value)

    def _switch(self, on: bool) -> None:
        vp = self.viewport
        if on:
            mode = getattr(vp, "mode", None)
            if mode is not None and mode.value != "orbit":
                mode.value = "orbit"          # handles are not dragged while lassoing
            vp.controls.enableRotate = False
            self._heard_moves, self._turn_back = False, None
            self.events.watched_events = list(LASSO_EVENTS)
            self.status("Lasso: press and drag around the vertices to select, then release "
                        "(Shift adds, Ctrl or Alt subtracts). Turn lasso off to turn the view again.", "info")
        else:
            self.cancel()
            self._turn_back = None
            self.events.watched_events = list(PRESS_EVENTS)
            mode = getattr(vp, "mode", None)
            vp.controls.enableRotate = mode is None or mode.value == "orbit"

    def _on_camera(self, change) -> None:
        """The browser turned the camera after an early press: put it back.

        Armed at a press heard before any move (see the module docstring) until the
        first report after the lasso ended, or a move heard after it (then nothing turned).
        """
        back, cam = self._turn_back, self.viewport.camera
        if back is None or not self.on or "position" not in getattr(cam, "_property_lock", {}):
            return                      # nothing armed, or the kernel itself moved the camera
        if not self.drawing:
            self._turn_back = None      # the turn's last report (the orbit's end, after the release)
        if np.allclose(np.asarray(change["new"], dtype=float), back, rtol=0.0, atol=1e-9):
            return
        cam.position = list(back)
        self.n_turned_back += 1
        self.viewport.controls.exec_three_obj_method("update")   # the orbit controls look at the target again

    def _on_view_mode(self, change) -> None:
        if change["new"] != "orbit" and self.on:
            self.toggle.value = False         # editing handles: the mouse drags them again

    def off(self) -> None:
        """Turn the lasso off (the view turns again)."""
        self.toggle.value = False

    def cancel(self) -> None:
        """Drop the lasso being drawn, if any."""
        self.drawing = False
        self.points = []
        self.line.visible = False

    # -- events -------------------------------------------------------------------------
    def _on_dom_event(self, raw: dict) -> None:
        self.n_events += 1
        event = self.translate(raw)
        if event is not None and event["phase"] == "move" and self.on:
            self._heard_moves = True
        if event is not None:
            self.route(event)
            if event["phase"] == "move" and not self.drawing:
                self._turn_back = None     # hovering after the lasso: no turn is coming

    def translate(self, raw: dict) -> dict | None:
        """An :mod:`ipyevents` mouse event as a lasso event in drawing-buffer pixels (None: not ours)."""
        kind = raw.get("type") or raw.get("event")
        phase = _PHASE.get(kind)
        if phase is None:
            return None
        if kind.startswith("touch"):
            touches = raw.get("changedTouches") or [{}]
            if kind == "touchstart" and len(raw.get("touches") or ()) > 1:
                phase = "cancel"                 # two fingers: a pinch or pan, not a lasso
            raw = {**touches[0], "button": 0, "buttons": None}
        # the canvas sits at the element's corner at its drawing-buffer size (pythreejs sets its CSS
        # size so); the element itself may be wider, so its bounding rect says nothing about the scale
        x, y = float(raw.get("relativeX", 0.0)), float(raw.get("relativeY", 0.0))
        stamp = raw.get("timeStamp")
        return {"type": "lasso", "phase": phase, "x": x, "y": y, "button": int(raw.get("button", 0) or 0),
                "time": None if stamp is None else float(stamp),
                "buttons": raw.get("buttons"), "shift": bool(raw.get("shiftKey")),
                "ctrl": bool(raw.get("ctrlKey")), "alt": bool(raw.get("altKey")), "meta": bool(raw.get("metaKey"))}

    def handle(self, event: dict):
        """One lasso event (see the module docstring); returns the new selection when a lasso ends."""
        phase = event.get("phase")
        point = (float(event.get("x", 0.0)), float(event.get("y", 0.0)))
        if phase == "cancel" or (phase == "down" and self.drawing and int(event.get("button", 0) or 0) != 0):
            if self.drawing:
                self.cancel()
                self.status(f"Lasso cancelled; the selection is unchanged ({len(self.get_selection())} "
                            "selected).", "info")
            return None
        if phase == "down":
            if not self.on or not self.enabled() or int(event.get("button", 0) or 0) != 0:
                return None
            self._down_time = event.get("time")
            # before any move was heard the orbit controls may not know yet that they must not turn
            self._turn_back = None if self._heard_moves else tuple(float(c) for c in self.viewport.camera.position)
            self.drawing = True
            self.points = [point]
            if event.get("ctrl") or event.get("alt") or event.get("meta"):
                self._lasso_mode = "subtract"
            elif event.get("shift"):
                self._lasso_mode = "add"
            else:
                self._lasso_mode = self.mode.value
            return None
        if not self.drawing:
            return None
        stamp, down = event.get("time"), getattr(self, "_down_time", None)
        if stamp is not None and down is not None and float(stamp) < float(down):
            return None      # sent late by the throttle: a move from before the press (no button yet)
        if phase == "move":
            if event.get("buttons") == 0:       # the button went up where we could not see it
                return self.finish("The button was released where the view could not see it, so the lasso "
                                   "closed at the last point seen.")
            self.points.append(point)
            self._show_outline()
            return None
        if phase in ("up", "leave"):
            self.points.append(point)
            return self.finish("The pointer left the view, so the lasso closed at its edge." if phase == "leave"
                               else None)
        raise ValueError(f"unknown lasso phase {phase!r}")

    def finish(self, why: str | None = None):
        """End the lasso being drawn and select with it; ``why`` (why it ended early) opens the status."""
        points, mode = self.points, self._lasso_mode
        self.cancel()
        if why is None:
            return self.select(points, mode)
        say = self.status
        self.status = lambda text, kind="info": say(f"{why} {text}", kind)
        try:
            return self.select(points, mode)
        finally:
            self.status = say

    # -- selecting -----------------------------------------------------------------------
    def select(self, polygon, mode: str | None = None, through: bool | None = None):
        """Select with a lasso ``polygon`` (k, 2) in screen pixels of the current view.

        Parameters
        ----------
        polygon : (k, 2) float array
        mode : {'replace', 'add', 'subtract'}, optional
            Default the mode buttons'.
        through : bool, optional
            Default the *through* box (or a see-through view).

        Returns
        -------
        list of int or None
            The new selection; None when it was left as it was.
        """
        mode = self.mode.value if mode is None else mode
        if mode not in LASSO_MODES:
            raise ValueError(f"mode={mode!r}; use one of {LASSO_MODES}")
        through = (self.through.value or bool(self.see_through())) if through is None else bool(through)
        shape = self.shape()
        current = list(self.get_selection())
        if shape is None:
            self.status("Open a mesh first, then draw the lasso around its vertices.", "warn")
            return None
        V, F = shape
        try:
            outcome = lasso_selection(V, F, ScreenView.of_viewport(self.viewport), polygon, current, mode,
                                      through=through)
        except SelectionError as exc:
            self.status(f"⚠ {exc.user_message()} The selection is unchanged ({len(current)} selected).", "warn")
            return None
        self.last_polygon = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
        picked, new = outcome.picked, outcome.selection
        which = "vertex" if through else "visible vertex"
        if not len(picked):
            hint = "" if through else " (tick 'through' to select hidden ones)"
            self.status(f"The lasso encloses no {which}{hint}; the selection is unchanged "
                        f"({len(current)} selected).", "warn")
            return None
        if new == current:
            self.status(f"The lasso's {len(picked)} vertices change nothing ({mode}); "
                        f"{len(current)} selected.", "info")
            return None
        self.set_selection(new)
        scope = "through the mesh" if through else "visible only"
        did = {"replace": f"selected {len(new)} vertices",
               "add": f"added {len(new) - len(current)} of the {len(picked)} vertices it encloses",
               "subtract": f"removed {len(current) - len(new)} vertices"}[mode]
        remark = self.note(new)
        self.status(f"Lasso {did} ({scope}); {len(new)} selected.{' ' + remark if remark else ''} "
                    "Type a label and press Add handle.", "warn" if remark else "ok")
        return new

    # -- the outline in three.js -------------------------------------------------------------
    def _show_outline(self) -> None:
        P = np.asarray(self.points, dtype=np.float64)
        if len(P) > _OUTLINE_POINTS:
            P = P[np.linspace(0, len(P) - 1, _OUTLINE_POINTS).round().astype(np.int64)]
        view = ScreenView.of_viewport(self.viewport)
        cam = view.camera
        depth = float(np.clip(np.sqrt(cam.near * cam.far), 1.5 * cam.near, 0.5 * cam.far))
        X = np.empty((_OUTLINE_POINTS, 3), np.float32)
        X[:len(P)] = view.unproject(P, depth)
        X[len(P):] = X[len(P) - 1]      # unused points sit on the last one
        with self.line.hold_sync():
            self.line.geometry.attributes["position"].array = X
            self.line.visible = len(P) >= 2
