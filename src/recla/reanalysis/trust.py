"""How far to trust a reanalysis, from the spacecraft side's data alone.

The true error of a reanalysis is its deviation from the re-run CLA, which needs the launch
vehicle. The indicator here needs only the package and the changed component. Group by group
it adds three terms, in ``max_dev`` units (fractions of the peak), all measured on the
companion: the most complete first-order basis the package allows,
``enriched-residual`` with residual flexibility, else ``enriched``
(:func:`recla.reanalysis.methods.first_order_method`; Notes, "The companion"):

* **method spread** ``|y_method - y_companion|``: what the method's own basis misses beyond
  the companion's. Zero for the companion's own method.
* **truncation** ``|y_companion(n_j) - y_companion(n_j')|``: how much the companion's answer
  moves when
  the package is cut back to about half its elastic modes, ``n_j'`` (whole clusters, every
  rigid-body mode kept): the convergence seen over the modes kept.
* **extrapolation** ``rho * truncation``
  (:func:`recla.reanalysis.extrapolation.extrapolation`): the truncation movement carried on
  above the highest retained mode in proportion to the load that lies there (that module's
  Notes). Zero for most groups.
* **tail** (:func:`recla.reanalysis.convergence.octave_tail`): what modes like the top
  retained octave, moved up octave by octave and driven by the actual loads, would add: the
  convergence not yet seen. Where the package carries residual flexibility, it is scaled by
  the share of the band's own contribution that the companion's residual did not absorb
  (:func:`group_tail_scale`, :func:`tail_scale`, Notes).

``estimate = spread + truncation + extrapolation + tail + RESOLUTION`` (the terms are measured
against a companion whose own error is not resolved below ``RESOLUTION``). The verdict
reads it on the spacecraft's recovered outputs (:mod:`recla.reanalysis.verdict`: its
``judged_groups`` against ``GOOD`` and ``FAIR``).
The share of the load resultants' spectrum above the highest retained mode
(:func:`recla.reanalysis.convergence.load_above`) is reported beside it. How well it tracks
the true error on the accuracy case set is in docs/accuracy.md.

Notes
-----
**The companion** is first-order even where ``auto`` runs ``enriched-residual-2``, the basis
with the residual vectors' second block. Its estimate is then its spread from
``enriched-residual`` plus ``enriched-residual``'s own terms, which by the triangle inequality
bounds its error wherever the companion's estimate bounds the companion's. As its own
companion the second-order basis hides what it lacks: cut to ``n_j'`` it carries the dropped
modes' inertia as well, the two answers agree better than either agrees with the re-run, and
on the SC-LV case set 38 of 480 estimates fell below their true error, against none
(docs/accuracy.md, "The second block of residual vectors").

The octave tail assumes that the dropped modes add to the companion's answer what modes like
the top octave would add to a truncated CLA. With residual flexibility the companion already
holds their static share, and the truncation term shows how much of a band that leaves: cut
to ``n_j'`` with that truncation's residual, the companion moved by ``T P`` (``P`` its peak),
where the band's modes add ``B`` by themselves to the package's own response
(:func:`recla.reanalysis.convergence.band_contribution`). The tail is scaled by
``s = min(1, T P / B)``, the share of the band's contribution the residual did not absorb:
each verdict group's own where it has one (:func:`group_tail_scale`), else the case's largest
over the verdict's groups (:func:`tail_scale`). The dropped modes are assumed to be no better
absorbed by the residual at ``n_j`` than the band's were by the residual at ``n_j'``. On the
paper's beam at 5 + 8 modes the companion moved by 0.6-0.75 of what the band adds, at 5 + 4 by
0.19-0.25. Each group's own share was first tried with the residual vectors unforced, and made
39 estimates of the real model optimistic (the boundary and element forces of
``enriched-residual`` at 6 + 51 modes, down to 0.70 of the true error), so the case's largest
was used for every group. With the loads' residual forces it makes none optimistic, and the
real model's verdict at 6 + 51 goes from "fair" to "good" (estimates 0.116 to 0.0038, true
errors up to 2.6e-4; docs/accuracy.md). So each group takes its own share only where both
companions' residual vectors are forced (:attr:`recla.reanalysis.solve.Reanalysis.residual_forced`),
and the case's largest otherwise. Without a residual (``B`` not formed) the tail is as before.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from recla.checks import fault
from recla.cla.package import ClaPackage, truncated
from recla.cms.component import CraigBampton
from recla.cms.recovery import CaseResponse
from recla.errors import NumericalError, ReclaError
from recla.reanalysis.convergence import (
    band_contribution,
    coarser_truncation,
    load_above,
    octave_tail,
)
from recla.reanalysis.extrapolation import extrapolation
from recla.reanalysis.methods import Galerkin, first_order_method, package_basis
from recla.reanalysis.solve import (
    DampingRule,
    Reanalysis,
    ResidualVectorsDroppedWarning,
    reanalyze,
)
from recla.reanalysis.spurious import SpuriousModeWarning
from recla.reanalysis.verdict import Trust, TrustRow, judged_groups
from recla.results.compare import compare, response_groups
from recla.values import Value

Rows = Literal["all", "judged"]
"""Which rows :func:`assess` forms: every case and group, or the verdict's groups only."""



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
        :func:`recla.reanalysis.extrapolation.extrapolation` of the package.
    band : dict of (case, group) to float
        :func:`recla.reanalysis.convergence.band_contribution` of the modes above
        ``coarser_modes``, where the package has residual flexibility (else empty: the tail is
        not scaled, :func:`tail_scale`).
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
    band: dict[tuple[str, str], float] = field(default_factory=dict)
    basis: Galerkin | None = None
    coarse_basis: Galerkin | None = None


