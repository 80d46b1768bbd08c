//! The interface between the propagator and a guidance law: what a law sees at a guidance step
//! ([`GuidanceInput`]), what it commands ([`GuidanceCommand`]), the [`Guidance`] trait, the
//! guidance modes, and a constant guidance.

use crate::dynamics::SphericalState;
use crate::vehicle::{TvcMode, Vehicle};
use serde::{Deserialize, Serialize};

/// Everything a guidance law may use at a guidance step. Forces are those of the command held
/// since the previous guidance step, evaluated at the current state - unless the guidance's
/// [`Guidance::needs_forces`] is false: then `thrust_n`, `drag_n`, `lift_n` and `n_a_g` are
/// those of the previous guidance step's sample, `thrust_max_n` is that sample's thrust and
/// `gravity_m_s2` is the point-mass value mu / r^2 (saves a force evaluation per step). When it
/// needs the forces but not [`Guidance::needs_thrust_max_and_gravity`] (on the ground and at
/// the first step these are always evaluated), `thrust_max_n` is NaN and `gravity_m_s2` the
/// point-mass value.
#[derive(Clone, Copy, Debug)]
pub struct GuidanceInput<'a> {
    /// Time since the start of the propagation, s.
    pub t_s: f64,
    /// Guidance step, s (time until the next guidance call).
    pub dt_s: f64,
    /// Rotating spherical state.
    pub sph: SphericalState,
    /// Distance from the Earth's centre, m.
    pub radius_m: f64,
    pub mass_kg: f64,
    /// Normalised energy E / E_final with E = g0 h + V^2 / 2 (Eq 4.41, V relative).
    pub e_hat: f64,
    pub mach: f64,
    pub q_pa: f64,
    pub qdot_w_m2: f64,
    /// Axial load factor (MODEL.md definition), g0 units.
    pub n_a_g: f64,
    pub density_kg_m3: f64,
    /// H_s = -rho / (d rho / dh), m.
    pub density_scale_height_m: f64,
    /// Magnitude of the radial gravity component, m/s^2.
    pub gravity_m_s2: f64,
    /// Thrust of the held command at this state, N.
    pub thrust_n: f64,
    /// Thrust at phi = 1 at this state, N.
    pub thrust_max_n: f64,
    pub drag_n: f64,
    pub lift_n: f64,
    /// Held angle of attack, rad.
    pub alpha_rad: f64,
    /// Held elevon deflection (the trim of the held command), deg.
    pub elevon_deg: f64,
    /// Held thrust-elevation angle, rad.
    pub eps_t_rad: f64,
    /// Held equivalence ratio.
    pub phi: f64,
    /// True while the vehicle rolls on the runway.
    pub on_ground: bool,
    /// The vehicle models (engine inversion, trim) for guidance laws that need them.
    pub vehicle: &'a Vehicle,
}

/// Thrust-magnitude command.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrottleCommand {
    /// Equivalence ratio.
    Phi(f64),
    /// Throttle factor: thrust = F_T * T(phi = 1), fuel flow scaled alike.
    ThrottleFactor(f64),
    /// Thrust in newtons, converted to phi by inverting the engine model at the guidance step.
    Thrust(f64),
}

impl ThrottleCommand {
    fn value(&self) -> f64 {
        match *self {
            ThrottleCommand::Phi(v)
            | ThrottleCommand::ThrottleFactor(v)
            | ThrottleCommand::Thrust(v) => v,
        }
    }
}

/// The command held over one guidance step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GuidanceCommand {
    pub alpha_rad: f64,
    pub throttle: ThrottleCommand,
    pub tvc: TvcMode,
}

impl GuidanceCommand {
    /// True when every number in the command is finite.
    pub fn is_finite(&self) -> bool {
        let tvc_ok = match self.tvc {
            TvcMode::Off => true,
            TvcMode::EpsT { eps_t_rad } => eps_t_rad.is_finite(),
            TvcMode::Ftvc { fraction } => fraction.is_finite(),
        };
        self.alpha_rad.is_finite() && self.throttle.value().is_finite() && tvc_ok
    }
}

