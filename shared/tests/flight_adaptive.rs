//! The adaptive integrator (`integrator = "adaptive"`, Dormand-Prince 5(4) with error control
//! and dense output; issue #25). References:
//!
//! - Kepler: a circular orbit under point-mass gravity (aerodynamics and thrust off) returns
//!   to its start after one period (the analytic solution), within 1 m at the tolerance 1e-10,
//!   in far fewer steps than RK4 at 0.2 s; the stop at the time limit is exact.
//! - Convergence (thesis Appendix B: a result counts when a smaller step moves it by less than
//!   0.1 %): the acceleration reference and a gamma-law optimum flown adaptively agree with
//!   continuous RK4 at 0.0125 s (16 times smaller than the default step) within 0.1 % in fuel,
//!   final altitude, q_max, Qdot_max and flight time.
//! - Events: the stop is located on the dense output at the target velocity (MODEL.md's
//!   acceleration stop) to 1e-6 m/s.

use ascent_shared::ascent::{AscentConfig, AscentProblem, Flight};
use ascent_shared::dynamics::State;
use ascent_shared::env::constants::{MU_M3_S2, R_E_M};
use ascent_shared::guidance::{ConstantGuidance, GuidanceMode};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{
    AdaptiveConfig, Integrator, PropagationConfig, RecordMode, Simulator, StopConditions,
    StopReason,
};
use nalgebra::Vector3;

fn adaptive(tolerance: f64) -> AdaptiveConfig {
    AdaptiveConfig {
        tolerance,
        ..AdaptiveConfig::default()
    }
}

#[test]
fn adaptive_kepler_orbit_returns_to_its_start() {
    let r = R_E_M + 408_000.0;
    let v = (MU_M3_S2 / r).sqrt();
    let period = 2.0 * std::f64::consts::PI * (r * r * r / MU_M3_S2).sqrt();
    let s0 = State {
        t_s: 0.0,
        r_m: Vector3::new(r, 0.0, 0.0),
        v_m_s: Vector3::new(0.0, v, 0.0),
        mass_kg: 70_000.0,
        heat_load_j_m2: 0.0,
    };
    let stop = StopConditions {
        min_alt_m: -1e9,
        dry_mass_kg: 0.0,
        ..StopConditions::default()
    };
    let fly = |integrator: Integrator, tol: f64, max_step_s: f64| {
        let sim = Simulator::new(PropagationConfig {
            max_time_s: period,
            record: RecordMode::None,
            j2: false,
            aerodynamics: false,
            propulsion: false,
            guidance_mode: GuidanceMode::Continuous,
            integrator,
            adaptive: AdaptiveConfig {
                tolerance: tol,
                max_step_s,
                sample_dt_s: 1e9,
            },
            ..PropagationConfig::default()
        });
        sim.propagate(&s0, &mut ConstantGuidance::ballistic(), &stop)
    };
    let rk4 = fly(Integrator::Rk4, 1e-7, 10.0);
    let t = fly(Integrator::Adaptive, 1e-10, 1e9);
    assert_eq!(t.stop_reason, StopReason::TimeLimit);
    let s1 = t.final_state;
    let err = (s1.r_m - s0.r_m).norm();
    println!(
        "Kepler, one period {period:.3} s: adaptive {} steps ({} rejected), position error {err:.4} m; RK4 0.2 s {} steps, error {:.4} m",
        t.n_rk4_steps,
        t.n_rejected_steps,
        rk4.n_rk4_steps,
        (rk4.final_state.r_m - s0.r_m).norm()
    );
    assert!((s1.t_s - period).abs() < 1e-9, "t_f {}", s1.t_s);
    assert!(err < 1.0, "position error {err} m");
    assert!((s1.v_m_s - s0.v_m_s).norm() < 1e-3);
    assert!(
        t.n_rk4_steps * 10 < rk4.n_rk4_steps,
        "{} adaptive steps against {} RK4 steps",
        t.n_rk4_steps,
        rk4.n_rk4_steps
    );
    // A looser tolerance is less accurate: the error control is what sets the accuracy.
    let loose = fly(Integrator::Adaptive, 1e-6, 1e9);
    let err_loose = (loose.final_state.r_m - s0.r_m).norm();
    assert!(
        err_loose > err && loose.n_rk4_steps < t.n_rk4_steps,
        "tolerance 1e-6: {err_loose} m in {} steps",
        loose.n_rk4_steps
    );
}

