"""What a model's sides show: the one choice the Sketch controls and the From photo tab share.

The values are :data:`creator_nb.pipelines.sketch.modeling.SIDES` (the sketch's
``from_strokes(sides=)`` and the photo's ``from_drawing(sides=)``); the model
keeps the one it was made with in ``model.meta["options"]["sides"]``.
"""
from __future__ import annotations

import ipywidgets as W

from creator_nb.pipelines.sketch.modeling import SIDES

__all__ = ["SIDES_CHOICES", "SIDES_TOOLTIP", "sides_dropdown"]

_LABELS = {"fill": "sides: fill colour", "outline": "sides: outline rim",
           "drawing": "sides: the drawing, paper too"}

#: The dropdown's (label, value) pairs, one per :data:`SIDES`, in its order.
SIDES_CHOICES = tuple((_LABELS[v], v) for v in SIDES)

#: What the choice does, for the dropdown's tooltip.
SIDES_TOOLTIP = ("What the model's sides show beyond the drawing: the nearest fill colour, a rim of the "
                 "outline's colour, or the drawing as it is")


def sides_dropdown(value="fill", tooltip=SIDES_TOOLTIP, width="210px", css_class="creator-sides") -> W.Dropdown:
    """A dropdown of :data:`SIDES_CHOICES` with the CSS class ``css_class``."""
    d = W.Dropdown(options=list(SIDES_CHOICES), value=value, layout=W.Layout(width=width), tooltip=tooltip)
    d.add_class(css_class)
    return d
