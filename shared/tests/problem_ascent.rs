//! Tests of the ascent problems (`ascent_shared::ascent`): dimensions and bounds of the thesis
//! cases (Table 7.5, Eq 5.26), configuration and decision-vector validation, finite objectives
//! for flights that fail, and an end-to-end evaluation of the benchmark decision vector of the
//! standard problem (section 7.1).

use ascent_shared::ascent::{AscentConfig, AscentError, AscentProblem, ControlBounds};
use ascent_shared::objectives::{raw_index, RAW_NAMES};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::StopReason;
use ascent_shared::{EvalError, Problem};

/// The benchmark decision vector (also used by `ascent simulate --bench`).
const BENCH_X_JSON: &str = include_str!("../data/bench_x.json");

fn bench_x() -> Vec<f64> {
    serde_json::from_str(BENCH_X_JSON).expect("bench_x.json is a JSON array")
}

fn problem(set: &str, nodes: usize) -> AscentProblem {
    AscentProblem::new(AscentConfig {
        parameter_set: Some(set.into()),
        nodes: Some(nodes),
        ..AscentConfig::default()
    })
    .expect("valid configuration")
}

/// Table 7.5: CN2 = (E_hat, alpha) with the throttle law, CN3 = (E_hat, alpha, phi) (standard
/// problem), CN4 = (E_hat, alpha, phi, eps_T); 6, 8, 10, 12 nodes; D = m (n - 1) (Eq 5.26, first
/// node fixed). Exact integers. (The thesis text says CN3.6 has dimension 18 like CN2.10; Eq 5.26
/// gives 15 for CN3.6: the text counts the fixed node.)
#[test]
fn val_table_7_5_dimensions_and_bounds() {
    for (set, m) in [("alpha-law", 2), ("alpha-phi", 3), ("alpha-phi-eps", 4)] {
        for n in [6usize, 8, 10, 12] {
            let p = problem(set, n);
            let nf = n - 1;
            assert_eq!(p.dim(), m * nf, "{set} with {n} nodes");
            let b = p.bounds();
            b.validate().unwrap();
            // E_hat block: [E_hat_0, 1] with E_hat_0 of h 350 m, V 220 m/s vs 48 km / 7 km/s.
            let e0 = (9.80665 * 350.0 + 0.5 * 220.0f64.powi(2))
                / (9.80665 * 48_000.0 + 0.5 * 7_000.0f64.powi(2));
            for k in 0..nf {
                assert!((b.lower[k] - e0).abs() < 1e-12);
                assert_eq!(b.upper[k], 1.0);
                // alpha in [0, 3.5] deg, in radians (section 7.1).
                assert_eq!(b.lower[nf + k], 0.0);
                assert!((b.upper[nf + k] - 3.5f64.to_radians()).abs() < 1e-15);
            }
            if m >= 3 {
                for k in 0..nf {
                    assert_eq!(b.lower[2 * nf + k], 0.4);
                    assert_eq!(b.upper[2 * nf + k], 1.0);
                }
            }
            if m == 4 {
                // Table 7.4: eps_T in [-25, 5] deg.
                for k in 0..nf {
                    assert!((b.lower[3 * nf + k] + 25f64.to_radians()).abs() < 1e-15);
                    assert!((b.upper[3 * nf + k] - 5f64.to_radians()).abs() < 1e-15);
                }
            }
            assert_eq!(p.n_obj(), 3, "Table 7.14 objectives f1, f2, f4");
        }
    }
}

/// Section 7.1 standard problem: alpha-phi, 8 nodes (7 free), D = 21; Tables 7.12 and 7.16 for the
/// other phases (take-off 4 nodes alpha [0, 12] deg, phi [0.5, 2]; pull-up 6 nodes, phi [0, 2]);
/// the mission concatenates the three (3 * 3 + 3 * 7 + 3 * 5 = 45).
#[test]
fn val_section_7_1_standard_and_phase_defaults() {
    let p = AscentProblem::standard().unwrap();
    assert_eq!(p.dim(), 21);
    assert_eq!(p.phase(), Phase::Acceleration);
    assert_eq!(p.name(), "acceleration");
    let t = AscentProblem::new(AscentConfig::for_phase(Phase::TakeOff)).unwrap();
    assert_eq!(t.dim(), 9);
    assert!((t.bounds().upper[3] - 12f64.to_radians()).abs() < 1e-15);
    assert_eq!(t.bounds().lower[6], 0.5);
    assert_eq!(t.bounds().upper[6], 2.0);
    assert_eq!(t.n_obj(), 4, "Table 7.12: f1, f2, f4, f6");
    let u = AscentProblem::new(AscentConfig::for_phase(Phase::PullUp)).unwrap();
    assert_eq!(u.dim(), 15);
    assert_eq!(u.bounds().lower[10], 0.0);
    assert_eq!(u.bounds().upper[10], 2.0);
    let m = AscentProblem::new(AscentConfig::for_phase(Phase::Mission)).unwrap();
    assert_eq!(m.dim(), 9 + 21 + 15);
}

