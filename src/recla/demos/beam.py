"""The paper's beam demonstration (Tables 1-2, Figs. 1-3).

Two 0.45 m beams, four elements each, form a free-free 0.9 m beam (Fig. 1). Beam A (points
1-5) is the spacecraft, a Craig-Bampton component with its boundary at point 5; beam B (points
5-9) is the launch vehicle. Mass is lumped on the translations (m/2 at each end point, m inside,
m = 13.2/4 kg); rotations are massless and torsion is constrained, so each point keeps five
DOFs and the coupled beam has five rigid-body modes. The design change doubles beam A's
stiffness. Point 9 is driven laterally (x) by Table 2's force for 1 s, and the response of the
spacecraft tip (point 1, x) is predicted by every reanalysis method (the paper's projection and
conversion, and the residual-flexibility and enrichment methods beyond it) from an original CLA
keeping 5 rigid + 2 and 5 rigid + 8 elastic modes.

Calibration (METHOD.md): EI = 99.47 N m^2 and EA = 9.43e6 N reproduce the component column of
Table 1; the printed "EI = 560" does not. The entire-structure column is the coupled beam with
beam A at twice the stiffness of beam B, i.e. the system after the change. Both readings are
reported, with the system frequencies before and after the change.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cla.coupling import LoadCase, MainStructure
from recla.cms.component import CraigBampton, FEComponent
from recla.cms.craig_bampton import craig_bampton
from recla.fe.assembly import assemble, dofs_of, line_mesh, remove_dofs
from recla.fe.elements import BeamSection
from recla.studies.study import Output, Progress, Scenario, Study, run_study

LENGTH = 0.45
"""Length of each beam (m)."""
N_ELEMENTS = 4
TOTAL_MASS = 13.2
"""Mass of each beam (kg)."""
EI = 99.47
"""Bending stiffness (N m^2), calibrated to Table 1."""
EA = 9.43e6
"""Axial stiffness (N), calibrated to Table 1."""
STIFFNESS_CHANGE = 2.0
"""The design change: beam A's stiffness is doubled."""
FORCE_HZ = (8.0, 20.0)
FORCE_AMPLITUDE = (1.0, 1.0)
DURATION = 1.0
DT = 1e-4
"""Time step (s); forces are piecewise linear between samples and the response is exact."""
N_RIGID = 5
ELASTIC_CASES = (2, 8)
"""Elastic system modes kept in the original CLA (Figs. 2 and 3)."""

PAPER_COMPONENT_HZ = (4.947, 4.947, 29.08, 29.08, 77.0, 77.0, 134.2, 134.2, 313.0, 891.4, 1334.0,
                      1573.0)
PAPER_SYSTEM_HZ = (0.0, 0.0, 0.0, 0.0, 0.0, 8.867, 8.867, 24.77, 24.77, 45.93, 45.93, 75.53, 75.53)

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry")
"""The five DOFs kept at each point (torsion ``rz`` about the beam axis z is constrained)."""
TIP_DISPLACEMENT = ("dtm", 0)
TIP_ACCELERATION = ("atm", 0)
"""Recovery matrix and row of the spacecraft tip, point 1, x."""


