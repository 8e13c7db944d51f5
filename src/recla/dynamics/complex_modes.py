"""Complex modes of a damped modal system ``q'' + C q' + W q = g`` (W diagonal, C full).

:func:`complex_modes` diagonalises the first-order form of the elastic modes of a coupled
system (:mod:`recla.dynamics.coupled`): one eigen-decomposition, then each complex mode steps
on its own with an exact scalar recurrence (:func:`recla.dynamics.foh.complex_weights`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray
from scipy.linalg import lapack

from recla.dynamics.perturbed_modes import perturbed_modes
from recla.errors import NumericalError
from recla.tolerances import (
    DAMPING_SYMMETRY_RTOL,
    DEFECTIVE_RCOND,
    LEFT_EIGENVECTOR_RTOL,
    PERTURBED_MIN_MODES,
)
from recla.values import Value

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


class DefectiveModesWarning(UserWarning):
    """The complex modes are nearly defective: the exact recurrences lose accuracy."""


@dataclass(frozen=True, eq=False, kw_only=True)
class ComplexModes(Value):
    """The kept complex modes of ``s' = A s + [0; g]``, ``s = [sigma q; q']``.

    Attributes
    ----------
    lam : (nk,) complex array
        Eigenvalues, one per complex-conjugate pair (``Im lam >= 0``; real ones too).
    right : (2 ne, nk) complex array
        Their right eigenvectors ``U[:, kept]``.
    left : (nk, 2 ne) complex array
        The matching rows of ``U^-1``.
    factor : (nk,) array
        2 for a mode standing for a conjugate pair (the pair sums to twice its real part),
        1 for a real eigenvalue.
    sigma : (ne,) array
        The displacement scaling of the state.
    rcond : float
        Reciprocal condition number of the eigenvectors (see :func:`complex_modes`).
    """

    lam: CArray
    right: CArray
    left: CArray
    factor: Array
    sigma: Array
    rcond: float

    @property
    def nk(self) -> int:
        """The number of kept complex modes."""
        return int(self.lam.size)


def complex_modes(W: Array, C: Array, *, perturbation: bool = True) -> ComplexModes:
    """Diagonalise ``q'' + C q' + W q = g`` in first-order form.

    Parameters
    ----------
    W : (ne,) array
        Modal stiffnesses ``omega^2`` (rad^2/s^2), > 0 except for damped rigid-body modes.
    C : (ne, ne) array
        Modal damping (any: symmetric or not, non-proportional).
    perturbation : bool
        Try the refinement from the undamped modes first (see Notes); ``False`` goes
        straight to ``dgeev``.

    Returns
    -------
    ComplexModes

    Notes
    -----
    The state ``s = [sigma q; q']``, ``sigma = sqrt(W)``, obeys ``s' = A s + [0; g]`` with

        A = [[0, diag(sigma)], [-diag(W / sigma), -C]],

    a skew-symmetric matrix plus the damping: nearly normal for light damping, so its
    eigenvectors ``U`` are well conditioned (3.7 for 200 modes spanning a factor 164 in
    frequency, where pyyeti's unscaled ``[[-C, -W], [I, 0]]`` gives 1.8e3). With
    ``A U = U diag(lam)``, ``y = U^-1 s`` obeys ``y_j' = lam_j y_j + w_j``,
    ``w = U^-1[:, ne:] g``. For real ``A`` the eigenvalues come in conjugate pairs whose
    contributions are conjugate: only the one with ``Im lam > 0`` is stepped, and twice its
    real part taken.

    *The dense eigen-solution* is one real LAPACK ``dgeev`` (Hessenberg reduction, Francis QR,
    right eigenvectors only, optimal workspace), the dominant cost of a coupled set-up: about
    ``25 (2 ne)^3`` flops, 1.5-2 s at ``ne = 500`` on one core, as much as pyyeti's
    ``pre_eig`` spends on the same size. LAPACK stores a conjugate pair as the real and
    imaginary parts of its first vector in two real columns; only the kept vectors are formed
    as complex (the full complex ``U`` only on the LU path below).

    *Refinement from the undamped modes.* For symmetric ``C``, ``sigma^2 = W`` (no
    rigid-body mode) and at least :data:`~recla.tolerances.PERTURBED_MIN_MODES` modes,
    :func:`recla.dynamics.perturbed_modes.perturbed_modes` is tried first: the ``ne``
    eigenpairs with ``Im lam > 0`` of ``lam^2 x + lam C x + W x = 0`` from each mode's own
    damping, refined all at once by products, close frequencies solved together; then
    ``u_j = [sigma x_j; lam_j x_j]`` (unit) and the left eigenvectors from the J-symmetry
    below. It is accepted only when every residual ``||A u_j - lam_j u_j||`` is at the level
    ``dgeev`` attains and the probe below passes; otherwise (a mode near critical damping, a
    large cluster of strongly coupled modes, no convergence within a few steps) ``dgeev``
    is used. At ``ne = 500`` it takes 0.5 s of CPU against 1.9 s for ``dgeev`` (0.04 s
    against 0.11 s for the 173 elastic modes of the SC-LV system; docs/benchmarks.md).

    *Left eigenvectors without a factorisation.* For symmetric ``C`` and ``sigma^2 = W``,
    ``J A`` is symmetric for ``J = diag(I, -I)``, so ``J u_j`` is a left eigenvector of
    ``lam_j`` and ``U^-1 = diag(1 / u_j^T J u_j) U^T J`` for distinct eigenvalues. A random
    probe ``U (U^-1 x) = x`` checks it (over the kept modes: ``U U^-1 x`` is the sum of
    ``factor_j Re(u_j (U^-1 x)_j)``); on failure (repeated eigenvalues, whose eigenvectors
    LAPACK returns in no particular basis) or for non-symmetric ``C``, an LU factorisation of
    ``U`` gives the rows kept. ``rcond`` is ``min_j |u_j^T J u_j|`` for unit eigenvectors
    (the reciprocal of the largest eigenvalue condition number) on the first path, LAPACK's
    1-norm estimate on the second; below
    :data:`~recla.tolerances.DEFECTIVE_RCOND` a :class:`DefectiveModesWarning` says the
    modes are nearly defective (coupled critical damping).
    """
    ne = W.size
    w_max = np.sqrt(max(float(W.max(initial=0.0)), 0.0))
    sigma = np.sqrt(np.maximum(W, 0.0))
    sigma = np.maximum(sigma, 1e-6 * w_max if w_max > 0 else 1.0)
    found = None
    if perturbation and ne >= PERTURBED_MIN_MODES and _j_symmetric(C, W, sigma):
        found = _perturbed(W, C, sigma)
    if found is None:
        found = _dense(W, C, sigma)
    lam, right, factor, left, rcond = found
    if rcond < DEFECTIVE_RCOND:
        warnings.warn(DefectiveModesWarning(
            f"the complex modes are nearly defective (rcond {rcond:.1e}: coupled critical "
            "damping, or a weakly damped rigid-body mode); expect a loss of accuracy"),
            stacklevel=3)
    return ComplexModes(lam=lam, right=right, left=left, factor=factor, sigma=sigma,
                        rcond=rcond)


def _perturbed(W: Array, C: Array, sigma: Array
               ) -> tuple[CArray, CArray, Array, CArray, float] | None:
    """The modes by :func:`~recla.dynamics.perturbed_modes.perturbed_modes`, or ``None``."""
    pairs = perturbed_modes(W, C)
    if pairs is None:
        return None
    lam, X = pairs
    right = np.vstack([sigma[:, None] * X, X * lam])
    right /= np.linalg.norm(right, axis=0)
    factor = np.full(lam.size, 2.0)
    left = _j_left(right, factor)
    if left is None:
        return None
    return lam, right, factor, left[0], left[1]


def _dense(W: Array, C: Array, sigma: Array) -> tuple[CArray, CArray, Array, CArray, float]:
    """The modes from one real ``dgeev`` of the state matrix (see :func:`complex_modes`)."""
    ne = W.size
    A = np.zeros((2 * ne, 2 * ne), order="F")  # LAPACK's order: overwritten, not copied
    A[:ne, ne:] = np.diag(sigma)
    A[ne:, :ne] = -np.diag(W / sigma)
    A[ne:, ne:] = -C
    work, info = lapack.dgeev_lwork(2 * ne, compute_vl=0, compute_vr=1)
    lwork = max(int(work) if info == 0 else 0, 8 * ne, 1)  # optimal: blocked reductions
    wr, wi, _, vr, info = lapack.dgeev(A, compute_vl=0, compute_vr=1, lwork=lwork,
                                       overwrite_a=1)
    if info != 0:
        raise NumericalError(f"the eigen-solution of the damped modes failed (LAPACK dgeev "
                             f"info {info})", parameter="C")
    kept = np.flatnonzero(wi >= 0)
    if 2 * kept.size - np.count_nonzero(wi == 0) != 2 * ne:
        raise NumericalError("the eigenvalues of the damped modes do not come in conjugate "
                             "pairs", parameter="C")
    lam = wr[kept] + 1j * wi[kept]
    right = _kept_eigenvectors(vr, wi, kept)
    factor = np.where(lam.imag > 0, 2.0, 1.0)
    left, rcond = _left_eigenvectors(right, factor, vr, wi, C, W, sigma)
    return lam, right, factor, left, rcond


def _kept_eigenvectors(vr: Array, wi: Array, kept: NDArray[np.int64]) -> CArray:
    """The complex eigenvectors ``U[:, kept]`` from LAPACK's real storage: a pair's columns
    ``j, j + 1`` hold the real and imaginary parts of the one with ``Im lam > 0``."""
    right = vr[:, kept].astype(np.complex128)
    pair = wi[kept] > 0
    right[:, pair] += 1j * vr[:, kept[pair] + 1]
    return right


def _full_eigenvectors(vr: Array, wi: Array) -> CArray:
    """Every column of ``U`` (conjugate pairs both), as ``scipy.linalg.eig`` returns them."""
    U = vr.astype(np.complex128)
    first = np.flatnonzero(wi > 0)
    U[:, first] += 1j * vr[:, first + 1]
    U[:, first + 1] = U[:, first].conj()
    return U


def _j_symmetric(C: Array, W: Array, sigma: Array) -> bool:
    """Whether ``J A`` is symmetric: ``C`` symmetric and ``sigma^2 = W``."""
    scale = np.abs(C).max(initial=0.0)
    symmetric = np.abs(C - C.T).max(initial=0.0) <= DAMPING_SYMMETRY_RTOL * scale
    return bool(symmetric and np.allclose(sigma * sigma, W, rtol=1e-14, atol=0))


def _j_left(right: CArray, factor: Array) -> tuple[CArray, float] | None:
    """The rows of ``U^-1`` of the kept modes from the J-symmetry and ``rcond``, or ``None``
    when they fail the probe (see :func:`complex_modes`)."""
    ne = right.shape[0] // 2
    JU = right.copy()
    JU[ne:] *= -1.0
    dj = np.einsum("ij,ij->j", right, JU)
    if np.abs(dj).min() <= 1e3 * np.finfo(float).eps:
        return None
    left_t = JU / dj  # column j: (J u_j) / (u_j^T J u_j)
    x = np.random.default_rng(12345).standard_normal(2 * ne)
    # U U^-1 x over every mode: a conjugate pair contributes twice the real part
    residual = (right @ (factor * (left_t.T @ x))).real - x
    if np.abs(residual).max() >= LEFT_EIGENVECTOR_RTOL * np.abs(x).max():
        return None
    return np.ascontiguousarray(left_t.T), float(np.abs(dj).min())


def _left_eigenvectors(right: CArray, factor: Array, vr: Array, wi: Array, C: Array, W: Array,
                       sigma: Array) -> tuple[CArray, float]:
    """The rows of ``U^-1`` of the kept modes ``right`` and ``rcond`` (see
    :func:`complex_modes`)."""
    ne = W.size
    if _j_symmetric(C, W, sigma):
        found = _j_left(right, factor)
        if found is not None:
            return found
    U = _full_eigenvectors(vr, wi)
    kept = np.flatnonzero(wi >= 0)
    lu = la.lu_factor(U, check_finite=False)
    rcond = float(lapack.zgecon(lu[0], np.abs(U).sum(axis=0).max(), norm="1")[0])
    unit = np.zeros((2 * ne, kept.size), dtype=np.complex128)
    unit[kept, np.arange(kept.size)] = 1.0
    # the rows kept of U^-1 are (U^-T e_kept)^T: one transposed solve, nk right-hand sides
    left = la.lu_solve(lu, unit, trans=1, check_finite=False).T
    return np.ascontiguousarray(left), rcond
