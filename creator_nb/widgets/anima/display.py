"""What the viewport shows of the model: the shape, the visual modes and their materials."""
from __future__ import annotations

import numpy as np
import pythreejs as p3

from creator_nb.errors import CreatorError
from creator_nb.widgets.anima.common import colormap
from creator_nb.pipelines.anima.deformer import handle_influence
from creator_nb.widgets.mixer import has_morphs, morph_material
from creator_nb.widgets.three import set_surface

__all__ = ["DisplayMixin"]


class DisplayMixin:
    """What the viewport shows of the model: the shape, the visual modes and their materials. (a part of :class:`~creator_nb.widgets.anima.panel.AnimaPanel`)."""

    # -- display ---------------------------------------------------------------------------------------
    def influence(self) -> np.ndarray:
        """Per-vertex influence of the selected handle (harmonic: 1 on it, 0 on the others), (n,)."""
        h, m = self.handles, self.model
        if h is None or not len(h.b) or self.deformer is None:
            return np.zeros(0 if m is None else m.n_vertices)
        return handle_influence(self.deformer, self.handle_list.value or h.labels[0])

    def _show(self) -> None:
        m = self.model
        mesh = None if m is None else self.viewport.mesh_of(m)
        if mesh is None or isinstance(mesh, p3.SkinnedMesh):
            return
        U = (self.U if self.U is not None and len(self.U) == m.n_vertices else np.asarray(m.V))
        mode = self.visual.value
        colors = None
        if mode == "influence":
            colors = colormap(self.influence(), "magma") if self.handles is not None else None
        elif mode == "energy" and self.handles is not None and len(self.handles.b):
            try:
                colors = colormap(self.deformer.vertex_energy(U), "inferno")
            except CreatorError:
                colors = None
        geo = mesh.geometry
        with mesh.hold_sync():
            if colors is not None:
                geo = p3.BufferGeometry(index=geo.index, attributes={
                    **{k: v for k, v in geo.attributes.items() if k != "color"},
                    "color": p3.BufferAttribute(colors, normalized=False)},
                    morphAttributes=dict(geo.morphAttributes))
                mesh.geometry = geo
            set_surface(geo, U, m.F)
            # a new material only when the look changes: one per drag event is a new widget (and
            # shader) each time, which costs the live drag about a third of its round trip
            style = (mode, colors is not None, has_morphs(mesh))
            if getattr(self, "_style", None) != (style, mesh.material):
                mesh.material = self._material(mode, colors is not None)
                if has_morphs(mesh):
                    morph_material(mesh.material)     # the timeline plays its clip as morph targets
                self._style = (style, mesh.material)

    def _material(self, mode, vertex_colors):
        m = self.model
        if mode == "normals":
            return p3.MeshNormalMaterial()
        if vertex_colors:
            return p3.MeshLambertMaterial(vertexColors="VertexColors", color="#ffffff")
        mat = self.viewport._material(m)
        if mode == "wireframe":
            mat.wireframe = True
        return mat

    def shown_vertices(self) -> np.ndarray:
        """The vertex positions the viewport shows for the model (model frame), (n, 3)."""
        m = self.model
        mesh = self.viewport.mesh_of(m)
        return np.asarray(mesh.geometry.attributes["position"].array, dtype=np.float64)

