"""MagicToon's human template: 18 joints from 9, elbows and knees on the medial axis."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import yaml
from hypothesis import given, settings, strategies as st

from creator_nb import human_skeleton
from creator_nb.algorithms.rig.human_template import (
    JOINTS, LIMB_JOINTS, PLACED, RULES, pull_inside, refine_on_mask, template_joints,
)
from creator_nb.errors import RigError, RigWarning
from creator_nb.model.skeleton import Skeleton


def thick_polyline(mask, pts, radius):
    """Draw a thick polyline into a bool mask (in place)."""
    h, w = mask.shape
    yy, xx = np.mgrid[0:h, 0:w]
    for a, b in zip(pts[:-1], pts[1:]):
        a, b = np.asarray(a, float), np.asarray(b, float)
        ab = b - a
        t = np.clip(((xx - a[0]) * ab[0] + (yy - a[1]) * ab[1]) / (ab @ ab), 0, 1)
        d = np.hypot(xx - (a[0] + t * ab[0]), yy - (a[1] + t * ab[1]))
        mask |= d <= radius


def figure(elbow_angle=90.0, knee_bend=40.0, seed=0):
    """A stick figure facing the viewer (its left on the image's right) with bent limbs.

    Returns the mask, the nine placed joints and the true elbows and knees (pixels).
    """
    rng = np.random.default_rng(seed)
    mask = np.zeros((600, 500), bool)
    pelvis, neck, head = np.array([250, 340.0]), np.array([250, 160.0]), np.array([250, 110.0])
    thick_polyline(mask, [pelvis, neck], 45)
    yy, xx = np.mgrid[0:600, 0:500]
    mask |= np.hypot(xx - head[0], yy - head[1]) < 45
    truth, placed = {}, {"head": head, "neck": neck, "pelvis": pelvis}
    for side, sx in (("left", 1), ("right", -1)):
        sh = np.array([250 + sx * 55, 185.0])
        # upper arm goes out and down; the forearm turns by elbow_angle
        a0 = np.deg2rad(20 + rng.uniform(-5, 5))
        up = np.array([sx * np.cos(a0), np.sin(a0)])
        el = sh + 100 * up
        a1 = a0 - sx * 0 + np.deg2rad(elbow_angle) * (-1)
        fore = np.array([sx * np.cos(a1), np.sin(a1)])
        ha = el + 95 * fore
        thick_polyline(mask, [sh, el, ha], 14)
        hip = np.array([250 + sx * 30, 350.0])
        kn = hip + 110 * np.array([sx * np.sin(np.deg2rad(knee_bend)), np.cos(np.deg2rad(knee_bend))])
        ft = kn + 110 * np.array([-sx * np.sin(np.deg2rad(knee_bend * 0.3)), 1.0]) / np.hypot(np.sin(np.deg2rad(knee_bend * 0.3)), 1)
        thick_polyline(mask, [hip, kn, ft], 18)
        placed.update({f"{side}_shoulder": sh, f"{side}_hand": ha, f"{side}_foot": ft})
        truth.update({f"{side}_elbow": el, f"{side}_knee": kn})
    return mask, placed, truth


def height(mask):
    ys = np.flatnonzero(mask.any(axis=1))
    return ys.max() - ys.min()


def test_eighteen_joints_in_template_order():
    mask, placed, _ = figure()
    s = human_skeleton(placed)
    assert isinstance(s, Skeleton) and s.k == 18 and len(s.bones()) == 17
    assert s.names == list(JOINTS)
    for n in ("left_elbow", "right_elbow", "left_knee", "right_knee", "left_hip", "right_hip"):
        assert n in s.names
    for n in PLACED:  # placed joints stay where they were put
        np.testing.assert_array_equal(s.J[s.index(n), :2], placed[n])
    assert (s.J[:, 2] == 0).all()
    assert s.names[s.root] == "pelvis"


def test_the_formula_is_applied_recursively():
    mask, placed, _ = figure()
    pts = {k: np.append(v, 0.0) for k, v in placed.items()}
    J = template_joints(pts)
    ix = {n: i for i, n in enumerate(JOINTS)}
    # knee depends on the hip, itself inferred: J = Js + r1 (Je - Js) + r2 |Je - Js| D
    s, e, r1, r2, _ = RULES["left_knee"]
    np.testing.assert_allclose(J[ix["left_knee"]], J[ix[s]] + r1 * (J[ix[e]] - J[ix[s]]))
    torso = np.linalg.norm(pts["neck"] - pts["pelvis"])
    left = J[ix["left_hip"]] - pts["pelvis"]
    assert np.isclose(np.linalg.norm(left), RULES["left_hip"][3] * torso)
    assert left[0] > 0  # the character's left is the image's right when it faces us


@settings(max_examples=6, deadline=None)
@given(angle=st.floats(60, 110), seed=st.integers(0, 100))
def test_a_bent_arm_gets_its_elbow_on_the_bend(angle, seed):
    mask, placed, truth = figure(elbow_angle=angle, seed=seed)
    H = height(mask)
    plain = human_skeleton(placed)
    snapped = human_skeleton(placed, mask=mask)
    for side in ("left", "right"):
        n = f"{side}_elbow"
        err = np.linalg.norm(snapped.J[snapped.index(n), :2] - truth[n]) / H
        err_plain = np.linalg.norm(plain.J[plain.index(n), :2] - truth[n]) / H
        assert err < 0.025, (n, err)
        assert err < err_plain


@settings(max_examples=4, deadline=None)
@given(angle=st.floats(60, 110), knee=st.floats(10, 50), seed=st.integers(0, 100),
       pick=st.sets(st.sampled_from(LIMB_JOINTS)), pad=st.integers(3, 12))
def test_refining_some_limbs_or_a_crop_moves_those_joints_as_refining_all(angle, knee, seed, pick, pad):
    # one path per limb, each limb on its own: asking for fewer (or a crop of the figure with a
    # background margin, as a part drawn on its own is refined) gives the same joints
    mask, placed, _ = figure(elbow_angle=angle, knee_bend=knee, seed=seed)
    J = template_joints(placed)
    full, _ = refine_on_mask(J, mask)
    some, _ = refine_on_mask(J, mask, joints=pick)
    ix = [JOINTS.index(n) for n in pick]
    rest = [i for i in range(len(JOINTS)) if i not in ix]
    np.testing.assert_array_equal(some[ix], full[ix])
    np.testing.assert_array_equal(some[rest], J[rest])
    ys, xs = np.nonzero(mask)
    x0, y0 = max(min(xs.min(), J[:, 0].min()) - pad, 0), max(min(ys.min(), J[:, 1].min()) - pad, 0)
    shift = np.array([int(x0), int(y0), 0.0])
    crop, _ = refine_on_mask(J - shift, mask[int(y0):, int(x0):])
    np.testing.assert_allclose(crop[ix] + shift, full[ix], atol=1e-9)


def test_knees_and_hips_go_onto_the_legs():
    mask, placed, truth = figure(knee_bend=45)
    H = height(mask)
    s = human_skeleton(placed, mask=mask)
    for side in ("left", "right"):
        kn = s.J[s.index(f"{side}_knee"), :2]
        assert np.linalg.norm(kn - truth[f"{side}_knee"]) / H < 0.035
        hip = s.J[s.index(f"{side}_hip"), :2].round().astype(int)
        assert mask[hip[1], hip[0]]


def test_joints_may_lie_outside_the_shape_with_a_warning_naming_them():
    mask, placed, _ = figure()
    placed = dict(placed, left_foot=np.array([480.0, 590.0]))  # off the drawing's leg
    with pytest.warns(RigWarning) as caught:
        s = human_skeleton(placed, mask=mask)
    np.testing.assert_array_equal(s.J[s.index("left_foot"), :2], [480, 590])
    text = " ".join(str(w.message) for w in caught)
    assert "'left_foot' is placed outside the drawing" in text


def _inside(mask, p):
    x, y = int(round(p[0])), int(round(p[1]))
    return 0 <= x < mask.shape[1] and 0 <= y < mask.shape[0] and bool(mask[y, x])


def test_a_head_top_above_a_round_head_is_pulled_inside_along_the_neck():
    mask, placed, _ = figure()
    # the head placed near the top of the head: the template's head top (as far above the head
    # as the neck is below it) lands far above the drawing
    placed = dict(placed, head=np.array([250.0, 80.0]))
    J = template_joints({k: np.array([*v, 0.0]) for k, v in placed.items()})
    top = JOINTS.index("head_top")
    assert not _inside(mask, J[top])
    with warnings.catch_warnings():
        warnings.simplefilter("error", RigWarning)   # pulled inside: nothing to warn about
        s = human_skeleton(placed, mask=mask)
    ht = s.J[s.index("head_top"), :2]
    assert _inside(mask, ht)
    assert abs(ht[0] - 250) < 1.0 and ht[1] < 80              # still straight above the head
    assert 65 < ht[1] <= 65 + 4                               # just inside the head's outline (y = 110 - 45)


def test_an_inferred_joint_outside_because_its_placed_joint_is_is_named():
    mask, placed, _ = figure()
    placed = dict(placed, left_foot=np.array([495.0, 598.0]), left_hand=np.array([499.0, 120.0]))
    J, report = pull_inside(template_joints({k: np.array([*v, 0.0]) for k, v in placed.items()}), mask)
    assert report["left_foot"] == ("placed", ()) and report["left_hand"] == ("placed", ())
    for name, (kind, why) in report.items():
        assert kind in ("placed", "outside", "pulled")
        if kind == "outside":
            assert set(why) <= {"left_foot", "left_hand"} and why
    assert any(kind == "outside" for kind, _ in report.values())   # the elbow and knee follow them out
    # the skeleton: the elbow and knee are refined onto the medial path first; whatever is still
    # outside is named, with the placed joint responsible
    with pytest.warns(RigWarning, match="'left_hand', 'left_foot' are placed outside the drawing") as caught:
        s = human_skeleton(placed, mask=mask)
    text = " ".join(str(w.message) for w in caught)
    for name in set(JOINTS) - set(PLACED):
        assert _inside(mask, s.J[s.index(name)]) or f"{name!r} lies outside the drawing because" in text


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000))
def test_every_inferred_joint_ends_inside_or_is_reported(seed):
    """Placements jittered inside the figure: every inferred joint is inside the mask, or named."""
    mask, placed, _ = figure(seed=seed % 7)
    rng = np.random.default_rng(seed)
    ys, xs = np.nonzero(mask)
    jittered = {}
    for name, p in placed.items():
        q = p + rng.normal(0, 25, 2)
        if not _inside(mask, q):   # keep placed joints inside: snap to the nearest mask pixel
            i = np.argmin((xs - q[0]) ** 2 + (ys - q[1]) ** 2)
            q = np.array([xs[i], ys[i]], float)
        jittered[name] = q
    J0 = template_joints({k: np.array([*v, 0.0]) for k, v in jittered.items()})
    try:
        J, report = pull_inside(J0, mask)
    except RigError:
        return
    for i, name in enumerate(JOINTS):
        if name in PLACED:
            np.testing.assert_array_equal(J[i], J0[i])
        else:
            assert _inside(mask, J[i]) or report.get(name, ("",))[0] == "outside", name


def test_eight_of_nine_joints_names_the_missing_one():
    _, placed, _ = figure()
    del placed["right_hand"]
    with pytest.raises(RigError, match="right_hand is not placed") as info:
        human_skeleton(placed)
    assert "8 of 9" in str(info.value)


@pytest.mark.parametrize("bad, words", [
    ({"left_sholder": (1, 2)}, "Unknown template joint 'left_sholder'"),
    ({"head": (1, 2, 3)}, "coordinates"),
    ({"head": (np.nan, 2)}, "finite"),
    ({"head": "top"}, "point"),
])
def test_bad_placements(bad, words):
    _, placed, _ = figure()
    placed = dict(placed, **bad)
    with pytest.raises(RigError, match=words):
        human_skeleton(placed)


def test_coincident_joints_are_refused():
    _, placed, _ = figure()
    placed["left_hand"] = placed["left_shoulder"]
    with pytest.raises(RigError, match="zero length"):
        human_skeleton(placed)


def test_swapped_sides_warn():
    _, placed, _ = figure()
    swapped = dict(placed)
    for a in ("shoulder", "hand", "foot"):
        swapped[f"left_{a}"], swapped[f"right_{a}"] = placed[f"right_{a}"], placed[f"left_{a}"]
    with pytest.warns(RigWarning, match="own left"):
        human_skeleton(swapped)


def test_model_points_with_a_model():
    """(x, y, z) joints on a model: snapped joints sit on the bend and inside the model's depth."""
    import creator_nb
    mask, placed, truth = figure(elbow_angle=90)
    from skimage import measure
    loop = max(measure.find_contours(mask.astype(float), 0.5), key=len)[:, ::-1]
    model = creator_nb.from_strokes([loop[::4]], target_vertices=2500)
    frame = creator_nb.Frame(tuple(model.meta["origin_px"]), float(model.meta["px_per_unit"]))
    to3 = {k: frame.to_world(np.array([[v[0], v[1], 0.0]]))[0] for k, v in placed.items()}
    s = human_skeleton(to3, model=model)
    el = s.J[s.index("left_elbow")]
    true_el = frame.to_world(np.array([[*truth["left_elbow"], 0.0]]))[0]
    H = np.ptp(model.V[:, 1])
    assert np.linalg.norm(el[:2] - true_el[:2]) / H < 0.04
    assert model.V[:, 2].min() < el[2] < model.V[:, 2].max()


def test_char1_annotations(shared_data, capsys):
    """Inferred elbows/knees/hips against AnimatedDrawings' annotated joints (% of figure height)."""
    from skimage.io import imread
    cfg = yaml.safe_load((shared_data / "drawings" / "char1" / "char_cfg.yaml").read_text())
    loc = {j["name"]: np.array(j["loc"], float) for j in cfg["skeleton"]}
    mask = imread(shared_data / "drawings" / "char1" / "mask.png") > 0
    placed = dict(head=loc["neck"] + 0.5 * (loc["neck"] - loc["torso"]), neck=loc["neck"], pelvis=loc["hip"],
                  **{f"{s}_{a}": loc[f"{s}_{a}"] for s in ("left", "right") for a in ("shoulder", "hand", "foot")})
    H = height(mask)
    names = ["left_elbow", "right_elbow", "left_knee", "right_knee", "left_hip", "right_hip"]
    for m in (None, mask):
        s = human_skeleton(placed, mask=m)
        err = {n: np.linalg.norm(s.J[s.index(n), :2] - loc[n]) / H * 100 for n in names}
        with capsys.disabled():
            print(f"\nchar1 {'with' if m is not None else 'without'} mask, error in % of figure height: "
                  + ", ".join(f"{n} {e:.1f}" for n, e in err.items()))
        assert max(err.values()) < 5.0


def skirt_figure(skirt_width, skirt_length, leg_gap, seed=0):
    """A figure in a skirt (a trapezoid from the waist), legs below it; mask, placed joints, pelvis."""
    from skimage.draw import polygon
    rng = np.random.default_rng(seed)
    mask = np.zeros((640, 500), bool)
    pelvis, neck, head = np.array([250, 330.0]), np.array([250, 160.0]), np.array([250, 110.0])
    thick_polyline(mask, [pelvis, neck], 40)
    yy, xx = np.mgrid[0:640, 0:500]
    mask |= np.hypot(xx - head[0], yy - head[1]) < 45
    top, bottom = pelvis[1] - 20, pelvis[1] + skirt_length
    rr, cc = polygon([top, top, bottom, bottom], [210, 290, 250 + skirt_width, 250 - skirt_width], mask.shape)
    mask[rr, cc] = True
    placed = {"head": head, "neck": neck, "pelvis": pelvis}
    for side, sx in (("left", 1), ("right", -1)):
        sh = np.array([250 + sx * 50, 180.0])
        ha = sh + [sx * 40, 150 + rng.uniform(-10, 10)]
        thick_polyline(mask, [sh, ha], 12)
        ft = np.array([250 + sx * leg_gap, 600.0])
        thick_polyline(mask, [np.array([250 + sx * leg_gap, bottom - 5]), ft], 12)
        placed.update({f"{side}_shoulder": sh, f"{side}_hand": ha, f"{side}_foot": ft})
    return mask, placed, pelvis


@settings(max_examples=12, deadline=None)
@given(skirt_width=st.floats(60, 180), skirt_length=st.floats(90, 200), leg_gap=st.floats(15, 60),
       seed=st.integers(0, 1000))
def test_hips_sit_at_the_pelvis_height_beside_it_on_a_figure_in_a_skirt(skirt_width, skirt_length, leg_gap, seed):
    mask, placed, pelvis = skirt_figure(skirt_width, skirt_length, leg_gap, seed)
    H = height(mask)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RigWarning)
        s = human_skeleton(placed, mask=mask)
    for side, sx in (("left", 1), ("right", -1)):
        hip = s.J[s.index(f"{side}_hip"), :2]
        assert abs(hip[1] - pelvis[1]) / H < 0.02, (side, hip, pelvis)       # at the pelvis' height
        assert sx * (hip[0] - pelvis[0]) > 0                                 # beside it, on its side
        assert mask[int(round(hip[1])), int(round(hip[0]))]


def test_char1_hips_at_the_annotated_height(shared_data):
    from skimage.io import imread
    cfg = yaml.safe_load((shared_data / "drawings" / "char1" / "char_cfg.yaml").read_text())
    loc = {j["name"]: np.array(j["loc"], float) for j in cfg["skeleton"]}
    mask = imread(shared_data / "drawings" / "char1" / "mask.png") > 0
    placed = dict(head=loc["neck"] + 0.5 * (loc["neck"] - loc["torso"]), neck=loc["neck"], pelvis=loc["hip"],
                  **{f"{s}_{a}": loc[f"{s}_{a}"] for s in ("left", "right") for a in ("shoulder", "hand", "foot")})
    H = height(mask)
    s = human_skeleton(placed, mask=mask)
    for side in ("left", "right"):
        assert abs(s.J[s.index(f"{side}_hip"), 1] - loc[f"{side}_hip"][1]) / H < 0.03
