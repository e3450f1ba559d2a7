"""Per-vertex normals, computed in numpy (not in the browser: see widget-stack-facts)."""
from __future__ import annotations

import numpy as np

from creator_nb.constants import TINY

__all__ = ["face_normals", "vertex_normals", "signed_volume"]


def face_normals(V: np.ndarray, F: np.ndarray, unit: bool = True) -> np.ndarray:
    """Triangle normals (area-weighted when ``unit`` is False).

    Parameters
    ----------
    V : (n, 3) float array
    F : (m, 3) int array

    Returns
    -------
    (m, 3) float array
    """
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    if unit:
        N /= np.maximum(np.linalg.norm(N, axis=1), TINY)[:, None]
    return N


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals.

    Parameters
    ----------
    V : (n, 3) float array
    F : (m, 3) int array

    Returns
    -------
    (n, 3) float array; zero rows for unused vertices.
    """
    V = np.asarray(V, dtype=float)
    N = face_normals(V, F, unit=False)
    out = np.zeros_like(V)
    for k in range(3):
        for c in range(3):
            out[:, c] += np.bincount(F[:, k], weights=N[:, c], minlength=len(V))
    norm = np.linalg.norm(out, axis=1)
    nz = norm > 0
    out[nz] /= norm[nz, None]
    return out


def signed_volume(V: np.ndarray, F: np.ndarray) -> float:
    """Signed volume enclosed by a closed triangle mesh (positive when normals point out)."""
    V = np.asarray(V, dtype=float)
    return float(np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() / 6.0)
