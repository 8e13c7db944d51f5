"""Tests of recla.dynamics.integrate: exact responses to piecewise-linear forces, from rest."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
import scipy.signal as sg

from recla.dynamics.integrate import (
    Response,
    march_modal,
    march_state,
    modal_recurrence,
    solve_coupled,
    solve_modal,
    state_recurrence,
    static_response,
)
from recla.errors import InputError

H = 0.05
"""A coarse step, s: omega h = 0.94 for the 3 Hz oscillator, so only exactness passes."""
OMEGA = 2 * np.pi * 3.0
TIMES = np.arange(61) * H

Triple = tuple[np.ndarray, np.ndarray, np.ndarray]


def rel_err(x: np.ndarray, ref: np.ndarray) -> float:
    """max |x - ref| / max |ref|."""
    return float(np.max(np.abs(x - ref)) / np.max(np.abs(ref)))


def assert_response(r: Response, d: np.ndarray, v: np.ndarray, a: np.ndarray, tol: float) -> None:
    for name, got, want in (("d", r.d, d), ("v", r.v, v), ("a", r.a, a)):
        err = rel_err(got, want)
        assert err < tol, f"{name}: relative error {err:.2e}"


def step_response(omega: float, zeta: float, t: np.ndarray) -> Triple:
    """x, x', x'' of x'' + 2 zeta omega x' + omega^2 x = 1 (t >= 0+), from rest."""
    if zeta < 1:
        wd = omega * np.sqrt(1 - zeta**2)
        e = np.exp(-zeta * omega * t)
        c, s = np.cos(wd * t), np.sin(wd * t)
        x = (1 - e * (c + zeta * omega / wd * s)) / omega**2
        return x, e * s / wd, e * (c - zeta * omega / wd * s)
    if zeta == 1:
        e = np.exp(-omega * t)
        return (1 - e * (1 + omega * t)) / omega**2, t * e, e * (1 - omega * t)
    root = np.sqrt(zeta**2 - 1)
    s1, s2 = -omega * (zeta - root), -omega * (zeta + root)
    e1, e2 = np.exp(s1 * t), np.exp(s2 * t)
    x = 1 / omega**2 + (s2 * e1 - s1 * e2) / (omega**2 * (s1 - s2))
    return x, (e1 - e2) / (s1 - s2), (s1 * e1 - s2 * e2) / (s1 - s2)


def ramp_response(omega: float, zeta: float, t: np.ndarray) -> Triple:
    """x, x', x'' for the force f = t: x is the integral of the step response."""
    x_step, v_step, _ = step_response(omega, zeta, t)
    steady = (t - 2 * zeta / omega) / omega**2
    if zeta < 1:
        wd = omega * np.sqrt(1 - zeta**2)
        e = np.exp(-zeta * omega * t)
        c, s = np.cos(wd * t), np.sin(wd * t)
        transient = e * (2 * zeta / omega * c + (2 * zeta**2 - 1) / wd * s) / omega**2
    elif zeta == 1:
        transient = np.exp(-omega * t) * (2 / omega + t) / omega**2
    else:
        root = np.sqrt(zeta**2 - 1)
        s1, s2 = -omega * (zeta - root), -omega * (zeta + root)
        c1, c2 = s2 / (omega**2 * (s1 - s2)), -s1 / (omega**2 * (s1 - s2))
        transient = c1 / s1 * np.exp(s1 * t) + c2 / s2 * np.exp(s2 * t)
    return steady + transient, x_step, v_step


