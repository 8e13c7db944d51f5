"""What the modes a CLA dropped would add, estimated from the modes it kept.

Two spacecraft-side views of the response beyond the highest retained mode ``f_max``, used by
the trust indicator (:mod:`recla.reanalysis.trust`):

* :func:`octave_tail`: the retained modes of the top octave, ``(f_max / 2, f_max]``, moved up
  by one octave, two, ... and driven by their own modal forces. The dropped modes are assumed
  to be like the top retained ones (the same shapes at the component and the same forces),
  only stiffer. Under a slow load they respond quasi-statically and each octave adds a
  quarter of the one before; under a shock they respond dynamically and keep contributing, up
  to the Nyquist frequency of the load's sampling, in proportion to the forces' content in
  their octave (:func:`octave_weights`). The sum over octaves of their largest
  contribution to each response group, over the group's peak in the package's own (truncated
  CLA) response, is the estimate: a fraction of the response, like ``max_dev``.
* :func:`load_above`: the share of the load resultants' amplitude spectrum above ``f_max``.
  The rigid-body modal forces are the resultants of the applied loads; what they hold above
  ``f_max`` drives modes the package does not have. It is not added as such: on the
  demonstrations it is as large for loads whose truncation error is small (booster ignition)
  as for those whose error is large (engine cutoff). The trust indicator uses it to carry
  its truncation term on above ``f_max`` (:func:`recla.reanalysis.trust.extrapolation`, with
  :func:`load_spectrum` and :func:`band`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import ClaPackage
from recla.dynamics.integrate import Response, solve_modal
from recla.dynamics.response import Initial

MAX_OCTAVES = 12
"""At most this many octaves above ``f_max`` are summed."""

Key = tuple[str, str]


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
    return sum((R if columns is None else R[:, columns]) @ getattr(response, q)
               for R, q in terms)


def applied_spectrum(force: NDArray[np.float64], dt: float, initial: Initial
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(hz, amplitude)``: the amplitude spectrum of the forces ``force`` (rows, summed) as
    applied from the initial state, their start step included and the record's wrap-around
    step excluded.

    Notes
    -----
    The discrete Fourier transform of a record ``x_0 ... x_{N-1}`` treats it as periodic: it
    sees a step from ``x_{N-1}`` back to ``x_0`` that is not in the load, and none at
    ``t = 0``, where a load applied from rest steps from zero to ``x_0``. The increments
    ``d_n = x_n - x_{n-1}``, with ``x_{-1}`` the initial state (0 from rest; ``x_0`` from
    static equilibrium, whose modes start on the load), have the transform
    ``D_k = (1 - e^{-i theta_k}) X_k + e^{-i theta_k} (x_{N-1} - x_{-1})``,
    ``theta_k = 2 pi k / N``: the record's transform with its wrap-around step replaced by the
    start step. ``|D_k| / (2 |sin(pi f_k dt)|)`` is then the amplitude spectrum of the load
    as the system feels it. A step from rest gives ``|D_k|`` flat, an amplitude falling as
    ``1 / f``: the same content in every octave. The zero-frequency bin is left out (no mode
    responds dynamically to it).
    """
    n_t = force.shape[1]
    start = np.zeros((force.shape[0], 1)) if initial == "rest" else force[:, :1]
    increments = np.diff(np.concatenate([start, force], axis=1), axis=1)
    hz = np.fft.rfftfreq(n_t, dt).astype(np.float64)
    gain = 2.0 * np.abs(np.sin(np.pi * hz * dt))
    amplitude = np.zeros(hz.size)
    amplitude[1:] = np.abs(np.fft.rfft(increments, axis=1)).sum(axis=0)[1:] / gain[1:]
    return hz, amplitude


