//! Fault-injection tests of the dispatcher (issue 7, "Faults" 1-3 and the bad-answer case of
//! "Bad input"), with a real `ascent-coordinator` and real `ascent-worker` processes on
//! loopback: workers SIGKILLed and restarted during a job, a worker SIGSTOPped past its chunk
//! deadline, poison vectors that abort every worker they reach (the worker's
//! `ASCENT_WORKER_FAULTS`), and a deliberately faulty evaluator (in this test process) whose
//! answers are malformed or late.
//!
//! The reference of every result is an in-process run of the same algorithm, seed and problem
//! (ask → evaluate → tell, no network): the distributed job must give the same front bit for
//! bit. For the poison job the reference gives the poison vectors the failed-evaluation
//! penalty (`FAILED_RAW_VALUE`), as the coordinator does for a quarantined vector with
//! `on_poison = "worst"`. Every process is killed when its handle drops (also on failure); no
//! assertion depends on timing (waits are bounded polls).

use ascent_coordinator::archipelago::{failed_outcome, run_in_process};
use ascent_coordinator::spec::JobSpec;
use ascent_e2e::{bin, direct_run, job, run_job, start_worker, zdt1_toml, Cluster, Proc};
use ascent_problems::build_problem;
use ascent_proto::pb;
use std::io::BufRead;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn front_f(r: &pb::JobResult) -> Vec<Vec<f64>> {
    r.front.iter().map(|i| i.f.clone()).collect()
}

/// ZDT1 (dimension 30), one NSGA-II island of 40; `x0_lower` > 0 raises the lower bound of x0;
/// `stages` (TOML) replaces the default objectives (and the fixed reference point).
fn zdt1_with(name: &str, generations: u32, seed: u64, x0_lower: f64, stages: &str) -> JobSpec {
    let bounds = if x0_lower > 0.0 {
        let mut lower = vec![0.0; 30];
        lower[0] = x0_lower;
        format!(
            "[problem.bounds]\nlower = {lower:?}\nupper = {:?}\n",
            vec![1.0; 30]
        )
    } else {
        String::new()
    };
    let reference = if stages.is_empty() {
        "reference_point = [11.0, 11.0]"
    } else {
        ""
    };
    job(&zdt1_toml(
        &format!("name = \"{name}\"\nseed = {seed}\n{reference}"),
        30,
        &[("nsga2", 40)],
        &format!("{bounds}\n{stages}"),
        generations,
    ))
}

fn zdt1(name: &str, generations: u32, seed: u64, x0_lower: f64) -> JobSpec {
    zdt1_with(name, generations, seed, x0_lower, "")
}

async fn workers(c: &Cluster) -> Vec<pb::WorkerInfo> {
    c.client()
        .await
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers
}

