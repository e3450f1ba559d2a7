"""TemplatePlacer: place the human template's nine joints on the model or the photo (MagicToon, Sec. 4.4).

Feng et al., *MagicToon: A 2D-to-3D creative cartoon modeling system with mobile AR*, rig a
character from nine joints the user places (head, neck, pelvis, shoulders, hands, feet); the
other nine are inferred (:func:`creator_nb.pipelines.rig.rigging.human_skeleton`). While
*place joints* is on, a click on the model in the 3-D view (edit mode) puts the next joint
half-way through the model (:func:`creator_nb.pipelines.rig.draft.mid_depth`), and a press on
the photo of the From-photo tab puts it at that pixel. The joints are the model's
(its :class:`~creator_nb.model.rig_draft.RigDraft`): this view shows them and the prompt.

It is part of a :class:`~creator_nb.widgets.rig.panel.RigPanel`, whose model, draft and status
line it uses. Handlers take plain values (:meth:`TemplatePlacer.place`,
:meth:`TemplatePlacer.on_model_click`, :meth:`TemplatePlacer.on_photo_click`).
"""
from __future__ import annotations

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.errors import CreatorError, RigError
from creator_nb.pipelines.rig.draft import mid_depth
from creator_nb.pipelines.rig.rigging import PLACED_JOINTS, human_skeleton, skeleton_to_world
from creator_nb.widgets.three import HANDLE_RENDER_ORDER, SENTINEL, handle_material

__all__ = ["TemplatePlacer"]

_PLACED = "#d6006f"


