//! End-to-end test of a short ascent job (the standard acceleration problem of thesis section
//! 7.1, shortened): workers return the simulator's full raw vector, the coordinator composes
//! each stage's objectives (here switching from the feasibility pair of case CH2 to Table 7.1's
//! f1, f2, f4 without re-evaluation), and the result equals a direct in-process run exactly.

use ascent_e2e::{direct_run, job, run_job, Cluster};
use ascent_proto::pb;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn short_ascent_job_matches_direct_run_and_reports_raw_objectives() {
    let spec = job(r#"
        name = "e2e-acceleration"
        seed = 3176319168
        [problem.ascent]
        phase = "acceleration"
        parameter_set = "alpha-phi"
        nodes = 4
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 8
        [[stages]]
        start_generation = 0
        objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf"]
        [[stages]]
        start_generation = 1
        objectives = ["f1", "f2", "f4"]
        [stop]
        generations = 2
        "#);
    let cluster = Cluster::start(2, 1, &[]).await;
    let mut c = cluster.client().await;
    let (r, events) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    assert_eq!(r.objectives, vec!["f1", "f2", "f4"]);
    assert!(
        events.iter().any(|e| e.message.starts_with("stage 1")),
        "no stage-switch event"
    );
    // Every result carries Table 7.1's evaluation objectives among the raw values.
    let idx = |n: &str| {
        r.raw_names
            .iter()
            .position(|m| m == n)
            .unwrap_or_else(|| panic!("no raw {n}"))
    };
    for n in [
        "f1", "f2", "f3", "f4", "f5", "f6", "f7", "c_E", "p_Emon", "p_q",
    ] {
        idx(n);
    }
    for i in &r.front {
        assert_eq!(i.raw.len(), r.raw_names.len());
        // The final-stage objectives are composed from the raw vector.
        assert_eq!(
            i.f,
            vec![i.raw[idx("f1")], i.raw[idx("f2")], i.raw[idx("f4")]]
        );
        assert!(i.f.iter().all(|v| v.is_finite()));
    }
    let (f, x) = direct_run(&spec);
    let rf: Vec<Vec<f64>> = r.front.iter().map(|i| i.f.clone()).collect();
    let rx: Vec<Vec<f64>> = r.front.iter().map(|i| i.x.clone()).collect();
    assert_eq!(rf, f);
    assert_eq!(rx, x);
    // The reported hypervolume against one computed here independently of the coordinator's
    // hypervolume code (slicing along the third objective, 2-D sweeps in each slab); equal up
    // to rounding (the summation orders differ).
    assert_eq!(r.reference_point.len(), 3);
    let expected = hypervolume_3d(&rf, &r.reference_point);
    assert!(expected > 0.0, "the front dominates no volume: {rf:?}");
    assert!(
        (r.hypervolume - expected).abs() <= 1e-10 * expected,
        "reported {} but the direct sum gives {expected}",
        r.hypervolume
    );
}

/// The area dominated by 2-D points (minimisation) up to `r`: sorted by the first objective,
/// each point that lowers the best second objective so far adds the rectangle between it, the
/// previous best and `r[0]`.
fn hypervolume_2d(points: &[[f64; 2]], r: [f64; 2]) -> f64 {
    let mut pts: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0] < r[0] && p[1] < r[1])
        .collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut best = r[1];
    let mut area = 0.0;
    for p in pts {
        if p[1] < best {
            area += (r[0] - p[0]) * (best - p[1]);
            best = p[1];
        }
    }
    area
}

/// The volume dominated by 3-D points (minimisation) up to `r`: between consecutive values of
/// the third objective, the slab's cross-section is the 2-D area of the points at or below it.
fn hypervolume_3d(points: &[Vec<f64>], r: &[f64]) -> f64 {
    let mut pts: Vec<&Vec<f64>> = points
        .iter()
        .filter(|p| p.iter().zip(r).all(|(a, b)| a < b))
        .collect();
    pts.sort_by(|a, b| a[2].total_cmp(&b[2]));
    let mut volume = 0.0;
    for k in 0..pts.len() {
        let top = if k + 1 < pts.len() {
            pts[k + 1][2]
        } else {
            r[2]
        };
        let below: Vec<[f64; 2]> = pts[..=k].iter().map(|p| [p[0], p[1]]).collect();
        volume += hypervolume_2d(&below, [r[0], r[1]]) * (top - pts[k][2]);
    }
    volume
}
