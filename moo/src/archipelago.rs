//! The archipelago (thesis section 5.2.5): islands of any algorithm, a migration topology, and
//! migration at synchronisation barriers.
//!
//! **Sync mode** (the default): every island completes generation `g`, then, if
//! `g` is a multiple of the migration interval (and not the last generation), a barrier:
//!
//! 1. every island with an outgoing edge fills its outbox by the selection policy, in island
//!    order;
//! 2. every destination, in island order, takes migrants from its incoming edges (sorted by
//!    source): `p2p` picks one incoming edge uniformly, `broadcast` takes them all; each edge
//!    fires with its weight as probability; `evict` empties the source's outbox once taken;
//! 3. the destination's replacement policy decides how many migrants are accepted;
//! 4. with best-kill, the emigrants still in their island leave it: their slots are
//!    re-initialised at random and evaluated by the island's next ask (after the replacements,
//!    so that no immigrant lands in a slot its refill would overwrite).
//!
//! All migration randomness (random selection, p2p edge choice, edge-probability draws,
//! random replacement) comes from one `ChaCha8Rng` seeded with [`migration_seed`] of the job
//! seed and drawn in that fixed order, never from completion order: the same spec and seed give
//! the same bits whatever the workers do. PaGMO runs islands asynchronously (not reproducible)
//! and sorts a MOEA/D island's population on replacement; here a MOEA/D island replaces through
//! its subproblems ([`crate::algo::Algorithm::accept_immigrants`]).
//!
//! **Async mode** ([`Migrator::migrate_one`], driven by the coordinator's async loop): each
//! island migrates on its own when it completes a multiple of the interval, through a database
//! of deposits (as PaGMO); not reproducible, and the result says so.
//!
//! The sync generation loop itself is [`crate::run::Run`], the one loop that the coordinator's
//! job service, the in-process reference and the tests all drive.

use crate::algo::{
    self, select_from, AlgoError, Algorithm, AlgorithmSpec, Individual, MigrationRate,
    ReplacementPolicy, SelectionPolicy,
};
use crate::objective::{compose_all, ObjectiveExpr};
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::{ChaCha20Rng, ChaCha8Rng};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The raw value every component of a failed evaluation gets (infeasible): far worse than any
/// real outcome, finite so that the algorithms' arithmetic stays defined.
pub const FAILED_RAW_VALUE: f64 = 1.0e20;

/// A built-in migration topology (or the free-form edge list of the spec).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Topology {
    /// No migration.
    #[default]
    Unconnected,
    /// One-way ring: island i sends to (i + 1) mod n.
    Ring,
    FullyConnected,
    /// Two-way ring: island i sends to (i + 1) mod n and (i - 1) mod n.
    RingTwoWay,
    /// Island 0 is the hub, edges both ways to every other island.
    Star,
    /// The edges listed in `archipelago.edges`.
    FreeForm,
}

/// How a stage's bounds shrink (thesis approach 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShrinkMode {
    /// Eq 5.49: lb = x - C|x|, ub = x + C|x|.
    Value,
    /// Table 7.10: lb = x - C (ub0 - lb0), ub = x + C (ub0 - lb0).
    Range,
}

/// A validated bounds shrink of a stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shrink {
    pub c: f64,
    pub mode: ShrinkMode,
}

/// A stage of a run: from `start_generation` on, the islands optimise `exprs` (named `names`).
#[derive(Debug, Clone)]
pub struct Stage {
    pub start_generation: u64,
    pub names: Vec<String>,
    pub exprs: Vec<ObjectiveExpr>,
    /// The migration policy this stage switches to (`None` = unchanged).
    pub migration: Option<MigrationConfig>,
    /// Bounds shrink when this stage starts (`None` = keep the bounds).
    pub shrink: Option<Shrink>,
}

/// Index of the stage in force at generation `g` (the initial population is generation 0).
pub fn stage_at(stages: &[Stage], g: u64) -> usize {
    stages
        .iter()
        .rposition(|s| s.start_generation <= g)
        .unwrap_or(0)
}

