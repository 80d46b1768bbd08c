//! `DIR/REPORT.md` of `ascent reproduce`: our results beside the thesis's, from the stored runs
//! (`DIR/runs/*/result.json`) and the catalogue's `[thesis]` / `[case.thesis]` numbers.
//!
//! Everything reported is measured from the stored runs or re-flown by the simulator; a case
//! or check without stored runs is reported as "not run yet". The thesis's values come only
//! from the catalogue.
//!
//! Must never: invent a number, panic on a stored run (bad runs are skipped with a note), or
//! write outside `DIR` (REPORT.md and `DIR/figures/`).

pub mod checks;
pub mod common;
pub mod fitness;
pub mod mission;
pub mod shrink;

use crate::catalogue::{Case, Catalogue};
use crate::plan::Selection;
use crate::store::StoredRun;
use anyhow::{Context, Result};
use ascent_plots::Format;
use ascent_shared::ascent::{phase_name, Flight};
use ascent_shared::propagation::Sample;
use common::*;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How `ascent reproduce` was called (for the report's header).
#[derive(Debug, Clone, Default)]
pub struct ReportMeta {
    pub command: String,
    pub selection: Option<Selection>,
    /// (case, seed, spec hash) of the jobs selected by this invocation.
    pub planned: Vec<(String, u64, String)>,
    pub ran_now: usize,
    pub session_wall_s: f64,
}

// ---------------------------------------------------------------------------------------------
// The report
// ---------------------------------------------------------------------------------------------

/// Groups of the report's tables: (title, how cases are recognised, the thesis table).
fn group_of(case: &Case) -> String {
    if case.group.is_empty() {
        "other".into()
    } else {
        case.group.clone()
    }
}

struct Ctx<'a> {
    out: &'a Path,
    cat: &'a Catalogue,
    views: BTreeMap<String, Vec<RunView<'a>>>,
    figures: Vec<PathBuf>,
    warnings: Vec<String>,
}

impl<'a> Ctx<'a> {
    fn runs(&self, case: &str) -> &[RunView<'a>] {
        self.views.get(case).map_or(&[], |v| v.as_slice())
    }

    fn fig_dir(&self) -> PathBuf {
        self.out.join("figures")
    }

    /// Relative link of a figure for REPORT.md.
    fn link(&self, p: &Path) -> String {
        p.strip_prefix(self.out).unwrap_or(p).display().to_string()
    }
}

/// Writes `DIR/REPORT.md` and `DIR/figures/*.svg` from the stored runs; returns the report's
/// path.
pub fn write_report(out: &Path, cat: &Catalogue, meta: &ReportMeta) -> Result<PathBuf> {
    let stored = crate::store::load_all_stored(out);
    let text = render_report(out, cat, meta, &stored)?;
    let p = out.join("REPORT.md");
    std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    Ok(p)
}

/// The report's text (figures written as a side effect under `DIR/figures`).
pub fn render_report(
    out: &Path,
    cat: &Catalogue,
    meta: &ReportMeta,
    stored: &[StoredRun],
) -> Result<String> {
    let mut ctx = Ctx {
        out,
        cat,
        views: BTreeMap::new(),
        figures: Vec::new(),
        warnings: Vec::new(),
    };
    for r in stored {
        if cat.case(&r.case).is_none() {
            ctx.warnings.push(format!(
                "stored run {} seed {} is of no catalogue case; left out",
                r.case, r.seed
            ));
            continue;
        }
        if !r.succeeded() {
            ctx.warnings.push(format!(
                "stored run {} seed {} ended {}: {}",
                r.case, r.seed, r.state, r.message
            ));
            continue;
        }
        ctx.views
            .entry(r.case.clone())
            .or_default()
            .push(RunView::new(r));
    }
    for v in ctx.views.values_mut() {
        v.sort_by_key(|r| (if r.seed_no == 0 { 99 } else { r.seed_no }, r.run.seed));
    }
    for v in ctx.views.values() {
        for r in v {
            if let Some(n) = &r.note {
                ctx.warnings.push(format!("{}: {n}", r.label()));
            }
        }
    }
    std::fs::create_dir_all(ctx.fig_dir())
        .with_context(|| format!("creating {}", ctx.fig_dir().display()))?;

    let mut s = String::new();
    s.push_str("# Ascent against the thesis: reproduction report\n\n");
    s.push_str(&section_header(&ctx, meta, stored));
    s.push_str(&section_rule(&ctx));
    s.push_str(&checks::section_checks(&ctx_view(&ctx)));
    s.push_str(&section_group_tables(&mut ctx));
    s.push_str(&shrink::section_shrinks(&ctx_view(&ctx)));
    s.push_str(&section_phase_tables(&mut ctx));
    s.push_str(&mission::section_mission(&ctx_view(&ctx)));
    s.push_str(&section_verification(&ctx));
    s.push_str(&fitness::section_fitness(&ctx_view(&ctx)));
    s.push_str(&section_times(&ctx));
    s.push_str(&section_missing(&ctx, meta));
    if !ctx.warnings.is_empty() {
        s.push_str("## Notes from the report generator\n\n");
        for w in &ctx.warnings {
            let _ = writeln!(s, "- {w}");
        }
        s.push('\n');
    }
    Ok(s)
}

fn ctx_view<'v, 'a>(ctx: &'v Ctx<'a>) -> Views<'v, 'a> {
    Views {
        cat: ctx.cat,
        views: &ctx.views,
    }
}

/// The coordinator's verification of each run's best and competitive individuals (re-flown
/// at half and a quarter of the steps and under small perturbations; robust = every change
/// <= 1 % and feasibility unchanged).
fn section_verification(ctx: &Ctx) -> String {
    let mut s = String::from(
        "## Verification: the results re-flown

",
    );
    s.push_str(
        "Each ascent job's best individual (final objectives: feasible first, then the least \
         violating) and competitive individual are re-flown by the workers at half and a \
         quarter of the guidance and integration steps, with the density +1 %, the thrust \
         point +-1 m and the start mass +0.5 %. **robust**: every change of fuel, q_max, \
         Qdot_max, final h, V and gamma, f[1] and f[2] at most 1 % and feasibility unchanged \
         (docs/jobs.md, \"Verification\").\n\n",
    );
    let mut rows = Vec::new();
    let mut unverified = 0usize;
    let (mut robust, mut total) = (0usize, 0usize);
    for runs in ctx.views.values() {
        for r in runs {
            if r.run.verification.is_empty() {
                unverified += 1;
                continue;
            }
            for v in &r.run.verification {
                total += 1;
                robust += usize::from(v.robust);
                let step = fitness::largest(
                    v.reflights
                        .iter()
                        .filter(|x| x.name.ends_with("-step"))
                        .flat_map(|x| x.changes.iter().copied()),
                );
                rows.push(format!(
                    "| {} | {} | {} | {} | {} | {} |",
                    r.label(),
                    v.role,
                    v.nominal_feasible,
                    num(100.0 * step, 2),
                    num(100.0 * v.max_change, 2),
                    v.verdict
                ));
            }
        }
    }
    // Runs of an older fitness version: their competitive individuals judged by this build.
    let current = ascent_shared::objectives::FITNESS_VERSION;
    let raw_of = |f: &Flight, n: &str| {
        ascent_shared::objectives::raw_index(n)
            .and_then(|i| f.evaluation.raw.get(i).copied())
            .unwrap_or(f64::NAN)
    };
    let (mut old_n, mut untrimmed, mut penalised, mut was_feasible, mut now_infeasible) =
        (0usize, 0usize, 0usize, 0usize, 0usize);
    for r in ctx.views.values().flatten() {
        if r.run.fitness_version >= current {
            continue;
        }
        let Some(f) = &r.flight else { continue };
        old_n += 1;
        if raw_of(f, "t_untrimmed_s") > 0.0 {
            untrimmed += 1;
            if raw_of(f, "p_trim") > 0.0 && !f.evaluation.feasible {
                penalised += 1;
            }
        }
        if r.comp_ind().is_some_and(|i| i.feasible) {
            was_feasible += 1;
            if !f.evaluation.feasible {
                now_infeasible += 1;
            }
        }
    }
    if old_n > 0 {
        let _ = writeln!(
            s,
            "Runs of an older fitness version, their competitive individuals re-flown with this \
             build (version {current}): {old_n} runs; {untrimmed} of these individuals fly \
             untrimmed for part of the flight, and {penalised} of those now have p_trim > 0 and \
             are infeasible; {was_feasible} were feasible under their version, of which \
             {now_infeasible} are infeasible now.\n"
        );
    }
    if rows.is_empty() {
        let _ = writeln!(
            s,
            "No stored run carries a verification ({unverified} runs were stored before job \
             results carried one).\n"
        );
        return s;
    }
    let _ = writeln!(
        s,
        "{robust} of {total} verified individuals are robust ({unverified} runs stored \
         without a verification).\n"
    );
    s.push_str("| run | individual | feasible | largest step change [%] | largest change [%] | verdict |\n|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&r);
        s.push('\n');
    }
    s.push('\n');
    s
}

