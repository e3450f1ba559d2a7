"""Photos for the batch tests: procedural drawings (creator_nb.testsets), a blank page, a broken file."""
from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from creator_nb.testsets.paper_photos import photo

#: Cheap drawings (a stick figure models and rigs in about a second).
DRAWINGS = (("pencil-stick-figure", 0), ("pencil-stick-figure", 1))


def blank_page(size=(600, 800)) -> bytes:
    """A JPEG of plain paper with a little noise: a drawing of nothing."""
    rng = np.random.default_rng(0)
    rgb = np.clip(235 + rng.normal(0, 2, (*size, 3)), 0, 255).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="JPEG", quality=90)
    return buf.getvalue()


@pytest.fixture(scope="session")
def drawing_bytes():
    """{name: JPEG bytes} of the cheap drawings."""
    return {f"{k}-{s}": photo(k, s).jpeg for k, s in DRAWINGS}


@pytest.fixture
def drawings(tmp_path, drawing_bytes):
    """A folder with the cheap drawings as .jpg files."""
    d = tmp_path / "drawings"
    d.mkdir()
    for name, data in drawing_bytes.items():
        (d / f"{name}.jpg").write_bytes(data)
    return d
