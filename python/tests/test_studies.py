"""Studies from Python against `ridelab sweep|optimise|calibrate|response --format json`: the
same numbers to 1e-12 on the same input, a calibration that recovers the parameter the data
were made with, and bad input raising the library's message."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import ridelab

BUMP = "half-sine:0.05,1.0"


def _close(a, b, what, tol=1e-12):
    """Largest relative difference of two numbers (NaN = NaN), asserting it is within `tol`."""
    a, b = float("nan") if a is None else float(a), float("nan") if b is None else float(b)
    if math.isnan(a) and math.isnan(b):
        return 0.0
    d = abs(a - b) / max(1.0, abs(b))
    assert d <= tol, f"{what}: {a} != {b}"
    return d


def test_sweep_equals_the_cli(cli):
    doc = json.loads(
        cli(
            "sweep", "golden-car", "--bump", BUMP, "--param", "suspension_c=1000,2000",
            "--param", "tyre_k=150000:170000:20000", "--speed", "30,50", "--contact", "point,average",
            "--format", "json",
        )
    )
    df = ridelab.sweep(
        "golden-car", BUMP, {"suspension_c": [1000.0, 2000.0], "tyre_k": "150000:170000:20000"},
        speed_kmh=[30, 50], contact=["point", "average"],
    )
    runs = doc["runs"]
    assert len(df) == len(runs) == 16
    metrics = runs[0]["metrics"]
    assert list(df.columns[:5]) == ["suspension_c", "tyre_k", "speed_kmh", "contact", "set"]
    assert sorted(df.columns[5:]) == sorted(metrics)
    worst, n = 0.0, 0
    for row, run in zip(df.to_dict("records"), runs):
        assert (row["contact"], row["set"]) == (run["contact"], run["set"] or "base")
        pairs = [*run["params"].items(), ("speed_kmh", run["speed_kmh"]), *run["metrics"].items()]
        for k, v in pairs:
            worst, n = max(worst, _close(row[k], v, k)), n + 1
    print(f"sweep: {n} values, largest relative difference from the CLI: {worst:.3e}")
    # Every parameter, the speed and every metric of every run was compared.
    assert n == len(runs) * (2 + 1 + len(metrics))


def test_sweep_weights_the_seats_by_the_method_asked_for_as_the_cli_and_a_ride_do(cli, tmp_path):
    path = str(tmp_path / "road.csv")
    cli("road", "generate", "--class", "C", "--length", "120", "--seed", "3", "--tracks", "2", "-o", path)
    road = ridelab.Road.from_file(path)
    seen = {}
    for method in ["sections", "exact"]:
        doc = json.loads(
            cli("sweep", "planar-12dof-iso5982", "--road", path, "--param", "front_c=2842", "--speed", "80",
                "--aw-method", method, "--format", "json")
        )
        assert doc["aw_method"] == method
        df = ridelab.sweep("planar-12dof-iso5982", road, {"front_c": [2842.0]}, speed_kmh=80, aw_method=method)
        seats = ridelab.ride("planar-12dof-iso5982", road, speed_kmh=80, aw_method=method).seats
        assert len(seats) == 2
        for seat in seats.to_dict("records"):
            name = f"{seat['name']}.aw_m_s2"
            assert df[name].iloc[0] == doc["runs"][0]["metrics"][name] == seat["aw_m_s2"], (method, name)
        seen[method] = df["driver_seat_acceleration.aw_m_s2"].iloc[0]
    assert seen["sections"] != seen["exact"]
    assert abs(seen["sections"] / seen["exact"] - 1) < 5e-3
    with pytest.raises(ValueError, match="aw_method 'fft': give 'sections' or 'exact'"):
        ridelab.sweep("planar-12dof-iso5982", road, {"front_c": [2842.0]}, speed_kmh=80, aw_method="fft")


def test_optimise_equals_the_cli(cli):
    args = ["--bump", BUMP, "--speed", "30,50", "--param", "suspension_c=500:4000", "--param", "suspension_k=10000:30000"]
    objective, constraint = "body_acceleration.rms", "suspension_deflection.peak<=0.05"
    doc = json.loads(
        cli("optimise", "golden-car", *args, "--objective", objective, "--constraint", constraint,
            "--max-iters", "12", "--format", "json")
    )
    o = ridelab.optimise(
        "golden-car", ridelab.Road.event(BUMP), {"suspension_c": (500, 4000), "suspension_k": "10000:30000"},
        objective=objective, constraints={"suspension_deflection.peak": 0.05}, speed_kmh=[30, 50], max_iters=12,
    )
    assert isinstance(o, ridelab.OptimiseResult)
    assert (o.objective, o.feasible, o.evaluations) == (objective, doc["feasible"], doc["evaluations"])
    assert (o.active_constraints, o.at_bounds) == (doc["active_constraints"], doc["at_bounds"])
    worst = _close(o.objective_value, doc["objective_value"], "objective_value")
    for key in ("optimum", "start", "metrics"):
        mine, theirs = getattr(o, key), doc[key]
        assert sorted(mine) == sorted(theirs)
        for k in theirs:
            worst = max(worst, _close(mine[k], theirs[k], f"{key}.{k}"))
    assert len(o.path) == len(doc["path"]) > 1
    assert list(o.path.columns) == ["evaluation", "suspension_c", "suspension_k", "objective", "feasible"]
    for row, p in zip(o.path.to_dict("records"), doc["path"]):
        assert (row["evaluation"], row["feasible"]) == (p["evaluation"], p["feasible"])
        worst = max(worst, _close(row["objective"], p["objective"], "path objective"))
        for name, v in zip(["suspension_c", "suspension_k"], p["params"]):
            worst = max(worst, _close(row[name], v, "path params"))
    print(f"optimise: largest relative difference from the CLI: {worst:.3e}")
    # The optimum is no worse than any feasible point the simplex visited.
    feasible = o.path[o.path["feasible"]]
    assert o.feasible and len(feasible) > 0
    assert o.objective_value <= feasible["objective"].min()


TRUE_C = 2300.0


@pytest.fixture(scope="module")
def measured_csv(tmp_path_factory):
    """Body acceleration and tyre force r.m.s. at 30, 50 and 70 km/h of the golden car with
    suspension_c = 2300 N·s/m (its base value is 1500)."""
    df = ridelab.sweep("golden-car", BUMP, {"suspension_c": [TRUE_C]}, speed_kmh=[30, 50, 70])
    rows = [
        {"speed_kmh": r["speed_kmh"], "metric": m, "value": r[m]}
        for r in df.to_dict("records")
        for m in ("body_acceleration.rms", "tyre_force.rms")
    ]
    path = tmp_path_factory.mktemp("calibrate") / "measured.csv"
    pd.DataFrame(rows).to_csv(path, index=False, float_format="%.17g")
    return path


def _compare_calibration(c, doc):
    worst = _close(c.rss, doc["rss"], "rss", tol=1e-9)
    assert (c.termination, c.evaluations) == (doc["termination"], doc["evaluations"])
    assert len(c.parameters) == len(doc["parameters"])
    for row, p in zip(c.parameters.to_dict("records"), doc["parameters"]):
        assert (row["name"], row["identifiable"], row["at_bound"]) == (p["name"], p["identifiable"], p["at_bound"])
        assert row["bounds"] == tuple(p["bounds"])
        for k in ("start", "fitted", "std_error"):
            worst = max(worst, _close(row[k], p[k], k))
    if "correlation" in doc:
        for mine, theirs in zip(c.correlation.ravel(), np.array(doc["correlation"], dtype=float).ravel()):
            worst = max(worst, _close(mine, theirs, "correlation"))
        for mine, theirs in zip(c.singular_values, doc["singular_values"]):
            worst = max(worst, _close(mine, theirs, "singular_values"))
    if "measurements" in doc:
        assert len(c.measurements) == len(doc["measurements"])
        for row, m in zip(c.measurements.to_dict("records"), doc["measurements"]):
            assert (row["metric"], row["speed_kmh"]) == (m["metric"], m["speed_kmh"])
            for k in ("measured", "predicted_start", "predicted_fitted", "residual"):
                worst = max(worst, _close(row[k], m[k], k))
    return worst


def test_calibrate_recovers_the_parameter_and_equals_the_cli(cli, measured_csv):
    args = ["--bump", BUMP, "--param", "suspension_c=500:5000", "--measured", str(measured_csv)]
    doc = json.loads(cli("calibrate", "golden-car", *args, "--format", "json"))
    c = ridelab.calibrate("golden-car", BUMP, {"suspension_c": (500, 5000)}, measured=measured_csv)
    worst = _compare_calibration(c, doc)
    fitted = c.parameters["fitted"].iloc[0]
    assert c.parameters["start"].iloc[0] == 1500.0
    assert abs(fitted / TRUE_C - 1) < 1e-6 and c.rss < 1e-12, c.parameters
    # The measurements as a DataFrame fit the same.
    frame = ridelab.calibrate(
        "golden-car", BUMP, {"suspension_c": "500:5000"}, measured=pd.read_csv(measured_csv, float_precision="round_trip")
    )
    worst = max(worst, _close(frame.parameters["fitted"].iloc[0], fitted, "DataFrame fit"))
    # One speed band.
    doc = json.loads(cli("calibrate", "golden-car", *args, "--speed-range", "40:60", "--format", "json"))
    band = ridelab.calibrate(
        "golden-car", BUMP, {"suspension_c": (500, 5000)}, measured=measured_csv, speed_range=(40, 60)
    )
    worst = max(worst, _compare_calibration(band, doc))
    assert band.measurements["speed_kmh"].tolist() == [50.0, 50.0]
    print(f"calibrate: largest relative difference from the CLI: {worst:.3e}")


def test_calibrate_signals_equals_the_cli(cli, tmp_path):
    truth = ridelab.Vehicle.load("golden-car").with_params(suspension_c=TRUE_C)
    ts = ridelab.ride(truth, BUMP, speed_kmh=30, record=True).time_series(30)
    path = tmp_path / "signals.csv"
    frame = pd.DataFrame({k: ts[k] for k in ("t_s", "body_acceleration_m_s2", "tyre_force_n")})
    frame.to_csv(path, index=False, float_format="%.17g")
    args = ["--bump", BUMP, "--param", "suspension_c=500:5000", "--signals", str(path), "--speed", "30"]
    doc = json.loads(cli("calibrate", "golden-car", *args, "--max-lag-s", "0.1", "--format", "json"))
    c = ridelab.calibrate(
        "golden-car", BUMP, {"suspension_c": (500, 5000)}, signals=path, speed_kmh=30, max_lag_s=0.1
    )
    worst = _compare_calibration(c, doc)
    assert c.channels == doc["channels"] == ["body_acceleration_m_s2", "tyre_force_n"]
    assert c.lag_s == doc["lag_s"] and c.measurements is None
    assert abs(c.parameters["fitted"].iloc[0] / TRUE_C - 1) < 1e-6
    print(f"calibrate signals: largest relative difference from the CLI: {worst:.3e}")


def test_response_equals_the_cli(cli):
    doc = json.loads(cli("response", "planar-12dof-iso5982", "--road", "class:C", "--speed", "50,90", "--format", "json"))
    df = ridelab.response("planar-12dof-iso5982", "C", speed_kmh=[50, 90])
    rows = [(r["speed_kmh"], r["set"], o) for r in doc["runs"] for o in r["outputs"]]
    assert len(df) == len(rows) > 10
    assert list(df.columns) == ["speed_kmh", "set", "name", "unit", "rms", "aw_m_s2"]
    worst = 0.0
    for row, (speed, set_, o) in zip(df.to_dict("records"), rows):
        assert (row["speed_kmh"], row["set"], row["name"], row["unit"]) == (speed, set_, o["name"], o["unit"])
        worst = max(worst, _close(row["rms"], o["rms"], "rms"), _close(row["aw_m_s2"], o["aw_m_s2"], "aw_m_s2"))
    for k in ("road", "gd_n0_m3", "waviness", "band_cycles_per_m", "track_width_m"):
        assert df.attrs[k] == doc[k]
    assert df.attrs["linearised"] == []
    print(f"response: largest relative difference from the CLI: {worst:.3e}")
    spectrum = "gd_n0:1e-4,waviness=2.5,track_width=1.6"
    doc = json.loads(cli("response", "golden-car", "--road", spectrum, "--speed", "70", "--format", "json"))
    df = ridelab.response("golden-car", spectrum, speed_kmh=70)
    assert (df.attrs["road"], df.attrs["waviness"], df.attrs["track_width_m"]) == (spectrum, 2.5, 1.6)
    assert list(df["rms"]) == [o["rms"] for o in doc["runs"][0]["outputs"]]


def test_response_of_a_nonlinear_model_says_how_it_held_each_element(cli):
    doc = json.loads(cli("response", "full-car-8dof-kumar", "--road", "class:C", "--speed", "40,80", "--format", "json"))
    df = ridelab.response("full-car-8dof-kumar", "C", speed_kmh=[40, 80])
    want = [{"speed_kmh": r["speed_kmh"], **h} for r in doc["runs"] for h in r["linearised"]]
    assert len(want) == 16 and df.attrs["linearised"] == want
    assert want[1]["held"] == "tyre always on the road (no lift-off)"


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: ridelab.sweep("golden-car", BUMP, {"no_such": [1.0]}), "no_such"),
        (lambda: ridelab.sweep("golden-car", BUMP, {"suspension_c": "1:0:1"}), "LO ≤ HI and STEP > 0"),
        (lambda: ridelab.sweep("golden-car", BUMP, {"suspension_c": [1.0]}, speed_kmh=0), "--speed 0 km/h must be > 0"),
        (
            lambda: ridelab.optimise("golden-car", BUMP, {"suspension_c": (2, 1)}, objective="body_acceleration.rms"),
            "LO must be < HI",
        ),
        (
            lambda: ridelab.optimise("golden-car", BUMP, {"suspension_c": (500, 600)}, objective="no.such", max_iters=1),
            "metric 'no.such' is not one of",
        ),
        (
            lambda: ridelab.calibrate("golden-car", BUMP, {"suspension_c": (0, 600)}, measured={"speed_kmh": [30], "metric": ["body_acceleration.rms"], "value": [1.0]}),
            "must be > 0 (the fit runs in logarithms)",
        ),
        (
            lambda: ridelab.calibrate("golden-car", BUMP, {"suspension_c": (500, 600)}, measured={"speed": [30]}),
            "needs the columns speed_kmh, metric, value",
        ),
        (
            lambda: ridelab.calibrate("golden-car", BUMP, {"suspension_c": (500, 600)}, measured={"speed_kmh": [30], "metric": ["body_acceleration.rms"], "value": [1.0]}, speed_range=(40, 60)),
            "--speed-range 40:60: no measurement in it",
        ),
        (
            lambda: ridelab.calibrate("golden-car", BUMP, {"suspension_c": (500, 600)}, signals=pd.DataFrame({"t_s": [0.0, 0.01, 0.02], "no_such_m_s2": [0.0, 1.0, 0.0]}), speed_kmh=30),
            "column 'no_such_m_s2' is not an output of golden-car",
        ),
        (
            lambda: ridelab.calibrate("golden-car", BUMP, {"suspension_c": (500, 600)}, signals=pd.DataFrame({"t_s": [0.0, 0.01, 0.02], "body_acceleration_m_s2": [0.0, 1.0, 0.0]}), speed_kmh=30, aw_method="exact"),
            "the exact a_w method is for a fit to measured a_w values",
        ),
        (
            lambda: ridelab.optimise("golden-car", BUMP, {"suspension_c": (500, 600)}, objective="body_acceleration.rms", max_iters=1, aw_method="fft"),
            "aw_method 'fft': give 'sections' or 'exact'",
        ),
        (lambda: ridelab.response("golden-car", "Z"), "road_class 'Z': give one of A … H"),
        (lambda: ridelab.response("golden-car", "class:C,seed=2"), "seed shape(s) one generated road"),
    ],
)
def test_bad_input_raises_the_library_message(call, message):
    with pytest.raises(ridelab.RidelabError) as e:
        call()
    assert message in str(e.value)
