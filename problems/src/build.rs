//! Building the [`RawProblem`] of a [`ProblemSpec`]: a benchmark of the simulator crate
//! ([`ascent_shared::benchmarks`]) with optional narrower bounds, or an ascent problem
//! ([`crate::ascent`]). Errors name the field. Pure: no I/O.

use crate::bounds::{check_bounds, check_override};
use crate::raw::{ProblemInfo, RawEvaluation, RawProblem};
use crate::{ProblemSpec, SpecError};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::{Bounds, EvalError, Problem};
use std::sync::Arc;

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
        self.problem.kind().default_objectives(self.names.len())
    }
    fn evaluate(&self, x: &[f64]) -> Result<RawEvaluation, EvalError> {
        // The job's bounds may be narrower than the benchmark's own; check both.
        self.bounds.check(x)?;
        let raw = self.problem.fitness(x)?;
        // ZDT and DTLZ: always; the constrained benchmarks: v = 0.
        let feasible = self.problem.feasible(&raw);
        Ok(RawEvaluation { raw, feasible })
    }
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
                    "unknown benchmark `{}`; known: {}",
                    b.name,
                    BenchmarkKind::KNOWN
                ),
            })?;
            let n_obj = if b.n_obj == 0 {
                kind.default_n_obj()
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
            let names = kind.raw_names(n_obj);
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
            crate::ascent::build(a, spec.bounds.as_ref())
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
