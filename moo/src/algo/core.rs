//! The ask/tell [`Algorithm`] trait and the checks and restart plan its implementations share.

use super::operators;
use super::pareto;
use super::replacement::ReplacementPolicy;
use super::spec::AlgorithmSpec;
use super::types::{AlgoError, Individual};
use ascent_shared::Bounds;
use rand_chacha::ChaCha8Rng;

/// What every algorithm keeps alike, borrowed: the accessors of [`Algorithm`] read it, so that
/// an implementation writes [`Algorithm::common`] once instead of eight identical accessors.
#[derive(Clone, Copy, Debug)]
pub struct Common<'a> {
    pub population: &'a [Individual],
    pub archive: &'a [Individual],
    pub generation: u64,
    pub evaluations: u64,
    pub n_obj: usize,
    pub bounds: &'a Bounds,
    pub pending: bool,
}

/// An ask/tell multi-objective optimiser. See the module docs for the protocol.
pub trait Algorithm: Send {
    /// The state every algorithm has alike (population, archive, counters, bounds, whether an
    /// ask is pending), which the accessors below read.
    fn common(&self) -> Common<'_>;
    fn name(&self) -> &'static str {
        self.spec().name()
    }
    /// The spec this algorithm was built from.
    fn spec(&self) -> AlgorithmSpec;
    /// Next batch of decision vectors to evaluate. The first call returns the initial population
    /// (uniform random in bounds). Repeated calls before `tell` return the same batch.
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// Fitness of the last ask, same order and length. Errors on length/dimension mismatch or
    /// non-finite fitness; on error nothing changes and the ask stays pending.
    fn tell(&mut self, fitness: Vec<Vec<f64>>) -> Result<(), AlgoError>;
    /// Whether an ask is awaiting its tell.
    fn is_pending(&self) -> bool {
        self.common().pending
    }
    /// The current population (empty before the initial population is told). For MOEA/D,
    /// member `i` belongs to weight vector `i`.
    fn population(&self) -> &[Individual] {
        self.common().population
    }
    /// The algorithm's memory of good solutions: the tabu list (NSGA-II-tabu) or the external
    /// population (MOEA/D); empty for NSGA-II.
    fn archive(&self) -> &[Individual] {
        self.common().archive
    }
    /// Non-dominated members of population ∪ archive (duplicates removed): the result.
    fn front(&self) -> Vec<Individual> {
        let mut all: Vec<Individual> = self.population().to_vec();
        all.extend_from_slice(self.archive());
        pareto::non_dominated(&all)
    }
    /// Completed generations (0 after the initial population is told).
    fn generation(&self) -> u64 {
        self.common().generation
    }
    /// Fitness vectors received so far.
    fn evaluations(&self) -> u64 {
        self.common().evaluations
    }
    fn n_obj(&self) -> usize {
        self.common().n_obj
    }
    fn bounds(&self) -> &Bounds {
        self.common().bounds
    }
    /// Recompute-free fitness swap for a stage switch. `f` holds new fitness for every
    /// population member (same order as [`Algorithm::population`]), optionally followed by new
    /// fitness for every archive member (same order as [`Algorithm::archive`]). With the
    /// population only, archive members whose decision vector is in the population take that
    /// fitness and the others are dropped. Rankings, ideal point and archive are then rebuilt.
    /// The new objective count may differ from the old one.
    fn replace_fitness(&mut self, f: Vec<Vec<f64>>) -> Result<(), AlgoError>;
    /// Population indices from best to worst (non-domination rank, then crowding distance).
    fn best_order(&self) -> Vec<usize> {
        let f: Vec<Vec<f64>> = self.population().iter().map(|i| i.f.clone()).collect();
        pareto::sort_population(&f)
    }
    /// Re-initialises the given population slots with fresh uniform random decision vectors;
    /// the next `ask` returns them (and only them) for evaluation, and its `tell` puts them in
    /// place without completing a generation. Used by best-kill migration.
    fn reinitialise(&mut self, indices: &[usize]) -> Result<(), AlgoError>;
    /// Puts immigrants into the population according to `policy`; returns how many were
    /// accepted. MOEA/D replaces through its subproblems so that member `i` stays the solution
    /// of weight `i`.
    fn accept_immigrants(
        &mut self,
        migrants: &[Individual],
        policy: ReplacementPolicy,
        rng: &mut ChaCha8Rng,
    ) -> Result<usize, AlgoError>;
    /// Full state (parameters, population, RNG, memory) for checkpoints: [`restore`] continues
    /// bit-identically.
    fn state(&self) -> serde_json::Value;
    /// Restarts the island inside new `bounds` (a bounds-shrinking stage, thesis approach 4):
    /// the bounds are replaced, the archive (tabu list, external population) is emptied,
    /// population slot 0 becomes `centre` and every other slot is re-initialised with a
    /// uniform random vector in the new bounds, drawn from the algorithm's own generator in slot
    /// order. Until the next ask/tell (which evaluates the re-initialised slots without
    /// completing a generation) those slots hold copies of `centre`, so the population is
    /// always inside the bounds. Queued best-kill refills are dropped. The generation counter
    /// is kept. Refused while an ask awaits its tell, for bounds of another dimension, or for a
    /// centre outside the bounds or with the wrong objective count.
    fn restart_within(&mut self, bounds: Bounds, centre: Individual) -> Result<(), AlgoError>;
}

