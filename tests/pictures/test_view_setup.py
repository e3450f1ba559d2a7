"""The shared camera frames a whole motion (every frame in the picture)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from creator_nb.pictures.rig_figures import project
from creator_nb.pictures.view_setup import DEFAULT_CAMERA, motion_camera


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), lift=st.floats(0.0, 3.0), azimuth=st.floats(-80, 80),
       elevation=st.floats(-30, 45))
def test_motion_camera_keeps_every_frame_in_the_picture(seed, lift, azimuth, elevation):
    rng = np.random.default_rng(seed)
    rest = rng.normal(size=(200, 3)) * [0.3, 1.0, 0.2]
    frames = [rest + [0.0, lift * np.sin(np.pi * k / 8), 0.0] + rng.normal(scale=0.05, size=rest.shape)
              for k in range(9)]                                    # a jump: the peak far above the rest pose
    cam = motion_camera(DEFAULT_CAMERA.orbit(elevation=elevation, azimuth=azimuth), frames)
    for U in frames:
        xy = project(cam, U, 200, 200)
        assert ((xy >= 0) & (xy <= 200)).all()


def test_fit_takes_models_and_arrays_alike():
    from creator_nb.model.scene import Model
    V = np.array([[0, 0, 0], [1, 2, 0], [0, 1, 1.0]])
    m = Model(V=V, F=np.array([[0, 1, 2]]))
    assert DEFAULT_CAMERA.fit([m]) == DEFAULT_CAMERA.fit([V]) == DEFAULT_CAMERA.fit(V)
