"""Batches: many profiles × vehicles × speeds × contact models into resumable tables
(``ridelab batch``), in this process (:func:`batch`) or on a Dask cluster
(:func:`ridelab.dask.run_batch`). Both run the library's batch — the same manifest, the same
content-hashed job keys and job files (``OUT/runs/NNNNNN.json``, written atomically), the same
``runs``, ``segments`` and ``deltas`` tables in CSV and Parquet — so either can resume the other.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from . import _ridelab
from ._ridelab import RidelabError


class BatchFailed(RidelabError):
    """Some jobs of a batch failed (a road or model error; ``ridelab batch`` exits 5). The tables
    of the jobs that finished are written; ``.result`` is the :class:`BatchResult`, whose
    ``failed`` lists each failed job with its message (also in ``OUT/failures.csv``)."""

    def __init__(self, result: BatchResult):
        self.result = result
        first = "; ".join(f"{job}: {err}" for job, err in result.failed[:3])
        super().__init__(
            f"{len(result.failed)} of {result.jobs} batch jobs failed (see {result.out}/failures.csv): {first}"
        )
        self.kind = "request"
        self.origin = None
        self.line = None
        self.column = None
        self.item = None


class BatchResult:
    """What a batch did and the tables it wrote.

    Attributes
    ----------
    jobs, ran, skipped : int
        Jobs in the manifest; run now; finished before (skipped by key).
    rides : int
        Rides in the ``runs`` table (jobs × speeds × contact models, failed jobs left out).
    failed : list of (str, str)
        ``(job, error)`` of each failed job.
    warnings : list of (str, str)
        ``(job, warning)`` about the jobs' roads.
    written : list of str
        The files written (tables in CSV and Parquet, ``failures.csv``).
    out : str
        The output folder.
    """

    __slots__ = ("jobs", "ran", "skipped", "rides", "failed", "warnings", "written", "out", "_tables")

    def __init__(self, summary: dict[str, Any], out: str):
        self.jobs = summary["jobs"]
        self.ran = summary["ran"]
        self.skipped = summary["skipped"]
        self.rides = summary["rides"]
        self.failed = [tuple(f) for f in summary["failed"]]
        self.warnings = [tuple(w) for w in summary["warnings"]]
        self.written = summary["written"]
        self.out = out
        self._tables = summary["tables"]

    def _table(self, name: str):
        from . import _frame

        cols = self._tables.get(name, [])
        frame = _frame({k: v for k, v in cols})
        return frame[[k for k, _ in cols]] if cols else frame

    @property
    def runs(self):
        """One row per ride: ``road``, ``vehicle``, ``speed_kmh``, ``contact``, ``length_m``,
        the road's IRI and ISO 8608 fit, then every metric (``SEAT.aw_m_s2``,
        ``WHEEL.dynamic_force_std_n``, …) — ``OUT/runs.csv``, same columns, same order."""
        return self._table("runs")

    @property
    def segments(self):
        """One row per ride × road segment (``segment_m``) — ``OUT/segments.csv``."""
        return self._table("segments")

    @property
    def deltas(self):
        """Each metric's difference from the first contact model's ride at the same road,
        vehicle and speed, in percent (``delta_METRIC_pct``) — ``OUT/deltas.csv``."""
        return self._table("deltas")

    def __repr__(self) -> str:
        return (
            f"BatchResult({self.jobs} jobs: {self.ran} run now, {self.skipped} finished before, "
            f"{len(self.failed)} failed; {self.rides} rides in {self.out})"
        )


def _handle(
    manifest: str | os.PathLike,
    out: str | os.PathLike,
    vehicles: str | Sequence[str] | None,
    speeds_kmh: float | Sequence[float] | None,
    contacts: str | Sequence[str] | None,
    segment_m: float | None,
) -> _ridelab.BatchHandle:
    from . import _list

    return _ridelab.BatchHandle(
        os.fspath(manifest),
        os.fspath(out),
        [] if vehicles is None else _list(vehicles, str),
        [] if speeds_kmh is None else _list(speeds_kmh, float),
        [] if contacts is None else _list(contacts, str),
        None if segment_m is None else float(segment_m),
    )


def _finish(summary: dict[str, Any], out: str) -> BatchResult:
    result = BatchResult(summary, out)
    if result.failed:
        raise BatchFailed(result)
    return result


def batch(
    manifest: str | os.PathLike,
    out: str | os.PathLike,
    vehicles: str | Sequence[str] | None = None,
    speeds_kmh: float | Sequence[float] | None = None,
    contacts: str | Sequence[str] | None = None,
    segment_m: float | None = None,
) -> BatchResult:
    """Run (or resume) a batch in this process on all cores (``ridelab batch``).

    Parameters
    ----------
    manifest : path
        A TOML manifest (``vehicles``, ``speeds_kmh``, ``contacts``, ``segment_m``,
        ``profiles``, ``profile_dirs``, ``[[synthetic]]`` sets; docs/studies.md), a CSV manifest
        (columns ``profile`` and optionally ``vehicle``) or a folder of profiles.
    out : path
        The output folder: job files in ``runs/``, the tables at the top.
    vehicles, speeds_kmh, contacts, segment_m
        For a CSV manifest or a folder only (a TOML manifest gives them itself): built-in names
        or model files; speeds, km/h; contact models (default ``point``); segment length, m.

    Returns
    -------
    BatchResult

    Raises
    ------
    BatchFailed
        When jobs failed; the others' tables are written and on ``.result``.
    """
    h = _handle(manifest, out, vehicles, speeds_kmh, contacts, segment_m)
    return _finish(h.run(), str(h.out))
