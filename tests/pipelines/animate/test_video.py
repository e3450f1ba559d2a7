"""Filming the 3-D view's animation: frames framed on the whole motion, see-through backgrounds."""
import numpy as np
import pytest

from creator_nb.errors import ExportError
from creator_nb.model.scene import Scene
from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.pipelines.animate.motions import MOTIONS, builtin_motion, stick_figure
from creator_nb.pipelines.animate.video import frame_times, view_frames


def scene_with(move, fps=8):
    s = Scene()
    s.fps = fps
    m = stick_figure(detail=4)
    s.models = [m]
    s.add_clip(builtin_motion(move, model=m, fps=fps), model=m)
    return s


@pytest.mark.parametrize("move", list(MOTIONS))
def test_every_frame_shows_the_whole_model_on_a_clear_background(move):
    s = scene_with(move)
    F = view_frames(s, fps=s.fps, width=96, height=80, transparent=True)
    assert F.shape == (len(frame_times(s.clips[0], s.fps)), 80, 96, 4) and F.dtype == np.uint8
    alpha = F[..., 3]
    assert (alpha > 0).any(axis=(1, 2)).all()                     # the model is in every frame
    border = np.concatenate([alpha[:, 0], alpha[:, -1], alpha[:, :, 0], alpha[:, :, -1]], axis=1)
    assert (border == 0).all()                                     # ... and never cut by the frame
    assert (alpha[:, 0, 0] == 0).all()
    if move != "wave":                                             # the moves move
        assert np.abs(np.diff(alpha.astype(int), axis=0)).sum() > 0


def test_a_moving_model_stays_in_the_frame_all_along():
    s = Scene()
    m = stick_figure(detail=4)
    s.models = [m]
    s.add_clip(two_endpoint_clip(end_position=(4.0, 0.0, 0.0), duration=1.0, model=m), model=m)
    F = view_frames(s, fps=6, width=64, height=64, transparent=True)
    cols = [np.flatnonzero(f[..., 3].any(axis=0)) for f in F]
    assert all(c.size and c[0] > 0 and c[-1] < 63 for c in cols)
    assert cols[-1].mean() > cols[0].mean() + 10                  # it went right, the camera did not follow


def test_no_clip_no_film():
    s = Scene()
    s.models = [stick_figure(detail=3)]
    with pytest.raises(ExportError, match="no clip"):
        view_frames(s)