fn config(set: Option<&str>, integrator: Integrator, dt: f64, tol: f64) -> AscentConfig {
    let mut c = match set {
        None => AscentConfig::for_phase(Phase::Acceleration),
        Some(set) => {
            // The problem of examples/jobs/acceleration-gamma.toml.
            let j = serde_json::json!({
                "phase": "acceleration",
                "parameter_set": set,
                "nodes": 8,
                "constraints": { "q_max_pa": 95000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 },
                "bounds": { "gamma_deg": [0.0, 30.0], "gamma_dot_deg_s": [-1.0, 1.0], "phi": [0.4, 1.0] },
            });
            serde_json::from_value(j).expect("config")
        }
    };
    c.propagation.guidance_mode = GuidanceMode::Continuous;
    c.propagation.integration_dt_s = dt;
    c.propagation.guidance_dt_s = dt;
    c.propagation.integrator = integrator;
    c.propagation.adaptive = adaptive(tol);
    c
}

struct Summary {
    fuel: f64,
    h_f: f64,
    q: f64,
    qdot: f64,
    t_f: f64,
    steps: usize,
}

fn summary(f: &Flight) -> Summary {
    let r = f.evaluation.raw_objectives();
    Summary {
        fuel: r.fuel_kg,
        h_f: r.h_f_m,
        q: r.max_q_pa,
        qdot: r.max_qdot_w_m2,
        t_f: r.t_f_s,
        steps: f.legs.iter().map(|l| l.trajectory.n_rk4_steps).sum(),
    }
}

fn assert_within(what: &str, a: &Summary, b: &Summary, tol: f64) {
    for (n, x, y) in [
        ("fuel", a.fuel, b.fuel),
        ("h_f", a.h_f, b.h_f),
        ("q_max", a.q, b.q),
        ("Qdot_max", a.qdot, b.qdot),
        ("t_f", a.t_f, b.t_f),
    ] {
        let d = (x - y).abs() / y.abs();
        println!(
            "{what}: {n} {x} against {y} ({:+.4} %)",
            100.0 * (x - y) / y
        );
        assert!(d < tol, "{what}: {n} {x} against {y} ({:.4} %)", 100.0 * d);
    }
}

#[test]
fn adaptive_reference_agrees_with_fine_rk4_and_stops_on_target() {
    let fine = AscentProblem::new(config(None, Integrator::Rk4, 0.0125, 1e-7))
        .unwrap()
        .fly_reference();
    let coarse = AscentProblem::new(config(None, Integrator::Rk4, 0.2, 1e-7))
        .unwrap()
        .fly_reference();
    let ad = AscentProblem::new(config(
        None,
        Integrator::Adaptive,
        0.2,
        AdaptiveConfig::default().tolerance,
    ))
    .unwrap()
    .fly_reference();
    let t = &ad.legs[0].trajectory;
    assert_eq!(t.stop_reason, StopReason::TargetVelocity);
    let v = t.final_sample.vel_m_s;
    assert!((v - 7000.0).abs() < 1e-6, "v_f {v}");
    let (a, f, c) = (summary(&ad), summary(&fine), summary(&coarse));
    assert_within("reference, adaptive (default tolerance)", &a, &f, 1e-3);
    println!(
        "steps: adaptive {} ({} rejected, {} samples), RK4 0.2 s {}",
        a.steps, t.n_rejected_steps, t.n_guidance_steps, c.steps
    );
    assert!(
        a.steps * 3 < c.steps,
        "{} adaptive steps against {} RK4 steps of 0.2 s",
        a.steps,
        c.steps
    );
}

