"""The timeline under the 3-D view: :mod:`~creator_nb.widgets.timeline.panel` (transport and
scrubbing), :mod:`~creator_nb.widgets.timeline.clips` (the clip menu, length and label),
:mod:`~creator_nb.widgets.timeline.keys` (key slots, set / delete key) and
:mod:`~creator_nb.widgets.timeline.browser` (playing in the browser with three.js actions)."""
from creator_nb.widgets.timeline.panel import KEYING_LENGTH, TICK_MS, Timeline

__all__ = ["Timeline", "KEYING_LENGTH", "TICK_MS"]
