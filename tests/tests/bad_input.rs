//! End-to-end tests of bad input (issue 7, "Bad input"): a real `ascent-coordinator` (and, where
//! a job must run, real `ascent-worker` processes) on loopback, driven through the generated
//! gRPC client. Every refusal is checked for its gRPC code and for a message that starts with
//! the offending field (`field: ...`), and the coordinator keeps serving afterwards: a valid job
//! submitted after the refusals is accepted, and in
//! `service_keeps_serving_after_every_refusal` runs to completion on the same workers.
//!
//! The caps are the documented defaults of `Limits` (spec/src/limits.rs) unless a test
//! starts the coordinator with a flag. No test depends on timing; each is bounded by a timeout
//! and its processes are killed on drop.

use ascent_coordinator::spec::{JobSpec, Topology};
use ascent_e2e::{job, run_job, start_worker, zdt1_toml, Cluster};
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use std::future::Future;
use std::time::Duration;
use tonic::transport::Channel;
use tonic::Code;

/// Upper bound of every test once the binaries are built (a hang fails instead of blocking CI).
const TEST_TIMEOUT: Duration = Duration::from_secs(120);

async fn bounded<F: Future<Output = ()>>(f: F) {
    // Building the binaries (once per test process) is not part of the bound.
    ascent_e2e::binaries();
    tokio::time::timeout(TEST_TIMEOUT, f)
        .await
        .expect("test did not finish within its time bound");
}

/// A small valid job: ZDT1 (30 variables), one NSGA-II island of 24, 5 generations.
fn valid() -> JobSpec {
    job(&zdt1_toml(
        "name = \"bad-input-valid\"\nseed = 42\nreference_point = [11.0, 11.0]",
        0,
        &[("nsga2", 24)],
        "",
        5,
    ))
}

/// The same job with two islands on a ring (for the migration cases).
fn two_island_ring() -> JobSpec {
    let mut s = valid();
    s.archipelago.islands.push(s.archipelago.islands[0].clone());
    s.archipelago.topology = Topology::Ring;
    s.archipelago.migration.interval = 2;
    s.archipelago.migration.migrants = 2;
    s
}

fn with_bounds(lower: Vec<f64>, upper: Vec<f64>) -> JobSpec {
    let mut s = valid();
    s.problem.bounds = Some(ascent_shared::Bounds { lower, upper });
    s
}

/// A bad-spec case: its name, the spec, the field its refusal must name, and a fragment of the
/// expected message.
struct Case {
    name: &'static str,
    spec: pb::JobSpec,
    field: &'static str,
    needle: &'static str,
}

fn case(name: &'static str, s: JobSpec, field: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        spec: pb::JobSpec::from(&s),
        field,
        needle,
    }
}

