//! `ascent-coordinator`: the gRPC coordinator (jobs, dispatch to workers, run directories).

use ascent_coordinator::dispatch::{DispatchOptions, WorkerPool};
use ascent_coordinator::jobs::{JobManager, ManagerOptions};
use ascent_coordinator::server::{reflection_services, shutdown_signal, CoordinatorService};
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
    /// Deadline of one chunk (s).
    #[arg(long, default_value_t = 120.0)]
    chunk_timeout_s: f64,
    /// Failed attempts (timeouts, bad answers) of one chunk before its job fails.
    #[arg(long, default_value_t = 3)]
    max_attempts: u32,
    /// Print the bound address as `listening on ADDR` on stdout (for scripts and tests).
    #[arg(long)]
    print_address: bool,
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
    std::fs::create_dir_all(&args.run_dir)?;
    let pool = WorkerPool::new();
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
        },
    );
    let (health, health_service) = tonic_health::server::health_reporter();
    health
        .set_serving::<CoordinatorServer<CoordinatorService>>()
        .await;
    let (refl_v1, refl_v1alpha) = reflection_services()?;
    let listener = tokio::net::TcpListener::bind(args.listen).await?;
    let addr = listener.local_addr()?;
    tracing::info!(%addr, run_dir = %args.run_dir.display(), workers = args.workers.len(), "coordinator listening");
    if args.print_address {
        println!("listening on {addr}");
    }
    tonic::transport::Server::builder()
        .add_service(health_service)
        .add_service(refl_v1)
        .add_service(refl_v1alpha)
        .add_service(CoordinatorService::new(manager).into_server())
        .serve_with_incoming_shutdown(
            tonic::transport::server::TcpIncoming::from(listener).with_nodelay(Some(true)),
            async {
                shutdown_signal().await;
                tracing::info!("shutting down");
            },
        )
        .await?;
    Ok(())
}
