"""The case set's answers from a package rounded as Nastran files hold it.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/package_precision.py [--models beam
sclv real] [--digits 8] [--rtol R] [--packages summed|vendor] [--plot PNG]``. It prints the
figures of docs/accuracy.md, "A package at eight significant digits" (about a minute on
2026-12-24's machine). ``--packages vendor`` rounds the vendor's own truncated runs
(:data:`recla.studies.accuracy.PackageSource`) instead of the packages cut from the all-mode
CLA.

A vendor's package arrives at about eight significant digits (a punch file's fields) or in
float32 (single-precision op4). This benchmark runs the accuracy case set
(:func:`recla.studies.accuracy.run_cases`) twice, on the exact packages and on the same
packages with their mode shapes at the component and the outputs and their residual
flexibility (matrix, mass, outputs) rounded to ``--digits`` significant digits, and reports,
per model and method, how far each row's error against the full re-run moves, as a fraction
of the row's floor. A method whose answer moves by a sizeable part of its floor under the
data's own rounding is not determined by the data. It also reanalyses every method of the
case set on each rounded package and lists those that fail.

``--rtol`` replaces :data:`recla.tolerances.ENRICH_RTOL` (``1e-12``), the least energy norm
of an enrichment direction, in :mod:`recla.reanalysis.orthogonal` and
:mod:`recla.reanalysis.methods` for both runs: the precision-aware threshold that was tried
(``enriched-residual``'s enrichment block keeps
:data:`recla.tolerances.ENRICH_BEFORE_RESIDUAL_RTOL`).
"""

from __future__ import annotations

import argparse
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from recla.cla.package import run_cla
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.reanalysis import methods, orthogonal
from recla.reanalysis.solve import reanalyze
from recla.studies.accuracy import PACKAGE_SOURCES, CaseRow, ModelCases, case_package, run_cases

MODELS: dict[str, Callable[[], Any]] = {"beam": beam_cases, "sclv": sclv_cases,
                                        "real": real_cases}

COMPARED = ("conversion", "residual-vectors", "enriched", "enriched-residual",
            "enriched-residual-2")
"""The methods whose errors are compared (``enriched-residual-2`` is ``auto`` here, on packages
with both blocks of residual vectors and their forces)."""


def failures(model: ModelCases) -> list[str]:
    """Every method of the case set reanalysed on each of ``model``'s packages (rounded as it
    says), for every change: the ones that raise, with their error."""
    full = run_cla(model.main, model.original, residual=True)
    out = []
    for n in model.n_modes:
        package = case_package(model, full, n)
        for change, changed in model.changes.items():
            for method in model.methods:
                try:
                    reanalyze(package, changed, method=method)
                except Exception as error:  # what the benchmark reports
                    out.append(f"{method}, {change}, {n} modes: {type(error).__name__}: "
                               f"{error}")
    return out


def moves(exact: Sequence[CaseRow], rounded_rows: Sequence[CaseRow], method: str) -> str:
    """How far ``method``'s errors move, as fractions of each row's exact floor (the net
    interface loads left out: their errors are 1e-5 of their peak)."""
    shift = np.array([abs(b.error[method] - a.error[method]) / a.floor
                      for a, b in zip(exact, rounded_rows, strict=True)
                      if not a.group.endswith("ifl_net") and a.floor > 0])
    return (f"{method}: {shift.size} rows, moved by at most {shift.max():.3g} of the floor "
            f"(median {np.median(shift):.2g}), by more than 5 % of it in "
            f"{int(np.sum(shift > 0.05))}")


def figure(runs: Sequence[tuple[str, Sequence[CaseRow], Sequence[CaseRow]]],
           digits: int) -> Any:
    """One panel per model: each row's error from the rounded package against the exact
    package's, both over the row's floor, for every compared method. On the diagonal the
    answer is the data's; off it, the rounding's."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.8 * len(runs) + 1.6, 3.8), layout="constrained")
    axes = fig.subplots(1, len(runs), squeeze=False)[0]
    marks = {"conversion": "o", "residual-vectors": "s", "enriched": "^",
             "enriched-residual": "x", "enriched-residual-2": "+"}
    for ax, (name, exact, rounded_rows) in zip(axes, runs, strict=True):
        for k, method in enumerate(COMPARED):
            pairs = np.array([(a.error[method] / a.floor, b.error[method] / a.floor)
                              for a, b in zip(exact, rounded_rows, strict=True)
                              if not a.group.endswith("ifl_net") and a.floor > 0])
            ax.scatter(pairs[:, 0], pairs[:, 1], s=14, marker=marks[method],
                       color=f"C{k}", alpha=0.7, label=method)
        low = min(ax.get_xlim()[0], ax.get_ylim()[0])
        high = max(ax.get_xlim()[1], ax.get_ylim()[1])
        ax.plot([low, high], [low, high], color="k", lw=1)
        ax.set(title=name, xscale="log", yscale="log", xlabel="error / floor, exact package")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel(f"error / floor, package at {digits} digits")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper")
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    parser.add_argument("--digits", type=lambda t: "float32" if t == "float32" else int(t),
                        default=8, help="significant digits, or float32 (default 8)")
    parser.add_argument("--rtol", type=float, default=None,
                        help="the least energy norm of an enrichment direction (1e-12)")
    parser.add_argument("--packages", choices=PACKAGE_SOURCES, default="summed",
                        help="each truncation's package cut from the all-mode CLA (summed, the "
                             "default) or run by the vendor with that many modes (vendor)")
    parser.add_argument("--plot", type=Path, help="also draw every model's rows here (PNG)")
    args = parser.parse_args()
    if args.rtol is not None:
        orthogonal.ENRICH_RTOL = methods.ENRICH_RTOL = args.rtol
    print(f"{args.packages} packages rounded to {args.digits} significant digits; ENRICH_RTOL "
          f"{orthogonal.ENRICH_RTOL:g}", flush=True)
    runs = []
    for name in args.models:
        model = MODELS[name]().with_(packages=args.packages)
        compared = model.with_(methods=COMPARED)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            exact = run_cases(compared)
            rows = run_cases(compared.with_(digits=args.digits))
            failed = failures(model.with_(digits=args.digits))
        print(f"{name}: " + "; ".join(moves(exact, rows, m) for m in COMPARED), flush=True)
        for line in failed or ["no method fails on the rounded packages"]:
            print(f"  {name}: {line}", flush=True)
        runs.append((name, exact, rows))
    if args.plot:
        figure(runs, args.digits).savefig(args.plot, dpi=110)
        print(f"figure: {args.plot}", flush=True)


if __name__ == "__main__":
    main()