/// A restarted population and its refill queue (slot, fresh decision vector).
pub(crate) type RestartPlan = (Vec<Individual>, Vec<(usize, Vec<f64>)>);

/// Checks the arguments of [`Algorithm::restart_within`] and builds the new population (slot
/// 0 the centre, the others copies of it) and the refill queue (fresh vectors for slots
/// `1..pop_size` from `rng`).
pub(crate) fn restart_plan(
    busy: bool,
    old: &Bounds,
    bounds: &Bounds,
    centre: &Individual,
    n_obj: usize,
    pop_size: usize,
    rng: &mut ChaCha8Rng,
) -> Result<RestartPlan, AlgoError> {
    if busy {
        return Err(AlgoError::Busy("restart_within"));
    }
    if pop_size < 2 {
        return Err(AlgoError::InvalidParameter {
            field: "population".into(),
            message: format!(
                "a restart keeps the centre and needs at least 2 members, got {pop_size}"
            ),
        });
    }
    check_bounds(bounds)?;
    if bounds.dim() != old.dim() {
        return Err(AlgoError::InvalidBounds(format!(
            "new bounds have dimension {}, the problem has {}",
            bounds.dim(),
            old.dim()
        )));
    }
    check_migrants(std::slice::from_ref(centre), bounds, n_obj).map_err(|e| match e {
        AlgoError::InvalidMigrant { message, .. } => AlgoError::InvalidParameter {
            field: "centre".into(),
            message,
        },
        other => other,
    })?;
    let pop = vec![centre.clone(); pop_size];
    let refill = (1..pop_size)
        .map(|i| (i, operators::random_vector(bounds, rng)))
        .collect();
    Ok((pop, refill))
}

/// Checks a told batch: length, objective count, finiteness.
pub(crate) fn check_fitness(
    fitness: &[Vec<f64>],
    expected_len: usize,
    n_obj: usize,
) -> Result<(), AlgoError> {
    if fitness.len() != expected_len {
        return Err(AlgoError::BatchLength {
            expected: expected_len,
            got: fitness.len(),
        });
    }
    check_vectors(fitness, n_obj)
}

/// Checks objective count and finiteness of every vector.
pub(crate) fn check_vectors(fitness: &[Vec<f64>], n_obj: usize) -> Result<(), AlgoError> {
    for (index, f) in fitness.iter().enumerate() {
        if f.len() != n_obj {
            return Err(AlgoError::ObjectiveCount {
                index,
                expected: n_obj,
                got: f.len(),
            });
        }
        if let Some((objective, &value)) = f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AlgoError::NonFinite {
                index,
                objective,
                value,
            });
        }
    }
    Ok(())
}

