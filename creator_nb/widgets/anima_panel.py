"""The ANIMA panel: moved to :mod:`creator_nb.widgets.anima` (a folder of modules); this name still imports."""
from creator_nb.widgets.anima import (LIVE_ITERATIONS, MARKER_RADIUS, RELEASE_ITERATIONS, VISUAL_MODES,
                                      AnimaPanel)

__all__ = ["AnimaPanel", "VISUAL_MODES", "LIVE_ITERATIONS", "RELEASE_ITERATIONS", "MARKER_RADIUS"]
