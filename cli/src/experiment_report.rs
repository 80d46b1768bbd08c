//! `OUT/EXPERIMENT.md`, `OUT/hypervolume.svg` and `OUT/hypervolume-bands.csv` of `ascent
//! experiment`, from the runs stored under `OUT/runs/` for the planned jobs (a stored run
//! counts when it succeeded, is of the current model and its spec hash is the planned job's).
//!
//! * Equal evaluations: E* = the budget, or the fewest evaluations any counted run made if one
//!   stopped short of it. A run's union hypervolume at E* is that of its last generation whose
//!   evaluations do not exceed E* (the front it had after spending at most E*).
//! * Evaluations of a generation: from the run's progress events
//!   ([`StoredRun::evaluation_history`]), interpolated where an event is missing.
//! * Only the final stage's samples count (hypervolumes of earlier stages are against other
//!   objectives).
//! * Each comparison with the baseline: [`crate::stats::mann_whitney`] over the seeds.
//!
//! Must never: fail on missing runs (they are listed as missing), or call a difference
//! significant whose p-value is at or above the experiment's alpha.

use crate::experiment_file::{total_population, Experiment};
use crate::stats::{holm, mann_whitney, min_two_sided_p, MannWhitney};
use anyhow::{Context, Result};
use ascent_spec as spec;
use ascent_thesis::plan::PlannedJob;
use ascent_thesis::store::{read_stored, stored_path, StoredRun};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// (evaluations, union hypervolume) of a run's final-stage samples, in generation order.
pub fn hv_points(run: &StoredRun) -> Vec<(u64, f64)> {
    let from = run.final_stage_from.unwrap_or_else(|| {
        run.spec
            .stages
            .last()
            .map(|s| s.start_generation)
            .unwrap_or(0)
    });
    let pop = total_population(&run.spec);
    let mut known: BTreeMap<u32, u64> = run.evaluation_history.iter().copied().collect();
    known.entry(run.generations).or_insert(run.evaluations);
    run.hypervolume_history
        .iter()
        .filter(|(g, hv)| *g >= from && hv.is_finite())
        .map(|&(g, hv)| (evaluations_at(&known, g, pop), hv))
        .collect()
}

/// Evaluations after generation `g`: recorded, else interpolated linearly between the recorded
/// neighbours (from 0 evaluations at generation -1 below the first, at `pop` per generation
/// past the last).
pub fn evaluations_at(known: &BTreeMap<u32, u64>, g: u32, pop: u64) -> u64 {
    if let Some(e) = known.get(&g) {
        return *e;
    }
    let below = known.range(..g).next_back();
    let above = known.range(g + 1..).next();
    match (below, above) {
        (Some((&g0, &e0)), Some((&g1, &e1))) => {
            let t = f64::from(g - g0) / f64::from(g1 - g0);
            (e0 as f64 + t * (e1 as f64 - e0 as f64)).round() as u64
        }
        (None, Some((&g1, &e1))) => {
            ((f64::from(g) + 1.0) / (f64::from(g1) + 1.0) * e1 as f64).round() as u64
        }
        (Some((&g0, &e0)), None) => e0 + pop * u64::from(g - g0),
        (None, None) => pop * (u64::from(g) + 1),
    }
}

/// The union hypervolume after at most `e` evaluations (None before the first sample).
pub fn hv_at(points: &[(u64, f64)], e: u64) -> Option<f64> {
    points.iter().take_while(|p| p.0 <= e).last().map(|p| p.1)
}

/// The evaluations at which the union hypervolume first reached `level` within `e_max`
/// evaluations (+inf if it did not).
pub fn evaluations_to_reach(points: &[(u64, f64)], level: f64, e_max: u64) -> f64 {
    points
        .iter()
        .take_while(|p| p.0 <= e_max)
        .find(|p| p.1 >= level)
        .map_or(f64::INFINITY, |p| p.0 as f64)
}

