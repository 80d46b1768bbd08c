//! The flown controls of a flight's legs against E_hat, with the guidance nodes of a decision
//! vector marked: what [`crate::controls_vs_energy`] draws. Used by the CLI's trajectory
//! figures and by the thesis report (`ascent-thesis`).

use crate::ControlCurve;
use ascent_shared::ascent::{phase_name, AscentConfig, AscentProblem, Flight};
use ascent_shared::guidance::{ControlParam, NodeLayout, ParameterSet};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::Sample;

/// Nodes of the phases when a job file does not set them (the simulator's phase defaults:
/// take-off 4, acceleration 8, pull-up 6; `shared/src/ascent.rs`, `phase_defaults`).
fn default_nodes(p: Phase) -> usize {
    match p {
        Phase::TakeOff => 4,
        Phase::Acceleration => 8,
        Phase::PullUp | Phase::Mission => 6,
    }
}

/// The node layout of each leg of `cfg` with its offset in the decision vector, resolved the
/// way `AscentProblem::new` does (per-phase table, then top level, then the phase default).
/// `None` when the layout does not add up to `dim` (then no nodes are marked).
pub fn leg_layouts(
    cfg: &AscentConfig,
    phase: Phase,
    dim: usize,
) -> Option<Vec<(Phase, NodeLayout, usize)>> {
    let top_set = cfg.parameter_set.as_deref();
    let mut out = Vec::new();
    let mut offset = 0;
    let legs: Vec<(Phase, Option<String>, Option<usize>)> = if phase == Phase::Mission {
        [
            (Phase::TakeOff, &cfg.take_off),
            (Phase::Acceleration, &cfg.acceleration),
            (Phase::PullUp, &cfg.pull_up),
        ]
        .into_iter()
        .map(|(p, ov)| {
            let ov = ov.clone().unwrap_or_default();
            (
                p,
                ov.parameter_set.or(top_set.map(str::to_string)),
                ov.nodes.or(cfg.nodes),
            )
        })
        .collect()
    } else {
        vec![(phase, top_set.map(str::to_string), cfg.nodes)]
    };
    for (p, set, nodes) in legs {
        let set = ParameterSet::parse(set.as_deref().unwrap_or("alpha-phi")).ok()?;
        let layout = NodeLayout::new(set, nodes.unwrap_or_else(|| default_nodes(p))).ok()?;
        out.push((p, layout, offset));
        offset += layout.dim();
    }
    (offset == dim).then_some(out)
}

/// The flown controls of one leg against E_hat and, with a decision vector, its nodes.
fn leg_controls(
    samples: &[&Sample],
    layout: Option<(&NodeLayout, &[f64])>,
    suffix: &str,
) -> Vec<ControlCurve> {
    let set = layout.map(|(l, _)| l.set);
    // (parameter of the decision vector, name, value of a sample in display units, scale of
    // the decision-vector value to display units)
    type Getter = fn(&Sample) -> f64;
    let mut controls: Vec<(Option<ControlParam>, &str, Getter, f64)> = vec![(
        Some(ControlParam::Alpha),
        "α (deg)",
        |s| s.alpha_rad.to_degrees(),
        1f64.to_degrees(),
    )];
    let params = set.map(|s| s.params()).unwrap_or_default();
    if params.contains(&ControlParam::ThrottleFactor) {
        controls.push((
            Some(ControlParam::ThrottleFactor),
            "F_T (-)",
            |s| s.throttle_factor,
            1.0,
        ));
    } else {
        controls.push((
            params
                .contains(&ControlParam::Phi)
                .then_some(ControlParam::Phi),
            "φ (-)",
            |s| s.phi,
            1.0,
        ));
    }
    if params.contains(&ControlParam::EpsT) || set.is_none() {
        controls.push((
            set.map(|_| ControlParam::EpsT),
            "ε_T (deg)",
            |s| s.eps_t_rad.to_degrees(),
            1f64.to_degrees(),
        ));
    } else if params.contains(&ControlParam::Ftvc) {
        // F_TVC is a trim fraction; the flown thrust elevation is what it produces.
        controls.push((
            None,
            "ε_T (deg, from F_TVC)",
            |s| s.eps_t_rad.to_degrees(),
            1.0,
        ));
    }
    let first = samples.first();
    controls
        .into_iter()
        .map(|(param, name, get, scale)| {
            let curve: Vec<(f64, f64)> = samples
                .iter()
                .map(|s| (s.e_hat, get(s)))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let mut nodes = Vec::new();
            if let (Some(p), Some((l, x))) = (param, layout) {
                if let Some(f) = first {
                    nodes.push((f.e_hat, get(f)));
                }
                for k in 0..l.n_free() {
                    if let (Some(ie), Some(iv)) = (l.index(ControlParam::EHat, k), l.index(p, k)) {
                        if let (Some(e), Some(v)) = (x.get(ie), x.get(iv)) {
                            nodes.push((*e, v * scale));
                        }
                    }
                }
                nodes.retain(|p| p.0.is_finite() && p.1.is_finite());
            }
            (format!("{name}{suffix}"), curve, nodes)
        })
        .collect()
}

