//! `ascent reproduce`: runs the thesis's experiments of the job catalogue
//! (`examples/jobs/thesis/catalogue.toml`) on a coordinator and writes `DIR/REPORT.md`.
//!
//! * Selection: `--set NAME` (a catalogue set), `--all` (set `standard`), `--quick` (set `quick`
//!   with each case's `quick_generations` and one seed unless `--seeds`), `--case ID` (repeatable).
//! * Jobs go to `--coordinator URL` / `ASCENT_COORDINATOR`, or else to a local coordinator with two
//!   workers started like `ascent demo` and stopped afterwards. One job runs at a time, so the
//!   wall time of a job is the wall time of that job alone on the workers.
//! * Resumable: every ended job is stored as `DIR/runs/<case>-<seed>/result.json` with the hash of
//!   the submitted spec ([`spec::spec_hash`], the workspace's one spec hash: SHA-256 of the
//!   canonical JSON). A rerun skips jobs whose stored result succeeded with the same hash; a
//!   changed spec (catalogue edit, other generations) is run again. Runs stored before it was
//!   the one hash carry an FNV-1a string in their `spec_hash` field; [`plan_for`] compares
//!   hashes recomputed from the stored spec, so they still count as their job's.
//! * Shared runs: cases that submit the same computation (the same spec but for its `name`,
//!   [`spec::compute_hash`], e.g. CH2, Thr-S1 and CN3.8 all fly `ch2.toml`) are run once per seed; the
//!   others store a copy marked `shared_from` with the case that ran it.
//! * The report ([`crate::report`]) is regenerated from whatever is stored, after every run and
//!   with `--report-only`.
//!
//! Must never: delete a stored result other than by replacing it with a newer run of the same
//! case and seed, or leave a started coordinator or worker running when it returns.

use crate::local::LocalCluster;
use anyhow::{anyhow, bail, Context, Result};
use ascent_coordinator::rundir::state_name;
use ascent_coordinator::spec::{self, JobSpec};
use ascent_net::AuthChannel as Channel;
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The thesis's three seeds (section 7.1).
pub const THESIS_SEEDS: [u64; 3] = [3176319168, 3747925739, 1501949093];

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

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Catalogue set to run (see `sets` in catalogue.toml).
    #[arg(long, conflicts_with_all = ["all", "quick"])]
    set: Option<String>,
    /// Run the set `standard` (the thesis's experiments at their settings).
    #[arg(long, conflicts_with = "quick")]
    all: bool,
    /// Run the set `quick`: each case's `quick_generations`, one seed unless --seeds.
    #[arg(long)]
    quick: bool,
    /// Only these case ids (repeatable; within the chosen set, or any case without a set).
    #[arg(long = "case", value_name = "ID")]
    cases: Vec<String>,
    /// Seeds, space or comma separated (default: the thesis's three; --quick: the first).
    #[arg(long)]
    seeds: Option<String>,
    /// Coordinator URL; without it a local coordinator and two workers are started.
    #[arg(long, env = "ASCENT_COORDINATOR")]
    coordinator: Option<String>,
    /// With --coordinator: the client token (--token-file, or ASCENT_TOKEN, or
    /// ASCENT_CLIENT_TOKEN) and TLS (--tls-ca for an https:// coordinator, --tls-cert and
    /// --tls-key for mutual TLS), as for `ascent submit`. The local coordinator started without
    /// --coordinator runs on loopback without tokens or TLS.
    #[command(flatten)]
    auth: crate::service::ClientAuth,
    /// Output directory: runs/ (stored results), figures/, REPORT.md.
    #[arg(long)]
    out: PathBuf,
    /// Catalogue file (default: examples/jobs/thesis/catalogue.toml of the current directory or
    /// of the source tree).
    #[arg(long)]
    catalogue: Option<PathBuf>,
    /// Do not run anything: write the report from the stored results.
    #[arg(long)]
    report_only: bool,
    /// List the selected jobs and whether a stored result is reused, then stop.
    #[arg(long)]
    dry_run: bool,
    /// Threads of each local worker.
    #[arg(long, default_value_t = 1)]
    worker_threads: usize,
    /// Stop after this many jobs were run in this invocation (the rest stays for a rerun).
    #[arg(long)]
    max_jobs: Option<usize>,
}

