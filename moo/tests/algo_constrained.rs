//! Deb's constrained domination in NSGA-II (`params = { constraint = <objective index> }`;
//! Deb 2000, "An efficient constraint handling method for genetic algorithms"; Deb, Pratap,
//! Agarwal and Meyarivan 2002, section VI) on the constrained bi-objective test problems of
//! Deb 2001 / Deb et al. 2002: CONSTR, TNK (Tanaka et al. 1995) and SRN (Srinivas and Deb
//! 1994). Each island optimises (f1, f2, v), v the total violation, with `constraint = 2`; the
//! IGD of the final population's feasible members (f1, f2) against the true front sampled at
//! 500 points (TNK: the non-dominated part of g1 = 0 inside g2 <= 0, sampled at 10,000 angles)
//! must stay below a bound set from the measured values (fixed seeds, deterministic). The same
//! runs without the option (plain Pareto ranking of (f1, f2, v)) are printed for comparison.

mod algo_support;

use algo_support::*;
use ascent_moo::algo::indicators::igd;
use ascent_moo::algo::pareto;
use ascent_moo::algo::{build, AlgorithmSpec, Nsga2Params};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::Problem;

const SEEDS: std::ops::RangeInclusive<u64> = 1..=5;

/// The benchmark seen as three objectives (f1, f2, v): the first three raw components.
struct ThreeObjectives(Benchmark);

impl Problem for ThreeObjectives {
    fn name(&self) -> String {
        self.0.kind().name().to_string()
    }
    fn n_obj(&self) -> usize {
        3
    }
    fn bounds(&self) -> &ascent_shared::Bounds {
        self.0.bounds()
    }
    fn fitness(&self, x: &[f64]) -> Result<Vec<f64>, ascent_shared::EvalError> {
        Ok(self.0.fitness(x)?[..3].to_vec())
    }
}

fn spec(constraint: Option<usize>) -> AlgorithmSpec {
    AlgorithmSpec::Nsga2(Nsga2Params {
        constraint,
        ..Nsga2Params::default()
    })
}

/// IGD of the feasible population members' (f1, f2) after `gens` generations of a population
/// of 100, per seed; and the feasible count.
fn igds(kind: BenchmarkKind, constraint: Option<usize>, gens: u64) -> Vec<(f64, usize)> {
    let p = ThreeObjectives(Benchmark::new(kind));
    let truth = p.0.pareto_front(500);
    SEEDS
        .map(|seed| {
            let a = run(&spec(constraint), &p, 100, gens, seed);
            let feasible: Vec<Vec<f64>> = a
                .population()
                .iter()
                .filter(|i| i.f[2] == 0.0)
                .map(|i| i.f[..2].to_vec())
                .collect();
            (igd(&feasible, &truth), feasible.len())
        })
        .collect()
}

fn report(kind: BenchmarkKind, gens: u64) -> (f64, f64) {
    let with = igds(kind, Some(2), gens);
    let without = igds(kind, None, gens);
    let max = |v: &[(f64, usize)]| v.iter().map(|x| x.0).fold(0.0, f64::max);
    let mean = |v: &[(f64, usize)]| v.iter().map(|x| x.0).sum::<f64>() / v.len() as f64;
    println!(
        "{} {gens} gens: constrained IGD mean {:.5} max {:.5} (feasible {:?}); plain (f1, f2, v) IGD mean {:.5} max {:.5} (feasible {:?})",
        kind.name(),
        mean(&with),
        max(&with),
        with.iter().map(|x| x.1).collect::<Vec<_>>(),
        mean(&without),
        max(&without),
        without.iter().map(|x| x.1).collect::<Vec<_>>(),
    );
    (mean(&with), max(&with))
}

