"""Tables and figures of a reanalysis study (:mod:`recla.studies.study`), shared by the demos."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from recla.report.figures import error_figure, history_figure, save_figure, trust_figure
from recla.report.tables import table
from recla.studies.study import Scenario, Study

LABELS = {
    "reference": "CLA, re-run, all modes",
    "same_truncation": "CLA, re-run, same modes",
    "projection": "mode projection (Eq. 12)",
    "conversion": "conversion (Eq. 33)",
    "residual": "residual flexibility (Eq. 8)",
    "residual-guyan": "residual flexibility, Guyan (Eq. 34)",
    "residual-vectors": "residual vectors (Eq. 8 + residual mass)",
    "enriched": "enriched (component modes)",
    "enriched-residual": "enriched + residual vectors",
    "enriched-residual-2": "enriched + both blocks of residual vectors (auto)",
    "auto": "auto",
}
"""Legend labels of the histories and methods."""


def pct_diff(value: float, paper: float, digits: int = 3) -> str:
    """``100 (value - paper) / paper`` with a sign, or "-" where the paper's value is 0."""
    return "-" if paper == 0 else f"{100 * (value - paper) / paper:+.{digits}f}"


ACCURACY_LEGEND = (
    "Per output: `max_dev` and `peak_err` as fractions of the output's own peak, against the "
    "all-mode re-run (all) and the same-truncation re-run (same), and the floor, the original "
    "CLA truncated against its all-mode run. Per method and truncation: the trust estimate "
    "and the error it estimates, `max_dev` over the whole groups the verdict reads, each as "
    "a fraction of its group's peak (docs/trust.md). One output's own `max_dev` can exceed "
    "the estimate where its peak is small beside its group's: compare the estimate with the "
    "true error beside it.\n\n"
)
"""What the columns of :func:`accuracy_table` measure, printed above it."""


def accuracy_table(study: Study, scenario: Scenario) -> str:
    """max_dev and peak_err per truncation, method and output, against both references, with
    the truncation floor, the trust estimate and verdict, and the true error the estimate
    estimates (:data:`ACCURACY_LEGEND`)."""
    rows = []
    for n in scenario.elastic_cases:
        truncation = study.truncations[n]
        for method in scenario.methods:
            trust = truncation.trust[method]
            for output in scenario.outputs:
                everything = truncation.metric(method, output, "all_modes")
                same = truncation.metric(method, output, "same_truncation")
                rows.append([f"{scenario.n_rigid}+{n}", method, output,
                             everything.max_dev, everything.peak_err, same.max_dev,
                             truncation.floor[output], trust.estimate,
                             truncation.true_error[method], trust.verdict])
    headers = ["modes", "method", "output", "max_dev (all)", "peak_err (all)",
               "max_dev (same)", "floor", "trust estimate", "true error (groups)", "verdict"]
    return ACCURACY_LEGEND + table(headers, rows, ".4f")


def frequency_table(study: Study, scenario: Scenario) -> str:
    """Elastic frequencies of each reduced changed system: error against the re-run's, %."""
    rows = []
    for n in scenario.elastic_cases:
        errors = study.truncations[n].frequency_error_pct
        for k in range(n):
            rows.append([f"{scenario.n_rigid}+{n}", scenario.n_rigid + k + 1,
                         float(study.changed_system_hz[scenario.n_rigid + k]),
                         *(errors[m][k] for m in scenario.methods)])
    headers = ["modes", "mode", "re-run Hz", *(f"{m} %" for m in scenario.methods)]
    return table(headers, rows, ".3f")


def history_figures(
    study: Study,
    scenario: Scenario,
    out: Path,
    names: Sequence[str],
    ylabels: Mapping[str, str],
    title: str,
    methods: Sequence[str] | None = None,
) -> list[Path]:
    """One figure per truncation: the methods' histories overlaid on the re-run's."""
    written = []
    for n, name in zip(scenario.elastic_cases, names, strict=True):
        h = study.truncations[n].histories
        panels = []
        for output, ylabel in ylabels.items():
            series = {LABELS["reference"]: study.reference[output]}
            for key in (*(methods or scenario.methods), "same_truncation"):
                series[LABELS[key]] = h[key][output]
            panels.append((ylabel, series))
        path = out / f"{name}.png"
        save_figure(history_figure(study.time, panels,
                                   f"{title}: {scenario.n_rigid} rigid + {n} elastic modes"),
                    path)
        written.append(path)
    return written


def sweep_figures(study: Study, scenario: Scenario, out: Path, output: str, what: str,
                  title: str) -> list[Path]:
    """Error against retained modes (``error_vs_modes.png``) and the trust indicator against
    the true error (``trust.png``)."""
    sweep = study.sweep
    if sweep is None:
        return []
    errors = {LABELS[m]: sweep.error(output, m, False) for m in scenario.methods}
    variants = ({LABELS[m]: sweep.error(output, m, True) for m in scenario.methods}
                if sweep.static_modes else {})
    fig = error_figure(np.asarray(sweep.elastic_modes), errors,
                       "elastic system modes kept in the original CLA",
                       f"{what} max_dev vs full re-run", title, variants,
                       f"+ {sweep.static_modes} static modes")
    paths = [out / "error_vs_modes.png", out / "trust.png"]
    save_figure(fig, paths[0])
    points = {LABELS[m]: (np.asarray(sweep.trust_true_error[m]),
                          np.asarray(sweep.trust_estimate[m]))
              for m in sweep.trust_estimate}
    save_figure(trust_figure(points, f"{title}: trust indicator"), paths[1])
    return paths
