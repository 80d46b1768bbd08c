//! The `ascent.v1.Coordinator` gRPC service. The serving set-up shared with the worker (health,
//! reflection, message limits, graceful shutdown) is in `ascent-net`.

use crate::error::Error;
use crate::jobs::{is_terminal, JobManager};
use crate::spec::JobSpec;
use ascent_proto::pb;
use ascent_proto::pb::coordinator_server::{Coordinator, CoordinatorServer};
use std::collections::HashMap;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use tokio_stream::Stream;
use tonic::{Request, Response, Status};

/// Longest accepted `SubmitJobRequest.client_job_id`.
pub const MAX_CLIENT_JOB_ID_LEN: usize = 128;

/// Events buffered per WatchJob stream before the stream waits for its client (each is a
/// copy; a watcher that falls more than the job's live channel behind skips to the newest).
pub const WATCH_BUFFER_EVENTS: usize = 16;

/// A job submitted with a client job id: its spec hash ([`crate::spec::spec_hash`]) and its
/// job id.
struct ClientJob {
    spec_hash: String,
    job_id: String,
}

/// The Coordinator service.
pub struct CoordinatorService {
    manager: Arc<JobManager>,
    /// `client_job_id` -> job, for idempotent submission. The lock also makes the quota check
    /// and the submission one step, so that concurrent submissions cannot overshoot the quota.
    /// Each key is also stored in its job's run directory, and a restarted coordinator reads
    /// them back ([`JobManager::client_job_ids`]).
    submissions: Mutex<HashMap<String, ClientJob>>,
}

/// Checks a client job id: at most [`MAX_CLIENT_JOB_ID_LEN`] bytes of printable ASCII
/// without spaces (`!`..=`~`). Empty = no idempotency key.
pub fn check_client_job_id(id: &str) -> Result<(), Status> {
    if id.len() > MAX_CLIENT_JOB_ID_LEN {
        return Err(Status::invalid_argument(format!(
            "client_job_id: must be at most {MAX_CLIENT_JOB_ID_LEN} bytes, got {}",
            id.len()
        )));
    }
    if let Some((i, c)) = id.char_indices().find(|(_, c)| !c.is_ascii_graphic()) {
        return Err(Status::invalid_argument(format!(
            "client_job_id: must be printable ASCII without spaces (`!` to `~`), got {:?} at byte {i}",
            c
        )));
    }
    Ok(())
}

impl CoordinatorService {
    /// The service over `manager`, with the client job ids of the jobs it has loaded.
    pub fn new(manager: Arc<JobManager>) -> Self {
        let mut submissions = HashMap::new();
        for (key, job_id) in manager.client_job_ids() {
            let Ok(job) = manager.get(&job_id) else {
                continue;
            };
            submissions.insert(
                key,
                ClientJob {
                    spec_hash: crate::spec::spec_hash(&job.spec),
                    job_id,
                },
            );
        }
        Self {
            manager,
            submissions: Mutex::new(submissions),
        }
    }

    /// Jobs that are queued or running.
    fn active_jobs(&self) -> usize {
        self.manager
            .list()
            .iter()
            .filter(|j| !is_terminal(pb::JobState::try_from(j.state).unwrap_or_default()))
            .count()
    }

    /// The tonic server with explicit message limits (the default `--max-request-bytes` for
    /// decoding, `ascent_proto::MAX_MESSAGE_BYTES` for encoding).
    pub fn into_server(self) -> CoordinatorServer<Self> {
        CoordinatorServer::new(self)
            .max_decoding_message_size(crate::limits::MAX_REQUEST_BYTES)
            .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
    }
}

type EventStream = Pin<Box<dyn Stream<Item = Result<pb::ProgressEvent, Status>> + Send>>;

#[tonic::async_trait]
impl Coordinator for CoordinatorService {
    async fn submit_job(
        &self,
        req: Request<pb::SubmitJobRequest>,
    ) -> Result<Response<pb::SubmitJobResponse>, Status> {
        let pb::SubmitJobRequest {
            spec,
            client_job_id,
        } = req.into_inner();
        check_client_job_id(&client_job_id)?;
        let spec = spec.ok_or_else(|| {
            Error::InvalidSpec(crate::spec::SpecError {
                field: "spec".into(),
                message: "is missing".into(),
            })
        })?;
        // The wide (uint64) counts of the request are checked against the caps here, the
        // others in validation (issue #27 item 6).
        let spec =
            JobSpec::from_pb(spec, Some(self.manager.limits())).map_err(Error::InvalidSpec)?;
        // Resubmissions compare by the one spec hash (of the Rust spec's canonical JSON:
        // defaults filled in, keys sorted), so that the same job sent twice compares equal
        // whatever the protobuf encoding order.
        let spec_hash = crate::spec::spec_hash(&spec);
        let mut submissions = self
            .submissions
            .lock()
            .map_err(|_| Error::Internal("submission lock poisoned".into()))?;
        if !client_job_id.is_empty() {
            if let Some(prev) = submissions.get(&client_job_id) {
                if prev.spec_hash == spec_hash {
                    return Ok(Response::new(pb::SubmitJobResponse {
                        job_id: prev.job_id.clone(),
                    }));
                }
                return Err(Status::already_exists(format!(
                    "client_job_id: {client_job_id:?} was already used for job {} with a different spec; \
                     choose a new client_job_id or resubmit the same spec",
                    prev.job_id
                )));
            }
        }
        let cap = self.manager.limits().max_concurrent_jobs as usize;
        let active = self.active_jobs();
        if active >= cap {
            return Err(Status::resource_exhausted(format!(
                "max_concurrent_jobs: {active} jobs are queued or running, the limit is {cap} \
                 (--max-concurrent-jobs); wait for one to finish or cancel one"
            )));
        }
        let job_id = self.manager.submit_as(spec, &client_job_id)?;
        if !client_job_id.is_empty() {
            submissions.insert(
                client_job_id,
                ClientJob {
                    spec_hash,
                    job_id: job_id.clone(),
                },
            );
        }
        Ok(Response::new(pb::SubmitJobResponse { job_id }))
    }

