//! The whole mission flown end to end (issue #24; thesis section 8.2's recommendations for a
//! whole-mission optimisation: consecutive phases, controls continuous across the phase
//! boundaries with fixed derivatives there, the boundary locations as decision variables, a
//! pull-up with user-specified conditions, the relative circular velocity as the target).

use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::guidance::MonotoneHermite;
use ascent_shared::propagation::specific_energy_j_kg;
use ascent_shared::Problem;

fn mission(extra: serde_json::Value) -> Result<AscentProblem, String> {
    let mut j = serde_json::json!({
        "phase": "mission",
        "parameter_set": "gamma-law",
        "constraints": { "q_max_pa": 95000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 },
        "bounds": { "gamma_deg": [0.0, 30.0], "phi": [0.4, 1.0] },
        "propagation": { "max_time_s": 3000.0 },
        "mission": {},
    });
    if let serde_json::Value::Object(m) = extra {
        for (k, v) in m {
            j[k] = v;
        }
    }
    let c: AscentConfig = serde_json::from_value(j).map_err(|e| e.to_string())?;
    AscentProblem::new(c).map_err(|e| e.to_string())
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// A hand-made vector for the default node counts (take-off 4, acceleration 8, pull-up 6) of
/// the gamma-law: per leg the interior nodes' E_hat fractions and gamma_c values, the shared
/// boundary node's gamma_c, then the pull-up's start energy and the cut-off q.
fn vector(e_sw_mj_kg: f64, cutoff_q_pa: f64) -> Vec<f64> {
    let mut x = vec![0.33, 0.66, deg(10.0), deg(18.0), deg(22.0)];
    x.extend([0.0032, 0.0217, 0.0375, 0.147, 0.727, 0.8569]);
    x.extend([0.17, 8.84, 17.75, 4.9, 0.14, 0.25, 0.5].map(deg));
    x.extend([0.1, 0.3, 0.5, 0.7, 1.0]);
    x.extend([10.0, 20.0, 20.0, 15.0, 5.0].map(deg));
    x.extend([e_sw_mj_kg, cutoff_q_pa]);
    x
}

/// Layout of the end-to-end vector: the gamma-law has one node parameter besides E_hat, so the
/// take-off has 2 interior nodes + its boundary value (2 * 2 + 1), the acceleration 6 + 1
/// (2 * 6 + 1), the pull-up 5 free nodes (2 * 5), then the two boundary variables: 30 in all.
/// The boundary node's range is the intersection of both legs' ranges; the last two entries
/// carry the `[mission]` bounds.
#[test]
fn end_to_end_vector_layout_and_bounds() {
    let p = mission(serde_json::json!({})).unwrap();
    assert_eq!(p.dim(), 30);
    let b = p.bounds();
    // E_hat fractions in [0, 1].
    for i in [0, 1, 5, 6, 7, 8, 9, 10, 18, 19, 20, 21, 22] {
        assert_eq!((b.lower[i], b.upper[i]), (0.0, 1.0), "index {i}");
    }
    assert_eq!((b.lower[28], b.upper[28]), (20.0, 27.5));
    assert_eq!((b.lower[29], b.upper[29]), (500.0, 20_000.0));
    // Take-off gamma range [0, 10] deg against acceleration [0, 30] deg: the boundary node
    // (index 4) gets [0, 10].
    let q = mission(serde_json::json!({
        "take_off": { "bounds": { "gamma_deg": [0.0, 10.0] } },
        "mission": { "pull_up_energy_mj_kg": [22.0, 26.0], "cutoff_q_pa": [1000.0, 5000.0] },
    }))
    .unwrap();
    assert!((q.bounds().upper[2] - deg(10.0)).abs() < 1e-15);
    assert!((q.bounds().upper[4] - deg(10.0)).abs() < 1e-15);
    assert!((q.bounds().upper[11] - deg(30.0)).abs() < 1e-15);
    assert_eq!(q.bounds().lower[28], 22.0);
    assert_eq!(q.bounds().upper[29], 5000.0);
}

/// Bad `[mission]` settings are errors that name the field.
#[test]
fn bad_mission_settings_name_the_field() {
    let cases = [
        (
            serde_json::json!({ "mission": { "pull_up_energy_mj_kg": [26.0, 22.0] } }),
            "mission.pull_up_energy_mj_kg",
        ),
        (
            serde_json::json!({ "mission": { "pull_up_energy_mj_kg": [0.01, 22.0] } }),
            "mission.pull_up_energy_mj_kg",
        ),
        (
            serde_json::json!({ "mission": { "pull_up_energy_mj_kg": [20.0, 40.0] } }),
            "mission.pull_up_energy_mj_kg",
        ),
        (
            serde_json::json!({ "mission": { "cutoff_q_pa": [0.0, 100.0] } }),
            "mission.cutoff_q_pa",
        ),
        (
            serde_json::json!({ "mission": { "cutoff_q_pa": [f64::MAX, 1.0] } }),
            "mission.cutoff_q_pa",
        ),
        (
            serde_json::json!({ "mission": { "cut_off": 1.0 } }),
            "unknown field `cut_off`",
        ),
        (
            serde_json::json!({ "bounds": { "e_hat": [0.0, 1.0], "gamma_deg": [0.0, 30.0] } }),
            "bounds.e_hat",
        ),
        (
            serde_json::json!({ "pull_up": { "parameter_set": "gammadot-law" } }),
            "one parameter set",
        ),
        (
            serde_json::json!({ "take_off": { "bounds": { "gamma_deg": [0.0, 5.0] } },
                                "acceleration": { "bounds": { "gamma_deg": [6.0, 30.0] } } }),
            "do not overlap",
        ),
        (
            serde_json::json!({ "phase": "pull-up" }),
            "[mission] table is for phase = mission",
        ),
    ];
    for (extra, want) in cases {
        let e = mission(extra.clone()).expect_err(&extra.to_string());
        assert!(e.contains(want), "{extra}: {e}");
    }
}

/// With flat ends the interpolant keeps its node values and has zero slope at the ends (a
/// one-sided difference over 1e-6, whose error is |f''| 1e-6 / 2 with |f''| < 100 here:
/// |slope| < 1e-4), while the plain interpolant's end slope is above 1 and an interior slope is
/// untouched.
#[test]
fn flat_ends_have_zero_end_slopes() {
    let h = MonotoneHermite::new(vec![0.0, 0.5, 1.0], vec![0.0, 1.0, 3.0]).unwrap();
    let f = h.clone().with_flat_ends(true, true);
    for (x, y) in [(0.0, 0.0), (0.5, 1.0), (1.0, 3.0)] {
        assert_eq!(f.eval(x), y);
    }
    let d = 1e-6;
    assert!(((f.eval(d) - f.eval(0.0)) / d).abs() < 1e-4);
    assert!(((f.eval(1.0) - f.eval(1.0 - d)) / d).abs() < 1e-4);
    assert!(
        (h.eval(1.0) - h.eval(1.0 - d)) / d > 1.0,
        "the plain end slope is not flat"
    );
    let mid = |g: &MonotoneHermite| (g.eval(0.5 + d) - g.eval(0.5 - d)) / (2.0 * d);
    assert!((mid(&f) - mid(&h)).abs() < 1e-4);
}

/// The legs switch where the specific energy reaches their end energies, in order, then the
/// engine stops when q falls below the cut-off, and the flight coasts with phi = 0 and alpha
/// decaying to 0: in both guidance modes. A low pull-up start energy (2 MJ/kg) makes the
/// hand-made vector reach all three switches. Tolerances: the energy at a switch sample is
/// within 1 % of the end energy (hold mode latches at the first 0.2 s guidance step past it);
/// the cut-off sample's q within 5 % of the cut-off.
#[test]
fn legs_switch_by_energy_then_the_engine_stops() {
    for mode in ["hold", "continuous"] {
        let p = mission(serde_json::json!({
            "propagation": { "guidance_mode": mode, "max_time_s": 3000.0 },
            "mission": { "pull_up_energy_mj_kg": [1.0, 27.5] },
        }))
        .unwrap();
        let e_to = specific_energy_j_kg(350.0, 220.0);
        let e_sw = 2.0e6;
        let q_cut = 20_000.0;
        let f = p.fly(&vector(2.0, q_cut)).unwrap();
        let whats: Vec<usize> = f.events.iter().map(|e| e.what).collect();
        assert_eq!(whats, vec![1, 2, usize::MAX], "{mode}: {:?}", f.events);
        assert!(f.events.windows(2).all(|w| w[0].t_s < w[1].t_s), "{mode}");
        let traj = &f.legs[0].trajectory;
        let at = |t: f64| {
            traj.samples
                .iter()
                .find(|s| s.t_s >= t - 1e-9)
                .expect("a sample at the switch")
        };
        for (ev, e_end) in f.events[..2].iter().zip([e_to, e_sw]) {
            let s = at(ev.t_s);
            let e = specific_energy_j_kg(s.alt_m, s.vel_m_s);
            assert!(
                (e / e_end - 1.0).abs() < 0.01,
                "{mode}: switch {} at E {e} J/kg against {e_end}",
                ev.what
            );
        }
        let t_cut = f.events[2].t_s;
        let s = at(t_cut);
        assert!(
            s.q_pa < q_cut * 1.05 && s.q_pa > q_cut * 0.95,
            "{mode}: {}",
            s.q_pa
        );
        let after: Vec<_> = traj
            .samples
            .iter()
            .filter(|s| s.t_s > t_cut + 1.0)
            .collect();
        assert!(!after.is_empty(), "{mode}: a coast after the cut-off");
        assert!(
            after.iter().all(|s| s.phi == 0.0 && s.thrust_n == 0.0),
            "{mode}"
        );
        let late = after
            .iter()
            .find(|s| s.t_s > t_cut + 20.0)
            .expect("20 s of coast");
        assert!(
            late.alpha_rad.abs() < deg(12.0) * (-5.0f64).exp() + deg(0.5),
            "{mode}"
        );
        let fuel_cut = s.mass_kg;
        assert!(after
            .iter()
            .all(|s| s.mass_kg == fuel_cut || mode == "hold"));
    }
}

/// The end-to-end flight is deterministic and its evaluation agrees with its flight (the fast
/// path [`Problem::fitness`] and [`AscentProblem::fly`] give the same objectives bit for bit).
#[test]
fn end_to_end_evaluation_matches_its_flight() {
    let p = mission(serde_json::json!({
        "propagation": { "guidance_mode": "continuous", "max_time_s": 3000.0 },
        "mission": { "pull_up_energy_mj_kg": [1.0, 27.5] },
    }))
    .unwrap();
    let x = vector(2.0, 20_000.0);
    let a = p.fitness(&x).unwrap();
    let b = p.fitness(&x).unwrap();
    let f = p.fly(&x).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, f.evaluation.objectives);
    assert!(!f.evaluation.feasible);
    assert!(!f.evaluation.infeasible_reasons.is_empty());
}

