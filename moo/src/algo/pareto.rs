//! Pareto machinery shared by the algorithms: dominance (with ties), fast non-dominated sorting
//! (Deb et al. 2000), crowding distance and the crowded-comparison selection. Pure.
//!
//! Ties: two equal objective vectors do not dominate each other, so they share a front.
//! Crowding distance follows PaGMO: per objective, the extremes get infinity and interior points
//! the neighbour gap normalised by the objective's range (an objective with zero range adds
//! nothing); fronts of one or two points are all infinite.

use super::types::Individual;
use std::cmp::Ordering;

/// `a` Pareto-dominates `b` (minimisation): no objective worse, at least one better. Equal
/// vectors do not dominate each other.
#[inline]
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            better = true;
        }
    }
    better
}

/// Result of [`fast_non_dominated_sort`].
#[derive(Debug, Clone, PartialEq)]
pub struct Fronts {
    /// Indices per front, front 0 first; within a front, ascending index.
    pub fronts: Vec<Vec<usize>>,
    /// Front index (non-domination rank) of every point.
    pub rank: Vec<usize>,
}

/// Fast non-dominated sorting: O(M N²) (Deb et al. 2000); for two objectives an equivalent
/// O(N log N + N F) sweep (F fronts), with identical output.
pub fn fast_non_dominated_sort(points: &[Vec<f64>]) -> Fronts {
    if points.len() > 2 && points.iter().all(|p| p.len() == 2) {
        return sort_2d(points);
    }
    general_sort(points)
}

/// Two objectives: sweep in (f1, f2) order; a point joins the first front whose last member
/// (the one with the smallest f2 so far) does not dominate it. That member is the only one that
/// can: every earlier point has f1 <= the point's f1, and a front's members have decreasing f2.
fn sort_2d(points: &[Vec<f64>]) -> Fronts {
    let n = points.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        points[a][0]
            .total_cmp(&points[b][0])
            .then(points[a][1].total_cmp(&points[b][1]))
            .then(a.cmp(&b))
    });
    let mut fronts: Vec<Vec<usize>> = Vec::new();
    let mut tails: Vec<usize> = Vec::new();
    let mut rank = vec![0usize; n];
    for &i in &order {
        let p = &points[i];
        let dominated_by = |t: usize| {
            let q = &points[t];
            q[1] < p[1] || (q[1] == p[1] && q[0] < p[0])
        };
        // Tails' f2 grows with the front index, so the first non-dominating front is found by
        // bisection.
        let k = tails.partition_point(|&t| dominated_by(t));
        if k == fronts.len() {
            fronts.push(vec![i]);
            tails.push(i);
        } else {
            fronts[k].push(i);
            tails[k] = i;
        }
        rank[i] = k;
    }
    for f in &mut fronts {
        f.sort_unstable();
    }
    Fronts { fronts, rank }
}

fn general_sort(points: &[Vec<f64>]) -> Fronts {
    let n = points.len();
    let mut dominated_by_count = vec![0usize; n];
    let mut dominates_list: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        let pi = &points[i];
        for j in (i + 1)..n {
            let pj = &points[j];
            // One pass decides both directions.
            let (mut i_better, mut j_better) = (false, false);
            for (a, b) in pi.iter().zip(pj) {
                if a < b {
                    i_better = true;
                } else if b < a {
                    j_better = true;
                }
                if i_better && j_better {
                    break;
                }
            }
            if i_better && !j_better {
                dominates_list[i].push(j);
                dominated_by_count[j] += 1;
            } else if j_better && !i_better {
                dominates_list[j].push(i);
                dominated_by_count[i] += 1;
            }
        }
    }
    let mut rank = vec![0usize; n];
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by_count[i] == 0).collect();
    let mut r = 0;
    while !current.is_empty() {
        let mut next = Vec::new();
        for &p in &current {
            rank[p] = r;
            for &q in &dominates_list[p] {
                dominated_by_count[q] -= 1;
                if dominated_by_count[q] == 0 {
                    next.push(q);
                }
            }
        }
        next.sort_unstable();
        fronts.push(std::mem::take(&mut current));
        current = next;
        r += 1;
    }
    Fronts { fronts, rank }
}

/// Crowding distance of the points of one front (PaGMO convention, see module docs).
#[allow(clippy::needless_range_loop)] // objective k indexes every point
pub fn crowding_distance(front: &[Vec<f64>]) -> Vec<f64> {
    let n = front.len();
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = front[0].len();
    let mut d = vec![0.0; n];
    let mut idx: Vec<usize> = (0..n).collect();
    for k in 0..m {
        idx.sort_by(|&a, &b| front[a][k].total_cmp(&front[b][k]).then(a.cmp(&b)));
        let lo = front[idx[0]][k];
        let hi = front[idx[n - 1]][k];
        d[idx[0]] = f64::INFINITY;
        d[idx[n - 1]] = f64::INFINITY;
        let range = hi - lo;
        if range > 0.0 {
            for j in 1..n - 1 {
                d[idx[j]] += (front[idx[j + 1]][k] - front[idx[j - 1]][k]) / range;
            }
        }
    }
    d
}

