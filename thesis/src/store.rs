//! The store: one `DIR/runs/<case>-<seed>/result.json` per ended job ([`StoredRun`]), read
//! and written here, and the resume decisions taken from it ([`plan_for`], [`plan_runs`],
//! shared computations).
//!
//! Depends on [`crate::plan`] (and through it [`crate::catalogue`]).

use crate::plan::{run_key, PlannedJob};
use anyhow::{Context, Result};
use ascent_coordinator::rundir::state_name;
use ascent_moo::archipelago::ShrinkRecord;
use ascent_proto::pb;
use ascent_spec::{self as spec, JobSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Version of the stored `result.json` layout.
pub const STORE_FORMAT: u32 = 1;

/// Raw components kept per individual in the store (the report uses only these).
pub const KEPT_RAW: &[&str] = &[
    "f1",
    "f2",
    "f3",
    "f4",
    "f5",
    "f6",
    "f7",
    "p_nf",
    "p_trim",
    "t_untrimmed_s",
    "max_m_res_nm",
    "t_f_s",
    "h_f_m",
    "v_f_m_s",
    "gamma_f_deg",
    "m_f_kg",
    "fuel_kg",
    "e_hat_f",
    "max_q_pa",
    "max_qdot_w_m2",
    "max_n_a_g",
    "viol_q",
    "viol_qdot",
    "viol_na",
    "payload_kg",
    "dv_circ_m_s",
];

// ---------------------------------------------------------------------------------------------
// Store
// ---------------------------------------------------------------------------------------------

/// Serde of `Vec<f64>` with non-finite values as `null` (JSON has no NaN).
mod nanvec {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let o: Vec<Option<f64>> = v.iter().map(|x| x.is_finite().then_some(*x)).collect();
        o.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let o: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(o.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

/// One individual of a final population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredIndividual {
    pub island: u32,
    pub feasible: bool,
    /// Final-stage objectives.
    #[serde(with = "nanvec")]
    pub f: Vec<f64>,
    /// Raw components named in [`StoredRun::raw_names`].
    #[serde(with = "nanvec")]
    pub raw: Vec<f64>,
    pub x: Vec<f64>,
}

/// The stored-run form of the bounds shrinks (`JobResult.shrinks`, thesis approach 4): each
/// [`ShrinkRecord`] with its [`KEPT_RAW`] components (named by [`StoredRun::raw_names`]) as
/// decimals, non-finite ones as `null`, in the field order of the stored files. The record type
/// is the archipelago's own; only its encoding here is the store's.
mod stored_shrinks {
    use super::nanvec;
    use ascent_moo::archipelago::ShrinkRecord;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Form {
        stage: u32,
        generation: u32,
        island: u32,
        feasible: bool,
        #[serde(with = "nanvec")]
        raw: Vec<f64>,
        x: Vec<f64>,
        lower: Vec<f64>,
        upper: Vec<f64>,
    }

    pub fn serialize<S: Serializer>(v: &[ShrinkRecord], s: S) -> Result<S::Ok, S::Error> {
        v.iter()
            .map(|r| Form {
                stage: r.stage as u32,
                generation: r.generation as u32,
                island: r.island as u32,
                feasible: r.feasible,
                raw: r.raw.clone(),
                x: r.x.clone(),
                lower: r.lower.clone(),
                upper: r.upper.clone(),
            })
            .collect::<Vec<_>>()
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ShrinkRecord>, D::Error> {
        Ok(Vec::<Form>::deserialize(d)?
            .into_iter()
            .map(|f| ShrinkRecord {
                stage: f.stage as usize,
                generation: u64::from(f.generation),
                island: f.island as usize,
                x: f.x,
                raw: f.raw,
                feasible: f.feasible,
                lower: f.lower,
                upper: f.upper,
            })
            .collect())
    }
}

fn fitness_v1() -> u32 {
    1
}

/// The guidance mode of a job's ascent problem (`propagation.guidance_mode`; `hold` when unset
/// or not an ascent problem).
pub fn guidance_mode(spec: &JobSpec) -> &str {
    spec.problem
        .ascent
        .as_ref()
        .and_then(|a| a.get("propagation"))
        .and_then(|p| p.get("guidance_mode"))
        .and_then(|v| v.as_str())
        .unwrap_or("hold")
}

/// The job's `problem.ascent.parameter_set` (default `alpha-phi`).
pub fn parameter_set(spec: &JobSpec) -> &str {
    spec.problem
        .ascent
        .as_ref()
        .and_then(|a| a.get("parameter_set"))
        .and_then(|v| v.as_str())
        .unwrap_or("alpha-phi")
}

/// The job's `problem.ascent.propagation.integrator` (default `rk4`).
pub fn integrator(spec: &JobSpec) -> &str {
    spec.problem
        .ascent
        .as_ref()
        .and_then(|a| a.get("propagation"))
        .and_then(|p| p.get("integrator"))
        .and_then(|v| v.as_str())
        .unwrap_or("rk4")
}

/// Whether a job flies its trajectories in continuous guidance mode.
pub fn flies_continuous(spec: &JobSpec) -> bool {
    guidance_mode(spec).eq_ignore_ascii_case("continuous")
}

/// A stored job result (`DIR/runs/<case>-<seed>/result.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StoredRun {
    pub format: u32,
    /// [`ascent_shared::objectives::FITNESS_VERSION`] the run was computed with (runs stored
    /// before the field existed are version 1).
    #[serde(default = "fitness_v1")]
    pub fitness_version: u32,
    /// [`ascent_shared::propagation::CONTINUOUS_REVISION`] of a continuous-mode job's run
    /// (absent for hold mode; a continuous run stored before the field existed is revision 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuous_revision: Option<u32>,
    pub case: String,
    pub seed: u64,
    pub spec_hash: String,
    pub spec: JobSpec,
    pub job_id: String,
    /// `succeeded`, `failed`, `cancelled`.
    pub state: String,
    #[serde(default)]
    pub message: String,
    pub wall_time_s: f64,
    pub evaluations: u64,
    pub generations: u32,
    pub hypervolume: f64,
    #[serde(with = "nanvec")]
    pub reference_point: Vec<f64>,
    pub objectives: Vec<String>,
    pub raw_names: Vec<String>,
    /// Final populations of every island.
    pub individuals: Vec<StoredIndividual>,
    /// Union hypervolume per generation (generation, value).
    #[serde(default)]
    pub hypervolume_history: Vec<(u32, f64)>,
    /// Unix time the job ended, s.
    pub finished_unix_s: u64,
    /// `/proc/loadavg` 1-minute load when the job started and ended (None off Linux).
    #[serde(default)]
    pub load_start: Option<f64>,
    #[serde(default)]
    pub load_end: Option<f64>,
    /// Workers the coordinator listed when the job ended.
    #[serde(default)]
    pub workers: usize,
    /// `local` (started by `ascent reproduce`) or the coordinator URL.
    #[serde(default)]
    pub coordinator: String,
    /// The case whose run this is a copy of (the same computation, [`spec::compute_hash`]); None when
    /// this case ran it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shared_from: Option<String>,
    /// The job's bounds shrinks (none for a job without a shrinking stage, and for runs stored
    /// before results carried them).
    /// Each record's `raw` holds the [`KEPT_RAW`] components, named by [`StoredRun::raw_names`].
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        with = "stored_shrinks"
    )]
    pub shrinks: Vec<ShrinkRecord>,
    /// The coordinator's verification of the best and competitive individuals (none for runs
    /// stored before results carried it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub verification: Vec<StoredVerification>,
    /// Evaluations made when each generation's hypervolume sample was taken (generation,
    /// evaluations), from the job's progress events (empty for runs stored before the field
    /// existed; a generation whose event was not received is missing).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evaluation_history: Vec<(u32, u64)>,
    /// The first generation of [`StoredRun::hypervolume_history`] measured against the final
    /// stage's objectives and reference point (None for runs stored before the field existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_stage_from: Option<u32>,
    /// Final diversity of each island (`IslandPopulation.diversity`: mean crowding distance of
    /// its non-dominated set), by island index.
    #[serde(default, skip_serializing_if = "Vec::is_empty", with = "nanvec")]
    pub island_diversity: Vec<f64>,
    /// The job's migrations summed per edge (`JobResult.migrations`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub migration_edges: Vec<StoredMigrationEdge>,
}