/// Min, mean and max over seeds of the hypervolume step functions on the evaluations where
/// any of them changes, from where every run has a sample up to `e_max`.
pub fn bands(runs: &[Vec<(u64, f64)>], e_max: u64) -> Vec<crate::experiment_figure::BandPoint> {
    if runs.is_empty() || runs.iter().any(|r| r.is_empty()) {
        return vec![];
    }
    let start = runs.iter().map(|r| r[0].0).max().unwrap_or(0);
    let mut xs: Vec<u64> = runs
        .iter()
        .flat_map(|r| r.iter().map(|p| p.0))
        .filter(|&x| x >= start && x <= e_max)
        .collect();
    xs.push(start.min(e_max));
    xs.sort_unstable();
    xs.dedup();
    xs.into_iter()
        .filter_map(|x| {
            let v: Vec<f64> = runs.iter().filter_map(|r| hv_at(r, x)).collect();
            (v.len() == runs.len()).then(|| {
                let (lo, hi) = v
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                        (a.min(y), b.max(y))
                    });
                (x, lo, mean(&v), hi)
            })
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Sample standard deviation (NaN below two values).
fn sd(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return f64::NAN;
    }
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    }
}

/// A number for the tables: 4 significant digits, `–` for NaN, `never` for +inf.
fn num(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else if x == f64::INFINITY {
        "never".into()
    } else if x == x.round() && x.abs() < 1e9 {
        format!("{x:.0}")
    } else if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:.3e}")
    } else {
        let digits = (4 - (x.abs().max(1e-300).log10().floor() as i32 + 1)).clamp(0, 6) as usize;
        format!("{x:.digits$}")
    }
}

fn pval(p: f64) -> String {
    if p < 0.001 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

/// A variant's counted runs and what the tables need of them.
struct VariantData<'a> {
    name: &'a str,
    islands: usize,
    population: u64,
    runs: Vec<StoredRun>,
    missing: Vec<u64>,
    points: Vec<Vec<(u64, f64)>>,
}

/// The stored run of `job` if it counts (succeeded, current model, the planned spec).
fn counted(out: &Path, job: &PlannedJob) -> Option<StoredRun> {
    let r = read_stored(&stored_path(out, &job.case, job.seed)).ok()??;
    (r.succeeded() && r.is_current() && spec::spec_hash(&r.spec) == job.hash).then_some(r)
}

/// The verdict of a test against the baseline, `higher` naming the better direction.
fn verdict(t: &MannWhitney, alpha: f64, higher_is_better: bool) -> String {
    if t.p < alpha {
        let higher = t.a12 > 0.5;
        let better = higher == higher_is_better;
        format!(
            "**significant** at {alpha}: {} ({})",
            if higher { "higher" } else { "lower" },
            if better { "better" } else { "worse" }
        )
    } else if t.min_p() >= alpha {
        format!(
            "not significant (p ≥ {alpha}; with {} against {} seeds no p below {} is possible)",
            t.n1,
            t.n2,
            pval(t.min_p())
        )
    } else {
        format!("not significant (p ≥ {alpha})")
    }
}

/// The tests of every variant against the baseline on one measure (None for the baseline and
/// where a side has no value), with Holm's adjustment over the family of tests made.
fn comparisons(
    data: &[VariantData],
    base_idx: usize,
    values: impl Fn(&VariantData) -> Vec<f64>,
) -> Vec<Option<(MannWhitney, f64)>> {
    let base = values(&data[base_idx]);
    let tests: Vec<Option<MannWhitney>> = data
        .iter()
        .enumerate()
        .map(|(k, d)| {
            (k != base_idx)
                .then(|| mann_whitney(&values(d), &base))
                .flatten()
        })
        .collect();
    let ps: Vec<f64> = tests.iter().flatten().map(|t| t.p).collect();
    let mut adjusted = holm(&ps).into_iter();
    tests
        .into_iter()
        .map(|t| t.map(|t| (t, adjusted.next().unwrap_or(f64::NAN))))
        .collect()
}

