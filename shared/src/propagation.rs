//! Propagation: fixed-step RK4 (thesis section 6.2.1, Eq 6.3) of the inertial EOM with separate
//! guidance and integration steps (Appendix B), zero-order hold of the guidance command, trim
//! at every guidance step, and stop conditions with refinement of the last step. The flight
//! phases are [`crate::phase`]; their reference flights, [`crate::reference_flight`].
//!
//! Model choices (see shared/README.md "Flight model"):
//! - Trim is solved once per guidance step (MODEL.md: "At every guidance evaluation the elevon
//!   deflection is solved"); elevon deflection, eps_T, phi (or F_T) and alpha are then held over
//!   the guidance step while lift, drag, thrust and fuel flow are re-evaluated at every RK4
//!   stage from the held controls and the stage's state (Mach, q, density).
//! - The guidance step is split into `ceil(guidance_dt / integration_dt)` equal RK4 steps.
//! - Stop events are detected after each RK4 step and the step is re-integrated with a fraction
//!   of its length found by the Illinois (modified regula falsi) method, so the target is met
//!   instead of overshot.
//! - Never panics: non-finite state or command stops with `StopReason::NonFinite` and keeps the
//!   last finite state and sample.
//!
//! Pure: no I/O; the step loop does not allocate except when pushing recorded samples into a
//! vector reserved up front.

use crate::dynamics::{
    self, inertial_force_sc, point_mass_gravity_m_s2, project_to_runway, runway_normal_accel,
    BodyForces, Kinematics, SphericalState, State, StateDerivative,
};
use crate::env::constants::{G0_M_S2, M_DRY_KG, OMEGA_E_RAD_S, R_E_M};
use crate::env::{gravity_accel_m_s2, Us76};
use crate::guidance::{Guidance, GuidanceCommand, GuidanceInput, GuidanceMode, ThrottleCommand};

mod adaptive;
mod continuous;
use crate::vehicle::aero::{clamp_elevon_deg, HeldLiftDrag};
use crate::vehicle::engine::PhiSegment;
use crate::vehicle::{heat_rate_w_m2, AeroOptions, TrimInput, TvcMode, Vehicle, S_REF_M2};
pub use adaptive::{AdaptiveConfig, Integrator};
use serde::{Deserialize, Serialize};

/// Target altitude of the pull-up and the mission (ISS altitude, thesis Table 7.16), m.
pub const ORBIT_ALT_M: f64 = 408_000.0;

/// Revision of the continuous guidance mode's flight model (a stored run of a continuous-mode
/// job records the revision it was computed with; an older one is stale). Hold mode has none:
/// its flights are those of fitness version 1.
/// - 1: the algebraic loop lagged by one stage (the input carried the previous stage's forces),
///   the closed-loop alpha inverted instantaneously, the trim's root nearest 0 deg.
/// - 2: the loop solved at each stage, the closed-loop alpha a state lagged by
///   [`crate::guidance::closed_loop::ALPHA_LAG_S`], the trim continued from the previous
///   stage's elevon (issue #23), the lag 0.25 s.
/// - 3: the lag 0.5 s (a 0.2 s step did not resolve 0.25 s).
/// - 4: the elevon is rate-limited ([`ELEVON_RATE_DEG_S`]) and its trim branch is chosen from
///   the elevon at the step start: where a branch ends at a fold of the trim, the elevon
///   slews to the next one, untrimmed (its residual moment counts in `p_trim`), instead of
///   jumping between branches from one stage to the next (issue #23: a gammadot-law best
///   individual near Mach 3.3 changed q_max by 233 % at a quarter step).
/// - 5: the closed-loop gamma-law's integral stops while the alpha its rate asks for is
///   beyond the steering range (the inversion before its clamp); until 4 the test read the
///   lagged alpha state within 1e-12 rad of the limit, which a state approaching the limit
///   exponentially crosses at a time that rounding moves by seconds (issue #25: a gamma-law
///   best individual's flight time converged from 1,344.7 to 1,343.6 s between steps of
///   0.0125 and 0.00078 s under RK4, and to 1,314 s under the adaptive integrator). The
///   controller states get error floors for the adaptive integrator
///   (`Guidance::continuous_state_floors`); RK4 flights are otherwise unchanged.
pub const CONTINUOUS_REVISION: u32 = 5;

/// Whether continuous revision `revision`'s change affects an RK4 flight of `parameter_set`
/// (a stored run of an older revision is stale only if some later revision affects it).
/// Revision 5 changed only the steering of the `gamma-*` sets (their integral's anti-windup);
/// the other sets' RK4 flights are bit-identical to revision 4's.
pub fn continuous_revision_affects(revision: u32, parameter_set: &str) -> bool {
    match revision {
        5 => parameter_set.starts_with("gamma-"),
        _ => true,
    }
}

/// Rate limit of the elevon in continuous guidance mode, deg/s: an assumption (neither the
/// thesis nor MODEL.md models the actuator), of the order of the elevon rates of winged
/// re-entry vehicles. Within a step the elevon may move `ELEVON_RATE_DEG_S` times the time
/// since the step start from its deflection at the step start; a trim root that moves slower
/// is followed exactly (trimmed flight is unchanged), a faster one (a branch ending at a fold)
/// is reached at this rate, untrimmed meanwhile. Hold mode has no actuator model.
pub const ELEVON_RATE_DEG_S: f64 = 20.0;

pub use crate::dynamics::specific_energy_j_kg;

/// Which guidance steps are stored in [`Trajectory::samples`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordMode {
    /// Every n-th guidance step (n >= 1; 0 is treated as 1), plus the initial and final points.
    Every(usize),
    /// No samples: only `final_sample` and the summary fields (use an observer for anything
    /// else).
    None,
}

/// Propagator settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PropagationConfig {
    /// Guidance step, s (Appendix B: 0.2 s).
    pub guidance_dt_s: f64,
    /// Largest integration step, s; each guidance step is split into equal RK4 steps.
    pub integration_dt_s: f64,
    /// Time limit of one propagation, s.
    pub max_time_s: f64,
    pub record: RecordMode,
    pub aero: AeroOptions,
    /// J2 term of the gravity field (MODEL.md: on).
    pub j2: bool,
    /// Aerodynamic forces (off only for tests such as the orbit check).
    pub aerodynamics: bool,
    /// Thrust and fuel flow (off only for tests).
    pub propulsion: bool,
    /// When the guidance law is evaluated: `hold` (once per guidance step, held; default) or
    /// `continuous` (at every RK4 stage, with the controller states integrated; the guidance
    /// step is not used and a sample is recorded per integration step).
    #[serde(default)]
    pub guidance_mode: GuidanceMode,
    /// How a continuous-mode flight is integrated: `rk4` (fixed steps of `integration_dt_s`;
    /// default) or `adaptive` (Dormand-Prince 5(4) with error control and dense output,
    /// [`AdaptiveConfig`]). Hold mode always uses RK4.
    #[serde(default)]
    pub integrator: Integrator,
    #[serde(default)]
    pub adaptive: AdaptiveConfig,
}

