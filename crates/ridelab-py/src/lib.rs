//! `ridelab._ridelab`: the Python extension of ridelab (pyo3). It computes nothing itself: every
//! function converts its arguments, calls the library with the GIL released
//! ([`Python::detach`]) and converts the result (numpy arrays owned by Python, plain Python
//! objects from the library's serde serialisation). The package `python/ridelab` wraps these
//! handles in the documented API (DataFrames, docstrings, pickling).

mod batch;
mod studies;

use numpy::ndarray::{Array2, Array3};
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use ridelab::comfort::record::{AccelUnit, Timing, parse_csv};
use ridelab::comfort::{self, DigitalWeighting, WeightingMethod, WeightingName};
use ridelab::dynamics::{StateSpace, freqresp, modal_analysis};
use ridelab::error::Origin;
use ridelab::nalgebra::DMatrix;
use ridelab::ride::{self, Plan, Record, Ride, SetRule};
use ridelab::road::contact::Contact;
use ridelab::road::filter::{Band, Butterworth, FilterChain, Level, SpikeRule};
use ridelab::road::read::{LengthUnit, OptionSpelling, ReadOptions, read_profile};
use ridelab::road::source::RoadSource;
use ridelab::road::{Event, Profile};
use ridelab::roughness::{continuous, correlate, grind, iri, iso8608, profilograph, straightedge};
use ridelab::vehicle::validate::ModelDoc;
use ridelab::vehicle::{SetChoice, Vehicle};
use ridelab::{DataError, Error, ModelError};

create_exception!(
    _ridelab,
    RidelabError,
    PyValueError,
    "Bad input: a model, file, array or request ridelab cannot use as given. The message is the \
     library's (file, item, line, reason); `.kind` is one of model, data, request, numerical, output; \
     `.origin`, `.line`, `.column` and `.item` say where, when known (else None)."
);

/// The Python exception of a library error: `OSError` (with its errno) for I/O, `RidelabError`
/// for everything else, with where it is as attributes.
fn to_py(e: Error) -> PyErr {
    Python::attach(|py| {
        let msg = e.to_string();
        let (kind, origin, line, column, item) = match &e {
            Error::Io { source, .. } => {
                return match source.raw_os_error() {
                    Some(errno) => PyOSError::new_err((errno, msg)),
                    None => PyOSError::new_err((errno_of(source.kind()), msg)),
                };
            }
            Error::Model(ModelError::Parse { origin, .. }) => ("model", Some(origin_str(origin)), None, None, None),
            Error::Model(ModelError::Invalid { origin, item, .. }) => {
                ("model", Some(origin_str(origin)), None, None, Some(item.clone()))
            }
            Error::Data(DataError {
                origin, line, column, ..
            }) => ("data", origin.clone(), *line, column.clone(), None),
            Error::InvalidRequest(_) => ("request", None, None, None, None),
            Error::Numerical(_) => ("numerical", None, None, None, None),
            _ => ("output", None, None, None, None),
        };
        let err = RidelabError::new_err(msg);
        let v = err.value(py);
        let set = || -> PyResult<()> {
            v.setattr("kind", kind)?;
            v.setattr("origin", origin)?;
            v.setattr("line", line)?;
            v.setattr("column", column)?;
            v.setattr("item", item)?;
            Ok(())
        };
        match set() {
            Ok(()) => err,
            Err(e) => e,
        }
    })
}

fn origin_str(o: &Origin) -> String {
    match o {
        Origin::File(p) => p.clone(),
        other => other.to_string(),
    }
}

/// errno of an I/O error without an OS code (Python then picks the `OSError` subclass).
fn errno_of(kind: std::io::ErrorKind) -> i32 {
    use std::io::ErrorKind as K;
    match kind {
        K::NotFound => 2,
        K::PermissionDenied => 13,
        K::AlreadyExists => 17,
        K::NotADirectory => 20,
        K::IsADirectory => 21,
        K::InvalidInput => 22,
        K::ReadOnlyFilesystem => 30,
        _ => 5,
    }
}

fn bad(msg: impl Into<String>) -> PyErr {
    to_py(Error::InvalidRequest(msg.into()))
}

fn model_err(e: ModelError) -> PyErr {
    to_py(Error::Model(e))
}

/// A 1-D float64 copy of any real-number array-like; refuses other dtypes, other shapes, empty
/// arrays and non-finite values, naming the argument.
fn array_arg(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| bad(format!("{name}: not an array of numbers ({e})")))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(bad(format!(
            "{name}: dtype {} is not a real number type; give float64-convertible values",
            dtype.str()?
        )));
    }
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim != 1 {
        return Err(bad(format!(
            "{name}: a 1-D array is needed, got {ndim}-D of shape {}",
            arr.getattr("shape")?.str()?
        )));
    }
    let arr = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let ro: PyReadonlyArray1<'_, f64> = arr.extract()?;
    let v = ro.as_slice().map_err(|e| bad(format!("{name}: {e}")))?.to_vec();
    if v.is_empty() {
        return Err(bad(format!("{name}: the array is empty")));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(bad(format!("{name}: element {i} is {} (not finite)", v[i])));
    }
    Ok(v)
}

/// A JSON value as the Python object `json.loads` would give.
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        V::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        V::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn serialise<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value).map_err(|e| to_py(Error::output("Python object", e)))?;
    json_to_py(py, &v)
}

fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    PyArray2::from_owned_array(py, a)
}

fn set_choice(set: Option<&str>) -> SetChoice {
    set.map_or(SetChoice::Base, |s| SetChoice::Named(s.to_string()))
}

/// Where a model came from, to rebuild it in another process (pickling).
#[derive(Clone)]
enum Source {
    BuiltIn(String),
    File(String, String),
    Text(String),
}

