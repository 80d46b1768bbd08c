//! Instantaneous pitch trim (thesis section 3.2.4, Eq 3.20-3.24; MODEL.md "Trim").
//!
//! # Moment about the centre of gravity (positive nose-up)
//! ```text
//! M_cg(delta) = q S c Cm_mrc(delta) + x_cg (L cos(alpha) + D sin(alpha)) + M_TVC
//! M_TVC       = (x_cT - x_cg) T sin(eps_T)
//! ```
//! * `x_cg` is the c.g. position **aft** of the moment reference centre ([`super::x_cg_m`]):
//!   lift and drag act at the reference centre, ahead of the c.g., so their body-normal
//!   component `L cos a + D sin a` pitches the nose up (README "Combination rule", Eq 3.20).
//! * `x_cT` = [`super::X_CT_M`] = 19.10 m aft of the reference centre, i.e. `x_cT - x_cg` aft
//!   of the c.g. `eps_T` is positive when the exhaust is deflected upwards (thesis L956), so
//!   the thrust vector tilts towards body +z (down) and, acting aft of the c.g., pitches the
//!   nose up: positive `eps_T` gives a positive moment (Eq 3.22). The thrust component normal to
//!   the velocity is then `T sin(alpha - eps_T)` (MODEL.md).
//! * Elevon positive = trailing edge up, which increases Cm (README).
//!
//! # TVC share
//! * [`TvcMode::Off`]: eps_T = 0.
//! * [`TvcMode::EpsT`]: the given eps_T, clamped to +-`max_eps_t_rad` (`saturated_tvc` set).
//! * [`TvcMode::Ftvc`]: TVC supplies `fraction` of the moment required at zero elevon:
//!   `M_TVC = -fraction * M_cg,aero(delta = 0)`, `sin(eps_T) = M_TVC / ((x_cT - x_cg) T)`,
//!   with |eps_T| <= `max_eps_t_rad` (`saturated_tvc` when the limit, or zero thrust, prevents
//!   the share from being delivered).
//!
//! # Elevon solve
//! With Mach and alpha fixed, the table gives CL, CD and Cm as exact polynomials in the elevon
//! deflection (degree <= 5, [`super::aero::ElevonPoly`]), so `M_cg(delta) / (q S c)` is one
//! polynomial. The solver scans [-20, 20] deg in 1 deg steps for sign changes, takes the
//! bracket of the root closest to 0 deg, and refines it with safeguarded Newton (bisection
//! fallback) to `|M_cg| <= 1e-12 q S c`, started from the midpoint or, with
//! [`Vehicle::trim_with_guess`], from a guess inside the bracket (the propagator passes the
//! previous guidance step's elevon; the bracket, hence the root, does not depend on it). If there is no sign change the required deflection is
//! outside the limits: the elevon saturates at the end (+-20 deg) with the smaller |M_cg|,
//! `saturated_elevon` is set and the residual moment is reported (never a panic).
//!
//! # Degenerate inputs (documented behaviour, all outputs finite)
//! * q <= 0 (or NaN): no aerodynamic forces or authority; elevon 0, lift = drag = 0, and the
//!   residual is the TVC moment (0 except for a given eps_T with thrust); `saturated_elevon` is
//!   set iff that residual is non-zero.
//! * NaN Mach / alpha / mass / thrust / eps_T / fraction are replaced by the table's lowest Mach,
//!   alpha 0, the gross mass of the c.g. fit, zero thrust, eps_T 0, fraction 0; infinite alpha,
//!   thrust or fraction likewise (infinite Mach and mass are clamped). Negative thrust is treated
//!   as 0, and a non-finite `max_eps_t_rad` as 0 (no TVC authority).
//! * Alpha is clamped to [0, 12] deg for the coefficients (Table 3.1 / README I4) but the actual
//!   alpha is used in the moment transfer.
//!
//! Pure: no I/O, no global state; [`Vehicle`] is immutable, `Send + Sync` and cheap to share
//! behind an `Arc`.

use super::aero::{AeroOptions, AeroTables};
use super::aero::{ElevonPoly, ELEVON_POLY_DEGREE};
use super::constants::{C_REF_M, ELEVON_MAX_DEG, S_REF_M2, X_CT_M};
use super::engine::Engine;
use super::mass::x_cg_m;

/// Thrust-vector-control mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TvcMode {
    /// No thrust deflection.
    Off,
    /// Given thrust-elevation angle, rad (positive: exhaust deflected upwards, nose-up moment).
    EpsT { eps_t_rad: f64 },
    /// TVC supplies this fraction of the moment required at zero elevon deflection.
    Ftvc { fraction: f64 },
}

/// Trim input.
#[derive(Debug, Clone, Copy)]
pub struct TrimInput {
    pub mach: f64,
    pub alpha_rad: f64,
    pub q_pa: f64,
    pub thrust_n: f64,
    pub mass_kg: f64,
    pub tvc: TvcMode,
}

