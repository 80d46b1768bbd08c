//! Convergence checks of the algorithms on the ZDT and DTLZ benchmarks (thesis section 6.4.1;
//! PaGMO's own ZDT1 figures). Every run is deterministic (fixed seeds 1..=10), so the
//! thresholds are fixed properties of this implementation: a change to an operator, the
//! survival or the replacement that costs convergence makes them fail.
//!
//! Hypervolume reference point (11, 11) for ZDT (PaGMO's convention) and (1.1, 1.1, 1.1) for
//! DTLZ2 (3 objectives). Population 100 (ZDT), 104 for the NSGA-II family and 105 (H = 13, as
//! the thesis used) for MOEA/D on DTLZ2; 250 generations.

mod algo_support;

use algo_support::*;
use ascent_moo::algo::hypervolume::hypervolume;
use ascent_moo::algo::indicators::igd;
use ascent_moo::algo::{
    build, AlgorithmSpec, Island, MigrationRate, ReplacementPolicy, SelectionPolicy,
};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::Problem;

const SEEDS: std::ops::RangeInclusive<u64> = 1..=10;

fn reference(kind: BenchmarkKind) -> Vec<f64> {
    if kind.is_zdt() {
        vec![11.0, 11.0]
    } else {
        vec![1.1, 1.1, 1.1]
    }
}

fn pop_for(kind: BenchmarkKind, spec: &AlgorithmSpec) -> usize {
    match (kind.is_zdt(), spec) {
        (true, _) => 100,
        (false, AlgorithmSpec::Moead(_) | AlgorithmSpec::MoeadSequential(_)) => 105,
        (false, _) => 104,
    }
}

/// Mean hypervolume of the front (population ∪ archive) over seeds 1..=10.
fn mean_hv(kind: BenchmarkKind, spec: &AlgorithmSpec, gens: u64) -> (f64, f64) {
    let p = Benchmark::new(kind);
    let r = reference(kind);
    let hvs: Vec<f64> = SEEDS
        .map(|s| {
            hypervolume(
                &front_f(run(spec, &p, pop_for(kind, spec), gens, s).as_ref()),
                &r,
            )
        })
        .collect();
    let mean = hvs.iter().sum::<f64>() / hvs.len() as f64;
    let min = hvs.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "{} {:<18} {gens} gens: HV mean {mean:.5} min {min:.5}",
        kind.name(),
        spec.name()
    );
    (mean, min)
}

/// ZDT1 front f2 = 1 - sqrt(f1) on [0, 1]; with reference (11, 11) the dominated area is
/// 121 - 1/3 = 120.6667. PaGMO's NSGA-II reaches 120.648 on this set-up (issue figures); the
/// issue requires a mean of at least 120.64.
#[test]
fn val_pagmo_zdt1_nsga2_hypervolume() {
    let (mean, _) = mean_hv(BenchmarkKind::Zdt1, &nsga2(), 250);
    assert!(mean >= 120.64, "NSGA-II ZDT1 mean HV {mean}");
    assert!(mean < 120.6667, "cannot exceed the analytic maximum");
}

/// PaGMO's MOEA/D (steady state) reaches 120.372; the issue requires 120.35. The sequential
/// form is PaGMO's order of operations and carries the threshold at 250 generations. The batch
/// form, whose children of one generation do not see each other's replacements, needs more
/// generations for the same hypervolume: it must reach 120.35 by 375 generations (1.5x; measured
/// mean 120.43) and, at 250, stay above 119.3 (measured mean 119.44). README, Algorithms, gives
/// the full cost table.
#[test]
fn val_pagmo_zdt1_moead_hypervolume() {
    let (seq, _) = mean_hv(BenchmarkKind::Zdt1, &moead_seq(), 250);
    assert!(seq >= 120.35, "MOEA/D sequential ZDT1 mean HV {seq}");
    let (batch_375, _) = mean_hv(BenchmarkKind::Zdt1, &moead(), 375);
    assert!(
        batch_375 >= 120.35,
        "MOEA/D batch ZDT1 mean HV at 375 gens {batch_375}"
    );
    let (batch_250, _) = mean_hv(BenchmarkKind::Zdt1, &moead(), 250);
    assert!(
        batch_250 >= 119.3,
        "MOEA/D batch ZDT1 mean HV at 250 gens {batch_250}"
    );
    assert!(
        batch_250 < seq,
        "the batch form is expected to lag at equal generations"
    );
}

