//! Service subcommands: `submit`, `watch`, `result`, `list`, `cancel`, `workers` talk to a
//! coordinator over gRPC; `demo` starts a coordinator and two workers on loopback and runs the
//! default job.

use crate::local::{interrupted, LocalCluster};
use anyhow::{anyhow, bail, Context, Result};
use ascent_coordinator::rundir::{result_json, state_name, write_result_files};
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use ascent_spec::{self as spec, JobSpec};
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
// Every coordinator client of this module sends the token (if any) through `AuthChannel`.
use ascent_net::AuthChannel as Channel;

/// The default job of `ascent demo`: the thesis's standard acceleration-phase problem.
pub const DEFAULT_JOB: &str = include_str!("../../examples/jobs/acceleration-moead.toml");

#[derive(Debug, Args)]
pub struct Conn {
    /// Coordinator URL.
    #[arg(
        long,
        env = "ASCENT_COORDINATOR",
        default_value = "http://127.0.0.1:50051"
    )]
    coordinator: String,
    #[command(flatten)]
    auth: ClientAuth,
}

/// How a client authenticates to a coordinator: its token and TLS settings.
#[derive(Debug, Args)]
pub struct ClientAuth {
    /// File holding the client token, sent as `authorization: Bearer <token>`. Or the token
    /// itself in ASCENT_TOKEN. There is deliberately no flag that takes a token value.
    #[arg(long, value_name = "PATH", env = "ASCENT_TOKEN_FILE")]
    pub token_file: Option<PathBuf>,
    /// CA certificate (PEM) that verifies an https:// coordinator.
    #[arg(long, value_name = "PATH", env = "ASCENT_TLS_CA")]
    pub tls_ca: Option<PathBuf>,
    /// Client certificate (PEM) for mutual TLS; needs --tls-key.
    #[arg(
        long,
        value_name = "PATH",
        env = "ASCENT_TLS_CERT",
        requires = "tls_key"
    )]
    pub tls_cert: Option<PathBuf>,
    /// Private key of --tls-cert (PEM).
    #[arg(
        long,
        value_name = "PATH",
        env = "ASCENT_TLS_KEY",
        requires = "tls_cert"
    )]
    pub tls_key: Option<PathBuf>,
}

impl ClientAuth {
    /// The token (from the file, else from ASCENT_TOKEN) and the TLS settings.
    pub fn load(
        &self,
    ) -> Result<(
        Option<ascent_net::auth::Token>,
        Option<tonic::transport::ClientTlsConfig>,
    )> {
        let token = ascent_net::auth::load_token(self.token_file.as_deref(), "ASCENT_TOKEN")?;
        let tls = ascent_net::tls::client_tls(
            self.tls_ca.as_deref(),
            self.tls_cert.as_deref(),
            self.tls_key.as_deref(),
        )?;
        Ok((token, tls))
    }
}

impl Conn {
    /// Connects to the coordinator with this connection's token and TLS settings.
    pub(crate) async fn connect(&self) -> Result<CoordinatorClient<Channel>> {
        let (token, tls) = self.auth.load()?;
        connect_with(&self.coordinator, token, tls).await
    }

    /// The coordinator URL as given.
    pub(crate) fn url(&self) -> &str {
        &self.coordinator
    }

    /// Loads the token and TLS files once, to report a bad one before connecting.
    pub(crate) fn check(&self) -> Result<()> {
        self.auth.load().map(|_| ())
    }
}

#[derive(Debug, Args)]
pub struct SubmitArgs {
    /// Job file (TOML; see docs/jobs.md).
    job: PathBuf,
    /// Follow the job's progress until it ends.
    #[arg(long)]
    watch: bool,
    /// Wait for the job to end and print its result.
    #[arg(long)]
    wait: bool,
    /// With --wait: print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// With --wait or --watch: also write the result files into DIR (as `ascent result --out`).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// With --wait or --watch: also write the figures into DIR (as `ascent result --plots`).
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// With --plots: PNG instead of SVG.
    #[arg(long, requires = "plots")]
    png: bool,
    /// Override stop.generations.
    #[arg(long)]
    generations: Option<u32>,
    /// Override the population of every island.
    #[arg(long)]
    population: Option<u32>,
    /// Override the seed.
    #[arg(long)]
    seed: Option<u64>,
    #[command(flatten)]
    conn: Conn,
}