/// One island of a run: its algorithm, population and seed.
#[derive(Debug, Clone)]
pub struct IslandPlan {
    pub algorithm: AlgorithmSpec,
    pub population: usize,
    pub seed: u64,
}

/// Seed of island `index` of a job with seed `job_seed`: the `index`-th 64-bit word of a
/// ChaCha20 stream keyed by the job seed. Never derived from time.
pub fn island_seed(job_seed: u64, index: usize) -> u64 {
    let mut rng = ChaCha20Rng::seed_from_u64(job_seed);
    let mut s = 0;
    for _ in 0..=index {
        s = rng.next_u64();
    }
    s
}

/// A directed migration edge; `weight` is the probability that it fires at a barrier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edge {
    pub source: usize,
    pub destination: usize,
    #[serde(default = "one")]
    pub weight: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MigrationType {
    /// One uniformly chosen incoming edge per destination and barrier.
    P2p,
    /// Every incoming edge.
    Broadcast,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MigrantHandling {
    /// An outbox serves every destination that takes from it.
    Preserve,
    /// The first destination that takes an outbox empties it.
    Evict,
}

/// A validated migration policy.
#[derive(Debug, Clone, PartialEq)]
pub struct MigrationConfig {
    pub interval: u64,
    pub rate: MigrationRate,
    pub selection: SelectionPolicy,
    pub replacement: ReplacementPolicy,
    pub kind: MigrationType,
    pub handling: MigrantHandling,
}

/// A validated archipelago: the edges (empty = no migration) and the policy.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchConfig {
    pub n_islands: usize,
    pub edges: Vec<Edge>,
    /// `None` when there is no edge (no migration).
    pub migration: Option<MigrationConfig>,
    /// Async mode: islands advance as fast as their batches return (not reproducible).
    pub asynchronous: bool,
}

/// The edges of a built-in topology over `n` islands (weight 1), or of a free-form list.
pub fn topology_edges(topology: Topology, n: usize, free: &[Edge]) -> Vec<Edge> {
    let e = |source, destination| Edge {
        source,
        destination,
        weight: 1.0,
    };
    let mut out = Vec::new();
    match topology {
        Topology::Unconnected => {}
        Topology::Ring if n >= 2 => (0..n).for_each(|i| out.push(e(i, (i + 1) % n))),
        Topology::RingTwoWay if n >= 2 => {
            for i in 0..n {
                out.push(e(i, (i + 1) % n));
                if n > 2 {
                    out.push(e(i, (i + n - 1) % n));
                }
            }
        }
        Topology::FullyConnected => {
            for i in 0..n {
                for j in 0..n {
                    if i != j {
                        out.push(e(i, j));
                    }
                }
            }
        }
        Topology::Star => {
            for k in 1..n {
                out.push(e(0, k));
                out.push(e(k, 0));
            }
        }
        Topology::FreeForm => out.extend_from_slice(free),
        Topology::Ring | Topology::RingTwoWay => {}
    }
    out
}

/// Seed of the barrier generator of a job with `n_islands` islands: the word after the islands'
/// own seeds in the job seed's ChaCha20 stream ([`island_seed`]`(job_seed, n_islands)`).
pub fn migration_seed(job_seed: u64, n_islands: usize) -> u64 {
    island_seed(job_seed, n_islands)
}

/// One migration along one edge at one barrier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MigrationRecord {
    pub generation: u64,
    pub source: usize,
    pub destination: usize,
    /// Migrants offered.
    pub count: usize,
    /// Migrants the destination accepted.
    pub accepted: usize,
}

/// Individuals that moved along an edge (for the caller's bookkeeping, e.g. raw vectors).
#[derive(Debug, Clone)]
pub struct Move {
    pub record: MigrationRecord,
    pub migrants: Vec<Individual>,
}

