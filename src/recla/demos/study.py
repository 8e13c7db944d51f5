"""A reanalysis study: every method at a few truncations, a sweep, and the trust indicator.

Both demonstrations are the same experiment on different models (a :class:`Scenario`):

1. full CLAs of the original and the changed system (every mode): the reference, and the
   original CLA's own converged response;
2. for each truncation of the paper (``n_rigid`` + ``n_elastic`` modes): the vendor's
   truncated CLA with its residual flexibility, every method of
   :data:`recla.reanalysis.METHODS`, and each method's error against the all-mode re-run and
   against a re-run with the same truncation; the truncation floor (the original CLA's own
   error); the reduced frequencies' errors; the trust indicator;
3. a sweep of the number of retained modes (whole clusters only), with and without the static
   modes, from the complete package (:func:`recla.cla.truncated` sums the residual flexibility
   of the dropped modes exactly).

Everything is computed in memory and returned as plain data; the demonstrations' report
modules write it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cla import ClaPackage, run_cla, truncated
from recla.coupling import MainStructure
from recla.craig_bampton import CraigBampton
from recla.metrics import compare, frequency_error_pct, max_dev, peak_err
from recla.modal import splits_cluster
from recla.reanalysis import METHODS, Reanalysis, reanalyze
from recla.trust import assess, companion_results, judged_groups

Progress = Callable[[str], None]

Output = tuple[str, str, int]
"""An output history: ``(load case, recovery matrix name, row)``."""


@dataclass(frozen=True, eq=False)
class Scenario:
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
    methods : tuple of str
        The reanalysis methods to run.
    sweep_elastic : tuple of int, optional
        Elastic-mode counts to sweep (whole clusters only are used); all by default.
    """

    main: MainStructure
    original: CraigBampton
    changed: CraigBampton
    n_rigid: int
    elastic_cases: tuple[int, ...]
    outputs: Mapping[str, Output]
    methods: tuple[str, ...] = tuple(METHODS)
    sweep_elastic: tuple[int, ...] = ()


@dataclass(frozen=True, eq=False)
class Study:
    """Every number and history of a study (see the module notes).

    Attributes
    ----------
    component_hz, changed_component_hz : ndarray
        Fixed-interface modes before and after the change.
    system_hz, changed_system_hz : ndarray
        Every finite system mode before and after the change.
    time : ndarray
        Sample times of the first load case of an output.
    reference : dict of str to ndarray
        Output histories of the full re-run CLA.
    truncations : dict of int to dict
        Per elastic-mode count: ``histories`` (per method and ``same_truncation``),
        ``metrics`` (rows of ``summary.json``'s ``cases``), ``floor``,
        ``frequency_error_pct`` and ``trust`` (per method).
    sweep : dict
        ``elastic_modes``, ``static_modes`` and, per output, ``<output>_max_dev`` by method
        (``"<method>"`` and ``"<method>+static"``), and ``trust``: per method the estimate and
        the true error (physical groups) at each count.
    """

    component_hz: NDArray[np.float64]
    changed_component_hz: NDArray[np.float64]
    system_hz: NDArray[np.float64]
    changed_system_hz: NDArray[np.float64]
    time: NDArray[np.float64]
    reference: dict[str, NDArray[np.float64]]
    truncations: dict[int, dict[str, Any]] = field(default_factory=dict)
    sweep: dict[str, Any] = field(default_factory=dict)


def history(result: Any, output: Output) -> NDArray[np.float64]:
    """One output history of a package or a reanalysis result."""
    case, name, row = output
    return np.asarray(result.responses[case].recovered[name][row])


def _histories(result: Any, outputs: Mapping[str, Output]) -> dict[str, NDArray[np.float64]]:
    return {name: history(result, out) for name, out in outputs.items()}


def true_error(result: Reanalysis, reference: ClaPackage) -> float:
    """Largest ``max_dev`` over the groups the trust verdict reads (:func:`judged_groups`)."""
    rows = compare(result.responses, reference.responses)
    judged = judged_groups(r.group for r in rows)
    return max((r.max_dev for r in rows if r.group in judged), default=float("nan"))


def _assess_all(
    package: ClaPackage, scenario: Scenario, results: Mapping[str, Reanalysis]
) -> dict[str, dict[str, Any]]:
    companions = companion_results(package, scenario.changed)
    out = {}
    for method, result in results.items():
        trust = assess(package, scenario.changed, result, companions=companions)
        out[method] = {"estimate": trust.estimate, "verdict": trust.verdict}
    return out


