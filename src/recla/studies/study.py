"""A reanalysis study: every method at a few truncations, a sweep, and the trust indicator.

Both demonstrations are the same experiment on different models (a :class:`Scenario`):

1. full CLAs of the original and the changed system (every mode): the reference, and the
   original CLA's own converged response;
2. for each truncation of the paper (``n_rigid`` + ``n_elastic`` modes): the vendor's
   truncated CLA with its residual flexibility, every method of
   :data:`recla.reanalysis.methods.METHODS`, and each method's error against the all-mode
   re-run and against a re-run with the same truncation; the truncation floor (the original
   CLA's own error); the reduced frequencies' errors; the trust indicator
   (:class:`TruncationResult`);
3. a sweep of the number of retained modes (whole clusters only), with and without the static
   modes, from the complete package (:func:`recla.cla.package.truncated` sums the residual
   flexibility of the dropped modes exactly) (:class:`SweepResult`).

Everything is computed in memory and returned as typed values; the demonstrations' report
modules write them, and ``as_dict`` gives each its ``summary.json`` form.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from recla.cla.coupling import MainStructure
from recla.cla.package import ClaPackage, run_cla, truncated
from recla.cms.component import CraigBampton
from recla.dynamics.modal import splits_cluster
from recla.progress import Progress, track
from recla.reanalysis.convergence import coarser_truncation, octave_tail
from recla.reanalysis.extrapolation import extrapolation
from recla.reanalysis.methods import METHODS, Method
from recla.reanalysis.solve import Reanalysis, reanalyze
from recla.reanalysis.trust import assess, companion_results, residual_band
from recla.reanalysis.verdict import Verdict, judged_groups
from recla.results.compare import compare, frequency_error_pct, max_dev, peak_err
from recla.values import Value

STUDY_METHODS: tuple[Method, ...] = tuple(m for m in METHODS if m != "auto")
"""The methods a study runs: all but ``auto``, which repeats one of them."""

Output = tuple[str, str, int]
"""An output history: ``(load case, recovery matrix name, row)``."""

Reference = Literal["all_modes", "same_truncation"]
"""Which re-run CLA a metric compares with: every mode, or the same truncation."""

Histories = Mapping[str, NDArray[np.float64]]
"""Output histories by output name."""


@dataclass(frozen=True, eq=False, kw_only=True)
class Scenario(Value):
    """One demonstration's models and choices.

    Attributes
    ----------
    main : MainStructure
        The launch vehicle with its load cases.
    original, changed : CraigBampton
        The component before and after the change (already paired, if it needs pairing).
    n_rigid : int
        Rigid-body modes of the system.
    elastic_cases : tuple of int
        Elastic modes kept in the paper's truncations.
    outputs : mapping of str to Output
        The histories the tables and figures show.
    methods : tuple of Method
        The reanalysis methods to run (by default every method but ``auto``, which repeats
        one of them and says which).
    sweep_elastic : tuple of int, optional
        Elastic-mode counts to sweep (whole clusters only are used); all by default.
    """

    main: MainStructure
    original: CraigBampton
    changed: CraigBampton
    n_rigid: int
    elastic_cases: tuple[int, ...]
    outputs: Mapping[str, Output]
    methods: tuple[Method, ...] = STUDY_METHODS
    sweep_elastic: tuple[int, ...] = ()


@dataclass(frozen=True, kw_only=True)
class MetricRow(Value):
    """One method's error on one output against one re-run (a row of ``cases``)."""

    rigid_modes: int
    elastic_modes: int
    method: Method
    output: str
    reference: Reference
    max_dev: float
    peak_err: float

    def as_dict(self) -> dict[str, Any]:
        """The row of ``summary.json``'s ``cases``."""
        return dict(self.__dict__)


@dataclass(frozen=True, kw_only=True)
class MethodTrust(Value):
    """The trust indicator of one method at one truncation."""

    estimate: float
    verdict: Verdict

    def as_dict(self) -> dict[str, Any]:
        """``{"estimate": ..., "verdict": ...}``."""
        return {"estimate": self.estimate, "verdict": self.verdict}


