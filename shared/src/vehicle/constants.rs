//! Reference geometry and data limits of the winged-cone configuration (Table 3.1, MODEL.md).

/// Reference area, m^2.
pub const S_REF_M2: f64 = 334.73;
/// Reference chord, m.
pub const C_REF_M: f64 = 24.38;
/// Thrust point aft of the moment reference centre, m (MODEL.md).
pub const X_CT_M: f64 = 19.10;
/// Angle-of-attack limits (Table 3.1), deg.
pub const ALPHA_MIN_DEG: f64 = -1.0;
pub const ALPHA_MAX_DEG: f64 = 12.0;
/// Mach limits of the aerodynamic data (Table 3.1).
pub const MACH_MIN: f64 = 0.3;
pub const MACH_MAX: f64 = 24.0;
/// Elevon deflection limit (Table 3.1), deg.
pub const ELEVON_MAX_DEG: f64 = 20.0;