/// Every bad job spec of the list, refused with INVALID_ARGUMENT.
fn spec_cases() -> Vec<Case> {
    let mut v = Vec::new();
    let mut s = valid();
    s.archipelago.islands[0].population = 0;
    v.push(case(
        "population_0",
        s,
        "archipelago.islands[0].population",
        "must be >= 8, got 0",
    ));
    let mut s = valid();
    s.archipelago.islands[0].population = 20_000;
    v.push(case(
        "population_above_cap",
        s,
        "archipelago.islands[0].population",
        "must be <= 10000 (--max-population), got 20000",
    ));
    let mut s = valid();
    s.archipelago.islands = vec![s.archipelago.islands[0].clone(); 65];
    v.push(case(
        "islands_above_cap",
        s,
        "archipelago.islands",
        "must have <= 64 islands (--max-islands), got 65",
    ));
    let mut s = valid();
    s.stop.generations = 1_000_001;
    v.push(case(
        "generations_above_cap",
        s,
        "stop.generations",
        "must be <= 1000000 (--max-generations), got 1000001",
    ));
    let mut s = valid();
    s.stop.max_evaluations = 2_000_000_000;
    v.push(case(
        "evaluations_above_cap",
        s,
        "stop.max_evaluations",
        "must be <= 1000000000 (--max-evaluations), got 2000000000",
    ));
    // No explicit budget: 10,000 x (200,000 + 1) evaluations implied.
    let mut s = valid();
    s.archipelago.islands[0].population = 10_000;
    s.stop.generations = 200_000;
    v.push(case(
        "implied_evaluations_above_cap",
        s,
        "stop.generations",
        "the job would make 2000010000 evaluations",
    ));
    let mut lower = vec![0.0; 30];
    lower[2] = f64::NAN;
    v.push(case(
        "nan_bound",
        with_bounds(lower, vec![1.0; 30]),
        "problem.bounds.lower[2]",
        "must be finite, got NaN",
    ));
    let mut upper = vec![1.0; 30];
    upper[4] = f64::INFINITY;
    v.push(case(
        "infinite_bound",
        with_bounds(vec![0.0; 30], upper),
        "problem.bounds.upper[4]",
        "must be finite, got inf",
    ));
    let mut lower = vec![0.0; 30];
    lower[3] = 2.0;
    v.push(case(
        "lower_above_upper",
        with_bounds(lower, vec![1.0; 30]),
        "problem.bounds.lower[3]",
        "must be <= upper[3] = 1, got 2",
    ));
    v.push(case(
        "mismatched_bound_lengths",
        with_bounds(vec![0.0; 30], vec![1.0; 29]),
        "problem.bounds.upper",
        "has 29 entries but problem.bounds.lower has 30",
    ));
    v.push(case(
        "dimension_0",
        with_bounds(vec![], vec![]),
        "problem.bounds",
        "dimension is 0",
    ));
    let mut s = valid();
    s.problem.benchmark.as_mut().expect("benchmark").dim = 1_000_000;
    v.push(case(
        "dimension_above_cap",
        s,
        "problem.benchmark.dim",
        "must be <= 10000 (--max-dimension), got 1000000",
    ));
    v.push(case(
        "bounds_above_dimension_cap",
        with_bounds(vec![0.0; 10_001], vec![1.0; 10_001]),
        "problem.bounds.lower",
        "has 10001 entries, must be <= 10000 (--max-dimension)",
    ));
    let mut s = two_island_ring();
    s.archipelago.migration.migrants = 30;
    v.push(case(
        "migration_count_above_island_size",
        s,
        "archipelago.migration.migrants",
        "30 is larger than island 0 (population 24)",
    ));
    let mut s = two_island_ring();
    s.archipelago.migration.migrants = 0;
    s.archipelago.migration.fraction = 1.5;
    v.push(case(
        "migration_fraction_above_island_size",
        s,
        "archipelago.migration.fraction",
        "must be in (0, 1], got 1.5",
    ));
    let mut s = two_island_ring();
    s.archipelago.topology = Topology::FreeForm;
    s.archipelago.edges = vec![ascent_coordinator::archipelago::Edge {
        source: 0,
        destination: 5,
        weight: 1.0,
    }];
    v.push(case(
        "unknown_island_in_topology",
        s,
        "archipelago.edges[0].destination",
        "island 5 does not exist (2 islands)",
    ));
    // `[refine]` (docs/jobs.md): ZDT1 has 2 objectives and 30 variables (a poll: 60 points).
    let refine = |f: &dyn Fn(&mut ascent_coordinator::spec::RefineSpec)| {
        let mut s = valid();
        let mut r = ascent_coordinator::spec::RefineSpec {
            algorithm: "pattern-search".into(),
            evaluations: 1000,
            starts: 1,
            objective: "0".into(),
            constraint: String::new(),
            initial_step: None,
            min_step: None,
            expansion: None,
            contraction: None,
        };
        f(&mut r);
        s.refine = Some(r);
        s
    };
    v.push(case(
        "refine_objective_out_of_range",
        refine(&|r| r.objective = "2".into()),
        "refine.objective",
        "index 2 is out of range: the final stage has 2 objectives (f1, f2)",
    ));
    v.push(case(
        "refine_unknown_constraint",
        refine(&|r| r.constraint = "g7".into()),
        "refine.constraint",
        "g7",
    ));
    v.push(case(
        "refine_budget_below_one_poll",
        refine(&|r| r.evaluations = 59),
        "refine.evaluations",
        "fewer than one poll of 2 x 30 = 60 points",
    ));
    v.push(case(
        "refine_unknown_algorithm",
        refine(&|r| r.algorithm = "simplex".into()),
        "refine.algorithm",
        "\"pattern-search\"",
    ));
    v.push(case(
        "refine_contraction_above_1",
        refine(&|r| r.contraction = Some(1.5)),
        "refine.contraction",
        "must be in (0, 1), got 1.5",
    ));
    v
}

fn find_case(name: &str) -> Case {
    spec_cases()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no case {name}"))
}

/// Asserts the code of a refused call and that its message starts with `field: ` and contains
/// `needle`; returns the message.
fn assert_refused<T: std::fmt::Debug>(
    r: Result<T, tonic::Status>,
    code: Code,
    field: &str,
    needle: &str,
) -> String {
    let st = r.expect_err("the request was accepted");
    assert_eq!(st.code(), code, "{st:?}");
    let msg = st.message().to_string();
    assert!(
        msg.starts_with(&format!("{field}: ")),
        "message does not name `{field}`: {msg}"
    );
    assert!(msg.contains(needle), "expected `{needle}` in: {msg}");
    println!("{field}: {code:?}: {msg}");
    msg
}

