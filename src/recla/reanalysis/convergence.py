"""What the modes a CLA dropped would add, estimated from the modes it kept.

Two spacecraft-side views of the response beyond the highest retained mode ``f_max``, used by
the trust indicator (:mod:`recla.reanalysis.trust`):

* :func:`octave_tail`: the retained modes of the top octave, ``(f_max / 2, f_max]``, moved up
  by one octave, two, ... and driven by their own modal forces. The dropped modes are assumed
  to be like the top retained ones (the same shapes at the component and the same forces),
  only stiffer. Under a slow load they respond quasi-statically and each octave adds a
  quarter of the one before; under a shock they respond dynamically and keep contributing, up
  to the Nyquist frequency of the load's sampling. The sum over octaves of their largest
  contribution to each response group, over the group's peak in the package's own (truncated
  CLA) response, is the estimate: a fraction of the response, like ``max_dev``.
* :func:`load_above`: the share of the load resultants' rate spectrum above ``f_max``
  (:func:`rate_spectrum`). The rigid-body modal forces are the resultants of the applied
  loads; what their rate holds above ``f_max`` drives modes the package does not have. It is
  not added as such: on the demonstrations it is as large for loads whose truncation error is
  small (booster ignition) as for those whose error is large (engine cutoff); the verdict
  reads it (:data:`recla.reanalysis.verdict.LOAD_ABOVE_POOR`). The trust indicator's
  extrapolation carries its truncation term on above ``f_max`` by the same spectrum
  (:func:`recla.reanalysis.extrapolation.extrapolation`, with :func:`band`).

The convergence seen over the modes kept is measured against :func:`coarser_truncation`, the
package cut back to about half its elastic modes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import ClaPackage
from recla.dynamics.integrate import Response, solve_modal
from recla.dynamics.modal import splits_cluster
from recla.reanalysis.verdict import MIN_ELASTIC

MAX_OCTAVES = 12
"""At most this many octaves above ``f_max`` are summed."""

Key = tuple[str, str]

Spectra = dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]
"""Per load case ``(hz, amplitude)``: a load spectrum (:func:`rate_spectrum`,
:func:`load_spectrum`)."""


Terms = list[tuple[NDArray[np.float64], str]]


def _group_rows(package: ClaPackage) -> dict[str, Terms]:
    """Each response group's terms ``[(rows in the package's modes, quantity), ...]``: one
    term, or two for a recovery on accelerations and displacements (``on="ad"``)."""
    rows: dict[str, Terms] = {}
    for q in ("d", "v", "a"):
        rows[f"component/{q}"] = [(package.phi_component, q)]
        rows[f"outputs/{q}"] = [(package.phi_outputs, q)]
    for name, rec in package.component.recovery.items():
        rows[f"recovery/{name}"] = [(R @ package.phi_component, q) for q, R in rec.terms.items()]
    return rows


def _apply(terms: Terms, response: Response, columns: NDArray[np.bool_] | None = None
           ) -> NDArray[np.float64]:
    """The group's response history: the sum of its terms on ``response``."""
    first, *rest = [(R if columns is None else R[:, columns]) @ getattr(response, q)
                    for R, q in terms]
    for term in rest:
        first = first + term
    return first


