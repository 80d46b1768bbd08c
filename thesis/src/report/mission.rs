//! The complete-mission bottom line of the report (thesis section 7.7.4):
//!
//! 1. the thesis's arithmetic: the fuel of the most efficient run of each flight phase added up,
//!    subtracted from the take-off mass, minus the dry mass (no circularisation burn);
//! 2. the same with the circularisation burn at 408 km from the pull-up's final state, at the
//!    relative circular velocity (Eq 3.11-3.14; `ascent_shared::objectives`);
//! 3. the three phases' decision vectors flown chained by the simulator as one mission
//!    (`phase = "mission"`: every leg starts from the previous leg's final state), which the
//!    thesis did not do, with the payload of the mission problem (burn included).

use crate::report::common::{fval, num, run_phase, RunView, Views};
use anyhow::{anyhow, Context, Result};
use ascent_shared::ascent::{AscentConfig, AscentProblem, Flight, PhaseOverride};
use ascent_shared::env::constants::{M0_TAKEOFF_KG, M_DRY_KG, ROCKET_ISP_S};
use ascent_shared::objectives::{circularisation_delta_v_m_s, payload_kg};
use ascent_shared::phase::Phase;
use ascent_shared::propagation::ORBIT_ALT_M;
use ascent_shared::Bounds;
use std::fmt::Write as _;

/// The thesis's mission figures (section 7.7.4, thesis lines 3329-3331), used when the
/// catalogue's `[thesis]` table does not give them.
pub const THESIS_TOTAL_FUEL_KG: f64 = 76_710.0;
pub const THESIS_PAYLOAD_KG: f64 = 401.0;

/// The chosen run of each phase.
pub struct PhasePick<'v, 'a> {
    pub phase: Phase,
    pub run: &'v RunView<'a>,
    /// True when no flight-phase case of the phase was stored and the run is of another case
    /// of the same phase (e.g. the standard acceleration problem).
    pub substitute: bool,
}

/// Picks the most efficient run of each phase among the flight-phase cases (groups naming a
/// phase): the good/feasible competitive individual with the least fuel (as
/// [`crate::report::best_run`]).
pub fn pick_phases<'v, 'a>(v: &Views<'v, 'a>) -> Vec<PhasePick<'v, 'a>> {
    let mut out = Vec::new();
    for phase in [Phase::TakeOff, Phase::Acceleration, Phase::PullUp] {
        let of = |phase_group: bool| -> Vec<&'v RunView<'a>> {
            v.cat
                .cases
                .iter()
                .filter(|c| c.group.to_ascii_lowercase().contains("phase") == phase_group)
                .flat_map(|c| v.runs(&c.id).iter())
                .filter(|r| run_phase(r.run) == Some(phase) && r.fin.is_some())
                .collect()
        };
        let mut runs = of(true);
        let mut substitute = false;
        if runs.is_empty() {
            // No flight-phase case of this phase is stored (e.g. the quick set has no
            // acceleration-phase case): take the runs of the other cases of the same phase.
            runs = of(false);
            substitute = !runs.is_empty();
        }
        let owned: Vec<&RunView> = runs.clone();
        // best_run wants a slice of RunView; compare through indices.
        let idx = {
            let key = |r: &RunView| {
                let ok = r.comp_ind().is_some_and(|i| i.feasible) || r.good();
                let fuel = r.fin.map_or(f64::INFINITY, |f| f.fuel_kg);
                let q = r.comp_raw("f1").max(0.0) + r.comp_raw("f2");
                (if ok { 0 } else { 1 }, if ok { fuel } else { q })
            };
            (0..owned.len()).min_by(|&a, &b| {
                let (ka, kb) = (key(owned[a]), key(owned[b]));
                ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
            })
        };
        if let Some(i) = idx {
            out.push(PhasePick {
                phase,
                run: runs[i],
                substitute,
            });
        }
    }
    out
}