/// Trim result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimResult {
    /// Common deflection of both elevons, deg (positive trailing edge up).
    pub elevon_deg: f64,
    /// Thrust-elevation angle, rad.
    pub eps_t_rad: f64,
    /// Trimmed lift and drag coefficients (elevon increments included).
    pub cl: f64,
    pub cd: f64,
    /// q S CL, q S CD, N.
    pub lift_n: f64,
    pub drag_n: f64,
    /// Total moment about the c.g. at the solution (0 when trimmed), N m.
    pub residual_moment_nm: f64,
    /// The elevon is at a limit and the moment is not zero.
    pub saturated_elevon: bool,
    /// TVC could not deliver the requested eps_T / share (limit or no thrust).
    pub saturated_tvc: bool,
}

/// The vehicle: aerodynamic tables, engine, TVC limit. Cloning is cheap (the aerodynamic table
/// data are shared behind an `Arc`).
#[derive(Debug, Clone)]
pub struct Vehicle {
    pub aero: AeroTables,
    pub engine: Engine,
    /// TVC deflection limit, rad (25 deg, Table 3.1).
    pub max_eps_t_rad: f64,
    /// Thrust point aft of the moment reference centre, m ([`X_CT_M`]; moved by the
    /// verification's thrust-point perturbation).
    pub x_ct_m: f64,
}

/// The trim's input sanitising (module docs, "Degenerate inputs"): alpha finite (else 0), q
/// and thrust positive and finite (else 0).
#[inline]
fn sanitised(input: &TrimInput) -> (f64, f64, f64) {
    let alpha = if input.alpha_rad.is_finite() {
        input.alpha_rad
    } else {
        0.0
    };
    let q = if input.q_pa > 0.0 && input.q_pa < f64::INFINITY {
        input.q_pa
    } else {
        0.0
    };
    let thrust = if input.thrust_n > 0.0 && input.thrust_n < f64::INFINITY {
        input.thrust_n
    } else {
        0.0
    };
    (alpha, q, thrust)
}

/// Tolerance of the elevon solve on |M_cg| / (q S c).
const TRIM_TOL: f64 = 1e-12;

/// Moment polynomial (per q S c) in the elevon deflection: c Cm + x_cg (CL cos a + CD sin a), / c.
#[derive(Debug, Clone, Copy)]
struct MomentPoly {
    c: [f64; ELEVON_POLY_DEGREE + 1],
}

impl MomentPoly {
    fn new(p: &ElevonPoly, x_cg_over_c: f64, cos_a: f64, sin_a: f64) -> Self {
        let mut c = [0.0; ELEVON_POLY_DEGREE + 1];
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = p.c[2][k] + x_cg_over_c * (p.c[0][k] * cos_a + p.c[1][k] * sin_a);
        }
        Self { c }
    }

    #[inline]
    fn eval(&self, d: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, ck| acc * d + ck)
    }

    #[inline]
    fn deriv(&self, d: f64) -> f64 {
        let mut acc = 0.0;
        for k in (1..self.c.len()).rev() {
            acc = acc * d + k as f64 * self.c[k];
        }
        acc
    }
}

impl MomentPoly {
    /// Coefficients of the derivative in the elevon (ascending).
    fn derivative(&self) -> [f64; ELEVON_POLY_DEGREE] {
        let mut dc = [0.0; ELEVON_POLY_DEGREE];
        for (k, d) in dc.iter_mut().enumerate() {
            *d = (k + 1) as f64 * self.c[k + 1];
        }
        dc
    }

    /// Sufficient test that the moment is strictly monotone in [-20, 20] deg: the derivative's
    /// constant term exceeds the bound of its other terms over the interval.
    fn is_monotone_on_limits(&self) -> bool {
        self.is_monotone_on(ELEVON_MAX_DEG)
    }

    /// The same sufficient test on [lo, hi] deg, about the interval's centre (the Taylor
    /// coefficients there, as in `solve_local`).
    fn is_monotone_between(&self, lo: f64, hi: f64) -> bool {
        let (c, r) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let mut t = self.c;
        let n = t.len();
        for i in 0..n - 1 {
            for k in (i..n - 1).rev() {
                t[k] += c * t[k + 1];
            }
        }
        let mut bound = 0.0;
        let mut rk = 1.0;
        for (k, tk) in t.iter().enumerate().skip(2) {
            rk *= r;
            bound += k as f64 * tk.abs() * rk;
        }
        t[1].abs() > bound
    }

    /// The same sufficient test on [-r, r] deg.
    fn is_monotone_on(&self, r: f64) -> bool {
        let d0 = self.c[1].abs();
        let mut bound = 0.0;
        let mut rk = 1.0;
        for k in 2..self.c.len() {
            rk *= r;
            bound += k as f64 * self.c[k].abs() * rk;
        }
        d0 > bound
    }
}

