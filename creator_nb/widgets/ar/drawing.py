"""The AR view's drawing: a sheet's characters placed as groups, over the drawing on its own photo.

A mixin of :class:`creator_nb.widgets.ar.view.ARView` (MagicToon registers the models on the drawing
card; :mod:`creator_nb.pipelines.ar.drawing` does the work): a click placing a model of a drawn
character of several models places the whole character as one group, *Place drawing* puts every
character in the photo, and *Use the drawing's photo* shows the photo the models were made from,
its sheet the plane, the characters lying over their drawing.
"""
from __future__ import annotations

from creator_nb.errors import CreatorError, PhotoARError

__all__ = ["DrawingPlacing"]


class DrawingPlacing:
    """Characters as groups (needs ``scene``, ``ar``, ``status``, ``load_photo``, ``_say_error``)."""

    def _place_character(self, uv, copy=False):
        """A click placing a drawn character of several models (its region and parts): the whole
        character as one group (:func:`creator_nb.pipelines.ar.drawing.place_character`), when none of
        it is placed yet or for a copy (a double click); None for a model that is a character alone
        or already placed (the click moves it, and its group, as usual)."""
        from creator_nb.pipelines.ar.drawing import character_of, place_character
        index = self.scene.selection
        group = character_of(self.scene, index)
        if len(group) < 2:
            return None
        placed = [i for i, q in enumerate(self.ar.placements) if q.model in group]
        if placed and not copy:
            return None
        sel = self.ar.selected
        like = self.ar.placements[sel] if copy and 0 <= sel < len(self.ar.placements) \
            and self.ar.placements[sel].model in group else None
        new = place_character(self.scene, index, self.ar.require_plane().hit(uv), like=like)
        return new[group.index(index)] if index in group else new[0]

    def _drawing_button(self):
        import ipywidgets as W
        b = W.Button(description="Place drawing", icon="image",
                     tooltip="Put every character of the drawing in the photo, each its own group (on the "
                             "drawing's own sheet: over the drawing, at its size)")
        b.on_click(lambda _: self.place_drawing())
        b.add_class("creator-ar-place-drawing")
        return b

    def _drawing_photo_button(self):
        import ipywidgets as W
        b = W.Button(description="Use the drawing's photo", icon="image",
                     tooltip="The photo the models were made from (From photo): its sheet of paper is the plane, "
                             "and the characters lie over their drawing")
        b.on_click(lambda _: self.use_drawing_photo())
        b.add_class("creator-ar-drawing-photo")
        self.drawing_photo_button = b
        return b

    def use_drawing_photo(self) -> bool:
        """*Use the drawing's photo*: show the photo the scene's drawing was made from, find its sheet,
        and lay the characters over the drawing (:func:`creator_nb.pipelines.ar.drawing.drawing_photo`)."""
        from creator_nb.pipelines.ar.drawing import drawing_photo
        try:
            photo = drawing_photo(self.scene)
        except CreatorError as exc:
            self._say_error(exc)
            return False
        return self.load_photo(photo)

    def _drawing_on_new_photo(self):
        """A new photo that is the drawing's own (its sheet in view): its characters lie over it."""
        from creator_nb.pipelines.ar.drawing import drawing_on_photo
        if drawing_on_photo(self.scene) and not self.ar.placements:
            self.place_drawing()

    def place_drawing(self):
        """*Place drawing*: every character of the drawing in the photo, each its own group, over the
        drawing on its sheet when this photo is the drawing's (:func:`creator_nb.pipelines.ar.drawing.place_drawing`);
        returns the groups, or None with the reason in the status line."""
        from creator_nb.pipelines.ar.drawing import drawing_on_photo, place_drawing
        try:
            if self.ar is None:
                raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
            groups = place_drawing(self.scene)
        except CreatorError as exc:
            self._say_error(exc)
            return None
        where = "over the drawing on its sheet" if drawing_on_photo(self.scene) else "side by side"
        self.status.value = (f"{len(groups)} character(s) placed {where}, each its own group: click one's "
                             "model to select it, then move, turn, animate or walk it.")
        return groups
