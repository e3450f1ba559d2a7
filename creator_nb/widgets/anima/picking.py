"""Opening a mesh and picking the vertices of a new handle (ANIMA's Open mesh tab).

The picked vertices are stored on ``model.handles.picked``; nothing here keeps state."""
from __future__ import annotations

import html

import numpy as np
import pythreejs as p3

from creator_nb.errors import CreatorError
from creator_nb.io.meshes import load_mesh, mesh_report, repair_mesh, view_transform
from creator_nb.model.handles import Handles
from creator_nb.widgets.three import SENTINEL

__all__ = ["PickingMixin"]


class PickingMixin:
    """Opening a mesh and picking the vertices of a new handle (ANIMA's Open mesh tab). (a part of :class:`~creator_nb.widgets.anima.panel.AnimaPanel`)."""

    # -- open -------------------------------------------------------------------------
    def open_mesh(self, source) -> bool:
        """Load a mesh (path or upload item) as the scene's model; report what is wrong with it."""
        return self._open_model(load_mesh, source)

    def _open_model(self, load, source) -> bool:
        """Put ``load(source)`` in place of the scene's models, as Make 3D does (whole-model clips follow,
        undoable); its errors and what it is missing go to the status line."""
        try:
            model = load(source)
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        from creator_nb.pipelines.remake import replace_models
        record = replace_models(self.scene, model, action="Open mesh", carry_rig=False)
        self._show_report(model)
        said = record.describe()
        if said:
            worry = record.detached or record.waiting or self.repair_button.layout.display == "flex"
            self._set_status(f"{self.status_text} {said}", "warn" if worry else "ok")
        if self.on_replace is not None:
            self.on_replace(record)
        return True

    def _show_report(self, model) -> None:
        rep = mesh_report(model)
        probs = rep.problems()
        self.report.value = (f"<span class='anima-report'>{html.escape(str(rep))}</span>")
        self.repair_button.layout.display = "flex" if probs else "none"
        if probs:
            self._set_status(f"Opened {model.name}: {'; '.join(probs)}. Repair… offers fixes "
                             "(nothing is changed until you ask).", "warn")
        else:
            self._set_status(f"Opened {model.name}: {model.n_vertices:,} vertices, {model.n_faces:,} triangles.", "ok")

    def repair(self, **what) -> bool:
        """Repair the model (fill holes, drop degenerate triangles, merge duplicates by default)."""
        m = self.model
        if m is None:
            return False
        what = what or {"fill_holes": True, "remove_degenerate": True, "merge_duplicates": True,
                        "remove_unreferenced": True}
        try:
            fixed, done = repair_mesh(m, **what)
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        if m.handles is not None and "vertex_index" in fixed.meta:
            idx = np.asarray(fixed.meta["vertex_index"])
            h = Handles()
            for lab in m.handles.labels:
                verts = idx[m.handles.vertices(lab)]
                if (verts >= 0).any():
                    h.add(lab, verts[verts >= 0], fixed.V)
            fixed.handles = h
        elif m.handles is not None:
            fixed.handles = m.handles
        from creator_nb.pipelines.remake import replace_models
        record = replace_models(self.scene, fixed, action="Repair", carry_rig=False)   # undoable
        self._show_report(fixed)
        self._set_status("Repaired: " + "; ".join(done) + ". " + record.describe(), "ok")
        if self.on_replace is not None:
            self.on_replace(record)
        return True

    # -- picking -------------------------------------------------------------------------
    def _to_model(self, point):
        s, off = view_transform(self.model)
        return (np.asarray(point, dtype=np.float64) - off) / s

    def _to_world(self, X):
        s, off = view_transform(self.model)
        return np.asarray(X, dtype=np.float64) * s + off

    def _on_picker(self, change) -> None:
        if self._quiet or np.allclose(change["new"], SENTINEL):
            return
        if self.active:
            self.handle({"type": "pick", "object": self.picker.object, "point": self.picker.point,
                         "face": self.picker.faceIndex})
        self._quiet = True          # so a second pick at the same place still registers
        try:
            self.picker.point = SENTINEL
        finally:
            self._quiet = False

    def pick(self, obj, point, face) -> int | None:
        """A pick on the mesh: add the triangle's vertex nearest the point (and the brush region).

        Returns the picked vertex, or None when the pick missed the model.
        """
        m = self.model
        if m is None or point is None or face is None or face < 0:
            return None
        if obj is not None and obj is not self.viewport.mesh_of(m):
            return None
        if face >= m.n_faces:
            return None
        X = self._to_model(point)
        U = self.U if self.U is not None else m.V
        tri = m.F[int(face)]
        v = int(tri[np.argmin(np.linalg.norm(U[tri] - X, axis=1))])
        region = [v]
        if self.brush.value > 0:
            r = self.brush.value / view_transform(m)[0]
            region = np.flatnonzero(np.linalg.norm(U - U[v], axis=1) <= r).tolist()
        new = [i for i in region if i not in set(self.selection)]
        self.selection = self.selection + new
        self._show_pick()
        owner = self._owner(v)
        self._set_status(f"Picked vertex {v}" + (f" and {len(new) - 1} more" if len(new) > 1 else "")
                         + (f" (it belongs to {owner!r})" if owner else "")
                         + f"; {len(self.selection)} selected. Type a label and press Add handle.")
        return v

    def _owner(self, v):
        h = self.handles
        if h is None or v not in set(h.b.tolist()):
            return None
        return h.labels[int(h.group[np.flatnonzero(h.b == v)[0]])]

    def _lasso_shape(self):
        """The model as shown (world vertices, triangles) for the lasso; None without one."""
        m = self.model
        if m is None:
            return None
        U = self.U if self.U is not None and len(self.U) == m.n_vertices else m.V
        return self._to_world(U), np.asarray(m.F)

    def _taken_note(self, vertices) -> str:
        """Which handles already own some of ``vertices`` (a new handle cannot take them)."""
        h = self.handles
        taken = np.intersect1d(np.asarray(vertices, dtype=np.int64), h.b) if h is not None else []
        if not len(taken):
            return ""
        owners = sorted({h.labels[int(g)] for g in h.group[np.isin(h.b, taken)]})
        return (f"{len(taken)} of them belong to {', '.join(map(repr, owners))}: subtract them "
                "(Ctrl) or remove that handle first.")

    def _select(self, vertices) -> None:
        self.selection = [int(v) for v in vertices]
        self._show_pick()

    def clear_selection(self) -> None:
        self.selection = []
        self._show_pick()

    def _show_pick(self) -> None:
        m = self.model
        if m is None or not self.selection:
            self.pick_marker.visible = False
            return
        P = self._to_world((self.U if self.U is not None else m.V)[self.selection]).astype(np.float32)
        self.pick_marker.geometry = p3.BufferGeometry(attributes={
            "position": p3.BufferAttribute(P, normalized=False)})
        self.pick_marker.visible = True