async fn submit(
    c: &mut CoordinatorClient<Channel>,
    spec: pb::JobSpec,
    client_job_id: &str,
) -> Result<String, tonic::Status> {
    c.submit_job(pb::SubmitJobRequest {
        spec: Some(spec),
        client_job_id: client_job_id.into(),
    })
    .await
    .map(|r| r.into_inner().job_id)
}

async fn state(c: &mut CoordinatorClient<Channel>, id: &str) -> pb::JobState {
    let s = c
        .get_job(pb::JobId { job_id: id.into() })
        .await
        .expect("get job")
        .into_inner()
        .summary
        .expect("summary")
        .state;
    pb::JobState::try_from(s).expect("state")
}

/// Submits the named bad case to a coordinator without workers, checks the refusal, then
/// checks that a valid job is still accepted.
async fn run_case(name: &str) {
    bounded(async {
        let cluster = Cluster::start(0, 1, &[]).await;
        let mut c = cluster.client().await;
        let k = find_case(name);
        assert_refused(
            submit(&mut c, k.spec, "").await,
            Code::InvalidArgument,
            k.field,
            k.needle,
        );
        let id = submit(&mut c, pb::JobSpec::from(&valid()), "")
            .await
            .expect("valid job after the refusal");
        assert!(!id.is_empty());
    })
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn refine_bad_values() {
    for name in [
        "refine_objective_out_of_range",
        "refine_unknown_constraint",
        "refine_budget_below_one_poll",
        "refine_unknown_algorithm",
        "refine_contraction_above_1",
    ] {
        run_case(name).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn population_0() {
    run_case("population_0").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn population_above_cap() {
    run_case("population_above_cap").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn islands_above_cap() {
    run_case("islands_above_cap").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn generations_above_cap() {
    run_case("generations_above_cap").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn evaluations_above_cap() {
    run_case("evaluations_above_cap").await;
    run_case("implied_evaluations_above_cap").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn nan_or_infinite_bounds() {
    run_case("nan_bound").await;
    run_case("infinite_bound").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lower_above_upper() {
    run_case("lower_above_upper").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mismatched_bound_lengths() {
    run_case("mismatched_bound_lengths").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dimension_0() {
    run_case("dimension_0").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dimension_above_cap() {
    run_case("dimension_above_cap").await;
    run_case("bounds_above_dimension_cap").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn migration_rate_above_island_size() {
    run_case("migration_count_above_island_size").await;
    run_case("migration_fraction_above_island_size").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_island_in_topology() {
    run_case("unknown_island_in_topology").await;
}

/// A caps flag of the coordinator is honoured: `--max-population 100` refuses 101.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn caps_are_configurable_by_flag() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &["--max-population", "100"]).await;
        let mut c = cluster.client().await;
        let mut s = valid();
        s.archipelago.islands[0].population = 101;
        assert_refused(
            submit(&mut c, pb::JobSpec::from(&s), "").await,
            Code::InvalidArgument,
            "archipelago.islands[0].population",
            "must be <= 100 (--max-population), got 101",
        );
        s.archipelago.islands[0].population = 100;
        submit(&mut c, pb::JobSpec::from(&s), "")
            .await
            .expect("population at the cap");
    })
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn missing_spec() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &[]).await;
        let mut c = cluster.client().await;
        let r = c
            .submit_job(pb::SubmitJobRequest::default())
            .await
            .map(|r| r.into_inner());
        assert_refused(r, Code::InvalidArgument, "spec", "is missing");
    })
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_client_job_id() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &[]).await;
        let mut c = cluster.client().await;
        let spec = pb::JobSpec::from(&valid());
        assert_refused(
            submit(&mut c, spec.clone(), &"x".repeat(129)).await,
            Code::InvalidArgument,
            "client_job_id",
            "must be at most 128 bytes, got 129",
        );
        assert_refused(
            submit(&mut c, spec.clone(), "run\n1").await,
            Code::InvalidArgument,
            "client_job_id",
            "must be printable ASCII",
        );
        submit(&mut c, spec, &"x".repeat(128))
            .await
            .expect("128-byte client job id");
    })
    .await
}

/// `--max-concurrent-jobs 1` and no workers: the first job waits (queued/running), the second
/// is refused with RESOURCE_EXHAUSTED; once the first is cancelled, a job is accepted again.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_job_quota() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &["--max-concurrent-jobs", "1"]).await;
        let mut c = cluster.client().await;
        let spec = pb::JobSpec::from(&valid());
        let first = submit(&mut c, spec.clone(), "").await.expect("first job");
        assert!(!ascent_coordinator::jobs::is_terminal(
            state(&mut c, &first).await
        ));
        assert_refused(
            submit(&mut c, spec.clone(), "").await,
            Code::ResourceExhausted,
            "max_concurrent_jobs",
            "1 jobs are queued or running, the limit is 1 (--max-concurrent-jobs)",
        );
        // Idempotent resubmission is not a new job: the quota does not refuse it.
        let keyed = {
            c.cancel_job(pb::JobId {
                job_id: first.clone(),
            })
            .await
            .expect("cancel");
            loop {
                if ascent_coordinator::jobs::is_terminal(state(&mut c, &first).await) {
                    break;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            submit(&mut c, spec.clone(), "quota-key")
                .await
                .expect("a job after the first was cancelled")
        };
        assert_eq!(
            submit(&mut c, spec.clone(), "quota-key")
                .await
                .expect("resubmit"),
            keyed
        );
        assert_refused(
            submit(&mut c, spec, "").await,
            Code::ResourceExhausted,
            "max_concurrent_jobs",
            "the limit is 1",
        );
        // The waiting job runs once a worker joins: the coordinator kept serving.
        let _worker = start_worker(Some(&cluster.coordinator.url()), 1);
        let mut stream = c
            .watch_job(pb::JobId {
                job_id: keyed.clone(),
            })
            .await
            .expect("watch")
            .into_inner();
        while stream.message().await.expect("event").is_some() {}
        assert_eq!(state(&mut c, &keyed).await, pb::JobState::Succeeded);
    })
    .await
}

/// The same client job id with the same spec returns the existing job; with a different spec it
/// is refused with ALREADY_EXISTS naming `client_job_id`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn client_job_id_reuse() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &[]).await;
        let mut c = cluster.client().await;
        let spec = pb::JobSpec::from(&valid());
        let id = submit(&mut c, spec.clone(), "nightly-7")
            .await
            .expect("submit");
        let again = submit(&mut c, spec.clone(), "nightly-7")
            .await
            .expect("idempotent resubmit");
        assert_eq!(again, id, "same key and spec must return the same job");
        // Exactly one job exists.
        let n = c
            .list_jobs(pb::ListJobsRequest {})
            .await
            .expect("list")
            .into_inner()
            .jobs
            .len();
        assert_eq!(n, 1);
        let mut other = valid();
        other.seed = 43;
        let msg = assert_refused(
            submit(&mut c, pb::JobSpec::from(&other), "nightly-7").await,
            Code::AlreadyExists,
            "client_job_id",
            "with a different spec",
        );
        assert!(msg.contains(&id), "{msg}");
        // A different key is a different job.
        let third = submit(&mut c, spec, "nightly-8").await.expect("new key");
        assert_ne!(third, id);
    })
    .await
}

/// Every per-job call with an unknown job id is refused with NOT_FOUND naming the id.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_job_id() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &[]).await;
        let mut c = cluster.client().await;
        let id = || pb::JobId {
            job_id: "no-such-job".into(),
        };
        let check = |st: tonic::Status| {
            assert_eq!(st.code(), Code::NotFound, "{st:?}");
            assert!(
                st.message().contains("unknown job id `no-such-job`"),
                "{st:?}"
            );
            println!("job_id: NotFound: {}", st.message());
        };
        check(c.get_job(id()).await.expect_err("get_job"));
        check(c.watch_job(id()).await.expect_err("watch_job"));
        check(c.get_result(id()).await.expect_err("get_result"));
        check(c.cancel_job(id()).await.expect_err("cancel_job"));
        // An id of 1 MB (past the ~8 KB a status trailer can carry): NOT_FOUND, with the id
        // cut to its first 64 bytes and its length (issue #27: it came back as
        // RESOURCE_EXHAUSTED, and a 30 MB id as a 26 MB trailer).
        let big = || pb::JobId {
            job_id: "z".repeat(1 << 20),
        };
        let check_big = |st: tonic::Status| {
            assert_eq!(
                st.code(),
                Code::NotFound,
                "{}",
                &st.message()[..200.min(st.message().len())]
            );
            assert!(
                st.message().len() < 160 && st.message().contains("... (1048576 bytes)"),
                "{}",
                st.message()
            );
        };
        check_big(c.get_job(big()).await.expect_err("get_job"));
        check_big(c.watch_job(big()).await.expect_err("watch_job"));
        check_big(c.get_result(big()).await.expect_err("get_result"));
        check_big(c.cancel_job(big()).await.expect_err("cancel_job"));
        println!(
            "job_id of 1 MB: NotFound: {}",
            c.get_job(big()).await.unwrap_err().message()
        );
    })
    .await
}

