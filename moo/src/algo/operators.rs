//! Variation operators: bounded SBX crossover (Deb and Agrawal 1995, thesis equations
//! 5.15-5.19), polynomial mutation (PaGMO's form), binary tournament on rank and crowding, and
//! uniform sampling. All randomness comes from the generator passed in. Pure.

use ascent_shared::Bounds;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Uniform random vector within the bounds (a fixed variable gives its bound).
pub fn random_vector(bounds: &Bounds, rng: &mut ChaCha8Rng) -> Vec<f64> {
    bounds
        .lower
        .iter()
        .zip(&bounds.upper)
        .map(|(&lo, &hi)| {
            let u: f64 = rng.random();
            (lo + u * (hi - lo)).clamp(lo, hi)
        })
        .collect()
}

/// Bounded simulated binary crossover. With probability `cr` the pair is crossed; then each
/// variable is crossed with probability 1/2 (when the parents differ by more than 1e-14). The
/// spread factor of each child uses its own bound (beta_L for the lower child, beta_U for the
/// upper one, thesis equations 5.18-5.19, as in Deb's reference code); children are then swapped
/// with probability 1/2.
pub fn sbx(
    p1: &[f64],
    p2: &[f64],
    bounds: &Bounds,
    cr: f64,
    eta_c: f64,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<f64>) {
    let mut c1 = p1.to_vec();
    let mut c2 = p2.to_vec();
    let u: f64 = rng.random();
    if u >= cr {
        return (c1, c2);
    }
    let inv = 1.0 / (eta_c + 1.0);
    for i in 0..p1.len() {
        let (lb, ub) = (bounds.lower[i], bounds.upper[i]);
        let r: f64 = rng.random();
        if !(r < 0.5 && (p1[i] - p2[i]).abs() > 1e-14 && lb < ub) {
            continue;
        }
        let (y1, y2) = if p1[i] < p2[i] {
            (p1[i], p2[i])
        } else {
            (p2[i], p1[i])
        };
        let rand01: f64 = rng.random();
        let spread = |beta: f64| -> f64 {
            let alpha = 2.0 - beta.powf(-(eta_c + 1.0));
            if rand01 <= 1.0 / alpha {
                (rand01 * alpha).powf(inv)
            } else {
                (1.0 / (2.0 - rand01 * alpha)).powf(inv)
            }
        };
        let beta_l = 1.0 + 2.0 * (y1 - lb) / (y2 - y1);
        let beta_u = 1.0 + 2.0 * (ub - y2) / (y2 - y1);
        let a = (0.5 * ((y1 + y2) - spread(beta_l) * (y2 - y1))).clamp(lb, ub);
        let b = (0.5 * ((y1 + y2) + spread(beta_u) * (y2 - y1))).clamp(lb, ub);
        let s: f64 = rng.random();
        if s < 0.5 {
            c1[i] = a;
            c2[i] = b;
        } else {
            c1[i] = b;
            c2[i] = a;
        }
    }
    (c1, c2)
}

/// Polynomial mutation (Deb and Deb 2014, in PaGMO's bounded form): each variable mutates with
/// probability `pm`; the perturbation is scaled by the distance to the bounds, and the result is
/// clamped into them.
#[allow(clippy::needless_range_loop)] // x and both bounds are indexed together
pub fn polynomial_mutation(
    x: &mut [f64],
    bounds: &Bounds,
    pm: f64,
    eta_m: f64,
    rng: &mut ChaCha8Rng,
) {
    let mut_pow = 1.0 / (eta_m + 1.0);
    for j in 0..x.len() {
        let (yl, yu) = (bounds.lower[j], bounds.upper[j]);
        let u: f64 = rng.random();
        if !(u < pm && yl < yu) {
            continue;
        }
        let y = x[j];
        let delta1 = (y - yl) / (yu - yl);
        let delta2 = (yu - y) / (yu - yl);
        let rnd: f64 = rng.random();
        let deltaq = if rnd < 0.5 {
            let xy = 1.0 - delta1;
            let val = 2.0 * rnd + (1.0 - 2.0 * rnd) * xy.powf(eta_m + 1.0);
            val.powf(mut_pow) - 1.0
        } else {
            let xy = 1.0 - delta2;
            let val = 2.0 * (1.0 - rnd) + 2.0 * (rnd - 0.5) * xy.powf(eta_m + 1.0);
            1.0 - val.powf(mut_pow)
        };
        x[j] = (y + deltaq * (yu - yl)).clamp(yl, yu);
    }
}

/// Binary tournament on (rank, crowding distance); a full tie is decided by a coin.
pub fn tournament(a: usize, b: usize, rank: &[usize], cd: &[f64], rng: &mut ChaCha8Rng) -> usize {
    if rank[a] != rank[b] {
        return if rank[a] < rank[b] { a } else { b };
    }
    if cd[a] != cd[b] {
        return if cd[a] > cd[b] { a } else { b };
    }
    let u: f64 = rng.random();
    if u < 0.5 {
        a
    } else {
        b
    }
}

/// Fisher-Yates shuffle from our generator (explicit so the draw sequence is ours to keep).
pub fn shuffle(v: &mut [usize], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn operators_stay_in_bounds() {
        let b = Bounds {
            lower: vec![0.0, -5.0, 2.0],
            upper: vec![1.0, 5.0, 2.0],
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let p1 = random_vector(&b, &mut rng);
            let p2 = random_vector(&b, &mut rng);
            let (mut c1, c2) = sbx(&p1, &p2, &b, 1.0, 10.0, &mut rng);
            polynomial_mutation(&mut c1, &b, 1.0, 20.0, &mut rng);
            for c in [&c1, &c2] {
                assert!(b.check(c).is_ok(), "{c:?}");
            }
        }
    }

    /// SBX preserves the parents' mean per crossed variable when neither child is clamped
    /// (Deb and Agrawal 1995): (c1 + c2) / 2 = (p1 + p2) / 2 with no bound active.
    #[test]
    fn sbx_preserves_mean_far_from_bounds() {
        let b = Bounds::uniform(1, -1000.0, 1000.0);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..200 {
            let (c1, c2) = sbx(&[0.2], &[0.7], &b, 1.0, 10.0, &mut rng);
            assert!(((c1[0] + c2[0]) - 0.9).abs() < 1e-9, "{c1:?} {c2:?}");
        }
    }
}
