//! Where the adaptive integrator spends its steps (issue #25): flies a decision vector of the
//! standard acceleration problem (examples/jobs/acceleration-gamma.toml's) in continuous mode
//! under the adaptive integrator at one tolerance, and prints the steps, rejections and forced
//! steps, and the 10-s windows with the most steps (with Mach, alpha and elevon there).
//! `cargo run --release -p ascent-shared --example adaptive_steps -- X.json [SET] [TOL]`
mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let x: Vec<f64> =
        serde_json::from_str(&std::fs::read_to_string(&args[1]).expect("x file")).expect("x");
    let set = args.get(2).map_or("gamma-law", |s| s.as_str());
    let tol: f64 = args.get(3).map_or(1e-7, |s| s.parse().expect("tolerance"));
    let p = common::gamma_problem(
        set,
        serde_json::json!({ "guidance_mode": "continuous", "integrator": "adaptive",
            "adaptive": { "tolerance": tol, "max_step_s": 10.0, "sample_dt_s": 1e9 } }),
        serde_json::Value::Null,
    );
    let t0 = std::time::Instant::now();
    let f = p.fly(&x).expect("flight");
    let wall = t0.elapsed().as_secs_f64();
    let t = &f.legs[0].trajectory;
    println!(
        "tolerance {tol:e}: {} steps, {} rejected, {} forced, {} latch; {:.2} s wall; t_f {:.2} s",
        t.n_rk4_steps,
        t.n_rejected_steps,
        t.n_forced_steps,
        t.n_latch_steps,
        wall,
        t.final_state.t_s
    );
    let s: Vec<_> = f.samples().copied().collect();
    let mut windows: std::collections::BTreeMap<i64, (usize, f64, f64, f64)> = Default::default();
    for q in &s {
        let e = windows.entry((q.t_s / 10.0).floor() as i64).or_insert((
            0,
            q.mach,
            q.alpha_rad.to_degrees(),
            q.elevon_deg,
        ));
        e.0 += 1;
    }
    let mut w: Vec<_> = windows.into_iter().collect();
    w.sort_by_key(|(_, v)| std::cmp::Reverse(v.0));
    // The densest window's first steps, in order.
    if let Some((k, _)) = w.first() {
        let from = (*k as f64) * 10.0;
        let i0 = s.partition_point(|q| q.t_s < from);
        let busy = s[i0..]
            .windows(2)
            .position(|p| p[1].t_s - p[0].t_s < 1e-3)
            .map_or(i0, |j| i0 + j);
        for q in s[busy.saturating_sub(3)..].iter().take(24) {
            println!(
                "    t {:.6} Mach {:.4} alpha {:.5} deg elevon {:.4} deg M_res {:.1} N m",
                q.t_s,
                q.mach,
                q.alpha_rad.to_degrees(),
                q.elevon_deg,
                q.residual_moment_nm
            );
        }
    }
    for (k, (n, mach, alpha, elevon)) in w.iter().take(8) {
        println!(
            "  t {:5}-{:5} s: {n:6} steps (Mach {mach:.2}, alpha {alpha:.2} deg, elevon {elevon:.2} deg)",
            k * 10,
            k * 10 + 10
        );
    }
}
