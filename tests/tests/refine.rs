//! End-to-end tests of the local refinement after the global stages (`[refine]`, docs/jobs.md)
//! with a real coordinator and real worker processes: a g06 job (NSGA-II on the objective f
//! and the total violation v, then a feasibility-first pattern search from the best front
//! members) gives the same result bit for bit with one worker and with two, its polls reach
//! the workers as one batch per iteration, its progress events carry the refinement, and its
//! result's refinement section holds the start and refined points; a coordinator killed in
//! the middle of the refinement resumes it from its checkpoint bit for bit.

use ascent_coordinator::jobs::is_terminal;
use ascent_e2e::{connect, job, result_hash, run_job, strings, temp_dir, Cluster, Proc};
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use ascent_shared::benchmarks::G06_F_STAR;
use std::time::{Duration, Instant};
use tonic::transport::Channel;

/// The g06 job of these tests: two NSGA-II islands of 20 on (f, v) for `generations`, then
/// `[refine]` with `starts` searches and `evaluations` in all.
pub fn g06_refine_toml(generations: u32, evaluations: u64, starts: u32) -> String {
    format!(
        r#"
        name = "e2e-refine-g06"
        seed = 2718
        [problem.benchmark]
        name = "g06"
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 20
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 20
        [archipelago]
        topology = "ring"
        migration = {{ interval = 5, migrants = 2 }}
        [stop]
        generations = {generations}
        [refine]
        evaluations = {evaluations}
        starts = {starts}
        objective = 0
        constraint = 1
        "#
    )
}

/// The refinement section as bits (every float of every point).
fn refinement_bits(r: &pb::JobResult) -> Vec<u64> {
    let rf = r.refinement.as_ref().expect("refinement section");
    let mut v = vec![rf.evaluations, rf.budget, rf.iterations, u64::from(rf.best)];
    for p in &rf.points {
        v.push(u64::from(p.island));
        for part in [&p.start_x, &p.start_raw, &p.x, &p.raw, &p.f] {
            v.extend(part.iter().map(|x| x.to_bits()));
        }
        v.extend([
            p.objective.to_bits(),
            p.constraint.to_bits(),
            p.step.to_bits(),
        ]);
        v.extend([p.evaluations, p.iterations, p.improvements]);
    }
    v
}

