//! Fault injection for the reliability tests (docs/reliability.md). Off unless the
//! `ASCENT_WORKER_FAULTS` environment variable is set; a production worker never sets it.

/// Called with every batch before it is evaluated. With no fault configured it does nothing.
pub fn before_batch(_xs: &[Vec<f64>]) {}
