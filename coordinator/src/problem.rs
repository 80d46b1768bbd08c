//! Problems as raw-objective evaluators, built from a [`ProblemSpec`](crate::spec::ProblemSpec).
//! The code lives in the `ascent-problems` crate (shared with the worker); this module re-exports
//! it under its old path.

pub use ascent_problems::{
    build_problem, check_bounds, problem_info, ProblemInfo, RawEvaluation, RawProblem,
};
