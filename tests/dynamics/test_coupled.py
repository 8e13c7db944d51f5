"""Coupled integration: the dense reference, pyyeti, closed forms, rigid-body drift, backends."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
from pyyeti import ode

from recla.dynamics import complex_modes as complex_modes_module
from recla.dynamics.coupled import coupled_recurrence, march_coupled, solve_coupled
from recla.dynamics.integrate import Response, march_state, state_recurrence
from recla.dynamics.kernels import numba_kernels
from recla.errors import InputError

HAVE_NUMBA = numba_kernels() is not None
BACKENDS = ["numpy", *(["numba"] if HAVE_NUMBA else [])]
needs_numba = pytest.mark.skipif(not HAVE_NUMBA, reason="numba does not import")


def rel_err(x: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(x - ref)) / np.max(np.abs(ref)))


def worst(r, ref, rows=slice(None)) -> float:
    """The worst relative error over d, v and a (optionally on some rows)."""
    return max(rel_err(getattr(r, k)[..., rows, :], getattr(ref, k)[..., rows, :]) for k in "dva")


def dense(M, C, K, f, h) -> Response:
    """The dense state-space recurrence (the reference integrator)."""
    return march_state(state_recurrence(M, C, K, h), f)


def random_system(n: int, seed: int):
    rng = np.random.default_rng(seed)
    X, Y, Z = (rng.standard_normal((n, n)) for _ in range(3))
    M = X @ X.T / n + np.eye(n)
    K = 1e3 * (Y @ Y.T / n + 0.1 * np.eye(n))
    C = 0.2 * (Z @ Z.T / n) + 0.05 * np.eye(n)
    return M, C, K, rng


def free_chain(n: int, seed: int):
    """A free-free spring chain (one rigid mode) with a consistent (full) mass and a
    non-proportional chain of dashpots that does not act on the rigid translation."""
    rng = np.random.default_rng(seed)
    k, c, m = rng.uniform(1e3, 5e3, n - 1), rng.uniform(0.1, 3.0, n - 1), rng.uniform(0.5, 2, n - 1)

    def chain(e: np.ndarray) -> np.ndarray:
        A = np.zeros((n, n))
        for i, x in enumerate(e):
            A[i : i + 2, i : i + 2] += x * np.array([[1.0, -1.0], [-1.0, 1.0]])
        return A

    M = np.zeros((n, n))
    for i, x in enumerate(m):
        M[i : i + 2, i : i + 2] += x / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
    return M, chain(c), chain(k), rng


def modal_system(n: int, n_rigid: int, seed: int):
    """Diagonal M and K (modal form) with rigid modes first, and a full non-proportional
    damping that does not touch them (a projected damping)."""
    rng = np.random.default_rng(seed)
    w2 = np.r_[np.zeros(n_rigid), np.sort(rng.uniform(10, 4e4, n - n_rigid))]
    M = np.diag(rng.uniform(1, 3, n))
    Z = rng.standard_normal((n - n_rigid, n - n_rigid))
    C = np.zeros((n, n))
    C[n_rigid:, n_rigid:] = 0.05 * Z @ Z.T + np.diag(0.04 * np.sqrt(w2[n_rigid:]))
    return M, C, M @ np.diag(w2), rng


# ---------------------------------------------------------------- independent solvers


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("symmetric_c", [True, False])
def test_matches_the_dense_recurrence(backend: str, symmetric_c: bool) -> None:
    """No rigid modes. A symmetric damping takes the J-symmetry for the left eigenvectors,
    a non-symmetric one the LU factorisation."""
    M, C, K, rng = random_system(11, seed=4)
    if not symmetric_c:
        C = C + 0.05 * np.triu(rng.standard_normal((11, 11)), 1)
    h = 1e-3
    f = rng.standard_normal((11, 3001))
    ours = solve_coupled(M, C, K, f, h, backend=backend, block=700)
    assert worst(ours, dense(M, C, K, f, h)) < 1e-11


def test_repeated_frequencies_fall_back_to_lu(monkeypatch: pytest.MonkeyPatch) -> None:
    """Two identical subsystems: every eigenvalue is double, LAPACK's eigenvectors are not
    J-orthogonal within a pair, the probe fails and the LU path gives the exact answer."""
    calls = []
    lu_factor = complex_modes_module.la.lu_factor

    def spy(*args, **kwargs):
        calls.append(1)
        return lu_factor(*args, **kwargs)

    monkeypatch.setattr(complex_modes_module.la, "lu_factor", spy)
    M1, C1, K1, rng = random_system(4, seed=12)
    h = 1e-3
    coupled_recurrence(M1, C1, K1, h)
    assert not calls  # distinct eigenvalues: the J-symmetry
    M, C, K = (la.block_diag(X, X) for X in (M1, C1, K1))
    f = rng.standard_normal((8, 2001))
    plan = coupled_recurrence(M, C, K, h)
    assert calls
    assert worst(march_coupled(plan, f), dense(M, C, K, f, h)) < 1e-11


@pytest.mark.parametrize("diagonal", [False, True])
@pytest.mark.parametrize("initial", ["rest", "static", "given"])
def test_matches_pyyeti(diagonal: bool, initial: str) -> None:
    """Full or diagonal (modal) M and K, rigid modes, non-proportional damping, any start,
    against SolveUnc(pre_eig=True) (whose d0, v0 are modal: after its eigensolution)."""
    if diagonal:
        M, C, K, rng = modal_system(14, 2, seed=5)
        n = 14
    else:
        n = 12
        M, C, K, rng = free_chain(n, seed=5)
    h = 1e-3
    f = rng.standard_normal((n, 4001)) + 1.0
    solver = ode.SolveUnc(M, C, K, h, order=1, pre_eig=True)
    ours_kw: dict = {}
    peer_kw: dict = {}
    if initial == "static":
        ours_kw, peer_kw = {"initial": "static"}, {"static_ic": True}
    elif initial == "given":
        ours_kw = {"d0": rng.standard_normal(n), "v0": rng.standard_normal(n)}
        peer_kw = {k: solver.phi.T @ M @ x for k, x in ours_kw.items()}
    ours = solve_coupled(M, C, K, f, h, block=900, **ours_kw)
    assert worst(ours, solver.tsolve(f, **peer_kw)) < 1e-10


# ---------------------------------------------------------------- rigid-body drift


def test_rigid_modes_apart_stay_exact_under_drift() -> None:
    """A net force for 20,000 steps on a modal system (diagonal M, K, full damping, like a
    reanalysis' projected damping). As in real projected data, the rigid modes carry roundoff:
    w^2 = 1e-7 and damping couplings of 1e-12 of the largest entry; the rigid DOFs drift 1e4
    times the elastic response. Apart (roundoff dropped, as pyyeti does), the elastic DOFs
    agree with pyyeti to 1e-11 of their peak; the dense recurrence integrates the coupling
    ``C_er q_r'`` (``q_r'`` grows without bound) and is off a thousand times more."""
    n, n_rigid = 12, 2
    M, C, K, rng = modal_system(n, n_rigid, seed=6)
    E = 1e-12 * np.abs(C).max() * rng.standard_normal((n, n))
    C = C + E + E.T
    K = K + np.diag(np.r_[np.full(n_rigid, 1e-7), np.zeros(n - n_rigid)]) @ M
    h = 1e-3
    f = 5.0 + rng.standard_normal((n, 20_000))
    plan = coupled_recurrence(M, C, K, h)
    assert plan.nr == n_rigid
    ours = march_coupled(plan, f)
    ref = ode.SolveUnc(M, C, K, h, order=1, pre_eig=True).tsolve(f)
    el, rb = slice(n_rigid, None), slice(0, n_rigid)
    assert np.abs(ref.d[rb]).max() > 1e4 * np.abs(ref.d[el]).max()
    assert worst(ours, ref, el) < 1e-11
    assert worst(ours, ref, rb) < 1e-12
    old = dense(M, C, K, f, h)
    assert rel_err(old.d[el], ref.d[el]) > 1e3 * rel_err(ours.d[el], ref.d[el])


def test_rigid_mode_apart_with_a_full_mass() -> None:
    """A free-free chain under a net force (a pre-eigensolution). In physical coordinates the
    elastic part is resolved only to eps times the rigid motion: the check is on the whole."""
    M, C, K, rng = free_chain(10, seed=6)
    h = 1e-3
    f = 50.0 + rng.standard_normal((10, 20_000))
    plan = coupled_recurrence(M, C, K, h)
    assert plan.nr == 1
    ref = ode.SolveUnc(M, C, K, h, order=1, pre_eig=True).tsolve(f)
    assert worst(march_coupled(plan, f), ref) < 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("diagonal", [False, True])
def test_static_start_under_a_constant_force(backend: str, diagonal: bool) -> None:
    """initial="static", constant force: ``d = Phi_e W_e^-1 Phi_e^T f + Phi_r Phi_r^T f t^2/2``,
    ``v = Phi_r Phi_r^T f t``, ``a = Phi_r Phi_r^T f``: the elastic part static for ever."""
    if diagonal:
        n = 6
        M, K = np.diag([2.0, 1.0, 3.0, 1.5, 1.0, 2.5]), np.diag([0.0, 40.0, 900.0, 0.0, 5.0, 1e4])
        rng = np.random.default_rng(7)
        Z = rng.standard_normal((4, 4))
        C = np.zeros((n, n))
        el = [1, 2, 4, 5]
        C[np.ix_(el, el)] = Z @ Z.T
    else:
        n = 9
        M, C, K, rng = free_chain(n, seed=7)
    h = 2e-3
    t = np.arange(5000) * h
    f0 = rng.standard_normal(n)
    r = solve_coupled(M, C, K, np.repeat(f0[:, None], t.size, 1), h, initial="static",
                      backend=backend)
    w2, Phi = la.eigh(K, M)
    rb = w2 < 1e-6 * w2.max()
    Pr, Pe = Phi[:, rb], Phi[:, ~rb]
    static = Pe @ ((Pe.T @ f0) / w2[~rb])
    rig = Pr @ (Pr.T @ f0)
    assert rel_err(r.d, static[:, None] + rig[:, None] * t**2 / 2) < 1e-12
    assert rel_err(r.v, rig[:, None] * t) < 1e-12
    assert rel_err(r.a, np.repeat(rig[:, None], t.size, 1)) < 1e-11
    if diagonal:  # physical = modal rows: the elastic DOFs stay static to their own roundoff
        assert np.abs(r.d[el] - static[el, None]).max() < 1e-13 * np.abs(static[el]).max()


@pytest.mark.parametrize("backend", BACKENDS)
def test_free_vibration_from_given_initial_conditions(backend: str) -> None:
    """Given d0, v0 and no force: ``y(t) = expm(A t) y0`` sample by sample."""
    n = 7
    M, C, K, rng = free_chain(n, seed=8)
    h, nt = 5e-3, 300
    d0, v0 = rng.standard_normal(n), rng.standard_normal(n)
    r = solve_coupled(M, C, K, np.zeros((n, nt)), h, d0=d0, v0=v0, backend=backend)
    Minv = la.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    y0 = np.r_[d0, v0]
    for k in (0, 1, 17, 150, nt - 1):
        y = la.expm(A * (k * h)) @ y0
        assert np.abs(r.d[:, k] - y[:n]).max() < 1e-11 * np.abs(d0).max()
        assert np.abs(r.v[:, k] - y[n:]).max() < 1e-11 * np.abs(A @ y0).max()
        assert np.abs(r.a[:, k] - (A @ y)[n:]).max() < 1e-10 * np.abs(A @ A @ y0).max()


def test_a_damped_rigid_mode_stays_with_the_elastic_modes() -> None:
    """A dashpot to ground acts on the rigid translation: not apart, and still exact."""
    M, C, K, rng = free_chain(6, seed=9)
    C = C.copy()
    C[0, 0] += 2.0
    h = 1e-3
    f = rng.standard_normal((6, 2001)) + 0.5
    plan = coupled_recurrence(M, C, K, h)
    assert plan.nr == 0 and plan.rigid_modes.sum() == 1
    assert worst(march_coupled(plan, f), dense(M, C, K, f, h)) < 1e-10


# ---------------------------------------------------------------- backends, batches, errors


@needs_numba
def test_numba_numpy_and_batches_agree() -> None:
    M, C, K, rng = free_chain(8, seed=10)
    h = 1e-3
    F = rng.standard_normal((2, 8, 2500)) + 1.0
    d0 = rng.standard_normal((2, 8))
    plan = coupled_recurrence(M, C, K, h)
    compiled = march_coupled(plan, F, d0=d0, block=600, backend="numba")
    plain = march_coupled(plan, F, d0=d0, block=600, backend="numpy")
    assert worst(compiled, plain) < 1e-12
    one = march_coupled(plan, F[1], d0=d0[1], block=2048, backend="numba")
    assert worst(one, compiled.case(1)) < 1e-12


def test_diagonal_mass_full_stiffness_and_reused_outputs() -> None:
    """A diagonal M with a full K takes the modal acceleration with a diagonal M^-1."""
    M, C, K, rng = random_system(6, seed=13)
    M = np.diag(np.diag(M))
    f = rng.standard_normal((6, 400))
    h = 2e-3
    buf = Response(d=np.empty((6, 400)), v=np.empty((6, 400)), a=np.empty((6, 400)))
    r = solve_coupled(M, C, K, f, h, out=buf)
    assert np.shares_memory(r.a, buf.a)
    assert worst(r, dense(M, C, K, f, h)) < 1e-11


def test_bad_input_is_refused() -> None:
    M, C, K, _ = random_system(4, seed=11)
    for where, args in {
        "K": (M, C, K + np.triu(np.ones((4, 4)), 1)),
        "C": (M, C[:3, :3], K),
        "M": (-np.eye(4), C, K),
    }.items():
        with pytest.raises(InputError) as info:
            coupled_recurrence(*args, 0.01)
        assert info.value.where == where
    plan = coupled_recurrence(M, C, K, 0.01)
    with np.errstate(all="ignore"), pytest.raises(InputError, match="NaN or infinite"):
        march_coupled(plan, np.full((4, 10), np.inf))
    with pytest.raises(InputError, match="initial"):
        march_coupled(plan, np.ones((4, 10)), d0=np.zeros(4), initial="static")
