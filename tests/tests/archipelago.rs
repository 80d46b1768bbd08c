//! End-to-end tests of the archipelago in sync mode: a real coordinator and real workers run a
//! ring of three islands of different algorithms with migration; the result (every island's
//! final population, the front, the migration log, the hypervolume) is identical bit for bit
//! with one worker, with two workers sharing every batch, with a worker killed mid-job, and to
//! the in-process reference `archipelago::run_spec_in_process` (the same migration code without
//! network). No test depends on timing.

use ascent_coordinator::archipelago::{run_spec_in_process, InProcessRun};
use ascent_coordinator::jobs::front_hypervolume;
use ascent_coordinator::spec::JobSpec;
use ascent_e2e::{job, run_job, zdt1_toml, Cluster};
use ascent_proto::pb;

fn ring3_zdt1(generations: u32) -> JobSpec {
    job(&zdt1_toml(
        "name = \"e2e-ring3\"\nseed = 21\nreference_point = [11.0, 11.0]",
        0,
        &[("moead", 21), ("nsga2-tabu", 20), ("nsga2", 16)],
        r#"
        [archipelago]
        topology = "ring"
        migration = { interval = 3, migrants = 2, selection = "best", replacement = "fair" }
        "#,
        generations,
    ))
}

/// Every population member's bits, island by island (the "final hash", kept whole).
fn populations(r: &pb::JobResult) -> Vec<(u32, Vec<u64>)> {
    r.populations
        .iter()
        .map(|p| {
            (
                p.island,
                p.individuals
                    .iter()
                    .flat_map(|i| i.x.iter().chain(&i.f).chain(&i.raw).map(|v| v.to_bits()))
                    .collect(),
            )
        })
        .collect()
}

