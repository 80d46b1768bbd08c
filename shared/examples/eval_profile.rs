//! Evaluation cost profile of a stored population (diagnostic).
//!
//! `cargo run --release -p ascent-shared --example eval_profile -- RESULT.json [N_RANDOM]`
//! reads `spec.problem.ascent` and `individuals[].x` of an `ascent submit --out` / reproduce
//! result, evaluates (times) and flies (stop reason) every individual and N_RANDOM uniform vectors in the bounds (the initial
//! population's distribution, fixed seed), and prints the time, RK4 steps, flight time and stop
//! reason distribution of each group.

use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::Problem;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::time::Instant;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn profile(label: &str, problem: &AscentProblem, xs: &[Vec<f64>]) {
    let mut ms = Vec::new();
    let mut steps = Vec::new();
    let mut tf = Vec::new();
    let mut reasons: BTreeMap<String, (usize, f64)> = BTreeMap::new();
    for x in xs {
        let t = Instant::now();
        if let Err(e) = problem.evaluate(x) {
            println!("{label}: error {e}");
            continue;
        }
        let dt = t.elapsed().as_secs_f64() * 1e3;
        let fl = match problem.fly(x) {
            Ok(f) => f,
            Err(e) => {
                println!("{label}: error {e}");
                continue;
            }
        };
        let n: usize = fl.legs.iter().map(|l| l.trajectory.n_rk4_steps).sum();
        let last = &fl.legs.last().unwrap().trajectory;
        let r = format!("{:?}", last.stop_reason);
        let r = r.split('(').next().unwrap_or("").to_string();
        let e = reasons.entry(r).or_default();
        e.0 += 1;
        e.1 += dt;
        ms.push(dt);
        steps.push(n as f64);
        tf.push(last.final_sample.t_s);
    }
    if ms.is_empty() {
        return;
    }
    let total: f64 = ms.iter().sum();
    println!(
        "{label}: n={} mean {:.2} ms  p10 {:.2}  p50 {:.2}  p90 {:.2}  max {:.2} | steps p50 {:.0} p90 {:.0} max {:.0} | t_f p50 {:.0} s max {:.0} s",
        ms.len(),
        total / ms.len() as f64,
        pct(&mut ms, 0.1),
        pct(&mut ms, 0.5),
        pct(&mut ms, 0.9),
        pct(&mut ms, 1.0),
        pct(&mut steps, 0.5),
        pct(&mut steps, 0.9),
        pct(&mut steps, 1.0),
        pct(&mut tf, 0.5),
        pct(&mut tf, 1.0),
    );
    for (r, (n, t)) in reasons {
        println!(
            "    {r:<16} {n:>5}  {:.1} % of time, mean {:.2} ms",
            100.0 * t / total,
            t / n as f64
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: eval_profile RESULT.json [N_RANDOM]");
    let n_random: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json");
    let cfg: AscentConfig =
        serde_json::from_value(v["spec"]["problem"]["ascent"].clone()).expect("ascent config");
    let problem = AscentProblem::new(cfg).expect("problem");
    let xs: Vec<Vec<f64>> = v["individuals"]
        .as_array()
        .expect("individuals")
        .iter()
        .map(|i| serde_json::from_value(i["x"].clone()).expect("x"))
        .collect();
    profile("final population", &problem, &xs);
    if std::env::var_os("PROFILE_ONLY_EVAL").is_some() {
        for x in &xs {
            let _ = problem.evaluate(x);
        }
        return;
    }
    let b = problem.bounds().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let rs: Vec<Vec<f64>> = (0..n_random)
        .map(|_| {
            (0..b.dim())
                .map(|i| rng.random_range(b.lower[i]..=b.upper[i]))
                .collect()
        })
        .collect();
    profile("uniform random", &problem, &rs);
}
