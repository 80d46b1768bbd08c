//! Writes every plot type of `ascent-plots`, as SVG and PNG, into the directory given on the
//! command line: `cargo run --release -p ascent-plots --example plot_demo -- /tmp/plots`.
//! Data: ZDT1/DTLZ2 evaluations, their hypervolumes, and the MODEL.md reference acceleration
//! and mission trajectories (see `tests/common/mod.rs`).

#[path = "../tests/common/mod.rs"]
mod common;

use ascent_plots::{
    altitude_velocity, controls_vs_energy, hypervolume_history, objective_scatter, time_histories,
    Format, PlotError,
};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::phase::Phase;
use std::path::PathBuf;

fn main() {
    let Some(dir) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: plot_demo OUTPUT_DIR");
        std::process::exit(2);
    };
    if let Err(e) = run(&dir) {
        eprintln!("plot_demo: {e}");
        std::process::exit(1);
    }
}

fn run(dir: &std::path::Path) -> Result<(), PlotError> {
    let names2 = vec!["f1 (-)".to_string(), "f2 (-)".to_string()];
    let names3 = vec!["f1 (-)".into(), "f2 (-)".into(), "f3 (-)".into()];
    let islands = common::zdt1_islands(4, 40);
    let front = Benchmark::new(BenchmarkKind::Zdt1).pareto_front(60);
    let dtlz: Vec<(String, Vec<Vec<f64>>)> = (0..3)
        .map(|k| {
            (
                format!("island {k}"),
                common::dtlz2_population(7, 0.5 + 0.05 * (k as f64 + 1.0)),
            )
        })
        .collect();
    let dtlz_front = Benchmark::new(BenchmarkKind::Dtlz2).pareto_front(60);
    let r = [1.1, 1.1];
    let (hv, migrations) = common::zdt1_hv_histories(4, 200, r);
    let phases = [
        (
            "take-off reference",
            common::reference_trajectory(Phase::TakeOff),
        ),
        (
            "acceleration reference",
            common::reference_trajectory(Phase::Acceleration),
        ),
        (
            "pull-up reference",
            common::reference_trajectory(Phase::PullUp),
        ),
    ];
    let trajs: Vec<(String, Vec<(f64, f64)>)> = phases
        .iter()
        .map(|(label, t)| {
            let vh = t.samples.iter().map(|s| (s.vel_m_s, s.alt_m)).collect();
            (label.to_string(), vh)
        })
        .collect();
    let mission = common::reference_trajectory(Phase::Mission);
    let acc = &phases[1].1;
    let controls = common::controls_from(acc, 8);
    for fmt in [Format::Svg, Format::Png] {
        let f = |stem: &str| dir.join(format!("{stem}.{}", fmt.extension()));
        objective_scatter(
            &f("scatter_zdt1"),
            "ZDT1 final populations",
            &names2,
            &islands,
            Some(&front),
            fmt,
        )?;
        objective_scatter(
            &f("scatter_dtlz2"),
            "DTLZ2 final populations (3 objectives)",
            &names3,
            &dtlz,
            Some(&dtlz_front),
            fmt,
        )?;
        hypervolume_history(
            &f("hypervolume"),
            "ZDT1 hypervolume history",
            &hv,
            &migrations,
            &r,
            fmt,
        )?;
        altitude_velocity(
            &f("altitude_velocity"),
            "Reference phases and flight corridor",
            &trajs,
            95e3,
            8e6,
            fmt,
        )?;
        time_histories(
            &f("time_histories"),
            "Reference trajectories: controls and path quantities",
            &[
                ("acceleration reference".to_string(), &acc.samples[..]),
                ("mission reference".to_string(), &mission.samples[..]),
            ],
            fmt,
        )?;
        controls_vs_energy(
            &f("controls"),
            "Acceleration reference: controls over energy",
            &controls,
            fmt,
        )?;
    }
    println!("wrote 12 files into {}", dir.display());
    Ok(())
}
