"""Weight bleeding benchmark: how much weight of one limb's bones lands on another limb?

For every character the skinning weights are measured per limb: each vertex is
given the limb it belongs to from how the character is made (the shape or drawn
part it lies in, the tube it is), never from the weights; the leaked weight of
a vertex is the summed weight of the joints of every other limb (a joint's limb
from its name: ``left_shoulder``, ``left_elbow`` and ``left_hand`` are the left
arm, ``*_hip``, ``*_knee``, ``*_foot`` a leg, the rest the trunk). Vertices
near a join (within 12 % of the figure's height of a shoulder or hip joint)
are left out: the blend there is wanted. Printed per character and weighting:

* ``leak``: the largest leaked weight of any vertex, and ``n>0.05`` how many
  vertices leak more than 0.05 (the target: none);
* ``worst``: the limb pair (vertex's limb <- bone's limb) of the largest leak;
* ``moved``: the largest displacement of a trunk vertex (as a fraction of the
  model's height) when the left arm is turned 60 degrees at the shoulder;
* ``ms``: time of the weights.

Characters: the built-in bear (arms and feet drawn over the body); the
animation notebook's mannequin (:func:`creator_nb.pipelines.animate.motions.stick_figure`:
its shipped Gaussian weights and bone heat); AnimatedDrawings' ``char1`` from
``../shared/data`` (when present); and procedural figures with arms drawn over
the body (seeded), drawn and photographed (:func:`photographed`: the arms
drawn over the body hide its outline; their limbs from the shape on top).
Weightings: "fused" is the drawing as one outline (CREATOR's
union) with :func:`creator_nb.pipelines.rig.rigging.rig_model`'s bone heat
(visibility test on, distances in the drawing's plane); "parts" draws the
limbs as parts in front of the body (Monster Mash) and keeps each bone's
weight on its chain's parts (``rig_model``'s default ``by_part=True``).
For photographed drawings (:func:`creator_nb.animate_drawing`): "regions"
rigs each region's model on its own (MagicToon's per-region models, the photo
path before its regions became parts: the worst region is shown), "one
surface" the character's model without parts, "parts" the model as
``animate_drawing`` makes it (its regions as parts, a region holding an arm
drawn in one line with the torso split at the limb). char1's limbs are known
only from its nearest bone (:func:`truth_by_nearest`).
Reproduce: ``python benchmarks/bench_weight_bleeding.py``.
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
from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs  # noqa: E402
from creator_nb.errors import RigWarning  # noqa: E402
from creator_nb.model.frame import Frame  # noqa: E402
from creator_nb.model.scene import Stroke  # noqa: E402
from creator_nb.pipelines.rig.rigging import human_skeleton, rig_model  # noqa: E402
from creator_nb.pipelines.sketch.examples import example_strokes  # noqa: E402

#: Leaked weight a vertex may carry (the target).
LEAK_LIMIT = 0.05
#: Vertices this close (fraction of the figure's height, in the drawing's plane) to a join are not measured.
JOIN_RADIUS = 0.12
TRUNK = "trunk"
UNKNOWN = ""


def limb_of(name: str) -> str:
    """The limb a joint belongs to, from its name (template, AnimatedDrawings and BVH names)."""
    low = name.lower()
    side = "left" if "left" in low or low.startswith("l_") else "right" if "right" in low or low.startswith("r_") \
        else ""
    if side and any(w in low for w in ("shoulder", "elbow", "hand", "wrist", "arm")):
        return f"{side} arm"
    if side and any(w in low for w in ("hip", "knee", "foot", "ankle", "leg", "toe")):
        return f"{side} leg"
    return TRUNK


def join_joints(names):
    """Indices of the joints where a limb meets the trunk (shoulders, hips)."""
    return [i for i, n in enumerate(names) if any(w in n.lower() for w in ("shoulder", "hip"))
            and limb_of(n) != TRUNK]


def leak(model, truth, names=None, joint_limbs=None):
    """Leaked weight per vertex.

    Parameters
    ----------
    model : Model
        Rigged.
    truth : (n,) array of str
        Each vertex's limb ('' where it is not known).
    joint_limbs : (k,) array of str, optional
        Each joint's limb (default: from its name, :func:`limb_of`).

    Returns
    -------
    dict
        ``max``, ``count`` (vertices above :data:`LEAK_LIMIT`), ``worst``
        (``'limb <- bone limb'``), ``per_vertex`` (n,) and ``measured`` (n,) bool.
    """
    sk = model.skeleton
    names = list(sk.names if names is None else names)
    limbs = np.array([limb_of(n) for n in names]) if joint_limbs is None else np.asarray(joint_limbs)
    W = model.W
    V = model.V
    height = float(np.ptp(V[:, 1])) or 1.0
    joins = sk.J[join_joints(names)]
    near = np.zeros(len(V), bool)
    if len(joins):
        d = np.linalg.norm(V[:, None, :2] - joins[None, :, :2], axis=2).min(axis=1)
        near = d < JOIN_RADIUS * height
    measured = (truth != UNKNOWN) & ~near
    other = truth[:, None] != limbs[None, :]
    # the joint a limb hangs from (the chest for an arm) blends into it at the join: not a leak
    for j in range(len(names)):
        p = sk.P[j]
        if p >= 0 and limbs[j] != limbs[p]:
            other[truth == limbs[j], p] = False
    per = np.where(measured, (W * other).sum(axis=1), 0.0)
    worst = ""
    if per.max() > 0:
        i = int(np.argmax(per))
        j = int(np.argmax(W[i] * other[i]))
        worst = f"{truth[i]} <- {limbs[j]}"
    return {"max": float(per.max()), "count": int((per > LEAK_LIMIT).sum()), "worst": worst,
            "per_vertex": per, "measured": measured}


def trunk_moved(model, truth):
    """Largest displacement of a measured trunk vertex with the left arm turned 60 degrees."""
    sk = model.skeleton
    names = list(sk.names)
    arm = [i for i, n in enumerate(names) if limb_of(n) == "left arm"]
    if not arm:
        return float("nan")
    root = next(i for i in arm if sk.P[i] < 0 or limb_of(names[sk.P[i]]) != "left arm")
    q = np.tile([0.0, 0.0, 0.0, 1.0], (sk.k, 1))
    q[root] = Rotation.from_euler("z", 60, degrees=True).as_quat()
    R, t = forward_kinematics(sk.J, sk.P, q, np.zeros(3))
    d = np.linalg.norm(lbs(model.V, model.W, R, t) - model.V, axis=1)
    sel = truth == TRUNK
    return float(d[sel].max() / np.ptp(model.V[:, 1])) if sel.any() else float("nan")


# ---------------------------------------------------------------- characters


def ellipse(c, r, angle_deg=0.0, n=80):
    """A closed ellipse stroke's points, (n + 1, 2) pixels."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    a = np.radians(angle_deg)
    x, y = r[0] * np.cos(t), r[1] * np.sin(t)
    P = np.column_stack([c[0] + x * np.cos(a) - y * np.sin(a), c[1] + x * np.sin(a) + y * np.cos(a)])
    return np.vstack([P, P[:1]])