#[derive(Debug, Args)]
pub struct WatchArgs {
    /// Job id.
    id: String,
    /// One JSON object per event.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    conn: Conn,
}

#[derive(Debug, Args)]
pub struct ResultArgs {
    /// Job id.
    id: String,
    /// Write result.json, front.csv, populations.json, population-<i>.csv,
    /// hypervolume-history.csv, migrations.csv and, for ascent jobs, best.json and
    /// best-trajectory.csv (the best individual re-flown by the simulator) into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write the figures into DIR: objective-scatter, hypervolume and, for ascent jobs, the best
    /// individual's altitude-velocity, time-histories and controls-energy.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// With --plots: PNG instead of SVG.
    #[arg(long, requires = "plots")]
    png: bool,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    conn: Conn,
}

#[derive(Debug, Args)]
pub struct IdArgs {
    /// Job id.
    id: String,
    #[command(flatten)]
    conn: Conn,
}

#[derive(Debug, Args)]
pub struct ListArgs {
    #[command(flatten)]
    conn: Conn,
}

/// Generations and population of the demo's default job.
const DEMO_GENERATIONS: u32 = 20;
const DEMO_POPULATION: u32 = 100;

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Generations of the default job (20 when not given); with --job, overrides the file's
    /// stop.generations only when given.
    #[arg(long)]
    generations: Option<u32>,
    /// Population of every island of the default job (100 when not given); with --job,
    /// overrides the file's populations only when given.
    #[arg(long)]
    population: Option<u32>,
    /// Job file to run instead of the default job (its own generations and populations).
    #[arg(long)]
    job: Option<PathBuf>,
    /// Where the result files go.
    #[arg(long, default_value = "ascent-demo")]
    out: PathBuf,
    /// Threads of each worker.
    #[arg(long, default_value_t = 1)]
    worker_threads: usize,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
}

pub(crate) fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")
}

/// The one way the CLI connects to a coordinator: URL, optional token, optional TLS.
pub(crate) async fn connect_with(
    url: &str,
    token: Option<ascent_net::auth::Token>,
    tls: Option<tonic::transport::ClientTlsConfig>,
) -> Result<CoordinatorClient<Channel>> {
    let url = ascent_net::normalise_address(url);
    let mut ep = tonic::transport::Endpoint::from_shared(url.clone())
        .with_context(|| format!("bad coordinator URL `{url}`"))?
        .connect_timeout(Duration::from_secs(5));
    if let Some(tls) = tls {
        if !url.starts_with("https://") {
            bail!("--tls-ca is set but the coordinator URL `{url}` is not https://");
        }
        ep = ep.tls_config(tls).context("TLS settings")?;
    }
    let ch = ep
        .connect()
        .await
        .with_context(|| format!("cannot reach the coordinator at {url} (is ascent-coordinator running? set --coordinator or ASCENT_COORDINATOR)"))?;
    Ok(CoordinatorClient::new(Channel::new(ch, token.as_ref()))
        .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
        .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES))
}

fn status_err(s: tonic::Status) -> anyhow::Error {
    anyhow!("{:?}: {}", s.code(), s.message())
}

/// Reads a job file and applies overrides.
pub fn load_job(
    path: &Path,
    generations: Option<u32>,
    population: Option<u32>,
    seed: Option<u64>,
) -> Result<JobSpec> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut job = spec::from_toml(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    apply_overrides(&mut job, generations, population, seed);
    Ok(job)
}

fn apply_overrides(
    job: &mut JobSpec,
    generations: Option<u32>,
    population: Option<u32>,
    seed: Option<u64>,
) {
    if let Some(g) = generations {
        job.stop.generations = g;
    }
    if let Some(p) = population {
        for i in &mut job.archipelago.islands {
            i.population = p;
        }
    }
    if let Some(s) = seed {
        job.seed = s;
    }
}

