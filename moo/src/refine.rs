//! Local refinement after the global stages (issue #24): a batched, derivative-free,
//! feasibility-first local search from the best individuals of the final front.
//!
//! **Algorithms**: `rotating-search` (the default) and `pattern-search` poll the same way, 2n
//! points around the centre in one batch, and differ in the directions: the coordinate
//! directions for `pattern-search`, the columns of a Householder matrix that turns every
//! iteration for `rotating-search` ([`RefineAlgorithm::RotatingSearch`]; the OrthoMADS
//! directions). Feasibility first turns an active curved constraint into a barrier, and at a
//! corner of the feasible set no fixed direction may be both feasible and descending: the
//! coordinate search then stalls (Kolda, Lewis and Torczon 2003, section 8), the turning one
//! keeps finding descent (tests: Rosen-Suzuki from five starts).
//!
//! `pattern-search` is a compass / generalised pattern search (Torczon 1997;
//! Kolda, Lewis and Torczon 2003, "Optimization by direct search", section 3) with a complete
//! poll. Each search keeps a centre `x` and a relative step `s`; its poll is the 2n points
//! `x +/- s (ub_j - lb_j) e_j` (coordinate directions scaled to the bounds), each clipped into
//! the bounds (a point that clipping puts back on the centre, or a fixed variable, is left
//! out). The whole poll is one batch; every active search's poll goes into the same round, so
//! the workers see one batch per iteration. The best poll point (first in poll order on ties)
//! replaces the centre if it is strictly better, and the step grows by `expansion` (at most to
//! 1, the whole range); otherwise the step shrinks by `contraction`. A search stops when its
//! step falls below `min_step` (`mesh`) or when its next poll would exceed its share of the
//! evaluation budget (`budget`): the budget is split evenly over the starts, the remainder
//! going to the first ones.
//!
//! **Comparison** (Deb 2000, "An efficient constraint handling method for genetic
//! algorithms"): with the violation `max(constraint, 0)`, a feasible point (violation 0) beats
//! an infeasible one, two infeasible points compare by violation, two feasible ones by the
//! objective (minimised). A failed evaluation (every raw component
//! [`crate::archipelago::FAILED_RAW_VALUE`]) has an infinite violation. No penalty weight is
//! needed, and the search drives the constraint to exactly 0 before it improves the objective.
//!
//! **Determinism**: no randomness at all. The polls are a function of the state, the state a
//! function of the starts and the told outcomes, so a run is bit-identical wherever the
//! batches are evaluated. [`RefineState`] is the whole state (serde; raw vectors as IEEE-754
//! bits): a checkpoint between iterations resumes bit for bit ([`Refinement::resume`]).
//!
//! No crate fits (checked: `cmaes` 0.2 and `argmin` 0.10 drive the objective function
//! themselves, one point at a time or through their own executor, with no serialisable
//! ask/tell state; `scirs2-optimize`'s pattern search takes a closure too), and the search is
//! short, so it is written here.

use crate::archipelago::FAILED_RAW_VALUE;
use crate::objective::ObjectiveExpr;
use ascent_shared::Bounds;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// The local search algorithms a refinement can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RefineAlgorithm {
    /// Compass / generalised pattern search with a complete 2n poll along the coordinate
    /// directions (module documentation).
    PatternSearch,
    /// The same search with the 2n poll directions `+/-` the columns of a Householder matrix
    /// `I - 2 v v^T` that turns every iteration, `v` the normalised `2 h - 1` of the
    /// iteration's point `h` of a Halton sequence (the OrthoMADS directions, Abramson, Audet,
    /// Dennis and Le Digabel 2009, without its mesh): over the iterations the directions
    /// become dense on the sphere, so a search on an active curved constraint, where no
    /// coordinate direction is both feasible and descending, still finds one.
    RotatingSearch,
}

impl RefineAlgorithm {
    /// The names accepted by [`RefineAlgorithm::parse`], for messages.
    pub const KNOWN: &'static str = "\"rotating-search\", \"pattern-search\"";

    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "pattern-search" => Some(Self::PatternSearch),
            "rotating-search" => Some(Self::RotatingSearch),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::PatternSearch => "pattern-search",
            Self::RotatingSearch => "rotating-search",
        }
    }

    /// The step factor after an unsuccessful poll when `[refine]` gives none.
    pub fn default_contraction(self) -> f64 {
        match self {
            Self::PatternSearch => DEFAULT_CONTRACTION,
            Self::RotatingSearch => DEFAULT_ROTATING_CONTRACTION,
        }
    }
}

