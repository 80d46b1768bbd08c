//! Figures written by `ascent simulate --plots DIR` and `ascent result ID --plots DIR`, drawn with
//! the `ascent-plots` crate: trajectory figures of one flight (altitude-velocity corridor, time
//! histories, controls against E_hat with the guidance nodes) and the figures of a job result
//! (objective-space scatter of the final populations, hypervolume history with migrations).
//!
//! Must never: panic on data (non-finite values are dropped before plotting and counted in a
//! warning), or write outside the given directory.

use anyhow::{Context, Result};
use ascent_plots::legs::leg_curves;
use ascent_plots::Format;
use ascent_proto::pb;
use ascent_shared::ascent::{phase_name, AscentProblem, Flight};
use ascent_shared::propagation::Sample;
use std::path::{Path, PathBuf};

/// Writes the trajectory figures of `flight` into `dir`: `altitude-velocity`, `time-histories`
/// and `controls-energy` (`.svg` or `.png`). With the decision vector `x`, the guidance nodes
/// are marked on the controls (the fixed first node at the leg's first sample). Returns the
/// files written.
pub fn trajectory_figures(
    dir: &Path,
    label: &str,
    problem: &AscentProblem,
    flight: &Flight,
    x: Option<&[f64]>,
    fmt: Format,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ext = fmt.extension();
    let phase = problem.phase();
    let lim = problem.config().constraints;
    let mut written = Vec::new();
    let samples: Vec<Sample> = flight
        .samples()
        .filter(|s| s.is_finite())
        .cloned()
        .collect();
    let dropped = flight.samples().count() - samples.len();
    if dropped > 0 {
        eprintln!("warning: {dropped} non-finite samples left out of the figures");
    }
    let title = |what: &str| format!("{what}: {label} ({})", phase_name(phase));

    let p = dir.join(format!("altitude-velocity.{ext}"));
    let hv: Vec<(f64, f64)> = samples.iter().map(|s| (s.vel_m_s, s.alt_m)).collect();
    ascent_plots::altitude_velocity(
        &p,
        &title("Altitude against velocity"),
        &[(label.to_string(), hv)],
        lim.q_max_pa,
        lim.qdot_max_w_m2,
        fmt,
    )?;
    written.push(p);

    let p = dir.join(format!("time-histories.{ext}"));
    ascent_plots::time_histories(
        &p,
        &title("Time histories"),
        &[(label.to_string(), samples.as_slice())],
        fmt,
    )?;
    written.push(p);

    let controls = leg_curves(problem, flight, x);
    let p = dir.join(format!("controls-energy.{ext}"));
    ascent_plots::controls_vs_energy(&p, &title("Controls against E_hat"), &controls, fmt)?;
    written.push(p);
    Ok(written)
}

fn finite_points(v: &[Vec<f64>]) -> (Vec<Vec<f64>>, usize) {
    let kept: Vec<Vec<f64>> = v
        .iter()
        .filter(|p| p.iter().all(|x| x.is_finite()))
        .cloned()
        .collect();
    let dropped = v.len() - kept.len();
    (kept, dropped)
}

/// Labelled (generation, hypervolume) series.
pub type HvSeries = Vec<(String, Vec<(u64, f64)>)>;

/// Hypervolume series (per island, then the union) and migration generations of a result:
/// from `JobResult.hypervolume_history` when the coordinator filled it, else from the job's
/// progress events (`events`, a WatchJob replay). Returns the source used as the third item.
pub fn hypervolume_series(
    r: &pb::JobResult,
    events: &[pb::ProgressEvent],
) -> (HvSeries, Vec<u64>, &'static str) {
    let n_islands = r.populations.len();
    let mut islands: Vec<Vec<(u64, f64)>> = vec![Vec::new(); n_islands];
    let mut union = Vec::new();
    let mut migrations: Vec<u64> = r
        .migrations
        .iter()
        .map(|m| u64::from(m.generation))
        .collect();
    let source;
    if !r.hypervolume_history.is_empty() {
        source = "result's per-generation history";
        for h in &r.hypervolume_history {
            let g = u64::from(h.generation);
            if h.union.is_finite() {
                union.push((g, h.union));
            }
            for (i, v) in h.islands.iter().enumerate() {
                if i < n_islands && v.is_finite() {
                    islands[i].push((g, *v));
                }
            }
        }
    } else {
        source = "progress events";
        for e in events {
            let g = u64::from(e.generation);
            if e.hypervolume.is_finite() && union.last().is_none_or(|l: &(u64, f64)| l.0 != g) {
                union.push((g, e.hypervolume));
            }
            for ip in &e.islands {
                let i = ip.island as usize;
                if i < n_islands && ip.hypervolume.is_finite() {
                    let gi = u64::from(ip.generation);
                    if islands[i].last().is_none_or(|l| l.0 != gi) {
                        islands[i].push((gi, ip.hypervolume));
                    }
                }
            }
            migrations.extend(e.migrations.iter().map(|m| u64::from(m.generation)));
        }
    }
    migrations.sort_unstable();
    migrations.dedup();
    let mut series: HvSeries = islands
        .into_iter()
        .enumerate()
        .map(|(i, s)| (format!("island {i}"), s))
        .collect();
    series.push(("union".to_string(), union));
    (series, migrations, source)
}

