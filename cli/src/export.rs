//! What `ascent result ID --out DIR` and `--plots DIR` add to the coordinator's result files:
//! the choice of the "best" individual, its trajectory re-flown locally by the simulator from
//! the job's problem spec, and CSV files of the hypervolume history and migration log.
//!
//! Best individual: among the result front (the non-dominated set of the union of the final
//! populations, final-stage objectives), the one with the lowest second objective (the
//! constraint objective in the thesis set-ups, e.g. `p_q+p_qdot+p_na+p_nf`), ties broken by the
//! lowest first objective; non-finite values rank last.

use crate::figures;
use anyhow::{anyhow, Context, Result};
use ascent_proto::pb;
use ascent_shared::ascent::{AscentProblem, Flight};
use ascent_spec::JobSpec;
use std::cmp::Ordering;
use std::path::{Path, PathBuf};

/// The rule, as written into `best.json`.
pub const BEST_RULE: &str = "non-dominated individual with the lowest second objective (constraint objective), ties broken by the lowest first objective";

fn key_cmp(a: f64, b: f64) -> Ordering {
    match (a.is_finite(), b.is_finite()) {
        (true, true) => a.total_cmp(&b),
        (true, false) => Ordering::Less,
        (false, true) => Ordering::Greater,
        (false, false) => Ordering::Equal,
    }
}

/// Index into `r.front` of the best individual (see the module documentation).
pub fn best_index(front: &[pb::Individual]) -> Option<usize> {
    let get = |i: &pb::Individual, k: usize| i.f.get(k).copied().unwrap_or(f64::NAN);
    (0..front.len()).min_by(|&a, &b| {
        let (ia, ib) = (&front[a], &front[b]);
        key_cmp(get(ia, 1), get(ib, 1)).then(key_cmp(get(ia, 0), get(ib, 0)))
    })
}

/// The job's ascent problem (None for a benchmark job), rebuilt from the spec in the result.
pub fn ascent_problem(r: &pb::JobResult) -> Result<Option<AscentProblem>> {
    let spec = r
        .spec
        .clone()
        .ok_or_else(|| anyhow!("{}: the result carries no job spec", r.job_id))?;
    let spec = JobSpec::try_from(spec).map_err(|e| anyhow!("{}: job spec: {e}", r.job_id))?;
    let Some(a) = &spec.problem.ascent else {
        return Ok(None);
    };
    let cfg = ascent_problems::ascent::config(a)
        .map_err(|e| anyhow!("{}: problem.ascent: {e}", r.job_id))?;
    let mut p = AscentProblem::new(cfg).context("problem.ascent")?;
    if let Some(b) = &spec.problem.bounds {
        p = p.with_bounds(b.clone()).context("problem.bounds")?;
    }
    Ok(Some(p))
}

/// The best individual re-flown.
pub struct BestFlight {
    pub index: usize,
    pub individual: pb::Individual,
    pub problem: AscentProblem,
    pub flight: Flight,
}

/// Re-flies the best individual of an ascent job; None for benchmark jobs or an empty front.
pub fn best_flight(r: &pb::JobResult) -> Result<Option<BestFlight>> {
    let Some(problem) = ascent_problem(r)? else {
        return Ok(None);
    };
    let Some(index) = best_index(&r.front) else {
        return Ok(None);
    };
    let individual = r.front[index].clone();
    let flight = problem
        .fly(&individual.x)
        .map_err(|e| anyhow!("re-flying the best individual: {e}"))?;
    Ok(Some(BestFlight {
        index,
        individual,
        problem,
        flight,
    }))
}

fn csv_num(v: f64) -> String {
    format!("{v:e}")
}

