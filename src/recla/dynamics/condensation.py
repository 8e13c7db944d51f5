"""Exact static condensation of massless coordinates.

Beam rotations with lumped translational mass carry no inertia. Their equations of motion are
static, so they can be eliminated exactly: what is left is a smaller problem with a positive
definite mass matrix. In Craig-Bampton coordinates a massless direction is not a single DOF but
a combination of modal and boundary coordinates (the CB mass matrix is merely rank deficient),
so the condensation here works on the null space of ``M``, not on zero rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.checks import fault
from recla.tolerances import MASSLESS_RTOL


@dataclass(frozen=True, eq=False)
class Condensation:
    """The massive/massless split of a mass-stiffness pair and its exact condensation.

    Coordinates ``x`` (n) are written ``x = R y + N z`` with ``R`` (n, r) an orthonormal basis
    of the range of ``M`` and ``N`` (n, s) one of its null space. The massless ``z`` follow
    ``y`` statically, ``z = S y`` for free vibration.

    Attributes
    ----------
    R : ndarray, shape (n, r)
        Orthonormal basis of the massive directions.
    N : ndarray, shape (n, s)
        Orthonormal basis of the massless directions (s may be 0).
    S : ndarray, shape (s, r)
        Static slaving of the massless coordinates, ``S = -K_zz^-1 K_zy``.
    M_y : ndarray, shape (r,)
        The (diagonal) mass in the massive coordinates, ``R^T M R``.
    K_y : ndarray, shape (r, r)
        The condensed stiffness, ``K_yy + K_yz S``.
    K_z : ndarray, shape (s, s)
        The stiffness on the massless directions, ``N^T K N`` (positive definite).
    """

    R: NDArray[np.float64]
    N: NDArray[np.float64]
    S: NDArray[np.float64]
    M_y: NDArray[np.float64]
    K_y: NDArray[np.float64]
    K_z: NDArray[np.float64]

    @property
    def T(self) -> NDArray[np.float64]:
        """The condensation transformation ``x = T y``, ``T = R + N S`` (n, r)."""
        return self.R + self.N @ self.S


def condense_massless(
    M: NDArray[np.float64], K: NDArray[np.float64], rtol: float = MASSLESS_RTOL
) -> Condensation:
    """Split ``M`` into massive and massless directions and condense the massless ones.

    Parameters
    ----------
    M, K : ndarray, shape (n, n)
        Symmetric positive semidefinite mass (kg) and stiffness (N/m).
    rtol : float
        Relative eigenvalue threshold below which a direction of ``M`` is massless.

    Returns
    -------
    Condensation

    Raises
    ------
    InputError
        If ``K`` is singular on the massless directions: a zero-energy motion with no mass
        (for example unconstrained torsion of a beam with no torsional inertia).

    Notes
    -----
    With ``M = U diag(m) U^T``, ``R`` takes the eigenvectors with ``m > rtol max(m)`` and ``N``
    the others. In ``x = R y + N z`` the equations are::

        diag(m_y) y'' + K_yy y + K_yz z = R^T F
                        K_zy y + K_zz z = N^T F

    The second row has no inertia, so ``z = S y + K_zz^-1 N^T F`` with ``S = -K_zz^-1 K_zy``.
    Substituting gives ``diag(m_y) y'' + (K_yy + K_yz S) y = (R + N S)^T F``: the condensed
    problem, with no approximation. This is why a beam with massless rotations has exactly as
    many modes as it has massive translations.
    """
    m, U = la.eigh(M)
    massive = m > rtol * max(float(m[-1]), 0.0)
    if not np.any(massive):
        raise fault("M", "has no mass: every direction is massless")
    R, N = U[:, massive], U[:, ~massive]
    K_yy = R.T @ K @ R
    if N.shape[1] == 0:
        return Condensation(R, N, np.zeros((0, R.shape[1])), m[massive], K_yy, np.zeros((0, 0)))
    K_yz = R.T @ K @ N
    K_zz = N.T @ K @ N
    K_zz = (K_zz + K_zz.T) / 2
    try:
        factor = la.cho_factor(K_zz)
    except la.LinAlgError:
        raise fault(
            "K", f"is singular on the {N.shape[1]} massless direction(s) of M: a massless mechanism"
        ) from None
    S = -la.cho_solve(factor, K_yz.T)
    K_y = K_yy + K_yz @ S
    return Condensation(R, N, S, m[massive], (K_y + K_y.T) / 2, K_zz)
