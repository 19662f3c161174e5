//! The library's integration tests, one binary (as ripgrep does): one link of the library and its
//! dependencies instead of one per file. Each module is one former test file; `common` holds the
//! helpers they share. Data files stay in `tests/data/`, found via `CARGO_MANIFEST_DIR`.

mod common;

mod catalogue;
mod closed_form;
mod comfort;
mod contact;
mod events;
mod fuzz_readers;
mod golden_car;
mod localized;
mod plots;
mod properties;
mod refusals;
mod ride;
mod roads;
mod simulation;
mod study;
mod table;
mod validation;
