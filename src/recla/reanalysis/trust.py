"""How far to trust a reanalysis, from the spacecraft side's data alone.

The true error of a reanalysis is its deviation from the re-run CLA, which needs the launch
vehicle. The indicator here needs only the package and the changed component. Group by group
it adds three terms, in ``max_dev`` units (fractions of the peak), all measured on the
companion: the ``auto`` reanalysis, the most complete basis the package allows
(:func:`recla.reanalysis.methods.chosen_method`):

* **method spread** ``|y_method - y_auto|``: what the method's own basis misses beyond the
  companion's. Zero for the companion's own method.
* **truncation** ``|y_auto(n_j) - y_auto(n_j')|``: how much the companion's answer moves when
  the package is cut back to about half its elastic modes, ``n_j'`` (whole clusters, every
  rigid-body mode kept): the convergence seen over the modes kept.
* **extrapolation** ``rho * truncation`` (:func:`extrapolation`): the truncation movement
  carried on above the highest retained mode in proportion to the load that lies there
  (Notes). Zero for most groups.
* **tail** (:func:`recla.reanalysis.convergence.octave_tail`): what modes like the top
  retained octave, moved up octave by octave and driven by the actual loads, would add: the
  convergence not yet seen.

``estimate = max(spread + truncation + extrapolation + tail, RESOLUTION)``. The verdict
reads it on the spacecraft's recovered outputs (:func:`judged_groups`) against :data:`GOOD`
and :data:`FAIR`.
The share of the load resultants' spectrum above the highest retained mode
(:func:`recla.reanalysis.convergence.load_above`) is reported beside it. How well it tracks
the true error on the accuracy case set is in docs/accuracy.md.

Notes
-----
The truncation term ``T = |y(n_j) - y(n_j')|`` is what the modes of the band
``(f_c, f_max]`` (``f_c`` the highest mode of the coarser cut) added to the answer. Those
modes were driven by the load's content in that band, a share ``s_1`` of the load resultants'
amplitude spectrum :math:`S(f)` (:func:`recla.reanalysis.convergence.load_spectrum`). A mode
driven at its own frequency responds in acceleration in proportion to the force content
there, whatever its frequency, so if the modes above ``f_max`` were as coupled to the
outputs as those of the band, a share ``s`` above ``f_max`` would add ``T s / s_1``. That is
the extrapolation ``rho T`` of :func:`extrapolation`, per load case, with

* ``rho = s_above / s_1`` (all of the load above ``f_max``) where ``s_above`` exceeds
  :data:`LOAD_ABOVE_POOR`: the package's modes then do not span the excitation, and the
  octave tail, built from the top octave's modes, does not see what they miss (the SC-LV
  engine cutoff at 5 + 8 modes: tail 0.004, true errors 0.63-0.81, ``T`` 0.16-0.29);
* ``rho = s_next / s_1`` (the load of the next band, ``(f_max, f_max^2 / f_c]``, the same
  frequency ratio as the band seen) for a recovery on the boundary accelerations and
  displacements (``on="ad"``, the interface forces). Those read the boundary motion through
  the component's boundary mass and stiffness, unfiltered by the component's own modes, so
  the next band moves them as the last one did; on the real model their true error was up to
  1/0.905 of ``T + tail`` for the enriched bases;
* ``rho = 0`` otherwise. Interior outputs are filtered by the component's modes above their
  own frequencies, and the octave tail covers them: the next-band term on every group added
  23 estimates beyond 3 times the true error on the SC-LV model and removed no optimistic
  one.

The extrapolation assumes a flat transmission to the outputs above ``f_max``, pessimistic
for a spacecraft that isolates itself from high frequencies: on the SC-LV model at 5 + 20
modes the estimates are 3.4-11 times the true error.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from recla.checks import fault
from recla.cla.package import ClaPackage, truncated
from recla.cms.component import CraigBampton
from recla.dynamics.modal import splits_cluster
from recla.errors import NumericalError, ReclaError
from recla.reanalysis.convergence import band, load_above, load_spectrum, octave_tail
from recla.reanalysis.methods import Galerkin, Method, chosen_method, package_basis
from recla.reanalysis.solve import DampingRule, Reanalysis, reanalyze
from recla.results.compare import compare, response_groups
from recla.values import Value

Verdict = Literal["good", "fair", "poor", "unknown"]
"""How far a reanalysis can be trusted (see :attr:`Trust.verdict`)."""

Rows = Literal["all", "judged"]
"""Which rows :func:`assess` forms: every case and group, or the verdict's groups only."""

