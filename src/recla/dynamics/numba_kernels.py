"""The stepping loops of the exact integrators, compiled by numba (the ``fast`` extra).

Imported only by :mod:`recla.dynamics.kernels`, on the first integration that uses numba, so
that ``import recla`` and ``recla --help`` never load numba. Each kernel has a numpy twin in
that module computing the same recurrence (they agree to roundoff, see the tests).

The compiled code is cached on disk (``cache=True``) in a per-user folder,
``$XDG_CACHE_HOME/recla/numba`` (default ``~/.cache/recla/numba``), unless ``NUMBA_CACHE_DIR``
says otherwise: the first integration compiles for 5-60 s depending on the machine's load, the
following processes load the cache in about a second. The cache is keyed by this file's path
and modification time. Kernels take whole C-contiguous arrays plus offsets, never views, so
that one compiled specialisation serves every call. ``fastmath`` is off: the results are those
of the numpy path to roundoff.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def cache_folder() -> Path:
    """The per-user folder of recla's compiled kernels."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "recla" / "numba"


def _group4(c: Array, f: Array, d0: Array, v0: Array, d: Array, v: Array, a: Array,
            case: int, i: int) -> None:  # pragma: no cover - compiled
    """Modes ``i .. i+3`` of load case ``case``: four recurrences interleaved.

    Each mode runs along its own row (unit stride in the force and the outputs); four
    independent dependency chains in one loop hide the latency of the multiply-adds (a single
    chain per loop is 1.5 times slower). ``c`` holds :func:`recla.dynamics.foh.modal_coefficients`.
    """
    nt = f.shape[2]
    F0, G0, A0, B0, Fp0, Gp0, Ap0, Bp0, c0, k0 = c[i, 0], c[i, 1], c[i, 2], c[i, 3], \
        c[i, 4], c[i, 5], c[i, 6], c[i, 7], c[i, 8], c[i, 9]
    F1, G1, A1, B1, Fp1, Gp1, Ap1, Bp1, c1, k1 = c[i + 1, 0], c[i + 1, 1], c[i + 1, 2], \
        c[i + 1, 3], c[i + 1, 4], c[i + 1, 5], c[i + 1, 6], c[i + 1, 7], c[i + 1, 8], \
        c[i + 1, 9]
    F2, G2, A2, B2, Fp2, Gp2, Ap2, Bp2, c2, k2 = c[i + 2, 0], c[i + 2, 1], c[i + 2, 2], \
        c[i + 2, 3], c[i + 2, 4], c[i + 2, 5], c[i + 2, 6], c[i + 2, 7], c[i + 2, 8], \
        c[i + 2, 9]
    F3, G3, A3, B3, Fp3, Gp3, Ap3, Bp3, c3, k3 = c[i + 3, 0], c[i + 3, 1], c[i + 3, 2], \
        c[i + 3, 3], c[i + 3, 4], c[i + 3, 5], c[i + 3, 6], c[i + 3, 7], c[i + 3, 8], \
        c[i + 3, 9]
    f0, f1, f2, f3 = f[case, i], f[case, i + 1], f[case, i + 2], f[case, i + 3]
    D0, D1, D2, D3 = d[case, i], d[case, i + 1], d[case, i + 2], d[case, i + 3]
    V0, V1, V2, V3 = v[case, i], v[case, i + 1], v[case, i + 2], v[case, i + 3]
    X0, X1, X2, X3 = a[case, i], a[case, i + 1], a[case, i + 2], a[case, i + 3]
    x0, x1, x2, x3 = d0[case, i], d0[case, i + 1], d0[case, i + 2], d0[case, i + 3]
    y0, y1, y2, y3 = v0[case, i], v0[case, i + 1], v0[case, i + 2], v0[case, i + 3]
    p0, p1, p2, p3 = f0[0], f1[0], f2[0], f3[0]
    D0[0], D1[0], D2[0], D3[0] = x0, x1, x2, x3
    V0[0], V1[0], V2[0], V3[0] = y0, y1, y2, y3
    X0[0] = p0 - c0 * y0 - k0 * x0
    X1[0] = p1 - c1 * y1 - k1 * x1
    X2[0] = p2 - c2 * y2 - k2 * x2
    X3[0] = p3 - c3 * y3 - k3 * x3
    for j in range(1, nt):
        q0, q1, q2, q3 = f0[j], f1[j], f2[j], f3[j]
        e0 = F0 * x0 + G0 * y0 + A0 * p0 + B0 * q0
        y0 = Fp0 * x0 + Gp0 * y0 + Ap0 * p0 + Bp0 * q0
        x0 = e0
        e1 = F1 * x1 + G1 * y1 + A1 * p1 + B1 * q1
        y1 = Fp1 * x1 + Gp1 * y1 + Ap1 * p1 + Bp1 * q1
        x1 = e1
        e2 = F2 * x2 + G2 * y2 + A2 * p2 + B2 * q2
        y2 = Fp2 * x2 + Gp2 * y2 + Ap2 * p2 + Bp2 * q2
        x2 = e2
        e3 = F3 * x3 + G3 * y3 + A3 * p3 + B3 * q3
        y3 = Fp3 * x3 + Gp3 * y3 + Ap3 * p3 + Bp3 * q3
        x3 = e3
        D0[j], D1[j], D2[j], D3[j] = x0, x1, x2, x3
        V0[j], V1[j], V2[j], V3[j] = y0, y1, y2, y3
        X0[j] = q0 - c0 * y0 - k0 * x0
        X1[j] = q1 - c1 * y1 - k1 * x1
        X2[j] = q2 - c2 * y2 - k2 * x2
        X3[j] = q3 - c3 * y3 - k3 * x3
        p0, p1, p2, p3 = q0, q1, q2, q3


