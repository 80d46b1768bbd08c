//! The bounds check of a job's `problem.bounds`: [`ascent_shared::Bounds::issue`], the one check of
//! bounds in the workspace, with the error naming the field, e.g.
//! `problem.bounds.lower[3]: must be finite, got NaN`. Pure: no I/O.

use crate::SpecError;
use ascent_shared::Bounds;

/// Checks job-given bounds field by field: errors name the entry, e.g.
/// `problem.bounds.lower[3]: must be finite, got NaN`.
pub fn check_bounds(field: &str, b: &Bounds) -> Result<(), SpecError> {
    match b.issue(field) {
        None => Ok(()),
        Some(i) => Err(SpecError {
            field: i.entry,
            message: i.message,
        }),
    }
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
