"""PointerWatch: the pointer over a Viewport as DOM events, for its drags and hover highlights.

The drags of :class:`~creator_nb.widgets.view.drag.DragController` are built from
pythreejs Pickers, which say *where* the mouse ray meets a surface but not whether a
button is held, and see nothing once the pointer is outside the view. A release
outside the view therefore never reaches the kernel. This watch adds what the
Pickers lack, from :mod:`ipyevents` listening on the renderer's element:

* ``mouseleave``: the pointer left the view (a drag ends where it crossed the edge:
  the browser tells nothing more until the pointer comes back);
* ``mouseenter`` and ``mousemove`` with ``buttons``: a pointer back over the view,
  or moving, with no button held ends a drag whose release was missed. The DOM
  dispatches ``mouseenter`` before the ``mousemove`` that crosses into the element,
  so the kernel hears it before the move Picker's first pick inside;
* ``mousedown``: only its time. A throttled event is sent up to ``wait_ms`` late (the
  throttle's trailing call), so a move made with no button just before a press can
  arrive after the press; events older than the last press are not taken as news
  about the drag it started (``fresh``);
* throttled ``mousemove`` in the viewport's *edit* mode: the handle a press would
  grab is found in the kernel by casting the pointer's ray against the handles'
  shapes (:func:`creator_nb.pipelines.pick.ray_hits`) and highlighted, so users see what
  they will grab. At most one message per ``wait_ms`` reaches the kernel while the
  pointer moves over the view in edit mode, none in orbit mode, and a highlight
  changes (one message to the browser) only when the hovered handle does.

The listeners are on only while something needs them: ``mouseleave``,
``mouseenter`` and ``mousedown`` (one message per crossing or press) whenever the view
is in edit mode and has a drag controller, moves in edit mode when a controller
hovers, and during a drag. One watch serves every controller of a
viewport (:meth:`PointerWatch.of`). Every event goes through :meth:`PointerWatch.handle`
as ``{"type": "pointer", "phase": "move"|"leave"|"enter"|"up"|"down", "x", "y", "buttons",
"time"}`` (``x``, ``y`` in drawing-buffer pixels, ``buttons`` the DOM bit mask: 1 left,
2 right, 4 middle; None when unknown; ``time`` the DOM ``timeStamp`` in ms, None when
unknown), so tests drive it without a browser.
"""
from __future__ import annotations

import numpy as np
from ipyevents import Event

from creator_nb.pipelines.anima.selection import ScreenView
from creator_nb.pipelines.pick import pointer_ray

__all__ = ["HOVER_WAIT_MS", "POINTER_EVENTS", "PointerWatch"]

#: Throttle (ms) of the pointer moves sent while watching (hover and drags).
HOVER_WAIT_MS = 80
#: The DOM events a watch may listen to, and their phases.
POINTER_EVENTS = {"mousemove": "move", "mouseleave": "leave", "mouseenter": "enter", "mouseup": "up",
                  "mousedown": "down"}


