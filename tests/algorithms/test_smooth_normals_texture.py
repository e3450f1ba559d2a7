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


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_smoothing_the_front_then_mirroring_equals_smoothing_the_closed_model(seed):
    # the modeling pipeline smooths only the front (rim held) and mirrors it: that must be the
    # same as smoothing the closed, mirrored model
    from creator_nb.algorithms.sketch.inflate import mirror_surface
    from creator_nb.algorithms.sketch.triangulate import triangulate_loops
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    r = 100 * (1 + 0.3 * rng.uniform(-1, 1) * np.sin(3 * t + rng.uniform(0, 6)))
    V2, F2, Eb = triangulate_loops([np.column_stack([r * np.cos(t), r * np.sin(t)])], 40.0,
                                   return_boundary=True)
    isb = np.zeros(len(V2), bool)
    isb[Eb.ravel()] = True
    front = np.column_stack([V2, np.where(isb, 0.0, rng.uniform(1, 30, len(V2)))])
    X, G, _ = mirror_surface(front, F2, isb)
    fixed = np.zeros(len(X), bool)
    fixed[:len(V2)][isb] = True
    whole = hc_smooth(X, G, iterations=6, fixed=fixed)
    halves, _, _ = mirror_surface(hc_smooth(front, F2, iterations=6, fixed=isb), F2, isb)
    assert np.allclose(whole, halves, atol=1e-9)
    assert not np.allclose(whole, X)    # it did smooth


def test_adjacency_is_symmetric_zero_one_and_matches_the_edges(noisy_sphere):
    V, F, m = noisy_sphere
    A = adjacency(F, len(V))
    assert (A != A.T).nnz == 0 and set(np.unique(A.data)) == {1.0}
    E = {tuple(e) for e in np.asarray(m.edges_unique)}
    r, c = A.nonzero()
    assert {(min(a, b), max(a, b)) for a, b in zip(r, c)} == E
