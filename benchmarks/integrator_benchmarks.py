"""recla's exact integrators against pyyeti's ``ode.SolveUnc``, as ratios taken in one run.

Run::

    .venv/bin/python benchmarks/integrator_benchmarks.py            # BLAS and numba: 1 thread
    .venv/bin/python benchmarks/integrator_benchmarks.py --quick    # small sizes, a smoke run
    .venv/bin/python benchmarks/integrator_benchmarks.py --coupled-only  # the coupled rows

Each side is timed whole, set-up plus solve (``SolveUnc(...)`` and ``.tsolve`` against one
:func:`recla.dynamics.integrate.solve_modal` or ``solve_coupled`` call), best of ``--repeats``
after one warm-up call each, the two sides alternating so that both see the same machine load.
CPU time (``time.process_time``) is reported beside wall time: on a shared machine it is the
steadier of the two. Every row checks agreement, ``max |ours - pyyeti| / max |pyyeti|`` over
d, v and a (the worst), so that a fast wrong answer cannot pass as a speed-up. Memory is the
peak of traced allocations (``tracemalloc``) during one call.

Thread counts must be fixed before numpy loads, so the script sets ``OPENBLAS_NUM_THREADS``
(and the MKL, OMP and numba equivalents) and re-executes itself when they differ.
"""

from __future__ import annotations

import argparse
import os
import sys

_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                     "NUMBA_NUM_THREADS")


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--threads", type=int, default=1, help="BLAS and numba threads")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="small sizes (smoke run)")
    parser.add_argument("--coupled-only", action="store_true",
                        help="only the coupled 500-mode rows")
    args = parser.parse_args()
    want = str(args.threads)
    if any(os.environ.get(v) != want for v in _THREAD_VARIABLES):
        env = dict(os.environ, **{v: want for v in _THREAD_VARIABLES})
        os.execve(sys.executable, [sys.executable, *sys.argv], env)
    return args


if __name__ == "__main__":
    ARGS = _arguments()

import time  # noqa: E402
import tracemalloc  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg as la  # noqa: E402

from recla.dynamics.integrate import (  # noqa: E402
    Response,
    coupled_recurrence,
    march_coupled,
    march_modal,
    modal_recurrence,
    solve_coupled,
    solve_modal,
    warmup,
)

MB = 1024.0**2


def timed(calls: list[Callable[[], Any]], repeats: int
          ) -> tuple[list[float], list[Any], list[float]]:
    """Best wall time of each call over ``repeats`` rounds (alternating, after one warm-up
    each), the last outputs, and the best CPU time."""
    outs = [call() for call in calls]
    wall = [np.inf] * len(calls)
    cpu = [np.inf] * len(calls)
    for _ in range(repeats):
        for i, call in enumerate(calls):
            start, start_cpu = time.perf_counter(), time.process_time()
            outs[i] = call()
            wall[i] = min(wall[i], time.perf_counter() - start)
            cpu[i] = min(cpu[i], time.process_time() - start_cpu)
    return wall, outs, cpu