def inside(X, c, r, angle_deg=0.0, scale=1.0):
    a = np.radians(angle_deg)
    d = X[:, :2] - np.asarray(c, float)
    u = d[:, 0] * np.cos(a) + d[:, 1] * np.sin(a)
    v = -d[:, 0] * np.sin(a) + d[:, 1] * np.cos(a)
    return (u / (r[0] * scale)) ** 2 + (v / (r[1] * scale)) ** 2 < 1


class Drawn:
    """A figure drawn from ellipses: ``shapes`` are (centre, radii, angle, limb); the first is the body.

    ``strokes_fused`` / ``strokes_parts`` give the strokes as they are (the bear's), with
    ``part_limbs`` (part number -> limb); otherwise they are drawn from the shapes.
    """

    def __init__(self, name, shapes, placed, strokes_fused=None, strokes_parts=None, part_limbs=None):
        self.name, self.shapes, self.placed = name, shapes, placed
        self.strokes_fused, self.strokes_parts, self.part_limbs = strokes_fused, strokes_parts, part_limbs

    def strokes(self, parts):
        given = self.strokes_parts if parts else self.strokes_fused
        if given is not None:
            return given
        out = []
        for k, (c, r, a, limb) in enumerate(self.shapes):
            part = k if parts and limb != TRUNK else 0
            out.append(Stroke(ellipse(c, r, a), "#333333", 4, part=part))
        return out

    def joint_limbs(self, model, frame):
        """Each joint's limb: the drawn shape its bones run through (a limb's over the body's)."""
        sk = model.skeleton
        Jp = frame.to_pixels(sk.J)[:, :2]
        out = np.array([TRUNK] * sk.k, dtype=object)
        t = np.linspace(0, 1, 9)[1:]
        for j in range(sk.k):
            kids = np.flatnonzero(sk.P == j)
            if not len(kids):
                out[j] = out[sk.P[j]] if sk.P[j] >= 0 else TRUNK
                continue
            S = (Jp[j][None, None] + t[None, :, None] * (Jp[kids] - Jp[j])[:, None]).reshape(-1, 2)
            best, count = TRUNK, 0
            for c, r, a, limb in self.shapes:
                if limb != TRUNK and inside(S, c, r, a).sum() > count:
                    best, count = limb, int(inside(S, c, r, a).sum())
            out[j] = best if 2 * count >= len(S) else TRUNK
        return out.astype(str)

    def truth(self, model, frame):
        """Each vertex's limb: its drawn part, or (one outline) the shape it lies in alone."""
        X = frame.to_pixels(model.V)
        labels = np.full(len(X), UNKNOWN, dtype=object)
        if model.parts is not None:
            limbs_of_part = {0: TRUNK}
            for k, (c, r, a, limb) in enumerate(self.shapes):
                if limb != TRUNK:
                    limbs_of_part[k] = limb
            if self.part_limbs is not None:
                limbs_of_part = dict(self.part_limbs)
            for part in np.unique(model.parts):
                labels[model.parts == part] = limbs_of_part.get(int(part), TRUNK)
            return labels.astype(str)
        body = [s for s in self.shapes if s[3] == TRUNK]
        limbs = [s for s in self.shapes if s[3] != TRUNK]
        in_body = np.zeros(len(X), bool)
        for c, r, a, _ in body:
            in_body |= inside(X, c, r, a, 0.9)
        near_limb = np.zeros(len(X), bool)
        for c, r, a, limb in limbs:
            in_l = inside(X, c, r, a, 1.0)
            out_body = np.ones(len(X), bool)
            for cb, rb, ab, _ in body:
                out_body &= ~inside(X, cb, rb, ab, 1.1)
            labels[in_l & out_body] = limb
            near_limb |= inside(X, c, r, a, 1.15)
        labels[in_body & ~near_limb] = TRUNK
        return labels.astype(str)


