//! `ascent experiment FILE.toml`: a policy experiment stated in one file (docs/experiments.md),
//! run on a coordinator (`--coordinator URL`, with the token and TLS options of the other
//! client subcommands) or on a local coordinator with two workers started like `ascent
//! reproduce`, and summarised in `OUT/EXPERIMENT.md` with a figure ([`crate::experiment_report`]).
//!
//! * The file names a base job (`base = "job.toml"`, relative to the file, or an inline
//!   `[base]` table), the variants (`[[variant]]`: a `name` and any job keys, merged into the
//!   base: tables key by key, everything else replaced), the seeds, the budget in evaluations,
//!   the baseline variant and the hypervolume levels of "evaluations to reach".
//! * The budget sets every job's `stop.max_evaluations`, and `stop.generations` to the
//!   budget over the variant's total population, rounded up (stages scaled with it,
//!   [`plan::scale_generations`]), so variants of other island counts and populations
//!   spend the same evaluations.
//! * The jobs are planned, stored and resumed by `ascent-thesis`'s machinery ([`plan`],
//!   [`store`], run by [`reproduce::run_jobs`]): each run is
//!   `OUT/runs/<variant>-<seed>/result.json` with its spec hash, a stored run of the same spec is
//!   not run again, variants that are the same computation share one run.
//! * The file is parsed and checked in [`crate::experiment_file`]; this module is the command.
//!
//! Must never: panic on a bad file (every error names the field or the variant), or run a job
//! whose variant is invalid (all variants are checked before anything runs).

use crate::experiment_file::{default_out, Experiment, Overrides};
use crate::reproduce;
use anyhow::{Context, Result};
use ascent_thesis::plan;
use ascent_thesis::store;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// The experiment file (TOML; docs/experiments.md).
    file: PathBuf,
    /// Output directory: runs/ (stored results), EXPERIMENT.md, the figures. Default:
    /// `experiment-<name>` in the current directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Coordinator URL; without it a local coordinator and two workers are started.
    #[arg(long, env = "ASCENT_COORDINATOR")]
    coordinator: Option<String>,
    /// With --coordinator: the client token and TLS settings, as for `ascent submit`.
    #[command(flatten)]
    auth: crate::service::ClientAuth,
    /// List what would run (variant x seed, spec hash, stored or to run), then stop.
    #[arg(long)]
    dry_run: bool,
    /// Do not run anything: write EXPERIMENT.md and the figures from the stored runs.
    #[arg(long, conflicts_with = "dry_run")]
    report_only: bool,
    /// Threads of each local worker.
    #[arg(long, default_value_t = 1)]
    worker_threads: usize,
    /// Seeds instead of the file's `seeds`, space or comma separated (e.g. a quick check with
    /// one seed; the runs are other specs only if the budget changes too).
    #[arg(long)]
    seeds: Option<String>,
    /// Evaluations per run instead of the file's `budget` (e.g. a quick check).
    #[arg(long)]
    budget: Option<u64>,
}

pub fn run_experiment(a: ExperimentArgs) -> Result<()> {
    let over = Overrides {
        seeds: a.seeds.as_deref().map(plan::parse_seeds).transpose()?,
        budget: a.budget,
    };
    let exp = Experiment::load(&a.file, &over)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(default_out(&exp.name)));
    let planned = exp.plan();
    let plan = store::plan_runs(&out, &planned, a.dry_run, !a.dry_run && !a.report_only)?;
    let summary = format!(
        "{} variants x {} seeds = {} runs of {} evaluations: {} stored and reused, {} shared with another variant's run, {} to run",
        exp.variants.len(),
        exp.seeds.len(),
        planned.len(),
        exp.budget,
        plan.reused,
        plan.shared,
        plan.to_run.len()
    );
    if a.dry_run {
        eprintln!("{summary}");
        return Ok(());
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let mut run_err = None;
    if !a.report_only {
        eprintln!("experiment {}: {summary}", exp.name);
        if let Err(e) = reproduce::run_jobs(
            "experiment",
            &out,
            &plan.to_run,
            a.coordinator.as_deref(),
            &a.auth,
            a.worker_threads,
        ) {
            run_err = Some(e);
        }
    }
    let report = crate::experiment_report::write(&out, &exp, &planned)?;
    eprintln!("experiment report written to {}", report.display());
    match run_err {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