/// The barrier state: configuration, generator and outboxes.
#[derive(Debug, Clone)]
pub struct Migrator {
    config: ArchConfig,
    rng: ChaCha8Rng,
    outbox: Vec<Vec<Individual>>,
}

impl Migrator {
    pub fn new(config: ArchConfig, job_seed: u64) -> Self {
        let n = config.n_islands;
        Self {
            rng: ChaCha8Rng::seed_from_u64(migration_seed(job_seed, n)),
            outbox: vec![Vec::new(); n],
            config,
        }
    }

    pub fn config(&self) -> &ArchConfig {
        &self.config
    }

    /// Switches the migration policy (a stage's `migration`); the edges stay.
    pub fn set_policy(&mut self, m: MigrationConfig) {
        if !self.config.edges.is_empty() {
            self.config.migration = Some(m);
        }
    }

    /// Whether a barrier follows the completion of generation `completed` of `total`.
    pub fn due(&self, completed: u64, total: u64) -> bool {
        match &self.config.migration {
            Some(m) => completed > 0 && completed.is_multiple_of(m.interval) && completed < total,
            None => false,
        }
    }

    /// One barrier over every island (none may have a pending ask). Returns the migrations made,
    /// in order.
    pub fn migrate(
        &mut self,
        algos: &mut [&mut dyn Algorithm],
        generation: u64,
    ) -> Result<Vec<Move>, AlgoError> {
        let Some(m) = self.config.migration.clone() else {
            return Ok(Vec::new());
        };
        let n = self.config.n_islands.min(algos.len());
        // 1. Outboxes, in island order (only islands with an outgoing edge select). Best-kill
        // selects like best here and kills after the replacements (step 4), so that no
        // immigrant lands in a slot that its refill would then overwrite.
        let kill = m.selection == SelectionPolicy::BestKill;
        let selection = if kill {
            SelectionPolicy::Best
        } else {
            m.selection
        };
        let mut killed: Vec<Vec<Individual>> = vec![Vec::new(); n];
        for (s, algo) in algos.iter_mut().enumerate().take(n) {
            if self.config.edges.iter().any(|e| e.source == s) {
                self.outbox[s] = select_from(&mut **algo, selection, m.rate, &mut self.rng)?;
                if kill {
                    killed[s] = self.outbox[s].clone();
                }
            }
        }
        // 2. Destinations, in island order.
        let mut moves = Vec::new();
        for (d, algo) in algos.iter_mut().enumerate().take(n) {
            moves.extend(self.deliver(&m, d, generation, &mut **algo)?);
        }
        // 4. Best-kill: the emigrants still in their island leave it (slots re-initialised,
        // evaluated by the next ask).
        for (s, gone) in killed.iter().enumerate() {
            kill_emigrants(&mut *algos[s], gone)?;
        }
        Ok(moves)
    }
}

/// The part of a [`Migrator`] a checkpoint holds: its generator and outboxes (the
/// configuration follows from the spec and the stage, [`Migrator::restore_state`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MigratorState {
    pub rng: ChaCha8Rng,
    pub outbox: Vec<Vec<Individual>>,
}

impl Migrator {
    /// Generator and outboxes, for a checkpoint.
    pub fn state(&self) -> MigratorState {
        MigratorState {
            rng: self.rng.clone(),
            outbox: self.outbox.clone(),
        }
    }

    /// Restores [`Migrator::state`] into a migrator built from the same spec, and the policy of
    /// `stage` (every stage up to it that switches the policy, in order).
    pub fn restore_state(
        &mut self,
        state: MigratorState,
        stages: &[Stage],
        stage: usize,
    ) -> Result<(), String> {
        if state.outbox.len() != self.config.n_islands {
            return Err(format!(
                "migrator: {} outboxes for {} islands",
                state.outbox.len(),
                self.config.n_islands
            ));
        }
        self.rng = state.rng;
        self.outbox = state.outbox;
        for st in stages.iter().take(stage + 1).skip(1) {
            if let Some(m) = &st.migration {
                self.set_policy(m.clone());
            }
        }
        Ok(())
    }
}

