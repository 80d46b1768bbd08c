//! Reference guidance of each phase, exactly as MODEL.md "Reference guidance" specifies it:
//! closed-loop gamma-alpha steering (thesis Eq 4.33-4.34, solved through the trimmed force
//! model instead of the printed gains, whose K_gamma3 lacks m V and has the wrong sign), the
//! throttle law (Eq 4.36-4.40), a constraint-holding commanded flight-path angle for the
//! acceleration phase, the runway roll of the take-off (in the propagator) and the pull-up check
//! schedule of Table 6.1 row 1.

use super::interface::{Guidance, GuidanceCommand, GuidanceInput, ThrottleCommand};
use super::throttle::{ThrottleLaw, ThrottleLimits};
use crate::env::constants::{G0_M_S2, OMEGA_E_RAD_S};
use crate::guidance::throttle::INTEGRAL_FLOORS;
use crate::vehicle::{TrimInput, TvcMode, S_REF_M2};

/// Proportional and integral gains of Eq 4.33 (Mooij 1998), 1/s and 1/s^2.
pub const K_GAMMA_P: f64 = 2.0;
pub const K_GAMMA_I: f64 = 1.8;
/// Half-width of the central difference for F_alpha, rad (0.1 deg).
pub const F_ALPHA_STEP_RAD: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Floor of F_alpha as a fraction of (q S + T), per rad.
pub const F_ALPHA_FLOOR: f64 = 0.2;

/// Gamma-alpha steering: gamma_dot_c = K_p e + K_i int(e dt), e = gamma_c - gamma, integral frozen
/// while alpha is saturated in the direction of e; then m V gamma_dot_c = F(alpha) + G solved by
/// one Newton step from the previous alpha, F(alpha) = q S CL_trim(alpha) + T sin(alpha -
/// eps_T(alpha)), G = m(-g cos gamma + V^2/r cos gamma + 2 omega V cos(lat) sin(chi) +
/// omega^2 r cos(lat)(cos(lat) cos gamma + sin(lat) sin gamma cos chi)) (equator, east:
/// MODEL.md's G).
#[derive(Clone, Copy, Debug)]
pub struct GammaAlphaSteering {
    pub integral_rad_s: f64,
    pub alpha_prev_rad: f64,
    pub alpha_min_rad: f64,
    pub alpha_max_rad: f64,
    pub tvc: TvcMode,
}

impl GammaAlphaSteering {
    pub fn new(alpha0_rad: f64, tvc: TvcMode) -> Self {
        Self {
            integral_rad_s: 0.0,
            alpha_prev_rad: alpha0_rad,
            alpha_min_rad: 0.0,
            alpha_max_rad: 12f64.to_radians(),
            tvc,
        }
    }

    /// F(alpha) of MODEL.md, N.
    pub fn f_alpha(&self, u: &GuidanceInput<'_>, alpha: f64, thrust_n: f64) -> f64 {
        let tr = u.vehicle.trim(&TrimInput {
            mach: u.mach,
            alpha_rad: alpha,
            q_pa: u.q_pa,
            thrust_n,
            mass_kg: u.mass_kg,
            tvc: self.tvc,
        });
        let eps = if self.tvc == TvcMode::Off {
            0.0
        } else {
            tr.eps_t_rad
        };
        u.q_pa * S_REF_M2 * tr.cl + thrust_n * (alpha - eps).sin()
    }

