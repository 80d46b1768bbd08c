//! Algorithm parameters with PaGMO 2 defaults (the thesis used "default settings"), and their
//! validation. Pure data: no I/O.

use super::types::AlgoError;
use serde::{Deserialize, Serialize};

fn bad(field: &str, message: String) -> AlgoError {
    AlgoError::InvalidParameter {
        field: field.to_string(),
        message,
    }
}

fn check_prob(field: &str, v: f64) -> Result<(), AlgoError> {
    if !(0.0..=1.0).contains(&v) {
        return Err(bad(
            field,
            format!("must be a probability in [0, 1], got {v}"),
        ));
    }
    Ok(())
}

fn check_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), AlgoError> {
    if !(lo..=hi).contains(&v) {
        return Err(bad(field, format!("must be in [{lo}, {hi}], got {v}")));
    }
    Ok(())
}

/// NSGA-II (Deb et al. 2000) parameters. Defaults are PaGMO's `nsga2`: cr 0.95, eta_c 10,
/// m 0.01, eta_m 50.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Nsga2Params {
    /// SBX crossover probability, in [0, 1].
    pub cr: f64,
    /// SBX distribution index, in [1, 100].
    pub eta_c: f64,
    /// Polynomial mutation probability per gene, in [0, 1].
    pub m: f64,
    /// Polynomial mutation distribution index, in [1, 100].
    pub eta_m: f64,
    /// Deb's constrained domination (Deb 2000; Deb et al. 2002): the index of the objective
    /// that is a constraint (met when <= 0, e.g. a total violation), the others staying
    /// objectives; ranking, tournaments and survival then put feasible before infeasible and
    /// infeasible by violation. `None` (the default, absent from the spec and the state): plain
    /// Pareto ranking, bit-identical to before the option existed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub constraint: Option<usize>,
}

impl Default for Nsga2Params {
    fn default() -> Self {
        Self {
            cr: 0.95,
            eta_c: 10.0,
            m: 0.01,
            eta_m: 50.0,
            constraint: None,
        }
    }
}

impl Nsga2Params {
    pub fn validate(&self) -> Result<(), AlgoError> {
        check_prob("cr", self.cr)?;
        check_prob("m", self.m)?;
        check_range("eta_c", self.eta_c, 1.0, 100.0)?;
        check_range("eta_m", self.eta_m, 1.0, 100.0)?;
        Ok(())
    }
}

/// NSGA-II-tabu (Tan et al. 2003) parameters: the NSGA-II operators plus the tabu list.
/// (The NSGA-II fields are repeated rather than flattened because serde cannot combine
/// `flatten` with `deny_unknown_fields`.)
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct TabuParams {
    pub cr: f64,
    pub eta_c: f64,
    pub m: f64,
    pub eta_m: f64,
    /// Capacity of the tabu list; 0 means "the population size" (the default).
    pub tabu_size: usize,
    /// The tabu list is first filled after this many completed generations (0: from the initial
    /// population, as the thesis ran it; section 7.5 suggests 10 as a remedy for no-flight
    /// solutions).
    pub tabu_start_generation: u64,
    /// For `nsga2-tabu-reintro`: one random tabu individual is put back into the population every
    /// this many generations (5 in the thesis, section 7.5). Ignored by `nsga2-tabu`.
    pub reintro_interval: u64,
}

impl Default for TabuParams {
    fn default() -> Self {
        let n = Nsga2Params::default();
        Self {
            cr: n.cr,
            eta_c: n.eta_c,
            m: n.m,
            eta_m: n.eta_m,
            tabu_size: 0,
            tabu_start_generation: 0,
            reintro_interval: 5,
        }
    }
}

impl TabuParams {
    pub fn nsga2(&self) -> Nsga2Params {
        Nsga2Params {
            cr: self.cr,
            eta_c: self.eta_c,
            m: self.m,
            eta_m: self.eta_m,
            constraint: None,
        }
    }

    pub fn validate(&self) -> Result<(), AlgoError> {
        self.nsga2().validate()?;
        if self.reintro_interval == 0 {
            return Err(bad("reintro_interval", "must be >= 1, got 0".into()));
        }
        Ok(())
    }
}

/// How MOEA/D generates its weight vectors (PaGMO's `weight_generation`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum WeightGeneration {
    /// Simplex lattice (Murata et al. 2001): population C(H+m-1, m-1).
    Grid,
    /// Corners, then a Halton sequence mapped onto the simplex.
    LowDiscrepancy,
    /// Corners, then uniform random points on the simplex.
    Random,
}

/// MOEA/D scalarising function.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Decomposition {
    Tchebycheff,
    Weighted,
    /// Penalty-based boundary intersection, theta = 5 (PaGMO's `bi`).
    Pbi,
}

/// MOEA/D-DE (Zhang and Li 2007; Li and Zhang 2009) parameters. Defaults are PaGMO's `moead`:
/// grid weights, Tchebycheff, T = 20, CR 1.0, F 0.5, eta_m 20, realb 0.9, limit 2,
/// preserve_diversity true.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct MoeadParams {
    pub weight_generation: WeightGeneration,
    pub decomposition: Decomposition,
    /// Neighbourhood size T (includes the subproblem itself); 2 <= T < population.
    pub neighbours: usize,
    /// DE crossover rate, in [0, 1].
    pub cr: f64,
    /// DE scale factor, in [0, 1].
    pub f: f64,
    /// Polynomial mutation distribution index (mutation probability is 1/D), >= 0.
    pub eta_m: f64,
    /// Probability of mating within the neighbourhood rather than the whole population, in [0, 1].
    pub realb: f64,
    /// Maximum number of subproblems one child may replace (n_r).
    pub limit: usize,
    /// Use realb and limit (PaGMO's `preserve_diversity`); false mates in the neighbourhood and
    /// replaces without limit.
    pub preserve_diversity: bool,
    /// Capacity of the external population of non-dominated solutions; 0 means the population
    /// size. When full, the most crowded member (crowding distance) is dropped.
    pub external_size: usize,
}

impl Default for MoeadParams {
    fn default() -> Self {
        Self {
            weight_generation: WeightGeneration::Grid,
            decomposition: Decomposition::Tchebycheff,
            neighbours: 20,
            cr: 1.0,
            f: 0.5,
            eta_m: 20.0,
            realb: 0.9,
            limit: 2,
            preserve_diversity: true,
            external_size: 0,
        }
    }
}

impl MoeadParams {
    pub fn validate(&self) -> Result<(), AlgoError> {
        check_prob("cr", self.cr)?;
        check_prob("f", self.f)?;
        check_prob("realb", self.realb)?;
        if !(self.eta_m >= 0.0 && self.eta_m.is_finite()) {
            return Err(bad(
                "eta_m",
                format!("must be finite and >= 0, got {}", self.eta_m),
            ));
        }
        if self.neighbours < 2 {
            return Err(bad(
                "neighbours",
                format!("must be >= 2, got {}", self.neighbours),
            ));
        }
        if self.limit < 1 {
            return Err(bad("limit", "must be >= 1, got 0".into()));
        }
        Ok(())
    }
}
