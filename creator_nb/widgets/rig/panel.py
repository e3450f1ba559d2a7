"""RigPanel: the app's Rig step (after Make 3D or From photo): make a skeleton, weights, then pose.

Two ways to a skeleton, as the papers have them:

* **human template** (MagicToon, Sec. 4.4): place nine joints (head, neck,
  pelvis, shoulders, hands, feet) by clicking the model in the viewport
  (edit mode) or the photo in the From-photo tab; the other nine joints are
  inferred (:func:`creator_nb.human_skeleton`);
* **auto-rig** (CREATOR, Deformation 1): simplify the model into a number of
  spheres (sphere meshes), link spheres into chains in the viewport
  (:class:`~creator_nb.widgets.rig.sphere_linker.SphereLinker`).

*Rig* computes bone-heat weights (:func:`creator_nb.pipelines.rig.rigging.rig_model`) and the
joints become draggable in the viewport's edit mode (:class:`~creator_nb.widgets.rig.view.RigView`).
Bad input (8 of 9 joints, joints far off, islands) is a
:class:`~creator_nb.errors.CreatorError` shown in the status line; nothing is lost.
Joints placed outside the model (MagicToon allows them) and inferred joints left
outside are named in a warning there; inferred joints the template puts outside
otherwise are moved inside (:func:`creator_nb.human_skeleton`).

The joints placed so far and the spheres with their chains are the model's
(its :class:`~creator_nb.model.rig_draft.RigDraft`, ``model.rig_draft``): saving and
reopening the scene, switching tabs or models keeps them, and the panel shows
the selected model's.

Handlers take plain values (:meth:`place`, :meth:`on_model_click`,
:meth:`on_photo_click`), so tests call them without a browser.
"""
from __future__ import annotations

import html
import time
import warnings

import ipywidgets as W
import numpy as np
import pythreejs as p3

from creator_nb.errors import CreatorError, RigError, RigWarning
from creator_nb.model.rig_draft import RigDraft
from creator_nb.pipelines.rig.draft import mid_depth
from creator_nb.pipelines.rig.rigging import (
    PLACED_JOINTS,
    auto_spheres,
    chains_to_skeleton,
    human_skeleton,
    rig_model,
    skeleton_to_world,
)
from creator_nb.widgets.rig.sphere_linker import SphereLinker
from creator_nb.widgets.three import HANDLE_RENDER_ORDER, SENTINEL, handle_material

__all__ = ["RigPanel"]

_PLACED = "#d6006f"
#: The draft's traits the panel shows.
_DRAFT_SHOWN = ["placed", "placed_on", "rigged"]


def _say_default(text, kind="info"):
    pass


