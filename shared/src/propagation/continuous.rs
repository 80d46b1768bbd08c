//! Continuous guidance (`GuidanceMode::Continuous`): the guidance law and the trim are evaluated
//! at every RK4 stage from that stage's state, and the law's controller states (integrators,
//! filters) are integrated with the vehicle state by the same RK4 step. The integration step is
//! `integration_dt_s` (the guidance step is not used); a sample is recorded per step.
//!
//! Algebraic loops: a law whose command or controller derivatives depend on the forces of the
//! controls (the closed-loop steering's alpha inversion needs the lift at the current alpha,
//! the throttle law's n_a needs the drag) is solved at each stage: the input carries the forces
//! of the provisional controls (the previous stage's) at this stage's state, the command is
//! trimmed and its forces evaluated, and this repeats from the new controls until they change by
//! less than [`ALGEBRAIC_TOL`] (at most [`ALGEBRAIC_MAX_ITERATIONS`] evaluations). Taking the
//! previous stage's forces once instead lags the loop by a stage, a first-order error in the
//! step that an optimiser exploits (issue #23: a gamma-law best individual's flight time moved
//! 10 % between steps of 0.2 and 0.025 s). The closed-loop node steering makes alpha a
//! controller state ([`crate::guidance::closed_loop::ALPHA_LAG_S`]), so its command does not
//! depend on the forces and the loop settles in two or three evaluations; the throttle law's
//! n_a loop is linear in the thrust and solved in closed form within each evaluation
//! (`ThrottleLaw::command_continuous`).
//!
//! The elevon (revision 4): every stage's trim takes the root nearest the elevon at the step
//! start (`Vehicle::trim_sin_cos_continued`), and the elevon moves at most
//! [`ELEVON_RATE_DEG_S`] times the stage's time since the step start from there. A root that
//! moves slower is followed exactly; where a branch ends at a fold of the trim (near Mach 3.3
//! the moment has three roots between -3 and -13 deg), the elevon slews to the next one at
//! that rate, untrimmed meanwhile (`p_trim`). Laws that read latitude and heading
//! (`Guidance::needs_angles`) get them at every stage.
//!
//! Events, the runway, the time limit and the failure handling are those of the hold loop;
//! an event is located by re-integrating the step (guidance included) with a fraction of it.

use super::*;
use crate::env::AtmosphereSample;
use crate::guidance::MAX_CONTROLLER_STATES;

pub(super) type Z = [f64; MAX_CONTROLLER_STATES];

/// What to call on the guidance before the stage's command.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Hook {
    /// Inner stage: nothing.
    None,
    /// Start of an integration step: the latches (and lift-off from the runway).
    StepStart,
}

/// Largest number of command-trim-force evaluations per stage when the guidance law's command
/// depends on the forces of the controls (`Guidance::continuous_algebraic`).
pub const ALGEBRAIC_MAX_ITERATIONS: usize = 8;
/// The algebraic loop has converged when the controls change by less than this between two
/// evaluations: alpha and eps_T (rad), phi (dimensionless).
pub const ALGEBRAIC_TOL: f64 = 1e-9;

/// Whether the controls `held` (just commanded and trimmed) equal those the input was computed
/// from, within [`ALGEBRAIC_TOL`].
fn loop_converged(input: &GuidanceInput<'_>, held: &Held) -> bool {
    (held.alpha_rad - input.alpha_rad).abs() <= ALGEBRAIC_TOL
        && (held.eps_t_rad - input.eps_t_rad).abs() <= ALGEBRAIC_TOL
        && (held.phi - input.phi).abs() <= ALGEBRAIC_TOL
}

/// One stage's result.
pub(super) struct Stage {
    pub(super) eval: Eval,
    pub(super) sph: SphericalState,
    pub(super) e_hat: f64,
    pub(super) dz: Z,
}

