//! End-to-end tests of the local refinement after the global stages (`[refine]`, docs/jobs.md)
//! with a real coordinator and real worker processes: a g06 job (NSGA-II on the objective f
//! and the total violation v, then a feasibility-first pattern search from the best front
//! members) gives the same result bit for bit with one worker and with two, its polls reach
//! the workers as one batch per iteration, its progress events carry the refinement, and its
//! result's refinement section holds the start and refined points.

use ascent_e2e::{job, result_hash, run_job, Cluster};
use ascent_proto::pb;
use ascent_shared::benchmarks::G06_F_STAR;
use std::time::Instant;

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
        algorithm = "pattern-search"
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
/// refinement included; the refinement reaches g06's optimum f* = -6961.81387558015 (Floudas
/// and Pardalos 1987; CEC 2006 problem g06, Liang et al. 2006) within 0.05 with v = 0, within
/// its budget, and its points are feasible.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn refine_g06_same_result_on_one_and_two_workers() {
    let spec = job(&g06_refine_toml(30, 10_000, 2));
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
        assert_eq!(rf.algorithm, "pattern-search");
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
        assert!((best.objective - G06_F_STAR).abs() < 0.05, "{best:?}");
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
            .starts_with("refinement: pattern-search from the 2 best")));
        assert!(r.message.contains("refinement:"), "{}", r.message);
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
}
