//! The ascent optimisation problems: the three flight phases of thesis section 7.7 (take-off,
//! atmospheric acceleration, pull-up; Tables 7.11–7.16) and the whole mission (the three phases
//! chained, decision vector = concatenation), each an [`AscentProblem`] implementing
//! [`crate::Problem`].
//!
//! A problem is configured by an [`AscentConfig`] (serde, unknown fields refused) whose defaults
//! are the thesis standard problem of section 7.1 (acceleration phase, alpha-phi, 8 nodes,
//! alpha in [0, 3.5] deg, phi in [0.4, 1.0], initial alpha 5 deg / phi 1). Phase-dependent
//! settings left out of the configuration take the phase's thesis values.
//!
//! Pure: no I/O. Never panics on bad input: a bad configuration is an [`AscentError`], a bad
//! decision vector an [`EvalError`]; objectives are always finite.

use crate::dynamics::{self, SphericalState, State};
use crate::env::constants::{G0_M_S2, M0_TAKEOFF_KG, M_DRY_KG, ROCKET_ISP_S};
use crate::env::relative_circular_speed_m_s;
use crate::guidance::closed_loop::TrimLimiter;
use crate::guidance::{
    self, ControlParam, Guidance, GuidanceCommand, GuidanceInput, GuidanceMode, MissionEvent,
    MissionGuidance, MissionLeg, NodeGuidance, NodeLayout, NodeValues, ParameterSet, Steering,
    ThrottleLimits, ThrustDirection, ThrustMagnitude,
};
use crate::objectives::{
    evaluate_track, ConstraintLimits, ObjectiveError, ObjectiveSet, ObjectiveSpec, RawObjectives,
    TrackAccumulator, TrackExtras, TrackPoint, RAW_NAMES,
};
use crate::phase::Phase;
use crate::problem::{Bounds, EvalError, Problem};
use crate::propagation::{
    specific_energy_j_kg, AdaptiveConfig, Integrator, PropagationConfig, RecordMode, Sample,
    Simulator, StopConditions, StopReason, Trajectory,
};
use crate::vehicle::{AeroOptions, TvcMode};
use crate::vehicle::{ALPHA_MAX_DEG, ELEVON_MAX_DEG};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Configuration errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AscentError {
    #[error("unknown phase `{0}` (expected take-off, acceleration, pull-up or mission)")]
    UnknownPhase(String),
    #[error("{context}: {source}")]
    Guidance {
        context: String,
        source: guidance::GuidanceError,
    },
    #[error(transparent)]
    Objective(#[from] ObjectiveError),
    #[error("invalid configuration: {0}")]
    Invalid(String),
}

impl From<AscentError> for EvalError {
    fn from(e: AscentError) -> Self {
        EvalError::InvalidConfig(e.to_string())
    }
}

/// Name of a phase as used in configurations and on the command line.
pub fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::TakeOff => "take-off",
        Phase::Acceleration => "acceleration",
        Phase::PullUp => "pull-up",
        Phase::Mission => "mission",
    }
}

/// Parses `take-off`, `acceleration`, `pull-up` or `mission` (also with `_`).
pub fn parse_phase(s: &str) -> Result<Phase, AscentError> {
    match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
        "take-off" | "takeoff" => Ok(Phase::TakeOff),
        "acceleration" | "atmospheric-acceleration" => Ok(Phase::Acceleration),
        "pull-up" | "pullup" => Ok(Phase::PullUp),
        "mission" => Ok(Phase::Mission),
        _ => Err(AscentError::UnknownPhase(s.to_string())),
    }
}

/// Domains of the node parameters. Angles in degrees here; the decision vector holds radians.
/// Absent entries take the phase's thesis values (Tables 7.4, 7.11, 7.12, 7.16); `e_hat`
/// defaults to `[E_hat_0, 1]` with E_hat_0 the normalised energy of the phase's initial state.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlBounds {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_hat: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_deg: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub throttle_factor: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eps_t_deg: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ftvc: Option<[f64; 2]>,
    /// Commanded flight-path angle nodes of the `gamma-*` sets, deg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_deg: Option<[f64; 2]>,
    /// Commanded flight-path angle rate nodes of the `gammadot-*` sets, deg/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_dot_deg_s: Option<[f64; 2]>,
}

impl ControlBounds {
    /// Field-wise `self` or else `other`.
    fn or(&self, other: &ControlBounds) -> ControlBounds {
        ControlBounds {
            e_hat: self.e_hat.or(other.e_hat),
            alpha_deg: self.alpha_deg.or(other.alpha_deg),
            phi: self.phi.or(other.phi),
            throttle_factor: self.throttle_factor.or(other.throttle_factor),
            eps_t_deg: self.eps_t_deg.or(other.eps_t_deg),
            ftvc: self.ftvc.or(other.ftvc),
            gamma_deg: self.gamma_deg.or(other.gamma_deg),
            gamma_dot_deg_s: self.gamma_dot_deg_s.or(other.gamma_dot_deg_s),
        }
    }
}

/// Values of the fixed first node (the initial controls). Absent = phase default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialControls {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_deg: Option<f64>,
    /// phi (or F_T for the throttle-factor sets).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnitude: Option<f64>,
    /// eps_T in degrees, or F_TVC.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<f64>,
    /// gamma_c of the fixed first node (`gamma-*` sets), deg. Absent = the initial state's
    /// flight-path angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_deg: Option<f64>,
    /// gamma_dot_c of the fixed first node (`gammadot-*` sets), deg/s. Absent = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_dot_deg_s: Option<f64>,
}

impl InitialControls {
    /// Field-wise `self` or else `other`.
    fn or(&self, other: &InitialControls) -> InitialControls {
        InitialControls {
            alpha_deg: self.alpha_deg.or(other.alpha_deg),
            magnitude: self.magnitude.or(other.magnitude),
            direction: self.direction.or(other.direction),
            gamma_deg: self.gamma_deg.or(other.gamma_deg),
            gamma_dot_deg_s: self.gamma_dot_deg_s.or(other.gamma_dot_deg_s),
        }
    }
}

/// Initial state of a phase (equator, heading east).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    pub alt_m: f64,
    pub vel_m_s: f64,
    pub gamma_deg: f64,
    pub mass_kg: f64,
}

/// Objective state of a phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetState {
    pub alt_m: f64,
    pub vel_m_s: f64,
    /// Objective flight-path angle of f6 (Eq 7.1).
    #[serde(default)]
    pub gamma_deg: f64,
}

/// Propagation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PropagationSettings {
    pub guidance_dt_s: f64,
    pub integration_dt_s: f64,
    /// Per-phase time limit, s.
    pub max_time_s: f64,
    pub j2: bool,
    /// `hold` (default; the thesis's zero-order hold per guidance step) or `continuous` (the
    /// guidance and the trim at every integrator stage; `guidance_dt_s` is not used).
    #[serde(skip_serializing_if = "is_hold")]
    pub guidance_mode: GuidanceMode,
    /// `rk4` (default; fixed steps of `integration_dt_s`) or `adaptive` (Dormand-Prince 5(4)
    /// with error control; continuous mode only).
    #[serde(skip_serializing_if = "is_rk4")]
    pub integrator: Integrator,
    /// Settings of the adaptive integrator (tolerance, max_step_s, sample_dt_s).
    #[serde(skip_serializing_if = "is_default_adaptive")]
    pub adaptive: AdaptiveConfig,
}

fn is_hold(m: &GuidanceMode) -> bool {
    *m == GuidanceMode::Hold
}

fn is_rk4(i: &Integrator) -> bool {
    *i == Integrator::Rk4
}

fn is_default_adaptive(a: &AdaptiveConfig) -> bool {
    *a == AdaptiveConfig::default()
}

impl Default for PropagationSettings {
    fn default() -> Self {
        Self {
            guidance_dt_s: 0.2,
            integration_dt_s: 0.2,
            max_time_s: 4_000.0,
            j2: true,
            guidance_mode: GuidanceMode::Hold,
            integrator: Integrator::Rk4,
            adaptive: AdaptiveConfig::default(),
        }
    }
}

/// The trim slew tolerance of [`AscentConfig::trim_slew_tolerance`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimSlewTolerance {
    /// Largest pitch attitude an untrimmed interval may turn the vehicle by, deg (0, 1].
    pub attitude_deg: f64,
}

/// Tolerances on the target state that `feasible` requires (fitness version 2). Absent = the
/// phase's default: take-off |h_f - 350 m| <= 17.5 m (5 %) and |gamma_f - 25 deg| <= 1 deg
/// (the velocity is the stop condition); acceleration |h_f - 48 km| <= 1,000 m (the velocity
/// is the stop condition); pull-up and mission: the 408 km altitude is reached (the stop
/// condition; no tolerance), and for the mission a payload >= 0 after the circularisation burn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeasibilitySettings {
    /// Largest |h_f - h_obj|, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alt_tol_m: Option<f64>,
    /// Largest |gamma_f - gamma_obj|, deg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_tol_deg: Option<f64>,
}