/// Polls `ListWorkers` (up to `limit`) until `ok` holds; returns the last listing.
async fn wait_workers(
    c: &Cluster,
    limit: Duration,
    ok: impl Fn(&[pb::WorkerInfo]) -> bool,
) -> Vec<pb::WorkerInfo> {
    let t0 = Instant::now();
    loop {
        let ws = workers(c).await;
        if ok(&ws) || t0.elapsed() > limit {
            return ws;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

fn signal(p: &Proc, sig: &str) {
    let st = Command::new("kill")
        .args([sig, &p.child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(st.success(), "kill {sig}");
}

/// A worker registering with `coordinator`, with `ASCENT_WORKER_FAULTS = faults`.
fn faulty_worker(coordinator: &str, faults: &str) -> Proc {
    let mut child = Command::new(bin("ascent-worker"))
        .args([
            "--listen",
            "127.0.0.1:0",
            "--threads",
            "1",
            "--coordinator",
            coordinator,
            "--print-address",
        ])
        .env("ASCENT_WORKER_FAULTS", faults)
        .env("RUST_LOG", "error")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start ascent-worker");
    let out = child.stdout.take().expect("stdout");
    let mut line = String::new();
    std::io::BufReader::new(out)
        .read_line(&mut line)
        .expect("read address");
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("worker printed `{line}`"))
        .to_string();
    Proc { child, addr }
}

/// `direct_run` (tests/src/lib.rs) for a single-stage job in which the vectors for which
/// `poison` holds get the failed-evaluation penalty. Returns the front's objective vectors and
/// every poison vector met, in order.
fn reference_with_poison(
    spec: &JobSpec,
    poison: impl Fn(&[f64]) -> bool,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let valid = spec.validate().expect("valid spec");
    let problem = build_problem(&spec.problem).expect("problem");
    let n_raw = valid.info.raw_names.len();
    let mut poisoned = vec![];
    let mut eval = |xs: &[Vec<f64>]| -> Vec<(Vec<f64>, bool)> {
        xs.iter()
            .map(|x| {
                if poison(x) {
                    poisoned.push(x.clone());
                    return failed_outcome(n_raw);
                }
                match problem.evaluate(x) {
                    Ok(e) => (e.raw, e.feasible),
                    Err(_) => failed_outcome(n_raw),
                }
            })
            .collect()
    };
    let front = run_in_process(valid.plan(), &mut eval)
        .expect("in-process run")
        .front();
    (front.iter().map(|(_, i)| i.f.clone()).collect(), poisoned)
}

/// Faults 1: one of two workers is SIGKILLed every 30 generations (alternating) and restarted;
/// the job gives the clean run's front bit for bit, nothing is quarantined, nothing stays in
/// flight, and the dead workers' leases expire.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn repeated_sigkill_of_workers_gives_the_clean_result() {
    let spec = zdt1("faults-kill", 300, 21, 0.0);
    let mut cluster = Cluster::start(2, 1, &["--chunk-size", "2"]).await;
    let url = cluster.coordinator.url();
    let mut c = cluster.client().await;
    let mut live = std::mem::take(&mut cluster.workers);
    let mut kills = 0usize;
    let (r, _) = run_job(&mut c, &spec, |ev| {
        let g = ev.generation as usize;
        if g >= 30 * (kills + 1) && g < 300 {
            let i = kills % 2;
            live[i].kill();
            live[i] = start_worker(Some(&url), 1);
            kills += 1;
        }
    })
    .await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert!(kills >= 8, "only {kills} kills during the job");
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&r), f, "front differs from the clean run");
    let d = r.dispatch.expect("dispatch stats");
    assert!(d.retries >= 1, "{d:?}");
    assert_eq!(d.quarantined, 0, "{d:?}");
    assert!(r.quarantined.is_empty(), "{:?}", r.quarantined);
    // Nothing in flight, and only the two live workers are left once the leases expire (10 s).
    let live_urls: Vec<String> = live.iter().map(|w| w.url()).collect();
    let ws = wait_workers(&cluster, Duration::from_secs(25), |ws| {
        ws.iter().all(|w| w.in_flight == 0)
            && ws.len() == 2
            && ws.iter().all(|w| live_urls.contains(&w.address))
    })
    .await;
    assert!(ws.iter().all(|w| w.in_flight == 0), "{ws:?}");
    let mut listed: Vec<&str> = ws.iter().map(|w| w.address.as_str()).collect();
    listed.sort_unstable();
    let mut expected: Vec<&str> = live_urls.iter().map(|s| s.as_str()).collect();
    expected.sort_unstable();
    assert_eq!(listed, expected, "dead workers still listed: {ws:?}");
}

/// Faults 2: a worker SIGSTOPped for 3 s with a chunk deadline of 2 s: the chunk is
/// reassigned, the job records the timeout and the retry and gives the clean result; after
/// SIGCONT the late answer is discarded and counted against the worker, which is re-admitted.
/// Margins: a chunk in flight at the SIGSTOP was sent at most 2 s before it, so it times out
/// while the worker is stopped (at least 1 s before the SIGCONT), and its RPC stays open until
/// 4 x 2 s after the send (at least 5 s after the SIGSTOP), so the answer after the SIGCONT has
/// at least 2 s to arrive and be counted as late.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stopped_worker_times_out_and_its_late_answer_is_discarded() {
    let spec = zdt1("faults-stop", 200, 22, 0.0);
    let cluster = Cluster::start(2, 1, &["--chunk-size", "2", "--chunk-timeout-s", "2"]).await;
    let mut c = cluster.client().await;
    let victim = &cluster.workers[0];
    let victim_url = victim.url();
    let pid = victim.child.id().to_string();
    let mut resumer = None;
    let (r, _) = run_job(&mut c, &spec, |ev| {
        if ev.generation >= 5 && resumer.is_none() {
            signal(victim, "-STOP");
            let pid = pid.clone();
            resumer = Some(std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(3000));
                let _ = Command::new("kill").args(["-CONT", &pid]).status();
            }));
        }
    })
    .await;
    if let Some(h) = resumer.take() {
        let _ = h.join();
    }
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&r), f, "front differs from the clean run");
    let d = r.dispatch.expect("dispatch stats");
    assert!(d.timeouts >= 1 && d.retries >= 1, "{d:?}");
    assert_eq!(d.quarantined, 0, "{d:?}");
    // The late answer arrives after SIGCONT (before the late limit, 4 x the deadline).
    let ws = wait_workers(&cluster, Duration::from_secs(15), |ws| {
        ws.iter()
            .any(|w| w.address == victim_url && w.rejected >= 1 && w.healthy)
            && ws.iter().all(|w| w.in_flight == 0)
    })
    .await;
    let v = ws
        .iter()
        .find(|w| w.address == victim_url)
        .expect("stopped worker listed");
    assert!(v.rejected >= 1, "late answer not counted: {v:?}");
    assert!(v.failures >= 1, "timeout not counted as a failure: {v:?}");
    assert!(v.healthy, "not re-admitted after SIGCONT: {v:?}");
    assert!(ws.iter().all(|w| w.in_flight == 0), "{ws:?}");
}