use crate::progress::{fmt_vec, Mode, Progress};

/// Follows a job's events (a replay of the past ones, then live ones) until it ends, showing
/// them per `mode`; returns the last state and every event received.
async fn watch(
    client: &mut CoordinatorClient<Channel>,
    id: &str,
    mode: Option<Mode>,
) -> Result<(pb::JobState, Vec<pb::ProgressEvent>)> {
    let total = match client.get_job(pb::JobId { job_id: id.into() }).await {
        Ok(r) => r
            .into_inner()
            .spec
            .and_then(|s| s.stop)
            .map(|s| s.generations)
            .unwrap_or(0),
        Err(s) => return Err(status_err(s)),
    };
    let mut stream = client
        .watch_job(pb::JobId { job_id: id.into() })
        .await
        .map_err(status_err)?
        .into_inner();
    let mut last = pb::JobState::Unspecified;
    let mut progress = mode.map(|m| Progress::new(m, total));
    let mut events = Vec::new();
    while let Some(ev) = stream.message().await.map_err(status_err)? {
        last = pb::JobState::try_from(ev.state).unwrap_or_default();
        if let Some(p) = progress.as_mut() {
            p.event(&ev);
        }
        events.push(ev);
    }
    if let Some(p) = progress.as_mut() {
        p.finish();
    }
    Ok((last, events))
}

async fn wait_result(client: &mut CoordinatorClient<Channel>, id: &str) -> Result<pb::JobResult> {
    loop {
        match client.get_result(pb::JobId { job_id: id.into() }).await {
            Ok(r) => return Ok(r.into_inner()),
            Err(s) if s.code() == tonic::Code::FailedPrecondition => {
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(s) => return Err(status_err(s)),
        }
    }
}

/// The result's summary line, its message (unless the watched progress already printed it:
/// the last event carries the same message) and the verification.
fn print_result_summary(r: &pb::JobResult, watched: bool) {
    eprintln!(
        "{}: {} after {} generations, {} evaluations, {:.2} s; hypervolume {:.6e} against {}; {} non-dominated individuals",
        r.job_id,
        state_name(r.state),
        r.generations,
        r.evaluations,
        r.wall_time_s,
        r.hypervolume,
        fmt_vec(&r.reference_point),
        r.front.len()
    );
    if !r.message.is_empty() && !watched {
        eprintln!("{}", r.message);
    }
    print_refinement_summary(r);
    print_verification_summary(r);
}

/// The job's refinement (`[refine]`): one line per start, before and after.
pub(crate) fn print_refinement_summary(r: &pb::JobResult) {
    let Some(rf) = &r.refinement else {
        return;
    };
    let constraint = if rf.constraint.is_empty() {
        "none".to_string()
    } else {
        format!("{:?} <= 0", rf.constraint)
    };
    eprintln!(
        "refinement ({}; minimise {:?}, constraint {constraint}): {} of {} evaluations, {} iterations",
        rf.algorithm, rf.objective, rf.evaluations, rf.budget, rf.iterations
    );
    for (k, p) in rf.points.iter().enumerate() {
        eprintln!(
            "  {}start {k} (island {}): objective {:.10e} -> {:.10e}, constraint {:.3e} -> {:.3e}{}, {} evaluations, stopped by {}; x = {}",
            if k as u32 == rf.best { "best: " } else { "" },
            p.island,
            p.start_objective,
            p.objective,
            p.start_constraint,
            p.constraint,
            if p.feasible { " (feasible)" } else { " (infeasible)" },
            p.evaluations,
            p.stopped,
            fmt_vec(&p.x)
        );
    }
}

/// The job's verification: one line per re-flight of each verified individual.
pub(crate) fn print_verification_summary(r: &pb::JobResult) {
    if r.verification.is_empty() {
        return;
    }
    eprintln!(
        "verification (fitness version {}; relative changes of {}):",
        r.fitness_version,
        r.verification_quantities.join(", ")
    );
    for v in &r.verification {
        let f = v
            .individual
            .as_ref()
            .map(|i| fmt_vec(&i.f))
            .unwrap_or_default();
        eprintln!(
            "  {} individual (f = {f}, nominal feasible {}): {}",
            v.role, v.nominal_feasible, v.verdict
        );
        for re in &v.reflights {
            eprintln!(
                "    {:<16} {} (feasible {})",
                re.name,
                fmt_changes(&re.changes),
                re.feasible
            );
        }
    }
}

/// A re-flight's relative changes as percentages ("0.012 %, 1.300 %").
pub(crate) fn fmt_changes(changes: &[f64]) -> String {
    let ch: Vec<String> = changes
        .iter()
        .map(|c| format!("{:.3} %", 100.0 * c))
        .collect();
    ch.join(", ")
}

/// Where the result goes besides the terminal.
#[derive(Debug, Clone, Copy, Default)]
struct Outputs<'a> {
    out: Option<&'a Path>,
    plots: Option<&'a Path>,
    png: bool,
}

