"""The trust estimate's terms per row, and what a rescaled truncation term could reach.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/trust_terms.py [--models sclv]
[--unforced [--band-forced]] [--plot PNG]``. It prints the table of docs/accuracy.md,
"What a rescaled truncation term could reach" (24 s for SC-LV on 2 cores, 2026-12-25).

The estimate is ``spread + T + rho T + tail + RESOLUTION``
(:class:`recla.reanalysis.verdict.TrustRow`). Write it ``spread + c T + tail + RESOLUTION``:
the extrapolation folded into a coefficient ``c = 1 + rho`` on the truncation term. For each
truncation, load case and response group, over every change of the case set, the benchmark
gives the interval of ``c`` that would put every estimate at or above its true error and
within 3 times a true error above 1 %, for ``auto``'s own rows and for the other methods'
(``lo > hi``: no coefficient does), beside the indicator's own ``c``. An interval that no
rule could meet shows that a criterion is out of reach of any rescaling of ``T``, whatever
it is read from. ``--plot`` draws the first model's accelerations
(docs/figures/sclv_trust_coefficients.png).

``--unforced --band-forced`` also tries a term for packages without the loads' residual
forces (docs/accuracy.md, "Packages without the residual forces"). The coarse companion's
missing residual force is ``X_n^T F`` plus the band's ``sum_band phi_c (phi^T F) / omega^2``,
and the band's part is in the package: ``U`` is how far the coarse companion moves when it is
given that part (:func:`band_forced_move`). The benchmark counts the estimates below their
true error and beyond 3 times it as they are, with ``U`` added, and with ``(1 + rho) U``.

``--own`` counts them as they are and as the least of the indicator's estimate and each
method's own, the method taken as its own companion (:func:`own_estimate`: no spread, the
truncation term from the method's own answer on the coarser package): docs/accuracy.md,
"What a rescaled truncation term could reach".
"""

from __future__ import annotations

import argparse
import warnings
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from recla.cla.package import ClaPackage, run_cla, truncated
from recla.cms.component import CraigBampton
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.reanalysis.convergence import coarser_truncation, octave_tail
from recla.reanalysis.solve import IndefiniteMassWarning, Reanalysis, reanalyze
from recla.reanalysis.spurious import SpuriousModeWarning
from recla.reanalysis.trust import assess, companion_results, residual_band
from recla.reanalysis.verdict import RESOLUTION
from recla.report.figures import save_figure
from recla.studies.accuracy import (
    ModelCases,
    case_package,
    judged_deviations,
    model_extrapolation,
)

MODELS: dict[str, Callable[[], ModelCases]] = {"beam": beam_cases, "sclv": sclv_cases,
                                        "real": real_cases}
COMPANION = "enriched-residual"
"""The trust indicator's companion on every package of the case set (each has residual
flexibility): ``auto``'s basis too until the second block of residual vectors (2026-12-25)."""


def coefficient_bounds(spread: float, T: float, tail: float, true: float
                       ) -> tuple[float, float]:
    """The interval of ``c`` with ``true <= spread + c T + tail + RESOLUTION``, and
    ``<= 3 true`` where ``true > 0.01`` (``(-inf, inf)`` when ``T`` is 0)."""
    base = spread + tail + RESOLUTION
    if T <= 0.0:
        return -np.inf, np.inf
    low = (true - base) / T
    high = (3 * true - base) / T if true > 0.01 else np.inf
    return low, high


def band_forced_move(package: ClaPackage, changed: CraigBampton, coarse: Reanalysis,
                     n_coarse: int) -> dict[tuple[str, str], float]:
    """``U`` per case and group: the ``max_dev`` of the coarse companion given the band's part
    of its residual force (the package's own ``X^T F`` taken as zero) from the coarse
    companion as the indicator runs it, unforced."""
    n_c = package.phi_component.shape[0]
    zero = package.with_(loads={name: load.with_(
        residual_force=np.zeros((n_c, load.modal_force.shape[1])))
        for name, load in package.loads.items()})
    partial = reanalyze(truncated(zero, n_coarse, residual=True), changed, method="auto")
    return judged_deviations(partial.responses, coarse.responses)