/// Faults 3: workers abort on any batch holding a vector with x0 < 0.05 (restarted when they
/// die). The job minimises f2 and f1 + 2 f2 of ZDT1 (both decrease with x0, so the poison
/// region is left after a few generations and the poison vectors are few). It completes with
/// every such vector quarantined after 3 attempts and given the worst fitness (its front equals
/// the reference run with those vectors penalised); a job running at the same time whose
/// vectors are all healthy (x0 >= 0.5) gives its clean result.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn poison_vectors_are_quarantined_and_other_jobs_are_unaffected() {
    const T: f64 = 0.05;
    let faults = format!("abort-if-x0-below={T}");
    let poison_spec = zdt1_with(
        "faults-poison",
        20,
        3,
        0.0,
        "[[stages]]\nstart_generation = 0\nobjectives = [\"f2\", \"f1+2*f2\"]",
    );
    let clean_spec = zdt1("faults-clean", 20, 4, 0.5);
    let (poison_f, poisoned) = reference_with_poison(&poison_spec, |x| x[0] < T);
    assert!(
        (1..=12).contains(&poisoned.len()),
        "test setup: {} poison vectors in the reference run",
        poisoned.len()
    );
    let cluster = Cluster::start(0, 1, &["--chunk-size", "4"]).await;
    let url = cluster.coordinator.url();
    let pool = Arc::new(Mutex::new(
        (0..2)
            .map(|_| faulty_worker(&url, &faults))
            .collect::<Vec<_>>(),
    ));
    cluster.wait_for_workers(2).await;
    // Restart workers when they die.
    let stop = Arc::new(AtomicBool::new(false));
    let restarts = Arc::new(AtomicUsize::new(0));
    let keeper = {
        let (pool, stop, restarts, url, faults) = (
            pool.clone(),
            stop.clone(),
            restarts.clone(),
            url.clone(),
            faults.clone(),
        );
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                {
                    let mut ws = pool.lock().unwrap_or_else(|p| p.into_inner());
                    for w in ws.iter_mut() {
                        if matches!(w.child.try_wait(), Ok(Some(_))) {
                            *w = faulty_worker(&url, &faults);
                            restarts.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        })
    };
    let mut c1 = cluster.client().await;
    let mut c2 = cluster.client().await;
    let ((rp, _), (rc, _)) = tokio::join!(
        run_job(&mut c1, &poison_spec, |_| {}),
        run_job(&mut c2, &clean_spec, |_| {})
    );
    stop.store(true, Ordering::Relaxed);
    let _ = keeper.join();
    // The job without poison vectors: its clean result.
    assert_eq!(rc.state, pb::JobState::Succeeded as i32, "{}", rc.message);
    assert_eq!(front_f(&rc), direct_run(&clean_spec).0);
    let dc = rc.dispatch.expect("dispatch stats");
    assert_eq!(dc.quarantined, 0, "{dc:?}");
    // The poison job: completed, every poison vector quarantined with 3 attempts.
    assert_eq!(rp.state, pb::JobState::Succeeded as i32, "{}", rp.message);
    let dp = rp.dispatch.expect("dispatch stats");
    assert_eq!(dp.quarantined as usize, poisoned.len(), "{dp:?}");
    assert!(
        restarts.load(Ordering::Relaxed) >= poisoned.len(),
        "workers restarted {} times for {} poison vectors",
        restarts.load(Ordering::Relaxed),
        poisoned.len()
    );
    let mut got: Vec<Vec<u64>> = rp
        .quarantined
        .iter()
        .map(|q| {
            assert_eq!(q.attempts, 3, "{q:?}");
            assert!(!q.reason.is_empty(), "{q:?}");
            q.x.iter().map(|v| v.to_bits()).collect()
        })
        .collect();
    let mut want: Vec<Vec<u64>> = poisoned
        .iter()
        .map(|x| x.iter().map(|v| v.to_bits()).collect())
        .collect();
    got.sort_unstable();
    want.sort_unstable();
    assert_eq!(
        got, want,
        "quarantined vectors differ from the poison vectors"
    );
    // Worst fitness: the front equals the reference run with the poison vectors penalised.
    assert_eq!(front_f(&rp), poison_f, "front differs from the reference");
}

