//! Continuous guidance (`guidance_mode = "continuous"`): the guidance law and the trim at every
//! RK4 stage, controller states integrated as states. The reference for convergence is the
//! same flight at a smaller step (thesis Appendix B: results at 0.2 s within 0.1 % of smaller
//! steps); the audit found hold-mode open-loop schedules moving by 25-41 % in Qdot_max from
//! 0.2 s to 0.05 s, which continuous guidance must not do.

use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::guidance::{reference, GuidanceMode};
use ascent_shared::objectives::raw_index;
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Simulator, StopReason};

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

/// The best individual of a gamma-law run flown in hold mode (examples/jobs/studies/
/// acceleration-gamma-hold.toml, seed 3176319168, 500 generations; docs/results/v2/runs/
/// CL-gamma-hold-3176319168, stored at commit 6f220e7).
const GAMMA_LAW_BEST: [f64; 14] = [
    0.21698088023858467,
    0.9999467426325568,
    0.8496301024077106,
    0.999961952682656,
    0.9999491955467235,
    0.0018334349294153594,
    0.999929418220687,
    1.723945164742041e-08,
    0.049628545881868005,
    0.004249144047596061,
    0.0005265329509474893,
    0.4534907639270106,
    0.19799456373537722,
    0.0025338643814109404,
];

/// The problem of examples/jobs/acceleration-gamma.toml at step `dt`.
fn gamma_law(dt: f64) -> AscentProblem {
    let j = serde_json::json!({
        "phase": "acceleration",
        "parameter_set": "gamma-law",
        "nodes": 8,
        "constraints": { "q_max_pa": 95000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 },
        "bounds": { "gamma_deg": [0.0, 30.0], "phi": [0.4, 1.0] },
        "propagation": { "guidance_mode": "continuous", "integration_dt_s": dt, "guidance_dt_s": dt },
    });
    let c: AscentConfig = serde_json::from_value(j).expect("the job's ascent table");
    AscentProblem::new(c).unwrap()
}