def trust_reference(package: ClaPackage) -> TrustReference:
    """The package-only parts of the indicator: the coarser package, the octave tail, the
    extrapolation factors, the band's contribution that scales the tail, the load spectrum's
    share above the highest retained mode and the companion's bases."""
    n_coarse = coarser_truncation(package)
    coarse = None
    if n_coarse:
        coarse = truncated(package, n_coarse, static=True,
                           residual=package.residual is not None)
    return TrustReference(
        coarser_modes=n_coarse, coarse=coarse, tail=octave_tail(package),
        load_above=load_above(package), extrapolation=extrapolation(package),
        band=residual_band(package, n_coarse),
        highest_hz=float(package.frequency_hz.max(initial=0.0)),
        basis=_basis(package), coarse_basis=_basis(coarse) if coarse is not None else None,
    )


def residual_band(package: ClaPackage, n_coarse: int) -> dict[tuple[str, str], float]:
    """The band's contribution that scales the tail (:func:`tail_scale`): that of the modes
    above ``n_coarse`` where the package has residual flexibility, else none (empty)."""
    if package.residual is None or not n_coarse:
        return {}
    return band_contribution(package, n_coarse)


def tail_scale(moved: Mapping[tuple[str, str], float],
               band: Mapping[tuple[str, str], float]) -> dict[str, float]:
    """Per load case, the factor on the octave tail: ``min(1, moved / band)``, the largest
    over the verdict's groups (:func:`judged_groups`) that have both (module Notes).

    Parameters
    ----------
    moved : mapping of (case, group) to float
        How far the companion moved when cut to the coarser truncation, in the group's units
        (its ``max_dev`` times its peak).
    band : mapping of (case, group) to float
        What the band's modes add by themselves, in the same units
        (:func:`recla.reanalysis.convergence.band_contribution`).

    Returns
    -------
    dict of case to float
        A case without a group that has both is left out (its tail is not scaled).
    """
    out: dict[str, float] = {}
    for (case, _), share in group_tail_scale(moved, band).items():
        out[case] = max(out.get(case, 0.0), share)
    return out


def group_tail_scale(moved: Mapping[tuple[str, str], float],
                     band: Mapping[tuple[str, str], float]) -> dict[tuple[str, str], float]:
    """Each verdict group's own factor on its octave tail, ``min(1, moved / band)``, where it
    has both (the arguments as for :func:`tail_scale`, which gives the other groups theirs).
    """
    judged = judged_groups(group for _, group in moved)
    return {(case, group): min(1.0, value / band[(case, group)])
            for (case, group), value in moved.items()
            if group in judged and band.get((case, group), 0.0) > 0.0 and np.isfinite(value)}