/// How the faulty evaluator answers its n-th (non-probe) call.
#[derive(Debug, Clone, Copy)]
enum Answer {
    Good,
    /// After 2 s (past the 1 s deadline), a well-formed answer with wrong values (raw + 1):
    /// used, it would change the result.
    Stale,
    MissingOutcome,
    WrongCount,
    WrongLength,
    NaN,
}

// The stale answer comes last: a timed-out worker is out of the pool until the prober sees it
// answer again, so the malformed answers are served first.
const PLAN: [Answer; 9] = [
    Answer::MissingOutcome,
    Answer::Good,
    Answer::WrongCount,
    Answer::Good,
    Answer::WrongLength,
    Answer::Good,
    Answer::NaN,
    Answer::Good,
    Answer::Stale,
];

/// An evaluator answering by [`PLAN`], then with wrong counts.
struct Faulty {
    calls: AtomicUsize,
}

#[tonic::async_trait]
impl pb::evaluator_server::Evaluator for Faulty {
    async fn evaluate_batch(
        &self,
        req: tonic::Request<pb::EvaluateBatchRequest>,
    ) -> Result<tonic::Response<pb::EvaluateBatchResponse>, tonic::Status> {
        let r = req.into_inner();
        if r.xs.is_empty() {
            return Ok(tonic::Response::new(pb::EvaluateBatchResponse::default()));
        }
        let spec = r
            .problem
            .ok_or_else(|| tonic::Status::invalid_argument("problem: is missing"))
            .and_then(|p| {
                ascent_problems::ProblemSpec::try_from(p)
                    .map_err(|e| tonic::Status::invalid_argument(e.to_string()))
            })?;
        let p = build_problem(&spec).map_err(|e| tonic::Status::invalid_argument(e.to_string()))?;
        let mut results: Vec<pb::Evaluation> =
            r.xs.iter()
                .map(|x| match p.evaluate(&x.values) {
                    Ok(e) => pb::Evaluation {
                        outcome: Some(pb::evaluation::Outcome::Raw(pb::Vector { values: e.raw })),
                        feasible: e.feasible,
                    },
                    Err(e) => pb::Evaluation {
                        outcome: Some(pb::evaluation::Outcome::Error(e.to_string())),
                        feasible: false,
                    },
                })
                .collect();
        let n = self.calls.fetch_add(1, Ordering::Relaxed);
        match PLAN.get(n).copied().unwrap_or(Answer::WrongCount) {
            Answer::Good => {}
            Answer::Stale => {
                tokio::time::sleep(Duration::from_secs(2)).await;
                for e in results.iter_mut() {
                    if let Some(pb::evaluation::Outcome::Raw(v)) = e.outcome.as_mut() {
                        v.values.iter_mut().for_each(|f| *f += 1.0);
                    }
                }
            }
            Answer::MissingOutcome => results[0].outcome = None,
            Answer::WrongCount => {
                results.pop();
            }
            Answer::WrongLength => {
                if let Some(pb::evaluation::Outcome::Raw(v)) = results[0].outcome.as_mut() {
                    v.values.push(0.5);
                }
            }
            Answer::NaN => {
                if let Some(pb::evaluation::Outcome::Raw(v)) = results[0].outcome.as_mut() {
                    if let Some(f) = v.values.last_mut() {
                        *f = f64::NAN;
                    }
                }
            }
        }
        Ok(tonic::Response::new(pb::EvaluateBatchResponse {
            results,
            ..Default::default()
        }))
    }

