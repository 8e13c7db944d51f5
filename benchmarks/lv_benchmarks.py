"""The launch vehicle at scale: the CLA at 100k DOFs, and the reanalysis against the re-run.

Run with ``.venv/bin/python benchmarks/lv_benchmarks.py [--dof 100000] [--modes 100]``. It
builds the shell LV of ``recla demo lv`` with the SC-LV spacecraft, then, in this process
(file I/O and interpreter start-up excluded):

1. the original CLA (``run_cla``, ``--modes`` system modes): its wall time and this process's
   peak resident memory after it (model included), and the eigen-path cost estimate;
2. the re-run CLA of the changed spacecraft with as many modes, against the conversion
   reanalysis from the original package (best of 3): the ratio, target >= 1000x. The last
   column is the reanalysis' max_dev against the re-run on the spacecraft's accelerations: the
   truncation error of the method, not an agreement check;
3. with ``--residual``, the vendor's two blocks of residual vectors from one factorisation of
   the supported stiffness (``residual_flexibility``) against one factorisation per block,
   as before 2026-12-25 (best of 3; the agreement is the second block's largest difference
   over its largest entry).

It prints the machine's load before each row: the machine is shared, and timings move with it.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

from recla.cla.coupling import couple
from recla.cla.package import run_cla
from recla.cla.residual import residual_flexibility, residual_vectors, second_residual_vectors
from recla.demos import lv_model, sclv
from recla.dynamics.eigencost import estimate
from recla.dynamics.modal import normal_modes
from recla.reanalysis.solve import reanalyze
from recla.results.compare import max_dev


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.1f}, {five:.1f}, {fifteen:.1f} on {os.cpu_count()} cores"


def peak_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dof", type=int, default=100_000)
    parser.add_argument("--modes", type=int, default=100)
    parser.add_argument("--residual", action="store_true",
                        help="also time the vendor's residual vectors, one factorisation "
                             "against one per block")
    args = parser.parse_args()
    print(f"# {load()}: building the LV and the spacecraft", flush=True)
    start = time.perf_counter()
    model = lv_model.launch_vehicle(args.dof)
    parts = sclv.components("full")
    main_ = model.main
    system = couple(parts.original, main_)
    cost = estimate(system.M, system.K, args.modes)
    print(f"built in {time.perf_counter() - start:.1f} s: LV {main_.n_dofs} DOFs, system "
          f"{system.K.shape[0]}; eigen path {cost.path} (estimated dense "
          f"{cost.dense_seconds:.3g} s, sparse {cost.sparse_seconds:.3g} s, LU fill "
          f"{cost.fill:.3g}); peak {peak_gb():.2f} GB", flush=True)
    print(f"# {load()}", flush=True)
    start = time.perf_counter()
    package = run_cla(main_, parts.original, n_modes=args.modes)
    t_cla = time.perf_counter() - start
    print(f"CLA, {args.modes} modes up to {package.frequency_hz[-1]:.3g} Hz: {t_cla:.1f} s, "
          f"peak memory {peak_gb():.2f} GB", flush=True)
    print(f"# {load()}", flush=True)
    start = time.perf_counter()
    rerun = run_cla(main_, parts.paired, n_modes=args.modes)
    t_rerun = time.perf_counter() - start
    times = []
    for _ in range(3):
        start = time.perf_counter()
        result = reanalyze(package, parts.paired, method="conversion")
        times.append(time.perf_counter() - start)
    t_re = min(times)
    errors = [max_dev(result.responses[c].recovered["atm"], rerun.responses[c].recovered["atm"])
              for c in result.responses]
    print(f"| reanalysis vs re-run CLA, shell LV of {main_.n_dofs} DOFs, {args.modes} modes "
          f"| {t_re:.3g} | re-run CLA (run_cla, {args.modes} modes) | {t_rerun:.3g} "
          f"| {t_rerun / t_re:.0f}x | {np.max(errors):.1e} |", flush=True)
    print(f"# {load()}", flush=True)
    if args.residual:
        residual_row(system, normal_modes(system.M, system.K, n_modes=args.modes),
                     main_.n_dofs, args.modes)
        print(f"# {load()}", flush=True)


def residual_row(system, modes, n_lv: int, n_modes: int) -> None:  # type: ignore[no-untyped-def]
    """The vendor's two blocks, one factorisation against one per block (best of 3)."""
    rows_c, rows_o = np.arange(system.n_c), np.arange(0)

    def best(run):  # type: ignore[no-untyped-def]
        times, out = [], None
        for _ in range(3):
            start = time.perf_counter()
            out = run()
            times.append(time.perf_counter() - start)
        return min(times), out

    def per_block():  # type: ignore[no-untyped-def]
        X, _ = residual_vectors(system.M, system.K, modes, rows_c)
        return second_residual_vectors(system.M, system.K, modes, X)

    t_shared, shared = best(lambda: residual_flexibility(system.M, system.K, modes, rows_c,
                                                         rows_o))
    t_each, X_2 = best(per_block)
    m_3 = shared.second.coupling
    X, _ = residual_vectors(system.M, system.K, modes, rows_c)
    again = X.T @ (system.M @ X_2)
    err = np.abs((again + again.T) / 2 - m_3).max() / np.abs(m_3).max()
    print(f"| residual vectors, both blocks, shell LV of {n_lv} DOFs, {n_modes} modes "
          f"| {t_shared:.3g} | one factorisation per block | {t_each:.3g} "
          f"| {t_each / t_shared:.2f}x | {err:.1e} |", flush=True)


if __name__ == "__main__":
    main()