/// Elevon for a moment that is monotone over the limits: the unique root, or saturation at the
/// end with the smaller |moment| when the root lies outside. The solvers also return
/// `m.eval(elevon) + offset` when they evaluated it at the returned deflection (the same
/// expression, so the same bits), so that the residual need not be evaluated again.
fn solve_monotone(m: &MomentPoly, offset: f64, guess: f64) -> (f64, bool, Option<f64>) {
    let (lo, hi) = (-ELEVON_MAX_DEG, ELEVON_MAX_DEG);
    let (f_lo, f_hi) = (m.eval(lo) + offset, m.eval(hi) + offset);
    if (f_lo < 0.0) == (f_hi < 0.0) && f_lo != 0.0 && f_hi != 0.0 {
        return if f_lo.abs() <= f_hi.abs() {
            (lo, true, Some(f_lo))
        } else {
            (hi, true, Some(f_hi))
        };
    }
    let (x, fx) = solve_bracketed_with(m, offset, lo, hi, f_lo, f_hi, guess);
    (x, false, fx)
}

/// Elevon for a general moment polynomial: the 1-deg cell nearest to 0 deg that contains a sign
/// change (negative side first on ties), refined by [`solve_bracketed`]; saturation at the end
/// with the smaller |moment| when there is no sign change in [-20, 20] deg.
fn solve_by_search(m: &MomentPoly, offset: f64, guess: f64) -> (f64, bool, Option<f64>) {
    let f = |d: f64| m.eval(d) + offset;
    let n_half = ELEVON_MAX_DEG as i32; // 20 one-degree cells on each side
    let f_zero = f(0.0);
    let (mut f_neg, mut f_pos) = (f_zero, f_zero); // values at -k and +k
    for k in 0..n_half {
        let (lo, hi) = (-(k as f64) - 1.0, k as f64 + 1.0);
        let (f_lo, f_hi) = (f(lo), f(hi));
        if (f_lo <= 0.0) != (f_neg < 0.0) || f_lo == 0.0 || f_neg == 0.0 {
            let (x, fx) = solve_bracketed(m, offset, lo, lo + 1.0, guess);
            return (x, false, fx);
        }
        if (f_hi <= 0.0) != (f_pos < 0.0) || f_hi == 0.0 || f_pos == 0.0 {
            let (x, fx) = solve_bracketed(m, offset, hi - 1.0, hi, guess);
            return (x, false, fx);
        }
        f_neg = f_lo;
        f_pos = f_hi;
    }
    // f_neg = f(-20), f_pos = f(20) (the last k: -(19) - 1 and 19 + 1, exact).
    if f_neg.abs() <= f_pos.abs() {
        (-ELEVON_MAX_DEG, true, Some(f_neg))
    } else {
        (ELEVON_MAX_DEG, true, Some(f_pos))
    }
}

/// Elevon for a general moment polynomial, continued from `prev` (deg, finite): of all the
/// roots in [-20, 20] deg, the one nearest to `prev` (the lower on ties); saturation as
/// [`solve_by_search`] when there is none. The roots are isolated exactly, not by a scan: the
/// moment is monotone between consecutive roots of its derivative ([`poly_roots_in`]), so each
/// such interval with a sign change holds one root, refined by [`solve_bracketed_with`] from
/// `prev`. (A 1-deg scan misses two roots in one cell: near Mach 3 that made the elevon of a
/// continuously flown trajectory jump between -12 and -5 deg from one stage to the next.)
/// Along a trajectory whose controls change continuously this follows one trim branch for as
/// long as it exists; the root nearest 0 deg may jump between branches.
fn solve_nearest(m: &MomentPoly, offset: f64, prev: f64) -> (f64, bool, Option<f64>) {
    let f = |d: f64| m.eval(d) + offset;
    if let Some(local) = solve_local(m, offset, prev) {
        return local;
    }
    let crit = poly_roots_in(&m.derivative(), -ELEVON_MAX_DEG, ELEVON_MAX_DEG);
    let f_first = f(-ELEVON_MAX_DEG);
    let (mut lo, mut f_lo) = (-ELEVON_MAX_DEG, f_first);
    let mut best: Option<(f64, f64, Option<f64>)> = None; // (distance, root, residual)
    let mut consider = |x: f64, fx: Option<f64>| {
        let dist = (x - prev).abs();
        if best.is_none_or(|(d, _, _)| dist < d) {
            best = Some((dist, x, fx));
        }
    };
    if f_lo == 0.0 {
        consider(lo, Some(f_lo));
    }
    for &hi in crit
        .as_slice()
        .iter()
        .chain(std::iter::once(&ELEVON_MAX_DEG))
    {
        if hi <= lo {
            continue;
        }
        let f_hi = f(hi);
        if f_hi == 0.0 {
            consider(hi, Some(f_hi));
        } else if f_lo != 0.0 && (f_lo < 0.0) != (f_hi < 0.0) {
            let (x, fx) = solve_bracketed_with(m, offset, lo, hi, f_lo, f_hi, prev);
            consider(x, fx);
        }
        (lo, f_lo) = (hi, f_hi);
    }
    match best {
        Some((_, x, fx)) => (x, false, fx),
        None => {
            if f_first.abs() <= f_lo.abs() {
                (-ELEVON_MAX_DEG, true, Some(f_first))
            } else {
                (ELEVON_MAX_DEG, true, Some(f_lo))
            }
        }
    }
}