/// The migrations of a stored run along one edge: how many barriers moved migrants along it,
/// and the migrants offered and accepted by the destination's replacement policy in total.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StoredMigrationEdge {
    pub source: u32,
    pub destination: u32,
    pub migrations: u32,
    pub offered: u64,
    pub accepted: u64,
}

/// Sums `JobResult.migrations` per edge, in (source, destination) order.
pub fn migration_edges(records: &[pb::MigrationRecord]) -> Vec<StoredMigrationEdge> {
    let mut m: std::collections::BTreeMap<(u32, u32), StoredMigrationEdge> = Default::default();
    for r in records {
        let e = m
            .entry((r.source, r.destination))
            .or_insert(StoredMigrationEdge {
                source: r.source,
                destination: r.destination,
                migrations: 0,
                offered: 0,
                accepted: 0,
            });
        e.migrations += 1;
        e.offered += u64::from(r.count);
        e.accepted += u64::from(r.accepted);
    }
    m.into_values().collect()
}

/// The (generation, evaluations) of each generation's hypervolume sample, from progress
/// events: the first event of a generation that carries island metrics (the job's "started"
/// event at generation 0 has none and no evaluations yet).
pub fn evaluation_history(events: &[(u32, u64)]) -> Vec<(u32, u64)> {
    let mut out = events.to_vec();
    // Stable: the first event of each generation stays first, and dedup keeps it.
    out.sort_by_key(|&(g, _)| g);
    out.dedup_by_key(|&mut (g, _)| g);
    out
}