#[test]
fn bad_configurations_are_errors() {
    let bad = |c: AscentConfig| AscentProblem::new(c).unwrap_err();
    let e = bad(AscentConfig {
        nodes: Some(1),
        ..AscentConfig::default()
    });
    assert!(e.to_string().contains("nodes"), "{e}");
    let e = bad(AscentConfig {
        objectives: Some(vec!["f1".into(), "f2+p_qq".into()]),
        ..AscentConfig::default()
    });
    assert!(matches!(e, AscentError::Objective(_)), "{e}");
    assert!(e.to_string().contains("p_qq"), "{e}");
    let e = bad(AscentConfig {
        objectives: Some(vec![]),
        ..AscentConfig::default()
    });
    assert!(matches!(e, AscentError::Objective(_)));
    let e = bad(AscentConfig {
        phase: "orbit".into(),
        ..AscentConfig::default()
    });
    assert!(matches!(e, AscentError::UnknownPhase(_)));
    let e = bad(AscentConfig {
        parameter_set: Some("alpha-beta".into()),
        ..AscentConfig::default()
    });
    assert!(e.to_string().contains("alpha-beta"), "{e}");
    let e = bad(AscentConfig {
        bounds: ControlBounds {
            alpha_deg: Some([3.0, 1.0]),
            ..ControlBounds::default()
        },
        ..AscentConfig::default()
    });
    assert!(e.to_string().contains("alpha_deg"), "{e}");
    // Unknown fields are refused (deny_unknown_fields).
    let r: Result<AscentConfig, _> =
        serde_json::from_str(r#"{"phase": "acceleration", "nodez": 8}"#);
    assert!(r.is_err());
    let c: AscentConfig =
        serde_json::from_str(r#"{"phase": "pull-up", "nodes": 6, "objectives": ["f2", "f4+f5"]}"#)
            .unwrap();
    assert_eq!(AscentProblem::new(c).unwrap().n_obj(), 2);
    // The coordinator's constraint names.
    let mut m = std::collections::BTreeMap::new();
    m.insert("q_max_pa".to_string(), 90_000.0);
    let c = AscentConfig::from_spec("acceleration", "alpha-phi", 8, &m).unwrap();
    assert_eq!(c.constraints.q_max_pa, 90_000.0);
    m.insert("q_max".to_string(), 1.0);
    assert!(AscentConfig::from_spec("acceleration", "alpha-phi", 8, &m).is_err());
}

#[test]
fn bad_decision_vectors_are_typed_errors() {
    let p = AscentProblem::standard().unwrap();
    let mut x = bench_x();
    assert_eq!(x.len(), 21);
    assert_eq!(
        p.evaluate(&x[..20]).unwrap_err(),
        EvalError::WrongLength {
            expected: 21,
            got: 20
        }
    );
    x[3] = f64::NAN;
    assert!(matches!(
        p.fitness(&x),
        Err(EvalError::NonFinite { index: 3, .. })
    ));
    x[3] = f64::INFINITY;
    assert!(matches!(
        p.evaluate(&x),
        Err(EvalError::NonFinite { index: 3, .. })
    ));
    let mut x = bench_x();
    x[7] = 1.0; // alpha = 57 deg, outside [0, 3.5] deg
    assert!(matches!(
        p.evaluate(&x),
        Err(EvalError::OutOfBounds { index: 7, .. })
    ));
    let mut x = bench_x();
    x[0] = 1.5; // E_hat > 1
    assert!(matches!(
        p.fly(&x),
        Err(EvalError::OutOfBounds { index: 0, .. })
    ));
}

/// A flight that never gets going (alpha 0 and phi 0.4 at every free node: it dives into the
/// ground; and a take-off with no thrust) crashes or stalls; every component stays finite, the
/// no-flight penalty (Eq 5.35) is positive.
#[test]
fn failing_flights_give_finite_objectives() {
    let p = AscentProblem::standard().unwrap();
    let mut x = vec![0.002, 0.004, 0.01, 0.05, 0.2, 0.6, 1.0];
    x.extend([0.0; 7]);
    x.extend([0.4; 7]);
    let ev = p.evaluate(&x).unwrap();
    assert_eq!(ev.stop_reason, StopReason::Crash);
    assert!(ev.raw[raw_index("p_nf").unwrap()] > 9.0);
    assert!(ev.raw.iter().all(|v| v.is_finite()), "{:?}", ev.raw);
    assert!(ev.objectives.iter().all(|v| v.is_finite()));
    assert_eq!(ev.raw.len(), RAW_NAMES.len());
    assert!(!ev.feasible);
    assert!(ev.raw[raw_index("c_E").unwrap()] > 0.01);

    let cfg = AscentConfig {
        phase: "take-off".into(),
        bounds: ControlBounds {
            phi: Some([0.0, 2.0]),
            ..ControlBounds::default()
        },
        initial_controls: ascent_shared::ascent::InitialControls {
            magnitude: Some(0.0),
            alpha_deg: Some(0.0),
            ..Default::default()
        },
        ..AscentConfig::default()
    };
    let t = AscentProblem::new(cfg).unwrap();
    let mut x = t.bounds().lower.clone();
    // Nodes at increasing E_hat with zero thrust.
    x[0] = 0.6;
    x[1] = 0.8;
    x[2] = 1.0;
    let ev = t.evaluate(&x).unwrap();
    assert!(ev.raw.iter().all(|v| v.is_finite()), "{:?}", ev.raw);
    assert!(!ev.feasible);
    assert_ne!(ev.stop_reason, StopReason::TargetVelocity);
}

/// End-to-end: the benchmark vector flies the standard problem (section 7.1) to the target
/// velocity 7,000 m/s (stop refined to the target: tolerance 0.01 m/s); the final altitude lies
/// within 10 % of the 48 km objective (a hand-derived schedule, not an optimum); f1 = c_E + p_Emon
/// and f4 = c_fm + p_fm are consistent with the final state.
#[test]
fn val_standard_problem_bench_vector_reaches_7000_m_s() {
    let p = AscentProblem::standard().unwrap();
    let flight = p.fly(&bench_x()).unwrap();
    let ev = &flight.evaluation;
    assert_eq!(ev.stop_reason, StopReason::TargetVelocity, "{ev:?}");
    let r = ev.raw_objectives();
    assert!((r.v_f_m_s - 7_000.0).abs() < 0.01, "{}", r.v_f_m_s);
    assert!((r.h_f_m - 48_000.0).abs() < 4_800.0, "{}", r.h_f_m);
    let fuel = 135_563.0 - r.m_f_kg;
    assert!((r.fuel_kg - fuel).abs() < 1e-6);
    assert!((r.c_fm - fuel / 136_079.0).abs() < 1e-12);
    let e_hat = (9.80665 * r.h_f_m + 0.5 * r.v_f_m_s.powi(2))
        / (9.80665 * 48_000.0 + 0.5 * 7_000.0f64.powi(2));
    assert!((r.c_E - (1.0 - e_hat)).abs() < 1e-12);
    assert!(ev.raw.iter().all(|v| v.is_finite()));
    assert_eq!(ev.objectives.len(), 3);
    assert_eq!(ev.objectives[0], r.f1);
    assert_eq!(ev.objectives[1], r.f2);
    assert_eq!(ev.objectives[2], r.f4);
    // Fitness equals the evaluation's objectives (deterministic: same bits).
    assert_eq!(p.fitness(&bench_x()).unwrap(), ev.objectives);
    // The trajectory is recorded at every guidance step.
    let n = flight.samples().count();
    assert!(
        n as f64 > r.t_f_s / 0.2 * 0.99,
        "{n} samples for {} s",
        r.t_f_s
    );
}

#[test]
fn problem_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<AscentProblem>();
}

/// The mission chains take-off -> acceleration -> pull-up: the decision vector is the
/// concatenation (9 + 21 + 15), each leg starts where the previous one ended (same time and
/// mass, exactly), and the objectives are finite.
#[test]
fn mission_chains_the_three_phases() {
    let m = AscentProblem::new(AscentConfig::for_phase(Phase::Mission)).unwrap();
    let mut x = vec![0.7, 0.85, 1.0, 0.2, 0.2, 0.15, 1.0, 1.0, 1.0];
    x.extend(bench_x());
    x.extend([0.9, 0.95, 0.97, 0.99, 1.0]);
    x.extend([0.1, 0.05, 0.02, 0.0, 0.0]);
    x.extend([1.0, 1.0, 1.0, 0.5, 0.0]);
    assert_eq!(x.len(), m.dim());
    let f = m.fly(&x).unwrap();
    assert!(!f.legs.is_empty());
    assert_eq!(f.legs[0].phase, Phase::TakeOff);
    let phases = [Phase::TakeOff, Phase::Acceleration, Phase::PullUp];
    for (i, w) in f.legs.windows(2).enumerate() {
        assert_eq!(w[1].phase, phases[i + 1]);
        let a = &w[0].trajectory.final_sample;
        let b = &w[1].trajectory.samples[0];
        assert_eq!(a.t_s, b.t_s);
        assert_eq!(a.mass_kg, b.mass_kg);
    }
    assert_eq!(f.evaluation.leg_stop_reasons.len(), f.legs.len());
    assert!(f.evaluation.raw.iter().all(|v| v.is_finite()));
    let r = f.evaluation.raw_objectives();
    // c_fm is measured from the take-off mass for the mission (Eq 5.28).
    assert!((r.c_fm - (136_079.0 - r.m_f_kg) / 136_079.0).abs() < 1e-12);
}

/// A propagation that diverges (a 1e-200 kg vehicle: the first RK4 step is non-finite) stops
/// with `NonFinite` and still gets finite objectives, every component within +-PENALTY_CAP.
#[test]
fn diverging_trajectory_gives_finite_objectives() {
    let cfg = AscentConfig {
        initial_state: Some(ascent_shared::ascent::InitialState {
            alt_m: 350.0,
            vel_m_s: 220.0,
            gamma_deg: 25.0,
            mass_kg: 1e-200,
        }),
        ..AscentConfig::default()
    };
    let p = AscentProblem::new(cfg).unwrap();
    let ev = p.evaluate(&bench_x()).unwrap();
    assert!(
        matches!(ev.stop_reason, StopReason::NonFinite(_)),
        "{:?}",
        ev.stop_reason
    );
    assert!(!ev.feasible);
    let cap = ascent_shared::objectives::PENALTY_CAP;
    assert!(
        ev.raw.iter().all(|v| v.is_finite() && v.abs() <= cap),
        "{:?}",
        ev.raw
    );
    assert!(ev.objectives.iter().all(|v| v.is_finite()));
}

/// Table 7.2 (constraint handling cases CH1-CH6) and Table 7.1 as objective sets: every
/// expression parses and composes to the sum of its components (exact up to round-off, 1e-12).
#[test]
fn val_table_7_2_objective_sets_compose() {
    let cases: [&[&str]; 6] = [
        &["c_E+p_Emon", "p_q+p_qdot+p_na+p_trim"],
        &["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim"],
        &["c_E+p_Emon", "p_q+p_qdot+p_na+p_trim+p_gamma"],
        &["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim+p_gamma"],
        &["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim", "p_gamma"],
        &["f1", "f2+f3"],
    ];
    let p = AscentProblem::standard().unwrap();
    let ev = p.evaluate(&bench_x()).unwrap();
    let r = ev.raw_objectives();
    let expect: [Vec<f64>; 6] = [
        vec![r.c_E + r.p_Emon, r.p_q + r.p_qdot + r.p_na + r.p_trim],
        vec![r.f1, r.f2],
        vec![r.f1, r.p_q + r.p_qdot + r.p_na + r.p_trim + r.p_gamma],
        vec![r.f1, r.f2 + r.p_gamma],
        vec![r.f1, r.f2, r.f3],
        vec![r.f1, r.f2 + r.f3],
    ];
    for (case, want) in cases.iter().zip(expect) {
        let cfg = AscentConfig {
            objectives: Some(case.iter().map(|s| s.to_string()).collect()),
            ..AscentConfig::default()
        };
        let q = AscentProblem::new(cfg).unwrap();
        assert_eq!(q.n_obj(), case.len());
        let got = q.fitness(&bench_x()).unwrap();
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() <= 1e-12 * w.abs().max(1.0),
                "{case:?}: {got:?} vs {want:?}"
            );
        }
    }
}

