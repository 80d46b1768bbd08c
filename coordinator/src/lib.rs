//! # ascent-coordinator
//!
//! Jobs and the archipelago. [`algo`] holds the multi-objective algorithms as pure ask/tell
//! state machines (no I/O, explicit seeded RNG). Around them: the job specification
//! ([`spec`], TOML job files and protobuf), problems as raw-objective evaluators ([`problem`],
//! shared with the worker), objective expressions ([`objective`]), the worker pool and
//! dispatcher ([`dispatch`]), the job manager ([`jobs`]), run directories ([`rundir`]) and the
//! gRPC service ([`server`]). Problem building is the `ascent-problems` crate (re-exported in
//! [`problem`], [`ascent_problem`] and [`spec`]); tokens, TLS and serving are `ascent-net`.

pub use ascent_moo::algo;
pub mod archipelago;
pub mod ascent_problem;
pub mod checkpoint;
pub mod dispatch;
pub mod error;
pub mod jobs;
pub mod limits;
pub use ascent_moo::objective;
pub mod problem;
pub mod rundir;
pub mod server;
pub mod spec;
