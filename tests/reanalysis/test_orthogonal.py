"""Block orthogonalisation of a Ritz basis, and reduced modes solved quasi-statically."""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from recla.dynamics.integrate import solve_modal, static_response
from recla.dynamics.modal import normal_modes
from recla.reanalysis.orthogonal import orthogonal_blocks
from recla.reanalysis.solve import quasi_static_above


def _raw(rng: np.random.Generator):
    """Ten vectors in R^12: 4 orthonormal ones, 4 more (one a combination of the first
    block), 2 more (one in the span of everything before)."""
    Q, _ = la.qr(rng.standard_normal((12, 12)))
    first = Q[:, :4]
    second = np.column_stack([Q[:, 4], Q[:, 5] + first[:, 0], first @ [1.0, 2.0, 0.0, 1.0],
                              Q[:, 6]])
    third = np.column_stack([second[:, 0] - 3 * first[:, 1], Q[:, 7] + second[:, 3]])
    return np.hstack([first, second, third]), Q[:, 8]


def test_blocks_are_orthonormal_and_dependent_columns_go():
    V, _ = _raw(np.random.default_rng(1))
    N = V.T @ V
    T, sizes = orthogonal_blocks(N, [np.arange(4), np.arange(4, 8), np.arange(8, 10)])
    assert sizes == [4, 3, 1]
    np.testing.assert_allclose(T.T @ N @ T, np.eye(8), atol=1e-12)
    # the first block is kept as it is: its columns are the first four raw columns
    np.testing.assert_allclose(T[:, :4], np.eye(10)[:, :4], atol=0)
    # the span is that of all ten columns
    P = V @ T
    np.testing.assert_allclose(P @ P.T @ V, V, atol=1e-12)


def test_a_direction_below_the_data_noise_is_dropped():
    """A new direction of squared norm 1e-8 is kept from exact data, and dropped when the
    data's Gram matrix shows rounding of 1e-9 (a negative eigenvalue it cannot have)."""
    V, unused = _raw(np.random.default_rng(2))
    V[:, 9] = V[:, 7] + 1e-4 * unused  # nearly the second block's last column
    N = V.T @ V
    blocks = [np.arange(4), np.arange(4, 8), np.arange(8, 10)]
    assert orthogonal_blocks(N, blocks)[1] == [4, 3, 1]  # column 8 is dependent
    noisy = N.copy()
    noisy[8:, 8:] -= 1e-9 * np.eye(2)  # rounding of 1e-9 in the last block: indefinite
    assert orthogonal_blocks(noisy, blocks)[1] == [4, 3, 0]


def test_a_least_noise_given_for_one_block_cuts_that_block_alone():
    """Rounding need not show as a negative eigenvalue: a block's least noise (``floor``)
    drops its direction of squared norm 1e-8 where the floor says the data resolve only
    directions above 100 times 1e-9, and a floor given to the other block drops nothing."""
    V, unused = _raw(np.random.default_rng(2))
    V[:, 9] = V[:, 7] + 1e-4 * unused
    N = V.T @ V
    blocks = [np.arange(4), np.arange(4, 8), np.arange(8, 10)]
    assert orthogonal_blocks(N, blocks, floor=[0.0, 1e-9])[1] == [4, 3, 0]
    assert orthogonal_blocks(N, blocks, floor=[1e-9, 0.0])[1] == [4, 3, 1]
    assert orthogonal_blocks(N, blocks, floor=[0.0, 1e-12])[1] == [4, 3, 1]


def test_quasi_static_modes_respond_to_their_force():
    """A 1 kHz mode moved to the static modes follows F / omega^2; a 1 Hz one stays."""
    omega = 2 * np.pi * np.array([1.0, 1000.0])
    M, K = np.eye(2), np.diag(omega**2)
    modes = quasi_static_above(normal_modes(M, K), cutoff_hz=100.0)
    np.testing.assert_allclose(modes.omega, omega[:1])
    h, t = 1e-3, np.arange(2001) * 1e-3
    f = np.sin(2 * np.pi * 2 * t) * (t > 0)
    q = static_response(modes.Psi.T @ np.vstack([0 * f, f]), h)
    exact = solve_modal(omega[1:], np.array([0.02]), f[None, :], h)
    # the quasi-static answer differs from the exact one by the (tiny) dynamic overshoot
    assert np.abs((modes.Psi @ q.d)[1] - exact.d[0]).max() < 1e-3 * np.abs(exact.d).max()