    /// Commanded angle of attack for the commanded flight-path angle `gamma_c` and the thrust
    /// `thrust_n` that will be held over the step.
    pub fn alpha_command(&mut self, u: &GuidanceInput<'_>, gamma_c: f64, thrust_n: f64) -> f64 {
        let s = &u.sph;
        let e = gamma_c - s.gamma_rad;
        let a0 = self.alpha_prev_rad;
        let sat_up = a0 >= self.alpha_max_rad - 1e-12 && e > 0.0;
        let sat_dn = a0 <= self.alpha_min_rad + 1e-12 && e < 0.0;
        if !(sat_up || sat_dn) {
            self.integral_rad_s += e * u.dt_s;
        }
        let gdot_c = K_GAMMA_P * e + K_GAMMA_I * self.integral_rad_s;
        let m = u.mass_kg;
        let v = s.vel_m_s;
        let r = u.radius_m;
        let (sg, cg) = s.gamma_rad.sin_cos();
        let (sl, cl) = s.lat_rad.sin_cos();
        let (sc, cc) = s.chi_rad.sin_cos();
        let w = OMEGA_E_RAD_S;
        let g_term = m
            * (-u.gravity_m_s2 * cg
                + v * v / r * cg
                + 2.0 * w * v * cl * sc
                + w * w * r * cl * (cl * cg + sl * sg * cc));
        let f0 = self.f_alpha(u, a0, thrust_n);
        let fp = self.f_alpha(u, a0 + F_ALPHA_STEP_RAD, thrust_n);
        let fm = self.f_alpha(u, a0 - F_ALPHA_STEP_RAD, thrust_n);
        let floor = F_ALPHA_FLOOR * (u.q_pa * S_REF_M2 + thrust_n);
        let f_a = ((fp - fm) / (2.0 * F_ALPHA_STEP_RAD)).max(floor);
        let mut alpha = a0 + (m * v * gdot_c - g_term - f0) / f_a;
        if !alpha.is_finite() {
            alpha = a0;
        }
        let alpha = alpha.clamp(self.alpha_min_rad, self.alpha_max_rad);
        self.alpha_prev_rad = alpha;
        alpha
    }
}

impl GammaAlphaSteering {
    /// Continuous mode: alpha for `gamma_c` with the error integral `integral` (a controller
    /// state), linearised at the provisional alpha of the input (the previous stage's); returns
    /// alpha and d(integral)/dt (0 while alpha is saturated in the direction of e). Pure.
    pub fn alpha_command_continuous(
        &self,
        u: &GuidanceInput<'_>,
        gamma_c: f64,
        thrust_n: f64,
        integral: f64,
    ) -> (f64, f64) {
        let mut st = *self;
        st.alpha_prev_rad = u.alpha_rad;
        let e = gamma_c - u.sph.gamma_rad;
        let a0 = st.alpha_prev_rad;
        let sat_up = a0 >= st.alpha_max_rad - 1e-12 && e > 0.0;
        let sat_dn = a0 <= st.alpha_min_rad + 1e-12 && e < 0.0;
        let de = if sat_up || sat_dn { 0.0 } else { e };
        // `alpha_command` integrates e over dt before using the integral: with dt = 0 it uses
        // the integral as given.
        st.integral_rad_s = integral;
        let mut u0 = *u;
        u0.dt_s = 0.0;
        (st.alpha_command(&u0, gamma_c, thrust_n), de)
    }
}

/// Thrust at this state for an equivalence ratio.
fn thrust_for_phi(u: &GuidanceInput<'_>, phi: f64) -> f64 {
    u.vehicle
        .engine
        .evaluate(u.mach, u.sph.vel_m_s, u.q_pa, phi)
        .thrust_n
}

/// Acceleration-phase reference (MODEL.md): throttle law with phi in [0.4, 1.0], F_TVC = 0.5,
/// gamma-alpha steering towards the constraint-holding commanded flight-path angle.
#[derive(Clone, Copy, Debug)]
pub struct AccelerationReference {
    pub steering: GammaAlphaSteering,
    pub law: ThrottleLaw,
    /// Low-passed commanded flight-path angle, rad (None before the first call).
    pub gamma_c_rad: Option<f64>,
    t0_s: Option<f64>,
}

/// Initial commanded flight-path angle and fade-out parameters of the acceleration reference.
pub const GAMMA_C_INITIAL_RAD: f64 = 25.0 * std::f64::consts::PI / 180.0;
pub const GAMMA_C_FADE_S: f64 = 30.0;
pub const GAMMA_C_TAU_S: f64 = 10.0;

impl Default for AccelerationReference {
    fn default() -> Self {
        Self::new()
    }
}

