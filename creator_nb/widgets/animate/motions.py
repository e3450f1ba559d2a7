"""MotionPanel: give a rigged model a motion from the app, set its speed, and film the animation.

* **Moves** (MagicToon, Feng et al., Sec. 4.4, Fig. 9: predefined character
  motions): jump, run, walk, wave for the selected rigged model; each press adds
  a clip, picked in the timeline's clip menu.
* **Motion file** (AnimatedDrawings, Smith et al., *A method for animating
  children's drawings of the human figure*: BVH motion capture retargeted onto
  the character): an uploaded BVH file, its joint map detected from its names
  (CMU, Mixamo/Rokoko, AnimatedDrawings naming; the status says which), or given
  by an uploaded **joint map** (AnimatedDrawings' retarget YAML), which also
  drives figures that are not people (four legs, more arms). A **joint file**
  (AnimatedDrawings' ``char_cfg.yaml``, or a TGF skeleton) rigs the model with
  named joints first.
* **Speed** retimes the clip the timeline plays (its keys: every view, the
  scene file and the GLB play it so); *loop* is the timeline's.
* **Export video**: the 3-D view's animation (MP4, or GIF with a see-through
  background) or the AR photo's, with the app's progress bar.

Every control goes through :meth:`MotionPanel.handle` with a payload, so tests
drive it without a browser.
"""
from __future__ import annotations

import base64
import html
from pathlib import Path

import ipywidgets as W

from creator_nb.errors import AnimationError, CreatorError
from creator_nb.model.clip import Clip
from creator_nb.pipelines.animate.motion_files import (builtin_clip, clip_speed, motion_clip, motion_from_bytes,
                                                       retarget_config_from_bytes, set_speed)
from creator_nb.pipelines.animate.motions import MOTIONS

__all__ = ["MotionPanel", "VIDEO_CHOICES"]

#: The video menu: label -> (suffix, source, transparent).
VIDEO_CHOICES = {"MP4 of the 3-D view": (".mp4", "view", False),
                 "GIF of the 3-D view": (".gif", "view", False),
                 "see-through GIF": (".gif", "view", True),
                 "MP4 of the photo": (".mp4", "photo", False),
                 "GIF of the photo": (".gif", "photo", False)}

#: Videos up to this size also get a download link (Voila: the file is on the server).
DOWNLOAD_LINK_BYTES = 20 << 20

EVENTS = ("move", "bvh", "joint_map", "forget_map", "speed", "video", "joint_file")


def _upload_item(value):
    """(name, bytes) of a FileUpload's first file (ipywidgets 8 tuples of dicts, or 7's dicts)."""
    if not value:
        return None
    item = value[0] if isinstance(value, (tuple, list)) else next(iter(value.values()))
    if isinstance(item, dict):
        return item.get("name", "file"), bytes(item["content"])
    return getattr(item, "name", "file"), bytes(item.content)