    async fn get_job(
        &self,
        req: Request<pb::JobId>,
    ) -> Result<Response<pb::GetJobResponse>, Status> {
        let job = self.manager.get(&req.into_inner().job_id)?;
        Ok(Response::new(pb::GetJobResponse {
            summary: Some(job.summary()),
            spec: Some(pb::JobSpec::from(&job.spec)),
            last_event: job.last_event(),
        }))
    }

    type WatchJobStream = EventStream;

    async fn watch_job(&self, req: Request<pb::JobId>) -> Result<Response<EventStream>, Status> {
        let job = self.manager.get(&req.into_inner().job_id)?;
        let (history, live) = job.subscribe();
        // A small buffer per stream: each event in it is a copy (the history and the live
        // channel hold shared references), so 1,000 slow watchers cost 1,000 x 16 events.
        let (tx, rx) = tokio::sync::mpsc::channel(WATCH_BUFFER_EVENTS);
        tokio::spawn(async move {
            let mut last_gen_seen = None;
            for ev in history {
                last_gen_seen = Some(Arc::clone(&ev));
                if tx.send(Ok((*ev).clone())).await.is_err() {
                    return;
                }
            }
            if let Some(last) = &last_gen_seen {
                if is_terminal(pb::JobState::try_from(last.state).unwrap_or_default()) {
                    return;
                }
            }
            let Some(mut live) = live else { return };
            loop {
                match live.recv().await {
                    Ok(ev) => {
                        let end = is_terminal(pb::JobState::try_from(ev.state).unwrap_or_default());
                        if tx.send(Ok((*ev).clone())).await.is_err() || end {
                            return;
                        }
                    }
                    Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => continue,
                    Err(tokio::sync::broadcast::error::RecvError::Closed) => return,
                }
            }
        });
        Ok(Response::new(Box::pin(
            tokio_stream::wrappers::ReceiverStream::new(rx),
        )))
    }

    async fn get_result(&self, req: Request<pb::JobId>) -> Result<Response<pb::JobResult>, Status> {
        let job = self.manager.get(&req.into_inner().job_id)?;
        match job.result() {
            Some(r) => Ok(Response::new(r)),
            None => Err(Error::NotFinished {
                job_id: job.id.clone(),
                state: crate::rundir::state_name(job.state() as i32).into(),
            }
            .into()),
        }
    }

    async fn cancel_job(
        &self,
        req: Request<pb::JobId>,
    ) -> Result<Response<pb::CancelJobResponse>, Status> {
        let job = self.manager.get(&req.into_inner().job_id)?;
        let state = job.cancel();
        Ok(Response::new(pb::CancelJobResponse {
            state: state as i32,
        }))
    }

    async fn list_jobs(
        &self,
        _req: Request<pb::ListJobsRequest>,
    ) -> Result<Response<pb::ListJobsResponse>, Status> {
        Ok(Response::new(pb::ListJobsResponse {
            jobs: self.manager.list(),
        }))
    }

    async fn register_worker(
        &self,
        req: Request<pb::RegisterWorkerRequest>,
    ) -> Result<Response<pb::RegisterWorkerResponse>, Status> {
        let pb::RegisterWorkerRequest { address, threads } = req.into_inner();
        // Informational (ListWorkers), kept as u32: a larger value is refused, not cut.
        let threads = ascent_problems::spec::narrow(|| "threads".into(), threads, None)
            .map_err(|e| Error::InvalidRequest(e.to_string()))?;
        let lease = self
            .manager
            .pool()
            .register(&address, threads)
            .map_err(|e| Error::InvalidRequest(format!("address: {e}")))?;
        Ok(Response::new(pb::RegisterWorkerResponse {
            lease_s: lease.as_secs_f64(),
        }))
    }

    async fn renew_lease(
        &self,
        req: Request<pb::RenewLeaseRequest>,
    ) -> Result<Response<pb::RenewLeaseResponse>, Status> {
        let pb::RenewLeaseRequest { address } = req.into_inner();
        let known = self.manager.pool().renew(&address);
        Ok(Response::new(pb::RenewLeaseResponse {
            lease_s: crate::dispatch::LEASE.as_secs_f64(),
            known,
        }))
    }

    async fn deregister_worker(
        &self,
        req: Request<pb::DeregisterWorkerRequest>,
    ) -> Result<Response<pb::DeregisterWorkerResponse>, Status> {
        self.manager.pool().deregister(&req.into_inner().address);
        Ok(Response::new(pb::DeregisterWorkerResponse {}))
    }

    async fn list_workers(
        &self,
        _req: Request<pb::ListWorkersRequest>,
    ) -> Result<Response<pb::ListWorkersResponse>, Status> {
        let workers = self
            .manager
            .pool()
            .status()
            .into_iter()
            .map(|w| pb::WorkerInfo {
                address: w.address,
                threads: w.threads,
                origin: match w.origin {
                    crate::dispatch::Origin::Static => "static".into(),
                    crate::dispatch::Origin::Registered => "registered".into(),
                },
                healthy: w.healthy,
                evaluations: w.evaluations,
                failures: w.failures,
                rejected: w.rejected,
                in_flight: w.in_flight,
            })
            .collect();
        Ok(Response::new(pb::ListWorkersResponse { workers }))
    }
}