def rigid_double_integral(f: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """x and x' of x'' = f, f linear between samples, integrated segment by segment."""
    x, v = np.zeros_like(f), np.zeros_like(f)
    for k in range(f.size - 1):
        slope = (f[k + 1] - f[k]) / h
        v[k + 1] = v[k] + f[k] * h + slope * h**2 / 2
        x[k + 1] = x[k] + v[k] * h + f[k] * h**2 / 2 + slope * h**3 / 6
    return x, v


def lsim_state(A: np.ndarray, B: np.ndarray, f: np.ndarray, h: float) -> np.ndarray:
    """States (n_states, n_t) of y' = A y + B f by scipy.signal.lsim (linear interpolation)."""
    t = np.arange(f.shape[1]) * h
    n_s = A.shape[0]
    system = (A, B, np.eye(n_s), np.zeros((n_s, B.shape[1])))
    _, _, y = sg.lsim(system, f.T, t)
    return np.reshape(y, (f.shape[1], n_s)).T


def random_spd(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    Q = rng.standard_normal((n, n))
    return scale * (Q @ Q.T / n + 0.2 * np.eye(n))


# ---------------------------------------------------------------- closed forms


def test_recurrences_match_closed_form_undamped() -> None:
    """F = expm(A h), G0 = Γ1 - Γ2, G1 = Γ2 entry by entry, up to omega h = 50.

    Without the balancing of the exponential the small entries at omega h = 50 are off by
    about 1.5e-12; with it by 2e-13.
    """
    h = 1e-3
    omega = np.array([0.5, 5.0, 50.0]) / h
    c, s = np.cos(omega * h), np.sin(omega * h)
    F = np.stack([np.stack([c, s / omega], -1), np.stack([-omega * s, c], -1)], -2)
    Gamma1 = np.stack([(1 - c) / omega**2, s / omega], -1)
    Gamma2 = np.stack([1 / omega**2 - s / (omega**3 * h), (1 - c) / (omega**2 * h)], -1)
    rec = modal_recurrence(omega, 0.0, h)
    # the same modes as a diagonal coupled system, read back mode by mode
    m = np.array([1.0, 2.0, 0.5])
    state = state_recurrence(np.diag(m), np.zeros((3, 3)), np.diag(m * omega**2), h)
    rows = [[i, 3 + i] for i in range(3)]
    F_state = np.stack([state.F[np.ix_(r, r)] for r in rows])
    G0_state = np.stack([state.G0[r, i] for i, r in enumerate(rows)]) * m[:, None]
    G1_state = np.stack([state.G1[r, i] for i, r in enumerate(rows)]) * m[:, None]
    for got in (rec.F, F_state):
        np.testing.assert_allclose(got, F, rtol=5e-13, atol=0)
    for got in (rec.G0, G0_state):
        np.testing.assert_allclose(got, Gamma1 - Gamma2, rtol=5e-13, atol=0)
    for got in (rec.G1, G1_state):
        np.testing.assert_allclose(got, Gamma2, rtol=5e-13, atol=0)


def test_undamped_step_and_ramp() -> None:
    t, w, F0 = TIMES, OMEGA, 3.7
    step = solve_modal([w], [0.0], np.full((1, t.size), F0), H)
    assert_response(
        step,
        F0 / w**2 * (1 - np.cos(w * t)),
        F0 / w * np.sin(w * t),
        F0 * np.cos(w * t),
        1e-10,
    )
    ramp = solve_modal([w], [0.0], t[None, :], H)
    assert_response(
        ramp,
        (t - np.sin(w * t) / w) / w**2,
        (1 - np.cos(w * t)) / w**2,
        np.sin(w * t) / w,
        1e-10,
    )


@pytest.mark.parametrize("zeta", [0.05, 1.0, 2.5])
def test_damped_step_and_ramp(zeta: float) -> None:
    t = TIMES
    step = solve_modal([OMEGA], zeta, np.ones((1, t.size)), H)
    assert_response(step, *step_response(OMEGA, zeta, t), 1e-10)
    ramp = solve_modal([OMEGA], zeta, t[None, :], H)
    assert_response(ramp, *ramp_response(OMEGA, zeta, t), 1e-10)


def test_rigid_mode_is_exact_double_integral() -> None:
    f = np.random.default_rng(1).standard_normal(200)
    r = solve_modal([0.0], [0.3], f[None, :], H)
    x, v = rigid_double_integral(f, H)
    assert_response(r, x[None], v[None], f[None], 1e-12)


def test_long_run_roundoff() -> None:
    """1e5 steps of 1 ms: a rigid mode and lightly damped 0.1 Hz and 0.01 Hz modes.

    Measured: 4e-12 at worst. lfilter on the second-order difference equation gives 7e-9.
    """
    h, n_t = 1e-3, 100_001
    t = np.arange(n_t) * h
    omega = np.array([0.0, 2 * np.pi * 0.1, 2 * np.pi * 0.1, 2 * np.pi * 0.01])
    zeta = np.array([0.0, 0.0, 0.001, 0.0])
    r = solve_modal(omega, zeta, np.ones((omega.size, n_t)), h)
    assert_response(Response(d=r.d[:1], v=r.v[:1], a=r.a[:1]), t**2 / 2, t, np.ones(n_t), 1e-10)
    for i in range(1, omega.size):
        x, v, a = step_response(omega[i], zeta[i], t)
        assert_response(Response(d=r.d[i], v=r.v[i], a=r.a[i]), x, v, a, 1e-10)
    # the coupled loop, on the rigid mode and the damped 0.1 Hz mode
    c = solve_coupled(
        np.eye(2),
        np.diag([0.0, 2 * zeta[2] * omega[2]]),
        np.diag([0.0, omega[2] ** 2]),
        np.ones((2, n_t)),
        h,
    )
    assert_response(Response(d=c.d[0], v=c.v[0], a=c.a[0]), r.d[0], r.v[0], r.a[0], 1e-10)
    step = step_response(omega[2], zeta[2], t)
    assert_response(Response(d=c.d[1], v=c.v[1], a=c.a[1]), *step, 1e-10)


# ---------------------------------------------------------------- against lsim


def test_modal_batch_matches_lsim() -> None:
    rng = np.random.default_rng(2)
    h = 0.01
    omega = 2 * np.pi * np.array([0.0, 2.0, 5.0, 8.0, 12.0])
    zeta = np.array([0.0, 0.0, 0.02, 1.0, 3.0])
    f = rng.standard_normal((omega.size, 300))
    r = solve_modal(omega, zeta, f, h)
    for i in range(omega.size):
        A = np.array([[0.0, 1.0], [-(omega[i] ** 2), -2 * zeta[i] * omega[i]]])
        y = lsim_state(A, np.array([[0.0], [1.0]]), f[i : i + 1], h)
        assert rel_err(r.d[i], y[0]) < 1e-9
        assert rel_err(r.v[i], y[1]) < 1e-9


def test_coupled_matches_lsim() -> None:
    rng = np.random.default_rng(3)
    n, h = 6, 0.01
    M = random_spd(rng, n, 2.0)
    K = random_spd(rng, n, 4e3)
    C = random_spd(rng, n, 1.0) + 0.5 * np.diag(rng.uniform(0, 1, n))
    f = rng.standard_normal((n, 300))
    r = solve_coupled(M, C, K, f, h)
    Minv = la.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    y = lsim_state(A, np.vstack([np.zeros((n, n)), Minv]), f, h)
    assert rel_err(r.d, y[:n]) < 1e-9
    assert rel_err(r.v, y[n:]) < 1e-9
    assert rel_err(r.a, A[n:] @ y + Minv @ f) < 1e-9


# ---------------------------------------------------------------- coupled vs uncoupled


def test_diagonal_system_coupled_equals_modal() -> None:
    rng = np.random.default_rng(4)
    m = np.array([2.0, 1.0, 0.5, 3.0])
    k = np.array([0.0, 1e3, 4e3, 9e4])
    c = np.array([0.0, 1.0, 30.0, 2e3])
    f = rng.standard_normal((4, 250))
    coupled = solve_coupled(np.diag(m), np.diag(c), np.diag(k), f, 0.01)
    omega = np.sqrt(k / m)
    zeta = np.divide(c, 2 * np.sqrt(k * m), out=np.zeros(4), where=k > 0)
    modal = solve_modal(omega, zeta, f / m[:, None], 0.01)
    assert_response(coupled, modal.d, modal.v, modal.a, 1e-11)


def test_rigid_elastic_mass_coupling_is_kept() -> None:
    """1 rigid + 2 elastic coordinates, the mass coupled between rigid and elastic."""
    h, n_t = 0.005, 400
    M = np.array([[10.0, 1.5, -0.8], [1.5, 1.0, 0.0], [-0.8, 0.0, 1.0]])
    K = np.diag([0.0, (2 * np.pi * 2) ** 2, (2 * np.pi * 5) ** 2])
    lam, Phi = la.eigh(K, M)
    omega = np.sqrt(np.clip(lam, 0, None))
    zeta = np.array([0.0, 0.02, 0.02])
    C = M @ Phi @ np.diag(2 * zeta * omega) @ Phi.T @ M
    t = np.arange(n_t) * h
    f = np.zeros((3, n_t))
    f[0] = 100.0 * np.sin(np.pi * t / 0.2) * (t <= 0.2)

    r = solve_coupled(M, C, K, f, h)
    reference = solve_modal(omega, zeta, Phi.T @ f, h).map(Phi)
    assert_response(r, reference.d, reference.v, reference.a, 1e-9)

    # dropping the off-diagonal mass changes the answer completely
    uncoupled = solve_coupled(np.diag(np.diag(M)), C, K, f, h)
    assert rel_err(uncoupled.d, r.d) > 0.01
    assert rel_err(uncoupled.d[1:], r.d[1:]) > 0.5
    assert rel_err(uncoupled.a, r.a) > 0.01


# ---------------------------------------------------------------- API details


def test_recurrences_reused_and_short_forces() -> None:
    rec = modal_recurrence([0.0, 3.0], [0.0, 0.1], 0.1)
    one = march_modal(rec, np.array([[2.0], [5.0]]))
    np.testing.assert_array_equal(one.d, 0.0)
    np.testing.assert_array_equal(one.a, [[2.0], [5.0]])
    srec = state_recurrence(np.diag([1.0, 2.0]), np.diag([0.0, 1.2]), np.diag([0.0, 18.0]), 0.1)
    f = np.vstack([np.ones(5), 2 * np.ones(5)])
    modal = march_modal(rec, f / np.array([[1.0], [2.0]]))
    assert_response(march_state(srec, f), modal.d, modal.v, modal.a, 1e-12)


def test_static_response_follows_force() -> None:
    t = np.arange(7) * 0.1
    f = np.vstack([3 * t**2, 1 - t])
    r = static_response(f, 0.1)
    np.testing.assert_array_equal(r.d, f)
    np.testing.assert_allclose(r.v[:, 1:-1], np.vstack([6 * t, -np.ones(7)])[:, 1:-1], atol=1e-12)
    np.testing.assert_allclose(
        r.a[:, 2:-2], np.vstack([6 * np.ones(7), np.zeros(7)])[:, 2:-2], atol=1e-10
    )
    assert static_response(np.zeros((0, 7)), 0.1).a.shape == (0, 7)


def test_response_map() -> None:
    r = Response(d=np.ones((2, 3)), v=2 * np.ones((2, 3)), a=3 * np.ones((2, 3)))
    T = np.array([[1.0, -1.0], [1.0, 1.0], [0.5, 0.0]])
    m = r.map(T)
    np.testing.assert_array_equal(m.d, T @ r.d)
    np.testing.assert_array_equal(m.v, T @ r.v)
    np.testing.assert_array_equal(m.a, T @ r.a)


# ---------------------------------------------------------------- bad input

GOOD_F = np.zeros((2, 5))


@pytest.mark.parametrize(
    ("args", "where"),
    [
        (([1.0, 2.0], 0.0, np.zeros((3, 5)), 0.1), "force"),
        (([1.0, 2.0], 0.0, np.zeros(5), 0.1), "force"),
        (([1.0, 2.0], 0.0, np.zeros((2, 0)), 0.1), "force"),
        (([1.0, 2.0], 0.0, np.array([[0.0, np.nan], [0.0, 0.0]]), 0.1), "force"),
        (([1.0, 2.0], 0.0, GOOD_F, 0.0), "h"),
        (([1.0, 2.0], 0.0, GOOD_F, -0.1), "h"),
        (([1.0, 2.0], 0.0, GOOD_F, np.nan), "h"),
        (([1.0, np.nan], 0.0, GOOD_F, 0.1), "omega"),
        (([1.0, -2.0], 0.0, GOOD_F, 0.1), "omega"),
        (([[1.0, 2.0]], 0.0, GOOD_F, 0.1), "omega"),
        (([1.0, 2.0], [0.1, -0.1], GOOD_F, 0.1), "zeta"),
        (([1.0, 2.0], [0.1, 0.1, 0.1], GOOD_F, 0.1), "zeta"),
        (([1.0, 2.0], [0.1, np.nan], GOOD_F, 0.1), "zeta"),
    ],
)
def test_solve_modal_rejects_bad_input(args: tuple, where: str) -> None:
    with pytest.raises(InputError) as info:
        solve_modal(*args)
    assert info.value.where == where


I2 = np.eye(2)


@pytest.mark.parametrize(
    ("args", "where"),
    [
        ((np.diag([1.0, -1.0]), I2, I2, GOOD_F, 0.1), "M"),
        ((np.array([[1.0, 2.0], [2.0, 1.0]]), I2, I2, GOOD_F, 0.1), "M"),
        ((np.array([[1.0, 0.5], [0.0, 1.0]]), I2, I2, GOOD_F, 0.1), "M"),
        ((np.ones((2, 3)), I2, I2, GOOD_F, 0.1), "M"),
        ((I2, np.eye(3), I2, GOOD_F, 0.1), "C"),
        ((I2, I2, np.array([[1.0, np.inf], [0.0, 1.0]]), GOOD_F, 0.1), "K"),
        ((I2, I2, I2, np.zeros((3, 5)), 0.1), "force"),
        ((I2, I2, I2, GOOD_F, 0.0), "h"),
    ],
)
def test_solve_coupled_rejects_bad_input(args: tuple, where: str) -> None:
    with pytest.raises(InputError) as info:
        solve_coupled(*args)
    assert info.value.where == where