impl FeasibilitySettings {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// Small model perturbations (the verification re-flies results under them). Default: none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Perturbation {
    /// Factor on the atmospheric density (1.01 = +1 %).
    pub density_factor: f64,
    /// Thrust point moved aft by this, m (MODEL.md: 19.10 m aft of the reference centre).
    pub thrust_point_offset_m: f64,
    /// Factor on the start mass of the (first) phase.
    pub initial_mass_factor: f64,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self {
            density_factor: 1.0,
            thrust_point_offset_m: 0.0,
            initial_mass_factor: 1.0,
        }
    }
}

impl Perturbation {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// Target tolerances of one leg (resolved [`FeasibilitySettings`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct TargetTolerance {
    alt_m: Option<f64>,
    gamma_rad: Option<f64>,
}

fn default_tolerance(phase: Phase) -> TargetTolerance {
    match phase {
        Phase::TakeOff => TargetTolerance {
            alt_m: Some(17.5),
            gamma_rad: Some(1f64.to_radians()),
        },
        Phase::Acceleration => TargetTolerance {
            alt_m: Some(1_000.0),
            gamma_rad: None,
        },
        Phase::PullUp | Phase::Mission => TargetTolerance::default(),
    }
}

/// The whole mission flown end to end (`[mission]` of a `phase = "mission"` configuration;
/// issue #24). The three legs (take-off, acceleration, pull-up) are one propagation with one
/// parameter set; leg k ends where the specific energy reaches its end energy, at its last node,
/// which the next leg shares (same values, zero slope on both sides); the pull-up's engine stops
/// once q falls below the cut-off, and the vehicle coasts to the orbit altitude. Two decision
/// variables follow the node blocks: the pull-up's start energy and the cut-off q.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MissionSettings {
    /// Bounds of the specific energy g0 h + V^2 / 2 at which the pull-up begins (the
    /// acceleration leg ends), MJ/kg. Default [20, 27.5] (48 km at 6,260-7,350 m/s; the
    /// thesis's pull-up starts at 48 km and 7,000 m/s, 24.97 MJ/kg).
    pub pull_up_energy_mj_kg: [f64; 2],
    /// Bounds of the dynamic pressure below which the engine stops for good in the pull-up,
    /// Pa. Default [500, 20,000] (MODEL.md's reference pull-up: 2,500 Pa).
    pub cutoff_q_pa: [f64; 2],
    /// Absent (default): a direct ascent, the coast must reach the orbit altitude, where one
    /// burn circularises. Given, m: the coast may also end at its apex at or above this
    /// altitude, from where a Hohmann-type transfer (two rocket burns: at the apex, and
    /// circularisation at the orbit altitude; [`crate::objectives::circularisation_delta_v_m_s`])
    /// reaches the orbit, as the chained reference does (apex 148.6 km). f7 then measures the
    /// apex's shortfall below this floor. 120 km (the entry-interface altitude, above which
    /// the coast's drag is negligible) is the example's value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transfer_min_apex_m: Option<f64>,
}

impl Default for MissionSettings {
    fn default() -> Self {
        Self {
            pull_up_energy_mj_kg: [20.0, 27.5],
            cutoff_q_pa: [500.0, 20_000.0],
            transfer_min_apex_m: None,
        }
    }
}

/// Per-phase overrides for the mission problem (`[take_off]`, `[acceleration]`, `[pull_up]`).
/// For the mission, the top-level settings apply to every phase and these tables override them
/// (field by field for `bounds` and `initial_controls`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhaseOverride {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parameter_set: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nodes: Option<usize>,
    pub bounds: ControlBounds,
    pub initial_controls: InitialControls,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixed_ftvc: Option<f64>,
}

/// Configuration of an ascent problem. `Default` is the thesis standard problem (section 7.1).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AscentConfig {
    /// take-off, acceleration, pull-up or mission.
    pub phase: String,
    /// Table 4.1 parameter set (`alpha-phi`, `alpha-law-ftvc`, ...). Absent = alpha-phi.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parameter_set: Option<String>,
    /// Total number of nodes including the fixed first one. Absent = phase default (take-off 4,
    /// acceleration 8, pull-up 6).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nodes: Option<usize>,
    pub bounds: ControlBounds,
    pub initial_controls: InitialControls,
    /// F_TVC held constant when the parameter set has no TVC parameter (TVC-S2 of Table 7.4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixed_ftvc: Option<f64>,
    /// Path constraints (section 5.3.3), also used by the throttle law unless `law_limits`
    /// is given.
    pub constraints: ConstraintLimits,
    /// The limits the throttle law (Eq 4.36-4.40) aims at, when they should differ from the
    /// path constraints that the penalties and `feasible` measure: e.g. 2 % below them, so that
    /// a law riding its limit keeps a margin to the constraint (docs/results/na-floor). Absent:
    /// `constraints`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub law_limits: Option<ConstraintLimits>,
    /// The trim-aware alpha limiter ([`crate::guidance::closed_loop::TrimLimiter`],
    /// `trim_limiter = { reserve_deg = 1.0 }`): every commanded alpha (closed-loop inversion
    /// or alpha node) is cut back to where the elevons trim it with `reserve_deg` of their
    /// authority to spare. Absent: off (the commands as before; untrimmed flight is then only
    /// measured, by p_trim and `feasible`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trim_limiter: Option<TrimLimiter>,
    /// The trim slew tolerance (`trim_slew_tolerance = { attitude_deg = 0.1 }`,
    /// [`TrimSlewTolerance`]): an untrimmed interval whose residual moment turns the vehicle by
    /// at most `attitude_deg` (from rest, on the pitch inertia of the current mass) counts as a
    /// slew of the rate-limited elevon between trim roots, not as untrimmed flight: it adds
    /// nothing to p_trim and does not make the flight infeasible (its time still shows in
    /// `t_untrimmed_s`). Absent: every untrimmed interval counts (zero moment at every step).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trim_slew_tolerance: Option<TrimSlewTolerance>,
    /// Objective expressions (see [`crate::objectives::RAW_NAMES`]). Absent = phase default
    /// (Tables 7.12, 7.14, 7.16).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objectives: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_state: Option<InitialState>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<TargetState>,
    pub aero: AeroOptions,
    pub propagation: PropagationSettings,
    /// Target tolerances of `feasible` (single phases; the mission needs the 408 km altitude).
    #[serde(skip_serializing_if = "FeasibilitySettings::is_default")]
    pub feasibility: FeasibilitySettings,
    /// Model perturbations (verification re-flights; none by default).
    #[serde(skip_serializing_if = "Perturbation::is_default")]
    pub perturbation: Perturbation,
    /// Mission only: fly the whole mission end to end (one propagation, shared boundary nodes,
    /// the pull-up's start energy and the engine cut-off as decision variables). Absent: the
    /// three phases chained with their fixed switching states.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mission: Option<MissionSettings>,
    /// Mission only: per-phase overrides.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub take_off: Option<PhaseOverride>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<PhaseOverride>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pull_up: Option<PhaseOverride>,
}

impl Default for AscentConfig {
    fn default() -> Self {
        Self {
            phase: "acceleration".into(),
            parameter_set: None,
            nodes: None,
            bounds: ControlBounds::default(),
            initial_controls: InitialControls::default(),
            fixed_ftvc: None,
            constraints: ConstraintLimits::default(),
            objectives: None,
            initial_state: None,
            target: None,
            aero: AeroOptions::default(),
            propagation: PropagationSettings::default(),
            feasibility: FeasibilitySettings::default(),
            perturbation: Perturbation::default(),
            mission: None,
            law_limits: None,
            trim_limiter: None,
            trim_slew_tolerance: None,
            take_off: None,
            acceleration: None,
            pull_up: None,
        }
    }
}

impl AscentConfig {
    /// The standard configuration of a phase.
    pub fn for_phase(phase: Phase) -> Self {
        Self {
            phase: phase_name(phase).into(),
            ..Self::default()
        }
    }

    /// Configuration from the coordinator's problem fields (`phase`, `parameter_set`, `nodes`
    /// (0 = phase default), constraint values by name `q_max_pa`, `qdot_max_w_m2`, `n_a_max_g`).
    pub fn from_spec(
        phase: &str,
        parameter_set: &str,
        nodes: usize,
        constraints: &BTreeMap<String, f64>,
    ) -> Result<Self, AscentError> {
        let mut c = Self {
            phase: phase.to_string(),
            ..Self::default()
        };
        if !parameter_set.trim().is_empty() {
            c.parameter_set = Some(parameter_set.to_string());
        }
        if nodes != 0 {
            c.nodes = Some(nodes);
        }
        for (k, &v) in constraints {
            match k.as_str() {
                "q_max_pa" => c.constraints.q_max_pa = v,
                "qdot_max_w_m2" => c.constraints.qdot_max_w_m2 = v,
                "n_a_max_g" => c.constraints.n_a_max_g = v,
                other => {
                    return Err(AscentError::Invalid(format!(
                        "unknown constraint `{other}` (expected q_max_pa, qdot_max_w_m2, n_a_max_g)"
                    )))
                }
            }
        }
        Ok(c)
    }
}

