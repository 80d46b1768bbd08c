//! Problems as the service sees them: a [`RawProblem`] maps a decision vector to its full raw
//! objective vector (named by [`RawProblem::raw_names`]) and a feasibility flag. Workers
//! evaluate raw vectors; the coordinator composes each stage's objectives from them. Pure: no
//! I/O.

use ascent_shared::{Bounds, EvalError};

/// One evaluation: the raw objective vector and whether every constraint is met.
#[derive(Debug, Clone, PartialEq)]
pub struct RawEvaluation {
    pub raw: Vec<f64>,
    pub feasible: bool,
}

/// A problem that returns raw objective vectors.
pub trait RawProblem: Send + Sync {
    fn bounds(&self) -> &Bounds;
    fn raw_names(&self) -> &[String];
    /// Objectives optimised when a job gives no stages.
    fn default_objectives(&self) -> Vec<String>;
    fn evaluate(&self, x: &[f64]) -> Result<RawEvaluation, EvalError>;
}

/// What the coordinator needs to know about a problem without evaluating it.
#[derive(Debug, Clone)]
pub struct ProblemInfo {
    pub bounds: Bounds,
    pub raw_names: Vec<String>,
    pub default_objectives: Vec<String>,
}