BEAR_PLACED = {"head": (300, 150), "neck": (300, 215), "pelvis": (300, 340), "left_shoulder": (395, 220),
               "right_shoulder": (205, 220), "left_hand": (410, 320), "right_hand": (190, 320),
               "left_foot": (355, 405), "right_foot": (245, 405)}


def bear():
    shapes = [((300, 290), (105, 120), 0, TRUNK), ((300, 150), (78, 70), 0, TRUNK),
              ((200, 270), (30, 58), 0, "right arm"), ((400, 270), (30, 58), 0, "left arm"),
              ((245, 400), (42, 28), 0, "right leg"), ((355, 400), (42, 28), 0, "left leg")]
    d = Drawn("bear", shapes, BEAR_PLACED, strokes_fused=example_strokes("bear", parts=False),
              strokes_parts=example_strokes("bear", parts=True),
              part_limbs={0: TRUNK, 1: "right arm", 2: "left arm", 3: "right leg", 4: "left leg"})
    return d


def figure(seed):
    """A procedural figure with both arms drawn over the body (crossing it), legs below."""
    rng = np.random.default_rng(seed)
    cx, cy = 300.0, 260.0
    bw, bh = rng.uniform(70, 110), rng.uniform(95, 130)
    head_r = rng.uniform(40, 60)
    head = (cx, cy - bh - head_r * 0.8)
    shapes = [((cx, cy), (bw, bh), 0.0, TRUNK), (head, (head_r, head_r * rng.uniform(0.85, 1.0)), 0.0, TRUNK)]
    placed = {"head": head, "neck": (cx, cy - bh * 0.9), "pelvis": (cx, cy + bh * 0.7)}
    for side, sgn in (("left", 1.0), ("right", -1.0)):
        sh = np.array([cx + sgn * bw * rng.uniform(0.55, 0.8), cy - bh * rng.uniform(0.55, 0.7)])
        # the hand crosses the body towards the middle (arms folded) or hangs over the flank
        ang = np.radians(rng.uniform(-35, 25))
        length = bh * rng.uniform(1.0, 1.3)
        hand = sh + length * np.array([-sgn * np.sin(ang) * 0.9, np.cos(ang)])
        c = 0.5 * (sh + hand)
        a = np.degrees(np.arctan2(hand[1] - sh[1], hand[0] - sh[0]))
        r = (0.5 * np.linalg.norm(hand - sh) + 14, rng.uniform(14, 22))
        shapes.append((tuple(c), r, a, f"{side} arm"))
        placed[f"{side}_shoulder"] = tuple(sh + 0.12 * (hand - sh))
        placed[f"{side}_hand"] = tuple(hand - 0.12 * (hand - sh))
        hip_x = cx + sgn * bw * 0.4
        foot = np.array([hip_x + sgn * rng.uniform(0, 15), cy + bh + rng.uniform(45, 70)])
        top = np.array([hip_x, cy + bh * 0.75])
        lc = 0.5 * (top + foot)
        la = np.degrees(np.arctan2(foot[1] - top[1], foot[0] - top[0]))
        shapes.append((tuple(lc), (0.5 * np.linalg.norm(foot - top) + 10, rng.uniform(16, 24)), la, f"{side} leg"))
        placed[f"{side}_foot"] = tuple(foot - [0, 6])
    return Drawn(f"figure {seed}", shapes, placed)