/// The fast path of [`solve_nearest`]: along a trajectory the previous elevon is next to the
/// root. With the Taylor coefficients t_k of the moment at `prev` and the Newton step
/// d = -t_0 / t_1, the root is the nearest one, and the only one in [prev - r, prev + r]
/// (r = 2|d| + 1e-6 deg), when the moment is strictly monotone there (|t_1| exceeds the bound
/// of the other terms of the derivative, sum k |t_k| r^(k-1)) and changes sign at its ends.
/// None when that does not hold (near a fold of the trim, or a start far from a root): the
/// caller isolates all roots.
fn solve_local(m: &MomentPoly, offset: f64, prev: f64) -> Option<(f64, bool, Option<f64>)> {
    // Taylor shift by repeated synthetic division: t = coefficients of f(prev + u) in u.
    let mut t = m.c;
    t[0] += offset;
    let n = t.len();
    for i in 0..n - 1 {
        for k in (i..n - 1).rev() {
            t[k] += prev * t[k + 1];
        }
    }
    if t[1] == 0.0 || !t[1].is_finite() {
        return None;
    }
    let r = 2.0 * (t[0] / t[1]).abs() + 1e-6;
    let (lo, hi) = (prev - r, prev + r);
    if lo < -ELEVON_MAX_DEG || hi > ELEVON_MAX_DEG {
        return None;
    }
    let mut bound = 0.0;
    let mut rk = 1.0;
    for (k, tk) in t.iter().enumerate().skip(2) {
        bound += k as f64 * tk.abs() * rk * r;
        rk *= r;
    }
    if t[1].abs() <= bound {
        return None;
    }
    let (f_lo, f_hi) = (m.eval(lo) + offset, m.eval(hi) + offset);
    if f_lo == 0.0 || f_hi == 0.0 || (f_lo < 0.0) == (f_hi < 0.0) {
        return None;
    }
    let (x, fx) = solve_bracketed_with(m, offset, lo, hi, f_lo, f_hi, prev);
    Some((x, false, fx))
}

/// Real roots of a polynomial (coefficients ascending, degree < [`ELEVON_POLY_DEGREE`] + 1).
#[derive(Clone, Copy, Debug, Default)]
struct Roots {
    r: [f64; ELEVON_POLY_DEGREE],
    n: usize,
}

impl Roots {
    fn push(&mut self, x: f64) {
        if self.n < self.r.len() && (self.n == 0 || self.r[self.n - 1] != x) {
            self.r[self.n] = x;
            self.n += 1;
        }
    }
    fn as_slice(&self) -> &[f64] {
        &self.r[..self.n]
    }
}

fn poly_eval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * x + ck)
}

/// The real roots of the polynomial `c` (ascending coefficients) in [a, b], increasing: the
/// polynomial is monotone between consecutive roots of its derivative (found the same way), so
/// each of those intervals holds at most one root, which a sign change brackets. Roots of even
/// multiplicity (no sign change) are found only where they fall on an interval end.
fn poly_roots_in(c: &[f64], a: f64, b: f64) -> Roots {
    let mut out = Roots::default();
    let mut deg = c.len().saturating_sub(1);
    while deg > 0 && c[deg] == 0.0 {
        deg -= 1;
    }
    if deg == 0 {
        return out;
    }
    if deg == 1 {
        let x = -c[0] / c[1];
        if x >= a && x <= b {
            out.push(x);
        }
        return out;
    }
    let mut dc = [0.0; ELEVON_POLY_DEGREE];
    for k in 1..=deg {
        dc[k - 1] = k as f64 * c[k];
    }
    let crit = poly_roots_in(&dc[..deg], a, b);
    let (mut lo, mut f_lo) = (a, poly_eval(c, a));
    if f_lo == 0.0 {
        out.push(lo);
    }
    for &hi in crit.as_slice().iter().chain(std::iter::once(&b)) {
        if hi <= lo {
            continue;
        }
        let f_hi = poly_eval(c, hi);
        if f_hi == 0.0 {
            out.push(hi);
        } else if f_lo != 0.0 && (f_lo < 0.0) != (f_hi < 0.0) {
            out.push(monotone_root(&c[..=deg], &dc[..deg], lo, hi, f_lo));
        }
        (lo, f_lo) = (hi, f_hi);
    }
    out
}

