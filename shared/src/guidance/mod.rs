//! Guidance: control nodes over the normalised energy state, monotone Hermite interpolation,
//! the nine parameter sets of the thesis Table 4.1, the throttle law (Eq 4.36-4.40) and the
//! reference guidance of MODEL.md (gamma-alpha steering, Eq 4.33-4.34).
//!
//! A [`Guidance`] is called by the propagator once per guidance step with a [`GuidanceInput`]
//! (the current state and the forces under the command held so far) and returns a
//! [`GuidanceCommand`] that is held constant until the next guidance step (zero-order hold).
//! Pure: no I/O, no allocation per call.

pub mod closed_loop;
pub mod error;
pub mod hermite;
pub mod interface;
pub mod mission;
pub mod node;
pub mod reference;
pub mod throttle;

pub use closed_loop::{NodeSteering, Steering};
pub use error::GuidanceError;
pub use hermite::MonotoneHermite;
pub use interface::{
    ConstantGuidance, Guidance, GuidanceCommand, GuidanceInput, GuidanceMode, ThrottleCommand,
    MAX_CONTROLLER_STATES,
};
pub use mission::{MissionEvent, MissionGuidance, MissionLeg};
pub use node::{
    ControlParam, NodeGuidance, NodeLayout, NodeValues, ParameterSet, ThrustDirection,
    ThrustMagnitude, E_HAT_DUPLICATE_TOL,
};
pub use throttle::{ThrottleLaw, ThrottleLimits};
