"""Rigging pipelines: sphere chains to skeletons, rig_model on models."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

import creator_nb
from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs
from creator_nb.algorithms.rig.sqem import SphereMesh
from creator_nb.errors import RigError, RigWarning
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.pipelines.rig.rigging import (  # noqa: I001
    joints_outside,
    auto_spheres,
    chains_to_skeleton,
    human_skeleton,
    rig_model,
    skeleton_to_world,
)
from creator_nb.model.scene import Model
from creator_nb.model.skeleton import Skeleton


def spheres(n=8):
    c = np.column_stack([np.arange(n, dtype=float), np.sin(np.arange(n)), np.zeros(n)])
    return SphereMesh(centers=c, radii=np.full(n, 0.2), edges=np.zeros((0, 2), np.int64),
                      vertex_sphere=np.zeros(0, np.int64))


def test_chains_become_a_tree_rooted_at_the_first_sphere():
    sm = spheres()
    s = chains_to_skeleton(sm, [[0, 1, 2, 3], [1, 4, 5], [7, 6, 2]], hang=False)  # the last one read backwards
    assert s.names == ["sphere0", "sphere1", "sphere2", "sphere3", "sphere4", "sphere5", "sphere6", "sphere7"]
    parent = {s.names[j]: (s.names[p] if p >= 0 else None) for j, p in enumerate(s.P)}
    assert parent == {"sphere0": None, "sphere1": "sphere0", "sphere2": "sphere1", "sphere3": "sphere2",
                      "sphere4": "sphere1", "sphere5": "sphere4", "sphere6": "sphere2", "sphere7": "sphere6"}
    np.testing.assert_array_equal(s.J, sm.centers[[0, 1, 2, 3, 4, 5, 6, 7]])
    assert s.kinds[0] == "root"


def test_chains_may_retrace_bones_and_branch_from_their_middle():
    s = chains_to_skeleton(spheres(), [[0, 1, 2], [0, 1, 3], [4, 2, 5]], hang=False)
    parent = {s.names[j]: (s.names[p] if p >= 0 else None) for j, p in enumerate(s.P)}
    assert parent == {"sphere0": None, "sphere1": "sphere0", "sphere2": "sphere1", "sphere3": "sphere1",
                      "sphere5": "sphere2", "sphere4": "sphere2"}


def test_chains_with_another_root():
    s = chains_to_skeleton(spheres(), [[0, 1, 2, 3], [1, 4]], root=2, hang=False)
    assert s.names[s.root] == "sphere2"
    parent = {s.names[j]: (s.names[p] if p >= 0 else None) for j, p in enumerate(s.P)}
    assert parent["sphere1"] == "sphere2" and parent["sphere0"] == "sphere1" and parent["sphere4"] == "sphere1"


@pytest.mark.parametrize("chains, words", [
    ([], "No bones"),
    ([[3]], "No bones"),
    ([[0, 1], [4, 5]], "does not touch"),
    ([[0, 1, 2], [2, 3, 0]], "loop"),
    ([[0, 1, 2], [0, 2]], "loop"),
    ([[0, 1, 1]], "twice"),
    ([[0, 99]], "only 8 spheres"),
])
def test_bad_chains(chains, words):
    with pytest.raises(RigError, match=words):
        chains_to_skeleton(spheres(), chains)


@pytest.fixture(scope="module")
def bear():
    return creator_nb.from_strokes(example_strokes("bear"))


def test_auto_rig_on_the_bear(bear):
    sm = auto_spheres(bear, 12)
    n = len(sm)
    assert 5 <= n <= 12                        # coincident spheres merge; each of the 5 parts keeps one
    assert not joints_outside(bear.V, bear.F, sm.centers).any() and (sm.radii > 0).all()
    # a chain along the sphere-mesh links from the lowest to the highest sphere
    import scipy.sparse as sp
    from scipy.sparse.csgraph import shortest_path
    A = sp.coo_matrix((np.ones(len(sm.edges)), tuple(sm.edges.T)), shape=(n, n))
    lo, hi = int(np.argmin(sm.centers[:, 1])), int(np.argmax(sm.centers[:, 1]))
    _, pred = shortest_path(A, directed=False, indices=lo, return_predecessors=True)
    chain, x = [hi], hi
    while x != lo:
        x = pred[x]
        chain.append(int(x))
    s = chains_to_skeleton(sm, [chain[::-1]])
    msgs = rig_model(bear, s)
    assert bear.skeleton is s and bear.pose.is_identity()
    assert bear.W.shape == (bear.n_vertices, s.k) and np.allclose(bear.W.sum(axis=1), 1)
    assert isinstance(msgs, list)


def test_rig_model_human_template_outside_allowed(bear):
    lo, hi = bear.V.min(axis=0), bear.V.max(axis=0)
    c = (lo + hi) / 2
    H = hi[1] - lo[1]
    placed = {"head": c + [0, 0.4 * H, 0], "neck": c + [0, 0.25 * H, 0], "pelvis": c - [0, 0.1 * H, 0],
              "left_shoulder": c + [0.2, 0.2 * H, 0], "right_shoulder": c + [-0.2, 0.2 * H, 0],
              "left_hand": c + [0.9, 0.1 * H, 0], "right_hand": c + [-0.9, 0.1 * H, 0],  # outside
              "left_foot": c + [0.25, -0.6 * H, 0], "right_foot": c + [-0.25, -0.6 * H, 0]}
    s = human_skeleton(placed)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RigWarning)
        rig_model(bear, s)
    assert bear.W.shape == (bear.n_vertices, 18)
    # posing moves the model: raise the left arm
    from scipy.spatial.transform import Rotation
    q = np.tile([0, 0, 0, 1.0], (18, 1))
    q[s.index("left_shoulder")] = Rotation.from_euler("z", 60, degrees=True).as_quat()
    R, t = forward_kinematics(s.J, s.P, q)
    U = lbs(bear.V, bear.W, R, t)
    moved = np.linalg.norm(U - bear.V, axis=1) > 0.05 * H
    assert moved.any() and (bear.V[moved, 0] > c[0]).mean() > 0.95  # only the left side (image right)


def test_rig_model_warns_about_joints_outside(bear):
    J = np.array([[0, -0.3, 0], [0, 0.3, 0], [3.0, 0.3, 0]])  # the last joint is well outside
    with pytest.warns(RigWarning, match="outside the model: 'joint2'"):
        msgs = rig_model(bear, Skeleton(J, np.array([-1, 0, 1])))
    assert any("outside" in m for m in msgs)


def test_rig_model_refuses_bad_input_and_keeps_the_model(bear):
    rig_model(bear, Skeleton(np.array([[0, -0.3, 0], [0, 0.3, 0.0]]), np.array([-1, 0])))
    W_before, sk_before = bear.W, bear.skeleton
    with pytest.raises(RigError, match="cycle"):
        rig_model(bear, (np.array([[0, 0, 0], [0, 1, 0], [1, 1, 0.0]]), np.array([-1, 2, 1])))
    with pytest.raises(RigError, match="another frame"):
        rig_model(bear, Skeleton(np.array([[300, 200, 0], [300, 100, 0.0]]), np.array([-1, 0])))
    assert bear.W is W_before and bear.skeleton is sk_before
    with pytest.raises(RigError, match="no mesh"):
        rig_model(Model(), Skeleton(np.array([[0, 0, 0], [0, 1, 0.0]]), np.array([-1, 0])))


def test_rig_model_on_islands_and_degenerate_triangles():
    a = trimesh.creation.capsule(height=2.0, radius=0.3, count=[16, 16])
    b = trimesh.creation.icosphere(subdivisions=2, radius=0.2)
    V = np.vstack([a.vertices, b.vertices + [2.0, 0, 0]])
    F = np.vstack([a.faces, b.faces + len(a.vertices), [[0, 0, 1]]])  # plus a degenerate triangle
    m = Model(V=V, F=F)
    s = Skeleton(np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]]), np.array([-1, 0, 1]))
    with pytest.warns(RigWarning, match="island 1"):
        rig_model(m, s)
    assert np.isfinite(m.W).all() and np.allclose(m.W.sum(axis=1), 1)


def test_skeleton_to_world_uses_the_model_frame(bear):
    J_px = np.array([[300.0, 250, 0], [300, 150, 0]])
    s = skeleton_to_world(Skeleton(J_px, np.array([-1, 0])), bear)
    frame = creator_nb.Frame(tuple(bear.meta["origin_px"]), float(bear.meta["px_per_unit"]))
    np.testing.assert_allclose(frame.to_pixels(s.J), J_px[:, :2])
    with pytest.raises(RigError, match="pixel frame"):
        skeleton_to_world(s, Model())


def _ellipse_stroke(c, r, n=80):
    from creator_nb.model.scene import Stroke

    t = np.linspace(0, 2 * np.pi, n + 1)
    return Stroke(np.column_stack([c[0] + r[0] * np.cos(t), c[1] + r[1] * np.sin(t)]), "#333333", 4)


@pytest.fixture(scope="module", params=[0, 1, 2])
def arms_beside(request):
    """A generated figure (seeded sizes and gaps) whose arms hang beside the body with a gap, joined
    to it at the shoulders; its torso vertices (inside the drawn body shrunk to 0.8, away from the
    arms) and the template skeleton placed on the drawn parts."""
    from creator_nb.pipelines.sketch.modeling import Frame

    rng = np.random.default_rng(request.param)
    bx, by = rng.uniform(60, 80), rng.uniform(100, 120)             # body radii
    hr = rng.uniform(45, 60)                                        # head radius
    ar = (rng.uniform(12, 18), rng.uniform(60, 80))                 # arm radii
    gap = rng.uniform(8, 20)                                        # between body and arm
    ax = 300 + bx + gap + ar[0]                                     # left arm's centre x
    sy = 280 - 0.6 * min(by, ar[1])                                 # shoulder height
    cx, cr = 0.5 * (300 + 0.5 * bx + ax), 0.5 * (ax - 300 - 0.5 * bx)  # a shoulder: body to arm centre
    shapes = [((300, 280), (bx, by)), ((300, 280 - by - hr + 10), (hr, 0.9 * hr)),
              ((ax, 280), ar), ((600 - ax, 280), ar),
              ((cx, sy), (cr, 14)), ((600 - cx, sy), (cr, 14)),
              ((300 - 0.45 * bx, 280 + by - 5), (30, 18)), ((300 + 0.45 * bx, 280 + by - 5), (30, 18))]
    model = creator_nb.from_strokes([_ellipse_stroke(c, r) for c, r in shapes])
    frame = Frame(tuple(model.meta["origin_px"]), float(model.meta["px_per_unit"]))
    X = frame.to_pixels(model.V)
    torso = ((X[:, 0] - 300) / (0.8 * bx)) ** 2 + ((X[:, 1] - 280) / (0.8 * by)) ** 2 < 1
    placed = {"head": (300, 280 - by - hr + 10), "neck": (300, 280 - by + 5), "pelvis": (300, 280 + 0.55 * by),
              "left_shoulder": (ax - 15, sy), "right_shoulder": (600 - ax + 15, sy),
              "left_hand": (ax, 280 + 0.8 * ar[1]), "right_hand": (600 - ax, 280 + 0.8 * ar[1]),
              "left_foot": (300 - 0.45 * bx, 280 + by), "right_foot": (300 + 0.45 * bx, 280 + by)}
    sk = skeleton_to_world(human_skeleton(placed), frame)
    sk.J = np.column_stack([sk.J[:, :2], np.full(sk.k, 0.5 * (model.V[:, 2].min() + model.V[:, 2].max()))])
    return model, torso, sk


def _arm_bleeding(model, torso, sk):
    """Fraction of torso vertices an arm bone dominates, and the most a torso vertex moves (in model
    heights) when the left arm turns 60 degrees at the shoulder."""
    from scipy.spatial.transform import Rotation

    arm = [sk.index(n) for n in ("left_shoulder", "left_elbow", "right_shoulder", "right_elbow")]
    dominated = np.isin(model.W.argmax(axis=1)[torso], arm).mean()
    q = np.tile([0, 0, 0, 1.0], (sk.k, 1))
    q[sk.index("left_shoulder")] = Rotation.from_euler("z", 60, degrees=True).as_quat()
    R, t = forward_kinematics(sk.J, sk.P, q)
    moved = np.linalg.norm(lbs(model.V, model.W, R, t) - model.V, axis=1)[torso].max() / np.ptp(model.V[:, 1])
    return dominated, moved


def test_an_arm_beside_the_body_does_not_drag_the_belly(arms_beside):
    model, torso, sk = arms_beside
    assert torso.sum() > 200
    rig_model(model, sk, visibility=False)     # nearest bone by distance alone reaches across the gap
    _, moved_blind = _arm_bleeding(model, torso, sk)
    rig_model(model, sk)                       # the default: Baran and Popovic's visibility test
    dominated, moved = _arm_bleeding(model, torso, sk)
    assert moved_blind > 0.02                  # blind, the belly moves more than a user accepts ...
    assert dominated < 0.01 and moved < 0.02 and moved < moved_blind / 4, (dominated, moved, moved_blind)
    # the arm itself still follows its bones
    arm = np.isin(model.W.argmax(axis=1), [sk.index("left_shoulder"), sk.index("left_elbow")])
    assert arm.sum() > 50


def _clicks(model, where):
    """Template joints where a person clicks, given as fractions of the model's half-extent."""
    from creator_nb.pipelines.rig.draft import mid_depth

    V = model.V
    c, h = (V.max(0) + V.min(0)) / 2, (V.max(0) - V.min(0)) / 2
    out = {}
    for n, (fx, fy) in where.items():
        p = np.array([c[0] + fx * h[0], c[1] + fy * h[1]])
        z = mid_depth(V, p, model.parts)          # as the Rig step does: half-way through the part clicked
        out[n] = (p[0], p[1], c[2] if z is None else z)
    return out


