"""Craig-Bampton reduction: exactness against the monolithic model, the paper's Table 1, and
the model checks, each failing for the defect it names."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import consistent_beam_matrices, paper_system

from recla.cla.coupling import MainStructure, couple
from recla.cms.component import CraigBampton, check_craig_bampton
from recla.cms.craig_bampton import canonical_basis, craig_bampton
from recla.demos import beam
from recla.dynamics.modal import normal_modes
from recla.errors import InputError, NumericalError

BOUNDARY = np.arange(20, 25)  # point 5 of beam A


def test_table1_component_column(beam_components):
    original, _ = beam_components
    assert original.n_modes == 12 and original.n_b == 5
    np.testing.assert_allclose(original.frequency_hz, beam.PAPER_COMPONENT_HZ, rtol=5e-3)


@pytest.mark.parametrize("stiffness_a", [1.0, 2.0])
def test_all_modes_coupled_reproduce_the_monolithic_beam(stiffness_a):
    """CB (all modes) + coupling gives the monolithic model's frequencies exactly."""
    fe = beam.component_fe(stiffness_a)
    cb = craig_bampton(fe.M, fe.K, fe.boundary)
    M_b, K_b = beam.beam_matrices()
    system = couple(cb, MainStructure(M=M_b, K=K_b, boundary=np.arange(5)))
    coupled = normal_modes(system.M, system.K)
    monolithic = normal_modes(*paper_system(stiffness_a, 1.0))
    assert coupled.omega.size == monolithic.omega.size == 27
    np.testing.assert_allclose(coupled.omega, monolithic.omega, rtol=1e-9, atol=1e-9)


def test_all_modes_reproduce_consistent_mass_model():
    """With consistent mass (no massless DOFs): every coupled frequency, exactly."""
    M_a, K_a = consistent_beam_matrices(3.0)
    M_b, K_b = consistent_beam_matrices(1.0)
    cb = craig_bampton(M_a, K_a, BOUNDARY)
    assert cb.n_modes == 20
    system = couple(cb, MainStructure(M=M_b, K=K_b, boundary=np.arange(5)))
    M, K = np.zeros((45, 45)), np.zeros((45, 45))
    a, b = np.arange(25), np.arange(20, 45)
    M[np.ix_(a, a)] += M_a
    K[np.ix_(a, a)] += K_a
    M[np.ix_(b, b)] += M_b
    K[np.ix_(b, b)] += K_b
    np.testing.assert_allclose(normal_modes(system.M, system.K).omega,
                               normal_modes(M, K).omega, rtol=1e-9, atol=1e-9)


def test_cb_structure_and_constraint_modes(beam_components):
    cb, _ = beam_components
    n_i = cb.n_modes
    np.testing.assert_allclose(cb.M[:n_i, :n_i], np.eye(n_i), atol=1e-12)
    assert np.all(cb.K[:n_i, n_i:] == 0)
    # One-node interface: statically determinate, so K_bb = 0 (METHOD.md).
    assert np.abs(cb.K[n_i:, n_i:]).max() < 1e-6 * cb.K.max()
    # The boundary mass is the rigid-body mass of the beam: 13.2 kg in each translation.
    np.testing.assert_allclose(np.diag(cb.M)[n_i : n_i + 3], beam.TOTAL_MASS, rtol=1e-12)


def test_recovery_rows_give_physical_tip_motion(beam_components):
    """DTM row of the tip x DOF on a rigid rotation about y at point 5: lever arm 0.45 m."""
    cb, _ = beam_components
    p = np.zeros(cb.n_c)
    p[cb.n_modes + 4] = 1e-3  # ry at point 5 (DOF order ux, uy, uz, rx, ry)
    tip = cb.recovery["dtm"].matrix @ p
    assert tip[0] == pytest.approx(-beam.LENGTH * 1e-3, rel=1e-12)  # x = theta_y * z, z = -L
    assert cb.recovery["dtm"].labels[0] == "point 1 ux"


