//! Reference cases of MODEL.md flown with the reference guidance (gamma-alpha steering, throttle
//! law, runway roll, pull-up schedule), compared with the thesis (Tables 7.13, 7.15, 6.1).
//!
//! The surrogate engine and the public aerodynamic fits cannot reproduce the thesis to the
//! kilogram (MODEL.md "Reference cases"): the assertions check the behaviour MODEL.md states
//! for this model, with the tolerances given at each assertion, and every run prints the
//! achieved numbers next to the thesis's.

use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Sample, Simulator, StopReason, Trajectory};
use ascent_shared::reference_flight::fly_reference;

fn sim() -> Simulator {
    Simulator::new(PropagationConfig::default())
}

fn row(name: &str, got: f64, thesis: &str) {
    println!("  {name:<28} {got:>14.3}   thesis {thesis}");
}

fn fuel(t: &Trajectory) -> f64 {
    t.samples.first().map_or(0.0, |s| s.mass_kg) - t.final_sample.mass_kg
}

/// Acceleration phase (MODEL.md; thesis Table 7.15 and L634): stops at 7,000 m/s; ends near
/// 46.4 km where the heat-rate boundary lies at 7 km/s; fuel ~64,500 kg and time 1,800-2,100 s
/// within a few per cent; q tracked, then Qdot.
#[test]
fn val_thesis_table_7_15_acceleration_reference() {
    let t = fly_reference(Phase::Acceleration, &sim());
    let f = t.final_sample;
    println!("acceleration reference: {:?}", t.stop_reason);
    row("final velocity [m/s]", f.vel_m_s, "7,000");
    row(
        "final altitude [m]",
        f.alt_m,
        "47,955-47,999 (MODEL.md expects ~46.4 km)",
    );
    row("final mass [kg]", f.mass_kg, "70,678-71,524");
    row("fuel [kg]", fuel(&t), "64,039-64,885");
    row("time [s]", f.t_s, "~1,800-2,100 (Fig 6.17-6.22, 7.31)");
    row("final gamma [deg]", f.gamma_rad.to_degrees(), "0.01-0.13");
    row("final alpha [deg]", f.alpha_rad.to_degrees(), "1.20-1.45");
    row("max q [kPa]", t.max_q_pa / 1e3, "95 (constraint)");
    row(
        "max Qdot [kW/m2]",
        t.max_qdot_w_m2 / 1e3,
        "8,000 (constraint)",
    );
    row(
        "max n_a [g]",
        t.max_n_a_g,
        "1 (constraint; violated by ~1 % in the thesis)",
    );
    row("untrimmed time [s]", t.untrimmed_time_s, "-");
    let q_track = phase_fraction(&t.samples, 1_500.0, 5_000.0, |s| s.q_pa > 0.9 * 95e3);
    let qd_track = phase_fraction(&t.samples, 6_200.0, 7_000.0, |s| s.qdot_w_m2 > 0.9 * 8e6);
    row("q > 0.9 q_c, 1.5-5 km/s [%]", 100.0 * q_track, "q tracked");
    row(
        "Qdot > 0.9 Qdot_c, >6.2 km/s [%]",
        100.0 * qd_track,
        "Qdot tracked",
    );

    let dt = 0.2;
    let at_phi_min = t.samples.iter().filter(|s| s.phi <= 0.4 + 1e-9).count() as f64 * dt;
    let at_phi_max = t.samples.iter().filter(|s| s.phi >= 1.0 - 1e-9).count() as f64 * dt;
    let na_peak = t
        .samples
        .iter()
        .max_by(|a, b| a.n_a_g.total_cmp(&b.n_a_g))
        .map_or(f64::NAN, |s| s.mach);
    row("time at phi = 0.4 [s]", at_phi_min, "-");
    row("time at phi = 1.0 [s]", at_phi_max, "-");
    row("Mach at max n_a", na_peak, "- (MODEL.md: 1.4 g at M 4-8)");

    assert_eq!(t.stop_reason, StopReason::TargetVelocity);
    // Refinement: the target is met, not overshot (1e-6 m/s).
    assert!((f.vel_m_s - 7_000.0).abs() < 1e-6);
    // MODEL.md: "the run ends near 46.4 km, where the heat-rate boundary lies at 7 km/s"
    // (within 500 m).
    assert!(
        (f.alt_m - 46_400.0).abs() < 500.0,
        "final altitude {}",
        f.alt_m
    );
    // Fuel within 10 % of the thesis's ~64,500 kg (the surrogate engine was fitted to this
    // case; the time is not asserted: see the README, the surrogate is n_a-limited at M 4-8).
    assert!(
        (fuel(&t) - 64_500.0).abs() < 0.10 * 64_500.0,
        "fuel {}",
        fuel(&t)
    );
    // Constraint sequence: q tracked (>= 90 % of q_c for at least half of 1.5-5 km/s), then
    // Qdot tracked above 6.2 km/s; q and Qdot within 2 % of their limits at most.
    assert!(
        q_track > 0.5 && qd_track > 0.5,
        "q {q_track}, Qdot {qd_track}"
    );
    assert!(t.max_q_pa < 1.02 * 95e3, "max q {}", t.max_q_pa);
    assert!(t.max_qdot_w_m2 < 1.02 * 8e6, "max Qdot {}", t.max_qdot_w_m2);
    // MODEL.md: "n_a overshoots to about 1.4 g at M 4-8 because phi cannot go below 0.4"
    // (1.2-1.6 g, peak between Mach 3.5 and 8.5).
    assert!(
        t.max_n_a_g > 1.2 && t.max_n_a_g < 1.6,
        "max n_a {}",
        t.max_n_a_g
    );
    assert!(na_peak > 3.5 && na_peak < 8.5, "max n_a at Mach {na_peak}");
}

