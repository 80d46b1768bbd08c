//! The flight phases (thesis section 7.7) and the whole mission: names, initial states (the
//! optimisation's and MODEL.md's reference cases), targets and stop conditions.

use crate::dynamics::{self, SphericalState, State};
use crate::env::constants::*;
use crate::env::relative_circular_speed_m_s;
use crate::propagation::{specific_energy_j_kg, StopConditions, ORBIT_ALT_M};
use serde::{Deserialize, Serialize};

/// Flight phase (thesis section 7.7) or the whole mission.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    TakeOff,
    Acceleration,
    PullUp,
    Mission,
}

/// Unknown phase name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown phase {0:?} (expected take-off, acceleration, pull-up or mission)")]
pub struct PhaseParseError(pub String);

impl Phase {
    pub const ALL: [Phase; 4] = [
        Phase::TakeOff,
        Phase::Acceleration,
        Phase::PullUp,
        Phase::Mission,
    ];

    /// Parses `take-off | acceleration | pull-up | mission` (also `takeoff`, `pullup`).
    pub fn parse(s: &str) -> Result<Self, PhaseParseError> {
        match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "take-off" | "takeoff" => Ok(Phase::TakeOff),
            "acceleration" | "atmospheric-acceleration" => Ok(Phase::Acceleration),
            "pull-up" | "pullup" => Ok(Phase::PullUp),
            "mission" => Ok(Phase::Mission),
            _ => Err(PhaseParseError(s.to_string())),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Phase::TakeOff => "take-off",
            Phase::Acceleration => "acceleration",
            Phase::PullUp => "pull-up",
            Phase::Mission => "mission",
        }
    }

    /// Initial spherical state and mass of the phase's optimisation problem (Tables 7.12, 7.14,
    /// 7.16; the mission starts like the take-off). Equator, heading east, t = 0.
    pub fn initial_spherical(&self) -> (SphericalState, f64) {
        let east = std::f64::consts::FRAC_PI_2;
        let s = |alt_m: f64, vel_m_s: f64, gamma_deg: f64| SphericalState {
            alt_m,
            vel_m_s,
            gamma_rad: gamma_deg.to_radians(),
            chi_rad: east,
            lon_rad: 0.0,
            lat_rad: 0.0,
        };
        match self {
            Phase::TakeOff | Phase::Mission => (s(0.0, 170.0, 0.1), M0_TAKEOFF_KG),
            Phase::Acceleration => (s(350.0, 220.0, 25.0), 135_563.0),
            Phase::PullUp => (s(48_000.0, 7_000.0, 0.1), 71_525.0),
        }
    }

    /// Initial state of the phase's optimisation problem ([`Phase::initial_spherical`]).
    pub fn initial_state(&self) -> State {
        let (sph, m) = self.initial_spherical();
        dynamics::from_spherical(&sph, 0.0, m)
    }

    /// Initial state of the MODEL.md reference case: equal to [`Phase::initial_state`] except
    /// for the pull-up check of Table 6.1 row 1 (V 7,000 m/s, h 47,542 m, m 71,174 kg,
    /// gamma 0.12 deg).
    pub fn reference_initial_state(&self) -> State {
        match self {
            Phase::PullUp => {
                let sph = SphericalState {
                    alt_m: 47_542.0,
                    vel_m_s: 7_000.0,
                    gamma_rad: 0.12f64.to_radians(),
                    chi_rad: std::f64::consts::FRAC_PI_2,
                    lon_rad: 0.0,
                    lat_rad: 0.0,
                };
                dynamics::from_spherical(&sph, 0.0, 71_174.0)
            }
            _ => self.initial_state(),
        }
    }

    /// Target altitude and relative velocity of the phase (Tables 7.12, 7.14, 7.16; the
    /// orbit velocity is the relative circular speed at 408 km, MODEL.md).
    pub fn target(&self) -> (f64, f64) {
        match self {
            Phase::TakeOff => (350.0, 220.0),
            Phase::Acceleration => (48_000.0, 7_000.0),
            Phase::PullUp | Phase::Mission => {
                (ORBIT_ALT_M, relative_circular_speed_m_s(ORBIT_ALT_M))
            }
        }
    }

    /// E_final = g0 h_f + V_f^2 / 2 of the phase target, J/kg.
    pub fn e_final_j_kg(&self) -> f64 {
        let (h, v) = self.target();
        specific_energy_j_kg(h, v)
    }

    /// Stop conditions of the phase: take-off and acceleration stop at the target velocity
    /// (thesis L3271: the velocity is a stop condition for these phases), the pull-up stops
    /// when gamma < 0 or the orbit altitude is reached, the mission at the orbit altitude or
    /// when gamma < 0 once the pull-up velocity (7,000 m/s) has been reached.
    pub fn stop_conditions(&self) -> StopConditions {
        let base = StopConditions {
            e_final_j_kg: self.e_final_j_kg(),
            ..StopConditions::default()
        };
        match self {
            Phase::TakeOff => StopConditions {
                target_vel_m_s: Some(self.target().1),
                runway: true,
                ..base
            },
            Phase::Acceleration => StopConditions {
                target_vel_m_s: Some(self.target().1),
                ..base
            },
            Phase::PullUp => StopConditions {
                target_alt_m: Some(ORBIT_ALT_M),
                stop_on_gamma_negative: true,
                ..base
            },
            Phase::Mission => StopConditions {
                target_alt_m: Some(ORBIT_ALT_M),
                stop_on_gamma_negative: true,
                gamma_check_arm_vel_m_s: 7_000.0,
                runway: true,
                ..base
            },
        }
    }
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default stop conditions carry the acceleration phase's E_final (written out in
    /// propagation.rs, which does not depend on the phases).
    #[test]
    fn default_stop_energy_is_the_acceleration_target() {
        assert_eq!(
            StopConditions::default().e_final_j_kg.to_bits(),
            Phase::Acceleration.e_final_j_kg().to_bits()
        );
    }
}