def test_stiffness_change_keeps_the_mode_basis(beam_components):
    """Doubling K: the same shapes in the same slots (degenerate pairs included)."""
    original, changed = beam_components
    np.testing.assert_allclose(changed.M, original.M, atol=1e-12)
    np.testing.assert_allclose(changed.k_i, 2 * original.k_i, rtol=1e-12)


def test_canonical_basis_ignores_the_rotation_an_eigensolver_returns():
    rng = np.random.default_rng(1)
    Phi, _ = np.linalg.qr(rng.standard_normal((10, 3)))
    rotation, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    np.testing.assert_allclose(canonical_basis(Phi @ rotation), canonical_basis(Phi), atol=1e-12)
    np.testing.assert_allclose(canonical_basis(-Phi[:, :1]), canonical_basis(Phi[:, :1]))


def _with(cb: CraigBampton, **blocks: object) -> CraigBampton:
    return dataclasses.replace(cb, **blocks)


def _defects(cb: CraigBampton):
    n_i = cb.n_modes
    M, K = cb.M.copy(), cb.K.copy()
    # Each defect is built lazily: a wrong shape is refused already at construction.
    yield "not mass-normalised", lambda: _with(cb, M=M * 1.01)
    K1 = K.copy()
    K1[10, 11] = K1[11, 10] = 1e-3 * K.max()
    yield "K_qq is not diagonal", lambda: _with(cb, K=K1)
    K2 = K.copy()
    K2[0, n_i] = K2[n_i, 0] = 1e-3 * K.max()
    yield "K_qb is not zero", lambda: _with(cb, K=K2)
    M3 = M.copy()
    M3[0, n_i] += 0.5
    yield "not symmetric", lambda: _with(cb, M=M3)
    K4 = K.copy()
    K4[n_i, n_i] = -1e3  # K_bb = 0 here, so this is the only defect
    yield "indefinite", lambda: _with(cb, K=K4)
    M5 = M.copy()
    M5[2, 3] = M5[3, 2] = np.nan
    yield "NaN", lambda: _with(cb, M=M5)
    yield "zeta", lambda: _with(cb, zeta=np.zeros(n_i + 1))
    yield "damping ratio -1, expected", lambda: _with(cb, zeta=-np.ones(n_i))
    rec = dataclasses.replace(cb.recovery["dtm"], matrix=np.zeros((5, cb.n_c + 1)))
    yield "recovery/dtm/matrix", lambda: _with(cb, recovery={"dtm": rec})


@pytest.mark.parametrize("index", range(9))
def test_each_defect_is_named(beam_components, index):
    problem, build = list(_defects(beam_components[0]))[index]
    with pytest.raises(InputError, match=problem):
        check_craig_bampton(build())


def test_too_many_rigid_body_modes_is_named():
    # Seven boundary DOFs on a point mass: K_bb = 0 has seven rigid modes.
    cb = CraigBampton(M=np.eye(8), K=np.diag([1.0, 0, 0, 0, 0, 0, 0, 0]), n_modes=1,
                      zeta=np.zeros(1))
    with pytest.raises(InputError, match="7 rigid-body modes"):
        check_craig_bampton(cb)


def test_reduction_errors():
    fe = beam.component_fe()
    with pytest.raises(InputError, match="out of range"):
        craig_bampton(fe.M, fe.K, np.array([20, 21, 99]))
    with pytest.raises(InputError, match="repeated"):
        craig_bampton(fe.M, fe.K, np.array([20, 20]))
    # One boundary DOF cannot restrain a free beam: K_oo singular, a numerical failure.
    with pytest.raises(NumericalError, match="do not restrain"):
        craig_bampton(fe.M, fe.K, np.array([20]))


def test_truncated_reduction_keeps_the_lowest_modes():
    fe = beam.component_fe()
    cb = craig_bampton(fe.M, fe.K, fe.boundary, n_modes=4)
    np.testing.assert_allclose(cb.frequency_hz, beam.PAPER_COMPONENT_HZ[:4], rtol=5e-3)
    cb = craig_bampton(fe.M, fe.K, fe.boundary, fmax=100.0)
    assert cb.n_modes == 6
