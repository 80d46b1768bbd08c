//! Selection and replacement policies on hand-made populations, and the MOEA/D weight
//! association under replacement (a seeded property test over random migrant sets). What
//! `src/algo/island.rs` and `src/algo/moead.rs` already test by hand (worst/fair/random on a
//! 4-member population, MOEA/D subproblem choice) is not repeated; these add exactly which
//! individuals a "best" selection takes (rank, then crowding), best-kill removing its
//! emigrants, and fair never replacing a member by a worse one under the island's own ranking.

use ascent_moo::algo::pareto::{rank_and_crowding, sort_population};
use ascent_moo::algo::{
    build, select_from, Algorithm, AlgorithmSpec, Individual, MigrationRate, MoeadParams,
    Nsga2Params, ReplacementPolicy, SelectionPolicy,
};
use ascent_shared::Bounds;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// An NSGA-II island of 8 whose population is the hand-made set `fs` (x = (f1/10, f2/10)):
/// built, asked its initial population, and told `fs` as the fitness of those vectors.
fn nsga2_with(fs: &[[f64; 2]]) -> Box<dyn Algorithm> {
    let spec = AlgorithmSpec::Nsga2(Nsga2Params::default());
    let mut a = build(&spec, &Bounds::uniform(2, 0.0, 1.0), 2, fs.len(), 1).unwrap();
    let _ = a.ask();
    a.tell(fs.iter().map(|f| f.to_vec()).collect()).unwrap();
    a
}

/// Front 0: (0,4) (1,2) (2,1) (4,0) [crowding: the extremes infinite, (1,2) and (2,1) finite];
/// front 1: (3,3) (2,5) (5,2); front 2: (6,6).
const HAND: [[f64; 2]; 8] = [
    [3.0, 3.0],
    [1.0, 2.0],
    [6.0, 6.0],
    [0.0, 4.0],
    [2.0, 5.0],
    [4.0, 0.0],
    [2.0, 1.0],
    [5.0, 2.0],
];

fn f_of(v: &[Individual]) -> Vec<Vec<f64>> {
    v.iter().map(|i| i.f.clone()).collect()
}

#[test]
fn best_selection_takes_rank_then_crowding() {
    let mut a = nsga2_with(&HAND);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // The 2 best: the front-0 extremes (infinite crowding), in index order (0,4) then (4,0).
    let two = select_from(
        a.as_mut(),
        SelectionPolicy::Best,
        MigrationRate::Count(2),
        &mut rng,
    )
    .unwrap();
    assert_eq!(f_of(&two), vec![vec![0.0, 4.0], vec![4.0, 0.0]]);
    // The 4 best: the whole first front; the 5th is from front 1.
    let five = select_from(
        a.as_mut(),
        SelectionPolicy::Best,
        MigrationRate::Fraction(0.625),
        &mut rng,
    )
    .unwrap();
    assert_eq!(five.len(), 5);
    let first: Vec<Vec<f64>> = f_of(&five[..4]);
    for f in [[0.0, 4.0], [1.0, 2.0], [2.0, 1.0], [4.0, 0.0]] {
        assert!(first.contains(&f.to_vec()), "{f:?} missing from {first:?}");
    }
    assert!(
        [[3.0, 3.0], [2.0, 5.0], [5.0, 2.0]]
            .iter()
            .any(|f| five[4].f == f.to_vec()),
        "5th from front 1: {:?}",
        five[4].f
    );
    // Best leaves the population unchanged.
    assert_eq!(
        f_of(a.population()),
        HAND.iter().map(|f| f.to_vec()).collect::<Vec<_>>()
    );
    assert!(!a.is_pending());
}

#[test]
fn best_kill_removes_its_emigrants() {
    let mut a = nsga2_with(&HAND);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let gone = select_from(
        a.as_mut(),
        SelectionPolicy::BestKill,
        MigrationRate::Count(2),
        &mut rng,
    )
    .unwrap();
    assert_eq!(f_of(&gone), vec![vec![0.0, 4.0], vec![4.0, 0.0]]);
    // Slots 3 and 5 are re-initialised: the next ask is exactly 2 fresh vectors.
    let xs = a.ask();
    assert_eq!(xs.len(), 2);
    a.tell(vec![vec![9.0, 9.0], vec![8.0, 8.0]]).unwrap();
    let pop = f_of(a.population());
    assert_eq!(pop.len(), 8);
    assert!(!pop.contains(&vec![0.0, 4.0]) && !pop.contains(&vec![4.0, 0.0]));
    for (i, f) in HAND.iter().enumerate().filter(|(i, _)| *i != 3 && *i != 5) {
        assert_eq!(pop[i], f.to_vec(), "slot {i} untouched");
    }
    for m in &gone {
        assert!(!a.population().iter().any(|p| p.x == m.x));
    }
}

