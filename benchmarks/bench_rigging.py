"""Rigging benchmark: bone heat against libigl's bounded biharmonic weights, and skinning per frame.

Prints, for each mesh (spot, the libigl arm, the armadillo and a procedural
50k-vertex tube):

* bone-heat time (creator_nb) with Baran and Popovic's visibility test and
  without it, side by side, against ``igl.bbw`` on the same mesh and bones
  (tetgen mesh with bone samples, rows normalised) in the same run: the
  speed-ups and the argmax agreement of the weightings; the solver and the ray
  caster used; and the previous pipeline (SciPy SuperLU with its default
  COLAMD ordering, libigl's embree ``bone_visible`` bone by bone) with the
  largest difference of its weights from the current ones;
* agreement with the weights libigl ships (``arm-weights.dmat``,
  ``armadillo-weights.dmat``);
* LBS and DQS time per frame (numpy) and igl's ``lbs_matrix`` product as a reference.

bbw runs in a child process with a time limit; past it the row says
"skipped: > N s". One run, no repetition of the slow steps (the fast ones take
the best of several). Reproduce: ``python benchmarks/bench_rigging.py``
(``--quick``: spot and arm only, 50k model without bbw).
"""
from __future__ import annotations

import os

# One BLAS thread: on a shared 2-core machine a second OpenBLAS thread waits for a core at
# every small matrix product, which made LBS/DQS 10-50x slower than their arithmetic.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import multiprocessing as mp  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from creator_nb.algorithms.rig import bone_heat as bh  # noqa: E402
from creator_nb.algorithms.rig import heat_solver, visibility  # noqa: E402
from creator_nb.algorithms.rig.skinning import dqs, forward_kinematics, lbs  # noqa: E402
from creator_nb.algorithms.rig.sqem import sphere_mesh  # noqa: E402


def shared_data():
    for p in (os.environ.get("CREATOR_NB_SHARED_DATA"), REPO / ".." / "shared" / "data",
              REPO / ".." / ".." / "shared" / "data"):
        if p and Path(p).is_dir():
            return Path(p).resolve()
    return None


def machine():
    from importlib.metadata import version

    import scipy

    load = os.getloadavg()
    return (f"{platform.node()} | {platform.processor() or platform.machine()} | {os.cpu_count()} cores | "
            f"load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} | python {platform.python_version()} | "
            f"numpy {np.__version__} scipy {scipy.__version__} libigl {version('libigl')} | "
            f"solver {heat_solver.BACKEND_NAMES[heat_solver.solver_backend()]} | "
            f"visibility rays {visibility.BACKEND_NAMES[visibility.visibility_backend()]} | "
            f"BLAS threads {os.environ.get('OPENBLAS_NUM_THREADS')}")


def best_time(f, repeat=9):
    """Best of ``repeat`` runs: on a shared, loaded machine the minimum is the least disturbed figure."""
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return float(np.min(ts))


# ------------------------------------------------------------------ bbw reference


def bbw_weights(V, F, J=None, P=None, handles=None, samples=10):
    """libigl's bounded biharmonic weights per joint (bones) or per handle vertex (points)."""
    import igl
    import igl.copyleft.tetgen as tetgen

    if handles is None:
        A, B, owner = bh.bone_segments(J, P)
        t = np.linspace(0, 1, samples + 2)[1:-1]  # the ends are J itself (A + 1 (B - A) is not B to the bit)
        S = np.unique(np.vstack([(A[:, None] + t[None, :, None] * (B - A)[:, None]).reshape(-1, 3), J]), axis=0)
        S = S[np.abs(igl.fast_winding_number(V, F, S)) > 0.5]  # tetgen meshes the inside only
        TV, TT = tetgen.tetrahedralize(np.vstack([V, S]), F, flags="pq2YQ")[:2]
        BE = np.column_stack([P[P >= 0], np.flatnonzero(P >= 0)])
        b, bc = igl.boundary_conditions(TV, TT, J, np.zeros(0, np.int64), BE)
    else:
        TV, TT = tetgen.tetrahedralize(V, F, flags="pq2YQ")[:2]
        b = np.asarray(handles, dtype=np.int64)
        bc = np.eye(len(b))
        owner = np.arange(len(b))
    Wt = np.clip(igl.bbw(TV, TT, b, bc, partition_unity=True, max_iter=8)[: len(V)], 0, None)
    k = len(J) if handles is None else len(handles)
    W = np.zeros((len(V), k))
    np.add.at(W.T, owner, Wt.T)
    s = W.sum(axis=1, keepdims=True)
    s[s == 0] = 1
    return W / s, len(TV)


