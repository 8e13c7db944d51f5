"""The trust estimate's terms per row, and what a rescaled truncation term could reach.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/trust_terms.py [--models sclv]
[--unforced]``. It prints the table of docs/accuracy.md, "What a rescaled truncation term
could reach" (24 s for SC-LV on 2 cores, 2026-12-25).

The estimate is ``spread + T + rho T + tail + RESOLUTION``
(:class:`recla.reanalysis.verdict.TrustRow`). Write it ``spread + c T + tail + RESOLUTION``:
the extrapolation folded into a coefficient ``c = 1 + rho`` on the truncation term. For each
truncation, load case and response group, over every change of the case set, the benchmark
gives the interval of ``c`` that would put every estimate at or above its true error and
within 3 times a true error above 1 %, for ``auto``'s own rows and for the other methods'
(``lo > hi``: no coefficient does), beside the indicator's own ``c``. An interval that no
rule could meet shows that a criterion is out of reach of any rescaling of ``T``, whatever
it is read from.

``--unforced --band-forced`` also tries a term for packages without the loads' residual
forces (docs/accuracy.md, "Packages without the residual forces"). The coarse companion's
missing residual force is ``X_n^T F`` plus the band's ``sum_band phi_c (phi^T F) / omega^2``,
and the band's part is in the package: ``U`` is how far the coarse companion moves when it is
given that part (:func:`band_forced_move`). The benchmark counts the estimates below their
true error and beyond 3 times it as they are, with ``U`` added, and with ``(1 + rho) U``.
"""

from __future__ import annotations

import argparse
import warnings
from collections import defaultdict
from collections.abc import Callable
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
from recla.studies.accuracy import case_package, judged_deviations, model_extrapolation

MODELS: dict[str, Callable[[], Any]] = {"beam": beam_cases, "sclv": sclv_cases,
                                        "real": real_cases}
AUTO = "enriched-residual"
"""What ``auto`` runs on every package of the case set (each has residual flexibility)."""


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=["sclv"])
    parser.add_argument("--unforced", action="store_true",
                        help="the packages without the loads' residual forces")
    parser.add_argument("--band-forced", action="store_true",
                        help="with --unforced, also count the estimates with the band's "
                             "residual-force term U added")
    args = parser.parse_args()
    if args.band_forced and not args.unforced:
        parser.error("--band-forced: needs --unforced (a forced package has its residual "
                     "forces)")
    counts: dict[tuple[str, str, str], int] = defaultdict(int)
    print("| model | modes | case | group | c for auto | c for the other methods | "
          "the indicator's c |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in args.models:
        model = MODELS[name]().with_(residual_forces=not args.unforced)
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
                         if args.band_forced and n_coarse and companions[1] is not None
                         else {})
                for method in model.methods:
                    result = reanalyze(package, changed, method=method)
                    true = judged_deviations(result.responses, rerun.responses)
                    trust = assess(package, changed, result, companions=companions,
                                   tail=tail, extrapolated=rho, band=band)
                    for row in trust.verdict_rows:
                        key = (n, row.case, row.group)
                        bounds[(*key, method == AUTO)].append(coefficient_bounds(
                            row.spread, row.truncation, row.tail, true[(row.case, row.group)]))
                        indicator[key].add(round(1 + rho.get((row.case, row.group), 0.0), 2))
                        if args.band_forced:
                            e = true[(row.case, row.group)]
                            u = moved.get((row.case, row.group), 0.0)
                            factor = 1 + rho.get((row.case, row.group), 0.0)
                            for rule, estimate in (("as it is", row.estimate),
                                                   ("+ U", row.estimate + u),
                                                   ("+ (1 + rho) U", row.estimate + factor * u)):
                                counts[(name, rule, "below")] += estimate < e
                                counts[(name, rule, "beyond")] += e > 0.01 and estimate > 3 * e
        for key in sorted(indicator):
            cells = []
            for own in (True, False):
                pairs = bounds[(*key, own)]
                low, high = max(p[0] for p in pairs), min(p[1] for p in pairs)
                cells.append(f"[{low:.2f}, {high:.2f}]" + (" none" if low > high else ""))
            n, case, group = key
            c = ", ".join(f"{v:.2f}" for v in sorted(indicator[key]))
            print(f"| {model.name} | {n} | {case} | {group} | {cells[0]} | {cells[1]} | {c} |",
                  flush=True)
    if args.band_forced:
        print("\n| model | estimate | below the true error | beyond 3 x a true error above 1 % |")
        print("| --- | --- | --- | --- |")
        for name, rule in sorted({(m, r) for m, r, _ in counts}):
            print(f"| {name} | {rule} | {counts[(name, rule, 'below')]} | "
                  f"{counts[(name, rule, 'beyond')]} |")


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefiniteMassWarning)  # Eq. 8, expected
        warnings.simplefilter("ignore", SpuriousModeWarning)  # 5 + 40, docs/accuracy.md
        main()
