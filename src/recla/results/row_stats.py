"""Per-row statistics of a comparison in one pass: numba when it imports, else numpy.

:func:`row_deviation` gives, for each row of a prediction ``y`` and its reference ``y_ref``
(both (n, n_t)), the three maxima :func:`recla.results.compare.compare` is made of::

    dev_i = max_t |y_it - y_ref,it|,   peak_i = max_t |y_it|,   peak_ref_i = max_t |y_ref,it|

numpy needs seven passes over the data for them (the difference, then a maximum and a minimum
of each array); the compiled loop reads each array once. A sweep compares two companion
reanalyses per variant, so this is a sweep's inner loop too. Maxima are exact in floating
point, so both paths give the same bits; NaN propagates as in ``numpy.max``.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _peaks(y: Array) -> Array:
    """``max |y|`` of each row as the larger of ``max y`` and ``-min y`` (no ``|y|`` array)."""
    return np.maximum(np.max(y, axis=1), -np.min(y, axis=1))


def row_deviation_numpy(y: Array, y_ref: Array) -> tuple[Array, Array, Array]:
    """:func:`row_deviation` in numpy."""
    return _peaks(y - y_ref), _peaks(y), _peaks(y_ref)


def _row_deviation(y: Array, y_ref: Array, out: Array) -> None:  # pragma: no cover - compiled
    """Rows of ``out`` (4, n): ``dev``, ``peak``, ``peak_ref``, and 0 where the row is finite
    (NaN where ``y - y_ref`` is not: that row is left to numpy).

    Conditional moves rather than ``max``/``min`` (whose NaN handling stops LLVM from
    vectorising): a NaN compares false and would be skipped, but it makes ``d`` NaN, as does an
    infinity, and ``d * 0`` carries that into the flag.
    """
    n, n_t = y.shape
    for i in range(n):
        yi, ri = y[i], y_ref[i]
        dev, hi, lo, hi_ref, lo_ref, flag = 0.0, -np.inf, np.inf, -np.inf, np.inf, 0.0
        for j in range(n_t):
            a, b = yi[j], ri[j]
            d = abs(a - b)
            dev = d if d > dev else dev
            hi = a if a > hi else hi
            lo = a if a < lo else lo
            hi_ref = b if b > hi_ref else hi_ref
            lo_ref = b if b < lo_ref else lo_ref
            flag += d * 0.0
        out[0, i] = dev
        out[1, i] = max(hi, -lo)
        out[2, i] = max(hi_ref, -lo_ref)
        out[3, i] = flag


@cache
def _compiled() -> Any:
    """The compiled :func:`_row_deviation`, or None when numba does not import. Cached on
    disk beside the integrators' kernels
    (:func:`recla.dynamics.numba_kernels.cached_jit`)."""
    try:
        from recla.dynamics.numba_kernels import cached_jit
    except ImportError:
        return None
    return cached_jit(_row_deviation)


def row_deviation(y: Array, y_ref: Array) -> tuple[Array, Array, Array]:
    """Each row's ``max |y - y_ref|``, ``max |y|`` and ``max |y_ref|``.

    Parameters
    ----------
    y, y_ref : (n, n_t) arrays
        A prediction and its reference, same shape, ``n_t >= 1``.

    Returns
    -------
    dev, peak, peak_ref : (n,) arrays
        The maxima over time of each row (NaN where the row holds a NaN).
    """
    kernel = _compiled() if y.size else None
    if kernel is None:
        return row_deviation_numpy(y, y_ref)
    y = np.ascontiguousarray(y, dtype=np.float64)
    y_ref = np.ascontiguousarray(y_ref, dtype=np.float64)
    out = np.empty((4, y.shape[0]))
    kernel(y, y_ref, out)
    odd = np.flatnonzero(out[3] != 0)  # a NaN or an infinity: numpy's answer, exactly
    if odd.size:
        out[:3, odd] = row_deviation_numpy(y[odd], y_ref[odd])
    return out[0], out[1], out[2]