class RigPanel(W.VBox):
    """The Rig step.

    Parameters
    ----------
    scene : creator_nb.model.scene.Scene
        The selected model (or the only one) is rigged.
    viewport : creator_nb.widgets.view.viewport.Viewport
    photo : creator_nb.widgets.photo.panel.PhotoPanel, optional
        Joints can then be placed on the photo too.
    say : callable(text, kind), optional
        Where messages go (the app's status line); kinds ``info ok warn error``.
    progress : callable(fraction, step), optional
    """

    def __init__(self, scene, viewport, photo=None, say=None, progress=None):
        self.scene, self.viewport, self.photo = scene, viewport, photo
        self._say_fn = say or _say_default
        self._progress_fn = progress
        self._bound = None                     # the model whose draft the panel shows
        self.last_message = ""
        self.last_kind = "info"
        self.warnings: list[str] = []
        self.method = W.ToggleButtons(options=[("human template (MagicToon)", "template"),
                                               ("auto-rig with spheres (CREATOR)", "spheres")],
                                      value="template", style={"button_width": "250px"})
        # template
        self.prompt = W.HTML()
        self.placing = W.ToggleButton(value=False, description="place joints", icon="map-marker",
                                      tooltip="While on, clicks on the model (edit mode) or the photo place joints",
                                      layout=W.Layout(width="130px"))
        self.placing.observe(self._on_placing, "value")
        self.undo_joint = W.Button(description="undo joint", icon="undo", layout=W.Layout(width="110px"))
        self.clear_joints = W.Button(description="clear joints", icon="times", layout=W.Layout(width="120px"))
        self.undo_joint.on_click(lambda _: self.unplace())
        self.clear_joints.on_click(lambda _: self.clear_placed())
        self.template_box = W.VBox([self.prompt, W.HBox([self.placing, self.undo_joint, self.clear_joints])])
        # spheres
        self.n_spheres = W.IntSlider(value=12, min=3, max=60, description="spheres",
                                     layout=W.Layout(width="300px"))
        self.spheres_button = W.Button(description="Make spheres", icon="circle-o")
        self.spheres_button.on_click(lambda _: self.make_spheres())
        self.linker = SphereLinker(viewport)
        self.spheres_box = W.VBox([W.HBox([self.n_spheres, self.spheres_button]), self.linker],
                                  layout=W.Layout(display="none"))
        # rig
        self.rig_button = W.Button(description="Rig", icon="male", button_style="primary",
                                   tooltip="Compute the weights and make the joints draggable")
        self.rig_button.add_class("creator-rig")
        self.rig_button.on_click(lambda _: self.rig())
        self.method.observe(self._on_method, "value")
        # markers of placed joints, and a picker that places them on the model
        self.markers = p3.Group()
        viewport.three.children = tuple(viewport.three.children) + (self.markers,)
        self.place_picker = p3.Picker(controlling=viewport.root, event="click", all=False)
        self.place_picker.point = SENTINEL
        self.place_picker.observe(self._on_place_pick, "point")
        viewport.renderer.controls = list(viewport.renderer.controls) + [self.place_picker]
        if photo is not None:
            photo.canvas.on_mouse_down(self.on_photo_click)
        viewport.rig.on_message = self._say   # "the root is fixed" and the like reach the status line
        super().__init__([self.method, self.template_box, self.spheres_box,
                          W.HBox([self.rig_button]), viewport.rig.bar])
        self.add_class("creator-rig-panel")
        scene.observe(self._bind, ["models", "selection"])
        self._bind()

    # -- messages -------------------------------------------------------------------------
    def _say(self, text, kind="info"):
        self.last_message, self.last_kind = text, kind
        self._say_fn(text, kind)

    def _error(self, exc: CreatorError):
        self._say("⚠ " + html.escape(exc.user_message()), "error")

    @property
    def model(self):
        """The model the panel rigs: the selected one, else the only one."""
        m = self.scene.selected
        if m is None and len(self.scene.models) == 1:
            m = self.scene.models[0]
        return m

    def _need_model(self):
        m = self.model
        if m is None:
            raise RigError("There is no model to rig yet." if not self.scene.models else
                           "Several models: select the one to rig.",
                           "Make a 3-D model first (Sketch or From photo)." if not self.scene.models
                           else "Click it in the 3-D view (From photo: merge the regions into one).")
        return m

    def _on_method(self, change=None):
        spheres = self.method.value == "spheres"
        self.template_box.layout.display = "none" if spheres else None
        self.spheres_box.layout.display = None if spheres else "none"
        self._prompt()

    # -- the model's draft ------------------------------------------------------------------
    @property
    def draft(self):
        """The model's :class:`~creator_nb.model.rig_draft.RigDraft` (None before anything was placed)."""
        m = self.model
        return None if m is None else m.rig_draft

    def _draft(self) -> RigDraft:
        """The model's draft, made on first use (RigError when there is no model)."""
        m = self._need_model()
        if m.rig_draft is None:
            m.rig_draft = RigDraft()   # the observer binds it
        return m.rig_draft

    def _bind(self, change=None):
        """Follow the selected model and its draft (a file opened, another model selected, a tab switched)."""
        m = self.model
        old = self._bound
        if old is not None and m is not None and m is not old and m.rig_draft is None \
                and not any(x is old for x in self.scene.models) and self.scene.drawing is not None \
                and old.rig_draft is not None and old.rig_draft.placed_on == "photo":
            # regions merged (the photo's models replaced): joints on the photo are the drawing's
            # pixels, still good for the model that took the old one's place
            carried = RigDraft()
            carried.set_placed(old.rig_draft.placed, "photo")
            m.rig_draft = carried
        if old is not None:
            old.unobserve(self._on_model_draft, "rig_draft")
            if old.rig_draft is not None:
                old.rig_draft.unobserve(self._on_draft_change, _DRAFT_SHOWN)
        self._bound = m
        if m is not None:
            m.observe(self._on_model_draft, "rig_draft")
            if m.rig_draft is not None:
                m.rig_draft.observe(self._on_draft_change, _DRAFT_SHOWN)
        d = self.draft
        self.linker.bind(d, rigged=m is not None and m.is_rigged)
        if self.method.value == "template" and d is not None and d.spheres is not None and not d.placed:
            self.method.value = "spheres"     # the model was being auto-rigged: show its spheres
        self._refresh()

    def _on_model_draft(self, change):
        if change["old"] is not None:
            change["old"].unobserve(self._on_draft_change, _DRAFT_SHOWN)
        if change["new"] is not None:
            change["new"].observe(self._on_draft_change, _DRAFT_SHOWN)
        self.linker.bind(change["new"], rigged=self.model is not None and self.model.is_rigged)
        self._refresh()

    def _on_draft_change(self, change=None):
        self._refresh()

    def _refresh(self):
        self._show_markers()
        self._prompt()

    # -- the human template ---------------------------------------------------------------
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

    def _prompt(self):
        if self.method.value != "template":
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
            has_photo = self.photo is not None and getattr(self.photo, "result", None) is not None
            where = "the model (in <b>edit</b> mode)" + (" or the photo" if has_photo else "")
            self.prompt.value = (f"Joint {len(placed) + 1} of 9: click {where} where the "
                                 f"<b>{n.replace('_', ' ')}</b> is (the character's own left and right).")

    def _on_placing(self, change):
        if change["new"]:
            self.viewport.mode.value = "edit"   # clicks place joints instead of turning the view
        self._prompt()

    def start_placing(self) -> None:
        """Turn placing on if template joints are missing (the app does this when the Rig tab opens)."""
        if self.method.value == "template" and self.next_joint is not None and self.model is not None \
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
        self._draft().set_placed(placed, on)
        if self.next_joint is None:
            self.placing.value = False
        self._refresh()
        # the status line follows (an earlier "not placed yet" must not stay there)
        nxt = self.next_joint
        self._say(f"Placed the {name.replace('_', ' ')} ({len(placed)} of 9)"
                  + (f"; next: the {nxt.replace('_', ' ')}." if nxt else ": press <b>Rig</b>."), "info")

    def unplace(self) -> None:
        """Take back the last placed joint."""
        d = self.draft
        if d is not None and d.placed:
            placed = dict(d.placed)
            placed.pop(list(placed)[-1])
            d.set_placed(placed, d.placed_on)
        self._refresh()

    def clear_placed(self) -> None:
        d = self.draft
        if d is not None:
            d.set_placed({}, "")
        self._refresh()

    def on_model_click(self, point) -> None:
        """A click on the model's surface at ``point``: place the next joint half-way through the model."""
        if self.method.value != "template" or self.next_joint is None or not self.placing.value:
            return
        m = self.model
        if m is None:
            return
        p = np.asarray(point, float)
        z = mid_depth(m.V, p[:2])
        if z is not None:
            p = np.array([p[0], p[1], z])
        try:
            self.place(self.next_joint, p, on="model")
        except CreatorError as exc:
            self._error(exc)

    def _on_place_pick(self, change):
        pt = tuple(self.place_picker.point)
        if pt == SENTINEL:
            return
        if getattr(self.viewport, "mode", None) is not None and self.viewport.mode.value != "edit":
            return   # in orbit mode a click turns the view
        if self.place_picker.object is None:   # the browser's picker hit nothing
            self.on_missed_click()
            self.place_picker.point = SENTINEL  # so the next miss is a change too
            return
        self.on_model_click(pt)

    def on_missed_click(self) -> None:
        """A click in the 3-D view that missed the model while joints are being placed: say so."""
        if self.method.value != "template" or self.next_joint is None or not self.placing.value \
                or self.model is None:
            return
        has_photo = self.photo is not None and getattr(self.photo, "result", None) is not None
        n = self.next_joint.replace("_", " ")
        self._say(f"That click missed the model: click on the model itself where the {n} is"
                  + (", or on the photo in the <b>From photo</b> tab." if has_photo else "."), "warn")

    def on_photo_click(self, x, y) -> None:
        """A press on the photo canvas at canvas pixel ``(x, y)``: place the next joint there."""
        if self.method.value != "template" or self.next_joint is None or self.photo is None \
                or not self.placing.value:
            return
        if self.photo.result is None:
            return
        s = self.photo.view_scale()
        try:
            self.place(self.next_joint, (x / s, y / s), on="photo")
        except CreatorError as exc:
            self._error(exc)

    def _show_markers(self):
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

    def template_skeleton(self):
        """The 18-joint skeleton from the placed joints, in the model's world frame."""
        m = self._need_model()
        if self.placed_on == "photo":
            # photo pixels are the drawing's working pixels: its region masks and frame use them
            result = self.photo.result if self.photo is not None else None
            if result is None:
                raise RigError("The photo's regions are gone (a new photo or sketch?).",
                               "Clear the joints and place them again.")
            mask = np.any(np.stack([np.asarray(k, bool) for k in result.masks]), axis=0) \
                if result.masks else None
            sk = human_skeleton(self.placed, mask=mask)
            return skeleton_to_world(sk, result.frame)
        return human_skeleton(self.placed, model=m)

    # -- CREATOR's spheres -------------------------------------------------------------
    def make_spheres(self):
        """Simplify the model into ``n_spheres`` spheres and show them for linking."""
        try:
            m = self._need_model()
            self._progress(0.05, "spheres")
            t0 = time.perf_counter()
            sm = auto_spheres(m, self.n_spheres.value, progress=lambda f: self._progress(f, "spheres"))
        except CreatorError as exc:
            self._error(exc)
            return None
        finally:
            self._progress(None, "")
        self._draft()
        self.linker.set_spheres(sm)
        self.viewport.mode.value = "edit"
        self._say(f"{len(sm)} spheres in {1000 * (time.perf_counter() - t0):.0f} ms. Drag across them "
                  "(or click them in order) to link chains, then press <b>Rig</b>.", "ok")
        return sm

    # -- rigging ---------------------------------------------------------------------------
    def skeleton(self):
        """The skeleton the current method gives (RigError saying what is missing)."""
        if self.method.value == "template":
            return self.template_skeleton()
        if self.linker.spheres is None:
            raise RigError("There are no spheres yet.", "Press Make spheres first.")
        if not self.linker.chains or max(len(c) for c in self.linker.chains) < 2:
            raise RigError("No bones yet: link at least two spheres.",
                           "In edit mode, drag from one sphere across the next ones.")
        return chains_to_skeleton(self.linker.spheres, self.linker.chains)

    def rig(self) -> bool:
        """Make the skeleton, compute the weights, attach them; True on success."""
        t0 = time.perf_counter()
        self.warnings = []
        try:
            m = self._need_model()
            with warnings.catch_warnings(record=True) as caught:   # joints outside the model, named
                warnings.simplefilter("always", RigWarning)
                sk = self.skeleton()
            notes = [str(w.message) for w in caught if issubclass(w.category, RigWarning)]
            self._progress(0.2, "weights")
            self._say("Computing the weights (bone heat)…")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RigWarning)   # rig_model returns them
                self.warnings = notes + list(rig_model(m, sk) or [])
        except CreatorError as exc:
            self._error(exc)
            return False
        finally:
            self._progress(None, "")
        if self.method.value == "spheres":
            self.linker.set_spheres(None, rigged=True)
        else:
            self._draft().rigged = True
        self._refresh()
        self.viewport.mode.value = "edit"
        note = (" Note: " + html.escape(" ".join(self.warnings))) if self.warnings else ""
        self._say(f"Rigged {html.escape(m.name)}: {sk.k} joints, weights in "
                  f"{1000 * (time.perf_counter() - t0):.0f} ms. Drag the joints in the 3-D view "
                  f"(edit mode); <b>orbit</b> turns the view.{note}", "warn" if self.warnings else "ok")
        return True

    def _progress(self, fraction, step):
        if self._progress_fn is not None:
            self._progress_fn(fraction, step)
