"""The paper's spacecraft-launch-vehicle demonstration (Tables 3-4, Figs. 4-6).

The model is :mod:`recla.demos.sclv_model`: a free-free H-IIA-like stick with two boosters
(torsion constrained) and a beam, plate and mass spacecraft reduced by Craig-Bampton to
13 fixed-interface modes at one interface node. The design change scales each spacecraft
part's stiffness and mass by a factor in [0.5, 1.5]; it reorders the component modes, so the
changed modes are paired to the original slots by MAC on the recovery shapes (with sign
alignment) before any reanalysis. A tail shock, the delayed ignition of one booster, drives the
system, and the response of a typical spacecraft point is predicted along the shock (z, Fig. 5)
and normal to it (x, Fig. 6) by every method from an original CLA keeping 5 rigid + 8 elastic
system modes, as in the paper. A sweep keeps 8 to 60 modes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cms.component import CraigBampton
from recla.demos import sclv_model as model
from recla.reanalysis.methods import Method
from recla.reanalysis.pairing import Pairing, pair_modes, paired, pairing_table
from recla.reanalysis.solve import reduce_changed_system
from recla.studies.study import Output, Progress, Scenario, Study, run_study
from recla.values import Value

ELASTIC_CASES = (model.N_ELASTIC, 40)
"""Elastic system modes kept in the original CLA: the paper's 5 rigid + 8 elastic, and a
truncation at about 45 Hz that resolves the spacecraft's axial modes."""
SWEEP_MODES = (8, 60)
"""The sweep's range of retained system modes, rigid ones included."""

OUTPUTS: dict[str, Output] = {
    "shock_displacement": ("ignition", "dtm", model.SHOCK_ROW),
    "normal_displacement": ("ignition", "dtm", model.NORMAL_ROW),
    "shock_acceleration": ("ignition", "atm", model.SHOCK_ROW),
    "normal_acceleration": ("ignition", "atm", model.NORMAL_ROW),
    "meco_shock_acceleration": ("meco", "atm", model.SHOCK_ROW),
}
"""The histories the tables and figures show: the typical point (a platform corner)."""


@dataclass(frozen=True, eq=False, kw_only=True)
class SclvComponents(Value):
    """The spacecraft before and after the change, and how the changed modes were paired.

    Attributes
    ----------
    original : CraigBampton
    changed : CraigBampton
        In the changed model's own (ascending) order.
    pairing : Pairing
        MAC pairing of ``changed`` to the original slots, on the ``dtm`` shapes.
    """

    original: CraigBampton
    changed: CraigBampton
    pairing: Pairing

    @property
    def paired(self) -> CraigBampton:
        """The changed component in the original slots."""
        return paired(self.changed, self.pairing)


def components(size: model.Size = "full") -> SclvComponents:
    """Reduce the spacecraft before and after the change, and pair the changed modes."""
    original = model.spacecraft_cb(model.NO_CHANGE, size)
    changed = model.spacecraft_cb(model.DESIGN_CHANGE, size)
    return SclvComponents(
        original=original, changed=changed, pairing=pair_modes(original, changed)
    )


def scenario(
    size: model.Size = "full", dt: float = model.DT, pair: bool = True,
    parts: SclvComponents | None = None,
) -> Scenario:
    """The demonstration as a :class:`~recla.studies.study.Scenario`.

    Parameters
    ----------
    size : {"full", "small"}
        Model size; ``"small"`` is the same topology on coarse meshes, for tests.
    dt : float
        Time step (s).
    pair : bool
        Pair the changed modes by MAC (the default), or keep them slot by slot.
    parts : SclvComponents, optional
        The reduced components, if already computed.
    """
    parts = parts or components(size)
    changed = parts.paired if pair else parts.changed
    lo, hi = SWEEP_MODES
    return Scenario(
        main=model.main_structure(dt, size=size),
        original=parts.original,
        changed=changed,
        n_rigid=model.N_RIGID,
        elastic_cases=ELASTIC_CASES,
        outputs=OUTPUTS,
        sweep_elastic=tuple(range(lo - model.N_RIGID, hi - model.N_RIGID + 1)),
    )


@dataclass(frozen=True, eq=False, kw_only=True)
class SclvStudy(Value):
    """The study, its scenario, the components and the model's size (see :func:`run`)."""

    study: Study
    scenario: Scenario
    parts: SclvComponents
    n_dof: int
    predicted_hz: dict[Method, NDArray[np.float64]]
    size: model.Size = "full"


def run(
    size: model.Size = "full", dt: float = model.DT, sweep: bool = True,
    progress: Progress | None = None,
) -> SclvStudy:
    """Run the whole demonstration in memory."""
    progress = progress or (lambda message: None)
    progress(f"reduce the spacecraft before and after the change ({size} size); pair by MAC")
    parts = components(size)
    s = scenario(size, dt, parts=parts)
    study = run_study(s, sweep, progress)
    package = study.truncations[model.N_ELASTIC].package
    predicted = {m: reduce_changed_system(package, s.changed, m).frequency_hz
                 for m in s.methods}
    n_dof = parts.original.n_modes + s.main.K.shape[0]
    return SclvStudy(
        study=study, scenario=s, parts=parts, n_dof=n_dof, predicted_hz=predicted, size=size
    )


def table3(result: SclvStudy) -> dict[str, Any]:
    """Component frequencies before and after the change, with the MAC pairing."""
    parts = result.parts
    return {
        "before_hz": parts.original.frequency_hz.tolist(),
        "after_hz": parts.changed.frequency_hz.tolist(),
        "pairing": pairing_table(parts.pairing, parts.original.frequency_hz,
                                 parts.changed.frequency_hz),
        "paper_before_hz": list(model.PAPER_TABLE3[0]),
        "paper_after_hz": list(model.PAPER_TABLE3[1]),
    }


def table4(result: SclvStudy) -> dict[str, Any]:
    """System frequencies before and after the change, and what each method predicts."""
    n = model.N_RIGID + model.N_ELASTIC
    study = result.study
    return {
        "before_hz": study.system_hz[:n].tolist(),
        "after_hz": study.changed_system_hz[:n].tolist(),
        "predicted_hz": {m: f[:n].tolist() for m, f in result.predicted_hz.items()},
        "paper_before_hz": list(model.PAPER_TABLE4[0]),
        "paper_after_hz": list(model.PAPER_TABLE4[1]),
    }


def summary(result: SclvStudy) -> dict[str, Any]:
    """The contents of ``summary.json``."""
    study = result.study
    return {
        "model": {"n_dof": result.n_dof, "component_modes": result.parts.original.n_modes},
        "paper_model": {"n_dof": model.PAPER_N_DOF, "component_modes": 13},
        "table3": table3(result),
        "table4": table4(result),
        "cases": study.cases(ELASTIC_CASES),
        "truncation_floor": study.per_truncation("floor", ELASTIC_CASES),
        "frequency_error_pct": study.per_truncation("frequency_error_pct", ELASTIC_CASES),
        "trust": study.per_truncation("trust", ELASTIC_CASES),
        "true_error": study.per_truncation("true_error", ELASTIC_CASES),
        "sweep": study.sweep.as_dict() if study.sweep else {},
    }

