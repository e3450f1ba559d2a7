"""SphereLinker: a press on overlapping spheres links the one aimed at, not the one in front."""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.rig.sqem import SphereMesh
from creator_nb.model.scene import Scene
from creator_nb.widgets.view.viewport import Viewport
from creator_nb.widgets.rig.sphere_linker import SphereLinker


def _front_hit(cam, d, centre, radius):
    """Where the ray cam + t d first meets the sphere (t > 0)."""
    rel = cam - centre
    b = rel @ d
    t = -b - np.sqrt(b * b - (rel @ rel - radius ** 2))
    return cam + t * d


def test_a_press_on_overlapping_spheres_links_the_one_whose_centre_is_nearest_the_ray():
    vp = Viewport(Scene(), width=200, height=200)
    vp.mode.value = "edit"
    linker = SphereLinker(vp)
    cam = np.asarray(vp.camera.position, float)
    d = -cam / np.linalg.norm(cam)                      # looking at the origin
    side = np.cross(d, [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    back = np.zeros(3)                                  # a small sphere behind ...
    front = back - 0.6 * d + 0.3 * side                 # ... a big one that hides most of it
    radii = np.array([0.8, 0.3])
    linker.set_spheres(SphereMesh(centers=np.array([front, back]), radii=radii,
                                  edges=np.zeros((0, 2), np.int64), vertex_sphere=np.zeros(0, np.int64)))
    ctl = linker.controller
    # aimed at the small sphere's centre: the browser's picker hits the big one in front
    p = _front_hit(cam, d, front, radii[0])
    ctl.handle({"type": "press", "object": linker.meshes[0], "point": p})
    ctl.handle({"type": "release", "object": ctl.plane, "point": p})
    assert linker.chains == [[1]]
    # aimed at the big sphere's centre: the big one
    d2 = (front - cam) / np.linalg.norm(front - cam)
    p2 = _front_hit(cam, d2, front, radii[0])
    ctl.handle({"type": "press", "object": linker.meshes[0], "point": p2})
    assert linker.chains == [[1, 0]]
