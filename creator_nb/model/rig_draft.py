"""RigDraft: what a person has given the Rig step of a model so far, before (and after) pressing Rig.

The human template's placed joints (MagicToon, Sec. 4.4) and the sphere mesh
with the chains linked on it (CREATOR's auto-rig) are work: a model keeps them
in its stored ``rig_draft`` trait, so saving and reopening a scene, switching
tabs or models, and the Rig panel all show the same joints and chains.
Every change assigns a new value (so observers fire); rejected values leave
the draft as it was.
"""
from __future__ import annotations

import numpy as np
import traitlets

from creator_nb.algorithms.rig.human_template import PLACED
from creator_nb.algorithms.rig.sqem import SphereMesh
from creator_nb.errors import RigError
from creator_nb.model.stored import Stored, register_value

__all__ = ["RigDraft", "PLACED_ON"]

#: Where template joints can be placed: on the model (world points) or on the photo (drawing pixels).
PLACED_ON = ("", "model", "photo")


def _encode_spheres(sm):
    return {"centers": np.asarray(sm.centers, float), "radii": np.asarray(sm.radii, float),
            "edges": np.asarray(sm.edges, np.int64), "vertex_sphere": np.asarray(sm.vertex_sphere, np.int64)}


def _decode_spheres(d):
    return SphereMesh(centers=np.asarray(d["centers"], float), radii=np.asarray(d["radii"], float),
                      edges=np.asarray(d["edges"], np.int64).reshape(-1, 2),
                      vertex_sphere=np.asarray(d["vertex_sphere"], np.int64))


register_value("SphereMesh", SphereMesh, _encode_spheres, _decode_spheres)


class RigDraft(Stored):
    """The Rig step's input for one model: placed template joints, spheres and their chains.

    Attributes
    ----------
    placed : dict of str -> tuple of float
        Template joint name -> ``(x, y, z)`` model point or ``(x, y)`` photo pixel, in the order placed.
    placed_on : {'', 'model', 'photo'}
        Where the placed joints are ('' when none is).
    rigged : bool
        The model's rig was made from exactly these joints (set by the Rig step,
        cleared by any change of the joints).
    spheres : SphereMesh or None
        The sphere mesh chains are linked on (CREATOR).
    chains : list of list of int
        Sphere indices linked so far.
    """

    placed = traitlets.Dict(help="Placed template joints: name -> (x, y, z) model point or (x, y) photo pixel, "
                                 "in the order placed.").tag(stored=True)
    placed_on = traitlets.Unicode("", help="Where the placed joints are: '', 'model' or 'photo'.").tag(stored=True)
    rigged = traitlets.Bool(False, help="The model's rig was made from exactly these placed joints.").tag(stored=True)
    spheres = traitlets.Instance(SphereMesh, allow_none=True,
                                 help="The sphere mesh chains are linked on (CREATOR's auto-rig), or None.").tag(stored=True)
    chains = traitlets.List(traitlets.List(traitlets.Int()),
                            help="Chains of sphere indices linked so far.").tag(stored=True)

    @traitlets.validate("placed")
    def _valid_placed(self, proposal):
        out, dim = {}, None
        for name, p in dict(proposal["value"]).items():
            if name not in PLACED:
                raise RigError(f"{name!r} is not one of the nine template joints.", f"Place {', '.join(PLACED)}.")
            try:
                q = tuple(float(v) for v in np.asarray(p, dtype=float).ravel())
            except (TypeError, ValueError):
                raise RigError(f"Joint {name!r} must be an (x, y) or (x, y, z) point, got {p!r}.") from None
            if len(q) not in (2, 3) or not np.isfinite(q).all():
                raise RigError(f"Joint {name!r} must be an (x, y) or (x, y, z) point of finite numbers.")
            if dim is not None and len(q) != dim:
                raise RigError(f"Joint {name!r} has {len(q)} coordinates but the others have {dim}.",
                               "Place every joint in the same frame: all on the model or all on the photo.")
            dim = len(q)
            out[name] = q
        return out

    @traitlets.validate("placed_on")
    def _valid_placed_on(self, proposal):
        if proposal["value"] not in PLACED_ON:
            raise RigError(f"placed_on must be 'model', 'photo' or '', not {proposal['value']!r}.")
        return proposal["value"]

    @traitlets.validate("chains")
    def _valid_chains(self, proposal):
        chains = [list(map(int, c)) for c in proposal["value"]]
        s = len(self.spheres) if self.spheres is not None else 0
        bad = [i for c in chains for i in c if not 0 <= i < s]
        if bad:
            raise RigError(f"A chain names sphere {bad[0]}, but there are {s} spheres.",
                           "Make spheres first, then link them.")
        return chains

    def set_placed(self, placed, on) -> None:
        """Replace the placed joints and where they are at once (``rigged`` is cleared)."""
        placed = dict(placed)
        with self.hold_trait_notifications():
            self.placed = placed
            self.placed_on = on if placed else ""
            self.rigged = False

    def set_spheres(self, spheres, chains=()) -> None:
        """Replace the sphere mesh and its chains at once."""
        with self.hold_trait_notifications():
            self.chains = []
            self.spheres = spheres
            self.chains = [list(c) for c in chains]

    @property
    def is_empty(self) -> bool:
        """Nothing placed, no spheres."""
        return not self.placed and self.spheres is None and not self.chains

    def __repr__(self):
        return (f"RigDraft({len(self.placed)} of 9 joints on {self.placed_on or '-'}, "
                f"{0 if self.spheres is None else len(self.spheres)} spheres, {len(self.chains)} chains)")
