//! # ascent-shared
//!
//! The winged-cone (WCC) single-stage-to-orbit space-plane ascent simulator of the thesis
//! "Global Ascent Trajectory Optimization of a Space Plane", and the optimisation problems built on
//! it (flight phases, the whole mission, and the ZDT/DTLZ benchmarks).
//!
//! This crate is **pure**: no I/O, no global mutable state, no threads, no clocks, no randomness.
//! The same inputs give the same bits. Model data (aerodynamic fits, engine tables, mass
//! properties) are embedded at compile time from `data/` and parsed at construction.
//! Workers use it to evaluate decision vectors; the coordinator uses it to compose objectives.
//!
//! Modules: [`env`] (atmosphere, gravity, Earth), [`vehicle`] (aerodynamics, engine, mass, trim,
//! heating), [`dynamics`] (equations of motion and frames), [`guidance`] (control nodes, parameter
//! sets, throttle law, reference guidance), [`propagation`] (RK4 and stop conditions),
//! [`objectives`] (costs, penalties, f1–f7, payload), [`ascent`] (the flight-phase and mission
//! problems), [`benchmarks`] (ZDT/DTLZ), [`problem`] (the `Problem` trait).

pub mod ascent;
pub mod benchmarks;
pub mod dynamics;
pub mod env;
pub mod guidance;
pub mod objectives;
pub mod phase;
pub mod problem;
pub mod propagation;
pub mod reference_flight;
pub mod vehicle;
pub mod verification;

pub use problem::{Bounds, BoundsIssue, EvalError, Problem};