impl Default for PropagationConfig {
    fn default() -> Self {
        Self {
            guidance_dt_s: 0.2,
            integration_dt_s: 0.2,
            max_time_s: 6_000.0,
            record: RecordMode::Every(1),
            aero: AeroOptions::default(),
            j2: true,
            aerodynamics: true,
            propulsion: true,
            guidance_mode: GuidanceMode::Hold,
            integrator: Integrator::Rk4,
            adaptive: AdaptiveConfig::default(),
        }
    }
}

/// When a propagation ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StopConditions {
    /// Stop when the relative velocity reaches this value, m/s.
    pub target_vel_m_s: Option<f64>,
    /// Stop when E_hat reaches this value.
    pub target_e_hat: Option<f64>,
    /// Stop when the altitude reaches this value, m.
    pub target_alt_m: Option<f64>,
    /// Final energy used to normalise E_hat, J/kg.
    pub e_final_j_kg: f64,
    /// Crash below this altitude (after lift-off when `runway`), m.
    pub min_alt_m: f64,
    /// Fuel exhausted at or below this mass, kg (MODEL.md m_dry).
    pub dry_mass_kg: f64,
    /// Stop when gamma < 0 (pull-up).
    pub stop_on_gamma_negative: bool,
    /// The gamma < 0 check is armed only once the velocity has reached this value, m/s.
    pub gamma_check_arm_vel_m_s: f64,
    /// ... and the specific energy g0 h + V^2 / 2 this value, J/kg (the whole mission: the
    /// pull-up's start energy; default -infinity).
    pub gamma_check_arm_e_j_kg: f64,
    /// Runway model: while h <= 0 and the net upward force is negative, the vehicle rolls with
    /// h = 0, gamma = 0 (MODEL.md take-off); a crash is declared only after lift-off.
    pub runway: bool,
    /// Altitude the vehicle must have exceeded before touching the ground counts as a crash
    /// (with `runway`), m.
    pub liftoff_clearance_m: f64,
}

impl StopConditions {
    /// Whether the gamma < 0 check arms at altitude `alt_m` and velocity `vel_m_s`.
    #[inline]
    pub fn arms_gamma_check(&self, alt_m: f64, vel_m_s: f64) -> bool {
        vel_m_s >= self.gamma_check_arm_vel_m_s
            && (self.gamma_check_arm_e_j_kg == f64::NEG_INFINITY
                || specific_energy_j_kg(alt_m, vel_m_s) >= self.gamma_check_arm_e_j_kg)
    }
}

impl Default for StopConditions {
    fn default() -> Self {
        Self {
            target_vel_m_s: None,
            target_e_hat: None,
            target_alt_m: None,
            // The acceleration phase's E_final (crate::phase::Phase::Acceleration, 48 km at
            // 7,000 m/s; checked equal by a test there).
            e_final_j_kg: specific_energy_j_kg(48_000.0, 7_000.0),
            min_alt_m: 0.0,
            dry_mass_kg: M_DRY_KG,
            stop_on_gamma_negative: false,
            gamma_check_arm_vel_m_s: 0.0,
            gamma_check_arm_e_j_kg: f64::NEG_INFINITY,
            runway: false,
            liftoff_clearance_m: 1.0,
        }
    }
}

/// Why a propagation ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    TargetVelocity,
    TargetEnergy,
    TargetAltitude,
    Crash,
    FuelExhausted,
    TimeLimit,
    GammaNegative,
    /// A non-finite state, command or input; the string says what and when.
    NonFinite(String),
}

impl StopReason {
    /// True for the target stops (velocity, energy, altitude) and the pull-up's gamma < 0.
    pub fn is_nominal(&self) -> bool {
        matches!(
            self,
            StopReason::TargetVelocity
                | StopReason::TargetEnergy
                | StopReason::TargetAltitude
                | StopReason::GammaNegative
        )
    }
}

/// Flight quantities at one guidance step (command and trim of that step, forces evaluated at
/// the step's state). All SI; angles in rad except `elevon_deg`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub t_s: f64,
    pub alt_m: f64,
    pub vel_m_s: f64,
    pub gamma_rad: f64,
    pub chi_rad: f64,
    pub lon_rad: f64,
    pub lat_rad: f64,
    pub alpha_rad: f64,
    pub elevon_deg: f64,
    pub eps_t_rad: f64,
    pub phi: f64,
    /// Throttle factor (1 unless the command is a throttle factor).
    pub throttle_factor: f64,
    pub thrust_n: f64,
    pub fuel_flow_kg_s: f64,
    pub drag_n: f64,
    pub lift_n: f64,
    pub q_pa: f64,
    pub qdot_w_m2: f64,
    pub n_a_g: f64,
    pub mass_kg: f64,
    pub e_hat: f64,
    pub heat_load_j_m2: f64,
    pub mach: f64,
    /// Pitching moment the trim devices could not cancel (0 when trimmed), N m.
    pub residual_moment_nm: f64,
    /// True while rolling on the runway.
    pub on_ground: bool,
}

impl Sample {
    /// True when every number is finite (x * 0 is 0 for finite x and NaN otherwise: one sum,
    /// no branches).
    pub fn is_finite(&self) -> bool {
        let zero = self.t_s * 0.0
            + self.alt_m * 0.0
            + self.vel_m_s * 0.0
            + self.gamma_rad * 0.0
            + self.chi_rad * 0.0
            + self.lon_rad * 0.0
            + self.lat_rad * 0.0
            + self.alpha_rad * 0.0
            + self.elevon_deg * 0.0
            + self.eps_t_rad * 0.0
            + self.phi * 0.0
            + self.throttle_factor * 0.0
            + self.thrust_n * 0.0
            + self.fuel_flow_kg_s * 0.0
            + self.drag_n * 0.0
            + self.lift_n * 0.0
            + self.q_pa * 0.0
            + self.qdot_w_m2 * 0.0
            + self.n_a_g * 0.0
            + self.mass_kg * 0.0
            + self.e_hat * 0.0
            + self.heat_load_j_m2 * 0.0
            + self.mach * 0.0
            + self.residual_moment_nm * 0.0;
        zero == 0.0
    }
}

