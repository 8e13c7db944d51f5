"""Would the Ritz residual of the dropped modes tell where the second block of residual vectors
loses? The SC-LV sweep, every truncation.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/ritz_residual.py [--json out.json]``
(about 15 s on 2 cores). It prints, per truncation, the ratio of ``enriched-residual-2``'s
``max_dev`` to ``enriched-residual``'s for the sweep's five outputs of ``recla demo sclv``,
the lowest Ritz values of the original system's dropped modes in ``[X]`` and in ``[X, X_2]``
with their relative residuals, and then how a rule "keep ``X_2`` only where its Ritz modes
below ``k`` times the package's highest frequency have a relative residual below ``tol``"
would have chosen (docs/accuracy.md, "The second block of residual vectors").

Notes
-----
In the dropped modes' own coordinates the residual vectors are ``X = Omega_d^-2 phi_d,c^T``
and ``X_2 = Omega_d^-4 phi_d,c^T``, the stiffness is ``Omega_d^2`` and the mass the identity.
A Ritz pair ``(theta, q)`` of ``[X]`` or ``[X, X_2]`` (``q`` of unit mass) has the residual
``r = (Omega_d^2 - theta) q``; ``|r| / theta`` is its relative residual. Through moments
alone, ``m_k = phi_d,c Omega_d^-2k phi_d,c^T``, the Ritz problem of ``[X]`` is ``(m_1, m_2)``
and its residual needs ``m_3``; ``[X, X_2]``'s needs ``m_5``, which the package does not
carry. This benchmark forms both from the complete package's dropped modes, so it measures
what carrying ``m_5`` would let ``auto`` see, before building it.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import run_cla, truncated
from recla.demos import sclv
from recla.io.atomic import write_json
from recla.reanalysis.solve import reanalyze
from recla.results.compare import max_dev
from recla.studies.study import history, sweep_counts

FIRST, SECOND = "enriched-residual", "enriched-residual-2"
SIGNIFICANT = 1.05
"""A ratio beyond 5 % either way counts as better or worse, as in docs/accuracy.md."""


def ritz(omega: NDArray[np.float64], phi_c: NDArray[np.float64], orders: int,
         rtol: float = 1e-10) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Ritz frequencies (Hz) and relative residuals of the dropped modes in the first
    ``orders`` blocks of residual vectors (module notes), ascending."""
    blocks, block = [], phi_c.T / omega[:, None] ** 2
    for _ in range(orders):
        blocks.append(block)
        block = block / omega[:, None] ** 2
    U, s, _ = np.linalg.svd(np.hstack(blocks), full_matrices=False)
    U = U[:, s > rtol * s[0]]
    theta, Y = np.linalg.eigh(U.T @ (omega[:, None] ** 2 * U))
    Q = U @ Y
    relative = np.linalg.norm((omega[:, None] ** 2 - theta) * Q, axis=0) / theta
    return np.sqrt(theta) / (2 * np.pi), relative


def sweep_rows() -> list[dict[str, Any]]:
    """Per truncation of the demonstration's sweep: both bases' errors and both Ritz sets."""
    scenario = sclv.scenario("full")
    full = run_cla(scenario.main, scenario.original, residual=True)
    rerun = run_cla(scenario.main, scenario.changed)
    reference = {name: history(rerun, out) for name, out in scenario.outputs.items()}
    omega = 2 * np.pi * full.frequency_hz
    rows = []
    for n_elastic in sweep_counts(full, scenario.n_rigid, scenario.sweep_elastic):
        n = scenario.n_rigid + n_elastic
        package = truncated(full, n, residual=True)
        errors = {}
        for method in (FIRST, SECOND):
            result = reanalyze(package, scenario.changed, method=method)
            errors[method] = {name: max_dev(history(result, out), reference[name])
                              for name, out in scenario.outputs.items()}
        sets = {orders: ritz(omega[n:], full.phi_component[:, n:], orders) for orders in (1, 2)}
        rows.append({"elastic": n_elastic, "highest_hz": float(full.frequency_hz[n - 1]),
                     "errors": errors,
                     **{f"ritz_{k}": {"hz": f.tolist(), "relative": r.tolist()}
                        for k, (f, r) in sets.items()}})
    return rows


def choice_counts(rows: list[dict[str, Any]], k: float | None,
                  tol: float) -> tuple[int, int, float]:
    """Points better / worse than ``enriched-residual`` by more than 5 %, and the geometric
    mean of the ratio, for the rule (module docstring; ``k`` None: always the second block)."""
    better = worse = 0
    logs = []
    for row in rows:
        hz, rel = (np.asarray(row["ritz_2"][key]) for key in ("hz", "relative"))
        second = k is None or not np.any(rel[hz < k * row["highest_hz"]] > tol)
        for name, first in row["errors"][FIRST].items():
            ratio = (row["errors"][SECOND][name] if second else first) / first
            better += ratio < 1 / SIGNIFICANT
            worse += ratio > SIGNIFICANT
            logs.append(np.log(ratio))
    return better, worse, float(np.exp(np.mean(logs)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, help="also write every row here")
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rows = sweep_rows()
    outputs = list(rows[0]["errors"][FIRST])
    print("| elastic | highest (Hz) | " + " | ".join(outputs)
          + " | [X]: Hz / relative residual | [X, X_2]: Hz / relative residual |")
    print("|" + " --- |" * (4 + len(outputs)))
    for row in rows:
        ratios = [row["errors"][SECOND][o] / row["errors"][FIRST][o] for o in outputs]
        sets = [", ".join(f"{f:.1f} / {r:.2f}" for f, r in
                          zip(row[key]["hz"][:n], row[key]["relative"][:n], strict=True))
                for key, n in (("ritz_1", 3), ("ritz_2", 4))]
        print(f"| {row['elastic']} | {row['highest_hz']:.1f} | "
              + " | ".join(f"{q:.2f}" for q in ratios) + f" | {sets[0]} | {sets[1]} |")
    print("\n| rule | better | worse | geometric mean of the ratio |\n| --- | --- | --- | --- |")
    b, w, g = choice_counts(rows, None, 0.0)
    print(f"| always the second block | {b} | {w} | {g:.3f} |")
    for k in (1.5, 2.0, 3.0):
        for tol in (0.1, 0.3, 1.0, 3.0):
            b, w, g = choice_counts(rows, k, tol)
            print(f"| Ritz modes below {k} x the highest, residual <= {tol} "
                  f"| {b} | {w} | {g:.3f} |")
    if args.json:
        write_json(args.json, rows)


if __name__ == "__main__":
    main()
