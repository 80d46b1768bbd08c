//! Where two guidance steps part (issue #23): flies a decision vector of the standard
//! acceleration problem (examples/jobs/acceleration-gamma.toml's) in continuous mode at two
//! steps and prints both flights side by side at common times, and the samples where alpha
//! or the elevon jump between samples.
//! With a density factor, the second flight flies at the first one's step with the density
//! scaled by it instead (a physical perturbation, to tell a sensitive flight from a step
//! artefact).
//! `cargo run --release -p ascent-shared --example step_divergence -- X.json [SET] [DT_A] [DT_B] [EVERY_S] [DENSITY_FACTOR]`
use ascent_shared::propagation::Sample;

mod common;

fn fly(x: &[f64], set: &str, dt: f64, density_factor: f64) -> Vec<Sample> {
    let p = common::gamma_problem(
        set,
        serde_json::json!({ "guidance_mode": "continuous", "integration_dt_s": dt, "guidance_dt_s": dt }),
        serde_json::json!({ "density_factor": density_factor }),
    );
    p.fly(x).expect("flight").samples().copied().collect()
}

fn at(s: &[Sample], t: f64) -> Option<&Sample> {
    let i = s.partition_point(|q| q.t_s < t - 1e-9);
    s.get(i)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let x: Vec<f64> =
        serde_json::from_str(&std::fs::read_to_string(&args[1]).expect("x file")).expect("x");
    let set = args.get(2).map_or("gamma-law", |s| s.as_str());
    let num = |i: usize, d: f64| args.get(i).map_or(d, |s| s.parse().expect("number"));
    let (dt_a, dt_b, every) = (num(3, 0.2), num(4, 0.05), num(5, 20.0));
    let density = num(6, 1.0);
    let (a, b) = if density == 1.0 {
        (fly(&x, set, dt_a, 1.0), fly(&x, set, dt_b, 1.0))
    } else {
        (fly(&x, set, dt_a, 1.0), fly(&x, set, dt_a, density))
    };
    println!(
        "{:>8} | {:>8} {:>7} {:>6} {:>6} {:>7} {:>5} {:>6} | {:>8} {:>7} {:>6} {:>6} {:>7} {:>5} {:>6}",
        "t s", "h m", "V m/s", "gam", "alpha", "elevon", "phi", "E_hat", "h m", "V m/s", "gam",
        "alpha", "elevon", "phi", "E_hat"
    );
    let t_end = a.last().unwrap().t_s.max(b.last().unwrap().t_s);
    let mut t = 0.0;
    while t <= t_end + every {
        let row = |s: Option<&Sample>| match s {
            Some(q) => format!(
                "{:8.0} {:7.1} {:6.2} {:6.2} {:7.2} {:5.3} {:6.4}",
                q.alt_m,
                q.vel_m_s,
                q.gamma_rad.to_degrees(),
                q.alpha_rad.to_degrees(),
                q.elevon_deg,
                q.phi,
                q.e_hat
            ),
            None => format!("{:>54}", "-"),
        };
        println!("{t:8.1} | {} | {}", row(at(&a, t)), row(at(&b, t)));
        t += every;
    }
    // Where the flights part: the first time the speeds differ by more than each threshold.
    for thr in [1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0] {
        if let Some(q) = a
            .iter()
            .find(|q| at(&b, q.t_s).is_some_and(|r| (r.vel_m_s - q.vel_m_s).abs() > thr))
        {
            println!(
                "|dV| > {thr:e} m/s first at t {:.2} s (Mach {:.3}, alpha {:.3} deg, elevon {:.2} deg, h {:.0} m)",
                q.t_s,
                q.mach,
                q.alpha_rad.to_degrees(),
                q.elevon_deg,
                q.alt_m
            );
        }
    }
    for (name, s) in [("A", &a), ("B", &b)] {
        for w in s.windows(2) {
            let da = (w[1].alpha_rad - w[0].alpha_rad).abs().to_degrees();
            let de = (w[1].elevon_deg - w[0].elevon_deg).abs();
            if da > 1.0 || de > 5.0 {
                println!(
                    "{name}: jump at t {:.3}-{:.3} s: alpha {:.3} -> {:.3} deg, elevon {:.2} -> {:.2} deg, Mach {:.3}, gamma {:.3} deg, E_hat {:.5}",
                    w[0].t_s,
                    w[1].t_s,
                    w[0].alpha_rad.to_degrees(),
                    w[1].alpha_rad.to_degrees(),
                    w[0].elevon_deg,
                    w[1].elevon_deg,
                    w[0].mach,
                    w[0].gamma_rad.to_degrees(),
                    w[0].e_hat
                );
            }
        }
    }
}