// ---------------------------------------------------------------------------------------------
// Catalogue
// ---------------------------------------------------------------------------------------------

/// One case of the catalogue (`[[case]]`).
#[derive(Debug, Clone, Deserialize, Serialize)]
pub struct Case {
    pub id: String,
    pub file: String,
    #[serde(default)]
    pub sets: Vec<String>,
    #[serde(default)]
    pub group: String,
    #[serde(default)]
    pub source: String,
    #[serde(default)]
    pub thesis_cpu_time_h: Option<f64>,
    #[serde(default)]
    pub quick_generations: Option<u32>,
    /// The thesis's numbers for the case (keys in examples/jobs/thesis/README.md).
    #[serde(default)]
    pub thesis: toml::Table,
    /// Anything else the catalogue says about the case.
    #[serde(flatten)]
    pub extra: toml::Table,
}

/// The catalogue: global thesis figures and the cases.
#[derive(Debug, Clone)]
pub struct Catalogue {
    pub path: PathBuf,
    pub dir: PathBuf,
    pub thesis: toml::Table,
    pub cases: Vec<Case>,
}

#[derive(Debug, Deserialize)]
struct CatalogueFile {
    #[serde(default)]
    thesis: toml::Table,
    #[serde(default)]
    case: Vec<Case>,
}

impl Catalogue {
    /// Parses a catalogue; job files are relative to its directory.
    pub fn parse(text: &str, path: &Path) -> Result<Catalogue> {
        let f: CatalogueFile =
            toml::from_str(text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let mut seen = std::collections::BTreeSet::new();
        for c in &f.case {
            if !seen.insert(c.id.clone()) {
                bail!("{}: case id `{}` appears twice", path.display(), c.id);
            }
        }
        Ok(Catalogue {
            path: path.to_path_buf(),
            dir: path
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(".")),
            thesis: f.thesis,
            cases: f.case,
        })
    }

    pub fn load(path: &Path) -> Result<Catalogue> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the catalogue {}", path.display()))?;
        Self::parse(&text, path)
    }

    pub fn case(&self, id: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.id == id)
    }

    /// A number of `[thesis]`.
    pub fn thesis_f64(&self, key: &str) -> Option<f64> {
        toml_f64(self.thesis.get(key)?)
    }

    /// A string of `[thesis]`.
    pub fn thesis_str(&self, key: &str) -> Option<String> {
        self.thesis
            .get(key)
            .and_then(|v| v.as_str())
            .map(str::to_string)
    }
}

/// A TOML number as f64 (integers too).
pub fn toml_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The catalogue file: the flag, else `examples/jobs/thesis/catalogue.toml` under the current
/// directory, else under the source tree this binary was built from.
pub fn find_catalogue(flag: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = flag {
        return Ok(p.to_path_buf());
    }
    let rel = Path::new("examples/jobs/thesis/catalogue.toml");
    if rel.is_file() {
        return Ok(rel.to_path_buf());
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel);
    if src.is_file() {
        return Ok(src);
    }
    bail!(
        "no catalogue at {} or {} (give --catalogue FILE)",
        rel.display(),
        src.display()
    )
}

// ---------------------------------------------------------------------------------------------
// Selection and job specs
// ---------------------------------------------------------------------------------------------

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Set name (`standard`, `quick`, ...), None = every case named with `--case`.
    pub set: Option<String>,
    pub quick: bool,
    pub seeds: Vec<u64>,
    pub cases: Vec<String>,
}

/// One job to run: a case at one seed.
#[derive(Debug, Clone)]
pub struct PlannedJob {
    pub case: String,
    pub seed: u64,
    pub spec: JobSpec,
    pub hash: String,
    /// [`spec::compute_hash`] of the spec: equal for cases that run the same computation.
    pub compute_hash: String,
}

pub fn run_key(case: &str, seed: u64) -> String {
    let safe: String = case
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{safe}-{seed}")
}