def _bbw_child(queue, args, kwargs):
    t = time.perf_counter()
    try:
        W, ntet = bbw_weights(*args, **kwargs)
        queue.put(("ok", time.perf_counter() - t, W, ntet))
    except Exception as exc:  # reported in the table
        queue.put(("error", time.perf_counter() - t, repr(exc), 0))


def bbw_with_limit(limit, *args, **kwargs):
    """(seconds or None, W or None, note)."""
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    proc = ctx.Process(target=_bbw_child, args=(q, args, kwargs))
    proc.start()
    try:
        status, secs, W, ntet = q.get(timeout=limit)
    except Exception:
        proc.terminate()
        proc.join()
        return None, None, f"skipped: > {limit:.0f} s"
    proc.join()
    if status != "ok":
        return None, None, f"failed: {W[:60]}"
    return secs, W, f"{ntet} tet vertices"


# ------------------------------------------------------------------ meshes and skeletons


def mst_skeleton(V, F, n_spheres):
    """Auto-rig: the sphere mesh's centres linked by a minimum spanning tree (root: the largest sphere)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree

    sm = sphere_mesh(V, F, n_spheres)
    c = sm.centers
    e = sm.edges
    w = np.linalg.norm(c[e[:, 0]] - c[e[:, 1]], axis=1) + 1e-12
    T = minimum_spanning_tree(sp.coo_matrix((w, tuple(e.T)), shape=(len(c), len(c))))
    root = int(np.argmax(sm.radii))
    _, pred = breadth_first_order(T, root, directed=False)
    P = np.where(pred < 0, -1, pred).astype(np.int64)
    P[root] = -1
    return c, P


def tube_50k(n_target=50_000, joints=18):
    """A bent tube with rounded ends and ~n_target vertices, with a chain of joints on its axis."""
    rings, per = 500, n_target // 500
    t = np.linspace(0, 1, rings)
    axis = np.column_stack([np.sin(2 * np.pi * t) * 0.6, t * 4 - 2, 0.3 * np.cos(3 * np.pi * t)])
    tang = np.gradient(axis, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    ref = np.array([0, 0, 1.0])
    nrm = np.cross(tang, ref)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    bin_ = np.cross(tang, nrm)
    r = 0.25 * np.sqrt(np.clip(1 - (2 * t - 1) ** 8, 0.02, 1))  # tapering to the ends
    a = np.linspace(0, 2 * np.pi, per, endpoint=False)
    V = (axis[:, None] + r[:, None, None] * (np.cos(a)[None, :, None] * nrm[:, None]
                                             + np.sin(a)[None, :, None] * bin_[:, None])).reshape(-1, 3)
    V = np.vstack([V, axis[0] - 0.01 * tang[0], axis[-1] + 0.01 * tang[-1]])
    i = np.arange(rings - 1)[:, None] * per
    j = np.arange(per)[None, :]
    a0, a1 = i + j, i + (j + 1) % per
    b0, b1 = a0 + per, a1 + per
    F = np.vstack([np.stack([a0, b0, a1], -1).reshape(-1, 3), np.stack([a1, b0, b1], -1).reshape(-1, 3)])
    s, e = len(V) - 2, len(V) - 1
    cap0 = np.column_stack([np.full(per, s), (j[0] + 1) % per, j[0]])
    last = (rings - 1) * per
    cap1 = np.column_stack([np.full(per, e), last + j[0], last + (j[0] + 1) % per])
    F = np.vstack([F, cap0, cap1])[:, ::-1].astype(np.int64)  # counter-clockwise seen from outside
    idx = np.linspace(5, rings - 6, joints).astype(int)
    return V, F, axis[idx], np.arange(joints) - 1


def random_pose(k, seed=0, degrees=35):
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(np.random.default_rng(seed).normal(size=(k, 3))
                                * np.deg2rad(degrees) / np.sqrt(3)).as_quat()


# ------------------------------------------------------------------ rows


def agreement(Wa, Wb):
    return float((Wa.argmax(axis=1) == Wb.argmax(axis=1)).mean())


@contextlib.contextmanager
def previous_pipeline():
    """bone_heat as it was: SciPy's SuperLU (COLAMD, pivoting) and libigl's ``bone_visible`` bone by bone."""
    import igl.embree
    import scipy.sparse.linalg as spla

    def solve(A, B):
        return spla.splu(A.tocsc()).solve(B)

    def vis(V, F, A, B, **_):
        return np.column_stack([np.asarray(igl.embree.bone_visible(V, F, A[s], B[s]), bool).ravel()
                                for s in range(len(A))])

    saved = bh.solve_spd, bh.bone_visibility
    bh.solve_spd, bh.bone_visibility = solve, vis
    try:
        yield
    finally:
        bh.solve_spd, bh.bone_visibility = saved


def heat_row(name, V, F, J, P, limit, run_bbw=True, W_ref=None, ref_name="", previous=True):
    W = bh.bone_heat(V, F, J, P)   # the default: Baran and Popovic's visibility test
    t_heat = best_time(lambda: bh.bone_heat(V, F, J, P), repeat=3)
    W0 = bh.bone_heat(V, F, J, P, visibility=False)
    t_heat0 = best_time(lambda: bh.bone_heat(V, F, J, P, visibility=False), repeat=3)
    t_prev = dW = None
    if previous:
        with previous_pipeline():
            Wp = bh.bone_heat(V, F, J, P)
            t_prev = best_time(lambda: bh.bone_heat(V, F, J, P), repeat=3 if len(V) < 20_000 else 1)
        dW = float(np.abs(Wp - W).max())
    if run_bbw:
        t_bbw, Wb, note = bbw_with_limit(limit, V, F, J, P)
    else:
        t_bbw, Wb, note = None, None, "bbw skipped (--quick)"
    row = {"mesh": name, "n": len(V), "k": len(J), "heat_s": t_heat, "heat0_s": t_heat0, "bbw_s": t_bbw,
           "prev_s": t_prev, "dW": dW, "note": note,
           "speedup": (t_bbw / t_heat) if t_bbw else None, "speedup0": (t_bbw / t_heat0) if t_bbw else None,
           "agree_bbw": agreement(W, Wb) if Wb is not None else None,
           "agree_bbw0": agreement(W0, Wb) if Wb is not None else None,
           "agree_ref": agreement(W, W_ref) if W_ref is not None else None,
           "agree_ref0": agreement(W0, W_ref) if W_ref is not None else None, "ref": ref_name}
    return row, W


def print_heat(rows):
    print("\nBone heat (creator_nb: one factorisation, all joints; best of 3) vs igl.bbw "
          "(tetgen + bbw with libigl's tutorial setting max_iter=8, same bones; one run)")
    print(f"solver: {heat_solver.BACKEND_NAMES[heat_solver.solver_backend()]}; visibility rays: "
          f"{visibility.BACKEND_NAMES[visibility.visibility_backend()]}; load {os.getloadavg()[0]:.2f}")
    print("'vis': with Baran and Popovic's visibility test (the default); 'no vis': without it. "
          "'before': the previous pipeline (SuperLU COLAMD + igl bone_visible per bone), max|dW| its "
          "weights' largest difference from the current ones")
    print(f"{'':<28}{'bbw':>8} | {'--------- vis ---------':^29} | {'-------- no vis --------':^29} |"
          f" {'----- before -----':^20} |")
    print(f"{'mesh':<12}{'verts':>8}{'joints':>8}{'s':>8} | {'heat s':>8}{'speed-up':>9}{'=bbw':>9}    |"
          f" {'heat s':>8}{'speed-up':>9}{'=bbw':>9}    | {'heat s':>8}{'max|dW|':>10}   |"
          f"  {'argmax=shipped (vis / no vis)':<34} note")

    def pc(x):
        return f"{100 * x:.1f}%" if x is not None else "-"

    def sx(x):
        return f"{x:.0f}x" if x else "-"

    for r in rows:
        bbw = f"{r['bbw_s']:.2f}" if r["bbw_s"] else "-"
        prev = f"{r['prev_s']:.3f}" if r.get("prev_s") else "-"
        dw = f"{r['dW']:.1e}" if r.get("dW") is not None else "-"
        ar = f"{pc(r['agree_ref'])} / {pc(r['agree_ref0'])} ({r['ref']})" if r["agree_ref"] is not None else "-"
        print(f"{r['mesh']:<12}{r['n']:>8}{r['k']:>8}{bbw:>8} | {r['heat_s']:>8.3f}{sx(r['speedup']):>9}"
              f"{pc(r['agree_bbw']):>9}    | {r['heat0_s']:>8.3f}{sx(r.get('speedup0')):>9}{pc(r['agree_bbw0']):>9}    |"
              f" {prev:>8}{dw:>10}   |  {ar:<34} {r['note']}")


def skinning_rows(cases):
    import igl

    print("\nSkinning per frame (ms, best of 9): forward kinematics + blend; weights top-4 / all joints")
    print(f"{'mesh':<12}{'verts':>8}{'joints':>7}{'FK':>8}{'LBS top4':>10}{'LBS all':>9}{'DQS top4':>10}"
          f"{'DQS all':>9}{'igl lbs_matrix product':>24}")
    for name, V, W, J, P in cases:
        q = random_pose(len(J))
        W4 = bh.keep_top_k(W, 4)
        t_fk = best_time(lambda: forward_kinematics(J, P, q))
        R, t = forward_kinematics(J, P, q)
        t_l4 = best_time(lambda: lbs(V, W4, R, t))
        t_la = best_time(lambda: lbs(V, W, R, t))
        t_d4 = best_time(lambda: dqs(V, W4, R, t))
        t_da = best_time(lambda: dqs(V, W, R, t))
        M = igl.lbs_matrix(V, W)
        T = np.vstack([np.hstack([R[j], t[j][:, None]]).T for j in range(len(J))])
        t_igl = best_time(lambda: M @ T)
        print(f"{name:<12}{len(V):>8}{len(J):>7}{1e3 * t_fk:>8.2f}{1e3 * t_l4:>10.2f}{1e3 * t_la:>9.2f}"
              f"{1e3 * t_d4:>10.2f}{1e3 * t_da:>9.2f}{1e3 * t_igl:>24.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="spot and arm with bbw; no armadillo; 50k without bbw")
    ap.add_argument("--bbw-limit", type=float, default=120.0, help="seconds allowed for one bbw run")
    args = ap.parse_args(argv)
    import igl

    from creator_nb.io.rig_files import read_dmat, read_tgf

    t_all = time.perf_counter()
    print("machine:", machine())
    data = shared_data()
    rows, cases = [], []
    if data is None:
        print("shared data not found (set CREATOR_NB_SHARED_DATA): only the procedural model runs")
    else:
        meshes = data / "meshes"
        V, F = igl.read_triangle_mesh(str(meshes / "spot.obj"))[:2]
        J, P = mst_skeleton(V, F, 12)
        r, W = heat_row("spot", V, F, J, P, args.bbw_limit)
        rows.append(r)
        cases.append(("spot", V, W, J, P))

        V, F = igl.read_triangle_mesh(str(meshes / "arm.obj"))[:2]
        sk, BE = read_tgf(meshes / "arm.tgf", return_edges=True)
        Wd = read_dmat(meshes / "arm-weights.dmat")  # one column per bone (file order)
        W_ref = np.zeros((len(V), sk.k))
        np.add.at(W_ref.T, BE[:, 0], Wd.T)  # a bone's column goes to its parent joint
        r, W = heat_row("arm", V, F, sk.J, sk.P, args.bbw_limit, W_ref=W_ref, ref_name="arm-weights")
        rows.append(r)
        cases.append(("arm", V, W, sk.J, sk.P))

        if not args.quick:
            V, F = igl.read_triangle_mesh(str(meshes / "armadillo.obj"))[:2]
            Wd = read_dmat(meshes / "armadillo-weights.dmat")
            handles = Wd.argmax(axis=0)
            Wp = bh.point_heat(V, F, V[handles])
            t_heat = best_time(lambda: bh.point_heat(V, F, V[handles]), repeat=3)
            t_bbw, Wb, note = None, None, "bbw not run on the handles (time budget)"
            rows.append({"mesh": "armadillo*", "n": len(V), "k": len(handles), "heat_s": t_heat,
                         "heat0_s": t_heat, "bbw_s": t_bbw, "prev_s": None, "dW": None, "speedup0": None,
                         "note": note + " (*5 point handles of the shipped weights; point heat has no visibility test)",
                         "speedup": (t_bbw / t_heat) if t_bbw else None,
                         "agree_bbw": agreement(Wp, Wb) if Wb is not None else None, "agree_bbw0": None,
                         "agree_ref": agreement(Wp, Wd), "agree_ref0": agreement(Wp, Wd), "ref": "armadillo-weights"})
            t = time.perf_counter()
            Ja, Pa = mst_skeleton(V, F, 18)
            t_sq = time.perf_counter() - t
            r, W = heat_row("armadillo", V, F, Ja, Pa, args.bbw_limit)
            r["note"] += f"; skeleton from 18 SQEM spheres ({t_sq:.1f} s)"
            rows.append(r)
            cases.append(("armadillo", V, W, Ja, Pa))
    V, F, J, P = tube_50k()
    r, W = heat_row("tube 50k", V, F, J, P, args.bbw_limit, run_bbw=not args.quick)
    rows.append(r)
    cases.append(("tube 50k", V, W, J, P))
    print_heat(rows)
    skinning_rows(cases)
    print(f"\ntotal {time.perf_counter() - t_all:.0f} s; load now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
