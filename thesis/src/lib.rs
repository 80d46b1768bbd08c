//! `ascent-thesis`: the reproduction of the thesis's experiments, as `ascent reproduce` runs
//! it. The CLI keeps only the command (its arguments, connecting to or starting a
//! coordinator); everything else is here.
//!
//! The modules form a DAG, each depending only on those before it (arrows point at what a
//! module uses):
//!
//! ```text
//! catalogue                       the job catalogue, the thesis's seeds
//!   <- plan                       selection, planned jobs and their spec hashes
//!        <- store                 stored results (runs/<case>-<seed>/result.json), resume plan
//!             <- runner           submit, follow and store jobs on a coordinator
//!             <- report::common   the rule, per-run views, thesis values, formatting
//!                  <- report::{checks, fitness, mission, shrink}   the report's sections
//!                       <- report                the hub: REPORT.md and its figures
//! ```
//!
//! (`testutil`, test builds only, depends on `catalogue` alone.) No module imports one
//! below it; `report::fitness` and `report::checks` share their helpers through
//! `report::common`, not through each other.

pub mod catalogue;
pub mod plan;
pub mod report;
pub mod runner;
pub mod store;

#[cfg(test)]
pub(crate) mod testutil;
