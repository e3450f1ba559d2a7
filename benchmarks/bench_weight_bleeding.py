"""Weight bleeding benchmark: do an arm's bone-heat weights reach the torso?

For the built-in bear (``creator_nb.pipelines.sketch.examples``, arms drawn overlapping the
body) and three procedural characters made here (arms hanging beside the body
with a gap and joined at the shoulder, arms held out, a boxy robot with arms
close to its sides), the human template is rigged from nine joints placed
where a person would (in the drawing's pixels, then in world units), and bone
heat is computed. Printed per character and weighting:

* time of the weights;
* ``dominant``: the fraction of torso vertices (inside the body's outline
  shrunk to 80 %, away from the arms; for the bear also its drawn belly patch)
  whose largest weight is an arm bone;
* ``arm w``: the mean weight of the arm bones over the torso vertices;
* ``moved`` and ``p95``: the largest displacement of a torso vertex, and the
  95th percentile, when the left arm is turned 60 degrees at the shoulder, as
  a fraction of the model's height.

Three weightings: distances in 3-D without the visibility test (what the Rig
step did before), with it, and with distances in the drawing's plane as well
(what :func:`creator_nb.pipelines.rig.rigging.rig_model` now does for models inflated from a
drawing).

The torso is known from the shapes the characters are drawn from, not from
the weights. Reproduce: ``python benchmarks/bench_weight_bleeding.py``.
"""
from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import creator_nb  # noqa: E402
from creator_nb.algorithms.rig.bone_heat import bone_heat  # noqa: E402
from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs  # noqa: E402
from creator_nb.pipelines.sketch.examples import example_strokes  # noqa: E402
from creator_nb.pipelines.sketch.modeling import Frame  # noqa: E402
from creator_nb.errors import RigWarning  # noqa: E402
from creator_nb.pipelines.rig.rigging import DRAWING_DEPTH_AXIS, human_skeleton  # noqa: E402
from creator_nb.model.scene import Stroke  # noqa: E402

ARM_BONES = ("left_shoulder", "left_elbow", "right_shoulder", "right_elbow")


