//! The report's helper library, shared by its hub ([`crate::report`]) and its sections: the
//! competitive-individual rule, the per-run analysis ([`RunView`], [`Views`]), the thesis's
//! values of the catalogue and the formatting of numbers and tables.
//!
//! Depends on [`crate::catalogue`], [`crate::store`] and no other report module.

use crate::catalogue::{toml_f64, Case, Catalogue};
use crate::store::{StoredIndividual, StoredRun};
use anyhow::{Context, Result};
use ascent_shared::ascent::{AscentProblem, Flight};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::Sample;
use std::collections::BTreeMap;

// ---------------------------------------------------------------------------------------------
// The competitive-individual rule
// ---------------------------------------------------------------------------------------------

/// Energy-state tolerance of the rule: f[1] at most 1e-3 (Table 7.1 note: 1 m/s off 7,000 m/s
/// gives f[1] ~ 3e-4).
pub const F1_TOL: f64 = ascent_shared::verification::REACHED_F1;
/// A "good run" (section 7.3, "energy-state objectives close to zero and constraint
/// objectives below 0.05"; the issue's CN3.6 check): f[1] < 1e-3 and f[2] < 0.05.
pub const GOOD_F2: f64 = 0.05;

/// The rule as stated in the report.
pub const OUR_RULE: &str = "From the final population (all islands) of a run: (1) if some \
individuals are feasible (fitness version 2: target reached within its tolerance, every path \
constraint held and trimmed throughout; version 1: target stop and no q/Qdot/n_a violation), the feasible \
one with the lowest fuel-mass objective f[4]; (2) else, among the individuals whose \
energy-state objective f[1] is at most 0.001 (target state reached), the one with the lowest \
constraint objective f[2], ties by the lowest f[4]; (3) else the one with the lowest \
f[1] + f[2]. f[1]..f[7] are the evaluation objectives of Table 7.1 (recomputed for every \
individual whatever the run optimised). For the pull-up phase, whose velocity target the \
thesis also never reached, step (2) uses the altitude target instead (final altitude within \
0.1 % of 408 km).";

pub fn fin(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::INFINITY
    }
}

/// Index of the competitive individual of a run ([`OUR_RULE`], the rule of
/// `ascent_shared::verification::competitive_index`, which the coordinator also applies to
/// choose the individuals it verifies).
pub fn competitive_index(run: &StoredRun) -> Option<usize> {
    let inds = &run.individuals;
    ascent_shared::verification::competitive_index(
        inds.len(),
        |i| inds[i].feasible,
        |i, k| run.raw(&inds[i], k),
        run_phase(run) == Some(Phase::PullUp),
    )
}

/// True when an individual is "good" (f[1] < 1e-3 and f[2] < 0.05).
pub fn is_good(run: &StoredRun, ind: &StoredIndividual) -> bool {
    run.raw(ind, "f1") < F1_TOL && run.raw(ind, "f2") < GOOD_F2
}

/// Phase of a stored run's problem.
pub fn run_phase(run: &StoredRun) -> Option<Phase> {
    let a = run.spec.problem.ascent.as_ref()?;
    let p = a.get("phase")?.as_str()?;
    ascent_shared::ascent::parse_phase(p).ok()
}

/// The stored run's ascent problem (None for a benchmark).
pub fn run_problem(run: &StoredRun) -> Result<Option<AscentProblem>> {
    let Some(a) = &run.spec.problem.ascent else {
        return Ok(None);
    };
    let cfg = ascent_problems::ascent::config(a)
        .map_err(|e| anyhow::anyhow!("{}: problem.ascent: {e}", run.case))?;
    let mut p = AscentProblem::new(cfg).with_context(|| format!("{}: problem", run.case))?;
    if let Some(b) = &run.spec.problem.bounds {
        p = p
            .with_bounds(b.clone())
            .with_context(|| format!("{}: bounds", run.case))?;
    }
    Ok(Some(p))
}

// ---------------------------------------------------------------------------------------------
// Per-run analysis
// ---------------------------------------------------------------------------------------------

/// Final state of a re-flown individual.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinalState {
    pub m_kg: f64,
    pub v_m_s: f64,
    pub h_m: f64,
    pub gamma_deg: f64,
    pub alpha_deg: f64,
    pub phi: f64,
    pub fuel_kg: f64,
    pub t_s: f64,
    /// First airborne sample's velocity after a runway roll (take-off), m/s.
    pub lift_off_m_s: Option<f64>,
    pub max_q_pa: f64,
    pub max_qdot_w_m2: f64,
    pub max_n_a_g: f64,
}

