"""Response histories and the arguments every integrator shares.

A force is sampled at ``t_k = k h`` (``k = 0 .. n_t - 1``), C-ordered with time last: one load
case is ``(n, n_t)``, a batch of load cases ``(n_cases, n, n_t)``. A :class:`Response` holds
``d``, ``v`` and ``a`` of the force's shape. Initial conditions are ``(n,)`` (shared by every
case) or ``(n_cases, n)``; :data:`Initial` names the two standard starts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault
from recla.values import Value

Array = NDArray[np.float64]

Initial = Literal["rest", "static"]
"""How a response starts: ``"rest"``, ``x(0) = x'(0) = 0`` (a nonzero ``f_0`` acts as a step at
``t = 0+``); ``"static"``, the elastic modes in static equilibrium with the first force sample
and at rest, the rigid-body modes at rest (pyyeti's ``static_ic``): an event that begins under
a steady load, such as an engine cutoff."""

INITIAL: tuple[Initial, ...] = get_args(Initial)


@dataclass(frozen=True, eq=False, kw_only=True)
class Response(Value):
    """Displacement, velocity and acceleration histories.

    Each is ``(n_dofs, n_t)``, or ``(n_cases, n_dofs, n_t)`` for a batch of load cases. Column
    ``k`` is the response at ``t_k = k h``. Units follow the equations: with forces in N and
    masses in kg, ``d`` is in m, ``v`` in m/s and ``a`` in m/s^2.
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

    def rows(self, index: NDArray[np.int64] | slice) -> Response:
        """The rows ``index`` (DOFs or modes) of every history, as a new Response."""
        return Response(d=self.d[..., index, :], v=self.v[..., index, :],
                        a=self.a[..., index, :])

    def case(self, k: int) -> Response:
        """Load case ``k`` of a batched Response."""
        return Response(d=self.d[k], v=self.v[k], a=self.a[k])


def check_step(h: float) -> float:
    """The time step as a float; raise unless it is finite and positive."""
    h = float(h)
    if not np.isfinite(h) or h <= 0:
        raise fault("h", f"time step is {h}, expected a finite value > 0")
    return h


def require_initial(value: object, where: str) -> None:
    """Raise (naming ``where``, a dataset or a parameter) unless ``value`` is one of
    :data:`INITIAL`."""
    if value not in INITIAL:
        raise fault(where, f"is {value!r}; expected one of {', '.join(INITIAL)}")


def check_initial(initial: str, d0: ArrayLike | None) -> None:
    """Raise unless ``initial`` is one of :data:`INITIAL`, and not ``"static"`` with ``d0``."""
    require_initial(initial, "initial")
    if initial == "static" and d0 is not None:
        raise fault("initial", "is 'static', which sets the displacement: give d0 or "
                               "initial='static', not both")


def batched_force(force: ArrayLike, n: int) -> tuple[Array, bool]:
    """The force as a C-contiguous ``(n_cases, n, n_t)`` float64 array, and whether it was
    batched (3-D) as given."""
    f = np.asarray(force, dtype=np.float64)
    if f.ndim not in (2, 3):
        raise fault("force", f"has shape {f.shape}; expected (n, n_t) or (n_cases, n, n_t)")
    f3 = f if f.ndim == 3 else f[None]
    if f3.shape[1] != n:
        raise fault("force", f"has shape {f.shape}: {f3.shape[1]} rows, expected {n}")
    if f3.shape[2] < 1:
        raise fault("force", "has no time samples")
    return np.ascontiguousarray(f3), f.ndim == 3


def initial_state(x: ArrayLike | None, n_cases: int, n: int, name: str) -> Array:
    """An initial condition as a C-contiguous ``(n_cases, n)`` array (zeros when None)."""
    if x is None:
        return np.zeros((n_cases, n))
    x = np.asarray(x, dtype=np.float64)
    if x.shape == (n,):
        x = np.broadcast_to(x, (n_cases, n))
    if x.shape != (n_cases, n):
        raise fault(name, f"has shape {x.shape}; expected ({n},) or ({n_cases}, {n})")
    if not np.all(np.isfinite(x)):
        raise fault(name, "contains NaN or infinite values")
    return np.ascontiguousarray(x)


def output_arrays(shape: tuple[int, int, int], out: Response | None) -> tuple[Array, Array, Array]:
    """Fresh ``d, v, a`` arrays of ``shape``, or the caller's (checked) to write into."""
    if out is None:
        return np.empty(shape), np.empty(shape), np.empty(shape)
    arrays = []
    for name in ("d", "v", "a"):
        x = getattr(out, name)
        x3 = x if x.ndim == 3 else x[None]
        if x3.shape != shape or x3.dtype != np.float64 or not x3.flags.c_contiguous:
            raise fault(f"out.{name}", f"must be a C-contiguous float64 array of shape "
                                       f"{shape[1:] if x.ndim == 2 else shape}")
        arrays.append(x3)
    return arrays[0], arrays[1], arrays[2]


def finished(f: Array, d: Array, v: Array, a: Array, batched: bool) -> Response:
    """The Response of a march, after checking that the force was finite.

    A NaN or infinite force sample ``f_k`` reaches every later state through the nonzero
    weights of the exact recurrences, so it shows in the last column of ``d`` or ``v``:
    checking that column (O(n)) replaces a pass over the whole force, which costs a tenth of
    the integration.
    """
    if f.shape[2] == 1:
        ok = bool(np.all(np.isfinite(f)))
    else:
        ok = bool(np.all(np.isfinite(d[:, :, -1])) and np.all(np.isfinite(v[:, :, -1])))
    if not ok:
        raise fault("force", "contains NaN or infinite values (or the response overflows)")
    if batched:
        return Response(d=d, v=v, a=a)
    return Response(d=d[0], v=v[0], a=a[0])
