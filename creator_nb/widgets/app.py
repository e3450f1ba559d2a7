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
from creator_nb.widgets.sides import sides_dropdown
from creator_nb.widgets.sketch.canvas import SketchCanvas
from creator_nb.widgets.view.viewport import Viewport

__all__ = ["CreatorApp", "DETAIL_LEVELS"]

#: Unexpected errors (bugs, not bad input) go here with their traceback, for bug reports;
#: the user sees a friendly status line. A child of the package logger "creator_nb".
log = logging.getLogger(__name__)

#: The detail menu: label -> approximate vertex count of the model.
DETAIL_LEVELS = {"coarse (1k)": 1000, "normal (3k)": 3000, "fine (10k)": 10000, "very fine (50k)": 50000}


#: The app's style sheet (an HTML widget of the app carries it, so JupyterLab and Voila both get it;
#: it only touches elements inside ``.creator-app``). Whole words on every control: buttons,
#: menus, labels and tab titles take the width their text needs and rows wrap instead of
#: cutting a label to "Rest po…"; the status line wraps; the two columns (tools | 3-D view and
#: timeline) stay side by side and only stack in a container narrower than a 1024 px window's
#: notebook cell (a phone).
APP_CSS = """<style>
.creator-app .widget-hbox { flex-wrap: wrap; }
.creator-app .creator-panes { flex-wrap: nowrap; }
.creator-app .jupyter-button, .creator-app .widget-button, .creator-app .widget-toggle-button,
.creator-app .widget-upload {
  width: auto !important; min-width: max-content; max-width: 100%; }
.creator-app .widget-toggle-buttons { width: auto !important; flex-wrap: wrap; }
.creator-app .widget-toggle-buttons .widget-toggle-button { width: auto !important; min-width: max-content; }
.creator-app .widget-dropdown { width: auto !important; max-width: 100%; }
.creator-app .widget-dropdown > select { flex: 0 1 auto; width: auto; min-width: 0; }
.creator-app .widget-inline-hbox > .widget-label {
  width: auto !important; min-width: 0; max-width: none; overflow: visible; padding-right: 4px; }
.creator-app .widget-inline-hbox > .widget-label:empty { display: none; }
.creator-app .widget-checkbox { width: auto !important; }
.creator-app .widget-checkbox > .widget-label { width: auto !important; overflow: visible; }
.creator-app .widget-html, .creator-app .widget-html-content { white-space: normal; height: auto; }
.creator-app .creator-status { flex: 1 1 0px; min-width: 0; }
.creator-app .creator-progress[style*="visibility: hidden"] { display: none; }
.creator-app .creator-right { position: relative; }
.creator-app .creator-right > .widget-vbox:first-child > .widget-hbox:first-child > .widget-html:has(.creator-viewport-info) {
  position: absolute; top: 38px; right: 8px; z-index: 10; pointer-events: none; margin: 0;
  padding: 0 4px; background: rgba(255, 255, 255, 0.7); border-radius: 3px; font-size: 11px; }
.creator-app .creator-timeline .widget-text { width: auto !important; }
.creator-app .creator-timeline .widget-text input { width: 4em; flex: 0 0 auto; }
.creator-app .creator-status .widget-html-content { white-space: normal; overflow-wrap: anywhere; }
.creator-app .creator-inputs > .lm-TabBar, .creator-app .creator-inputs > .p-TabBar {
  min-height: max-content; overflow: visible; }
.creator-app .creator-inputs > .lm-TabBar .lm-TabBar-content { flex-wrap: wrap; min-width: 0; }
.creator-app .creator-inputs > .lm-TabBar .lm-TabBar-tab {
  flex: 0 0 auto; min-width: max-content; max-width: none; }
.creator-app .creator-inputs > .lm-TabBar .lm-TabBar-tabLabel { overflow: visible; text-overflow: clip; }
.creator-app .creator-inputs > .widget-tab-contents, .creator-app .creator-inputs > .lm-StackedPanel {
  min-height: 480px; overflow-x: auto; }
.creator-app .creator-inputs { overflow-anchor: none; }
@container creator-app (max-width: 760px) {
  .creator-app .creator-panes { flex-wrap: wrap !important; }
  .creator-app .creator-right { width: auto !important; }
}
.creator-app { container: creator-app / inline-size; }
</style>"""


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
                                 layout=W.Layout(width="210px"),
                                 tooltip="How many points (vertices) the model is made of: more is smoother, slower")
        self.inflation = W.Dropdown(options=[("round", "circular"), ("evenly round", "circular-global"),
                                             ("pointy", "linear")],
                                    value="circular", description="shape", layout=W.Layout(width="290px"),
                                    tooltip="How the drawing is puffed up: round (circular inflation, local "
                                            "radius: thicker where the drawing is wider), evenly round "
                                            "(MagicToon: circular, one radius), pointy (CREATOR: linear in the "
                                            "distance to the outline)")
        self.thickness = W.FloatSlider(value=1.0, min=0.2, max=1.5, step=0.05, description="thickness",
                                       layout=W.Layout(width="260px"), tooltip="How fat the model is")
        self.holes = W.Checkbox(value=False, description="loops inside make holes", indent=False,
                                tooltip="Inner closed loops cut holes through the model (CREATOR's contour by "
                                        "winding number); off: they are drawn on it")
        # what a model's sides show (creator_nb.widgets.sides, shared with From photo); kept in model.meta["options"]
        self.sides = sides_dropdown()
        self.example = W.Dropdown(options=["(example)"] + sorted(EXAMPLES), value="(example)",
                                  layout=W.Layout(width="120px"), tooltip="Load a built-in drawing")
        self.progress = W.FloatProgress(value=0.0, min=0.0, max=1.0, description="",
                                        layout=W.Layout(width="160px", visibility="hidden"))
        self.progress.add_class("creator-progress")
        self.status_line = W.HTML()
        self.status_line.add_class("creator-status")
        self.files = SceneFiles(self.scene, self._set_status, on_opened=self._on_opened)
        self.file_name, self.save_button = self.files.file_name, self.files.save_button
        self.open_upload, self.export_button = self.files.open_upload, self.files.export_button
        self.make_button.on_click(lambda _: self.make_3d())
        self.example.observe(self._on_example, "value")
        self._set_status("Draw a closed outline (or pick an example), then press <b>Make 3D</b>.")
        row = dict(layout=W.Layout(flex_flow="row wrap", align_items="center"))
        controls = W.VBox([W.HBox([self.make_button, self.undo_make_button, self.example], **row),
                           W.HBox([self.detail, self.inflation, self.thickness, self.holes, self.sides], **row),
                           W.HBox(self.files.widgets, **row)])
        controls.add_class("creator-controls")
        status = W.HBox([self.progress, self.status_line], layout=W.Layout(align_items="center"))
        from creator_nb.widgets.timeline import Timeline
        self.timeline = Timeline(self.scene, self.viewport)   # animation: play, scrub, keys
        self.timeline.add_class("creator-app-timeline")
        # recording handle drags while playing: the Open mesh tab's live shape, if that tab was built
        self.timeline.live_shape = lambda m: (
            p.U if (p := self._built.get("Open mesh")) is not None and p.model is m else None)
        # the 3-D view and the timeline: one column that keeps its size beside the tools
        self.right = W.VBox([self.viewport, self.timeline])
        self.right.add_class("creator-right")
        # the input tabs; every tab but the drawing is built when it is first opened (or asked for)
        self._built: dict[str, W.Widget] = {}
        self.inputs = W.Tab(children=[self.sketch] + [self._slot(t) for t in self.LAZY_TABS])
        for i, title in enumerate(["Sketch", *self.LAZY_TABS]):
            self.inputs.set_title(i, title)
        self.inputs.add_class("creator-inputs")
        self.inputs.observe(self._on_tab, "selected_index")
        self.scene.observe(lambda c: self._show_undo_make(), "models")
        # the tools: what to press, what happened, then the tabs
        self.left = W.VBox([controls, status, self.inputs])
        self.left.add_class("creator-left")
        super().__init__([W.HTML(APP_CSS, layout=W.Layout(display="none")), self._panes(self.left, self.right)],
                         **kwargs)
        self.add_class("creator-app")

    # -- layout ----------------------------------------------------------------
    #: The drawing pane never gets narrower than this (px); below it (a phone), the 3-D view goes under.
    MIN_SKETCH_WIDTH = 300
    #: Tab borders and padding around the drawing (px).
    TAB_CHROME = 34
    #: The drawing's toolbar on one row (px); the pane grows to this where there is room.
    TOOLBAR_WIDTH = 650

    def _panes(self, left: W.Widget, right: W.Widget) -> W.Box:
        """The tools (buttons, status line, input tabs) on the left, the 3-D view and the timeline on the
        right, side by side, both starting at the app's top (so the timeline fits a 768 px high window).

        The two columns never wrap while the tools get at least :attr:`MIN_SKETCH_WIDTH` px
        (a 1024 px window, in JupyterLab or Voila): the right column keeps its size, the left
        one takes the rest and its drawing canvas scales down with it (ipycanvas maps pointer
        positions back to canvas pixels, so strokes land where they are drawn). A panel that
        grows (the photo preview, the animation sliders) grows the left column downwards, never
        pushing the 3-D view away. Narrower than that (a phone), the CSS in :data:`APP_CSS`
        lets the 3-D view go under the tools.
        """
        w = self.scene.canvas_width
        canvas = self.sketch.canvas.layout
        canvas.width, canvas.height, canvas.max_width = "100%", "auto", f"{w}px"
        left.layout = W.Layout(flex="1 1 0px", min_width=f"{self.MIN_SKETCH_WIDTH}px",
                               max_width=f"{max(w, self.TOOLBAR_WIDTH) + self.TAB_CHROME}px",
                               margin="0 12px 8px 0")
        view = self.viewport.renderer.width
        right.layout = W.Layout(flex="0 0 auto", width=f"{view + 4}px", max_width="100%", margin="0 0 8px 0")
        panes = W.Box([left, right], layout=W.Layout(display="flex", flex_flow="row nowrap",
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

    # -- lazy tabs ------------------------------------------------------------
    #: The tabs after *Sketch*, in order: each is built the first time it is opened, or the first
    #: time code asks for its panel (``app.rig_panel``), so a page starts with a quarter of the
    #: widgets (a classroom's Voila server starts a kernel per student). The panel object is made
    #: then, whole: panels that gain controls need nothing here.
    LAZY_TABS = ("From photo", "Open mesh", "Rig", "Animate", "In a photo")

    def _slot(self, title: str) -> W.Box:
        """The tab's box: it holds a placeholder until the tab's panel is built, then the panel.

        The Tab widget's children never change (replacing one makes the browser's tab bar move its
        selection, and the page jump); only the box's content does."""
        hint = W.HTML(f"<i>Opening {html.escape(title)}…</i>")
        hint.add_class("creator-tab-placeholder")
        box = W.VBox([hint])
        box.add_class("creator-tab-slot")
        return box

    def _panel(self, title: str):
        """The panel of tab ``title``, built (and put into its tab) if it was not yet."""
        if title in self._built:
            return self._built[title]
        build = {"From photo": self._build_photo, "Open mesh": self._build_anima, "Rig": self._build_rig,
                 "Animate": self._build_animate, "In a photo": self._build_ar}[title]
        self._built[title] = None         # a builder that asks for its own tab gets None, not a loop
        panel = build()
        self._built[title] = panel
        slot = self.inputs.children[1 + self.LAZY_TABS.index(title)]
        slot.children = (panel if panel is not None else W.HTML("This part is not installed."),)
        self._on_tab_shown(self._tab_title(self.inputs.selected_index))
        return panel

    def _tab_title(self, index):
        return self.inputs.get_title(index) if index is not None and 0 <= index < len(self.inputs.children) else None

    def _on_tab(self, change) -> None:
        title = self._tab_title(change["new"])
        if title in self.LAZY_TABS and title not in self._built:
            self._panel(title)            # calls _on_tab_shown once it is in place
        else:
            self._on_tab_shown(title)

    def _on_tab_shown(self, title) -> None:
        """What the open tab changes in the 3-D view (only for the panels already built)."""
        photo, anima, rig = (self._built.get(t) for t in ("From photo", "Open mesh", "Rig"))
        if self.__dict__.get("_region_picker") is not None:
            self._region_picker.layout.display = "flex" if title == "From photo" else "none"
        if anima is not None:
            anima.active = title == "Open mesh"      # its picks only while its tab is open
        if rig is not None:
            if title == "Rig":
                rig.start_placing()
            else:   # on the Sketch tab clicks on the model must not place joints; on the photo they may
                rig.placing.value = rig.placing.value and title == "From photo"

    @property
    def photo(self):
        """The *From photo* panel (MagicToon), or None when its dependencies are missing."""
        return self._panel("From photo")

    @property
    def region_picker(self):
        """Merging photo regions by double-clicking their models; shown while the photo tab is open."""
        self._panel("From photo")
        return self.__dict__.get("_region_picker")

    @property
    def anima(self):
        """The *Open mesh* panel (ANIMA: handles, ARAP, prompts)."""
        return self._panel("Open mesh")

    @property
    def rig_panel(self):
        """The *Rig* panel."""
        return self._panel("Rig")

    @property
    def animate_panel(self):
        """The *Animate* panel (two endpoints, motion paths)."""
        return self._panel("Animate")

    @property
    def ar_view(self):
        """The *In a photo* panel (CREATOR's AR plane, MagicToon's copies)."""
        return self._panel("In a photo")

    def _build_photo(self):
        try:
            from creator_nb.widgets.photo.panel import PhotoPanel
        except ImportError:
            return None
        from creator_nb.widgets.photo.region_picker import RegionPicker
        panel = PhotoPanel(self.scene)
        panel.on_replace = self._replaced   # its photos and merges are undone like Make 3D
        # merging regions by double-clicking their models (single clicks orbit the view)
        self._region_picker = RegionPicker(self.viewport, panel, event="dblclick")
        self._region_picker.layout.display = "none"
        self.right.children = tuple(self.right.children) + (self._region_picker,)
        return panel

    def _build_anima(self):
        from creator_nb.widgets.anima import AnimaPanel
        panel = AnimaPanel(self.viewport)
        panel.on_replace = self._replaced   # opening a mesh is undone like Make 3D
        panel.on_status = self._set_status  # its errors show in the app's status line too
        panel.active = False                # until its tab is shown (_on_tab_shown)
        return panel

    def _build_rig(self):
        from creator_nb.widgets.rig.panel import RigPanel
        return RigPanel(self.scene, self.viewport, photo=self.photo, say=self._set_status,
                        progress=self._on_rig_progress)

    def _build_animate(self):
        from creator_nb.widgets.animate.panel import AnimatePanel
        panel = AnimatePanel(self.scene, self.viewport, self.timeline)
        panel.motions.progress = self._on_rig_progress   # moves, motion files, video: the progress bar
        return panel

    def _build_ar(self):
        """Models placed in a photo of a real place (CREATOR's AR plane, MagicToon's copies)."""
        from creator_nb.widgets.ar import ARView
        return ARView(self.scene, width=self.AR_WIDTH, upload=True, viewport=self.viewport)  # walks shown in 3-D too

    #: The photo view's width (px) in the *In a photo* tab: it fits the tools' column at 1024 px.
    AR_WIDTH = 400

    def _on_rig_progress(self, fraction, step) -> None:
        self.progress.layout.visibility = "hidden" if fraction is None else "visible"
        if fraction is not None:
            self._on_progress(fraction, step)

    # -- tabs -----------------------------------------------------------------
    def _tab_panel(self, index):
        title = self._tab_title(index)
        if title is None:
            return None
        return self.sketch if title == "Sketch" else self._panel(title)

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
