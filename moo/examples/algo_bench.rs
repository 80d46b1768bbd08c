//! Optimiser benchmark: prints the optimiser's own time (ask + tell, evaluation excluded) for
//! ZDT1 (30 variables, population 100, 250 generations) with NSGA-II and MOEA/D, and with
//! `--quality` the hypervolume/IGD table over 10 seeds for every benchmark and algorithm (the
//! figures recorded in coordinator/README.md, section Algorithms).
//!
//! `cargo run --release -p ascent-moo --example algo_bench [-- --quality] [--batch-cost]`

use ascent_moo::algo::{
    build, hypervolume::hypervolume, indicators::igd, AlgorithmSpec, MoeadParams, Nsga2Params,
    TabuParams,
};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::Problem;
use std::time::{Duration, Instant};

struct Run {
    front: Vec<Vec<f64>>,
    algo_time: Duration,
    gens: u64,
}

fn run(spec: &AlgorithmSpec, p: &Benchmark, pop: usize, gens: u64, seed: u64) -> Run {
    let mut a = build(spec, p.bounds(), p.n_obj(), pop, seed).expect("valid spec");
    let mut algo_time = Duration::ZERO;
    while a.generation() < gens || a.evaluations() == 0 {
        let t = Instant::now();
        let xs = a.ask();
        algo_time += t.elapsed();
        let fs: Vec<Vec<f64>> = p
            .fitness_batch(&xs)
            .into_iter()
            .map(|r| r.expect("operators keep vectors in bounds"))
            .collect();
        let t = Instant::now();
        a.tell(fs).expect("well-formed fitness");
        algo_time += t.elapsed();
    }
    Run {
        front: a.front().into_iter().map(|i| i.f).collect(),
        algo_time,
        gens: a.generation(),
    }
}

fn specs() -> Vec<AlgorithmSpec> {
    vec![
        AlgorithmSpec::Nsga2(Nsga2Params::default()),
        AlgorithmSpec::Nsga2Tabu(TabuParams::default()),
        AlgorithmSpec::Nsga2TabuReintro(TabuParams::default()),
        AlgorithmSpec::Moead(MoeadParams::default()),
        AlgorithmSpec::MoeadSequential(MoeadParams::default()),
    ]
}

fn reference_point(kind: BenchmarkKind) -> Vec<f64> {
    if kind.is_zdt() {
        vec![11.0, 11.0]
    } else {
        vec![1.1, 1.1, 1.1]
    }
}

/// Batch against sequential MOEA/D on ZDT1 (pop 100, seeds 1..=10): mean HV every 25
/// generations and the first checkpoint where the mean reaches 120.35.
fn batch_cost() {
    let p = Benchmark::new(BenchmarkKind::Zdt1);
    println!();
    println!("MOEA/D batch vs sequential, ZDT1 pop 100, mean HV over seeds 1..=10 (front)");
    let checkpoints: Vec<u64> = (1..=20).map(|k| 25 * k).collect();
    for spec in [
        AlgorithmSpec::MoeadSequential(MoeadParams::default()),
        AlgorithmSpec::Moead(MoeadParams::default()),
    ] {
        let mut mean = vec![0.0; checkpoints.len()];
        for seed in 1..=10 {
            let mut a = build(&spec, p.bounds(), 2, 100, seed).expect("valid");
            for (k, &g) in checkpoints.iter().enumerate() {
                while a.evaluations() == 0 || a.generation() < g {
                    let xs = a.ask();
                    let fs: Vec<Vec<f64>> = p
                        .fitness_batch(&xs)
                        .into_iter()
                        .map(|r| r.expect("in bounds"))
                        .collect();
                    a.tell(fs).expect("well-formed");
                }
                let f: Vec<Vec<f64>> = a.front().into_iter().map(|i| i.f).collect();
                mean[k] += hypervolume(&f, &[11.0, 11.0]) / 10.0;
            }
        }
        let reach = checkpoints
            .iter()
            .zip(&mean)
            .find(|(_, m)| **m >= 120.35)
            .map_or("> 500".to_string(), |(g, _)| g.to_string());
        let row: Vec<String> = [100u64, 250, 375, 500]
            .iter()
            .map(|g| {
                let k = checkpoints.iter().position(|c| c == g).expect("checkpoint");
                format!("HV@{g} {:.4}", mean[k])
            })
            .collect();
        println!(
            "{:<18} {}  reaches 120.35 at generation {reach}",
            spec.name(),
            row.join("  ")
        );
    }
}

