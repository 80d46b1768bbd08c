//! Evaluation cost profile of a stored population (diagnostic).
//!
//! `cargo run --release -p ascent-shared --example eval_profile -- RESULT.json [N_RANDOM]`
//! reads `spec.problem.ascent` and `individuals[].x` of an `ascent submit --out` / reproduce
//! result, evaluates (times) and flies (stop reason) every individual and N_RANDOM uniform vectors in the bounds (the initial
//! population's distribution, fixed seed), and prints the time, RK4 steps, flight time and stop
//! reason distribution of each group.
//!
//! Every group also prints `evaluate hash`: an FNV-1a hash of the exact evaluations (the `Debug`
//! form of every `Evaluation`: floats print round-trip exact, so equal hashes mean bit-identical
//! results) and the mean and median thread-CPU time per evaluation (clock_gettime).
//!
//! Environment: `PROFILE_COUNT=N` keeps only the first N individuals; `PROFILE_ONLY_EVAL=1`
//! only evaluates (no flights, no timing: for callgrind / perf) the individuals and, if
//! N_RANDOM is given, the random vectors, and prints their hashes.

mod common;
use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::Problem;
use common::thread_cpu_ns;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::time::Instant;

fn fnv(h: &mut u64, s: &str) {
    for b in s.bytes() {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x100000001b3);
    }
}

/// Hash of the exact evaluations of `xs` (errors included).
fn eval_hash(problem: &AscentProblem, xs: &[Vec<f64>]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for x in xs {
        match problem.evaluate(x) {
            Ok(e) => fnv(&mut h, &format!("{e:?}")),
            Err(e) => fnv(&mut h, &format!("error {e}")),
        }
    }
    h
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn profile(label: &str, problem: &AscentProblem, xs: &[Vec<f64>]) {
    let mut ms = Vec::new();
    let mut cpu_ms = Vec::new();
    let mut steps = Vec::new();
    let mut tf = Vec::new();
    let mut reasons: BTreeMap<String, (usize, f64)> = BTreeMap::new();
    for x in xs {
        let c0 = thread_cpu_ns();
        let t = Instant::now();
        if let Err(e) = problem.evaluate(x) {
            println!("{label}: error {e}");
            continue;
        }
        let dt = t.elapsed().as_secs_f64() * 1e3;
        if let (Some(a), Some(b)) = (c0, thread_cpu_ns()) {
            cpu_ms.push(b.saturating_sub(a) as f64 / 1e6);
        }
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
    if !cpu_ms.is_empty() {
        let mean = cpu_ms.iter().sum::<f64>() / cpu_ms.len() as f64;
        println!(
            "    thread-CPU per evaluation: mean {mean:.3} ms, median {:.3} ms",
            pct(&mut cpu_ms, 0.5)
        );
    }
    println!("    evaluate hash {:016x}", eval_hash(problem, xs));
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
    let count: usize = std::env::var("PROFILE_COUNT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX);
    let xs: Vec<Vec<f64>> = v["individuals"]
        .as_array()
        .expect("individuals")
        .iter()
        .take(count)
        .map(|i| serde_json::from_value(i["x"].clone()).expect("x"))
        .collect();
    let b = problem.bounds().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let rs: Vec<Vec<f64>> = (0..n_random)
        .map(|_| {
            (0..b.dim())
                .map(|i| rng.random_range(b.lower[i]..=b.upper[i]))
                .collect()
        })
        .collect();
    if std::env::var_os("PROFILE_ONLY_EVAL").is_some() {
        println!(
            "final population ({}): evaluate hash {:016x}",
            xs.len(),
            eval_hash(&problem, &xs)
        );
        if args.len() > 2 {
            println!(
                "uniform random ({}): evaluate hash {:016x}",
                rs.len(),
                eval_hash(&problem, &rs)
            );
        }
        return;
    }
    profile("final population", &problem, &xs);
    profile("uniform random", &problem, &rs);
}
