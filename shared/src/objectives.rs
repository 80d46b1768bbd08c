//! Objectives of the ascent problems: every cost and penalty of thesis section 5.3 (Eq 5.27–5.42),
//! the evaluation objectives f[1]–f[7] (Table 7.1, Eq 7.1–7.2), constraint-violation bookkeeping and
//! the payload mass including the circularisation burn (Eq 3.11–3.14).
//!
//! Pure: no I/O. Objectives are computed from a sequence of [`TrackPoint`]s (one per guidance step,
//! the propagation's recorded samples) and an [`ObjectiveSpec`] (targets and constraint values).
//! Every value returned is finite: a diverged trajectory gets finite penalty values (non-finite
//! points are skipped, non-finite results are replaced by [`PENALTY_CAP`]).
//!
//! The result is a *raw component vector* indexed by [`RAW_NAMES`]; a stage of an optimisation names
//! its objectives as expressions over these names ([`ObjectiveExpr`], e.g. `"f4+f5"` or
//! `"p_q+p_qdot+p_na+p_nf"`), so workers return the raw vector and the coordinator composes.

use crate::env::constants::{
    G0_M_S2, M0_TAKEOFF_KG, MU_M3_S2, M_DRY_KG, OMEGA_E_RAD_S, ROCKET_ISP_S, R_E_M,
};
use crate::env::relative_circular_speed_m_s;
use crate::vehicle::mass::iyy_kg_m2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest magnitude of any raw component: non-finite values become `PENALTY_CAP`, larger
/// magnitudes are clamped to +-`PENALTY_CAP` (a diverged trajectory can produce 1e200 penalties,
/// whose squares would overflow in an optimiser's arithmetic).
pub const PENALTY_CAP: f64 = 1.0e9;

/// Errors of this module.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ObjectiveError {
    #[error("unknown objective component `{name}` in `{expr}` (known: {known})")]
    UnknownName {
        name: String,
        expr: String,
        known: String,
    },
    #[error("malformed objective expression `{expr}`: {reason}")]
    Malformed { expr: String, reason: String },
    #[error("empty objective set")]
    EmptySet,
    #[error("raw objective vector has {got} components, expected {expected}")]
    WrongRawLength { expected: usize, got: usize },
}

/// Names of the raw objective components, in the order of [`RawObjectives::to_vec`].
///
/// Costs and penalties (dimensionless, section 5.3): `c_E` (5.27), `p_Emon` (5.34), `c_fm` (5.28),
/// `p_fm` (5.39–5.42), `c_Q` (5.29), `p_q` (5.30), `p_qdot` (5.31), `p_na` (5.32), `p_nf` (5.35),
/// `p_trim` (trim constraint: relative peak residual pitching moment plus its normalised time integral,
/// like Eq 5.30 with limit 0 and [`TRIM_REFERENCE_MOMENT_NM`]), `p_gamma` (5.36–5.38), `c_pl`
/// (= -payload / m0, minimisable payload). Evaluation objectives
/// `f1`..`f7` (Table 7.1, Eq 7.1, 7.2). Diagnostics with units in the name (final state, extrema,
/// maximum relative violations `viol_*`, untrimmed time, payload and circularisation delta-V).
pub const RAW_NAMES: &[&str] = &[
    "c_E",
    "p_Emon",
    "c_fm",
    "p_fm",
    "c_Q",
    "p_q",
    "p_qdot",
    "p_na",
    "p_nf",
    "p_trim",
    "p_gamma",
    "c_pl",
    "f1",
    "f2",
    "f3",
    "f4",
    "f5",
    "f6",
    "f7",
    "t_f_s",
    "h_f_m",
    "v_f_m_s",
    "gamma_f_deg",
    "m_f_kg",
    "fuel_kg",
    "e_hat_f",
    "max_q_pa",
    "max_qdot_w_m2",
    "max_n_a_g",
    "viol_q",
    "viol_qdot",
    "viol_na",
    "t_untrimmed_s",
    "payload_kg",
    "dv_circ_m_s",
    "t_viol_q_s",
    "t_viol_qdot_s",
    "t_viol_na_s",
    "max_m_res_nm",
];

/// Version of the fitness (the raw components and what `feasible` means). Stored runs record
/// the version they were computed with; results of different versions are never compared
/// silently.
///
/// - 1: the first wave (untrimmed flight only logged; `feasible` = the phase's stop reason and
///   no q/Qdot/n_a violation).
/// - 2: trim is a constraint (`p_trim` in f2, `feasible` needs trimmed flight throughout), one
///   definition of feasible (the phase's target within stated tolerances, every path
///   constraint, payload >= 0 for the mission), a tie between stop events resolves to the
///   target.
pub const FITNESS_VERSION: u32 = 2;

/// Reference moment of `p_trim`, N m: 1 MN m, about the moment of the take-off weight
/// (1.33 MN) at 0.75 m, and 1.7 times the largest residual (0.6 MN m) that optimised first-wave
/// solutions flew with.
pub const TRIM_REFERENCE_MOMENT_NM: f64 = 1.0e6;

/// A residual pitching moment above this counts as untrimmed, N m (the trim solver leaves
/// ~1e-4 N m of numerical residual when it succeeds; the propagator's
/// `UNTRIMMED_MOMENT_NM`).
pub const TRIM_TOLERANCE_NM: f64 = 1.0;

/// Index of a raw component by name.
pub fn raw_index(name: &str) -> Option<usize> {
    RAW_NAMES.iter().position(|n| *n == name)
}

/// Path constraint values (section 5.3.3: 95 kPa, 8,000 kW/m^2, 1 g0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConstraintLimits {
    pub q_max_pa: f64,
    pub qdot_max_w_m2: f64,
    pub n_a_max_g: f64,
}

impl Default for ConstraintLimits {
    fn default() -> Self {
        Self {
            q_max_pa: 95_000.0,
            qdot_max_w_m2: 8.0e6,
            n_a_max_g: 1.0,
        }
    }
}

/// Targets and settings the objectives of one flight phase are measured against.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectiveSpec {
    /// Objective altitude h_obj (Eq 5.40, 7.2), m.
    pub h_obj_m: f64,
    /// Objective velocity (relative), m/s; with h_obj it defines E_final = g0 h_obj + V_obj^2 / 2.
    pub v_obj_m_s: f64,
    /// Objective flight-path angle of f[6] (Eq 7.1), rad. When 0 the denominator is 1 rad.
    pub gamma_obj_rad: f64,
    /// Mass that normalises the fuel-mass terms (Eq 5.28, 5.42): the take-off mass, kg.
    pub m0_norm_kg: f64,
    /// Dry mass for the payload (Eq 3.12), kg.
    pub m_dry_kg: f64,
    /// Rocket Isp for p_fm and the circularisation burn (Eq 3.11, 5.41), s.
    pub rocket_isp_s: f64,
    /// Altitude of the circular orbit the payload is computed for, m.
    pub orbit_alt_m: f64,
    /// Include the flight-path-angle-rate term of p_gamma (Eq 5.37; only meaningful for the
    /// atmospheric acceleration phase).
    pub gamma_rate_penalty: bool,
    pub limits: ConstraintLimits,
    /// No-flight threshold on the final E_hat (Eq 5.35: 0.1) and weight K (1000).
    pub no_flight_e_hat: f64,
    pub no_flight_k: f64,
    /// The end-to-end mission with a transfer (`mission.transfer_min_apex_m`): f7 measures the
    /// final altitude's shortfall below this floor, max(0, floor - h_f) / floor, instead of
    /// Eq 7.2's |h_obj - h_f| / h_obj. None: Eq 7.2.
    pub apex_floor_m: Option<f64>,
    /// The trim slew tolerance (`trim_slew_tolerance = { attitude_deg = 0.1 }`), rad: an
    /// untrimmed interval whose residual moment, acting on the pitch inertia from rest, turns
    /// the vehicle by at most this ([`slew_attitude_rad`]) is a tolerated slew of the elevon
    /// between trim roots and adds nothing to `p_trim`. None: every untrimmed interval counts
    /// (the thesis's zero moment at every step).
    pub trim_slew_attitude_rad: Option<f64>,
}

/// Pitch attitude a residual moment turns the vehicle by over one untrimmed interval, rad: the
/// double time integral of |M_res| / I_yy(m) from rest (pitch rate 0 at the interval's start),
/// by the trapezoid rule over the recorded points. |M_res| makes it an upper bound whatever the
/// moment's sign; the attitude loop is assumed to hold the attitude while the vehicle is trimmed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SlewInterval {
    /// Start and end of the interval (the trimmed points around it), s.
    pub start_s: f64,
    pub end_s: f64,
    /// Pitch rate (rad/s) and attitude (rad) accumulated since the interval began.
    pub rate: f64,
    pub attitude: f64,
    /// The interval's largest |M_res| (N m) and its integral of |M_res| dt (N m s).
    pub max_nm: f64,
    pub integral_nm_s: f64,
}

impl SlewInterval {
    /// Adds the segment from `a` to `p` (dt = p.t - a.t > 0, an end above
    /// [`TRIM_TOLERANCE_NM`]) to the interval in progress, opening one at `a` if none is.
    fn grow(open: &mut Option<Self>, a: &TrackPoint, p: &TrackPoint, dt: f64) {
        open.get_or_insert(Self {
            start_s: a.t_s,
            ..Self::default()
        })
        .add(a, p, dt);
    }

