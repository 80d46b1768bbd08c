//! `ascent-worker`: a stateless `ascent.v1.Evaluator`. It builds each distinct problem spec once
//! (cached by its encoded bytes), evaluates a batch in parallel on `--threads` threads
//! (contiguous slices, results in request order), optionally registers with a coordinator and
//! renews its lease, and on SIGTERM/SIGINT deregisters, finishes the batch in flight and exits.
//! With a worker token (`--worker-token-file`, `ASCENT_WORKER_TOKEN[_FILE]`) it sends the token
//! to the coordinator and requires it on every call but health; with `--tls-cert` it serves TLS.
//! When registration or renewal fails, or the coordinator no longer knows the worker (it was
//! restarted), the worker registers again with capped exponential backoff.

mod faults;

use ascent_net::auth::{self, AuthLayer, Token};
use ascent_net::{
    base_routes, client_tls, normalise_address, serve, shutdown_signal, spawn_plain_health,
    AuthChannel, ServerTlsArgs, Transport,
};
use ascent_problems::{build_problem, ProblemSpec, RawProblem};
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use ascent_proto::pb::evaluator_server::{Evaluator, EvaluatorServer};
use clap::Parser;
use prost::Message;
use std::collections::HashMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tonic::{Request, Response, Status};

/// Ascent worker: evaluates batches of decision vectors for a coordinator.
#[derive(Debug, Parser)]
#[command(name = "ascent-worker", version, about)]
struct Args {
    /// Address to listen on (port 0 = any free port).
    #[arg(long, default_value = "127.0.0.1:50061", env = "ASCENT_WORKER_LISTEN")]
    listen: SocketAddr,
    /// Coordinator URL to register with (e.g. http://127.0.0.1:50051); none = static worker.
    #[arg(long, env = "ASCENT_COORDINATOR")]
    coordinator: Option<String>,
    /// URL under which the coordinator reaches this worker (default http://<listen address>).
    #[arg(long)]
    advertise: Option<String>,
    /// Evaluation threads (default: available parallelism).
    #[arg(long)]
    threads: Option<usize>,
    /// Print the bound address as `listening on ADDR` on stdout (for scripts and tests).
    #[arg(long)]
    print_address: bool,
    /// File holding the worker token: sent on RegisterWorker/RenewLease/DeregisterWorker and
    /// required on every call to this worker but health. Or the token in ASCENT_WORKER_TOKEN.
    /// There is deliberately no flag that takes a token value.
    #[arg(long, value_name = "PATH", env = "ASCENT_WORKER_TOKEN_FILE")]
    worker_token_file: Option<PathBuf>,
    #[command(flatten)]
    tls: ServerTlsArgs,
    /// CA certificate (PEM) that verifies an https:// coordinator.
    #[arg(long, value_name = "PATH")]
    tls_ca: Option<PathBuf>,
    /// Client certificate (PEM) presented to the coordinator (mutual TLS); needs --tls-client-key.
    #[arg(long, value_name = "PATH", requires = "tls_client_key")]
    tls_client_cert: Option<PathBuf>,
    /// Private key of --tls-client-cert (PEM).
    #[arg(long, value_name = "PATH", requires = "tls_client_cert")]
    tls_client_key: Option<PathBuf>,
    /// Largest problem dimension (benchmark dim and objectives, ascent nodes, bounds, each
    /// decision vector) the worker evaluates; larger requests get INVALID_ARGUMENT naming the
    /// field, before anything of that size is allocated. The coordinator's default is the same.
    #[arg(long, default_value_t = 10_000, env = "ASCENT_WORKER_MAX_DIMENSION")]
    max_dimension: u32,
    /// Largest gRPC message, decoded or encoded (bytes); larger requests get OUT_OF_RANGE.
    #[arg(long, default_value_t = ascent_proto::MAX_MESSAGE_BYTES, env = "ASCENT_WORKER_MAX_MESSAGE_BYTES")]
    max_message_bytes: usize,
    /// Deadline of one request (s); the coordinator's chunk deadline is usually shorter.
    #[arg(long, default_value_t = 900.0, env = "ASCENT_WORKER_REQUEST_TIMEOUT_S")]
    request_timeout_s: f64,
    /// Requests served at once per connection.
    #[arg(
        long,
        default_value_t = 256,
        env = "ASCENT_WORKER_CONCURRENCY_PER_CONNECTION"
    )]
    concurrency_per_connection: usize,
    /// HTTP/2 streams per connection.
    #[arg(
        long,
        default_value_t = 1024,
        env = "ASCENT_WORKER_MAX_CONCURRENT_STREAMS"
    )]
    max_concurrent_streams: u32,
}

