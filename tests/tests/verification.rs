//! End to end: an ascent job's result carries the verification of its best and competitive
//! individuals, computed by real worker processes as ordinary evaluations (issue #23 E). The
//! reference is the same verification computed in-process by the simulator crate
//! (`ascent_shared::verification::verify`): the workers' re-flights must give the same bits.

use ascent_e2e::{job, run_job, Cluster};
use ascent_proto::pb;
use ascent_shared::ascent::AscentConfig;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ascent_result_carries_a_verification_equal_to_the_local_one() {
    let spec = job(r#"
        name = "e2e-verification"
        seed = 1501949093
        [problem.ascent]
        phase = "acceleration"
        parameter_set = "gamma-law"
        nodes = 4
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 8
        [[stages]]
        start_generation = 0
        objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim"]
        [stop]
        generations = 2
        "#);
    let cluster = Cluster::start(2, 1, &[]).await;
    let mut c = cluster.client().await;
    let (r, events) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert!(events
        .iter()
        .any(|e| e.message.starts_with("verifying the result")));
    assert_eq!(
        r.fitness_version,
        ascent_shared::objectives::FITNESS_VERSION
    );
    assert!(!r.verification.is_empty() && r.verification.len() <= 2);
    assert!(r.verification[0].role.starts_with("best"));
    assert_eq!(r.verification_quantities.len(), 8);
    assert!(r.message.contains("verification ("), "{}", r.message);
    let cfg: AscentConfig = serde_json::from_value(serde_json::json!({
        "phase": "acceleration",
        "parameter_set": "gamma-law",
        "nodes": 4
    }))
    .unwrap();
    for v in &r.verification {
        let names: Vec<&str> = v.reflights.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "half-step",
                "quarter-step",
                "density+1%",
                "thrust-point+1m",
                "thrust-point-1m",
                "mass+0.5%"
            ]
        );
        let x = &v.individual.as_ref().unwrap().x;
        let local = ascent_shared::verification::verify(&cfg, None, x).unwrap();
        assert_eq!(local.robust, v.robust);
        assert_eq!(local.verdict, v.verdict);
        for (a, b) in local.reflights.iter().zip(&v.reflights) {
            let bits = |xs: &[f64]| xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.flown.values), bits(&b.values), "{}", a.name);
            assert_eq!(a.flown.feasible, b.feasible);
        }
        assert_eq!(
            local
                .nominal
                .values
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>(),
            v.nominal.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
    // Benchmarks carry none.
    let zdt = job(r#"
        name = "e2e-zdt-no-verification"
        seed = 7
        [problem.benchmark]
        name = "zdt1"
        dim = 6
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 8
        [stop]
        generations = 2
        "#);
    let (z, _) = run_job(&mut c, &zdt, |_| {}).await;
    assert_eq!(z.state, pb::JobState::Succeeded as i32, "{}", z.message);
    assert!(z.verification.is_empty());
}

/// An ascent job with `[refine]` (objective 0 = the energy cost, constraint 1 = the penalty
/// sum): the refined best point is verified too, as "best, refined" when it beats the final
/// stage's best, "refined" otherwise (or the role of the same individual gets ", refined"),
/// and the verified individual is the refinement's best point.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ascent_refinement_best_is_verified() {
    let spec = job(r#"
        name = "e2e-verification-refine"
        seed = 1501949093
        [problem.ascent]
        phase = "acceleration"
        parameter_set = "gamma-law"
        nodes = 4
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 8
        [[stages]]
        start_generation = 0
        objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim"]
        [stop]
        generations = 2
        [refine]
        evaluations = 60
        objective = 0
        constraint = 1
        "#);
    let cluster = Cluster::start(2, 1, &[]).await;
    let mut c = cluster.client().await;
    let t0 = std::time::Instant::now();
    let (r, _) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    let rf = r.refinement.as_ref().expect("refinement");
    let best = &rf.points[rf.best as usize];
    let roles: Vec<&str> = r.verification.iter().map(|v| v.role.as_str()).collect();
    eprintln!(
        "{:.1} s: refinement {} evaluations, {} iterations, objective {} -> {}, constraint {} -> {}; verification roles {roles:?}",
        t0.elapsed().as_secs_f64(),
        rf.evaluations,
        rf.iterations,
        best.start_objective,
        best.objective,
        best.start_constraint,
        best.constraint
    );
    assert!(rf.evaluations <= 60 && rf.evaluations > 0);
    assert!(!r.verification.is_empty() && r.verification.len() <= 3);
    let refined: Vec<&pb::Verification> = r
        .verification
        .iter()
        .filter(|v| v.role.ends_with("refined"))
        .collect();
    assert_eq!(refined.len(), 1, "{roles:?}");
    assert_eq!(refined[0].individual.as_ref().unwrap().x, best.x);
}
