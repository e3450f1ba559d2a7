"""Benchmark (prints figures, asserts nothing): lasso selection against references.

For the example person (:func:`creator_nb.pipelines.anima.examples.person_model`) at ~2k, ~10k and
~40k vertices, seen at the app's viewport size (450 x 450) from the viewport's camera
turned by (15, -30) degrees, a star-shaped lasso over the middle of the view:

1. :func:`creator_nb.pipelines.anima.selection.lasso_select` time, *visible only* (projection,
   inside test, the z-buffer of :func:`creator_nb.pictures.render.visible_faces` and the depth
   test) and *through* (projection and inside test only);
2. the inside test (:func:`creator_nb.algorithms.pick.lasso.in_lasso`, non-zero winding)
   against matplotlib's ``Path.contains_points`` on the same simple polygon: time and
   agreement (the rules agree on a polygon that does not cross itself);
3. the visibility against Intel Embree (``trimesh.ray.ray_pyembree``, needs ``embreex``):
   one ray from the camera to every enclosed vertex, hidden when it hits a triangle
   more than a pixel footprint before the vertex. Printed: time and the share of enclosed
   vertices on which both agree (they differ only within a pixel of a silhouette).

Times are medians of ``--repeats`` wall-clock runs; on a shared machine single runs vary
by up to 2x.

Run::

    python benchmarks/bench_lasso.py
    python benchmarks/bench_lasso.py --sizes 10000 --repeats 5
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from creator_nb.algorithms.pick.lasso import in_lasso
from creator_nb.pipelines.anima.examples import person_model
from creator_nb.pipelines.anima.selection import ScreenView, lasso_select
from creator_nb.pictures.view_setup import DEFAULT_CAMERA

SIZE = 450


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def star_lasso(view, V, n=120, seed=0):
    """A star-shaped outline around the middle of the model's screen extent."""
    xy, _ = view.project(V)
    c = (xy.min(0) + xy.max(0)) / 2
    r = 0.35 * (xy.max(0) - xy.min(0)).min()
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    wobble = 1 + 0.25 * np.sin(5 * t + np.random.default_rng(seed).uniform(0, 2 * np.pi))
    return c + np.c_[np.cos(t), np.sin(t)] * (r * wobble)[:, None]


def embree_visible(V, F, view, which):
    """Reference visibility: a ray from the eye to each vertex, hidden when a hit comes first."""
    import trimesh
    from trimesh.ray.ray_pyembree import RayMeshIntersector
    mesh = trimesh.Trimesh(V, F, process=False)
    eye = np.asarray(view.camera.position, float)
    d = V[which] - eye
    dist = np.linalg.norm(d, axis=1)
    rays = RayMeshIntersector(mesh)
    first = np.full(len(which), np.inf)
    locs, ray_ids, _ = rays.intersects_location(np.repeat(eye[None], len(which), 0), d / dist[:, None],
                                                multiple_hits=False)
    np.minimum.at(first, ray_ids, np.linalg.norm(locs - eye, axis=1))
    footprint = 2 * np.tan(np.radians(view.camera.fov) / 2) / view.height
    return first >= dist * (1 - 1.5 * footprint)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 10000, 40000])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cpus, python {platform.python_version()}, numpy {np.__version__}")
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    try:
        import embreex  # noqa: F401
        have_embree = True
    except ImportError:
        have_embree = False
        print("embreex is not installed: no Embree reference (pip install embreex)")
    from matplotlib.path import Path as MplPath
    cam = DEFAULT_CAMERA.orbit(15, -30)
    view = ScreenView(camera=cam, width=SIZE, height=SIZE)
    print(f"\nlasso over the person, {SIZE} x {SIZE}, camera turned (15, -30); medians of {args.repeats} runs")
    print(f"{'vertices':>8} {'inside':>6} | {'visible':>8} {'through':>8} | {'in_lasso':>8} {'mpl':>8} {'agree':>6} | "
          f"{'embree':>8} {'agree':>6} {'seen':>5}")
    print("-" * 92)
    for n in args.sizes:
        model = person_model(target_vertices=n)
        V, F = np.asarray(model.V, float), np.asarray(model.F)
        P = star_lasso(view, V)
        tv = median_time(lambda V=V, F=F, P=P: lasso_select(V, F, view, P), args.repeats)
        tt = median_time(lambda V=V, F=F, P=P: lasso_select(V, F, view, P, through=True), args.repeats)
        xy, _ = view.project(V)
        ti = median_time(lambda xy=xy, P=P: in_lasso(xy, P), args.repeats)
        path = MplPath(np.r_[P, P[:1]], closed=True)
        tm = median_time(lambda path=path, xy=xy: path.contains_points(xy), args.repeats)
        agree_in = float(np.mean(in_lasso(xy, P) == path.contains_points(xy)))
        enclosed = lasso_select(V, F, view, P, through=True)
        seen = lasso_select(V, F, view, P)
        ref_cols = ""
        if have_embree:
            te = median_time(lambda V=V, F=F, e=enclosed: embree_visible(V, F, view, e), args.repeats)
            ours = np.isin(enclosed, seen)
            ref = embree_visible(V, F, view, enclosed)
            ref_cols = f"{te * 1e3:7.1f}ms {np.mean(ours == ref):6.2%} {ref.mean():5.0%}"
        print(f"{len(V):8d} {len(enclosed):6d} | {tv * 1e3:6.1f}ms {tt * 1e3:6.1f}ms | {ti * 1e3:6.2f}ms "
              f"{tm * 1e3:6.2f}ms {agree_in:6.1%} | {ref_cols}")
    print(f"\nload average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