def octave_weights(package: ClaPackage, case: str, octaves: int) -> NDArray[np.float64]:
    """Octave ``k = 1 ... octaves`` above the top retained one: the content of the top
    modes' modal forces there over their content in the top octave ``(f_max / 2, f_max]``
    (:func:`applied_spectrum`; 1 where the top octave holds none).

    Notes
    -----
    A mode responds dynamically to the part of its force near its own frequency. The top
    octave's modes, moved up ``k`` octaves, keep their forces; what drove them dynamically
    in the top octave is the forces' content there, and what drives them in octave ``k``,
    ``(2^(k-1) f_max, 2^k f_max]``, is the content there. Their dynamic response is scaled
    by the ratio of the two. Under a step the content is the same in every octave and the
    weight is 1; under a drive tone in the top octave the octaves above carry less.
    """
    f = package.frequency_hz
    f_max = float(f.max())
    top = (f > f_max / 2) & (f > 0)
    load = package.loads[case]
    spectrum = applied_spectrum(load.modal_force[top], load.dt, load.initial)
    seen = band(spectrum, f_max / 2, f_max)
    if seen == 0.0:
        return np.ones(octaves)
    return np.array([band(spectrum, f_max * 2.0 ** (k - 1), f_max * 2.0**k) / seen
                     for k in range(1, octaves + 1)])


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

    Each moved-up mode's response ``Q`` is its quasi-static part ``f / omega^2`` (and its
    derivatives), which follows the whole load whatever its spectrum, plus the dynamic
    remainder, scaled by :func:`octave_weights`. With every weight 1 the sum is ``Q`` itself.
    On the paper's beam at 5 + 4 modes the 20 Hz drive lies in the top octave and only the
    start step above it (weights 0.3); the tail on the tip acceleration falls from 0.39 to
    0.13 of the peak, against true errors of 0.06-0.33.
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
        octaves = [k for k in range(1, MAX_OCTAVES + 1) if f_max * 2.0 ** (k - 1) < nyquist]
        weights = octave_weights(package, case, len(octaves))
        for k, weight in zip(octaves, weights, strict=True):
            omega = package.omega[top] * 2.0**k
            Q: Response = solve_modal(omega, package.zeta[top], load.modal_force[top], load.dt,
                                      initial=load.initial)
            static = _quasi_static(load.modal_force[top], omega, load.dt)
            dynamic = Response(d=Q.d - static.d, v=Q.v - static.v, a=Q.a - static.a)
            for group, terms in rows.items():
                peak = peaks[group]
                if peak == 0.0:
                    continue
                part = _apply(terms, static, top) + weight * _apply(terms, dynamic, top)
                sums[group] += float(np.abs(part).max(initial=0.0)) / peak
        out.update({(case, group): value for group, value in sums.items()})
    return out


def _quasi_static(force: NDArray[np.float64], omega: NDArray[np.float64], dt: float
                  ) -> Response:
    """The quasi-static response ``f / omega^2`` of modes ``omega`` under ``force``, and its time
    derivatives (central differences)."""
    d = force / omega[:, None] ** 2
    v = np.gradient(d, dt, axis=1)
    return Response(d=d, v=v, a=np.gradient(v, dt, axis=1))


def load_spectrum(package: ClaPackage) -> dict[str, tuple[NDArray[np.float64],
                                                            NDArray[np.float64]]]:
    """Per load case ``(hz, amplitude)``: the amplitude spectrum of the load resultants (the
    rigid-body modal forces), summed over the rigid-body modes. Empty without rigid-body
    modes or elastic modes."""
    rigid = package.frequency_hz == 0
    if not rigid.any() or rigid.all():
        return {}
    return {
        case: (np.fft.rfftfreq(load.modal_force.shape[1], load.dt).astype(np.float64),
               np.abs(np.fft.rfft(load.modal_force[rigid], axis=1)).sum(axis=0))
        for case, load in package.loads.items()
    }


def band(spectrum: tuple[NDArray[np.float64], NDArray[np.float64]], lo: float,
         hi: float = np.inf) -> float:
    """The share of a load spectrum (:func:`load_spectrum`) in ``(lo, hi]`` Hz (0 if it is
    zero)."""
    hz, amplitude = spectrum
    total = float(amplitude.sum())
    return float(amplitude[(hz > lo) & (hz <= hi)].sum()) / total if total > 0 else 0.0


def load_above(package: ClaPackage) -> float:
    """The largest share, over load cases, of the load resultants' amplitude spectrum above
    the highest retained mode (0 without rigid-body modes or elastic modes)."""
    f_max = float(package.frequency_hz.max(initial=0.0))
    return max((band(s, f_max) for s in load_spectrum(package).values()), default=0.0)
