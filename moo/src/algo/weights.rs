//! MOEA/D weight vectors and decompositions: the simplex-lattice grid (Murata et al. 2001,
//! thesis section 5.2.4), low-discrepancy (Halton) and random weights, their neighbourhoods, and
//! the Tchebycheff, weighted-sum and PBI scalarisations (PaGMO's `decompose_objectives`). Pure.

use super::params::{Decomposition, WeightGeneration};
use super::types::AlgoError;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// C(n, k) as f64-free integer arithmetic (saturating).
pub fn binomial(n: usize, k: usize) -> usize {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut r: u128 = 1;
    for i in 0..k {
        r = r * (n - i) as u128 / (i + 1) as u128;
        if r > usize::MAX as u128 {
            return usize::MAX;
        }
    }
    r as usize
}

/// Number of grid weights for `n_obj` objectives and H divisions: C(H + m - 1, m - 1).
pub fn grid_size(n_obj: usize, h: usize) -> usize {
    binomial(h + n_obj - 1, n_obj - 1)
}

/// The H that gives exactly `n` grid weights, or the nearest valid sizes below and above.
pub fn grid_divisions(n_obj: usize, n: usize) -> Result<usize, (Option<usize>, usize)> {
    let mut h = 1;
    while grid_size(n_obj, h) < n {
        h += 1;
    }
    if grid_size(n_obj, h) == n {
        Ok(h)
    } else {
        let below = (h > 1).then(|| grid_size(n_obj, h - 1));
        Err((below, grid_size(n_obj, h)))
    }
}

fn lattice(m: usize, left: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    if cur.len() == m - 1 {
        cur.push(left);
        out.push(cur.clone());
        cur.pop();
        return;
    }
    for k in 0..=left {
        cur.push(k);
        lattice(m, left - k, cur, out);
        cur.pop();
    }
}

/// Maps m-1 numbers in [0, 1) onto the simplex (sorted differences).
fn sample_from_simplex(u: &[f64]) -> Vec<f64> {
    let mut s: Vec<f64> = u.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let mut out = Vec::with_capacity(u.len() + 1);
    let mut prev = 0.0;
    for v in s {
        out.push(v - prev);
        prev = v;
    }
    out.push(1.0 - prev);
    out
}

fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let mut f = 1.0;
    let mut r = 0.0;
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

