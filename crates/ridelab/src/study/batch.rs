//! Batch runs: profiles × vehicles × speeds × contact models → one table of every metric per run
//! and one per segment, in CSV and Parquet, plus the contact-model study's percentage
//! differences Δ against point contact (the tyre-contact study of docs/validation.md) with each
//! road's IRI and ISO 8608 fit.
//!
//! Resumable: each job (one profile with one vehicle, all its speeds and contact models) writes its
//! rows to `runs/NNNNNN.json` atomically when it finishes; a rerun skips the jobs whose file is
//! there and carries the same key, so a crash or an interrupt loses nothing finished. A failing
//! job is recorded in `failures.csv`, left out of the tables and run again by the next run.
//! Every manifest value is checked before the first job starts. The tables are assembled from the job files
//! in job order and written atomically at the end, so a rerun gives the same tables as an
//! uninterrupted run.

use crate::comfort::AwMethod;
use crate::error::Error;
#[cfg(not(feature = "rayon"))]
use crate::par::*;
use crate::report::table::{Table, TableFormat};
use crate::ride::Request;
use crate::road::Profile;
use crate::road::contact::Contact;
use crate::road::read::{LengthUnit, OptionSpelling, ReadOptions};
use crate::road::source::RoadSource;
use crate::road::synth::RoadSpec;
use crate::vehicle::{ModelDoc, SetChoice, Vehicle, load};
#[cfg(feature = "rayon")]
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A batch manifest (TOML). Paths are relative to the manifest's folder.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Built-in vehicle names or model files.
    pub vehicles: Vec<String>,
    /// Speeds, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Contact models (`point`, `average`, `cams`, …); the first is the reference for Δ.
    #[serde(default = "default_contacts")]
    pub contacts: Vec<String>,
    /// Segment length for the per-segment table, m.
    pub segment_m: Option<f64>,
    /// Simulation step, ms.
    #[serde(default = "default_dt_ms")]
    pub dt_ms: f64,
    /// Parameter set: a name or `auto`.
    #[serde(default = "default_set")]
    pub set: String,
    /// How each seat's a_w is obtained: `sections` (streamed, the default) or `exact`
    /// (`ridelab ride --aw-method`).
    #[serde(default = "default_aw_method")]
    pub aw_method: AwMethod,
    /// Roads as texts ([`crate::road::source`]): profile files, course files, `class:C[,…]`.
    #[serde(default)]
    pub profiles: Vec<String>,
    /// Folders whose `.csv`, `.txt`, `.erd` and `.parquet` files are profiles (sorted by name).
    #[serde(default)]
    pub profile_dirs: Vec<String>,
    /// Resample irregular profiles onto this spacing, m.
    pub resample_m: Option<f64>,
    /// Unit of the profiles' elevations (m, mm, in, ft) where their headers do not say.
    pub units: Option<String>,
    /// Unit of the profiles' distance columns where their headers do not say.
    pub distance_units: Option<String>,
    /// Interpolate across invalid points instead of failing the job.
    #[serde(default)]
    pub bridge_gaps: bool,
    /// A value that marks an invalid point, e.g. −9999.
    pub sentinel: Option<f64>,
    /// Synthetic ISO 8608 roads.
    #[serde(default)]
    pub synthetic: Vec<SyntheticSet>,
    /// Explicit (profile, vehicle) jobs from a CSV manifest, run before the others.
    #[serde(skip)]
    pub pairs: Vec<(String, String)>,
}

fn default_contacts() -> Vec<String> {
    vec!["point".into()]
}
fn default_dt_ms() -> f64 {
    1.0
}
fn default_set() -> String {
    "auto".into()
}
fn default_aw_method() -> AwMethod {
    AwMethod::Sections
}

/// `[[synthetic]]`: `count` roads of one class (or Gd(n₀) and waviness), seeds `seed`,
/// `seed + 1`, ….
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SyntheticSet {
    /// ISO 8608 class A–H.
    pub class: Option<String>,
    /// Explicit Gd(n₀), m³ (instead of a class).
    pub gd_n0_m3: Option<f64>,
    /// Waviness (default 2).
    pub waviness: Option<f64>,
    /// Number of roads.
    pub count: usize,
    /// Length, m.
    pub length_m: f64,
    /// Spacing, m.
    pub spacing_m: f64,
    /// Wheel paths: 1 or 2.
    #[serde(default = "two")]
    pub tracks: usize,
    /// First seed.
    #[serde(default)]
    pub seed: u64,
    /// Highest spatial frequency, cycles/m (default: ISO 8608's 2.83; clipped to Nyquist).
    pub n_max: Option<f64>,
}

fn two() -> usize {
    2
}

/// How a job's road is loaded: [`RoadSource::load`], with the reader's warnings.
fn load_road(road: &RoadSource, read: &ReadOptions) -> Result<(Profile, Vec<String>), Error> {
    let (profile, report) = road.load(read)?;
    Ok((profile, report.map(|r| r.warnings).unwrap_or_default()))
}

/// What a folder or a CSV manifest takes from its caller ([`Manifest::open`]): vehicles, speeds
/// (km/h), contact models as spelled (none: point contact) and the segment length (m).
#[derive(Debug, Clone, Default)]
pub struct ManifestOptions {
    /// Built-in vehicle names or model files.
    pub vehicles: Vec<String>,
    /// Speeds, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Contact models as spelled (`point`, `average:0.25`, …).
    pub contacts: Vec<String>,
    /// Segment length for the per-segment table, m.
    pub segment_m: Option<f64>,
}

/// One job: a road with a vehicle.
#[derive(Debug, Clone)]
pub struct Job {
    /// Road.
    pub road: RoadSource,
    /// Vehicle reference.
    pub vehicle: String,
}

impl Job {
    /// What a finished job's result depends on: the road and model *contents* (so an edited
    /// file is run again) and every setting of the manifest that is not a list of roads or
    /// vehicles — speeds, contact models and their parameters, segment length, step, set,
    /// reading options, and any setting added later, since the settings enter as the manifest's
    /// own `Debug` text — and the ridelab version.
    fn key(&self, m: &Manifest) -> String {
        let settings = Manifest {
            vehicles: Vec::new(),
            profiles: Vec::new(),
            profile_dirs: Vec::new(),
            synthetic: Vec::new(),
            pairs: Vec::new(),
            ..m.clone()
        };
        format!(
            "{} [{}] | {} [{}] | {settings:?} | ridelab {}",
            self.road.name(),
            fingerprint_road(&self.road),
            self.vehicle,
            fingerprint_vehicle(&self.vehicle),
            env!("CARGO_PKG_VERSION")
        )
    }
}

