//! The migration policies of thesis section 5.2.5 (PaGMO's selection and replacement
//! policies) and the replacement of population members by migrants.

use super::pareto::select_best_n;
use super::types::{AlgoError, Individual};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Which individuals leave an island.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SelectionPolicy {
    /// The best by rank and crowding; they stay in the population.
    Best,
    /// The best by rank and crowding; their slots are re-initialised at random (evaluated by
    /// the next ask).
    BestKill,
    /// Uniformly random individuals; they stay.
    Random,
}

/// How arriving individuals enter an island.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ReplacementPolicy {
    /// The migrants replace the worst individuals, unconditionally.
    Worst,
    /// The migrants replace the worst individuals only if they are better: the best N of
    /// population ∪ migrants survive (PaGMO's `fair_replace`).
    Fair,
    /// The migrants replace random individuals.
    Random,
    /// [`Self::Worst`], but a MOEA/D island too picks the replaced individuals by rank (its
    /// population's non-dominated sorting and crowding), as every other island does, instead
    /// of by the gain of its subproblems: the slot a migrant lands in keeps its weight vector
    /// whatever the migrant solves well. This is plain, MOEA/D-unaware replacement (as
    /// PaGMO's, which sorts a MOEA/D population on replacement), for comparing it with the
    /// MOEA/D-aware default (issue #28). Other islands: the same as `Worst`.
    WorstPlain,
    /// [`Self::Fair`] with a MOEA/D island replacing by rank, as [`Self::WorstPlain`]. Other
    /// islands: the same as `Fair`.
    FairPlain,
}

impl ReplacementPolicy {
    /// The policy as islands other than MOEA/D apply it (the plain variants are the same).
    pub fn by_rank(self) -> Self {
        match self {
            Self::WorstPlain => Self::Worst,
            Self::FairPlain => Self::Fair,
            other => other,
        }
    }
}

/// How many individuals migrate: an absolute count or a fraction of the population.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum MigrationRate {
    Count(usize),
    Fraction(f64),
}

impl MigrationRate {
    /// Number of migrants from a population of `len` (rounded, at most `len`).
    pub fn count(&self, len: usize) -> Result<usize, AlgoError> {
        match *self {
            MigrationRate::Count(c) => Ok(c.min(len)),
            MigrationRate::Fraction(f) => {
                if !(0.0..=1.0).contains(&f) {
                    return Err(AlgoError::InvalidParameter {
                        field: "rate".into(),
                        message: format!("fraction must be in [0, 1], got {f}"),
                    });
                }
                Ok(((f * len as f64).round() as usize).min(len))
            }
        }
    }
}

/// Replacement in a population without structure (the NSGA-II family). Returns the number of
/// migrants accepted.
pub(crate) fn replace_in_population(
    pop: &mut [Individual],
    migrants: &[Individual],
    policy: ReplacementPolicy,
    rng: &mut ChaCha8Rng,
) -> usize {
    let n = pop.len();
    let k = migrants.len().min(n);
    if k == 0 {
        return 0;
    }
    match policy.by_rank() {
        ReplacementPolicy::Worst | ReplacementPolicy::WorstPlain => {
            let f: Vec<Vec<f64>> = pop.iter().map(|i| i.f.clone()).collect();
            let order = super::pareto::sort_population(&f);
            for (slot, m) in order.iter().rev().zip(&migrants[..k]) {
                pop[*slot] = m.clone();
            }
            k
        }
        ReplacementPolicy::Fair | ReplacementPolicy::FairPlain => {
            let mut f: Vec<Vec<f64>> = pop.iter().map(|i| i.f.clone()).collect();
            f.extend(migrants.iter().map(|m| m.f.clone()));
            let best = select_best_n(&f, n);
            let mut survivor = vec![false; n];
            let mut incoming = Vec::new();
            for &b in &best {
                if b < n {
                    survivor[b] = true;
                } else {
                    incoming.push(b - n);
                }
            }
            let free = (0..n).filter(|&i| !survivor[i]);
            let mut count = 0;
            for (slot, m) in free.zip(incoming) {
                pop[slot] = migrants[m].clone();
                count += 1;
            }
            count
        }
        ReplacementPolicy::Random => {
            let slots = random_distinct(n, k, rng);
            for (slot, m) in slots.into_iter().zip(&migrants[..k]) {
                pop[slot] = m.clone();
            }
            k
        }
    }
}

/// `k` distinct indices in 0..n (partial Fisher-Yates).
pub(crate) fn random_distinct(n: usize, k: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    for i in 0..k.min(n) {
        let j = rng.random_range(i..n);
        idx.swap(i, j);
    }
    idx.truncate(k.min(n));
    idx
}
