"""ANIMA in the viewport: the Open mesh tab's panel (see :mod:`creator_nb.widgets.anima.panel`).

Modules: ``panel`` (the widget and its event handler), ``picking`` (open a mesh, pick vertices),
``handles`` (handles, markers, gizmo, live drags), ``playing`` (keys, time, playback, prompt),
``display`` (shape, visual modes), ``common`` (constants).
"""
from creator_nb.widgets.anima.common import (LIVE_ITERATIONS, MARKER_RADIUS, RELEASE_ITERATIONS,
                                             VISUAL_MODES)
from creator_nb.widgets.anima.panel import AnimaPanel

__all__ = ["AnimaPanel", "VISUAL_MODES", "LIVE_ITERATIONS", "RELEASE_ITERATIONS", "MARKER_RADIUS"]
