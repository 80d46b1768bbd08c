//! Benchmark (prints figures, asserts only that the runs complete): wall time of one
//! acceleration-phase trajectory and ns per RK4 step, for the reference guidance (three trims
//! per guidance step for the steering linearisation) and for an optimiser node guidance
//! (alpha-phi, 6 nodes), RecordMode::None and Every(1). Run with
//! `cargo test --release -p ascent-shared --test flight_bench -- --ignored --nocapture`.

use ascent_shared::guidance::{NodeLayout, NodeValues, ParameterSet};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, RecordMode, Simulator};
use ascent_shared::reference_flight::reference_guidance;
use std::time::Instant;

/// On-CPU time of this thread (Linux schedstat), ns: robust to other processes on the machine.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Times `f`: (wall ms, thread CPU ms if available).
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let c0 = thread_cpu_ns();
    let t0 = Instant::now();
    let out = f();
    let wall = t0.elapsed().as_secs_f64() * 1e3;
    let cpu = match (c0, thread_cpu_ns()) {
        (Some(a), Some(b)) => Some((b - a) as f64 / 1e6),
        _ => None,
    };
    (out, wall, cpu)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn report(name: &str, record: RecordMode, wall: Vec<f64>, cpu: Vec<f64>, steps: usize) {
    let (w, c) = (median(wall), median(cpu));
    println!(
        "bench acceleration {name}, {record:?}: median {w:.2} ms wall, {c:.2} ms thread CPU per \
         trajectory; {steps} RK4 steps; {:.0} ns wall, {:.0} ns CPU per step",
        w * 1e6 / steps.max(1) as f64,
        c * 1e6 / steps.max(1) as f64
    );
}

#[test]
#[ignore = "timing benchmark, not a test: run with --ignored --nocapture"]
fn bench_acceleration_trajectory() {
    let phase = Phase::Acceleration;
    for record in [RecordMode::None, RecordMode::Every(1)] {
        let sim = Simulator::new(PropagationConfig {
            record,
            ..PropagationConfig::default()
        });
        // Reference guidance.
        let (mut ms, mut cpu) = (Vec::new(), Vec::new());
        let mut steps = 0;
        for _ in 0..7 {
            let mut g = reference_guidance(phase);
            let (t, w, c) = timed(|| {
                sim.propagate(
                    &phase.reference_initial_state(),
                    g.as_mut(),
                    &phase.stop_conditions(),
                )
            });
            ms.push(w);
            cpu.push(c.unwrap_or(f64::NAN));
            steps = t.n_rk4_steps;
            assert!(t.final_sample.is_finite());
        }
        report("reference guidance", record, ms, cpu, steps);
        // Node guidance (alpha-phi, 6 nodes): a plausible schedule.
        let layout = NodeLayout::new(ParameterSet::parse("alpha-phi").unwrap(), 6).unwrap();
        let x = [
            0.05, 0.2, 0.4, 0.7, 1.0, // E_hat
            0.04, 0.035, 0.03, 0.025, 0.02, // alpha, rad
            1.0, 0.8, 0.7, 0.8, 1.0, // phi
        ];
        let e0 = phase.stop_conditions().e_final_j_kg;
        let initial = NodeValues {
            e_hat: (9.80665 * 350.0 + 0.5 * 220.0 * 220.0) / e0,
            alpha_rad: 5f64.to_radians(),
            magnitude: 1.0,
            direction: 0.0,
        };
        let (mut ms, mut cpu) = (Vec::new(), Vec::new());
        for _ in 0..7 {
            let mut g = layout.decode(&x, &initial).unwrap();
            let (t, w, c) =
                timed(|| sim.propagate(&phase.initial_state(), &mut g, &phase.stop_conditions()));
            ms.push(w);
            cpu.push(c.unwrap_or(f64::NAN));
            steps = t.n_rk4_steps;
            assert!(t.final_sample.is_finite());
        }
        report("node guidance alpha-phi x6", record, ms, cpu, steps);
    }
}

/// For `perf stat`: 20 node-guidance acceleration trajectories (ignored by default).
#[test]
#[ignore]
fn bench_node_guidance_loop() {
    let phase = Phase::Acceleration;
    let sim = Simulator::new(PropagationConfig {
        record: RecordMode::None,
        ..PropagationConfig::default()
    });
    let layout = NodeLayout::new(ParameterSet::parse("alpha-phi").unwrap(), 6).unwrap();
    let x = [
        0.05, 0.2, 0.4, 0.7, 1.0, 0.04, 0.035, 0.03, 0.025, 0.02, 1.0, 0.8, 0.7, 0.8, 1.0,
    ];
    let initial = NodeValues {
        e_hat: 0.0003,
        alpha_rad: 5f64.to_radians(),
        magnitude: 1.0,
        direction: 0.0,
    };
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let mut steps = 0;
    let (_, w, c) = timed(|| {
        for _ in 0..n {
            let mut g = layout.decode(&x, &initial).unwrap();
            steps += sim
                .propagate(&phase.initial_state(), &mut g, &phase.stop_conditions())
                .n_rk4_steps;
        }
    });
    println!(
        "{n} trajectories, {steps} steps: {:.0} ns wall, {:.0} ns CPU per step",
        w * 1e6 / steps as f64,
        c.unwrap_or(f64::NAN) * 1e6 / steps as f64
    );
}

/// Overhead split (ignored): the same ballistic orbit with and without the vehicle models.
#[test]
#[ignore]
fn bench_overhead_split() {
    use ascent_shared::guidance::ConstantGuidance;
    use ascent_shared::propagation::StopConditions;
    for (aero, prop) in [(false, false), (true, false), (true, true)] {
        let sim = Simulator::new(PropagationConfig {
            record: RecordMode::None,
            max_time_s: 2_000.0,
            aerodynamics: aero,
            propulsion: prop,
            ..PropagationConfig::default()
        });
        let s0 = Phase::PullUp.initial_state();
        let stop = StopConditions {
            min_alt_m: -1e9,
            dry_mass_kg: 0.0,
            ..StopConditions::default()
        };
        let (t, w, c) = timed(|| sim.propagate(&s0, &mut ConstantGuidance::ballistic(), &stop));
        println!(
            "aero {aero} propulsion {prop}: {} steps, {:.0} ns wall, {:.0} ns CPU per step",
            t.n_rk4_steps,
            w * 1e6 / t.n_rk4_steps as f64,
            c.unwrap_or(f64::NAN) * 1e6 / t.n_rk4_steps as f64
        );
    }
}
