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
from multiprocessing import get_context

from .run import ReplicaResult, RunConfig, run_replica

__all__ = ["run_replicas", "default_workers"]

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


def _run_dask(config, replicas, checkpoints, resume, workers, scheduler, progress, on_result):
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is not None:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    results: dict[int, ReplicaResult] = {}
    try:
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
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return [results[r] for r in replicas]