/// All refusals in a row against a coordinator with two workers, then a valid job: it runs to
/// completion, and the workers served it without a failure.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn service_keeps_serving_after_every_refusal() {
    bounded(async {
        let cluster = Cluster::start(2, 1, &["--max-concurrent-jobs", "2"]).await;
        let mut c = cluster.client().await;
        for k in spec_cases() {
            let r = submit(&mut c, k.spec, "").await;
            assert!(r.is_err(), "case {} was accepted", k.name);
            assert_refused(r, Code::InvalidArgument, k.field, k.needle);
        }
        let spec = valid();
        let first = submit(&mut c, pb::JobSpec::from(&spec), "keep-serving")
            .await
            .expect("keyed job");
        let mut other = spec.clone();
        other.seed = 1;
        assert_refused(
            submit(&mut c, pb::JobSpec::from(&other), "keep-serving").await,
            Code::AlreadyExists,
            "client_job_id",
            "different spec",
        );
        assert!(c
            .get_job(pb::JobId {
                job_id: "nope".into()
            })
            .await
            .is_err());
        let (r, _) = run_job(&mut c, &spec, |_| {}).await;
        assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
        assert_eq!(r.evaluations, 24 * 6);
        let mut stream = c
            .watch_job(pb::JobId { job_id: first })
            .await
            .expect("watch")
            .into_inner();
        let mut last = None;
        while let Some(ev) = stream.message().await.expect("event") {
            last = Some(ev);
        }
        assert_eq!(
            last.expect("events").state,
            pb::JobState::Succeeded as i32,
            "the keyed job"
        );
        let ws = c
            .list_workers(pb::ListWorkersRequest {})
            .await
            .expect("workers")
            .into_inner()
            .workers;
        assert_eq!(ws.len(), 2);
        for w in &ws {
            assert!(w.healthy, "{w:?}");
            assert_eq!(w.failures, 0, "{w:?}");
        }
    })
    .await
}

