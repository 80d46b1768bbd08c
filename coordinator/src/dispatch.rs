//! The worker pool and the dispatcher. The pool holds the static workers (`--worker URL`) and
//! the registered ones (with leases); a prober re-admits workers that failed once they answer
//! again, and expires the leases of registered workers that stopped renewing (a dead worker).
//! [`WorkerPool::evaluate`] splits a batch into chunks, hands them to idle workers (one chunk
//! in flight per worker: the fastest workers pull the most chunks), sets a deadline on every
//! chunk, and retries a failed or timed-out chunk on another worker. Results are reassembled by
//! index, never by completion order. With no worker reachable it waits (and says so through a
//! callback); it never evaluates anything itself.
//!
//! # Attempts, leases and late answers
//! Every send of a chunk is an *attempt* with its own id. Only the answer of the chunk's current
//! attempt is used. When the deadline (`chunk_timeout`) passes, the attempt is superseded: the
//! chunk is retried elsewhere, the worker is marked unhealthy until the prober sees it answer,
//! but the RPC is kept open up to [`LATE_FACTOR`] × `chunk_timeout` so that a late answer is
//! recognised: it is discarded and counted (`late_results_discarded`, the worker's `rejected`).
//! [`WorkerStatus::in_flight`] counts the open RPCs of a worker (current and superseded); it
//! returns to 0 when they end (answer, error, or the [`LATE_FACTOR`] limit).
//!
//! # Bad answers
//! An answer with the wrong number of results, a result without an outcome, a raw vector of the
//! wrong length or a NaN/infinite raw value is rejected as a whole: the chunk is retried on
//! another worker, `bad_answers` counts it and the worker's `rejected` count rises. A worker
//! whose answers are rejected [`BAD_ANSWER_STREAK`] times in a row (no accepted answer between)
//! is taken out of rotation for [`BENCH`], doubling each time up to [`MAX_BENCH`]; then the
//! prober may re-admit it. (A per-vector error reported by the worker, `Evaluation.error`, is an
//! answer, not a bad answer: the vector is penalised.)
//!
//! # Poison vectors (bisection and quarantine)
//! A failure of an attempt is *blamed on its vectors* when the request reached the worker and
//! the worker did not answer it properly: the connection was lost mid-call (the worker
//! crashed), an error status other than the request-level ones, the deadline, or a bad answer.
//! Not blamed on anybody: a refused connection (the worker was already down; the chunk waits
//! for or moves to another worker) and late answers. Request-level refusals
//! (`INVALID_ARGUMENT`, `UNAUTHENTICATED`, `PERMISSION_DENIED`, `UNIMPLEMENTED`,
//! `FAILED_PRECONDITION`: the worker rejects the request as a whole, e.g. a problem it does not
//! know) fail the dispatch after `max_attempts`, with the worker's message.
//!
//! The attempt-accounting rule:
//! 1. A blamed failure of a chunk of several vectors splits it in two halves (bisection),
//!    retried first on other workers; no vector is counted against.
//! 2. A blamed failure of a chunk of one vector counts one attempt against that vector only if
//!    the workers are otherwise answering: another chunk of the same dispatch has been
//!    answered correctly before (when every call of a batch fails, the workers may be broken
//!    for every input, so nobody is blamed).
//! 3. A vector with `max_attempts` counted attempts becomes [`EvalOutcome::Quarantined`] and
//!    is not sent again (also in later dispatches of the same job, through [`DispatchStats`]).
//! 4. A vector that failed `UNBLAMED_LIMIT × max_attempts` times without being counted fails
//!    the dispatch (the workers answer nothing of this batch: not a poison vector).
//!
//! So a worker killed at a random moment blames a healthy vector only when the kill lands
//! while that vector is alone in flight (after an earlier failure split its chunk), and it
//! takes `max_attempts` such coincidences to quarantine it; a poison vector that kills or hangs
//! every worker it reaches is isolated in log2(chunk) + `max_attempts` failures.

use ascent_net::{AuthChannel, Outbound};
use ascent_proto::pb;
use ascent_proto::pb::evaluator_client::EvaluatorClient;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, watch, Notify};
use tonic::transport::Endpoint;

/// Lease granted to registering workers.
pub const LEASE: Duration = Duration::from_secs(10);

/// An attempt's RPC stays open this many chunk deadlines, so that a late answer is recognised
/// and counted; then it is abandoned and the worker's in-flight slot freed.
pub const LATE_FACTOR: u32 = 4;

/// Rejected (malformed) answers in a row after which a worker is taken out of rotation.
pub const BAD_ANSWER_STREAK: u32 = 3;

/// First time out of rotation of a worker with [`BAD_ANSWER_STREAK`] bad answers in a row;
/// doubles each time it happens again, up to [`MAX_BENCH`].
pub const BENCH: Duration = Duration::from_secs(60);

/// Longest time out of rotation.
pub const MAX_BENCH: Duration = Duration::from_secs(15 * 60);

/// A vector that failed `UNBLAMED_LIMIT × max_attempts` times while no other chunk of its batch
/// had been answered fails the dispatch.
pub const UNBLAMED_LIMIT: u32 = 3;

/// Quarantined vectors remembered per job (beyond this, a quarantined vector may be tried again).
const REMEMBERED_QUARANTINES: usize = 100_000;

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

