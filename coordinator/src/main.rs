//! `ascent-coordinator`: the gRPC coordinator (jobs, dispatch to workers, run directories).

use ascent_coordinator::dispatch::{DispatchOptions, WorkerPool};
use ascent_coordinator::jobs::{JobManager, ManagerOptions};
use ascent_coordinator::server::CoordinatorService;
use ascent_net::auth::{self, AuthLayer, Tokens};
use ascent_net::{
    base_routes, client_tls, serve, shutdown_signal, spawn_plain_health, Outbound, ServerTlsArgs,
};
use ascent_proto::pb::coordinator_server::CoordinatorServer;
use clap::Parser;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// Ascent coordinator: accepts jobs, runs their islands and dispatches evaluations to workers.
#[derive(Debug, Parser)]
#[command(name = "ascent-coordinator", version, about)]
struct Args {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:50051", env = "ASCENT_LISTEN")]
    listen: SocketAddr,
    /// Directory under which every job gets its run directory.
    #[arg(long, default_value = "runs", env = "ASCENT_RUN_DIR")]
    run_dir: PathBuf,
    /// A static worker URL (repeatable), e.g. http://10.0.0.5:50061.
    #[arg(long = "worker")]
    workers: Vec<String>,
    /// Vectors per chunk (default: ceil(batch / (4 x workers))).
    #[arg(long)]
    chunk_size: Option<usize>,
    /// Least wall time between two checkpoints of a sync-mode job, s (0: at every generation
    /// boundary). A restart resumes from the last checkpoint and redoes the generations since,
    /// with the same result.
    #[arg(long, default_value_t = 1.0, env = "ASCENT_CHECKPOINT_INTERVAL_S")]
    checkpoint_interval_s: f64,
    /// Deadline of one chunk (s).
    #[arg(long, default_value_t = 120.0)]
    chunk_timeout_s: f64,
    /// Counted failures of one decision vector (alone in its chunk, while other workers answer)
    /// before it is quarantined; also the refusals of one chunk before its job fails.
    #[arg(long, default_value_t = 3)]
    max_attempts: u32,
    /// Print the bound address as `listening on ADDR` on stdout (for scripts and tests).
    #[arg(long)]
    print_address: bool,
    /// File holding the client token (SubmitJob, GetJob, WatchJob, GetResult, CancelJob,
    /// ListJobs, ListWorkers, reflection). Or the token itself in ASCENT_CLIENT_TOKEN. There is
    /// deliberately no flag that takes a token value.
    #[arg(long, value_name = "PATH", env = "ASCENT_CLIENT_TOKEN_FILE")]
    client_token_file: Option<PathBuf>,
    /// File holding the worker token (RegisterWorker, RenewLease, DeregisterWorker; also sent
    /// on the coordinator's EvaluateBatch calls to workers). Or the token in ASCENT_WORKER_TOKEN.
    #[arg(long, value_name = "PATH", env = "ASCENT_WORKER_TOKEN_FILE")]
    worker_token_file: Option<PathBuf>,
    #[command(flatten)]
    tls: ServerTlsArgs,
    /// CA certificate (PEM) that verifies workers reached at https:// URLs.
    #[arg(long, value_name = "PATH")]
    worker_tls_ca: Option<PathBuf>,
    /// Client certificate (PEM) the coordinator presents to https:// workers that require one
    /// (workers started with --tls-client-ca: mutual TLS); needs --worker-tls-key and
    /// --worker-tls-ca.
    #[arg(long, value_name = "PATH", requires = "worker_tls_key")]
    worker_tls_cert: Option<PathBuf>,
    /// Private key (PEM) of --worker-tls-cert.
    #[arg(long, value_name = "PATH", requires = "worker_tls_cert")]
    worker_tls_key: Option<PathBuf>,
    #[command(flatten)]
    limits: ascent_coordinator::limits::Limits,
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
    if !(args.chunk_timeout_s.is_finite() && args.chunk_timeout_s > 0.0) {
        anyhow::bail!(
            "--chunk-timeout-s must be > 0, got {}",
            args.chunk_timeout_s
        );
    }
    if !(args.checkpoint_interval_s.is_finite() && args.checkpoint_interval_s >= 0.0) {
        anyhow::bail!(
            "--checkpoint-interval-s must be >= 0, got {}",
            args.checkpoint_interval_s
        );
    }
    let tokens = Tokens {
        client: auth::load_token(args.client_token_file.as_deref(), "ASCENT_CLIENT_TOKEN")?,
        worker: auth::load_token(args.worker_token_file.as_deref(), "ASCENT_WORKER_TOKEN")?,
    };
    tokens.check_roles().map_err(anyhow::Error::msg)?;
    let authenticated = (tokens.client.is_some() && tokens.worker.is_some()) || args.tls.mutual();
    auth::check_bind(
        args.listen,
        authenticated,
        "both tokens (--client-token-file and --worker-token-file, or ASCENT_CLIENT_TOKEN[_FILE] \
         and ASCENT_WORKER_TOKEN[_FILE]) or mutual TLS (--tls-cert, --tls-key, --tls-client-ca)",
    )
    .map_err(anyhow::Error::msg)?;
    let transport = ascent_coordinator::transport(&args.limits)?;
    let tls = args.tls.config()?;
    let outbound = Outbound {
        token: tokens.worker.clone(),
        tls: client_tls(
            args.worker_tls_ca.as_deref(),
            args.worker_tls_cert.as_deref(),
            args.worker_tls_key.as_deref(),
        )?,
    };
    std::fs::create_dir_all(&args.run_dir)?;
    let pool = WorkerPool::with_outbound(outbound);
    for w in &args.workers {
        pool.add_static(w)?;
    }
    tokio::spawn(pool.clone().run_prober(Duration::from_millis(500)));
    let manager = JobManager::new(
        pool,
        ManagerOptions {
            run_dir: args.run_dir.clone(),
            dispatch: DispatchOptions {
                chunk_size: args.chunk_size,
                chunk_timeout: Duration::from_secs_f64(args.chunk_timeout_s),
                max_attempts: args.max_attempts.max(1),
                ..Default::default()
            },
            limits: args.limits.clone(),
            checkpoint_interval: Duration::from_secs_f64(args.checkpoint_interval_s),
        },
    );
    // Jobs of an earlier run of this coordinator: unfinished ones resume from their checkpoints,
    // finished ones keep their results.
    let resumed = manager.resume_all();
    tracing::info!(jobs = resumed.len(), "loaded jobs from the run directory");
    let (health, health_service) = tonic_health::server::health_reporter();
    health
        .set_serving::<CoordinatorServer<CoordinatorService>>()
        .await;
    let routes = base_routes(health_service.clone(), &transport)?;
    let listener = tokio::net::TcpListener::bind(args.listen).await?;
    let addr = listener.local_addr()?;
    tracing::info!(
        %addr,
        run_dir = %args.run_dir.display(),
        workers = args.workers.len(),
        tls = tls.is_some(),
        mutual_tls = args.tls.mutual(),
        client_token = tokens.client.is_some(),
        worker_token = tokens.worker.is_some(),
        "coordinator listening"
    );
    if args.print_address {
        println!("listening on {addr}");
    }
    spawn_plain_health(&args.tls, health_service, &transport, args.print_address).await?;
    let n = transport.max_message_bytes;
    let routes = routes.add_service(
        CoordinatorServer::new(CoordinatorService::new(manager))
            .max_decoding_message_size(args.limits.request_limit())
            .max_encoding_message_size(n),
    );
    serve(
        &transport,
        tls,
        AuthLayer::coordinator(tokens),
        routes,
        listener,
        async {
            shutdown_signal().await;
            tracing::info!("shutting down");
        },
    )
    .await?;
    Ok(())
}