def truncation_study(
    scenario: Scenario,
    n_elastic: int,
    reference: dict[str, NDArray[np.float64]],
    original_all: dict[str, NDArray[np.float64]],
    rerun: ClaPackage,
) -> dict[str, Any]:
    """One truncation: every method against the all-mode and the same-truncation re-runs."""
    n_j = scenario.n_rigid + n_elastic
    main, outputs = scenario.main, scenario.outputs
    package = run_cla(main, scenario.original, n_modes=n_j, residual=True)
    same = _histories(run_cla(main, scenario.changed, n_modes=n_j), outputs)
    histories: dict[str, dict[str, NDArray[np.float64]]] = {"same_truncation": same}
    metrics: list[dict[str, Any]] = []
    frequency_error: dict[str, list[float]] = {}
    results: dict[str, Reanalysis] = {}
    for method in scenario.methods:
        result = reanalyze(package, scenario.changed, method=method)
        results[method] = result
        histories[method] = _histories(result, outputs)
        n_f = min(n_j, result.frequency_hz.size)
        frequency_error[method] = frequency_error_pct(
            result.frequency_hz[:n_f], rerun.frequency_hz[:n_f]
        )[scenario.n_rigid :].tolist()
        for output in outputs:
            for ref_name, ref in (("all_modes", reference), ("same_truncation", same)):
                y = histories[method][output]
                metrics.append(
                    {
                        "rigid_modes": scenario.n_rigid,
                        "elastic_modes": n_elastic,
                        "method": method,
                        "output": output,
                        "reference": ref_name,
                        "max_dev": max_dev(y, ref[output]),
                        "peak_err": peak_err(y, ref[output]),
                    }
                )
    floor = {o: max_dev(_histories(package, outputs)[o], original_all[o]) for o in outputs}
    return {
        "package": package,
        "histories": histories,
        "metrics": metrics,
        "floor": floor,
        "frequency_error_pct": frequency_error,
        "trust": _assess_all(package, scenario, results),
        "true_error": {m: true_error(r, rerun) for m, r in results.items()},
    }


def sweep_counts(full: ClaPackage, n_rigid: int, wanted: Sequence[int] = ()) -> list[int]:
    """Elastic-mode counts that keep whole clusters (of ``wanted``, or every count)."""
    n_max = full.frequency_hz.size - n_rigid
    counts = wanted or range(1, n_max + 1)
    return [int(n) for n in counts
            if 1 <= n <= n_max and not splits_cluster(full.omega, n_rigid + int(n))]


def sweep(
    scenario: Scenario, full: ClaPackage, rerun: ClaPackage, progress: Progress
) -> dict[str, Any]:
    """Output ``max_dev`` and the trust indicator against the number of elastic modes kept."""
    counts = sweep_counts(full, scenario.n_rigid, scenario.sweep_elastic)
    reference = _histories(rerun, scenario.outputs)
    errors: dict[str, dict[str, list[float]]] = {
        output: {f"{m}{suffix}": [] for suffix in ("", "+static") for m in scenario.methods}
        for output in scenario.outputs
    }
    trust: dict[str, dict[str, list[float]]] = {
        m: {"estimate": [], "true_error": []} for m in scenario.methods
    }
    for n_elastic in counts:
        progress(f"sweep: {n_elastic} of {counts[-1]} elastic modes")
        for static, suffix in ((False, ""), (True, "+static")):
            package = truncated(full, scenario.n_rigid + n_elastic, static=static, residual=True)
            results = {m: reanalyze(package, scenario.changed, method=m)
                       for m in scenario.methods}
            for method, result in results.items():
                for output, out in scenario.outputs.items():
                    y = history(result, out)
                    errors[output][f"{method}{suffix}"].append(max_dev(y, reference[output]))
            if static:
                continue
            for method, values in _assess_all(package, scenario, results).items():
                trust[method]["estimate"].append(values["estimate"])
                trust[method]["true_error"].append(true_error(results[method], rerun))
    return {
        "elastic_modes": counts,
        "static_modes": full.n_static,
        **{f"{output}_max_dev": e for output, e in errors.items()},
        "trust": trust,
    }


def run_study(
    scenario: Scenario, with_sweep: bool = True, progress: Progress | None = None
) -> Study:
    """Run the whole study in memory (see the module notes)."""
    progress = progress or (lambda message: None)
    progress("full CLAs of the original and the changed system (every mode)")
    full = run_cla(scenario.main, scenario.original, residual=True)
    rerun = run_cla(scenario.main, scenario.changed)
    reference = _histories(rerun, scenario.outputs)
    first_case = next(iter(scenario.outputs.values()))[0]
    study = Study(
        scenario.original.frequency_hz,
        scenario.changed.frequency_hz,
        full.frequency_hz,
        rerun.frequency_hz,
        scenario.main.loads[first_case].time,
        reference,
    )
    original_all = _histories(full, scenario.outputs)
    for n_elastic in scenario.elastic_cases:
        progress(f"CLA with {scenario.n_rigid} rigid + {n_elastic} elastic modes; "
                 f"{len(scenario.methods)} methods")
        study.truncations[n_elastic] = truncation_study(
            scenario, n_elastic, reference, original_all, rerun
        )
    if with_sweep:
        study.sweep.update(sweep(scenario, full, rerun, progress))
    return study


def cases(study: Study, elastic_cases: Sequence[int]) -> list[dict[str, Any]]:
    """The rows of ``summary.json``'s ``cases``."""
    return [row for n in elastic_cases for row in study.truncations[n]["metrics"]]