type Cache = Mutex<HashMap<Vec<u8>, Arc<dyn RawProblem>>>;

struct EvaluatorService {
    threads: usize,
    cache: Cache,
    /// `--max-dimension`.
    max_dimension: u32,
}

impl EvaluatorService {
    fn problem(&self, spec: pb::ProblemSpec) -> Result<Arc<dyn RawProblem>, Status> {
        let key = spec.encode_to_vec();
        if let Some(p) = self
            .cache
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(&key)
        {
            return Ok(p.clone());
        }
        // Counts beyond u32 (the proto's are uint64) are refused in the words of the cap.
        let spec = ProblemSpec::from_pb(spec, Some(self.max_dimension))
            .map_err(|e| Status::invalid_argument(e.to_string()))?;
        spec.check_dimension(self.max_dimension)
            .map_err(|(field, message)| Status::invalid_argument(format!("{field}: {message}")))?;
        let p = build_problem(&spec).map_err(|e| Status::invalid_argument(e.to_string()))?;
        let mut c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        if c.len() >= 64 {
            c.clear();
        }
        c.insert(key, p.clone());
        Ok(p)
    }
}

fn evaluate_one(p: &dyn RawProblem, x: &[f64]) -> pb::Evaluation {
    match p.evaluate(x) {
        Ok(ev) => pb::Evaluation {
            outcome: Some(pb::evaluation::Outcome::Raw(pb::Vector { values: ev.raw })),
            feasible: ev.feasible,
        },
        Err(e) => pb::Evaluation {
            outcome: Some(pb::evaluation::Outcome::Error(e.to_string())),
            feasible: false,
        },
    }
}

/// Evaluates `xs` on up to `threads` scoped threads, each a contiguous slice; order is kept.
fn evaluate_parallel(p: &dyn RawProblem, xs: &[Vec<f64>], threads: usize) -> Vec<pb::Evaluation> {
    let threads = threads.clamp(1, xs.len().max(1));
    if threads == 1 {
        return xs.iter().map(|x| evaluate_one(p, x)).collect();
    }
    let per = xs.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = xs
            .chunks(per)
            .map(|part| {
                s.spawn(move || part.iter().map(|x| evaluate_one(p, x)).collect::<Vec<_>>())
            })
            .collect();
        let mut out = Vec::with_capacity(xs.len());
        for (h, part) in handles.into_iter().zip(xs.chunks(per)) {
            match h.join() {
                Ok(v) => out.extend(v),
                Err(_) => out.extend(part.iter().map(|_| pb::Evaluation {
                    outcome: Some(pb::evaluation::Outcome::Error(
                        "evaluation thread panicked".into(),
                    )),
                    feasible: false,
                })),
            }
        }
        out
    })
}

#[tonic::async_trait]
impl Evaluator for EvaluatorService {
    async fn evaluate_batch(
        &self,
        req: Request<pb::EvaluateBatchRequest>,
    ) -> Result<Response<pb::EvaluateBatchResponse>, Status> {
        let pb::EvaluateBatchRequest { problem, xs, tag } = req.into_inner();
        if xs.is_empty() {
            return Ok(Response::new(pb::EvaluateBatchResponse::default()));
        }
        let problem = problem.ok_or_else(|| Status::invalid_argument("problem: is missing"))?;
        if let Some((i, v)) = xs
            .iter()
            .enumerate()
            .find(|(_, v)| v.values.len() > self.max_dimension as usize)
        {
            return Err(Status::invalid_argument(format!(
                "xs[{i}]: has {} values, must be <= {} (--max-dimension)",
                v.values.len(),
                self.max_dimension
            )));
        }
        let p = self.problem(problem)?;
        let xs: Vec<Vec<f64>> = xs.into_iter().map(|v| v.values).collect();
        faults::before_batch(&xs);
        if let Some(d) = faults::batch_delay(xs.len()) {
            tokio::time::sleep(d).await;
        }
        let threads = self.threads;
        let t0 = Instant::now();
        let n = xs.len();
        let names = p.raw_names().to_vec();
        let results =
            tokio::task::spawn_blocking(move || evaluate_parallel(p.as_ref(), &xs, threads))
                .await
                .map_err(|e| Status::internal(format!("evaluation task failed: {e}")))?;
        let dt = t0.elapsed().as_secs_f64();
        tracing::debug!(%tag, n, eval_time_s = dt, "batch evaluated");
        Ok(Response::new(pb::EvaluateBatchResponse {
            results,
            raw_names: names,
            eval_time_s: dt,
        }))
    }

