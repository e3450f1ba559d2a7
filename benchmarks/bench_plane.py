"""Benchmark (prints figures, asserts nothing): the floor plane of a 640 x 480 depth map.

For the TUM RGB-D and ICL-NUIM frames beside the checkout (or, without them, a synthetic room made
here with a fixed seed) it prints

1. :func:`creator_nb.algorithms.camera.plane.ransac_plane` (300 local minimal samples scored together on a
   20k-point subset, connected-component refits, area/extent/flatness checks): median wall time,
   the normal's angle to the ground truth where there is one, the camera's height above the plane;
2. the reference, ``skimage.measure.ransac`` with a plane model (total least squares fit, point
   to plane residuals) on all valid points, the same 300 trials and the same inlier distance, no
   "up" prior (skimage has no hook for one): time, the same angle, and whether it found the floor;
3. the machine, the load average and the Python / numpy / skimage versions.

Run::

    python benchmarks/bench_plane.py
    python benchmarks/bench_plane.py --repeats 5 --no-skimage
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

from creator_nb.algorithms.camera import pinhole as cam  # noqa: E402
from creator_nb.algorithms.camera.plane import angle_deg, fit_plane_lstsq, ransac_plane  # noqa: E402

DATA = Path(os.environ.get("CREATOR_NB_SHARED_DATA", REPO / ".." / "shared" / "data")) / "rgbd"


class PlaneModel:
    """A plane for ``skimage.measure.ransac``: ``n . x + d = 0``."""

    def __init__(self):
        self.params = None

    def estimate(self, X):
        n, d, _ = fit_plane_lstsq(X)
        self.params = (n, d)
        return bool(np.all(np.isfinite(n)))

    def residuals(self, X):
        n, d = self.params
        return np.abs(X @ n + d)


def frames():
    """``(name, points (H, W, 3), ground-truth normal or None)``."""
    from creator_nb.io.rgbd import load_photo, read_trajectory_log

    out = []
    icl = DATA / "icl_livingroom1"
    if icl.is_dir():
        ph = load_photo(icl / "color_00000.jpg", icl / "depth_00000.png", icl / "camera_primesense.json",
                        depth_scale="icl", pose=read_trajectory_log(icl / "trajectory.log")[0])
        out.append(("ICL-NUIM living room 0", ph.points(), ph.up))
    tum = DATA / "tum"
    if tum.is_dir():
        ph = load_photo(tum / "TUM_color.png", tum / "TUM_depth.png", "primesense", depth_scale="tum")
        out.append(("TUM desk", ph.points(), None))
    if not out:
        from scipy.spatial.transform import Rotation

        K = cam.intrinsic_matrix(525, 525, 319.5, 239.5)
        R = Rotation.from_euler("x", -25, degrees=True).as_matrix()
        rays = cam.pixel_rays(K, 640, 480).reshape(-1, 3) @ R.T
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(rays[:, 1] < 0, -1.5 / rays[:, 1], 6.0)
        depth = np.minimum(t, 6.0).reshape(480, 640)
        depth *= 1 + np.random.default_rng(0).normal(scale=0.005, size=depth.shape)
        out.append(("synthetic room", cam.back_project(depth, K), R.T @ [0, 1, 0]))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-skimage", action="store_true", help="skip the (slow) reference")
    args = ap.parse_args(argv)
    import skimage
    from skimage.measure import ransac

    print(f"machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} cores, "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"python {platform.python_version()}, numpy {np.__version__}, scikit-image {skimage.__version__}")
    print(f"{'frame':<24} {'method':<34} {'time':>9} {'normal err':>11} {'cam height':>11} {'inliers':>8}")
    for name, P, n_true in frames():
        times = []
        for r in range(args.repeats):
            t0 = time.perf_counter()
            fit = ransac_plane(P, up=None, seed=r)
            times.append(time.perf_counter() - t0)
        err = f"{angle_deg(fit.normal, n_true):.2f} deg" if n_true is not None else "-"
        print(f"{name:<24} {'ransac_plane (300 local samples)':<34} {1000 * statistics.median(times):7.0f}ms "
              f"{err:>11} {fit.offset:9.2f} m {fit.info['n_inliers']:8d}")
        if args.no_skimage:
            continue
        X = P[np.all(np.isfinite(P), axis=2)]
        t0 = time.perf_counter()
        model, inl = ransac(X, PlaneModel, min_samples=3, residual_threshold=0.03, max_trials=300,
                            rng=np.random.default_rng(0))
        dt = time.perf_counter() - t0
        n, d = model.params
        if d < 0:
            n, d = -n, -d
        err = f"{angle_deg(n, n_true):.2f} deg" if n_true is not None else "-"
        floor = "floor" if angle_deg(n, [0, 1, 0]) < 40 else f"not the floor ({angle_deg(n, [0, 1, 0]):.0f} deg from up)"
        print(f"{name:<24} {'skimage.measure.ransac (300)':<34} {1000 * dt:7.0f}ms {err:>11} {d:9.2f} m "
              f"{int(inl.sum()):8d}  {floor}")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
