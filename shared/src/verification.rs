//! Verification of a result by re-flying it (issue "A fitness that is physics", E): a decision
//! vector counts only once it flies the same at smaller steps and under small model
//! perturbations.
//!
//! The re-flights ([`variants`]) of a problem configuration:
//! - `half-step`, `quarter-step`: the guidance and integration steps divided by 2 and 4; under
//!   the adaptive integrator (fifth order: a step k times smaller has a local error k^5 times
//!   smaller), its tolerance divided by 2^5 and 4^5 and its largest step and sample interval
//!   by 2 and 4;
//! - `density+1%`: the atmospheric density times 1.01;
//! - `thrust-point+1m`, `thrust-point-1m`: the thrust point moved 1 m aft / forward;
//! - `mass+0.5%`: the start mass times 1.005.
//!
//! Each is an ordinary problem configuration (the coordinator sends them to the workers as
//! ordinary evaluations); [`compare`] turns the raw components of the nominal flight and of the
//! re-flights into the changes of fuel, q_max, Qdot_max, the final state (h, V, gamma), f[1] and
//! f[2], and feasibility, and a verdict: **robust** when every change is at most
//! [`ROBUST_MAX_CHANGE`] (1 %) and feasibility is unchanged.
//!
//! Changes are relative, |x_v - x_n| / max(|x_n|, floor), with floors that keep quantities near
//! zero from dividing by nothing: 1 kg, 1 Pa, 1 W/m^2, 1 m, 1 m/s, 10 deg for the final
//! flight-path angle (a change of 0.1 deg is 1 %) and 1 for f[1] and f[2] (an absolute change
//! of 0.01 is 1 %).
//!
//! Pure: no I/O.

use crate::ascent::{AscentConfig, AscentError, AscentProblem, Evaluation};
use crate::objectives::raw_index;
use crate::problem::Bounds;
use serde::{Deserialize, Serialize};

/// Largest change of a robust result (1 %).
pub const ROBUST_MAX_CHANGE: f64 = 0.01;

/// The compared quantities: (raw name, label, floor).
pub const QUANTITIES: [(&str, &str, f64); 8] = [
    ("fuel_kg", "fuel", 1.0),
    ("max_q_pa", "q_max", 1.0),
    ("max_qdot_w_m2", "Qdot_max", 1.0),
    ("h_f_m", "h_f", 1.0),
    ("v_f_m_s", "V_f", 1.0),
    ("gamma_f_deg", "gamma_f", 10.0),
    ("f1", "f1", 1.0),
    ("f2", "f2", 1.0),
];

/// The re-flights of `base`: (name, configuration).
pub fn variants(base: &AscentConfig) -> Vec<(String, AscentConfig)> {
    let mut out = Vec::new();
    for (name, k) in [("half-step", 2.0), ("quarter-step", 4.0)] {
        let mut c = base.clone();
        c.propagation.guidance_dt_s /= k;
        c.propagation.integration_dt_s /= k;
        if c.propagation.integrator == crate::propagation::Integrator::Adaptive {
            let a = &mut c.propagation.adaptive;
            a.tolerance /= k.powi(5);
            a.max_step_s /= k;
            a.sample_dt_s /= k;
        }
        out.push((name.to_string(), c));
    }
    let mut c = base.clone();
    c.perturbation.density_factor *= 1.01;
    out.push(("density+1%".into(), c));
    for (name, d) in [("thrust-point+1m", 1.0), ("thrust-point-1m", -1.0)] {
        let mut c = base.clone();
        c.perturbation.thrust_point_offset_m += d;
        out.push((name.into(), c));
    }
    let mut c = base.clone();
    c.perturbation.initial_mass_factor *= 1.005;
    out.push(("mass+0.5%".into(), c));
    out
}

/// The compared quantities of one flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flown {
    /// Values in [`QUANTITIES`] order.
    pub values: Vec<f64>,
    pub feasible: bool,
}

impl Flown {
    /// From a raw component vector (indexed by `objectives::RAW_NAMES`).
    pub fn from_raw(raw: &[f64], feasible: bool) -> Flown {
        Flown {
            values: QUANTITIES
                .iter()
                .map(|(n, _, _)| {
                    raw_index(n)
                        .and_then(|i| raw.get(i).copied())
                        .unwrap_or(f64::NAN)
                })
                .collect(),
            feasible,
        }
    }
}

/// One re-flight and its changes against the nominal flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reflight {
    pub name: String,
    pub flown: Flown,
    /// Relative changes in [`QUANTITIES`] order.
    pub changes: Vec<f64>,
    pub max_change: f64,
    /// Label of the quantity with the largest change.
    pub worst: String,
    pub feasible_unchanged: bool,
}

/// The verification of one individual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    pub nominal: Flown,
    pub reflights: Vec<Reflight>,
    /// Largest change over all re-flights and quantities.
    pub max_change: f64,
    /// Every change within 1 % and feasibility unchanged.
    pub robust: bool,
    /// `robust`, or `not robust: <re-flight> changes <quantity> by x %` / `... feasibility`.
    pub verdict: String,
}

/// f[1] at or below which a flight has reached its target energy (the "good run" rule's f[1]
/// part: f[1] < 0.001).
pub const REACHED_F1: f64 = 1e-3;