fn section_header(ctx: &Ctx, meta: &ReportMeta, stored: &[StoredRun]) -> String {
    let mut s = String::new();
    let copies = stored.iter().filter(|r| r.shared_from.is_some()).count();
    let _ = writeln!(
        s,
        "Generated by `ascent reproduce` from the runs stored under `runs/` \
         ({} stored{}, {} run by the invocation that wrote this report).\n",
        stored.len(),
        if copies > 0 {
            format!(
                ", of which {copies} are copies for cases that fly the same job as another \
                 (\"run of X\" in the wall-time table)"
            )
        } else {
            String::new()
        },
        meta.ran_now
    );
    // Fitness versions: never mixed silently.
    let current = ascent_shared::objectives::FITNESS_VERSION;
    let mut versions: Vec<u32> = stored.iter().map(|r| r.fitness_version).collect();
    versions.sort_unstable();
    versions.dedup();
    let count = |v: u32| stored.iter().filter(|r| r.fitness_version == v).count();
    let listed: Vec<String> = versions
        .iter()
        .map(|&v| format!("version {v}: {} runs", count(v)))
        .collect();
    let _ = writeln!(
        s,
        "- Fitness: {}; this build computes version {current}{}",
        if listed.is_empty() {
            "no runs".to_string()
        } else {
            listed.join(", ")
        },
        if versions.iter().any(|&v| v != current) {
            ". **Runs of an older version predate a change that affects their results** \
             (version 2: trim is a constraint, `p_trim` in f[2], one definition of feasible); \
             their stored objectives and `feasible` flags are those of their version, while the \
             trajectories re-flown for the figures and final states are judged by this build"
        } else {
            ""
        }
    );
    // Continuous-mode flight model revisions: never mixed silently either.
    let continuous = stored
        .iter()
        .filter(|r| crate::store::flies_continuous(&r.spec))
        .count();
    let stale = stored
        .iter()
        .filter(|r| r.stale_continuous_revision().is_some())
        .count();
    if continuous > 0 {
        let _ = writeln!(
            s,
            "- Continuous guidance mode: {continuous} runs; this build's continuous flight model \
             is revision {}{}",
            ascent_shared::propagation::CONTINUOUS_REVISION,
            if stale > 0 {
                format!(
                    ". **{stale} of them were computed with an older revision and predate a change \
                     that affects their results** (revision 2: the algebraic loop solved at each \
                     stage, the closed-loop alpha a state lagged by 0.25 s, the trim continued \
                     along its branch; revision 3: the lag 0.5 s; revision 4: the elevon rate-limited \
                     to 20 deg/s, the reference laws' latitude and heading at every stage, the stop \
                     located inside the step; revision 5: the gamma-law's integral stops while the \
                     alpha it asks for is beyond the steering range, not while the lagged alpha is \
                     within 1e-12 rad of it); their stored objectives are those of their revision, while the \
                     trajectories re-flown for the figures and final states are this build's"
                )
            } else {
                String::new()
            }
        );
    }
    // Times and loads of computations (a shared copy repeats its source's).
    let stored: Vec<&StoredRun> = stored.iter().filter(|r| r.shared_from.is_none()).collect();
    let _ = writeln!(s, "- Command: `{}`", meta.command);
    if let Some(sel) = &meta.selection {
        let _ = writeln!(
            s,
            "- Selection: set `{}`{}, seeds {}",
            sel.set.as_deref().unwrap_or("(cases)"),
            if sel.quick {
                " with each case's `quick_generations`"
            } else {
                ""
            },
            sel.seeds
                .iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(
        s,
        "- Catalogue: `{}` ({} cases)",
        ctx.cat.path.display(),
        ctx.cat.cases.len()
    );
    let newest = stored.iter().map(|r| r.finished_unix_s).max();
    let oldest = stored.iter().map(|r| r.finished_unix_s).min();
    if let (Some(a), Some(b)) = (oldest, newest) {
        let _ = writeln!(s, "- Runs ended between {} and {}", utc(a), utc(b));
    }
    let loads: Vec<f64> = stored
        .iter()
        .flat_map(|r| [r.load_start, r.load_end])
        .flatten()
        .collect();
    if !loads.is_empty() {
        let mean = loads.iter().sum::<f64>() / loads.len() as f64;
        let max = loads.iter().copied().fold(f64::MIN, f64::max);
        let _ = writeln!(
            s,
            "- Machine load (1-minute load average at job start and end): mean {mean:.2}, max {max:.2} \
             on {} cores; wall times include whatever else ran",
            std::thread::available_parallelism().map_or(0, |n| n.get())
        );
    }
    let workers: Vec<usize> = stored.iter().map(|r| r.workers).collect();
    if let (Some(lo), Some(hi)) = (workers.iter().min(), workers.iter().max()) {
        let _ = writeln!(s, "- Workers per job: {lo}..{hi} (one job at a time)");
    }
    let _ = writeln!(
        s,
        "- This invocation took {:.0} s of wall time\n",
        meta.session_wall_s
    );
    s
}

fn section_rule(ctx: &Ctx) -> String {
    let mut s = String::from("## The competitive individual\n\n");
    let text = ctx
        .cat
        .thesis_str("competitive_rule")
        .or_else(|| ctx.cat.thesis_str("competitive_individual"));
    let line = ctx
        .cat
        .thesis
        .get("competitive_rule_line")
        .or_else(|| ctx.cat.thesis.get("competitive_line"))
        .map(|v| v.to_string());
    match text {
        Some(t) => {
            let _ = writeln!(
                s,
                "The thesis (catalogue `[thesis]`{}): \"{}\"\n",
                line.map(|l| format!(", thesis line {l}"))
                    .unwrap_or_default(),
                t.trim()
            );
        }
        None => s.push_str(
            "The catalogue's `[thesis]` table states no competitive-individual rule.\n\n",
        ),
    }
    if ctx
        .cat
        .thesis
        .get("competitive_rule_stated")
        .and_then(|v| v.as_bool())
        == Some(false)
    {
        s.push_str(
            "The thesis never states how that individual was chosen (catalogue: \
             `competitive_rule_stated = false`), so the rule below is ours, chosen to match what its \
             tables show (individuals that reach the target state with the fewest constraint \
             violations).\n\n",
        );
    }
    if let Some(f) = ctx.cat.thesis_str("feasible_rule") {
        let line = ctx
            .cat
            .thesis
            .get("feasible_rule_line")
            .map(|v| format!(" (thesis line {v})"))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "The thesis's feasibility guideline{line}: \"{}\"\n",
            f.trim()
        );
    }
    let _ = writeln!(s, "Applied here to every run: {OUR_RULE}\n");
    let _ = writeln!(
        s,
        "A run is counted **good** when its competitive individual has f[1] < {F1_TOL} and \
         f[2] < {GOOD_F2} (the thesis's \"energy-state objectives close to zero and constraint \
         objectives below 0.05\", section 7.3).\n"
    );
    s
}

/// Which f-columns a group's table shows.
fn f_columns(group: &str, cases: &[&Case]) -> Vec<&'static str> {
    let mut cols = vec!["f1", "f2"];
    let wants = |k: &str| {
        cases
            .iter()
            .any(|c| c.thesis.contains_key(k) || c.thesis.contains_key(&format!("{k}_approx")))
    };
    if group.contains("constraint") || wants("f3") {
        cols.push("f3");
    }
    if wants("f4") || group.contains("approach") || group.contains("phase") {
        cols.push("f4");
    }
    if wants("f5") {
        cols.push("f5");
    }
    cols
}

