"""Run independent DSMC replicas in parallel.

A replica is a pure function (:func:`granmix.dsmc.run.run_replica`), so parallelism is a map:

* default: a local process pool with one process per core (``os.cpu_count()``),
* ``scheduler="tcp://host:port"``: a running Dask ``distributed`` scheduler
  (``distributed.Client(address)``); checkpoint paths must then be on a file system that the
  workers share,
* ``local_cluster=True``: a Dask ``LocalCluster`` with one single-threaded worker process per
  core (useful to test the Dask path on one machine).

Results are returned in replica order whatever order they finish in, so the numbers do not
depend on the executor.
"""

from __future__ import annotations

import os
import queue as _queue
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from multiprocessing import get_context
from typing import Any

from .run import ReplicaResult, RunConfig, run_replica

__all__ = ["run_replicas", "run_tasks", "default_workers"]

Progress = Callable[[int, int, int], None]  # (replica, done, total)


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


class _QueueProgress:
    def __init__(self, q, replica: int):
        self.q = q
        self.replica = replica

    def __call__(self, done: int, total: int) -> None:
        self.q.put((self.replica, done, total))


def _task(config: RunConfig, replica: int, checkpoint: str | None, resume: bool,
          q=None) -> ReplicaResult:
    prog = _QueueProgress(q, replica) if q is not None else None
    return run_replica(config, replica, checkpoint=checkpoint, resume=resume, progress=prog)


def run_replicas(config: RunConfig, replicas: Sequence[int], *,
                 checkpoints: Sequence[str | None] | None = None, resume: bool = False,
                 workers: int | None = None, scheduler: str | None = None,
                 local_cluster: bool = False,
                 progress: Progress | None = None,
                 on_result: Callable[[ReplicaResult], None] | None = None) -> list[ReplicaResult]:
    """Run ``replicas`` (replica indices) of ``config``; see the module docstring.

    ``checkpoints[k]`` is the checkpoint file of ``replicas[k]`` (or None). ``progress`` gets
    (replica, blocks done, blocks total); ``on_result`` is called as each replica finishes.
    """
    replicas = list(replicas)
    checkpoints = list(checkpoints) if checkpoints is not None else [None] * len(replicas)
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if not replicas:
        return []
    if scheduler is not None or local_cluster:
        return _run_dask(config, replicas, checkpoints, resume, workers, scheduler, progress,
                         on_result)
    results: dict[int, ReplicaResult] = {}
    if workers == 1 or len(replicas) == 1:
        for r, cp in zip(replicas, checkpoints):
            cb = (lambda done, total, r=r: progress(r, done, total)) if progress else None
            res = run_replica(config, r, checkpoint=cp, resume=resume, progress=cb)
            results[r] = res
            if on_result:
                on_result(res)
        return [results[r] for r in replicas]
    ctx = get_context("spawn")
    with ctx.Manager() as manager:
        q = manager.Queue()
        with ProcessPoolExecutor(max_workers=min(workers, len(replicas)), mp_context=ctx) as ex:
            futs = {ex.submit(_task, config, r, cp, resume, q): r
                    for r, cp in zip(replicas, checkpoints)}
            pending = set(futs)
            while pending:
                done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                _drain(q, progress)
                for f in done:
                    res = f.result()
                    results[futs[f]] = res
                    if on_result:
                        on_result(res)
            _drain(q, progress)
    return [results[r] for r in replicas]


def _drain(q, progress: Progress | None) -> None:
    while True:
        try:
            msg = q.get_nowait()
        except (_queue.Empty, EOFError, OSError):
            return
        if progress:
            progress(*msg)


@contextmanager
def _dask_client(scheduler: str | None, workers: int):
    """A Dask client of the scheduler at ``scheduler``, or of a local cluster of ``workers``
    single-threaded worker processes; closed (with the cluster) on exit."""
    from distributed import Client, LocalCluster

    cluster = None
    if scheduler is not None:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_dask(config, replicas, checkpoints, resume, workers, scheduler, progress, on_result):
    from distributed import as_completed

    results: dict[int, ReplicaResult] = {}
    with _dask_client(scheduler, workers) as client:
        futs = [client.submit(_task, config, r, cp, resume, None, key=f"dsmc-replica-{r}-"
                              f"{config.fingerprint()}", pure=False)
                for r, cp in zip(replicas, checkpoints)]
        index = {f.key: r for f, r in zip(futs, replicas)}
        total = config.blocks + 1
        for f in as_completed(futs):
            res = f.result()
            results[index[f.key]] = res
            if progress:
                progress(index[f.key], total, total)
            if on_result:
                on_result(res)
    return [results[r] for r in replicas]


def run_tasks(task: Callable, arguments: Sequence[tuple], *, workers: int | None = None,
              scheduler: str | None = None, local_cluster: bool = False,
              keys: Sequence[str] | None = None,
              on_result: Callable[[int, Any], None] | None = None) -> list:
    """``[task(*a) for a in arguments]`` on the executors of :func:`run_replicas` (a local
    process pool, a Dask scheduler or a local Dask cluster; in this process for one worker or
    one task). ``task`` must be a module-level function and its arguments picklable.
    ``on_result(k, result)`` is called as each task finishes; the results come back in the
    order of ``arguments``. ``keys``: the Dask task keys (unique; default by position)."""
    arguments = list(arguments)
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    results: dict[int, Any] = {}

    def done(k: int, res) -> None:
        results[k] = res
        if on_result:
            on_result(k, res)

    if scheduler is not None or local_cluster:
        from distributed import as_completed

        names = list(keys) if keys is not None else [f"granmix-task-{k}" for k in
                                                     range(len(arguments))]
        with _dask_client(scheduler, workers) as client:
            futs = [client.submit(task, *a, key=name, pure=False)
                    for a, name in zip(arguments, names)]
            index = {f.key: k for k, f in enumerate(futs)}
            for f in as_completed(futs):
                done(index[f.key], f.result())
    elif workers == 1 or len(arguments) <= 1:
        for k, a in enumerate(arguments):
            done(k, task(*a))
    else:
        ctx = get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(workers, len(arguments)),
                                 mp_context=ctx) as ex:
            submitted = {ex.submit(task, *a): k for k, a in enumerate(arguments)}
            pending = set(submitted)
            while pending:
                finished, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                for f in finished:
                    done(submitted[f], f.result())
    return [results[k] for k in range(len(arguments))]
