//! The one sync generation loop of an archipelago, as a pure ask/tell state machine.
//!
//! A [`Run`] holds the islands, the migrator and the stage. Its driver (the coordinator's job
//! service, [`run_in_process`], a test) repeats: [`Run::ask`] for a round of batches, evaluate
//! them however it likes (workers, a closure), [`Run::tell`] the raw outcomes in the same order.
//! The tell that completes a generation also finishes its boundary, in this order:
//!
//! 1. the stage switch, if a stage starts at the completed generation: every island re-scored
//!    from its stored raw vectors ([`switch_stage`]), then the stage's bounds shrink
//!    ([`apply_shrink`]). A shrink re-initialises slots, so the run asks one more round (every
//!    island, the same generation) and the boundary continues with that round's tell;
//! 2. the stage's migration policy, if it switches it;
//! 3. the migration barrier, if due ([`Migrator::due`]).
//!
//! It then returns a [`Boundary`]: what happened, for the driver's events, metrics and
//! checkpoints. Between boundaries the driver may stop (budget, wall time, cancel), take the
//! run's [`Run::state`] (a [`RunState`]: serde, floats and raw vectors bit-exact) and later
//! continue bit for bit from it ([`Run::restore`]). Within a generation a round asks every island still behind the target
//! generation; an island asks again only after its own tell, so what an island computes never
//! depends on the other islands' batches or on the evaluation order. No I/O, no clock, no
//! randomness beyond the islands' and the migrator's seeded generators.

use crate::algo::{self, AlgoError, Algorithm, Individual};
use crate::archipelago::{
    apply_shrink, build_islands, islands_front, key, migrate_islands, stage_at, switch_stage,
    tell_raw, ArchConfig, IslandPlan, IslandRun, MigrationRecord, Migrator, MigratorState,
    ShrinkRecord, Shrunk, Stage, FAILED_RAW_VALUE,
};
use serde::{Deserialize, Serialize};

/// Everything a run needs: islands, bounds, stages, archipelago, seed and length.
#[derive(Debug, Clone)]
pub struct Plan {
    pub islands: Vec<IslandPlan>,
    pub bounds: ascent_shared::Bounds,
    /// At least one; stage 0 starts at generation 0.
    pub stages: Vec<Stage>,
    pub archipelago: ArchConfig,
    /// The job seed (the migrator's generator is derived from it).
    pub seed: u64,
    /// Generations after the initial population.
    pub generations: u64,
}

/// One round of batches to evaluate: `(island, decision vectors)` in island order.
#[derive(Debug, Clone, PartialEq)]
pub struct Asks {
    /// The generation the batches work on (0 = the initial populations; after a stage switch
    /// with a shrink, the completed generation).
    pub generation: u64,
    pub batches: Vec<(usize, Vec<Vec<f64>>)>,
}

impl Asks {
    /// Number of decision vectors in the round.
    pub fn len(&self) -> usize {
        self.batches.iter().map(|(_, b)| b.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every decision vector of the round, in order (island order, then batch order).
    pub fn vectors(&self) -> impl Iterator<Item = &Vec<f64>> {
        self.batches.iter().flat_map(|(_, b)| b.iter())
    }
}

/// A stage that started at a boundary.
#[derive(Debug, Clone)]
pub struct StageStart {
    pub previous: usize,
    pub stage: usize,
    /// The bounds shrink it made, if it has one (its round is evaluated already).
    pub shrunk: Option<Shrunk>,
    /// The result front ([`islands_front`]) once the stage started and before the migration.
    pub front: Vec<(usize, Individual)>,
}

/// A finished generation boundary.
#[derive(Debug, Clone)]
pub struct Boundary {
    /// The generation completed (0 = the initial populations).
    pub generation: u64,
    pub stage_start: Option<StageStart>,
    /// The migrations of its barrier, in order (empty without one).
    pub migrations: Vec<MigrationRecord>,
}

/// One raw evaluation an island keeps: decision vector, raw objective vector as IEEE-754 bits
/// (any value round-trips), the problem's feasibility flag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RawEntry {
    pub x: Vec<f64>,
    pub raw_bits: Vec<u64>,
    pub feasible: bool,
}

/// One island at a boundary: the algorithm's full state ([`Algorithm::state`]) and the raw
/// evaluations of its population and archive, sorted by the decision vector's bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IslandState {
    pub algorithm: serde_json::Value,
    pub raw: Vec<RawEntry>,
}

