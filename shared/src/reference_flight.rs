//! The MODEL.md reference flights: each phase flown with its reference guidance
//! ([`crate::guidance::reference`]) from its reference initial state.

use crate::guidance::reference::{
    AccelerationReference, MissionReference, PullUpReference, TakeOffReference,
};
use crate::guidance::Guidance;
use crate::phase::Phase;
use crate::propagation::{Simulator, Trajectory};

/// The reference guidance of `phase` (the mission switches take-off -> acceleration -> pull-up
/// at 220 m/s and 7,000 m/s).
pub fn reference_guidance(phase: Phase) -> Box<dyn Guidance + Send> {
    match phase {
        Phase::TakeOff => Box::new(TakeOffReference::new()),
        Phase::Acceleration => Box::new(AccelerationReference::new()),
        Phase::PullUp => Box::new(PullUpReference::new()),
        Phase::Mission => Box::new(MissionReference::new()),
    }
}

/// Flies the MODEL.md reference case of `phase` with its reference guidance, from
/// [`Phase::reference_initial_state`] with [`Phase::stop_conditions`]. The mission is flown as
/// take-off, acceleration and pull-up in sequence, each phase starting from the previous final
/// state; the samples are concatenated and the summary fields combined.
pub fn fly_reference(phase: Phase, sim: &Simulator) -> Trajectory {
    match phase {
        Phase::Mission => {
            let parts = [Phase::TakeOff, Phase::Acceleration, Phase::PullUp];
            let mut y = Phase::TakeOff.reference_initial_state();
            let mut total: Option<Trajectory> = None;
            for p in parts {
                let mut g = reference_guidance(p);
                let mut stop = p.stop_conditions();
                stop.e_final_j_kg = Phase::Mission.e_final_j_kg();
                let t = sim.propagate(&y, g.as_mut(), &stop);
                y = t.final_state;
                let nominal = t.stop_reason.is_nominal();
                total = Some(match total {
                    None => t,
                    Some(acc) => merge(acc, t),
                });
                if !nominal {
                    break;
                }
            }
            total.unwrap_or_else(|| {
                let mut g = reference_guidance(Phase::TakeOff);
                sim.propagate(&y, g.as_mut(), &Phase::TakeOff.stop_conditions())
            })
        }
        _ => {
            let mut g = reference_guidance(phase);
            sim.propagate(
                &phase.reference_initial_state(),
                g.as_mut(),
                &phase.stop_conditions(),
            )
        }
    }
}

fn merge(mut a: Trajectory, b: Trajectory) -> Trajectory {
    // The first sample of `b` repeats the final sample of `a`.
    let skip = usize::from(!a.samples.is_empty() && !b.samples.is_empty());
    a.samples.extend(b.samples.into_iter().skip(skip));
    a.stop_reason = b.stop_reason;
    a.final_state = b.final_state;
    a.final_sample = b.final_sample;
    a.untrimmed_time_s += b.untrimmed_time_s;
    a.max_residual_moment_nm = a.max_residual_moment_nm.max(b.max_residual_moment_nm);
    a.max_q_pa = a.max_q_pa.max(b.max_q_pa);
    a.max_qdot_w_m2 = a.max_qdot_w_m2.max(b.max_qdot_w_m2);
    a.max_n_a_g = a.max_n_a_g.max(b.max_n_a_g);
    a.max_gamma_rad = a.max_gamma_rad.max(b.max_gamma_rad);
    a.max_alt_m = a.max_alt_m.max(b.max_alt_m);
    a.liftoff_vel_m_s = a.liftoff_vel_m_s.or(b.liftoff_vel_m_s);
    a.liftoff_t_s = a.liftoff_t_s.or(b.liftoff_t_s);
    a.n_guidance_steps += b.n_guidance_steps;
    a.n_rk4_steps += b.n_rk4_steps;
    a.n_rejected_steps += b.n_rejected_steps;
    a.n_forced_steps += b.n_forced_steps;
    a.n_latch_steps += b.n_latch_steps;
    a
}