/// The checks of `replace_fitness` shared by the algorithms: no batch pending, one vector per
/// population member (`population` long) or per member and archive member (`population +
/// archive` long), at least 2 objectives (their count is that of the first vector; `n_obj` when
/// `f` is empty), finite vectors of one length. Returns the objective count.
pub(crate) fn check_replace_fitness(
    pending: bool,
    f: &[Vec<f64>],
    population: usize,
    archive: usize,
    n_obj: usize,
) -> Result<usize, AlgoError> {
    if pending {
        return Err(AlgoError::Busy("replace_fitness"));
    }
    if f.len() != population && f.len() != population + archive {
        return Err(AlgoError::BatchLength {
            expected: population,
            got: f.len(),
        });
    }
    let n_obj = f.first().map_or(n_obj, |v| v.len());
    if n_obj < 2 {
        return Err(AlgoError::InvalidObjectives(format!(
            "replace_fitness needs at least 2 objectives, got {n_obj}"
        )));
    }
    check_vectors(f, n_obj)?;
    Ok(n_obj)
}

/// Checks the members of a restored state: decision vectors of the bounds' dimension and in
/// bounds, finite fitness of `n_obj` objectives.
pub(crate) fn check_state_members(
    what: &str,
    members: &[Individual],
    bounds: &Bounds,
    n_obj: usize,
) -> Result<(), AlgoError> {
    for (i, m) in members.iter().enumerate() {
        if let Err(e) = bounds.check(&m.x) {
            return Err(AlgoError::State(format!("{what}[{i}].x: {e}")));
        }
        if m.f.len() != n_obj || m.f.iter().any(|v| !v.is_finite()) {
            return Err(AlgoError::State(format!(
                "{what}[{i}].f: expected {n_obj} finite objectives, got {:?}",
                m.f
            )));
        }
    }
    Ok(())
}

/// Checks decision vectors of a restored pending batch.
pub(crate) fn check_state_vectors(
    what: &str,
    xs: &[Vec<f64>],
    bounds: &Bounds,
) -> Result<(), AlgoError> {
    for (i, x) in xs.iter().enumerate() {
        bounds
            .check(x)
            .map_err(|e| AlgoError::State(format!("{what}[{i}]: {e}")))?;
    }
    Ok(())
}

/// Checks the bounds an algorithm is built for or restarted within, with the one bounds check of
/// the workspace ([`Bounds::issue`]): `bounds: lower[1]: must be <= ...`.
pub(crate) fn check_bounds(bounds: &Bounds) -> Result<(), AlgoError> {
    match bounds.issue("") {
        None => Ok(()),
        Some(i) => Err(AlgoError::InvalidBounds(i.to_string())),
    }
}

/// The common body of [`Algorithm::reinitialise`]: checks the indices against the population
/// size and queues a fresh random vector for each slot not already queued (drawn from the
/// algorithm's own generator, in index order), to be returned by the next `ask`.
pub(crate) fn queue_refill(
    busy: bool,
    pop_len: usize,
    indices: &[usize],
    refill: &mut Vec<(usize, Vec<f64>)>,
    bounds: &Bounds,
    rng: &mut ChaCha8Rng,
) -> Result<(), AlgoError> {
    if busy {
        return Err(AlgoError::Busy("reinitialise"));
    }
    if let Some(&index) = indices.iter().find(|&&i| i >= pop_len) {
        return Err(AlgoError::IndexOutOfRange {
            index,
            len: pop_len,
        });
    }
    for &i in indices {
        if refill.iter().any(|(j, _)| *j == i) {
            continue;
        }
        let x = operators::random_vector(bounds, rng);
        refill.push((i, x));
    }
    Ok(())
}

/// Checks immigrants against bounds and objective count.
pub(crate) fn check_migrants(
    migrants: &[Individual],
    bounds: &Bounds,
    n_obj: usize,
) -> Result<(), AlgoError> {
    for (index, m) in migrants.iter().enumerate() {
        if let Err(e) = bounds.check(&m.x) {
            return Err(AlgoError::InvalidMigrant {
                index,
                message: format!("x: {e}"),
            });
        }
        if m.f.len() != n_obj {
            return Err(AlgoError::InvalidMigrant {
                index,
                message: format!("f has {} objectives, expected {n_obj}", m.f.len()),
            });
        }
        if m.f.iter().any(|v| !v.is_finite()) {
            return Err(AlgoError::InvalidMigrant {
                index,
                message: "f is not finite".into(),
            });
        }
    }
    Ok(())
}