pub fn final_state(flight: &Flight) -> Option<FinalState> {
    let samples: Vec<&Sample> = flight.samples().filter(|s| s.is_finite()).collect();
    let first = samples.first()?;
    let last = samples.last()?;
    let lift_off = if first.on_ground {
        samples.iter().find(|s| !s.on_ground).map(|s| s.vel_m_s)
    } else {
        None
    };
    let mx = |g: fn(&Sample) -> f64| samples.iter().map(|s| g(s)).fold(f64::MIN, f64::max);
    Some(FinalState {
        m_kg: last.mass_kg,
        v_m_s: last.vel_m_s,
        h_m: last.alt_m,
        gamma_deg: last.gamma_rad.to_degrees(),
        alpha_deg: last.alpha_rad.to_degrees(),
        phi: last.phi,
        fuel_kg: first.mass_kg - last.mass_kg,
        t_s: last.t_s - first.t_s,
        lift_off_m_s: lift_off,
        max_q_pa: mx(|s| s.q_pa),
        max_qdot_w_m2: mx(|s| s.qdot_w_m2),
        max_n_a_g: mx(|s| s.n_a_g),
    })
}

/// What the report needs of one stored run.
pub struct RunView<'a> {
    pub run: &'a StoredRun,
    /// Seed number 1..3 of the thesis's seeds (0 = another seed).
    pub seed_no: usize,
    pub comp: Option<usize>,
    pub problem: Option<AscentProblem>,
    pub flight: Option<Flight>,
    pub fin: Option<FinalState>,
    pub dim: usize,
    /// The thesis's count of the dimension: nodes x parameters per node, the fixed first node
    /// included (CN3.6: 6 x 3 = 18; our decision vector has 15).
    pub thesis_dim: usize,
    pub note: Option<String>,
}

impl<'a> RunView<'a> {
    pub fn new(run: &'a StoredRun) -> RunView<'a> {
        let seed_no = crate::catalogue::THESIS_SEEDS
            .iter()
            .position(|s| *s == run.seed)
            .map_or(0, |i| i + 1);
        let comp = competitive_index(run);
        let dim = run.individuals.first().map_or(0, |i| i.x.len());
        let mut v = RunView {
            run,
            seed_no,
            comp,
            problem: None,
            flight: None,
            fin: None,
            dim,
            thesis_dim: dim,
            note: None,
        };
        match run_problem(run) {
            Ok(Some(p)) => {
                if let Some(c) = comp {
                    match p.fly(&run.individuals[c].x) {
                        Ok(f) => {
                            v.fin = final_state(&f);
                            v.flight = Some(f);
                        }
                        Err(e) => v.note = Some(format!("re-flight failed: {e}")),
                    }
                }
                if let Some(ls) = ascent_plots::legs::leg_layouts(p.config(), p.phase(), dim) {
                    v.thesis_dim = ls
                        .iter()
                        .map(|(_, l, _)| l.dim() + l.dim() / l.n_free().max(1))
                        .sum();
                }
                v.problem = Some(p);
            }
            Ok(None) => {}
            Err(e) => v.note = Some(format!("{e:#}")),
        }
        v
    }

    pub fn comp_ind(&self) -> Option<&StoredIndividual> {
        self.comp.map(|c| &self.run.individuals[c])
    }

    /// An evaluation objective or kept raw value of the competitive individual.
    pub fn comp_raw(&self, name: &str) -> f64 {
        self.comp_ind().map_or(f64::NAN, |i| self.run.raw(i, name))
    }

    pub fn good(&self) -> bool {
        self.comp_ind().is_some_and(|i| is_good(self.run, i))
    }

    /// Share of the final population that is a no-flight solution (final E_hat below the
    /// no-flight threshold 0.1 of Eq 5.35, i.e. p_nf > 0, or f[1] > 0.9).
    pub fn no_flight_share(&self) -> f64 {
        let n = self.run.individuals.len().max(1) as f64;
        let k = self
            .run
            .individuals
            .iter()
            .filter(|i| {
                let e = self.run.raw(i, "e_hat_f");
                let f1 = self.run.raw(i, "f1");
                (e.is_finite() && e < 0.1) || f1 > 0.9
            })
            .count();
        k as f64 / n
    }

    pub fn feasible_share(&self) -> f64 {
        let n = self.run.individuals.len().max(1) as f64;
        self.run.individuals.iter().filter(|i| i.feasible).count() as f64 / n
    }

    /// The seed as the report names it: its number 1..3 among the thesis's seeds, else the
    /// seed itself.
    pub fn seed_label(&self) -> String {
        if self.seed_no > 0 {
            self.seed_no.to_string()
        } else {
            self.run.seed.to_string()
        }
    }

    pub fn label(&self) -> String {
        format!("{} seed {}", self.run.case, self.seed_label())
    }
}

// ---------------------------------------------------------------------------------------------
// Thesis values of the catalogue
// ---------------------------------------------------------------------------------------------

/// A thesis value of a case for seed number `seed_no` (1..3): an array indexed by seed, a
/// table keyed `seed1`/`"1"`, or a scalar (the same for every seed).
pub fn thesis_value(case: &Case, key: &str, seed_no: usize) -> Option<f64> {
    let v = case.thesis.get(key)?;
    match v {
        toml::Value::Array(a) => seed_no
            .checked_sub(1)
            .and_then(|i| a.get(i))
            .and_then(toml_f64),
        toml::Value::Table(t) => [format!("seed{seed_no}"), seed_no.to_string()]
            .iter()
            .find_map(|k| t.get(k))
            .and_then(toml_f64),
        other => toml_f64(other),
    }
}

/// First key of `keys` that the case's thesis table has.
pub fn thesis_key<'k>(case: &Case, keys: &[&'k str]) -> Option<&'k str> {
    keys.iter().copied().find(|k| case.thesis.contains_key(*k))
}