/// Thesis defaults of one flight phase.
struct PhaseDefaults {
    nodes: usize,
    alpha_deg: [f64; 2],
    phi: [f64; 2],
    alpha0_deg: f64,
    phi0: f64,
    state: InitialState,
    target: TargetState,
    objectives: &'static [&'static str],
}

const ISS_ALT_M: f64 = 408_000.0;

fn phase_defaults(p: Phase) -> PhaseDefaults {
    match p {
        // Table 7.12 (phi domain [0.5, 2.0] of Table 7.12; Table 7.11 prints [0.0, 2.0]).
        Phase::TakeOff => PhaseDefaults {
            nodes: 4,
            alpha_deg: [0.0, 12.0],
            phi: [0.5, 2.0],
            alpha0_deg: 12.0,
            phi0: 1.0,
            state: InitialState {
                alt_m: 0.0,
                vel_m_s: 170.0,
                gamma_deg: 0.1,
                mass_kg: M0_TAKEOFF_KG,
            },
            target: TargetState {
                alt_m: 350.0,
                vel_m_s: 220.0,
                gamma_deg: 25.0,
            },
            objectives: &["f1", "f2", "f4", "f6"],
        },
        // Section 7.1 standard problem / Table 7.14.
        Phase::Acceleration => PhaseDefaults {
            nodes: 8,
            alpha_deg: [0.0, 3.5],
            phi: [0.4, 1.0],
            alpha0_deg: 5.0,
            phi0: 1.0,
            state: InitialState {
                alt_m: 350.0,
                vel_m_s: 220.0,
                gamma_deg: 25.0,
                mass_kg: 135_563.0,
            },
            target: TargetState {
                alt_m: 48_000.0,
                vel_m_s: 7_000.0,
                gamma_deg: 0.0,
            },
            objectives: &["f1", "f2", "f4"],
        },
        // Table 7.16, with the relative circular velocity at 408 km (MODEL.md; the thesis used
        // the inertial 7,668 m/s by mistake).
        Phase::PullUp | Phase::Mission => PhaseDefaults {
            nodes: 6,
            alpha_deg: [0.0, 12.0],
            phi: [0.0, 2.0],
            alpha0_deg: 1.4,
            phi0: 1.0,
            state: InitialState {
                alt_m: 48_000.0,
                vel_m_s: 7_000.0,
                gamma_deg: 0.1,
                mass_kg: 71_525.0,
            },
            target: TargetState {
                alt_m: ISS_ALT_M,
                vel_m_s: relative_circular_speed_m_s(ISS_ALT_M),
                gamma_deg: 0.0,
            },
            objectives: &["f2", "f4", "f7"],
        },
    }
}

/// Objective spec of a phase's targets.
fn spec_for(phase: Phase, target: TargetState, limits: ConstraintLimits) -> ObjectiveSpec {
    ObjectiveSpec {
        h_obj_m: target.alt_m,
        v_obj_m_s: target.vel_m_s,
        gamma_obj_rad: target.gamma_deg.to_radians(),
        m0_norm_kg: M0_TAKEOFF_KG,
        m_dry_kg: M_DRY_KG,
        rocket_isp_s: ROCKET_ISP_S,
        // The pull-up's and the mission's target altitude is the orbit's (e.g. the 120 km
        // variant); the take-off and acceleration measure the payload to the ISS orbit.
        orbit_alt_m: match phase {
            Phase::PullUp | Phase::Mission => target.alt_m,
            Phase::TakeOff | Phase::Acceleration => ISS_ALT_M,
        },
        // Eq 5.37 is meant for the atmospheric acceleration phase only (section 5.3.4).
        gamma_rate_penalty: phase == Phase::Acceleration,
        limits,
        no_flight_e_hat: 0.1,
        no_flight_k: 1000.0,
        apex_floor_m: None,
        trim_slew_attitude_rad: None,
    }
}

/// One resolved flight phase of a problem.
#[derive(Debug, Clone)]
struct Leg {
    phase: Phase,
    layout: NodeLayout,
    /// Offset of this leg's block in the decision vector.
    offset: usize,
    alpha0_rad: f64,
    magnitude0: f64,
    direction0: f64,
    fixed_ftvc: Option<f64>,
    state: InitialState,
    target: TargetState,
    limits: ThrottleLimits,
    bounds_lower: Vec<f64>,
    bounds_upper: Vec<f64>,
    /// Target tolerances `feasible` requires at the end of this leg (none for the legs of the
    /// mission, which only have to reach their switching condition).
    tolerance: TargetTolerance,
    /// Closed-loop sets: the steering parameter of the fixed first node (gamma_c in rad or
    /// gamma_dot_c in rad/s; None = from the leg's start state) and the steering's alpha range
    /// (rad).
    steer0: Option<f64>,
    steer_alpha_rad: [f64; 2],
}

impl Leg {
    fn e_final(&self) -> f64 {
        G0_M_S2 * self.target.alt_m + 0.5 * self.target.vel_m_s * self.target.vel_m_s
    }

    /// Stop conditions: the phase's own ([`Phase::stop_conditions`]: target velocity for the
    /// take-off (with the runway model) and the acceleration, orbit altitude or gamma < 0 for the
    /// pull-up) with this leg's targets.
    fn stop(&self) -> StopConditions {
        let mut s = self.phase.stop_conditions();
        s.e_final_j_kg = self.e_final();
        match self.phase {
            Phase::TakeOff | Phase::Acceleration => {
                s.target_vel_m_s = Some(self.target.vel_m_s);
            }
            Phase::PullUp | Phase::Mission => {
                s.target_alt_m = Some(self.target.alt_m);
                s.stop_on_gamma_negative = true;
            }
        }
        s
    }

    fn success(&self, r: &StopReason) -> bool {
        match self.phase {
            Phase::TakeOff | Phase::Acceleration => {
                matches!(r, StopReason::TargetVelocity | StopReason::TargetEnergy)
            }
            Phase::PullUp | Phase::Mission => matches!(r, StopReason::TargetAltitude),
        }
    }

    /// Why the flown leg misses its target (empty when it reached it).
    fn target_misses(&self, traj: &Trajectory) -> Vec<String> {
        let mut why = Vec::new();
        if !self.success(&traj.stop_reason) {
            let s = &traj.final_sample;
            why.push(format!(
                "{}: stopped by {} at t {:.1} s, h {:.0} m, V {:.1} m/s, gamma {:.2} deg \
                 (target: {})",
                phase_name(self.phase),
                describe_stop(&traj.stop_reason),
                s.t_s,
                s.alt_m,
                s.vel_m_s,
                s.gamma_rad.to_degrees(),
                match self.phase {
                    Phase::TakeOff | Phase::Acceleration =>
                        format!("V = {:.0} m/s", self.target.vel_m_s),
                    Phase::PullUp | Phase::Mission => format!("h = {:.0} m", self.target.alt_m),
                }
            ));
            return why;
        }
        let s = &traj.final_sample;
        if let Some(tol) = self.tolerance.alt_m {
            let err = s.alt_m - self.target.alt_m;
            let within = err.abs() <= tol;
            if !within {
                why.push(format!(
                    "{}: final h {:.1} m, target {:.0} +- {} m",
                    phase_name(self.phase),
                    s.alt_m,
                    self.target.alt_m,
                    tol
                ));
            }
        }
        if let Some(tol) = self.tolerance.gamma_rad {
            let err = s.gamma_rad - self.target.gamma_deg.to_radians();
            let within = err.abs() <= tol + 1e-12;
            if !within {
                why.push(format!(
                    "{}: final gamma {:.2} deg, target {} +- {} deg",
                    phase_name(self.phase),
                    s.gamma_rad.to_degrees(),
                    self.target.gamma_deg,
                    tol.to_degrees()
                ));
            }
        }
        why
    }

    fn initial_state(&self) -> State {
        let sph = SphericalState {
            alt_m: self.state.alt_m,
            vel_m_s: self.state.vel_m_s,
            gamma_rad: self.state.gamma_deg.to_radians(),
            chi_rad: std::f64::consts::FRAC_PI_2,
            lon_rad: 0.0,
            lat_rad: 0.0,
        };
        dynamics::from_spherical(&sph, 0.0, self.state.mass_kg)
    }
}

/// Guidance wrapper that holds F_TVC constant (TVC-S2 of Table 7.4).
struct FixedFtvc<G: Guidance> {
    inner: G,
    fraction: f64,
}