fn resolve_vehicle(base: &Path, v: &str) -> String {
    if crate::vehicle::BUILT_IN.iter().any(|(name, _)| *name == v) || base.as_os_str().is_empty() {
        v.to_string()
    } else {
        base.join(v).to_string_lossy().into_owned()
    }
}

fn hash_bytes(b: &[u8]) -> String {
    use std::hash::{Hash, Hasher};
    // SipHash of std: stable within a build; a toolchain that changes it only reruns jobs.
    let mut h = std::collections::hash_map::DefaultHasher::new();
    b.hash(&mut h);
    format!("{:016x}", h.finish())
}

fn fingerprint_road(r: &RoadSource) -> String {
    match (r.path(), r.synthetic_spec()) {
        (Some(p), _) => std::fs::read(p).map_or_else(|_| "unreadable".into(), |b| hash_bytes(&b)),
        (None, spec) => hash_bytes(format!("{spec:?}").as_bytes()),
    }
}

fn fingerprint_vehicle(v: &str) -> String {
    match crate::vehicle::BUILT_IN.iter().find(|(name, _)| *name == v) {
        Some((_, text)) => hash_bytes(text.as_bytes()),
        None => std::fs::read(v).map_or_else(|_| "unreadable".into(), |b| hash_bytes(&b)),
    }
}

impl Manifest {
    /// A manifest for the profiles of one folder (`.csv`, `.txt`, `.erd`, `.parquet`).
    pub fn for_folder(dir: &str, vehicles: Vec<String>, speeds_kmh: Vec<f64>, contacts: Vec<String>) -> Self {
        Manifest {
            vehicles,
            speeds_kmh,
            contacts,
            segment_m: None,
            dt_ms: default_dt_ms(),
            set: default_set(),
            aw_method: default_aw_method(),
            profiles: Vec::new(),
            profile_dirs: vec![dir.to_string()],
            resample_m: None,
            units: None,
            distance_units: None,
            bridge_gaps: false,
            sentinel: None,
            synthetic: Vec::new(),
            pairs: Vec::new(),
        }
    }

