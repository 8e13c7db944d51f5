"""Exact time integration of linear second-order systems under piecewise-linear forces.

Forces are sampled at ``t_k = k h`` (``k = 0 .. n_t - 1``) and are linear between samples
(first-order hold). Every integrator here is exact for that force, up to roundoff, for any
damping: rigid-body modes, under-, critically and over-damped modes, and coupled
(non-diagonal) mass, damping and stiffness. A response starts from rest, in static
equilibrium (``initial="static"``, :data:`~recla.dynamics.response.Initial`) or from given
``d0, v0``; a batch of load cases ``(n_cases, n, n_t)`` is integrated in one call.

Each integrator is split SciPy-style into "precompute, then step":

- uncoupled modal equations ``q'' + 2 zeta omega q' + omega^2 q = f``:
  :func:`modal_recurrence`, then :func:`march_modal` (both in :func:`solve_modal`);
- coupled equations ``M x'' + C x' + K x = f``, ``M`` symmetric positive definite:
  :func:`~recla.dynamics.coupled.coupled_recurrence`, then
  :func:`~recla.dynamics.coupled.march_coupled` (both in
  :func:`~recla.dynamics.coupled.solve_coupled`), with the rigid-body modes integrated apart;
- massless (static) coordinates: :func:`static_response`.

The dense state-space recurrence (:mod:`recla.dynamics.state`) stays as the independent
reference. The stepping loops are compiled by numba when it is installed (the ``fast`` extra;
:mod:`recla.dynamics.kernels`), else run in numpy, with the same results to roundoff.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_finite, require_shape
from recla.dynamics.coupled import CoupledPlan, coupled_recurrence, march_coupled, solve_coupled
from recla.dynamics.foh import modal_coefficients
from recla.dynamics.kernels import Backend, numba_kernels
from recla.dynamics.kernels import march_modal as _march_modal_kernel
from recla.dynamics.response import (
    INITIAL,
    Initial,
    Response,
    batched_force,
    check_initial,
    check_step,
    finished,
    initial_state,
    output_arrays,
)
from recla.dynamics.state import StateRecurrence, march_state, state_recurrence
from recla.tolerances import RIGID_HZ
from recla.values import Value

__all__ = [
    "INITIAL",
    "Backend",
    "CoupledPlan",
    "Initial",
    "ModalRecurrence",
    "Response",
    "StateRecurrence",
    "coupled_recurrence",
    "march_coupled",
    "march_modal",
    "march_state",
    "modal_recurrence",
    "solve_coupled",
    "solve_modal",
    "state_recurrence",
    "static_response",
    "warmup",
]

Array = NDArray[np.float64]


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
    coef : (n, 10) array
        ``[F, G, A, B, Fp, Gp, Ap, Bp, 2 zeta omega, omega^2]`` per mode
        (:func:`recla.dynamics.foh.modal_coefficients`).
    rigid : (n,) bool array
        The rigid-body modes: they start at rest under ``initial="static"``.
    """

    omega: Array
    zeta: Array
    h: float
    coef: Array
    rigid: NDArray[np.bool_]

    @property
    def n(self) -> int:
        """The number of modes."""
        return int(self.omega.size)

    @property
    def F(self) -> Array:
        """State transition matrices ``expm(A h)``, (n, 2, 2)."""
        return self.coef[:, [0, 1, 4, 5]].reshape(-1, 2, 2)

    @property
    def G0(self) -> Array:
        """Weights of the force at the start of the step, (n, 2)."""
        return self.coef[:, [2, 6]]

    @property
    def G1(self) -> Array:
        """Weights of the force at the end of the step, (n, 2)."""
        return self.coef[:, [3, 7]]