    async fn describe_problem(
        &self,
        req: Request<pb::DescribeProblemRequest>,
    ) -> Result<Response<pb::ProblemDescription>, Status> {
        let problem = req
            .into_inner()
            .problem
            .ok_or_else(|| Status::invalid_argument("problem: is missing"))?;
        let p = self.problem(problem)?;
        let b = p.bounds();
        Ok(Response::new(pb::ProblemDescription {
            lower: b.lower.clone(),
            upper: b.upper.clone(),
            raw_names: p.raw_names().to_vec(),
            default_objectives: p.default_objectives(),
        }))
    }
}

/// How the worker reaches its coordinator.
#[derive(Clone)]
struct Upstream {
    url: String,
    token: Option<Token>,
    tls: Option<tonic::transport::ClientTlsConfig>,
}

impl Upstream {
    async fn connect(&self) -> Result<CoordinatorClient<AuthChannel>, String> {
        let mut ep = tonic::transport::Endpoint::from_shared(self.url.clone())
            .map_err(|e| format!("bad coordinator URL `{}`: {e}", self.url))?
            .connect_timeout(Duration::from_secs(2))
            .timeout(Duration::from_secs(10))
            .tcp_nodelay(true);
        if let Some(tls) = &self.tls {
            ep = ep.tls_config(tls.clone()).map_err(|e| e.to_string())?;
        }
        let ch = ep
            .connect()
            .await
            .map_err(|e| format!("cannot reach the coordinator at {}: {e}", self.url))?;
        Ok(CoordinatorClient::new(AuthChannel::new(
            ch,
            self.token.as_ref(),
        )))
    }
}

/// First delay of the re-registration backoff.
const BACKOFF_BASE: Duration = Duration::from_millis(250);
/// Largest delay of the re-registration backoff.
const BACKOFF_CAP: Duration = Duration::from_secs(30);

