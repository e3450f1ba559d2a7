"""AnimatePanel: MagicToon's two-endpoint animation and CREATOR's drawn motion path, in the viewport.

* **Animate** (MagicToon, Feng et al., Sec. 4.3, Fig. 6d): a translucent dummy
  copy of the selected model appears at an offset; the user drags it in the
  viewport's edit mode (or sets its offset, turn and scale with the sliders),
  and the model animates between itself and the copy (a clip with two
  whole-model keys, turning and scaling about the model's centre).
* **Moves, motion files, speed, video**: :class:`~creator_nb.widgets.animate.motions.MotionPanel`.
* **Draw path** (CREATOR, Zhou et al., "Motion Path", Fig. 8): in edit mode the
  mouse draws on the ground plane; on release the path is smoothed (mid-point
  smoothing), and a clip moves the model along it at constant speed, facing
  along the tangent, playing the model's current motion (e.g. a run) as it goes.

The clips land in ``scene.clips`` and play on the timeline. Pointer events go
through :meth:`AnimatePanel.handle`, so tests drive it without a browser.
"""
from __future__ import annotations

import ipywidgets as W
import numpy as np
import pythreejs as p3
from scipy.spatial.transform import Rotation

from creator_nb.model.clip import Clip
from creator_nb.pipelines.animate.clips import path_clip, two_endpoint_clip
from creator_nb.pipelines.animate.drawn_path import SMOOTHING, drawn_path
from creator_nb.errors import AnimationError, CreatorError
from creator_nb.widgets.three import SENTINEL, image_texture, line_geometry, same_point
from creator_nb.widgets.view.drag import DragController

__all__ = ["AnimatePanel"]

#: Where the end copy first stands: beside the model, this many model widths to its right.
END_OFFSET_WIDTHS = 1.2
#: The end copy's look (translucent blue) and its label's colour.
END_COLOR = "#3d7eff"