def octave_tail(package: ClaPackage) -> dict[Key, float]:
    """The top octave's modes moved up octave by octave: their summed contribution per case
    and group, a fraction of the group's peak in the package's own response (module notes).

    Returns
    -------
    dict of (case, group) to float
        Empty for a package without elastic modes.

    Notes
    -----
    The peaks are those of the truncated CLA the package describes, so the estimate is the
    share of the original response the dropped modes would add. Normalised by a changed
    response instead, a change that moves the system off a resonance (the paper's beam:
    3.4 times lower tip acceleration) would inflate it by the same factor.
    """
    f = package.frequency_hz
    out: dict[Key, float] = {}
    elastic = f > 0
    if not elastic.any():
        return out
    f_max = float(f.max())
    top = elastic & (f > f_max / 2)
    rows = _group_rows(package)
    for case, load in package.loads.items():
        own = solve_modal(package.omega, package.zeta, load.modal_force, load.dt,
                          initial=load.initial, rigid=package.omega == 0)
        peaks = {group: float(np.abs(_apply(terms, own)).max(initial=0.0))
                 for group, terms in rows.items()}
        nyquist = 0.5 / load.dt
        sums = dict.fromkeys(rows, 0.0)
        for k in range(1, MAX_OCTAVES + 1):
            if f_max * 2.0 ** (k - 1) >= nyquist:
                break
            Q: Response = solve_modal(
                package.omega[top] * 2.0**k, package.zeta[top], load.modal_force[top], load.dt,
                initial=load.initial,
            )
            for group, terms in rows.items():
                peak = peaks[group]
                if peak == 0.0:
                    continue
                part = _apply(terms, Q, top)
                sums[group] += float(np.abs(part).max(initial=0.0)) / peak
        out.update({(case, group): value for group, value in sums.items()})
    return out


def band_contribution(package: ClaPackage, n_coarse: int) -> dict[Key, float]:
    """What the modes above a coarser truncation add to each response group in the package's
    own response: the largest over time, in the group's own units.

    Parameters
    ----------
    package : ClaPackage
    n_coarse : int
        The coarser truncation: modes ``n_coarse:`` (the band ``(f_c, f_max]``) are summed.

    Returns
    -------
    dict of (case, group) to float
        Empty when ``n_coarse`` keeps every mode (or is 0).

    Notes
    -----
    The modal equations are uncoupled, so the band's modes solved alone give their share of
    the package's own response exactly. The trust indicator sets this beside how far its
    companion moved over the same band (:func:`recla.reanalysis.trust.tail_scale`).
    """
    band_modes = np.arange(package.omega.size) >= n_coarse
    if not n_coarse or not band_modes.any():
        return {}
    rows = _group_rows(package)
    out: dict[Key, float] = {}
    for case, load in package.loads.items():
        Q = solve_modal(package.omega[band_modes], package.zeta[band_modes],
                        load.modal_force[band_modes], load.dt, initial=load.initial)
        out.update({(case, group): float(np.abs(_apply(terms, Q, band_modes)).max(initial=0.0))
                    for group, terms in rows.items()})
    return out


COARSER_FRACTION = 0.5
"""The coarser truncation keeps this fraction of the package's elastic modes."""


def coarser_truncation(package: ClaPackage) -> int:
    """The coarser truncation of the estimate: every rigid mode and about half the elastic
    ones (:data:`COARSER_FRACTION`), whole clusters only, fewer than ``n_j``. 0 (none) when
    the package keeps fewer than :data:`~recla.reanalysis.verdict.MIN_ELASTIC` elastic modes."""
    omega = package.omega
    n_rigid = int(np.count_nonzero(omega == 0.0))
    if omega.size - n_rigid < MIN_ELASTIC:
        return 0
    start = min(omega.size - 1, n_rigid + int(COARSER_FRACTION * (omega.size - n_rigid)))
    for n in range(start, max(n_rigid, 1) - 1, -1):
        if not splits_cluster(omega, n):
            return n
    return 0


def load_spectrum(package: ClaPackage) -> Spectra:
    """Per load case ``(hz, amplitude)``: the amplitude spectrum of the load resultants (the
    rigid-body modal forces), summed over the rigid-body modes. Empty without rigid-body
    modes or elastic modes.

    Notes
    -----
    For a load that ends away from its start this spectrum is mostly the record's end jump
    (:func:`rate_spectrum`, Notes), a margin of the record rather than the load's content.
    The library reads the rate's (:func:`load_above`, and since 2026-12-25 the trust
    indicator's extrapolation, :func:`recla.reanalysis.extrapolation.extrapolation`); this
    one stays for comparison (docs/accuracy.md, "The load spectrum of the rate").
    """
    rigid = package.frequency_hz == 0
    if not rigid.any() or rigid.all():
        return {}
    return {
        case: (np.fft.rfftfreq(load.modal_force.shape[1], load.dt).astype(np.float64),
               np.abs(np.fft.rfft(load.modal_force[rigid], axis=1)).sum(axis=0))
        for case, load in package.loads.items()
    }