def rig_drawn(drawn, parts, by_part=None):
    """Model the figure, place the template's nine joints, rig with rig_model; (model, frame, seconds)."""
    model = creator_nb.from_strokes(drawn.strokes(parts), allow_parts=False)
    frame = Frame(tuple(model.meta["origin_px"]), float(model.meta["px_per_unit"]))
    z = 0.5 * (model.V[:, 2].min() + model.V[:, 2].max())
    world = {n: frame.to_world(np.array([[p[0], p[1], 0.0]]))[0] + [0, 0, z] for n, p in drawn.placed.items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RigWarning)
        sk = human_skeleton(world, model=model)
        t0 = time.perf_counter()
        rig_model(model, sk, by_part=parts if by_part is None else by_part)
    return model, frame, time.perf_counter() - t0


def mannequin(weights):
    """The animation notebook's stick figure: its shipped weights, or bone heat (by islands, or not)."""
    from creator_nb.pipelines.animate.motions import stick_figure

    m = stick_figure(height=1.6, name="figure")
    sk = m.skeleton
    bones = sk.bones()
    n_per = len(m.V) // len(bones)
    # a tube from the chest to a shoulder (or the pelvis to a hip) is the join itself: not measured
    truth = np.array([limb_of(sk.names[c]) if limb_of(sk.names[c]) == limb_of(sk.names[p]) else UNKNOWN
                      for p, c in bones for _ in range(n_per)])
    t0 = time.perf_counter()
    if weights != "shipped":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RigWarning)
            rig_model(m, sk.copy(), by_part=weights == "parts")
    return m, truth, time.perf_counter() - t0


def _plain(model):
    """An unrigged copy of a model (its mesh, texture, parts)."""
    from creator_nb.model.scene import Model

    return Model(name=model.name, V=model.V, F=model.F, UV=model.UV, texture=model.texture,
                 meta=dict(model.meta), parts=model.parts, part_sides=dict(model.part_sides))