@dataclass(frozen=True, eq=False, kw_only=True)
class TruncationResult(Value):
    """Every method at one truncation of the original CLA.

    Attributes
    ----------
    n_elastic : int
        Elastic modes kept.
    package : ClaPackage
        The vendor's truncated CLA, with residual flexibility.
    histories : mapping of str to Histories
        Output histories by method, and the changed system's same-truncation re-run under
        ``"same_truncation"``.
    metrics : tuple of MetricRow
        Every method, output and reference.
    floor : mapping of str to float
        Per output, the original CLA's own truncation error (``max_dev`` against its
        all-mode CLA).
    frequency_error_pct : mapping of Method to tuple of float
        Elastic frequencies of each reduced changed system against the re-run's, %.
    trust : mapping of Method to MethodTrust
    true_error : mapping of Method to float
        The error the trust indicator estimates: ``max_dev`` over the judged groups against
        the all-mode re-run.
    """

    n_elastic: int
    package: ClaPackage
    histories: Mapping[str, Histories]
    metrics: tuple[MetricRow, ...]
    floor: Mapping[str, float]
    frequency_error_pct: Mapping[Method, tuple[float, ...]]
    trust: Mapping[Method, MethodTrust]
    true_error: Mapping[Method, float]

    def metric(self, method: Method, output: str, reference: Reference) -> MetricRow:
        """The metric row of ``method`` on ``output`` against ``reference``."""
        for row in self.metrics:
            if (row.method, row.output, row.reference) == (method, output, reference):
                return row
        raise KeyError((method, output, reference))


@dataclass(frozen=True, kw_only=True)
class SweepResult(Value):
    """Output errors and the trust indicator against the number of elastic modes kept.

    Attributes
    ----------
    elastic_modes : tuple of int
        The counts swept.
    static_modes : int
        Static modes of the complete package (kept in the ``static=True`` series).
    errors : mapping of (output, method, static) to tuple of float
        ``max_dev`` against the all-mode re-run at each count.
    trust_estimate, trust_true_error : mapping of Method to tuple of float
        The trust estimate and the true error at each count (without static modes).
    """

    elastic_modes: tuple[int, ...]
    static_modes: int
    errors: Mapping[tuple[str, Method, bool], tuple[float, ...]]
    trust_estimate: Mapping[Method, tuple[float, ...]]
    trust_true_error: Mapping[Method, tuple[float, ...]]

    def error(self, output: str, method: Method, static: bool = False) -> NDArray[np.float64]:
        """``max_dev`` of ``method`` on ``output`` at each count."""
        return np.asarray(self.errors[(output, method, static)])

    def as_dict(self) -> dict[str, Any]:
        """``summary.json``'s ``sweep``: per output ``<output>_max_dev`` by ``"<method>"`` and
        ``"<method>+static"``, and ``trust`` per method."""
        out: dict[str, Any] = {
            "elastic_modes": list(self.elastic_modes),
            "static_modes": self.static_modes,
        }
        for (output, method, static), values in self.errors.items():
            key = f"{method}+static" if static else method
            out.setdefault(f"{output}_max_dev", {})[key] = list(values)
        out["trust"] = {
            m: {"estimate": list(self.trust_estimate[m]),
                "true_error": list(self.trust_true_error[m])}
            for m in self.trust_estimate
        }
        return out


