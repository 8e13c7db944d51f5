"""Exact first-order-hold (FOH) recurrence coefficients of linear systems.

A force sampled at ``t_k = k h`` and linear between samples is followed exactly by a linear
system ``y' = A y + B u``: over one step the state obeys

    y_{k+1} = Phi y_k + G0 u_k + G1 u_{k+1},

with ``Phi = e^{A h}`` and the force weights below. This module computes those coefficients in
three forms:

* :func:`first_order_hold`: any ``A`` and ``B`` (batched), from one augmented exponential
  (``scipy.linalg.expm``); the dense state-space recurrence uses it;
* :func:`modal_coefficients`: the ten scalars of each uncoupled modal equation
  ``q'' + 2 zeta omega q' + omega^2 q = f``, for every mode at once (:func:`expm_batched`);
* :func:`complex_weights`: the scalar recurrence ``y_{k+1} = e^z y_k + P w_k + Q w_{k+1}``
  of a first-order complex mode ``y' = lam y + w``, ``z = lam h`` (:func:`phi_functions`).

None of them inverts ``A``: rigid-body modes (``A`` singular), critically damped modes
(``A`` defective) and over-damped modes need no special case.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike, NDArray

from recla.dynamics.response import check_step

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

TAYLOR_DEGREE = 18
"""Degree of the Taylor polynomial of :func:`expm_batched` (error below 1e-21 at norm 1/2)."""
SERIES_RADIUS = 0.5
"""Below this ``|z|``, :func:`phi_functions` sums its Taylor series; above, the closed forms."""


def first_order_hold(A: Array, B: Array, h: float, sigma: ArrayLike) -> tuple[Array, Array, Array]:
    """Discretise ``y' = A y + B u`` exactly for ``u`` linear over each step.

    Parameters
    ----------
    A : (..., 2m, 2m) array
        State matrices, 1/s, for the state ``y = [x; x']`` (m displacements first).
    B : (..., 2m, m) array
        Input matrices.
    h : float
        Time step, s.
    sigma : (...) array_like
        Velocity scale, 1/s, used only to balance the exponential (see Notes).

    Returns
    -------
    F : (..., 2m, 2m) array
    G0, G1 : (..., 2m, m) arrays
        ``y_{k+1} = F y_k + G0 u_k + G1 u_{k+1}``.

    Notes
    -----
    Over one step write ``u(t_k + s) = u_k + (s / h) Δ`` with ``Δ = u_{k+1} - u_k``. Then
    ``z = [y; u; Δ]`` obeys the autonomous linear system

        z' = X z,   X = [[A, B, 0], [0, 0, I/h], [0, 0, 0]],

    so ``z(t_{k+1}) = expm(X h) z(t_k)`` with no approximation, and

        expm(X h) = [[Φ, Γ1, Γ2], [0, I, I], [0, 0, I]],
        Φ = e^{A h},  Γ1 = ∫_0^h e^{A τ} dτ B,  Γ2 = (1/h) ∫_0^h e^{A (h - s)} s ds B.

    Hence ``y_{k+1} = Φ y_k + Γ1 u_k + Γ2 (u_{k+1} - u_k)``: ``F = Φ``, ``G0 = Γ1 - Γ2``,
    ``G1 = Γ2`` (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, §6.3;
    pyyeti's ``SolveExp2``).

    ``X h`` has ``h`` in its displacement-velocity block and ``omega^2 h`` in the
    velocity-displacement block; for ``omega h >> 1`` that imbalance costs digits in the small
    entries of ``Φ`` and ``Γ``. The exponential is therefore taken of ``D^{-1} X h D`` with
    ``D = diag(I, σ I, σ/h I, σ/h I)``, a similarity that commutes with ``expm``, and scaled back.
    With ``σ >= omega`` and ``σ >= 1/h`` every block of the scaled matrix is at most about
    ``max(omega h, 1)``.
    """
    n_y, m = B.shape[-2:]
    Xh = np.zeros((*B.shape[:-2], n_y + 2 * m, n_y + 2 * m))
    Xh[..., :n_y, :n_y] = A * h
    Xh[..., :n_y, n_y : n_y + m] = B * h
    Xh[..., n_y : n_y + m, n_y + m :] = np.eye(m)
    s = np.asarray(sigma, dtype=float)
    D = np.repeat(np.stack([np.ones_like(s), s, s / h, s / h], axis=-1), m, axis=-1)
    E = la.expm(Xh * D[..., None, :] / D[..., :, None]) * D[..., :, None] / D[..., None, :]
    F = E[..., :n_y, :n_y]
    Gamma1 = E[..., :n_y, n_y : n_y + m]
    Gamma2 = E[..., :n_y, n_y + m :]
    return F, Gamma1 - Gamma2, Gamma2


def _batched_product(A: Array, B: Array) -> Array:
    """Products of small matrices stored batch-last: (m, m, n) @ (m, m, n) -> (m, m, n).

    Written as ``m`` multiply-adds on whole (m, m, n) arrays, so that every numpy inner loop
    runs over the batch: ``numpy.matmul`` on an (n, 4, 4) stack, or broadcasting with the batch
    first, pays a per-matrix overhead of about a hundred times the arithmetic.
    """
    out = A[:, :1, :] * B[:1, :, :]
    for k in range(1, A.shape[1]):
        out += A[:, k : k + 1, :] * B[k : k + 1, :, :]
    return out


def expm_batched(X: Array) -> Array:
    """The exponential of every matrix of a stack ``X`` (n, m, m) of small matrices.

    Notes
    -----
    Scaling and squaring: each matrix is scaled by its own ``2^-s`` to a 1-norm of at most
    1/2, where the Taylor polynomial of degree :data:`TAYLOR_DEGREE` (Horner form) is exact to
    below 1e-21 relative, then squared ``s`` times. Vectorised over the batch
    (:func:`_batched_product`), 500 4 x 4 exponentials take about 3 ms, against half a second
    for the batched ``scipy.linalg.expm``.
    """
    n, m = X.shape[0], X.shape[-1]
    norms = np.abs(X).sum(axis=-2).max(axis=-1)
    with np.errstate(divide="ignore"):
        s = np.ceil(np.log2(norms / 0.5))
    s = np.where(np.isfinite(s), np.maximum(s, 0), 0).astype(np.int64)
    Xs = np.ascontiguousarray((X / np.ldexp(1.0, s)[:, None, None]).transpose(1, 2, 0))
    eye = np.eye(m)[:, :, None]
    E = eye + Xs / TAYLOR_DEGREE
    for k in range(TAYLOR_DEGREE - 1, 0, -1):
        E = eye + _batched_product(Xs, E) / k
    for level in range(int(s.max(initial=0))):
        squared = np.flatnonzero(s > level)
        if squared.size == n:
            E = _batched_product(E, E)
        else:
            Es = np.ascontiguousarray(E[:, :, squared])
            E[:, :, squared] = _batched_product(Es, Es)
    return np.ascontiguousarray(E.transpose(2, 0, 1))


def modal_coefficients(omega: Array, zeta: Array, h: float) -> Array:
    """Exact FOH coefficients of ``q'' + 2 zeta omega q' + omega^2 q = f``, every mode.

    Parameters
    ----------
    omega : (n,) array
        Circular frequencies, rad/s, >= 0 (0 for rigid-body modes).
    zeta : (n,) array
        Critical damping ratios, >= 0: under-, critically or over-damped.
    h : float
        Time step, s.

    Returns
    -------
    (n, 10) array
        Per mode ``[F, G, A, B, Fp, Gp, Ap, Bp, 2 zeta omega, omega^2]`` such that::

            q_{k+1}  = F  q_k + G  q'_k + A  f_k + B  f_{k+1}
            q'_{k+1} = Fp q_k + Gp q'_k + Ap f_k + Bp f_{k+1}

        (the names of pyyeti's ``get_su_coef``); the last two give the acceleration
        ``q''_k = f_k - 2 zeta omega q'_k - omega^2 q_k``.

    Notes
    -----
    With ``x = [q, q']``, ``x' = [[0, 1], [-omega^2, -2 zeta omega]] x + [0, 1]^T f``, the
    augmented exponential of :func:`first_order_hold` is 4 x 4 per mode; all are taken at
    once by :func:`expm_batched`, balanced with ``D = diag(1, s, s/h, s/h)``,
    ``s = max(omega, 1/h)``, so that every entry of the scaled matrix is at most
    ``max(omega h, 2 zeta omega h, 1)``. No closed form is used: the closed forms (Nastran's,
    pyyeti's) lose about ``eps / (omega h)^3`` relative in ``A`` and ``B`` at small
    ``omega h`` (5e-10 for a 0.5 Hz mode at h = 1 ms), and need separate branches at critical
    damping; these coefficients match an extended-precision series to 1e-14.
    """
    h = check_step(h)
    n = omega.size
    c, k = 2.0 * zeta * omega, omega**2
    sigma = np.maximum(omega, 1.0 / h)
    Xh = np.zeros((n, 4, 4))
    Xh[:, 0, 1] = h
    Xh[:, 1, 0] = -k * h
    Xh[:, 1, 1] = -c * h
    Xh[:, 1, 2] = h
    Xh[:, 2, 3] = 1.0
    D = np.stack([np.ones(n), sigma, sigma / h, sigma / h], axis=1)
    E = expm_batched(Xh * D[:, None, :] / D[:, :, None]) * D[:, :, None] / D[:, None, :]
    G1 = E[:, :2, 3]
    G0 = E[:, :2, 2] - G1
    columns = (E[:, 0, 0], E[:, 0, 1], G0[:, 0], G1[:, 0],
               E[:, 1, 0], E[:, 1, 1], G0[:, 1], G1[:, 1], c, k)
    return np.ascontiguousarray(np.stack(columns, axis=1))


def phi_functions(z: ArrayLike) -> tuple[CArray, CArray]:
    """``phi1(z) = (e^z - 1) / z`` and ``phi2(z) = (e^z - 1 - z) / z^2``, accurate for all z.

    Notes
    -----
    For ``|z| <`` :data:`SERIES_RADIUS` the Taylor series ``sum_j z^j / (j + 1)!`` and
    ``sum_j z^j / (j + 2)!`` (25 terms, Horner), which the closed forms would lose to
    cancellation (``eps / |z|^2`` relative in ``phi2``); elsewhere the closed forms, with
    ``e^z - 1`` formed from ``expm1`` of the real part, which lose at most a few ulps there.
    """
    z = np.atleast_1d(np.asarray(z, dtype=np.complex128))
    phi1 = np.empty_like(z)
    phi2 = np.empty_like(z)
    small = np.abs(z) < SERIES_RADIUS
    zs = z[small]
    p1 = np.zeros_like(zs)
    p2 = np.zeros_like(zs)
    factorial = [1.0]
    for j in range(1, 28):
        factorial.append(factorial[-1] * j)
    for j in range(24, -1, -1):
        p1 = p1 * zs + 1.0 / factorial[j + 1]
        p2 = p2 * zs + 1.0 / factorial[j + 2]
    phi1[small], phi2[small] = p1, p2
    zl = z[~small]
    cos, sin = np.cos(zl.imag), np.sin(zl.imag)
    expm1 = np.expm1(zl.real) * cos + (cos - 1.0) + 1j * np.exp(zl.real) * sin
    phi1[~small] = expm1 / zl
    phi2[~small] = (phi1[~small] - 1.0) / zl
    return phi1, phi2


def complex_weights(lam: CArray, h: float) -> tuple[CArray, CArray, CArray]:
    """The exact FOH recurrence of ``y' = lam y + w``: ``y_{k+1} = E y_k + P w_k + Q w_{k+1}``.

    Parameters
    ----------
    lam : (n,) complex array
        Eigenvalues, 1/s.
    h : float
        Time step, s.

    Returns
    -------
    E, P, Q : (n,) complex arrays

    Notes
    -----
    With ``w`` linear over the step, ``y(h) = e^{z} y_0 + ∫_0^h e^{lam (h - s)} w(s) ds``,
    ``z = lam h``. The integral of the constant part is ``h phi1(z) w_k`` and of the ramp
    ``h phi2(z) (w_{k+1} - w_k)``, so ``E = e^z``, ``P = h (phi1 - phi2)``, ``Q = h phi2``.
    pyyeti forms the same weights with ``1 / lam`` and ``1 / lam^2``, which lose
    ``eps / |z|^2`` relative for slow modes.
    """
    z = np.asarray(lam, dtype=np.complex128) * h
    phi1, phi2 = phi_functions(z)
    return np.exp(z), h * (phi1 - phi2), h * phi2
