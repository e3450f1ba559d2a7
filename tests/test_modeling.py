"""Properties of the whole modeling pipeline (CREATOR's 2D-to-3D system)."""
from pathlib import Path
import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings, strategies as st
from shapely.geometry import Point, Polygon

import creator_nb
from creator_nb.errors import CreatorError, ModelingError, SketchError
from creator_nb.pipelines.sketch.examples import example_strokes, star
from creator_nb.pipelines.sketch.modeling import Frame, STEPS, model_from_loops
from tests.conftest import circle


def blob(rng, cx=300, cy=220, r=110, n=140, k=3):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    amp = rng.uniform(0, 0.25, k)
    ph = rng.uniform(0, 2 * np.pi, k)
    rr = r * (1 + sum(a * np.sin((j + 2) * t + p) for j, (a, p) in enumerate(zip(amp, ph))) / k)
    return np.column_stack([cx + rr * np.cos(t), cy + rr * np.sin(t)])


def check_closed_manifold(model):
    tm = trimesh.Trimesh(model.V, model.F, process=False)
    assert tm.is_watertight, "not closed"
    assert tm.is_winding_consistent, "inconsistent orientation"
    assert tm.volume > 0, "normals point inwards"
    # no non-manifold edges: every edge is used by exactly two faces
    E = np.sort(np.concatenate([model.F[:, [0, 1]], model.F[:, [1, 2]], model.F[:, [2, 0]]]), axis=1)
    _, cnt = np.unique(E, axis=0, return_counts=True)
    assert (cnt == 2).all()
    # no unused vertices, no degenerate triangles
    assert len(np.unique(model.F)) == len(model.V)
    assert (tm.area_faces > 0).all()
    return tm


