"""Normal modes of an undamped structure, ``K phi = omega^2 M phi``.

Two solvers stand behind :func:`normal_modes`:

* **dense** (every mode, static modes, or a truncated set where it is cheaper): exact
  condensation of the massless directions of ``M`` (:mod:`recla.dynamics.condensation`), then
  ``scipy.linalg.eigh`` on the condensed pencil.
* **sparse** (a truncated set where it is cheaper): ``scipy.sparse.linalg.eigsh`` in
  shift-invert mode about a small negative shift, with one sparse LU factorisation of
  ``K - sigma M``. The shift makes the factor non-singular with rigid-body modes present, and
  ARPACK's shift-invert mode accepts a semidefinite (massless-DOF) ``M``.

For a truncated set the path is chosen by an estimate of each one's cost from the order, the
sparsity of ``K + M`` and the number of modes wanted (:mod:`recla.dynamics.eigencost`);
above :data:`~recla.tolerances.DENSE_LIMIT` the dense path's n x n matrices are not formed.
The sparse path solves for one mode more than asked, so that both paths warn alike when the
truncation splits a degenerate cluster.

Static modes
------------
When every mode is kept, the basis must span the whole coordinate space, or a reanalysis that
changes how the massless coordinates follow the massive ones (stiffening a beam changes how its
rotations follow its translations) could not be exact. The massless directions are kept as
*static modes* ``Psi``: ``M Psi = 0``, ``Psi^T K Psi = I`` and ``Phi^T K Psi = 0``. Their
coordinates carry no inertia and follow the force, ``Q_s = Psi^T F``.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import Matrix, as_dense, fault
from recla.dynamics.condensation import condense_massless
from recla.dynamics.eigencost import EigenPath, estimate
from recla.dynamics.rigid import RoundedPart, borderline, is_rigid
from recla.tolerances import DEGENERATE_RTOL, DENSE_LIMIT, MASSLESS_RTOL, RIGID_HZ


class TruncationWarning(UserWarning):
    """A truncation keeps part of a degenerate cluster: the kept modes are an arbitrary mix."""


class RigidModeWarning(UserWarning):
    """A mode lies within the rounding noise of the data: it may be rigid or elastic."""


SHIFT = -1.0
"""Shift ``sigma`` (rad^2/s^2) of the sparse solver; negative so that ``K - sigma M`` is
positive definite even with rigid-body modes."""


@dataclass(frozen=True, eq=False)
class Modes:
    """Mass-normalised normal modes, ascending, rigid ones first.

    Attributes
    ----------
    omega : ndarray, shape (n_j,)
        Circular frequencies (rad/s); exactly 0 for rigid-body modes.
    Phi : ndarray, shape (n, n_j)
        Mode shapes, ``Phi^T M Phi = I`` and ``Phi^T K Phi = diag(omega^2)``.
    Psi : ndarray, shape (n, n_s)
        Static (massless) modes, ``M Psi = 0`` and ``Psi^T K Psi = I``; ``n_s = 0`` unless
        every mode was requested.
    """

    omega: NDArray[np.float64]
    Phi: NDArray[np.float64]
    Psi: NDArray[np.float64]

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Frequencies in Hz, ``omega / 2 pi``."""
        return self.omega / (2 * np.pi)

    @property
    def n_rigid(self) -> int:
        """The number of rigid-body modes."""
        return int(np.count_nonzero(self.omega == 0.0))

    def truncated(self, n_modes: int) -> Modes:
        """The lowest ``n_modes`` modes, without static modes."""
        return Modes(self.omega[:n_modes], self.Phi[:, :n_modes], self.Phi[:, :0])