/// A client of the worker `w`'s Evaluator service.
async fn evaluator(w: &ascent_e2e::Proc) -> pb::evaluator_client::EvaluatorClient<Channel> {
    let ch = tonic::transport::Endpoint::from_shared(w.url())
        .unwrap()
        .connect()
        .await
        .expect("connect worker");
    pb::evaluator_client::EvaluatorClient::new(ch)
}

/// The benchmark problem `name` (0: its conventional dimension and objective count).
fn benchmark(name: &str, dim: u64, n_obj: u64) -> pb::ProblemSpec {
    pb::ProblemSpec {
        kind: Some(pb::problem_spec::Kind::Benchmark(pb::BenchmarkProblem {
            name: name.into(),
            dim,
            n_obj,
        })),
        bounds: None,
    }
}

/// The worker applies a dimension cap of its own (issue #27 item 2: ZDT1 of dimension 10^8 made
/// a worker take 2.35 GB, dimension 2^32 - 1 aborted it). A real worker process, called
/// directly: absurd dimensions, objective counts and vector lengths get INVALID_ARGUMENT naming
/// the field, before anything of that size is allocated; then a valid batch is served.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_refuses_absurd_dimensions_and_keeps_serving() {
    bounded(async {
        let w = start_worker(None, 1);
        let mut c = evaluator(&w).await;
        let zdt1 = |dim: u64, n_obj: u64| benchmark("zdt1", dim, n_obj);
        let req = |p: pb::ProblemSpec, n: usize| pb::EvaluateBatchRequest {
            problem: Some(p),
            xs: vec![pb::Vector {
                values: vec![0.5; n],
            }],
            tag: "e2e".into(),
        };
        for (r, field) in [
            (req(zdt1(100_000_000, 0), 30), "problem.benchmark.dim"),
            (req(zdt1(u32::MAX.into(), 0), 30), "problem.benchmark.dim"),
            (req(zdt1(0, u32::MAX.into()), 30), "problem.benchmark.n_obj"),
            // 2^32 + 30: with uint32 fields it decoded as 30, ZDT1's own dimension, and was
            // evaluated (issue #27 item 6).
            (req(zdt1((1 << 32) + 30, 0), 30), "problem.benchmark.dim"),
            (req(zdt1(0, (1 << 32) + 2), 30), "problem.benchmark.n_obj"),
            (req(zdt1(0, 0), 20_000), "xs[0]"),
        ] {
            let st = c.evaluate_batch(r).await.expect_err("refused");
            assert_eq!(st.code(), Code::InvalidArgument, "{st:?}");
            assert!(
                st.message().starts_with(field) && st.message().contains("--max-dimension"),
                "{st:?}"
            );
            println!("worker: InvalidArgument: {}", st.message());
        }
        let ok = c
            .evaluate_batch(req(zdt1(0, 0), 30))
            .await
            .expect("a valid batch after the refusals")
            .into_inner();
        assert_eq!(ok.results.len(), 1);
        assert!(matches!(
            ok.results[0].outcome,
            Some(pb::evaluation::Outcome::Raw(_))
        ));
    })
    .await
}

