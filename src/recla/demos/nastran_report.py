"""Writing the real-model demonstration: files, ``summary.json``, tables, figures.

Kept apart from :mod:`recla.demos.nastran`, which computes and does no I/O. :func:`main` is
``recla demo nastran``; it also runs the real model's accuracy case set on the demonstration's
TOES cases (:func:`case_set`) and writes its tables as ``case_set.md`` and ``case_set.csv``.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from recla.checks import IndefinitePartWarning
from recla.cla.package import run_cla
from recla.demos import nastran as demo
from recla.demos.accuracy_cases import real_model_cases
from recla.demos.accuracy_report import CSV_HEADER, criteria, criteria_line, csv_rows, report
from recla.demos.study_report import (
    accuracy_table,
    frequency_table,
    history_figures,
    sweep_figures,
)
from recla.io.atomic import atomic_folder, write_json, write_text
from recla.io.models import write_component, write_main
from recla.io.results import write_package, write_result
from recla.reanalysis.solve import IndefiniteMassWarning, reanalyze
from recla.report.loads import write_csv
from recla.report.model_check import model_check_text
from recla.report.tables import table
from recla.studies.accuracy import CaseRow, run_cases
from recla.studies.study import STUDY_METHODS, Progress

AUTO = "enriched-residual-2"
"""What ``auto`` runs on the case set's packages (they carry both blocks of residual
vectors)."""


def system_table(result: demo.NastranStudy) -> str:
    """System frequencies before and after the change (every mode up to the truncations)."""
    study = result.study
    n = demo.N_RIGID + max(demo.ELASTIC_CASES)
    rows = [[k + 1, float(study.system_hz[k]), float(study.changed_system_hz[k]),
             100 * (float(study.changed_system_hz[k]) / float(study.system_hz[k]) - 1)
             if study.system_hz[k] > 0 else "-"] for k in range(n)]
    return table(["mode", "before Hz", "after Hz", "change %"], rows, ".4f")


def case_set(result: demo.NastranStudy, progress: Progress | None = None) -> list[CaseRow]:
    """The real model's accuracy case set (docs/accuracy.md) on the demonstration's models:
    every change, truncation and method against full re-runs, on its TOES cases (the full
    set, seven cases, is ``benchmarks/accuracy.py``'s)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        return run_cases(real_model_cases(result.main, result.original), progress)


def case_set_text(rows: Sequence[CaseRow], cases: Sequence[str]) -> str:
    """``case_set.md``: the tables of docs/accuracy.md for the demonstration's cases."""
    return (f"# Accuracy case set: the real model, TOES cases {', '.join(cases)} "
            "(docs/accuracy.md; benchmarks/accuracy.py runs all seven)\n\n"
            + report(rows, list(STUDY_METHODS)))


def summary(
    result: demo.NastranStudy, rows: Sequence[CaseRow] = ()
) -> dict[str, Any]:
    """The contents of ``summary.json`` (``case_set``: the criteria counted on ``rows``)."""
    study, check = result.study, result.check
    p = check.properties
    return {
        "model": {"n_dof": result.original.n_modes + result.main.n_dofs,
                  "component_modes": result.original.n_modes,
                  "boundary_dofs": result.original.n_b, "units": demo.UNITS},
        "check": {
            "mass": p.mass.tolist() if p else None,
            "cg_basic": (p.cg + check.reference).tolist() if p else None,
            "free_free_rigid": check.free_free_rigid,
            "effective_mass_total_pct": np.nansum(check.effective_percent, axis=0).tolist()
            if check.effective_percent is not None else None,
            "grounding_relative": check.grounding.relative if check.grounding else None,
        },
        "system_hz": study.system_hz.tolist(),
        "changed_system_hz": study.changed_system_hz.tolist(),
        "cases": study.cases(demo.ELASTIC_CASES),
        "truncation_floor": study.per_truncation("floor", demo.ELASTIC_CASES),
        "frequency_error_pct": study.per_truncation("frequency_error_pct", demo.ELASTIC_CASES),
        "trust": study.per_truncation("trust", demo.ELASTIC_CASES),
        "true_error": study.per_truncation("true_error", demo.ELASTIC_CASES),
        "sweep": study.sweep.as_dict() if study.sweep else {},
        "case_set": criteria(rows, AUTO) if rows else {},
    }


def _figures(result: demo.NastranStudy, out: Path) -> list[Path]:
    s, study = result.scenario, result.study
    names = tuple(f"tip_acceleration_{n}_elastic" for n in s.elastic_cases)
    paths = history_figures(study, s, out, names,
                            {"tip_x_acceleration": "grid 48 T1: mm/s²",
                             "bar_axial_force": "CBAR 1 axial: mN"},
                            "Outboard on inboard, TOES case 1",
                            methods=("projection", "conversion", "residual-vectors"))
    return paths + sweep_figures(study, s, out, "tip_x_acceleration", "tip X acceleration",
                                 "Outboard on inboard: truncation error of the reanalysis")


def write_files(result: demo.NastranStudy, out: Path) -> list[Path]:
    """The imported models, the first truncation's package, the re-run and every method's
    result, lean (no velocities, no CB-coordinate histories) and compressed."""
    s = result.scenario
    written = [out / "outboard.h5", out / "outboard_stiff.h5", out / "inboard.h5"]
    write_component(written[0], result.original)
    write_component(written[1], result.changed)
    write_main(written[2], result.main)
    n_j = demo.N_RIGID + demo.ELASTIC_CASES[0]
    package = result.study.truncations[demo.ELASTIC_CASES[0]].package
    write_package(out / "cla.h5", package, storage="lean")
    rerun = run_cla(result.main, result.changed)
    write_package(out / "rerun.h5", rerun, storage="lean")
    written += [out / "cla.h5", out / "rerun.h5"]
    for method in s.methods:
        path = out / f"reanalysis_{method}_{n_j}.h5"
        write_result(path, reanalyze(package, result.changed, method=method), storage="lean")
        written.append(path)
    return written


def write_outputs(
    result: demo.NastranStudy, out: Path, rows: Sequence[CaseRow] = ()
) -> list[Path]:
    """Write everything to the folder ``out``, print the tables; return the files written.
    With the case set's ``rows``, also ``case_set.md`` and ``case_set.csv``."""
    s = result.scenario
    texts = {
        "check.md": model_check_text(result.check, "outboard (outboard.op4)"),
        "system.md": "# System frequencies before and after the 30 % stiffer outboard (Hz)"
        "\n\n" + system_table(result),
        "accuracy.md": "# Outboard response accuracy against the full re-run CLA\n\n"
        + accuracy_table(result.study, s)
        + "\n# Elastic frequencies of the reduced changed system: error against the re-run, %"
        "\n\n" + frequency_table(result.study, s),
    }
    tables = []
    if rows:
        texts["case_set.md"] = case_set_text(rows, sorted(result.main.loads))
        write_csv(out / "case_set.csv", CSV_HEADER, csv_rows(rows))
        tables.append(out / "case_set.csv")
    write_text(out / "toes.toml", result.spec)
    for name, text in texts.items():
        write_text(out / name, text)
        print(text)
    write_json(out / "summary.json", summary(result, rows))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        files = write_files(result, out)
    return [out / "toes.toml", out / "summary.json", *(out / n for n in texts), *tables,
            *_figures(result, out), *files]


def main(output: str | Path, progress: Progress | None = None, sweep: bool = True) -> None:
    """``recla demo nastran -o DIR``: import, check, study; write everything to ``DIR``."""
    say = progress or (lambda message: None)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    with atomic_folder(output) as folder:
        spec = folder / "toes.toml"
        write_text(spec, demo.loads_spec(demo.data_folder()))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = demo.run(spec, sweep=sweep, progress=progress)
            rows = case_set(result, progress)
        indefinite = [w for w in caught if issubclass(w.category, IndefiniteMassWarning)]
        for w in caught:
            if w not in indefinite:
                warnings.showwarning(w.message, w.category, w.filename, w.lineno)
        if indefinite:
            say(f"Eq. 8 (residual) had an indefinite reduced mass in {len(indefinite)} "
                "reanalyses")
        written = write_outputs(result, folder, rows)
        size = sum(p.stat().st_size for p in folder.iterdir() if p.is_file())
    print(f"case set ({output / 'case_set.md'}): {criteria_line(criteria(rows, AUTO))}")
    print("wrote " + ", ".join(str(output / p.name) for p in written))
    print(f"{output}: {size / 1e6:.1f} MB in all")