/// Delay before re-registration attempt `n` (1, 2, ...) after failures: `BACKOFF_BASE` x
/// 2^(n-1), capped at `BACKOFF_CAP`, times a jitter factor in [0.5, 1). The jitter is derived
/// from the worker's advertised address and `n` (FNV-1a), not from unseeded randomness: a given
/// worker always waits the same, while workers restarted together spread out.
fn backoff(n: u32, address: &str) -> Duration {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in address.bytes().chain(n.to_le_bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let factor = 0.5 + 0.5 * ((h >> 11) as f64 / (1u64 << 53) as f64);
    let exp = BACKOFF_BASE.as_secs_f64() * 2f64.powi(n.saturating_sub(1).min(30) as i32);
    Duration::from_secs_f64(exp.min(BACKOFF_CAP.as_secs_f64()) * factor)
}

/// Registers with the coordinator and renews the lease until `stop` fires; then deregisters.
/// A failed registration or renewal, or a renewal answered `known = false` (the coordinator
/// restarted and forgot this worker), leads to a new registration after [`backoff`].
async fn registration(
    upstream: Upstream,
    advertise: String,
    threads: u64,
    mut stop: tokio::sync::watch::Receiver<bool>,
) {
    let coordinator = upstream.url.clone();
    let mut registered = false;
    let mut failures: u32 = 0;
    let mut client: Option<CoordinatorClient<AuthChannel>> = None;
    loop {
        if client.is_none() {
            match upstream.connect().await {
                Ok(c) => client = Some(c),
                Err(e) => tracing::warn!("registration: {e}"),
            }
        }
        let outcome = match client.as_mut() {
            None => Err(None),
            Some(c) if registered => c
                .renew_lease(pb::RenewLeaseRequest {
                    address: advertise.clone(),
                })
                .await
                .map(|r| (r.get_ref().known, r.get_ref().lease_s))
                .map_err(Some),
            Some(c) => c
                .register_worker(pb::RegisterWorkerRequest {
                    address: advertise.clone(),
                    threads,
                })
                .await
                .map(|r| (true, r.get_ref().lease_s))
                .map_err(Some),
        };
        let next = match outcome {
            Ok((true, lease_s)) => {
                if !registered {
                    tracing::info!(%coordinator, %advertise, "registered with the coordinator");
                }
                registered = true;
                failures = 0;
                Duration::from_secs_f64((lease_s / 3.0).clamp(0.2, 10.0))
            }
            Ok((false, _)) => {
                tracing::warn!(%coordinator, "the coordinator does not know this worker (restarted?); registering again");
                registered = false;
                failures = failures.saturating_add(1);
                backoff(failures, &advertise)
            }
            Err(e) => {
                if let Some(e) = e {
                    tracing::warn!(%coordinator, code = ?e.code(), "registration failed: {}", e.message());
                    if matches!(e.code(), tonic::Code::Unavailable | tonic::Code::Unknown) {
                        client = None;
                    }
                }
                registered = false;
                failures = failures.saturating_add(1);
                backoff(failures, &advertise)
            }
        };
        tokio::select! {
            _ = tokio::time::sleep(next) => {}
            _ = stop.changed() => {
                let c = match client.take() {
                    Some(c) => Some(c),
                    None => upstream.connect().await.ok(),
                };
                if let Some(mut c) = c {
                    let _ = c.deregister_worker(pb::DeregisterWorkerRequest { address: advertise.clone() }).await;
                }
                return;
            }
        }
    }
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = Args::parse();
    let threads = args
        .threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let worker_token = auth::load_token(args.worker_token_file.as_deref(), "ASCENT_WORKER_TOKEN")?;
    auth::check_bind(
        args.listen,
        worker_token.is_some() || args.tls.mutual(),
        "the worker token (--worker-token-file, or ASCENT_WORKER_TOKEN[_FILE]) or mutual TLS \
         (--tls-cert, --tls-key, --tls-client-ca)",
    )
    .map_err(anyhow::Error::msg)?;
    let transport = Transport::new(
        args.max_message_bytes,
        args.request_timeout_s,
        args.concurrency_per_connection,
        args.max_concurrent_streams,
    )?;
    let tls = args.tls.config()?;
    let upstream_tls = client_tls(
        args.tls_ca.as_deref(),
        args.tls_client_cert.as_deref(),
        args.tls_client_key.as_deref(),
    )?;
    let listener = tokio::net::TcpListener::bind(args.listen).await?;
    let addr = listener.local_addr()?;
    let advertise = args.advertise.clone().unwrap_or_else(|| {
        let scheme = if tls.is_some() { "https" } else { "http" };
        format!("{scheme}://{addr}")
    });
    tracing::info!(%addr, threads, "worker listening");
    if args.print_address {
        println!("listening on {addr}");
    }
    let service = EvaluatorService {
        threads,
        cache: Mutex::new(HashMap::new()),
        max_dimension: args.max_dimension,
    };
    let (health, health_service) = tonic_health::server::health_reporter();
    health
        .set_serving::<EvaluatorServer<EvaluatorService>>()
        .await;
    let routes = base_routes(health_service.clone(), &transport)?;
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    let reg = args.coordinator.clone().map(|c| {
        tokio::spawn(registration(
            Upstream {
                url: normalise_address(&c),
                token: worker_token.clone(),
                tls: upstream_tls.clone(),
            },
            advertise.clone(),
            threads as u64,
            stop_rx,
        ))
    });
    spawn_plain_health(&args.tls, health_service, &transport, args.print_address).await?;
    let n = transport.max_message_bytes;
    let routes = routes.add_service(
        EvaluatorServer::new(service)
            .max_decoding_message_size(n)
            .max_encoding_message_size(n),
    );
    serve(
        &transport,
        tls,
        AuthLayer::worker(worker_token),
        routes,
        listener,
        async move {
            shutdown_signal().await;
            tracing::info!("shutting down: deregistering and finishing the batch in flight");
            let _ = stop_tx.send(true);
            if let Some(r) = reg {
                let _ = tokio::time::timeout(Duration::from_secs(2), r).await;
            }
        },
    )
    .await?;
    tracing::info!("worker stopped");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ascent_problems::BenchmarkSpec;

    fn zdt1() -> Arc<dyn RawProblem> {
        build_problem(&ProblemSpec {
            benchmark: Some(BenchmarkSpec {
                name: "zdt1".into(),
                dim: 5,
                n_obj: 0,
            }),
            ascent: None,
            bounds: None,
        })
        .expect("zdt1")
    }

    #[test]
    fn parallel_evaluation_keeps_request_order_and_reports_bad_vectors() {
        let p = zdt1();
        let mut xs: Vec<Vec<f64>> = (0..23)
            .map(|i| vec![i as f64 / 22.0, 0.0, 0.0, 0.0, 0.0])
            .collect();
        xs[7] = vec![2.0, 0.0, 0.0, 0.0, 0.0]; // out of bounds
        let serial = evaluate_parallel(p.as_ref(), &xs, 1);
        for threads in [2, 3, 8, 64] {
            assert_eq!(
                evaluate_parallel(p.as_ref(), &xs, threads),
                serial,
                "threads {threads}"
            );
        }
        // ZDT1 with g = 1 (x[1..] = 0): f1 = x0, f2 = 1 - sqrt(x0) (Zitzler, Deb, Thiele 2000).
        match &serial[4].outcome {
            Some(pb::evaluation::Outcome::Raw(v)) => {
                let x0 = 4.0 / 22.0;
                assert_eq!(v.values[0], x0);
                assert!((v.values[1] - (1.0 - f64::sqrt(x0))).abs() < 1e-15);
            }
            other => panic!("{other:?}"),
        }
        assert!(
            matches!(&serial[7].outcome, Some(pb::evaluation::Outcome::Error(e)) if e.contains("x[0]"))
        );
    }

    #[test]
    fn backoff_doubles_to_the_cap_with_deterministic_jitter() {
        let a = "http://10.0.0.5:50061";
        for n in 1..40 {
            let d = backoff(n, a);
            let full = (BACKOFF_BASE.as_secs_f64() * 2f64.powi(n as i32 - 1))
                .min(BACKOFF_CAP.as_secs_f64());
            // Jitter factor in [0.5, 1): the delay lies in [full/2, full).
            assert!(
                d.as_secs_f64() >= 0.5 * full && d.as_secs_f64() < full,
                "n {n}: {d:?} vs {full}"
            );
            assert_eq!(d, backoff(n, a), "deterministic");
        }
        assert!(backoff(40, a) < BACKOFF_CAP);
        // Two workers restarted together do not retry in lock step.
        assert_ne!(backoff(3, a), backoff(3, "http://10.0.0.6:50061"));
    }

    #[test]
    fn problems_are_built_once_per_spec() {
        let s = EvaluatorService {
            threads: 1,
            cache: Mutex::new(HashMap::new()),
            max_dimension: 10_000,
        };
        let spec = ProblemSpec {
            benchmark: Some(BenchmarkSpec {
                name: "zdt2".into(),
                dim: 0,
                n_obj: 0,
            }),
            ascent: None,
            bounds: None,
        }
        .to_pb();
        let a = s.problem(spec.clone()).expect("build");
        let b = s.problem(spec).expect("cached");
        assert!(Arc::ptr_eq(&a, &b));
        let bad = pb::ProblemSpec {
            kind: Some(pb::problem_spec::Kind::Benchmark(pb::BenchmarkProblem {
                name: "zdt9".into(),
                dim: 0,
                n_obj: 0,
            })),
            bounds: None,
        };
        let e = s.problem(bad).err().map(|e| e.code());
        assert_eq!(e, Some(tonic::Code::InvalidArgument));
    }
}