GOOD = 0.05
"""An estimate up to this fraction of the peak response reads "good"."""

FAIR = 0.20
"""An estimate up to this fraction of the peak response reads "fair"; above it, "poor"."""

COMPANION: Method = "auto"
"""The method every other method is measured against."""

RESOLUTION = 1e-3
"""The estimate never reads below this fraction of the peak: the indicator does not resolve
smaller errors (on the SC-LV model at 5+8 modes the displacement errors of 1.3e-4 of the
peak, drift-dominated, were underestimated by up to 5 times)."""

LOAD_ABOVE_POOR = 0.25
"""When more than this share of the load resultants' amplitude spectrum lies above the highest
retained mode, the verdict is "poor" whatever the estimate: the response up there is invisible
to every spacecraft-side quantity. On the SC-LV model at 5 + 8 and 5 + 20 modes (26-37 % above)
the estimate fell to a quarter of the true error for the engine-cutoff shock; the real model at
6 + 15 modes has 19 % above and errs by under 2 %."""

COARSER_FRACTION = 0.5
"""The coarser truncation keeps this fraction of the package's elastic modes."""

MIN_ELASTIC = 4
"""Fewer elastic modes than this are too few to judge convergence: the verdict is "unknown".
With 3 elastic modes on the SC-LV model, the enriched answer moved by 0.06 when cut to 1,
while its true error was 1.04."""


@dataclass(frozen=True, kw_only=True)
class TrustRow(Value):
    """The indicator for one case and response group (fractions of the peak response)."""

    case: str
    group: str
    spread: float
    truncation: float
    tail: float = 0.0
    extrapolation: float = 0.0

    @property
    def estimate(self) -> float:
        """``max(spread + truncation + extrapolation + tail, RESOLUTION)``."""
        return max(self.spread + self.truncation + self.extrapolation + self.tail,
                   RESOLUTION)


