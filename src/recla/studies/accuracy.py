"""The accuracy case set: every method and the trust indicator against full re-runs.

A :class:`ModelCases` is one model (main structure and original component) with its design
changes and truncations. For each change and truncation (a case), :func:`run_cases` computes,
per load case and response group that the trust verdict reads (the spacecraft's recovered
outputs, :func:`recla.reanalysis.trust.judged_groups`):

* the **floor**: the original CLA truncated, against the original all-mode CLA (the README's
  truncation floor), with the same ``max_dev`` as ``recla compare``;
* the **same-truncation re-run**: the changed system's CLA truncated the same way, against its
  all-mode re-run;
* every method's **error**: ``max_dev`` against the changed system's all-mode re-run;
* every method's **trust estimate** (:func:`recla.reanalysis.trust.assess`), whose true error
  is that same ``max_dev``.

Only two CLAs per change are solved in full: the original (once per model, with residual
flexibility, so that :func:`recla.cla.package.truncated` gives every truncation's exact
package) and the changed system's. With ``packages="vendor"`` each truncation's package is
instead the one the vendor's own truncated run hands back (``run_cla(..., n_modes=n,
residual=True)``: its modes solved to ``n`` only, its residual vectors from the main
structure's flexibility, :mod:`recla.cla.residual`); the floor is still measured against the
all-mode CLA. The two agree in exact arithmetic, differ at the rounding level, and give the
case set's same counts (docs/accuracy.md, "Vendor-built packages"). A truncated
CLA's own response is the projection reanalysis of its package with its own component, which
reproduces it to roundoff.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from recla.checks import fault
from recla.cla.coupling import MainStructure
from recla.cla.package import ClaPackage, run_cla, truncated, without_residual_forces
from recla.cms.component import CraigBampton
from recla.cms.recovery import CaseResponse
from recla.reanalysis.convergence import LOAD_SPECTRA, LoadSpectrum, coarser_truncation, octave_tail
from recla.reanalysis.extrapolation import extrapolation
from recla.reanalysis.methods import NEEDS_RESIDUAL, Method
from recla.reanalysis.solve import reanalyze
from recla.reanalysis.trust import assess, companion_results, residual_band
from recla.reanalysis.verdict import FAIR, GOOD, judged_groups
from recla.results.compare import compare
from recla.studies.precision import Precision, rounded_package
from recla.studies.study import STUDY_METHODS
from recla.values import Value

Progress = Callable[[str], None]

Key = tuple[str, str]
"""``(load case, response group)``."""

PackageSource = Literal["summed", "vendor"]
"""How each truncation's package is built: cut from the all-mode CLA, the dropped modes summed
into its residual (``"summed"``), or run by the vendor with that many modes (``"vendor"``)."""

PACKAGE_SOURCES: tuple[PackageSource, ...] = ("summed", "vendor")


@dataclass(frozen=True, eq=False, kw_only=True)
class ModelCases(Value):
    """One model of the case set.

    Attributes
    ----------
    name : str
    main : MainStructure
    original : CraigBampton
    changes : mapping of str to CraigBampton
        Changed components in the original's slots, by change name.
    n_modes : tuple of int
        Retained system modes of each truncation, rigid ones included (whole clusters).
    methods : tuple of Method
        By default every method but ``auto`` (``enriched-residual-2`` is what it runs here:
        the packages carry both blocks of residual vectors).
    packages : {"summed", "vendor"}
        How each truncation's package is built (:data:`PackageSource`).
    digits : int or "float32", optional
        Each truncation's package as files of this many significant digits, or of single
        precision, hold it (:func:`recla.studies.precision.rounded_package`); by default in
        full precision.
    round_frequencies : bool
        With ``digits``, round the packages' frequencies too.
    extrapolation_spectrum : {"rate", "amplitude"}
        The load spectrum the trust indicator's extrapolation reads
        (:func:`recla.reanalysis.extrapolation.extrapolation`): the rate's, the library's, or
        the load's own amplitude, to compare with the indicator until 2026-12-25.
    extrapolation_weighted : bool
        Weight the extrapolation of the component's recoveries by their base-drive
        transmissibility (the library's); False gives them the flat ratio, to compare.
    residual_forces : bool
        Keep the loads' residual forces ``X^T F`` in each truncation's package (the case
        set's); False drops them (:func:`recla.cla.package.without_residual_forces`), as in a
        package from a vendor who writes the residual flexibility but not its forces.
    """

    name: str
    main: MainStructure
    original: CraigBampton
    changes: Mapping[str, CraigBampton]
    n_modes: tuple[int, ...]
    methods: tuple[Method, ...] = STUDY_METHODS
    packages: PackageSource = "summed"
    digits: Precision | None = None
    round_frequencies: bool = False
    extrapolation_spectrum: LoadSpectrum = "rate"
    extrapolation_weighted: bool = True
    residual_forces: bool = True

    def __post_init__(self) -> None:
        if self.packages not in PACKAGE_SOURCES:
            raise fault("packages", f"is {self.packages!r}; choose from "
                        f"{', '.join(PACKAGE_SOURCES)}")
        if self.digits not in (None, "float32") and not (
                isinstance(self.digits, int) and 1 <= self.digits <= 17):
            raise fault("digits", f"is {self.digits!r}; a package holds 1 to 17 "
                        "significant digits, or float32")
        if self.extrapolation_spectrum not in LOAD_SPECTRA:
            raise fault("extrapolation_spectrum", f"is {self.extrapolation_spectrum!r}; "
                        f"choose from {', '.join(LOAD_SPECTRA)}")


@dataclass(frozen=True, kw_only=True)
class CaseRow(Value):
    """One load case and response group of one case (fractions of the peak response)."""

    model: str
    change: str
    n_modes: int
    n_rigid: int
    load_case: str
    group: str
    floor: float
    same_truncation: float
    error: Mapping[str, float] = field(default_factory=dict)
    estimate: Mapping[str, float] = field(default_factory=dict)
    verdict: Mapping[str, str] = field(default_factory=dict)
    """Each method's trust verdict for the whole case (the same on every row of the case)."""

    @property
    def label(self) -> str:
        """``"<rigid>+<elastic>"`` modes."""
        return f"{self.n_rigid}+{self.n_modes - self.n_rigid}"


def own_responses(package: ClaPackage) -> Mapping[str, CaseResponse]:
    """The responses of the truncated CLA a package describes (its projection with its own
    component, which reproduces the CLA to roundoff)."""
    return reanalyze(package, package.component, method="projection").responses


def judged_deviations(
    result: Mapping[str, CaseResponse], reference: Mapping[str, CaseResponse]
) -> dict[Key, float]:
    """``max_dev`` of ``result`` against ``reference`` for each case and judged group (the
    groups the trust verdict reads, :func:`recla.reanalysis.verdict.judged_groups`)."""
    rows = compare(result, reference)
    judged = judged_groups(r.group for r in rows)
    return {(r.case, r.group): r.max_dev for r in rows if r.group in judged}


def run_cases(model: ModelCases, progress: Progress | None = None) -> list[CaseRow]:
    """Every change and truncation of ``model`` (see the module notes)."""
    progress = progress or (lambda message: None)
    progress(f"{model.name}: original CLA, every mode, with residual flexibility")
    full = run_cla(model.main, model.original, residual=True)
    rows: list[CaseRow] = []
    for change, changed in model.changes.items():
        progress(f"{model.name}: {change}: changed CLA, every mode")
        rerun = run_cla(model.main, changed)
        for n in model.n_modes:
            progress(f"{model.name}: {change}: {n} modes")
            rows.extend(_case(model, change, changed, full, rerun, n))
    return rows


def model_extrapolation(model: ModelCases, package: ClaPackage) -> dict[Key, float]:
    """The trust indicator's extrapolation factors of ``package`` as ``model`` reads them
    (:func:`recla.reanalysis.extrapolation.extrapolation` with its spectrum and weighting)."""
    return extrapolation(package, LOAD_SPECTRA[model.extrapolation_spectrum],
                         weighted=model.extrapolation_weighted)


def case_package(model: ModelCases, full: ClaPackage, n: int) -> ClaPackage:
    """The package of ``n`` modes the methods of ``model`` reanalyse: cut from ``full`` (the
    original all-mode CLA with residual flexibility) or run by the vendor
    (:data:`PackageSource`), without the loads' residual forces unless
    ``model.residual_forces``, then rounded to ``model.digits`` if given."""
    package = (truncated(full, n, residual=True) if model.packages == "summed"
               else run_cla(model.main, model.original, n_modes=n, residual=True))
    if not model.residual_forces:
        package = without_residual_forces(package)
    return package if model.digits is None else rounded_package(
        package, model.digits, frequencies=model.round_frequencies)


def _case(
    model: ModelCases,
    change: str,
    changed: CraigBampton,
    full: ClaPackage,
    rerun: ClaPackage,
    n: int,
) -> list[CaseRow]:
    package = case_package(model, full, n)
    floor = judged_deviations(own_responses(package), full.responses)
    same_package = truncated(rerun, n)
    same = judged_deviations(own_responses(same_package), rerun.responses)
    companions = companion_results(package, changed)
    tail = octave_tail(package)
    extrapolated = model_extrapolation(model, package)
    band = residual_band(package, coarser_truncation(package))
    errors: dict[str, dict[Key, float]] = {}
    estimates: dict[str, dict[Key, float]] = {}
    verdicts: dict[str, str] = {}
    for method in model.methods:
        if method in NEEDS_RESIDUAL and package.residual is None:
            continue
        result = reanalyze(package, changed, method=method)
        errors[method] = judged_deviations(result.responses, rerun.responses)
        trust = assess(package, changed, result, companions=companions, tail=tail,
                       extrapolated=extrapolated, band=band)
        estimates[method] = {(r.case, r.group): r.estimate for r in trust.verdict_rows}
        verdicts[method] = trust.verdict
    return [
        CaseRow(
            model=model.name, change=change, n_modes=n, n_rigid=package.n_rigid,
            load_case=case, group=group, floor=floor[(case, group)],
            same_truncation=same[(case, group)],
            error={m: e[(case, group)] for m, e in errors.items()},
            estimate={m: e.get((case, group), np.nan) for m, e in estimates.items()},
            verdict=verdicts,
        )
        for case, group in floor
    ]


def worst(rows: Sequence[CaseRow], value: Callable[[CaseRow], float]) -> float:
    """The largest finite ``value`` over ``rows`` (NaN if none)."""
    values = [v for v in map(value, rows) if np.isfinite(v)]
    return max(values) if values else float("nan")


@dataclass(frozen=True, kw_only=True)
class Checks(Value):
    """The case set's criteria (docs/accuracy.md), counted over rows.

    Attributes
    ----------
    rows : int
        Case rows (change, truncation, load case, group) judged.
    judged : int
        Rows times methods with a trust estimate (not "unknown").
    above_floor : list of CaseRow
        Rows where ``method``'s error exceeds the floor.
    above_half_floor : list of CaseRow
        Rows where it exceeds half the floor (judged where the package has residual
        flexibility, which every case set package has).
    optimistic : list of (CaseRow, str)
        Rows and methods whose trust estimate is below the true error.
    beyond_three : list of (CaseRow, str)
        Rows and methods whose estimate exceeds 3 times a true error above 1 %.
    optimistic_verdicts : list of (CaseRow, str, str)
        Cases (their worst row) and methods whose verdict is better than the verdict of the
        true error (the largest over the case's rows), with that true verdict.
    """

    method: str
    rows: int
    judged: int
    above_floor: list[CaseRow]
    above_half_floor: list[CaseRow]
    optimistic: list[tuple[CaseRow, str]]
    beyond_three: list[tuple[CaseRow, str]]
    optimistic_verdicts: list[tuple[CaseRow, str, str]]


def check(rows: Sequence[CaseRow], method: str = "enriched-residual-2") -> Checks:
    """Count the rows where ``method`` or the trust estimates miss the criteria."""
    above = [r for r in rows if r.error[method] > r.floor]
    half = [r for r in rows if r.error[method] > r.floor / 2]
    optimistic, beyond = [], []
    judged = 0
    for r in rows:
        for m, e in r.error.items():
            estimate = r.estimate.get(m, np.nan)
            if not np.isfinite(estimate):
                continue
            judged += 1
            if estimate < e:
                optimistic.append((r, m))
            if e > 0.01 and estimate > 3 * e:
                beyond.append((r, m))
    cases: dict[tuple[str, str, int], list[CaseRow]] = {}
    for r in rows:
        cases.setdefault((r.model, r.change, r.n_modes), []).append(r)
    rank = {"good": 0, "fair": 1, "poor": 2}
    verdicts = []
    for rs in cases.values():
        for m, given in rs[0].verdict.items():
            if given not in rank:
                continue
            worst_row = rs[int(np.argmax([r.error[m] for r in rs]))]
            true = worst_row.error[m]
            deserved = "good" if true <= GOOD else "fair" if true <= FAIR else "poor"
            if rank[given] < rank[deserved]:
                verdicts.append((worst_row, m, deserved))
    return Checks(method=method, rows=len(rows), judged=judged, above_floor=above,
                  above_half_floor=half, optimistic=optimistic, beyond_three=beyond,
                  optimistic_verdicts=verdicts)


SAME_TRUNCATION = "same-truncation re-run"
"""The changed system's CLA truncated like the package, in :func:`reach`."""

BEST_METHOD = "best method per row"
"""The smallest error of the methods on each row, chosen knowing the re-run, in :func:`reach`."""


@dataclass(frozen=True, kw_only=True)
class Reach(Value):
    """Rows each answer leaves above the floor and above half of it.

    Attributes
    ----------
    rows : int
        Case rows judged.
    above_floor, above_half_floor : mapping of str to int
        By answer: every method of the rows, the changed system's same-truncation re-run
        (:data:`SAME_TRUNCATION`) and the best of the methods on each row
        (:data:`BEST_METHOD`).

    Notes
    -----
    The best method per row is chosen knowing the true error, which no automatic choice can
    know: its counts bound from below what ``auto``, or any choice among these methods made
    from the package and the component alone, can reach on the case set. A row it leaves
    above the floor needs a method that none of these is.
    """

    rows: int
    above_floor: Mapping[str, int]
    above_half_floor: Mapping[str, int]


def reach(rows: Sequence[CaseRow]) -> Reach:
    """Count, for each answer of :class:`Reach`, the rows above the floor and half of it."""
    methods = list(dict.fromkeys(m for r in rows for m in r.error))
    answers: dict[str, Callable[[CaseRow], float]] = {
        **{m: (lambda r, m=m: r.error.get(m, np.inf)) for m in methods},
        SAME_TRUNCATION: lambda r: r.same_truncation,
        BEST_METHOD: lambda r: min(r.error.values(), default=np.inf),
    }
    return Reach(
        rows=len(rows),
        above_floor={a: sum(error(r) > r.floor for r in rows) for a, error in answers.items()},
        above_half_floor={a: sum(error(r) > r.floor / 2 for r in rows)
                          for a, error in answers.items()},
    )