class PointerWatch:
    """The pointer events of one viewport, shared by its drag controllers.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
    wait_ms : int
        Throttle of mouse moves (ms).
    hover : bool
        Highlight the handle under the pointer in edit mode.
    """

    def __init__(self, viewport, wait_ms: int = HOVER_WAIT_MS, hover: bool = True):
        self.viewport = viewport
        self.hover = bool(hover)
        self.controllers: list = []
        self.n_events = 0              # DOM events received from the browser
        self.last_event: dict | None = None   # the last raw DOM event (for diagnosis)
        self.down_time: float | None = None   # DOM time of the last press heard
        self.n_hover_tests = 0         # moves that cast a hover ray
        self.events = Event(source=viewport.renderer, watched_events=[], wait=int(wait_ms),
                            throttle_or_debounce="throttle")
        self.events.on_dom_event(self._on_dom_event)
        mode = getattr(viewport, "mode", None)
        if mode is not None:
            mode.observe(lambda c: self._on_mode(), "value")

    @classmethod
    def of(cls, viewport) -> PointerWatch:
        """The viewport's watch (made on first use)."""
        watch = viewport.__dict__.get("_pointer_watch")
        if watch is None:
            watch = cls(viewport)
            viewport.__dict__["_pointer_watch"] = watch
        return watch

    # -- who listens ----------------------------------------------------------------
    def add(self, controller) -> None:
        if all(c is not controller for c in self.controllers):
            self.controllers.append(controller)
        self.refresh()

    def remove(self, controller) -> None:
        self.controllers = [c for c in self.controllers if c is not controller]
        self.refresh()

    @property
    def editing(self) -> bool:
        mode = getattr(self.viewport, "mode", None)
        return True if mode is None else mode.value == "edit"

    @property
    def dragging(self):
        """The controller with a drag under way (None between drags)."""
        return next((c for c in self.controllers if c.active is not None), None)

    def wanted(self) -> list[str]:
        """The DOM events to listen to now."""
        if not self.controllers or not self.editing:
            return []
        want = ["mouseleave", "mouseenter", "mousedown"]
        if self.dragging is not None or (self.hover and any(c.hoverable for c in self.controllers)):
            want.append("mousemove")
        return want

    def refresh(self) -> None:
        """Listen to what is wanted now (one message to the browser when that changes)."""
        want = self.wanted()
        if list(self.events.watched_events) != want:
            self.events.watched_events = want

    def _on_mode(self) -> None:
        if not self.editing:
            self.set_hover(None)
        self.refresh()

    # -- events -------------------------------------------------------------------------
    def _on_dom_event(self, raw: dict) -> None:
        self.n_events += 1
        self.last_event = raw
        event = self.translate(raw)
        if event is not None:
            self.handle(event)

    @staticmethod
    def translate(raw: dict) -> dict | None:
        """An :mod:`ipyevents` mouse event as a pointer event (None: not ours)."""
        phase = POINTER_EVENTS.get(raw.get("type") or raw.get("event"))
        if phase is None:
            return None
        buttons, stamp = raw.get("buttons"), raw.get("timeStamp")
        return {"type": "pointer", "phase": phase, "x": float(raw.get("relativeX", 0.0) or 0.0),
                "y": float(raw.get("relativeY", 0.0) or 0.0), "buttons": None if buttons is None else int(buttons),
                "time": None if stamp is None else float(stamp)}

    def fresh(self, event: dict) -> bool | None:
        """Whether ``event`` happened after the last press (None: cannot tell).

        Events without a time (made by tests) count as fresh.
        """
        stamp = event.get("time")
        if stamp is None:
            return True
        if self.down_time is None:
            return None
        return float(stamp) >= self.down_time

    def handle(self, event: dict) -> None:
        """Route one pointer event to the controllers (drags first), then update the hover."""
        if event.get("phase") == "down":
            if event.get("time") is not None:
                self.down_time = float(event["time"])
            return
        for c in list(self.controllers):
            c.handle(event)
        if event.get("phase") == "leave":
            self.set_hover(None)
        elif event.get("phase") in ("move", "enter") and self.hover and self.dragging is None:
            self.hover_at(event.get("x", 0.0), event.get("y", 0.0))
        self.refresh()

    # -- hover ----------------------------------------------------------------------------
    def ray(self, x: float, y: float):
        """The mouse ray through drawing-buffer pixel ``(x, y)``: origin (3,), unit direction (3,)."""
        return pointer_ray(ScreenView.of_viewport(self.viewport), x, y)

    def hover_at(self, x: float, y: float) -> dict:
        """Highlight, in every controller, the handle a press at pixel ``(x, y)`` would grab.

        Returns ``{controller: key}`` for the controllers whose handle is under the pointer.
        """
        if not self.editing:
            self.set_hover(None)
            return {}
        self.n_hover_tests += 1
        origin, direction = self.ray(x, y)
        groups: dict[int, list] = {}
        for c in self.controllers:
            groups.setdefault(id(c.root), []).append(c)
        found = {}
        for members in groups.values():
            if not any(c.hoverable for c in members):
                continue
            # a press picks the nearest object under the root, whichever controller owns it
            best = None
            for c in members:
                for t, obj in c.hits(origin, direction):
                    if np.isfinite(t) and (best is None or t < best[0]):
                        best = (t, obj)
            point = None if best is None else origin + best[0] * direction
            for c in members:
                key = None if best is None else c.grab_key(best[1], point, check=True)
                if key is not None:
                    found[c] = key
        for c in self.controllers:
            c.set_hover(found.get(c))
        return found

    def set_hover(self, key) -> None:
        """Mark ``key`` hovered in every controller (None: nothing is)."""
        for c in self.controllers:
            c.set_hover(key)
