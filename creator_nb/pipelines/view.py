"""What a live 3-D view sends to the browser about a model: float32 arrays for three.js buffers.

three.js lights a surface by its vertex normals and skins it on the GPU from up to
four joints per vertex (``skinIndex`` / ``skinWeight`` are ``vec4``). The widgets in
:mod:`creator_nb.widgets` upload what these functions return and compute nothing
themselves: normals are made here, in numpy, because three's ``computeVertexNormals``
is lost when it runs before a page connects (Voila).

Every function takes arrays (the vocabulary of the package: ``V (n, 3)`` vertices,
``F (m, 3)`` triangles, ``W (n, k)`` skinning weights) and returns new float32 arrays;
inputs are never changed.
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.mesh.normals import vertex_normals
from creator_nb.algorithms.rig.skinning import INFLUENCES, strongest_influences

__all__ = ["GPU_INFLUENCES", "surface_arrays", "skin_arrays", "normal_colors", "weight_colors"]

#: Joints per vertex that three.js skins with (the width of ``skinIndex`` / ``skinWeight``).
GPU_INFLUENCES = INFLUENCES


def surface_arrays(V, F) -> tuple[np.ndarray, np.ndarray]:
    """The ``position`` and ``normal`` buffers of a triangle mesh.

    Parameters
    ----------
    V : (n, 3) array_like
        Vertex positions as shown.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    position : (n, 3) float32
    normal : (n, 3) float32
        Unit area-weighted vertex normals.
    """
    V = np.asarray(V, dtype=np.float64).reshape(-1, 3)
    return V.astype(np.float32), vertex_normals(V, np.asarray(F)).astype(np.float32)


def skin_arrays(W, k: int = GPU_INFLUENCES) -> tuple[np.ndarray, np.ndarray]:
    """The ``skinIndex`` and ``skinWeight`` buffers: each vertex's ``k`` strongest joints.

    Parameters
    ----------
    W : (n, j) array_like
        Skinning weights.
    k : int
        Joints per vertex (three.js: four).

    Returns
    -------
    index : (n, k) float32
        Joint indices (float, as three.js reads ``skinIndex``), strongest first; padded with 0.
    weight : (n, k) float32
        Rows summing to 1 (a row without weight goes wholly to joint 0).
    """
    index, weight = strongest_influences(W, k)
    return index.astype(np.float32), weight.astype(np.float32)


def normal_colors(V, F) -> np.ndarray:
    """Vertex colours that show a surface's normals: ``0.5 n + 0.5`` per vertex.

    Parameters
    ----------
    V : (n, 3) array_like
    F : (m, 3) array_like of int

    Returns
    -------
    C : (n, 3) float32 in [0, 1]
    """
    return (0.5 * vertex_normals(np.asarray(V, dtype=np.float64), np.asarray(F)) + 0.5).astype(np.float32)


def weight_colors(w) -> np.ndarray:
    """Vertex colours of one joint's weights: blue (0) through green to red (1).

    The colouring of MagicToon's weight view (Feng et al., *MagicToon: A 2D-to-3D creative
    cartoon modeling system with mobile AR*, Fig. 8).

    Parameters
    ----------
    w : (n,) array_like
        One joint's weights; values outside [0, 1] are clipped.

    Returns
    -------
    C : (n, 3) float32 in [0, 1]
    """
    from matplotlib import colormaps
    return np.asarray(colormaps["jet"](np.clip(np.asarray(w, float), 0, 1))[:, :3], np.float32)
