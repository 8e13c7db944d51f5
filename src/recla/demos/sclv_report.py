"""Writing the spacecraft-launch-vehicle demonstration: files, ``summary.json``, tables, figures.

Kept apart from :mod:`recla.demos.sclv`, which computes and does no I/O. :func:`main` is
``recla demo sclv``.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from recla.cms.interface import with_fe_interface
from recla.demos import sclv_model as model
from recla.demos.accuracy_cases import sclv_cases
from recla.demos.accuracy_report import case_set_text
from recla.demos.loads_report import write_loads_report
from recla.demos.sclv import SclvStudy, run, summary
from recla.demos.study_report import (
    accuracy_table,
    frequency_table,
    history_figures,
    sweep_figures,
)
from recla.io.atomic import atomic_folder, write_json, write_text
from recla.io.models import write_component, write_fe_component, write_main
from recla.reanalysis.solve import IndefiniteMassWarning
from recla.reanalysis.spurious import SpuriousModeWarning
from recla.report.tables import table
from recla.studies.study import Progress


def table3_text(result: SclvStudy) -> str:
    """Table 3 beside the paper's, with the MAC pairing of the changed modes."""
    parts = result.parts
    before, after = parts.original.frequency_hz, parts.changed.frequency_hz
    rows: list[list[Any]] = []
    for k in range(parts.original.n_modes):
        j = int(parts.pairing.order[k])
        rows.append([k + 1, float(before[k]), model.PAPER_TABLE3[0][k], float(after[k]),
                     model.PAPER_TABLE3[1][k], j + 1, float(after[j]),
                     float(parts.pairing.mac[k]),
                     "weak" if parts.pairing.mac[k] < parts.pairing.threshold else ""])
    headers = ["mode", "before Hz", "paper", "after Hz", "paper", "paired mode", "its Hz",
               "MAC", ""]
    return table(headers, rows, ".3f")


def table4_text(result: SclvStudy) -> str:
    """Table 4 beside the paper's, with each method's prediction from 5 + 8 modes."""
    study = result.study
    n = model.N_RIGID + model.N_ELASTIC
    methods = list(result.predicted_hz)
    rows = []
    for k in range(n):
        rows.append([k + 1, float(study.system_hz[k]), model.PAPER_TABLE4[0][k],
                     float(study.changed_system_hz[k]), model.PAPER_TABLE4[1][k],
                     *(float(result.predicted_hz[m][k]) for m in methods)])
    headers = ["mode", "before Hz", "paper", "after Hz", "paper", *methods]
    return table(headers, rows, ".3f")


def _figures(result: SclvStudy, out: Path) -> list[Path]:
    s, study = result.scenario, result.study
    paths = []
    figures = {
        "fig5_shock_direction": (
            {"shock_acceleration": "z (shock), ignition: m/s²",
             "meco_shock_acceleration": "z (shock), MECO: m/s²"},
            "Spacecraft platform corner, shock-direction acceleration"),
        "fig6_normal_direction": (
            {"normal_acceleration": "x (normal), ignition: m/s²",
             "normal_displacement": "x (normal), ignition: m"},
            "Spacecraft platform corner, normal direction: acceleration and displacement"),
    }
    for name, (ylabels, title) in figures.items():
        names = tuple(name if n == model.N_ELASTIC else f"{name}_{n}_elastic"
                      for n in s.elastic_cases)
        paths += history_figures(study, s, out, names, ylabels, title,
                                 methods=("projection", "conversion", "enriched"))
    paths += sweep_figures(study, s, out, "shock_acceleration", "shock-direction acceleration",
                           "SC-LV: truncation error of the reanalysis")
    return paths


def write_inputs(out: Path, size: model.Size = "full") -> list[Path]:
    """The demonstration's model files, for a file-to-file run with the ``recla`` command."""
    main = model.main_structure(size=size)
    write_main(out / "lv.h5", main)
    written = [out / "lv.h5"]
    for stem, change in (("sc", model.NO_CHANGE), ("sc_changed", model.DESIGN_CHANGE)):
        fe = model.spacecraft_fe(change, size)
        write_fe_component(out / f"{stem}.fe.h5", fe)
        write_component(out / f"{stem}.h5",
                        with_fe_interface(model.spacecraft_cb(change, size), fe))
        written += [out / f"{stem}.fe.h5", out / f"{stem}.h5"]
    return written


def write_outputs(
    result: SclvStudy, out: Path, progress: Progress | None = None
) -> list[Path]:
    """Write everything to the folder ``out`` (the model files at the study's own size), print
    the tables; return the files written."""
    s = result.scenario
    texts = {
        "table3.md": "# Table 3: component resonance frequencies (Hz)\n\n"
        + table3_text(result),
        "table4.md": "# Table 4: resonance frequencies of the entire structure (Hz)\n\n"
        + table4_text(result),
        "accuracy.md": "# Spacecraft response accuracy against the full re-run CLA\n\n"
        + accuracy_table(result.study, s)
        + "\n# Elastic frequencies of the reduced changed system: error against the re-run, %"
        "\n\n"
        + frequency_table(result.study, s),
    }
    for name, text in texts.items():
        write_text(out / name, text)
        print(text)
    write_json(out / "summary.json", summary(result))
    written = [out / "summary.json", *(out / n for n in texts), *_figures(result, out),
               *write_inputs(out, result.size)]
    fe = {"original": model.spacecraft_fe(model.NO_CHANGE, result.size),
          "changed": model.spacecraft_fe(model.DESIGN_CHANGE, result.size)}
    files = {"main": "lv.h5", "component": "sc.h5", "changed": "sc_changed.h5"}
    return written + write_loads_report(out, s, result.study, fe, files, progress)


def main(
    output: str | Path,
    size: model.Size = "full",
    sweep: bool = True,
    progress: Progress | None = None,
    case_set: bool = False,
) -> None:
    """``recla demo sclv -o DIR``: run, then write the files, tables and figures to ``DIR``.

    ``DIR`` is built in a temporary sibling folder and renamed into place when complete. Eq.
    8's indefinite-mass warnings and the spurious-direction warnings
    (:class:`~recla.reanalysis.spurious.SpuriousModeWarning`), one per affected reanalysis, are
    each summed up in one line.
    With ``case_set``, also run the model's accuracy case set and write ``case_set.md``.
    """
    say = progress or (lambda message: None)
    cases = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run(size, sweep=sweep, progress=progress)
        if case_set:
            cases = case_set_text(sclv_cases(size), progress)
    indefinite = [w for w in caught if issubclass(w.category, IndefiniteMassWarning)]
    spurious = [w for w in caught if issubclass(w.category, SpuriousModeWarning)]
    for w in caught:
        if w not in indefinite and w not in spurious:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    if indefinite:
        say(f"Eq. 8 (residual) had an indefinite reduced mass in {len(indefinite)} "
            "reanalyses: the change removes mass (docs/sclv-demo.md)")
    if spurious:
        say(f"{len(spurious)} reanalyses left out basis directions that gave the original "
            "system a mode the package lacks: rounding (recla.reanalysis.spurious)")
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    with atomic_folder(output) as folder:
        written = write_outputs(result, folder, progress)
        if cases is not None:
            write_text(folder / "case_set.md", cases)
            print(cases)
            written.append(folder / "case_set.md")
    print("wrote " + ", ".join(str(output / p.name) for p in written))
