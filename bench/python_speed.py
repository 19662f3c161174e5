"""Side-by-side speed of the Python package and the command-line program (docs/performance.md,
issue 12's targets), in one run on one machine, alternating so that the machine's load affects
both alike:

1. a 10 km ride of the planar 12-DOF car over a synthetic class C road (two tracks, 25 mm) at
   90 km/h with point contact: `ridelab ride --road FILE --format json` (the process, including
   reading the profile file) against `ridelab.ride` (reading the same file with
   `Road.from_file` inside the timing);
2. the contact-model study of docs/validation.md (1600 two-track 150 m class C roads ×
   60/90/120 km/h × point/average/cams, 14 400 rides): `ridelab batch` against
   `ridelab.dask.run_batch` on a 2-worker LocalCluster (started before the timing and reused),
   each into a fresh output folder; and the per-task overhead of Dask: the same cluster running
   1600 empty tasks.

Usage: python bench/python_speed.py --cli target/release/ridelab [--roads 1600] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time

import ridelab
import ridelab.dask

BATCH = """vehicles = ["planar-12dof-iso5982"]
speeds_kmh = [60, 90, 120]
contacts = ["point", "average", "cams"]
[[synthetic]]
class = "C"
count = {roads}
length_m = 150
spacing_m = 0.025
tracks = 2
seed = 1
n_max = 20
"""


def timed(f) -> float:
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--roads", type=int, default=1600)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="ridelab-bench-"))
    cli = a.cli
    road = work / "road-10km.csv"
    subprocess.run(
        [cli, "road", "generate", "--class", "C", "--length", "10000", "--spacing", "0.025",
         "--tracks", "2", "--seed", "3", "-o", str(road)],
        check=True, capture_output=True,
    )
    car = ridelab.Vehicle.load("planar-12dof-iso5982")

    def cli_ride():
        out = subprocess.run(
            [cli, "ride", "planar-12dof-iso5982", "--road", str(road), "--speed", "90",
             "--format", "json"],
            check=True, capture_output=True, text=True,
        )
        return json.loads(out.stdout)

    def py_ride():
        return ridelab.ride(car, ridelab.Road.from_file(str(road)), speed_kmh=90).runs

    # The same numbers either way (the oracle tests check every field; here one).
    c, p = cli_ride(), py_ride()
    assert c["runs"][0]["seats"][0]["aw_m_s2"] == p[0]["seats"][0]["aw_m_s2"]
    ride_cli, ride_py = [], []
    for _ in range(a.repeats):
        ride_cli.append(timed(cli_ride))
        ride_py.append(timed(py_ride))
    print(f"10 km 12-DOF ride: CLI {min(ride_cli):.3f}–{max(ride_cli):.3f} s, "
          f"Python {min(ride_py):.3f}–{max(ride_py):.3f} s, "
          f"ratio of medians {statistics.median(ride_py) / statistics.median(ride_cli):.3f}")

    manifest = work / "bench.toml"
    manifest.write_text(BATCH.format(roads=a.roads))
    rides = a.roads * 9
    from distributed import Client

    cluster = ridelab.dask.local_cluster(2)
    client = Client(cluster)
    try:
        # Dask's own cost per task: empty tasks through the same cluster.
        t = timed(lambda: client.gather(client.map(lambda i: i, range(a.roads), pure=False)))
        print(f"Dask per-task overhead: {a.roads} empty tasks in {t:.2f} s = {1e3 * t / a.roads:.2f} ms/task "
              f"({2e3 * t / a.roads:.2f} ms of worker time per task on 2 workers)")
        batch_cli, batch_dask = [], []
        for k in range(a.repeats):
            out_c, out_d = work / f"cli-{k}", work / f"dask-{k}"
            batch_cli.append(timed(lambda: subprocess.run(
                [cli, "batch", str(manifest), "--out", str(out_c)], check=True, capture_output=True)))
            batch_dask.append(timed(lambda: ridelab.dask.run_batch(manifest, out_d, client, progress=False)))
            assert (out_c / "runs.csv").read_bytes() == (out_d / "runs.csv").read_bytes()
            shutil.rmtree(out_c)
            shutil.rmtree(out_d)
        rc = [rides / t for t in batch_cli]
        rd = [rides / t for t in batch_dask]
        print(f"batch of {a.roads} roads ({rides} rides): CLI {min(batch_cli):.1f}–{max(batch_cli):.1f} s "
              f"({min(rc):.0f}–{max(rc):.0f} rides/s), Dask 2 workers {min(batch_dask):.1f}–{max(batch_dask):.1f} s "
              f"({min(rd):.0f}–{max(rd):.0f} rides/s), ratio of medians "
              f"{statistics.median(rd) / statistics.median(rc):.3f}")
    finally:
        client.close()
        cluster.close()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
