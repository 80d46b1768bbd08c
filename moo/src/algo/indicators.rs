//! Quality indicators: IGD against a known front, Deb's spread Δ (2 objectives), Schott's
//! spacing and the mean finite crowding distance. Pure.

use super::pareto::crowding_distance;

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Inverted generational distance: the mean, over the reference front, of the Euclidean
/// distance to the nearest point of `front`. Infinity if `front` is empty, 0 if the reference
/// front is empty.
pub fn igd(front: &[Vec<f64>], reference_front: &[Vec<f64>]) -> f64 {
    if reference_front.is_empty() {
        return 0.0;
    }
    if front.is_empty() {
        return f64::INFINITY;
    }
    reference_front
        .iter()
        .map(|r| {
            front
                .iter()
                .map(|p| dist(p, r))
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / reference_front.len() as f64
}

/// Generational distance: mean distance from each point of `front` to the reference front.
pub fn gd(front: &[Vec<f64>], reference_front: &[Vec<f64>]) -> f64 {
    igd(reference_front, front)
}

/// Deb's spread Δ (Deb et al. 2002) for a 2-objective front: (d_f + d_l + Σ|d_i − d̄|) /
/// (d_f + d_l + (N − 1) d̄), with d_i the gaps between consecutive points (sorted by f1) and
/// d_f, d_l the distances from the reference front's extremes to the front's extremes. 0 for a
/// perfectly even front that reaches the extremes. None for fewer than 2 points or not 2-D.
pub fn spread(front: &[Vec<f64>], reference_front: &[Vec<f64>]) -> Option<f64> {
    if front.len() < 2 || front.iter().any(|p| p.len() != 2) || reference_front.is_empty() {
        return None;
    }
    let mut f = front.to_vec();
    f.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let lo = reference_front
        .iter()
        .min_by(|a, b| a[0].total_cmp(&b[0]))
        .expect("non-empty");
    let hi = reference_front
        .iter()
        .max_by(|a, b| a[0].total_cmp(&b[0]))
        .expect("non-empty");
    let df = dist(lo, &f[0]);
    let dl = dist(hi, &f[f.len() - 1]);
    let gaps: Vec<f64> = f.windows(2).map(|w| dist(&w[0], &w[1])).collect();
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let dev: f64 = gaps.iter().map(|g| (g - mean).abs()).sum();
    let denom = df + dl + gaps.len() as f64 * mean;
    if denom == 0.0 {
        return Some(0.0);
    }
    Some((df + dl + dev) / denom)
}

/// Schott's spacing: standard deviation of each point's L1 distance to its nearest neighbour.
/// 0 for an evenly spaced front; None for fewer than 2 points.
pub fn spacing(front: &[Vec<f64>]) -> Option<f64> {
    let n = front.len();
    if n < 2 {
        return None;
    }
    let d: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i)
                .map(|j| {
                    front[i]
                        .iter()
                        .zip(&front[j])
                        .map(|(a, b)| (a - b).abs())
                        .sum::<f64>()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mean = d.iter().sum::<f64>() / n as f64;
    Some((d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt())
}

/// Mean of the finite crowding distances of a front (a diversity measure; extremes excluded).
pub fn mean_crowding(front: &[Vec<f64>]) -> Option<f64> {
    let cd: Vec<f64> = crowding_distance(front)
        .into_iter()
        .filter(|c| c.is_finite())
        .collect();
    if cd.is_empty() {
        return None;
    }
    Some(cd.iter().sum::<f64>() / cd.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn igd_by_hand() {
        let r = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        assert_eq!(igd(&r, &r), 0.0);
        // Front {(0,1)}: distances 0 and sqrt(2) → mean sqrt(2)/2.
        let f = vec![vec![0.0, 1.0]];
        assert!((igd(&f, &r) - 2f64.sqrt() / 2.0).abs() < 1e-15);
        assert!(igd(&[], &r).is_infinite());
    }

    #[test]
    fn spread_and_spacing_of_even_front() {
        let f: Vec<Vec<f64>> = (0..11)
            .map(|i| vec![i as f64 / 10.0, 1.0 - i as f64 / 10.0])
            .collect();
        assert!(spread(&f, &f).unwrap() < 1e-12);
        assert!(spacing(&f).unwrap() < 1e-12);
        let uneven = vec![vec![0.0, 1.0], vec![0.1, 0.9], vec![1.0, 0.0]];
        assert!(spread(&uneven, &f).unwrap() > 0.5);
        assert!(mean_crowding(&f).unwrap() > 0.0);
    }
}
