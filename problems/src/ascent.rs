//! Adapter from the simulator's ascent problems ([`ascent_shared::ascent::AscentProblem`]) to
//! [`RawProblem`]: the raw vector is the simulator's full vector of named components
//! ([`ascent_shared::objectives::RAW_NAMES`]: costs, penalties, f1..f7 of Table 7.1 and
//! diagnostics), so the coordinator can compose any stage's objectives and report every result
//! on the evaluation objectives. Pure: no I/O.

use crate::raw::{RawEvaluation, RawProblem};
use crate::{AscentSpec, SpecError};
use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::{Bounds, EvalError, Problem};
use std::sync::Arc;

struct AscentRaw {
    problem: AscentProblem,
    names: Vec<String>,
    default_objectives: Vec<String>,
}

impl RawProblem for AscentRaw {
    fn bounds(&self) -> &Bounds {
        self.problem.bounds()
    }
    fn raw_names(&self) -> &[String] {
        &self.names
    }
    fn default_objectives(&self) -> Vec<String> {
        self.default_objectives.clone()
    }
    fn evaluate(&self, x: &[f64]) -> Result<RawEvaluation, EvalError> {
        let e = self.problem.evaluate(x)?;
        Ok(RawEvaluation {
            raw: e.raw,
            feasible: e.feasible,
        })
    }
}

/// The simulator configuration of an ascent problem table (unknown settings refused).
pub fn config(spec: &AscentSpec) -> Result<AscentConfig, SpecError> {
    if !spec.contains_key("phase") {
        return Err(SpecError {
            field: "problem.ascent.phase".into(),
            message: "is missing (take-off, acceleration, pull-up or mission)".into(),
        });
    }
    let obj: serde_json::Map<String, serde_json::Value> =
        spec.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    serde_json::from_value(serde_json::Value::Object(obj)).map_err(|e| SpecError {
        field: "problem.ascent".into(),
        message: e.to_string(),
    })
}

/// Builds an ascent problem, with an optional bounds override.
pub fn build(spec: &AscentSpec, bounds: Option<&Bounds>) -> Result<Arc<dyn RawProblem>, SpecError> {
    let cfg = config(spec)?;
    let mut problem = AscentProblem::new(cfg).map_err(|e| SpecError {
        field: "problem.ascent".into(),
        message: e.to_string(),
    })?;
    if let Some(b) = bounds {
        problem = problem.with_bounds(b.clone()).map_err(|e| SpecError {
            field: "problem.bounds".into(),
            message: e.to_string(),
        })?;
    }
    let names = problem.raw_names().iter().map(|s| s.to_string()).collect();
    let default_objectives = problem.objective_set().names();
    Ok(Arc::new(AscentRaw {
        problem,
        names,
        default_objectives,
    }))
}
