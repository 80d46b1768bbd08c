//! The ask/tell contract, parameter validation, checkpoint round trips, fitness swaps and
//! migration (islands), for every algorithm.

mod algo_support;

use algo_support::*;
use ascent_moo::algo::{
    build, restore, AlgoError, AlgorithmSpec, Individual, Island, IslandState, MigrationRate,
    MoeadParams, Nsga2Params, ReplacementPolicy, SelectionPolicy, TabuParams, WeightGeneration,
};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::{Bounds, Problem};

fn zdt1() -> Benchmark {
    Benchmark::new(BenchmarkKind::Zdt1)
}

fn field_of(e: &AlgoError) -> String {
    match e {
        AlgoError::InvalidParameter { field, .. } => field.clone(),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn population_rules_are_typed_errors() {
    let b = zdt1().bounds().clone();
    let e = build(&nsga2(), &b, 2, 10, 0).err().unwrap();
    assert_eq!(
        e.to_string(),
        "population: must be >= 8 and a multiple of 4 for nsga2, got 10"
    );
    assert_eq!(
        field_of(&build(&nsga2(), &b, 2, 4, 0).err().unwrap()),
        "population"
    );
    assert_eq!(
        field_of(&build(&tabu(), &b, 2, 6, 0).err().unwrap()),
        "population"
    );
    // Grid weights: 100 is not C(H+2, 2); nearest are 91 (H = 12) and 105 (H = 13).
    let e = build(&moead(), &b, 3, 100, 0).err().unwrap();
    assert_eq!(field_of(&e), "population");
    assert!(e.to_string().contains("91 or 105"), "{e}");
    assert!(build(&moead(), &b, 3, 105, 0).is_ok());
    // Any size with low-discrepancy weights, but T must be < population.
    let ld = AlgorithmSpec::Moead(MoeadParams {
        weight_generation: WeightGeneration::LowDiscrepancy,
        ..Default::default()
    });
    assert!(build(&ld, &b, 3, 100, 0).is_ok());
    let e = build(&ld, &b, 2, 20, 0).err().unwrap();
    assert_eq!(field_of(&e), "neighbours", "{e}");
    assert!(build(&nsga2(), &b, 1, 8, 0).is_err(), "single objective");
}

#[test]
fn parameter_ranges_are_typed_errors() {
    let b = zdt1().bounds().clone();
    let cases: Vec<(AlgorithmSpec, &str)> = vec![
        (
            AlgorithmSpec::Nsga2(Nsga2Params {
                cr: 1.5,
                ..Default::default()
            }),
            "cr",
        ),
        (
            AlgorithmSpec::Nsga2(Nsga2Params {
                m: -0.1,
                ..Default::default()
            }),
            "m",
        ),
        (
            AlgorithmSpec::Nsga2(Nsga2Params {
                eta_c: 0.5,
                ..Default::default()
            }),
            "eta_c",
        ),
        (
            AlgorithmSpec::Nsga2(Nsga2Params {
                eta_m: f64::NAN,
                ..Default::default()
            }),
            "eta_m",
        ),
        (
            AlgorithmSpec::Nsga2Tabu(TabuParams {
                reintro_interval: 0,
                ..Default::default()
            }),
            "reintro_interval",
        ),
        (
            AlgorithmSpec::Moead(MoeadParams {
                realb: 2.0,
                ..Default::default()
            }),
            "realb",
        ),
        (
            AlgorithmSpec::Moead(MoeadParams {
                cr: -1.0,
                ..Default::default()
            }),
            "cr",
        ),
        (
            AlgorithmSpec::Moead(MoeadParams {
                f: 1.1,
                ..Default::default()
            }),
            "f",
        ),
        (
            AlgorithmSpec::Moead(MoeadParams {
                neighbours: 1,
                ..Default::default()
            }),
            "neighbours",
        ),
        (
            AlgorithmSpec::MoeadSequential(MoeadParams {
                neighbours: 200,
                ..Default::default()
            }),
            "neighbours",
        ),
    ];
    for (spec, field) in cases {
        let e = build(&spec, &b, 2, 100, 0)
            .err()
            .unwrap_or_else(|| panic!("{spec:?}"));
        assert_eq!(field_of(&e), field, "{e}");
    }
    let bad = Bounds {
        lower: vec![0.0, 2.0],
        upper: vec![1.0, 1.0],
    };
    let e = build(&nsga2(), &bad, 2, 8, 0).err().unwrap();
    assert!(
        matches!(e, AlgoError::InvalidBounds(_)) && e.to_string().contains("lower[1]"),
        "{e}"
    );
}

/// JSON form: tag, kebab-case names, PaGMO defaults for missing fields, unknown fields refused.
#[test]
fn spec_json() {
    let s: AlgorithmSpec = serde_json::from_str(r#"{"algorithm":"nsga2"}"#).unwrap();
    assert_eq!(
        s,
        AlgorithmSpec::Nsga2(Nsga2Params {
            cr: 0.95,
            eta_c: 10.0,
            m: 0.01,
            eta_m: 50.0,
            constraint: None,
        })
    );
    let s: AlgorithmSpec = serde_json::from_str(
        r#"{"algorithm":"moead-sequential","neighbours":10,"weight_generation":"low-discrepancy"}"#,
    )
    .unwrap();
    match s {
        AlgorithmSpec::MoeadSequential(p) => {
            assert_eq!(p.neighbours, 10);
            assert_eq!(p.weight_generation, WeightGeneration::LowDiscrepancy);
            assert_eq!(
                (p.cr, p.f, p.eta_m, p.realb, p.limit),
                (1.0, 0.5, 20.0, 0.9, 2)
            );
            assert!(p.preserve_diversity);
        }
        other => panic!("{other:?}"),
    }
    assert!(serde_json::from_str::<AlgorithmSpec>(r#"{"algorithm":"nsga2","crr":0.9}"#).is_err());
    assert!(serde_json::from_str::<AlgorithmSpec>(r#"{"algorithm":"nsga3"}"#).is_err());
    let t: AlgorithmSpec = serde_json::from_str(r#"{"algorithm":"nsga2-tabu-reintro"}"#).unwrap();
    assert_eq!(t, reintro());
    for spec in all_specs() {
        let j = serde_json::to_string(&spec).unwrap();
        assert_eq!(serde_json::from_str::<AlgorithmSpec>(&j).unwrap(), spec);
    }
}

#[test]
fn ask_tell_contract() {
    let p = zdt1();
    for spec in all_specs() {
        let mut a = build(&spec, p.bounds(), 2, 24, 5).unwrap();
        assert!(matches!(a.tell(vec![]), Err(AlgoError::NoPendingAsk)));
        let xs = a.ask();
        assert_eq!(xs.len(), 24, "initial population");
        for x in &xs {
            assert!(p.bounds().check(x).is_ok());
        }
        assert_eq!(a.ask(), xs, "repeated ask returns the same batch");
        let fs = evaluate(&p, &xs);
        assert!(matches!(
            a.tell(fs[..3].to_vec()),
            Err(AlgoError::BatchLength {
                expected: 24,
                got: 3
            })
        ));
        let mut bad = fs.clone();
        bad[4] = vec![1.0];
        assert!(matches!(
            a.tell(bad),
            Err(AlgoError::ObjectiveCount { index: 4, .. })
        ));
        let mut nan = fs.clone();
        nan[2][1] = f64::NAN;
        let e = a.tell(nan).unwrap_err();
        assert!(
            matches!(
                e,
                AlgoError::NonFinite {
                    index: 2,
                    objective: 1,
                    ..
                }
            ),
            "{e}"
        );
        assert!(a.is_pending(), "a refused tell changes nothing");
        a.tell(fs).unwrap();
        assert_eq!(a.generation(), 0);
        assert_eq!(a.population().len(), 24);
        let want = if matches!(spec, AlgorithmSpec::MoeadSequential(_)) {
            1
        } else {
            24
        };
        assert_eq!(a.ask().len(), want, "{}", spec.name());
        assert!(matches!(a.replace_fitness(vec![]), Err(AlgoError::Busy(_))));
        let xs = a.ask();
        a.tell(evaluate(&p, &xs)).unwrap();
        run_to(a.as_mut(), &p, 3);
        assert_eq!(a.generation(), 3);
        assert_eq!(a.evaluations(), 24 * 4);
    }
}

/// Checkpoint at awkward moments (mid sequential generation, with an ask pending, with a
/// best-kill refill queued), serialise to a JSON string and back, and continue both: every
/// later batch and the final state must be bit-identical.
#[test]
fn state_round_trip_is_bit_identical() {
    let p = zdt1();
    for spec in all_specs() {
        for pending in [false, true] {
            let mut a = build(&spec, p.bounds(), 2, 24, 9).unwrap();
            run_to(a.as_mut(), &p, 6);
            if matches!(spec, AlgorithmSpec::MoeadSequential(_)) {
                for _ in 0..7 {
                    step(a.as_mut(), &p);
                }
            }
            a.reinitialise(&[1, 3]).unwrap();
            if pending {
                let _ = a.ask();
            }
            let text = serde_json::to_string(&a.state()).unwrap();
            let value: serde_json::Value = serde_json::from_str(&text).unwrap();
            let mut b = restore(&spec, &value).unwrap();
            assert_eq!(b.state(), a.state(), "{}", spec.name());
            for _ in 0..40 {
                let xa = a.ask();
                let xb = b.ask();
                let bits = |v: &[Vec<f64>]| -> Vec<u64> {
                    v.iter().flatten().map(|x| x.to_bits()).collect()
                };
                assert_eq!(bits(&xa), bits(&xb), "{}", spec.name());
                let f = evaluate(&p, &xa);
                a.tell(f.clone()).unwrap();
                b.tell(f).unwrap();
            }
            assert_eq!(a.state(), b.state(), "{}", spec.name());
            assert_eq!(a.population(), b.population());
            assert_eq!(a.archive(), b.archive());
        }
    }
    // Wrong spec or garbage is a typed error.
    let a = run(&nsga2(), &p, 8, 1, 1);
    assert!(matches!(
        restore(&tabu(), &a.state()),
        Err(AlgoError::State(_))
    ));
    assert!(matches!(
        restore(&moead(), &a.state()),
        Err(AlgoError::State(_))
    ));
    assert!(matches!(
        restore(&nsga2(), &serde_json::json!({"x": 1})),
        Err(AlgoError::State(_))
    ));
}

/// Stage switch: swapping the objectives (f1, f2) -> (f2, f1) must leave the same individuals
/// and a memory consistent with the new fitness (every archive member non-dominated; MOEA/D's
/// ideal point the new minimum).
#[test]
fn replace_fitness_reranks_memory() {
    let p = zdt1();
    for spec in all_specs() {
        let mut a = run(&spec, &p, 24, 10, 2);
        let xs: Vec<Vec<f64>> = a.population().iter().map(|i| i.x.clone()).collect();
        let mut f: Vec<Vec<f64>> = a
            .population()
            .iter()
            .map(|i| vec![i.f[1], i.f[0]])
            .collect();
        f.extend(a.archive().iter().map(|i| vec![i.f[1], i.f[0]]));
        a.replace_fitness(f).unwrap();
        let xs2: Vec<Vec<f64>> = a.population().iter().map(|i| i.x.clone()).collect();
        assert_eq!(xs, xs2, "{}: same individuals, same order", spec.name());
        let arch = a.archive().to_vec();
        for m in &arch {
            assert!(
                !arch
                    .iter()
                    .any(|o| ascent_moo::algo::pareto::dominates(&o.f, &m.f)),
                "{}: archive stays non-dominated",
                spec.name()
            );
        }
        // Population-only length also accepted; wrong length refused.
        let f: Vec<Vec<f64>> = a.population().iter().map(|i| i.f.clone()).collect();
        a.replace_fitness(f).unwrap();
        assert!(matches!(
            a.replace_fitness(vec![vec![0.0, 0.0]]),
            Err(AlgoError::BatchLength { .. })
        ));
        // And it keeps running.
        let g = a.generation();
        run_to(a.as_mut(), &p, g + 2);
    }
}

fn ind(x0: f64, f: [f64; 2]) -> Individual {
    let mut x = vec![0.0; 30];
    x[0] = x0;
    Individual { x, f: f.to_vec() }
}

/// MOEA/D replacement goes through subproblems: the weight vectors never move, a migrant lands
/// on the subproblem whose Tchebycheff value it improves most, and fair replacement refuses a
/// migrant that improves none.
#[test]
fn moead_immigrants_keep_weight_association() {
    let p = zdt1();
    let mut a = build(&moead(), p.bounds(), 2, 24, 4).unwrap();
    run_to(a.as_mut(), &p, 30);
    let mut island = Island::new(0, a, 77);
    let before: Vec<Individual> = island.population().to_vec();
    // A perfect point for weight (0, 1)-ish end of the front: f = (1, 0) is the ZDT1 optimum at
    // x = (1, 0, ..., 0).
    let x = {
        let mut x = vec![0.0; 30];
        x[0] = 1.0;
        x
    };
    let star = Individual {
        f: p.fitness(&x).unwrap(),
        x,
    };
    let n = island
        .replace_with(std::slice::from_ref(&star), ReplacementPolicy::Fair)
        .unwrap();
    assert_eq!(n, 1);
    let after = island.population().to_vec();
    let changed: Vec<usize> = (0..24).filter(|&i| after[i] != before[i]).collect();
    assert_eq!(changed.len(), 1, "exactly one subproblem replaced");
    assert_eq!(after[changed[0]], star);
    // Weight of that slot favours f1 = 1, f2 = 0: the weight on f2 is the largest possible
    // Tchebycheff preference for small f2 — i.e. the slot's weight has w2 >= w1.
    let st = island.algorithm().state();
    let w = &st["weights"][changed[0]];
    assert!(w[1].as_f64().unwrap() >= w[0].as_f64().unwrap(), "{w}");
    // Every other member is untouched, in place: the association survives.
    for i in (0..24).filter(|i| *i != changed[0]) {
        assert_eq!(after[i], before[i]);
    }
    // A hopeless migrant is refused by fair, forced in by worst.
    let junk = ind(0.5, [50.0, 50.0]);
    assert_eq!(
        island
            .replace_with(std::slice::from_ref(&junk), ReplacementPolicy::Fair)
            .unwrap(),
        0
    );
    assert_eq!(
        island
            .replace_with(std::slice::from_ref(&junk), ReplacementPolicy::Worst)
            .unwrap(),
        1
    );
    // Bad migrants are typed errors.
    let e = island
        .replace_with(&[ind(2.0, [0.0, 0.0])], ReplacementPolicy::Random)
        .unwrap_err();
    assert!(
        matches!(e, AlgoError::InvalidMigrant { index: 0, .. }),
        "{e}"
    );
}

/// Selection policies on an NSGA-II island; best-kill re-initialises the emigrants' slots and
/// the next ask evaluates exactly those, without completing a generation.
#[test]
fn island_selection_and_best_kill() {
    let p = zdt1();
    let a = run(&nsga2(), &p, 24, 20, 8);
    let mut island = Island::new(3, a, 5);
    let order = island.algorithm().best_order();
    let best = island
        .select_migrants(SelectionPolicy::Best, MigrationRate::Count(3))
        .unwrap();
    let want: Vec<Individual> = order[..3]
        .iter()
        .map(|&i| island.population()[i].clone())
        .collect();
    assert_eq!(best, want);
    let r1 = island
        .select_migrants(SelectionPolicy::Random, MigrationRate::Fraction(0.25))
        .unwrap();
    assert_eq!(r1.len(), 6);
    let g = island.algorithm().generation();
    let killed = island
        .select_migrants(SelectionPolicy::BestKill, MigrationRate::Count(2))
        .unwrap();
    assert_eq!(killed, want[..2].to_vec());
    let xs = island.algorithm_mut().ask();
    assert_eq!(xs.len(), 2, "only the re-initialised slots are evaluated");
    assert!(matches!(
        island.select_migrants(SelectionPolicy::Best, MigrationRate::Count(1)),
        Err(AlgoError::Busy(_))
    ));
    island.algorithm_mut().tell(evaluate(&p, &xs)).unwrap();
    assert_eq!(island.algorithm().generation(), g);
    for k in &killed {
        assert!(!island.population().contains(k), "killed members are gone");
    }
    // Island state round trip.
    let s: IslandState =
        serde_json::from_str(&serde_json::to_string(&island.state()).unwrap()).unwrap();
    let mut copy = Island::restore(&s).unwrap();
    assert_eq!(copy.id(), 3);
    let m1 = island
        .select_migrants(SelectionPolicy::Random, MigrationRate::Count(4))
        .unwrap();
    let m2 = copy
        .select_migrants(SelectionPolicy::Random, MigrationRate::Count(4))
        .unwrap();
    assert_eq!(m1, m2);
}

/// NSGA-II-tabu: the tabu list is non-dominated and disjoint from the population (the
/// examination rule), and reintro puts one back every 5 generations.
#[test]
fn tabu_list_is_kept_out_of_the_population() {
    let p = zdt1();
    let a = run(&tabu(), &p, 24, 30, 3);
    assert!(!a.archive().is_empty() && a.archive().len() <= 24);
    for t in a.archive() {
        assert!(
            !a.population().iter().any(|i| i.x == t.x),
            "tabu member in population"
        );
        assert!(!a
            .archive()
            .iter()
            .any(|o| ascent_moo::algo::pareto::dominates(&o.f, &t.f)));
    }
    // Tabu start delayed: no tabu list before generation 10.
    let late = AlgorithmSpec::Nsga2Tabu(TabuParams {
        tabu_start_generation: 10,
        ..Default::default()
    });
    let b = run(&late, &p, 24, 9, 3);
    assert!(b.archive().is_empty());
    assert_eq!(
        b.population(),
        run(&nsga2(), &p, 24, 9, 3).population(),
        "plain NSGA-II until then"
    );
    // The first update examines the whole pool: the tabu list is then the non-dominated set that
    // plain NSGA-II keeps at generation 10 (same draws so far).
    let b = run(&late, &p, 24, 10, 3);
    let plain = run(&nsga2(), &p, 24, 10, 3);
    let mut want = ascent_moo::algo::pareto::non_dominated(plain.population());
    let mut got = b.archive().to_vec();
    let key = |i: &Individual| i.x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    want.sort_by_key(key);
    got.sort_by_key(key);
    assert!(!got.is_empty());
    assert_eq!(got, want);
    // Reintro: identical to tabu (same seed) until generation 5 completes; then one tabu
    // member, chosen at random, moves back into the population.
    let t5 = run(&tabu(), &p, 24, 5, 3);
    let r4 = run(&reintro(), &p, 24, 4, 3);
    let t4 = run(&tabu(), &p, 24, 4, 3);
    assert_eq!(r4.population(), t4.population());
    let r5 = run(&reintro(), &p, 24, 5, 3);
    assert_eq!(r5.archive().len() + 1, t5.archive().len());
    let moved: Vec<&Individual> = t5
        .archive()
        .iter()
        .filter(|t| !r5.archive().contains(t))
        .collect();
    assert_eq!(moved.len(), 1);
    assert!(
        r5.population().contains(moved[0]),
        "the reintroduced member is in the population"
    );
    for t in r5.archive() {
        assert!(!r5.population().iter().any(|i| i.x == t.x));
    }
}

#[test]
fn front_is_non_dominated_and_in_bounds() {
    let p = Benchmark::new(BenchmarkKind::Dtlz2);
    for spec in all_specs() {
        let pop = if matches!(
            spec,
            AlgorithmSpec::Moead(_) | AlgorithmSpec::MoeadSequential(_)
        ) {
            105
        } else {
            104
        };
        let a = run(&spec, &p, pop, 5, 1);
        let f = a.front();
        assert!(!f.is_empty());
        for i in &f {
            assert!(p.bounds().check(&i.x).is_ok());
            assert!(!f
                .iter()
                .any(|o| ascent_moo::algo::pareto::dominates(&o.f, &i.f)));
        }
    }
}

/// A tampered checkpoint is a typed error, never a panic.
#[test]
fn tampered_state_is_refused() {
    let p = zdt1();
    let m = run(&moead(), &p, 24, 3, 1);
    let mut s = m.state();
    s["neigh"][0][1] = serde_json::json!(999);
    assert!(matches!(restore(&moead(), &s), Err(AlgoError::State(_))));
    let mut s = m.state();
    s["pop"][2]["x"][0] = serde_json::json!(7.5);
    let e = restore(&moead(), &s).err().unwrap();
    assert!(e.to_string().contains("population[2].x"), "{e}");
    let n = run(&nsga2(), &p, 8, 3, 1);
    let mut s = n.state();
    s["pop"][1]["f"] = serde_json::json!([1.0]);
    assert!(matches!(restore(&nsga2(), &s), Err(AlgoError::State(_))));
    let mut s = n.state();
    s["pop"].as_array_mut().unwrap().pop();
    assert!(matches!(restore(&nsga2(), &s), Err(AlgoError::State(_))));
}

/// A variable with lower == upper is allowed and stays fixed through every operator.
#[test]
fn fixed_variable_stays_fixed() {
    let p = zdt1();
    let mut b = p.bounds().clone();
    b.lower[3] = 0.25;
    b.upper[3] = 0.25;
    for spec in all_specs() {
        let mut a = build(&spec, &b, 2, 24, 1).unwrap();
        for _ in 0..30 {
            let xs = a.ask();
            assert!(xs.iter().all(|x| x[3] == 0.25), "{}", spec.name());
            let f = evaluate(&p, &xs);
            a.tell(f).unwrap();
        }
    }
}

/// A stage switch may change the number of objectives (2 -> 3 here: ZDT1 plus f3 = x2). The
/// members stay the same; MOEA/D regenerates its weights for 3 objectives and re-assigns the
/// members to them; later tells must have 3 objectives. A population the new grid cannot make
/// is refused with an error naming `population`.
#[test]
fn stage_switch_to_three_objectives() {
    let p = zdt1();
    let f3 = |x: &[f64]| {
        let mut f = p.fitness(x).unwrap();
        f.push(x[1]);
        f
    };
    for spec in all_specs() {
        let moead_like = matches!(
            spec,
            AlgorithmSpec::Moead(_) | AlgorithmSpec::MoeadSequential(_)
        );
        // 21 = C(20+1, 1) = C(5+2, 2): a grid size for both 2 and 3 objectives.
        let n = if moead_like { 21 } else { 24 };
        let mut a = run(&spec, &p, n, 5, 4);
        let key = |i: &Individual| i.x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        let mut before: Vec<Vec<u64>> = a.population().iter().map(key).collect();
        let mut f: Vec<Vec<f64>> = a.population().iter().map(|i| f3(&i.x)).collect();
        f.extend(a.archive().iter().map(|i| f3(&i.x)));
        a.replace_fitness(f).unwrap();
        assert_eq!(a.n_obj(), 3);
        let mut after: Vec<Vec<u64>> = a.population().iter().map(key).collect();
        before.sort();
        after.sort();
        assert_eq!(before, after, "{}: same members", spec.name());
        for i in a.population().iter().chain(a.archive()) {
            assert_eq!(i.f, f3(&i.x), "{}", spec.name());
        }
        if moead_like {
            let st = a.state();
            assert_eq!(st["weights"][0].as_array().unwrap().len(), 3);
            let ideal: Vec<f64> = st["ideal"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            for (k, z) in ideal.iter().enumerate() {
                let min = a
                    .population()
                    .iter()
                    .chain(a.archive())
                    .map(|i| i.f[k])
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(*z, min);
            }
        }
        let xs = a.ask();
        let two: Vec<Vec<f64>> = xs.iter().map(|x| p.fitness(x).unwrap()).collect();
        assert!(matches!(
            a.tell(two),
            Err(AlgoError::ObjectiveCount { expected: 3, .. })
        ));
        a.tell(xs.iter().map(|x| f3(x)).collect()).unwrap();
        for _ in 0..30 {
            let xs = a.ask();
            a.tell(xs.iter().map(|x| f3(x)).collect()).unwrap();
        }
        assert!(a.population().iter().all(|i| i.f.len() == 3));
    }
    let mut m = run(&moead(), &p, 24, 2, 1);
    let f: Vec<Vec<f64>> = m.population().iter().map(|i| f3(&i.x)).collect();
    let e = m.replace_fitness(f).unwrap_err();
    assert!(e.to_string().starts_with("population:"), "{e}");
}
