"""recla check against pyyeti's cbcheck; the CLA against SolveUnc; rounded data; export."""

from __future__ import annotations

import io
import warnings

import numpy as np
import pytest
from nastran_data import D20, EXT, inboard, nas, outboard  # noqa: F401
from pyyeti import cb as yeti_cb
from pyyeti import nastran, ode
from pyyeti.nastran import n2p, op4

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import MainStructure
from recla.cla.package import run_cla
from recla.cms.checks import check_model
from recla.dynamics.modal import RigidModeWarning, normal_modes
from recla.dynamics.rigid import DOUBLE, FLOAT32, unit_roundoff
from recla.io.results import read_responses, write_package
from recla.nastran.cb import read_craig_bampton
from recla.nastran.export import export_csv, export_op4, names

REF = np.array([600.0, 150.0, 150.0])


@pytest.fixture(scope="module")
def cbcheck():
    mats = op4.read(str(D20 / "outboard.op4"))
    uset, _, bset = nastran.asm2uset(str(D20 / "outboard.asm"))
    b = np.flatnonzero(bset)
    text = io.StringIO()
    out = yeti_cb.cbcheck(text, mats["mxx"], mats["kxx"], b, b[:6], uset=uset, uref=REF)
    lines = text.getvalue().split("FREE-FREE MODES:")[1].splitlines()[4:29]
    out.free_free_hz = np.array([float(line.split()[1]) for line in lines])
    return out


