//! NSGA-II (Deb et al. 2000; thesis section 5.2.1) and its tabu variants (Tan et al. 2003;
//! sections 5.2.2 and 7.5) as ask/tell state machines. Pure: no I/O.
//!
//! # NSGA-II
//! As PaGMO's `nsga2`: each generation ranks the population (fast non-dominated sorting and
//! crowding distance), draws two random permutations, and for every group of four takes two
//! binary tournaments per permutation to pick parent pairs; each pair gives two children by
//! bounded SBX and polynomial mutation. The N children form one batch. Survival is elitist
//! (mu + lambda): the best N of parents ∪ children by rank, then crowding distance. The
//! population must be >= 8 and a multiple of 4 (PaGMO: >= 5 and a multiple of 4, which is the
//! same set of sizes).
//!
//! # NSGA-II-tabu: the individual-examination rule implemented here
//! The thesis describes the rule only in Figure 5.2, which the text lacks; its prose fixes three
//! facts: the tabu list keeps the best individuals found so far; after the genetic operators and
//! the evaluation, the new generation is checked against the tabu list and the individuals left
//! in the individual list are the next generation; tabu individuals may appear only once, so the
//! best individuals are *taken out of the evolving population* (section 6.4.1: "as the best
//! individuals are taken out of the evolving population, it is expected that this method
//! converges slower"; section 7.5: good individuals "are separated from the evolving population
//! and not able to reproduce", which is also what makes re-introduction meaningful). "Territory
//! interference" is said to play the role of the crowding distance. Hence, at the end of every
//! generation (and on the initial population), with pool = parents ∪ children:
//!
//! 1. **Tabu update.** The candidates are the tabu list ∪ the new individuals (the children, or
//!    the whole initial population). The new tabu list is their non-dominated set, duplicates of
//!    a decision vector removed. If it exceeds the capacity (`tabu_size`, default N) it is cut
//!    to the capacity by crowding distance (territory): extremes and isolated points stay.
//!    A former tabu member that a new individual dominates is dropped, as NSGA-II survival
//!    would drop it.
//! 2. **Examination.** A pool individual whose decision vector is in the new tabu list is tabu
//!    and is not admitted to the individual list: it already lives, once, in the tabu list.
//!    Former tabu members cut in step 1 lose their tabu status and join the candidates again.
//! 3. **Next generation.** The best N admitted candidates by rank and crowding (the NSGA-II
//!    survival). Should fewer than N be admissible (only possible with tiny populations or many
//!    duplicates), the population is filled with the least crowded tabu members, so its size
//!    stays N.
//!
//! Mating uses the evolving population only. The result of the run is the non-dominated set of
//! population ∪ tabu list ([`Algorithm::front`]). Why this rule: it is the only reading that
//! satisfies all three statements of the thesis (best individuals leave the population, appear
//! once, convergence is slower but still reaches the ZDT1 front), it keeps the population size
//! fixed as the batch protocol needs, and the crowding-based cut is the thesis's stated analogue
//! of territory interference. `tabu_start_generation` (default 0, as the thesis ran it) delays
//! the first tabu update, the remedy the thesis suggests in section 7.5; that first update
//! examines the whole pool, parents included.
//!
//! # NSGA-II-tabu-reintro
//! As NSGA-II-tabu, plus: after every `reintro_interval` (5) generations one tabu individual,
//! chosen uniformly at random, is moved back into the population in place of its worst member
//! (by rank and crowding), and leaves the tabu list (it may re-enter when a child beats it).

// `x % n == 0` rather than `is_multiple_of` (stable only since 1.87; rust-version is 1.85).
#![allow(clippy::manual_is_multiple_of)]

use super::core::{
    check_fitness, check_migrants, check_replace_fitness, check_state_members, check_state_vectors,
    queue_refill, restart_plan, Algorithm, Common,
};
use super::operators::{polynomial_mutation, random_vector, sbx, shuffle, tournament};
use super::params::{Nsga2Params, TabuParams};
use super::pareto::{self, crowding_distance, select_best_n};
use super::replacement::{replace_in_population, ReplacementPolicy};
use super::spec::AlgorithmSpec;
use super::types::{AlgoError, Individual};
use ascent_shared::Bounds;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