def own_estimate(package: ClaPackage, changed: CraigBampton, result: Reanalysis,
                 coarse: ClaPackage, tail: dict[tuple[str, str], float],
                 rho: dict[tuple[str, str], float], band: dict[tuple[str, str], float]) -> Any:
    """The indicator with the method as its own companion: no spread, and the truncation
    term read from the method's own answer on the coarser package."""
    mine = reanalyze(coarse, changed, method=result.method)
    return assess(package, changed, result, companions=(result, mine), tail=tail,
                  extrapolated=rho, band=band)


@dataclass(frozen=True, kw_only=True)
class Coefficients:
    """One truncation, load case and group of a model: the intervals of ``c`` that meet both
    trust criteria over its changes, and the indicator's own ``c`` (one per change)."""

    model: str
    n_modes: int
    case: str
    group: str
    auto: tuple[float, float]
    others: tuple[float, float]
    indicator: tuple[float, ...]


Counts = dict[tuple[str, str, str], int]


def model_coefficients(model: ModelCases, band_forced: bool, own: bool, counts: Counts
                       ) -> list[Coefficients]:
    """Every :class:`Coefficients` of ``model``'s case set; with ``band_forced``, also count
    into ``counts`` the estimates as they are, with ``U`` and with ``(1 + rho) U``; with
    ``own``, as they are and as the least of them and each method's own estimate."""
    full = run_cla(model.main, model.original, residual=True)
    bounds: dict[tuple[int, str, str, bool], list[tuple[float, float]]] = defaultdict(list)
    indicator: dict[tuple[int, str, str], set[float]] = defaultdict(set)
    for changed in model.changes.values():
        rerun = run_cla(model.main, changed)
        for n in model.n_modes:
            package = case_package(model, full, n)
            companions = companion_results(package, changed)
            tail = octave_tail(package)
            rho = model_extrapolation(model, package)
            n_coarse = coarser_truncation(package)
            band = residual_band(package, n_coarse)
            moved = (band_forced_move(package, changed, companions[1], n_coarse)
                     if band_forced and n_coarse and companions[1] is not None else {})
            coarse = truncated(package, n_coarse, residual=True) if own and n_coarse else None
            for method in model.methods:
                result = reanalyze(package, changed, method=method)
                true = judged_deviations(result.responses, rerun.responses)
                trust = assess(package, changed, result, companions=companions,
                               tail=tail, extrapolated=rho, band=band)
                alone = {} if coarse is None or method == COMPANION else {
                    (r.case, r.group): r.estimate for r in own_estimate(
                        package, changed, result, coarse, tail, rho, band).verdict_rows}
                for row in trust.verdict_rows:
                    where = (row.case, row.group)
                    e, factor = true[where], 1 + rho.get(where, 0.0)
                    bounds[(n, *where, method == COMPANION)].append(coefficient_bounds(
                        row.spread, row.truncation, row.tail, e))
                    indicator[(n, *where)].add(round(factor, 2))
                    if band_forced:
                        u = moved.get(where, 0.0)
                        for rule, estimate in (("as it is", row.estimate),
                                               ("+ U", row.estimate + u),
                                               ("+ (1 + rho) U", row.estimate + factor * u)):
                            counts[(model.name, rule, "below")] += estimate < e
                            counts[(model.name, rule, "beyond")] += e > 0.01 and estimate > 3 * e
                    if own:
                        least = min(row.estimate, alone.get(where, np.inf))
                        for rule, estimate in (("as it is", row.estimate),
                                               ("least with the method's own", least)):
                            counts[(model.name, rule, "below")] += estimate < e
                            counts[(model.name, rule, "beyond")] += e > 0.01 and estimate > 3 * e

    def interval(key: tuple[int, str, str, bool]) -> tuple[float, float]:
        return max(p[0] for p in bounds[key]), min(p[1] for p in bounds[key])

    return [Coefficients(model=model.name, n_modes=n, case=case, group=group,
                         auto=interval((n, case, group, True)),
                         others=interval((n, case, group, False)),
                         indicator=tuple(sorted(indicator[(n, case, group)])))
            for n, case, group in sorted(indicator)]