/// A vehicle model: the parsed document with its parameter overrides applied (base values and
/// every set, as [`ModelDoc::resolve_with`] applies them after the set).
#[pyclass(module = "ridelab._ridelab", frozen)]
struct VehicleHandle {
    source: Source,
    overrides: Vec<(String, f64)>,
    doc: ModelDoc,
}

impl VehicleHandle {
    fn build(source: Source, overrides: Vec<(String, f64)>) -> PyResult<Self> {
        let doc = match &source {
            Source::BuiltIn(name) => ridelab::vehicle::load(name),
            Source::File(path, text) => ModelDoc::parse(text, Origin::File(path.clone())),
            Source::Text(text) => ModelDoc::parse(text, Origin::Text),
        }
        .map_err(model_err)?;
        // The library checks the names and values (unknown parameter, not finite).
        doc.resolve_with(&SetChoice::Base, &overrides).map_err(model_err)?;
        let mut doc = doc;
        for (keys, v) in &overrides {
            for k in keys.split('+').map(str::trim) {
                doc.file.parameters.insert(k.to_string(), *v);
                for s in &mut doc.file.sets {
                    if let Some(slot) = s.values.get_mut(k) {
                        *slot = *v;
                    }
                }
            }
        }
        Ok(VehicleHandle { source, overrides, doc })
    }

    fn resolve(&self, set: Option<&str>) -> PyResult<Vehicle> {
        self.doc.resolve(&set_choice(set)).map_err(model_err)
    }
}

