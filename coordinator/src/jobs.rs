//! The job manager: several concurrent jobs, each a deterministic loop
//! `ask → dispatch → reassemble by index → compose stage objectives → tell`, with progress
//! events (kept for late watchers and written to the run directory), cancellation and results.
//! The coordinator never evaluates a decision vector itself: with no worker it waits.

use crate::algo::{self, Individual};
use crate::archipelago::{self as arch, Boundary, IslandRun, MigrationRecord, Run};
use crate::checkpoint::{self as ckpt, Checkpoint};
use crate::dispatch::{DispatchError, DispatchOptions, EvalOutcome, WorkerPool};
use crate::error::Error;
use crate::rundir::RunDir;
use crate::spec::{JobSpec, OnPoison, ValidJob};
use ascent_moo::refine::{self as refine, RefineConfig, Refinement};
use ascent_proto::pb;
use ascent_shared::ascent::AscentConfig;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use tokio::sync::{broadcast, watch};

pub use crate::archipelago::{union_front, FAILED_RAW_VALUE};

/// File of a job's run directory holding the client's idempotency key.
pub const CLIENT_JOB_ID_FILE: &str = "client_job_id";

/// Everything known about a job; shared by the loop and the RPC handlers.
pub struct Job {
    pub id: String,
    pub spec: JobSpec,
    state: Mutex<JobShared>,
    /// Live events, shared: a watcher's receiver holds references, not copies.
    events: broadcast::Sender<Arc<pb::ProgressEvent>>,
    cancel: watch::Sender<bool>,
}

struct JobShared {
    state: pb::JobState,
    /// Every event so far, shared with the watchers replaying it (a new watcher copies the
    /// pointers, not the events: 1,000 watchers of a long job do not hold 1,000 histories).
    history: Vec<Arc<pb::ProgressEvent>>,
    result: Option<pb::JobResult>,
    /// The latest run-directory write failure reported (kept for the summary).
    storage_warning: Option<String>,
}

impl Job {
    fn lock(&self) -> std::sync::MutexGuard<'_, JobShared> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn state(&self) -> pb::JobState {
        self.lock().state
    }

    pub fn last_event(&self) -> Option<pb::ProgressEvent> {
        self.lock().history.last().map(|e| (**e).clone())
    }

    pub fn result(&self) -> Option<pb::JobResult> {
        self.lock().result.clone()
    }

    pub fn summary(&self) -> pb::JobSummary {
        let s = self.lock();
        let last = s.history.last();
        pb::JobSummary {
            job_id: self.id.clone(),
            name: self.spec.name.clone(),
            state: s.state as i32,
            generation: last.map(|e| e.generation).unwrap_or(0),
            evaluations: last.map(|e| e.evaluations).unwrap_or(0),
            hypervolume: last.map(|e| e.hypervolume).unwrap_or(0.0),
            wall_time_s: last.map(|e| e.wall_time_s).unwrap_or(0.0),
            message: {
                let m = last.map(|e| e.message.clone()).unwrap_or_default();
                match &s.storage_warning {
                    Some(w) if m.is_empty() => w.clone(),
                    Some(w) if !m.contains(w.as_str()) => format!("{m}; {w}"),
                    _ => m,
                }
            },
        }
    }

    /// Past events and a receiver of the live ones, taken atomically (no event lost or doubled).
    #[allow(clippy::type_complexity)]
    pub fn subscribe(
        &self,
    ) -> (
        Vec<Arc<pb::ProgressEvent>>,
        Option<broadcast::Receiver<Arc<pb::ProgressEvent>>>,
    ) {
        let s = self.lock();
        let live = if is_terminal(s.state) {
            None
        } else {
            Some(self.events.subscribe())
        };
        (s.history.clone(), live)
    }

    pub fn cancel(&self) -> pb::JobState {
        let st = self.state();
        if !is_terminal(st) {
            let _ = self.cancel.send(true);
        }
        st
    }

    fn publish(&self, mut ev: pb::ProgressEvent, rundir: &RunDir) {
        let warning = rundir.append_event(&ev);
        let mut s = self.lock();
        if let Some(w) = warning {
            ev.message = if ev.message.is_empty() {
                w.clone()
            } else {
                format!("{}; {w}", ev.message)
            };
            s.storage_warning = Some(w);
        }
        s.state = pb::JobState::try_from(ev.state).unwrap_or(pb::JobState::Unspecified);
        let ev = Arc::new(ev);
        s.history.push(Arc::clone(&ev));
        // Sending under the lock keeps history and live stream consistent for subscribers.
        let _ = self.events.send(ev);
    }
}

pub fn is_terminal(s: pb::JobState) -> bool {
    matches!(
        s,
        pb::JobState::Succeeded | pb::JobState::Failed | pb::JobState::Cancelled
    )
}

/// Settings of the job manager.
#[derive(Debug, Clone)]
pub struct ManagerOptions {
    pub run_dir: PathBuf,
    pub dispatch: DispatchOptions,
    /// Least wall time between two checkpoints of a sync-mode job (the first boundary is
    /// always checkpointed; zero: every generation boundary). A resume after a crash starts
    /// from the last one and redoes the generations since, with the same result.
    pub checkpoint_interval: std::time::Duration,
    /// Caps applied when a job is submitted.
    pub limits: crate::limits::Limits,
}

/// All jobs of a coordinator.
pub struct JobManager {
    jobs: Mutex<BTreeMap<String, Arc<Job>>>,
    pool: Arc<WorkerPool>,
    opts: ManagerOptions,
    next_id: Mutex<u64>,
}

impl JobManager {
    pub fn new(pool: Arc<WorkerPool>, opts: ManagerOptions) -> Arc<Self> {
        Arc::new(Self {
            jobs: Mutex::new(BTreeMap::new()),
            pool,
            opts,
            next_id: Mutex::new(1),
        })
    }

    pub fn pool(&self) -> &Arc<WorkerPool> {
        &self.pool
    }

    /// The caps jobs are validated against.
    pub fn limits(&self) -> &crate::limits::Limits {
        &self.opts.limits
    }

    fn jobs(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, Arc<Job>>> {
        self.jobs.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn get(&self, id: &str) -> Result<Arc<Job>, Error> {
        self.jobs()
            .get(id)
            .cloned()
            .ok_or_else(|| Error::NotFound(id.to_string()))
    }

    pub fn list(&self) -> Vec<pb::JobSummary> {
        self.jobs().values().map(|j| j.summary()).collect()
    }

    fn new_id(&self) -> String {
        let mut n = self.next_id.lock().unwrap_or_else(|p| p.into_inner());
        loop {
            let id = format!("job-{:04}", *n);
            *n += 1;
            if !self.opts.run_dir.join(&id).exists() && !self.jobs().contains_key(&id) {
                return id;
            }
        }
    }

    /// Validates and starts a job; returns its id.
    pub fn submit(self: &Arc<Self>, spec: JobSpec) -> Result<String, Error> {
        self.submit_as(spec, "")
    }

    /// [`submit`](Self::submit) with the client's idempotency key, stored in the job's run
    /// directory (`client_job_id`) with its spec, so that a restarted coordinator still knows
    /// it ([`client_job_ids`](Self::client_job_ids)).
    pub fn submit_as(
        self: &Arc<Self>,
        spec: JobSpec,
        client_job_id: &str,
    ) -> Result<String, Error> {
        let valid = spec
            .validate_with(&self.opts.limits)
            .map_err(Error::InvalidSpec)?;
        let id = self.new_id();
        let (rundir, mut warning) = RunDir::create(&self.opts.run_dir, &id, &spec);
        if !client_job_id.is_empty() {
            if let Err(e) = std::fs::write(rundir.path().join(CLIENT_JOB_ID_FILE), client_job_id) {
                let w = rundir.note(
                    "client_job_id",
                    format!("{e}: a resubmission after a restart will not find this job"),
                );
                warning = warning.or(w);
            }
        }
        let (job, cancel_rx) = self.insert_job(&id, spec, pb::JobState::Queued);
        tracing::info!(job = %id, name = %job.spec.name, dir = %rundir.path().display(), "job submitted");
        self.spawn_job(job, valid, rundir, cancel_rx, Start::Fresh(warning));
        Ok(id)
    }

    fn insert_job(
        &self,
        id: &str,
        spec: JobSpec,
        state: pb::JobState,
    ) -> (Arc<Job>, watch::Receiver<bool>) {
        let (events, _) = broadcast::channel(1024);
        let (cancel, cancel_rx) = watch::channel(false);
        let job = Arc::new(Job {
            id: id.to_string(),
            spec,
            state: Mutex::new(JobShared {
                state,
                history: vec![],
                result: None,
                storage_warning: None,
            }),
            events,
            cancel,
        });
        self.jobs().insert(id.to_string(), job.clone());
        (job, cancel_rx)
    }

    fn spawn_job(
        &self,
        job: Arc<Job>,
        valid: ValidJob,
        rundir: RunDir,
        cancel_rx: watch::Receiver<bool>,
        start: Start,
    ) {
        let pool = self.pool.clone();
        let dopts = self.opts.dispatch.clone();
        let ck_interval = self.opts.checkpoint_interval;
        tokio::spawn(async move {
            run_job(
                job,
                valid,
                pool,
                dopts,
                ck_interval,
                rundir,
                cancel_rx,
                start,
            )
            .await;
        });
    }

    /// The client job ids of the jobs loaded from the run directory or submitted with one:
    /// (client_job_id, job id), read from each job's `client_job_id` file.
    pub fn client_job_ids(&self) -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = self
            .jobs()
            .keys()
            .filter_map(|id| {
                let path = self.opts.run_dir.join(id).join(CLIENT_JOB_ID_FILE);
                let key = std::fs::read_to_string(path).ok()?;
                let key = key.trim();
                (!key.is_empty()).then(|| (key.to_string(), id.clone()))
            })
            .collect();
        out.sort();
        out
    }

    /// Loads the jobs of the run directory (call once at startup, inside the tokio runtime,
    /// before serving): a job with `result.pb` is finished and serves its result again; a sync
    /// job with `checkpoint.json` resumes from it under the same id (a checkpoint of another
    /// format version or spec hash, or one that does not fit the spec, makes the job FAILED
    /// with that message); a job with neither (it stopped before its first checkpoint, or runs
    /// in async mode, which is not checkpointed) starts again from generation 0. Returns the
    /// ids loaded, in order.
    pub fn resume_all(self: &Arc<Self>) -> Vec<String> {
        let mut dirs: Vec<PathBuf> = match std::fs::read_dir(&self.opts.run_dir) {
            Ok(rd) => rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.join("spec.json").is_file())
                .collect(),
            Err(e) => {
                tracing::error!(dir = %self.opts.run_dir.display(), "cannot scan the run directory: {e}");
                return vec![];
            }
        };
        dirs.sort();
        let mut loaded = Vec::new();
        for dir in dirs {
            let Some(id) = dir.file_name().and_then(|n| n.to_str()).map(String::from) else {
                continue;
            };
            if self.jobs().contains_key(&id) {
                continue;
            }
            match self.resume_one(&id, dir) {
                Ok(()) => loaded.push(id),
                Err(e) => tracing::error!(job = %id, "cannot load the job: {e}"),
            }
        }
        loaded
    }

