//! The rank test of `ascent experiment`: the Mann-Whitney U (Wilcoxon rank-sum) test of two
//! independent samples (the seeds of a variant against the seeds of the baseline), with an
//! exact two-sided p-value and the Vargha-Delaney A12 effect size.
//!
//! * U is scipy's `U1`: the rank sum of the first sample minus n1 (n1 + 1) / 2, ties at mid
//!   ranks; U1 + U2 = n1 n2.
//! * The p-value is exact: the permutation distribution of the rank sum given the pooled mid
//!   ranks (every split of the N = n1 + n2 values into n1 and n2 equally likely under the null
//!   hypothesis), counted by dynamic programming over doubled mid ranks, which are integers, so
//!   ties are handled exactly too. Two-sided p = min(1, 2 min(P(U <= u), P(U >= u))), scipy's
//!   convention for `method="exact"`. Without ties it equals the classical tables (and
//!   `scipy.stats.mannwhitneyu(x, y, method="exact")`); with ties it is the exact conditional
//!   test, which scipy only approximates.
//! * A12 = U1 / (n1 n2): the probability that a value of the first sample is larger than one of
//!   the second, ties counting half (0.5 = no effect). Rank-biserial r = 2 A12 - 1.
//!
//! Must never: panic on empty or non-finite input (NaN values are dropped; +-inf are ranked,
//! so "never reached" can be given as +inf).

/// The outcome of [`mann_whitney`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MannWhitney {
    pub n1: usize,
    pub n2: usize,
    /// U of the first sample (scipy's U1).
    pub u1: f64,
    /// Exact two-sided p-value.
    pub p: f64,
    /// Vargha-Delaney A12 of the first sample over the second.
    pub a12: f64,
}

impl MannWhitney {
    /// Rank-biserial correlation, 2 A12 - 1.
    pub fn rank_biserial(&self) -> f64 {
        2.0 * self.a12 - 1.0
    }

    /// The smallest two-sided p-value the test can give at these sample sizes (no ties):
    /// 2 / C(n1 + n2, n1).
    pub fn min_p(&self) -> f64 {
        min_two_sided_p(self.n1, self.n2)
    }
}

/// 2 / C(n1 + n2, n1), capped at 1: the smallest two-sided p-value of the exact test (0.1 for
/// 3 against 3 seeds, 0.0286 for 4 against 4, 0.00794 for 5 against 5).
pub fn min_two_sided_p(n1: usize, n2: usize) -> f64 {
    if n1 == 0 || n2 == 0 {
        return 1.0;
    }
    (2.0 / binomial(n1 + n2, n1)).min(1.0)
}

fn binomial(n: usize, k: usize) -> f64 {
    let k = k.min(n - k);
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Mid ranks (1-based) of `v` (no NaN), doubled so that they are integers.
fn doubled_mid_ranks(v: &[f64]) -> Vec<u64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0u64; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        // Positions i..=j (0-based) share the mid rank ((i+1) + (j+1)) / 2, doubled: i + j + 2.
        for &k in &idx[i..=j] {
            r[k] = (i + j + 2) as u64;
        }
        i = j + 1;
    }
    r
}

/// The Mann-Whitney U test of `x` against `y` (module docs). None when a sample is empty
/// after dropping NaN values.
pub fn mann_whitney(x: &[f64], y: &[f64]) -> Option<MannWhitney> {
    let x: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
    let y: Vec<f64> = y.iter().copied().filter(|v| !v.is_nan()).collect();
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let pooled: Vec<f64> = x.iter().chain(&y).copied().collect();
    let ranks = doubled_mid_ranks(&pooled);
    let r1: u64 = ranks[..n1].iter().sum();
    // Doubled: 2 U1 = 2 R1 - n1 (n1 + 1).
    let u1 = (r1 as f64 - (n1 * (n1 + 1)) as f64) / 2.0;
    // counts[k][s]: the number of k-subsets of the pooled values whose doubled ranks sum to s.
    let total: u64 = ranks.iter().sum();
    let max_sum = total as usize;
    let mut counts = vec![vec![0f64; max_sum + 1]; n1 + 1];
    counts[0][0] = 1.0;
    for &r in &ranks {
        let r = r as usize;
        for k in (1..=n1).rev() {
            let (lo, hi) = counts.split_at_mut(k);
            let (prev, cur) = (&lo[k - 1], &mut hi[0]);
            for s in (r..=max_sum).rev() {
                if prev[s - r] != 0.0 {
                    cur[s] += prev[s - r];
                }
            }
        }
    }
    let dist = &counts[n1];
    let all: f64 = dist.iter().sum();
    let obs = r1 as usize;
    let le: f64 = dist[..=obs].iter().sum::<f64>() / all;
    let ge: f64 = dist[obs..].iter().sum::<f64>() / all;
    let p = (2.0 * le.min(ge)).min(1.0);
    Some(MannWhitney {
        n1,
        n2,
        u1,
        p,
        a12: u1 / (n1 * n2) as f64,
    })
}

