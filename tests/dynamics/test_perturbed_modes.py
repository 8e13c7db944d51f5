"""The complex modes by refinement from the undamped modes against LAPACK, closed forms,
pyyeti, and the fallback to dgeev."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
from pyyeti import ode

from recla.dynamics import complex_modes as complex_modes_module
from recla.dynamics import perturbed_modes as pm
from recla.dynamics.complex_modes import complex_modes
from recla.dynamics.coupled import solve_coupled

EPS = np.finfo(float).eps


def modal_damping(omega: np.ndarray, zeta: float, seed: int, spread: float = 0.5) -> np.ndarray:
    """A full, positive definite, non-proportional damping around ``2 zeta omega``."""
    rng = np.random.default_rng(seed)
    n = omega.size
    X = rng.standard_normal((n, n))
    S = np.sqrt(2 * zeta * omega)
    return S[:, None] * (np.eye(n) + spread * (X @ X.T) / n) * S[None, :]


def state_matrix(W: np.ndarray, C: np.ndarray) -> np.ndarray:
    sigma = np.sqrt(W)
    n = W.size
    return np.block([[np.zeros((n, n)), np.diag(sigma)], [-np.diag(sigma), -C]])


def check_pairs(W: np.ndarray, C: np.ndarray, lam: np.ndarray, X: np.ndarray) -> None:
    """Eigenvalues as scipy's (Im > 0), residuals at the acceptance level."""
    A = state_matrix(W, C)
    ref = la.eigvals(A)
    ref = np.sort_complex(ref[ref.imag > 0])
    assert lam.size == W.size
    got = np.sort_complex(lam)
    assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-12
    U = np.vstack([np.sqrt(W)[:, None] * X, X * lam])
    residual = np.linalg.norm(A @ U - U * lam, axis=0) / np.linalg.norm(U, axis=0)
    assert residual.max() <= pm.RESIDUAL_RTOL * np.abs(A).sum(axis=0).max()


def check_inverse(modes) -> None:
    """``U U^-1 = I`` over every mode (a conjugate pair counts twice its real part)."""
    n2 = modes.right.shape[0]
    ident = ((modes.right * modes.factor) @ modes.left).real
    assert np.abs(ident - np.eye(n2)).max() < 1e-10


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_systems_match_lapack(seed: int) -> None:
    """Random frequencies (so some close pairs: clusters), 2-5 % damping, full damping."""
    rng = np.random.default_rng(seed)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 150.0, 150))
    C = modal_damping(omega, rng.uniform(0.02, 0.05), seed)
    W = omega**2
    c = np.diag(C)
    assert pm._clusters(W, C, -c / 2 + 1j * np.sqrt(W - c * c / 4))  # clusters exist
    pairs = pm.perturbed_modes(W, C)
    assert pairs is not None
    check_pairs(W, C, *pairs)


def test_clustered_and_repeated_frequencies() -> None:
    """Frequencies in near-repeated pairs (1e-9 apart) and exact triples: every one is a
    cluster; the coupling splits them and the Ritz step resolves it."""
    rng = np.random.default_rng(5)
    base = np.sort(2 * np.pi * rng.uniform(1.0, 80.0, 40))
    omega = np.sort(np.r_[base, base * (1 + 1e-9), base[:20]])
    C = modal_damping(omega, 0.03, 6, spread=1.0)
    pairs = pm.perturbed_modes(omega**2, C)
    assert pairs is not None
    check_pairs(omega**2, C, *pairs)


def test_unsorted_frequencies_come_back_in_their_order() -> None:
    rng = np.random.default_rng(3)
    omega = 2 * np.pi * rng.uniform(1.0, 50.0, 80)
    C = modal_damping(omega, 0.02, 4)
    pairs = pm.perturbed_modes(omega**2, C)
    assert pairs is not None
    lam, X = pairs
    check_pairs(omega**2, C, lam, X)  # the residuals in the given order
    # x_j near e_j outside clusters (a cluster's modes mix)
    assert np.mean(np.argmax(np.abs(X), axis=0) == np.arange(omega.size)) > 0.8
    assert np.allclose(lam.imag, omega, rtol=0.03)


def test_proportional_damping_is_the_closed_form() -> None:
    """Diagonal damping: lam_j = -c_j / 2 + i sqrt(w_j^2 - c_j^2 / 4), x_j = e_j."""
    omega = np.linspace(1.0, 100.0, 70)
    c = 2 * 0.05 * omega
    lam, X = pm.perturbed_modes(omega**2, np.diag(c))  # type: ignore[misc]
    exact = -c / 2 + 1j * np.sqrt(omega**2 - c * c / 4)
    assert np.abs(lam - exact).max() <= 16 * EPS * np.abs(exact).max()
    assert np.abs(np.abs(X) - np.eye(omega.size)).max() < 1e-15


