//! `ascent dashboard`: a web view of a coordinator's jobs, run as its own process. It is a
//! gRPC client of the coordinator like the other service subcommands (same `--coordinator`,
//! token and TLS options, through [`crate::service::Conn`]) and serves server-rendered HTML
//! pages with inline SVG figures ([`crate::dashboard_html`]):
//!
//! * `/`: the jobs (ListJobs) with state, generation, evaluations and hypervolume;
//! * `/jobs/<id>`: one job (GetJob; WatchJob's replay of its events while it runs; GetResult
//!   once it has ended). A running job's page reloads itself (`<meta http-equiv="refresh">`).
//!
//! Must never: panic or stop serving on bad input or an unreachable coordinator (each becomes
//! an error page: 404 naming an unknown job id, 503 when the coordinator cannot be reached),
//! write to the coordinator (it only reads), or put unescaped text into a page.

use crate::dashboard_html::{self as html, JobView, Page};
use crate::service::Conn;
use anyhow::{Context, Result};
use ascent_net::AuthChannel as Channel;
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use axum::extract::rejection::PathRejection;
use axum::extract::{Path, State};
use axum::http::{StatusCode, Uri};
use axum::response::{Html, IntoResponse, Response};
use clap::Args;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

#[derive(Debug, Args)]
pub struct DashboardArgs {
    /// Address to serve the pages on. Loopback by default: the dashboard has no login of its
    /// own, and whoever reaches it sees the jobs with the dashboard's token.
    #[arg(long, default_value = "127.0.0.1:8088")]
    listen: String,
    /// Seconds between reloads of a running job's page (and of the job list while a job runs).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=3600))]
    refresh_s: u32,
    /// Print `listening on ADDR` on stdout once serving (for scripts and tests).
    #[arg(long)]
    print_address: bool,
    #[command(flatten)]
    conn: Conn,
}

/// Longest wait for the replay of a running job's past events (WatchJob) on one page load;
/// the page then shows what arrived, and says so.
const REPLAY_TIMEOUT: Duration = Duration::from_secs(3);

/// Longest time a page may take to make (the coordinator's answers included).
const PAGE_TIMEOUT: Duration = Duration::from_secs(30);

/// Pages of ended jobs kept (they no longer change; the best flight of an ascent job is flown
/// once per page otherwise).
const ENDED_PAGES: usize = 32;

struct Dash {
    conn: Conn,
    refresh_s: u32,
    /// The coordinator client, made on first use and again after a transport failure.
    client: tokio::sync::Mutex<Option<CoordinatorClient<Channel>>>,
    ended: Mutex<HashMap<String, Arc<String>>>,
}

/// Why a page could not be made.
enum Failure {
    /// The coordinator does not know the job.
    NotFound(String),
    /// The coordinator cannot be reached (or the connection settings are wrong).
    Unreachable(anyhow::Error),
    /// The coordinator answered with an error.
    Coordinator(tonic::Status),
    /// Rendering failed (a bug; reported, not a panic).
    Internal(String),
}

impl Dash {
    async fn client(&self) -> Result<CoordinatorClient<Channel>, Failure> {
        let mut c = self.client.lock().await;
        if let Some(c) = c.as_ref() {
            return Ok(c.clone());
        }
        let made = self.conn.connect().await.map_err(Failure::Unreachable)?;
        *c = Some(made.clone());
        Ok(made)
    }

    /// Maps an RPC error, forgetting the client after a transport failure so that the next
    /// page connects afresh.
    async fn rpc_failure(&self, s: tonic::Status, id: Option<&str>) -> Failure {
        match s.code() {
            tonic::Code::NotFound if id.is_some() => {
                Failure::NotFound(id.unwrap_or_default().to_string())
            }
            tonic::Code::Unavailable | tonic::Code::Unknown | tonic::Code::DeadlineExceeded => {
                *self.client.lock().await = None;
                Failure::Unreachable(anyhow::anyhow!("{:?}: {}", s.code(), s.message()))
            }
            _ => Failure::Coordinator(s),
        }
    }