/// The controls of every leg of `flight` against E_hat (finite samples only), with the guidance
/// nodes of `x` marked; a leg's curves are labelled with its phase when there are several legs.
pub fn leg_curves(
    problem: &AscentProblem,
    flight: &Flight,
    x: Option<&[f64]>,
) -> Vec<ControlCurve> {
    let phase = problem.phase();
    let layouts = x.and_then(|x| leg_layouts(problem.config(), phase, x.len()).map(|l| (l, x)));
    let mut controls = Vec::new();
    for (k, leg) in flight.legs.iter().enumerate() {
        let leg_samples: Vec<&Sample> = leg
            .trajectory
            .samples
            .iter()
            .filter(|s| s.is_finite())
            .collect();
        let layout = layouts.as_ref().and_then(|(ls, x)| {
            ls.get(k)
                .filter(|(p, _, _)| *p == leg.phase)
                .map(|(_, l, off)| (l, &x[*off..*off + l.dim()]))
        });
        let suffix = if flight.legs.len() > 1 {
            format!(", {}", phase_name(leg.phase))
        } else {
            String::new()
        };
        controls.extend(leg_controls(&leg_samples, layout, &suffix));
    }
    controls
}

/// The controls of every leg of `flight` against E_hat (as in `controls-energy`), with the
/// guidance nodes of `x` marked, each curve thinned to at most `max_points` points (nodes are
/// kept). Used by `ascent reproduce`'s report.
pub fn control_curves(
    problem: &AscentProblem,
    flight: &Flight,
    x: Option<&[f64]>,
    max_points: usize,
) -> Vec<ControlCurve> {
    let mut controls = leg_curves(problem, flight, x);
    if max_points >= 2 {
        for c in &mut controls {
            let n = c.1.len();
            if n > max_points {
                let step = (n - 1) as f64 / (max_points - 1) as f64;
                c.1 = (0..max_points)
                    .map(|k| c.1[((k as f64 * step).round() as usize).min(n - 1)])
                    .collect();
            }
        }
    }
    controls
}

#[cfg(test)]
mod tests {
    use super::*;
    use ascent_shared::Problem;

    /// The layouts resolved here add up to the simulator's own decision-vector dimension
    /// (`AscentProblem::new`) for every phase and a mission with per-phase overrides.
    #[test]
    fn leg_layouts_match_the_simulator_dimension() {
        for phase in [
            Phase::TakeOff,
            Phase::Acceleration,
            Phase::PullUp,
            Phase::Mission,
        ] {
            let cfg = AscentConfig::for_phase(phase);
            let dim = AscentProblem::new(cfg.clone()).unwrap().bounds().dim();
            let l = leg_layouts(&cfg, phase, dim).expect("layout adds up");
            assert_eq!(l.len(), if phase == Phase::Mission { 3 } else { 1 });
            assert!(leg_layouts(&cfg, phase, dim + 1).is_none());
        }
        let mut cfg = AscentConfig::for_phase(Phase::Mission);
        cfg.parameter_set = Some("alpha-phi-eps".into());
        cfg.acceleration = Some(ascent_shared::ascent::PhaseOverride {
            nodes: Some(5),
            parameter_set: Some("alpha-law".into()),
            ..Default::default()
        });
        let dim = AscentProblem::new(cfg.clone()).unwrap().bounds().dim();
        let l = leg_layouts(&cfg, Phase::Mission, dim).expect("layout adds up");
        assert_eq!(l[1].1.n_nodes, 5);
        assert_eq!(l[1].2, l[0].1.dim());
    }

    /// The nodes marked on the controls are the decision vector's (E_hat_k, alpha_k in deg,
    /// phi_k) of the benchmark vector (standard problem, alpha-phi, 8 nodes), after the fixed
    /// first node at the first sample.
    #[test]
    fn nodes_are_the_decision_vector() {
        let x: Vec<f64> =
            serde_json::from_str(include_str!("../../shared/data/bench_x.json")).unwrap();
        let problem = AscentProblem::new(AscentConfig::default()).unwrap();
        let flight = problem.fly(&x).unwrap();
        let layouts = leg_layouts(problem.config(), problem.phase(), x.len()).unwrap();
        let samples: Vec<&Sample> = flight.legs[0].trajectory.samples.iter().collect();
        let c = leg_controls(&samples, Some((&layouts[0].1, &x)), "");
        assert_eq!(c.len(), 2);
        let (alpha, phi) = (&c[0], &c[1]);
        assert_eq!(alpha.2.len(), 8);
        for k in 0..7 {
            assert_eq!(alpha.2[k + 1].0, x[k]);
            assert!((alpha.2[k + 1].1 - x[7 + k].to_degrees()).abs() < 1e-12);
            assert_eq!(phi.2[k + 1], (x[k], x[14 + k]));
        }
        assert_eq!(alpha.2[0].0, samples[0].e_hat);
        assert_eq!(alpha.1.len(), samples.len());
    }
}