impl AccelerationReference {
    pub fn new() -> Self {
        Self {
            steering: GammaAlphaSteering::new(5f64.to_radians(), TvcMode::Ftvc { fraction: 0.5 }),
            law: ThrottleLaw::new(ThrottleLimits {
                phi_min: 0.4,
                phi_max: 1.0,
                ..ThrottleLimits::default()
            }),
            gamma_c_rad: None,
            t0_s: None,
        }
    }

    /// Unfiltered commanded flight-path angle max(25 deg w(t), min(25 deg, gamma_b)), rad.
    pub fn gamma_target(&self, u: &GuidanceInput<'_>, t_phase_s: f64) -> f64 {
        let lim = &self.law.limits;
        let m = u.mass_kg;
        let v = u.sph.vel_m_s.max(1.0);
        let t1 = u.thrust_max_n;
        let d = u.drag_n;
        let a = ((0.9 * t1 - d) / m)
            .min(0.98 * G0_M_S2)
            .max((0.4 * t1 - d) / m);
        let hs = u.density_scale_height_m;
        let lq = (u.q_pa / lim.q_max_pa).ln();
        let lqd = (u.qdot_w_m2 / lim.qdot_max_w_m2).ln();
        let sin_gb = if 2.0 * lqd > lq {
            6.0 * hs * a / (v * v + 6.0 * hs * G0_M_S2) + 0.05 * 2.0 * hs * lqd.clamp(-1.0, 1.0) / v
        } else {
            2.0 * hs * a / (v * v + 2.0 * hs * G0_M_S2) + 0.05 * hs * lq.clamp(-1.0, 1.0) / v
        };
        let gamma_b = if sin_gb.is_finite() {
            sin_gb.clamp(-0.5, 0.9).asin()
        } else {
            0.0
        };
        let x = (t_phase_s / GAMMA_C_FADE_S).clamp(0.0, 1.0);
        let w = 1.0 - x * x * (3.0 - 2.0 * x);
        (GAMMA_C_INITIAL_RAD * w).max(GAMMA_C_INITIAL_RAD.min(gamma_b))
    }
}

impl Guidance for AccelerationReference {
    /// The gamma-alpha steering reads latitude and heading.
    fn needs_angles(&self) -> bool {
        true
    }

    fn command(&mut self, u: &GuidanceInput<'_>) -> GuidanceCommand {
        let t0 = *self.t0_s.get_or_insert(u.t_s);
        let phi = self.law.command(u);
        let thrust = thrust_for_phi(u, phi);
        let target = self.gamma_target(u, u.t_s - t0);
        let gc = match self.gamma_c_rad {
            None => target,
            Some(g) => g + (1.0 - (-u.dt_s / GAMMA_C_TAU_S).exp()) * (target - g),
        };
        self.gamma_c_rad = Some(gc);
        let alpha = self.steering.alpha_command(u, gc, thrust);
        GuidanceCommand {
            alpha_rad: alpha,
            throttle: ThrottleCommand::Phi(phi),
            tvc: self.steering.tvc,
        }
    }

    fn initial_command(&self) -> GuidanceCommand {
        GuidanceCommand {
            alpha_rad: self.steering.alpha_prev_rad,
            throttle: ThrottleCommand::Phi(1.0),
            tvc: self.steering.tvc,
        }
    }

    fn supports_continuous(&self) -> bool {
        true
    }

    /// `[int_q, int_qdot, int_na, int_gamma, gamma_c]`: the throttle law's integrals, the
    /// steering's, and the low-passed commanded flight-path angle (d gamma_c / dt = (target -
    /// gamma_c) / tau, the continuous form of the per-step filter).
    fn continuous_states(&self) -> usize {
        5
    }

    /// The throttle law's ([`INTEGRAL_FLOORS`]: not error-controlled), then 1 rad s and 1 rad.
    fn continuous_state_floors(&self, floors: &mut [f64]) {
        floors[..3].copy_from_slice(&INTEGRAL_FLOORS);
        floors[3..5].fill(1.0);
    }

    fn continuous_init(&mut self, u: &GuidanceInput<'_>, z: &mut [f64]) {
        self.t0_s = Some(u.t_s);
        z[4] = self.gamma_target(u, 0.0);
    }

