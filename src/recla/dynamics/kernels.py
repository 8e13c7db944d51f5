"""The stepping loops of the exact integrators: numba kernels when numba imports, else numpy.

Two loops carry every integration (:mod:`recla.dynamics.integrate`,
:mod:`recla.dynamics.coupled`):

* :func:`march_modal`: uncoupled modal recurrences, each mode along its own row;
* :func:`march_complex`: the complex modes and the rigid-body partition of a coupled system,
  over one block of time steps (the matrix products around it are BLAS either way).

Each runs either the compiled kernel of :mod:`recla.dynamics.numba_kernels` (the ``fast``
extra, imported on first use) or a numpy twin computing the same recurrence, vectorised over
modes and stepped in time. The two agree to roundoff (1e-13). :data:`Backend` chooses.
"""

from __future__ import annotations

from types import ModuleType
from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault

Array = NDArray[np.float64]

Backend = Literal["auto", "numba", "numpy"]
"""Which stepping loops run: ``"auto"`` numba's when it imports, else numpy's; ``"numba"``
(an error without numba); ``"numpy"``. Results agree to roundoff; numba's are 10-20 times
faster for uncoupled modes."""

BACKENDS: tuple[Backend, ...] = get_args(Backend)

NUMPY_BLOCK_STEPS = 512
"""Time steps per block of the numpy modal march (speed only, never results)."""


def numba_kernels() -> ModuleType | None:
    """The compiled kernels' module, or None when numba does not import."""
    try:
        from recla.dynamics import numba_kernels as compiled
    except ImportError:
        return None
    return compiled


def compiled(backend: Backend) -> ModuleType | None:
    """The numba kernels if ``backend`` selects them (None for the numpy loops)."""
    if backend not in BACKENDS:
        raise fault("backend", f"is {backend!r}; choose from {', '.join(BACKENDS)}")
    if backend == "numpy":
        return None
    module = numba_kernels()
    if module is None and backend == "numba":
        raise fault("backend", "is 'numba', but numba does not import (pip install "
                               "'recla[fast]')")
    return module


def march_modal(coef: Array, f: Array, d0: Array, v0: Array, d: Array, v: Array, a: Array,
                backend: Backend = "auto") -> None:
    """March uncoupled modal recurrences, writing ``d, v, a`` in place.

    Parameters
    ----------
    coef : (n, 10) array
        :func:`recla.dynamics.foh.modal_coefficients`.
    f : (n_cases, n, n_t) array
        Modal forces, C-contiguous.
    d0, v0 : (n_cases, n) arrays
        Initial displacements and velocities, C-contiguous.
    d, v, a : (n_cases, n, n_t) arrays
        Outputs, C-contiguous.
    backend : Backend
    """
    kernels = compiled(backend)
    if kernels is not None:
        kernels.march_modal(coef, f, d0, v0, d, v, a)
        return
    n_cases, n, nt = f.shape
    N = n_cases * n
    F, G, A, B, Fp, Gp, Ap, Bp, c, k = (np.tile(coef[:, j], n_cases) for j in range(10))
    f2, d2, v2, a2 = (x.reshape(N, nt) for x in (f, d, v, a))
    x, y = d0.reshape(N).copy(), v0.reshape(N).copy()
    d2[:, 0], v2[:, 0] = x, y
    for j0 in range(0, nt - 1, NUMPY_BLOCK_STEPS):
        j1 = min(j0 + NUMPY_BLOCK_STEPS, nt - 1)
        fT = np.ascontiguousarray(f2[:, j0 : j1 + 1].T)
        Rd = fT[:-1] * A + fT[1:] * B
        Rv = fT[:-1] * Ap + fT[1:] * Bp
        Dt, Vt = np.empty_like(Rd), np.empty_like(Rv)
        for j in range(j1 - j0):
            x, y = F * x + G * y + Rd[j], Fp * x + Gp * y + Rv[j]
            Dt[j], Vt[j] = x, y
        d2[:, j0 + 1 : j1 + 1] = Dt.T
        v2[:, j0 + 1 : j1 + 1] = Vt.T
    np.multiply(c[:, None], v2, out=a2)
    a2 += k[:, None] * d2
    np.subtract(f2, a2, out=a2)


