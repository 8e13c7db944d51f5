"""What the trust indicator says: its rows, its verdict in words, and the thresholds.

:mod:`recla.reanalysis.trust` computes the indicator; this module holds the values it
returns. A :class:`TrustRow` holds one case and group's terms (fractions of the peak
response) and its estimate; a :class:`Trust` reads the estimate on the spacecraft's
recovered outputs (:func:`judged_groups`) against :data:`GOOD` and :data:`FAIR`, with the
load-spectrum check (:data:`LOAD_ABOVE_POOR`), and explains it in one line.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from recla.dynamics.rigid import DOUBLE, precision_text
from recla.reanalysis.methods import Method
from recla.values import Value

Verdict = Literal["good", "fair", "poor", "unknown"]
"""How far a reanalysis can be trusted (see :attr:`Trust.verdict`)."""

ResidualData = Literal["none", "unforced", "forced"]
"""What a package holds of its dropped modes: nothing, their residual flexibility alone, or
that and the loads' residual forces (``/loads/<case>/residual_force``): what a "poor"
verdict can still ask the vendor for."""

GOOD = 0.05
"""An estimate up to this fraction of the peak response reads "good"."""

FAIR = 0.20
"""An estimate up to this fraction of the peak response reads "fair"; above it, "poor"."""

RESOLUTION = 1e-3
"""Added to every estimate, as a fraction of the peak: the indicator does not resolve smaller
errors (on the SC-LV model at 5+8 modes the displacement errors of 1.3e-4 of the peak,
drift-dominated, were underestimated by up to 5 times), and its terms are measured against a
companion whose own error it does not know below this either (with the residual forces the
beam's companion is exact, and a method's spread from it equalled its true error to 3e-8)."""

LOAD_ABOVE_POOR = 0.25
"""When more than this share of the spectrum of the load resultants' rate
(:func:`recla.reanalysis.convergence.rate_spectrum`) lies above the highest retained mode, the
verdict is "poor" whatever the estimate: the response up there is invisible to every
spacecraft-side quantity. On the SC-LV model at 5 + 8 and 5 + 20 modes (52-66 % and 44-52 %
above) the estimate fell to a quarter of the true error for the engine-cutoff shock; the real
model's TOES liftoff forces have 2-7 % above 14.3 Hz (6 + 10 modes) and 0.4-0.8 % above
28.7 Hz (6 + 15), and its truncated CLAs err by under 2 % on the element forces. With the
amplitude spectrum of the load itself, as until 2026-12-24, the real model read 25.0-25.1 %
at 6 + 10 modes, on this threshold, nearly all of it the record's end jump
(docs/accuracy.md, "The load spectrum of the rate"). The extrapolation compares the same
share with the same threshold (:func:`recla.reanalysis.extrapolation.extrapolation`)."""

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
        """``spread + truncation + extrapolation + tail + RESOLUTION``."""
        return self.spread + self.truncation + self.extrapolation + self.tail + RESOLUTION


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
        The largest share of the load resultants' rate spectrum above ``highest_hz``
        (:func:`recla.reanalysis.convergence.load_above`).
    highest_hz : float
        The package's highest retained mode (Hz).
    unit_roundoff : float
        The package's :attr:`~recla.cla.package.ClaPackage.unit_roundoff`: above float64's,
        a "poor" verdict also asks for the package in double precision, on which the enriched
        bases' answers depend (docs/accuracy.md, "The case set on packages at eight digits").
    residual : {"none", "unforced", "forced"}
        What the package holds of its dropped modes (:data:`ResidualData`): a "poor" verdict
        asks the vendor only for what is missing.
    """

    method: Method
    coarser_modes: int
    rows: tuple[TrustRow, ...]
    failure: str | None = None
    load_above: float = 0.0
    highest_hz: float = 0.0
    unit_roundoff: float = DOUBLE
    residual: ResidualData = "none"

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
        return self._verdict_of(self.estimate)

    @property
    def companion_estimate(self) -> float:
        """The :attr:`companion`'s own estimate on the package: the largest of the verdict
        rows less their method spread (NaN if none can be formed). It is the assessed
        method's own estimate where that method is the companion."""
        finite = [row.estimate - row.spread for row in self.verdict_rows
                  if np.isfinite(row.estimate)]
        return max(finite) if finite and self.coarser_modes else float("nan")

    @property
    def companion(self) -> str:
        """The method the estimates are measured from: ``enriched-residual`` on a package with
        residual flexibility, else ``enriched``
        (:func:`recla.reanalysis.methods.first_order_method`)."""
        return "enriched" if self.residual == "none" else "enriched-residual"

    def _verdict_of(self, e: float) -> Verdict:
        if not np.isfinite(e):
            return "unknown"
        if self.load_above > LOAD_ABOVE_POOR:
            return "poor"
        return "good" if e <= GOOD else "fair" if e <= FAIR else "poor"

    def _better_method(self) -> str:
        """``; enriched-residual ... estimates X % here (good)`` where the companion's own
        verdict is better than this one's: most of this estimate is the method's distance
        from the companion."""
        companion = self.companion_estimate
        rank = {"good": 0, "fair": 1, "poor": 2, "unknown": 3}
        better = self._verdict_of(companion)
        if rank[better] >= rank[self.verdict]:
            return ""
        return (f"; {self.companion}, the basis the indicator measures from, estimates "
                f"{100 * companion:.3g} % here ({better})")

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
        wanted = {"none": "more modes, residual flexibility",
                  "unforced": "more modes, the loads' residual forces",
                  "forced": "more modes"}[self.residual]
        if self.unit_roundoff > 2 * DOUBLE:
            wanted = (f"the package in double precision (this one holds "
                      f"{precision_text(self.unit_roundoff)}), {wanted}")
        advice = f"do not use these loads; ask the vendor for {wanted} or a re-run CLA"
        if self.load_above > LOAD_ABOVE_POOR:
            return (
                f"poor: estimated error {pct} of the peak ({where}) from what the package "
                f"resolves, but {100 * self.load_above:.0f} % of the loads' rate spectrum lies "
                f"above the highest retained mode ({self.highest_hz:.4g} Hz), where no "
                f"spacecraft-side quantity can see the response and the error can be larger; "
                f"{advice}"
            )
        if self.verdict == "good":
            return (
                f"good: estimated error up to {pct} of the peak ({where}); the reanalysis can "
                "stand in for a re-run CLA at this level"
            )
        if self.verdict == "fair":
            return (
                f"fair: estimated error up to {pct} of the peak ({where}); use it for trends "
                "and design choices, and confirm the final loads with a re-run CLA"
                f"{self._better_method()}"
            )
        return f"poor: estimated error up to {pct} of the peak ({where}); {advice}" \
            f"{self._better_method()}"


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
