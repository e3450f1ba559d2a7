"""The sparse symmetric positive definite solve of bone heat: one factorisation, every bone at once.

Bone heat (Baran and Popovic, "Automatic rigging and animation of 3D
characters") solves ``(-L + H) W = H P`` for all bones: ``-L`` (the cotangent
Laplacian) is positive semidefinite and ``H`` a positive diagonal, so the
matrix is symmetric positive definite and a sparse Cholesky factorisation with
a fill-reducing ordering serves every right-hand side. Backends, first found
first used:

* ``"cholmod"``: CHOLMOD (scikit-sparse, the ``fast`` extra; needs SuiteSparse
  headers to build);
* ``"eigen-llt"``: Eigen's simplicial Cholesky with an AMD ordering, through
  libigl's ``min_quad_with_fixed`` (libigl is a main dependency and installs
  from wheels everywhere; about three times faster than SciPy's SuperLU with
  its default COLAMD ordering on 8k-50k vertex models);
* ``"superlu"``: SciPy's SuperLU, used as a symmetric solver (minimum degree on
  ``A + A^T``, no pivoting: about half the fill of the default COLAMD).

Each result is checked (finite, small backward error); a backend that fails
(not positive definite to working precision, not installed) hands over to the
next one, ending with SuperLU's default, partially pivoted LU.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["solve_spd", "solver_backend", "BACKENDS", "BACKEND_NAMES"]

#: Backends in the order they are tried.
BACKENDS = ("cholmod", "eigen-llt", "superlu")
#: What each backend is, for benchmark and status lines.
BACKEND_NAMES = {
    "cholmod": "CHOLMOD (scikit-sparse)",
    "eigen-llt": "Eigen simplicial Cholesky, AMD (libigl)",
    "superlu": "SciPy SuperLU, symmetric mode, MMD on A+A^T",
    "superlu-lu": "SciPy SuperLU, COLAMD with pivoting",
}
#: Largest accepted backward error ||A X - B|| / (||A|| ||X|| + ||B||).
BACKWARD_ERROR = 1e-9

try:  # CHOLMOD when scikit-sparse is installed
    from sksparse.cholmod import cholesky as _cholesky
except Exception:  # pragma: no cover - optional dependency
    _cholesky = None


def _available(backend):
    if backend == "cholmod":
        return _cholesky is not None
    if backend == "eigen-llt":
        try:
            import igl  # noqa: F401
        except ImportError:  # pragma: no cover - libigl is a main dependency
            return False
        return hasattr(igl, "min_quad_with_fixed")
    return True


def solver_backend():
    """The backend :func:`solve_spd` tries first here (a key of :data:`BACKEND_NAMES`)."""
    return next(b for b in BACKENDS if _available(b))


def _run(backend, A, B):
    if backend == "cholmod":
        return np.asarray(_cholesky(A)(B))
    if backend == "eigen-llt":
        import igl

        n, c = B.shape
        empty = np.zeros((0, c))
        # minimises 0.5 X'AX - X'B: X = A^-1 B (pd=True: Eigen's SimplicialLLT)
        return igl.min_quad_with_fixed(A, -B, np.zeros(0, np.int64), empty, sp.csc_matrix((0, n)), empty, True)
    if backend == "superlu":
        return spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                         options=dict(SymmetricMode=True)).solve(B)
    return spla.splu(A).solve(B)  # "superlu-lu"


def _norm(X):
    """Frobenius norm without BLAS (a threaded BLAS dot is slow on a loaded machine)."""
    return float(np.sqrt(np.einsum("ij,ij->", X, X)))


def _good(A, X, B):
    if X.shape != B.shape or not np.isfinite(X).all():
        return False
    r = _norm(A @ X - B)
    a = np.bincount(A.indices, weights=np.abs(A.data)).max() if A.nnz else 0.0  # ||A||_inf (A symmetric)
    scale = a * _norm(X) + _norm(B)
    return bool(r <= BACKWARD_ERROR * scale) if scale > 0 else True


def solve_spd(A, B, *, backend=None, return_backend=False):
    """Solve ``A X = B`` for a sparse symmetric positive definite ``A``, all columns of ``B`` at once.

    Parameters
    ----------
    A : (n, n) sparse matrix
        Symmetric positive definite (bone heat's ``-L + H``).
    B : (n,) or (n, c) float64
    backend : str, optional
        Start with this backend (one of :data:`BACKENDS`); default the first
        available. A failing backend hands over to the next ones.
    return_backend : bool
        Also return the backend that gave ``X``.

    Returns
    -------
    X : (n,) or (n, c) float64
    backend : str
        Only with ``return_backend``: a key of :data:`BACKEND_NAMES`.
    """
    A = sp.csc_matrix(A, dtype=float)
    A.sort_indices()
    B = np.asarray(B, dtype=float)
    vector = B.ndim == 1
    B2 = np.ascontiguousarray(B.reshape(len(B), -1))
    order = list(BACKENDS)
    if backend is not None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; use one of {BACKENDS}")
        order = order[order.index(backend):]
    X, used = None, "superlu-lu"
    for b in [b for b in order if _available(b)]:
        try:
            X = np.asarray(_run(b, A, B2), dtype=float).reshape(B2.shape)
        except (RuntimeError, ValueError, ArithmeticError):
            continue
        if _good(A, X, B2):
            used = b
            break
    else:  # the last resort; its errors (an exactly singular matrix) are the caller's
        X = np.asarray(_run("superlu-lu", A, B2), dtype=float).reshape(B2.shape)
    X = X.ravel() if vector else X
    return (X, used) if return_backend else X
