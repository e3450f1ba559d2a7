"""The AR view's old module path (notebooks and benchmarks import it): see :mod:`creator_nb.widgets.ar`."""
from creator_nb.widgets.ar import DOUBLE_CLICK_S, PHOTO_DISTANCE, ARView

__all__ = ["ARView", "PHOTO_DISTANCE", "DOUBLE_CLICK_S"]