/// Which member of the NSGA-II family.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    Plain,
    Tabu,
    TabuReintro,
}

/// Population size rule shared by the family: >= 8 and a multiple of 4.
pub(crate) fn validate_population(name: &str, pop_size: usize) -> Result<(), AlgoError> {
    if pop_size < 8 || pop_size % 4 != 0 {
        return Err(AlgoError::InvalidParameter {
            field: "population".into(),
            message: format!("must be >= 8 and a multiple of 4 for {name}, got {pop_size}"),
        });
    }
    Ok(())
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
enum Pending {
    Initial(Vec<Vec<f64>>),
    Offspring(Vec<Vec<f64>>),
    Refill(Vec<usize>, Vec<Vec<f64>>),
}

impl Pending {
    fn xs(&self) -> &[Vec<f64>] {
        match self {
            Pending::Initial(x) | Pending::Offspring(x) | Pending::Refill(_, x) => x,
        }
    }
}

/// NSGA-II, NSGA-II-tabu or NSGA-II-tabu-reintro.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Nsga2 {
    variant: Variant,
    params: Nsga2Params,
    tabu_params: TabuParams,
    bounds: Bounds,
    n_obj: usize,
    pop_size: usize,
    rng: ChaCha8Rng,
    pop: Vec<Individual>,
    tabu: Vec<Individual>,
    pending: Option<Pending>,
    /// Slots queued for re-initialisation (best-kill), with their fresh decision vectors.
    refill: Vec<(usize, Vec<f64>)>,
    initialised: bool,
    generation: u64,
    evaluations: u64,
}

/// `constraint` (the index of the constraint objective) must name one of `n_obj` objectives.
pub(crate) fn check_constraint(constraint: Option<usize>, n_obj: usize) -> Result<(), AlgoError> {
    match constraint {
        Some(c) if c >= n_obj => Err(AlgoError::InvalidParameter {
            field: "constraint".into(),
            message: format!(
                "objective index {c} is out of range: there are {n_obj} objectives, indices 0 to {}",
                n_obj - 1
            ),
        }),
        _ => Ok(()),
    }
}