/// `law_limits`: the throttle law aims at its own limits while the penalties measure the
/// constraints. An acceleration flight of the gamma-law at gamma_c = 2 deg (hold mode, 600 s)
/// rides the law's q limit: with the law at 40 kPa its peak q is within 17.5 % of 40 kPa
/// (44.6 kPa: the law's integral terms overshoot), below the 95 kPa constraint (p_q = 0), while with the law at the
/// constraint its peak q is above 50 kPa (54 kPa); `law_limits` equal to `constraints` flies the same
/// bits as none.
#[test]
fn law_limits_move_the_throttle_law_not_the_constraints() {
    let fly = |law: serde_json::Value| {
        let mut j = serde_json::json!({
            "phase": "acceleration",
            "parameter_set": "gamma-law",
            "nodes": 4,
            "bounds": { "gamma_deg": [0.0, 30.0], "phi": [0.4, 1.0] },
            "propagation": { "max_time_s": 600.0 },
        });
        if !law.is_null() {
            j["law_limits"] = law;
        }
        let c: AscentConfig = serde_json::from_value(j).unwrap();
        let p = AscentProblem::new(c).unwrap();
        let x = [0.2, 0.5, 0.9].into_iter().chain([2.0, 2.0, 2.0].map(deg));
        p.fly(&x.collect::<Vec<_>>())
            .unwrap()
            .evaluation
            .raw_objectives()
    };
    let none = fly(serde_json::Value::Null);
    let same =
        fly(serde_json::json!({ "q_max_pa": 95000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 }));
    assert_eq!(none.to_vec(), same.to_vec());
    let low =
        fly(serde_json::json!({ "q_max_pa": 40000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 }));
    assert!(none.max_q_pa > 50_000.0, "{}", none.max_q_pa);
    assert!(
        low.max_q_pa < 47_000.0 && low.max_q_pa > 30_000.0,
        "{}",
        low.max_q_pa
    );
    assert_eq!(low.p_q, 0.0);
    let e = mission(serde_json::json!({ "law_limits": { "q_max_pa": -1.0 } })).unwrap_err();
    assert!(e.contains("law_limits.q_max_pa"), "{e}");
}