async fn submit_and_follow(
    client: &mut CoordinatorClient<Channel>,
    job: &JobSpec,
    watch_it: bool,
    wait: bool,
    json: bool,
    outputs: Outputs<'_>,
) -> Result<Option<(pb::JobResult, Option<crate::export::BestFlight>)>> {
    let id = client
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(job)),
            ..Default::default()
        })
        .await
        .map_err(status_err)?
        .into_inner()
        .job_id;
    if !(wait && json) {
        println!("{id}");
    } else {
        eprintln!("submitted {id}");
    }
    if watch_it {
        watch(client, &id, Some(Mode::choose(false))).await?;
    }
    if !(wait || watch_it) {
        return Ok(None);
    }
    let r = wait_result(client, &id).await?;
    if json {
        println!("{}", serde_json::to_string_pretty(&result_json(&r))?);
    } else {
        print_result_summary(&r, watch_it);
    }
    let best = write_outputs(client, &r, outputs).await?;
    Ok(Some((r, best)))
}

pub fn run_submit(a: SubmitArgs) -> Result<()> {
    let job = load_job(&a.job, a.generations, a.population, a.seed)?;
    runtime()?.block_on(async {
        let mut c = a.conn.connect().await?;
        let outputs = Outputs {
            out: a.out.as_deref(),
            plots: a.plots.as_deref(),
            png: a.png,
        };
        let r = submit_and_follow(&mut c, &job, a.watch, a.wait, a.json, outputs)
            .await?
            .map(|(r, _)| r);
        match r {
            Some(r) if r.state != pb::JobState::Succeeded as i32 => {
                bail!(
                    "job {} ended {}: {}",
                    r.job_id,
                    state_name(r.state),
                    r.message
                )
            }
            _ => Ok(()),
        }
    })
}

pub fn run_watch(a: WatchArgs) -> Result<()> {
    runtime()?.block_on(async {
        let mut c = a.conn.connect().await?;
        let (st, _) = watch(&mut c, &a.id, Some(Mode::choose(a.json))).await?;
        if st != pb::JobState::Succeeded {
            bail!("job {} ended {}", a.id, state_name(st as i32));
        }
        Ok(())
    })
}

pub fn run_result(a: ResultArgs) -> Result<()> {
    runtime()?.block_on(async {
        let mut c = a.conn.connect().await?;
        let r = c
            .get_result(pb::JobId {
                job_id: a.id.clone(),
            })
            .await
            .map_err(status_err)?
            .into_inner();
        if a.json {
            println!("{}", serde_json::to_string_pretty(&result_json(&r))?);
        } else {
            print_result_summary(&r, false);
        }
        let outputs = Outputs {
            out: a.out.as_deref(),
            plots: a.plots.as_deref(),
            png: a.png,
        };
        write_outputs(&mut c, &r, outputs).await.map(|_| ())
    })
}