    async fn describe_problem(
        &self,
        _req: tonic::Request<pb::DescribeProblemRequest>,
    ) -> Result<tonic::Response<pb::ProblemDescription>, tonic::Status> {
        Err(tonic::Status::unimplemented(
            "the faulty evaluator describes no problem",
        ))
    }
}

/// Bad input "a worker result with the wrong length, NaN, or a stale lease": a faulty
/// evaluator (a static worker) answers late with wrong values, without an outcome, with the
/// wrong number of results, a raw vector of the wrong length and a NaN; every such answer is
/// rejected and counted against it, it is taken out of rotation after 3 bad answers in a row,
/// and the job gives the clean result.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_and_stale_answers_are_rejected_and_counted_against_the_worker() {
    let faulty = Arc::new(Faulty {
        calls: AtomicUsize::new(0),
    });
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("bind");
    let faulty_url = format!("http://{}", listener.local_addr().expect("addr"));
    let server = tokio::spawn({
        let svc = pb::evaluator_server::EvaluatorServer::from_arc(faulty.clone());
        async move {
            let _ = tonic::transport::Server::builder()
                .add_service(svc)
                .serve_with_incoming(tokio_stream::wrappers::TcpListenerStream::new(listener))
                .await;
        }
    });
    // Long enough (a few seconds) for the faulty worker to come back after its stale answer.
    let spec = zdt1("faults-bad-answers", 800, 23, 0.0);
    let cluster = Cluster::start(
        1,
        1,
        &[
            "--worker",
            &faulty_url,
            "--chunk-size",
            "2",
            "--chunk-timeout-s",
            "1",
        ],
    )
    .await;
    cluster.wait_for_workers(2).await;
    let mut c = cluster.client().await;
    let (r, _) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&r), f, "front differs from the clean run");
    assert!(
        faulty.calls.load(Ordering::Relaxed) >= PLAN.len(),
        "the faulty evaluator got only {} calls",
        faulty.calls.load(Ordering::Relaxed)
    );
    let d = r.dispatch.expect("dispatch stats");
    // Missing outcome, wrong count, wrong length, NaN, then 2 more (3 in a row: out of rotation).
    assert!(d.bad_answers >= 5, "{d:?}");
    assert!(d.timeouts >= 1 && d.retries >= 6, "{d:?}");
    assert_eq!(d.quarantined, 0, "{d:?}");
    let ws = wait_workers(&cluster, Duration::from_secs(10), |ws| {
        ws.iter()
            .any(|w| w.address == faulty_url && w.rejected >= 7)
            && ws.iter().all(|w| w.in_flight == 0)
    })
    .await;
    let w = ws
        .iter()
        .find(|w| w.address == faulty_url)
        .expect("faulty worker listed");
    // 6 bad answers and the stale one.
    assert!(w.rejected >= 7, "{w:?}");
    assert!(
        !w.healthy,
        "a worker with bad answers in a row stays in rotation: {w:?}"
    );
    assert!(ws.iter().all(|w| w.in_flight == 0), "{ws:?}");
    server.abort();
}
