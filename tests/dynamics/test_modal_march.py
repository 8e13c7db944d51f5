"""Uncoupled modal integration: closed forms, pyyeti, numba against numpy, batches, errors."""

from __future__ import annotations

import numpy as np
import pytest
from pyyeti import ode

from recla.dynamics.integrate import (
    Response,
    march_modal,
    march_state,
    modal_recurrence,
    solve_modal,
    state_recurrence,
)
from recla.dynamics.kernels import numba_kernels
from recla.errors import InputError

HAVE_NUMBA = numba_kernels() is not None
BACKENDS = ["numpy", *(["numba"] if HAVE_NUMBA else [])]
needs_numba = pytest.mark.skipif(not HAVE_NUMBA, reason="numba does not import")


def rel_err(x: np.ndarray, ref: np.ndarray) -> float:
    """max |x - ref| / max |ref|."""
    return float(np.max(np.abs(x - ref)) / np.max(np.abs(ref)))


def worst(r: Response, ref: Response) -> float:
    """The worst relative error over d, v and a."""
    return max(rel_err(getattr(r, k), getattr(ref, k)) for k in "dva")


def step_response(omega: float, zeta: float, t: np.ndarray):
    """x, x', x'' of x'' + 2 zeta omega x' + omega^2 x = 1 (t >= 0+), from rest."""
    if zeta < 1:
        wd = omega * np.sqrt(1 - zeta**2)
        e = np.exp(-zeta * omega * t)
        c, s = np.cos(wd * t), np.sin(wd * t)
        return (1 - e * (c + zeta * omega / wd * s)) / omega**2, e * s / wd, \
            e * (c - zeta * omega / wd * s)
    if zeta == 1:
        e = np.exp(-omega * t)
        return (1 - e * (1 + omega * t)) / omega**2, t * e, e * (1 - omega * t)
    root = np.sqrt(zeta**2 - 1)
    s1, s2 = -omega * (zeta - root), -omega * (zeta + root)
    e1, e2 = np.exp(s1 * t), np.exp(s2 * t)
    x = 1 / omega**2 + (s2 * e1 - s1 * e2) / (omega**2 * (s1 - s2))
    return x, (e1 - e2) / (s1 - s2), (s1 * e1 - s2 * e2) / (s1 - s2)


def free_response(omega: float, zeta: float, d0: float, v0: float, t: np.ndarray):
    """x, x', x'' of the free underdamped oscillator from (d0, v0)."""
    wd = omega * np.sqrt(1 - zeta**2)
    s = zeta * omega
    e = np.exp(-s * t)
    c, sn = np.cos(wd * t), np.sin(wd * t)
    B = (v0 + s * d0) / wd
    x = e * (d0 * c + B * sn)
    v = e * ((-s * d0 + wd * B) * c + (-s * B - wd * d0) * sn)
    return x, v, -2 * s * v - omega**2 * x


def modes(n: int, seed: int = 0, rigid: int = 3):
    """Rigid, critically damped, over-damped and lightly damped modes to 150 Hz."""
    rng = np.random.default_rng(seed)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 150, n))
    omega[:rigid] = 0.0
    zeta = rng.uniform(0.0, 0.1, n)
    zeta[rigid] = 1.0
    zeta[rigid + 1] = 3.0
    return omega, zeta, rng


# ---------------------------------------------------------------- closed forms


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("zeta", [0.0, 0.05, 1.0, 2.5])
def test_step_response_for_any_damping(backend: str, zeta: float) -> None:
    """A step on a coarse grid (omega h = 0.94): only an exact integrator passes."""
    h, omega = 0.05, 2 * np.pi * 3.0
    t = np.arange(61) * h
    r = solve_modal([omega], [zeta], np.full((1, t.size), 2.0), h, backend=backend)
    for got, want in zip((r.d[0], r.v[0], r.a[0]), step_response(omega, zeta, t), strict=True):
        assert rel_err(got, 2.0 * want) < 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
