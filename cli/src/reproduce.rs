//! `ascent reproduce`: the command. It runs the thesis's experiments of the job catalogue
//! (`examples/jobs/thesis/catalogue.toml`) on a coordinator and writes `DIR/REPORT.md`.
//!
//! * Selection: `--set NAME` (a catalogue set), `--all` (set `standard`), `--quick` (set `quick`
//!   with each case's `quick_generations` and one seed unless `--seeds`), `--case ID` (repeatable).
//! * Jobs go to `--coordinator URL` / `ASCENT_COORDINATOR`, or else to a local coordinator with two
//!   workers started like `ascent demo` and stopped afterwards. One job runs at a time, so the
//!   wall time of a job is the wall time of that job alone on the workers.
//! * Resumable: every ended job is stored as `DIR/runs/<case>-<seed>/result.json` with the hash of
//!   the submitted spec (`spec::spec_hash`, the workspace's one spec hash: SHA-256 of the
//!   canonical JSON). A rerun skips jobs whose stored result succeeded with the same hash; a
//!   changed spec (catalogue edit, other generations) is run again. Runs stored before it was
//!   the one hash carry an FNV-1a string in their `spec_hash` field; [`ascent_thesis::store::plan_for`] compares
//!   hashes recomputed from the stored spec, so they still count as their job's.
//! * Shared runs: cases that submit the same computation (the same spec but for its `name`,
//!   `spec::compute_hash`, e.g. CH2, Thr-S1 and CN3.8 all fly `ch2.toml`) are run once per seed; the
//!   others store a copy marked `shared_from` with the case that ran it.
//! * The report ([`ascent_thesis::report`]) is regenerated from whatever is stored, after every run and
//!   with `--report-only`.
//!
//! Must never: delete a stored result other than by replacing it with a newer run of the same
//!
//! The catalogue, plan, store, runner and report are the crate `ascent-thesis`; this module
//! holds the command's arguments, connects to (or starts) the coordinator and calls into it.

use crate::local::LocalCluster;
use anyhow::{Context, Result};
use ascent_thesis::catalogue::{find_catalogue, Catalogue};
use ascent_thesis::plan::{plan_job, PlannedJob, Selection};
use ascent_thesis::report;
use ascent_thesis::runner;
use ascent_thesis::store::{plan_runs, runs_dir, RunPlan};
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Catalogue set to run (see `sets` in catalogue.toml).
    #[arg(long, conflicts_with_all = ["all", "quick"])]
    set: Option<String>,
    /// Run the set `standard` (the thesis's experiments at their settings).
    #[arg(long, conflicts_with = "quick")]
    all: bool,
    /// Run the set `quick`: each case's `quick_generations`, one seed unless --seeds.
    #[arg(long)]
    quick: bool,
    /// Only these case ids (repeatable; within the chosen set, or any case without a set).
    #[arg(long = "case", value_name = "ID")]
    cases: Vec<String>,
    /// Seeds, space or comma separated (default: the thesis's three; --quick: the first).
    #[arg(long)]
    seeds: Option<String>,
    /// Coordinator URL; without it a local coordinator and two workers are started.
    #[arg(long, env = "ASCENT_COORDINATOR")]
    coordinator: Option<String>,
    /// With --coordinator: the client token (--token-file, or ASCENT_TOKEN, or
    /// ASCENT_CLIENT_TOKEN) and TLS (--tls-ca for an https:// coordinator, --tls-cert and
    /// --tls-key for mutual TLS), as for `ascent submit`. The local coordinator started without
    /// --coordinator runs on loopback without tokens or TLS.
    #[command(flatten)]
    auth: crate::service::ClientAuth,
    /// Output directory: runs/ (stored results), figures/, REPORT.md.
    #[arg(long)]
    out: PathBuf,
    /// Catalogue file (default: examples/jobs/thesis/catalogue.toml of the current directory or
    /// of the source tree).
    #[arg(long)]
    catalogue: Option<PathBuf>,
    /// Do not run anything: write the report from the stored results.
    #[arg(long)]
    report_only: bool,
    /// List the selected jobs and whether a stored result is reused, then stop.
    #[arg(long)]
    dry_run: bool,
    /// Threads of each local worker.
    #[arg(long, default_value_t = 1)]
    worker_threads: usize,
    /// Stop after this many jobs were run in this invocation (the rest stays for a rerun).
    #[arg(long)]
    max_jobs: Option<usize>,
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")
}