    /// A CSV manifest: a `profile` column (paths relative to the file) and an optional `vehicle`
    /// column (default: each of `vehicles`); speeds and contact models as given.
    pub fn read_csv(
        path: &Path,
        vehicles: Vec<String>,
        speeds_kmh: Vec<f64>,
        contacts: Vec<String>,
    ) -> Result<(Self, PathBuf), Error> {
        let err = |m: String| Error::data_in(path.display(), m);
        let (mut r, headers) = super::open_csv(path)?;
        let p = headers
            .iter()
            .position(|h| h == "profile")
            .ok_or_else(|| err("needs a 'profile' column (and optionally 'vehicle')".into()))?;
        let v = headers.iter().position(|h| h == "vehicle");
        let mut pairs = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| err(format!("line {}: {e}", i + 2)))?;
            let profile = rec.get(p).unwrap_or_default().to_string();
            if profile.is_empty() {
                return Err(err(format!("line {}: empty profile", i + 2)));
            }
            match v.and_then(|v| rec.get(v)).filter(|s| !s.is_empty()) {
                Some(vehicle) => pairs.push((profile, vehicle.to_string())),
                None if !vehicles.is_empty() => pairs.extend(vehicles.iter().map(|x| (profile.clone(), x.clone()))),
                None => {
                    return Err(err(format!(
                        "line {}: no vehicle (add a vehicle column or --vehicle)",
                        i + 2
                    )));
                }
            }
        }
        let mut m = Manifest::for_folder("", vehicles, speeds_kmh, contacts);
        m.profile_dirs.clear();
        m.pairs = pairs;
        if m.vehicles.is_empty() {
            m.vehicles = m.pairs.iter().map(|p| p.1.clone()).take(1).collect();
        }
        m.check(path)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok((m, base))
    }

    /// The manifest at `path` in any of its three forms: a folder of profiles, a CSV manifest
    /// (`.csv`; see [`read_csv`](Manifest::read_csv)) — both with the vehicles, speeds, contact
    /// models (as spelled) and segment length given here — or a TOML manifest, which gives
    /// those itself (giving any of them here is refused, so nothing is silently ignored). With
    /// the folder the paths of the manifest are relative to.
    pub fn open(path: &Path, given: ManifestOptions) -> Result<(Self, PathBuf), Error> {
        let shown = path.display();
        if path.is_dir() || path.extension().is_some_and(|e| e == "csv") {
            let contacts = if given.contacts.is_empty() {
                default_contacts()
            } else {
                given.contacts
            };
            let (mut m, base) = if path.is_dir() {
                let m = Manifest::for_folder(&path.to_string_lossy(), given.vehicles, given.speeds_kmh, contacts);
                (m, PathBuf::new())
            } else {
                Manifest::read_csv(path, given.vehicles, given.speeds_kmh, contacts)?
            };
            m.segment_m = given.segment_m;
            m.check(path)?;
            Ok((m, base))
        } else {
            if !given.vehicles.is_empty()
                || !given.speeds_kmh.is_empty()
                || !given.contacts.is_empty()
                || given.segment_m.is_some()
            {
                return Err(Error::InvalidRequest(format!(
                    "{shown}: a TOML manifest gives its vehicles, speeds, contact models and segment length itself; \
                     give them for a folder or a CSV manifest only"
                )));
            }
            Manifest::read(path)
        }
    }

    /// Checks a manifest built from command-line options.
    pub fn validate(&self, origin: &Path) -> Result<(), Error> {
        self.check(origin)
    }

    /// Reads a manifest file.
    pub fn read(path: &Path) -> Result<(Self, PathBuf), Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path.display(), e))?;
        let m: Manifest =
            toml::from_str(&text).map_err(|e| Error::data_in(path.display(), e.to_string().trim_end().to_string()))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        m.check(path)?;
        Ok((m, base))
    }

    /// Checks every value before any job runs, so a value that would fail every job is refused
    /// once, naming the key.
    fn check(&self, path: &Path) -> Result<(), Error> {
        let bad = |m: String| Error::data_in(path.display(), m);
        if self.vehicles.is_empty() {
            return Err(bad("vehicles: give at least one".into()));
        }
        if self.speeds_kmh.is_empty() || self.speeds_kmh.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(bad("speeds_kmh: give speeds > 0".into()));
        }
        for c in &self.contacts {
            Contact::parse(c).map_err(|e| bad(format!("contacts: {e}")))?;
        }
        for p in self.profiles.iter().chain(self.pairs.iter().map(|(p, _)| p)) {
            RoadSource::parse(p).map_err(|e| bad(format!("profiles: {e}")))?;
        }
        if self.contacts.is_empty() {
            return Err(bad("contacts: give at least one".into()));
        }
        if !(self.dt_ms.is_finite() && self.dt_ms > 0.0) {
            return Err(bad(format!("dt_ms = {}: the time step must be > 0", self.dt_ms)));
        }
        for (key, value) in [("segment_m", self.segment_m), ("resample_m", self.resample_m)] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0)
            {
                return Err(bad(format!("{key} = {v}: must be a length > 0")));
            }
        }
        self.read_options().map_err(|e| bad(e.to_string()))?;
        if self.set != "auto" {
            for v in &self.vehicles {
                if let Ok(doc) = load(v)
                    && doc.select_set(&SetChoice::Named(self.set.clone())).is_err()
                {
                    return Err(bad(format!(
                        "set = '{}': vehicle '{v}' has no such parameter set",
                        self.set
                    )));
                }
            }
        }
        for (i, s) in self.synthetic.iter().enumerate() {
            let at = |m: String| bad(format!("[[synthetic]] {}: {m}", i + 1));
            if s.count == 0 {
                return Err(at("count = 0: give at least one road".into()));
            }
            if let Some(c) = &s.class
                && RoadSpec::class_of(c).is_none()
            {
                return Err(at(format!("class = '{c}': give one of A … H")));
            }
            let positive = |v: f64| v.is_finite() && v > 0.0;
            if !(positive(s.length_m) && positive(s.spacing_m)) {
                return Err(at(format!(
                    "length_m = {}, spacing_m = {}: both must be > 0",
                    s.length_m, s.spacing_m
                )));
            }
            crate::limits::profile_points(
                s.length_m / s.spacing_m + 1.0,
                &format!("{}: [[synthetic]] {}", path.display(), i + 1),
            )?;
            if !matches!(s.tracks, 1 | 2) {
                return Err(at(format!("tracks = {}: give 1 or 2", s.tracks)));
            }
        }
        let roads = self.synthetic.iter().map(|s| s.count as f64).sum::<f64>()
            + (self.profiles.len() + self.pairs.len()) as f64;
        crate::limits::batch_jobs(roads * self.vehicles.len() as f64, &path.display().to_string())?;
        if roads == 0.0 && self.profile_dirs.is_empty() {
            return Err(bad(
                "no roads: give profiles, profile_dirs or [[synthetic]] sets (or profile rows in a CSV manifest)"
                    .into(),
            ));
        }
        Ok(())
    }

    /// How the manifest's profile files are read.
    pub fn read_options(&self) -> Result<ReadOptions, Error> {
        let opt = ReadOptions {
            unit: LengthUnit::from_option("units =", self.units.as_deref())?,
            distance_unit: LengthUnit::from_option("distance_units =", self.distance_units.as_deref())?,
            resample_m: self.resample_m,
            bridge_gaps: self.bridge_gaps,
            sentinel: self.sentinel,
            spacing_m: None,
        };
        opt.check(OptionSpelling::Manifest)?;
        Ok(opt)
    }

    /// The jobs, in order: every road (files, folders, synthetic sets) with every vehicle.
    pub fn jobs(&self, base: &Path) -> Result<Vec<Job>, Error> {
        let explicit: Vec<Job> = self
            .pairs
            .iter()
            .map(|(p, v)| {
                Ok(Job {
                    road: RoadSource::parse(p)?.relative_to(base),
                    vehicle: v.clone(),
                })
            })
            .collect::<Result<_, Error>>()?;
        let mut roads: Vec<RoadSource> = self
            .profiles
            .iter()
            .map(|p| RoadSource::parse(p).map(|r| r.relative_to(base)))
            .collect::<Result<_, Error>>()?;
        for d in &self.profile_dirs {
            let dir = base.join(d);
            let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
                .map_err(|e| Error::io(format!("{}: cannot list", dir.display()), e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension()
                        .and_then(|x| x.to_str())
                        .is_some_and(|x| matches!(x.to_ascii_lowercase().as_str(), "csv" | "txt" | "erd" | "parquet"))
                })
                .collect();
            files.sort();
            roads.extend(files.into_iter().map(RoadSource::file));
        }
        for (si, s) in self.synthetic.iter().enumerate() {
            let mut spec = match (&s.class, s.gd_n0_m3) {
                (Some(c), None) => {
                    let ch = RoadSpec::class_of(c).ok_or_else(|| {
                        Error::InvalidRequest(format!("synthetic set {}: class '{c}': give one of A … H", si + 1))
                    })?;
                    RoadSpec::class(ch, s.length_m, s.spacing_m, s.tracks, s.seed)?
                }
                (None, Some(gd)) => {
                    let mut r = RoadSpec::class('A', s.length_m, s.spacing_m, s.tracks, s.seed)?;
                    r.gd_n0_m3 = gd;
                    r
                }
                _ => {
                    return Err(Error::InvalidRequest(format!(
                        "synthetic set {}: give class or gd_n0_m3",
                        si + 1
                    )));
                }
            };
            if let Some(w) = s.waviness {
                spec.waviness = w;
            }
            if let Some(n) = s.n_max {
                spec.band.1 = n;
            }
            for k in 0..s.count {
                let mut r = spec.clone();
                r.seed = s.seed + k as u64;
                let name = format!(
                    "synthetic {}{} w={} seed={}",
                    s.class.as_deref().map_or(String::new(), |c| format!("class {c} ")),
                    s.gd_n0_m3.map_or(String::new(), |g| format!("Gd={g} ")),
                    r.waviness,
                    r.seed
                );
                roads.push(RoadSource::synthetic(r, name));
            }
        }
        // Model files are relative to the manifest too; built-in names stay names.
        let vehicles: Vec<String> = self.vehicles.iter().map(|v| resolve_vehicle(base, v)).collect();
        Ok(explicit
            .into_iter()
            .map(|j| Job {
                vehicle: resolve_vehicle(base, &j.vehicle),
                ..j
            })
            .chain(roads.into_iter().flat_map(|r| {
                vehicles.iter().map(move |v| Job {
                    road: r.clone(),
                    vehicle: v.clone(),
                })
            }))
            .collect())
    }
}

/// What a batch did.
#[derive(Debug, Clone, Default)]
#[non_exhaustive]
pub struct BatchSummary {
    /// Jobs in the manifest.
    pub jobs: usize,
    /// Jobs run now.
    pub ran: usize,
    /// Jobs skipped because they had finished before.
    pub skipped: usize,
    /// Jobs that failed (road or model error), with the message.
    pub failed: Vec<(String, String)>,
    /// Rides in the tables.
    pub runs: usize,
    /// The tables written, in order (a table with no rows is not written).
    pub written: Vec<PathBuf>,
    /// Warnings of the jobs' roads: (job, warning).
    pub warnings: Vec<(String, String)>,
    /// The tables written (`runs`, `segments`, `deltas`; those with rows), as written.
    pub tables: Vec<(String, Table)>,
}