/// The root of `c` in [a, b], where it is monotone and changes sign (`fa = c(a)`): Newton from
/// the midpoint, bisection when a Newton step leaves the bracket, to a bracket of 1e-13 or an
/// exact zero.
fn monotone_root(c: &[f64], dc: &[f64], mut a: f64, mut b: f64, mut fa: f64) -> f64 {
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let fx = poly_eval(c, x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == (fa < 0.0) {
            a = x;
            fa = fx;
        } else {
            b = x;
        }
        if b - a <= 1e-13 {
            break;
        }
        let d = poly_eval(dc, x);
        let newton = x - fx / d;
        x = if d != 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
    }
    x
}

/// Root of `f` in [a, b] with f(a) f(b) <= 0: safeguarded Newton with bisection fallback,
/// starting from `guess` when it lies strictly inside the bracket, else from the midpoint
/// (0 deg for the full range).
fn solve_bracketed(m: &MomentPoly, offset: f64, a: f64, b: f64, guess: f64) -> (f64, Option<f64>) {
    let (fa, fb) = (m.eval(a) + offset, m.eval(b) + offset);
    solve_bracketed_with(m, offset, a, b, fa, fb, guess)
}

/// [`solve_bracketed`] with `fa = f(a)` and `fb = f(b)` already evaluated (by the caller's
/// bracket test: the same values, so the same result).
fn solve_bracketed_with(
    m: &MomentPoly,
    offset: f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    fb: f64,
    guess: f64,
) -> (f64, Option<f64>) {
    let f = |d: f64| m.eval(d) + offset;
    if fa == 0.0 {
        return (a, Some(fa));
    }
    if fb == 0.0 {
        return (b, Some(fb));
    }
    let mut x = if guess > a && guess < b {
        guess
    } else {
        0.5 * (a + b)
    };
    for _ in 0..100 {
        let fx = f(x);
        if fx.abs() <= TRIM_TOL {
            return (x, Some(fx));
        }
        if (fx < 0.0) == (fa < 0.0) {
            a = x;
            fa = fx;
        } else {
            b = x;
        }
        let dfx = m.deriv(x);
        let newton = x - fx / dfx;
        x = if dfx != 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if b - a < 1e-14 {
            break;
        }
    }
    (x, None)
}

impl Vehicle {
    /// The winged-cone vehicle: tables from the embedded fits, the surrogate engine, 25 deg TVC.
    pub fn wcc(opts: AeroOptions) -> Self {
        Self {
            aero: AeroTables::wcc(opts),
            engine: Engine::wcc_surrogate(),
            max_eps_t_rad: 25f64.to_radians(),
            x_ct_m: X_CT_M,
        }
    }

    /// Trim the elevons (and TVC per mode) so that the moment about the c.g. vanishes.
    pub fn trim(&self, input: &TrimInput) -> TrimResult {
        self.trim_with_guess(input, f64::NAN)
    }

    /// [`Vehicle::trim`] with a starting point for the Newton refinement of the elevon, deg
    /// (typically the previous guidance step's deflection; NaN or a value outside the root's
    /// bracket: none). The guess does not change which root is chosen (the bracket is found
    /// from 0 deg outwards as in `trim`), only the iterations: the result differs from
    /// `trim`'s by less than the solve tolerance (|M_cg| <= 1e-12 q S c).
    pub fn trim_with_guess(&self, input: &TrimInput, elevon_guess_deg: f64) -> TrimResult {
        let alpha = if input.alpha_rad.is_finite() {
            input.alpha_rad
        } else {
            0.0
        };
        self.trim_sin_cos(input, elevon_guess_deg, alpha.sin_cos())
    }

    /// [`Vehicle::trim_with_guess`] with `alpha.sin_cos()` of the (finite) angle of attack
    /// already computed by the caller (the propagator holds them). Inlined so that the
    /// propagator, which does not read `cl`, `cd`, `lift_n` and `drag_n`, does not compute them.
    #[inline]
    pub(crate) fn trim_sin_cos(
        &self,
        input: &TrimInput,
        elevon_guess_deg: f64,
        sc: (f64, f64),
    ) -> TrimResult {
        self.trim_branch(input, elevon_guess_deg, sc, false, f64::INFINITY)
    }