fn x_key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl Nsga2 {
    /// Caller ([`super::build`]) has validated everything.
    pub(crate) fn new(
        variant: Variant,
        params: Nsga2Params,
        tabu_params: TabuParams,
        bounds: Bounds,
        n_obj: usize,
        pop_size: usize,
        seed: u64,
    ) -> Self {
        Self {
            variant,
            params,
            tabu_params,
            bounds,
            n_obj,
            pop_size,
            rng: ChaCha8Rng::seed_from_u64(seed),
            pop: Vec::new(),
            tabu: Vec::new(),
            pending: None,
            refill: Vec::new(),
            initialised: false,
            generation: 0,
            evaluations: 0,
        }
    }

    pub(crate) fn from_state(state: &serde_json::Value) -> Result<Self, AlgoError> {
        let s: Self = serde_json::from_value(state.clone())
            .map_err(|e| AlgoError::State(format!("not an NSGA-II state: {e}")))?;
        s.params.validate()?;
        s.tabu_params.validate()?;
        validate_population("nsga2", s.pop_size)?;
        s.bounds
            .validate()
            .map_err(|e| AlgoError::State(format!("bounds: {e}")))?;
        if s.n_obj < 2 {
            return Err(AlgoError::State(format!("n_obj is {}", s.n_obj)));
        }
        check_constraint(s.params.constraint, s.n_obj)?;
        if s.pop.len() != if s.initialised { s.pop_size } else { 0 } {
            return Err(AlgoError::State(format!(
                "population has {} members, expected {}",
                s.pop.len(),
                s.pop_size
            )));
        }
        check_state_members("population", &s.pop, &s.bounds, s.n_obj)?;
        check_state_members("tabu", &s.tabu, &s.bounds, s.n_obj)?;
        let refill_x: Vec<Vec<f64>> = s.refill.iter().map(|(_, x)| x.clone()).collect();
        check_state_vectors("refill", &refill_x, &s.bounds)?;
        let mut slots: Vec<usize> = s.refill.iter().map(|(i, _)| *i).collect();
        if let Some(p) = &s.pending {
            check_state_vectors("pending", p.xs(), &s.bounds)?;
            let want = match p {
                Pending::Initial(_) => s.pop_size,
                Pending::Offspring(_) => s.pop_size,
                Pending::Refill(idx, _) => {
                    slots.extend_from_slice(idx);
                    idx.len()
                }
            };
            if p.xs().len() != want || (!s.initialised) != matches!(p, Pending::Initial(_)) {
                return Err(AlgoError::State("inconsistent pending batch".into()));
            }
        }
        if slots.iter().any(|&i| i >= s.pop.len()) {
            return Err(AlgoError::State("refill slot out of range".into()));
        }
        Ok(s)
    }

    fn tabu_active(&self) -> bool {
        self.variant != Variant::Plain && self.generation >= self.tabu_params.tabu_start_generation
    }

    fn tabu_capacity(&self) -> usize {
        if self.tabu_params.tabu_size == 0 {
            self.pop_size
        } else {
            self.tabu_params.tabu_size
        }
    }

    fn make_offspring(&mut self) -> Vec<Vec<f64>> {
        let n = self.pop_size;
        let f: Vec<Vec<f64>> = self.pop.iter().map(|i| i.f.clone()).collect();
        let mut shuffle1: Vec<usize> = (0..n).collect();
        let mut shuffle2: Vec<usize> = (0..n).collect();
        shuffle(&mut shuffle1, &mut self.rng);
        shuffle(&mut shuffle2, &mut self.rng);
        let (rank, cd) = pareto::rank_and_crowding_with(&f, self.params.constraint);
        let mut children = Vec::with_capacity(n);
        let p = self.params.clone();
        for i in (0..n).step_by(4) {
            for sh in [&shuffle1, &shuffle2] {
                let a = tournament(sh[i], sh[i + 1], &rank, &cd, &mut self.rng);
                let b = tournament(sh[i + 2], sh[i + 3], &rank, &cd, &mut self.rng);
                let (mut c1, mut c2) = sbx(
                    &self.pop[a].x,
                    &self.pop[b].x,
                    &self.bounds,
                    p.cr,
                    p.eta_c,
                    &mut self.rng,
                );
                polynomial_mutation(&mut c1, &self.bounds, p.m, p.eta_m, &mut self.rng);
                polynomial_mutation(&mut c2, &self.bounds, p.m, p.eta_m, &mut self.rng);
                children.push(c1);
                children.push(c2);
            }
        }
        children
    }

    /// The individual-examination rule (module docs). `pool` is parents ∪ children, `new_from`
    /// the index in `pool` where the new individuals start.
    fn examine(&mut self, pool: Vec<Individual>, new_from: usize) {
        let n = self.pop_size;
        // 1. Tabu update: non-dominated set of tabu ∪ new, unique decision vectors.
        let mut cand: Vec<Individual> = std::mem::take(&mut self.tabu);
        let old_tabu = cand.len();
        cand.extend_from_slice(&pool[new_from..]);
        let mut seen = HashSet::new();
        let mut nd: Vec<(Individual, bool)> = Vec::new(); // (individual, was in old tabu)
        let cand_f: Vec<Vec<f64>> = cand.iter().map(|i| i.f.clone()).collect();
        for &i in &pareto::fast_non_dominated_sort(&cand_f).fronts[0] {
            if seen.insert(x_key(&cand[i].x)) {
                nd.push((cand[i].clone(), i < old_tabu));
            }
        }
        let cap = self.tabu_capacity();
        let mut released: Vec<Individual> = Vec::new();
        if nd.len() > cap {
            let f: Vec<Vec<f64>> = nd.iter().map(|(i, _)| i.f.clone()).collect();
            let cd = crowding_distance(&f);
            let mut order: Vec<usize> = (0..nd.len()).collect();
            order.sort_by(|&a, &b| cd[b].total_cmp(&cd[a]).then(a.cmp(&b)));
            let keep: HashSet<usize> = order[..cap].iter().copied().collect();
            let mut kept = Vec::with_capacity(cap);
            for (k, (ind, was_tabu)) in nd.into_iter().enumerate() {
                if keep.contains(&k) {
                    kept.push(ind);
                } else if was_tabu {
                    released.push(ind);
                }
            }
            self.tabu = kept;
        } else {
            self.tabu = nd.into_iter().map(|(i, _)| i).collect();
        }
        // 2. Examination: tabu decision vectors are not admitted.
        let tabu_keys: HashSet<Vec<u64>> = self.tabu.iter().map(|t| x_key(&t.x)).collect();
        let mut admitted: Vec<Individual> = pool
            .into_iter()
            .filter(|i| !tabu_keys.contains(&x_key(&i.x)))
            .collect();
        admitted.extend(released);
        // 3. Next generation.
        if admitted.len() >= n {
            let f: Vec<Vec<f64>> = admitted.iter().map(|i| i.f.clone()).collect();
            let best = select_best_n(&f, n);
            self.pop = best.into_iter().map(|k| admitted[k].clone()).collect();
        } else {
            let need = n - admitted.len();
            let f: Vec<Vec<f64>> = self.tabu.iter().map(|i| i.f.clone()).collect();
            let cd = crowding_distance(&f);
            let mut order: Vec<usize> = (0..self.tabu.len()).collect();
            order.sort_by(|&a, &b| cd[b].total_cmp(&cd[a]).then(a.cmp(&b)));
            admitted.extend(order.iter().take(need).map(|&k| self.tabu[k].clone()));
            self.pop = admitted;
        }
    }

    fn reintroduce(&mut self) {
        if self.tabu.is_empty() {
            return;
        }
        let k = self.rng.random_range(0..self.tabu.len());
        let ind = self.tabu.remove(k);
        let order = self.best_order();
        let worst = *order.last().expect("population is not empty");
        self.pop[worst] = ind;
    }
}