/// A finished job as stored in `runs/`.
#[derive(Debug, Clone, serde::Serialize, Deserialize)]
struct JobFile {
    key: String,
    /// One row per speed × contact: ordered (column, value) pairs.
    runs: Vec<Vec<(String, serde_json::Value)>>,
    segments: Vec<Vec<(String, serde_json::Value)>>,
    error: Option<String>,
    /// What reading the road warned about (see [`crate::road::read::plausibility`]).
    #[serde(default)]
    warnings: Vec<String>,
}

/// A job's rides: its road, the vehicle with the first speed's parameter set (for a report's
/// transfer functions), and a ride per speed × contact model, in the tables' order.
#[derive(Debug, Clone)]
pub struct JobRides {
    /// The road's profile.
    pub profile: Profile,
    /// What reading the road warned about.
    pub warnings: Vec<String>,
    /// The vehicle, resolved for the first speed.
    pub vehicle: crate::vehicle::Vehicle,
    /// The rides, speed by speed, each speed's contact models in the manifest's order.
    pub rides: Vec<crate::ride::Ride>,
}

/// Drives job `job` at every speed with every contact model of `m`, recording `record`.
/// A batch's vehicles, each resolved once per model text and set choice, shared by its jobs and
/// threads (a study of 1600 roads read and resolved its one vehicle 4800 times: 3 % of its
/// time). Keyed by the model's text as read for the job, so an edited file is read anew (as
/// the job's key, which hashes it, expects) by a batch handle that lives on (a Dask worker's).
#[derive(Debug, Default)]
struct Vehicles {
    resolved: std::sync::Mutex<std::collections::HashMap<(String, String, String), Arc<Vehicle>>>,
}

impl Vehicles {
    /// The vehicle `reference` resolved for `choice`.
    fn get(&self, reference: &str, choice: &SetChoice) -> Result<Arc<Vehicle>, Error> {
        let built_in = crate::vehicle::BUILT_IN.iter().find(|(name, _)| *name == reference);
        let (text, origin) = match built_in {
            Some((name, text)) => ((*text).to_string(), crate::error::Origin::BuiltIn((*name).to_string())),
            // Not a built-in model: the file as it is now, or `load`'s own refusal.
            None => match std::fs::read_to_string(reference) {
                Ok(text) => (text, crate::error::Origin::File(reference.to_string())),
                Err(_) => {
                    return Err(load(reference).err().map_or_else(
                        || Error::InvalidRequest(format!("vehicle '{reference}' cannot be read")),
                        Error::from,
                    ));
                }
            },
        };
        let key = (reference.to_string(), text, format!("{choice:?}"));
        let cached = self.resolved.lock().map_err(|_| poisoned())?.get(&key).cloned();
        if let Some(v) = cached {
            return Ok(v);
        }
        // Read and resolved outside the lock: threads that meet a new vehicle at once each do
        // it, and keep the first.
        let v = Arc::new(ModelDoc::parse(&key.1, origin)?.resolve(choice)?);
        Ok(self
            .resolved
            .lock()
            .map_err(|_| poisoned())?
            .entry(key)
            .or_insert(v)
            .clone())
    }
}

fn poisoned() -> Error {
    Error::InvalidRequest("batch: a thread failed while reading a vehicle".into())
}

fn ride_job(job: &Job, m: &Manifest, vehicles: &Vehicles, record: crate::ride::Record) -> Result<JobRides, Error> {
    let (profile, warnings) = load_road(&job.road, &m.read_options()?)?;
    let contacts: Vec<Contact> = m.contacts.iter().map(|c| Contact::parse(c)).collect::<Result<_, _>>()?;
    // Each wheel path filtered once per contact model and tyre for all the speeds.
    let tracks = crate::ride::WheelTracks::new(&profile);
    let set = crate::ride::SetRule::parse(&m.set);
    let choice = |speed_kmh: f64| set.choice(speed_kmh);
    if record == crate::ride::Record::Series {
        // The job's rides are held together with their time histories: their sum bounded, as
        // each ride bounds its own.
        let exact = m.aw_method == AwMethod::Exact;
        let mut bytes = 0.0;
        for &speed in &m.speeds_kmh {
            let v = vehicles.get(&job.vehicle, &choice(speed))?;
            bytes +=
                crate::ride::recorded_ride_bytes(&v, &profile, speed, m.dt_ms / 1000.0, exact) * contacts.len() as f64;
        }
        let rides = m.speeds_kmh.len() * contacts.len();
        crate::limits::memory(
            bytes,
            &format!(
                "the job of road '{}' driven again with its time histories ({rides} rides)",
                job.road.name()
            ),
            "a manifest with fewer speeds or contact models or a longer dt_ms asks for less",
        )?;
    }
    let mut rides = Vec::new();
    let mut first = None;
    for &speed in &m.speeds_kmh {
        let v = vehicles.get(&job.vehicle, &choice(speed))?;
        for c in &contacts {
            let mut request = Request::new(&v, &profile, speed)
                .contact(*c)
                .dt_s(m.dt_ms / 1000.0)
                .aw_method(m.aw_method)
                .record(record)
                .wheel_tracks(&tracks);
            request.segment_m = m.segment_m;
            rides.push(crate::ride::run(&request)?);
        }
        first.get_or_insert_with(|| Vehicle::clone(&v));
    }
    let vehicle = first.ok_or_else(|| Error::InvalidRequest("batch: a manifest without speeds".into()))?;
    Ok(JobRides {
        profile,
        warnings,
        vehicle,
        rides,
    })
}

/// A job's table rows: one per ride (every metric, with the road's IRI and ISO 8608 fit) and
/// one per segment of each ride.
type Rows = Vec<Vec<(String, serde_json::Value)>>;