def _omega(lam: NDArray[np.float64], rigid: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Circular frequencies, exactly 0 for the rigid-body modes."""
    return np.where(rigid, 0.0, np.sqrt(np.where(rigid, 1.0, lam)))


def _warn_borderline(
    lam: NDArray[np.float64], Phi: NDArray[np.float64], rounding: Sequence[RoundedPart],
    rigid: NDArray[np.bool_],
) -> None:
    near = borderline(lam, Phi, rounding, rigid)
    if near.size:
        listed = ", ".join(
            f"{k + 1} ({np.sqrt(abs(lam[k])) / (2 * np.pi):.3g} Hz)" for k in near[:4]
        )
        warnings.warn(
            RigidModeWarning(
                f"elastic mode(s) {listed} lie within 3 times the rounding noise of the stored "
                "data: each may be a rigid-body mode (data in double precision would tell)"
            ),
            stacklevel=3,
        )


def _sharpen_low_end(
    A: NDArray[np.float64], lam: NDArray[np.float64], U: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Make the small eigenpairs of ``A`` accurate by inverse subspace iteration.

    ``eigh`` is accurate to ``eps max(lam)`` in absolute terms, which for a graded spectrum
    (consistent-mass beams: rotary inertia modes at MHz) swamps rigid-body modes and soft
    modes. Below ``split = sqrt(sigma max(lam))`` the eigenpairs are recomputed from the
    inverse operator ``(A + sigma I)^-1`` (Cholesky), whose accuracy there is ``eps sigma``;
    the rest are made orthogonal to them and Rayleigh-Ritz'ed with ``A``.
    """
    sigma = -SHIFT
    if lam[-1] <= sigma:
        return lam, U
    n_low = int(np.count_nonzero(lam < np.sqrt(sigma * lam[-1])))
    if n_low == 0:
        return lam, U
    # Small dense steps on a matrix the caller's eigh checked finite: numpy's eigh and qr,
    # and scipy's Cholesky without its finiteness checks, whose per-call overhead was most
    # of this function's time (it runs three times per variant of a sweep).
    try:
        factor = la.cho_factor(A + sigma * np.eye(A.shape[0]), check_finite=False)
    except la.LinAlgError:
        return lam, U

    def inverse(X: NDArray[np.float64]) -> NDArray[np.float64]:
        return la.cho_solve(factor, X, check_finite=False)

    X = U[:, :n_low]
    for _ in range(2):
        X = np.linalg.qr(inverse(X)).Q
    G = X.T @ inverse(X)
    mu, V = np.linalg.eigh((G + G.T) / 2)
    X = X @ V[:, ::-1]
    lam_low = 1 / mu[::-1] - sigma
    Y = np.linalg.qr(U[:, n_low:] - X @ (X.T @ U[:, n_low:])).Q
    H = Y.T @ A @ Y
    lam_high, W = np.linalg.eigh((H + H.T) / 2)
    return np.concatenate([lam_low, lam_high]), np.hstack([X, Y @ W])


def _dense_modes(
    M: NDArray[np.float64], K: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """All eigenpairs: ``(lam, Phi, Psi)`` via exact condensation of the massless directions."""
    cond = condense_massless(M, K, MASSLESS_RTOL)
    # In y the mass is diagonal: scale to unit mass and solve a standard symmetric problem.
    scale = 1.0 / np.sqrt(cond.M_y)
    A = cond.K_y * scale[:, None] * scale[None, :]
    A = (A + A.T) / 2
    lam, Y = _sharpen_low_end(A, *la.eigh(A))
    Phi = cond.T @ (Y * scale[:, None])
    if cond.N.shape[1]:
        kz, W = la.eigh(cond.K_z)
        Psi = cond.N @ (W / np.sqrt(kz))
    else:
        Psi = np.zeros((M.shape[0], 0))
    return lam, Phi, Psi


def _sparse_modes(
    M: sp.csr_array, K: sp.csr_array, n_modes: int | None, fmax: float | None
) -> tuple[NDArray, NDArray]:
    """The lowest eigenpairs by shift-invert Lanczos; enough of them to pass ``fmax``."""
    import scipy.sparse.linalg as spla

    n = K.shape[0]
    shifted = sp.csc_array(K - SHIFT * M)
    try:
        # K - sigma M is positive definite: a symmetric fill-reducing order, no pivoting.
        lu = spla.splu(shifted, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
    except RuntimeError:
        lu = spla.splu(shifted)
    OPinv = spla.LinearOperator((n, n), matvec=lu.solve, dtype=float)
    # Start in the range of OPinv M: with a singular M, a start vector with components in
    # null(M) breaks ARPACK's M-inner-product Lanczos (Ericsson & Ruhe's purification).
    v0 = lu.solve(M @ np.random.default_rng(0).standard_normal(n))
    # The M-inner-product Krylov space cannot outgrow the massive DOFs.
    limit = min(n, int(np.count_nonzero(M.diagonal() > 0))) - 1
    if n_modes is not None and n_modes >= limit:
        raise fault("n_modes", f"asked for {n_modes} modes; the sparse solver finds at most "
                         f"{limit - 1} here")
    # One mode more than asked, when there is one: the caller sees whether the cut splits a
    # degenerate cluster (the rigid-body modes included).
    k = min(n_modes + 1, limit - 1) if n_modes is not None else 24
    while True:
        k = min(k, limit - 1)
        ncv = min(limit, max(2 * k + 1, 20))
        lam, V = spla.eigsh(K, k=k, M=M, sigma=SHIFT, which="LM", OPinv=OPinv, v0=v0, ncv=ncv)
        order = np.argsort(lam)
        lam, V = lam[order], V[:, order]
        if n_modes is not None or lam[-1] > (2 * np.pi * fmax) ** 2 or k == limit - 1:  # type: ignore[operator]
            break
        k *= 2
    # Purify once more (x <- OPinv M x): this removes any null(M) component. Then a
    # Rayleigh-Ritz step on the purified vectors makes them M-orthonormal and gives
    # eigenvalues accurate to the square of the vectors' error, which ARPACK's own Ritz
    # values are not on a graded spectrum (a consistent-mass beam: 1e-7 against 1e-12).
    V = lu.solve(M @ V)
    K_r, M_r = V.T @ (K @ V), V.T @ (M @ V)
    lam, W = la.eigh((K_r + K_r.T) / 2, (M_r + M_r.T) / 2)
    return lam, V @ W


def splits_cluster(omega: NDArray[np.float64], keep: int) -> bool:
    """Whether keeping the lowest ``keep`` of the ascending ``omega`` cuts a degenerate cluster."""
    if not 0 < keep < omega.size:
        return False
    return bool(omega[keep] - omega[keep - 1] <= DEGENERATE_RTOL * omega[keep])


def require_rigid_kept(omega: NDArray[np.float64], keep: int) -> None:
    """Raise (parameter ``n_modes``) if keeping the lowest ``keep`` modes drops a rigid-body mode.

    The rigid-body modes are one cluster at 0 Hz: keeping part of it keeps an arbitrary
    combination of rigid motions and lets the structure drift freely in the others.
    """
    if 0 < keep < omega.size and omega[keep] == 0.0:
        n_rigid = int(np.count_nonzero(omega == 0.0))
        raise fault("n_modes", f"keeps {keep} of the {n_rigid} rigid-body modes; keep at least "
                               f"{n_rigid}")


def warn_if_cluster_split(omega: NDArray[np.float64], keep: int) -> None:
    """Warn (:class:`TruncationWarning`) when keeping ``keep`` modes splits a cluster."""
    if splits_cluster(omega, keep):
        first_dropped = omega[keep]
        hz = first_dropped / (2 * np.pi)
        warnings.warn(
            TruncationWarning(
                f"keeping {keep} modes splits a degenerate cluster at {hz:.6g} Hz; the kept"
                " modes are an arbitrary combination of it (keep the whole cluster)"
            ),
            stacklevel=3,
        )


def normal_modes(
    M: Matrix,
    K: Matrix,
    *,
    n_modes: int | None = None,
    fmax: float | None = None,
    rigid_hz: float = RIGID_HZ,
    static: bool = False,
    rounding: Sequence[RoundedPart] = (),
    solver: EigenPath | None = None,
) -> Modes:
    """Solve ``K phi = omega^2 M phi`` for the lowest modes, or for all of them.

    Parameters
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        Symmetric positive semidefinite mass (kg) and stiffness (N/m). ``M`` may be singular
        (massless DOFs); no motion may be both massless and free of stiffness.
    n_modes : int, optional
        Keep the lowest ``n_modes`` modes, rigid ones included.
    fmax : float, optional
        Keep every mode up to ``fmax`` Hz. With neither option every mode is kept, together
        with the static modes of the massless directions.
    static : bool
        Keep the static modes with a truncated set too (dense solver only). They cost little
        and let a reanalysis follow a changed static coupling of the massless coordinates.
    rigid_hz : float
        Modes below this frequency are rigid-body modes (their frequency is set to 0), and so is
        any mode whose eigenvalue is within the rounding noise of the arithmetic and of the
        data along its shape (:mod:`recla.dynamics.rigid`, the one rule of recla).
    rounding : sequence of RoundedPart
        The blocks of ``K`` stored at less than float64 precision (a component punched at 8
        digits, say), whose rounding the rigid-body rule allows for. A mode within a factor
        of 3 of that noise either way is reported with a :class:`RigidModeWarning`.
    solver : {"dense", "sparse"}, optional
        Force a path for a truncated set (benchmarks, tests); by default the cheaper one by
        :func:`recla.dynamics.eigencost.estimate`, and sparse above ``DENSE_LIMIT``.

    Returns
    -------
    Modes
        Ascending and mass-normalised.

    Notes
    -----
    The dense path scales the condensed pencil to unit mass, ``A = m^-1/2 K_y m^-1/2``, solves
    the standard problem ``A y = lambda y`` and sharpens its low end by inverse subspace
    iteration (see ``_sharpen_low_end``), so rigid-body and soft modes are as accurate as the
    data allow, however stiff the rest of the model. A computed rigid-body eigenvalue is then of
    the order of its rounding floor; ``rigid_hz`` (default 1 mHz) is the conventional threshold
    on top of that, and the data's own rounding (``rounding``) is allowed for.
    """
    n = K.shape[0]
    if n_modes is not None and fmax is not None:
        raise fault("n_modes", "give either a number of modes or fmax, not both")
    if n_modes is not None and n_modes < 1:
        raise fault("n_modes", f"asked for {n_modes} modes; need at least 1")
    if fmax is not None and not (np.isfinite(fmax) and fmax > 0):
        raise fault("fmax", f"is {fmax}, expected a finite frequency > 0 (Hz)")
    keep_all = n_modes is None and fmax is None
    if static and not keep_all and n > DENSE_LIMIT:
        raise fault("static", f"static modes need the dense solver (order <= {DENSE_LIMIT})")
    if solver not in (None, "dense", "sparse"):
        raise fault("solver", f"is {solver!r}, expected 'dense' or 'sparse'")
    if keep_all or static:
        path: EigenPath = "dense"
    elif solver is not None:
        path = solver
    elif n > DENSE_LIMIT:
        path = "sparse"
    else:
        path = estimate(M, K, n_modes).path
    if path == "dense":
        lam, Phi, Psi = _dense_modes(as_dense(M), as_dense(K))
    else:
        lam, Phi = _sparse_modes(sp.csr_array(M), sp.csr_array(K), n_modes, fmax)
        Psi = np.zeros((n, 0))
    rigid = is_rigid(lam, Phi, K, (2 * np.pi * rigid_hz) ** 2, rounding)
    _warn_borderline(lam, Phi, rounding, rigid)
    omega = _omega(lam, rigid)
    # The data's noise can lift a rigid-body mode above a genuine soft one: rigid modes first.
    order = np.argsort(omega, kind="stable")
    omega, Phi = omega[order], Phi[:, order]
    if keep_all:
        return Modes(omega, Phi, Psi)
    if n_modes is not None:
        if n_modes > omega.size:
            raise fault(
                "n_modes", f"asked for {n_modes} modes but the model has {omega.size} finite modes"
            )
        keep = n_modes
        require_rigid_kept(omega, keep)
    else:
        keep = int(np.count_nonzero(omega <= 2 * np.pi * fmax))  # type: ignore[operator]
        if keep == 0:
            raise fault("fmax", f"no mode lies below {fmax} Hz")
    warn_if_cluster_split(omega, keep)
    return Modes(omega[:keep], Phi[:, :keep], Psi if static else np.zeros((n, 0)))
