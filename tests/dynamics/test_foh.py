"""Tests of recla.dynamics.foh: the exact first-order-hold coefficients."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la

from recla.dynamics.foh import (
    complex_weights,
    expm_batched,
    first_order_hold,
    modal_coefficients,
    phi_functions,
)


def _longdouble_weights(omega: float, zeta: float, h: float) -> np.ndarray:
    """A, B of the FOH recurrence in extended precision (Taylor series, no scaling)."""
    X = np.zeros((4, 4), dtype=np.longdouble)
    X[0, 1] = h
    X[1, 0] = -np.longdouble(omega) ** 2 * h
    X[1, 1] = -2 * np.longdouble(zeta) * omega * h
    X[1, 2] = h
    X[2, 3] = 1
    E = np.eye(4, dtype=np.longdouble)
    term = np.eye(4, dtype=np.longdouble)
    for k in range(1, 40):
        term = term @ X / k
        E = E + term
    return np.array([E[0, 2] - E[0, 3], E[0, 3]], dtype=np.longdouble)


@pytest.mark.skipif(np.finfo(np.longdouble).eps >= np.finfo(np.float64).eps,
                    reason="no extended precision on this platform")
def test_force_weights_are_accurate_at_small_omega_h() -> None:
    """A, B at omega h = 3e-3 to 1e-14, where the closed forms (pyyeti's) lose ~5e-10."""
    h = 1e-3
    omega = np.array([2 * np.pi * 0.5, 2 * np.pi * 5.0])
    coef = modal_coefficients(omega, np.full(2, 0.02), h)
    for i, w in enumerate(omega):
        ref = _longdouble_weights(float(w), 0.02, h).astype(float)
        np.testing.assert_allclose(coef[i, 2:4], ref, rtol=1e-14, atol=0)


def test_modal_coefficients_match_the_dense_exponential() -> None:
    """All ten coefficients against scipy.linalg.expm of the augmented matrix, every regime:
    rigid, slow, stiff (omega h = 50), critically and over-damped."""
    h = 1e-3
    omega = np.array([0.0, 0.1, 3.0, 300.0, 3000.0, 5e4, 500.0, 500.0])
    zeta = np.array([0.0, 0.01, 0.02, 0.05, 0.3, 0.01, 1.0, 4.0])
    coef = modal_coefficients(omega, zeta, h)
    n = omega.size
    A = np.zeros((n, 2, 2))
    A[:, 0, 1] = 1.0
    A[:, 1, 0] = -(omega**2)
    A[:, 1, 1] = -2 * zeta * omega
    B = np.zeros((n, 2, 1))
    B[:, 1, 0] = 1.0
    F, G0, G1 = first_order_hold(A, B, h, np.maximum(omega, 1 / h))
    ref = np.stack([F[:, 0, 0], F[:, 0, 1], G0[:, 0, 0], G1[:, 0, 0],
                    F[:, 1, 0], F[:, 1, 1], G0[:, 1, 0], G1[:, 1, 0]], axis=1)
    scale = np.abs(ref).max(axis=0)  # per coefficient: entries span many decades
    assert np.all(np.abs(coef[:, :8] - ref) <= 1e-13 * scale + 1e-13 * np.abs(ref))
    np.testing.assert_array_equal(coef[:, 8], 2 * zeta * omega)
    np.testing.assert_array_equal(coef[:, 9], omega**2)


def test_undamped_coefficients_match_the_closed_form() -> None:
    """F = [[c, s/w], [-w s, c]], B = 1/w^2 - s/(w^3 h) up to omega h = 50."""
    h = 1e-3
    omega = np.array([0.5, 5.0, 50.0]) / h
    c, s = np.cos(omega * h), np.sin(omega * h)
    coef = modal_coefficients(omega, np.zeros(3), h)
    np.testing.assert_allclose(coef[:, [0, 1, 4, 5]],
                               np.stack([c, s / omega, -omega * s, c], 1), rtol=5e-13, atol=0)
    np.testing.assert_allclose(coef[:, 3], 1 / omega**2 - s / (omega**3 * h), rtol=5e-13)
    np.testing.assert_allclose(coef[:, 7], (1 - c) / (omega**2 * h), rtol=5e-13)


def test_batched_exponential_matches_scipy() -> None:
    rng = np.random.default_rng(0)
    X = rng.standard_normal((40, 4, 4)) * np.logspace(-3, 2, 40)[:, None, None]
    ref = np.stack([la.expm(x) for x in X])
    err = np.abs(expm_batched(X) - ref).max(axis=(1, 2)) / np.abs(ref).max(axis=(1, 2))
    assert err.max() < 1e-11  # norms up to ~400: squaring amplifies roundoff a little


def test_phi_functions_across_the_series_switch() -> None:
    z = np.array([0.0, 1e-12j, 1e-4 - 2e-4j, 0.4999 + 0.001j, 0.5001 + 0.001j, -3 + 40j,
                  -200.0, 2j])
    p1, p2 = phi_functions(z)
    small = np.abs(z) < 1e-3
    np.testing.assert_allclose(p1[small], (1 + z / 2 + z**2 / 6 + z**3 / 24)[small], rtol=1e-15)
    np.testing.assert_allclose(p2[small], (0.5 + z / 6 + z**2 / 24 + z**3 / 120)[small],
                               rtol=1e-15)
    zl = z[~small]
    np.testing.assert_allclose(p1[~small], (np.exp(zl) - 1) / zl, rtol=1e-14)
    np.testing.assert_allclose(p2[~small], (np.exp(zl) - 1 - zl) / zl**2, rtol=1e-12)


def test_complex_weights_match_the_augmented_exponential() -> None:
    """y' = lam y + w, w linear over the step: E, P, Q against expm of the augmented 3 x 3
    matrix [[lam h, h, 0], [0, 0, 1], [0, 0, 0]] (slow, fast, real and zero eigenvalues)."""
    lam = np.array([-0.3 + 20j, -1e-3 + 1e-2j, 0.0, -50.0, -2.0 + 3e3j])
    h = 0.01
    E, P, Q = complex_weights(lam, h)
    for k, value in enumerate(lam):
        X = np.array([[value * h, h, 0], [0, 0, 1], [0, 0, 0]], dtype=complex)
        ref = la.expm(X)
        np.testing.assert_allclose(E[k], ref[0, 0], rtol=1e-14)
        np.testing.assert_allclose(Q[k], ref[0, 2], rtol=1e-12)
        np.testing.assert_allclose(P[k], ref[0, 1] - ref[0, 2], rtol=1e-12)
