"""Closest rotations to many 3x3 matrices, warm started: Newton's method on SO(3).

For each matrix ``A_i`` the rotation ``R_i`` maximising ``tr(R_i^T A_i)`` over SO(3) (the
rotation of the polar decomposition, with the reflection case handled as by a signed
SVD: Umeyama, "Least-squares estimation of transformation parameters between two point
patterns", 1991). This is the local step of as-rigid-as-possible deformation (Sorkine and
Alexa 2007), where every iteration asks again for rotations that moved little since the
last one: an SVD per matrix starts from nothing, while Newton's method on the rotation
group, started from the previous rotation, converges quadratically and needs one or two
steps. Writing ``R = R0 exp([w])`` and ``Y = R0^T A``, the objective is to second order

    tr(Y) + a . w - 1/2 w^T (tr(Y) I - sym(Y)) w,     a = (Y32 - Y23, Y13 - Y31, Y21 - Y12),

so each step solves the 3x3 system ``(tr(Y) I - sym(Y)) w = a`` (positive definite near
the optimum, where ``sym(Y)`` is the stretch of the polar decomposition and the matrix's
eigenvalues are the sums of pairs of singular values) and moves by Rodrigues' formula.
The rotation found has the same optimality as the SVD's: the step at convergence is
below ``tol`` radians. Matrices where Newton cannot be trusted (a non-positive-definite
system: far from the optimum, or near a reflection) or does not converge in
``max_steps`` take the SVD instead, so the result is exact for every matrix.

All arrays are component-first, ``(3, 3, n)``: ``X[r, c]`` is the (n,) vector of entry
``(r, c)`` of every matrix, so every operation is a whole-array numpy expression.
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import ROUNDING, TINY
from creator_nb.errors import DeformationError

__all__ = ["closest_rotations", "closest_rotations_svd", "TOL", "MAX_STEPS"]

#: Newton stops for a matrix once its step is below this angle (radians); the rotation
#: is then within about its square of the optimum.
TOL = 1e-7
#: Newton steps before the matrices still moving take the SVD.
MAX_STEPS = 4


def closest_rotations_svd(A: np.ndarray) -> np.ndarray:
    """The rotations maximising ``tr(R^T A_i)``, by one signed SVD per matrix.

    Parameters
    ----------
    A : (3, 3, n) float64
        Component-first matrices.

    Returns
    -------
    R : (3, 3, n) float64
        Rotations (det +1), component-first.
    """
    M = np.ascontiguousarray(np.moveaxis(A, -1, 0))          # (n, 3, 3)
    u, _, vt = np.linalg.svd(M)
    flip = np.linalg.det(u @ vt) < 0
    u[flip, :, 2] *= -1.0
    return np.ascontiguousarray(np.moveaxis(u @ vt, 0, -1))


def _mul_tn(Q, A):
    """``Q_i^T A_i`` for component-first stacks."""
    return np.einsum("krn,kcn->rcn", Q, A)


def _mul(Q, E):
    """``Q_i E_i`` for component-first stacks."""
    return np.einsum("rkn,kcn->rcn", Q, E)


def _newton_step(Q, A):
    """One Newton step from rotations ``Q`` toward the optimum for ``A``.

    Returns
    -------
    Qn : (3, 3, n) float64
        The stepped rotations.
    angle : (n,) float64
        The step's angle (inf where the system is not positive definite).
    gain : (n,) float64
        ``tr(Qn^T A) - tr(Q^T A)``.
    f : (n,) float64
        ``tr(Q^T A)``.
    """
    Y = _mul_tn(Q, A)
    a0, a1, a2 = Y[2, 1] - Y[1, 2], Y[0, 2] - Y[2, 0], Y[1, 0] - Y[0, 1]
    t = Y[0, 0] + Y[1, 1] + Y[2, 2]
    h00, h11, h22 = t - Y[0, 0], t - Y[1, 1], t - Y[2, 2]
    h01, h02, h12 = -0.5 * (Y[0, 1] + Y[1, 0]), -0.5 * (Y[0, 2] + Y[2, 0]), -0.5 * (Y[1, 2] + Y[2, 1])
    c00, c11, c22 = h11 * h22 - h12 * h12, h00 * h22 - h02 * h02, h00 * h11 - h01 * h01
    c01, c02, c12 = h02 * h12 - h01 * h22, h01 * h12 - h02 * h11, h01 * h02 - h00 * h12
    det = h00 * c00 + h01 * c01 + h02 * c02
    scale = np.abs(t) + TINY
    pd = (h00 > ROUNDING * scale) & (c22 > ROUNDING * scale ** 2) & (det > ROUNDING * scale ** 3)
    inv = np.where(pd, 1.0 / np.where(pd, det, 1.0), 0.0)
    w0 = (c00 * a0 + c01 * a1 + c02 * a2) * inv
    w1 = (c01 * a0 + c11 * a1 + c12 * a2) * inv
    w2 = (c02 * a0 + c12 * a1 + c22 * a2) * inv
    theta = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    small = theta < 1e-4
    th = np.where(small, 1.0, theta)
    s = np.where(small, 1.0 - theta ** 2 / 6.0, np.sin(th) / th)          # sin(t)/t
    c = np.where(small, 0.5 - theta ** 2 / 24.0, (1.0 - np.cos(th)) / th ** 2)  # (1-cos t)/t^2
    # exp([w]) = I + s [w] + c [w]^2,  [w]^2 = w w^T - |w|^2 I
    E = np.empty_like(Q)
    tt = theta * theta
    E[0, 0] = 1.0 + c * (w0 * w0 - tt)
    E[1, 1] = 1.0 + c * (w1 * w1 - tt)
    E[2, 2] = 1.0 + c * (w2 * w2 - tt)
    E[0, 1] = c * w0 * w1 - s * w2
    E[1, 0] = c * w0 * w1 + s * w2
    E[0, 2] = c * w0 * w2 + s * w1
    E[2, 0] = c * w0 * w2 - s * w1
    E[1, 2] = c * w1 * w2 - s * w0
    E[2, 1] = c * w1 * w2 + s * w0
    Qn = _mul(Q, E)
    gain = np.einsum("rcn,rcn->n", Qn, A) - t
    return Qn, np.where(pd, theta, np.inf), gain, t


def closest_rotations(A: np.ndarray, R0: np.ndarray | None = None, *, tol: float = TOL,
                      max_steps: int = MAX_STEPS, exact: bool = True, return_stats: bool = False):
    """The rotations maximising ``tr(R^T A_i)`` (closest to ``A_i`` in the Frobenius norm).

    Parameters
    ----------
    A : (3, 3, n) float64
        Component-first matrices (``A[r, c]`` is entry ``(r, c)`` of each).
    R0 : (3, 3, n) float64, optional
        Rotations to start from (the previous iteration's); without them, or where
        Newton's method cannot be trusted, the signed SVD.
    tol : float
        Step angle (radians) below which a matrix has converged.
    max_steps : int
        Newton steps before the matrices still moving take the SVD.
    exact : bool
        False: matrices still moving after ``max_steps`` keep their last Newton iterate
        (each is then a rotation with ``tr(R^T A)`` no lower than from ``R0``, not yet
        the optimum; an iterative method calling this every iteration converges to the
        optimum along with its other unknowns). Untrustworthy steps still take the SVD.
    return_stats : bool
        Also return ``{"steps": int, "svd": int}`` (Newton steps taken, matrices solved by SVD).

    Returns
    -------
    R : (3, 3, n) float64
        Rotations (orthonormal, det +1), component-first.
    stats : dict, when ``return_stats``

    Raises
    ------
    DeformationError
        Arrays of the wrong shape, or NaN / infinite entries.
    """
    A = np.asarray(A, dtype=np.float64)
    if A.ndim != 3 or A.shape[:2] != (3, 3):
        raise DeformationError(f"closest_rotations takes component-first (3, 3, n) matrices; got shape {A.shape}.")
    if not np.isfinite(A).all():
        raise DeformationError("closest_rotations: the matrices contain NaN or infinity.")
    n = A.shape[-1]
    if R0 is not None and (np.shape(R0) != A.shape or not np.isfinite(R0).all()):
        raise DeformationError(f"closest_rotations: R0 must be finite with the shape of A {A.shape}; got {np.shape(R0)}.")
    if R0 is None:
        R = closest_rotations_svd(A)
        return (R, {"steps": 0, "svd": n}) if return_stats else R
    R = np.array(R0, dtype=np.float64, copy=True)
    idx = None                         # matrices still moving (None: all of them)
    steps = n_svd = 0
    Q, Aa = R, A
    while steps < max_steps:
        Qn, angle, gain, f = _newton_step(Q, Aa)
        steps += 1
        # a trusted step: a positive-definite system and no loss (up to rounding)
        ok = np.isfinite(angle) & (gain >= -ROUNDING * np.abs(f))
        moving = ok & (angle > tol)
        if idx is None:
            R = np.where(ok, Qn, R)
            bad = np.flatnonzero(~ok)
        else:
            R[:, :, idx[ok]] = Qn[:, :, ok]
            bad = idx[~ok]
        if len(bad):                   # untrustworthy: the SVD now
            R[:, :, bad] = closest_rotations_svd(A[:, :, bad])
            n_svd += len(bad)
        count = int(moving.sum())
        if not count:
            break
        if idx is None and count > 0.3 * n:   # most still move: keep whole arrays (no gathering)
            Q = np.where(moving, Qn, R)
            continue
        keep = np.flatnonzero(moving)
        idx = keep if idx is None else idx[keep]
        Q, Aa = Qn[:, :, keep], Aa[:, :, keep]
    else:
        rest = np.flatnonzero(moving) if idx is None else idx
        if len(rest) and exact:        # not converged in max_steps
            R[:, :, rest] = closest_rotations_svd(A[:, :, rest])
            n_svd += len(rest)
    return (R, {"steps": steps, "svd": n_svd}) if return_stats else R