#[pymethods]
impl VehicleHandle {
    #[staticmethod]
    fn load(py: Python<'_>, reference: &str) -> PyResult<Self> {
        let doc = py.detach(|| ridelab::vehicle::load(reference)).map_err(model_err)?;
        let source = match &doc.origin {
            Origin::BuiltIn(name) => Source::BuiltIn(name.clone()),
            _ => Source::File(
                reference.to_string(),
                std::fs::read_to_string(reference).map_err(|e| to_py(Error::io(reference, e)))?,
            ),
        };
        Ok(VehicleHandle {
            source,
            overrides: Vec::new(),
            doc,
        })
    }

    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Self::build(Source::Text(text.to_string()), Vec::new())
    }

    /// `(kind, reference, text, overrides)`: what [`VehicleHandle::restore`] rebuilds it from.
    fn state(&self) -> (String, String, String, Vec<(String, f64)>) {
        let (kind, reference, text) = match &self.source {
            Source::BuiltIn(n) => ("builtin", n.clone(), String::new()),
            Source::File(p, t) => ("file", p.clone(), t.clone()),
            Source::Text(t) => ("text", String::new(), t.clone()),
        };
        (kind.into(), reference, text, self.overrides.clone())
    }

    #[staticmethod]
    fn restore(kind: &str, reference: String, text: String, overrides: Vec<(String, f64)>) -> PyResult<Self> {
        let source = match kind {
            "builtin" => Source::BuiltIn(reference),
            "file" => Source::File(reference, text),
            _ => Source::Text(text),
        };
        Self::build(source, overrides)
    }

    fn with_params(&self, overrides: Vec<(String, f64)>) -> PyResult<Self> {
        let mut all = self.overrides.clone();
        all.extend(overrides);
        Self::build(self.source.clone(), all)
    }

    #[getter]
    fn name(&self) -> &str {
        self.doc.name()
    }

    #[getter]
    fn description(&self) -> &str {
        &self.doc.file.model.description
    }

    #[getter]
    fn source(&self) -> &str {
        &self.doc.file.model.source
    }

    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.doc.file.parameters {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    fn sets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for s in self.doc.sets() {
            let d = PyDict::new(py);
            d.set_item("name", &s.name)?;
            d.set_item("description", &s.description)?;
            d.set_item("speed_kmh", s.speed_kmh.map(|r| (r[0], r[1])))?;
            let values = PyDict::new(py);
            for (k, v) in &s.values {
                values.set_item(k, v)?;
            }
            d.set_item("values", values)?;
            l.append(d)?;
        }
        Ok(l)
    }

    /// Names of the outputs, wheels and DOFs of the model (base parameters).
    fn layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let v = self.resolve(None)?;
        let d = PyDict::new(py);
        d.set_item("outputs", v.outputs.iter().map(|o| o.name.clone()).collect::<Vec<_>>())?;
        d.set_item("output_units", v.outputs.iter().map(|o| o.unit(&v)).collect::<Vec<_>>())?;
        d.set_item("wheels", v.wheels.iter().map(|w| w.name.clone()).collect::<Vec<_>>())?;
        d.set_item("dofs", v.dofs.iter().map(|x| x.name.clone()).collect::<Vec<_>>())?;
        d.set_item("wheelbase_m", v.wheelbase_m())?;
        d.set_item("total_mass_kg", v.total_mass_kg())?;
        Ok(d)
    }

    /// The modes as columns (the keys of `ridelab modes --format json`) and the eigenvalues.
    #[pyo3(signature = (set=None))]
    fn modes<'py>(&self, py: Python<'py>, set: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let v = self.resolve(set)?;
        let (asm, modal) = py
            .detach(|| -> Result<_, Error> {
                let asm = v.assemble()?;
                let ss = StateSpace::from_assembly(&asm)?;
                let modal = modal_analysis(&asm, &ss)?;
                Ok((asm, modal))
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        let m = &modal.modes;
        d.set_item("mode", (1..=m.len()).collect::<Vec<_>>())?;
        d.set_item("undamped_hz", m.iter().map(|x| x.undamped_hz).collect::<Vec<_>>())?;
        d.set_item("damped_hz", m.iter().map(|x| x.damped_hz).collect::<Vec<_>>())?;
        d.set_item("damping_ratio", m.iter().map(|x| x.damping_ratio).collect::<Vec<_>>())?;
        d.set_item("overdamped", m.iter().map(|x| x.overdamped).collect::<Vec<_>>())?;
        d.set_item(
            "dominant_dof",
            m.iter().map(|x| x.dominant_dof.clone()).collect::<Vec<_>>(),
        )?;
        d.set_item(
            "dominant_energy_share",
            m.iter().map(|x| x.dominant_share).collect::<Vec<_>>(),
        )?;
        d.set_item("match_mac", m.iter().map(|x| x.match_mac).collect::<Vec<_>>())?;
        let shapes = PyList::empty(py);
        for x in m {
            let s = PyDict::new(py);
            for (n, c) in asm.dof_names.iter().zip(&x.shape) {
                s.set_item(n, c)?;
            }
            shapes.append(s)?;
        }
        d.set_item("shape", shapes)?;
        let eig: Vec<num_complex::Complex64> = modal.eigenvalues.clone();
        d.set_item("eigenvalues_rad_s", PyArray1::from_vec(py, eig))?;
        Ok(d)
    }

    #[pyo3(signature = (set=None))]
    fn state_space<'py>(&self, py: Python<'py>, set: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let v = self.resolve(set)?;
        let ss = py.detach(|| StateSpace::from_assembly(&v.assemble()?)).map_err(to_py)?;
        let d = PyDict::new(py);
        for (k, m) in [
            ("a", &ss.a),
            ("b0", &ss.b0),
            ("b1", &ss.b1),
            ("c", &ss.c),
            ("d0", &ss.d0),
            ("d1", &ss.d1),
        ] {
            d.set_item(k, matrix(py, m))?;
        }
        d.set_item("states", ss.state_names.clone())?;
        d.set_item("inputs", v.wheels.iter().map(|w| w.name.clone()).collect::<Vec<_>>())?;
        d.set_item("outputs", ss.output_names.clone())?;
        d.set_item("wheel_x_m", v.wheels.iter().map(|w| w.x_m).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// `H(j2πf)`: frequencies × outputs × wheels.
    #[pyo3(signature = (freq_hz, set=None))]
    fn frequency_response<'py>(
        &self,
        py: Python<'py>,
        freq_hz: &Bound<'py, PyAny>,
        set: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray3<num_complex::Complex64>>> {
        let f = array_arg(py, freq_hz, "freq_hz")?;
        let v = self.resolve(set)?;
        let h = py
            .detach(|| -> Result<_, Error> {
                let ss = StateSpace::from_assembly(&v.assemble()?)?;
                f.iter().map(|&fi| freqresp(&ss, fi)).collect::<Result<Vec<_>, _>>()
            })
            .map_err(to_py)?;
        let (no, nw) = h.first().map_or((0, 0), |m| (m.nrows(), m.ncols()));
        let a = Array3::from_shape_fn((h.len(), no, nw), |(k, i, j)| h[k][(i, j)]);
        Ok(PyArray3::from_owned_array(py, a))
    }
}

/// A road: a profile, or an event laid out per vehicle and speed when ridden.
#[pyclass(module = "ridelab._ridelab", frozen)]
struct RoadHandle {
    road: ride::Road,
    /// The event as given (for pickling and messages).
    spec: String,
}

impl RoadHandle {
    fn profile(&self) -> PyResult<&Profile> {
        match &self.road {
            ride::Road::Profile(p) => Ok(p),
            ride::Road::Event(_) => Err(bad(format!(
                "event '{}': an event road has no profile of its own (it is laid out per vehicle and speed when \
                 ridden)",
                self.spec
            ))),
        }
    }

    fn of(p: Profile) -> Self {
        RoadHandle {
            road: ride::Road::Profile(p),
            spec: String::new(),
        }
    }
}

/// The reading options of `Road.from_file` and `Road.from_text`, checked as a manifest's.
fn read_options(
    units: Option<&str>,
    distance_units: Option<&str>,
    resample_m: Option<f64>,
    bridge_gaps: bool,
    sentinel: Option<f64>,
    spacing_m: Option<f64>,
) -> PyResult<ReadOptions> {
    let opt = ReadOptions {
        unit: length_unit("units", units)?,
        distance_unit: length_unit("distance_units", distance_units)?,
        resample_m,
        bridge_gaps,
        sentinel,
        spacing_m,
    };
    opt.check(OptionSpelling::Manifest).map_err(to_py)?;
    Ok(opt)
}

fn length_unit(option: &str, u: Option<&str>) -> PyResult<Option<LengthUnit>> {
    LengthUnit::from_option(option, u).map_err(to_py)
}

/// Roughness rows as columns named as `ridelab road iri --format json`.
fn roughness_columns<'py>(py: Python<'py>, rows: &[iri::Roughness], two: bool) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("start_m", rows.iter().map(|r| r.start_m).collect::<Vec<_>>())?;
    d.set_item("end_m", rows.iter().map(|r| r.end_m).collect::<Vec<_>>())?;
    if two {
        d.set_item(
            "iri_left_m_per_km",
            rows.iter().map(|r| r.iri_left_m_per_km).collect::<Vec<_>>(),
        )?;
        d.set_item(
            "iri_right_m_per_km",
            rows.iter().map(|r| r.iri_right_m_per_km).collect::<Vec<_>>(),
        )?;
    } else {
        d.set_item(
            "iri_m_per_km",
            rows.iter().map(|r| r.iri_left_m_per_km).collect::<Vec<_>>(),
        )?;
    }
    d.set_item("mri_m_per_km", rows.iter().map(|r| r.mri_m_per_km).collect::<Vec<_>>())?;
    d.set_item("hri_m_per_km", rows.iter().map(|r| r.hri_m_per_km).collect::<Vec<_>>())?;
    d.set_item("rn", rows.iter().map(|r| r.rn).collect::<Vec<_>>())?;
    Ok(d)
}

fn roughness_of<'py>(py: Python<'py>, p: &Profile, segment_m: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
    let seg = segment_m.unwrap_or(p.length_m());
    let (segments, overall) = py.detach(|| iri::roughness(p, seg)).map_err(to_py)?;
    let rows = if segment_m.is_some() { segments } else { vec![overall] };
    roughness_columns(py, &rows, p.right_m.is_some())
}