/// A verified individual of a stored run (the job result's `verification`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StoredVerification {
    pub role: String,
    pub x: Vec<f64>,
    #[serde(with = "nanvec")]
    pub f: Vec<f64>,
    pub nominal_feasible: bool,
    /// Quantities compared (names), in the order of the re-flights' changes.
    pub quantities: Vec<String>,
    pub reflights: Vec<StoredReflight>,
    pub max_change: f64,
    pub robust: bool,
    pub verdict: String,
}

/// One re-flight of a stored verification.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StoredReflight {
    pub name: String,
    #[serde(with = "nanvec")]
    pub changes: Vec<f64>,
    pub feasible: bool,
}

impl StoredRun {
    /// Index of a kept raw component.
    pub fn raw_index(&self, name: &str) -> Option<usize> {
        self.raw_names.iter().position(|n| n == name)
    }

    /// A kept raw component of an individual (NaN when absent).
    pub fn raw(&self, ind: &StoredIndividual, name: &str) -> f64 {
        self.raw_index(name)
            .and_then(|i| ind.raw.get(i).copied())
            .unwrap_or(f64::NAN)
    }

    pub fn succeeded(&self) -> bool {
        self.state == "succeeded"
    }

    /// Whether the run was computed by this build's model: the current fitness version and, for
    /// a continuous-mode job, the current continuous revision.
    pub fn is_current(&self) -> bool {
        self.fitness_version == ascent_shared::objectives::FITNESS_VERSION
            && self.stale_continuous_revision().is_none()
    }

    /// The older continuous revision of a continuous-mode run (1 when unrecorded), or None.
    /// A run of an older revision that no later revision affects (for its parameter set and
    /// integrator: [`ascent_shared::propagation::continuous_revision_affects`]) is current.
    pub fn stale_continuous_revision(&self) -> Option<u32> {
        let current = ascent_shared::propagation::CONTINUOUS_REVISION;
        if !flies_continuous(&self.spec) {
            return None;
        }
        let r = self.continuous_revision.unwrap_or(1);
        let set = parameter_set(&self.spec);
        let adaptive = integrator(&self.spec).eq_ignore_ascii_case("adaptive");
        let affected = (r + 1..=current).any(|later| {
            adaptive || ascent_shared::propagation::continuous_revision_affects(later, set)
        });
        affected.then_some(r)
    }

    /// True when the run's local machine was busy with other work: a run on the local
    /// coordinator whose 1-minute load at start or end exceeded its workers + 0.5 (the workers
    /// alone load the machine by about their number). Its wall time then measures the load too.
    pub fn shared_machine(&self) -> bool {
        let max = self
            .load_start
            .into_iter()
            .chain(self.load_end)
            .fold(f64::NAN, f64::max);
        self.coordinator == "local" && self.workers > 0 && max > self.workers as f64 + 0.5
    }