/// Writes the result files (`--out`) and figures (`--plots`) of an ended job.
/// Writes the result files and figures; returns the best individual's flight when it flew
/// it (ascent jobs with files or figures to write), so that callers need not fly it again.
async fn write_outputs(
    c: &mut CoordinatorClient<Channel>,
    r: &pb::JobResult,
    o: Outputs<'_>,
) -> Result<Option<crate::export::BestFlight>> {
    if o.out.is_none() && o.plots.is_none() {
        return Ok(None);
    }
    // The per-generation history comes with the result; the events (a WatchJob replay of
    // the ended job) are the fallback for coordinators that do not fill it.
    let events = if r.hypervolume_history.is_empty() {
        watch(c, &r.job_id, None).await?.1
    } else {
        Vec::new()
    };
    let best = crate::export::best_flight(r)?;
    if let Some(b) = &best {
        eprintln!(
            "best individual (front index {}, island {}): f = {} ({})",
            b.index,
            b.individual.island,
            fmt_vec(&b.individual.f),
            crate::export::BEST_RULE
        );
    }
    if let Some(dir) = o.out {
        write_result_files(dir, r).with_context(|| format!("cannot write {}", dir.display()))?;
        crate::export::write_exports(dir, r, &events, best.as_ref())?;
        eprintln!("result files written to {}", dir.display());
    }
    if let Some(dir) = o.plots {
        let fmt = if o.png {
            ascent_plots::Format::Png
        } else {
            ascent_plots::Format::Svg
        };
        let mut files = crate::figures::result_figures(dir, r, &events, fmt)?;
        if let Some(b) = &best {
            files.extend(crate::figures::trajectory_figures(
                dir,
                &format!("best of {}", r.job_id),
                &b.problem,
                &b.flight,
                Some(&b.individual.x),
                fmt,
            )?);
        }
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(best)
}

pub fn run_list(a: ListArgs) -> Result<()> {
    runtime()?.block_on(async {
        let mut c = a.conn.connect().await?;
        let jobs = c
            .list_jobs(pb::ListJobsRequest {})
            .await
            .map_err(status_err)?
            .into_inner()
            .jobs;
        println!(
            "{:<10} {:<20} {:<20} {:>6} {:>9} {:>13} {:>9}",
            "id", "name", "state", "gen", "evals", "hypervolume", "wall_s"
        );
        for j in jobs {
            println!(
                "{:<10} {:<20} {:<20} {:>6} {:>9} {:>13.6e} {:>9.1}",
                j.job_id,
                j.name,
                state_name(j.state),
                j.generation,
                j.evaluations,
                j.hypervolume,
                j.wall_time_s
            );
        }
        Ok(())
    })
}

pub fn run_cancel(a: IdArgs) -> Result<()> {
    runtime()?.block_on(async {
        let mut c = a.conn.connect().await?;
        let r = c
            .cancel_job(pb::JobId {
                job_id: a.id.clone(),
            })
            .await
            .map_err(status_err)?
            .into_inner();
        println!(
            "{}: cancel requested (state was {})",
            a.id,
            state_name(r.state)
        );
        Ok(())
    })
}

pub fn run_workers(a: ListArgs) -> Result<()> {
    runtime()?.block_on(async {
        let mut c = a.conn.connect().await?;
        let ws = c
            .list_workers(pb::ListWorkersRequest {})
            .await
            .map_err(status_err)?
            .into_inner()
            .workers;
        for w in ws {
            println!(
                "{:<28} {:<10} threads {:>2}  {}  evaluations {}  failures {}",
                w.address,
                w.origin,
                w.threads,
                if w.healthy { "healthy" } else { "down" },
                w.evaluations,
                w.failures
            );
        }
        Ok(())
    })
}

pub fn run_demo(a: DemoArgs) -> Result<()> {
    let mut job = match &a.job {
        // A job file keeps its own generations and populations unless the flags are given
        // (until this was fixed, the flags' defaults of 20 and 100 silently replaced them).
        Some(p) => load_job(p, a.generations, a.population, None)?,
        None => {
            let mut j = spec::from_toml(DEFAULT_JOB).map_err(|e| anyhow!("default job: {e}"))?;
            apply_overrides(
                &mut j,
                Some(a.generations.unwrap_or(DEMO_GENERATIONS)),
                Some(a.population.unwrap_or(DEMO_POPULATION)),
                None,
            );
            j
        }
    };
    if job.name.is_empty() {
        job.name = "demo".into();
    }
    // Validate locally first: a clear error before any process starts.
    job.validate().map_err(|e| anyhow!("job: {e}"))?;
    let run_dir = a.out.join("runs");
    let cluster = LocalCluster::start("demo", Some(&run_dir), 2, a.worker_threads)?;
    let curl = cluster.url.clone();
    let out = a.out.clone();
    let figures = a.out.join("figures");
    let r = runtime()?.block_on(async {
        let mut c = connect_with(&curl, None, None).await?;
        let outputs = Outputs {
            out: Some(&out),
            plots: Some(&figures),
            png: false,
        };
        tokio::select! {
            r = submit_and_follow(&mut c, &job, true, true, a.json, outputs) => r,
            // The local coordinator and workers are stopped on the way out (their guards).
            sig = interrupted() => bail!("demo interrupted by {sig}"),
        }
    })?;
    drop(cluster);
    match r {
        Some((r, best)) if r.state == pb::JobState::Succeeded as i32 => {
            if !a.json {
                explain_demo(&r, best.as_ref(), &a.out, &figures);
            }
            Ok(())
        }
        Some((r, _)) => bail!("demo job ended {}: {}", state_name(r.state), r.message),
        None => bail!("demo job gave no result"),
    }
}

/// Words for the raw names that the demo's objectives are made of (thesis section 5.3).
fn raw_name_words(name: &str) -> Option<&'static str> {
    Some(match name {
        "c_E" => "distance from the target energy (0: reached)",
        "p_Emon" => "energy not rising monotonically",
        "c_fm" => "fuel used",
        "c_Q" => "heat load",
        "p_q" => "dynamic pressure above its limit",
        "p_qdot" => "heat flux above its limit",
        "p_na" => "load factor above its limit",
        "p_nf" => "no-flight penalty (crash or stall)",
        "p_trim" => "untrimmed flight (elevons cannot hold zero pitching moment)",
        "p_gamma" => "final flight-path angle off its target",
        _ => return None,
    })
}

