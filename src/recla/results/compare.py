"""Error measures of a predicted response against a reference (METHOD.md).

Over a time window, with ``y`` the prediction and ``y_ref`` the reference (the re-run CLA):

* ``max_dev = max|y - y_ref| / max|y_ref|``: the worst deviation, as a fraction of the peak;
* ``peak_err = (max|y| - max|y_ref|) / max|y_ref|``: the error of the peak, signed (negative
  means the prediction under-predicts the peak, the unconservative side);
* frequency error in %: ``100 (f - f_ref) / f_ref`` per elastic mode.

For a group of outputs (all rows of a response array), the maxima run over rows and time, so
one number covers the group; per-row values are reported alongside.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault
from recla.cms.recovery import CaseResponse
from recla.errors import InputError, within
from recla.results.row_stats import row_deviation
from recla.values import Value


def _ratio(num: NDArray[np.float64], den: NDArray[np.float64]) -> NDArray[np.float64]:
    """``num / den`` with 0/0 = 0 and x/0 = inf, without warnings."""
    num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
    out = np.where(num == 0, 0.0, np.inf)
    np.divide(num, den, out=out, where=den != 0)
    return out


def row_max_dev(y: NDArray[np.float64], y_ref: NDArray[np.float64]) -> NDArray[np.float64]:
    """``max_dev`` of each row of (n, n_t) arrays on its own, shape (n,)."""
    return _ratio(np.max(np.abs(y - y_ref), axis=1), np.max(np.abs(y_ref), axis=1))


def max_dev(y: NDArray[np.float64], y_ref: NDArray[np.float64]) -> float:
    """``max|y - y_ref| / max|y_ref|`` over every entry."""
    return float(_ratio(np.max(np.abs(y - y_ref)), np.max(np.abs(y_ref))))


def peak_err(y: NDArray[np.float64], y_ref: NDArray[np.float64]) -> float:
    """``(max|y| - max|y_ref|) / max|y_ref|`` over every entry."""
    peak, peak_ref = np.max(np.abs(y)), np.max(np.abs(y_ref))
    return float(_ratio(np.asarray(peak - peak_ref), np.asarray(peak_ref)))


def frequency_error_pct(
    frequency_hz: NDArray[np.float64], reference_hz: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``100 (f - f_ref) / f_ref`` mode by mode, over the modes both have; 0 where both are 0."""
    n = min(frequency_hz.size, reference_hz.size)
    f, f_ref = frequency_hz[:n], reference_hz[:n]
    return 100 * _ratio(f - f_ref, f_ref)


@dataclass(frozen=True, kw_only=True)
class Deviation(Value):
    """``max_dev`` and ``peak_err`` of one response group of one load case.

    Attributes
    ----------
    case : str
        Load case.
    group : str
        ``component/d``, ``outputs/a``, ``recovery/<name>``, ...
    max_dev, peak_err : float
        Over every row of the group.
    row_max_dev : tuple of float
        ``max_dev`` of each row on its own.
    at_row : int
        The row where the group's largest deviation ``max|y - y_ref|`` occurs.
    """

    case: str
    group: str
    max_dev: float
    peak_err: float
    row_max_dev: tuple[float, ...]
    at_row: int = 0


def response_groups(response: CaseResponse) -> dict[str, NDArray[np.float64]]:
    """Every response array of a load case, by group name (as in the file layout), less those
    a file did not store (``response.absent``)."""
    groups: dict[str, NDArray[np.float64]] = {}
    for part in ("component", "outputs"):
        for q in ("d", "v", "a"):
            if f"{part}/{q}" not in response.absent:
                groups[f"{part}/{q}"] = getattr(getattr(response, part), q)
    for name, y in response.recovered.items():
        groups[f"recovery/{name}"] = y
    return groups


def compare(
    result: Mapping[str, CaseResponse],
    reference: Mapping[str, CaseResponse],
    window: tuple[float, float] | None = None,
    elastic: bool = False,
    groups: Collection[str] | None = None,
) -> list[Deviation]:
    """Compare every response group of ``result`` with ``reference``.

    Parameters
    ----------
    result, reference : mapping of case name to CaseResponse
        Same cases, same sampling, same shapes.
    window : (t0, t1), optional
        Only samples with ``t0 <= t <= t1`` count.
    elastic : bool
        Compare the elastic parts: the rigid-body modes' share taken out of both
        (:meth:`~recla.cms.recovery.CaseResponse.elastic`). Under a net thrust a free vehicle's
        rigid-body motion grows without bound and swamps the peaks of displacements (and of
        accelerations, for a steady thrust); the elastic part is what loads come from.
    groups : collection of str, optional
        Compare only these groups (default: every group).

    Returns
    -------
    list of Deviation
        One per case and group present in both, in the result's order.
    """
    rows: list[Deviation] = []
    for case, response in result.items():
        if case not in reference:
            raise InputError(f"is missing: the result has load case {case!r}",
                             model="reference", dataset=f"/responses/{case}")
        ref = reference[case]
        if elastic:
            with within(model="result"):
                response = response.elastic()
            with within(model="reference"):
                ref = ref.elastic()
        if response.time.shape != ref.time.shape or not np.allclose(response.time, ref.time):
            raise InputError("is sampled at other times than the reference", model="result",
                             dataset=f"/responses/{case}")
        keep: slice | NDArray[np.bool_] = slice(None)
        if window is not None:
            keep = (ref.time >= window[0]) & (ref.time <= window[1])
            if not keep.any():
                raise fault("window", f"{window} holds no sample of case {case!r}")
        ref_groups = response_groups(ref)
        for group, y in response_groups(response).items():
            if group not in ref_groups or (groups is not None and group not in groups):
                continue
            y_ref = ref_groups[group]
            if y.shape != y_ref.shape:
                raise InputError(f"has shape {y.shape} but the reference has {y_ref.shape}",
                                 model="result", dataset=f"/responses/{case}/{group}")
            y, y_ref = y[:, keep], y_ref[:, keep]
            if y.size == 0:
                continue
            # The group's maxima are the largest of the rows'.
            deviation, peak, peak_ref = row_deviation(y, y_ref)
            top_ref = peak_ref.max()
            rows.append(
                Deviation(
                    case=case,
                    group=group,
                    max_dev=float(_ratio(deviation.max(), top_ref)),
                    peak_err=float(_ratio(np.asarray(peak.max() - top_ref), top_ref)),
                    row_max_dev=tuple(float(v) for v in _ratio(deviation, peak_ref)),
                    at_row=int(np.argmax(deviation)),
                )
            )
    if result and not rows:
        raise InputError("has no response group in common with the reference", model="result",
                         dataset="/responses")
    return rows