#[pymethods]
impl RoadHandle {
    #[staticmethod]
    #[pyo3(signature = (path, units=None, distance_units=None, resample_m=None, bridge_gaps=false, sentinel=None, spacing_m=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_file(
        py: Python<'_>,
        path: &str,
        units: Option<&str>,
        distance_units: Option<&str>,
        resample_m: Option<f64>,
        bridge_gaps: bool,
        sentinel: Option<f64>,
        spacing_m: Option<f64>,
    ) -> PyResult<(Self, Vec<String>)> {
        let opt = read_options(units, distance_units, resample_m, bridge_gaps, sentinel, spacing_m)?;
        let (p, report) = py.detach(|| read_profile(path, &opt)).map_err(to_py)?;
        Ok((Self::of(p), report.warnings))
    }

    #[staticmethod]
    #[pyo3(signature = (left_m, right_m=None, spacing_m=None, start_m=0.0))]
    fn from_arrays(
        py: Python<'_>,
        left_m: &Bound<'_, PyAny>,
        right_m: Option<&Bound<'_, PyAny>>,
        spacing_m: Option<f64>,
        start_m: f64,
    ) -> PyResult<Self> {
        let spacing = spacing_m.ok_or_else(|| bad("spacing_m: give the spacing of the profile points, m"))?;
        let left = array_arg(py, left_m, "left_m")?;
        let p = match right_m {
            None => Profile::single(start_m, spacing, left),
            Some(r) => Profile::pair(start_m, spacing, left, array_arg(py, r, "right_m")?),
        }
        .map_err(to_py)?;
        Ok(Self::of(p))
    }

    /// A road from its text ([`RoadSource::parse`]: `class:C[,…]`, `gd_n0:G[,…]`, a course or
    /// a profile file read with the options) and what the reader warned about.
    #[staticmethod]
    #[pyo3(signature = (text, units=None, distance_units=None, resample_m=None, bridge_gaps=false, sentinel=None, spacing_m=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_text(
        py: Python<'_>,
        text: &str,
        units: Option<&str>,
        distance_units: Option<&str>,
        resample_m: Option<f64>,
        bridge_gaps: bool,
        sentinel: Option<f64>,
        spacing_m: Option<f64>,
    ) -> PyResult<(Self, Vec<String>)> {
        let opt = read_options(units, distance_units, resample_m, bridge_gaps, sentinel, spacing_m)?;
        let source = RoadSource::parse(text).map_err(to_py)?;
        let (p, report) = py.detach(|| source.load(&opt)).map_err(to_py)?;
        Ok((Self::of(p), report.map(|r| r.warnings).unwrap_or_default()))
    }

    #[staticmethod]
    fn course(py: Python<'_>, path: &str) -> PyResult<Self> {
        let p = py.detach(|| ridelab::road::course::read_course(path)).map_err(to_py)?;
        Ok(Self::of(p))
    }

    #[staticmethod]
    fn event(spec: &str) -> PyResult<Self> {
        let e = Event::parse(spec).map_err(to_py)?;
        Ok(RoadHandle {
            road: ride::Road::Event(e),
            spec: spec.to_string(),
        })
    }

    #[getter]
    fn is_event(&self) -> bool {
        matches!(self.road, ride::Road::Event(_))
    }

    #[getter]
    fn spec(&self) -> &str {
        &self.spec
    }

    fn left_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, &self.profile()?.left_m))
    }

    fn right_m<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        Ok(self.profile()?.right_m.as_ref().map(|r| PyArray1::from_slice(py, r)))
    }

    fn spacing_m(&self) -> PyResult<f64> {
        Ok(self.profile()?.spacing_m)
    }

    fn start_m(&self) -> PyResult<f64> {
        Ok(self.profile()?.start_m)
    }

    fn length_m(&self) -> PyResult<f64> {
        Ok(self.profile()?.length_m())
    }

    #[pyo3(signature = (segment_m=None))]
    fn iri<'py>(&self, py: Python<'py>, segment_m: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
        roughness_of(py, self.profile()?, segment_m)
    }

    /// The continuous IRI over `base_m` ([`continuous::continuous_iri`]): columns `distance_m`,
    /// `iri_<path>_m_per_km` per wheel path and `mri_m_per_km` of two, as
    /// `ridelab road localized --series` writes them, and the base used.
    fn continuous_iri<'py>(&self, py: Python<'py>, base_m: f64) -> PyResult<(Bound<'py, PyDict>, f64)> {
        let p = self.profile()?;
        let c = py.detach(|| continuous::continuous_iri(p, base_m)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("distance_m", (0..c.len()).map(|i| c.centre_m(i)).collect::<Vec<_>>())?;
        for (name, values) in &c.tracks {
            d.set_item(format!("iri_{name}_m_per_km"), values)?;
        }
        if let Some(mri) = &c.mri_m_per_km {
            d.set_item("mri_m_per_km", mri)?;
        }
        Ok((d, c.base_m))
    }

    /// Writes the profile to `path`, by its extension as `ridelab road generate -o` does: text
    /// ERD for `.erd`, Parquet for `.parquet`, else CSV ([`ridelab::road::read::to_bytes_for`]),
    /// replacing the file only once it is whole.
    fn to_file(&self, py: Python<'_>, path: &str) -> PyResult<()> {
        let p = self.profile()?;
        py.detach(|| {
            let bytes = ridelab::road::read::to_bytes_for(path, p)?;
            ridelab::report::write_output(std::path::Path::new(path), &bytes)
        })
        .map_err(to_py)
    }

    /// Grinding what-if ([`grind::grind_and_assess`]) of the localized-roughness features above
    /// `threshold_m_per_km` over `base_m`: the ground road, the stretches' columns, and the
    /// roughness before and after with the features left.
    #[allow(clippy::type_complexity)]
    fn grind<'py>(
        &self,
        py: Python<'py>,
        threshold_m_per_km: f64,
        length_m: f64,
        max_depth_m: f64,
        base_m: f64,
        min_length_m: f64,
    ) -> PyResult<(Self, Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let p = self.profile()?;
        let grinder = grind::Grinder { length_m, max_depth_m };
        let g = py
            .detach(|| {
                let c = continuous::continuous_iri(p, base_m)?;
                let found = continuous::localized_roughness(&c, c.index_m_per_km(), threshold_m_per_km, min_length_m)?;
                grind::grind_and_assess(p, &found, c.base_m, &grinder)
            })
            .map_err(to_py)?;
        let s = &g.ground.stretches;
        let d = PyDict::new(py);
        d.set_item("from_m", s.iter().map(|x| x.from_m).collect::<Vec<_>>())?;
        d.set_item("to_m", s.iter().map(|x| x.to_m).collect::<Vec<_>>())?;
        d.set_item("max_cut_m", s.iter().map(|x| x.max_cut_m).collect::<Vec<_>>())?;
        d.set_item("cut_length_m", s.iter().map(|x| x.cut_length_m).collect::<Vec<_>>())?;
        let two = p.right_m.is_some();
        let info = PyDict::new(py);
        info.set_item("length_m", length_m)?;
        info.set_item("max_depth_m", max_depth_m)?;
        info.set_item("before", roughness_columns(py, std::slice::from_ref(&g.before), two)?)?;
        info.set_item("after", roughness_columns(py, std::slice::from_ref(&g.after), two)?)?;
        info.set_item("features_after", g.left.features.len())?;
        info.set_item("total_length_after_m", g.left.total_length_m)?;
        Ok((Self::of(g.ground.profile), d, info))
    }

    /// Localized roughness ([`continuous::localized_roughness`]) of the continuous MRI (IRI of one
    /// path) over `base_m`: the features' columns, and the search's totals.
    fn localized_roughness<'py>(
        &self,
        py: Python<'py>,
        threshold_m_per_km: f64,
        base_m: f64,
        min_length_m: f64,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let p = self.profile()?;
        let (c, found) = py
            .detach(|| {
                let c = continuous::continuous_iri(p, base_m)?;
                let found = continuous::localized_roughness(&c, c.index_m_per_km(), threshold_m_per_km, min_length_m)?;
                Ok::<_, ridelab::Error>((c, found))
            })
            .map_err(to_py)?;
        let f = &found.features;
        let d = PyDict::new(py);
        d.set_item("start_m", f.iter().map(|x| x.start_m).collect::<Vec<_>>())?;
        d.set_item("end_m", f.iter().map(|x| x.end_m).collect::<Vec<_>>())?;
        d.set_item("length_m", f.iter().map(|x| x.length_m).collect::<Vec<_>>())?;
        d.set_item("peak_m_per_km", f.iter().map(|x| x.peak_m_per_km).collect::<Vec<_>>())?;
        d.set_item("peak_at_m", f.iter().map(|x| x.peak_at_m).collect::<Vec<_>>())?;
        let totals = PyDict::new(py);
        totals.set_item("base_m", c.base_m)?;
        totals.set_item("index", if c.mri_m_per_km.is_some() { "mri" } else { "iri" })?;
        totals.set_item("threshold_m_per_km", found.threshold_m_per_km)?;
        totals.set_item("min_length_m", found.min_length_m)?;
        totals.set_item("dropped_short", found.dropped_short)?;
        totals.set_item("total_length_m", found.total_length_m)?;
        totals.set_item("windows", c.len())?;
        Ok((d, totals))
    }

    /// The profile through the filter chain ([`FilterChain`]): the filtered road and the spikes'
    /// columns (`path`, `start_m`, `end_m`, `samples`, `height_m`, `removed`).
    #[pyo3(signature = (despike_m, spike_width_m, level, high_pass_m, low_pass_m, order, moving_average_m))]
    #[allow(clippy::too_many_arguments)]
    fn filter<'py>(
        &self,
        py: Python<'py>,
        despike_m: Option<f64>,
        spike_width_m: f64,
        level: Option<&str>,
        high_pass_m: Option<f64>,
        low_pass_m: Option<f64>,
        order: usize,
        moving_average_m: Option<f64>,
    ) -> PyResult<(Self, Bound<'py, PyDict>)> {
        let p = self.profile()?;
        let chain = FilterChain {
            despike: despike_m.map(|height_m| SpikeRule {
                height_m,
                max_width_m: spike_width_m,
            }),
            level: level.map(Level::parse).transpose().map_err(to_py)?,
            butterworth: Band::from_cutoffs(high_pass_m, low_pass_m).map(|band| Butterworth { order, band }),
            moving_average_m,
        };
        if chain.is_empty() {
            return Err(bad(
                "give at least one filter: despike_m, level, high_pass_m, low_pass_m or moving_average_m",
            ));
        }
        let f = py.detach(|| chain.apply(p)).map_err(to_py)?;
        let all: Vec<_> = f
            .spikes
            .iter()
            .flat_map(|(path, s)| s.iter().map(move |s| (*path, s)))
            .collect();
        let d = PyDict::new(py);
        d.set_item("path", all.iter().map(|(p, _)| *p).collect::<Vec<_>>())?;
        d.set_item("start_m", all.iter().map(|(_, s)| s.start_m).collect::<Vec<_>>())?;
        d.set_item("end_m", all.iter().map(|(_, s)| s.end_m).collect::<Vec<_>>())?;
        d.set_item("samples", all.iter().map(|(_, s)| s.samples).collect::<Vec<_>>())?;
        d.set_item("height_m", all.iter().map(|(_, s)| s.height_m).collect::<Vec<_>>())?;
        d.set_item("removed", all.iter().map(|(_, s)| s.removed).collect::<Vec<_>>())?;
        Ok((Self::of(f.profile), d))
    }

    /// Profiler cross-correlation with another run ([`correlate::profiles`]): per wheel path
    /// the correlation, the offset and the overlap.
    fn correlation<'py>(&self, py: Python<'py>, other: &RoadHandle, max_offset_m: f64) -> PyResult<Bound<'py, PyDict>> {
        let (a, b) = (self.profile()?, other.profile()?);
        let rows = py.detach(|| correlate::profiles(a, b, max_offset_m)).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("path", rows.iter().map(|(p, _)| *p).collect::<Vec<_>>())?;
        d.set_item(
            "correlation",
            rows.iter().map(|(_, g)| g.correlation).collect::<Vec<_>>(),
        )?;
        d.set_item("offset_m", rows.iter().map(|(_, g)| g.offset_m).collect::<Vec<_>>())?;
        d.set_item("overlap_m", rows.iter().map(|(_, g)| g.overlap_m).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// The straightedge ([`straightedge`]): one row per stretch over the tolerance, per path.
    fn straightedge<'py>(&self, py: Python<'py>, tolerance_m: f64, length_m: f64) -> PyResult<Bound<'py, PyDict>> {
        let p = self.profile()?;
        let rows = py
            .detach(|| {
                let mut rows = Vec::new();
                for (name, t) in p.tracks() {
                    let d = straightedge::deviations(t, p.start_m, p.spacing_m, length_m)?;
                    for e in straightedge::exceedances(&d, tolerance_m)? {
                        rows.push((name, e));
                    }
                }
                Ok::<_, ridelab::Error>(rows)
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("path", rows.iter().map(|(n, _)| *n).collect::<Vec<_>>())?;
        d.set_item("from_m", rows.iter().map(|(_, e)| e.from_m).collect::<Vec<_>>())?;
        d.set_item("to_m", rows.iter().map(|(_, e)| e.to_m).collect::<Vec<_>>())?;
        d.set_item("gap_m", rows.iter().map(|(_, e)| e.gap_m).collect::<Vec<_>>())?;
        d.set_item("at_m", rows.iter().map(|(_, e)| e.at_m).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// The profilograph's Profile Index ([`profilograph`]): one row per segment, per path.
    #[pyo3(signature = (segment_m, wheels_m, blanking_band_m, min_scallop_height_m, min_scallop_width_m))]
    fn profile_index<'py>(
        &self,
        py: Python<'py>,
        segment_m: f64,
        wheels_m: Vec<f64>,
        blanking_band_m: f64,
        min_scallop_height_m: f64,
        min_scallop_width_m: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = self.profile()?;
        let device = profilograph::Profilograph {
            support_offsets_m: wheels_m,
        };
        let rule = profilograph::PiRule {
            blanking_band_m,
            min_scallop_height_m,
            min_scallop_width_m,
        };
        let rows = py
            .detach(|| {
                let mut rows = Vec::new();
                for (name, t) in p.tracks() {
                    let (first, trace) = device.trace(t, p.spacing_m)?;
                    for s in profilograph::profile_index(&trace, p.distance_m(first), p.spacing_m, segment_m, &rule)? {
                        rows.push((name, s));
                    }
                }
                Ok::<_, ridelab::Error>(rows)
            })
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("path", rows.iter().map(|(n, _)| *n).collect::<Vec<_>>())?;
        d.set_item("start_m", rows.iter().map(|(_, s)| s.start_m).collect::<Vec<_>>())?;
        d.set_item("end_m", rows.iter().map(|(_, s)| s.end_m).collect::<Vec<_>>())?;
        d.set_item(
            "pi_mm_per_km",
            rows.iter().map(|(_, s)| s.pi_mm_per_km).collect::<Vec<_>>(),
        )?;
        d.set_item(
            "scallops",
            rows.iter()
                .map(|(_, s)| s.scallops.iter().filter(|c| c.counted).count())
                .collect::<Vec<_>>(),
        )?;
        Ok(d)
    }

    /// One row per wheel path: the free-waviness and w = 2 fits and the class.
    fn iso8608_fit<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let p = self.profile()?;
        let fits = py.detach(|| iso8608::fit_profile(p)).map_err(to_py)?;
        let l = PyList::empty(py);
        for (track, f) in fits {
            let d = PyDict::new(py);
            d.set_item("track", track)?;
            d.set_item("gd_n0_m3", f.gd_n0_m3)?;
            d.set_item("waviness", f.waviness)?;
            d.set_item("gd_n0_w2_m3", f.gd_n0_w2_m3)?;
            d.set_item("class", f.class.to_string())?;
            d.set_item("fit_from_cycles_per_m", f.range.0)?;
            d.set_item("fit_to_cycles_per_m", f.range.1)?;
            l.append(d)?;
        }
        Ok(l)
    }
}

