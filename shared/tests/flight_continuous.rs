//! Continuous guidance (`guidance_mode = "continuous"`): the guidance law and the trim at every
//! RK4 stage, controller states integrated as states. The reference for convergence is the
//! same flight at a smaller step (thesis Appendix B: results at 0.2 s within 0.1 % of smaller
//! steps); the audit found hold-mode open-loop schedules moving by 25-41 % in Qdot_max from
//! 0.2 s to 0.05 s, which continuous guidance must not do.

use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::guidance::{reference, GuidanceMode};
use ascent_shared::objectives::raw_index;
use ascent_shared::propagation::{Phase, PropagationConfig, Simulator, StopReason};

const BENCH_X_JSON: &str = include_str!("../data/bench_x.json");

fn bench_x() -> Vec<f64> {
    serde_json::from_str(BENCH_X_JSON).expect("bench_x.json is a JSON array")
}

fn config(mode: GuidanceMode, dt: f64) -> AscentConfig {
    let mut c = AscentConfig::for_phase(Phase::Acceleration);
    c.propagation.guidance_mode = mode;
    c.propagation.integration_dt_s = dt;
    c.propagation.guidance_dt_s = dt;
    c
}

fn raw(ev: &ascent_shared::ascent::Evaluation, n: &str) -> f64 {
    ev.raw[raw_index(n).unwrap()]
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The open-loop bench vector (tuned to the 0.2 s hold) flown continuously converges: from
/// 0.2 s to 0.05 s, q_max and Qdot_max move by less than 1 % and the final altitude by less than
/// 0.5 % (hold mode: Qdot_max +41 % at a quarter of the step, see `fitness_feasibility`).
#[test]
fn continuous_open_loop_schedule_converges_with_the_step() {
    let x = bench_x();
    let ev = |dt: f64| {
        AscentProblem::new(config(GuidanceMode::Continuous, dt))
            .unwrap()
            .evaluate(&x)
            .unwrap()
    };
    let (a, b) = (ev(0.2), ev(0.05));
    assert_eq!(a.stop_reason, StopReason::TargetVelocity);
    assert_eq!(b.stop_reason, StopReason::TargetVelocity);
    for (n, tol) in [
        ("max_q_pa", 0.01),
        ("max_qdot_w_m2", 0.01),
        ("h_f_m", 0.005),
        ("fuel_kg", 0.001),
    ] {
        let d = rel(raw(&a, n), raw(&b, n));
        assert!(
            d < tol,
            "{n}: {} vs {} ({:.3} %)",
            raw(&a, n),
            raw(&b, n),
            100.0 * d
        );
    }
}

/// The closed-loop reference flown continuously: converged in the step (fuel and final
/// altitude within 0.01 % from 0.2 s to 0.05 s) and within 0.1 % of the hold-mode reference
/// (MODEL.md: the closed-loop reference is insensitive to the step).
#[test]
fn continuous_reference_agrees_with_hold_and_converges() {
    let fly = |mode, dt| {
        AscentProblem::new(config(mode, dt))
            .unwrap()
            .fly_reference()
            .evaluation
    };
    let c2 = fly(GuidanceMode::Continuous, 0.2);
    let c05 = fly(GuidanceMode::Continuous, 0.05);
    let h2 = fly(GuidanceMode::Hold, 0.2);
    for n in ["fuel_kg", "h_f_m"] {
        assert!(rel(raw(&c2, n), raw(&c05, n)) < 1e-4, "{n}");
        assert!(
            rel(raw(&c2, n), raw(&h2, n)) < 1e-3,
            "{n}: {} vs hold {}",
            raw(&c2, n),
            raw(&h2, n)
        );
    }
    // The continuous flight records one sample per integration step.
    let f = AscentProblem::new(config(GuidanceMode::Continuous, 0.2))
        .unwrap()
        .fly_reference();
    let t = &f.legs[0].trajectory;
    assert_eq!(t.samples.len(), t.n_rk4_steps + 1);
}

/// Hold stays the default, and a configuration without the key serialises without it (spec
/// hashes of stored runs do not change).
#[test]
fn hold_is_the_default_and_is_not_serialised() {
    let c = AscentConfig::default();
    assert_eq!(c.propagation.guidance_mode, GuidanceMode::Hold);
    let j = serde_json::to_string(&c).unwrap();
    assert!(!j.contains("guidance_mode"), "{j}");
    let c = config(GuidanceMode::Continuous, 0.2);
    let j = serde_json::to_string(&c).unwrap();
    assert!(j.contains("\"guidance_mode\":\"continuous\""), "{j}");
    let back: AscentConfig = serde_json::from_str(&j).unwrap();
    assert_eq!(back.propagation.guidance_mode, GuidanceMode::Continuous);
    assert!(GuidanceMode::parse("sampled").is_err());
}

/// A law without a continuous form is refused with a message, not flown wrongly: the
/// mission reference (one propagation switching between the three references).
#[test]
fn a_law_without_a_continuous_form_is_refused() {
    let sim = Simulator::new(PropagationConfig {
        guidance_mode: GuidanceMode::Continuous,
        ..PropagationConfig::default()
    });
    let mut g = reference::MissionReference::new();
    let t = sim.propagate(
        &Phase::Mission.initial_state(),
        &mut g,
        &Phase::Mission.stop_conditions(),
    );
    match t.stop_reason {
        StopReason::NonFinite(m) => assert!(m.contains("continuous"), "{m}"),
        r => panic!("{r:?}"),
    }
}