impl<G: Guidance> Guidance for FixedFtvc<G> {
    fn command(&mut self, input: &GuidanceInput<'_>) -> GuidanceCommand {
        let mut c = self.inner.command(input);
        c.tvc = TvcMode::Ftvc {
            fraction: self.fraction,
        };
        c
    }
    fn initial_command(&self) -> GuidanceCommand {
        let mut c = self.inner.initial_command();
        c.tvc = TvcMode::Ftvc {
            fraction: self.fraction,
        };
        c
    }
    fn needs_angles(&self) -> bool {
        self.inner.needs_angles()
    }
    fn supports_continuous(&self) -> bool {
        self.inner.supports_continuous()
    }
    fn continuous_states(&self) -> usize {
        self.inner.continuous_states()
    }
    fn continuous_algebraic(&self) -> bool {
        self.inner.continuous_algebraic()
    }
    fn continuous_state_floors(&self, floors: &mut [f64]) {
        self.inner.continuous_state_floors(floors)
    }
    fn continuous_init(&mut self, input: &GuidanceInput<'_>, z: &mut [f64]) {
        self.inner.continuous_init(input, z)
    }
    fn continuous_step_start(&mut self, input: &GuidanceInput<'_>, z: &[f64]) {
        self.inner.continuous_step_start(input, z)
    }
    fn continuous_latch_event(&self, input: &GuidanceInput<'_>) -> Option<f64> {
        self.inner.continuous_latch_event(input)
    }
    fn command_continuous(
        &mut self,
        input: &GuidanceInput<'_>,
        z: &[f64],
        dz: &mut [f64],
    ) -> GuidanceCommand {
        let mut c = self.inner.command_continuous(input, z, dz);
        c.tvc = TvcMode::Ftvc {
            fraction: self.fraction,
        };
        c
    }
}

/// Result of one evaluation: raw components (indexed by [`RAW_NAMES`]), the composed
/// objectives, feasibility and why the (last) propagation stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    pub raw: Vec<f64>,
    pub objectives: Vec<f64>,
    /// The one definition of feasible (fitness version 2): the target state reached within
    /// the stated tolerances ([`FeasibilitySettings`]; the 408 km altitude for the pull-up and
    /// the mission), every path constraint held (q, Qdot, n_a) and trimmed flight throughout;
    /// for the mission also a payload >= 0 after the circularisation burn.
    pub feasible: bool,
    /// Why the evaluation is not feasible, one line per reason (empty when feasible).
    pub infeasible_reasons: Vec<String>,
    pub stop_reason: StopReason,
    /// Stop reason of every leg flown (one for a single phase).
    pub leg_stop_reasons: Vec<StopReason>,
}

impl Evaluation {
    /// The raw components as a struct.
    pub fn raw_objectives(&self) -> RawObjectives {
        RawObjectives::from_slice(&self.raw).unwrap_or_else(|_| {
            // Cannot happen: `raw` is built from a RawObjectives.
            RawObjectives::from_slice(&vec![crate::objectives::PENALTY_CAP; RAW_NAMES.len()])
                .expect("length matches")
        })
    }
}

/// One flown phase.
#[derive(Debug, Clone)]
pub struct FlownLeg {
    pub phase: Phase,
    pub trajectory: Trajectory,
}

/// A flown decision vector: every leg's trajectory and the evaluation.
#[derive(Debug, Clone)]
pub struct Flight {
    pub legs: Vec<FlownLeg>,
    pub evaluation: Evaluation,
    /// The end-to-end mission's switches (leg starts and the engine cut-off), in time order;
    /// empty otherwise.
    pub events: Vec<MissionEvent>,
}

impl Flight {
    /// All recorded samples of all legs in time order.
    pub fn samples(&self) -> impl Iterator<Item = &Sample> {
        self.legs.iter().flat_map(|l| l.trajectory.samples.iter())
    }

    /// Time spent with saturated trim over all legs, s.
    pub fn untrimmed_time_s(&self) -> f64 {
        self.legs
            .iter()
            .map(|l| l.trajectory.untrimmed_time_s)
            .sum()
    }
}

/// An ascent optimisation problem (one phase or the mission).
pub struct AscentProblem {
    config: AscentConfig,
    phase: Phase,
    legs: Vec<Leg>,
    /// The end-to-end mission's decision-vector plan (`[mission]`).
    end_to_end: Option<EndToEnd>,
    bounds: Bounds,
    objectives: ObjectiveSet,
    spec: ObjectiveSpec,
    /// Records every guidance step (`fly`).
    sim: Simulator,
    /// Same models, no recording (`evaluate` streams the samples into the objectives).
    sim_fast: Simulator,
}

impl std::fmt::Debug for AscentProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AscentProblem")
            .field("phase", &self.phase)
            .field("dim", &self.bounds.dim())
            .field("objectives", &self.objectives.names())
            .finish()
    }
}

fn check_range(name: &str, r: [f64; 2]) -> Result<[f64; 2], AscentError> {
    if !(r[0].is_finite() && r[1].is_finite()) || r[0] > r[1] {
        return Err(AscentError::Invalid(format!(
            "bounds.{name} = [{}, {}] must be finite with lower <= upper",
            r[0], r[1]
        )));
    }
    Ok(r)
}

#[allow(clippy::too_many_arguments)]
fn resolve_leg(
    phase: Phase,
    parameter_set: Option<&str>,
    nodes: Option<usize>,
    bounds: &ControlBounds,
    init: &InitialControls,
    fixed_ftvc: Option<f64>,
    state: Option<InitialState>,
    target: Option<TargetState>,
    limits: ConstraintLimits,
    offset: usize,
) -> Result<Leg, AscentError> {
    let d = phase_defaults(phase);
    let set = ParameterSet::parse(parameter_set.unwrap_or("alpha-phi")).map_err(|e| {
        AscentError::Guidance {
            context: format!("{} parameter_set", phase_name(phase)),
            source: e,
        }
    })?;
    let n = nodes.unwrap_or(d.nodes);
    if n < 2 {
        return Err(AscentError::Invalid(format!(
            "{}: nodes = {n}, need at least 2 (the fixed first node and one free node)",
            phase_name(phase)
        )));
    }
    let layout = NodeLayout::new(set, n).map_err(|e| AscentError::Guidance {
        context: format!("{} node layout", phase_name(phase)),
        source: e,
    })?;
    let state = state.unwrap_or(d.state);
    let target = target.unwrap_or(d.target);
    for (k, v) in [
        ("initial_state.alt_m", state.alt_m),
        ("initial_state.vel_m_s", state.vel_m_s),
        ("initial_state.gamma_deg", state.gamma_deg),
        ("initial_state.mass_kg", state.mass_kg),
        ("target.alt_m", target.alt_m),
        ("target.vel_m_s", target.vel_m_s),
        ("target.gamma_deg", target.gamma_deg),
    ] {
        if !v.is_finite() {
            return Err(AscentError::Invalid(format!("{k} is not finite")));
        }
    }
    if state.mass_kg <= 0.0 || target.vel_m_s <= 0.0 {
        return Err(AscentError::Invalid(
            "initial mass and target velocity must be positive".into(),
        ));
    }
    let e_final = G0_M_S2 * target.alt_m + 0.5 * target.vel_m_s * target.vel_m_s;
    let e_hat0 = (G0_M_S2 * state.alt_m + 0.5 * state.vel_m_s * state.vel_m_s) / e_final;
    let e_range = check_range("e_hat", bounds.e_hat.unwrap_or([e_hat0.min(1.0), 1.0]))?;
    let a_range = check_range("alpha_deg", bounds.alpha_deg.unwrap_or(d.alpha_deg))?;
    let (mag_range, mag0) = match set.magnitude {
        ThrustMagnitude::Phi | ThrustMagnitude::ThrottleLaw => (
            check_range("phi", bounds.phi.unwrap_or(d.phi))?,
            init.magnitude.unwrap_or(d.phi0),
        ),
        ThrustMagnitude::ThrottleFactor => (
            check_range("throttle_factor", bounds.throttle_factor.unwrap_or(d.phi))?,
            init.magnitude.unwrap_or(1.0),
        ),
    };
    // Table 7.4: eps_T in [-25, 5] deg, F_TVC in [0, 0.5].
    let (dir_range, dir0) = match set.direction {
        ThrustDirection::EpsT => {
            let r = check_range("eps_t_deg", bounds.eps_t_deg.unwrap_or([-25.0, 5.0]))?;
            (
                [r[0].to_radians(), r[1].to_radians()],
                init.direction.unwrap_or(0.0).to_radians(),
            )
        }
        ThrustDirection::Ftvc => (
            check_range("ftvc", bounds.ftvc.unwrap_or([0.0, 0.5]))?,
            init.direction.unwrap_or(0.5),
        ),
        ThrustDirection::NoTvc => ([0.0, 0.0], 0.0),
    };
    if let Some(f) = fixed_ftvc {
        if set.direction != ThrustDirection::NoTvc {
            return Err(AscentError::Invalid(format!(
                "fixed_ftvc needs a parameter set without a TVC parameter, not {}",
                set.name()
            )));
        }
        if !(0.0..=1.0).contains(&f) {
            return Err(AscentError::Invalid(format!(
                "fixed_ftvc = {f} must lie in [0, 1]"
            )));
        }
    }
    let alpha0_deg = init.alpha_deg.unwrap_or(d.alpha0_deg);
    for (k, v) in [
        ("initial_controls.alpha_deg", alpha0_deg),
        ("initial_controls.magnitude", mag0),
        ("initial_controls.direction", dir0),
    ] {
        if !v.is_finite() {
            return Err(AscentError::Invalid(format!("{k} is not finite")));
        }
    }
    // Closed-loop sets: gamma_c / gamma_dot_c node bounds, the first node's value and the
    // steering's alpha range (the vehicle's [0, 12] deg unless bounds.alpha_deg is given).
    let (g_def, gd_def) = closed_loop_defaults(phase);
    let g_range = check_range("gamma_deg", bounds.gamma_deg.unwrap_or(g_def))?;
    let gd_range = check_range("gamma_dot_deg_s", bounds.gamma_dot_deg_s.unwrap_or(gd_def))?;
    let steer_alpha_deg = match set.steering {
        Steering::Alpha => a_range,
        _ => check_range(
            "alpha_deg",
            bounds.alpha_deg.unwrap_or([0.0, ALPHA_MAX_DEG]),
        )?,
    };
    let steer0 = match set.steering {
        Steering::Alpha => None,
        Steering::Gamma => init.gamma_deg.map(f64::to_radians),
        Steering::GammaDot => Some(init.gamma_dot_deg_s.unwrap_or(0.0).to_radians()),
    };
    if let Some(v) = steer0 {
        if !v.is_finite() {
            return Err(AscentError::Invalid(
                "initial_controls.gamma_deg / gamma_dot_deg_s is not finite".into(),
            ));
        }
    }
    let nf = layout.n_free();
    let mut lo = Vec::with_capacity(layout.dim());
    let mut hi = Vec::with_capacity(layout.dim());
    for p in set.params() {
        let r = match p {
            ControlParam::EHat => e_range,
            ControlParam::Alpha => [a_range[0].to_radians(), a_range[1].to_radians()],
            ControlParam::Gamma => [g_range[0].to_radians(), g_range[1].to_radians()],
            ControlParam::GammaDot => [gd_range[0].to_radians(), gd_range[1].to_radians()],
            ControlParam::Phi | ControlParam::ThrottleFactor => mag_range,
            ControlParam::EpsT | ControlParam::Ftvc => dir_range,
        };
        lo.extend(std::iter::repeat_n(r[0], nf));
        hi.extend(std::iter::repeat_n(r[1], nf));
    }
    let limits = ThrottleLimits {
        q_max_pa: limits.q_max_pa,
        qdot_max_w_m2: limits.qdot_max_w_m2,
        n_a_max_g: limits.n_a_max_g,
        phi_min: mag_range[0],
        phi_max: mag_range[1],
    };
    Ok(Leg {
        phase,
        layout,
        offset,
        alpha0_rad: alpha0_deg.to_radians(),
        magnitude0: mag0,
        direction0: dir0,
        fixed_ftvc,
        state,
        target,
        limits,
        bounds_lower: lo,
        bounds_upper: hi,
        tolerance: TargetTolerance::default(),
        steer0,
        steer_alpha_rad: [
            steer_alpha_deg[0].to_radians(),
            steer_alpha_deg[1].to_radians(),
        ],
    })
}

