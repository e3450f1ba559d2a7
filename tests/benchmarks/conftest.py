"""Smoke tests of benchmarks/: each test module names its script in ``BENCH_NAME``; the ``bench``
fixture loads it once per module (the scripts are not a package)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def load_bench(name: str):
    """The benchmark script ``benchmarks/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def bench(request):
    """The module's benchmark script (its ``BENCH_NAME``)."""
    return load_bench(request.module.BENCH_NAME)
