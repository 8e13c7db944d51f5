"""The trust indicator's extrapolation: its truncation term carried on above the highest
retained mode, in proportion to the load that lies there.

The indicator (:mod:`recla.reanalysis.trust`) measures how far its companion moves when the
package is cut back to :func:`~recla.reanalysis.convergence.coarser_truncation`, the
truncation term ``T``. :func:`extrapolation` gives, per load case and response group, the
factor ``rho`` that carries ``T`` on above ``f_max``; the indicator adds ``rho T``. It is a
pure function of the package, like :func:`recla.reanalysis.convergence.octave_tail`.

Notes
-----
The truncation term ``T = |y(n_j) - y(n_j')|`` is what the modes of the band
``(f_c, f_max]`` (``f_c`` the highest mode of the coarser cut) added to the answer. Those
modes were driven by the load's content in that band, a share ``s_1`` of the spectrum
:math:`R(f)` of the load resultants' rate (:func:`recla.reanalysis.convergence.rate_spectrum`,
the spectrum the verdict's check reads). A mode that a transient leaves ringing rings in
acceleration with ``|R|`` at its own frequency, whatever that frequency is, so if the modes
above ``f_max`` were as coupled to the outputs as those of the band, a share ``s`` above
``f_max`` would add ``T s / s_1``. Per load case:

* ``rho = s_above / s_1`` (all of the load above ``f_max``) where ``s_above`` exceeds
  :data:`~recla.reanalysis.verdict.LOAD_ABOVE_POOR`, the verdict's own threshold on the same
  share: the package's modes then do not span the excitation, and the octave tail, built
  from the top octave's modes, does not see what they miss (the SC-LV engine cutoff at
  5 + 8 modes: tail 0.004, true errors 0.63-0.81, ``T`` 0.16-0.29). A recovery of the
  component (on ``d``, ``v`` or ``a``) weights both bands by its base-drive transmissibility
  (:func:`recla.cms.transmissibility.base_drive_transmissibility`): the component's own CB
  model says how its interior outputs see interface motion at each frequency, and a
  spacecraft that isolates itself from high frequencies passes less of the load above
  ``f_max`` than of the band. The other groups (the CB coordinates, the main structure's
  outputs) keep the flat ratio.
* ``rho = 1`` otherwise, for a recovery on the boundary accelerations and displacements
  (``on="ad"``, the interface forces): the next band of the same frequency ratio,
  ``(f_max, f_max^2 / f_c]``, moves them as the last one did. They read the boundary motion
  through the component's boundary mass and stiffness, unfiltered by its own modes, and the
  dropped modes' static share reaches them whatever the load's content up there: on the
  real model's packages without residual forces their true error at 6 + 19 modes is
  1.2 ``T``, while the rate holds 0.2-0.3 % of its spectrum in the next band (``rho`` 0.03-0.1
  on that share, and 28 boundary-force estimates at 0.88-0.95 of their true error).
* ``rho = 0`` otherwise. Interior outputs are filtered by the component's modes above their
  own frequencies, and the octave tail covers them: a next-band term on every group added
  23 estimates beyond 3 times the true error on the SC-LV model and removed no optimistic
  one.

Until 2026-12-25 the shares were read on the amplitude spectrum of the load resultants
themselves (:func:`recla.reanalysis.convergence.load_spectrum`), and the interface forces took
the next band's share, ``s_next / s_1``. On a load that ends away from its start that
spectrum is mostly the periodic record's end jump, which the structure never sees, and which
falls as ``1/f``: the next band held about as much of it as the band (``s_next / s_1`` of
0.9-1.1 on the real model), and the SC-LV shares above 9.8 and 24.8 Hz were 36 % and 28 % of
it against 6.6 % and 2.6 % without the jump. Both factors rested on the jump and grew with the
sampling rate of the same load: a smooth rise held to the record's end, sampled at 0.1 ms
instead of 1 ms, had the truncation term carried on 4.1 times (10.5 on the beam's tip
accelerations), where its rate carries nothing on (tests/reanalysis/test_trust.py). The case
set's counts on either: docs/accuracy.md, "The load spectrum of the rate".
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import ClaPackage
from recla.cms.component import CraigBampton
from recla.cms.transmissibility import base_drive_transmissibility
from recla.reanalysis.convergence import Spectra, band, coarser_truncation, rate_spectrum
from recla.reanalysis.verdict import LOAD_ABOVE_POOR


def extrapolation(
    package: ClaPackage, spectrum: Callable[[ClaPackage], Spectra] = rate_spectrum,
    weighted: bool = True,
) -> dict[tuple[str, str], float]:
    """Per load case and response group, the factor ``rho`` that carries the truncation term
    on above the highest retained mode (module notes).

    Parameters
    ----------
    package : ClaPackage
        The package, with its loads.
    spectrum : callable
        The load spectrum the shares are read on: the rate's (the indicator's), or
        :func:`recla.reanalysis.convergence.load_spectrum` to compare with the amplitude
        spectrum it read until 2026-12-25 (module notes).
    weighted : bool
        Weight a component recovery's bands by its base-drive transmissibility (module
        notes); False gives every group the flat ratio, to compare.

    Returns
    -------
    dict of (case, group) to float
        Only the nonzero factors; empty without a coarser truncation or rigid-body modes.
    """
    n_coarse = coarser_truncation(package)
    spectra = spectrum(package)
    if not n_coarse or not spectra:
        return {}
    f = package.frequency_hz
    f_max, f_c = float(f.max()), float(f[n_coarse - 1])
    ad = [f"recovery/{name}" for name, rec in package.component.recovery.items()
          if rec.on == "ad"]
    groups = [*(f"{p}/{q}" for p in ("component", "outputs") for q in "dva"),
              *(f"recovery/{name}" for name in package.component.recovery)]
    out: dict[tuple[str, str], float] = {}
    weights: dict[tuple[int, float], dict[str, NDArray[np.float64]]] = {}
    for case, shares in spectra.items():
        seen = band(shares, f_c, f_max)
        if seen > 0.0 and band(shares, f_max) > LOAD_ABOVE_POOR:
            rho = {group: band(shares, f_max) / seen for group in groups}
            hz = shares[0]
            key = (hz.size, float(hz[-1]))
            if key not in weights:
                weights[key] = _transmissibilities(package.component, hz) if weighted else {}
            for name, weight in weights[key].items():
                rho[f"recovery/{name}"] = _weighted_ratio(shares, weight, f_c, f_max)
        else:
            rho = dict.fromkeys(ad, 1.0)
        out.update({(case, group): value for group, value in rho.items() if value > 0.0})
    return out


def _transmissibilities(component: CraigBampton, hz: NDArray[np.float64]
                        ) -> dict[str, NDArray[np.float64]]:
    """Each recovery's :func:`recla.cms.transmissibility.base_drive_transmissibility` at
    ``hz`` (0 at 0 Hz), for those that have one."""
    out = {}
    positive = hz > 0
    for name, recovery in component.recovery.items():
        weight = base_drive_transmissibility(component, recovery, hz[positive])
        if weight is not None:
            out[name] = np.zeros(hz.size)
            out[name][positive] = weight
    return out


def _weighted_ratio(spectrum: tuple[NDArray[np.float64], NDArray[np.float64]],
                    weight: NDArray[np.float64], f_c: float, f_max: float) -> float:
    """The load spectrum weighted by an output's transmissibility: its share above ``f_max``
    over its share in ``(f_c, f_max]`` (0 if that is 0)."""
    weighted = (spectrum[0], spectrum[1] * weight)
    seen = band(weighted, f_c, f_max)
    return band(weighted, f_max) / seen if seen > 0.0 else 0.0