/// `mission.transfer_min_apex_m`: the flight may end at its apex at or above the floor and
/// transfer to the orbit. The merged reference (MODEL.md's reference guidance, apex 148.6 km,
/// the 4,450-4,502 kg Hohmann-type payload) then has no target miss with a 120 km floor
/// and f7 = 0; with a 150 km floor it misses by the reason naming the floor and f7 =
/// (150 - 148.6) / 150 within 1e-3. Without the table's key f7 is Eq 7.2's |408 - 148.6| / 408.
/// A floor above the orbit altitude is an error naming the field.
#[test]
fn transfer_floor_accepts_an_apex_above_it() {
    let with = |floor: Option<f64>| {
        let m = match floor {
            Some(f) => serde_json::json!({ "transfer_min_apex_m": f }),
            None => serde_json::json!({}),
        };
        mission(serde_json::json!({ "mission": m }))
            .unwrap()
            .fly_reference()
    };
    let direct = with(None);
    let f7 = |f: &ascent_shared::ascent::Flight| f.evaluation.raw_objectives().f7;
    let h = direct.legs[0].trajectory.final_sample.alt_m;
    assert!((h - 148_600.0).abs() < 500.0, "{h}");
    assert!((f7(&direct) - (408_000.0 - h) / 408_000.0).abs() < 1e-12);
    let reasons = |f: &ascent_shared::ascent::Flight| f.evaluation.infeasible_reasons.join("; ");
    assert!(
        reasons(&direct).contains("target: h = 408000 m"),
        "{}",
        reasons(&direct)
    );
    let low = with(Some(120_000.0));
    assert_eq!(f7(&low), 0.0);
    assert!(!reasons(&low).contains("mission:"), "{}", reasons(&low));
    // The path constraints still fail the reference.
    assert!(!low.evaluation.feasible);
    let high = with(Some(150_000.0));
    assert!((f7(&high) - (150_000.0 - h) / 150_000.0).abs() < 1e-3);
    assert!(
        reasons(&high).contains("below the transfer floor 150000 m"),
        "{}",
        reasons(&high)
    );
    let e =
        mission(serde_json::json!({ "mission": { "transfer_min_apex_m": 500000.0 } })).unwrap_err();
    assert!(e.contains("mission.transfer_min_apex_m"), "{e}");
}

