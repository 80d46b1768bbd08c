//! End-to-end tests of the service: a real `ascent-coordinator` and real `ascent-worker`
//! processes on loopback, driven through the generated gRPC client.
//!
//! The reference for every job result is a direct in-process run of the same algorithm, seed
//! and problem (ask → evaluate → tell, no network): the distributed job must give the same
//! front and hypervolume bit for bit, whatever the number of workers and even when a worker
//! dies mid-job. No test depends on timing.

use ascent_coordinator::algo::pareto::dominates;
use ascent_coordinator::jobs::front_hypervolume;
use ascent_coordinator::spec::JobSpec;
use ascent_e2e::{direct_run, job, run_job, start_worker, zdt1_toml, Cluster};
use ascent_proto::pb;

fn front_f(r: &pb::JobResult) -> Vec<Vec<f64>> {
    r.front.iter().map(|i| i.f.clone()).collect()
}

fn assert_non_dominated(r: &pb::JobResult) {
    assert!(!r.front.is_empty(), "empty front");
    for a in &r.front {
        for b in &r.front {
            assert!(!dominates(&b.f, &a.f), "{:?} dominates {:?}", b.f, a.f);
        }
    }
}

fn zdt1_nsga2(generations: u32, seed: u64) -> JobSpec {
    job(&zdt1_toml(
        &format!("name = \"e2e-zdt1\"\nseed = {seed}\nreference_point = [11.0, 11.0]"),
        30,
        &[("nsga2", 40)],
        "",
        generations,
    ))
}