    fn add(&mut self, a: &TrackPoint, p: &TrackPoint, dt: f64) {
        let (a_res, m_res) = (a.residual_moment_nm.abs(), p.residual_moment_nm.abs());
        let acc_a = a_res / iyy_kg_m2(a.mass_kg);
        let acc_p = m_res / iyy_kg_m2(p.mass_kg);
        let rate = self.rate + 0.5 * (acc_a + acc_p) * dt;
        self.attitude += 0.5 * (self.rate + rate) * dt;
        self.rate = rate;
        self.max_nm = self.max_nm.max(a_res).max(m_res);
        self.integral_nm_s += 0.5 * (a_res + m_res) * dt;
        self.end_s = p.t_s;
    }
}

/// The untrimmed intervals of a trajectory (runs of segments with an end above
/// [`TRIM_TOLERANCE_NM`]), each with the pitch attitude its residual moment turns the vehicle
/// by from rest ([`SlewInterval::attitude`]), in time order: what the trim slew tolerance
/// judges. Non-finite points are skipped, as by the objectives.
pub fn untrimmed_intervals<I>(points: I) -> Vec<SlewInterval>
where
    I: IntoIterator<Item = TrackPoint>,
{
    let mut out = Vec::new();
    let mut open: Option<SlewInterval> = None;
    let mut prev: Option<TrackPoint> = None;
    for p in points.into_iter().filter(TrackPoint::is_finite) {
        if let Some(a) = prev {
            let dt = p.t_s - a.t_s;
            if dt > 0.0 {
                let a_res = a.residual_moment_nm.abs();
                let m_res = p.residual_moment_nm.abs();
                if !(a_res <= TRIM_TOLERANCE_NM && m_res <= TRIM_TOLERANCE_NM) {
                    SlewInterval::grow(&mut open, &a, &p, dt);
                } else if let Some(iv) = open.take() {
                    out.push(iv);
                }
            }
        }
        prev = Some(p);
    }
    out.extend(open);
    out
}

/// [`SlewInterval::attitude`] of a constant residual moment `m_nm` held for `t_s` on the
/// inertia `iyy_kg_m2`: M t^2 / (2 I), rad.
pub fn slew_attitude_rad(m_nm: f64, t_s: f64, iyy_kg_m2: f64) -> f64 {
    0.5 * m_nm.abs() * t_s * t_s / iyy_kg_m2
}

impl ObjectiveSpec {
    /// The standard acceleration-phase spec: 48 km at 7,000 m/s, standard constraints.
    pub fn acceleration() -> Self {
        Self {
            h_obj_m: 48_000.0,
            v_obj_m_s: 7_000.0,
            gamma_obj_rad: 0.0,
            m0_norm_kg: M0_TAKEOFF_KG,
            m_dry_kg: M_DRY_KG,
            rocket_isp_s: ROCKET_ISP_S,
            orbit_alt_m: 408_000.0,
            gamma_rate_penalty: true,
            limits: ConstraintLimits::default(),
            no_flight_e_hat: 0.1,
            no_flight_k: 1000.0,
            apex_floor_m: None,
            trim_slew_attitude_rad: None,
        }
    }

    /// Energy at the objective state, E_final = g0 h_obj + V_obj^2 / 2 (Eq 4.41), J/kg.
    pub fn e_final_j_kg(&self) -> f64 {
        G0_M_S2 * self.h_obj_m + 0.5 * self.v_obj_m_s * self.v_obj_m_s
    }

    /// Normalised energy E_hat of a state (Eq 4.41, relative velocity).
    pub fn e_hat(&self, alt_m: f64, vel_m_s: f64) -> f64 {
        (G0_M_S2 * alt_m + 0.5 * vel_m_s * vel_m_s) / self.e_final_j_kg()
    }
}

/// One recorded point of a trajectory (a guidance step), the subset the objectives need.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackPoint {
    pub t_s: f64,
    pub alt_m: f64,
    /// Velocity relative to the rotating atmosphere, m/s.
    pub vel_m_s: f64,
    pub gamma_rad: f64,
    pub q_pa: f64,
    pub qdot_w_m2: f64,
    pub n_a_g: f64,
    pub mass_kg: f64,
    /// Pitching moment the trim devices could not cancel (0 when trimmed), N m.
    pub residual_moment_nm: f64,
}

