//! # ascent-problems
//!
//! Problems as the Ascent service sees them, shared by the coordinator, the worker and the CLI:
//!
//! - [`spec`]: the problem part of a job spec ([`ProblemSpec`]: a benchmark or an ascent table,
//!   optional bounds), as TOML/JSON (serde) and protobuf;
//! - [`bounds`]: the one check of job-given bounds, with errors that name the entry;
//! - [`raw`]: [`RawProblem`], a problem that maps a decision vector to its full raw objective
//!   vector and a feasibility flag;
//! - [`build`]: [`build_problem`], the [`RawProblem`] of a spec (benchmarks here, ascent problems
//!   through [`ascent`]).
//!
//! Errors are [`SpecError`]s that name the field of the job spec. Pure: no I/O.

pub mod ascent;
pub mod bounds;
pub mod build;
pub mod error;
pub mod raw;
pub mod spec;

pub use bounds::{check_bounds, check_override};
pub use build::{build_problem, problem_info};
pub use error::SpecError;
pub use raw::{ProblemInfo, RawEvaluation, RawProblem};
pub use spec::{AscentSpec, BenchmarkSpec, ProblemSpec};
