//! Exact hypervolume (the Lebesgue measure of the region dominated by a point set and bounded by
//! a reference point), for minimisation. 2 objectives: sort and sweep, O(n log n). 3 objectives:
//! sweep over the third objective with an incrementally sorted 2-D staircase, O(n²). 4 or more:
//! WFG (While, Bradstreet and Barone 2012: exclusive hypervolumes of limit sets), recursing into
//! the 3-D sweep. Points that do not strictly dominate the reference point contribute nothing
//! and are ignored. Pure.

use super::pareto::non_dominated_points;

/// Hypervolume of `points` with respect to `reference`. Points of the wrong dimension or with a
/// non-finite objective are ignored; the empty set gives 0.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let d = reference.len();
    let pts: Vec<Vec<f64>> = points
        .iter()
        .filter(|p| p.len() == d && p.iter().zip(reference).all(|(a, r)| a.is_finite() && a < r))
        .cloned()
        .collect();
    if pts.is_empty() || d == 0 {
        return 0.0;
    }
    match d {
        1 => reference[0] - pts.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
        2 => hv2d(pts, reference),
        3 => hv3d(&pts, reference),
        _ => {
            let mut pts = non_dominated_points(&pts);
            wfg(&mut pts, reference)
        }
    }
}

fn hv2d(mut pts: Vec<Vec<f64>>, r: &[f64]) -> f64 {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut y = r[1];
    for p in &pts {
        if p[1] < y {
            area += (r[0] - p[0]) * (y - p[1]);
            y = p[1];
        }
    }
    area
}

/// Area of a 2-D staircase kept sorted by x ascending (dominated entries allowed).
fn staircase_area(stair: &[(f64, f64)], r0: f64, r1: f64) -> f64 {
    let mut area = 0.0;
    let mut y = r1;
    for &(px, py) in stair {
        if py < y {
            area += (r0 - px) * (y - py);
            y = py;
        }
    }
    area
}

fn hv3d(pts: &[Vec<f64>], r: &[f64]) -> f64 {
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    idx.sort_by(|&a, &b| pts[a][2].total_cmp(&pts[b][2]));
    let mut stair: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
    let mut vol = 0.0;
    for (k, &i) in idx.iter().enumerate() {
        let p = (pts[i][0], pts[i][1]);
        // Insert keeping x ascending, then drop entries the new point dominates (weakly).
        let pos = stair.partition_point(|q| q.0 < p.0 || (q.0 == p.0 && q.1 <= p.1));
        let dominated = stair[..pos].iter().any(|q| q.1 <= p.1);
        if !dominated {
            stair.insert(pos, p);
            let mut j = pos + 1;
            while j < stair.len() {
                if stair[j].1 >= p.1 {
                    stair.remove(j);
                } else {
                    j += 1;
                }
            }
        }
        let z_next = if k + 1 < idx.len() {
            pts[idx[k + 1]][2]
        } else {
            r[2]
        };
        let dz = z_next - pts[i][2];
        if dz > 0.0 {
            vol += staircase_area(&stair, r[0], r[1]) * dz;
        }
    }
    vol
}

/// WFG on a non-dominated set (any dimension >= 3; 3-D sets go to the sweep).
fn wfg(pts: &mut [Vec<f64>], r: &[f64]) -> f64 {
    let d = r.len();
    if pts.is_empty() {
        return 0.0;
    }
    if d == 3 {
        return hv3d(pts, r);
    }
    if pts.len() == 1 {
        return inclusive(&pts[0], r);
    }
    // Sorting by the last objective descending keeps limit sets small (WFG paper, section 4).
    pts.sort_by(|a, b| b[d - 1].total_cmp(&a[d - 1]));
    let mut total = 0.0;
    for k in 0..pts.len() {
        let pk = &pts[k];
        let limited: Vec<Vec<f64>> = pts[k + 1..]
            .iter()
            .map(|q| q.iter().zip(pk).map(|(a, b)| a.max(*b)).collect())
            .collect();
        let mut nd = non_dominated_points(&limited);
        total += inclusive(pk, r) - wfg(&mut nd, r);
    }
    total
}

fn inclusive(p: &[f64], r: &[f64]) -> f64 {
    p.iter().zip(r).map(|(a, b)| b - a).product()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inclusion-exclusion over all subsets: exact by definition, exponential, for checking.
    fn brute(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let n = points.len();
        let mut total = 0.0;
        for mask in 1u32..(1 << n) {
            let mut corner = vec![f64::NEG_INFINITY; r.len()];
            for (i, p) in points.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    for (c, v) in corner.iter_mut().zip(p) {
                        *c = c.max(*v);
                    }
                }
            }
            let v = inclusive(&corner, r);
            if mask.count_ones() % 2 == 1 {
                total += v;
            } else {
                total -= v;
            }
        }
        total
    }

    /// Hand-made 2-D front: (1,3), (2,2), (3,1) with ref (4,4): 3 + 2 + 1 = 6 unit squares.
    #[test]
    fn val_hand_made_2d() {
        let p = vec![vec![1.0, 3.0], vec![2.0, 2.0], vec![3.0, 1.0]];
        assert_eq!(hypervolume(&p, &[4.0, 4.0]), 6.0);
        // A dominated point and a point outside the reference change nothing.
        let mut q = p.clone();
        q.push(vec![3.0, 3.0]);
        q.push(vec![5.0, 0.0]);
        assert_eq!(hypervolume(&q, &[4.0, 4.0]), 6.0);
        assert_eq!(hypervolume(&[], &[4.0, 4.0]), 0.0);
    }

    /// Hand-made 3-D set: unit cubes (0,0,0)->(1,1,1) style; ref (2,2,2), points (1,0,0),
    /// (0,1,0), (0,0,1): each box is 1x2x2 = 4, pairwise overlaps 1x1x2 = 2, triple 1 →
    /// 3*4 - 3*2 + 1 = 7.
    #[test]
    fn val_hand_made_3d() {
        let p = vec![
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
        ];
        assert!((hypervolume(&p, &[2.0, 2.0, 2.0]) - 7.0).abs() < 1e-12);
    }

    /// Random sets in 2-5 objectives against inclusion-exclusion (exact); tolerance 1e-9
    /// relative (round-off only).
    #[test]
    fn matches_inclusion_exclusion() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for d in 2..=5 {
            for _ in 0..20 {
                let n = rng.random_range(1..=9);
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
                    .collect();
                let r = vec![1.1; d];
                let exact = brute(&pts, &r);
                let hv = hypervolume(&pts, &r);
                assert!(
                    (hv - exact).abs() <= 1e-9 * exact.max(1e-12),
                    "d={d} n={n}: {hv} vs {exact}"
                );
            }
        }
    }

    /// WFG (forced by a 4th constant objective) agrees with the 3-D sweep.
    #[test]
    fn wfg_agrees_with_sweep() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let pts: Vec<Vec<f64>> = (0..60)
            .map(|_| {
                let a: f64 = rng.random();
                let b: f64 = rng.random();
                vec![a, b, 1.0 - 0.5 * (a + b)]
            })
            .collect();
        let r3 = [1.0, 1.0, 1.0];
        let hv3 = hypervolume(&pts, &r3);
        let pts4: Vec<Vec<f64>> = pts
            .iter()
            .map(|p| [p.as_slice(), &[0.0]].concat())
            .collect();
        let hv4 = hypervolume(&pts4, &[1.0, 1.0, 1.0, 1.0]);
        assert!((hv3 - hv4).abs() < 1e-12, "{hv3} vs {hv4}");
    }
}
