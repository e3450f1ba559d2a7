"""Weights that follow the drawn parts (Monster Mash's layers): properties over generated figures."""
from __future__ import annotations

import warnings

import numpy as np
from hypothesis import given, settings, strategies as st

import creator_nb
from creator_nb.algorithms.rig.part_weights import allowed_joints, confine, part_joint_mask
from creator_nb.errors import RigWarning
from creator_nb.model.frame import Frame
from creator_nb.model.scene import Stroke
from creator_nb.pipelines.rig.rigging import human_skeleton, rig_model


def ellipse(c, r, angle_deg=0.0, n=72):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    a = np.radians(angle_deg)
    x, y = r[0] * np.cos(t), r[1] * np.sin(t)
    P = np.column_stack([c[0] + x * np.cos(a) - y * np.sin(a), c[1] + x * np.sin(a) + y * np.cos(a)])
    return np.vstack([P, P[:1]])


def arms_over_body(seed, side="front"):
    """A body with a head, both arms drawn over it (as parts on ``side``), legs as parts below."""
    rng = np.random.default_rng(seed)
    cx, cy = 300.0, 250.0
    bw, bh = rng.uniform(70, 110), rng.uniform(95, 125)
    hr = rng.uniform(40, 55)
    head = (cx, cy - bh - 0.8 * hr)
    strokes = [Stroke(ellipse((cx, cy), (bw, bh))), Stroke(ellipse(head, (hr, hr)))]
    placed = {"head": head, "neck": (cx, cy - 0.9 * bh), "pelvis": (cx, cy + 0.7 * bh)}
    part = 1
    for name, sgn in (("left", 1.0), ("right", -1.0)):
        sh = np.array([cx + sgn * bw * rng.uniform(0.5, 0.8), cy - bh * rng.uniform(0.5, 0.7)])
        ang = np.radians(rng.uniform(-35, 25))
        hand = sh + bh * rng.uniform(1.0, 1.25) * np.array([-sgn * 0.9 * np.sin(ang), np.cos(ang)])
        c = 0.5 * (sh + hand)
        a = np.degrees(np.arctan2(*(hand - sh)[::-1]))
        strokes.append(Stroke(ellipse(c, (0.5 * np.linalg.norm(hand - sh) + 14, rng.uniform(14, 20)), a),
                              part=part, side=side))
        placed[f"{name}_shoulder"] = tuple(sh + 0.12 * (hand - sh))
        placed[f"{name}_hand"] = tuple(hand - 0.12 * (hand - sh))
        top, foot = np.array([cx + sgn * 0.4 * bw, cy + 0.75 * bh]), np.array([cx + sgn * 0.45 * bw, cy + bh + 60])
        strokes.append(Stroke(ellipse(0.5 * (top + foot), (0.5 * np.linalg.norm(foot - top) + 10, 18),
                                      np.degrees(np.arctan2(*(foot - top)[::-1]))), part=part + 1))
        placed[f"{name}_foot"] = tuple(foot - [0, 6])
        part += 2
    return strokes, placed


def rigged(strokes, placed, by_part=True):
    model = creator_nb.from_strokes(strokes, target_vertices=1500)
    frame = Frame(tuple(model.meta["origin_px"]), float(model.meta["px_per_unit"]))
    z = 0.5 * (model.V[:, 2].min() + model.V[:, 2].max())
    world = {n: frame.to_world(np.array([[p[0], p[1], 0.0]]))[0] + [0, 0, z] for n, p in placed.items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RigWarning)
        sk = human_skeleton(world, model=model)
        rig_model(model, sk, by_part=by_part)
    return model


ARM = {"left": ("left_shoulder", "left_elbow", "left_hand"), "right": ("right_shoulder", "right_elbow", "right_hand")}


@settings(max_examples=4, deadline=None)
@given(seed=st.integers(0, 10_000), side=st.sampled_from(["front", "back"]))
def test_an_arm_drawn_over_the_body_moves_only_its_own_part(seed, side):
    strokes, placed = arms_over_body(seed, side)
    model = rigged(strokes, placed)
    names = list(model.skeleton.names)
    W = model.W
    assert np.allclose(W.sum(axis=1), 1.0) and (W >= 0).all()
    body = model.parts == 0
    for arm_part, limb in ((1, "left"), (3, "right")):
        cols = [names.index(n) for n in ARM[limb]]
        # the body carries none of the arm's weight, and the arm none of the legs', head's or other arm's
        assert W[body][:, cols].max() <= 0.05
        allowed = cols + [names.index("chest")]
        others = [j for j in range(len(names)) if j not in allowed]
        assert W[model.parts == arm_part][:, others].max() <= 0.05
        # and the arm does follow its bones: most of its vertices are carried mostly by them
        assert (W[model.parts == arm_part][:, cols].sum(axis=1) > 0.5).mean() > 0.5


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 40), k=st.integers(2, 8), seed=st.integers(0, 10_000))
def test_confined_rows_sum_to_one_and_stay_in_the_mask(n, k, seed):
    rng = np.random.default_rng(seed)
    W = rng.random((n, k))
    W /= W.sum(axis=1, keepdims=True)
    allowed = rng.random((n, k)) < 0.5
    allowed[np.arange(n), rng.integers(0, k, n)] = True
    out = confine(W, allowed)
    assert np.allclose(out.sum(axis=1), 1.0)
    assert (out[~allowed] == 0).all()
    assert (out >= 0).all()


