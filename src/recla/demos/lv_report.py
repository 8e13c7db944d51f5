"""Writing the launch vehicle at scale: ``recla demo lv --dof N -o DIR``.

The folder holds the model files of a CLA at scale, and ``summary.json`` describing them::

    DIR/lv.h5           the shell LV (:mod:`recla.demos.lv_model`), sparse, with its loads
    DIR/sc.h5           the SC-LV demo's spacecraft, 13 fixed-interface modes
    DIR/sc_changed.h5   the same after the SC-LV demo's design change, paired by MAC
    DIR/summary.json    sizes, mass, and the eigen-solver cost estimate for 100 modes
    DIR/mesh.png        the mesh seen from the side, and the load cases

then, for example::

    recla cla DIR/lv.h5 DIR/sc.h5 -o cla.h5 --modes 100
    recla reanalyze cla.h5 DIR/sc_changed.h5 -o conv.h5 --method conversion
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import scipy.sparse as sp

from recla.cla.coupling import couple
from recla.demos import lv_model, sclv
from recla.dynamics.eigencost import EigenCost, estimate
from recla.io.atomic import atomic_folder, write_json
from recla.io.models import write_component, write_main
from recla.report.figures import save_figure
from recla.studies.study import Progress

N_MODES = 100
"""The system modes of the CLA the summary's cost estimate is for."""


def summary(model: lv_model.LaunchVehicleModel, n_system: int,
            cost: EigenCost) -> dict[str, Any]:
    """The contents of ``summary.json``."""
    main = model.main
    return {
        "lv_dofs": int(main.n_dofs),
        "system_dofs": n_system,
        "nodes": len(model.nodes),
        "facets_round": model.n_circ,
        "quads": model.n_quads,
        "beams": model.n_beams,
        "nonzeros_K": int(sp.csr_array(main.K).nnz),
        "lv_mass_kg": model.mass,
        "load_cases": {name: {"dofs": int(case.dofs.size), "samples": int(case.time.size)}
                       for name, case in main.loads.items()},
        "eigen_cost_100_modes": {"path": cost.path, "dense_s": cost.dense_seconds,
                                 "sparse_s": cost.sparse_seconds, "lu_fill": cost.fill},
    }


def mesh_figure(model: lv_model.LaunchVehicleModel) -> Any:
    """The nodes seen along y, each section in its colour, and the two load cases' forces."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 6), layout="constrained")
    ax, loads = fig.subplots(1, 2, width_ratios=[1, 1.6])
    xyz = model.nodes
    front = xyz[:, 1] <= 1e-9
    for s in lv_model.SECTIONS:
        inside = front & (xyz[:, 2] >= s.z0 - 1e-9) & (xyz[:, 2] <= s.z1 + 1e-9)
        ax.plot(xyz[inside, 0], xyz[inside, 2], ".", markersize=1.5, label=s.name)
    ax.set_aspect("equal")
    ax.set_xticks([-2, 0, 2])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{model.main.n_dofs} DOFs, {model.n_quads} shells, {model.n_beams} beams",
                 fontsize=9)
    ax.legend(fontsize=8, markerscale=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    for name, case in model.main.loads.items():
        loads.plot(case.time, case.force.sum(axis=0) / 1e3, label=f"{name} (sum of forces)")
    loads.set_xlabel("time (s)")
    loads.set_ylabel("force (kN)")
    loads.set_yscale("symlog", linthresh=10.0)
    loads.legend(fontsize=8)
    return fig


def main(output: str | Path, dof: int = 100_000, progress: Progress | None = None) -> None:
    """``recla demo lv --dof N -o DIR``: build the models and write them to ``DIR``.

    ``DIR`` is built in a temporary sibling folder and renamed into place when complete.
    """
    say = progress or (lambda message: None)
    say(f"shell launch vehicle of about {dof} DOFs")
    model = lv_model.launch_vehicle(dof)
    say(f"{model.main.n_dofs} DOFs: {model.n_quads} shells, {model.n_beams} beams; "
        "reduce the SC-LV spacecraft before and after its change, pair by MAC")
    parts = sclv.components("full")
    system = couple(parts.original, model.main)
    cost = estimate(system.M, system.K, N_MODES)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    with atomic_folder(output) as folder:
        write_main(folder / "lv.h5", model.main)
        write_component(folder / "sc.h5", parts.original)
        write_component(folder / "sc_changed.h5", parts.paired)
        write_json(folder / "summary.json", summary(model, int(system.K.shape[0]), cost))
        save_figure(mesh_figure(model), folder / "mesh.png")
    print(f"wrote {output}/lv.h5 ({model.main.n_dofs} DOFs), sc.h5, sc_changed.h5, "
          "summary.json, mesh.png")
