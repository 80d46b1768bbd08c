//! The `Problem` contract shared by workers (which evaluate) and the coordinator's islands (which
//! only see bounds, dimensions and fitness vectors). Pure: no I/O.
//!
//! Every objective is minimised. A problem never panics on bad input: a NaN, infinite,
//! out-of-bounds or wrongly sized decision vector returns a typed [`EvalError`].

use serde::{Deserialize, Serialize};

/// Box bounds of a decision vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// Why a bound set or a decision vector was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum EvalError {
    #[error("decision vector has length {got}, expected {expected}")]
    WrongLength { expected: usize, got: usize },
    #[error("decision variable x[{index}] is not finite ({value})")]
    NonFinite { index: usize, value: f64 },
    #[error("decision variable x[{index}] = {value} is outside its bounds [{lower}, {upper}]")]
    OutOfBounds {
        index: usize,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("invalid bounds: {0}")]
    InvalidBounds(String),
    #[error("invalid problem configuration: {0}")]
    InvalidConfig(String),
    #[error("evaluation failed: {0}")]
    Failed(String),
}

/// What [`Bounds::issue`] found: the entry (`problem.bounds.lower[3]`, `lower[3]`, `upper`;
/// the field itself, or empty, for the whole set) and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoundsIssue {
    pub entry: String,
    pub message: String,
}

impl std::fmt::Display for BoundsIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.entry.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.entry, self.message)
        }
    }
}

impl Bounds {
    /// Bounds with every variable in `[lower, upper]`.
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Self {
        Self {
            lower: vec![lower; dim],
            upper: vec![upper; dim],
        }
    }

    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// The one check of a bound set in the workspace (the simulator's problems, the job
    /// spec's `problem.bounds`, the bounds an algorithm is built for or restarted within):
    /// same length, not empty, finite, `lower <= upper`. A fixed variable (`lower == upper`)
    /// is allowed. `None` when the bounds are valid. Entries are named under `field` (e.g.
    /// `problem.bounds` gives `problem.bounds.lower[3]`; an empty `field` gives `lower[3]`).
    pub fn issue(&self, field: &str) -> Option<BoundsIssue> {
        let name = |e: &str| {
            if field.is_empty() {
                e.to_string()
            } else if e.is_empty() {
                field.to_string()
            } else {
                format!("{field}.{e}")
            }
        };
        let issue = |entry: String, message: String| Some(BoundsIssue { entry, message });
        if self.lower.len() != self.upper.len() {
            return issue(
                name("upper"),
                format!(
                    "has {} entries but {} has {}: the bounds must have the same length",
                    self.upper.len(),
                    name("lower"),
                    self.lower.len()
                ),
            );
        }
        if self.lower.is_empty() {
            return issue(
                name(""),
                "dimension is 0: lower and upper are empty (omit bounds to use the problem's own)"
                    .into(),
            );
        }
        for (i, (&lo, &hi)) in self.lower.iter().zip(&self.upper).enumerate() {
            if !lo.is_finite() {
                return issue(
                    name(&format!("lower[{i}]")),
                    format!("must be finite, got {lo}"),
                );
            }
            if !hi.is_finite() {
                return issue(
                    name(&format!("upper[{i}]")),
                    format!("must be finite, got {hi}"),
                );
            }
            if lo > hi {
                return issue(
                    name(&format!("lower[{i}]")),
                    format!("must be <= upper[{i}] = {hi}, got {lo}"),
                );
            }
        }
        None
    }

    /// [`Bounds::issue`] as an error.
    pub fn validate(&self) -> Result<(), EvalError> {
        match self.issue("") {
            None => Ok(()),
            Some(i) => Err(EvalError::InvalidBounds(i.to_string())),
        }
    }

    /// Checks a decision vector against these bounds (length, finiteness, containment).
    pub fn check(&self, x: &[f64]) -> Result<(), EvalError> {
        if x.len() != self.dim() {
            return Err(EvalError::WrongLength {
                expected: self.dim(),
                got: x.len(),
            });
        }
        for (i, &v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(EvalError::NonFinite { index: i, value: v });
            }
            if v < self.lower[i] || v > self.upper[i] {
                return Err(EvalError::OutOfBounds {
                    index: i,
                    value: v,
                    lower: self.lower[i],
                    upper: self.upper[i],
                });
            }
        }
        Ok(())
    }
}

/// A multi-objective minimisation problem (PaGMO's `fitness`, `get_bounds`, `get_nobj`).
pub trait Problem: Send + Sync {
    /// A short human-readable name, e.g. `zdt1` or `acceleration`.
    fn name(&self) -> String;
    /// Box bounds; `bounds().dim()` is the problem dimension.
    fn bounds(&self) -> &Bounds;
    /// Number of objectives returned by [`Problem::fitness`].
    fn n_obj(&self) -> usize;
    /// Fitness of one decision vector. Never panics; never returns a NaN objective.
    fn fitness(&self, x: &[f64]) -> Result<Vec<f64>, EvalError>;
    /// Fitness of a batch, in order. The default evaluates one after another.
    fn fitness_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
        xs.iter().map(|x| self.fitness(x)).collect()
    }
    /// Problem dimension.
    fn dim(&self) -> usize {
        self.bounds().dim()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_validation_names_the_index() {
        let b = Bounds {
            lower: vec![0.0, 2.0],
            upper: vec![1.0, 1.0],
        };
        let e = b.validate().unwrap_err().to_string();
        assert!(e.contains("lower[1]"), "{e}");
        let b = Bounds {
            lower: vec![0.0, f64::NAN],
            upper: vec![1.0, 1.0],
        };
        assert!(b.validate().unwrap_err().to_string().contains("lower[1]"));
        let b = Bounds {
            lower: vec![0.0],
            upper: vec![1.0, 1.0],
        };
        assert!(b.validate().is_err());
        assert!(Bounds::uniform(0, 0.0, 1.0).validate().is_err());
    }

    #[test]
    fn check_rejects_bad_vectors() {
        let b = Bounds::uniform(2, 0.0, 1.0);
        assert_eq!(
            b.check(&[0.5]),
            Err(EvalError::WrongLength {
                expected: 2,
                got: 1
            })
        );
        assert!(matches!(
            b.check(&[0.5, f64::INFINITY]),
            Err(EvalError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            b.check(&[1.5, 0.5]),
            Err(EvalError::OutOfBounds { index: 0, .. })
        ));
        assert!(b.check(&[0.0, 1.0]).is_ok());
    }
}