/// Counters of what the dispatcher did for one job (shared by every dispatch of the job), and
/// the job's quarantined vectors (so that they are not sent again).
#[derive(Debug, Default)]
pub struct DispatchStats {
    pub chunks: AtomicU64,
    pub retries: AtomicU64,
    pub timeouts: AtomicU64,
    pub late_results_discarded: AtomicU64,
    pub bad_answers: AtomicU64,
    pub quarantined: AtomicU64,
    /// Quarantined vectors (bit patterns) with their attempts and reason.
    remembered: Mutex<HashMap<Vec<u64>, (u32, String)>>,
    /// Evaluation time the workers reported for accepted chunks (ns) and the vectors in them:
    /// the job's mean cost of one evaluation, which sets the smallest chunk.
    eval_ns: AtomicU64,
    eval_vectors: AtomicU64,
}

/// A chunk holds at least this much estimated evaluation time (s) when the batch allows it
/// ([`chunk_size`]): a chunk costs the coordinator and the network about as much as a few tens
/// of microseconds of evaluation, so one-vector chunks of nearly free evaluations left workers
/// waiting on the coordinator (docs/scale-out.md, the dispatch ceiling).
pub const MIN_CHUNK_EVAL_S: f64 = 1e-3;

/// Vectors per chunk for a batch of `n` over `workers` healthy workers: `fixed` if set (the
/// coordinator's `--chunk-size`), otherwise about four chunks per worker (faster workers take
/// more), but no chunk smaller than [`MIN_CHUNK_EVAL_S`] of evaluations at `eval_s` per vector
/// (when known), even if that leaves some workers without a chunk: a batch with less work
/// than that per worker is evaluated faster by fewer workers than by all of them.
pub fn chunk_size(n: usize, workers: usize, fixed: Option<usize>, eval_s: Option<f64>) -> usize {
    if let Some(c) = fixed {
        return c.max(1);
    }
    let workers = workers.max(1);
    let even = n.div_ceil(4 * workers);
    let floor = match eval_s {
        Some(t) if t > 0.0 => (MIN_CHUNK_EVAL_S / t).ceil().min(n as f64) as usize,
        _ => 1,
    };
    even.max(floor).max(1)
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl DispatchStats {
    /// Mean evaluation time per vector that the workers reported so far (s), if any.
    pub fn mean_eval_s(&self) -> Option<f64> {
        let n = self.eval_vectors.load(Relaxed);
        (n > 0).then(|| self.eval_ns.load(Relaxed) as f64 * 1e-9 / n as f64)
    }

    /// Counts an accepted chunk of `n` vectors that took the worker `eval_time_s`.
    fn add_eval_time(&self, n: usize, eval_time_s: f64) {
        if eval_time_s.is_finite() && eval_time_s >= 0.0 && n > 0 {
            self.eval_ns.fetch_add(
                (eval_time_s * 1e9).min(u64::MAX as f64 / 4.0) as u64,
                Relaxed,
            );
            self.eval_vectors.fetch_add(n as u64, Relaxed);
        }
    }

    pub fn to_pb(&self) -> pb::DispatchStats {
        pb::DispatchStats {
            chunks: self.chunks.load(Relaxed),
            retries: self.retries.load(Relaxed),
            timeouts: self.timeouts.load(Relaxed),
            late_results_discarded: self.late_results_discarded.load(Relaxed),
            bad_answers: self.bad_answers.load(Relaxed),
            quarantined: self.quarantined.load(Relaxed),
        }
    }

    fn remembered(&self) -> std::sync::MutexGuard<'_, HashMap<Vec<u64>, (u32, String)>> {
        self.remembered.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The quarantine of `x` in an earlier dispatch of this job, if any.
    pub fn quarantine_of(&self, x: &[f64]) -> Option<(u32, String)> {
        self.remembered().get(&bits(x)).cloned()
    }

    fn remember(&self, x: &[f64], attempts: u32, reason: &str) {
        let mut m = self.remembered();
        if m.len() < REMEMBERED_QUARANTINES {
            m.insert(bits(x), (attempts, reason.to_string()));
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
    /// Counted attempts after which a vector is quarantined (see the module documentation);
    /// also the request-level refusals of one chunk after which the dispatch fails.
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
    client: EvaluatorClient<AuthChannel>,
    origin: Origin,
    threads: u32,
    lease_until: Option<Instant>,
    healthy: bool,
    /// A current attempt is on this worker (one at a time).
    assigned: bool,
    /// Open RPCs (the current attempt and superseded ones awaiting a late answer).
    in_flight: u32,
    evaluations: u64,
    failures: u64,
    rejected: u64,
    /// Bad answers since the last accepted one.
    bad_streak: u32,
    /// Times taken out of rotation for bad answers.
    strikes: u32,
    benched_until: Option<Instant>,
}

impl WorkerEntry {
    fn new(client: EvaluatorClient<AuthChannel>, origin: Origin, threads: u32) -> Self {
        Self {
            client,
            origin,
            threads,
            lease_until: match origin {
                Origin::Static => None,
                Origin::Registered => Some(Instant::now() + LEASE),
            },
            healthy: origin == Origin::Registered,
            assigned: false,
            in_flight: 0,
            evaluations: 0,
            failures: 0,
            rejected: 0,
            bad_streak: 0,
            strikes: 0,
            benched_until: None,
        }
    }

    fn benched(&self, now: Instant) -> bool {
        self.benched_until.is_some_and(|t| t > now)
    }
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
    next_attempt: AtomicU64,
    /// How workers are called: the worker token and the TLS settings for https:// URLs.
    outbound: Outbound,
}

fn make_client(
    address: &str,
    outbound: &Outbound,
) -> Result<EvaluatorClient<AuthChannel>, DispatchError> {
    let ep = Endpoint::from_shared(address.to_string()).map_err(|e| DispatchError::BadAddress {
        address: address.into(),
        message: e.to_string(),
    })?;
    // TLS to the worker when the coordinator was given --worker-tls-ca and the URL is https.
    let ep = outbound
        .endpoint(ep)
        .map_err(|e| DispatchError::BadAddress {
            address: address.into(),
            message: e.to_string(),
        })?;
    let ch = ep
        .connect_timeout(Duration::from_secs(2))
        .tcp_nodelay(true)
        .http2_keep_alive_interval(Duration::from_secs(5))
        .keep_alive_timeout(Duration::from_secs(5))
        .connect_lazy();
    // Every EvaluateBatch call carries the worker token (a no-op wrapper without one).
    Ok(EvaluatorClient::new(outbound.channel(ch))
        .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
        .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES))
}

pub use ascent_net::normalise_address;

/// A part of a batch (indices into it), with its failure history.
#[derive(Debug, Clone, PartialEq)]
struct Chunk {
    idx: Vec<usize>,
    /// Attempts counted against the vector (single-vector chunks only, rule 2).
    attempts: u32,
    /// Blamed failures not counted (no other chunk of the batch had been answered yet).
    unblamed: u32,
    /// Request-level refusals.
    refusals: u32,
    /// Workers that failed this chunk (or its parent), tried last.
    tried: Vec<String>,
    last_error: String,
    /// Sent before (the next send is a retry).
    resend: bool,
}

impl Chunk {
    fn new(idx: Vec<usize>) -> Self {
        Self {
            idx,
            attempts: 0,
            unblamed: 0,
            refusals: 0,
            tried: vec![],
            last_error: String::new(),
            resend: false,
        }
    }

    fn range(&self) -> (usize, usize) {
        let start = self.idx.first().copied().unwrap_or(0);
        let end = self.idx.last().map_or(0, |i| i + 1);
        (start, end)
    }
}

/// What went wrong with one attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Failure {
    /// The request never reached the worker (connection refused): nobody is blamed.
    NotDelivered,
    /// The worker refused the request as a whole (e.g. INVALID_ARGUMENT for the problem).
    Refused,
    /// The connection was lost mid-call (the worker crashed or was killed).
    Crashed,
    /// The worker answered with an error status.
    ErrorStatus,
    /// The deadline passed without an answer.
    Timeout,
    /// The answer was malformed (see [`check_answer`]).
    BadAnswer,
}

/// True when a status says that the connection could not be made (the request was not sent).
fn not_delivered(status: &tonic::Status) -> bool {
    let mut texts = vec![status.message().to_string()];
    let mut src = std::error::Error::source(status);
    while let Some(e) = src {
        if let Some(io) = e.downcast_ref::<std::io::Error>() {
            if io.kind() == std::io::ErrorKind::ConnectionRefused {
                return true;
            }
        }
        texts.push(e.to_string());
        src = e.source();
    }
    texts.iter().any(|t| {
        let t = t.to_ascii_lowercase();
        t.contains("connection refused")
            || t.contains("tcp connect error")
            || t.contains("error trying to connect")
            || t.contains("client error (connect)")
    })
}

fn classify(status: &tonic::Status) -> Failure {
    use tonic::Code;
    match status.code() {
        Code::DeadlineExceeded => Failure::Timeout,
        Code::InvalidArgument
        | Code::Unauthenticated
        | Code::PermissionDenied
        | Code::Unimplemented
        | Code::FailedPrecondition => Failure::Refused,
        Code::Unavailable | Code::Unknown | Code::Cancelled if not_delivered(status) => {
            Failure::NotDelivered
        }
        Code::Unavailable | Code::Unknown | Code::Cancelled => Failure::Crashed,
        _ => Failure::ErrorStatus,
    }
}

/// What to do with a chunk after a failed attempt.
#[derive(Debug, PartialEq)]
enum Next {
    /// Send it again (preferring workers not in `tried`).
    Retry(Chunk),
    /// Send both halves.
    Split(Chunk, Chunk),
    /// Its single vector is quarantined.
    Quarantine {
        index: usize,
        attempts: u32,
        reason: String,
    },
    Fail(DispatchError),
}

/// The attempt-accounting rule (module documentation). `otherwise_answering`: another chunk of
/// the same batch has been answered correctly before.
fn after_failure(
    mut chunk: Chunk,
    failure: Failure,
    addr: &str,
    otherwise_answering: bool,
    message: String,
    max_attempts: u32,
) -> Next {
    let max_attempts = max_attempts.max(1);
    chunk.last_error = message;
    chunk.resend = true;
    if !chunk.tried.iter().any(|a| a == addr) {
        chunk.tried.push(addr.to_string());
    }
    let fail = |c: &Chunk, attempts: u32, why: &str| {
        let (start, end) = c.range();
        Next::Fail(DispatchError::ChunkFailed {
            start,
            end,
            attempts,
            last: format!("{}{why}", c.last_error),
        })
    };
    match failure {
        Failure::NotDelivered => Next::Retry(chunk),
        Failure::Refused => {
            chunk.refusals += 1;
            if chunk.refusals >= max_attempts {
                fail(&chunk, chunk.refusals, "")
            } else {
                Next::Retry(chunk)
            }
        }
        _ if chunk.idx.len() > 1 => {
            let mid = chunk.idx.len() / 2;
            let mut b = chunk.clone();
            b.idx = chunk.idx.split_off(mid);
            Next::Split(chunk, b)
        }
        _ => {
            if otherwise_answering {
                chunk.attempts += 1;
            } else {
                chunk.unblamed += 1;
            }
            if chunk.attempts >= max_attempts {
                Next::Quarantine {
                    index: chunk.idx.first().copied().unwrap_or(0),
                    attempts: chunk.attempts,
                    reason: chunk.last_error,
                }
            } else if chunk.unblamed >= UNBLAMED_LIMIT * max_attempts {
                fail(
                    &chunk,
                    chunk.attempts + chunk.unblamed,
                    " (and no other chunk of the batch was answered: the workers cannot evaluate it)",
                )
            } else {
                Next::Retry(chunk)
            }
        }
    }
}

/// Checks an answer for `len` vectors; any defect rejects the whole answer.
fn check_answer(
    resp: pb::EvaluateBatchResponse,
    len: usize,
    n_raw: usize,
) -> Result<Vec<EvalOutcome>, String> {
    if resp.results.len() != len {
        return Err(format!("{} results for {len} vectors", resp.results.len()));
    }
    resp.results
        .into_iter()
        .enumerate()
        .map(|(k, ev)| {
            let pb::Evaluation { outcome, feasible } = ev;
            match outcome {
                Some(pb::evaluation::Outcome::Raw(v)) => {
                    if n_raw > 0 && v.values.len() != n_raw {
                        Err(format!(
                            "result {k}: raw vector has {} entries, expected {n_raw}",
                            v.values.len()
                        ))
                    } else if let Some(i) = v.values.iter().position(|f| !f.is_finite()) {
                        Err(format!(
                            "result {k}: raw[{i}] = {} is not finite",
                            v.values[i]
                        ))
                    } else {
                        Ok(EvalOutcome::Ok {
                            raw: v.values,
                            feasible,
                        })
                    }
                }
                Some(pb::evaluation::Outcome::Error(e)) => Ok(EvalOutcome::Err(e)),
                None => Err(format!("result {k} has no outcome")),
            }
        })
        .collect()
}

/// The answer of one attempt, sent by its RPC task to the dispatch.
struct Answer {
    attempt: u64,
    addr: String,
    result: Result<pb::EvaluateBatchResponse, tonic::Status>,
}

/// A current attempt.
struct Active {
    chunk: Chunk,
    addr: String,
    deadline: Instant,
    task: tokio::task::AbortHandle,
}

/// The current attempts of one dispatch; on drop (the dispatch returned, failed or was
/// cancelled) their workers are released and their RPCs aborted.
struct ActiveSet<'a> {
    pool: &'a WorkerPool,
    map: HashMap<u64, Active>,
}

