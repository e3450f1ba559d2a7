"""As-rigid-as-possible surface deformation (Sorkine and Alexa 2007, "As-Rigid-As-Possible Surface Modeling").

The spokes energy with cotangent weights ``w_ij`` (the cotangent Laplacian's
off-diagonal entries; negative ones clamped to zero by default, see :func:`precompute`),

    E(U) = sum_i sum_{j in N(i)} w_ij || (u_i - u_j) - R_i (v_i - v_j) ||^2,

is minimised over the free vertices ``U`` with the handles ``U[b] = bc`` held
exactly, by alternating the local step (each ``R_i`` the rotation closest to the
covariance ``S_i = sum_j w_ij (v_i - v_j)(u_i - u_j)^T``) and the global step
(the sparse system ``L U = b(R)``, Sorkine and Alexa eq. 9, factorised once).
Both steps lower E, so the energy never rises.

Three things make a solve cheaper than libigl's ``arap_solve`` of the same energy:

* **Rotations by Newton's method on SO(3)** (:mod:`creator_nb.algorithms.deform.rotation_fit`):
  every iteration asks for rotations close to the last ones, so each local step is one
  Newton step per vertex from them (with the SVD where a step cannot be trusted)
  instead of an SVD per vertex; a step vanishes only at the optimal rotation, so the
  fixed points are the exact method's and the energy still never rises.
* **Anderson acceleration** as in Peng, Deng, Zhang and Liu, "Anderson Acceleration for
  Geometry Optimization and Physics Simulation" (SIGGRAPH 2018): the next positions are
  the combination of the last ``m`` local/global images that best cancels their
  residuals, kept only when it lowers the energy (else the plain step), so the accepted
  iterates keep the monotone energy of the plain method.
* **A stopping test on the distance to the converged energy** (:func:`remaining_decrease`,
  not a fixed count) and, along a drag or an animation, **a predicted start**
  (:func:`extrapolate`, a secant step from the last two results), which on a steady
  drag is already within a few 1e-4 of the converged energy.

The split follows libigl's ``arap_precomputation`` / ``arap_solve``: :func:`precompute`
once per mesh and handle set (the factorisation: CHOLMOD through scikit-sparse where
it is installed, SuperLU from scipy otherwise), :func:`solve` on every drag or frame,
warm started. ANIMA (Lean and Setiadi, Sec. 2.3.6) offers a linear mode (one global
solve, rotations fixed to the identity or to those of the initial guess) and the
iterative mode.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from creator_nb.constants import ROUNDING, TINY
from creator_nb.errors import DeformationError
from creator_nb.algorithms.mesh.check import vertex_islands
from creator_nb.algorithms.deform.rotation_fit import closest_rotations

__all__ = ["ArapData", "ArapResult", "precompute", "solve", "energy", "vertex_energy", "rotations",
           "rigid_fit", "remaining_decrease", "extrapolate", "RIGID_START", "RATE_FLOOR", "ROTATION_TOL", "MODES", "WEIGHTS", "TOL", "MAX_ITER", "ACCELERATIONS", "ANDERSON_M",
           "cholmod_available"]

#: Solve modes: 'linear' (one global solve) and 'iterative' (local/global until the energy stops falling).
MODES = ("linear", "iterative")
#: Default relative tolerance: stop when the energy is estimated to be within this fraction
#: of the converged energy (see :func:`remaining_decrease`). The estimate can be optimistic
#: by up to about three times (slow modes it cannot see yet; ``benchmarks/bench_arap.py`` and
#: ``benchmarks/bench_arap_stopping.py`` print where solves stop), so the default asks for
#: 3e-4 to land within 1e-3.
TOL = 3e-4
#: The slowest contraction rate the stopping test assumes, per acceleration: the energies' last
#: ratios of decreases see the fast modes die out, not the slow ones behind them. With 0.9 for
#: Anderson, drags of boxes, cylinders, spheres, tori, a drawn person, Spot and the Armadillo end
#: within 1e-3 of E* on 92 of 96 frames (0.8: 86; ``benchmarks/bench_arap_stopping.py``).
RATE_FLOOR = {"anderson": 0.9, None: 0.95}
#: Spoke weights: libigl's cotangent weights, or with negative weights clamped to zero.
WEIGHTS = ("cotan", "clamped")
#: Accelerations of the iterative mode: Anderson (Peng et al. 2018) or None (plain local/global).
ACCELERATIONS = ("anderson", None)
#: Anderson window: how many past local/global images are combined (Peng et al. use 5 or 6).
ANDERSON_M = 5
#: Warm-started rotation fits stop a vertex's Newton steps below this angle (radians): the
#: rotation is then within about its square of the optimum, and the energy, stationary in
#: the rotations, within the square of that.
ROTATION_TOL = 1e-4
#: Default iteration cap.
MAX_ITER = 100
#: Without a warm start, begin from the handles' best rigid motion when its residual is
#: below this fraction of their displacement (else from the rest shape).
RIGID_START = 0.05


def cholmod_available() -> bool:
    """True when scikit-sparse's CHOLMOD can be imported."""
    try:
        import sksparse.cholmod  # noqa: F401
    except Exception:
        return False
    return True


