"""The real model: pyyeti's outboard (CB component) on its inboard (main), TOES liftoff.

TEMPORARY: this loader stands in for ``recla import`` until the Nastran branch (issue-nastran)
lands; it follows /work/scratch/nastran/FINDINGS.md and prototype.py and reads only the data
shipped inside the installed pyyeti package (``pyyeti/tests/cla_test_data_2020/``), with
pyyeti's own readers. Units kg-mm-s: forces in mN, accelerations in mm/s^2.

* **Component** (``outboard.op4/.asm/.pch``): 22 modal coordinates (16 fixed-interface modes to
  47 Hz and 6 residual vectors) and 24 boundary DOFs (grids 3, 11, 19, 27), permuted from
  Nastran's ``[b; q]`` to recla's ``[q; b]``. ``mug1`` is both the DTM (on d) and the ATM (on a);
  ``mef1`` (51 CBARs x 8 items) is the LTM, on d.
* **Main** (the residual a-set of ``nas2cam`` minus SE 101's contribution, through
  ``n2p.upasetpv``; 156 DOFs). TOES cases load main DOFs 30, 31, 102 and 104 with scales
  1, 0.1, 1, 0.1 (pyyeti's ``test_cla``); 2 % damping on every system mode.
* **The main's mass alone is slightly indefinite** (-2.04e-3 against 202; the coupled mass is
  definite, 5.55e-3). recla's main-structure check refuses it today; the Nastran branch relaxes
  that check. Until then :func:`model` moves that much mass along the negative direction from
  the component's boundary block to the main's (``D = c v_b v_b^T``): the coupled system is
  unchanged to roundoff (both halves are assembled on ``u_b``), the main becomes
  semidefinite, and the component keeps 99.9 % of its boundary mass along ``v_b``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import scipy.linalg as la

from recla.cla.coupling import LoadCase, MainStructure
from recla.cms.component import CraigBampton, Recovery

CASES = ("toes1", "toes2", "toes3", "toes4", "toes5", "toes6", "toes7")
"""The seven TOES liftoff cases of ``toes_ffns.mat``."""
LOADED_DOFS = np.array([30, 31, 102, 104])
"""Main DOFs (8, 1), (8, 2), (24, 1), (24, 3): pyyeti's ``test_cla`` liftoff forces."""
LOAD_SCALE = np.array([1.0, 0.1, 1.0, 0.1])
ZETA = 0.02
COMPONENT_MASS = 1.590384
"""The outboard's rigid-body mass (kg): pyyeti's cbcheck, geometry-based, FINDINGS.md 5."""
N_RIGID = 6
RX_MODE = 2
"""The fixed-interface mode (0-based; mode 3) carrying 84 % of the component's Rx mass."""


def data_folder() -> Path:
    """``pyyeti/tests/cla_test_data_2020/`` of the installed pyyeti."""
    import pyyeti

    return Path(pyyeti.__file__).parent / "tests" / "cla_test_data_2020"


@dataclass(frozen=True)
class RealModel:
    """The inboard main structure with its TOES cases and the outboard CB component."""

    main: MainStructure
    component: CraigBampton
    transferred_mass: float
    """How much boundary mass moved from the component to the main (kg, along ``v_b``)."""
    translations: np.ndarray
    """(4, 3): each interface grid's T1-T3 boundary coordinates (indices into ``u_b``)."""


@cache
def _raw() -> dict[str, object]:
    from pyyeti import nastran
    from pyyeti.nastran import n2p, op2, op4
    from scipy.io import loadmat

    d20 = data_folder()
    mats = op4.read(str(d20 / "outboard.op4"))
    uset, _, bset = nastran.asm2uset(str(d20 / "outboard.asm"))
    b, q = np.nonzero(bset)[0], np.nonzero(~bset)[0]
    perm = np.r_[q, b]
    M_c = mats["mxx"][np.ix_(perm, perm)]
    K_c = mats["kxx"][np.ix_(perm, perm)]
    tug1 = nastran.rddtipch(str(d20 / "outboard.pch"), "tug1")
    tef1 = nastran.rddtipch(str(d20 / "outboard.pch"), "tef1")
    nas = op2.rdnas2cam(str(d20 / "nas2cam"))
    pv = n2p.upasetpv(nas, 101)
    M0, K0 = nas["maa"][0].copy(), nas["kaa"][0].copy()
    M0[np.ix_(pv, pv)] -= nas["maa"][101]
    K0[np.ix_(pv, pv)] -= nas["kaa"][101]
    on_b = nas["uset"][101].index.get_level_values(1).to_numpy() != 0
    keep = np.setdiff1d(np.arange(M0.shape[0]), pv[~on_b])
    ffns = loadmat(str(d20 / "toes_ffns.mat"))
    return {
        "M_c": M_c, "K_c": K_c, "n_q": q.size,
        "nastran_order": {"M": mats["mxx"], "K": mats["kxx"], "uset": uset, "b": b},
        "boundary_ids": uset.index.to_frame().to_numpy().astype(np.int64)[b],
        "mug1": mats["mug1"][:, perm], "mef1": mats["mef1"][:, perm],
        "tug1": tug1, "tef1": tef1,
        "M_m": M0[np.ix_(keep, keep)], "K_m": K0[np.ix_(keep, keep)],
        "boundary": np.searchsorted(keep, pv[on_b]),
        "dof_ids": nas["uset"][0].index.to_frame().to_numpy().astype(np.int64)[keep],
        "time": np.asarray(ffns["t"], dtype=float).ravel(),
        "ffns": np.asarray(ffns["ffns"], dtype=float),
    }


