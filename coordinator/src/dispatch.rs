//! The worker pool and the dispatcher. The pool holds the static workers (`--worker URL`) and
//! the registered ones (with leases); a prober re-admits workers that failed once they answer
//! again. [`WorkerPool::evaluate`] splits a batch into chunks, hands them to idle workers
//! (one chunk in flight per worker: the fastest workers pull the most chunks), sets a deadline
//! on every chunk, and retries a failed or timed-out chunk on another worker. Results are
//! reassembled by index, never by completion order. With no worker reachable it waits (and
//! says so through a callback); it never evaluates anything itself.

use ascent_proto::pb;
use ascent_proto::pb::evaluator_client::EvaluatorClient;
use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{watch, Notify};
use tokio::task::JoinSet;
use tonic::transport::{Channel, Endpoint};

/// Lease granted to registering workers.
pub const LEASE: Duration = Duration::from_secs(10);

/// How one decision vector fared.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalOutcome {
    Ok {
        raw: Vec<f64>,
        feasible: bool,
    },
    /// The worker evaluated the vector and reported why it has no objectives.
    Err(String),
    /// The vector failed on its own `attempts` times (its chunk crashed or hung the worker
    /// every time) and is not sent again.
    Quarantined {
        attempts: u32,
        reason: String,
    },
}

/// Counters of what the dispatcher did for one job (shared by every dispatch of the job).
#[derive(Debug, Default)]
pub struct DispatchStats {
    pub chunks: std::sync::atomic::AtomicU64,
    pub retries: std::sync::atomic::AtomicU64,
    pub timeouts: std::sync::atomic::AtomicU64,
    pub late_results_discarded: std::sync::atomic::AtomicU64,
    pub bad_answers: std::sync::atomic::AtomicU64,
    pub quarantined: std::sync::atomic::AtomicU64,
}

impl DispatchStats {
    pub fn to_pb(&self) -> pb::DispatchStats {
        use std::sync::atomic::Ordering::Relaxed;
        pb::DispatchStats {
            chunks: self.chunks.load(Relaxed),
            retries: self.retries.load(Relaxed),
            timeouts: self.timeouts.load(Relaxed),
            late_results_discarded: self.late_results_discarded.load(Relaxed),
            bad_answers: self.bad_answers.load(Relaxed),
            quarantined: self.quarantined.load(Relaxed),
        }
    }
}

/// Why a dispatch did not complete.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DispatchError {
    #[error("cancelled")]
    Cancelled,
    #[error("chunk of vectors {start}..{end} failed {attempts} times; last error: {last}")]
    ChunkFailed {
        start: usize,
        end: usize,
        attempts: u32,
        last: String,
    },
    #[error("invalid worker address `{address}`: {message}")]
    BadAddress { address: String, message: String },
}

/// Tuning of [`WorkerPool::evaluate`].
#[derive(Debug, Clone)]
pub struct DispatchOptions {
    /// Vectors per chunk; `None` = ceil(batch / (4 × workers)), about four chunks per worker so
    /// that faster workers can take more.
    pub chunk_size: Option<usize>,
    /// Deadline of one chunk.
    pub chunk_timeout: Duration,
    /// Attempts of one chunk that count (timeouts, bad answers) before the dispatch fails.
    /// Unreachable workers do not count: the chunk goes to another worker, or waits.
    pub max_attempts: u32,
    /// Expected raw vector length (answers of another length are bad answers).
    pub n_raw: usize,
    /// Counters of the job this dispatch belongs to (give each job a fresh one).
    pub stats: Arc<DispatchStats>,
}

