"""How far to trust a reanalysis, from the spacecraft side's data alone.

The true error of a reanalysis is its deviation from the re-run CLA, which needs the launch
vehicle. The indicator here needs only the package and the changed component. It adds two
estimates, group by group, both measured in ``max_dev`` against the enriched reanalysis
(the most complete basis the package allows, :data:`recla.reanalysis.methods.METHODS`):

* **method spread** ``|y_method - y_enriched|``: what the method's own basis misses beyond
  the enriched one. Zero for the enriched method itself.
* **truncation** ``|y_enriched(n_j) - y_enriched(n_j')|``: how much the enriched answer
  moves when the package is cut back to about half its elastic modes, ``n_j'`` (whole clusters,
  every rigid-body mode kept). It stands in for what the modes the vendor did not keep would
  change, including the original CLA's own truncation error, on the assumption that the
  response converges at least as fast over the modes beyond ``n_j`` as over the last half of
  those kept.

``estimate = spread + truncation``, in ``max_dev`` units (a fraction of the peak). The verdict
reads it on the spacecraft's recovered outputs (:func:`judged_groups`) against :data:`GOOD` and
:data:`FAIR`. How well it tracks the true error on both demonstrations is in docs/trust.md.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from recla.cla.package import ClaPackage, truncated
from recla.cms.component import CraigBampton
from recla.dynamics.modal import splits_cluster
from recla.errors import NumericalError, ReclaError
from recla.reanalysis.methods import Method
from recla.reanalysis.solve import DampingRule, Reanalysis, reanalyze
from recla.results.compare import compare
from recla.values import Value

Verdict = Literal["good", "fair", "poor", "unknown"]
"""How far a reanalysis can be trusted (see :attr:`Trust.verdict`)."""

GOOD = 0.05
"""An estimate up to this fraction of the peak response reads "good"."""

FAIR = 0.20
"""An estimate up to this fraction of the peak response reads "fair"; above it, "poor"."""

COMPANION: Method = "enriched"
"""The method every other method is measured against."""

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

    @property
    def estimate(self) -> float:
        """``spread + truncation``."""
        return self.spread + self.truncation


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
    """

    method: Method
    coarser_modes: int
    rows: tuple[TrustRow, ...]
    failure: str | None = None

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
        if self.verdict == "good":
            return (
                f"good: estimated error up to {pct} of the peak ({where}); the reanalysis can "
                "stand in for a re-run CLA at this level"
            )
        if self.verdict == "fair":
            return (
                f"fair: estimated error up to {pct} of the peak ({where}); use it for trends "
                "and design choices, and confirm the final loads with a re-run CLA"
            )
        return (
            f"poor: estimated error up to {pct} of the peak ({where}); do not use these "
            "loads; ask the vendor for more modes, residual flexibility or a re-run CLA"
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


def companion_results(
    package: ClaPackage,
    changed: CraigBampton,
    damping: DampingRule = "modal",
    best: Reanalysis | None = None,
) -> tuple[Reanalysis, Reanalysis | None]:
    """The enriched reanalysis at the package's truncation (``best``, if already computed)
    and at the next coarser one."""
    best = best or _companion(package, changed, damping, "at the package's truncation")
    n_coarse = coarser_truncation(package)
    if not n_coarse:
        return best, None
    coarse_package = truncated(package, n_coarse, static=True)
    return best, _companion(coarse_package, changed, damping, f"cut to {n_coarse} modes")


def _companion(
    package: ClaPackage, changed: CraigBampton, damping: DampingRule, where: str
) -> Reanalysis:
    """The enriched reanalysis of ``package``; a failure says which companion failed."""
    try:
        return reanalyze(package, changed, method=COMPANION, damping=damping)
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
    companions : (enriched, coarse enriched), optional
        The two companion reanalyses, if already computed (a study assessing several
        methods of one package computes them once); ``coarse`` is None when
        :func:`coarser_truncation` finds none.

    Returns
    -------
    Trust
        Uses two (one for the enriched method) more reanalyses, with the result's damping
        rule.
    """
    own = result if result.method == COMPANION else None
    best, coarse = companions or companion_results(package, changed, result.damping, own)
    if own is not None:
        best = own
    spread = {(r.case, r.group): r.max_dev for r in compare(result.responses, best.responses,
                                                             window)}
    n_coarse = coarser_truncation(package)
    moved = {}
    if coarse is not None:
        moved = {(r.case, r.group): r.max_dev for r in compare(coarse.responses,
                                                                best.responses, window)}
    rows = tuple(
        TrustRow(
            case=case,
            group=group,
            spread=0.0 if best is result else value,
            truncation=moved.get((case, group), np.nan),
        )
        for (case, group), value in spread.items()
    )
    return Trust(method=result.method, coarser_modes=n_coarse, rows=rows)
