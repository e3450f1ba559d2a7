"""Benchmark (prints figures, asserts nothing): the AR view following the scene's time.

Scrubbing the timeline (kernel side) for a rigged figure placed in a photo: with the AR
view open, each new time skins the placed model (numpy LBS, as three.js skins) and sends its
positions and normals; without it, the timeline only poses the model. The reference in the
same run is the timeline alone, and one LBS of the same mesh with
:func:`creator_nb.algorithms.rig.skinning.lbs`. Run::

    python benchmarks/bench_ar_pose.py
"""
from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from creator_nb.algorithms.camera import pinhole as cam  # noqa: E402
from creator_nb.algorithms.camera.plane import PlaneFit  # noqa: E402
from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs  # noqa: E402
from creator_nb.io.rgbd import ARPhoto  # noqa: E402
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure  # noqa: E402
from creator_nb.model.placement import ARPlane, ARScene  # noqa: E402
from creator_nb.model.scene import Scene  # noqa: E402
from creator_nb.widgets.ar import ARView  # noqa: E402
from creator_nb.widgets.timeline import Timeline  # noqa: E402

#: stick_figure detail for ~1k, ~10k and ~50k vertices
DETAILS = {1_000: 8, 10_000: 24, 50_000: 54}


def _photo_scene():
    W, H = 320, 240
    K = cam.intrinsic_matrix(300.0, 300.0, (W - 1) / 2, (H - 1) / 2)
    T = cam.look_at_pose([0, 1.5, 0], [0, 1.5 - np.tan(np.radians(15)), -1.0])
    corners = np.array([[-2, 0, -5], [2, 0, -5], [2, 0, -1], [-2, 0, -1]], float)
    cc = (np.column_stack([corners, np.ones(4)]) @ np.linalg.inv(T).T)[:, :3]
    fit = PlaneFit(normal=T[:3, :3].T @ [0, 1, 0], offset=1.5, point=cc.mean(axis=0), corners=cc, area=16,
                   source="clicks")
    s = Scene()
    s.ar = ARScene(plane=ARPlane.from_fit(ARPhoto(rgb=np.full((H, W, 3), 100, np.uint8), K=K), fit))
    return s


def _scrub_ms(detail, with_ar, frames):
    s = _photo_scene()
    fig = stick_figure(height=1.0, detail=detail)
    s.set_models([fig])
    s.ar.add(0, fig.V, position=(0.0, 0.0, -3.0))
    s.clips = [builtin_motion("run", model=fig)]
    if with_ar:
        ARView(s, width=320)
    t = Timeline(s)
    ts = []
    for k in range(frames):
        t0 = time.perf_counter()
        t.handle({"type": "scrub", "value": (k + 1) / 24})
        ts.append(time.perf_counter() - t0)
    return 1000 * statistics.median(ts), fig


def bench(frames=20, details=None):
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}; python {platform.python_version()}")
    print(f"{'vertices':>9} | {'scrub, timeline':>15} {'with AR view':>13} | {'one LBS':>8}")
    for n, detail in (details or DETAILS).items():
        alone, fig = _scrub_ms(detail, False, frames)
        with_ar, _ = _scrub_ms(detail, True, frames)
        pose = fig.pose
        R, tr = forward_kinematics(fig.skeleton.J, fig.skeleton.P, pose.rotations, pose.root_translation)
        ts = []
        for _ in range(frames):
            t0 = time.perf_counter()
            lbs(fig.V, fig.W, R, tr)
            ts.append(time.perf_counter() - t0)
        print(f"{fig.n_vertices:>9} | {alone:>12.1f} ms {with_ar:>10.1f} ms | {1000 * statistics.median(ts):>5.1f} ms")


if __name__ == "__main__":
    bench()
