//! Accuracy and cost of the adaptive integrator (issue #25): flies the acceleration reference
//! and the given decision vectors (gamma-law or gammadot-law, the problem of
//! examples/jobs/acceleration-gamma.toml) in continuous mode with RK4 at 0.2 and 0.0125 s and
//! with the adaptive integrator at several tolerances and largest steps, and prints the
//! changes against RK4 at 0.0125 s (fuel, final h, q_max, Qdot_max, t_f) and the cost of one
//! flight (fastest of 5).
//! `cargo run --release -p ascent-shared --example adaptive_sweep -- [SET:X.json ...]`
use ascent_shared::ascent::{AscentConfig, AscentProblem, Flight};
use ascent_shared::guidance::GuidanceMode;
use ascent_shared::propagation::Integrator;

fn config(set: Option<&str>, integrator: &str, dt: f64, tol: f64, max_step: f64) -> AscentConfig {
    let mut j = match set {
        Some(set) => serde_json::json!({
            "phase": "acceleration",
            "parameter_set": set,
            "nodes": 8,
            "constraints": { "q_max_pa": 95000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 },
            "bounds": { "gamma_deg": [0.0, 30.0], "gamma_dot_deg_s": [-1.0, 1.0], "phi": [0.4, 1.0] },
        }),
        None => serde_json::json!({ "phase": "acceleration" }),
    };
    j["propagation"] = serde_json::json!({
        "guidance_mode": "continuous", "integration_dt_s": dt, "guidance_dt_s": dt,
        "integrator": integrator,
        "adaptive": { "tolerance": tol, "max_step_s": max_step, "sample_dt_s": 1.0 },
    });
    let c: AscentConfig = serde_json::from_value(j).expect("config");
    assert_eq!(c.propagation.guidance_mode, GuidanceMode::Continuous);
    let _ = Integrator::parse(integrator).expect("integrator");
    c
}

struct Row {
    fuel: f64,
    h_f: f64,
    q: f64,
    qdot: f64,
    t_f: f64,
    ms: f64,
    steps: usize,
    rejected: usize,
    samples: usize,
}

fn fly(p: &AscentProblem, x: Option<&[f64]>) -> Flight {
    match x {
        Some(x) => p.fly(x).expect("fly"),
        None => p.fly_reference(),
    }
}

fn row(c: AscentConfig, x: Option<&[f64]>) -> Row {
    let mut c = c;
    let p = AscentProblem::new(c.clone()).unwrap();
    let f = fly(&p, x);
    // The cost without recorded samples: evaluations (the reference has no evaluate).
    c.propagation.max_time_s = c.propagation.max_time_s.max(1.0);
    let mut ms = f64::INFINITY;
    for _ in 0..5 {
        let t0 = std::time::Instant::now();
        match x {
            Some(x) => {
                let _ = p.evaluate(x).unwrap();
            }
            None => {
                let _ = p.fly_reference();
            }
        }
        ms = ms.min(t0.elapsed().as_secs_f64() * 1e3);
    }
    let r = f.evaluation.raw_objectives();
    let sum = |g: fn(&ascent_shared::propagation::Trajectory) -> usize| -> usize {
        f.legs.iter().map(|l| g(&l.trajectory)).sum()
    };
    Row {
        fuel: r.fuel_kg,
        h_f: r.h_f_m,
        q: r.max_q_pa,
        qdot: r.max_qdot_w_m2,
        t_f: r.t_f_s,
        ms,
        steps: sum(|t| t.n_rk4_steps),
        rejected: sum(|t| t.n_rejected_steps),
        samples: sum(|t| t.n_guidance_steps),
    }
}

fn main() {
    let mut cases: Vec<(String, Option<String>, Option<Vec<f64>>)> =
        vec![("acceleration reference".into(), None, None)];
    for a in std::env::args().skip(1) {
        let (set, path) = a.split_once(':').expect("SET:X.json");
        let x: Vec<f64> =
            serde_json::from_str(&std::fs::read_to_string(path).expect("x file")).expect("x");
        cases.push((format!("{set} {path}"), Some(set.to_string()), Some(x)));
    }
    for (name, set, x) in &cases {
        let set = set.as_deref();
        let x = x.as_deref();
        let fine = row(config(set, "rk4", 0.0125, 0.0, 1.0), x);
        println!("== {name}: RK4 0.0125 s: fuel {:.1} kg, h_f {:.1} m, q_max {:.0} Pa, Qdot_max {:.0} W/m2, t_f {:.2} s, {:.1} ms",
            fine.fuel, fine.h_f, fine.q, fine.qdot, fine.t_f, fine.ms);
        let pct = |a: f64, b: f64| 100.0 * (a - b) / b.abs().max(1e-300);
        let print = |label: &str, r: &Row| {
            println!(
                "  {label:<28} fuel {:+8.4} %  h_f {:+8.4} %  q {:+8.4} %  Qdot {:+8.4} %  t_f {:+8.4} %  {:7.2} ms  steps {:6} rej {:4} samples {:6}",
                pct(r.fuel, fine.fuel), pct(r.h_f, fine.h_f), pct(r.q, fine.q), pct(r.qdot, fine.qdot), pct(r.t_f, fine.t_f),
                r.ms, r.steps, r.rejected, r.samples
            )
        };
        print("rk4 0.2 s", &row(config(set, "rk4", 0.2, 0.0, 1.0), x));
        print("rk4 0.05 s", &row(config(set, "rk4", 0.05, 0.0, 1.0), x));
        for tol in [1e-7, 1e-8, 1e-9, 1e-10] {
            for max_step in [2.0, 10.0] {
                let r = row(config(set, "adaptive", 0.2, tol, max_step), x);
                print(&format!("adaptive tol {tol:e} max {max_step} s"), &r);
            }
        }
    }
}
