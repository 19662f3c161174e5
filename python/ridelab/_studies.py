"""Studies over a model from Python: :func:`sweep`, :func:`optimise`, :func:`calibrate` and the
spectral :func:`response` — the library's studies (``ridelab::study``,
``ridelab::dynamics::spectral``), as ``ridelab sweep|optimise|calibrate|response`` run them.
Names are the command line's flags and JSON fields, units in the names; methods and sources:
``docs/methods.md`` (Nelder–Mead simplex of ``argmin`` for optimisation, Levenberg–Marquardt
of MINPACK for calibration, Newland's stationary random response for the spectral prediction).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import DEFAULT_DT_S, Road, Vehicle, _frame, _list, _ridelab

__all__ = ["CalibrationResult", "OptimiseResult", "calibrate", "optimise", "response", "sweep"]


def _bad(message: str) -> _ridelab.RidelabError:
    """A request error, as the library raises them."""
    e = _ridelab.RidelabError(message)
    e.kind, e.origin, e.line, e.column, e.item = "request", None, None, None, None
    return e


def _vehicle(vehicle: Vehicle | str) -> Vehicle:
    return vehicle if isinstance(vehicle, Vehicle) else Vehicle.load(vehicle)


def _road(road: Road | str) -> Road:
    return road if isinstance(road, Road) else Road.event(road)


def _params(params: Mapping[str, Any], bounds: bool) -> list[tuple[str, Any]]:
    """``{name: spec}`` as ``(name, spec)`` pairs: a string as given (the library parses it as
    the command line's ``--param``), bounds as a tuple, values as given (an array-like)."""
    if not isinstance(params, Mapping) or not params:
        what = "(LO, HI) bounds" if bounds else "values"
        raise _bad(f"params: give a dict of parameter names and their {what}")
    out = []
    for name, spec in params.items():
        if not isinstance(spec, str) and bounds:
            spec = tuple(spec) if isinstance(spec, (Sequence, np.ndarray)) else spec
        out.append((str(name), spec))
    return out


def sweep(
    vehicle: Vehicle | str,
    road: Road | str,
    params: Mapping[str, Any],
    speed_kmh: float | Sequence[float] = 60.0,
    contact: str | Sequence[str] = "point",
    set: str = "auto",
    dt_s: float = DEFAULT_DT_S,
    aw_method: str = "sections",
):
    """Every point of a parameter grid × speeds × contact models, one ride each, in parallel
    (``ridelab sweep``).

    Parameters
    ----------
    vehicle : Vehicle or str
        The vehicle, or a built-in name / model file path.
    road : Road or str
        The road, or an event spec such as ``"half-sine:0.05,1.0"``.
    params : dict
        ``[parameters]`` entry → its values: a sequence of numbers, ``"LO:HI:STEP"`` (LO,
        LO+STEP, … up to HI inclusive) or ``"V1,V2,…"``, in the parameter's SI unit. Several
        entries make a grid (the last varies fastest); ``"a+b"`` sets two entries to one value.
    speed_kmh : float or sequence of float
        Speeds, km/h (> 0).
    contact : str or sequence of str
        Tyre contact models (see :func:`ridelab.ride`).
    set : str
        Parameter set: a name, or ``"auto"`` for the set whose speed range holds each speed.
    dt_s : float
        Simulation step, s.
    aw_method : str
        How each seat's a_w is obtained (``--aw-method``; see :func:`ridelab.ride`):
        ``"sections"`` (as simulated, nothing kept) or ``"exact"`` (the exact frequency-domain
        weighting).

    Returns
    -------
    pandas.DataFrame
        One row per run — the table of ``ridelab sweep --out runs.csv``: one column per
        parameter, ``speed_kmh``, ``contact``, ``set``, then every metric
        (``SEAT.aw_m_s2``, ``SEAT.vdv_m_s175``, ``SEAT.mtvv_m_s2``,
        ``WHEEL.dynamic_force_std_n``, ``WHEEL.dynamic_load_coefficient``, ``OUTPUT.rms``,
        ``OUTPUT.peak``, ``mode1_hz``, …).
    """
    v, r = _vehicle(vehicle), _road(road)
    columns = _ridelab.sweep(
        v._h, r._h, _params(params, False), _list(speed_kmh, float), _list(contact, str), set, float(dt_s), str(aw_method)
    )
    return _frame(columns)


@dataclass(frozen=True)
class OptimiseResult:
    """The result of :func:`optimise`: the fields of ``ridelab optimise --format json``."""

    #: The metric minimised (its mean over the runs).
    objective: str
    #: Its value at the optimum.
    objective_value: float
    #: Parameter → value at the optimum.
    optimum: dict[str, float]
    #: Parameter → start value (the model's, clamped into the bounds).
    start: dict[str, float]
    #: Whether every constraint holds at the optimum.
    feasible: bool
    #: Constraints within 1 % of their limit at the optimum (``"METRIC <= LIMIT"``).
    active_constraints: list[str]
    #: Parameters within 0.1 % of their range from a bound.
    at_bounds: list[str]
    #: Model evaluations (each one ride per speed × contact model).
    evaluations: int
    #: The successive best points: ``evaluation``, one column per parameter, ``objective``,
    #: ``feasible`` (a DataFrame).
    path: Any
    #: Every metric at the optimum: the objective's mean over the runs, the others' largest value.
    metrics: dict[str, float]


def optimise(
    vehicle: Vehicle | str,
    road: Road | str,
    params: Mapping[str, Any],
    objective: str,
    constraints: Sequence[str] | Mapping[str, float] = (),
    speed_kmh: float | Sequence[float] = 60.0,
    contact: str | Sequence[str] = "point",
    set: str = "auto",
    dt_s: float = DEFAULT_DT_S,
    max_iters: int = 300,
    aw_method: str = "sections",
) -> OptimiseResult:
    """Minimise a metric over parameter bounds under upper limits on others (``ridelab
    optimise``): the Nelder–Mead simplex (``argmin``) in the unit box of the bounds, bounds and
    constraints by quadratic penalties. Over several runs (speeds × contact models) the
    objective is the mean of its values and a constrained metric its largest value.

    Parameters
    ----------
    vehicle, road
        As :func:`sweep`.
    params : dict
        ``[parameters]`` entry → bounds ``(LO, HI)`` or ``"LO:HI"`` (LO < HI, SI unit). The
        search starts from the model's values clamped into the bounds.
    objective : str
        The metric minimised, e.g. ``"driver_seat_acceleration.aw_m_s2"`` (see :func:`sweep`
        for the metric names).
    constraints : sequence of str or dict
        ``"METRIC<=LIMIT"`` strings or ``{METRIC: LIMIT}``: upper limits on the metric's largest
        value over the runs.
    speed_kmh, contact, set, dt_s, aw_method
        As :func:`sweep`.
    max_iters : int
        Iteration limit of the simplex.

    Returns
    -------
    OptimiseResult
    """
    v, r = _vehicle(vehicle), _road(road)
    if isinstance(constraints, Mapping):
        constraints = [(str(k), float(x)) for k, x in constraints.items()]
    elif isinstance(constraints, str):
        constraints = [constraints]
    d = _ridelab.optimise(
        v._h,
        r._h,
        _params(params, True),
        str(objective),
        list(constraints),
        _list(speed_kmh, float),
        _list(contact, str),
        set,
        float(dt_s),
        int(max_iters),
        str(aw_method),
    )
    # In the order of the bounds (JSON objects may come back with their keys sorted).
    names = d["parameters"]
    path = _frame(
        [
            {"evaluation": p["evaluation"], **dict(zip(names, p["params"])), "objective": p["objective"],
             "feasible": p["feasible"]}
            for p in d["path"]
        ]
    )
    return OptimiseResult(
        objective=d["objective"],
        objective_value=_float(d["objective_value"]),
        optimum={n: d["optimum"][n] for n in names},
        start={n: d["start"][n] for n in names},
        feasible=d["feasible"],
        active_constraints=d["active_constraints"],
        at_bounds=d["at_bounds"],
        evaluations=d["evaluations"],
        path=path,
        metrics={k: _float(x) for k, x in d["metrics"].items()},
    )


def _float(x: Any) -> float:
    """A number of the JSON-shaped result (None, JSON's null, is NaN)."""
    return float("nan") if x is None else float(x)


@dataclass(frozen=True)
class CalibrationResult:
    """The result of :func:`calibrate`: the fields of ``ridelab calibrate --format json``."""

    #: One row per parameter: ``name``, ``start``, ``fitted``, ``std_error`` (NaN without
    #: degrees of freedom or for an unidentifiable parameter), ``identifiable``, ``at_bound``,
    #: ``bounds`` (``(LO, HI)``).
    parameters: Any
    #: One row per measurement fitted (None for signals): ``speed_kmh``, ``metric``,
    #: ``measured``, ``predicted_start``, ``predicted_fitted``, ``residual`` (prediction −
    #: measurement).
    measurements: Any
    #: Sum of squared (weighted) residuals.
    rss: float
    #: The solver's termination reason.
    termination: str
    #: Model evaluations used.
    evaluations: int
    #: Correlation matrix of the fitted parameters (NaN where undefined).
    correlation: np.ndarray
    #: Singular values of the Jacobian in log-parameters.
    singular_values: np.ndarray
    #: For signals: the alignment, s (measured time t is simulated time t + lag_s); else None.
    lag_s: float | None
    #: For signals: the channels fitted (the record's column names); else None.
    channels: list[str] | None


_PARAMETER_COLUMNS = ["name", "start", "fitted", "std_error", "identifiable", "at_bound", "bounds"]
_MEASUREMENT_COLUMNS = ["speed_kmh", "metric", "measured", "predicted_start", "predicted_fitted", "residual"]


def calibrate(
    vehicle: Vehicle | str,
    road: Road | str,
    params: Mapping[str, Any],
    measured: Any = None,
    signals: Any = None,
    speed_kmh: float | None = None,
    max_lag_s: float = 2.0,
    speed_range: tuple[float, float] | None = None,
    contact: str = "point",
    set: str = "auto",
    dt_s: float = DEFAULT_DT_S,
    aw_method: str = "sections",
) -> CalibrationResult:
    """Fit parameters to measured metrics or time histories by least squares (``ridelab
    calibrate``): Levenberg–Marquardt (MINPACK's algorithm) in the logarithms of the
    parameters, central-difference Jacobian; standard errors and correlations from the
    linearised covariance ``s²·(JᵀJ)⁻¹``, unidentifiable parameters flagged from the Jacobian's
    singular values.

    Parameters
    ----------
    vehicle, road
        As :func:`sweep`.
    params : dict
        ``[parameters]`` entry → bounds ``(LO, HI)`` or ``"LO:HI"`` (0 < LO < HI).
    measured : str, path, pandas.DataFrame or dict, optional
        Measured metrics: a CSV file, or a table with the columns ``speed_kmh``, ``metric`` (a
        metric name as :func:`sweep` lists them), ``value`` and optionally ``sigma`` (its
        standard deviation: weights 1/σ). Each is predicted by the run at its speed.
    signals : str, path or pandas.DataFrame, optional
        Or: measured time histories at ``speed_kmh`` — a CSV file or a table with a time column
        (``t_s``, ``time``, …) and columns named as model outputs (``NAME`` or ``NAME_UNIT``, as
        :meth:`RideResult.time_series` names them), aligned in time within ``max_lag_s`` and
        each weighted by the inverse of its measured r.m.s.
    speed_kmh : float, optional
        Speed of the ``signals`` run, km/h.
    max_lag_s : float
        Largest time offset searched when aligning ``signals``, s.
    speed_range : (float, float), optional
        Fit only the measurements with ``LO ≤ speed_kmh ≤ HI`` (km/h).
    contact : str
        One contact model.
    set, dt_s, aw_method
        As :func:`sweep` (``aw_method`` for measured a_w values).

    Returns
    -------
    CalibrationResult
    """
    v, r = _vehicle(vehicle), _road(road)
    if (measured is None) == (signals is None):
        raise _bad("calibrate: give measured or signals (one of them)")
    measured_path = measured_columns = signals_path = signals_text = None
    if measured is not None:
        if isinstance(measured, (str, os.PathLike)):
            measured_path = os.fspath(measured)
        else:
            items = measured.items() if hasattr(measured, "items") else dict(measured).items()
            measured_columns = {str(k): list(x) for k, x in items}
    else:
        if isinstance(signals, (str, os.PathLike)):
            signals_path = os.fspath(signals)
        else:
            signals_text = _frame(signals).to_csv(index=False)
    rng = None if speed_range is None else (float(speed_range[0]), float(speed_range[1]))
    d = _ridelab.calibrate(
        v._h,
        r._h,
        _params(params, True),
        measured_path,
        measured_columns,
        signals_path,
        signals_text,
        None if speed_kmh is None else float(speed_kmh),
        float(max_lag_s),
        rng,
        contact,
        set,
        float(dt_s),
        str(aw_method),
    )
    parameters = _frame(
        [
            {**{k: p[k] for k in _PARAMETER_COLUMNS}, "std_error": _float(p["std_error"]), "bounds": tuple(p["bounds"])}
            for p in d["parameters"]
        ]
    )
    return CalibrationResult(
        parameters=parameters,
        measurements=_frame(d["measurements"])[_MEASUREMENT_COLUMNS] if "measurements" in d else None,
        rss=float(d["rss"]),
        termination=d["termination"],
        evaluations=d["evaluations"],
        correlation=np.array(d["correlation"], dtype=float).reshape(len(parameters), len(parameters)),
        singular_values=np.array(d["singular_values"], dtype=float),
        lag_s=d.get("lag_s"),
        channels=d.get("channels"),
    )


def response(
    vehicle: Vehicle | str,
    road_class: str = "C",
    speed_kmh: float | Sequence[float] = 60.0,
    set: str = "auto",
):
    """The spectral (frequency-domain) prediction of every output over a random ISO 8608 road
    (``ridelab response``): the stationary random response of the linear model (Newland) to
    the class's geometric-mean Gd(n₀), waviness 2, 0.011–2.83 cycles/m, two wheel paths 1.5 m
    apart with the isotropic coherence (Kamash & Robson 1978). No time simulation.

    Parameters
    ----------
    vehicle : Vehicle or str
        The vehicle, or a built-in name / model file path.
    road_class : str
        ``"A"`` … ``"H"``, or a road spectrum as ``ridelab response --road`` takes it:
        ``"class:C[,waviness=…,track_width=…,n_min=…,n_max=…]"`` or ``"gd_n0:G[,…]"``.
    speed_kmh : float or sequence of float
        Speeds, km/h (> 0).
    set : str
        Parameter set: a name, or ``"auto"`` for the set whose speed range holds each speed.

    Returns
    -------
    pandas.DataFrame
        One row per speed × output: ``speed_kmh``, ``set`` (None for the base parameters),
        ``name``, ``unit``, ``rms`` (in ``unit``), ``aw_m_s2`` (ISO 2631-1 weighted r.m.s. of
        a seat output, NaN for others). ``attrs`` holds the road: ``road``, ``gd_n0_m3``,
        ``waviness``, ``band_cycles_per_m``, ``track_width_m``; and ``linearised``, how the
        linear model holds each nonlinear element of the vehicle (``speed_kmh``, ``element``,
        ``held``; empty for a linear model).
    """
    v = _vehicle(vehicle)
    d = _ridelab.response(v._h, str(road_class), _list(speed_kmh, float), set)
    rows = [
        {"speed_kmh": run["speed_kmh"], "set": run["set"], "name": o["name"], "unit": o["unit"], "rms": o["rms"],
         "aw_m_s2": _float(o["aw_m_s2"])}
        for run in d["runs"]
        for o in run["outputs"]
    ]
    df = _frame(rows)
    df.attrs.update({k: x for k, x in d.items() if k != "runs"})
    # The spectral method is linear: how it held each nonlinear element, per speed.
    df.attrs["linearised"] = [
        {"speed_kmh": run["speed_kmh"], **held} for run in d["runs"] for held in run["linearised"]
    ]
    return df