fn job_rows(job: &Job, m: &Manifest, done: &JobRides) -> Result<(Rows, Rows), Error> {
    use serde_json::json;
    let profile = &done.profile;
    let (_, overall) = crate::roughness::iri::roughness(profile, profile.length_m())?;
    let fits = crate::roughness::iso8608::fit_profile(profile)?;
    let (gd, w) = fits
        .first()
        .map_or((f64::NAN, f64::NAN), |f| (f.1.gd_n0_m3, f.1.waviness));
    let mut runs = Vec::new();
    let mut segments = Vec::new();
    let per_speed = m.contacts.len();
    for (i, r) in done.rides.iter().enumerate() {
        let (speed, contact) = (m.speeds_kmh[i / per_speed], &m.contacts[i % per_speed]);
        let mut row: Vec<(String, serde_json::Value)> = vec![
            ("road".into(), json!(job.road.name())),
            ("vehicle".into(), json!(job.vehicle)),
            ("speed_kmh".into(), json!(speed)),
            ("contact".into(), json!(contact)),
            ("length_m".into(), json!(profile.length_m())),
            ("iri_left_m_per_km".into(), json!(overall.iri_left_m_per_km)),
            // A one-track road has no right wheel path: a missing cell, not NaN.
            ("iri_right_m_per_km".into(), json!(overall.iri_right_m_per_km)),
            ("mri_m_per_km".into(), json!(overall.mri_m_per_km)),
            ("gd_n0_m3".into(), json!(gd)),
            ("waviness".into(), json!(w)),
        ];
        row.extend(super::metrics::ride_metrics(r).into_iter().map(|(k, v)| (k, json!(v))));
        runs.push(row);
        for s in &r.segments {
            let mut srow: Vec<(String, serde_json::Value)> = vec![
                ("road".into(), json!(job.road.name())),
                ("vehicle".into(), json!(job.vehicle)),
                ("speed_kmh".into(), json!(speed)),
                ("contact".into(), json!(contact)),
                ("start_m".into(), json!(s.start_m)),
                ("end_m".into(), json!(s.end_m)),
                ("mri_m_per_km".into(), json!(s.mri_m_per_km)),
            ];
            srow.extend(
                s.seats
                    .iter()
                    .map(|seat| (format!("{}.aw_m_s2", seat.name), json!(seat.aw_m_s2))),
            );
            srow.extend(s.tyres.iter().map(|t| {
                (
                    format!("{}.{}", t.wheel, super::metrics::DYNAMIC_FORCE_STD_N),
                    json!(t.dynamic_force_std_n),
                )
            }));
            segments.push(srow);
        }
    }
    Ok((runs, segments))
}

fn run_job(job: &Job, key: &str, m: &Manifest, vehicles: &Vehicles) -> Result<JobFile, Error> {
    let done = ride_job(job, m, vehicles, crate::ride::Record::Summary)?;
    let (runs, segments) = job_rows(job, m, &done)?;
    Ok(JobFile {
        key: key.to_string(),
        runs,
        segments,
        error: None,
        warnings: done.warnings,
    })
}

/// A job file written for `key`, failed or not.
fn read_job(path: &Path, key: &str) -> Option<JobFile> {
    let text = std::fs::read_to_string(path).ok()?;
    let f: JobFile = serde_json::from_str(&text).ok()?;
    (f.key == key).then_some(f)
}

/// A job that finished before with `key` and need not run again. A failed job is run again: its
/// failure may have been the environment's (a missing file since restored, a full disk).
fn finished_job(path: &Path, key: &str) -> bool {
    read_job(path, key).is_some_and(|f| f.error.is_none())
}

/// Builds a table from rows of (column, value) pairs: the union of the columns in order of first
/// appearance; numbers as numeric columns, strings as text columns; missing cells NaN or empty.
fn rows_table(rows: &[Vec<(String, serde_json::Value)>]) -> Table {
    // The columns in order of first appearance, and each row's cells by column (a row's first
    // cell of a name, as a search of the row would find it), in one pass over the cells.
    let mut names: Vec<&str> = Vec::new();
    let mut column_of: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    let mut columns: Vec<Vec<Option<&serde_json::Value>>> = Vec::new();
    for (ri, r) in rows.iter().enumerate() {
        for (k, v) in r {
            let c = *column_of.entry(k.as_str()).or_insert_with(|| {
                names.push(k.as_str());
                columns.push(vec![None; rows.len()]);
                names.len() - 1
            });
            columns[c][ri].get_or_insert(v);
        }
    }
    let mut t = Table::default();
    for (name, cells) in names.into_iter().zip(columns) {
        if cells.iter().flatten().any(|v| v.is_string()) {
            t = t.text(
                name,
                cells
                    .iter()
                    .map(|c| c.and_then(|v| v.as_str()).unwrap_or_default().to_string())
                    .collect(),
            );
        } else {
            t = t.number(
                name,
                cells
                    .iter()
                    .map(|c| c.and_then(|v| v.as_f64()).unwrap_or(f64::NAN))
                    .collect(),
            );
        }
    }
    t
}

/// Δ of every numeric metric of each run against the run with the first contact model at the
/// same road, vehicle and speed, in percent.
fn delta_rows(runs: &[Vec<(String, serde_json::Value)>], reference: &str) -> Vec<Vec<(String, serde_json::Value)>> {
    use serde_json::json;
    let get = |r: &Vec<(String, serde_json::Value)>, k: &str| r.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
    let key = |r: &Vec<(String, serde_json::Value)>| {
        ["road", "vehicle", "speed_kmh"]
            .map(|k| get(r, k).map_or(String::new(), |v| v.to_string()))
            .join("|")
    };
    let is_ref =
        |r: &Vec<(String, serde_json::Value)>| get(r, "contact").as_ref().and_then(|v| v.as_str()) == Some(reference);
    // Each reference run's cells by name (its first cell of a name, as a search finds it).
    fn cells(r: &[(String, serde_json::Value)]) -> std::collections::HashMap<&str, &serde_json::Value> {
        let mut by_name = std::collections::HashMap::new();
        for (k, v) in r {
            by_name.entry(k.as_str()).or_insert(v);
        }
        by_name
    }
    let bases: std::collections::HashMap<String, std::collections::HashMap<&str, &serde_json::Value>> =
        runs.iter().filter(|r| is_ref(r)).map(|r| (key(r), cells(r))).collect();
    let mut out = Vec::new();
    for r in runs {
        if is_ref(r) {
            continue;
        }
        let Some(base) = bases.get(&key(r)) else {
            continue;
        };
        let mut row: Vec<(String, serde_json::Value)> = Vec::new();
        for k in [
            "road",
            "vehicle",
            "speed_kmh",
            "contact",
            "mri_m_per_km",
            "gd_n0_m3",
            "waviness",
        ] {
            row.push((k.into(), get(r, k).unwrap_or(json!(null))));
        }
        // Every numeric column after the descriptive ones (road … waviness) is a metric.
        const DESCRIPTIVE: [&str; 10] = [
            "road",
            "vehicle",
            "speed_kmh",
            "contact",
            "length_m",
            "iri_left_m_per_km",
            "iri_right_m_per_km",
            "mri_m_per_km",
            "gd_n0_m3",
            "waviness",
        ];
        for (k, v) in r.iter().filter(|(k, _)| !DESCRIPTIVE.contains(&k.as_str())) {
            if let (Some(a), Some(b)) = (v.as_f64(), base.get(k.as_str()).and_then(|x| x.as_f64())) {
                let d = if b != 0.0 { 100.0 * (a / b - 1.0) } else { f64::NAN };
                row.push((format!("delta_{k}_pct"), json!(d)));
            }
        }
        out.push(row);
    }
    out
}