/// The first `n` primes (the Halton bases).
fn primes(n: usize) -> Vec<u64> {
    let mut out: Vec<u64> = Vec::with_capacity(n);
    let mut k = 2u64;
    while out.len() < n {
        if out
            .iter()
            .take_while(|p| *p * *p <= k)
            .all(|p| !k.is_multiple_of(*p))
        {
            out.push(k);
        }
        k += 1;
    }
    out
}

/// The radical inverse of `i` in base `b` (a Halton coordinate, in [0, 1)).
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut r, mut f) = (0.0, 1.0 / b as f64);
    while i > 0 {
        r += f * (i % b) as f64;
        i /= b;
        f /= b as f64;
    }
    r
}

/// The unit vector of iteration `t` (from 1) of a rotating search in `n` dimensions: the
/// normalised `2 h_t - 1` of Halton point `h_t` (bases the first `n` primes); `e_1` when that
/// vanishes.
fn halton_direction(t: u64, bases: &[u64]) -> Vec<f64> {
    let mut v: Vec<f64> = bases
        .iter()
        .map(|b| 2.0 * radical_inverse(t, *b) - 1.0)
        .collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x /= norm);
    } else if let Some(x) = v.first_mut() {
        *x = 1.0;
    }
    v
}

/// A validated refinement (the job spec's `[refine]`).
#[derive(Debug, Clone, PartialEq)]
pub struct RefineConfig {
    pub algorithm: RefineAlgorithm,
    /// Minimised, over the raw components.
    pub objective: ObjectiveExpr,
    /// Must be <= 0 (is met at 0) for feasibility; `None`: every point is feasible.
    pub constraint: Option<ObjectiveExpr>,
    /// Evaluation budget of the whole refinement (every start together).
    pub evaluations: u64,
    /// Independent searches, from the best members of the final front.
    pub starts: usize,
    /// First relative step (fraction of each variable's range), in (0, 1].
    pub initial_step: f64,
    /// A search stops when its relative step falls below this, in (0, initial_step).
    pub min_step: f64,
    /// Step factor after a successful poll, >= 1.
    pub expansion: f64,
    /// Step factor after an unsuccessful poll, in (0, 1).
    pub contraction: f64,
}

/// Defaults of the optional `[refine]` keys.
pub const DEFAULT_INITIAL_STEP: f64 = 0.1;
pub const DEFAULT_MIN_STEP: f64 = 1e-9;
pub const DEFAULT_EXPANSION: f64 = 2.0;
/// Default contraction of `pattern-search` ([`RefineAlgorithm::default_contraction`]).
pub const DEFAULT_CONTRACTION: f64 = 0.5;
/// Default contraction of `rotating-search`: a slow shrink leaves the turning directions
/// more polls at each scale (g06 and Rosen-Suzuki, moo/src/refine.rs tests: errors 10 and 2
/// times smaller than with 0.5 at 2 to 8 times the evaluations).
pub const DEFAULT_ROTATING_CONTRACTION: f64 = 0.95;

/// A raw vector seen through a refinement: its objective, its constraint value and the
/// violation `max(constraint, 0)` (infinite for a failed evaluation or a NaN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    pub objective: f64,
    pub constraint: f64,
    pub violation: f64,
}

impl Score {
    /// Violation 0: the constraint is met.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

impl RefineConfig {
    /// The score of a raw vector.
    pub fn score(&self, raw: &[f64]) -> Score {
        let failed = !raw.is_empty() && raw.iter().all(|v| *v == FAILED_RAW_VALUE);
        let objective = self.objective.compose(raw);
        let constraint = self.constraint.as_ref().map_or(0.0, |c| c.compose(raw));
        let violation = if failed || constraint.is_nan() {
            f64::INFINITY
        } else {
            constraint.max(0.0)
        };
        Score {
            objective: if objective.is_nan() {
                f64::INFINITY
            } else {
                objective
            },
            constraint,
            violation,
        }
    }
}

/// Deb's feasibility-first order (Deb 2000): `Less` when `a` is better than `b`. Feasible
/// before infeasible; infeasible by violation; feasible by objective.
pub fn deb_cmp(a: &Score, b: &Score) -> Ordering {
    a.violation.total_cmp(&b.violation).then_with(|| {
        if a.feasible() {
            a.objective.total_cmp(&b.objective)
        } else {
            Ordering::Equal
        }
    })
}

/// An evaluated point: decision vector, raw objective vector and the problem's own
/// feasibility flag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: Vec<f64>,
    #[serde(with = "crate::bits")]
    pub raw: Vec<f64>,
    pub feasible: bool,
}

