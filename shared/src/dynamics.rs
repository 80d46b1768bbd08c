//! Flight dynamics: state variables, reference frames and the translational equations of motion
//! of the thesis chapter 4 (inertial Cartesian EOM, Eq 4.21-4.24; conversions to rotating
//! spherical quantities, Eq 4.25-4.32; unit-axis rotations and frame transformations, Eq 4.1-4.18).
//!
//! Pure and allocation-free: every function here works on stack values only, so the propagator
//! can call it four times per RK4 step.
//!
//! Frames (thesis section 4.2, Mooij 1994): `I` inertial planetocentric (z = spin axis, x through
//! the zero meridian at t = 0), `R` rotating planetocentric, `V` vertical (x north, y east,
//! z down), `A` aerodynamic (x along the velocity relative to the co-rotating atmosphere, z
//! opposite to the lift), `B` body (x forward, z down), `P` propulsion (x along the thrust).
//! `c_x_y` is the matrix that maps components in frame `y` to components in frame `x`
//! (`v_x = c_x_y * v_y`), as in the thesis's `C_{x,y}`.

use crate::env::constants::{G0_M_S2, MU_M3_S2, OMEGA_E_RAD_S, R_E_M};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// E = g0 h + V^2 / 2 (Eq 4.41 with g = g0, V relative), J/kg: the energy that E_hat
/// normalises (guidance, stop conditions, the mission's leg switches).
#[inline]
pub fn specific_energy_j_kg(alt_m: f64, vel_m_s: f64) -> f64 {
    G0_M_S2 * alt_m + 0.5 * vel_m_s * vel_m_s
}

/// Inertial Cartesian state (thesis section 6.3.1: position, velocity, mass, heat load).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Time since the start of the simulation (the rotating frame coincides with the inertial
    /// frame at t = 0), s.
    pub t_s: f64,
    /// Position in the inertial frame, m.
    #[serde(with = "vec3_serde")]
    pub r_m: Vector3<f64>,
    /// Inertial velocity, m/s.
    #[serde(with = "vec3_serde")]
    pub v_m_s: Vector3<f64>,
    /// Vehicle mass, kg.
    pub mass_kg: f64,
    /// Integrated stagnation heat load, J/m^2.
    pub heat_load_j_m2: f64,
}

impl State {
    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.t_s.is_finite()
            && self.r_m.iter().all(|x| x.is_finite())
            && self.v_m_s.iter().all(|x| x.is_finite())
            && self.mass_kg.is_finite()
            && self.heat_load_j_m2.is_finite()
    }
}

/// Rotating spherical flight parameters (thesis Figure 4.1). Velocity and its angles are relative
/// to the rotating Earth (= the co-rotating atmosphere: airspeed).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SphericalState {
    /// Altitude above the sphere of radius R_E (Eq 3.3), m.
    pub alt_m: f64,
    /// Speed relative to the rotating Earth, m/s.
    pub vel_m_s: f64,
    /// Flight-path angle, positive above the local horizon, rad.
    pub gamma_rad: f64,
    /// Heading, from north positive towards east, rad (pi/2 = east).
    pub chi_rad: f64,
    /// Longitude (rotating frame), rad.
    pub lon_rad: f64,
    /// Latitude, rad.
    pub lat_rad: f64,
}

/// Earth rotation vector in the inertial frame, rad/s.
#[inline]
pub fn omega_vec() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, OMEGA_E_RAD_S)
}