/// Fraction of the samples with velocity in [v0, v1] for which `pred` holds.
fn phase_fraction(s: &[Sample], v0: f64, v1: f64, pred: impl Fn(&Sample) -> bool) -> f64 {
    let sel: Vec<&Sample> = s
        .iter()
        .filter(|x| x.vel_m_s >= v0 && x.vel_m_s <= v1)
        .collect();
    if sel.is_empty() {
        return 0.0;
    }
    sel.iter().filter(|x| pred(x)).count() as f64 / sel.len() as f64
}

/// Take-off (MODEL.md; thesis Table 7.12/7.13): runway roll until lift-off, then gamma-alpha
/// steering to 25 deg; stops at 220 m/s. The thesis reached h 350 m and gamma 25 deg with
/// 567-573 kg of fuel; MODEL.md does not expect 25 deg to be reachable with the public fits.
#[test]
fn val_thesis_table_7_13_take_off_reference() {
    let t = fly_reference(Phase::TakeOff, &sim());
    let f = t.final_sample;
    println!("take-off reference: {:?}", t.stop_reason);
    row(
        "lift-off speed [m/s]",
        t.liftoff_vel_m_s.unwrap_or(f64::NAN),
        "- (starts airborne at 170 m/s)",
    );
    row(
        "final velocity [m/s]",
        f.vel_m_s,
        "220 (Table 7.13 220.5-221, V and h rows swapped)",
    );
    row(
        "final altitude [m]",
        f.alt_m,
        "350 target (Table 7.13: 352-362)",
    );
    row("final gamma [deg]", f.gamma_rad.to_degrees(), "25");
    row("fuel [kg]", fuel(&t), "567-573");
    row("time [s]", f.t_s, "-");
    row("untrimmed time [s]", t.untrimmed_time_s, "-");
    assert_eq!(t.stop_reason, StopReason::TargetVelocity);
    assert!((f.vel_m_s - 220.0).abs() < 1e-6);
    // MODEL.md: L/W is below 1 at alpha 12 deg and 170 m/s, so the vehicle rolls first and
    // lifts off between 170 and 220 m/s; it climbs but does not reach 25 deg.
    let v_lo = t.liftoff_vel_m_s.expect("lifts off");
    assert!(v_lo > 170.0 && v_lo < 220.0, "lift-off at {v_lo}");
    assert!(t.samples.first().is_some_and(|s| s.on_ground));
    assert!(f.alt_m > 0.0 && f.gamma_rad > 0.0 && f.gamma_rad < 25f64.to_radians());
    // Fuel within 25 % of the thesis's 567-573 kg (phi 2 with the n_a law: rich mixture).
    assert!((fuel(&t) - 570.0).abs() < 0.25 * 570.0, "fuel {}", fuel(&t));
}