def _peaks(responses: Mapping[str, CaseResponse], window: tuple[float, float] | None,
           groups: set[str]) -> dict[tuple[str, str], float]:
    """The largest magnitude of each of ``groups`` per case, in ``window`` (as
    :func:`recla.results.compare.compare` takes it)."""
    out: dict[tuple[str, str], float] = {}
    for case, response in responses.items():
        keep: slice | np.ndarray = slice(None)
        if window is not None:
            keep = (response.time >= window[0]) & (response.time <= window[1])
        for group, y in response_groups(response).items():
            if group in groups:
                out[(case, group)] = float(np.abs(y[:, keep]).max(initial=0.0))
    return out


def _basis(package: ClaPackage) -> Galerkin | None:
    """The companion's basis on ``package``, or None if it cannot be built (the companion's
    own reanalysis then fails and says why)."""
    try:
        return package_basis(package, first_order_method(package))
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
        # component). What a companion's basis kept is the indicator's business, not the
        # user's answer's.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResidualVectorsDroppedWarning)
            warnings.simplefilter("ignore", SpuriousModeWarning)
            return reanalyze(package, changed, method=first_order_method(package),
                             damping=damping, check=False, basis=basis)
    except ReclaError as error:
        raise NumericalError(
            f"the {first_order_method(package)} companion reanalysis {where} failed: "
            f"{error.problem}") from None


def assess(
    package: ClaPackage,
    changed: CraigBampton,
    result: Reanalysis,
    window: tuple[float, float] | None = None,
    companions: tuple[Reanalysis, Reanalysis | None] | None = None,
    tail: dict[tuple[str, str], float] | None = None,
    extrapolated: dict[tuple[str, str], float] | None = None,
    band: dict[tuple[str, str], float] | None = None,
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
        (it does not depend on the method); it is scaled here (:func:`tail_scale`).
    extrapolated : dict of (case, group) to float, optional
        :func:`recla.reanalysis.extrapolation.extrapolation` of the package, if already
        computed (neither does it).
    band : dict of (case, group) to float, optional
        :func:`residual_band` of the package at :func:`coarser_truncation`, if already
        computed (nor does it).
    reference : TrustReference, optional
        The package's :func:`trust_reference`, if already computed (a sweep computes it once
        for all its variants); it supplies the tail and the
        extrapolation factors and the band, unless ``tail``, ``extrapolated`` and ``band``
        are given.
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
    own = result if result.basis == first_order_method(package) else None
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
    scale: dict[str, float] = {}
    own_scale: dict[tuple[str, str], float] = {}
    if coarse is not None:
        bands = band if band is not None else reference.band if reference else residual_band(
            package, coarser_truncation(package))
        if bands:
            peaks = _peaks(best.responses, window, judged_groups(g for _, g in moved))
            moved_units = {key: value * peaks[key] for key, value in moved.items()
                           if key in peaks}
            scale = tail_scale(moved_units, bands)
            if best.residual_forced and coarse.residual_forced:
                own_scale = group_tail_scale(moved_units, bands)
    trust_rows = []
    for (case, group), value in spread.items():
        truncation = moved.get((case, group), np.nan)
        factor = extrapolated.get((case, group), 0.0)
        trust_rows.append(TrustRow(
            case=case,
            group=group,
            spread=0.0 if best is result else value,
            truncation=truncation,
            tail=tail.get((case, group), 0.0) * own_scale.get((case, group),
                                                              scale.get(case, 1.0)),
            extrapolation=factor * truncation if factor else 0.0,
        ))
    f = package.frequency_hz
    return Trust(
        method=result.method,
        coarser_modes=reference.coarser_modes if reference else coarser_truncation(package),
        rows=tuple(trust_rows),
        load_above=reference.load_above if reference else load_above(package),
        highest_hz=float(f.max(initial=0.0)),
        unit_roundoff=package.unit_roundoff,
        residual=("none" if package.residual is None else
                  "forced" if package.has_residual_forces else "unforced"),
    )
