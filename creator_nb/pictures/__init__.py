"""Static pictures: what notebooks and exports show, drawn as the viewport draws.

A numpy z-buffer renderer (:mod:`~creator_nb.pictures.render`), matplotlib figures, rig figures,
models composited into photos, and the camera and lights every view shares
(:mod:`~creator_nb.pictures.view_setup`).
"""
