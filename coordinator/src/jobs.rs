//! The job manager: several concurrent jobs, each a deterministic loop
//! `ask → dispatch → reassemble by index → compose stage objectives → tell`, with progress
//! events (kept for late watchers and written to the run directory), cancellation and results.
//! The coordinator never evaluates a decision vector itself: with no worker it waits.

use crate::algo::{self, Algorithm, Individual};
use crate::archipelago::{self as arch, IslandRun, MigrationRecord, Migrator};
use crate::dispatch::{DispatchError, DispatchOptions, EvalOutcome, WorkerPool};
use crate::error::Error;
use crate::rundir::RunDir;
use crate::spec::{JobSpec, ValidJob};
use ascent_proto::pb;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use tokio::sync::{broadcast, watch};

/// Raw value given to every entry of a vector whose evaluation failed (finite, so that the
/// algorithms can rank it last).
pub const FAILED_RAW_VALUE: f64 = 1.0e20;

/// Everything known about a job; shared by the loop and the RPC handlers.
pub struct Job {
    pub id: String,
    pub spec: JobSpec,
    state: Mutex<JobShared>,
    events: broadcast::Sender<pb::ProgressEvent>,
    cancel: watch::Sender<bool>,
}

struct JobShared {
    state: pb::JobState,
    history: Vec<pb::ProgressEvent>,
    result: Option<pb::JobResult>,
}