    /// From a coordinator result: the final populations with the [`KEPT_RAW`] components.
    pub fn from_result(job: &PlannedJob, r: &pb::JobResult) -> StoredRun {
        let idx: Vec<(String, Option<usize>)> = KEPT_RAW
            .iter()
            .map(|n| (n.to_string(), r.raw_names.iter().position(|m| m == n)))
            .filter(|(_, i)| i.is_some())
            .collect();
        let kept = |raw: &[f64]| -> Vec<f64> {
            idx.iter()
                .map(|(_, k)| k.and_then(|k| raw.get(k).copied()).unwrap_or(f64::NAN))
                .collect()
        };
        let shrinks = r
            .shrinks
            .iter()
            .map(|h| ShrinkRecord {
                raw: kept(&h.raw),
                ..ascent_coordinator::checkpoint::shrink_from_pb(h)
            })
            .collect();
        let individuals = r
            .populations
            .iter()
            .flat_map(|p| p.individuals.iter().map(move |i| (p.island, i)))
            .map(|(island, i)| StoredIndividual {
                island,
                feasible: i.feasible,
                f: i.f.clone(),
                raw: kept(&i.raw),
                x: i.x.clone(),
            })
            .collect();
        StoredRun {
            format: STORE_FORMAT,
            fitness_version: ascent_shared::objectives::FITNESS_VERSION,
            continuous_revision: flies_continuous(&job.spec)
                .then_some(ascent_shared::propagation::CONTINUOUS_REVISION),
            case: job.case.clone(),
            seed: job.seed,
            spec_hash: job.hash.clone(),
            spec: job.spec.clone(),
            job_id: r.job_id.clone(),
            state: state_name(r.state).to_string(),
            message: r.message.clone(),
            wall_time_s: r.wall_time_s,
            evaluations: r.evaluations,
            generations: r.generations,
            hypervolume: r.hypervolume,
            reference_point: r.reference_point.clone(),
            objectives: r.objectives.clone(),
            raw_names: idx.into_iter().map(|(n, _)| n).collect(),
            individuals,
            hypervolume_history: r
                .hypervolume_history
                .iter()
                .map(|h| (h.generation, h.union))
                .collect(),
            finished_unix_s: unix_now(),
            load_start: None,
            load_end: None,
            workers: 0,
            coordinator: String::new(),
            shared_from: None,
            shrinks,
            evaluation_history: Vec::new(),
            final_stage_from: r
                .hypervolume_history
                .iter()
                .map(|h| h.stage)
                .max()
                .and_then(|last| {
                    r.hypervolume_history
                        .iter()
                        .filter(|h| h.stage == last)
                        .map(|h| h.generation)
                        .min()
                }),
            island_diversity: {
                let mut d = vec![f64::NAN; r.populations.len()];
                for p in &r.populations {
                    if let Some(v) = d.get_mut(p.island as usize) {
                        *v = p.diversity;
                    }
                }
                d
            },
            migration_edges: migration_edges(&r.migrations),
            verification: r
                .verification
                .iter()
                .map(|v| StoredVerification {
                    role: v.role.clone(),
                    x: v.individual
                        .as_ref()
                        .map(|i| i.x.clone())
                        .unwrap_or_default(),
                    f: v.individual
                        .as_ref()
                        .map(|i| i.f.clone())
                        .unwrap_or_default(),
                    nominal_feasible: v.nominal_feasible,
                    quantities: r.verification_quantities.clone(),
                    reflights: v
                        .reflights
                        .iter()
                        .map(|re| StoredReflight {
                            name: re.name.clone(),
                            changes: re.changes.clone(),
                            feasible: re.feasible,
                        })
                        .collect(),
                    max_change: if v.max_change.is_finite() {
                        v.max_change
                    } else {
                        f64::MAX
                    },
                    robust: v.robust,
                    verdict: v.verdict.clone(),
                })
                .collect(),
        }
    }

    /// A copy of this run stored for `job`, another case with the same computation.
    pub fn shared_as(&self, job: &PlannedJob) -> StoredRun {
        let mut r = self.clone();
        r.case = job.case.clone();
        r.spec = job.spec.clone();
        r.spec_hash = job.hash.clone();
        r.shared_from = Some(
            self.shared_from
                .clone()
                .unwrap_or_else(|| self.case.clone()),
        );
        r
    }
}

pub fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// The 1-minute load average (Linux `/proc/loadavg`).
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// `DIR/runs`.
pub fn runs_dir(out: &Path) -> PathBuf {
    out.join("runs")
}

pub fn stored_path(out: &Path, case: &str, seed: u64) -> PathBuf {
    runs_dir(out).join(run_key(case, seed)).join("result.json")
}

/// Reads a stored result (None when absent; an unreadable file is an error).
pub fn read_stored(path: &Path) -> Result<Option<StoredRun>> {
    match std::fs::read_to_string(path) {
        Ok(t) => {
            let r: StoredRun = serde_json::from_str(&t)
                .with_context(|| format!("{}: not a stored result", path.display()))?;
            Ok(Some(r))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| format!("cannot read {}", path.display())),
    }
}