/// Writes `hypervolume-history.csv` (generation, source, union, island_0..) and
/// `migrations.csv` (generation, source, destination, count, accepted).
fn write_history_files(
    dir: &Path,
    r: &pb::JobResult,
    events: &[pb::ProgressEvent],
) -> Result<Vec<PathBuf>> {
    let (series, _, source) = figures::hypervolume_series(r, events);
    let mut gens: Vec<u64> = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.0))
        .collect();
    gens.sort_unstable();
    gens.dedup();
    let n_isl = series.len().saturating_sub(1);
    let mut s = String::from("generation,union");
    for i in 0..n_isl {
        s.push_str(&format!(",island_{i}"));
    }
    s.push('\n');
    let at = |k: usize, g: u64| -> String {
        series[k]
            .1
            .iter()
            .find(|p| p.0 == g)
            .map(|p| csv_num(p.1))
            .unwrap_or_default()
    };
    for g in gens {
        s.push_str(&format!("{g},{}", at(n_isl, g)));
        for i in 0..n_isl {
            s.push_str(&format!(",{}", at(i, g)));
        }
        s.push('\n');
    }
    let p1 = dir.join("hypervolume-history.csv");
    std::fs::write(&p1, s).with_context(|| format!("writing {}", p1.display()))?;
    let mut m = String::from("generation,source,destination,count,accepted\n");
    let mut recs: Vec<&pb::MigrationRecord> = r.migrations.iter().collect();
    if recs.is_empty() {
        recs = events.iter().flat_map(|e| e.migrations.iter()).collect();
    }
    for x in recs {
        m.push_str(&format!(
            "{},{},{},{},{}\n",
            x.generation, x.source, x.destination, x.count, x.accepted
        ));
    }
    let p2 = dir.join("migrations.csv");
    std::fs::write(&p2, m).with_context(|| format!("writing {}", p2.display()))?;
    // Said only for the fallback (a coordinator that does not fill the result's history).
    if !source.starts_with("result") {
        eprintln!("hypervolume history from the {source}");
    }
    Ok(vec![p1, p2])
}

/// Writes the extra export files into `dir`: `hypervolume-history.csv`, `migrations.csv`, and
/// for ascent jobs `best.json` (the chosen individual, the rule, the flight summary as `ascent
/// simulate --summary-json`) and `best-trajectory.csv` (as `ascent simulate --csv`).
pub fn write_exports(
    dir: &Path,
    r: &pb::JobResult,
    events: &[pb::ProgressEvent],
    best: Option<&BestFlight>,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = write_history_files(dir, r, events)?;
    if let Some(b) = best {
        let csv = dir.join("best-trajectory.csv");
        crate::simulate::write_csv(&csv, &b.flight)?;
        written.push(csv);
        let summary = crate::simulate::summary_json(&b.problem, &b.flight, false);
        let raw: serde_json::Map<String, serde_json::Value> = r
            .raw_names
            .iter()
            .zip(&b.individual.raw)
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        let v = serde_json::json!({
            "job_id": r.job_id,
            "rule": BEST_RULE,
            "front_index": b.index,
            "island": b.individual.island,
            "x": b.individual.x,
            "objectives": r.objectives,
            "f": b.individual.f,
            "raw": raw,
            "feasible": b.individual.feasible,
            "reflown": summary,
        });
        let p = dir.join("best.json");
        std::fs::write(&p, serde_json::to_string_pretty(&v)? + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ind(f: &[f64]) -> pb::Individual {
        pb::Individual {
            f: f.to_vec(),
            ..Default::default()
        }
    }

    #[test]
    fn best_is_lowest_second_then_first_objective() {
        let front = vec![
            ind(&[0.1, 2.0]),
            ind(&[0.5, 0.0]),
            ind(&[0.3, 0.0]),
            ind(&[f64::NAN, f64::NAN]),
        ];
        assert_eq!(best_index(&front), Some(2));
        assert_eq!(best_index(&[]), None);
        let front = vec![ind(&[1.0, f64::NAN]), ind(&[2.0, 5.0])];
        assert_eq!(best_index(&front), Some(1));
    }
}