@dataclass
class ArapData:
    """What :func:`precompute` prepares for a mesh and a handle set (treat as read-only).

    Attributes
    ----------
    V : (n, 3) float64
        Rest positions.
    F : (m, 3) int64
    b : (k,) int64
        Handle vertices.
    free : (n - k - l,) int64
        Vertices solved for.
    loose : (l,) int64
        Vertices used by no triangle: they keep their rest position (or the initial guess).
    K : (3n, n) sparse
        ``K @ U`` is the stack of covariances, component-major (row ``a * n + i`` is ``S_i[a, :]``).
    B_f : (n_free, 3n) sparse
        ``B_f @ Rstack`` is the right-hand side ``b(R)`` of the global step at the free vertices.
    L : (n, n) sparse
        The positive semi-definite Laplacian of the spoke weights (``-igl.cotmatrix`` for
        ``weights='cotan'``).
    L_fb : sparse
        Its block coupling the free vertices to the handles.
    rest : float
        ``sum_ij w_ij |v_i - v_j|^2``, the energy's natural scale.
    backend : str
        ``'cholmod'`` or ``'superlu'``.
    """

    V: np.ndarray
    F: np.ndarray
    b: np.ndarray
    free: np.ndarray
    loose: np.ndarray
    K: sp.csr_matrix
    B_f: sp.csr_matrix
    L: sp.csr_matrix
    L_fb: sp.csr_matrix
    rest: float
    backend: str
    _solve_ff: object = field(repr=False, default=None)

    @property
    def n(self) -> int:
        return len(self.V)

    def solve_free(self, rhs: np.ndarray) -> np.ndarray:
        """``L_ff^{-1} rhs`` with the precomputed factorisation: ``rhs`` (n_free,) or (n_free, c)."""
        return self._solve_ff(rhs)


@dataclass
class ArapResult:
    """Diagnostics of one :func:`solve` call.

    Attributes
    ----------
    energies : list of float
        The energy of each iterate (the last is the energy of the returned ``U``).
    iterations : int
        Global solves made.
    converged : bool
        The estimated distance to the converged energy fell below the tolerance (or the energy reached zero).
    rejected : int
        Anderson iterates refused by the energy safeguard (the plain step was taken instead).
    rotations : (3n, 3) float64 or None
        The rotations of the returned ``U`` (component-major, as :func:`rotations`): pass
        them as ``initial_rotations`` to warm start the next solve's first local step.
    """

    energies: list
    iterations: int
    converged: bool
    rejected: int = 0
    rotations: np.ndarray | None = field(default=None, repr=False)


def _as_handles(b, n):
    try:
        b = np.asarray(b)
    except Exception:
        raise DeformationError("The handles must be a list of vertex indices.") from None
    if b.dtype.kind == "b" and b.shape == (n,):
        b = np.flatnonzero(b)
    if b.size and b.dtype.kind not in "iu":
        if b.dtype.kind == "f" and np.all(np.isfinite(b)) and np.all(b == np.round(b)):
            b = b.astype(np.int64)
        else:
            raise DeformationError(f"Handle indices must be whole numbers, got {b.dtype} values.",
                                   "Pass the vertex indices of the handles.")
    b = b.astype(np.int64).ravel()
    if not len(b):
        raise DeformationError("There are no handles: nothing holds the mesh in place.",
                               "Pick at least one vertex as a handle (one fixed handle anchors the mesh).")
    bad = b[(b < 0) | (b >= n)]
    if len(bad):
        raise DeformationError(f"Handle vertex {int(bad[0])} does not exist (the mesh has {n} vertices).",
                               "Pick handles on this mesh; indices run from 0 to n - 1.")
    uniq, counts = np.unique(b, return_counts=True)
    if (counts > 1).any():
        dup = int(uniq[counts > 1][0])
        raise DeformationError(f"Vertex {dup} is used by two handles.",
                               "Give each vertex to one handle only (merge the handles or pick another vertex).")
    return b


