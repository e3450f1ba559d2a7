"""The static renderer: texture lookup, exact colours, z-order, silhouettes."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.ndimage import binary_dilation, binary_erosion
from skimage.draw import polygon as fill_polygon

import creator_nb
from creator_nb.errors import RenderError
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.pipelines.sketch.raster import render_strokes
from creator_nb.pictures.render import render_models, show_models
from creator_nb.model.scene import Model
from creator_nb.pictures.view_setup import AMBIENT_ONLY, DEFAULT_CAMERA

QUADRANTS = np.array([[[230, 30, 30], [30, 200, 40]],      # top row: red, green
                      [[40, 60, 220], [240, 220, 30]]],    # bottom row: blue, yellow
                     dtype=np.uint8)


def to_pixels(P, width, height, camera=DEFAULT_CAMERA):
    """World points (k, 3) -> pixel centres (k, 2), derived here from the camera's fov and pose
    (front view only: camera on +z looking at the origin)."""
    d = camera.position[2]
    f = 1.0 / np.tan(np.radians(camera.fov) / 2)
    x = P[:, 0] / (d - P[:, 2]) * f / (width / height)
    y = P[:, 1] / (d - P[:, 2]) * f
    return np.column_stack([(x + 1) / 2 * width, (1 - y) / 2 * height])


def quad(half=0.8, z=0.0, texture=None, name="quad"):
    V = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]])
    F = np.array([[0, 1, 2], [0, 2, 3]])
    UV = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    if texture is None:
        texture = np.repeat(np.repeat(QUADRANTS, 32, axis=0), 32, axis=1)
    tex = np.concatenate([texture, np.full(texture.shape[:2] + (1,), 255, np.uint8)], axis=2)
    return Model(name=name, V=V, F=F, UV=UV, texture=tex)


def triangle(z, color, x_shift=0.0, name="tri"):
    V = np.array([[-0.6 + x_shift, -0.5, z], [0.6 + x_shift, -0.5, z], [x_shift, 0.6, z]])
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[...] = list(color) + [255]
    return Model(name=name, V=V, F=np.array([[0, 1, 2]]), UV=np.full((3, 2), 0.5), texture=tex)


@pytest.fixture(scope="module")
def bear():
    s = example_strokes("bear")
    return creator_nb.from_strokes(s, image=render_strokes(s, 600, 450), target_vertices=3000)


def test_textured_quad_shows_its_texture_the_right_way_up():
    img = render_models(quad(), width=200, height=160, lights=AMBIENT_ONLY, supersample=1)
    assert img.shape == (160, 200, 4) and img.dtype == np.uint8
    centres = np.array([[-0.4, 0.4, 0], [0.4, 0.4, 0], [-0.4, -0.4, 0], [0.4, -0.4, 0]])
    px = np.floor(to_pixels(centres, 200, 160)).astype(int)
    expected = QUADRANTS.reshape(4, 3)
    for (x, y), rgb in zip(px, expected):
        assert img[y, x, :3].tolist() == rgb.tolist()
        assert img[y, x, 3] == 255


def test_texture_is_interpolated_perspective_correct():
    # a quad turned 60 degrees away: the texture's middle (u = 0.5) must land where the 3-D middle
    # (x = 0) projects, not halfway between the projected ends as affine interpolation would put it
    tex = np.zeros((8, 64, 3), np.uint8)
    tex[:, :32] = (255, 0, 0)
    tex[:, 32:] = (0, 0, 255)
    m = quad(half=0.8, texture=tex)
    a = np.radians(60)
    R = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    m.V = m.V @ R.T
    W = H = 300
    img = render_models(m, width=W, height=H, lights=AMBIENT_ONLY, supersample=1)
    row = img[H // 2, :, :3].astype(int)
    red, blue = np.flatnonzero(row[:, 0] > 200), np.flatnonzero(row[:, 2] > 200)
    boundary = 0.5 * (red.max() + blue.min() + 1)
    x_mid = to_pixels(np.array([[0.0, 0.0, 0.0]]), W, H)[0, 0]
    ends = to_pixels(np.array([R @ [-0.8, 0, 0], R @ [0.8, 0, 0]]), W, H)[:, 0]
    assert abs(boundary - x_mid) <= 1.0
    assert abs(ends.mean() - x_mid) > 5           # the test can tell the two apart


def test_flat_coloured_model_renders_exactly_its_colour_under_ambient(bear):
    flat = Model(name="flat", V=bear.V, F=bear.F, UV=bear.UV,
                 texture=np.tile(np.array([200, 120, 40, 255], np.uint8), (16, 16, 1)))
    for ss in (1, 2):
        img = render_models(flat, width=240, height=240, lights=AMBIENT_ONLY, background=None, supersample=ss)
        solid = img[..., 3] == 255
        assert solid.sum() > 5000
        assert (img[solid, :3] == [200, 120, 40]).all()
        assert (img[img[..., 3] == 0] == 0).all()


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_nearer_triangle_hides_the_farther_one_in_any_order(order):
    near, far = triangle(0.3, (255, 0, 0), name="near"), triangle(-0.3, (0, 0, 255), x_shift=0.3, name="far")
    pair = [near, far]
    img = render_models([pair[k] for k in order], width=200, height=200, lights=AMBIENT_ONLY, supersample=1)
    c = np.floor(to_pixels(np.array([[0.15, 0.0, 0.0]]), 200, 200)[0]).astype(int)
    assert img[c[1], c[0], :3].tolist() == [255, 0, 0]
    # where only the far one is, it shows
    c = np.floor(to_pixels(np.array([[0.75, -0.45, -0.3]]), 200, 200)[0]).astype(int)
    assert img[c[1], c[0], :3].tolist() == [0, 0, 255]
    # one model holding both triangles: same picture
    V = np.vstack([near.V, far.V])
    tex = np.zeros((1, 2, 4), np.uint8)
    tex[0, 0], tex[0, 1] = (255, 0, 0, 255), (0, 0, 255, 255)
    UV = np.array([[0.25, 0.5]] * 3 + [[0.75, 0.5]] * 3)
    F = np.array([[0, 1, 2], [3, 4, 5]])
    both = Model(V=V, F=F[list(order)], UV=UV, texture=tex)
    img2 = render_models(both, width=200, height=200, lights=AMBIENT_ONLY, supersample=1)
    assert (img2 == img).all()


def test_bear_silhouette_matches_the_projected_mesh(bear):
    W = H = 320
    img = render_models(bear, width=W, height=H, background=None, supersample=1, cull=False)
    mask = img[..., 3] == 255
    P = to_pixels(np.asarray(bear.V), W, H) - 0.5      # skimage puts pixel centres at integers
    ref = np.zeros((H, W), bool)
    for f in np.asarray(bear.F):
        rr, cc = fill_polygon(P[f, 1], P[f, 0], shape=(H, W))
        ref[rr, cc] = True
    differ = mask ^ ref
    iou = (mask & ref).sum() / (mask | ref).sum()
    assert iou > 0.99
    # every differing pixel touches the reference outline
    edge = binary_dilation(ref) & ~binary_erosion(ref)
    assert not (differ & ~edge).any()
    # back-face culling hides nothing of a closed model
    assert (render_models(bear, width=W, height=H, background=None, supersample=1)[..., 3] == 255).sum() == mask.sum()


def test_supersampling_smooths_the_outline(bear):
    hard = render_models(bear, width=160, height=160, supersample=1, background=None)
    soft = render_models(bear, width=160, height=160, supersample=3, background=None)
    partial = (soft[..., 3] > 0) & (soft[..., 3] < 255)
    assert not ((hard[..., 3] > 0) & (hard[..., 3] < 255)).any()
    outline = (hard[..., 3] == 255) & ~binary_erosion(hard[..., 3] == 255)
    assert partial.sum() > 0.5 * outline.sum()
    # coverage is preserved on average
    assert abs(soft[..., 3].sum() / 255 - (hard[..., 3] == 255).sum()) < 0.05 * (hard[..., 3] == 255).sum()


def test_vertex_colours_scalar_and_rgb(bear):
    n = len(bear.V)
    rgb = np.tile([0.2, 0.6, 0.4], (n, 1))
    img = render_models(bear, vertex_colors=rgb, lights=AMBIENT_ONLY, background=None, width=120, height=120)
    solid = img[..., 3] == 255
    assert (np.abs(img[solid, :3].astype(int) - [51, 153, 102]) <= 1).all()
    y = np.asarray(bear.V)[:, 1]
    img = render_models(bear, vertex_colors=y, cmap="coolwarm", lights=AMBIENT_ONLY, width=120, height=120,
                        background=None, supersample=1)
    col = np.flatnonzero((img[..., 3] == 255).any(1))
    top, bottom = img[col[0] + 2], img[col[-1] - 2]
    assert top[top[:, 3] == 255, 0].mean() > top[top[:, 3] == 255, 2].mean()          # high y: red end
    assert bottom[bottom[:, 3] == 255, 2].mean() > bottom[bottom[:, 3] == 255, 0].mean()  # low y: blue end


def test_wireframe_draws_edges_and_toon_differs(bear):
    cam = DEFAULT_CAMERA.orbit(15, -30)
    plain = render_models(bear, camera=cam, width=160, height=160, supersample=1)
    wire = render_models(bear, camera=cam, width=160, height=160, supersample=1, wireframe=True,
                         wireframe_color="#ff00ff")
    assert ((wire[..., :3] == [255, 0, 255]).all(-1)).sum() > 500
    assert not ((plain[..., :3] == [255, 0, 255]).all(-1)).any()
    toon = render_models(bear, camera=cam, width=160, height=160, supersample=1, shading="toon")
    assert (toon[..., 3] == plain[..., 3]).all() and (toon != plain).any()
    # a model that asks for toon (MagicToon's regions) gets it by default, as in the viewport
    tooned = Model(V=bear.V, F=bear.F, UV=bear.UV, texture=bear.texture, meta={"shading": "toon"})
    assert (render_models(tooned, camera=cam, width=160, height=160, supersample=1) == toon).all()
    assert (render_models(tooned, camera=cam, width=160, height=160, supersample=1, shading="lambert")
            == plain).all()


def test_several_models_and_a_scene(bear):
    from creator_nb.model.scene import Scene
    left, right = triangle(0.0, (255, 0, 0), x_shift=-0.7), triangle(0.0, (0, 255, 0), x_shift=0.7)
    sc = Scene()
    sc.models = [left, right]
    img = render_models(sc, lights=AMBIENT_ONLY, width=200, height=200, supersample=1)
    for x, rgb in ((-0.7, [255, 0, 0]), (0.7, [0, 255, 0])):
        c = np.floor(to_pixels(np.array([[x, -0.2, 0]]), 200, 200)[0]).astype(int)
        assert img[c[1], c[0], :3].tolist() == rgb
    assert (render_models([], width=20, height=10)[..., :3] == [246, 245, 239]).all()


@settings(max_examples=25, deadline=None)
@given(cx=st.floats(-0.6, 0.6), cy=st.floats(-0.6, 0.6), r=st.floats(0.05, 0.5), a=st.floats(0, 6.28))
def test_covered_pixels_match_the_projected_area(cx, cy, r, a):
    ang = a + np.array([0, 2.1, 4.2])
    V = np.column_stack([cx + r * np.cos(ang), cy + r * np.sin(ang), np.zeros(3)])
    m = triangle(0.0, (10, 20, 30))
    m.V = V
    W = H = 200
    img = render_models(m, width=W, height=H, background=None, supersample=1)
    P = to_pixels(V, W, H)
    e1, e2 = P[1] - P[0], P[2] - P[0]
    area = 0.5 * abs(e1[0] * e2[1] - e1[1] * e2[0])
    perimeter = sum(np.linalg.norm(P[i] - P[i - 1]) for i in range(3))
    assert abs((img[..., 3] == 255).sum() - area) <= perimeter + 4


@pytest.mark.parametrize("kw", [dict(shading="phong"), dict(width=0), dict(width=2.5), dict(supersample=9),
                                dict(background="nope"), dict(camera=(0, 0, 3)),
                                dict(vertex_colors=np.zeros(5)), dict(vertex_colors=np.full(4, np.nan))])
def test_bad_options_are_creator_errors(kw):
    with pytest.raises(RenderError) as e:
        render_models(quad(), **kw)
    assert e.value.hint


def test_a_picture_too_big_for_memory_is_refused_before_allocating():
    with pytest.raises(RenderError, match="million samples"):
        render_models(quad(), width=8000, height=8000, supersample=4)


def test_empty_and_non_finite_models_draw_nothing():
    empty = Model(name="empty")
    img = render_models([empty, quad()], width=40, height=40, lights=AMBIENT_ONLY, supersample=1)
    assert (img == render_models(quad(), width=40, height=40, lights=AMBIENT_ONLY, supersample=1)).all()
    # a duck-typed mesh (a Model refuses NaN): the triangles touching the NaN vertex are skipped
    q = quad()
    V = q.V.copy()
    V[0] = np.nan
    nan = SimpleNamespace(V=V, F=q.F, UV=q.UV, texture=q.texture, meta={})
    img = render_models(nan, width=40, height=40, background=None, supersample=1)
    assert (img[..., 3] == 0).all()


def test_not_models_is_a_creator_error():
    with pytest.raises(RenderError):
        render_models(["a"])
    with pytest.raises(RenderError):
        render_models(5)


def test_show_models_draws_into_an_axes(bear):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    assert show_models(bear, ax=ax, title="bear", width=100, height=80) is ax
    assert ax.get_images()[0].get_array().shape == (80, 100, 4)
    assert ax.get_title() == "bear"
    plt.close(fig)
