"""Shock response spectra of acceleration histories, through pyyeti.

The shock response spectrum (SRS) of a base acceleration ``u''(t)`` at natural frequency
``f_n`` and quality factor ``Q`` (damping ratio ``zeta = 1 / (2 Q)``) is the peak absolute
acceleration of a single-DOF oscillator on that base::

    x'' + 2 zeta w_n (x' - u') + w_n^2 (x - u) = 0,    SRS(f_n) = max_t |x''(t)|

recla computes it with :func:`pyyeti.srs.srs` (ISO 18431-4 ramp-invariant filters, Smallwood),
with ``stype="absacce"``, ``peak="abs"``, ``ic="steady"`` (the oscillator starts in static
equilibrium with the first sample; for records that start at rest, as recla's do, that is the
same as starting at rest) and ``parallel="no"`` (deterministic, no worker processes; pyyeti's
pool is no faster on two cores). pyyeti is imported only here, inside the functions, and its
global change of numpy's print options is undone.

**Default frequency grid** (:func:`default_frequencies`): log-spaced, 24 points per octave,
from ``max(2 Hz, 2 / T)`` (two cycles in a record of length ``T``) to ``min(sr / 5, 200 Hz)``,
both ends included: 161 points from 2 to 200 Hz. The band covers a CLA's (up to 50-100 Hz)
with margin; above ``sr / 12`` pyyeti upsamples the record (``ppc=12``) for its peaks.
**Default Q:** 10, 25 and 50.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault, require_shape
from recla.cla.coupling import check_time
from recla.cms.recovery import CaseResponse
from recla.errors import InputError
from recla.results.compare import response_groups
from recla.results.labels import ResponseLabels
from recla.values import Value

DEFAULT_Q: tuple[float, ...] = (10.0, 25.0, 50.0)
"""Quality factors of the spectra, by default."""
FMIN_HZ = 2.0
"""Lowest frequency of the default grid (Hz), unless the record holds fewer than 2 cycles."""
FMAX_HZ = 200.0
"""Highest frequency of the default grid (Hz), unless ``sr / 5`` is lower."""
POINTS_PER_OCTAVE = 24
"""Density of the default grid."""


def default_frequencies(
    sample_rate: float,
    duration: float,
    fmin: float | None = None,
    fmax: float | None = None,
    per_octave: int = POINTS_PER_OCTAVE,
) -> NDArray[np.float64]:
    """The SRS frequencies (Hz): ``fmin 2^(k / per_octave)`` up to ``fmax``, and ``fmax``.

    Parameters
    ----------
    sample_rate : float
        Samples per second of the records.
    duration : float
        Their length (s).
    fmin, fmax : float, optional
        The band; by default ``max(2 Hz, 2 / duration)`` and ``min(sample_rate / 5, 200 Hz)``.
    per_octave : int
    """
    lo = max(FMIN_HZ, 2.0 / duration) if fmin is None else float(fmin)
    hi = min(sample_rate / 5.0, FMAX_HZ) if fmax is None else float(fmax)
    if not 0 < lo < hi:
        if fmin is None and fmax is None:
            raise fault("srs_band", f"the default band [{lo:.4g}, {hi:.4g}] Hz of a "
                                    f"{duration:.4g} s record sampled at {sample_rate:.4g} Hz "
                                    "is empty: the record is too short")
        raise fault("srs_band", f"is [{lo:.4g}, {hi:.4g}] Hz: expected 0 < fmin < fmax")
    if hi > sample_rate / 2:
        raise fault("srs_band", f"reaches {hi:.4g} Hz, above the Nyquist frequency "
                                f"{sample_rate / 2:.4g} Hz of the records")
    n = int(np.floor(per_octave * np.log2(hi / lo) + 1e-9))
    f = lo * 2.0 ** (np.arange(n + 1) / per_octave)
    return f if f[-1] >= hi * (1 - 1e-9) else np.append(f, hi)


def _pyyeti_srs() -> Callable[..., Any]:
    """:func:`pyyeti.srs.srs`, imported with numpy's print options kept as they were."""
    options = np.get_printoptions()
    try:
        from pyyeti import srs
    except ImportError:
        raise InputError("needs pyyeti, which is not installed (pip install 'recla[report]')",
                         parameter="srs") from None
    finally:
        np.set_printoptions(**options)
    return srs.srs