    fn resume_one(self: &Arc<Self>, id: &str, dir: PathBuf) -> Result<(), String> {
        let text = std::fs::read_to_string(dir.join("spec.json"))
            .map_err(|e| format!("spec.json: {e}"))?;
        let spec: JobSpec = serde_json::from_str(&text).map_err(|e| format!("spec.json: {e}"))?;
        let rundir = RunDir::open(dir.clone());
        if let Some(result) = crate::rundir::load_result(&dir) {
            let state = pb::JobState::try_from(result.state).unwrap_or(pb::JobState::Failed);
            let (job, _) = self.insert_job(id, spec, state);
            let ev = pb::ProgressEvent {
                job_id: id.to_string(),
                state: result.state,
                generation: result.generations,
                evaluations: result.evaluations,
                hypervolume: result.hypervolume,
                reference_point: result.reference_point.clone(),
                objectives: result.objectives.clone(),
                wall_time_s: result.wall_time_s,
                message: result.message.clone(),
                ..Default::default()
            };
            let mut s = job.lock();
            s.history.push(Arc::new(ev));
            s.result = Some(result);
            tracing::info!(job = %id, state = ?state, "finished job loaded from the run directory");
            return Ok(());
        }
        let (job, cancel_rx) = self.insert_job(id, spec.clone(), pb::JobState::Queued);
        let fail = |message: String| {
            tracing::error!(job = %id, "{message}");
            let result = pb::JobResult {
                job_id: id.to_string(),
                state: pb::JobState::Failed as i32,
                message: message.clone(),
                run_dir: dir.display().to_string(),
                spec: Some(pb::JobSpec::from(&spec)),
                ..Default::default()
            };
            job.lock().result = Some(result.clone());
            let _ = rundir.write_result(&result);
            job.publish(
                pb::ProgressEvent {
                    job_id: id.to_string(),
                    state: pb::JobState::Failed as i32,
                    message,
                    ..Default::default()
                },
                &rundir,
            );
        };
        let valid = match spec.validate_with(&self.opts.limits) {
            Ok(v) => v,
            Err(e) => {
                fail(format!("failed: cannot resume after a restart: the spec is not valid under this coordinator's limits: {e}"));
                return Ok(());
            }
        };
        let ck_path = dir.join(ckpt::FILE_NAME);
        let start = match std::fs::read(&ck_path) {
            Ok(bytes) => {
                match Checkpoint::parse(
                    &bytes,
                    &ck_path.display().to_string(),
                    &ckpt::spec_hash(&spec),
                ) {
                    Ok(ck) => Start::Resume(Box::new(ck)),
                    Err(e) => {
                        fail(format!("failed: cannot resume after a restart: {e}"));
                        return Ok(());
                    }
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Start::Again,
            Err(e) => {
                fail(format!(
                    "failed: cannot resume after a restart: checkpoint {}: {e}",
                    ck_path.display()
                ));
                return Ok(());
            }
        };
        tracing::info!(job = %id, "resuming the job after a restart");
        self.spawn_job(job, valid, rundir, cancel_rx, start);
        Ok(())
    }
}

/// How a job loop starts.
enum Start {
    /// A new job (with the report of a failure to write its run directory).
    Fresh(Option<String>),
    /// After a coordinator restart, from a checkpoint.
    Resume(Box<Checkpoint>),
    /// After a coordinator restart, with no checkpoint: from generation 0.
    Again,
}

pub fn migration_to_pb(r: &MigrationRecord) -> pb::MigrationRecord {
    pb::MigrationRecord {
        generation: r.generation as u32,
        source: r.source as u32,
        destination: r.destination as u32,
        count: r.count as u32,
        accepted: r.accepted as u32,
    }
}

/// Metrics of the current populations for the current stage.
struct Metrics {
    hypervolume: f64,
    best: Vec<f64>,
    feasible: u32,
    islands: Vec<pb::IslandProgress>,
}

fn automatic_reference(front: &[Vec<f64>], n_obj: usize) -> Vec<f64> {
    (0..n_obj)
        .map(|j| {
            let max = front.iter().map(|f| f[j]).fold(f64::NEG_INFINITY, f64::max);
            let min = front.iter().map(|f| f[j]).fold(f64::INFINITY, f64::min);
            if !max.is_finite() {
                return 1.0;
            }
            let span = (max - min).abs().max(max.abs() * 0.1).max(1e-9);
            max + 0.1 * span
        })
        .collect()
}

/// Hypervolume of a front against a reference point; points not dominating the reference
/// point contribute nothing.
pub fn front_hypervolume(front: &[Vec<f64>], reference: &[f64]) -> f64 {
    let pts: Vec<Vec<f64>> = front
        .iter()
        .filter(|f| f.iter().zip(reference).all(|(a, r)| a < r))
        .cloned()
        .collect();
    if pts.is_empty() {
        return 0.0;
    }
    algo::hypervolume::hypervolume(&pts, reference)
}

fn metrics(islands: &[IslandRun], reference: &[f64]) -> Metrics {
    let n_obj = reference.len();
    let mut best = vec![f64::INFINITY; n_obj];
    let mut feasible = 0u32;
    let mut per = Vec::new();
    let mut fronts = Vec::with_capacity(islands.len());
    for (i, isl) in islands.iter().enumerate() {
        let pop = isl.algo.population();
        let mut ib = vec![f64::INFINITY; n_obj];
        let mut feas = 0u32;
        for ind in pop {
            for (b, v) in ib.iter_mut().zip(&ind.f) {
                *b = b.min(*v);
            }
            if isl.lookup(&ind.x).is_some_and(|r| r.1) {
                feas += 1;
            }
        }
        // The island's front, once: its hypervolume, its diversity and the union's part.
        let island_front = isl.algo.front();
        let front: Vec<Vec<f64>> = island_front.iter().map(|i| i.f.clone()).collect();
        for (b, v) in best.iter_mut().zip(&ib) {
            *b = b.min(*v);
        }
        feasible += feas;
        per.push(pb::IslandProgress {
            island: i as u32,
            generation: isl.algo.generation() as u32,
            hypervolume: front_hypervolume(&front, reference),
            best: ib,
            feasible: feas,
            population: pop.len() as u32,
            diversity: arch::diversity_of(&island_front),
        });
        fronts.push(island_front);
    }
    let front: Vec<Vec<f64>> = arch::union_of_fronts(fronts)
        .into_iter()
        .map(|(_, i)| i.f)
        .collect();
    Metrics {
        hypervolume: front_hypervolume(&front, reference),
        best,
        feasible,
        islands: per,
    }
}

/// An async-mode island batch: island, decision vectors, dispatch outcome.
type IslandBatch = (
    usize,
    Vec<Vec<f64>>,
    Result<Vec<EvalOutcome>, DispatchError>,
);

struct Loop {
    job: Arc<Job>,
    valid: ValidJob,
    pool: Arc<WorkerPool>,
    dopts: DispatchOptions,
    rundir: RunDir,
    cancel: watch::Receiver<bool>,
    start: Instant,
    evaluations: u64,
    failed_evaluations: u64,
    stage: usize,
    reference: Vec<f64>,
    /// Time spent waiting for workers (s).
    dispatch_time_s: f64,
    /// Every migration so far.
    migrations: Vec<MigrationRecord>,
    /// Migrations of the last barrier, for the next event.
    fresh_migrations: Vec<MigrationRecord>,
    hypervolume_history: Vec<pb::HypervolumeSample>,
    /// Vectors quarantined by the dispatcher, in the order met.
    quarantined: Vec<pb::QuarantinedVector>,
    /// Bounds shrinks made so far, in stage order.
    shrinks: Vec<arch::ShrinkRecord>,
    /// The verification of the result (ascent jobs that succeeded).
    verification: Vec<pb::Verification>,
    verification_evaluations: u64,
    /// Coordinator restarts this job went through, and the generation it last resumed from.
    restarts: u32,
    resumed_from: u64,
    spec_hash: String,
    /// Reports (run-directory write failures) for the next event's message.
    warnings: Vec<String>,
    /// Checkpoints written, total bytes, largest size (bytes) and total time (s).
    ck_count: u64,
    ck_bytes: u64,
    ck_max_bytes: u64,
    ck_time_s: f64,
    /// Checkpoints skipped because the previous write was still running.
    ck_skipped: u64,
    /// Boundaries not checkpointed because the last checkpoint is younger than `ck_interval`.
    ck_deferred: u64,
    /// Least wall time between two checkpoints ([`ManagerOptions::checkpoint_interval`]).
    ck_interval: std::time::Duration,
    /// When the last checkpoint was taken.
    ck_last: Option<Instant>,
    /// The checkpoint write in flight (a blocking task): its outcome, size and duration.
    ck_task: Option<tokio::task::JoinHandle<CheckpointWrite>>,
    /// The refinement's progress, carried by every event once it has started.
    refine_progress: Option<pb::RefinementProgress>,
    /// The refinement's outcome, for the result.
    refinement: Option<pb::Refinement>,
}

/// Outcome of one checkpoint write: result (a first failure's report), bytes, seconds.
type CheckpointWrite = (Result<(), Option<String>>, u64, f64);

enum Stop {
    Done(String),
    Cancelled,
    Failed(String),
}

impl Loop {
    fn event(
        &mut self,
        state: pb::JobState,
        generation: u64,
        m: Option<&Metrics>,
        message: String,
    ) {
        let migrations = std::mem::take(&mut self.fresh_migrations)
            .iter()
            .map(migration_to_pb)
            .collect();
        let mut message = message;
        for w in std::mem::take(&mut self.warnings) {
            message = if message.is_empty() {
                w
            } else {
                format!("{message}; {w}")
            };
        }
        let wall = self.start.elapsed().as_secs_f64();
        let ev = pb::ProgressEvent {
            job_id: self.job.id.clone(),
            state: state as i32,
            generation: generation as u32,
            evaluations: self.evaluations,
            evaluations_per_second: if wall > 0.0 {
                self.evaluations as f64 / wall
            } else {
                0.0
            },
            hypervolume: m.map(|m| m.hypervolume).unwrap_or(0.0),
            reference_point: self.reference.clone(),
            best: m.map(|m| m.best.clone()).unwrap_or_default(),
            objectives: self.valid.stages[self.stage].names.clone(),
            feasible: m.map(|m| m.feasible).unwrap_or(0),
            islands: m.map(|m| m.islands.clone()).unwrap_or_default(),
            wall_time_s: wall,
            message,
            stage: self.stage as u32,
            migrations,
            refinement: self.refine_progress,
        };
        self.job.publish(ev, &self.rundir);
    }

    /// The hypervolume reference point of the current stage: the spec's in the last stage if
    /// it gives one, else [`automatic_reference`] of `front` (the result front when the stage
    /// started).
    fn reference_for_stage(&self, front: &[(usize, Individual)]) -> Vec<f64> {
        let last = self.valid.stages.len() - 1;
        if self.stage == last && !self.valid.spec.reference_point.is_empty() {
            return self.valid.spec.reference_point.clone();
        }
        let front: Vec<Vec<f64>> = front.iter().map(|(_, i)| i.f.clone()).collect();
        automatic_reference(&front, self.valid.stages[self.stage].exprs.len())
    }

    /// Sends `all` to the workers (the dispatcher: chunks, deadlines, retries, reassembly by
    /// index), publishing "waiting for a worker" events while none is reachable; counts the
    /// dispatch time.
    async fn dispatch(&mut self, all: &[Vec<f64>]) -> Result<Vec<EvalOutcome>, Stop> {
        let t0 = Instant::now();
        let job = self.job.clone();
        let rundir = self.rundir.clone();
        let id = self.job.id.clone();
        let start = self.start;
        let evaluations = self.evaluations;
        let mut waiting = move |w: bool| {
            let (state, msg) = if w {
                tracing::warn!(job = %id, "no worker reachable: the job waits for a worker");
                (
                    pb::JobState::WaitingForWorkers,
                    "no worker reachable: waiting for a worker (start ascent-worker --coordinator URL, or pass --worker URL to the coordinator)".to_string(),
                )
            } else {
                tracing::info!(job = %id, "a worker is reachable again: resuming");
                (
                    pb::JobState::Running,
                    "worker reachable: resuming".to_string(),
                )
            };
            let last = job.last_event();
            let mut ev = last.unwrap_or_default();
            ev.job_id = id.clone();
            ev.state = state as i32;
            ev.evaluations = evaluations;
            ev.wall_time_s = start.elapsed().as_secs_f64();
            ev.message = msg;
            job.publish(ev, &rundir);
        };
        let outcomes = self
            .pool
            .evaluate(
                &self.valid.problem_pb,
                all,
                &self.dopts,
                &mut self.cancel,
                &mut waiting,
            )
            .await
            .map_err(|e| match e {
                DispatchError::Cancelled => Stop::Cancelled,
                other => Stop::Failed(other.to_string()),
            })?;
        self.dispatch_time_s += t0.elapsed().as_secs_f64();
        Ok(outcomes)
    }

    /// Evaluates one round of the run's asks ([`Run::ask`]) on the workers and tells the
    /// outcomes; returns the boundary when the round finished one.
    async fn round(&mut self, run: &mut Run) -> Result<Option<Boundary>, Stop> {
        let Some(asks) = run.ask() else {
            return Err(Stop::Failed(
                "internal: the run has no round left to ask".into(),
            ));
        };
        let generation = asks.generation;
        let all: Vec<Vec<f64>> = asks.vectors().cloned().collect();
        let outcomes = self.dispatch(&all).await?;
        let mut outcomes = outcomes.into_iter();
        let mut raw = Vec::with_capacity(all.len());
        for (i, batch) in &asks.batches {
            for x in batch {
                let o = outcomes
                    .next()
                    .unwrap_or_else(|| EvalOutcome::Err("no outcome for the vector".into()));
                raw.push(self.outcome_raw(o, *i, generation, x)?);
            }
        }
        self.evaluations += raw.len() as u64;
        let boundary = run
            .tell(asks, raw)
            .map_err(|e| Stop::Failed(e.to_string()))?;
        self.stage = run.stage();
        Ok(boundary)
    }

    /// The raw vector of one dispatch outcome: a failed evaluation gets the penalty vector
    /// ([`FAILED_RAW_VALUE`], infeasible); a quarantined vector is recorded (island,
    /// generation, x, attempts, reason) and gets the penalty with `on_poison = "worst"`, or
    /// ends the job with `on_poison = "fail"`.
    fn outcome_raw(
        &mut self,
        o: EvalOutcome,
        island: usize,
        generation: u64,
        x: &[f64],
    ) -> Result<(Vec<f64>, bool), Stop> {
        let n_raw = self.valid.info.raw_names.len();
        match o {
            EvalOutcome::Ok { raw, feasible } => Ok((raw, feasible)),
            EvalOutcome::Err(e) => {
                self.failed_evaluations += 1;
                if self.failed_evaluations <= 5 {
                    tracing::warn!(job = %self.job.id, error = %e, "evaluation failed; penalised");
                }
                Ok((vec![FAILED_RAW_VALUE; n_raw], false))
            }
            EvalOutcome::Quarantined { attempts, reason } => {
                tracing::error!(job = %self.job.id, island, generation, ?x, attempts, %reason, "decision vector quarantined");
                self.quarantined.push(pb::QuarantinedVector {
                    island: island as u32,
                    generation: generation as u32,
                    x: x.to_vec(),
                    attempts,
                    reason: reason.clone(),
                });
                match self.valid.on_poison {
                    OnPoison::Worst => {
                        self.failed_evaluations += 1;
                        Ok((vec![FAILED_RAW_VALUE; n_raw], false))
                    }
                    OnPoison::Fail => Err(Stop::Failed(format!(
                        "decision vector x = {x:?} of island {island}, generation {generation}, was quarantined after {attempts} attempts: {reason} (on_poison = \"fail\")"
                    ))),
                }
            }
        }
    }

    /// Takes the outcome of the checkpoint write in flight, waiting for it if `wait`; returns
    /// whether no write is in flight any more.
    async fn collect_checkpoint(&mut self, wait: bool) -> bool {
        let Some(h) = self.ck_task.take() else {
            return true;
        };
        if !wait && !h.is_finished() {
            self.ck_task = Some(h);
            return false;
        }
        match h.await {
            Ok((Ok(()), bytes, dt)) => {
                self.ck_count += 1;
                self.ck_bytes += bytes;
                self.ck_max_bytes = self.ck_max_bytes.max(bytes);
                self.ck_time_s += dt;
            }
            Ok((Err(first), _, _)) => {
                if let Some(w) = first {
                    self.job.lock().storage_warning = Some(w.clone());
                    self.warnings.push(w);
                }
            }
            Err(e) => tracing::error!(job = %self.job.id, "checkpoint task: {e}"),
        }
        true
    }

    /// Checkpoints the boundary after generation `completed` (sync mode): the state is copied
    /// here, then serialised and written by a blocking task (temporary file, fsync, rename,
    /// directory fsync) while the next generation runs. While a write is still in flight the
    /// boundary is skipped (counted), so the loop never waits for the disk and at most one
    /// write is pending; a resume then starts from the last checkpoint written.
    /// The caller has checked ([`Loop::collect_checkpoint`]) that no write is in flight.
    fn checkpoint(&mut self, run: &Run, completed: u64) {
        self.checkpoint_with(run, completed, None)
    }

    /// [`Loop::checkpoint`], with the refinement's state when it runs.
    fn checkpoint_with(
        &mut self,
        run: &Run,
        completed: u64,
        refine: Option<ckpt::RefineCheckpoint>,
    ) {
        let t0 = Instant::now();
        self.ck_last = Some(t0);
        let state = match run.state() {
            Ok(s) => s,
            Err(e) => {
                // A driver bug, not a storage fault: the boundary is not checkpointed.
                tracing::error!(job = %self.job.id, generation = completed, "checkpoint: {e}");
                return;
            }
        };
        let ck = Checkpoint {
            format_version: ckpt::FORMAT_VERSION,
            spec_hash: self.spec_hash.clone(),
            job_id: self.job.id.clone(),
            generation: state.generation,
            stage: state.stage,
            evaluations: self.evaluations,
            failed_evaluations: self.failed_evaluations,
            wall_time_s: self.start.elapsed().as_secs_f64(),
            dispatch_time_s: self.dispatch_time_s,
            restarts: self.restarts,
            reference: self.reference.clone(),
            islands: state.islands,
            migrator: state.migrator,
            migrations: self.migrations.clone(),
            hypervolume_history: self
                .hypervolume_history
                .iter()
                .map(ckpt::hv_from_pb)
                .collect(),
            quarantined: self
                .quarantined
                .iter()
                .map(ckpt::quarantined_from_pb)
                .collect(),
            shrinks: self.shrinks.clone(),
            refine,
        };
        let copy_s = t0.elapsed().as_secs_f64();
        let rundir = self.rundir.clone();
        let id = self.job.id.clone();
        self.ck_task = Some(tokio::task::spawn_blocking(move || {
            let t1 = Instant::now();
            let bytes = ck.to_bytes();
            let serialise_s = copy_s + t1.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let r = rundir.write_checkpoint(&bytes);
            let dt = t1.elapsed().as_secs_f64();
            tracing::debug!(job = %id, generation = completed, bytes = bytes.len(), serialise_ms = serialise_s * 1e3, write_ms = dt * 1e3, "checkpoint written");
            (r, bytes.len() as u64, serialise_s + dt)
        }));
    }

    /// Restores a checkpoint into the loop; returns the run, resumed at the boundary after the
    /// checkpoint's generation, and that generation.
    fn restore(&mut self, ck: Checkpoint) -> Result<(Run, u64), String> {
        let path = self
            .rundir
            .path()
            .join(ckpt::FILE_NAME)
            .display()
            .to_string();
        let run = ck
            .restore_run(self.valid.plan(), &path)
            .map_err(|e| e.to_string())?;
        self.stage = ck.stage;
        self.evaluations = ck.evaluations;
        self.failed_evaluations = ck.failed_evaluations;
        self.dispatch_time_s = ck.dispatch_time_s;
        self.start = Instant::now()
            .checked_sub(std::time::Duration::from_secs_f64(ck.wall_time_s.max(0.0)))
            .unwrap_or_else(Instant::now);
        self.restarts = ck.restarts + 1;
        self.resumed_from = ck.generation;
        self.reference = ck.reference;
        self.migrations = ck.migrations;
        self.hypervolume_history = ck.hypervolume_history.iter().map(ckpt::hv_to_pb).collect();
        self.quarantined = ck.quarantined.iter().map(ckpt::quarantined_to_pb).collect();
        self.shrinks = ck.shrinks;
        Ok((run, ck.generation))
    }

    /// Raw vectors of an island's dispatch outcomes ([`Loop::outcome_raw`]).
    fn outcomes_to_raw(
        &mut self,
        outcomes: Vec<EvalOutcome>,
        island: usize,
        generation: u64,
        xs: &[Vec<f64>],
    ) -> Result<Vec<(Vec<f64>, bool)>, Stop> {
        outcomes
            .into_iter()
            .zip(xs)
            .map(|(o, x)| self.outcome_raw(o, island, generation, x))
            .collect()
    }

    /// Async mode (PaGMO's model): every island dispatches its next batch as soon as its last
    /// one returned; migration happens per island through the database of deposits
    /// ([`Migrator::migrate_one`]). One event per generation completed by every island. The
    /// result depends on timing: not reproducible. Single stage only (validated).
    async fn run_async(&mut self, run: &mut Run) -> Stop {
        let stop = self.valid.spec.stop.clone();
        let generations = u64::from(stop.generations);
        self.event(
            pb::JobState::Running,
            0,
            None,
            "started (async mode: not reproducible)".into(),
        );
        if let Err(s) = self.round(run).await {
            return s;
        }
        self.reference = self.reference_for_stage(&run.front());
        // From here on the islands run on their own: async mode is not a generation loop.
        let (islands, migrator) = run.parts_mut();
        let m = metrics(islands, &self.reference);
        self.hypervolume_history.push(pb::HypervolumeSample {
            generation: 0,
            stage: 0,
            union: m.hypervolume,
            islands: m.islands.iter().map(|i| i.hypervolume).collect(),
        });
        self.event(pb::JobState::Running, 0, Some(&m), String::new());
        let mut reported = 0u64;
        let mut raw_db = arch::RawMap::default();
        let mut tasks: tokio::task::JoinSet<IslandBatch> = tokio::task::JoinSet::new();
        let launch = |tasks: &mut tokio::task::JoinSet<_>,
                      lp: &Loop,
                      i: usize,
                      xs: Vec<Vec<f64>>| {
            let pool = lp.pool.clone();
            let problem = lp.valid.problem_pb.clone();
            let dopts = lp.dopts.clone();
            let mut cancel = lp.cancel.clone();
            let id = lp.job.id.clone();
            tasks.spawn(async move {
                let mut waiting = move |w: bool| {
                    if w {
                        tracing::warn!(job = %id, island = i, "no worker reachable: the island waits");
                    }
                };
                let r = pool
                    .evaluate(&problem, &xs, &dopts, &mut cancel, &mut waiting)
                    .await;
                (i, xs, r)
            });
        };
        for (i, isl) in islands.iter_mut().enumerate() {
            if generations > 0 {
                launch(&mut tasks, self, i, isl.algo.ask());
            }
        }
        let mut ending: Option<Stop> = None;
        let t0 = Instant::now();
        while let Some(joined) = tasks.join_next().await {
            let (i, xs, r) = match joined {
                Ok(v) => v,
                Err(e) => {
                    ending.get_or_insert(Stop::Failed(format!("dispatch task: {e}")));
                    continue;
                }
            };
            if ending.is_some() {
                continue;
            }
            let outcomes = match r {
                Ok(o) => o,
                Err(DispatchError::Cancelled) => {
                    ending = Some(Stop::Cancelled);
                    tasks.abort_all();
                    continue;
                }
                Err(e) => {
                    ending = Some(Stop::Failed(e.to_string()));
                    tasks.abort_all();
                    continue;
                }
            };
            let working = if islands[i].algo.population().is_empty() {
                0
            } else {
                islands[i].algo.generation() + 1
            };
            let out = match self.outcomes_to_raw(outcomes, i, working, &xs) {
                Ok(o) => o,
                Err(s) => {
                    ending = Some(s);
                    tasks.abort_all();
                    continue;
                }
            };
            self.evaluations += out.len() as u64;
            let before = islands[i].algo.generation();
            if let Err(e) = arch::tell_raw(&mut islands[i], xs, out, &self.valid.stages[0].exprs) {
                ending = Some(Stop::Failed(format!("island {i}: tell: {e}")));
                tasks.abort_all();
                continue;
            }
            let g = islands[i].algo.generation();
            if g > before && migrator.due(g, generations) {
                match arch::migrate_island_async(migrator, islands, &mut raw_db, i, g) {
                    Ok(log) => {
                        self.migrations.extend_from_slice(&log);
                        self.fresh_migrations.extend_from_slice(&log);
                    }
                    Err(e) => {
                        ending = Some(Stop::Failed(e));
                        tasks.abort_all();
                        continue;
                    }
                }
            }
            let min_gen = islands
                .iter()
                .map(|isl| isl.algo.generation())
                .min()
                .unwrap_or(0);
            while reported < min_gen {
                reported += 1;
                let m = metrics(islands, &self.reference);
                self.hypervolume_history.push(pb::HypervolumeSample {
                    generation: reported as u32,
                    stage: 0,
                    union: m.hypervolume,
                    islands: m.islands.iter().map(|i| i.hypervolume).collect(),
                });
                self.event(pb::JobState::Running, reported, Some(&m), String::new());
            }
            let budget = stop.max_evaluations > 0 && self.evaluations >= stop.max_evaluations;
            let wall = stop.max_wall_time_s > 0.0
                && self.start.elapsed().as_secs_f64() >= stop.max_wall_time_s;
            if budget || wall {
                ending = Some(Stop::Done(if budget {
                    format!("evaluation budget {} reached", stop.max_evaluations)
                } else {
                    format!("wall time {} s reached", stop.max_wall_time_s)
                }));
                tasks.abort_all();
                continue;
            }
            if islands[i].algo.generation() < generations {
                let xs = islands[i].algo.ask();
                launch(&mut tasks, self, i, xs);
            }
        }
        self.dispatch_time_s += t0.elapsed().as_secs_f64();
        ending.unwrap_or_else(|| Stop::Done(format!("{generations} generations (async mode)")))
    }

    /// The sync loop: drives the [`Run`] round by round, and at every boundary makes the
    /// event and hypervolume sample, checks the stop rules and cancellation, and checkpoints.
    /// With `resumed = Some(g)` the run and the loop's state come from the checkpoint of the
    /// boundary after generation `g` (its event and hypervolume sample were already made),
    /// else from scratch.
    async fn run(&mut self, run: &mut Run, resumed: Option<u64>) -> Stop {
        if self.valid.archipelago.asynchronous {
            return self.run_async(run).await;
        }
        let stop = self.valid.spec.stop.clone();
        let generations = u64::from(stop.generations);
        let mut completed;
        let mut sample = true;
        if let Some(g) = resumed {
            completed = g;
            sample = false;
            let m = metrics(run.islands(), &self.reference);
            let msg = format!(
                "resumed from the checkpoint of generation {g} after a coordinator restart (restart {})",
                self.restarts
            );
            tracing::info!(job = %self.job.id, "{msg}");
            self.event(pb::JobState::Running, g, Some(&m), msg);
        } else {
            let msg = if self.restarts > 0 {
                "started again from generation 0 after a coordinator restart (no checkpoint)"
            } else {
                "started"
            };
            self.event(pb::JobState::Running, 0, None, msg.into());
            // Initial populations.
            if let Err(s) = self.round(run).await {
                return s;
            }
            self.reference = self.reference_for_stage(&run.front());
            completed = 0;
        }
        loop {
            if sample {
                let m = metrics(run.islands(), &self.reference);
                self.hypervolume_history.push(pb::HypervolumeSample {
                    generation: completed as u32,
                    stage: self.stage as u32,
                    union: m.hypervolume,
                    islands: m.islands.iter().map(|i| i.hypervolume).collect(),
                });
                self.event(pb::JobState::Running, completed, Some(&m), String::new());
            }
            sample = true;
            if completed >= generations {
                return Stop::Done(format!("{generations} generations"));
            }
            if stop.max_evaluations > 0 && self.evaluations >= stop.max_evaluations {
                return Stop::Done(format!(
                    "evaluation budget {} reached",
                    stop.max_evaluations
                ));
            }
            if stop.max_wall_time_s > 0.0
                && self.start.elapsed().as_secs_f64() >= stop.max_wall_time_s
            {
                return Stop::Done(format!("wall time {} s reached", stop.max_wall_time_s));
            }
            if *self.cancel.borrow() {
                return Stop::Cancelled;
            }
            if self.ck_last.is_some_and(|t| t.elapsed() < self.ck_interval) {
                self.ck_deferred += 1;
            } else if self.collect_checkpoint(false).await {
                self.checkpoint(run, completed);
            } else {
                self.ck_skipped += 1;
            }
            // One generation, through its boundary (stage switch, shrink round, migration).
            let boundary = loop {
                match self.round(run).await {
                    Ok(Some(b)) => break b,
                    Ok(None) => {}
                    Err(s) => return s,
                }
            };
            completed = boundary.generation;
            if let Some(start) = boundary.stage_start {
                let st = start.stage;
                if let Some(sh) = &start.shrunk {
                    self.shrinks.push(sh.record.clone());
                }
                self.reference = self.reference_for_stage(&start.front);
                let mut msg = format!(
                    "stage {st}: objectives {:?} from generation {completed}",
                    self.valid.stages[st].names
                );
                if let Some(sh) = start.shrunk {
                    msg = format!("{msg}; {}", sh.message);
                }
                tracing::info!(job = %self.job.id, "{msg}");
                self.event(pb::JobState::Running, completed, None, msg);
            }
            self.migrations.extend_from_slice(&boundary.migrations);
            self.fresh_migrations = boundary.migrations;
        }
    }

    /// The refinement after the global stages (`[refine]`, docs/jobs.md): independent pattern
    /// searches from the best members of the final front, every active search's poll sent to
    /// the workers as one round, with an event per iteration and a checkpoint at the
    /// iteration boundaries (as at generation boundaries). With `resume`, the refinement
    /// continues from a checkpoint's state. `global` is the global stages' stop message.
    async fn refine(
        &mut self,
        run: &mut Run,
        cfg: RefineConfig,
        resume: Option<ckpt::RefineCheckpoint>,
        global: String,
    ) -> Stop {
        let generation = run.completed();
        let bounds = self.valid.info.bounds.clone();
        let m = (!self.reference.is_empty()).then(|| metrics(run.islands(), &self.reference));
        let mut r = match resume {
            Some(rc) => match Refinement::resume(cfg.clone(), bounds, rc.state) {
                Ok(r) => {
                    let msg = format!(
                        "resumed from the checkpoint of generation {generation}, refinement iteration {}, after a coordinator restart (restart {})",
                        r.state().iteration,
                        self.restarts
                    );
                    tracing::info!(job = %self.job.id, "{msg}");
                    self.refine_progress = Some(refine_progress_pb(&r));
                    self.event(pb::JobState::Running, generation, m.as_ref(), msg);
                    r
                }
                Err(e) => return Stop::Failed(format!("checkpoint: {e}")),
            },
            None => {
                let starts = refine::rank_starts(&cfg, refine::front_candidates(run.islands()));
                let n = starts.len();
                let r = match Refinement::new(cfg.clone(), bounds, starts) {
                    Ok(r) => r,
                    Err(e) => return Stop::Failed(e),
                };
                let msg = format!(
                    "refinement: {} from the {n} best of the final front (of {} asked), budget {} evaluations; objective {:?}, constraint {:?} (feasibility first)",
                    cfg.algorithm.name(),
                    cfg.starts,
                    cfg.evaluations,
                    cfg.objective.text(),
                    cfg.constraint.as_ref().map_or("", |c| c.text()),
                );
                tracing::info!(job = %self.job.id, "{msg}");
                self.refine_progress = Some(refine_progress_pb(&r));
                self.event(pb::JobState::Running, generation, m.as_ref(), msg);
                r
            }
        };
        while let Some(ask) = r.ask() {
            if *self.cancel.borrow() {
                return Stop::Cancelled;
            }
            if self.ck_last.is_some_and(|t| t.elapsed() < self.ck_interval) {
                self.ck_deferred += 1;
            } else if self.collect_checkpoint(false).await {
                let rc = ckpt::RefineCheckpoint {
                    state: r.state().clone(),
                    global_stop: global.clone(),
                };
                self.checkpoint_with(run, generation, Some(rc));
            } else {
                self.ck_skipped += 1;
            }
            let all: Vec<Vec<f64>> = ask.vectors().cloned().collect();
            let outcomes = match self.dispatch(&all).await {
                Ok(o) => o,
                Err(s) => return s,
            };
            let mut outcomes = outcomes.into_iter();
            let mut raw = Vec::with_capacity(all.len());
            for (k, batch) in &ask.batches {
                let island = r.searches()[*k].island;
                for x in batch {
                    let o = outcomes
                        .next()
                        .unwrap_or_else(|| EvalOutcome::Err("no outcome for the vector".into()));
                    match self.outcome_raw(o, island, generation, x) {
                        Ok(v) => raw.push(v),
                        Err(s) => return s,
                    }
                }
            }
            self.evaluations += raw.len() as u64;
            if let Err(e) = r.tell(ask, raw) {
                return Stop::Failed(e);
            }
            let p = refine_progress_pb(&r);
            self.refine_progress = Some(p);
            let msg = format!(
                "refinement iteration {}: {} of {} evaluations, best objective {:.10e}, constraint {:.3e}{} ({} of {} searches active)",
                p.iteration,
                p.evaluations,
                p.budget,
                p.best_objective,
                p.best_constraint,
                if p.best_feasible { " (feasible)" } else { " (infeasible)" },
                p.active,
                p.starts
            );
            self.event(pb::JobState::Running, generation, m.as_ref(), msg);
        }
        let out = self.refinement_pb(&r);
        let best = &out.points[out.best as usize];
        let msg = format!(
            "{global}; refinement: {} iterations, {} evaluations, best objective {:.10e} (from {:.10e}), constraint {:.3e} ({})",
            out.iterations,
            out.evaluations,
            best.objective,
            best.start_objective,
            best.constraint,
            if best.feasible { "feasible" } else { "infeasible" }
        );
        self.refinement = Some(out);
        Stop::Done(msg)
    }

    /// The result's refinement section.
    fn refinement_pb(&self, r: &Refinement) -> pb::Refinement {
        let cfg = r.config();
        let exprs = &self.valid.stages[self.valid.stages.len() - 1].exprs;
        let points = r
            .searches()
            .iter()
            .map(|s| {
                let a = cfg.score(&s.start.raw);
                let b = cfg.score(&s.centre.raw);
                pb::RefinedPoint {
                    island: s.island as u32,
                    start_x: s.start.x.clone(),
                    start_raw: s.start.raw.clone(),
                    start_objective: a.objective,
                    start_constraint: a.constraint,
                    x: s.centre.x.clone(),
                    raw: s.centre.raw.clone(),
                    objective: b.objective,
                    constraint: b.constraint,
                    feasible: b.feasible(),
                    problem_feasible: s.centre.feasible,
                    f: crate::objective::compose_all(exprs, &s.centre.raw),
                    evaluations: s.evaluations,
                    iterations: s.iterations,
                    improvements: s.improvements,
                    step: s.step,
                    stopped: s.status.name().to_string(),
                }
            })
            .collect();
        pb::Refinement {
            algorithm: cfg.algorithm.name().to_string(),
            objective: cfg.objective.text().to_string(),
            constraint: cfg
                .constraint
                .as_ref()
                .map(|c| c.text().to_string())
                .unwrap_or_default(),
            evaluations: r.state().evaluations,
            budget: cfg.evaluations,
            iterations: r.state().iteration,
            points,
            best: r.best().unwrap_or(0) as u32,
        }
    }

    fn result(&self, islands: &[IslandRun], state: pb::JobState, message: String) -> pb::JobResult {
        let to_pb = |island: usize, ind: &Individual| {
            let (raw, feasible) = islands[island]
                .lookup(&ind.x)
                .cloned()
                .unwrap_or((vec![], false));
            pb::Individual {
                x: ind.x.clone(),
                f: ind.f.clone(),
                raw,
                feasible,
                island: island as u32,
            }
        };
        let front: Vec<pb::Individual> = arch::islands_front(islands)
            .iter()
            .map(|(i, ind)| to_pb(*i, ind))
            .collect();
        let pts: Vec<Vec<f64>> = front.iter().map(|i| i.f.clone()).collect();
        let hv = if self.reference.is_empty() {
            0.0
        } else {
            front_hypervolume(&pts, &self.reference)
        };
        let populations = islands
            .iter()
            .enumerate()
            .map(|(i, isl)| pb::IslandPopulation {
                island: i as u32,
                individuals: isl
                    .algo
                    .population()
                    .iter()
                    .map(|ind| to_pb(i, ind))
                    .collect(),
                hypervolume: if self.reference.is_empty() {
                    0.0
                } else {
                    let f: Vec<Vec<f64>> = isl.algo.front().into_iter().map(|i| i.f).collect();
                    front_hypervolume(&f, &self.reference)
                },
                diversity: isl.diversity(),
            })
            .collect();
        pb::JobResult {
            job_id: self.job.id.clone(),
            state: state as i32,
            wall_time_s: self.start.elapsed().as_secs_f64(),
            evaluations: self.evaluations,
            generations: islands
                .iter()
                .map(|i| i.algo.generation())
                .min()
                .unwrap_or(0) as u32,
            hypervolume: hv,
            reference_point: self.reference.clone(),
            objectives: self.valid.stages[self.stage].names.clone(),
            raw_names: self.valid.info.raw_names.clone(),
            front,
            populations,
            spec: Some(pb::JobSpec::from(&self.valid.spec)),
            run_dir: self.rundir.path().display().to_string(),
            message,
            coordinator_time_s: (self.start.elapsed().as_secs_f64() - self.dispatch_time_s)
                .max(0.0),
            migrations: self.migrations.iter().map(migration_to_pb).collect(),
            hypervolume_history: self.hypervolume_history.clone(),
            reproducible: !self.valid.archipelago.asynchronous,
            quarantined: self.quarantined.clone(),
            dispatch: Some(self.dopts.stats.to_pb()),
            restarts: self.restarts,
            resumed_from_generation: self.resumed_from as u32,
            shrinks: self.shrinks.iter().map(ckpt::shrink_to_pb).collect(),
            verification: self.verification.clone(),
            verification_quantities: if self.verification.is_empty() {
                vec![]
            } else {
                ascent_shared::verification::QUANTITIES
                    .iter()
                    .map(|(n, _, _)| n.to_string())
                    .collect()
            },
            fitness_version: ascent_shared::objectives::FITNESS_VERSION,
            refinement: self.refinement.clone(),
        }
    }

    /// Verification of an ascent job's result (issue #23 E): the best individual (the final
    /// stage's objectives under the shrink-centre order: feasible first, then the least
    /// violating, then lexicographic) and the competitive one (the reproduction report's rule,
    /// `ascent_shared::verification::competitive_index`) are re-flown with every re-flight
    /// configuration of `ascent_shared::verification::variants`, each sent to the workers as an
    /// ordinary batch. Deterministic: the same individuals and configurations give the same
    /// bits on any worker. Benchmarks: nothing.
    #[allow(clippy::type_complexity)]
    fn verification_candidates(
        &self,
        islands: &[IslandRun],
    ) -> Result<Option<(AscentConfig, Vec<Chosen>)>, Stop> {
        use ascent_shared::verification as ver;
        let Some(ascent) = self.valid.spec.problem.ascent.clone() else {
            return Ok(None);
        };
        let cfg =
            crate::ascent_problem::config(&ascent).map_err(|e| Stop::Failed(e.to_string()))?;
        let pull_up = cfg.phase.trim().eq_ignore_ascii_case("pull-up");
        // Candidates: the final populations (island order, which the competitive rule reads,
        // like the report, which stores them), then the archive members not in them (the best
        // of `shrink_centre` may be one).
        let mut cands: Vec<Chosen> = Vec::new();
        let bits = |x: &[f64]| -> Vec<u64> { x.iter().map(|v| v.to_bits()).collect() };
        let mut seen = std::collections::HashSet::new();
        for in_population in [true, false] {
            for (i, isl) in islands.iter().enumerate() {
                let members = if in_population {
                    isl.algo.population()
                } else {
                    isl.algo.archive()
                };
                for ind in members {
                    let fresh = seen.insert(bits(&ind.x));
                    if !(in_population || fresh) {
                        continue;
                    }
                    if let Some((raw, feasible)) = isl.lookup(&ind.x) {
                        cands.push(Chosen {
                            role: String::new(),
                            in_population,
                            island: i,
                            ind: ind.clone(),
                            raw: raw.clone(),
                            feasible: *feasible,
                        });
                    }
                }
            }
        }
        // The refined points (after the final populations, before the archive-only members):
        // candidates for "best" and "competitive" like the members.
        let n_pop = cands.iter().take_while(|c| c.in_population).count();
        let exprs = &self.valid.stages[self.stage].exprs;
        let mut refined_at = Vec::new();
        if let Some(rf) = &self.refinement {
            for p in &rf.points {
                refined_at.push(n_pop + refined_at.len());
                cands.insert(
                    n_pop + refined_at.len() - 1,
                    Chosen {
                        role: String::new(),
                        in_population: true,
                        island: p.island as usize,
                        ind: Individual {
                            x: p.x.clone(),
                            f: crate::objective::compose_all(exprs, &p.raw),
                        },
                        raw: p.raw.clone(),
                        feasible: p.problem_feasible,
                    },
                );
            }
        }
        if cands.is_empty() {
            return Ok(None);
        }
        let names = &self.valid.info.raw_names;
        let idx = |n: &str| names.iter().position(|m| m == n);
        let best_x = arch::shrink_centre(islands, exprs).map(|(_, x, _, _)| x);
        let n_comp = cands.iter().take_while(|c| c.in_population).count();
        let comp = ver::competitive_index(
            n_comp,
            |i| cands[i].feasible,
            |i, k| {
                idx(k)
                    .and_then(|j| cands[i].raw.get(j).copied())
                    .unwrap_or(f64::NAN)
            },
            pull_up,
        );
        let mut chosen: Vec<Chosen> = Vec::new();
        let mut best = best_x.and_then(|bx| {
            cands
                .iter()
                .enumerate()
                .position(|(k, c)| c.ind.x == bx && !refined_at.contains(&k))
        });
        // A refined point strictly better in the same order (the first of them) is the best.
        for &k in &refined_at {
            let better = match best {
                None => true,
                Some(b) => arch::centre_cmp(
                    (cands[k].feasible, &cands[k].ind.f),
                    (cands[b].feasible, &cands[b].ind.f),
                )
                .is_lt(),
            };
            if better {
                best = Some(k);
            }
        }
        let refined = |k: usize| {
            if refined_at.contains(&k) {
                ", refined"
            } else {
                ""
            }
        };
        if let Some(b) = best {
            let mut c = cands[b].clone();
            c.role = if comp == Some(b) {
                format!("best, competitive{}", refined(b))
            } else {
                format!("best{}", refined(b))
            };
            chosen.push(c);
        }
        if let Some(k) = comp.filter(|&k| Some(k) != best) {
            let mut c = cands[k].clone();
            c.role = format!("competitive{}", refined(k));
            chosen.push(c);
        }
        // The refinement's own best point is verified whatever the order above says: with
        // role "refined", or, when it is the same decision vector as one chosen above (the
        // search did not move it), that one's role gets ", refined".
        if let Some(rf) = &self.refinement {
            if let Some(&k) = refined_at.get(rf.best as usize) {
                match chosen.iter_mut().find(|c| c.ind.x == cands[k].ind.x) {
                    Some(c) => {
                        if !c.role.ends_with("refined") {
                            c.role.push_str(", refined");
                        }
                    }
                    None => {
                        let mut c = cands[k].clone();
                        c.role = "refined".into();
                        chosen.push(c);
                    }
                }
            }
        }
        Ok(Some((cfg, chosen)))
    }

    async fn verify(
        &mut self,
        cfg: AscentConfig,
        chosen: Vec<Chosen>,
    ) -> Result<Vec<pb::Verification>, Stop> {
        use ascent_shared::verification as ver;
        let names = self.valid.info.raw_names.clone();
        let idx = |n: &str| names.iter().position(|m| m == n);
        let xs: Vec<Vec<f64>> = chosen.iter().map(|c| c.ind.x.clone()).collect();
        let flown = |raw: &[f64], feasible: bool| ver::Flown {
            values: ver::QUANTITIES
                .iter()
                .map(|(n, _, _)| idx(n).and_then(|j| raw.get(j).copied()).unwrap_or(f64::NAN))
                .collect(),
            feasible,
        };
        let mut reflights: Vec<Vec<(String, ver::Flown)>> = vec![Vec::new(); xs.len()];
        let mut waiting = |_w: bool| {};
        for (name, vcfg) in ver::variants(&cfg) {
            let map = match serde_json::to_value(&vcfg) {
                Ok(serde_json::Value::Object(m)) => m.into_iter().collect(),
                _ => {
                    return Err(Stop::Failed(
                        "verification: cannot serialise a re-flight".into(),
                    ))
                }
            };
            let problem = crate::spec::ProblemSpec {
                benchmark: None,
                ascent: Some(map),
                bounds: self.valid.spec.problem.bounds.clone(),
            }
            .to_pb();
            let t0 = Instant::now();
            let out = self
                .pool
                .evaluate(&problem, &xs, &self.dopts, &mut self.cancel, &mut waiting)
                .await
                .map_err(|e| match e {
                    DispatchError::Cancelled => Stop::Cancelled,
                    other => Stop::Failed(format!("verification {name}: {other}")),
                })?;
            self.dispatch_time_s += t0.elapsed().as_secs_f64();
            self.verification_evaluations += xs.len() as u64;
            for (k, o) in out.into_iter().enumerate() {
                let f = match o {
                    EvalOutcome::Ok { raw, feasible } => flown(&raw, feasible),
                    _ => ver::Flown {
                        values: vec![f64::NAN; ver::QUANTITIES.len()],
                        feasible: false,
                    },
                };
                reflights[k].push((name.clone(), f));
            }
        }
        let mut out = Vec::new();
        for (c, re) in chosen.into_iter().zip(reflights) {
            let v = ver::compare(flown(&c.raw, c.feasible), re);
            out.push(pb::Verification {
                role: c.role,
                individual: Some(pb::Individual {
                    x: c.ind.x,
                    f: c.ind.f,
                    raw: c.raw,
                    feasible: c.feasible,
                    island: c.island as u32,
                }),
                nominal: v.nominal.values.clone(),
                nominal_feasible: v.nominal.feasible,
                reflights: v
                    .reflights
                    .iter()
                    .map(|r| pb::Reflight {
                        name: r.name.clone(),
                        values: r.flown.values.clone(),
                        feasible: r.flown.feasible,
                        changes: r.changes.clone(),
                        max_change: r.max_change,
                    })
                    .collect(),
                max_change: v.max_change,
                robust: v.robust,
                verdict: v.verdict,
            });
        }
        Ok(out)
    }
}

/// An individual chosen for verification.
#[derive(Clone)]
struct Chosen {
    role: String,
    /// A member of a final population (else of an archive only).
    in_population: bool,
    island: usize,
    ind: Individual,
    raw: Vec<f64>,
    feasible: bool,
}

/// The progress event part of a refinement.
fn refine_progress_pb(r: &Refinement) -> pb::RefinementProgress {
    let p = r.progress();
    pb::RefinementProgress {
        iteration: p.iteration,
        evaluations: p.evaluations,
        budget: r.config().evaluations,
        best_objective: p.best.map_or(f64::NAN, |b| b.objective),
        best_constraint: p.best.map_or(f64::NAN, |b| b.constraint),
        best_feasible: p.best.is_some_and(|b| b.feasible()),
        active: p.active as u32,
        starts: p.starts as u32,
    }
}

#[allow(clippy::too_many_arguments)]
async fn run_job(
    job: Arc<Job>,
    valid: ValidJob,
    pool: Arc<WorkerPool>,
    mut dopts: DispatchOptions,
    ck_interval: std::time::Duration,
    rundir: RunDir,
    cancel: watch::Receiver<bool>,
    start: Start,
) {
    dopts.n_raw = valid.info.raw_names.len();
    dopts.stats = Arc::new(crate::dispatch::DispatchStats::default());
    let mut run = match Run::new(valid.plan()) {
        Ok(r) => r,
        Err(e) => {
            // Validation built the same algorithms; this cannot differ, but never panic.
            let ev = pb::ProgressEvent {
                job_id: job.id.clone(),
                state: pb::JobState::Failed as i32,
                message: e,
                ..Default::default()
            };
            job.publish(ev, &rundir);
            return;
        }
    };
    let spec_hash = ckpt::spec_hash(&valid.spec);
    let mut lp = Loop {
        job: job.clone(),
        valid,
        pool,
        dopts,
        rundir: rundir.clone(),
        cancel,
        start: Instant::now(),
        evaluations: 0,
        failed_evaluations: 0,
        stage: 0,
        reference: vec![],
        dispatch_time_s: 0.0,
        migrations: Vec::new(),
        fresh_migrations: Vec::new(),
        hypervolume_history: Vec::new(),
        quarantined: Vec::new(),
        shrinks: Vec::new(),
        verification: Vec::new(),
        verification_evaluations: 0,
        restarts: 0,
        resumed_from: 0,
        spec_hash,
        warnings: Vec::new(),
        ck_count: 0,
        ck_bytes: 0,
        ck_max_bytes: 0,
        ck_time_s: 0.0,
        ck_skipped: 0,
        ck_deferred: 0,
        ck_interval,
        ck_last: None,
        ck_task: None,
        refine_progress: None,
        refinement: None,
    };
    let mut resumed = None;
    let mut refine_resume = None;
    match start {
        Start::Fresh(warning) => {
            if let Some(w) = warning {
                job.lock().storage_warning = Some(w.clone());
                lp.warnings.push(w);
            }
        }
        Start::Again => lp.restarts = 1,
        Start::Resume(ck) => {
            if lp.valid.archipelago.asynchronous {
                // Async jobs are never checkpointed; a checkpoint here is not ours to trust.
                lp.restarts = 1;
            } else {
                let rc = ck.refine.clone();
                match lp.restore(*ck) {
                    Ok((r, g)) => {
                        refine_resume = rc;
                        run = r;
                        resumed = Some(g);
                    }
                    Err(e) => {
                        let message = format!("failed: cannot resume after a restart: {e}");
                        tracing::error!(job = %job.id, "{message}");
                        let result = pb::JobResult {
                            job_id: job.id.clone(),
                            state: pb::JobState::Failed as i32,
                            message: message.clone(),
                            run_dir: rundir.path().display().to_string(),
                            spec: Some(pb::JobSpec::from(&lp.valid.spec)),
                            ..Default::default()
                        };
                        let _ = rundir.write_result(&result);
                        job.lock().result = Some(result);
                        lp.event(pb::JobState::Failed, 0, None, message);
                        return;
                    }
                }
            }
        }
    }
    // A checkpoint taken during the refinement resumes there: the global stages are over.
    let mut stop = match &refine_resume {
        Some(rc) => Stop::Done(rc.global_stop.clone()),
        None => lp.run(&mut run, resumed).await,
    };
    if let (Stop::Done(global), Some(cfg)) = (&stop, lp.valid.refine.clone()) {
        let global = global.clone();
        stop = lp.refine(&mut run, cfg, refine_resume, global).await;
    }
    let islands = run.into_islands();
    if matches!(stop, Stop::Done(_)) {
        lp.event(
            pb::JobState::Running,
            islands
                .iter()
                .map(|i| i.algo.generation())
                .min()
                .unwrap_or(0),
            None,
            "verifying the result: re-flying the best and the competitive individual".into(),
        );
        match lp.verification_candidates(&islands) {
            Ok(Some((cfg, chosen))) => match lp.verify(cfg, chosen).await {
                Ok(v) => lp.verification = v,
                Err(s) => stop = s,
            },
            Ok(None) => {}
            Err(s) => stop = s,
        }
    }
    let (state, message) = match stop {
        Stop::Done(m) => (pb::JobState::Succeeded, format!("finished: {m}")),
        Stop::Cancelled => (pb::JobState::Cancelled, "cancelled".to_string()),
        Stop::Failed(m) => (pb::JobState::Failed, format!("failed: {m}")),
    };
    let wall = lp.start.elapsed().as_secs_f64();
    let coordinator_s = (wall - lp.dispatch_time_s).max(0.0);
    let message =
        format!(
        "{message} ({} evaluations, {} failed; coordinator time {:.3} s of {:.3} s wall = {:.2} %)",
        lp.evaluations,
        lp.failed_evaluations,
        coordinator_s,
        wall,
        if wall > 0.0 { 100.0 * coordinator_s / wall } else { 0.0 }
    );
    lp.collect_checkpoint(true).await;
    let mut message = message;
    if !lp.verification.is_empty() {
        let verdicts: Vec<String> = lp
            .verification
            .iter()
            .map(|v| format!("{}: {}", v.role, v.verdict))
            .collect();
        message = format!(
            "{message}; verification ({} re-flight evaluations): {}",
            lp.verification_evaluations,
            verdicts.join("; ")
        );
    }
    if lp.ck_count > 0 {
        message = format!(
            "{message}; {} checkpoints ({} boundaries within {} s of the last one, {} skipped while a write was in flight), mean {:.1} kB, max {:.1} kB, mean {:.2} ms to serialise and write",
            lp.ck_count,
            lp.ck_deferred,
            lp.ck_interval.as_secs_f64(),
            lp.ck_skipped,
            lp.ck_bytes as f64 / lp.ck_count as f64 / 1e3,
            lp.ck_max_bytes as f64 / 1e3,
            lp.ck_time_s / lp.ck_count as f64 * 1e3
        );
    }
    if let Some(f) = rundir.failure_summary() {
        message = format!("{message}; {f}; the result is served from memory");
    }
    let result = lp.result(&islands, state, message.clone());
    if let Some(w) = rundir.write_result(&result) {
        job.lock().storage_warning = Some(w.clone());
        lp.warnings.push(w);
    }
    let generation = result.generations;
    {
        let mut s = job.lock();
        s.result = Some(result);
    }
    let m = if lp.reference.is_empty() {
        None
    } else {
        Some(metrics(&islands, &lp.reference))
    };
    lp.event(state, u64::from(generation), m.as_ref(), message.clone());
    tracing::info!(job = %job.id, state = ?state, "{message}");
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_loop(on_poison: &str) -> Loop {
        let spec = crate::spec::from_toml(&format!(
            r#"
            on_poison = "{on_poison}"
            [problem.benchmark]
            name = "zdt1"
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 8
            [stop]
            generations = 2
            "#
        ))
        .expect("spec");
        let valid = spec.validate().expect("valid");
        let (events, _) = broadcast::channel(16);
        let (cancel, cancel_rx) = watch::channel(false);
        let job = Arc::new(Job {
            id: "job-test".into(),
            spec,
            state: Mutex::new(JobShared {
                state: pb::JobState::Running,
                history: vec![],
                result: None,
                storage_warning: None,
            }),
            events,
            cancel,
        });
        Loop {
            job,
            spec_hash: ckpt::spec_hash(&valid.spec),
            valid,
            pool: WorkerPool::new(),
            dopts: DispatchOptions::default(),
            rundir: RunDir::open(std::env::temp_dir().join("ascent-jobs-unit-test-unused")),
            cancel: cancel_rx,
            start: Instant::now(),
            evaluations: 0,
            failed_evaluations: 0,
            stage: 0,
            reference: vec![],
            dispatch_time_s: 0.0,
            migrations: vec![],
            fresh_migrations: vec![],
            hypervolume_history: vec![],
            quarantined: vec![],
            shrinks: vec![],
            verification: vec![],
            verification_evaluations: 0,
            restarts: 0,
            resumed_from: 0,
            warnings: vec![],
            ck_count: 0,
            ck_bytes: 0,
            ck_max_bytes: 0,
            ck_time_s: 0.0,
            ck_skipped: 0,
            ck_deferred: 0,
            ck_interval: std::time::Duration::ZERO,
            ck_last: None,
            ck_task: None,
            refine_progress: None,
            refinement: None,
        }
    }

    fn poison() -> EvalOutcome {
        EvalOutcome::Quarantined {
            attempts: 3,
            reason: "worker crashed on this chunk".into(),
        }
    }

    /// on_poison = "worst": the quarantined vector gets the failed-evaluation penalty and is
    /// recorded with its island, generation, decision vector, attempts and reason (issue 7,
    /// Faults 3); ordinary outcomes pass through.
    #[test]
    fn quarantined_vector_gets_worst_fitness_and_is_recorded() {
        let mut lp = test_loop("worst");
        let x = vec![0.25; 30];
        let (raw, feasible) = lp.outcome_raw(poison(), 1, 7, &x).ok().expect("worst");
        assert_eq!(raw, vec![FAILED_RAW_VALUE; lp.valid.info.raw_names.len()]);
        assert!(!feasible);
        assert_eq!(
            lp.quarantined,
            vec![pb::QuarantinedVector {
                island: 1,
                generation: 7,
                x: x.clone(),
                attempts: 3,
                reason: "worker crashed on this chunk".into(),
            }]
        );
        assert_eq!(lp.failed_evaluations, 1);
        let ok = EvalOutcome::Ok {
            raw: vec![0.5, 1.5],
            feasible: true,
        };
        assert_eq!(
            lp.outcome_raw(ok, 0, 7, &x).ok(),
            Some((vec![0.5, 1.5], true))
        );
        assert_eq!(lp.quarantined.len(), 1);
        let r = lp.result(&[], pb::JobState::Succeeded, String::new());
        assert_eq!(r.quarantined, lp.quarantined);
    }

    /// on_poison = "fail": the job stops with a message naming the vector, island, generation
    /// and reason.
    #[test]
    fn quarantined_vector_fails_the_job_when_asked() {
        let mut lp = test_loop("fail");
        let x = vec![0.5; 30];
        match lp.outcome_raw(poison(), 2, 4, &x) {
            Err(Stop::Failed(m)) => {
                assert!(m.contains("island 2"), "{m}");
                assert!(m.contains("generation 4"), "{m}");
                assert!(m.contains("x = [0.5, 0.5"), "{m}");
                assert!(m.contains("worker crashed on this chunk"), "{m}");
                assert!(m.contains("3 attempts"), "{m}");
            }
            _ => panic!("expected a failure"),
        }
        assert_eq!(lp.quarantined.len(), 1);
    }
}
