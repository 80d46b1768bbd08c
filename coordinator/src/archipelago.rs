//! The archipelago as the coordinator uses it: [`ascent_moo::archipelago`] (topologies,
//! migration, shrinks, stage switches) and [`ascent_moo::run`] (the one sync generation loop),
//! re-exported, plus what ties them to a job spec: the islands and the in-process run of a
//! validated job.

pub use ascent_moo::archipelago::*;
pub use ascent_moo::run::{
    failed_outcome, run_in_process, Asks, Boundary, InProcessRun, Plan, RawEvaluator, Run,
    RunError, StageStart,
};

use crate::spec::{JobSpec, ValidJob};

/// Builds the islands of a validated job.
pub fn islands_of(valid: &ValidJob) -> Result<Vec<IslandRun>, String> {
    build_islands(
        &valid.islands,
        &valid.info.bounds,
        valid.stages[0].exprs.len(),
    )
}

/// [`run_in_process`] for a spec, evaluating with the coordinator's own problem code (the code
/// the workers run); a failed evaluation gets the job loop's penalty raw vector
/// ([`failed_outcome`]). The reference of the e2e tests.
pub fn run_spec_in_process(spec: &JobSpec) -> Result<InProcessRun, String> {
    let valid = spec.validate().map_err(|e| e.to_string())?;
    let problem = crate::problem::build_problem(&spec.problem).map_err(|e| e.to_string())?;
    let n_raw = valid.info.raw_names.len();
    let mut eval = |xs: &[Vec<f64>]| -> Vec<(Vec<f64>, bool)> {
        xs.iter()
            .map(|x| match problem.evaluate(x) {
                Ok(e) => (e.raw, e.feasible),
                Err(_) => failed_outcome(n_raw),
            })
            .collect()
    };
    run_in_process(valid.plan(), &mut eval)
}
