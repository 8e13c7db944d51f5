"""Tables of the accuracy case set (:mod:`recla.studies.accuracy`), for docs and the demos."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from recla.report.loads import number
from recla.report.tables import table
from recla.studies.accuracy import (
    BEST_METHOD,
    SAME_TRUNCATION,
    CaseRow,
    Checks,
    ModelCases,
    Progress,
    check,
    reach,
    run_cases,
)

SHORT = {
    "projection": "MP",
    "conversion": "CONV",
    "residual": "Eq. 8",
    "residual-guyan": "Eq. 34",
    "residual-vectors": "RV",
    "enriched": "ENR",
    "enriched-residual": "ENR+RV",
    "enriched-residual-2": "ENR+RV2 (auto)",
}
"""Column names of the methods."""

Group = tuple[str, str, int, str]

CSV_HEADER = ("model", "change", "modes", "n_modes", "load_case", "group", "floor",
              "same_truncation", "method", "error", "estimate", "verdict")
"""Columns of ``case_set.csv``: one line per case row and method."""


def _groups(rows: Sequence[CaseRow]) -> dict[Group, list[CaseRow]]:
    """Rows by (model, change, modes, response group), over the load cases."""
    out: dict[Group, list[CaseRow]] = defaultdict(list)
    for r in rows:
        out[(r.model, r.change, r.n_modes, r.group)].append(r)
    return out


def _worst(rows: Sequence[CaseRow], value: Callable[[CaseRow], float]) -> float:
    values = [v for v in map(value, rows) if np.isfinite(v)]
    return max(values) if values else float("nan")


def _error(method: str) -> Callable[[CaseRow], float]:
    return lambda r: r.error.get(method, np.nan)


def _estimate(method: str) -> Callable[[CaseRow], float]:
    return lambda r: r.estimate.get(method, np.nan)


def _to_floor(method: str) -> Callable[[CaseRow], float]:
    return lambda r: r.error[method] / r.floor if r.floor else np.inf


def error_table(rows: Sequence[CaseRow], methods: Sequence[str]) -> str:
    """Per change, truncation and group: the floor, the same-truncation re-run and every
    method's ``max_dev`` against the all-mode re-run, each the largest over the load cases;
    last, the best method's largest ratio to the floor over the load cases."""
    body = []
    for (_, change, _, group), rs in _groups(rows).items():
        body.append([change, rs[0].label, group.removeprefix("recovery/"),
                     _worst(rs, lambda r: r.floor), _worst(rs, lambda r: r.same_truncation),
                     *(_worst(rs, _error(m)) for m in methods),
                     _worst(rs, _to_floor(methods[-1]))])
    last = SHORT.get(methods[-1], methods[-1])
    headers = ["change", "modes", "group", "floor", "same trunc.",
               *(SHORT.get(m, m) for m in methods), f"{last} / floor"]
    return table(headers, body, ".3g")


def trust_table(rows: Sequence[CaseRow], methods: Sequence[str]) -> str:
    """Per change and truncation, each method's trust estimate over its true error:
    the smallest ratio over load cases and groups (below 1 is optimistic) and, after the
    slash, the largest where the true error exceeds 1 % ("-" if it never does)."""
    by_case: dict[tuple[str, str, int], list[CaseRow]] = defaultdict(list)
    for r in rows:
        by_case[(r.model, r.change, r.n_modes)].append(r)
    body = []
    for (_, change, _), rs in by_case.items():
        cells = []
        for m in methods:
            ratios = [(r.estimate[m] / r.error[m], r.error[m]) for r in rs
                      if np.isfinite(r.estimate.get(m, np.nan)) and r.error.get(m, 0) > 0]
            if not ratios:
                cells.append("unknown")
                continue
            low = min(q for q, _ in ratios)
            big = [q for q, e in ratios if e > 0.01]
            cells.append(f"{low:.2f} / {max(big):.2f}" if big else f"{low:.2f} / -")
        true = _worst(rs, _error(methods[-1]))
        est = _worst(rs, _estimate(methods[-1]))
        body.append([change, rs[0].label, true, est, *cells])
    last = SHORT.get(methods[-1], methods[-1])
    headers = ["change", "modes", f"{last} true", f"{last} estimate",
               *(SHORT.get(m, m) for m in methods)]
    return table(headers, body, ".3g")