impl Migrator {
    /// Async mode (PaGMO's model): island `island` has just completed `generation`; it
    /// deposits its emigrants in the database (its outbox, replacing its previous deposit),
    /// then takes migrants from its incoming edges' current deposits (p2p: one drawn edge;
    /// broadcast: all; each with its weight's probability; evict empties the deposit taken).
    /// Which deposits exist depends on which islands finished first: not reproducible.
    pub fn migrate_one(
        &mut self,
        algos: &mut [&mut dyn Algorithm],
        island: usize,
        generation: u64,
    ) -> Result<Vec<Move>, AlgoError> {
        let Some(m) = self.config.migration.clone() else {
            return Ok(Vec::new());
        };
        let kill = m.selection == SelectionPolicy::BestKill;
        let selection = if kill {
            SelectionPolicy::Best
        } else {
            m.selection
        };
        let mut gone = Vec::new();
        if self.config.edges.iter().any(|e| e.source == island) {
            self.outbox[island] = select_from(algos[island], selection, m.rate, &mut self.rng)?;
            if kill {
                gone = self.outbox[island].clone();
            }
        }
        let moves = self.deliver(&m, island, generation, &mut *algos[island])?;
        kill_emigrants(&mut *algos[island], &gone)?;
        Ok(moves)
    }

    /// Delivers migrants to `destination` from its incoming edges (sorted by source): p2p
    /// draws one edge, broadcast takes all; each edge fires with its weight's probability and
    /// only if its source's outbox is not empty; evict empties the outbox taken. Shared by the
    /// sync barrier and async mode, so both draw from the generator in the same order.
    fn deliver(
        &mut self,
        m: &MigrationConfig,
        destination: usize,
        generation: u64,
        algo: &mut dyn Algorithm,
    ) -> Result<Vec<Move>, AlgoError> {
        let mut incoming: Vec<Edge> = self
            .config
            .edges
            .iter()
            .filter(|e| e.destination == destination)
            .copied()
            .collect();
        if incoming.is_empty() {
            return Ok(Vec::new());
        }
        incoming.sort_by_key(|e| e.source);
        let chosen: Vec<Edge> = match m.kind {
            MigrationType::Broadcast => incoming,
            MigrationType::P2p => vec![incoming[self.rng.random_range(0..incoming.len())]],
        };
        let mut moves = Vec::new();
        for e in chosen {
            let u: f64 = self.rng.random();
            if u >= e.weight || self.outbox[e.source].is_empty() {
                continue;
            }
            let migrants = if m.handling == MigrantHandling::Evict {
                std::mem::take(&mut self.outbox[e.source])
            } else {
                self.outbox[e.source].clone()
            };
            let accepted = algo.accept_immigrants(&migrants, m.replacement, &mut self.rng)?;
            moves.push(Move {
                record: MigrationRecord {
                    generation,
                    source: e.source,
                    destination,
                    count: migrants.len(),
                    accepted,
                },
                migrants,
            });
        }
        Ok(moves)
    }
}

/// Best-kill: the emigrants `gone` that are still in `algo`'s population leave it (their slots
/// are re-initialised and evaluated by the next ask).
fn kill_emigrants(algo: &mut dyn Algorithm, gone: &[Individual]) -> Result<(), AlgoError> {
    if gone.is_empty() {
        return Ok(());
    }
    let idx: Vec<usize> = algo
        .population()
        .iter()
        .enumerate()
        .filter(|(_, p)| gone.iter().any(|g| g.x == p.x))
        .map(|(i, _)| i)
        .collect();
    algo.reinitialise(&idx)
}

