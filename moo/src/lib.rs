//! # ascent-moo
//!
//! The optimisation core of Ascent, pure (no I/O, no clock, randomness only from explicit
//! seeds):
//!
//! - [`algo`]: the multi-objective algorithms (MOEA/D, NSGA-II, NSGA-II with a tabu list) as
//!   ask/tell state machines, with their operators, Pareto tools, weights, hypervolume and
//!   indicators;
//! - [`objective`]: objective expressions over a problem's raw objectives, so that a stage
//!   switch re-scores without re-evaluating;
//! - [`archipelago`]: topologies, migration selection and replacement, the migration barrier,
//!   bounds shrinks and stage switches (thesis section 5.2.5);
//! - [`refine`]: the local refinement after the global stages (batched pattern search,
//!   feasibility first);
//! - [`run`]: the sync generation loop of an archipelago as one [`run::Run`] (ask a round,
//!   tell its outcomes; the tell that completes a generation finishes its boundary).
//!
//! The coordinator drives a [`run::Run`] with workers; [`run::run_in_process`] drives it with a
//! closure, the reference the end-to-end tests compare the service with bit for bit.

pub mod algo;
pub mod archipelago;
pub mod objective;
pub mod refine;
pub mod run;

/// Serde of a float vector as IEEE-754 bit patterns (any value round-trips, NaN and infinities
/// included): raw objective vectors in checkpoints and refinement states.
pub mod bits {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        v.iter()
            .map(|x| x.to_bits())
            .collect::<Vec<u64>>()
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<u64>::deserialize(d)?
            .into_iter()
            .map(f64::from_bits)
            .collect())
    }
}

pub use run::{Asks, Boundary, IslandState, Plan, RawEntry, Run, RunError, RunState, StageStart};