/// Result of one propagation.
#[derive(Clone, Debug, Serialize)]
pub struct Trajectory {
    /// Samples at guidance steps per [`RecordMode`], including the initial and the final
    /// (refined) point; empty with `RecordMode::None`.
    pub samples: Vec<Sample>,
    pub stop_reason: StopReason,
    /// Last finite state.
    pub final_state: State,
    /// Sample at `final_state` with the last held command (finite; zeros if even the initial
    /// state was not finite).
    pub final_sample: Sample,
    /// Time spent with a residual moment above [`UNTRIMMED_MOMENT_NM`] (elevons/TVC
    /// saturated), s.
    pub untrimmed_time_s: f64,
    /// Largest |residual moment|, N m.
    pub max_residual_moment_nm: f64,
    pub max_q_pa: f64,
    pub max_qdot_w_m2: f64,
    pub max_n_a_g: f64,
    /// Largest flight-path angle, rad.
    pub max_gamma_rad: f64,
    /// Largest altitude, m.
    pub max_alt_m: f64,
    /// Relative velocity and time at lift-off (runway phases), if the vehicle left the ground.
    pub liftoff_vel_m_s: Option<f64>,
    pub liftoff_t_s: Option<f64>,
    /// Guidance steps taken.
    pub n_guidance_steps: usize,
    /// RK4 steps taken (including the refined last step, excluding refinement iterations);
    /// with the adaptive integrator, its accepted steps.
    pub n_rk4_steps: usize,
    /// Steps the adaptive integrator rejected (error above the tolerance); 0 with RK4 (and
    /// then not serialised: RK4 trajectories serialise as before the adaptive integrator).
    #[serde(skip_serializing_if = "is_zero_count")]
    pub n_rejected_steps: usize,
    /// Steps of the smallest length the adaptive integrator accepted above the tolerance
    /// (across jumps of the right-hand side); 0 with RK4.
    #[serde(skip_serializing_if = "is_zero_count")]
    pub n_forced_steps: usize,
    /// Adaptive steps ended early where a latch of the guidance law switched
    /// (`Guidance::continuous_latch_event`); 0 with RK4.
    #[serde(skip_serializing_if = "is_zero_count")]
    pub n_latch_steps: usize,
}

fn is_zero_count(n: &usize) -> bool {
    *n == 0
}

/// A residual pitching moment above this counts as untrimmed (the trim solver leaves
/// ~1e-4 N m of numerical residual when it succeeds), N m.
pub const UNTRIMMED_MOMENT_NM: f64 = 1.0;

/// The continuous mode's elevon rate limit at one stage: the deflection at the step start
/// (which also chooses the trim branch) and how far the elevon may have moved from it
/// ([`ELEVON_RATE_DEG_S`] times the stage's time since the step start), deg.
#[derive(Clone, Copy, Debug)]
struct ElevonActuator {
    from_deg: f64,
    max_move_deg: f64,
}

/// Controls held over a guidance step (command + trim).
#[derive(Clone, Copy, Debug)]
struct Held {
    alpha_rad: f64,
    elevon_deg: f64,
    eps_t_rad: f64,
    /// Equivalence ratio given to the engine.
    phi: f64,
    /// Thrust and fuel-flow multiplier.
    throttle_factor: f64,
    residual_moment_nm: f64,
    /// sin and cos of (alpha - eps_T), sin and cos of alpha, cos of eps_T.
    sin_ae: f64,
    cos_ae: f64,
    sin_a: f64,
    cos_a: f64,
    cos_e: f64,
    /// CL/CD at the Mach nodes around this step (held alpha and elevon) and the engine-table
    /// segment of phi.
    lift_drag: HeldLiftDrag,
    phi_seg: Option<PhiSegment>,
    /// Engine-table Mach cell of the last thrust evaluation (where the next lookup starts).
    engine_hint: usize,
}

/// Everything the derivative evaluation computes at one state.
#[derive(Clone, Copy, Debug)]
struct Eval {
    d: StateDerivative,
    kin: Kinematics,
    forces: BodyForces,
    mach: f64,
    q_pa: f64,
    qdot_w_m2: f64,
    n_a_g: f64,
    fuel_flow_kg_s: f64,
    /// Upward-force check of the runway model (true: the vehicle would leave the ground).
    lifts_off: bool,
}

/// The simulator: vehicle models, atmosphere and propagator settings. Build once and share
/// between threads (`Send + Sync`); `propagate` takes `&self`.
#[derive(Clone, Debug)]
pub struct Simulator {
    pub vehicle: Vehicle,
    pub atmosphere: Us76,
    pub config: PropagationConfig,
}

/// Index of the stop events.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Event {
    Velocity,
    Energy,
    Altitude,
    Crash,
    Fuel,
    Gamma,
}

const EVENTS: [Event; 6] = [
    Event::Velocity,
    Event::Energy,
    Event::Altitude,
    Event::Crash,
    Event::Fuel,
    Event::Gamma,
];

impl Event {
    fn reason(self) -> StopReason {
        match self {
            Event::Velocity => StopReason::TargetVelocity,
            Event::Energy => StopReason::TargetEnergy,
            Event::Altitude => StopReason::TargetAltitude,
            Event::Crash => StopReason::Crash,
            Event::Fuel => StopReason::FuelExhausted,
            Event::Gamma => StopReason::GammaNegative,
        }
    }
}

/// Mutable flags of one propagation that events depend on.
#[derive(Clone, Copy, Debug)]
struct Flags {
    on_ground: bool,
    airborne: bool,
    gamma_armed: bool,
}

impl Simulator {
    /// Builds the vehicle (aerodynamic tables with `config.aero`) and the atmosphere.
    pub fn new(config: PropagationConfig) -> Self {
        Self {
            vehicle: Vehicle::wcc(config.aero),
            atmosphere: Us76::new(),
            config,
        }
    }

    /// Propagates from `initial` under `guidance` until a stop condition holds.
    pub fn propagate(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
    ) -> Trajectory {
        self.propagate_observed(initial, guidance, stop, &mut |_| {})
    }

    /// [`propagate`](Self::propagate) calling `observer` with the sample of every guidance step
    /// and, unless the run ends with `StopReason::NonFinite`, with the final (refined) sample -
    /// whatever the [`RecordMode`].
    pub fn propagate_observed(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
        observer: &mut dyn FnMut(&Sample),
    ) -> Trajectory {
        let t = self.run(initial, guidance, stop, observer, true);
        if !matches!(t.stop_reason, StopReason::NonFinite(_)) {
            observer(&t.final_sample);
        }
        t
    }

    /// [`propagate_observed`](Self::propagate_observed) for observers that read neither
    /// longitude, latitude nor heading: the samples of the guidance steps have `lon_rad`,
    /// `lat_rad` and `chi_rad` set to 0 (saves their `atan2`/`asin` per step; no guidance law
    /// reads them). Recorded samples ([`RecordMode::Every`]) and the final sample are complete,
    /// and every other field has the same bits as with `propagate_observed`.
    pub fn propagate_observed_track(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
        observer: &mut dyn FnMut(&Sample),
    ) -> Trajectory {
        let t = self.run(initial, guidance, stop, observer, false);
        if !matches!(t.stop_reason, StopReason::NonFinite(_)) {
            observer(&t.final_sample);
        }
        t
    }

