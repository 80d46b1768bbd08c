//! Problem specs, their bounds check and the problems built from them.

use ascent_problems::{build_problem, check_bounds, BenchmarkSpec, ProblemSpec};
use ascent_proto::pb;
use ascent_shared::Bounds;

fn zdt1() -> ProblemSpec {
    ProblemSpec {
        benchmark: Some(BenchmarkSpec {
            name: "zdt1".into(),
            dim: 0,
            n_obj: 0,
        }),
        ascent: None,
        bounds: None,
    }
}

#[test]
fn bounds_errors_name_the_entry() {
    let field = |b: Bounds| check_bounds("problem.bounds", &b).unwrap_err().field;
    let mut b = Bounds::uniform(3, 0.0, 1.0);
    b.lower[2] = f64::NAN;
    assert_eq!(field(b), "problem.bounds.lower[2]");
    let mut b = Bounds::uniform(3, 0.0, 1.0);
    b.upper[1] = f64::INFINITY;
    assert_eq!(field(b), "problem.bounds.upper[1]");
    let mut b = Bounds::uniform(3, 0.0, 1.0);
    b.lower[0] = 2.0;
    assert_eq!(field(b), "problem.bounds.lower[0]");
    let mut b = Bounds::uniform(3, 0.0, 1.0);
    b.upper.pop();
    assert_eq!(field(b), "problem.bounds.upper");
    assert_eq!(field(Bounds::uniform(0, 0.0, 1.0)), "problem.bounds");
    // A fixed variable is allowed.
    check_bounds("b", &Bounds::uniform(2, 0.5, 0.5)).unwrap();
}

#[test]
fn benchmarks_build_with_their_conventional_sizes() {
    let p = build_problem(&zdt1()).unwrap();
    assert_eq!(p.bounds().dim(), 30);
    assert_eq!(p.raw_names(), ["f1", "f2"]);
    assert_eq!(p.default_objectives(), ["f1", "f2"]);
    let e = p.evaluate(&vec![0.0; 30]).unwrap();
    assert!(e.feasible);
    assert_eq!(e.raw.len(), 2);
    // Job bounds narrower than the benchmark's are checked on evaluation.
    let mut s = zdt1();
    s.bounds = Some(Bounds::uniform(30, 0.0, 0.5));
    let p = build_problem(&s).unwrap();
    assert!(p.evaluate(&vec![0.75; 30]).is_err());
    // Bounds of the wrong dimension are refused.
    s.bounds = Some(Bounds::uniform(29, 0.0, 0.5));
    let e = build_problem(&s).err().unwrap();
    assert_eq!(e.field, "problem.bounds", "{e}");
}

#[test]
fn specs_need_exactly_one_kind() {
    let mut s = zdt1();
    s.benchmark = None;
    assert_eq!(build_problem(&s).err().unwrap().field, "problem");
    let mut s = zdt1();
    s.benchmark.as_mut().unwrap().name = "zdt9".into();
    assert_eq!(
        build_problem(&s).err().unwrap().field,
        "problem.benchmark.name"
    );
    let mut s = zdt1();
    s.ascent = Some(Default::default());
    assert_eq!(build_problem(&s).err().unwrap().field, "problem");
    let mut s = zdt1();
    s.benchmark = None;
    s.ascent = Some(Default::default());
    assert_eq!(
        build_problem(&s).err().unwrap().field,
        "problem.ascent.phase"
    );
}

#[test]
fn specs_round_trip_through_protobuf() {
    let mut s = zdt1();
    s.bounds = Some(Bounds::uniform(30, 0.0, 0.5));
    assert_eq!(ProblemSpec::try_from(s.to_pb()).unwrap(), s);
    let a: ProblemSpec = serde_json::from_str(
        r#"{"ascent": {"phase": "take-off", "nodes": 4, "constraints": {"q_max_pa": 5e4},
            "bounds": {"alpha_deg": [0.0, 3.5]}}}"#,
    )
    .unwrap();
    let p = a.to_pb();
    match &p.kind {
        Some(pb::problem_spec::Kind::Ascent(t)) => {
            assert_eq!(t.phase, "take-off");
            assert_eq!(t.nodes, 4);
            assert_eq!(t.constraints.get("q_max_pa"), Some(&5e4));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(ProblemSpec::try_from(p).unwrap(), a);
    let e = ProblemSpec::try_from(pb::ProblemSpec {
        kind: None,
        bounds: None,
    })
    .unwrap_err();
    assert_eq!(e.field, "problem");
}
