//! MOEA/D-DE (Zhang and Li 2007; Li and Zhang 2009; thesis section 5.2.4) as an ask/tell
//! state machine, in batch and sequential (steady-state) form. Pure: no I/O.
//!
//! Per child for subproblem `n` (PaGMO's `moead`): with probability `realb` (or always, without
//! `preserve_diversity`) the mating pool is the neighbourhood B(n) of the T nearest weights
//! (n included), otherwise the whole population; two distinct parents r1, r2 are drawn from it;
//! DE gives `x_n + F (x_r1 - x_r2)` per gene with probability CR; a gene that leaves its bounds
//! is reset at random between the bound and the parent's gene (PaGMO); polynomial mutation with
//! probability 1/D and index eta_m follows. After evaluation: the ideal point takes the child's
//! objectives where better; the child replaces subproblem n if its scalarised fitness is
//! better, then tries the pool members in random order, stopping once `limit` replacements have
//! been made (PaGMO's count includes the first try on n, and checks the limit after each try of
//! the pool, so up to limit + 1 replacements can happen, as in PaGMO). The external population
//! (EP) keeps the non-dominated children (Li and Zhang's step 9), capped at `external_size` by
//! crowding distance at the end of every generation.
//!
//! **Batch form** (`moead`): PaGMO's MOEA/D is steady state, one evaluation at a time, each
//! child seeing the updates of the previous ones. Here a generation draws the shuffled
//! subproblem order, makes *all* N children from the state at the start of the generation,
//! asks for them as one batch, and on `tell` applies the updates (ideal point, replacements, EP)
//! in batch order, which is the shuffled order in which they were made. Children made later in
//! the generation therefore do not see the replacements of earlier ones; the cost of this is
//! measured in `coordinator/README.md` (Algorithms) against the sequential form.
//!
//! **Sequential form** (`moead-sequential`): one child per ask, updates applied at its tell,
//! exactly PaGMO's order of operations; a generation is N tells. It is the reference.
//!
//! Unlike PaGMO, which recomputes the ideal point from the population at every `evolve` call,
//! the ideal point here is the best seen so far (Zhang and Li's z), kept in the state.
//! Member `i` of the population is always the incumbent of weight `i`: migration replaces
//! through subproblems and never reorders.

use super::core::{
    check_fitness, check_migrants, check_replace_fitness, check_state_members, check_state_vectors,
    queue_refill, restart_plan, Algorithm, Common,
};
use super::operators::{polynomial_mutation, random_vector, shuffle};
use super::params::{MoeadParams, WeightGeneration};
use super::pareto::{crowding_distance, dominates};
use super::replacement::{replace_in_population, ReplacementPolicy};
use super::spec::AlgorithmSpec;
use super::types::{AlgoError, Individual};
use super::weights::{self, decompose, grid_divisions};
use ascent_shared::Bounds;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Population size rule: >= n_obj, > T, and for grid weights exactly C(H+m-1, m-1).
pub(crate) fn validate_population(
    p: &MoeadParams,
    n_obj: usize,
    pop_size: usize,
) -> Result<(), AlgoError> {
    if n_obj >= 2 && p.weight_generation == WeightGeneration::Grid {
        if let Err((below, above)) = grid_divisions(n_obj, pop_size) {
            let near = match below {
                Some(b) => format!("{b} or {above}"),
                None => format!("{above}"),
            };
            return Err(AlgoError::InvalidParameter {
                field: "population".into(),
                message: format!(
                    "{pop_size} cannot be made by grid weights for {n_obj} objectives \
                     (C(H+{m1}, {m1}) for an integer H); nearest valid sizes: {near}",
                    m1 = n_obj - 1
                ),
            });
        }
    }
    if pop_size < n_obj.max(3) {
        return Err(AlgoError::InvalidParameter {
            field: "population".into(),
            message: format!(
                "must be >= {} for moead with {n_obj} objectives, got {pop_size}",
                n_obj.max(3)
            ),
        });
    }
    if p.neighbours > pop_size - 1 {
        return Err(AlgoError::InvalidParameter {
            field: "neighbours".into(),
            message: format!(
                "T = {} is too large for a population of {pop_size} (must be <= population - 1)",
                p.neighbours
            ),
        });
    }
    Ok(())
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
enum Pending {
    Initial(Vec<Vec<f64>>),
    /// Children with their subproblem and whether they mated in the whole population.
    Children {
        xs: Vec<Vec<f64>>,
        sub: Vec<usize>,
        whole: Vec<bool>,
    },
    Refill(Vec<usize>, Vec<Vec<f64>>),
}

impl Pending {
    fn xs(&self) -> &[Vec<f64>] {
        match self {
            Pending::Initial(x) | Pending::Children { xs: x, .. } | Pending::Refill(_, x) => x,
        }
    }
}

/// MOEA/D, batch or sequential.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Moead {
    params: MoeadParams,
    sequential: bool,
    bounds: Bounds,
    n_obj: usize,
    pop_size: usize,
    rng: ChaCha8Rng,
    weights: Vec<Vec<f64>>,
    neigh: Vec<Vec<usize>>,
    pop: Vec<Individual>,
    ideal: Vec<f64>,
    ep: Vec<Individual>,
    pending: Option<Pending>,
    refill: Vec<(usize, Vec<f64>)>,
    /// Sequential form: this generation's subproblem order and position in it.
    order: Vec<usize>,
    cursor: usize,
    initialised: bool,
    generation: u64,
    evaluations: u64,
}