    fn run(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
        observer: &mut dyn FnMut(&Sample),
        angles: bool,
    ) -> Trajectory {
        let cfg = &self.config;
        let mut traj = Trajectory {
            samples: Vec::new(),
            stop_reason: StopReason::TimeLimit,
            final_state: *initial,
            final_sample: Sample::default(),
            untrimmed_time_s: 0.0,
            max_residual_moment_nm: 0.0,
            max_q_pa: 0.0,
            max_qdot_w_m2: 0.0,
            max_n_a_g: f64::NEG_INFINITY,
            max_gamma_rad: f64::NEG_INFINITY,
            max_alt_m: f64::NEG_INFINITY,
            liftoff_vel_m_s: None,
            liftoff_t_s: None,
            n_guidance_steps: 0,
            n_rk4_steps: 0,
            n_rejected_steps: 0,
            n_forced_steps: 0,
            n_latch_steps: 0,
        };
        let bad_cfg = !(cfg.guidance_dt_s > 0.0
            && cfg.guidance_dt_s.is_finite()
            && cfg.integration_dt_s > 0.0
            && cfg.integration_dt_s.is_finite()
            && cfg.max_time_s.is_finite());
        if bad_cfg {
            return self.fail(
                traj,
                "propagation config: step sizes must be positive and finite".into(),
            );
        }
        if !initial.is_finite() {
            let mut t = self.fail(traj, "initial state is not finite".into());
            t.final_state = sanitize_state(initial);
            return t;
        }
        if !(stop.e_final_j_kg.is_finite() && stop.e_final_j_kg > 0.0) {
            return self.fail(
                traj,
                format!(
                    "e_final_j_kg must be positive and finite, got {}",
                    stop.e_final_j_kg
                ),
            );
        }
        let angles = angles || guidance.needs_angles();
        if cfg.guidance_mode == GuidanceMode::Continuous {
            if cfg.integrator == Integrator::Adaptive {
                return self.run_adaptive(initial, guidance, stop, observer, angles, traj);
            }
            return self.run_continuous(initial, guidance, stop, observer, angles, traj);
        }
        let n_sub = ((cfg.guidance_dt_s / cfg.integration_dt_s) - 1e-9)
            .ceil()
            .max(1.0) as usize;
        let h_sub = cfg.guidance_dt_s / n_sub as f64;
        let every = match cfg.record {
            RecordMode::Every(n) => Some(n.max(1)),
            RecordMode::None => None,
        };
        // Longitude, latitude and heading of the guidance-step samples are needed only when
        // recording or for observers that may read them.
        let angles = angles || every.is_some();
        if let Some(n) = every {
            let est = (cfg.max_time_s.max(0.0) / cfg.guidance_dt_s / n as f64) as usize + 2;
            traj.samples.reserve(est.min(50_000));
        }

        let t_end = initial.t_s + cfg.max_time_s.max(0.0);
        // Held controls before the first guidance step.
        let (mut y, mut flags, mut held) = match self.flight_start(initial, guidance, stop) {
            Ok(v) => v,
            Err(reason) => return self.fail(traj, reason),
        };
        // The samples of the last two guidance steps, written in place (no copy of the 200-byte
        // sample per step): the current step's goes to `samples[cur]`, the previous one is
        // `samples[cur ^ 1]` once `have_last`.
        let mut samples = [Sample::default(); 2];
        let mut cur = 0usize;
        let mut have_last = false;
        // Kinematics of `y` when already computed for the stop events of the last RK4 step.
        let mut kin_next: Option<Kinematics> = None;
        let mut step_index: usize = 0;

        loop {
            // ---- guidance step at y ----
            let kin_y = kin_next.take().unwrap_or_else(|| Kinematics::of(&y));
            // Altitude, airspeed and flight-path angle from the kinematics (the same numbers as
            // `to_spherical` to rounding, and the same bits whether or not the angles below are
            // wanted); the trigonometry of the other angles only when they are needed.
            let mut sph = SphericalState {
                alt_m: kin_y.alt_m,
                vel_m_s: kin_y.vel_m_s,
                gamma_rad: kin_y.sin_gamma.asin(),
                chi_rad: 0.0,
                lon_rad: 0.0,
                lat_rad: 0.0,
            };
            if angles {
                let full = dynamics::to_spherical(&y);
                sph.chi_rad = full.chi_rad;
                sph.lon_rad = full.lon_rad;
                sph.lat_rad = full.lat_rad;
            }
            let atm = self.atmosphere.sample(kin_y.alt_m);
            let (rho_y, sound_y, scale_height_y) = (
                atm.density_kg_m3,
                atm.speed_of_sound_m_s,
                atm.density_scale_height_m,
            );
            let last_sample = have_last.then_some(&samples[cur ^ 1]);
            // Mach number, dynamic pressure and heat rate at y: computed once for the guidance
            // input, the trim and the first RK4 stage (the same expressions as in `eval_at`).
            let v_y = kin_y.vel_m_s;
            let flow_y = (
                v_y / sound_y,
                0.5 * rho_y * v_y * v_y,
                if self.config.aerodynamics {
                    heat_rate_w_m2(rho_y, v_y)
                } else {
                    0.0
                },
            );
            let needs_forces = guidance.needs_forces() || flags.on_ground || !have_last;
            let needs_max_gravity =
                guidance.needs_thrust_max_and_gravity() || flags.on_ground || !have_last;
            let (forces, n_a_g, thrust_max_n, gravity_m_s2, q_pa, mach, qdot_w_m2, radius_m) =
                if needs_forces {
                    let pre = self.eval_at(
                        &y,
                        kin_y,
                        (rho_y, sound_y),
                        &mut held,
                        flags.on_ground,
                        None,
                        Some(flow_y),
                    );
                    if flags.on_ground && pre.lifts_off {
                        flags.on_ground = false;
                        traj.liftoff_vel_m_s = Some(pre.kin.vel_m_s);
                        traj.liftoff_t_s = Some(y.t_s);
                    }
                    let (thrust_max_n, gravity_m_s2) = if needs_max_gravity {
                        (
                            self.thrust_at(&pre, 1.0, 1.0),
                            -self.gravity(&y.r_m).dot(&pre.kin.r_hat),
                        )
                    } else {
                        let r = pre.kin.r_m;
                        (f64::NAN, crate::env::constants::MU_M3_S2 / (r * r))
                    };
                    (
                        pre.forces,
                        pre.n_a_g,
                        thrust_max_n,
                        gravity_m_s2,
                        pre.q_pa,
                        pre.mach,
                        pre.qdot_w_m2,
                        pre.kin.r_m,
                    )
                } else {
                    // Forces of the previous guidance step (documented on GuidanceInput).
                    let prev = last_sample.copied().unwrap_or_default();
                    let r = R_E_M + sph.alt_m;
                    let (mach, q, qdot) = flow_y;
                    (
                        dynamics::BodyForces {
                            lift_n: prev.lift_n,
                            drag_n: prev.drag_n,
                            thrust_n: prev.thrust_n,
                            alpha_rad: held.alpha_rad,
                            eps_t_rad: held.eps_t_rad,
                        },
                        prev.n_a_g,
                        prev.thrust_n,
                        crate::env::constants::MU_M3_S2 / (r * r),
                        q,
                        mach,
                        qdot,
                        r,
                    )
                };
            // E_hat of y, for the guidance input and the sample (the same expression).
            let e_hat_y = specific_energy_j_kg(sph.alt_m, sph.vel_m_s) / stop.e_final_j_kg;
            let input = GuidanceInput {
                t_s: y.t_s,
                dt_s: cfg.guidance_dt_s,
                sph,
                radius_m,
                mass_kg: y.mass_kg,
                e_hat: e_hat_y,
                mach,
                q_pa,
                qdot_w_m2,
                n_a_g,
                density_kg_m3: rho_y,
                density_scale_height_m: scale_height_y,
                gravity_m_s2,
                thrust_n: forces.thrust_n,
                thrust_max_n,
                drag_n: forces.drag_n,
                lift_n: forces.lift_n,
                alpha_rad: held.alpha_rad,
                elevon_deg: held.elevon_deg,
                eps_t_rad: held.eps_t_rad,
                phi: held.phi,
                on_ground: flags.on_ground,
                vehicle: &self.vehicle,
            };
            let cmd = guidance.command(&input);
            if !cmd.is_finite() {
                let reason = format!(
                    "guidance command is not finite at t = {:.3} s: {cmd:?}",
                    y.t_s
                );
                let last = last_sample.copied();
                return self.finish_failed(traj, y, held, flags, stop, last, reason);
            }
            // The previous step's controls: its elevon starts the trim's Newton refinement, and
            // what depends only on an unchanged input is reused.
            let mut engine_y = (0.0, 0.0);
            self.trim_at(
                &y,
                &kin_y,
                (flow_y.0, flow_y.1),
                &cmd,
                &mut held,
                true,
                &mut engine_y,
                None,
            );
            if !(held.elevon_deg.is_finite()
                && held.eps_t_rad.is_finite()
                && held.phi.is_finite()
                && held.throttle_factor.is_finite())
            {
                let reason = format!("trim is not finite at t = {:.3} s", y.t_s);
                let last = have_last.then_some(samples[cur ^ 1]);
                return self.finish_failed(traj, y, held, flags, stop, last, reason);
            }
            let mut k1 = self.eval_at(
                &y,
                kin_y,
                (rho_y, sound_y),
                &mut held,
                flags.on_ground,
                Some(engine_y),
                Some(flow_y),
            );
            samples[cur] = self.sample(&y, &sph, &held, &k1, e_hat_y, flags.on_ground);
            let sample = &samples[cur];
            if !sample.is_finite() {
                let reason = format!("flight quantities are not finite at t = {:.3} s", y.t_s);
                let last = have_last.then_some(samples[cur ^ 1]);
                return self.finish_failed(traj, y, held, flags, stop, last, reason);
            }
            self.account(&mut traj, sample);
            observer(sample);
            if let Some(n) = every {
                if step_index.is_multiple_of(n) {
                    traj.samples.push(*sample);
                }
            }
            traj.n_guidance_steps += 1;
            step_index += 1;
            have_last = true;
            cur ^= 1;

            // ---- integration over the guidance step ----
            // The first sub-step starts from the guidance step's evaluation `k1`, the others
            // from a fresh one (no Option around the large `Eval`: no copies).
            for sub in 0..n_sub {
                let remaining = t_end - y.t_s;
                if remaining <= 1e-12 {
                    return self.finish(traj, y, held, flags, stop, StopReason::TimeLimit, true);
                }
                let h = h_sub.min(remaining);
                if sub > 0 {
                    k1 = self.eval(&y, &mut held, flags.on_ground);
                }
                let y_new = self.rk4(&y, &k1, &mut held, flags.on_ground, h);
                traj.n_rk4_steps += 1;
                if !y_new.is_finite() {
                    let reason = format!(
                        "state became non-finite in the RK4 step from t = {:.3} s",
                        y.t_s
                    );
                    let last = Some(samples[cur ^ 1]);
                    return self.finish_failed(traj, y, held, flags, stop, last, reason);
                }
                // Events at the end of the step.
                let kin = Kinematics::of(&y_new);
                let mut first: Option<(f64, Event)> = None;
                // Straight-line test first (no event in almost every step); the loop below
                // locates the events that happened.
                let any_hit = EVENTS.iter().any(|&ev| {
                    event_value_kin(ev, &kin, y_new.mass_kg, stop, &flags).is_some_and(|g| g >= 0.0)
                });
                for ev in EVENTS.into_iter().filter(|_| any_hit) {
                    if event_value_kin(ev, &kin, y_new.mass_kg, stop, &flags)
                        .is_some_and(|g| g >= 0.0)
                    {
                        let theta = self.locate(ev, &y, &k1, &mut held, flags, stop, h);
                        if first.is_none_or(|(t0, _)| theta < t0) {
                            first = Some((theta, ev));
                        }
                    }
                }
                if let Some((theta, ev)) = first {
                    let y_end = if theta >= 1.0 {
                        y_new
                    } else {
                        self.rk4(&y, &k1, &mut held, flags.on_ground, theta * h)
                    };
                    let y_end = if y_end.is_finite() { y_end } else { y_new };
                    let reason = target_wins_tie(ev, &y_end, stop, &flags);
                    return self.finish(traj, y_end, held, flags, stop, reason, true);
                }
                let mut y_next = y_new;
                kin_next = Some(kin);
                if stop.runway && !flags.airborne && kin.alt_m <= 0.0 {
                    y_next = project_to_runway(&y_next);
                    flags.on_ground = true;
                    kin_next = None;
                }
                if !flags.airborne && kin.alt_m > stop.liftoff_clearance_m {
                    flags.airborne = true;
                }
                if !flags.gamma_armed && stop.arms_gamma_check(kin.alt_m, kin.vel_m_s) {
                    flags.gamma_armed = true;
                }
                if held.residual_moment_nm.abs() > UNTRIMMED_MOMENT_NM {
                    traj.untrimmed_time_s += h;
                }
                y = y_next;
                if t_end - y.t_s <= 1e-12 {
                    return self.finish(traj, y, held, flags, stop, StopReason::TimeLimit, true);
                }
            }
        }
    }