/// What the demo's numbers mean, for someone who knows optimisation but not this code
/// (issue #29): the objectives, `feasible`, what to expect after a short run, the best
/// individual's flight in words, and where the files and figures are.
fn explain_demo(
    r: &pb::JobResult,
    best: Option<&crate::export::BestFlight>,
    out: &Path,
    figures: &Path,
) {
    let feasible = r.front.iter().filter(|i| i.feasible).count();
    eprintln!();
    eprintln!("What the demo shows:");
    for (k, o) in r.objectives.iter().enumerate() {
        let words: Vec<String> = o
            .split('+')
            .map(|t| match raw_name_words(t.trim()) {
                Some(w) => format!("{} = {w}", t.trim()),
                None => t.trim().to_string(),
            })
            .collect();
        eprintln!(
            "  objective {} (minimised): {o}: {}",
            k + 1,
            words.join("; ")
        );
    }
    eprintln!(
        "  \"best [a, b]\" in the progress lines is the lowest value of each objective in the \
         population (two different individuals); \"best individual\" is one point of the front: \
         the lowest constraint objective, ties broken by the first."
    );
    eprintln!(
        "  feasible: the target state reached within its tolerances with every path constraint \
         (q, Qdot, n_a, trim) held throughout; {feasible} of the {} front individuals are.",
        r.front.len()
    );
    if r.generations < 200 && feasible == 0 {
        eprintln!(
            "  After {} generations nothing is expected to be feasible: the thesis's runs take \
             500 generations of 100 (`ascent demo --generations 500`, about 5-10 min on 2 \
             cores), and even then the acceleration phase rarely holds every constraint \
             (docs/results/v2/README.md).",
            r.generations
        );
    }
    if let Some(b) = best {
        let e = &b.flight.evaluation;
        let raw = e.raw_objectives();
        let c = &b.problem.config().constraints;
        eprintln!(
            "  the best individual's flight: stops at {} after {:.0} s, at {:.0} m/s and \
                 {:.1} km, with {:.0} kg of fuel; peak q {:.1} kPa (limit {:.1}), peak Qdot \
                 {:.2} MW/m^2 (limit {:.2}), peak n_a {:.2} g (limit {:.2})",
            ascent_shared::ascent::describe_stop(&e.stop_reason),
            raw.t_f_s,
            raw.v_f_m_s,
            raw.h_f_m / 1e3,
            raw.fuel_kg,
            raw.max_q_pa / 1e3,
            c.q_max_pa / 1e3,
            raw.max_qdot_w_m2 / 1e6,
            c.qdot_max_w_m2 / 1e6,
            raw.max_n_a_g,
            c.n_a_max_g
        );
        for why in &e.infeasible_reasons {
            eprintln!("    not feasible: {why}");
        }
    }
    eprintln!(
        "  files: {} (result.json, front.csv, populations, the best individual and its \
         trajectory); figures: {} (the front, the hypervolume history, the best trajectory's \
         h-V with the q and Qdot limits). `ascent plot hypervolume` and `ascent simulate --x \
         FILE --plots DIR` draw more from these files.",
        out.display(),
        figures.display()
    );
}