fn main() {
    let quality = std::env::args().any(|a| a == "--quality");
    let p = Benchmark::new(BenchmarkKind::Zdt1);
    println!("Optimiser time (ask + tell only; evaluation excluded), ZDT1 30 vars, pop 100, 250 generations");
    println!(
        "{:<18} {:>10} {:>10} {:>12} {:>10}",
        "algorithm", "best s", "median s", "gen/s", "HV"
    );
    for spec in [
        AlgorithmSpec::Nsga2(Nsga2Params::default()),
        AlgorithmSpec::Moead(MoeadParams::default()),
        AlgorithmSpec::MoeadSequential(MoeadParams::default()),
        AlgorithmSpec::Nsga2Tabu(TabuParams::default()),
    ] {
        let mut times = Vec::new();
        let mut hv = 0.0;
        for rep in 0..7 {
            let r = run(&spec, &p, 100, 250, 100 + rep);
            times.push(r.algo_time.as_secs_f64());
            hv = hypervolume(&r.front, &[11.0, 11.0]);
            assert_eq!(r.gens, 250);
        }
        times.sort_by(|a, b| a.total_cmp(b));
        println!(
            "{:<18} {:>10.4} {:>10.4} {:>12.0} {:>10.4}",
            spec.name(),
            times[0],
            times[times.len() / 2],
            250.0 / times[times.len() / 2],
            hv
        );
    }
    if std::env::args().any(|a| a == "--batch-cost") {
        batch_cost();
    }
    if !quality {
        return;
    }
    println!();
    println!(
        "Quality over 10 seeds (front = non-dominated of population and archive), 250 generations"
    );
    println!(
        "{:<7} {:<18} {:>5} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "problem", "algorithm", "pop", "HV mean", "HV min", "HV max(th)", "IGD mean", "IGD max"
    );
    for kind in [
        BenchmarkKind::Zdt1,
        BenchmarkKind::Zdt2,
        BenchmarkKind::Zdt3,
        BenchmarkKind::Zdt4,
        BenchmarkKind::Zdt6,
        BenchmarkKind::Dtlz2,
    ] {
        let p = Benchmark::new(kind);
        let r = reference_point(kind);
        // ZDT: a 100 000-point sample of the analytic front (within 1e-5 of the exact value);
        // DTLZ2: the octant of the unit sphere, 1.1^3 - pi/6.
        let hv_max = if kind.is_zdt() {
            hypervolume(&p.pareto_front(100_000), &r)
        } else {
            1.331 - std::f64::consts::PI / 6.0
        };
        let igd_ref = p.pareto_front(1000);
        for spec in specs() {
            let pop = if kind.is_zdt() {
                100
            } else if matches!(
                spec,
                AlgorithmSpec::Moead(_) | AlgorithmSpec::MoeadSequential(_)
            ) {
                105
            } else {
                104
            };
            let mut hvs = Vec::new();
            let mut igds = Vec::new();
            for seed in 1..=10 {
                let run = run(&spec, &p, pop, 250, seed);
                // The hypervolume of the population alone (what migration sees) for MOEA/D and
                // NSGA-II, and of the front for all.
                hvs.push(hypervolume(&run.front, &r));
                igds.push(igd(&run.front, &igd_ref));
            }
            let mean = hvs.iter().sum::<f64>() / hvs.len() as f64;
            let min = hvs.iter().copied().fold(f64::INFINITY, f64::min);
            let im = igds.iter().sum::<f64>() / igds.len() as f64;
            let imax = igds.iter().copied().fold(0.0, f64::max);
            println!(
                "{:<7} {:<18} {:>5} {:>12.5} {:>12.5} {:>12.5} {:>10.5} {:>10.5}",
                kind.name(),
                spec.name(),
                pop,
                mean,
                min,
                hv_max,
                im,
                imax
            );
        }
    }
}
