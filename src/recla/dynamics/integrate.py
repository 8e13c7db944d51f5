"""Exact time integration of linear second-order systems under piecewise-linear forces.

Forces are sampled at ``t_k = k h`` (``k = 0 .. n_t - 1``) and are linear between samples
(first-order hold). Every response starts from rest, ``x(0) = x'(0) = 0``; a nonzero
``f_0`` acts as a step at ``t = 0+``. Both integrators below are exact for that force, up to
roundoff, for any damping: rigid-body modes, under-, critically and over-damped modes, and
coupled (non-diagonal) mass, damping and stiffness.

Each integrator is split SciPy-style into "precompute, then step":

- uncoupled modal equations ``q'' + 2 zeta omega q' + omega^2 q = f``:
  :func:`modal_recurrence`, then :func:`march_modal` (both in :func:`solve_modal`);
- coupled equations ``M x'' + C x' + K x = f``, ``M`` symmetric positive definite:
  :func:`state_recurrence`, then :func:`march_state` (both in :func:`solve_coupled`).

Both discretise the first-order form ``y' = A y + B f``, ``y = [x; x']``, into
``y_{k+1} = F y_k + G0 f_k + G1 f_{k+1}`` with one matrix exponential
(:func:`_first_order_hold`), then march that recurrence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_finite, require_shape, require_square, require_symmetric
from recla.values import Value

Array = NDArray[np.float64]

BLOCK_STEPS = 512
"""Time steps per block of :func:`march_modal` (only speed depends on it, not results)."""


@dataclass(frozen=True, eq=False, kw_only=True)
class Response(Value):
    """Displacement, velocity and acceleration histories, each (n_dofs, n_t).

    Column ``k`` is the response at ``t_k = k h``. Units follow the equations: with forces in N
    and masses in kg, ``d`` is in m, ``v`` in m/s and ``a`` in m/s^2.
    """

    d: Array
    v: Array
    a: Array

    def __post_init__(self) -> None:
        shape = np.shape(self.d)
        for name in ("v", "a"):
            if np.shape(getattr(self, name)) != shape:
                raise fault(name, f"has shape {np.shape(getattr(self, name))}, but d has {shape}")

    def map(self, T: Array) -> Response:
        """``T @ d``, ``T @ v`` and ``T @ a`` as a new Response; ``T`` is (m, n_dofs)."""
        return Response(d=T @ self.d, v=T @ self.v, a=T @ self.a)


@dataclass(frozen=True, eq=False, kw_only=True)
class ModalRecurrence(Value):
    """Exact piecewise-linear-force recurrences of n uncoupled modal equations.

    For mode ``i`` with state ``x = [q, q']``:
    ``x_{k+1} = F[i] x_k + G0[i] f_k + G1[i] f_{k+1}``.

    Attributes
    ----------
    omega : (n,) array
        Circular frequencies, rad/s (0 for rigid-body modes).
    zeta : (n,) array
        Critical damping ratios.
    h : float
        Time step, s.
    F : (n, 2, 2) array
        State transition matrices ``expm(A h)``.
    G0, G1 : (n, 2) arrays
        Weights of the force at the start and at the end of the step.
    """

    omega: Array
    zeta: Array
    h: float
    F: Array
    G0: Array
    G1: Array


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


def _first_order_hold(A: Array, B: Array, h: float, sigma: Array) -> tuple[Array, Array, Array]:
    """Discretise ``y' = A y + B u`` exactly for ``u`` linear over each step.

    Parameters
    ----------
    A : (..., 2m, 2m) array
        State matrices, 1/s, for the state ``y = [x; x']`` (m displacements first).
    B : (..., 2m, m) array
        Input matrices.
    h : float
        Time step, s.
    sigma : (...) array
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
    ``G1 = Γ2``. No inverse of ``A`` appears, so singular ``A`` (rigid-body modes) and
    defective ``A`` (critical damping) need no special case (Franklin, Powell & Workman,
    *Digital Control of Dynamic Systems*, §6.3; pyyeti's ``SolveExp2``).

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


def _check_step(h: float) -> float:
    if not np.isfinite(h) or h <= 0:
        raise fault("h", f"time step is {h}, expected a finite value > 0")
    return float(h)


def _check_force(force: ArrayLike, n: int) -> Array:
    f = np.asarray(force, dtype=float)
    require_shape(f, (n, None), "force")
    if f.shape[1] < 1:
        raise fault("force", "has no time samples")
    require_finite(f, "force")
    return f


def modal_recurrence(omega: ArrayLike, zeta: ArrayLike, h: float) -> ModalRecurrence:
    """Precompute the exact recurrences of ``q'' + 2 zeta omega q' + omega^2 q = f``.

    Parameters
    ----------
    omega : (n,) array_like
        Circular frequencies, rad/s, >= 0.
    zeta : float or (n,) array_like
        Critical damping ratios, >= 0: under-, critically or over-damped. Rigid modes
        (``omega = 0``) are undamped whatever their ``zeta``.
    h : float
        Time step, s.

    Returns
    -------
    ModalRecurrence

    Notes
    -----
    Per mode ``A = [[0, 1], [-omega^2, -2 zeta omega]]`` and ``B = [0, 1]^T``. All n
    augmented 4 x 4 exponentials of :func:`_first_order_hold` are taken in one batched
    ``scipy.linalg.expm`` call, with the balancing scale ``σ = max(omega, 1/h)``.
    """
    h = _check_step(h)
    omega = np.asarray(omega, dtype=float)
    if omega.ndim != 1:
        raise fault("omega", f"has shape {omega.shape}, expected (n,)")
    zeta = np.asarray(zeta, dtype=float)
    if zeta.ndim == 0:
        zeta = np.full(omega.shape, float(zeta))
    require_shape(zeta, omega.shape, "zeta")
    for name, value in (("omega", omega), ("zeta", zeta)):
        require_finite(value, name)
        if value.size and value.min() < 0:
            raise fault(name, f"has a negative value {value.min():.6g}")
    n = omega.size
    A = np.zeros((n, 2, 2))
    A[:, 0, 1] = 1.0
    A[:, 1, 0] = -(omega**2)
    A[:, 1, 1] = -2.0 * zeta * omega
    B = np.zeros((n, 2, 1))
    B[:, 1, 0] = 1.0
    F, G0, G1 = _first_order_hold(A, B, h, np.maximum(omega, 1.0 / h))
    return ModalRecurrence(omega=omega, zeta=zeta, h=h, F=F, G0=G0[:, :, 0], G1=G1[:, :, 0])


def _march_modes(rec: ModalRecurrence, f: Array, x: Array) -> Array:
    """March every mode over the samples of ``f`` from the state ``x`` at its first sample.

    Parameters
    ----------
    rec : ModalRecurrence
    f : (n, m + 1) array
        Modal forces at ``m + 1`` consecutive samples.
    x : (2, n) array
        ``[q; q']`` at the first of those samples.

    Returns
    -------
    (m, 2, n) array
        ``[q; q']`` at the ``m`` later samples, time-major.

    Notes
    -----
    Per mode ``F x = diag(F) * x + antidiag(F) * swap(x)`` elementwise, so one step is a few
    elementwise operations on (2, n) arrays, vectorised over modes.
    """
    diagonal = np.stack([rec.F[:, 0, 0], rec.F[:, 1, 1]])
    antidiagonal = np.stack([rec.F[:, 0, 1], rec.F[:, 1, 0]])
    fT = np.ascontiguousarray(f.T)[:, None, :]
    R = fT[:-1] * rec.G0.T + fT[1:] * rec.G1.T
    X = np.empty_like(R)
    for k in range(R.shape[0]):
        x = diagonal * x + antidiagonal * x[::-1] + R[k]
        X[k] = x
    return X


def march_modal(rec: ModalRecurrence, force: ArrayLike) -> Response:
    """March the modal recurrences of ``rec`` under ``force``, starting from rest.

    Parameters
    ----------
    rec : ModalRecurrence
    force : (n, n_t) array_like
        Modal forces at ``t_k = k h`` (per unit modal mass), linear between samples.

    Returns
    -------
    Response
        Modal ``q``, ``q'`` and ``q''``, each (n, n_t).

    Notes
    -----
    The recurrence ``x_{k+1} = F x_k + r_k``, ``r_k = G0 f_k + G1 f_{k+1}``, is marched by a
    Python loop over time vectorised over modes (:func:`_march_modes`), in blocks of
    :data:`BLOCK_STEPS` steps so that ``r``, the time-major states and all temporaries stay in
    cache; only the outputs are (n, n_t). ``scipy.signal.lfilter`` on the equivalent
    second-order difference equation ``x_{k+2} - tr(F) x_{k+1} + det(F) x_k = ...`` is faster,
    but its poles near ``z = 1`` are sensitive: rounding ``tr F ≈ 2 - (omega h)^2`` moves the
    frequency by about ``eps / (omega h)^2`` relative. Over 1e5 steps of a 0.1 Hz mode at
    h = 1 ms it was wrong by 1e-8 (a rigid mode by 7e-9), the state recurrence by 4e-12.

    The acceleration ``q''_k = f_k - 2 zeta omega q'_k - omega^2 q_k`` is exact at the samples.
    """
    f = _check_force(force, rec.omega.size)
    n, n_t = f.shape
    two_zeta_omega = (2.0 * rec.zeta * rec.omega)[:, None]
    omega2 = (rec.omega**2)[:, None]
    d, v, a = np.zeros((n, n_t)), np.zeros((n, n_t)), np.zeros((n, n_t))
    a[:, 0] = f[:, 0]
    x = np.zeros((2, n))
    for k in range(0, n_t - 1, BLOCK_STEPS):
        stop = min(k + BLOCK_STEPS, n_t - 1)
        X = _march_modes(rec, f[:, k : stop + 1], x)
        x = X[-1]
        cols = slice(k + 1, stop + 1)
        d[:, cols] = X[:, 0, :].T
        v[:, cols] = X[:, 1, :].T
        a[:, cols] = f[:, cols] - two_zeta_omega * v[:, cols] - omega2 * d[:, cols]
    return Response(d=d, v=v, a=a)


def solve_modal(omega: ArrayLike, zeta: ArrayLike, force: ArrayLike, h: float) -> Response:
    """Response of ``q'' + 2 zeta omega q' + omega^2 q = f`` from rest.

    Parameters
    ----------
    omega, zeta, h
        As for :func:`modal_recurrence`.
    force : (n, n_t) array_like
        Modal forces at ``t_k = k h``, linear between samples.

    Returns
    -------
    Response
        ``q``, ``q'``, ``q''``, each (n, n_t); see :func:`march_modal`.
    """
    return march_modal(modal_recurrence(omega, zeta, h), force)


def static_response(force: ArrayLike, h: float) -> Response:
    """Response of massless (static) coordinates with unit stiffness: ``q = f``.

    Parameters
    ----------
    force : (n_s, n_t) array_like
        Forces on the static coordinates at ``t_k = k h`` (``n_s`` may be 0).
    h : float
        Time step, s.

    Returns
    -------
    Response
        ``d = f`` exactly; ``v`` and ``a`` are ``f'`` and ``f''`` by central differences
        (``numpy.gradient``, one-sided at the ends), each (n_s, n_t).

    Notes
    -----
    A coordinate without inertia follows its force, so ``d`` is exact at every instant. A
    piecewise-linear force has no rate at its kinks; the central difference at ``t_k`` is the
    mean slope over ``[t_k - h/2, t_k + h/2]``, a second-order estimate of the rate of the
    smooth force the samples stand for.
    """
    h = _check_step(h)
    f = np.asarray(force, dtype=float)
    require_shape(f, (None, None), "force")
    f = _check_force(f, f.shape[0])
    if f.shape[1] < 2:
        return Response(d=f.copy(), v=np.zeros_like(f), a=np.zeros_like(f))
    v = np.gradient(f, h, axis=1)
    return Response(d=f.copy(), v=v, a=np.gradient(v, h, axis=1))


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
    Cholesky solves. The balancing scale of :func:`_first_order_hold` is
    ``σ = max(sqrt(||M^-1 K||_1), 1/h)``, an upper bound on the highest frequency.
    """
    h = _check_step(h)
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
    F, G0, G1 = _first_order_hold(A, B, h, np.asarray(sigma))
    return StateRecurrence(h=h, F=F, G0=G0, G1=G1, C=C, K=K, M_cholesky=L)


def march_state(rec: StateRecurrence, force: ArrayLike) -> Response:
    """March the coupled recurrence of ``rec`` under ``force``, starting from rest.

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
    f = _check_force(force, n)
    R = np.ascontiguousarray((rec.G0 @ f[:, :-1] + rec.G1 @ f[:, 1:]).T)
    y = np.zeros((f.shape[1], 2 * n))
    FT = rec.F.T
    for k in range(R.shape[0]):
        y[k + 1] = y[k] @ FT + R[k]
    d = np.ascontiguousarray(y[:, :n].T)
    v = np.ascontiguousarray(y[:, n:].T)
    a = la.cho_solve((rec.M_cholesky, True), f - rec.C @ v - rec.K @ d)
    return Response(d=d, v=v, a=a)


def solve_coupled(M: ArrayLike, C: ArrayLike, K: ArrayLike, force: ArrayLike, h: float) -> Response:
    """Response of ``M x'' + C x' + K x = f`` from rest.

    Parameters
    ----------
    M, C, K, h
        As for :func:`state_recurrence`.
    force : (n, n_t) array_like
        Forces at ``t_k = k h``, N, linear between samples.

    Returns
    -------
    Response
        ``x``, ``x'``, ``x''``, each (n, n_t); see :func:`march_state`.
    """
    return march_state(state_recurrence(M, C, K, h), force)