/// The file in a batch's output folder that says how the batch was asked for: the manifest, the
/// folder its paths are relative to and the working directory the batch ran in, so that any of
/// its jobs can be driven again with its time histories ([`Batch::reopen`], [`Batch::rerun`]):
/// a batch keeps each ride's numbers, not its series, which for a study over thousands of
/// profiles would take gigabytes.
pub const SAVED_BATCH: &str = "batch.json";

/// What [`SAVED_BATCH`] holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SavedBatch {
    manifest: Manifest,
    /// The manifest's explicit (profile, vehicle) jobs, which its TOML form does not carry.
    pairs: Vec<(String, String)>,
    /// The folder the manifest's paths are relative to, as given.
    base: PathBuf,
    /// The working directory the batch ran in (what a relative `base` is relative to).
    working_dir: PathBuf,
    /// The ridelab version that wrote it.
    ridelab: String,
}

/// The saved settings of the batch in `out_dir`.
fn read_saved(out_dir: &Path) -> Result<SavedBatch, Error> {
    let path = out_dir.join(SAVED_BATCH);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::io(
            format!(
                "{}: the batch's settings (a folder written by an older ridelab has none: run the batch again)",
                path.display()
            ),
            e,
        )
    })?;
    serde_json::from_str(&text).map_err(|e| Error::data_in(path.display(), e.to_string()))
}

/// How far a number of a job run again may be from the batch's (relative): the runs are
/// deterministic, so only a different machine's floating-point paths (the SIMD dispatch) may move
/// the last digits.
pub const RERUN_TOLERANCE: f64 = 1e-9;

/// The first difference between a saved value and the same value computed again, `at` naming where:
/// numbers within [`RERUN_TOLERANCE`] (relative to the larger), everything else equal.
pub fn first_difference(at: &str, saved: &serde_json::Value, again: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    match (saved, again) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64()?, b.as_f64()?);
            let close = (a - b).abs() <= RERUN_TOLERANCE * a.abs().max(b.abs());
            (!close).then(|| format!("{at}: saved {a}, computed again {b}"))
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                return Some(format!("{at}: {} saved items, {} computed again", a.len(), b.len()));
            }
            a.iter()
                .zip(b)
                .enumerate()
                .find_map(|(i, (x, y))| first_difference(&format!("{at}[{i}]"), x, y))
        }
        (Value::Object(a), Value::Object(b)) => {
            if let Some(k) = a
                .keys()
                .chain(b.keys())
                .find(|k| !(a.contains_key(*k) && b.contains_key(*k)))
            {
                return Some(format!("{at}.{k}: in one of the saved and the recomputed results only"));
            }
            a.iter()
                .find_map(|(k, x)| first_difference(&format!("{at}.{k}"), x, &b[k]))
        }
        _ => (saved != again).then(|| format!("{at}: saved {saved}, computed again {again}")),
    }
}

/// A batch over one output folder, in the three steps a distributed run needs apart: [`prepare`]
/// (the folder and each job's key), [`run_job`] (one job, into its job file; any process that
/// sees the inputs and the folder can run it) and [`assemble`] (the tables from the job files).
/// [`run_batch`] does the three in one process; the Python package's `ridelab.dask.run_batch`
/// runs each job as a task on a Dask cluster. A job's file is written atomically and carries its
/// key, so a job run twice (a worker that died after writing) leaves one file and one row set.
///
/// [`prepare`]: Batch::prepare
/// [`run_job`]: Batch::run_job
/// [`assemble`]: Batch::assemble
#[derive(Debug, Clone)]
pub struct Batch {
    manifest: Manifest,
    /// The folder the manifest's paths are relative to, as given.
    base: PathBuf,
    jobs: Vec<Job>,
    out_dir: PathBuf,
    /// The vehicles read for the jobs run in this process.
    vehicles: Arc<Vehicles>,
}

impl Batch {
    /// The batch of `manifest` (its paths relative to `base`) into `out_dir`: lists the jobs and
    /// checks their number, touching nothing on disk.
    pub fn new(manifest: &Manifest, base: &Path, out_dir: &Path) -> Result<Self, Error> {
        let jobs = manifest.jobs(base)?;
        if jobs.is_empty() {
            return Err(Error::InvalidRequest(format!(
                "no jobs: the manifest's roads ({}) hold no profile",
                manifest.profile_dirs.join(", ")
            )));
        }
        crate::limits::batch_jobs(jobs.len() as f64, "batch")?;
        Ok(Batch {
            manifest: manifest.clone(),
            base: base.to_path_buf(),
            jobs,
            out_dir: out_dir.to_path_buf(),
            vehicles: Arc::default(),
        })
    }

    /// The jobs, in table order.
    pub fn jobs(&self) -> &[Job] {
        &self.jobs
    }

    /// Job `index`'s name in the tables' messages: `ROAD with VEHICLE`.
    pub fn job_name(&self, index: usize) -> String {
        let job = &self.jobs[index];
        format!("{} with {}", job.road.name(), job.vehicle)
    }

    fn runs_dir(&self) -> PathBuf {
        self.out_dir.join("runs")
    }

    fn job_path(&self, index: usize) -> PathBuf {
        self.runs_dir().join(format!("{index:06}.json"))
    }

    /// Creates the output folders, removes the temporaries of an earlier run that was killed
    /// mid-write, and returns every job's key (what its result depends on: the inputs' contents
    /// and the settings; see [`Job`]), computed on all cores.
    pub fn prepare(&self) -> Result<Vec<String>, Error> {
        let runs_dir = self.runs_dir();
        std::fs::create_dir_all(&runs_dir)
            .map_err(|e| Error::io(format!("{}: cannot create", runs_dir.display()), e))?;
        crate::report::output::clean_stale_temporaries(&runs_dir);
        crate::report::output::clean_stale_temporaries(&self.out_dir);
        let working_dir = std::env::current_dir().map_err(|e| Error::io("batch: the working directory", e))?;
        let saved = SavedBatch {
            manifest: Manifest {
                pairs: Vec::new(),
                ..self.manifest.clone()
            },
            pairs: self.manifest.pairs.clone(),
            base: self.base.clone(),
            working_dir,
            ridelab: env!("CARGO_PKG_VERSION").to_string(),
        };
        let text = serde_json::to_string_pretty(&saved).map_err(|e| Error::output(SAVED_BATCH, e))?;
        crate::report::write_output(&self.out_dir.join(SAVED_BATCH), text.as_bytes())?;
        Ok(self.jobs.par_iter().map(|j| j.key(&self.manifest)).collect())
    }

