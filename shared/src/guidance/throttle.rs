//! Throttle law (thesis Eq 4.36-4.40, Mooij 1998): for each trajectory constraint a maximum
//! commanded thrust; the lowest one wins; only the active constraint's error is integrated
//! (thesis L1392); the commanded thrust is converted to phi by inverting the engine model and
//! clamped to `[phi_min, phi_max]`.
//!
//! MODEL.md decisions: the axial-load error is in g0 units (K_np = -262,500 N and
//! K_ni = -140,625 N/s per g; with the error in m/s^2 these gains oscillate). Added here (not in
//! the thesis): conditional integration (anti-windup) - the active error is not integrated while
//! phi is clamped and integrating would push the command further beyond the clamp.

use super::interface::GuidanceInput;
use crate::env::constants::G0_M_S2;
use serde::{Deserialize, Serialize};

/// Constraint values and throttle limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThrottleLimits {
    /// Dynamic-pressure limit, Pa (thesis L617: 95,000 N/m^2).
    pub q_max_pa: f64,
    /// Heat-rate limit, W/m^2 (thesis L618: 8,000 kW/m^2 at R_N = 0.1 m).
    pub qdot_max_w_m2: f64,
    /// Axial-load limit, g0 (thesis L619: n_a,c = 1 g0).
    pub n_a_max_g: f64,
    /// Equivalence-ratio clamp.
    pub phi_min: f64,
    pub phi_max: f64,
}

impl Default for ThrottleLimits {
    /// The thesis constraints with the acceleration-phase phi range [0.4, 1.0] (Table 7.11).
    fn default() -> Self {
        Self {
            q_max_pa: 95_000.0,
            qdot_max_w_m2: 8.0e6,
            n_a_max_g: 1.0,
            phi_min: 0.4,
            phi_max: 1.0,
        }
    }
}

/// Which constraint sets the commanded thrust.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActiveConstraint {
    DynamicPressure,
    HeatRate,
    AxialLoad,
}

/// Damping ratio and natural frequency of the dynamic-pressure loop (Mooij 1998).
pub const ZETA_Q: f64 = 0.7;
pub const OMEGA_Q_RAD_S: f64 = 0.75;
/// Damping ratio and natural frequency of the heat-rate loop (Mooij 1998).
pub const ZETA_QDOT: f64 = 0.7;
pub const OMEGA_QDOT_RAD_S: f64 = 0.075;
/// Chapman velocity exponent C_Q,2 (thesis L1375).
pub const C_QDOT_2: f64 = 3.0;
/// Error floors of the continuous integrals `[int_q (Pa s), int_qdot (J/m^2), int_na (g s)]`
/// for the adaptive integrator: infinite, i.e. they are not error-controlled. Their conditional
/// integration switches the integrand between 0 and the constraint error (hundreds of Pa)
/// where phi saturates, a jump whose local error shrinks only like the step; measured with
/// finite floors (1,000 Pa s, 1e5 J/m^2, 1 g s), the step collapsed at the tolerance 1e-10 and
/// a gamma-law flight took 2.7 times the rejections. Their effect on the flight (through the
/// thrust) is controlled through the velocity and mass.
pub const INTEGRAL_FLOORS: [f64; 3] = [f64::INFINITY, f64::INFINITY, f64::INFINITY];

/// Axial-load gains (thesis Eq 4.40), N per g and N/s per g.
pub const K_NP_N_PER_G: f64 = -262_500.0;
pub const K_NI_N_PER_G_S: f64 = -140_625.0;

/// The thrust the throttle law commands at one evaluation ([`ThrottleLaw::select`]).
struct Selected {
    /// Index of the lowest commanded thrust (0 q, 1 Qdot, 2 n_a).
    k: usize,
    t_cmd: f64,
    phi: f64,
    sat_high: bool,
    sat_low: bool,
}

/// Throttle-law state (integrators).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThrottleLaw {
    pub limits: ThrottleLimits,
    int_q_pa_s: f64,
    int_qdot_j_m2: f64,
    int_na_g_s: f64,
    /// Constraint that set the last command (None when the engine was at phi_max with every
    /// constraint commanding more, or before the first call).
    pub active: Option<ActiveConstraint>,
    /// Commanded thrust of the last call, N.
    pub last_thrust_cmd_n: f64,
    /// Conditional integration while phi is clamped (default true; false = the thesis's plain
    /// integrator).
    pub anti_windup: bool,
}

