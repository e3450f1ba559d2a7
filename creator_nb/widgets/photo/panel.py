"""PhotoPanel: MagicToon's "from photo" path (upload, preview, drag to merge, send to the scene).

Thin view: the drawing's state is the scene's: its models and ``scene.drawing``, the
:class:`~creator_nb.model.drawing.DrawingResult` behind them (``panel.result`` reads and
writes it). Every handler takes plain values, so tests call them directly or feed fake
front-end events to the canvas.
"""
from __future__ import annotations

import html

import ipywidgets as W
import numpy as np
from ipycanvas import Canvas, hold_canvas

from creator_nb.pipelines.photo.drawing import from_drawing, merge
from creator_nb.errors import CreatorError
from creator_nb.widgets.sides import SIDES_CHOICES, sides_dropdown

__all__ = ["PhotoPanel"]

_PALETTE = np.array([[230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48],
                     [145, 30, 180], [70, 240, 240], [240, 50, 230], [210, 245, 60], [250, 190, 212],
                     [0, 128, 128], [220, 190, 255]], np.uint8)


def _found(models) -> str:
    """What the status says was found: the characters on the sheet and their regions."""
    from creator_nb.pipelines.photo.drawing import characters_of
    chars = characters_of(models)
    regions = f"{len(models)} region{'s' if len(models) != 1 else ''}"
    if len(chars) == 1:
        return f"1 character, {regions}."
    return f"{len(chars)} characters on the sheet, {regions} (" + ", ".join(
        f"{len(ix)}" for ix in chars.values()) + " per character)."