    fn command_continuous(
        &mut self,
        u: &GuidanceInput<'_>,
        z: &[f64],
        dz: &mut [f64],
    ) -> GuidanceCommand {
        let t0 = self.t0_s.unwrap_or(u.t_s);
        let phi = self.law.command_continuous(u, &z[..3], &mut dz[..3]);
        let thrust = thrust_for_phi(u, phi);
        let target = self.gamma_target(u, u.t_s - t0);
        dz[4] = (target - z[4]) / GAMMA_C_TAU_S;
        let (alpha, de) = self
            .steering
            .alpha_command_continuous(u, z[4], thrust, z[3]);
        dz[3] = de;
        GuidanceCommand {
            alpha_rad: alpha,
            throttle: ThrottleCommand::Phi(phi),
            tvc: self.steering.tvc,
        }
    }
}

/// Take-off reference (MODEL.md): gamma-alpha steering to gamma_c = 25 deg, alpha in [0, 12]
/// deg (starting at 12 deg, Table 7.12), throttle law with phi in [0.5, 2.0], no TVC.
#[derive(Clone, Copy, Debug)]
pub struct TakeOffReference {
    pub steering: GammaAlphaSteering,
    pub law: ThrottleLaw,
    pub gamma_c_rad: f64,
}

impl Default for TakeOffReference {
    fn default() -> Self {
        Self::new()
    }
}

impl TakeOffReference {
    pub fn new() -> Self {
        Self {
            steering: GammaAlphaSteering::new(12f64.to_radians(), TvcMode::Off),
            law: ThrottleLaw::new(ThrottleLimits {
                phi_min: 0.5,
                phi_max: 2.0,
                ..ThrottleLimits::default()
            }),
            gamma_c_rad: 25f64.to_radians(),
        }
    }
}

impl Guidance for TakeOffReference {
    /// The gamma-alpha steering reads latitude and heading.
    fn needs_angles(&self) -> bool {
        true
    }

    fn command(&mut self, u: &GuidanceInput<'_>) -> GuidanceCommand {
        let phi = self.law.command(u);
        let thrust = thrust_for_phi(u, phi);
        let alpha = self.steering.alpha_command(u, self.gamma_c_rad, thrust);
        GuidanceCommand {
            alpha_rad: alpha,
            throttle: ThrottleCommand::Phi(phi),
            tvc: self.steering.tvc,
        }
    }

    fn supports_continuous(&self) -> bool {
        true
    }

    /// `[int_q, int_qdot, int_na, int_gamma]`.
    fn continuous_states(&self) -> usize {
        4
    }

    /// The throttle law's ([`INTEGRAL_FLOORS`]: not error-controlled), then 1 rad s.
    fn continuous_state_floors(&self, floors: &mut [f64]) {
        floors[..3].copy_from_slice(&INTEGRAL_FLOORS);
        floors[3] = 1.0;
    }

    fn command_continuous(
        &mut self,
        u: &GuidanceInput<'_>,
        z: &[f64],
        dz: &mut [f64],
    ) -> GuidanceCommand {
        let phi = self.law.command_continuous(u, &z[..3], &mut dz[..3]);
        let thrust = thrust_for_phi(u, phi);
        let (alpha, de) = self
            .steering
            .alpha_command_continuous(u, self.gamma_c_rad, thrust, z[3]);
        dz[3] = de;
        GuidanceCommand {
            alpha_rad: alpha,
            throttle: ThrottleCommand::Phi(phi),
            tvc: self.steering.tvc,
        }
    }

    fn initial_command(&self) -> GuidanceCommand {
        GuidanceCommand {
            alpha_rad: self.steering.alpha_prev_rad,
            throttle: ThrottleCommand::Phi(1.0),
            tvc: self.steering.tvc,
        }
    }
}

/// Pull-up check (Table 6.1 row 1, MODEL.md): alpha 6 deg and phi 1 until q < 2,500 Pa, then
/// coast with alpha 0 and no thrust; F_TVC 0 (elevons only).
#[derive(Clone, Copy, Debug)]
pub struct PullUpReference {
    pub alpha_rad: f64,
    /// Thrust command of the powered part (phi 1; Table 6.1 row 3 uses F_T = 2).
    pub throttle: ThrottleCommand,
    pub coast_below_q_pa: f64,
    /// Latched once q has dropped below the threshold.
    pub coasting: bool,
}