/// DescribeProblem on a real worker process: ZDT1's bounds ([0, 1]^30, Zitzler, Deb and Thiele
/// 2000), raw names f1, f2 and default objectives; the WCC acceleration problem's bounds match
/// what the coordinator builds from the same spec; a bad spec is INVALID_ARGUMENT naming the
/// field, and a missing one names `problem`; the worker keeps serving.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_describes_problems_and_refuses_bad_specs() {
    bounded(async {
        let w = start_worker(None, 1);
        let mut c = evaluator(&w).await;
        let bench = |name: &str| pb::DescribeProblemRequest {
            problem: Some(benchmark(name, 0, 0)),
        };
        let d = c
            .describe_problem(bench("zdt1"))
            .await
            .expect("describe zdt1")
            .into_inner();
        assert_eq!(d.lower, vec![0.0; 30]);
        assert_eq!(d.upper, vec![1.0; 30]);
        assert_eq!(d.raw_names, vec!["f1", "f2"]);
        assert_eq!(d.default_objectives, vec!["f1", "f2"]);

        // The ascent problem: the same description as the coordinator's own build of the spec.
        let spec = job(
            "name = \"describe\"\nseed = 1\n[problem.ascent]\nphase = \"acceleration\"\n\
             parameter_set = \"gamma-law\"\nnodes = 8\n[[archipelago.islands]]\n\
             algorithm = \"nsga2\"\npopulation = 8\n[stop]\ngenerations = 1\n",
        );
        let info = ascent_problems::build_problem(&spec.problem).expect("build");
        let d = c
            .describe_problem(pb::DescribeProblemRequest {
                problem: Some(spec.problem.to_pb()),
            })
            .await
            .expect("describe ascent")
            .into_inner();
        assert_eq!(d.lower, info.bounds().lower);
        assert_eq!(d.upper, info.bounds().upper);
        assert_eq!(d.raw_names, info.raw_names());
        assert_eq!(d.default_objectives, info.default_objectives());
        assert_eq!(
            d.lower.len(),
            14,
            "gamma-law with 8 nodes, as the stored individuals"
        );

        let st = c
            .describe_problem(bench("zdt99"))
            .await
            .expect_err("unknown benchmark");
        assert_eq!(st.code(), Code::InvalidArgument, "{st:?}");
        assert!(st.message().starts_with("problem.benchmark.name"), "{st:?}");
        let st = c
            .describe_problem(pb::DescribeProblemRequest { problem: None })
            .await
            .expect_err("missing problem");
        assert_eq!(st.code(), Code::InvalidArgument, "{st:?}");
        assert!(st.message().starts_with("problem"), "{st:?}");
        c.describe_problem(bench("zdt2"))
            .await
            .expect("served after the refusals");
    })
    .await
}