/// The best individual of CL-gamma seed 3747925739 in continuous revision 4 (docs/results/v2/
/// runs/CL-gamma-3747925739 as stored at commit f7ab14d; the directory now holds the
/// revision-5 rerun). It flies with alpha at its 12 deg limit near
/// Mach 5.9, where revision 4's anti-windup test (the lagged alpha within 1e-12 rad of the
/// limit) made the flight time depend on rounding: RK4 converged slowly towards 1,343.5 s and
/// the adaptive integrator to 1,314 s. From revision 5 all agree.
const GAMMA_LAW_SEED2_BEST: [f64; 14] = [
    0.9999946884098158,
    0.008019224631947808,
    0.07834444154668233,
    0.9999999996130637,
    0.9999999881974712,
    0.009430583290457272,
    0.8724581808438497,
    0.012461166711616666,
    0.057824457313405714,
    0.002968892482987066,
    0.003067888038624095,
    0.49308762506753095,
    0.24170073483504534,
    0.005037182405702962,
];

/// The best individual of CL-gamma seed 3176319168 in continuous revision 4 (docs/results/v2/
/// runs/CL-gamma-3176319168 as stored at commit c6902c1; the directory now holds the
/// revision-5 rerun): it crosses the trim fold near Mach 3.2,
/// untrimmed for 3-5 s, the most step-sensitive stretch of these flights.
const GAMMA_LAW_SEED1_BEST: [f64; 14] = [
    0.0021015324326517223,
    0.9999999766771639,
    0.711903902264633,
    0.9253315899984673,
    0.19900147074866908,
    0.9999988767442876,
    0.9998679134543806,
    0.19747521447610744,
    0.4897560910346346,
    0.0034873811190217364,
    0.0016883587897192557,
    1.5791936682732484e-08,
    0.26584384292699526,
    0.004231271412834962,
];

#[test]
fn adaptive_gamma_law_optimum_agrees_with_fine_rk4() {
    let x = GAMMA_LAW_SEED2_BEST;
    let fly = |integrator, dt, tol| {
        AscentProblem::new(config(Some("gamma-law"), integrator, dt, tol))
            .unwrap()
            .fly(&x)
            .unwrap()
    };
    let fine = summary(&fly(Integrator::Rk4, 0.0125, 1e-7));
    let finer = summary(&fly(Integrator::Rk4, 0.003125, 1e-7));
    assert_within("gamma-law seed 2, RK4 0.003125 s", &finer, &fine, 1e-3);
    let default = AdaptiveConfig::default().tolerance;
    for tol in [default, 1e-9] {
        let a = summary(&fly(Integrator::Adaptive, 0.2, tol));
        assert_within(
            &format!("gamma-law seed 2, adaptive {tol:e}"),
            &a,
            &fine,
            1e-3,
        );
    }
    let x = GAMMA_LAW_SEED1_BEST;
    let fly = |integrator, dt, tol| {
        AscentProblem::new(config(Some("gamma-law"), integrator, dt, tol))
            .unwrap()
            .fly(&x)
            .unwrap()
    };
    let fine = summary(&fly(Integrator::Rk4, 0.0125, 1e-7));
    let a = summary(&fly(Integrator::Adaptive, 0.2, default));
    assert_within(
        "gamma-law seed 1, adaptive (default tolerance)",
        &a,
        &fine,
        1e-3,
    );
}

#[test]
fn adaptive_settings_are_checked_with_the_field_named() {
    let mut c = AscentConfig::for_phase(Phase::Acceleration);
    c.propagation.integrator = Integrator::Adaptive;
    let e = AscentProblem::new(c.clone()).unwrap_err().to_string();
    assert!(
        e.contains("propagation.integrator") && e.contains("guidance_mode = continuous"),
        "{e}"
    );
    c.propagation.guidance_mode = GuidanceMode::Continuous;
    assert!(AscentProblem::new(c.clone()).is_ok());
    for (field, set) in [
        (
            "tolerance",
            (|a: &mut AdaptiveConfig| a.tolerance = 0.0) as fn(&mut AdaptiveConfig),
        ),
        ("max_step_s", |a| a.max_step_s = -1.0),
        ("sample_dt_s", |a| a.sample_dt_s = f64::NAN),
    ] {
        let mut c = c.clone();
        set(&mut c.propagation.adaptive);
        let e = AscentProblem::new(c).unwrap_err().to_string();
        assert!(e.contains(&format!("propagation.adaptive.{field}")), "{e}");
    }
    // The job syntax: integrator and adaptive settings in [problem.ascent.propagation].
    let j: AscentConfig = serde_json::from_value(serde_json::json!({
        "phase": "acceleration",
        "propagation": { "guidance_mode": "continuous", "integrator": "adaptive",
                         "adaptive": { "tolerance": 1e-8 } },
    }))
    .unwrap();
    assert_eq!(j.propagation.integrator, Integrator::Adaptive);
    assert_eq!(j.propagation.adaptive.tolerance, 1e-8);
    assert_eq!(
        j.propagation.adaptive.max_step_s,
        AdaptiveConfig::default().max_step_s
    );
    let bad = serde_json::from_value::<AscentConfig>(serde_json::json!({
        "phase": "acceleration",
        "propagation": { "integrator": "euler" },
    }))
    .unwrap_err()
    .to_string();
    assert!(bad.contains("euler"), "{bad}");
}