/// A configuration survives a JSON round trip (the coordinator ships it as a table).
#[test]
fn config_round_trip() {
    let c = AscentConfig {
        parameter_set: Some("alpha-law".into()),
        nodes: Some(10),
        fixed_ftvc: Some(0.5),
        objectives: Some(vec!["f1".into(), "f2".into(), "f4".into()]),
        ..AscentConfig::default()
    };
    let j = serde_json::to_string(&c).unwrap();
    let back: AscentConfig = serde_json::from_str(&j).unwrap();
    let (a, b) = (
        AscentProblem::new(c).unwrap(),
        AscentProblem::new(back).unwrap(),
    );
    assert_eq!(a.bounds(), b.bounds());
    assert_eq!(a.dim(), 18, "CN2.10 / TVC-S2 with 10 nodes: 2 * 9");
    assert_eq!(a.objective_set(), b.objective_set());
}

/// TVC-S2 (Table 7.4): throttle law with F_TVC fixed at 0.5 deflects the thrust; without it the
/// thrust stays on the body axis (eps_T = 0 at every sample).
#[test]
fn fixed_ftvc_deflects_the_thrust() {
    let mk = |fixed: Option<f64>| {
        AscentProblem::new(AscentConfig {
            parameter_set: Some("alpha-law".into()),
            nodes: Some(10),
            fixed_ftvc: fixed,
            ..AscentConfig::default()
        })
        .unwrap()
    };
    let mut x: Vec<f64> = (1..=9).map(|k| k as f64 / 9.0).collect();
    x.extend([2f64.to_radians(); 9]);
    let with = mk(Some(0.5)).fly(&x).unwrap();
    let without = mk(None).fly(&x).unwrap();
    assert!(with.samples().any(|s| s.eps_t_rad.abs() > 1e-6));
    assert!(without.samples().all(|s| s.eps_t_rad == 0.0));
    assert!(AscentProblem::new(AscentConfig {
        parameter_set: Some("alpha-phi-ftvc".into()),
        fixed_ftvc: Some(0.5),
        ..AscentConfig::default()
    })
    .is_err());
}