/// A closed-loop law flown continuously converges with the step. The gamma-alpha steering's
/// inversion is algebraic in alpha; alpha is a controller state that follows it (lag 0.5 s) and
/// the loop is solved at each stage. Before (the inversion from the previous stage's lift, one
/// stage of lag), a gamma-law best individual's flight time was 1,751 s at 0.2 s, 1,599 s at
/// 0.05 s and 1,587 s at 0.0125 s, a first-order error of 10 % that the optimiser had
/// exploited; solving the loop without the alpha state did not converge either (several
/// solutions near Mach 3). Reference: the same flight at a quarter of the step (issue #23:
/// fuel, q_max, Qdot_max, final h within 1 %); flight time within 0.5 %.
#[test]
fn continuous_closed_loop_law_converges_with_the_step() {
    let ev = |dt: f64| gamma_law(dt).evaluate(&GAMMA_LAW_BEST).unwrap();
    let (a, b) = (ev(0.2), ev(0.05));
    assert_eq!(a.stop_reason, StopReason::TargetVelocity);
    assert_eq!(b.stop_reason, StopReason::TargetVelocity);
    for (n, tol) in [
        ("fuel_kg", 0.01),
        ("max_q_pa", 0.01),
        ("max_qdot_w_m2", 0.01),
        ("h_f_m", 0.01),
        ("t_f_s", 0.005),
    ] {
        let d = rel(raw(&a, n), raw(&b, n));
        assert!(
            d < tol,
            "{n}: {} at 0.2 s vs {} at 0.05 s ({:.3} %)",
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

/// The best individual of the gamma-law run in continuous revision 3 (examples/jobs/
/// acceleration-gamma.toml, seed 3176319168; docs/results/v2/runs/CL-gamma-3176319168, stored
/// at commit 44f80b5). Near Mach 3.2-3.4 it flies where the trim has three roots between -3
/// and -13 deg (the elevon's effectiveness nearly vanishes there, a fold of the trim).
const GAMMA_LAW_REV3_BEST: [f64; 14] = [
    0.22568670681463998,
    0.013855955774653508,
    0.9171293164724437,
    0.9999970717269198,
    0.016108387517649897,
    0.9999992828095456,
    0.006764342638328699,
    0.0003349799204397625,
    0.2843826946965933,
    0.0035221703151403732,
    0.003483503711549877,
    0.16331430589214133,
    0.4582413213052682,
    0.10023170996856023,
];

/// Continuous revision 4: the elevon never moves faster than
/// [`ELEVON_RATE_DEG_S`](ascent_shared::propagation::ELEVON_RATE_DEG_S), so where a trim branch
/// ends at a fold it slews to the next one, untrimmed meanwhile, and `p_trim` counts it
/// (revision 3 jumped between branches from one stage to the next, trimmed at every sample:
/// an infinitely fast elevon). Reference: the rate limit itself (to 1e-9 deg) and the
/// thesis's trim requirement (section 3.4: zero moment at every step; what is untrimmed is
/// penalised). The flight away from the fold still converges: fuel, q_max, Qdot_max and
/// final h within 1 % between 0.2 s and 0.05 s (issue #23's quarter step).
#[test]
fn continuous_elevon_is_rate_limited_and_a_fold_costs_p_trim() {
    use ascent_shared::propagation::ELEVON_RATE_DEG_S;
    let p = gamma_law(0.05);
    let f = p.fly(&GAMMA_LAW_REV3_BEST).unwrap();
    let s: Vec<_> = f.samples().collect();
    assert!(s.len() > 1000, "{} samples", s.len());
    let mut fastest = 0.0f64;
    for w in s.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        if dt > 1e-9 {
            fastest = fastest.max((w[1].elevon_deg - w[0].elevon_deg).abs() / dt);
        }
    }
    assert!(
        fastest <= ELEVON_RATE_DEG_S * (1.0 + 1e-9),
        "the elevon moved at {fastest} deg/s"
    );
    let untrimmed: Vec<_> = s
        .iter()
        .filter(|q| q.residual_moment_nm.abs() > 1.0)
        .collect();
    assert!(!untrimmed.is_empty(), "no untrimmed sample");
    assert!(
        untrimmed.iter().all(|q| (3.0..3.6).contains(&q.mach)),
        "untrimmed away from the fold: Mach {:?}",
        untrimmed.iter().map(|q| q.mach).collect::<Vec<_>>()
    );
    let e = p.evaluate(&GAMMA_LAW_REV3_BEST).unwrap();
    assert!(raw(&e, "p_trim") > 0.0);
    assert!(!e.feasible);
    assert!(
        e.infeasible_reasons.iter().any(|r| r.contains("trim")),
        "{:?}",
        e.infeasible_reasons
    );
    let a = gamma_law(0.2).evaluate(&GAMMA_LAW_REV3_BEST).unwrap();
    for n in ["fuel_kg", "max_q_pa", "max_qdot_w_m2", "h_f_m"] {
        let d = rel(raw(&a, n), raw(&e, n));
        assert!(
            d < 0.01,
            "{n}: {} vs {} ({:.3} %)",
            raw(&a, n),
            raw(&e, n),
            100.0 * d
        );
    }
}

/// The stop is located inside the step in continuous mode: the reference reaches the target
/// velocity of 7,000 m/s to within 1e-6 m/s at 0.2 s and 0.05 s. (Before revision 4 the
/// event search returned the end of the step when its iterates converged from below, so at
/// 0.05 s the flight stopped at 7,000.098 m/s.) Reference: MODEL.md's acceleration stop
/// condition.
#[test]
fn continuous_stop_is_located_within_the_step() {
    for dt in [0.2, 0.05] {
        let f = AscentProblem::new(config(GuidanceMode::Continuous, dt))
            .unwrap()
            .fly_reference();
        let t = &f.legs[0].trajectory;
        assert_eq!(t.stop_reason, StopReason::TargetVelocity);
        let v = t.final_sample.vel_m_s;
        assert!((v - 7000.0).abs() < 1e-6, "dt {dt}: v_f {v}");
    }
}
