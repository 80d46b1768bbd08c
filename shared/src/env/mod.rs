//! Environment models of the simulator (thesis section 3.1, MODEL.md "Environment"):
//! * [`atmosphere`]: US Standard Atmosphere 1976, -5..1000 km ([`Us76`]), tabulated once and
//!   evaluated through C2 splines (fast and smooth enough for RK4);
//! * [`gravity`]: point mass plus J2 (EGM96 zonal term only, Eq 3.1) in inertial Cartesian
//!   components, and the relative circular speed used for target velocities;
//! * [`constants`]: the SI constants fixed by MODEL.md.
//!
//! The Earth is a sphere of radius R_E rotating at omega_E about the inertial z axis; altitude is
//! `|r| - R_E` (Eq 3.3) and the atmosphere co-rotates (no wind).
//!
//! Pure: no I/O, no global mutable state, no allocation in the per-call paths; nothing panics
//! on any numeric input.

pub mod atmosphere;
pub mod constants;
pub mod gravity;

pub use atmosphere::{AtmosphereSample, Us76};
pub use gravity::{gravity_accel_m_s2, relative_circular_speed_m_s};