/// Async-mode barrier of one island, with the raw evaluations of deposited migrants kept in
/// `raw_db` (their source may have moved on since it deposited them).
pub fn migrate_island_async(
    migrator: &mut Migrator,
    islands: &mut [IslandRun],
    raw_db: &mut RawMap,
    island: usize,
    generation: u64,
) -> Result<Vec<MigrationRecord>, String> {
    // Raw vectors of the island's current members, for its deposit.
    for ind in islands[island].algo.population() {
        let k = key(&ind.x);
        if let Some(v) = islands[island].raw.get(&k) {
            raw_db.insert(k, v.clone());
        }
    }
    let moves = {
        let mut algos: Vec<&mut dyn Algorithm> = islands
            .iter_mut()
            .map(|i| &mut *i.algo as &mut dyn Algorithm)
            .collect();
        migrator
            .migrate_one(&mut algos, island, generation)
            .map_err(|e| format!("island {island}: migration at generation {generation}: {e}"))?
    };
    let mut log = Vec::new();
    for mv in moves {
        for m in &mv.migrants {
            let k = key(&m.x);
            if let Some(v) = raw_db.get(&k).cloned() {
                islands[island].raw.entry(k).or_insert(v);
            }
        }
        log.push(mv.record);
    }
    islands[island].prune();
    // Keep the database's raw vectors only for what the outboxes still hold.
    let live: KeySet = migrator
        .outbox
        .iter()
        .flatten()
        .map(|i| key(&i.x))
        .collect();
    raw_db.retain(|k, _| live.contains(k));
    Ok(log)
}

/// The hasher of the raw-evaluation maps: foldhash with a fixed seed (fast on the
/// decision-vector keys, which std's SipHash made a tenth of the coordinator's time; no
/// result depends on the maps' order).
pub type KeyHasher = foldhash::fast::FixedState;

/// Raw evaluations by decision-vector key ([`key`]): raw vector and feasibility.
pub type RawMap = HashMap<Vec<u64>, (Vec<f64>, bool), KeyHasher>;

/// A set of decision-vector keys.
pub type KeySet = std::collections::HashSet<Vec<u64>, KeyHasher>;

/// Key of a decision vector in the raw-evaluation maps (its bits).
pub fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// One island of a run, with the raw evaluations (raw vector, feasible) of its population and
/// archive, for stage switches and results.
pub struct IslandRun {
    pub algo: Box<dyn Algorithm>,
    pub raw: RawMap,
}

impl IslandRun {
    pub fn new(algo: Box<dyn Algorithm>) -> Self {
        Self {
            algo,
            raw: RawMap::default(),
        }
    }

    pub fn lookup(&self, x: &[f64]) -> Option<&(Vec<f64>, bool)> {
        self.raw.get(&key(x))
    }

    /// Keeps only the raw evaluations of the population and archive.
    pub fn prune(&mut self) {
        let live: KeySet = self
            .algo
            .population()
            .iter()
            .chain(self.algo.archive())
            .map(|ind| key(&ind.x))
            .collect();
        self.raw.retain(|k, _| live.contains(k));
    }

    /// Mean crowding distance of the island's non-dominated set (0 if it has < 3 points).
    pub fn diversity(&self) -> f64 {
        diversity_of(&self.algo.front())
    }
}

/// Mean crowding distance of a non-dominated set (0 if it has < 3 points):
/// [`IslandRun::diversity`] of an island whose front is `front`.
pub fn diversity_of(front: &[Individual]) -> f64 {
    let f: Vec<Vec<f64>> = front.iter().map(|i| i.f.clone()).collect();
    algo::indicators::mean_crowding(&f).unwrap_or(0.0)
}

/// Builds the islands of a validated job.
/// Builds the islands of a run over `bounds`, for `n_obj` objectives (the first stage's).
pub fn build_islands(
    plans: &[IslandPlan],
    bounds: &ascent_shared::Bounds,
    n_obj: usize,
) -> Result<Vec<IslandRun>, String> {
    plans
        .iter()
        .enumerate()
        .map(|(i, isl)| {
            algo::build(&isl.algorithm, bounds, n_obj, isl.population, isl.seed)
                .map(IslandRun::new)
                .map_err(|e| format!("archipelago.islands[{i}]: {e}"))
        })
        .collect()
}