BEAR_CLICKS = {"head": (0.0, 0.75), "neck": (0.0, 0.35), "pelvis": (0.0, -0.35),
               "left_shoulder": (0.4, 0.2), "right_shoulder": (-0.4, 0.2),
               "left_hand": (0.8, -0.1), "right_hand": (-0.8, -0.1),
               "left_foot": (0.45, -0.85), "right_foot": (-0.45, -0.85)}


def test_template_joints_inferred_outside_the_model_are_pulled_inside(bear):
    import igl

    placed = _clicks(bear, BEAR_CLICKS)   # the head high on the head: the template's head top is above it
    with warnings.catch_warnings():
        warnings.simplefilter("error", RigWarning)
        s = human_skeleton(placed, model=bear)
    wn = igl.fast_winding_number(bear.V, bear.F, s.J)
    assert (np.abs(wn) > 0.5).all(), [n for n, w in zip(s.names, wn) if abs(w) <= 0.5]
    top, head = s.J[s.index("head_top")], s.J[s.index("head")]
    assert top[1] > head[1] and abs(top[0] - head[0]) < 1e-6     # still straight above the head
    # the two hips are the legs' own, not both on the pelvis
    H = np.ptp(bear.V[:, 1])
    pelvis = s.J[s.index("pelvis")]
    lh, rh = s.J[s.index("left_hip")], s.J[s.index("right_hip")]
    assert np.linalg.norm(lh - rh) > 0.05 * H and lh[0] > pelvis[0] > rh[0]


