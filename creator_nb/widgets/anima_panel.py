"""AnimaPanel: open a mesh, pick labelled handles, drag them (live ARAP), keyframes and prompts (ANIMA).

ANIMA (Lean and Setiadi) in the viewport:

* **Open mesh**: a file upload or a path (OBJ, PLY, STL, OFF, GLB), read with
  :func:`creator_nb.load_mesh`; its report is shown and repairs are offered, never run
  silently.
* **Pick**: double-click the mesh (single clicks and drags orbit the view) to pick the
  vertex nearest the click on the picked triangle; with a brush radius above zero, every
  vertex within that distance joins. Or turn *lasso* on and draw around a region in the
  view (:class:`~creator_nb.widgets.lasso_tool.LassoTool`): the vertices seen inside it
  are picked (*through* also the hidden ones). Type a label and *Add handle*.
* **Drag**: in the viewport's *edit* mode the handles' markers can be dragged
  (:class:`~creator_nb.widgets.drag.DragController`); each move solves ARAP warm started
  from the last (:class:`~creator_nb.model.handles.HandleDeformer`) and the energy is shown.
  The selected handle (in the list, or the marker last clicked) carries a translate
  gizmo (:class:`~creator_nb.widgets.gizmo.TranslateGizmo`): its arrows move the handle
  along one world axis, its squares in one plane, through the same live ARAP path.
  In edit mode the marker or gizmo part under the pointer is lightened (what a press
  would grab). A drag ends when the pointer leaves the view or is seen with no button
  held (the browser never reports a release outside the view): the handle stays where
  it was last dragged, the final ARAP solve runs as on a release, and the status says so.
* **Keys**: *Set key* stores the handles at the scene's current time; the scene's
  ``current_time`` (moved by the project's timeline) shows the interpolated frame.
  *Solve clip* solves every frame of the keys and stores them in the scene as a
  :class:`~creator_nb.model.deform_clip.DeformClip`, which the timeline lists and plays
  (in the browser, as morph targets), the GLB export writes and a scene file keeps.
* **Prompt**: offline or LLM planner, with progress and cancel; the plan becomes keys
  and then a solved clip. *Cancel* stops waiting at once (a late answer is dropped).

State lives in the scene, not here: the handles, their keys, the picked vertices and the
selected handle are on ``model.handles`` (:class:`~creator_nb.model.handles.Handles`), the
solved frames are a clip in ``scene.clips``, the time is ``scene.current_time``. The ARAP
deformer is a cache derived from the handles
(:func:`~creator_nb.pipelines.anima.deformer.deformer_for`), and ``U`` (the shape shown)
is derived from the handles or the playing clip.
* **Visual modes**: texture, surface normals, handle influence, wireframe, per-vertex
  ARAP energy.

Every front-end event goes through one handler (:meth:`AnimaPanel.handle`), so tests
drive the panel without a browser.
"""
from __future__ import annotations

import html
import threading

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.algorithms.mesh.normals import vertex_normals
from creator_nb.errors import CreatorError
from creator_nb.pipelines.anima.deformer import HandleDeformer, deformer_for, solve_clip
from creator_nb.pipelines.animate.playback import clip_for
from creator_nb.model.handles import Handles
from creator_nb.io.meshes import MESH_FORMATS, load_mesh, mesh_report, repair_mesh, view_transform
from creator_nb.widgets.drag import SENTINEL, DragController, handle_material, hover_color
from creator_nb.widgets.gizmo import TranslateGizmo
from creator_nb.widgets.lasso_tool import LassoTool
from creator_nb.widgets.mixer import has_morphs, morph_material

__all__ = ["AnimaPanel", "VISUAL_MODES"]

#: Visual modes (ANIMA Sec. 2.2: "surface normals, vertex weights, or wireframes", plus ARAP energy).
VISUAL_MODES = ("texture", "normals", "influence", "wireframe", "energy")
#: Iteration cap per drag event (the next event warm starts from this one).
LIVE_ITERATIONS = 4
#: Iteration cap of the solve when the mouse is released (to the tolerance, as far as this allows).
RELEASE_ITERATIONS = 40
#: Radius (world units) of a handle's marker sphere.
MARKER_RADIUS = 0.045
_MARKER_COLORS = ("#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6", "#9a6324")


