//! The report's fitness-version section (issue #23, F): for every case with runs of the current
//! fitness version, the share of good runs, of runs with a strictly feasible individual, the
//! best fuel, the robustness verdicts of the coordinator's re-flights and the step convergence
//! of the best individuals; then the closed-loop sets against their alpha twins, which answers
//! whether the thesis's recommendation (section 8.2: define the guidance by the flight-path angle
//! instead of alpha) holds.

use crate::report::common::{distinct, num, set_and_mode, RunView, Views, F1_TOL};
use crate::store::StoredVerification;
use std::fmt::Write as _;

/// The quantities of the step-convergence figure (issue #23, "Done when": fuel, q_max,
/// Qdot_max and the final altitude within 1 % at a quarter of the step).
pub const STEP_QUANTITIES: [&str; 4] = ["fuel_kg", "max_q_pa", "max_qdot_w_m2", "h_f_m"];
/// The tolerance of the step-convergence figure (relative).
pub const STEP_TOL: f64 = 0.01;

/// The largest relative change of [`STEP_QUANTITIES`] at a quarter of the step (NaN when the
/// verification has no quarter-step re-flight; infinite when a change is not finite).
pub fn quarter_step_change(v: &StoredVerification) -> f64 {
    let Some(q) = v.reflights.iter().find(|r| r.name == "quarter-step") else {
        return f64::NAN;
    };
    largest(
        STEP_QUANTITIES
            .iter()
            .filter_map(|n| v.quantities.iter().position(|k| k == n))
            .map(|i| q.changes.get(i).copied().unwrap_or(f64::NAN)),
    )
}

/// The largest of relative changes (0 for none; infinite when one is not finite: a re-flight
/// that lost a quantity counts as the largest change).
pub fn largest(changes: impl IntoIterator<Item = f64>) -> f64 {
    changes.into_iter().fold(0.0, |a, b| {
        if b.is_finite() {
            a.max(b)
        } else {
            f64::INFINITY
        }
    })
}

/// Statistics of a group of runs.
#[derive(Debug, Default, Clone)]
pub struct GroupStats {
    pub runs: usize,
    pub good: usize,
    /// Runs whose final population holds a strictly feasible individual.
    pub with_feasible: usize,
    /// Runs whose competitive individual is strictly feasible.
    pub comp_feasible: usize,
    /// The lowest fuel of a strictly feasible individual, kg.
    pub best_feasible_fuel: f64,
    /// The lowest fuel of an individual that reaches the target (f[1] <= 0.001), kg.
    pub best_target_fuel: f64,
    /// Verified individuals and the robust ones among them.
    pub verified: usize,
    pub robust: usize,
    /// Best individuals with a quarter-step re-flight, those within [`STEP_TOL`], and the
    /// largest change.
    pub step_checked: usize,
    pub step_within: usize,
    pub step_max: f64,
    /// Mean smoothness objective f[3] of the competitive individuals (below 0.01: smooth,
    /// thesis line 2628).
    pub mean_f3: f64,
}

pub fn group_stats(runs: &[&RunView]) -> GroupStats {
    let mut g = GroupStats {
        best_feasible_fuel: f64::NAN,
        best_target_fuel: f64::NAN,
        step_max: f64::NAN,
        mean_f3: f64::NAN,
        ..GroupStats::default()
    };
    let min = |a: f64, b: f64| if a.is_nan() || b < a { b } else { a };
    let (mut f3_sum, mut f3_n) = (0.0, 0usize);
    for r in runs {
        let run = r.run;
        g.runs += 1;
        g.good += usize::from(r.good());
        g.with_feasible += usize::from(run.individuals.iter().any(|i| i.feasible));
        g.comp_feasible += usize::from(r.comp_ind().is_some_and(|i| i.feasible));
        for i in &run.individuals {
            let fuel = run.raw(i, "fuel_kg");
            if !fuel.is_finite() {
                continue;
            }
            if i.feasible {
                g.best_feasible_fuel = min(g.best_feasible_fuel, fuel);
            }
            if run.raw(i, "f1") <= F1_TOL {
                g.best_target_fuel = min(g.best_target_fuel, fuel);
            }
        }
        for v in &run.verification {
            g.verified += 1;
            g.robust += usize::from(v.robust);
            // "best", or "best, competitive" when the two are one individual.
            if v.role.split(", ").any(|r| r == "best") {
                let c = quarter_step_change(v);
                if !c.is_nan() {
                    g.step_checked += 1;
                    g.step_within += usize::from(c <= STEP_TOL);
                    g.step_max = if g.step_max.is_nan() {
                        c
                    } else {
                        g.step_max.max(c)
                    };
                }
            }
        }
        let f3 = r.comp_raw("f3");
        if f3.is_finite() {
            f3_sum += f3;
            f3_n += 1;
        }
    }
    if f3_n > 0 {
        g.mean_f3 = f3_sum / f3_n as f64;
    }
    g
}

