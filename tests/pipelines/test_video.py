"""Filming the animation: the AR photo's frames and the video file (creator_nb.pipelines.video)."""
import numpy as np
import pytest

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import ransac_plane
from creator_nb.errors import ExportError
from creator_nb.io.rgbd import ARPhoto
from creator_nb.model.placement import ARPlane, ARScene
from creator_nb.pipelines.animate.video import frame_times
from creator_nb.pipelines.video import export_video, photo_frames

from tests.pipelines.animate.test_video import scene_with


def _floor_scene(s, W=120, H=90):
    K = cam.intrinsic_matrix(110.0, 110.0, (W - 1) / 2, (H - 1) / 2)
    T = cam.look_at_pose([0, 1.2, 0], [0, 1.2 - np.tan(np.radians(25)), -1.0])
    rays = cam.pixel_rays(K, W, H).reshape(-1, 3) @ T[:3, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -1.2 / rays[:, 1]
    depth = np.where(np.isfinite(t) & (t > 0), t, 0).reshape(H, W)
    photo = ARPhoto(rgb=np.full((H, W, 3), 90, np.uint8), K=K, depth=depth)
    plane = ARPlane.from_fit(photo, ransac_plane(cam.back_project(depth, K), min_area=0.05))
    plane.model_height = 0.5
    ar = ARScene(plane=plane)
    ar.click((W // 2, int(H * 0.6)), 0, s.models[0].V)
    s.ar = ar


def test_the_photo_film_shows_the_model_moving_in_the_photo():
    s = scene_with("jump")
    with pytest.raises(ExportError, match="photo"):
        photo_frames(s)
    _floor_scene(s)
    seen = []
    F = photo_frames(s, fps=s.fps, progress=seen.append)
    assert F.shape[0] == len(frame_times(s.clips[0], s.fps)) and (F[..., 3] == 255).all()
    changed = [np.abs(a.astype(int) - b).sum() for a, b in zip(F, F[1:])]
    assert sum(c > 0 for c in changed) >= len(changed) // 2
    assert np.all(np.diff(seen) > 0) and seen[-1] <= 1.0


@pytest.mark.parametrize("name, transparent", [("a.mp4", False), ("a.gif", True)])
def test_export_video_writes_the_file_with_progress(tmp_path, name, transparent):
    s = scene_with("run")
    seen = []
    path = export_video(s, tmp_path / name, width=48, height=48, transparent=transparent, progress=seen.append)
    assert path.exists() and path.stat().st_size > 0
    assert seen[-1] == 1.0 and np.all(np.diff(seen) >= 0)


def test_the_photo_film_cannot_be_see_through(tmp_path):
    s = scene_with("run")
    with pytest.raises(ExportError, match="transparent"):
        export_video(s, tmp_path / "a.gif", source="photo", transparent=True)
