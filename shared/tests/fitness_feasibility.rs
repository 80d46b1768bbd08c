//! The fitness of version 2 (issue "A fitness that is physics"): trim is a constraint
//! (`p_trim` in f2), one definition of `feasible` for every phase and the mission, and a tie
//! between stop events resolves to the target stop.
//!
//! References: the thesis's trim requirement (section 3.3: the total pitching moment about the
//! c.g. is zero at every step), the targets of Tables 7.12, 7.14 and 7.16, and the MODEL.md
//! reference cases (take-off expected to miss 25 deg; the pull-up check with elevons that
//! cannot trim alpha 6 deg at Mach ~24, MODEL.md "Pull-up check").

use ascent_shared::ascent::{AscentConfig, AscentProblem, FeasibilitySettings};
use ascent_shared::objectives::{raw_index, TRIM_TOLERANCE_NM};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{
    PropagationConfig, RecordMode, Simulator, StopConditions, StopReason,
};
use ascent_shared::reference_flight::reference_guidance;

const BENCH_X_JSON: &str = include_str!("../data/bench_x.json");

fn bench_x() -> Vec<f64> {
    serde_json::from_str(BENCH_X_JSON).expect("bench_x.json is a JSON array")
}

fn raw(ev: &ascent_shared::ascent::Evaluation, name: &str) -> f64 {
    ev.raw[raw_index(name).expect("known raw name")]
}

/// bench_x flies 423 of its 1,900 s with the elevons saturated (the audit's figure): with the
/// trim constraint it is infeasible, p_trim > 0 enters f2, and the reason names the trim.
#[test]
fn bench_vector_flies_untrimmed_and_is_infeasible() {
    let p = AscentProblem::standard().unwrap();
    let ev = p.evaluate(&bench_x()).unwrap();
    let t_untrimmed = raw(&ev, "t_untrimmed_s");
    assert!(
        (t_untrimmed - 423.0).abs() < 1.0,
        "untrimmed time {t_untrimmed} s (audit: 423 s)"
    );
    let p_trim = raw(&ev, "p_trim");
    assert!(p_trim > 0.0);
    // p_trim is the relative peak plus the normalised integral: at least the peak term.
    let m_res = raw(&ev, "max_m_res_nm");
    assert!(m_res > 1e5 && p_trim >= m_res / 1e6);
    let f2 = raw(&ev, "f2");
    let sum = raw(&ev, "p_q") + raw(&ev, "p_qdot") + raw(&ev, "p_na") + raw(&ev, "p_nf") + p_trim;
    assert!((f2 - sum).abs() <= 1e-12 * sum);
    assert!(!ev.feasible);
    assert!(
        ev.infeasible_reasons.iter().any(|r| r.starts_with("trim:")),
        "{:?}",
        ev.infeasible_reasons
    );
    // `fly` (recorded samples) judges the same.
    let f = p.fly(&bench_x()).unwrap();
    assert_eq!(f.evaluation.raw, ev.raw);
    assert_eq!(f.evaluation.infeasible_reasons, ev.infeasible_reasons);
}

/// The reference runs report their feasibility honestly, with the reason (MODEL.md expects the
/// take-off to miss gamma 25 deg; the pull-up check stops at its apex below 408 km and flies
/// untrimmed; the acceleration reference overshoots n_a to 1.42 g and ends at 46.4 km).
#[test]
fn reference_runs_are_infeasible_with_their_reasons() {
    let fly = |phase: Phase| {
        AscentProblem::new(AscentConfig::for_phase(phase))
            .unwrap()
            .fly_reference()
            .evaluation
    };
    let t = fly(Phase::TakeOff);
    assert!(!t.feasible);
    assert!(t
        .infeasible_reasons
        .iter()
        .any(|r| r.contains("final gamma")));
    assert!(t.infeasible_reasons.iter().any(|r| r.contains("final h")));

    let a = fly(Phase::Acceleration);
    assert!(!a.feasible);
    assert!(a.infeasible_reasons.iter().any(|r| r.starts_with("n_a:")));
    assert!(a.infeasible_reasons.iter().any(|r| r.contains("final h")));

    let p = fly(Phase::PullUp);
    assert_eq!(p.stop_reason, StopReason::GammaNegative);
    assert!(!p.feasible, "a 139 km apex is not 408 km");
    assert!(p.infeasible_reasons.iter().any(|r| r.contains("gamma < 0")));
    assert!(p.infeasible_reasons.iter().any(|r| r.starts_with("trim:")));

    let m = fly(Phase::Mission);
    assert!(!m.feasible);
    assert!(m.infeasible_reasons.iter().any(|r| r.contains("gamma < 0")));
}

/// Tolerances are settable: the acceleration reference (46,395 m) meets its altitude within
/// 2 km, but not within the default 1 km; n_a still makes it infeasible.
#[test]
fn target_tolerances_are_stated_and_settable() {
    let mut c = AscentConfig::for_phase(Phase::Acceleration);
    c.feasibility = FeasibilitySettings {
        alt_tol_m: Some(2_000.0),
        gamma_tol_deg: None,
    };
    let ev = AscentProblem::new(c).unwrap().fly_reference().evaluation;
    assert!(!ev.infeasible_reasons.iter().any(|r| r.contains("final h")));
    assert!(ev.infeasible_reasons.iter().any(|r| r.starts_with("n_a:")));
    let mut bad = AscentConfig::for_phase(Phase::Acceleration);
    bad.feasibility.alt_tol_m = Some(-1.0);
    let e = AscentProblem::new(bad).unwrap_err().to_string();
    assert!(e.contains("feasibility.alt_tol_m"), "{e}");
}