    fn page(&self, f: Failure) -> Response {
        let url = self.conn.url();
        let (status, p) = match f {
            Failure::NotFound(id) => (
                StatusCode::NOT_FOUND,
                html::not_found_page(&format!("job {id}"), url),
            ),
            Failure::Unreachable(e) => (
                StatusCode::SERVICE_UNAVAILABLE,
                html::unreachable_page(url, &format!("{e:#}"), self.refresh_s),
            ),
            Failure::Coordinator(s) => (
                StatusCode::BAD_GATEWAY,
                html::error_page(
                    "The coordinator refused the request",
                    &format!("{:?}: {}", s.code(), s.message()),
                ),
            ),
            Failure::Internal(e) => (
                StatusCode::INTERNAL_SERVER_ERROR,
                html::error_page("The page could not be made", &e),
            ),
        };
        (status, Html(p.0)).into_response()
    }

    async fn index(&self) -> Result<Page, Failure> {
        let mut c = self.client().await?;
        let jobs = match c.list_jobs(pb::ListJobsRequest {}).await {
            Ok(r) => r.into_inner().jobs,
            Err(s) => return Err(self.rpc_failure(s, None).await),
        };
        Ok(html::index_page(self.conn.url(), &jobs, self.refresh_s))
    }

    async fn job(&self, id: &str) -> Result<Page, Failure> {
        if let Some(p) = self.ended.lock().ok().and_then(|m| m.get(id).cloned()) {
            return Ok(Page(p.as_ref().clone()));
        }
        let mut c = self.client().await?;
        let got = match c.get_job(pb::JobId { job_id: id.into() }).await {
            Ok(r) => r.into_inner(),
            Err(s) => return Err(self.rpc_failure(s, Some(id)).await),
        };
        let summary = got.summary.unwrap_or_default();
        let ended = html::is_terminal(summary.state);
        let mut view = JobView {
            summary,
            spec: got.spec,
            last: got.last_event,
            ..Default::default()
        };
        if ended {
            match c.get_result(pb::JobId { job_id: id.into() }).await {
                Ok(r) => view.result = Some(r.into_inner()),
                // Ended but its result is not stored yet: shown as a running job, not kept.
                Err(s) if s.code() == tonic::Code::FailedPrecondition => {}
                Err(s) => return Err(self.rpc_failure(s, Some(id)).await),
            }
        }
        if view.result.is_none() {
            let (events, complete) = replay(&mut c, id, view.last.as_ref()).await;
            view.events = events;
            if !complete {
                view.notes.push(format!(
                    "The replay of the job's events stopped after {} s with {} events; the \
                     history shown may miss the latest generations.",
                    REPLAY_TIMEOUT.as_secs(),
                    view.events.len()
                ));
            }
        }
        let keep = view.result.is_some();
        let url = self.conn.url().to_string();
        let refresh = self.refresh_s;
        // Figures (and an ascent job's best flight) take CPU time: off the async threads.
        let page = tokio::task::spawn_blocking(move || html::job_page(&url, &view, refresh))
            .await
            .map_err(|e| Failure::Internal(format!("rendering the job page failed: {e}")))?;
        if keep {
            if let Ok(mut m) = self.ended.lock() {
                if m.len() >= ENDED_PAGES {
                    m.clear();
                }
                m.insert(id.to_string(), Arc::new(page.0.clone()));
            }
        }
        Ok(page)
    }
}

