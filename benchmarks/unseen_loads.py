"""What the package cannot see: the SC-LV accuracy cases under loads that differ only in
their unseen part (:mod:`recla.studies.unseen`), against the trust estimate, which cannot
change.

Run with ``OMP_NUM_THREADS=1 nice -n 10 .venv/bin/python benchmarks/unseen_loads.py
[--models sclv beam real] [--scales 0 0.5 1 2 4] [--packages summed|vendor] [--json rows.json]
[--plot PNG] [--extrapolation-spectrum amplitude] [--flat-extrapolation]``. It prints the
Markdown tables of docs/accuracy.md, "What the package cannot see": the trust estimates
against the true errors at each scale, and ``auto`` against the floor with the rows where no
answer from the package can be within (half) the floor for two scales (:func:`no_answer`);
``--plot`` draws the first model's rows (:func:`figure`); ``--packages vendor`` takes each
truncation's package from the vendor's own truncated run
(:data:`recla.studies.accuracy.PackageSource`); ``--extrapolation-spectrum`` and
``--flat-extrapolation`` read the trust's extrapolation as
:class:`recla.studies.accuracy.ModelCases` says. Deterministic. The CLA is linear
in its load, so each change is re-run twice per truncation (the case itself, and its seen
part alone) and every scale is their combination (checked against a direct re-run once per
truncation).

For every truncation the package is made once from the case's own loads, without the loads'
residual forces (:func:`recla.cla.package.without_residual_forces`: those carry the unseen
part's static displacement at the interface, so with them the family no longer hands over one
package); each scale's package is checked to equal it (its modal forces, to 1e-9 of their
peak, against a CLA of the case's own loads truncated by the same eigen-solver), so the
reanalyses and their estimates are those of a vendor who gives the residual flexibility
alone. Only the re-run changes.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from recla.cla.package import run_cla, without_residual_forces
from recla.cms.recovery import CaseResponse
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.dynamics.integrate import Response
from recla.reanalysis.convergence import LOAD_SPECTRA
from recla.reanalysis.methods import NEEDS_RESIDUAL
from recla.reanalysis.solve import IndefiniteMassWarning, reanalyze
from recla.reanalysis.trust import assess, companion_results
from recla.report.figures import save_figure
from recla.results.compare import compare, response_groups
from recla.studies.accuracy import (
    PACKAGE_SOURCES,
    ModelCases,
    case_package,
    judged_deviations,
    model_extrapolation,
    own_responses,
)
from recla.studies.unseen import unseen_loads, unseen_share

FIRST_ORDER = "enriched-residual"
"""The first-order basis, what ``auto`` ran on these packages until the second block of
residual vectors (2026-12-25); the documented figures are its."""

MODELS = {"sclv": sclv_cases, "beam": beam_cases, "real": real_cases}
Key = tuple[str, str]


def mix(y0: CaseResponse, y1: CaseResponse, s: float) -> CaseResponse:
    """``(1 - s) y0 + s y1``: the response to ``F_seen + s F_unseen`` from those to
    ``F_seen`` (``y0``) and to the case itself (``y1``), the CLA being linear in its load
    (the static start of an engine cutoff too)."""
    def part(a: Response, b: Response) -> Response:
        return Response(d=(1 - s) * a.d + s * b.d, v=(1 - s) * a.v + s * b.v,
                        a=(1 - s) * a.a + s * b.a)
    return CaseResponse(time=y1.time, component=part(y0.component, y1.component),
                        outputs=part(y0.outputs, y1.outputs),
                        recovered={k: (1 - s) * y0.recovered[k] + s * y1.recovered[k]
                                   for k in y1.recovered})


def _moved(y0: Mapping[str, CaseResponse], y1: Mapping[str, CaseResponse]
           ) -> dict[Key, float]:
    """``max |y1 - y0|`` of each case and group: how far the re-run moves per unit of scale."""
    return {(c, g): float(np.abs(a - response_groups(y0[c])[g]).max())
            for c, response in y1.items() for g, a in response_groups(response).items()}


def _group_peaks(y: Mapping[str, CaseResponse]) -> dict[Key, float]:
    return {(c, g): float(np.abs(a).max())
            for c, response in y.items() for g, a in response_groups(response).items()}


def run(model: ModelCases, scales: Sequence[float], log: Callable[[str], None]) -> list[dict]:
    """One row per change, truncation, method, case and judged group: the estimate and the
    true error at each scale (the package built as ``model.packages`` says)."""
    full = run_cla(model.main, model.original, residual=True)
    own = {change: run_cla(model.main, changed) for change, changed in model.changes.items()}
    rows: list[dict] = []
    for n in model.n_modes:
        package = without_residual_forces(case_package(model, full, n))
        seen_main = unseen_loads(model.main, model.original, n, 0.0)
        share = unseen_share(model.main, model.original, n)
        log(f"{model.name}: {n} modes: unseen share {share}")
        reference = run_cla(model.main, model.original, n_modes=n)  # same solver, same signs
        for s in (0.0, max(scales)):
            check = run_cla(unseen_loads(model.main, model.original, n, s), model.original,
                            n_modes=n)
            for case, load in reference.loads.items():
                drift = np.abs(check.loads[case].modal_force - load.modal_force).max()
                assert drift <= 1e-9 * np.abs(load.modal_force).max(), (n, s, case, drift)
        extrapolated = model_extrapolation(model, package)
        truncated_cla = own_responses(package)
        original_seen = run_cla(seen_main, model.original)
        floor = {s: judged_deviations(truncated_cla, {c: mix(original_seen.responses[c], y, s)
                                            for c, y in full.responses.items()})
                 for s in scales}
        for index, (change, changed) in enumerate(model.changes.items()):
            log(f"{model.name}: {n} modes: {change}")
            seen = run_cla(seen_main, changed)
            reruns = {s: {c: mix(seen.responses[c], y, s) for c, y in own[change].responses.items()}
                      for s in scales}
            moved = _moved(seen.responses, own[change].responses)
            peaks = {s: _group_peaks(rerun) for s, rerun in reruns.items()}
            if index == 0:  # linearity, checked once per truncation against a direct re-run
                direct = run_cla(unseen_loads(model.main, model.original, n, max(scales)),
                                 changed)
                worst = max(r.max_dev for r in compare(reruns[max(scales)], direct.responses))
                assert worst < 1e-8, (n, worst)
                log(f"{model.name}: {n} modes: linear to {worst:.1e}")
            companions = companion_results(package, changed)
            for method in model.methods:
                if method in NEEDS_RESIDUAL and package.residual is None:
                    continue
                result = reanalyze(package, changed, method=method)
                estimate = {(r.case, r.group): r.estimate for r in
                            assess(package, changed, result, companions=companions,
                                   extrapolated=extrapolated).verdict_rows}
                true = {s: judged_deviations(result.responses, rerun)
                        for s, rerun in reruns.items()}
                for key, value in estimate.items():
                    rows.append({"model": model.name, "n_modes": n, "change": change,
                                 "method": method, "case": key[0], "group": key[1],
                                 "estimate": value, "share": share[key[0]],
                                 "true": {str(s): true[s][key] for s in scales},
                                 "floor": {str(s): floor[s][key] for s in scales},
                                 "moved": moved[key],
                                 "peak": {str(s): peaks[s][key] for s in scales}})
    return rows


def tables(rows: Sequence[dict], scales: Sequence[float]) -> str:
    """Per truncation: estimates below the true error and beyond 3 times one above 1 %, at
    each scale; and the rows whose true errors over the scales span more than 3 times."""
    out = []
    head = " | ".join(f"scale {s:g}" for s in scales)
    out.append(f"| modes | rows | {head} | rows whose true errors span > 3 x |")
    out.append("|---" * (len(scales) + 3) + "|")
    for n in sorted({r["n_modes"] for r in rows}):
        here = [r for r in rows if r["n_modes"] == n]
        cells = []
        for s in scales:
            t = [(r["estimate"], r["true"][str(s)]) for r in here]
            below = sum(e < v for e, v in t)
            beyond = sum(v > 0.01 and e > 3 * v for e, v in t)
            cells.append(f"{below} / {beyond}")
        span = sum(1 for r in here
                   if min(r["true"].values()) > 0 and max(r["true"].values()) > 0.01
                   and max(r["true"].values()) > 3 * min(r["true"].values()))
        out.append(f"| {n} | {len(here)} | {' | '.join(cells)} | {span} |")
    return "\n".join(out)


def no_answer(row: dict, a: float, b: float, fraction: float = 1.0) -> bool:
    """Whether no answer at all can be within ``fraction`` of the floor at both scales ``a``
    and ``b``: the two re-runs lie further apart than the two allowances together
    (``|a - b| max|y1 - y0| > fraction (floor_a P_a + floor_b P_b)``, the triangle
    inequality in the group's maximum norm)."""
    allowance = sum(row["floor"][str(s)] * row["peak"][str(s)] for s in (a, b))
    return abs(a - b) * row["moved"] > fraction * allowance


def floor_table(rows: Sequence[dict], scales: Sequence[float], method: str) -> str:
    """Per truncation: ``method`` within the floor (and half of it) at each scale, and the rows
    where no answer can be within it at both of two scales."""
    rows = [r for r in rows if r["method"] == method]
    head = " | ".join(f"scale {s:g}" for s in scales)
    out = [f"| modes | rows | {method} within the floor / half of it: {head} | no answer "
           "within the floor at both 0 and 2 / at both 1 and 2 | no answer within half of it "
           "at both 0 and 2 / at both 1 and 2 |", "|---" * (len(scales) + 4) + "|"]
    for n in sorted({r["n_modes"] for r in rows}):
        here = [r for r in rows if r["n_modes"] == n]
        cells = [f"{sum(r['true'][str(s)] <= r['floor'][str(s)] for r in here)} / "
                 f"{sum(r['true'][str(s)] <= r['floor'][str(s)] / 2 for r in here)}"
                 for s in scales]
        whole = [sum(no_answer(r, a, 2.0) for r in here) for a in (0.0, 1.0)]
        half = [sum(no_answer(r, a, 2.0, 0.5) for r in here) for a in (0.0, 1.0)]
        out.append(f"| {n} | {len(here)} | {' | '.join(cells)} | {whole[0]} / {whole[1]} | "
                   f"{half[0]} / {half[1]} |")
    return "\n".join(out)


def figure(rows: Sequence[dict], scales: Sequence[float], method: str = FIRST_ORDER) -> Any:
    """One panel per truncation: each row's true error over its (fixed) estimate against the
    scale of the unseen part, for ``method``'s rows with a true error above 1 % at ``s = 1``.
    Above 1 the estimate is below the true error; below 1/3 it is beyond 3 times it."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    modes = sorted({r["n_modes"] for r in rows})
    cases = sorted({r["case"] for r in rows})
    colour = {case: f"C{k}" for k, case in enumerate(cases)}
    fig = Figure(figsize=(3.6 * len(modes) + 1.4, 3.4), layout="constrained")
    axes = fig.subplots(1, len(modes), sharey=True, squeeze=False)[0]
    for ax, n in zip(axes, modes, strict=True):
        for r in rows:
            if r["n_modes"] == n and r["method"] == method and r["true"]["1.0"] > 0.01:
                ax.plot(scales, [r["true"][str(s)] / r["estimate"] for s in scales],
                        color=colour[r["case"]], alpha=0.6, lw=1)
        ax.axhline(1.0, color="k", lw=1)
        ax.axhline(1 / 3, color="k", ls="--", lw=1)
        ax.set(title=f"{n} modes", xlabel="scale of the unseen part (1: the case)",
               yscale="log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel(f"true error / estimate ({method})")
    handles = [Line2D([], [], color=colour[c]) for c in cases] + [
        Line2D([], [], color="k"), Line2D([], [], color="k", ls="--")]
    fig.legend(handles, [*cases, "estimate = true error", "estimate = 3 x true error"],
               loc="outside right upper")
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=["sclv"])
    parser.add_argument("--scales", nargs="+", type=float, default=[0.0, 0.5, 1.0, 2.0, 4.0])
    parser.add_argument("--json", type=Path, help="also write every row here")
    parser.add_argument("--plot", type=Path, help="also draw the first model's rows here (PNG)")
    parser.add_argument("--packages", choices=PACKAGE_SOURCES, default="summed",
                        help="each truncation's package cut from the all-mode CLA (summed, the "
                             "default) or run by the vendor with that many modes (vendor)")
    parser.add_argument("--extrapolation-spectrum", choices=list(LOAD_SPECTRA),
                        default="rate", help="the load spectrum the trust indicator's "
                        "extrapolation reads (default: the rate's, the library's)")
    parser.add_argument("--flat-extrapolation", action="store_true",
                        help="the extrapolation without the spacecraft's transmissibility weight")
    args = parser.parse_args()
    start = time.perf_counter()

    def log(message: str) -> None:
        print(f"[{time.perf_counter() - start:5.0f} s] {message}", file=sys.stderr, flush=True)

    everything = []
    for name in args.models:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IndefiniteMassWarning)  # Eq. 8, expected
            model = MODELS[name]().with_(
                packages=args.packages, extrapolation_spectrum=args.extrapolation_spectrum,
                extrapolation_weighted=not args.flat_extrapolation)
            rows = run(model, args.scales, log)
        everything.extend(rows)
        print(f"## {name}\n\nestimates below the true error / beyond 3 x a true error "
              f"above 1 %, at each scale of the unseen part\n\n{tables(rows, args.scales)}\n",
              flush=True)
        if {0.0, 1.0, 2.0} <= set(args.scales):
            print(f"{floor_table(rows, args.scales, FIRST_ORDER)}\n", flush=True)
    if args.json:
        args.json.write_text(json.dumps(everything, indent=1), encoding="utf-8")
    if args.plot:
        first = [r for r in everything if r["model"] == everything[0]["model"]]
        save_figure(figure(first, args.scales), args.plot)
    log("done")


if __name__ == "__main__":
    main()