def beam_matrices(stiffness: float = 1.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(M, K)`` of one beam along z, torsion removed: 5 points x 5 DOFs, point k at 5k."""
    m = TOTAL_MASS / LENGTH
    section = BeamSection(EA=EA, EIy=EI, EIz=EI, GJ=1.0, mass_per_length=m).scaled(stiffness)
    model = line_mesh([0, 0, 0], [0, 0, LENGTH], N_ELEMENTS, section, mass="lumped")
    K, M = assemble(model)
    K_f, M_f, _ = remove_dofs(K, M, dofs_of(range(N_ELEMENTS + 1), "rz"))
    return M_f.toarray(), K_f.toarray()


def component_fe(stiffness: float = 1.0) -> FEComponent:
    """Beam A, the spacecraft: points 1-5, boundary at point 5, outputs at the tip (point 1)."""
    M, K = beam_matrices(stiffness)
    n = len(DOF_NAMES)
    nodes = np.column_stack([np.zeros((2, N_ELEMENTS + 1)).T,
                             np.linspace(0.0, LENGTH, N_ELEMENTS + 1)])
    return FEComponent(
        M=M,
        K=K,
        boundary=np.arange(4 * n, 5 * n),
        outputs=np.arange(n),
        output_labels=tuple(f"point 1 {c}" for c in DOF_NAMES),
        xyz=np.repeat(nodes, n, axis=0),
        components=np.tile(np.arange(1, n + 1), N_ELEMENTS + 1),
    )


def excitation(time: NDArray[np.float64]) -> NDArray[np.float64]:
    """Table 2: ``F(t) = A1 cos(w1 t) + A2 cos(w2 t)`` (N)."""
    return sum(
        (A * np.cos(2 * np.pi * f * time) for A, f in zip(FORCE_AMPLITUDE, FORCE_HZ, strict=True)),
        start=np.zeros_like(time),
    )


def main_structure(dt: float = DT) -> MainStructure:
    """Beam B, the launch vehicle: points 5-9, joined at point 5, driven at point 9 in x."""
    M, K = beam_matrices()
    n = len(DOF_NAMES)
    time = np.arange(round(DURATION / dt) + 1, dtype=np.float64) * dt
    lateral = LoadCase(time=time, dofs=np.array([4 * n]), force=excitation(time)[None, :])
    return MainStructure(
        M=M, K=K, boundary=np.arange(n), zeta=0.0, outputs=np.array([4 * n, 0]),
        loads={"lateral": lateral},
    )


OUTPUTS: dict[str, Output] = {
    "tip_displacement": ("lateral", *TIP_DISPLACEMENT),
    "tip_acceleration": ("lateral", *TIP_ACCELERATION),
}
"""The histories the tables and figures show: the spacecraft tip, x."""


def components() -> tuple[CraigBampton, CraigBampton]:
    """Beam A before and after the change, as CB models keeping every mode."""
    out = []
    for stiffness in (1.0, STIFFNESS_CHANGE):
        fe = component_fe(stiffness)
        out.append(craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs,
                                 output_labels=fe.output_labels))
    return out[0], out[1]


def scenario(dt: float = DT) -> Scenario:
    """The demonstration as a :class:`~recla.studies.study.Scenario`."""
    original, changed = components()
    return Scenario(
        main=main_structure(dt), original=original, changed=changed, n_rigid=N_RIGID,
        elastic_cases=ELASTIC_CASES, outputs=OUTPUTS,
    )


def run(dt: float = DT, sweep: bool = True, progress: Progress | None = None) -> Study:
    """Run the whole demonstration in memory.

    Parameters
    ----------
    dt : float
        Time step (s).
    sweep : bool
        Also sweep the number of retained elastic modes (for the error and trust figures).
    progress : callable, optional
        Called with a short message at each step (the command prints them).
    """
    return run_study(scenario(dt), sweep, progress)


def summary(study: Study) -> dict[str, Any]:
    """The contents of ``summary.json``."""
    return {
        "table1": {
            "component_hz": study.component_hz.tolist(),
            "system_hz": study.changed_system_hz[:13].tolist(),
            "system_before_change_hz": study.system_hz[:13].tolist(),
            "paper_component_hz": list(PAPER_COMPONENT_HZ),
            "paper_system_hz": list(PAPER_SYSTEM_HZ),
        },
        "cases": study.cases(ELASTIC_CASES),
        "truncation_floor": study.per_truncation("floor", ELASTIC_CASES),
        "frequency_error_pct": study.per_truncation("frequency_error_pct", ELASTIC_CASES),
        "trust": study.per_truncation("trust", ELASTIC_CASES),
        "sweep": study.sweep.as_dict() if study.sweep else {},
    }

