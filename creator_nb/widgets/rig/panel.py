"""RigPanel: the app's Rig step (after Make 3D or From photo): make a skeleton, weights, then pose.

Two ways to a skeleton, as the papers have them:

* **human template** (MagicToon, Sec. 4.4): place nine joints (head, neck,
  pelvis, shoulders, hands, feet) by clicking the model in the viewport
  (edit mode) or the photo in the From-photo tab; the other nine joints are
  inferred (:func:`creator_nb.human_skeleton`; :mod:`creator_nb.widgets.rig.template`);
* **auto-rig** (CREATOR, Deformation 1): simplify the model into a number of
  spheres (sphere meshes), link spheres into chains in the viewport
  (:class:`~creator_nb.widgets.rig.sphere_linker.SphereLinker`).

*Rig* computes bone-heat weights (:func:`creator_nb.pipelines.rig.rigging.rig_model`) and the
joints become draggable in the viewport's edit mode (:class:`~creator_nb.widgets.view.rig_view.RigView`).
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

from creator_nb.errors import CreatorError, RigError, RigWarning
from creator_nb.model.rig_draft import RigDraft
from creator_nb.pipelines.rig.rigging import auto_spheres, chains_to_skeleton, rig_model
from creator_nb.widgets.rig.sphere_linker import SphereLinker
from creator_nb.widgets.rig.template import TemplatePlacer

__all__ = ["RigPanel"]

#: The draft's traits the panel shows.
_DRAFT_SHOWN = ["placed", "placed_on", "rigged"]
#: The Rig's last stage, after :data:`creator_nb.pipelines.rig.rigging.RIG_STAGES`: the page builds and
#: draws what the kernel sent (name, where the progress bar stands).
PAGE_STAGE = ("drawing the rig in the page", 0.95)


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
        self.last_timing: dict = {}            # the last Rig's stages in ms (rig())
        self.method = W.ToggleButtons(options=[("human template (MagicToon)", "template"),
                                               ("auto-rig with spheres (CREATOR)", "spheres")],
                                      value="template", style={"button_width": "250px"})
        # spheres
        self.n_spheres = W.IntSlider(value=12, min=3, max=60, description="spheres",
                                     layout=W.Layout(width="300px"))
        self.spheres_button = W.Button(description="Make spheres", icon="circle-o",
                                     tooltip="Fill the model with spheres; link them into bones (CREATOR's sphere skeleton)")
        self.spheres_button.on_click(lambda _: self.make_spheres())
        self.linker = SphereLinker(viewport)
        self.spheres_box = W.VBox([W.HBox([self.n_spheres, self.spheres_button]), self.linker],
                                  layout=W.Layout(display="none"))
        # rig
        self.rig_button = W.Button(description="Rig", icon="male", button_style="primary",
                                   tooltip="Give the model its skeleton: compute how the skin follows each bone (bone heat weights) and make the joints draggable")
        self.rig_button.add_class("creator-rig")
        self.rig_button.on_click(lambda _: self.rig())
        self.method.observe(self._on_method, "value")
        # template: the nine joints placed by clicking
        self.template = TemplatePlacer(self)
        t = self.template
        self.prompt, self.placing, self.markers, self.place_picker = t.prompt, t.placing, t.markers, t.place_picker
        self.template_box = t
        viewport.rig.bar.on_message = self.say   # "the root is fixed" and the like reach the status line
        super().__init__([self.method, self.template_box, self.spheres_box,
                          W.HBox([self.rig_button]), viewport.rig.bar])
        self.add_class("creator-rig-panel")
        scene.observe(self._bind, ["models", "selection"])
        self._bind()

    # -- messages -------------------------------------------------------------------------
    def say(self, text, kind="info") -> None:
        """Tell the user (the app's status line); ``kind`` in ``info ok warn error``."""
        self.last_message, self.last_kind = text, kind
        self._say_fn(text, kind)

    def error(self, exc: CreatorError) -> None:
        """Show a CreatorError's message as an error."""
        self.say("⚠ " + html.escape(exc.user_message()), "error")

    @property
    def model(self):
        """The model the panel rigs: the selected one, else the only one."""
        m = self.scene.selected
        if m is None and len(self.scene.models) == 1:
            m = self.scene.models[0]
        return m

    def need_model(self):
        """The model to rig (RigError saying what to do when there is none)."""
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
        self.template.show_prompt()

    # -- the model's draft ------------------------------------------------------------------
    @property
    def draft(self):
        """The model's :class:`~creator_nb.model.rig_draft.RigDraft` (None before anything was placed)."""
        m = self.model
        return None if m is None else m.rig_draft

    def ensure_draft(self) -> RigDraft:
        """The model's draft, made on first use (RigError when there is no model)."""
        m = self.need_model()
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
        self.refresh()

    def _on_model_draft(self, change):
        if change["old"] is not None:
            change["old"].unobserve(self._on_draft_change, _DRAFT_SHOWN)
        if change["new"] is not None:
            change["new"].observe(self._on_draft_change, _DRAFT_SHOWN)
        self.linker.bind(change["new"], rigged=self.model is not None and self.model.is_rigged)
        self.refresh()

    def _on_draft_change(self, change=None):
        self.refresh()

    def refresh(self) -> None:
        """Show the draft: markers and prompt."""
        self.template.show_markers()
        self.template.show_prompt()

    # -- the human template (widgets/rig/template.py) -----------------------------------------
    @property
    def placed(self) -> dict:
        """The template joints placed so far (a copy): name -> (x, y, z) model point or (x, y) photo pixel."""
        return self.template.placed

    @property
    def placed_on(self):
        """Where the placed joints are: ``"model"``, ``"photo"``, or None when none is."""
        return self.template.placed_on

    @property
    def next_joint(self):
        """The next template joint to place (None when all nine are)."""
        return self.template.next_joint

    def start_placing(self) -> None:
        """Turn placing on if template joints are missing (the app does this when the Rig tab opens)."""
        self.template.start_placing()

    def place(self, name, point, on="model") -> None:
        """Place template joint ``name`` at ``point`` ((x, y, z) model point or (x, y) photo pixel)."""
        self.template.place(name, point, on)

    def unplace(self) -> None:
        """Take back the last placed joint."""
        self.template.unplace()

    def clear_placed(self) -> None:
        self.template.clear_placed()

    def on_model_click(self, point) -> None:
        """A click on the model's surface at ``point`` (3,): place the next joint half-way through the model."""
        self.template.on_model_click(point)

    def on_missed_click(self) -> None:
        """A click in the 3-D view that missed the model while joints are being placed: say so."""
        self.template.on_missed_click()

    def on_photo_click(self, x, y) -> None:
        """A press on the photo canvas at canvas pixel ``(x, y)``: place the next joint there."""
        self.template.on_photo_click(x, y)

    def template_skeleton(self):
        """The 18-joint skeleton from the placed joints, in the model's world frame."""
        return self.template.skeleton()

    # -- CREATOR's spheres -------------------------------------------------------------
    def make_spheres(self):
        """Simplify the model into ``n_spheres`` spheres and show them for linking."""
        try:
            m = self.need_model()
            self._progress(0.05, "spheres")
            t0 = time.perf_counter()
            sm = auto_spheres(m, self.n_spheres.value, progress=lambda f: self._progress(f, "spheres"))
        except CreatorError as exc:
            self.error(exc)
            return None
        finally:
            self._progress(None, "")
        self.ensure_draft()
        self.linker.set_spheres(sm)
        self.viewport.mode.value = "edit"
        self.say(f"{len(sm)} spheres in {1000 * (time.perf_counter() - t0):.0f} ms. Drag across them "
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
        return self.linker.named(chains_to_skeleton(self.linker.spheres, self.linker.chains))   # its names box

    def rig(self) -> bool:
        """Make the skeleton, compute the weights, attach them; True on success.

        The progress bar names each stage: "skeleton", "weights" (bone heat),
        "drawing the rig" (the viewport builds the skinned mesh, bones and joint
        handles), "drawing the rig in the page" (until the page has taken the
        rig's messages); the status line gives the weights' time and the whole step's.
        """
        t0 = time.perf_counter()
        self.warnings = []
        times = {}

        def stage(fraction, name):
            times[name] = time.perf_counter()
            self._progress(fraction, name)
            if name == "drawing the rig" and self.method.value == "template":
                # the placed joints' markers go before the rig comes (the rig's joints show them):
                # after it, their going was one more redraw in the page to wait for
                self.template.markers.children = ()

        try:
            m = self.need_model()
            stage(0.05, "skeleton")
            with warnings.catch_warnings(record=True) as caught:   # joints outside the model, named
                warnings.simplefilter("always", RigWarning)
                sk = self.skeleton()
            notes = [str(w.message) for w in caught if issubclass(w.category, RigWarning)]
            self.say("Working out how the skin follows each bone (bone heat weights)…")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RigWarning)   # rig_model returns them
                self.warnings = notes + list(rig_model(m, sk, progress=stage) or [])
            if self.method.value == "spheres":
                self.linker.set_spheres(None, rigged=True)
            else:
                self.ensure_draft().rigged = True
            self.refresh()
            self.viewport.mode.value = "edit"
            # the page builds and draws what was sent: the page takes messages in order, so the
            # bar, hidden by the next message, stays until the page has taken every one of the rig
            stage(PAGE_STAGE[1], PAGE_STAGE[0])
        except CreatorError as exc:
            self.refresh()   # the placed joints' markers again, if they went
            self.error(exc)
            return False
        finally:
            self._progress(None, "")
        t1 = time.perf_counter()
        t_w = times.get("drawing the rig", t1) - times.get("weights", t0)
        self.last_timing = {"total_ms": 1000 * (t1 - t0), "weights_ms": 1000 * t_w,
                            "skeleton_ms": 1000 * (times.get("weights", t0) - times.get("skeleton", t0)),
                            "drawing_ms": 1000 * (t1 - times.get("drawing the rig", t1))}
        note = (" Note: " + html.escape(" ".join(self.warnings))) if self.warnings else ""
        self.say(f"Rigged {html.escape(m.name)}: {sk.k} joints, weights in {1000 * t_w:.0f} ms "
                 f"(all of it {1000 * (t1 - t0):.0f} ms). Drag the joints in the 3-D view "
                 f"(edit mode); <b>orbit</b> turns the view.{note}", "warn" if self.warnings else "ok")
        return True

    def _progress(self, fraction, step):
        if self._progress_fn is not None:
            self._progress_fn(fraction, step)
