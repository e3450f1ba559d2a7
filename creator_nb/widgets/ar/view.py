"""The AR view: the scene's models standing in a photo (pythreejs), placed by clicking on its plane.

A view of ``scene.ar`` (:class:`creator_nb.model.placement.ARScene`), which holds everything it
shows: the photo and its depth (``ar.plane``), the placements and copies, each one's walk, the path
being drawn, and whether the walks play. The view keeps none of it: its pythreejs objects (meshes,
animation actions) are a cache, rebuilt from the scene whenever it changes, so a second view of the
same scene, a saved and reopened scene, and the exports all show the same thing.

* the photo on a camera-facing rectangle, the camera from the intrinsics at the photo's pose (no
  orbiting: the photo fixes the view), both from :func:`creator_nb.pipelines.ar.view.camera_setup`;
  the models are drawn in three's transparent pass, after the photo and the depth-only occluder;
* the plane as a grid; a depth-only mesh of the depth map hiding the parts of models behind real
  objects; a soft contact-shadow disc under each model;
* one mesh per placement sharing its model's geometry and material: copies are instances;
* the clicks, sliders and buttons (:mod:`creator_nb.widgets.ar.placing`), the pose at the scene's
  time (:mod:`creator_nb.widgets.ar.posing`) and the exports (:mod:`creator_nb.widgets.ar.exports`).

Clicks and double clicks on the view come as DOM events (:mod:`ipyevents`, one message per click,
never merged while the kernel is busy) and reach :meth:`ARView.handle_event` as one payload (``{"type": "click" | "dblclick",
"pixel": (u, v)}``), so tests drive the view without a browser.
"""
from __future__ import annotations

import ipywidgets as W
import numpy as np
import pythreejs as p3
from ipyevents import Event

from creator_nb.errors import CreatorError, PhotoARError
from creator_nb.model.placement import ARScene
from creator_nb.model.scene import Scene
from creator_nb.pipelines.ar.view import PHOTO_DISTANCE, camera_setup
from creator_nb.widgets.ar import three
from creator_nb.widgets.ar.drawing import DrawingPlacing
from creator_nb.widgets.ar.exports import Exports
from creator_nb.widgets.ar.placing import FOLLOW, FOLLOW_LABEL, DOUBLE_CLICK_S, Placing
from creator_nb.widgets.ar.posing import Posing
from creator_nb.widgets.three import model_geometry

__all__ = ["ARView", "PHOTO_DISTANCE", "DOUBLE_CLICK_S"]

#: Placement traits whose change redraws it.
_PLACEMENT_TRAITS = ["position", "yaw", "tilt", "scale", "base", "model", "walk", "clip"]