/// The job's past events from WatchJob's replay, read until the event that GetJob gave as the
/// latest (or a later one), the end of the stream, or [`REPLAY_TIMEOUT`]; the flag says whether
/// the replay was read to that point. Errors end the replay (what arrived is kept).
async fn replay(
    c: &mut CoordinatorClient<Channel>,
    id: &str,
    last: Option<&pb::ProgressEvent>,
) -> (Vec<pb::ProgressEvent>, bool) {
    let mut events = Vec::new();
    let Some(last) = last else {
        return (events, true);
    };
    let read = async {
        let mut stream = c
            .watch_job(pb::JobId { job_id: id.into() })
            .await?
            .into_inner();
        while let Some(ev) = stream.message().await? {
            let reached = ev.generation >= last.generation && ev.evaluations >= last.evaluations;
            events.push(ev);
            if reached {
                break;
            }
        }
        Ok::<(), tonic::Status>(())
    };
    let complete = matches!(tokio::time::timeout(REPLAY_TIMEOUT, read).await, Ok(Ok(())));
    (events, complete)
}

type Shared = Arc<Dash>;

/// The page, or the error page; a coordinator that does not answer within [`PAGE_TIMEOUT`]
/// (it accepted the connection but hangs) is an error page too.
async fn respond(
    d: &Dash,
    made: impl std::future::Future<Output = Result<Page, Failure>>,
) -> Response {
    match tokio::time::timeout(PAGE_TIMEOUT, made).await {
        Ok(Ok(p)) => Html(p.0).into_response(),
        Ok(Err(f)) => d.page(f),
        Err(_) => d.page(Failure::Unreachable(anyhow::anyhow!(
            "no answer within {} s",
            PAGE_TIMEOUT.as_secs()
        ))),
    }
}

async fn index(State(d): State<Shared>) -> Response {
    respond(&d, d.index()).await
}

async fn job(State(d): State<Shared>, id: Result<Path<String>, PathRejection>) -> Response {
    match id {
        Ok(Path(id)) => respond(&d, d.job(&id)).await,
        Err(e) => {
            let p = html::error_page("Bad job address", &e.body_text());
            (StatusCode::BAD_REQUEST, Html(p.0)).into_response()
        }
    }
}

async fn not_found(State(d): State<Shared>, uri: Uri) -> Response {
    let p = html::not_found_page(&format!("page {}", uri.path()), d.conn.url());
    (StatusCode::NOT_FOUND, Html(p.0)).into_response()
}

/// Serves the dashboard until SIGINT or SIGTERM.
pub fn run_dashboard(a: DashboardArgs) -> Result<()> {
    // Bad token or TLS files are an error now, not on every page.
    a.conn.check()?;
    crate::service::runtime()?.block_on(async move {
        let listener = tokio::net::TcpListener::bind(&a.listen)
            .await
            .with_context(|| format!("cannot listen on {}", a.listen))?;
        let addr = listener.local_addr().context("listening address")?;
        if !addr.ip().is_loopback() {
            eprintln!(
                "warning: the dashboard listens on {addr}, beyond this machine; it has no login, \
                 and shows the coordinator's jobs to whoever reaches it"
            );
        }
        let dash = Arc::new(Dash {
            conn: a.conn,
            refresh_s: a.refresh_s,
            client: tokio::sync::Mutex::new(None),
            ended: Mutex::new(HashMap::new()),
        });
        // Connect now to say early if the coordinator is not there; the pages retry.
        if let Err(Failure::Unreachable(e)) = dash.client().await {
            eprintln!("warning: {e:#}; the pages will say so until it can be reached");
        }
        eprintln!(
            "dashboard of {} on http://{addr}/ (Ctrl-C stops it)",
            dash.conn.url()
        );
        if a.print_address {
            println!("listening on {addr}");
        }
        let app = axum::Router::new()
            .route("/", axum::routing::get(index))
            .route("/jobs/{id}", axum::routing::get(job))
            .fallback(not_found)
            .with_state(dash);
        axum::serve(listener, app)
            .with_graceful_shutdown(async {
                let sig = crate::local::interrupted().await;
                eprintln!("dashboard stopped by {sig}");
            })
            .await
            .context("serving the dashboard")
    })
}