impl IslandState {
    pub fn of(isl: &IslandRun) -> Self {
        let mut raw: Vec<RawEntry> = isl
            .raw
            .iter()
            .map(|(k, (r, feasible))| RawEntry {
                x: k.iter().map(|b| f64::from_bits(*b)).collect(),
                raw_bits: r.iter().map(|v| v.to_bits()).collect(),
                feasible: *feasible,
            })
            .collect();
        // Deterministic contents (the map's order is not).
        raw.sort_by(|a, b| {
            let ka: Vec<u64> = a.x.iter().map(|v| v.to_bits()).collect();
            let kb: Vec<u64> = b.x.iter().map(|v| v.to_bits()).collect();
            ka.cmp(&kb)
        });
        Self {
            algorithm: isl.algo.state(),
            raw,
        }
    }
}

/// A [`Run`] at the boundary after generation `generation`, everything it needs to continue bit
/// for bit ([`Run::state`], [`Run::restore`]); the plan is not part of it (it follows from the
/// job spec).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// Completed generations.
    pub generation: u64,
    /// The stage in force.
    pub stage: usize,
    pub islands: Vec<IslandState>,
    pub migrator: MigratorState,
}

/// Why a run could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("island {island}: tell: {source}")]
    Tell { island: usize, source: AlgoError },
    #[error("tell: {0}")]
    Protocol(String),
    #[error("{0}")]
    Boundary(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// The initial populations are due.
    Initial,
    /// Generation `target` is in progress.
    Generation(u64),
    /// The shrink round of the stage `stage` that started after generation `generation`.
    ShrinkRound {
        generation: u64,
        previous: usize,
        stage: usize,
    },
    /// At the boundary after [`Run::completed`].
    Idle,
}

/// The archipelago's sync generation loop (see the module documentation).
pub struct Run {
    plan: Plan,
    islands: Vec<IslandRun>,
    migrator: Migrator,
    stage: usize,
    completed: u64,
    phase: Phase,
    /// The shrink of the stage switch in progress, until its boundary is returned.
    pending_shrink: Option<Shrunk>,
    evaluations: u64,
}

impl Run {
    /// A fresh run: islands built from the plan, nothing evaluated.
    pub fn new(plan: Plan) -> Result<Self, String> {
        let n_obj = plan
            .stages
            .first()
            .map(|s| s.exprs.len())
            .ok_or("a run needs at least one stage")?;
        let islands = build_islands(&plan.islands, &plan.bounds, n_obj)?;
        let migrator = Migrator::new(plan.archipelago.clone(), plan.seed);
        Ok(Self {
            plan,
            islands,
            migrator,
            stage: 0,
            completed: 0,
            phase: Phase::Initial,
            pending_shrink: None,
            evaluations: 0,
        })
    }

    /// A run resumed at the boundary after generation `completed` (a checkpoint): the islands
    /// and migrator as they were there, in stage `stage`.
    pub fn resume(
        plan: Plan,
        islands: Vec<IslandRun>,
        migrator: Migrator,
        stage: usize,
        completed: u64,
    ) -> Self {
        Self {
            plan,
            islands,
            migrator,
            stage,
            completed,
            phase: Phase::Idle,
            pending_shrink: None,
            evaluations: 0,
        }
    }

    /// The run's state at the boundary it is at, for a checkpoint; refused (a protocol error)
    /// before the initial populations are told or while a round is out.
    pub fn state(&self) -> Result<RunState, RunError> {
        if self.phase != Phase::Idle {
            return Err(RunError::Protocol(
                "state: the run is not at a generation boundary (a round is out, or the initial populations were not told)".into(),
            ));
        }
        Ok(RunState {
            generation: self.completed,
            stage: self.stage,
            islands: self.islands.iter().map(IslandState::of).collect(),
            migrator: self.migrator.state(),
        })
    }

