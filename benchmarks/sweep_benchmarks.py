"""Design sweeps on dask.distributed: two workers against one, and 10,000 SC-LV variants.

Run with ``.venv/bin/python benchmarks/sweep_benchmarks.py [--variants 10000]``. It builds
the SC-LV demo's package (5 rigid + 8 elastic system modes, the paper's truncation) once and
sweeps Monte Carlo variants of its spacecraft (every mode's stiffness uniform in [0.8, 1.2],
modes 1-3's mass lognormal with sigma 0.05) by the conversion method, with the trust verdict:

1. 200 variants on one worker, then on two (``LocalCluster``, one thread each): the ratio of
   the computing phases (cluster start-up reported apart), beside the control: what two
   pure-Python processes get against one on the machine at that moment (2.0 on two free
   cores);
2. ``--variants`` variants on two workers, end to end (reading, cluster, computing, recording,
   assembly), with the time per variant and dask's overhead: the workers' wall time not spent
   in the variants themselves, per variant.

It prints the machine's load (``os.getloadavg``) before each row: the machine is shared, and
the figures move with it. Both sweeps' files are checked to agree on the variants they share.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from recla.cla.package import run_cla
from recla.demos import sclv, sclv_model
from recla.io.results import write_package
from recla.sweep.run import SweepSummary, run_sweep
from recla.sweep.variant import SweepOptions

SPEC = """
[[monte_carlo]]
name = "mc"
count = {count}
seed = 2024
stiffness = {{ modes = "all", distribution = "uniform", low = 0.8, high = 1.2 }}
mass = {{ modes = [1, 2, 3], distribution = "lognormal", sigma = 0.05 }}
"""


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.1f}, {five:.1f}, {fifteen:.1f} on {os.cpu_count()} cores"


SPIN = "import time\nt = time.perf_counter()\ns = 0\nfor i in range(20_000_000): s += i\n" \
       "print(time.perf_counter() - t)"


def parallelism() -> float:
    """What two processes get against one on this machine now: a pure-Python loop run alone,
    then two at once; 2.0 on two free cores."""
    alone = float(subprocess.run([sys.executable, "-c", SPIN], capture_output=True, text=True,
                                 check=True).stdout)
    pair = [subprocess.Popen([sys.executable, "-c", SPIN], stdout=subprocess.PIPE, text=True)
            for _ in range(2)]
    both = max(float(p.communicate()[0]) for p in pair)
    return 2 * alone / both


def package_file(folder: Path) -> Path:
    s = sclv.scenario()
    n_j = sclv_model.N_RIGID + sclv_model.N_ELASTIC
    path = folder / "cla.h5"
    write_package(path, run_cla(s.main, s.original, n_modes=n_j))
    return path


def sweep(package: Path, folder: Path, count: int, workers: int, tag: str) -> SweepSummary:
    spec = folder / f"mc{count}.toml"
    spec.write_text(SPEC.format(count=count), encoding="utf-8")
    return run_sweep(package, spec, folder / f"{tag}.h5", SweepOptions(method="conversion"),
                     workers=workers)


def report(summary: SweepSummary, total: float) -> str:
    n = summary.n_variants
    per = summary.compute_seconds / n
    overhead = (max(summary.workers, 1) * summary.seconds - summary.compute_seconds) / n
    return (f"{n} variants on {summary.workers} worker(s): {total:.1f} s end to end, "
            f"start-up {summary.startup_seconds:.1f} s, computing {summary.seconds:.1f} s; "
            f"{1e3 * per:.1f} ms per variant in the workers, dask and recording "
            f"{1e3 * overhead:.1f} ms per variant ({1e3 * summary.record_seconds / n:.1f} ms "
            f"of it writing part files); verdicts {summary.verdicts}, "
            f"{len(summary.failed)} failed")


def scaling(package: Path, folder: Path, count: int) -> None:
    """One worker against two on ``count`` variants; the two files must agree."""
    times = {}
    for workers in (1, 2):
        print(f"# {load()}", flush=True)
        start = time.perf_counter()
        summary = sweep(package, folder, count, workers, f"w{workers}")
        times[workers] = summary.seconds
        print(report(summary, time.perf_counter() - start), flush=True)
    with h5py.File(folder / "w1.h5") as a, h5py.File(folder / "w2.h5") as b:
        for name in a["variants"]:
            for case in a[f"variants/{name}/peaks"]:
                x = a[f"variants/{name}/peaks/{case}/recovery/atm/max"][()]
                y = b[f"variants/{name}/peaks/{case}/recovery/atm/max"][()]
                assert np.array_equal(x, y), name
    print(f"2 workers against 1 on {count} variants: {times[1] / times[2]:.2f}x (computing "
          f"phases; files identical); two processes against one on this machine now: "
          f"{parallelism():.2f}x", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=10_000,
                        help="variants of the large sweep (0: skip it)")
    parser.add_argument("--scaling", type=int, default=200,
                        help="variants of the 1-against-2-workers row (0: skip it)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print(f"# {load()}: building the SC-LV package", flush=True)
        package = package_file(folder)
        if args.scaling:
            scaling(package, folder, args.scaling)
        if args.variants:
            print(f"# {load()}", flush=True)
            start = time.perf_counter()
            summary = sweep(package, folder, args.variants, 2, "big")
            print(report(summary, time.perf_counter() - start), flush=True)
            print(f"# {load()}", flush=True)


if __name__ == "__main__":
    main()