/// The rides of one [`ride`] call, and what their report needs.
#[pyclass(module = "ridelab._ridelab", frozen)]
struct RidesHandle {
    rides: Vec<Ride>,
    vehicle_name: String,
    road_name: String,
    first_vehicle: Vehicle,
    first_profile: Profile,
    warnings: Vec<String>,
}

impl RidesHandle {
    fn find(&self, speed_kmh: f64, contact: &str) -> PyResult<&Ride> {
        let c = Contact::parse(contact).map_err(to_py)?;
        self.rides
            .iter()
            .find(|r| r.speed_kmh == speed_kmh && r.contact == c)
            .ok_or_else(|| {
                let runs: Vec<String> = self
                    .rides
                    .iter()
                    .map(|r| format!("{} km/h {}", r.speed_kmh, r.contact.name()))
                    .collect();
                bad(format!(
                    "no run at {speed_kmh} km/h with contact '{contact}'; the runs are: {}",
                    runs.join(", ")
                ))
            })
    }
}

#[pymethods]
impl RidesHandle {
    /// Every ride, serialised as `ridelab ride --format json` prints it.
    fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serialise(py, &self.rides)
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// `t_s` and every output (`NAME_UNIT`, as `ridelab ride --out` names the columns).
    fn time_series<'py>(&self, py: Python<'py>, speed_kmh: f64, contact: &str) -> PyResult<Bound<'py, PyDict>> {
        let r = self.find(speed_kmh, contact)?;
        let s = r
            .series
            .as_ref()
            .ok_or_else(|| bad("time_series: the ride kept no time histories; run it with record=True"))?;
        let n = s.outputs.first().map_or(0, Vec::len);
        let d = PyDict::new(py);
        d.set_item(
            "t_s",
            PyArray1::from_vec(py, (0..n).map(|k| k as f64 * s.dt_s).collect()),
        )?;
        for (o, x) in r.outputs.iter().zip(&s.outputs) {
            let key = format!("{}_{}", o.name, ridelab::report::table::unit_token(o.unit));
            d.set_item(key, PyArray1::from_slice(py, x))?;
        }
        for (seat, w) in r.seats.iter().zip(&s.weighted_seats_m_s2) {
            d.set_item(format!("{}_weighted_m_s2", seat.name), PyArray1::from_slice(py, w))?;
        }
        Ok(d)
    }

    /// Writes the HTML report of these rides to `path`.
    fn report(&self, py: Python<'_>, path: &str) -> PyResult<()> {
        py.detach(|| -> Result<(), Error> {
            let html = ridelab::report::html::ride_report(&ridelab::report::html::RideReport {
                vehicle_name: &self.vehicle_name,
                road_name: &self.road_name,
                vehicle: &self.first_vehicle,
                profile: &self.first_profile,
                runs: &self.rides,
            })?;
            ridelab::report::write_output(std::path::Path::new(path), html.as_bytes())
        })
        .map_err(to_py)
    }
}

