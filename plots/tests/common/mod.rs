//! Small real data sets for the plot tests and the `plot_demo` example: ZDT1 and DTLZ2
//! evaluations from `ascent_shared::benchmarks`, exact 2-D hypervolumes of them, a reference
//! trajectory from `ascent_shared::reference_flight::fly_reference` and guidance nodes sampled from
//! it and interpolated with the guidance's monotone Hermite spline. Deterministic (no RNG).
#![allow(dead_code)]

use ascent_plots::ControlCurve;
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::guidance::MonotoneHermite;
use ascent_shared::phase::Phase;
use ascent_shared::propagation::Sample;
use ascent_shared::propagation::{PropagationConfig, Simulator, Trajectory};
use ascent_shared::reference_flight::fly_reference;
use ascent_shared::Problem;

/// A hypervolume history: label, (generation, hypervolume).
pub type HvSeries = (String, Vec<(u64, f64)>);

/// ZDT1 objective vectors of `n` decision vectors x = (t, c, ..., c), t evenly spaced in [0, 1]
/// (c = 0 lies on the front; larger c is dominated by it).
pub fn zdt1_population(n: usize, c: f64) -> Vec<Vec<f64>> {
    zdt1_population_in(n, c, 0.0, 1.0)
}

/// As [`zdt1_population`] with t evenly spaced in [t0, t1].
pub fn zdt1_population_in(n: usize, c: f64, t0: f64, t1: f64) -> Vec<Vec<f64>> {
    let p = Benchmark::new(BenchmarkKind::Zdt1);
    let dim = p.dim();
    (0..n)
        .map(|i| {
            let mut x = vec![c; dim];
            x[0] = t0 + (t1 - t0) * i as f64 / (n - 1).max(1) as f64;
            p.fitness(&x).expect("ZDT1 point in bounds")
        })
        .collect()
}

/// Final "island populations" on ZDT1: island k at distance parameter 0.01 k from the front.
pub fn zdt1_islands(n_islands: usize, n_points: usize) -> Vec<(String, Vec<Vec<f64>>)> {
    (0..n_islands)
        .map(|k| {
            (
                format!("island {k}"),
                zdt1_population(n_points, 0.01 * (k as f64 + 1.0)),
            )
        })
        .collect()
}

/// DTLZ2 (3 objectives) objective vectors: angles on a grid, distance variables all `c`
/// (0.5 lies on the front).
pub fn dtlz2_population(n_side: usize, c: f64) -> Vec<Vec<f64>> {
    let p = Benchmark::new(BenchmarkKind::Dtlz2);
    let dim = p.dim();
    let mut out = Vec::new();
    for i in 0..n_side {
        for j in 0..n_side {
            let mut x = vec![c; dim];
            x[0] = i as f64 / (n_side - 1) as f64;
            x[1] = j as f64 / (n_side - 1) as f64;
            out.push(p.fitness(&x).expect("DTLZ2 point in bounds"));
        }
    }
    out
}

/// Exact hypervolume of 2-D points (minimisation) with respect to `r`.
pub fn hv_2d(points: &[Vec<f64>], r: [f64; 2]) -> f64 {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .filter(|q| q[0] < r[0] && q[1] < r[1])
        .map(|q| (q[0], q[1]))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut hv = 0.0;
    let mut best_y = r[1];
    for (x, y) in p {
        if y < best_y {
            hv += (r[0] - x) * (best_y - y);
            best_y = y;
        }
    }
    hv
}

/// Hypervolume histories on ZDT1 with reference point `r`: island k of n covers the slice
/// t in [k / (n + 1), (k + 2) / (n + 1)] of the front, and its population at generation g has
/// distance parameter c_k(g) = min(1, 0.2 (k + 1)) / (1 + g / 5); the union is the
/// hypervolume of all islands' points. Every 25 generations is a migration.
pub fn zdt1_hv_histories(
    n_islands: usize,
    generations: u64,
    r: [f64; 2],
) -> (Vec<HvSeries>, Vec<u64>) {
    let mut series: Vec<HvSeries> = (0..n_islands)
        .map(|k| (format!("island {k}"), Vec::new()))
        .collect();
    let mut union = Vec::new();
    for g in (0..=generations).step_by(5) {
        let mut all = Vec::new();
        for (k, s) in series.iter_mut().enumerate() {
            let c = (0.2 * (k as f64 + 1.0)).min(1.0) / (1.0 + g as f64 / 5.0);
            let slice = (n_islands + 1) as f64;
            let pop = zdt1_population_in(40, c, k as f64 / slice, (k as f64 + 2.0) / slice);
            s.1.push((g, hv_2d(&pop, r)));
            all.extend(pop);
        }
        union.push((g, hv_2d(&all, r)));
    }
    series.push(("union".to_string(), union));
    let migrations = (1..=generations / 25).map(|m| m * 25).collect();
    (series, migrations)
}

/// The MODEL.md reference trajectory of `phase`, recorded every guidance step.
pub fn reference_trajectory(phase: Phase) -> Trajectory {
    let sim = Simulator::new(PropagationConfig::default());
    fly_reference(phase, &sim)
}

/// Guidance-style controls of a trajectory: `n_nodes` nodes evenly spaced in E_hat over the
/// flown range with the flown alpha (deg) and phi (-) at the first sample reaching each node,
/// and the monotone Hermite curve through them at 200 points.
pub fn controls_from(traj: &Trajectory, n_nodes: usize) -> Vec<ControlCurve> {
    let s = &traj.samples;
    let (e0, e1) = (
        s.first().map_or(0.0, |x| x.e_hat),
        s.iter().map(|x| x.e_hat).fold(f64::NEG_INFINITY, f64::max),
    );
    let node_e: Vec<f64> = (0..n_nodes)
        .map(|k| e0 + (e1 - e0) * k as f64 / (n_nodes - 1) as f64)
        .collect();
    let at = |e: f64| {
        s.iter()
            .find(|x| x.e_hat >= e)
            .unwrap_or(&traj.final_sample)
    };
    type Channel = (&'static str, fn(&Sample) -> f64);
    let channels: [Channel; 2] = [
        ("angle of attack α (deg)", |x| x.alpha_rad.to_degrees()),
        ("equivalence ratio φ (-)", |x| x.phi),
    ];
    channels
        .iter()
        .map(|(name, f)| {
            let nodes: Vec<(f64, f64)> = node_e.iter().map(|&e| (e, f(at(e)))).collect();
            let h = MonotoneHermite::new(
                nodes.iter().map(|n| n.0).collect(),
                nodes.iter().map(|n| n.1).collect(),
            )
            .expect("strictly increasing nodes");
            let curve = (0..200)
                .map(|i| {
                    let e = e0 + (e1 - e0) * i as f64 / 199.0;
                    (e, h.eval(e))
                })
                .collect();
            (name.to_string(), curve, nodes)
        })
        .collect()
}
