"""SphereLinker: link sphere-mesh spheres into chains in the viewport (CREATOR's auto-rig).

CREATOR simplifies the model into a few spheres (sphere meshes, Thiery et al.,
"Sphere-Meshes: shape approximation using spherical quadric error metrics")
and "the user needs to drag across the connected bones generated with sphere
approximation and the system will automatically generate the bone structure".
Here the spheres are drawn over the model (no depth test); in the viewport's
edit mode the user either drags across spheres (every sphere the pointer
passes joins the chain) or clicks them one after the other. *New chain*
starts a branch, which must start on a sphere already linked.
:func:`creator_nb.pipelines.rig.rigging.chains_to_skeleton` makes the skeleton.

Events go through a :class:`~creator_nb.widgets.view.drag.DragController`, so tests
drive it with ``linker.controller.handle({...})``. The spheres and chains live
in a :class:`~creator_nb.model.rig_draft.RigDraft` (the model's ``rig_draft``, bound
by the Rig panel), so they are saved with the scene and survive switching models.
"""
from __future__ import annotations

import html

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.errors import RigError
from creator_nb.model.rig_draft import RigDraft
from creator_nb.pipelines.pick import sphere_aimed_at
from creator_nb.widgets.three import HANDLE_RENDER_ORDER, handle_material, rod
from creator_nb.widgets.view.drag import DragController

__all__ = ["SphereLinker"]

_SPHERE = "#3a7bd5"
_LINKED = "#e8490f"
_LINK = "#ffd400"


