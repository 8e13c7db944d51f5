"""Design sweeps on dask.distributed: two workers against one, and 10,000 SC-LV variants.

Run with ``.venv/bin/python benchmarks/sweep_benchmarks.py [--variants 10000]``. It builds
the SC-LV demo's package (5 rigid + 8 elastic system modes, the paper's truncation) once and
sweeps Monte Carlo variants of its spacecraft (every mode's stiffness uniform in [0.8, 1.2],
modes 1-3's mass lognormal with sigma 0.05) by the conversion method, with the trust verdict:

1. 200 variants on one worker, then on two (``LocalCluster``, one thread each), in three
   alternating pairs (``--pairs``): the ratio of the computing phases (cluster start-up
   and warm-up reported apart; the whole runs' ratio beside it), each pair's and their
   median, with the ratio that the command's own CPU would leave (:func:`scaling`), beside
   two controls: what two
   pure-Python processes get against one on the machine at that moment (2.0 on two free
   cores), and what two processes each running the same variants in a plain loop (no dask, no
   recording) get against one;
2. ``--variants`` variants on two workers, end to end (reading, cluster, computing, recording,
   assembly), with the time per variant and dask's overhead: the workers' wall time not spent
   in the variants themselves, per variant;
3. with ``--costs N``, where the two cores go (:func:`costs`): the recording's pieces timed
   alone, the command's CPU by thread during a two-worker sweep of N variants (Linux's
   ``/proc``), and how evenly the workers end, from dask's task stream, with the guided
   batches and with uniform ones.

Each sweep row also gives the command's own CPU per variant (``getrusage`` of this process:
reading, preparing, recording, and dask's scheduler, client and nannies), in all and between
the first and the last variant recorded: the latter is ``P``, the serial part that two
workers share their cores with. It prints the machine's load (``os.getloadavg``)
before each row: the machine is shared, and the figures move with it. Both sweeps' files
are checked to agree on the variants they share.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from recla.cla.package import run_cla
from recla.demos import sclv, sclv_model
from recla.io.results import read_package, write_package
from recla.sweep.cluster import dask_client
from recla.sweep.parts import PART_GROUP, open_parts, parts_folder, write_part
from recla.sweep.run import Finished, SweepSummary, compute, run_sweep
from recla.sweep.spec import read_variants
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


VARIANT_LOOP = """
import sys, time
import numpy as np
from recla.io.results import read_package
from recla.sweep.spec import Variant
from recla.sweep.variant import SweepOptions, prepare, run_variant
package = read_package(sys.argv[1])
n, count = package.component.n_modes, int(sys.argv[2])
rng = np.random.default_rng(2024)
variants = [Variant(name=f"v{i}", stiffness=rng.uniform(0.8, 1.2, n), mass=np.ones(n))
            for i in range(count)]
options = SweepOptions(method="conversion")
prepared = prepare(package, options)
run_variant(package, variants[0], options, prepared=prepared)
print("ready", flush=True)
sys.stdin.readline()
start = time.perf_counter()
for variant in variants:
    run_variant(package, variant, options, prepared=prepared)
