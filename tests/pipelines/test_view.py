"""What the 3-D views upload: normals, skin influences, colours (creator_nb.pipelines.view)."""
import numpy as np

from creator_nb.pipelines.view import GPU_INFLUENCES, normal_colors, skin_arrays, surface_arrays, weight_colors


def _tetrahedron():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return V, F


def test_skin_arrays_keep_the_strongest_four_renormalised():
    W = np.array([[0.1, 0.2, 0.3, 0.15, 0.25], [0, 0, 0, 0, 0.0]])
    idx, w = skin_arrays(W)
    assert idx.dtype == w.dtype == np.float32 and idx.shape == (2, GPU_INFLUENCES)
    np.testing.assert_array_equal(idx[0], [2, 4, 1, 3])
    np.testing.assert_allclose(w[0], np.array([0.3, 0.25, 0.2, 0.15]) / 0.9, rtol=1e-6)
    np.testing.assert_allclose(w[1], [1, 0, 0, 0])
    idx, w = skin_arrays(np.array([[0.4, 0.6]]))
    np.testing.assert_allclose(w, [[0.6, 0.4, 0, 0]])   # strongest first, padded


def test_surface_arrays_are_float32_unit_normals_pointing_out():
    V, F = _tetrahedron()
    position, normal = surface_arrays(V, F)
    assert position.dtype == normal.dtype == np.float32 and normal.shape == V.shape
    np.testing.assert_allclose(position, V)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-6)
    centre = V.mean(axis=0)
    assert np.all(np.einsum("ij,ij->i", normal, V - centre) > 0)


def test_normal_colors_map_normals_into_the_unit_cube():
    V, F = _tetrahedron()
    C = normal_colors(V, F)
    assert C.dtype == np.float32 and C.min() >= 0 and C.max() <= 1
    np.testing.assert_allclose(2 * C - 1, surface_arrays(V, F)[1], atol=1e-6)


def test_weight_colors_run_from_blue_to_red_and_clip():
    C = weight_colors([0.0, 1.0, -3.0, 7.0])
    assert C.shape == (4, 3) and C.dtype == np.float32
    assert C[0, 2] > C[0, 0] and C[1, 0] > C[1, 2]      # blue at 0, red at 1
    np.testing.assert_allclose(C[2], C[0])
    np.testing.assert_allclose(C[3], C[1])
