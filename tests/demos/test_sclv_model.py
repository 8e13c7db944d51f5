"""The spacecraft-launch vehicle model of the paper's second demonstration: its key properties."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl

from recla.cla.coupling import couple
from recla.demos import sclv_model as sclv
from recla.dynamics.modal import normal_modes
from recla.errors import InputError
from recla.reanalysis.pairing import pair_modes


@pytest.fixture(scope="module")
def small() -> dict:
    """The small model: FE, CB before and after the change, the LV and the coupled modes."""
    main = sclv.main_structure(size="small")
    cb = sclv.spacecraft_cb(size="small")
    system = couple(cb, main)
    return {
        "fe": sclv.spacecraft_fe(size="small"),
        "cb": cb,
        "changed": sclv.spacecraft_cb(sclv.DESIGN_CHANGE, size="small"),
        "main": main,
        "modes": normal_modes(system.M, system.K, n_modes=sclv.N_RIGID + sclv.N_ELASTIC),
    }


@pytest.fixture(scope="module")
def full_cb() -> tuple:
    """The full-size SC in CB form, before and after the change."""
    return sclv.spacecraft_cb(), sclv.spacecraft_cb(sclv.DESIGN_CHANGE)


def test_coupled_system_has_exactly_five_rigid_modes(small):
    hz = small["modes"].frequency_hz
    assert small["modes"].n_rigid == sclv.N_RIGID
    assert np.all(hz[: sclv.N_RIGID] == 0)
    assert 1.5 < hz[sclv.N_RIGID] < 2.0  # the first LV bending pair, Table 4's 1.73/1.79 Hz
    assert hz[-1] < 25.0


def test_torsion_is_constrained_on_the_lv_and_at_the_interface(small):
    lv = sclv.launch_vehicle("small")
    assert lv.M.shape == (5 * len(lv.nodes),) * 2
    assert normal_modes(lv.M, lv.K, n_modes=7).n_rigid == 5
    fe = small["fe"]
    assert fe.boundary.size == 5
    assert fe.M.shape[0] % 6 == 5  # 6 DOFs per SC node but the interface's rz
    assert small["main"].boundary.tolist() == [lv.dof(lv.interface, c) for c in sclv.DOF_NAMES]


@pytest.mark.parametrize("which", ["lv", "sc"])
def test_matrices_are_symmetric_positive_semidefinite(small, which):
    if which == "lv":
        M, K = small["main"].M.toarray(), small["main"].K.toarray()
    else:
        M, K = small["fe"].M.toarray(), small["fe"].K.toarray()
    for A in (M, K):
        np.testing.assert_allclose(A, A.T, rtol=0, atol=1e-9 * np.abs(A).max())
        lam = sl.eigvalsh(A)
        assert lam[0] > -1e-9 * lam[-1]
    if which == "lv":
        assert sl.eigvalsh(M)[0] > 0  # every LV DOF carries mass or rotary inertia


@pytest.mark.parametrize("change", [sclv.NO_CHANGE, sclv.DESIGN_CHANGE])
def test_sc_mass_is_the_documented_sum_of_parts(small, change):
    cb = small["cb"] if change is sclv.NO_CHANGE else small["changed"]
    n_i = cb.n_modes
    rigid = cb.M[n_i : n_i + 3, n_i : n_i + 3]
    np.testing.assert_allclose(rigid, sclv.spacecraft_mass(change) * np.eye(3), atol=1e-6)
    assert sclv.spacecraft_mass() == pytest.approx(3053.0)  # a 3 t class comsat


def test_lv_mass_is_the_liftoff_mass(small):
    M = small["main"].M.diagonal()
    assert M[0::5].sum() == pytest.approx(289e3)  # H-IIA 202, without payload


def test_full_size_fixed_interface_frequencies_lie_in_the_target_band(full_cb):
    hz = full_cb[0].frequency_hz
    assert hz.size == sclv.N_COMPONENT_MODES
    assert 2.5 < hz[0] and hz[-1] < 70.0
    assert np.all(hz[:3] < 10.0) and hz[3] > 15.0  # appendages, then the body (Table 3)
    np.testing.assert_allclose(hz[:4], sclv.PAPER_TABLE3[0][:4], rtol=0.05)


@pytest.mark.parametrize("size", ["small", "full"])
def test_design_change_reorders_component_modes(small, full_cb, size):
    original, changed = (small["cb"], small["changed"]) if size == "small" else full_cb
    pairing = pair_modes(original, changed)
    swapped = [(k, l) for k in range(13) for l in range(k + 1, 13)
               if pairing.order[k] > pairing.order[l] and min(pairing.mac[[k, l]]) > 0.8]
    assert swapped
    assert np.max(np.abs(changed.frequency_hz / original.frequency_hz - 1)) > 0.3


def test_design_change_factors_and_identity(small):
    factors = np.array(list(sclv.DESIGN_CHANGE.factors().values()))
    assert np.all((factors >= 0.5) & (factors <= 1.5))
    assert len({tuple(f) for f in factors}) == len(factors)  # different per part
    assert sclv.DesignChange() == sclv.NO_CHANGE
    again = sclv.spacecraft_cb(sclv.NO_CHANGE, size="small")
    np.testing.assert_allclose(again.frequency_hz, small["cb"].frequency_hz, rtol=1e-10)
    assert pair_modes(small["cb"], again).is_identity
    with pytest.raises(InputError, match="array"):
        sclv.DesignChange(array=(0.0, 1.0))


def test_outputs_start_with_the_typical_point(small):
    fe = small["fe"]
    labels = fe.output_labels
    assert labels[:3] == tuple(f"platform corner +x+y {c}" for c in ("ux", "uy", "uz"))
    assert labels[sclv.SHOCK_ROW].endswith(" uz") and labels[sclv.NORMAL_ROW].endswith(" ux")
    assert len(labels) == fe.outputs.size >= 3 * 15
    assert np.unique(fe.outputs).size == fe.outputs.size
    assert small["cb"].recovery["dtm"].matrix.shape == (fe.outputs.size, small["cb"].n_c)


def test_load_cases_are_tail_shocks(small):
    main = small["main"]
    lv = sclv.launch_vehicle("small")
    ignition, meco = main.loads["ignition"], main.loads["meco"]
    assert ignition.dt == pytest.approx(sclv.DT)
    assert ignition.time[-1] == pytest.approx(sclv.DURATION)
    assert ignition.dofs.tolist() == [lv.dof(k, "uz") for k in lv.booster_tails]
    np.testing.assert_allclose(ignition.force[:, -1], sclv.SRB_THRUST)
    assert np.all(ignition.force[:, 0] == 0)
    late = np.argmax(ignition.force > 0, axis=1)
    assert late[1] - late[0] == round(sclv.IGNITION_DELAY / sclv.DT)  # the -x booster lags
    assert meco.dofs.tolist() == [lv.dof(lv.tail, "uz")]
    assert meco.force[0, 0] == 0 and meco.force[0, -1] == pytest.approx(-sclv.CORE_THRUST)
    assert main.zeta == sclv.ZETA


def test_full_size_coupled_dof_count_is_the_papers():
    main = sclv.main_structure(size="full")
    n = sclv.N_COMPONENT_MODES + main.M.shape[0]
    assert n == 1363
    assert abs(n - sclv.PAPER_N_DOF) <= 3
