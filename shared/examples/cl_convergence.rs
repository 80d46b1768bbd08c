//! Step convergence of a gamma-law decision vector in continuous mode (issue #23): flies the
//! problem of examples/jobs/acceleration-gamma.toml at several steps and prints fuel, q_max,
//! Qdot_max, final h, flight time and the cost of one evaluation (fastest of 5).
//! `cargo run --release -p ascent-shared --example cl_convergence -- X.json [gamma-law]`
use ascent_shared::objectives::raw_index;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let x: Vec<f64> =
        serde_json::from_str(&std::fs::read_to_string(&args[1]).expect("x file")).expect("x");
    let set = args.get(2).map_or("gamma-law", |s| s.as_str());
    for dt in [0.2, 0.1, 0.05, 0.025, 0.0125] {
        let p = common::gamma_problem(
            set,
            serde_json::json!({ "guidance_mode": "continuous", "integration_dt_s": dt, "guidance_dt_s": dt }),
            serde_json::Value::Null,
        );
        // Cost: the fastest of 5 evaluations (the machine may be loaded).
        let mut ms = f64::INFINITY;
        let mut e = p.evaluate(&x).unwrap();
        for _ in 0..5 {
            let t0 = std::time::Instant::now();
            e = p.evaluate(&x).unwrap();
            ms = ms.min(t0.elapsed().as_secs_f64() * 1e3);
        }
        let r = |n: &str| e.raw[raw_index(n).unwrap()];
        let f = p.fly(&x).unwrap();
        let s: Vec<_> = f.samples().collect();
        let jumps: Vec<f64> = s
            .windows(2)
            .filter(|w| (w[1].elevon_deg - w[0].elevon_deg).abs() > 5.0)
            .map(|w| w[0].t_s)
            .collect();
        let ajumps = s
            .windows(2)
            .filter(|w| (w[1].alpha_rad - w[0].alpha_rad).abs().to_degrees() > 1.0)
            .count();
        println!(
            "  elevon jumps > 5 deg: {} (first at {:?}), alpha jumps > 1 deg: {ajumps}, samples {}",
            jumps.len(),
            &jumps[..jumps.len().min(4)],
            s.len()
        );
        if dt < 0.02 {
            for w in s
                .windows(2)
                .filter(|w| (w[1].elevon_deg - w[0].elevon_deg).abs() > 5.0)
                .take(3)
            {
                for q in w {
                    println!(
                        "    t {:.4} Mach {:.3} alpha {:.4} deg elevon {:.3} deg M_res {:.1} N m",
                        q.t_s,
                        q.mach,
                        q.alpha_rad.to_degrees(),
                        q.elevon_deg,
                        q.residual_moment_nm
                    );
                }
            }
        }
        // Untrimmed stretches (|M| > 1 N m): count, first times, the largest moment.
        let untrimmed: Vec<_> = s
            .iter()
            .filter(|q| q.residual_moment_nm.abs() > 1.0)
            .collect();
        if let Some(worst) = untrimmed.iter().max_by(|a, b| {
            a.residual_moment_nm
                .abs()
                .total_cmp(&b.residual_moment_nm.abs())
        }) {
            println!(
                "  untrimmed samples: {} (first at t {:.2} s); largest |M| {:.0} N m at t {:.2} s, Mach {:.2}, alpha {:.2} deg, elevon {:.2} deg; p_trim {:.5}",
                untrimmed.len(),
                untrimmed[0].t_s,
                worst.residual_moment_nm.abs(),
                worst.t_s,
                worst.mach,
                worst.alpha_rad.to_degrees(),
                worst.elevon_deg,
                r("p_trim")
            );
        }
        println!(
            "{dt:7.4} fuel {:9.1} q {:8.0} qdot {:9.0} h_f {:8.0} t_f {:7.1} n_a {:.4} f1 {:.5} f2 {:.5} {:?} {ms:.1} ms",
            r("fuel_kg"), r("max_q_pa"), r("max_qdot_w_m2"), r("h_f_m"), r("t_f_s"), r("max_n_a_g"), r("f1"), r("f2"), e.stop_reason
        );
    }
}