/// A tie between events resolves to the target stop: a pull-up whose apex lies a fraction of a
/// millimetre above the target altitude has reached it. The apex is found by a first flight
/// stopped at gamma < 0 only; the second flight, with the target 0.5 mm below that apex, must
/// stop for the target altitude (before the fix, gamma < 0 won the tie).
#[test]
fn tie_between_apex_and_target_altitude_resolves_to_the_target() {
    let sim = Simulator::new(PropagationConfig {
        record: RecordMode::None,
        ..PropagationConfig::default()
    });
    let y0 = Phase::PullUp.reference_initial_state();
    let apex_stop = StopConditions {
        stop_on_gamma_negative: true,
        e_final_j_kg: Phase::PullUp.e_final_j_kg(),
        ..StopConditions::default()
    };
    let mut g = reference_guidance(Phase::PullUp);
    let t = sim.propagate(&y0, g.as_mut(), &apex_stop);
    assert_eq!(t.stop_reason, StopReason::GammaNegative);
    let apex = t.final_sample.alt_m;
    let target = StopConditions {
        target_alt_m: Some(apex - 0.0005),
        ..apex_stop
    };
    let mut g = reference_guidance(Phase::PullUp);
    let t2 = sim.propagate(&y0, g.as_mut(), &target);
    assert_eq!(t2.stop_reason, StopReason::TargetAltitude, "apex {apex} m");
    assert!(t2.final_sample.alt_m >= apex - 0.0005);
}

/// Trimmed flight is free: a flight whose residual moments all stay within the 1 N m
/// tolerance has p_trim = 0 (the take-off reference: trimmed throughout).
#[test]
fn trimmed_flight_has_no_trim_penalty() {
    let ev = AscentProblem::new(AscentConfig::for_phase(Phase::TakeOff))
        .unwrap()
        .fly_reference()
        .evaluation;
    assert_eq!(raw(&ev, "t_untrimmed_s"), 0.0);
    assert!(raw(&ev, "max_m_res_nm") <= TRIM_TOLERANCE_NM);
    assert_eq!(raw(&ev, "p_trim"), 0.0);
}

/// Verification (re-flight at half and a quarter of the steps and under small perturbations).
/// The closed-loop reference guidance is insensitive (MODEL.md: "fuel and time within about
/// 1 % for dt 0.1/0.2 s, thrust point +-1 m, density +0.5 %"; the audit: 0.02 % at smaller
/// steps): robust, every change within 1 %. The open-loop bench vector is an artefact of the
/// 0.2 s guidance step (the audit: q_max and Qdot_max change by tens of per cent at smaller
/// steps): not robust, and its largest step change is above 5 %.
#[test]
fn verification_separates_closed_loop_from_step_artefacts() {
    use ascent_shared::verification::{variants, verify, verify_reference};
    let cfg = AscentConfig::for_phase(Phase::Acceleration);
    let names: Vec<String> = variants(&cfg).into_iter().map(|(n, _)| n).collect();
    assert_eq!(
        names,
        [
            "half-step",
            "quarter-step",
            "density+1%",
            "thrust-point+1m",
            "thrust-point-1m",
            "mass+0.5%"
        ]
    );
    let r = verify_reference(&cfg).unwrap();
    assert!(r.robust, "{}", r.verdict);
    assert!(r.max_change <= 0.01);
    let quarter = &r.reflights[1];
    assert!(
        quarter.changes[0] < 0.001,
        "fuel change {}",
        quarter.changes[0]
    );

    let b = verify(&cfg, None, &bench_x()).unwrap();
    assert!(!b.robust);
    let step = b.reflights[0].max_change.max(b.reflights[1].max_change);
    assert!(step > 0.05, "largest step change {step}");
    assert!(b.verdict.starts_with("not robust"));
}

/// The perturbations act on the model: density +1 % raises the peak dynamic pressure of the
/// reference flight's first seconds (q = rho V^2 / 2 at the same start state) by 1 %, and a
/// start mass of +0.5 % is flown.
#[test]
fn perturbations_change_the_model() {
    use ascent_shared::ascent::Perturbation;
    let mut c = AscentConfig::for_phase(Phase::Acceleration);
    let base = AscentProblem::new(c.clone()).unwrap().fly_reference();
    c.perturbation = Perturbation {
        density_factor: 1.01,
        ..Perturbation::default()
    };
    let dense = AscentProblem::new(c.clone()).unwrap().fly_reference();
    let q0 = base.legs[0].trajectory.samples[0].q_pa;
    let q1 = dense.legs[0].trajectory.samples[0].q_pa;
    assert!((q1 / q0 - 1.01).abs() < 1e-12, "{q1} / {q0}");
    c.perturbation = Perturbation {
        density_factor: 0.0,
        ..Perturbation::default()
    };
    assert!(AscentProblem::new(c).is_err());
}
