"""Peak tables: the extremes of every recovered item, with their times, and envelopes.

A CLA's product is a table of peaks: for each load case, response group and row, the maximum
and its time, the minimum and its time. Over several cases the *envelope* keeps the largest
maximum and the smallest minimum of each row, with the case that set it. Groups are named as
:func:`recla.results.compare.response_groups` names them (``recovery/atm``, ``outputs/a``);
rows are numbered from 0 within their group.

Ties go to the first occurrence, in time and in case order (as pyyeti's ``rptext``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault, require_shape
from recla.cms.recovery import CaseResponse
from recla.results.compare import response_groups
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class Peaks(Value):
    """The extremes of each row of one response group in one load case.

    Attributes
    ----------
    case, group : str
        The load case and the response group.
    labels : tuple of str
        One per row (empty strings where the file has none).
    max, t_max, min, t_min : ndarray, shape (n_rows,)
        Each row's largest and smallest value and the time (s) of its first occurrence.
    """

    case: str
    group: str
    labels: tuple[str, ...]
    max: NDArray[np.float64]
    t_max: NDArray[np.float64]
    min: NDArray[np.float64]
    t_min: NDArray[np.float64]

    def __post_init__(self) -> None:
        n = len(self.labels)
        for name in ("max", "t_max", "min", "t_min"):
            require_shape(getattr(self, name), (n,), name)

    @property
    def n_rows(self) -> int:
        """The number of rows."""
        return len(self.labels)

    @property
    def absmax(self) -> NDArray[np.float64]:
        """``max(|max|, |min|)`` per row: the peak magnitude."""
        return np.maximum(np.abs(self.max), np.abs(self.min))


@dataclass(frozen=True, eq=False, kw_only=True)
class Envelope(Value):
    """The envelope of one response group over load cases.

    Attributes
    ----------
    group : str
    labels : tuple of str
    max, min : ndarray, shape (n_rows,)
        The largest maximum and the smallest minimum over the cases.
    case_max, case_min : tuple of str
        The case that set each.
    """

    group: str
    labels: tuple[str, ...]
    max: NDArray[np.float64]
    case_max: tuple[str, ...]
    min: NDArray[np.float64]
    case_min: tuple[str, ...]


def extremes(
    time: NDArray[np.float64], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Each row's ``(max, t_max, min, t_min)`` of a history ``y`` (n_rows, n_t) at ``time``."""
    require_shape(y, (None, np.size(time)), "y")
    if np.size(time) == 0:
        raise fault("time", "has no samples")
    i_max, i_min = np.argmax(y, axis=1), np.argmin(y, axis=1)
    rows = np.arange(y.shape[0])
    return y[rows, i_max], time[i_max], y[rows, i_min], time[i_min]


def case_peaks(
    responses: Mapping[str, CaseResponse],
    labels: Mapping[str, Sequence[str]] | None = None,
) -> list[Peaks]:
    """The peaks of every group of every case, in file order.

    Parameters
    ----------
    responses : mapping of case name to CaseResponse
    labels : mapping of group name to row labels, optional
        Where a group has labels (a recovery matrix's ``labels``, say).
    """
    labels = labels or {}
    out = []
    for case, response in responses.items():
        for group, y in response_groups(response).items():
            if y.shape[0] == 0:
                continue
            names = tuple(labels.get(group, ())) or ("",) * y.shape[0]
            top, t_top, bottom, t_bottom = extremes(response.time, y)
            out.append(Peaks(case=case, group=group, labels=names, max=top, t_max=t_top,
                             min=bottom, t_min=t_bottom))
    return out


def envelope(peaks: Sequence[Peaks]) -> list[Envelope]:
    """The envelope over cases of each group in ``peaks`` (groups in order of appearance).

    Raises InputError if one group has different row counts in different cases.
    """
    groups: dict[str, list[Peaks]] = {}
    for p in peaks:
        groups.setdefault(p.group, []).append(p)
    out = []
    for group, items in groups.items():
        n = items[0].n_rows
        if any(p.n_rows != n for p in items):
            raise fault("peaks", f"group {group} has different row counts in different cases")
        top = np.vstack([p.max for p in items])
        bottom = np.vstack([p.min for p in items])
        i_max, i_min = np.argmax(top, axis=0), np.argmin(bottom, axis=0)
        rows = np.arange(n)
        out.append(Envelope(
            group=group, labels=items[0].labels,
            max=top[i_max, rows], case_max=tuple(items[k].case for k in i_max),
            min=bottom[i_min, rows], case_min=tuple(items[k].case for k in i_min),
        ))
    return out