def check_quality_factors(Q: Iterable[float]) -> list[float]:
    """The quality factors as floats; raise (parameter ``srs_q``) unless each is a finite
    number above 0.5 (damping below critical)."""
    Qs = [float(q) for q in Q]
    if not all(math.isfinite(q) and q > 0.5 for q in Qs):
        shown = ", ".join(f"{q:g}" for q in Qs)
        raise fault("srs_q", f"is [{shown}]: each Q must be a finite number above 0.5 "
                             "(damping below critical)")
    return Qs


def shock_response_spectra(
    time: NDArray[np.float64],
    y: NDArray[np.float64],
    frequency_hz: NDArray[np.float64],
    Q: Iterable[float] = DEFAULT_Q,
) -> NDArray[np.float64]:
    """Absolute-acceleration SRS of each row of ``y``.

    Parameters
    ----------
    time : ndarray, shape (n_t,)
        Uniform sample times (s).
    y : ndarray, shape (n_rows, n_t)
        Base accelerations (any unit; the spectra are in the same one).
    frequency_hz : ndarray, shape (n_f,)
        Natural frequencies of the oscillators.
    Q : iterable of float
        Quality factors (> 0.5).

    Returns
    -------
    ndarray, shape (n_Q, n_rows, n_f)
    """
    check_time(time, "time")
    require_shape(y, (None, np.size(time)), "y")
    Qs = check_quality_factors(Q)
    freq = np.asarray(frequency_hz, dtype=float)
    out = np.zeros((len(Qs), y.shape[0], freq.size))
    if y.shape[0] == 0:
        return out
    srs = _pyyeti_srs()
    sr = 1.0 / float(time[1] - time[0])
    for k, q in enumerate(Qs):
        sh = srs(np.asarray(y, dtype=float).T, sr, freq, q, ic="steady", stype="absacce",
                 peak="abs", parallel="no")
        out[k] = np.asarray(sh, dtype=float).reshape(freq.size, y.shape[0]).T
    return out


@dataclass(frozen=True, eq=False, kw_only=True)
class Spectra(Value):
    """The SRS of every row of one acceleration group of one case.

    Attributes
    ----------
    case, group : str
    labels : tuple of str
    Q : tuple of float
    frequency_hz : ndarray, shape (n_f,)
    srs : ndarray, shape (n_Q, n_rows, n_f)
        In the unit of the accelerations.
    """

    case: str
    group: str
    labels: tuple[str, ...]
    Q: tuple[float, ...]
    frequency_hz: NDArray[np.float64]
    srs: NDArray[np.float64]

    def __post_init__(self) -> None:
        shape = (len(self.Q), len(self.labels), np.size(self.frequency_hz))
        require_shape(self.srs, shape, "srs")


def case_spectra(
    responses: Mapping[str, CaseResponse],
    labels: ResponseLabels,
    frequency_hz: NDArray[np.float64] | None = None,
    Q: Sequence[float] = DEFAULT_Q,
    groups: Iterable[str] | None = None,
    each: Callable[[str], None] | None = None,
) -> list[Spectra]:
    """The spectra of every acceleration group (:meth:`ResponseLabels.is_acceleration`).

    Parameters
    ----------
    responses : mapping of case to CaseResponse
    labels : ResponseLabels
        Which groups are accelerations, and their row labels.
    frequency_hz : ndarray, optional
        The grid; :func:`default_frequencies` of each case's sampling by default.
    Q : sequence of float
    groups : iterable of str, optional
        Only these groups (of the acceleration groups).
    each : callable, optional
        Called with ``"case/group"`` after each group (progress).
    """
    wanted = None if groups is None else set(groups)
    out = []
    for case, response in responses.items():
        time = response.time
        for group, y in response_groups(response).items():
            if not labels.is_acceleration(group) or y.shape[0] == 0:
                continue
            if wanted is not None and group not in wanted:
                continue
            freq = (default_frequencies(1.0 / float(time[1] - time[0]), float(time[-1] - time[0]))
                    if frequency_hz is None else np.asarray(frequency_hz, dtype=float))
            out.append(Spectra(case=case, group=group, labels=labels.of(group, y.shape[0]),
                               Q=tuple(float(q) for q in Q), frequency_hz=freq,
                               srs=shock_response_spectra(time, y, freq, Q)))
            if each is not None:
                each(f"{case}/{group}")
    return out