/// Parses `"S1 S2 S3"` or `"S1,S2"`.
pub fn parse_seeds(s: &str) -> Result<Vec<u64>> {
    let seeds: Vec<u64> = s
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<u64>()
                .map_err(|e| anyhow!("--seeds: `{t}` is not a seed: {e}"))
        })
        .collect::<Result<_>>()?;
    if seeds.is_empty() {
        bail!("--seeds: no seed given");
    }
    Ok(seeds)
}

impl Selection {
    pub fn from_args(a: &ReproduceArgs) -> Result<Selection> {
        let set = if a.quick {
            Some("quick".to_string())
        } else if a.all {
            Some("standard".to_string())
        } else if let Some(s) = &a.set {
            Some(s.clone())
        } else if a.cases.is_empty() {
            bail!("choose what to run: --set NAME, --all, --quick or --case ID");
        } else {
            None
        };
        let seeds = match &a.seeds {
            Some(s) => parse_seeds(s)?,
            None if a.quick => vec![THESIS_SEEDS[0]],
            None => THESIS_SEEDS.to_vec(),
        };
        Ok(Selection {
            set,
            quick: a.quick,
            seeds,
            cases: a.cases.clone(),
        })
    }

    /// The selected cases, in catalogue order.
    pub fn cases<'a>(&self, cat: &'a Catalogue) -> Result<Vec<&'a Case>> {
        for id in &self.cases {
            if cat.case(id).is_none() {
                bail!("--case {id}: no such case in {}", cat.path.display());
            }
        }
        let v: Vec<&Case> = cat
            .cases
            .iter()
            .filter(|c| self.set.as_ref().is_none_or(|s| c.sets.contains(s)))
            .filter(|c| self.cases.is_empty() || self.cases.contains(&c.id))
            .collect();
        if v.is_empty() {
            bail!(
                "no case of {} is in the selection (set {:?}, cases {:?})",
                cat.path.display(),
                self.set,
                self.cases
            );
        }
        Ok(v)
    }
}

/// Scales the generation counts of a job to `generations`: `stop.generations` and every
/// stage's `start_generation` proportionally (rounded, kept strictly increasing and below the
/// new total), so that a staged case keeps its shape in a quick run.
pub fn scale_generations(job: &mut JobSpec, generations: u32) {
    let old = job.stop.generations.max(1);
    job.stop.generations = generations;
    let mut last: Option<u32> = None;
    for st in &mut job.stages {
        let g = st.start_generation;
        if g == 0 {
            last = Some(0);
            continue;
        }
        let scaled = ((f64::from(g) * f64::from(generations) / f64::from(old)).round() as u32)
            .max(last.map_or(0, |l| l + 1))
            .min(generations.saturating_sub(1));
        st.start_generation = scaled;
        last = Some(scaled);
    }
}

/// Builds the job of `case` at `seed`.
pub fn plan_job(cat: &Catalogue, case: &Case, seed: u64, quick: bool) -> Result<PlannedJob> {
    let path = cat.dir.join(&case.file);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("case {}: cannot read {}", case.id, path.display()))?;
    let mut job =
        spec::from_toml(&text).map_err(|e| anyhow!("case {}: {}: {e}", case.id, path.display()))?;
    job.seed = seed;
    job.name = format!("{}-{}", case.id, seed);
    if quick {
        if let Some(g) = case.quick_generations {
            scale_generations(&mut job, g);
        }
    }
    job.validate()
        .map_err(|e| anyhow!("case {}: {}: {e}", case.id, path.display()))?;
    let hash = spec::spec_hash(&job);
    let compute_hash = spec::compute_hash(&job);
    Ok(PlannedJob {
        case: case.id.clone(),
        seed,
        spec: job,
        hash,
        compute_hash,
    })
}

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

