//! Simulator benchmark and bit-identity fingerprint (no CLI needed).
//!
//! `cargo run --release -p ascent-shared --example sim_bench -- bench N` evaluates the bench
//! vector (`shared/data/bench_x.json`, standard acceleration problem) N times on one thread and
//! prints the median time per trajectory, the rate and the RK4 steps per trajectory; with
//! `valgrind --tool=callgrind`, the difference between `bench 5` and `bench 1` divided by
//! 4 x steps is the instruction count per RK4 step.
//!
//! `... --example sim_bench -- modes N` prints the cost per evaluation and per RK4 step of the
//! alpha, gamma and gamma-dot sets in hold and continuous mode.
//!
//! `... --example sim_bench -- fingerprint` prints one line per case with a hash of the exact
//! output (the JSON of every trajectory and evaluation: floats are printed round-trip exact, so
//! equal hashes mean bit-identical results): the bench vector (evaluate and fly), the MODEL.md
//! reference runs of every phase, and every parameter set of Table 4.1 in every phase at
//! deterministic pseudo-random decision vectors. Compare the output before and after a change.

mod common;
use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Simulator};
use ascent_shared::reference_flight::fly_reference;
use ascent_shared::Problem;
use common::thread_cpu_ns;
use std::time::Instant;

const BENCH_X_JSON: &str = include_str!("../data/bench_x.json");