#: Largest coordinate a rest shape may have (beyond it cotangent weights overflow in float64).
MAX_COORDINATE = 1e12
#: How far a handle may go from the mesh, in mesh sizes, before its positions are refused.
MAX_HANDLE_REACH = 1e6


def precompute(V, F, b, backend: str = "auto", weights: str = "clamped") -> ArapData:
    """Prepare ARAP for a mesh and its handle vertices: weights, operators, the factorisation.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    b : (k,) int64
        Handle vertices (each at most once; at least one, fewer than all).
    backend : {'auto', 'cholmod', 'superlu'}
        The factorisation: CHOLMOD (scikit-sparse) when installed, else SciPy's SuperLU.
    weights : {'clamped', 'cotan'}
        ``'clamped'`` (default): cotangent weights with the negative ones (opposite
        obtuse angles) set to zero, so the energy is never negative and the rest shape
        and rigid motions are its minima. ``'cotan'``: the weights as libigl uses them;
        on meshes with obtuse triangles the energy can then go below zero and the rest
        shape itself drifts (2 % of the Armadillo's size in 40 iterations with its feet held).

    Returns
    -------
    ArapData

    Raises
    ------
    DeformationError
        No handles, handles pinning every vertex, a vertex in two handles, an index
        out of range, or an island of the mesh with no handle (it would float freely).
    """
    import igl
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    if V.ndim != 2 or V.shape[1] != 3 or F.ndim != 2 or F.shape[1] != 3 or not len(F):
        raise DeformationError(f"ARAP needs V (n, 3) and F (m, 3) triangles; got {V.shape} and {F.shape}.")
    n = len(V)
    bad = np.flatnonzero(~np.isfinite(V).all(axis=1))
    if len(bad):
        raise DeformationError(f"{len(bad)} of the mesh's {n} vertices have NaN or infinite coordinates "
                               f"(vertex {int(bad[0])} first).",
                               "Load the mesh again or repair it; ARAP needs a finite rest shape.")
    if n and np.abs(V).max() > MAX_COORDINATE:
        raise DeformationError(f"The mesh's coordinates reach {np.abs(V).max():.3g}, beyond {MAX_COORDINATE:.0g}.",
                               "Scale the mesh to a usual size (metres or units of its height) first.")
    if F.min() < 0 or F.max() >= n:
        worst = int(F.max()) if F.max() >= n else int(F.min())
        raise DeformationError(f"A face refers to vertex {worst}, but the mesh has vertices 0 to {n - 1}.",
                               "The faces and vertices do not belong together: load the mesh again.")
    b = _as_handles(b, n)
    lab, count = vertex_islands(n, F)
    loose = np.flatnonzero(lab < 0)
    movable = n - len(loose)
    if len(np.setdiff1d(np.flatnonzero(lab >= 0), b)) == 0 or len(b) >= movable and not len(loose):
        raise DeformationError(f"All {n} vertices are handles: nothing is left to deform.",
                               "Leave some vertices free (a handle is a few vertices, not the whole mesh).")
    held = np.zeros(count, bool)
    held[lab[b][lab[b] >= 0]] = True
    if not held.all():
        sizes = np.bincount(lab[lab >= 0], minlength=count)
        floating = np.flatnonzero(~held)
        raise DeformationError(
            f"{len(floating)} of the mesh's {count} islands ha{'s' if len(floating) == 1 else 've'} no handle "
            f"(sizes {', '.join(str(int(sizes[i])) for i in floating[:5])} vertices): "
            "they would float freely.",
            "Put at least one handle on every island, or keep only the largest island "
            "(repair_mesh(model, keep_largest_island=True)).")
    # cotangent weights; igl's cotmatrix is negative semi-definite
    if weights not in WEIGHTS:
        raise DeformationError(f"Unknown ARAP weights {weights!r}.", f"Use one of {WEIGHTS}.")
    C = igl.cotmatrix(V, F).tocsr()
    C.setdiag(0)
    C.eliminate_zeros()
    Wc = C.tocoo()
    i, j, w = Wc.row, Wc.col, Wc.data           # directed spokes i -> j, weight w_ij
    if weights == "clamped":
        w = np.maximum(w, 0.0)
    A = sp.coo_matrix((w, (i, j)), shape=(n, n)).tocsr()
    L = (sp.diags(np.asarray(A.sum(axis=1)).ravel()) - A).tocsr()   # positive semi-definite
    e = V[i] - V[j]                              # rest spokes
    Ks, Bs = [], []
    for a in range(3):
        # (K_a U)_i = sum_j w_ij e_ij[a] (u_i - u_j)
        off = sp.coo_matrix((-w * e[:, a], (i, j)), shape=(n, n))
        diag = np.bincount(i, weights=w * e[:, a], minlength=n)
        Ks.append((off + sp.diags(diag)).tocsr())
        # (B_a R[:, :, a])_i = 1/2 sum_j w_ij e_ij[a] (R_i + R_j)[:, a]
        offb = sp.coo_matrix((0.5 * w * e[:, a], (i, j)), shape=(n, n))
        Bs.append((offb + sp.diags(0.5 * diag)).tocsr())
    K = sp.vstack(Ks).tocsr()
    B = sp.hstack(Bs).tocsr()
    isb = np.zeros(n, bool)
    isb[b] = True
    isb[loose] = True
    free = np.flatnonzero(~isb)
    L_ff = L[free][:, free].tocsc()
    L_fb = L[free][:, b].tocsr()
    backend, solve_ff = _factor(L_ff, backend)
    rest = float(np.einsum("ij,ij->", V, L @ V)) * 2.0
    return ArapData(V=V, F=F, b=b, free=free, loose=loose, K=K, B_f=B[free].tocsr(), L=L, L_fb=L_fb,
                    rest=rest, backend=backend, _solve_ff=solve_ff)


