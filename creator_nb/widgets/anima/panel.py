"""AnimaPanel: open a mesh, pick labelled handles, drag them (live ARAP), keyframes and prompts (ANIMA).

ANIMA (Lean and Setiadi) in the viewport:

* **Open mesh**: a file upload or a path (OBJ, PLY, STL, OFF, GLB), read with
  :func:`creator_nb.load_mesh`, or one of the built-in example meshes by name
  (:data:`EXAMPLE_MESHES`: the ANIMA example person and the sketch examples, made by the
  project, nothing downloaded); its report is shown and repairs are offered, never run
  silently. Its errors also reach the app's status line (``on_status``).
* **Pick**: double-click the mesh (single clicks and drags orbit the view) to pick the
  vertex nearest the click on the picked triangle; with a brush radius above zero, every
  vertex within that distance joins. Or turn *lasso* on and draw around a region in the
  view (:class:`~creator_nb.widgets.view.lasso.LassoTool`): the vertices seen inside it
  are picked (*through* also the hidden ones). Type a label and *Add handle*.
* **Drag**: in the viewport's *edit* mode the handles' markers can be dragged
  (:class:`~creator_nb.widgets.view.drag.DragController`); each move solves ARAP warm started
  from the last (:class:`~creator_nb.model.handles.HandleDeformer`) and the energy is shown.
  The selected handle (in the list, or the marker last clicked) carries a translate
  gizmo (:class:`~creator_nb.widgets.view.gizmo.TranslateGizmo`): its arrows move the handle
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

import threading

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.io.meshes import MESH_FORMATS
from creator_nb.model.handles import Handles
from creator_nb.pipelines.anima.deformer import HandleDeformer, deformer_for
from creator_nb.pipelines.animate.playback import clip_for
from creator_nb.widgets.anima.common import LIVE_ITERATIONS, MARKER_RADIUS, VISUAL_MODES, status_html
from creator_nb.widgets.anima.display import DisplayMixin
from creator_nb.widgets.anima.handles import HandlesMixin
from creator_nb.widgets.anima.picking import PickingMixin
from creator_nb.widgets.anima.playing import PlayingMixin
from creator_nb.widgets.view.drag import DragController
from creator_nb.widgets.view.gizmo import TranslateGizmo
from creator_nb.widgets.view.lasso import LassoTool

__all__ = ["AnimaPanel", "EXAMPLE_MESHES", "example_mesh"]


def _person():
    from creator_nb.pipelines.anima.examples import person_model
    return person_model()


def _sketch(name):
    def make():
        from creator_nb.pipelines.sketch.examples import example_strokes
        from creator_nb.pipelines.sketch.modeling import from_strokes
        return from_strokes(example_strokes(name), name=name)
    return make


#: The meshes the package makes itself, by the name the Open mesh tab offers them under
#: (typed into its path box or chosen from its menu).
EXAMPLE_MESHES = {"person": _person, "bear": _sketch("bear"), "fish": _sketch("fish"), "star": _sketch("star")}


def example_mesh(name: str):
    """The built-in example mesh ``name`` (one of :data:`EXAMPLE_MESHES`), a new ``Model``."""
    from creator_nb.errors import MeshFileError
    key = str(name).strip().lower()
    if key not in EXAMPLE_MESHES:
        raise MeshFileError(f"There is no example mesh called {name!r}.",
                            hint=f"The examples are {', '.join(EXAMPLE_MESHES)}; or give a mesh file's path.")
    return EXAMPLE_MESHES[key]()


class AnimaPanel(PickingMixin, HandlesMixin, PlayingMixin, DisplayMixin, W.VBox):
    """The ANIMA tools for one viewport and its scene.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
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
                                   description="Open mesh", layout=W.Layout(width="130px"),
                                   tooltip="A mesh file from your computer (.obj .ply .stl .off .glb .gltf)")
        self.path = W.Text(placeholder="or a path, or an example: " + ", ".join(EXAMPLE_MESHES),
                           layout=W.Layout(width="240px"))
        self.example = W.Dropdown(options=[("example…", "")] + [(k, k) for k in EXAMPLE_MESHES], value="",
                                  description="", tooltip="Open a built-in example mesh",
                                  layout=W.Layout(width="120px"))
        #: Called with ``(html text, kind)`` for the tab's errors and warnings (the app's status line); None: nobody.
        self.on_status = None
        self.open_button = W.Button(description="Load path", icon="folder-open", layout=W.Layout(width="80px"),
                                    tooltip="Open the mesh file (or the example) named on the left")
        self.repair_button = W.Button(description="Repair…", icon="wrench", layout=W.Layout(width="90px", display="none"),
                                      tooltip="Fill holes, drop degenerate triangles, merge duplicate vertices")
        self.report = W.HTML()
        # -- pick -----------------------------------------------------------------
        self.brush = W.FloatSlider(value=0.0, min=0.0, max=0.3, step=0.01, description="pick size",
                                   tooltip="Brush radius (world units) of the region a pick selects; 0 picks one vertex",
                                   layout=W.Layout(width="230px"))
        self.label = W.Text(placeholder="label, e.g. left hand", layout=W.Layout(width="170px"))
        self.add_button = W.Button(description="Add handle", icon="plus", layout=W.Layout(width="110px"),
                                     tooltip="Make the picked vertices a handle with the label typed on the left")
        self.clear_button = W.Button(description="Clear pick", icon="times", layout=W.Layout(width="100px"),
                                       tooltip="Forget the picked vertices")
        self.handle_list = W.Select(options=[], rows=5, layout=W.Layout(width="220px"))
        self.remove_button = W.Button(description="Remove handle", icon="trash", layout=W.Layout(width="90px"),
                                        tooltip="Remove the handle chosen in the list")
        self.reset_button = W.Button(description="Reset handles", icon="undo", layout=W.Layout(width="100px"),
                                       tooltip="Put every handle back: the mesh in its rest pose, as opened")
        # -- view -----------------------------------------------------------------
        self.visual = W.Dropdown(options=[("colours" if m == "texture" else "stretch (ARAP energy)" if m == "energy" else m, m) for m in VISUAL_MODES],
                                 value="texture", description="show", tooltip="What the mesh shows: its colours, normals, handle influence, wireframe, or the ARAP energy per vertex",
                                 layout=W.Layout(width="190px"))
        self.arap_mode = W.Dropdown(options=[("careful (ARAP, iterative)", "iterative"), ("quick (ARAP, linear)", "linear")], value=mode,
                                    description="bending", tooltip="How the mesh bends when you drag a handle: as-rigid-as-possible (Sorkine and Alexa), solved iteratively (careful) or in one linear step (quick)",
                                    layout=W.Layout(width="170px"))
        self.energy = W.HTML("<span class='anima-energy'>energy: –</span>",
                             tooltip="Stretch: the ARAP energy, how far the mesh is bent away from its rest shape")
        # -- keys and prompt --------------------------------------------------------
        self.key_button = W.Button(description="Keep this pose", icon="key", layout=W.Layout(width="90px"),
                                   tooltip="Set a key: store the handles' positions at the scene's current time")
        self.solve_button = W.Button(description="Make the clip", icon="film", layout=W.Layout(width="100px"),
                                     tooltip="Solve every frame between the keys into a clip the timeline plays (ARAP per frame)")
        self.keys_info = W.HTML()
        self.prompt = W.Textarea(placeholder="make the model's hands clap while having his left leg move "
                                             "forward and right leg move backwards",
                                 layout=W.Layout(width="420px", height="54px"))
        self.planner = W.Dropdown(options=[("offline", "offline"), ("LLM (OpenAI-compatible)", "llm")],
                                  value="offline", description="helper", layout=W.Layout(width="260px"),
                                    tooltip="Who turns your words into keyframes: built-in rules (offline) or a language model server (ANIMA's planner)")
        self.fallback = W.Checkbox(value=True, description="if the server fails, use built-in rules", indent=False,
                                  tooltip="Fall back to the offline planner when the language model server does not answer")
        self.llm_url = W.Text(placeholder="server: $OPENAI_BASE_URL", layout=W.Layout(width="230px"),
                              tooltip="Base URL of an OpenAI-compatible server (empty: OPENAI_BASE_URL)")
        self.llm_model = W.Text(placeholder="model: $CREATOR_NB_LLM_MODEL", layout=W.Layout(width="200px"),
                                tooltip="Model name (empty: CREATOR_NB_LLM_MODEL, else gpt-4.1)")
        self.animate_button = W.Button(description="Act it out", icon="magic", button_style="primary",
                                       layout=W.Layout(width="100px"),
                                       tooltip="Turn the words above into an animation of the labelled handles (ANIMA)")
        self.cancel_button = W.Button(description="Cancel", icon="stop", disabled=True, layout=W.Layout(width="90px"),
                                      tooltip="Stop making the animation")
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
        self.example.add_class("anima-example")
        self.example.observe(self._on_example, "value")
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
            row(self.upload, self.path, self.open_button, self.example, self.repair_button), self.report,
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
        import html
        self.status_text = text
        self.status.value = status_html(text, kind)
        if self.on_status is not None and kind in ("error", "warn"):
            self.on_status(("⚠ " if not text.startswith("⚠") else "") + html.escape(text), kind)

    # -- built-in examples ----------------------------------------------------------
    def _on_example(self, change) -> None:
        if change["new"]:
            self.open_example(change["new"])
            self.example.value = ""

    def open_example(self, name: str) -> bool:
        """Open the built-in example mesh ``name`` (:data:`EXAMPLE_MESHES`) as the scene's model."""
        return self._open_model(example_mesh, name)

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
        (:meth:`LassoTool.handle <creator_nb.widgets.view.lasso.LassoTool.handle>`).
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
                self._set_status("Type the path of a mesh file (or an example's name: "
                                 f"{', '.join(EXAMPLE_MESHES)}), or use Open mesh.", "warn")
                return False
            if path.lower() in EXAMPLE_MESHES:
                return self.open_example(path)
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