/// Writes `objective-scatter` and `hypervolume` of a job result into `dir`.
pub fn result_figures(
    dir: &Path,
    r: &pb::JobResult,
    events: &[pb::ProgressEvent],
    fmt: Format,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ext = fmt.extension();
    let mut written = Vec::new();
    let m = r.objectives.len();
    if (2..=ascent_plots::MAX_OBJECTIVES).contains(&m) {
        let mut dropped = 0;
        let islands: Vec<(String, Vec<Vec<f64>>)> = r
            .populations
            .iter()
            .map(|p| {
                let f: Vec<Vec<f64>> = p.individuals.iter().map(|i| i.f.clone()).collect();
                let (kept, d) = finite_points(&f);
                dropped += d;
                (format!("island {}", p.island), kept)
            })
            .collect();
        let front: Vec<Vec<f64>> = r.front.iter().map(|i| i.f.clone()).collect();
        let (front, d) = finite_points(&front);
        dropped += d;
        if dropped > 0 {
            eprintln!(
                "warning: {dropped} points with non-finite objectives left out of the scatter"
            );
        }
        let p = dir.join(format!("objective-scatter.{ext}"));
        ascent_plots::objective_scatter(
            &p,
            &format!("Final populations: {}", r.job_id),
            &r.objectives,
            &islands,
            Some(&front),
            fmt,
        )?;
        written.push(p);
    } else {
        eprintln!(
            "warning: no objective scatter for {m} objectives (2 to {} can be drawn)",
            ascent_plots::MAX_OBJECTIVES
        );
    }
    written.push(hypervolume_figure(dir, r, events, fmt)?);
    Ok(written)
}

/// Writes `hypervolume` of a job result into `dir` ([`hypervolume_series`]: from the result's
/// history, else from `events`); returns the file. `ascent dashboard` draws a running job's
/// with a result that only names its islands and the events received so far.
pub fn hypervolume_figure(
    dir: &Path,
    r: &pb::JobResult,
    events: &[pb::ProgressEvent],
    fmt: Format,
) -> Result<PathBuf> {
    let (series, migrations, source) = hypervolume_series(r, events);
    let reference: Vec<f64> = r
        .reference_point
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let p = dir.join(format!("hypervolume.{}", fmt.extension()));
    ascent_plots::hypervolume_history(
        &p,
        &format!("Hypervolume: {} (from the {source})", r.job_id),
        &series,
        &migrations,
        &reference,
        fmt,
    )?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without a history in the result, the series come from the events: one point per
    /// generation (a replayed duplicate is dropped), islands by index, migrations sorted and
    /// deduplicated; with a history, the history wins over the events.
    #[test]
    fn hypervolume_series_from_events_or_history() {
        let isl = |i: u32, g: u32, hv: f64| pb::IslandProgress {
            island: i,
            generation: g,
            hypervolume: hv,
            ..Default::default()
        };
        let mig = |g: u32| pb::MigrationRecord {
            generation: g,
            source: 0,
            destination: 1,
            count: 1,
            accepted: 1,
        };
        let ev = |g: u32, hv: f64, m: Vec<pb::MigrationRecord>| pb::ProgressEvent {
            generation: g,
            hypervolume: hv,
            islands: vec![isl(0, g, hv / 2.0), isl(1, g, hv / 3.0)],
            migrations: m,
            ..Default::default()
        };
        let events = vec![
            ev(0, 1.0, vec![]),
            ev(1, 2.0, vec![]),
            ev(2, 3.0, vec![mig(2), mig(2)]),
            ev(2, 3.0, vec![]),
            ev(3, f64::NAN, vec![]),
        ];
        let mut r = pb::JobResult {
            populations: vec![pb::IslandPopulation::default(); 2],
            ..Default::default()
        };
        let (series, migrations, source) = hypervolume_series(&r, &events);
        assert_eq!(source, "progress events");
        assert_eq!(series.len(), 3);
        assert_eq!(series[2].0, "union");
        assert_eq!(series[2].1, vec![(0, 1.0), (1, 2.0), (2, 3.0)]);
        assert_eq!(series[0].1, vec![(0, 0.5), (1, 1.0), (2, 1.5)]);
        assert_eq!(migrations, vec![2]);
        r.hypervolume_history = vec![pb::HypervolumeSample {
            generation: 0,
            stage: 0,
            union: 5.0,
            islands: vec![4.0, 3.0],
        }];
        r.migrations = vec![mig(4)];
        let (series, migrations, source) = hypervolume_series(&r, &events);
        assert_eq!(source, "result's per-generation history");
        assert_eq!(series[1].1, vec![(0, 3.0)]);
        assert_eq!(series[2].1, vec![(0, 5.0)]);
        assert_eq!(migrations, vec![4]);
    }
}
