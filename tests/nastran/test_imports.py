"""The imports equal pyyeti's own readings; coupled frequencies equal Nastran's lambda."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg as la
from nastran_data import D20, EXT, inboard, nas, outboard  # noqa: F401
from pyyeti import nastran
from pyyeti.nastran import n2p, op4

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import couple
from recla.cms.checks import geometric_rigid_body_modes
from recla.dynamics.modal import normal_modes
from recla.io.models import read_component, read_main, write_component, write_main
from recla.nastran.cb import read_craig_bampton
from recla.nastran.system import nas2cam_basename


def test_cb_import_is_pyyetis_reading_in_q_b_order(outboard):
    mats = op4.read(str(D20 / "outboard.op4"))
    uset, _, bset = nastran.asm2uset(str(D20 / "outboard.asm"))
    b, q = np.flatnonzero(bset), np.flatnonzero(~bset)
    perm = np.r_[q, b]
    assert (outboard.n_modes, outboard.n_b) == (22, 24)
    np.testing.assert_array_equal(outboard.M, mats["mxx"][np.ix_(perm, perm)])
    np.testing.assert_array_equal(outboard.K, mats["kxx"][np.ix_(perm, perm)])
    np.testing.assert_array_equal(outboard.recovery["dtm"].matrix, mats["mug1"][:, perm])
    np.testing.assert_array_equal(outboard.recovery["atm"].matrix, mats["mug1"][:, perm])
    np.testing.assert_array_equal(outboard.recovery["ltm"].matrix, mats["mef1"][:, perm])
    assert [outboard.recovery[n].on for n in ("dtm", "atm", "ltm")] == ["d", "a", "d"]
    tug1 = nastran.rddtipch(str(D20 / "outboard.pch"), "tug1")
    tef1 = nastran.rddtipch(str(D20 / "outboard.pch"), "tef1")
    comps = ["T1", "T2", "T3", "R1", "R2", "R3"]
    assert outboard.recovery["dtm"].labels == tuple(f"grid {g} {comps[c - 1]}" for g, c in tug1)
    assert outboard.recovery["ltm"].labels == tuple(f"CBAR {e} item {i}" for e, i in tef1)
    np.testing.assert_array_equal(outboard.geometry.ids, uset.index.to_frame().to_numpy()[b])
    # The boundary rows of mug1 are unit rows: the DTM's boundary is the b-set itself.
    rows = [outboard.recovery["dtm"].labels.index(f"grid {g} {comps[c - 1]}")
            for g, c in outboard.geometry.ids]
    np.testing.assert_array_equal(outboard.recovery["dtm"].matrix[rows, 22:], np.eye(24))
    # Geometry: rigid-body modes in the basic frame equal pyyeti's from the uset (grid 11
    # is in the rotated frame 10).
    ref = [600.0, 150.0, 150.0]
    np.testing.assert_allclose(geometric_rigid_body_modes(outboard.geometry, ref),
                               n2p.rbgeom_uset(uset.iloc[b], ref), atol=1e-12)
    np.testing.assert_array_equal(outboard.geometry.frames[6],
                                  [[0, 0, 1], [1, 0, 0], [0, 1, 0]])


def test_component_file_round_trip_keeps_geometry_and_units(outboard, tmp_path):
    write_component(tmp_path / "ob.h5", outboard)
    back = read_component(tmp_path / "ob.h5")
    assert back.units == "kg-mm-s"
    for name in ("ids", "xyz", "frames"):
        np.testing.assert_array_equal(getattr(back.geometry, name),
                                      getattr(outboard.geometry, name))
    np.testing.assert_array_equal(back.K, outboard.K)
    assert back.recovery["ltm"].labels == outboard.recovery["ltm"].labels


def test_notall6_import_without_tef1():
    cb = read_craig_bampton(EXT / "reduced_bset_notall6.op4", EXT / "reduced_bset_notall6.asm",
                            EXT / "reduced_bset_notall6.pch")
    assert (cb.n_modes, cb.n_b) == (10, 19)
    # mef1 is a null placeholder (no TEF1); the interface forces come from the CB model itself
    assert sorted(cb.recovery) == ["atm", "dtm", "ifl", "ifl_net"]
    assert cb.geometry.ids[-1].tolist() == [475, 2]


def test_guessed_bset_without_asm_matches_the_asm():
    with pytest.warns(UserWarning, match="guessed"):
        cb = read_craig_bampton(D20 / "outboard.op4")
    mats = op4.read(str(D20 / "outboard.op4"))
    _, _, bset = nastran.asm2uset(str(D20 / "outboard.asm"))
    perm = np.r_[np.flatnonzero(~bset), np.flatnonzero(bset)]
    assert cb.geometry is None and cb.n_modes == 22
    np.testing.assert_array_equal(cb.M, mats["mxx"][np.ix_(perm, perm)])


def test_main_is_the_residual_less_se101(nas, inboard, tmp_path):
    pv = n2p.upasetpv(nas, 101)
    assert inboard.n_dofs == 178 - 22
    np.testing.assert_array_equal(inboard.boundary, np.r_[0:6, 36:42, 72:78, 108:114])
    ids = inboard.dof_ids
    np.testing.assert_array_equal(ids[inboard.boundary],
                                  nas["uset"][101].index.to_frame().to_numpy()[:24])
    assert np.all(ids[:, 1] != 0)  # the residual's scalar points were SE 101's q-set
    keep = np.setdiff1d(np.arange(178), pv[24:])
    M0 = nas["maa"][0].copy()
    M0[np.ix_(pv, pv)] -= nas["maa"][101]
    np.testing.assert_array_equal(inboard.M, M0[np.ix_(keep, keep)])
    # The main alone: Nastran's weight check of SE 0 in residual.out.
    rb = n2p.rbgeom_uset(nas["uset"][0].iloc[keep], [0, 0, 0])
    m6 = rb.T @ inboard.M @ rb
    assert m6[0, 0] == pytest.approx(1.755052, rel=1e-6)
    assert m6[4, 4] == pytest.approx(2.307262e6, rel=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        write_main(tmp_path / "ib.h5", inboard)
        back = read_main(tmp_path / "ib.h5")
    np.testing.assert_array_equal(back.dof_ids, inboard.dof_ids)
    assert back.units == "kg-mm-s"
    assert nas2cam_basename(D20 / "nas2cam.op2") == D20 / "nas2cam"


def test_main_alone_is_indefinite_with_a_warning_the_coupled_system_is_definite(
    outboard, inboard
):
    with pytest.warns(IndefinitePartWarning, match=r"-0\.00204 .* 202"):
        system = couple(outboard, inboard)
    assert la.eigvalsh(system.M)[0] == pytest.approx(5.5546e-3, rel=1e-4)


def test_coupled_frequencies_equal_nastrans_lambda(outboard, inboard, nas):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        system = couple(outboard, inboard)
    modes = normal_modes(system.M, system.K, rounding=system.rounding)
    lam = nas["lambda"][0]
    roots = lam < (2 * np.pi * 150) ** 2  # the 9 residual vectors after them are no roots
    n = int(roots.sum())
    assert n == 57 and modes.n_rigid == nas["nrb"] == 6
    elastic = slice(6, n)
    rel = np.abs(modes.omega[elastic] ** 2 / lam[elastic] - 1)
    assert rel.max() < 1e-7


def test_a_run_whose_uset_holds_more_than_the_aset_imports():
    """pyyeti's CSUPER run stores superelement 101's whole uset (184 rows, its a-set 46):
    the main structure is formed from its a-set rows, and coupling SE 101's own CB matrices
    back gives Nastran's system eigenvalues."""
    from recla.cms.component import CraigBampton
    from recla.nastran.system import dof_ids, main_from_nas2cam, read_nas2cam

    run = read_nas2cam(D20.parent / "nas2cam_csuper" / "nas2cam")
    assert run["uset"][101].shape[0] == 184 and run["maa"][101].shape == (46, 46)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        main = main_from_nas2cam(run, 101)
    aset = np.asarray(n2p.mksetpv(run["uset"][101], "p", "a"), dtype=bool)
    ids = dof_ids(run["uset"][101])[aset]
    q, b = np.flatnonzero(ids[:, 1] == 0), np.flatnonzero(ids[:, 1] != 0)
    order = np.r_[q, b]
    se101 = CraigBampton(M=run["maa"][101][np.ix_(order, order)],
                         K=run["kaa"][101][np.ix_(order, order)], n_modes=q.size,
                         zeta=np.zeros(q.size))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        system = couple(se101, main)
    modes = normal_modes(system.M, system.K, rounding=system.rounding)
    lam = np.sort(run["lambda"][0])
    assert (main.n_dofs, modes.n_rigid) == (32, 6)
    assert np.abs(modes.omega[6:30] ** 2 / lam[6:30] - 1).max() < 1e-6