impl TrackPoint {
    fn is_finite(&self) -> bool {
        [
            self.t_s,
            self.alt_m,
            self.vel_m_s,
            self.gamma_rad,
            self.q_pa,
            self.qdot_w_m2,
            self.n_a_g,
            self.mass_kg,
            self.residual_moment_nm,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// All raw components (see [`RAW_NAMES`] for their definitions). Every field is finite.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct RawObjectives {
    pub c_E: f64,
    pub p_Emon: f64,
    pub c_fm: f64,
    pub p_fm: f64,
    pub c_Q: f64,
    pub p_q: f64,
    pub p_qdot: f64,
    pub p_na: f64,
    pub p_nf: f64,
    pub p_trim: f64,
    pub p_gamma: f64,
    pub c_pl: f64,
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f4: f64,
    pub f5: f64,
    pub f6: f64,
    pub f7: f64,
    pub t_f_s: f64,
    pub h_f_m: f64,
    pub v_f_m_s: f64,
    pub gamma_f_deg: f64,
    pub m_f_kg: f64,
    pub fuel_kg: f64,
    pub e_hat_f: f64,
    pub max_q_pa: f64,
    pub max_qdot_w_m2: f64,
    pub max_n_a_g: f64,
    pub viol_q: f64,
    pub viol_qdot: f64,
    pub viol_na: f64,
    pub t_untrimmed_s: f64,
    pub payload_kg: f64,
    pub dv_circ_m_s: f64,
    /// Time spent above the q, Qdot and n_a limits, s.
    pub t_viol_q_s: f64,
    pub t_viol_qdot_s: f64,
    pub t_viol_na_s: f64,
    /// Largest |residual pitching moment|, N m.
    pub max_m_res_nm: f64,
}

impl RawObjectives {
    /// The components in [`RAW_NAMES`] order.
    pub fn to_vec(&self) -> Vec<f64> {
        vec![
            self.c_E,
            self.p_Emon,
            self.c_fm,
            self.p_fm,
            self.c_Q,
            self.p_q,
            self.p_qdot,
            self.p_na,
            self.p_nf,
            self.p_trim,
            self.p_gamma,
            self.c_pl,
            self.f1,
            self.f2,
            self.f3,
            self.f4,
            self.f5,
            self.f6,
            self.f7,
            self.t_f_s,
            self.h_f_m,
            self.v_f_m_s,
            self.gamma_f_deg,
            self.m_f_kg,
            self.fuel_kg,
            self.e_hat_f,
            self.max_q_pa,
            self.max_qdot_w_m2,
            self.max_n_a_g,
            self.viol_q,
            self.viol_qdot,
            self.viol_na,
            self.t_untrimmed_s,
            self.payload_kg,
            self.dv_circ_m_s,
            self.t_viol_q_s,
            self.t_viol_qdot_s,
            self.t_viol_na_s,
            self.max_m_res_nm,
        ]
    }

    /// Rebuilds the struct from a raw vector (e.g. one returned by a worker).
    pub fn from_slice(raw: &[f64]) -> Result<Self, ObjectiveError> {
        if raw.len() != RAW_NAMES.len() {
            return Err(ObjectiveError::WrongRawLength {
                expected: RAW_NAMES.len(),
                got: raw.len(),
            });
        }
        let r = |i: usize| raw[i];
        Ok(Self {
            c_E: r(0),
            p_Emon: r(1),
            c_fm: r(2),
            p_fm: r(3),
            c_Q: r(4),
            p_q: r(5),
            p_qdot: r(6),
            p_na: r(7),
            p_nf: r(8),
            p_trim: r(9),
            p_gamma: r(10),
            c_pl: r(11),
            f1: r(12),
            f2: r(13),
            f3: r(14),
            f4: r(15),
            f5: r(16),
            f6: r(17),
            f7: r(18),
            t_f_s: r(19),
            h_f_m: r(20),
            v_f_m_s: r(21),
            gamma_f_deg: r(22),
            m_f_kg: r(23),
            fuel_kg: r(24),
            e_hat_f: r(25),
            max_q_pa: r(26),
            max_qdot_w_m2: r(27),
            max_n_a_g: r(28),
            viol_q: r(29),
            viol_qdot: r(30),
            viol_na: r(31),
            t_untrimmed_s: r(32),
            payload_kg: r(33),
            dv_circ_m_s: r(34),
            t_viol_q_s: r(35),
            t_viol_qdot_s: r(36),
            t_viol_na_s: r(37),
            max_m_res_nm: r(38),
        })
    }

    /// Component by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        raw_index(name).map(|i| self.to_vec()[i])
    }

    /// `f1`..`f7` as (name, value) pairs.
    pub fn f_values(&self) -> [(&'static str, f64); 7] {
        [
            ("f1", self.f1),
            ("f2", self.f2),
            ("f3", self.f3),
            ("f4", self.f4),
            ("f5", self.f5),
            ("f6", self.f6),
            ("f7", self.f7),
        ]
    }

    /// No path-constraint violation: q, Qdot and n_a within their limits and trimmed flight
    /// throughout (`p_trim` = 0).
    pub fn constraints_satisfied(&self) -> bool {
        self.p_q == 0.0 && self.p_qdot == 0.0 && self.p_na == 0.0 && self.p_trim == 0.0
    }

    fn sanitised(mut self) -> Self {
        let v: Vec<f64> = self
            .to_vec()
            .into_iter()
            .map(|x| {
                if x.is_finite() {
                    x.clamp(-PENALTY_CAP, PENALTY_CAP)
                } else {
                    PENALTY_CAP
                }
            })
            .collect();
        // from_slice cannot fail: same length by construction.
        if let Ok(s) = Self::from_slice(&v) {
            self = s;
        }
        self
    }
}

/// Integral over one linear segment of max(y(t) - c, 0), for y linear between `a` and `b`.
fn exceedance_integral(a: f64, b: f64, c: f64, dt: f64) -> f64 {
    let ea = a - c;
    let eb = b - c;
    if ea >= 0.0 && eb >= 0.0 {
        0.5 * (ea + eb) * dt
    } else if ea <= 0.0 && eb <= 0.0 {
        0.0
    } else {
        let pos = ea.max(eb);
        pos * pos / (2.0 * (ea - eb).abs()) * dt
    }
}

/// Time within one linear segment (from `a` to `b` over `dt`) during which y(t) > c.
fn time_above(a: f64, b: f64, c: f64, dt: f64) -> f64 {
    let (ea, eb) = (a - c, b - c);
    if ea > 0.0 && eb > 0.0 {
        dt
    } else if ea <= 0.0 && eb <= 0.0 {
        0.0
    } else {
        ea.max(eb) / (ea - eb).abs() * dt
    }
}

/// Constraint penalty of Eq 5.30–5.32: zero when the maximum stays within the limit, otherwise the
/// normalised maximum violation plus the normalised integrated violation.
pub fn constraint_penalty(max: f64, integral_excess: f64, limit: f64, t_f_s: f64) -> f64 {
    if max <= limit {
        return 0.0;
    }
    let integral_term = if t_f_s > 0.0 {
        integral_excess / (t_f_s * limit)
    } else {
        0.0
    };
    (max - limit) / limit + integral_term
}

/// Trim penalty `p_trim`, shaped like Eq 5.30 with the limit 0: zero when the largest
/// |residual moment| stays within [`TRIM_TOLERANCE_NM`] (trimmed throughout), otherwise
/// max |M_res| / M_ref + integral(|M_res| dt) / (t_f M_ref) with M_ref =
/// [`TRIM_REFERENCE_MOMENT_NM`].
pub fn trim_penalty(max_abs_nm: f64, integral_abs_nm_s: f64, t_f_s: f64) -> f64 {
    if max_abs_nm <= TRIM_TOLERANCE_NM {
        return 0.0;
    }
    let integral_term = if t_f_s > 0.0 {
        integral_abs_nm_s / (t_f_s * TRIM_REFERENCE_MOMENT_NM)
    } else {
        0.0
    };
    max_abs_nm / TRIM_REFERENCE_MOMENT_NM + integral_term
}

/// No-flight penalty, Eq 5.35.
pub fn no_flight_penalty(e_hat_f: f64, threshold: f64, k: f64) -> f64 {
    if e_hat_f >= threshold {
        0.0
    } else {
        k * (threshold - e_hat_f).powi(2)
    }
}

/// Missing delta-V at the objective state from the final energy (Eq 5.39–5.40), m/s.
///
/// The thesis prints `dV = V_f - V_eff`, which is the velocity spent climbing, not the missing
/// velocity, and is undefined (square root of a negative number) when E_f < g h_obj. We use the
/// missing velocity at the objective altitude, `V_obj - V_eff` with `V_eff = sqrt(2 (E_f - g0
/// h_obj))`, plus `sqrt(2 (g0 h_obj - E_f))` when the final energy does not even reach the objective
/// altitude (continuous at E_f = g0 h_obj); never negative.
pub fn missing_delta_v_m_s(alt_f_m: f64, vel_f_m_s: f64, h_obj_m: f64, v_obj_m_s: f64) -> f64 {
    let e_f = G0_M_S2 * alt_f_m + 0.5 * vel_f_m_s * vel_f_m_s;
    let surplus = e_f - G0_M_S2 * h_obj_m;
    let v_eff = (2.0 * surplus.max(0.0)).sqrt();
    let climb = (2.0 * (-surplus).max(0.0)).sqrt();
    (v_obj_m_s - v_eff + climb).max(0.0)
}

/// Fuel mass of a rocket burn of `dv_m_s` from mass `m_kg` (Eq 3.11 / 5.41), kg.
pub fn rocket_fuel_kg(m_kg: f64, dv_m_s: f64, isp_s: f64) -> f64 {
    m_kg * (1.0 - (-dv_m_s / (G0_M_S2 * isp_s)).exp())
}

/// Rocket delta-V from the final state to the circular orbit at `orbit_alt_m` (equatorial,
/// eastward flight; `vel_f_m_s`, `gamma_f_rad` relative to the rotating atmosphere), m/s.
///
/// - Final altitude at or above the orbit: one burn, the vector difference between the final
///   velocity and the horizontal circular velocity (exact when the flight ends at the orbit
///   altitude, which is the pull-up's stop condition).
/// - Below the orbit (e.g. a pull-up that stops at its apex): a Hohmann-type transfer from the
///   final point: burn 1 turns the inertial velocity (V cos gamma + omega r, V sin gamma) into the
///   horizontal periapsis velocity of the ellipse from r_f to r_orbit, burn 2 circularises at
///   apoapsis.
pub fn circularisation_delta_v_m_s(
    alt_f_m: f64,
    vel_f_m_s: f64,
    gamma_f_rad: f64,
    orbit_alt_m: f64,
) -> f64 {
    let r_f = R_E_M + alt_f_m;
    let r_o = R_E_M + orbit_alt_m;
    let v_h = vel_f_m_s * gamma_f_rad.cos();
    let v_r = vel_f_m_s * gamma_f_rad.sin();
    if r_f >= r_o || r_f <= 0.0 {
        let vc = relative_circular_speed_m_s(orbit_alt_m);
        return ((vc - v_h).powi(2) + v_r * v_r).sqrt();
    }
    let v_h_inertial = v_h + OMEGA_E_RAD_S * r_f;
    let v_p = (MU_M3_S2 * (2.0 / r_f - 2.0 / (r_f + r_o))).sqrt();
    let v_a = v_p * r_f / r_o;
    let v_c = (MU_M3_S2 / r_o).sqrt();
    ((v_p - v_h_inertial).powi(2) + v_r * v_r).sqrt() + (v_c - v_a).abs()
}

/// Payload mass, Eq 3.12–3.14: m_pl = m0 - m_dry - (m_cons + m_circ). With m_cons = m0 - m_f and
/// m_circ = m_f (1 - exp(-dV / (g0 Isp))) this is m_f exp(-dV / (g0 Isp)) - m_dry, which holds for
/// any phase's final mass. Negative means the trajectory cannot be flown.
pub fn payload_kg(m_f_kg: f64, dv_circ_m_s: f64, m_dry_kg: f64, isp_s: f64) -> f64 {
    m_f_kg - rocket_fuel_kg(m_f_kg, dv_circ_m_s, isp_s) - m_dry_kg
}

/// Extra information not carried by the points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackExtras {
    /// Time with saturated trim, s.
    pub untrimmed_time_s: f64,
}

/// Computes every raw component from the recorded points of one trajectory (in time order, the
/// first being the initial state and the last the final state). Non-finite points are skipped;
/// an empty track gives the no-flight values (E_hat_f = 0 at the spec's scale is not assumed: all
/// components are set from an empty flight, c_E = 1).
pub fn evaluate_track<I>(points: I, spec: &ObjectiveSpec, extras: TrackExtras) -> RawObjectives
where
    I: IntoIterator<Item = TrackPoint>,
{
    let mut acc = TrackAccumulator::new(spec);
    for p in points {
        acc.push(p);
    }
    acc.finish(extras)
}

/// Streaming form of [`evaluate_track`]: push the points one by one (e.g. from a propagation
/// observer, so the trajectory need not be stored), then [`finish`](Self::finish). Same bits as
/// [`evaluate_track`] on the same points.
#[derive(Debug, Clone)]
pub struct TrackAccumulator<'a> {
    spec: &'a ObjectiveSpec,
    /// `spec.e_final_j_kg()`, computed once.
    e_final_j_kg: f64,
    first: Option<TrackPoint>,
    prev: Option<TrackPoint>,
    prev_e_hat: f64,
    p_emon: f64,
    heat: f64,
    iq: f64,
    iqd: f64,
    ina: f64,
    mq: f64,
    mqd: f64,
    mna: f64,
    gamma_neg: f64,
    gamma_rate_pos: f64,
    tq: f64,
    tqd: f64,
    tna: f64,
    /// Largest |residual moment| and the integral of |residual moment| dt over the segments
    /// with an end above [`TRIM_TOLERANCE_NM`].
    mtrim: f64,
    itrim: f64,
    /// With a trim slew tolerance: the untrimmed interval in progress, the largest |M_res| and
    /// the |M_res| integral of the intervals not tolerated (what `p_trim` then measures; the
    /// tolerated ones are listed by [`untrimmed_intervals`]).
    slew: Option<SlewInterval>,
    mtrim_counted: f64,
    itrim_counted: f64,
}