def _label_texture(text, color=END_COLOR, height=64):
    """An RGBA texture of ``text`` in a rounded box, for a sprite (top row first, flipped for three)."""
    from PIL import Image, ImageDraw, ImageFont
    font = ImageFont.load_default(size=int(height * 0.62))
    box = font.getbbox(text)
    w = box[2] - box[0] + height // 2
    img = Image.new("RGBA", (w, height), (0, 0, 0, 0))
    draw = ImageDraw.Draw(img)
    draw.rounded_rectangle((0, 0, w - 1, height - 1), radius=height // 4, fill=color)
    draw.text((height // 4 - box[0], (height - (box[3] - box[1])) // 2 - box[1]), text,
              fill="#ffffff", font=font)
    return image_texture(np.asarray(img)), w / height


class AnimatePanel(W.VBox):
    """Two-endpoint animation and motion-path drawing for the selected model.

    Parameters
    ----------
    scene : Scene
    viewport : creator_nb.widgets.view.viewport.Viewport
    timeline : creator_nb.widgets.timeline.Timeline, optional
        Switched to a new clip when one is made.
    """

    def __init__(self, scene, viewport, timeline=None, **kwargs):
        self.scene, self.viewport, self.timeline = scene, viewport, timeline
        self.clip: Clip | None = None          # the two-endpoint clip being edited
        self.model = None
        self.ghost = None          # the end copy, its label and the line to it
        self.end_label = self.end_line = None
        self.ghost_drag = None
        self.path_points: list = []
        self.drawing = False
        self.path_line = None
        self.animate_button = W.Button(description="Make it move", icon="forward", layout=W.Layout(width="100px"),
                                       tooltip="Place an end copy of the model; the model moves to it (a two-endpoint clip, CREATOR)")
        self.dx = W.FloatSlider(value=0.0, min=-3, max=3, step=0.05, description="end: right", tooltip="Where the end copy stands: left (-) or right (+)",
                                layout=W.Layout(width="220px"))
        self.dy = W.FloatSlider(value=0.0, min=-3, max=3, step=0.05, description="end: up", tooltip="Where the end copy stands: down (-) or up (+)",
                                layout=W.Layout(width="220px"))
        self.turn = W.FloatSlider(value=0.0, min=-180, max=180, step=5, description="end: turn", tooltip="How far the end copy is turned (degrees)",
                                  layout=W.Layout(width="220px"))
        self.grow = W.FloatLogSlider(value=1.0, base=2, min=-2, max=2, step=0.1, description="end: size", tooltip="How big the end copy is (x times the model)",
                                     layout=W.Layout(width="220px"))
        self.draw_button = W.ToggleButton(value=False, description="Draw a path", icon="pencil",
                                          layout=W.Layout(width="110px"),
                                          tooltip="Draw the model's path on the ground (edit mode)")
        self.status = W.HTML()
        self._quiet = False
        self.animate_button.on_click(lambda _: self.handle({"type": "animate"}))
        for s in (self.dx, self.dy, self.turn, self.grow):
            s.observe(lambda c: self._quiet or self.handle({"type": "end"}), "value")
        self.draw_button.observe(lambda c: self.handle({"type": "path_mode", "value": c["new"]}), "value")
        # the ground plane the path is drawn on (invisible, pickable only in path mode)
        self.ground = p3.Mesh(p3.PlaneBufferGeometry(width=400, height=400),
                              p3.MeshBasicMaterial(visible=False, side="DoubleSide"), visible=False,
                              quaternion=tuple(Rotation.from_euler("x", -90, degrees=True).as_quat()))
        viewport.three.children = tuple(viewport.three.children) + (self.ground,)
        self.pickers = {kind: p3.Picker(controlling=self.ground, event=event, all=False)
                        for kind, event in (("down", "mousedown"), ("move", "mousemove"), ("up", "mouseup"))}
        for kind, picker in self.pickers.items():
            picker.point = SENTINEL
            picker.observe(lambda c, k=kind, p=picker: self._picked(k, p), "point")
        viewport.renderer.controls = list(viewport.renderer.controls) + list(self.pickers.values())
        # two sliders a row: the panel stays as narrow as the timeline above it
        self.end_box = W.HBox([self.dx, self.dy, self.turn, self.grow],
                              layout=W.Layout(display="none", flex_flow="row wrap", max_width="480px"))
        # MagicToon's and AnimatedDrawings' motions, the clip's speed, the video export
        from creator_nb.widgets.animate.motions import MotionPanel
        self.motions = MotionPanel(scene, timeline)
        super().__init__([W.HBox([self.animate_button, self.draw_button, self.status],
                                 layout=W.Layout(align_items="center")), self.end_box, self.motions], **kwargs)
        self.add_class("creator-animate-panel")
        scene.observe(self._on_scene_change, ["models", "clips"])

    def _on_scene_change(self, change=None):
        """The end copy goes when its model or its clip does (Make 3D again, Open, a deleted clip)."""
        if self.clip is None:
            return
        if any(m is self.model for m in self.scene.models) and any(c is self.clip for c in self.scene.clips):
            return
        self.clip = self.model = None
        if self.ghost is not None:
            for obj in (self.ghost, self.end_label, self.end_line):
                obj.visible = False
        self.end_box.layout.display = "none"
        self._say("")

    # ------------------------------------------------------------ helpers
    def _selected(self):
        s = self.scene
        if 0 <= s.selection < len(s.models):
            return s.models[s.selection]
        return s.models[0] if s.models else None

    def _say(self, text, kind="info"):
        color = {"info": "#555", "error": "#b00020"}[kind]
        self.status.value = f"<span style='color:{color}'>{text}</span>" if text else ""

    def _add_clip(self, clip):
        self.scene.clips = list(self.scene.clips) + [clip]
        if self.timeline is not None:
            n = len([c for c in self.scene.clips if isinstance(c, Clip)])
            self.timeline.handle({"type": "clip", "value": n - 1})

    # ------------------------------------------------------------ events
    def handle(self, event: dict):
        """Route an event: ``animate``; ``end`` (sliders); ``drag_end`` (point: the copy dragged to);
        ``path_mode`` (value: bool); ``down`` / ``move`` / ``up`` (point on the ground)."""
        kind = event.get("type")
        try:
            if kind == "animate":
                return self.animate()
            if kind == "end":
                return self._update_end()
            if kind == "drag_end":
                return self._drag_end(np.asarray(event["point"], float))
            if kind == "path_mode":
                return self._path_mode(bool(event["value"]))
            if kind in ("down", "move", "up"):
                return self._path_event(kind, event.get("point"))
            raise ValueError(f"unknown animate-panel event {kind!r}")
        except CreatorError as exc:
            self._say(exc.user_message(), "error")
        return None

    def _picked(self, kind, picker):
        point = tuple(picker.point)
        if same_point(point, SENTINEL):
            return
        self.handle({"type": kind, "point": point})

    # ------------------------------------------------------------ two endpoints
    def animate(self) -> Clip:
        """Make the two-endpoint clip for the selected model and show its end copy."""
        m = self._selected()
        if m is None or m.V is None:
            raise AnimationError("There is no model to animate.", "Make a 3D model first.")
        V = np.asarray(m.V, float)
        size = float(np.ptp(V, axis=0).max()) or 1.0
        # beside the model as the user looks at it (to its right on the screen, on the ground),
        # not over it; then the view is fitted so both show
        side = self._screen_right()
        offset = tuple(side * END_OFFSET_WIDTHS * max(float(np.ptp(V @ side)), 0.25 * size))
        self.model = m
        self.clip = two_endpoint_clip(end_position=offset, duration=2.0, model=m,
                                      name=f"{m.name} two endpoints")
        reach = max(3.0, 3.0 * size)      # the sliders reach as far for a big model as for a small one
        self._quiet = True
        try:
            for s in (self.dx, self.dy):
                s.min, s.max, s.step = -reach, reach, reach / 120
            self.dx.value, self.dy.value, self.turn.value, self.grow.value = offset[0], 0.0, 0.0, 1.0
        finally:
            self._quiet = False
        self.end_box.layout.display = "flex"
        self._show_ghost()
        self._add_clip(self.clip)
        # the start: the model where it stands, the copy where it goes
        if self.timeline is not None:
            self.timeline.handle({"type": "scrub", "value": 0.0})
        else:
            self.scene.current_time = 0.0
        self.frame_both()
        mode = getattr(self.viewport, "mode", None)
        if mode is not None:
            mode.layout.display = None    # the copy is dragged in edit mode
        self._say("The blue see-through copy marked <b>end</b> is where the model goes: drag it "
                  "(edit mode) or use the sliders, then press play on the timeline.")
        return self.clip

    def _screen_right(self) -> np.ndarray:
        """(3,) the horizontal direction that points right in the viewport (+x when it is unknown)."""
        cam, controls = getattr(self.viewport, "camera", None), getattr(self.viewport, "controls", None)
        if cam is not None and controls is not None:
            forward = np.subtract(controls.target, cam.position)
            right = np.cross(forward, cam.up)
            right[1] = 0.0
            n = np.linalg.norm(right)
            if n > 1e-9:
                return right / n
        return np.array([1.0, 0.0, 0.0])

    def end_vertices(self) -> np.ndarray:
        """``(n, 3)`` the model's vertices at the end of the two-endpoint clip (where the copy is)."""
        return self.clip.transform_points(np.asarray(self.model.V, float), self.clip.end_time)

    def frame_both(self) -> None:
        """Fit the 3-D view so the model and its end copy both show."""
        if self.clip is None or not hasattr(self.viewport, "frame"):
            return
        self.viewport.frame(np.vstack([np.asarray(self.model.V, float), self.end_vertices()]))

    def _show_ghost(self):
        mesh = self.viewport.mesh_of(self.model)
        geometry = mesh.geometry if mesh is not None else None
        if geometry is None:
            return
        if self.ghost is None:
            self.ghost = p3.Mesh(geometry, p3.MeshLambertMaterial(color=END_COLOR, emissive="#1a3470",
                                                                  transparent=True, opacity=0.5,
                                                                  depthWrite=False),
                                 name="end copy")
            # marked as the end state: a label above it, and a line from the model to it
            tex, ratio = _label_texture("end")
            self.end_label = p3.Sprite(p3.SpriteMaterial(map=tex, depthTest=False, depthWrite=False,
                                                         transparent=True),
                                       name="end label", renderOrder=1000)
            self.end_label_ratio = ratio
            self.end_line = p3.Line(p3.BufferGeometry(),
                p3.LineDashedMaterial(color=END_COLOR, dashSize=0.05, gapSize=0.04, depthTest=False),
                name="end path", renderOrder=999)
            self.viewport.three.children = tuple(self.viewport.three.children) + (
                self.ghost, self.end_label, self.end_line)
            self.ghost_drag = DragController(self.viewport, {"end": self.ghost},
                                             on_drag=lambda key, p: self.handle({"type": "drag_end",
                                                                                 "point": p}))
        else:
            self.ghost.geometry = geometry
        for obj in (self.ghost, self.end_label, self.end_line):
            obj.visible = True
        self._place_ghost()

    def _place_ghost(self):
        if self.ghost is None or self.clip is None:
            return
        pos, rot, sc = self.clip.node_transform(self.clip.end_time)
        with self.ghost.hold_sync():
            self.ghost.position = tuple(map(float, pos))
            self.ghost.quaternion = tuple(map(float, rot))
            self.ghost.scale = tuple(map(float, sc))
        E = self.end_vertices()
        lo, hi = E.min(axis=0), E.max(axis=0)
        h = 0.12 * max(float(np.ptp(np.asarray(self.model.V, float)[:, 1])), 1e-3)
        with self.end_label.hold_sync():
            self.end_label.scale = (h * self.end_label_ratio, h, 1.0)
            self.end_label.position = (float((lo[0] + hi[0]) / 2), float(hi[1] + 0.8 * h),
                                       float((lo[2] + hi[2]) / 2))
        ends = np.array([self.clip.pivot, self.clip.transform_points(self.clip.pivot[None],
                                                                     self.clip.end_time)[0]], np.float32)
        # lineDistance is what three's computeLineDistances makes (dashes need it)
        dist = np.array([0.0, np.linalg.norm(ends[1] - ends[0])], np.float32)
        self.end_line.geometry = line_geometry(ends, lineDistance=dist)

    def _update_end(self):
        if self.clip is None:
            return
        rot = Rotation.from_euler("y", self.turn.value, degrees=True).as_quat()
        z = float(self.clip.model_position[-1, 2])     # the sliders move x and y; depth stays (a drag's)
        self.clip.set_transform_key(self.clip.end_time, position=(self.dx.value, self.dy.value, z),
                                    rotation=rot, scale=self.grow.value, snap=False)
        self._place_ghost()
        if self.timeline is not None:
            self.timeline._after_edit()
            self.timeline.apply(self.scene.current_time)

    def _drag_end(self, point):
        """The end copy was dragged so that its centre is at ``point``."""
        if self.clip is None:
            return
        offset = point - self.clip.pivot
        self._quiet = True
        try:
            self.dx.value = float(np.clip(offset[0], self.dx.min, self.dx.max))
            self.dy.value = float(np.clip(offset[1], self.dy.min, self.dy.max))
        finally:
            self._quiet = False
        rot = Rotation.from_euler("y", self.turn.value, degrees=True).as_quat()
        self.clip.set_transform_key(self.clip.end_time, position=(offset[0], offset[1], offset[2]),
                                    rotation=rot, scale=self.grow.value, snap=False)
        self._place_ghost()

    # ------------------------------------------------------------ motion path
    def _path_mode(self, on):
        if self.draw_button.value != on:
            self.draw_button.value = on
        models = [m for m in self.scene.models if m.V is not None and len(m.V)]
        ground = min(float(np.asarray(m.V)[:, 1].min()) for m in models) if models else 0.0
        self.ground.position = (0.0, ground, 0.0)
        self.ground.visible = on
        mode = getattr(self.viewport, "mode", None)
        if mode is not None and on:
            mode.layout.display = None
            mode.value = "edit"
        self.drawing = False
        self._say("Press and drag on the ground to draw the path." if on else "")

    def _path_event(self, kind, point):
        if not self.ground.visible or point is None:
            return None
        p = np.asarray(point, float).reshape(3)
        if kind == "down":
            self.drawing, self.path_points = True, [p]
        elif kind == "move" and self.drawing:
            self.path_points.append(p)
            if len(self.path_points) % 4 == 0:
                self._draw_line(np.array(self.path_points), "#888888")
        elif kind == "up" and self.drawing:
            self.drawing = False
            if not same_point(p, self.path_points[-1]):
                self.path_points.append(p)
            return self.finish_path(np.array(self.path_points))
        return None

    def finish_path(self, points) -> Clip | None:
        """Smooth a drawn path and make the clip that moves the selected model along it."""
        m = self._selected()
        if m is None:
            raise AnimationError("There is no model to move along the path.", "Make a 3D model first.")
        height = float(np.ptp(np.asarray(m.V)[:, 1])) or 1.0
        try:
            path = drawn_path(points, height=height)
        except CreatorError:
            self._draw_line(np.asarray(points, float), "#d62728")
            raise
        self._draw_line(path.smooth, "#1f77b4")
        duration = path.duration
        base = None
        if self.timeline is not None and self.timeline.clip is not None and self.timeline.clip.n_keys \
                and m.skeleton is not None and list(self.timeline.clip.joint_names) == list(m.skeleton.names):
            base = self.timeline.clip
        points = np.asarray(points, float)
        c = np.asarray(m.V).mean(axis=0)
        # keys are offsets of the model's centre (on the ground) from where it stands now
        pivot = np.array([c[0], float(points[:, 1].mean()), c[2]])
        clip = path_clip(points - pivot, duration=duration, base=base, smooth=SMOOTHING, target=m.name,
                         name=f"{m.name} along a path")
        clip.aim_at(m)
        clip.pivot = pivot
        self._add_clip(clip)
        self._say(f"Path: {path.length:.2f} units, {duration:.1f} s"
                  + (f", playing {base.name!r}" if base is not None else "") + ".")
        return clip

    def _draw_line(self, P, color):
        P = np.asarray(P, np.float32) + np.float32([0, 0.01, 0])
        geo = line_geometry(P)
        if self.path_line is None:
            self.path_line = p3.Line(geo, p3.LineBasicMaterial(color=color, linewidth=2))
            self.viewport.three.children = tuple(self.viewport.three.children) + (self.path_line,)
        else:
            self.path_line.geometry = geo
            self.path_line.material = p3.LineBasicMaterial(color=color, linewidth=2)
