//! `ascent-worker`: a stateless `ascent.v1.Evaluator`. It builds each distinct problem spec once
//! (cached by its encoded bytes), evaluates a batch in parallel on `--threads` threads
//! (contiguous slices, results in request order), optionally registers with a coordinator and
//! renews its lease, and on SIGTERM/SIGINT deregisters, finishes the batch in flight and exits.

mod faults;

use ascent_coordinator::problem::{build_problem, RawProblem};
use ascent_coordinator::server::{reflection_services, shutdown_signal};
use ascent_coordinator::spec::ProblemSpec;
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use ascent_proto::pb::evaluator_server::{Evaluator, EvaluatorServer};
use clap::Parser;
use prost::Message;
use std::collections::HashMap;
use std::net::SocketAddr;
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
}

type Cache = Mutex<HashMap<Vec<u8>, Arc<dyn RawProblem>>>;

struct EvaluatorService {
    threads: usize,
    cache: Cache,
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
        let spec =
            ProblemSpec::try_from(spec).map_err(|e| Status::invalid_argument(e.to_string()))?;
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
        let p = self.problem(problem)?;
        let xs: Vec<Vec<f64>> = xs.into_iter().map(|v| v.values).collect();
        faults::before_batch(&xs);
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
}

/// Registers with the coordinator and renews the lease until `stop` fires; then deregisters.
async fn registration(
    coordinator: String,
    advertise: String,
    threads: u32,
    mut stop: tokio::sync::watch::Receiver<bool>,
) {
    let mut registered = false;
    loop {
        let client = CoordinatorClient::connect(coordinator.clone()).await;
        let mut next = Duration::from_secs(1);
        if let Ok(mut c) = client {
            let r = if registered {
                c.renew_lease(pb::RenewLeaseRequest {
                    address: advertise.clone(),
                })
                .await
                .map(|r| (r.get_ref().known, r.get_ref().lease_s))
            } else {
                c.register_worker(pb::RegisterWorkerRequest {
                    address: advertise.clone(),
                    threads,
                })
                .await
                .map(|r| (true, r.get_ref().lease_s))
            };
            match r {
                Ok((known, lease_s)) => {
                    if !registered {
                        tracing::info!(%coordinator, %advertise, "registered with the coordinator");
                    }
                    registered = known;
                    next = Duration::from_secs_f64((lease_s / 3.0).clamp(0.2, 10.0));
                    if !known {
                        next = Duration::from_millis(10);
                    }
                }
                Err(e) => {
                    tracing::warn!(%coordinator, "registration failed: {}", e.message());
                    registered = false;
                }
            }
        } else {
            registered = false;
        }
        tokio::select! {
            _ = tokio::time::sleep(next) => {}
            _ = stop.changed() => {
                if let Ok(mut c) = CoordinatorClient::connect(coordinator.clone()).await {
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
    let listener = tokio::net::TcpListener::bind(args.listen).await?;
    let addr = listener.local_addr()?;
    let advertise = args
        .advertise
        .clone()
        .unwrap_or_else(|| format!("http://{addr}"));
    tracing::info!(%addr, threads, "worker listening");
    if args.print_address {
        println!("listening on {addr}");
    }
    let service = EvaluatorService {
        threads,
        cache: Mutex::new(HashMap::new()),
    };
    let (health, health_service) = tonic_health::server::health_reporter();
    health
        .set_serving::<EvaluatorServer<EvaluatorService>>()
        .await;
    let (refl_v1, refl_v1alpha) = reflection_services()?;
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    let reg = args.coordinator.clone().map(|c| {
        tokio::spawn(registration(
            ascent_coordinator::dispatch::normalise_address(&c),
            advertise.clone(),
            threads as u32,
            stop_rx,
        ))
    });
    let server = EvaluatorServer::new(service)
        .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
        .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES);
    tonic::transport::Server::builder()
        .add_service(health_service)
        .add_service(refl_v1)
        .add_service(refl_v1alpha)
        .add_service(server)
        .serve_with_incoming_shutdown(
            tonic::transport::server::TcpIncoming::from(listener).with_nodelay(Some(true)),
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
    use ascent_coordinator::spec::BenchmarkSpec;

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
    fn problems_are_built_once_per_spec() {
        let s = EvaluatorService {
            threads: 1,
            cache: Mutex::new(HashMap::new()),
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