impl ThrottleLaw {
    pub fn new(limits: ThrottleLimits) -> Self {
        Self {
            limits,
            int_q_pa_s: 0.0,
            int_qdot_j_m2: 0.0,
            int_na_g_s: 0.0,
            active: None,
            last_thrust_cmd_n: 0.0,
            anti_windup: true,
        }
    }

    /// Takes over the integrator states of `other` (hold mode; the mission's next leg continues
    /// the previous leg's law), keeping this law's limits.
    pub fn carry_state_from(&mut self, other: &ThrottleLaw) {
        self.int_q_pa_s = other.int_q_pa_s;
        self.int_qdot_j_m2 = other.int_qdot_j_m2;
        self.int_na_g_s = other.int_na_g_s;
        self.active = other.active;
        self.last_thrust_cmd_n = other.last_thrust_cmd_n;
    }

    /// Commanded thrusts `(T_c,q, T_c,Qdot, T_c,n)` of Eq 4.36, 4.38, 4.40 with the current
    /// integrals; a non-finite value (e.g. in vacuum) is reported as +infinity (not binding).
    pub fn commanded_thrusts(&self, u: &GuidanceInput<'_>) -> [f64; 3] {
        self.commanded_thrusts_with(u, [self.int_q_pa_s, self.int_qdot_j_m2, self.int_na_g_s])
    }

    /// [`commanded_thrusts`](Self::commanded_thrusts) with the integrals `ints` =
    /// `[int_q, int_qdot, int_na]`.
    fn commanded_thrusts_with(&self, u: &GuidanceInput<'_>, ints: [f64; 3]) -> [f64; 3] {
        let [int_q_pa_s, int_qdot_j_m2, int_na_g_s] = ints;
        let lim = &self.limits;
        let m = u.mass_kg;
        let v = u.sph.vel_m_s;
        let hdot = v * u.sph.gamma_rad.sin();
        let hs = u.density_scale_height_m;
        let rho = u.density_kg_m3;
        let fin = |x: f64| if x.is_finite() { x } else { f64::INFINITY };
        // Eq 4.36
        let e_q = u.q_pa - lim.q_max_pa;
        let kqp = -2.0 * m / (rho * v) * ZETA_Q * OMEGA_Q_RAD_S;
        let kqi = -m / (rho * v) * OMEGA_Q_RAD_S * OMEGA_Q_RAD_S;
        let t_q = fin(u.drag_n + m * v / (2.0 * hs) * hdot + kqp * e_q + kqi * int_q_pa_s);
        // Eq 4.38
        let e_qd = u.qdot_w_m2 - lim.qdot_max_w_m2;
        let kqdp = -2.0 * m * v / (C_QDOT_2 * u.qdot_w_m2) * ZETA_QDOT * OMEGA_QDOT_RAD_S;
        let kqdi = -m * v / (C_QDOT_2 * u.qdot_w_m2) * OMEGA_QDOT_RAD_S * OMEGA_QDOT_RAD_S;
        let t_qd = fin(u.drag_n
            + m * v / (2.0 * C_QDOT_2) * hdot / hs
            + kqdp * e_qd
            + kqdi * int_qdot_j_m2);
        // Eq 4.40, error in g0 units
        let e_n = u.n_a_g - lim.n_a_max_g;
        let t_n = fin(u.thrust_n + K_NP_N_PER_G * e_n + K_NI_N_PER_G_S * int_na_g_s);
        [t_q, t_qd, t_n]
    }

