//! Report (ignored; prints the sensitivity figures of the README "Flight model" section):
//! reference runs with single model terms switched (J2, rudder increments, anti-windup, step
//! sizes). Run with
//! `cargo test --release -p ascent-shared --test flight_report -- --ignored --nocapture`.
//! Set `TRACE=take-off|acceleration|pull-up|mission` to also print a time history.

use ascent_shared::guidance::reference::AccelerationReference;
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Simulator, Trajectory};
use ascent_shared::reference_flight::fly_reference;
use ascent_shared::vehicle::AeroOptions;

fn line(phase: Phase, name: &str, t: &Trajectory) {
    let f = t.final_sample;
    let m0 = t.samples.first().map_or(f64::NAN, |s| s.mass_kg);
    println!(
        "{:<12} {name:<22} {:<16} t {:7.1} s  V {:7.1}  h {:8.0} m  gamma_max {:5.2}  fuel {:8.1} kg  max q {:6.1} kPa  max Qdot {:6.0} kW/m2  max n_a {:5.3}  untrimmed {:6.1} s  lift-off {}",
        phase.name(),
        format!("{:?}", t.stop_reason),
        f.t_s,
        f.vel_m_s,
        f.alt_m,
        t.max_gamma_rad.to_degrees(),
        m0 - f.mass_kg,
        t.max_q_pa / 1e3,
        t.max_qdot_w_m2 / 1e3,
        t.max_n_a_g,
        t.untrimmed_time_s,
        t.liftoff_vel_m_s.map_or("-".to_string(), |v| format!("{v:.1} m/s")),
    );
}

#[test]
#[ignore]
fn report_sensitivity() {
    let base = PropagationConfig::default();
    let variants = [
        ("baseline", base),
        ("J2 off", PropagationConfig { j2: false, ..base }),
        (
            "rudder increments on",
            PropagationConfig {
                aero: AeroOptions {
                    include_rudder_increments: true,
                },
                ..base
            },
        ),
        (
            "dt 0.1/0.1 s",
            PropagationConfig {
                guidance_dt_s: 0.1,
                integration_dt_s: 0.1,
                ..base
            },
        ),
        (
            "dt 0.2/0.1 s",
            PropagationConfig {
                integration_dt_s: 0.1,
                ..base
            },
        ),
        (
            "dt 0.4/0.4 s",
            PropagationConfig {
                guidance_dt_s: 0.4,
                integration_dt_s: 0.4,
                ..base
            },
        ),
    ];
    for phase in Phase::ALL {
        for (name, cfg) in variants {
            let sim = Simulator::new(cfg);
            line(phase, name, &fly_reference(phase, &sim));
        }
    }
    // The throttle law without conditional integration (the thesis's plain integrator).
    let sim = Simulator::new(base);
    let p = Phase::Acceleration;
    let mut g = AccelerationReference::new();
    g.law.anti_windup = false;
    let t = sim.propagate(&p.reference_initial_state(), &mut g, &p.stop_conditions());
    line(p, "no anti-windup", &t);

    if let Ok(trace) = std::env::var("TRACE") {
        let phase = Phase::parse(&trace).expect("phase name");
        let t = fly_reference(phase, &sim);
        println!("t_s alt_m vel_m_s gamma_deg alpha_deg elevon_deg eps_t_deg phi thrust_n drag_n lift_n q_pa qdot_w_m2 n_a_g mass_kg e_hat residual_nm");
        let every = (t.samples.len() / 40).max(1);
        for (i, s) in t.samples.iter().enumerate() {
            if i % every == 0 || i + 1 == t.samples.len() {
                println!(
                    "{:.1} {:.0} {:.1} {:.3} {:.3} {:.2} {:.2} {:.3} {:.0} {:.0} {:.0} {:.0} {:.0} {:.3} {:.0} {:.4} {:.3e}",
                    s.t_s, s.alt_m, s.vel_m_s, s.gamma_rad.to_degrees(), s.alpha_rad.to_degrees(),
                    s.elevon_deg, s.eps_t_rad.to_degrees(), s.phi, s.thrust_n, s.drag_n, s.lift_n,
                    s.q_pa, s.qdot_w_m2, s.n_a_g, s.mass_kg, s.e_hat, s.residual_moment_nm
                );
            }
        }
    }
}
