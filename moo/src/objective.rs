//! Objective expressions over raw objective names: a sum of terms, each a raw name optionally
//! scaled by a constant (`f1`, `f4+f5`, `p_q+p_qdot+p_na`, `0.5*f2+f3`, `f1 - 0.5*c_E`). The
//! coordinator composes each stage's objectives from the raw vectors that workers return, so a
//! stage switch needs no re-evaluation. Pure: no I/O.
//!
//! There is one expression type, the simulator crate's
//! [`ascent_shared::objectives::ObjectiveExpr`], parsed here over the problem's raw names
//! ([`parse`]). Its composition counts a non-finite component as the penalty cap; the raw
//! vectors that reach the archipelago are finite (workers sanitise them and a failed
//! evaluation is `FAILED_RAW_VALUE`), so the sums are the plain sums, bit for bit.

pub use ascent_shared::objectives::ObjectiveExpr;

/// Parses `text` against the problem's raw names; the error names the unknown term and lists
/// the known names.
pub fn parse(text: &str, raw_names: &[String]) -> Result<ObjectiveExpr, String> {
    ObjectiveExpr::parse_with(text, raw_names).map_err(|e| e.to_string())
}

/// Composes every expression for one raw vector.
pub fn compose_all(exprs: &[ObjectiveExpr], raw: &[f64]) -> Vec<f64> {
    exprs.iter().map(|e| e.compose(raw)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        ["f1", "f2", "f4", "f5"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    #[test]
    fn sums_and_scales_terms() {
        let e = parse("f4 + 2*f5", &names()).unwrap();
        assert_eq!(e.compose(&[1.0, 2.0, 3.0, 4.0]), 3.0 + 8.0);
        let e = parse("f1 - 0.5*f2", &names()).unwrap();
        assert_eq!(e.terms(), &[(1.0, 0), (-0.5, 1)]);
        assert_eq!(
            compose_all(&[e, parse("f5", &names()).unwrap()], &[1.0, 4.0, 0.0, 7.0]),
            vec![1.0 - 2.0, 7.0]
        );
    }

    #[test]
    fn unknown_names_are_reported() {
        let e = parse("f1+f9", &names()).unwrap_err();
        assert!(e.contains("`f9`"), "{e}");
        assert!(e.contains("f1, f2, f4, f5"), "{e}");
        assert!(parse("", &names()).is_err());
        assert!(parse("f1+", &names()).is_err());
        assert!(parse("x*f1", &names()).is_err());
    }
}