fn fnv(s: &str) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn bench_x() -> Vec<f64> {
    serde_json::from_str(BENCH_X_JSON).expect("bench_x.json is a JSON array of numbers")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn bench(n: usize) {
    let problem = AscentProblem::new(AscentConfig::default()).expect("standard problem");
    let x = bench_x();
    let steps = problem
        .fly(&x)
        .map(|f| {
            f.legs
                .iter()
                .map(|l| l.trajectory.n_rk4_steps)
                .sum::<usize>()
        })
        .unwrap_or(0);
    let mut times_ms = Vec::with_capacity(n);
    let mut cpu_ms = Vec::with_capacity(n);
    let total = Instant::now();
    let mut last = None;
    for _ in 0..n {
        let c0 = thread_cpu_ns();
        let t = Instant::now();
        let ev = problem.evaluate(&x).expect("bench vector evaluates");
        times_ms.push(t.elapsed().as_secs_f64() * 1e3);
        if let (Some(a), Some(b)) = (c0, thread_cpu_ns()) {
            cpu_ms.push(b.saturating_sub(a) as f64 / 1e6);
        }
        last = Some(ev);
    }
    let total_s = total.elapsed().as_secs_f64();
    let median_ms = median(&mut times_ms);
    if let Some(ev) = last {
        let r = ev.raw_objectives();
        println!(
            "bench vector: stop {:?}, final V {:.1} m/s, h {:.0} m, t {:.1} s, fuel {:.0} kg, f1 {:.5} f2 {:.5} f4 {:.5}",
            ev.stop_reason, r.v_f_m_s, r.h_f_m, r.t_f_s, r.fuel_kg, r.f1, r.f2, r.f4
        );
    }
    println!("rk4 steps per trajectory: {steps}");
    println!("trajectories: {n}, total {total_s:.3} s");
    println!("median ms per trajectory: {median_ms:.3}");
    if !cpu_ms.is_empty() {
        let c = median(&mut cpu_ms);
        println!(
            "median thread-CPU ms per trajectory: {c:.3} ({:.1} evaluations per CPU-second)",
            1e3 / c
        );
    }
    println!("evaluations per second: {:.2}", n as f64 / total_s);
}

/// Cost of the guidance sets and modes (issue #23: "an evaluation with a closed-loop set costs
/// at most 1.5 times one with an alpha set in hold mode"): for each case, N evaluations on one
/// thread, the median thread-CPU time per evaluation, the RK4 steps and the CPU time per step.
/// The closed-loop vectors hold gamma_c / gamma_dot_c constant after a short pull-down (any
/// vector flies the same number of steps per second of flight; what differs is the cost per
/// step). Cases: the standard problem's bench vector (alpha-phi), gamma-law and gammadot-law on
/// the standard problem, each in hold mode and in continuous mode at the same 0.2 s step.
fn modes(n: usize) {
    use ascent_shared::guidance::GuidanceMode;
    let e = vec![0.002, 0.004, 0.006, 0.01, 0.05, 0.5, 1.0];
    let mut xg = e.clone();
    xg.extend([12.0f64, 5.0, 3.0, 3.0, 2.0, 1.0, 0.5].map(f64::to_radians));
    let mut xgd = e.clone();
    xgd.extend([-0.5f64, -0.3, 0.0, 0.0, 0.0, 0.0, 0.0].map(f64::to_radians));
    let cases: Vec<(&str, &str, Vec<f64>)> = vec![
        ("alpha-phi (bench vector)", "alpha-phi", bench_x()),
        ("gamma-law", "gamma-law", xg),
        ("gammadot-law", "gammadot-law", xgd),
    ];
    println!(
        "{:<26} {:<11} {:>12} {:>10} {:>14}",
        "set", "mode", "CPU ms/eval", "RK4 steps", "CPU us/step"
    );
    for (label, set, x) in &cases {
        for mode in [GuidanceMode::Hold, GuidanceMode::Continuous] {
            let mut c = AscentConfig {
                parameter_set: Some((*set).into()),
                ..AscentConfig::default()
            };
            c.propagation.guidance_mode = mode;
            let p = AscentProblem::new(c).expect("problem");
            let steps: usize = p
                .fly(x)
                .map(|f| f.legs.iter().map(|l| l.trajectory.n_rk4_steps).sum())
                .unwrap_or(0);
            let mut cpu = Vec::with_capacity(n);
            for _ in 0..n {
                let c0 = thread_cpu_ns();
                let _ = p.evaluate(x);
                if let (Some(a), Some(b)) = (c0, thread_cpu_ns()) {
                    cpu.push(b.saturating_sub(a) as f64 / 1e6);
                }
            }
            let m = median(&mut cpu);
            println!(
                "{:<26} {:<11} {:>12.3} {:>10} {:>14.3}",
                label,
                mode.name(),
                m,
                steps,
                1e3 * m / steps.max(1) as f64
            );
        }
    }
}

/// Deterministic xorshift64* in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn fingerprint() {
    let x = bench_x();
    let std = AscentProblem::new(AscentConfig::default()).expect("standard problem");
    let ev = std.evaluate(&x).expect("bench evaluates");
    println!("bench evaluate {:016x}", fnv(&format!("{ev:?}")));
    let fl = std.fly(&x).expect("bench flies");
    let trajs: Vec<_> = fl.legs.iter().map(|l| &l.trajectory).collect();
    println!(
        "bench fly {:016x} ({} samples)",
        fnv(&serde_json::to_string(&trajs).expect("json")),
        fl.samples().count()
    );
    let sim = Simulator::new(PropagationConfig::default());
    for p in Phase::ALL {
        let t = fly_reference(p, &sim);
        println!(
            "reference {p} {:016x} ({} samples, t {:.3} s)",
            fnv(&serde_json::to_string(&t).expect("json")),
            t.samples.len(),
            t.final_state.t_s
        );
    }
    let sets = [
        "alpha-phi",
        "alpha-phi-eps",
        "alpha-phi-ftvc",
        "alpha-ft",
        "alpha-ft-eps",
        "alpha-ft-ftvc",
        "alpha-law",
        "alpha-law-eps",
        "alpha-law-ftvc",
    ];
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for phase in ["take-off", "acceleration", "pull-up", "mission"] {
        for set in sets {
            let cfg: AscentConfig = serde_json::from_value(serde_json::json!({
                "phase": phase,
                "parameter_set": set,
            }))
            .expect("config");
            let prob = AscentProblem::new(cfg).expect("problem");
            let b = prob.bounds().clone();
            let mut h = 0u64;
            for k in 0..3 {
                let xv: Vec<f64> = b
                    .lower
                    .iter()
                    .zip(&b.upper)
                    .map(|(lo, hi)| {
                        let u = if k == 0 { 0.5 } else { rng.next() };
                        lo + u * (hi - lo)
                    })
                    .collect();
                let s = match prob.evaluate(&xv) {
                    Ok(e) => format!("{e:?}"),
                    Err(e) => format!("error {e}"),
                };
                h ^= fnv(&s).rotate_left(k);
            }
            println!("{phase} {set} {h:016x}");
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("bench") => bench(
            args.get(2)
                .and_then(|s| s.parse().ok())
                .unwrap_or(100)
                .max(1),
        ),
        Some("fingerprint") => fingerprint(),
        Some("modes") => modes(
            args.get(2)
                .and_then(|s| s.parse().ok())
                .unwrap_or(50)
                .max(1),
        ),
        _ => eprintln!("usage: sim_bench bench N | fingerprint | modes N"),
    }
}
