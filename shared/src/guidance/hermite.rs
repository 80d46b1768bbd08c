//! Monotone piecewise-cubic Hermite interpolation (Fritsch and Carlson 1980), used for the
//! guidance parameters between control nodes (thesis section 6.2.2, Eq 6.8).
//!
//! Note: the thesis prints H_2(t) = t^3 - 2t^2 + 1; the Hermite basis function is
//! t^3 - 2t^2 + t (a misprint), which is what is used here.

use super::error::GuidanceError;

/// Monotone cubic Hermite interpolant through strictly increasing `xs`.
/// Constant extrapolation (clamps) outside `[xs[0], xs[n-1]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct MonotoneHermite {
    xs: Vec<f64>,
    ys: Vec<f64>,
    ms: Vec<f64>,
}

impl MonotoneHermite {
    /// Builds the interpolant. `xs` must be strictly increasing and every value finite; at least
    /// one node is required (one node: constant, two nodes: linear).
    pub fn new(xs: Vec<f64>, ys: Vec<f64>) -> Result<Self, GuidanceError> {
        if xs.is_empty() {
            return Err(GuidanceError::Interpolation("no nodes".into()));
        }
        if xs.len() != ys.len() {
            return Err(GuidanceError::Interpolation(format!(
                "{} abscissae but {} values",
                xs.len(),
                ys.len()
            )));
        }
        if let Some(i) = xs.iter().chain(ys.iter()).position(|v| !v.is_finite()) {
            return Err(GuidanceError::Interpolation(format!(
                "non-finite node data at position {i}"
            )));
        }
        if let Some(i) = xs
            .windows(2)
            .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(GuidanceError::Interpolation(format!(
                "abscissae not strictly increasing at node {}",
                i + 1
            )));
        }
        let n = xs.len();
        let mut ms = vec![0.0; n];
        if n >= 2 {
            let d: Vec<f64> = (0..n - 1)
                .map(|k| (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k]))
                .collect();
            ms[0] = d[0];
            ms[n - 1] = d[n - 2];
            for k in 1..n - 1 {
                ms[k] = if d[k - 1] * d[k] <= 0.0 {
                    0.0
                } else {
                    0.5 * (d[k - 1] + d[k])
                };
            }
            for k in 0..n - 1 {
                if d[k] == 0.0 {
                    ms[k] = 0.0;
                    ms[k + 1] = 0.0;
                    continue;
                }
                let a = ms[k] / d[k];
                let b = ms[k + 1] / d[k];
                // Endpoint slopes may point the wrong way only if the secant changes sign.
                if a < 0.0 {
                    ms[k] = 0.0;
                }
                if b < 0.0 {
                    ms[k + 1] = 0.0;
                }
                let s = a * a + b * b;
                if s > 9.0 {
                    let tau = 3.0 / s.sqrt();
                    ms[k] = tau * a * d[k];
                    ms[k + 1] = tau * b * d[k];
                }
            }
        }
        Ok(Self { xs, ys, ms })
    }

    /// The same interpolant with zero slope at the first and/or the last node: a boundary node
    /// shared by two consecutive legs of the mission then has the same (zero) derivative on both
    /// sides (thesis section 8.2: "fixed derivative values" at the phase boundaries). A zero
    /// end slope keeps the interpolant monotone (Fritsch and Carlson's region contains it).
    pub fn with_flat_ends(mut self, first: bool, last: bool) -> Self {
        let n = self.ms.len();
        if first && n > 0 {
            self.ms[0] = 0.0;
        }
        if last && n > 0 {
            self.ms[n - 1] = 0.0;
        }
        self
    }

    /// Node abscissae.
    pub fn xs(&self) -> &[f64] {
        &self.xs
    }

    /// Node values.
    pub fn ys(&self) -> &[f64] {
        &self.ys
    }

    /// Interpolated value at `x` (clamped to the end values outside the node range; a NaN `x`
    /// gives the first node's value).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if n == 1 || x.is_nan() || x <= self.xs[0] {
            return self.ys[0];
        }
        if x >= self.xs[n - 1] {
            return self.ys[n - 1];
        }
        // Few nodes (<= ~20): a linear scan beats a binary search.
        let mut k = 0;
        while k + 2 < n && x >= self.xs[k + 1] {
            k += 1;
        }
        self.segment(k, x)
    }

    /// [`eval`](Self::eval) with the node interval searched from `*hint` (updated to the
    /// interval of `x`): the same interval, so the same bits, and no scan from the first node
    /// when `x` moves slowly (the guidance's E_hat from one step to the next).
    #[inline]
    pub fn eval_from(&self, x: f64, hint: &mut usize) -> f64 {
        let n = self.xs.len();
        if n == 1 || x.is_nan() || x <= self.xs[0] {
            return self.ys[0];
        }
        if x >= self.xs[n - 1] {
            return self.ys[n - 1];
        }
        // The interval k with xs[k] <= x < xs[k + 1] (k <= n - 2), as in `eval`.
        let mut k = (*hint).min(n - 2);
        while k > 0 && x < self.xs[k] {
            k -= 1;
        }
        while k + 2 < n && x >= self.xs[k + 1] {
            k += 1;
        }
        *hint = k;
        self.segment(k, x)
    }

    /// The cubic of interval k at x (xs[k] <= x <= xs[k + 1]).
    #[inline(always)]
    fn segment(&self, k: usize, x: f64) -> f64 {
        let h = self.xs[k + 1] - self.xs[k];
        let t = (x - self.xs[k]) / h;
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * self.ys[k] + h10 * h * self.ms[k] + h01 * self.ys[k + 1] + h11 * h * self.ms[k + 1]
    }
}