print((time.perf_counter() - start) / count, flush=True)
"""


def variant_parallelism(package: Path, count: int = 150) -> tuple[float, float]:
    """What two processes each running ``count`` variants in a plain loop (no dask, no
    recording; the workers' BLAS and allocator settings) get against one, and one's time per
    variant (s). Each process builds its variants first and starts on a common signal."""
    from recla.sweep.cluster import BLAS_ENVIRONMENT, MALLOC_ENVIRONMENT

    env = {**os.environ, **BLAS_ENVIRONMENT, **MALLOC_ENVIRONMENT}

    def run(copies: int) -> list[float]:
        loops = [subprocess.Popen([sys.executable, "-c", VARIANT_LOOP, str(package), str(count)],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                  env=env) for _ in range(copies)]
        for loop in loops:
            assert loop.stdout is not None and loop.stdout.readline() == "ready\n"
        for loop in loops:
            assert loop.stdin is not None
            loop.stdin.write("go\n")
            loop.stdin.flush()
        return [float(loop.communicate()[0]) for loop in loops]

    (alone,) = run(1)
    return 2 * alone / max(run(2)), alone


def package_file(folder: Path) -> Path:
    s = sclv.scenario()
    n_j = sclv_model.N_RIGID + sclv_model.N_ELASTIC
    path = folder / "cla.h5"
    write_package(path, run_cla(s.main, s.original, n_modes=n_j))
    return path


def cpu_seconds() -> float:
    """This process's CPU time so far, every thread (s)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def sweep(package: Path, folder: Path, count: int, workers: int,
          tag: str) -> tuple[SweepSummary, float, float]:
    """The sweep of ``count`` Monte Carlo variants; this process's CPU time during it, and
    its CPU time per variant between the first and the last variant recorded (the recording
    and dask's share, without the reading, start-up and assembly)."""
    spec = folder / f"mc{count}.toml"
    spec.write_text(SPEC.format(count=count), encoding="utf-8")
    marks: list[float] = []

    def progress(total: int, done: int, phase: str) -> Callable[[int], None]:
        if phase != "computing":
            return lambda n: None
        return lambda n: marks.append(cpu_seconds())

    before = cpu_seconds()
    summary = run_sweep(package, spec, folder / f"{tag}.h5", SweepOptions(method="conversion"),
                        workers=workers, progress=progress)
    recording = (marks[-1] - marks[0]) / (len(marks) - 1) if len(marks) > 1 else 0.0
    return summary, cpu_seconds() - before, recording


def report(summary: SweepSummary, total: float, command_cpu: float, recording: float) -> str:
    n = summary.n_variants
    per = summary.compute_seconds / n
    overhead = (max(summary.workers, 1) * summary.seconds - summary.compute_seconds) / n
    return (f"{n} variants on {summary.workers} worker(s): {total:.1f} s end to end, "
            f"start-up {summary.startup_seconds:.1f} s, computing {summary.seconds:.1f} s; "
            f"{1e3 * per:.1f} ms per variant in the workers, dask and recording "
            f"{1e3 * overhead:.1f} ms per variant ({1e3 * summary.record_seconds / n:.1f} ms "
            f"of it writing part files), assembly {summary.assembly_seconds:.1f} s after; "
            f"the command's process {1e3 * command_cpu / n:.1f} ms "
            f"of CPU per variant in all, {1e3 * recording:.1f} ms while recording; verdicts "
            f"{summary.verdicts}, {len(summary.failed)} failed")


def scaling(package: Path, folder: Path, count: int, pairs: int = 3) -> None:
    """One worker against two on ``count`` variants, ``pairs`` times alternately (the machine
    drifts between runs); every file must agree with the first.

    Each pair also gives the ratio that the command's own CPU would leave if it competed with
    the workers all the time: with one worker the command has the other core to itself, with
    two it takes ``P`` of the two cores' time per variant (its CPU per variant while
    recording), which leaves ``2 t_1 / (t_1 + P)``, where ``t_1`` is the one-worker computing
    time per variant. It is an estimate, not a bound: part of ``P`` runs while a worker waits
    on dask. The ratio of the whole runs (start-up, reading and assembly included) is given
    beside it: at 200 variants their fixed costs weigh on it.
    """
    ratios, bounds, whole = [], [], []
    for pair in range(pairs):
        times, cpu, ends = {}, {}, {}
        for workers in (1, 2):
            print(f"# {load()}", flush=True)
            start = time.perf_counter()
            summary, command_cpu, cpu[workers] = sweep(package, folder, count, workers,
                                                       f"w{workers}_{pair}")
            times[workers] = summary.seconds
            ends[workers] = time.perf_counter() - start
            print(report(summary, ends[workers], command_cpu, cpu[workers]), flush=True)
            agree(folder / "w1_0.h5", folder / f"w{workers}_{pair}.h5")
        t_1, command = times[1] / count, cpu[2]
        ratios.append(times[1] / times[2])
        bounds.append(2 * t_1 / (t_1 + command))
        whole.append(ends[1] / ends[2])
        print(f"pair {pair + 1}: 2 workers against 1: {ratios[-1]:.2f}x (whole runs "
              f"{whole[-1]:.2f}x); the command's {1e3 * command:.1f} ms of CPU per variant "
              f"would leave {bounds[-1]:.2f}x", flush=True)
    loops, alone = variant_parallelism(package)
    print(f"2 workers against 1 on {count} variants, {pairs} alternating pairs: "
          f"{', '.join(f'{r:.2f}x' for r in ratios)} (median {np.median(ratios):.2f}x; computing "
          f"phases; whole runs {np.median(whole):.2f}x; files identical; the command's CPU "
          f"would leave {np.median(bounds):.2f}x); two "
          f"processes against one on this machine now: {parallelism():.2f}x pure Python, "
          f"{loops:.2f}x for the variant loop without dask ({1e3 * alone:.1f} ms per variant "
          "alone)", flush=True)


