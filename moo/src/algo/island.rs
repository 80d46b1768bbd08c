//! An island: one algorithm, its population, and the migration policies of thesis section
//! 5.2.5 (PaGMO's selection and replacement policies). The archipelago (topologies, schedules)
//! drives islands through [`Island::select_migrants`] and [`Island::replace_with`]. Pure: the
//! island's own seeded generator makes its random choices.

use super::core::Algorithm;
use super::factory::restore;
use super::replacement::{random_distinct, MigrationRate, ReplacementPolicy, SelectionPolicy};
use super::spec::AlgorithmSpec;
use super::types::{AlgoError, Individual};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
/// Chooses emigrants (copies) from `algo`'s population, with `rng` for the random policy; with
/// [`SelectionPolicy::BestKill`] their slots are re-initialised, to be evaluated by the next
/// ask. Refused while an ask is pending. [`Island::select_migrants`] is this with the island's
/// own generator; the archipelago calls it with its barrier generator.
pub fn select_from(
    algo: &mut dyn Algorithm,
    policy: SelectionPolicy,
    rate: MigrationRate,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Individual>, AlgoError> {
    if algo.is_pending() {
        return Err(AlgoError::Busy("select_migrants"));
    }
    let pop = algo.population();
    let k = rate.count(pop.len())?;
    if k == 0 {
        return Ok(Vec::new());
    }
    let idx: Vec<usize> = match policy {
        SelectionPolicy::Best | SelectionPolicy::BestKill => {
            let mut o = algo.best_order();
            o.truncate(k);
            o
        }
        SelectionPolicy::Random => random_distinct(pop.len(), k, rng),
    };
    let out: Vec<Individual> = idx.iter().map(|&i| pop[i].clone()).collect();
    if policy == SelectionPolicy::BestKill {
        algo.reinitialise(&idx)?;
    }
    Ok(out)
}

/// One algorithm and its population, with migration.
pub struct Island {
    id: usize,
    algo: Box<dyn Algorithm>,
    rng: ChaCha8Rng,
}

/// Serialisable island state (checkpoints).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct IslandState {
    pub id: usize,
    pub spec: AlgorithmSpec,
    pub algorithm: serde_json::Value,
    pub rng: ChaCha8Rng,
}

impl Island {
    /// An island around `algo`; `seed` drives the island's own migration choices (keep it
    /// distinct from the algorithm's seed).
    pub fn new(id: usize, algo: Box<dyn Algorithm>, seed: u64) -> Self {
        Self {
            id,
            algo,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    pub fn id(&self) -> usize {
        self.id
    }

    pub fn algorithm(&self) -> &dyn Algorithm {
        self.algo.as_ref()
    }

    pub fn algorithm_mut(&mut self) -> &mut dyn Algorithm {
        self.algo.as_mut()
    }

    pub fn population(&self) -> &[Individual] {
        self.algo.population()
    }

    /// Chooses emigrants (copies). With [`SelectionPolicy::BestKill`] their slots are
    /// re-initialised, to be evaluated by the next ask. Refused while an ask is pending.
    pub fn select_migrants(
        &mut self,
        policy: SelectionPolicy,
        rate: MigrationRate,
    ) -> Result<Vec<Individual>, AlgoError> {
        select_from(self.algo.as_mut(), policy, rate, &mut self.rng)
    }

    /// Puts immigrants in according to `policy`; returns how many were accepted.
    pub fn replace_with(
        &mut self,
        migrants: &[Individual],
        policy: ReplacementPolicy,
    ) -> Result<usize, AlgoError> {
        self.algo.accept_immigrants(migrants, policy, &mut self.rng)
    }

    pub fn state(&self) -> IslandState {
        IslandState {
            id: self.id,
            spec: self.algo.spec(),
            algorithm: self.algo.state(),
            rng: self.rng.clone(),
        }
    }

    pub fn restore(state: &IslandState) -> Result<Self, AlgoError> {
        Ok(Self {
            id: state.id,
            algo: restore(&state.spec, &state.algorithm)?,
            rng: state.rng.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::replacement::replace_in_population;

    fn ind(f1: f64, f2: f64) -> Individual {
        Individual {
            x: vec![f1, f2],
            f: vec![f1, f2],
        }
    }

    /// Hand-made population: front 0 = {(0,1),(1,0)}, then (2,2), then (3,3).
    fn pop() -> Vec<Individual> {
        vec![ind(2.0, 2.0), ind(0.0, 1.0), ind(3.0, 3.0), ind(1.0, 0.0)]
    }

    #[test]
    fn worst_replacement_hits_the_worst() {
        let mut p = pop();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let m = vec![ind(5.0, 5.0)];
        assert_eq!(
            replace_in_population(&mut p, &m, ReplacementPolicy::Worst, &mut rng),
            1
        );
        assert_eq!(
            p[2],
            ind(5.0, 5.0),
            "worst (3,3) replaced even by a worse migrant"
        );
    }

    #[test]
    fn fair_replacement_only_accepts_better() {
        let mut p = pop();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let worse = vec![ind(5.0, 5.0)];
        assert_eq!(
            replace_in_population(&mut p, &worse, ReplacementPolicy::Fair, &mut rng),
            0
        );
        assert_eq!(p, pop());
        let better = vec![ind(0.5, 0.5), ind(4.0, 4.0)];
        assert_eq!(
            replace_in_population(&mut p, &better, ReplacementPolicy::Fair, &mut rng),
            1
        );
        assert!(p.contains(&ind(0.5, 0.5)));
        assert!(!p.contains(&ind(3.0, 3.0)), "(3,3) was the worst");
    }

    #[test]
    fn random_replacement_uses_distinct_slots() {
        let mut p = pop();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let m = vec![ind(9.0, 9.0), ind(8.0, 8.0), ind(7.0, 7.0)];
        assert_eq!(
            replace_in_population(&mut p, &m, ReplacementPolicy::Random, &mut rng),
            3
        );
        for x in &m {
            assert!(p.contains(x));
        }
        assert_eq!(p.len(), 4);
    }

    #[test]
    fn rates() {
        assert_eq!(MigrationRate::Count(3).count(10), Ok(3));
        assert_eq!(MigrationRate::Count(30).count(10), Ok(10));
        assert_eq!(MigrationRate::Fraction(0.25).count(10), Ok(3));
        assert!(MigrationRate::Fraction(1.5).count(10).is_err());
        let j = serde_json::to_string(&MigrationRate::Fraction(0.1)).unwrap();
        assert_eq!(j, r#"{"fraction":0.1}"#);
    }
}