def modal_recurrence(
    omega: ArrayLike, zeta: ArrayLike, h: float, *, rigid: ArrayLike | None = None
) -> ModalRecurrence:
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
    rigid : (n,) array_like of bool, optional
        The rigid-body modes (only ``initial="static"`` uses them); by default those below
        :data:`~recla.tolerances.RIGID_HZ`.

    Returns
    -------
    ModalRecurrence

    Notes
    -----
    Per mode ``A = [[0, 1], [-omega^2, -2 zeta omega]]`` and ``B = [0, 1]^T``; the exact
    first-order-hold coefficients of all n modes come from one vectorised exponential of the
    augmented 4 x 4 matrices (:func:`recla.dynamics.foh.modal_coefficients`).
    """
    h = check_step(h)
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
    if rigid is None:
        is_rigid = omega <= 2 * np.pi * RIGID_HZ
    else:
        is_rigid = np.asarray(rigid, dtype=bool)
        require_shape(is_rigid, omega.shape, "rigid")
    return ModalRecurrence(omega=omega, zeta=zeta, h=h, coef=modal_coefficients(omega, zeta, h),
                           rigid=is_rigid)


def march_modal(
    rec: ModalRecurrence,
    force: ArrayLike,
    *,
    initial: Initial = "rest",
    d0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    backend: Backend = "auto",
    out: Response | None = None,
) -> Response:
    """March the modal recurrences of ``rec`` under ``force``.

    Parameters
    ----------
    rec : ModalRecurrence
    force : (n, n_t) or (n_cases, n, n_t) array_like
        Modal forces (per unit modal mass) at ``t_k = k h``, linear between samples.
    initial : {"rest", "static"}
        ``"rest"``: ``q(0) = q'(0) = 0``, a nonzero ``f_0`` acting as a step at ``0+``;
        ``"static"``: the elastic modes start in static equilibrium with the first sample,
        ``q(0) = f_0 / omega^2``, the rigid-body modes at 0 (pyyeti's ``static_ic``). Not with
        ``d0``; ``v0`` still applies.
    d0, v0 : (n,) or (n_cases, n) array_like, optional
        Initial displacements and velocities (default 0).
    backend : {"auto", "numba", "numpy"}
        The stepping loop (:data:`recla.dynamics.kernels.Backend`).
    out : Response, optional
        C-contiguous float64 outputs of the result's shape to write into: reusing memory
        saves the page faults of fresh arrays, about a third of the time at 500 x 20,000.

    Returns
    -------
    Response
        Modal ``q``, ``q'`` and ``q''`` of the force's shape.

    Notes
    -----
    Each mode's recurrence runs along its own row of the force and of the outputs
    (:func:`recla.dynamics.kernels.march_modal`); the acceleration
    ``q''_k = f_k - 2 zeta omega q'_k - omega^2 q_k`` is exact at the samples. The force is
    read once and ``d, v, a`` written once, without temporaries: the compiled loop runs at the
    speed of that memory traffic. ``scipy.signal.lfilter`` on the equivalent second-order
    difference equation would be faster in numpy, but its poles near ``z = 1`` are
    sensitive: over 1e5 steps of a 0.1 Hz mode at h = 1 ms it was wrong by 1e-8, the state
    recurrence by 4e-12.
    """
    check_initial(initial, d0)
    f, batched = batched_force(force, rec.n)
    n_cases, n, _ = f.shape
    if initial == "static":
        safe = np.where(rec.rigid, 1.0, rec.omega**2)
        x0 = np.ascontiguousarray(np.where(rec.rigid, 0.0, f[:, :, 0] / safe))
    else:
        x0 = initial_state(d0, n_cases, n, "d0")
    y0 = initial_state(v0, n_cases, n, "v0")
    d, v, a = output_arrays(f.shape, out)
    _march_modal_kernel(rec.coef, f, x0, y0, d, v, a, backend)
    return finished(f, d, v, a, batched)


def solve_modal(
    omega: ArrayLike, zeta: ArrayLike, force: ArrayLike, h: float, **options: Any
) -> Response:
    """Response of ``q'' + 2 zeta omega q' + omega^2 q = f``.

    Parameters
    ----------
    omega, zeta, h
        As for :func:`modal_recurrence`.
    force : (n, n_t) or (n_cases, n, n_t) array_like
        Modal forces at ``t_k = k h``, linear between samples.
    **options
        ``rigid`` for :func:`modal_recurrence`; ``initial``, ``d0``, ``v0``, ``backend`` and
        ``out`` for :func:`march_modal`.

    Returns
    -------
    Response
        ``q``, ``q'``, ``q''`` of the force's shape (from rest unless told otherwise).
    """
    rec = modal_recurrence(omega, zeta, h, rigid=options.pop("rigid", None))
    return march_modal(rec, force, **options)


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
    A coordinate without inertia follows its force, so ``d`` is exact at every instant, from
    rest or in static equilibrium alike. A piecewise-linear force has no rate at its kinks;
    the central difference at ``t_k`` is the mean slope over ``[t_k - h/2, t_k + h/2]``, a
    second-order estimate of the rate of the smooth force the samples stand for.
    """
    h = check_step(h)
    f = np.asarray(force, dtype=float)
    require_shape(f, (None, None), "force")
    if f.shape[1] < 1:
        raise fault("force", "has no time samples")
    if f.shape[0] == 0:  # no static modes (the common case): nothing to differentiate
        return Response(d=f.copy(), v=f.copy(), a=f.copy())
    require_finite(f, "force")
    if f.shape[1] < 2:
        return Response(d=f.copy(), v=np.zeros_like(f), a=np.zeros_like(f))
    v = np.gradient(f, h, axis=1)
    return Response(d=f.copy(), v=v, a=np.gradient(v, h, axis=1))


def warmup() -> bool:
    """Compile (or load from the on-disk cache) every numba kernel on tiny inputs.

    The kernels compile on their first call otherwise; a benchmark calls this first, so that
    the compilation is not timed. Returns whether numba is in use.
    """
    if numba_kernels() is None:
        return False
    solve_modal([0.0, 1.0, 2.0, 3.0, 4.0], 0.1, np.ones((5, 3)), 0.01, backend="numba")
    M, K = np.eye(3), np.diag([0.0, 4.0, 9.0])
    C = np.array([[0.0, 0.0, 0.0], [0.0, 0.2, 0.05], [0.0, 0.05, 0.3]])
    solve_coupled(M, C, K, np.ones((3, 3)), 0.01, backend="numba")
    return True