def _factor(A, backend="auto"):
    """A solver for the SPD system ``A x = y`` (CHOLMOD where installed, else SuperLU)."""
    if backend not in ("auto", "cholmod", "superlu"):
        raise DeformationError(f"Unknown factorisation backend {backend!r}.", "Use 'auto', 'cholmod' or 'superlu'.")
    cholesky = None
    if backend != "superlu":
        try:
            from sksparse.cholmod import cholesky
        except Exception:
            if backend == "cholmod":
                raise DeformationError("CHOLMOD was asked for but scikit-sparse is not installed.",
                                       "pip install scikit-sparse (needs SuiteSparse), or use backend='superlu'.") from None
    if cholesky is not None:
        try:
            return "cholmod", cholesky(A.tocsc())
        except Exception:   # not positive definite enough for CHOLMOD: fall through to LU
            pass
    from scipy.sparse.linalg import splu
    try:
        lu = splu(A.tocsc(), permc_spec="COLAMD")
    except RuntimeError as exc:
        raise DeformationError(f"The deformation system is singular ({exc}).",
                               "Remove degenerate triangles (repair_mesh(model, remove_degenerate=True)) "
                               "and make sure every island has a handle.") from None
    return "superlu", lu.solve


def _check_bc(data: ArapData, bc):
    try:
        bc = np.asarray(bc, dtype=np.float64)
    except (TypeError, ValueError):
        raise DeformationError("Handle positions must be numbers, (k, 3).") from None
    k = len(data.b)
    if bc.shape != (k, 3):
        raise DeformationError(f"Handle positions must have shape ({k}, 3) for {k} handle vertices; got {bc.shape}.",
                               "Give one (x, y, z) per handle vertex, in the order of b.")
    if not np.isfinite(bc).all():
        raise DeformationError("Handle positions contain NaN or infinity.", "Give finite coordinates.")
    lo, hi = data.V.min(axis=0), data.V.max(axis=0)
    size = max(float((hi - lo).max()), 1e-12)
    far = float(np.abs(bc - 0.5 * (lo + hi)).max()) if k else 0.0
    if far > MAX_HANDLE_REACH * size:
        raise DeformationError(f"A handle is {far:.3g} from the mesh, over {MAX_HANDLE_REACH:.0g} times its size "
                               f"({size:.3g}).", "Drag handles to positions near the mesh.")
    return bc