@dataclass(frozen=True, eq=False, kw_only=True)
class Study(Value):
    """Every number and history of a study (see the module notes).

    Attributes
    ----------
    component_hz, changed_component_hz : ndarray
        Fixed-interface modes before and after the change.
    system_hz, changed_system_hz : ndarray
        Every finite system mode before and after the change.
    time : ndarray
        Sample times of the first load case of an output.
    reference : Histories
        Output histories of the full re-run CLA.
    truncations : mapping of int to TruncationResult
        By elastic-mode count.
    sweep : SweepResult or None
        The sweep, if it was run.
    rerun : ClaPackage or None
        The full re-run CLA of the changed system (the reference), with its responses.
    """

    component_hz: NDArray[np.float64]
    changed_component_hz: NDArray[np.float64]
    system_hz: NDArray[np.float64]
    changed_system_hz: NDArray[np.float64]
    time: NDArray[np.float64]
    reference: Histories
    truncations: Mapping[int, TruncationResult] = field(default_factory=dict)
    sweep: SweepResult | None = None
    rerun: ClaPackage | None = None

    def cases(self, elastic_cases: Sequence[int]) -> list[dict[str, Any]]:
        """The rows of ``summary.json``'s ``cases``."""
        return [row.as_dict() for n in elastic_cases for row in self.truncations[n].metrics]

    def per_truncation(self, name: str, elastic_cases: Sequence[int]) -> dict[str, Any]:
        """``{"<n>": ...}`` of one truncation attribute (``floor``, ``frequency_error_pct``,
        ``trust`` or ``true_error``), in ``summary.json``'s form."""
        out: dict[str, Any] = {}
        for n in elastic_cases:
            value = getattr(self.truncations[n], name)
            out[str(n)] = {
                k: v.as_dict() if isinstance(v, MethodTrust) else list(v)
                if isinstance(v, tuple) else v
                for k, v in value.items()
            }
        return out


def history(result: ClaPackage | Reanalysis, output: Output) -> NDArray[np.float64]:
    """One output history of a package or a reanalysis result."""
    case, name, row = output
    return np.asarray(result.responses[case].recovered[name][row])


def _histories(result: ClaPackage | Reanalysis, outputs: Mapping[str, Output]) -> Histories:
    return {name: history(result, out) for name, out in outputs.items()}


def true_error(result: Reanalysis, reference: ClaPackage) -> float:
    """Largest ``max_dev`` over the groups the trust verdict reads (:func:`judged_groups`)."""
    rows = compare(result.responses, reference.responses)
    judged = judged_groups(r.group for r in rows)
    return max((r.max_dev for r in rows if r.group in judged), default=float("nan"))


def _assess_all(
    package: ClaPackage, scenario: Scenario, results: Mapping[Method, Reanalysis]
) -> dict[Method, MethodTrust]:
    companions = companion_results(package, scenario.changed)
    tail = octave_tail(package)
    extrapolated = extrapolation(package)
    band = residual_band(package, coarser_truncation(package))
    out = {}
    for method, result in results.items():
        trust = assess(package, scenario.changed, result, companions=companions, tail=tail,
                       extrapolated=extrapolated, band=band)
        out[method] = MethodTrust(estimate=trust.estimate, verdict=trust.verdict)
    return out


def truncation_study(
    scenario: Scenario,
    n_elastic: int,
    reference: Histories,
    original_all: Histories,
    rerun: ClaPackage,
) -> TruncationResult:
    """One truncation: every method against the all-mode and the same-truncation re-runs."""
    n_j = scenario.n_rigid + n_elastic
    main, outputs = scenario.main, scenario.outputs
    package = run_cla(main, scenario.original, n_modes=n_j, residual=True)
    same = _histories(run_cla(main, scenario.changed, n_modes=n_j), outputs)
    histories: dict[str, Histories] = {"same_truncation": same}
    metrics: list[MetricRow] = []
    frequency_error: dict[Method, tuple[float, ...]] = {}
    results: dict[Method, Reanalysis] = {}
    references: dict[Reference, Histories] = {"all_modes": reference, "same_truncation": same}
    for method in scenario.methods:
        result = reanalyze(package, scenario.changed, method=method)
        results[method] = result
        histories[method] = _histories(result, outputs)
        n_f = min(n_j, result.frequency_hz.size)
        errors = frequency_error_pct(result.frequency_hz[:n_f], rerun.frequency_hz[:n_f])
        frequency_error[method] = tuple(float(e) for e in errors[scenario.n_rigid :])
        for output in outputs:
            y = histories[method][output]
            for ref_name, ref in references.items():
                metrics.append(
                    MetricRow(
                        rigid_modes=scenario.n_rigid,
                        elastic_modes=n_elastic,
                        method=method,
                        output=output,
                        reference=ref_name,
                        max_dev=max_dev(y, ref[output]),
                        peak_err=peak_err(y, ref[output]),
                    )
                )
    own = _histories(package, outputs)
    return TruncationResult(
        n_elastic=n_elastic,
        package=package,
        histories=histories,
        metrics=tuple(metrics),
        floor={o: max_dev(own[o], original_all[o]) for o in outputs},
        frequency_error_pct=frequency_error,
        trust=_assess_all(package, scenario, results),
        true_error={m: true_error(r, rerun) for m, r in results.items()},
    )


