"""The real-model demonstration: pyyeti's outboard (a Nastran CB set) on the real inboard.

pyyeti ships a small real CLA data set (``tests/cla_test_data_2020``, kg-mm-s): the outboard
as external superelement 101 (``outboard.op4/.asm/.pch``), the system run (``nas2cam``) and
forcing functions (``toes_ffns.mat``). The demonstration imports them as a user would
(:mod:`recla.nastran`), checks the component (:mod:`recla.cms.checks`), runs the study of
:mod:`recla.studies.study`: full CLAs before and after a design change, truncated CLAs with
residual flexibility, every reanalysis method against the full re-run, and a sweep of the
modes kept.

The design change is a 30 % stiffer outboard: every fixed-interface stiffness and the
boundary stiffness scaled by 1.3 (the CB model of the outboard's FE model with every modulus
1.3 times larger; the mode shapes and the mass are unchanged), so its element forces
(``ltm``) scale by 1.3 and its interface forces follow the new ``K_bb``
(:func:`recla.studies.changes.stiffer`, the case set's ``stiffness`` change). The load is
TOES (a thrust oscillation event, which starts from rest) on the inboard DOFs of pyyeti's CLA
tutorial. TOECO (engine cutoff) starts under load and needs static initial conditions
(``/loads/<case>/@initial = "static"``); it is left out until recla has them.
"""

from __future__ import annotations

import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import MainStructure
from recla.cms.checks import ModelCheck, check_model
from recla.cms.component import CraigBampton
from recla.nastran.cb import read_craig_bampton
from recla.nastran.lazy import pyyeti
from recla.nastran.loads import loads_from_table, read_loads
from recla.nastran.system import read_main_structure
from recla.studies import changes
from recla.studies.study import Output, Progress, Scenario, Study, run_study
from recla.values import Value

STIFFNESS_CHANGE = 1.3
"""The design change: the outboard 30 % stiffer."""
UNITS = "kg-mm-s"
ZETA = 0.02
"""Damping ratio of every system mode (pyyeti's CLA tutorial)."""
N_RIGID = 6
ELASTIC_CASES = (10, 24)
"""Elastic system modes kept in the original CLA: to about 12 Hz, and to about 33 Hz."""
SWEEP_ELASTIC = (4, 8, 10, 16, 20, 24, 30, 36, 42, 51)
"""Elastic-mode counts of the sweep (whole clusters only are used)."""
REFERENCE = (600.0, 150.0, 150.0)
"""The rigid-body mass's reference point: the centre of the interface (mm)."""
CASES = (0, 1)
"""The TOES cases run (rows of ``ffns``)."""

LOADS_SPEC = """\
# TOES (thrust oscillation), as in pyyeti's CLA tutorial: one history per case on the
# inboard's grids 8 and 24 (mN), axial with a 10 % lateral component.
outputs = [[8, 1], [24, 3], [3, 1]]

[histories.toes]
file = "{mat}"
time = "t"
values = "ffns"

[cases.toes]
history = "toes"
rows = {rows}
dofs = [[8, 1], [8, 2], [24, 1], [24, 3]]
scale = [1.0, 0.1, 1.0, 0.1]
"""


def data_folder() -> Path:
    """pyyeti's CLA test data (installed with pyyeti)."""
    return Path(pyyeti().nastran.__file__).parent.parent / "tests" / "cla_test_data_2020"


def loads_spec(data: Path, rows: tuple[int, ...] = CASES) -> str:
    """The ``--loads`` TOML spec of the demonstration (``rows``: the TOES cases, 0-based)."""
    return LOADS_SPEC.format(mat=(data / "toes_ffns.mat").as_posix(), rows=list(rows))


def outputs(component: CraigBampton) -> dict[str, Output]:
    """The histories the tables and figures show: the outboard's tip and a bar force."""
    dtm, ltm = component.recovery["dtm"].labels, component.recovery["ltm"].labels
    return {
        "tip_x_acceleration": ("toes_1", "atm", dtm.index("grid 48 T1")),
        "tip_z_acceleration": ("toes_1", "atm", dtm.index("grid 48 T3")),
        "tip_x_displacement": ("toes_1", "dtm", dtm.index("grid 48 T1")),
        "bar_axial_force": ("toes_1", "ltm", ltm.index("CBAR 1 item 7")),
    }


@dataclass(frozen=True, eq=False, kw_only=True)
class NastranStudy(Value):
    """The imported models, the check and the study (see :func:`run`)."""

    main: MainStructure
    original: CraigBampton
    changed: CraigBampton
    check: ModelCheck
    scenario: Scenario
    study: Study
    spec: str


def models(spec_path: Path, data: Path | None = None) -> tuple[MainStructure, CraigBampton]:
    """Import the inboard (with the spec's loads) and the outboard, as ``recla import`` does."""
    data = data or data_folder()
    main = inboard(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)  # reported by the check
        loads, outs = read_loads(spec_path, main)
    return main.with_(loads=loads, outputs=outs), outboard(data)


def imported_models(
    rows: tuple[int, ...] = CASES, data: Path | None = None
) -> tuple[MainStructure, CraigBampton]:
    """:func:`models` with the spec :func:`loads_spec` of the TOES ``rows`` kept in memory."""
    data = data or data_folder()
    main = inboard(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        loads, outs = loads_from_table(tomllib.loads(loads_spec(data, rows)), main, data)
    return main.with_(loads=loads, outputs=outs), outboard(data)


def outboard(data: Path) -> CraigBampton:
    """The outboard, as ``recla import cb outboard.op4 --asm --pch`` reads it."""
    return read_craig_bampton(data / "outboard.op4", data / "outboard.asm",
                              data / "outboard.pch", units=UNITS)


def inboard(data: Path) -> MainStructure:
    """The inboard without loads, as ``recla import main nas2cam --se 101`` reads it (its
    mass alone slightly indefinite: the warning is the model check's to report)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        return read_main_structure(data / "nas2cam", 101, zeta=ZETA, units=UNITS)


def stiffer(original: CraigBampton) -> CraigBampton:
    """The design change: every stiffness times :data:`STIFFNESS_CHANGE`, element forces and
    interface forces with it (:func:`recla.studies.changes.stiffer`)."""
    return changes.stiffer(original, STIFFNESS_CHANGE)


def run(spec_path: Path, sweep: bool = True, progress: Progress | None = None) -> NastranStudy:
    """Import, check and run the study (in memory; ``spec_path`` is the loads spec)."""
    say = progress or (lambda message: None)
    say("import the outboard (CB set) and the inboard (NAS2CAM less SE 101)")
    main, original = models(spec_path)
    changed = stiffer(original)
    scenario = Scenario(
        main=main, original=original, changed=changed, n_rigid=N_RIGID,
        elastic_cases=ELASTIC_CASES, outputs=outputs(original),
        sweep_elastic=SWEEP_ELASTIC if sweep else (),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        study = run_study(scenario, sweep, say)
    return NastranStudy(main=main, original=original, changed=changed,
                        check=check_model(original, np.asarray(REFERENCE)), scenario=scenario,
                        study=study, spec=spec_path.read_text(encoding="utf-8"))