def rotations(data: ArapData, U: np.ndarray, R0: np.ndarray | None = None, exact: bool = True):
    """The local step: per-vertex best rotations for ``U``.

    Parameters
    ----------
    data : ArapData
    U : (n, 3) float64
    R0 : (3n, 3) float64, optional
        Rotations to start from (component-major, as returned), e.g. the last
        iteration's: Newton's method on SO(3) from them
        (:func:`creator_nb.algorithms.deform.rotation_fit.closest_rotations`) needs one or two
        steps where an SVD per vertex starts afresh. Without them, libigl's
        ``fit_rotations`` (an SVD per vertex).
    exact : bool
        False (inside :func:`solve`'s iterations): one Newton step from ``R0`` per vertex, an
        improvement of every rotation rather than the optimum; the iterations converge to
        the same fixed points, since a step vanishes only at the optimal rotation.

    Returns
    -------
    Rstack : (3n, 3) float64
        Component-major: rows ``a * n + i`` hold column ``a`` of ``R_i``.
    S : (3n, 3) float64
        The covariances, component-major.
    """
    S = np.asarray(data.K @ U)
    n = data.n
    if R0 is None:
        import igl
        Rt = igl.fit_rotations(S, False)                 # (3, 3n), block i is R_i
        return np.concatenate([Rt[:, a::3].T for a in range(3)]), S
    # block i of the component-major stack, S.reshape(3, n, 3)[:, i, :], is the matrix whose
    # closest rotation is block i of Rstack in the same layout
    A = np.ascontiguousarray(S.reshape(3, n, 3).transpose(0, 2, 1))
    Q0 = np.ascontiguousarray(np.asarray(R0).reshape(3, n, 3).transpose(0, 2, 1))
    Q = closest_rotations(A, Q0, tol=ROTATION_TOL) if exact else closest_rotations(A, Q0, max_steps=1, exact=False)
    return np.ascontiguousarray(Q.transpose(0, 2, 1)).reshape(3 * n, 3), S


def _energy(data: ArapData, U, Rstack, S) -> float:
    quad = 2.0 * float(np.einsum("ij,ij->", U, data.L @ U))
    return quad - 2.0 * float(np.einsum("ij,ij->", Rstack, S)) + data.rest


def energy(data: ArapData, U) -> float:
    """The spokes ARAP energy of ``U`` (rotations fitted to ``U``).

    Parameters
    ----------
    data : ArapData
    U : (n, 3) float64

    Returns
    -------
    float
        Zero (up to rounding) for a rigid motion of the rest shape; in squared world units.
        The negative cotangent weights of obtuse triangles can make it slightly negative.
    """
    U = np.asarray(U, dtype=np.float64)
    R, S = rotations(data, U)
    return _energy(data, U, R, S)


def vertex_energy(data: ArapData, U) -> np.ndarray:
    """Each vertex's share of the energy, ``sum_j w_ij |(u_i - u_j) - R_i (v_i - v_j)|^2``.

    Returns
    -------
    (n,) float64
        Sums to :func:`energy` (negative cotangent weights can make a few slightly negative).
    """
    U = np.asarray(U, dtype=np.float64)
    n = data.n
    R, S = rotations(data, U)
    d = data.L.diagonal()
    A = sp.diags(d) - data.L                         # off-diagonal weights w_ij
    def spoke_sq(X):
        sq = np.einsum("ij,ij->i", X, X)
        return d * sq - 2.0 * np.einsum("ij,ij->i", X, A @ X) + A @ sq
    cross = np.einsum("ij,ij->i", R, S).reshape(3, n).sum(axis=0)
    return spoke_sq(U) - 2.0 * cross + spoke_sq(data.V)


def _global(data: ArapData, Rstack, bc, U, Lbc=None):
    """The global step: the free vertices minimising the energy for rotations ``Rstack``.

    ``Lbc``, ``data.L_fb @ bc``, is the same for every iteration of a solve.
    """
    Lbc = data.L_fb @ bc if Lbc is None else Lbc
    out = np.array(U, dtype=np.float64, copy=True)
    out[data.b] = bc
    out[data.free] = data._solve_ff(np.asarray(data.B_f @ Rstack) - Lbc)
    return out


def _stack(R, n):
    """One rotation for every vertex, component-major (3n, 3)."""
    return np.concatenate([np.tile(R[:, a], (n, 1)) for a in range(3)])