def test_a_part_without_bones_follows_the_body_and_a_chain_root_blends_with_its_parent():
    # joints 0 (root, body) -> 1 -> 2 (part 1); part 2 has no joint
    P = np.array([-1, 0, 1])
    mask = part_joint_mask(np.array([0, 1, 2]), np.array([0, 1, 1]), P, body=0)
    assert mask[0].tolist() == [True, False, False]
    assert mask[1].tolist() == [True, True, True]          # its own joints and the root it hangs from
    assert mask[2].tolist() == mask[0].tolist()             # boneless: follows the body


def test_one_surface_is_not_masked():
    V = np.random.default_rng(0).random((20, 3))
    F = np.array([[0, 1, 2]])
    allowed, jp = allowed_joints(V, F, np.zeros(20, np.int64), np.eye(3), np.array([-1, 0, 1]))
    assert allowed.all() and (jp == 0).all()


def test_limb_chains_name_each_sides_chain_by_its_first_joint():
    from creator_nb.algorithms.rig.part_weights import limb_chains
    from creator_nb.algorithms.rig.human_template import JOINTS, PARENTS

    names = list(JOINTS)
    chains = limb_chains(names, PARENTS)
    for j, n in enumerate(names):
        if "left" in n or "right" in n:
            top = names[chains[j]]
            assert top.split("_")[0] == n.split("_")[0]           # the same side
            p = PARENTS[chains[j]]
            assert p < 0 or ("left" not in names[p] and "right" not in names[p])   # the chain's first joint
        else:
            assert chains[j] == -1
    assert limb_chains(["hips", "Arm.L", "Hand.L", "Arm.R"], [-1, 0, 1, 0]).tolist() == [-1, 1, 1, 3]


def _grid(x0, x1, y0, y1, step):
    xs, ys = np.arange(x0, x1 + 1e-9, step), np.arange(y0, y1 + 1e-9, step)
    X, Y = np.meshgrid(xs, ys)
    V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    nx = len(xs)
    F = []
    for r in range(len(ys) - 1):
        for c in range(nx - 1):
            a = r * nx + c
            F += [[a, a + 1, a + nx + 1], [a, a + nx + 1, a + nx]]
    return V, np.array(F, np.int64)


@settings(max_examples=12, deadline=None)
@given(st.floats(2.0, 6.0), st.floats(-1.0, 1.0))
def test_a_region_holding_an_arm_and_the_trunk_is_split_at_the_arm(arm_length, tilt):
    from creator_nb.algorithms.rig.part_weights import limb_chains, split_chains

    # one region: a torso [0, 4] x [0, 6] and an arm reaching right from it, as one surface
    Vt, Ft = _grid(0, 4, 0, 6, 0.5)
    Va, Fa = _grid(4.5, 4 + arm_length, 4 + tilt * 0.5, 5 + tilt * 0.5, 0.25)
    V = np.vstack([Vt, Va])
    F = np.vstack([Ft, Fa + len(Vt)])
    names = ["pelvis", "chest", "left_shoulder", "left_elbow", "left_hand"]
    J = np.array([[2, 0.5, 0], [2, 5, 0], [4.2, 4.5 + tilt * 0.5, 0],
                  [4 + arm_length / 2, 4.5 + tilt * 0.5, 0], [3.9 + arm_length, 4.5 + tilt * 0.5, 0]])
    P = np.array([-1, 0, 1, 2, 3])
    labels, split = split_chains(V, F, np.zeros(len(V), np.int64), J, P, limb_chains(names, P))
    assert list(split.values()) == [(0, 2)]
    new = next(iter(split))
    arm = np.arange(len(Vt), len(V))
    far_arm = arm[V[arm, 0] > 4.2 + 0.5]
    assert (labels[far_arm] == new).all()                     # the arm beyond its shoulder is the limb's
    assert (labels[np.flatnonzero(V[:, 0] < 3.5)] == 0).all()  # the torso keeps its part
    # weights then follow: the torso takes nothing from the arm's joints
    allowed, _ = allowed_joints(V, F, labels, J, P, body=0)
    assert not allowed[labels == 0][:, 2:].any()
    # a part that holds one limb only is not split
    again, more = split_chains(V, F, labels, J, P, limb_chains(names, P))
    assert not more and (again == labels).all()


def test_a_boneless_part_follows_the_part_of_its_nearest_bones():
    # body [0, 4] x [0, 6] (part 0), arm (part 1) with its bones, a hand (part 2) at the arm's end, no bone
    Vb, Fb = _grid(0, 4, 0, 6, 0.5)
    Va, Fa = _grid(4.5, 8, 4, 5, 0.25)
    Vh, Fh = _grid(8.2, 9.2, 3.8, 5.2, 0.2)
    V = np.vstack([Vb, Va, Vh])
    F = np.vstack([Fb, Fa + len(Vb), Fh + len(Vb) + len(Va)])
    labels = np.concatenate([np.zeros(len(Vb)), np.ones(len(Va)), np.full(len(Vh), 2)]).astype(np.int64)
    J = np.array([[2, 0.5, 0], [2, 5, 0], [4.6, 4.5, 0], [6.5, 4.5, 0], [8.6, 4.5, 0]])
    P = np.array([-1, 0, 1, 2, 3])
    allowed, joint_part = allowed_joints(V, F, labels, J, P, body=0)
    assert joint_part[2] == 1 and joint_part[3] == 1
    hand, arm = allowed[labels == 2], allowed[labels == 1]
    assert (hand == arm[0]).all()                     # the hand moves with the arm, not the body
