//! Vehicle models of the winged-cone configuration (WCC): aerodynamics ([`aero`]), the surrogate
//! scramjet ([`engine`]), mass properties ([`mass`]), instantaneous pitch trim with TVC
//! ([`trim`]) and leading-edge heating ([`heat_rate_w_m2`]).
//!
//! The model decisions are those of `wcc-data/MODEL.md`; the data files are copies in
//! `shared/data/` (see its README), embedded at compile time and parsed once at construction.
//! A [`Vehicle`] is built once (~10-30 ms: the aerodynamic tables are sampled from the fits)
//! and is then immutable, `Send + Sync`, and safe to share between threads.
//!
//! Pure: no I/O, no global state, no panics on any numeric input (degenerate inputs have
//! documented results in each module).

pub mod aero;
pub mod constants;
pub mod engine;
pub mod error;
pub mod mass;
pub mod trim;

pub use aero::{AeroCoeffs, AeroFits, AeroOptions, AeroTables};
pub use constants::{
    ALPHA_MAX_DEG, ALPHA_MIN_DEG, C_REF_M, ELEVON_MAX_DEG, MACH_MAX, MACH_MIN, S_REF_M2, X_CT_M,
};
pub use engine::{Engine, EngineOutput};
pub use error::VehicleError;
pub use mass::x_cg_m;
pub use trim::{TrimInput, TrimResult, TvcMode, Vehicle};

/// Leading-edge nose radius of the heat-rate model, m.
pub const HEAT_NOSE_RADIUS_M: f64 = 0.1;

/// Stagnation-type heat rate at the wing leading edge, W/m^2 (MODEL.md, Chapman form with
/// velocity exponent 3): `1.83e-4 sqrt(rho / R_N) V^3`, R_N = 0.1 m, V relative to the
/// atmosphere. Negative density counts as 0 and |V| is used; NaN in gives NaN out.
pub fn heat_rate_w_m2(density_kg_m3: f64, vel_rel_m_s: f64) -> f64 {
    let rho = density_kg_m3.max(0.0);
    let v = vel_rel_m_s.abs();
    1.83e-4 * (rho / HEAT_NOSE_RADIUS_M).sqrt() * v * v * v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn vehicle_is_send_sync() {
        assert_send_sync::<Vehicle>();
        assert_send_sync::<AeroTables>();
        assert_send_sync::<Engine>();
        assert_send_sync::<crate::env::Us76>();
    }
}