/// With a transfer floor, a flight that ends neither at its apex nor at the orbit altitude
/// (here the time limit, 300 s into the acceleration) has no apex to transfer from: f7 is the
/// direct ascent's shortfall to the orbit altitude, |408 km - h_f| / 408 km, not the shortfall
/// below the floor (which gave a coast still climbing above the floor at the time limit
/// f7 = 0: the first limiter runs' fronts were full of such flights).
#[test]
fn transfer_floor_does_not_excuse_a_flight_that_never_reached_its_apex() {
    let p = mission(serde_json::json!({
        "mission": { "transfer_min_apex_m": 120000.0 },
        "propagation": { "max_time_s": 300.0 },
    }))
    .unwrap();
    let f = p.fly(&vector(20.5, 2500.0)).unwrap();
    let ev = &f.evaluation;
    assert_eq!(
        ev.stop_reason,
        ascent_shared::propagation::StopReason::TimeLimit
    );
    let h = f.legs.last().unwrap().trajectory.final_sample.alt_m;
    assert!(h < 120_000.0, "{h}");
    let f7 = ev.raw_objectives().f7;
    assert!(
        (f7 - (408_000.0 - h) / 408_000.0).abs() < 1e-12,
        "f7 {f7}, h {h}"
    );
    assert!(f7 > (120_000.0 - h) / 120_000.0 || h < 0.0);
    assert!(!ev.feasible);
    assert_eq!(p.evaluate(&vector(20.5, 2500.0)).unwrap().raw, ev.raw);
}