def _symmetric(A: np.ndarray) -> np.ndarray:
    return (A + A.T) / 2


@cache
def model() -> RealModel:
    """The real model (see the module notes); cached."""
    raw = _raw()
    n_q = int(raw["n_q"])  # type: ignore[call-overload]
    M_c, K_c = _symmetric(raw["M_c"]), _symmetric(raw["K_c"])  # type: ignore[arg-type]
    M_m, K_m = _symmetric(raw["M_m"]), _symmetric(raw["K_m"])  # type: ignore[arg-type]
    boundary = np.asarray(raw["boundary"])
    # move the main's negative mass direction's deficit from the component to the main
    lam, U = la.eigh(M_m)
    v_b = U[boundary, 0] / np.linalg.norm(U[boundary, 0])
    transfer = 1.5 * max(-lam[0], 0.0)
    D = transfer * np.outer(v_b, v_b)
    M_m = M_m.copy()
    M_m[np.ix_(boundary, boundary)] += D
    M_c = M_c.copy()
    M_c[n_q:, n_q:] -= D
    tug1, tef1 = np.asarray(raw["tug1"]), np.asarray(raw["tef1"])
    mug1 = np.asarray(raw["mug1"])
    recovery = {
        "dtm": Recovery(matrix=mug1, on="d", labels=tuple(f"{g}-{c}" for g, c in tug1)),
        "atm": Recovery(matrix=mug1, on="a", labels=tuple(f"{g}-{c}" for g, c in tug1)),
        "ltm": Recovery(matrix=np.asarray(raw["mef1"]), on="d",
                        labels=tuple(f"CBAR {e} item {i}" for e, i in tef1)),
    }
    component = CraigBampton(M=M_c, K=K_c, n_modes=n_q, zeta=np.zeros(n_q),
                             recovery=recovery, units="kg-mm-s")
    time = np.asarray(raw["time"])
    ffns = np.asarray(raw["ffns"])
    loads = {name: LoadCase(time=time, dofs=LOADED_DOFS, force=LOAD_SCALE[:, None] * ffns[k])
             for k, name in enumerate(CASES)}
    main = MainStructure(M=M_m, K=K_m, boundary=boundary, zeta=ZETA, outputs=LOADED_DOFS,
                         loads=loads, dof_ids=np.asarray(raw["dof_ids"]), units="kg-mm-s")
    ids = np.asarray(raw["boundary_ids"])
    translations = np.array([np.nonzero((ids[:, 0] == g) & (ids[:, 1] <= 3))[0]
                             for g in np.unique(ids[:, 0])])
    return RealModel(main=main, component=component, transferred_mass=transfer,
                     translations=translations)


REAL_MODES = (21, 25, 57)
"""Truncations of the real model's cases (rigid modes included): to 29, 48 and 148 Hz."""


def cases(n_modes: tuple[int, ...] = REAL_MODES):  # -> ModelCases
    """The real model's accuracy cases (docs/accuracy.md): stiffness x 1.3, mass x 1.2,
    10 % of the outboard's mass on the interface grids, and mode 3 (84 % of the Rx mass)
    stiffened x 1.3."""
    from recla.studies import changes
    from recla.studies.accuracy import ModelCases
    from recla.studies.study import STUDY_METHODS

    m = model()
    a = m.component
    return ModelCases(
        name="real",
        main=m.main,
        original=a,
        changes={
            "stiffness": changes.stiffer(a, 1.3),
            "mass": changes.heavier(a, 1.2),
            "interface mass": changes.interface_mass(a, m.translations, 0.1 * COMPONENT_MASS),
            "local mode": changes.local_mode(a, 1.3),
        },
        n_modes=n_modes,
        methods=STUDY_METHODS,
    )