def test_a_joint_placed_outside_the_model_is_named_in_a_warning(bear):
    placed = _clicks(bear, dict(BEAR_CLICKS, left_foot=(0.6, -1.4)))   # below the bear
    with pytest.warns(RigWarning, match="'left_foot' is placed outside the model") as caught:
        s = human_skeleton(placed, model=bear)
    np.testing.assert_allclose(s.J[s.index("left_foot"), :2], placed["left_foot"][:2])  # left where placed
    assert all("left_foot" in str(w.message) for w in caught)


@pytest.mark.parametrize("seed", [7, 11])
def test_the_bears_arm_leaves_its_belly_alone(seed):
    """The built-in bear (arms drawn against the body, any wobble): posing an arm barely moves the
    drawn belly. The belly and the arm are the vertices inside their own strokes."""
    from matplotlib.path import Path as Outline

    from creator_nb.pipelines.sketch.modeling import Frame

    strokes = example_strokes("bear", seed=seed)
    bear = creator_nb.from_strokes(strokes)
    frame = Frame(tuple(bear.meta["origin_px"]), float(bear.meta["px_per_unit"]))
    X = frame.to_pixels(bear.V)
    outlines = [s for s in strokes if s.tool != "fill"]
    body, left_arm, belly_stroke = outlines[0], outlines[5], outlines[8]     # as the example draws them
    belly = Outline(belly_stroke.points).contains_points(X)
    arm_side = Outline(left_arm.points).contains_points(X) & ~Outline(body.points).contains_points(X)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RigWarning)
        sk = human_skeleton(_clicks(bear, BEAR_CLICKS), model=bear)
    arm = [sk.index(n) for n in ("left_shoulder", "left_elbow", "right_shoulder", "right_elbow")]
    rig_model(bear, sk, visibility=False, in_plane=False)   # as before: 3-D distances, no visibility test
    before = bear.W[belly][:, arm].sum(axis=1).mean()
    _, moved_before = _arm_bleeding(bear, belly, sk)
    rig_model(bear, sk)
    after = bear.W[belly][:, arm].sum(axis=1).mean()
    dominated, moved = _arm_bleeding(bear, belly, sk)
    assert belly.sum() > 50 and arm_side.sum() > 50
    assert before > 0.2 and after < 0.1 and dominated < 0.05
    assert moved < 0.75 * moved_before
    # the arm still moves: the part of it outside the body follows the shoulder
    assert (bear.W[arm_side][:, [sk.index("left_shoulder"), sk.index("left_elbow")]].sum(axis=1) > 0.5).mean() > 0.8


def test_in_plane_distances_are_the_default_for_drawn_models_only(bear):
    from creator_nb.pipelines.rig.rigging import drawing_depth_axis

    assert drawing_depth_axis(bear) == (0.0, 0.0, 1.0)
    assert drawing_depth_axis(Model(V=bear.V, F=bear.F)) is None