def agree(first: Path, other: Path) -> None:
    """Assert that two sweep files give the same peaks for every variant."""
    with h5py.File(first) as a, h5py.File(other) as b:
        for name in a["variants"]:
            for case in a[f"variants/{name}/peaks"]:
                x = a[f"variants/{name}/peaks/{case}/recovery/atm/max"][()]
                y = b[f"variants/{name}/peaks/{case}/recovery/atm/max"][()]
                assert np.array_equal(x, y), name


def per_variant(seconds: float, count: int) -> str:
    return f"{1e3 * seconds / count:.3f} ms"


def recording_pieces(package: Path, folder: Path, count: int, copies: int) -> None:
    """The command's share of a variant, timed alone (CPU time, ``time.process_time``): the
    part's atomic write, opening it, and its ``H5Ocopy`` into a sweep file, at the start and
    after ``copies`` copies (does the copy grow with the file?)."""
    spec = folder / "pieces.toml"
    spec.write_text(SPEC.format(count=count), encoding="utf-8")
    cla = read_package(package)
    variants = read_variants(spec, cla.component.n_modes)
    done: list[Finished] = []
    compute(cla, [(v, None) for v in variants.items], SweepOptions(method="conversion"),
            done.append, workers=0)
    output = folder / "pieces.h5"
    open_parts(output, {"benchmark": "pieces"})
    begin = time.process_time()
    paths = [write_part(parts_folder(output), d.outcome.name, d.part) for d in done]
    write = time.process_time() - begin
    begin = time.process_time()
    for path in paths:
        h5py.h5f.open(str(path).encode(), h5py.h5f.ACC_RDONLY).close()
    opening = time.process_time() - begin
    copy, link = h5py.h5p.create(h5py.h5p.OBJECT_COPY), h5py.h5p.create(h5py.h5p.LINK_CREATE)
    blocks = []
    with h5py.File(folder / "copies.h5", "w") as out:
        root = out.create_group("variants").id
        for block in range(max(1, copies // count)):
            begin = time.process_time()
            for k, path in enumerate(paths):
                source = h5py.h5f.open(str(path).encode(), h5py.h5f.ACC_RDONLY)
                h5py.h5o.copy(source, PART_GROUP.encode(), root, f"{block}_{k}".encode(),
                              copypl=copy, lcpl=link)
                source.close()
            blocks.append(time.process_time() - begin)
    with h5py.File(paths[0]) as part:
        objects: list[str] = []
        part[PART_GROUP].visit(objects.append)
    print(f"recording, timed alone over {count} variants: the part's write "
          f"{per_variant(write, count)}, opening it {per_variant(opening, count)}, its "
          f"H5Ocopy ({len(objects)} objects) {per_variant(blocks[0], count)} into an empty "
          f"sweep file and {per_variant(blocks[-1], count)} into one of "
          f"{count * (len(blocks) - 1)} variants", flush=True)


def thread_seconds() -> dict[str, float]:
    """This process's CPU time so far by thread, named as Python names them (Linux)."""
    names = {t.native_id: t.name for t in threading.enumerate()}
    ticks = os.sysconf("SC_CLK_TCK")
    out = {}
    for tid in os.listdir("/proc/self/task"):
        try:
            fields = Path(f"/proc/self/task/{tid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:  # the thread ended
            continue
        out[names.get(int(tid), f"thread {tid}")] = (int(fields[11]) + int(fields[12])) / ticks
    return out


def command_threads(package: Path, folder: Path, count: int) -> None:
    """The command's CPU per variant by thread, from the tenth variant recorded to the last,
    in a two-worker sweep of ``count`` variants (the start-up left out)."""
    spec = folder / f"threads{count}.toml"
    spec.write_text(SPEC.format(count=count), encoding="utf-8")
    marks: dict[int, dict[str, float]] = {}
    recorded = [0]

    def progress(total: int, done: int, phase: str) -> Callable[[int], None]:
        if phase != "computing":
            return lambda n: None

        def tell(n: int) -> None:
            recorded[0] += n
            if recorded[0] in (count // 10, count):
                marks[recorded[0]] = thread_seconds()
        return tell

    run_sweep(package, spec, folder / "threads.h5", SweepOptions(method="conversion"),
              workers=2, progress=progress)
    first, last = marks[count // 10], marks[count]
    n = count - count // 10
    used = sorted(((last[k] - first.get(k, 0.0), k) for k in last), reverse=True)
    print(f"the command's CPU by thread, two workers, variants {count // 10} to {count}: "
          + ", ".join(f"{name} {per_variant(t, n)}" for t, name in used if t > 0)
          + " per variant", flush=True)


def worker_ends(package: Path, folder: Path, count: int, runs: int = 6) -> None:
    """How evenly two workers end a sweep of ``count`` variants: each worker's busy share of
    the computing phase, the longest gap between its tasks and how far apart the two end,
    from dask's task stream, with the guided batches and with uniform ones of the old rule
    (``count // 16`` variants, at most 16), alternately first."""
    from distributed import get_task_stream

    spec = folder / f"ends{count}.toml"
    spec.write_text(SPEC.format(count=count), encoding="utf-8")
    uniform = max(1, min(16, count // 16))
    with dask_client(2) as (client, _):
        for run in range(runs):
            kinds = [("guided", None), (f"uniform {uniform}", uniform)]
            for label, size in kinds if run % 2 == 0 else kinds[::-1]:
                with get_task_stream(client=client) as stream:
                    run_sweep(package, spec, folder / f"ends{run}{size}.h5",
                              SweepOptions(method="conversion"), client=client,
                              batch_size=size)
                tasks = [(e["worker"], min(s["start"] for s in e["startstops"]),
                          max(s["stop"] for s in e["startstops"])) for e in stream.data
                         if "batch_parts" in str(e["key"])]
                begin, end = min(t[1] for t in tasks), max(t[2] for t in tasks)
                ends, shares, gaps = [], [], []
                for worker in sorted({t[0] for t in tasks}):
                    spans = sorted((a, b) for w, a, b in tasks if w == worker)
                    ends.append(spans[-1][1])
                    shares.append(sum(b - a for a, b in spans) / (end - begin))
                    gaps += [spans[k + 1][0] - spans[k][1] for k in range(len(spans) - 1)]
                print(f"{label} batches, run {run + 1}: {len(tasks)} tasks over "
                      f"{end - begin:.2f} s; workers busy "
                      f"{', '.join(f'{100 * x:.0f} %' for x in shares)} of it, longest gap "
                      f"{1e3 * max(gaps, default=0.0):.0f} ms, ending "
                      f"{1e3 * (max(ends) - min(ends)):.0f} ms apart", flush=True)


def costs(package: Path, folder: Path, count: int) -> None:
    """Where a sweep's two cores go (docs/benchmarks.md, "A faster machine")."""
    recording_pieces(package, folder, 200, copies=10_000)
    command_threads(package, folder, count)
    worker_ends(package, folder, 200)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=10_000,
                        help="variants of the large sweep (0: skip it)")
    parser.add_argument("--pairs", type=int, default=3,
                        help="alternating one- and two-worker runs of the scaling row")
    parser.add_argument("--scaling", type=int, default=200,
                        help="variants of the 1-against-2-workers row (0: skip it)")
    parser.add_argument("--costs", type=int, default=0,
                        help="variants of the sweep whose command CPU is split by thread, "
                        "with the recording's pieces and the workers' ends (0: skip)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print(f"# {load()}: building the SC-LV package", flush=True)
        package = package_file(folder)
        if args.costs:
            costs(package, folder, args.costs)
        if args.scaling:
            scaling(package, folder, args.scaling, args.pairs)
        if args.variants:
            print(f"# {load()}", flush=True)
            start = time.perf_counter()
            summary, command_cpu, recording = sweep(package, folder, args.variants, 2, "big")
            print(report(summary, time.perf_counter() - start, command_cpu, recording),
                  flush=True)
            print(f"# {load()}; two processes against one on this machine right after: "
                  f"{parallelism():.2f}x pure Python", flush=True)


if __name__ == "__main__":
    main()
