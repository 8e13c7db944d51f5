"""The CLA against an independent integration of the monolithic physical model, and physics."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
from conftest import paper_system
from scipy.signal import lsim

from recla.cla.coupling import LoadCase, MainStructure, check_load_case, couple
from recla.cla.package import run_cla, truncated
from recla.demos import beam
from recla.dynamics.integrate import solve_modal
from recla.dynamics.modal import normal_modes
from recla.errors import InputError

DT = 1e-3
TIP_X, POINT9_X = 0, 40  # monolithic DOFs: point k at 5 (k - 1)


def _physical_reference(stiffness_a: float, dt: float):
    """lsim on the monolithic beam, massless rotations condensed by hand (zero rows)."""
    M, K = paper_system(stiffness_a, 1.0)
    m = np.diag(M) > 0
    K_r = K[np.ix_(m, m)] - K[np.ix_(m, ~m)] @ la.solve(K[np.ix_(~m, ~m)], K[np.ix_(~m, m)])
    Minv = np.diag(1 / np.diag(M)[m])
    n = int(m.sum())
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K_r, np.zeros((n, n))]])
    load = np.zeros((n, 1))
    load[np.flatnonzero(m) == POINT9_X, 0] = 1.0
    B = np.vstack([np.zeros((n, 1)), Minv @ load])
    time = np.arange(round(beam.DURATION / dt) + 1) * dt
    f = beam.excitation(time)
    _, _, x = lsim((A, B, np.eye(2 * n), np.zeros((2 * n, 1))), f, time)
    d = x[:, :n].T
    a = Minv @ (load @ f[None, :] - K_r @ d)
    rows = {k: int(np.flatnonzero(np.flatnonzero(m) == k)[0]) for k in (TIP_X, POINT9_X)}
    return {k: (d[r], a[r]) for k, r in rows.items()}


@pytest.mark.parametrize("stiffness_a", [1.0, 2.0])
def test_full_cla_equals_lsim_on_the_monolithic_beam(beam_components, stiffness_a):
    component = beam_components[0 if stiffness_a == 1.0 else 1]
    package = run_cla(beam.main_structure(DT), component)
    ref = _physical_reference(stiffness_a, DT)
    response = package.responses["lateral"]
    for y, (d_ref, a_ref) in (
        ((response.recovered["dtm"][0], response.recovered["atm"][0]), ref[TIP_X]),
        ((response.outputs.d[0], response.outputs.a[0]), ref[POINT9_X]),
    ):
        scale_d, scale_a = np.abs(d_ref).max(), np.abs(a_ref).max()
        assert np.abs(y[0] - d_ref).max() < 1e-8 * scale_d
        assert np.abs(y[1] - a_ref).max() < 1e-8 * scale_a


def test_momentum_equals_impulse(beam_components):
    """r^T M v(t) = integral of r^T F for the x rigid translation, with every mode."""
    main = beam.main_structure(DT)
    system = couple(beam_components[0], main)
    modes = normal_modes(system.M, system.K)
    case = main.loads["lateral"]
    rows = system.main_to_system[case.dofs]
    Q = solve_modal(modes.omega, 0.0, modes.Phi[rows].T @ case.force, DT)
    r = np.zeros(system.K.shape[0])
    n_i = beam_components[0].n_modes
    r[n_i] = 1.0  # boundary ux; the constraint modes carry the component rigidly
    r[system.main_to_system[np.arange(5, 25, 5)]] = 1.0  # ux of points 6-9
    momentum = r @ system.M @ modes.Phi @ Q.v
    impulse = np.concatenate([[0.0], np.cumsum((case.force[0, 1:] + case.force[0, :-1]) / 2)]) * DT
    np.testing.assert_allclose(momentum, impulse, atol=1e-12 * np.abs(impulse).max())


def test_package_holds_what_the_contract_says(beam_components):
    main = beam.main_structure(DT)
    full = run_cla(main, beam_components[0])
    assert full.frequency_hz.size == 27 and full.n_static == 10
    seven = run_cla(main, beam_components[0], n_modes=7)
    n_c = beam_components[0].n_c
    assert seven.phi_component.shape == (n_c, 7) and seven.n_static == 0
    assert seven.phi_outputs.shape == (2, 7)
    assert np.all(seven.frequency_hz[:5] == 0)
    np.testing.assert_allclose(seven.frequency_hz, full.frequency_hz[:7], rtol=1e-9)
    # f_j = phi^T F, with F at point 9 x only.
    load = seven.loads["lateral"]
    force = main.loads["lateral"].force[0]
    phi9 = seven.phi_outputs[0]  # output 0 is point 9 x
    np.testing.assert_allclose(load.modal_force, np.outer(phi9, force), atol=1e-12)
    # The truncated view of the full package is the same package.
    view = truncated(full, 7)
    np.testing.assert_allclose(np.abs(view.phi_component), np.abs(seven.phi_component),
                               atol=1e-9)
    with_static = run_cla(main, beam_components[0], n_modes=7, static=True)
    assert with_static.n_static == 10


def test_load_case_errors():
    time = np.linspace(0, 1, 11)
    force = np.zeros((1, 11))
    with pytest.raises(InputError, match="uniformly"):
        check_load_case(LoadCase(time=time**2, dofs=np.array([0]), force=force), 5, "/case")
    with pytest.raises(InputError, match="out of range"):
        check_load_case(LoadCase(time=time, dofs=np.array([7]), force=force), 5, "/case")
    with pytest.raises(InputError, match="shape"):
        LoadCase(time=time, dofs=np.array([0]), force=np.zeros((2, 11)))


def test_boundary_size_mismatch(beam_components):
    M, K = beam.beam_matrices()
    with pytest.raises(InputError, match="4 DOFs but the component has 5"):
        couple(beam_components[0], MainStructure(M=M, K=K, boundary=np.arange(4)))
