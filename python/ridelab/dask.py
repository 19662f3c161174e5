"""Batches on a Dask cluster: one task per job, from a laptop's ``LocalCluster`` to many nodes.

:func:`run_batch` runs the batch of :func:`ridelab.batch` — the same manifest, the same
content-hashed job keys, the same job files written atomically, the same ``runs``, ``segments``
and ``deltas`` tables in CSV and Parquet — with each job a Dask task. The tasks carry only file
paths and plain data (the batch's manifest path, output folder and options); each worker process
rebuilds the Rust objects itself once, reads the profiles and writes its jobs' files into the
output folder, so all workers must see the same paths (one machine, or a shared file system; see
docs/python.md for a multi-node recipe). The client assembles the tables from the job files.

Resumable: jobs whose file is there with their key are skipped, so a rerun after an interrupt,
a crash or a lost worker runs only what is missing. A worker that dies mid-batch loses nothing
finished: the scheduler runs its tasks again elsewhere, and a job run twice writes the same file
twice (atomically), so each job is in the tables exactly once.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Sequence
from typing import Any

from . import _ridelab
from ._batch import BatchResult, _finish, _handle

__all__ = ["local_cluster", "run_batch"]

# Worker-side cache of batch handles by the plain data they are made from (manifest path,
# output folder, options): each worker process reads the manifest and lists its folders once,
# not once per task.
_HANDLES: dict[str, _ridelab.BatchHandle] = {}


def _run_job(spec: tuple, index: int, key: str) -> int:
    """The task: run job ``index`` of the batch made from ``spec`` into its job file under
    ``key``; returns ``index``."""
    handle = _HANDLES.get(repr(spec))
    if handle is None:
        handle = _HANDLES[repr(spec)] = _ridelab.BatchHandle(*spec)
    handle.run_job(index, key)
    return index


def local_cluster(n_workers: int | None = None):
    """A ``distributed.LocalCluster`` for batches: worker processes (one per core by default),
    one thread each, and one rayon thread in each (``RAYON_NUM_THREADS=1``) — the jobs are the
    parallelism, as in ``ridelab batch``."""
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=n_workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    )


def run_batch(
    manifest: str | os.PathLike,
    out: str | os.PathLike,
    client: Any = None,
    *,
    vehicles: str | Sequence[str] | None = None,
    speeds_kmh: float | Sequence[float] | None = None,
    contacts: str | Sequence[str] | None = None,
    segment_m: float | None = None,
    progress: bool | Callable[[int, int], None] = True,
) -> BatchResult:
    """Run (or resume) a batch as one Dask task per job.

    Parameters
    ----------
    manifest : path
        A TOML manifest, a CSV manifest or a folder of profiles (as :func:`ridelab.batch`).
    out : path
        The output folder, seen by every worker under the same path.
    client : distributed.Client, optional
        Where the tasks run: ``Client("tcp://scheduler:8786")`` for a cluster. ``None`` starts a
        :func:`local_cluster` for this call and closes it after.
    vehicles, speeds_kmh, contacts, segment_m
        For a CSV manifest or a folder only (as :func:`ridelab.batch`).
    progress : bool or callable
        ``True``: a progress bar (tqdm) on standard error; ``False``: none; a callable gets
        ``(jobs_done, jobs_total)`` after each job.

    Returns
    -------
    BatchResult
        The tables, equal to ``ridelab batch``'s on the same manifest.

    Raises
    ------
    ridelab.BatchFailed
        When jobs failed (road or model errors); the others' tables are written.
    """
    from distributed import Client, as_completed

    handle = _handle(manifest, out, vehicles, speeds_kmh, contacts, segment_m)
    spec = handle.__reduce__()[1]
    keys = handle.prepare()
    pending = [i for i, k in enumerate(keys) if not handle.is_finished(i, k)]
    total = len(keys)
    report = _progress(progress, total, total - len(pending))
    own = client is None
    cluster = local_cluster() if own else None
    if own:
        client = Client(cluster)
    try:
        futures = [
            client.submit(
                _run_job,
                spec,
                i,
                keys[i],
                # Dask's task key: the job and a digest of what its result depends on.
                key=f"ridelab-job-{i:06d}-{hashlib.sha256(keys[i].encode()).hexdigest()[:16]}",
                pure=False,
            )
            for i in pending
        ]
        done = total - len(pending)
        try:
            for future in as_completed(futures):
                future.result()
                done += 1
                report(done)
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        report(None)
        if own:
            client.close()
            cluster.close()
    return _finish(handle.assemble(keys, len(pending)), str(handle.out))


def _progress(progress: bool | Callable[[int, int], None], total: int, initial: int):
    """``report(done)`` after each job, ``report(None)`` at the end."""
    if callable(progress):
        progress(initial, total)
        return lambda done: None if done is None else progress(done, total)
    if not progress:
        return lambda done: None
    from tqdm.auto import tqdm

    bar = tqdm(total=total, initial=initial, unit="job", desc="ridelab batch")

    def report(done):
        if done is None:
            bar.close()
        else:
            bar.update(done - bar.n)

    return report