impl Simulator {
    pub(super) fn run_continuous(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
        observer: &mut dyn FnMut(&Sample),
        angles: bool,
        mut traj: Trajectory,
    ) -> Trajectory {
        let cfg = &self.config;
        if !guidance.supports_continuous() {
            return self.fail(
                traj,
                "this guidance law has no continuous mode (guidance_mode = continuous)".into(),
            );
        }
        let nz = guidance.continuous_states();
        if nz > MAX_CONTROLLER_STATES {
            return self.fail(
                traj,
                format!("guidance law has {nz} controller states, at most {MAX_CONTROLLER_STATES}"),
            );
        }
        let h_step = cfg.integration_dt_s;
        let every = match cfg.record {
            RecordMode::Every(n) => Some(n.max(1)),
            RecordMode::None => None,
        };
        let angles = angles || every.is_some();
        if let Some(n) = every {
            let est = (cfg.max_time_s.max(0.0) / h_step / n as f64) as usize + 2;
            traj.samples.reserve(est.min(50_000));
        }
        let t_end = initial.t_s + cfg.max_time_s.max(0.0);
        let (mut y, mut flags, mut held, z) =
            match self.continuous_start(initial, guidance, stop, nz, h_step) {
                Ok(v) => v,
                Err(reason) => return self.fail(traj, reason),
            };
        let mut z = z;
        let mut last: Option<Sample> = None;
        let mut step_index: usize = 0;
        // The elevon at the previous step start and that step's length (the rate limit of
        // the first step's start is off: its elevon is the initial trim's).
        let mut elevon_prev: Option<(f64, f64)> = None;
        loop {
            let actuator = elevon_prev.map(|(from_deg, h_prev)| ElevonActuator {
                from_deg,
                max_move_deg: ELEVON_RATE_DEG_S * h_prev,
            });
            let k1 = match self.stage(
                &y,
                &z,
                nz,
                &mut held,
                guidance,
                &mut flags,
                stop,
                h_step,
                Hook::StepStart,
                &mut traj,
                angles,
                actuator,
            ) {
                Ok(s) => s,
                Err(reason) => return self.finish_failed(traj, y, held, flags, stop, last, reason),
            };
            let sample = self.sample(&y, &k1.sph, &held, &k1.eval, k1.e_hat, flags.on_ground);
            if !sample.is_finite() {
                let reason = format!("flight quantities are not finite at t = {:.3} s", y.t_s);
                return self.finish_failed(traj, y, held, flags, stop, last, reason);
            }
            self.account(&mut traj, &sample);
            observer(&sample);
            if let Some(n) = every {
                if step_index.is_multiple_of(n) {
                    traj.samples.push(sample);
                }
            }
            last = Some(sample);
            traj.n_guidance_steps += 1;
            step_index += 1;

            let remaining = t_end - y.t_s;
            if remaining <= 1e-12 {
                return self.finish(traj, y, held, flags, stop, StopReason::TimeLimit, true);
            }
            let h = h_step.min(remaining);
            let held_k1 = held;
            elevon_prev = Some((held_k1.elevon_deg, h));
            let (y_new, z_new) =
                match self.rk4_cont(&y, &z, nz, &k1, &mut held, guidance, flags, stop, h) {
                    Ok(v) => v,
                    Err(reason) => {
                        return self.finish_failed(traj, y, held_k1, flags, stop, last, reason)
                    }
                };
            traj.n_rk4_steps += 1;
            if !y_new.is_finite() {
                let reason = format!(
                    "state became non-finite in the RK4 step from t = {:.3} s",
                    y.t_s
                );
                return self.finish_failed(traj, y, held_k1, flags, stop, last, reason);
            }
            let kin = Kinematics::of(&y_new);
            let any_hit = EVENTS.iter().any(|&ev| {
                event_value_kin(ev, &kin, y_new.mass_kg, stop, &flags).is_some_and(|g| g >= 0.0)
            });
            let mut first: Option<(f64, Event)> = None;
            for ev in EVENTS.into_iter().filter(|_| any_hit) {
                if event_value_kin(ev, &kin, y_new.mass_kg, stop, &flags).is_some_and(|g| g >= 0.0)
                {
                    let theta =
                        self.locate_cont(ev, &y, &z, nz, &k1, held_k1, guidance, flags, stop, h);
                    if first.is_none_or(|(t0, _)| theta < t0) {
                        first = Some((theta, ev));
                    }
                }
            }
            if let Some((theta, ev)) = first {
                let mut hd = held_k1;
                let y_end = if theta >= 1.0 {
                    hd = held;
                    y_new
                } else {
                    match self.rk4_cont(&y, &z, nz, &k1, &mut hd, guidance, flags, stop, theta * h)
                    {
                        Ok((ye, _)) if ye.is_finite() => ye,
                        _ => {
                            hd = held;
                            y_new
                        }
                    }
                };
                let reason = target_wins_tie(ev, &y_end, stop, &flags);
                return self.finish(traj, y_end, hd, flags, stop, reason, true);
            }
            let mut y_next = y_new;
            if stop.runway && !flags.airborne && kin.alt_m <= 0.0 {
                y_next = project_to_runway(&y_next);
                flags.on_ground = true;
            }
            if !flags.airborne && kin.alt_m > stop.liftoff_clearance_m {
                flags.airborne = true;
            }
            if !flags.gamma_armed && stop.arms_gamma_check(kin.alt_m, kin.vel_m_s) {
                flags.gamma_armed = true;
            }
            if held_k1.residual_moment_nm.abs() > UNTRIMMED_MOMENT_NM {
                traj.untrimmed_time_s += h;
            }
            y = y_next;
            z = z_new;
            if t_end - y.t_s <= 1e-12 {
                return self.finish(traj, y, held, flags, stop, StopReason::TimeLimit, true);
            }
        }
    }