/// A bounds shrink of a stored run (`JobResult.shrinks`, thesis approach 4): the centre the
/// stage started from, with its [`KEPT_RAW`] components (named by [`StoredRun::raw_names`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredShrink {
    pub stage: u32,
    pub generation: u32,
    pub island: u32,
    pub feasible: bool,
    #[serde(with = "nanvec")]
    pub raw: Vec<f64>,
    pub x: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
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
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shrinks: Vec<StoredShrink>,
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
            .map(|h| StoredShrink {
                stage: h.stage,
                generation: h.generation,
                island: h.island,
                feasible: h.feasible,
                raw: kept(&h.raw),
                x: h.x.clone(),
                lower: h.lower.clone(),
                upper: h.upper.clone(),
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

// ---------------------------------------------------------------------------------------------
// Coordinator and workers
// ---------------------------------------------------------------------------------------------

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")
}

fn status_err(s: tonic::Status) -> anyhow::Error {
    anyhow!("{:?}: {}", s.code(), s.message())
}

/// Waits until the coordinator lists `n` healthy workers (or 20 s pass).
async fn wait_workers(c: &mut CoordinatorClient<Channel>, n: usize) -> usize {
    let t0 = Instant::now();
    loop {
        let k = c
            .list_workers(pb::ListWorkersRequest {})
            .await
            .map(|r| r.into_inner().workers.iter().filter(|w| w.healthy).count())
            .unwrap_or(0);
        if k >= n || t0.elapsed() > Duration::from_secs(20) {
            return k;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

// ---------------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------------

/// Live progress over all jobs: bars on a terminal, a plain line per tenth of a job otherwise.
struct RunProgress {
    multi: Option<MultiProgress>,
    overall: Option<ProgressBar>,
    job: Option<ProgressBar>,
    total_jobs: usize,
    last_tenth: u64,
}

impl RunProgress {
    fn new(total_jobs: usize) -> RunProgress {
        let bars = std::io::stderr().is_terminal();
        let multi = bars.then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()));
        let overall = multi.as_ref().map(|m| {
            let b = m.add(ProgressBar::new(total_jobs as u64));
            b.set_style(
                ProgressStyle::with_template(
                    "jobs [{bar:30}] {pos}/{len} elapsed {elapsed} ETA {eta} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b
        });
        RunProgress {
            multi,
            overall,
            job: None,
            total_jobs,
            last_tenth: 0,
        }
    }

    fn start_job(&mut self, k: usize, job: &PlannedJob) {
        self.last_tenth = 0;
        let (total, unit) = progress_total(&job.spec);
        if let Some(m) = &self.multi {
            let b = m.add(ProgressBar::new(total));
            b.set_style(
                ProgressStyle::with_template(&format!(
                    "{{prefix}} [{{bar:30}}] {unit} {{pos}}/{{len}} {{msg}}"
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b.set_prefix(format!("{} seed {}", job.case, job.seed));
            self.job = Some(b);
        } else {
            eprintln!(
                "[{}/{}] {} seed {}: {} {}, submitting",
                k + 1,
                self.total_jobs,
                job.case,
                job.seed,
                total,
                if unit == "gen" {
                    "generations"
                } else {
                    "evaluations (budget)"
                }
            );
        }
    }

    fn event(&mut self, job: &PlannedJob, e: &pb::ProgressEvent) {
        let (total, unit) = progress_total(&job.spec);
        let gens = total.max(1);
        let pos = if unit == "gen" {
            u64::from(e.generation)
        } else {
            e.evaluations.min(total)
        };
        if let Some(b) = &self.job {
            b.set_position(pos);
            b.set_message(format!(
                "{:.0} eval/s, feasible {}, best {}, {:.0} s",
                e.evaluations_per_second,
                e.feasible,
                crate::progress::fmt_vec(&e.best),
                e.wall_time_s
            ));
        } else {
            let tenth = pos * 10 / gens;
            if tenth > self.last_tenth {
                self.last_tenth = tenth;
                eprintln!(
                    "  {} seed {}: {unit} {}/{} ({:.0} eval/s, feasible {}, best {}, {:.0} s)",
                    job.case,
                    job.seed,
                    pos,
                    gens,
                    e.evaluations_per_second,
                    e.feasible,
                    crate::progress::fmt_vec(&e.best),
                    e.wall_time_s
                );
            }
        }
    }

    fn end_job(&mut self, line: String) {
        if let Some(b) = self.job.take() {
            b.finish_and_clear();
        }
        match (&self.multi, &self.overall) {
            (Some(m), Some(o)) => {
                let _ = m.println(&line);
                o.inc(1);
            }
            _ => eprintln!("{line}"),
        }
    }

    fn finish(&mut self) {
        if let Some(o) = &self.overall {
            o.abandon();
        }
    }
}

/// What a job's progress counts: its evaluation budget (`stop.max_evaluations`, unit `eval`)
/// when it has one, else its generations (unit `gen`).
fn progress_total(spec: &JobSpec) -> (u64, &'static str) {
    if spec.stop.max_evaluations > 0 {
        (spec.stop.max_evaluations, "eval")
    } else {
        (u64::from(spec.stop.generations), "gen")
    }
}

/// Submits one job, follows it and returns its result and the (generation, evaluations) of
/// its events that carried island metrics.
async fn run_one(
    c: &mut CoordinatorClient<Channel>,
    job: &PlannedJob,
    progress: &mut RunProgress,
) -> Result<(pb::JobResult, Vec<(u32, u64)>)> {
    let id = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(&job.spec)),
            ..Default::default()
        })
        .await
        .map_err(status_err)?
        .into_inner()
        .job_id;
    let mut stream = c
        .watch_job(pb::JobId { job_id: id.clone() })
        .await
        .map_err(status_err)?
        .into_inner();
    let stop = crate::local::interrupted();
    tokio::pin!(stop);
    let mut evaluations = Vec::new();
    loop {
        tokio::select! {
            m = stream.message() => {
                match m.map_err(status_err)? {
                    Some(ev) => {
                        if !ev.islands.is_empty() {
                            evaluations.push((ev.generation, ev.evaluations));
                        }
                        progress.event(job, &ev)
                    }
                    None => break,
                }
            }
            sig = &mut stop => {
                let _ = c.cancel_job(pb::JobId { job_id: id.clone() }).await;
                bail!("interrupted by {sig}: job {id} ({} seed {}) cancelled; stored results are kept", job.case, job.seed);
            }
        }
    }
    loop {
        match c.get_result(pb::JobId { job_id: id.clone() }).await {
            Ok(r) => return Ok((r.into_inner(), evaluation_history(&evaluations))),
            Err(s) if s.code() == tonic::Code::FailedPrecondition => {
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(s) => return Err(status_err(s)),
        }
    }
}

/// Runs the jobs that need running, storing each result as it ends. Returns the number run.
/// Without `coordinator`, starts a local coordinator and two workers (`who` labels its
/// lines) and stops them before returning.
pub fn run_jobs(
    who: &str,
    out: &Path,
    jobs: &[&PlannedJob],
    coordinator: Option<&str>,
    auth: &crate::service::ClientAuth,
    worker_threads: usize,
) -> Result<usize> {
    if jobs.is_empty() {
        return Ok(0);
    }
    let (token, tls) = match coordinator {
        Some(_) => match auth.load()? {
            (None, tls) => (
                ascent_net::auth::load_token(None, "ASCENT_CLIENT_TOKEN")?,
                tls,
            ),
            loaded => loaded,
        },
        None => (None, None),
    };
    let local = match coordinator {
        Some(_) => None,
        None => Some(LocalCluster::start(who, None, 2, worker_threads)?),
    };
    let url = coordinator
        .map(str::to_string)
        .or_else(|| local.as_ref().map(|l| l.url.clone()))
        .context("no coordinator")?;
    let label = if local.is_some() {
        "local".to_string()
    } else {
        url.clone()
    };
    let rt = runtime()?;
    let result = rt.block_on(async {
        let mut c = crate::service::connect_with(&url, token, tls).await?;
        let n_workers = wait_workers(&mut c, if local.is_some() { 2 } else { 1 }).await;
        if n_workers == 0 {
            bail!("the coordinator at {url} has no healthy worker");
        }
        let mut progress = RunProgress::new(jobs.len());
        let mut done = 0;
        let mut failed = Vec::new();
        // The runs of this invocation, for cases that share their computation.
        let mut ran: Vec<StoredRun> = Vec::new();
        for (k, job) in jobs.iter().enumerate() {
            // Another invocation on the same DIR may have stored it meanwhile.
            if plan_for(out, job)? == Plan::Reuse {
                progress.end_job(format!(
                    "[{}/{}] {} seed {}: stored meanwhile, reused",
                    k + 1,
                    jobs.len(),
                    job.case,
                    job.seed
                ));
                continue;
            }
            if let Some(from) = store_shared(out, &ran, job)? {
                progress.end_job(format!(
                    "[{}/{}] {} seed {}: the same computation as {from}, its run stored as shared",
                    k + 1,
                    jobs.len(),
                    job.case,
                    job.seed
                ));
                continue;
            }
            progress.start_job(k, job);
            let load_start = load_average();
            let (r, evaluations) = match run_one(&mut c, job, &mut progress).await {
                Ok(r) => r,
                Err(e) => {
                    progress.finish();
                    return Err(e);
                }
            };
            let mut stored = StoredRun::from_result(job, &r);
            stored.evaluation_history = evaluations;
            stored.load_start = load_start;
            stored.load_end = load_average();
            stored.workers = c
                .list_workers(pb::ListWorkersRequest {})
                .await
                .map(|w| w.into_inner().workers.len())
                .unwrap_or(n_workers);
            stored.coordinator = label.clone();
            let path = write_stored(out, &stored)?;
            if !stored.succeeded() {
                failed.push(format!("{} seed {}: {}", job.case, job.seed, stored.state));
            }
            progress.end_job(format!(
                "[{}/{}] {} seed {}: {} in {:.1} s, {} evaluations -> {}",
                k + 1,
                jobs.len(),
                job.case,
                job.seed,
                stored.state,
                stored.wall_time_s,
                stored.evaluations,
                path.display()
            ));
            done += 1;
            ran.push(stored);
        }
        progress.finish();
        if !failed.is_empty() {
            eprintln!(
                "warning: {} jobs did not succeed: {}",
                failed.len(),
                failed.join("; ")
            );
        }
        Ok(done)
    });
    drop(local);
    result
}

pub fn run_reproduce(a: ReproduceArgs) -> Result<()> {
    let t0 = Instant::now();
    let cat_path = find_catalogue(a.catalogue.as_deref())?;
    let cat = Catalogue::load(&cat_path)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let sel = if a.report_only && a.set.is_none() && !a.all && !a.quick && a.cases.is_empty() {
        None
    } else {
        Some(Selection::from_args(&a)?)
    };
    let mut planned = Vec::new();
    if let Some(sel) = &sel {
        for case in sel.cases(&cat)? {
            for &seed in &sel.seeds {
                planned.push(plan_job(&cat, case, seed, sel.quick)?);
            }
        }
    }
    let RunPlan {
        mut to_run,
        reused,
        shared,
    } = plan_runs(&a.out, &planned, a.dry_run, !a.dry_run && !a.report_only)?;
    if let Some(m) = a.max_jobs {
        // Count computations: a case sharing an earlier one's computation costs nothing.
        let mut seen: Vec<(u64, &str)> = Vec::new();
        to_run.retain(|j| {
            let key = (j.seed, j.compute_hash.as_str());
            if seen.contains(&key) {
                return seen.len() <= m;
            }
            seen.push(key);
            seen.len() <= m
        });
    }
    if a.dry_run {
        eprintln!(
            "{} jobs selected: {} stored and reused, {} shared with another case's run, {} to run",
            planned.len(),
            reused,
            shared,
            to_run.len()
        );
        return Ok(());
    }
    let mut run_err = None;
    let mut ran = 0;
    if !a.report_only {
        eprintln!(
            "reproduce: {} jobs selected, {} reused from {}, {} shared with another case's run, {} to run",
            planned.len(),
            reused,
            runs_dir(&a.out).display(),
            shared,
            to_run.len()
        );
        match run_jobs(
            "reproduce",
            &a.out,
            &to_run,
            a.coordinator.as_deref(),
            &a.auth,
            a.worker_threads,
        ) {
            Ok(n) => ran = n,
            Err(e) => run_err = Some(e),
        }
    }
    let meta = crate::report::ReportMeta {
        command: std::iter::once("ascent".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
        selection: sel.clone(),
        planned: planned
            .iter()
            .map(|j| (j.case.clone(), j.seed, j.hash.clone()))
            .collect(),
        ran_now: ran,
        session_wall_s: t0.elapsed().as_secs_f64(),
    };
    let report = crate::report::write_report(&a.out, &cat, &meta)?;
    eprintln!("report written to {}", report.display());
    if let Some(e) = run_err {
        return Err(e);
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A temporary directory removed on drop.
    pub(crate) struct TempDir(pub PathBuf);

    impl TempDir {
        pub(crate) fn new(tag: &str) -> TempDir {
            let p = std::env::temp_dir().join(format!(
                "ascent-repro-test-{tag}-{}-{}",
                std::process::id(),
                unix_now()
            ));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    pub(crate) const ACC_JOB: &str = r#"
name = "t"
seed = 1
[problem.ascent]
phase = "acceleration"
parameter_set = "alpha-phi"
nodes = 6
[[archipelago.islands]]
algorithm = "moead"
population = 100
[[stages]]
start_generation = 0
objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf"]
[[stages]]
start_generation = 301
objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_gamma"]
[stop]
generations = 500
"#;

    pub(crate) fn catalogue_in(dir: &Path, cases: &[(&str, &str, &str, &str)]) -> Catalogue {
        // (id, file name, group, job text)
        let mut text = String::from("[thesis]\ncpu_hours_per_run = 25.0\n");
        for (id, file, group, job) in cases {
            std::fs::write(dir.join(file), job).unwrap();
            text.push_str(&format!(
                "[[case]]\nid = \"{id}\"\nfile = \"{file}\"\nsets = [\"standard\", \"quick\"]\n\
                 group = \"{group}\"\nsource = \"test\"\nquick_generations = 60\n"
            ));
        }
        let p = dir.join("catalogue.toml");
        std::fs::write(&p, &text).unwrap();
        Catalogue::load(&p).unwrap()
    }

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

    /// The hash ignores key order of free-form tables and changes with any field.
    #[test]
    fn spec_hash_is_canonical() {
        let a = spec::from_toml(ACC_JOB).unwrap();
        let reordered = ACC_JOB.replace(
            "phase = \"acceleration\"\nparameter_set = \"alpha-phi\"",
            "parameter_set = \"alpha-phi\"\nphase = \"acceleration\"",
        );
        assert_ne!(reordered, ACC_JOB);
        let b = spec::from_toml(&reordered).unwrap();
        assert_eq!(spec::spec_hash(&a), spec::spec_hash(&b));
        let mut c = a.clone();
        c.seed += 1;
        assert_ne!(spec::spec_hash(&a), spec::spec_hash(&c));
        let h = spec::spec_hash(&a);
        assert!(
            h.len() == 64 && h.bytes().all(|b| b.is_ascii_hexdigit()),
            "{h}"
        );
    }

    /// CH6-like stages (0, 301 of 500) scaled to 60 generations start at 0 and 36.
    #[test]
    fn quick_scaling_keeps_stage_shape() {
        let mut j = spec::from_toml(ACC_JOB).unwrap();
        scale_generations(&mut j, 60);
        assert_eq!(j.stop.generations, 60);
        assert_eq!(j.stages[0].start_generation, 0);
        assert_eq!(j.stages[1].start_generation, 36);
        j.validate().unwrap();
        let mut j = spec::from_toml(ACC_JOB).unwrap();
        scale_generations(&mut j, 2);
        assert_eq!(j.stages[1].start_generation, 1);
    }

    #[test]
    fn seeds_and_selection() {
        assert_eq!(parse_seeds("1 2,3").unwrap(), vec![1, 2, 3]);
        assert!(parse_seeds("").is_err());
        assert!(parse_seeds("x").is_err());
        let t = TempDir::new("sel");
        let cat = catalogue_in(
            &t.0,
            &[("A", "a.toml", "g", ACC_JOB), ("B", "b.toml", "g", ACC_JOB)],
        );
        let sel = Selection {
            set: Some("quick".into()),
            quick: true,
            seeds: vec![1],
            cases: vec!["B".into()],
        };
        let c = sel.cases(&cat).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].id, "B");
        let bad = Selection {
            cases: vec!["Z".into()],
            ..sel
        };
        assert!(bad.cases(&cat).is_err());
        assert_eq!(run_key("CN3.6/x y", 7), "CN3.6_x_y-7");
    }
}