/// The competitive individual of a population (the reproduction report's rule, which the
/// thesis never states): among the feasible individuals the least fuel (f4), ties by f2;
/// without one, among those that reached the target (the pull-up: |h_f - 408 km| <= 408 m;
/// the others: f1 <= 0.001) the smallest f2, ties by f4; without those, the smallest f1 + f2,
/// ties by f4. `value(i, name)` reads raw component `name` of individual `i` (non-finite
/// values count as +infinity); full ties go to the first.
pub fn competitive_index(
    n: usize,
    feasible: impl Fn(usize) -> bool,
    value: impl Fn(usize, &str) -> f64,
    pull_up: bool,
) -> Option<usize> {
    if n == 0 {
        return None;
    }
    let f = |i: usize, k: &str| {
        let v = value(i, k);
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    };
    let min_by = |set: &[usize], key: &dyn Fn(usize) -> (f64, f64)| -> Option<usize> {
        set.iter().copied().min_by(|&a, &b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        })
    };
    let all: Vec<usize> = (0..n).collect();
    let feas: Vec<usize> = all.iter().copied().filter(|&i| feasible(i)).collect();
    if !feas.is_empty() {
        return min_by(&feas, &|i| (f(i, "f4"), f(i, "f2")));
    }
    let reached: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&i| {
            if pull_up {
                (f(i, "h_f_m") - 408_000.0).abs() <= 408.0
            } else {
                f(i, "f1") <= REACHED_F1
            }
        })
        .collect();
    if !reached.is_empty() {
        return min_by(&reached, &|i| (f(i, "f2"), f(i, "f4")));
    }
    min_by(&all, &|i| (f(i, "f1") + f(i, "f2"), f(i, "f4")))
}

/// Relative change with a floor (NaN when either value is not finite).
pub fn relative_change(nominal: f64, other: f64, floor: f64) -> f64 {
    if !(nominal.is_finite() && other.is_finite()) {
        return f64::NAN;
    }
    (other - nominal).abs() / nominal.abs().max(floor)
}

/// Changes and verdict from the nominal flight and the re-flights (names from [`variants`]).
pub fn compare(nominal: Flown, reflights: Vec<(String, Flown)>) -> Verification {
    let mut out = Vec::with_capacity(reflights.len());
    let mut max_all: f64 = 0.0;
    let mut verdict: Option<String> = None;
    for (name, f) in reflights {
        let changes: Vec<f64> = QUANTITIES
            .iter()
            .enumerate()
            .map(|(i, (_, _, floor))| {
                relative_change(
                    nominal.values.get(i).copied().unwrap_or(f64::NAN),
                    f.values.get(i).copied().unwrap_or(f64::NAN),
                    *floor,
                )
            })
            .collect();
        // A NaN change (non-finite value) counts as unbounded.
        let (wi, max) = changes
            .iter()
            .enumerate()
            .map(|(i, c)| (i, if c.is_nan() { f64::INFINITY } else { *c }))
            .fold((0, 0.0f64), |a, b| if b.1 > a.1 { b } else { a });
        let feasible_unchanged = f.feasible == nominal.feasible;
        if verdict.is_none() {
            if !feasible_unchanged {
                verdict = Some(format!(
                    "not robust: {name} changes feasibility ({} -> {})",
                    nominal.feasible, f.feasible
                ));
            } else if max > ROBUST_MAX_CHANGE {
                verdict = Some(format!(
                    "not robust: {name} changes {} by {:.2} %",
                    QUANTITIES[wi].1,
                    100.0 * max
                ));
            }
        }
        max_all = max_all.max(max);
        out.push(Reflight {
            name,
            flown: f,
            changes,
            max_change: max,
            worst: QUANTITIES[wi].1.to_string(),
            feasible_unchanged,
        });
    }
    let robust = verdict.is_none();
    Verification {
        nominal,
        reflights: out,
        max_change: max_all,
        robust,
        verdict: verdict.unwrap_or_else(|| "robust".into()),
    }
}

/// Verifies `x` locally: flies it with `config` (and `bounds`, a job's override, if given) and
/// with every [`variants`] configuration. (The coordinator does the same with the re-flights as
/// ordinary worker evaluations.)
pub fn verify(
    config: &AscentConfig,
    bounds: Option<&Bounds>,
    x: &[f64],
) -> Result<Verification, AscentError> {
    verify_with(config, |p| {
        let p = match bounds {
            Some(b) => p
                .with_bounds(b.clone())
                .map_err(|e| AscentError::Invalid(e.to_string()))?,
            None => p,
        };
        p.evaluate(x)
            .map_err(|e| AscentError::Invalid(e.to_string()))
    })
}

/// Verifies the MODEL.md reference guidance of `config`'s phase.
pub fn verify_reference(config: &AscentConfig) -> Result<Verification, AscentError> {
    verify_with(config, |p| Ok(p.fly_reference().evaluation))
}

fn verify_with(
    config: &AscentConfig,
    fly: impl Fn(AscentProblem) -> Result<Evaluation, AscentError>,
) -> Result<Verification, AscentError> {
    let run = |c: &AscentConfig| -> Result<Flown, AscentError> {
        let ev = fly(AscentProblem::new(c.clone())?)?;
        Ok(Flown::from_raw(&ev.raw, ev.feasible))
    };
    let nominal = run(config)?;
    let mut re = Vec::new();
    for (name, c) in variants(config) {
        re.push((name, run(&c)?));
    }
    Ok(compare(nominal, re))
}
