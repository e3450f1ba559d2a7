"""The AR tab: the scene's models placed in a photo (:class:`ARView`), a thin view of ``scene.ar``.

Modules: :mod:`~creator_nb.widgets.ar.view` (the widget, the scene binding, the three.js cache),
:mod:`~creator_nb.widgets.ar.placing` (clicks, sliders, paths and walks),
:mod:`~creator_nb.widgets.ar.posing` (the pose at the scene's time, playing with the 3-D view),
:mod:`~creator_nb.widgets.ar.exports` (PNG, GIF, GLB, model-viewer page) and
:mod:`~creator_nb.widgets.ar.three` (the pythreejs objects).
"""
from creator_nb.widgets.ar.view import DOUBLE_CLICK_S, PHOTO_DISTANCE, ARView

__all__ = ["ARView", "PHOTO_DISTANCE", "DOUBLE_CLICK_S"]