def test_rigid_mode_is_the_exact_double_integral(backend: str) -> None:
    h = 0.1
    t = np.arange(41) * h
    f = np.sin(3 * t) + t
    x, v = np.zeros_like(f), np.zeros_like(f)
    for k in range(f.size - 1):
        slope = (f[k + 1] - f[k]) / h
        v[k + 1] = v[k] + f[k] * h + slope * h**2 / 2
        x[k + 1] = x[k] + v[k] * h + f[k] * h**2 / 2 + slope * h**3 / 6
    r = solve_modal([0.0], [0.0], f[None], h, backend=backend)
    assert rel_err(r.d[0], x) < 1e-13 and rel_err(r.v[0], v) < 1e-13
    np.testing.assert_array_equal(r.a[0], f)


@pytest.mark.parametrize("backend", BACKENDS)
def test_free_vibration_from_given_initial_conditions(backend: str) -> None:
    h, omega, zeta = 0.01, 2 * np.pi * 2.0, 0.03
    t = np.arange(500) * h
    r = solve_modal([omega], [zeta], np.zeros((1, t.size)), h, d0=[0.3], v0=[-2.0],
                    backend=backend)
    for got, want in zip((r.d[0], r.v[0], r.a[0]), free_response(omega, zeta, 0.3, -2.0, t),
                         strict=True):
        assert rel_err(got, want) < 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