/// Rank and crowding distance of every point (crowding computed per front).
pub fn rank_and_crowding(points: &[Vec<f64>]) -> (Vec<usize>, Vec<f64>) {
    let fr = fast_non_dominated_sort(points);
    let mut cd = vec![0.0; points.len()];
    let mut buf = Vec::new();
    for front in &fr.fronts {
        buf.clear();
        buf.extend(front.iter().map(|&i| points[i].clone()));
        for (&i, c) in front.iter().zip(crowding_distance(&buf)) {
            cd[i] = c;
        }
    }
    (fr.rank, cd)
}

/// Point `p` without its component `c` (the objectives of a constrained point).
fn without(p: &[f64], c: usize) -> Vec<f64> {
    p.iter()
        .enumerate()
        .filter(|(k, _)| *k != c)
        .map(|(_, v)| *v)
        .collect()
}

/// Deb's constrained non-dominated sorting (Deb 2000; Deb, Pratap, Agarwal and Meyarivan
/// 2002, section VI): component `c` of every point is its constraint value, met when <= 0
/// (violation `max(p[c], 0)`), the other components its objectives. `a` constrained-dominates
/// `b` when `a` is feasible and `b` is not, or both are infeasible and `a` violates less, or
/// both are feasible and `a` Pareto-dominates `b` on the objectives. So the fronts are the
/// feasible points' non-dominated fronts (on the objectives), then the infeasible points by
/// increasing violation, equal violations sharing a front. Within a front, ascending index.
pub fn constrained_sort(points: &[Vec<f64>], c: usize) -> Fronts {
    let n = points.len();
    let viol: Vec<f64> = points.iter().map(|p| p[c].max(0.0)).collect();
    let feasible: Vec<usize> = (0..n).filter(|&i| viol[i] == 0.0).collect();
    let objectives: Vec<Vec<f64>> = feasible.iter().map(|&i| without(&points[i], c)).collect();
    let mut fronts: Vec<Vec<usize>> = fast_non_dominated_sort(&objectives)
        .fronts
        .into_iter()
        .filter(|f| !f.is_empty())
        .map(|f| f.into_iter().map(|k| feasible[k]).collect())
        .collect();
    let mut infeasible: Vec<usize> = (0..n).filter(|&i| viol[i] != 0.0).collect();
    infeasible.sort_by(|&a, &b| viol[a].total_cmp(&viol[b]).then(a.cmp(&b)));
    for i in infeasible {
        match fronts.last_mut() {
            Some(f) if viol[f[0]] != 0.0 && viol[f[0]] == viol[i] => f.push(i),
            _ => fronts.push(vec![i]),
        }
    }
    let mut rank = vec![0; n];
    for (r, f) in fronts.iter().enumerate() {
        for &i in f {
            rank[i] = r;
        }
    }
    Fronts { fronts, rank }
}

/// The fronts under `constraint` (`None`: [`fast_non_dominated_sort`]; `Some(c)`:
/// [`constrained_sort`]) and the points whose crowding distance is measured (`Some(c)`: the
/// objectives only, component `c` left out).
fn fronts_with(points: &[Vec<f64>], constraint: usize) -> (Fronts, Vec<Vec<f64>>) {
    (
        constrained_sort(points, constraint),
        points.iter().map(|p| without(p, constraint)).collect(),
    )
}

/// [`rank_and_crowding`] under Deb's constrained domination when `constraint` is set (the
/// index of the constraint component); exactly [`rank_and_crowding`] when it is `None`.
pub fn rank_and_crowding_with(
    points: &[Vec<f64>],
    constraint: Option<usize>,
) -> (Vec<usize>, Vec<f64>) {
    let Some(c) = constraint else {
        return rank_and_crowding(points);
    };
    let (fr, obj) = fronts_with(points, c);
    let mut cd = vec![0.0; points.len()];
    let mut buf = Vec::new();
    for front in &fr.fronts {
        buf.clear();
        buf.extend(front.iter().map(|&i| obj[i].clone()));
        for (&i, d) in front.iter().zip(crowding_distance(&buf)) {
            cd[i] = d;
        }
    }
    (fr.rank, cd)
}

/// [`sort_population`] under constrained domination when `constraint` is set.
pub fn sort_population_with(points: &[Vec<f64>], constraint: Option<usize>) -> Vec<usize> {
    if constraint.is_none() {
        return sort_population(points);
    }
    let (rank, cd) = rank_and_crowding_with(points, constraint);
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| crowded_cmp(a, b, &rank, &cd));
    idx
}