def march_complex(coef: Array, h: float, Wt: Array, m: int, first: bool, y: Array, wp: Array,
                  Yt: Array, nk: int, nr: int, kernels: ModuleType | None) -> None:
    """March ``nk`` complex modes and ``nr`` rigid-body modes over one block of samples.

    Parameters
    ----------
    coef : (3, 2, nk) array
        Real and imaginary parts of ``E, P, Q`` (:func:`recla.dynamics.foh.complex_weights`).
    h : float
        Time step, s.
    Wt : (T, 2 nk + nr) array
        Inputs ``[Re w, Im w, g_r]`` at the block's samples (first ``m`` rows used).
    m : int
        Samples in this block.
    first : bool
        The block starts at sample 0, whose state is the initial one (no step).
    y : (2 nk + 2 nr,) array
        State ``[Re y, Im y, q_r, q_r']`` before the block; updated in place.
    wp : (2 nk + nr,) array
        Inputs at the sample before the block; updated in place.
    Yt : (T, 2 nk + 3 nr) array
        Receives ``[q_r, Re y, Im y, q_r', g_r]`` at each sample (first ``m`` rows).
    nk, nr : int
        Complex modes kept (one per conjugate pair) and rigid-body modes.
    kernels : module or None
        :func:`compiled`'s answer.

    Notes
    -----
    A complex mode steps by ``y_{k+1} = E y_k + P w_k + Q w_{k+1}``; a rigid-body mode,
    ``q'' = g`` with ``g`` linear over the step, by the exact double integral
    ``q_{k+1} = q_k + h q'_k + h^2/3 g_k + h^2/6 g_{k+1}``,
    ``q'_{k+1} = q'_k + h/2 (g_k + g_{k+1})``.
    """
    if kernels is not None:
        kernels.march_complex(coef, h, Wt, m, first, y, wp, Yt, nk, nr)
        return
    E = coef[0, 0] + 1j * coef[0, 1]
    P = coef[1, 0] + 1j * coef[1, 1]
    Q = coef[2, 0] + 1j * coef[2, 1]
    two = 2 * nk
    W = np.vstack([wp[None, :], Wt[:m]])  # inputs at samples j - 1 and j
    Wc = W[:, :nk] + 1j * W[:, nk:two]
    R = P * Wc[:-1] + Q * Wc[1:]
    yc = y[:nk] + 1j * y[nk:two]
    Yc = np.empty((m, nk), dtype=np.complex128)
    for j in range(m):
        if not (first and j == 0):
            yc = E * yc + R[j]
        Yc[j] = yc
    y[:nk], y[nk:two] = yc.real, yc.imag
    g = W[:, two:]
    if nr:
        steps = np.ones(m, dtype=bool)
        steps[0] = not first
        inc_v = np.where(steps[:, None], h / 2 * (g[:-1] + g[1:]), 0.0)
        vr = y[two + nr :] + np.cumsum(inc_v, axis=0)
        v_prev = np.vstack([y[None, two + nr :], vr[:-1]])
        inc_q = np.where(steps[:, None], h * v_prev + h * h / 3 * g[:-1] + h * h / 6 * g[1:], 0.0)
        qr = y[two : two + nr] + np.cumsum(inc_q, axis=0)
        y[two : two + nr], y[two + nr :] = qr[-1], vr[-1]
        Yt[:m, :nr] = qr
        Yt[:m, nr + two : 2 * nr + two] = vr
        Yt[:m, 2 * nr + two :] = g[1:]
    Yt[:m, nr : nr + nk] = Yc.real
    Yt[:m, nr + nk : nr + two] = Yc.imag
    wp[:] = Wt[m - 1]


def accel_direct(f: Array, d: Array, a: Array, k: Array, minv: Array, j0: int, m: int,
                 kernels: ModuleType | None) -> None:
    """``a = minv (f - k d - a)`` in place on columns ``j0 : j0 + m`` (``a`` holds ``C v``;
    diagonal mass and stiffness ``minv``, ``k``)."""
    if kernels is not None:
        kernels.accel_direct(f, d, a, k, minv, j0, m)
        return
    cols = slice(j0, j0 + m)
    block = a[:, cols]
    block += k[:, None] * d[:, cols]
    np.subtract(f[:, cols], block, out=block)
    block *= minv[:, None]

