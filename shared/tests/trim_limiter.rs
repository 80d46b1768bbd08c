//! The trim-aware alpha limiter (issue #23 A, #24; `trim_limiter = { reserve_deg }`): every
//! commanded alpha is cut back to where the elevons trim it with the reserve to spare, so a
//! flown trajectory is trimmed instead of only being penalised for flying untrimmed.

use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::guidance::closed_loop::TrimLimiter;
use ascent_shared::objectives::raw_index;
use ascent_shared::vehicle::{AeroOptions, TrimInput, TvcMode, Vehicle, ELEVON_MAX_DEG};

const BENCH_X_JSON: &str = include_str!("../data/bench_x.json");

fn bench_x() -> Vec<f64> {
    serde_json::from_str(BENCH_X_JSON).expect("bench_x.json is a JSON array")
}

fn standard(limiter: Option<f64>) -> AscentProblem {
    let mut j = serde_json::to_value(AscentConfig::default()).unwrap();
    if let Some(r) = limiter {
        j["trim_limiter"] = serde_json::json!({ "reserve_deg": r });
    }
    AscentProblem::new(serde_json::from_value(j).unwrap()).unwrap()
}

/// The margin's sign against the trim solver (thesis Eq 3.20-3.24, MODEL.md "Trim") over the
/// flight envelope (Mach 0.3-25, alpha 0-12 deg, take-off to empty mass, with and without a
/// TVC moment): a positive margin at reserve r means the solver trims with at most 20 - r deg
/// of elevon wherever the moment is monotone in the elevon, and trims at all everywhere (a
/// sign change within the limits); a negative one at reserve 0 means it saturates. Points
/// within 1e-6 of the boundary are skipped (either answer is right there; the margin is a
/// moment coefficient, 1e-3 to 1e-1 away from it, and the solver's 1-deg search misses two
/// roots closer than that).
#[test]
fn margin_sign_matches_the_trim_solver() {
    let v = Vehicle::wcc(AeroOptions::default());
    let (mut checked, mut limited, mut far_root) = (0, 0, 0);
    for i in 0..=60 {
        let mach = 0.3 + 24.7 * f64::from(i) / 60.0;
        for k in 0..=48 {
            let alpha = f64::from(k) * 0.25;
            for mass in [136_077.0, 100_000.0, 66_000.0] {
                for tvc in [TvcMode::Off, TvcMode::EpsT { eps_t_rad: 0.02 }] {
                    let input = TrimInput {
                        mach,
                        alpha_rad: alpha.to_radians(),
                        q_pa: 40_000.0,
                        thrust_n: 300_000.0,
                        mass_kg: mass,
                        tvc,
                    };
                    let t = v.trim(&input);
                    for reserve in [0.0, 1.0, 3.0] {
                        let m = v.trim_margin(&input, reserve);
                        if m.abs() < 1e-6 {
                            continue;
                        }
                        checked += 1;
                        let at =
                            format!("M {mach:.2} alpha {alpha} mass {mass} {tvc:?} r {reserve}");
                        if m > 0.0 {
                            // A root within [-(20 - r), 20 - r]: the solver trims (it may pick
                            // another root, outside, where the moment has several).
                            assert!(!t.saturated_elevon, "{at}: margin {m} but saturated");
                            if t.elevon_deg.abs() > ELEVON_MAX_DEG - reserve + 1e-9 {
                                far_root += 1;
                            }
                        } else {
                            limited += 1;
                            // No root within the reserve limits: the solver's root (if any)
                            // lies beyond them.
                            assert!(
                                t.saturated_elevon
                                    || t.elevon_deg.abs() >= ELEVON_MAX_DEG - reserve - 1e-6,
                                "{at}: margin {m} but trimmed at {} deg",
                                t.elevon_deg
                            );
                        }
                    }
                }
            }
        }
    }
    assert!(
        checked > 20_000 && limited > 1_000,
        "{checked} checked, {limited} limited"
    );
    // The solver's root nearest 0 deg lies beyond the reserve limits while another lies within
    // them only where the moment has several roots: rarely.
    assert!(far_root * 100 < checked, "{far_root} of {checked}");
}