/// Counts beyond 32 bits (issue #27 item 6): with uint32 fields, prost kept the low 32 bits of
/// the varint, so `stop.generations` = 2^32 + 5 ran as a job of 5 generations. The request-side
/// counts are uint64 now (the same varint on the wire); the coordinator sees the whole value and
/// refuses it with INVALID_ARGUMENT naming the field, in the words of the field's cap where it
/// has one. Every case below would have been a valid job after truncation. The requests are
/// prost messages as a client sends them; RegisterWorker's `threads` is refused the same way.
/// Then a valid small job runs to completion: the coordinator keeps serving.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn counts_beyond_32_bits_are_refused_not_truncated() {
    bounded(async {
        let cluster = Cluster::start(1, 1, &[]).await;
        let mut c = cluster.client().await;
        const HIGH: u64 = 1 << 32;
        let base = || pb::JobSpec::from(&valid());
        let ring = || pb::JobSpec::from(&two_island_ring());
        type Edit = Box<dyn Fn(&mut pb::JobSpec)>;
        let cases: Vec<(pb::JobSpec, Edit, &str, &str)> = vec![
            (
                base(),
                Box::new(|s| s.stop.as_mut().expect("stop").generations = HIGH + 5),
                "stop.generations",
                "must be <= 1000000 (--max-generations), got 4294967301",
            ),
            (
                base(),
                Box::new(|s| {
                    s.archipelago.as_mut().expect("archipelago").islands[0].population = HIGH + 24
                }),
                "archipelago.islands[0].population",
                "must be <= 10000 (--max-population), got 4294967320",
            ),
            (
                base(),
                Box::new(|s| {
                    if let Some(pb::problem_spec::Kind::Benchmark(b)) =
                        &mut s.problem.as_mut().expect("problem").kind
                    {
                        b.dim = HIGH + 30;
                    }
                }),
                "problem.benchmark.dim",
                "must be <= 10000 (--max-dimension), got 4294967326",
            ),
            (
                ring(),
                Box::new(|s| {
                    let m = s.archipelago.as_mut().expect("archipelago");
                    m.migration.as_mut().expect("migration").migrants = HIGH + 2;
                }),
                "archipelago.migration.migrants",
                "must be <= 4294967295, got 4294967298",
            ),
            (
                ring(),
                Box::new(|s| {
                    let m = s.archipelago.as_mut().expect("archipelago");
                    m.migration.as_mut().expect("migration").interval = HIGH + 2;
                }),
                "archipelago.migration.interval",
                "must be <= 4294967295, got 4294967298",
            ),
            (
                ring(),
                Box::new(|s| {
                    let a = s.archipelago.as_mut().expect("archipelago");
                    a.topology = pb::Topology::FreeForm as i32;
                    a.edges = vec![pb::Edge {
                        source: 0,
                        destination: HIGH + 1,
                        weight: 1.0,
                    }];
                }),
                "archipelago.edges[0].destination",
                "island 4294967297 does not exist (2 islands)",
            ),
            (
                base(),
                Box::new(|s| {
                    let objectives = vec!["f1".to_string(), "f2".to_string()];
                    s.stages = vec![
                        pb::Stage {
                            start_generation: 0,
                            objectives: objectives.clone(),
                            ..Default::default()
                        },
                        pb::Stage {
                            start_generation: HIGH + 2,
                            objectives,
                            ..Default::default()
                        },
                    ];
                }),
                "stages[1].start_generation",
                "must be <= 4294967295, got 4294967298",
            ),
        ];
        for (mut spec, edit, field, needle) in cases {
            edit(&mut spec);
            assert_refused(
                submit(&mut c, spec, "").await,
                Code::InvalidArgument,
                field,
                needle,
            );
        }
        let workers = |ws: pb::ListWorkersResponse| ws.workers.len();
        let before = workers(
            c.list_workers(pb::ListWorkersRequest {})
                .await
                .expect("workers")
                .into_inner(),
        );
        assert_refused(
            c.register_worker(pb::RegisterWorkerRequest {
                address: "http://127.0.0.1:9".into(),
                threads: HIGH + 1,
            })
            .await,
            Code::InvalidArgument,
            "threads",
            "must be <= 4294967295, got 4294967297",
        );
        let after = workers(
            c.list_workers(pb::ListWorkersRequest {})
                .await
                .expect("workers")
                .into_inner(),
        );
        assert_eq!(after, before, "the refused registration was added");
        // The coordinator keeps serving: a valid small job runs to completion.
        let (r, _) = run_job(&mut c, &valid(), |_| {}).await;
        assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
        assert_eq!(r.generations, 5);
    })
    .await
}

/// Raw request bytes for the undecodable-request test: encodes a `Vec<u8>` as is.
#[derive(Clone, Default)]
struct RawCodec;

struct RawEncoder;
struct RawDecoder;

impl tonic::codec::Encoder for RawEncoder {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn encode(
        &mut self,
        item: Vec<u8>,
        buf: &mut tonic::codec::EncodeBuf<'_>,
    ) -> Result<(), tonic::Status> {
        use prost::bytes::BufMut;
        buf.put_slice(&item);
        Ok(())
    }
}

impl tonic::codec::Decoder for RawDecoder {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn decode(
        &mut self,
        buf: &mut tonic::codec::DecodeBuf<'_>,
    ) -> Result<Option<Vec<u8>>, tonic::Status> {
        use prost::bytes::Buf;
        let mut v = vec![0; buf.remaining()];
        buf.copy_to_slice(&mut v);
        Ok(Some(v))
    }
}

impl tonic::codec::Codec for RawCodec {
    type Encode = Vec<u8>;
    type Decode = Vec<u8>;
    type Encoder = RawEncoder;
    type Decoder = RawDecoder;
    fn encoder(&mut self) -> RawEncoder {
        RawEncoder
    }
    fn decoder(&mut self) -> RawDecoder {
        RawDecoder
    }
}

/// Sends `bytes` as the request message of `path` (a full gRPC method path) to `url`.
async fn raw_call(url: &str, path: &'static str, bytes: Vec<u8>) -> tonic::Status {
    let ch = tonic::transport::Endpoint::from_shared(url.to_string())
        .unwrap()
        .connect()
        .await
        .expect("connect");
    let mut grpc = tonic::client::Grpc::new(ch);
    grpc.ready().await.expect("ready");
    let path = tonic::codegen::http::uri::PathAndQuery::from_static(path);
    grpc.unary(tonic::Request::new(bytes), path, RawCodec)
        .await
        .expect_err("undecodable request refused")
}

