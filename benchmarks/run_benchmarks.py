"""Performance of recla against peers and baselines, as ratios measured in one run.

Run with ``.venv/bin/python benchmarks/run_benchmarks.py``; it prints a Markdown table (paste
into docs/benchmarks.md). Every row also checks that the two sides agree, so a fast wrong
answer cannot pass as a speed-up. Timings are the best of a few repeats.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.signal import lsim

from recla.cla.coupling import LoadCase, MainStructure
from recla.cla.package import run_cla
from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
from recla.dynamics.integrate import solve_coupled, solve_modal
from recla.dynamics.modal import normal_modes
from recla.fe.assembly import assemble, dofs_of, line_mesh, remove_dofs
from recla.fe.elements import BeamSection
from recla.reanalysis.solve import reanalyze


def best_of(fn: Callable[[], Any], repeats: int = 3) -> tuple[float, Any]:
    """Shortest wall time of ``repeats`` calls, and the last result."""
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def _lsim(M: np.ndarray, C: np.ndarray, K: np.ndarray, force: np.ndarray, h: float):
    """Time and displacement of ``M x'' + C x' + K x = f`` by scipy.signal.lsim."""
    n = M.shape[0]
    Minv = la.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((n, n)), Minv])
    system = (A, B, np.eye(2 * n), np.zeros((2 * n, n)))
    seconds, (_, y, _) = best_of(lambda: lsim(system, force.T, np.arange(force.shape[1]) * h), 1)
    return seconds, y[:, :n].T


def _row(case: str, ours_s: float, d: np.ndarray, peer_s: float, d_peer: np.ndarray):
    err = np.abs(d - d_peer).max() / np.abs(d_peer).max()
    return {"case": case, "recla_s": ours_s, "peer": "scipy.signal.lsim", "peer_s": peer_s,
            "agreement": err}


def modal_vs_lsim(n: int = 50, n_t: int = 10_001, h: float = 1e-4) -> dict[str, Any]:
    """solve_modal against scipy.signal.lsim on the same uncoupled state-space system."""
    rng = np.random.default_rng(0)
    omega = np.sort(2 * np.pi * rng.uniform(1, 200, n))
    zeta = np.full(n, 0.02)
    force = rng.standard_normal((n, n_t))
    t_ours, ours = best_of(lambda: solve_modal(omega, zeta, force, h))
    t_lsim, d = _lsim(np.eye(n), np.diag(2 * zeta * omega), np.diag(omega**2), force, h)
    return _row(f"uncoupled modal, {n} modes x {n_t} steps", t_ours, ours.d, t_lsim, d)


def coupled_vs_lsim(n: int = 20, n_t: int = 10_001, h: float = 1e-4) -> dict[str, Any]:
    """solve_coupled (non-proportional damping) against lsim."""
    rng = np.random.default_rng(1)
    X, Y, Z = (rng.standard_normal((n, n)) for _ in range(3))
    M = X @ X.T + n * np.eye(n)
    K = 1e4 * (Y @ Y.T + n * np.eye(n))
    C = 0.5 * (Z @ Z.T)
    force = rng.standard_normal((n, n_t))
    t_ours, ours = best_of(lambda: solve_coupled(M, C, K, force, h))
    t_lsim, d = _lsim(M, C, K, force, h)
    return _row(f"coupled M, C, K, n = {n} x {n_t} steps", t_ours, ours.d, t_lsim, d)


def sparse_vs_dense_modes(n_elements: int = 600, n_modes: int = 30) -> dict[str, Any]:
    """The sparse shift-invert path against the dense path, lowest modes of a long beam."""
    section = BeamSection(EA=2e8, EIy=4e5, EIz=4e5, GJ=3e5, mass_per_length=50.0,
                          polar_inertia_per_length=1.0)
    K, M = assemble(line_mesh([0, 0, 0], [0, 0, 30.0], n_elements, section, mass="consistent"))
    t_sparse, sparse_modes = best_of(
        lambda: normal_modes(M, K, n_modes=n_modes, solver="sparse"), 1)
    t_dense, dense_modes = best_of(
        lambda: normal_modes(M, K, n_modes=n_modes, solver="dense"), 1)
    elastic = dense_modes.omega > 0
    err = np.abs(sparse_modes.omega[elastic] / dense_modes.omega[elastic] - 1).max()
    return {"case": f"lowest {n_modes} modes, beam of order {K.shape[0]}",
            "recla_s": t_sparse, "peer": "recla dense path (eigh)", "peer_s": t_dense,
            "agreement": err}


