"""pyyeti's shipped Nastran data, read once: the outboard CB set and the NAS2CAM system run."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from nastran_data import D20, TOES_DOFS, TOES_SCALE

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import LoadCase
from recla.nastran.cb import read_craig_bampton
from recla.nastran.system import main_from_nas2cam, read_nas2cam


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