/// How each seat's a_w is obtained, from its name (`aw_method=` of `ride`, `sweep`, `optimise`
/// and `calibrate`).
fn aw_method(name: &str) -> PyResult<ridelab::comfort::AwMethod> {
    ridelab::comfort::AwMethod::parse(name).ok_or_else(|| {
        to_py(Error::InvalidRequest(format!(
            "aw_method '{name}': give 'sections' or 'exact'"
        )))
    })
}

/// Rides of `vehicle` over `road`: every speed with every contact model, as one [`Plan`], its
/// jobs run in parallel (rayon) with the GIL released.
#[pyfunction]
#[pyo3(name = "ride", signature = (vehicle, road, speeds_kmh, contacts, set, dt_s, segment_m, record, linear, aw_method, vehicle_name, road_name))]
#[allow(clippy::too_many_arguments)]
fn ride_py(
    py: Python<'_>,
    vehicle: &VehicleHandle,
    road: &RoadHandle,
    speeds_kmh: Vec<f64>,
    contacts: Vec<String>,
    set: &str,
    dt_s: f64,
    segment_m: Option<f64>,
    record: bool,
    linear: bool,
    aw_method: &str,
    vehicle_name: String,
    road_name: String,
) -> PyResult<RidesHandle> {
    let aw_method = self::aw_method(aw_method)?;
    let mut models = Vec::new();
    for c in &contacts {
        models.extend(Contact::parse_list(c).map_err(to_py)?);
    }
    let plan = Plan {
        model: &vehicle.doc,
        set: SetRule::parse(set),
        road: &road.road,
        speeds_kmh: &speeds_kmh,
        contacts: &models,
        dt_s,
        segment_m,
        record: if record { Record::Series } else { Record::Summary },
        linear,
        aw_method,
    };
    let (rides, jobs, warnings) = py
        .detach(|| -> Result<_, Error> {
            let (jobs, warnings) = plan.jobs()?;
            let tracks = plan.wheel_tracks();
            // One job runs on the calling thread (so that Python threads run side by side);
            // several run on rayon's pool.
            let rides = if jobs.len() == 1 {
                jobs.iter()
                    .map(|job| ride::run(&plan.request(job, tracks.as_ref())))
                    .collect::<Result<Vec<_>, Error>>()?
            } else {
                jobs.par_iter()
                    .map(|job| ride::run(&plan.request(job, tracks.as_ref())))
                    .collect::<Result<Vec<_>, Error>>()?
            };
            Ok((rides, jobs, warnings))
        })
        .map_err(to_py)?;
    let first = jobs.into_iter().next().ok_or_else(|| bad("no runs"))?;
    Ok(RidesHandle {
        rides,
        vehicle_name,
        road_name,
        first_vehicle: first.vehicle,
        first_profile: first.road.into_owned(),
        warnings,
    })
}