/// Why a search is no longer polling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SearchStatus {
    Active,
    /// Its step fell below `min_step` (or no poll point is left inside the bounds).
    Mesh,
    /// Its next poll would exceed its share of the budget.
    Budget,
}

impl SearchStatus {
    pub fn name(self) -> &'static str {
        match self {
            Self::Active => "active",
            Self::Mesh => "mesh",
            Self::Budget => "budget",
        }
    }
}

/// One independent search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Search {
    /// The island of the front member it started from.
    pub island: usize,
    pub start: Point,
    /// The best point so far.
    pub centre: Point,
    /// Relative step (fraction of each variable's range).
    pub step: f64,
    /// Its share of the budget, and what it used.
    pub budget: u64,
    pub evaluations: u64,
    /// Polls made, and how many of them moved the centre.
    pub iterations: u64,
    pub improvements: u64,
    pub status: SearchStatus,
}

/// The whole state of a refinement between two iterations (checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefineState {
    pub searches: Vec<Search>,
    /// Rounds told.
    pub iteration: u64,
    /// Evaluations told.
    pub evaluations: u64,
}

/// One round: every active search's poll, `(search, points)` in search order.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineAsk {
    /// The iteration this round makes (1 = the first poll).
    pub iteration: u64,
    pub batches: Vec<(usize, Vec<Vec<f64>>)>,
}

impl RefineAsk {
    pub fn len(&self) -> usize {
        self.batches.iter().map(|(_, b)| b.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every point of the round, in order.
    pub fn vectors(&self) -> impl Iterator<Item = &Vec<f64>> {
        self.batches.iter().flat_map(|(_, b)| b.iter())
    }
}

/// Progress after an iteration: the best centre's score over every search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineProgress {
    pub iteration: u64,
    pub evaluations: u64,
    pub best: Option<Score>,
    pub active: usize,
    pub starts: usize,
}

/// A refinement: its configuration, the bounds it searches in and its state.
#[derive(Debug, Clone)]
pub struct Refinement {
    config: RefineConfig,
    bounds: Bounds,
    state: RefineState,
    /// Halton bases of [`RefineAlgorithm::RotatingSearch`] (empty for the coordinate search).
    bases: Vec<u64>,
}

fn bases_for(algorithm: RefineAlgorithm, n: usize) -> Vec<u64> {
    match algorithm {
        RefineAlgorithm::PatternSearch => vec![],
        RefineAlgorithm::RotatingSearch => primes(n),
    }
}

/// The starts of a refinement: the `config.starts` best `candidates` (island, point) under
/// [`deb_cmp`] of their scores, ties in candidate order, each decision vector once.
pub fn rank_starts(config: &RefineConfig, candidates: Vec<(usize, Point)>) -> Vec<(usize, Point)> {
    let mut scored: Vec<(Score, (usize, Point))> = candidates
        .into_iter()
        .map(|c| (config.score(&c.1.raw), c))
        .collect();
    // Stable: ties keep the candidates' order.
    scored.sort_by(|a, b| deb_cmp(&a.0, &b.0));
    let mut seen = std::collections::HashSet::new();
    scored
        .into_iter()
        .filter(|(_, (_, p))| seen.insert(crate::archipelago::key(&p.x)))
        .take(config.starts)
        .map(|(_, c)| c)
        .collect()
}

/// The candidates of [`rank_starts`] in a finished run: the members of the result front
/// ([`crate::archipelago::islands_front`], island order) with their stored raw evaluations.
pub fn front_candidates(islands: &[crate::archipelago::IslandRun]) -> Vec<(usize, Point)> {
    crate::archipelago::islands_front(islands)
        .into_iter()
        .filter_map(|(i, ind)| {
            islands[i].lookup(&ind.x).map(|(raw, feasible)| {
                (
                    i,
                    Point {
                        x: ind.x.clone(),
                        raw: raw.clone(),
                        feasible: *feasible,
                    },
                )
            })
        })
        .collect()
}

impl Refinement {
    /// A refinement from `starts` (island, evaluated point), at most `config.starts` of them.
    pub fn new(
        config: RefineConfig,
        bounds: Bounds,
        starts: Vec<(usize, Point)>,
    ) -> Result<Self, String> {
        if let Some(issue) = bounds.issue("bounds") {
            return Err(issue.to_string());
        }
        if starts.is_empty() {
            return Err("refine: no evaluated individual to start from".into());
        }
        let n = starts.len() as u64;
        let share = config.evaluations / n;
        let extra = config.evaluations % n;
        let mut searches = Vec::with_capacity(starts.len());
        for (i, (island, p)) in starts.into_iter().enumerate() {
            if p.x.len() != bounds.dim() {
                return Err(format!(
                    "refine: start {i} has dimension {}, the bounds {}",
                    p.x.len(),
                    bounds.dim()
                ));
            }
            searches.push(Search {
                island,
                centre: p.clone(),
                start: p,
                step: config.initial_step,
                budget: share + u64::from((i as u64) < extra),
                evaluations: 0,
                iterations: 0,
                improvements: 0,
                status: SearchStatus::Active,
            });
        }
        let mut r = Self {
            bases: bases_for(config.algorithm, bounds.dim()),
            config,
            bounds,
            state: RefineState {
                searches,
                iteration: 0,
                evaluations: 0,
            },
        };
        r.settle();
        Ok(r)
    }