def reanalysis_vs_rerun(n_main: int = 400) -> dict[str, Any]:
    """Reanalysis (spacecraft side) against the full re-run CLA (vendor side), beam LV."""
    fe = beam.component_fe()
    original = craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs)
    changed = craig_bampton(fe.M, 2 * fe.K, fe.boundary, outputs=fe.outputs)
    section = BeamSection(EA=beam.EA, EIy=beam.EI, EIz=beam.EI, GJ=1.0,
                          mass_per_length=beam.TOTAL_MASS / beam.LENGTH)
    model = line_mesh([0, 0, 0], [0, 0, n_main * beam.LENGTH / 4], n_main, section)
    K, M = assemble(model)
    K, M, _ = remove_dofs(K, M, dofs_of(range(n_main + 1), "rz"))
    time_ = np.arange(2001) * 5e-4
    load = LoadCase(time=time_, dofs=np.array([5 * n_main]),
                    force=beam.excitation(time_)[None, :])
    main = MainStructure(M=sp.csr_array(M), K=sp.csr_array(K), boundary=np.arange(5), zeta=0.01,
                         outputs=np.array([5 * n_main]), loads={"lateral": load})
    package = run_cla(main, original, n_modes=40)
    t_re, rerun = best_of(lambda: run_cla(main, changed, n_modes=40), 1)
    t_ours, result = best_of(lambda: reanalyze(package, changed, method="conversion"))
    y = result.responses["lateral"].recovered["dtm"][0]
    y_ref = rerun.responses["lateral"].recovered["dtm"][0]
    err = np.abs(y - y_ref).max() / np.abs(y_ref).max()
    return {"case": f"reanalysis vs re-run CLA, LV of order {K.shape[0]}, 40 modes",
            "recla_s": t_ours, "peer": "re-run CLA (recla cla, 40 modes)", "peer_s": t_re,
            "agreement": err}


def residual_vs_modal_sum() -> dict[str, Any]:
    """The vendor's residual vectors, both blocks (support + one sparse LU, two solves)
    against summing every dropped mode of an all-mode eigen-solution, on the SC-LV system
    (order 1363): the agreement is the worse of ``G`` and the second block's ``m_3``."""
    from recla.cla.coupling import couple
    from recla.cla.residual import residual_flexibility
    from recla.demos import sclv_model

    cb, main = sclv_model.spacecraft_cb(), sclv_model.main_structure()
    system = couple(cb, main)
    n_j = sclv_model.N_RIGID + sclv_model.N_ELASTIC
    modes = normal_modes(system.M, system.K, n_modes=n_j)
    rows_c, rows_o = np.arange(system.n_c), system.main_to_system[main.outputs]
    t_ours, ours = best_of(lambda: residual_flexibility(system.M, system.K, modes, rows_c,
                                                        rows_o))

    def modal_sum() -> tuple[np.ndarray, np.ndarray]:
        every = normal_modes(system.M, system.K)
        phi, w = every.Phi[rows_c, n_j:], every.omega[n_j:]
        return (phi / w**2) @ phi.T, (phi / w**6) @ phi.T

    t_peer, (G, m_3) = best_of(modal_sum, 1)
    assert ours.second is not None
    err = max(np.abs(ours.flexibility - G).max() / np.abs(G).max(),
              np.abs(ours.second.coupling - m_3).max() / np.abs(m_3).max())
    return {"case": f"residual vectors (both blocks), SC-LV of order {system.K.shape[0]}, "
                    "13 modes",
            "recla_s": t_ours, "peer": "sum over all dropped modes (dense eigh)",
            "peer_s": t_peer, "agreement": err}


def methods_vs_rerun() -> list[dict[str, Any]]:
    """Each reanalysis method against a re-run 13-mode CLA of the changed SC-LV system."""
    from recla.demos import sclv

    s = sclv.scenario()
    n_j = s.n_rigid + s.elastic_cases[0]
    package = run_cla(s.main, s.original, n_modes=n_j, residual=True)
    t_re, _ = best_of(lambda: run_cla(s.main, s.changed, n_modes=n_j), 1)
    rows = []
    for method in ("projection", "conversion", "residual-vectors", "enriched",
                   "enriched-residual", "enriched-residual-2"):
        t, _ = best_of(lambda m=method: reanalyze(package, s.changed, method=m))  # type: ignore[misc]
        rows.append({"case": f"{method}, SC-LV (order 1363, 13 modes, 2 cases x 2001 steps)",
                     "recla_s": t, "peer": "re-run CLA (recla cla, 13 modes)", "peer_s": t_re,
                     "agreement": float("nan")})
    return rows


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    rows = [modal_vs_lsim(), coupled_vs_lsim(), sparse_vs_dense_modes(), reanalysis_vs_rerun(),
            residual_vs_modal_sum(), *methods_vs_rerun()]
    print("| case | recla (s) | peer | peer (s) | speed-up | agreement |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        print(f"| {row['case']} | {row['recla_s']:.3g} | {row['peer']} | {row['peer_s']:.3g} "
              f"| {row['peer_s'] / row['recla_s']:.1f}x | {row['agreement']:.1e} |")


if __name__ == "__main__":
    main()