impl Algorithm for Nsga2 {
    fn common(&self) -> Common<'_> {
        Common {
            population: &self.pop,
            archive: &self.tabu,
            generation: self.generation,
            evaluations: self.evaluations,
            n_obj: self.n_obj,
            bounds: &self.bounds,
            pending: self.pending.is_some(),
        }
    }

    fn spec(&self) -> AlgorithmSpec {
        match self.variant {
            Variant::Plain => AlgorithmSpec::Nsga2(self.params.clone()),
            Variant::Tabu => AlgorithmSpec::Nsga2Tabu(self.tabu_params.clone()),
            Variant::TabuReintro => AlgorithmSpec::Nsga2TabuReintro(self.tabu_params.clone()),
        }
    }

    fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(p) = &self.pending {
            return p.xs().to_vec();
        }
        let pending = if !self.initialised {
            let xs = (0..self.pop_size)
                .map(|_| random_vector(&self.bounds, &mut self.rng))
                .collect();
            Pending::Initial(xs)
        } else if !self.refill.is_empty() {
            let (idx, xs) = std::mem::take(&mut self.refill).into_iter().unzip();
            Pending::Refill(idx, xs)
        } else {
            Pending::Offspring(self.make_offspring())
        };
        let xs = pending.xs().to_vec();
        self.pending = Some(pending);
        xs
    }

    fn tell(&mut self, fitness: Vec<Vec<f64>>) -> Result<(), AlgoError> {
        let Some(pending) = &self.pending else {
            return Err(AlgoError::NoPendingAsk);
        };
        check_fitness(&fitness, pending.xs().len(), self.n_obj)?;
        let pending = self.pending.take().expect("checked above");
        self.evaluations += fitness.len() as u64;
        match pending {
            Pending::Initial(xs) => {
                let pool: Vec<Individual> = xs
                    .into_iter()
                    .zip(fitness)
                    .map(|(x, f)| Individual { x, f })
                    .collect();
                self.initialised = true;
                self.generation = 0;
                if self.tabu_active() {
                    self.examine(pool, 0);
                } else {
                    self.pop = pool;
                }
            }
            Pending::Refill(idx, xs) => {
                for ((i, x), f) in idx.into_iter().zip(xs).zip(fitness) {
                    self.pop[i] = Individual { x, f };
                }
            }
            Pending::Offspring(xs) => {
                let mut pool = std::mem::take(&mut self.pop);
                pool.extend(
                    xs.into_iter()
                        .zip(fitness)
                        .map(|(x, f)| Individual { x, f }),
                );
                self.generation += 1;
                if self.tabu_active() {
                    // On the first tabu generation (delayed start) the whole pool is examined.
                    let first = self.generation == self.tabu_params.tabu_start_generation;
                    let new_from = if first { 0 } else { self.pop_size };
                    self.examine(pool, new_from);
                    if self.variant == Variant::TabuReintro
                        && self.generation % self.tabu_params.reintro_interval == 0
                    {
                        self.reintroduce();
                    }
                } else {
                    let f: Vec<Vec<f64>> = pool.iter().map(|i| i.f.clone()).collect();
                    let best =
                        pareto::select_best_n_with(&f, self.pop_size, self.params.constraint);
                    self.pop = best.into_iter().map(|k| pool[k].clone()).collect();
                }
            }
        }
        Ok(())
    }

    fn best_order(&self) -> Vec<usize> {
        let f: Vec<Vec<f64>> = self.pop.iter().map(|i| i.f.clone()).collect();
        pareto::sort_population_with(&f, self.params.constraint)
    }

    fn replace_fitness(&mut self, f: Vec<Vec<f64>>) -> Result<(), AlgoError> {
        let n_obj = check_replace_fitness(
            self.pending.is_some(),
            &f,
            self.pop.len(),
            self.tabu.len(),
            self.n_obj,
        )?;
        check_constraint(self.params.constraint, n_obj)?;
        let mut it = f.into_iter();
        for ind in self.pop.iter_mut() {
            ind.f = it.next().expect("length checked");
        }
        let rest: Vec<Vec<f64>> = it.collect();
        if rest.len() == self.tabu.len() && !rest.is_empty() {
            for (t, f) in self.tabu.iter_mut().zip(rest) {
                t.f = f;
            }
        } else {
            let by_x: std::collections::HashMap<Vec<u64>, Vec<f64>> = self
                .pop
                .iter()
                .map(|i| (x_key(&i.x), i.f.clone()))
                .collect();
            self.tabu = std::mem::take(&mut self.tabu)
                .into_iter()
                .filter_map(|mut t| {
                    by_x.get(&x_key(&t.x)).map(|f| {
                        t.f = f.clone();
                        t
                    })
                })
                .collect();
        }
        // Re-rank the memory: only the non-dominated tabu members stay tabu.
        self.tabu = pareto::non_dominated(&self.tabu);
        self.n_obj = n_obj;
        Ok(())
    }

    fn reinitialise(&mut self, indices: &[usize]) -> Result<(), AlgoError> {
        queue_refill(
            self.pending.is_some(),
            self.pop.len(),
            indices,
            &mut self.refill,
            &self.bounds,
            &mut self.rng,
        )
    }

    fn accept_immigrants(
        &mut self,
        migrants: &[Individual],
        policy: ReplacementPolicy,
        rng: &mut ChaCha8Rng,
    ) -> Result<usize, AlgoError> {
        if self.pending.is_some() {
            return Err(AlgoError::Busy("accept_immigrants"));
        }
        check_migrants(migrants, &self.bounds, self.n_obj)?;
        Ok(replace_in_population(&mut self.pop, migrants, policy, rng))
    }

    fn state(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("NSGA-II state is plain data with finite numbers")
    }

    fn restart_within(&mut self, bounds: Bounds, centre: Individual) -> Result<(), AlgoError> {
        let (pop, refill) = restart_plan(
            self.pending.is_some() || !self.initialised,
            &self.bounds,
            &bounds,
            &centre,
            self.n_obj,
            self.pop_size,
            &mut self.rng,
        )?;
        self.bounds = bounds;
        self.pop = pop;
        self.refill = refill;
        self.tabu.clear();
        Ok(())
    }
}