fn section_group_tables(ctx: &mut Ctx) -> String {
    let mut s = String::from(
        "## Objective values per case and seed (layout of Table 7.3)\n\n\
         Our competitive individual's evaluation objectives beside the thesis's (\"th.\"); \
         wall time of our job against the thesis's CPU time per run. \"gen\" is the number of \
         generations we ran (the thesis: 500 unless the case says otherwise); \"dim x / D\" the length \
         of our decision vector / the thesis's count (nodes x parameters, fixed first node \
         included); \"≈\" marks thesis values read off a figure.\n\n",
    );
    let mut groups: Vec<String> = Vec::new();
    for c in &ctx.cat.cases {
        let g = group_of(c);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    for g in groups {
        let cases: Vec<&Case> = ctx.cat.cases.iter().filter(|c| group_of(c) == g).collect();
        if cases.iter().all(|c| ctx.runs(&c.id).is_empty()) {
            let _ = writeln!(
                s,
                "### {g}\n\nNot run yet ({} cases: {}).\n",
                cases.len(),
                cases
                    .iter()
                    .map(|c| c.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            continue;
        }
        let cols = f_columns(&g, &cases);
        let _ = writeln!(s, "### {g}\n");
        let mut hdr: Vec<String> = vec![
            "case".into(),
            "seed".into(),
            "gen".into(),
            "dim x / D".into(),
        ];
        for c in &cols {
            hdr.push(format!("f[{}]", &c[1..]));
            hdr.push(format!("f[{}] th.", &c[1..]));
        }
        hdr.extend(
            [
                "feasible share",
                "no-flight share",
                "good",
                "wall [s]",
                "th. CPU [s]",
            ]
            .map(String::from),
        );
        let h: Vec<&str> = hdr.iter().map(String::as_str).collect();
        s.push_str(&header(&h));
        for case in &cases {
            let runs = ctx.runs(&case.id);
            if runs.is_empty() {
                let mut cells = vec![case.id.clone(), "–".into(), "not run yet".into()];
                cells.resize(hdr.len(), String::new());
                s.push_str(&row(&cells));
                continue;
            }
            for r in runs {
                let mut cells = vec![
                    case.id.clone(),
                    r.seed_label(),
                    r.run.generations.to_string(),
                    format!("{} / {}", r.dim, r.thesis_dim),
                ];
                for c in &cols {
                    cells.push(fval(r.comp_raw(c)));
                    cells.push(thesis_f_cell(case, c, r.seed_no));
                }
                cells.push(format!("{:.0} %", 100.0 * r.feasible_share()));
                cells.push(format!("{:.0} %", 100.0 * r.no_flight_share()));
                cells.push(if r.good() { "yes" } else { "no" }.into());
                cells.push(num(r.run.wall_time_s, 1));
                cells.push(thesis_cpu_s(case, r.seed_no).map_or("–".into(), |v| num(v, 0)));
                s.push_str(&row(&cells));
            }
        }
        s.push('\n');
        s.push_str(&thesis_statements(ctx, &cases, &cols));
        // Objective-space figures per case (seeds as series).
        let mut links = Vec::new();
        for case in &cases {
            if let Some(p) = objective_figure(ctx, case) {
                links.push(format!(
                    "![{} final populations]({})",
                    case.id,
                    ctx.link(&p)
                ));
            }
        }
        if !links.is_empty() {
            let _ = writeln!(
                s,
                "Final populations in the objective space of each run (one colour per seed; black \
                 rings: the non-dominated set of all seeds), like thesis figures 7.4-7.8, 7.13-7.14 \
                 and 7.25:\n"
            );
            for l in links {
                let _ = writeln!(s, "{l}\n");
            }
        }
    }
    s
}

/// Thesis keys that a table of the report already shows beside ours: the final-state rows of
/// the phase tables and the CPU time (the f-columns are added per table).
const THESIS_KEYS_IN_TABLES: [&str; 22] = [
    "m_kg",
    "m_f_kg",
    "mass_kg",
    "v_m_s",
    "v_f_m_s",
    "vel_m_s",
    "h_m",
    "h_f_m",
    "alt_m",
    "gamma_deg",
    "gamma_f_deg",
    "alpha_deg",
    "alpha_f_deg",
    "phi",
    "phi_f",
    "fuel_kg",
    "used_fuel_kg",
    "t_s",
    "t_f_s",
    "time_s",
    "cpu_time_s",
    "cpu_s",
];

/// The thesis's statements on a group's cases that no table column shows (catalogue
/// `[case.thesis]` keys with their `[case.thesis_lines]` quotes: seeds that converged, whether
/// feasible solutions were found, fuel savings...), each beside what our runs of the case give:
/// per seed the competitive f-values of the table, the feasible and no-flight shares and the
/// good-run verdict. Empty when no case of the group has such a statement.
fn thesis_statements(ctx: &Ctx, cases: &[&Case], cols: &[&str]) -> String {
    let shown = |k: &str| {
        THESIS_KEYS_IN_TABLES.contains(&k)
            || cols
                .iter()
                .any(|c| k == *c || k.strip_suffix("_approx") == Some(*c))
    };
    let mut items = Vec::new();
    for case in cases {
        let lines = case.extra.get("thesis_lines").and_then(|v| v.as_table());
        let said: Vec<String> = case
            .thesis
            .iter()
            .filter(|(k, _)| !shown(k))
            .map(|(k, v)| {
                let quote = lines
                    .and_then(|l| l.get(k))
                    .and_then(|q| q.as_str())
                    .map(|q| format!(" ({})", q.trim()))
                    .unwrap_or_default();
                format!("`{k}` = {v}{quote}")
            })
            .collect();
        if said.is_empty() {
            continue;
        }
        let runs = ctx.runs(&case.id);
        let ours = if runs.is_empty() {
            "not run yet".to_string()
        } else {
            runs.iter()
                .map(|r| {
                    let f: Vec<String> = cols
                        .iter()
                        .map(|c| format!("f[{}] {}", &c[1..], fval(r.comp_raw(c))))
                        .collect();
                    format!(
                        "seed {}: {}, feasible share {:.0} %, no-flight share {:.0} %, good {}",
                        r.seed_label(),
                        f.join(", "),
                        100.0 * r.feasible_share(),
                        100.0 * r.no_flight_share(),
                        if r.good() { "yes" } else { "no" }
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        items.push(format!(
            "- **{}**: the thesis: {}. Ours: {ours}.",
            case.id,
            said.join("; ")
        ));
    }
    if items.is_empty() {
        return String::new();
    }
    format!(
        "The thesis's statements on these cases that the table does not show (catalogue \
         `[case.thesis]`, with the thesis's words), beside our runs (competitive individual, \
         \"good\" as above):\n\n{}\n\n",
        items.join("\n")
    )
}

/// The thesis's f-value of a case and seed: the exact key (Table 7.3), else `<key>_approx`
/// (read off a figure, shown with "≈"), else "–".
pub fn thesis_f_cell(case: &Case, key: &str, seed_no: usize) -> String {
    if let Some(v) = thesis_value(case, key, seed_no) {
        return fval(v);
    }
    match thesis_value(case, &format!("{key}_approx"), seed_no) {
        Some(v) => format!("≈{}", fval(v)),
        None => "–".into(),
    }
}

/// Thesis CPU time of a run, s: `cpu_time_s` per seed, else the case's `thesis_cpu_time_h`.
pub fn thesis_cpu_s(case: &Case, seed_no: usize) -> Option<f64> {
    thesis_any(case, &["cpu_time_s", "cpu_s"], seed_no)
        .or(case.thesis_cpu_time_h.map(|h| h * 3600.0))
}

/// Objective scatter of a case's runs (final-stage objectives; seeds as series).
fn objective_figure(ctx: &mut Ctx, case: &Case) -> Option<PathBuf> {
    let runs = ctx.runs(&case.id);
    let first = runs.first()?;
    let names = first.run.objectives.clone();
    if !(2..=ascent_plots::MAX_OBJECTIVES).contains(&names.len()) {
        return None;
    }
    let mut series = Vec::new();
    let mut all = Vec::new();
    for r in runs {
        if r.run.objectives != names {
            continue;
        }
        let pts: Vec<Vec<f64>> = r
            .run
            .individuals
            .iter()
            .map(|i| i.f.clone())
            .filter(|f| f.len() == names.len() && f.iter().all(|v| v.is_finite()))
            .collect();
        all.extend(pts.iter().cloned());
        series.push((r.label(), pts));
    }
    let front = ascent_moo::algo::pareto::non_dominated_points(&all);
    let p = ctx
        .fig_dir()
        .join(format!("{}-objectives.svg", file_stem(&case.id)));
    match ascent_plots::objective_scatter(
        &p,
        &format!("{}: final populations ({})", case.id, case.source),
        &names,
        &series,
        Some(&front),
        Format::Svg,
    ) {
        Ok(()) => {
            ctx.figures.push(p.clone());
            Some(p)
        }
        Err(e) => {
            ctx.warnings
                .push(format!("{}: objective figure: {e}", case.id));
            None
        }
    }
}

pub fn file_stem(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Keeps at most `n` samples (evenly spaced, first and last kept) for compact figures.
pub fn thin(samples: &[Sample], n: usize) -> Vec<Sample> {
    if samples.len() <= n || n < 2 {
        return samples.to_vec();
    }
    let step = (samples.len() - 1) as f64 / (n - 1) as f64;
    (0..n)
        .map(|k| samples[((k as f64 * step).round() as usize).min(samples.len() - 1)])
        .collect()
}

/// Trajectory figures of a case's competitive individuals (every seed overlaid; controls of
/// the best seed with its nodes). Returns the files.
pub fn trajectory_figures(
    out_dir: &Path,
    case: &Case,
    runs: &[RunView],
    best: usize,
) -> Result<Vec<PathBuf>> {
    let stem = file_stem(&case.id);
    let mut files = Vec::new();
    let flown: Vec<(&RunView, &Flight)> = runs
        .iter()
        .filter_map(|r| r.flight.as_ref().map(|f| (r, f)))
        .collect();
    let Some(first) = flown.first() else {
        return Ok(files);
    };
    let Some(problem) = first.0.problem.as_ref() else {
        return Ok(files);
    };
    let lim = problem.config().constraints;
    let samples: Vec<(String, Vec<Sample>)> = flown
        .iter()
        .map(|(r, f)| {
            let s: Vec<Sample> = f.samples().filter(|s| s.is_finite()).cloned().collect();
            (r.label(), thin(&s, 400))
        })
        .collect();
    let p = out_dir.join(format!("{stem}-altitude-velocity.svg"));
    let hv: Vec<(String, Vec<(f64, f64)>)> = samples
        .iter()
        .map(|(l, s)| (l.clone(), s.iter().map(|x| (x.vel_m_s, x.alt_m)).collect()))
        .collect();
    ascent_plots::altitude_velocity(
        &p,
        &format!(
            "{}: altitude against velocity of the competitive individuals",
            case.id
        ),
        &hv,
        lim.q_max_pa,
        lim.qdot_max_w_m2,
        Format::Svg,
    )?;
    files.push(p);
    let p = out_dir.join(format!("{stem}-time-histories.svg"));
    let th: Vec<(String, &[Sample])> = samples
        .iter()
        .map(|(l, s)| (l.clone(), s.as_slice()))
        .collect();
    ascent_plots::time_histories(
        &p,
        &format!("{}: time histories of the competitive individuals", case.id),
        &th,
        Format::Svg,
    )?;
    files.push(p);
    if let Some(r) = runs.get(best) {
        if let (Some(problem), Some(flight), Some(ind)) = (&r.problem, &r.flight, r.comp_ind()) {
            let curves = ascent_plots::legs::control_curves(problem, flight, Some(&ind.x), 400);
            let p = out_dir.join(format!("{stem}-controls-energy.svg"));
            ascent_plots::controls_vs_energy(
                &p,
                &format!(
                    "{}: controls against E_hat, {} ({})",
                    case.id,
                    r.label(),
                    phase_name(problem.phase())
                ),
                &curves,
                Format::Svg,
            )?;
            files.push(p);
        }
    }
    Ok(files)
}

/// Index (into `runs`) of the run whose competitive individual used the least fuel among the
/// good/feasible ones (else the lowest f[1] + f[2]).
pub fn best_run(runs: &[RunView]) -> Option<usize> {
    let key = |r: &RunView| {
        let f1 = fin(r.comp_raw("f1"));
        let f2 = fin(r.comp_raw("f2"));
        let ok = r.comp_ind().is_some_and(|i| i.feasible) || r.good();
        let fuel = r.fin.map_or(f64::INFINITY, |f| fin(f.fuel_kg));
        (if ok { 0 } else { 1 }, if ok { fuel } else { f1 + f2 })
    };
    (0..runs.len()).min_by(|&a, &b| {
        let (ka, kb) = (key(&runs[a]), key(&runs[b]));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    })
}

/// Cases shown with the final-state tables and trajectory figures: every case whose group
/// names a flight phase, plus the thesis's trajectory case (TVC-S2) when run.
fn phase_cases(cat: &Catalogue) -> Vec<&Case> {
    cat.cases
        .iter()
        .filter(|c| {
            let g = c.group.to_ascii_lowercase();
            g.contains("phase")
                || g.contains("take-off")
                || g.contains("pull-up")
                || g.contains("mission")
        })
        .collect()
}

fn section_phase_tables(ctx: &mut Ctx) -> String {
    let mut s = String::from(
        "## Flight phases: final states (layout of Tables 7.13, 7.15 and 7.17)\n\n\
         The competitive individual of each run re-flown by the simulator (`AscentProblem::fly`); \
         \"th.\" the thesis's value. Fuel is the mass used in the phase.\n\n",
    );
    let cases = phase_cases(ctx.cat);
    if cases.is_empty() {
        s.push_str("The catalogue names no flight-phase cases.\n\n");
        return s;
    }
    type Get = fn(&FinalState) -> f64;
    let rows: [(&str, &[&str], Get, usize); 9] = [
        ("m [kg]", &["m_kg", "m_f_kg", "mass_kg"], |f| f.m_kg, 0),
        ("V [m/s]", &["v_m_s", "v_f_m_s", "vel_m_s"], |f| f.v_m_s, 1),
        ("h [m]", &["h_m", "h_f_m", "alt_m"], |f| f.h_m, 1),
        ("γ [deg]", &["gamma_deg", "gamma_f_deg"], |f| f.gamma_deg, 2),
        ("α [deg]", &["alpha_deg", "alpha_f_deg"], |f| f.alpha_deg, 2),
        ("φ [-]", &["phi", "phi_f"], |f| f.phi, 2),
        (
            "used fuel mass [kg]",
            &["fuel_kg", "used_fuel_kg"],
            |f| f.fuel_kg,
            0,
        ),
        ("flight time [s]", &["t_s", "t_f_s", "time_s"], |f| f.t_s, 0),
        (
            "lift-off speed [m/s]",
            &["lift_off_m_s", "liftoff_m_s"],
            |f| f.lift_off_m_s.unwrap_or(f64::NAN),
            1,
        ),
    ];
    for case in cases {
        let _ = writeln!(s, "### {} ({})\n", case.id, case.source);
        if let Some(d) = case.extra.get("deviations").and_then(|v| v.as_str()) {
            let _ = writeln!(s, "Catalogue note: {d}\n");
        }
        let runs = ctx.runs(&case.id);
        if runs.is_empty() {
            s.push_str("Not run yet.\n\n");
            continue;
        }
        let mut hdr = vec!["".to_string()];
        for r in runs {
            let sn = r.seed_label();
            hdr.push(format!("seed {sn}"));
            hdr.push(format!("seed {sn} th."));
        }
        let h: Vec<&str> = hdr.iter().map(String::as_str).collect();
        s.push_str(&header(&h));
        for (label, keys, get, d) in rows {
            let any_ours = runs
                .iter()
                .any(|r| r.fin.as_ref().map(get).is_some_and(f64::is_finite));
            let any_th = runs
                .iter()
                .any(|r| thesis_any(case, keys, r.seed_no).is_some());
            if !any_ours && !any_th {
                continue;
            }
            let mut cells = vec![label.to_string()];
            for r in runs {
                cells.push(r.fin.map_or("–".into(), |f| num(get(&f), d)));
                cells.push(opt(thesis_any(case, keys, r.seed_no), d));
            }
            s.push_str(&row(&cells));
        }
        let mut cells = vec!["f[1] / f[2]".to_string()];
        for r in runs {
            cells.push(format!(
                "{} / {}",
                fval(r.comp_raw("f1")),
                fval(r.comp_raw("f2"))
            ));
            cells.push(String::new());
        }
        s.push_str(&row(&cells));
        let mut cells = vec!["max q [kPa] / Qdot [kW/m²] / n_a [g]".to_string()];
        for r in runs {
            cells.push(r.fin.map_or("–".into(), |f| {
                format!(
                    "{} / {} / {}",
                    num(f.max_q_pa / 1e3, 1),
                    num(f.max_qdot_w_m2 / 1e3, 0),
                    num(f.max_n_a_g, 2)
                )
            }));
            cells.push(String::new());
        }
        s.push_str(&row(&cells));
        s.push('\n');
        if let Some(best) = best_run(runs) {
            match trajectory_figures(&ctx.fig_dir(), case, runs, best) {
                Ok(files) => {
                    let _ = writeln!(
                        s,
                        "Trajectories of the competitive individuals (like figures 7.28-7.37); the \
                         controls are those of {} with its guidance nodes:\n",
                        runs[best].label()
                    );
                    for f in &files {
                        let _ = writeln!(s, "![{}]({})\n", case.id, ctx.link(f));
                    }
                    ctx.figures.extend(files);
                }
                Err(e) => ctx
                    .warnings
                    .push(format!("{}: trajectory figures: {e:#}", case.id)),
            }
        }
    }
    s
}

/// Whether the copy `r` (a run with `shared_from`) is still the stored run of its source case
/// for the same seed (the same computation: finish time and wall time). Once the source has
/// been rerun with another spec (CL-gamma turned continuous, while CL-gamma-hold kept the
/// hold-mode computation it shared), the copy is the only record of its computation and
/// shows its own wall time. False for a run that is no copy.
fn copy_of_stored_source<'r>(r: &StoredRun, all: impl IntoIterator<Item = &'r StoredRun>) -> bool {
    let Some(from) = &r.shared_from else {
        return false;
    };
    all.into_iter().any(|o| {
        &o.case == from
            && o.shared_from.is_none()
            && o.seed == r.seed
            && o.finished_unix_s == r.finished_unix_s
            && o.wall_time_s.to_bits() == r.wall_time_s.to_bits()
    })
}

fn section_times(ctx: &Ctx) -> String {
    let mut s = String::from("## Wall time per job against the thesis's CPU time\n\n");
    let all: Vec<&RunView> = ctx.views.values().flatten().collect();
    if all.is_empty() {
        s.push_str("Not run yet.\n\n");
        return s;
    }
    s.push_str(&header(&[
        "case",
        "seed",
        "generations",
        "population",
        "islands",
        "evaluations",
        "wall [s]",
        "load start / end",
        "wall per 500 gen [s]",
        "thesis CPU [s]",
        "thesis / ours (per 500 gen)",
    ]));
    for r in &all {
        let case = ctx.cat.case(&r.run.case);
        let pop: u32 = r
            .run
            .spec
            .archipelago
            .islands
            .iter()
            .map(|i| i.population)
            .sum();
        let per500 = if r.run.generations > 0 {
            r.run.wall_time_s * 500.0 / f64::from(r.run.generations)
        } else {
            f64::NAN
        };
        let th = case.and_then(|c| thesis_cpu_s(c, r.seed_no));
        let source_is_same_job = copy_of_stored_source(r.run, all.iter().map(|o| o.run));
        let (wall, per500, ratio) = match &r.run.shared_from {
            // The wall time is that of the case that ran the computation.
            Some(from) if source_is_same_job => (format!("run of {from}"), "–".into(), "–".into()),
            _ => (
                format!(
                    "{}{}{}",
                    num(r.run.wall_time_s, 1),
                    if r.run.shared_machine() {
                        " (busy machine)"
                    } else {
                        ""
                    },
                    match &r.run.shared_from {
                        Some(from) => format!(" (run by {from} with this spec)"),
                        None => String::new(),
                    }
                ),
                num(per500, 0),
                th.map_or("–".into(), |t| format!("{:.0}x", t / per500)),
            ),
        };
        s.push_str(&row(&[
            r.run.case.clone(),
            r.seed_no.to_string(),
            r.run.generations.to_string(),
            pop.to_string(),
            r.run.spec.archipelago.islands.len().to_string(),
            r.run.evaluations.to_string(),
            wall,
            match (&r.run.shared_from, r.run.load_start, r.run.load_end) {
                (None, Some(a), Some(b)) => format!("{a:.2} / {b:.2}"),
                _ => "–".into(),
            },
            per500,
            opt(th, 0),
            ratio,
        ]));
    }
    s.push('\n');
    s.push_str(
        "\"wall per 500 gen\" scales a shortened run linearly to the thesis's 500 generations \
         (trajectory lengths change as the population converges, so it is an estimate; only \
         runs of 500 generations measure it). \"run of X\": the case submits the same computation \
         as case X (the same job spec but for its name), so X's run is stored for both; \
         \"run by X with this spec\": X ran this computation, and X's stored run has since been \
         computed with another spec. \
         \"busy machine\": the 1-minute load at the start or end of the job exceeded its workers + 0.5 \
         (other work shared the cores), so the wall time measures that load too; such runs are \
         left out of the standard-run timing check.\n\n",
    );
    s
}

fn section_missing(ctx: &Ctx, meta: &ReportMeta) -> String {
    let mut s = String::from("## Missing runs\n\n");
    let mut missing = Vec::new();
    for (case, seed, _) in &meta.planned {
        if !ctx.runs(case).iter().any(|r| r.run.seed == *seed) {
            missing.push(format!("{case} seed {seed}"));
        }
    }
    let not_run: Vec<&str> = ctx
        .cat
        .cases
        .iter()
        .filter(|c| ctx.runs(&c.id).is_empty())
        .map(|c| c.id.as_str())
        .collect();
    if missing.is_empty() {
        s.push_str("Every job of this invocation's selection has a stored result.\n\n");
    } else {
        let _ = writeln!(
            s,
            "Selected but without a stored result ({}): {}.\n",
            missing.len(),
            missing.join(", ")
        );
    }
    if !not_run.is_empty() {
        let _ = writeln!(
            s,
            "Catalogue cases with no stored run at all ({} of {}): {}. Run them with \
             `ascent reproduce --case ID --out DIR` or `--set NAME` with one of their sets \
             (resumable: stored jobs are skipped).\n",
            not_run.len(),
            ctx.cat.cases.len(),
            not_run.join(", ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue::THESIS_SEEDS;
    use crate::plan::plan_job;
    use crate::store::{write_stored, StoredIndividual, StoredRun, KEPT_RAW};
    use crate::testutil::{catalogue_in, TempDir};
    use ascent_shared::ascent::AscentProblem;
    use ascent_shared::objectives::RAW_NAMES;
    use ascent_shared::Problem;

    fn hand_run(inds: &[(bool, f64, f64, f64)]) -> StoredRun {
        // (feasible, f1, f2, f4)
        let cat_dir = TempDir::new("hand");
        let cat = catalogue_in(
            &cat_dir.0,
            &[("X", "x.toml", "g", crate::testutil::ACC_JOB)],
        );
        let job = plan_job(&cat, cat.case("X").unwrap(), 1, false).unwrap();
        let r = ascent_proto::pb::JobResult {
            state: ascent_proto::pb::JobState::Succeeded as i32,
            raw_names: vec!["f1".into(), "f2".into(), "f4".into()],
            populations: vec![ascent_proto::pb::IslandPopulation {
                individuals: inds
                    .iter()
                    .map(|&(feasible, f1, f2, f4)| ascent_proto::pb::Individual {
                        x: vec![],
                        f: vec![f1, f2],
                        raw: vec![f1, f2, f4],
                        feasible,
                        island: 0,
                    })
                    .collect(),
                ..Default::default()
            }],
            ..Default::default()
        };
        StoredRun::from_result(&job, &r)
    }

    /// The rule on hand-made populations: a feasible individual wins with the lowest f[4];
    /// without one, the lowest f[2] among f[1] <= 1e-3; without those, the lowest f[1] + f[2];
    /// non-finite values rank last.
    #[test]
    fn competitive_rule_on_hand_made_population() {
        let r = hand_run(&[
            (false, 0.0, 0.0, 0.10),
            (true, 0.0, 0.0, 0.45),
            (true, -1e-4, 0.0, 0.44),
            (false, 0.5, 0.0, 0.01),
        ]);
        assert_eq!(competitive_index(&r), Some(2));
        let r = hand_run(&[
            (false, 0.002, 0.001, 0.1),
            (false, 0.0009, 0.20, 0.1),
            (false, -0.0001, 0.02, 0.5),
            (false, 0.0005, 0.02, 0.4),
            (false, f64::NAN, 0.0, 0.0),
        ]);
        assert_eq!(competitive_index(&r), Some(3));
        assert!(!is_good(&r, &r.individuals[1]));
        assert!(is_good(&r, &r.individuals[3]));
        let r = hand_run(&[
            (false, 0.3, 0.3, 0.1),
            (false, 0.01, 0.5, 0.1),
            (false, 0.2, 0.2, 0.1),
            (false, f64::INFINITY, 0.0, 0.0),
        ]);
        assert_eq!(competitive_index(&r), Some(2));
        assert_eq!(competitive_index(&hand_run(&[])), None);
    }

    /// The checks count a shared computation once: Thr-S3 and Thr-S4 fly the same file, so
    /// Thr-S4's stored copy of Thr-S3's run must not count as a second Thr run.
    #[test]
    fn checks_count_a_shared_run_once() {
        let t = TempDir::new("share-checks");
        let acc = crate::testutil::ACC_JOB;
        let cat = catalogue_in(
            &t.0,
            &[
                ("Thr-S3", "thr-s3.toml", "control-parameters", acc),
                ("Thr-S4", "thr-s3.toml", "control-parameters", acc),
                ("TVC-S1", "tvc-s1.toml", "control-parameters", acc),
            ],
        );
        // (feasible, f1, f2, f4): one good individual (f1 < 1e-3, f2 < 0.05).
        let with_case = |case: &str, f2: f64| {
            let mut r = hand_run(&[(false, 0.0, f2, 0.1)]);
            r.case = case.into();
            r.seed = THESIS_SEEDS[0];
            r
        };
        let thr3 = with_case("Thr-S3", 0.01);
        let job4 = plan_job(&cat, cat.case("Thr-S4").unwrap(), THESIS_SEEDS[0], false).unwrap();
        let thr4 = thr3.shared_as(&job4);
        assert_eq!(thr4.shared_from.as_deref(), Some("Thr-S3"));
        let tvc = with_case("TVC-S1", 0.5);
        let mut views: BTreeMap<String, Vec<RunView>> = BTreeMap::new();
        for r in [&thr3, &thr4, &tvc] {
            views
                .entry(r.case.clone())
                .or_default()
                .push(RunView::new(r));
        }
        let v = Views {
            cat: &cat,
            views: &views,
        };
        let c = checks::check_tvc(&v);
        assert!(
            c.detail.contains("Thr-S1..S4: 1/1 good runs"),
            "the shared run is counted twice: {}",
            c.detail
        );
        assert!(
            c.detail.contains("TVC-S1..S3: 0/1 good runs"),
            "{}",
            c.detail
        );
    }

    /// A stored copy is "run of X" while X's stored run is the computation it copied, and shows
    /// its own wall time once X has been rerun (the CL-gamma-hold label defect of issue #23).
    #[test]
    fn a_copy_is_a_run_of_its_source_until_the_source_is_rerun() {
        let t = TempDir::new("share-wall");
        let acc = crate::testutil::ACC_JOB;
        let cat = catalogue_in(
            &t.0,
            &[
                ("Thr-S3", "thr-s3.toml", "control-parameters", acc),
                ("Thr-S4", "thr-s3.toml", "control-parameters", acc),
            ],
        );
        let mut thr3 = hand_run(&[(false, 0.0, 0.01, 0.1)]);
        thr3.case = "Thr-S3".into();
        thr3.seed = THESIS_SEEDS[0];
        thr3.wall_time_s = 957.5;
        let job4 = plan_job(&cat, cat.case("Thr-S4").unwrap(), THESIS_SEEDS[0], false).unwrap();
        let thr4 = thr3.shared_as(&job4);
        assert!(copy_of_stored_source(&thr4, [&thr3, &thr4]));
        assert!(!copy_of_stored_source(&thr3, [&thr3, &thr4]), "not a copy");
        // Another seed of the source is not the copied computation.
        let mut other_seed = thr3.clone();
        other_seed.seed = THESIS_SEEDS[1];
        assert!(!copy_of_stored_source(&thr4, [&other_seed, &thr4]));
        // The source rerun (another spec, another finish and wall time).
        let mut rerun = thr3.clone();
        rerun.wall_time_s = 2551.9;
        rerun.finished_unix_s += 3600;
        assert!(!copy_of_stored_source(&thr4, [&rerun, &thr4]));
    }

    /// The optimiser comparison uses only the runs (problem and seed) that every method has:
    /// a method with more seeds stored is not scored on them, and a one-run spread is "–".
    #[test]
    fn optimiser_check_compares_the_runs_every_method_has() {
        let t = TempDir::new("opt-checks");
        let acc = crate::testutil::ACC_JOB;
        let algs = ["moead", "nsga2", "nsga2-tabu", "nsga2-tabu-reintro"];
        let cat = catalogue_in(&t.0, &algs.map(|a| (a, "opt.toml", "optimisers", acc)));
        // (algorithm, seed number, competitive f2): f2 < 0.05 is good.
        let make = |runs: &[(&str, usize, f64)]| -> Vec<StoredRun> {
            runs.iter()
                .map(|&(alg, seed_no, f2)| {
                    let mut r = hand_run(&[(false, 0.0, f2, 0.1)]);
                    r.case = alg.into();
                    r.seed = THESIS_SEEDS[seed_no - 1];
                    r.spec.archipelago.islands[0].algorithm = alg.into();
                    r
                })
                .collect()
        };
        let check = |stored: &[StoredRun]| {
            let mut views: BTreeMap<String, Vec<RunView>> = BTreeMap::new();
            for r in stored {
                views
                    .entry(r.case.clone())
                    .or_default()
                    .push(RunView::new(r));
            }
            checks::check_moead_consistent(&Views {
                cat: &cat,
                views: &views,
            })
        };
        // MOEA/D has seeds 1 and 2 (bad on seed 2), the others seed 1 only: compared on seed 1.
        let stored = make(&[
            ("moead", 1, 0.01),
            ("moead", 2, 0.5),
            ("nsga2", 1, 0.5),
            ("nsga2-tabu", 1, 0.5),
            ("nsga2-tabu-reintro", 1, 0.5),
        ]);
        let c = check(&stored);
        assert_eq!(c.verdict, checks::Verdict::Partial, "{}", c.detail);
        assert!(c.detail.contains("on the 1 runs"), "{}", c.detail);
        assert!(
            c.detail.contains("moead 1/1 good, spread – (one run)"),
            "{}",
            c.detail
        );
        assert!(c.detail.contains("all stored runs"), "{}", c.detail);
        assert!(c.detail.contains("moead 1/2, nsga2 0/1"), "{}", c.detail);
        // Every method on seeds 1 and 2: MOEA/D good twice, NSGA-II good twice with a larger
        // spread, the others once. MOEA/D wins on the spread.
        let stored = make(&[
            ("moead", 1, 0.01),
            ("moead", 2, 0.02),
            ("nsga2", 1, 0.001),
            ("nsga2", 2, 0.04),
            ("nsga2-tabu", 1, 0.01),
            ("nsga2-tabu", 2, 0.5),
            ("nsga2-tabu-reintro", 1, 0.5),
            ("nsga2-tabu-reintro", 2, 0.01),
        ]);
        let c = check(&stored);
        assert_eq!(c.verdict, checks::Verdict::Confirmed, "{}", c.detail);
        assert!(c.detail.contains("on the 2 runs"), "{}", c.detail);
        assert!(!c.detail.contains("all stored runs"), "{}", c.detail);
        // The same with NSGA-II's spread the smaller: refuted.
        let mut stored = stored;
        stored[3] = make(&[("nsga2", 2, 0.008)]).remove(0);
        let c = check(&stored);
        assert_eq!(c.verdict, checks::Verdict::Refuted, "{}", c.detail);
        assert!(c.detail.contains("smallest spread: nsga2."), "{}", c.detail);
    }

    /// A stored run made by evaluating `n` decision vectors of a job's problem (quasi-random,
    /// golden-ratio sequence within the bounds) with the simulator, as the workers do.
    fn evaluated_run(cat: &Catalogue, case: &str, seed: u64, n: usize) -> StoredRun {
        let job = plan_job(cat, cat.case(case).unwrap(), seed, true).unwrap();
        let cfg =
            ascent_problems::ascent::config(job.spec.problem.ascent.as_ref().unwrap()).unwrap();
        let p = AscentProblem::new(cfg).unwrap();
        let b = p.bounds();
        let keep: Vec<usize> = KEPT_RAW
            .iter()
            .map(|k| RAW_NAMES.iter().position(|n| n == k).unwrap())
            .collect();
        let mut u = (seed % 1000) as f64 / 1000.0;
        let individuals = (0..n)
            .map(|_| {
                let x: Vec<f64> = b
                    .lower
                    .iter()
                    .zip(&b.upper)
                    .map(|(lo, hi)| {
                        u = (u + 0.618_033_988_749_895) % 1.0;
                        lo + (hi - lo) * u
                    })
                    .collect();
                let ev = p.evaluate(&x).unwrap();
                StoredIndividual {
                    island: 0,
                    feasible: ev.feasible,
                    f: ev.objectives.clone(),
                    raw: keep.iter().map(|&i| ev.raw[i]).collect(),
                    x,
                }
            })
            .collect();
        StoredRun {
            format: crate::store::STORE_FORMAT,
            fitness_version: ascent_shared::objectives::FITNESS_VERSION,
            continuous_revision: None,
            verification: vec![],
            case: case.into(),
            seed,
            spec_hash: job.hash.clone(),
            spec: job.spec.clone(),
            job_id: "job-test".into(),
            state: "succeeded".into(),
            message: String::new(),
            wall_time_s: 12.5,
            evaluations: n as u64,
            generations: job.spec.stop.generations,
            hypervolume: 0.0,
            reference_point: vec![],
            objectives: p.objective_set().names(),
            raw_names: KEPT_RAW.iter().map(|s| s.to_string()).collect(),
            individuals,
            hypervolume_history: vec![],
            finished_unix_s: 1_800_000_000,
            load_start: Some(1.0),
            load_end: Some(1.5),
            workers: 2,
            coordinator: "local".into(),
            shared_from: None,
            shrinks: vec![],
            evaluation_history: vec![],
            final_stage_from: None,
            island_diversity: vec![],
            migration_edges: vec![],
        }
    }

    const TAKE_OFF: &str = "seed = 1\n[problem.ascent]\nphase = \"take-off\"\n\
        [[archipelago.islands]]\nalgorithm = \"moead\"\npopulation = 84\n[stop]\ngenerations = 150\n";
    const PULL_UP: &str = "seed = 1\n[problem.ascent]\nphase = \"pull-up\"\n\
        [[archipelago.islands]]\nalgorithm = \"moead\"\npopulation = 91\n[stop]\ngenerations = 150\n";

    /// The report from stored runs made by real evaluations: the table holds the competitive
    /// individual's stored f-values and the thesis's from the catalogue, the final-state table
    /// the re-flown state (which must equal the stored raw final state: `fly` and `evaluate`
    /// give the same bits), the mission's thesis arithmetic adds up the re-flown fuels, a
    /// missing case says "not run yet", and the figures exist as SVG.
    #[test]
    fn report_from_stored_runs() {
        let t = TempDir::new("report");
        let cat_dir = t.0.join("cat");
        std::fs::create_dir_all(&cat_dir).unwrap();
        let acc = crate::testutil::ACC_JOB;
        let mut cat = catalogue_in(
            &cat_dir,
            &[
                ("CH1", "ch1.toml", "constraint-handling", acc),
                ("CH2", "ch2.toml", "constraint-handling", acc),
                ("Take-off", "to.toml", "phases", TAKE_OFF),
                ("Acc-CN3.6", "acc.toml", "phases", acc),
                ("Pull-up", "pu.toml", "phases", PULL_UP),
            ],
        );
        cat.cases[0].thesis.insert(
            "f1".into(),
            toml::Value::Array(vec![toml::Value::Float(0.00962)]),
        );
        // Statements no column shows (with and without the thesis's words), and a final-state
        // value that the phase table shows.
        cat.cases[0].thesis.insert(
            "converged_seeds".into(),
            toml::Value::Array(vec![toml::Value::Integer(1)]),
        );
        let mut lines = toml::Table::new();
        lines.insert(
            "converged_seeds".into(),
            toml::Value::String("line 1: seed 1 converged".into()),
        );
        cat.cases[0]
            .extra
            .insert("thesis_lines".into(), toml::Value::Table(lines));
        cat.cases[1]
            .thesis
            .insert("feasible_found".into(), toml::Value::Integer(0));
        cat.cases[2]
            .thesis
            .insert("h_f_m".into(), toml::Value::Float(361.7));
        let out = t.0.join("out");
        let mut runs = Vec::new();
        for (case, n) in [
            ("CH1", 6),
            ("Take-off", 6),
            ("Acc-CN3.6", 6),
            ("Pull-up", 6),
        ] {
            let r = evaluated_run(&cat, case, THESIS_SEEDS[0], n);
            write_stored(&out, &r).unwrap();
            runs.push(r);
        }
        let meta = ReportMeta {
            command: "ascent reproduce --quick".into(),
            planned: vec![("CH2".into(), THESIS_SEEDS[0], String::new())],
            ..Default::default()
        };
        let path = write_report(&out, &cat, &meta).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        // CH1: competitive f1 as stored, beside the thesis's 0.00962.
        let ch1 = &runs[0];
        let c = competitive_index(ch1).unwrap();
        let f1 = fval(ch1.raw(&ch1.individuals[c], "f1"));
        let line = text
            .lines()
            .find(|l| l.starts_with("| CH1 | 1 |"))
            .expect("CH1 row");
        assert!(line.contains(&format!("| {f1} | 0.00962 |")), "{line}");
        assert!(text.contains("| CH2 | – | not run yet |"), "CH2 missing");
        // The thesis's statements beside ours; values a column shows are not repeated.
        assert!(
            text.contains(&format!(
                "- **CH1**: the thesis: `converged_seeds` = [1] (line 1: seed 1 converged). \
                 Ours: seed 1: f[1] {f1}, "
            )),
            "CH1 statement"
        );
        assert!(
            text.contains("- **CH2**: the thesis: `feasible_found` = 0. Ours: not run yet."),
            "CH2 statement"
        );
        assert!(!text.contains("`f1` ="), "f1 is a column");
        assert!(
            !text.contains("`h_f_m`"),
            "h_f_m is in the final-state table"
        );
        assert!(text.contains("Selected but without a stored result (1): CH2 seed 3176319168"));
        // Re-flown final states equal the stored raw final states.
        let mut fuel = 0.0;
        for r in &runs[1..] {
            let v = RunView::new(r);
            let ind = v.comp_ind().unwrap();
            let f = v.fin.unwrap();
            assert_eq!(f.m_kg, r.raw(ind, "m_f_kg"), "{}", r.case);
            assert_eq!(f.h_m, r.raw(ind, "h_f_m"), "{}", r.case);
            assert!(
                (f.fuel_kg - r.raw(ind, "fuel_kg")).abs() < 1e-6,
                "{}",
                r.case
            );
            fuel += f.fuel_kg;
        }
        let pl = 136_079.0 - fuel - 58_968.0;
        assert!(
            text.contains(&format!("**{} kg**", num(pl, 0))),
            "thesis-arithmetic payload {pl}"
        );
        assert!(
            text.contains("3. **Flown chained**") || text.contains("3. Flown chained: could not")
        );
        for f in [
            "figures/CH1-objectives.svg",
            "figures/Take-off-altitude-velocity.svg",
            "figures/Pull-up-time-histories.svg",
            "figures/Acc-CN3_6-controls-energy.svg",
        ] {
            assert!(text.contains(f), "{f} not linked");
            let svg = std::fs::read_to_string(out.join(f)).unwrap();
            assert!(
                svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
                "{f}"
            );
        }
        assert!(text.contains("**not run yet**"));
    }

    #[test]
    fn number_formats() {
        assert_eq!(num(135_506.4, 0), "135,506");
        assert_eq!(num(-388.2, 0), "-388");
        assert_eq!(num(-0.2, 0), "0");
        assert_eq!(num(f64::NAN, 1), "–");
        assert_eq!(fval(-0.00013), "-0.00013");
        assert_eq!(utc(0), "1970-01-01 00:00 UTC");
        assert_eq!(utc(1_781_222_400), "2026-06-12 00:00 UTC");
    }
}
