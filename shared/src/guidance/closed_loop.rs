//! Closed-loop steering for the node guidance (thesis section 8.2, "Guidance Parameters": define
//! the aerodynamic guidance by the flight-path angle or its rate instead of alpha, to remove the
//! oscillation and the sensitivity of open-loop alpha schedules).
//!
//! - `gamma-*` sets: nodes of the commanded flight-path angle gamma_c over E_hat, tracked by the
//!   gamma-alpha steering of MODEL.md: gamma_dot_c = K_p e + K_i int(e dt), e = gamma_c - gamma
//!   (K_p 2 /s, K_i 1.8 /s^2, the integral frozen while alpha is saturated in the direction of
//!   e).
//! - `gammadot-*` sets: nodes of the commanded rate gamma_dot_c over E_hat, no feedback on gamma.
//!
//! Both then invert m V gamma_dot_c = F(alpha) + G for alpha (MODEL.md "Steering") with one
//! Newton step from the held alpha_0, clamped to the steering's alpha range. To keep the cost
//! of a guidance step near that of an alpha set (no extra trims), the terms are taken from what
//! the propagator already evaluated, which differs from the reference guidance's version
//! (`reference::GammaAlphaSteering`, three trims per step) as follows:
//! - F(alpha_0) = L + T sin(alpha_0 - eps_T): the lift of the held controls at this state
//!   (held elevon) and the held thrust;
//! - F_alpha = q S dCL/dalpha (table slope over +0.1 deg at the held elevon and this Mach) +
//!   T cos(alpha_0 - eps_T), floored at 0.2 (q S + T) per rad like MODEL.md's; the trim's change
//!   of elevon with alpha is left out of the slope (it only sets how fast the Newton step
//!   converges, not where it converges to);
//! - G = m(-g cos gamma + V^2/r cos gamma + 2 omega V + omega^2 r cos gamma), MODEL.md's G on
//!   the equator heading east (the motion stays in the equatorial plane), with the point-mass
//!   g = mu / r^2.

use super::interface::GuidanceInput;
use crate::env::constants::{MU_M3_S2, OMEGA_E_RAD_S};
use crate::guidance::reference::{F_ALPHA_FLOOR, K_GAMMA_I, K_GAMMA_P};
use crate::vehicle::{TrimInput, TvcMode, ELEVON_MAX_DEG, S_REF_M2};
use serde::{Deserialize, Serialize};

/// What the second parameter of a node sets (the steering of the parameter set).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Steering {
    /// Angle of attack nodes (Table 4.1, open loop).
    #[default]
    Alpha,
    /// Commanded flight-path angle nodes, tracked by gamma-alpha steering.
    Gamma,
    /// Commanded flight-path angle rate nodes, inverted for alpha.
    GammaDot,
}

impl Steering {
    /// Name prefix of the parameter sets (`alpha`, `gamma`, `gammadot`).
    pub fn prefix(&self) -> &'static str {
        match self {
            Steering::Alpha => "alpha",
            Steering::Gamma => "gamma",
            Steering::GammaDot => "gammadot",
        }
    }
}

/// Step of the lift-slope difference, deg.
pub const CL_SLOPE_STEP_DEG: f64 = 0.1;

