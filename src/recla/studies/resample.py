"""Load cases sampled finer: what a piecewise-linear load's kinks do to the modes above them.

A load case is piecewise linear between its samples (docs/formats.md), and every response is
the exact solution for that force. Where the samples stand for a smooth force (a measured or
computed forcing function sampled at ``h``), the straight lines between them are a modelling
choice with a side effect: the slope jumps at every sample, and a jump excites every mode,
however stiff, in a way that a smooth force would not. The accuracy study uses this module to
tell that effect from a reanalysis' own error (docs/accuracy.md, "The loads' kinks"):
:func:`resampled` gives a load case ``factor`` times finer through the same samples, either
on the same straight lines (``"linear"``: the same force, so the same exact response at the
original samples) or on a cubic spline through them (``"cubic"``: a force with a continuous
slope and curvature, which converges to the smooth force's answer as ``factor`` grows).

Notes
-----
With a first-order hold the force's slope jumps by
``Delta_k = (f_{k+1} - 2 f_k + f_{k-1}) / h`` at ``t_k``, about ``f'' h`` for a smooth force
sampled. A mode of circular frequency ``omega`` and unit modal mass answers a slope jump
``Delta`` with the free vibration ``Delta sin(omega (t - t_k)) / omega^3`` on top of its
quasi-static ``f / omega^2``: an acceleration of amplitude ``Delta / omega``, against the
``f'' / omega^2`` of the smooth force's quasi-static answer. The ratio of the two is about
``omega h``, so the modes far above the samples' Nyquist frequency ``1 / (2 h)`` ring at the
kinks more than they respond to the load (how much depends on where the samples fall in the
mode's cycle: not at all where a step is a whole number of its periods). A full re-run with
every mode to kilohertz has that ringing in its accelerations, and a reduced model has its
own, at its own Ritz frequencies: the two differ however good the reduced model is.

Sampled ``r`` times finer on the same straight lines, the force and so the response are the
same. On a cubic spline the slope still jumps at every fine sample, by about ``f'' h / r``,
and the jumps' ringing sums to the smooth force's answer as the fine step shrinks: in the
tests' oscillator at ``omega h = 39``, the ringing is 26 times the smooth answer's
acceleration at ``r = 1``, 1.8 times it at ``r = 10``, 0.34 at 20 and 0.08 at 40, about as
``(h / r)^2`` once a fine step is shorter than the mode's period.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy.interpolate import CubicSpline, make_interp_spline

from recla.checks import fault
from recla.cla.coupling import LoadCase, MainStructure

Interpolation = Literal["linear", "cubic"]
"""How a load is carried between its samples: the straight lines a load case already means
(``"linear"``), or a cubic spline through the samples (``"cubic"``,
``scipy.interpolate.CubicSpline`` with its not-a-knot ends)."""

INTERPOLATIONS: tuple[Interpolation, ...] = ("linear", "cubic")


def resampled(case: LoadCase, factor: int, kind: Interpolation = "cubic") -> LoadCase:
    """``case`` sampled ``factor`` times finer, through the same samples.

    Parameters
    ----------
    case : LoadCase
        Forces ``(n_f, n_t)`` at uniformly spaced times ``t_k = t_0 + k h``.
    factor : int
        How many fine steps each step becomes (1 returns ``case`` itself).
    kind : {"linear", "cubic"}
        ``"linear"`` keeps the force (the same straight lines, sampled finer); ``"cubic"``
        passes a cubic spline through the samples (module Notes).

    Returns
    -------
    LoadCase
        ``(n_t - 1) factor + 1`` samples at step ``h / factor``, equal to ``case``'s at every
        ``factor``-th one; the same DOFs and initial condition.
    """
    if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise fault("factor", f"must be a whole number of at least 1, not {factor!r}")
    if kind not in INTERPOLATIONS:
        raise fault("kind", f"must be one of {', '.join(INTERPOLATIONS)}, not {kind!r}")
    if factor == 1:
        return case
    t = np.asarray(case.time, dtype=float)
    if t.size < 2:
        raise fault("/time", "has one sample: nothing to resample")
    r = int(factor)
    fine = np.linspace(t[0], t[-1], (t.size - 1) * r + 1)
    fine[::r] = t  # the original samples themselves, not their rounding
    force = np.asarray(case.force, dtype=float)
    spline = (make_interp_spline(t, force, k=1, axis=1) if kind == "linear"
              else CubicSpline(t, force, axis=1))
    values = spline(fine)
    values[:, ::r] = force
    return case.with_(time=fine, force=values)


def with_loads_resampled(
    main: MainStructure, factor: int, kind: Interpolation = "cubic"
) -> MainStructure:
    """``main`` with every load case :func:`resampled` by ``factor`` and ``kind``."""
    return main.with_(loads={name: resampled(case, factor, kind)
                             for name, case in main.loads.items()})
