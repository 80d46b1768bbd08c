//! The adapter from the simulator's ascent problems to [`RawProblem`](crate::problem::RawProblem).
//! The code lives in `ascent_problems::ascent`; this module re-exports it under its old path.

pub use ascent_problems::ascent::{build, config};