@dataclass(frozen=True, kw_only=True)
class Trust(Value):
    """The trust indicator of a reanalysis.

    Attributes
    ----------
    method : Method
        The method assessed.
    coarser_modes : int
        The coarser truncation ``n_j'`` of the truncation estimate (0: none exists).
    rows : tuple of TrustRow
    failure : str or None
        Why the indicator could not be formed (a companion reanalysis failed); the verdict is
        then "unknown".
    load_above : float
        The largest share of the load resultants' amplitude spectrum above ``highest_hz``
        (:func:`recla.reanalysis.convergence.load_above`).
    highest_hz : float
        The package's highest retained mode (Hz).
    """

    method: Method
    coarser_modes: int
    rows: tuple[TrustRow, ...]
    failure: str | None = None
    load_above: float = 0.0
    highest_hz: float = 0.0

    @classmethod
    def unavailable(cls, method: Method, reason: str) -> Trust:
        """The indicator of a reanalysis whose companion solves failed, with the reason."""
        return cls(method=method, coarser_modes=0, rows=(), failure=reason)

    @property
    def verdict_rows(self) -> tuple[TrustRow, ...]:
        """The rows the verdict reads, those of :func:`judged_groups`."""
        judged = judged_groups(row.group for row in self.rows)
        return tuple(row for row in self.rows if row.group in judged)

    @property
    def worst(self) -> TrustRow | None:
        """The verdict row with the largest finite estimate."""
        finite = [row for row in self.verdict_rows if np.isfinite(row.estimate)]
        return max(finite, key=lambda row: row.estimate) if finite else None

    @property
    def estimate(self) -> float:
        """The largest estimate of the verdict rows (NaN if none can be formed)."""
        worst = self.worst
        return worst.estimate if worst is not None and self.coarser_modes else float("nan")

    @property
    def verdict(self) -> Verdict:
        """``"good"``, ``"fair"``, ``"poor"`` or ``"unknown"``."""
        e = self.estimate
        if not np.isfinite(e):
            return "unknown"
        if self.load_above > LOAD_ABOVE_POOR:
            return "poor"
        return "good" if e <= GOOD else "fair" if e <= FAIR else "poor"

    def explain(self) -> str:
        """The verdict in plain words, one line."""
        worst = self.worst
        if self.failure is not None:
            return f"unknown: the trust indicator could not be formed ({self.failure})"
        if self.verdict == "unknown" or worst is None:
            return (
                f"unknown: the package keeps fewer than {MIN_ELASTIC} elastic modes, too few "
                "to judge convergence; ask the vendor for more modes"
            )
        where = f"{worst.group} of case {worst.case!r}"
        pct = f"{100 * self.estimate:.3g} %"
        note = ""
        if self.load_above > LOAD_ABOVE_POOR:
            note = (f"; poor whatever the estimate: {100 * self.load_above:.0f} % of the load "
                    f"spectrum lies above the highest retained mode ({self.highest_hz:.4g} Hz),"
                    " where no spacecraft-side quantity can see the response")
        if self.verdict == "good":
            return (
                f"good: estimated error up to {pct} of the peak ({where}); the reanalysis can "
                f"stand in for a re-run CLA at this level{note}"
            )
        if self.verdict == "fair":
            return (
                f"fair: estimated error up to {pct} of the peak ({where}); use it for trends "
                f"and design choices, and confirm the final loads with a re-run CLA{note}"
            )
        return (
            f"poor: estimated error up to {pct} of the peak ({where}); do not use these "
            f"loads; ask the vendor for more modes, residual flexibility or a re-run CLA{note}"
        )


def judged_groups(groups: Iterable[str]) -> set[str]:
    """The response groups a verdict reads: the spacecraft's recovered outputs (``recovery/``)
    if there are any, else the main-structure outputs, else every group.

    The spacecraft's loads are what its owner must trust. CB coordinates mix units, and a
    launch-vehicle output at the loaded point converges slowest of all, in any CLA.
    """
    groups = set(groups)
    for prefix in ("recovery/", "outputs/"):
        chosen = {g for g in groups if g.startswith(prefix)}
        if chosen:
            return chosen
    return groups


def coarser_truncation(package: ClaPackage) -> int:
    """The coarser truncation of the estimate: every rigid mode and about half the elastic
    ones (:data:`COARSER_FRACTION`), whole clusters only, fewer than ``n_j``. 0 (none) when
    the package keeps fewer than :data:`MIN_ELASTIC` elastic modes."""
    omega = package.omega
    n_rigid = int(np.count_nonzero(omega == 0.0))
    if omega.size - n_rigid < MIN_ELASTIC:
        return 0
    start = min(omega.size - 1, n_rigid + int(COARSER_FRACTION * (omega.size - n_rigid)))
    for n in range(start, max(n_rigid, 1) - 1, -1):
        if not splits_cluster(omega, n):
            return n
    return 0


def extrapolation(package: ClaPackage) -> dict[tuple[str, str], float]:
    """Per load case and response group, the factor ``rho`` that carries the truncation term
    on above the highest retained mode (module notes). A pure function of the package, like
    :func:`recla.reanalysis.convergence.octave_tail`.

    Returns
    -------
    dict of (case, group) to float
        Only the nonzero factors; empty without a coarser truncation or rigid-body modes.
    """
    n_coarse = coarser_truncation(package)
    spectra = load_spectrum(package)
    if not n_coarse or not spectra:
        return {}
    f = package.frequency_hz
    f_max, f_c = float(f.max()), float(f[n_coarse - 1])
    ad = [f"recovery/{name}" for name, rec in package.component.recovery.items()
          if rec.on == "ad"]
    groups = [*(f"{p}/{q}" for p in ("component", "outputs") for q in "dva"),
              *(f"recovery/{name}" for name in package.component.recovery)]
    out: dict[tuple[str, str], float] = {}
    for case, spectrum in spectra.items():
        seen = band(spectrum, f_c, f_max)
        if seen == 0.0:
            continue
        if band(spectrum, f_max) > LOAD_ABOVE_POOR:
            rho, chosen = band(spectrum, f_max) / seen, groups
        else:
            rho, chosen = band(spectrum, f_max, f_max**2 / f_c) / seen, ad
        out.update({(case, group): rho for group in chosen if rho > 0.0})
    return out


