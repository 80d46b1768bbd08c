//! Continuous guidance under an adaptive integrator (`integrator = "adaptive"`, issue #25).
//!
//! The right-hand side is that of the continuous mode ([`super::continuous`]): at every stage
//! the guidance law is evaluated from the stage's state, its algebraic loop solved, the command
//! trimmed (the elevon rate-limited from the step start), and the controller states are
//! integrated with the vehicle state. Instead of fixed RK4 steps, the flight is integrated by
//! the Dormand-Prince 5(4) pair (Dormand & Prince 1980; Hairer, Norsett & Wanner, *Solving
//! ODEs I*, section II.5, the tableau and the dense output of their `DOPRI5`):
//!
//! - **Error control.** Each step's local error is estimated by the embedded fourth-order
//!   solution and measured per component against `tolerance * (|y| + floor)` (the position
//!   and velocity as vectors: their norms; [`error_floor`]). A step is accepted when the RMS
//!   of the scaled errors is at most 1; the next step is `0.9 err^(-1/5)` times this one,
//!   between 0.2 and 5 times, at most [`AdaptiveConfig::max_step_s`]. A rejected step is
//!   retried from the same start with the controls of the start.
//! - **Events** are located on the dense output (the fourth-order continuous extension of
//!   DOPRI5) by the Illinois method: target velocity, energy and altitude, crash, fuel and
//!   gamma < 0. A tie resolves to the target stop, as in the fixed-step loops.
//! - **Kinks** (clamps, saturations, node kinks of the guidance interpolants) show up as large
//!   error estimates: the step is rejected and shrinks until it resolves them.
//! - **Samples.** Every accepted step's start is a sample (the stage at the step start is a
//!   point of the solution). When a step is longer than [`AdaptiveConfig::sample_dt_s`], the
//!   dense output adds samples at that interval, each evaluated as a stage (controls trimmed at
//!   the interpolated state), so the objectives' peaks and integrals see the flight at least at
//!   that resolution.
//!
//! Hold mode and continuous mode under RK4 are unchanged.

use super::continuous::{Hook, Stage, Z};
use super::*;
use crate::guidance::MAX_CONTROLLER_STATES;

/// How a continuous-mode flight is integrated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classic RK4 with fixed steps of `integration_dt_s` (default).
    #[default]
    Rk4,
    /// Dormand-Prince 5(4) with error control and dense output ([`AdaptiveConfig`]).
    Adaptive,
}

impl Integrator {
    /// Parses `rk4` or `adaptive`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rk4" => Ok(Self::Rk4),
            "adaptive" => Ok(Self::Adaptive),
            other => Err(format!(
                "unknown integrator `{other}` (expected rk4 or adaptive)"
            )),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Adaptive => "adaptive",
        }
    }
}

/// Settings of the adaptive integrator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveConfig {
    /// Relative local error tolerance per step (see the module documentation for the scale of
    /// each component).
    pub tolerance: f64,
    /// Largest step, s.
    pub max_step_s: f64,
    /// Largest interval between two samples, s: longer steps get samples from the dense
    /// output at this interval.
    pub sample_dt_s: f64,
}

/// Default relative tolerance of the adaptive integrator (chosen by measurement: see
/// shared/README.md "Adaptive integration").
pub const DEFAULT_TOLERANCE: f64 = 1e-7;
/// Default largest step, s.
pub const DEFAULT_MAX_STEP_S: f64 = 10.0;
/// Default largest interval between samples, s.
pub const DEFAULT_SAMPLE_DT_S: f64 = 1.0;

impl Default for AdaptiveConfig {
    fn default() -> Self {
        Self {
            tolerance: DEFAULT_TOLERANCE,
            max_step_s: DEFAULT_MAX_STEP_S,
            sample_dt_s: DEFAULT_SAMPLE_DT_S,
        }
    }
}

