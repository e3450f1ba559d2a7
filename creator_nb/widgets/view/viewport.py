"""Viewport: the scene's models in three.js (pythreejs), textured and lit.

A view of :class:`creator_nb.model.scene.Scene`. Normals are computed in numpy and
sent with the geometry (three's ``computeVertexNormals`` is lost when it runs
before a page connects). When a model's vertices change (deformation,
animation) the position and normal arrays are replaced in place; a new
geometry is built only when the topology changes. Rigged models (a skeleton and
weights) are drawn by :class:`~creator_nb.widgets.view.rig_view.RigView` (``viewport.rig``)
as skinned meshes posed by bone quaternions, with joints dragged in the *edit* mode of
the ``mode`` toggle.
"""
from __future__ import annotations

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.model.scene import Model, Scene
from creator_nb.pictures.view_setup import BACKGROUND, DEFAULT_CAMERA, DEFAULT_LIGHTS
from creator_nb.widgets.three import has_uv, model_geometry, set_surface, surface_material

__all__ = ["Viewport"]

#: Model traits whose change redraws the model.
_WATCHED = ["V", "F", "UV", "texture", "skeleton", "W"]


class Viewport(W.VBox):
    """An orbitable 3-D view of the scene's models.

    Parameters
    ----------
    scene : Scene
    width, height : int
        Pixels.
    toon : bool
        Tone-based (toon) shading instead of smooth Lambert shading for every
        model; models whose ``meta['shading']`` is ``'toon'`` (MagicToon's
        regions) always get it.
    """

    def __init__(self, scene: Scene | None = None, width: int = 420, height: int = 420,
                 toon: bool = False, **kwargs):
        self.scene = scene if scene is not None else Scene()
        cam = DEFAULT_CAMERA
        self.camera = p3.PerspectiveCamera(position=list(cam.position), up=list(cam.up), fov=cam.fov,
                                           aspect=width / height, near=cam.near, far=cam.far)
        self.root = p3.Group()
        # an explicit shadow object: without one three r97 logs "t.on is not a function"
        lights = [p3.DirectionalLight(color=L.color, position=list(L.position), intensity=L.intensity,
                                      shadow=p3.DirectionalLightShadow())
                  for L in DEFAULT_LIGHTS.directional]
        self.three = p3.Scene(children=[self.root, self.camera, *lights,
                                        p3.AmbientLight(color=DEFAULT_LIGHTS.ambient_color,
                                                        intensity=DEFAULT_LIGHTS.ambient)],
                              background=None)
        self.controls = p3.OrbitControls(controlling=self.camera, target=list(cam.target))
        self.renderer = p3.Renderer(camera=self.camera, scene=self.three, controls=[self.controls],
                                    width=width, height=height, antialias=True,
                                    clearColor=BACKGROUND, clearOpacity=1.0)
        self.renderer.add_class("creator-viewport")
        self.toon = W.Checkbox(value=toon, description="toon shading", indent=False,
                               layout=W.Layout(width="120px"))
        self.reset_button = W.Button(description="reset view", icon="crosshairs",
                                     layout=W.Layout(width="110px"))
        self.info = W.HTML("")
        # orbit: the mouse turns the view; edit: it drags handles (joints), see widgets/view/drag.py.
        # Hidden until something in the view can be dragged.
        self.mode = W.ToggleButtons(options=[("orbit", "orbit"), ("edit", "edit")], value="orbit",
                                    tooltips=["Drag to turn the view", "Drag joints and handles"],
                                    style={"button_width": "52px"}, layout=W.Layout(display="none"))
        self.mode.add_class("creator-viewport-mode")
        self.mode.observe(lambda c: setattr(self.controls, "enableRotate", c["new"] == "orbit"), "value")
        self.toon.observe(lambda c: self._restyle(), "value")
        self.reset_button.on_click(lambda _: self.reset_view())
        self._meshes: dict[int, tuple] = {}  # id(model) -> (model, mesh, observer)
        from creator_nb.widgets.view.rig_view import RigView
        self.rig = RigView(self)   # rigged models: skinned meshes with draggable joints
        self.scene.observe(self._on_models, ["models", "selection"])
        self._on_models()
        bar = W.HBox([self.toon, self.reset_button, self.mode, self.info], layout=W.Layout(align_items="center"))
        super().__init__([bar, self.renderer], **kwargs)

    # -- scene -> three.js ------------------------------------------------------
    def toon_for(self, model: Model) -> bool:
        """Whether ``model`` is drawn with toon shading (the checkbox, or MagicToon's regions always)."""
        return bool(self.toon.value) or model.meta.get("shading") == "toon"

    def _material(self, model: Model):
        return surface_material(model, toon=self.toon_for(model))

    def _new_mesh(self, model: Model):
        if self.rig.wants(model):
            return self.rig.build(model)
        mesh = p3.Mesh(geometry=model_geometry(model), material=self._material(model))
        mesh.name = model.name
        view = model.meta.get("view_transform")   # imported meshes: shown fitted, stored as in the file
        if view:
            mesh.scale = [float(view["scale"])] * 3
            mesh.position = [float(c) for c in view["offset"]]
        return mesh

    def _make_mesh(self, model: Model):
        mesh = self._new_mesh(model)

        def on_change(change, model=model):
            self._update_mesh(model, self._meshes[id(model)][1], change["name"])

        model.observe(on_change, _WATCHED)
        return mesh, on_change

    def _rebuild(self, model: Model) -> None:
        """A new three.js object for ``model`` (it was rigged, or its rig or topology changed)."""
        self.rig.forget(model)
        entry = self._meshes[id(model)]
        self._meshes[id(model)] = (model, self._new_mesh(model), entry[2])
        self.root.children = tuple(self._meshes[id(m)][1] for m in self.scene.models if id(m) in self._meshes)

    def _update_mesh(self, model: Model, mesh, what: str) -> None:
        if what in ("skeleton", "W") or (isinstance(mesh, p3.SkinnedMesh) and what != "V"):
            self._rebuild(model)
            return
        geo = mesh.geometry
        if what == "V" and len(model.V) == len(geo.attributes["position"].array):
            set_surface(geo, model.V, model.F)
        elif what == "texture":
            if has_uv(model) != ("uv" in geo.attributes):
                mesh.geometry = model_geometry(model)
            mesh.material = self._material(model)
        else:
            mesh.geometry = model_geometry(model)
            if what == "UV":   # uv appeared or went: the texture shows or the plain colour does
                mesh.material = self._material(model)

    def _on_models(self, change=None) -> None:
        models = list(self.scene.models)
        alive = {id(m) for m in models}
        for key in list(self._meshes):
            if key not in alive:
                model, mesh, obs = self._meshes.pop(key)
                model.unobserve(obs, _WATCHED)
                self.rig.forget(model)
        for m in models:
            if id(m) not in self._meshes:
                mesh, obs = self._make_mesh(m)
                self._meshes[id(m)] = (m, mesh, obs)
        self.root.children = tuple(self._meshes[id(m)][1] for m in models)
        n = sum(m.n_vertices for m in models)
        self.info.value = (f"<span class='creator-viewport-info'>{len(models)} model(s), {n:,} vertices</span>"
                           if models else "<span class='creator-viewport-info'>no model yet</span>")

    def _restyle(self) -> None:
        for model, mesh, _ in self._meshes.values():
            if not isinstance(mesh, p3.SkinnedMesh):
                mesh.material = self._material(model)
        self.rig.restyle()

    def mesh_of(self, model: Model):
        """The pythreejs Mesh showing ``model`` (None when it is not shown)."""
        entry = self._meshes.get(id(model))
        return None if entry is None else entry[1]

    def frame(self, points, margin: float = 1.15) -> None:
        """Turn nothing, but move the camera along its view direction so ``points (k, 3)`` all show."""
        from creator_nb.pictures.view_setup import Camera
        here = Camera(position=tuple(self.camera.position), target=tuple(self.controls.target),
                      up=tuple(self.camera.up), fov=self.camera.fov, near=self.camera.near,
                      far=self.camera.far)
        fit = here.fit(np.asarray(points, float).reshape(-1, 3), margin=margin,
                       aspect=self.renderer.width / self.renderer.height)
        with self.camera.hold_sync():
            self.camera.position, self.camera.near, self.camera.far = list(fit.position), fit.near, fit.far
        self.controls.target = list(fit.target)
        self.controls.exec_three_obj_method("update")

    def reset_view(self) -> None:
        """Look at the models from the front again."""
        self.camera.position = list(DEFAULT_CAMERA.position)
        self.camera.up = list(DEFAULT_CAMERA.up)
        self.controls.target = list(DEFAULT_CAMERA.target)
        self.controls.exec_three_obj_method("update")