/// Undecodable requests (garbage bytes, invalid UTF-8 in a string field, the wrong wire type)
/// get INVALID_ARGUMENT whose message starts with the field path, from the coordinator and
/// from a worker (issue #27 item 4: they got INTERNAL); both keep serving.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn undecodable_requests_are_invalid_arguments_naming_the_field() {
    use prost::Message;
    bounded(async {
        let cluster = Cluster::start(1, 1, &[]).await;
        let url = cluster.coordinator.url();
        let named = pb::SubmitJobRequest {
            spec: Some(pb::JobSpec {
                name: "AAAA".into(),
                ..Default::default()
            }),
            client_job_id: String::new(),
        }
        .encode_to_vec();
        let i = named.windows(4).position(|w| w == b"AAAA").unwrap();
        let mut not_utf8 = named.clone();
        not_utf8[i..i + 4].copy_from_slice(&[0xff, 0xfe, 0xff, 0xfe]);
        let submit = "/ascent.v1.Coordinator/SubmitJob";
        for (bytes, start) in [
            (vec![0xff; 16], "request: "),
            (not_utf8, "spec.name: invalid string value"),
            (vec![0x08, 0x01], "spec: invalid wire type"),
        ] {
            let st = raw_call(&url, submit, bytes).await;
            assert_eq!(st.code(), Code::InvalidArgument, "{st:?}");
            assert!(st.message().starts_with(start), "{st:?}");
            println!("coordinator: InvalidArgument: {}", st.message());
        }
        let worker = start_worker(None, 1);
        let st = raw_call(
            &worker.url(),
            "/ascent.v1.Evaluator/EvaluateBatch",
            vec![0x0a, 0x01, 0x0a, 0x03],
        )
        .await;
        assert_eq!(st.code(), Code::InvalidArgument, "{st:?}");
        assert!(st.message().starts_with("problem"), "{st:?}");
        println!("worker: InvalidArgument: {}", st.message());
        // Both keep serving: a valid job runs to completion on the cluster.
        let mut c = cluster.client().await;
        let (r, _) = run_job(&mut c, &valid(), |_| {}).await;
        assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    })
    .await
}

/// Resident set size of process `pid`, bytes (Linux /proc).
fn rss_bytes(pid: u32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("proc status");
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .expect("VmRSS")
        * 1024
}

/// Refused large requests cost bounded memory (issue #27 item 3: SubmitJob with a 29-59 MB
/// config_json raised the coordinator's RSS to 0.4-1.9 GB, most of it kept). Requests over
/// --max-request-bytes (8 MiB) get OUT_OF_RANGE before their body is read; a config_json over
/// 1 MiB within that gets INVALID_ARGUMENT naming the field, before it is parsed. Measured: the
/// coordinator's RSS before and after 3 x 40 MB and 3 x 6 MB refused submissions; bound 128 MB.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn refused_large_requests_cost_bounded_memory() {
    bounded(async {
        let cluster = Cluster::start(0, 1, &[]).await;
        let pid = cluster.coordinator.child.id();
        let mut c = cluster.client().await;
        let before = rss_bytes(pid);
        let with_config = |n: usize| {
            let mut spec = pb::JobSpec::from(&valid());
            spec.problem = Some(pb::ProblemSpec {
                kind: Some(pb::problem_spec::Kind::Ascent(pb::AscentProblem {
                    phase: "acceleration".into(),
                    config_json: format!("{{\"x\": [{}0]}}", "0,".repeat(n / 2)),
                    ..Default::default()
                })),
                bounds: None,
            });
            pb::SubmitJobRequest {
                spec: Some(spec),
                client_job_id: String::new(),
            }
        };
        for _ in 0..3 {
            let st = c
                .submit_job(with_config(40 << 20))
                .await
                .expect_err("refused");
            assert_eq!(st.code(), Code::OutOfRange, "{}", st.message());
            let st = c
                .submit_job(with_config(6 << 20))
                .await
                .expect_err("refused");
            assert_eq!(st.code(), Code::InvalidArgument, "{}", st.message());
            assert!(
                st.message()
                    .starts_with("problem.ascent.config_json: has 629")
                    && st.message().contains("must be <= 1048576"),
                "{}",
                st.message()
            );
        }
        let after = rss_bytes(pid);
        println!(
            "coordinator RSS: {:.1} MiB before, {:.1} MiB after 3 x 40 MB (OUT_OF_RANGE) and \
             3 x 6 MB (INVALID_ARGUMENT) refused submissions",
            before as f64 / 1048576.0,
            after as f64 / 1048576.0
        );
        assert!(
            after < before + (128 << 20),
            "RSS grew from {before} to {after} bytes"
        );
        // It keeps serving.
        assert!(c.list_jobs(pb::ListJobsRequest::default()).await.is_ok());
    })
    .await
}