    /// The working directory the batch whose results are in `out_dir` ran in (from its
    /// [`SAVED_BATCH`]): the relative paths of its manifest resolve against the process's working
    /// directory, so a caller in another one changes to it before [`reopen`](Batch::reopen).
    pub fn saved_working_dir(out_dir: &Path) -> Result<PathBuf, Error> {
        Ok(read_saved(out_dir)?.working_dir)
    }

    /// The batch whose results are in `out_dir`, from its [`SAVED_BATCH`], its manifest checked
    /// as a manifest file is (every value, the number of jobs) before its jobs are listed.
    /// Relative paths resolve against the working directory ([`Batch::saved_working_dir`]).
    pub fn reopen(out_dir: &Path) -> Result<Self, Error> {
        let saved = read_saved(out_dir)?;
        let manifest = Manifest {
            pairs: saved.pairs,
            ..saved.manifest
        };
        manifest.check(&out_dir.join(SAVED_BATCH))?;
        Batch::new(&manifest, &saved.base, out_dir)
    }

    /// The path of job `index`'s file.
    pub fn job_file(&self, index: usize) -> PathBuf {
        self.job_path(index)
    }

    /// Drives job `index` again, recording its time histories, and checks that it gives the
    /// numbers of its job file: every ride metric and segment value within [`RERUN_TOLERANCE`].
    /// Refuses a job that failed, has no file, or whose inputs or settings changed since (its
    /// key differs), naming which.
    pub fn rerun(&self, index: usize) -> Result<JobRides, Error> {
        let job = self.jobs.get(index).ok_or_else(|| {
            Error::InvalidRequest(format!("batch job {index}: the batch has {} jobs", self.jobs.len()))
        })?;
        let name = self.job_name(index);
        let path = self.job_path(index);
        let key = job.key(&self.manifest);
        let saved = read_job(&path, &key).ok_or_else(|| {
            Error::InvalidRequest(if path.is_file() {
                format!(
                    "{} ({name}): its road, vehicle or settings changed since the batch ran, or another ridelab \
                     version ran it; run the batch again first",
                    path.display()
                )
            } else {
                format!("{} ({name}): no result; run the batch first", path.display())
            })
        })?;
        if let Some(e) = saved.error {
            return Err(Error::InvalidRequest(format!(
                "{} ({name}) failed: {e}",
                path.display()
            )));
        }
        let done = ride_job(job, &self.manifest, &self.vehicles, crate::ride::Record::Series)?;
        let (runs, segments) = job_rows(job, &self.manifest, &done)?;
        let as_value = |rows: &Rows| {
            serde_json::Value::Array(
                rows.iter()
                    .map(|r| serde_json::Value::Object(r.iter().cloned().collect()))
                    .collect(),
            )
        };
        for (what, saved_rows, again) in [("runs", &saved.runs, &runs), ("segments", &saved.segments, &segments)] {
            if let Some(d) = first_difference(what, &as_value(saved_rows), &as_value(again)) {
                return Err(Error::InvalidRequest(format!(
                    "{} ({name}): driven again, the job does not give its saved numbers ({d})",
                    path.display()
                )));
            }
        }
        Ok(done)
    }

    /// Whether job `index` finished before with `key` (and need not run again). A failed job is
    /// run again: its failure may have been the environment's (a missing file since restored).
    pub fn is_finished(&self, index: usize, key: &str) -> bool {
        finished_job(&self.job_path(index), key)
    }

    /// Runs job `index` and writes its job file (atomically) under `key`. A road or model error
    /// is the job's result (recorded in the file and later in `failures.csv`), not an error
    /// here; only failing to write the file is.
    pub fn run_job(&self, index: usize, key: &str) -> Result<(), Error> {
        let job = self.jobs.get(index).ok_or_else(|| {
            Error::InvalidRequest(format!("batch job {index}: the manifest has {} jobs", self.jobs.len()))
        })?;
        let file = run_job(job, key, &self.manifest, &self.vehicles).unwrap_or_else(|e| JobFile {
            key: key.to_string(),
            runs: Vec::new(),
            segments: Vec::new(),
            error: Some(e.to_string()),
            warnings: Vec::new(),
        });
        let text = serde_json::to_string(&file).map_err(|e| Error::output(format!("batch job {index}"), e))?;
        crate::report::output::write_output_in_cleaned_folder(&self.job_path(index), text.as_bytes())
    }

    /// Assembles the runs, segments and deltas tables from the job files, in job order, and
    /// writes them (CSV and, with the `parquet` feature, Parquet) and `failures.csv`
    /// atomically. `keys` are [`prepare`](Batch::prepare)'s; `ran` is how many jobs ran now
    /// (for the summary). Every job's file must be there with its key.
    pub fn assemble(&self, keys: &[String], ran: usize) -> Result<BatchSummary, Error> {
        if keys.len() != self.jobs.len() {
            return Err(Error::InvalidRequest(format!(
                "batch: {} keys for {} jobs",
                keys.len(),
                self.jobs.len()
            )));
        }
        let mut runs = Vec::new();
        let mut segments = Vec::new();
        let mut failed = Vec::new();
        let mut warnings = Vec::new();
        // The job files read and parsed on all cores, then taken in job order (the first
        // missing one named, whichever thread met it first).
        let indices: Vec<usize> = (0..keys.len()).collect();
        let files: Vec<Option<JobFile>> = indices
            .par_iter()
            .map(|&i| read_job(&self.job_path(i), &keys[i]))
            .collect();
        for (i, f) in files.into_iter().enumerate() {
            let f = f.ok_or_else(|| {
                Error::output(
                    format!("batch job {i}"),
                    "its result file is missing or unreadable after the run",
                )
            })?;
            let name = self.job_name(i);
            if let Some(e) = f.error {
                failed.push((name.clone(), e));
            }
            warnings.extend(f.warnings.into_iter().map(|w| (name.clone(), w)));
            runs.extend(f.runs);
            segments.extend(f.segments);
        }
        let n_runs = runs.len();
        let mut written = Vec::new();
        let mut tables = Vec::new();
        for (name, rows) in [
            ("runs", &runs),
            ("segments", &segments),
            ("deltas", &delta_rows(&runs, &self.manifest.contacts[0])),
        ] {
            if rows.is_empty() {
                continue;
            }
            let t = rows_table(rows);
            for format in [TableFormat::Csv, TableFormat::Parquet] {
                #[cfg(not(feature = "parquet"))]
                if format == TableFormat::Parquet {
                    continue;
                }
                let path = self.out_dir.join(format!("{name}.{}", format.extension()));
                t.write(&path, format)?;
                written.push(path);
            }
            tables.push((name.to_string(), t));
        }
        let mut fails = String::from("job,error\n");
        for (j, e) in &failed {
            fails += &format!("\"{}\",\"{}\"\n", j.replace('"', "'"), e.replace('"', "'"));
        }
        let failures = self.out_dir.join("failures.csv");
        crate::report::write_output(&failures, fails.as_bytes())?;
        written.push(failures);
        Ok(BatchSummary {
            jobs: self.jobs.len(),
            ran,
            skipped: self.jobs.len() - ran,
            failed,
            runs: n_runs,
            written,
            warnings,
            tables,
        })
    }
}