/// Time constant of the angle of attack in continuous mode, s: alpha is a state that follows
/// the steering's inversion alpha_c through d alpha / dt = (alpha_c - alpha) / tau.
///
/// Why: the inversion's alpha depends on the lift at alpha (with its trim), an algebraic loop.
/// Taking the previous stage's lift lags it by a stage, a first-order error in the step that the
/// optimiser exploited (issue #23: a gamma-law best individual's flight time moved 10 % from
/// 0.2 to 0.025 s). Solving the loop at each stage is no better: near Mach 3 the trimmed lift
/// is not monotone in alpha, the inversion has several solutions and the iteration picks one by
/// its start, so alpha jumps by up to 2.8 deg between stages and the flight converges with no
/// step. With alpha a state, alpha is continuous in time, the inversion is a Newton step from
/// the state (the solution nearest it) and the trajectory is an ODE that converges with the
/// step. Physically it is the attitude loop's bandwidth (1/tau = 2 rad/s), which the
/// instantaneous inversion takes as infinite. The gamma loop (K_p 2 /s, K_i 1.8 /s^2) stays
/// stable with the lag for tau < K_p / K_i = 1.1 s (Routh, tau s^3 + s^2 + K_p s + K_i); at
/// 1 s the flights diverge. Why 0.5 s and not 0.25 s (continuous revision 2): the 0.2 s RK4
/// step must resolve the lag. With 0.25 s the best individual of a 500-generation gamma-law
/// run moved its final altitude by 4.9 % at a quarter of the step; with 0.5 s the same vector
/// moves it by 1.3 %, and vectors optimised under other models by 0.09-0.46 %.
/// Hold mode keeps the thesis's per-step inversion.
pub const ALPHA_LAG_S: f64 = 0.5;

/// State of the closed-loop steering of one trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeSteering {
    /// Integral of the flight-path angle error (gamma sets), rad s.
    pub integral_rad_s: f64,
    /// Initial angle of attack (held before the first guidance step), rad.
    pub alpha0_rad: f64,
    pub alpha_min_rad: f64,
    pub alpha_max_rad: f64,
    /// The trim limiter ([`TrimLimiter`]; None: off, the commands as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trim_limiter: Option<TrimLimiter>,
    /// Hold mode: the sign of the trim limiter's last cut of the command (+1: alpha held down
    /// at the trim boundary, -1: held up, 0: not cut), for the integral's anti-windup.
    #[serde(default)]
    pub trim_cut: i8,
}

/// The trim-aware alpha limiter (issue #23 A, #24): the commanded angle of attack is cut back
/// to the trim boundary wherever the elevons could not trim it with `reserve_deg` of their
/// authority held back, so that the steering never commands an alpha that cannot be flown
/// trimmed.
///
/// Why: at Mach 20-25 the elevons trim only alpha below 1.1-2.8 deg (full nose-down elevon,
/// -20 deg, at the boundary; below 4.6 deg at Mach 15), while the gamma-alpha steering asks up
/// to the steering range's 12 deg in air too thin to turn the flight path (the first mission
/// runs flew 416-2,665 s untrimmed). The boundary depends on Mach, the c.g. (mass) and the
/// TVC moment; it is found at the command's own state (q, thrust, mass, TVC mode) from
/// [`crate::vehicle::Vehicle::trim_margin`], by bracketing between the held alpha (or the
/// steering range's nearest trimmable end) and the command.
///
/// The reserve keeps the trim off the elevon stops when alpha lags the command (continuous
/// mode, [`ALPHA_LAG_S`]) or the boundary moves within a guidance step (hold mode), and is
/// what a flight-control design keeps for manoeuvre and disturbances.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrimLimiter {
    /// Elevon authority held back, deg: the command is trimmable with at most 20 deg minus
    /// this of elevon.
    pub reserve_deg: f64,
}

/// Continuous mode: the trim root the limiter accepts lies within this of the held elevon,
/// deg (the rate-limited elevon, [`crate::propagation::ELEVON_RATE_DEG_S`] = 20 deg/s, covers
/// it in 0.25 s, half the alpha lag [`ALPHA_LAG_S`]).
pub const TRIM_BRANCH_WINDOW_DEG: f64 = 2.0;

/// Bracketing tolerance of the trim boundary in alpha, rad (1.1e-4 deg; the command stays on
/// the trimmable side of it).
const TRIM_BOUNDARY_TOL_RAD: f64 = 2e-6;

impl NodeSteering {
    /// Steering from `alpha0_rad` within `[alpha_min_rad, alpha_max_rad]`.
    pub fn new(alpha0_rad: f64, alpha_min_rad: f64, alpha_max_rad: f64) -> Self {
        Self {
            integral_rad_s: 0.0,
            alpha0_rad,
            alpha_min_rad,
            alpha_max_rad,
            trim_limiter: None,
            trim_cut: 0,
        }
    }

