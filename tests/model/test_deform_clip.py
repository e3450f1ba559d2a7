"""DeformClip: solved per-vertex frames as a clip the scene stores, plays and saves."""
import numpy as np
import pytest
import trimesh

from creator_nb.errors import AnimationError
from creator_nb.model.archive import load_scene, save_scene
from creator_nb.model.clip import Clip
from creator_nb.model.deform_clip import DeformClip, thin_frames
from creator_nb.model.handles import Handles
from creator_nb.model.scene import Model, Scene
from creator_nb.pipelines.animate.playback import shown_vertices


def _ball():
    s = trimesh.creation.icosphere(subdivisions=1)
    m = Model(name="ball")
    m.set_geometry(np.asarray(s.vertices), np.asarray(s.faces, dtype=np.int64))
    return m


def _frames(m, f=9):
    V = np.asarray(m.V)
    return np.stack([V * (1.0 + 0.3 * np.sin(i / (f - 1) * np.pi)) + [0, 0.1 * i, 0] for i in range(f)])


def test_frames_play_linearly_between_frames_and_wrap():
    m = _ball()
    U = _frames(m)
    clip = DeformClip.from_frames(m, U, fps=24)
    assert isinstance(clip, Clip) and not clip.is_empty
    assert clip.n_vertex_frames == 9 and clip.end_time == pytest.approx(8 / 24)
    np.testing.assert_allclose(clip.vertices_at(3 / 24), U[3], atol=1e-6)
    np.testing.assert_allclose(clip.vertices_at(3.5 / 24), 0.5 * (U[3] + U[4]), atol=1e-6)
    # looping: just after the end the clip starts again
    np.testing.assert_allclose(clip.vertices_at(8 / 24 + 1 / 24), U[1], atol=1e-5)
    assert clip.animates(m)
    other = Model(name="ball")
    other.set_geometry(np.zeros((5, 3)), np.array([[0, 1, 2]]))
    assert not clip.animates(other)


def test_wrong_frames_are_refused_with_a_hint():
    m = _ball()
    with pytest.raises(AnimationError, match="frames must be"):
        DeformClip.from_frames(m, np.zeros((3, 4, 3)), fps=24)


def test_the_scene_plays_the_frames_in_every_view():
    m = _ball()
    s = Scene()
    s.models = [m]
    U = _frames(m)
    s.clips = [DeformClip.from_frames(m, U, fps=24)]
    s.current_time = 5 / 24
    np.testing.assert_allclose(shown_vertices(s, m), U[5], atol=1e-6)


def test_thinned_to_the_size_cap_keeps_the_ends():
    m = _ball()
    U = _frames(m, f=49)
    n = m.n_vertices
    limit = 10 * n
    assert thin_frames(49, n, limit) > 1
    clip = DeformClip.from_frames(m, U, fps=24, limit=limit)
    assert clip.n_vertex_frames * n <= limit
    assert clip.end_time == pytest.approx(48 / 24)
    np.testing.assert_allclose(clip.vertices_at(0.0), U[0], atol=1e-6)
    np.testing.assert_allclose(clip.vertices_at(clip.end_time - 1e-9), U[-1], atol=1e-3)


def test_saved_and_reopened_keeps_frames_and_handle_keys(tmp_path):
    m = _ball()
    h = Handles()
    h.add("top", [0], m.V)
    h.set_key(0.0)
    h.move("top", [0, 0.2, 0])
    h.set_key(8 / 24)
    m.handles = h
    s = Scene()
    s.models = [m]
    U = _frames(m)
    s.clips = [DeformClip.from_frames(m, U, fps=24, handles=h)]
    path = save_scene(s, tmp_path / "anima.creator")
    back = load_scene(path)
    clip = back.clips[0]
    assert isinstance(clip, DeformClip)
    np.testing.assert_allclose(clip.vertex_frames, U.astype(np.float32))
    np.testing.assert_allclose(clip.handle_times, [0.0, 8 / 24])
    assert clip.animates(back.models[0])
    np.testing.assert_allclose(clip.key_times(), [0.0, 8 / 24])
    assert isinstance(clip.copy(), DeformClip)