def _photo_rows(label, scene, truth_of, joint_limbs_of=None):
    """Rows for a photographed drawing: "regions" (each region's model rigged on its own: MagicToon's
    models, as the photo path did before), "one surface" (the character model, plain bone heat) and
    "parts" (the character model as animate_drawing makes it: its weights follow the parts)."""
    out = []
    sk = scene.models[0].skeleton
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        regions = []
        t0 = time.perf_counter()
        for m in scene.drawing.models:
            m = _plain(m)
            try:
                rig_model(m, sk.copy(), allow_outside=True)
            except Exception:       # a region far from every bone (the old path moved it rigidly)
                continue
            regions.append(m)
        sec = time.perf_counter() - t0
    worst = None
    for m in regions:
        lk = leak(m, truth_of(m), joint_limbs=None if joint_limbs_of is None else joint_limbs_of(m))
        if worst is None or lk["max"] > worst[0]["max"]:
            worst = (lk, m)
    count = sum(leak(m, truth_of(m), joint_limbs=None if joint_limbs_of is None else joint_limbs_of(m))["count"]
                for m in regions)
    lk = dict(worst[0], count=count)
    out.append((label, "regions", sum(m.n_vertices for m in regions), 1000 * sec, lk,
                trunk_moved(worst[1], truth_of(worst[1]))))
    for how in ("one surface", "parts"):
        m = _plain(scene.models[0])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            rig_model(m, sk.copy(), allow_outside=True, by_part=how == "parts")
            sec = time.perf_counter() - t0
        truth = truth_of(m)
        out.append((label, how, m.n_vertices, 1000 * sec,
                    leak(m, truth, joint_limbs=None if joint_limbs_of is None else joint_limbs_of(m)),
                    trunk_moved(m, truth)))
    return out


def char1(data):
    """AnimatedDrawings' char1: its joints file, the photographed drawing's regions; limbs from the nearest bone."""
    d = data / "drawings" / "char1"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = creator_nb.animate_drawing(d / "texture.png", "jump", joints=d / "char_cfg.yaml")
    return _photo_rows("char1", scene, truth_by_nearest)


#: Ink and paper of the photographed figures.
INK, PAPER = (40, 40, 120), (244, 241, 232)


def photographed(drawn, size=(600, 600), line=5):
    """A photo of ``drawn`` drawn on paper: the legs, then the body and head, then the arms over them
    (each shape filled with the paper, so it hides the outlines under it); (H, W, 3) uint8."""
    from PIL import Image, ImageDraw

    H, W = size
    img = Image.new("RGB", (W, H), PAPER)
    draw = ImageDraw.Draw(img)
    for c, r, a, limb in layered(drawn):
        P = ellipse(c, r, a)
        draw.polygon([tuple(p) for p in P.tolist()], fill=PAPER, outline=INK, width=line)
    rng = np.random.default_rng(len(drawn.name))
    arr = np.asarray(img, float) + rng.normal(0, 3.0, (H, W, 3))
    return np.clip(arr, 0, 255).astype(np.uint8)


def layered(drawn):
    """The shapes in drawing order, last on top: legs, the trunk's shapes, arms."""
    rank = {"leg": 0, "arm": 2}
    return sorted(drawn.shapes, key=lambda s: rank.get(s[3].split()[-1], 1))


def photo_truth(drawn, frame, size=(600, 600), line=5):
    """Each vertex's limb on a photographed figure: the shape on top at its pixel (what the photo
    shows), unknown within two line widths of any drawn line (the ink is either side's)."""
    from PIL import Image, ImageDraw
    from scipy import ndimage

    H, W = size
    shapes = layered(drawn)
    top = Image.new("I", (W, H), 0)
    ink = Image.new("1", (W, H), 0)
    dt, di = ImageDraw.Draw(top), ImageDraw.Draw(ink)
    for k, (c, r, a, _limb) in enumerate(shapes):
        pts = [tuple(p) for p in ellipse(c, r, a).tolist()]
        dt.polygon(pts, fill=k + 1)
        di.polygon(pts, fill=0, outline=1, width=line)
    label = np.asarray(top, np.int64)
    far = ndimage.distance_transform_edt(~np.asarray(ink, bool)) >= 2 * line
    names = np.array([UNKNOWN] + [s[3] for s in shapes], dtype=object)

    def truth(model):
        X = np.rint(frame.to_pixels(model.V)[:, :2]).astype(int)
        x, y = np.clip(X[:, 0], 0, W - 1), np.clip(X[:, 1], 0, H - 1)
        return np.where(far[y, x], names[label[y, x]], UNKNOWN).astype(str)
    return truth