/// Runs the jobs that need running, storing each result as it ends. Returns the number run.
/// Without `coordinator`, starts a local coordinator and two workers (`who` labels its
/// lines) and stops them before returning.
pub fn run_jobs(
    who: &str,
    out: &Path,
    jobs: &[&PlannedJob],
    coordinator: Option<&str>,
    auth: &crate::service::ClientAuth,
    worker_threads: usize,
) -> Result<usize> {
    if jobs.is_empty() {
        return Ok(0);
    }
    let (token, tls) = match coordinator {
        Some(_) => match auth.load()? {
            (None, tls) => (
                ascent_net::auth::load_token(None, "ASCENT_CLIENT_TOKEN")?,
                tls,
            ),
            loaded => loaded,
        },
        None => (None, None),
    };
    let local = match coordinator {
        Some(_) => None,
        None => Some(LocalCluster::start(who, None, 2, worker_threads)?),
    };
    let url = coordinator
        .map(str::to_string)
        .or_else(|| local.as_ref().map(|l| l.url.clone()))
        .context("no coordinator")?;
    let label = if local.is_some() {
        "local".to_string()
    } else {
        url.clone()
    };
    let rt = runtime()?;
    let result = rt.block_on(async {
        let mut c = crate::service::connect_with(&url, token, tls).await?;
        let want = if local.is_some() { 2 } else { 1 };
        runner::run_on(
            &mut c,
            &url,
            &label,
            want,
            out,
            jobs,
            crate::local::interrupted,
        )
        .await
    });
    drop(local);
    result
}

pub fn run_reproduce(a: ReproduceArgs) -> Result<()> {
    let t0 = Instant::now();
    let cat_path = find_catalogue(a.catalogue.as_deref())?;
    let cat = Catalogue::load(&cat_path)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let sel = if a.report_only && a.set.is_none() && !a.all && !a.quick && a.cases.is_empty() {
        None
    } else {
        Some(Selection::choose(
            a.set.as_deref(),
            a.all,
            a.quick,
            &a.cases,
            a.seeds.as_deref(),
        )?)
    };
    let mut planned = Vec::new();
    if let Some(sel) = &sel {
        for case in sel.cases(&cat)? {
            for &seed in &sel.seeds {
                planned.push(plan_job(&cat, case, seed, sel.quick)?);
            }
        }
    }
    let RunPlan {
        mut to_run,
        reused,
        shared,
    } = plan_runs(&a.out, &planned, a.dry_run, !a.dry_run && !a.report_only)?;
    if let Some(m) = a.max_jobs {
        // Count computations: a case sharing an earlier one's computation costs nothing.
        let mut seen: Vec<(u64, &str)> = Vec::new();
        to_run.retain(|j| {
            let key = (j.seed, j.compute_hash.as_str());
            if seen.contains(&key) {
                return seen.len() <= m;
            }
            seen.push(key);
            seen.len() <= m
        });
    }
    if a.dry_run {
        eprintln!(
            "{} jobs selected: {} stored and reused, {} shared with another case's run, {} to run",
            planned.len(),
            reused,
            shared,
            to_run.len()
        );
        return Ok(());
    }
    let mut run_err = None;
    let mut ran = 0;
    if !a.report_only {
        eprintln!(
            "reproduce: {} jobs selected, {} reused from {}, {} shared with another case's run, {} to run",
            planned.len(),
            reused,
            runs_dir(&a.out).display(),
            shared,
            to_run.len()
        );
        match run_jobs(
            "reproduce",
            &a.out,
            &to_run,
            a.coordinator.as_deref(),
            &a.auth,
            a.worker_threads,
        ) {
            Ok(n) => ran = n,
            Err(e) => run_err = Some(e),
        }
    }
    let meta = report::ReportMeta {
        command: std::iter::once("ascent".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
        selection: sel.clone(),
        planned: planned
            .iter()
            .map(|j| (j.case.clone(), j.seed, j.hash.clone()))
            .collect(),
        ran_now: ran,
        session_wall_s: t0.elapsed().as_secs_f64(),
    };
    let report = report::write_report(&a.out, &cat, &meta)?;
    eprintln!("report written to {}", report.display());
    if let Some(e) = run_err {
        return Err(e);
    }
    Ok(())
}