    /// Whether alpha is saturated in the direction that `e` asks for (the steering range, and
    /// in hold mode the trim limiter's last cut).
    fn saturated(&self, alpha_rad: f64, e: f64) -> bool {
        (alpha_rad >= self.alpha_max_rad - 1e-12 && e > 0.0)
            || (alpha_rad <= self.alpha_min_rad + 1e-12 && e < 0.0)
            || (self.trim_cut > 0 && e > 0.0)
            || (self.trim_cut < 0 && e < 0.0)
    }

    /// `alpha_c_rad` cut back to the trim boundary when the limiter is on and the elevons
    /// could not trim it within the reserve ([`TrimLimiter`]) at the input's state and the
    /// command's TVC mode. The boundary is bracketed between the command and a trimmable
    /// reference: the input's (held) alpha, else 0 and the steering range's ends clamped. With
    /// no trimmable reference (or no dynamic pressure), the command is returned unchanged and
    /// the trim constraint (p_trim) measures what follows.
    ///
    /// `continuous`: the trim follows its branch from the held elevon at a limited rate
    /// (continuous mode), so the root must lie within [`TRIM_BRANCH_WINDOW_DEG`] of the held
    /// elevon (and within the reserve limits): the command stops at a fold of the trim, where
    /// its branch ends and the elevon would have to jump to another root, untrimmed while it
    /// slews (near Mach 3 the WCC's moment has such folds at 1.5-2.5 deg). Hold mode trims
    /// from scratch every step: any root within the reserve limits.
    pub fn trim_limited(
        &self,
        u: &GuidanceInput<'_>,
        tvc: TvcMode,
        alpha_c_rad: f64,
        continuous: bool,
    ) -> f64 {
        let Some(lim) = self.trim_limiter else {
            return alpha_c_rad;
        };
        if u.on_ground || u.q_pa.is_nan() || u.q_pa <= 0.0 {
            return alpha_c_rad;
        }
        let l = (ELEVON_MAX_DEG - lim.reserve_deg).clamp(0.0, ELEVON_MAX_DEG);
        let margin = |a: f64, (lo, hi): (f64, f64)| {
            u.vehicle.trim_margin_within(
                &TrimInput {
                    mach: u.mach,
                    alpha_rad: a,
                    q_pa: u.q_pa,
                    thrust_n: u.thrust_n,
                    mass_kg: u.mass_kg,
                    tvc,
                },
                lo,
                hi,
            )
        };
        let state = u.alpha_rad.clamp(self.alpha_min_rad, self.alpha_max_rad);
        let full = (-l, l);
        // Continuous mode, first along the held elevon's branch (reference: the state's alpha,
        // which that elevon trims); when the state is off its branch (the elevon slewing or
        // saturated), as in hold mode: any root within the limits, from the first trimmable of
        // the state's alpha, 0 and the steering range's ends.
        let branch = if continuous && u.elevon_deg.is_finite() {
            let w = (
                (u.elevon_deg - TRIM_BRANCH_WINDOW_DEG).max(-l),
                (u.elevon_deg + TRIM_BRANCH_WINDOW_DEG).min(l),
            );
            let f_s = margin(state, w);
            (f_s >= 0.0).then_some((w, state, f_s))
        } else {
            None
        };
        let (window, a_ok, f_ok, f_c) = match branch {
            Some((w, a_s, f_s)) => {
                let f_c = margin(alpha_c_rad, w);
                if f_c >= 0.0 || !f_c.is_finite() || a_s == alpha_c_rad {
                    return alpha_c_rad;
                }
                (w, a_s, f_s, f_c)
            }
            None => {
                let f_c = margin(alpha_c_rad, full);
                if f_c >= 0.0 || !f_c.is_finite() {
                    return alpha_c_rad;
                }
                let candidates = [
                    state,
                    0f64.clamp(self.alpha_min_rad, self.alpha_max_rad),
                    self.alpha_min_rad,
                    self.alpha_max_rad,
                ];
                let Some((a_ok, f_ok)) = candidates
                    .iter()
                    .map(|&a| (a, margin(a, full)))
                    .find(|&(a, f)| f >= 0.0 && a != alpha_c_rad)
                else {
                    return alpha_c_rad;
                };
                (full, a_ok, f_ok, f_c)
            }
        };
        let margin = |a: f64| margin(a, window);
        // Illinois regula falsi on [a_ok (f >= 0), alpha_c (f < 0)]: the trimmable end is kept.
        let (mut a_g, mut f_g) = (a_ok, f_ok);
        let (mut a_b, mut f_b) = (alpha_c_rad, f_c);
        let mut side = 0i8;
        for _ in 0..16 {
            if (a_b - a_g).abs() <= TRIM_BOUNDARY_TOL_RAD {
                break;
            }
            let denom = f_g - f_b;
            let mut a = if denom > 0.0 {
                a_g - f_g * (a_b - a_g) / (f_b - f_g)
            } else {
                0.5 * (a_g + a_b)
            };
            // Keep strictly inside the bracket (falls back to bisection at its ends).
            let (lo, hi) = if a_g < a_b { (a_g, a_b) } else { (a_b, a_g) };
            if !(a > lo && a < hi) {
                a = 0.5 * (a_g + a_b);
            }
            let f = margin(a);
            if f >= 0.0 {
                a_g = a;
                f_g = f;
                if side == 1 {
                    f_b *= 0.5;
                }
                side = 1;
            } else {
                a_b = a;
                f_b = f;
                if side == -1 {
                    f_g *= 0.5;
                }
                side = -1;
            }
        }
        a_g
    }

