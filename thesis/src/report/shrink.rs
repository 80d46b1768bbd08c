//! The report's approach-4 section: where each bounds-shrinking stage started (the shrink
//! centre the coordinator chose, `JobResult.shrinks`, stored as [`StoredRun::shrinks`]) and
//! where it ended, beside the thesis's start solutions (Table 7.9) and its statements on the
//! outcome (section 7.6, Table 7.10).

use crate::catalogue::Case;
use crate::report::common::{fval, num, thesis_value, RunView, Views};
use crate::store::StoredRun;
use ascent_moo::archipelago::ShrinkRecord;
use std::fmt::Write as _;

/// The shrinking stage of a run's spec: (stage index, C, mode as written), the first one.
fn shrink_stage(run: &StoredRun) -> Option<(usize, f64, String)> {
    run.spec
        .stages
        .iter()
        .enumerate()
        .find(|(_, s)| s.shrink_bounds > 0.0)
        .map(|(k, s)| {
            let mode = if s.shrink_mode.is_empty() {
                "value".to_string()
            } else {
                s.shrink_mode.clone()
            };
            (k, s.shrink_bounds, mode)
        })
}

/// A kept raw component of a shrink centre (NaN when absent).
fn centre_raw(run: &StoredRun, c: &ShrinkRecord, name: &str) -> f64 {
    run.raw_index(name)
        .and_then(|i| c.raw.get(i).copied())
        .unwrap_or(f64::NAN)
}

/// What the shrunk stage reached, from the final population (all islands).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageEnd {
    /// The lowest f[2] of the final population.
    pub min_f2: f64,
    /// The member with the lowest f[4]: its f[4], f[2] and fuel (kg).
    pub min_f4: f64,
    pub min_f4_f2: f64,
    pub min_f4_fuel_kg: f64,
}

/// The lowest f[4] (and its fuel, kg) among the final members whose f[2] is at most `f2_max`
/// (the start's): the gain that costs no feasibility. None when every member has a larger f[2].
pub fn min_f4_at_most_f2(run: &StoredRun, f2_max: f64) -> Option<(f64, f64)> {
    run.individuals
        .iter()
        .filter(|i| run.raw(i, "f2") <= f2_max && run.raw(i, "f4").is_finite())
        .min_by(|a, b| run.raw(a, "f4").total_cmp(&run.raw(b, "f4")))
        .map(|i| (run.raw(i, "f4"), run.raw(i, "fuel_kg")))
}

/// [`StageEnd`] of a run (None for an empty population). Non-finite values rank last.
pub fn stage_end(run: &StoredRun) -> Option<StageEnd> {
    let key = |v: f64| if v.is_finite() { v } else { f64::INFINITY };
    let inds = &run.individuals;
    let f4 = inds
        .iter()
        .min_by(|a, b| key(run.raw(a, "f4")).total_cmp(&key(run.raw(b, "f4"))))?;
    let min_f2 = inds
        .iter()
        .map(|i| key(run.raw(i, "f2")))
        .fold(f64::INFINITY, f64::min);
    Some(StageEnd {
        min_f2,
        min_f4: run.raw(f4, "f4"),
        min_f4_f2: run.raw(f4, "f2"),
        min_f4_fuel_kg: run.raw(f4, "fuel_kg"),
    })
}

