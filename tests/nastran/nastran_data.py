"""pyyeti's shipped Nastran data and fixtures reading it once: the outboard CB set and the
NAS2CAM system run, with the TOES load of pyyeti's CLA tutorial. Test modules import the
fixtures they use (a conftest here would shadow the top-level one)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import pyyeti

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import LoadCase
from recla.nastran.cb import read_craig_bampton
from recla.nastran.system import main_from_nas2cam, read_nas2cam

DATA = Path(pyyeti.__file__).parent / "tests"
D20 = DATA / "cla_test_data_2020"
EXT = DATA / "nas2cam_extseout"
TOES_DOFS = [[8, 1], [8, 2], [24, 1], [24, 3]]
TOES_SCALE = np.array([1.0, 0.1, 1.0, 0.1])


@pytest.fixture(scope="session")
def outboard():
    return read_craig_bampton(D20 / "outboard.op4", D20 / "outboard.asm", D20 / "outboard.pch",
                              units="kg-mm-s")


@pytest.fixture(scope="session")
def nas():
    return read_nas2cam(D20 / "nas2cam")


@pytest.fixture(scope="session")
def inboard(nas):
    """The inboard (residual less SE 101) with TOES case 1 (starts at 0) on the pyyeti
    tutorial's DOFs, 2 % damping."""
    from scipy.io import loadmat

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        main = main_from_nas2cam(nas, 101, zeta=0.02, units="kg-mm-s")
    toes = loadmat(str(D20 / "toes_ffns.mat"))
    time, ffns = toes["t"].ravel(), toes["ffns"]
    ids = {(int(g), int(c)): k for k, (g, c) in enumerate(main.dof_ids)}
    dofs = np.array([ids[tuple(p)] for p in TOES_DOFS])
    case = LoadCase(time=time, dofs=dofs, force=TOES_SCALE[:, None] * ffns[0][None, :])
    return main.with_(loads={"toes_1": case}, outputs=dofs)


@pytest.fixture(scope="session")
def inboard_toeco(inboard):
    """The inboard with TOES case 1 (from rest) and TOECO case 1 (engine cutoff: 7000 mN at
    t = 0, down to 0 by the end), which starts in static equilibrium, on the same DOFs."""
    from scipy.io import loadmat

    toeco = loadmat(str(D20 / "toeco_ffns.mat"))
    time, ffns = toeco["t"].ravel(), toeco["ffns"]
    toes = inboard.loads["toes_1"]
    case = LoadCase(time=time, dofs=toes.dofs, force=TOES_SCALE[:, None] * ffns[0][None, :],
                    initial="static")
    return inboard.with_(loads={"toes_1": toes, "toeco_1": case})