/// The tabu variants converge more slowly (thesis section 6.4.1: "as the best individuals are
/// taken out of the evolving population, it is expected that this method converges slower").
/// Measured means 119.91 (tabu) and 119.85 (reintro) against NSGA-II's 120.647; thresholds
/// 119.8 and 119.7, and both must stay below NSGA-II.
#[test]
fn val_zdt1_tabu_hypervolume() {
    let (t, _) = mean_hv(BenchmarkKind::Zdt1, &tabu(), 250);
    let (r, _) = mean_hv(BenchmarkKind::Zdt1, &reintro(), 250);
    assert!(t >= 119.8, "tabu {t}");
    assert!(r >= 119.7, "reintro {r}");
    assert!(t < 120.64 && r < 120.64);
}

/// Thresholds for the other benchmarks (the `regress_*` tests below: their thresholds are this
/// implementation's own measured output, not an independent reference): the measured mean over
/// seeds 1..=10 (in brackets in each row) rounded down by a margin of about 0.3 % of the gap to the analytic
/// maximum or more, so that any real loss of convergence fails while the figures stay the measured ones.
/// Analytic maxima (reference (11, 11)): ZDT2 121 - 2/3 = 120.3333; ZDT3 128.7781 (dense
/// front); ZDT4 as ZDT1, 120.6667; ZDT6 117.5182 (dense front, f1 >= 0.2808). DTLZ2 with
/// reference 1.1^3: 1.331 - pi/6 = 0.8074 (octant of the unit sphere), which ~100 points cannot
/// reach (discretisation); the measured 0.72-0.74 are the population-size limit, not a lack of
/// convergence (IGD ~0.05, the lattice spacing).
///
/// ZDT4 (21^9 local fronts) is not solved in 250 generations by any method: the figures
/// (~112 for NSGA-II and MOEA/D, IGD ~0.6; 93-97 for the tabu variants, whose mating pool
/// excludes the best, IGD ~2) reflect local fronts; they guard against regressions, not
/// convergence.
fn check_table(kind: BenchmarkKind, table: [(AlgorithmSpec, f64); 5]) {
    let mut failures = Vec::new();
    for (spec, threshold) in table {
        let (mean, _) = mean_hv(kind, &spec, 250);
        if mean < threshold {
            failures.push(format!(
                "{} {}: {mean} < {threshold}",
                kind.name(),
                spec.name()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

// Thresholds per row; the measured mean over seeds 1..=10 is in brackets.

#[test]
fn regress_zdt2_hypervolume() {
    check_table(
        BenchmarkKind::Zdt2,
        [
            (nsga2(), 120.25),    // [120.286]
            (tabu(), 113.0),      // [113.495]
            (reintro(), 114.8),   // [115.331]
            (moead(), 114.5),     // [115.203]
            (moead_seq(), 119.1), // [119.234]
        ],
    );
}

#[test]
fn regress_zdt3_hypervolume() {
    check_table(
        BenchmarkKind::Zdt3,
        [
            (nsga2(), 128.70),    // [128.753]
            (tabu(), 127.3),      // [127.532]
            (reintro(), 127.5),   // [127.759]
            (moead(), 125.2),     // [125.529]
            (moead_seq(), 127.7), // [127.905]
        ],
    );
}

#[test]
fn regress_zdt4_hypervolume() {
    check_table(
        BenchmarkKind::Zdt4,
        [
            (nsga2(), 110.0),     // [112.872]
            (tabu(), 90.0),       // [96.891]
            (reintro(), 85.0),    // [92.640]
            (moead(), 110.0),     // [111.991]
            (moead_seq(), 108.0), // [111.669]
        ],
    );
}

#[test]
fn regress_zdt6_hypervolume() {
    check_table(
        BenchmarkKind::Zdt6,
        [
            (nsga2(), 116.9),     // [117.058]
            (tabu(), 108.0),      // [108.986]
            (reintro(), 110.0),   // [110.815]
            (moead(), 116.5),     // [116.772]
            (moead_seq(), 117.2), // [117.369]
        ],
    );
}

#[test]
fn regress_dtlz2_hypervolume() {
    check_table(
        BenchmarkKind::Dtlz2,
        [
            (nsga2(), 0.712),     // [0.71713]
            (tabu(), 0.730),      // [0.73515]
            (reintro(), 0.730),   // [0.73609]
            (moead(), 0.720),     // [0.72498]
            (moead_seq(), 0.718), // [0.72270]
        ],
    );
}

/// The "parallel" method of thesis section 5.2.5 / Figure 6.14: an NSGA-II-tabu island and a
/// MOEA/D island exchanging their 2 best every 5 generations (fair replacement).
fn parallel_front(p: &Benchmark, n: usize, gens: u64, seed: u64) -> Vec<Vec<f64>> {
    let mut a = Island::new(
        0,
        build(&tabu(), p.bounds(), 2, n, seed).unwrap(),
        1000 + seed,
    );
    let mut b = Island::new(
        1,
        build(&moead(), p.bounds(), 2, n, seed + 7).unwrap(),
        2000 + seed,
    );
    for g in 0..=gens {
        step(a.algorithm_mut(), p);
        step(b.algorithm_mut(), p);
        if g > 0 && g % 5 == 0 {
            let ma = a
                .select_migrants(SelectionPolicy::Best, MigrationRate::Count(2))
                .unwrap();
            let mb = b
                .select_migrants(SelectionPolicy::Best, MigrationRate::Count(2))
                .unwrap();
            a.replace_with(&mb, ReplacementPolicy::Fair).unwrap();
            b.replace_with(&ma, ReplacementPolicy::Fair).unwrap();
        }
    }
    let mut all = a.algorithm().front();
    all.extend(b.algorithm().front());
    ascent_moo::algo::pareto::non_dominated(&all)
        .into_iter()
        .map(|i| i.f)
        .collect()
}

/// IGD of a run's front at each checkpoint generation.
fn igd_trace(
    spec: Option<&AlgorithmSpec>,
    p: &Benchmark,
    n: usize,
    checkpoints: &[u64],
    seed: u64,
) -> Vec<f64> {
    let truth = p.pareto_front(1000);
    match spec {
        Some(s) => {
            let mut a = build(s, p.bounds(), 2, n, seed).unwrap();
            checkpoints
                .iter()
                .map(|&g| {
                    run_to(a.as_mut(), p, g);
                    igd(&front_f(a.as_ref()), &truth)
                })
                .collect()
        }
        None => checkpoints
            .iter()
            .map(|&g| igd(&parallel_front(p, n, g, seed), &truth))
            .collect(),
    }
}

/// Thesis section 6.4.1, Figures 6.14 (n = 24) and 6.15 (n = 100): all methods (NSGA-II,
/// NSGA-II-tabu, MOEA/D and the parallel NSGA-II-tabu + MOEA/D; here also tabu-reintro)
/// converge to the ZDT1 front. Printed: IGD against 1000 points of the analytic front at the
/// thesis's 50, 100, 300 and 500 generations, and at 2000 for n = 24.
///
/// Asserted: n = 100 at 500 generations, IGD < 0.012; n = 24 at 2000 generations, IGD < 0.03.
/// Bounds: 24 evenly spread points on the front's arc (length 1.48) are 0.064 apart and a
/// reference point is on average a quarter gap, 0.016, from the nearest (100 points: 0.004);
/// the bounds allow twice or three times that for an uneven spread, while a front still 0.03
/// above the optimum in f2 fails. With n = 24 the 500-generation fronts are close to the front
/// at the scale of Figure 6.14 but not converged in IGD (NSGA-II ~0.05-0.09, the tabu variants
/// ~0.4, whose best members are taken out of the mating pool); they converge by 2000
/// generations (README, Algorithms). Also: the final IGD is below the IGD at 50 generations.
#[test]
fn val_thesis_6_4_1_zdt1_all_methods_converge() {
    let p = Benchmark::new(BenchmarkKind::Zdt1);
    let mut failures = Vec::new();
    for (n, checkpoints, bound) in [
        (24usize, vec![50u64, 100, 300, 500, 2000], 0.03),
        (100, vec![50, 100, 300, 500], 0.012),
    ] {
        let methods: Vec<(&str, Option<AlgorithmSpec>)> = vec![
            ("nsga2", Some(nsga2())),
            ("nsga2-tabu", Some(tabu())),
            ("nsga2-tabu-reintro", Some(reintro())),
            ("moead", Some(moead())),
            ("parallel", None),
        ];
        for (name, spec) in methods {
            let igds = igd_trace(spec.as_ref(), &p, n, &checkpoints, 1);
            let mut line = format!("ZDT1 n={n:<3} {name:<18}");
            for (g, d) in checkpoints.iter().zip(&igds) {
                line += &format!("  IGD@{g} {d:.5}");
            }
            println!("{line}");
            let last = *igds.last().unwrap();
            if !(last < bound && last < igds[0]) {
                failures.push(format!("{name} n={n}: {igds:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Same seed, same bits; different seeds, different populations (every algorithm).
#[test]
fn same_seed_same_result_different_seed_different_result() {
    let p = Benchmark::new(BenchmarkKind::Zdt1);
    for spec in all_specs() {
        let a = run(&spec, &p, 24, 20, 42);
        let b = run(&spec, &p, 24, 20, 42);
        let c = run(&spec, &p, 24, 20, 43);
        assert_eq!(a.population(), b.population(), "{}", spec.name());
        assert_eq!(a.archive(), b.archive(), "{}", spec.name());
        assert_eq!(a.state(), b.state(), "{}", spec.name());
        assert_ne!(a.population(), c.population(), "{}", spec.name());
        let bits =
            |v: &[Vec<f64>]| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&pop_f(a.as_ref())), bits(&pop_f(b.as_ref())));
    }
}