/// Verification re-flies an adaptive result at a tighter tolerance: "half the step" of a
/// fifth-order method is a local error 2^5 times smaller (shared/src/verification.rs).
#[test]
fn verification_of_an_adaptive_result_tightens_the_tolerance() {
    let mut c = AscentConfig::for_phase(Phase::Acceleration);
    c.propagation.guidance_mode = GuidanceMode::Continuous;
    c.propagation.integrator = Integrator::Adaptive;
    let v = ascent_shared::verification::variants(&c);
    let get = |n: &str| &v.iter().find(|(name, _)| name == n).unwrap().1.propagation;
    let d = AdaptiveConfig::default();
    assert_eq!(get("half-step").adaptive.tolerance, d.tolerance / 32.0);
    assert_eq!(get("quarter-step").adaptive.tolerance, d.tolerance / 1024.0);
    assert_eq!(get("quarter-step").adaptive.max_step_s, d.max_step_s / 4.0);
    assert_eq!(
        get("quarter-step").adaptive.sample_dt_s,
        d.sample_dt_s / 4.0
    );
    assert_eq!(get("density+1%").adaptive, d);
    // The reference flown adaptively converges: its half- and quarter-step re-flights move
    // it by far less than the 1 % of a robust result.
    let r = ascent_shared::verification::verify_reference(&c).unwrap();
    for f in r.reflights.iter().filter(|f| f.name.ends_with("-step")) {
        assert!(
            f.max_change < 1e-4,
            "{}: {} ({})",
            f.name,
            f.max_change,
            f.worst
        );
    }
}

/// A latch of the law switches at its time, not at the end of a long step: the pull-up
/// reference coasts (alpha 0, no thrust) once q falls below 2,500 Pa (MODEL.md), a latch taken
/// at a step start. Flown adaptively (steps of up to 10 s) the step ends where q crosses
/// 2,500 Pa, and the flight agrees with RK4 at 0.0125 s within 0.1 % at every tolerance
/// (before the latch event, the tolerance 1e-9 coasted 4 s late and topped out 1 km higher).
#[test]
fn adaptive_latch_switches_at_its_time() {
    let cfg = |integrator, dt, tol| {
        let mut c = AscentConfig::for_phase(Phase::PullUp);
        c.propagation.guidance_mode = GuidanceMode::Continuous;
        c.propagation.integration_dt_s = dt;
        c.propagation.guidance_dt_s = dt;
        c.propagation.integrator = integrator;
        c.propagation.adaptive = adaptive(tol);
        c
    };
    let fine = AscentProblem::new(cfg(Integrator::Rk4, 0.0125, 1e-7))
        .unwrap()
        .fly_reference();
    let f = summary(&fine);
    for tol in [1e-7, 1e-8, 1e-9, 1e-10] {
        let a = AscentProblem::new(cfg(Integrator::Adaptive, 0.2, tol))
            .unwrap()
            .fly_reference();
        let t = &a.legs[0].trajectory;
        assert_eq!(t.n_latch_steps, 1, "tolerance {tol:e}");
        let s = a.samples().find(|s| s.phi == 0.0).expect("coasts");
        // 1e-3 Pa is 8 us of flight here (dq/dt is about -130 Pa/s).
        assert!(
            (s.q_pa - 2_500.0).abs() < 1e-3,
            "coast starts at q {}",
            s.q_pa
        );
        assert_within(
            &format!("pull-up reference, adaptive {tol:e}"),
            &summary(&a),
            &f,
            1e-3,
        );
    }
}