/// [`select_best_n`] under constrained domination when `constraint` is set.
pub fn select_best_n_with(points: &[Vec<f64>], n: usize, constraint: Option<usize>) -> Vec<usize> {
    let Some(c) = constraint else {
        return select_best_n(points, n);
    };
    if n >= points.len() {
        return (0..points.len()).collect();
    }
    let (fr, obj) = fronts_with(points, c);
    fill_best_n(&fr.fronts, &obj, n)
}

/// Crowded comparison (equation 5.14): lower rank first, then larger crowding distance, then
/// lower index (deterministic).
fn crowded_cmp(a: usize, b: usize, rank: &[usize], cd: &[f64]) -> Ordering {
    rank[a]
        .cmp(&rank[b])
        .then_with(|| cd[b].total_cmp(&cd[a]))
        .then(a.cmp(&b))
}

/// All indices sorted best first by the crowded comparison.
pub fn sort_population(points: &[Vec<f64>]) -> Vec<usize> {
    let (rank, cd) = rank_and_crowding(points);
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| crowded_cmp(a, b, &rank, &cd));
    idx
}

/// The `n` best indices (NSGA-II survival, PaGMO `select_best_N_mo`): whole fronts while they
/// fit, then the last front's members by descending crowding distance.
pub fn select_best_n(points: &[Vec<f64>], n: usize) -> Vec<usize> {
    if n >= points.len() {
        return (0..points.len()).collect();
    }
    fill_best_n(&fast_non_dominated_sort(points).fronts, points, n)
}

/// Whole `fronts` (indices into `points`) while they fit in `n`, then the last front's members
/// by descending crowding distance over `points` (ties by position in the front).
fn fill_best_n(fronts: &[Vec<usize>], points: &[Vec<f64>], n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(n);
    for front in fronts {
        if out.len() + front.len() <= n {
            out.extend_from_slice(front);
            if out.len() == n {
                return out;
            }
        } else {
            let pts: Vec<Vec<f64>> = front.iter().map(|&i| points[i].clone()).collect();
            let cd = crowding_distance(&pts);
            let mut order: Vec<usize> = (0..front.len()).collect();
            order.sort_by(|&a, &b| cd[b].total_cmp(&cd[a]).then(a.cmp(&b)));
            let need = n - out.len();
            out.extend(order[..need].iter().map(|&k| front[k]));
            return out;
        }
    }
    out
}

/// Non-dominated members of a set, exact duplicates (same x and f) removed, in input order.
pub fn non_dominated(set: &[Individual]) -> Vec<Individual> {
    non_dominated_indices(set)
        .into_iter()
        .map(|i| set[i].clone())
        .collect()
}

/// Indices of [`non_dominated`]'s members in `set`, increasing: of equal members (`==` on x
/// and f) the first.
pub fn non_dominated_indices(set: &[Individual]) -> Vec<usize> {
    if set.is_empty() {
        return Vec::new();
    }
    let f: Vec<Vec<f64>> = set.iter().map(|i| i.f.clone()).collect();
    let mut first = fast_non_dominated_sort(&f).fronts.swap_remove(0);
    first.sort_unstable();
    // Duplicates by a hash of the values as `==` compares them (+0 and -0 alike); a member
    // with a NaN equals nothing, itself included, so it is always kept.
    let mut seen: std::collections::HashSet<Vec<u64>, foldhash::fast::FixedState> =
        Default::default();
    first.retain(|&i| {
        let ind = &set[i];
        if ind.x.iter().chain(&ind.f).any(|v| v.is_nan()) {
            return true;
        }
        let key: Vec<u64> = ind
            .x
            .iter()
            .chain(&ind.f)
            .map(|&v| if v == 0.0 { 0 } else { v.to_bits() })
            .chain(std::iter::once(ind.x.len() as u64))
            .collect();
        seen.insert(key)
    });
    first
}

