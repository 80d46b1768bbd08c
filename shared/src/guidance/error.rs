//! Errors of the guidance set-up.

/// Errors of the guidance set-up (decoding decision vectors, parsing names, building splines).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    #[error("unknown parameter set {0:?} (expected one of alpha-phi, alpha-phi-eps, alpha-phi-ftvc, alpha-ft, alpha-ft-eps, alpha-ft-ftvc, alpha-law, alpha-law-eps, alpha-law-ftvc (Table 4.1), or a closed-loop set: the same names with gamma- or gammadot- instead of alpha-, e.g. gamma-law, gammadot-law-ftvc)")]
    UnknownParameterSet(String),
    #[error("decision vector has length {got}, expected {expected}")]
    WrongLength { expected: usize, got: usize },
    #[error("decision variable x[{index}] is not finite ({value})")]
    NonFinite { index: usize, value: f64 },
    #[error("node layout needs at least 2 nodes (1 fixed + 1 free), got {0}")]
    TooFewNodes(usize),
    #[error("interpolation: {0}")]
    Interpolation(String),
}