    /// [`Vehicle::trim_sin_cos`] continued from the previous elevon `elevon_prev_deg`: where
    /// the moment has several roots, the one nearest the previous deflection (not the one
    /// nearest 0 deg), so that the trim follows its branch along a trajectory (continuous
    /// guidance mode; NaN: as `trim_sin_cos`).
    ///
    /// The elevon moves at most `max_move_deg` from `elevon_prev_deg` (the rate limit of the
    /// continuous mode's actuator, [`crate::propagation::ELEVON_RATE_DEG_S`] times the time
    /// since the step start): where the root is farther (a trim branch ended at a fold, or
    /// the root moves faster than the rate), the result is the limited deflection, untrimmed,
    /// with its residual moment and `saturated_elevon` set. `f64::INFINITY`: no limit.
    #[inline]
    pub(crate) fn trim_sin_cos_continued(
        &self,
        input: &TrimInput,
        elevon_prev_deg: f64,
        sc: (f64, f64),
        max_move_deg: f64,
    ) -> TrimResult {
        let continued = elevon_prev_deg.is_finite();
        let limit = if continued {
            max_move_deg
        } else {
            f64::INFINITY
        };
        self.trim_branch(input, elevon_prev_deg, sc, continued, limit)
    }

    /// The TVC share of the trim (module docs, "TVC share"): eps_T, whether TVC could not
    /// deliver it, and its moment about the c.g., N m.
    #[inline]
    fn tvc_share(
        &self,
        tvc: TvcMode,
        moment: &MomentPoly,
        qsc: f64,
        thrust: f64,
        arm: f64,
    ) -> (f64, bool, f64) {
        let max_eps = if self.max_eps_t_rad.is_finite() {
            self.max_eps_t_rad.abs()
        } else {
            0.0
        };

        // TVC share.
        let (eps_t, saturated_tvc) = match tvc {
            TvcMode::Off => (0.0, false),
            TvcMode::EpsT { eps_t_rad } => {
                let e = if eps_t_rad.is_nan() { 0.0 } else { eps_t_rad };
                let c = e.clamp(-max_eps, max_eps);
                (c, c != e)
            }
            TvcMode::Ftvc { fraction } => {
                let fr = if fraction.is_finite() { fraction } else { 0.0 };
                let wanted_nm = -fr * qsc * moment.eval(0.0);
                if wanted_nm == 0.0 {
                    (0.0, false)
                } else if thrust <= 0.0 || arm <= 0.0 {
                    (0.0, true)
                } else {
                    let s = wanted_nm / (arm * thrust);
                    let s_max = max_eps.sin();
                    if s.abs() <= s_max {
                        (s.asin(), false)
                    } else {
                        (max_eps.copysign(s), true)
                    }
                }
            }
        };
        // sin(+-0) = +-0 exactly: skip the call without TVC (same bits).
        let sin_eps = if eps_t == 0.0 { eps_t } else { eps_t.sin() };
        let m_tvc = arm * thrust * sin_eps;
        (eps_t, saturated_tvc, m_tvc)
    }

    /// Trim margin of the elevon with `reserve_deg` of authority held back (the alpha limiter
    /// of the closed-loop steering, [`crate::guidance::closed_loop`]): with
    /// `f(d) = M_cg(d) / (q S c)` and `l = 20 deg - reserve_deg`, `min(-min f, max f)` over
    /// `[-l, l]` (the ends and, where the moment may not be monotone, the critical points).
    /// Non-negative exactly when f has a root in `[-l, l]`: the elevons trim within the
    /// reserve limits; negative: they cannot. Continuous in the inputs (piecewise smooth in
    /// alpha), so its zero, the trim boundary in alpha, can be found by bracketing. (Where the
    /// moment has several roots, the trim solver may pick one outside `[-l, l]`
    /// ([`Vehicle::trim`]: the root nearest 0 deg, or in continuous mode the one nearest the
    /// previous deflection); the margin only says one exists within.) The same input sanitising and TVC share as
    /// [`Vehicle::trim`]; q <= 0: 0 (no authority needed or available).
    pub fn trim_margin(&self, input: &TrimInput, reserve_deg: f64) -> f64 {
        let l = (ELEVON_MAX_DEG - reserve_deg).clamp(0.0, ELEVON_MAX_DEG);
        self.trim_margin_within(input, -l, l)
    }