#[test]
fn random_selection_is_distinct_and_seeded() {
    let mut a = nsga2_with(&HAND);
    let pick = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut b = nsga2_with(&HAND);
        select_from(
            b.as_mut(),
            SelectionPolicy::Random,
            MigrationRate::Count(3),
            &mut rng,
        )
        .unwrap()
    };
    assert_eq!(pick(4), pick(4));
    let r = pick(4);
    assert_eq!(r.len(), 3);
    for (i, m) in r.iter().enumerate() {
        assert!(a.population().contains(m));
        assert!(!r[..i].contains(m), "distinct");
    }
    // Rate larger than the island: clamped by the island (the spec refuses it earlier).
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let all = select_from(
        a.as_mut(),
        SelectionPolicy::Random,
        MigrationRate::Count(30),
        &mut rng,
    )
    .unwrap();
    assert_eq!(all.len(), 8);
}

/// Fair replacement on random populations and migrant sets (seeded loop, 300 cases): every
/// removed member ranks no better (non-domination rank in population ∪ migrants) than every
/// accepted migrant, the population size is kept, and a migrant set dominated by every
/// member is refused entirely.
#[test]
fn fair_never_replaces_a_member_by_a_worse_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for case in 0..300 {
        let n = 8 + 4 * rng.random_range(0..3usize);
        let pop: Vec<[f64; 2]> = (0..n)
            .map(|_| [rng.random_range(0.0..10.0), rng.random_range(0.0..10.0)])
            .collect();
        let mut a = nsga2_with(&pop);
        let k = rng.random_range(1..=n);
        let migrants: Vec<Individual> = (0..k)
            .map(|_| Individual {
                x: vec![rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)],
                f: vec![rng.random_range(0.0..10.0), rng.random_range(0.0..10.0)],
            })
            .collect();
        let before = a.population().to_vec();
        let mut union: Vec<Vec<f64>> = f_of(&before);
        union.extend(f_of(&migrants));
        let (rank, _) = rank_and_crowding(&union);
        let accepted = a
            .accept_immigrants(&migrants, ReplacementPolicy::Fair, &mut rng)
            .unwrap();
        let after = a.population().to_vec();
        assert_eq!(after.len(), n);
        let removed: Vec<usize> = (0..n).filter(|&i| !after.contains(&before[i])).collect();
        let came: Vec<usize> = (0..k).filter(|&j| after.contains(&migrants[j])).collect();
        assert_eq!(came.len(), accepted, "case {case}");
        assert_eq!(removed.len(), accepted, "case {case}");
        for &r in &removed {
            for &c in &came {
                assert!(
                    rank[n + c] <= rank[r],
                    "case {case}: migrant of rank {} replaced member of rank {}",
                    rank[n + c],
                    rank[r]
                );
            }
        }
        // Migrants worse than every member in both objectives are all refused.
        let hopeless: Vec<Individual> = (0..k)
            .map(|j| Individual {
                x: vec![0.5, 0.5],
                f: vec![20.0 + j as f64, 20.0],
            })
            .collect();
        let before = a.population().to_vec();
        assert_eq!(
            a.accept_immigrants(&hopeless, ReplacementPolicy::Fair, &mut rng)
                .unwrap(),
            0
        );
        assert_eq!(a.population(), &before[..]);
    }
}

#[test]
fn worst_replaces_exactly_the_worst_ranked() {
    let mut a = nsga2_with(&HAND);
    let order = sort_population(&f_of(a.population()));
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let m: Vec<Individual> = (0..2)
        .map(|j| Individual {
            x: vec![0.1 * j as f64, 0.1],
            f: vec![50.0, 50.0 + j as f64],
        })
        .collect();
    assert_eq!(
        a.accept_immigrants(&m, ReplacementPolicy::Worst, &mut rng)
            .unwrap(),
        2
    );
    // The worst (6,6) at slot 2 goes first, then the worst of front 1.
    assert_eq!(order[7], 2);
    assert_eq!(a.population()[2], m[0]);
    assert_eq!(a.population()[order[6]], m[1]);
}