/// Objective vectors of the non-dominated members of `points` (duplicates removed), in input
/// order.
pub fn non_dominated_points(points: &[Vec<f64>]) -> Vec<Vec<f64>> {
    if points.is_empty() {
        return Vec::new();
    }
    let mut out: Vec<Vec<f64>> = Vec::new();
    for &i in &fast_non_dominated_sort(points).fronts[0] {
        if !out.contains(&points[i]) {
            out.push(points[i].clone());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `non_dominated` keeps the definition it had with a linear search for duplicates (the
    /// reference below): the first front in input order, of members equal under `==` (x and
    /// f; +0 = -0, NaN equal to nothing) the first. On random sets with many duplicates, signed
    /// zeros and NaNs, with 2 and 3 objectives.
    #[test]
    fn non_dominated_dedups_as_equality_does() {
        fn reference(set: &[Individual]) -> Vec<Individual> {
            let f: Vec<Vec<f64>> = set.iter().map(|i| i.f.clone()).collect();
            let mut out: Vec<Individual> = Vec::new();
            for &i in &fast_non_dominated_sort(&f).fronts[0] {
                if !out.contains(&set[i]) {
                    out.push(set[i].clone());
                }
            }
            out
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |m: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % m
        };
        let values = [0.0, -0.0, 1.0, 2.0, 0.5];
        for trial in 0..300 {
            let n_obj = 2 + (trial % 2);
            let n = 1 + next(40) as usize;
            let set: Vec<Individual> = (0..n)
                .map(|_| {
                    let mut v = |k: usize| -> Vec<f64> {
                        (0..k)
                            .map(|_| match next(40) {
                                0 => f64::NAN,
                                r => values[r as usize % values.len()],
                            })
                            .collect()
                    };
                    Individual {
                        x: v(2),
                        f: v(n_obj),
                    }
                })
                .collect();
            let (got, want) = (non_dominated(&set), reference(&set));
            assert_eq!(got.len(), want.len(), "trial {trial}");
            for (g, w) in got.iter().zip(&want) {
                let bits = |i: &Individual| -> Vec<u64> {
                    i.x.iter().chain(&i.f).map(|v| v.to_bits()).collect()
                };
                assert_eq!(bits(g), bits(w), "trial {trial}");
            }
        }
    }

    #[test]
    fn dominance_with_ties() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 3.0], &[1.0, 2.0]));
        assert!(
            !dominates(&[1.0, 2.0], &[1.0, 2.0]),
            "equal does not dominate"
        );
        assert!(!dominates(&[0.0, 3.0], &[1.0, 2.0]), "incomparable");
    }

    /// Hand-made set (Deb et al. 2000 definitions): fronts {0,1,4}, {2,5}, {3}.
    #[test]
    fn sorting_hand_made() {
        let p = vec![
            vec![1.0, 4.0],
            vec![2.0, 2.0],
            vec![3.0, 3.0],
            vec![4.0, 4.0],
            vec![4.0, 1.0],
            vec![3.5, 2.5],
        ];
        let fr = fast_non_dominated_sort(&p);
        assert_eq!(fr.fronts, vec![vec![0, 1, 4], vec![2, 5], vec![3]]);
        assert_eq!(fr.rank, vec![0, 0, 1, 2, 0, 1]);
        // Ties share a front.
        let t = fast_non_dominated_sort(&[vec![1.0, 1.0], vec![1.0, 1.0], vec![2.0, 2.0]]);
        assert_eq!(t.fronts, vec![vec![0, 1], vec![2]]);
    }

    /// Crowding on (0,1),(0.25,0.5),(0.5,0.25),(1,0): interior distances are the sums of the
    /// normalised neighbour gaps: 0.5/1 + 0.75/1 = 1.25 for both.
    #[test]
    fn crowding_hand_made() {
        let f = vec![
            vec![0.0, 1.0],
            vec![0.25, 0.5],
            vec![0.5, 0.25],
            vec![1.0, 0.0],
        ];
        let cd = crowding_distance(&f);
        assert!(cd[0].is_infinite() && cd[3].is_infinite());
        assert!((cd[1] - 1.25).abs() < 1e-15 && (cd[2] - 1.25).abs() < 1e-15);
        assert!(crowding_distance(&f[..2]).iter().all(|c| c.is_infinite()));
        // Zero range adds nothing, never NaN.
        let flat = crowding_distance(&[vec![1.0, 1.0], vec![1.0, 1.0], vec![1.0, 1.0]]);
        assert!(flat.iter().all(|c| !c.is_nan()));
    }

    /// The two-objective sweep gives exactly the general algorithm's output, ties included.
    #[test]
    fn sort_2d_equals_general() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..300 {
            let n = rng.random_range(3..60);
            // Coarse values make ties in one or both objectives common.
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|_| vec![rng.random_range(0..8) as f64, rng.random_range(0..8) as f64])
                .collect();
            assert_eq!(sort_2d(&pts), general_sort(&pts), "{pts:?}");
            let pts: Vec<Vec<f64>> = (0..n).map(|_| vec![rng.random(), rng.random()]).collect();
            assert_eq!(sort_2d(&pts), general_sort(&pts));
        }
    }

    #[test]
    fn select_best_n_truncates_by_crowding() {
        let f = vec![
            vec![0.0, 1.0],
            vec![0.1, 0.9],
            vec![0.5, 0.5],
            vec![1.0, 0.0],
            vec![2.0, 2.0],
        ];
        // Front 0 has 4 points; keep 3: the extremes and the least crowded interior (0.5,0.5).
        let mut best = select_best_n(&f, 3);
        best.sort_unstable();
        assert_eq!(best, vec![0, 2, 3]);
        assert_eq!(sort_population(&f)[4], 4);
    }
}
