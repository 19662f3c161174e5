"""Batches from Python: `ridelab.batch` in-process and `ridelab.dask.run_batch` on a 2-worker
LocalCluster, against `ridelab batch` on the same manifest (every table, every value, same order);
a worker killed mid-batch; resuming; the errors."""

import os
import pathlib
import signal
import threading
import time

import pandas as pd
import pytest

import ridelab
import ridelab.dask

# 40 roads (synthetic class C, 300 m, two tracks) with the 12-DOF car at two speeds, point and
# moving-average contact, 100 m segments: 40 jobs, 160 rides, all three tables.
MANIFEST = """
vehicles = ["planar-12dof-iso5982"]
speeds_kmh = [60, 90]
contacts = ["point", "average"]
segment_m = 100

[[synthetic]]
class = "C"
count = 40
length_m = 300
spacing_m = 0.05
tracks = 2
seed = 7
"""

TABLES = ("runs", "segments", "deltas")


@pytest.fixture(scope="module")
def manifest(tmp_path_factory):
    path = tmp_path_factory.mktemp("batch") / "manifest.toml"
    path.write_text(MANIFEST)
    return path


@pytest.fixture(scope="module")
def cli_out(manifest, cli):
    """`ridelab batch` on the manifest: the oracle."""
    out = manifest.parent / "cli"
    cli("batch", str(manifest), "--out", str(out))
    return out


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = ridelab.dask.local_cluster(2)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def assert_tables_equal(out: pathlib.Path, oracle: pathlib.Path):
    for name in TABLES:
        # CSV: the same bytes (same columns, same order, the same shortest round-trip numbers).
        assert (out / f"{name}.csv").read_bytes() == (oracle / f"{name}.csv").read_bytes(), name
        # Parquet: the same values and types.
        a = pd.read_parquet(out / f"{name}.parquet")
        b = pd.read_parquet(oracle / f"{name}.parquet")
        pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_dask_batch_equals_the_cli_and_resumes(manifest, cli_out, client, tmp_path):
    out = tmp_path / "dask"
    seen = []
    r = ridelab.dask.run_batch(manifest, out, client, progress=lambda done, total: seen.append((done, total)))
    assert (r.jobs, r.ran, r.skipped, r.rides, r.failed) == (40, 40, 0, 160, [])
    # local_cluster's workers: one rayon thread each.
    assert set(client.run(lambda: os.environ.get("RAYON_NUM_THREADS")).values()) == {"1"}
    assert seen[0] == (0, 40) and seen[-1] == (40, 40) and len(seen) == 41
    assert_tables_equal(out, cli_out)
    # The tables on the result are the files' values.
    pd.testing.assert_frame_equal(r.runs, pd.read_parquet(out / "runs.parquet"), check_exact=True)
    pd.testing.assert_frame_equal(r.deltas, pd.read_parquet(out / "deltas.parquet"), check_exact=True)
    assert list(r.runs.columns[:4]) == ["road", "vehicle", "speed_kmh", "contact"]
    # A rerun skips every job and writes the same tables.
    before = {p.name: p.stat().st_mtime_ns for p in (out / "runs").iterdir()}
    again = ridelab.dask.run_batch(manifest, out, client, progress=False)
    assert (again.ran, again.skipped) == (0, 40)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").iterdir()} == before
    assert_tables_equal(out, cli_out)


def test_a_worker_killed_mid_batch(manifest, cli_out, client, tmp_path):
    out = tmp_path / "killed"
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    state = {}

    def kill_when_started():
        # Kills one worker once 5 of the 40 job files are there, i.e. mid-batch.
        runs = out / "runs"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            done = len(list(runs.glob("*.json"))) if runs.exists() else 0
            if done >= 5:
                state["done_at_kill"] = done
                os.kill(victim, signal.SIGKILL)
                return
            time.sleep(0.002)

    killer = threading.Thread(target=kill_when_started)
    killer.start()
    r = ridelab.dask.run_batch(manifest, out, client, progress=False)
    killer.join()
    # The kill happened while jobs were left (else this test would prove nothing).
    assert 5 <= state["done_at_kill"] < 40, state
    assert (r.jobs, r.rides, r.failed) == (40, 160, [])
    # Every job exactly once, and every table as the CLI's.
    runs = r.runs
    assert not runs.duplicated(["road", "vehicle", "speed_kmh", "contact"]).any()
    assert len(list((out / "runs").glob("*.json"))) == 40
    assert_tables_equal(out, cli_out)
    # The cluster replaced the worker (the nanny restarts it).
    client.wait_for_workers(2, timeout=60)


def test_in_process_batch_equals_the_cli_and_dask_resumes_it(manifest, cli_out, client, tmp_path):
    out = tmp_path / "local"
    r = ridelab.batch(manifest, out)
    assert (r.jobs, r.ran, r.rides) == (40, 40, 160)
    assert_tables_equal(out, cli_out)
    # Both run the library's batch: Dask resumes what the in-process batch finished.
    again = ridelab.dask.run_batch(manifest, out, client, progress=False)
    assert (again.ran, again.skipped) == (0, 40)


def test_failed_jobs_raise_with_the_tables_of_the_others(tmp_path, cli):
    profiles = tmp_path / "profiles"
    profiles.mkdir()
    good = "distance_m,elevation_m\n" + "".join(f"{i * 0.25},{0.001 * (i % 7)}\n" for i in range(800))
    (profiles / "a.csv").write_text(good)
    (profiles / "b.csv").write_text("distance_m,elevation_m\n0,0\n0.25,x\n")
    with pytest.raises(ridelab.BatchFailed) as e:
        ridelab.batch(profiles, tmp_path / "out", vehicles="golden-car", speeds_kmh=80)
    r = e.value.result
    assert isinstance(e.value, ridelab.RidelabError)
    assert (r.jobs, len(r.failed), r.rides) == (2, 1, 1)
    assert "b.csv" in r.failed[0][0] and "b.csv" in str(e.value)
    assert (tmp_path / "out" / "runs.csv").exists()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m, o: ridelab.batch(m, o, vehicles="golden-car"), "TOML manifest gives its vehicles"),
        (lambda m, o: ridelab.batch(m.parent / "missing.toml", o), "missing.toml"),
        (lambda m, o: ridelab.batch(m.parent / "missing-folder", o, vehicles="golden-car", speeds_kmh=60), "missing-folder"),
        (lambda m, o: ridelab.batch(m, "-"), "name a folder"),
    ],
)
def test_bad_batches_are_refused(manifest, tmp_path, call, message):
    with pytest.raises((ridelab.RidelabError, OSError)) as e:
        call(manifest, tmp_path / "out")
    assert message in str(e.value)