class MotionPanel(W.VBox):
    """Motions for the selected rigged model, the clip's speed, and the video export.

    Parameters
    ----------
    scene : Scene
    timeline : creator_nb.widgets.timeline.Timeline, optional
        Switched to each new clip; its clip is the one *speed* retimes.
    progress : callable(fraction or None, step), optional
        The app's progress bar (None hides it).
    """

    def __init__(self, scene, timeline=None, progress=None, **kwargs):
        self.scene, self.timeline, self.progress = scene, timeline, progress
        self.config = None               # (name, {char joint: (bvh a, bvh b)}) from a joint-map upload
        self._motion = None              # (name, Motion) of the last motion file, retried with a new map
        self.last_video: Path | None = None
        lay = W.Layout
        self.move = W.Dropdown(options=list(MOTIONS), value="jump", description="move",
                               layout=lay(width="160px"),
                               tooltip="MagicToon's predefined character motions (jump, run, walk, wave)")
        self.add_button = W.Button(description="Add move", icon="child", layout=lay(width="105px"),
                                   tooltip="Give the rigged model this move (a new clip in the timeline's menu)")
        self.add_button.add_class("creator-add-move")
        self.bvh_upload = W.FileUpload(accept=".bvh", multiple=False, description="Motion file",
                                       layout=lay(width="130px"),
                                       tooltip="A BVH motion-capture file, retargeted onto the rig "
                                               "(AnimatedDrawings' BVH retargeting)")
        self.bvh_upload.add_class("creator-bvh-upload")
        self.map_upload = W.FileUpload(accept=".yaml,.yml", multiple=False, description="Joint map",
                                       layout=lay(width="125px"),
                                       tooltip="AnimatedDrawings' retarget file (char_joint_bvh_joints_mapping): "
                                               "which motion joints move which rig joints, for animals and "
                                               "figures with more arms")
        self.map_upload.add_class("creator-map-upload")
        self.joint_upload = W.FileUpload(accept=".yaml,.yml,.tgf", multiple=False, description="Joint file",
                                         layout=lay(width="125px"),
                                         tooltip="Rig the model from a joint file: AnimatedDrawings' char_cfg.yaml "
                                                 "(joints on the drawing, named) or a TGF skeleton")
        self.joint_upload.add_class("creator-joint-upload")
        self.forget_button = W.Button(description="", icon="times", layout=lay(width="34px", display="none"),
                                      tooltip="Forget the joint map: match joints by their names again")
        self.speed = W.FloatLogSlider(value=1.0, base=2, min=-2, max=2, step=0.25, description="speed",
                                      readout_format=".2f", continuous_update=False, layout=lay(width="240px"),
                                      tooltip="How fast the clip plays (its keys are retimed)")
        self.speed.add_class("creator-speed")
        self.video_kind = W.Dropdown(options=list(VIDEO_CHOICES), value="MP4 of the 3-D view",
                                     layout=lay(width="190px"),
                                     tooltip="What to film: the 3-D view (MP4, GIF, see-through GIF) or the photo")
        self.video_button = W.Button(description="Export video", icon="film", layout=lay(width="125px"),
                                     tooltip="Film the animation, frame by frame, as a video file")
        self.video_button.add_class("creator-export-video")
        self.status = W.HTML()
        self.status.add_class("creator-motion-status")
        self._quiet = False
        self.add_button.on_click(lambda _: self.handle({"type": "move", "value": self.move.value}))
        self.bvh_upload.observe(self._on_bvh_upload, "value")
        self.map_upload.observe(self._on_map_upload, "value")
        self.joint_upload.observe(self._on_joint_upload, "value")
        self.forget_button.on_click(lambda _: self.handle({"type": "forget_map"}))
        self.speed.observe(lambda c: self._quiet or self.handle({"type": "speed", "value": c["new"]}), "value")
        self.video_button.on_click(lambda _: self.handle({"type": "video", "value": self.video_kind.value}))
        # rows wrap: the panel stays as narrow as the 3-D view above it
        row = lambda *ws: W.HBox(list(ws), layout=lay(flex_flow="row wrap", align_items="center",
                                                      max_width="480px"))
        super().__init__([row(self.move, self.add_button, self.bvh_upload, self.map_upload, self.forget_button,
                              self.joint_upload),
                          row(self.speed, self.video_kind, self.video_button), self.status], **kwargs)
        self.add_class("creator-motion-panel")
        scene.observe(self._show_speed, ["clips", "clip_index"])
        self._show_speed()

    # ------------------------------------------------------------ helpers
    def _say(self, text, kind="info"):
        color = {"info": "#555", "ok": "#1b7f3b", "error": "#b00020"}[kind]
        self.status.value = f"<span style='color:{color}' data-kind='{kind}'>{text}</span>" if text else ""

    def _model(self):
        s = self.scene
        rigged = [m for m in s.models if m.skeleton is not None]
        if 0 <= s.selection < len(s.models) and s.models[s.selection].skeleton is not None:
            return s.models[s.selection]
        if len(rigged) == 1:
            return rigged[0]
        raise AnimationError("There is no rigged model to move." if not rigged else
                             "Several rigged models: select the one to move.",
                             "Rig the model first (the Rig tab)." if not rigged else "Click it in the 3-D view.")

    def _add(self, clip):
        self.scene.add_clip(clip, model=self._model())
        n = len([c for c in self.scene.clips if isinstance(c, Clip)])
        if self.timeline is not None:
            self.timeline.handle({"type": "clip", "value": n - 1})
        else:
            self.scene.clip_index = n - 1

    def _current_clip(self):
        from creator_nb.pipelines.animate.playback import active_clip
        return active_clip(self.scene)

    def _show_speed(self, change=None):
        clip = self._current_clip()
        self._quiet = True
        try:
            self.speed.value = clip_speed(clip) if clip is not None else 1.0
        finally:
            self._quiet = False

    # ------------------------------------------------------------ events
    def handle(self, event: dict):
        """Route an event: ``move`` (value: a built-in motion), ``bvh`` / ``joint_map`` (name, content:
        an upload), ``forget_map``, ``speed`` (value: > 0), ``video`` (value: a :data:`VIDEO_CHOICES` label,
        optional path)."""
        kind = event.get("type")
        if kind not in EVENTS:
            raise ValueError(f"unknown motion-panel event {kind!r}")
        try:
            if kind == "move":
                return self.add_move(event["value"])
            if kind == "bvh":
                return self.add_motion_file(event["name"], event["content"])
            if kind == "joint_map":
                return self.set_joint_map(event["name"], event["content"])
            if kind == "forget_map":
                self.config = None
                self.forget_button.layout.display = "none"
                self._say("Joint map forgotten: motion files are matched by their joint names again.")
                return None
            if kind == "speed":
                return self.set_speed(float(event["value"]))
            if kind == "joint_file":
                return self.rig_from_file(event["name"], event["content"])
            if kind == "video":
                return self.export_video(event.get("value", self.video_kind.value), event.get("path"))
        except CreatorError as exc:
            self._say("⚠ " + html.escape(exc.user_message()), "error")
        return None

    def add_move(self, name) -> Clip:
        """Give the selected rigged model built-in motion ``name`` as a new clip, shown on the timeline."""
        m = self._model()
        result = builtin_clip(m, name)
        self._add(result.clip)
        self._say(f"Added <b>{html.escape(result.clip.name)}</b> ({result.clip.end_time:.1f} s, "
                  f"{result.driven} joints move). Press play on the timeline.", "ok")
        return result.clip

    def add_motion_file(self, name, content) -> Clip | None:
        """Retarget an uploaded BVH file onto the selected rigged model (the joint map held, else its names)."""
        motion = motion_from_bytes(content, name)
        self._motion = (name, motion)
        return self._retarget()

    def _retarget(self):
        name, motion = self._motion
        m = self._model()
        cfg_name, cfg = self.config if self.config is not None else ("", None)
        result = motion_clip(m, motion, config=cfg, config_name=cfg_name, name=f"{m.name} {Path(name).stem}")
        self._add(result.clip)
        self._say(f"Added <b>{html.escape(result.clip.name)}</b> from {html.escape(name)}: "
                  f"{motion.n_frames} frames, {result.clip.end_time:.1f} s; joint map: "
                  f"<b>{html.escape(result.joint_map)}</b>, {result.driven} of {m.skeleton.k} joints driven.", "ok")
        return result.clip

    def set_joint_map(self, name, content):
        """Hold an uploaded AnimatedDrawings retarget file for the motion files (and retry the last one)."""
        self.config = (name, retarget_config_from_bytes(content, name))
        self.forget_button.layout.display = None
        if self._motion is not None:
            try:
                return self._retarget()
            except CreatorError as exc:      # the map is kept for the next motion file
                self._say(f"Joint map {html.escape(name)} kept, but it does not fit the last motion file "
                          f"({html.escape(exc.user_message())}). Now upload a motion file for it.", "error")
                return None
        self._say(f"Joint map {html.escape(name)}: {len(self.config[1])} rig joints. Now upload a motion file.",
                  "ok")
        return None

    def set_speed(self, speed) -> None:
        """Retime the timeline's clip to play ``speed`` times as fast as it was made."""
        clip = self._current_clip()
        if clip is None:
            raise AnimationError("There is no clip to speed up or slow down.", "Add a move first.")
        set_speed(clip, speed)
        if self.timeline is not None:
            self.timeline._after_edit()
        self._show_speed()
        self._say(f"{html.escape(clip.name)} plays at ×{speed:.2f}: {clip.end_time:.2f} s.", "ok")

    def rig_from_file(self, name, content) -> bool:
        """Rig the selected model from an uploaded joint file (AnimatedDrawings' char_cfg.yaml or TGF):
        its joints, with their names, and bone-heat weights; True when rigged."""
        import warnings

        from creator_nb.errors import RigWarning
        from creator_nb.pipelines.animate.motion_files import joint_file_skeleton
        from creator_nb.pipelines.rig.rigging import rig_model

        s = self.scene
        m = s.models[s.selection] if 0 <= s.selection < len(s.models) else (s.models[0] if len(s.models) == 1
                                                                            else None)
        if m is None or m.V is None:
            raise AnimationError("There is no model to rig." if not s.models else "Several models: select one.",
                                 "Make a 3D model first." if not s.models else "Click it in the 3-D view.")
        drawing = getattr(s, "drawing", None)
        scale = float(getattr(getattr(drawing, "image", None), "scale", 1.0) or 1.0)
        sk = joint_file_skeleton(m, content, name, scale=scale)
        self._progress(0.3, "weights")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RigWarning)
                notes = rig_model(m, sk, allow_outside=True) or []
        finally:
            self._progress(None, "")
        note = (" Note: " + html.escape(" ".join(map(str, notes)))) if notes else ""
        self._say(f"Rigged {html.escape(m.name)} from {html.escape(name)}: {sk.k} joints "
                  f"({html.escape(', '.join(sk.names[:6]))}{'…' if sk.k > 6 else ''}).{note}", "ok")
        return True

    def _on_joint_upload(self, change):
        item = _upload_item(change["new"])
        if item is None:
            return
        try:
            self.handle({"type": "joint_file", "name": item[0], "content": item[1]})
        finally:
            self.joint_upload.value = ()

    def _on_bvh_upload(self, change):
        item = _upload_item(change["new"])
        if item is None:
            return
        try:
            self.handle({"type": "bvh", "name": item[0], "content": item[1]})
        finally:
            self.bvh_upload.value = ()          # the same file again uploads again

    def _on_map_upload(self, change):
        item = _upload_item(change["new"])
        if item is None:
            return
        try:
            self.handle({"type": "joint_map", "name": item[0], "content": item[1]})
        finally:
            self.map_upload.value = ()

    # ------------------------------------------------------------ video
    def _progress(self, fraction, step="video"):
        if self.progress is not None:
            self.progress(fraction, step)

    def export_video(self, choice, path=None) -> Path:
        """Film the scene's animation as the menu's ``choice`` says; the file goes to ``path``
        (default ``animation.mp4`` / ``animation.gif`` beside the notebook) and a download link
        shows in the status line."""
        from creator_nb.pipelines.video import export_video

        if choice not in VIDEO_CHOICES:
            raise AnimationError(f"there is no video kind {choice!r}.", f"Choose one of: {', '.join(VIDEO_CHOICES)}.")
        suffix, source, transparent = VIDEO_CHOICES[choice]
        path = Path(path) if path is not None else Path(f"animation{'-photo' if source == 'photo' else ''}{suffix}")
        self._say("Filming the animation…")
        self.video_button.disabled = True
        self._progress(0.0)
        try:
            written = export_video(self.scene, path, source=source, transparent=transparent,
                                   progress=lambda f: self._progress(f))
        finally:
            self.video_button.disabled = False
            self._progress(None, "")
        self.last_video = written
        size = written.stat().st_size
        link = ""
        if size <= DOWNLOAD_LINK_BYTES:
            mime = "video/mp4" if suffix == ".mp4" else "image/gif"
            data = base64.b64encode(written.read_bytes()).decode("ascii")
            link = (f" <a download='{html.escape(written.name)}' href='data:{mime};base64,{data}' "
                    "class='creator-download'>Download it</a>.")
        self._say(f"Wrote {html.escape(str(written))} ({size / 1e6:.2f} MB).{link}", "ok")
        return written

    def close(self):
        self.scene.unobserve(self._show_speed, ["clips", "clip_index"])
        super().close()