class SphereLinker(W.VBox):
    """Show a :class:`~creator_nb.algorithms.rig.sqem.SphereMesh` in a viewport; link its spheres into chains.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
    """

    def __init__(self, viewport, draft=None):
        self.viewport = viewport
        self.draft = draft if draft is not None else RigDraft()   # holds the spheres and chains
        self._rigged = False         # the spheres went because a skeleton was made from them
        self._new_chain = True
        self.meshes: list = []
        self.links = p3.Group()
        viewport.three.children = tuple(viewport.three.children) + (self.links,)
        self.controller = DragController(viewport, [], on_drag=self._on_drag, on_press=self._on_press)
        self.new_chain_button = W.Button(description="new chain", icon="code-fork",
                                         tooltip="The next sphere you press starts a branch")
        self.undo_button = W.Button(description="unlink last", icon="undo")
        self.clear_button = W.Button(description="clear links", icon="times")
        # the joints' names, for a motion's retarget file (AnimatedDrawings' char joints): in link order
        self.names = W.Text(value="", description="names", placeholder="hip, torso, left_front_knee, …",
                            layout=W.Layout(width="330px"), continuous_update=False,
                            tooltip="Name the joints (AnimatedDrawings' joint names, for a retarget file): "
                                    "one name per linked sphere, in the order they were linked, commas between")
        self.names.add_class("creator-sphere-names")
        self.names.observe(lambda c: self._show(), "value")
        self.status = W.HTML("")
        self.new_chain_button.on_click(lambda _: self.new_chain())
        self.undo_button.on_click(lambda _: self.unlink_last())
        self.clear_button.on_click(lambda _: self.clear())
        super().__init__([W.HBox([self.new_chain_button, self.undo_button, self.clear_button]), self.names,
                          self.status])
        self._make_meshes()

    # -- state: the draft's ------------------------------------------------------------
    @property
    def spheres(self):
        """The :class:`~creator_nb.algorithms.rig.sqem.SphereMesh` shown (the draft's), or None."""
        return self.draft.spheres

    @property
    def chains(self) -> list:
        """The chains linked so far (the draft's), lists of sphere indices."""
        return self.draft.chains

    @chains.setter
    def chains(self, value):
        self.draft.chains = [list(c) for c in value]

    def bind(self, draft, rigged: bool = False) -> None:
        """Show (and from now on edit) ``draft``'s spheres and chains; None: an empty draft of its own.

        ``rigged``: the model was rigged from chains (said when there are no spheres).
        """
        self.draft = draft if draft is not None else RigDraft()
        self._rigged = bool(rigged) and self.draft.spheres is None
        self._new_chain = not self.draft.chains   # the next press goes on with the last chain
        self._make_meshes()

    # -- spheres ---------------------------------------------------------------------
    def set_spheres(self, sphere_mesh, rigged: bool = False) -> None:
        """Show ``sphere_mesh``'s spheres (and forget the chains).

        ``rigged``: the spheres go because the skeleton was made from their chains.
        """
        self.draft.set_spheres(sphere_mesh)
        self._rigged = bool(rigged) and sphere_mesh is None
        self._new_chain = True
        self._make_meshes()

    def _make_meshes(self) -> None:
        sphere_mesh = self.spheres
        self.meshes = []
        if sphere_mesh is not None:
            for i, (c, r) in enumerate(zip(sphere_mesh.centers, sphere_mesh.radii)):
                m = p3.Mesh(p3.SphereBufferGeometry(radius=float(max(r, 1e-3)), widthSegments=16,
                                                    heightSegments=10),
                            handle_material(_SPHERE, opacity=0.35, basic_type=p3.MeshLambertMaterial),
                            position=tuple(float(v) for v in c), name=f"sphere:{i}")
                m.renderOrder = HANDLE_RENDER_ORDER - 10
                self.meshes.append(m)
        self.controller.set_handles(self.meshes)
        self._show()

    # -- linking -----------------------------------------------------------------------
    def new_chain(self) -> None:
        """The next sphere pressed starts a new chain."""
        self._new_chain = True
        self._show()

    def link(self, i: int) -> bool:
        """Append sphere ``i`` to the current chain (or start one). False when nothing changed."""
        i = int(i)
        chains = [list(c) for c in self.chains]
        if self._new_chain or not chains:
            chains.append([i])
        elif chains[-1][-1] == i or i in chains[-1]:
            return False
        else:
            chains[-1].append(i)
        self.chains = chains          # validated by the draft: a bad index changes nothing
        self._new_chain = False
        self._show()
        return True

    def unlink_last(self) -> None:
        chains = [list(c) for c in self.chains]
        if chains:
            chains[-1].pop()
            if not chains[-1]:
                chains.pop()
                self._new_chain = True
        self.chains = chains
        self._show()

    def clear(self) -> None:
        self.chains, self._new_chain = [], True
        self._show()

    def _on_press(self, key, point) -> bool:
        # the browser reports the front sphere hit; of overlapping ones, link the one aimed at
        i = self.sphere_under(point)
        self.link(key if i is None else i)
        return True

    def sphere_under(self, point):
        """The sphere a pointer point lies over, seen from the camera (None if none).

        Of overlapping spheres, the one whose centre is nearest the ray from the
        camera through ``point`` (not the one in front, nor the biggest).
        """
        if self.spheres is None:
            return None
        return sphere_aimed_at(self.viewport.camera.position, point, self.spheres.centers, self.spheres.radii)

    def _on_drag(self, key, point) -> None:
        i = self.sphere_under(point)
        if i is not None:
            self.link(i)

    # -- names -----------------------------------------------------------------------
    def linked_order(self) -> list:
        """The linked spheres, each once, in the order they were first linked."""
        out = []
        for ch in self.chains:
            for i in ch:
                if i not in out:
                    out.append(int(i))
        return out

    def joint_names(self) -> dict:
        """``{sphere index: name}`` from the names box (spheres without a name are left out).

        Raises
        ------
        RigError
            More names than linked spheres, or a name given twice.
        """
        given = [n.strip() for n in self.names.value.split(",")]
        while given and not given[-1]:
            given.pop()
        order = self.linked_order()
        if len(given) > len(order):
            raise RigError(f"{len(given)} names for {len(order)} linked spheres.",
                           "Give one name per linked sphere, in the order you linked them.")
        named = {i: n for i, n in zip(order, given) if n}
        seen = set()
        for n in named.values():
            if n in seen:
                raise RigError(f"The name {n!r} is given twice.", "Give each joint its own name.")
            seen.add(n)
        return named

    def named(self, skeleton):
        """``skeleton`` (made from the chains, joints named ``sphere<i>``) with the names box's names.

        A branch's own joint, ``sphere<b>>sphere<c>``, becomes ``<b's name>><c's name>``.
        """
        named = self.joint_names()
        if not named:
            return skeleton
        def one(n):
            i = int(n[len("sphere"):]) if n.startswith("sphere") and n[len("sphere"):].isdigit() else None
            return named.get(i, n)

        # a branch's own joint ("sphere<b>>sphere<c>") takes the names of the two spheres
        names = [">".join(one(part) for part in n.split(">")) for n in skeleton.names]
        clash = sorted({n for n in names if names.count(n) > 1})
        if clash:
            raise RigError(f"The name {clash[0]!r} is also a sphere's own name.", "Choose another name.")
        out = skeleton.copy()
        out.names = names
        return out

    # -- view ------------------------------------------------------------------------
    def _show(self) -> None:
        linked = {i for ch in self.chains for i in ch}
        for i, m in enumerate(self.meshes):
            color = _LINKED if i in linked else _SPHERE
            if m.material.color != color:
                m.material = handle_material(color, opacity=0.45 if i in linked else 0.35,
                                             basic_type=p3.MeshLambertMaterial)
        rods = []
        if self.spheres is not None:
            C = self.spheres.centers
            size = float(np.ptp(C, axis=0).max()) if len(C) > 1 else 1.0
            for ch in self.chains:
                for a, b in zip(ch[:-1], ch[1:]):
                    rods.append(rod(C[a], C[b], 0.012 * size, 0.012 * size, handle_material(_LINK)))
        self.links.children = tuple(rods)
        if self.spheres is None and self._rigged:
            text = ("Rigged from the linked chains: drag the joints in <b>edit</b> mode. "
                    "<b>Make spheres</b> again to link new chains.")
        elif self.spheres is None:
            text = "Press <b>Make spheres</b> first."
        elif not self.chains:
            text = ("In <b>edit</b> mode, drag across spheres (or click them in order) to link them into "
                    "a chain; <b>new chain</b> starts a branch at a linked sphere.")
        else:
            try:
                named = self.joint_names()
            except RigError as exc:
                named = {}
                self._names_error = exc.user_message()
            else:
                self._names_error = ""
            label = lambda i: f"{i}={named[i]}" if i in named else str(i)
            text = "Chains: " + "; ".join(" → ".join(map(label, ch)) for ch in self.chains) + \
                   (" (next press starts a new chain)" if self._new_chain else "") + \
                   (f" ⚠ {self._names_error}" if self._names_error else "")
        self.status.value = text if "<b>" in text else html.escape(text)