def reach_table(rows: Sequence[CaseRow], methods: Sequence[str]) -> str:
    """Per response group and over all: the rows each method, the same-truncation re-run and
    the best method per row (chosen knowing the re-run, :func:`recla.studies.accuracy.reach`)
    leave above the floor, and after the slash above half of it."""
    by_group: dict[str, list[CaseRow]] = defaultdict(list)
    for r in rows:
        by_group[r.group.removeprefix("recovery/")].append(r)
    answers = [*methods, SAME_TRUNCATION, BEST_METHOD]
    body = []
    for group, rs in [*sorted(by_group.items()), ("all", list(rows))]:
        counts = reach(rs)
        body.append([group, counts.rows,
                     *(f"{counts.above_floor.get(a, 0)} / {counts.above_half_floor.get(a, 0)}"
                       for a in answers)])
    headers = ["group", "rows", *(SHORT.get(a, a) for a in answers)]
    return table(headers, body, ".3g")


def checks_text(checks: Checks) -> str:
    """The criteria, counted."""
    lines = [
        f"- {checks.rows} load case x group rows; {checks.method} above the floor in "
        f"{len(checks.above_floor)}, above half the floor in {len(checks.above_half_floor)}",
        f"- trust estimates below the true error: {len(checks.optimistic)} of {checks.judged} "
        f"(rows x methods with an estimate); more than 3 times a true error above 1 %: "
        f"{len(checks.beyond_three)}",
        f"- verdicts better than the true error's: {len(checks.optimistic_verdicts)}",
    ]
    for r, m, deserved in checks.optimistic_verdicts:
        lines.append(f"  - optimistic verdict: {r.model} {r.change} {r.label} {m}: "
                     f"{r.verdict[m]}, true error {r.error[m]:.3g} ({deserved})")
    for r, m in checks.optimistic[:20]:
        lines.append(f"  - optimistic: {r.model} {r.change} {r.label} {r.load_case} {r.group} "
                     f"{m}: estimate {r.estimate[m]:.3g}, true {r.error[m]:.3g}")
    return "\n".join(lines) + "\n"


def report(rows: Sequence[CaseRow], methods: Sequence[str]) -> str:
    """Both tables and the criteria, for one model."""
    return (f"### Errors (max_dev against the all-mode re-run)\n\n{error_table(rows, methods)}\n"
            f"### Rows above the floor / above half of it\n\n{reach_table(rows, methods)}\n"
            f"### Trust estimate / true error\n\n{trust_table(rows, methods)}\n"
            f"### Criteria\n\n{checks_text(check(rows, methods[-1]))}")


def case_set_text(model: ModelCases, progress: Progress | None = None) -> str:
    """Run ``model``'s cases and return ``case_set.md``."""
    rows = run_cases(model, progress)
    return (f"# Accuracy case set: {model.name} (docs/accuracy.md)\n\n"
            + report(rows, list(model.methods)))


def csv_rows(rows: Sequence[CaseRow]) -> list[list[str]]:
    """The lines of ``case_set.csv`` (:data:`CSV_HEADER`): each row's floor, same-truncation
    error, and every method's error, trust estimate ("" where there is none) and the case's
    verdict, in full precision."""
    return [
        [r.model, r.change, r.label, str(r.n_modes), r.load_case, r.group, number(r.floor),
         number(r.same_truncation), method, number(error),
         number(r.estimate.get(method, np.nan)), r.verdict.get(method, "")]
        for r in rows for method, error in r.error.items()
    ]


def criteria(rows: Sequence[CaseRow], method: str) -> dict[str, Any]:
    """The criteria of docs/accuracy.md counted (``summary.json``): rows, ``method``'s rows
    above the floor and half of it, its largest ratio to the floor, trust estimates formed,
    below the true error and beyond 3 times one above 1 %, and optimistic verdicts; and the
    rows the best method per row leaves above the floor and half of it, the bound on any
    choice among the methods (:func:`recla.studies.accuracy.reach`)."""
    checks = check(rows, method)
    bound = reach(rows)
    return {
        "method": method,
        "rows": checks.rows,
        "above_floor": len(checks.above_floor),
        "above_half_floor": len(checks.above_half_floor),
        "best_method_above_floor": bound.above_floor[BEST_METHOD],
        "best_method_above_half_floor": bound.above_half_floor[BEST_METHOD],
        "worst_to_floor": _worst(rows, _to_floor(method)),
        "estimates": checks.judged,
        "optimistic_estimates": len(checks.optimistic),
        "beyond_three": len(checks.beyond_three),
        "optimistic_verdicts": len(checks.optimistic_verdicts),
    }


def criteria_line(counts: dict[str, Any]) -> str:
    """:func:`criteria` in one line."""
    return (f"{counts['rows']} rows; {counts['method']} above the floor in "
            f"{counts['above_floor']} (at most {counts['worst_to_floor']:.3g} x), above half "
            f"of it in {counts['above_half_floor']} (the best method per row: "
            f"{counts['best_method_above_floor']} and "
            f"{counts['best_method_above_half_floor']}); trust estimates below the true error in "
            f"{counts['optimistic_estimates']} of {counts['estimates']}; optimistic verdicts "
            f"{counts['optimistic_verdicts']}")
