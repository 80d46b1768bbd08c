//! Which algorithm, with its parameters ([`AlgorithmSpec`]).

use super::params::{MoeadParams, Nsga2Params, TabuParams};
use super::types::AlgoError;
use serde::{Deserialize, Serialize};

/// Which algorithm, with its parameters. JSON form: `{"algorithm": "nsga2", "cr": 0.9}`; every
/// parameter is optional and defaults to PaGMO's value.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "algorithm", rename_all = "kebab-case")]
pub enum AlgorithmSpec {
    Nsga2(Nsga2Params),
    Nsga2Tabu(TabuParams),
    Nsga2TabuReintro(TabuParams),
    /// MOEA/D in batch form: a generation's children are all made from the same state and
    /// evaluated as one batch.
    Moead(MoeadParams),
    /// MOEA/D as PaGMO runs it, steady state: one child per ask (the reference).
    MoeadSequential(MoeadParams),
}

impl AlgorithmSpec {
    /// The kebab-case name used in the JSON tag.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Nsga2(_) => "nsga2",
            Self::Nsga2Tabu(_) => "nsga2-tabu",
            Self::Nsga2TabuReintro(_) => "nsga2-tabu-reintro",
            Self::Moead(_) => "moead",
            Self::MoeadSequential(_) => "moead-sequential",
        }
    }

    /// Checks the parameters (not the population size, which [`build`] checks).
    pub fn validate(&self) -> Result<(), AlgoError> {
        match self {
            Self::Nsga2(p) => p.validate(),
            Self::Nsga2Tabu(p) | Self::Nsga2TabuReintro(p) => p.validate(),
            Self::Moead(p) | Self::MoeadSequential(p) => p.validate(),
        }
    }
}
