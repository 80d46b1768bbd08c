//! Bad input never panics: non-finite initial states, guidance commands or configurations stop
//! the propagation with `StopReason::NonFinite` and a finite final sample.

use ascent_shared::dynamics::State;
use ascent_shared::guidance::{
    ConstantGuidance, Guidance, GuidanceCommand, GuidanceInput, ThrottleCommand,
};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Simulator, StopReason};
use ascent_shared::vehicle::TvcMode;

fn sim() -> Simulator {
    Simulator::new(PropagationConfig::default())
}

fn cruise() -> ConstantGuidance {
    ConstantGuidance(GuidanceCommand {
        alpha_rad: 0.03,
        throttle: ThrottleCommand::Phi(1.0),
        tvc: TvcMode::Off,
    })
}

#[test]
fn nan_initial_state_stops_non_finite() {
    let s = sim();
    for k in 0..4 {
        let mut x: State = Phase::Acceleration.initial_state();
        match k {
            0 => x.r_m.x = f64::NAN,
            1 => x.v_m_s.z = f64::INFINITY,
            2 => x.mass_kg = f64::NAN,
            _ => x.t_s = f64::NAN,
        }
        let t = s.propagate(&x, &mut cruise(), &Phase::Acceleration.stop_conditions());
        assert!(
            matches!(t.stop_reason, StopReason::NonFinite(_)),
            "{:?}",
            t.stop_reason
        );
        assert!(t.final_sample.is_finite());
        assert!(t.final_state.is_finite());
        assert!(t.samples.iter().all(|s| s.is_finite()));
    }
}

/// A guidance that returns a NaN angle of attack after `after` calls.
struct Faulty {
    calls: usize,
    after: usize,
    kind: u8,
}

impl Guidance for Faulty {
    fn command(&mut self, _u: &GuidanceInput<'_>) -> GuidanceCommand {
        self.calls += 1;
        let mut c = cruise().0;
        if self.calls > self.after {
            match self.kind {
                0 => c.alpha_rad = f64::NAN,
                1 => c.throttle = ThrottleCommand::Phi(f64::NAN),
                2 => c.throttle = ThrottleCommand::ThrottleFactor(f64::INFINITY),
                _ => c.tvc = TvcMode::Ftvc { fraction: f64::NAN },
            }
        }
        c
    }
}

#[test]
fn nan_guidance_command_stops_non_finite_with_finite_last_sample() {
    let s = sim();
    for kind in 0..4 {
        for after in [0, 25] {
            let mut g = Faulty {
                calls: 0,
                after,
                kind,
            };
            let t = s.propagate(
                &Phase::Acceleration.initial_state(),
                &mut g,
                &Phase::Acceleration.stop_conditions(),
            );
            assert!(
                matches!(t.stop_reason, StopReason::NonFinite(_)),
                "{:?}",
                t.stop_reason
            );
            assert!(t.final_sample.is_finite(), "{:?}", t.final_sample);
            assert!(t.final_state.is_finite());
            assert_eq!(t.samples.len(), after);
            if after > 0 {
                assert!((t.final_state.t_s - 0.2 * after as f64).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn bad_config_stops_non_finite() {
    for (g, i) in [(0.0, 0.2), (0.2, f64::NAN), (-1.0, 0.2)] {
        let s = Simulator::new(PropagationConfig {
            guidance_dt_s: g,
            integration_dt_s: i,
            ..PropagationConfig::default()
        });
        let t = s.propagate(
            &Phase::Acceleration.initial_state(),
            &mut cruise(),
            &Phase::Acceleration.stop_conditions(),
        );
        assert!(matches!(t.stop_reason, StopReason::NonFinite(_)));
        assert!(t.final_sample.is_finite());
    }
}
