"""Type stubs of the extension module `ridelab._ridelab` (pyo3). The documented API is the
package `ridelab`, which wraps these handles; every function here calls the Rust library with
the GIL released."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_DT_S: float
GRIND_DEFAULT_MAX_DEPTH_M: float

class RidelabError(ValueError):
    """Bad input, with the library's message. `kind` is one of model, data, request, numerical,
    output; `origin`, `line`, `column` and `item` say where, when known (else None)."""

    kind: str
    origin: str | None
    line: int | None
    column: str | None
    item: str | None

class VehicleHandle:
    @staticmethod
    def load(reference: str) -> VehicleHandle: ...
    @staticmethod
    def from_toml(text: str) -> VehicleHandle: ...
    @staticmethod
    def restore(kind: str, reference: str, text: str, overrides: list[tuple[str, float]]) -> VehicleHandle: ...
    def state(self) -> tuple[str, str, str, list[tuple[str, float]]]: ...
    def with_params(self, overrides: list[tuple[str, float]]) -> VehicleHandle: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> str: ...
    def parameters(self) -> dict[str, float]: ...
    def sets(self) -> list[dict[str, Any]]: ...
    def layout(self) -> dict[str, Any]: ...
    def modes(self, set: str | None = None) -> dict[str, Any]: ...
    def state_space(self, set: str | None = None) -> dict[str, Any]: ...
    def frequency_response(self, freq_hz: npt.ArrayLike, set: str | None = None) -> npt.NDArray[np.complex128]: ...

class RoadHandle:
    @staticmethod
    def from_file(
        path: str,
        units: str | None = None,
        distance_units: str | None = None,
        resample_m: float | None = None,
        bridge_gaps: bool = False,
        sentinel: float | None = None,
        spacing_m: float | None = None,
    ) -> tuple[RoadHandle, list[str]]: ...
    @staticmethod
    def from_arrays(
        left_m: npt.ArrayLike, right_m: npt.ArrayLike | None = None, spacing_m: float | None = None, start_m: float = 0.0
    ) -> RoadHandle: ...
    @staticmethod
    def from_text(
        text: str,
        units: str | None = None,
        distance_units: str | None = None,
        resample_m: float | None = None,
        bridge_gaps: bool = False,
        sentinel: float | None = None,
        spacing_m: float | None = None,
    ) -> tuple[RoadHandle, list[str]]: ...
    @staticmethod
    def course(path: str) -> RoadHandle: ...
    @staticmethod
    def event(spec: str) -> RoadHandle: ...
    @property
    def is_event(self) -> bool: ...
    @property
    def spec(self) -> str: ...
    def left_m(self) -> npt.NDArray[np.float64]: ...
    def right_m(self) -> npt.NDArray[np.float64] | None: ...
    def spacing_m(self) -> float: ...
    def start_m(self) -> float: ...
    def length_m(self) -> float: ...
    def iri(self, segment_m: float | None = None) -> dict[str, list[float]]: ...
    def iso8608_fit(self) -> list[dict[str, Any]]: ...
    def continuous_iri(self, base_m: float) -> tuple[dict[str, list[float]], float]: ...
    def to_file(self, path: str) -> None: ...
    def grind(
        self, threshold_m_per_km: float, length_m: float, max_depth_m: float, base_m: float, min_length_m: float
    ) -> tuple[RoadHandle, dict[str, list[float]], dict[str, Any]]: ...
    def localized_roughness(
        self, threshold_m_per_km: float, base_m: float, min_length_m: float
    ) -> tuple[dict[str, list[float]], dict[str, Any]]: ...
    def filter(
        self,
        despike_m: float | None,
        spike_width_m: float,
        level: str | None,
        high_pass_m: float | None,
        low_pass_m: float | None,
        order: int,
        moving_average_m: float | None,
    ) -> tuple[RoadHandle, dict[str, list[Any]]]: ...
    def correlation(self, other: RoadHandle, max_offset_m: float) -> dict[str, list[Any]]: ...
    def straightedge(self, tolerance_m: float, length_m: float) -> dict[str, list[Any]]: ...
    def profile_index(
        self,
        segment_m: float,
        wheels_m: list[float],
        blanking_band_m: float,
        min_scallop_height_m: float,
        min_scallop_width_m: float,
    ) -> dict[str, list[Any]]: ...

class RidesHandle:
    def runs(self) -> list[dict[str, Any]]: ...
    @property
    def warnings(self) -> list[str]: ...
    def time_series(self, speed_kmh: float, contact: str) -> dict[str, npt.NDArray[np.float64]]: ...
    def report(self, path: str) -> None: ...

def ride(
    vehicle: VehicleHandle,
    road: RoadHandle,
    speeds_kmh: list[float],
    contacts: list[str],
    set: str,
    dt_s: float,
    segment_m: float | None,
    record: bool,
    linear: bool,
    aw_method: str,
    vehicle_name: str,
    road_name: str,
) -> RidesHandle: ...
def comfort(
    signal: npt.ArrayLike,
    fs_hz: float | None = None,
    time_s: npt.ArrayLike | None = None,
    weighting: str = "wk",
    units: str = "m/s2",
    method: str = "time",
    exposure_s: float | None = None,
    health_factor: float | None = 1.0,
    tau_s: float = 1.0,
) -> dict[str, Any]: ...
def weighting_sos(name: str, fs_hz: float) -> npt.NDArray[np.float64]: ...
def iri(
    profile_m: npt.ArrayLike, spacing_m: float, segment_m: float | None = None, start_m: float = 0.0
) -> dict[str, list[float]]: ...
def models() -> list[tuple[str, str]]: ...

class BatchHandle:
    def __init__(
        self,
        manifest: str,
        out: str,
        vehicles: list[str] = ...,
        speeds_kmh: list[float] = ...,
        contacts: list[str] = ...,
        segment_m: float | None = None,
    ) -> None: ...
    @property
    def out(self) -> str: ...
    def __reduce__(self) -> tuple[type, tuple[Any, ...]]: ...
    def __len__(self) -> int: ...
    def job_names(self) -> list[str]: ...
    def prepare(self) -> list[str]: ...
    def is_finished(self, index: int, key: str) -> bool: ...
    def run_job(self, index: int, key: str) -> None: ...
    def assemble(self, keys: list[str], ran: int) -> dict[str, Any]: ...
    def run(self) -> dict[str, Any]: ...

def sweep(
    vehicle: VehicleHandle,
    road: RoadHandle,
    params: list[tuple[str, Any]],
    speeds_kmh: list[float],
    contacts: list[str],
    set: str,
    dt_s: float,
    aw_method: str,
) -> dict[str, list[Any]]: ...
def optimise(
    vehicle: VehicleHandle,
    road: RoadHandle,
    params: list[tuple[str, Any]],
    objective: str,
    constraints: list[str | tuple[str, float]],
    speeds_kmh: list[float],
    contacts: list[str],
    set: str,
    dt_s: float,
    max_iters: int,
    aw_method: str,
) -> dict[str, Any]: ...
def calibrate(
    vehicle: VehicleHandle,
    road: RoadHandle,
    params: list[tuple[str, Any]],
    measured_path: str | None,
    measured_columns: dict[str, list[Any]] | None,
    signals_path: str | None,
    signals_text: str | None,
    speed_kmh: float | None,
    max_lag_s: float,
    speed_range: tuple[float, float] | None,
    contact: str,
    set: str,
    dt_s: float,
    aw_method: str,
) -> dict[str, Any]: ...
def stream_iri(
    path: str,
    segment_m: float,
    units: str | None = None,
    distance_units: str | None = None,
    sentinel: float | None = None,
) -> tuple[dict[str, list[float]], dict[str, list[float]], list[str]]: ...
def response(vehicle: VehicleHandle, road: str, speeds_kmh: list[float], set: str) -> dict[str, Any]: ...