impl<'a> TrackAccumulator<'a> {
    pub fn new(spec: &'a ObjectiveSpec) -> Self {
        Self {
            spec,
            e_final_j_kg: spec.e_final_j_kg(),
            first: None,
            prev: None,
            prev_e_hat: 0.0,
            p_emon: 0.0,
            heat: 0.0,
            iq: 0.0,
            iqd: 0.0,
            ina: 0.0,
            mq: f64::NEG_INFINITY,
            mqd: f64::NEG_INFINITY,
            mna: f64::NEG_INFINITY,
            gamma_neg: 0.0,
            gamma_rate_pos: 0.0,
            tq: 0.0,
            tqd: 0.0,
            tna: 0.0,
            mtrim: 0.0,
            itrim: 0.0,
            slew: None,
            mtrim_counted: 0.0,
            itrim_counted: 0.0,
        }
    }

    /// Ends the untrimmed interval in progress (with a trim slew tolerance): tolerated if it
    /// turned the vehicle by at most the tolerance, otherwise counted in `p_trim`.
    fn close_slew(&mut self, tol_rad: f64) {
        // Tolerated only when within the tolerance (a NaN attitude counts).
        let tolerated = |iv: &SlewInterval| iv.attitude <= tol_rad;
        if let Some(iv) = self.slew.take().filter(|iv| !tolerated(iv)) {
            self.mtrim_counted = self.mtrim_counted.max(iv.max_nm);
            self.itrim_counted += iv.integral_nm_s;
        }
    }

    /// Adds the next point (time order). Non-finite points are skipped.
    pub fn push(&mut self, p: TrackPoint) {
        if !p.is_finite() {
            return;
        }
        let lim = self.spec.limits;
        // `spec.e_hat` with the final energy computed once (same expression, same bits).
        let e_hat = (G0_M_S2 * p.alt_m + 0.5 * p.vel_m_s * p.vel_m_s) / self.e_final_j_kg;
        self.mq = self.mq.max(p.q_pa);
        self.mqd = self.mqd.max(p.qdot_w_m2);
        self.mna = self.mna.max(p.n_a_g);
        let m_res = p.residual_moment_nm.abs();
        self.mtrim = self.mtrim.max(m_res);
        match self.prev {
            None => self.first = Some(p),
            Some(a) => {
                let dt = p.t_s - a.t_s;
                if dt > 0.0 {
                    self.heat += 0.5 * (a.qdot_w_m2 + p.qdot_w_m2) * dt;
                    // A segment entirely at or below a limit adds exactly 0 to the exceedance
                    // integral and to the time above it; the sums start at +0 and only grow,
                    // so skipping the addition of +0 gives the same bits (and the usual case,
                    // every constraint met, costs two comparisons per constraint). Written
                    // with `!(<=)` so that a NaN limit still takes the full path.
                    if !(a.q_pa <= lim.q_max_pa && p.q_pa <= lim.q_max_pa) {
                        self.iq += exceedance_integral(a.q_pa, p.q_pa, lim.q_max_pa, dt);
                        self.tq += time_above(a.q_pa, p.q_pa, lim.q_max_pa, dt);
                    }
                    if !(a.qdot_w_m2 <= lim.qdot_max_w_m2 && p.qdot_w_m2 <= lim.qdot_max_w_m2) {
                        self.iqd +=
                            exceedance_integral(a.qdot_w_m2, p.qdot_w_m2, lim.qdot_max_w_m2, dt);
                        self.tqd += time_above(a.qdot_w_m2, p.qdot_w_m2, lim.qdot_max_w_m2, dt);
                    }
                    if !(a.n_a_g <= lim.n_a_max_g && p.n_a_g <= lim.n_a_max_g) {
                        self.ina += exceedance_integral(a.n_a_g, p.n_a_g, lim.n_a_max_g, dt);
                        self.tna += time_above(a.n_a_g, p.n_a_g, lim.n_a_max_g, dt);
                    }
                    let a_res = a.residual_moment_nm.abs();
                    if !(a_res <= TRIM_TOLERANCE_NM && m_res <= TRIM_TOLERANCE_NM) {
                        self.itrim += 0.5 * (a_res + m_res) * dt;
                        if self.spec.trim_slew_attitude_rad.is_some() {
                            SlewInterval::grow(&mut self.slew, &a, &p, dt);
                        }
                    } else if let Some(tol) = self.spec.trim_slew_attitude_rad {
                        self.close_slew(tol);
                    }
                    // Eq 5.36 with |gamma| (the printed integrand is negative), and Eq 5.37:
                    // integral of max(gamma_dot, 0) dt = sum of the rises of gamma.
                    if !(a.gamma_rad >= 0.0 && p.gamma_rad >= 0.0) {
                        self.gamma_neg += exceedance_integral(-a.gamma_rad, -p.gamma_rad, 0.0, dt);
                    }
                }
                // max(rise, 0) is +-0 unless gamma rose (points are finite): adding it changes
                // nothing then.
                let rise = p.gamma_rad - a.gamma_rad;
                if rise > 0.0 {
                    self.gamma_rate_pos += rise;
                }
                // Eq 5.34: sum of the decreases of E_hat between guidance evaluations.
                if e_hat < self.prev_e_hat {
                    self.p_emon += self.prev_e_hat - e_hat;
                }
            }
        }
        self.prev_e_hat = e_hat;
        self.prev = Some(p);
    }

    /// All raw components of the points pushed so far.
    pub fn finish(&self, extras: TrackExtras) -> RawObjectives {
        let spec = self.spec;
        let lim = spec.limits;
        let (first, prev) = (self.first, self.prev);
        let (heat, iq, iqd, ina) = (self.heat, self.iq, self.iqd, self.ina);
        let (mq, mqd, mna) = (self.mq, self.mqd, self.mna);
        let (p_emon, gamma_neg, gamma_rate_pos) =
            (self.p_emon, self.gamma_neg, self.gamma_rate_pos);
        let (first, last) = match (first, prev) {
            (Some(f), Some(l)) => (f, l),
            _ => return empty_flight(spec, extras),
        };
        let t_f = (last.t_s - first.t_s).max(0.0);
        let e_hat_f = spec.e_hat(last.alt_m, last.vel_m_s);
        let c_e = 1.0 - e_hat_f;
        let fuel = first.mass_kg - last.mass_kg;
        let c_fm = fuel / spec.m0_norm_kg;
        let dv_miss = missing_delta_v_m_s(last.alt_m, last.vel_m_s, spec.h_obj_m, spec.v_obj_m_s);
        let p_fm = rocket_fuel_kg(last.mass_kg, dv_miss, spec.rocket_isp_s) / spec.m0_norm_kg;
        let c_q = if t_f > 0.0 {
            heat / (t_f * lim.qdot_max_w_m2)
        } else {
            0.0
        };
        let p_q = constraint_penalty(mq, iq, lim.q_max_pa, t_f);
        let p_qdot = constraint_penalty(mqd, iqd, lim.qdot_max_w_m2, t_f);
        let p_na = constraint_penalty(mna, ina, lim.n_a_max_g, t_f);
        let p_nf = no_flight_penalty(e_hat_f, spec.no_flight_e_hat, spec.no_flight_k);
        let p_trim = match spec.trim_slew_attitude_rad {
            None => trim_penalty(self.mtrim, self.itrim, t_f),
            Some(tol) => {
                // The interval still open at the end is judged as if it ended there.
                let mut acc = self.clone();
                acc.close_slew(tol);
                trim_penalty(acc.mtrim_counted, acc.itrim_counted, t_f)
            }
        };
        let rate = if spec.gamma_rate_penalty {
            gamma_rate_pos
        } else {
            0.0
        };
        let p_gamma = (gamma_neg + rate) / (2.0 * PI);
        let dv_circ =
            circularisation_delta_v_m_s(last.alt_m, last.vel_m_s, last.gamma_rad, spec.orbit_alt_m);
        let payload = payload_kg(last.mass_kg, dv_circ, spec.m_dry_kg, spec.rocket_isp_s);
        let gamma_den = if spec.gamma_obj_rad != 0.0 {
            spec.gamma_obj_rad.abs()
        } else {
            1.0
        };
        let f6 = ((spec.gamma_obj_rad - last.gamma_rad) / gamma_den).abs();
        let f7 = if let Some(floor) = spec.apex_floor_m {
            ((floor - last.alt_m) / floor).max(0.0)
        } else if spec.h_obj_m != 0.0 {
            ((spec.h_obj_m - last.alt_m) / spec.h_obj_m).abs()
        } else {
            last.alt_m.abs()
        };
        RawObjectives {
            c_E: c_e,
            p_Emon: p_emon,
            c_fm,
            p_fm,
            c_Q: c_q,
            p_q,
            p_qdot,
            p_na,
            p_nf,
            p_trim,
            p_gamma,
            c_pl: -payload / spec.m0_norm_kg,
            f1: c_e + p_emon,
            f2: p_q + p_qdot + p_na + p_nf + p_trim,
            f3: p_gamma,
            f4: c_fm + p_fm,
            f5: c_q + c_e,
            f6,
            f7,
            t_f_s: t_f,
            h_f_m: last.alt_m,
            v_f_m_s: last.vel_m_s,
            gamma_f_deg: last.gamma_rad.to_degrees(),
            m_f_kg: last.mass_kg,
            fuel_kg: fuel,
            e_hat_f,
            max_q_pa: mq,
            max_qdot_w_m2: mqd,
            max_n_a_g: mna,
            viol_q: ((mq - lim.q_max_pa) / lim.q_max_pa).max(0.0),
            viol_qdot: ((mqd - lim.qdot_max_w_m2) / lim.qdot_max_w_m2).max(0.0),
            viol_na: ((mna - lim.n_a_max_g) / lim.n_a_max_g).max(0.0),
            t_untrimmed_s: extras.untrimmed_time_s,
            payload_kg: payload,
            dv_circ_m_s: dv_circ,
            t_viol_q_s: self.tq,
            t_viol_qdot_s: self.tqd,
            t_viol_na_s: self.tna,
            max_m_res_nm: self.mtrim,
        }
        .sanitised()
    }
}

