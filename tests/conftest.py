"""Shared fixtures: tiny shapes, and the shared third-party data folder."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

# CI runs every property test on the same examples (a red CI then always means the code, never
# the draw); a developer's run explores new ones. HYPOTHESIS_PROFILE=ci reproduces CI's choice.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "default"))

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("CREATOR_NB_SHARED_DATA", REPO / ".." / "shared" / "data")).resolve()


@pytest.fixture
def shared_data() -> Path:
    """The folder of third-party test inputs beside the checkout (skips where absent)."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared test data not found at {SHARED_DATA} (it sits beside the checkout in CI)")
    return SHARED_DATA


def circle(cx=300.0, cy=220.0, r=100.0, n=120, ry=None):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + r * np.cos(t), cy + (ry or r) * np.sin(t)])


@pytest.fixture
def disc():
    return circle()