@dataclass(frozen=True, eq=False, kw_only=True)
class TrustReference(Value):
    """What the indicator takes from the package alone (:func:`trust_reference`).

    It does not depend on the changed component or the method, so a study or a sweep that
    assesses many reanalyses of one package computes it once.

    Attributes
    ----------
    coarser_modes : int
        :func:`coarser_truncation` of the package (0: none).
    coarse : ClaPackage or None
        The package cut to ``coarser_modes`` (with its residual flexibility where the package
        has one), or None.
    tail : dict of (case, group) to float
        :func:`recla.reanalysis.convergence.octave_tail` of the package.
    load_above : float
        :func:`recla.reanalysis.convergence.load_above` of the package.
    highest_hz : float
        The package's highest retained mode (Hz).
    extrapolation : dict of (case, group) to float
        :func:`extrapolation` of the package.
    basis, coarse_basis : Galerkin or None
        The companion's :func:`recla.reanalysis.methods.package_basis` on the package and on
        the coarse package (None where that cannot be built: the companion then says why).
    """

    coarser_modes: int
    coarse: ClaPackage | None
    tail: dict[tuple[str, str], float]
    load_above: float
    highest_hz: float
    extrapolation: dict[tuple[str, str], float]
    basis: Galerkin | None = None
    coarse_basis: Galerkin | None = None


def trust_reference(package: ClaPackage) -> TrustReference:
    """The package-only parts of the indicator: the coarser package, the octave tail, the
    extrapolation factors, the load spectrum's share above the highest retained mode and the
    companion's bases."""
    n_coarse = coarser_truncation(package)
    coarse = None
    if n_coarse:
        coarse = truncated(package, n_coarse, static=True,
                           residual=package.residual is not None)
    return TrustReference(
        coarser_modes=n_coarse, coarse=coarse, tail=octave_tail(package),
        load_above=load_above(package), extrapolation=extrapolation(package),
        highest_hz=float(package.frequency_hz.max(initial=0.0)),
        basis=_basis(package), coarse_basis=_basis(coarse) if coarse is not None else None,
    )


def _basis(package: ClaPackage) -> Galerkin | None:
    """The companion's basis on ``package``, or None if it cannot be built (the companion's
    own reanalysis then fails and says why)."""
    try:
        return package_basis(package, COMPANION)
    except ReclaError:
        return None


def companion_results(
    package: ClaPackage,
    changed: CraigBampton,
    damping: DampingRule = "modal",
    best: Reanalysis | None = None,
    reference: TrustReference | None = None,
) -> tuple[Reanalysis, Reanalysis | None]:
    """The companion reanalysis at the package's truncation (``best``, if already computed)
    and at the next coarser one (with the residual flexibility of that truncation, where the
    package has it); ``reference`` is the package's :func:`trust_reference`, if computed."""
    bases: tuple[Galerkin | None, Galerkin | None] = (None, None)
    if reference is None:
        n_coarse = coarser_truncation(package)
        coarse_package = truncated(package, n_coarse, static=True,
                                   residual=package.residual is not None) if n_coarse else None
    else:
        n_coarse, coarse_package = reference.coarser_modes, reference.coarse
        bases = reference.basis, reference.coarse_basis
    best = best or _companion(package, changed, damping, "at the package's truncation",
                              bases[0])
    if coarse_package is None:
        return best, None
    return best, _companion(coarse_package, changed, damping, f"cut to {n_coarse} modes",
                            bases[1])