fn kg(v: f64) -> String {
    if v.is_finite() {
        num(v, 0)
    } else {
        "none".into()
    }
}

fn pct(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v.is_infinite() {
        "∞".into()
    } else {
        num(100.0 * v, 2)
    }
}

fn row(label: &str, set: &str, mode: &str, g: &GroupStats) -> String {
    format!(
        "| {label} | {set} | {mode} | {} | {} | {} | {} | {} | {} | {}/{} | {}/{} | {} | {} |",
        g.runs,
        g.good,
        g.with_feasible,
        g.comp_feasible,
        kg(g.best_feasible_fuel),
        kg(g.best_target_fuel),
        g.robust,
        g.verified,
        g.step_within,
        g.step_checked,
        pct(g.step_max),
        f3_cell(g.mean_f3)
    )
}

fn f3_cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "–".into()
    }
}

/// Is a run's set closed-loop (`gamma-*`, `gammadot-*`)?
fn closed_loop(set: &str) -> bool {
    set.starts_with("gamma")
}

pub fn section_fitness(v: &Views) -> String {
    let current = ascent_shared::objectives::FITNESS_VERSION;
    let mut s = format!("## Fitness version {current}: what each case reaches\n\n");
    s.push_str(
        "Per case, from its runs of this fitness version (trim a constraint, one definition of \
         feasible: docs/jobs.md \"Feasibility\"). **good**: the competitive individual has \
         f[1] < 0.001 and f[2] < 0.05; **with a feasible individual**: the final population \
         holds a strictly feasible one (target reached within its tolerance, q, Qdot, n_a and \
         trim held throughout); **best fuel**: the lowest fuel of a strictly feasible \
         individual, and of one that reaches the target (f[1] <= 0.001) whatever its \
         violations; **robust**: the coordinator's re-flights of the best and competitive \
         individuals (section \"Verification\"); **1/4 step**: best individuals whose fuel, \
         q_max, Qdot_max and final h change by at most 1 % at a quarter of the steps, and the \
         largest such change; **f[3]**: mean smoothness objective of the competitive \
         individuals (below 0.01 smooth, over 0.2 oscillating: thesis line 2628).\n\n",
    );
    let mut rows = Vec::new();
    let mut alpha: Vec<&RunView> = Vec::new();
    let (mut cl_cont, mut cl_hold) = (Vec::new(), Vec::new());
    for case in &v.cat.cases {
        let runs: Vec<&RunView> = v
            .runs(&case.id)
            .iter()
            .filter(|r| r.run.fitness_version == current)
            .collect();
        if runs.is_empty() {
            continue;
        }
        // A case's runs share its job file: one set and mode per case.
        let (set, mode) = set_and_mode(runs[0].run);
        rows.push(row(&case.id, &set, &mode, &group_stats(&runs)));
        let phase_ok = crate::report::common::run_phase(runs[0].run)
            == Some(ascent_shared::phase::Phase::Acceleration);
        let standard = phase_ok
            && case
                .sets
                .iter()
                .any(|x| x == "closed-loop" || x == "closed-loop-hold");
        if standard && closed_loop(&set) {
            if mode == "continuous" {
                cl_cont.extend(runs.iter().copied());
            } else {
                cl_hold.extend(runs.iter().copied());
            }
        } else if phase_ok && (case.id == "CN3.8" || case.id == "CN2.8") {
            // The alpha twins of the closed-loop sets (catalogue set `closed-loop`).
            alpha.extend(runs.iter().copied());
        }
    }
    if rows.is_empty() {
        let _ = writeln!(s, "No stored run of fitness version {current} yet.\n");
        return s;
    }
    s.push_str(
        "| case | parameter set | guidance | runs | good | with a feasible individual | \
         competitive feasible | best feasible fuel [kg] | best target fuel [kg] | robust | \
         1/4 step within 1 % | largest 1/4-step change [%] | f[3] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&r);
        s.push('\n');
    }
    s.push('\n');
    s.push_str(&section_recommendation(
        &distinct(cl_cont),
        &distinct(cl_hold),
        &distinct(alpha),
    ));
    s
}