impl Default for DispatchOptions {
    fn default() -> Self {
        Self {
            chunk_size: None,
            chunk_timeout: Duration::from_secs(120),
            max_attempts: 3,
            n_raw: 0,
            stats: Arc::new(DispatchStats::default()),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    Static,
    Registered,
}

struct WorkerEntry {
    client: EvaluatorClient<Channel>,
    origin: Origin,
    threads: u32,
    lease_until: Option<Instant>,
    healthy: bool,
    busy: bool,
    evaluations: u64,
    failures: u64,
}

/// A snapshot of one worker for `ListWorkers`.
#[derive(Debug, Clone)]
pub struct WorkerStatus {
    pub address: String,
    pub origin: Origin,
    pub threads: u32,
    pub healthy: bool,
    pub evaluations: u64,
    pub failures: u64,
    /// Answers rejected (wrong length, NaN, late).
    pub rejected: u64,
    /// Chunks in flight on this worker now.
    pub in_flight: u32,
}

/// The coordinator's workers. Cheap to share (`Arc`).
pub struct WorkerPool {
    workers: Mutex<BTreeMap<String, WorkerEntry>>,
    changed: Notify,
}

fn make_client(address: &str) -> Result<EvaluatorClient<Channel>, DispatchError> {
    let ep = Endpoint::from_shared(address.to_string()).map_err(|e| DispatchError::BadAddress {
        address: address.into(),
        message: e.to_string(),
    })?;
    let ch = ep
        .connect_timeout(Duration::from_secs(2))
        .tcp_nodelay(true)
        .http2_keep_alive_interval(Duration::from_secs(5))
        .keep_alive_timeout(Duration::from_secs(5))
        .connect_lazy();
    Ok(EvaluatorClient::new(ch)
        .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
        .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES))
}

/// Normalises `host:port` to `http://host:port`.
pub fn normalise_address(address: &str) -> String {
    if address.contains("://") {
        address.to_string()
    } else {
        format!("http://{address}")
    }
}

struct Chunk {
    start: usize,
    end: usize,
    attempts: u32,
    tried: Vec<String>,
    last_error: String,
}

type ChunkAnswer = (
    String,
    Chunk,
    Result<pb::EvaluateBatchResponse, tonic::Status>,
);

impl WorkerPool {
    pub fn new() -> Arc<Self> {
        Arc::new(Self {
            workers: Mutex::new(BTreeMap::new()),
            changed: Notify::new(),
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, WorkerEntry>> {
        // A poisoned lock only means a panic elsewhere; the map itself stays consistent.
        self.workers.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Adds a static worker (never expires; re-admitted by the prober after failures).
    pub fn add_static(&self, address: &str) -> Result<(), DispatchError> {
        let address = normalise_address(address);
        let client = make_client(&address)?;
        self.lock().insert(
            address,
            WorkerEntry {
                client,
                origin: Origin::Static,
                threads: 0,
                lease_until: None,
                healthy: false,
                busy: false,
                evaluations: 0,
                failures: 0,
            },
        );
        self.changed.notify_waiters();
        Ok(())
    }

    /// Registers (or re-registers) a worker; returns its lease.
    pub fn register(&self, address: &str, threads: u32) -> Result<Duration, DispatchError> {
        let address = normalise_address(address);
        let mut w = self.lock();
        if let Some(e) = w.get_mut(&address) {
            e.lease_until = Some(Instant::now() + LEASE);
            e.threads = threads;
            e.healthy = true;
        } else {
            let client = make_client(&address)?;
            w.insert(
                address.clone(),
                WorkerEntry {
                    client,
                    origin: Origin::Registered,
                    threads,
                    lease_until: Some(Instant::now() + LEASE),
                    healthy: true,
                    busy: false,
                    evaluations: 0,
                    failures: 0,
                },
            );
        }
        drop(w);
        tracing::info!(%address, threads, "worker registered");
        self.changed.notify_waiters();
        Ok(LEASE)
    }

    /// Renews a lease; false when the worker is unknown (it must register again).
    pub fn renew(&self, address: &str) -> bool {
        let address = normalise_address(address);
        let mut w = self.lock();
        match w.get_mut(&address) {
            Some(e) => {
                if e.origin == Origin::Registered {
                    e.lease_until = Some(Instant::now() + LEASE);
                }
                true
            }
            None => false,
        }
    }

    pub fn deregister(&self, address: &str) {
        let address = normalise_address(address);
        let mut w = self.lock();
        if matches!(w.get(&address), Some(e) if e.origin == Origin::Registered) {
            w.remove(&address);
            tracing::info!(%address, "worker deregistered");
        } else if let Some(e) = w.get_mut(&address) {
            e.healthy = false;
        }
    }

    pub fn status(&self) -> Vec<WorkerStatus> {
        self.lock()
            .iter()
            .map(|(a, e)| WorkerStatus {
                address: a.clone(),
                origin: e.origin,
                threads: e.threads,
                healthy: e.healthy,
                evaluations: e.evaluations,
                failures: e.failures,
                rejected: 0,
                in_flight: 0,
            })
            .collect()
    }

    /// Healthy workers (addresses).
    pub fn healthy(&self) -> Vec<String> {
        self.lock()
            .iter()
            .filter(|(_, e)| e.healthy)
            .map(|(a, _)| a.clone())
            .collect()
    }

    fn mark_down(&self, address: &str) {
        if let Some(e) = self.lock().get_mut(address) {
            if e.healthy {
                tracing::warn!(%address, "worker unreachable; taken out of the pool until it answers");
            }
            e.healthy = false;
            e.failures += 1;
        }
    }

    /// Probes unhealthy workers (an empty `EvaluateBatch`) and expires leases, every `period`.
    /// Runs until the process ends.
    pub async fn run_prober(self: Arc<Self>, period: Duration) {
        loop {
            let now = Instant::now();
            let mut probes = Vec::new();
            {
                let mut w = self.lock();
                w.retain(|a, e| {
                    let keep = e.lease_until.is_none_or(|t| t > now);
                    if !keep {
                        tracing::warn!(address = %a, "worker lease expired");
                    }
                    keep
                });
                for (a, e) in w.iter() {
                    if !e.healthy {
                        probes.push((a.clone(), e.client.clone()));
                    }
                }
            }
            for (a, mut c) in probes {
                let mut req = tonic::Request::new(pb::EvaluateBatchRequest {
                    problem: None,
                    xs: vec![],
                    tag: "probe".into(),
                });
                req.set_timeout(Duration::from_secs(2));
                if c.evaluate_batch(req).await.is_ok() {
                    if let Some(e) = self.lock().get_mut(&a) {
                        e.healthy = true;
                        tracing::info!(address = %a, "worker reachable");
                    }
                    self.changed.notify_waiters();
                }
            }
            tokio::time::sleep(period).await;
        }
    }

    /// Takes an idle healthy worker, preferring one not in `avoid`.
    fn take_idle(&self, avoid: &[String]) -> Option<(String, EvaluatorClient<Channel>)> {
        let mut w = self.lock();
        let pick = w
            .iter()
            .filter(|(_, e)| e.healthy && !e.busy)
            .min_by_key(|(a, e)| (avoid.contains(a), e.evaluations))
            .map(|(a, _)| a.clone())?;
        let e = w.get_mut(&pick)?;
        e.busy = true;
        Some((pick, e.client.clone()))
    }

    fn release(&self, address: &str, evaluated: u64) {
        if let Some(e) = self.lock().get_mut(address) {
            e.busy = false;
            e.evaluations += evaluated;
        }
        self.changed.notify_waiters();
    }

    /// Evaluates `xs` on the workers. `waiting(true)` is called when no worker is reachable and
    /// the dispatch starts waiting, `waiting(false)` when it resumes.
    pub async fn evaluate(
        self: &Arc<Self>,
        problem: &pb::ProblemSpec,
        xs: &[Vec<f64>],
        opts: &DispatchOptions,
        cancel: &mut watch::Receiver<bool>,
        waiting: &mut (dyn FnMut(bool) + Send),
    ) -> Result<Vec<EvalOutcome>, DispatchError> {
        let n = xs.len();
        let mut out: Vec<Option<EvalOutcome>> = vec![None; n];
        if n == 0 {
            return Ok(vec![]);
        }
        let mut queue: VecDeque<Chunk> = VecDeque::new();
        let mut is_waiting = false;
        let mut in_flight: JoinSet<ChunkAnswer> = JoinSet::new();
        let mut done = 0usize;
        let mut planned = false;
        while done < n {
            if *cancel.borrow() {
                return Err(DispatchError::Cancelled);
            }
            if !planned {
                let workers = self.healthy().len();
                if workers == 0 {
                    if !is_waiting {
                        is_waiting = true;
                        waiting(true);
                    }
                    self.wait_for_change(cancel).await;
                    continue;
                }
                let size = opts
                    .chunk_size
                    .unwrap_or_else(|| n.div_ceil(4 * workers))
                    .max(1);
                let mut s = 0;
                while s < n {
                    let e = (s + size).min(n);
                    queue.push_back(Chunk {
                        start: s,
                        end: e,
                        attempts: 0,
                        tried: vec![],
                        last_error: String::new(),
                    });
                    s = e;
                }
                planned = true;
            }
            // Hand out chunks to idle workers.
            while let Some(chunk) = queue.front() {
                let Some((addr, mut client)) = self.take_idle(&chunk.tried) else {
                    break;
                };
                let Some(chunk) = queue.pop_front() else {
                    self.release(&addr, 0);
                    break;
                };
                let mut req = tonic::Request::new(pb::EvaluateBatchRequest {
                    problem: Some(problem.clone()),
                    xs: xs[chunk.start..chunk.end]
                        .iter()
                        .map(|x| pb::Vector { values: x.clone() })
                        .collect(),
                    tag: format!("{}..{}", chunk.start, chunk.end),
                });
                req.set_timeout(opts.chunk_timeout);
                in_flight.spawn(async move {
                    let r = client.evaluate_batch(req).await.map(|r| r.into_inner());
                    (addr, chunk, r)
                });
            }
            if in_flight.is_empty() {
                // Work remains but no worker is idle and healthy.
                if self.healthy().is_empty() && !is_waiting {
                    is_waiting = true;
                    waiting(true);
                }
                self.wait_for_change(cancel).await;
                continue;
            }
            if is_waiting {
                is_waiting = false;
                waiting(false);
            }
            let joined = tokio::select! {
                j = in_flight.join_next() => j,
                _ = cancel.changed() => {
                    in_flight.abort_all();
                    return Err(DispatchError::Cancelled);
                }
            };
            let Some(joined) = joined else { continue };
            let (addr, mut chunk, result) = match joined {
                Ok(v) => v,
                Err(e) => {
                    // A dispatch task panicked or was aborted: nothing to reassemble.
                    return Err(DispatchError::ChunkFailed {
                        start: 0,
                        end: n,
                        attempts: 1,
                        last: format!("dispatch task failed: {e}"),
                    });
                }
            };
            let len = chunk.end - chunk.start;
            match result {
                Ok(resp) if resp.results.len() == len => {
                    self.release(&addr, len as u64);
                    for (k, ev) in resp.results.into_iter().enumerate() {
                        out[chunk.start + k] = Some(to_outcome(ev, opts.n_raw));
                    }
                    done += len;
                }
                Ok(resp) => {
                    self.release(&addr, 0);
                    chunk.attempts += 1;
                    chunk.last_error = format!(
                        "worker {addr} answered {} results for {len} vectors",
                        resp.results.len()
                    );
                    self.requeue(&mut queue, chunk, addr, opts)?;
                }
                Err(status) => {
                    self.release(&addr, 0);
                    let unreachable = matches!(
                        status.code(),
                        tonic::Code::Unavailable | tonic::Code::Unknown | tonic::Code::Cancelled
                    );
                    tracing::warn!(worker = %addr, code = ?status.code(), message = status.message(),
                        start = chunk.start, end = chunk.end, "chunk failed; retrying on another worker");
                    chunk.last_error = format!("worker {addr}: {}", status.message());
                    if unreachable {
                        self.mark_down(&addr);
                    } else {
                        chunk.attempts += 1;
                        if status.code() == tonic::Code::DeadlineExceeded {
                            self.mark_down(&addr);
                        }
                    }
                    self.requeue(&mut queue, chunk, addr, opts)?;
                }
            }
        }
        Ok(out
            .into_iter()
            .map(|o| o.unwrap_or_else(|| EvalOutcome::Err("not evaluated".into())))
            .collect())
    }

    fn requeue(
        &self,
        queue: &mut VecDeque<Chunk>,
        mut chunk: Chunk,
        addr: String,
        opts: &DispatchOptions,
    ) -> Result<(), DispatchError> {
        if chunk.attempts >= opts.max_attempts {
            return Err(DispatchError::ChunkFailed {
                start: chunk.start,
                end: chunk.end,
                attempts: chunk.attempts,
                last: chunk.last_error,
            });
        }
        chunk.tried.push(addr);
        queue.push_front(chunk);
        Ok(())
    }

    async fn wait_for_change(&self, cancel: &mut watch::Receiver<bool>) {
        tokio::select! {
            _ = self.changed.notified() => {}
            _ = tokio::time::sleep(Duration::from_millis(250)) => {}
            _ = cancel.changed() => {}
        }
    }
}

fn to_outcome(ev: pb::Evaluation, n_raw: usize) -> EvalOutcome {
    let pb::Evaluation { outcome, feasible } = ev;
    match outcome {
        Some(pb::evaluation::Outcome::Raw(v)) => {
            if n_raw > 0 && v.values.len() != n_raw {
                EvalOutcome::Err(format!(
                    "raw vector has {} entries, expected {n_raw}",
                    v.values.len()
                ))
            } else if let Some(i) = v.values.iter().position(|f| !f.is_finite()) {
                EvalOutcome::Err(format!("raw[{i}] is not finite"))
            } else {
                EvalOutcome::Ok {
                    raw: v.values,
                    feasible,
                }
            }
        }
        Some(pb::evaluation::Outcome::Error(e)) => EvalOutcome::Err(e),
        None => EvalOutcome::Err("empty evaluation".into()),
    }
}