/// Writes a stored result (compact JSON, through a temporary file and a rename).
pub fn write_stored(out: &Path, run: &StoredRun) -> Result<PathBuf> {
    let path = stored_path(out, &run.case, run.seed);
    let dir = path.parent().context("stored path has no parent")?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let tmp = dir.join("result.json.tmp");
    std::fs::write(&tmp, serde_json::to_string(run)? + "\n")
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(path)
}

/// Why a planned job is or is not run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Plan {
    /// A succeeded result with the same spec hash is stored.
    Reuse,
    /// Nothing stored.
    New,
    /// A result is stored for another spec.
    Changed { stored_hash: String },
    /// The stored run did not succeed.
    Retry { state: String },
    /// Not stored for this case, but another case's stored run is the same computation.
    Share { from: String },
    /// A succeeded result of the same spec is stored, computed with an older fitness version
    /// (the objectives or `feasible` meant something else): run again.
    Stale { fitness_version: u32 },
    /// A succeeded continuous-mode result of the same spec is stored, computed with an older
    /// revision of the continuous flight model ([`ascent_shared::propagation::CONTINUOUS_REVISION`]):
    /// run again.
    StaleContinuous { revision: u32 },
}

/// Decides whether `job` must run, from what is stored under `out`.
pub fn plan_for(out: &Path, job: &PlannedJob) -> Result<Plan> {
    Ok(match read_stored(&stored_path(out, &job.case, job.seed))? {
        None => Plan::New,
        Some(r) if spec::spec_hash(&r.spec) != job.hash => Plan::Changed {
            stored_hash: spec::spec_hash(&r.spec),
        },
        Some(r) if !r.succeeded() => Plan::Retry { state: r.state },
        Some(r) if r.fitness_version != ascent_shared::objectives::FITNESS_VERSION => Plan::Stale {
            fitness_version: r.fitness_version,
        },
        Some(r) => match r.stale_continuous_revision() {
            Some(revision) => Plan::StaleContinuous { revision },
            None => Plan::Reuse,
        },
    })
}

impl Plan {
    /// In words, for the dry-run listing.
    pub fn describe(&self) -> String {
        match self {
            Plan::Reuse => "stored, reused".into(),
            Plan::New => "to run (nothing stored)".into(),
            Plan::Changed { stored_hash } => format!(
                "to run (the stored run is of another spec, {})",
                &stored_hash[..stored_hash.len().min(12)]
            ),
            Plan::Retry { state } => format!("to run again (the stored run {state})"),
            Plan::Share { from } => format!("stored from {from}'s run (the same computation)"),
            Plan::Stale { fitness_version } => {
                format!("to run again (stored with fitness version {fitness_version})")
            }
            Plan::StaleContinuous { revision } => {
                format!("to run again (stored with continuous revision {revision})")
            }
        }
    }
}

/// The planned jobs split by [`plan_runs`].
pub struct RunPlan<'a> {
    /// Jobs to run, in planned order.
    pub to_run: Vec<&'a PlannedJob>,
    /// Jobs whose stored run is reused.
    pub reused: usize,
    /// Jobs stored (or to be stored) as a copy of another job's run of the same computation.
    pub shared: usize,
}

/// Decides for every planned job whether it runs ([`plan_for`], then [`find_shared`] among the
/// runs stored under `out`). With `list`, prints one line per job (variant or case, seed,
/// generations and budget, spec hash, decision); with `store_shares`, stores the copies of
/// shared runs.
pub fn plan_runs<'a>(
    out: &Path,
    planned: &'a [PlannedJob],
    list: bool,
    store_shares: bool,
) -> Result<RunPlan<'a>> {
    let mut plan = RunPlan {
        to_run: Vec::new(),
        reused: 0,
        shared: 0,
    };
    let stored = if planned.is_empty() {
        Vec::new()
    } else {
        load_all_stored(out)
    };
    let width = planned
        .iter()
        .map(|j| j.case.len())
        .max()
        .unwrap_or(0)
        .max(14);
    for j in planned {
        let mut p = plan_for(out, j)?;
        if p != Plan::Reuse {
            if let Some(src) = find_shared(&stored, j) {
                p = Plan::Share {
                    from: src.case.clone(),
                };
            }
        }
        if list {
            let budget = match j.spec.stop.max_evaluations {
                0 => String::new(),
                e => format!(", budget {e} evaluations"),
            };
            eprintln!(
                "{:<width$} seed {:>10}: {:>4} generations{budget}, spec {} -> {}",
                j.case,
                j.seed,
                j.spec.stop.generations,
                j.hash,
                p.describe()
            );
        }
        match p {
            Plan::Reuse => plan.reused += 1,
            Plan::Share { from } => {
                if store_shares {
                    store_shared(out, &stored, j)?;
                    eprintln!(
                        "{} seed {}: the same computation as {from}, its run stored as shared",
                        j.case, j.seed
                    );
                }
                plan.shared += 1;
            }
            _ => plan.to_run.push(j),
        }
    }
    Ok(plan)
}