/// Default bounds of the closed-loop node parameters of a phase: gamma_c in deg and
/// gamma_dot_c in deg/s. gamma_c: [0, 30] deg in every phase (the acceleration starts at 25 deg
/// and the thesis's flights climb at 0-5 deg afterwards). gamma_dot_c: take-off [-1, 5] deg/s
/// (0.1 to 25 deg within seconds), acceleration [-1, 1] deg/s (25 deg to a few degrees within
/// about a minute), pull-up [-0.5, 0.5] deg/s.
fn closed_loop_defaults(phase: Phase) -> ([f64; 2], [f64; 2]) {
    match phase {
        Phase::TakeOff => ([0.0, 30.0], [-1.0, 5.0]),
        Phase::Acceleration => ([0.0, 30.0], [-1.0, 1.0]),
        Phase::PullUp | Phase::Mission => ([0.0, 30.0], [-0.5, 0.5]),
    }
}

/// Decision-vector plan of the end-to-end mission ([`MissionSettings`]). Per leg, parameter by
/// parameter (the set's order: E_hat, steering, magnitude, direction), the interior nodes and,
/// for the take-off and the acceleration, the boundary node's values (its E_hat is the leg's
/// end, 1); E_hat entries are fractions of the leg's E_hat range [E_hat_0, 1]. Then the
/// pull-up's start energy (MJ/kg) and the cut-off q (Pa).
#[derive(Debug, Clone)]
struct EndToEnd {
    /// Per leg: offset of its block and its number of interior nodes.
    blocks: Vec<(usize, usize)>,
    /// Index of the pull-up's start energy, MJ/kg.
    e_index: usize,
    /// Index of the cut-off dynamic pressure, Pa.
    q_index: usize,
}

/// Largest interior-node E_hat of a leg that ends at a shared boundary node, as a fraction of
/// the leg's range: interior nodes stay clear of the boundary node (nodes within
/// [`guidance::E_HAT_DUPLICATE_TOL`] would be merged with it).
const INTERIOR_E_HAT_MAX: f64 = 1.0 - 1e-6;

/// Range of parameter block `j` of a leg's bounds.
fn leg_param_range(leg: &Leg, j: usize) -> [f64; 2] {
    let nf = leg.layout.n_free();
    [leg.bounds_lower[j * nf], leg.bounds_upper[j * nf]]
}

impl EndToEnd {
    /// The plan and its bounds for `legs` (same parameter set), or why not.
    fn plan(legs: &[Leg], m: &MissionSettings) -> Result<(Self, Bounds), AscentError> {
        let set = legs[0].layout.set;
        if let Some(l) = legs.iter().find(|l| l.layout.set != set) {
            return Err(AscentError::Invalid(format!(
                "mission: every leg flies one parameter set so that the boundary nodes are \
                 shared; {} has {}, take-off {}",
                phase_name(l.phase),
                l.layout.set.name(),
                set.name()
            )));
        }
        let np = set.n_params();
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        let mut blocks = Vec::new();
        let last = legs.len() - 1;
        for (k, leg) in legs.iter().enumerate() {
            let n = leg.layout.n_nodes;
            let interior = if k < last { n - 2 } else { n - 1 };
            blocks.push((lower.len(), interior));
            for j in 0..np {
                if j == 0 {
                    lower.extend(std::iter::repeat_n(0.0, interior));
                    upper.extend(std::iter::repeat_n(1.0, interior));
                    continue;
                }
                let r = leg_param_range(leg, j);
                lower.extend(std::iter::repeat_n(r[0], interior));
                upper.extend(std::iter::repeat_n(r[1], interior));
                if k < last {
                    let r2 = leg_param_range(&legs[k + 1], j);
                    let (lo, hi) = (r[0].max(r2[0]), r[1].min(r2[1]));
                    if lo > hi {
                        return Err(AscentError::Invalid(format!(
                            "mission: the {} and {} ranges of {:?} do not overlap, so their \
                             shared boundary node has no value",
                            phase_name(leg.phase),
                            phase_name(legs[k + 1].phase),
                            set.params()[j]
                        )));
                    }
                    lower.push(lo);
                    upper.push(hi);
                }
            }
        }
        let check = |name: &str, r: [f64; 2], ok: bool, also: &str| -> Result<(), AscentError> {
            if r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] && ok {
                Ok(())
            } else {
                Err(AscentError::Invalid(format!(
                    "mission.{name} = [{}, {}] must be finite with lower <= upper{also}",
                    r[0], r[1]
                )))
            }
        };
        let e_to = legs[0].e_final() / 1e6;
        let e_orb = legs[last].e_final() / 1e6;
        let pe = m.pull_up_energy_mj_kg;
        check(
            "pull_up_energy_mj_kg",
            pe,
            pe[0] > e_to && pe[1] < e_orb,
            ", above the take-off's end energy and below the orbit's",
        )?;
        let q = m.cutoff_q_pa;
        check("cutoff_q_pa", q, q[0] > 0.0, " and lower > 0")?;
        let e_index = lower.len();
        lower.push(pe[0]);
        upper.push(pe[1]);
        let q_index = lower.len();
        lower.push(m.cutoff_q_pa[0]);
        upper.push(m.cutoff_q_pa[1]);
        Ok((
            Self {
                blocks,
                e_index,
                q_index,
            },
            Bounds { lower, upper },
        ))
    }
}