/// CONSTR (Deb 2001; Deb et al. 2002), 250 generations: IGD < 0.03 on every seed (measured
/// max 0.0254, mean 0.0240; without the option 1.386 max, 17 of 100 feasible).
#[test]
fn val_constrained_nsga2_constr_igd() {
    let (_, max) = report(BenchmarkKind::Constr, 250);
    assert!(max < 0.03, "CONSTR IGD {max}");
}

/// TNK (Tanaka et al. 1995; Deb 2001), 250 generations: IGD < 0.01 on every seed (measured
/// max 0.0079, mean 0.0067; without the option 0.186 max, 4 to 8 of 100 feasible).
#[test]
fn val_constrained_nsga2_tnk_igd() {
    let (_, max) = report(BenchmarkKind::Tnk, 250);
    assert!(max < 0.01, "TNK IGD {max}");
}

/// SRN (Srinivas and Deb 1994; Deb 2001), 250 generations: IGD < 1.6 on every seed, in
/// objective units where the front spans about 218 in f1 and in f2 (measured max 1.385,
/// mean 1.205; without the option 68.3 max, 3 to 18 of 100 feasible).
#[test]
fn val_constrained_nsga2_srn_igd() {
    let (_, max) = report(BenchmarkKind::Srn, 250);
    assert!(max < 1.6, "SRN IGD {max}");
}

/// Without the option nothing changes: the default parameters serialise without a
/// `constraint` key (specs, states and checkpoints as before), `*_with(.., None)` are the
/// plain functions, and a run's state equals the state of a run built from the JSON of
/// before the option. With it: Deb's order on hand-made points, and an index outside the
/// objectives is refused naming `constraint`.
#[test]
fn constraint_option_off_is_unchanged_and_on_follows_deb() {
    let v = serde_json::to_value(spec(None)).unwrap();
    assert_eq!(
        v,
        serde_json::json!({"algorithm": "nsga2", "cr": 0.95, "eta_c": 10.0, "m": 0.01, "eta_m": 50.0})
    );
    let old: AlgorithmSpec = serde_json::from_str(r#"{"algorithm": "nsga2", "cr": 0.95}"#).unwrap();
    assert_eq!(old, spec(None));
    let p = ThreeObjectives(Benchmark::new(BenchmarkKind::Constr));
    let a = run(&spec(None), &p, 40, 20, 7);
    let b = run(&old, &p, 40, 20, 7);
    assert_eq!(a.state(), b.state());
    let pts = pop_f(a.as_ref());
    assert_eq!(
        pareto::rank_and_crowding_with(&pts, None),
        pareto::rank_and_crowding(&pts)
    );
    assert_eq!(
        pareto::select_best_n_with(&pts, 17, None),
        pareto::select_best_n(&pts, 17)
    );
    assert_eq!(
        pareto::sort_population_with(&pts, None),
        pareto::sort_population(&pts)
    );
    // (f1, f2, v): two feasible (one dominating the other), three infeasible, two of them
    // equally violating.
    let pts = vec![
        vec![1.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.5],
        vec![2.0, 2.0, 0.0],
        vec![5.0, 5.0, 0.2],
        vec![9.0, 0.0, 0.2],
        vec![0.5, 3.0, -1.0],
    ];
    let fr = pareto::constrained_sort(&pts, 2);
    assert_eq!(fr.fronts, vec![vec![0, 5], vec![2], vec![3, 4], vec![1]]);
    assert_eq!(fr.rank, vec![0, 3, 1, 2, 2, 0]);
    assert_eq!(pareto::select_best_n_with(&pts, 3, Some(2)), vec![0, 5, 2]);
    assert_eq!(pareto::sort_population_with(&pts, Some(2))[..3], [0, 5, 2]);
    let e = build(&spec(Some(3)), p.bounds(), 3, 40, 1)
        .err()
        .expect("refused");
    assert!(e.to_string().contains("constraint"), "{e}");
    let a = run(&spec(Some(2)), &p, 40, 5, 7);
    let state = a.state();
    assert_eq!(state["params"]["constraint"], serde_json::json!(2));
}