/// Runs (or resumes) a batch into `out_dir` on all cores; `progress(done, total)` after each job.
pub fn run_batch(
    manifest: &Manifest,
    base: &Path,
    out_dir: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<BatchSummary, Error> {
    let batch = Batch::new(manifest, base, out_dir)?;
    let keys = batch.prepare()?;
    let total = keys.len();
    let todo: Vec<usize> = (0..total).filter(|&i| !batch.is_finished(i, &keys[i])).collect();
    let done = std::sync::atomic::AtomicUsize::new(total - todo.len());
    progress(total - todo.len(), total);
    todo.par_iter().try_for_each(|&i| -> Result<(), Error> {
        batch.run_job(i, &keys[i])?;
        let n = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        progress(n, total);
        Ok(())
    })?;
    batch.assemble(&keys, todo.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A batch's vehicles are read once per model text: the same file gives the vehicle
    /// resolved before, an edited one (a batch handle kept by a Dask worker between runs) is
    /// read anew, and a built-in name or a missing file as `load` gives them.
    #[test]
    fn a_batchs_vehicles_follow_an_edited_file() {
        let dir = std::env::temp_dir().join(format!("ridelab-vehicles-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("car.toml");
        let text = crate::vehicle::BUILT_IN
            .iter()
            .find(|(n, _)| *n == "golden-car")
            .unwrap()
            .1;
        std::fs::write(&file, text).unwrap();
        let reference = file.to_str().unwrap();
        let vehicles = Vehicles::default();
        let choice = SetChoice::Base;
        let first = vehicles.get(reference, &choice).unwrap();
        assert!(
            Arc::ptr_eq(&first, &vehicles.get(reference, &choice).unwrap()),
            "read once"
        );
        let heavier = text.replacen("sprung_mass = 250.0", "sprung_mass = 300.0", 1);
        assert_ne!(heavier, text, "the edit changes the model");
        std::fs::write(&file, &heavier).unwrap();
        let edited = vehicles.get(reference, &choice).unwrap();
        let fresh = crate::vehicle::load(reference).unwrap().resolve(&choice).unwrap();
        assert_eq!(
            format!("{:?}", *edited),
            format!("{fresh:?}"),
            "the edited file, read anew"
        );
        assert_ne!(format!("{:?}", *edited), format!("{:?}", *first));
        assert_eq!(
            format!("{:?}", *vehicles.get("golden-car", &choice).unwrap()),
            format!(
                "{:?}",
                crate::vehicle::load("golden-car").unwrap().resolve(&choice).unwrap()
            )
        );
        std::fs::remove_dir_all(&dir).unwrap();
        let missing = vehicles.get(reference, &choice).unwrap_err().to_string();
        assert!(
            missing.contains("neither a built-in model nor an existing file"),
            "{missing}"
        );
    }

    /// The job files are read on all cores, but a missing one is named as the loop in job order
    /// named it: the first, whichever thread meets a missing file first.
    #[test]
    fn a_missing_job_file_is_named_first_in_job_order() {
        let dir = std::env::temp_dir().join(format!("ridelab-assemble-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let manifest = dir.join("batch.toml");
        std::fs::write(
            &manifest,
            "vehicles = [\"golden-car\"]\nspeeds_kmh = [60]\n[[synthetic]]\nclass = \"B\"\ncount = 8\nlength_m = 40\nspacing_m = 0.05\nseed = 1\n",
        )
        .unwrap();
        let (m, base) = Manifest::read(&manifest).unwrap();
        let out = dir.join("out");
        let summary = run_batch(&m, &base, &out, &|_, _| {}).unwrap();
        assert_eq!((summary.jobs, summary.failed.len()), (8, 0));
        let batch = Batch::new(&m, &base, &out).unwrap();
        let keys = batch.prepare().unwrap();
        for i in [6, 2, 5] {
            std::fs::remove_file(batch.job_path(i)).unwrap();
        }
        for _ in 0..20 {
            let e = batch.assemble(&keys, 0).unwrap_err().to_string();
            assert!(e.contains("batch job 2:"), "{e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn first_difference_names_the_first_value_beyond_the_tolerance() {
        let saved = json!({"runs": [{"aw": 0.5, "name": "a"}, {"aw": 1.0, "name": "b"}]});
        let close = json!({"runs": [{"aw": 0.5 * (1.0 + 0.5e-9), "name": "a"}, {"aw": 1.0, "name": "b"}]});
        assert_eq!(first_difference("doc", &saved, &close), None);
        let far = json!({"runs": [{"aw": 0.5, "name": "a"}, {"aw": 1.0 + 2e-9, "name": "b"}]});
        let d = first_difference("doc", &saved, &far).unwrap();
        assert!(
            d.starts_with("doc.runs[1].aw: saved 1, computed again 1.000000002"),
            "{d}"
        );
        let renamed = json!({"runs": [{"aw": 0.5, "name": "a"}, {"aw": 1.0, "name": "c"}]});
        assert!(
            first_difference("doc", &saved, &renamed)
                .unwrap()
                .starts_with("doc.runs[1].name")
        );
        let shorter = json!({"runs": [{"aw": 0.5, "name": "a"}]});
        assert!(
            first_difference("doc", &saved, &shorter)
                .unwrap()
                .contains("2 saved items, 1 computed again")
        );
        let extra = json!({"runs": [{"aw": 0.5, "name": "a", "x": 1}, {"aw": 1.0, "name": "b"}]});
        assert!(
            first_difference("doc", &saved, &extra)
                .unwrap()
                .starts_with("doc.runs[0].x: in one of")
        );
        // A zero is equal to zero only; null (a NaN cell) to null only.
        assert_eq!(first_difference("z", &json!(0.0), &json!(0.0)), None);
        assert!(first_difference("z", &json!(0.0), &json!(1e-300)).is_some());
        assert!(first_difference("n", &json!(null), &json!(0.0)).is_some());
    }
}
