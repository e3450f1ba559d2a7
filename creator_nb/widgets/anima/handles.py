"""Handles, their markers and the gizmo, and live ARAP drags of them."""
from __future__ import annotations

import numpy as np
import pythreejs as p3

from creator_nb.errors import CreatorError
from creator_nb.model.handles import Handles
from creator_nb.widgets.anima.common import MARKER_COLORS, MARKER_RADIUS, RELEASE_ITERATIONS
from creator_nb.widgets.three import handle_material, hover_color

__all__ = ["HandlesMixin"]


class HandlesMixin:
    """Handles, their markers and the gizmo, and live ARAP drags of them. (a part of :class:`~creator_nb.widgets.anima.panel.AnimaPanel`)."""

    # -- handles ---------------------------------------------------------------------------
    def add_handle(self, label: str | None = None) -> bool:
        """Make the picked vertices a handle named ``label`` (default: the label box)."""
        m = self.model
        label = (label if label is not None else self.label.value).strip()
        if m is None:
            self._set_status("Open a mesh first.", "warn")
            return False
        if not self.selection:
            self._set_status("Double-click the mesh (or draw a lasso) to pick the handle's vertices first.", "warn")
            return False
        h = m.handles if m.handles is not None else Handles()
        try:
            h.add(label, self.selection, m.V)
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        if m.handles is None:
            m.handles = h
        if self.U is not None:          # a handle added on the deformed shape stays where it is shown
            h.bc = np.concatenate([h.bc[:-len(self.selection)], self.U[h.vertices(label)]])
        self.selection = []
        self.label.value = ""
        self._show_pick()
        self._sync_markers()
        self._set_status(f"Added handle {label!r}. Switch the view to edit and drag its marker.", "ok")
        self._show()
        return True

    def remove_handle(self, label: str | None = None) -> bool:
        h = self.handles
        label = label or self.handle_list.value
        if h is None or label not in h:
            return False
        h.remove(label)
        self._sync_markers()
        self._refresh()
        return True

    def rest_pose(self) -> None:
        if self.handles is not None:
            self.handles.reset()
            self._sync_markers()
            self._refresh()

    def _marker_world(self, label):
        """World position of a handle's marker: its centroid in the shape shown (the clip's frame,
        when a solved clip shows the model), else its current position."""
        h, U = self.handles, self.U
        if U is not None and self._showing_frames and len(U) == self.model.n_vertices:
            return self._to_world(U[h.vertices(label)].mean(axis=0))
        return self._to_world(h.centroid(label))

    _showing_frames = False      # the shape shown is a frame of the time (the clip's or the keys')

    def _sync_markers(self) -> None:
        h, m = self.handles, self.model
        labels = [] if h is None else list(h.labels)
        self.handle_list.options = labels
        if m is None:
            self.drag.set_handles({})
            self.markers.children = ()
            return
        size = MARKER_RADIUS
        objs = {}
        for i, lab in enumerate(labels):
            obj = self._marker_of.get(lab)
            if obj is None:
                obj = p3.Mesh(p3.SphereBufferGeometry(radius=size, widthSegments=12, heightSegments=8),
                              handle_material(color=MARKER_COLORS[i % len(MARKER_COLORS)]))
                obj.renderOrder = 1000
                obj.name = lab
                self._marker_color[lab] = obj.material.color
            obj.position = tuple(float(c) for c in self._marker_world(lab))
            objs[lab] = obj
        self._marker_of = objs
        self._marker_color = {lab: c for lab, c in self._marker_color.items() if lab in objs}
        self.markers.children = tuple(objs.values()) + (self.gizmo.group,)
        self.drag.set_handles(objs)
        # the stored selected handle, else the gizmo stays on its handle while that exists
        self._select_handle(h.active if h is not None and h.active in labels else self.gizmo.label)
        if labels and self.viewport.mode.layout.display == "none":
            self.viewport.mode.layout.display = None
        self.keys_info.value = self._keys_text()

    def _on_list(self, change) -> None:
        h = self.handles
        if h is not None and (change["new"] or "") != h.active:
            h.active = change["new"] or ""      # the selected handle is stored with the scene
        self._sync_gizmo()

    def _select_handle(self, label) -> None:
        """Select ``label`` in the handle list (a click on its marker); the gizmo moves to it."""
        options = tuple(self.handle_list.options)
        label = label if label in options else (options[0] if options else None)
        if self.handle_list.value != label:
            self.handle_list.value = label
        self._sync_gizmo()

    def _sync_gizmo(self) -> None:
        label = self.handle_list.value
        marker = self._marker_of.get(label)
        if label != self.gizmo.label or marker is not self.gizmo.marker:
            self.gizmo.attach(label, marker)

    def _keys_text(self) -> str:
        h = self.handles
        if h is None or not len(h.key_times):
            return "<span class='anima-keys'>no keys yet</span>"
        return ("<span class='anima-keys'>keys at " + ", ".join(f"{t:.2f}" for t in h.key_times)
                + " s</span>")

    # -- dragging ---------------------------------------------------------------------------
    def drag_to(self, label, point) -> np.ndarray | None:
        """Move handle ``label``'s centroid to the world ``point`` and deform live."""
        h = self.handles
        if h is None or label not in h:
            return None
        h.move_to(label, self._to_model(point))
        return self._refresh()

    def _on_drag(self, label, point) -> None:
        self.drag_to(label, point)

    def _on_release(self, label, point, controller=None) -> None:
        if self.deformer is None or self.handles is None:
            return
        # a few more iterations once the mouse stops
        max_iter, self.deformer.max_iter = self.deformer.max_iter, RELEASE_ITERATIONS
        try:
            self._refresh()
        finally:
            self.deformer.max_iter = max_iter
        why = {"leave": "the pointer left the view",
               "buttons": "the mouse button was released outside the view"}.get(
            getattr(controller, "ended_by", None))
        if why and label is not None:
            self._set_status(f"The drag of {label!r} ended because {why}; the handle stays where you "
                             "dragged it. Press on it again to go on.", "info")

    def _hover_marker(self, label) -> None:
        """Lighten the marker under the pointer (edit mode), restore the others."""
        for lab, obj in self._marker_of.items():
            base = self._marker_color.get(lab, obj.material.color)
            color = hover_color(base) if lab == label else base
            if obj.material.color != color:
                obj.material.color = color

    def _refresh(self) -> np.ndarray | None:
        """Solve for the current handle positions and show the result."""
        m, h = self.model, self.handles
        if m is None:
            return None
        if h is None or not len(h.b):
            self.U = np.array(m.V)
        else:
            try:
                self.U = self.deformer.solve()
            except CreatorError as exc:
                self._set_status("⚠ " + exc.user_message(), "error")
                return None
            self.energy.value = (f"<span class='anima-energy'>energy: {self.deformer.last_energy:.4g} "
                                 f"({self.deformer.last_iterations} it.)</span>")
        self._showing_frames = False      # the live shape: the handles where they are dragged
        self._place_markers()
        self._show()
        return self.U

