"""Basis directions in which the original system has a mode the package does not have.

The package holds every system mode up to its highest frequency ``f_max``: the vendor keeps
the lowest ``n_j``. A Galerkin basis that contains those modes can give the *original* system
no other Ritz value below ``f_max``. By the Rayleigh-Ritz separation theorem the k-th Ritz
value is at or above the system's k-th eigenvalue, and the system's ``(n_j + 1)``-th is at or
above ``f_max``; the ``n_j`` below are the package's own modes, which the basis reproduces.
A reduced original system with another mode below ``f_max`` is therefore not a projection of
the system but of its rounding: on the SC-LV model at 5 + 20 modes ``enriched-residual``
gave a 6.73 Hz mode where the system's next is 7.97 Hz, from residual vectors that lie in the
span of the modes and the enrichment in exact arithmetic (docs/accuracy.md, "The residual
vectors' own basis"). :func:`spurious_directions` finds such modes, and
:func:`recla.reanalysis.solve.reduce_changed_system` removes their directions from the basis.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.cla.package import ClaPackage
from recla.reanalysis.methods import Galerkin

MATCH_RTOL = 1e-6
"""Reduced original modes below ``omega_max^2 (1 - MATCH_RTOL)`` are counted against the
package's own below it (a package mode at ``f_max`` itself is then not counted twice)."""


class SpuriousModeWarning(UserWarning):
    """A basis held directions in which the original system had a mode below the package's
    highest that the package does not have; they were removed (:mod:`recla.reanalysis.spurious`)."""


def spurious_directions(
    package: ClaPackage, basis: Galerkin, T: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The directions of ``basis`` (in reduced coordinates ``T``) free of spurious modes.

    Parameters
    ----------
    package : ClaPackage
        The original CLA: its component and its retained modes' frequencies.
    basis : Galerkin
        A Galerkin basis of the system, in the component's own coordinates
        (``residual-vectors``, ``enriched``, ``enriched-residual``: the residual methods of
        Eq. 8 and 34 leave out the residual vectors' mass, so their Ritz values bound nothing).
    T : ndarray, shape (n_r, n_k)
        The reduced coordinates so far (condensation, independent directions).

    Returns
    -------
    P : ndarray, shape (n_k, n_k - s)
        Orthonormal; ``T @ P`` leaves out the ``s`` spurious directions (the identity if none).
    hz : ndarray, shape (s,)
        The spurious directions' Rayleigh-quotient frequencies (Hz), ascending (a single
        spurious mode's own frequency).

    Notes
    -----
    The reduced original system is ``M_0 = T^T (main_M + B^T M_c B) T`` (and ``K_0``). Its
    modes come from the definite pencil ``(M_0, K_0 + s M_0)`` with ``s = omega_max^2``:
    ``theta = 1 / (lambda + s)``, so massless directions give ``theta = 0`` instead of
    failing. Let ``Y`` be its ``m`` modes below ``omega_max^2 (1 - MATCH_RTOL)`` and ``W`` the
    package's own modes below that, in the same coordinates (the basis's first columns are
    the package's modes, kept whole). With ``m`` above their number ``n_w``, the spurious
    directions are the ``m - n_w`` combinations of ``Y`` that are ``(K_0 + s M_0)``-orthogonal
    to ``W``: found as a subspace, not mode by mode, because a spurious mode can sit inside a
    cluster of genuine ones (a sixth zero-frequency direction among the five rigid-body
    modes, on the SC-LV model at 5 + 40 with one BLAS thread). The complement of
    ``(K_0 + s M_0) Z`` keeps every other Ritz pair of the original system.
    """
    n_k = T.shape[1]
    c = package.component
    omega2 = package.omega**2
    shift = float(omega2.max(initial=0.0))
    none = (np.eye(n_k), np.zeros(0))
    if shift <= 0.0 or n_k == 0:
        return none
    B = basis.B @ T
    M0 = T.T @ basis.main_M @ T + B.T @ c.M @ B
    K0 = T.T @ basis.main_K @ T + B.T @ c.K @ B
    M0, K0 = (M0 + M0.T) / 2, (K0 + K0.T) / 2
    S = K0 + shift * M0
    try:
        theta, Y = la.eigh(M0, S)
    except (la.LinAlgError, ValueError):
        return none  # not definite: no Ritz bound to judge by
    cut = shift * (1 - MATCH_RTOL)
    Y = Y[:, theta > 1 / (cut + shift)]
    own = np.flatnonzero(omega2 < cut)
    if Y.shape[1] <= own.size:
        return none
    W = la.lstsq(T, np.eye(T.shape[0])[:, own])[0]
    U = la.svd(Y.T @ S @ W)[0]
    Z = Y @ U[:, own.size:]
    Q = la.qr(S @ Z)[0]
    lam = np.einsum("ij,ij->j", Z, K0 @ Z) / np.einsum("ij,ij->j", Z, M0 @ Z)
    return Q[:, Z.shape[1]:], np.sort(np.sqrt(np.maximum(lam, 0.0))) / (2 * np.pi)