def rate_spectrum(package: ClaPackage) -> Spectra:
    """Per load case ``(hz, amplitude)``: the amplitude spectrum of the load resultants' rate
    (the time derivative of the rigid-body modal forces), summed over the rigid-body modes.
    Empty without rigid-body modes or elastic modes.

    Notes
    -----
    A mode ``q'' + omega^2 q = f(t)`` that a transient load leaves ringing (the Duhamel
    integral ``q = int f(tau) sin(omega (t - tau)) / omega dtau`` once the load has settled)
    rings in acceleration with the amplitude ``omega |F(omega)| = |R(omega)|``, ``F`` and ``R``
    the Fourier transforms of the load and of its rate: the rate's spectrum says how hard each
    frequency is driven, at any frequency. The rate is that of the straight lines between the
    samples (the first-order hold the CLA integrates), ``np.diff(f) / dt``, so its spectrum
    holds the loads' kinks.

    The discrete Fourier transform treats a record as periodic. A load that ends away from
    its start (a thrust held, a liftoff force left on) then jumps at the record's end, a jump
    the structure never sees, and the amplitude spectrum of the load itself
    (:func:`load_spectrum`) carries it as ``1/f`` content at every frequency. The rate of a
    load that starts at rest and ends steady starts and ends near zero, and carries none of
    it. On the TOES liftoff forces of the real model that jump was nearly all of the load's
    spectrum above 14.3 Hz: 25 % of the amplitude spectrum lay above it, 0.2-0.6 % without
    the jump, 2-7 % of the rate spectrum (docs/accuracy.md, "The load spectrum of the rate").
    """
    rigid = package.frequency_hz == 0
    if not rigid.any() or rigid.all():
        return {}
    out = {}
    for case, load in package.loads.items():
        rate = np.diff(load.modal_force[rigid], axis=1) / load.dt
        out[case] = (np.fft.rfftfreq(rate.shape[1], load.dt).astype(np.float64),
                     np.abs(np.fft.rfft(rate, axis=1)).sum(axis=0))
    return out


LoadSpectrum = Literal["rate", "amplitude"]
"""A load spectrum by name: the resultants' rate (:func:`rate_spectrum`, the library's) or
their own amplitude (:func:`load_spectrum`)."""

LOAD_SPECTRA: dict[LoadSpectrum, Callable[[ClaPackage], Spectra]] = {
    "rate": rate_spectrum, "amplitude": load_spectrum}
"""Each :data:`LoadSpectrum`'s function."""


def band(spectrum: tuple[NDArray[np.float64], NDArray[np.float64]], lo: float,
         hi: float = np.inf) -> float:
    """The share of a load spectrum (:func:`load_spectrum`, :func:`rate_spectrum`) in
    ``(lo, hi]`` Hz (0 if it is zero)."""
    hz, amplitude = spectrum
    total = float(amplitude.sum())
    return float(amplitude[(hz > lo) & (hz <= hi)].sum()) / total if total > 0 else 0.0


def load_above(package: ClaPackage) -> float:
    """The largest share, over load cases, of the load resultants' rate spectrum
    (:func:`rate_spectrum`) above the highest retained mode (0 without rigid-body modes or
    elastic modes)."""
    f_max = float(package.frequency_hz.max(initial=0.0))
    return max((band(s, f_max) for s in rate_spectrum(package).values()), default=0.0)
