"""Writing the beam demonstration: input files, ``summary.json``, tables and figures.

Kept apart from :mod:`recla.demos.beam`, which computes and does no I/O.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from recla.craig_bampton import craig_bampton
from recla.demos.beam import (
    ELASTIC_CASES,
    N_RIGID,
    PAPER_COMPONENT_HZ,
    PAPER_SYSTEM_HZ,
    STIFFNESS_CHANGE,
    BeamStudy,
    component_fe,
    main_structure,
    summary,
)
from recla.io.files import write_component, write_fe_component, write_main
from recla.report import error_figure, history_figure, save_figure, table, write_json, write_text

LABELS = {
    "reference": "CLA, re-run, all modes",
    "same_truncation": "CLA, re-run, same modes",
    "projection": "M.P. (Eq. 12)",
    "conversion": "New: conversion (Eq. 33)",
}


def _pct(value: float, paper: float) -> str:
    return "-" if paper == 0 else f"{100 * (value - paper) / paper:+.3f}"


def table1(study: BeamStudy) -> str:
    """Table 1 beside the paper, with the difference in %."""
    rows: list[list[Any]] = []
    for k in range(13):
        comp = [float(study.component_hz[k]), PAPER_COMPONENT_HZ[k],
                _pct(study.component_hz[k], PAPER_COMPONENT_HZ[k])] if k < 12 else ["", "", ""]
        after = float(study.changed_system_hz[k])
        rows.append([k + 1, *comp, after, PAPER_SYSTEM_HZ[k], _pct(after, PAPER_SYSTEM_HZ[k]),
                     float(study.system_hz[k])])
    headers = ["mode", "component Hz", "paper", "diff %", "system after change Hz", "paper",
               "diff %", "system before change Hz"]
    return table(headers, rows, ".4f")


def accuracy_table(study: BeamStudy) -> str:
    """max_dev and peak_err per truncation, method and output, against both references."""
    rows = []
    for n in ELASTIC_CASES:
        metrics = study.truncations[n]["metrics"]
        for method in ("projection", "conversion"):
            for output in ("tip_displacement", "tip_acceleration"):
                pick = {m["reference"]: m for m in metrics
                        if m["method"] == method and m["output"] == output}
                rows.append([f"{N_RIGID}+{n}", method, output,
                             pick["all_modes"]["max_dev"], pick["all_modes"]["peak_err"],
                             pick["same_truncation"]["max_dev"],
                             pick["same_truncation"]["peak_err"],
                             study.truncations[n]["floor"][output]])
    headers = ["modes", "method", "output", "max_dev (all)", "peak_err (all)",
               "max_dev (same)", "peak_err (same)", "floor"]
    return table(headers, rows, ".4f")


def frequency_table(study: BeamStudy) -> str:
    """Elastic frequencies of each reduced changed system against the re-run system's."""
    rows = []
    for n in ELASTIC_CASES:
        errors = study.truncations[n]["frequency_error_pct"]
        for k in range(n):
            rows.append([f"{N_RIGID}+{n}", N_RIGID + k + 1,
                         float(study.changed_system_hz[N_RIGID + k]),
                         errors["projection"][k], errors["conversion"][k]])
    return table(["modes", "mode", "re-run Hz", "M.P. error %", "conversion error %"], rows, ".3f")


def _figures(study: BeamStudy, out: Path) -> list[Path]:
    written = []
    for n, name in zip(ELASTIC_CASES, ("fig2_two_elastic", "fig3_eight_elastic"), strict=True):
        h = study.truncations[n]["histories"]
        panels = []
        for output, ylabel in (("tip_displacement", "tip x displacement (m)"),
                               ("tip_acceleration", "tip x acceleration (m/s²)")):
            series = {LABELS["reference"]: study.reference[output]}
            for key in ("projection", "conversion", "same_truncation"):
                series[LABELS[key]] = h[key][output]
            panels.append((ylabel, series))
        title = f"Beam, point 1 response: {N_RIGID} rigid + {n} elastic system modes"
        path = out / f"{name}.png"
        save_figure(history_figure(study.time, panels, title), path)
        written.append(path)
    if study.sweep:
        errors = {}
        for key, e in study.sweep["tip_displacement_max_dev"].items():
            method, _, static = key.partition("+")
            label = LABELS[method] + (f" + {study.sweep['static_modes']} static modes"
                                      if static else "")
            errors[label] = np.asarray(e)
        fig = error_figure(np.asarray(study.sweep["elastic_modes"]), errors,
                           "elastic system modes kept in the original CLA",
                           "tip displacement max_dev vs full re-run",
                           "Truncation error of the reanalysis")
        path = out / "error_vs_modes.png"
        save_figure(fig, path)
        written.append(path)
    return written


def write_inputs(out: Path) -> list[Path]:
    """The demonstration's model files, for the README's worked example."""
    main = main_structure()
    files = {"beam_b.h5": main}
    write_main(out / "beam_b.h5", files["beam_b.h5"])
    written = [out / "beam_b.h5"]
    for stem, stiffness in (("beam_a", 1.0), ("beam_a_stiff", STIFFNESS_CHANGE)):
        fe = component_fe(stiffness)
        write_fe_component(out / f"{stem}.fe.h5", fe)
        cb = craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs,
                           output_labels=fe.output_labels)
        write_component(out / f"{stem}.h5", cb)
        written += [out / f"{stem}.fe.h5", out / f"{stem}.h5"]
    return written


def write_outputs(study: BeamStudy, out: Path) -> None:
    """Write everything to ``out`` and print the tables."""
    out.mkdir(parents=True, exist_ok=True)
    texts = {
        "table1.md": "# Table 1: resonance frequencies (Hz)\n\n" + table1(study),
        "accuracy.md": "# Tip response accuracy against the full re-run CLA\n\n"
        + accuracy_table(study)
        + "\n# Elastic frequencies of the reduced changed system\n\n"
        + frequency_table(study),
    }
    for name, text in texts.items():
        write_text(out / name, text)
        print(text)
    write_json(out / "summary.json", summary(study))
    written = [out / "summary.json", *(out / n for n in texts), *_figures(study, out),
               *write_inputs(out)]
    print("wrote " + ", ".join(str(p) for p in written))