/// Closed-loop sets against the alpha twins (CN3.8: alpha-phi, CN2.8: alpha-law): the thesis's
/// recommendation of section 8.2, answered with the numbers of the stored runs.
fn section_recommendation(cont: &[&RunView], hold: &[&RunView], alpha: &[&RunView]) -> String {
    let mut s = String::from(
        "### Closed-loop sets against the alpha sets (thesis section 8.2)\n\n\
         The thesis recommends defining the aerodynamic guidance by the flight-path angle (rate) \
         instead of alpha, to remove the oscillation and the sensitivity. Standard problem, \
         catalogue sets `closed-loop` and `closed-loop-hold`; alpha twins CN3.8 (alpha-phi) and \
         CN2.8 (alpha-law), flown like the thesis in hold mode.\n\n",
    );
    if cont.is_empty() && hold.is_empty() || alpha.is_empty() {
        let _ = writeln!(
            s,
            "Not answered yet: needs stored runs of both (closed-loop: {} continuous, {} hold; \
             alpha twins: {}).\n",
            cont.len(),
            hold.len(),
            alpha.len()
        );
        return s;
    }
    s.push_str(
        "| group | runs | good | with a feasible individual | robust | 1/4 step within 1 % | largest 1/4-step change [%] | f[3] |\n|---|---|---|---|---|---|---|---|\n",
    );
    let groups = [
        ("closed-loop, continuous", group_stats(cont)),
        ("closed-loop, hold", group_stats(hold)),
        ("alpha twins, hold", group_stats(alpha)),
    ];
    for (name, g) in &groups {
        if g.runs == 0 {
            continue;
        }
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {}/{} | {}/{} | {} | {} |",
            g.runs,
            g.good,
            g.with_feasible,
            g.robust,
            g.verified,
            g.step_within,
            g.step_checked,
            pct(g.step_max),
            f3_cell(g.mean_f3)
        );
    }
    s.push('\n');
    // The answer, measure by measure: closed loop (continuous when run, else hold) against the
    // alpha twins.
    let (cl_name, c) = if groups[0].1.runs > 0 {
        (groups[0].0, &groups[0].1)
    } else {
        (groups[1].0, &groups[1].1)
    };
    let a = &groups[2].1;
    let share = |k: usize, n: usize| {
        if n == 0 {
            f64::NAN
        } else {
            k as f64 / n as f64
        }
    };
    let cmp = |x: f64, y: f64, lower_better: bool| -> &'static str {
        if x.is_nan() || y.is_nan() {
            "not measured"
        } else if (x - y).abs() < 1e-12 {
            "equal"
        } else if (x < y) == lower_better {
            "closed loop better"
        } else {
            "alpha better"
        }
    };
    let both = |f: &dyn Fn(&GroupStats) -> f64| (f(c), f(a));
    let measures = [
        (
            "more often feasible (share of runs with a feasible individual)",
            both(&|g| share(g.with_feasible, g.runs)),
            false,
        ),
        ("good runs (share)", both(&|g| share(g.good, g.runs)), false),
        (
            "more robust (share of robust verdicts)",
            both(&|g| share(g.robust, g.verified)),
            false,
        ),
        (
            "converged with the step (share of best individuals within 1 % at 1/4 step)",
            both(&|g| share(g.step_within, g.step_checked)),
            false,
        ),
        ("smoother (mean f[3])", both(&|g| g.mean_f3), true),
    ];
    let _ = writeln!(s, "The answer ({cl_name} against the alpha twins):\n");
    let mut better = 0;
    let mut measured = 0;
    for (what, (x, y), lower) in measures {
        let verdict = cmp(x, y, lower);
        measured += usize::from(verdict != "not measured");
        better += usize::from(verdict == "closed loop better");
        let _ = writeln!(
            s,
            "- {what}: {} against {}: **{verdict}**",
            if lower {
                format!("{x:.4}")
            } else {
                pct(x) + " %"
            },
            if lower {
                format!("{y:.4}")
            } else {
                pct(y) + " %"
            },
        );
    }
    let _ = writeln!(
        s,
        "\nThe recommendation holds on {better} of {measured} measures{}.\n",
        if c.runs < 6 || a.runs < 6 {
            " (not every seed run yet: 3 seeds of each of the two closed-loop and two alpha cases make 6 runs a side)"
        } else {
            ""
        }
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::StoredReflight;

    fn verification(role: &str, quarter: &[f64]) -> StoredVerification {
        StoredVerification {
            role: role.into(),
            x: vec![],
            f: vec![0.0, 0.0],
            nominal_feasible: false,
            quantities: [
                "fuel_kg",
                "max_q_pa",
                "max_qdot_w_m2",
                "h_f_m",
                "v_f_m_s",
                "gamma_f_deg",
                "f1",
                "f2",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            reflights: vec![
                StoredReflight {
                    name: "half-step".into(),
                    changes: vec![0.5; 8],
                    feasible: false,
                },
                StoredReflight {
                    name: "quarter-step".into(),
                    changes: quarter.to_vec(),
                    feasible: false,
                },
            ],
            max_change: 0.5,
            robust: false,
            verdict: String::new(),
        }
    }

    /// The step figure takes the quarter-step re-flight only, and of it only fuel, q_max,
    /// Qdot_max and h_f (a large f2 change, as when f2 is near zero, does not count).
    #[test]
    fn quarter_step_change_reads_the_four_quantities_of_the_quarter_step() {
        let v = verification("best", &[0.001, 0.004, 0.009, 0.002, 0.3, 0.3, 5.0, 5.0]);
        assert_eq!(quarter_step_change(&v), 0.009);
        let v = verification("best", &[0.001, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(quarter_step_change(&v).is_infinite());
        let mut v = verification("best", &[0.0; 8]);
        v.reflights.retain(|r| r.name != "quarter-step");
        assert!(quarter_step_change(&v).is_nan());
    }
}
