"""The dask cluster a sweep runs on: a local one set up for sweeps, or one joined.

A sweep's local cluster is ``workers`` processes with one thread each, BLAS pinned to one
thread (:data:`BLAS_ENVIRONMENT`), glibc's allocator kept from handing every temporary back
to the system (:data:`MALLOC_ENVIRONMENT`), and dask's periodic work for dashboards made rare
(:data:`CLUSTER_CONFIG`): one worker per core. :func:`dask_client` gives a client to it, to an
existing scheduler, or passes through one the caller holds.
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

BLAS_ENVIRONMENT = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                    "OPENBLAS_NUM_THREADS": "1"}
"""Set in every local worker before it starts: one BLAS thread per worker process."""

MALLOC_ENVIRONMENT = {"MALLOC_TRIM_THRESHOLD_": str(256 << 20),
                      "MALLOC_MMAP_THRESHOLD_": str(32 << 20)}
"""glibc's allocator settings of every local worker, in place of dask's. A variant allocates
and frees many short-lived arrays of a few MB. dask sets ``MALLOC_TRIM_THRESHOLD_=65536``,
which hands every freed temporary back to the system, so each new one page-faults afresh: one
SC-LV variant took 0.46 s in a worker against 0.18 s in the parent process. glibc's own
adaptive thresholds are not enough either, because a task runs in a worker thread, whose arena
gives its free top back much sooner than the main thread's heap: the numba march, the recovery
products and the superposition, which only write fresh arrays, ran 2.8, 3.9 and 1.6 times
slower there than in process, and a variant about 1.8 times (cProfile on both sides). With
arrays below 32 MiB kept on the heap and up to 256 MiB of free top kept, a worker runs a
variant within 10-30 % of the parent process; a worker keeps at most its peak use."""

CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "10s",
    "distributed.worker.memory.monitor-interval": "1s",
}
"""dask settings of a local cluster's scheduler (in this process), nannies and workers: the
periodic work a sweep's cluster has no use for, made rare. dask's defaults keep a cluster of
two workers busy when it has nothing to do: idle, this process spent 77 ms of CPU a second and
the nannies and workers 52 ms, against 12 ms and 10 ms with these settings (a sweep's workers
have both cores busy, so that share comes off the variants). They are:

- the statistical profiler, which samples each worker thread's stack every 10 ms for the
  dashboard, which a sweep's cluster does not serve (``dashboard_address=None``): with it, one
  SC-LV variant took 44-48 ms in a lone worker, without it 40-43 ms (35 ms in process);
- the event loop's tick, every 20 ms in each server, which only measures how late the loop
  runs (it warns past ``distributed.admin.tick.limit``, 3 s);
- the system monitor, every 500 ms (CPU, memory and network counters for the dashboard);
- the memory monitor of each nanny and worker, every 100 ms: at 1 s it still pauses, spills
  or restarts a worker that outgrows its memory limit."""


@contextmanager
def dask_client(workers: int, scheduler: str | None = None,
                client: Any = None) -> Iterator[tuple[Any, int]]:
    """A dask client and its number of workers: ``client`` itself, one joined to
    ``scheduler``, or that of a new LocalCluster of ``workers`` one-thread processes set up as
    a sweep's (:data:`BLAS_ENVIRONMENT`, :data:`MALLOC_ENVIRONMENT`, :data:`CLUSTER_CONFIG`),
    closed at the end of the block. ``run_sweep(client=...)`` takes it, so that several
    sweeps (a benchmark's) share one cluster."""
    if client is not None:
        yield client, len(client.scheduler_info()["workers"])
        return
    from dask import config
    from distributed import Client

    if scheduler is not None:
        with Client(scheduler) as joined:
            yield joined, len(joined.scheduler_info()["workers"])
        return
    environ = {**config.get("distributed.nanny.pre-spawn-environ", {}), **BLAS_ENVIRONMENT,
               **MALLOC_ENVIRONMENT}
    # A nanny copies its pre-spawn environment into this process's own (and spawned workers
    # inherit it): this process's values are held out while the workers start, then put back.
    held = {name: os.environ.pop(name) for name in MALLOC_ENVIRONMENT if name in os.environ}
    try:
        cluster = _local_cluster(workers, environ)
    finally:
        for name in MALLOC_ENVIRONMENT:
            os.environ.pop(name, None)
        os.environ.update(held)
    with cluster, Client(cluster) as local:
        yield local, workers


def _local_cluster(workers: int, environ: dict[str, Any]) -> Any:
    """A LocalCluster of ``workers`` one-thread processes started with ``environ``."""
    from dask import config
    from distributed import LocalCluster

    with warnings.catch_warnings():
        # The scheduler's HTTP routes move to another port when 8787 is taken: no matter.
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        with config.set({"distributed.nanny.pre-spawn-environ": environ, **CLUSTER_CONFIG}):
            return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                host="127.0.0.1", dashboard_address=None,
                                silence_logs=logging.CRITICAL)
