"""``recla sweep``: every variant reanalysed from one CLA package, on dask.distributed.

:func:`run_sweep` reads the package and the variants, opens the side folder
(:mod:`recla.sweep.parts`; a resumed sweep skips what is recorded there), and sends the
variants in batches to a dask cluster. A worker computes each variant of its batch and builds
its part file in memory (:func:`batch_parts`); as each batch returns, this process writes
every part to the side folder. When every variant is recorded there, the sweep file is
assembled from the side folder (:mod:`recla.sweep.store`) and renamed into place.

The assembly waits for the end because, on a machine whose cores all run workers (the
default), whatever this process does per variant is taken from the workers: copying each
variant's group into the sweep file as it came was 0.6-1.0 ms of this process's 1.7 ms of CPU
per variant, against variants of 11-13 ms, and two workers got 1.67-1.85 times one in
computing time at 1000 variants; with the copies after the computing, 0.6-1.0 ms and
medians of 1.82-2.06 times at 1000 variants and 1.70-1.89 at 200 (docs/benchmarks.md,
"The sweep file assembled at the end"). The copies then cost the same time once, at the end:
about 0.8 ms a variant.

The cluster is, by default, a ``LocalCluster`` of ``workers`` processes with one thread
each and BLAS pinned to one thread (:mod:`recla.sweep.cluster`, and threadpoolctl in each
task): one worker per core. ``scheduler`` joins an existing cluster instead. dask moves
the package and the tasks between its own processes by pickling them, so joining a cluster
trusts it as much as one's own machine; the user's files are only read through the checked
HDF5 and TOML readers, never unpickled. ``workers=0`` runs everything in this process,
without dask (for debugging and small sweeps).

The package is read and sent to every worker once; a folder variant's component file is
read here, so the workers need no access to the files.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from recla.cla.package import ClaPackage
from recla.cms.component import CraigBampton
from recla.errors import InputError, ReclaError
from recla.io.hdf5 import sha256
from recla.io.models import read_component
from recla.io.results import read_package
from recla.sweep.cluster import dask_client
from recla.sweep.layout import FastWriter, PeakTable, outcome_peaks
from recla.sweep.parts import (
    open_parts,
    part_file,
    part_image,
    part_meta,
    parts_folder,
    read_part,
    write_part,
)
from recla.sweep.spec import Variant, Variants, read_variants
from recla.sweep.store import remove_parts, sweep_file
from recla.sweep.variant import Outcome, Prepared, SweepOptions, prepare, run_batch
from recla.values import Value

STOP_AFTER = "RECLA_SWEEP_STOP_AFTER"
"""Environment variable, a test hook: stop (as on Ctrl-C) after this many variants have been
recorded in this run."""

Progress = Callable[[int], None]
"""Called with the number of variants just recorded (or just assembled)."""

Phase = Literal["computing", "assembling"]
"""A sweep's two long phases: the variants computed and recorded in the side folder, then
the sweep file assembled from the side folder."""

Task = tuple[Variant, CraigBampton | None]


@dataclass(frozen=True, eq=False, kw_only=True)
class Finished(Value):
    """A computed variant as a worker returns it: what this process records of it.

    Attributes
    ----------
    outcome : Outcome
        Its outcome, without the peaks and histories (they are in the part).
    peaks : PeakTable
        Each case's and group's ``max`` and ``min`` vectors, for the envelopes.
    part : bytes
        Its part file (:func:`recla.sweep.parts.part_image`).
    """

    outcome: Outcome
    peaks: PeakTable
    part: bytes


@dataclass(frozen=True, eq=False, kw_only=True)
class SweepSummary(Value):
    """What a finished sweep did.

    Attributes
    ----------
    output : Path
    n_variants : int
    resumed : int
        Variants found recorded in the side folder.
    failed : dict of str to str
        The failed variants' errors, by name.
    verdicts : dict of str to int
        How many variants got each trust verdict.
    seconds : float
        Wall time of the computing phase, from the first task sent to the last variant
        recorded (this run's variants).
    startup_seconds : float
        Wall time to start or join the cluster, send it the package and warm its workers up
        (:func:`warm_up`).
    compute_seconds : float
        Sum of the variants' own compute times in the workers.
    record_seconds : float
        Time spent here recording the finished variants (writing their part files), in the
        computing phase.
    assembly_seconds : float
        Time spent assembling the sweep file from the part files after the computing phase
        (every variant's group, resumed ones included, and the envelopes).
    workers : int
        The number of workers that computed (0: in this process).
    outcomes : tuple of Outcome
        This run's outcomes (not those resumed), without their peaks and histories (which
        are in the file).
    """

    output: Path
    n_variants: int
    resumed: int
    failed: dict[str, str]
    verdicts: dict[str, int]
    seconds: float
    startup_seconds: float
    compute_seconds: float
    record_seconds: float
    assembly_seconds: float
    workers: int
    outcomes: tuple[Outcome, ...] = field(default=())


def _stop_after() -> int | None:
    value = os.environ.get(STOP_AFTER)
    if value is None:
        return None
    try:
        return int(value)
    except ValueError:
        raise InputError(f"is {value!r}, expected an integer",
                         parameter=STOP_AFTER) from None


def _tasks(variants: Sequence[Variant]) -> list[Task]:
    """Each variant with its changed component read here (folder variants), or None; a file
    that cannot be read becomes a failure recorded by the caller."""
    out: list[Task] = []
    for v in variants:
        out.append((v, read_component(v.file) if v.file is not None else None))
    return out


def finished(variant: Variant, outcome: Outcome, writer: FastWriter | None = None) -> Finished:
    """What a worker returns of a computed variant: its outcome, peak extremes and part file
    (:func:`recla.sweep.parts.part_image`); a part that cannot be built becomes a failed
    variant's."""
    try:
        image = part_image(variant, outcome, writer)
    except Exception as error:  # recorded as the variant's failure, and the sweep goes on
        outcome = Outcome.failed(variant.name, error, outcome.seconds)
        image = part_image(variant, outcome, writer)
    peaks = {key: {"max": values["max"], "min": values["min"]}
             for key, values in outcome_peaks(outcome).items()}
    return Finished(outcome=outcome.with_(peaks=(), responses=None), peaks=peaks, part=image)


def batch_parts(package: ClaPackage, batch: tuple[Task, ...], options: SweepOptions,
                prepared: Prepared | None = None) -> list[Finished]:
    """One dask task: :func:`recla.sweep.variant.run_batch`, and each variant's part file
    built in memory where it was computed (so that the recording process only writes the
    bytes and copies them into the sweep file)."""
    writer = FastWriter()
    outcomes = run_batch(package, batch, options, prepared=prepared)
    return [finished(v, o, writer) for (v, _), o in zip(batch, outcomes, strict=True)]


def warm_up(package: ClaPackage, task: Task, options: SweepOptions,
            prepared: Prepared | None = None) -> None:
    """Compute one variant in a worker and drop it: the start of a worker's life.

    A worker's first variant pays for the worker's imports and for loading the compiled
    kernels from numba's cache: about 1 s on the SC-LV sweep, against 50 ms for each variant
    after it. Paid inside the computing phase, by every worker at once, it cannot be shared
    and it inflated the first variant's own time 20 times; so :func:`compute` runs this once
    on every worker before it starts the clock, as part of the start-up.
    """
    batch_parts(package, (task,), options, prepared=prepared)


BATCH_MOST = 16
"""The largest batch of variants in one dask task."""

BATCH_SHARE = 4
"""A batch takes at most ``1 / (BATCH_SHARE * workers)`` of the variants still unsent."""


def batches(tasks: Sequence[Task], workers: int, size: int | None = None) -> list[list[Task]]:
    """Split the tasks into batches, one dask task each, in order.

    Parameters
    ----------
    tasks : sequence of Task
    workers : int
        The workers that will share them.
    size : int, optional
        Variants per batch, all alike (the last one shorter); by default, guided sizes.

    Notes
    -----
    A batch spreads dask's fixed cost of a task (the scheduler's bookkeeping, a round trip,
    the result's framing: about a millisecond) over its variants, so batches should be large;
    but the sweep ends when the last worker finishes, and a worker that takes a batch just
    before the others run dry keeps them idle for up to a whole batch: 16 SC-LV variants are
    0.2-0.8 s, a tenth of a 200-variant sweep's computing phase on two workers. So the sizes
    are guided (guided self-scheduling, Polychronopoulos and Kuck, 1987): batch ``k`` takes
    ``ceil(r_k / (BATCH_SHARE * workers))`` of the ``r_k`` variants left, at most
    :data:`BATCH_MOST` and at least one. The first batches are full, the sizes then fall
    with what is left, and the last ``BATCH_SHARE * workers`` or so are single variants: the
    workers finish within about a variant of each other. Tasks go out in order and dask hands
    them to whichever worker is free, so the large batches run first. Measured on 200 SC-LV
    variants on two workers (docs/benchmarks.md): they end 1-13 ms apart, against 19-83 ms
    with uniform batches of 12; on that fast machine the extra tasks cost about what the
    even ending saves.
    """
    if size is not None:
        return [list(tasks[k:k + size]) for k in range(0, len(tasks), size)]
    out, start = [], 0
    while start < len(tasks):
        left = len(tasks) - start
        take = max(1, min(BATCH_MOST, -(-left // (BATCH_SHARE * max(workers, 1)))))
        out.append(list(tasks[start:start + take]))
        start += take
    return out


def compute(
    package: ClaPackage,
    tasks: Sequence[Task],
    options: SweepOptions,
    record: Callable[[Finished], None],
    *,
    workers: int,
    scheduler: str | None = None,
    client: Any = None,
    batch_size: int | None = None,
) -> tuple[int, float, float]:
    """Run every task and ``record`` each finished variant as its batch returns.

    ``workers=0`` (and no scheduler or client) computes in this process, in order. Returns
    the number of workers, the start-up time (cluster, package and :func:`warm_up`) and the
    compute time.
    """
    begin = time.perf_counter()
    prepared = prepare(package, options)
    if workers == 0 and scheduler is None and client is None:
        for task in tasks:
            for done in batch_parts(package, (task,), options, prepared=prepared):
                record(done)
        return 0, 0.0, time.perf_counter() - begin
    from distributed import as_completed, wait

    with dask_client(workers, scheduler, client) as (dask, n_workers):
        shared, shared_prepared = dask.scatter([package, prepared], broadcast=True)
        if tasks:
            wait([dask.submit(warm_up, shared, tasks[0], options, prepared=shared_prepared,
                              workers=[address], allow_other_workers=False, pure=False)
                  for address in dask.scheduler_info()["workers"]])
        start = time.perf_counter()
        sent = {dask.submit(batch_parts, shared, tuple(b), options, prepared=shared_prepared,
                            pure=False): b
                for b in batches(tasks, n_workers, batch_size)}
        futures = list(sent)
        try:
            for future in as_completed(futures):
                try:
                    results = future.result()
                except Exception as error:  # a worker died (batch_parts itself never raises)
                    results = [finished(v, Outcome.failed(v.name, error))
                               for v, _ in sent[future]]
                for done in results:
                    record(done)
        finally:
            dask.cancel(futures)
        end = time.perf_counter()
    return n_workers, start - begin, end - start


def run_sweep(
    package_file: str | Path,
    variants_path: str | Path,
    output: str | Path,
    options: SweepOptions,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
    batch_size: int | None = None,
    progress: Callable[[int, int, Phase], Progress] | None = None,
) -> SweepSummary:
    """Reanalyse every variant of ``variants_path`` from the package and write the sweep file.

    Parameters
    ----------
    package_file : path
        The CLA package (``recla cla``).
    variants_path : path
        A folder of changed component files, or a TOML spec (:mod:`recla.sweep.spec`).
    output : path
        The sweep file; its side folder is ``<output>.parts`` (:mod:`recla.sweep.parts`).
    options : SweepOptions
        The reanalysis options of every variant.
    workers : int, optional
        Local worker processes (default: one per core); 0 computes in this process.
    scheduler : str, optional
        The address of an existing dask scheduler to join instead.
    client : distributed.Client, optional
        An existing client to use instead (the library's way to reuse a cluster).
    batch_size : int, optional
        Variants per dask task (see :func:`batches`).
    progress : callable, optional
        ``progress(total, done, phase)`` returns a callback that is told each variant
        recorded (phase ``"computing"``), then each variant assembled (``"assembling"``).

    Returns
    -------
    SweepSummary

    Raises
    ------
    InputError
        On bad inputs, or a side folder started with other inputs or arguments.
    KeyboardInterrupt
        On an interrupt (or the :data:`STOP_AFTER` hook): what was recorded stays in the
        side folder, and the same call resumes from it.
    """
    package_file, output = Path(package_file), Path(output)
    if output.is_dir() or not output.parent.is_dir():
        problem = ("is a directory, expected an output file name" if output.is_dir() else
                   f"output directory {output.parent} does not exist")
        raise InputError(problem, file=str(output))
    package = read_package(package_file)
    variants: Variants = read_variants(variants_path, package.component.n_modes)
    manifest = {"package_sha256": sha256(package_file), "variants_source": variants.source,
                "variants_sha256": variants.digest, "variants": len(variants.items),
                **options.as_dict()}
    folder = parts_folder(output)
    done = open_parts(output, manifest) & set(variants.names)
    todo = [v for v in variants.items if v.name not in done]
    stop_after = _stop_after()
    tell = progress(len(variants.items), len(done), "computing") if progress else \
        (lambda n: None)
    outcomes: list[Outcome] = []

    writing = [0.0]
    labels = {f"recovery/{name}": rec.labels for name, rec in package.component.recovery.items()
              if rec.labels}
    attributes = {**options.as_dict(), "variants_source": variants.source,
                  "variants_sha256": variants.digest}
    inputs: dict[str, Path] = {"package": package_file}
    if variants.source == "spec":
        inputs["variants"] = variants.path
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    recorded: list[tuple[str, Path, dict[str, Any], PeakTable]] = []
    with sweep_file(output) as sweep:

        def record(done: Finished) -> None:
            began = time.perf_counter()
            outcome = done.outcome
            path = write_part(folder, outcome.name, done.part)
            recorded.append((outcome.name, path, part_meta(outcome, done.peaks), done.peaks))
            writing[0] += time.perf_counter() - began
            outcomes.append(outcome)
            tell(1)
            if stop_after is not None and len(outcomes) >= stop_after:
                raise KeyboardInterrupt(f"{STOP_AFTER}={stop_after}")

        for name in sorted(done):  # read (and checked) before anything is computed
            path = part_file(folder, name)
            recorded.append((name, path, *read_part(path)))
        tasks: list[Task] = []
        for v in todo:
            try:
                tasks += _tasks([v])
            except ReclaError as error:
                record(finished(v, Outcome.failed(v.name, error)))
        used, startup, seconds = compute(
            package, tasks, options, record, workers=n_workers, scheduler=scheduler,
            client=client, batch_size=batch_size) if tasks else (0, 0.0, 0.0)
        began = time.perf_counter()
        tell = progress(len(recorded), 0, "assembling") if progress else (lambda n: None)
        for name, path, meta, peaks in sorted(recorded, key=lambda item: item[0]):
            sweep.add(name, path, meta, peaks)
            tell(1)
        sweep.finish(attributes, inputs, labels)
        assembly = time.perf_counter() - began
    remove_parts(output)
    failed, verdicts = sweep.failed, sweep.verdicts
    return SweepSummary(
        output=output, n_variants=len(variants.items), resumed=len(done), failed=failed,
        verdicts=verdicts, seconds=seconds, startup_seconds=startup,
        compute_seconds=sum(o.seconds for o in outcomes), record_seconds=writing[0],
        assembly_seconds=assembly, workers=used,
        outcomes=tuple(outcomes),
    )
