//! The archipelago as the coordinator uses it: [`ascent_moo::archipelago`] (topologies,
//! migration, shrinks, stage switches) and [`ascent_moo::run`] (the one sync generation loop),
//! re-exported, plus what ties them to a job spec: the islands and the in-process run of a
//! validated job.

pub use ascent_moo::archipelago::*;
pub use ascent_moo::run::{
    failed_outcome, run_in_process, Asks, Boundary, InProcessRun, IslandState, Plan, RawEntry,
    RawEvaluator, Run, RunError, RunState, StageStart,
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

/// [`run_spec_in_process`], then the spec's `[refine]` refinement (if any) from the run's
/// result front, evaluated in process ([`ascent_moo::refine::refine_in_process`]): the
/// reference of the refinement's e2e tests.
pub fn run_and_refine_in_process(
    spec: &JobSpec,
) -> Result<(InProcessRun, Option<ascent_moo::refine::Refinement>), String> {
    use ascent_moo::refine;
    let run = run_spec_in_process(spec)?;
    let valid = spec.validate().map_err(|e| e.to_string())?;
    let Some(cfg) = valid.refine.clone() else {
        return Ok((run, None));
    };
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
    let starts = refine::rank_starts(&cfg, refine::front_candidates(&run.islands));
    let r = refine::Refinement::new(cfg, valid.info.bounds.clone(), starts)?;
    let r = refine::refine_in_process(r, &mut eval)?;
    Ok((run, Some(r)))
}