/// One worker and two workers (static, one thread each) give the same result bit for bit,
/// refinement included; the refinement (the default `rotating-search`) reaches g06's optimum
/// f* = -6961.81387558015 (Floudas and Pardalos 1987; CEC 2006 problem g06, Liang et al.
/// 2006) within 0.01 with v = 0, within its budget, and its points are feasible.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn refine_g06_same_result_on_one_and_two_workers() {
    let spec = job(&g06_refine_toml(30, 10_000, 2));
    // The shipped example is this job.
    let example = job(&std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/jobs/g06-refine.toml"),
    )
    .expect("examples/jobs/g06-refine.toml"));
    let mut named = example.clone();
    named.name = spec.name.clone();
    assert_eq!(named, spec, "examples/jobs/g06-refine.toml");
    let mut results = Vec::new();
    for n in [1, 2] {
        let cluster = Cluster::start_static(n, 1).await;
        let mut c = cluster.client().await;
        let t0 = Instant::now();
        let (r, events) = run_job(&mut c, &spec, |_| {}).await;
        let wall = t0.elapsed().as_secs_f64();
        assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
        let rf = r.refinement.clone().expect("refinement section");
        let best = &rf.points[rf.best as usize];
        eprintln!(
            "{n} worker(s): {wall:.2} s wall; refinement {} iterations, {} of {} evaluations; best f {:.6} (from {:.6}), error {:.3e}, v {:e}, x {:?}; job {} evaluations",
            rf.iterations,
            rf.evaluations,
            rf.budget,
            best.objective,
            best.start_objective,
            best.objective - G06_F_STAR,
            best.constraint,
            best.x,
            r.evaluations
        );
        assert_eq!(rf.algorithm, "rotating-search", "the default");
        assert_eq!((rf.objective.as_str(), rf.constraint.as_str()), ("f", "v"));
        assert_eq!(rf.points.len(), 2);
        assert!(rf.evaluations <= 10_000 && rf.evaluations > 0);
        assert_eq!(
            rf.points.iter().map(|p| p.evaluations).sum::<u64>(),
            rf.evaluations
        );
        // The global stages: 2 islands x 20 x (30 generations + the initial population).
        assert_eq!(r.evaluations, 2 * 20 * 31 + rf.evaluations);
        for p in &rf.points {
            assert!(p.feasible && p.problem_feasible, "{p:?}");
            assert!(p.objective <= p.start_objective, "{p:?}");
            assert!(p.stopped == "mesh" || p.stopped == "budget", "{p:?}");
            assert_eq!(p.f, vec![p.objective, p.constraint]);
        }
        assert_eq!(best.constraint, 0.0);
        assert!((best.objective - G06_F_STAR).abs() < 0.01, "{best:?}");
        // Progress: events with the refinement, iterations counting up, the final one last.
        let prog: Vec<&pb::RefinementProgress> = events
            .iter()
            .filter_map(|e| e.refinement.as_ref())
            .collect();
        assert!(prog.len() as u64 >= rf.iterations, "{} events", prog.len());
        assert!(prog.windows(2).all(|w| w[0].iteration <= w[1].iteration));
        let last = prog.last().unwrap();
        assert_eq!(
            (last.iteration, last.evaluations),
            (rf.iterations, rf.evaluations)
        );
        assert!(events.iter().any(|e| e
            .message
            .starts_with("refinement: rotating-search from the 2 best")));
        assert!(r.message.contains("refinement:"), "{}", r.message);
        // result.json and events.jsonl carry the refinement.
        let dir = cluster.run_dir.join(&r.job_id);
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("result.json")).expect("result.json"),
        )
        .expect("result.json parses");
        let jr = &json["refinement"];
        assert_eq!(jr["evaluations"], serde_json::json!(rf.evaluations));
        assert_eq!(jr["points"].as_array().map(|a| a.len()), Some(2));
        assert_eq!(
            jr["points"][rf.best as usize]["refined"]["objective"].as_f64(),
            Some(best.objective)
        );
        assert_eq!(
            jr["points"][rf.best as usize]["start"]["x"],
            serde_json::json!(best.start_x)
        );
        let events = std::fs::read_to_string(dir.join("events.jsonl")).expect("events.jsonl");
        let last_refine = events
            .lines()
            .rev()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .find(|e| !e["refinement"].is_null())
            .expect("an events.jsonl line with the refinement");
        assert_eq!(
            last_refine["refinement"]["iteration"],
            serde_json::json!(rf.iterations)
        );
        results.push(r);
    }
    assert_eq!(
        refinement_bits(&results[0]),
        refinement_bits(&results[1]),
        "refinement"
    );
    assert_eq!(
        result_hash(&results[0]),
        result_hash(&results[1]),
        "whole result"
    );
    // The same refinement computed in process (no network): the same points, bit for bit.
    let (_, local) =
        ascent_coordinator::archipelago::run_and_refine_in_process(&spec).expect("in process");
    let local = local.expect("a refinement");
    let rf = results[0].refinement.as_ref().unwrap();
    assert_eq!(local.searches().len(), rf.points.len());
    for (s, p) in local.searches().iter().zip(&rf.points) {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&s.start.x), bits(&p.start_x));
        assert_eq!(bits(&s.centre.x), bits(&p.x));
        assert_eq!(bits(&s.centre.raw), bits(&p.raw));
        assert_eq!((s.evaluations, s.iterations), (p.evaluations, p.iterations));
    }
    assert_eq!(local.state().evaluations, rf.evaluations);
}

/// A worker of one thread that takes 5 ms longer per batch (`ASCENT_WORKER_FAULTS=delay-ms=5`),
/// so that a refinement lasts long enough to kill the coordinator in the middle of it.
fn slow_worker() -> Proc {
    Proc::spawn_with(
        "ascent-worker",
        &strings(&["--listen", "127.0.0.1:0", "--threads", "1"]),
        &[("ASCENT_WORKER_FAULTS", "delay-ms=5")],
        1,
    )
    .0
}

/// A coordinator on `listen` with static workers, checkpointing at every boundary.
fn coordinator(listen: &str, run_dir: &std::path::Path, workers: &[Proc]) -> Proc {
    let mut args = strings(&["--listen", listen, "--checkpoint-interval-s", "0"]);
    args.push("--run-dir".into());
    args.push(run_dir.display().to_string());
    for w in workers {
        args.push("--worker".into());
        args.push(w.url());
    }
    Proc::spawn("ascent-coordinator", &args)
}

