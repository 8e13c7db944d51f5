"""Enrichment restricted to some of the component's modes: the issue's first direction, measured.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/enrichment_subset.py [--models beam
sclv real]``. It prints the table of docs/accuracy.md, "Enrichment restricted to some modes"
(about 3 minutes on 2 cores for the three models, 2026-12-25).

Issue 13 proposed "enrichment restricted to the component modes that the retained system modes
cannot represent (selection by residual)". ``enriched`` adds a unit vector on every component
mode's coordinate q and lets the orthogonalisation drop the directions the package's modes
already span, to a tolerance (:data:`recla.tolerances.ENRICH_RTOL`, relative to the largest,
in the system's norm ``M + K / max(k_i)``): that *is* a selection by residual, at the level
of rounding. Three stricter selections are compared, on every change and truncation of the
case set, for ``enriched`` and ``enriched-residual`` (``auto``), as rows above the floor /
above half of it (the criteria of docs/accuracy.md), and the largest ``max_dev`` of each
answer from the library's own over the rows:

* **none**: no unit vector at all (for ``enriched-residual``, the package's modes and residual
  vectors alone: method.md, "The enrichment inside the residual vectors");
* **by frequency**: only the component modes up to ``F`` times the package's highest mode
  (:func:`recla.reanalysis.methods.enriched_subset`);
* **by the component-side residual**: only the unit vectors whose part outside the span of
  the package modes' component shapes, in the component's mass, exceeds a share ``R`` of the
  vector. Once the package keeps more modes than the component has coordinates, that span is
  everything and no vector is kept: the retained modes can represent every component shape,
  and what they lack is the coupling, which only the system's norm sees;
* **by the system-norm residual**: the orthogonalisation's own tolerance on the enrichment
  block raised to ``rtol`` (the library's: :data:`~recla.tolerances.ENRICH_RTOL`, 1e-12, for
  ``enriched``; :data:`~recla.tolerances.ENRICH_BEFORE_RESIDUAL_RTOL`, 1e-8, for
  ``enriched-residual`` on the case set's packages, whose loads carry their residual forces).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import ClaPackage, run_cla
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.reanalysis import methods
from recla.reanalysis.methods import enriched_subset
from recla.reanalysis.solve import IndefiniteMassWarning, reanalyze
from recla.studies.accuracy import case_package, judged_deviations, own_responses
from recla.tolerances import ENRICH_BEFORE_RESIDUAL_RTOL, ENRICH_RTOL

MODELS: dict[str, Callable[[], Any]] = {"beam": beam_cases, "sclv": sclv_cases,
                                        "real": real_cases}

FREQUENCY_FACTORS = (1.0, 3.0)
"""``F``: the component modes up to this many times the package's highest mode."""

RESIDUAL_SHARES = (0.3, 0.05)
"""``R``: the unit vectors whose share outside the package modes' span exceeds this."""

SYSTEM_RTOLS = (1e-10, 1e-6, 1e-4, 1e-2)
"""``rtol``: the orthogonalisation's tolerance on the enrichment block, instead of the
library's."""


def enrichment_tolerance(method: str, rtol: float | None) -> None:
    """Set the orthogonalisation's tolerance on ``method``'s enrichment block, and only that
    block (the library's with None)."""
    methods.ENRICH_RTOL = ENRICH_RTOL
    methods.ENRICH_BEFORE_RESIDUAL_RTOL = ENRICH_BEFORE_RESIDUAL_RTOL
    if rtol is not None and method == "enriched":
        methods.ENRICH_RTOL = rtol
    elif rtol is not None:
        methods.ENRICH_BEFORE_RESIDUAL_RTOL = rtol


def below_frequency(package: ClaPackage, factor: float) -> NDArray[np.intp]:
    """The component modes up to ``factor`` times the package's highest mode."""
    limit = factor * float(package.frequency_hz.max())
    return np.flatnonzero(package.component.frequency_hz <= limit)


def outside_span(package: ClaPackage, share: float) -> NDArray[np.intp]:
    """The component modes whose unit vector on q lies more than ``share`` (in the
    component's mass norm) outside the span of the package modes' component shapes."""
    c = package.component
    Phi = np.hstack([package.phi_component, package.static_component])
    E = np.eye(Phi.shape[0])[:, :c.n_modes]
    G = Phi.T @ c.M @ Phi
    R = E - Phi @ np.linalg.lstsq(G, Phi.T @ c.M @ E, rcond=None)[0]
    outside = np.sqrt(np.einsum("ij,ij->j", R, c.M @ R) / np.einsum("ij,ij->j", E, c.M @ E))
    return np.flatnonzero(outside > share)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    args = parser.parse_args()
    start = time.perf_counter()
    rules = [("every mode (the library)", None, None), ("no mode", "frequency", 0.0)]
    rules += [(f"up to {f:g} x f_max", "frequency", f) for f in FREQUENCY_FACTORS]
    rules += [(f"component-side residual > {r:g}", "span", r) for r in RESIDUAL_SHARES]
    rules += [(f"system-norm rtol {t:g}", "rtol", t) for t in SYSTEM_RTOLS]
    print("| model | method | " + " | ".join(name for name, _, _ in rules) + " |")
    print("| --- | --- |" + " --- |" * len(rules))
    for model_name in args.models:
        model = MODELS[model_name]()
        full = run_cla(model.main, model.original, residual=True)
        counts = {(m, name): [0, 0] for m in ("enriched", "enriched-residual")
                  for name, _, _ in rules}
        moved = dict.fromkeys(counts, 0.0)
        for change, changed in model.changes.items():
            rerun = run_cla(model.main, changed)
            for n in model.n_modes:
                print(f"[{time.perf_counter() - start:5.0f} s] {model_name}: {change}: {n} "
                      "modes", file=sys.stderr)
                package = case_package(model, full, n)
                floor = judged_deviations(own_responses(package), full.responses)
                for method in ("enriched", "enriched-residual"):
                    residual = method == "enriched-residual"
                    for name, kind, value in rules:
                        enrichment_tolerance(method, value if kind == "rtol" else None)
                        subset = (below_frequency(package, value) if kind == "frequency"
                                  else outside_span(package, value) if kind == "span"
                                  else None)
                        basis = (None if subset is None else
                                 enriched_subset(package, changed, subset, residual))
                        result = reanalyze(package, changed, method=method, basis=basis)
                        errors = judged_deviations(result.responses, rerun.responses)
                        if kind is None:
                            library = result.responses
                        moved[(method, name)] = max(moved[(method, name)], *judged_deviations(
                            result.responses, library).values())
                        for key, error in errors.items():
                            counts[(method, name)][0] += error > floor[key]
                            counts[(method, name)][1] += error > floor[key] / 2
                enrichment_tolerance("enriched", None)
        rows = len(floor) * len(model.changes) * len(model.n_modes)
        for method in ("enriched", "enriched-residual"):
            cells = " | ".join(f"{a} / {b}" for a, b in
                               (counts[(method, name)] for name, _, _ in rules))
            print(f"| {model.name} ({rows}) | {method} | {cells} |", flush=True)
            print("| | largest `max_dev` from the library's | " + " | ".join(
                f"{moved[(method, name)]:.1e}" for name, _, _ in rules) + " |", flush=True)
    print(f"total {time.perf_counter() - start:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefiniteMassWarning)
        main()