def _companion(
    package: ClaPackage, changed: CraigBampton, damping: DampingRule, where: str,
    basis: Galerkin | None = None,
) -> Reanalysis:
    """The companion reanalysis of ``package``; a failure says which companion failed."""
    try:
        # The pair was checked by the reanalysis assessed (the coarse package has the same
        # component).
        return reanalyze(package, changed, method=COMPANION, damping=damping, check=False,
                         basis=basis)
    except ReclaError as error:
        raise NumericalError(
            f"the {COMPANION} companion reanalysis {where} failed: {error.problem}"
        ) from None


def assess(
    package: ClaPackage,
    changed: CraigBampton,
    result: Reanalysis,
    window: tuple[float, float] | None = None,
    companions: tuple[Reanalysis, Reanalysis | None] | None = None,
    tail: dict[tuple[str, str], float] | None = None,
    extrapolated: dict[tuple[str, str], float] | None = None,
    reference: TrustReference | None = None,
    rows: Rows = "all",
) -> Trust:
    """The trust indicator of ``result``, a reanalysis of ``changed`` from ``package``.

    Parameters
    ----------
    package : ClaPackage
        The package the result came from.
    changed : CraigBampton
        The changed component, as given to :func:`recla.reanalysis.solve.reanalyze`.
    result : Reanalysis
        The reanalysis to assess.
    window : (t0, t1), optional
        Time window of the metrics (s).
    companions : (auto, coarse auto), optional
        The two companion reanalyses, if already computed (a study assessing several
        methods of one package computes them once); ``coarse`` is None when
        :func:`coarser_truncation` finds none.
    tail : dict of (case, group) to float, optional
        :func:`recla.reanalysis.convergence.octave_tail` of the package, if already computed
        (it does not depend on the method).
    extrapolated : dict of (case, group) to float, optional
        :func:`extrapolation` of the package, if already computed (neither does it).
    reference : TrustReference, optional
        The package's :func:`trust_reference`, if already computed (a sweep computes it once
        for all its variants); it supplies the tail and the
        extrapolation factors, unless ``tail`` and ``extrapolated`` are given.
    rows : {"all", "judged"}
        Form a row for every case and group, or only for the groups the verdict reads
        (:func:`judged_groups`): the verdict, the estimate and :meth:`Trust.explain` are the
        same, for less work.

    Returns
    -------
    Trust
        Uses two more reanalyses (one for the companion's own method), with the result's
        damping rule, and the octave tail's modal solutions.
    """
    if rows not in ("all", "judged"):
        raise fault("rows", f"is {rows!r}; choose from all, judged")
    reference = reference or trust_reference(package) if tail is None else reference
    own = result if result.basis == chosen_method(package) else None
    best, coarse = companions or companion_results(package, changed, result.damping, own,
                                                   reference)
    if own is not None:
        best = own
    groups = None
    if rows == "judged":
        groups = judged_groups(response_groups(next(iter(result.responses.values())))
                               if result.responses else ())
    spread = {(r.case, r.group): r.max_dev
              for r in compare(result.responses, best.responses, window, groups=groups)}
    moved = {}
    if coarse is not None:
        moved = {(r.case, r.group): r.max_dev
                 for r in compare(coarse.responses, best.responses, window, groups=groups)}
    if tail is None:
        assert reference is not None
        tail = reference.tail
    if extrapolated is None:
        extrapolated = reference.extrapolation if reference else extrapolation(package)
    trust_rows = []
    for (case, group), value in spread.items():
        truncation = moved.get((case, group), np.nan)
        factor = extrapolated.get((case, group), 0.0)
        trust_rows.append(TrustRow(
            case=case,
            group=group,
            spread=0.0 if best is result else value,
            truncation=truncation,
            tail=tail.get((case, group), 0.0),
            extrapolation=factor * truncation if factor else 0.0,
        ))
    f = package.frequency_hz
    return Trust(
        method=result.method,
        coarser_modes=reference.coarser_modes if reference else coarser_truncation(package),
        rows=tuple(trust_rows),
        load_above=reference.load_above if reference else load_above(package),
        highest_hz=float(f.max(initial=0.0)),
    )
