//! What the commands that drive share: the road of `--road` or `--bump`, speed checks and the
//! progress bar. The studies themselves are the library's (`ridelab::study`).

use super::args::{RoadArgs, RoadSource};
use indicatif::{ProgressBar, ProgressStyle};
use ridelab::ride::Road;
use ridelab::road::{Event, Profile};

/// A road for a vehicle at a speed.
pub enum RoadInput {
    /// One profile for every run.
    Fixed(Profile),
    /// An event laid out for each vehicle and speed.
    Bump(Event),
}

impl RoadInput {
    /// Reads `--road` or takes the event of `--bump` (the reading options are checked either way).
    pub fn from_args(a: &RoadArgs) -> anyhow::Result<Self> {
        let read = a.read.options()?;
        Ok(match &a.source {
            RoadSource::Road(r) => RoadInput::Fixed(super::ride::load_road(r, &read)?),
            RoadSource::Bump(b) => RoadInput::Bump(b.value),
        })
    }
}

/// The library's road of `--road` or `--bump`.
pub fn road(a: &RoadArgs) -> anyhow::Result<Road> {
    Ok(match RoadInput::from_args(a)? {
        RoadInput::Fixed(p) => Road::Profile(p),
        RoadInput::Bump(e) => Road::Event(e),
    })
}

/// [`ridelab::study::check_speeds`].
pub fn check_speeds(speeds: &[f64]) -> anyhow::Result<()> {
    Ok(ridelab::study::check_speeds(speeds)?)
}

pub fn bar(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:30}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, ETA {{eta}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}