    /// [`Vehicle::trim_margin`] over the elevon interval `[lo_deg, hi_deg]` (clamped to the
    /// limits): non-negative exactly when the moment has a root there. The continuous mode's
    /// limiter asks within a window around the held elevon, where the trim follows its branch
    /// (an empty interval: -1).
    pub fn trim_margin_within(&self, input: &TrimInput, lo_deg: f64, hi_deg: f64) -> f64 {
        let (lo_e, hi_e) = (lo_deg.max(-ELEVON_MAX_DEG), hi_deg.min(ELEVON_MAX_DEG));
        if lo_e.is_nan() || hi_e.is_nan() || lo_e > hi_e {
            return -1.0;
        }
        let (alpha, q, thrust) = sanitised(input);
        if q == 0.0 {
            return 0.0;
        }
        let (sin_a, cos_a) = alpha.sin_cos();
        let x_cg = x_cg_m(input.mass_kg);
        let arm = self.x_ct_m - x_cg;
        let poly = self.aero.elevon_poly(input.mach, alpha.to_degrees());
        let moment = MomentPoly::new(&poly, x_cg / C_REF_M, cos_a, sin_a);
        let qsc = q * S_REF_M2 * C_REF_M;
        let (_, _, m_tvc) = self.tvc_share(input.tvc, &moment, qsc, thrust, arm);
        let offset = m_tvc / qsc;
        let (mut f_min, mut f_max) = {
            let (a, b) = (moment.eval(lo_e) + offset, moment.eval(hi_e) + offset);
            (a.min(b), a.max(b))
        };
        // Ends of opposite signs: a root, whatever lies between (the interior extremes could
        // only raise the margin, not change its sign; the root bracketing needs only the sign).
        let straddles = f_min <= 0.0 && f_max >= 0.0;
        if !straddles && !moment.is_monotone_between(lo_e, hi_e) {
            for &x in poly_roots_in(&moment.derivative(), lo_e, hi_e).as_slice() {
                let f = moment.eval(x) + offset;
                f_min = f_min.min(f);
                f_max = f_max.max(f);
            }
        }
        (-f_min).min(f_max)
    }