    /// The run of `plan` continued from `state` ([`Run::state`] of a run of the same plan): each
    /// island's algorithm restored under its plan, the migrator with the policy of the state's
    /// stage. Checks the island count, the stage and each island's objectives and dimension;
    /// the error names what does not match.
    pub fn restore(plan: Plan, state: RunState) -> Result<Self, String> {
        if state.islands.len() != plan.islands.len() {
            return Err(format!(
                "{} islands, the spec has {}",
                state.islands.len(),
                plan.islands.len()
            ));
        }
        if state.stage >= plan.stages.len() {
            return Err(format!(
                "stage {} of a spec with {} stages",
                state.stage,
                plan.stages.len()
            ));
        }
        let n_obj = plan.stages[state.stage].exprs.len();
        let dim = plan.bounds.dim();
        let mut islands = Vec::with_capacity(state.islands.len());
        for (i, (st, isl)) in state.islands.iter().zip(&plan.islands).enumerate() {
            let a: Box<dyn Algorithm> = algo::restore(&isl.algorithm, &st.algorithm)
                .map_err(|e| format!("island {i}: {e}"))?;
            if a.n_obj() != n_obj || a.bounds().dim() != dim {
                return Err(format!(
                    "island {i}: {} objectives in dimension {}, expected {n_obj} in {dim}",
                    a.n_obj(),
                    a.bounds().dim(),
                ));
            }
            let mut run = IslandRun::new(a);
            for e in &st.raw {
                run.raw.insert(
                    key(&e.x),
                    (
                        e.raw_bits.iter().map(|b| f64::from_bits(*b)).collect(),
                        e.feasible,
                    ),
                );
            }
            islands.push(run);
        }
        let mut migrator = Migrator::new(plan.archipelago.clone(), plan.seed);
        migrator.restore_state(state.migrator, &plan.stages, state.stage)?;
        Ok(Self::resume(
            plan,
            islands,
            migrator,
            state.stage,
            state.generation,
        ))
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    pub fn islands(&self) -> &[IslandRun] {
        &self.islands
    }

    /// The islands, ending the run.
    pub fn into_islands(self) -> Vec<IslandRun> {
        self.islands
    }

    /// The islands, the migrator and the stage, ending the run (what [`Run::resume`] takes).
    pub fn into_parts(self) -> (Vec<IslandRun>, Migrator, usize) {
        (self.islands, self.migrator, self.stage)
    }

    pub fn migrator(&self) -> &Migrator {
        &self.migrator
    }

    /// The islands and the migrator, for a driver that runs them its own way (the
    /// coordinator's async mode, which is not a generation loop).
    pub fn parts_mut(&mut self) -> (&mut Vec<IslandRun>, &mut Migrator) {
        (&mut self.islands, &mut self.migrator)
    }

    /// The stage in force.
    pub fn stage(&self) -> usize {
        self.stage
    }

    /// The last generation whose boundary is finished (0 also before the initial populations;
    /// see [`Run::started`]).
    pub fn completed(&self) -> u64 {
        self.completed
    }

    /// Whether the initial populations were told.
    pub fn started(&self) -> bool {
        self.phase != Phase::Initial
    }

    /// Whether every generation of the plan is done.
    pub fn finished(&self) -> bool {
        self.phase == Phase::Idle && self.completed >= self.plan.generations
    }

    /// Decision vectors told since [`Run::new`] or [`Run::resume`].
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// The current stage's objective expressions.
    pub fn exprs(&self) -> &[crate::objective::ObjectiveExpr] {
        &self.plan.stages[self.stage].exprs
    }

    /// The result front (non-dominated union of the islands' fronts, in island order).
    pub fn front(&self) -> Vec<(usize, Individual)> {
        islands_front(&self.islands)
    }

    /// The next round to evaluate, or `None` when the run is finished. Asking again before
    /// telling returns the same round.
    pub fn ask(&mut self) -> Option<Asks> {
        let (generation, behind) = match self.phase {
            Phase::Initial => (0, None),
            Phase::ShrinkRound { generation, .. } => (generation, None),
            Phase::Generation(t) => (t, Some(t)),
            Phase::Idle => {
                if self.completed >= self.plan.generations {
                    return None;
                }
                let t = self.completed + 1;
                self.phase = Phase::Generation(t);
                (t, Some(t))
            }
        };
        let batches = self
            .islands
            .iter_mut()
            .enumerate()
            .filter(|(_, isl)| behind.is_none_or(|t| isl.algo.generation() < t))
            .map(|(i, isl)| (i, isl.algo.ask()))
            .collect();
        Some(Asks {
            generation,
            batches,
        })
    }

    /// Tells the raw outcomes `(raw vector, feasible)` of `asks`, one per vector in
    /// [`Asks::vectors`] order. Returns the boundary when this tell finished one.
    pub fn tell(
        &mut self,
        asks: Asks,
        outcomes: Vec<(Vec<f64>, bool)>,
    ) -> Result<Option<Boundary>, RunError> {
        if self.phase == Phase::Idle {
            return Err(not_asked());
        }
        if outcomes.len() != asks.len() {
            return Err(RunError::Protocol(format!(
                "{} outcomes for {} decision vectors",
                outcomes.len(),
                asks.len()
            )));
        }
        let mut outcomes = outcomes.into_iter();
        for (i, batch) in asks.batches {
            let out: Vec<_> = outcomes.by_ref().take(batch.len()).collect();
            self.evaluations += out.len() as u64;
            let exprs = &self.plan.stages[self.stage].exprs;
            tell_raw(&mut self.islands[i], batch, out, exprs)
                .map_err(|source| RunError::Tell { island: i, source })?;
        }
        match self.phase {
            Phase::Initial => {
                self.phase = Phase::Idle;
                self.completed = 0;
                Ok(Some(Boundary {
                    generation: 0,
                    stage_start: None,
                    migrations: Vec::new(),
                }))
            }
            Phase::Generation(t) => {
                if self.islands.iter().any(|i| i.algo.generation() < t) {
                    return Ok(None);
                }
                let st = stage_at(&self.plan.stages, t);
                if st == self.stage {
                    return self.finish(t, None).map(Some);
                }
                let previous = self.stage;
                self.stage = st;
                switch_stage(&mut self.islands, &self.plan.stages[st].exprs)
                    .map_err(RunError::Boundary)?;
                let shrunk = apply_shrink(
                    &mut self.islands,
                    &self.plan.stages,
                    &self.plan.bounds,
                    previous,
                    st,
                    t,
                )
                .map_err(RunError::Boundary)?;
                if shrunk.is_some() {
                    // Evaluate the re-initialised slots before any migration.
                    self.pending_shrink = shrunk;
                    self.phase = Phase::ShrinkRound {
                        generation: t,
                        previous,
                        stage: st,
                    };
                    return Ok(None);
                }
                self.finish(t, Some(previous)).map(Some)
            }
            Phase::ShrinkRound {
                generation,
                previous,
                ..
            } => self.finish(generation, Some(previous)).map(Some),
            // Refused before anything was told (above).
            Phase::Idle => Err(not_asked()),
        }
    }

    /// Finishes the boundary after generation `g`: the new stage's migration policy (when a
    /// stage started, from `previous`), then the barrier.
    fn finish(&mut self, g: u64, previous: Option<usize>) -> Result<Boundary, RunError> {
        let stage_start = previous.map(|previous| {
            if let Some(m) = &self.plan.stages[self.stage].migration {
                self.migrator.set_policy(m.clone());
            }
            StageStart {
                previous,
                stage: self.stage,
                shrunk: self.pending_shrink.take(),
                front: islands_front(&self.islands),
            }
        });
        let migrations = if self.migrator.due(g, self.plan.generations) {
            migrate_islands(&mut self.migrator, &mut self.islands, g).map_err(RunError::Boundary)?
        } else {
            Vec::new()
        };
        self.completed = g;
        self.phase = Phase::Idle;
        Ok(Boundary {
            generation: g,
            stage_start,
            migrations,
        })
    }
}

fn not_asked() -> RunError {
    RunError::Protocol("told with no round asked (call ask first)".into())
}

/// Maps a batch of decision vectors to (raw vector, feasible), in order.
pub type RawEvaluator<'a> = dyn FnMut(&[Vec<f64>]) -> Vec<(Vec<f64>, bool)> + 'a;

/// The outcome of [`run_in_process`].
pub struct InProcessRun {
    pub islands: Vec<IslandRun>,
    pub migrations: Vec<MigrationRecord>,
    /// Every bounds shrink, in stage order.
    pub shrinks: Vec<ShrinkRecord>,
    pub stage: usize,
    pub evaluations: u64,
}

impl InProcessRun {
    /// The result front (non-dominated union of the islands' fronts, in island order), as the
    /// job result reports it: (island, individual).
    pub fn front(&self) -> Vec<(usize, Individual)> {
        islands_front(&self.islands)
    }
}

/// Drives a [`Run`] to its end in process, evaluating each round with `evaluate` (map failures
/// to a penalty, e.g. [`failed_outcome`]). Ignores the wall-time and evaluation-budget rules.
pub fn run_in_process(plan: Plan, evaluate: &mut RawEvaluator<'_>) -> Result<InProcessRun, String> {
    let mut run = Run::new(plan)?;
    let mut migrations = Vec::new();
    let mut shrinks = Vec::new();
    while let Some(asks) = run.ask() {
        let xs: Vec<Vec<f64>> = asks.vectors().cloned().collect();
        let out = evaluate(&xs);
        if let Some(b) = run.tell(asks, out).map_err(|e| e.to_string())? {
            if let Some(sh) = b.stage_start.and_then(|s| s.shrunk) {
                shrinks.push(sh.record);
            }
            migrations.extend(b.migrations);
        }
    }
    let evaluations = run.evaluations();
    let stage = run.stage();
    Ok(InProcessRun {
        islands: run.islands,
        migrations,
        shrinks,
        stage,
        evaluations,
    })
}

/// The raw outcome of a failed evaluation with `n_raw` raw components: every component
/// [`FAILED_RAW_VALUE`], infeasible.
pub fn failed_outcome(n_raw: usize) -> (Vec<f64>, bool) {
    (vec![FAILED_RAW_VALUE; n_raw], false)
}