impl AdaptiveConfig {
    /// The first field that is not a positive finite number, with its value.
    pub fn issue(&self) -> Option<(&'static str, f64)> {
        [
            ("tolerance", self.tolerance),
            ("max_step_s", self.max_step_s),
            ("sample_dt_s", self.sample_dt_s),
        ]
        .into_iter()
        .find(|(_, v)| !(v.is_finite() && *v > 0.0))
    }
}

/// The PI controller's beta (Hairer's DOPRI5 recommends 0.04, and 0.08 where the step is
/// limited by stability).
const PI_BETA: f64 = 0.08;

/// Smallest step, s: a step this short is accepted whatever its (finite) error estimate
/// (counted in `Trajectory::n_forced_steps`); a failed stage or a non-finite state at this
/// step ends the flight.
pub const MIN_STEP_S: f64 = 1e-6;

/// Components of the flat state: r (3), v (3), mass, heat load, controller states.
const N: usize = 8 + MAX_CONTROLLER_STATES;
type Flat = [f64; N];

/// Dormand-Prince 5(4): nodes, coefficients, fifth-order weights (the last stage is FSAL: at
/// the new point), error weights (fifth minus fourth order) and the dense-output weights of
/// Hairer's `DOPRI5` (`contd5`).
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Error floors added to |y| in the error scale: velocity 100 m/s, mass 0 (it never falls
/// below the dry mass), heat load 1e6 J/m^2; the controller states' come from the law
/// (`Guidance::continuous_state_floors`). The position has none (its norm is the Earth's
/// radius or more).
const FLOOR_V_M_S: f64 = 100.0;
const FLOOR_HEAT_J_M2: f64 = 1e6;

/// The error floors of the flat state for a law with controller-state floors `z_floors`.
fn floors(z_floors: &Z) -> Flat {
    let mut f = [0.0; N];
    f[3..6].fill(FLOOR_V_M_S);
    f[7] = FLOOR_HEAT_J_M2;
    f[8..].copy_from_slice(z_floors);
    f
}

fn flat(y: &State, z: &Z) -> Flat {
    let mut f = [0.0; N];
    f[0..3].copy_from_slice(y.r_m.as_slice());
    f[3..6].copy_from_slice(y.v_m_s.as_slice());
    f[6] = y.mass_kg;
    f[7] = y.heat_load_j_m2;
    f[8..].copy_from_slice(z);
    f
}

fn unflat(f: &Flat, t_s: f64) -> (State, Z) {
    let mut z = [0.0; MAX_CONTROLLER_STATES];
    z.copy_from_slice(&f[8..]);
    (
        State {
            t_s,
            r_m: nalgebra::Vector3::new(f[0], f[1], f[2]),
            v_m_s: nalgebra::Vector3::new(f[3], f[4], f[5]),
            mass_kg: f[6],
            heat_load_j_m2: f[7],
        },
        z,
    )
}

fn dflat(s: &Stage) -> Flat {
    let d = &s.eval.d;
    let mut f = [0.0; N];
    f[0..3].copy_from_slice(d.dr.as_slice());
    f[3..6].copy_from_slice(d.dv.as_slice());
    f[6] = d.dm_kg_s;
    f[7] = d.dq_w_m2;
    f[8..].copy_from_slice(&s.dz);
    f
}

/// One attempted step: the fifth-order end point, the stage derivatives and the error norm.
struct Attempt {
    y1: Flat,
    k: [Flat; 7],
    err: f64,
}

/// RMS of the scaled error (position and velocity scaled by their norms).
fn error_norm(y0: &Flat, y1: &Flat, e: &Flat, floors: &Flat, n: usize, tol: f64) -> f64 {
    let norm3 =
        |f: &Flat, i: usize| (f[i] * f[i] + f[i + 1] * f[i + 1] + f[i + 2] * f[i + 2]).sqrt();
    let r_scale = tol * norm3(y0, 0).max(norm3(y1, 0));
    let v_scale = tol * (norm3(y0, 3).max(norm3(y1, 3)) + FLOOR_V_M_S);
    let mut sum = 0.0;
    for (i, ei) in e.iter().enumerate().take(n) {
        let sc = match i {
            0..=2 => r_scale,
            3..=5 => v_scale,
            _ => tol * (y0[i].abs().max(y1[i].abs()) + floors[i]),
        };
        let q = ei / sc;
        sum += q * q;
    }
    (sum / n as f64).sqrt()
}

/// The dense output of a step of length `h` from `y0` to `y1` at fraction `theta`.
fn dense(y0: &Flat, y1: &Flat, k: &[Flat; 7], h: f64, theta: f64, n: usize) -> Flat {
    let mut out = *y0;
    let t1 = 1.0 - theta;
    for i in 0..n {
        let r2 = y1[i] - y0[i];
        let r3 = h * k[0][i] - r2;
        let r4 = r2 - h * k[6][i] - r3;
        let mut r5 = 0.0;
        for (j, dj) in D.iter().enumerate() {
            r5 += dj * k[j][i];
        }
        r5 *= h;
        out[i] = y0[i] + theta * (r2 + t1 * (r3 + theta * (r4 + t1 * r5)));
    }
    out
}

/// Samples of one propagation: recording, the observer, the extrema and the untrimmed time.
struct Sampler {
    every: Option<usize>,
    index: usize,
    /// Time and untrimmed flag of the previous sample.
    prev: Option<(f64, bool)>,
}

impl Simulator {
    pub(super) fn run_adaptive(
        &self,
        initial: &State,
        guidance: &mut dyn Guidance,
        stop: &StopConditions,
        observer: &mut dyn FnMut(&Sample),
        angles: bool,
        mut traj: Trajectory,
    ) -> Trajectory {
        let cfg = &self.config;
        let ad = cfg.adaptive;
        if let Some((k, v)) = ad.issue() {
            return self.fail(
                traj,
                format!("adaptive integrator: {k} = {v} must be positive and finite"),
            );
        }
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
        let n = 8 + nz;
        let err_floors = {
            let mut zf: Z = [1.0; MAX_CONTROLLER_STATES];
            guidance.continuous_state_floors(&mut zf[..nz]);
            floors(&zf)
        };
        let mut sampler = Sampler {
            every: match cfg.record {
                RecordMode::Every(k) => Some(k.max(1)),
                RecordMode::None => None,
            },
            index: 0,
            prev: None,
        };
        let angles = angles || sampler.every.is_some();
        if sampler.every.is_some() {
            let est = (cfg.max_time_s.max(0.0) / ad.sample_dt_s) as usize + 2;
            traj.samples.reserve(est.min(50_000));
        }
        let t_end = initial.t_s + cfg.max_time_s.max(0.0);
        let mut h = cfg.integration_dt_s.min(ad.max_step_s);
        let (mut y, mut flags, mut held, z) =
            match self.continuous_start(initial, guidance, stop, nz, h) {
                Ok(v) => v,
                Err(reason) => return self.fail(traj, reason),
            };
        let mut z = z;
        // The previous accepted step's error (PI control).
        let mut err_prev = 1e-4f64;
        let mut last: Option<Sample> = None;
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
                h,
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
            self.push_sample(&mut traj, &mut sampler, observer, &sample);
            last = Some(sample);

            let remaining = t_end - y.t_s;
            if remaining <= 1e-12 {
                return self.finish(traj, y, held, flags, stop, StopReason::TimeLimit, true);
            }
            let held_k1 = held;
            let y0 = flat(&y, &z);
            // Attempts from y until one meets the tolerance.
            let mut rejected = false;
            let (att, h_used, h_next) = loop {
                let h_try = h.min(remaining).min(ad.max_step_s);
                held = held_k1;
                let att = self.dp_attempt(
                    &y,
                    &y0,
                    nz,
                    &k1,
                    &mut held,
                    guidance,
                    flags,
                    stop,
                    h_try,
                    &err_floors,
                );
                let err = match &att {
                    Ok(a) if a.y1[..n].iter().all(|v| v.is_finite()) && a.err.is_finite() => a.err,
                    _ => f64::INFINITY,
                };
                // At the smallest step a finite error is accepted: a right-hand side that jumps
                // (a conditional integrator switching, a clamp) has a local error that shrinks
                // only like h, and a tight tolerance may never be met across the jump.
                let forced = err.is_finite() && err > 1.0 && h_try <= MIN_STEP_S;
                if forced {
                    traj.n_forced_steps += 1;
                }
                let att = match att {
                    Ok(a) if err <= 1.0 || forced => {
                        // PI step control (Gustafsson; Hairer's DOPRI5 with beta = PI_BETA):
                        // damps the accept-reject cycles where the step is limited by
                        // stability (the closed-loop alpha lag) rather than accuracy.
                        let grow = if forced {
                            1.0
                        } else {
                            let e = err.max(1e-10);
                            let g = 0.9 * e.powf(-(0.2 - 0.75 * PI_BETA)) * err_prev.powf(PI_BETA);
                            let g = g.clamp(0.2, 5.0);
                            if rejected {
                                g.min(1.0)
                            } else {
                                g
                            }
                        };
                        err_prev = err.max(1e-4);
                        break (a, h_try, h_try * grow);
                    }
                    other => other,
                };
                traj.n_rejected_steps += 1;
                rejected = true;
                let shrink = if err.is_finite() {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 1.0)
                } else {
                    0.25
                };
                h = (h_try * shrink).max(MIN_STEP_S);
                if h_try <= MIN_STEP_S {
                    let reason = match att {
                        Err(e) => e,
                        Ok(_) => format!(
                            "the state is not finite after an adaptive step of {MIN_STEP_S} s from t = {:.3} s",
                            y.t_s
                        ),
                    };
                    return self.finish_failed(traj, y, held_k1, flags, stop, last, reason);
                }
            };
            traj.n_rk4_steps += 1;
            let t0 = y.t_s;
            let (mut y_new, mut z_new) = unflat(&att.y1, t0 + h_used);
            // A latch of the law that switches inside the step ends the step there.
            let mut theta_end = 1.0;
            if self
                .latch_value(&y_new, held, guidance, flags, stop, h_used)
                .is_some_and(|g| g > 0.0)
            {
                let fa = self
                    .latch_value(&y, held_k1, guidance, flags, stop, h_used)
                    .unwrap_or(-1.0);
                if fa <= 0.0 {
                    let mut g = |theta: f64| -> f64 {
                        let (s, _) = unflat(
                            &dense(&y0, &att.y1, &att.k, h_used, theta, n),
                            t0 + theta * h_used,
                        );
                        self.latch_value(&s, held_k1, guidance, flags, stop, h_used)
                            .unwrap_or(f64::NAN)
                    };
                    // The end of the final bracket, moved on until the value is > 0 (a
                    // latch's condition is strict: q < 2,500 Pa switches, q = 2,500 Pa does
                    // not), so that the latch switches at the next step's start.
                    theta_end = illinois(fa, &mut g, ZeroExit::Bracket);
                    let mut nudge = 1e-12;
                    while theta_end < 1.0 {
                        let v = g(theta_end);
                        if v > 0.0 {
                            break;
                        }
                        theta_end = (theta_end + nudge).min(1.0);
                        nudge *= 4.0;
                    }
                    if theta_end < 1.0 {
                        (y_new, z_new) = unflat(
                            &dense(&y0, &att.y1, &att.k, h_used, theta_end, n),
                            t0 + theta_end * h_used,
                        );
                        traj.n_latch_steps += 1;
                    }
                }
            }
            let kin = Kinematics::of(&y_new);
            let any_hit = EVENTS.iter().any(|&ev| {
                event_value_kin(ev, &kin, y_new.mass_kg, stop, &flags).is_some_and(|g| g >= 0.0)
            });
            let mut first: Option<(f64, Event)> = None;
            for ev in EVENTS.into_iter().filter(|_| any_hit) {
                if event_value_kin(ev, &kin, y_new.mass_kg, stop, &flags).is_some_and(|g| g >= 0.0)
                {
                    let theta = theta_end
                        * self.locate_dense(ev, &y, &y0, &att, h_used, theta_end, n, stop, &flags);
                    if first.is_none_or(|(t0, _)| theta < t0) {
                        first = Some((theta, ev));
                    }
                }
            }
            let t_stop = first.map_or(t0 + theta_end * h_used, |(theta, _)| {
                t0 + theta.min(theta_end) * h_used
            });
            // Samples inside the step from the dense output, before the stop.
            let mut ts = t0 + ad.sample_dt_s;
            while ts < t_stop - 1e-9 {
                let theta = (ts - t0) / h_used;
                let (ys, zs) = unflat(&dense(&y0, &att.y1, &att.k, h_used, theta, n), ts);
                let mut hd = held_k1;
                let mut fl = flags;
                let act = Some(ElevonActuator {
                    from_deg: held_k1.elevon_deg,
                    max_move_deg: ELEVON_RATE_DEG_S * theta * h_used,
                });
                let mut scratch = Trajectory::empty();
                if let Ok(st) = self.stage(
                    &ys,
                    &zs,
                    nz,
                    &mut hd,
                    guidance,
                    &mut fl,
                    stop,
                    h_used,
                    Hook::None,
                    &mut scratch,
                    true,
                    act,
                ) {
                    let s = self.sample(&ys, &st.sph, &hd, &st.eval, st.e_hat, flags.on_ground);
                    if s.is_finite() {
                        self.push_sample(&mut traj, &mut sampler, observer, &s);
                        last = Some(s);
                    }
                }
                ts += ad.sample_dt_s;
            }
            if let Some((theta, ev)) = first {
                let (y_end, z_end) = if theta >= theta_end {
                    (y_new, z_new)
                } else {
                    unflat(&dense(&y0, &att.y1, &att.k, h_used, theta, n), t_stop)
                };
                // The controls at the stop: a stage at the stop state.
                let mut hd = held_k1;
                let mut fl = flags;
                let act = Some(ElevonActuator {
                    from_deg: held_k1.elevon_deg,
                    max_move_deg: ELEVON_RATE_DEG_S * theta.min(theta_end) * h_used,
                });
                let mut scratch = Trajectory::empty();
                if self
                    .stage(
                        &y_end,
                        &z_end,
                        nz,
                        &mut hd,
                        guidance,
                        &mut fl,
                        stop,
                        h_used,
                        Hook::None,
                        &mut scratch,
                        false,
                        act,
                    )
                    .is_err()
                {
                    hd = held;
                }
                self.close_untrimmed(&mut traj, &sampler, t_stop);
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
            elevon_prev = Some((held_k1.elevon_deg, theta_end * h_used));
            y = y_next;
            z = z_new;
            h = h_next;
            if t_end - y.t_s <= 1e-12 {
                self.close_untrimmed(&mut traj, &sampler, y.t_s);
                return self.finish(traj, y, held, flags, stop, StopReason::TimeLimit, true);
            }
        }
    }

    /// Records a sample: extrema, observer, stored samples, and the untrimmed time of the
    /// interval since the previous sample.
    fn push_sample(
        &self,
        traj: &mut Trajectory,
        sampler: &mut Sampler,
        observer: &mut dyn FnMut(&Sample),
        s: &Sample,
    ) {
        self.close_untrimmed(traj, sampler, s.t_s);
        sampler.prev = Some((s.t_s, s.residual_moment_nm.abs() > UNTRIMMED_MOMENT_NM));
        self.account(traj, s);
        observer(s);
        if let Some(k) = sampler.every {
            if sampler.index.is_multiple_of(k) {
                traj.samples.push(*s);
            }
        }
        sampler.index += 1;
        traj.n_guidance_steps += 1;
    }

    /// Adds the time since the previous sample to the untrimmed time if that sample was
    /// untrimmed.
    fn close_untrimmed(&self, traj: &mut Trajectory, sampler: &Sampler, t_s: f64) {
        if let Some((tp, true)) = sampler.prev {
            traj.untrimmed_time_s += (t_s - tp).max(0.0);
        }
    }

    /// One Dormand-Prince step of length `h` from `y` (flat `y0`) with the stage `k1` at `y`;
    /// `held` holds the controls after `k1` and is updated by the stages.
    #[allow(clippy::too_many_arguments)]
    fn dp_attempt(
        &self,
        y: &State,
        y0: &Flat,
        nz: usize,
        k1: &Stage,
        held: &mut Held,
        guidance: &mut dyn Guidance,
        flags: Flags,
        stop: &StopConditions,
        h: f64,
        fl_floors: &Flat,
    ) -> Result<Attempt, String> {
        let n = 8 + nz;
        let mut fl = flags;
        let mut scratch = Trajectory::empty();
        let from_deg = held.elevon_deg;
        let mut k = [[0.0; N]; 7];
        k[0] = dflat(k1);
        let mut yi = *y0;
        for s in 1..7 {
            yi = *y0;
            for (j, a) in A[s].iter().enumerate().take(s) {
                if *a != 0.0 {
                    for i in 0..n {
                        yi[i] += h * a * k[j][i];
                    }
                }
            }
            let (ys, zs) = unflat(&yi, y.t_s + C[s] * h);
            let st = self.stage(
                &ys,
                &zs,
                nz,
                held,
                guidance,
                &mut fl,
                stop,
                h,
                Hook::None,
                &mut scratch,
                false,
                Some(ElevonActuator {
                    from_deg,
                    max_move_deg: ELEVON_RATE_DEG_S * C[s] * h,
                }),
            )?;
            k[s] = dflat(&st);
        }
        // The seventh stage's point is the fifth-order solution (A[6] = B).
        let y1 = yi;
        let mut e = [0.0; N];
        for i in 0..n {
            let mut s = 0.0;
            for (j, ej) in E.iter().enumerate() {
                s += ej * k[j][i];
            }
            e[i] = h * s;
        }
        let err = error_norm(y0, &y1, &e, fl_floors, n, self.config.adaptive.tolerance);
        Ok(Attempt { y1, k, err })
    }

    /// The law's latch event value at `y` (forces of the controls `held`), if it has one.
    #[allow(clippy::too_many_arguments)]
    fn latch_value(
        &self,
        y: &State,
        held: Held,
        guidance: &dyn Guidance,
        flags: Flags,
        stop: &StopConditions,
        h: f64,
    ) -> Option<f64> {
        let mut hd = held;
        let input = self.input_at(
            y,
            &mut hd,
            &held,
            flags,
            stop,
            h,
            guidance,
            guidance.needs_angles(),
        );
        guidance.continuous_latch_event(&input)
    }

    /// Theta in (0, 1] at which `ev` occurs within the first `theta_max` of an accepted step
    /// (as a fraction of that part), on the dense output.
    #[allow(clippy::too_many_arguments)]
    fn locate_dense(
        &self,
        ev: Event,
        y: &State,
        y0: &Flat,
        att: &Attempt,
        h: f64,
        theta_max: f64,
        n: usize,
        stop: &StopConditions,
        flags: &Flags,
    ) -> f64 {
        let fa = match self.event_value(ev, y, stop, flags) {
            Some(v) => v,
            None => return 1.0,
        };
        if fa >= 0.0 {
            return 0.0;
        }
        let mut g = |theta: f64| -> f64 {
            let th = theta * theta_max;
            let (s, _) = unflat(&dense(y0, &att.y1, &att.k, h, th, n), y.t_s + th * h);
            self.event_value(ev, &s, stop, flags).unwrap_or(0.0)
        };
        illinois(fa, &mut g, ZeroExit::Iterate)
    }
}
