"""The AR view shows the pose and motion the 3-D view shows at the scene's time, and plays with it.

A mixin of :class:`creator_nb.widgets.ar.view.ARView`: the models' shared geometries take the
shape :func:`creator_nb.pipelines.animate.playback.shown_vertices` gives them (a pose being edited by
hand, else the playing clip's at ``scene.current_time``), and while the scene plays, the placed
models the clip moves play in the browser too (an AnimationMixer on a copy of each). A copy that
plays a clip of its own (``Placement.clip``, :mod:`creator_nb.pipelines.ar.clips`) is drawn with a
geometry of its own showing that clip, and plays it.
"""
from __future__ import annotations

import numpy as np
import pythreejs as p3

from creator_nb.pictures.view_setup import PLAIN_COLOR
from creator_nb.widgets.ar import three
from creator_nb.widgets.three import model_geometry

__all__ = ["Posing"]

#: Clip traits whose change redraws the pose shown.
CLIP_TRAITS = ["times", "rotations", "root_translation", "model_times", "model_position",
               "model_rotation", "model_scale", "pivot", "duration", "loop", "interpolation",
               "target", "target_uid", "joint_names"]


class Posing:
    """Pose following and browser playback for the AR view (needs ``scene``, ``root``, ``_shared``)."""

    def _init_posing(self):
        self._edited = set()     # id(model) whose pose the user changed since the time last moved
        self._posed_models, self._posed_clips, self._pose_objs = [], [], []
        self._playing = {}       # placement index -> (group, action, static mesh) while the scene plays
        self.scene.observe(self._on_time, ["current_time", "clip_index"])
        self.scene.observe(self._on_clips, "clips")
        self.scene.observe(self._on_playing, "playing")
        self._watch_poses()
        self._on_clips()

    def _watch_poses(self):
        for m in self._posed_models:
            m.unobserve(self._on_pose, "pose")
        self._posed_models = list(self.scene.models)
        for m in self._posed_models:
            m.observe(self._on_pose, "pose")
        self._watch_pose_objects()

    def _watch_pose_objects(self):
        """Follow in-place changes of the models' Pose objects too (code may set their traits)."""
        for pose, fn in self._pose_objs:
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
            c.unobserve(self._on_time, CLIP_TRAITS)
        self._posed_clips = [c for c in self.scene.clips if isinstance(c, Clip)]
        for c in self._posed_clips:
            c.observe(self._on_time, CLIP_TRAITS)
        self._sync_clip_menu()
        self._on_time()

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

    def shown_pose(self, model):
        """The pose ``model`` shows: the one being edited, else the clip's at the scene's time (or its own)."""
        from creator_nb.pipelines.animate.playback import pose_at
        return model.pose if id(model) in self._edited else pose_at(self.scene, model)

    def shown_vertices(self, model) -> np.ndarray:
        """``(n, 3)`` vertices of ``model`` as drawn in the photo: the 3-D view's pose at the scene's time."""
        from creator_nb.pipelines.animate.playback import shown_vertices
        return shown_vertices(self.scene, model, pose=model.pose if id(model) in self._edited else None)

    def _geometry_of(self, p, model):
        """The geometry and material placement ``p`` is drawn with: its model's shared ones, or,
        for a copy playing a clip of its own (``p.clip``), a geometry shared by the copies of that
        model playing that clip."""
        geom, mat = self._shared(model)
        if p.clip is None:
            return geom, mat
        key = (id(model), p.clip)
        if key not in self._own or self._own[key][0] is not model:
            own = model_geometry(model)
            self._own[key] = (model, own)
            three.set_shape(own, self._own_vertices(p, model), model.F)
        return self._own[key][1], mat

    def _own_vertices(self, p, model):
        """``(n, 3)`` vertices of a copy playing its own clip at the scene's time."""
        from creator_nb.pipelines.animate.playback import vertices_at
        from creator_nb.pipelines.ar.clips import placement_clip
        clip = placement_clip(self.scene, p)
        t = float(self.scene.current_time)
        return vertices_at(model, clip, float(clip.local_time(t)) if clip is not None else t,
                           pose=None if clip is not None else model.pose)

    def _repose(self):
        """Put the shown poses into the shared geometries (in place) and move the shadows."""
        shown = {}
        for key, (model, geom, _) in self._geometries.items():
            shown[key] = self.shown_vertices(model)
            three.set_shape(geom, shown[key], model.F)
        ar = self.ar
        if ar is None or ar.plane is None:
            return
        own = {}
        for p in ar.placements:     # copies playing clips of their own, at the scene's time
            key = (id(self._model_of(p)), p.clip) if 0 <= p.model < len(self.scene.models) else None
            if key in self._own and key not in own:
                own[key] = self._own_vertices(p, self._own[key][0])
                three.set_shape(self._own[key][1], own[key], self._own[key][0].F)
        for c in self.root.children:
            name = getattr(c, "name", "")
            if name.startswith("shadow "):
                i = int(name.split()[1])
                if i < len(ar.placements) and 0 <= ar.placements[i].model < len(self.scene.models):
                    p = ar.placements[i]
                    m = self._model_of(p)
                    three.place_shadow(c, p, m.V, shown.get(id(m)) if p.clip is None else own.get((id(m), p.clip)))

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
        from creator_nb.pipelines.animate.playback import play_position, vertices_at
        from creator_nb.widgets.mixer import clip_action, skinned_copy

        from creator_nb.pipelines.ar.clips import placement_clip

        ar = self.ar
        if ar is None or ar.plane is None:
            return
        now = play_position(self.scene)
        static = {c.name: c for c in self.instance_meshes()}
        starts = {}
        for i, p in enumerate(ar.placements):
            mesh = static.get(f"placement {i}")
            if mesh is None or p.walk is not None or not 0 <= p.model < len(self.scene.models):
                continue
            clip = placement_clip(self.scene, p)    # each copy its own clip, or the scene's
            if clip is None:
                continue
            model = self._model_of(p)
            _, mat = self._shared(model)
            if clip.n_keys and model.is_rigged:
                look = {"map": mat.map} if getattr(mat, "map", None) is not None else {"color": PLAIN_COLOR}
                child = skinned_copy(model, p3.MeshLambertMaterial(side="DoubleSide", transparent=True,
                                                                   skinning=True, **look), name=model.name)
            else:   # the pose it has (the tracks move the whole model)
                U = vertices_at(model, None, 0.0, pose=self.shown_pose(model))
                child = p3.Mesh(three.shown_geometry(model, U), mat, name=model.name)
            made = clip_action(child, model, clip)
            if made is None:
                continue
            starts[i] = float(clip.local_time(now))
            group = p3.Group(children=[child], name=f"playing {i}", position=mesh.position,
                             quaternion=mesh.quaternion, scale=mesh.scale)
            mesh.visible = False
            self._playing[i] = (group, made[1], mesh)
        if self._playing:
            # in the scene first: an action played on objects the page has not drawn yet does not run
            self.root.children = tuple(self.root.children) + tuple(g for g, _, _ in self._playing.values())
            for i, (_, action, _) in self._playing.items():
                action.time, action.timeScale = starts[i], 1.0
                action.play()

    def _stop_play(self):
        playing, self._playing = self._playing, {}
        for group, action, mesh in playing.values():
            action.stop()
            mesh.visible = True
        if playing:
            gone = {id(g) for g, _, _ in playing.values()}
            self.root.children = tuple(c for c in self.root.children if id(c) not in gone)


def _same_pose(a, b) -> bool:
    """Whether two poses have the same rotations and root translation."""
    if a.rotations is None or b.rotations is None:
        return a.rotations is None and b.rotations is None
    return (np.shape(a.rotations) == np.shape(b.rotations) and np.allclose(a.rotations, b.rotations)
            and np.allclose(a.root_translation, b.root_translation))
