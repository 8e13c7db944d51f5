"""The real model (pyyeti's outboard on its inboard, TOES liftoff) at one truncation.

The model is read by the temporary loader ``tests/real_model.py`` until ``recla import``
lands. Checked against Nastran's own numbers first (coupled eigenvalues, pyyeti's cbcheck),
then the accuracy criteria of docs/accuracy.md at 6 + 15 modes for the stiffness change.
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
import scipy.linalg as la

real_model = pytest.importorskip("real_model")
pytest.importorskip("pyyeti")

from recla.cla.coupling import couple  # noqa: E402
from recla.studies.accuracy import check, run_cases  # noqa: E402
from recla.studies.changes import dominant_mode, effective_mass_fractions  # noqa: E402


@pytest.fixture(scope="module")
def model():
    return real_model.model()


def test_coupled_modes_are_nastrans(model):
    """The 51 elastic roots below 150 Hz of the assembled system against nas2cam's lambda."""
    from pyyeti.nastran import op2

    nas = op2.rdnas2cam(str(real_model.data_folder() / "nas2cam"))
    system = couple(model.component, model.main)
    lam = la.eigvalsh(system.K, system.M)
    np.testing.assert_allclose(lam[6:57], nas["lambda"][0][6:57], rtol=1e-8)
    assert np.all(np.abs(lam[:6]) < (2 * np.pi * 1e-3) ** 2)  # six rigid-body modes
    assert model.transferred_mass < 1e-2 * real_model.COMPONENT_MASS


def test_mode_3_carries_84_percent_of_the_rx_mass(model):
    """pyyeti's cbcheck gives mode 3 83.77 % of the R1 mass about (600, 150, 150); the largest
    fraction over all rigid-body directions is at least that."""
    from pyyeti import cb

    nas = real_model._raw()["nastran_order"]
    b = nas["b"]
    with open(os.devnull, "w") as devnull, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = cb.cbcheck(devnull, nas["M"], nas["K"], b, b[:6], uset=nas["uset"],
                         uref=[600.0, 150.0, 150.0])
    r1 = float(out.effmass_percent.iloc[2, 3]) / 100
    fraction = effective_mass_fractions(model.component)[2]
    assert dominant_mode(model.component) == real_model.RX_MODE
    np.testing.assert_allclose(r1, 0.8377, atol=5e-5)
    assert r1 <= fraction < r1 + 0.01


@pytest.fixture(scope="module")
def rows():
    cases = real_model.cases(n_modes=(21,))
    only = cases.with_(changes={"stiffness": cases.changes["stiffness"]})
    return run_cases(only)


def test_auto_is_within_half_the_floor_on_element_forces(rows):
    ltm = [r for r in rows if r.group == "recovery/ltm"]
    assert len(ltm) == len(real_model.CASES)
    for r in ltm:
        assert r.error["enriched-residual"] <= r.floor / 2
        assert r.error["enriched"] <= r.floor / 2
        # the paper's methods sit on the floor: the original CLA's own truncation error
        assert 0.9 * r.floor < r.error["projection"] < 1.2 * r.floor


def test_trust_is_never_below_the_true_error_and_within_three_times(rows):
    checks = check(rows)
    assert checks.optimistic == []
    assert checks.beyond_three == []