/// Components of a trajectory without a single finite point: a no-flight (E_hat_f = 0).
fn empty_flight(spec: &ObjectiveSpec, extras: TrackExtras) -> RawObjectives {
    let p_nf = no_flight_penalty(0.0, spec.no_flight_e_hat, spec.no_flight_k);
    let dv_miss = missing_delta_v_m_s(0.0, 0.0, spec.h_obj_m, spec.v_obj_m_s);
    let p_fm = rocket_fuel_kg(spec.m0_norm_kg, dv_miss, spec.rocket_isp_s) / spec.m0_norm_kg;
    let gamma_f6 = if spec.gamma_obj_rad != 0.0 { 1.0 } else { 0.0 };
    RawObjectives {
        c_E: 1.0,
        p_Emon: 0.0,
        c_fm: 0.0,
        p_fm,
        c_Q: 0.0,
        p_q: 0.0,
        p_qdot: 0.0,
        p_na: 0.0,
        p_nf,
        p_trim: 0.0,
        p_gamma: 0.0,
        c_pl: 1.0,
        f1: 1.0,
        f2: p_nf,
        f3: 0.0,
        f4: p_fm,
        f5: 1.0,
        f6: gamma_f6,
        f7: 1.0,
        t_f_s: 0.0,
        h_f_m: 0.0,
        v_f_m_s: 0.0,
        gamma_f_deg: 0.0,
        m_f_kg: 0.0,
        fuel_kg: 0.0,
        e_hat_f: 0.0,
        max_q_pa: 0.0,
        max_qdot_w_m2: 0.0,
        max_n_a_g: 0.0,
        viol_q: 0.0,
        viol_qdot: 0.0,
        viol_na: 0.0,
        t_untrimmed_s: extras.untrimmed_time_s,
        payload_kg: -spec.m_dry_kg,
        dv_circ_m_s: 0.0,
        t_viol_q_s: 0.0,
        t_viol_qdot_s: 0.0,
        t_viol_na_s: 0.0,
        max_m_res_nm: 0.0,
    }
    .sanitised()
}

/// A linear combination of raw components, e.g. `f4+f5`, `p_q + p_qdot + p_na + p_nf`,
/// `2*f1 - 0.5*c_E`. Serialised as its text.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectiveExpr {
    text: String,
    terms: Vec<(f64, usize)>,
}

impl ObjectiveExpr {
    /// Parses `term (('+'|'-') term)*` with `term = [number '*'] name`; a leading sign is allowed.
    /// An unknown name is an error naming it. Names are those of [`RAW_NAMES`].
    pub fn parse(s: &str) -> Result<Self, ObjectiveError> {
        Self::parse_with(s, RAW_NAMES)
    }

    /// [`parse`](Self::parse) over another list of raw names (e.g. a benchmark problem's
    /// `f1, f2, ...`): the term indices are positions in `names`, the first match wins.
    pub fn parse_with<N: AsRef<str>>(s: &str, names: &[N]) -> Result<Self, ObjectiveError> {
        let text: String = s.split_whitespace().collect();
        let malformed = |reason: &str| ObjectiveError::Malformed {
            expr: s.to_string(),
            reason: reason.to_string(),
        };
        if text.is_empty() {
            return Err(malformed("empty expression"));
        }
        let mut terms = Vec::new();
        let bytes: Vec<char> = text.chars().collect();
        let mut i = 0;
        while i < bytes.len() {
            let mut sign = 1.0;
            if bytes[i] == '+' || bytes[i] == '-' {
                if bytes[i] == '-' {
                    sign = -1.0;
                }
                i += 1;
            } else if i != 0 {
                return Err(malformed("expected `+` or `-` between terms"));
            }
            let start = i;
            while i < bytes.len() && bytes[i] != '+' && bytes[i] != '-' {
                // Allow exponents in coefficients such as 1e-3*f1.
                if (bytes[i] == 'e' || bytes[i] == 'E')
                    && i + 1 < bytes.len()
                    && (bytes[i + 1] == '-' || bytes[i + 1] == '+')
                    && i > start
                    && bytes[start..i]
                        .iter()
                        .all(|c| c.is_ascii_digit() || *c == '.')
                {
                    i += 2;
                    continue;
                }
                i += 1;
            }
            let term: String = bytes[start..i].iter().collect();
            if term.is_empty() {
                return Err(malformed("empty term"));
            }
            let (coef, name) = match term.split_once('*') {
                Some((c, n)) => {
                    let c: f64 = c
                        .parse()
                        .map_err(|_| malformed(&format!("bad coefficient `{c}`")))?;
                    if !c.is_finite() {
                        return Err(malformed("coefficient is not finite"));
                    }
                    (c, n)
                }
                None => (1.0, term.as_str()),
            };
            let idx = names
                .iter()
                .position(|n| n.as_ref() == name)
                .ok_or_else(|| ObjectiveError::UnknownName {
                    name: name.to_string(),
                    expr: s.to_string(),
                    known: names
                        .iter()
                        .map(AsRef::as_ref)
                        .collect::<Vec<&str>>()
                        .join(", "),
                })?;
            terms.push((sign * coef, idx));
        }
        Ok(Self {
            text: s.trim().to_string(),
            terms,
        })
    }

    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The terms `(coefficient, index into the names)`, in the order written; a `-` sign is
    /// folded into the coefficient.
    pub fn terms(&self) -> &[(f64, usize)] {
        &self.terms
    }

    /// Value of the expression on a raw vector (indexed by [`RAW_NAMES`]). Missing or non-finite
    /// components count as [`PENALTY_CAP`]; the result is always finite (a non-finite sum
    /// becomes [`PENALTY_CAP`]).
    pub fn compose(&self, raw: &[f64]) -> f64 {
        let v: f64 = self
            .terms
            .iter()
            .map(|&(c, i)| {
                let x = raw.get(i).copied().unwrap_or(PENALTY_CAP);
                c * if x.is_finite() { x } else { PENALTY_CAP }
            })
            .sum();
        if v.is_finite() {
            v
        } else {
            PENALTY_CAP
        }
    }
}

impl std::fmt::Display for ObjectiveExpr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::str::FromStr for ObjectiveExpr {
    type Err = ObjectiveError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

impl Serialize for ObjectiveExpr {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de> Deserialize<'de> for ObjectiveExpr {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Self::parse(&s).map_err(serde::de::Error::custom)
    }
}

/// An ordered list of objective expressions (one stage's objectives).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ObjectiveSet(pub Vec<ObjectiveExpr>);