    /// The lowest of the commanded thrusts `tc` (index and value; +infinity when none is
    /// finite), the equivalence ratio it needs, clamped to the limits, and whether the
    /// unclamped ratio was at or beyond the upper / lower limit.
    fn select(&self, u: &GuidanceInput<'_>, tc: &[f64; 3]) -> Selected {
        let lim = self.limits;
        let (k, &t_cmd) = tc
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &f64::INFINITY));
        let phi_raw = if t_cmd.is_finite() {
            u.vehicle
                .engine
                .phi_for_thrust(u.mach, u.sph.vel_m_s, u.q_pa, t_cmd.max(0.0))
        } else {
            lim.phi_max
        };
        let phi = if phi_raw.is_finite() {
            phi_raw.clamp(lim.phi_min, lim.phi_max)
        } else {
            lim.phi_max
        };
        Selected {
            k,
            t_cmd,
            phi,
            sat_high: phi_raw.is_nan() || phi_raw >= lim.phi_max,
            sat_low: phi_raw <= lim.phi_min,
        }
    }

    /// The error of constraint `k` (0 q, 1 Qdot, 2 n_a) and whether it is integrated
    /// (conditional integration: not while phi is clamped and integrating would push the
    /// command further beyond the clamp; always without anti-windup).
    fn error_to_integrate(&self, u: &GuidanceInput<'_>, s: &Selected) -> (f64, bool) {
        let lim = self.limits;
        let e = match s.k {
            0 => u.q_pa - lim.q_max_pa,
            1 => u.qdot_w_m2 - lim.qdot_max_w_m2,
            _ => u.n_a_g - lim.n_a_max_g,
        };
        let held_back = (s.sat_high && e < 0.0) || (s.sat_low && e > 0.0);
        (e, !self.anti_windup || !held_back)
    }

    /// Continuous mode: phi at this stage for the integrals `z` = `[int_q, int_qdot, int_na]`,
    /// writing their rates into `dz` (only the active constraint's, with the same conditional
    /// integration). The q and Qdot laws (Eq 4.36, 4.38) are algebraic in the state as printed.
    /// The n_a law (Eq 4.40) commands T + K_np e + K_ni int(e) from the held thrust T, which is
    /// an integrator of T at the guidance rate; its limit for a vanishing step is algebraic: the
    /// thrust whose n_a (linear in T: dn_a/dT = cos eps_T / (m g0)) makes K_np e + K_ni int(e) =
    /// 0, i.e. n_a = n_a,max - (K_ni / K_np) int(e). Pure: `self` is not changed.
    pub fn command_continuous(&self, u: &GuidanceInput<'_>, z: &[f64], dz: &mut [f64]) -> f64 {
        let lim = self.limits;
        let mut tc = self.commanded_thrusts_with(u, [z[0], z[1], z[2]]);
        let cos_e = u.eps_t_rad.cos().max(1e-3);
        let n_target = lim.n_a_max_g - K_NI_N_PER_G_S / K_NP_N_PER_G * z[2];
        let t_n = u.thrust_n + u.mass_kg * G0_M_S2 * (n_target - u.n_a_g) / cos_e;
        tc[2] = if t_n.is_finite() { t_n } else { f64::INFINITY };
        let sel = self.select(u, &tc);
        if sel.t_cmd.is_finite() {
            let (e, integrate) = self.error_to_integrate(u, &sel);
            if integrate {
                dz[sel.k] = e;
            }
        }
        sel.phi
    }

    /// Equivalence ratio for this guidance step (updates the active integrator).
    pub fn command(&mut self, u: &GuidanceInput<'_>) -> f64 {
        let tc = self.commanded_thrusts(u);
        let sel = self.select(u, &tc);
        self.active = sel.t_cmd.is_finite().then_some(match sel.k {
            0 => ActiveConstraint::DynamicPressure,
            1 => ActiveConstraint::HeatRate,
            _ => ActiveConstraint::AxialLoad,
        });
        // Conditional integration of the active constraint only. All integral gains are
        // negative: a negative error (below the limit) raises the command.
        if self.active.is_some() {
            let (e, integrate) = self.error_to_integrate(u, &sel);
            if integrate {
                let int = match sel.k {
                    0 => &mut self.int_q_pa_s,
                    1 => &mut self.int_qdot_j_m2,
                    _ => &mut self.int_na_g_s,
                };
                *int += e * u.dt_s;
            }
        }
        self.last_thrust_cmd_n = sel.t_cmd;
        sel.phi
    }
}

/// Axial load in g0 from an acceleration in m/s^2 (helper for callers).
pub fn accel_to_g(a_m_s2: f64) -> f64 {
    a_m_s2 / G0_M_S2
}