    fn fail(&self, mut traj: Trajectory, reason: String) -> Trajectory {
        traj.stop_reason = StopReason::NonFinite(reason);
        traj.max_n_a_g = 0.0;
        traj.max_gamma_rad = 0.0;
        traj.max_alt_m = 0.0;
        traj
    }

    #[allow(clippy::too_many_arguments)]
    fn finish_failed(
        &self,
        traj: Trajectory,
        y: State,
        held: Held,
        flags: Flags,
        stop: &StopConditions,
        last_sample: Option<Sample>,
        reason: String,
    ) -> Trajectory {
        let mut t = self.finish(
            traj,
            y,
            held,
            flags,
            stop,
            StopReason::NonFinite(reason),
            false,
        );
        if !t.final_sample.is_finite() {
            t.final_sample = last_sample.unwrap_or_default();
        }
        t
    }

    /// Final sample at `y` with the held controls, summary fields, record.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        mut traj: Trajectory,
        y: State,
        mut held: Held,
        flags: Flags,
        stop: &StopConditions,
        reason: StopReason,
        record: bool,
    ) -> Trajectory {
        let e = self.eval(&y, &mut held, flags.on_ground);
        let sph = dynamics::to_spherical(&y);
        let e_hat = specific_energy_j_kg(sph.alt_m, sph.vel_m_s) / stop.e_final_j_kg;
        let s = self.sample(&y, &sph, &held, &e, e_hat, flags.on_ground);
        traj.final_state = y;
        traj.stop_reason = reason;
        if s.is_finite() {
            traj.final_sample = s;
            if record {
                self.account(&mut traj, &s);
                if self.config.record != RecordMode::None {
                    traj.samples.push(s);
                }
            }
        }
        if !traj.max_n_a_g.is_finite() {
            traj.max_n_a_g = 0.0;
        }
        if !traj.max_gamma_rad.is_finite() {
            traj.max_gamma_rad = 0.0;
        }
        if !traj.max_alt_m.is_finite() {
            traj.max_alt_m = 0.0;
        }
        traj
    }

    fn account(&self, traj: &mut Trajectory, s: &Sample) {
        traj.max_q_pa = traj.max_q_pa.max(s.q_pa);
        traj.max_qdot_w_m2 = traj.max_qdot_w_m2.max(s.qdot_w_m2);
        traj.max_n_a_g = traj.max_n_a_g.max(s.n_a_g);
        traj.max_gamma_rad = traj.max_gamma_rad.max(s.gamma_rad);
        traj.max_alt_m = traj.max_alt_m.max(s.alt_m);
        traj.max_residual_moment_nm = traj.max_residual_moment_nm.max(s.residual_moment_nm.abs());
    }

    #[inline]
    fn gravity(&self, r: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
        if self.config.j2 {
            gravity_accel_m_s2(r)
        } else {
            point_mass_gravity_m_s2(r)
        }
    }

    /// Thrust at the evaluation point for a given phi and throttle factor.
    fn thrust_at(&self, e: &Eval, phi: f64, factor: f64) -> f64 {
        if !self.config.propulsion {
            return 0.0;
        }
        factor
            * self
                .vehicle
                .engine
                .evaluate(e.mach, e.kin.vel_m_s, e.q_pa, phi)
                .thrust_n
    }

    /// Converts a command into held controls: phi / throttle factor, then trim.
    fn trim(&self, y: &State, cmd: &GuidanceCommand) -> Held {
        let kin = Kinematics::of(y);
        let (rho, sound_m_s) = self.atmosphere.density_and_speed_of_sound(kin.alt_m);
        let v = kin.vel_m_s;
        let (mach, q) = (v / sound_m_s, 0.5 * rho * v * v);
        let mut held = Held {
            alpha_rad: 0.0,
            elevon_deg: f64::NAN,
            eps_t_rad: 0.0,
            phi: 0.0,
            throttle_factor: 0.0,
            residual_moment_nm: 0.0,
            sin_ae: 0.0,
            cos_ae: 1.0,
            sin_a: 0.0,
            cos_a: 1.0,
            cos_e: 1.0,
            lift_drag: self.vehicle.aero.hold_lift_drag_lazy(0.0, 0.0),
            phi_seg: None,
            engine_hint: 0,
        };
        self.trim_at(
            y,
            &kin,
            (mach, q),
            cmd,
            &mut held,
            false,
            &mut (0.0, 0.0),
            None,
        );
        held
    }

    /// [`trim`](Self::trim) with the kinematics, Mach number and dynamic pressure of `y`
    /// already evaluated (`v / a` and `0.5 rho v^2`, as in `eval_at`); the thrust and fuel
    /// flow at `y` go to `engine_out` (reused by the first RK4 stage).
    ///
    /// The result is written into `held`. With `reuse`, `held` (the controls held so far) gives
    /// the Newton start (its elevon) and the engine's Mach hint, and everything that is a function of one input alone is taken from it when
    /// that input has the same bits (the angle of attack, phi, eps_T or the trimmed elevon are
    /// often unchanged from one guidance step to the next: nodes beyond the last E_hat node,
    /// saturated elevons): the sines and cosines, the phi segment and the held CL/CD table
    /// nodes. Same function, same input: the same bits. Written in place: no copy of the
    /// held controls, and what is reused is not written again.
    #[allow(clippy::too_many_arguments)]
    fn trim_at(
        &self,
        y: &State,
        kin: &Kinematics,
        (mach, q): (f64, f64),
        cmd: &GuidanceCommand,
        held: &mut Held,
        reuse: bool,
        engine_out: &mut (f64, f64),
        actuator: Option<ElevonActuator>,
    ) {
        let prev: Option<&Held> = reuse.then_some(&*held);
        let (mut elevon_guess_deg, mut engine_hint) =
            prev.map_or((f64::NAN, 0), |p| (p.elevon_deg, p.engine_hint));
        if let Some(a) = actuator {
            elevon_guess_deg = a.from_deg;
        }
        let same_alpha = prev.is_some_and(|p| p.alpha_rad.to_bits() == cmd.alpha_rad.to_bits());
        let v = kin.vel_m_s;
        let (phi, factor) = match cmd.throttle {
            ThrottleCommand::Phi(p) => (p.max(0.0), 1.0),
            ThrottleCommand::ThrottleFactor(f) => (1.0, f.max(0.0)),
            ThrottleCommand::Thrust(t) => (
                self.vehicle
                    .engine
                    .phi_for_thrust(mach, v, q, t.max(0.0))
                    .max(0.0),
                1.0,
            ),
        };
        // Thrust and fuel flow at this state: used by the trim and reused by the first RK4
        // stage (same function, same inputs as `eval_at`).
        let phi_seg = match prev {
            Some(p) if p.phi.to_bits() == phi.to_bits() => p.phi_seg,
            _ => self.vehicle.engine.phi_segment(phi),
        };
        let (thrust, mdot) = if self.config.propulsion && factor > 0.0 && phi > 0.0 {
            let (t, f) = self.vehicle.engine.thrust_and_fuel_flow_from(
                mach,
                v,
                q,
                phi_seg,
                &mut engine_hint,
            );
            (t * factor, f * factor)
        } else {
            (0.0, 0.0)
        };
        let (sin_a, cos_a) = match prev {
            Some(p) if same_alpha => (p.sin_a, p.cos_a),
            _ => cmd.alpha_rad.sin_cos(),
        };
        let trim_input = TrimInput {
            mach,
            alpha_rad: cmd.alpha_rad,
            q_pa: q,
            thrust_n: thrust,
            mass_kg: y.mass_kg,
            tvc: cmd.tvc,
        };
        // Continuous mode follows the trim branch of the previous stage; hold mode keeps the
        // root nearest 0 deg (its flights stay bit-identical).
        let tr = if self.config.guidance_mode == GuidanceMode::Continuous {
            self.vehicle.trim_sin_cos_continued(
                &trim_input,
                elevon_guess_deg,
                (sin_a, cos_a),
                actuator.map_or(f64::INFINITY, |a| a.max_move_deg),
            )
        } else {
            self.vehicle
                .trim_sin_cos(&trim_input, elevon_guess_deg, (sin_a, cos_a))
        };
        let eps = match cmd.tvc {
            TvcMode::Off => 0.0,
            _ => tr.eps_t_rad,
        };
        let same_eps = prev.is_some_and(|p| p.eps_t_rad.to_bits() == eps.to_bits());
        let (sin_ae, cos_ae) = match prev {
            _ if eps == 0.0 => (sin_a, cos_a),
            Some(p) if same_alpha && same_eps => (p.sin_ae, p.cos_ae),
            _ => (cmd.alpha_rad - eps).sin_cos(),
        };
        // cos(+-0) = 1 exactly: no call without TVC (same bits).
        let cos_e = match prev {
            _ if eps == 0.0 => 1.0,
            Some(p) if same_eps => p.cos_e,
            _ => eps.cos(),
        };
        // The held CL/CD nodes (and the Mach cell they belong to) depend only on the alpha
        // cell and the clamped elevon: kept when both are unchanged.
        let keep_lift_drag = prev.is_some_and(|p| {
            same_alpha
                && p.lift_drag.elevon_deg().to_bits() == clamp_elevon_deg(tr.elevon_deg).to_bits()
        });
        if !keep_lift_drag {
            held.lift_drag = self
                .vehicle
                .aero
                .hold_lift_drag_lazy(cmd.alpha_rad.to_degrees(), tr.elevon_deg);
        }
        *engine_out = (thrust, mdot);
        held.alpha_rad = cmd.alpha_rad;
        held.elevon_deg = tr.elevon_deg;
        held.eps_t_rad = eps;
        held.phi = phi;
        held.throttle_factor = factor;
        held.residual_moment_nm = tr.residual_moment_nm;
        held.sin_ae = sin_ae;
        held.cos_ae = cos_ae;
        held.sin_a = sin_a;
        held.cos_a = cos_a;
        held.cos_e = cos_e;
        held.phi_seg = phi_seg;
        held.engine_hint = engine_hint;
    }

    /// Derivative and flight quantities at `y` under held controls.
    #[inline]
    fn eval(&self, y: &State, held: &mut Held, on_ground: bool) -> Eval {
        let kin = Kinematics::of(y);
        let atm = self.atmosphere.density_and_speed_of_sound(kin.alt_m);
        self.eval_at(y, kin, atm, held, on_ground, None, None)
    }

    /// [`eval`](Self::eval) with the kinematics and atmosphere of `y` already evaluated, and
    /// optionally the thrust and fuel flow (`engine`) and the Mach number, dynamic pressure and
    /// heat rate (`flow`, the values this function computes).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn eval_at(
        &self,
        y: &State,
        kin: Kinematics,
        (rho, sound_m_s): (f64, f64),
        held: &mut Held,
        on_ground: bool,
        engine: Option<(f64, f64)>,
        flow: Option<(f64, f64, f64)>,
    ) -> Eval {
        let v = kin.vel_m_s;
        let (mach, q, qdot) = match flow {
            Some(f) => f,
            None => (
                v / sound_m_s,
                0.5 * rho * v * v,
                if self.config.aerodynamics {
                    heat_rate_w_m2(rho, v)
                } else {
                    0.0
                },
            ),
        };
        let (lift, drag) = if self.config.aerodynamics {
            let (cl, cd) = self
                .vehicle
                .aero
                .held_lift_drag_mut(&mut held.lift_drag, mach);
            let qs = q * S_REF_M2;
            (qs * cl, qs * cd)
        } else {
            (0.0, 0.0)
        };
        let (thrust, mdot) = if let Some(e) = engine {
            e
        } else if self.config.propulsion && held.throttle_factor > 0.0 && held.phi > 0.0 {
            let (t, f) = self.vehicle.engine.thrust_and_fuel_flow_from(
                mach,
                v,
                q,
                held.phi_seg,
                &mut held.engine_hint,
            );
            (t * held.throttle_factor, f * held.throttle_factor)
        } else {
            (0.0, 0.0)
        };
        let forces = BodyForces {
            lift_n: lift,
            drag_n: drag,
            thrust_n: thrust,
            alpha_rad: held.alpha_rad,
            eps_t_rad: held.eps_t_rad,
        };
        let f_i = inertial_force_sc(&kin, lift, drag, thrust, held.sin_ae, held.cos_ae);
        let mut a = self.gravity(&y.r_m) + f_i * (1.0 / y.mass_kg);
        let mut lifts_off = true;
        if on_ground {
            let (n, off) = runway_normal_accel(&kin, &y.v_m_s, &a);
            a += kin.r_hat * n;
            lifts_off = off;
        }
        Eval {
            d: StateDerivative {
                dr: y.v_m_s,
                dv: a,
                dm_kg_s: -mdot,
                dq_w_m2: qdot,
            },
            kin,
            forces,
            mach,
            q_pa: q,
            qdot_w_m2: qdot,
            n_a_g: (thrust * held.cos_e - drag * held.cos_a + lift * held.sin_a)
                / (y.mass_kg * G0_M_S2),
            fuel_flow_kg_s: mdot,
            lifts_off,
        }
    }

    #[inline]
    fn rk4(&self, y: &State, k1: &Eval, held: &mut Held, on_ground: bool, h: f64) -> State {
        let k2 = self.eval(&y.advanced(&k1.d, 0.5 * h), held, on_ground).d;
        let k3 = self.eval(&y.advanced(&k2, 0.5 * h), held, on_ground).d;
        let k4 = self.eval(&y.advanced(&k3, h), held, on_ground).d;
        dynamics::rk4_combine(y, &k1.d, &k2, &k3, &k4, h)
    }

    fn sample(
        &self,
        y: &State,
        sph: &SphericalState,
        held: &Held,
        e: &Eval,
        e_hat: f64,
        on_ground: bool,
    ) -> Sample {
        Sample {
            t_s: y.t_s,
            alt_m: sph.alt_m,
            vel_m_s: sph.vel_m_s,
            gamma_rad: sph.gamma_rad,
            chi_rad: sph.chi_rad,
            lon_rad: sph.lon_rad,
            lat_rad: sph.lat_rad,
            alpha_rad: held.alpha_rad,
            elevon_deg: held.elevon_deg,
            eps_t_rad: held.eps_t_rad,
            phi: held.phi,
            throttle_factor: held.throttle_factor,
            thrust_n: e.forces.thrust_n,
            fuel_flow_kg_s: e.fuel_flow_kg_s,
            drag_n: e.forces.drag_n,
            lift_n: e.forces.lift_n,
            q_pa: e.q_pa,
            qdot_w_m2: e.qdot_w_m2,
            n_a_g: e.n_a_g,
            mass_kg: y.mass_kg,
            e_hat,
            heat_load_j_m2: y.heat_load_j_m2,
            mach: e.mach,
            residual_moment_nm: held.residual_moment_nm,
            on_ground,
        }
    }

    /// Event function (>= 0 means the event has happened), or None if not active.
    fn event_value(
        &self,
        ev: Event,
        y: &State,
        stop: &StopConditions,
        flags: &Flags,
    ) -> Option<f64> {
        event_value_kin(ev, &Kinematics::of(y), y.mass_kg, stop, flags)
    }

    /// The start of every flight (hold or continuous mode): the runway flags, the initial
    /// state (projected onto the runway when it starts there) and the trim of the law's
    /// initial command.
    fn flight_start(
        &self,
        initial: &State,
        guidance: &dyn Guidance,
        stop: &StopConditions,
    ) -> Result<(State, Flags, Held), String> {
        let mut y = *initial;
        let kin0 = Kinematics::of(&y);
        let mut flags = Flags {
            on_ground: false,
            airborne: !stop.runway || kin0.alt_m > stop.liftoff_clearance_m,
            gamma_armed: stop.arms_gamma_check(kin0.alt_m, kin0.vel_m_s),
        };
        if stop.runway && kin0.alt_m <= 1e-6 {
            y = project_to_runway(&y);
            flags.on_ground = true;
        }
        let cmd0 = guidance.initial_command();
        if !cmd0.is_finite() {
            return Err("initial guidance command is not finite".into());
        }
        let held = self.trim(&y, &cmd0);
        Ok((y, flags, held))
    }

    /// Fraction theta in (0, 1] of the step `h` from `y` at which event `ev` occurs
    /// (Illinois method on g(RK4(y, theta h)) = 0).
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &self,
        ev: Event,
        y: &State,
        k1: &Eval,
        held: &mut Held,
        flags: Flags,
        stop: &StopConditions,
        h: f64,
    ) -> f64 {
        let mut g = |theta: f64| -> f64 {
            let s = self.rk4(y, k1, held, flags.on_ground, theta * h);
            self.event_value(ev, &s, stop, &flags).unwrap_or(0.0)
        };
        let fa = match self.event_value(ev, y, stop, &flags) {
            Some(v) => v,
            None => return 1.0,
        };
        if fa >= 0.0 {
            return 0.0;
        }
        illinois(fa, &mut g, ZeroExit::Bracket)
    }
}

