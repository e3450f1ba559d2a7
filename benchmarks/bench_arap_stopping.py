"""Benchmark (prints figures, asserts nothing): does ARAP's default tolerance land within 1e-3 of E* on other meshes?

The stopping rule of :func:`creator_nb.algorithms.deform.arap.solve` (``TOL``, ``RATE_FLOOR``) was
set on an Armadillo drag. This runs drags on meshes and motions it was not set on:
procedural ones (a subdivided box bent by its ends, a cylinder bent over, an icosphere
pulled out at one pole, a torus twisted, the project's example person raising a hand,
each at two sizes) and the shared Spot and Armadillo where present. Each drag has
``--frames`` frames, solved as the app's :class:`creator_nb.model.handles.HandleDeformer` does
(secant-predicted starts, default tolerance). Each frame's E* comes from a long solve
that starts at the result. Printed per mesh: where the default solve stopped, as
``(E - E*) / |E*|`` (median and worst over the frames), how many frames ended within
1e-3, the median iterations, and the same for a cold solve of the last frame (no warm start).

Run::

    python benchmarks/bench_arap_stopping.py
    python benchmarks/bench_arap_stopping.py --frames 6 --star-iter 300
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from creator_nb.algorithms.deform import arap  # noqa: E402

SHARED = Path(os.environ.get("CREATOR_NB_SHARED_DATA") or REPO / ".." / "shared" / "data")


def _rot(axis, angle):
    from scipy.spatial.transform import Rotation
    return Rotation.from_rotvec(np.asarray(axis, float) / np.linalg.norm(axis) * angle).as_matrix()


def cases(sizes=(1, 2)):
    """(name, V, F, b, motion) with ``motion(s)`` the handle positions at drag fraction ``s`` in (0, 1]."""
    import trimesh
    from creator_nb.pipelines.anima.examples import label_person, person_model
    for level in sizes:
        box = trimesh.creation.box(extents=(2.0, 0.4, 0.4))
        for _ in range(2 + level):
            box = box.subdivide()
        V, F = np.asarray(box.vertices, float), np.asarray(box.faces, np.int64)
        left, right = np.flatnonzero(V[:, 0] < -0.95), np.flatnonzero(V[:, 0] > 0.95)
        b = np.concatenate([left, right])
        yield (f"box bent ({len(V)} v)", V, F, b,
               lambda s, V=V, n=len(left), b=b: np.concatenate([V[b[:n]], (V[b[n:]] - [1, 0, 0]) @ _rot([0, 0, 1], 1.2 * s).T
                                                           + [1 - 0.6 * s, 0.6 * s, 0]]))
        cyl = trimesh.creation.cylinder(radius=0.3, height=3.0, sections=16 * level).subdivide_to_size(0.3 / level)
        V, F = np.asarray(cyl.vertices, float), np.asarray(cyl.faces, np.int64)
        z = V[:, 2]
        lo, hi = np.flatnonzero(z < z.min() + 0.05), np.flatnonzero(z > z.max() - 0.05)
        b = np.concatenate([lo, hi])
        yield (f"cylinder bent over ({len(V)} v)", V, F, b,
               lambda s, V=V, lo=lo, hi=hi: np.concatenate([V[lo], (V[hi] - [0, 0, 1.5]) @ _rot([1, 0, 0], 1.2 * s).T
                                                          + [0, -1.2 * s, 1.5 - 0.9 * s]]))
        sph = trimesh.creation.icosphere(subdivisions=2 + level)
        V, F = np.asarray(sph.vertices, float), np.asarray(sph.faces, np.int64)
        south, north = np.flatnonzero(V[:, 1] < -0.9), np.flatnonzero(V[:, 1] > 0.95)
        b = np.concatenate([south, north])
        yield (f"sphere pulled ({len(V)} v)", V, F, b,
               lambda s, V=V, south=south, north=north: np.concatenate([V[south], V[north] + [0.3 * s, 0.8 * s, 0]]))
        tor = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3, major_sections=24 * level,
                                     minor_sections=8 * level)
        V, F = np.asarray(tor.vertices, float), np.asarray(tor.faces, np.int64)
        a, c = np.flatnonzero(V[:, 0] < -1.1), np.flatnonzero(V[:, 0] > 1.1)
        b = np.concatenate([a, c])
        yield (f"torus twisted ({len(V)} v)", V, F, b,
               lambda s, V=V, a=a, c=c: np.concatenate([V[a], (V[c] - [1.0, 0, 0]) @ _rot([1, 0, 0], 1.5 * s).T + [1.0, 0, 0]]))
        person = person_model(1500 * level)
        h = label_person(person)
        hand, feet = h.vertices("left hand"), np.concatenate([h.vertices("left foot"), h.vertices("right foot")])
        V, F = np.asarray(person.V, float), np.asarray(person.F, np.int64)
        b = np.concatenate([feet, hand])
        H = float(np.ptp(V[:, 1]))
        yield (f"person raises a hand ({len(V)} v)", V, F, b,
               lambda s, V=V, feet=feet, hand=hand, H=H: np.concatenate([V[feet], V[hand] + [0.1 * H * s, 0.45 * H * s,
                                                                                           0.15 * H * s]]))
    for name in ("spot.obj", "armadillo.obj"):
        path = SHARED / "meshes" / name
        if not path.exists():
            continue
        from creator_nb.io.meshes import load_mesh
        m = load_mesh(path)
        V, F = m.V, m.F
        y = V[:, 1]
        H = float(np.ptp(y))
        base = np.flatnonzero(y < y.min() + 0.05 * H)
        top = np.flatnonzero(y > y.max() - 0.06 * H)
        b = np.concatenate([base, top])
        yield (f"{name[:-4]} top pushed aside ({len(V)} v)", V, F, b,
               lambda s, V=V, base=base, top=top, H=H: np.concatenate([V[base], V[top] + [0.25 * H * s, -0.1 * H * s, 0]]))


def run_case(V, F, b, motion, frames: int, star_iter: int) -> dict:
    data = arap.precompute(V, F, b)
    history = [(V[b].copy(), V)]
    gaps, iters = [], []
    R = None
    for f in range(frames):
        bc = motion((f + 1) / frames)
        start = (arap.extrapolate(history[0][1], history[1][1], history[0][0], history[1][0], bc)
                 if len(history) == 2 else history[-1][1])
        U, info = arap.solve(data, bc, initial=start, return_info=True, initial_rotations=R, max_iter=500)
        _, ref = arap.solve(data, bc, initial=U, tol=-1.0, max_iter=star_iter, return_info=True,
                            initial_rotations=info.rotations)
        E_star = min(ref.energies[-1], info.energies[-1])
        gaps.append((info.energies[-1] - E_star) / max(abs(E_star), 1e-300))
        iters.append(info.iterations)
        history, R = (history + [(bc, U)])[-2:], info.rotations
    _, cold = arap.solve(data, bc, return_info=True, max_iter=2000)
    _, ref = arap.solve(data, bc, initial=U, tol=-1.0, max_iter=star_iter, return_info=True)
    E_star = min(ref.energies[-1], cold.energies[-1], E_star)
    return {"gaps": np.array(gaps), "iters": np.array(iters),
            "cold_gap": (cold.energies[-1] - E_star) / max(abs(E_star), 1e-300), "cold_iters": cold.iterations}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--star-iter", type=int, default=400, help="iterations of the long solve giving E*")
    args = ap.parse_args(argv)
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} cores, load "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}; TOL {arap.TOL}, RATE_FLOOR {arap.RATE_FLOOR}")
    print(f"{'mesh and drag':40s} {'median gap':>11s} {'worst gap':>10s} {'<=1e-3':>7s} {'its':>4s} | "
          f"{'cold gap':>9s} {'its':>4s}")
    allg = []
    for name, V, F, b, motion in cases():
        r = run_case(V, F, b, motion, args.frames, args.star_iter)
        allg.extend(r["gaps"].tolist())
        print(f"{name:40s} {np.median(r['gaps']):11.2e} {np.max(r['gaps']):10.2e} "
              f"{int(np.sum(r['gaps'] <= 1e-3)):3d}/{len(r['gaps']):<3d} {np.median(r['iters']):4.0f} | "
              f"{r['cold_gap']:9.2e} {r['cold_iters']:4d}", flush=True)
    g = np.array(allg)
    print(f"all frames: {int(np.sum(g <= 1e-3))}/{len(g)} within 1e-3 of E*, median {np.median(g):.2e}, "
          f"worst {np.max(g):.2e}")


if __name__ == "__main__":
    main()
