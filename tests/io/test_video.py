"""write_video: GIF keeps alpha as transparency, MP4 is composited on white; bad frames and places refused."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, ImageSequence

from creator_nb.errors import ExportError
from creator_nb.io.video import write_video


def frames(n=5, h=32, w=48):
    """A red square moving over a transparent background: (n, h, w, 4) uint8."""
    F = np.zeros((n, h, w, 4), np.uint8)
    for i in range(n):
        F[i, 8:20, 4 + 4 * i:16 + 4 * i] = (220, 30, 30, 255)
    return F


def test_gif_keeps_alpha_as_transparency(tmp_path):
    F = frames()
    p = write_video(tmp_path / "a.gif", F, fps=10, transparent=True)
    im = Image.open(p)
    got = [np.array(fr.convert("RGBA")) for fr in ImageSequence.Iterator(im)]
    assert len(got) == len(F) and im.info["duration"] == 100
    for g, f in zip(got, F):
        assert ((g[..., 3] > 127) == (f[..., 3] > 127)).all()
        inside = f[..., 3] > 127
        assert np.abs(g[inside][:, :3].astype(int) - f[inside][:, :3]).max() <= 8


def test_an_opaque_gif_and_an_mp4_are_on_white(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v2 as imageio

    F = frames(n=6, h=33, w=47)                         # odd sides: padded to even for H.264
    g = Image.open(write_video(tmp_path / "a.gif", F, fps=12))
    first = np.array(g.convert("RGBA"))
    assert (first[..., 3] == 255).all() and (first[0, 0, :3] == 255).all()
    p = write_video(tmp_path / "a.mp4", F, fps=12)
    r = imageio.get_reader(p, format="FFMPEG")
    got = [f for f in r]
    assert r.get_meta_data()["fps"] == pytest.approx(12)
    r.close()
    assert len(got) == len(F) and got[0].shape[:2] == (34, 48)
    assert got[0][0, 0].min() > 240                     # background white
    assert got[0][14, 10, 0] > 150 and got[0][14, 10, 1] < 100   # the red square


@pytest.mark.parametrize("bad", [np.zeros((3, 8, 8, 3), np.uint8), np.zeros((3, 8, 8, 4)), np.zeros((0, 8, 8, 4), np.uint8)])
def test_frames_of_the_wrong_shape_are_refused(tmp_path, bad):
    with pytest.raises(ExportError, match=r"\(N, H, W, 4\) uint8"):
        write_video(tmp_path / "a.gif", bad, fps=10)


def test_an_unknown_suffix_or_fps_is_refused(tmp_path):
    with pytest.raises(ExportError, match=r"\.gif or \.mp4"):
        write_video(tmp_path / "a.avi", frames(), fps=10)
    with pytest.raises(ExportError, match="fps"):
        write_video(tmp_path / "a.gif", frames(), fps=0)


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_an_unwritable_place_leaves_nothing_and_keeps_the_old_file(tmp_path, suffix):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ExportError):
        write_video(blocker / f"a{suffix}", frames(), fps=10)
    old = tmp_path / f"old{suffix}"
    old.write_bytes(b"old")
    with pytest.raises(ExportError):
        write_video(old, frames()[:, :, :, :3], fps=10)
    assert old.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir() if p.name.startswith(".tmp-")] == []
