"""Benchmark (prints figures, asserts nothing): the kernel's cost of hover highlighting.

In edit mode the viewport's :class:`~creator_nb.widgets.view.pointer.PointerWatch` receives at
most one pointer move per ``HOVER_WAIT_MS`` (ipyevents' throttle) and casts its ray against
the handles in the kernel. Printed:

1. the time of one hover move (``PointerWatch.hover_at``: ray from the camera, hits of the
   markers and the gizmo's arrows and squares, the highlight) for the ANIMA panel with
   ``k`` handles, and the share of one core it takes at the throttle's maximum rate;
2. the ray hits of ``k`` spheres (:func:`creator_nb.algorithms.pick.ray_hits.ray_sphere_hits`)
   against Intel Embree (``trimesh.ray.ray_pyembree``, needs ``embreex``) on the same
   spheres tessellated as three.js draws them (triangles, as the browser's picker tests
   them): time and agreement of the hit distances (they differ by the tessellation's
   sagitta only; a ray grazing a silhouette may hit one and miss the other).

Times are medians of ``--repeats`` wall-clock runs.

Run::

    python benchmarks/bench_hover.py
    python benchmarks/bench_hover.py --handles 6 50 --repeats 200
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

from creator_nb.algorithms.pick.ray_hits import ray_sphere_hits
from creator_nb.pipelines.anima.examples import label_person, person_model
from creator_nb.model.scene import Scene
from creator_nb.pipelines.anima.selection import ScreenView
from creator_nb.widgets.anima import MARKER_RADIUS, AnimaPanel
from creator_nb.widgets.view.pointer import HOVER_WAIT_MS, PointerWatch
from creator_nb.widgets.view.viewport import Viewport


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def hover_cost(repeats: int) -> None:
    panel = AnimaPanel(Viewport(Scene()))
    m = person_model(target_vertices=1500)
    label_person(m)
    panel.scene.set_models([m])
    vp = panel.viewport
    vp.mode.value = "edit"
    watch = PointerWatch.of(vp)
    view = ScreenView.of_viewport(vp)
    labels = list(panel.drag.handles)
    # pointer positions: over each marker, over the gizmo's arrows, and empty corners
    X = np.array([panel._marker_world(lab) for lab in labels])
    pts = list(view.project(X)[0]) + [(5.0, 5.0), (vp.renderer.width - 5.0, 9.0)]
    s = panel.gizmo.scale_for_view()
    g0 = np.asarray(panel.gizmo.origin)
    pts += list(view.project(g0 + s * np.array([[0.6, 0, 0], [0, 0.6, 0], [0.46, 0.46, 0]]))[0])
    i = [0]

    def one():
        x, y = pts[i[0] % len(pts)]
        i[0] += 1
        watch.hover_at(float(x), float(y))

    t = median_time(one, repeats)
    rate = 1000.0 / HOVER_WAIT_MS
    print(f"hover move, ANIMA panel with {len(labels)} handles + gizmo: {t * 1e3:.3f} ms "
          f"(median of {repeats}); at the throttle's most, {rate:.1f} moves/s = {100 * t * rate:.2f}% of a core")


def sphere_hits(k: int, repeats: int) -> None:
    import trimesh
    rng = np.random.default_rng(k)
    C = rng.uniform(-1, 1, (k, 3))
    r = np.full(k, MARKER_RADIUS * 4)
    eye = np.array([0.0, 0.0, 4.0])
    aim = C[rng.integers(k)] + rng.normal(scale=0.05, size=3)
    d = (aim - eye) / np.linalg.norm(aim - eye)
    ours = median_time(lambda: ray_sphere_hits(eye, d, C, r), repeats)
    t_ours = ray_sphere_hits(eye, d, C, r)
    # three.js SphereGeometry(radius, 12, 8) as the markers are drawn
    spheres = [trimesh.creation.uv_sphere(radius=float(r[j]), count=[8, 12]) for j in range(k)]
    for j, sph in enumerate(spheres):
        sph.apply_translation(C[j])
    mesh = trimesh.util.concatenate(spheres)
    owner = np.repeat(np.arange(k), [len(s.faces) for s in spheres])
    from trimesh.ray.ray_pyembree import RayMeshIntersector
    caster = RayMeshIntersector(mesh)

    def theirs():
        return caster.intersects_location([eye], [d], multiple_hits=True)

    ref = median_time(theirs, max(3, repeats // 10))
    loc, _, tri = theirs()
    t_ref = np.full(k, np.inf)
    if not len(loc):
        print(f"{k:5d} spheres: Embree found no hit")
    for p, f in zip(loc, tri):
        t_ref[owner[f]] = min(t_ref[owner[f]], float((p - eye) @ d))
    both = np.isfinite(t_ours) & np.isfinite(t_ref)
    agree = int((np.isfinite(t_ours) == np.isfinite(t_ref)).sum())
    gap = float(np.abs(t_ours[both] - t_ref[both]).max()) if both.any() else 0.0
    print(f"{k:5d} spheres: ray_sphere_hits {ours * 1e6:8.1f} us, Embree on their "
          f"tessellation {ref * 1e6:9.1f} us; hit/miss agree on {agree}/{k}, "
          f"largest distance gap {gap:.4f} (radius {r[0]:.3f})")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--handles", type=int, nargs="+", default=[6, 50, 500])
    ap.add_argument("--repeats", type=int, default=100)
    args = ap.parse_args(argv)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f}; python {platform.python_version()}")
    hover_cost(args.repeats)
    for k in args.handles:
        sphere_hits(k, args.repeats)


if __name__ == "__main__":
    main()