def remaining_decrease(energies, rate_floor: float = RATE_FLOOR["anderson"]) -> float:
    """How far the energy is estimated to still fall: ``E_k - E*`` from the last decreases.

    Local/global iterations (accelerated or not) converge linearly, so successive decreases
    ``d_k = E_{k-1} - E_k`` shrink by a rate ``rho`` and what remains is the geometric tail
    ``d rho / (1 - rho)``, with ``d`` the mean of the last three decreases (one stalled
    Anderson iteration is not convergence). ``rho`` is the larger of ``rate_floor`` (the decreases of the
    first iterations are those of fast modes, which hide the slow ones) and the geometric
    mean of the last (up to three) ratios ``d_k / d_{k-1}``, ``(d_k / d_{k-3})^(1/3)``
    (accelerated steps make single ratios uneven).

    Parameters
    ----------
    energies : sequence of float
        The energies of the iterates so far, non-increasing.
    rate_floor : float
        The least rate assumed, in [0, 1).

    Returns
    -------
    float
        The estimate (``inf`` before any decrease, or when the decreases are not shrinking).
    """
    d = -np.diff(np.asarray(energies[-5:], dtype=np.float64))
    if not len(d):
        return float("inf")
    last = max(float(d[-1]), 0.0)
    if last == 0.0:
        return 0.0
    step = float(np.mean(d[-3:]))              # one stalled iteration does not stop it
    rho = float(rate_floor)
    if len(d) > 1:
        first = float(d[max(len(d) - 4, 0)])
        if first <= 0.0:
            return float("inf")
        rho = max(rho, (last / first) ** (1.0 / (len(d) - 1 - max(len(d) - 4, 0))))
    if rho >= 1.0:
        return float("inf")
    return step * rho / (1.0 - rho)


def extrapolate(U0, U1, bc0, bc1, bc) -> np.ndarray:
    """A warm start for handle positions ``bc`` from the last two solutions (a secant predictor).

    Continuation along a drag (Allgower and Georg, "Numerical Continuation Methods"): the
    solution moved from ``U0`` to ``U1`` while the handles moved from ``bc0`` to ``bc1``;
    the part of the new handle motion ``bc - bc1`` along that last motion is assumed to
    move the solution as much again, scaled by the projection ``alpha`` (clipped to
    ``[0, 2]``, and 0 when the handles did not move before). The rest of the motion is left
    to :func:`solve`. With a steady drag the prediction is already close to the converged
    shape (on the Armadillo within a few 1e-4 of its energy), where the previous solution is
    several times its energy away.

    Parameters
    ----------
    U0, U1 : (n, 3) float64
        The solutions for ``bc0`` and ``bc1``.
    bc0, bc1, bc : (k, 3) float64
        Handle positions.

    Returns
    -------
    U : (n, 3) float64
        The predicted vertices (``U1`` when no prediction can be made: no earlier motion,
        or non-finite values); its handles are left for :func:`solve` to set.

    Raises
    ------
    DeformationError
        Arrays of the wrong shapes.
    """
    try:
        U0, U1, bc0, bc1, bc = (np.asarray(x, dtype=np.float64) for x in (U0, U1, bc0, bc1, bc))
    except (TypeError, ValueError):
        raise DeformationError("extrapolate needs numeric arrays: two solutions and three handle positions.") from None
    if U0.ndim != 2 or U0.shape[1:] != (3,) or U1.shape != U0.shape:
        raise DeformationError(f"The two solutions must be (n, 3) arrays of one shape; got {U0.shape} and {U1.shape}.")
    if bc1.ndim != 2 or bc1.shape[1:] != (3,) or bc0.shape != bc1.shape or bc.shape != bc1.shape:
        raise DeformationError(f"The handle positions must be (k, 3) arrays of one shape; got {bc0.shape}, "
                               f"{bc1.shape} and {bc.shape}.", "Pass the handles of the same handle set.")
    step, move = bc1 - bc0, bc - bc1
    norm2 = float(np.einsum("ij,ij->", step, step))
    if not (np.isfinite(norm2) and np.isfinite(U1).all() and np.isfinite(U0).all()) or norm2 <= 0.0:
        return U1.copy()
    alpha = float(np.clip(np.einsum("ij,ij->", move, step) / norm2, 0.0, 2.0))
    return U1 + alpha * (U1 - U0)