def silhouette_error(model, outline):
    """Largest distance (px) between the model's projected rim and the drawn outline."""
    frame = Frame(tuple(model.meta["origin_px"]), model.meta["px_per_unit"])
    P = frame.to_pixels(model.V)
    poly = Polygon(outline)
    rim = P[model.meta["boundary"]]
    d_rim = max(poly.exterior.distance(Point(p)) for p in rim[:: max(1, len(rim) // 200)])
    outside = [poly.exterior.distance(Point(p)) for p in P[:: max(1, len(P) // 400)] if not poly.contains(Point(p))]
    return d_rim, max(outside, default=0.0)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 100_000), st.sampled_from(["blob", "star"]))
def test_generated_shapes_give_closed_manifolds_matching_the_outline(seed, kind):
    rng = np.random.default_rng(seed)
    if kind == "blob":
        outline = blob(rng)
    else:
        outline = star(300, 220, rng.uniform(120, 180), rng.uniform(50, 100), points=int(rng.integers(4, 8)))
        outline = np.vstack([outline, outline[:1]])
    model = creator_nb.from_strokes([outline], target_vertices=1500)
    check_closed_manifold(model)
    d_rim, d_out = silhouette_error(model, outline)
    assert d_rim < 2.0          # the rim sits on the drawn outline (smoothing of the stroke ~1 px)
    assert d_out < 2.0          # nothing sticks out of the silhouette


def test_volume_of_a_disc_is_a_ball_and_the_back_mirrors_the_front():
    R = 100.0
    model = creator_nb.from_strokes([circle(300, 220, R, 240)], target_vertices=4000, smooth_iterations=0)
    tm = check_closed_manifold(model)
    s = model.meta["px_per_unit"]
    ball = 4 / 3 * np.pi * (R / s) ** 3
    assert tm.volume == pytest.approx(ball, rel=0.05)
    z = model.V[:, 2]
    assert z.max() == pytest.approx(-z.min(), rel=1e-9)
    assert z.max() * s == pytest.approx(R, rel=0.05)


def test_smoothing_does_not_shrink_the_silhouette_or_volume_much():
    outline = star(300, 220, 170, 80)
    raw = creator_nb.from_strokes([outline], target_vertices=3000, smooth_iterations=0)
    smooth = creator_nb.from_strokes([outline], target_vertices=3000, smooth_iterations=10)
    v0 = trimesh.Trimesh(raw.V, raw.F).volume
    v1 = trimesh.Trimesh(smooth.V, smooth.F).volume
    assert abs(v1 - v0) / v0 < 0.05
    rim = smooth.meta["boundary"]
    assert np.allclose(raw.V[rim], smooth.V[rim])


@pytest.mark.parametrize("target", [1000, 3000, 10000])
def test_target_vertices_is_roughly_met(target):
    model = creator_nb.from_strokes(example_strokes("fish"), target_vertices=target)
    assert 0.7 * target < model.n_vertices < 1.4 * target


def test_linear_and_global_inflation_modes():
    outline = circle(300, 220, 100, 200)
    lin = creator_nb.from_strokes([outline], inflation="linear", smooth_iterations=0)
    cir = creator_nb.from_strokes([outline], inflation="circular-global", smooth_iterations=0)
    assert lin.V[:, 2].max() == pytest.approx(cir.V[:, 2].max(), rel=0.05)   # both peak at Dmax
    assert trimesh.Trimesh(lin.V, lin.F).volume < 0.6 * trimesh.Trimesh(cir.V, cir.F).volume  # a cone vs a ball
    with pytest.raises(ModelingError):
        creator_nb.from_strokes([outline], inflation="balloon")


def test_texture_is_the_drawing_cropped_and_uvs_index_it():
    strokes = example_strokes("fish")
    stages = {}
    model = creator_nb.from_strokes(strokes, canvas_size=(600, 450), stages=stages)
    assert model.texture.dtype == np.uint8 and model.texture.shape[2] == 4
    x0, y0, x1, y1 = model.meta["texture_rect"]
    assert model.texture.shape[:2] == (y1 - y0, x1 - x0)
    assert (model.UV >= -1e-9).all() and (model.UV <= 1 + 1e-9).all()
    # the colour under a front vertex near the body's centre is the orange fill
    frame = Frame(tuple(model.meta["origin_px"]), model.meta["px_per_unit"])
    P = frame.to_pixels(model.V)
    i = int(np.argmin(np.linalg.norm(P - [280, 225], axis=1)))
    h, w = model.texture.shape[:2]
    u, v = model.UV[i]
    rgb = model.texture[int((1 - v) * h), int(u * w), :3]
    assert tuple(rgb) == (0xF4, 0xA2, 0x61)
    # back and front copies of a vertex share UVs (the back is vertices n.. copied from the interior)
    n = len(stages["V2s"])
    assert np.array_equal(model.UV[n:], model.UV[:n][~stages["is_bs"]])
    assert model.meta["timings"].keys() >= set(STEPS)


def test_progress_reports_every_step_in_order():
    seen = []
    creator_nb.from_strokes([circle()], progress=lambda f, step: seen.append((round(f, 3), step)))
    assert [s for _, s in seen] == list(STEPS)
    assert [f for f, _ in seen] == sorted(f for f, _ in seen) and seen[-1][0] == 1.0


def test_regions_share_a_frame():
    a, b = circle(200, 200, 60), circle(420, 200, 60)
    frame = Frame.fit(np.vstack([a, b]))
    ma = model_from_loops([a], frame=frame)
    mb = model_from_loops([b], frame=frame)
    assert ma.V[:, 0].mean() < 0 < mb.V[:, 0].mean()
    assert np.allclose(frame.to_pixels(ma.V)[ma.meta["boundary"]].mean(0), [200, 200], atol=2)


def test_holes_make_a_torus():
    model = creator_nb.from_strokes([circle(300, 220, 120, 200), circle(300, 220, 45, 120)], holes=True,
                                    target_vertices=3000)
    tm = check_closed_manifold(model)
    assert tm.euler_number == 0     # genus one


def test_narrow_waist_stays_manifold():
    # two discs joined by a neck a few triangles wide: chords across the neck must be split
    a, b = circle(200, 220, 90, 200), circle(400, 220, 90, 200)
    neck = np.array([[200, 214], [400, 214], [400, 226], [200, 226]], float)
    neck = np.vstack([np.linspace(neck[i], neck[(i + 1) % 4], 40, endpoint=False) for i in range(4)])
    model = creator_nb.from_strokes([a, neck, b], target_vertices=1500)
    check_closed_manifold(model)


def test_parts_only_when_allowed():
    with pytest.raises(SketchError):
        creator_nb.from_strokes([circle(150, 200, 60), circle(450, 200, 60)])
    model = creator_nb.from_strokes([circle(150, 200, 60), circle(450, 200, 60)], allow_parts=True)
    tm = check_closed_manifold(model)
    assert len(tm.split(only_watertight=False)) == 2


@pytest.mark.parametrize("strokes", [
    [], [[]], [np.array([[1.0, 2.0]])], [np.full((5, 2), np.nan)],
    [np.column_stack([np.arange(50.0), np.arange(50.0)])],
])
def test_bad_input_raises_creator_errors_only(strokes):
    with pytest.raises(CreatorError) as info:
        creator_nb.from_strokes(strokes)
    assert info.value.hint


def test_input_strokes_are_not_modified():
    s = circle()
    before = s.copy()
    creator_nb.from_strokes([s])
    assert np.array_equal(s, before)


REFERENCE = Path(__file__).parent / "data" / "modeling_reference_0.1.npz"


@pytest.mark.parametrize("name", ["bear", "star"])
@pytest.mark.parametrize("inflation", ["circular", "linear"])
def test_models_match_the_first_release_within_a_tolerance(name, inflation):
    # tests/data/modeling_reference_0.1.npz: the models the code before the speed-ups made
    # (1.5k-vertex targets, float32); a faster pipeline must build the same shapes
    from scipy.spatial import cKDTree
    ref = np.load(REFERENCE)
    V0, F0 = ref[f"{name}_{inflation}_V"].astype(float), ref[f"{name}_{inflation}_F"]
    strokes = example_strokes(name, parts=False) if name == "bear" else example_strokes(name)  # one outline, as then
    m = creator_nb.from_strokes(strokes, target_vertices=1500, inflation=inflation)
    size = float(np.ptp(V0, axis=0).max())
    vol = lambda V, F: trimesh.Trimesh(V, F, process=False).volume  # noqa: E731
    assert abs(vol(m.V, m.F) - vol(V0, F0)) <= 0.005 * abs(vol(V0, F0))
    d1, _ = cKDTree(V0).query(m.V)
    d2, _ = cKDTree(m.V).query(V0)
    assert max(d1.max(), d2.max()) <= 0.01 * size
    if len(m.V) == len(V0) and m.F.shape == F0.shape:   # the same mesh: the same vertices
        assert np.abs(m.V - V0).max() <= 1e-5 * size


def _drawing(rng, width, fill):
    from creator_nb.model.scene import Stroke
    t = np.linspace(0, 2 * np.pi, 150, endpoint=False)
    k = int(rng.integers(2, 6))
    rr = 130 * (1 + 0.25 * np.sin(k * t + rng.uniform(0, 6)))
    P = np.column_stack([300 + rr * np.cos(t), 230 + 0.8 * rr * np.sin(t)])
    strokes = [Stroke(points=np.vstack([P, P[:1]]), color="#202020", width=width)]
    if fill:
        strokes.append(Stroke(points=np.array([[300.0, 230.0]]), color="#e08030", tool="fill"))
    return strokes


def _paper_and_ink(stages, model):
    """Per texel of the model's texture: its colour came from the paper / from the outline's ink."""
    from PIL import Image, ImageDraw
    img = stages["image"]
    inside = Image.new("1", img.shape[1::-1], 0)
    ImageDraw.Draw(inside).polygon([tuple(p) for p in stages["contour"].outer[0].tolist()], fill=1)
    inside = np.asarray(inside, bool)
    dark = img[..., :3].max(axis=2) < 80
    paper = ~inside & ~dark
    x0, y0, x1, y1 = (int(v) for v in model.meta["texture_rect"])
    src = stages["texture_source"]
    crops = paper[y0:y1, x0:x1], dark[y0:y1, x0:x1]
    return [c if src is None else c.ravel()[src] for c in crops]


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 100_000), st.sampled_from([1.0, 2.0, 4.0, 8.0]), st.booleans())
def test_no_paper_on_the_sides_and_the_side_shows_what_was_chosen(seed, width, fill):
    from creator_nb.algorithms.sketch.texture import sampled_share
    rng = np.random.default_rng(seed)
    strokes = _drawing(rng, width, fill)
    shares = {}
    for sides in ("drawing", "outline", "fill"):
        st_ = {}
        m = creator_nb.from_strokes(strokes, sides=sides, stages=st_, target_vertices=1500)
        assert m.meta["options"]["sides"] == sides
        paper, ink = _paper_and_ink(st_, m)
        shares[sides] = (sampled_share(m.V, m.F, m.UV, paper), sampled_share(m.V, m.F, m.UV, ink))
        if sides != "drawing":   # no texel of the texture is paper
            assert not paper.any()
    assert shares["outline"][0] == shares["fill"][0] == 0.0
    # 'outline' keeps the rim of ink the drawing has; 'fill' paints it over with the fill
    assert shares["outline"][1] >= 0.8 * shares["drawing"][1]
    if fill:
        assert shares["fill"][1] < 0.2 * shares["outline"][1]


def test_a_segmented_mask_with_a_paper_fringe_gives_no_paper():
    # a region mask two pixels wider than the character (a segmentation's fringe) must not
    # bring the paper around it onto the model: colours come from its core
    from scipy import ndimage as ndi
    from creator_nb.algorithms.photo.regions import piece_loops
    from creator_nb.algorithms.sketch.texture import sampled_share
    from creator_nb.testsets.paper_photos import photo
    p = photo("ballpen-lines", 3)
    labels, _ = ndi.label(p.mask)
    body = labels == np.argmax(np.bincount(labels.ravel())[1:]) + 1
    region = ndi.binary_dilation(body, iterations=2)
    loops, _ = piece_loops(region)
    st_ = {}
    m = model_from_loops(loops[:1], p.rgb, texture_mask=region, stages=st_, target_vertices=2000)
    x0, y0, x1, y1 = (int(v) for v in m.meta["texture_rect"])
    paper = ~p.mask[y0:y1, x0:x1]
    old = sampled_share(m.V, m.F, m.UV, paper)
    new = sampled_share(m.V, m.F, m.UV, paper.ravel()[st_["texture_source"]])
    assert old > 0.01 and new < 0.005
