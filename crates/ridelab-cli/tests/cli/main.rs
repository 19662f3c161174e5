//! End-to-end tests of the `ridelab` binary, one module per command (JSON documents, exit codes
//! and error messages), the hostile-input campaign, the README's commands and the HTML report in
//! a browser. [`common`] runs the binary.

mod bad_requests;
mod batch;
mod browser;
mod calibrate;
mod comfort;
mod common;
mod demo;
mod hostile;
mod models;
mod modes;
mod readme;
mod report;
mod response;
mod ride;
mod road;
mod sources;
mod ss;
mod sweep;
mod weighting;