/// A succeeded stored run of another case that is the same computation as `job` (same seed,
/// same [`spec::compute_hash`]), searched in `stored`.
pub fn find_shared<'a>(stored: &'a [StoredRun], job: &PlannedJob) -> Option<&'a StoredRun> {
    stored.iter().find(|r| {
        r.case != job.case
            && r.seed == job.seed
            && r.succeeded()
            && r.is_current()
            && spec::compute_hash(&r.spec) == job.compute_hash
    })
}

/// Stores for `job` the copy of a shared run found in `stored`; returns the case it came from.
pub fn store_shared(out: &Path, stored: &[StoredRun], job: &PlannedJob) -> Result<Option<String>> {
    let Some(src) = find_shared(stored, job) else {
        return Ok(None);
    };
    let copy = src.shared_as(job);
    let from = copy.shared_from.clone();
    write_stored(out, &copy)?;
    Ok(from)
}

/// Every stored result under `DIR/runs` (unreadable ones are reported and skipped).
pub fn load_all_stored(out: &Path) -> Vec<StoredRun> {
    let mut v = Vec::new();
    let Ok(rd) = std::fs::read_dir(runs_dir(out)) else {
        return v;
    };
    let mut dirs: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    dirs.sort();
    for d in dirs {
        match read_stored(&d.join("result.json")) {
            Ok(Some(r)) => v.push(r),
            Ok(None) => {}
            Err(e) => eprintln!("warning: {e:#}"),
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue::THESIS_SEEDS;
    use crate::plan::plan_job;
    use crate::testutil::{catalogue_in, TempDir, ACC_JOB};

    fn stored_for(job: &PlannedJob, state: pb::JobState) -> StoredRun {
        let r = pb::JobResult {
            job_id: "job-1".into(),
            state: state as i32,
            generations: job.spec.stop.generations,
            raw_names: vec!["f1".into(), "x_unused".into(), "f2".into()],
            objectives: vec!["a".into(), "b".into()],
            populations: vec![pb::IslandPopulation {
                island: 0,
                individuals: vec![pb::Individual {
                    x: vec![0.5],
                    f: vec![1.0, f64::NAN],
                    raw: vec![0.25, 9.0, 0.5],
                    feasible: true,
                    island: 0,
                }],
                ..Default::default()
            }],
            ..Default::default()
        };
        StoredRun::from_result(job, &r)
    }

    /// Resume logic: nothing stored -> New; a succeeded result with the same spec hash ->
    /// Reuse; the same case and seed with a changed spec (other generations) -> Changed (run
    /// again); a stored failure -> Retry.
    #[test]
    fn spec_hash_resume_reuses_stored_and_reruns_changed() {
        let t = TempDir::new("resume");
        let cat = catalogue_in(&t.0, &[("CN3.6", "cn.toml", "control-nodes", ACC_JOB)]);
        let out = t.0.join("out");
        let case = cat.case("CN3.6").unwrap();
        let job = plan_job(&cat, case, THESIS_SEEDS[0], false).unwrap();
        assert_eq!(plan_for(&out, &job).unwrap(), Plan::New);
        let stored = stored_for(&job, pb::JobState::Succeeded);
        let path = write_stored(&out, &stored).unwrap();
        assert!(path.ends_with("runs/CN3.6-3176319168/result.json"));
        assert_eq!(plan_for(&out, &job).unwrap(), Plan::Reuse);
        // The same job again gives the same hash: reused.
        let again = plan_job(&cat, case, THESIS_SEEDS[0], false).unwrap();
        assert_eq!(again.hash, job.hash);
        assert_eq!(plan_for(&out, &again).unwrap(), Plan::Reuse);
        // Quick: other generations, other hash, run again.
        let quick = plan_job(&cat, case, THESIS_SEEDS[0], true).unwrap();
        assert_ne!(quick.hash, job.hash);
        assert_eq!(
            plan_for(&out, &quick).unwrap(),
            Plan::Changed {
                stored_hash: job.hash.clone()
            }
        );
        // Another seed: nothing stored.
        let other = plan_job(&cat, case, THESIS_SEEDS[1], false).unwrap();
        assert_eq!(plan_for(&out, &other).unwrap(), Plan::New);
        // A failed run is retried.
        write_stored(&out, &stored_for(&job, pb::JobState::Failed)).unwrap();
        assert_eq!(
            plan_for(&out, &job).unwrap(),
            Plan::Retry {
                state: "failed".into()
            }
        );
        // A run of an older fitness version (the objectives meant something else) is stale:
        // run again; a stored file without the field is version 1.
        let mut old = stored_for(&job, pb::JobState::Succeeded);
        old.fitness_version = 1;
        write_stored(&out, &old).unwrap();
        assert_eq!(
            plan_for(&out, &job).unwrap(),
            Plan::Stale { fitness_version: 1 }
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v.as_object_mut().unwrap().remove("fitness_version");
        std::fs::write(&path, v.to_string()).unwrap();
        assert_eq!(read_stored(&path).unwrap().unwrap().fitness_version, 1);
        // A continuous-mode run records the continuous revision; one of an older revision (or
        // stored before the field existed) is stale, a hold-mode run never is.
        let mut cont = job.clone();
        cont.spec.problem.ascent = Some(
            serde_json::from_str(
                r#"{"phase": "acceleration", "propagation": {"guidance_mode": "continuous"}}"#,
            )
            .unwrap(),
        );
        cont.hash = spec::spec_hash(&cont.spec);
        assert!(flies_continuous(&cont.spec) && !flies_continuous(&job.spec));
        let mut c = stored_for(&cont, pb::JobState::Succeeded);
        write_stored(&out, &c).unwrap();
        assert_eq!(plan_for(&out, &cont).unwrap(), Plan::Reuse);
        c.continuous_revision = None;
        write_stored(&out, &c).unwrap();
        assert_eq!(
            plan_for(&out, &cont).unwrap(),
            Plan::StaleContinuous { revision: 1 }
        );
        c.continuous_revision = Some(ascent_shared::propagation::CONTINUOUS_REVISION);
        assert!(c.is_current());
        // Revision 5 changed only the gamma-* steering: a revision-4 run of another set is
        // current, one of a gamma-* set (or under the adaptive integrator) is stale.
        c.continuous_revision = Some(4);
        assert!(c.is_current(), "alpha-phi, revision 4");
        for (ascent, stale) in [
            (
                r#"{"phase": "acceleration", "parameter_set": "gammadot-law", "propagation": {"guidance_mode": "continuous"}}"#,
                false,
            ),
            (
                r#"{"phase": "acceleration", "parameter_set": "gamma-law", "propagation": {"guidance_mode": "continuous"}}"#,
                true,
            ),
            (
                r#"{"phase": "acceleration", "propagation": {"guidance_mode": "continuous", "integrator": "adaptive"}}"#,
                true,
            ),
        ] {
            c.spec.problem.ascent = Some(serde_json::from_str(ascent).unwrap());
            assert_eq!(
                c.stale_continuous_revision(),
                stale.then_some(4),
                "{ascent}"
            );
        }
        c.spec = cont.spec.clone();
        let mut h = stored_for(&job, pb::JobState::Succeeded);
        h.continuous_revision = None;
        assert!(h.is_current());
        write_stored(&out, &stored).unwrap();
        // The stored form keeps only the KEPT_RAW names present, NaN as null and back.
        let back = read_stored(&path).unwrap().unwrap();
        assert_eq!(back.raw_names, vec!["f1".to_string(), "f2".to_string()]);
        assert_eq!(back.individuals[0].raw, vec![0.25, 0.5]);
        assert!(back.individuals[0].f[1].is_nan());
        assert_eq!(load_all_stored(&out).len(), 1);
    }

    /// Cases whose files hold the same job (CH2, Thr-S1 and CN3.8 all fly `ch2.toml`) have
    /// different spec hashes (the name differs) but one compute hash; a stored run of one is
    /// found for the other at the same seed only, and its copy names where it came from.
    #[test]
    fn cases_with_the_same_computation_share_one_run() {
        let t = TempDir::new("share");
        let other_job = ACC_JOB.replace("population = 100", "population = 104");
        assert_ne!(other_job, ACC_JOB);
        let cat = catalogue_in(
            &t.0,
            &[
                ("CH2", "ch2.toml", "constraint-handling", ACC_JOB),
                ("Thr-S1", "ch2.toml", "control-parameters", ACC_JOB),
                ("CN3.8", "ch2.toml", "control-nodes", ACC_JOB),
                ("CN2.6", "other.toml", "control-nodes", &other_job),
            ],
        );
        let out = t.0.join("out");
        let plan =
            |id: &str, seed: u64| plan_job(&cat, cat.case(id).unwrap(), seed, false).unwrap();
        let ch2 = plan("CH2", THESIS_SEEDS[0]);
        let thr = plan("Thr-S1", THESIS_SEEDS[0]);
        assert_ne!(ch2.hash, thr.hash);
        assert_eq!(ch2.compute_hash, thr.compute_hash);
        assert_ne!(
            plan("CN2.6", THESIS_SEEDS[0]).compute_hash,
            ch2.compute_hash
        );

        let mut src = stored_for(&ch2, pb::JobState::Succeeded);
        src.wall_time_s = 12.5;
        write_stored(&out, &src).unwrap();
        let stored = load_all_stored(&out);
        // Not the case itself, not another seed, not another computation.
        assert!(find_shared(&stored, &ch2).is_none());
        assert!(find_shared(&stored, &plan("Thr-S1", THESIS_SEEDS[1])).is_none());
        assert!(find_shared(&stored, &plan("CN2.6", THESIS_SEEDS[0])).is_none());
        assert_eq!(find_shared(&stored, &thr).unwrap().case, "CH2");

        assert_eq!(
            store_shared(&out, &stored, &thr).unwrap().as_deref(),
            Some("CH2")
        );
        let copy = read_stored(&stored_path(&out, "Thr-S1", THESIS_SEEDS[0]))
            .unwrap()
            .unwrap();
        assert_eq!(copy.case, "Thr-S1");
        assert_eq!(copy.spec_hash, thr.hash);
        assert_eq!(copy.spec.name, thr.spec.name);
        assert_eq!(copy.shared_from.as_deref(), Some("CH2"));
        assert_eq!(copy.wall_time_s, 12.5);
        assert_eq!(copy.individuals.len(), src.individuals.len());
        // Now reused as is; a copy of a copy names the case that ran it.
        assert_eq!(plan_for(&out, &thr).unwrap(), Plan::Reuse);
        let cn38 = plan("CN3.8", THESIS_SEEDS[0]);
        assert_eq!(copy.shared_as(&cn38).shared_from.as_deref(), Some("CH2"));
        // A failed run is not shared.
        let failed = vec![stored_for(&ch2, pb::JobState::Failed)];
        assert!(find_shared(&failed, &thr).is_none());
    }

    /// A local run is on a busy machine when its load at start or end exceeds workers + 0.5
    /// (the loads of the stored CH4 run, 1.73 / 3.64, were taken while a build ran).
    #[test]
    fn busy_machine_from_the_stored_loads() {
        let t = TempDir::new("busy");
        let cat = catalogue_in(&t.0, &[("CN3.6", "cn.toml", "control-nodes", ACC_JOB)]);
        let job = plan_job(&cat, cat.case("CN3.6").unwrap(), 1, false).unwrap();
        let mut r = stored_for(&job, pb::JobState::Succeeded);
        r.coordinator = "local".into();
        r.workers = 2;
        r.load_start = Some(1.83);
        r.load_end = Some(2.17);
        assert!(!r.shared_machine());
        r.load_end = Some(3.64);
        assert!(r.shared_machine());
        r.load_start = None;
        assert!(r.shared_machine());
        r.load_end = None;
        assert!(
            !r.shared_machine(),
            "no load recorded: not known to be busy"
        );
        r.load_start = Some(4.2);
        r.coordinator = "http://cluster:50051".into();
        assert!(
            !r.shared_machine(),
            "the local load says nothing of remote workers"
        );
    }

    /// The evaluations of each generation's sample: the first event of a generation that
    /// carried metrics, in generation order; per-edge migration totals.
    #[test]
    fn evaluation_history_and_migration_edges() {
        assert_eq!(
            evaluation_history(&[(0, 40), (1, 80), (1, 95), (3, 160), (2, 120)]),
            vec![(0, 40), (1, 80), (2, 120), (3, 160)]
        );
        let rec = |source, destination, count, accepted| pb::MigrationRecord {
            generation: 5,
            source,
            destination,
            count,
            accepted,
        };
        let e = migration_edges(&[rec(1, 0, 2, 1), rec(0, 1, 2, 2), rec(1, 0, 2, 0)]);
        assert_eq!(e.len(), 2);
        assert_eq!(
            (e[0].source, e[0].migrations, e[0].offered, e[0].accepted),
            (0, 1, 2, 2)
        );
        assert_eq!(
            (e[1].source, e[1].migrations, e[1].offered, e[1].accepted),
            (1, 2, 4, 1)
        );
    }
}