def test_a_column_of_no_positive_norm_spans_nothing_and_costs_the_block_nothing():
    """A raw column whose own norm is negative rounding (a residual vector of a rounded
    package whose mass came out negative) used to be scaled by 1e-150 to unit diagonal: its
    eigenvalue of -1e282 made the whole block noise, and the block kept nothing (on pyyeti's
    outboard at 13 modes and eight digits, every residual vector, and auto's boundary forces
    moved 97 % of their peak from the exact package's answer; now 11 %)."""
    N = np.diag([1.0, 1.0, -1e-18])
    T, sizes = orthogonal_blocks(N, [np.array([0]), np.array([1, 2])])
    assert sizes == [1, 1]
    np.testing.assert_allclose(T.T @ N @ T, np.eye(2), atol=1e-15)
    np.testing.assert_array_equal(T[2], 0.0)


def test_a_block_that_others_follow_hands_them_little_of_its_rounding():
    """A middle block whose Gram matrix reads -1e-8 (two columns nearly equal, their
    rounding level) and holds a direction of norm 1e-5 (a column nearly the first block's):
    the last block would inherit that rounding amplified to about 1e-3, so the middle block
    keeps only what stands 1e4 times above its rounding. As the last block, nothing follows
    it, and it keeps every direction above 100 times (``orthogonal_block``'s notes)."""
    N = np.eye(5)
    N[1, 2] = N[2, 1] = 1.0 + 1e-8  # indefinite: [[1, 1 + e], [1 + e, 1]] has -e
    N[0, 3] = N[3, 0] = 1.0
    N[3, 3] = 1.0 + 1e-5  # column 3 is column 0 and 1e-5 of its own
    _, sizes = orthogonal_blocks(N, [np.array([0]), np.array([1, 2, 3]), np.array([4])])
    assert sizes == [1, 1, 1]
    _, sizes = orthogonal_blocks(N, [np.array([0]), np.array([4]), np.array([1, 2, 3])])
    assert sizes == [1, 1, 2]


def test_a_deferred_block_keeps_what_only_the_carried_cut_would_drop():
    """The middle block of ``test_a_block_that_others_follow_hands_them_little_of_its_
    rounding``: its direction of norm 1e-5 stands between its last-block cut (100 times its
    rounding, 1e-8) and its carried cut (1e4 times). Deferred, it is orthogonalised after
    the last block, against the whole basis, and kept; the basis stays orthonormal."""
    N = np.eye(5)
    N[1, 2] = N[2, 1] = 1.0 + 1e-8
    N[0, 3] = N[3, 0] = 1.0
    N[3, 3] = 1.0 + 1e-5
    blocks = [np.array([0]), np.array([1, 2, 3]), np.array([4])]
    assert orthogonal_blocks(N, blocks)[1] == [1, 1, 1]
    T, sizes = orthogonal_blocks(N, blocks, deferred={1})
    assert sizes == [1, 2, 1]
    np.testing.assert_allclose(T[:, 1:].T @ N @ T[:, 1:], np.eye(3), atol=1e-9)
    assert abs(T[3, -1]) > 0.5  # the deferred direction, last: column 3's own part
    V, _ = _raw(np.random.default_rng(1))  # exact data: nothing is deferred
    exact = V.T @ V
    raw = [np.arange(4), np.arange(4, 8), np.arange(8, 10)]
    np.testing.assert_array_equal(orthogonal_blocks(exact, raw, deferred={1})[0],
                                  orthogonal_blocks(exact, raw)[0])