def table(rows: Sequence[Coefficients]) -> str:
    """The Markdown table of docs/accuracy.md, "What a rescaled truncation term could
    reach"."""
    def cell(low: float, high: float) -> str:
        return f"[{low:.2f}, {high:.2f}]" + (" none" if low > high else "")

    out = ["| model | modes | case | group | c for auto | c for the other methods | "
           "the indicator's c |", "| --- | --- | --- | --- | --- | --- | --- |"]
    out += [f"| {r.model} | {r.n_modes} | {r.case} | {r.group} | {cell(*r.auto)} | "
            f"{cell(*r.others)} | {', '.join(f'{c:.2f}' for c in r.indicator)} |"
            for r in rows]
    return "\n".join(out)


def figure(rows: Sequence[Coefficients], group: str) -> Any:
    """For each truncation and load case of ``group``: the interval of ``c`` that auto's
    rows need and the other methods' need, and the indicator's ``c``. Where the two
    intervals do not overlap, no rescaling of the truncation term meets both criteria."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    chosen = [r for r in rows if r.group == group]
    top = 1.15 * max(max(r.indicator) for r in chosen)
    fig = Figure(figsize=(1.1 * len(chosen) + 2.8, 3.6), layout="constrained")
    ax = fig.subplots()
    for k, r in enumerate(chosen):
        for offset, (low, high), colour in ((-0.12, r.auto, "C0"), (0.12, r.others, "C1")):
            if low > high:
                ax.plot(k + offset, max(low, 0.0), marker="x", color=colour, ms=9, mew=2)
            else:
                ax.plot([k + offset] * 2, [max(low, 0.0), min(high, top)], color=colour,
                        lw=6, solid_capstyle="butt")
        ax.plot([k] * len(r.indicator), r.indicator, "k_", ms=14, mew=2)
    ax.set_xticks(range(len(chosen)),
                  [f"{r.n_modes} modes\n{r.case}" for r in chosen])
    ax.set(ylim=(0.0, top), ylabel="coefficient c on the truncation term T",
           title=f"{chosen[0].model}, {group}: the c each criterion allows")
    ax.grid(True, axis="y", alpha=0.3)
    fig.legend([Line2D([], [], color="C0", lw=6), Line2D([], [], color="C1", lw=6),
                Line2D([], [], color="k", marker="x", ls=""),
                Line2D([], [], color="k", marker="_", ms=14, mew=2, ls="")],
               ["auto's rows", "the other methods' rows", "no c (the bounds cross)",
                "the indicator's c"], loc="outside right upper")
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=["sclv"])
    parser.add_argument("--unforced", action="store_true",
                        help="the packages without the loads' residual forces")
    parser.add_argument("--band-forced", action="store_true",
                        help="with --unforced, also count the estimates with the band's "
                             "residual-force term U added")
    parser.add_argument("--own", action="store_true",
                        help="also count the estimates taken as the least of the indicator's "
                             "and each method's own (the method as its own companion)")
    parser.add_argument("--plot", type=Path,
                        help="also draw the first model's accelerations (recovery/atm) here "
                             "(PNG)")
    args = parser.parse_args()
    if args.band_forced and not args.unforced:
        parser.error("--band-forced: needs --unforced (a forced package has its residual "
                     "forces)")
    counts: Counts = defaultdict(int)
    rows: list[Coefficients] = []
    for name in args.models:
        model = MODELS[name]().with_(residual_forces=not args.unforced)
        rows.extend(model_coefficients(model, args.band_forced, args.own, counts))
    print(table(rows))
    if counts:
        print("\n| model | estimate | below the true error | beyond 3 x a true error above 1 % |")
        print("| --- | --- | --- | --- |")
        for name, rule in sorted({(m, r) for m, r, _ in counts}):
            print(f"| {name} | {rule} | {counts[(name, rule, 'below')]} | "
                  f"{counts[(name, rule, 'beyond')]} |")
    if args.plot:
        first = [r for r in rows if r.model == rows[0].model]
        save_figure(figure(first, "recovery/atm"), args.plot)


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefiniteMassWarning)  # Eq. 8, expected
        warnings.simplefilter("ignore", SpuriousModeWarning)  # 5 + 40, docs/accuracy.md
        main()
