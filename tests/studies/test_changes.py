"""Design changes made on a CB component equal the CB reduction of the changed FE model."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
from recla.studies import changes


def _reduce(M, K):
    fe = beam.component_fe()
    return craig_bampton(M, K, fe.boundary, outputs=fe.outputs)


@pytest.fixture(scope="module")
def fe():
    return beam.component_fe()


def _same(a, b):
    scale = np.abs(b.K).max()
    np.testing.assert_allclose(a.M, b.M, atol=1e-10 * np.abs(b.M).max())
    np.testing.assert_allclose(a.K, b.K, atol=1e-10 * scale)
    for name in b.recovery:
        np.testing.assert_allclose(a.recovery[name].matrix, b.recovery[name].matrix,
                                   atol=1e-10 * np.abs(b.recovery[name].matrix).max())


def test_stiffer_is_the_stiffer_fe_model(fe):
    _same(changes.stiffer(_reduce(fe.M, fe.K), 1.3), _reduce(fe.M, 1.3 * fe.K))


def test_heavier_is_the_heavier_fe_model(fe):
    _same(changes.heavier(_reduce(fe.M, fe.K), 1.2), _reduce(1.2 * fe.M, fe.K))


def test_interface_mass_is_lumped_mass_at_the_boundary(fe):
    M = fe.M.copy()
    translations = fe.boundary[:3]  # point 5: ux, uy, uz
    M[translations, translations] += 0.7
    _same(changes.interface_mass(_reduce(fe.M, fe.K), np.array([[0, 1, 2]]), 0.7),
          _reduce(M, fe.K))


def test_local_mode_changes_one_modal_stiffness(fe):
    original = _reduce(fe.M, fe.K)
    changed = changes.local_mode(original, 1.3, mode=2)
    k, k0 = changed.k_i, original.k_i
    np.testing.assert_allclose(k[2], 1.3 * k0[2])
    np.testing.assert_array_equal(np.delete(k, 2), np.delete(k0, 2))
    np.testing.assert_array_equal(changed.M, original.M)


def test_effective_mass_fraction_is_the_largest_over_directions(fe):
    """Each mode's fraction is the largest share of some rigid-body direction's mass it
    carries: checked against many directions drawn at random, and the shares of all modes
    in any direction add up to at most 1."""
    from recla.cms.component import rigid_body_modes

    original = _reduce(fe.M, fe.K)
    n_i = original.n_modes
    R = rigid_body_modes(original.K[n_i:, n_i:], float(np.abs(original.K).max()))
    v = R @ np.random.default_rng(0).standard_normal((R.shape[1], 20000))
    mass = np.einsum("ij,ij->j", v, original.M[n_i:, n_i:] @ v)
    share = (original.M[:n_i, n_i:] @ v) ** 2 / mass  # (modes, directions)
    fractions = changes.effective_mass_fractions(original)
    assert np.all(share.max(axis=1) <= fractions * (1 + 1e-12))
    assert share.sum(axis=0).max() <= 1 + 1e-12
    # the direction that attains it: v = R M_rr^-1 R^T M_bq e_i
    M_rr = R.T @ original.M[n_i:, n_i:] @ R
    for i in range(n_i):
        best = R @ np.linalg.solve(M_rr, R.T @ original.M[n_i:, i])
        attained = (original.M[i, n_i:] @ best) ** 2 / (best @ original.M[n_i:, n_i:] @ best)
        np.testing.assert_allclose(attained, fractions[i], rtol=1e-10)
    assert changes.dominant_mode(original) == int(np.argmax(fractions))