def test_check_agrees_with_cbcheck(outboard, cbcheck):
    check = check_model(outboard, REF)
    mg = cbcheck.rbg.T @ cbcheck.m[np.ix_(cbcheck.bset, cbcheck.bset)] @ cbcheck.rbg
    np.testing.assert_allclose(check.rigid_mass, mg, rtol=0, atol=1e-9 * np.abs(mg).max())
    _, dxyz, gyr, _, inertia, principal = yeti_cb.cgmass(mg, all6=True)
    p = check.properties
    np.testing.assert_allclose(p.cg, dxyz, atol=1e-9)
    np.testing.assert_allclose(p.inertia, inertia, atol=1e-9 * np.abs(inertia).max())
    np.testing.assert_allclose(p.principal, np.diag(principal), rtol=1e-12)
    np.testing.assert_allclose(p.gyration, gyr, rtol=1e-12)
    assert p.mass[0] == pytest.approx(1.590384, rel=1e-6)
    np.testing.assert_allclose(check.effective_percent, cbcheck.effmass_percent.to_numpy(),
                               rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(outboard.frequency_hz, cbcheck.cb_frq, rtol=1e-12)
    # Free-free: cbcheck's rigid frequencies are roundoff (1e-5 Hz); recla's are exactly 0.
    assert check.free_free_rigid == 6
    assert np.all(cbcheck.free_free_hz[:6] < 1e-4)
    np.testing.assert_allclose(check.free_free_hz[6:], cbcheck.free_free_hz[6:], rtol=1e-6)
    work = cbcheck.rbg.T @ cbcheck.k[np.ix_(cbcheck.bset, cbcheck.bset)] @ cbcheck.rbg
    # Both are rounding noise (0.0103 against K_bb up to 3.8e7, rigid motions up to 300).
    assert np.abs(check.grounding.work).max() == pytest.approx(np.abs(work).max(), rel=0.05)
    assert np.abs(work).max() < 1e-9 * np.abs(outboard.K).max() * 300**2
    assert check.grounding.rigid_modes == 6 and check.grounding.relative < 1e-12


def test_check_handles_a_bset_not_all_six_per_grid():
    """cbcheck crashes here (rbgeom_uset assumes 6 rows per grid); recla must not."""
    cb = read_craig_bampton(EXT / "reduced_bset_notall6.op4", EXT / "reduced_bset_notall6.asm")
    mats = op4.read(str(EXT / "reduced_bset_notall6.op4"))
    uset, _, bset = nastran.asm2uset(str(EXT / "reduced_bset_notall6.asm"))
    with pytest.raises(ValueError):
        b = np.flatnonzero(bset)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yeti_cb.cbcheck(io.StringIO(), mats["maa"], mats["kaa"], b, b[:6], uset=uset)
    full, _, bfull, kept = nastran.asm2uset(str(EXT / "reduced_bset_notall6.asm"),
                                            try_rdextrn="pv_only")
    rb = n2p.rbgeom_uset(full.iloc[np.flatnonzero(bfull)], [0, 0, 0])[kept[bfull]]
    check = check_model(cb)
    b = np.flatnonzero(bset)
    expected = rb.T @ mats["maa"][np.ix_(b, b)] @ rb
    np.testing.assert_allclose(check.rigid_mass, expected, atol=1e-12 * np.abs(expected).max())
    assert check.properties.mass[0] == pytest.approx(0.267891, rel=1e-5)
    assert check.grounding.relative < 1e-10 and check.free_free_rigid == 6


def test_cla_equals_solveunc_on_the_same_modal_system(outboard, inboard):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        package = run_cla(inboard, outboard, fmax=150.0)
    load = package.loads["toes_1"]
    rb = np.flatnonzero(package.frequency_hz == 0)
    assert rb.size == 6
    k = package.omega**2
    solver = ode.SolveUnc(None, 2 * package.zeta * package.omega, k, load.dt, rb=rb, order=1)
    sol = solver.tsolve(load.modal_force)
    response = package.responses["toes_1"]
    for name, on in (("atm", "a"), ("dtm", "d"), ("ltm", "d")):
        expected = outboard.recovery[name].matrix @ package.phi_component @ getattr(sol, on)
        y = response.recovered[name]
        assert np.abs(y - expected).max() < 1e-8 * np.abs(expected).max(), name
    expected = package.phi_outputs @ sol.a
    assert np.abs(response.outputs.a - expected).max() < 1e-8 * np.abs(expected).max()


def _round(A, digits):
    return np.array([float(f"%.{digits - 1}E" % v) for v in A.ravel()]).reshape(A.shape)


@pytest.fixture(scope="module")
def rounded(outboard):
    return {
        "double": outboard,
        "8 digits": outboard.with_(M=_round(outboard.M, 8), K=_round(outboard.K, 8)),
        "float32": outboard.with_(M=outboard.M.astype(np.float32).astype(float),
                                  K=outboard.K.astype(np.float32).astype(float)),
    }


def test_precision_is_inferred_from_the_numbers(rounded):
    assert unit_roundoff(rounded["double"].K) == DOUBLE
    assert unit_roundoff(rounded["8 digits"].K) == 5e-8
    assert unit_roundoff(rounded["float32"].K) == FLOAT32
    # Short exact numbers are not rounded data.
    assert unit_roundoff(np.array([[2.0, -1.0], [-1.0, 2.0]])) == DOUBLE
    assert unit_roundoff(np.arange(1.0, 100.0) * 250.0) == DOUBLE
    assert unit_roundoff(np.array([1000.0, 250.5, 3.0e6])) == DOUBLE  # too few to tell
    values = np.random.default_rng(1).standard_normal(200) * 1e4
    assert unit_roundoff(_round(values, 5)) == 5e-5
    assert unit_roundoff(values) == DOUBLE


def _short(main):
    """``main`` with a 10-step slice of its first load case: these tests need only modes, and
    a CLA needs a load case."""
    case = next(iter(main.loads.values()))
    short = case.with_(time=case.time[:11], force=case.force[:, :11])
    return main.with_(loads={"short": short})


def test_rounded_data_give_six_rigid_modes_and_the_same_residual_flexibility(rounded, inboard):
    packages = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        for name, cb in rounded.items():
            packages[name] = run_cla(_short(inboard), cb, n_modes=26, residual=True)
    G0 = packages["double"].residual.flexibility
    for name, package in packages.items():
        assert package.n_rigid == 6, name
        assert package.frequency_hz[6] == pytest.approx(1.696487, rel=1e-6)
        G = package.residual.flexibility
        assert np.abs(G - G0).max() < 1e-3 * np.abs(G0).max(), name


@pytest.mark.parametrize("soft_hz", [0.05, 0.02])
def test_a_genuine_soft_mode_stays_elastic_with_float32_data(rounded, inboard, soft_hz):
    """0.01 kg on a spring to main DOF (33, 1): a real mode well below 1 Hz, above the
    float32 data's rigid-mode noise (up to 40 mHz), is kept elastic."""
    main = inboard
    n = main.n_dofs + 1
    j = int(np.flatnonzero((main.dof_ids[:, 0] == 33) & (main.dof_ids[:, 1] == 1))[0])
    M, K = np.zeros((n, n)), np.zeros((n, n))
    M[:-1, :-1], K[:-1, :-1] = main.M, main.K
    mass, stiffness = 0.01, 0.01 * (2 * np.pi * soft_hz) ** 2
    M[-1, -1] = mass
    K[np.ix_([j, n - 1], [j, n - 1])] += stiffness * np.array([[1, -1], [-1, 1]])
    soft = _short(MainStructure(M=M, K=K, boundary=main.boundary, units=main.units,
                                loads=main.loads))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        warnings.simplefilter("ignore", RigidModeWarning)
        package = run_cla(soft, rounded["float32"], n_modes=10)
    assert package.n_rigid == 6
    assert package.frequency_hz[6] == pytest.approx(soft_hz, rel=2e-2)


def test_normal_modes_without_rounding_info_keep_the_old_rule(rounded, inboard):
    from recla.cla.coupling import couple

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        system = couple(rounded["float32"], inboard)
    assert normal_modes(system.M, system.K).n_rigid < 6  # rounding noise above 1 mHz
    assert normal_modes(system.M, system.K, rounding=system.rounding).n_rigid == 6


def test_export_round_trips_through_pyyetis_reader(outboard, inboard, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        package = run_cla(inboard, outboard, fmax=20.0)
    write_package(tmp_path / "cla.h5", package, storage="lean")
    responses = read_responses(tmp_path / "cla.h5")
    assert "outputs/v" in responses["toes_1"].absent
    table = export_op4(responses, tmp_path / "cla.op4")
    back = op4.read(str(tmp_path / "cla.op4"))
    assert set(back) == {n.lower() for n in table} == {n.lower() for n in names(responses)}
    np.testing.assert_array_equal(back["atm1"], package.responses["toes_1"].recovered["atm"])
    np.testing.assert_array_equal(back["oa1"], package.responses["toes_1"].outputs.a)
    np.testing.assert_array_equal(back["t1"].ravel(), package.loads["toes_1"].time)
    assert "ov1" not in back and "cd1" not in back  # lean: not stored, not exported
    export_csv(responses, tmp_path / "csv", {"recovery/ltm": outboard.recovery["ltm"].labels})
    data = np.loadtxt(tmp_path / "csv" / "toes_1" / "recovery_ltm.csv", delimiter=",",
                      skiprows=1)
    np.testing.assert_array_equal(data[:, 1:].T, package.responses["toes_1"].recovered["ltm"])
    header = (tmp_path / "csv" / "toes_1" / "recovery_ltm.csv").read_text().split("\n")[0]
    assert header.startswith("time,CBAR 1 item 1,")
