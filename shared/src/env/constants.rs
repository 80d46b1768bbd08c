//! Physical constants (SI) fixed by MODEL.md.

/// Earth gravitational parameter (EGM96), m^3/s^2.
pub const MU_M3_S2: f64 = 3.986004418e14;
/// Equatorial radius (J2 reference radius and altitude sphere), m.
pub const R_E_M: f64 = 6_378_137.0;
/// EGM96 zonal J2.
pub const J2: f64 = 1.0826267e-3;
/// Earth rotation rate, rad/s.
pub const OMEGA_E_RAD_S: f64 = 7.292115e-5;
/// Standard gravity for Isp and load-factor conversions, m/s^2.
pub const G0_M_S2: f64 = 9.80665;
/// Take-off mass, kg.
pub const M0_TAKEOFF_KG: f64 = 136_079.0;
/// Dry mass, kg.
pub const M_DRY_KG: f64 = 58_968.0;
/// Rocket specific impulse for circularisation / missing-energy penalty, s.
pub const ROCKET_ISP_S: f64 = 465.0;
