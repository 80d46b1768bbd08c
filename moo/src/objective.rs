//! Objective expressions over raw objective names: a sum of terms, each a raw name optionally
//! scaled by a constant (`f1`, `f4+f5`, `p_q+p_qdot+p_na`, `0.5*f2+f3`, `f1 - 0.5*c_E`). The
//! coordinator composes each stage's objectives from the raw vectors that workers return, so a
//! stage switch needs no re-evaluation. Pure: no I/O.
//!
//! The parser is the simulator crate's ([`ascent_shared::objectives::ObjectiveExpr::parse_with`],
//! here over the problem's raw names); this module keeps the coordinator's form of the result
//! (public terms, `String` errors) and its plain-sum composition.

use ascent_shared::objectives::ObjectiveExpr as SharedExpr;

/// A parsed expression: `sum(coef * raw[index])`.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectiveExpr {
    pub terms: Vec<(f64, usize)>,
}

impl ObjectiveExpr {
    /// Parses `text` against the raw names; the error names the unknown term.
    pub fn parse(text: &str, raw_names: &[String]) -> Result<Self, String> {
        SharedExpr::parse_with(text, raw_names)
            .map(|e| Self {
                terms: e.terms().to_vec(),
            })
            .map_err(|e| e.to_string())
    }

    /// Value of the expression for a raw vector (caller guarantees the length).
    pub fn compose(&self, raw: &[f64]) -> f64 {
        self.terms.iter().map(|&(c, i)| c * raw[i]).sum()
    }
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
        let e = ObjectiveExpr::parse("f4 + 2*f5", &names()).unwrap();
        assert_eq!(e.compose(&[1.0, 2.0, 3.0, 4.0]), 3.0 + 8.0);
        let e = ObjectiveExpr::parse("f1 - 0.5*f2", &names()).unwrap();
        assert_eq!(e.terms, vec![(1.0, 0), (-0.5, 1)]);
    }

    #[test]
    fn unknown_names_are_reported() {
        let e = ObjectiveExpr::parse("f1+f9", &names()).unwrap_err();
        assert!(e.contains("`f9`"), "{e}");
        assert!(e.contains("f1, f2, f4, f5"), "{e}");
        assert!(ObjectiveExpr::parse("", &names()).is_err());
        assert!(ObjectiveExpr::parse("f1+", &names()).is_err());
        assert!(ObjectiveExpr::parse("x*f1", &names()).is_err());
    }
}