def _colormap(values, cmap="viridis"):
    from matplotlib import colormaps
    v = np.asarray(values, dtype=np.float64)
    lo, hi = float(np.min(v)), float(np.max(v))
    t = (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v)
    return colormaps[cmap](t)[:, :3].astype(np.float32)


class AnimaPanel(W.VBox):
    """The ANIMA tools for one viewport and its scene.

    Parameters
    ----------
    viewport : creator_nb.widgets.viewport.Viewport
    mode : {'iterative', 'linear'}
        ARAP mode of live drags.
    """

    def __init__(self, viewport, mode: str = "iterative"):
        self.viewport = viewport
        self.scene = viewport.scene
        self.deformer: HandleDeformer | None = None   # derived cache (deformer_for the model)
        self.U: np.ndarray | None = None      # the vertices shown: derived from the handles or the clip
        self._cancel = threading.Event()
        self._quiet = False
        self.active = True                    # picks count (the app clears it while another tab is open)
        #: Called with the :class:`~creator_nb.pipelines.remake.Remake` record when a mesh opened replaces the
        #: scene's models (the app keeps it for its undo button); None: nobody listens.
        self.on_replace = None
        self._worker: threading.Thread | None = None
        # -- open ----------------------------------------------------------------
        self.upload = W.FileUpload(accept=",".join("." + f for f in MESH_FORMATS), multiple=False,
                                   description="Open mesh", layout=W.Layout(width="130px"))
        self.path = W.Text(placeholder="or a path: meshes/spot.obj", layout=W.Layout(width="240px"))
        self.open_button = W.Button(description="Open", icon="folder-open", layout=W.Layout(width="80px"))
        self.repair_button = W.Button(description="Repair…", icon="wrench", layout=W.Layout(width="90px", display="none"),
                                      tooltip="Fill holes, drop degenerate triangles, merge duplicate vertices")
        self.report = W.HTML()
        # -- pick -----------------------------------------------------------------
        self.brush = W.FloatSlider(value=0.0, min=0.0, max=0.3, step=0.01, description="brush",
                                   tooltip="Radius (world units) of the region a pick selects; 0 picks one vertex",
                                   layout=W.Layout(width="230px"))
        self.label = W.Text(placeholder="label, e.g. left hand", layout=W.Layout(width="170px"))
        self.add_button = W.Button(description="Add handle", icon="plus", layout=W.Layout(width="110px"))
        self.clear_button = W.Button(description="Clear pick", icon="times", layout=W.Layout(width="100px"))
        self.handle_list = W.Select(options=[], rows=5, layout=W.Layout(width="220px"))
        self.remove_button = W.Button(description="Remove", icon="trash", layout=W.Layout(width="90px"))
        self.reset_button = W.Button(description="Rest pose", icon="undo", layout=W.Layout(width="100px"))
        # -- view -----------------------------------------------------------------
        self.visual = W.Dropdown(options=list(VISUAL_MODES), value="texture", description="show",
                                 layout=W.Layout(width="190px"))
        self.arap_mode = W.Dropdown(options=["iterative", "linear"], value=mode, description="ARAP",
                                    layout=W.Layout(width="170px"))
        self.energy = W.HTML("<span class='anima-energy'>energy: –</span>")
        # -- keys and prompt --------------------------------------------------------
        self.key_button = W.Button(description="Set key", icon="key", layout=W.Layout(width="90px"),
                                   tooltip="Store the handles' positions at the scene's current time")
        self.solve_button = W.Button(description="Solve clip", icon="film", layout=W.Layout(width="100px"),
                                     tooltip="Solve every frame of the keys into a clip the timeline plays")
        self.keys_info = W.HTML()
        self.prompt = W.Textarea(placeholder="make the model's hands clap while having his left leg move "
                                             "forward and right leg move backwards",
                                 layout=W.Layout(width="420px", height="54px"))
        self.planner = W.Dropdown(options=[("offline", "offline"), ("LLM (OpenAI-compatible)", "llm")],
                                  value="offline", description="planner", layout=W.Layout(width="260px"))
        self.fallback = W.Checkbox(value=True, description="fall back to offline", indent=False)
        self.llm_url = W.Text(placeholder="server: $OPENAI_BASE_URL", layout=W.Layout(width="230px"),
                              tooltip="Base URL of an OpenAI-compatible server (empty: OPENAI_BASE_URL)")
        self.llm_model = W.Text(placeholder="model: $CREATOR_NB_LLM_MODEL", layout=W.Layout(width="200px"),
                                tooltip="Model name (empty: CREATOR_NB_LLM_MODEL, else gpt-4.1)")
        self.animate_button = W.Button(description="Animate", icon="magic", button_style="primary",
                                       layout=W.Layout(width="100px"))
        self.cancel_button = W.Button(description="Cancel", icon="stop", disabled=True, layout=W.Layout(width="90px"))
        self.progress = W.FloatProgress(value=0.0, min=0.0, max=1.0, layout=W.Layout(width="160px"))
        self.status = W.HTML()
        self.status.add_class("anima-status")
        # -- three.js: markers of the handles and of the pick -------------------------
        self.markers = p3.Group()
        self.pick_marker = p3.Points(p3.BufferGeometry(attributes={
            "position": p3.BufferAttribute(np.zeros((1, 3), np.float32), normalized=False)}),
            p3.PointsMaterial(color="#ffd400", size=8, sizeAttenuation=False, depthTest=False), visible=False)
        self.overlay = p3.Group(children=[self.markers, self.pick_marker])
        viewport.three.children = tuple(viewport.three.children) + (self.overlay,)
        self.picker = p3.Picker(controlling=viewport.root, event="dblclick", all=False)
        viewport.renderer.controls = list(viewport.renderer.controls) + [self.picker]
        self.picker.observe(self._on_picker, "point")
        self.drag = DragController(viewport, {}, on_drag=self._on_drag,
                                   on_release=lambda lab, p: self._on_release(lab, p, self.drag),
                                   root=self.markers, position_of=self._marker_world,
                                   on_select=self._select_handle, on_hover=self._hover_marker)
        self._marker_of: dict[str, object] = {}
        self._marker_color: dict[str, str] = {}
        # the selected handle's arrows and squares; its group joins the markers so one press picks one of them
        self.gizmo = TranslateGizmo(viewport, on_drag=self._on_drag,
                                    on_release=lambda lab, p: self._on_release(lab, p, self.gizmo.controller),
                                    root=self.markers, clearance=MARKER_RADIUS)
        self.drag.key_for = self.gizmo.centre_key       # an arrow in front of the marker yields to it
        self.handle_list.observe(self._on_list, "value")
        self.lasso = LassoTool(viewport, self._lasso_shape, lambda: self.selection, self._select,
                               self._set_status, enabled=lambda: self.active, route=self.handle,
                               see_through=lambda: self.visual.value == "wireframe", note=self._taken_note)
        # -- wiring -------------------------------------------------------------------
        self.upload.observe(lambda c: self.handle({"type": "upload", "value": c["new"]}), "value")
        self.open_button.on_click(lambda _: self.handle({"type": "open", "path": self.path.value}))
        self.repair_button.on_click(lambda _: self.repair())
        self.add_button.on_click(lambda _: self.add_handle())
        self.clear_button.on_click(lambda _: self.clear_selection())
        self.remove_button.on_click(lambda _: self.remove_handle())
        self.reset_button.on_click(lambda _: self.rest_pose())
        self.key_button.on_click(lambda _: self.set_key())
        self.solve_button.on_click(lambda _: self.solve())
        self.animate_button.on_click(lambda _: self.animate(background=True))
        self.cancel_button.on_click(lambda _: self.cancel())
        self.visual.observe(lambda c: self._show(), "value")
        self.arap_mode.observe(self._on_arap_mode, "value")
        self.scene.observe(self._on_models, ["models", "selection"])
        self.scene.observe(self._on_time, "current_time")
        self.scene.observe(self._on_playing, "playing")
        self._on_models()
        row = lambda *c: W.HBox(list(c), layout=W.Layout(flex_flow="row wrap", align_items="center"))
        super().__init__([
            row(self.upload, self.path, self.open_button, self.repair_button), self.report,
            W.HTML("<b>Handles</b>: double-click the mesh to pick (or turn <i>lasso</i> on and draw around a "
                   "region), type a label, <i>Add handle</i>; "
                   "drag the coloured markers in <i>edit</i> mode."),
            row(self.brush, self.label, self.add_button, self.clear_button), self.lasso,
            row(self.handle_list, W.VBox([self.remove_button, self.reset_button, self.key_button,
                                          self.solve_button])),
            row(self.visual, self.arap_mode, self.energy), self.keys_info,
            W.HTML("<b>Prompt</b> (ANIMA): the labelled handles and your words become keyframes."),
            self.prompt, row(self.planner, self.llm_url, self.llm_model, self.fallback),
            row(self.animate_button, self.cancel_button, self.progress),
            self.status])
        self.add_class("creator-anima")

    # -- the model ---------------------------------------------------------------------
    @property
    def active(self) -> bool:
        """Whether picks count; the app clears it while another tab is open (which also ends the lasso)."""
        return self._active

    @active.setter
    def active(self, value) -> None:
        self._active = bool(value)
        if not self._active and getattr(self, "lasso", None) is not None:
            self.lasso.off()
        if getattr(self, "gizmo", None) is not None:
            self.gizmo.enabled = self._active     # the arrows only over this tab's view

    @property
    def model(self):
        return self.scene.selected

    @property
    def handles(self) -> Handles | None:
        m = self.model
        return None if m is None else m.handles

    @property
    def selection(self) -> list:
        """Vertices picked for the next handle: ``model.handles.picked`` (stored with the scene)."""
        h = self.handles
        return [] if h is None else [int(v) for v in h.picked]

    @selection.setter
    def selection(self, vertices) -> None:
        m = self.model
        if m is None:
            return
        vertices = np.asarray(list(vertices), dtype=np.int64)
        if m.handles is None:
            if not len(vertices):
                return
            m.handles = Handles()
        m.handles.picked = vertices

    def deform_clip(self):
        """The playing clip when it holds solved frames of the model (a DeformClip), else None."""
        m = self.model
        clip = None if m is None else clip_for(self.scene, m)
        return clip if getattr(clip, "n_vertex_frames", 0) else None

    def _set_status(self, text: str, kind: str = "info") -> None:
        color = {"info": "#333", "ok": "#1b7f3b", "error": "#b00020", "warn": "#8a5a00"}[kind]
        self.status_text = text
        self.status.value = f"<span style='color:{color}' data-kind='{kind}'>{html.escape(text)}</span>"

    def _on_models(self, change=None) -> None:
        m = self.model
        if self.deformer is not None and (m is None or self.deformer.model is not m):
            self.deformer = None
        if m is not None and self.deformer is None:
            self.deformer = deformer_for(m, mode=self.arap_mode.value, max_iter=LIVE_ITERATIONS)
        self.U = None if m is None else np.array(m.V)
        self._sync_markers()
        self._show_pick()
        if m is not None and (self.deform_clip() is not None or
                              (m.handles is not None and len(m.handles.key_times))):
            self._on_time({"new": self.scene.current_time})     # a reopened scene shows its frame
        else:
            self._show()

    def _on_arap_mode(self, change) -> None:
        if self.deformer is not None:
            self.deformer.mode = change["new"]

    # -- one handler for front-end events --------------------------------------------
    def handle(self, event: dict):
        """Route a front-end event.

        ``{"type": "upload", "value": FileUpload value}``, ``{"type": "open", "path": str}``,
        ``{"type": "pick", "object": mesh, "point": (3,), "face": int}``,
        ``{"type": "drag", "label": str, "point": (3,)}``, ``{"type": "release", "label": str}``,
        ``{"type": "lasso", "phase": "down"|"move"|"up"|"leave"|"cancel", "x": px, "y": px, ...}``
        (:meth:`LassoTool.handle <creator_nb.widgets.lasso_tool.LassoTool.handle>`).
        """
        kind = event.get("type")
        if kind == "upload":
            files = event.get("value") or ()
            if files:
                self.open_mesh(files[0])
                self.upload.value = ()
        elif kind == "open":
            path = (event.get("path") or "").strip()
            if not path:
                self._set_status("Type the path of a mesh file, or use Open mesh.", "warn")
                return False
            return self.open_mesh(path)
        elif kind == "pick":
            return self.pick(event.get("object"), event.get("point"), event.get("face"))
        elif kind == "drag":
            return self.drag_to(event["label"], event["point"])
        elif kind == "release":
            self._on_release(event.get("label"), None)
        elif kind == "lasso":
            return self.lasso.handle(event)
        else:
            raise ValueError(f"unknown event {kind!r}")

    # -- open -------------------------------------------------------------------------
    def open_mesh(self, source) -> bool:
        """Load a mesh (path or upload item) as the scene's model; report what is wrong with it."""
        try:
            model = load_mesh(source)
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        # in place of the scene's models as Make 3D does: whole-model clips follow, undoable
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
                              handle_material(color=_MARKER_COLORS[i % len(_MARKER_COLORS)]))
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

    # -- keys and time ---------------------------------------------------------------------------
    def set_key(self, time: float | None = None) -> bool:
        """Store the handles' current positions as a key at ``time`` (default: the scene's current time)."""
        h = self.handles
        if h is None or not len(h.b):
            self._set_status("Add handles before setting keys.", "warn")
            return False
        t = self.scene.current_time if time is None else float(time)
        h.set_key(t)
        self.keys_info.value = self._keys_text()
        self._set_status(f"Key set at {t:.2f} s ({len(h.key_times)} keys).", "ok")
        return True

    def _on_time(self, change) -> None:
        """The scene's time moved (scrub, pause, a timeline): show its frame, the markers follow."""
        if self.scene.playing:
            return          # the browser plays the clip; the markers follow when it stops
        self.show_time(change["new"])

    def _on_playing(self, change) -> None:
        if change["new"]:
            self._play_markers()
        else:
            self._stop_markers()
            self.show_time(self.scene.current_time)

    _marker_action = None

    def _play_markers(self) -> None:
        """While the browser plays a solved clip, the markers ride along: one position track each
        (their world centroids per frame) on a mixer of the markers' group, at display rate."""
        from creator_nb.pipelines.animate.playback import play_position
        clip, h = self.deform_clip(), self.handles
        if clip is None or h is None or not self._marker_of:
            return
        times = np.asarray(clip.frame_times, np.float32)
        tracks = []
        for lab, obj in self._marker_of.items():
            if any(c in lab for c in ".[]/:"):
                continue        # three's track names cannot name it: that marker waits for the pause
            P = self._to_world(clip.vertex_frames[:, h.vertices(lab)].mean(axis=1))
            tracks.append(p3.VectorKeyframeTrack(name=f"{lab}.position", times=times,
                                                 values=P.astype(np.float32).reshape(-1)))
        if not tracks:
            return
        aclip = p3.AnimationClip(name="markers", duration=float(clip.end_time), tracks=tracks)
        mixer = p3.AnimationMixer(rootObject=self.markers)
        action = p3.AnimationAction(mixer=mixer, clip=aclip, localRoot=self.markers,
                                    loop="LoopRepeat" if clip.loop else "LoopOnce", clampWhenFinished=True)
        action.time = float(clip.local_time(play_position(self.scene)))
        action.play()
        self._marker_action = action

    def _stop_markers(self) -> None:
        action, self._marker_action = self._marker_action, None
        if action is not None:
            action.stop()          # three puts the markers back; show_time then places them

    def show_time(self, t: float) -> bool:
        """Show the model at scene time ``t``: the solved clip's frame, else the keys' ARAP frame.

        The handle markers (and the gizmo on the selected one) move to the handles in that frame.
        Returns whether a frame was shown.
        """
        h, clip = self.handles, self.deform_clip()
        try:
            if clip is not None:
                self.U = clip.vertices_at(t)
            elif h is not None and len(h.key_times) and self.deformer is not None:
                self.U = self.deformer.at_time(t, self.scene.fps)
            else:
                return False
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        self._showing_frames = True
        self._place_markers()
        self._show()
        return True

    def _place_markers(self) -> None:
        for lab, obj in self._marker_of.items():
            p = tuple(float(c) for c in self._marker_world(lab))
            if tuple(obj.position) != p:
                obj.position = p

    # -- prompt --------------------------------------------------------------------------------------
    def _planner(self):
        from creator_nb.pipelines.anima.planner import LLMPlanner, OfflinePlanner
        if self.planner.value == "offline":
            return OfflinePlanner()
        return LLMPlanner(base_url=self.llm_url.value.strip() or None, model=self.llm_model.value.strip() or None)

    def animate(self, prompt: str | None = None, background: bool = False) -> bool:
        """Plan from the prompt (offline or LLM), store the keys, solve the frames into a clip.

        The clip (a :class:`~creator_nb.model.deform_clip.DeformClip`) joins ``scene.clips`` in
        place of the model's earlier one and becomes the clip the timeline plays. With
        ``background=True`` (the button) the work runs in a thread so *Cancel* works.
        """
        from creator_nb.pipelines.anima.planner import PlannerCancelled, animate
        m = self.model
        prompt = self.prompt.value if prompt is None else prompt
        if m is None:
            self._set_status("Open a mesh and label its handles first.", "warn")
            return False
        self._cancel = cancel = threading.Event()      # one per run: a late run sees its own
        self.animate_button.disabled, self.cancel_button.disabled = True, False
        self.progress.value = 0.0
        result = {}

        def progress(fraction, message):
            if cancel.is_set():
                return
            self.progress.value = float(fraction)
            self.progress.description = message[:18]

        def work():
            try:
                plan = animate(m, prompt, self._planner(), fallback=self.fallback.value,
                               progress=progress, cancel=cancel)

                def frame_progress(fraction, message):
                    progress(fraction, message)
                    if cancel.is_set():
                        raise PlannerCancelled("Cancelled while computing frames (the keys are kept).",
                                               "Press Solve clip, or Animate again.")

                clip = solve_clip(m, self.scene.fps, progress=frame_progress, deformer=self.deformer)
                if cancel.is_set():
                    raise PlannerCancelled("Cancelled (the keys are kept).", "Press Solve clip, or Animate again.")
                self._store_clip(clip)
                result["plan"], result["clip"] = plan, clip
                notes = "; ".join(plan.notes)
                self._set_status(f"{plan.source} plan: {len(plan.times)} keys, {clip.n_vertex_frames} frames. "
                                 f"Press play to see it. {notes}", "warn" if "failed" in notes else "ok")
            except CreatorError as exc:
                if not (cancel.is_set() and self._cancel is not cancel):   # a newer run speaks for itself
                    self._set_status("⚠ " + exc.user_message(), "error")
                result["error"] = exc
            finally:
                if self._cancel is cancel:
                    self.animate_button.disabled, self.cancel_button.disabled = False, True
                    self._sync_markers()

        if background:
            self._worker = threading.Thread(target=work, daemon=True, name="creator-nb-anima")
            self._worker.start()
            return True
        work()
        return "plan" in result

    def cancel(self) -> None:
        """Stop the running Animate at once: the buttons come back now, a late plan is dropped."""
        if self.cancel_button.disabled:
            return
        self._cancel.set()
        self.animate_button.disabled, self.cancel_button.disabled = False, True
        self.progress.value = 0.0
        self._set_status("Cancelled: nothing from this run is kept beyond the keys already made.", "info")

    def solve(self) -> bool:
        """Solve every frame of the handles' keys into the model's clip (see :meth:`animate`)."""
        m = self.model
        try:
            clip = solve_clip(m, self.scene.fps, deformer=self.deformer) if m is not None else None
        except CreatorError as exc:
            self._set_status("⚠ " + exc.user_message(), "error")
            return False
        if clip is None:
            self._set_status("Open a mesh first.", "warn")
            return False
        self._store_clip(clip)
        self._set_status(f"Solved {clip.n_vertex_frames} frames into clip {clip.name!r}: press play.", "ok")
        return True

    def _store_clip(self, clip) -> None:
        """Put ``clip`` in the scene in place of the model's earlier solved clip; the timeline plays it."""
        from creator_nb.model.clip import Clip
        from creator_nb.model.deform_clip import DeformClip
        m = self.model
        kept = [c for c in self.scene.clips if not (isinstance(c, DeformClip) and c.drives(m))]
        self.scene.clips = kept + [clip]
        self.scene.clip_index = [c for c in self.scene.clips if isinstance(c, Clip)].index(clip)
        self.show_time(self.scene.current_time)

    # -- display ---------------------------------------------------------------------------------------
    def influence(self) -> np.ndarray:
        """Per-vertex influence of the selected handle (harmonic: 1 on it, 0 on the others), (n,)."""
        h, m = self.handles, self.model
        if h is None or not len(h.b) or self.deformer is None:
            return np.zeros(0 if m is None else m.n_vertices)
        data = self.deformer.data()
        label = self.handle_list.value or h.labels[0]
        ind = np.zeros((len(h.b), 1))
        ind[h.indices(label)] = 1.0
        w = np.zeros(m.n_vertices)
        w[data.b] = ind[:, 0]
        w[data.free] = data._solve_ff(-(data.L_fb @ ind))[:, 0] if len(data.free) else []
        return np.clip(w, 0.0, 1.0)

    def _show(self) -> None:
        m = self.model
        mesh = None if m is None else self.viewport.mesh_of(m)
        if mesh is None or isinstance(mesh, p3.SkinnedMesh):
            return
        U = (self.U if self.U is not None and len(self.U) == m.n_vertices else np.asarray(m.V))
        mode = self.visual.value
        colors = None
        if mode == "influence":
            colors = _colormap(self.influence(), "magma") if self.handles is not None else None
        elif mode == "energy" and self.handles is not None and len(self.handles.b):
            try:
                colors = _colormap(self.deformer.vertex_energy(U), "inferno")
            except CreatorError:
                colors = None
        geo = mesh.geometry
        with mesh.hold_sync():
            if colors is not None:
                geo = p3.BufferGeometry(index=geo.index, attributes={
                    **{k: v for k, v in geo.attributes.items() if k != "color"},
                    "color": p3.BufferAttribute(colors, normalized=False)},
                    morphAttributes=dict(geo.morphAttributes))
                mesh.geometry = geo
            geo.attributes["position"].array = U.astype(np.float32)
            geo.attributes["normal"].array = vertex_normals(U, m.F).astype(np.float32)
            # a new material only when the look changes: one per drag event is a new widget (and
            # shader) each time, which costs the live drag about a third of its round trip
            style = (mode, colors is not None, has_morphs(mesh))
            if getattr(self, "_style", None) != (style, mesh.material):
                mesh.material = self._material(mode, colors is not None)
                if has_morphs(mesh):
                    morph_material(mesh.material)     # the timeline plays its clip as morph targets
                self._style = (style, mesh.material)

    def _material(self, mode, vertex_colors):
        m = self.model
        if mode == "normals":
            return p3.MeshNormalMaterial()
        if vertex_colors:
            return p3.MeshLambertMaterial(vertexColors="VertexColors", color="#ffffff")
        mat = self.viewport._material(m)
        if mode == "wireframe":
            mat.wireframe = True
        return mat

    def shown_vertices(self) -> np.ndarray:
        """The vertex positions the viewport shows for the model (model frame), (n, 3)."""
        m = self.model
        mesh = self.viewport.mesh_of(m)
        return np.asarray(mesh.geometry.attributes["position"].array, dtype=np.float64)
