"""Writing the beam demonstration: input files, ``summary.json``, tables and figures.

Kept apart from :mod:`recla.demos.beam`, which computes and does no I/O. :func:`main` is
``recla demo beam``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from recla.cms.craig_bampton import craig_bampton
from recla.cms.interface import with_fe_interface
from recla.demos.accuracy_cases import beam_cases
from recla.demos.accuracy_report import case_set_text
from recla.demos.beam import (
    PAPER_COMPONENT_HZ,
    PAPER_SYSTEM_HZ,
    STIFFNESS_CHANGE,
    component_fe,
    main_structure,
    run,
    scenario,
    summary,
)
from recla.demos.loads_report import write_loads_report
from recla.demos.study_report import (
    accuracy_table,
    frequency_table,
    history_figures,
    pct_diff,
    sweep_figures,
)
from recla.io.atomic import atomic_folder, write_json, write_text
from recla.io.models import write_component, write_fe_component, write_main
from recla.report.tables import table
from recla.studies.study import Progress, Study


def table1(study: Study) -> str:
    """Table 1 beside the paper, with the difference in %."""
    rows: list[list[Any]] = []
    for k in range(13):
        comp = [float(study.component_hz[k]), PAPER_COMPONENT_HZ[k],
                pct_diff(study.component_hz[k], PAPER_COMPONENT_HZ[k])] if k < 12 else ["", "", ""]
        after = float(study.changed_system_hz[k])
        rows.append([k + 1, *comp, after, PAPER_SYSTEM_HZ[k], pct_diff(after, PAPER_SYSTEM_HZ[k]),
                     float(study.system_hz[k])])
    headers = ["mode", "component Hz", "paper", "diff %", "system after change Hz", "paper",
               "diff %", "system before change Hz"]
    return table(headers, rows, ".4f")


def _figures(study: Study, out: Path) -> list[Path]:
    s = scenario()
    ylabels = {"tip_displacement": "tip x displacement (m)",
               "tip_acceleration": "tip x acceleration (m/s²)"}
    paper = history_figures(study, s, out, ("fig2_two_elastic", "fig3_eight_elastic"), ylabels,
                            "Beam, point 1 response", methods=("projection", "conversion"))
    beyond = history_figures(study, s, out, ("beyond_two_elastic", "beyond_eight_elastic"),
                             ylabels, "Beam, point 1 response, beyond the paper",
                             methods=("conversion", "residual-vectors", "enriched",
                                      "enriched-residual-2"))
    sweep = sweep_figures(study, s, out, "tip_displacement", "tip displacement",
                          "Beam: truncation error of the reanalysis")
    return [*paper, *beyond, *sweep]


def write_inputs(out: Path) -> list[Path]:
    """The demonstration's model files, for the README's worked example."""
    main = main_structure()
    files = {"beam_b.h5": main}
    write_main(out / "beam_b.h5", files["beam_b.h5"])
    written = [out / "beam_b.h5"]
    for stem, stiffness in (("beam_a", 1.0), ("beam_a_stiff", STIFFNESS_CHANGE)):
        fe = component_fe(stiffness)
        write_fe_component(out / f"{stem}.fe.h5", fe)
        cb = with_fe_interface(craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs,
                                             output_labels=fe.output_labels), fe)
        write_component(out / f"{stem}.h5", cb)
        written += [out / f"{stem}.fe.h5", out / f"{stem}.h5"]
    return written


def write_outputs(study: Study, out: Path, progress: Progress | None = None) -> list[Path]:
    """Write everything to the folder ``out``, print the tables; return the files written."""
    texts = {
        "table1.md": "# Table 1: resonance frequencies (Hz)\n\n" + table1(study),
        "accuracy.md": "# Tip response accuracy against the full re-run CLA\n\n"
        + accuracy_table(study, scenario())
        + "\n# Elastic frequencies of the reduced changed system: error against the re-run, %"
        "\n\n"
        + frequency_table(study, scenario()),
    }
    for name, text in texts.items():
        write_text(out / name, text)
        print(text)
    write_json(out / "summary.json", summary(study))
    written = [out / "summary.json", *(out / n for n in texts), *_figures(study, out),
               *write_inputs(out)]
    fe = {"original": component_fe(1.0), "changed": component_fe(STIFFNESS_CHANGE)}
    files = {"main": "beam_b.h5", "component": "beam_a.h5", "changed": "beam_a_stiff.h5"}
    return written + write_loads_report(out, scenario(), study, fe, files, progress)


def main(
    output: str | Path,
    sweep: bool = True,
    progress: Progress | None = None,
    case_set: bool = False,
) -> None:
    """``recla demo beam -o DIR``: run, then write the files, tables and figures to ``DIR``.

    ``DIR`` is built in a temporary sibling folder and renamed into place when complete. With
    ``case_set``, also run the beam's accuracy case set and write ``case_set.md``.
    """
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    study = run(sweep=sweep, progress=progress)
    cases = case_set_text(beam_cases(), progress) if case_set else None
    with atomic_folder(output) as folder:
        written = write_outputs(study, folder, progress)
        if cases is not None:
            write_text(folder / "case_set.md", cases)
            print(cases)
            written.append(folder / "case_set.md")
    print("wrote " + ", ".join(str(output / p.name) for p in written))