async fn wait_for_workers(c: &mut CoordinatorClient<Channel>, n: usize) {
    let t0 = Instant::now();
    loop {
        let ws = c
            .list_workers(pb::ListWorkersRequest {})
            .await
            .expect("list workers")
            .into_inner()
            .workers;
        if ws.iter().filter(|w| w.healthy).count() >= n {
            return;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "workers: {ws:?}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

fn signal_all(procs: &[Proc], sig: &str) {
    for p in procs {
        let st = std::process::Command::new("kill")
            .args([sig, &p.child.id().to_string()])
            .status()
            .expect("run kill");
        assert!(st.success(), "kill {sig}");
    }
}

/// Follows a job's events until `stop(event)` or the end of the stream (bounded: 120 s).
async fn watch_until(
    c: &mut CoordinatorClient<Channel>,
    id: &str,
    mut stop: impl FnMut(&pb::ProgressEvent) -> bool,
) -> Vec<pb::ProgressEvent> {
    let mut stream = c
        .watch_job(pb::JobId { job_id: id.into() })
        .await
        .expect("watch")
        .into_inner();
    let mut events = Vec::new();
    while let Some(ev) = tokio::time::timeout(Duration::from_secs(120), stream.message())
        .await
        .expect("event within 120 s")
        .expect("event")
    {
        let done = stop(&ev);
        events.push(ev);
        if done {
            break;
        }
    }
    events
}

/// A coordinator killed (SIGKILL) in the middle of the refinement and started again on the
/// same address and run directory resumes the job from the checkpoint of a refinement
/// iteration, and its result equals an uninterrupted run's bit for bit (refinement section,
/// populations, front, evaluations: [`result_hash`]).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_coordinator_resumes_refinement_bit_for_bit() {
    let spec = job(&g06_refine_toml(30, 10_000, 2));
    let run_dir = temp_dir("refine-restart");
    let workers = vec![slow_worker(), slow_worker()];
    let mut coord = coordinator("127.0.0.1:0", &run_dir, &workers);
    let mut c = connect(&coord.url()).await;
    wait_for_workers(&mut c, 2).await;
    let (clean, _) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(
        clean.state,
        pb::JobState::Succeeded as i32,
        "{}",
        clean.message
    );
    let clean_rf = clean.refinement.as_ref().expect("refinement");
    assert!(clean_rf.iterations > 200, "{clean_rf:?}");
    let id = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(&spec)),
            ..Default::default()
        })
        .await
        .expect("submit")
        .into_inner()
        .job_id;
    let kill_at = 60;
    watch_until(&mut c, &id, |e| {
        e.refinement
            .as_ref()
            .is_some_and(|p| p.iteration >= kill_at)
    })
    .await;
    // Pause the workers so that the job cannot end between the check and the kill.
    signal_all(&workers, "-STOP");
    let summary = c
        .get_job(pb::JobId { job_id: id.clone() })
        .await
        .expect("get job")
        .into_inner()
        .summary
        .expect("summary");
    let addr = coord.addr.clone();
    coord.kill();
    signal_all(&workers, "-CONT");
    assert!(
        !is_terminal(pb::JobState::try_from(summary.state).unwrap_or_default()),
        "the job ended before the kill: make the refinement longer"
    );
    let t0 = Instant::now();
    while std::net::TcpListener::bind(&addr).is_err() && t0.elapsed() < Duration::from_secs(10) {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let coord = coordinator(&addr, &run_dir, &workers);
    assert_eq!(coord.addr, addr);
    let mut c = connect(&coord.url()).await;
    wait_for_workers(&mut c, 2).await;
    let events = watch_until(&mut c, &id, |_| false).await;
    let resumed = c
        .get_result(pb::JobId { job_id: id })
        .await
        .expect("result")
        .into_inner();
    assert_eq!(
        resumed.state,
        pb::JobState::Succeeded as i32,
        "{}",
        resumed.message
    );
    assert_eq!(resumed.restarts, 1, "{}", resumed.message);
    let resume = events
        .iter()
        .find(|e| {
            e.message
                .contains("resumed from the checkpoint of generation")
        })
        .expect("a resume event");
    eprintln!("{}", resume.message);
    assert!(
        resume.message.contains("refinement iteration"),
        "resumed from a generation, not from the refinement: {}",
        resume.message
    );
    assert_eq!(resumed.resumed_from_generation, 30);
    assert_eq!(refinement_bits(&resumed), refinement_bits(&clean));
    assert_eq!(result_hash(&resumed), result_hash(&clean), "whole result");
    drop(coord);
    let _ = std::fs::remove_dir_all(&run_dir);
}