/// [`union_front`] of the islands of a run.
pub fn islands_front(islands: &[IslandRun]) -> Vec<(usize, Individual)> {
    let algos: Vec<&dyn Algorithm> = islands.iter().map(|i| i.algo.as_ref()).collect();
    union_front(&algos)
}

/// The result front of a set of islands: the non-dominated members of the union of the
/// islands' fronts (population ∪ archive), in island order.
pub fn union_front(algos: &[&dyn Algorithm]) -> Vec<(usize, Individual)> {
    let fronts: Vec<Vec<Individual>> = algos.iter().map(|a| a.front()).collect();
    union_of_fronts(fronts)
}

/// [`union_front`] of the islands' fronts `fronts` (each [`Algorithm::front`]), in island
/// order; of equal members the first.
pub fn union_of_fronts(fronts: Vec<Vec<Individual>>) -> Vec<(usize, Individual)> {
    let mut island = Vec::new();
    let mut all = Vec::new();
    for (i, f) in fronts.into_iter().enumerate() {
        island.extend(std::iter::repeat_n(i, f.len()));
        all.extend(f);
    }
    let keep = algo::pareto::non_dominated_indices(&all);
    let mut all: Vec<Option<Individual>> = all.into_iter().map(Some).collect();
    keep.into_iter()
        .map(|k| (island[k], all[k].take().expect("each index once")))
        .collect()
}
/// Re-scores every island with `exprs` from the stored raw vectors (no re-evaluation).
pub fn switch_stage(islands: &mut [IslandRun], exprs: &[ObjectiveExpr]) -> Result<(), String> {
    for (i, isl) in islands.iter_mut().enumerate() {
        let mut f = Vec::new();
        for ind in isl.algo.population().iter().chain(isl.algo.archive()) {
            let (raw, _) = isl
                .lookup(&ind.x)
                .ok_or_else(|| format!("island {i}: no raw evaluation for a population member"))?;
            f.push(compose_all(exprs, raw));
        }
        isl.algo
            .replace_fitness(f)
            .map_err(|e| format!("island {i}: stage switch: {e}"))?;
    }
    Ok(())
}

/// The centre of a bounds shrink (thesis approach 4): the member of the union of the islands'
/// populations and archives that is best under `prev_exprs` (the previous stage's objectives):
/// feasible members first; among them the smallest first objective, ties broken by the next
/// objective, and so on; full ties go to the first met (island order, population before
/// archive, index order). With no feasible member, the least-violating one: the smallest sum
/// of the positive parts of the previous stage's objectives, sum of max(f_k, 0) (feasibility
/// objectives are met at zero; a negative energy-state objective, an energy overshoot, is no
/// better than zero), ties broken by the order above. The lexicographic order alone would take
/// the most negative f[1] whatever its constraint violation. Returns (island, x, raw, feasible).
pub fn shrink_centre(
    islands: &[IslandRun],
    prev_exprs: &[ObjectiveExpr],
) -> Option<(usize, Vec<f64>, Vec<f64>, bool)> {
    // (island, x, raw, feasible, previous-stage fitness)
    type Candidate = (usize, Vec<f64>, Vec<f64>, bool, Vec<f64>);
    let mut best: Option<Candidate> = None;
    for (i, isl) in islands.iter().enumerate() {
        for ind in isl.algo.population().iter().chain(isl.algo.archive()) {
            let Some((raw, feasible)) = isl.lookup(&ind.x) else {
                continue;
            };
            let f = compose_all(prev_exprs, raw);
            let better = match &best {
                None => true,
                Some((_, _, _, bf, bfit)) => centre_cmp((*feasible, &f), (*bf, bfit)).is_lt(),
            };
            if better {
                best = Some((i, ind.x.clone(), raw.clone(), *feasible, f));
            }
        }
    }
    best.map(|(i, x, raw, feas, _)| (i, x, raw, feas))
}