/// The mission problem whose legs are the phase problems of `picks` (parameter set, nodes,
/// control bounds, initial controls, fixed F_TVC per leg; take-off initial state, pull-up
/// target, constraints and propagation of the phase problems), with the concatenated bounds.
pub fn chained_problem(picks: &[PhasePick]) -> Result<(AscentProblem, Vec<f64>)> {
    let get = |p: Phase| {
        picks
            .iter()
            .find(|k| k.phase == p)
            .ok_or_else(|| anyhow!("no run of the {:?} phase", p))
    };
    let (t, a, u) = (
        get(Phase::TakeOff)?,
        get(Phase::Acceleration)?,
        get(Phase::PullUp)?,
    );
    let (pt, pa, pu) = (prob(t)?, prob(a)?, prob(u)?);
    let ov = |c: &AscentConfig| PhaseOverride {
        parameter_set: c.parameter_set.clone(),
        nodes: c.nodes,
        bounds: c.bounds.clone(),
        initial_controls: c.initial_controls.clone(),
        fixed_ftvc: c.fixed_ftvc,
    };
    let ca = pa.config();
    let cfg = AscentConfig {
        phase: "mission".into(),
        initial_state: pt.config().initial_state,
        target: pu.config().target,
        constraints: ca.constraints,
        aero: ca.aero,
        propagation: ca.propagation,
        take_off: Some(ov(pt.config())),
        acceleration: Some(ov(ca)),
        pull_up: Some(ov(pu.config())),
        ..AscentConfig::default()
    };
    let mut problem = AscentProblem::new(cfg).context("mission problem")?;
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    let mut x = Vec::new();
    for (k, p) in [(t, pt), (a, pa), (u, pu)] {
        let b = ascent_shared::Problem::bounds(p);
        lower.extend_from_slice(&b.lower);
        upper.extend_from_slice(&b.upper);
        let ind = k
            .run
            .comp_ind()
            .ok_or_else(|| anyhow!("{}: no competitive individual", k.run.label()))?;
        x.extend_from_slice(&ind.x);
    }
    problem = problem
        .with_bounds(Bounds { lower, upper })
        .map_err(|e| anyhow!("mission bounds: {e}"))?;
    Ok((problem, x))
}

fn prob<'p>(k: &'p PhasePick) -> Result<&'p AscentProblem> {
    k.run
        .problem
        .as_ref()
        .ok_or_else(|| anyhow!("{}: no ascent problem", k.run.label()))
}

/// Flies the chained mission.
pub fn fly_chained(picks: &[PhasePick]) -> Result<(AscentProblem, Flight)> {
    let (problem, x) = chained_problem(picks)?;
    let f = problem
        .fly(&x)
        .map_err(|e| anyhow!("flying the chained mission: {e}"))?;
    Ok((problem, f))
}