impl AscentProblem {
    /// Builds and validates a problem.
    pub fn new(config: AscentConfig) -> Result<Self, AscentError> {
        let phase = parse_phase(&config.phase)?;
        let c = &config;
        let mut legs = Vec::new();
        if phase == Phase::Mission {
            let start = c.initial_state;
            let mut offset = 0;
            for (p, ov) in [
                (Phase::TakeOff, &c.take_off),
                (Phase::Acceleration, &c.acceleration),
                (Phase::PullUp, &c.pull_up),
            ] {
                let ov = ov.clone().unwrap_or_default();
                let leg = resolve_leg(
                    p,
                    ov.parameter_set.as_deref().or(c.parameter_set.as_deref()),
                    ov.nodes.or(c.nodes),
                    &ov.bounds.or(&c.bounds),
                    &ov.initial_controls.or(&c.initial_controls),
                    ov.fixed_ftvc.or(c.fixed_ftvc),
                    if p == Phase::TakeOff { start } else { None },
                    if p == Phase::PullUp { c.target } else { None },
                    c.law_limits.unwrap_or(c.constraints),
                    offset,
                )?;
                offset += leg.layout.dim();
                legs.push(leg);
            }
        } else {
            if c.take_off.is_some() || c.acceleration.is_some() || c.pull_up.is_some() {
                return Err(AscentError::Invalid(
                    "per-phase tables (take_off, acceleration, pull_up) are for phase = mission"
                        .into(),
                ));
            }
            let mut leg = resolve_leg(
                phase,
                c.parameter_set.as_deref(),
                c.nodes,
                &c.bounds,
                &c.initial_controls,
                c.fixed_ftvc,
                c.initial_state,
                c.target,
                c.law_limits.unwrap_or(c.constraints),
                0,
            )?;
            let mut tol = default_tolerance(phase);
            if let Some(a) = c.feasibility.alt_tol_m {
                if !(a.is_finite() && a >= 0.0) {
                    return Err(AscentError::Invalid(format!(
                        "feasibility.alt_tol_m = {a} must be finite and >= 0"
                    )));
                }
                tol.alt_m = Some(a);
            }
            if let Some(g) = c.feasibility.gamma_tol_deg {
                if !(g.is_finite() && g >= 0.0) {
                    return Err(AscentError::Invalid(format!(
                        "feasibility.gamma_tol_deg = {g} must be finite and >= 0"
                    )));
                }
                tol.gamma_rad = Some(g.to_radians());
            }
            leg.tolerance = tol;
            legs.push(leg);
        }
        if phase == Phase::Mission && !c.feasibility.is_default() {
            return Err(AscentError::Invalid(
                "feasibility tolerances are for single phases; the mission must reach 408 km \
                 and a payload >= 0"
                    .into(),
            ));
        }
        if c.mission.is_some() && phase != Phase::Mission {
            return Err(AscentError::Invalid(
                "the [mission] table is for phase = mission".into(),
            ));
        }
        let mut end_to_end = None;
        let bounds = match (phase, &c.mission) {
            (Phase::Mission, Some(m)) => {
                let e_hat_given = c.bounds.e_hat.is_some()
                    || [&c.take_off, &c.acceleration, &c.pull_up]
                        .iter()
                        .any(|o| o.as_ref().is_some_and(|o| o.bounds.e_hat.is_some()));
                if e_hat_given {
                    return Err(AscentError::Invalid(
                        "bounds.e_hat: the end-to-end mission's node positions are fractions of \
                         each leg's E_hat range in [0, 1]; leave bounds.e_hat out"
                            .into(),
                    ));
                }
                let (plan, b) = EndToEnd::plan(&legs, m)?;
                end_to_end = Some(plan);
                b
            }
            _ => Bounds {
                lower: legs.iter().flat_map(|l| l.bounds_lower.clone()).collect(),
                upper: legs.iter().flat_map(|l| l.bounds_upper.clone()).collect(),
            },
        };
        bounds
            .validate()
            .map_err(|e| AscentError::Invalid(e.to_string()))?;
        let defaults = phase_defaults(phase);
        let objectives = match &c.objectives {
            Some(v) => ObjectiveSet::parse(v)?,
            None => ObjectiveSet::parse(defaults.objectives)?,
        };
        let last = legs.last().map(|l| l.target).unwrap_or(defaults.target);
        let mut spec = spec_for(phase, last, c.constraints);
        if let Some(m) = c.mission.as_ref().filter(|_| phase == Phase::Mission) {
            if let Some(floor) = m.transfer_min_apex_m {
                if !(floor.is_finite() && floor > 0.0 && floor <= last.alt_m) {
                    return Err(AscentError::Invalid(format!(
                        "mission.transfer_min_apex_m = {floor} must be positive and at most \
                         the orbit altitude ({} m)",
                        last.alt_m
                    )));
                }
                spec.apex_floor_m = Some(floor);
            }
        }
        let p = &c.propagation;
        for (k, v) in [
            ("propagation.guidance_dt_s", p.guidance_dt_s),
            ("propagation.integration_dt_s", p.integration_dt_s),
            ("propagation.max_time_s", p.max_time_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(AscentError::Invalid(format!("{k} = {v} must be positive")));
            }
        }
        if p.integrator == Integrator::Adaptive {
            if p.guidance_mode != GuidanceMode::Continuous {
                return Err(AscentError::Invalid(
                    "propagation.integrator = adaptive needs propagation.guidance_mode = continuous \
                     (hold mode holds the guidance per step and always uses RK4)"
                        .into(),
                ));
            }
            if let Some((k, v)) = p.adaptive.issue() {
                return Err(AscentError::Invalid(format!(
                    "propagation.adaptive.{k} = {v} must be positive"
                )));
            }
        }
        for (k, v) in [
            ("constraints.q_max_pa", c.constraints.q_max_pa),
            ("constraints.qdot_max_w_m2", c.constraints.qdot_max_w_m2),
            ("constraints.n_a_max_g", c.constraints.n_a_max_g),
            (
                "law_limits.q_max_pa",
                c.law_limits.map_or(1.0, |l| l.q_max_pa),
            ),
            (
                "law_limits.qdot_max_w_m2",
                c.law_limits.map_or(1.0, |l| l.qdot_max_w_m2),
            ),
            (
                "law_limits.n_a_max_g",
                c.law_limits.map_or(1.0, |l| l.n_a_max_g),
            ),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(AscentError::Invalid(format!("{k} = {v} must be positive")));
            }
        }
        if let Some(t) = c.trim_slew_tolerance {
            if !(t.attitude_deg.is_finite() && t.attitude_deg > 0.0 && t.attitude_deg <= 1.0) {
                return Err(AscentError::Invalid(format!(
                    "trim_slew_tolerance.attitude_deg = {} must be in (0, 1] deg",
                    t.attitude_deg
                )));
            }
            spec.trim_slew_attitude_rad = Some(t.attitude_deg.to_radians());
        }
        if let Some(l) = c.trim_limiter {
            if !(l.reserve_deg.is_finite() && (0.0..ELEVON_MAX_DEG).contains(&l.reserve_deg)) {
                return Err(AscentError::Invalid(format!(
                    "trim_limiter.reserve_deg = {} must be in [0, {ELEVON_MAX_DEG}) deg",
                    l.reserve_deg
                )));
            }
        }
        let pert = c.perturbation;
        for (k, v, ok) in [
            (
                "perturbation.density_factor",
                pert.density_factor,
                pert.density_factor > 0.0,
            ),
            (
                "perturbation.thrust_point_offset_m",
                pert.thrust_point_offset_m,
                pert.thrust_point_offset_m.abs() <= 10.0,
            ),
            (
                "perturbation.initial_mass_factor",
                pert.initial_mass_factor,
                pert.initial_mass_factor > 0.0,
            ),
        ] {
            if !(v.is_finite() && ok) {
                return Err(AscentError::Invalid(format!(
                    "{k} = {v} is out of range (factors > 0, offset within +-10 m)"
                )));
            }
        }
        if pert.initial_mass_factor != 1.0 {
            if let Some(first) = legs.first_mut() {
                first.state.mass_kg *= pert.initial_mass_factor;
            }
        }
        let mut sim = Simulator::new(PropagationConfig {
            guidance_dt_s: p.guidance_dt_s,
            integration_dt_s: p.integration_dt_s,
            max_time_s: p.max_time_s,
            record: RecordMode::Every(1),
            aero: c.aero,
            j2: p.j2,
            guidance_mode: p.guidance_mode,
            integrator: p.integrator,
            adaptive: p.adaptive,
            ..PropagationConfig::default()
        });
        sim.atmosphere.density_factor = pert.density_factor;
        sim.vehicle.x_ct_m += pert.thrust_point_offset_m;
        let mut sim_fast = sim.clone();
        sim_fast.config.record = RecordMode::None;
        Ok(Self {
            phase,
            legs,
            end_to_end,
            bounds,
            objectives,
            spec,
            sim,
            sim_fast,
            config,
        })
    }

    /// The thesis standard problem (section 7.1).
    pub fn standard() -> Result<Self, AscentError> {
        Self::new(AscentConfig::default())
    }

    pub fn config(&self) -> &AscentConfig {
        &self.config
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn objective_set(&self) -> &ObjectiveSet {
        &self.objectives
    }

    /// Targets and constraint values the objectives are measured against.
    pub fn objective_spec(&self) -> &ObjectiveSpec {
        &self.spec
    }

    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// Names of the raw components returned by [`AscentProblem::evaluate`].
    pub fn raw_names(&self) -> &'static [&'static str] {
        RAW_NAMES
    }

    /// Replaces the bounds (the coordinator's override); same dimension, validated.
    pub fn with_bounds(mut self, bounds: Bounds) -> Result<Self, EvalError> {
        bounds.validate()?;
        if bounds.dim() != self.bounds.dim() {
            return Err(EvalError::InvalidBounds(format!(
                "bounds have dimension {}, the problem has {}",
                bounds.dim(),
                self.bounds.dim()
            )));
        }
        self.bounds = bounds;
        Ok(self)
    }

    /// Replaces the objective set.
    pub fn with_objectives(mut self, set: ObjectiveSet) -> Self {
        self.objectives = set;
        self
    }

    /// Flies a decision vector and returns the trajectories and the evaluation.
    pub fn fly(&self, x: &[f64]) -> Result<Flight, EvalError> {
        guarded(|| {
            let (flown, events) = self.run_legs(x, &self.sim, &mut |_| {})?;
            let mut f = self.finish(flown, false);
            f.events = events;
            Ok(f)
        })
    }

    /// Flies every leg of `x` with `sim`, calling `observer` with every sample (the initial
    /// one, every guidance step and the final refined one) of every leg. Returns the legs
    /// flown (the chain stops at the first leg that misses its stop condition). Unless `sim`
    /// records, the guidance-step samples have no longitude, latitude or heading
    /// ([`Simulator::propagate_observed_track`]).
    fn run_legs(
        &self,
        x: &[f64],
        sim: &Simulator,
        observer: &mut dyn FnMut(&Sample),
    ) -> Result<(Vec<FlownLeg>, Vec<MissionEvent>), EvalError> {
        self.bounds.check(x)?;
        if let Some(plan) = &self.end_to_end {
            return self.run_end_to_end(plan, x, sim, observer);
        }
        let mut flown = Vec::with_capacity(self.legs.len());
        let mut state: Option<State> = None;
        for leg in &self.legs {
            let start = state.unwrap_or_else(|| leg.initial_state());
            let sph = dynamics::to_spherical(&start);
            let e_hat0 = (G0_M_S2 * sph.alt_m + 0.5 * sph.vel_m_s * sph.vel_m_s) / leg.e_final();
            let steer0 = match leg.layout.set.steering {
                Steering::Alpha => leg.alpha0_rad,
                // gamma_c of the first node: the leg's start flight-path angle unless given.
                Steering::Gamma => leg.steer0.unwrap_or(sph.gamma_rad),
                Steering::GammaDot => leg.steer0.unwrap_or(0.0),
            };
            let initial = NodeValues {
                e_hat: e_hat0,
                alpha_rad: steer0,
                magnitude: leg.magnitude0,
                direction: leg.direction0,
            };
            let xs = &x[leg.offset..leg.offset + leg.layout.dim()];
            let g = leg
                .layout
                .decode_with(xs, &initial, leg.limits)
                .map_err(|e| EvalError::Failed(format!("{}: {e}", phase_name(leg.phase))))?
                .with_steering(
                    leg.alpha0_rad
                        .clamp(leg.steer_alpha_rad[0], leg.steer_alpha_rad[1]),
                    leg.steer_alpha_rad[0],
                    leg.steer_alpha_rad[1],
                )
                .with_trim_limiter(self.config.trim_limiter);
            let stop = leg.stop();
            // The observers here read only `track_point` fields (or nothing).
            let traj = match leg.fixed_ftvc {
                Some(fraction) => {
                    let mut g = FixedFtvc { inner: g, fraction };
                    sim.propagate_observed_track(&start, &mut g, &stop, observer)
                }
                None => {
                    let mut g = g;
                    sim.propagate_observed_track(&start, &mut g, &stop, observer)
                }
            };
            let ok = leg.success(&traj.stop_reason);
            state = Some(traj.final_state);
            flown.push(FlownLeg {
                phase: leg.phase,
                trajectory: traj,
            });
            if !ok {
                break;
            }
        }
        Ok((flown, Vec::new()))
    }

    /// The end-to-end mission: the legs' node guidances from `x` by `plan`, flown as one
    /// propagation ([`MissionGuidance`]) to the orbit altitude, or to the apex (gamma < 0 once
    /// the pull-up has begun).
    fn run_end_to_end(
        &self,
        plan: &EndToEnd,
        x: &[f64],
        sim: &Simulator,
        observer: &mut dyn FnMut(&Sample),
    ) -> Result<(Vec<FlownLeg>, Vec<MissionEvent>), EvalError> {
        let last = self.legs.len() - 1;
        let e_sw = x[plan.e_index] * 1e6;
        let ends: Vec<f64> = (0..self.legs.len())
            .map(|k| match k {
                0 => self.legs[0].e_final(),
                k if k == last => self.legs[last].e_final(),
                _ => e_sw,
            })
            .collect();
        let start = self.legs[0].initial_state();
        let sph = dynamics::to_spherical(&start);
        let mut e_start = specific_energy_j_kg(sph.alt_m, sph.vel_m_s);
        let mut legs = Vec::with_capacity(self.legs.len());
        // Values of the boundary node the next leg starts from (steering, magnitude, direction).
        let mut boundary: Option<[f64; 3]> = None;
        for (k, leg) in self.legs.iter().enumerate() {
            let set = leg.layout.set;
            let params = set.params();
            let np = params.len();
            let (offset, interior) = plan.blocks[k];
            let nf = leg.layout.n_free();
            let e_hat0 = e_start / ends[k];
            let shared_end = k < last;
            let span = if shared_end { INTERIOR_E_HAT_MAX } else { 1.0 };
            let mut xs = Vec::with_capacity(leg.layout.dim());
            let mut pos = offset;
            let mut end_values = [leg.alpha0_rad, leg.magnitude0, leg.direction0];
            for (j, p) in params.iter().enumerate() {
                for i in 0..interior {
                    let v = x[pos + i];
                    xs.push(if j == 0 {
                        e_hat0 + (1.0 - e_hat0) * v * span
                    } else {
                        v
                    });
                }
                pos += interior;
                if shared_end {
                    if j == 0 {
                        xs.push(1.0);
                    } else {
                        let v = x[pos];
                        pos += 1;
                        xs.push(v);
                        match p {
                            ControlParam::Alpha | ControlParam::Gamma | ControlParam::GammaDot => {
                                end_values[0] = v
                            }
                            ControlParam::Phi | ControlParam::ThrottleFactor => end_values[1] = v,
                            ControlParam::EpsT | ControlParam::Ftvc => end_values[2] = v,
                            ControlParam::EHat => {}
                        }
                    }
                }
            }
            debug_assert_eq!(xs.len(), nf * np);
            let initial = match boundary {
                Some([steer, mag, dir]) => NodeValues {
                    e_hat: e_hat0,
                    alpha_rad: steer,
                    magnitude: mag,
                    direction: dir,
                },
                None => NodeValues {
                    e_hat: e_hat0,
                    alpha_rad: match set.steering {
                        Steering::Alpha => leg.alpha0_rad,
                        Steering::Gamma => leg.steer0.unwrap_or(sph.gamma_rad),
                        Steering::GammaDot => leg.steer0.unwrap_or(0.0),
                    },
                    magnitude: leg.magnitude0,
                    direction: leg.direction0,
                },
            };
            let mut g: NodeGuidance = leg
                .layout
                .decode_with(&xs, &initial, leg.limits)
                .map_err(|e| EvalError::Failed(format!("{}: {e}", phase_name(leg.phase))))?
                .with_steering(
                    leg.alpha0_rad
                        .clamp(leg.steer_alpha_rad[0], leg.steer_alpha_rad[1]),
                    leg.steer_alpha_rad[0],
                    leg.steer_alpha_rad[1],
                )
                .with_trim_limiter(self.config.trim_limiter);
            let first = k > 0;
            g.alpha = g.alpha.with_flat_ends(first, shared_end);
            g.magnitude = g.magnitude.with_flat_ends(first, shared_end);
            g.direction = g.direction.with_flat_ends(first, shared_end);
            legs.push(MissionLeg {
                guidance: g,
                e_end_j_kg: ends[k],
                fixed_ftvc: leg.fixed_ftvc,
            });
            boundary = Some(end_values);
            e_start = ends[k];
        }
        let mut guidance = MissionGuidance::new(legs, x[plan.q_index]);
        let mut stop = Phase::Mission.stop_conditions();
        stop.e_final_j_kg = self.legs[last].e_final();
        stop.target_alt_m = Some(self.legs[last].target.alt_m);
        stop.gamma_check_arm_vel_m_s = 0.0;
        stop.gamma_check_arm_e_j_kg = e_sw;
        let traj = sim.propagate_observed_track(&start, &mut guidance, &stop, observer);
        Ok((
            vec![FlownLeg {
                phase: Phase::Mission,
                trajectory: traj,
            }],
            guidance.events,
        ))
    }

    /// Flies the reference guidance of MODEL.md for this problem's phase
    /// ([`crate::reference_flight::fly_reference`]: reference initial state and stop conditions; the
    /// pull-up is the Table 6.1 check, stopped at gamma < 0; the mission is flown as one merged
    /// trajectory). The objectives are measured against this problem's targets, and
    /// feasibility is judged by the same rules as [`AscentProblem::evaluate`] (the reference
    /// runs report `feasible: false` with their reasons where they miss).
    pub fn fly_reference(&self) -> Flight {
        let traj = crate::reference_flight::fly_reference(self.phase, &self.sim);
        let legs = vec![FlownLeg {
            phase: self.phase,
            trajectory: traj,
        }];
        self.finish(legs, true)
    }

    /// Evaluates a decision vector: raw components, objectives, feasibility, stop reason.
    ///
    /// Streams the samples into the objectives instead of recording them (same bits as
    /// [`AscentProblem::fly`], without storing the trajectory).
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation, EvalError> {
        let mut acc = TrackAccumulator::new(&self.spec);
        let (legs, _) = self.run_legs(x, &self.sim_fast, &mut |s| acc.push(track_point(s)))?;
        let raw = acc.finish(self.extras(&legs));
        Ok(self.evaluation(&legs, false, raw))
    }

    /// Objectives of flown legs.
    fn extras(&self, legs: &[FlownLeg]) -> TrackExtras {
        TrackExtras {
            untrimmed_time_s: legs.iter().map(|l| l.trajectory.untrimmed_time_s).sum(),
        }
    }

    /// `reference`: the legs are one reference flight of the problem's phase (the mission
    /// merged into one trajectory).
    fn finish(&self, legs: Vec<FlownLeg>, reference: bool) -> Flight {
        let points = legs
            .iter()
            .flat_map(|l| l.trajectory.samples.iter())
            .map(track_point);
        let raw = evaluate_track(points, &self.spec, self.extras(&legs));
        let evaluation = self.evaluation(&legs, reference, raw);
        Flight {
            legs,
            evaluation,
            events: Vec::new(),
        }
    }

    /// Why a flight is not feasible (empty when it is): the one definition of feasible.
    fn infeasible_reasons(
        &self,
        legs: &[FlownLeg],
        reference: bool,
        raw: &RawObjectives,
    ) -> Vec<String> {
        let mut why = Vec::new();
        if (reference || self.end_to_end.is_some()) && self.phase == Phase::Mission {
            // One merged flight: it must end at the orbit altitude, or with a transfer
            // (`mission.transfer_min_apex_m`) at an apex at or above the floor.
            if let Some(l) = legs.last() {
                let mut leg = self.legs[self.legs.len() - 1].clone();
                leg.phase = Phase::Mission;
                let t = &l.trajectory;
                match self.spec.apex_floor_m {
                    Some(floor) if t.stop_reason == StopReason::GammaNegative => {
                        let h = t.final_sample.alt_m;
                        if h < floor {
                            why.push(format!(
                                "mission: apex {h:.0} m below the transfer floor {floor:.0} m \
                                 (mission.transfer_min_apex_m)"
                            ));
                        }
                    }
                    _ => why.extend(leg.target_misses(t)),
                }
            }
        } else {
            for (flown, leg) in legs.iter().zip(&self.legs) {
                let misses = leg.target_misses(&flown.trajectory);
                let stopped = !leg.success(&flown.trajectory.stop_reason);
                why.extend(misses);
                if stopped {
                    break;
                }
            }
            if legs.len() < self.legs.len() && why.is_empty() {
                why.push("not every phase was flown".into());
            }
        }
        if legs.is_empty() {
            why.push("nothing flown".into());
        }
        let lim = self.spec.limits;
        if raw.p_q > 0.0 {
            why.push(format!(
                "q: max {:.0} Pa > {:.0} Pa for {:.1} s",
                raw.max_q_pa, lim.q_max_pa, raw.t_viol_q_s
            ));
        }
        if raw.p_qdot > 0.0 {
            why.push(format!(
                "Qdot: max {:.0} kW/m^2 > {:.0} kW/m^2 for {:.1} s",
                raw.max_qdot_w_m2 / 1e3,
                lim.qdot_max_w_m2 / 1e3,
                raw.t_viol_qdot_s
            ));
        }
        if raw.p_na > 0.0 {
            why.push(format!(
                "n_a: max {:.3} g > {} g for {:.1} s",
                raw.max_n_a_g, lim.n_a_max_g, raw.t_viol_na_s
            ));
        }
        if raw.p_trim > 0.0 {
            why.push(format!(
                "trim: untrimmed for {:.1} s, max residual pitching moment {:.3} MN m",
                raw.t_untrimmed_s,
                raw.max_m_res_nm / 1e6
            ));
        }
        let payload_ok = raw.payload_kg >= 0.0;
        if self.phase == Phase::Mission && !payload_ok {
            why.push(format!(
                "payload: {:.0} kg < 0 after the circularisation burn of {:.1} m/s",
                raw.payload_kg, raw.dv_circ_m_s
            ));
        }
        why
    }

    fn evaluation(&self, legs: &[FlownLeg], reference: bool, raw: RawObjectives) -> Evaluation {
        let leg_stop_reasons: Vec<StopReason> = legs
            .iter()
            .map(|l| l.trajectory.stop_reason.clone())
            .collect();
        let stop_reason = leg_stop_reasons
            .last()
            .cloned()
            .unwrap_or(StopReason::NonFinite("nothing flown".into()));
        let mut raw = raw;
        if self.phase == Phase::Mission
            && self.spec.apex_floor_m.is_some()
            && self.spec.h_obj_m != 0.0
            && !matches!(
                stop_reason,
                StopReason::GammaNegative | StopReason::TargetAltitude
            )
        {
            // A transfer starts at the coast's apex: a flight that ended elsewhere (the time
            // limit, fuel, a crash) has no apex to start from, so f7 measures it as the direct
            // ascent does, by its shortfall to the orbit altitude (fitness version 2, mission
            // revision 2; before it, a coast still climbing above the floor at the time limit
            // had f7 = 0).
            let direct = ((self.spec.h_obj_m - raw.h_f_m) / self.spec.h_obj_m).abs();
            raw.f7 = raw.f7.max(direct);
        }
        let infeasible_reasons = self.infeasible_reasons(legs, reference, &raw);
        let feasible = infeasible_reasons.is_empty();
        let raw_vec = raw.to_vec();
        let objectives = self.objectives.compose(&raw_vec);
        Evaluation {
            raw: raw_vec,
            objectives,
            feasible,
            infeasible_reasons,
            stop_reason,
            leg_stop_reasons,
        }
    }
}

