"""The AR view: the scene's models standing in a photo (pythreejs), placed by clicking on its plane.

A view of ``scene.ar`` (:class:`creator_nb.model.placement.ARScene`):

* the photo on a camera-facing plane at distance ``D`` in front of the camera, sized
  ``D W / fx`` by ``D H / fy``, shifted for the principal point, with no depth test or write;
  the models are drawn in three's transparent pass so they always come after it and after
  the depth-only occluder (three r97's ``Scene.background`` takes only a colour);
* the camera from the intrinsics (vertical fov from ``fy``, aspect ``(W/H)(fy/fx)``) at the
  photo's pose; no orbiting: the photo fixes the view;
* the plane as a grid; a depth-only mesh of the depth map (``colorWrite`` off, drawn before the
  models) that hides the parts of models behind real objects; a soft contact-shadow disc under
  each model (a white-multiplied texture, no shadow map needed);
* one mesh per placement sharing its model's geometry and material: copies are instances;
* a click on the photo places the selected model where the pixel's ray meets the plane (moves it
  if it is placed), a double click places a copy (MagicToon, Fig. 6c); the sliders turn and scale
  the selected placement about the plane's normal.

Browser events reach :meth:`ARView.handle_event` as one payload (``{"type": "click" | "dblclick",
"pixel": (u, v)}``), so tests drive the view without a browser.
"""
from __future__ import annotations

import time

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.mesh.normals import vertex_normals
from creator_nb.algorithms.camera.occluder import depth_mesh, shadow_disc
from creator_nb.errors import CreatorError, PhotoARError
from creator_nb.model.placement import ARPlane, ARScene
from creator_nb.model.scene import Scene
from creator_nb.pictures.view_setup import PLAIN_COLOR
from creator_nb.widgets.viewport import model_geometry, _texture

__all__ = ["ARView", "PHOTO_DISTANCE"]

#: Distance of the photo plane from the camera, as a fraction of the far plane.
PHOTO_DISTANCE = 0.9
#: Seconds within which a click followed by a double click counts as one double click.
DOUBLE_CLICK_S = 0.8


