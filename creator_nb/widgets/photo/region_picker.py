"""RegionPicker: merge MagicToon regions by clicking their models in the 3-D view (Sec. 4.3 Merge).

The issue's "the user drags across regions (on the image or in the viewport)": on the image
that is :class:`~creator_nb.widgets.photo.panel.PhotoPanel`'s drag; here a pythreejs
:class:`~pythreejs.Picker` on a :class:`~creator_nb.widgets.view.viewport.Viewport`'s models lets the
user click models to select them (click again to deselect), and "Merge picked" merges the
selection through the panel (:meth:`PhotoPanel.merge`, i.e. :func:`creator_nb.pipelines.photo.drawing.merge`).

Thin view: the selection is region numbers of ``panel.result``; the browser only sets the
picker's ``object`` / ``point`` traits, so a test sets them (or calls ``picker.set_state``) as the
browser would.
"""
from __future__ import annotations

import html

import ipywidgets as W
import pythreejs as p3

__all__ = ["RegionPicker"]

_HIGHLIGHT = "#5a4a00"
_NONE = "#000000"


class RegionPicker(W.HBox):
    """Click models in ``viewport`` to pick regions of ``panel``'s drawing, then merge them.

    Parameters
    ----------
    viewport : creator_nb.widgets.view.viewport.Viewport
        Showing the scene the panel sends its models to.
    panel : creator_nb.widgets.photo.panel.PhotoPanel
    event : str
        The DOM event that picks (default ``"click"``; ``"dblclick"`` leaves single clicks to
        the orbit controls).
    """

    def __init__(self, viewport, panel, *, event="click"):
        self.viewport, self.panel = viewport, panel
        self.picked = []            # region numbers (1-based) of panel.result, in picking order
        self.picker = p3.Picker(controlling=viewport.root, event=event, all=False)
        viewport.renderer.controls = list(viewport.renderer.controls) + [self.picker]
        self.merge_button = W.Button(description="Merge picked", icon="object-group", disabled=True,
                                       tooltip="Join the picked regions into one model (MagicToon's region merge)")
        self.clear_button = W.Button(description="Clear picks", icon="times",
                                       tooltip="Forget the regions picked for merging")
        self.status = W.HTML("Click models in the 3-D view to pick regions to merge.")
        # one click sets object and point together; the point changes on every click, so it is
        # the one observed (object is already up to date when its notification fires)
        self.picker.observe(self._on_pick, names="point")
        self.merge_button.on_click(lambda _b: self.merge())
        self.clear_button.on_click(lambda _b: self.clear())
        viewport.scene.observe(self._on_models, names="models")
        super().__init__([self.merge_button, self.clear_button, self.status])

    # -- events -------------------------------------------------------------------------
    def _on_pick(self, change):
        obj = self.picker.object
        if obj is None:
            return
        self.pick(self.region_of(obj, self.picker.faceIndex))

    def region_of(self, mesh, face=None):
        """1-based region number of the model a pythreejs Mesh shows (None if not the panel's).

        On a model whose parts are the drawing's regions (*One model*, ``animate_drawing``), the
        picked triangle ``face`` says which region (``meta["regions"]``' vertex ranges).
        """
        r = self.panel.result
        if r is None:
            return None
        for i, m in enumerate(r.models):
            if self.viewport.mesh_of(m) is mesh:
                return i + 1
        for m in self.viewport.scene.models:
            ranges = (m.meta or {}).get("regions")
            if not ranges or face is None or self.viewport.mesh_of(m) is not mesh or not 0 <= int(face) < m.n_faces:
                continue
            v = int(m.F[int(face), 0])
            for rg in ranges:
                if rg["start"] <= v < rg["stop"] and 1 <= int(rg["region"]) <= len(r.models):
                    return int(rg["region"])
        return None

    def pick(self, region):
        """Toggle region ``region`` (1-based) in the selection."""
        if region is None:
            return
        if region in self.picked:
            self.picked.remove(region)
        else:
            self.picked.append(region)
        self._show()

    def clear(self):
        self.picked = []
        self._show()

    def merge(self):
        """Merge the picked regions (at least two) through the panel; returns the new result or None."""
        ids = list(self.picked)
        out = self.panel.merge(ids) if len(ids) >= 2 else None
        if out is None:
            self._say(self.panel.status.value if len(ids) >= 2 else "Pick at least two regions.",
                      raw=len(ids) >= 2)
            return None
        self.picked = []
        self._show(f"Merged regions {', '.join(map(str, ids))}: {len(out.models)} regions now.")
        return out

    def _on_models(self, change=None):
        # the panel replaced the models (new photo or merge): region numbers changed
        self.picked = []
        self._show()

    # -- view ---------------------------------------------------------------------------
    def _highlight(self):
        r = self.panel.result
        if r is None:
            return
        for i, m in enumerate(r.models):
            mesh = self.viewport.mesh_of(m)
            if mesh is not None and hasattr(mesh.material, "emissive"):
                mesh.material.emissive = _HIGHLIGHT if (i + 1) in self.picked else _NONE

    def _show(self, text=None):
        self._highlight()
        self.merge_button.disabled = len(self.picked) < 2
        if text is None:
            text = (f"Picked regions {', '.join(map(str, self.picked))}." if self.picked
                    else "Click models in the 3-D view to pick regions to merge.")
        self._say(text)

    def _say(self, text, raw=False):
        self.status.value = text if raw else html.escape(text)