/// The shrink-centre order of two candidates (feasible, previous-stage fitness): feasible
/// first; among infeasible ones the smaller [`violation`]; then lexicographic. (The job
/// result's "best" individual is the first in this order, [`shrink_centre`].)
pub fn centre_cmp(a: (bool, &[f64]), b: (bool, &[f64])) -> std::cmp::Ordering {
    let lex = || {
        a.1.iter()
            .zip(b.1)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    b.0.cmp(&a.0).then_with(|| {
        if a.0 {
            lex()
        } else {
            violation(a.1).total_cmp(&violation(b.1)).then_with(lex)
        }
    })
}

/// The violation score of an infeasible shrink-centre candidate: the sum of the positive parts
/// of its objectives (see [`shrink_centre`]).
/// A NaN objective counts as an infinite violation.
fn violation(f: &[f64]) -> f64 {
    f.iter()
        .map(|v| {
            if v.is_nan() {
                f64::INFINITY
            } else {
                v.max(0.0)
            }
        })
        .sum()
}

/// Bounds of a shrink around `x` (thesis Eq 5.49 and Table 7.10), clipped to the problem
/// bounds `b0`: `Value`: lb = x - C|x|, ub = x + C|x| (Eq 5.49), falling back to the half width
/// C (ub0 - lb0) for a variable with x = 0 (where Eq 5.49 would fix it at 0); `Range`:
/// lb = x - C (ub0 - lb0), ub = x + C (ub0 - lb0) (Table 7.10's domain as a fraction of the
/// initial range).
pub fn shrunk_bounds(
    x: &[f64],
    b0: &ascent_shared::Bounds,
    shrink: Shrink,
) -> ascent_shared::Bounds {
    let mut lower = Vec::with_capacity(x.len());
    let mut upper = Vec::with_capacity(x.len());
    for (j, &xj) in x.iter().enumerate() {
        let (lo, hi) = (b0.lower[j], b0.upper[j]);
        let half = match shrink.mode {
            ShrinkMode::Value if xj != 0.0 => shrink.c * xj.abs(),
            ShrinkMode::Value | ShrinkMode::Range => shrink.c * (hi - lo),
        };
        lower.push((xj - half).max(lo).min(xj));
        upper.push((xj + half).min(hi).max(xj));
    }
    ascent_shared::Bounds { lower, upper }
}

/// A bounds shrink made when stage `stage` started after generation `generation`: the centre
/// [`shrink_centre`] chose (from island `island`; its raw objective vector is the start the
/// stage works from) and the box every island restarted inside.
///
/// The one shrink record of the workspace: the job service reports it as `JobResult.shrinks`
/// (its protobuf form), keeps it in checkpoints (this serde form, the raw vector as IEEE-754
/// bits under `raw_bits`, so any value round-trips), and the thesis store keeps it in its
/// stored-run form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShrinkRecord {
    pub stage: usize,
    pub generation: u64,
    pub island: usize,
    pub x: Vec<f64>,
    #[serde(rename = "raw_bits", with = "crate::bits")]
    pub raw: Vec<f64>,
    pub feasible: bool,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// What [`apply_shrink`] did: the event message and the record.
#[derive(Debug, Clone, PartialEq)]
pub struct Shrunk {
    pub message: String,
    pub record: ShrinkRecord,
}

/// Starts stage `stage`'s bounds shrink, if it has one, after [`switch_stage`] re-scored the
/// islands with its objectives: picks the centre by [`shrink_centre`] under stage
/// `prev_stage`'s objectives, computes [`shrunk_bounds`] and restarts every island inside them
/// ([`Algorithm::restart_within`]: the centre in slot 0, the other slots re-initialised from
/// the island's own generator). The caller then evaluates the re-initialised slots (one ask/tell
/// per island) before any migration. `generation` is the completed generation the stage starts
/// after (for the record). Returns the event message and the record, or `None` without a
/// shrink.
pub fn apply_shrink(
    islands: &mut [IslandRun],
    stages: &[Stage],
    bounds0: &ascent_shared::Bounds,
    prev_stage: usize,
    stage: usize,
    generation: u64,
) -> Result<Option<Shrunk>, String> {
    let Some(shrink) = stages[stage].shrink else {
        return Ok(None);
    };
    let (from, x, raw, feasible) =
        shrink_centre(islands, &stages[prev_stage].exprs).ok_or_else(|| {
            format!("stage {stage}: bounds shrink: no evaluated individual to centre on")
        })?;
    let bounds = shrunk_bounds(&x, bounds0, shrink);
    let f = compose_all(&stages[stage].exprs, &raw);
    for (i, isl) in islands.iter_mut().enumerate() {
        isl.raw.insert(key(&x), (raw.clone(), feasible));
        isl.algo
            .restart_within(
                bounds.clone(),
                Individual {
                    x: x.clone(),
                    f: f.clone(),
                },
            )
            .map_err(|e| format!("island {i}: bounds shrink: {e}"))?;
        isl.prune();
    }
    let mode = match shrink.mode {
        ShrinkMode::Value => "x -/+ C|x| (Eq 5.49)",
        ShrinkMode::Range => "x -/+ C (ub0 - lb0) (Table 7.10)",
    };
    let message = format!(
        "stage {stage}: bounds shrunk around centre x = {x:?} (island {from}'s {} under stage {prev_stage}'s objectives {:?}), C = {}, {mode}: lower = {:?}, upper = {:?}; every island restarts inside them with the centre kept",
        if feasible { "best feasible member" } else { "least-violating member (none feasible)" },
        stages[prev_stage].names,
        shrink.c,
        bounds.lower,
        bounds.upper
    );
    Ok(Some(Shrunk {
        message,
        record: ShrinkRecord {
            stage,
            generation,
            island: from,
            x,
            raw,
            feasible,
            lower: bounds.lower,
            upper: bounds.upper,
        },
    }))
}

/// One barrier: migrates and copies the migrants' raw evaluations to their destination.
pub fn migrate_islands(
    migrator: &mut Migrator,
    islands: &mut [IslandRun],
    generation: u64,
) -> Result<Vec<MigrationRecord>, String> {
    let moves = {
        let mut algos: Vec<&mut dyn Algorithm> = islands
            .iter_mut()
            .map(|i| &mut *i.algo as &mut dyn Algorithm)
            .collect();
        migrator
            .migrate(&mut algos, generation)
            .map_err(|e| format!("migration at generation {generation}: {e}"))?
    };
    // Copy every migrant's raw evaluation first (a source may also be a destination that
    // replaced its own emigrants), then prune.
    let mut log = Vec::with_capacity(moves.len());
    for mv in moves {
        for m in &mv.migrants {
            let k = key(&m.x);
            if let Some(v) = islands[mv.record.source].raw.get(&k).cloned() {
                islands[mv.record.destination].raw.entry(k).or_insert(v);
            }
        }
        log.push(mv.record);
    }
    for isl in islands.iter_mut() {
        isl.prune();
    }
    Ok(log)
}

/// Tells island `isl` the raw outcomes of its asked `batch` (composed with `exprs`).
pub fn tell_raw(
    isl: &mut IslandRun,
    batch: Vec<Vec<f64>>,
    outcomes: Vec<(Vec<f64>, bool)>,
    exprs: &[ObjectiveExpr],
) -> Result<(), AlgoError> {
    let mut fit = Vec::with_capacity(batch.len());
    for (x, (raw, feasible)) in batch.into_iter().zip(outcomes) {
        fit.push(compose_all(exprs, &raw));
        isl.raw.insert(key(&x), (raw, feasible));
    }
    isl.algo.tell(fit)?;
    isl.prune();
    Ok(())
}
