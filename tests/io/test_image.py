"""Loading drawings: formats sniffed by content, EXIF orientation, bit depths, bad files, big photos."""
import io
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from creator_nb.errors import ImageError
from creator_nb.io.image import load_drawing, to_rgb8

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"


def _png_bytes(arr, mode=None):
    buf = io.BytesIO()
    (Image.fromarray(arr, mode) if mode else Image.fromarray(arr)).save(buf, format="PNG")
    return buf.getvalue()


@pytest.mark.parametrize("shape,dtype", [((300, 200), np.uint8), ((300, 200, 3), np.uint8),
                                         ((300, 200, 4), np.uint8), ((300, 200), np.uint16),
                                         ((300, 200, 3), np.float64)])
def test_arrays_become_600px_rgb(shape, dtype):
    rng = np.random.default_rng(1)
    top = 65535 if dtype == np.uint16 else 255 if dtype == np.uint8 else 1.0
    a = (rng.random(shape) * top).astype(dtype)
    if len(shape) == 3 and shape[2] == 4:
        a[..., 3] = 255
    d = load_drawing(a)
    assert d.rgb.dtype == np.uint8 and d.rgb.shape == (600, 400, 3)
    assert d.input_size == (200, 300) and d.scale == pytest.approx(2.0)


def test_sixteen_bit_png_keeps_its_levels():
    g = np.full((64, 80), 30000, np.uint16)
    g[:, 40:] = 60000
    d = load_drawing(_png_bytes(g))
    left, right = d.rgb[300, 100, 0], d.rgb[300, 650, 0]
    assert abs(int(left) - round(30000 / 65535 * 255)) <= 2
    assert abs(int(right) - round(60000 / 65535 * 255)) <= 2


def test_transparent_pixels_become_paper():
    a = np.zeros((40, 40, 4), np.uint8)
    a[..., 0] = 200
    a[:, 20:, 3] = 255
    rgb = to_rgb8(a)
    assert (rgb[:, :20] == 255).all() and (rgb[:, 20:, 0] == 200).all()


def test_jpeg_named_png_with_exif_rotation(tmp_path):
    # 300 wide x 200 high, left half red; EXIF 6 means "rotate 90 deg clockwise to view"
    a = np.full((200, 300, 3), 255, np.uint8)
    a[:, :150] = (220, 20, 20)
    im = Image.fromarray(a)
    exif = Image.Exif()
    exif[0x0112] = 6
    path = tmp_path / "photo.png"
    im.save(path, format="JPEG", exif=exif, quality=95)
    d = load_drawing(path)
    assert d.input_size == (200, 300)          # upright: 200 wide, 300 high
    assert d.rgb.shape[:2] == (600, 400)
    top, bottom = d.rgb[100, 200], d.rgb[500, 200]
    assert top[0] > 180 and top[1] < 80         # the red left half is now on top
    assert bottom.min() > 200


def test_upload_widget_value():
    content = memoryview(_png_bytes(np.full((50, 60), 128, np.uint8)))
    value = ({"name": "drawing.png", "type": "image/png", "size": len(content), "content": content},)
    d = load_drawing(value)
    assert d.source == "drawing.png" and d.rgb.shape == (600, 720, 3)


@pytest.mark.parametrize("payload", [b"", b"hello, not an image", b"\x89PNG\r\n\x1a\n" + b"\0" * 40])
def test_bad_bytes_raise_image_error(payload):
    with pytest.raises(ImageError) as e:
        load_drawing(payload)
    assert e.value.hint


def test_truncated_and_text_files(tmp_path):
    good = _png_bytes((np.random.default_rng(0).random((200, 200, 3)) * 255).astype(np.uint8))
    (tmp_path / "cut.png").write_bytes(good[: len(good) // 2])
    (tmp_path / "notes.jpg").write_text("not a photo")
    for name in ("cut.png", "notes.jpg", "missing.png"):
        with pytest.raises(ImageError):
            load_drawing(tmp_path / name)
    with pytest.raises(ImageError):
        load_drawing(tmp_path)
    with pytest.raises(ImageError):
        load_drawing(np.zeros((5, 5, 3), np.uint8))
    with pytest.raises(ImageError):
        load_drawing(np.zeros((50, 50, 7), np.uint8))
    with pytest.raises(ImageError):
        load_drawing(3.5)


def test_garlic_is_upright_and_600_high():
    p = DATA / "drawings" / "garlic.png"
    if not p.exists():
        pytest.skip("shared/data/drawings/garlic.png is not beside the checkout")
    d = load_drawing(p)
    assert d.input_size == (3024, 4032) and d.rgb.shape == (600, 450, 3)


def test_8000px_photo_stays_under_1gb(tmp_path):
    path = tmp_path / "big.jpg"
    code = textwrap.dedent(f"""
        import numpy as np
        from PIL import Image
        rng = np.random.default_rng(0)
        small = (rng.random((600, 800, 3)) * 255).astype(np.uint8)
        Image.fromarray(small).resize((8000, 6000)).save({str(path)!r}, quality=85)
        del small
        from creator_nb.io.image import load_drawing
        d = load_drawing({str(path)!r})
        assert d.rgb.shape[0] == 600 and d.input_size == (8000, 6000)
        # VmHWM, not ru_maxrss: on Linux a child's ru_maxrss starts at its parent's peak
        # (here the test runner's), while VmHWM is this process's own since exec
        hwm = [l for l in open("/proc/self/status") if l.startswith("VmHWM:")][0]
        print(int(hwm.split()[1]))
    """)
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=root, env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr
    peak_kb = int(out.stdout.split()[-1])
    assert peak_kb < 1024 * 1024, f"peak RSS {peak_kb / 1024:.0f} MB"