impl Moead {
    pub(crate) fn new(
        params: MoeadParams,
        sequential: bool,
        bounds: Bounds,
        n_obj: usize,
        pop_size: usize,
        seed: u64,
    ) -> Result<Self, AlgoError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let weights = weights::generate(params.weight_generation, n_obj, pop_size, &mut rng)?;
        let neigh = weights::neighbourhoods(&weights, params.neighbours);
        Ok(Self {
            params,
            sequential,
            bounds,
            n_obj,
            pop_size,
            rng,
            weights,
            neigh,
            pop: Vec::new(),
            ideal: Vec::new(),
            ep: Vec::new(),
            pending: None,
            refill: Vec::new(),
            order: Vec::new(),
            cursor: 0,
            initialised: false,
            generation: 0,
            evaluations: 0,
        })
    }

    pub(crate) fn from_state(state: &serde_json::Value) -> Result<Self, AlgoError> {
        let s: Self = serde_json::from_value(state.clone())
            .map_err(|e| AlgoError::State(format!("not a MOEA/D state: {e}")))?;
        s.params.validate()?;
        if s.weights.len() != s.pop_size || s.neigh.len() != s.pop_size {
            return Err(AlgoError::State(format!(
                "{} weights and {} neighbourhoods for a population of {}",
                s.weights.len(),
                s.neigh.len(),
                s.pop_size
            )));
        }
        s.bounds
            .validate()
            .map_err(|e| AlgoError::State(format!("bounds: {e}")))?;
        validate_population(&s.params, s.n_obj, s.pop_size)
            .map_err(|e| AlgoError::State(e.to_string()))?;
        if s.pop.len() != if s.initialised { s.pop_size } else { 0 } {
            return Err(AlgoError::State(format!(
                "population has {} members, expected {}",
                s.pop.len(),
                s.pop_size
            )));
        }
        if s.weights
            .iter()
            .any(|w| w.len() != s.n_obj || w.iter().any(|v| !v.is_finite()))
        {
            return Err(AlgoError::State(
                "weights: wrong length or not finite".into(),
            ));
        }
        if s.neigh
            .iter()
            .any(|b| b.len() < 2 || b.iter().any(|&j| j >= s.pop_size))
        {
            return Err(AlgoError::State(
                "neighbourhoods: index out of range".into(),
            ));
        }
        if s.initialised && (s.ideal.len() != s.n_obj || s.ideal.iter().any(|v| !v.is_finite())) {
            return Err(AlgoError::State(
                "ideal point: wrong length or not finite".into(),
            ));
        }
        check_state_members("population", &s.pop, &s.bounds, s.n_obj)?;
        check_state_members("external", &s.ep, &s.bounds, s.n_obj)?;
        let refill_x: Vec<Vec<f64>> = s.refill.iter().map(|(_, x)| x.clone()).collect();
        check_state_vectors("refill", &refill_x, &s.bounds)?;
        let mut sorted = s.order.clone();
        sorted.sort_unstable();
        if s.sequential && s.cursor > 0 && sorted != (0..s.pop_size).collect::<Vec<_>>() {
            return Err(AlgoError::State(
                "order: not a permutation of the subproblems".into(),
            ));
        }
        if s.cursor >= s.pop_size.max(1) {
            return Err(AlgoError::State("cursor out of range".into()));
        }
        let mut slots: Vec<usize> = s.refill.iter().map(|(i, _)| *i).collect();
        if let Some(p) = &s.pending {
            check_state_vectors("pending", p.xs(), &s.bounds)?;
            let ok = match p {
                Pending::Initial(xs) => !s.initialised && xs.len() == s.pop_size,
                Pending::Children { xs, sub, whole } => {
                    s.initialised
                        && sub.len() == xs.len()
                        && whole.len() == xs.len()
                        && sub.iter().all(|&j| j < s.pop_size)
                }
                Pending::Refill(idx, xs) => {
                    slots.extend_from_slice(idx);
                    s.initialised && idx.len() == xs.len()
                }
            };
            if !ok {
                return Err(AlgoError::State("inconsistent pending batch".into()));
            }
        }
        if slots.iter().any(|&i| i >= s.pop.len()) {
            return Err(AlgoError::State("refill slot out of range".into()));
        }
        Ok(s)
    }

    /// The weight vector of every subproblem (member `i` of the population solves weight `i`).
    pub fn weights(&self) -> &[Vec<f64>] {
        &self.weights
    }

    /// The ideal point (best value seen per objective).
    pub fn ideal_point(&self) -> &[f64] {
        &self.ideal
    }

    fn ep_capacity(&self) -> usize {
        if self.params.external_size == 0 {
            self.pop_size
        } else {
            self.params.external_size
        }
    }

    fn g(&self, f: &[f64], j: usize) -> f64 {
        decompose(self.params.decomposition, f, &self.weights[j], &self.ideal)
    }

    /// Makes the child of subproblem `n` from the current state.
    fn make_child(&mut self, n: usize) -> (Vec<f64>, bool) {
        let p = &self.params;
        let whole = self.rng.random::<f64>() >= p.realb && p.preserve_diversity;
        // Two distinct parents from the pool.
        let mut parents = [usize::MAX; 2];
        let mut got = 0;
        while got < 2 {
            let c = if whole {
                self.rng.random_range(0..self.pop_size)
            } else {
                self.neigh[n][self.rng.random_range(0..self.neigh[n].len())]
            };
            if got == 1 && parents[0] == c {
                continue;
            }
            parents[got] = c;
            got += 1;
        }
        let dim = self.bounds.dim();
        let xn = &self.pop[n].x;
        let (a, b) = (&self.pop[parents[0]].x, &self.pop[parents[1]].x);
        let mut child = Vec::with_capacity(dim);
        for k in 0..dim {
            let (lb, ub) = (self.bounds.lower[k], self.bounds.upper[k]);
            let v = if self.rng.random::<f64>() < p.cr {
                let mut v = xn[k] + p.f * (a[k] - b[k]);
                if v < lb {
                    v = lb + self.rng.random::<f64>() * (xn[k] - lb);
                }
                if v > ub {
                    v = ub - self.rng.random::<f64>() * (ub - xn[k]);
                }
                v
            } else {
                xn[k]
            };
            child.push(v);
        }
        let pm = 1.0 / dim as f64;
        polynomial_mutation(&mut child, &self.bounds, pm, p.eta_m, &mut self.rng);
        (child, whole)
    }

    fn update_ideal(&mut self, f: &[f64]) {
        for (z, v) in self.ideal.iter_mut().zip(f) {
            if *v < *z {
                *z = *v;
            }
        }
    }

    /// Adds `ind` to the EP if no member dominates or equals it, dropping those it dominates.
    fn update_ep(&mut self, ind: &Individual) {
        if self
            .ep
            .iter()
            .any(|e| dominates(&e.f, &ind.f) || e.f == ind.f)
        {
            return;
        }
        self.ep.retain(|e| !dominates(&ind.f, &e.f));
        self.ep.push(ind.clone());
    }

    /// Cuts the EP to capacity by crowding distance (largest kept; order preserved).
    fn truncate_ep(&mut self) {
        let cap = self.ep_capacity();
        if self.ep.len() <= cap {
            return;
        }
        let f: Vec<Vec<f64>> = self.ep.iter().map(|e| e.f.clone()).collect();
        let cd = crowding_distance(&f);
        let mut order: Vec<usize> = (0..f.len()).collect();
        order.sort_by(|&a, &b| cd[b].total_cmp(&cd[a]).then(a.cmp(&b)));
        let mut keep = vec![false; f.len()];
        for &k in &order[..cap] {
            keep[k] = true;
        }
        let mut i = 0;
        self.ep.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }

    /// Applies the updates of one evaluated child of subproblem `n`.
    fn apply_child(&mut self, n: usize, whole: bool, x: Vec<f64>, f: Vec<f64>) {
        self.update_ideal(&f);
        let mut time = 0usize;
        if self.g(&f, n) < self.g(&self.pop[n].f, n) {
            self.pop[n] = Individual {
                x: x.clone(),
                f: f.clone(),
            };
            time += 1;
        }
        let size = if whole {
            self.pop_size
        } else {
            self.neigh[n].len()
        };
        let mut sh: Vec<usize> = (0..size).collect();
        shuffle(&mut sh, &mut self.rng);
        for &k in &sh {
            let pick = if whole { k } else { self.neigh[n][k] };
            if self.g(&f, pick) < self.g(&self.pop[pick].f, pick) {
                self.pop[pick] = Individual {
                    x: x.clone(),
                    f: f.clone(),
                };
                time += 1;
            }
            if self.params.preserve_diversity && time >= self.params.limit {
                break;
            }
        }
        self.update_ep(&Individual { x, f });
    }

    /// New weight vectors (a stage with another objective count): neighbourhoods are rebuilt
    /// and the population is re-assigned greedily, weight 0 first, each weight taking the
    /// unassigned member with the lowest scalarised fitness (ties by index).
    fn reassign(&mut self, w: Vec<Vec<f64>>) {
        self.neigh = weights::neighbourhoods(&w, self.params.neighbours);
        self.weights = w;
        let old = std::mem::take(&mut self.pop);
        let mut free = vec![true; old.len()];
        let mut pop = Vec::with_capacity(old.len());
        for j in 0..old.len() {
            let mut best: Option<(usize, f64)> = None;
            for (i, ind) in old.iter().enumerate() {
                if !free[i] {
                    continue;
                }
                let g = self.g(&ind.f, j);
                if best.is_none_or(|(_, b)| g < b) {
                    best = Some((i, g));
                }
            }
            let (i, _) = best.expect("as many members as weights");
            free[i] = false;
            pop.push(old[i].clone());
        }
        self.pop = pop;
    }

    fn recompute_ideal(&mut self) {
        let mut z = vec![f64::INFINITY; self.n_obj];
        for i in self.pop.iter().chain(&self.ep) {
            for (a, b) in z.iter_mut().zip(&i.f) {
                *a = a.min(*b);
            }
        }
        self.ideal = z;
    }
}

