//! All nine parameter sets of thesis Table 4.1 fly through the propagator, and each thrust
//! setting means what section 3.2.1 / 6.3.1 says: F_T scales the phi = 1 thrust and fuel flow,
//! eps_T is applied as commanded, F_TVC takes part of the trim off the elevons, the throttle
//! law keeps phi inside its clamp.

use ascent_shared::guidance::{
    ControlParam, NodeLayout, NodeValues, ParameterSet, ThrottleLimits, ThrustDirection,
    ThrustMagnitude,
};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Simulator, StopReason, Trajectory};

fn sim() -> Simulator {
    Simulator::new(PropagationConfig {
        max_time_s: 20.0,
        ..PropagationConfig::default()
    })
}

/// Constant node values: every free node at (E_hat spread, alpha, magnitude, direction).
fn fly(sim: &Simulator, set: ParameterSet, alpha_rad: f64, mag: f64, dir: f64) -> Trajectory {
    let phase = Phase::Acceleration;
    let layout = NodeLayout::new(set, 4).unwrap();
    let nf = layout.n_free();
    let mut x = Vec::new();
    for (k, p) in set.params().iter().enumerate() {
        for i in 0..nf {
            x.push(match k {
                0 => 0.2 + 0.25 * i as f64,
                1 => alpha_rad,
                _ => match p {
                    ControlParam::Phi | ControlParam::ThrottleFactor => mag,
                    _ => dir,
                },
            });
        }
    }
    let initial = NodeValues {
        e_hat: 0.0003,
        alpha_rad,
        magnitude: mag,
        direction: dir,
    };
    let limits = ThrottleLimits::default();
    let mut g = layout.decode_with(&x, &initial, limits).unwrap();
    sim.propagate(&phase.initial_state(), &mut g, &phase.stop_conditions())
}

#[test]
fn all_nine_sets_fly() {
    let sim = sim();
    for set in ParameterSet::ALL {
        let dir = match set.direction {
            ThrustDirection::NoTvc => 0.0,
            ThrustDirection::EpsT => (-3f64).to_radians(),
            ThrustDirection::Ftvc => 0.5,
        };
        let t = fly(&sim, set, 5f64.to_radians(), 0.9, dir);
        assert_eq!(t.stop_reason, StopReason::TimeLimit, "{set}");
        assert_eq!(t.samples.len(), 101, "{set}");
        assert!(t.samples.iter().all(|s| s.is_finite()), "{set}");
        for s in &t.samples {
            match set.magnitude {
                ThrustMagnitude::Phi => assert!((s.phi - 0.9).abs() < 1e-12),
                ThrustMagnitude::ThrottleFactor => {
                    assert_eq!(s.phi, 1.0);
                    assert!((s.throttle_factor - 0.9).abs() < 1e-12);
                }
                ThrustMagnitude::ThrottleLaw => assert!(s.phi >= 0.4 && s.phi <= 1.0),
            }
            if set.direction == ThrustDirection::EpsT {
                assert!((s.eps_t_rad - dir).abs() < 1e-12, "{set}: {}", s.eps_t_rad);
            }
            if set.direction == ThrustDirection::NoTvc {
                assert_eq!(s.eps_t_rad, 0.0);
            }
        }
    }
}

/// F_T = 0.6 gives 0.6 times the phi = 1 thrust and fuel flow at the same state (1e-12).
#[test]
fn throttle_factor_scales_phi_1_thrust_and_fuel_flow() {
    let sim = sim();
    let a = fly(
        &sim,
        ParameterSet::parse("alpha-ft").unwrap(),
        0.08,
        0.6,
        0.0,
    );
    let b = fly(
        &sim,
        ParameterSet::parse("alpha-phi").unwrap(),
        0.08,
        1.0,
        0.0,
    );
    let (sa, sb) = (a.samples[0], b.samples[0]);
    assert!((sa.thrust_n / sb.thrust_n - 0.6).abs() < 1e-12);
    assert!((sa.fuel_flow_kg_s / sb.fuel_flow_kg_s - 0.6).abs() < 1e-12);
}

/// F_TVC = 0.5 moves part of the trim moment to the thrust vector: smaller elevon deflection
/// than without TVC at the same state, with a non-zero eps_T.
#[test]
fn ftvc_reduces_the_elevon_deflection() {
    let sim = sim();
    let a = fly(
        &sim,
        ParameterSet::parse("alpha-phi-ftvc").unwrap(),
        0.08,
        1.0,
        0.5,
    );
    let b = fly(
        &sim,
        ParameterSet::parse("alpha-phi").unwrap(),
        0.08,
        1.0,
        0.0,
    );
    let (sa, sb) = (a.samples[0], b.samples[0]);
    assert!(sa.eps_t_rad != 0.0);
    assert!(
        sa.elevon_deg.abs() < sb.elevon_deg.abs(),
        "{} vs {}",
        sa.elevon_deg,
        sb.elevon_deg
    );
}