    /// A refinement resumed from [`Refinement::state`] (a checkpoint).
    pub fn resume(
        config: RefineConfig,
        bounds: Bounds,
        state: RefineState,
    ) -> Result<Self, String> {
        if state.searches.is_empty() {
            return Err("refine: the state has no search".into());
        }
        for (i, s) in state.searches.iter().enumerate() {
            if s.centre.x.len() != bounds.dim() || s.start.x.len() != bounds.dim() {
                return Err(format!(
                    "refine: search {i} has dimension {}, the bounds {}",
                    s.centre.x.len(),
                    bounds.dim()
                ));
            }
            if !(s.step.is_finite() && s.step > 0.0) {
                return Err(format!("refine: search {i} has step {}", s.step));
            }
        }
        Ok(Self {
            bases: bases_for(config.algorithm, bounds.dim()),
            config,
            bounds,
            state,
        })
    }

    pub fn config(&self) -> &RefineConfig {
        &self.config
    }

    pub fn state(&self) -> &RefineState {
        &self.state
    }

    pub fn searches(&self) -> &[Search] {
        &self.state.searches
    }

    /// Whether every search has stopped.
    pub fn finished(&self) -> bool {
        self.state
            .searches
            .iter()
            .all(|s| s.status != SearchStatus::Active)
    }

    /// The poll of a search around its centre (module documentation).
    fn poll(&self, s: &Search) -> Vec<Vec<f64>> {
        let x = &s.centre.x;
        let mut out = Vec::with_capacity(2 * x.len());
        if !self.bases.is_empty() {
            // Columns of H = I - 2 v v^T in the range-scaled coordinates, + then -.
            let v = halton_direction(s.iterations + 1, &self.bases);
            for (i, vi) in v.iter().enumerate() {
                for sign in [1.0, -1.0] {
                    let p: Vec<f64> = (0..x.len())
                        .map(|j| {
                            let (lo, hi) = (self.bounds.lower[j], self.bounds.upper[j]);
                            let h = f64::from(u8::from(i == j)) - 2.0 * v[j] * vi;
                            (x[j] + sign * s.step * h * (hi - lo)).clamp(lo, hi)
                        })
                        .collect();
                    if &p != x {
                        out.push(p);
                    }
                }
            }
            return out;
        }
        for j in 0..x.len() {
            let (lo, hi) = (self.bounds.lower[j], self.bounds.upper[j]);
            let d = s.step * (hi - lo);
            for sign in [1.0, -1.0] {
                let v = (x[j] + sign * d).clamp(lo, hi);
                if v != x[j] {
                    let mut p = x.clone();
                    p[j] = v;
                    out.push(p);
                }
            }
        }
        out
    }

