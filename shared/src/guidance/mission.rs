//! The whole-mission guidance (issue #24, thesis section 8.2's recommendations): take-off,
//! atmospheric acceleration and pull-up flown as ONE propagation, each leg a node guidance over
//! its own normalised energy, switching where the specific energy reaches the leg's end energy,
//! then an engine cut-off and a coast to the orbit altitude.
//!
//! - **Consecutive legs, continuous controls.** Leg k's node E_hat is E / E_k with E_k its end
//!   energy; it ends at E_hat = 1, where its last node lies. That node is shared: the next leg's
//!   fixed first node has the same values, and both interpolants have zero slope there
//!   ([`MonotoneHermite::with_flat_ends`]), so every node parameter is continuous with a
//!   continuous (zero) derivative across the boundary. The controller states carry over: in
//!   continuous mode the legs share the state vector `z` (throttle-law integrals, the gamma
//!   error integral, the angle of attack); in hold mode the next leg takes over the previous
//!   leg's integrators ([`ThrottleLaw::carry_state_from`]).
//! - **Engine cut-off.** In the last leg, once the dynamic pressure falls below `cutoff_q_pa`
//!   (a decision variable of the problem) the engine stops for good: phi 0, no TVC, and the
//!   angle of attack decays from its value at the cut-off to 0 with the time constant
//!   [`COAST_ALPHA_TAU_S`] (continuous in time, so the rate-limited elevon can follow it).
//! - The switches are latches (hold mode: at a guidance step; continuous mode: at the start of an
//!   integration step, located by the adaptive integrator through
//!   [`Guidance::continuous_latch_event`]).

use super::interface::{Guidance, GuidanceCommand, GuidanceInput, ThrottleCommand};
use super::node::NodeGuidance;
use crate::dynamics::specific_energy_j_kg;
use crate::vehicle::TvcMode;

/// Time constant of the angle of attack's decay to 0 after the engine cut-off, s (the elevon,
/// rate-limited to 20 deg/s in continuous mode, follows 12 deg / 2 s = 6 deg/s).
pub const COAST_ALPHA_TAU_S: f64 = 2.0;

/// One leg of the mission guidance.
#[derive(Clone, Debug)]
pub struct MissionLeg {
    pub guidance: NodeGuidance,
    /// End energy E_k of the leg (its E_hat = E / E_k), J/kg.
    pub e_end_j_kg: f64,
    /// F_TVC held constant (TVC-S2), if the leg's parameter set has no TVC parameter.
    pub fixed_ftvc: Option<f64>,
}

/// A switch of the mission guidance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissionEvent {
    /// Time of the switch, s.
    pub t_s: f64,
    /// 1 = the second leg began, 2 = the third, ...; `usize::MAX` = engine cut-off.
    pub what: usize,
}

/// The mission guidance: legs in sequence, then the coast.
#[derive(Clone, Debug)]
pub struct MissionGuidance {
    legs: Vec<MissionLeg>,
    stage: usize,
    cutoff_q_pa: f64,
    /// (t, alpha) at the cut-off once the engine has stopped.
    coast: Option<(f64, f64)>,
    /// The switches, in time order.
    pub events: Vec<MissionEvent>,
}

impl MissionGuidance {
    /// Legs in flight order (at least one) and the cut-off dynamic pressure of the last leg.
    pub fn new(legs: Vec<MissionLeg>, cutoff_q_pa: f64) -> Self {
        Self {
            legs,
            stage: 0,
            cutoff_q_pa,
            coast: None,
            events: Vec::new(),
        }
    }

    /// Index of the active leg.
    pub fn stage(&self) -> usize {
        self.stage
    }

    /// Whether the engine has been cut off.
    pub fn coasting(&self) -> bool {
        self.coast.is_some()
    }

    fn last(&self) -> usize {
        self.legs.len().saturating_sub(1)
    }

    /// The latches at `u`: leg switches by energy, then the cut-off in the last leg. Hold mode
    /// also carries the integrators over to the next leg.
    fn update_latches(&mut self, u: &GuidanceInput<'_>, e: f64) {
        if self.coast.is_some() {
            return;
        }
        while self.stage < self.last() && e >= self.legs[self.stage].e_end_j_kg {
            let (done, next) = self.legs.split_at_mut(self.stage + 1);
            let prev = &done[self.stage].guidance;
            let g = &mut next[0].guidance;
            g.law.carry_state_from(&prev.law);
            g.steer.integral_rad_s = prev.steer.integral_rad_s;
            g.steer.trim_cut = prev.steer.trim_cut;
            g.steer.alpha0_rad = u.alpha_rad;
            self.stage += 1;
            self.events.push(MissionEvent {
                t_s: u.t_s,
                what: self.stage,
            });
        }
        if self.stage == self.last() && u.q_pa < self.cutoff_q_pa && !u.on_ground {
            self.coast = Some((u.t_s, u.alpha_rad));
            self.events.push(MissionEvent {
                t_s: u.t_s,
                what: usize::MAX,
            });
        }
    }