class ARView(W.VBox):
    """Models placed in the scene's AR photo.

    Parameters
    ----------
    scene : Scene
        Its ``ar`` holds the photo, plane and placements (set one with :meth:`set_ar`).
    width : int
        Pixels; the height follows the photo's aspect.
    occlusion, shadows, grid : bool
        Initial state of the toggles.
    """

    def __init__(self, scene: Scene | None = None, width: int = 560, *, occlusion=True, shadows=True,
                 grid=True, upload=False, **kwargs):
        self.scene = scene if scene is not None else Scene()
        self.width = int(width)
        self.status = W.HTML("")
        self.occlusion = W.ToggleButton(value=occlusion, description="Occlusion", tooltip="Hide model parts behind real objects")
        self.shadows = W.ToggleButton(value=shadows, description="Shadows")
        self.grid = W.ToggleButton(value=grid, description="Grid")
        self.yaw = W.FloatSlider(value=0.0, min=-180, max=180, step=5, description="Turn", continuous_update=False)
        self.size = W.FloatLogSlider(value=1.0, base=2, min=-3, max=3, step=0.1, description="Size", continuous_update=False)
        self.remove = W.Button(description="Remove", tooltip="Remove the selected placed model")
        self.path_mode = W.ToggleButton(value=False, description="Draw path",
                                        tooltip="Clicks on the plane draw a motion path for the selected model")
        self.walk_button = W.Button(description="Walk", tooltip="The selected model walks the drawn path (in the browser)")
        self.stop_button = W.Button(description="Stop")
        self.path_pixels = []   # clicked pixels of the path being drawn
        self.walks = {}         # placement index -> creator_nb.model.clip.Clip
        self.actions = {}       # placement index -> pythreejs AnimationAction playing it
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
        self._pickers = []
        self._geometries = {}  # id(model) -> (model, geometry, material): shared by its instances
        self._syncing = False
        self._undo_click = None  # (placement, position, time) before the first click of a double click
        self._corners = None  # collecting four corner clicks: {"photo", "clicks", "options"}
        for t in (self.occlusion, self.shadows, self.grid):
            t.observe(lambda ch: self._rebuild(), "value")
        self.yaw.observe(self._on_yaw, "value")
        self.size.observe(self._on_size, "value")
        self.remove.on_click(lambda b: self._remove_selected())
        self.path_mode.observe(self._on_path_mode, "value")
        self.walk_button.on_click(lambda b: self.start_walk())
        self.stop_button.on_click(lambda b: self.stop_walks())
        bar = W.HBox([self.occlusion, self.shadows, self.grid, self.remove, self.path_mode,
                      self.walk_button, self.stop_button], layout=W.Layout(flex_flow="row wrap"))
        rows = [bar, W.HBox([self.yaw, self.size]), self.renderer, self.status]
        if upload:
            # a photo, optionally its 16-bit depth map (registered, same size)
            self.photo_upload = W.FileUpload(accept="image/*", description="Photo")
            self.depth_upload = W.FileUpload(accept=".png", description="Depth (16-bit)")
            self.depth_scale = W.Dropdown(options=[("mm (Kinect, ICL)", 1000.0), ("TUM (1/5000 m)", 5000.0)],
                                          value=1000.0, description="Depth unit", style={"description_width": "initial"})
            self.open_button = W.Button(description="Open", button_style="primary")
            self.open_button.on_click(lambda b: self.open_uploads())
            rows.insert(0, W.HBox([self.photo_upload, self.depth_upload, self.depth_scale, self.open_button],
                                  layout=W.Layout(flex_flow="row wrap")))
        for b in bar.children + (rows[0].children if upload else ()):
            if isinstance(b, (W.Button, W.ToggleButton, W.FileUpload)):
                b.layout.width = "auto"   # whole labels in a narrow tab (the bar wraps instead)
        super().__init__(rows, **kwargs)
        self.scene.observe(self._on_ar, "ar")
        self.scene.observe(self._on_models, "models")   # a new model (Make 3D, Open) is drawn in its place
        # the models show the pose and motion of the 3-D view at the scene's time (creator_nb.pipelines.animate.playback)
        self._edited = set()     # id(model) whose pose the user changed since the time last moved
        self._posed_models, self._posed_clips = [], []
        self.scene.observe(self._on_time, ["current_time", "clip_index"])
        self.scene.observe(self._on_clips, "clips")
        self._playing = {}       # placement index -> (group, action, static mesh) while the scene plays
        self.scene.observe(self._on_playing, "playing")
        self._watch_poses()
        self._on_clips()
        self._on_ar()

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
        from creator_nb.algorithms.camera.plane import DEFAULT_CAMERA_HEIGHT, PlaneFit
        from creator_nb.pipelines.ar.plane import plane_from_photo

        try:
            fit = plane_from_photo(photo, **plane_options)
        except CreatorError as exc:
            # show the photo from a stand-in plane (level camera above a floor) and ask for clicks
            n = np.array([0.0, 1.0, 0.0])
            stand_in = PlaneFit(normal=n, offset=DEFAULT_CAMERA_HEIGHT, point=np.array([0, -DEFAULT_CAMERA_HEIGHT, -3.0]),
                                corners=np.array([[-1, -1.5, -4], [1, -1.5, -4], [1, -1.5, -2], [-1, -1.5, -2]], float),
                                area=4.0, source="clicks")
            self.set_ar(ARScene(plane=ARPlane.from_fit(photo, stand_in)))
            self._corners = {"photo": photo, "clicks": [], "options": plane_options}
            self.status.value = (f"<span style='color:#b60'>{exc.message}</span> Click the four corners of a "
                                 "rectangle on the floor or table, in order around it.")
            return False
        self.set_ar(ARScene(plane=ARPlane.from_fit(photo, fit)))
        return True

    def open_uploads(self) -> bool:
        """Read the uploaded photo (and depth map) and show it (see :meth:`load_photo`)."""
        from creator_nb.io.image import _from_upload
        from creator_nb.io.rgbd import load_photo

        try:
            got = _from_upload(self.photo_upload.value) if self.photo_upload.value else None
            if got is None:
                raise PhotoARError("No photo was uploaded.", hint="Choose a photo first.")
            depth = _from_upload(self.depth_upload.value)[0] if self.depth_upload.value else None
            photo = load_photo(got[0], depth, depth_scale=self.depth_scale.value, name=got[1])
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>"
            return False
        return self.load_photo(photo)

    def _corner_click(self, uv):
        """Collect a corner click; the fourth one makes the plane (or says why not)."""
        from creator_nb.algorithms.camera.plane import plane_from_quad

        state = self._corners
        state["clicks"].append(tuple(float(x) for x in uv))
        k = len(state["clicks"])
        if k < 4:
            self.status.value = f"Corner {k} of 4. Click the next corner of the rectangle."
            return None
        clicks, state["clicks"] = state["clicks"], []
        try:
            opts = {k_: v for k_, v in state["options"].items() if k_ in ("known_length", "camera_height")}
            fit = plane_from_quad(clicks, state["photo"].K, **opts)
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span> Click the four corners again."
            return None
        self.set_ar(ARScene(plane=ARPlane.from_fit(state["photo"], fit)))
        self.status.value = "Plane set from the four corners. Click on it to place the selected model."
        return None

    def _on_ar(self, change=None):
        if change is not None and change["old"] is not None:
            change["old"].unobserve(self._on_placements, "placements")
            change["old"].unobserve(self._on_selected, "selected")
        if self.ar is not None:
            self.ar.observe(self._on_placements, "placements")
            self.ar.observe(self._on_selected, "selected")
        self._setup_photo()
        self._rebuild()

    def _on_placements(self, change=None):
        self._rebuild()

    def _on_models(self, change=None):
        alive = {id(m) for m in self.scene.models}
        self._geometries = {k: v for k, v in self._geometries.items() if k in alive}
        self._edited &= alive
        self._watch_poses()
        self._rebuild()

    # -- the pose at the scene's time ------------------------------------------------
    _CLIP_TRAITS = ["times", "rotations", "root_translation", "model_times", "model_position",
                    "model_rotation", "model_scale", "pivot", "duration", "loop", "interpolation",
                    "target", "target_uid", "joint_names"]

    def _watch_poses(self):
        for m in self._posed_models:
            m.unobserve(self._on_pose, "pose")
        self._posed_models = list(self.scene.models)
        for m in self._posed_models:
            m.observe(self._on_pose, "pose")
        self._watch_pose_objects()

    def _watch_pose_objects(self):
        """Follow in-place changes of the models' Pose objects too (code may set their traits)."""
        for pose, fn in getattr(self, "_pose_objs", ()):
            pose.unobserve(fn, ["rotations", "root_translation"])
        self._pose_objs = []
        for m in self._posed_models:
            if m.pose is not None:
                fn = (lambda change, m=m: self._on_pose({"owner": m, "new": m.pose, "in_place": True}))
                m.pose.observe(fn, ["rotations", "root_translation"])
                self._pose_objs.append((m.pose, fn))

    def _on_clips(self, change=None):
        from creator_nb.model.clip import Clip
        for c in self._posed_clips:
            c.unobserve(self._on_time, self._CLIP_TRAITS)
        self._posed_clips = [c for c in self.scene.clips if isinstance(c, Clip)]
        for c in self._posed_clips:
            c.observe(self._on_time, self._CLIP_TRAITS)
        self._on_time()

    # -- playing in the browser, with the 3-D view -----------------------------------
    def _on_playing(self, change=None):
        """The scene plays: the placed models it animates play in the browser too (AnimationMixer)."""
        self._stop_play()
        if self.scene.playing:
            self._start_play()

    def playing_meshes(self):
        """The objects playing the scene's clip now, by placement index (empty while paused)."""
        return {i: group.children[0] for i, (group, _, _) in self._playing.items()}

    def _start_play(self):
        from creator_nb.pipelines.animate.playback import (
            active_clip,
            clip_for,
            play_position,
            pose_at,
            vertices_at,
        )
        from creator_nb.widgets.mixer import clip_action, skinned_copy

        ar = self.ar
        clip = active_clip(self.scene)
        if ar is None or ar.plane is None or clip is None:
            return
        t = float(clip.local_time(play_position(self.scene)))
        static = {c.name: c for c in self.instance_meshes()}
        for i, p in enumerate(ar.placements):
            mesh = static.get(f"placement {i}")
            if mesh is None or i in self.walks or clip_for(self.scene, self._model_of(p)) is None:
                continue
            model = self._model_of(p)
            _, mat = self._shared(model)
            if clip.n_keys and model.is_rigged:
                look = {"map": mat.map} if getattr(mat, "map", None) is not None else {"color": PLAIN_COLOR}
                child = skinned_copy(model, p3.MeshLambertMaterial(side="DoubleSide", transparent=True,
                                                                   skinning=True, **look), name=model.name)
            else:   # the pose it has (the tracks move the whole model)
                geom = model_geometry(model)
                pose = model.pose if id(model) in self._edited else pose_at(self.scene, model)
                U = vertices_at(model, None, 0.0, pose=pose)
                geom.attributes["position"].array = U.astype(np.float32)
                geom.attributes["normal"].array = vertex_normals(U, model.F).astype(np.float32)
                child = p3.Mesh(geom, mat, name=model.name)
            made = clip_action(child, model, clip)
            if made is None:
                continue
            group = p3.Group(children=[child], name=f"playing {i}", position=mesh.position,
                             quaternion=mesh.quaternion, scale=mesh.scale)
            mesh.visible = False
            self._playing[i] = (group, made[1], mesh)
        if self._playing:
            # in the scene first: an action played on objects the page has not drawn yet does not run
            self.root.children = tuple(self.root.children) + tuple(g for g, _, _ in self._playing.values())
            for _, action, _ in self._playing.values():
                action.time, action.timeScale = t, 1.0
                action.play()

    def _stop_play(self):
        playing, self._playing = self._playing, {}
        for group, action, mesh in playing.values():
            action.stop()
            mesh.visible = True
        if playing:
            gone = {id(g) for g, _, _ in playing.values()}
            self.root.children = tuple(c for c in self.root.children if id(c) not in gone)

    def _on_pose(self, change):
        """The user (or the timeline) posed a model: show that pose."""
        from creator_nb.pipelines.animate.playback import pose_at
        model, new = change["owner"], change["new"]
        if not change.get("in_place"):
            self._watch_pose_objects()
        if id(model) not in self._edited and not change.get("in_place"):
            shown = pose_at(self.scene, model)
            if shown is not None and new is not None and shown is not new and _same_pose(shown, new):
                return            # the timeline set the clip's pose at this time: shown already
        self._edited.add(id(model))
        self._repose()

    def _on_time(self, change=None):
        """The time, the playing clip or its keys changed: show the clip at the scene's time."""
        self._edited.clear()
        self._repose()

    def shown_vertices(self, model) -> np.ndarray:
        """``(n, 3)`` vertices of ``model`` as drawn in the photo: the 3-D view's pose at the scene's time."""
        from creator_nb.pipelines.animate.playback import shown_vertices
        return shown_vertices(self.scene, model, pose=model.pose if id(model) in self._edited else None)

    def _repose(self):
        """Put the shown poses into the shared geometries (in place) and move the shadows."""
        shown = {}
        for key, (model, geom, _) in self._geometries.items():
            V = shown[key] = self.shown_vertices(model)
            if len(V) != len(geom.attributes["position"].array):
                continue
            with geom.hold_sync():
                geom.attributes["position"].array = V.astype(np.float32)
                geom.attributes["normal"].array = vertex_normals(V, model.F).astype(np.float32)
        ar = self.ar
        if ar is None or ar.plane is None:
            return
        for c in self.root.children:
            name = getattr(c, "name", "")
            if name.startswith("shadow "):
                i = int(name.split()[1])
                if i < len(ar.placements) and 0 <= ar.placements[i].model < len(self.scene.models):
                    p = ar.placements[i]
                    self._place_shadow(c, p, shown.get(id(self._model_of(p))))

    def _shadow_footprint(self, p, V=None):
        """Centre ``(x, z)`` and half-sizes ``(2,)`` of placement ``p``'s contact shadow on the plane
        (``V``: the model's shown vertices, when known)."""
        model = self._model_of(p)
        M = p.matrix(model.V)     # placed by the rest shape: a pose moves the model, not its base
        V = self.shown_vertices(model) if V is None else V
        Vw = V @ M[:3, :3].T + M[:3, 3]
        lo, hi = Vw[:, [0, 2]].min(axis=0), Vw[:, [0, 2]].max(axis=0)
        return (lo + hi) / 2, np.maximum((hi - lo) / 2 * 1.6, 1e-3)

    def _place_shadow(self, mesh, p, V=None):
        c, r = self._shadow_footprint(p, V)
        with mesh.hold_sync():
            mesh.position = (float(c[0]), 0.002, float(c[1]))
            mesh.scale = (float(r[0]), float(r[1]), 1.0)

    def _on_selected(self, change=None):
        p = self._selected()
        if p is None:
            return
        self._syncing = True
        try:
            self.yaw.value = float(np.degrees(p.yaw))
            base = self.ar.default_scale(self._model_of(p).V)
            self.size.value = float(np.clip(p.scale / base, 2 ** -3, 2 ** 3))
        finally:
            self._syncing = False

    # -- the photo, camera and pickers ------------------------------------------
    def _setup_photo(self):
        plane = self.ar.plane if self.ar is not None else None
        if plane is None:
            self.three.children = (self.root, self.camera, *self._lights)
            self._photo = None
            self.status.value = "Load a photo and find its plane to place models in it."
            return
        w, h = plane.size
        c = cam.three_camera(plane.K, w, h, near=0.01, far=max(50.0, 20 * plane.camera_pose[1, 3]))
        height = int(round(self.width * h / w))
        self.renderer.height = height
        pos, quat = cam.pose_to_position_quaternion(plane.camera_pose)
        self.camera.fov, self.camera.aspect, self.camera.near, self.camera.far = c["fov"], c["aspect"], c["near"], c["far"]
        self.camera.position, self.camera.quaternion = tuple(pos), tuple(quat)
        D = PHOTO_DISTANCE * c["far"]
        sx, sy = D * w / plane.K[0, 0], D * h / plane.K[1, 1]
        tex = p3.DataTexture(data=np.ascontiguousarray(np.flipud(plane.photo)), format="RGBAFormat",
                             type="UnsignedByteType", magFilter="LinearFilter", minFilter="LinearFilter",
                             generateMipmaps=False)
        # the photo faces the camera at distance D (in the world: the camera never moves); it
        # neither tests nor writes depth, and the models are drawn in three's transparent pass,
        # after every opaque object, so the photo never covers them whatever the draw order
        local = np.array([c["photo_shift"][0] * sx / 2, c["photo_shift"][1] * sy / 2, -D])
        photo = p3.Mesh(p3.PlaneBufferGeometry(width=sx, height=sy),
                        p3.MeshBasicMaterial(map=tex, depthTest=False, depthWrite=False),
                        position=tuple(pos + plane.camera_pose[:3, :3] @ local), quaternion=tuple(quat),
                        name="photo", renderOrder=-2, frustumCulled=False)
        self._photo = photo
        self.three.children = (photo, self.root, self.camera, *self._lights)
        # clicks on the photo plane give its uv, hence the pixel
        self._pickers = [p3.Picker(controlling=photo, event=ev) for ev in ("click", "dblclick")]
        for pk, ev in zip(self._pickers, ("click", "dblclick")):
            pk.observe(lambda ch, ev=ev, pk=pk: self._on_pick(ev, pk), "uv")
        self.renderer.controls = list(self._pickers)
        if not c["exact"]:
            self.status.value = (f"The photo's principal point is {np.round(c['offset_px'], 1).tolist()} px off centre: "
                                 "the photo is shifted to match, leaving a thin border.")
        else:
            self.status.value = "Click on the plane to place the selected model; double-click for a copy."

    def _on_pick(self, kind, picker):
        uv = picker.uv
        if uv is None or len(uv) < 2 or self.ar is None:
            return
        w, h = self.ar.plane.size
        self.handle_event({"type": kind, "pixel": (uv[0] * w - 0.5, (1.0 - uv[1]) * h - 0.5)})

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
            p = self.ar.click(event["pixel"], self.scene.selection, model.V, copy=(kind == "dblclick"))
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>"
            return None
        n = sum(q.model == self.scene.selection for q in self.ar.placements)
        self.status.value = f"{model.name}: {n} placed" + (" (copy added)" if event.get("type") == "dblclick" else "")
        return p

    # -- motion paths ----------------------------------------------------------------
    def _on_path_mode(self, change):
        if change["new"]:
            self.path_pixels = []
            self.status.value = "Click points on the plane for the selected model's path, then press Walk."
        self._rebuild()

    def _path_click(self, uv):
        try:
            self.ar._need_plane().hit(uv)
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>"
            return
        self.path_pixels.append(tuple(float(x) for x in uv))
        self.status.value = f"Path: {len(self.path_pixels)} points. Press Walk when done."
        self._rebuild()

    def start_walk(self, duration=4.0):
        """The selected placement walks the drawn path, played in the browser (AnimationMixer)."""
        from creator_nb.pipelines.ar.walk import walk_clip

        try:
            if self._selected() is None:
                raise PhotoARError("No placed model is selected.", hint="Place a model, then draw its path.")
            clip = walk_clip(self.ar, self.path_pixels, duration=duration)
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>"
            return None
        self.walks[self.ar.selected] = clip
        self.path_mode.value = False
        self._rebuild()
        for a in self.actions.values():
            a.play()
        self.status.value = f"Walking: {len(self.walks)} model(s) on their paths."
        return clip

    def export_model_viewer(self, folder, **options):
        """Write the placed models, with the walks playing now, as an AR GLB and an offline
        model-viewer page (:func:`creator_nb.pipelines.ar.export.export_model_viewer`); returns the page's
        path, or None with the reason in the status line."""
        from creator_nb.pipelines.ar.export import export_model_viewer

        page = self._export(lambda: export_model_viewer(self._need_ar(), self.scene.models, folder,
                                                       walks=dict(self.walks), **self._shown_now(), **options))
        if page is not None:
            self.status.value = f"Exported {page.parent}: serve it over HTTP and open index.html."
        return page

    def export_glb(self, path):
        """Write the placed models as shown now (posed, the playing clip and the walks as glTF
        animations) as an AR GLB (:func:`creator_nb.pipelines.ar.export.export_glb`); returns its path, or
        None with the reason in the status line."""
        from creator_nb.pipelines.ar.export import export_glb

        return self._export(lambda: export_glb(self._need_ar(), self.scene.models, path,
                                               walks=dict(self.walks), **self._shown_now()))

    def _shown_now(self) -> dict:
        """What the photo shows, for the GLB exports: the playing clip, the scene's time, and each
        model's pose (the one being edited, else the clip's at that time or the model's own)."""
        from creator_nb.pipelines.animate.playback import active_clip, pose_at
        return {"clip": active_clip(self.scene), "time": float(self.scene.current_time),
                "poses": [m.pose if id(m) in self._edited else pose_at(self.scene, m) for m in self.scene.models]}

    def export_png(self, path, **options):
        """Write the photo with the placed models as shown now (their pose at the scene's time) as a
        PNG (:func:`creator_nb.pipelines.ar.export.export_png`); returns its path, or None with the reason
        in the status line."""
        from creator_nb.pipelines.ar.export import export_png

        opts = {"occlusion": self.occlusion.value, "shadows": self.shadows.value, **options}
        return self._export(lambda: export_png(self._need_ar(), self.scene.models, path,
                                               shapes=[self.shown_vertices(m) for m in self.scene.models], **opts))

    def export_gif(self, path, **options):
        """Write the walks as an animated GIF (:func:`creator_nb.pipelines.ar.walk.export_gif`), the models
        playing the scene's clip as they walk (a pose being edited stays as it is); returns its
        path, or None with the reason in the status line."""
        from creator_nb.pipelines.ar.walk import export_gif
        from creator_nb.pipelines.animate.playback import shown_vertices

        models = list(self.scene.models)

        def shapes(t):
            return [shown_vertices(self.scene, m, t, pose=m.pose if id(m) in self._edited else None)
                    for m in models]
        opts = {"occlusion": self.occlusion.value, "shadows": self.shadows.value, **options}
        return self._export(lambda: export_gif(self._need_ar(), models, dict(self.walks), path, shapes=shapes, **opts))

    def _export(self, write):
        """Run ``write()``; its result, said in the status line, or None with the reason there."""
        try:
            out = write()
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>"
            return None
        self.status.value = f"Exported {out}."
        return out

    def _need_ar(self):
        if self.ar is None:
            raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
        return self.ar

    def stop_walks(self):
        for a in self.actions.values():
            a.stop()
        self.walks, self.actions = {}, {}
        self._rebuild()

    def _walk_action(self, index, mesh, p, V):
        """A looping AnimationAction moving ``mesh`` as the walk clip moves placement ``p``."""
        from creator_nb.pipelines.ar.walk import placement_at

        clip = self.walks[index]
        times = np.asarray(clip.model_times, dtype=np.float32)
        pos, quat = [], []
        for t in times:
            q = placement_at(p, clip, float(t))
            pos.append(q.matrix(V)[:3, 3])
            quat.append(q.quaternion())
        tracks = [p3.VectorKeyframeTrack(name=".position", times=times, values=np.asarray(pos, np.float32).ravel()),
                  p3.QuaternionKeyframeTrack(name=".quaternion", times=times, values=np.asarray(quat, np.float32).ravel())]
        anim = p3.AnimationClip(tracks=tracks, duration=float(times[-1]))
        mixer = p3.AnimationMixer(rootObject=mesh)
        return p3.AnimationAction(mixer, anim, mesh, loop="LoopRepeat")

    def _selected(self):
        if self.ar is None or not 0 <= self.ar.selected < len(self.ar.placements):
            return None
        return self.ar.placements[self.ar.selected]

    def _model_of(self, p):
        return self.scene.models[p.model]

    def _on_yaw(self, change):
        p = self._selected()
        if p is None or self._syncing:
            return
        self._apply(yaw=np.radians(change["new"]))

    def _on_size(self, change):
        p = self._selected()
        if p is None or self._syncing:
            return
        self._apply(scale=self.ar.default_scale(self._model_of(p).V) * change["new"])

    def _apply(self, **kw):
        p = self._selected()
        try:
            self.ar.update(self.ar.selected, self._model_of(p).V, **kw)
        except CreatorError as exc:
            self.status.value = f"<span style='color:#b00'>{exc.user_message()}</span>"

    def _remove_selected(self):
        if self._selected() is not None:
            self.ar.remove(self.ar.selected)

    # -- the 3-D content ------------------------------------------------------------
    def _shared(self, model):
        key = id(model)
        if key not in self._geometries or self._geometries[key][0] is not model:
            # transparent (at full opacity): drawn after the photo and the depth-only occluder
            mat = (p3.MeshLambertMaterial(map=_texture(model), side="DoubleSide", transparent=True)
                   if model.texture is not None and model.UV is not None
                   else p3.MeshLambertMaterial(color=PLAIN_COLOR, transparent=True))
            geom = model_geometry(model)
            self._geometries[key] = (model, geom, mat)
            V = self.shown_vertices(model)
            geom.attributes["position"].array = V.astype(np.float32)
            geom.attributes["normal"].array = vertex_normals(V, model.F).astype(np.float32)
        return self._geometries[key][1:]

    def instance_meshes(self):
        """The pythreejs meshes of the placements, in order (shared geometry per model)."""
        return [c for c in self.root.children if getattr(c, "name", "").startswith("placement")]

    def _watch(self, placements):
        """Redraw when a placement moves, turns or is scaled (the list itself stays the same)."""
        for p in getattr(self, "_watched", ()):
            p.unobserve(self._on_placement_change, names=["position", "yaw", "scale", "base", "model"])
        self._watched = list(placements)
        for p in self._watched:
            p.observe(self._on_placement_change, names=["position", "yaw", "scale", "base", "model"])

    def _on_placement_change(self, change=None):
        self._rebuild()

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
            children.append(self._grid_lines(plane))
        if self.occlusion.value and plane.depth is not None:
            children.append(self._occluder(plane))
        disc = None
        for i, p in enumerate(ar.placements):
            if not 0 <= p.model < len(self.scene.models):
                continue
            model = self.scene.models[p.model]
            geom, mat = self._shared(model)
            M = p.matrix(model.V)
            mesh = p3.Mesh(geom, mat, name=f"placement {i}", position=tuple(M[:3, 3]),
                           quaternion=tuple(p.quaternion()), scale=(p.scale,) * 3)
            children.append(mesh)
            if i in self.walks:
                self.actions[i] = self._walk_action(i, mesh, p, model.V)
                continue  # a walking model's contact shadow would stay behind
            if self.shadows.value:
                if disc is None:
                    disc = p3.DataTexture(data=_shadow_rgba(), format="RGBAFormat", type="UnsignedByteType",
                                          magFilter="LinearFilter", minFilter="LinearFilter")
                # a unit square scaled to the footprint, so a moving pose only moves and scales it
                sh = p3.Mesh(p3.PlaneBufferGeometry(width=2, height=2),
                             p3.MeshBasicMaterial(map=disc, transparent=True, depthWrite=False, opacity=0.6),
                             name=f"shadow {i}", quaternion=(-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)))
                self._place_shadow(sh, p)
                children.append(sh)
        if self.path_pixels and self.path_mode.value:
            X = np.array([plane.hit(uv, on_grid=False) for uv in self.path_pixels], np.float32) + np.float32([0, 0.003, 0])
            if len(X) == 1:
                X = np.vstack([X, X])
            seg = np.repeat(X, 2, axis=0)[1:-1]
            children.append(p3.LineSegments(
                p3.BufferGeometry(attributes={"position": p3.BufferAttribute(seg, normalized=False)}),
                p3.LineBasicMaterial(color="#ffcc33"), name="path"))
        self.root.children = tuple(children)
        if self.scene.playing:
            self._start_play()

    def _grid_lines(self, plane):
        c = plane.grid
        e1, e2 = c[1] - c[0], c[3] - c[0]
        n1 = max(2, int(round(np.linalg.norm(e1) / (np.linalg.norm(plane.corners[1] - plane.corners[0]) / 6))))
        n2 = max(2, int(round(np.linalg.norm(e2) / (np.linalg.norm(plane.corners[3] - plane.corners[0]) / 6))))
        seg = []
        for k in np.linspace(0, 1, n1 + 1):
            seg += [c[0] + k * e1, c[0] + k * e1 + e2]
        for k in np.linspace(0, 1, n2 + 1):
            seg += [c[0] + k * e2, c[0] + k * e2 + e1]
        P = np.asarray(seg, np.float32) + np.float32([0, 0.001, 0])
        return p3.LineSegments(p3.BufferGeometry(attributes={"position": p3.BufferAttribute(P, normalized=False)}),
                               p3.LineBasicMaterial(color="#5ad8ff", transparent=True, opacity=0.6), name="grid")

    def _occluder(self, plane):
        depth = np.asarray(plane.depth, np.float64)
        # leave the plane itself out (it would fight with the shadows)
        w, h = plane.size
        R = cam.pixel_rays(plane.K, w, h) @ plane.camera_pose[:3, :3].T
        with np.errstate(divide="ignore", invalid="ignore"):
            t_plane = -plane.camera_pose[1, 3] / R[..., 1]
        on_plane = np.isfinite(t_plane) & (t_plane > 0) & (np.abs(depth - t_plane) < 0.03 * t_plane)
        Vc, F = depth_mesh(depth, plane.K, step=2, exclude=on_plane)
        Vw = (Vc @ plane.camera_pose[:3, :3].T + plane.camera_pose[:3, 3]).astype(np.float32)
        geom = p3.BufferGeometry(index=p3.BufferAttribute(F.astype(np.uint32).ravel(), normalized=False),
                                 attributes={"position": p3.BufferAttribute(Vw, normalized=False)})
        mesh = p3.Mesh(geom, p3.MeshBasicMaterial(colorWrite=False, side="DoubleSide"), name="occluder")
        mesh.renderOrder = -1
        return mesh


def _same_pose(a, b) -> bool:
    """Whether two poses have the same rotations and root translation."""
    if a.rotations is None or b.rotations is None:
        return a.rotations is None and b.rotations is None
    return (np.shape(a.rotations) == np.shape(b.rotations) and np.allclose(a.rotations, b.rotations)
            and np.allclose(a.root_translation, b.root_translation))


def _shadow_rgba():
    """The contact-shadow texture as dark RGBA (alpha carries the fall-off)."""
    return np.ascontiguousarray(shadow_disc(64))