fn thesis_start(case: &Case, seed_no: usize) -> String {
    let v: Vec<Option<f64>> = ["start_f1", "start_f2", "start_f4", "start_f5"]
        .iter()
        .map(|k| thesis_value(case, k, seed_no))
        .collect();
    if v.iter().all(Option::is_none) {
        return "–".into();
    }
    v.iter()
        .map(|x| x.map_or("–".to_string(), fval))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn thesis_outcome(case: &Case, seed_no: usize) -> String {
    let mut parts = Vec::new();
    if let Some(v) = thesis_value(case, "f4_improvement_max", seed_no) {
        parts.push(format!("f[4] gain ≤ {}", fval(v)));
    }
    if let Some(v) = thesis_value(case, "fuel_saving_kg", seed_no) {
        parts.push(format!("≈{} kg", num(v, 0)));
    }
    if let Some(v) = thesis_value(case, "feasibility_after", seed_no) {
        parts.push(format!("f[2] after {}", fval(v)));
    }
    if parts.is_empty() {
        "–".into()
    } else {
        parts.join(", ")
    }
}

/// One table row of a run: None when the run has no shrinking stage.
fn row(case: &Case, r: &RunView) -> Option<String> {
    let run = r.run;
    let (_, c, mode) = shrink_stage(run)?;
    let end = stage_end(run);
    let start = run.shrinks.first();
    let mut cells = vec![case.id.clone(), r.seed_label(), format!("{c} ({mode})")];
    match start {
        Some(s) => {
            for k in ["f1", "f2", "f4", "f5"] {
                cells.push(fval(centre_raw(run, s, k)));
            }
            cells.push(
                if s.feasible {
                    "best feasible"
                } else {
                    "least-violating"
                }
                .into(),
            );
        }
        None => {
            cells.extend(std::iter::repeat_n("n/r".to_string(), 4));
            cells.push("not recorded".into());
        }
    }
    cells.push(thesis_start(case, r.seed_no));
    match end {
        Some(e) => {
            cells.push(fval(e.min_f2));
            cells.push(format!("{} ({})", fval(e.min_f4), fval(e.min_f4_f2)));
            match start {
                Some(s) => {
                    let (f4, fuel) = (centre_raw(run, s, "f4"), centre_raw(run, s, "fuel_kg"));
                    cells.push(fval(f4 - e.min_f4));
                    cells.push(num(fuel - e.min_f4_fuel_kg, 0));
                    cells.push(match min_f4_at_most_f2(run, centre_raw(run, s, "f2")) {
                        Some((m4, mfuel)) => {
                            format!("{} ({} kg)", fval(f4 - m4), num(fuel - mfuel, 0))
                        }
                        None => "none".into(),
                    });
                }
                None => cells.extend(std::iter::repeat_n("n/r".to_string(), 3)),
            }
        }
        None => cells.extend(std::iter::repeat_n("–".to_string(), 5)),
    }
    cells.push(thesis_outcome(case, r.seed_no));
    Some(format!("| {} |", cells.join(" | ")))
}

/// The section (empty when no stored run has a shrinking stage).
pub fn section_shrinks(v: &Views) -> String {
    let mut rows = Vec::new();
    let mut unrecorded = Vec::new();
    for case in v.cat.cases.iter() {
        for r in v.runs(&case.id) {
            if let Some(line) = row(case, r) {
                rows.push(line);
                if r.run.shrinks.is_empty() {
                    unrecorded.push(format!("{} seed {}", case.id, r.seed_label()));
                }
            }
        }
    }
    if rows.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "## Approach 4: the start and the end of the shrunk stage (Tables 7.9 and 7.10)\n\n",
    );
    s.push_str(
        "Each run optimises [f1, f2] first; when the shrinking stage starts, the coordinator \
         centres the bounds on the best feasible member of the whole archipelago under the \
         previous stage's objectives, or, with none feasible, on the least-violating one (the \
         smallest sum of max(f_k, 0)), and every island restarts inside the box x -/+ C |x| \
         (`value`, Eq 5.49) or x -/+ C (ub0 - lb0) (`range`, Table 7.10). \"Start\" is that \
         centre's evaluation objectives, as the job result records it (`JobResult.shrinks`); \
         the thesis started from the given solutions Sol1 and Sol2 of Table 7.9 instead. \
         \"End\" is over the final population of the shrunk stage: its lowest f[2], and its \
         lowest-f[4] member with that member's f[2]. The f[4] gain is start f[4] minus that \
         lowest f[4], and the fuel saved the start's fuel minus that member's (kg); a gain \
         bought with a larger f[2] is no saving on a feasible trajectory, so the next column \
         takes only the members whose f[2] is at most the start's (\"none\": every member of \
         the final population violates the constraints more than the start did).\n\n",
    );
    s.push_str(
        "| case | seed | C (mode) | start f[1] | start f[2] | start f[4] | start f[5] | start is | \
         thesis start f[1] / f[2] / f[4] / f[5] | end: lowest f[2] | end: lowest f[4] (its f[2]) | \
         f[4] gain | fuel saved (kg) | f[4] gain at f[2] ≤ start (fuel saved) | thesis outcome |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for line in &rows {
        let _ = writeln!(s, "{line}");
    }
    s.push('\n');
    if !unrecorded.is_empty() {
        let _ = writeln!(
            s,
            "n/r: not recorded. These runs were stored before job results carried the shrink \
             centre: {}. Their end values stand; to fill the start, delete the run's directory \
             under `runs/` and run the case again (the same seed gives the same result bit for \
             bit, now with the centre).\n",
            unrecorded.join(", ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::plan_job;
    use crate::store::StoredRun;
    use crate::testutil::{catalogue_in, TempDir, ACC_JOB};
    use ascent_proto::pb;
    use std::collections::BTreeMap;

    fn ind(f2: f64, f4: f64, fuel: f64) -> pb::Individual {
        pb::Individual {
            x: vec![0.1],
            f: vec![f4, 0.5],
            // raw_names below: f1, f2, f4, f5, fuel_kg, unused
            raw: vec![0.0, f2, f4, 0.5, fuel, 7.0],
            feasible: false,
            island: 0,
        }
    }

    /// A stored approach-4 run from a coordinator result: the shrink record keeps the kept raw
    /// components in the store's order and survives result.json; the section shows the start,
    /// the end (lowest f[2]; lowest f[4] with its f[2]), the f[4] gain and the fuel saved, and
    /// marks a run stored without the record as not recorded. Hand-computed values.
    #[test]
    fn shrink_section_from_a_stored_result() {
        let t = TempDir::new("shrink-section");
        let job_text = ACC_JOB.replace(
            "start_generation = 301\n",
            "start_generation = 301\nshrink_bounds = 0.001\nshrink_mode = \"range\"\n",
        );
        let cat = catalogue_in(&t.0, &[("Appr4.X", "a4.toml", "approaches", &job_text)]);
        let job = plan_job(&cat, cat.case("Appr4.X").unwrap(), 1, false).unwrap();
        let r = pb::JobResult {
            state: pb::JobState::Succeeded as i32,
            raw_names: ["f1", "f2", "f4", "f5", "fuel_kg", "unused"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            populations: vec![pb::IslandPopulation {
                individuals: vec![
                    ind(0.30, 0.510, 69_500.0),
                    ind(0.02, 0.515, 70_100.0),
                    ind(f64::NAN, f64::NAN, f64::NAN),
                    ind(0.05, 0.505, 69_000.0),
                ],
                ..Default::default()
            }],
            shrinks: vec![pb::ShrinkRecord {
                stage: 1,
                generation: 301,
                island: 0,
                x: vec![0.1],
                raw: vec![-0.003, 0.0169, 0.5169, 0.55, 70_344.0, 9.0],
                feasible: false,
                lower: vec![0.09],
                upper: vec![0.11],
            }],
            ..Default::default()
        };
        let run = StoredRun::from_result(&job, &r);
        assert_eq!(run.raw_names, ["f1", "f2", "f4", "f5", "fuel_kg"]);
        assert_eq!(run.shrinks.len(), 1);
        assert_eq!(run.shrinks[0].raw, [-0.003, 0.0169, 0.5169, 0.55, 70_344.0]);
        let back: StoredRun = serde_json::from_str(&serde_json::to_string(&run).unwrap()).unwrap();
        assert_eq!(back.shrinks, run.shrinks);
        assert_eq!(centre_raw(&run, &run.shrinks[0], "fuel_kg"), 70_344.0);
        assert!(centre_raw(&run, &run.shrinks[0], "h_f_m").is_nan());

        let e = stage_end(&run).expect("end");
        assert_eq!(e.min_f2, 0.02);
        assert_eq!(
            (e.min_f4, e.min_f4_f2, e.min_f4_fuel_kg),
            (0.505, 0.05, 69_000.0)
        );
        assert_eq!(shrink_stage(&run), Some((1, 0.001, "range".to_string())));
        // Members with f[2] <= 0.02: only the second (f[4] 0.515, 70,100 kg); none at <= 0.0169.
        assert_eq!(min_f4_at_most_f2(&run, 0.02), Some((0.515, 70_100.0)));
        assert_eq!(min_f4_at_most_f2(&run, 0.0169), None);
        assert_eq!(min_f4_at_most_f2(&run, 1.0), Some((0.505, 69_000.0)));

        let mut old = run.clone();
        old.seed = 2;
        old.shrinks.clear();
        let text = serde_json::to_string(&old).unwrap();
        assert!(!text.contains("shrinks"), "no key without shrinks");
        let mut views = BTreeMap::new();
        views.insert(
            "Appr4.X".to_string(),
            vec![RunView::new(&run), RunView::new(&old)],
        );
        let s = section_shrinks(&Views {
            cat: &cat,
            views: &views,
        });
        // start f[4] 0.5169 - end 0.505 = 0.0119; fuel 70,344 - 69,000 = 1,344 kg.
        assert!(
            s.contains(
                "| Appr4.X | 1 | 0.001 (range) | -0.00300 | 0.01690 | 0.51690 | 0.55000 | \
                 least-violating | – | 0.02000 | 0.50500 (0.05000) | 0.01190 | 1,344 | none | – |"
            ),
            "{s}"
        );
        assert!(s.contains("| Appr4.X | 2 | 0.001 (range) | n/r |"), "{s}");
        assert!(
            s.contains("stored before job results carried the shrink centre: Appr4.X seed 2"),
            "{s}"
        );
        // A case without a shrinking stage gives no section.
        let t2 = TempDir::new("shrink-none");
        let cat2 = catalogue_in(&t2.0, &[("CN", "cn.toml", "g", ACC_JOB)]);
        let job2 = plan_job(&cat2, cat2.case("CN").unwrap(), 1, false).unwrap();
        let plain = StoredRun::from_result(&job2, &r);
        let mut views = BTreeMap::new();
        views.insert("CN".to_string(), vec![RunView::new(&plain)]);
        assert_eq!(
            section_shrinks(&Views {
                cat: &cat2,
                views: &views,
            }),
            ""
        );
    }
}