    /// The active leg's input at specific energy `e`: E_hat over the leg's end energy.
    fn leg_input<'a>(&self, u: &GuidanceInput<'a>, e: f64) -> GuidanceInput<'a> {
        let mut v = *u;
        v.e_hat = e / self.legs[self.stage].e_end_j_kg;
        v
    }

    fn coast_command(&self, t_s: f64) -> Option<GuidanceCommand> {
        self.coast.map(|(t0, a0)| GuidanceCommand {
            alpha_rad: a0 * (-(t_s - t0).max(0.0) / COAST_ALPHA_TAU_S).exp(),
            throttle: ThrottleCommand::Phi(0.0),
            tvc: TvcMode::Off,
        })
    }

    fn with_ftvc(&self, mut c: GuidanceCommand) -> GuidanceCommand {
        if let Some(fraction) = self.legs[self.stage].fixed_ftvc {
            c.tvc = TvcMode::Ftvc { fraction };
        }
        c
    }
}

impl Guidance for MissionGuidance {
    fn command(&mut self, u: &GuidanceInput<'_>) -> GuidanceCommand {
        let e = specific_energy_j_kg(u.sph.alt_m, u.sph.vel_m_s);
        self.update_latches(u, e);
        if let Some(c) = self.coast_command(u.t_s) {
            return c;
        }
        let v = self.leg_input(u, e);
        let c = self.legs[self.stage].guidance.command(&v);
        self.with_ftvc(c)
    }

    fn needs_forces(&self) -> bool {
        self.legs.iter().any(|l| l.guidance.needs_forces())
    }

    fn needs_thrust_max_and_gravity(&self) -> bool {
        self.legs
            .iter()
            .any(|l| l.guidance.needs_forces() && l.guidance.needs_thrust_max_and_gravity())
    }

    fn supports_continuous(&self) -> bool {
        true
    }

    fn continuous_states(&self) -> usize {
        self.legs
            .iter()
            .map(|l| l.guidance.continuous_states())
            .max()
            .unwrap_or(0)
    }

    fn continuous_algebraic(&self) -> bool {
        self.legs.iter().any(|l| l.guidance.continuous_algebraic())
    }

    fn continuous_state_floors(&self, floors: &mut [f64]) {
        if let Some(l) = self.legs.first() {
            l.guidance.continuous_state_floors(floors)
        }
    }

    fn continuous_init(&mut self, input: &GuidanceInput<'_>, z: &mut [f64]) {
        let e = specific_energy_j_kg(input.sph.alt_m, input.sph.vel_m_s);
        let v = self.leg_input(input, e);
        self.legs[self.stage].guidance.continuous_init(&v, z)
    }

    fn continuous_step_start(&mut self, input: &GuidanceInput<'_>, _z: &[f64]) {
        self.update_latches(
            input,
            specific_energy_j_kg(input.sph.alt_m, input.sph.vel_m_s),
        );
    }

    /// The next switch: the active leg's end energy (E_hat - 1 of the leg), or in the last leg
    /// the cut-off (cutoff_q - q); none once coasting.
    fn continuous_latch_event(&self, u: &GuidanceInput<'_>) -> Option<f64> {
        if self.coast.is_some() {
            return None;
        }
        if self.stage < self.last() {
            let e = specific_energy_j_kg(u.sph.alt_m, u.sph.vel_m_s);
            Some(e / self.legs[self.stage].e_end_j_kg - 1.0)
        } else if u.on_ground {
            None
        } else {
            Some(self.cutoff_q_pa - u.q_pa)
        }
    }

    fn command_continuous(
        &mut self,
        input: &GuidanceInput<'_>,
        z: &[f64],
        dz: &mut [f64],
    ) -> GuidanceCommand {
        if let Some(c) = self.coast_command(input.t_s) {
            // The controller states stop (dz stays 0).
            return c;
        }
        let v = self.leg_input(
            input,
            specific_energy_j_kg(input.sph.alt_m, input.sph.vel_m_s),
        );
        let c = self.legs[self.stage].guidance.command_continuous(&v, z, dz);
        self.with_ftvc(c)
    }

    fn initial_command(&self) -> GuidanceCommand {
        let c = self.legs[0].guidance.initial_command();
        match self.legs[0].fixed_ftvc {
            Some(fraction) => GuidanceCommand {
                tvc: TvcMode::Ftvc { fraction },
                ..c
            },
            None => c,
        }
    }
}