#[derive(Debug, Args)]
pub struct BenchRpcArgs {
    /// Worker URL.
    #[arg(long, default_value = "http://127.0.0.1:50061")]
    worker: String,
    /// Round trips per measurement.
    #[arg(long, default_value_t = 200)]
    reps: usize,
    /// Vectors of the loaded batch.
    #[arg(long, default_value_t = 100)]
    n: usize,
    /// Dimension of the loaded batch (a ZDT1 problem of this dimension is evaluated).
    #[arg(long, default_value_t = 30)]
    dim: usize,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Round-trip latency of an empty and an `n x dim` `EvaluateBatch` against one worker.
pub fn run_bench_rpc(a: BenchRpcArgs) -> Result<()> {
    use ascent_proto::pb::evaluator_client::EvaluatorClient;
    runtime()?.block_on(async {
        let url = ascent_net::normalise_address(&a.worker);
        let ch = tonic::transport::Endpoint::from_shared(url.clone())?
            .tcp_nodelay(true)
            .connect()
            .await
            .with_context(|| format!("cannot reach the worker at {url}"))?;
        let mut c = EvaluatorClient::new(ch)
            .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
            .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES);
        let problem = pb::ProblemSpec {
            kind: Some(pb::problem_spec::Kind::Benchmark(pb::BenchmarkProblem {
                name: "zdt1".into(),
                dim: a.dim as u64,
                n_obj: 2,
            })),
            bounds: None,
        };
        let xs: Vec<pb::Vector> = (0..a.n)
            .map(|i| pb::Vector {
                values: (0..a.dim)
                    .map(|j| ((i * 31 + j * 17) % 100) as f64 / 100.0)
                    .collect(),
            })
            .collect();
        for (label, batch) in [("empty", vec![]), ("loaded", xs)] {
            let n = batch.len();
            let req = pb::EvaluateBatchRequest {
                problem: Some(problem.clone()),
                xs: batch,
                tag: "bench".into(),
            };
            // Warm-up (connection, problem cache).
            for _ in 0..10 {
                c.evaluate_batch(req.clone()).await.map_err(status_err)?;
            }
            let mut t = Vec::with_capacity(a.reps);
            for _ in 0..a.reps {
                let t0 = Instant::now();
                let r = c.evaluate_batch(req.clone()).await.map_err(status_err)?;
                t.push(t0.elapsed().as_secs_f64() * 1e3);
                if r.get_ref().results.len() != n {
                    bail!("worker answered {} results for {n}", r.get_ref().results.len());
                }
            }
            t.sort_by(|x, y| x.total_cmp(y));
            let mean = t.iter().sum::<f64>() / t.len().max(1) as f64;
            println!(
                "EvaluateBatch {label:<6} ({n} x {}): mean {mean:.3} ms, median {:.3} ms, p95 {:.3} ms over {} round trips",
                if n == 0 { 0 } else { a.dim },
                percentile(&t, 0.5),
                percentile(&t, 0.95),
                t.len()
            );
        }
        Ok(())
    })
}
