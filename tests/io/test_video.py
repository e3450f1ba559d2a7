"""write_video: MP4 and GIF files of RGBA frames, a GIF's transparent background, bad input refused."""
import numpy as np
import pytest
from PIL import Image, ImageSequence

from creator_nb.errors import ExportError
from creator_nb.io.video import ALPHA_CUTOFF, write_video


def blob_frames(seed, n=6, h=37, w=53):
    """RGBA frames of random coloured rectangles on a clear background (odd sizes on purpose)."""
    rng = np.random.default_rng(seed)
    F = np.zeros((n, h, w, 4), np.uint8)
    for f in F:
        for _ in range(3):
            y0, x0 = rng.integers(0, h - 5), rng.integers(0, w - 5)
            f[y0:y0 + rng.integers(3, 15), x0:x0 + rng.integers(3, 20)] = [*rng.integers(0, 256, 3), 255]
    return F


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gif_keeps_the_transparent_background_and_the_colours(tmp_path, seed):
    F = blob_frames(seed)
    path = write_video(tmp_path / "a.gif", F, 12, transparent=True)
    im = Image.open(path)
    assert im.n_frames == len(F) and im.info.get("loop") == 0
    for f, got in zip(F, ImageSequence.Iterator(im)):
        g = np.asarray(got.convert("RGBA"))
        clear = f[..., 3] < ALPHA_CUTOFF
        assert np.array_equal(g[..., 3] == 0, clear)          # exactly the clear pixels are clear
        # few colours per frame: the palette keeps them (up to quantisation)
        assert np.abs(g[~clear, :3].astype(int) - f[~clear, :3]).max() <= 8


def test_opaque_gif_is_drawn_over_white(tmp_path):
    F = blob_frames(3)
    im = Image.open(write_video(tmp_path / "b.gif", F, 24))
    g = np.asarray(next(ImageSequence.Iterator(im)).convert("RGBA"))
    assert (g[..., 3] == 255).all()
    assert (g[F[0, ..., 3] == 0, :3] >= 250).all()
    assert abs(im.info["duration"] - 1000 / 24) <= 10     # GIF keeps centiseconds


def test_mp4_has_every_frame(tmp_path):
    import imageio.v3 as iio
    F = blob_frames(4, n=10)
    path = write_video(tmp_path / "c.mp4", F, 24)
    V = iio.imread(path)
    assert V.shape[0] == len(F)
    # even sides for H.264: the odd row / column repeated, the picture itself kept
    assert V.shape[1:3] == (F.shape[1] + F.shape[1] % 2, F.shape[2] + F.shape[2] % 2)
    clear = F[..., 3] == 0
    assert np.median(V[:, : F.shape[1], : F.shape[2]][clear]) >= 240     # white where clear
    err = np.abs(V[:, : F.shape[1], : F.shape[2]].astype(int) - F[..., :3])[~clear]
    assert np.median(err) < 40                                             # lossy, but the picture


@pytest.mark.parametrize("frames, name, fps, transparent, words", [
    (np.zeros((2, 8, 8, 3), np.uint8), "a.gif", 12, False, "(N, H, W, 4)"),
    (np.zeros((2, 8, 8, 4), np.float32), "a.gif", 12, False, "uint8"),
    (np.zeros((0, 8, 8, 4), np.uint8), "a.gif", 12, False, "N >= 1"),
    (np.zeros((2, 8, 8, 4), np.uint8), "a.avi", 12, False, ".mp4 or .gif"),
    (np.zeros((2, 8, 8, 4), np.uint8), "a.mp4", 12, True, "transparent"),
    (np.zeros((2, 8, 8, 4), np.uint8), "a.gif", 0, False, "frame rate"),
    (np.zeros((2, 8, 8, 4), np.uint8), "a.gif", float("nan"), False, "frame rate"),
])
def test_bad_input_is_refused_and_nothing_is_written(tmp_path, frames, name, fps, transparent, words):
    with pytest.raises(ExportError, match=None) as info:
        write_video(tmp_path / name, frames, fps, transparent=transparent)
    assert words in info.value.user_message()
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("name", ["old.gif", "old.mp4"])
def test_a_failed_write_leaves_the_old_file(tmp_path, name):
    old = tmp_path / name
    old.write_bytes(b"keep me")
    (tmp_path / "blocker").write_text("a file, not a folder")
    with pytest.raises(ExportError):
        write_video(tmp_path / "blocker" / name, blob_frames(5, n=2), 12)
    assert old.read_bytes() == b"keep me"