    /// The hold-mode command of a closed-loop set: the range clamp, then the trim limiter,
    /// recording the limiter's cut for the integral's anti-windup.
    fn limit_hold(&mut self, u: &GuidanceInput<'_>, tvc: TvcMode, alpha_rad: f64) -> f64 {
        let clamped = alpha_rad.clamp(self.alpha_min_rad, self.alpha_max_rad);
        let limited = self.trim_limited(u, tvc, clamped, false);
        self.trim_cut = if limited < clamped {
            1
        } else if limited > clamped {
            -1
        } else {
            0
        };
        limited
    }

    /// Commanded rate of a `gamma` node value with integral state `integral` (continuous mode;
    /// the caller integrates): gamma_dot_c = K_p e + K_i integral, and de/dt for the integral:
    /// 0 while the alpha that this rate asks for (the inversion before its clamp) is beyond the
    /// steering range in the direction of e. (Until continuous revision 4 the test read the
    /// input's alpha, the lagged state, within 1e-12 rad of the limit: a state that approaches
    /// the limit exponentially crosses such a band at a time that a perturbation of 1e-12 rad
    /// moves by seconds, so the flight depended on the integrator's rounding.)
    ///
    /// Also returns the alpha of that rate (the inversion clamped to the steering range and
    /// cut by the trim limiter); a trim cut in the direction of e also holds the integral.
    pub fn gamma_rate_command(
        &self,
        u: &GuidanceInput<'_>,
        gamma_c: f64,
        integral: f64,
        tvc: TvcMode,
    ) -> (f64, f64, f64) {
        let e = gamma_c - u.sph.gamma_rad;
        let rate = K_GAMMA_P * e + K_GAMMA_I * integral;
        let asked = self.alpha_for_rate_unclamped(u, rate);
        let clamped = asked.clamp(self.alpha_min_rad, self.alpha_max_rad);
        let alpha = self.trim_limited(u, tvc, clamped, true);
        let held_back = (asked >= self.alpha_max_rad && e > 0.0)
            || (asked <= self.alpha_min_rad && e < 0.0)
            || (alpha < clamped && e > 0.0)
            || (alpha > clamped && e < 0.0);
        (rate, if held_back { 0.0 } else { e }, alpha)
    }