/// Tchebycheff of `f` for weight `w` and ideal `z` (zero weights count as 1e-4, as in PaGMO and
/// `weights.rs`).
fn tcheby(f: &[f64], w: &[f64], z: &[f64]) -> f64 {
    f.iter()
        .zip(w)
        .zip(z)
        .map(|((fi, wi), zi)| {
            let w = if *wi == 0.0 { 1e-4 } else { *wi };
            w * (fi - zi).abs()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn weights_and_ideal(a: &dyn Algorithm) -> (Vec<Vec<f64>>, Vec<f64>) {
    let st = a.state();
    let w: Vec<Vec<f64>> = serde_json::from_value(st["weights"].clone()).unwrap();
    let z: Vec<f64> = serde_json::from_value(st["ideal"].clone()).unwrap();
    (w, z)
}

/// A MOEA/D island keeps its weight association after replacement, for random migrant sets and
/// every policy (seeded loop, 200 cases): the weights never move, every slot holds either its
/// old incumbent or one of the migrants, each migrant lands at most once, and under `fair`
/// every replaced incumbent is beaten by its replacement on its own subproblem (migrants here
/// never move the ideal point, so the scalarisation is the one the island used).
#[test]
fn moead_replacement_keeps_weight_association_property() {
    let spec = AlgorithmSpec::Moead(MoeadParams {
        neighbours: 5,
        ..Default::default()
    });
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let n = 21;
    for case in 0..200 {
        let mut a = build(&spec, &Bounds::uniform(3, 0.0, 1.0), 2, n, case).unwrap();
        let _ = a.ask();
        let fs: Vec<Vec<f64>> = (0..n)
            .map(|_| vec![rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)])
            .collect();
        a.tell(fs).unwrap();
        let (w0, z0) = weights_and_ideal(a.as_ref());
        let before = a.population().to_vec();
        let k = rng.random_range(1..=2 * n);
        let migrants: Vec<Individual> = (0..k)
            .map(|_| Individual {
                x: (0..3).map(|_| rng.random_range(0.0..1.0)).collect(),
                f: vec![
                    z0[0] + rng.random_range(0.0..1.2),
                    z0[1] + rng.random_range(0.0..1.2),
                ],
            })
            .collect();
        let policy = [
            ReplacementPolicy::Fair,
            ReplacementPolicy::Worst,
            ReplacementPolicy::Random,
        ][case as usize % 3];
        let accepted = a.accept_immigrants(&migrants, policy, &mut rng).unwrap();
        let (w1, z1) = weights_and_ideal(a.as_ref());
        assert_eq!(w0, w1, "case {case}: weights moved");
        assert_eq!(z0, z1, "case {case}: ideal moved");
        let after = a.population().to_vec();
        assert_eq!(after.len(), n);
        let mut used = vec![false; k];
        let mut changed = 0;
        for j in 0..n {
            if after[j] == before[j] {
                continue;
            }
            changed += 1;
            let m = migrants
                .iter()
                .enumerate()
                .position(|(q, m)| !used[q] && *m == after[j])
                .unwrap_or_else(|| panic!("case {case}: slot {j} holds a stranger"));
            used[m] = true;
            if policy == ReplacementPolicy::Fair {
                assert!(
                    tcheby(&after[j].f, &w0[j], &z0) < tcheby(&before[j].f, &w0[j], &z0),
                    "case {case}: fair made subproblem {j} worse"
                );
            }
        }
        assert_eq!(changed, accepted, "case {case}");
        if policy != ReplacementPolicy::Fair {
            assert_eq!(accepted, k.min(n), "case {case}");
        }
    }
}

/// `worst-plain` on a MOEA/D island replaces by rank, as every other island's `worst` does
/// (the hand rule of `worst_replaces_exactly_the_worst_ranked`: the migrants, in order, take
/// the slots of the population's worst-ranked members, worst first), not through the
/// subproblems; and over random cases it lands migrants elsewhere than the MOEA/D-aware
/// `worst` does, so the two are different experiments (issue #28).
#[test]
fn moead_plain_replacement_is_by_rank() {
    let spec = AlgorithmSpec::Moead(MoeadParams {
        neighbours: 5,
        ..Default::default()
    });
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 21;
    let mut differ = 0;
    for case in 0..50 {
        let fs: Vec<Vec<f64>> = (0..n)
            .map(|_| vec![rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)])
            .collect();
        let island = || {
            let mut a = build(&spec, &Bounds::uniform(3, 0.0, 1.0), 2, n, case).unwrap();
            let _ = a.ask();
            a.tell(fs.clone()).unwrap();
            a
        };
        let (mut plain, mut aware) = (island(), island());
        let before = plain.population().to_vec();
        let k = rng.random_range(1..=4);
        let migrants: Vec<Individual> = (0..k)
            .map(|_| Individual {
                x: (0..3).map(|_| rng.random_range(0.0..1.0)).collect(),
                f: vec![rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)],
            })
            .collect();
        let mut r1 = ChaCha8Rng::seed_from_u64(case);
        let mut r2 = ChaCha8Rng::seed_from_u64(case);
        let taken = plain
            .accept_immigrants(&migrants, ReplacementPolicy::WorstPlain, &mut r1)
            .unwrap();
        aware
            .accept_immigrants(&migrants, ReplacementPolicy::Worst, &mut r2)
            .unwrap();
        assert_eq!(taken, k, "case {case}");
        let order = sort_population(&f_of(&before));
        let mut expected = before.clone();
        for (slot, m) in order.iter().rev().zip(&migrants) {
            expected[*slot] = m.clone();
        }
        assert_eq!(plain.population(), &expected[..], "case {case}");
        if plain.population() != aware.population() {
            differ += 1;
        }
    }
    assert!(differ > 0, "plain and aware replacement never differed");
    // The job files' names (kebab-case, as `replacement = "worst-plain"`).
    for (name, p) in [
        ("worst-plain", ReplacementPolicy::WorstPlain),
        ("fair-plain", ReplacementPolicy::FairPlain),
    ] {
        assert_eq!(
            serde_json::from_value::<ReplacementPolicy>(name.into()).unwrap(),
            p
        );
    }
    println!("plain and MOEA/D-aware worst replacement differ in {differ} of 50 cases");
}