    /// Stops the active searches that cannot poll any more: no poll point left, or a poll
    /// larger than what is left of their budget.
    fn settle(&mut self) {
        for i in 0..self.state.searches.len() {
            let s = &self.state.searches[i];
            if s.status != SearchStatus::Active {
                continue;
            }
            let n = self.poll(s).len() as u64;
            let status = if n == 0 || s.step < self.config.min_step {
                SearchStatus::Mesh
            } else if n > s.budget.saturating_sub(s.evaluations) {
                SearchStatus::Budget
            } else {
                SearchStatus::Active
            };
            self.state.searches[i].status = status;
        }
    }

    /// The next round (every active search's poll), or `None` when every search has stopped.
    /// A function of the state: asking again before telling gives the same round.
    pub fn ask(&self) -> Option<RefineAsk> {
        let batches: Vec<(usize, Vec<Vec<f64>>)> = self
            .state
            .searches
            .iter()
            .enumerate()
            .filter(|(_, s)| s.status == SearchStatus::Active)
            .map(|(i, s)| (i, self.poll(s)))
            .collect();
        if batches.is_empty() {
            return None;
        }
        Some(RefineAsk {
            iteration: self.state.iteration + 1,
            batches,
        })
    }

    /// Tells the outcomes `(raw vector, problem feasible)` of `ask`, one per point in
    /// [`RefineAsk::vectors`] order: each search moves to its best poll point if that is
    /// strictly better than its centre (step times `expansion`, at most 1), else its step
    /// shrinks by `contraction`. Refuses a round that is not the current one, and a wrong
    /// number of outcomes (nothing changes then).
    pub fn tell(&mut self, ask: RefineAsk, outcomes: Vec<(Vec<f64>, bool)>) -> Result<(), String> {
        match self.ask() {
            Some(cur) if cur == ask => {}
            _ => return Err("refine: told a round that is not the current one".into()),
        }
        if outcomes.len() != ask.len() {
            return Err(format!(
                "refine: {} outcomes for {} points",
                outcomes.len(),
                ask.len()
            ));
        }
        let mut outcomes = outcomes.into_iter();
        for (i, batch) in ask.batches {
            let cfg = &self.config;
            let s = &mut self.state.searches[i];
            let mut best: Option<(Score, Point)> = None;
            for x in batch {
                let (raw, feasible) = outcomes.next().unwrap_or_default();
                let score = cfg.score(&raw);
                if best
                    .as_ref()
                    .is_none_or(|(b, _)| deb_cmp(&score, b) == Ordering::Less)
                {
                    best = Some((score, Point { x, raw, feasible }));
                }
                s.evaluations += 1;
                self.state.evaluations += 1;
            }
            s.iterations += 1;
            let centre = cfg.score(&s.centre.raw);
            match best {
                Some((score, p)) if deb_cmp(&score, &centre) == Ordering::Less => {
                    s.centre = p;
                    s.improvements += 1;
                    s.step = (s.step * cfg.expansion).min(1.0);
                }
                _ => s.step *= cfg.contraction,
            }
        }
        self.state.iteration += 1;
        self.settle();
        Ok(())
    }

    /// Index of the search with the best centre ([`deb_cmp`]; the first on ties).
    pub fn best(&self) -> Option<usize> {
        let scores: Vec<Score> = self
            .state
            .searches
            .iter()
            .map(|s| self.config.score(&s.centre.raw))
            .collect();
        (0..scores.len()).min_by(|&a, &b| deb_cmp(&scores[a], &scores[b]).then(a.cmp(&b)))
    }

