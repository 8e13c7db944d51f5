"""The eigen-path chosen by cost: the envelope, and the choice on small and larger models."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from conftest import free_beam, paper_system

from recla.dynamics.eigencost import envelope, estimate
from recla.dynamics.modal import normal_modes


def test_envelope_of_a_band_and_of_a_full_matrix():
    n = 7
    band = sp.diags_array([np.ones(n - 2), np.ones(n - 1), np.ones(n), np.ones(n - 1),
                           np.ones(n - 2)], offsets=[-2, -1, 0, 1, 2])
    np.testing.assert_array_equal(envelope(band), [0, 1, 2, 2, 2, 2, 2])
    np.testing.assert_array_equal(envelope(np.ones((n, n))), np.arange(n))
    # A random renumbering of the band is undone by the Cuthill-McKee order.
    perm = np.random.default_rng(0).permutation(n)
    shuffled = sp.csr_array(band)[perm][:, perm]
    assert envelope(shuffled).max() <= 2


def test_small_models_stay_dense_and_larger_ones_go_sparse():
    M, K = paper_system()
    small = estimate(M, K, 13)
    assert small.path == "dense" and small.sparse_seconds > small.dense_seconds
    M, K = free_beam(150, "consistent")
    larger = estimate(M, K, 13)
    assert larger.n == 906 and larger.path == "sparse"
    # A beam line's factor has a bandwidth of about two nodes: a fill of order 2 * 12 n.
    assert larger.fill < 30 * larger.n
    more = estimate(M, K, 300)
    assert more.sparse_seconds > larger.sparse_seconds


def test_the_chosen_path_finds_the_dense_modes():
    M, K = free_beam(150, "consistent")
    chosen = normal_modes(sp.csr_array(M), sp.csr_array(K), n_modes=16)
    dense = normal_modes(M, K, n_modes=16, solver="dense")
    np.testing.assert_allclose(chosen.omega, dense.omega, rtol=1e-9, atol=1e-9)