fn raw(ev: &ascent_shared::ascent::Evaluation, name: &str) -> f64 {
    ev.raw[raw_index(name).unwrap()]
}

/// bench_x (alpha-phi, hold mode) flies 423 of its 1,900 s untrimmed (the audit's figure,
/// issue #23); with the limiter (reserve 1 deg) it flies trimmed throughout: no untrimmed time,
/// p_trim 0, and the elevons stay within the reserve (19 deg; residual moments are the trim
/// solver's tolerance, below 1 N m; plus 0.5 deg for the boundary's
/// drift within a held 0.2 s step) - at the boundary, so the limiter acted.
#[test]
fn bench_x_flies_trimmed_with_the_limiter() {
    let x = bench_x();
    let off = standard(None).evaluate(&x).unwrap();
    assert!((raw(&off, "t_untrimmed_s") - 423.0).abs() < 1.0);
    let p = standard(Some(1.0));
    let on = p.evaluate(&x).unwrap();
    assert_eq!(raw(&on, "t_untrimmed_s"), 0.0);
    assert_eq!(raw(&on, "p_trim"), 0.0);
    assert!(
        on.infeasible_reasons
            .iter()
            .all(|r| !r.starts_with("trim:")),
        "{:?}",
        on.infeasible_reasons
    );
    let f = p.fly(&x).unwrap();
    let airborne: Vec<_> = f.samples().filter(|s| !s.on_ground).collect();
    let max_elevon = airborne
        .iter()
        .map(|s| s.elevon_deg.abs())
        .fold(0.0, f64::max);
    assert!(max_elevon <= 19.5, "max |elevon| {max_elevon} deg");
    assert!(
        max_elevon >= 18.5,
        "the limiter never reached the boundary: {max_elevon} deg"
    );
    let untrimmed: Vec<_> = airborne
        .iter()
        .filter(|s| s.residual_moment_nm.abs() > 1.0)
        .map(|s| {
            (
                s.t_s,
                s.mach,
                s.alpha_rad.to_degrees(),
                s.elevon_deg,
                s.residual_moment_nm,
            )
        })
        .take(5)
        .collect();
    assert!(untrimmed.is_empty(), "untrimmed samples {untrimmed:?}");
    assert_eq!(f.evaluation.raw, on.raw);
}

/// A reserve outside [0, 20) deg is refused with the field's name.
#[test]
fn bad_reserve_is_refused_with_the_field_name() {
    for bad in [-1.0, 20.0, 35.0, f64::NAN] {
        let c = AscentConfig {
            trim_limiter: Some(TrimLimiter { reserve_deg: bad }),
            ..AscentConfig::default()
        };
        let e = AscentProblem::new(c).unwrap_err().to_string();
        assert!(e.contains("trim_limiter.reserve_deg"), "{bad}: {e}");
    }
}

/// A trim slew tolerance outside (0, 1] deg is refused with the field's name; a valid one is
/// accepted.
#[test]
fn bad_slew_tolerance_is_refused_with_the_field_name() {
    use ascent_shared::ascent::TrimSlewTolerance;
    for bad in [0.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
        let c = AscentConfig {
            trim_slew_tolerance: Some(TrimSlewTolerance { attitude_deg: bad }),
            ..AscentConfig::default()
        };
        let e = AscentProblem::new(c).unwrap_err().to_string();
        assert!(e.contains("trim_slew_tolerance.attitude_deg"), "{bad}: {e}");
    }
    let c = AscentConfig {
        trim_slew_tolerance: Some(TrimSlewTolerance { attitude_deg: 0.1 }),
        ..AscentConfig::default()
    };
    assert!(AscentProblem::new(c).is_ok());
}