/// A stop reason in words.
pub fn describe_stop(r: &StopReason) -> String {
    match r {
        StopReason::TargetVelocity => "the target velocity".into(),
        StopReason::TargetEnergy => "the target energy".into(),
        StopReason::TargetAltitude => "the target altitude".into(),
        StopReason::Crash => "a crash".into(),
        StopReason::FuelExhausted => "fuel exhaustion".into(),
        StopReason::TimeLimit => "the time limit".into(),
        StopReason::GammaNegative => "gamma < 0 (apex)".into(),
        StopReason::NonFinite(w) => format!("a non-finite value ({w})"),
    }
}

/// Runs `f`, turning a panic of the models (a bug: they promise not to panic) into
/// `EvalError::Failed` so that one bad decision vector cannot take a worker down.
fn guarded<T>(f: impl FnOnce() -> Result<T, EvalError>) -> Result<T, EvalError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(EvalError::Failed(format!(
                "internal error in the simulator: {msg}"
            )))
        }
    }
}

/// The objective view of a propagation sample.
pub fn track_point(s: &Sample) -> TrackPoint {
    TrackPoint {
        t_s: s.t_s,
        alt_m: s.alt_m,
        vel_m_s: s.vel_m_s,
        gamma_rad: s.gamma_rad,
        q_pa: s.q_pa,
        qdot_w_m2: s.qdot_w_m2,
        n_a_g: s.n_a_g,
        mass_kg: s.mass_kg,
        residual_moment_nm: s.residual_moment_nm,
    }
}

impl Problem for AscentProblem {
    fn name(&self) -> String {
        phase_name(self.phase).to_string()
    }

    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn n_obj(&self) -> usize {
        self.objectives.len()
    }

    fn fitness(&self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.evaluate(x).map(|e| e.objectives)
    }
}
