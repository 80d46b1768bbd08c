//! The runner: submits planned jobs to a coordinator one at a time, follows them with live
//! progress, and stores each result as it ends ([`run_on`]). Connecting (token, TLS) and
//! starting a local coordinator are the caller's (the CLI's `ascent reproduce` and
//! `ascent experiment`).
//!
//! Depends on [`crate::plan`] and [`crate::store`].

use crate::plan::PlannedJob;
use crate::store::{
    evaluation_history, load_average, plan_for, store_shared, write_stored, Plan, StoredRun,
};
use anyhow::{anyhow, bail, Result};
use ascent_net::AuthChannel as Channel;
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use ascent_spec::JobSpec;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::future::Future;
use std::io::IsTerminal;
use std::path::Path;
use std::time::{Duration, Instant};

/// `[a, b, ..]` with four significant decimals (as the CLI's progress lines).
fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.4e}")).collect();
    format!("[{}]", parts.join(", "))
}

// ---------------------------------------------------------------------------------------------
// Coordinator and workers
// ---------------------------------------------------------------------------------------------

fn status_err(s: tonic::Status) -> anyhow::Error {
    anyhow!("{:?}: {}", s.code(), s.message())
}

/// Waits until the coordinator lists `n` healthy workers (or 20 s pass).
async fn wait_workers(c: &mut CoordinatorClient<Channel>, n: usize) -> usize {
    let t0 = Instant::now();
    loop {
        let k = c
            .list_workers(pb::ListWorkersRequest {})
            .await
            .map(|r| r.into_inner().workers.iter().filter(|w| w.healthy).count())
            .unwrap_or(0);
        if k >= n || t0.elapsed() > Duration::from_secs(20) {
            return k;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}
// ---------------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------------

/// Live progress over all jobs: bars on a terminal, a plain line per tenth of a job otherwise.
struct RunProgress {
    multi: Option<MultiProgress>,
    overall: Option<ProgressBar>,
    job: Option<ProgressBar>,
    total_jobs: usize,
    last_tenth: u64,
}

impl RunProgress {
    fn new(total_jobs: usize) -> RunProgress {
        let bars = std::io::stderr().is_terminal();
        let multi = bars.then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()));
        let overall = multi.as_ref().map(|m| {
            let b = m.add(ProgressBar::new(total_jobs as u64));
            b.set_style(
                ProgressStyle::with_template(
                    "jobs [{bar:30}] {pos}/{len} elapsed {elapsed} ETA {eta} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b
        });
        RunProgress {
            multi,
            overall,
            job: None,
            total_jobs,
            last_tenth: 0,
        }
    }

    fn start_job(&mut self, k: usize, job: &PlannedJob) {
        self.last_tenth = 0;
        let (total, unit) = progress_total(&job.spec);
        if let Some(m) = &self.multi {
            let b = m.add(ProgressBar::new(total));
            b.set_style(
                ProgressStyle::with_template(&format!(
                    "{{prefix}} [{{bar:30}}] {unit} {{pos}}/{{len}} {{msg}}"
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b.set_prefix(format!("{} seed {}", job.case, job.seed));
            self.job = Some(b);
        } else {
            eprintln!(
                "[{}/{}] {} seed {}: {} {}, submitting",
                k + 1,
                self.total_jobs,
                job.case,
                job.seed,
                total,
                if unit == "gen" {
                    "generations"
                } else {
                    "evaluations (budget)"
                }
            );
        }
    }

    fn event(&mut self, job: &PlannedJob, e: &pb::ProgressEvent) {
        let (total, unit) = progress_total(&job.spec);
        let gens = total.max(1);
        let pos = if unit == "gen" {
            u64::from(e.generation)
        } else {
            e.evaluations.min(total)
        };
        if let Some(b) = &self.job {
            b.set_position(pos);
            b.set_message(format!(
                "{:.0} eval/s, feasible {}, best {}, {:.0} s",
                e.evaluations_per_second,
                e.feasible,
                fmt_vec(&e.best),
                e.wall_time_s
            ));
        } else {
            let tenth = pos * 10 / gens;
            if tenth > self.last_tenth {
                self.last_tenth = tenth;
                eprintln!(
                    "  {} seed {}: {unit} {}/{} ({:.0} eval/s, feasible {}, best {}, {:.0} s)",
                    job.case,
                    job.seed,
                    pos,
                    gens,
                    e.evaluations_per_second,
                    e.feasible,
                    fmt_vec(&e.best),
                    e.wall_time_s
                );
            }
        }
    }

    fn end_job(&mut self, line: String) {
        if let Some(b) = self.job.take() {
            b.finish_and_clear();
        }
        match (&self.multi, &self.overall) {
            (Some(m), Some(o)) => {
                let _ = m.println(&line);
                o.inc(1);
            }
            _ => eprintln!("{line}"),
        }
    }

    fn finish(&mut self) {
        if let Some(o) = &self.overall {
            o.abandon();
        }
    }
}

/// What a job's progress counts: its evaluation budget (`stop.max_evaluations`, unit `eval`)
/// when it has one, else its generations (unit `gen`).
fn progress_total(spec: &JobSpec) -> (u64, &'static str) {
    if spec.stop.max_evaluations > 0 {
        (spec.stop.max_evaluations, "eval")
    } else {
        (u64::from(spec.stop.generations), "gen")
    }
}

/// Submits one job, follows it and returns its result and the (generation, evaluations) of
/// its events that carried island metrics.
async fn run_one<S, F>(
    c: &mut CoordinatorClient<Channel>,
    job: &PlannedJob,
    progress: &mut RunProgress,
    interrupted: &S,
) -> Result<(pb::JobResult, Vec<(u32, u64)>)>
where
    S: Fn() -> F,
    F: Future<Output = &'static str>,
{
    let id = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(&job.spec)),
            ..Default::default()
        })
        .await
        .map_err(status_err)?
        .into_inner()
        .job_id;
    let mut stream = c
        .watch_job(pb::JobId { job_id: id.clone() })
        .await
        .map_err(status_err)?
        .into_inner();
    let stop = interrupted();
    tokio::pin!(stop);
    let mut evaluations = Vec::new();
    loop {
        tokio::select! {
            m = stream.message() => {
                match m.map_err(status_err)? {
                    Some(ev) => {
                        if !ev.islands.is_empty() {
                            evaluations.push((ev.generation, ev.evaluations));
                        }
                        progress.event(job, &ev)
                    }
                    None => break,
                }
            }
            sig = &mut stop => {
                let _ = c.cancel_job(pb::JobId { job_id: id.clone() }).await;
                bail!("interrupted by {sig}: job {id} ({} seed {}) cancelled; stored results are kept", job.case, job.seed);
            }
        }
    }
    loop {
        match c.get_result(pb::JobId { job_id: id.clone() }).await {
            Ok(r) => return Ok((r.into_inner(), evaluation_history(&evaluations))),
            Err(s) if s.code() == tonic::Code::FailedPrecondition => {
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(s) => return Err(status_err(s)),
        }
    }
}

/// Runs the jobs that need running on the coordinator `c` (at `url`, labelled `label` in the
/// store), storing each result as it ends. Returns the number run. Waits first for
/// `want_workers` healthy workers; `interrupted` resolves on a stop signal (the job is then
/// cancelled and an error returned).
#[allow(clippy::too_many_arguments)]
pub async fn run_on<S, F>(
    c: &mut CoordinatorClient<Channel>,
    url: &str,
    label: &str,
    want_workers: usize,
    out: &Path,
    jobs: &[&PlannedJob],
    interrupted: S,
) -> Result<usize>
where
    S: Fn() -> F,
    F: Future<Output = &'static str>,
{
    let n_workers = wait_workers(c, want_workers).await;
    if n_workers == 0 {
        bail!("the coordinator at {url} has no healthy worker");
    }
    let mut progress = RunProgress::new(jobs.len());
    let mut done = 0;
    let mut failed = Vec::new();
    // The runs of this invocation, for cases that share their computation.
    let mut ran: Vec<StoredRun> = Vec::new();
    for (k, job) in jobs.iter().enumerate() {
        // Another invocation on the same DIR may have stored it meanwhile.
        if plan_for(out, job)? == Plan::Reuse {
            progress.end_job(format!(
                "[{}/{}] {} seed {}: stored meanwhile, reused",
                k + 1,
                jobs.len(),
                job.case,
                job.seed
            ));
            continue;
        }
        if let Some(from) = store_shared(out, &ran, job)? {
            progress.end_job(format!(
                "[{}/{}] {} seed {}: the same computation as {from}, its run stored as shared",
                k + 1,
                jobs.len(),
                job.case,
                job.seed
            ));
            continue;
        }
        progress.start_job(k, job);
        let load_start = load_average();
        let (r, evaluations) = match run_one(c, job, &mut progress, &interrupted).await {
            Ok(r) => r,
            Err(e) => {
                progress.finish();
                return Err(e);
            }
        };
        let mut stored = StoredRun::from_result(job, &r);
        stored.evaluation_history = evaluations;
        stored.load_start = load_start;
        stored.load_end = load_average();
        stored.workers = c
            .list_workers(pb::ListWorkersRequest {})
            .await
            .map(|w| w.into_inner().workers.len())
            .unwrap_or(n_workers);
        stored.coordinator = label.to_string();
        let path = write_stored(out, &stored)?;
        if !stored.succeeded() {
            failed.push(format!("{} seed {}: {}", job.case, job.seed, stored.state));
        }
        progress.end_job(format!(
            "[{}/{}] {} seed {}: {} in {:.1} s, {} evaluations -> {}",
            k + 1,
            jobs.len(),
            job.case,
            job.seed,
            stored.state,
            stored.wall_time_s,
            stored.evaluations,
            path.display()
        ));
        done += 1;
        ran.push(stored);
    }
    progress.finish();
    if !failed.is_empty() {
        eprintln!(
            "warning: {} jobs did not succeed: {}",
            failed.len(),
            failed.join("; ")
        );
    }
    Ok(done)
}