/// Unit-axis rotation about x by `theta` (Eq 4.2).
pub fn c1(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

/// Unit-axis rotation about y by `theta` (Eq 4.3).
pub fn c2(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

/// Unit-axis rotation about z by `theta` (Eq 4.4).
pub fn c3(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotating -> inertial at time `t_s` (Eq 4.8).
pub fn c_i_r(t_s: f64) -> Matrix3<f64> {
    c3(-OMEGA_E_RAD_S * t_s)
}

/// Vertical -> rotating at longitude/latitude (Eq 4.9, general latitude).
pub fn c_r_v(lon_rad: f64, lat_rad: f64) -> Matrix3<f64> {
    c3(-lon_rad) * c2(std::f64::consts::FRAC_PI_2 + lat_rad)
}

/// Aerodynamic -> vertical (Eq 4.10), with the bank angle as a rotation about X_A
/// (`C_V,A = C3(-chi) C2(-gamma) C1(-sigma)`; the thesis flies sigma = 0).
pub fn c_v_a(gamma_rad: f64, chi_rad: f64, bank_rad: f64) -> Matrix3<f64> {
    c3(-chi_rad) * c2(-gamma_rad) * c1(-bank_rad)
}

/// Body -> aerodynamic (Eq 4.11): `C_A,B = C3(beta) C2(-alpha)`.
pub fn c_a_b(alpha_rad: f64, beta_rad: f64) -> Matrix3<f64> {
    c3(beta_rad) * c2(-alpha_rad)
}

/// Propulsion -> body: the transpose of Eq 4.12's `C2(-eps_T)`, so that the thrust
/// `(T, 0, 0)_P` has body components `T (cos eps_T, 0, sin eps_T)`: positive eps_T (exhaust
/// deflected upwards, section 3.2.1) tilts the thrust towards +Z_B (down) and gives the nose-up
/// moment `(x_cT - x_cg) T sin eps_T` of Eq 3.22.
pub fn c_b_p(eps_t_rad: f64) -> Matrix3<f64> {
    c2(eps_t_rad)
}

/// Aerodynamic -> inertial from the spherical state (Eq 4.13, 4.16), general latitude/heading.
pub fn c_i_a(t_s: f64, sph: &SphericalState, bank_rad: f64) -> Matrix3<f64> {
    c_i_r(t_s) * c_r_v(sph.lon_rad, sph.lat_rad) * c_v_a(sph.gamma_rad, sph.chi_rad, bank_rad)
}

/// Inertial Cartesian -> rotating spherical (Eq 4.25-4.31). Angles use `atan2`/`asin` on
/// clamped arguments, so any finite state gives finite output (gamma = +-90 deg has
/// heading 0 by convention).
pub fn to_spherical(s: &State) -> SphericalState {
    // Eq 4.25-4.31 without the rotation to the rotating frame: the rotation is about z, so
    // latitude, radius and the north/east/up projections of the relative velocity (Eq 4.28,
    // V_R = C_R,I (V_I - omega x X_I)) are the same when taken in inertial components, with the
    // local unit vectors built from the inertial position; the longitude is the inertial one
    // minus omega t (wrapped to (-pi, pi]). Equal to the matrix form to rounding (tested).
    let x_i = &s.r_m;
    let v_r = s.v_m_s - omega_vec().cross(x_i);
    let rho2 = x_i.x * x_i.x + x_i.y * x_i.y;
    let rho = rho2.sqrt();
    let r = (rho2 + x_i.z * x_i.z).sqrt();
    let mut lon = x_i.y.atan2(x_i.x) - OMEGA_E_RAD_S * s.t_s;
    if lon > std::f64::consts::PI || lon <= -std::f64::consts::PI {
        lon = (lon + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        if lon <= -std::f64::consts::PI {
            lon += std::f64::consts::TAU;
        }
    }
    let lat = if r > 0.0 {
        (x_i.z / r).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    let (clon, slon) = if rho > 0.0 {
        (x_i.x / rho, x_i.y / rho)
    } else {
        (1.0, 0.0)
    };
    let (clat, slat) = if r > 0.0 {
        (rho / r, x_i.z / r)
    } else {
        (1.0, 0.0)
    };
    let north = Vector3::new(-slat * clon, -slat * slon, clat);
    let east = Vector3::new(-slon, clon, 0.0);
    let up = Vector3::new(clat * clon, clat * slon, slat);
    let vel = v_r.norm();
    let (vn, ve, vu) = (v_r.dot(&north), v_r.dot(&east), v_r.dot(&up));
    let gamma = if vel > 0.0 {
        (vu / vel).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    let chi = if vn == 0.0 && ve == 0.0 {
        0.0
    } else {
        ve.atan2(vn)
    };
    SphericalState {
        alt_m: r - R_E_M,
        vel_m_s: vel,
        gamma_rad: gamma,
        chi_rad: chi,
        lon_rad: lon,
        lat_rad: lat,
    }
}

/// [`to_spherical`] written literally with the matrices of Eq 4.25-4.31 (slower; kept as the
/// reference the fast version is tested against).
pub fn to_spherical_matrix(s: &State) -> SphericalState {
    let c_r_i = c_i_r(s.t_s).transpose();
    let x_r = c_r_i * s.r_m;
    let r = x_r.norm();
    let lon = x_r.y.atan2(x_r.x);
    let lat = if r > 0.0 {
        (x_r.z / r).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    let v_r = c_r_i * (s.v_m_s - omega_vec().cross(&s.r_m));
    let vel = v_r.norm();
    let v_v = c_r_v(lon, lat).transpose() * v_r;
    let gamma = if vel > 0.0 {
        -(v_v.z / vel).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    let chi = if v_v.x == 0.0 && v_v.y == 0.0 {
        0.0
    } else {
        v_v.y.atan2(v_v.x)
    };
    SphericalState {
        alt_m: r - R_E_M,
        vel_m_s: vel,
        gamma_rad: gamma,
        chi_rad: chi,
        lon_rad: lon,
        lat_rad: lat,
    }
}

/// Rotating spherical -> inertial Cartesian (Eq 4.27, 4.32 and the inverse of Eq 4.28).
pub fn from_spherical(sph: &SphericalState, t_s: f64, mass_kg: f64) -> State {
    let r = R_E_M + sph.alt_m;
    let (slat, clat) = sph.lat_rad.sin_cos();
    let (slon, clon) = sph.lon_rad.sin_cos();
    let x_r = Vector3::new(r * clat * clon, r * clat * slon, r * slat);
    let (sg, cg) = sph.gamma_rad.sin_cos();
    let (sc, cc) = sph.chi_rad.sin_cos();
    let v_v = Vector3::new(
        sph.vel_m_s * cg * cc,
        sph.vel_m_s * cg * sc,
        -sph.vel_m_s * sg,
    );
    let v_r = c_r_v(sph.lon_rad, sph.lat_rad) * v_v;
    let c = c_i_r(t_s);
    let x_i = c * x_r;
    let v_i = c * v_r + omega_vec().cross(&x_i);
    State {
        t_s,
        r_m: x_i,
        v_m_s: v_i,
        mass_kg,
        heat_load_j_m2: 0.0,
    }
}

/// Cheap flight quantities computed directly from the inertial state (no trigonometry):
/// used by the propagator at every derivative evaluation and for stop conditions.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    /// Distance from the Earth's centre, m.
    pub r_m: f64,
    /// Radial unit vector (inertial components).
    pub r_hat: Vector3<f64>,
    /// Altitude above the sphere R_E, m.
    pub alt_m: f64,
    /// Velocity relative to the co-rotating atmosphere (inertial components), m/s.
    pub v_rel: Vector3<f64>,
    /// Its magnitude (airspeed), m/s.
    pub vel_m_s: f64,
    /// sin(gamma), gamma relative to the rotating Earth.
    pub sin_gamma: f64,
}

impl Kinematics {
    /// Kinematic quantities of an inertial state.
    #[inline]
    pub fn of(s: &State) -> Self {
        let r = s.r_m.norm();
        // One division per unit vector (multiplication by the reciprocal, here and in
        // `aero_axes`): the inner loop is bound by division throughput.
        let r_hat = if r > 0.0 {
            s.r_m * (1.0 / r)
        } else {
            Vector3::new(1.0, 0.0, 0.0)
        };
        let v_rel = s.v_m_s - omega_vec().cross(&s.r_m);
        let vel = v_rel.norm();
        let sin_gamma = if vel > 0.0 {
            (v_rel.dot(&r_hat) / vel).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        Self {
            r_m: r,
            r_hat,
            alt_m: r - R_E_M,
            v_rel,
            vel_m_s: vel,
            sin_gamma,
        }
    }
}

/// Aerodynamic frame axes in inertial components for bank 0 and side-slip 0, built from the
/// velocity relative to the co-rotating atmosphere: `x_A` along `v_rel`, `z_A` in the vertical
/// plane through `v_rel` pointing away from the local "up", `y_A = z_A x x_A`. Equal to the
/// columns of [`c_i_a`] with sigma = 0 (tested). Returns `None` for a vertical or zero airspeed.
#[inline]
pub fn aero_axes(kin: &Kinematics) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    if kin.vel_m_s.is_nan() || kin.vel_m_s <= 0.0 {
        return None;
    }
    let x_a = kin.v_rel * (1.0 / kin.vel_m_s);
    let up_perp = kin.r_hat - x_a * kin.r_hat.dot(&x_a);
    let n = up_perp.norm();
    if n.is_nan() || n <= 1e-12 {
        return None;
    }
    let z_a = up_perp * (-1.0 / n);
    let y_a = z_a.cross(&x_a);
    Some((x_a, y_a, z_a))
}

/// Point-mass gravity, m/s^2 (used when J2 is switched off).
#[inline]
pub fn point_mass_gravity_m_s2(r_m: &Vector3<f64>) -> Vector3<f64> {
    let r2 = r_m.norm_squared();
    let r = r2.sqrt();
    -MU_M3_S2 / (r2 * r) * r_m
}

/// Non-gravitational forces acting on the vehicle, expressed in its own frames.
#[derive(Debug, Clone, Copy, Default)]
pub struct BodyForces {
    /// Lift, N (along -Z_A).
    pub lift_n: f64,
    /// Drag, N (along -X_A).
    pub drag_n: f64,
    /// Thrust magnitude, N (along X_P).
    pub thrust_n: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Thrust-elevation angle, rad.
    pub eps_t_rad: f64,
}

/// Sum of aerodynamic and propulsive forces in inertial components (Eq 4.21 without gravity),
/// using the fast aerodynamic axes of [`aero_axes`]: aerodynamic force `(-D, 0, -L)_A`, thrust
/// `C_A,B C_B,P (T, 0, 0)_P = T (cos(alpha - eps_T), 0, -sin(alpha - eps_T))_A`.
#[inline]
pub fn inertial_force_n(kin: &Kinematics, f: &BodyForces) -> Vector3<f64> {
    let (s, c) = (f.alpha_rad - f.eps_t_rad).sin_cos();
    inertial_force_sc(kin, f.lift_n, f.drag_n, f.thrust_n, s, c)
}

/// [`inertial_force_n`] with `sin(alpha - eps_T)` and `cos(alpha - eps_T)` precomputed (the
/// propagator holds them over a guidance step).
#[inline]
pub fn inertial_force_sc(
    kin: &Kinematics,
    lift_n: f64,
    drag_n: f64,
    thrust_n: f64,
    sin_ae: f64,
    cos_ae: f64,
) -> Vector3<f64> {
    let Some((x_a, _y_a, z_a)) = aero_axes(kin) else {
        // No airspeed direction (zero or vertical airspeed): no lift or drag is defined; the
        // thrust is taken along the local vertical.
        return kin.r_hat * thrust_n;
    };
    let fx = -drag_n + thrust_n * cos_ae;
    let fz = -lift_n - thrust_n * sin_ae;
    x_a * fx + z_a * fz
}

/// Axial load factor along the body x-axis, in g0 units:
/// `n_a = (T cos eps_T - D cos alpha + L sin alpha) / (m g0)` (MODEL.md).
#[inline]
pub fn axial_load_g(f: &BodyForces, mass_kg: f64) -> f64 {
    let (sa, ca) = f.alpha_rad.sin_cos();
    (f.thrust_n * f.eps_t_rad.cos() - f.drag_n * ca + f.lift_n * sa) / (mass_kg * G0_M_S2)
}

/// Time derivative of a [`State`] (Eq 4.23-4.24 plus mass flow and heat rate).
#[derive(Debug, Clone, Copy)]
pub struct StateDerivative {
    pub dr: Vector3<f64>,
    pub dv: Vector3<f64>,
    pub dm_kg_s: f64,
    pub dq_w_m2: f64,
}

impl State {
    /// `self + h * d` (time advanced by `h`).
    #[inline]
    pub fn advanced(&self, d: &StateDerivative, h: f64) -> State {
        State {
            t_s: self.t_s + h,
            r_m: self.r_m + d.dr * h,
            v_m_s: self.v_m_s + d.dv * h,
            mass_kg: self.mass_kg + d.dm_kg_s * h,
            heat_load_j_m2: self.heat_load_j_m2 + d.dq_w_m2 * h,
        }
    }
}

/// Classic RK4 combination (Eq 6.3) of four stage derivatives.
#[inline]
pub fn rk4_combine(
    y: &State,
    k1: &StateDerivative,
    k2: &StateDerivative,
    k3: &StateDerivative,
    k4: &StateDerivative,
    h: f64,
) -> State {
    let w = h / 6.0;
    State {
        t_s: y.t_s + h,
        r_m: y.r_m + (k1.dr + (k2.dr + k3.dr) * 2.0 + k4.dr) * w,
        v_m_s: y.v_m_s + (k1.dv + (k2.dv + k3.dv) * 2.0 + k4.dv) * w,
        mass_kg: y.mass_kg + (k1.dm_kg_s + 2.0 * (k2.dm_kg_s + k3.dm_kg_s) + k4.dm_kg_s) * w,
        heat_load_j_m2: y.heat_load_j_m2
            + (k1.dq_w_m2 + 2.0 * (k2.dq_w_m2 + k3.dq_w_m2) + k4.dq_w_m2) * w,
    }
}

/// Normal acceleration the runway adds so that a rolling vehicle keeps h = 0 and gamma = 0:
/// zero when the natural radial acceleration already exceeds the centripetal requirement
/// (net upward force positive: lift-off). Returns `(normal accel along r_hat, lifts_off)`.
#[inline]
pub fn runway_normal_accel(
    kin: &Kinematics,
    v_inertial: &Vector3<f64>,
    accel: &Vector3<f64>,
) -> (f64, bool) {
    let v_perp2 = (v_inertial - kin.r_hat * v_inertial.dot(&kin.r_hat)).norm_squared();
    let need = -v_perp2 / kin.r_m;
    let natural = accel.dot(&kin.r_hat);
    if natural >= need {
        (0.0, true)
    } else {
        (need - natural, false)
    }
}

/// Projects a state onto the runway surface: radius R_E, no radial velocity (h = 0, gamma = 0).
pub fn project_to_runway(s: &State) -> State {
    let r = s.r_m.norm();
    if r.is_nan() || r <= 0.0 {
        return *s;
    }
    let r_hat = s.r_m / r;
    let v = s.v_m_s - r_hat * s.v_m_s.dot(&r_hat);
    State {
        r_m: r_hat * R_E_M,
        v_m_s: v,
        ..*s
    }
}

/// Serialises a `Vector3<f64>` as `[x, y, z]` (nalgebra is built without its serde feature).
mod vec3_serde {
    use nalgebra::Vector3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Vector3<f64>, s: S) -> Result<S::Ok, S::Error> {
        [v.x, v.y, v.z].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector3<f64>, D::Error> {
        let a = <[f64; 3]>::deserialize(d)?;
        Ok(Vector3::new(a[0], a[1], a[2]))
    }
}
