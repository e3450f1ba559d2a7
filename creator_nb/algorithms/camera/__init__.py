"""Cameras and the real world: pinhole cameras, support planes, sheets of paper, occluders.

The pinhole camera's functions are also reachable here (``from creator_nb.algorithms import camera``,
``camera.intrinsics_from_fov``), as they were before the stage folders.
"""
from creator_nb.algorithms.camera.pinhole import *  # noqa: F401,F403
from creator_nb.algorithms.camera.pinhole import __all__  # noqa: F401
