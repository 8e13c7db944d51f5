"""Exact integration of coupled equations ``M x'' + C x' + K x = f``, rigid-body modes apart.

``M`` symmetric positive definite, ``K`` symmetric (singular allowed: rigid-body modes), ``C``
any (non-proportional, non-symmetric). Split "precompute, then step":
:func:`coupled_recurrence` (eigen-decompositions and the exact modal recurrences, a
:class:`CoupledPlan`), then :func:`march_coupled` (both in :func:`solve_coupled`). Forces are
one load case ``(n, n_t)`` or a batch ``(n_cases, n, n_t)``, linear between samples; the
response is exact for that force up to roundoff.

The rigid-body modes are integrated exactly as double integrals, apart from the elastic ones,
so that their growth under a net force cannot leak into the elastic response through the
roundoff of the data (see :func:`coupled_recurrence`). This is what reanalyses with the
projected damping rely on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_finite, require_shape, require_square, require_symmetric
from recla.dynamics.complex_modes import complex_modes
from recla.dynamics.foh import complex_weights
from recla.dynamics.kernels import Backend, accel_direct, compiled, march_complex
from recla.dynamics.response import (
    Initial,
    Response,
    batched_force,
    check_initial,
    check_step,
    finished,
    initial_state,
    output_arrays,
)
from recla.dynamics.rigid import EPS, rigid_threshold
from recla.tolerances import FLOOR_FACTOR, RIGID_DAMPING_RTOL, RIGID_HZ
from recla.values import Value

Array = NDArray[np.float64]

BLOCK_STEPS = 2048
"""Time steps per block of matrix products in :func:`march_coupled` (speed only)."""


@dataclass(frozen=True, eq=False, kw_only=True)
class CoupledPlan(Value):
    """The exact recurrences of ``M x'' + C x' + K x = f`` in complex and rigid-body modes.

    Attributes
    ----------
    h : float
        Time step, s.
    omega2 : (n,) array
        ``w^2`` of ``K phi = w^2 M phi``, ascending (rad^2/s^2).
    rigid : (nr,) int array
        Modal indices of the rigid-body modes integrated apart (undamped ones).
    rigid_modes : (n,) bool array
        Every rigid-body mode, apart or not (a damped one stays with the elastic modes): they
        start at rest under ``initial="static"``.
    phi_inv : (n, n) array
        ``Phi^T M``: physical to modal coordinates (initial conditions).
    phi_t : (n, n) array
        ``Phi^T``: physical to modal forces (static initial conditions).
    elastic : (ne,) int array
        Modal indices of the other modes, the complex set.
    coef : (3, 2, nk) array
        Real and imaginary parts of ``E, P, Q`` of the kept complex modes.
    left : (nk, 2 ne) complex array
        Their rows of ``U^-1`` (initial conditions).
    sigma : (ne,) array
        The displacement scaling of the complex set's state ``[sigma q; q']``.
    win_t : (n, 2 nk + nr) array
        Physical force to the inputs ``[Re w, Im w, g_r]`` (transposed).
    out_d, out_v : arrays
        ``[q_r, Re y, Im y]`` to ``d``, and ``[Re y, Im y, q_r']`` to ``v``.
    out_a : array or None
        ``[Re y, Im y]`` to ``a - M^-1 f`` (``accel == "modal"``).
    accel : {"direct", "modal"}
        ``"direct"``: ``a = M^-1 (f - C v - K d)`` (diagonal ``M`` and ``K``); ``"modal"``:
        ``a = out_a y + M^-1 f``.
    minv : (n,) array or None
        Diagonal of ``M^-1`` when ``M`` is diagonal, else None.
    minv_full : (n, n) array or None
        ``M^-1 = Phi Phi^T`` otherwise.
    C : (n, n) array
        The damping of the direct acceleration, rows and columns of the rigid-body DOFs apart
        zeroed (as integrated).
    k_diag : (n,) array or None
        The diagonal of ``K`` for the direct acceleration, likewise.
    rcond : float
        Reciprocal condition number of the complex eigenvectors (1 without any).
    """

    h: float
    omega2: Array
    rigid: NDArray[np.int64]
    rigid_modes: NDArray[np.bool_]
    phi_inv: Array
    phi_t: Array
    elastic: NDArray[np.int64]
    coef: Array
    left: NDArray[np.complex128]
    sigma: Array
    win_t: Array
    out_d: Array
    out_v: Array
    out_a: Array | None
    accel: Literal["direct", "modal"]
    minv: Array | None
    minv_full: Array | None
    C: Array
    k_diag: Array | None
    rcond: float

    @property
    def n(self) -> int:
        """The number of DOFs."""
        return int(self.omega2.size)

    @property
    def nk(self) -> int:
        """The number of complex modes stepped (one per conjugate pair)."""
        return int(self.coef.shape[2])

    @property
    def nr(self) -> int:
        """The number of rigid-body modes integrated apart."""
        return int(self.rigid.size)


def _matrix(A: ArrayLike, name: str, n: int | None = None) -> Array:
    A = np.asarray(A, dtype=np.float64)
    require_square(A, name)
    if n is not None:
        require_shape(A, (n, n), name)
    require_finite(A, name)
    return A


def _is_diagonal(A: Array) -> bool:
    return bool(np.count_nonzero(A - np.diag(np.diag(A))) == 0)


def _modal_basis(M: Array, K: Array, C: Array) -> tuple[Array, Array, Array, Array, Array]:
    """``w^2`` ascending, ``Phi``, ``Phi^T M``, ``Phi^T C Phi`` and the rigid-body threshold."""
    n = M.shape[0]
    if _is_diagonal(M) and _is_diagonal(K):
        m = np.diag(M)
        if m.min(initial=1.0) <= 0:
            raise fault("M", f"is not positive definite: it has the diagonal entry {m.min():.3g}")
        s = 1.0 / np.sqrt(m)
        omega2 = np.diag(K) * s * s
        order = np.argsort(omega2, kind="stable")
        omega2 = omega2[order]
        Phi = np.zeros((n, n))
        Phi[order, np.arange(n)] = s[order]
        phi_inv = np.zeros((n, n))
        phi_inv[np.arange(n), order] = 1.0 / s[order]
        Cq = (C * s[:, None] * s[None, :])[np.ix_(order, order)]
        threshold = (2 * np.pi * RIGID_HZ) ** 2 + FLOOR_FACTOR * EPS * np.abs(omega2)
        return omega2, Phi, phi_inv, Cq, threshold
    try:
        omega2, Phi = la.eigh(K, M)
    except la.LinAlgError:
        raise fault("M", "is not positive definite") from None
    threshold = rigid_threshold(Phi, K, (2 * np.pi * RIGID_HZ) ** 2)
    return omega2, Phi, Phi.T @ M, Phi.T @ C @ Phi, threshold


def _times(Phi: Array, X: NDArray[np.complex128], permutation: bool) -> tuple[Array, Array]:
    """``Phi @ X`` as its real and imaginary parts: two real products (half the flops of a
    complex one), or a scatter of scaled rows when ``Phi`` is a scaled permutation (diagonal
    ``M`` and ``K``)."""
    if not permutation:
        return Phi @ X.real, Phi @ X.imag
    rows = np.argmax(Phi != 0, axis=0)  # the one nonzero of each column
    scaled = X * Phi[rows, np.arange(Phi.shape[1])][:, None]
    re, im = np.zeros((Phi.shape[0], X.shape[1])), np.zeros((Phi.shape[0], X.shape[1]))
    re[rows], im[rows] = scaled.real, scaled.imag
    return re, im


def coupled_recurrence(M: ArrayLike, C: ArrayLike, K: ArrayLike, h: float) -> CoupledPlan:
    """Precompute the exact recurrences of ``M x'' + C x' + K x = f``.

    Parameters
    ----------
    M : (n, n) array_like
        Mass, symmetric positive definite.
    C : (n, n) array_like
        Damping: any (non-proportional, non-symmetric).
    K : (n, n) array_like
        Stiffness, symmetric; may be singular (rigid-body modes).
    h : float
        Time step, s.

    Returns
    -------
    CoupledPlan

    Notes
    -----
    1. *Modal coordinates.* ``K Phi = M Phi W``, ``Phi^T M Phi = I`` (``scipy.linalg.eigh``);
       when ``M`` and ``K`` are diagonal, ``Phi = M^-1/2`` (reordered) and no eigensolution
       is needed. Modal damping ``Cq = Phi^T C Phi``.
    2. *Rigid-body partition.* A mode is rigid by recla's rule (:mod:`recla.dynamics.rigid`:
       ``w^2`` below ``(2 pi RIGID_HZ)^2`` plus the arithmetic's floor). Those whose rows and
       columns of ``Cq`` are below :data:`~recla.tolerances.RIGID_DAMPING_RTOL` of its largest
       entry obey ``q_r'' = g_r = Phi_r^T f``, integrated exactly twice; they never enter an
       eigensolution. Real data put roundoff there: a projected damping has rigid rows of about
       1e-12 of its largest entry, and rigid modes keep ``w^2`` of about 1e-7. Integrated
       faithfully (as the dense state-space recurrence does), the coupling ``C_er q_r'`` grows
       with the rigid-body velocity and feeds the elastic modes, and the roundoff stiffness
       bends the drift: 3.2e-5 of the elastic peak was measured that way against pyyeti under
       a net thrust. Dropped, as pyyeti drops it, the elastic response agrees with pyyeti to
       1e-11. A damped rigid-body mode (a dashpot to ground) stays in the complex set, which
       is exact for it (eigenvalues 0 and ``-c`` are distinct).
    3. *Complex set* ``q_e'' + Ce q_e' + We q_e = g_e``: complex modes
       (:func:`recla.dynamics.complex_modes.complex_modes`) ``y' = lam y + w``,
       ``w = U^-1[:, ne:] g_e``, each stepped by the exact scalar FOH recurrence
       ``y_{k+1} = E y_k + P w_k + Q w_{k+1}`` (:func:`recla.dynamics.foh.complex_weights`).
    4. *Folding.* Every change of coordinates is folded into real matrices built once:
       ``d = Phi_r q_r + Phi_e sigma^-1 U_top y``, ``v = Phi_r q_r' + Phi_e U_bot y`` (the
       factor 2 and the real part of conjugate pairs in their columns) and
       ``w = U^-1[:, ne:] Phi_e^T f``. The acceleration is ``a = M^-1 (f - C v - K d)`` when
       ``M`` and ``K`` are diagonal (one n x n product), with the rigid DOFs' roundoff
       stiffness and damping zeroed as in the integration, else
       ``a = Phi_e U_bot diag(lam) y + M^-1 f`` (since ``q_e'' = U_bot y'``,
       ``U_bot U^-1[:, ne:] = I`` and ``Phi Phi^T = M^-1``).
    """
    h = check_step(h)
    M = _matrix(M, "M")
    n = M.shape[0]
    C = _matrix(C, "C", n)
    K = _matrix(K, "K", n)
    require_symmetric(M, "M")
    require_symmetric(K, "K")
    M, K = (M + M.T) / 2, (K + K.T) / 2
    diagonal = _is_diagonal(M) and _is_diagonal(K)
    omega2, Phi, phi_inv, Cq, threshold = _modal_basis(M, K, C)

    candidates = np.flatnonzero(omega2 <= threshold)
    c_max = np.abs(Cq).max(initial=0.0)
    coupling = np.maximum(np.abs(Cq[candidates]).max(axis=1, initial=0.0),
                          np.abs(Cq[:, candidates]).max(axis=0, initial=0.0))
    rigid = candidates[coupling <= RIGID_DAMPING_RTOL * c_max]
    elastic = np.setdiff1d(np.arange(n), rigid)
    Phi_r, Phi_e = Phi[:, rigid], Phi[:, elastic]

    We = np.where(omega2[elastic] <= threshold[elastic], 0.0, omega2[elastic])
    modes = complex_modes(We, Cq[np.ix_(elastic, elastic)]) if elastic.size else None
    if modes is not None:
        ne = elastic.size
        Td_r, Td_i = _times(Phi_e, modes.right[:ne] * (modes.factor / modes.sigma[:, None]),
                            diagonal)
        Tv_r, Tv_i = _times(Phi_e, modes.right[ne:] * modes.factor, diagonal)
        Tin_r, Tin_i = _times(Phi_e, modes.left[:, ne:].T, diagonal)  # (U^-1[:, ne:] Phi_e^T)^T
        lam, left, sigma, rcond = modes.lam, modes.left, modes.sigma, modes.rcond
    else:
        Td_r = Td_i = Tv_r = Tv_i = Tin_r = Tin_i = np.zeros((n, 0))
        lam = np.zeros(0, dtype=np.complex128)
        left, sigma, rcond = np.zeros((0, 0), dtype=np.complex128), np.zeros(0), 1.0
    E, P, Q = complex_weights(lam, h)
    coef = np.ascontiguousarray(np.stack([np.stack([x.real, x.imag]) for x in (E, P, Q)]))

    C_direct, k_diag, out_a = C, None, None
    if diagonal:  # rigid DOFs lose their roundoff stiffness, those apart their damping too
        k_diag = np.diag(K).copy()
        k_diag[Phi[:, candidates].any(axis=1)] = 0.0
        dofs = np.flatnonzero(Phi_r.any(axis=1))
        if dofs.size:
            C_direct = C.copy()
            C_direct[dofs, :] = 0.0
            C_direct[:, dofs] = 0.0
    else:  # Phi_e U_bot diag(lam): Re and -Im of (Tv_r + i Tv_i) lam
        out_a = np.hstack([Tv_r * lam.real - Tv_i * lam.imag,
                           -(Tv_r * lam.imag + Tv_i * lam.real)])
    rigid_modes = np.zeros(n, dtype=bool)
    rigid_modes[candidates] = True
    return CoupledPlan(
        h=h, omega2=omega2, rigid=rigid, rigid_modes=rigid_modes, phi_inv=phi_inv,
        phi_t=np.ascontiguousarray(Phi.T), elastic=elastic, coef=coef, left=left, sigma=sigma,
        win_t=np.hstack([Tin_r, Tin_i, Phi_r]),
        out_d=np.hstack([Phi_r, Td_r, -Td_i]),
        out_v=np.hstack([Tv_r, -Tv_i, Phi_r]),
        out_a=out_a, accel="direct" if diagonal else "modal",
        minv=1.0 / np.diag(M) if _is_diagonal(M) else None,
        minv_full=None if _is_diagonal(M) else Phi @ Phi.T,
        C=np.ascontiguousarray(C_direct), k_diag=k_diag, rcond=rcond,
    )


def _modal_initial(plan: CoupledPlan, f: Array, initial: Initial, d0: ArrayLike | None,
                   v0: ArrayLike | None) -> tuple[Array, Array]:
    """Modal initial displacements and velocities, (n_cases, n) each."""
    n_cases, n = f.shape[0], plan.n
    qd0 = initial_state(v0, n_cases, n, "v0") @ plan.phi_inv.T
    if initial == "static":
        g0 = f[:, :, 0] @ plan.phi_t.T
        safe = np.where(plan.rigid_modes, 1.0, plan.omega2)
        return np.where(plan.rigid_modes, 0.0, g0 / safe), qd0
    return initial_state(d0, n_cases, n, "d0") @ plan.phi_inv.T, qd0


def march_coupled(
    plan: CoupledPlan,
    force: ArrayLike,
    *,
    initial: Initial = "rest",
    d0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    backend: Backend = "auto",
    block: int = BLOCK_STEPS,
    out: Response | None = None,
) -> Response:
    """March the recurrences of ``plan`` under ``force``.

    Parameters
    ----------
    plan : CoupledPlan
    force : (n, n_t) or (n_cases, n, n_t) array_like
        Forces at ``t_k = k h``, linear between samples.
    initial : {"rest", "static"}
        ``"static"``: the elastic modes start in static equilibrium with the first force
        sample, ``q_e(0) = g_e(0) / w_e^2``, the rigid-body modes at 0 (pyyeti's ``static_ic``
        with ``pre_eig``). Not with ``d0``; ``v0`` still applies.
    d0, v0 : (n,) or (n_cases, n) array_like, optional
        Initial displacement and velocity, physical coordinates (default 0).
    backend : {"auto", "numba", "numpy"}
        The stepping loop (:data:`recla.dynamics.kernels.Backend`); the matrix products are
        BLAS either way.
    block : int
        Time steps per block of matrix products (speed only).
    out : Response, optional
        C-contiguous float64 outputs of the result's shape to write into (reused memory).

    Returns
    -------
    Response
        ``x, x', x''`` of the force's shape.

    Notes
    -----
    Per block of ``T`` samples: ``W = f^T win_t`` (one product), the modal march
    (:func:`recla.dynamics.kernels.march_complex`), then ``d = out_d Y`` and ``v = out_v Y``
    written straight into the outputs, and the acceleration (one more product). Per step
    that is about ``7 n^2`` multiply-adds for ``n`` elastic modes (``2 n^2`` each for the
    inputs, ``d`` and ``v``, ``n^2`` for ``C v``), all real GEMMs of ``T`` columns; the
    working memory beyond the outputs is two ``T x 2n`` blocks (33 MB at n = 500).

    The products are the floor of this march: ``d`` and ``v`` are two independent dense maps
    of the ``2 n`` modal states, and the inputs a dense map of the ``n`` forces, so no basis of
    the modes lowers the count (one per pair of 2 x 2 real blocks can only mix columns within
    a pair). Stacking ``d`` and ``v`` into one product was measured no faster. At 500 modes
    x 20,000 steps they are 7e10 flops, 1.5-1.7 s at one core's measured DGEMM rate of
    43-47 GFLOP/s; the stepping loop itself is about 0.09 s.
    """
    check_initial(initial, d0)
    f, batched = batched_force(force, plan.n)
    n_cases, n, nt = f.shape
    nk, nr, ne = plan.nk, plan.nr, plan.elastic.size
    two = 2 * nk
    kernels = compiled(backend)
    d, v, a = output_arrays(f.shape, out)
    q0, qd0 = _modal_initial(plan, f, initial, d0, v0)
    block = max(1, min(int(block), nt))
    Wt = np.empty((block, two + nr))
    Yt = np.empty((block, two + 3 * nr))
    tmp = np.empty((n, block)) if plan.minv_full is not None else None
    for case in range(n_cases):
        y = np.zeros(two + 2 * nr)
        if ne:
            s0 = np.concatenate([plan.sigma * q0[case, plan.elastic], qd0[case, plan.elastic]])
            if np.any(s0):
                y0 = plan.left @ s0
                y[:nk], y[nk:two] = y0.real, y0.imag
        y[two : two + nr] = q0[case, plan.rigid]
        y[two + nr :] = qd0[case, plan.rigid]
        wp = np.zeros(two + nr)
        fc, dc, vc, ac = f[case], d[case], v[case], a[case]
        for j0 in range(0, nt, block):
            m = min(block, nt - j0)
            cols = slice(j0, j0 + m)
            np.matmul(fc[:, cols].T, plan.win_t, out=Wt[:m])
            march_complex(plan.coef, plan.h, Wt, m, j0 == 0, y, wp, Yt, nk, nr, kernels)
            np.matmul(plan.out_d, Yt[:m, : nr + two].T, out=dc[:, cols])
            np.matmul(plan.out_v, Yt[:m, nr : 2 * nr + two].T, out=vc[:, cols])
            if plan.accel == "direct":
                assert plan.k_diag is not None and plan.minv is not None
                np.matmul(plan.C, vc[:, cols], out=ac[:, cols])
                accel_direct(fc, dc, ac, plan.k_diag, plan.minv, j0, m, kernels)
                continue
            assert plan.out_a is not None
            np.matmul(plan.out_a, Yt[:m, nr : nr + two].T, out=ac[:, cols])
            if plan.minv is not None:
                ac[:, cols] += plan.minv[:, None] * fc[:, cols]
            else:
                assert plan.minv_full is not None and tmp is not None
                np.matmul(plan.minv_full, fc[:, cols], out=tmp[:, :m])
                ac[:, cols] += tmp[:, :m]
    return finished(f, d, v, a, batched)


def solve_coupled(
    M: ArrayLike, C: ArrayLike, K: ArrayLike, force: ArrayLike, h: float, **options: Any
) -> Response:
    """Response of ``M x'' + C x' + K x = f``: :func:`coupled_recurrence`, then
    :func:`march_coupled`.

    Parameters
    ----------
    M, C, K, h
        As for :func:`coupled_recurrence`.
    force : (n, n_t) or (n_cases, n, n_t) array_like
        Forces at ``t_k = k h``, N, linear between samples.
    **options
        ``initial``, ``d0``, ``v0``, ``backend``, ``block``, ``out`` of :func:`march_coupled`.

    Returns
    -------
    Response
        ``x``, ``x'``, ``x''`` of the force's shape (from rest unless told otherwise).
    """
    return march_coupled(coupled_recurrence(M, C, K, h), force, **options)