impl ObjectiveSet {
    /// Parses each expression; an empty list is an error.
    pub fn parse<S: AsRef<str>>(exprs: &[S]) -> Result<Self, ObjectiveError> {
        if exprs.is_empty() {
            return Err(ObjectiveError::EmptySet);
        }
        exprs
            .iter()
            .map(|e| ObjectiveExpr::parse(e.as_ref()))
            .collect::<Result<Vec<_>, _>>()
            .map(Self)
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Values of all expressions on a raw vector.
    pub fn compose(&self, raw: &[f64]) -> Vec<f64> {
        self.0.iter().map(|e| e.compose(raw)).collect()
    }

    /// The expressions' texts.
    pub fn names(&self) -> Vec<String> {
        self.0.iter().map(|e| e.text().to_string()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[allow(clippy::too_many_arguments)]
    fn pt(t: f64, h: f64, v: f64, g_deg: f64, q: f64, qd: f64, na: f64, m: f64) -> TrackPoint {
        TrackPoint {
            t_s: t,
            alt_m: h,
            vel_m_s: v,
            gamma_rad: g_deg.to_radians(),
            q_pa: q,
            qdot_w_m2: qd,
            n_a_g: na,
            mass_kg: m,
            residual_moment_nm: 0.0,
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn raw_names_are_unique_and_match_vector() {
        let mut n = RAW_NAMES.to_vec();
        n.sort();
        n.dedup();
        assert_eq!(n.len(), RAW_NAMES.len());
        let spec = ObjectiveSpec::acceleration();
        let r = evaluate_track(
            vec![pt(0.0, 350.0, 220.0, 25.0, 1e4, 1e5, 0.5, 135_563.0)],
            &spec,
            TrackExtras::default(),
        );
        assert_eq!(r.to_vec().len(), RAW_NAMES.len());
        assert_eq!(RawObjectives::from_slice(&r.to_vec()).unwrap(), r);
        assert_eq!(r.get("e_hat_f"), Some(r.e_hat_f));
    }

    /// Eq 5.27: an exact hit of the target state gives c_E = 0 (tolerance 1e-12, round-off).
    #[test]
    fn val_eq_5_27_exact_target_hit_gives_zero_c_e() {
        let spec = ObjectiveSpec::acceleration();
        let r = evaluate_track(
            vec![
                pt(0.0, 350.0, 220.0, 25.0, 1e4, 1e5, 0.5, 135_563.0),
                pt(100.0, 48_000.0, 7_000.0, 0.1, 5e4, 7e6, 0.5, 71_000.0),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(r.c_E.abs() < 1e-12, "{}", r.c_E);
        assert_eq!(r.p_Emon, 0.0);
        assert_eq!(r.p_nf, 0.0);
        assert!(r.p_fm.abs() < 1e-12);
        assert!(r.constraints_satisfied());
        assert_eq!(r.f2, 0.0);
        // Eq 5.28: (135,563 - 71,000) / 136,079.
        assert!(close(r.c_fm, 64_563.0 / 136_079.0, 1e-12));
    }

    /// Eq 5.30: q rises linearly 0 -> 2 q_c over 100 s then the flight ends at 200 s with q = 0.
    /// Max term (2 q_c - q_c) / q_c = 1; excess integral = two triangles of base 50 s, height q_c:
    /// 50 q_c; normalised by t_f q_c = 200 q_c: 0.25. p_q = 1.25 (tolerance 1e-12).
    #[test]
    fn val_eq_5_30_known_violation() {
        let spec = ObjectiveSpec::acceleration();
        let qc = spec.limits.q_max_pa;
        let r = evaluate_track(
            vec![
                pt(0.0, 1000.0, 300.0, 10.0, 0.0, 0.0, 0.0, 1e5),
                pt(100.0, 2000.0, 400.0, 9.0, 2.0 * qc, 0.0, 0.0, 1e5),
                pt(200.0, 3000.0, 500.0, 8.0, 0.0, 0.0, 0.0, 1e5),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(close(r.p_q, 1.25, 1e-12), "{}", r.p_q);
        assert_eq!(r.p_qdot, 0.0);
        assert!(close(r.viol_q, 1.0, 1e-12));
        assert!(close(r.max_q_pa, 2.0 * qc, 1e-12));
        // Above the limit from t = 50 s to t = 150 s.
        assert!(close(r.t_viol_q_s, 100.0, 1e-12), "{}", r.t_viol_q_s);
        assert_eq!(r.t_viol_qdot_s, 0.0);
        // Eq 5.32 for n_a = 1.5 g constant over the whole 10 s flight: 0.5 + 0.5 * 10 / 10 = 1.0.
        let r = evaluate_track(
            vec![
                pt(0.0, 1000.0, 300.0, 10.0, 0.0, 0.0, 1.5, 1e5),
                pt(10.0, 1100.0, 310.0, 9.0, 0.0, 0.0, 1.5, 1e5),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(close(r.p_na, 1.0, 1e-12), "{}", r.p_na);
        assert!(close(r.t_viol_na_s, 10.0, 1e-12));
        // Eq 5.31: Qdot = 8.8 MW/m^2 constant: 0.1 + 0.1 = 0.2; c_Q (Eq 5.29) = 8.8 / 8 = 1.1.
        let r = evaluate_track(
            vec![
                pt(0.0, 1000.0, 300.0, 10.0, 0.0, 8.8e6, 0.0, 1e5),
                pt(10.0, 1100.0, 310.0, 9.0, 0.0, 8.8e6, 0.0, 1e5),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(close(r.p_qdot, 0.2, 1e-12), "{}", r.p_qdot);
        assert!(close(r.c_Q, 1.1, 1e-12), "{}", r.c_Q);
        assert!(close(r.f2, 0.2 + r.p_nf, 1e-12));
    }

    /// Eq 5.34 and 5.35 and 5.36–5.38 on hand-made tracks.
    #[test]
    fn val_eq_5_34_to_5_38_trajectory_penalties() {
        let spec = ObjectiveSpec::acceleration();
        let ef = spec.e_final_j_kg();
        // Energy goes up, down by 100 m of altitude, up again: p_Emon = g0 * 100 / E_final.
        let r = evaluate_track(
            vec![
                pt(0.0, 1000.0, 300.0, 5.0, 0.0, 0.0, 0.0, 1e5),
                pt(1.0, 1200.0, 300.0, 5.0, 0.0, 0.0, 0.0, 1e5),
                pt(2.0, 1100.0, 300.0, 5.0, 0.0, 0.0, 0.0, 1e5),
                pt(3.0, 1300.0, 300.0, 5.0, 0.0, 0.0, 0.0, 1e5),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(close(r.p_Emon, G0_M_S2 * 100.0 / ef, 1e-9), "{}", r.p_Emon);
        assert!(close(r.f1, r.c_E + r.p_Emon, 1e-15));
        // No-flight: final E_hat = 0.05 -> 1000 * 0.05^2 = 2.5 (Eq 5.35).
        let v = (2.0 * 0.05 * ef).sqrt();
        let r = evaluate_track(
            vec![
                pt(0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 0.0, 1e5),
                pt(1.0, 0.0, v, 0.0, 0.0, 0.0, 0.0, 1e5),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(close(r.e_hat_f, 0.05, 1e-12));
        assert!(close(r.p_nf, 2.5, 1e-9), "{}", r.p_nf);
        // gamma: +1 deg -> -1 deg over 2 s (linear) then back to +1 deg at 4 s.
        // Negative part: two triangles of base 1 s, height 1 deg: 1 deg*s. Rate term: rise of 2 deg.
        // p_gamma = (1 + 2) deg / (2 pi) in radians.
        let r = evaluate_track(
            vec![
                pt(0.0, 1000.0, 300.0, 1.0, 0.0, 0.0, 0.0, 1e5),
                pt(2.0, 1100.0, 310.0, -1.0, 0.0, 0.0, 0.0, 1e5),
                pt(4.0, 1200.0, 320.0, 1.0, 0.0, 0.0, 0.0, 1e5),
            ],
            &spec,
            TrackExtras::default(),
        );
        let expect = 3.0f64.to_radians() / (2.0 * PI);
        assert!(close(r.p_gamma, expect, 1e-12), "{} vs {expect}", r.p_gamma);
        let mut s2 = spec.clone();
        s2.gamma_rate_penalty = false;
        let r2 = evaluate_track(
            vec![
                pt(0.0, 1000.0, 300.0, 1.0, 0.0, 0.0, 0.0, 1e5),
                pt(2.0, 1100.0, 310.0, -1.0, 0.0, 0.0, 0.0, 1e5),
                pt(4.0, 1200.0, 320.0, 1.0, 0.0, 0.0, 0.0, 1e5),
            ],
            &s2,
            TrackExtras::default(),
        );
        assert!(close(r2.p_gamma, 1.0f64.to_radians() / (2.0 * PI), 1e-12));
    }

    /// Eq 5.39–5.42 and 7.1, 7.2 by hand.
    #[test]
    fn val_eq_5_41_fuel_mass_penalty_and_f6_f7() {
        let mut spec = ObjectiveSpec::acceleration();
        spec.gamma_obj_rad = 25f64.to_radians();
        // Final state at the objective altitude 48 km with 6,900 m/s: V_eff = 6,900, dV = 100 m/s.
        let r = evaluate_track(
            vec![
                pt(0.0, 350.0, 220.0, 25.0, 0.0, 0.0, 0.0, 135_563.0),
                pt(10.0, 48_000.0, 6_900.0, 20.0, 0.0, 0.0, 0.0, 72_000.0),
            ],
            &spec,
            TrackExtras::default(),
        );
        let m_pen = 72_000.0 * (1.0 - (-100.0f64 / (9.80665 * 465.0)).exp());
        assert!(close(r.p_fm, m_pen / 136_079.0, 1e-9), "{}", r.p_fm);
        assert!(close(r.f4, r.c_fm + r.p_fm, 1e-15));
        assert!(close(r.f6, 0.2, 1e-12), "{}", r.f6);
        assert!(r.f7.abs() < 1e-15);
        assert!(close(r.f5, r.c_Q + r.c_E, 1e-15));
        // f7 for a final altitude 10 % short.
        let r = evaluate_track(
            vec![
                pt(0.0, 350.0, 220.0, 25.0, 0.0, 0.0, 0.0, 135_563.0),
                pt(10.0, 43_200.0, 7_000.0, 20.0, 0.0, 0.0, 0.0, 72_000.0),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(close(r.f7, 0.1, 1e-12));
        // Below the objective altitude's potential energy the missing dV stays finite and large.
        let dv = missing_delta_v_m_s(0.0, 100.0, 48_000.0, 7_000.0);
        assert!(dv > 7_000.0 && dv.is_finite());
        assert!(missing_delta_v_m_s(48_000.0, 7_100.0, 48_000.0, 7_000.0) == 0.0);
    }

    /// Eq 3.11–3.14 by hand: at 408 km horizontal with V = V_c - 100 m/s and m_f = 60,000 kg,
    /// dV = 100 m/s, m_circ = 60,000 (1 - exp(-100 / (9.80665 * 465))) = 1,301.44 kg,
    /// payload = 60,000 - 1,301.44 - 58,968 = -269.44 kg (tolerance 0.01 kg).
    #[test]
    fn val_eq_3_11_to_3_14_payload_hand_calculation() {
        let vc = relative_circular_speed_m_s(408_000.0);
        // MODEL.md: about 7,169 m/s at 408 km.
        assert!((vc - 7_169.0).abs() < 2.0, "{vc}");
        let dv = circularisation_delta_v_m_s(408_000.0, vc - 100.0, 0.0, 408_000.0);
        assert!((dv - 100.0).abs() < 1e-9);
        let c: f64 = 9.80665 * 465.0;
        let m_circ = 60_000.0 * (1.0 - (-100.0 / c).exp());
        assert!((m_circ - 1_301.44).abs() < 0.01, "{m_circ}");
        let pl = payload_kg(60_000.0, dv, 58_968.0, 465.0);
        assert!((pl - (60_000.0 - m_circ - 58_968.0)).abs() < 1e-9);
        assert!((pl + 269.44).abs() < 0.01, "{pl}");
        // Eq 3.12 form: m0 - m_dry - (m_cons + m_circ) with m0 = 136,079 kg.
        let m_cons = 136_079.0 - 60_000.0;
        assert!((pl - (136_079.0 - 58_968.0 - (m_cons + m_circ))).abs() < 1e-9);
        // A flight-path angle adds the radial component: gamma 2.5 deg at V = V_c.
        let dv = circularisation_delta_v_m_s(408_000.0, vc, 2.5f64.to_radians(), 408_000.0);
        let g = 2.5f64.to_radians();
        let expect = ((vc - vc * g.cos()).powi(2) + (vc * g.sin()).powi(2)).sqrt();
        assert!((dv - expect).abs() < 1e-9);
        assert!((dv - 312.8).abs() < 0.5, "{dv}"); // 2 V sin(gamma/2)

        // Hohmann from an apex at 148 km (horizontal) to 408 km, by hand:
        // r1 = 6,526,137 m, r2 = 6,786,137 m; v_p = sqrt(mu (2/r1 - 2/(r1 + r2))) = 7,891.2 m/s,
        // v_a = v_p r1 / r2 = 7,588.8 m/s, v_c = sqrt(mu / r2) = 7,664.0 m/s. With a relative
        // speed of 6,874.5 m/s the inertial speed is 6,874.5 + omega r1 = 7,350.4 m/s:
        // dV = (7,891.2 - 7,350.4) + (7,664.0 - 7,588.8) = 616.0 m/s (tolerance 0.5 m/s).
        let (r1, r2) = (6_378_137.0 + 148_000.0, 6_378_137.0 + 408_000.0);
        let mu = 3.986004418e14f64;
        let vp = (mu * (2.0 / r1 - 2.0 / (r1 + r2))).sqrt();
        assert!((vp - 7_891.2).abs() < 0.1, "{vp}");
        let dv = circularisation_delta_v_m_s(148_000.0, 6_874.5, 0.0, 408_000.0);
        assert!((dv - 616.0).abs() < 0.1, "{dv}");
        // Flying exactly the periapsis speed needs only the apoapsis burn.
        let v_rel = vp - 7.292115e-5 * r1;
        let dv = circularisation_delta_v_m_s(148_000.0, v_rel, 0.0, 408_000.0);
        let va = vp * r1 / r2;
        assert!((dv - ((mu / r2).sqrt() - va)).abs() < 1e-6, "{dv}");
    }

    /// Section 7.1 "Objective interpretation and sensitivity" (L2626): at h = 48 km, V = 7,000 m/s
    /// an offset of 1 m gives f1 of about 4e-7 and 1 m/s about 3e-4 (one printed digit: tolerance
    /// half a unit of it); f4 = 0.5666 means all fuel used (m_f = m_dry from the take-off mass;
    /// 4 digits, truncated).
    #[test]
    fn val_section_7_1_objective_sensitivities() {
        let spec = ObjectiveSpec::acceleration();
        let f1 = |h: f64, v: f64| {
            evaluate_track(
                vec![
                    pt(0.0, 350.0, 220.0, 25.0, 0.0, 0.0, 0.0, 1e5),
                    pt(1.0, h, v, 0.0, 0.0, 0.0, 0.0, 1e5),
                ],
                &spec,
                TrackExtras::default(),
            )
            .f1
        };
        let dh = f1(47_999.0, 7_000.0);
        let dv = f1(48_000.0, 6_999.0);
        assert!((dh - 4e-7).abs() < 0.5e-7, "{dh}");
        assert!((dv - 3e-4).abs() < 0.5e-4, "{dv}");
        let mut mission = spec.clone();
        mission.h_obj_m = 408_000.0;
        let r = evaluate_track(
            vec![
                pt(0.0, 0.0, 170.0, 0.1, 0.0, 0.0, 0.0, M0_TAKEOFF_KG),
                pt(1.0, 408_000.0, 7_000.0, 0.0, 0.0, 0.0, 0.0, M_DRY_KG),
            ],
            &mission,
            TrackExtras::default(),
        );
        // 77,111 / 136,079 = 0.566663: the thesis truncates to 0.5666.
        assert!((0.0..1e-4).contains(&(r.c_fm - 0.5666)), "{}", r.c_fm);
    }

    #[test]
    fn diverged_track_gives_finite_components() {
        let spec = ObjectiveSpec::acceleration();
        let r = evaluate_track(
            vec![
                pt(0.0, 350.0, 220.0, 25.0, 1e4, 1e5, 0.5, 135_563.0),
                pt(0.2, f64::NAN, f64::INFINITY, 25.0, 1e4, 1e5, 0.5, 135_563.0),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(r.to_vec().iter().all(|v| v.is_finite()));
        let r = evaluate_track(Vec::new(), &spec, TrackExtras::default());
        assert!(r.to_vec().iter().all(|v| v.is_finite()));
        assert_eq!(r.c_E, 1.0);
        assert!(r.f2 >= 10.0 - 1e-9); // 1000 * 0.1^2
                                      // Huge but finite values stay finite.
        let r = evaluate_track(
            vec![
                pt(0.0, 350.0, 220.0, 25.0, 1e300, 1e300, 1e300, 135_563.0),
                pt(1e-300, 350.0, 1e200, 25.0, 1e300, 1e300, 1e300, 1.0),
            ],
            &spec,
            TrackExtras::default(),
        );
        assert!(r.to_vec().iter().all(|v| v.is_finite()), "{r:?}");
        assert!(r.to_vec().iter().all(|v| v.abs() <= PENALTY_CAP), "{r:?}");
        assert_eq!(r.p_q, PENALTY_CAP);
    }

    #[test]
    fn expressions_parse_and_compose() {
        let raw: Vec<f64> = (0..RAW_NAMES.len()).map(|i| i as f64).collect();
        let i = |n: &str| raw_index(n).unwrap() as f64;
        assert_eq!(ObjectiveExpr::parse("f1").unwrap().compose(&raw), i("f1"));
        assert_eq!(
            ObjectiveExpr::parse("f4+f5").unwrap().compose(&raw),
            i("f4") + i("f5")
        );
        assert_eq!(
            ObjectiveExpr::parse(" p_q + p_qdot + p_na + p_nf ")
                .unwrap()
                .compose(&raw),
            i("p_q") + i("p_qdot") + i("p_na") + i("p_nf")
        );
        assert_eq!(
            ObjectiveExpr::parse("-2*f1 + 1e-3*c_E - 0.5*f7")
                .unwrap()
                .compose(&raw),
            -2.0 * i("f1") + 1e-3 * i("c_E") - 0.5 * i("f7")
        );
        let e = ObjectiveExpr::parse("f1+f8").unwrap_err();
        assert!(matches!(&e, ObjectiveError::UnknownName { name, .. } if name == "f8"));
        assert!(e.to_string().contains("f8"));
        assert!(ObjectiveExpr::parse("").is_err());
        assert!(ObjectiveExpr::parse("f1++f2").is_err());
        assert!(ObjectiveExpr::parse("x*f1").is_err());
        // Non-finite or missing raw values never leak.
        let mut bad = raw.clone();
        bad[raw_index("f1").unwrap()] = f64::NAN;
        assert_eq!(
            ObjectiveExpr::parse("f1").unwrap().compose(&bad),
            PENALTY_CAP
        );
        assert_eq!(
            ObjectiveExpr::parse("f7").unwrap().compose(&[]),
            PENALTY_CAP
        );
        // Another name list (a benchmark problem's objectives), owned or borrowed names.
        let names: Vec<String> = ["f1", "f2", "f3"].iter().map(|s| s.to_string()).collect();
        let e = ObjectiveExpr::parse_with("f3 - 2*f1", &names).unwrap();
        assert_eq!(e.terms(), &[(1.0, 2), (-2.0, 0)]);
        assert_eq!(e.compose(&[1.0, 10.0, 100.0]), 98.0);
        let e = ObjectiveExpr::parse_with("f1+c_E", &["f1", "f2"]).unwrap_err();
        assert!(matches!(&e, ObjectiveError::UnknownName { name, known, .. }
            if name == "c_E" && known == "f1, f2"));
        let set = ObjectiveSet::parse(&["f1", "f2", "f4"]).unwrap();
        assert_eq!(set.compose(&raw), vec![i("f1"), i("f2"), i("f4")]);
        assert!(ObjectiveSet::parse::<&str>(&[]).is_err());
        let j = serde_json::to_string(&set).unwrap();
        assert_eq!(j, r#"["f1","f2","f4"]"#);
        let back: ObjectiveSet = serde_json::from_str(&j).unwrap();
        assert_eq!(back, set);
        assert!(serde_json::from_str::<ObjectiveSet>(r#"["f9"]"#).is_err());
    }

    /// The f's of Table 7.1 equal their component sums on a real-looking track.
    #[test]
    fn val_table_7_1_f_composition() {
        let spec = ObjectiveSpec::acceleration();
        let r = evaluate_track(
            vec![
                pt(0.0, 350.0, 220.0, 25.0, 9e4, 1e5, 1.2, 135_563.0),
                pt(50.0, 20_000.0, 2_000.0, 3.0, 9.9e4, 1e6, 1.1, 120_000.0),
                pt(100.0, 40_000.0, 6_000.0, 4.0, 5e4, 8.5e6, 0.5, 80_000.0),
            ],
            &spec,
            TrackExtras::default(),
        );
        let raw = r.to_vec();
        let c = |e: &str| ObjectiveExpr::parse(e).unwrap().compose(&raw);
        assert!(close(r.f1, c("c_E+p_Emon"), 1e-15));
        assert!(close(r.f2, c("p_q+p_qdot+p_na+p_nf+p_trim"), 1e-15));
        assert!(close(r.f3, c("p_gamma"), 1e-15));
        assert!(close(r.f4, c("c_fm+p_fm"), 1e-15));
        assert!(close(r.f5, c("c_Q+c_E"), 1e-15));
        assert!(r.p_q > 0.0 && r.p_qdot > 0.0 && r.p_na > 0.0);
        assert_eq!(r.p_trim, 0.0);
    }

    /// p_trim by hand (definition in the module docs, the thesis's trim requirement of section
    /// 3.3 "zero moment at every step" as a penalty shaped like Eq 5.30 with limit 0): residual
    /// moments 0, 0.5 MN m, 0.5 MN m, 0 at t = 0, 10, 20, 30 s; the integral of |M| by the
    /// trapezoid rule is 2.5 + 5 + 2.5 = 10 MN m s, so p_trim = 0.5 + 10 / (30 x 1) = 0.8333.
    /// Exact to rounding (1e-12).
    #[test]
    fn val_p_trim_hand_calculation_and_trimmed_flight_is_free() {
        let spec = ObjectiveSpec::acceleration();
        let mk = |t: f64, m: f64| TrackPoint {
            residual_moment_nm: m,
            ..pt(t, 1_000.0 + t, 300.0 + t, 5.0, 1e4, 1e5, 0.5, 130_000.0 - t)
        };
        let pts = vec![
            mk(0.0, 0.0),
            mk(10.0, -0.5e6),
            mk(20.0, 0.5e6),
            mk(30.0, 0.0),
        ];
        let r = evaluate_track(pts.clone(), &spec, TrackExtras::default());
        assert!(close(r.p_trim, 0.5 + 10.0 / 30.0, 1e-12), "{}", r.p_trim);
        assert!(close(r.max_m_res_nm, 0.5e6, 1e-12));
        assert!(close(
            r.f2,
            r.p_q + r.p_qdot + r.p_na + r.p_nf + r.p_trim,
            1e-15
        ));
        assert!(!r.constraints_satisfied());
        // Within the 1 N m tolerance: free, and the constraints hold.
        let trimmed: Vec<TrackPoint> = pts
            .iter()
            .map(|p| TrackPoint {
                residual_moment_nm: 0.9 * p.residual_moment_nm.signum(),
                ..*p
            })
            .collect();
        let r = evaluate_track(trimmed, &spec, TrackExtras::default());
        assert_eq!(r.p_trim, 0.0);
        assert!(r.constraints_satisfied());
        // Just above it: a penalty, however small.
        let barely: Vec<TrackPoint> = pts
            .iter()
            .map(|p| TrackPoint {
                residual_moment_nm: 1.5 * p.residual_moment_nm.signum(),
                ..*p
            })
            .collect();
        let r = evaluate_track(barely, &spec, TrackExtras::default());
        assert!(r.p_trim > 0.0 && r.p_trim < 1e-5);
        assert!(!r.constraints_satisfied());
    }

    /// The trim slew tolerance by hand. Residual moments every 0.1 s at 122,000 kg (I_yy =
    /// -1.69e6 + 219.74 m - 8.03e-4 m^2 = 13,166,428 kg m^2, mass_properties.json): a slew of
    /// 0.044 MN m from t = 0.1 to 0.4 s (0 at 0 and 0.5 s) and a saturation of 0.3 MN m from
    /// 10.1 to 12.0 s (0 at 10.0 and 12.1 s), flight to 20 s. The trapezoid double integral of
    /// the slew is 0.1 s^2 x M / I = 3.3418e-4 rad = 0.01915 deg, of the saturation about
    /// 2.6 deg. With a 0.1 deg tolerance only the saturation counts: p_trim = 0.3 + (0.3 MN m x
    /// 2 s) / (20 s x 1 MN m) = 0.33; without one (or at 0.01 deg) both count: 0.3 + (0.6 +
    /// 0.0176) / 20 = 0.33088. The slew alone is free at 0.1 deg (constraints hold) and not at
    /// 0.01 deg; a slew still open when the flight ends is judged the same way. Exact to
    /// rounding (1e-12); the attitude formula against M t^2 / (2 I).
    #[test]
    fn val_trim_slew_tolerance_hand_calculation() {
        let iyy = crate::vehicle::mass::iyy_kg_m2(122_000.0);
        assert!(close(iyy, 13_166_428.0, 1e-12), "{iyy}");
        let mk = |k: usize, m: f64| TrackPoint {
            residual_moment_nm: m,
            ..pt(
                k as f64 * 0.1,
                30_000.0,
                1_000.0,
                5.0,
                1e4,
                1e5,
                0.5,
                122_000.0,
            )
        };
        let track = |slew: bool, sat: bool, end: usize| -> Vec<TrackPoint> {
            (0..=end)
                .map(|k| {
                    let m = if slew && (1..=4).contains(&k) {
                        0.044e6
                    } else if sat && (101..=120).contains(&k) {
                        -0.3e6
                    } else {
                        0.0
                    };
                    mk(k, m)
                })
                .collect()
        };
        let with = |deg: Option<f64>| {
            let mut s = ObjectiveSpec::acceleration();
            s.trim_slew_attitude_rad = deg.map(f64::to_radians);
            s
        };
        let p = |pts: Vec<TrackPoint>, deg: Option<f64>| {
            evaluate_track(pts, &with(deg), TrackExtras::default())
        };
        let both = track(true, true, 200);
        assert!(close(p(both.clone(), Some(0.1)).p_trim, 0.33, 1e-12));
        let strict = 0.3 + (0.6e6 + 0.0176e6) / 20.0e6;
        assert!(close(p(both.clone(), None).p_trim, strict, 1e-12));
        assert!(close(p(both.clone(), Some(0.01)).p_trim, strict, 1e-12));
        // The raw report keeps the slew: the largest residual is the saturation's either way.
        assert!(close(p(both, Some(0.1)).max_m_res_nm, 0.3e6, 1e-12));
        let slew = track(true, false, 200);
        let r = p(slew.clone(), Some(0.1));
        assert_eq!(r.p_trim, 0.0);
        assert!(r.constraints_satisfied());
        assert!(p(slew.clone(), Some(0.01)).p_trim > 0.0);
        assert!(p(slew, None).p_trim > 0.0);
        // Ending inside the slew (t = 0.3 s): judged at the end, tolerated at 0.1 deg.
        assert_eq!(p(track(true, false, 3), Some(0.1)).p_trim, 0.0);
        assert!(p(track(true, false, 3), None).p_trim > 0.0);
        // The double integral's value: 0.1 s^2 x M / I by the trapezoid rule, against the
        // closed form of a constant moment held 0.4 s, M t^2 / (2 I) = 0.08 s^2 x M / I.
        let att = 0.1 * 0.044e6 / iyy;
        assert!(att.to_degrees() > 0.0191 && att.to_degrees() < 0.0192);
        let ivs = untrimmed_intervals(track(true, true, 200));
        assert_eq!(ivs.len(), 2);
        assert!(close(ivs[0].attitude, att, 1e-12), "{}", ivs[0].attitude);
        assert!(close(ivs[0].start_s, 0.0, 1e-12) && close(ivs[0].end_s, 0.5, 1e-12));
        assert!(close(ivs[0].integral_nm_s, 0.0176e6, 1e-12));
        assert!(close(ivs[1].max_nm, 0.3e6, 1e-12));
        assert!(ivs[1].attitude.to_degrees() > 2.0 && ivs[1].attitude.to_degrees() < 3.0);
        assert!(close(
            slew_attitude_rad(0.044e6, 0.4, iyy),
            0.08 * 0.044e6 / iyy,
            1e-12
        ));
    }
}