    /// The start of a continuous-mode flight (RK4 or adaptive): the runway flags, the initial
    /// state (on the runway when it starts there), the trim of the law's initial command and
    /// the law's initial controller states from the input at that state.
    pub(super) fn continuous_start(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
        nz: usize,
        h: f64,
    ) -> Result<(State, Flags, Held, Z), String> {
        let (y, flags, mut held) = self.flight_start(initial, guidance, stop)?;
        let mut z: Z = [0.0; MAX_CONTROLLER_STATES];
        let input_held = held;
        let input = self.input_at(&y, &mut held, &input_held, flags, stop, h, guidance, false);
        guidance.continuous_init(&input, &mut z[..nz]);
        Ok((y, flags, held, z))
    }

    /// The guidance input at `y` from the forces of the provisional controls `held` (whose
    /// cached lift/drag nodes the force evaluation updates); the input's controls are
    /// `input_held`'s.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn input_at<'a>(
        &'a self,
        y: &State,
        held: &mut Held,
        input_held: &Held,
        flags: Flags,
        stop: &StopConditions,
        h: f64,
        guidance: &dyn Guidance,
        angles: bool,
    ) -> GuidanceInput<'a> {
        let (kin, atm) = self.stage_env(y);
        let pre = self.pre_eval(y, kin, &atm, held, flags.on_ground);
        self.stage_input(
            y,
            kin,
            &atm,
            &pre,
            input_held,
            flags.on_ground,
            stop,
            h,
            guidance,
            angles,
        )
    }

    /// Kinematics and atmosphere of a state.
    fn stage_env(&self, y: &State) -> (Kinematics, AtmosphereSample) {
        let kin = Kinematics::of(y);
        (kin, self.atmosphere.sample(kin.alt_m))
    }

    /// Forces of the held (provisional) controls at `y`.
    fn pre_eval(
        &self,
        y: &State,
        kin: Kinematics,
        atm: &AtmosphereSample,
        held: &mut Held,
        on_ground: bool,
    ) -> Eval {
        self.eval_at(
            y,
            kin,
            (atm.density_kg_m3, atm.speed_of_sound_m_s),
            held,
            on_ground,
            None,
            None,
        )
    }

    /// The guidance input at `y` from the provisional forces `pre`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn stage_input<'a>(
        &'a self,
        y: &State,
        kin: Kinematics,
        atm: &AtmosphereSample,
        pre: &Eval,
        held: &Held,
        on_ground: bool,
        stop: &StopConditions,
        h: f64,
        guidance: &dyn Guidance,
        angles: bool,
    ) -> GuidanceInput<'a> {
        let mut sph = SphericalState {
            alt_m: kin.alt_m,
            vel_m_s: kin.vel_m_s,
            gamma_rad: kin.sin_gamma.asin(),
            chi_rad: 0.0,
            lon_rad: 0.0,
            lat_rad: 0.0,
        };
        if angles {
            let full = dynamics::to_spherical(y);
            sph.chi_rad = full.chi_rad;
            sph.lon_rad = full.lon_rad;
            sph.lat_rad = full.lat_rad;
        }
        let (thrust_max_n, gravity_m_s2) = if guidance.needs_thrust_max_and_gravity() {
            (
                self.thrust_at(pre, 1.0, 1.0),
                -self.gravity(&y.r_m).dot(&pre.kin.r_hat),
            )
        } else {
            let r = pre.kin.r_m;
            (f64::NAN, crate::env::constants::MU_M3_S2 / (r * r))
        };
        GuidanceInput {
            t_s: y.t_s,
            dt_s: h,
            sph,
            radius_m: pre.kin.r_m,
            mass_kg: y.mass_kg,
            e_hat: specific_energy_j_kg(sph.alt_m, sph.vel_m_s) / stop.e_final_j_kg,
            mach: pre.mach,
            q_pa: pre.q_pa,
            qdot_w_m2: pre.qdot_w_m2,
            n_a_g: pre.n_a_g,
            density_kg_m3: atm.density_kg_m3,
            density_scale_height_m: atm.density_scale_height_m,
            gravity_m_s2,
            thrust_n: pre.forces.thrust_n,
            thrust_max_n,
            drag_n: pre.forces.drag_n,
            lift_n: pre.forces.lift_n,
            alpha_rad: held.alpha_rad,
            elevon_deg: held.elevon_deg,
            eps_t_rad: held.eps_t_rad,
            phi: held.phi,
            on_ground,
            vehicle: &self.vehicle,
        }
    }

    /// One stage at (y, z): the input from the provisional controls `held`, the command, its
    /// trim (written into `held`) and the derivative.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn stage(
        &self,
        y: &State,
        z: &Z,
        nz: usize,
        held: &mut Held,
        guidance: &mut dyn Guidance,
        flags: &mut Flags,
        stop: &StopConditions,
        h: f64,
        hook: Hook,
        traj: &mut Trajectory,
        angles: bool,
        actuator: Option<ElevonActuator>,
    ) -> Result<Stage, String> {
        let (kin, atm) = self.stage_env(y);
        let pre = self.pre_eval(y, kin, &atm, held, flags.on_ground);
        if hook == Hook::StepStart && flags.on_ground && pre.lifts_off {
            flags.on_ground = false;
            traj.liftoff_vel_m_s = Some(pre.kin.vel_m_s);
            traj.liftoff_t_s = Some(y.t_s);
        }
        let input = self.stage_input(
            y,
            kin,
            &atm,
            &pre,
            held,
            flags.on_ground,
            stop,
            h,
            guidance,
            (angles && hook == Hook::StepStart) || guidance.needs_angles(),
        );
        if hook == Hook::StepStart {
            guidance.continuous_step_start(&input, &z[..nz]);
        }
        // The command, its trim and the forces, repeated with the forces of the new controls
        // until the controls stop changing (the algebraic loop solved at this stage).
        let mut input = input;
        let mut dz: Z;
        let mut eval;
        let mut iterations = 0usize;
        loop {
            dz = [0.0; MAX_CONTROLLER_STATES];
            let cmd = guidance.command_continuous(&input, &z[..nz], &mut dz[..nz]);
            if !cmd.is_finite() || dz.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "guidance command is not finite at t = {:.3} s: {cmd:?}",
                    y.t_s
                ));
            }
            let mut engine = (0.0, 0.0);
            self.trim_at(
                y,
                &kin,
                (pre.mach, pre.q_pa),
                &cmd,
                held,
                true,
                &mut engine,
                actuator,
            );
            if !(held.elevon_deg.is_finite()
                && held.eps_t_rad.is_finite()
                && held.phi.is_finite()
                && held.throttle_factor.is_finite())
            {
                return Err(format!("trim is not finite at t = {:.3} s", y.t_s));
            }
            eval = self.eval_at(
                y,
                kin,
                (atm.density_kg_m3, atm.speed_of_sound_m_s),
                held,
                flags.on_ground,
                Some(engine),
                Some((pre.mach, pre.q_pa, pre.qdot_w_m2)),
            );
            iterations += 1;
            if !guidance.continuous_algebraic()
                || iterations >= ALGEBRAIC_MAX_ITERATIONS
                || loop_converged(&input, held)
            {
                break;
            }
            // The same state: its spherical state (angles included) is the first input's.
            let sph = input.sph;
            input = self.stage_input(
                y,
                kin,
                &atm,
                &eval,
                held,
                flags.on_ground,
                stop,
                h,
                guidance,
                false,
            );
            input.sph = sph;
        }
        Ok(Stage {
            eval,
            sph: input.sph,
            e_hat: input.e_hat,
            dz,
        })
    }

    /// One RK4 step of (y, z) with the guidance evaluated at every stage; `k1` is the stage at
    /// `y` and `held` the controls after it (updated by the stages).
    #[allow(clippy::too_many_arguments)]
    fn rk4_cont(
        &self,
        y: &State,
        z: &Z,
        nz: usize,
        k1: &Stage,
        held: &mut Held,
        guidance: &mut dyn Guidance,
        flags: Flags,
        stop: &StopConditions,
        h: f64,
    ) -> Result<(State, Z), String> {
        let mut fl = flags;
        let mut scratch = Trajectory::empty();
        // The elevon at the step start (k1's): the stages' rate limit and trim branch.
        let from_deg = held.elevon_deg;
        let actuator = |c: f64| {
            Some(ElevonActuator {
                from_deg,
                max_move_deg: ELEVON_RATE_DEG_S * c * h,
            })
        };
        let zs = |dz: &Z, f: f64| -> Z {
            let mut out = *z;
            for i in 0..nz {
                out[i] += f * dz[i];
            }
            out
        };
        let y2 = y.advanced(&k1.eval.d, 0.5 * h);
        let k2 = self.stage(
            &y2,
            &zs(&k1.dz, 0.5 * h),
            nz,
            held,
            guidance,
            &mut fl,
            stop,
            h,
            Hook::None,
            &mut scratch,
            false,
            actuator(0.5),
        )?;
        let y3 = y.advanced(&k2.eval.d, 0.5 * h);
        let k3 = self.stage(
            &y3,
            &zs(&k2.dz, 0.5 * h),
            nz,
            held,
            guidance,
            &mut fl,
            stop,
            h,
            Hook::None,
            &mut scratch,
            false,
            actuator(0.5),
        )?;
        let y4 = y.advanced(&k3.eval.d, h);
        let k4 = self.stage(
            &y4,
            &zs(&k3.dz, h),
            nz,
            held,
            guidance,
            &mut fl,
            stop,
            h,
            Hook::None,
            &mut scratch,
            false,
            actuator(1.0),
        )?;
        let y_new = dynamics::rk4_combine(y, &k1.eval.d, &k2.eval.d, &k3.eval.d, &k4.eval.d, h);
        let mut z_new = *z;
        for (i, zi) in z_new.iter_mut().enumerate().take(nz) {
            *zi += h / 6.0 * (k1.dz[i] + 2.0 * k2.dz[i] + 2.0 * k3.dz[i] + k4.dz[i]);
        }
        Ok((y_new, z_new))
    }

    /// [`Simulator::locate`] for the continuous step: theta in (0, 1] at which `ev` occurs.
    #[allow(clippy::too_many_arguments)]
    fn locate_cont(
        &self,
        ev: Event,
        y: &State,
        z: &Z,
        nz: usize,
        k1: &Stage,
        held_k1: Held,
        guidance: &mut dyn Guidance,
        flags: Flags,
        stop: &StopConditions,
        h: f64,
    ) -> f64 {
        let mut g = |theta: f64| -> f64 {
            let mut hd = held_k1;
            match self.rk4_cont(y, z, nz, k1, &mut hd, guidance, flags, stop, theta * h) {
                Ok((s, _)) => self.event_value(ev, &s, stop, &flags).unwrap_or(0.0),
                Err(_) => f64::NAN,
            }
        };
        let fa = match self.event_value(ev, y, stop, &flags) {
            Some(v) => v,
            None => return 1.0,
        };
        if fa >= 0.0 {
            return 0.0;
        }
        illinois(fa, &mut g, ZeroExit::Iterate)
    }
}

impl Trajectory {
    /// An empty trajectory (scratch for inner stages, whose lift-off bookkeeping is unused).
    pub(super) fn empty() -> Trajectory {
        Trajectory {
            samples: Vec::new(),
            stop_reason: StopReason::TimeLimit,
            final_state: State {
                t_s: 0.0,
                r_m: nalgebra::Vector3::zeros(),
                v_m_s: nalgebra::Vector3::zeros(),
                mass_kg: 0.0,
                heat_load_j_m2: 0.0,
            },
            final_sample: Sample::default(),
            untrimmed_time_s: 0.0,
            max_residual_moment_nm: 0.0,
            max_q_pa: 0.0,
            max_qdot_w_m2: 0.0,
            max_n_a_g: 0.0,
            max_gamma_rad: 0.0,
            max_alt_m: 0.0,
            liftoff_vel_m_s: None,
            liftoff_t_s: None,
            n_guidance_steps: 0,
            n_rk4_steps: 0,
            n_rejected_steps: 0,
            n_forced_steps: 0,
            n_latch_steps: 0,
        }
    }
}