def peak_mb(call: Callable[[], Any]) -> float:
    """Peak traced memory (MB) of one call."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    out = call()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    del out
    return peak / MB


def agreement(ours: Any, ref: Any, rows: Any = slice(None)) -> float:
    """``max |ours - ref| / max |ref|`` over d, v and a (the worst), on ``rows``."""
    return max(
        float(np.abs(getattr(ours, q)[..., rows, :] - getattr(ref, q)[..., rows, :]).max()
              / np.abs(getattr(ref, q)[..., rows, :]).max())
        for q in ("d", "v", "a")
    )


def uncoupled_problem(n: int, n_t: int) -> tuple[Any, ...]:
    """``n`` modes from 0.5 to 150 Hz (six rigid-body), 2 % damping, a random force, 1 ms."""
    rng = np.random.default_rng(0)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 150.0, n))
    omega[:6] = 0.0
    return omega, np.full(n, 0.02), rng.standard_normal((n, n_t)), 1e-3


def coupled_problem(n: int, n_t: int) -> tuple[Any, ...]:
    """The same modes with a full, positive definite, non-proportional damping."""
    rng = np.random.default_rng(0)
    omega = np.sort(2 * np.pi * rng.uniform(0.5, 150.0, n))
    X = rng.standard_normal((n, n))
    S = np.sqrt(2 * 0.02 * omega)
    C = S[:, None] * (np.eye(n) + 0.5 * (X @ X.T) / n) * S[None, :]
    return np.eye(n), C, np.diag(omega**2), rng.standard_normal((n, n_t)), 1e-3


def row(case: str, wall: tuple[float, float], cpu: tuple[float, float], agree: float,
        memory: tuple[float, float]) -> dict[str, Any]:
    """One table row; each pair is (recla, pyyeti)."""
    return {"case": case, "recla_s": wall[0], "pyyeti_s": wall[1], "cpu": cpu,
            "agreement": agree, "memory": memory}


def uncoupled(n: int, n_t: int, repeats: int) -> list[dict[str, Any]]:
    """solve_modal (numba and numpy), and into reused buffers, against SolveUnc(order=1)."""
    from pyyeti import ode

    omega, zeta, f, h = uncoupled_problem(n, n_t)

    def peer() -> Any:
        return ode.SolveUnc(np.ones(n), 2 * zeta * omega, omega**2, h, order=1).tsolve(f)

    rec = modal_recurrence(omega, zeta, h)
    buffers = Response(d=np.empty_like(f), v=np.empty_like(f), a=np.empty_like(f))
    calls = [peer, lambda: solve_modal(omega, zeta, f, h),
             lambda: march_modal(rec, f, out=buffers)]
    wall, outs, cpu = timed(calls, repeats)
    (numpy_wall,), (numpy_out,), (numpy_cpu,) = timed(
        [lambda: solve_modal(omega, zeta, f, h, backend="numpy")], 1)
    ref, memory = outs[0], (peak_mb(calls[1]), peak_mb(peer))
    spare = Response(d=np.empty_like(f), v=np.empty_like(f), a=np.empty_like(f))

    def traffic_fresh() -> Any:  # the memory traffic alone: read f, write three new arrays
        out = [np.empty_like(f) for _ in range(3)]
        for x in out:
            np.copyto(x, f)
        return out

    def traffic_reused() -> Any:  # the same into reused buffers (no page faults)
        for x in (spare.d, spare.v, spare.a):
            np.copyto(x, f)
        return spare

    floor, _, _ = timed([traffic_fresh, traffic_reused], repeats)
    print(f"  memory-traffic floor: {floor[0]:.4g} s into new arrays (recla "
          f"{wall[1] / floor[0]:.2f}x of it), {floor[1]:.4g} s into reused ones (recla "
          f"{wall[2] / floor[1]:.2f}x of it)")
    static = solve_modal(omega, zeta, f, h, initial="static", rigid=omega == 0)
    static_peer = ode.SolveUnc(np.ones(n), 2 * zeta * omega, omega**2, h,
                               order=1).tsolve(f, static_ic=True)
    print(f"  static initial conditions agree to {agreement(static, static_peer):.1e}")
    return [
        row(f"uncoupled {n} x {n_t}", (wall[1], wall[0]), (cpu[1], cpu[0]),
            agreement(outs[1], ref), memory),
        row(f"uncoupled {n} x {n_t}, into reused buffers", (wall[2], wall[0]),
            (cpu[2], cpu[0]), agreement(outs[2], ref), (0.0, memory[1])),
        row(f"uncoupled {n} x {n_t}, numpy kernel (no numba)", (numpy_wall, wall[0]),
            (numpy_cpu, cpu[0]), agreement(numpy_out, ref), memory),
    ]


def batch(n: int, n_t: int, n_cases: int, repeats: int) -> dict[str, Any]:
    """``n_cases`` load cases in one call against one SolveUnc reused case by case."""
    from pyyeti import ode

    omega, zeta, _, h = uncoupled_problem(n, n_t)
    F = np.random.default_rng(7).standard_normal((n_cases, n, n_t))

    def peer() -> Any:
        solver = ode.SolveUnc(np.ones(n), 2 * zeta * omega, omega**2, h, order=1)
        return [solver.tsolve(F[c]) for c in range(n_cases)]

    wall, outs, cpu = timed([lambda: solve_modal(omega, zeta, F, h), peer], repeats)
    agree = max(agreement(Response(d=outs[0].d[c], v=outs[0].v[c], a=outs[0].a[c]), outs[1][c])
                for c in range(n_cases))
    return row(f"uncoupled, {n_cases} cases x {n} x {n_t} in one call", (wall[0], wall[1]),
               (cpu[0], cpu[1]), agree, (peak_mb(lambda: solve_modal(omega, zeta, F, h))
                                         / n_cases, 0.0))


def dgeev_only(call: Callable[[], Any]) -> Callable[[], Any]:
    """``call`` with the complex modes from ``dgeev`` alone (the set-up before the refinement
    from the undamped modes), for a before/after in one run."""
    from recla.dynamics import complex_modes as module

    def wrapped() -> Any:
        saved = module.PERTURBED_MIN_MODES
        module.PERTURBED_MIN_MODES = 1 << 62
        try:
            return call()
        finally:
            module.PERTURBED_MIN_MODES = saved

    return wrapped


def coupled(n: int, n_t: int, repeats: int) -> list[dict[str, Any]]:
    """solve_coupled against SolveUnc(pre_eig=True), whole and per case (set-up reused), and
    the same with the complex modes from dgeev alone (before/after)."""
    from pyyeti import ode

    M, C, K, f, h = coupled_problem(n, n_t)

    def peer() -> Any:
        return ode.SolveUnc(M, C, K, h, order=1, pre_eig=True).tsolve(f)

    old = dgeev_only(lambda: solve_coupled(M, C, K, f, h))
    wall3, outs3, cpu3 = timed([lambda: solve_coupled(M, C, K, f, h), peer, old], repeats)
    wall, outs, cpu = wall3[:2], outs3[:2], cpu3[:2]
    setup, _, setup_cpu = timed([lambda: coupled_recurrence(M, C, K, h),
                                 dgeev_only(lambda: coupled_recurrence(M, C, K, h))], repeats)
    print(f"  coupled set-up (coupled_recurrence): {setup[0]:.3g} s ({setup_cpu[0]:.3g} s CPU) "
          f"against {setup[1]:.3g} s ({setup_cpu[1]:.3g} s CPU) with dgeev alone; whole "
          f"with dgeev alone {wall3[2]:.4g} s ({cpu3[2]:.4g} s CPU), "
          f"{wall3[1] / wall3[2]:.2f}x pyyeti, agreement {agreement(outs3[2], outs3[1]):.1e}")
    memory = (peak_mb(lambda: solve_coupled(M, C, K, f, h)), peak_mb(peer))
    solver = ode.SolveUnc(M, C, K, h, order=1, pre_eig=True)
    plan = coupled_recurrence(M, C, K, h)
    per_wall, per_outs, per_cpu = timed([lambda: march_coupled(plan, f),
                                         lambda: solver.tsolve(f)], repeats)
    return [
        row(f"coupled {n} x {n_t}, full damping", (wall[0], wall[1]), (cpu[0], cpu[1]),
            agreement(outs[0], outs[1]), memory),
        row(f"coupled {n} x {n_t}, per load case (set-up reused)", (per_wall[0], per_wall[1]),
            (per_cpu[0], per_cpu[1]), agreement(per_outs[0], per_outs[1]), memory),
    ]


def sclv_system(duration: float, n_modes: int = 178) -> tuple[Any, ...]:
    """The SC-LV demo system in its lowest ``n_modes`` modes: 5 rigid-body, the projected
    (non-proportional) damping, and the SRB ignition's 4.4 MN of net thrust, so the rigid
    partition drifts (about 2e5 times the elastic peak in 20 s)."""
    from recla.cla.coupling import couple
    from recla.demos import sclv_model as model

    cb = model.spacecraft_cb(model.NO_CHANGE, "full", zeta=0.02)
    main = model.main_structure(duration=duration, size="full")
    system = couple(cb, main)
    M = system.M.toarray() if hasattr(system.M, "toarray") else np.asarray(system.M)
    K = system.K.toarray() if hasattr(system.K, "toarray") else np.asarray(system.K)
    w2, Phi = la.eigh(K, M, subset_by_index=[0, n_modes - 1])
    C = np.zeros_like(M)
    C[: cb.n_c, : cb.n_c] = cb.C
    K_main = main.K.toarray() if hasattr(main.K, "toarray") else np.asarray(main.K)
    index = system.main_to_system
    C[np.ix_(index, index)] += 2 * 0.01 / (2 * np.pi * 20.0) * K_main
    case = main.loads["ignition"]
    f = np.zeros((M.shape[0], case.time.size))
    f[index[case.dofs]] = case.force
    C_q = Phi.T @ C @ Phi
    rigid = np.sqrt(np.abs(w2)) / (2 * np.pi) < 1e-3  # roundoff: exactly 0 for both sides
    return np.where(rigid, 0.0, w2), (C_q + C_q.T) / 2, Phi.T @ f, case.dt


def sclv(duration: float, repeats: int) -> dict[str, Any]:
    """The drifting free-free SC-LV system with projected damping (elastic rows compared;
    the rigid rows printed apart)."""
    from pyyeti import ode

    w2, C, f, h = sclv_system(duration)
    n = w2.size
    M, K = np.eye(n), np.diag(w2)
    rigid = w2 == 0

    def peer() -> Any:
        return ode.SolveUnc(M, C, K, h, order=1, pre_eig=True).tsolve(f)

    wall, outs, cpu = timed([lambda: solve_coupled(M, C, K, f, h), peer], repeats)
    print(f"  SC-LV {duration:g} s: {int(rigid.sum())} rigid-body modes, their rows agree to "
          f"{agreement(outs[0], outs[1], rigid):.1e}")
    return row(f"SC-LV {n} modes ({int(rigid.sum())} rigid) x {f.shape[1]}, projected damping",
               (wall[0], wall[1]), (cpu[0], cpu[1]), agreement(outs[0], outs[1], ~rigid),
               (peak_mb(lambda: solve_coupled(M, C, K, f, h)), peak_mb(peer)))


def table(rows: list[dict[str, Any]]) -> str:
    """The Markdown table of docs/benchmarks.md."""
    lines = ["| case | recla (s) | pyyeti (s) | speed-up | CPU speed-up | agreement "
             "| MB recla / pyyeti |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        memory = " / ".join(f"{m:.0f}" if m else "-" for m in r["memory"])
        lines.append(
            f"| {r['case']} | {r['recla_s']:.4g} | {r['pyyeti_s']:.4g} | "
            f"{r['pyyeti_s'] / r['recla_s']:.2f}x | {r['cpu'][1] / r['cpu'][0]:.2f}x | "
            f"{r['agreement']:.1e} | {memory} |")
    return "\n".join(lines)


def main(quick: bool, repeats: int, coupled_only: bool = False) -> None:
    """Every row (or the coupled ones), printed as a Markdown table."""
    n, n_t = (100, 2000) if quick else (500, 20_000)
    repeats = 1 if quick else repeats
    start = time.perf_counter()
    compiled = warmup()
    print(f"numba kernels: {'yes' if compiled else 'no'} (warm-up "
          f"{time.perf_counter() - start:.2f} s); load average {os.getloadavg()[0]:.2f}")
    if coupled_only:
        rows = coupled(n, n_t, repeats)
    else:
        rows = uncoupled(n, n_t, repeats)
        rows.append(batch(n, n_t // 4, 8, repeats))
        rows += coupled(n, n_t, repeats)
        rows.append(sclv(2.0, repeats))
        if not quick:
            rows.append(sclv(20.0, repeats))
    print(f"load average at the end {os.getloadavg()[0]:.2f}\n")
    print(table(rows))


if __name__ == "__main__":
    main(ARGS.quick, ARGS.repeats, ARGS.coupled_only)