/// The thesis value of the first matching key.
pub fn thesis_any(case: &Case, keys: &[&str], seed_no: usize) -> Option<f64> {
    thesis_key(case, keys).and_then(|k| thesis_value(case, k, seed_no))
}

// ---------------------------------------------------------------------------------------------
// Formatting
// ---------------------------------------------------------------------------------------------

/// A number with `d` decimals and thousands separators, "–" for missing/non-finite.
pub fn num(v: f64, d: usize) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    let s = format!("{:.*}", d, v.abs());
    let (int, frac) = match s.split_once('.') {
        Some((i, f)) => (i.to_string(), Some(f.to_string())),
        None => (s.clone(), None),
    };
    let mut grouped = String::new();
    for (k, ch) in int.chars().enumerate() {
        if k > 0 && (int.len() - k) % 3 == 0 {
            grouped.push(',');
        }
        grouped.push(ch);
    }
    let sign = if v < 0.0 && s.chars().any(|c| c.is_ascii_digit() && c != '0') {
        "-"
    } else {
        ""
    };
    match frac {
        Some(f) => format!("{sign}{grouped}.{f}"),
        None => format!("{sign}{grouped}"),
    }
}

pub fn opt(v: Option<f64>, d: usize) -> String {
    v.map_or("–".into(), |x| num(x, d))
}

/// f-values in the thesis's 5-decimal format (scientific below 1e-5 in magnitude but nonzero).
pub fn fval(v: f64) -> String {
    if !v.is_finite() {
        "–".into()
    } else if v != 0.0 && v.abs() < 5e-6 {
        format!("{v:.1e}")
    } else {
        format!("{v:.5}")
    }
}

pub fn row(cells: &[String]) -> String {
    format!("| {} |\n", cells.join(" | "))
}

pub fn header(cells: &[&str]) -> String {
    let mut s = row(&cells.iter().map(|c| c.to_string()).collect::<Vec<_>>());
    s.push_str(&row(&cells
        .iter()
        .map(|_| "---".to_string())
        .collect::<Vec<_>>()));
    s
}

/// `YYYY-MM-DD HH:MM UTC` of a unix time.
pub fn utc(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let rem = unix_s % 86_400;
    // Civil from days (H. Hinnant).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3_600,
        (rem % 3_600) / 60
    )
}

/// Read-only view of the analysed runs for the checks and mission sections.
pub struct Views<'v, 'a> {
    pub cat: &'a Catalogue,
    pub views: &'v BTreeMap<String, Vec<RunView<'a>>>,
}

impl<'v, 'a> Views<'v, 'a> {
    pub fn runs(&self, case: &str) -> &'v [RunView<'a>] {
        self.views.get(case).map_or(&[], |v| v.as_slice())
    }

    /// Cases of a group (catalogue order).
    pub fn cases_where(&self, f: impl Fn(&Case) -> bool) -> Vec<&'a Case> {
        self.cat.cases.iter().filter(|c| f(c)).collect()
    }
}

/// Runs, each computation once: a run shared by several cases (the same job file,
/// `shared_from`) is counted once, so that a statistic over the cases does not weigh it twice.
pub fn distinct<'v, 'a>(runs: impl IntoIterator<Item = &'v RunView<'a>>) -> Vec<&'v RunView<'a>>
where
    'a: 'v,
{
    let mut seen = std::collections::BTreeSet::new();
    runs.into_iter()
        .filter(|r| {
            let origin = r.run.shared_from.as_deref().unwrap_or(&r.run.case);
            seen.insert((origin.to_string(), r.run.seed))
        })
        .collect()
}

/// `parameter_set` and `propagation.guidance_mode` of a run's ascent problem (defaults as the
/// simulator's: alpha-phi, hold).
pub fn set_and_mode(run: &StoredRun) -> (String, String) {
    let a = run.spec.problem.ascent.as_ref();
    let set = a
        .and_then(|a| a.get("parameter_set"))
        .and_then(|v| v.as_str())
        .unwrap_or("alpha-phi")
        .to_string();
    let mode = crate::store::guidance_mode(&run.spec).to_string();
    (set, mode)
}
