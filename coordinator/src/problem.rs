//! Problems as the service sees them: a [`RawProblem`] maps a decision vector to its full raw
//! objective vector (named by [`RawProblem::raw_names`]) and a feasibility flag. Workers
//! evaluate raw vectors; the coordinator composes each stage's objectives from them. Built
//! from a [`ProblemSpec`]. Pure: no I/O.

use crate::spec::{ProblemSpec, SpecError};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::{Bounds, EvalError, Problem};
use std::sync::Arc;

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

struct BenchmarkRaw {
    problem: Benchmark,
    bounds: Bounds,
    names: Vec<String>,
}

impl RawProblem for BenchmarkRaw {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn raw_names(&self) -> &[String] {
        &self.names
    }
    fn default_objectives(&self) -> Vec<String> {
        self.names.clone()
    }
    fn evaluate(&self, x: &[f64]) -> Result<RawEvaluation, EvalError> {
        // The job's bounds may be narrower than the benchmark's own; check both.
        self.bounds.check(x)?;
        let raw = self.problem.fitness(x)?;
        Ok(RawEvaluation {
            raw,
            feasible: true,
        })
    }
}

/// Checks job-given bounds field by field: errors name the entry, e.g.
/// `problem.bounds.lower[3]: must be finite, got NaN`.
pub fn check_bounds(field: &str, b: &Bounds) -> Result<(), SpecError> {
    let e = |f: String, m: String| SpecError {
        field: f,
        message: m,
    };
    if b.lower.len() != b.upper.len() {
        return Err(e(
            format!("{field}.upper"),
            format!(
                "has {} entries but {field}.lower has {}: the bounds must have the same length",
                b.upper.len(),
                b.lower.len()
            ),
        ));
    }
    if b.lower.is_empty() {
        return Err(e(
            field.into(),
            "dimension is 0: lower and upper are empty (omit bounds to use the problem's own)"
                .into(),
        ));
    }
    for (i, (&lo, &hi)) in b.lower.iter().zip(&b.upper).enumerate() {
        if !lo.is_finite() {
            return Err(e(
                format!("{field}.lower[{i}]"),
                format!("must be finite, got {lo}"),
            ));
        }
        if !hi.is_finite() {
            return Err(e(
                format!("{field}.upper[{i}]"),
                format!("must be finite, got {hi}"),
            ));
        }
        if lo > hi {
            return Err(e(
                format!("{field}.lower[{i}]"),
                format!("must be <= upper[{i}] = {hi}, got {lo}"),
            ));
        }
    }
    Ok(())
}

fn check_override(field: &str, own: &Bounds, given: &Bounds) -> Result<(), SpecError> {
    check_bounds(field, given)?;
    if given.dim() != own.dim() {
        return Err(SpecError {
            field: field.into(),
            message: format!(
                "has dimension {} but the problem has {}",
                given.dim(),
                own.dim()
            ),
        });
    }
    Ok(())
}

/// Builds the problem of a spec. Errors name the field.
pub fn build_problem(spec: &ProblemSpec) -> Result<Arc<dyn RawProblem>, SpecError> {
    match (&spec.benchmark, &spec.ascent) {
        (Some(_), Some(_)) => Err(SpecError {
            field: "problem".into(),
            message: "give either problem.benchmark or problem.ascent, not both".into(),
        }),
        (None, None) => Err(SpecError {
            field: "problem".into(),
            message: "needs problem.benchmark or problem.ascent".into(),
        }),
        (Some(b), None) => {
            let kind = BenchmarkKind::parse(&b.name).ok_or_else(|| SpecError {
                field: "problem.benchmark.name".into(),
                message: format!(
                    "unknown benchmark `{}`; known: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2",
                    b.name
                ),
            })?;
            let n_obj = if b.n_obj == 0 {
                if kind.is_zdt() {
                    2
                } else {
                    3
                }
            } else {
                b.n_obj as usize
            };
            let dim = if b.dim == 0 {
                kind.default_dim(n_obj)
            } else {
                b.dim as usize
            };
            let problem = Benchmark::with_dims(kind, dim, n_obj).map_err(|e| SpecError {
                field: "problem.benchmark".into(),
                message: e.to_string(),
            })?;
            let bounds = match &spec.bounds {
                Some(given) => {
                    check_override("problem.bounds", problem.bounds(), given)?;
                    given.clone()
                }
                None => problem.bounds().clone(),
            };
            let names = (1..=n_obj).map(|i| format!("f{i}")).collect();
            Ok(Arc::new(BenchmarkRaw {
                problem,
                bounds,
                names,
            }))
        }
        (None, Some(a)) => {
            if let Some(b) = &spec.bounds {
                check_bounds("problem.bounds", b)?;
            }
            crate::ascent_problem::build(a, spec.bounds.as_ref())
        }
    }
}

/// Bounds, raw names and default objectives of a spec's problem.
pub fn problem_info(spec: &ProblemSpec) -> Result<ProblemInfo, SpecError> {
    let p = build_problem(spec)?;
    Ok(ProblemInfo {
        bounds: p.bounds().clone(),
        raw_names: p.raw_names().to_vec(),
        default_objectives: p.default_objectives(),
    })
}