impl Algorithm for Moead {
    fn common(&self) -> Common<'_> {
        Common {
            population: &self.pop,
            archive: &self.ep,
            generation: self.generation,
            evaluations: self.evaluations,
            n_obj: self.n_obj,
            bounds: &self.bounds,
            pending: self.pending.is_some(),
        }
    }

    fn spec(&self) -> AlgorithmSpec {
        if self.sequential {
            AlgorithmSpec::MoeadSequential(self.params.clone())
        } else {
            AlgorithmSpec::Moead(self.params.clone())
        }
    }

    fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(p) = &self.pending {
            return p.xs().to_vec();
        }
        let pending = if !self.initialised {
            Pending::Initial(
                (0..self.pop_size)
                    .map(|_| random_vector(&self.bounds, &mut self.rng))
                    .collect(),
            )
        } else if !self.refill.is_empty() {
            let (idx, xs) = std::mem::take(&mut self.refill).into_iter().unzip();
            Pending::Refill(idx, xs)
        } else if self.sequential {
            if self.cursor == 0 {
                self.order = (0..self.pop_size).collect();
                let mut o = std::mem::take(&mut self.order);
                shuffle(&mut o, &mut self.rng);
                self.order = o;
            }
            let n = self.order[self.cursor];
            let (x, w) = self.make_child(n);
            Pending::Children {
                xs: vec![x],
                sub: vec![n],
                whole: vec![w],
            }
        } else {
            let mut order: Vec<usize> = (0..self.pop_size).collect();
            shuffle(&mut order, &mut self.rng);
            let mut xs = Vec::with_capacity(self.pop_size);
            let mut whole = Vec::with_capacity(self.pop_size);
            for &n in &order {
                let (x, w) = self.make_child(n);
                xs.push(x);
                whole.push(w);
            }
            Pending::Children {
                xs,
                sub: order,
                whole,
            }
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
                self.pop = xs
                    .into_iter()
                    .zip(fitness)
                    .map(|(x, f)| Individual { x, f })
                    .collect();
                self.ep.clear();
                let pop = self.pop.clone();
                for i in &pop {
                    self.update_ep(i);
                }
                self.truncate_ep();
                self.recompute_ideal();
                self.initialised = true;
                self.generation = 0;
            }
            Pending::Refill(idx, xs) => {
                for ((i, x), f) in idx.into_iter().zip(xs).zip(fitness) {
                    self.update_ideal(&f);
                    let ind = Individual { x, f };
                    self.update_ep(&ind);
                    self.pop[i] = ind;
                }
                self.truncate_ep();
            }
            Pending::Children { xs, sub, whole } => {
                for (((x, f), n), w) in xs.into_iter().zip(fitness).zip(sub).zip(whole) {
                    self.apply_child(n, w, x, f);
                }
                if self.sequential {
                    self.cursor += 1;
                    if self.cursor == self.pop_size {
                        self.cursor = 0;
                        self.generation += 1;
                        self.truncate_ep();
                    }
                } else {
                    self.generation += 1;
                    self.truncate_ep();
                }
            }
        }
        Ok(())
    }

    fn replace_fitness(&mut self, f: Vec<Vec<f64>>) -> Result<(), AlgoError> {
        let n_obj = check_replace_fitness(
            self.pending.is_some(),
            &f,
            self.pop.len(),
            self.ep.len(),
            self.n_obj,
        )?;
        let new_weights = if n_obj != self.n_obj {
            validate_population(&self.params, n_obj, self.pop_size)?;
            Some(weights::generate(
                self.params.weight_generation,
                n_obj,
                self.pop_size,
                &mut self.rng,
            )?)
        } else {
            None
        };
        self.n_obj = n_obj;
        let mut it = f.into_iter();
        for ind in self.pop.iter_mut() {
            ind.f = it.next().expect("length checked");
        }
        let rest: Vec<Vec<f64>> = it.collect();
        let old_ep = std::mem::take(&mut self.ep);
        let mut candidates: Vec<Individual> = Vec::new();
        if !rest.is_empty() {
            candidates.extend(old_ep.into_iter().zip(rest).map(|(mut e, f)| {
                e.f = f;
                e
            }));
        }
        candidates.extend(self.pop.iter().cloned());
        for c in &candidates {
            self.update_ep(c);
        }
        self.truncate_ep();
        self.recompute_ideal();
        if let Some(w) = new_weights {
            self.reassign(w);
        }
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

    /// Replacement through subproblems. For each migrant, in order, the ideal point is updated
    /// and the subproblem it suits best is found among those not yet replaced in this batch:
    /// `worst` and `fair` take the subproblem with the largest improvement
    /// g(x_j | λ_j) − g(migrant | λ_j); `fair` replaces only if that improvement is positive,
    /// `worst` always; `random` takes a random free subproblem. Weights never move.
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
        if matches!(
            policy,
            ReplacementPolicy::WorstPlain | ReplacementPolicy::FairPlain
        ) {
            // Plain replacement: slots by rank, as any island; the ideal point sees every
            // migrant and the external population the ones that entered.
            for m in migrants {
                self.update_ideal(&m.f);
            }
            let count = replace_in_population(&mut self.pop, migrants, policy, rng);
            let entered: Vec<Individual> = migrants
                .iter()
                .filter(|m| self.pop.contains(m))
                .cloned()
                .collect();
            for m in &entered {
                self.update_ep(m);
            }
            self.truncate_ep();
            return Ok(count);
        }
        let mut taken = vec![false; self.pop_size];
        let mut count = 0;
        for m in migrants {
            if count == self.pop_size {
                break;
            }
            self.update_ideal(&m.f);
            let slot = match policy {
                ReplacementPolicy::Random => {
                    let free: Vec<usize> = (0..self.pop_size).filter(|&j| !taken[j]).collect();
                    Some(free[rng.random_range(0..free.len())])
                }
                ReplacementPolicy::Worst
                | ReplacementPolicy::Fair
                | ReplacementPolicy::WorstPlain
                | ReplacementPolicy::FairPlain => {
                    let mut best: Option<(usize, f64)> = None;
                    for j in (0..self.pop_size).filter(|&j| !taken[j]) {
                        let gain = self.g(&self.pop[j].f, j) - self.g(&m.f, j);
                        if best.is_none_or(|(_, g)| gain > g) {
                            best = Some((j, gain));
                        }
                    }
                    best.and_then(|(j, gain)| {
                        (policy == ReplacementPolicy::Worst || gain > 0.0).then_some(j)
                    })
                }
            };
            if let Some(j) = slot {
                taken[j] = true;
                self.pop[j] = m.clone();
                self.update_ep(m);
                count += 1;
            }
        }
        self.truncate_ep();
        Ok(count)
    }

    fn state(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("MOEA/D state is plain data with finite numbers")
    }

    /// As the trait says; the ideal point restarts at the centre's fitness, the external
    /// population at the centre, and a sequential generation must be complete (cursor 0).
    fn restart_within(&mut self, bounds: Bounds, centre: Individual) -> Result<(), AlgoError> {
        let (pop, refill) = restart_plan(
            self.pending.is_some() || !self.initialised || self.cursor != 0,
            &self.bounds,
            &bounds,
            &centre,
            self.n_obj,
            self.pop_size,
            &mut self.rng,
        )?;
        self.bounds = bounds;
        self.ideal = centre.f.clone();
        self.pop = pop;
        self.refill = refill;
        self.ep = vec![centre];
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-made 3-subproblem population, grid weights w0 = (0, 1), w1 = (0.5, 0.5),
    /// w2 = (1, 0); incumbents f = (0, 1), (0.5, 0.5), (1, 0); ideal (0, 0). Tchebycheff with a
    /// zero weight counted as 1e-4 (PaGMO): incumbents score 1.0, 0.25, 1.0.
    fn hand_made() -> Moead {
        let params = MoeadParams {
            neighbours: 2,
            ..Default::default()
        };
        let mut m = Moead::new(params, false, Bounds::uniform(2, 0.0, 1.0), 2, 3, 1).unwrap();
        assert_eq!(
            m.weights,
            vec![vec![0.0, 1.0], vec![0.5, 0.5], vec![1.0, 0.0]]
        );
        let _ = m.ask();
        m.tell(vec![vec![0.0, 1.0], vec![0.5, 0.5], vec![1.0, 0.0]])
            .unwrap();
        m
    }

    fn mig(f: [f64; 2]) -> Individual {
        Individual {
            x: vec![0.5, 0.5],
            f: f.to_vec(),
        }
    }

    #[test]
    fn immigrants_go_to_the_subproblem_they_improve_most() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut m = hand_made();
        // (0.2, 0.3) scores 0.3, 0.15, 0.2: gains 0.7, 0.1, 0.8 -> subproblem 2.
        // (0.9, 0.9) then scores 0.9, 0.45 on the free 0 and 1: gains 0.1, -0.2 -> subproblem 0.
        let n = m
            .accept_immigrants(
                &[mig([0.2, 0.3]), mig([0.9, 0.9])],
                ReplacementPolicy::Fair,
                &mut rng,
            )
            .unwrap();
        assert_eq!(n, 2);
        assert_eq!(m.pop[2].f, vec![0.2, 0.3]);
        assert_eq!(m.pop[0].f, vec![0.9, 0.9]);
        assert_eq!(m.pop[1].f, vec![0.5, 0.5], "untouched");
        // (5, 5) improves nothing: fair refuses, worst forces it onto the best-suited slot.
        let mut m = hand_made();
        let junk = [mig([5.0, 5.0])];
        assert_eq!(
            m.accept_immigrants(&junk, ReplacementPolicy::Fair, &mut rng)
                .unwrap(),
            0
        );
        assert_eq!(
            m.accept_immigrants(&junk, ReplacementPolicy::Worst, &mut rng)
                .unwrap(),
            1
        );
        // Gains 1 - 5 = -4, 0.25 - 2.5 = -2.25, 1 - 5 = -4: subproblem 1.
        assert_eq!(m.pop[1].f, vec![5.0, 5.0]);
        assert_eq!(m.weights[1], vec![0.5, 0.5], "weights never move");
        // A better migrant moves the ideal point.
        let mut m = hand_made();
        m.accept_immigrants(&[mig([-1.0, 0.5])], ReplacementPolicy::Random, &mut rng)
            .unwrap();
        assert_eq!(m.ideal, vec![-1.0, 0.0]);
    }
}
