//! Stop conditions and recording: every event ends the trajectory exactly on its boundary (the
//! last RK4 step is re-integrated with a fraction of its length), the time limit is met
//! exactly, and the record modes store what they promise.

use ascent_shared::dynamics::{from_spherical, SphericalState};
use ascent_shared::env::constants::M_DRY_KG;
use ascent_shared::guidance::{ConstantGuidance, GuidanceCommand, ThrottleCommand};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{
    PropagationConfig, RecordMode, Sample, Simulator, StopConditions, StopReason,
};
use ascent_shared::vehicle::TvcMode;

fn sph(alt_m: f64, vel_m_s: f64, gamma_deg: f64) -> SphericalState {
    SphericalState {
        alt_m,
        vel_m_s,
        gamma_rad: gamma_deg.to_radians(),
        chi_rad: std::f64::consts::FRAC_PI_2,
        lon_rad: 0.0,
        lat_rad: 0.0,
    }
}

fn cmd(alpha_deg: f64, phi: f64) -> ConstantGuidance {
    ConstantGuidance(GuidanceCommand {
        alpha_rad: alpha_deg.to_radians(),
        throttle: ThrottleCommand::Phi(phi),
        tvc: TvcMode::Off,
    })
}

/// Unpowered dive from 3 km at 250 m/s, -30 deg: crash at h = 0 (refined to 1e-6 m).
#[test]
fn crash_is_refined_to_zero_altitude() {
    let sim = Simulator::new(PropagationConfig::default());
    let s0 = from_spherical(&sph(3_000.0, 250.0, -30.0), 0.0, 100_000.0);
    let t = sim.propagate(&s0, &mut cmd(0.0, 0.0), &StopConditions::default());
    assert_eq!(t.stop_reason, StopReason::Crash);
    assert!(
        t.final_sample.alt_m.abs() < 1e-6,
        "{}",
        t.final_sample.alt_m
    );
    // The refined final point lies inside the last guidance step.
    let n = t.samples.len();
    assert!(t.samples[n - 1].t_s - t.samples[n - 2].t_s <= 0.2 + 1e-12);
}

/// Full thrust from just above the dry mass: fuel exhausted exactly at m_dry (1e-6 kg).
#[test]
fn fuel_exhaustion_is_refined_to_dry_mass() {
    let sim = Simulator::new(PropagationConfig::default());
    let s0 = from_spherical(&sph(30_000.0, 2_500.0, 0.0), 0.0, M_DRY_KG + 150.0);
    let t = sim.propagate(&s0, &mut cmd(2.0, 1.0), &StopConditions::default());
    assert_eq!(t.stop_reason, StopReason::FuelExhausted);
    assert!((t.final_sample.mass_kg - M_DRY_KG).abs() < 1e-6);
}

/// Climb to a target altitude and to a target E_hat: both met to 1e-6.
#[test]
fn altitude_and_energy_targets_are_met_not_overshot() {
    let sim = Simulator::new(PropagationConfig::default());
    let s0 = from_spherical(&sph(30_000.0, 2_500.0, 10.0), 0.0, 100_000.0);
    let stop = StopConditions {
        target_alt_m: Some(31_234.5),
        ..StopConditions::default()
    };
    let t = sim.propagate(&s0, &mut cmd(2.0, 1.0), &stop);
    assert_eq!(t.stop_reason, StopReason::TargetAltitude);
    assert!((t.final_sample.alt_m - 31_234.5).abs() < 1e-6);
    let e0 = t.samples[0].e_hat;
    let stop = StopConditions {
        target_e_hat: Some(e0 * 1.01),
        ..StopConditions::default()
    };
    let t = sim.propagate(&s0, &mut cmd(2.0, 1.0), &stop);
    assert_eq!(t.stop_reason, StopReason::TargetEnergy);
    assert!((t.final_sample.e_hat - e0 * 1.01).abs() < 1e-9);
}

/// The time limit ends the run exactly at t0 + max_time_s, also when it is not a multiple of
/// the step.
#[test]
fn time_limit_is_exact() {
    let sim = Simulator::new(PropagationConfig {
        max_time_s: 12.345,
        ..PropagationConfig::default()
    });
    let s0 = Phase::Acceleration.initial_state();
    let t = sim.propagate(&s0, &mut cmd(5.0, 1.0), &StopConditions::default());
    assert_eq!(t.stop_reason, StopReason::TimeLimit);
    assert!((t.final_state.t_s - 12.345).abs() < 1e-9);
    assert_eq!(t.n_rk4_steps, 62);
}

/// Record modes: Every(1) stores each guidance step plus the final point, Every(5) every fifth,
/// None nothing; the observer sees every guidance step and the final point in all modes; the
/// summary fields do not depend on the mode.
#[test]
fn record_modes_and_observer() {
    let s0 = Phase::Acceleration.initial_state();
    let mut out = Vec::new();
    for mode in [RecordMode::Every(1), RecordMode::Every(5), RecordMode::None] {
        let sim = Simulator::new(PropagationConfig {
            max_time_s: 20.0,
            record: mode,
            ..PropagationConfig::default()
        });
        let mut seen: Vec<Sample> = Vec::new();
        let t = sim.propagate_observed(
            &s0,
            &mut cmd(5.0, 1.0),
            &StopConditions::default(),
            &mut |s| seen.push(*s),
        );
        assert_eq!(t.n_guidance_steps, 100);
        assert_eq!(seen.len(), 101);
        let expected = match mode {
            RecordMode::Every(1) => 101,
            RecordMode::Every(5) => 21,
            _ => 0,
        };
        assert_eq!(t.samples.len(), expected, "{mode:?}");
        assert_eq!(*seen.last().unwrap(), t.final_sample);
        out.push((t.max_q_pa, t.final_sample));
    }
    assert!(out.windows(2).all(|w| w[0] == w[1]));
}

/// The simulator is built once and shared between threads (`Send + Sync`); trajectories and the
/// reference guidances can be sent between threads.
#[test]
fn simulator_is_send_sync() {
    fn send_sync<T: Send + Sync>() {}
    fn send<T: Send>(_: &T) {}
    send_sync::<Simulator>();
    send_sync::<ascent_shared::propagation::Trajectory>();
    send(&ascent_shared::reference_flight::reference_guidance(
        Phase::Mission,
    ));
    let sim = std::sync::Arc::new(Simulator::new(PropagationConfig {
        max_time_s: 2.0,
        ..PropagationConfig::default()
    }));
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let sim = sim.clone();
            std::thread::spawn(move || {
                let p = Phase::Acceleration;
                let mut g = ascent_shared::reference_flight::reference_guidance(p);
                sim.propagate(&p.initial_state(), g.as_mut(), &p.stop_conditions())
                    .final_sample
            })
        })
        .collect();
    let out: Vec<Sample> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    // Same inputs, same bits, whichever thread.
    assert_eq!(out[0], out[1]);
}
