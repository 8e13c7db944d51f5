"""Normal modes: closed forms, an independent generalized eigensolver, dense against sparse."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp
from conftest import free_beam, paper_system

from recla.dynamics import modal
from recla.dynamics.condensation import condense_massless
from recla.dynamics.modal import normal_modes
from recla.errors import InputError

FREE_FREE_BETA_L = (4.73004074, 7.85320462, 10.9956078)


def test_free_free_beam_has_six_rigid_modes_and_the_beta_l_roots():
    length, n_el = 1.0, 60
    M, K = free_beam(n_el, "consistent", length)
    modes = normal_modes(M, K)
    assert modes.n_rigid == 6
    assert np.all(modes.omega[:6] == 0) and np.all(modes.omega[6:] > 0)
    # Bending about each axis: omega = (beta L)^2 sqrt(EI / (m L^4)).
    for EI in (3e3, 5e3):
        expected = np.array(FREE_FREE_BETA_L) ** 2 * np.sqrt(EI / (2.0 * length**4))
        for w in expected:
            assert np.min(np.abs(modes.omega - w)) / w < 1e-4


def test_modes_are_mass_normalised_and_diagonalise_the_stiffness():
    M, K = free_beam(10, "consistent")
    modes = normal_modes(M, K)
    Phi = modes.Phi
    np.testing.assert_allclose(Phi.T @ M @ Phi, np.eye(Phi.shape[1]), atol=1e-10)
    scale = modes.omega.max() ** 2
    np.testing.assert_allclose(Phi.T @ K @ Phi / scale, np.diag(modes.omega**2) / scale,
                               atol=1e-12)


def test_singular_mass_matches_an_independent_generalized_solver():
    """Lumped mass, massless rotations: finite modes as from scipy.linalg.eig with singular M."""
    M, K = paper_system()
    modes = normal_modes(M, K)
    n_massive = int(np.count_nonzero(np.diag(M) > 0))
    assert modes.omega.size == n_massive == 27
    assert modes.n_rigid == 5
    lam = la.eig(K, M, right=False)
    finite = np.sort(np.real(lam[np.isfinite(lam)]))
    assert finite.size == 27
    elastic = np.sqrt(finite[5:])
    np.testing.assert_allclose(modes.omega[5:], elastic, rtol=1e-8)


def test_static_modes_complete_the_basis():
    M, K = paper_system()
    modes = normal_modes(M, K)
    Phi, Psi = modes.Phi, modes.Psi
    assert Phi.shape[1] + Psi.shape[1] == M.shape[0]
    np.testing.assert_allclose(M @ Psi, 0, atol=1e-12)
    np.testing.assert_allclose(Psi.T @ K @ Psi, np.eye(Psi.shape[1]), atol=1e-9)
    np.testing.assert_allclose(Phi.T @ K @ Psi / np.abs(K).max(), 0, atol=1e-12)
    assert np.linalg.matrix_rank(np.hstack([Phi, Psi])) == M.shape[0]


def test_condensation_is_exact_for_free_vibration():
    """The slaved rotations make every finite mode satisfy K phi = omega^2 M phi in full."""
    M, K = paper_system(2.0, 1.0)
    cond = condense_massless(M, K)
    assert cond.N.shape[1] == 18
    modes = normal_modes(M, K)
    residual = K @ modes.Phi - M @ modes.Phi * modes.omega**2
    assert np.abs(residual).max() < 1e-6 * np.abs(K).max()


def test_truncation_by_count_and_by_frequency():
    M, K = paper_system()
    all_modes = normal_modes(M, K)
    seven = normal_modes(M, K, n_modes=7)
    assert seven.omega.size == 7 and seven.Psi.shape[1] == 0
    np.testing.assert_allclose(seven.omega, all_modes.omega[:7])
    upto = normal_modes(M, K, fmax=30.0)
    assert upto.frequency_hz.max() <= 30.0
    assert upto.omega.size == np.count_nonzero(all_modes.frequency_hz <= 30.0)


def test_sparse_shift_invert_agrees_with_dense(monkeypatch):
    M, K = paper_system()
    dense = normal_modes(M, K, n_modes=13)
    monkeypatch.setattr(modal, "DENSE_LIMIT", 10)
    sparse = normal_modes(sp.csr_array(M), sp.csr_array(K), n_modes=13)
    assert sparse.n_rigid == 5
    np.testing.assert_allclose(sparse.omega, dense.omega, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sparse.Phi.T @ M @ sparse.Phi, np.eye(13), atol=1e-9)
    # Same subspace: projecting the sparse modes on the dense ones loses nothing.
    P = dense.Phi @ (dense.Phi.T @ M @ sparse.Phi)
    np.testing.assert_allclose(P, sparse.Phi, atol=1e-7)
    by_frequency = normal_modes(sp.csr_array(M), sp.csr_array(K), fmax=50.0)
    np.testing.assert_allclose(by_frequency.omega,
                               dense.omega[dense.frequency_hz <= 50.0], rtol=1e-9, atol=1e-9)


def test_a_soft_elastic_mode_is_not_taken_for_rigid():
    """A 0.01 Hz suspension mode next to a 1 kHz mode stays elastic."""
    m, k_soft = 1e4, 1e4 * (2 * np.pi * 0.01) ** 2
    k_stiff = 1.0 * (2 * np.pi * 1000) ** 2
    M = np.diag([m, 1.0])
    K = np.array([[k_soft + k_stiff, -k_stiff], [-k_stiff, k_stiff]])
    modes = normal_modes(M, K)
    assert modes.n_rigid == 0
    assert modes.frequency_hz[0] == pytest.approx(0.01, rel=1e-3)


def test_splitting_a_degenerate_pair_warns():
    M, K = paper_system()
    with pytest.warns(modal.TruncationWarning, match="degenerate cluster at 7.72"):
        normal_modes(M, K, n_modes=6)
    # The rigid-body modes are a cluster at 0 Hz too; cutting it is refused, not warned.
    with pytest.raises(InputError, match="keeps 3 of the 5 rigid-body modes; keep at least 5"):
        normal_modes(M, K, n_modes=3)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        normal_modes(M, K, n_modes=7)


def test_bad_requests_are_input_errors():
    M, K = paper_system()
    with pytest.raises(InputError, match="27 finite modes"):
        normal_modes(M, K, n_modes=30)
    with pytest.raises(InputError, match="not both"):
        normal_modes(M, K, n_modes=3, fmax=10.0)
    K_mech = K.copy()
    K_mech[3, :] = K_mech[:, 3] = 0.0  # a massless rotation with no stiffness
    with pytest.raises(InputError, match="massless mechanism"):
        normal_modes(M, K_mech)
