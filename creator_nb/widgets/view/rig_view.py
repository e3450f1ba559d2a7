"""RigView: rigged models in the Viewport as skinned meshes, with draggable joints.

A model with a skeleton and weights is drawn as a pythreejs ``SkinnedMesh``:
the bones are built in the rest pose (bind pose), each vertex carries its four
strongest joints (``skinIndex`` / ``skinWeight``), and a pose reaches the
browser as bone quaternions only, one small message per bone that changed:
the GPU skins the vertices ("send bones, not vertices").

Joints are small spheres parented to their bones and bones are thin rods in one
skinned mesh on the same skeleton (each rod weighted to the joint it hangs from),
so both follow the pose in the browser with no extra messages; they are drawn without depth test after everything
else, so they show through the model. In the viewport's *edit* mode a joint is
dragged with the mouse (:class:`~creator_nb.widgets.view.drag.DragController`);
the drag becomes a pose by CREATOR's joint kinds (:func:`creator_nb.pipelines.rig.posing.drag_joint`),
and one drag is one undoable pose change (:meth:`creator_nb.model.scene.Model.undo_pose`).
In edit mode the draggable joint under the pointer is lightened; a drag also ends
(keeping the pose it reached, one undo step) when the pointer leaves the view or is
seen with no button held (:mod:`creator_nb.widgets.view.pointer`).

Display modes: the texture, the selected bone's weights as per-vertex colours
(MagicToon, Fig. 8: blue = no influence, red = full), a wireframe, or the
normals (as colours, ``0.5 n + 0.5`` of the posed normals, refreshed when a
drag ends). All of them keep ``skinning=True`` (a material cannot be switched to
skinning later in three r97, so each mode makes a new material).

Every widget is a message to the browser and an object it must make, so a rig
is built from few: the joint spheres share one geometry and one material per
colour (a recolour swaps the material), the bones' rods are one skinned mesh on
the same skeleton (each rod weighted to its joint), and a rig rebuilt with
the skeleton and weights it already shows (the viewport rebuilds on each of
them when *Rig* sets both) is the one already built.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pythreejs as p3

from creator_nb.model.scene import Model
from creator_nb.model.skeleton import Pose
from creator_nb.pipelines.rig.posing import drag_joint, fixed_joints, joint_positions
from creator_nb.pipelines.view import normal_colors, weight_colors
from creator_nb.widgets.view.pose_bar import PoseBar
from creator_nb.widgets.three import (
    HANDLE_RENDER_ORDER,
    handle_material,
    hover_color,
    skinned_geometry,
    surface_material,
)
from creator_nb.widgets.view.drag import DragController

__all__ = ["RigView"]

_JOINT = "#ff7a00"
_JOINT_SELECTED = "#00a2ff"
_JOINT_FIXED = "#7a7a7a"
_BONE = "#ffd400"
#: The rods' tapered unit cylinder: radii at its top and bottom in joint-sphere radii.
_ROD_TOP, _ROD_BOTTOM = 0.25, 0.55


def _rest_bones(skeleton, extras) -> list:
    """:func:`creator_nb.widgets.three.rest_bones`, each bone made with its children (leaves first).

    A bone's children are in its first state, so building the tree sends no update message
    per bone (three.js makes the bones the same way).
    """
    J, P = np.asarray(skeleton.J), np.asarray(skeleton.P)
    depth = np.zeros(len(P), np.int64)
    for j in range(len(P)):
        p = P[j]
        while p >= 0:
            depth[j] += 1
            p = P[p]
    bones = [None] * len(P)
    for j in np.argsort(-depth, kind="stable"):
        bones[j] = p3.Bone(name=skeleton.names[j],
                           position=tuple(float(v) for v in (J[j] if P[j] < 0 else J[j] - J[P[j]])),
                           children=tuple(extras(j)) + tuple(bones[c] for c in np.flatnonzero(P == j)))
    return bones


@dataclass
class _Rig:
    model: Model
    mesh: p3.SkinnedMesh
    bones: list
    handles: list
    controller: DragController
    observers: list = field(default_factory=list)
    start: Pose | None = None     # the pose a drag started from
    pose_obj: Pose | None = None  # the Pose instance whose traits are observed
    pose_fn: object = None        # its observer
    built_for: tuple = ()         # the (skeleton, W) objects it shows
    rods: object = None           # the bones drawn as rods: one SkinnedMesh on the same skeleton


class RigView:
    """Skinned meshes and draggable joints for the rigged models of a Viewport.

    The :class:`~creator_nb.widgets.view.viewport.Viewport` asks :meth:`build` for
    the three.js object of every model that :meth:`wants` (one with a skeleton
    and matching weights) and calls :meth:`forget` when the model goes.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
    """

    def __init__(self, viewport):
        self.viewport = viewport
        self._rigs: dict[int, _Rig] = {}
        # A page that connects later (reload, Voila) builds the bones from their current,
        # posed state and would bind there; re-bind at rest whenever a new view appears.
        self._views = 0
        renderer = getattr(viewport, "renderer", None)
        if renderer is not None:
            renderer._view_count = 0
            renderer.observe(self._on_view_count, "_view_count")
        self._parked: _Rig | None = None   # the rig forgotten last, until it is built again or dropped
        self._spare: DragController | None = None   # a dropped rig's controller, parked for the next rig
        self._spare_of: Model | None = None         # the model it served
        self._materials: dict = {}         # shared handle materials, by colour (and "bone")
        self._spheres: dict = {}           # shared joint-sphere geometries, by radius
        viewport.scene.observe(self._drop_parked_if_gone, "models")
        self.selected: tuple[int, int] | None = None   # (id(model), joint)
        self.hovered: tuple[int, int] | None = None    # (id(model), joint) under the pointer, edit mode
        self.bar = PoseBar(viewport.scene, self._target)   # shown once a model is rigged
        # the bar's controls, as the view's own (the panel, the app and tests use them)
        bar = self.bar
        self.display, self.move_root, self.info = bar.display, bar.move_root, bar.info
        self.undo_button, self.redo_button, self.rest_button = bar.undo_button, bar.redo_button, bar.rest_button
        self.display.observe(lambda c: self.restyle(), "value")
        self.move_root.observe(lambda c: self._recolor(), "value")

    # -- the contract for the animation helper ------------------------------------
    def wants(self, model: Model) -> bool:
        """Whether ``model`` is drawn as a skinned mesh."""
        return bool(model.is_rigged)

    def mesh_of(self, model: Model):
        """The SkinnedMesh showing ``model`` (None when it is not rigged or not shown)."""
        rig = self._rigs.get(id(model))
        return None if rig is None else rig.mesh

    def bones_of(self, model: Model) -> list:
        """The model's p3.Bone objects in the skeleton's joint order (names = joint names)."""
        rig = self._rigs.get(id(model))
        return [] if rig is None else list(rig.bones)

    def handles_of(self, model: Model) -> list:
        """The joint spheres, in joint order."""
        rig = self._rigs.get(id(model))
        return [] if rig is None else list(rig.handles)

    def controller_of(self, model: Model):
        rig = self._rigs.get(id(model))
        return None if rig is None else rig.controller

    @property
    def models(self) -> list:
        return [r.model for r in self._rigs.values()]

    # -- building ---------------------------------------------------------------------
    @staticmethod
    def _key(model: Model) -> tuple:
        return (model.skeleton, model.W)

    def _handle_material(self, color: str):
        """The shared always-visible material of colour ``color`` (``"bone"``: the rods')."""
        mat = self._materials.get(color)
        if mat is None:
            mat = (handle_material(_BONE, opacity=0.9, side="BackSide", skinning=True) if color == "bone"
                   else handle_material(color))
            self._materials[color] = mat
        return mat

    def _sphere(self, radius: float):
        geo = self._spheres.get(radius)
        if geo is None:
            geo = self._spheres[radius] = p3.SphereBufferGeometry(radius=radius, widthSegments=12,
                                                                  heightSegments=8)
        return geo

    def build(self, model: Model) -> p3.SkinnedMesh:
        """The three.js object of a rigged model (bones bound in the rest pose, then posed)."""
        parked = self._parked
        if parked is not None and parked.model is model and parked.built_for \
                and all(a is b for a, b in zip(parked.built_for, self._key(model))):
            self._parked = None      # the same rig again (the viewport rebuilds on skeleton, then on W)
            self._rigs[id(model)] = parked
            self._attach(parked)
            return parked.mesh
        self.forget(model)
        self._drop_parked()
        sk = model.skeleton
        J, P = np.asarray(sk.J), np.asarray(sk.P)
        size = float(np.ptp(np.asarray(model.V), axis=0).max()) or 1.0
        radius = 0.022 * size
        sphere = self._sphere(radius)
        handles, fixed = [], fixed_joints(sk)
        for j, name in enumerate(sk.names):
            color = _JOINT_FIXED if fixed[j] and not self.move_root.value else _JOINT
            h = p3.Mesh(sphere, self._handle_material(color), name=f"joint:{name}",
                        renderOrder=HANDLE_RENDER_ORDER + 1)   # in the widget's first state: no update message
            handles.append(h)
        # each bone holds its joint's sphere, then the child bones; the rods are one skinned mesh
        bones = _rest_bones(sk, extras=lambda j: [handles[j]])
        root = bones[sk.root]
        rods = self._rods(J, P, radius, f"bones:{model.name}")
        mesh = p3.SkinnedMesh(skinned_geometry(model), self._material(model), children=[root, rods],
                              frustumCulled=False, name=model.name)
        skeleton = p3.Skeleton(bones=bones)
        mesh.skeleton = skeleton   # binds with the bones at rest
        rods.skeleton = skeleton
        callbacks = dict(
            on_drag=lambda j, p, m=model: self._on_drag(m, j, p),
            on_release=lambda j, p, m=model: self._on_release(m, j, p),
            on_press=lambda j, p, m=model: self._on_press(m, j, p),
            on_select=lambda j, m=model: self.select(m, j),
            position_of=lambda j, m=model: joint_positions(m.skeleton, m.pose)[j],
            can_grab=lambda j, p, m=model: self.refusal(m, j) is None,
            on_hover=lambda j, m=model: self._hover(m, j))
        controller, self._spare = self._spare, None
        if controller is not None:   # its pickers and drag surface are in the page already
            controller.reuse(handles, root=root, **callbacks)
        else:
            controller = DragController(self.viewport, handles, root=root, **callbacks)
        rig = _Rig(model, mesh, bones, handles, controller, built_for=self._key(model), rods=rods)
        self._rigs[id(model)] = rig
        self._attach(rig)
        return mesh

    def prepare(self, model: Model) -> None:
        """Make the drag controller the next rig of ``model`` will use, parked until then.

        Its pickers and drag surface reach the page now (joints being placed, the person busy
        clicking), not after the Rig click with the rig, where each is a redraw more to wait for.
        """
        if self._spare is not None or id(model) in self._rigs:
            return
        idle = p3.Group()
        controller = DragController(self.viewport, {}, root=idle, on_drag=lambda j, p: None)
        controller._idle = idle
        controller.park()
        self._spare, self._spare_of = controller, model

    def _attach(self, rig: _Rig) -> None:
        """Follow the model's pose (observers), pose the bones, show the pose buttons."""
        model = rig.model

        def on_pose(change, rig=rig):
            self._watch_pose(rig)
            self.sync(rig.model)

        model.observe(on_pose, "pose")
        rig.observers = [(model, on_pose, "pose")]
        rig.pose_obj = rig.pose_fn = None
        self._watch_pose(rig)
        self.sync(model)
        self._show_buttons()

    def _rods(self, J, P, radius, name, sides=6):
        """Every bone as a thin tapered rod, all in one SkinnedMesh that each rod's joint moves.

        A rod runs from joint ``j`` (radius ``_ROD_BOTTOM * radius``) to each child
        (``_ROD_TOP * radius``), weighted wholly to ``j``: it follows the pose on the GPU as
        a rod parented to the bone did, from one widget instead of one per bone. It is not
        under the bones, so the joint picker never meets it; only its back faces are drawn
        (as the joint spheres, it shows through the model).
        """
        J, P = np.asarray(J, float), np.asarray(P)
        kids = np.flatnonzero(P >= 0)
        a = np.linspace(0, 2 * np.pi, sides, endpoint=False)
        pos, idx, own = [], [], []
        for n, c in enumerate(kids):
            j = int(P[c])
            d = J[c] - J[j]
            L = float(np.linalg.norm(d)) or 1e-6
            axis = d / L
            u = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
            u /= np.linalg.norm(u)
            v = np.cross(axis, u)
            ring = np.cos(a)[:, None] * u + np.sin(a)[:, None] * v          # (sides, 3)
            pos.append(np.vstack([J[j] + _ROD_BOTTOM * radius * ring, J[c] + _ROD_TOP * radius * ring]))
            i0 = np.arange(sides) + 2 * sides * n
            i1 = (np.arange(sides) + 1) % sides + 2 * sides * n
            quads = np.stack([i0, i1, i1 + sides, i0, i1 + sides, i0 + sides], axis=1).reshape(-1, 3)
            idx.append(quads)   # counter-clockwise seen from outside (u x v = axis)
            own.append(np.full(2 * sides, j))
        pos = np.vstack(pos) if pos else np.zeros((0, 3))
        idx = np.vstack(idx) if idx else np.zeros((0, 3), np.int64)
        own = np.concatenate(own) if own else np.zeros(0, np.int64)
        skin_index = np.zeros((len(own), 4))
        skin_index[:, 0] = own
        skin_weight = np.zeros((len(own), 4))
        skin_weight[:, 0] = 1.0
        geometry = p3.BufferGeometry(
            index=p3.BufferAttribute(np.ascontiguousarray(idx.ravel(), np.uint32), normalized=False),
            attributes={k: p3.BufferAttribute(np.ascontiguousarray(x, np.float32), normalized=False)
                        for k, x in (("position", pos), ("skinIndex", skin_index), ("skinWeight", skin_weight))})
        return p3.SkinnedMesh(geometry, self._handle_material("bone"), name=name, frustumCulled=False,
                              renderOrder=HANDLE_RENDER_ORDER)

    def forget(self, model: Model) -> None:
        """Drop what :meth:`build` made for ``model`` (observers; its pickers go once it is not built again)."""
        rig = self._rigs.pop(id(model), None)
        if rig is None:
            return
        for obj, fn, name in rig.observers:
            obj.unobserve(fn, name)
        rig.observers = []
        if rig.pose_obj is not None:
            rig.pose_obj = rig.pose_fn = None
        self._drop_parked()
        if self.wants(model) and any(m is model for m in self.viewport.scene.models):
            self._parked = rig   # kept: the viewport may build the very same rig next
        elif any(m is model for m in self.viewport.scene.models):
            self._shelve(rig.controller, model)   # unrigged: rigged again soon, most likely
        else:                    # gone: its pickers go
            rig.controller.close()
        if self.selected and self.selected[0] == id(model):
            self.selected = None
        self._show_buttons()

    def _drop_parked(self) -> None:
        rig, self._parked = self._parked, None
        if rig is not None:
            self._shelve(rig.controller, rig.model)

    def _shelve(self, controller: DragController, model: Model) -> None:
        """Keep one dropped controller for the next rig (its pickers stay in the page); close others."""
        if controller is self._spare:
            return
        if self._spare is None:
            controller.park()
            self._spare, self._spare_of = controller, model
        else:
            controller.close()

    def _drop_parked_if_gone(self, change=None) -> None:
        models = self.viewport.scene.models
        if self._parked is not None and not any(m is self._parked.model for m in models):
            rig, self._parked = self._parked, None
            rig.controller.close()
        if self._spare is not None and not any(m is self._spare_of for m in models):
            spare, self._spare = self._spare, None   # the model it served is gone: so are its pickers
            spare.close()

    def _watch_pose(self, rig: _Rig) -> None:
        """Follow in-place changes of the model's Pose object too (an animation may set its traits)."""
        pose = rig.model.pose
        if pose is rig.pose_obj:
            return
        rig.observers = [o for o in rig.observers if o[0] is not rig.pose_obj]
        if rig.pose_obj is not None:
            rig.pose_obj.unobserve(rig.pose_fn, ["rotations", "root_translation"])
        rig.pose_obj = pose
        if pose is not None:
            rig.pose_fn = lambda change, m=rig.model: self.sync(m)
            pose.observe(rig.pose_fn, ["rotations", "root_translation"])
            rig.observers.append((pose, rig.pose_fn, ["rotations", "root_translation"]))

    def _on_view_count(self, change):
        new = change["new"] or 0
        if new > self._views and any(r.model.pose is not None and not r.model.pose.is_identity()
                                     for r in self._rigs.values()):
            self.rebind()
        self._views = new

    def rebind(self, model: Model | None = None) -> None:
        """Bind the skinned mesh(es) again in the rest pose, then pose them.

        three.js binds a SkinnedMesh to the bones' pose at the moment its skeleton
        is assigned; a page connecting after the model was posed gets posed bones
        first. This puts the bones at rest, assigns a new Skeleton (a re-bind), and
        sends the pose again, in that order.
        """
        rigs = self._rigs.values() if model is None else [self._rigs[id(model)]]
        for rig in rigs:
            sk = rig.model.skeleton
            for j, bone in enumerate(rig.bones):
                bone.quaternion = (0.0, 0.0, 0.0, 1.0)
            rig.bones[sk.root].position = tuple(float(v) for v in sk.J[sk.root])
            rig.mesh.skeleton = p3.Skeleton(bones=rig.bones)
            if rig.rods is not None:
                rig.rods.skeleton = rig.mesh.skeleton
            self.sync(rig.model)

    # -- pose -> bones --------------------------------------------------------------
    def sync(self, model: Model) -> int:
        """Set the bones' quaternions (and the root's position) from ``model.pose``.

        Returns the number of bones whose values changed (each is one message).
        """
        rig = self._rigs.get(id(model))
        if rig is None:
            return 0
        sk, pose = model.skeleton, model.pose
        k = sk.k
        q = np.tile([0.0, 0.0, 0.0, 1.0], (k, 1)) if pose is None or pose.rotations is None \
            else np.asarray(pose.rotations)
        tr = np.zeros(3) if pose is None else np.asarray(pose.root_translation)
        changed = 0
        for j, bone in enumerate(rig.bones):
            quat = tuple(float(v) for v in q[j])
            if tuple(bone.quaternion) != quat:
                bone.quaternion = quat
                changed += 1
        r = sk.root
        pos = tuple(float(v) for v in np.asarray(sk.J[r]) + tr)
        if tuple(rig.bones[r].position) != pos:
            rig.bones[r].position = pos
            changed += 1
        return changed

    # -- dragging -------------------------------------------------------------------
    def refusal(self, model, j) -> str | None:
        """Why joint ``j`` of ``model`` cannot be dragged now (None: it can)."""
        if self.move_root.value:
            return None
        P, names = model.skeleton.P, model.skeleton.names
        if P[j] < 0:
            return (f"The root joint {names[j]!r} is fixed (CREATOR); tick "
                    "'dragging the root moves the model' to move the whole model.")
        if fixed_joints(model.skeleton)[j]:
            return (f"{names[j]!r} is where a limb hangs from the body: it stays, and turns when a joint "
                    "of its limb is dragged.")
        p = int(P[j])
        if P[p] < 0 and np.count_nonzero(P == p) > 1:
            return (f"{names[j]!r} hangs from the fixed root {names[p]!r}: turning it would turn the whole "
                    "model. Drag a joint further out, or tick 'dragging the root moves the model'.")
        return None

    def _on_press(self, model, j, point):
        rig = self._rigs[id(model)]
        why = self.refusal(model, j)
        if why is not None:
            self._say(why, "warn")
            return False
        rig.start = model.pose
        return True

    def _hover(self, model, j) -> None:
        """The draggable joint under the pointer (None: none) is lightened."""
        new = None if j is None else (id(model), int(j))
        if new is None and (self.hovered is None or self.hovered[0] != id(model)):
            return                        # another model's joint stays hovered
        if new != self.hovered:
            self.hovered = new
            self._recolor()

    def _on_drag(self, model, j, point):
        new = drag_joint(model.skeleton, model.pose, j, point, move_root=self.move_root.value,
                         ray_origin=self.viewport.camera.position)   # the joint stays under the pointer
        model.set_pose(new, undoable=False)

    def _on_release(self, model, j, point):
        rig = self._rigs.get(id(model))
        if rig is None:
            return
        if rig.start is not model.pose:
            model.record_pose(rig.start if rig.start is not None else Pose.identity(model.skeleton))
        rig.start = None
        self._show_buttons()
        why = {"leave": "the pointer left the view",
               "buttons": "the mouse button was released outside the view"}.get(rig.controller.ended_by)
        if why:
            self._say(f"The drag of {model.skeleton.names[j]!r} ended because {why}; the pose is kept "
                      "(undo pose takes it back).")
        if self.display.value == "normals":
            self.restyle()   # normal colours of the new pose

    def drag(self, model: Model, joint, path) -> None:
        """Drag ``joint`` (index or name) of ``model`` through the points ``path`` (m, 3), as the mouse would."""
        j = model.skeleton.index(joint) if isinstance(joint, str) else int(joint)
        ctl = self.controller_of(model)
        X = joint_positions(model.skeleton, model.pose)
        mode = getattr(self.viewport, "mode", None)
        old = None if mode is None else mode.value
        if mode is not None:
            mode.value = "edit"
        try:
            ctl.handle({"type": "press", "object": ctl.handles[j], "point": X[j]})
            for p in np.asarray(path, float).reshape(-1, 3):
                ctl.handle({"type": "move", "object": ctl.plane, "point": p})
            ctl.handle({"type": "release", "object": ctl.backdrop, "point": (0, 0, -200)})
        finally:
            if mode is not None:
                mode.value = old

    # -- selection and display ---------------------------------------------------------
    def select(self, model: Model, joint: int | None) -> None:
        """Highlight ``joint`` of ``model`` (its bone's weights show in the weights mode)."""
        self.selected = None if joint is None else (id(model), int(joint))
        self._recolor()
        if joint is not None:
            sk = model.skeleton
            self._say(f"Joint {sk.names[joint]!r} ({'root' if sk.P[joint] < 0 else sk.kinds[joint]}).")
        if self.display.value == "weights":
            self.restyle()

    def _recolor(self) -> None:
        """Joint colours: selected, fixed root, or draggable."""
        for rig in self._rigs.values():
            fixed = fixed_joints(rig.model.skeleton) & (not self.move_root.value)
            for j, h in enumerate(rig.handles):
                sel = self.selected == (id(rig.model), j)
                color = _JOINT_SELECTED if sel else (_JOINT_FIXED if fixed[j] else _JOINT)
                if self.hovered == (id(rig.model), j):
                    color = hover_color(color)
                if h.material.color != color:
                    h.material = self._handle_material(color)

    def weight_column(self, model: Model) -> int | None:
        """The weight column shown for the selected joint: its own frame, or its parent's for a leaf."""
        if self.selected is None or self.selected[0] != id(model):
            return None
        j = self.selected[1]
        P = model.skeleton.P
        return j if (P == j).any() or P[j] < 0 else int(P[j])

    def _material(self, model: Model):
        mode = self.display.value
        if mode == "normals":
            # three's MeshNormalMaterial cannot skin in pythreejs: normals as vertex colours instead
            return p3.MeshBasicMaterial(color="#ffffff", vertexColors="VertexColors", skinning=True)
        if mode == "wireframe":
            return p3.MeshBasicMaterial(color="#303030", wireframe=True, skinning=True)
        if mode == "weights":
            return p3.MeshLambertMaterial(color="#ffffff", vertexColors="VertexColors", skinning=True)
        return surface_material(model, toon=self.viewport.toon_for(model), skinning=True)

    def restyle(self) -> None:
        """Apply the display mode to every rigged mesh."""
        for rig in self._rigs.values():
            if self.display.value == "weights":
                col = self.weight_column(rig.model)
                w = np.zeros(rig.model.n_vertices) if col is None else np.asarray(rig.model.W)[:, col]
                rig.mesh.geometry.attributes["color"].array = weight_colors(w)
            elif self.display.value == "normals":
                rig.mesh.geometry.attributes["color"].array = normal_colors(rig.model.posed_vertices(),
                                                                            rig.model.F)
            rig.mesh.material = self._material(rig.model)

    # -- undo ----------------------------------------------------------------------------
    def _target(self):
        m = self.viewport.scene.selected
        if m is not None and id(m) in self._rigs:
            return m
        return next(iter(self._rigs.values())).model if self._rigs else None

    def undo(self) -> bool:
        """Undo the last pose change of the selected rigged model."""
        return self.bar.undo()

    def redo(self) -> bool:
        return self.bar.redo()

    def rest_pose(self) -> None:
        """Back to the rest pose (undoable)."""
        self.bar.rest_pose()

    def _show_buttons(self) -> None:
        self.bar.refresh(shown=bool(self._rigs))

    def _say(self, text: str, kind: str = "info") -> None:
        self.bar.say(text, kind)