impl Drop for ActiveSet<'_> {
    fn drop(&mut self) {
        for (_, a) in self.map.drain() {
            a.task.abort();
            self.pool.unassign(&a.addr);
        }
    }
}

/// Decrements a worker's in-flight count when an RPC ends (also when its task is aborted).
struct InFlightGuard {
    pool: Arc<WorkerPool>,
    addr: String,
}

impl Drop for InFlightGuard {
    fn drop(&mut self) {
        if let Some(e) = self.pool.lock().get_mut(&self.addr) {
            e.in_flight = e.in_flight.saturating_sub(1);
        }
    }
}

impl WorkerPool {
    /// A pool that calls workers without a token and without TLS.
    pub fn new() -> Arc<Self> {
        Self::with_outbound(Outbound::default())
    }

    /// A pool that calls workers with `outbound`'s worker token and TLS settings.
    pub fn with_outbound(outbound: Outbound) -> Arc<Self> {
        Arc::new(Self {
            workers: Mutex::new(BTreeMap::new()),
            changed: Notify::new(),
            next_attempt: AtomicU64::new(1),
            outbound,
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, WorkerEntry>> {
        // A poisoned lock only means a panic elsewhere; the map itself stays consistent.
        self.workers.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Adds a static worker (never expires; re-admitted by the prober after failures).
    pub fn add_static(&self, address: &str) -> Result<(), DispatchError> {
        let address = normalise_address(address);
        let client = make_client(&address, &self.outbound)?;
        self.lock()
            .insert(address, WorkerEntry::new(client, Origin::Static, 0));
        self.changed.notify_waiters();
        Ok(())
    }

    /// Registers (or re-registers) a worker; returns its lease. A worker out of rotation for
    /// bad answers stays out until its time is up.
    pub fn register(&self, address: &str, threads: u32) -> Result<Duration, DispatchError> {
        let address = normalise_address(address);
        let now = Instant::now();
        let mut w = self.lock();
        if let Some(e) = w.get_mut(&address) {
            e.lease_until = Some(now + LEASE);
            e.threads = threads;
            e.healthy = !e.benched(now);
        } else {
            let client = make_client(&address, &self.outbound)?;
            w.insert(
                address.clone(),
                WorkerEntry::new(client, Origin::Registered, threads),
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
                rejected: e.rejected,
                in_flight: e.in_flight,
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
    /// Workers out of rotation for bad answers are not probed until their time is up.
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
                    if !e.healthy && !e.benched(now) {
                        probes.push((a.clone(), e.client.clone()));
                    }
                }
            }
            let mut readmitted = false;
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
                    readmitted = true;
                }
            }
            if readmitted {
                self.changed.notify_waiters();
            }
            tokio::time::sleep(period).await;
        }
    }

    /// Takes an idle healthy worker, preferring one not in `avoid`.
    fn take_idle(&self, avoid: &[String]) -> Option<(String, EvaluatorClient<AuthChannel>)> {
        let now = Instant::now();
        let mut w = self.lock();
        let pick = w
            .iter()
            .filter(|(_, e)| e.healthy && !e.assigned && !e.benched(now))
            .min_by_key(|(a, e)| (avoid.contains(a), e.evaluations))
            .map(|(a, _)| a.clone())?;
        let e = w.get_mut(&pick)?;
        e.assigned = true;
        e.in_flight += 1;
        Some((pick, e.client.clone()))
    }

    /// Frees a worker's slot (its current attempt ended or was superseded).
    fn unassign(&self, address: &str) {
        if let Some(e) = self.lock().get_mut(address) {
            e.assigned = false;
        }
        self.changed.notify_waiters();
    }

    /// An accepted answer for `evaluated` vectors.
    fn accepted(&self, address: &str, evaluated: u64) {
        if let Some(e) = self.lock().get_mut(address) {
            e.assigned = false;
            e.evaluations += evaluated;
            e.bad_streak = 0;
        }
        self.changed.notify_waiters();
    }

    /// A rejected (malformed) answer; benches the worker after [`BAD_ANSWER_STREAK`] in a row.
    fn rejected_bad(&self, address: &str) {
        if let Some(e) = self.lock().get_mut(address) {
            e.assigned = false;
            e.rejected += 1;
            e.bad_streak += 1;
            if e.bad_streak >= BAD_ANSWER_STREAK {
                let bench = BENCH
                    .saturating_mul(1u32 << e.strikes.min(8))
                    .min(MAX_BENCH);
                e.strikes += 1;
                e.bad_streak = 0;
                e.healthy = false;
                e.benched_until = Some(Instant::now() + bench);
                tracing::warn!(%address, bench_s = bench.as_secs(), "worker answered badly {BAD_ANSWER_STREAK} times in a row; out of rotation");
            }
        }
        self.changed.notify_waiters();
    }

    /// An answer of a superseded attempt (or of a dispatch that has ended): discarded; a real
    /// answer counts against the worker.
    fn discard_late(
        &self,
        address: &str,
        result: &Result<pb::EvaluateBatchResponse, tonic::Status>,
        stats: &DispatchStats,
    ) {
        if let Ok(resp) = result {
            if !resp.results.is_empty() {
                stats.late_results_discarded.fetch_add(1, Relaxed);
                if let Some(e) = self.lock().get_mut(address) {
                    e.rejected += 1;
                }
                tracing::info!(%address, "late answer of a superseded chunk discarded");
            }
        }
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
        let stats = &opts.stats;
        let mut out: Vec<Option<EvalOutcome>> = vec![None; n];
        let mut todo = Vec::with_capacity(n);
        for (i, x) in xs.iter().enumerate() {
            match stats.quarantine_of(x) {
                Some((attempts, reason)) => {
                    stats.quarantined.fetch_add(1, Relaxed);
                    out[i] = Some(EvalOutcome::Quarantined { attempts, reason });
                }
                None => todo.push(i),
            }
        }
        let mut remaining = todo.len();
        // Rule 2: some chunk of this batch has been answered correctly.
        let mut answered = false;
        let mut queue: VecDeque<Chunk> = VecDeque::new();
        let mut planned = false;
        let mut is_waiting = false;
        let (tx, mut rx) = mpsc::unbounded_channel::<Answer>();
        let mut active = ActiveSet {
            pool: self.as_ref(),
            map: HashMap::new(),
        };
        let late_limit = opts.chunk_timeout.saturating_mul(LATE_FACTOR);
        while remaining > 0 {
            if *cancel.borrow() {
                return Err(DispatchError::Cancelled);
            }
            let notified = self.changed.notified();
            tokio::pin!(notified);
            notified.as_mut().enable();
            if !planned {
                let workers = self.healthy().len();
                if workers > 0 {
                    let size =
                        chunk_size(todo.len(), workers, opts.chunk_size, stats.mean_eval_s());
                    queue.extend(todo.chunks(size).map(|c| Chunk::new(c.to_vec())));
                    planned = true;
                }
            }
            // Hand out chunks to idle workers.
            while let Some(chunk) = queue.pop_front() {
                let Some((addr, mut client)) = self.take_idle(&chunk.tried) else {
                    queue.push_front(chunk);
                    break;
                };
                let attempt = self.next_attempt.fetch_add(1, Relaxed);
                stats.chunks.fetch_add(1, Relaxed);
                if chunk.resend {
                    stats.retries.fetch_add(1, Relaxed);
                }
                let (start, end) = chunk.range();
                let mut req = tonic::Request::new(pb::EvaluateBatchRequest {
                    problem: Some(problem.clone()),
                    xs: chunk
                        .idx
                        .iter()
                        .map(|&i| pb::Vector {
                            values: xs[i].clone(),
                        })
                        .collect(),
                    tag: format!(
                        "{start}..{end} ({} vectors) attempt {attempt}",
                        chunk.idx.len()
                    ),
                });
                // The worker may answer until the late limit; the deadline is ours.
                req.set_timeout(late_limit);
                let guard = InFlightGuard {
                    pool: self.clone(),
                    addr: addr.clone(),
                };
                let tx = tx.clone();
                let stats_task = stats.clone();
                let task_addr = addr.clone();
                let task = tokio::spawn(async move {
                    let result =
                        match tokio::time::timeout(late_limit, client.evaluate_batch(req)).await {
                            Ok(r) => r.map(|r| r.into_inner()),
                            Err(_) => Err(tonic::Status::deadline_exceeded(format!(
                                "no answer within {:.1} s",
                                late_limit.as_secs_f64()
                            ))),
                        };
                    let pool = guard.pool.clone();
                    drop(guard);
                    let answer = Answer {
                        attempt,
                        addr: task_addr,
                        result,
                    };
                    if let Err(mpsc::error::SendError(a)) = tx.send(answer) {
                        // The dispatch has ended: nothing can use this answer.
                        pool.discard_late(&a.addr, &a.result, &stats_task);
                    }
                });
                active.map.insert(
                    attempt,
                    Active {
                        chunk,
                        addr,
                        deadline: Instant::now() + opts.chunk_timeout,
                        task: task.abort_handle(),
                    },
                );
            }
            let starved = !planned || (!queue.is_empty() && active.map.is_empty());
            if starved && self.healthy().is_empty() {
                if !is_waiting {
                    is_waiting = true;
                    waiting(true);
                }
            } else if is_waiting && !active.map.is_empty() {
                is_waiting = false;
                waiting(false);
            }
            let next_deadline = active.map.values().map(|a| a.deadline).min();
            let sleep_to =
                next_deadline.unwrap_or_else(|| Instant::now() + Duration::from_secs(3600));
            tokio::select! {
                a = rx.recv() => {
                    // `tx` is held here, so the channel never closes while the loop runs.
                    if let Some(a) = a {
                        self.on_answer(a, &mut active, &mut queue, &mut out, &mut remaining, &mut answered, opts, xs)?;
                    }
                }
                _ = tokio::time::sleep_until(sleep_to.into()), if next_deadline.is_some() => {
                    let now = Instant::now();
                    let expired: Vec<u64> = active
                        .map
                        .iter()
                        .filter(|(_, a)| a.deadline <= now)
                        .map(|(k, _)| *k)
                        .collect();
                    for k in expired {
                        let Some(a) = active.map.remove(&k) else { continue };
                        // Superseded: the RPC stays open for a late answer (discarded).
                        stats.timeouts.fetch_add(1, Relaxed);
                        self.unassign(&a.addr);
                        self.mark_down(&a.addr);
                        let msg = format!(
                            "worker {}: no answer within the deadline of {:.1} s",
                            a.addr,
                            opts.chunk_timeout.as_secs_f64()
                        );
                        tracing::warn!(worker = %a.addr, vectors = a.chunk.idx.len(), "chunk deadline expired; reassigning");
                        self.apply(after_failure(a.chunk, Failure::Timeout, &a.addr, answered, msg, opts.max_attempts),
                            &mut queue, &mut out, &mut remaining, opts, xs)?;
                    }
                }
                _ = &mut notified, if !queue.is_empty() || !planned => {}
                _ = tokio::time::sleep(Duration::from_millis(250)), if !queue.is_empty() || !planned => {}
                _ = cancel.changed() => {
                    return Err(DispatchError::Cancelled);
                }
            }
        }
        if is_waiting {
            waiting(false);
        }
        drop(active);
        Ok(out
            .into_iter()
            .map(|o| o.unwrap_or_else(|| EvalOutcome::Err("not evaluated".into())))
            .collect())
    }

    /// Handles the answer of an attempt.
    #[allow(clippy::too_many_arguments)]
    fn on_answer(
        &self,
        a: Answer,
        active: &mut ActiveSet<'_>,
        queue: &mut VecDeque<Chunk>,
        out: &mut [Option<EvalOutcome>],
        remaining: &mut usize,
        answered: &mut bool,
        opts: &DispatchOptions,
        xs: &[Vec<f64>],
    ) -> Result<(), DispatchError> {
        let stats = &opts.stats;
        let Some(act) = active.map.remove(&a.attempt) else {
            // Not the current attempt of any chunk: its deadline passed and the chunk moved on.
            self.discard_late(&a.addr, &a.result, stats);
            return Ok(());
        };
        let addr = act.addr;
        let len = act.chunk.idx.len();
        let eval_time_s = a.result.as_ref().map_or(f64::NAN, |r| r.eval_time_s);
        let (failure, msg) = match a.result {
            Ok(resp) => match check_answer(resp, len, opts.n_raw) {
                Ok(outcomes) => {
                    stats.add_eval_time(len, eval_time_s);
                    self.accepted(&addr, len as u64);
                    for (&i, o) in act.chunk.idx.iter().zip(outcomes) {
                        out[i] = Some(o);
                    }
                    *remaining -= len;
                    *answered = true;
                    return Ok(());
                }
                Err(why) => {
                    stats.bad_answers.fetch_add(1, Relaxed);
                    self.rejected_bad(&addr);
                    tracing::warn!(worker = %addr, %why, "bad answer rejected; retrying the chunk elsewhere");
                    (
                        Failure::BadAnswer,
                        format!("bad answer from worker {addr}: {why}"),
                    )
                }
            },
            Err(status) => {
                let failure = classify(&status);
                self.unassign(&addr);
                match failure {
                    Failure::NotDelivered | Failure::Crashed => self.mark_down(&addr),
                    Failure::Timeout => {
                        stats.timeouts.fetch_add(1, Relaxed);
                        self.mark_down(&addr);
                    }
                    _ => {}
                }
                tracing::warn!(worker = %addr, code = ?status.code(), message = status.message(),
                    vectors = len, ?failure, "chunk failed; retrying on another worker");
                (
                    failure,
                    format!("worker {addr}: {:?}: {}", status.code(), status.message()),
                )
            }
        };
        let next = after_failure(act.chunk, failure, &addr, *answered, msg, opts.max_attempts);
        self.apply(next, queue, out, remaining, opts, xs)
    }

    fn apply(
        &self,
        next: Next,
        queue: &mut VecDeque<Chunk>,
        out: &mut [Option<EvalOutcome>],
        remaining: &mut usize,
        opts: &DispatchOptions,
        xs: &[Vec<f64>],
    ) -> Result<(), DispatchError> {
        match next {
            Next::Retry(c) => queue.push_front(c),
            Next::Split(a, b) => {
                queue.push_front(b);
                queue.push_front(a);
            }
            Next::Quarantine {
                index,
                attempts,
                reason,
            } => {
                tracing::warn!(index, attempts, %reason, "vector quarantined");
                opts.stats.quarantined.fetch_add(1, Relaxed);
                if let Some(x) = xs.get(index) {
                    opts.stats.remember(x, attempts, &reason);
                }
                if let Some(slot) = out.get_mut(index) {
                    *slot = Some(EvalOutcome::Quarantined { attempts, reason });
                }
                *remaining -= 1;
            }
            Next::Fail(e) => return Err(e),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunk rule: about four chunks per worker; with the mean evaluation time known, no
    /// chunk below 1 ms of evaluations (at most the batch); `--chunk-size` wins. Figures by
    /// hand: 256 vectors over 64 workers are chunks of ceil(256 / 256) = 1; at 1 us per vector
    /// the floor is 1,000, so the batch is one chunk; at 25 us it is 40; at 3 ms per vector (an
    /// ascent trajectory) it is 1 and the rule is unchanged.
    #[test]
    fn chunks_hold_a_millisecond_of_work_when_the_batch_allows() {
        assert_eq!(chunk_size(256, 64, None, None), 1);
        assert_eq!(chunk_size(256, 64, None, Some(1e-6)), 256);
        assert_eq!(chunk_size(256, 64, None, Some(2.5e-5)), 40);
        assert_eq!(chunk_size(256, 64, None, Some(3e-3)), 1);
        assert_eq!(chunk_size(256, 2, None, None), 32);
        assert_eq!(chunk_size(256, 2, None, Some(1e-6)), 256);
        assert_eq!(chunk_size(256, 2, None, Some(1e-4)), 32);
        assert_eq!(chunk_size(256, 2, None, Some(2.5e-5)), 40);
        assert_eq!(chunk_size(256, 64, Some(16), Some(1e-6)), 16);
        assert_eq!(chunk_size(3, 8, None, Some(1e-6)), 3);
        assert_eq!(chunk_size(3, 8, None, None), 1);
        assert_eq!(chunk_size(0, 8, None, Some(1e-6)), 1);
    }

    fn chunk(idx: &[usize]) -> Chunk {
        Chunk::new(idx.to_vec())
    }

    #[test]
    fn blamed_failures_bisect_and_do_not_count() {
        for f in [
            Failure::Crashed,
            Failure::ErrorStatus,
            Failure::Timeout,
            Failure::BadAnswer,
        ] {
            let next = after_failure(chunk(&[3, 4, 5, 6, 7]), f, "w1", true, "boom".into(), 3);
            let Next::Split(a, b) = next else {
                panic!("{f:?}: {next:?}")
            };
            assert_eq!((a.idx, b.idx), (vec![3, 4], vec![5, 6, 7]), "{f:?}");
            assert_eq!((a.attempts, b.attempts), (0, 0));
            assert_eq!(a.tried, vec!["w1".to_string()]);
            assert!(a.resend && b.resend);
        }
    }

    #[test]
    fn unblamed_failures_retry_the_same_chunk() {
        let next = after_failure(
            chunk(&[1, 2]),
            Failure::NotDelivered,
            "w",
            true,
            "x".into(),
            3,
        );
        let Next::Retry(c) = next else {
            panic!("{next:?}")
        };
        assert_eq!((c.idx, c.attempts, c.refusals), (vec![1, 2], 0, 0));
        // A refused connection never quarantines, however often it happens.
        let mut c = chunk(&[9]);
        for _ in 0..100 {
            match after_failure(c, Failure::NotDelivered, "w", true, "x".into(), 3) {
                Next::Retry(n) => c = n,
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(c.attempts, 0);
    }

    #[test]
    fn a_single_vector_is_quarantined_after_max_attempts_counted_failures() {
        let mut c = chunk(&[7]);
        for k in 1..3 {
            match after_failure(c, Failure::Crashed, "w", true, format!("crash {k}"), 3) {
                Next::Retry(n) => {
                    assert_eq!(n.attempts, k);
                    c = n;
                }
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(
            after_failure(c, Failure::Timeout, "w2", true, "hung".into(), 3),
            Next::Quarantine {
                index: 7,
                attempts: 3,
                reason: "hung".into()
            }
        );
    }

    #[test]
    fn failures_while_nothing_else_is_answered_are_not_counted_but_bounded() {
        let mut c = chunk(&[0]);
        for _ in 0..(UNBLAMED_LIMIT * 3 - 1) {
            match after_failure(c, Failure::Crashed, "fresh", false, "crash".into(), 3) {
                Next::Retry(n) => c = n,
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(c.attempts, 0);
        let next = after_failure(c, Failure::ErrorStatus, "fresh", false, "e".into(), 3);
        assert!(
            matches!(
                next,
                Next::Fail(DispatchError::ChunkFailed { attempts: 9, .. })
            ),
            "{next:?}"
        );
    }

    #[test]
    fn request_level_refusals_fail_the_dispatch_after_max_attempts() {
        let mut c = chunk(&[0, 1, 2, 3]);
        for _ in 0..2 {
            match after_failure(c, Failure::Refused, "w", true, "bad problem".into(), 3) {
                Next::Retry(n) => c = n,
                other => panic!("{other:?}"),
            }
        }
        let next = after_failure(c, Failure::Refused, "w", true, "bad problem".into(), 3);
        assert_eq!(
            next,
            Next::Fail(DispatchError::ChunkFailed {
                start: 0,
                end: 4,
                attempts: 3,
                last: "bad problem".into()
            })
        );
    }

    /// Bisection isolates one poison vector of a chunk of 8 in log2(8) = 3 splits, and only the
    /// poison vector is ever counted against.
    #[test]
    fn bisection_isolates_the_poison_vector() {
        let poison = 5usize;
        let mut queue: VecDeque<Chunk> = VecDeque::from([chunk(&[0, 1, 2, 3, 4, 5, 6, 7])]);
        let mut ok = vec![];
        let mut quarantined = vec![];
        let mut failures = 0;
        while let Some(c) = queue.pop_front() {
            if !c.idx.contains(&poison) {
                ok.extend(c.idx);
                continue;
            }
            failures += 1;
            match after_failure(c, Failure::Crashed, "w", true, "abort".into(), 3) {
                Next::Retry(n) => queue.push_front(n),
                Next::Split(a, b) => {
                    assert!(a.attempts == 0 && b.attempts == 0);
                    queue.push_front(b);
                    queue.push_front(a);
                }
                Next::Quarantine {
                    index, attempts, ..
                } => quarantined.push((index, attempts)),
                Next::Fail(e) => panic!("{e}"),
            }
        }
        ok.sort_unstable();
        assert_eq!(ok, vec![0, 1, 2, 3, 4, 6, 7]);
        assert_eq!(quarantined, vec![(5, 3)]);
        assert_eq!(failures, 3 + 3);
    }

    fn raw(values: Vec<f64>) -> pb::Evaluation {
        pb::Evaluation {
            outcome: Some(pb::evaluation::Outcome::Raw(pb::Vector { values })),
            feasible: true,
        }
    }

    #[test]
    fn malformed_answers_are_rejected_whole() {
        let resp = |results| pb::EvaluateBatchResponse {
            results,
            ..Default::default()
        };
        let good = check_answer(
            resp(vec![
                raw(vec![1.0, 2.0]),
                pb::Evaluation {
                    outcome: Some(pb::evaluation::Outcome::Error("out of bounds".into())),
                    feasible: false,
                },
            ]),
            2,
            2,
        );
        assert_eq!(
            good,
            Ok(vec![
                EvalOutcome::Ok {
                    raw: vec![1.0, 2.0],
                    feasible: true
                },
                EvalOutcome::Err("out of bounds".into())
            ])
        );
        let count = check_answer(resp(vec![raw(vec![1.0, 2.0])]), 2, 2);
        assert_eq!(count, Err("1 results for 2 vectors".into()));
        let length = check_answer(resp(vec![raw(vec![1.0])]), 1, 2);
        assert!(length.is_err_and(|e| e.contains("1 entries, expected 2")));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let r = check_answer(resp(vec![raw(vec![0.0, 1.0]), raw(vec![1.0, bad])]), 2, 2);
            assert!(r.is_err_and(|e| e.contains("result 1: raw[1]")), "{bad}");
        }
        let missing = check_answer(resp(vec![pb::Evaluation::default()]), 1, 2);
        assert_eq!(missing, Err("result 0 has no outcome".into()));
    }

    #[test]
    fn status_classification() {
        use tonic::{Code, Status};
        assert_eq!(
            classify(&Status::unavailable(
                "tcp connect error: Connection refused (os error 111)"
            )),
            Failure::NotDelivered
        );
        assert_eq!(
            classify(&Status::unavailable("connection reset")),
            Failure::Crashed
        );
        assert_eq!(
            classify(&Status::unknown("h2 protocol error")),
            Failure::Crashed
        );
        assert_eq!(
            classify(&Status::internal("injected")),
            Failure::ErrorStatus
        );
        assert_eq!(classify(&Status::deadline_exceeded("t")), Failure::Timeout);
        assert_eq!(
            classify(&Status::new(Code::InvalidArgument, "problem: is missing")),
            Failure::Refused
        );
    }

    #[tokio::test]
    async fn bench_time_doubles_up_to_the_cap() {
        let pool = WorkerPool::new();
        pool.register("127.0.0.1:1", 1).expect("register");
        let a = "http://127.0.0.1:1";
        for k in 0..BAD_ANSWER_STREAK {
            assert!(pool.healthy().contains(&a.to_string()), "bad answer {k}");
            pool.rejected_bad(a);
        }
        assert!(pool.healthy().is_empty());
        let until = |p: &WorkerPool| p.lock().get(a).and_then(|e| e.benched_until);
        let first = until(&pool).expect("benched");
        assert!(first > Instant::now() + BENCH - Duration::from_secs(5));
        // Re-registering does not bring it back early.
        pool.register(a, 1).expect("register");
        assert!(pool.healthy().is_empty());
        // An accepted answer resets the streak.
        pool.lock().get_mut(a).expect("entry").benched_until = None;
        pool.register(a, 1).expect("register");
        pool.rejected_bad(a);
        pool.accepted(a, 1);
        pool.rejected_bad(a);
        pool.rejected_bad(a);
        assert!(until(&pool).is_none());
        pool.rejected_bad(a);
        let second = until(&pool).expect("benched again");
        assert!(second > Instant::now() + 2 * BENCH - Duration::from_secs(5));
        let st = pool.status();
        assert_eq!(st[0].rejected, 7);
        // The next benches double again (4 and 8 x BENCH), then 16 x BENCH exceeds the cap and
        // every bench after that is MAX_BENCH.
        for (k, expected) in [
            (3, 4 * BENCH),
            (4, 8 * BENCH),
            (5, MAX_BENCH),
            (6, MAX_BENCH),
        ] {
            pool.lock().get_mut(a).expect("entry").benched_until = None;
            for _ in 0..BAD_ANSWER_STREAK {
                pool.rejected_bad(a);
            }
            let t = until(&pool).expect("benched");
            let now = Instant::now();
            assert!(
                t > now + expected - Duration::from_secs(5) && t <= now + expected,
                "bench {k}: {:?} from now, expected {expected:?}",
                t - now
            );
        }
    }
}