class TemplatePlacer(W.VBox):
    """The prompt, the *place joints* toggle, undo and clear, and the markers of the placed joints.

    Parameters
    ----------
    panel : creator_nb.widgets.rig.panel.RigPanel
        Gives the model and its draft (``model``, ``draft``, ``ensure_draft()``), the photo, the
        viewport and the status line (``say``, ``error``).
    """

    def __init__(self, panel):
        self.panel = panel
        viewport = panel.viewport
        self.prompt = W.HTML()
        self.placing = W.ToggleButton(value=False, description="place joints", icon="map-marker",
                                      tooltip="While on, clicks on the model (edit mode) or the photo place joints",
                                      layout=W.Layout(width="130px"))
        self.placing.observe(self._on_placing, "value")
        self.undo_joint = W.Button(description="undo joint", icon="undo", layout=W.Layout(width="110px"))
        self.clear_joints = W.Button(description="clear joints", icon="times", layout=W.Layout(width="120px"))
        self.undo_joint.on_click(lambda _: self.unplace())
        self.clear_joints.on_click(lambda _: self.clear_placed())
        # markers of placed joints, and a picker that places them on the model
        self.markers = p3.Group()
        viewport.three.children = tuple(viewport.three.children) + (self.markers,)
        self.place_picker = p3.Picker(controlling=viewport.root, event="click", all=False)
        self.place_picker.point = SENTINEL
        self.place_picker.observe(self._on_place_pick, "point")
        viewport.renderer.controls = list(viewport.renderer.controls) + [self.place_picker]
        if panel.photo is not None:
            panel.photo.canvas.on_mouse_down(self.on_photo_click)
        super().__init__([self.prompt, W.HBox([self.placing, self.undo_joint, self.clear_joints])])

    @property
    def active(self) -> bool:
        """Whether the template is the panel's method (else clicks place nothing)."""
        return self.panel.method.value == "template"

    @property
    def model(self):
        return self.panel.model

    @property
    def draft(self):
        return self.panel.draft

    @property
    def placed(self) -> dict:
        """The template joints placed so far (a copy): name -> (x, y, z) model point or (x, y) photo pixel."""
        d = self.draft
        return {} if d is None else dict(d.placed)

    @property
    def placed_on(self):
        """Where the placed joints are: ``"model"``, ``"photo"``, or None when none is."""
        d = self.draft
        return (d.placed_on or None) if d is not None else None

    @property
    def next_joint(self):
        """The next template joint to place (None when all nine are)."""
        placed = self.placed
        return next((n for n in PLACED_JOINTS if n not in placed), None)

    def show_prompt(self) -> None:
        """Say in the prompt what to do next (only while the template is the method)."""
        if not self.active:
            return
        n = self.next_joint
        m = self.model
        placed = self.placed
        if n is None and m is not None and m.is_rigged and self.draft is not None and self.draft.rigged:
            self.prompt.value = ("Rigged from these nine joints: drag the joints in the 3-D view (<b>edit</b> mode). "
                                 "<b>clear joints</b> to place them anew.")
        elif n is None:
            self.prompt.value = "All nine joints are placed: press <b>Rig</b>."
        elif not self.placing.value:
            self.prompt.value = (f"{len(placed)} of 9 joints placed. Press <b>place joints</b> to place "
                                 f"the {n.replace('_', ' ')}" + (" and the rest." if len(placed) < 8 else "."))
        else:
            has_photo = self.panel.photo is not None and getattr(self.panel.photo, "result", None) is not None
            where = "the model (in <b>edit</b> mode)" + (" or the photo" if has_photo else "")
            self.prompt.value = (f"Joint {len(placed) + 1} of 9: click {where} where the "
                                 f"<b>{n.replace('_', ' ')}</b> is (the character's own left and right).")

    def _on_placing(self, change):
        if change["new"]:
            self.panel.viewport.mode.value = "edit"   # clicks place joints instead of turning the view
            rig = getattr(self.panel.viewport, "rig", None)
            if rig is not None and self.model is not None:
                rig.prepare(self.model)   # the rig's joint dragging reaches the page now, not after Rig
        self.show_prompt()

    def start_placing(self) -> None:
        """Turn placing on if template joints are missing (the app does this when the Rig tab opens)."""
        if self.active and self.next_joint is not None and self.model is not None \
                and not self.model.is_rigged:
            self.placing.value = True

    def place(self, name, point, on="model") -> None:
        """Place template joint ``name`` at ``point`` ((x, y, z) model point or (x, y) photo pixel)."""
        if name not in PLACED_JOINTS:
            raise RigError(f"{name!r} is not one of the nine template joints.",
                           f"Place {', '.join(PLACED_JOINTS)}.")
        placed, placed_on = self.placed, self.placed_on
        if placed and placed_on != on:
            raise RigError(f"The joints so far are on the {placed_on}; this one is on the {on}.",
                           f"Place all nine on the {placed_on}, or clear the joints.")
        placed.pop(name, None)   # placed again: it becomes the last one (what undo takes back)
        placed[name] = tuple(float(v) for v in point)
        self.panel.ensure_draft().set_placed(placed, on)
        if self.next_joint is None:
            self.placing.value = False
        self.panel.refresh()
        # the status line follows (an earlier "not placed yet" must not stay there)
        nxt = self.next_joint
        self.panel.say(f"Placed the {name.replace('_', ' ')} ({len(placed)} of 9)"
                  + (f"; next: the {nxt.replace('_', ' ')}." if nxt else ": press <b>Rig</b>."), "info")

    def unplace(self) -> None:
        """Take back the last placed joint."""
        d = self.draft
        if d is not None and d.placed:
            placed = dict(d.placed)
            placed.pop(list(placed)[-1])
            d.set_placed(placed, d.placed_on)
        self.panel.refresh()

    def clear_placed(self) -> None:
        d = self.draft
        if d is not None:
            d.set_placed({}, "")
        self.panel.refresh()

    def on_model_click(self, point) -> None:
        """A click on the model's surface at ``point``: place the next joint half-way through the model."""
        if not self.active or self.next_joint is None or not self.placing.value:
            return
        m = self.model
        if m is None:
            return
        p = np.asarray(point, float)
        z = mid_depth(m.V, p[:2], m.parts)
        if z is not None:
            p = np.array([p[0], p[1], z])
        try:
            self.place(self.next_joint, p, on="model")
        except CreatorError as exc:
            self.panel.error(exc)

    def _on_place_pick(self, change):
        pt = tuple(self.place_picker.point)
        if pt == SENTINEL:
            return
        if getattr(self.panel.viewport, "mode", None) is not None and self.panel.viewport.mode.value != "edit":
            return   # in orbit mode a click turns the view
        if self.place_picker.object is None:   # the browser's picker hit nothing
            self.on_missed_click()
            self.place_picker.point = SENTINEL  # so the next miss is a change too
            return
        self.on_model_click(pt)

    def on_missed_click(self) -> None:
        """A click in the 3-D view that missed the model while joints are being placed: say so."""
        if not self.active or self.next_joint is None or not self.placing.value \
                or self.model is None:
            return
        has_photo = self.panel.photo is not None and getattr(self.panel.photo, "result", None) is not None
        n = self.next_joint.replace("_", " ")
        self.panel.say(f"That click missed the model: click on the model itself where the {n} is"
                  + (", or on the photo in the <b>From photo</b> tab." if has_photo else "."), "warn")

    def on_photo_click(self, x, y) -> None:
        """A press on the photo canvas at canvas pixel ``(x, y)``: place the next joint there."""
        if not self.active or self.next_joint is None or self.panel.photo is None \
                or not self.placing.value:
            return
        if self.panel.photo.result is None:
            return
        s = self.panel.photo.view_scale()
        try:
            self.place(self.next_joint, (x / s, y / s), on="photo")
        except CreatorError as exc:
            self.panel.error(exc)

    def show_markers(self) -> None:
        """Markers on the model at the joints placed on it (none once it is rigged from them)."""
        d = self.draft
        if self.placed_on != "model" or (d.rigged and self.model.is_rigged):
            self.markers.children = ()   # none, on the photo, or the rig's joints show them now
            return
        m = self.model
        size = float(np.ptp(np.asarray(m.V), axis=0).max()) if m is not None else 1.0
        geo = p3.SphereBufferGeometry(radius=0.02 * size, widthSegments=10, heightSegments=6)
        marks = []
        for name, p in self.placed.items():
            mk = p3.Mesh(geo, handle_material(_PLACED), position=p, name=f"placed:{name}")
            mk.renderOrder = HANDLE_RENDER_ORDER
            marks.append(mk)
        self.markers.children = tuple(marks)

    def skeleton(self):
        """The 18-joint skeleton from the placed joints, in the model's world frame."""
        m = self.panel.need_model()
        if self.placed_on == "photo":
            # photo pixels are the drawing's working pixels: its region masks and frame use them
            result = self.panel.photo.result if self.panel.photo is not None else None
            if result is None:
                raise RigError("The photo's regions are gone (a new photo or sketch?).",
                               "Clear the joints and place them again.")
            mask = np.any(np.stack([np.asarray(k, bool) for k in result.masks]), axis=0) \
                if result.masks else None
            sk = human_skeleton(self.placed, mask=mask)
            return skeleton_to_world(sk, result.frame)
        return human_skeleton(self.placed, model=m)