/// `evaluate` streams the samples into the objectives; `fly` records them first. Both give the
/// same bits (acceleration bench vector, and the mission chain).
#[test]
fn evaluate_and_fly_agree_bitwise() {
    let p = AscentProblem::standard().unwrap();
    let x = bench_x();
    assert_eq!(p.evaluate(&x).unwrap(), p.fly(&x).unwrap().evaluation);
    let m = AscentProblem::new(AscentConfig::for_phase(Phase::Mission)).unwrap();
    let mut x = vec![0.7, 0.85, 1.0, 0.2, 0.2, 0.15, 1.0, 1.0, 1.0];
    x.extend(bench_x());
    x.extend([0.9, 0.95, 0.97, 0.99, 1.0]);
    x.extend([0.1, 0.05, 0.02, 0.0, 0.0]);
    x.extend([1.0, 1.0, 1.0, 0.5, 0.0]);
    assert_eq!(m.evaluate(&x).unwrap(), m.fly(&x).unwrap().evaluation);
}

/// Eq 5.29 cross-check: c_Q from the trapezoid over the guidance-step samples agrees with the
/// heat load integrated by the propagator's RK4 (Sample::heat_load_j_m2) on the reference
/// acceleration run, to 0.5 % (the trapezoid's error at 0.2 s steps on a smooth Qdot history).
#[test]
fn val_eq_5_29_heat_load_matches_the_integrator() {
    let p = AscentProblem::standard().unwrap();
    let f = p.fly_reference();
    let s: Vec<_> = f.samples().collect();
    let (a, b) = (s[0], s[s.len() - 1]);
    let rk4 = (b.heat_load_j_m2 - a.heat_load_j_m2) / ((b.t_s - a.t_s) * 8.0e6);
    let c_q = f.evaluation.raw_objectives().c_Q;
    assert!(rk4 > 0.1, "{rk4}");
    assert!((c_q - rk4).abs() <= 5e-3 * rk4, "c_Q {c_q} vs RK4 {rk4}");
}