def test_two_close_modes_match_the_characteristic_polynomial() -> None:
    """Two modes 0.1 % apart with a strong coupling (one cluster, the Ritz step alone): the
    roots of det(lam^2 I + lam C + W), a quartic, in closed form."""
    w2 = np.array([100.0**2, 100.1**2])
    C = np.array([[4.0, 1.5], [1.5, 3.0]])
    lam, X = pm.perturbed_modes(w2, C)  # type: ignore[misc]
    quartic = np.polyadd(np.polymul([1, C[0, 0], w2[0]], [1, C[1, 1], w2[1]]),
                         [-C[0, 1] ** 2, 0, 0])
    roots = np.roots(quartic)
    roots = np.sort_complex(roots[roots.imag > 0])
    assert np.abs(np.sort_complex(lam) - roots).max() < 1e-12 * np.abs(roots).max()
    check_pairs(w2, C, lam, X)


@pytest.mark.parametrize("case", ["critical", "no_convergence", "rigid", "huge_cluster"])
def test_declines_and_dgeev_takes_over(case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A mode near critical damping, an iteration cut short, a damped rigid-body mode, or a
    cluster above the limit: perturbed_modes declines, complex_modes falls back to dgeev and
    its modes still invert exactly."""
    rng = np.random.default_rng(9)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 60.0, 90))
    C = modal_damping(omega, 0.02, 10)
    W = omega**2
    if case == "critical":
        C[3, 3] = 1.95 * omega[3]
    elif case == "no_convergence":
        monkeypatch.setattr(pm, "MAX_ITER", 1)
    elif case == "rigid":
        W[0] = 0.0
    else:
        monkeypatch.setattr(pm, "MAX_CLUSTER", 1)
    if case != "rigid":
        assert pm.perturbed_modes(W, C) is None
    calls = []
    dense = complex_modes_module._dense
    monkeypatch.setattr(complex_modes_module, "_dense",
                        lambda *a: (calls.append(1), dense(*a))[1])
    modes = complex_modes(W, C)
    assert calls
    check_inverse(modes)


def test_complex_modes_takes_the_new_path_and_matches_dgeev(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Same eigenvalues, same rcond (min |u^T J u| of unit vectors), an exact inverse."""
    rng = np.random.default_rng(11)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 150.0, 200))
    C = modal_damping(omega, 0.02, 12)
    calls = []
    dense = complex_modes_module._dense
    monkeypatch.setattr(complex_modes_module, "_dense",
                        lambda *a: (calls.append(1), dense(*a))[1])
    new = complex_modes(omega**2, C)
    assert not calls
    old = complex_modes(omega**2, C, perturbation=False)
    assert calls
    assert np.abs(np.sort_complex(new.lam) - np.sort_complex(old.lam)).max() < (
        1e-12 * np.abs(old.lam).max())
    assert new.rcond == pytest.approx(old.rcond, rel=1e-9)
    check_inverse(new)


def test_solve_coupled_on_the_new_path_matches_pyyeti(monkeypatch: pytest.MonkeyPatch) -> None:
    """The benchmark's problem, smaller: 120 modes, 3000 steps, against SolveUnc(pre_eig)."""
    rng = np.random.default_rng(0)
    n = 120
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 150.0, n))
    C = modal_damping(omega, 0.02, 0)
    f = rng.standard_normal((n, 3000))
    h = 1e-3
    calls = []
    monkeypatch.setattr(complex_modes_module, "_dense", lambda *a: calls.append(1))
    ours = solve_coupled(np.eye(n), C, np.diag(omega**2), f, h)
    assert not calls
    ref = ode.SolveUnc(np.eye(n), C, np.diag(omega**2), h, order=1, pre_eig=True).tsolve(f)
    for q in "dva":
        x, y = getattr(ours, q), getattr(ref, q)
        assert np.abs(x - y).max() < 1e-10 * np.abs(y).max()


def test_two_identical_subsystems_stay_exact() -> None:
    """Every eigenvalue double (two uncoupled copies of one system): whichever path takes it
    (a Ritz basis of each double pair, or dgeev and its LU fallback), the modes invert."""
    rng = np.random.default_rng(21)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 60.0, 40))
    C1 = modal_damping(omega, 0.02, 22)
    W = np.r_[omega, omega] ** 2
    C = la.block_diag(C1, C1)
    modes = complex_modes(W, C)
    check_inverse(modes)
    ref = la.eigvals(state_matrix(W, C))
    ref = np.sort_complex(ref[ref.imag > 0])
    assert np.abs(np.sort_complex(modes.lam) - ref).max() < 1e-12 * np.abs(ref).max()
