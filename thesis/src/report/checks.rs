//! The checks of issue 6 ("What the report must show"), each measured from the stored runs and
//! stated as confirmed / refuted / mixed with the numbers, or "not run yet".

use crate::catalogue::Case;
use crate::report::common::{
    distinct, fval, num, set_and_mode, thesis_any, RunView, Views, F1_TOL, GOOD_F2,
};
use std::fmt::Write as _;

/// Outcome of one check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Confirmed,
    Refuted,
    Mixed,
    Partial,
    NotRun,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Confirmed => "**confirmed**",
            Verdict::Refuted => "**refuted**",
            Verdict::Mixed => "**mixed**",
            Verdict::Partial => "**partial** (not every seed run)",
            Verdict::NotRun => "**not run yet**",
        }
    }
}

/// One check's line: title, verdict, the measured numbers.
pub struct Check {
    pub title: String,
    pub verdict: Verdict,
    pub detail: String,
}

/// The middle value of `v` (the upper one of an even count), `None` when empty.
fn median(v: &[f64]) -> Option<f64> {
    let mut x = v.to_vec();
    x.sort_by(f64::total_cmp);
    x.get(x.len() / 2).copied()
}

fn mean(v: &[f64]) -> f64 {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn cases_with<'a>(v: &Views<'_, 'a>, pred: impl Fn(&Case) -> bool) -> Vec<&'a Case> {
    v.cases_where(pred)
}

fn id_lc(c: &Case) -> String {
    c.id.to_ascii_lowercase()
}

/// Runs of a set of cases, flattened, each computation once ([`distinct`]).
fn runs_of<'v, 'a>(v: &Views<'v, 'a>, cases: &[&Case]) -> Vec<&'v RunView<'a>> {
    distinct(cases.iter().flat_map(|c| v.runs(&c.id).iter()))
}

fn good_count(runs: &[&RunView]) -> (usize, usize) {
    (runs.iter().filter(|r| r.good()).count(), runs.len())
}

/// MOEA/D on CN3.6: f1 < 1e-3 and f2 < 0.05 for at least 2 of the 3 seeds.
pub fn check_cn36(v: &Views) -> Check {
    let title = "MOEA/D on CN3.6 (acceleration phase): f[1] < 1e-3 and f[2] < 0.05 for at least 2 of the 3 seeds".to_string();
    let runs = v.runs("CN3.6");
    if runs.is_empty() {
        return Check {
            title,
            verdict: Verdict::NotRun,
            detail: "case CN3.6 has no stored run".into(),
        };
    }
    let mut parts = Vec::new();
    let mut good = 0;
    for r in runs {
        let best_pair = r
            .run
            .individuals
            .iter()
            .filter(|i| crate::report::common::is_good(r.run, i))
            .count();
        if r.good() {
            good += 1;
        }
        parts.push(format!(
            "{} ({} gen): f[1] = {}, f[2] = {} ({} of {} individuals meet both)",
            r.label(),
            r.run.generations,
            fval(r.comp_raw("f1")),
            fval(r.comp_raw("f2")),
            best_pair,
            r.run.individuals.len()
        ));
    }
    let n = runs.len();
    let verdict = if good >= 2 {
        Verdict::Confirmed
    } else if good + 3usize.saturating_sub(n) < 2 {
        Verdict::Refuted
    } else {
        Verdict::Partial
    };
    Check {
        title,
        verdict,
        detail: format!("{good} of {n} run seeds meet it: {}.", parts.join("; ")),
    }
}

/// The no-flight penalty (section 7.2): CH2 against CH1.
pub fn check_no_flight(v: &Views) -> Check {
    let title =
        "The no-flight penalty (section 7.2): CH2 (with p_nf) against CH1 (without)".to_string();
    let (c1, c2) = (v.runs("CH1"), v.runs("CH2"));
    if c1.is_empty() || c2.is_empty() {
        return Check {
            title,
            verdict: Verdict::NotRun,
            detail: format!("stored runs: CH1 {}, CH2 {}", c1.len(), c2.len()),
        };
    }
    let nf1: Vec<f64> = c1.iter().map(|r| r.no_flight_share()).collect();
    let nf2: Vec<f64> = c2.iter().map(|r| r.no_flight_share()).collect();
    let f21: Vec<f64> = c1.iter().map(|r| r.comp_raw("f2")).collect();
    let f22: Vec<f64> = c2.iter().map(|r| r.comp_raw("f2")).collect();
    let (g1, g2) = (
        c1.iter().filter(|r| r.good()).count(),
        c2.iter().filter(|r| r.good()).count(),
    );
    let better_nf = mean(&nf2) < mean(&nf1) || (mean(&nf1) == 0.0 && mean(&nf2) == 0.0);
    let better_f2 = mean(&f22) <= mean(&f21);
    let verdict = match (better_nf, better_f2) {
        (true, true) => Verdict::Confirmed,
        (false, false) => Verdict::Refuted,
        _ => Verdict::Mixed,
    };
    let list = |x: &[f64], pct: bool| {
        x.iter()
            .map(|v| {
                if pct {
                    format!("{:.0} %", 100.0 * v)
                } else {
                    fval(*v)
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let th = |id: &str| {
        v.cat
            .case(id)
            .map(|c| {
                (1..=3)
                    .map(|k| thesis_any(c, &["f2"], k).map_or("–".into(), fval))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    };
    Check {
        title,
        verdict,
        detail: format!(
            "no-flight share of the final population (E_hat_f < 0.1 or f[1] > 0.9): CH1 {} vs CH2 {}; \
             competitive f[2]: CH1 {} vs CH2 {} (thesis CH1 {}, CH2 {}); good runs CH1 {g1}/{}, CH2 {g2}/{}. \
             Confirmed means CH2 has the lower mean no-flight share and a mean f[2] no higher than CH1's.",
            list(&nf1, true),
            list(&nf2, true),
            list(&f21, false),
            list(&f22, false),
            th("CH1"),
            th("CH2"),
            c1.len(),
            c2.len()
        ),
    }
}

/// Take-off phase against Table 7.13.
pub fn check_take_off(v: &Views) -> Check {
    let title = "Take-off phase (Table 7.13): lift-off speed, final h and γ, fuel".to_string();
    let cases = cases_with(v, |c| {
        let g = c.group.to_ascii_lowercase();
        let id = id_lc(c);
        g.contains("take-off")
            || g.contains("takeoff")
            || id.contains("take-off")
            || id.contains("takeoff")
    });
    let runs = runs_of(v, &cases);
    if runs.is_empty() {
        return Check {
            title,
            verdict: Verdict::NotRun,
            detail: "no take-off case has a stored run".into(),
        };
    }
    let mut parts = Vec::new();
    let mut gamma_reached = 0;
    for r in &runs {
        let case = v.cat.case(&r.run.case);
        let Some(f) = r.fin else {
            parts.push(format!("{}: not re-flown", r.label()));
            continue;
        };
        if (f.gamma_deg - 25.0).abs() < 0.5 {
            gamma_reached += 1;
        }
        let th = |keys: &[&str], d: usize| {
            case.and_then(|c| thesis_any(c, keys, r.seed_no))
                .map_or("–".into(), |x| num(x, d))
        };
        parts.push(format!(
            "{}: lift-off at {} m/s, final h {} m (thesis {}), γ {} deg (thesis {}), V {} m/s, fuel {} kg (thesis {})",
            r.label(),
            f.lift_off_m_s.map_or("– (airborne from the start)".into(), |x| num(x, 1)),
            num(f.h_m, 1),
            th(&["h_f_m", "h_m"], 1),
            num(f.gamma_deg, 2),
            th(&["gamma_f_deg", "gamma_deg"], 2),
            num(f.v_m_s, 1),
            num(f.fuel_kg, 0),
            th(&["fuel_kg", "used_fuel_kg"], 0),
        ));
    }
    let verdict = if gamma_reached == runs.len() {
        Verdict::Confirmed
    } else if gamma_reached == 0 {
        Verdict::Refuted
    } else {
        Verdict::Mixed
    };
    Check {
        title,
        verdict,
        detail: format!(
            "γ = 25 deg reached (within 0.5 deg) by {gamma_reached} of {} runs; MODEL.md expects it \
             out of reach with the public aerodynamic fits. {}.",
            runs.len(),
            parts.join("; ")
        ),
    }
}

/// MOEA/D is the most consistent of the four methods (section 7.5).
pub fn check_moead_consistent(v: &Views) -> Check {
    let title = "MOEA/D is the most consistent of the four methods (section 7.5)".to_string();
    let cases = cases_with(v, |c| {
        let g = c.group.to_ascii_lowercase();
        g.contains("optimi")
            || g.contains("method")
            || g.contains("algorithm")
            || c.sets
                .iter()
                .any(|s| s.to_ascii_lowercase().contains("optimi"))
    });
    let runs = runs_of(v, &cases);
    if runs.is_empty() {
        return Check {
            title,
            verdict: Verdict::NotRun,
            detail: "no optimiser-comparison case has a stored run".into(),
        };
    }
    let mut by: std::collections::BTreeMap<String, Vec<&RunView>> = Default::default();
    for r in &runs {
        let alg = r
            .run
            .spec
            .archipelago
            .islands
            .first()
            .map_or("?".to_string(), |i| i.algorithm.clone());
        by.entry(alg).or_default().push(r);
    }
    // The methods are compared on the runs they all have: the same problem and seed (before
    // every seed is run, MOEA/D has more seeds of CN3.6 than the others).
    let key = |r: &RunView| {
        (
            serde_json::to_string(&r.run.spec.problem).unwrap_or_default(),
            r.run.seed,
        )
    };
    let keys: Vec<std::collections::BTreeSet<(String, u64)>> = by
        .values()
        .map(|rs| rs.iter().map(|r| key(r)).collect())
        .collect();
    let common: std::collections::BTreeSet<(String, u64)> =
        keys.iter().skip(1).fold(keys[0].clone(), |acc, k| {
            acc.intersection(k).cloned().collect()
        });
    let balanced = keys.iter().all(|k| *k == common);
    let score = |rs: &[&RunView]| -> (usize, usize, Option<f64>) {
        let (g, n) = good_count(rs);
        let f2: Vec<f64> = rs.iter().map(|r| r.comp_raw("f2")).collect();
        let m = mean(&f2);
        let sd = (f2.len() >= 2)
            .then(|| (mean(&f2.iter().map(|x| (x - m).powi(2)).collect::<Vec<_>>())).sqrt());
        (g, n, sd)
    };
    let mut scored: Vec<(String, usize, usize, Option<f64>)> = by
        .iter()
        .map(|(k, rs)| {
            let matched: Vec<&RunView> = rs
                .iter()
                .copied()
                .filter(|r| common.contains(&key(r)))
                .collect();
            let (g, n, sd) = score(&matched);
            (k.clone(), g, n, sd)
        })
        .collect();
    // Highest share of good runs, then the smallest spread (a spread needs two runs).
    let spread_key = |s: &Option<f64>| s.unwrap_or(f64::INFINITY);
    scored.sort_by(|a, b| {
        let fa = a.1 as f64 / a.2.max(1) as f64;
        let fb = b.1 as f64 / b.2.max(1) as f64;
        fb.total_cmp(&fa)
            .then(spread_key(&a.3).total_cmp(&spread_key(&b.3)))
    });
    let top = scored.first().map(|s| s.0.clone()).unwrap_or_default();
    let moead_top = top.starts_with("moead");
    let tie = scored.len() > 1 && {
        let a = &scored[0];
        let b = &scored[1];
        a.1 * b.2 == b.1 * a.2
            && match (a.3, b.3) {
                (Some(x), Some(y)) => (x - y).abs() < 1e-12,
                _ => true,
            }
    };
    let verdict = if by.len() < 4 || !balanced || common.is_empty() {
        Verdict::Partial
    } else if moead_top && !tie {
        Verdict::Confirmed
    } else if moead_top {
        Verdict::Mixed
    } else {
        Verdict::Refuted
    };
    let all_runs = by
        .iter()
        .map(|(k, rs)| {
            let (g, n, _) = score(rs);
            format!("{k} {g}/{n}")
        })
        .collect::<Vec<_>>()
        .join(", ");
    Check {
        title,
        verdict,
        detail: format!(
            "good runs (f[1] < {F1_TOL}, f[2] < {GOOD_F2}) and the spread (standard deviation) of \
             the competitive f[2] of each method, on the {} runs (problem and seed) that all {} \
             methods have, over the cases {}: {}. Most consistent = highest share of good runs, \
             then the smallest spread: {top}.{}",
            common.len(),
            by.len(),
            cases
                .iter()
                .map(|c| c.id.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            scored
                .iter()
                .map(|(k, g, n, sd)| format!(
                    "{k} {g}/{n} good, spread {}",
                    sd.map_or("– (one run)".to_string(), fval)
                ))
                .collect::<Vec<_>>()
                .join("; "),
            if balanced {
                String::new()
            } else {
                format!(
                    " Good runs over all stored runs, not all of which every method has yet: \
                     {all_runs}."
                )
            }
        ),
    }
}

/// The optimal problem dimension is about 18 (section 7.4).
pub fn check_dimension(v: &Views) -> Check {
    let title = "The optimal problem dimension is about 18 (section 7.4)".to_string();
    let cases = cases_with(v, |c| c.group.to_ascii_lowercase().contains("node"));
    let runs = runs_of(v, &cases);
    if runs.is_empty() {
        return Check {
            title,
            verdict: Verdict::NotRun,
            detail: "no control-node case has a stored run".into(),
        };
    }
    let mut by: std::collections::BTreeMap<usize, Vec<&RunView>> = Default::default();
    for r in &runs {
        by.entry(r.thesis_dim).or_default().push(r);
    }
    let mut rows: Vec<(usize, usize, usize, f64)> = by
        .iter()
        .map(|(d, rs)| {
            let (g, n) = good_count(rs);
            let q: Vec<f64> = rs
                .iter()
                .map(|r| r.comp_raw("f1").max(0.0) + r.comp_raw("f2"))
                .collect();
            (*d, g, n, mean(&q))
        })
        .collect();
    let table = rows
        .iter()
        .map(|(d, g, n, q)| format!("dim {d}: {g}/{n} good, mean f[1]+f[2] {}", fval(*q)))
        .collect::<Vec<_>>()
        .join("; ");
    rows.sort_by(|a, b| {
        let fa = a.1 as f64 / a.2.max(1) as f64;
        let fb = b.1 as f64 / b.2.max(1) as f64;
        fb.total_cmp(&fa).then(a.3.total_cmp(&b.3))
    });
    let best = rows.first().map_or(0, |r| r.0);
    let verdict = if by.len() < 3 {
        Verdict::Partial
    } else if (15..=21).contains(&best) {
        Verdict::Confirmed
    } else {
        Verdict::Refuted
    };
    Check {
        title,
        verdict,
        detail: format!(
            "problem dimension of the control-node cases against the share of good runs \
             (then the mean competitive f[1]⁺ + f[2]): {table}. Best: dimension {best} \
             (the thesis's count: nodes x control parameters including E_hat, e.g. CN3.6 = 18, CN2.10 = 20; \
             confirmed when the best lies in 15..21)."
        ),
    }
}

fn share_line(name: &str, runs: &[&RunView]) -> String {
    let (g, n) = good_count(runs);
    let fs = mean(&runs.iter().map(|r| r.feasible_share()).collect::<Vec<_>>());
    let f2 = mean(&runs.iter().map(|r| r.comp_raw("f2")).collect::<Vec<_>>());
    format!(
        "{name}: {g}/{n} good runs, mean feasible share {:.0} %, mean competitive f[2] {}",
        100.0 * fs,
        fval(f2)
    )
}

fn compare(a: &[&RunView], b: &[&RunView]) -> Verdict {
    if a.is_empty() || b.is_empty() {
        return Verdict::NotRun;
    }
    let ga = good_count(a);
    let gb = good_count(b);
    let fa = ga.0 as f64 / ga.1 as f64;
    let fb = gb.0 as f64 / gb.1 as f64;
    let f2a = mean(&a.iter().map(|r| r.comp_raw("f2")).collect::<Vec<_>>());
    let f2b = mean(&b.iter().map(|r| r.comp_raw("f2")).collect::<Vec<_>>());
    match (
        fa > fb || (fa == fb && f2a < f2b),
        fa < fb || (fa == fb && f2a > f2b),
    ) {
        (true, _) => Verdict::Confirmed,
        (_, true) => Verdict::Refuted,
        _ => Verdict::Mixed,
    }
}

/// The check of the runs `a` against the runs `b` ([`compare`]); the detail is `not_run` when
/// either group is empty, else both groups' [`share_line`]s (under their labels) and what
/// Confirmed means: a higher share of good runs `with` (ties: lower mean f[2]).
fn group_check(
    title: String,
    (label_a, a): (&str, &[&RunView]),
    (label_b, b): (&str, &[&RunView]),
    not_run: String,
    with: &str,
) -> Check {
    let verdict = compare(a, b);
    Check {
        title,
        verdict,
        detail: if verdict == Verdict::NotRun {
            not_run
        } else {
            format!(
                "{}; {}. Confirmed means a higher share of good runs with {with} (ties: lower mean f[2]).",
                share_line(label_a, a),
                share_line(label_b, b)
            )
        },
    }
}

fn uses_law(r: &RunView) -> bool {
    set_and_mode(r.run).0.contains("law")
}

/// TVC helps feasibility (section 7.3): TVC-S1..S3 against Thr-S1..S4.
pub fn check_tvc(v: &Views) -> Check {
    let title = "TVC helps feasibility (section 7.3: TVC-S1..S3 converge more consistently than Thr-S1..S4)".to_string();
    let tvc = cases_with(v, |c| {
        let id = id_lc(c);
        (id.starts_with("tvc-s") || id.starts_with("tcv-s"))
            && !id.ends_with('4')
            && !c.group.to_ascii_lowercase().contains("phase")
    });
    let thr = cases_with(v, |c| id_lc(c).starts_with("thr-s"));
    let (a, b) = (runs_of(v, &tvc), runs_of(v, &thr));
    let not_run = format!(
        "stored runs: TVC-S1..S3 {}, Thr-S1..S4 {}",
        a.len(),
        b.len()
    );
    group_check(
        title,
        ("TVC-S1..S3", &a),
        ("Thr-S1..S4", &b),
        not_run,
        "TVC",
    )
}

/// The throttle law helps keep feasibility (section 7.3).
pub fn check_throttle_law(v: &Views) -> Check {
    let title =
        "The throttle law helps keep feasibility (Thr-S3/S4, TVC-S1..S3 against Thr-S1/S2, TVC-S4)"
            .to_string();
    let cases = cases_with(v, |c| {
        let id = id_lc(c);
        (id.starts_with("thr-s") || id.starts_with("tvc-s") || id.starts_with("tcv-s"))
            && !c.group.to_ascii_lowercase().contains("phase")
    });
    let runs = runs_of(v, &cases);
    let (law, nolaw): (Vec<&RunView>, Vec<&RunView>) = runs.into_iter().partition(|r| uses_law(r));
    let not_run = format!(
        "stored runs with the throttle law {}, without {}",
        law.len(),
        nolaw.len()
    );
    group_check(
        title,
        ("with the throttle law", &law),
        ("without", &nolaw),
        not_run,
        "the law",
    )
}

/// The standard run: n = 100, 500 generations, one island, two workers, <= 3 minutes.
pub fn check_standard_time(v: &Views) -> Check {
    let th_h = v
        .cat
        .thesis_f64("cpu_hours_per_run")
        .or_else(|| v.cat.thesis_f64("cpu_time_h"))
        .or_else(|| v.cat.thesis_f64("standard_cpu_h"))
        .or_else(|| v.cat.thesis_f64("cpu_h_per_run"));
    let title = format!(
        "A standard run (n = 100, 500 generations, one island, two workers) takes ≤ 3 minutes; the thesis needed {}",
        th_h.map_or("~25 CPU-hours (catalogue gives no figure)".into(), |h| format!("~{h} CPU-hours"))
    );
    // A shared run is counted once, under the case that ran it.
    let all: Vec<&RunView> = v
        .views
        .values()
        .flatten()
        .filter(|r| r.run.shared_from.is_none())
        .collect();
    let std: Vec<&&RunView> = all
        .iter()
        .filter(|r| {
            let isl = &r.run.spec.archipelago.islands;
            isl.len() == 1
                && isl[0].population == 100
                && r.run.generations == 500
                && r.run.workers >= 2
        })
        .collect();
    // Runs measured while the machine was busy with other work measure the load as well.
    let busy = std.iter().filter(|r| r.run.shared_machine()).count();
    let std: Vec<&&RunView> = std
        .into_iter()
        .filter(|r| !r.run.shared_machine())
        .collect();
    let busy_note = if busy > 0 {
        format!(
            " ({busy} more standard runs are left out: they ran at a 1-minute load above their workers + 0.5, on a machine busy with other work; the wall-time table lists them with their loads)"
        )
    } else {
        String::new()
    };
    if std.is_empty() {
        // Estimate from shortened single-island n = 100 runs.
        let est: Vec<f64> = all
            .iter()
            .filter(|r| {
                let isl = &r.run.spec.archipelago.islands;
                isl.len() == 1 && isl[0].population == 100 && r.run.generations > 0
            })
            .map(|r| r.run.wall_time_s * 500.0 / f64::from(r.run.generations))
            .collect();
        let detail = if est.is_empty() {
            "no run of n = 100 with one island is stored".into()
        } else {
            let mut e = est.clone();
            e.sort_by(f64::total_cmp);
            format!(
                "no 500-generation run stored yet; {} shortened n = 100 runs scaled to 500 generations \
                 give median {} s (range {}..{} s) — an estimate, not the measurement",
                e.len(),
                num(median(&e).unwrap_or(f64::NAN), 0),
                num(e[0], 0),
                num(e[e.len() - 1], 0)
            )
        };
        return Check {
            title,
            verdict: Verdict::NotRun,
            detail: detail + &busy_note,
        };
    }
    let mut w: Vec<f64> = std.iter().map(|r| r.run.wall_time_s).collect();
    w.sort_by(f64::total_cmp);
    let med = median(&w).unwrap_or(f64::NAN);
    let within = w.iter().filter(|x| **x <= 180.0).count();
    let verdict = if within == w.len() {
        Verdict::Confirmed
    } else if within == 0 {
        Verdict::Refuted
    } else {
        Verdict::Mixed
    };
    // Where the time goes: the cost of an evaluation on a worker, and how long the final
    // populations fly (the simulator's cost is proportional to the flight time).
    let mut per_eval: Vec<f64> = std
        .iter()
        .filter(|r| r.run.evaluations > 0)
        .map(|r| 1e3 * r.run.wall_time_s * r.run.workers as f64 / r.run.evaluations as f64)
        .collect();
    per_eval.sort_by(f64::total_cmp);
    let mut t_f: Vec<f64> = std
        .iter()
        .flat_map(|r| r.run.individuals.iter().map(|i| r.run.raw(i, "t_f_s")))
        .filter(|t| t.is_finite())
        .collect();
    t_f.sort_by(f64::total_cmp);
    let mut why = String::new();
    if let (Some(lo), Some(hi)) = (per_eval.first(), per_eval.last()) {
        why.push_str(&format!(
            ". Where the time goes: {}..{} ms of wall time per evaluation per worker (wall x workers / evaluations; the workers are the bottleneck)",
            num(*lo, 1),
            num(*hi, 1)
        ));
        if !t_f.is_empty() {
            let med_t = t_f[t_f.len() / 2];
            why.push_str(&format!(
                "; the final populations fly a median {} s",
                num(med_t, 0)
            ));
            if let Some(tr) = v.cat.thesis_f64("test_flight_time_s") {
                why.push_str(&format!(
                    ", {:.2} times the {} s of the thesis's acceleration test trajectory (Appendix B, Table B.1), and an evaluation costs in proportion to the flight time",
                    med_t / tr,
                    num(tr, 0)
                ));
            }
        }
    }
    // The throttle-law cases cost about twice the others per evaluation: their medians apart.
    let median_of = |law: bool| {
        let x: Vec<f64> = std
            .iter()
            .filter(|r| uses_law(r) == law)
            .map(|r| r.run.wall_time_s)
            .collect();
        (x.len(), median(&x))
    };
    let by_set = match (median_of(false), median_of(true)) {
        ((n0, Some(m0)), (n1, Some(m1))) => format!(
            " (without the throttle law: {n0} runs, median {} s; with it: {n1} runs, median {} s)",
            num(m0, 1),
            num(m1, 1)
        ),
        _ => String::new(),
    };
    Check {
        title,
        verdict,
        detail: format!(
            "{} standard runs{busy_note}: median {} s, range {}..{} s, {within} within 180 s{by_set}{}{why}",
            w.len(),
            num(med, 1),
            num(w[0], 1),
            num(w[w.len() - 1], 1),
            th_h.map_or(String::new(), |h| format!(
                "; the thesis's {h} CPU-hours are {:.0} times the median",
                h * 3600.0 / med
            ))
        ),
    }
}

pub fn all_checks(v: &Views) -> Vec<Check> {
    vec![
        check_cn36(v),
        check_no_flight(v),
        check_take_off(v),
        check_moead_consistent(v),
        check_dimension(v),
        check_tvc(v),
        check_throttle_law(v),
        check_standard_time(v),
    ]
}

pub fn section_checks(v: &Views) -> String {
    let mut s = String::from(
        "## The checks of the issue\n\n\
         Each is measured from the stored runs (competitive individuals per the rule above); \
         outcomes to measure, not to tune for.\n\n",
    );
    for c in all_checks(v) {
        let _ = writeln!(s, "- {}: {}. {}\n", c.title, c.verdict.word(), c.detail);
    }
    s
}
