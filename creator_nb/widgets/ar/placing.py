"""What the AR view's clicks, sliders and buttons do: all of it to the scene (``scene.ar``).

A mixin of :class:`creator_nb.widgets.ar.view.ARView`. A click on the photo places the selected
model where the pixel's ray meets the plane (moves it if it is placed), a double click places a
copy (MagicToon, Fig. 6c); with *Draw path* on, clicks draw a motion path (``scene.ar.path``) that
*Walk* makes the selected placement's walk (``Placement.walk``, CREATOR's motion path); while no
plane was found, four clicks give the corners of a rectangle on the floor. Every refusal is said in
the status line and changes nothing.
"""
from __future__ import annotations

import time

import numpy as np

from creator_nb.errors import CreatorError, PhotoARError

__all__ = ["Placing", "DOUBLE_CLICK_S"]

#: Seconds within which a click followed by a double click counts as one double click.
DOUBLE_CLICK_S = 0.8
#: The clip menu's entries that name no clip (``Placement.clip`` None and "").
FOLLOW, STILL = "\x00scene", "\x00still"
FOLLOW_LABEL, STILL_LABEL = "as the 3-D view plays", "none (stands still)"


class Placing:
    """Event handling of the AR view (needs ``scene``, ``ar``, ``status``, ``path_mode``, ``yaw``, ``size``)."""

    def _say_error(self, exc: CreatorError, then: str = "") -> None:
        self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>{then}"

    # -- events (one entry point; tests call it directly) -------------------------
    def handle_event(self, event: dict):
        """Handle ``{"type": "click" | "dblclick", "pixel": (u, v)}`` in photo pixels (an optional
        ``"time"`` in seconds stands in for the clock). A browser's double click arrives as two
        clicks and a double click: the clicks' move of the selected model is undone, then a copy
        is placed.

        Returns the placement made or moved, or None when the event was refused (the status
        line says why; nothing changes)."""
        if self._corners is not None and event.get("type") == "click":
            return self._corner_click(event["pixel"])
        if self.path_mode.value:
            if event.get("type") == "click":
                self._path_click(event["pixel"])
            return None
        try:
            if self._corners is not None:
                return None  # a double click while collecting corners: its clicks were counted
            if self.ar is None or self.ar.plane is None:
                raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
            model = self.scene.selected
            if model is None:
                raise PhotoARError("No model is selected.", hint="Make or select a model, then click on the plane.")
            kind = event.get("type")
            if kind not in ("click", "dblclick"):
                return None
            now = time.monotonic() if event.get("time") is None else float(event["time"])
            if kind == "dblclick" and self._undo_click is not None and now - self._undo_click[2] < DOUBLE_CLICK_S:
                # a browser sends two clicks before the double click: put back what they moved
                i, pos, _ = self._undo_click
                if 0 <= i < len(self.ar.placements):
                    self.ar.update(i, self.scene.models[self.ar.placements[i].model].V, position=pos)
                self._undo_click = None
            elif kind == "click" and (self._undo_click is None or now - self._undo_click[2] >= DOUBLE_CLICK_S):
                sel = self.ar.selected
                self._undo_click = ((sel, self.ar.placements[sel].position.copy(), now)
                                    if 0 <= sel < len(self.ar.placements) else None)
            p = self._place_character(event["pixel"], copy=(kind == "dblclick"))
            if p is None:
                p = self.ar.click(event["pixel"], self.scene.selection, model.V, copy=(kind == "dblclick"))
        except CreatorError as exc:
            self._say_error(exc)
            return None
        n = sum(q.model == self.scene.selection for q in self.ar.placements)
        self.status.value = f"{model.name}: {n} placed" + (" (copy added)" if event.get("type") == "dblclick" else "")
        return p

    def _corner_click(self, uv):
        """Collect a corner click; the fourth one makes the plane (or says why not)."""
        from creator_nb.pipelines.ar.plane import photo_of, plane_from_corners

        state = self._corners
        state["clicks"].append(tuple(float(x) for x in uv))
        k = len(state["clicks"])
        if k < 4:
            self.status.value = f"Corner {k} of 4. Click the next corner of the rectangle."
            return None
        clicks, state["clicks"] = state["clicks"], []
        try:
            plane = plane_from_corners(photo_of(self.ar.plane), clicks, **state["options"])
        except CreatorError as exc:
            self._say_error(exc, " Click the four corners again.")
            return None
        self.set_ar(_ar_scene(plane))
        self.status.value = "Plane set from the four corners. Click on it to place the selected model."
        return None

    # -- motion paths and walks ------------------------------------------------------
    @property
    def path_pixels(self) -> list:
        """The clicked pixels of the path being drawn (``scene.ar.path``)."""
        return [tuple(uv) for uv in self.ar.path] if self.ar is not None else []

    @path_pixels.setter
    def path_pixels(self, pixels) -> None:
        if self.ar is not None:
            self.ar.path = [[float(u), float(v)] for u, v in pixels]

    @property
    def walks(self) -> dict:
        """``{placement index: Clip}`` of the placements walking a path (``scene.ar.walks``)."""
        return self.ar.walks if self.ar is not None else {}

    def _on_path_mode(self, change):
        if not change["new"]:
            self.path_air.value = False
        if change["new"] and self.ar is not None:
            self.ar.path = []
            self.status.value = "Click points on the plane for the selected model's path, then press Walk."
        self._rebuild()

    def _on_path_air(self, change):
        """*Draw in the air* draws a path: it turns *Draw walk path* on (and says how)."""
        if change["new"]:
            if not self.path_mode.value:
                self.path_mode.value = True
            self.status.value = ("Click above the model to fly up, lower to come down, below its feet to walk; "
                                 "then press Walk.")

    def _air_height(self, uv) -> float:
        """The height of the path point drawn in the air at pixel ``uv``: where its ray meets the
        upright plane through the selected placed model facing the camera
        (:meth:`~creator_nb.model.placement.ARPlane.hit_upright`); 0 below the model's feet."""
        p = self._selected()
        if p is None:
            raise PhotoARError("No placed model is selected to draw its path in the air.",
                               hint="Place a model (click on the plane), then draw its path.")
        X = self.ar.require_plane().hit_upright(uv, p.position)
        return round(float(X[1]), 4) if X[1] > 1e-3 else 0.0

    def _path_click(self, uv):
        """A path point where the click's ray meets the plane, or, with a height set, the point that
        high above the plane seen there (a path in the air); with *Draw in the air*, the height is
        where the click lands on the upright plane through the model facing the camera."""
        try:
            if self.ar is None:
                raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
            h = self._air_height(uv) if self.path_air.value else float(self.path_height.value)
            self.ar.require_plane().hit_at_height(uv, h)
        except CreatorError as exc:
            self._say_error(exc)
            return
        point = [float(x) for x in uv] + ([h] if h > 0 else [])
        self.ar.path = list(self.ar.path) + [point]
        up = sum(len(q) == 3 for q in self.ar.path)
        self.status.value = (f"Path: {len(self.ar.path)} points" + (f", {up} in the air" if up else "")
                             + ". Press Walk when done.")

    def _on_smoothing(self, change):
        """The smoothing passes are the scene's (``ar.path_smoothing``); a drawn walk is redone with them."""
        if self._syncing or self.ar is None:
            return
        self.ar.path_smoothing = int(change["new"])
        p = self._selected()
        if p is not None and p.walk is not None and len(p.walk_path) >= 2:
            from creator_nb.pipelines.ar.walk import walk_clip
            try:
                clip = walk_clip(self.ar, p.walk_path, duration=float(p.walk.end_time) or 4.0)
            except CreatorError as exc:
                self._say_error(exc)
                return
            self.ar.set_walk(self.ar.selected, clip)
            self.status.value = f"The path is smoothed {self.ar.path_smoothing} time(s)."

    def load_path_file(self, source, name="path"):
        """The selected placed model follows a recorded trajectory (``t, x, y, z`` rows, metres, y up;
        :func:`creator_nb.io.trajectory.read_trajectory_csv`), from its own position, with its heights
        and timing; the walks play. Returns the walk, or None with the reason in the status line."""
        from creator_nb.io.trajectory import read_trajectory_csv
        from creator_nb.pipelines.ar.walk import trajectory_walk
        try:
            if self._selected() is None:
                raise PhotoARError("No placed model is selected.", hint="Place a model, select it, then load the path.")
            times, P = read_trajectory_csv(source, name=name)
            clip = trajectory_walk(self.ar, self.ar.selected, times, P)
            self.ar.set_walk(self.ar.selected, clip)
            self.ar.placements[self.ar.selected].walk_path = []
        except CreatorError as exc:
            self._say_error(exc)
            return None
        self.ar.walking = True
        top = float(np.max(np.asarray(clip.model_position)[:, 1]))
        self.status.value = (f"{name}: {len(times)} samples over {clip.end_time:.1f} s"
                             + (f", up to {top:.2f} m above the plane" if top > 1e-3 else "") + ". Walking.")
        return clip

    def _on_path_file(self, change):
        files = change["new"] or ()
        if files:
            item = files[0]
            self.load_path_file(bytes(item["content"]), name=item.get("name", "path"))

    def start_walk(self, duration=4.0):
        """The selected placement walks the drawn path (stored as its walk), and every walk plays in
        the browser (AnimationMixer). With no path drawn, the walks there are play. Returns the
        selected placement's walk, or None with the reason in the status line."""
        from creator_nb.pipelines.ar.walk import walk_clip

        try:
            if self._selected() is None:
                raise PhotoARError("No placed model is selected.", hint="Place a model, then draw its path.")
            if len(self.ar.path) or self._selected().walk is None:
                clip = walk_clip(self.ar, self.ar.path, duration=duration)
                with self.ar.hold_trait_notifications():
                    self.ar.set_walk(self.ar.selected, clip)
                    for j in self.ar.members(self.ar.selected):   # a character's pieces walk together
                        self.ar.placements[j].walk_path = [list(q) for q in self.ar.path]
                    self.ar.path = []
        except CreatorError as exc:
            self._say_error(exc)
            return None
        self.path_mode.value = False
        self.path_air.value = False
        self.ar.walking = True
        self.status.value = f"Walking: {len(self.ar.walks)} model(s) on their paths."
        return self._selected().walk

    def stop_walks(self, clear=False):
        """Stop the walks playing (the models stand where they are placed); with ``clear``, remove them."""
        if self.ar is None:
            return
        if clear:
            self.ar.clear_walks()
        self.ar.walking = False

    # -- the sliders and the remove button -------------------------------------------
    def _selected(self):
        if self.ar is None or not 0 <= self.ar.selected < len(self.ar.placements):
            return None
        return self.ar.placements[self.ar.selected]

    def _group_vertices(self):
        """The rest vertices of the selected placement's models (its group's), stacked: what *Size* is relative to."""
        return np.concatenate([np.asarray(self._model_of(self.ar.placements[j]).V, float)
                               for j in self.ar.members(self.ar.selected)])

    def _model_of(self, p):
        return self.scene.models[p.model]

    def _on_yaw(self, change):
        if self._selected() is None or self._syncing:
            return
        self._apply(yaw=np.radians(change["new"]))

    def _on_size(self, change):
        p = self._selected()
        if p is None or self._syncing:
            return
        self._apply(scale=self.ar.default_scale(self._group_vertices()) * change["new"])

    def _apply(self, **kw):
        p = self._selected()
        try:
            self.ar.update(self.ar.selected, self._model_of(p).V, **kw)
        except CreatorError as exc:
            self._say_error(exc)

    def _remove_selected(self):
        if self._selected() is not None:
            self.ar.remove(self.ar.selected)

    def _on_selected(self, change=None):
        p = self._selected()
        self._sync_clip_menu()
        self._show_path_in_viewport()
        if p is None:
            return
        self._syncing = True
        try:
            self.yaw.value = float(np.degrees(p.yaw))
            base = self.ar.default_scale(self._group_vertices())
            self.size.value = float(np.clip(p.scale / base, 2 ** -3, 2 ** 3))
        finally:
            self._syncing = False

    # -- each copy's clip ------------------------------------------------------------
    def _sync_clip_menu(self):
        """The clip menu lists the selected placement's model's clips and shows its choice."""
        from creator_nb.pipelines.ar.clips import clip_choices
        p = self._selected()
        names = clip_choices(self.scene, self._model_of(p)) if p is not None and 0 <= p.model < len(self.scene.models) else []
        value = FOLLOW if p is None or p.clip is None else STILL if p.clip == "" else p.clip
        options = [(FOLLOW_LABEL, FOLLOW), (STILL_LABEL, STILL)] + [(n, n) for n in names]
        if value not in [v for _, v in options]:
            options.append((f"{value} (gone)", value))
        self._syncing = True
        try:
            self.clip_menu.options = options
            self.clip_menu.value = value
            self.clip_menu.disabled = p is None
        finally:
            self._syncing = False

    def choose_clip(self, name, index=None):
        """Placement ``index`` (default the selected one) plays the clip called ``name`` (None: as the
        3-D view plays, '': none); returns the placement, or None with the reason in the status line."""
        from creator_nb.pipelines.ar.clips import set_placement_clip
        index = self.ar.selected if index is None and self.ar is not None else index
        try:
            p = set_placement_clip(self.scene, -1 if index is None else index, name)
        except CreatorError as exc:
            self._say_error(exc)
            self._sync_clip_menu()
            return None
        what = "plays as the 3-D view does" if name is None else "stands still" if name == "" else f"plays {name!r}"
        self.status.value = f"Placed model {index + 1} {what}."
        self._sync_clip_menu()
        return p

    def _on_clip_menu(self, change):
        if self._syncing or self._selected() is None:
            return
        v = change["new"]
        self.choose_clip(None if v == FOLLOW else "" if v == STILL else v)


def _ar_scene(plane):
    from creator_nb.model.placement import ARScene
    return ARScene(plane=plane)