/// The job result equals the in-process run: populations, front, migration log, hypervolume.
fn assert_matches_reference(r: &pb::JobResult, reference: &InProcessRun) {
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert!(r.reproducible);
    assert_eq!(r.populations.len(), reference.islands.len());
    for (p, isl) in r.populations.iter().zip(&reference.islands) {
        let got: Vec<(Vec<f64>, Vec<f64>)> = p
            .individuals
            .iter()
            .map(|i| (i.x.clone(), i.f.clone()))
            .collect();
        let want: Vec<(Vec<f64>, Vec<f64>)> = isl
            .algo
            .population()
            .iter()
            .map(|i| (i.x.clone(), i.f.clone()))
            .collect();
        assert_eq!(got, want, "island {} population", p.island);
    }
    let front: Vec<(u32, Vec<f64>, Vec<f64>)> = reference
        .front()
        .into_iter()
        .map(|(i, ind)| (i as u32, ind.x, ind.f))
        .collect();
    let got: Vec<(u32, Vec<f64>, Vec<f64>)> = r
        .front
        .iter()
        .map(|i| (i.island, i.x.clone(), i.f.clone()))
        .collect();
    assert_eq!(got, front, "front");
    let log: Vec<(u32, u32, u32, u32, u32)> = reference
        .migrations
        .iter()
        .map(|m| {
            (
                m.generation as u32,
                m.source as u32,
                m.destination as u32,
                m.count as u32,
                m.accepted as u32,
            )
        })
        .collect();
    let got: Vec<(u32, u32, u32, u32, u32)> = r
        .migrations
        .iter()
        .map(|m| (m.generation, m.source, m.destination, m.count, m.accepted))
        .collect();
    assert_eq!(got, log, "migration log");
    let shrinks = |x: &[f64], raw: &[f64], lo: &[f64], hi: &[f64]| -> Vec<u64> {
        [x, raw, lo, hi]
            .iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .collect()
    };
    let want: Vec<(u32, u32, Vec<u64>)> = reference
        .shrinks
        .iter()
        .map(|s| {
            (
                s.stage as u32,
                s.island as u32,
                shrinks(&s.x, &s.raw, &s.lower, &s.upper),
            )
        })
        .collect();
    let got: Vec<(u32, u32, Vec<u64>)> = r
        .shrinks
        .iter()
        .map(|s| (s.stage, s.island, shrinks(&s.x, &s.raw, &s.lower, &s.upper)))
        .collect();
    assert_eq!(got, want, "bounds-shrink records");
    assert_eq!(r.evaluations, reference.evaluations);
    let f: Vec<Vec<f64>> = front.iter().map(|(_, _, f)| f.clone()).collect();
    assert_eq!(
        r.hypervolume.to_bits(),
        front_hypervolume(&f, &r.reference_point).to_bits()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ring_of_three_is_identical_with_one_two_and_a_killed_worker() {
    let spec = ring3_zdt1(30);
    let reference = run_spec_in_process(&spec).expect("in-process run");
    // Barriers after generations 3, 6, ..., 27: 9 barriers, one record per ring edge.
    assert_eq!(reference.migrations.len(), 9 * 3);
    assert!(reference.migrations.iter().any(|m| m.accepted > 0));
    let (one, events) = {
        let cluster = Cluster::start(1, 1, &[]).await;
        let mut c = cluster.client().await;
        run_job(&mut c, &spec, |_| {}).await
    };
    assert_matches_reference(&one, &reference);
    // Progress events carry the log: the event of generation g holds the barrier after g.
    let from_events: Vec<pb::MigrationRecord> = events
        .iter()
        .flat_map(|e| {
            assert!(e.migrations.iter().all(|m| m.generation == e.generation));
            e.migrations.clone()
        })
        .collect();
    assert_eq!(from_events, one.migrations);
    assert!(events
        .iter()
        .filter(|e| !e.islands.is_empty())
        .all(|e| e.islands.iter().all(|i| i.diversity.is_finite())));
    // Hypervolume history: one sample per generation 0..=30, union >= each island's.
    assert_eq!(one.hypervolume_history.len(), 31);
    for s in &one.hypervolume_history {
        assert_eq!(s.islands.len(), 3);
        assert!(s.islands.iter().all(|&h| h <= s.union + 1e-9), "{s:?}");
    }
    assert!(one.populations.iter().all(|p| p.hypervolume > 0.0));
    let two = {
        let cluster = Cluster::start(2, 2, &["--chunk-size", "7"]).await;
        let mut c = cluster.client().await;
        run_job(&mut c, &spec, |_| {}).await.0
    };
    assert_matches_reference(&two, &reference);
    assert_eq!(populations(&one), populations(&two));
    // A worker killed at generation 5 of 30, batches in chunks of 2 (about 29 round trips a
    // generation), so the kill lands mid-job.
    let killed = {
        let mut cluster = Cluster::start(2, 1, &["--chunk-size", "2"]).await;
        let mut c = cluster.client().await;
        let mut victim = Some(cluster.workers.remove(0));
        let (r, _) = run_job(&mut c, &spec, |ev| {
            if ev.generation >= 5 {
                if let Some(mut w) = victim.take() {
                    w.kill();
                }
            }
        })
        .await;
        assert!(victim.is_none(), "the worker was not killed during the job");
        r
    };
    assert_matches_reference(&killed, &reference);
    assert_eq!(populations(&one), populations(&killed));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ring_of_three_on_a_short_ascent_job_is_identical_with_one_and_two_workers() {
    let spec = job(r#"
        name = "e2e-ascent-ring3"
        seed = 5
        [problem.ascent]
        phase = "acceleration"
        parameter_set = "alpha-phi"
        nodes = 4
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 8
        [[archipelago.islands]]
        algorithm = "nsga2-tabu"
        population = 8
        [[archipelago.islands]]
        algorithm = "moead"
        population = 9
        params = { neighbours = 4 }
        [archipelago]
        topology = "ring"
        migration = { interval = 1, migrants = 2, selection = "best-kill", replacement = "worst" }
        [[stages]]
        start_generation = 0
        objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf"]
        [stop]
        generations = 3
        "#);
    let reference = run_spec_in_process(&spec).expect("in-process run");
    assert_eq!(reference.migrations.len(), 2 * 3);
    let one = {
        let cluster = Cluster::start(1, 1, &[]).await;
        let mut c = cluster.client().await;
        run_job(&mut c, &spec, |_| {}).await.0
    };
    assert_matches_reference(&one, &reference);
    let two = {
        let cluster = Cluster::start(2, 1, &["--chunk-size", "3"]).await;
        let mut c = cluster.client().await;
        run_job(&mut c, &spec, |_| {}).await.0
    };
    assert_matches_reference(&two, &reference);
    assert_eq!(populations(&one), populations(&two));
    // Raw vectors travel with migrants: every member carries the full raw vector.
    for p in &two.populations {
        for i in &p.individuals {
            assert_eq!(i.raw.len(), two.raw_names.len());
        }
    }
}

/// Rejected archipelago configurations are INVALID_ARGUMENT errors of the SubmitJob RPC whose
/// message names the field (the specs travel as protobuf, so this also covers the proto
/// fields: topology, edges, migration type/handling/fraction, mode).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn rejected_archipelagos_are_invalid_argument_naming_the_field() {
    use ascent_coordinator::archipelago::Edge;
    use ascent_coordinator::spec::Topology;
    let cluster = Cluster::start(0, 1, &[]).await;
    let mut c = cluster.client().await;
    let base = ring3_zdt1(4);
    let mut cases: Vec<(JobSpec, &str)> = Vec::new();
    let mut s = base.clone();
    s.archipelago.migration.interval = 0;
    cases.push((s, "archipelago.migration.interval"));
    let mut s = base.clone();
    s.archipelago.migration.migrants = 17;
    cases.push((s, "archipelago.migration.migrants"));
    let mut s = base.clone();
    s.archipelago.migration.migrants = 0;
    s.archipelago.migration.fraction = 2.0;
    cases.push((s, "archipelago.migration.fraction"));
    let mut s = base.clone();
    s.archipelago.migration.kind = "multicast".into();
    cases.push((s, "archipelago.migration.type"));
    let mut s = base.clone();
    s.archipelago.topology = Topology::FreeForm;
    s.archipelago.edges = vec![Edge {
        source: 0,
        destination: 1,
        weight: 1.5,
    }];
    cases.push((s, "archipelago.edges[0].weight"));
    let mut s = base.clone();
    s.archipelago.topology = Topology::FreeForm;
    s.archipelago.edges = vec![Edge {
        source: 0,
        destination: 7,
        weight: 0.5,
    }];
    cases.push((s, "archipelago.edges[0].destination"));
    let mut s = base.clone();
    s.archipelago.islands[2].population = 18;
    cases.push((s, "archipelago.islands[2].population"));
    // A MOEA/D population that grid weights cannot make for 3 objectives (DTLZ2).
    let mut s = base.clone();
    s.problem.benchmark.as_mut().expect("benchmark").name = "dtlz2".into();
    s.reference_point = vec![];
    s.archipelago.islands[0].population = 20;
    cases.push((s, "archipelago.islands[0].population"));
    // Async mode supports a single stage.
    let mut s = base.clone();
    s.archipelago.mode = "async".into();
    s.stages = (0..2)
        .map(|k| ascent_coordinator::spec::StageSpec {
            start_generation: 2 * k,
            objectives: vec!["f1".into(), "f2".into()],
            ..Default::default()
        })
        .collect();
    cases.push((s, "archipelago.mode"));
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
}

/// Async mode runs through the service (islands advance as fast as their batches return,
/// migrants come from the database of deposits) and says in the result that it is not
/// reproducible; every island completes every generation, and migration happened.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn async_mode_runs_and_says_it_is_not_reproducible() {
    let mut spec = ring3_zdt1(12);
    spec.archipelago.mode = "async".into();
    spec.archipelago.migration.kind = "broadcast".into();
    let cluster = Cluster::start(2, 1, &["--chunk-size", "5"]).await;
    let mut c = cluster.client().await;
    let (r, events) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert!(!r.reproducible);
    assert_eq!(r.generations, 12);
    assert_eq!(r.populations.len(), 3);
    // Barriers after generations 3, 6 and 9 on each island, one incoming ring edge each; the
    // first island to get there may find no deposit yet, so up to 9 records.
    assert!(
        !r.migrations.is_empty() && r.migrations.len() <= 9,
        "{:?}",
        r.migrations
    );
    assert!(r
        .migrations
        .iter()
        .all(|m| [3, 6, 9].contains(&m.generation) && m.count == 2));
    assert_eq!(r.evaluations, 57 * 13);
    assert!(events
        .iter()
        .any(|e| e.message.contains("not reproducible")));
    assert_eq!(r.hypervolume_history.len(), 13);
    assert!(r.hypervolume > 0.0);
}