def test_static_start_under_a_constant_force_stays_static(backend: str) -> None:
    """initial="static": the elastic modes sit at f/omega^2 for ever (to the roundoff walk of
    F + (A + B) omega^2 = 1, 1.5e-13 over 3000 steps), the rigid ones drift f t^2 / 2."""
    h = 1e-3
    omega = np.array([0.0, 0.0, 1.0, 30.0, 900.0])
    zeta = np.array([0.0, 0.0, 0.02, 0.5, 2.0])
    t = np.arange(3000) * h
    f0 = np.array([1.0, -2.0, 3.0, 4.0, 5.0])
    r = solve_modal(omega, zeta, np.repeat(f0[:, None], t.size, 1), h, initial="static",
                    backend=backend)
    el = omega > 0
    np.testing.assert_allclose(r.d[el], np.repeat((f0[el] / omega[el] ** 2)[:, None], t.size, 1),
                               rtol=1e-12, atol=0)
    assert np.abs(r.v[el]).max() < 1e-12 * np.abs(r.d[el] * omega[el, None]).max()
    np.testing.assert_allclose(r.d[~el], f0[~el, None] * t**2 / 2, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(r.v[~el], f0[~el, None] * t, rtol=1e-12, atol=1e-300)


# ---------------------------------------------------------------- independent solvers


@pytest.mark.parametrize("backend", BACKENDS)
def test_matches_the_dense_state_space_recurrence(backend: str) -> None:
    """Unit modal masses as a diagonal coupled system, marched by the dense reference."""
    omega, zeta, rng = modes(12)
    h = 1e-3
    f = rng.standard_normal((12, 2001))
    ref = march_state(state_recurrence(np.eye(12), np.diag(2 * zeta * omega),
                                       np.diag(omega**2), h), f)
    assert worst(solve_modal(omega, zeta, f, h, backend=backend), ref) < 1e-11


@pytest.mark.parametrize("initial", ["rest", "static", "given"])
def test_matches_pyyeti(initial: str) -> None:
    """pyyeti's SolveUnc (order 1) from rest, static_ic and given d0, v0."""
    omega, zeta, rng = modes(41, seed=1)
    h = 1e-3
    f = rng.standard_normal((41, 4001)) + 2.0
    ours_kw: dict = {}
    peer_kw: dict = {}
    if initial == "static":
        ours_kw, peer_kw = {"initial": "static"}, {"static_ic": True}
    elif initial == "given":
        ours_kw = peer_kw = {"d0": rng.standard_normal(41), "v0": rng.standard_normal(41)}
    ours = solve_modal(omega, zeta, f, h, **ours_kw)
    ref = ode.SolveUnc(np.ones(41), 2 * zeta * omega, omega**2, h, order=1).tsolve(f, **peer_kw)
    # pyyeti's closed-form force weights lose ~eps/(omega h)^3 at the slowest modes (5e-10)
    assert worst(ours, ref) < 1e-9


@needs_numba
def test_numba_and_numpy_agree_on_a_batch_with_initial_conditions() -> None:
    """A batch of cases with per-case d0, v0; each case alone gives the same, bit for bit."""
    omega, zeta, rng = modes(23, seed=2)
    h = 2e-3
    F = rng.standard_normal((3, 23, 1500))
    d0, v0 = rng.standard_normal((3, 23)), rng.standard_normal((3, 23))
    compiled = solve_modal(omega, zeta, F, h, d0=d0, v0=v0, backend="numba")
    plain = solve_modal(omega, zeta, F, h, d0=d0, v0=v0, backend="numpy")
    assert compiled.d.shape == (3, 23, 1500)
    assert worst(compiled, plain) < 1e-13
    for c in range(3):
        one = solve_modal(omega, zeta, F[c], h, d0=d0[c], v0=v0[c], backend="numba")
        for k in "dva":
            np.testing.assert_array_equal(getattr(one, k), getattr(compiled, k)[c])


def test_a_batch_in_one_call_equals_the_cases_one_by_one() -> None:
    omega, zeta, rng = modes(9, seed=4)
    F = rng.standard_normal((4, 9, 300))
    batch = solve_modal(omega, zeta, F, 1e-2, initial="static", backend="numpy")
    for c in range(4):
        one = solve_modal(omega, zeta, F[c], 1e-2, initial="static", backend="numpy")
        assert worst(batch.case(c), one) == 0.0


def test_output_buffers_are_reused() -> None:
    omega, zeta, rng = modes(9, seed=3)
    f = rng.standard_normal((9, 200))
    rec = modal_recurrence(omega, zeta, 1e-2)
    buf = Response(d=np.empty((9, 200)), v=np.empty((9, 200)), a=np.empty((9, 200)))
    r = march_modal(rec, f, out=buf)
    assert np.shares_memory(r.d, buf.d)
    assert worst(r, march_modal(rec, f)) == 0.0
    with pytest.raises(InputError, match="C-contiguous"):
        march_modal(rec, f, out=Response(d=np.asfortranarray(buf.d), v=buf.v, a=buf.a))


def test_explicit_rigid_modes_start_at_rest() -> None:
    """A mode named rigid is not put in static equilibrium, whatever its frequency."""
    f = np.ones((2, 50))
    r = solve_modal([1e-4, 2.0], [0.0, 0.0], f, 0.01, initial="static", rigid=[True, False])
    assert r.d[0, 0] == 0.0 and r.d[1, 0] == 0.25


# ---------------------------------------------------------------- bad input


def test_single_sample_and_bad_options() -> None:
    rec = modal_recurrence([1.0, 2.0], 0.1, 0.01)
    one = march_modal(rec, [[1.0], [2.0]])
    np.testing.assert_array_equal(one.a, [[1.0], [2.0]])
    bad = {
        "force": lambda: march_modal(rec, np.ones((3, 5))),
        "initial": lambda: march_modal(rec, np.ones((2, 5)), d0=[0.0, 0.0], initial="static"),
        "d0": lambda: march_modal(rec, np.ones((2, 5)), d0=[0.0, 0.0, 1.0]),
        "v0": lambda: march_modal(rec, np.ones((2, 5)), v0=[np.nan, 0.0]),
        "backend": lambda: march_modal(rec, np.ones((2, 5)), backend="fortran"),  # type: ignore
        "rigid": lambda: modal_recurrence([1.0, 2.0], 0.1, 0.01, rigid=[True]),
    }
    for where, call in bad.items():
        with pytest.raises(InputError) as info:
            call()
        assert info.value.where == where
    with pytest.raises(InputError, match="initial"):
        march_modal(rec, np.ones((2, 5)), initial="moving")  # type: ignore[arg-type]
