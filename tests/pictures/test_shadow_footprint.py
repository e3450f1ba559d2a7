"""The contact shadow's footprint is computed in one place (the static AR picture and the AR view)."""
from __future__ import annotations

import numpy as np

from creator_nb.pictures.ar_render import SHADOW_MIN_RADIUS, SHADOW_SPREAD, shadow_footprint


def test_the_footprint_is_the_box_under_the_model_widened():
    Vw = np.array([[-1.0, 0.0, 2.0], [3.0, 5.0, 4.0], [0.0, 1.0, 3.0]])
    centre, radii = shadow_footprint(Vw)
    assert np.allclose(centre, [1.0, 3.0])
    assert np.allclose(radii, [2.0 * SHADOW_SPREAD, 1.0 * SHADOW_SPREAD])


def test_a_model_with_no_extent_still_casts_a_shadow():
    centre, radii = shadow_footprint(np.array([[0.5, 0.0, -0.5], [0.5, 2.0, -0.5]]))
    assert np.allclose(centre, [0.5, -0.5])
    assert np.all(radii == SHADOW_MIN_RADIUS)