def _single(c: Array, f: Array, d0: Array, v0: Array, d: Array, v: Array, a: Array,
            case: int, i: int) -> None:  # pragma: no cover - compiled
    """Mode ``i`` of load case ``case`` alone (the ``n % 4`` leftover modes)."""
    nt = f.shape[2]
    F, G, A, B, Fp, Gp, Ap, Bp, cc, kk = c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], \
        c[i, 5], c[i, 6], c[i, 7], c[i, 8], c[i, 9]
    fr, D, V, X = f[case, i], d[case, i], v[case, i], a[case, i]
    x, y, p = d0[case, i], v0[case, i], fr[0]
    D[0], V[0], X[0] = x, y, p - cc * y - kk * x
    for j in range(1, nt):
        q = fr[j]
        e = F * x + G * y + A * p + B * q
        y = Fp * x + Gp * y + Ap * p + Bp * q
        x = e
        D[j], V[j], X[j] = x, y, q - cc * y - kk * x
        p = q


def _march_modal(c: Array, f: Array, d0: Array, v0: Array, d: Array, v: Array,
                 a: Array) -> None:  # pragma: no cover - compiled
    """Every mode of every load case: ``f, d, v, a`` are (n_cases, n, n_t), ``d0, v0``
    (n_cases, n)."""
    n_cases, n = f.shape[0], f.shape[1]
    for case in range(n_cases):
        i = 0
        while i + 4 <= n:
            group4(c, f, d0, v0, d, v, a, case, i)
            i += 4
        while i < n:
            single(c, f, d0, v0, d, v, a, case, i)
            i += 1


def _march_complex(coef: Array, h: float, Wt: Array, m: int, first: bool, y: Array,
                   wp: Array, Yt: Array, nk: int, nr: int) -> None:  # pragma: no cover
    """March the complex modes and the rigid partition over the first ``m`` rows of a block.

    ``coef`` (3, 2, nk) holds the real and imaginary parts of ``E``, ``P`` and ``Q``
    (:func:`recla.dynamics.foh.complex_weights`). ``Wt`` (T, 2 nk + nr) holds the inputs
    ``[Re w, Im w, g_r]`` at the block's samples; ``y`` (2 nk + 2 nr) the state
    ``[Re y, Im y, q_r, v_r]`` and ``wp`` the input row of the sample before the block (both
    carried to the next block). Row ``j`` of ``Yt`` (T, 2 nk + 3 nr) receives
    ``[q_r, Re y, Im y, v_r, g_r]`` at sample ``j``. ``first``: the block starts at sample 0,
    whose state is the initial one. Contiguous slices (no index arithmetic in the inner loops)
    let LLVM vectorise over the modes.
    """
    Er, Ei, Pr, Pi, Qr, Qi = coef[0, 0], coef[0, 1], coef[1, 0], coef[1, 1], coef[2, 0], \
        coef[2, 1]
    h2_3, h2_6, h_2 = h * h / 3.0, h * h / 6.0, h / 2.0
    two = 2 * nk
    yr, yi, yq, yv = y[:nk], y[nk:two], y[two : two + nr], y[two + nr :]
    pr, pi, pg = wp[:nk], wp[nk:two], wp[two:]
    for j in range(m):
        w, row = Wt[j], Yt[j]
        wr, wi, g = w[:nk], w[nk:two], w[two:]
        if not (first and j == 0):
            for i in range(nk):
                re, im = yr[i], yi[i]
                yr[i] = Er[i] * re - Ei[i] * im + (Pr[i] * pr[i] - Pi[i] * pi[i]) + (
                    Qr[i] * wr[i] - Qi[i] * wi[i])
                yi[i] = Er[i] * im + Ei[i] * re + (Pr[i] * pi[i] + Pi[i] * pr[i]) + (
                    Qr[i] * wi[i] + Qi[i] * wr[i])
            for r in range(nr):
                q, s = yq[r], yv[r]
                yq[r] = q + h * s + h2_3 * pg[r] + h2_6 * g[r]
                yv[r] = s + h_2 * (pg[r] + g[r])
        row[:nr] = yq
        row[nr : nr + nk] = yr
        row[nr + nk : nr + two] = yi
        row[nr + two : 2 * nr + two] = yv
        row[2 * nr + two :] = g
        wp[:] = w


def _accel_direct(f: Array, d: Array, a: Array, k: Array, minv: Array, j0: int,
                  m: int) -> None:  # pragma: no cover - compiled
    """``a = minv (f - k d - a)`` in place on columns ``j0 : j0 + m``; ``a`` holds ``C v``."""
    for i in range(f.shape[0]):
        ki, mi = k[i], minv[i]
        fr, dr, ar = f[i], d[i], a[i]
        for j in range(j0, j0 + m):
            ar[j] = mi * (fr[j] - ki * dr[j] - ar[j])


def cached_jit(function: Any) -> Any:
    """``function`` compiled by numba (no Python fallback, no GIL, numpy's error model),
    cached on disk in :func:`cache_folder` unless ``NUMBA_CACHE_DIR`` says otherwise. The
    cache folder is fixed when a kernel is declared; numba's own setting is restored."""
    config: Any = numba.config
    previous = config.CACHE_DIR
    if not previous:
        config.CACHE_DIR = str(cache_folder())
    try:
        return numba.njit(cache=True, nogil=True, error_model="numpy")(function)
    finally:
        config.CACHE_DIR = previous


group4 = cached_jit(_group4)
single = cached_jit(_single)
march_modal = cached_jit(_march_modal)
march_complex = cached_jit(_march_complex)
accel_direct = cached_jit(_accel_direct)
