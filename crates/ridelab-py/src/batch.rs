//! Batches from Python: the library's [`Batch`] (prepare, run one job, assemble) behind one
//! handle, for `ridelab.batch` (every job in this process, on all cores) and for
//! `ridelab.dask.run_batch` (each job a Dask task on whichever worker; the handle pickles as the
//! paths and options it was made from, and is rebuilt there).

use crate::{bad, to_py};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use ridelab::Error;
use ridelab::report::table::{Column, Table};
use ridelab::study::batch::{Batch, BatchSummary, Manifest, ManifestOptions, run_batch};
use std::path::{Path, PathBuf};

/// A batch: a manifest (TOML, CSV or a folder of profiles) and an output folder, both made
/// absolute.
#[pyclass(module = "ridelab._ridelab", frozen)]
pub struct BatchHandle {
    manifest: PathBuf,
    out: PathBuf,
    given: ManifestOptions,
    read: Manifest,
    base: PathBuf,
    batch: Batch,
}

impl BatchHandle {
    fn build(manifest: PathBuf, out: PathBuf, given: ManifestOptions) -> Result<Self, Error> {
        if out.as_os_str().is_empty() || out.as_os_str() == "-" {
            return Err(Error::InvalidRequest(format!(
                "out '{}': name a folder (it receives several files)",
                out.display()
            )));
        }
        // Absolute, so that the handle means the same files in a worker with another folder.
        let absolute = |p: &Path| std::path::absolute(p).map_err(|e| Error::io(p.display(), e));
        let (manifest, out) = (absolute(&manifest)?, absolute(&out)?);
        let (read, base) = Manifest::open(&manifest, given.clone())?;
        let batch = Batch::new(&read, &base, &out)?;
        Ok(BatchHandle {
            manifest,
            out,
            given,
            read,
            base,
            batch,
        })
    }
}

/// A summary with the tables as columns (numpy float arrays and lists of str).
fn summary_dict<'py>(py: Python<'py>, s: &BatchSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("jobs", s.jobs)?;
    d.set_item("ran", s.ran)?;
    d.set_item("skipped", s.skipped)?;
    d.set_item("failed", s.failed.clone())?;
    d.set_item("rides", s.runs)?;
    d.set_item(
        "written",
        s.written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    )?;
    d.set_item("warnings", s.warnings.clone())?;
    let tables = PyDict::new(py);
    for (name, t) in &s.tables {
        tables.set_item(name, table_columns(py, t)?)?;
    }
    d.set_item("tables", tables)?;
    Ok(d)
}

/// A table's columns in order: (name, values) pairs, numbers as float64 arrays.
fn table_columns<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyList>> {
    let l = PyList::empty(py);
    for (name, c) in &t.columns {
        match c {
            Column::Number(v) => l.append((name, PyArray1::from_slice(py, v)))?,
            Column::Text(v) => l.append((name, v.clone()))?,
        }
    }
    Ok(l)
}

#[pymethods]
impl BatchHandle {
    #[new]
    #[pyo3(signature = (manifest, out, vehicles=Vec::new(), speeds_kmh=Vec::new(), contacts=Vec::new(), segment_m=None))]
    fn new(
        py: Python<'_>,
        manifest: PathBuf,
        out: PathBuf,
        vehicles: Vec<String>,
        speeds_kmh: Vec<f64>,
        contacts: Vec<String>,
        segment_m: Option<f64>,
    ) -> PyResult<Self> {
        let given = ManifestOptions {
            vehicles,
            speeds_kmh,
            contacts,
            segment_m,
        };
        py.detach(|| BatchHandle::build(manifest, out, given)).map_err(to_py)
    }

    /// What the handle is rebuilt from in another process.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let s = slf.get();
        let args = (
            s.manifest.clone(),
            s.out.clone(),
            s.given.vehicles.clone(),
            s.given.speeds_kmh.clone(),
            s.given.contacts.clone(),
            s.given.segment_m,
        );
        Ok((slf.get_type().into_any(), args.into_pyobject(slf.py())?.into_any()))
    }

    /// The output folder (absolute).
    #[getter]
    fn out(&self) -> PathBuf {
        self.out.clone()
    }

    /// Number of jobs.
    fn __len__(&self) -> usize {
        self.batch.jobs().len()
    }

    /// Each job's name (`ROAD with VEHICLE`), in table order.
    fn job_names(&self) -> Vec<String> {
        (0..self.batch.jobs().len()).map(|i| self.batch.job_name(i)).collect()
    }

    /// Creates the output folders and returns every job's key.
    fn prepare(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        py.detach(|| self.batch.prepare()).map_err(to_py)
    }

    /// Whether job `index` finished before with `key`.
    fn is_finished(&self, index: usize, key: &str) -> bool {
        self.batch.is_finished(index, key)
    }

    /// Runs job `index` into its job file under `key` (the GIL released).
    fn run_job(&self, py: Python<'_>, index: usize, key: &str) -> PyResult<()> {
        if index >= self.batch.jobs().len() {
            return Err(bad(format!(
                "batch job {index}: the manifest has {} jobs",
                self.batch.jobs().len()
            )));
        }
        py.detach(|| self.batch.run_job(index, key)).map_err(to_py)
    }

    /// The tables from the job files; `ran` is how many jobs ran now.
    fn assemble<'py>(&self, py: Python<'py>, keys: Vec<String>, ran: usize) -> PyResult<Bound<'py, PyDict>> {
        let s = py.detach(|| self.batch.assemble(&keys, ran)).map_err(to_py)?;
        summary_dict(py, &s)
    }

    /// Every job in this process on all cores (the library's `run_batch`, as `ridelab batch`).
    fn run<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = py
            .detach(|| run_batch(&self.read, &self.base, Path::new(&self.out), &|_, _| {}))
            .map_err(to_py)?;
        summary_dict(py, &s)
    }
}
