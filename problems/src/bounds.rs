//! The one check of bounds given in a job (`problem.bounds`, and the bounds an algorithm is
//! built for or restarted within): same length, not empty, finite, `lower <= upper`, with errors
//! that name the entry, e.g. `problem.bounds.lower[3]: must be finite, got NaN`. A fixed variable
//! (`lower == upper`) is allowed. Pure: no I/O.

use crate::SpecError;
use ascent_shared::Bounds;

/// Checks job-given bounds field by field: errors name the entry, e.g.
/// `problem.bounds.lower[3]: must be finite, got NaN`.
pub fn check_bounds(field: &str, b: &Bounds) -> Result<(), SpecError> {
    let e = |f: String, m: String| SpecError {
        field: f,
        message: m,
    };
    if b.lower.len() != b.upper.len() {
        return Err(e(
            format!("{field}.upper"),
            format!(
                "has {} entries but {field}.lower has {}: the bounds must have the same length",
                b.upper.len(),
                b.lower.len()
            ),
        ));
    }
    if b.lower.is_empty() {
        return Err(e(
            field.into(),
            "dimension is 0: lower and upper are empty (omit bounds to use the problem's own)"
                .into(),
        ));
    }
    for (i, (&lo, &hi)) in b.lower.iter().zip(&b.upper).enumerate() {
        if !lo.is_finite() {
            return Err(e(
                format!("{field}.lower[{i}]"),
                format!("must be finite, got {lo}"),
            ));
        }
        if !hi.is_finite() {
            return Err(e(
                format!("{field}.upper[{i}]"),
                format!("must be finite, got {hi}"),
            ));
        }
        if lo > hi {
            return Err(e(
                format!("{field}.lower[{i}]"),
                format!("must be <= upper[{i}] = {hi}, got {lo}"),
            ));
        }
    }
    Ok(())
}

/// [`check_bounds`], and the dimension of `given` must equal that of `own` (the problem's).
pub fn check_override(field: &str, own: &Bounds, given: &Bounds) -> Result<(), SpecError> {
    check_bounds(field, given)?;
    if given.dim() != own.dim() {
        return Err(SpecError {
            field: field.into(),
            message: format!(
                "has dimension {} but the problem has {}",
                given.dim(),
                own.dim()
            ),
        });
    }
    Ok(())
}