/// ISO 2631-1 evaluation of one signal: every quantity of `comfort::Evaluation`.
#[pyfunction]
#[pyo3(name = "comfort", signature = (signal, fs_hz=None, time_s=None, weighting="wk", units="m/s2", method="time", exposure_s=None, health_factor=Some(1.0), tau_s=1.0))]
#[allow(clippy::too_many_arguments)]
fn comfort_py<'py>(
    py: Python<'py>,
    signal: &Bound<'py, PyAny>,
    fs_hz: Option<f64>,
    time_s: Option<&Bound<'py, PyAny>>,
    weighting: &str,
    units: &str,
    method: &str,
    exposure_s: Option<f64>,
    health_factor: Option<f64>,
    tau_s: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let x = array_arg(py, signal, "signal")?;
    let w = weighting_name(weighting)?;
    let unit = match units {
        "m/s2" | "m/s^2" | "ms2" => AccelUnit::MetresPerSecond2,
        "g" => AccelUnit::G,
        other => return Err(bad(format!("units '{other}': use m/s2 or g"))),
    };
    let mut opt = comfort::Options::new(w);
    opt.method = match method {
        "time" => WeightingMethod::Time,
        "frequency" => WeightingMethod::Frequency,
        other => return Err(bad(format!("method '{other}': use time or frequency"))),
    };
    opt.exposure_s = exposure_s;
    opt.health_factor = health_factor;
    opt.tau_s = tau_s;
    let time = time_s.map(|t| array_arg(py, t, "time_s")).transpose()?;
    let timing = match (fs_hz, &time) {
        (Some(_), Some(_)) => return Err(bad("give fs_hz or time_s, not both")),
        (None, None) => return Err(bad("give the sampling rate fs_hz or the sample times time_s")),
        (Some(fs), None) => Timing::SamplingRate(fs),
        (None, Some(t)) => {
            if t.len() != x.len() {
                return Err(bad(format!(
                    "time_s has {} samples, signal {}: give one time per sample",
                    t.len(),
                    x.len()
                )));
            }
            Timing::TimeColumn("t_s".into())
        }
    };
    let e = py
        .detach(|| -> Result<_, Error> {
            // The library's record reader checks the times (increasing, uniform) and converts g.
            let (fs, values) = if time.is_some() || unit == AccelUnit::G {
                let mut text = String::from(if time.is_some() { "t_s,signal\n" } else { "signal\n" });
                for (k, v) in x.iter().enumerate() {
                    match &time {
                        Some(t) => text.push_str(&format!("{},{v}\n", t[k])),
                        None => text.push_str(&format!("{v}\n")),
                    }
                }
                let rec = parse_csv(&text, "signal", &timing, unit)?;
                let ch = rec
                    .channels
                    .into_iter()
                    .next()
                    .map(|c| c.values_m_s2)
                    .unwrap_or_default();
                (rec.fs_hz, ch)
            } else {
                (fs_hz.unwrap_or(f64::NAN), x)
            };
            comfort::evaluate(&values, fs, &opt)
        })
        .map_err(to_py)?;
    serialise(py, &e)
}