/// The U, p, A12 / r and verdict cells of one comparison (`family`: the number of tests in
/// its Holm family).
fn test_cells(
    t: Option<&(MannWhitney, f64)>,
    family: usize,
    alpha: f64,
    higher_is_better: bool,
    is_baseline: bool,
) -> String {
    if is_baseline {
        return "baseline | | | ".into();
    }
    let Some((t, holm_p)) = t else {
        return "– | – | – | no runs to compare".into();
    };
    let mut v = verdict(t, alpha, higher_is_better);
    if family > 1 && t.p < alpha && *holm_p >= alpha {
        let _ = write!(
            v,
            "; not significant after Holm's correction over {family} comparisons"
        );
    }
    format!(
        "{} | {}{} | {:.2} / {:+.2} | {v}",
        num(t.u1),
        pval(t.p),
        if family > 1 {
            format!(" (Holm {})", pval(*holm_p))
        } else {
            String::new()
        },
        t.a12,
        t.rank_biserial(),
    )
}

/// Writes EXPERIMENT.md and the figure; returns the path of EXPERIMENT.md.
pub fn write(out: &Path, exp: &Experiment, planned: &[PlannedJob]) -> Result<PathBuf> {
    let mut data: Vec<VariantData> = exp
        .variants
        .iter()
        .map(|v| VariantData {
            name: &v.name,
            islands: v.job.archipelago.islands.len(),
            population: total_population(&v.job),
            runs: Vec::new(),
            missing: Vec::new(),
            points: Vec::new(),
        })
        .collect();
    for job in planned {
        let Some(d) = data.iter_mut().find(|d| d.name == job.case) else {
            continue;
        };
        match counted(out, job) {
            Some(r) => {
                d.points.push(hv_points(&r));
                d.runs.push(r);
            }
            None => d.missing.push(job.seed),
        }
    }
    let all_runs = || data.iter().flat_map(|d| d.runs.iter());
    let e_star = all_runs()
        .map(|r| r.evaluations)
        .chain(std::iter::once(exp.budget))
        .min()
        .unwrap_or(exp.budget);
    let hv_star = |d: &VariantData| -> Vec<f64> {
        d.points
            .iter()
            .map(|p| hv_at(p, e_star).unwrap_or(f64::NAN))
            .collect()
    };
    let base_idx = data
        .iter()
        .position(|d| d.name == exp.baseline)
        .context("baseline not among the variants")?;
    let reference = exp
        .variants
        .first()
        .map(|v| v.job.reference_point.clone())
        .unwrap_or_default();
    let objectives: Vec<String> = all_runs()
        .next()
        .map(|r| r.objectives.clone())
        .unwrap_or_default();

    let mut md = String::new();
    let _ = writeln!(md, "# Experiment `{}`\n", exp.name);
    if !exp.description.is_empty() {
        let _ = writeln!(md, "{}\n", exp.description.trim());
    }
    let counted_n: usize = data.iter().map(|d| d.runs.len()).sum();
    let _ = writeln!(
        md,
        "Generated by `ascent experiment` from `{}` (base job: {}). {} variants × {} seeds ({}); \
         {counted_n} of {} runs stored. Budget {} evaluations per run; the runs are compared at \
         **E\\* = {e_star} evaluations**{}. Union hypervolume against the reference point ({}) \
         of the final stage's objectives ({}). Baseline: `{}`. Tests: two-sided Mann-Whitney U \
         (Wilcoxon rank-sum) over seeds, exact p-value, effect size A12 (Vargha-Delaney: the \
         probability that a seed of the variant beats a seed of the baseline, 0.5 = none), \
         significance level {}.\n",
        exp.path.display(),
        exp.base_source,
        exp.variants.len(),
        exp.seeds.len(),
        exp.seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        planned.len(),
        exp.budget,
        if e_star < exp.budget {
            " (a run stopped before the budget: the fewest evaluations any run made)"
        } else {
            ""
        },
        reference
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        objectives.join(", "),
        exp.baseline,
        exp.alpha,
    );
    let n_min = data.iter().map(|d| d.runs.len()).min().unwrap_or(0);
    let mp = min_two_sided_p(n_min, data[base_idx].runs.len());
    if n_min > 0 && mp >= exp.alpha {
        let _ = writeln!(
            md,
            "**With {} seed{} per variant no difference can be significant at {}**: the smallest \
             two-sided p-value the exact test can give is {}. Treat every comparison below as \
             descriptive and add seeds (5 per variant allow p = 0.0079).\n",
            n_min,
            if n_min == 1 { "" } else { "s" },
            exp.alpha,
            pval(mp)
        );
    }
    for d in &data {
        if !d.missing.is_empty() {
            let _ = writeln!(
                md,
                "Missing: `{}` seeds {} (not run yet, failed, or stored for another spec).\n",
                d.name,
                d.missing
                    .iter()
                    .map(u64::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }

    // Hypervolume at equal evaluations.
    let _ = writeln!(md, "## Union hypervolume at E\\* = {e_star} evaluations\n");
    let _ = writeln!(
        md,
        "| variant | islands | population | seeds | mean | sd | min | max | U | p | A12 / r | vs baseline |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    let hv_tests = comparisons(&data, base_idx, hv_star);
    let family = hv_tests.iter().flatten().count();
    for (k, d) in data.iter().enumerate() {
        let hv = hv_star(d);
        let finite: Vec<f64> = hv.iter().copied().filter(|x| !x.is_nan()).collect();
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
            d.name,
            d.islands,
            d.population,
            finite.len(),
            num(mean(&finite)),
            num(sd(&finite)),
            num(finite.iter().copied().fold(f64::NAN, f64::min)),
            num(finite.iter().copied().fold(f64::NAN, f64::max)),
            test_cells(hv_tests[k].as_ref(), family, exp.alpha, true, k == base_idx)
        );
    }
    let _ = writeln!(
        md,
        "\nHigher is better. U is the variant's U statistic (U1 in scipy's terms) against the \
         baseline; A12 > 0.5 means the variant's hypervolume tends to be higher, r = 2 A12 - 1 is \
         the rank-biserial correlation. p is each comparison's own; (Holm ...) is the p-value \
         adjusted by Holm's step-down over this table's comparisons, the one to use for a claim \
         about the variants as a family. Figure: \
         [hypervolume.svg](hypervolume.svg) (also as PNG; mean over seeds, band from min to max; data in \
         hypervolume-bands.csv).\n"
    );

    // Evaluations to reach.
    if !exp.hv_levels.is_empty() {
        let _ = writeln!(md, "## Evaluations to reach a union hypervolume\n");
        let _ = writeln!(
            md,
            "| level | variant | reached | median evaluations | U | p | A12 / r | vs baseline |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
        for &level in &exp.hv_levels {
            let reach = |d: &VariantData| -> Vec<f64> {
                d.points
                    .iter()
                    .map(|p| evaluations_to_reach(p, level, e_star))
                    .collect()
            };
            let tests = comparisons(&data, base_idx, reach);
            let family = tests.iter().flatten().count();
            for (k, d) in data.iter().enumerate() {
                let r = reach(d);
                let n_reached = r.iter().filter(|x| x.is_finite()).count();
                let _ = writeln!(
                    md,
                    "| {} | `{}` | {}/{} | {} | {} |",
                    num(level),
                    d.name,
                    n_reached,
                    r.len(),
                    num(median(&r)),
                    test_cells(tests[k].as_ref(), family, exp.alpha, false, k == base_idx)
                );
            }
        }
        let _ = writeln!(
            md,
            "\nLower is better; a seed that does not reach the level within E\\* evaluations \
             ranks last (as +inf), and the median is `never` when half the seeds or more do not \
             reach it.\n"
        );
    }

    // Populations.
    let _ = writeln!(md, "## Final populations and migration\n");
    let mut head =
        String::from("| variant | strictly feasible share | runs with a feasible individual |");
    let mut rule = String::from("|---|---|---|");
    for o in &objectives {
        let _ = write!(head, " best `{o}` (mean over seeds; min) |");
        rule.push_str("---|");
    }
    head.push_str(" diversity per island (mean over seeds) | migrations per run | migrants offered / accepted per run |");
    rule.push_str("---|---|---|");
    let _ = writeln!(md, "{head}\n{rule}");
    for d in &data {
        let shares: Vec<f64> = d
            .runs
            .iter()
            .filter(|r| !r.individuals.is_empty())
            .map(|r| {
                r.individuals.iter().filter(|i| i.feasible).count() as f64
                    / r.individuals.len() as f64
            })
            .collect();
        let with_feasible = d
            .runs
            .iter()
            .filter(|r| r.individuals.iter().any(|i| i.feasible))
            .count();
        let mut row = format!(
            "| `{}` | {} | {}/{} |",
            d.name,
            if shares.is_empty() {
                "–".to_string()
            } else {
                format!("{:.1} %", 100.0 * mean(&shares))
            },
            with_feasible,
            d.runs.len()
        );
        for k in 0..objectives.len() {
            let per_run: Vec<f64> = d.runs.iter().map(|r| best_objective(r, k)).collect();
            let finite: Vec<f64> = per_run.iter().copied().filter(|x| x.is_finite()).collect();
            let _ = write!(
                row,
                " {}; {} |",
                num(mean(&finite)),
                num(finite.iter().copied().fold(f64::NAN, f64::min))
            );
        }
        let n_islands = d
            .runs
            .iter()
            .map(|r| r.island_diversity.len())
            .max()
            .unwrap_or(0);
        let div: Vec<String> = (0..n_islands)
            .map(|i| {
                let v: Vec<f64> = d
                    .runs
                    .iter()
                    .filter_map(|r| r.island_diversity.get(i).copied())
                    .filter(|x| x.is_finite())
                    .collect();
                num(mean(&v))
            })
            .collect();
        let per_run = |f: &dyn Fn(&StoredRun) -> u64| -> f64 {
            mean(&d.runs.iter().map(|r| f(r) as f64).collect::<Vec<_>>())
        };
        let migrations = per_run(&|r| {
            r.migration_edges
                .iter()
                .map(|e| u64::from(e.migrations))
                .sum()
        });
        let offered = per_run(&|r| r.migration_edges.iter().map(|e| e.offered).sum());
        let accepted = per_run(&|r| r.migration_edges.iter().map(|e| e.accepted).sum());
        let _ = writeln!(
            md,
            "{row} {} | {} | {} / {}{} |",
            if div.is_empty() {
                "–".to_string()
            } else {
                div.join(" / ")
            },
            num(migrations),
            num(offered),
            num(accepted),
            if offered > 0.0 {
                format!(" ({:.0} %)", 100.0 * accepted / offered)
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(
        md,
        "\nStrictly feasible: the individual's `feasible` flag (every constraint held; always \
         true on unconstrained benchmarks). Best values: per seed the smallest value of each \
         objective over the final populations' feasible individuals (all individuals when none \
         is feasible). Diversity: the island's final mean crowding distance of its \
         non-dominated set (`IslandPopulation.diversity`), islands in index order. Migrants \
         accepted: those the destination's replacement policy took in (`MigrationRecord`). \
         These columns describe the final populations, which a run's last generation may take \
         a little past E\\*.\n"
    );

    // Variants and runs.
    let _ = writeln!(md, "## Variants\n");
    for v in &exp.variants {
        let over = if v.overrides.is_empty() {
            "the base job as it is".to_string()
        } else {
            crate::experiment_file::override_lines(&v.overrides)
                .iter()
                .map(|l| format!("`{l}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            md,
            "- `{}`{}: {over}; {} generations of {} individuals",
            v.name,
            if v.description.is_empty() {
                String::new()
            } else {
                format!(" ({})", v.description)
            },
            v.job.stop.generations,
            total_population(&v.job)
        );
    }
    let _ = writeln!(md, "\n## Runs\n");
    let _ = writeln!(
        md,
        "| variant | seed | spec hash | evaluations | generations | HV at E* | final HV | wall time (s) | coordinator |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for d in &data {
        for (r, p) in d.runs.iter().zip(&d.points) {
            let _ = writeln!(
                md,
                "| `{}` | {} | `{}` | {} | {} | {} | {} | {:.1} | {}{} |",
                d.name,
                r.seed,
                &r.spec_hash[..r.spec_hash.len().min(12)],
                r.evaluations,
                r.generations,
                num(hv_at(p, e_star).unwrap_or(f64::NAN)),
                num(r.hypervolume),
                r.wall_time_s,
                r.coordinator,
                r.shared_from
                    .as_ref()
                    .map(|s| format!(" (run of `{s}`)"))
                    .unwrap_or_default()
            );
        }
    }

    // Figure and its data.
    let series: Vec<crate::experiment_figure::BandSeries> = data
        .iter()
        .map(|d| {
            let max_e = d
                .points
                .iter()
                .flat_map(|p| p.last().map(|x| x.0))
                .min()
                .unwrap_or(0);
            (
                format!("{} ({} seeds)", d.name, d.runs.len()),
                bands(&d.points, max_e),
            )
        })
        .collect();
    let mut csv = String::from("variant,evaluations,min,mean,max\n");
    for (d, (_, b)) in data.iter().zip(&series) {
        for (x, lo, m, hi) in b {
            let _ = writeln!(csv, "{},{x},{lo:e},{m:e},{hi:e}", d.name);
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("hypervolume-bands.csv"), csv)
        .with_context(|| format!("writing {}", out.join("hypervolume-bands.csv").display()))?;
    let caption = format!(
        "mean over seeds, band min-max; reference point ({}); dashed: E* = {e_star}",
        reference
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for name in ["hypervolume.svg", "hypervolume.png"] {
        let fig = out.join(name);
        crate::experiment_figure::hypervolume_bands(
            &fig,
            &format!("Experiment {}: union hypervolume", exp.name),
            &caption,
            &series,
            e_star,
        )
        .with_context(|| format!("drawing {}", fig.display()))?;
    }
    let path = out.join("EXPERIMENT.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// The smallest value of objective `k` over a run's feasible individuals (all of them when none
/// is feasible); NaN when there is none.
fn best_objective(r: &StoredRun, k: usize) -> f64 {
    let any_feasible = r.individuals.iter().any(|i| i.feasible);
    r.individuals
        .iter()
        .filter(|i| i.feasible || !any_feasible)
        .filter_map(|i| i.f.get(k).copied())
        .filter(|x| x.is_finite())
        .fold(f64::NAN, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluations_are_interpolated_where_events_are_missing() {
        let known: BTreeMap<u32, u64> = [(0, 40), (2, 120), (10, 440)].into_iter().collect();
        assert_eq!(evaluations_at(&known, 2, 40), 120);
        assert_eq!(evaluations_at(&known, 1, 40), 80);
        assert_eq!(evaluations_at(&known, 6, 40), 280);
        assert_eq!(evaluations_at(&known, 12, 40), 520);
        let later: BTreeMap<u32, u64> = [(3, 160)].into_iter().collect();
        assert_eq!(evaluations_at(&later, 1, 40), 80);
        assert_eq!(evaluations_at(&BTreeMap::new(), 4, 10), 50);
    }

    #[test]
    fn step_functions_levels_and_bands() {
        let a = vec![(10, 1.0), (20, 2.0), (30, 3.0)];
        let b = vec![(15, 0.5), (25, 2.5)];
        assert_eq!(hv_at(&a, 9), None);
        assert_eq!(hv_at(&a, 25), Some(2.0));
        assert_eq!(evaluations_to_reach(&a, 2.0, 30), 20.0);
        assert_eq!(evaluations_to_reach(&a, 9.0, 30), f64::INFINITY);
        assert_eq!(evaluations_to_reach(&a, 3.0, 29), f64::INFINITY);
        let band = bands(&[a, b], 28);
        // From 15 (where both have a sample) to 28.
        assert_eq!(band.first().unwrap(), &(15, 0.5, 0.75, 1.0));
        assert_eq!(band.last().unwrap(), &(25, 2.0, 2.25, 2.5));
        assert!(bands(&[vec![]], 10).is_empty());
        assert_eq!(median(&[3.0, f64::INFINITY, 1.0]), 3.0);
        assert_eq!(median(&[f64::INFINITY, f64::INFINITY, 1.0]), f64::INFINITY);
        assert_eq!(num(f64::INFINITY), "never");
        assert_eq!(num(120.66666), "120.7");
        assert_eq!(num(0.5), "0.5000");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(12.5), "12.50");
    }
}