impl Default for PullUpReference {
    fn default() -> Self {
        Self::new()
    }
}

impl PullUpReference {
    pub fn new() -> Self {
        Self {
            alpha_rad: 6f64.to_radians(),
            throttle: ThrottleCommand::Phi(1.0),
            coast_below_q_pa: 2_500.0,
            coasting: false,
        }
    }
}

impl Guidance for PullUpReference {
    fn command(&mut self, u: &GuidanceInput<'_>) -> GuidanceCommand {
        if u.q_pa < self.coast_below_q_pa {
            self.coasting = true;
        }
        if self.coasting {
            GuidanceCommand {
                alpha_rad: 0.0,
                throttle: ThrottleCommand::Phi(0.0),
                tvc: TvcMode::Ftvc { fraction: 0.0 },
            }
        } else {
            self.initial_command()
        }
    }

    fn needs_forces(&self) -> bool {
        false
    }

    fn supports_continuous(&self) -> bool {
        true
    }

    /// The coast latch switches at the start of an integration step.
    fn continuous_step_start(&mut self, u: &GuidanceInput<'_>, _z: &[f64]) {
        if u.q_pa < self.coast_below_q_pa {
            self.coasting = true;
        }
    }

    /// The coast latch: q falling below `coast_below_q_pa`.
    fn continuous_latch_event(&self, u: &GuidanceInput<'_>) -> Option<f64> {
        (!self.coasting).then_some(self.coast_below_q_pa - u.q_pa)
    }

    fn command_continuous(
        &mut self,
        _u: &GuidanceInput<'_>,
        _z: &[f64],
        _dz: &mut [f64],
    ) -> GuidanceCommand {
        if self.coasting {
            GuidanceCommand {
                alpha_rad: 0.0,
                throttle: ThrottleCommand::Phi(0.0),
                tvc: TvcMode::Ftvc { fraction: 0.0 },
            }
        } else {
            self.initial_command()
        }
    }

    fn initial_command(&self) -> GuidanceCommand {
        GuidanceCommand {
            alpha_rad: self.alpha_rad,
            throttle: self.throttle,
            tvc: TvcMode::Ftvc { fraction: 0.0 },
        }
    }
}

/// The three reference guidances in sequence, switching at 220 m/s (take-off -> acceleration)
/// and 7,000 m/s (acceleration -> pull-up). [`crate::reference_flight::fly_reference`] flies the
/// mission phase by phase instead; this is for callers that want one propagation.
#[derive(Clone, Copy, Debug)]
pub struct MissionReference {
    pub take_off: TakeOffReference,
    pub acceleration: AccelerationReference,
    pub pull_up: PullUpReference,
    /// 0 take-off, 1 acceleration, 2 pull-up.
    pub stage: u8,
}

impl Default for MissionReference {
    fn default() -> Self {
        Self::new()
    }
}

impl MissionReference {
    pub fn new() -> Self {
        Self {
            take_off: TakeOffReference::new(),
            acceleration: AccelerationReference::new(),
            pull_up: PullUpReference::new(),
            stage: 0,
        }
    }
}

impl Guidance for MissionReference {
    /// The gamma-alpha steering reads latitude and heading.
    fn needs_angles(&self) -> bool {
        true
    }

    fn command(&mut self, u: &GuidanceInput<'_>) -> GuidanceCommand {
        if self.stage == 0 && u.sph.vel_m_s >= 220.0 {
            self.stage = 1;
        }
        if self.stage == 1 && u.sph.vel_m_s >= 7_000.0 {
            self.stage = 2;
        }
        match self.stage {
            0 => self.take_off.command(u),
            1 => self.acceleration.command(u),
            _ => self.pull_up.command(u),
        }
    }

    fn initial_command(&self) -> GuidanceCommand {
        self.take_off.initial_command()
    }
}
