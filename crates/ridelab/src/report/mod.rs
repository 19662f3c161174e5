//! Reports: result tables built once for every presentation ([`rows`]), tables as files (CSV,
//! Parquet), plots (SVG), the self-contained HTML ride report (computed by `data`, drawn by
//! `html`, its figures along the road interactive by `interactive`), the batch report
//! ([`batch`]; these with feature `plots`), and file output that never damages what is at the
//! path ([`output`]).

#[cfg(feature = "plots")]
pub mod batch;
#[cfg(feature = "plots")]
pub(crate) mod data;
#[cfg(feature = "plots")]
pub mod html;
#[cfg(feature = "plots")]
pub(crate) mod interactive;
pub mod output;
#[cfg(feature = "plots")]
pub mod plot;
pub mod rows;
pub mod table;

pub use output::write_output;
