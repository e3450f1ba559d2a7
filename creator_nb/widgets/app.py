"""CreatorApp: sketch on the left, the 3-D model on the right, one scene behind both."""
from __future__ import annotations

import html
import logging
import re
import time

import ipywidgets as W

from creator_nb.errors import CreatorError
from creator_nb.pipelines.sketch.examples import EXAMPLES, example_strokes
from creator_nb.pipelines.sketch.modeling import from_strokes
from creator_nb.model.scene import Scene
from creator_nb.widgets.files import SceneFiles
from creator_nb.widgets.sketch.canvas import SketchCanvas
from creator_nb.widgets.view.viewport import Viewport

__all__ = ["CreatorApp", "DETAIL_LEVELS"]

#: Unexpected errors (bugs, not bad input) go here with their traceback, for bug reports;
#: the user sees a friendly status line. A child of the package logger "creator_nb".
log = logging.getLogger(__name__)

#: The detail menu: label -> approximate vertex count of the model.
DETAIL_LEVELS = {"coarse (1k)": 1000, "normal (3k)": 3000, "fine (10k)": 10000, "very fine (50k)": 50000}


class CreatorApp(W.VBox):
    """The creator_nb app: draw, press *Make 3D*, look at the model.

    Parameters
    ----------
    scene : Scene, optional
        The scene to work on (a new one by default). Everything the app shows
        lives there: ``app.scene.strokes``, ``app.scene.models``.
    """

    def __init__(self, scene: Scene | None = None, **kwargs):
        self.scene = scene if scene is not None else Scene()
        self.sketch = SketchCanvas(self.scene)
        self.viewport = Viewport(self.scene, width=self.scene.canvas_height,
                                 height=self.scene.canvas_height)
        self.make_button = W.Button(description="Make 3D", icon="cube", button_style="primary",
                                    tooltip="Turn the drawing into a 3-D model",
                                    layout=W.Layout(width="120px"))
        self.make_button.add_class("creator-make3d")
        self.undo_make_button = W.Button(description="Undo Make 3D", icon="undo", layout=W.Layout(
            width="auto", display="none"), tooltip="Bring back the model (rig, clips) before the last Make 3D")
        self.undo_make_button.add_class("creator-undo-make3d")
        self.undo_make_button.on_click(lambda _: self.undo_make_3d())
        self._remakes = []   # creator_nb.pipelines.remake.Remake records, the last Make 3D last
        self.detail = W.Dropdown(options=list(DETAIL_LEVELS), value="normal (3k)", description="detail",
                                 layout=W.Layout(width="210px"))
        self.inflation = W.Dropdown(options=[("round (local radius)", "circular"),
                                             ("round (MagicToon, one radius)", "circular-global"),
                                             ("pointed (CREATOR, linear)", "linear")],
                                    value="circular", description="shape", layout=W.Layout(width="290px"))
        self.thickness = W.FloatSlider(value=1.0, min=0.2, max=1.5, step=0.05, description="thickness",
                                       layout=W.Layout(width="260px"))
        self.holes = W.Checkbox(value=False, description="inner loops cut holes", indent=False)
        # what a model's sides show (creator_nb.pipelines.sketch.modeling.SIDES); kept in model.meta["options"]
        self.sides = W.Dropdown(options=[("sides: fill colour", "fill"), ("sides: outline rim", "outline"),
                                         ("sides: the drawing, paper too", "drawing")],
                                value="fill", layout=W.Layout(width="210px"),
                                tooltip="What the model's sides show beyond the drawing")
        self.sides.add_class("creator-sides")
        self.example = W.Dropdown(options=["(example)"] + sorted(EXAMPLES), value="(example)",
                                  layout=W.Layout(width="120px"), tooltip="Load a built-in drawing")
        self.progress = W.FloatProgress(value=0.0, min=0.0, max=1.0, description="",
                                        layout=W.Layout(width="160px", visibility="hidden"))
        self.status_line = W.HTML()
        self.status_line.add_class("creator-status")
        self.files = SceneFiles(self.scene, self._set_status, on_opened=self._on_opened)
        self.file_name, self.save_button = self.files.file_name, self.files.save_button
        self.open_upload, self.export_button = self.files.open_upload, self.files.export_button
        self.make_button.on_click(lambda _: self.make_3d())
        self.example.observe(self._on_example, "value")
        self._set_status("Draw a closed outline (or pick an example), then press <b>Make 3D</b>.")
        self.inputs = W.Tab(children=[self.sketch])
        self.inputs.set_title(0, "Sketch")
        self.region_picker = None
        self._add_photo_tab()
        self._add_anima_tab()
        self._add_rig_tab()
        self._add_ar_tab()
        controls = W.HBox([self.make_button, self.undo_make_button,
                           self.detail, self.inflation, self.thickness, self.holes, self.sides,
                           self.example, *self.files.widgets],
                          layout=W.Layout(flex_flow="row wrap", align_items="center"))
        from creator_nb.widgets.animate.panel import AnimatePanel
        from creator_nb.widgets.timeline import Timeline
        self.timeline = Timeline(self.scene, self.viewport)   # animation: play, scrub, keys
        self.timeline.live_shape = lambda m: self.anima.U if self.anima.model is m else None   # recording handle drags
        self.animate_panel = AnimatePanel(self.scene, self.viewport, self.timeline)  # two endpoints, paths
        self.animate_panel.motions.progress = self._on_rig_progress   # moves, motion files, video: the progress bar
        right = W.VBox([self.viewport] + ([self.region_picker] if self.region_picker else [])
                       + [self.timeline, self.animate_panel])
        self.scene.observe(lambda c: self._show_undo_make(), "models")
        super().__init__([controls, self._panes(self.inputs, right),
                          W.HBox([self.progress, self.status_line], layout=W.Layout(align_items="center"))],
                         **kwargs)
        self.add_class("creator-app")

    # -- layout ----------------------------------------------------------------
    #: Below this width (px) of the drawing pane, the 3-D view moves under the drawing.
    SIDE_BY_SIDE_WIDTH = 420
    #: The drawing pane never gets narrower than this (px).
    MIN_SKETCH_WIDTH = 300
    #: Tab borders and padding around the drawing (px).
    TAB_CHROME = 34
    #: The drawing's toolbar on one row (px); the pane grows to this where there is room.
    TOOLBAR_WIDTH = 650

    def _panes(self, left: W.Widget, right: W.Widget) -> W.Box:
        """The input tabs and the 3-D view side by side where the cell is wide enough, else stacked.

        The drawing canvas scales down with its pane (ipycanvas maps pointer
        positions back to canvas pixels, so strokes land where they are drawn);
        the 3-D view keeps its size and moves under the drawing when both do not
        fit, so nothing is cut off in a narrow notebook cell or in Voila.
        """
        w = self.scene.canvas_width
        canvas = self.sketch.canvas.layout
        canvas.width, canvas.height, canvas.max_width = "100%", "auto", f"{w}px"
        left.layout = W.Layout(flex=f"1 1 {min(w + self.TAB_CHROME, self.SIDE_BY_SIDE_WIDTH)}px",
                               min_width=f"{self.MIN_SKETCH_WIDTH}px",
                               max_width=f"{max(w, self.TOOLBAR_WIDTH) + self.TAB_CHROME}px",
                               margin="0 12px 8px 0")
        right.layout = W.Layout(flex="0 0 auto", max_width="100%", margin="0 0 8px 0")
        panes = W.Box([left, right], layout=W.Layout(display="flex", flex_flow="row wrap",
                                                      align_items="flex-start", width="100%"))
        panes.add_class("creator-panes")
        return panes

    @classmethod
    def with_example(cls, name: str = "bear", make: bool = False) -> "CreatorApp":
        """An app whose scene holds a built-in example drawing (optionally already made 3D)."""
        app = cls()
        app.scene.set_strokes(example_strokes(name))
        if make:
            app.make_3d()
        return app

    # -- photo path (MagicToon), when available ------------------------------
    def _add_photo_tab(self) -> None:
        try:
            from creator_nb.widgets.photo.panel import PhotoPanel
        except ImportError:
            self.photo = None
            return
        from creator_nb.widgets.photo.region_picker import RegionPicker
        self.photo = PhotoPanel(self.scene)
        self.photo.on_replace = self._replaced   # its photos and merges are undone like Make 3D
        self._add_tab("From photo", self.photo)
        # merging regions by double-clicking their models (single clicks orbit the view);
        # shown while the photo tab is open
        self.region_picker = RegionPicker(self.viewport, self.photo, event="dblclick")
        self.region_picker.layout.display = "none"

        def on_tab(change):
            self.region_picker.layout.display = "flex" if self._tab_panel(change["new"]) is self.photo else "none"

        self.inputs.observe(on_tab, "selected_index")

    # -- imported meshes (ANIMA): handles, ARAP, prompts ----------------------
    def _add_anima_tab(self) -> None:
        from creator_nb.widgets.anima import AnimaPanel
        self.anima = AnimaPanel(self.viewport)
        self.anima.on_replace = self._replaced   # opening a mesh is undone like Make 3D
        self.anima.on_status = self._set_status  # its errors show in the app's status line too
        self._add_tab("Open mesh", self.anima)
        self.anima.active = self.selected_panel is self.anima   # its picks only while its tab is open
        self.inputs.observe(lambda c: setattr(self.anima, "active", self._tab_panel(c["new"]) is self.anima),
                            "selected_index")

    # -- rig step (after Make 3D / From photo) ---------------------------------
    def _add_rig_tab(self) -> None:
        from creator_nb.widgets.rig.panel import RigPanel
        self.rig_panel = RigPanel(self.scene, self.viewport, photo=self.photo, say=self._set_status,
                                  progress=self._on_rig_progress)
        self._add_tab("Rig", self.rig_panel)

        def on_tab(change):
            panel = self._tab_panel(change["new"])
            if panel is self.rig_panel:
                self.rig_panel.start_placing()
            else:   # on the Sketch tab clicks on the model must not place joints; on the photo they may
                self.rig_panel.placing.value = self.rig_panel.placing.value and panel is self.photo

        self.inputs.observe(on_tab, "selected_index")

    def _on_rig_progress(self, fraction, step) -> None:
        self.progress.layout.visibility = "hidden" if fraction is None else "visible"
        if fraction is not None:
            self._on_progress(fraction, step)

    def _add_ar_tab(self) -> None:
        """Models placed in a photo of a real place (CREATOR's AR plane, MagicToon's copies)."""
        from creator_nb.widgets.ar import ARView
        self.ar_view = ARView(self.scene, width=520, upload=True, viewport=self.viewport)  # walks shown in 3-D too
        self._add_tab("In a photo", self.ar_view)

    # -- tabs -----------------------------------------------------------------
    def _add_tab(self, title: str, panel) -> None:
        self.inputs.children = tuple(self.inputs.children) + (panel,)
        self.inputs.set_title(len(self.inputs.children) - 1, title)

    def _tab_panel(self, index):
        children = self.inputs.children
        return children[index] if index is not None and 0 <= index < len(children) else None

    @property
    def tab_titles(self) -> list[str]:
        """The input tabs' titles, in order."""
        return [self.inputs.get_title(i) for i in range(len(self.inputs.children))]

    @property
    def selected_panel(self):
        """The panel of the open input tab."""
        return self._tab_panel(self.inputs.selected_index)

    def show_tab(self, title: str) -> None:
        """Open the input tab called ``title`` (e.g. ``"Rig"``)."""
        try:
            self.inputs.selected_index = self.tab_titles.index(title)
        except ValueError:
            raise ValueError(f"no tab {title!r}; the tabs are {self.tab_titles}") from None

    # -- status -------------------------------------------------------------
    @property
    def status(self) -> str:
        """The status line as plain text."""
        return getattr(self, "_status_text", "")

    def _set_status(self, text: str, kind: str = "info") -> None:
        color = {"info": "#333", "ok": "#1b7f3b", "error": "#b00020", "warn": "#8a5a00"}[kind]
        self._status_text = html.unescape(re.sub(r"<[^>]*>", "", text))   # tags (and a download link's data) out
        self.status_line.value = f"<span style='color:{color}' data-kind='{kind}'>{text}</span>"

    def _on_progress(self, fraction: float, step: str) -> None:
        self.progress.value = float(fraction)
        self.progress.description = step

    def _on_example(self, change) -> None:
        if change["new"] in EXAMPLES:
            self.scene.set_strokes(example_strokes(change["new"]))
            self._set_status(f"Loaded the {change['new']} example (undo brings your drawing back). "
                             "Press <b>Make 3D</b>.")
            self.example.value = "(example)"

    # -- files (widgets/files.py) -----------------------------------------------
    def save_scene(self, path=None) -> bool:
        """Save the scene (drawing and models) to ``path`` (default: the file name box)."""
        return self.files.save_scene(path)

    def export_glb(self, path=None) -> bool:
        """Write the scene's models, rigs and clips as binary glTF to ``path`` (default: from the file name)."""
        return self.files.export_glb(path)

    def open_scene(self, path, name=None) -> bool:
        """Open a scene file into this app (undo brings the previous drawing back)."""
        return self.files.open_scene(path, name)

    def _on_opened(self) -> None:
        self._remakes = []   # Make 3D is undone within one scene, not across a file
        self._show_undo_make()

    # -- the action ------------------------------------------------------------
    def make_3d(self) -> bool:
        """Build the model from the scene's strokes and show it.

        Returns
        -------
        bool
            True when a model was made; on bad input the status line says what
            is wrong and the drawing stays as it was.
        """
        self.progress.layout.visibility = "visible"
        self.progress.value = 0.0
        self.make_button.disabled = True
        self.scene.busy = True
        self._set_status("Making the model…")
        t0 = time.perf_counter()
        try:
            model = from_strokes(self.scene.strokes, image=self.sketch.image(),
                                 target_vertices=DETAIL_LEVELS[self.detail.value],
                                 inflation=self.inflation.value, thickness=self.thickness.value,
                                 holes=self.holes.value, sides=self.sides.value,
                                 progress=self._on_progress)
        except CreatorError as exc:
            self._set_status("⚠ " + html.escape(exc.user_message()), "error")
            self.sketch.mark(exc.where)   # circle the place the error points at
            return False
        except Exception as exc:  # never a traceback in the UI; log it for a bug report
            log.exception("Make 3D failed unexpectedly on %d strokes (detail %r, shape %r, thickness %s)",
                          len(self.scene.strokes), self.detail.value, self.inflation.value,
                          self.thickness.value)
            self._set_status("⚠ Something went wrong while making the model "
                             f"({html.escape(type(exc).__name__)}). Your drawing is kept; "
                             "try redrawing the outline.", "error")
            return False
        finally:
            self.make_button.disabled = False
            self.scene.busy = False
            self.progress.layout.visibility = "hidden"
        # the replaced model's rig and clips carry over to the new one (creator_nb.pipelines.remake); undoable
        from creator_nb.pipelines.remake import replace_models
        record = replace_models(self.scene, model)
        self._remember(record)
        self.sketch.mark(None)
        ms = (time.perf_counter() - t0) * 1000
        warn = model.meta.get("warnings") or []
        note = f" Note: {html.escape('; '.join(warn))}." if warn else ""
        if record.describe():
            note += " " + html.escape(record.describe())
        self._set_status(f"Made a model with {model.n_vertices:,} vertices and {model.n_faces:,} "
                         f"triangles in {ms:.0f} ms. Drag in the 3-D view to turn it.{note}",
                         "warn" if warn else "ok")
        return True

    def _remember(self, record) -> None:
        """Keep a step that replaced the models (Make 3D, From photo, Open mesh) for its undo."""
        from creator_nb.pipelines.remake import UNDO_DEPTH
        if record.models:
            self._remakes = (self._remakes + [record])[-UNDO_DEPTH:]
        self._show_undo_make()

    def _replaced(self, record) -> None:
        """A tab replaced the scene's models (From photo, Open mesh): undoable, said in the status line."""
        self._remember(record)
        if record.describe():
            self._set_status(f"{html.escape(record.action)}: {html.escape(record.describe())}",
                             "warn" if record.detached or record.joints_dropped else "ok")

    def _show_undo_make(self) -> None:
        from creator_nb.pipelines.remake import can_undo_remake
        ok = bool(self._remakes) and can_undo_remake(self.scene, self._remakes[-1])
        self.undo_make_button.layout.display = None if ok else "none"
        if ok:
            self.undo_make_button.description = f"Undo {self._remakes[-1].action}"

    def undo_make_3d(self) -> bool:
        """Bring back the models (with their rigs and clips) the last *Make 3D* (or photo, or
        opened mesh) replaced."""
        from creator_nb.pipelines.remake import undo_remake
        if not self._remakes:
            self._set_status("There is no Make 3D to undo (nor a photo or an opened mesh).", "warn")
            return False
        record = self._remakes[-1]
        try:
            undo_remake(self.scene, record)
        except CreatorError as exc:
            self._set_status("⚠ " + html.escape(exc.user_message()), "error")
            return False
        self._remakes.pop()
        self._show_undo_make()
        names = ", ".join(m.name for m in record.models)
        self._set_status(f"Brought back the previous model ({html.escape(names)}) and its clips' "
                         "targets.", "ok")
        return True