    #[inline]
    fn trim_branch(
        &self,
        input: &TrimInput,
        elevon_guess_deg: f64,
        (sin_a, cos_a): (f64, f64),
        continued: bool,
        max_move_deg: f64,
    ) -> TrimResult {
        let (alpha, q, thrust) = sanitised(input);
        let x_cg = x_cg_m(input.mass_kg);
        let arm = self.x_ct_m - x_cg;
        let poly = self.aero.elevon_poly(input.mach, alpha.to_degrees());
        let moment = MomentPoly::new(&poly, x_cg / C_REF_M, cos_a, sin_a);
        let qsc = q * S_REF_M2 * C_REF_M;
        let (eps_t, saturated_tvc, m_tvc) = self.tvc_share(input.tvc, &moment, qsc, thrust, arm);

        if qsc <= 0.0 {
            return TrimResult {
                elevon_deg: 0.0,
                eps_t_rad: eps_t,
                cl: poly.eval(0.0).cl,
                cd: poly.eval(0.0).cd,
                lift_n: 0.0,
                drag_n: 0.0,
                residual_moment_nm: m_tvc,
                saturated_elevon: m_tvc != 0.0,
                saturated_tvc,
            };
        }

        let offset = m_tvc / qsc;
        let (elevon, saturated_elevon, f_elevon) = if moment.is_monotone_on_limits() {
            solve_monotone(&moment, offset, elevon_guess_deg)
        } else if continued {
            solve_nearest(&moment, offset, elevon_guess_deg)
        } else {
            solve_by_search(&moment, offset, elevon_guess_deg)
        };
        // The rate limit (continuous mode only; `max_move_deg` is infinite otherwise).
        let (elevon, saturated_elevon, f_elevon) =
            if (elevon - elevon_guess_deg).abs() > max_move_deg {
                let e = elevon_guess_deg
                    + (elevon - elevon_guess_deg).clamp(-max_move_deg, max_move_deg);
                (e, true, None)
            } else {
                (elevon, saturated_elevon, f_elevon)
            };
        let c = poly.eval(elevon);
        let qs = q * S_REF_M2;
        TrimResult {
            elevon_deg: elevon,
            eps_t_rad: eps_t,
            cl: c.cl,
            cd: c.cd,
            lift_n: qs * c.cl,
            drag_n: qs * c.cd,
            residual_moment_nm: qsc * f_elevon.unwrap_or_else(|| moment.eval(elevon) + offset),
            saturated_elevon,
            saturated_tvc,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the monotone fast path applies, it finds the same root as the general search
    /// (1e-6 deg; both stop at |M| <= 1e-12 q S c, so they differ by ~1e-12 / slope), and the same
    /// saturation; both paths are exercised over the flight envelope. A Newton starting guess
    /// (the propagator passes the previous step's elevon) changes neither the root nor the
    /// saturation (1e-6 deg).
    #[test]
    fn monotone_path_agrees_with_search() {
        let v = Vehicle::wcc(AeroOptions::default());
        let (mut mono, mut general) = (0, 0);
        for i in 0..400 {
            let mach = 0.3 + 23.7 * (i as f64 / 400.0);
            for alpha_deg in [0.0, 3.0, 6.0, 9.0, 12.0] {
                for offset in [-0.02, -0.005, 0.0, 0.005, 0.02] {
                    let poly = v.aero.elevon_poly(mach, alpha_deg);
                    let a = f64::to_radians(alpha_deg);
                    let m = MomentPoly::new(&poly, 3.5 / C_REF_M, a.cos(), a.sin());
                    let (d2, s2, _) = solve_by_search(&m, offset, f64::NAN);
                    for dg in [-0.7, 0.0, 0.2] {
                        let (d3, s3, _) = solve_by_search(&m, offset, d2 + dg);
                        assert_eq!(s2, s3, "M {mach} a {alpha_deg} o {offset} guess");
                        assert!((d3 - d2).abs() < 1e-6, "M {mach}: {d3} vs {d2}");
                    }
                    if m.is_monotone_on_limits() {
                        mono += 1;
                        let (d1, s1, _) = solve_monotone(&m, offset, f64::NAN);
                        assert_eq!(s1, s2, "M {mach} a {alpha_deg} o {offset}");
                        assert!(
                            (d1 - d2).abs() < 1e-6,
                            "M {mach} a {alpha_deg}: {d1} vs {d2}"
                        );
                        let (d4, s4, _) = solve_monotone(&m, offset, d2 + 0.3);
                        assert_eq!(s4, s2);
                        assert!((d4 - d2).abs() < 1e-6);
                    } else {
                        general += 1;
                    }
                }
            }
        }
        assert!(
            mono > 0 && general > 0,
            "{mono} monotone, {general} general"
        );
    }

    /// The root isolation finds every simple real root, also two in one 1-deg cell, which the
    /// scan misses: (d - 1.2)(d - 1.5)(d + 3)(d - 7)(d + 15), roots to 1e-12 deg (reference:
    /// the factors).
    #[test]
    fn root_isolation_finds_close_roots() {
        let roots = [-15.0, -3.0, 1.2, 1.5, 7.0];
        let mut c = [0.0; ELEVON_POLY_DEGREE + 1];
        c[0] = 1.0;
        for (deg, r) in roots.iter().enumerate() {
            // multiply by (d - r)
            for k in (0..=deg + 1).rev() {
                let lower = if k > 0 { c[k - 1] } else { 0.0 };
                c[k] = lower - r * c[k];
            }
        }
        let found = poly_roots_in(&c, -ELEVON_MAX_DEG, ELEVON_MAX_DEG);
        assert_eq!(found.as_slice().len(), 5, "{:?}", found.as_slice());
        for (x, r) in found.as_slice().iter().zip(roots) {
            assert!((x - r).abs() < 1e-12, "{x} vs {r}");
        }
        // Two of them inside one cell: the scan for the root nearest 0 deg finds the other one.
        let m = MomentPoly { c };
        let (scan, _, _) = solve_by_search(&m, 0.0, f64::NAN);
        assert!((scan - (-3.0)).abs() < 1e-9, "{scan}");
        // Continued from 1.6 deg: the root at 1.5 deg; from 1.3 deg: the root at 1.2 deg.
        for (prev, want) in [
            (1.6, 1.5),
            (1.3, 1.2),
            (5.0, 7.0),
            (-9.5, -15.0),
            (-8.5, -3.0),
        ] {
            let (d, sat, fx) = solve_nearest(&m, 0.0, prev);
            assert!(!sat);
            assert!((d - want).abs() < 1e-9, "from {prev}: {d}, want {want}");
            assert!(fx.is_none_or(|f| f.abs() <= TRIM_TOL) && m.eval(d).abs() <= 1e-9);
        }
        // No root in the limits: saturation at the end with the smaller |moment|.
        let (d, sat, _) = solve_nearest(&m, 1e12, 0.0);
        assert!(sat && d.abs() == ELEVON_MAX_DEG);
    }

    /// Over the flight envelope, the continued trim from a start at the root nearest 0 deg
    /// returns that root (the branch is kept), and from any start it returns a root of the
    /// moment whenever the scan finds one (1e-6 deg).
    #[test]
    fn continued_trim_keeps_the_branch() {
        let v = Vehicle::wcc(AeroOptions::default());
        for i in 0..200 {
            let mach = 0.3 + 23.7 * (i as f64 / 200.0);
            for alpha_deg in [0.0, 3.0, 6.0, 9.0, 12.0] {
                for offset in [-0.02, -0.005, 0.0, 0.005, 0.02] {
                    let poly = v.aero.elevon_poly(mach, alpha_deg);
                    let a = f64::to_radians(alpha_deg);
                    let m = MomentPoly::new(&poly, 3.5 / C_REF_M, a.cos(), a.sin());
                    let (d0, s0, _) = solve_by_search(&m, offset, f64::NAN);
                    let (d1, s1, _) = solve_nearest(&m, offset, d0);
                    assert_eq!(s0, s1, "M {mach} a {alpha_deg} o {offset}");
                    assert!((d1 - d0).abs() < 1e-6, "M {mach}: {d1} vs {d0}");
                    for prev in [-20.0, -7.0, 4.0, 20.0] {
                        let (d, s, _) = solve_nearest(&m, offset, prev);
                        assert_eq!(s, s0);
                        if !s {
                            assert!((m.eval(d) + offset).abs() <= 1e-10, "M {mach} from {prev}");
                        }
                    }
                }
            }
        }
    }
}