impl Job {
    fn lock(&self) -> std::sync::MutexGuard<'_, JobShared> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn state(&self) -> pb::JobState {
        self.lock().state
    }

    pub fn last_event(&self) -> Option<pb::ProgressEvent> {
        self.lock().history.last().cloned()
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
            message: last.map(|e| e.message.clone()).unwrap_or_default(),
        }
    }

    /// Past events and a receiver of the live ones, taken atomically (no event lost or doubled).
    pub fn subscribe(
        &self,
    ) -> (
        Vec<pb::ProgressEvent>,
        Option<broadcast::Receiver<pb::ProgressEvent>>,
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

    fn publish(&self, ev: pb::ProgressEvent, rundir: &RunDir) {
        rundir.append_event(&ev);
        let mut s = self.lock();
        s.state = pb::JobState::try_from(ev.state).unwrap_or(pb::JobState::Unspecified);
        s.history.push(ev.clone());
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
        let valid = spec
            .validate_with(&self.opts.limits)
            .map_err(Error::InvalidSpec)?;
        let id = self.new_id();
        let rundir = RunDir::create(&self.opts.run_dir, &id, &spec)?;
        let (events, _) = broadcast::channel(1024);
        let (cancel, cancel_rx) = watch::channel(false);
        let job = Arc::new(Job {
            id: id.clone(),
            spec,
            state: Mutex::new(JobShared {
                state: pb::JobState::Queued,
                history: vec![],
                result: None,
            }),
            events,
            cancel,
        });
        self.jobs().insert(id.clone(), job.clone());
        tracing::info!(job = %id, name = %job.spec.name, dir = %rundir.path().display(), "job submitted");
        let pool = self.pool.clone();
        let dopts = self.opts.dispatch.clone();
        tokio::spawn(async move {
            run_job(job, valid, pool, dopts, rundir, cancel_rx).await;
        });
        Ok(id)
    }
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

/// The result front of a set of islands: the non-dominated members of the union of the
/// islands' fronts (population ∪ archive), in island order.
pub fn union_front(algos: &[&dyn Algorithm]) -> Vec<(usize, Individual)> {
    let mut all: Vec<(usize, Individual)> = Vec::new();
    for (i, a) in algos.iter().enumerate() {
        for ind in a.front() {
            all.push((i, ind));
        }
    }
    let inds: Vec<Individual> = all.iter().map(|(_, x)| x.clone()).collect();
    let nd = algo::pareto::non_dominated(&inds);
    // Map back to islands, in order (first occurrence wins).
    let mut out = Vec::with_capacity(nd.len());
    let mut used = vec![false; all.len()];
    for ind in nd {
        if let Some(p) = (0..all.len()).find(|&k| !used[k] && all[k].1 == ind) {
            used[p] = true;
            out.push((all[p].0, ind));
        }
    }
    out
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
        let front: Vec<Vec<f64>> = isl.algo.front().into_iter().map(|i| i.f).collect();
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
            diversity: isl.diversity(),
        });
    }
    let algos: Vec<&dyn Algorithm> = islands.iter().map(|i| i.algo.as_ref()).collect();
    let front: Vec<Vec<f64>> = union_front(&algos).into_iter().map(|(_, i)| i.f).collect();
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
    migrator: Migrator,
    /// Every migration so far.
    migrations: Vec<MigrationRecord>,
    /// Migrations of the last barrier, for the next event.
    fresh_migrations: Vec<MigrationRecord>,
    hypervolume_history: Vec<pb::HypervolumeSample>,
}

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
        };
        self.job.publish(ev, &self.rundir);
    }

    fn reference_for_stage(&self, islands: &[IslandRun]) -> Vec<f64> {
        let last = self.valid.stages.len() - 1;
        if self.stage == last && !self.valid.spec.reference_point.is_empty() {
            return self.valid.spec.reference_point.clone();
        }
        let algos: Vec<&dyn Algorithm> = islands.iter().map(|i| i.algo.as_ref()).collect();
        let front: Vec<Vec<f64>> = union_front(&algos).into_iter().map(|(_, i)| i.f).collect();
        automatic_reference(&front, self.valid.stages[self.stage].exprs.len())
    }

    /// Evaluates one round of asks (every island that has not completed `target` generations).
    async fn round(&mut self, islands: &mut [IslandRun], target: Option<u64>) -> Result<(), Stop> {
        let mut asked: Vec<(usize, Vec<Vec<f64>>)> = Vec::new();
        for (i, isl) in islands.iter_mut().enumerate() {
            let behind = match target {
                None => true,
                Some(t) => isl.algo.generation() < t,
            };
            if behind {
                asked.push((i, isl.algo.ask()));
            }
        }
        let all: Vec<Vec<f64>> = asked.iter().flat_map(|(_, b)| b.iter().cloned()).collect();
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
                &all,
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
        let n_raw = self.valid.info.raw_names.len();
        let exprs = &self.valid.stages[self.stage].exprs;
        let mut k = 0;
        for (i, batch) in asked {
            let isl = &mut islands[i];
            let mut out = Vec::with_capacity(batch.len());
            for _ in 0..batch.len() {
                let (raw, feasible) = match &outcomes[k] {
                    EvalOutcome::Ok { raw, feasible } => (raw.clone(), *feasible),
                    EvalOutcome::Err(e) | EvalOutcome::Quarantined { reason: e, .. } => {
                        self.failed_evaluations += 1;
                        if self.failed_evaluations <= 5 {
                            tracing::warn!(job = %self.job.id, error = %e, "evaluation failed; penalised");
                        }
                        (vec![FAILED_RAW_VALUE; n_raw], false)
                    }
                };
                k += 1;
                out.push((raw, feasible));
            }
            self.evaluations += out.len() as u64;
            arch::tell_raw(isl, batch, out, exprs)
                .map_err(|e| Stop::Failed(format!("island {i}: tell: {e}")))?;
        }
        Ok(())
    }

    /// Re-scores every island with the current stage's objectives (no re-evaluation).
    fn switch_stage(&mut self, islands: &mut [IslandRun]) -> Result<(), Stop> {
        arch::switch_stage(islands, &self.valid.stages[self.stage].exprs).map_err(Stop::Failed)
    }

    /// Raw vectors of dispatch outcomes; failures get the penalty vector.
    fn outcomes_to_raw(&mut self, outcomes: Vec<EvalOutcome>) -> Vec<(Vec<f64>, bool)> {
        let n_raw = self.valid.info.raw_names.len();
        outcomes
            .into_iter()
            .map(|o| match o {
                EvalOutcome::Ok { raw, feasible } => (raw, feasible),
                EvalOutcome::Err(e) | EvalOutcome::Quarantined { reason: e, .. } => {
                    self.failed_evaluations += 1;
                    if self.failed_evaluations <= 5 {
                        tracing::warn!(job = %self.job.id, error = %e, "evaluation failed; penalised");
                    }
                    (vec![FAILED_RAW_VALUE; n_raw], false)
                }
            })
            .collect()
    }

    /// Async mode (PaGMO's model): every island dispatches its next batch as soon as its last
    /// one returned; migration happens per island through the database of deposits
    /// ([`Migrator::migrate_one`]). One event per generation completed by every island. The
    /// result depends on timing: not reproducible. Single stage only (validated).
    async fn run_async(&mut self, islands: &mut [IslandRun]) -> Stop {
        let stop = self.valid.spec.stop.clone();
        let generations = u64::from(stop.generations);
        self.event(
            pb::JobState::Running,
            0,
            None,
            "started (async mode: not reproducible)".into(),
        );
        if let Err(s) = self.round(islands, None).await {
            return s;
        }
        self.reference = self.reference_for_stage(islands);
        let m = metrics(islands, &self.reference);
        self.hypervolume_history.push(pb::HypervolumeSample {
            generation: 0,
            stage: 0,
            union: m.hypervolume,
            islands: m.islands.iter().map(|i| i.hypervolume).collect(),
        });
        self.event(pb::JobState::Running, 0, Some(&m), String::new());
        let mut reported = 0u64;
        let mut raw_db = std::collections::HashMap::new();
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
            let out = self.outcomes_to_raw(outcomes);
            self.evaluations += out.len() as u64;
            let before = islands[i].algo.generation();
            if let Err(e) = arch::tell_raw(&mut islands[i], xs, out, &self.valid.stages[0].exprs) {
                ending = Some(Stop::Failed(format!("island {i}: tell: {e}")));
                tasks.abort_all();
                continue;
            }
            let g = islands[i].algo.generation();
            if g > before && self.migrator.due(g, generations) {
                match arch::migrate_island_async(&mut self.migrator, islands, &mut raw_db, i, g) {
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

    async fn run(&mut self, islands: &mut [IslandRun]) -> Stop {
        if self.valid.archipelago.asynchronous {
            return self.run_async(islands).await;
        }
        let stop = self.valid.spec.stop.clone();
        let generations = u64::from(stop.generations);
        self.event(pb::JobState::Running, 0, None, "started".into());
        // Initial populations.
        if let Err(s) = self.round(islands, None).await {
            return s;
        }
        self.reference = self.reference_for_stage(islands);
        let mut completed = 0u64;
        loop {
            let m = metrics(islands, &self.reference);
            self.hypervolume_history.push(pb::HypervolumeSample {
                generation: completed as u32,
                stage: self.stage as u32,
                union: m.hypervolume,
                islands: m.islands.iter().map(|i| i.hypervolume).collect(),
            });
            self.event(pb::JobState::Running, completed, Some(&m), String::new());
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
            let target = completed + 1;
            while islands.iter().any(|i| i.algo.generation() < target) {
                if let Err(s) = self.round(islands, Some(target)).await {
                    return s;
                }
            }
            completed = target;
            let st = self.valid.stage_at(completed);
            if st != self.stage {
                self.stage = st;
                if let Err(s) = self.switch_stage(islands) {
                    return s;
                }
                if let Some(m) = &self.valid.stages[st].migration {
                    self.migrator.set_policy(m.clone());
                }
                self.reference = self.reference_for_stage(islands);
                let msg = format!(
                    "stage {st}: objectives {:?} from generation {completed}",
                    self.valid.stages[st].names
                );
                tracing::info!(job = %self.job.id, "{msg}");
                self.event(pb::JobState::Running, completed, None, msg);
            }
            if self.migrator.due(completed, generations) {
                match arch::migrate_islands(&mut self.migrator, islands, completed) {
                    Ok(log) => {
                        self.migrations.extend_from_slice(&log);
                        self.fresh_migrations = log;
                    }
                    Err(e) => return Stop::Failed(e),
                }
            }
        }
    }

    fn result(&self, islands: &[IslandRun], state: pb::JobState, message: String) -> pb::JobResult {
        let algos: Vec<&dyn Algorithm> = islands.iter().map(|i| i.algo.as_ref()).collect();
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
        let front: Vec<pb::Individual> = union_front(&algos)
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
            quarantined: vec![],
            dispatch: Some(self.dopts.stats.to_pb()),
            restarts: 0,
            resumed_from_generation: 0,
        }
    }
}

async fn run_job(
    job: Arc<Job>,
    valid: ValidJob,
    pool: Arc<WorkerPool>,
    mut dopts: DispatchOptions,
    rundir: RunDir,
    cancel: watch::Receiver<bool>,
) {
    dopts.n_raw = valid.info.raw_names.len();
    dopts.stats = Arc::new(crate::dispatch::DispatchStats::default());
    let mut islands = match arch::build_islands(&valid) {
        Ok(i) => i,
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
    let migrator = Migrator::new(valid.archipelago.clone(), valid.spec.seed);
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
        migrator,
        migrations: Vec::new(),
        fresh_migrations: Vec::new(),
        hypervolume_history: Vec::new(),
    };
    let stop = lp.run(&mut islands).await;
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
    let result = lp.result(&islands, state, message.clone());
    rundir.write_result(&result);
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