/// Pull-up check (MODEL.md; thesis Table 6.1 row 1): alpha 6 deg and phi 1 until q < 2,500 Pa,
/// then coast; stops when gamma < 0. The elevons cannot trim alpha 6 deg at this Mach with the
/// public fits (residual moment recorded); MODEL.md expects a much higher apex than 86.6 km.
#[test]
fn val_thesis_table_6_1_pull_up_check() {
    let t = fly_reference(Phase::PullUp, &sim());
    let f = t.final_sample;
    println!("pull-up check: {:?}", t.stop_reason);
    row("final velocity [m/s]", f.vel_m_s, "6,925");
    row("final altitude [m]", f.alt_m, "86,566");
    row("max gamma [deg]", t.max_gamma_rad.to_degrees(), "2.46");
    row("duration [s]", f.t_s, "219");
    row("untrimmed time [s]", t.untrimmed_time_s, "-");
    row(
        "max |residual moment| [MN m]",
        t.max_residual_moment_nm / 1e6,
        "- (thesis trimmed)",
    );
    assert_eq!(t.stop_reason, StopReason::GammaNegative);
    assert!(
        f.gamma_rad.abs() < 1e-6,
        "refined to gamma = 0: {}",
        f.gamma_rad
    );
}

/// Table 6.1 rows 2-6 (thesis L2495-2497: "All changes have led to an increased final
/// altitude"): alpha 10 deg, F_T = 2.0, m0 = 65,000 kg, V0 = 7,200 m/s and the combination each
/// raise the apex above the baseline pull-up check; printed next to the thesis's numbers.
#[test]
fn val_thesis_table_6_1_pull_up_variations_raise_the_apex() {
    use ascent_shared::dynamics::{from_spherical, to_spherical};
    use ascent_shared::guidance::reference::PullUpReference;
    use ascent_shared::guidance::ThrottleCommand;
    let sim = sim();
    let stop = Phase::PullUp.stop_conditions();
    let base = Phase::PullUp.reference_initial_state();
    let fly = |alpha_deg: f64, ft: Option<f64>, m0: Option<f64>, v0: Option<f64>| {
        let mut g = PullUpReference::new();
        g.alpha_rad = alpha_deg.to_radians();
        if let Some(f) = ft {
            g.throttle = ThrottleCommand::ThrottleFactor(f);
        }
        let mut sph = to_spherical(&base);
        if let Some(v) = v0 {
            sph.vel_m_s = v;
        }
        let s0 = from_spherical(&sph, 0.0, m0.unwrap_or(base.mass_kg));
        sim.propagate(&s0, &mut g, &stop)
    };
    let rows = [
        (
            "-",
            fly(6.0, None, None, None),
            (6_925.0, 86_566.0, 2.46, 219.0),
        ),
        (
            "alpha = 10 deg",
            fly(10.0, None, None, None),
            (6_810.0, 107_954.0, 3.64, 247.0),
        ),
        (
            "F_T = 2.0",
            fly(6.0, Some(2.0), None, None),
            (6_986.0, 90_669.0, 2.55, 235.0),
        ),
        (
            "m0 = 65,000 kg",
            fly(6.0, None, Some(65_000.0), None),
            (6_919.0, 90_170.0, 2.64, 225.0),
        ),
        (
            "V0 = 7,200 m/s",
            fly(6.0, None, None, Some(7_200.0)),
            (7_075.0, 96_205.0, 2.61, 259.0),
        ),
        (
            "combined",
            fly(10.0, Some(2.0), None, Some(7_200.0)),
            (7_005.0, 120_012.0, 3.84, 220.0),
        ),
    ];
    println!("changed            V_f [m/s]        h_f [m]            gamma_max [deg]   duration [s]   (this model / thesis)");
    for (name, t, th) in &rows {
        let f = t.final_sample;
        println!(
            "{name:<16} {:7.0} / {:5.0}   {:7.0} / {:6.0}   {:5.2} / {:4.2}   {:5.0} / {:3.0}",
            f.vel_m_s,
            th.0,
            f.alt_m,
            th.1,
            t.max_gamma_rad.to_degrees(),
            th.2,
            f.t_s,
            th.3
        );
        assert_eq!(t.stop_reason, StopReason::GammaNegative, "{name}");
    }
    let h0 = rows[0].1.final_sample.alt_m;
    for (name, t, _) in &rows[1..] {
        assert!(
            t.final_sample.alt_m > h0,
            "{name}: {} <= {h0}",
            t.final_sample.alt_m
        );
    }
    // The combination is the highest of all (thesis: it reaches the 120 km reference).
    let hc = rows[5].1.final_sample.alt_m;
    assert!(rows[..5].iter().all(|r| r.1.final_sample.alt_m < hc));
}