const PRIMES: [u64; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// `n` weight vectors for `n_obj` objectives. Low-discrepancy and random weights start with the
/// corners [1,0,..], [0,1,..], ... (as PaGMO does). Caller has validated `n` (see
/// [`super::AlgorithmSpec::validate_population`]).
pub fn generate(
    method: WeightGeneration,
    n_obj: usize,
    n: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Vec<f64>>, AlgoError> {
    match method {
        WeightGeneration::Grid => {
            let h = grid_divisions(n_obj, n).map_err(|_| AlgoError::InvalidParameter {
                field: "population".into(),
                message: format!("{n} is not a grid weight count for {n_obj} objectives"),
            })?;
            let mut out = Vec::new();
            lattice(n_obj, h, &mut Vec::new(), &mut out);
            Ok(out
                .into_iter()
                .map(|w| w.iter().map(|&k| k as f64 / h as f64).collect())
                .collect())
        }
        WeightGeneration::LowDiscrepancy | WeightGeneration::Random => {
            if n_obj - 1 > PRIMES.len() {
                return Err(AlgoError::InvalidObjectives(format!(
                    "low-discrepancy weights support at most {} objectives",
                    PRIMES.len() + 1
                )));
            }
            let mut out: Vec<Vec<f64>> = (0..n_obj)
                .map(|i| {
                    let mut w = vec![0.0; n_obj];
                    w[i] = 1.0;
                    w
                })
                .collect();
            for k in n_obj..n {
                let u: Vec<f64> = (0..n_obj - 1)
                    .map(|d| {
                        if method == WeightGeneration::Random {
                            rng.random::<f64>()
                        } else {
                            radical_inverse(k as u64, PRIMES[d])
                        }
                    })
                    .collect();
                out.push(sample_from_simplex(&u));
            }
            Ok(out)
        }
    }
}

/// Indices of the `t` nearest weight vectors (Euclidean) of each weight, nearest first, the
/// weight itself included (distance 0); ties by index.
pub fn neighbourhoods(weights: &[Vec<f64>], t: usize) -> Vec<Vec<usize>> {
    let n = weights.len();
    (0..n)
        .map(|i| {
            let d: Vec<f64> = (0..n)
                .map(|j| {
                    weights[i]
                        .iter()
                        .zip(&weights[j])
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                })
                .collect();
            let mut idx: Vec<usize> = (0..n).collect();
            idx.sort_by(|&a, &b| d[a].total_cmp(&d[b]).then(a.cmp(&b)));
            idx.truncate(t);
            idx
        })
        .collect()
}

/// Scalarised fitness of `f` for weight `w` and ideal point `z` (PaGMO conventions: a zero
/// Tchebycheff weight counts as 1e-4; PBI uses theta = 5).
#[inline]
pub fn decompose(method: Decomposition, f: &[f64], w: &[f64], z: &[f64]) -> f64 {
    match method {
        Decomposition::Tchebycheff => {
            let mut fd = 0.0f64;
            for i in 0..f.len() {
                let wi = if w[i] == 0.0 { 1e-4 } else { w[i] };
                let t = wi * (f[i] - z[i]).abs();
                if t > fd {
                    fd = t;
                }
            }
            fd
        }
        Decomposition::Weighted => f.iter().zip(w).map(|(a, b)| a * b).sum(),
        Decomposition::Pbi => {
            const THETA: f64 = 5.0;
            let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
            let d1 = f
                .iter()
                .zip(z)
                .zip(w)
                .map(|((fi, zi), wi)| (fi - zi) * wi)
                .sum::<f64>()
                / norm;
            let d2 = f
                .iter()
                .zip(z)
                .zip(w)
                .map(|((fi, zi), wi)| (fi - (zi + d1 * wi / norm)).powi(2))
                .sum::<f64>()
                .sqrt();
            d1 + THETA * d2
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Murata et al. (2001) counts, thesis section 5.2.4: n_2(H) = H + 1, n_3(13) = 105.
    #[test]
    fn grid_counts_match_murata() {
        assert_eq!(grid_size(2, 99), 100);
        assert_eq!(grid_size(3, 13), 105);
        assert_eq!(grid_divisions(3, 105), Ok(13));
        assert_eq!(grid_divisions(3, 100), Err((Some(91), 105)));
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let w = generate(WeightGeneration::Grid, 3, 105, &mut rng).unwrap();
        assert_eq!(w.len(), 105);
        for v in &w {
            assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        for m in [WeightGeneration::LowDiscrepancy, WeightGeneration::Random] {
            let w = generate(m, 3, 50, &mut rng).unwrap();
            assert_eq!(w.len(), 50);
            assert_eq!(w[0], vec![1.0, 0.0, 0.0]);
            for v in &w {
                assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-12 && v.iter().all(|x| *x >= 0.0));
            }
        }
    }

    #[test]
    fn neighbourhood_includes_self_first() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let w = generate(WeightGeneration::Grid, 2, 11, &mut rng).unwrap();
        let nb = neighbourhoods(&w, 3);
        assert_eq!(nb[5], vec![5, 4, 6]);
        assert_eq!(nb[0], vec![0, 1, 2]);
    }

    /// Tchebycheff by hand: max(0.3*|2-0|, 0.7*|1-0|) = 0.7.
    #[test]
    fn decompositions_by_hand() {
        let z = [0.0, 0.0];
        assert!(
            (decompose(Decomposition::Tchebycheff, &[2.0, 1.0], &[0.3, 0.7], &z) - 0.7).abs()
                < 1e-15
        );
        assert!(
            (decompose(Decomposition::Weighted, &[2.0, 1.0], &[0.3, 0.7], &z) - 1.3).abs() < 1e-15
        );
        // PBI on the weight direction: d2 = 0, d1 = |f|.
        let s = 0.5f64.sqrt();
        assert!(
            (decompose(Decomposition::Pbi, &[1.0, 1.0], &[s, s], &z) - 2f64.sqrt()).abs() < 1e-12
        );
    }
}