class PhotoPanel(W.VBox):
    """Upload a photo of a drawing, see its regions, drag across regions to merge them.

    Parameters
    ----------
    scene : creator_nb.model.scene.Scene
        Receives the models (``scene.set_models``) when "Send to scene" is pressed, or at
        once when ``auto_send`` is true.
    auto_send : bool
    **options
        Passed to :func:`creator_nb.pipelines.photo.drawing.from_drawing`; ``sides``
        is the dropdown's first value (:mod:`creator_nb.widgets.sides`, as the
        sketch's), which the photo's models (and merged regions) are then made with.
    """

    def __init__(self, scene, *, auto_send=True, **options):
        self.scene = scene
        self.options = dict(options)
        self.auto_send = auto_send
        #: Called with the :class:`~creator_nb.pipelines.remake.Remake` record whenever the panel replaces the
        #: scene's models (the app keeps it for its undo button); None: nobody listens.
        self.on_replace = None
        self._path = None
        self.upload = W.FileUpload(accept="image/*", multiple=False, description="Photo of a drawing",
                                   tooltip="A photo of a drawing on paper with closed outlines (MagicToon)")
        self.upload.add_class("creator-photo-upload")
        self.canvas = Canvas(width=600, height=600, layout=W.Layout(width="100%", max_width="600px"))
        self.send = W.Button(description="Send to scene", disabled=True, icon="cube",
                              tooltip="Make 3-D models of the photo's regions and put them in the scene")
        self.one_model = W.Button(description="One model", icon="user", disabled=True,
                                  tooltip="Make the character's regions the parts of one model, to rig it as one "
                                          "(each bone then moves only the parts it runs through); "
                                          "Send to scene brings the regions back")
        self.one_model.add_class("creator-photo-one-model")
        self.one_model.on_click(lambda _b: self.send_character())
        self.status = W.HTML("Upload a photo of a drawing with closed outlines.")
        # what the models' sides show, the sketch's choice (kept in each model's meta["options"])
        self.sides = sides_dropdown(self.options.pop("sides", "fill"), css_class="creator-photo-sides",
                                    tooltip="What the photo's models show on their sides beyond the drawing: "
                                            "the region's nearest fill colour, a rim of the outline's colour, "
                                            "or the photo as it is (paper too). Remakes this photo's models.")
        self._image = None        # the photo the panel made the result from (remade when sides change)
        self._showing = False     # the dropdown is showing the scene's choice, not being changed
        self.sides.observe(self._on_sides, names="value")
        self.upload.observe(self._on_upload, names="value")
        self.send.on_click(lambda _b: self.send_to_scene())
        self.canvas.on_mouse_down(self.on_mouse_down)
        self.canvas.on_mouse_move(self.on_mouse_move)
        self.canvas.on_mouse_up(self.on_mouse_up)
        super().__init__([W.HBox([self.upload, self.sides, self.send, self.one_model],
                                 layout=W.Layout(flex_flow="row wrap", align_items="center")),
                          self.canvas, self.status])
        # the preview follows scene.drawing, whoever sets it (this panel, another one, Make 3D, a file)
        self.scene.observe(self._on_drawing, "drawing")
        self._on_drawing()

    @property
    def result(self):
        """The :class:`~creator_nb.pipelines.photo.drawing.DrawingResult` being edited: ``scene.drawing``."""
        return self.scene.drawing

    @result.setter
    def result(self, value):
        self.scene.drawing = value

    # -- handlers -----------------------------------------------------------------------
    def _on_upload(self, change):
        if change["new"]:
            self.load(change["new"])

    def _on_sides(self, change):
        """New sides: remake the photo's models with them, if the result is this panel's photo unmerged
        (a merge or a photo from elsewhere keeps its models: the choice applies to the next photo or merge)."""
        r = self.result
        if self._showing or r is None or r.options.get("sides", "fill") == change["new"]:
            return
        if self._image is not None and self._image[0] is r and r.merge_maps is None:
            self.load(self._image[1])
        else:
            self._say(f"New photos and merges get sides: {change['new']}.")

    def _on_drawing(self, change=None):
        r = self.result
        if r is not None and r.options.get("sides") in [v for _, v in SIDES_CHOICES]:
            self._showing = True
            try:
                self.sides.value = r.options["sides"]         # a reopened scene shows its photo's choice
            finally:
                self._showing = False
        if self.result is None:
            self.send.disabled = self.one_model.disabled = True
            with hold_canvas():
                self.canvas.clear()
        else:
            self.send.disabled = self.one_model.disabled = False
            self.draw()

    def load(self, image):
        """Make models from ``image`` (anything :func:`from_drawing` takes); errors go to the status line.

        On an error the photo shown before (and its regions) stays.
        """
        try:
            result = from_drawing(image, **{**self.options, "sides": self.sides.value})
        except CreatorError as exc:
            self._say(exc.user_message(), error=True)
            return None
        self._image = (result, image)
        note = " ".join(w for w in result.warnings if "characters were found" not in w)
        said = f"{_found(result.models)} Drag across regions to merge them. {note}"
        if self.auto_send:
            self._replace(result, said)
        else:
            self.result = result
            self._say(said)
        return self.result

    def on_mouse_down(self, x, y):
        self._path = [(float(x), float(y))] if self.result is not None else None

    def on_mouse_move(self, x, y):
        if self._path is not None:
            self._path.append((float(x), float(y)))

    def on_mouse_up(self, x, y):
        if self._path is None:
            return
        self._path.append((float(x), float(y)))
        path, self._path = np.asarray(self._path) / self.view_scale(), None
        if len(path) < 2 or np.ptp(path, axis=0).max() < 2:
            return
        self.merge(path=path)

    def merge(self, regions=None, *, path=None):
        """Merge regions (1-based numbers) or the regions a drag ``path`` crossed; errors go to the status line.

        Returns the new result, or None when nothing was merged.
        """
        if self.result is None:
            return None
        from creator_nb.model.clip import model_uid
        for m in self.result.models:
            model_uid(m)           # the regions the merge renumbers stay the same models (clips, undo)
        try:
            merged = merge(self.result, regions, path=path, sides=self.sides.value)
        except CreatorError as exc:
            self._say(exc.user_message(), error=True)
            return None
        said = f"Merged: {_found(merged.models)}"
        if self.auto_send:
            self._replace(merged, said)
        else:
            self.result = merged
            self._say(said)
        return self.result

    def send_to_scene(self):
        """Put the result's models into the scene in place of its models (undoable, see :meth:`_replace`)."""
        if self.result is not None:
            return self._replace(self.result, f"Sent {len(self.result.models)} regions to the scene.")
        return None

    def send_character(self):
        """Put one model per character in the scene, its regions as parts
        (:func:`creator_nb.pipelines.photo.parts.character_models`): rigged, each bone's weights stay on
        the parts its chain runs through. Undoable; the drawing keeps its regions (Send to scene, merge)."""
        if self.result is None:
            return None
        from creator_nb.pipelines.photo.parts import character_models
        from creator_nb.pipelines.remake import replace_models
        try:
            models = character_models(self.result)
        except CreatorError as exc:
            self._say(exc.user_message(), error=True)
            return None
        record = replace_models(self.scene, models, drawing=self.result, action="One model")
        parts = sum(len(m.meta.get("regions", [])) for m in models)
        self._say(f"{len(models)} model{'s' if len(models) != 1 else ''} of {parts} parts (the regions). "
                  f"{record.describe()}".strip())
        if self.on_replace is not None:
            self.on_replace(record)
        return record

    def _replace(self, result, said):
        """Make ``result`` the scene's drawing and its models the scene's, as Make 3D does
        (:func:`creator_nb.pipelines.remake.replace_models`: the replaced model's rig, placed joints and clips
        go to the one new model, if there is one); say what was kept or detached."""
        from creator_nb.pipelines.remake import replace_models
        record = replace_models(self.scene, list(result.models), drawing=result, action="From photo")
        self._say(f"{said} {record.describe()}".strip())
        if self.on_replace is not None:
            self.on_replace(record)
        return record

    # -- view ---------------------------------------------------------------------------
    def view_scale(self) -> float:
        """Canvas pixels per photo pixel (the preview is drawn at the photo's size)."""
        return self.canvas.width / self.result.image.rgb.shape[1] if self.result is not None else 1.0

    def preview(self):
        """(h, w, 4) uint8: the photo with its regions tinted and the outline map dark."""
        r = self.result
        rgb = r.image.rgb.astype(np.float32)
        lab = r.labels
        tint = _PALETTE[(lab - 1) % len(_PALETTE)].astype(np.float32)
        on = lab > 0
        rgb[on] = 0.55 * rgb[on] + 0.45 * tint[on]
        rgb[r.segmentation.outline & ~on] *= 0.4
        out = np.empty(rgb.shape[:2] + (4,), np.uint8)
        out[..., :3] = rgb.astype(np.uint8)
        out[..., 3] = 255            # RGBA: ipycanvas sends it as lossless PNG
        return out

    def draw(self):
        img = self.preview()
        h, w = img.shape[:2]
        with hold_canvas():
            self.canvas.width, self.canvas.height = w, h
            self.canvas.clear()
            self.canvas.put_image_data(img, 0, 0)

    def _say(self, text, error=False):
        color = "#b00020" if error else "#333"
        self.status.value = f"<span style=\"color:{color}\">{html.escape(text)}</span>"
