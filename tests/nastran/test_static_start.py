"""Static initial conditions and the rigid-body share on the real model (pyyeti's CLA data).

TOECO (engine cutoff) starts under 7000 mN of thrust: the CLA and every reanalysis start its
elastic modes in static equilibrium with the first sample, as pyyeti's ``static_ic`` does.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from nastran_data import inboard, inboard_toeco, nas, outboard  # noqa: F401
from pyyeti import ode

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import LoadCase
from recla.cla.package import run_cla
from recla.cms.interface import with_interface_refreshed
from recla.reanalysis.solve import reanalyze, reduce_changed_system
from recla.results.compare import compare, response_groups


def _cla(main, component, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        return run_cla(main, component, **options)


@pytest.fixture(scope="module")
def changed(outboard):
    """30 % stiffer, its boundary forces formed from the new K (a stale ifl is refused)."""
    return with_interface_refreshed(outboard.with_(K=1.3 * outboard.K))


@pytest.fixture(scope="module")
def complete(inboard_toeco, outboard):
    """Every mode of the original system, both cases."""
    return _cla(inboard_toeco, outboard)


def test_the_cla_starts_toeco_as_solveunc_static_ic(inboard_toeco, outboard):
    package = _cla(inboard_toeco, outboard, fmax=150.0)
    assert package.loads["toeco_1"].initial == "static"
    assert package.loads["toes_1"].initial == "rest"
    load = package.loads["toeco_1"]
    rb = np.flatnonzero(package.frequency_hz == 0)
    solver = ode.SolveUnc(None, 2 * package.zeta * package.omega, package.omega**2, load.dt,
                          rb=rb, order=1)
    sol = solver.tsolve(load.modal_force, static_ic=1)
    response = package.responses["toeco_1"]
    for name, on in (("atm", "a"), ("dtm", "d"), ("ltm", "d")):
        expected = outboard.recovery[name].matrix @ package.phi_component @ getattr(sol, on)
        y = response.recovered[name]
        assert np.abs(y - expected).max() < 1e-10 * np.abs(expected).max(), name
    for q in "dva":
        expected = package.phi_outputs @ getattr(sol, q)
        assert np.abs(getattr(response.outputs, q) - expected).max() \
            < 1e-10 * np.abs(expected).max(), q
    # from rest instead, the bar force is wrong by its whole static part
    rest = _cla(inboard_toeco, outboard, fmax=150.0, initial="rest")
    assert rest.loads["toeco_1"].initial == "rest"
    ltm = response.recovered["ltm"]
    assert np.abs(rest.responses["toeco_1"].recovered["ltm"] - ltm).max() > 0.3 * np.abs(ltm).max()


def test_a_constant_thrust_from_static_equilibrium_stays_static(inboard_toeco, outboard):
    """Closed form: under a constant force the elastic response stays at its first sample
    for ever, and the rigid-body modal coordinates are g_r t^2 / 2."""
    toeco = inboard_toeco.loads["toeco_1"]
    time = toeco.time[:250]
    force = np.repeat(toeco.force[:, :1], time.size, axis=1)
    main = inboard_toeco.with_(loads={"steady": LoadCase(time=time, dofs=toeco.dofs,
                                                         force=force, initial="static")})
    package = _cla(main, outboard)
    response = package.responses["steady"]
    rigid = response.rigid
    assert rigid is not None and rigid.n_rigid == 6
    g = package.loads["steady"].modal_force[:6, :1]
    t = time - time[0]
    np.testing.assert_allclose(rigid.modal.d, g * t**2 / 2, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(rigid.modal.v, g * t, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(rigid.modal.a, np.repeat(g, t.size, 1), rtol=1e-12)
    whole = response_groups(response)
    for group, y in response_groups(response.elastic()).items():
        scale = np.abs(whole[group]).max()
        if group.endswith("/v") or group in ("component/a", "outputs/a", "recovery/atm"):
            assert np.abs(y).max() < 1e-10 * scale, group  # no elastic motion at all
        else:  # a static deformation (and its loads): constant
            assert np.abs(y - y[:, :1]).max() < 1e-10 * scale, group
            assert np.abs(y).max() > 1e-6 * scale or group == "recovery/ifl_net", group


def test_a_reanalysis_starts_as_the_package_says(complete, inboard_toeco, changed):
    """Every mode kept: the reanalysis reproduces the re-run CLA from static equilibrium."""
    result = reanalyze(complete, changed, method="projection")
    rerun = _cla(inboard_toeco, changed)
    for row in compare(result.responses, rerun.responses):
        assert row.max_dev < 1e-8, (row.case, row.group, row.max_dev)
    for row in compare(result.responses, rerun.responses, elastic=True):
        assert row.max_dev < 1e-8, (row.case, row.group, row.max_dev)


@pytest.mark.parametrize("case", ["toes_1", "toeco_1"])
def test_projected_damping_agrees_with_solveunc_under_a_net_thrust(inboard_toeco, outboard,
                                                                   changed, case):
    """The reduced system with the projected damping (full, non-proportional, roundoff on the
    rigid-body rows) against SolveUnc(pre_eig=True): the elastic part of the component's
    response to 1e-8 of its peak (issue 9 measured 3.2e-5 with the old recurrence)."""
    package = _cla(inboard_toeco, outboard, n_modes=16)
    result = reanalyze(package, changed, method="projection", damping="projected")
    reduced = reduce_changed_system(package, changed, "projection")
    modes = reduced.modes
    Phi, rigid = modes.Phi, modes.omega == 0
    load = package.loads[case]
    force = Phi.T @ reduced.force @ np.vstack([load.modal_force, load.static_force])
    Cq = Phi.T @ reduced.C @ Phi
    assert 0 < np.abs(Cq[rigid]).max() < 1e-10 * np.abs(Cq).max()  # roundoff couplings
    n = Phi.shape[1]
    solver = ode.SolveUnc(np.eye(n), Cq, np.diag(modes.omega**2), load.dt, order=1,
                          pre_eig=True)
    sol = solver.tsolve(force, static_ic=load.initial == "static")
    elastic = result.responses[case].elastic()
    T = reduced.to_component @ Phi[:, ~rigid]
    for q in "dva":
        expected = T @ getattr(sol, q)[~rigid]
        got = getattr(elastic.component, q)
        assert np.abs(got - expected).max() < 1e-8 * np.abs(expected).max(), q
    rigid_motion = np.abs(result.responses[case].rigid.share("component/d")).max()
    assert rigid_motion > 50 * np.abs(elastic.component.d).max()  # the drift is large