    /// Hold mode: gamma_dot_c of a gamma node value, updating the integral over the guidance
    /// step first (the order of `reference::GammaAlphaSteering`).
    pub fn gamma_rate_step(&mut self, u: &GuidanceInput<'_>, gamma_c: f64) -> f64 {
        let e = gamma_c - u.sph.gamma_rad;
        if !self.saturated(u.alpha_rad, e) {
            self.integral_rad_s += e * u.dt_s;
        }
        K_GAMMA_P * e + K_GAMMA_I * self.integral_rad_s
    }

    /// Continuous mode: the command for alpha state `alpha_rad` (clamped to the steering range)
    /// and d alpha / dt towards the inversion's `alpha_c_rad` ([`ALPHA_LAG_S`]).
    pub fn alpha_lagged(&self, alpha_rad: f64, alpha_c_rad: f64) -> (f64, f64) {
        let alpha = alpha_rad.clamp(self.alpha_min_rad, self.alpha_max_rad);
        (alpha, (alpha_c_rad - alpha) / ALPHA_LAG_S)
    }

    /// Continuous mode: the angle of attack for the commanded flight-path angle rate (one
    /// Newton step from the held alpha, see the module docs), clamped to the steering range and
    /// cut by the trim limiter.
    pub fn alpha_for_rate(&self, u: &GuidanceInput<'_>, gamma_dot_c: f64, tvc: TvcMode) -> f64 {
        let clamped = self
            .alpha_for_rate_unclamped(u, gamma_dot_c)
            .clamp(self.alpha_min_rad, self.alpha_max_rad);
        self.trim_limited(u, tvc, clamped, true)
    }

    /// Hold mode: [`Self::alpha_for_rate`], recording the trim limiter's cut for the next
    /// step's anti-windup.
    pub fn alpha_for_rate_hold(
        &mut self,
        u: &GuidanceInput<'_>,
        gamma_dot_c: f64,
        tvc: TvcMode,
    ) -> f64 {
        let a = self.alpha_for_rate_unclamped(u, gamma_dot_c);
        self.limit_hold(u, tvc, a)
    }

    /// [`Self::alpha_for_rate`] before the clamp to the steering range.
    fn alpha_for_rate_unclamped(&self, u: &GuidanceInput<'_>, gamma_dot_c: f64) -> f64 {
        let s = &u.sph;
        let m = u.mass_kg;
        let v = s.vel_m_s;
        let r = u.radius_m;
        let a0 = u.alpha_rad;
        let t = u.thrust_n;
        let cg = s.gamma_rad.cos();
        let w = OMEGA_E_RAD_S;
        let g = MU_M3_S2 / (r * r);
        // MODEL.md's G on the equator heading east (the motion stays in the equatorial plane;
        // the fast evaluation path does not compute heading and latitude).
        let g_term = m * (-g * cg + v * v / r * cg + 2.0 * w * v + w * w * r * cg);
        let (sae, cae) = (a0 - u.eps_t_rad).sin_cos();
        let f0 = u.lift_n + t * sae;
        let qs = u.q_pa * S_REF_M2;
        let aero = &u.vehicle.aero;
        let a0_deg = a0.to_degrees();
        let (cl0, _) = aero.lift_drag(u.mach, aero.alpha_cell(a0_deg), u.elevon_deg);
        let (cl1, _) = aero.lift_drag(
            u.mach,
            aero.alpha_cell(a0_deg + CL_SLOPE_STEP_DEG),
            u.elevon_deg,
        );
        let slope = (cl1 - cl0) / CL_SLOPE_STEP_DEG.to_radians();
        let floor = F_ALPHA_FLOOR * (qs + t);
        let f_a = (qs * slope + t * cae).max(floor);
        let alpha = a0 + (m * v * gamma_dot_c - g_term - f0) / f_a;
        if alpha.is_finite() {
            alpha
        } else {
            a0
        }
    }
}