def rigid_fit(P, Q):
    """The rigid motion ``x -> R x + t`` taking points ``P`` closest to ``Q`` (Kabsch).

    Parameters
    ----------
    P, Q : (k, 3) float64

    Returns
    -------
    R : (3, 3) float64
        A rotation (det +1); the identity for fewer than three points or collinear ones.
    t : (3,) float64
    """
    P = np.asarray(P, dtype=np.float64)
    Q = np.asarray(Q, dtype=np.float64)
    cp, cq = P.mean(axis=0), Q.mean(axis=0)
    R = np.eye(3)
    if len(P) >= 3:
        H = (P - cp).T @ (Q - cq)
        U_, s, Vt = np.linalg.svd(H)
        if s[1] > 1e-9 * max(s[0], TINY):     # not collinear
            D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U_.T)) or 1.0])
            R = Vt.T @ D @ U_.T
    return R, cq - R @ cp


def solve(data: ArapData, bc, initial=None, *, mode: str = "iterative", tol: float = TOL,
          max_iter: int = MAX_ITER, return_info: bool = False, callback=None,
          accelerate: str | None = "anderson", window: int = ANDERSON_M, initial_rotations=None):
    """Deform: the vertex positions ``U`` with ``U[b] = bc`` exactly and the least ARAP energy.

    Parameters
    ----------
    data : ArapData
        From :func:`precompute`.
    bc : (k, 3) float64
        Handle positions, in the order of ``data.b``.
    initial : (n, 3) float64, optional
        Warm start (e.g. the previous frame's ``U``); its rotations are those the local
        step fits to it, so warm starting the positions warm starts the rotations too
        (with the new handle positions already in place). Without one the rest shape starts the
        iterations (as in libigl), moved by the handles' best-fit rigid motion (Kabsch) when
        the handles move nearly as one body (residual below ``RIGID_START`` of their
        displacement), so a rigid motion of the handles gives the rigid result at once.
    mode : {'iterative', 'linear'}
        ``'linear'``: one global solve, rotations fitted to ``initial`` (without one, every
        vertex takes the handles' best-fit rotation: Laplacian editing with a rotation).
        ``'iterative'``: local/global steps until the energy stops falling.
    tol : float
        Stop when the energy is estimated to be within ``tol`` (relative) of the converged
        energy: when :func:`remaining_decrease` is below ``tol |E|``; or when the energy is
        zero up to rounding (a rigid motion). A negative ``tol`` never stops early.
    max_iter : int
        Cap on global solves.
    return_info : bool
        Also return an :class:`ArapResult`.
    callback : callable, optional
        ``callback(iteration, energy)`` after each iteration; returning True stops early.
    accelerate : {'anderson', None}
        ``'anderson'`` (default): Anderson acceleration of the local/global map on the free
        vertices' positions (Peng, Deng, Zhang and Liu 2018), with their energy safeguard:
        an accelerated iterate is kept only if its energy is below the last accepted one,
        else the plain local/global step is taken and the history restarts. The energy therefore never rises and
        the fixed points are the plain method's. ``None``: plain local/global iterations.
    window : int
        Anderson's history length ``m`` (past images combined).
    initial_rotations : (3n, 3) float64, optional
        Rotations near those of ``initial`` (the previous solve's ``info.rotations``): the
        first local step starts its Newton iterations from them instead of an SVD per
        vertex. The result does not depend on them.

    Returns
    -------
    U : (n, 3) float64
    info : ArapResult, when ``return_info``
    """
    if mode not in MODES:
        raise DeformationError(f"Unknown ARAP mode {mode!r}.", f"Use one of {MODES}.")
    if accelerate not in ACCELERATIONS:
        raise DeformationError(f"Unknown ARAP acceleration {accelerate!r}.", f"Use one of {ACCELERATIONS}.")
    if int(window) < 1:
        raise DeformationError(f"The Anderson window must be at least 1; got {window}.",
                               f"Use a small window such as {ANDERSON_M}.")
    bc = _check_bc(data, bc)
    n = data.n
    if initial is None:
        R0, t0 = rigid_fit(data.V[data.b], bc)
        moved = data.V[data.b] @ R0.T + t0
        disp = np.sqrt(np.mean(np.sum((bc - data.V[data.b]) ** 2, axis=1)))
        resid = np.sqrt(np.mean(np.sum((bc - moved) ** 2, axis=1)))
        if resid > RIGID_START * disp:        # the handles do not move as one: start at rest, as libigl
            R0, t0 = np.eye(3), np.zeros(3)
        U = data.V @ R0.T + t0
        U[data.b] = bc
        if mode == "linear":
            U = _global(data, _stack(R0, n), bc, U)
    else:
        U = np.asarray(initial, dtype=np.float64)
        if U.shape != (n, 3) or not np.isfinite(U).all():
            raise DeformationError(f"The initial guess must be a finite ({n}, 3) array; got {U.shape}.",
                                   "Pass the previous frame's vertices, or None.")
        U = U.copy()
        U[data.b] = bc
        if mode == "linear":
            U = _global(data, rotations(data, U)[0], bc, U)
    if mode == "linear":
        info = ArapResult([energy(data, U)], 1, True)
        return (U, info) if return_info else U
    its = 0
    energies = []
    floor = ROUNDING * max(data.rest, TINY)     # rigid, up to rounding
    converged = False
    rejected = 0
    m = int(window)
    # Anderson works on whole (3n,) vectors: handle and loose rows of images and residuals are
    # constant (zero differences), so the combinations keep the handles exact, without gathers
    dG = np.empty((m, 3 * n)) if accelerate == "anderson" else None   # Anderson history (rows):
    dF = np.empty_like(dG) if dG is not None else None                    # differences of images, residuals
    kept, slot = 0, 0
    g_prev = f_prev = None
    Lbc = data.L_fb @ bc
    R0 = None
    if initial_rotations is not None and initial is not None:
        R0 = np.asarray(initial_rotations, dtype=np.float64)
        if R0.shape != (3 * n, 3) or not np.isfinite(R0).all():
            raise DeformationError(f"initial_rotations must be a finite ({3 * n}, 3) array; got {R0.shape}.",
                                   "Pass the previous solve's info.rotations, or None.")
        Q = R0.reshape(3, n, 3)
        gram = np.einsum("ain,ajn->ijn", Q.transpose(0, 2, 1), Q.transpose(0, 2, 1))
        if np.abs(gram - np.eye(3)[:, :, None]).max() > 1e-6:
            raise DeformationError("initial_rotations are not rotations (their blocks are not orthonormal).",
                                   "Pass the previous solve's info.rotations, or None.")
    R, S = rotations(data, U, R0)
    E = _energy(data, U, R, S)
    was_close = False
    while True:
        energies.append(E)
        if callback is not None and callback(its, E):
            break
        close = len(energies) > 1 and remaining_decrease(energies, RATE_FLOOR[accelerate]) <= tol * max(abs(E), floor)
        # twice in a row: a stalled accelerated iteration alone is not convergence, nor is a
        # first small decrease (slow modes hide behind it, and a drag would carry them on)
        if abs(E) <= floor or (close and was_close):
            converged = True
            break
        was_close = close
        if its >= max_iter:
            break
        G = _global(data, R, bc, U, Lbc)      # the plain local/global image of U
        its += 1
        if accelerate == "anderson":
            g = G.ravel()
            f = g - U.ravel()
            if g_prev is not None:
                np.subtract(g, g_prev, out=dG[slot])
                np.subtract(f, f_prev, out=dF[slot])
                slot, kept = (slot + 1) % m, min(kept + 1, m)
            g_prev, f_prev = g, f
            if kept:
                # theta = argmin |f - dF theta| by its (kept x kept) normal equations, columns scaled
                # to unit length; x = g - dG theta (Peng et al., the difference form of Anderson's update)
                Fk = dF[:kept]
                gram = Fk @ Fk.T
                scale = np.sqrt(np.diag(gram))
                scale[scale == 0] = 1.0
                theta = np.linalg.lstsq(gram / np.outer(scale, scale), (Fk @ f) / scale, rcond=1e-10)[0] / scale
                if np.all(np.isfinite(theta)):
                    Ua = (g - theta @ dG[:kept]).reshape(n, 3)
                    Ra, Sa = rotations(data, Ua, R, exact=False)
                    Ea = _energy(data, Ua, Ra, Sa)
                    if Ea < E:                    # the safeguard: accept only a lower energy
                        U, R, S, E = Ua, Ra, Sa, Ea
                        continue
                rejected += 1
                kept, slot = 0, 0                 # and the history restarts (Peng et al.)
        U = G
        R, S = rotations(data, U, R, exact=False)
        E = _energy(data, U, R, S)
    info = ArapResult(energies, its, converged, rejected, R)
    return (U, info) if return_info else U