/// Holm's step-down adjustment of a family of p-values (same order as given): the i-th smallest
/// p becomes max over j <= i of min(1, (m - j + 1) p_(j)). Rejecting where the adjusted p is below
/// alpha keeps the chance of any false rejection in the family at most alpha.
pub fn holm(ps: &[f64]) -> Vec<f64> {
    let m = ps.len();
    let mut idx: Vec<usize> = (0..m).collect();
    idx.sort_by(|&a, &b| ps[a].total_cmp(&ps[b]));
    let mut out = vec![f64::NAN; m];
    let mut running = 0.0f64;
    for (rank, &i) in idx.iter().enumerate() {
        running = running.max(((m - rank) as f64 * ps[i]).min(1.0));
        out[i] = running;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs().max(1e-12)
    }

    /// Brute force: every n1-subset of the pooled indices, the rank sum of x's mid ranks.
    fn brute(x: &[f64], y: &[f64]) -> f64 {
        let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
        let ranks = doubled_mid_ranks(&pooled);
        let n = pooled.len();
        let n1 = x.len();
        let obs: u64 = ranks[..n1].iter().sum();
        let (mut le, mut ge, mut all) = (0u64, 0u64, 0u64);
        for mask in 0u32..(1 << n) {
            if mask.count_ones() as usize != n1 {
                continue;
            }
            let s: u64 = (0..n)
                .filter(|i| mask >> i & 1 == 1)
                .map(|i| ranks[i])
                .sum();
            all += 1;
            le += u64::from(s <= obs);
            ge += u64::from(s >= obs);
        }
        (2.0 * (le.min(ge) as f64) / all as f64).min(1.0)
    }

    /// Reference values computed once with SciPy 1.17.1, `scipy.stats.mannwhitneyu(x, y,
    /// alternative="two-sided", method="exact")` (`statistic` is U1, `pvalue` p):
    ///
    /// ```text
    /// x=[1,2,3],       y=[4,5,6]          -> U1=0.0,  p=0.1
    /// x=[4,5,6],       y=[1,2,3]          -> U1=9.0,  p=0.1
    /// x=[1,3,5],       y=[2,4,6]          -> U1=3.0,  p=0.7
    /// x=[1,2,4,7,9],   y=[3,5,6,8,10,11]  -> U1=8.0,  p=0.24675324675324672
    /// x=[0.8,0.83,1.89,1.04,1.45,1.38,1.91,1.64,0.73,1.46],
    /// y=[1.15,0.88,0.9,0.74,1.21]         -> U1=35.0, p=0.2544122544122544
    /// x=[1,2,3,4,5],   y=[6,7,8,9,10]     -> U1=0.0,  p=0.007936507936507936
    /// ```
    ///
    /// They agree with the published tables of the exact null distribution (e.g. Mann and
    /// Whitney 1947, Table I: for n1 = n2 = 3, P(U <= 0) = 0.050, so two-sided p = 0.100; for
    /// n1 = 5, n2 = 6, P(U <= 8) = 0.1234, two-sided 0.2468).
    #[test]
    fn exact_p_values_match_scipy_and_the_tables() {
        let cases: [(&[f64], &[f64], f64, f64); 4] = [
            (&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], 0.0, 0.1),
            (&[4.0, 5.0, 6.0], &[1.0, 2.0, 3.0], 9.0, 0.1),
            (&[1.0, 3.0, 5.0], &[2.0, 4.0, 6.0], 3.0, 0.7),
            (
                &[1.0, 2.0, 4.0, 7.0, 9.0],
                &[3.0, 5.0, 6.0, 8.0, 10.0, 11.0],
                8.0,
                SCIPY_5_6,
            ),
        ];
        for (x, y, u, p) in cases {
            let t = mann_whitney(x, y).unwrap();
            assert_eq!(t.u1, u, "{x:?} {y:?}");
            assert!(close(t.p, p), "{x:?} {y:?}: p {} != {p}", t.p);
            assert!(close(t.p, brute(x, y)));
        }
        let x = [0.8, 0.83, 1.89, 1.04, 1.45, 1.38, 1.91, 1.64, 0.73, 1.46];
        let y = [1.15, 0.88, 0.9, 0.74, 1.21];
        let t = mann_whitney(&x, &y).unwrap();
        assert_eq!(t.u1, 35.0);
        assert!(close(t.p, SCIPY_10_5), "p {}", t.p);
        assert!(close(t.a12, 0.7));
        assert!(close(t.rank_biserial(), 0.4));
    }

    const SCIPY_5_6: f64 = 0.24675324675324672;
    const SCIPY_10_5: f64 = 0.2544122544122544;

    /// Holm's adjustment, worked by hand: sorted 0.01, 0.02, 0.04, 0.3 times 4, 3, 2, 1 give
    /// 0.04, 0.06, 0.08, 0.3 (already increasing), returned in the order given.
    #[test]
    fn holm_adjustment() {
        let a = holm(&[0.04, 0.3, 0.01, 0.02]);
        let want = [0.08, 0.3, 0.04, 0.06];
        for (x, w) in a.iter().zip(want) {
            assert!(close(*x, w), "{a:?}");
        }
        // Monotone: a larger p never gets a smaller adjusted p; capped at 1.
        assert_eq!(holm(&[0.5, 0.4]), vec![0.8, 0.8]);
        assert_eq!(holm(&[0.1]), vec![0.1]);
        assert!(holm(&[]).is_empty());
    }

    /// The smallest p-values of the exact test: 2 / C(n1 + n2, n1).
    #[test]
    fn smallest_p_values() {
        assert!(close(min_two_sided_p(3, 3), 0.1));
        assert!(close(min_two_sided_p(4, 4), 2.0 / 70.0));
        assert!(close(min_two_sided_p(5, 5), 2.0 / 252.0));
        assert_eq!(min_two_sided_p(1, 1), 1.0);
        let t = mann_whitney(&[1.0, 2.0, 3.0, 4.0, 5.0], &[6.0, 7.0, 8.0, 9.0, 10.0]).unwrap();
        assert!(close(t.p, t.min_p()));
        assert_eq!(t.a12, 0.0);
    }

    /// Ties: the exact conditional distribution, checked by enumeration and against SciPy 1.17.1's
    /// exhaustive permutation test of U1 (`scipy.stats.permutation_test((x, y), U1,
    /// permutation_type="independent", alternative="two-sided", n_resamples=np.inf)` ->
    /// statistic 3.0, pvalue 0.15873015873015872; the asymptotic `mannwhitneyu` gives 0.0978).
    /// Identical samples give p = 1 and A12 = 0.5; +inf ranks last ("never reached"); NaN is
    /// dropped; an empty sample is None.
    #[test]
    fn ties_infinities_and_empty_samples() {
        let x = [1.0, 2.0, 2.0, 3.0];
        let y = [2.0, 3.0, 3.0, 4.0, 4.0];
        let t = mann_whitney(&x, &y).unwrap();
        assert!(close(t.p, brute(&x, &y)), "{} {}", t.p, brute(&x, &y));
        assert!(close(t.p, 0.15873015873015872), "{}", t.p);
        assert_eq!(t.u1, 3.0);
        let same = mann_whitney(&[5.0, 5.0, 5.0], &[5.0, 5.0, 5.0]).unwrap();
        assert_eq!(same.p, 1.0);
        assert_eq!(same.a12, 0.5);
        let inf = f64::INFINITY;
        let t = mann_whitney(&[100.0, 200.0, 300.0], &[inf, inf, inf]).unwrap();
        assert_eq!(t.u1, 0.0);
        assert!(close(t.p, 0.1));
        let t = mann_whitney(&[1.0, f64::NAN, 2.0], &[3.0, 4.0]).unwrap();
        assert_eq!((t.n1, t.n2), (2, 2));
        assert!(mann_whitney(&[], &[1.0]).is_none());
        assert!(mann_whitney(&[f64::NAN], &[1.0]).is_none());
    }
}
