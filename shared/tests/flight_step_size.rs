//! Step size (thesis Appendix B, Table B.3, L3752: "at 0.2 seconds the changes are all less
//! than 0.1 %"): halving both the guidance and the integration step of the acceleration-phase
//! reference run (0.2 s -> 0.1 s) changes the final time, altitude and mass by less than 0.1 %
//! (the final velocity is the stop condition and is met exactly by the last-step refinement).
//! Also prints the effect of halving only the integration step (Table B.1 analogue).

use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, RecordMode, Simulator, StopReason};
use ascent_shared::reference_flight::fly_reference;

fn run(g: f64, i: f64) -> (f64, f64, f64, f64) {
    let sim = Simulator::new(PropagationConfig {
        guidance_dt_s: g,
        integration_dt_s: i,
        record: RecordMode::None,
        ..PropagationConfig::default()
    });
    let t = fly_reference(Phase::Acceleration, &sim);
    assert_eq!(t.stop_reason, StopReason::TargetVelocity);
    let s = t.final_sample;
    (s.t_s, s.vel_m_s, s.alt_m, s.mass_kg)
}

#[test]
fn val_appendix_b_halving_both_steps_changes_final_state_below_0_1_percent() {
    let a = run(0.2, 0.2);
    let b = run(0.1, 0.1);
    let c = run(0.2, 0.1);
    let rel = |x: f64, y: f64| 100.0 * (y - x) / x;
    println!("dt_g dt_int   t_f [s]     V_f [m/s]   h_f [m]     m_f [kg]");
    for (name, r) in [("0.2  0.2 ", a), ("0.1  0.1 ", b), ("0.2  0.1 ", c)] {
        println!("{name} {:10.2} {:10.3} {:10.1} {:10.1}", r.0, r.1, r.2, r.3);
    }
    println!(
        "halving both:      dt_f {:+.4} %  dV_f {:+.5} %  dh_f {:+.4} %  dm_f {:+.4} %",
        rel(a.0, b.0),
        rel(a.1, b.1),
        rel(a.2, b.2),
        rel(a.3, b.3)
    );
    println!(
        "halving dt_int:    dt_f {:+.4} %  dV_f {:+.5} %  dh_f {:+.4} %  dm_f {:+.4} %",
        rel(a.0, c.0),
        rel(a.1, c.1),
        rel(a.2, c.2),
        rel(a.3, c.3)
    );
    assert!((a.1 - 7000.0).abs() < 1e-6 && (b.1 - 7000.0).abs() < 1e-6);
    for (x, y) in [(a.0, b.0), (a.2, b.2), (a.3, b.3)] {
        assert!(rel(x, y).abs() < 0.1, "{x} vs {y}");
    }
}