def rotated_ellipse(c, r, angle_deg, n=80):
    """Points of an ellipse centred at ``c`` with radii ``r``, turned by ``angle_deg``."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    a = np.radians(angle_deg)
    x, y = r[0] * np.cos(t), r[1] * np.sin(t)
    return np.column_stack([c[0] + x * np.cos(a) - y * np.sin(a), c[1] + x * np.sin(a) + y * np.cos(a)])


def inside_ellipse(X, c, r, angle_deg=0.0, scale=1.0):
    a = np.radians(angle_deg)
    d = X[:, :2] - np.asarray(c, float)
    u = d[:, 0] * np.cos(a) + d[:, 1] * np.sin(a)
    v = -d[:, 0] * np.sin(a) + d[:, 1] * np.cos(a)
    return (u / (r[0] * scale)) ** 2 + (v / (r[1] * scale)) ** 2 < 1


def _figure(body, arms, head, feet, bridges=()):
    """Strokes of a figure from (centre, radii, angle) ellipses, and its torso test in pixels."""
    shapes = [body, head] + list(arms) + list(feet) + list(bridges)
    strokes = [Stroke(np.vstack([rotated_ellipse(*s), rotated_ellipse(*s)[:1]]), "#333333", 4) for s in shapes]

    def torso(X):
        t = inside_ellipse(X, *body, scale=0.8)
        for a in arms:
            t &= ~inside_ellipse(X, *a, scale=1.25)
        return t

    return strokes, torso


def characters():
    """name -> (strokes, torso(pixels) -> bool, placed joints in pixels)."""
    out = {}
    # the built-in bear: arms overlap the body's outline
    bear_placed = {"head": (300, 150), "neck": (300, 215), "pelvis": (300, 340), "left_shoulder": (395, 220),
                   "right_shoulder": (205, 220), "left_hand": (410, 320), "right_hand": (190, 320),
                   "left_foot": (355, 405), "right_foot": (245, 405)}
    out["bear belly"] = (example_strokes("bear"), lambda X: inside_ellipse(X, (300, 300), (55, 65)), bear_placed)
    # the joints the widget tests click (shoulders inside the body's outline)
    out["bear, in-body"] = (example_strokes("bear"), lambda X: inside_ellipse(X, (300, 300), (55, 65)),
                            dict(bear_placed, left_shoulder=(352, 208), right_shoulder=(248, 208),
                                 left_hand=(404, 263), right_hand=(196, 263)))
    out["bear torso"] = (
        example_strokes("bear"),
        lambda X: inside_ellipse(X, (300, 290), (105, 120), scale=0.8)
        & ~inside_ellipse(X, (200, 270), (30, 58), scale=1.25) & ~inside_ellipse(X, (400, 270), (30, 58), scale=1.25),
        {"head": (300, 150), "neck": (300, 215), "pelvis": (300, 340), "left_shoulder": (395, 220),
         "right_shoulder": (205, 220), "left_hand": (410, 320), "right_hand": (190, 320),
         "left_foot": (355, 405), "right_foot": (245, 405)})
    # arms hanging beside the body, a gap between arm and body below the shoulder
    s, tor = _figure(((300, 280), (70, 110), 0), [((395, 280), (15, 70), 0), ((205, 280), (15, 70), 0)],
                     ((300, 130), (55, 50), 0), [((265, 395), (30, 18), 0), ((335, 395), (30, 18), 0)],
                     bridges=[((375, 212), (32, 14), 0), ((225, 212), (32, 14), 0)])
    out["arms beside"] = (s, tor, {"head": (300, 130), "neck": (300, 185), "pelvis": (300, 340),
                                   "left_shoulder": (380, 212), "right_shoulder": (220, 212),
                                   "left_hand": (395, 340), "right_hand": (205, 340),
                                   "left_foot": (265, 400), "right_foot": (335, 400)})
    # arms held out and down at 45 degrees
    s, tor = _figure(((300, 270), (70, 100), 0), [((395, 255), (15, 65), -50), ((205, 255), (15, 65), 50)],
                     ((300, 130), (50, 48), 0), [((270, 375), (26, 16), 0), ((330, 375), (26, 16), 0)])
    out["arms out"] = (s, tor, {"head": (300, 125), "neck": (300, 178), "pelvis": (300, 330),
                                "left_shoulder": (355, 215), "right_shoulder": (245, 215),
                                "left_hand": (440, 295), "right_hand": (160, 295),
                                "left_foot": (270, 378), "right_foot": (330, 378)})
    # a boxy robot: a rectangle body, long thin arms close to its sides
    box = np.array([(230, 170), (370, 170), (370, 360), (230, 360), (230, 170)], float)
    arm_r = np.array([(360, 175), (392, 175), (392, 345), (382, 345), (382, 190), (360, 190), (360, 175)], float)
    arm_l = arm_r.copy()
    arm_l[:, 0] = 600 - arm_l[:, 0]
    head = rotated_ellipse((300, 135), (45, 40), 0)
    legs = [np.array([(250, 358), (280, 358), (280, 420), (250, 420), (250, 358)], float),
            np.array([(320, 358), (350, 358), (350, 420), (320, 420), (320, 358)], float)]
    strokes = [Stroke(p, "#333333", 4) for p in [box, arm_r, arm_l, np.vstack([head, head[:1]])] + legs]

    def robot_torso(X):
        return (X[:, 0] > 244) & (X[:, 0] < 356) & (X[:, 1] > 185) & (X[:, 1] < 345)

    out["robot"] = (strokes, robot_torso, {"head": (300, 135), "neck": (300, 172), "pelvis": (300, 340),
                                           "left_shoulder": (385, 185), "right_shoulder": (215, 185),
                                           "left_hand": (387, 340), "right_hand": (213, 340),
                                           "left_foot": (335, 415), "right_foot": (265, 415)})
    return out


def measure(model, sk, W, torso):
    names = sk.names
    arm = [names.index(n) for n in ARM_BONES]
    V = model.V
    dominant = float(np.isin(W.argmax(axis=1)[torso], arm).mean())
    arm_w = float(W[torso][:, arm].sum(axis=1).mean())
    q = np.tile([0.0, 0.0, 0.0, 1.0], (sk.k, 1))
    q[names.index("left_shoulder")] = Rotation.from_euler("z", 60, degrees=True).as_quat()
    R, t = forward_kinematics(sk.J, sk.P, q, np.zeros(3))
    d = np.linalg.norm(lbs(V, W, R, t) - V, axis=1)[torso] / np.ptp(V[:, 1])
    return dominant, arm_w, float(d.max()), float(np.percentile(d, 95))


def rig_inputs(strokes, placed):
    """The model, its pixel frame, and the template skeleton as the Rig panel makes it from clicks
    on the model (half-way through its depth, refined on its silhouette)."""
    model = creator_nb.from_strokes(strokes, allow_parts=False)
    frame = Frame(tuple(model.meta["origin_px"]), float(model.meta["px_per_unit"]))
    z = 0.5 * (model.V[:, 2].min() + model.V[:, 2].max())
    world = {n: frame.to_world(np.array([[p[0], p[1], 0.0]]))[0] + [0, 0, z] for n, p in placed.items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RigWarning)
        sk = human_skeleton(world, model=model)
    return model, frame, sk


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timings: best of this many runs")
    args = ap.parse_args(argv)
    load = os.getloadavg()
    print(f"{platform.node()} | {os.cpu_count()} cores | load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} | "
          f"python {platform.python_version()} | numpy {np.__version__}")
    print(f"{'character':14s} {'n':>5s} {'weights':>22s} {'ms':>6s} {'dominant':>9s} {'arm w':>7s} "
          f"{'moved':>7s} {'p95':>7s}")
    options = [("no visibility, 3-D", dict(visibility=False)),
               ("visibility, 3-D", dict(visibility=True)),
               ("visibility, in plane", dict(visibility=True, plane_normal=DRAWING_DEPTH_AXIS))]
    for name, (strokes, torso_px, placed) in characters().items():
        model, frame, sk = rig_inputs(strokes, placed)
        torso = torso_px(frame.to_pixels(model.V))
        for label, opt in options:
            ts = []
            for _ in range(max(1, args.repeat)):
                t0 = time.perf_counter()
                W = bone_heat(model.V, model.F, sk.J, sk.P, top_k=4, **opt)
                ts.append(time.perf_counter() - t0)
            d, a, mv, p95 = measure(model, sk, W, torso)
            print(f"{name:14s} {model.n_vertices:5d} {label:>22s} {1000 * min(ts):6.0f} {d:9.3f} {a:7.3f} "
                  f"{mv:7.3f} {p95:7.3f}")
        print(f"{'':14s} ({int(torso.sum())} torso vertices)")
    print("before: 'no visibility, 3-D'; after: rig_model's default for models made from a drawing "
          "('visibility, in plane'); 'visibility, 3-D' is the default for other meshes.")


if __name__ == "__main__":
    main()