def sweep_counts(full: ClaPackage, n_rigid: int, wanted: Sequence[int] = ()) -> list[int]:
    """Elastic-mode counts that keep whole clusters (of ``wanted``, or every count)."""
    n_max = full.frequency_hz.size - n_rigid
    counts = wanted or range(1, n_max + 1)
    return [int(n) for n in counts
            if 1 <= n <= n_max and not splits_cluster(full.omega, n_rigid + int(n))]


def sweep(
    scenario: Scenario, full: ClaPackage, rerun: ClaPackage, progress: Progress
) -> SweepResult:
    """Output ``max_dev`` and the trust indicator against the number of elastic modes kept."""
    counts = sweep_counts(full, scenario.n_rigid, scenario.sweep_elastic)
    reference = _histories(rerun, scenario.outputs)
    errors: dict[tuple[str, Method, bool], list[float]] = {
        (output, m, static): []
        for output in scenario.outputs for static in (False, True) for m in scenario.methods
    }
    estimate: dict[Method, list[float]] = {m: [] for m in scenario.methods}
    actual: dict[Method, list[float]] = {m: [] for m in scenario.methods}
    for n_elastic in track(progress, counts, f"sweep over {len(counts)} truncations"):
        for static in (False, True):
            package = truncated(full, scenario.n_rigid + n_elastic, static=static, residual=True)
            results = {m: reanalyze(package, scenario.changed, method=m)
                       for m in scenario.methods}
            for method, result in results.items():
                for output, out in scenario.outputs.items():
                    y = history(result, out)
                    errors[(output, method, static)].append(max_dev(y, reference[output]))
            if static:
                continue
            for method, trust in _assess_all(package, scenario, results).items():
                estimate[method].append(trust.estimate)
                actual[method].append(true_error(results[method], rerun))
    return SweepResult(
        elastic_modes=tuple(counts),
        static_modes=full.n_static,
        errors={key: tuple(values) for key, values in errors.items()},
        trust_estimate={m: tuple(v) for m, v in estimate.items()},
        trust_true_error={m: tuple(v) for m, v in actual.items()},
    )


def run_study(
    scenario: Scenario, with_sweep: bool = True, progress: Progress | None = None
) -> Study:
    """Run the whole study in memory (see the module notes)."""
    progress = progress or (lambda message: None)
    progress("full CLAs of the original and the changed system (every mode)")
    full = run_cla(scenario.main, scenario.original, residual=True)
    rerun = run_cla(scenario.main, scenario.changed)
    reference = _histories(rerun, scenario.outputs)
    original_all = _histories(full, scenario.outputs)
    truncations: dict[int, TruncationResult] = {}
    cases = scenario.elastic_cases
    what = (f"CLAs with {scenario.n_rigid} rigid + {', '.join(map(str, cases))} elastic modes, "
            f"{len(scenario.methods)} methods each")
    for n_elastic in track(progress, cases, what):
        truncations[n_elastic] = truncation_study(
            scenario, n_elastic, reference, original_all, rerun
        )
    first_case = next(iter(scenario.outputs.values()))[0]
    return Study(
        component_hz=scenario.original.frequency_hz,
        changed_component_hz=scenario.changed.frequency_hz,
        system_hz=full.frequency_hz,
        changed_system_hz=rerun.frequency_hz,
        time=scenario.main.loads[first_case].time,
        reference=reference,
        truncations=truncations,
        sweep=sweep(scenario, full, rerun, progress) if with_sweep else None,
        rerun=rerun,
    )