fn zdt1_moead(generations: u32) -> JobSpec {
    job(&zdt1_toml(
        "name = \"e2e-zdt1-moead\"\nseed = 11\nreference_point = [11.0, 11.0]",
        0,
        &[("moead", 40), ("nsga2", 20)],
        "",
        generations,
    ))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn zdt1_job_matches_direct_run_exactly() {
    let cluster = Cluster::start(2, 1, &[]).await;
    let mut c = cluster.client().await;
    let spec = zdt1_nsga2(30, 5);
    let (r, events) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert_eq!(r.generations, 30);
    assert_eq!(r.evaluations, 40 * 31);
    assert_eq!(r.reference_point, vec![11.0, 11.0]);
    assert_non_dominated(&r);
    let (f, x) = direct_run(&spec);
    assert_eq!(
        front_f(&r),
        f,
        "front objectives differ from the direct run"
    );
    let rx: Vec<Vec<f64>> = r.front.iter().map(|i| i.x.clone()).collect();
    assert_eq!(rx, x);
    let hv = front_hypervolume(&f, &[11.0, 11.0]);
    assert_eq!(
        r.hypervolume.to_bits(),
        hv.to_bits(),
        "{} vs {hv}",
        r.hypervolume
    );
    // ZDT1's true front has hypervolume 120 + 2/3 against (11, 11); a run is below it.
    assert!(
        r.hypervolume > 100.0 && r.hypervolume < 120.0 + 2.0 / 3.0,
        "{}",
        r.hypervolume
    );
    // Progress: one event per generation 0..=30 plus start and end, monotone evaluations.
    let gens: Vec<u32> = events
        .iter()
        .filter(|e| e.state == pb::JobState::Running as i32 && !e.best.is_empty())
        .map(|e| e.generation)
        .collect();
    assert_eq!(gens, (0..=30).collect::<Vec<u32>>());
    assert!(events
        .windows(2)
        .all(|w| w[0].evaluations <= w[1].evaluations));
    let last = events.last().expect("events");
    assert_eq!(last.state, pb::JobState::Succeeded as i32);
    assert_eq!(last.best.len(), 2);
    assert_eq!(last.feasible, 40);
    // Raw objectives of a benchmark are its objectives.
    assert_eq!(r.raw_names, vec!["f1", "f2"]);
    assert!(r.front.iter().all(|i| i.raw == i.f));
    // Run directory.
    let dir = std::path::Path::new(&r.run_dir);
    for f in [
        "spec.toml",
        "spec.json",
        "events.jsonl",
        "result.json",
        "front.csv",
        "population-0.csv",
    ] {
        assert!(dir.join(f).is_file(), "missing {f} in {}", dir.display());
    }
    let spec_back = ascent_coordinator::spec::from_toml(
        &std::fs::read_to_string(dir.join("spec.toml")).expect("spec.toml"),
    )
    .expect("spec.toml parses");
    assert_eq!(spec_back, spec);
    let csv = std::fs::read_to_string(dir.join("front.csv")).expect("front.csv");
    assert_eq!(csv.lines().count(), r.front.len() + 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_and_two_workers_give_identical_results() {
    let spec = zdt1_moead(15);
    let one = {
        let cluster = Cluster::start(1, 1, &[]).await;
        let mut c = cluster.client().await;
        run_job(&mut c, &spec, |_| {}).await.0
    };
    let two = {
        // Small chunks so that both workers share every batch.
        let cluster = Cluster::start(2, 2, &["--chunk-size", "7"]).await;
        let mut c = cluster.client().await;
        run_job(&mut c, &spec, |_| {}).await.0
    };
    assert_eq!(one.state, pb::JobState::Succeeded as i32, "{}", one.message);
    assert_eq!(two.state, pb::JobState::Succeeded as i32, "{}", two.message);
    assert_eq!(front_f(&one), front_f(&two));
    assert_eq!(one.hypervolume.to_bits(), two.hypervolume.to_bits());
    assert_eq!(one.populations, two.populations);
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&one), f);
    // Both islands contribute to the result's populations.
    assert_eq!(one.populations.len(), 2);
    assert_non_dominated(&two);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_worker_does_not_change_the_result() {
    // 300 generations in chunks of 2 vectors (20 round trips a generation): the job runs long
    // enough that the kill at generation 5 lands mid-job. Static workers: a registered one
    // would leave the listing 10 s after the kill (its lease), racing the check below.
    let spec = zdt1_nsga2(300, 9);
    let mut cluster = Cluster::start_static_with(2, 1, &["--chunk-size", "2"]).await;
    let mut c = cluster.client().await;
    let mut victim = Some(cluster.workers.remove(0));
    let victim_url = victim.as_ref().map(|w| w.url()).unwrap_or_default();
    let (r, _) = run_job(&mut c, &spec, |ev| {
        if ev.generation >= 5 {
            if let Some(mut w) = victim.take() {
                w.kill();
            }
        }
    })
    .await;
    assert!(victim.is_none(), "the worker was not killed during the job");
    // The dead worker was tried during the job (and taken out of the pool).
    let ws = c
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers;
    let dead = ws
        .iter()
        .find(|w| w.address == victim_url)
        .expect("killed worker listed");
    assert!(dead.failures >= 1 && !dead.healthy, "{dead:?}");
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert_eq!(r.generations, 300);
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&r), f);
    assert_eq!(
        r.hypervolume.to_bits(),
        front_hypervolume(&f, &[11.0, 11.0]).to_bits()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn job_without_workers_waits_and_says_so() {
    let cluster = Cluster::start(0, 1, &[]).await;
    let mut c = cluster.client().await;
    let spec = zdt1_nsga2(3, 1);
    let url = cluster.coordinator.url();
    let mut late_worker = None;
    let (r, events) = run_job(&mut c, &spec, |ev| {
        if ev.state == pb::JobState::WaitingForWorkers as i32 && late_worker.is_none() {
            late_worker = Some(start_worker(Some(&url), 1));
        }
    })
    .await;
    let waiting = events
        .iter()
        .find(|e| e.state == pb::JobState::WaitingForWorkers as i32)
        .expect("a waiting event");
    assert!(waiting.message.contains("no worker"), "{}", waiting.message);
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&r), f);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_specs_are_invalid_argument_naming_the_field() {
    let cluster = Cluster::start(0, 1, &[]).await;
    let mut c = cluster.client().await;
    let base = zdt1_nsga2(3, 1);
    let mut cases: Vec<(JobSpec, &str)> = Vec::new();
    let mut s = base.clone();
    s.archipelago.islands[0].algorithm = "simulated-annealing".into();
    cases.push((s, "archipelago.islands[0].algorithm"));
    let mut s = base.clone();
    s.archipelago.islands[0].population = 2;
    cases.push((s, "archipelago.islands[0].population"));
    let mut s = base.clone();
    let mut b = ascent_shared::Bounds::uniform(30, 0.0, 1.0);
    b.lower[4] = 2.0;
    s.problem.bounds = Some(b.clone());
    cases.push((s, "lower[4]"));
    let mut s = base.clone();
    b.lower[4] = f64::NAN;
    s.problem.bounds = Some(b);
    cases.push((s, "lower[4]"));
    let mut s = base.clone();
    s.stages = vec![ascent_coordinator::spec::StageSpec {
        start_generation: 0,
        objectives: vec![],
        ..Default::default()
    }];
    cases.push((s, "stages[0].objectives"));
    let mut s = base.clone();
    s.stages = vec![ascent_coordinator::spec::StageSpec {
        start_generation: 0,
        objectives: vec!["f1".into(), "f2+heat".into()],
        ..Default::default()
    }];
    cases.push((s, "stages[0].objectives[1]"));
    let mut s = base.clone();
    s.stop.generations = 0;
    cases.push((s, "stop.generations"));
    let mut s = base.clone();
    s.problem.benchmark.as_mut().expect("benchmark").name = "zdt9".into();
    cases.push((s, "problem.benchmark.name"));
    for (spec, field) in cases {
        let err = c
            .submit_job(pb::SubmitJobRequest {
                spec: Some(pb::JobSpec::from(&spec)),
                ..Default::default()
            })
            .await
            .expect_err("bad spec accepted");
        assert_eq!(err.code(), tonic::Code::InvalidArgument, "{field}: {err:?}");
        assert!(
            err.message().contains(field),
            "`{}` does not name {field}",
            err.message()
        );
    }
    // A missing spec is refused too.
    let err = c
        .submit_job(pb::SubmitJobRequest {
            spec: None,
            ..Default::default()
        })
        .await
        .expect_err("missing spec accepted");
    assert_eq!(err.code(), tonic::Code::InvalidArgument);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_job_ids_are_not_found() {
    let cluster = Cluster::start(0, 1, &[]).await;
    let mut c = cluster.client().await;
    let id = || pb::JobId {
        job_id: "job-9999".into(),
    };
    assert_eq!(
        c.get_job(id()).await.expect_err("get").code(),
        tonic::Code::NotFound
    );
    assert_eq!(
        c.get_result(id()).await.expect_err("result").code(),
        tonic::Code::NotFound
    );
    assert_eq!(
        c.cancel_job(id()).await.expect_err("cancel").code(),
        tonic::Code::NotFound
    );
    assert_eq!(
        match c.watch_job(id()).await {
            Ok(_) => panic!("watch of an unknown job succeeded"),
            Err(e) => e.code(),
        },
        tonic::Code::NotFound
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelled_job_ends_cancelled() {
    // No worker: the job waits until it is cancelled.
    let cluster = Cluster::start(0, 1, &[]).await;
    let mut c = cluster.client().await;
    let spec = zdt1_nsga2(3, 1);
    let id = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(&spec)),
            ..Default::default()
        })
        .await
        .expect("submit")
        .into_inner()
        .job_id;
    let mut stream = c
        .watch_job(pb::JobId { job_id: id.clone() })
        .await
        .expect("watch")
        .into_inner();
    let mut cancelled = false;
    let mut last = None;
    while let Some(ev) = stream.message().await.expect("event") {
        if ev.state == pb::JobState::WaitingForWorkers as i32 && !cancelled {
            c.cancel_job(pb::JobId { job_id: id.clone() })
                .await
                .expect("cancel");
            cancelled = true;
        }
        last = Some(ev.state);
    }
    assert_eq!(last, Some(pb::JobState::Cancelled as i32));
    let r = c
        .get_result(pb::JobId { job_id: id.clone() })
        .await
        .expect("result")
        .into_inner();
    assert_eq!(r.state, pb::JobState::Cancelled as i32);
    let list = c
        .list_jobs(pb::ListJobsRequest {})
        .await
        .expect("list")
        .into_inner();
    assert!(list.jobs.iter().any(|j| j.job_id == id));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_sigterm_exits_cleanly_and_deregisters() {
    let mut cluster = Cluster::start(1, 1, &[]).await;
    let mut c = cluster.client().await;
    assert!(
        cluster.workers[0].terminate(),
        "worker did not exit successfully on SIGTERM"
    );
    let ws = c
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers;
    assert!(
        ws.is_empty(),
        "worker still listed after deregistering: {ws:?}"
    );
    assert!(
        cluster.coordinator.terminate(),
        "coordinator did not exit on SIGTERM"
    );
}

async fn reflection_services(url: &str) -> (Vec<String>, Vec<String>) {
    use tonic_reflection::pb::{v1, v1alpha};
    let ch = tonic::transport::Endpoint::from_shared(url.to_string())
        .expect("url")
        .connect()
        .await
        .expect("connect");
    let mut c1 = v1::server_reflection_client::ServerReflectionClient::new(ch.clone());
    let req = v1::ServerReflectionRequest {
        host: String::new(),
        message_request: Some(v1::server_reflection_request::MessageRequest::ListServices(
            String::new(),
        )),
    };
    let mut s = c1
        .server_reflection_info(tokio_stream::iter(vec![req]))
        .await
        .expect("reflection v1")
        .into_inner();
    let mut names1 = Vec::new();
    if let Some(r) = s.message().await.expect("v1 answer") {
        if let Some(v1::server_reflection_response::MessageResponse::ListServicesResponse(l)) =
            r.message_response
        {
            names1 = l.service.into_iter().map(|s| s.name).collect();
        }
    }
    let mut c2 = v1alpha::server_reflection_client::ServerReflectionClient::new(ch);
    let req = v1alpha::ServerReflectionRequest {
        host: String::new(),
        message_request: Some(
            v1alpha::server_reflection_request::MessageRequest::ListServices(String::new()),
        ),
    };
    let mut s = c2
        .server_reflection_info(tokio_stream::iter(vec![req]))
        .await
        .expect("reflection v1alpha")
        .into_inner();
    let mut names2 = Vec::new();
    if let Some(r) = s.message().await.expect("v1alpha answer") {
        if let Some(v1alpha::server_reflection_response::MessageResponse::ListServicesResponse(l)) =
            r.message_response
        {
            names2 = l.service.into_iter().map(|s| s.name).collect();
        }
    }
    (names1, names2)
}

async fn health(url: &str, service: &str) -> i32 {
    use tonic_health::pb::health_client::HealthClient;
    let ch = tonic::transport::Endpoint::from_shared(url.to_string())
        .expect("url")
        .connect()
        .await
        .expect("connect");
    let mut c = HealthClient::new(ch);
    c.check(tonic_health::pb::HealthCheckRequest {
        service: service.into(),
    })
    .await
    .expect("health check")
    .into_inner()
    .status
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_and_reflection_on_both_servers() {
    let cluster = Cluster::start(1, 1, &[]).await;
    let serving = tonic_health::pb::health_check_response::ServingStatus::Serving as i32;
    let c = cluster.coordinator.url();
    let w = cluster.workers[0].url();
    assert_eq!(health(&c, "ascent.v1.Coordinator").await, serving);
    assert_eq!(health(&w, "ascent.v1.Evaluator").await, serving);
    for (url, service) in [(c, "ascent.v1.Coordinator"), (w, "ascent.v1.Evaluator")] {
        let (v1, v1alpha) = reflection_services(&url).await;
        assert!(v1.iter().any(|s| s == service), "{url}: v1 lists {v1:?}");
        assert!(
            v1alpha.iter().any(|s| s == service),
            "{url}: v1alpha lists {v1alpha:?}"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn static_workers_from_the_command_line() {
    let cluster = Cluster::start_static(2, 1).await;
    let mut c = cluster.client().await;
    let spec = zdt1_nsga2(10, 3);
    let (r, _) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    let (f, _) = direct_run(&spec);
    assert_eq!(front_f(&r), f);
    let ws = c
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers;
    assert_eq!(ws.len(), 2);
    assert!(
        ws.iter().all(|w| w.origin == "static" && w.evaluations > 0),
        "{ws:?}"
    );
    assert_eq!(ws.iter().map(|w| w.evaluations).sum::<u64>(), 40 * 11);
}