/// A guidance law. Stateful laws (integrators) are created fresh for every trajectory.
pub trait Guidance {
    /// Command at this guidance step.
    fn command(&mut self, input: &GuidanceInput<'_>) -> GuidanceCommand;

    /// Whether [`command`](Self::command) reads the force fields of [`GuidanceInput`]
    /// (thrust, drag, lift, n_a, thrust_max, gravity). Default true; a law that returns false
    /// gets cheaper stale values (see [`GuidanceInput`]).
    fn needs_forces(&self) -> bool {
        true
    }

    /// Whether the law reads the longitude, latitude or heading of [`GuidanceInput::sph`]
    /// (the reference laws' gamma-alpha steering: MODEL.md's Earth-rotation terms). Default
    /// false: the fast evaluation path and the inner stages of continuous mode then give them
    /// as 0 (saves their trigonometry); true: every command gets them.
    fn needs_angles(&self) -> bool {
        false
    }

    /// Whether [`command`](Self::command) reads `thrust_max_n` and `gravity_m_s2` when it
    /// [needs the forces](Self::needs_forces). Default true; a law that returns false gets
    /// `thrust_max_n = NaN` and the point-mass `gravity_m_s2` of the stale case (saves an
    /// engine evaluation and the J2 gravity per guidance step).
    fn needs_thrust_max_and_gravity(&self) -> bool {
        true
    }

    /// Command assumed to be held before the first guidance step (used to evaluate the forces
    /// given to the first [`command`](Self::command) call). Default: alpha 0, phi 1, no TVC.
    fn initial_command(&self) -> GuidanceCommand {
        GuidanceCommand {
            alpha_rad: 0.0,
            throttle: ThrottleCommand::Phi(1.0),
            tvc: TvcMode::Off,
        }
    }

    // ---- continuous guidance (`GuidanceMode::Continuous`) ----
    //
    // The law is evaluated at every integrator stage from that stage's state; its controller
    // states (integrators, filters) are integrated with the vehicle state: the propagator
    // passes them as `z` and integrates the `dz` the law writes. The input's forces are those
    // of the controls evaluated at the previous stage (the provisional controls), at this
    // stage's state.

    /// Whether the law can be flown in continuous mode. Default: false (a stateful law whose
    /// `command` updates integrators per guidance step must implement the methods below).
    fn supports_continuous(&self) -> bool {
        false
    }

    /// Number of controller states (at most [`MAX_CONTROLLER_STATES`]).
    fn continuous_states(&self) -> usize {
        0
    }

    /// Error floors of the controller states for the adaptive integrator: a state's local
    /// error is measured against `tolerance * (|z| + floor)`, so the floor is the size of a
    /// change that matters (of the order of what moves the command by its own size).
    /// Default: 1 for every state.
    fn continuous_state_floors(&self, floors: &mut [f64]) {
        floors.fill(1.0);
    }

    /// Initial controller states, from the input at the initial state.
    fn continuous_init(&mut self, _input: &GuidanceInput<'_>, _z: &mut [f64]) {}

    /// Discrete latches (switches that happen once), updated once per integration step at its
    /// start state, never inside a step.
    fn continuous_step_start(&mut self, _input: &GuidanceInput<'_>, _z: &[f64]) {}

    /// A value that becomes >= 0 where `continuous_step_start` would switch a latch at
    /// `input` (None: no latch pending). The adaptive integrator, whose steps can be seconds
    /// long, locates that crossing on its dense output and ends the step there, so that the
    /// latch switches at its time and not at the end of a long step. Default: None.
    fn continuous_latch_event(&self, _input: &GuidanceInput<'_>) -> Option<f64> {
        None
    }

    /// Whether the continuous command depends on the forces of the controls (lift, drag,
    /// thrust, n_a of the input), so that the propagator solves the algebraic loop at each
    /// stage by repeating command, trim and forces until the controls settle. Default: whether
    /// the law [needs the forces](Self::needs_forces).
    fn continuous_algebraic(&self) -> bool {
        self.needs_forces()
    }

    /// The command at this stage for controller states `z`; writes dz/dt into `dz` (zeroed by
    /// the caller). The result must depend only on `input`, `z` and the latches (caches that
    /// never change a result are allowed). Default: the stateless `command`.
    fn command_continuous(
        &mut self,
        input: &GuidanceInput<'_>,
        _z: &[f64],
        _dz: &mut [f64],
    ) -> GuidanceCommand {
        self.command(input)
    }
}

/// Largest number of controller states of a guidance law in continuous mode.
pub const MAX_CONTROLLER_STATES: usize = 8;

/// When the guidance law is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GuidanceMode {
    /// Once per guidance step, the command and its trim held over the step (zero-order hold;
    /// the thesis's method, Appendix B).
    #[default]
    Hold,
    /// At every integrator stage from that stage's state, trimmed there; controller integrator
    /// states are integrated as states. The guidance step is not used.
    Continuous,
}

impl GuidanceMode {
    /// Parses `hold` or `continuous`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "hold" => Ok(Self::Hold),
            "continuous" => Ok(Self::Continuous),
            other => Err(format!(
                "unknown guidance mode `{other}` (expected hold or continuous)"
            )),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Self::Hold => "hold",
            Self::Continuous => "continuous",
        }
    }
}

/// A guidance that holds one command forever (tests, ballistic flight).
#[derive(Clone, Copy, Debug)]
pub struct ConstantGuidance(pub GuidanceCommand);

impl ConstantGuidance {
    /// alpha 0, no thrust, no TVC.
    pub fn ballistic() -> Self {
        Self(GuidanceCommand {
            alpha_rad: 0.0,
            throttle: ThrottleCommand::Phi(0.0),
            tvc: TvcMode::Off,
        })
    }
}

impl Guidance for ConstantGuidance {
    fn command(&mut self, _input: &GuidanceInput<'_>) -> GuidanceCommand {
        self.0
    }
    fn supports_continuous(&self) -> bool {
        true
    }
    fn needs_forces(&self) -> bool {
        false
    }
    fn initial_command(&self) -> GuidanceCommand {
        self.0
    }
}