    pub fn progress(&self) -> RefineProgress {
        RefineProgress {
            iteration: self.state.iteration,
            evaluations: self.state.evaluations,
            best: self
                .best()
                .map(|b| self.config.score(&self.state.searches[b].centre.raw)),
            active: self
                .state
                .searches
                .iter()
                .filter(|s| s.status == SearchStatus::Active)
                .count(),
            starts: self.state.searches.len(),
        }
    }
}

/// Runs a refinement to its end in process, evaluating each round with `evaluate` (the
/// reference the end-to-end tests compare the service with).
pub fn refine_in_process(
    mut r: Refinement,
    evaluate: &mut crate::run::RawEvaluator<'_>,
) -> Result<Refinement, String> {
    while let Some(ask) = r.ask() {
        let xs: Vec<Vec<f64>> = ask.vectors().cloned().collect();
        let out = evaluate(&xs);
        r.tell(ask, out)?;
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ascent_shared::benchmarks::{Benchmark, BenchmarkKind, G06_F_STAR, G06_X_STAR};
    use ascent_shared::Problem;

    fn config(names: &[String], evaluations: u64, starts: usize) -> RefineConfig {
        config_with(RefineAlgorithm::PatternSearch, names, evaluations, starts)
    }

    fn config_with(
        algorithm: RefineAlgorithm,
        names: &[String],
        evaluations: u64,
        starts: usize,
    ) -> RefineConfig {
        RefineConfig {
            algorithm,
            objective: crate::objective::parse("f", names).unwrap(),
            constraint: Some(crate::objective::parse("v", names).unwrap()),
            evaluations,
            starts,
            initial_step: DEFAULT_INITIAL_STEP,
            min_step: DEFAULT_MIN_STEP,
            expansion: DEFAULT_EXPANSION,
            contraction: algorithm.default_contraction(),
        }
    }

    fn run(kind: BenchmarkKind, start: &[f64], evaluations: u64) -> Refinement {
        run_with(RefineAlgorithm::PatternSearch, kind, start, evaluations)
    }

    fn run_with(
        algorithm: RefineAlgorithm,
        kind: BenchmarkKind,
        start: &[f64],
        evaluations: u64,
    ) -> Refinement {
        let p = Benchmark::new(kind);
        let names = kind.raw_names(0);
        let eval = |x: &[f64]| {
            let raw = p.fitness(x).unwrap();
            let f = p.feasible(&raw);
            (raw, f)
        };
        let (raw, feasible) = eval(start);
        let r = Refinement::new(
            config_with(algorithm, &names, evaluations, 1),
            p.bounds().clone(),
            vec![(
                0,
                Point {
                    x: start.to_vec(),
                    raw,
                    feasible,
                },
            )],
        )
        .unwrap();
        let mut evaluate = |xs: &[Vec<f64>]| xs.iter().map(|x| eval(x)).collect();
        refine_in_process(r, &mut evaluate).unwrap()
    }

    /// G06 (Floudas and Pardalos 1987; CEC 2006, Liang et al. 2006: f* = -6961.81387558015 at
    /// (14.095, 0.84296)) from the feasible start (15.05, 5), on the thin crescent between the
    /// two circles: f* within 0.01 (relative 1.4e-6; measured 0.0032 after 3,516 evaluations,
    /// stopped by the mesh) with v = 0 exactly. The optimum is the cusp where both constraints
    /// meet, which coordinate polls approach along a narrowing wedge. (From an infeasible
    /// start such as (20, 10) the compass search stalls at a kink of v = max(g1, 0) +
    /// max(g2, 0), at v = 1.34: a known limit of coordinate polls on a nonsmooth function,
    /// docs/jobs.md; a job refines the best front members, feasible ones first.)
    #[test]
    fn val_pattern_search_reaches_g06_optimum() {
        let r = run(BenchmarkKind::G06, &[15.05, 5.0], 20_000);
        let s = &r.searches()[0];
        let (f, v) = (s.centre.raw[0], s.centre.raw[1]);
        eprintln!(
            "g06: f = {f:.6} (f* {G06_F_STAR}), v = {v:e}, x = {:?}, {} evaluations, {} iterations, status {:?}",
            s.centre.x, s.evaluations, s.iterations, s.status
        );
        assert_eq!(v, 0.0, "feasible");
        assert!(s.centre.feasible);
        assert!((f - G06_F_STAR).abs() < 0.01, "f = {f}");
        assert!(s.evaluations <= 20_000);
    }

    /// Rosen-Suzuki (Rosen and Suzuki 1965; Hock and Schittkowski 43: f* = -44 at (0, 1, 2, -1),
    /// two constraints active) from the origin, HS 43's start: f* within 1e-3 with v = 0, x
    /// within 1e-2. (Measured: exactly the optimum after 264 evaluations, because the first
    /// step, 0.1 of the range [-10, 10] = 2, puts the optimum on the poll lattice; from other
    /// starts the coordinate search stalls, see the rotating-search test.)
    #[test]
    fn val_pattern_search_reaches_rosen_suzuki_optimum() {
        let r = run(BenchmarkKind::RosenSuzuki, &[0.0; 4], 20_000);
        let s = &r.searches()[0];
        let (f, v) = (s.centre.raw[0], s.centre.raw[1]);
        eprintln!(
            "rosen-suzuki: f = {f:.8}, v = {v:e}, x = {:?}, {} evaluations, status {:?}",
            s.centre.x, s.evaluations, s.status
        );
        assert_eq!(v, 0.0);
        assert!((f + 44.0).abs() < 1e-3, "f = {f}");
        for (a, b) in s.centre.x.iter().zip([0.0, 1.0, 2.0, -1.0]) {
            assert!((a - b).abs() < 1e-2, "x = {:?}", s.centre.x);
        }
    }

    /// The five starts of the rotating-search tests, per benchmark.
    const RS_STARTS: [[f64; 4]; 5] = [
        [0.0; 4],
        [1.3, -2.7, 0.4, 3.1],
        [-5.0, 5.0, -5.0, 5.0],
        [0.5; 4],
        [9.0; 4],
    ];
    const G06_STARTS: [[f64; 2]; 5] = [
        [15.05, 5.0],
        [20.0, 10.0],
        [14.3, 1.2],
        [50.0, 50.0],
        [13.5, 3.0],
    ];

    /// The rotating search (default contraction 0.95, 20,000 evaluations) reaches g06's f*
    /// (Floudas and Pardalos 1987; CEC 2006, Liang et al. 2006) within 1e-3 with v = 0 from
    /// five starts, three of them infeasible ((20, 10), (50, 50), (13.5, 3)); measured
    /// errors 6e-5 to 6.8e-4 after 3,936 to 4,632 evaluations, every search stopped by the mesh.
    #[test]
    fn val_rotating_search_reaches_g06_from_five_starts() {
        for x0 in G06_STARTS {
            let r = run_with(
                RefineAlgorithm::RotatingSearch,
                BenchmarkKind::G06,
                &x0,
                20_000,
            );
            let s = &r.searches()[0];
            let (f, v) = (s.centre.raw[0], s.centre.raw[1]);
            eprintln!(
                "g06 from {x0:?}: error {:.3e}, v = {v:e}, x = {:?}, {} evaluations, {:?}",
                f - G06_F_STAR,
                s.centre.x,
                s.evaluations,
                s.status
            );
            assert_eq!(v, 0.0, "from {x0:?}");
            assert!((f - G06_F_STAR).abs() < 1e-3, "from {x0:?}: f = {f}");
            for (a, b) in s.centre.x.iter().zip(G06_X_STAR) {
                assert!((a - b).abs() < 1e-4, "from {x0:?}: x = {:?}", s.centre.x);
            }
        }
    }

    /// The rotating search reaches Rosen-Suzuki's f* = -44 (Hock and Schittkowski 43) within
    /// 1.5e-2 with v = 0, x within 0.05 of (0, 1, 2, -1), from five starts (measured errors
    /// 2.9e-3 to 9.6e-3, 7,408 to 10,592 evaluations): the optimum sits where two curved
    /// constraints meet, and a feasibility-first direct search closes in on such a corner only
    /// as its directions fill the sphere. The coordinate search stalls there from any start off
    /// the lattice of its first steps: from (1.3, -2.7, 0.4, 3.1) it stops by the mesh at
    /// f = -41.95 (docs/jobs.md, "[refine]").
    #[test]
    fn val_rotating_search_reaches_rosen_suzuki_from_five_starts() {
        for x0 in RS_STARTS {
            let r = run_with(
                RefineAlgorithm::RotatingSearch,
                BenchmarkKind::RosenSuzuki,
                &x0,
                20_000,
            );
            let s = &r.searches()[0];
            let (f, v) = (s.centre.raw[0], s.centre.raw[1]);
            eprintln!(
                "rosen-suzuki from {x0:?}: error {:.3e}, v = {v:e}, x = {:?}, {} evaluations, {:?}",
                f + 44.0,
                s.centre.x,
                s.evaluations,
                s.status
            );
            assert_eq!(v, 0.0, "from {x0:?}");
            assert!((f + 44.0).abs() < 1.5e-2, "from {x0:?}: f = {f}");
            for (a, b) in s.centre.x.iter().zip([0.0, 1.0, 2.0, -1.0]) {
                assert!((a - b).abs() < 0.05, "from {x0:?}: x = {:?}", s.centre.x);
            }
        }
        let r = run(BenchmarkKind::RosenSuzuki, &RS_STARTS[1], 20_000);
        let s = &r.searches()[0];
        assert_eq!(s.status, SearchStatus::Mesh);
        assert!(
            s.centre.raw[0] > -42.0,
            "the coordinate search's stall: {:?}",
            s.centre
        );
    }

    /// Deb's rules on hand-made scores; polls are 2n clipped points in one batch; the budget
    /// is split over the starts and never exceeded; the state round-trips through JSON and the
    /// resumed search continues bit for bit.
    #[test]
    fn deb_order_polls_budget_and_resume() {
        let s = |objective, constraint: f64| Score {
            objective,
            constraint,
            violation: constraint.max(0.0),
        };
        assert_eq!(deb_cmp(&s(100.0, 0.0), &s(-5.0, 0.1)), Ordering::Less);
        assert_eq!(deb_cmp(&s(100.0, 0.2), &s(-5.0, 0.1)), Ordering::Greater);
        assert_eq!(deb_cmp(&s(1.0, -3.0), &s(2.0, 0.0)), Ordering::Less);
        assert_eq!(deb_cmp(&s(1.0, 0.5), &s(-9.0, 0.5)), Ordering::Equal);
        let kind = BenchmarkKind::RosenSuzuki;
        let p = Benchmark::new(kind);
        let names = kind.raw_names(0);
        let pt = |x: Vec<f64>| {
            let raw = p.fitness(&x).unwrap();
            Point {
                feasible: p.feasible(&raw),
                x,
                raw,
            }
        };
        let starts = vec![
            (0, pt(vec![0.0; 4])),
            (1, pt(vec![10.0, 0.0, 0.0, 0.0])),
            (0, pt(vec![0.0; 4])),
        ];
        let cfg = config(&names, 101, 2);
        let ranked = rank_starts(&cfg, starts);
        assert_eq!(ranked.len(), 2, "duplicates dropped");
        assert_eq!(ranked[0].1.x, vec![0.0; 4], "feasible first");
        let r = Refinement::new(cfg, p.bounds().clone(), ranked).unwrap();
        assert_eq!(
            r.searches().iter().map(|s| s.budget).collect::<Vec<_>>(),
            vec![51, 50]
        );
        let ask = r.ask().unwrap();
        // Start 1 sits on the upper bound of x0: 7 points, start 0 all 8.
        assert_eq!(ask.batches[0].1.len(), 8);
        assert_eq!(ask.batches[1].1.len(), 7);
        assert_eq!(ask.batches[0].1[0], vec![2.0, 0.0, 0.0, 0.0]);
        assert_eq!(ask.batches[0].1[1], vec![-2.0, 0.0, 0.0, 0.0]);
        let eval = |xs: &[Vec<f64>]| -> Vec<(Vec<f64>, bool)> {
            xs.iter()
                .map(|x| {
                    let q = pt(x.clone());
                    (q.raw, q.feasible)
                })
                .collect()
        };
        let mut a = r.clone();
        for _ in 0..3 {
            let ask = a.ask().unwrap();
            let xs: Vec<Vec<f64>> = ask.vectors().cloned().collect();
            a.tell(ask, eval(&xs)).unwrap();
        }
        let json = serde_json::to_string(a.state()).unwrap();
        let back: RefineState = serde_json::from_str(&json).unwrap();
        assert_eq!(&back, a.state());
        let b = Refinement::resume(a.config().clone(), p.bounds().clone(), back).unwrap();
        let mut ev = eval;
        let a = refine_in_process(a, &mut ev).unwrap();
        let b = refine_in_process(b, &mut ev).unwrap();
        assert_eq!(a.state(), b.state());
        for s in a.searches() {
            assert!(s.evaluations <= s.budget, "{s:?}");
            assert_eq!(s.status, SearchStatus::Budget);
        }
        assert!(a.state().evaluations <= 101);
        // A round that is not the current one is refused.
        let mut c = r.clone();
        let mut stale = r.ask().unwrap();
        stale.iteration += 1;
        assert!(c.tell(stale, vec![]).is_err());
    }
}
