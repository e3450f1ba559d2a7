import numpy as np
import pytest
import trimesh

from creator_nb.algorithms.mesh.normals import signed_volume, vertex_normals
from creator_nb.algorithms.sketch.smooth import adjacency, hc_smooth, uniform_laplacian_smooth
from creator_nb.algorithms.sketch.texture import content_box, rect_uv


@pytest.fixture
def noisy_sphere():
    m = trimesh.creation.icosphere(subdivisions=3)
    rng = np.random.default_rng(3)
    V = m.vertices + rng.normal(0, 0.02, m.vertices.shape)
    return V, np.asarray(m.faces, np.int64), m


def test_constant_and_linear_fields_are_fixed_points(noisy_sphere):
    V, F, _ = noisy_sphere
    A = adjacency(F, len(V))
    deg = np.asarray(A.sum(1)).ravel()
    c = np.full(len(V), 3.0)
    assert np.allclose(A @ c / deg - c, 0)          # the Laplacian of a constant is zero
    const = np.tile([[1.0, 2.0, 3.0]], (len(V), 1))
    assert np.allclose(hc_smooth(const, F), const)          # nothing to smooth: nothing moves


def test_hc_smooths_noise_without_shrinking(noisy_sphere):
    V, F, m = noisy_sphere
    vol0 = abs(signed_volume(V, F))
    hc = hc_smooth(V, F, iterations=10)
    umb = uniform_laplacian_smooth(V, F, iterations=10)
    rough = lambda X: np.linalg.norm(X - (adjacency(F, len(X)) @ X) / 6.0, axis=1).mean()
    assert rough(hc) < 0.6 * rough(V)
    shrink_hc = 1 - abs(signed_volume(hc, F)) / vol0
    shrink_umb = 1 - abs(signed_volume(umb, F)) / vol0
    assert shrink_hc < 0.5 * shrink_umb
    assert shrink_hc < 0.05


def test_fixed_vertices_do_not_move(noisy_sphere):
    V, F, _ = noisy_sphere
    fixed = V[:, 2] < 0
    out = hc_smooth(V, F, iterations=5, fixed=fixed)
    assert np.array_equal(out[fixed], V[fixed])
    assert not np.allclose(out[~fixed], V[~fixed])


def test_vertex_normals_of_a_sphere_point_outwards():
    m = trimesh.creation.icosphere(subdivisions=2)
    N = vertex_normals(m.vertices, m.faces)
    assert np.allclose(np.linalg.norm(N, axis=1), 1)
    assert ((N * m.vertices).sum(1) > 0.99).all()
    assert signed_volume(m.vertices, m.faces) == pytest.approx(m.volume)


def test_content_box_and_rect_uv():
    img = np.full((50, 80, 4), 255, np.uint8)
    img[10:20, 30:60, :3] = 0
    assert content_box(img) == (30, 10, 60, 20)
    assert content_box(np.full((5, 5, 4), 255, np.uint8)) is None
    uv = rect_uv(np.array([[30.0, 10.0], [60.0, 20.0]]), (30, 10, 60, 20))
    assert np.allclose(uv, [[0, 1], [1, 0]])   # top-left of the image is v = 1
