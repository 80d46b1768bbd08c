//! Building and restoring an algorithm from its [`AlgorithmSpec`].

use super::core::{check_bounds, Algorithm};
use super::moead::{self, Moead};
use super::nsga2::{self, Nsga2};
use super::params::TabuParams;
use super::spec::AlgorithmSpec;
use super::types::AlgoError;
use ascent_shared::Bounds;

impl AlgorithmSpec {
    /// Checks that `pop_size` suits this algorithm for `n_obj` objectives; the error names
    /// `population` (and, for grid weights, lists the nearest valid sizes).
    pub fn validate_population(&self, n_obj: usize, pop_size: usize) -> Result<(), AlgoError> {
        match self {
            Self::Nsga2(_) | Self::Nsga2Tabu(_) | Self::Nsga2TabuReintro(_) => {
                nsga2::validate_population(self.name(), pop_size)
            }
            Self::Moead(p) | Self::MoeadSequential(p) => {
                moead::validate_population(p, n_obj, pop_size)
            }
        }
    }
}

/// Builds an algorithm for a problem with `bounds` and `n_obj` objectives.
pub fn build(
    spec: &AlgorithmSpec,
    bounds: &Bounds,
    n_obj: usize,
    pop_size: usize,
    seed: u64,
) -> Result<Box<dyn Algorithm>, AlgoError> {
    spec.validate()?;
    check_bounds(bounds)?;
    if n_obj < 2 {
        return Err(AlgoError::InvalidObjectives(format!(
            "{} is multi-objective and needs at least 2 objectives, got {n_obj}",
            spec.name()
        )));
    }
    spec.validate_population(n_obj, pop_size)?;
    if let AlgorithmSpec::Nsga2(p) = spec {
        nsga2::check_constraint(p.constraint, n_obj)?;
    }
    Ok(match spec {
        AlgorithmSpec::Nsga2(p) => Box::new(Nsga2::new(
            nsga2::Variant::Plain,
            p.clone(),
            TabuParams::default(),
            bounds.clone(),
            n_obj,
            pop_size,
            seed,
        )),
        AlgorithmSpec::Nsga2Tabu(t) => Box::new(Nsga2::new(
            nsga2::Variant::Tabu,
            t.nsga2(),
            t.clone(),
            bounds.clone(),
            n_obj,
            pop_size,
            seed,
        )),
        AlgorithmSpec::Nsga2TabuReintro(t) => Box::new(Nsga2::new(
            nsga2::Variant::TabuReintro,
            t.nsga2(),
            t.clone(),
            bounds.clone(),
            n_obj,
            pop_size,
            seed,
        )),
        AlgorithmSpec::Moead(p) => Box::new(Moead::new(
            p.clone(),
            false,
            bounds.clone(),
            n_obj,
            pop_size,
            seed,
        )?),
        AlgorithmSpec::MoeadSequential(p) => Box::new(Moead::new(
            p.clone(),
            true,
            bounds.clone(),
            n_obj,
            pop_size,
            seed,
        )?),
    })
}

/// Restores an algorithm from [`Algorithm::state`]. The spec must be the one the state was
/// made with.
pub fn restore(
    spec: &AlgorithmSpec,
    state: &serde_json::Value,
) -> Result<Box<dyn Algorithm>, AlgoError> {
    spec.validate()?;
    let algo: Box<dyn Algorithm> = match spec {
        AlgorithmSpec::Nsga2(_)
        | AlgorithmSpec::Nsga2Tabu(_)
        | AlgorithmSpec::Nsga2TabuReintro(_) => Box::new(Nsga2::from_state(state)?),
        AlgorithmSpec::Moead(_) | AlgorithmSpec::MoeadSequential(_) => {
            Box::new(Moead::from_state(state)?)
        }
    };
    if &algo.spec() != spec {
        return Err(AlgoError::State(format!(
            "the state was made by {:?}, not by the given spec {:?}",
            algo.spec(),
            spec
        )));
    }
    Ok(algo)
}
