"""Percent differences of peaks against a reference, in pyyeti's ``rptpct`` convention.

For each row of a response group, with ``a`` the result's peak magnitude and ``b`` the
reference's (``max(|max|, |min|)``, :attr:`recla.results.peaks.Peaks.absmax`)::

    pct_diff = 100 (a - b) / b

positive where the result exceeds the reference: pyyeti's ``cla.rptpct1`` with
``doabsmax=True``. Rows are matched by index within a group, cases by name.

A row whose reference peak is below :data:`~recla.tolerances.PCT_FILTER_RTOL` (1e-6) of the
largest reference peak of its group gets no percent difference (NaN, ``filtered``): a ratio
to a number that is zero for the analysis tells nothing. pyyeti filters by an absolute value
(``filterval``, 1e-6 in the group's units) instead; the relative rule does not depend on the
units.

The summaries follow ``rptpct1`` too: :func:`histogram` bins the differences into bins of
width ``inc`` centred on multiples of it, :func:`within` counts the share of rows within 1, 2,
5, ... % by those bin centres, and :func:`statistics` gives ``[min, max, mean, std]``
(``ddof=1``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from recla.checks import require_shape
from recla.results.peaks import Peaks
from recla.tolerances import PCT_FILTER_RTOL
from recla.values import Value

WITHIN = (1, 2, 5, 10, 15, 20, 25, 50, 100, 500)
"""The ladder of ``rptpct1``'s "x % of values are within y %" lines."""


def pct_diff(
    peak: NDArray[np.float64], reference_peak: NDArray[np.float64],
    filter_rtol: float = PCT_FILTER_RTOL,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``100 (a - b) / b`` per row, and which rows were filtered.

    Parameters
    ----------
    peak, reference_peak : ndarray, shape (n,)
        Peak magnitudes ``a`` and ``b`` (non-negative) of one group's rows.
    filter_rtol : float
        Rows with ``b < filter_rtol * max(b)`` are filtered (all rows, when ``max(b) = 0``).

    Returns
    -------
    pct : ndarray, shape (n,)
        The difference in %, NaN where filtered.
    filtered : ndarray of bool, shape (n,)
    """
    a, b = np.asarray(peak, dtype=float), np.asarray(reference_peak, dtype=float)
    require_shape(b, np.shape(a), "reference_peak")
    top = float(np.max(b, initial=0.0))
    filtered = (b < filter_rtol * top) | (b <= 0.0) | ~np.isfinite(b)
    pct = np.full(a.shape, np.nan)
    keep = ~filtered
    pct[keep] = 100.0 * (a[keep] - b[keep]) / b[keep]
    return pct, filtered


@dataclass(frozen=True, eq=False, kw_only=True)
class PercentDiff(Value):
    """The percent differences of one group of one case against one reference.

    Attributes
    ----------
    case, group : str
    labels : tuple of str
        The result's row labels.
    peak, reference_peak : ndarray, shape (n_rows,)
        Peak magnitudes; ``reference_peak`` is NaN for rows the reference does not have.
    pct : ndarray, shape (n_rows,)
        ``100 (peak - reference_peak) / reference_peak``, NaN where filtered.
    filtered : ndarray of bool, shape (n_rows,)
        Rows without a percent difference (a reference peak below the filter, or no
        reference row).
    """

    case: str
    group: str
    labels: tuple[str, ...]
    peak: NDArray[np.float64]
    reference_peak: NDArray[np.float64]
    pct: NDArray[np.float64]
    filtered: NDArray[np.bool_]

    @property
    def compared(self) -> NDArray[np.float64]:
        """The percent differences of the rows that have one."""
        return self.pct[~self.filtered]


def compare_peaks(
    peaks: Sequence[Peaks], reference: Sequence[Peaks], filter_rtol: float = PCT_FILTER_RTOL
) -> list[PercentDiff]:
    """Percent differences of every group of every case that the reference also has.

    Rows are matched by index; rows beyond the reference's count get a NaN reference peak
    and are filtered. Cases and groups the reference lacks are left out.
    """
    by_key = {(p.case, p.group): p for p in reference}
    out = []
    for p in peaks:
        ref = by_key.get((p.case, p.group))
        if ref is None:
            continue
        b = np.full(p.n_rows, np.nan)
        n = min(p.n_rows, ref.n_rows)
        b[:n] = ref.absmax[:n]
        pct = np.full(p.n_rows, np.nan)
        filtered = np.ones(p.n_rows, dtype=bool)
        pct[:n], filtered[:n] = pct_diff(p.absmax[:n], b[:n], filter_rtol)
        out.append(PercentDiff(case=p.case, group=p.group, labels=p.labels, peak=p.absmax,
                               reference_peak=b, pct=pct, filtered=filtered))
    return out


def histogram(
    pct: NDArray[np.float64], inc: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """``rptpct1``'s histogram: ``(centre, count, percent)`` of the non-empty bins.

    Bin ``k`` holds ``[(k - 1/2) inc, (k + 1/2) inc)`` and is centred on ``k inc``; NaNs are
    left out and the percentages are of the rows counted.
    """
    p = np.asarray(pct, dtype=float)
    p = p[np.isfinite(p)]
    with np.errstate(over="ignore"):  # a difference beyond 1e308 inc is its own bin
        k = np.floor(p / inc + 0.5)  # whole numbers, kept as floats: no integer overflow
    centres, counts = np.unique(k, return_counts=True)
    share = 100.0 * counts / max(int(counts.sum()), 1)
    return centres * inc, counts.astype(np.int64), share


def within(pct: NDArray[np.float64], inc: float = 1.0) -> list[tuple[int, float]]:
    """``(x, share)``: the % of rows whose bin centre is within ``x`` %, for the ``x`` of
    :data:`WITHIN` at which the share grows, up to the first that reaches 100 %."""
    centres, _, share = histogram(pct, inc)
    out: list[tuple[int, float]] = []
    last = -1.0
    total = round(float(share.sum()) * 10)
    for x in WITHIN:
        value = float(share[np.abs(centres) <= x].sum())
        if value > last:
            out.append((x, value))
        if round(value * 10) == total:
            break
        last = value
    return out


def statistics(pct: NDArray[np.float64]) -> tuple[float, float, float, float]:
    """``(min, max, mean, std)`` of the finite differences (``std`` with ``ddof=1``; NaN for
    fewer than two)."""
    p = np.asarray(pct, dtype=float)
    p = p[np.isfinite(p)]
    if p.size == 0:
        return (np.nan, np.nan, np.nan, np.nan)
    with np.errstate(over="ignore", invalid="ignore"):  # beyond 1e154 %: inf, as it is
        std = float(np.std(p, ddof=1)) if p.size > 1 else float("nan")
        mean = float(p.mean())
    return float(p.min()), float(p.max()), mean, std
