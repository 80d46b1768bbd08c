//! Multi-objective algorithms as ask/tell state machines (thesis section 5.2): NSGA-II,
//! NSGA-II-tabu, NSGA-II-tabu-reintro and MOEA/D (batch and sequential), with the shared
//! machinery (non-dominated sorting, crowding, hypervolume, IGD) and the [`Island`] that the
//! archipelago migrates between.
//!
//! **Pure**: no I/O, no clocks, no threads, no global or OS randomness. Every algorithm owns a
//! `ChaCha8Rng` seeded from the `seed` given to [`build`]; the same spec, bounds and seed give the
//! same bits, wherever the batches are evaluated. An algorithm never evaluates anything: it
//! proposes decision vectors ([`Algorithm::ask`]) and receives their fitness
//! ([`Algorithm::tell`]).
//!
//! Protocol: `ask` → evaluate → `tell`, repeated. The first `ask` returns the initial population
//! (uniform random within the bounds); after its `tell`, [`Algorithm::generation`] is 0. Each
//! later ask/tell round completes one generation (MOEA/D sequential: one ask/tell per child, a
//! generation every `population` children). Calling `ask` again before `tell` returns the same
//! batch. Migration hooks and fitness swaps are refused while an ask awaits its tell.
//!
//! Fitness is minimised. `tell` refuses a batch of the wrong length, a vector with the wrong
//! number of objectives, or a non-finite objective (the caller maps failed evaluations to
//! penalties before telling).

mod core;
mod factory;
pub mod hypervolume;
pub mod indicators;
mod island;
mod moead;
mod nsga2;
mod operators;
mod params;
pub mod pareto;
mod replacement;
mod spec;
mod types;
pub mod weights;

pub use self::core::{Algorithm, Common};
pub use factory::{build, restore};
pub use island::{select_from, Island, IslandState};
pub use moead::Moead;
pub use nsga2::Nsga2;
pub use params::{Decomposition, MoeadParams, Nsga2Params, TabuParams, WeightGeneration};
pub use replacement::{MigrationRate, ReplacementPolicy, SelectionPolicy};
pub use spec::AlgorithmSpec;
pub use types::{AlgoError, Individual};
