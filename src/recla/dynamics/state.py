"""The dense state-space recurrence of ``M x'' + C x' + K x = f``: the reference integrator.

:func:`state_recurrence` discretises the first-order form ``y' = A y + B f``, ``y = [x; x']``,
with one matrix exponential (:func:`recla.dynamics.foh.first_order_hold`); :func:`march_state`
steps ``y_{k+1} = F y_k + G0 f_k + G1 f_{k+1}`` from rest. It is exact for any ``M`` (symmetric
positive definite), ``C`` and ``K`` (neither need be symmetric), but costs a ``2n x 2n``
matrix-vector product per step and integrates whatever the matrices hold: roundoff couplings
of rigid-body modes included. :func:`recla.dynamics.coupled.solve_coupled` is the fast,
rigid-body-exact integrator; this one stays as its independent check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_finite, require_shape, require_square, require_symmetric
from recla.dynamics.foh import first_order_hold
from recla.dynamics.response import Response, check_step
from recla.values import Value

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False, kw_only=True)
class StateRecurrence(Value):
    """Exact piecewise-linear-force recurrence of ``M x'' + C x' + K x = f`` (n DOFs).

    With ``y = [x; x']``: ``y_{k+1} = F y_k + G0 f_k + G1 f_{k+1}``.

    Attributes
    ----------
    h : float
        Time step, s.
    F : (2n, 2n) array
        State transition matrix ``expm(A h)``.
    G0, G1 : (2n, n) arrays
        Weights of the force at the start and at the end of the step.
    C, K : (n, n) arrays
        Damping and stiffness, kept to recover the acceleration.
    M_cholesky : (n, n) array
        Lower Cholesky factor ``L`` of the mass, ``M = L L^T``.
    """

    h: float
    F: Array
    G0: Array
    G1: Array
    C: Array
    K: Array
    M_cholesky: Array


def state_recurrence(M: ArrayLike, C: ArrayLike, K: ArrayLike, h: float) -> StateRecurrence:
    """Precompute the exact recurrence of ``M x'' + C x' + K x = f``.

    Parameters
    ----------
    M : (n, n) array_like
        Mass, symmetric positive definite, kg.
    C : (n, n) array_like
        Damping (any, need not be symmetric or proportional), N s/m.
    K : (n, n) array_like
        Stiffness (may be singular), N/m.
    h : float
        Time step, s.

    Returns
    -------
    StateRecurrence

    Notes
    -----
    ``A = [[0, I], [-M^-1 K, -M^-1 C]]`` and ``B = [[0], [M^-1]]``, with ``M^-1`` applied by
    Cholesky solves. The balancing scale of :func:`~recla.dynamics.foh.first_order_hold` is
    ``σ = max(sqrt(||M^-1 K||_1), 1/h)``, an upper bound on the highest frequency.
    """
    h = check_step(h)
    M, C, K = (np.asarray(X, dtype=float) for X in (M, C, K))
    n = require_square(M, "M")
    for name, X in (("M", M), ("C", C), ("K", K)):
        require_shape(X, (n, n), name)
        require_finite(X, name)
    require_symmetric(M, "M")
    try:
        L = la.cholesky(M, lower=True)
    except la.LinAlgError:
        raise fault("M", "is not positive definite") from None
    Minv_K = la.cho_solve((L, True), K)
    Minv_C = la.cho_solve((L, True), C)
    Minv = la.cho_solve((L, True), np.eye(n))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_C]])
    B = np.vstack([np.zeros((n, n)), Minv])
    sigma = max(np.sqrt(np.linalg.norm(Minv_K, 1)), 1.0 / h)
    F, G0, G1 = first_order_hold(A, B, h, np.asarray(sigma))
    return StateRecurrence(h=h, F=F, G0=G0, G1=G1, C=C, K=K, M_cholesky=L)


def march_state(rec: StateRecurrence, force: ArrayLike) -> Response:
    """March the recurrence of ``rec`` under ``force``, starting from rest.

    Parameters
    ----------
    rec : StateRecurrence
    force : (n, n_t) array_like
        Forces at ``t_k = k h``, N, linear between samples.

    Returns
    -------
    Response
        ``x``, ``x'``, ``x''``, each (n, n_t).

    Notes
    -----
    ``R = G0 f[:, :-1] + G1 f[:, 1:]`` is formed in one product, then
    ``y_{k+1} = F y_k + r_k`` is marched by a Python loop over time. The acceleration
    ``x''_k = M^-1 (f_k - C x'_k - K x_k)`` is exact at the samples.
    """
    n = rec.K.shape[0]
    f = np.asarray(force, dtype=float)
    require_shape(f, (n, None), "force")
    if f.shape[1] < 1:
        raise fault("force", "has no time samples")
    require_finite(f, "force")
    R = np.ascontiguousarray((rec.G0 @ f[:, :-1] + rec.G1 @ f[:, 1:]).T)
    y = np.zeros((f.shape[1], 2 * n))
    FT = rec.F.T
    for k in range(R.shape[0]):
        y[k + 1] = y[k] @ FT + R[k]
    d = np.ascontiguousarray(y[:, :n].T)
    v = np.ascontiguousarray(y[:, n:].T)
    a = la.cho_solve((rec.M_cholesky, True), f - rec.C @ v - rec.K @ d)
    return Response(d=d, v=v, a=a)