pub fn section_mission(v: &Views) -> String {
    let mut s = String::from("## The complete mission (section 7.7.4)\n\n");
    let picks = pick_phases(v);
    if picks.len() < 3 {
        let have: Vec<String> = picks.iter().map(|p| p.run.label()).collect();
        let _ = writeln!(
            s,
            "Not run yet: needs a stored run of the take-off, acceleration and pull-up phase cases \
             (have: {}).\n",
            if have.is_empty() { "none".into() } else { have.join(", ") }
        );
        return s;
    }
    let th_fuel = v
        .cat
        .thesis_f64("mission_fuel_kg")
        .unwrap_or(THESIS_TOTAL_FUEL_KG);
    let th_pl = v
        .cat
        .thesis_f64("mission_payload_kg")
        .unwrap_or(THESIS_PAYLOAD_KG);
    s.push_str(
        "The most efficient run of each phase (least fuel among the good or feasible competitive \
         individuals):\n\n",
    );
    s.push_str("| phase | run | fuel [kg] | final h [m] | final V [m/s] | final γ [deg] | final m [kg] | f[2] |\n");
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    let mut total = 0.0;
    for p in &picks {
        let f = p.run.fin.expect("picked runs are re-flown");
        total += f.fuel_kg;
        let _ = writeln!(
            s,
            "| {} | {}{} | {} | {} | {} | {} | {} | {} |",
            ascent_shared::ascent::phase_name(p.phase),
            p.run.label(),
            if p.substitute {
                " (substitute: no flight-phase case of this phase stored)"
            } else {
                ""
            },
            num(f.fuel_kg, 0),
            num(f.h_m, 0),
            num(f.v_m_s, 1),
            num(f.gamma_deg, 2),
            num(f.m_kg, 0),
            fval(p.run.comp_raw("f2"))
        );
    }
    s.push('\n');
    let m_f = M0_TAKEOFF_KG - total;
    let pl_thesis_way = m_f - M_DRY_KG;
    let last = picks[2].run.fin.expect("re-flown");
    let dv = circularisation_delta_v_m_s(
        last.h_m,
        last.v_m_s,
        last.gamma_deg.to_radians(),
        ORBIT_ALT_M,
    );
    let pl_burn = payload_kg(m_f, dv, M_DRY_KG, ROCKET_ISP_S);
    let _ = writeln!(
        s,
        "1. **The thesis's arithmetic** (fuel added up, no burn): {} kg of fuel; {} − {} = {} kg \
         at the end; payload {} − {} (dry) = **{} kg** (thesis: {} kg of fuel, {} kg payload).",
        num(total, 0),
        num(M0_TAKEOFF_KG, 0),
        num(total, 0),
        num(m_f, 0),
        num(m_f, 0),
        num(M_DRY_KG, 0),
        num(pl_thesis_way, 0),
        num(th_fuel, 0),
        num(th_pl, 0)
    );
    let _ =
        writeln!(
        s,
        "2. **With the circularisation burn** at 408 km from the pull-up's final state (h {} m, \
         V {} m/s, γ {} deg) to the relative circular velocity {} m/s (Eq 3.11-3.14, Isp {} s): \
         ΔV = {} m/s, payload = **{} kg**.",
        num(last.h_m, 0),
        num(last.v_m_s, 1),
        num(last.gamma_deg, 2),
        num(ascent_shared::env::relative_circular_speed_m_s(ORBIT_ALT_M), 1),
        num(ROCKET_ISP_S, 0),
        num(dv, 1),
        num(pl_burn, 0)
    );
    match fly_chained(&picks) {
        Ok((_, flight)) => {
            let ev = &flight.evaluation;
            let raw = ev.raw_objectives();
            let legs: Vec<String> = flight
                .legs
                .iter()
                .map(|l| {
                    let fs = &l.trajectory.final_sample;
                    format!(
                        "{} ends {:?} at h {} m, V {} m/s, γ {} deg, m {} kg",
                        ascent_shared::ascent::phase_name(l.phase),
                        l.trajectory.stop_reason,
                        num(fs.alt_m, 0),
                        num(fs.vel_m_s, 1),
                        num(fs.gamma_rad.to_degrees(), 2),
                        num(fs.mass_kg, 0)
                    )
                })
                .collect();
            let complete = flight.legs.len() == 3;
            let _ = writeln!(
                s,
                "3. **Flown chained** (each phase's decision vector from the previous phase's final \
                 state, `phase = \"mission\"`): {}. {}Fuel {} kg, final mass {} kg, ΔV_circ {} m/s, \
                 payload **{} kg**; max q {} kPa, max Qdot {} kW/m², max n_a {} g; {}.\n",
                legs.join("; "),
                if complete {
                    ""
                } else {
                    "The chain stops at the first leg that misses its target (the payload is then that of an incomplete flight). "
                },
                num(raw.fuel_kg, 0),
                num(raw.m_f_kg, 0),
                num(raw.dv_circ_m_s, 1),
                num(raw.payload_kg, 0),
                num(raw.max_q_pa / 1e3, 1),
                num(raw.max_qdot_w_m2 / 1e3, 0),
                num(raw.max_n_a_g, 2),
                if ev.feasible {
                    "feasible (every target reached, no path-constraint violation, payload ≥ 0)"
                } else {
                    "not feasible as a whole (a target missed, a path constraint violated or payload < 0)"
                }
            );
            let _ = writeln!(
                s,
                "The differences between 1 and 3 are the state jumps at the phase boundaries that the \
                 thesis accepted (its phases start from fixed reference states, not from the previous \
                 phase's final state).\n"
            );
        }
        Err(e) => {
            let _ = writeln!(s, "3. Flown chained: could not be flown: {e:#}.\n");
        }
    }
    s
}