fn weighting_name(name: &str) -> PyResult<WeightingName> {
    WeightingName::parse(name).ok_or_else(|| bad(format!("weighting '{name}': use wk, wd, wf, wc, we, wj or wb")))
}

/// The weighting's digital realisation at `fs_hz`: scipy `sos` rows `[b0, b1, b2, 1, a1, a2]`.
#[pyfunction]
fn weighting_sos<'py>(py: Python<'py>, name: &str, fs_hz: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let w = weighting_name(name)?;
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(bad(format!("fs_hz {fs_hz} must be > 0")));
    }
    let d = DigitalWeighting::design(w, fs_hz);
    let rows: Vec<Vec<f64>> = d
        .sections
        .iter()
        .map(|s| vec![s.b[0], s.b[1], s.b[2], 1.0, s.a[0], s.a[1]])
        .collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| bad(e.to_string()))
}

/// IRI, MRI, HRI and RN of one wheel path given as an array.
#[pyfunction]
#[pyo3(name = "iri", signature = (profile_m, spacing_m, segment_m=None, start_m=0.0))]
fn iri_py<'py>(
    py: Python<'py>,
    profile_m: &Bound<'py, PyAny>,
    spacing_m: f64,
    segment_m: Option<f64>,
    start_m: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let z = array_arg(py, profile_m, "profile_m")?;
    let p = Profile::single(start_m, spacing_m, z).map_err(to_py)?;
    roughness_of(py, &p, segment_m)
}

/// The built-in models: `(name, description)`.
/// IRI, MRI, HRI and RN per `segment_m` of the profile file at `path`, read in two streaming
/// passes of constant memory ([`ridelab::road::stream::stream_roughness`], `ridelab road iri
/// --stream`): the segments' columns, the whole profile's row and the reader's warnings.
#[pyfunction]
#[pyo3(signature = (path, segment_m, units=None, distance_units=None, sentinel=None))]
#[allow(clippy::type_complexity)]
fn stream_iri<'py>(
    py: Python<'py>,
    path: &str,
    segment_m: f64,
    units: Option<&str>,
    distance_units: Option<&str>,
    sentinel: Option<f64>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, Vec<String>)> {
    let opt = read_options(units, distance_units, None, false, sentinel, None)?;
    let s = py
        .detach(|| ridelab::road::stream::stream_roughness(path, &opt, segment_m))
        .map_err(to_py)?;
    let two = s.grid.tracks == 2;
    let (segments, overall) = &s.result;
    Ok((
        roughness_columns(py, segments, two)?,
        roughness_columns(py, std::slice::from_ref(overall), two)?,
        s.warnings,
    ))
}

#[pyfunction]
fn models() -> PyResult<Vec<(String, String)>> {
    ridelab::vehicle::BUILT_IN
        .iter()
        .map(|(name, _)| {
            let doc = ridelab::vehicle::load(name).map_err(model_err)?;
            Ok((name.to_string(), doc.file.model.description.clone()))
        })
        .collect()
}

#[pymodule]
fn _ridelab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RidelabError", m.py().get_type::<RidelabError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_DT_S", ride::DEFAULT_DT_S)?;
    m.add(
        "GRIND_DEFAULT_MAX_DEPTH_M",
        ridelab::roughness::grind::DEFAULT_MAX_DEPTH_M,
    )?;
    m.add_class::<VehicleHandle>()?;
    m.add_class::<RoadHandle>()?;
    m.add_class::<RidesHandle>()?;
    m.add_class::<batch::BatchHandle>()?;
    m.add_function(wrap_pyfunction!(ride_py, m)?)?;
    m.add_function(wrap_pyfunction!(comfort_py, m)?)?;
    m.add_function(wrap_pyfunction!(weighting_sos, m)?)?;
    m.add_function(wrap_pyfunction!(iri_py, m)?)?;
    m.add_function(wrap_pyfunction!(stream_iri, m)?)?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(studies::optimise, m)?)?;
    m.add_function(wrap_pyfunction!(studies::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(studies::response, m)?)?;
    Ok(())
}
