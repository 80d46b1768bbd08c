//! The population member and the algorithms' error type.

use serde::{Deserialize, Serialize};

/// One member of a population: decision vector and its (minimised) fitness.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Individual {
    pub x: Vec<f64>,
    pub f: Vec<f64>,
}

/// Why an algorithm refused a parameter, a batch, a migrant or a state. Messages name the
/// parameter or field.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum AlgoError {
    /// A parameter (or the population size) is out of range.
    #[error("{field}: {message}")]
    InvalidParameter { field: String, message: String },
    #[error("bounds: {0}")]
    InvalidBounds(String),
    #[error("n_obj: {0}")]
    InvalidObjectives(String),
    #[error(
        "fitness: expected {expected} fitness vectors (one per asked decision vector), got {got}"
    )]
    BatchLength { expected: usize, got: usize },
    #[error("fitness[{index}]: expected {expected} objectives, got {got}")]
    ObjectiveCount {
        index: usize,
        expected: usize,
        got: usize,
    },
    #[error("fitness[{index}][{objective}] is not finite ({value})")]
    NonFinite {
        index: usize,
        objective: usize,
        value: f64,
    },
    #[error("tell: no ask is awaiting its fitness")]
    NoPendingAsk,
    #[error("{0}: not allowed while an ask is awaiting its tell")]
    Busy(&'static str),
    #[error("migrants[{index}]: {message}")]
    InvalidMigrant { index: usize, message: String },
    #[error("indices: {index} is out of range for a population of {len}")]
    IndexOutOfRange { index: usize, len: usize },
    #[error("state: {0}")]
    State(String),
}