class ARView(Placing, Posing, Exports, DrawingPlacing, W.VBox):
    """Models placed in the scene's AR photo.

    Parameters
    ----------
    scene : Scene
        Its ``ar`` holds the photo, plane, placements and walks (set one with :meth:`set_ar`).
    width : int
        Pixels; the height follows the photo's aspect.
    occlusion, shadows, grid : bool
        Initial state of the toggles.
    upload : bool
        Show the photo and depth-map upload row.
    viewport : creator_nb.widgets.view.viewport.Viewport, optional
        The 3-D view of the same scene: the selected placement's motion path is drawn there too,
        around its model (in the model's frame).
    """

    def __init__(self, scene: Scene | None = None, width: int = 560, *, occlusion=True, shadows=True,
                 grid=True, upload=False, viewport=None, **kwargs):
        self.scene = scene if scene is not None else Scene()
        self.width = int(width)
        self.viewport = viewport
        self._view_path = None   # the line of the selected walk in the 3-D view (a cache)
        self.status = W.HTML("")
        self.status.add_class("creator-ar-status")
        self.occlusion = W.ToggleButton(value=occlusion, description="Occlusion", tooltip="Hide model parts behind real objects")
        self.shadows = W.ToggleButton(value=shadows, description="Shadows", tooltip="Shadows of the models on the ground plane")
        self.grid = W.ToggleButton(value=grid, description="Grid", tooltip="Show the ground plane as a grid")
        self.fill_holes = W.ToggleButton(value=True, description="Fill depth holes",
                                         tooltip="Fill the holes of the depth map from their neighbourhood before it "
                                                 "hides the models (a chair's seat with no depth hides them too)")
        self.yaw = W.FloatSlider(value=0.0, min=-180, max=180, step=5, description="Turn", continuous_update=False)
        self.size = W.FloatLogSlider(value=1.0, base=2, min=-3, max=3, step=0.1, description="Size", continuous_update=False)
        self.clip_menu = W.Dropdown(options=[(FOLLOW_LABEL, FOLLOW)], value=FOLLOW, description="Clip",
                                    tooltip="The clip the selected placed model plays (each copy its own)",
                                    layout=W.Layout(width="260px"))
        self.place_drawing_button = self._drawing_button()
        self.remove = W.Button(description="Remove model", tooltip="Remove the selected placed model (copy) from the photo")
        self.path_mode = W.ToggleButton(value=False, description="Draw walk path",
                                        tooltip="Clicks on the plane draw a motion path for the selected model")
        self.walk_button = W.Button(description="Walk", tooltip="The selected model walks the drawn path (in the browser)")
        self.stop_button = W.Button(description="Stop", tooltip="The models stop walking (their paths are kept)")
        self.clear_walks_button = W.Button(description="Clear paths", tooltip="No model walks a path any more")
        self.path_height = W.FloatSlider(value=0.0, min=0.0, max=1.0, step=0.01, description="Height (m)",
                                         tooltip="Path clicks put points this high above the plane (a path in the air)",
                                         continuous_update=False, style={"description_width": "initial"})
        self.path_air = W.ToggleButton(value=False, description="Draw in the air", icon="paper-plane",
                                       tooltip="CREATOR's motion path in the air: your path clicks land on an upright "
                                               "glass wall through the model, facing you. Click above the model to "
                                               "fly up, lower to come down, below its feet to walk on the ground.")
        self.smoothing = W.IntSlider(value=3, min=0, max=8, description="Smooth",
                                     tooltip="Mid-point smoothing passes of the motion path", continuous_update=False)
        self.path_file = W.FileUpload(accept=".csv,.txt", description="Path file", multiple=False,
                                      tooltip="A recorded trajectory (t, x, y, z rows) the selected model follows")
        self.actions = {}       # placement index -> pythreejs AnimationAction playing its walk (a cache)
        self.camera = p3.PerspectiveCamera(position=[0, 1, 0], fov=50, aspect=4 / 3, near=0.01, far=100.0)
        self.root = p3.Group()
        # an explicit shadow object: without one three r97 logs "t.on is not a function"
        self._lights = (p3.AmbientLight(intensity=0.6),
                        p3.DirectionalLight(position=[1, 3, 2], intensity=0.6, shadow=p3.DirectionalLightShadow()))
        self.three = p3.Scene(children=[self.root, self.camera, *self._lights], background="#202020")
        self.renderer = p3.Renderer(camera=self.camera, scene=self.three, controls=[], width=self.width,
                                    height=int(self.width * 3 / 4), antialias=True)
        self.renderer.add_class("creator-ar-view")
        self._photo = None
        self._setup = None   # camera_setup of the photo shown (maps view pixels to photo pixels)
        self._geometries = {}  # id(model) -> (model, geometry, material): shared by its instances
        self._own = {}         # (id(model), clip name) -> (model, geometry): copies playing a clip of their own
        self._watched = []
        self._syncing = False
        self._undo_click = None  # (placement, position, time) before the first click of a double click
        self._corners = None  # collecting four corner clicks on the scene's photo: {"clicks", "options"}
        for t in (self.occlusion, self.shadows, self.grid):
            t.observe(lambda ch: self._rebuild(), "value")
        self.fill_holes.observe(self._on_fill_holes, "value")
        self.yaw.observe(self._on_yaw, "value")
        self.size.observe(self._on_size, "value")
        for w, name in ((self.clip_menu, "clip"), (self.path_height, "height"), (self.smoothing, "smooth"),
                        (self.path_file, "path-file"), (self.fill_holes, "fill-holes"), (self.path_mode, "draw-path"), (self.path_air, "air"),
                        (self.walk_button, "walk"), (self.stop_button, "stop")):
            w.add_class(f"creator-ar-{name}")   # for a person's eye nothing; for the browser tests a handle
        self.clip_menu.observe(self._on_clip_menu, "value")
        self.smoothing.observe(self._on_smoothing, "value")
        self.path_file.observe(self._on_path_file, "value")
        self.remove.on_click(lambda b: self._remove_selected())
        self.path_mode.observe(self._on_path_mode, "value")
        self.path_air.observe(self._on_path_air, "value")
        self.walk_button.on_click(lambda b: self.start_walk())
        self.stop_button.on_click(lambda b: self.stop_walks())
        self.clear_walks_button.on_click(lambda b: self.stop_walks(clear=True))
        bar = W.HBox([self.occlusion, self.fill_holes, self.shadows, self.grid, self.place_drawing_button, self.remove, self.path_mode,
                      self.path_air, self.walk_button, self.stop_button, self.clear_walks_button],
                     layout=W.Layout(flex_flow="row wrap"))
        rows = [bar, W.HBox([self.yaw, self.size, self.clip_menu], layout=W.Layout(flex_flow="row wrap")),
                W.HBox([self.path_height, self.smoothing, self.path_file], layout=W.Layout(flex_flow="row wrap")),
                self.renderer, self._export_row(), self.status]
        if upload:
            rows.insert(0, self._upload_row())
        for b in bar.children + (rows[0].children if upload else ()):
            if isinstance(b, (W.Button, W.ToggleButton, W.FileUpload)):
                b.layout.width = "auto"   # whole labels in a narrow tab (the bar wraps instead)
        super().__init__(rows, **kwargs)
        # clicks on the view, each its own message (not a Picker's state: see _on_dom)
        self.clicks = Event(source=self.renderer, watched_events=["click", "dblclick"])
        self.clicks.on_dom_event(self._on_dom)
        self.scene.observe(self._on_ar, "ar")
        self.scene.observe(self._on_models, "models")   # a new model (Make 3D, Open) is drawn in its place
        self._init_posing()
        self._on_ar()

    def _upload_row(self):
        """A photo, optionally its 16-bit depth map (registered, same size), and Open."""
        self.photo_upload = W.FileUpload(accept="image/*", description="Photo of a room",
                                         tooltip="A photo of a real place to put the models in")
        self.depth_upload = W.FileUpload(accept=".png", description="Depth photo (optional)",
                                         tooltip="A 16-bit depth map (PNG), registered to the photo and the same size: hides models behind real things")
        self.depth_scale = W.Dropdown(options=[("millimetres (Kinect)", 1000.0), ("fifths of a mm (TUM)", 5000.0)],
                                      value=1000.0, description="depth steps", style={"description_width": "initial"},
                                      tooltip="What one step of the depth photo means: 1 mm (Kinect, ICL-NUIM) or 1/5000 m (TUM RGB-D)")
        self.open_button = W.Button(description="Use this photo", button_style="primary",
                                     tooltip="Show the chosen photo (and depth) and find its ground plane")
        self.open_button.on_click(lambda b: self.open_uploads())
        return W.HBox([self.photo_upload, self.depth_upload, self.depth_scale, self.open_button, self._drawing_photo_button()],
                      layout=W.Layout(flex_flow="row wrap"))

    # -- scene binding --------------------------------------------------------
    @property
    def ar(self) -> ARScene | None:
        return self.scene.ar

    def set_ar(self, ar: ARScene) -> None:
        """Show another photo/plane (and its placements)."""
        self._corners = None
        self.scene.ar = ar

    def load_photo(self, photo, **plane_options) -> bool:
        """Show an :class:`~creator_nb.io.rgbd.ARPhoto` and find its plane (depth, else a sheet of
        paper). When neither works the photo is shown and the next four clicks on it are taken
        as the corners of a rectangle on the floor. Returns True when a plane was found."""
        from creator_nb.model.placement import ARPlane
        from creator_nb.pipelines.ar.plane import plane_from_photo, stand_in_plane

        try:
            fit = plane_from_photo(photo, **plane_options)
        except CreatorError as exc:
            # show the photo from a stand-in plane (level camera above a floor) and ask for clicks
            self.set_ar(ARScene(plane=stand_in_plane(photo)))
            self._corners = {"clicks": [], "options": plane_options}   # the photo is the scene's
            self.status.value = (f"<span style='color:#b60'>{exc.message}</span> Click the four corners of a "
                                 "rectangle on the floor or table, in order around it.")
            return False
        self.set_ar(ARScene(plane=ARPlane.from_fit(photo, fit)))
        self._drawing_on_new_photo()
        return True

    def open_uploads(self) -> bool:
        """Read the uploaded photo (and depth map) and show it (see :meth:`load_photo`)."""
        from creator_nb.io.image import from_upload
        from creator_nb.io.rgbd import load_photo

        try:
            got = from_upload(self.photo_upload.value) if self.photo_upload.value else None
            if got is None:
                raise PhotoARError("No photo was uploaded.", hint="Choose a photo first.")
            depth = from_upload(self.depth_upload.value)[0] if self.depth_upload.value else None
            photo = load_photo(got[0], depth, depth_scale=self.depth_scale.value, name=got[1])
        except CreatorError as exc:
            self._say_error(exc)
            return False
        return self.load_photo(photo)

    def _on_ar(self, change=None):
        if change is not None and change["old"] is not None:
            change["old"].unobserve(self._on_ar_change, ["placements", "walking"])
            change["old"].unobserve(self._redraw_path, "path")
            change["old"].unobserve(self._on_selected, "selected")
        if self.ar is not None:
            self.ar.observe(self._on_ar_change, ["placements", "walking"])
            self.ar.observe(self._redraw_path, "path")   # a path click only redraws the path
            self.ar.observe(self._on_selected, "selected")
        self._setup_photo()
        self._rebuild()

    def _on_ar_change(self, change=None):
        self._rebuild()

    def _on_fill_holes(self, change):
        """The toggle sets the plane's ``fill_holes`` (stored with the scene) and redraws the occluder."""
        if self._syncing or self.ar is None or self.ar.plane is None:
            return
        self.ar.plane.fill_holes = bool(change["new"])
        self._rebuild()

    def _on_models(self, change=None):
        alive = {id(m) for m in self.scene.models}
        self._geometries = {k: v for k, v in self._geometries.items() if k in alive}
        self._own = {k: v for k, v in self._own.items() if k[0] in alive}
        self._edited &= alive
        self._watch_poses()
        self._rebuild()

    # -- the 3-D content: a cache of the scene ------------------------------------
    def _shared(self, model):
        """The geometry and material of ``model``, shared by its placements (made once)."""
        key = id(model)
        if key not in self._geometries or self._geometries[key][0] is not model:
            geom = model_geometry(model)
            self._geometries[key] = (model, geom, three.model_look(model))
            three.set_shape(geom, self.shown_vertices(model), model.F)
        return self._geometries[key][1:]

    def instance_meshes(self):
        """The pythreejs meshes of the placements, in order (shared geometry per model)."""
        return [c for c in self.root.children if getattr(c, "name", "").startswith("placement")]

    def _watch(self, placements):
        """Redraw when a placement moves, turns, is scaled or gets a walk (the list stays the same)."""
        for p in self._watched:
            p.unobserve(self._on_ar_change, names=_PLACEMENT_TRAITS)
        self._watched = list(placements)
        for p in self._watched:
            p.observe(self._on_ar_change, names=_PLACEMENT_TRAITS)

    def _rebuild(self):
        ar = self.ar
        self._stop_play()
        for a in self.actions.values():  # the meshes they move are about to be replaced
            a.stop()
        self.actions = {}
        self._watch(ar.placements if ar is not None else ())
        if ar is None or ar.plane is None:
            self.root.children = ()
            return
        plane = ar.plane
        children = []
        if self.grid.value:
            children.append(three.grid_lines(plane))
        if self.occlusion.value and plane.depth is not None:
            children.append(three.occluder(plane))
        disc = None
        for i, p in enumerate(ar.placements):
            if not 0 <= p.model < len(self.scene.models):
                continue
            model = self.scene.models[p.model]
            geom, mat = self._geometry_of(p, model)
            M = p.matrix(model.V)
            mesh = p3.Mesh(geom, mat, name=f"placement {i}", position=tuple(M[:3, 3]),
                           quaternion=tuple(p.quaternion()), scale=(p.scale,) * 3)
            children.append(mesh)
            if ar.walking and p.walk is not None:
                self.actions[i] = three.walk_action(mesh, p, model.V)
                continue  # a walking model's contact shadow would stay behind
            if self.shadows.value:
                disc = disc or three.shadow_map()
                sh = three.shadow_mesh(disc, f"shadow {i}")
                three.place_shadow(sh, p, model.V, self.shown_vertices(model))
                children.append(sh)
        for i, p in enumerate(ar.placements):   # each walk's path, in the air where it flies
            line = three.walk_lines(p, f"walk path {i}")
            if line is not None:
                children.append(line)
        path = self._path_object()
        if path is not None:
            children.append(path)
        self.root.children = tuple(children)
        self._show_path_in_viewport()
        for a in self.actions.values():   # on objects the page has: an action on others does not run
            a.play()
        if self.scene.playing:
            self._start_play()

    def _show_path_in_viewport(self):
        """The selected placement's walk as a line around its model in the 3-D view (if there is one)."""
        vp = self.viewport
        if vp is None:
            return
        from creator_nb.pipelines.ar.view import walk_in_model_frame
        old = self._view_path
        self._view_path = None
        p = self._selected()
        seg = None
        if p is not None and 0 <= p.model < len(self.scene.models):
            model = self._model_of(p)
            seg = walk_in_model_frame(p, model.V)
            mesh = vp.mesh_of(model)
        if seg is not None and mesh is not None:
            line = p3.LineSegments(p3.BufferGeometry(attributes={"position": p3.BufferAttribute(seg, normalized=False)}),
                                   p3.LineBasicMaterial(color="#ff8a3d"), name="walk path")
            self._view_path = p3.Group(children=[line], name="ar walk path", position=mesh.position,
                                       scale=mesh.scale, quaternion=mesh.quaternion)
        kept = tuple(c for c in vp.three.children if c is not old)
        vp.three.children = kept + ((self._view_path,) if self._view_path is not None else ())

    def _path_object(self):
        ar = self.ar
        if ar is None or ar.plane is None or not self.path_mode.value or not ar.path:
            return None
        return three.path_lines(ar.plane, ar.path)

    def _redraw_path(self, change=None):
        """Only the drawn path's line changes (a click while drawing must stay cheap: none is lost)."""
        kept = tuple(c for c in self.root.children if getattr(c, "name", "") != "path")
        path = self._path_object()
        self.root.children = kept + ((path,) if path is not None else ())

    # -- the photo, camera and pickers ------------------------------------------
    def _setup_photo(self):
        plane = self.ar.plane if self.ar is not None else None
        if plane is None:
            self.three.children = (self.root, self.camera, *self._lights)
            self._photo = self._setup = None
            self.status.value = "Load a photo and find its plane to place models in it."
            return
        self._syncing = True
        try:
            self.fill_holes.value = bool(plane.fill_holes)
            self.smoothing.value = int(self.ar.path_smoothing)
            self.path_height.max = round(max(0.05, 0.9 * float(plane.camera_pose[1, 3])), 2)
            self.path_height.step = max(0.005, round(self.path_height.max / 100, 3))
        finally:
            self._syncing = False
        c = camera_setup(plane, self.width)
        self.renderer.height = c["height"]
        self.camera.fov, self.camera.aspect, self.camera.near, self.camera.far = c["fov"], c["aspect"], c["near"], c["far"]
        self.camera.position, self.camera.quaternion = tuple(c["position"]), tuple(c["quaternion"])
        photo = self._photo = three.photo_mesh(plane, c)
        self.three.children = (photo, self.root, self.camera, *self._lights)
        self._setup = c
        if not c["exact"]:
            self.status.value = (f"The photo's principal point is {np.round(c['offset_px'], 1).tolist()} px off centre: "
                                 "the photo is shifted to match, leaving a thin border.")
        else:
            self.status.value = "Click on the plane to place the selected model; double-click for a copy."

    def _on_dom(self, raw: dict):
        """A DOM click or double click on the view (:mod:`ipyevents`): the photo pixel under it.

        Each click is a message of its own, sent at once: a pythreejs Picker's ``uv`` is a model
        state, which ipywidgets holds back while the kernel is busy (only the last of several
        clicks arrives) and which does not change for a second click on the same pixel, so path
        clicks were lost. The browser's time stamp times a double click, whatever the kernel's load."""
        kind = raw.get("type") or raw.get("event")
        if kind not in ("click", "dblclick") or self.ar is None or self.ar.plane is None or self._setup is None:
            return None
        from creator_nb.pipelines.ar.view import view_to_photo
        u, v = view_to_photo(self.ar.plane, self._setup, raw.get("relativeX", 0.0), raw.get("relativeY", 0.0))
        stamp = raw.get("timeStamp")
        return self.handle_event({"type": kind, "pixel": (u, v),
                                  "time": None if stamp is None else float(stamp) / 1000.0})