/// What [`illinois`] returns when an iterate meets |g| < 1e-9.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum ZeroExit {
    /// The end b of the bracket (hold mode, fitness versions 1 and 2). A defect kept for
    /// bit-identity with the stored runs: when the iterates converge from below (g < 0)
    /// before any reaches g >= 0, b is still 1 and the flight stops at the end of the step,
    /// past the event (the stored gamma-law hold best of seed 3176319168: t_f 0.33 s, h_f
    /// 6 m and fuel 1.4 kg late). To be fixed with the next fitness version.
    Bracket,
    /// The iterate itself (continuous mode from revision 4).
    Iterate,
}

/// The Illinois (modified regula falsi) method on theta in (0, 1] for an event function `g` of
/// the step fraction with g(0) = `fa` < 0 <= g(1): the end b of the final bracket, where the
/// event has happened (1 when g is not finite at the ends), or an iterate with |g| < 1e-9
/// ([`ZeroExit`]).
pub(crate) fn illinois(mut fa: f64, g: &mut dyn FnMut(f64) -> f64, exit: ZeroExit) -> f64 {
    let mut a = 0.0;
    let mut b = 1.0;
    let mut fb = g(1.0);
    if !(fb.is_finite() && fa.is_finite()) {
        return 1.0;
    }
    let mut side = 0i32;
    for _ in 0..60 {
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c.is_finite() && c > a && c < b {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = g(c);
        if !fc.is_finite() {
            break;
        }
        if fc >= 0.0 {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        if fc.abs() < 1e-9 && exit == ZeroExit::Iterate {
            return c;
        }
        if (b - a) < 1e-12 || fc.abs() < 1e-9 {
            break;
        }
    }
    b
}

/// Event function from precomputed kinematics (>= 0 means the event has happened).
#[inline(always)]
fn event_value_kin(
    ev: Event,
    kin: &Kinematics,
    mass_kg: f64,
    stop: &StopConditions,
    flags: &Flags,
) -> Option<f64> {
    match ev {
        Event::Velocity => stop.target_vel_m_s.map(|v| kin.vel_m_s - v),
        Event::Energy => stop
            .target_e_hat
            .map(|e| specific_energy_j_kg(kin.alt_m, kin.vel_m_s) / stop.e_final_j_kg - e),
        Event::Altitude => stop.target_alt_m.map(|h| kin.alt_m - h),
        Event::Crash => (flags.airborne).then_some(stop.min_alt_m - kin.alt_m),
        Event::Fuel => Some(stop.dry_mass_kg - mass_kg),
        Event::Gamma => {
            (stop.stop_on_gamma_negative && flags.gamma_armed).then_some(-kin.sin_gamma)
        }
    }
}

/// A tie between stop events resolves to the target stop: when the flight stops for another
/// event (gamma < 0, a crash, fuel, ...) at a state that has also reached a target (velocity,
/// energy, altitude), the reason is the target. A pull-up whose apex is at 408,000.0006 m has
/// reached 408 km. Only the reason changes, never the state.
fn target_wins_tie(ev: Event, y_end: &State, stop: &StopConditions, flags: &Flags) -> StopReason {
    if matches!(ev, Event::Velocity | Event::Energy | Event::Altitude) {
        return ev.reason();
    }
    let kin = Kinematics::of(y_end);
    [Event::Velocity, Event::Energy, Event::Altitude]
        .into_iter()
        .find(|&t| event_value_kin(t, &kin, y_end.mass_kg, stop, flags).is_some_and(|g| g >= 0.0))
        .map_or(ev.reason(), Event::reason)
}

/// Replaces non-finite components by 0 (so a failed trajectory still carries finite numbers).
fn sanitize_state(s: &State) -> State {
    let f = |x: f64| if x.is_finite() { x } else { 0.0 };
    State {
        t_s: f(s.t_s),
        r_m: s.r_m.map(f),
        v_m_s: s.v_m_s.map(f),
        mass_kg: f(s.mass_kg),
        heat_load_j_m2: f(s.heat_load_j_m2),
    }
}

/// Earth rotation rate (re-exported for guidance laws), rad/s.
pub const OMEGA_E: f64 = OMEGA_E_RAD_S;
/// Equatorial radius (re-exported), m.
pub const R_E: f64 = R_E_M;