def photo_figure(seed):
    """A procedural figure with its arms drawn over the body, photographed; its nine joints placed."""
    drawn = figure(seed)
    img = photographed(drawn)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = creator_nb.animate_drawing(img, "jump", joints=dict(drawn.placed))
    return _photo_rows(f"photo figure {seed}", scene, photo_truth(drawn, scene.drawing.frame))


def truth_by_nearest(model, margin=0.6):
    """Limb of each vertex from its nearest bone in the drawing's plane, where another limb's
    bone is clearly further (nearest limb distance below ``margin`` times the next limb's)."""
    from creator_nb.algorithms.rig.bone_heat import bone_segments, point_segment_distances

    sk = model.skeleton
    A, B, owner = bone_segments(sk.J, sk.P)
    flat = np.array([1.0, 1.0, 0.0])
    D = point_segment_distances(model.V * flat, A * flat, B * flat)
    limbs = np.array([limb_of(sk.names[o]) for o in owner])
    names = sorted(set(limbs))
    per = np.column_stack([D[:, limbs == L].min(axis=1) for L in names])
    order = np.sort(per, axis=1)
    best = np.array(names)[np.argmin(per, axis=1)]
    clear = order[:, 0] < margin * order[:, 1] if per.shape[1] > 1 else np.ones(len(per), bool)
    return np.where(clear, best, UNKNOWN).astype(str)


def shared_data():
    env = os.environ.get("CREATOR_NB_SHARED_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "data"


def rows(seeds=(1, 2, 3, 4), data=None):
    """Every measured row: (character, weighting, n vertices, ms, leak dict, trunk moved)."""
    out = []
    for drawn in [bear()] + [figure(s) for s in seeds]:
        for parts in (False, True):
            model, frame, sec = rig_drawn(drawn, parts)
            truth = drawn.truth(model, frame)
            out.append((drawn.name, "parts" if parts else "fused", model.n_vertices, 1000 * sec,
                        leak(model, truth, joint_limbs=drawn.joint_limbs(model, frame)),
                        trunk_moved(model, truth)))
    for weights in ("shipped", "bone heat", "parts"):
        m, truth, sec = mannequin(weights)
        out.append(("mannequin", weights, m.n_vertices, 1000 * sec, leak(m, truth), trunk_moved(m, truth)))
    for s in seeds:
        out += photo_figure(s)
    data = shared_data() if data is None else data
    if (data / "drawings" / "char1" / "texture.png").exists():
        out += char1(data)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4, help="procedural figures")
    args = ap.parse_args(argv)
    load = os.getloadavg()
    print(f"{platform.node()} | {os.cpu_count()} cores | load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} | "
          f"python {platform.python_version()} | numpy {np.__version__}")
    print(f"{'character':22s} {'weights':>12s} {'n':>5s} {'ms':>7s} {'leak':>6s} {'n>0.05':>7s} "
          f"{'moved':>6s}  worst")
    for name, how, n, ms, lk, mv in rows(seeds=tuple(range(1, args.seeds + 1))):
        print(f"{name:22s} {how:>12s} {n:5d} {ms:7.0f} {lk['max']:6.3f} {lk['count']:7d} {mv:6.3f}  {lk['worst']}")
    print(f"leak: the largest weight a vertex takes from another limb's joints (target: none above "
          f"{LEAK_LIMIT}); vertices within {JOIN_RADIUS:.2f} of the height of a shoulder or hip are not measured.")


if __name__ == "__main__":
    main()
