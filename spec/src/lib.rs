//! # ascent-spec
//!
//! The Rust-side job specification (issue #26's `spec/` crate; the coordinator re-exports it as
//! `ascent_coordinator::spec`, and the job limits as `ascent_coordinator::limits`): the TOML job-file format (docs/jobs.md), the run directory's
//! `spec.json`, and the target of `TryFrom<pb::JobSpec>`. One validation function,
//! [`JobSpec::validate`], turns a spec into a [`ValidJob`] or a [`SpecError`] naming the field
//! (e.g. `archipelago.islands[0].population: must be >= 8, got 2`). Pure: no I/O.

pub mod limits;

use ascent_moo::algo::{self, AlgorithmSpec};
use ascent_moo::algo::{MigrationRate, ReplacementPolicy, SelectionPolicy};
pub use ascent_moo::archipelago::{island_seed, Shrink, ShrinkMode, Topology};
use ascent_moo::archipelago::{
    topology_edges, ArchConfig, Edge, IslandPlan, MigrantHandling, MigrationConfig, MigrationType,
    Stage,
};
use ascent_moo::refine::{self as refine, RefineAlgorithm, RefineConfig};
use ascent_moo::Plan;
use ascent_problems::spec::narrow;
use ascent_problems::{self as problem, ProblemInfo};
use ascent_proto::pb;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The problem part of a job spec and the error type of every spec check live in
/// `ascent-problems` (shared with the worker).
pub use ascent_problems::{AscentSpec, BenchmarkSpec, ProblemSpec, SpecError};

/// Smallest island population accepted (the algorithms may ask for more).
pub const MIN_POPULATION: u32 = 8;

fn err(field: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError {
        field: field.into(),
        message: message.into(),
    }
}

/// Serde form of a job seed: an integer up to 2^63 - 1 (what TOML can hold), a decimal string
/// above it (`seed = "9223372036854775809"`); either is read. Seeds that fit keep the integer
/// form, so their spec files and spec hashes are unchanged.
pub mod seed_repr {
    use serde::{de, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        if *seed <= i64::MAX as u64 {
            s.serialize_u64(*seed)
        } else {
            s.serialize_str(&seed.to_string())
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        struct V;
        impl de::Visitor<'_> for V {
            type Value = u64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a seed: an integer in [0, 2^64) or a decimal string of one")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
                Ok(v)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
                u64::try_from(v).map_err(|_| E::custom(format!("seed {v} is negative")))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
                v.trim()
                    .parse::<u64>()
                    .map_err(|_| E::custom(format!("seed \"{v}\" is not an integer in [0, 2^64)")))
            }
        }
        d.deserialize_any(V)
    }
}

/// A whole job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobSpec {
    /// Free-form name (shown by `ascent list`).
    #[serde(default)]
    pub name: String,
    /// Seed of every random choice of the job; island seeds derive from it. Any u64: TOML
    /// integers stop at 2^63 - 1, so a larger seed is written (and may be given) as a decimal
    /// string ([`seed_repr`]).
    #[serde(default, with = "seed_repr")]
    pub seed: u64,
    /// Hypervolume reference point for the final stage's objectives; empty = automatic.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reference_point: Vec<f64>,
    pub problem: ProblemSpec,
    pub archipelago: ArchipelagoSpec,
    /// Objective stages; empty = one stage with the problem's default objectives.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<StageSpec>,
    pub stop: StopSpec,
    /// What happens to a quarantined decision vector: `worst` (default: worst fitness, reason
    /// recorded in the result) or `fail` (the job fails).
    #[serde(
        default = "default_on_poison",
        skip_serializing_if = "is_default_on_poison"
    )]
    pub on_poison: String,
    /// Optional local refinement after the global stages (`[refine]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine: Option<RefineSpec>,
}

/// The `[refine]` section: a local search from the best members of the final front, after the
/// last generation, its polls evaluated by the workers (docs/jobs.md, "[refine]"). A section
/// of its own rather than a `[[stages]]` kind: stages are generation ranges of the islands
/// (objectives, migration, bounds shrinks) and every one of them runs the islands, while the
/// refinement runs once, after every stage, with no island, on points chosen from the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineSpec {
    /// `rotating-search` (default) or `pattern-search`.
    #[serde(default = "default_refine_algorithm")]
    pub algorithm: String,
    /// Evaluation budget of the refinement (> 0).
    pub evaluations: u64,
    /// Best front members to refine, each an independent search (>= 1).
    #[serde(default = "default_starts")]
    pub starts: u32,
    /// What is minimised: an index into the final stage's objectives (`objective = 0`, kept
    /// as its decimal string), or an expression over the raw components (`"f"`, `"c_pl"`).
    #[serde(deserialize_with = "index_or_expr::deserialize")]
    pub objective: String,
    /// What must be <= 0 (met at 0), in the same two forms; empty = unconstrained.
    #[serde(
        default,
        skip_serializing_if = "String::is_empty",
        deserialize_with = "index_or_expr::deserialize"
    )]
    pub constraint: String,
    /// Relative first step, in (0, 1]; default 0.1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_step: Option<f64>,
    /// Relative step a search stops below, in (0, initial_step); default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_step: Option<f64>,
    /// Step factor after a success, >= 1; default 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expansion: Option<f64>,
    /// Step factor after a failure, in (0, 1); default 0.95 (`rotating-search`) or 0.5
    /// (`pattern-search`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contraction: Option<f64>,
}

/// Serde of `refine.objective` / `refine.constraint`: an unsigned integer (an index into the
/// final stage's objectives) is kept as its decimal string, a string as written.
mod index_or_expr {
    use serde::{de, Deserializer};

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<String, D::Error> {
        struct V;
        impl de::Visitor<'_> for V {
            type Value = String;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "an index into the final stage's objectives (0, 1, ...) or an expression over the raw components",
                )
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<String, E> {
                Ok(v.to_string())
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<String, E> {
                if v < 0 {
                    Err(E::custom(format!(
                        "index {v} is negative; the final stage's objectives count from 0"
                    )))
                } else {
                    Ok(v.to_string())
                }
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<String, E> {
                Ok(v.to_string())
            }
        }
        d.deserialize_any(V)
    }
}

/// `refine.objective` / `refine.constraint` (`field`): an all-digit text is an index into the
/// final stage's objectives (its expression), anything else an expression over the raw names.
fn refine_target(
    field: &str,
    text: &str,
    info: &ProblemInfo,
    last: &ValidStage,
) -> Result<ascent_moo::objective::ObjectiveExpr, SpecError> {
    let t = text.trim();
    if !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) {
        let n = last.exprs.len();
        return t
            .parse::<usize>()
            .ok()
            .and_then(|i| last.exprs.get(i).cloned())
            .ok_or_else(|| {
                err(
                    field,
                    format!(
                        "index {t} is out of range: the final stage has {n} objectives ({}), indices 0 to {}",
                        last.names.join(", "),
                        n - 1
                    ),
                )
            });
    }
    ascent_moo::objective::parse(text, &info.raw_names).map_err(|m| err(field, m))
}

fn default_refine_algorithm() -> String {
    "rotating-search".into()
}
fn default_starts() -> u32 {
    1
}

fn default_on_poison() -> String {
    "worst".into()
}
fn is_default_on_poison(s: &String) -> bool {
    s == "worst"
}

/// What a job does with a quarantined decision vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnPoison {
    /// Worst fitness (the failed-evaluation penalty), reason recorded.
    Worst,
    /// The job fails with the reason.
    Fail,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArchipelagoSpec {
    pub islands: Vec<IslandSpec>,
    #[serde(default)]
    pub topology: Topology,
    #[serde(default)]
    pub migration: MigrationSpec,
    /// Edges of a `free-form` topology.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub edges: Vec<Edge>,
    /// `sync` (default, reproducible) or `async`.
    #[serde(default = "default_mode")]
    pub mode: String,
    /// Migration policies that take over when a stage starts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stage_migration: Vec<StageMigration>,
}

fn default_mode() -> String {
    "sync".into()
}

/// One island. `algorithm` is the algorithm's kebab-case name; `params` its parameters
/// (names as in the algorithm's parameter struct, e.g. `cr`, `neighbours`, `decomposition`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IslandSpec {
    pub algorithm: String,
    pub population: u32,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub params: BTreeMap<String, serde_json::Value>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MigrationSpec {
    /// Generations between migrations; must be >= 1 when the topology has edges.
    #[serde(default)]
    pub interval: u32,
    /// Migrants per migration (a count), or 0 with `fraction`.
    #[serde(default)]
    pub migrants: u32,
    /// Migrants as a fraction of the source island's population, or 0 with `migrants`.
    #[serde(default)]
    pub fraction: f64,
    #[serde(default = "default_selection")]
    pub selection: String,
    #[serde(default = "default_replacement")]
    pub replacement: String,
    /// `p2p` or `broadcast`.
    #[serde(default = "default_type", rename = "type")]
    pub kind: String,
    /// `preserve` or `evict`.
    #[serde(default = "default_handling")]
    pub handling: String,
}

fn default_type() -> String {
    "p2p".into()
}
fn default_handling() -> String {
    "preserve".into()
}

fn default_selection() -> String {
    "best".into()
}
fn default_replacement() -> String {
    "worst".into()
}

impl Default for MigrationSpec {
    fn default() -> Self {
        Self {
            interval: 0,
            migrants: 0,
            fraction: 0.0,
            selection: default_selection(),
            replacement: default_replacement(),
            kind: default_type(),
            handling: default_handling(),
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    #[serde(default)]
    pub start_generation: u32,
    /// Objective expressions over raw objective names, e.g. `["f1", "f2", "f4+f5"]`.
    pub objectives: Vec<String>,
    /// Approach 4 (Eq 5.49): C of the bounds shrink around the previous stage's best feasible
    /// individual when this stage starts; 0 = keep the bounds.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub shrink_bounds: f64,
    /// `value` (Eq 5.49: x -/+ C|x|, the default) or `range` (Table 7.10: x -/+ C x range).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub shrink_mode: String,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A migration policy that takes over when stage `stage` starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageMigration {
    /// Index into `stages` (>= 1).
    pub stage: u32,
    pub migration: MigrationSpec,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// Generations after the initial population (required, > 0).
    pub generations: u32,
    /// Stop once this many evaluations were made; 0 = no limit.
    #[serde(default)]
    pub max_evaluations: u64,
    /// Stop after this wall time (s); 0 = no limit. Makes the result timing-dependent.
    #[serde(default)]
    pub max_wall_time_s: f64,
}

/// A validated stage (the run's [`Stage`]).
pub type ValidStage = Stage;

/// A validated island (the run's [`IslandPlan`]).
pub type ValidIsland = IslandPlan;

/// A spec that passed [`JobSpec::validate`], with everything the job loop needs.
#[derive(Debug, Clone)]
pub struct ValidJob {
    pub spec: JobSpec,
    pub problem_pb: pb::ProblemSpec,
    pub info: ProblemInfo,
    pub islands: Vec<ValidIsland>,
    pub stages: Vec<ValidStage>,
    pub archipelago: ArchConfig,
    pub on_poison: OnPoison,
    /// The validated `[refine]` section.
    pub refine: Option<RefineConfig>,
}

impl ValidJob {
    /// Index of the stage in force at generation `g` (the initial population is generation 0).
    pub fn stage_at(&self, g: u64) -> usize {
        self.stages
            .iter()
            .rposition(|s| s.start_generation <= g)
            .unwrap_or(0)
    }

    /// The plan of its run ([`ascent_moo::Run`]).
    pub fn plan(&self) -> Plan {
        Plan {
            islands: self.islands.clone(),
            bounds: self.info.bounds.clone(),
            stages: self.stages.clone(),
            archipelago: self.archipelago.clone(),
            seed: self.spec.seed,
            generations: u64::from(self.spec.stop.generations),
        }
    }
}

fn parse_kebab<T: serde::de::DeserializeOwned>(
    field: &str,
    value: &str,
    allowed: &str,
) -> Result<T, SpecError> {
    serde_json::from_value(serde_json::Value::String(value.into())).map_err(|_| {
        err(
            field,
            format!("unknown value {value:?}; expected one of {allowed}"),
        )
    })
}

/// Validates the archipelago part of a spec for islands of the given populations. Migration is
/// enabled exactly when the topology has an edge; then `interval >= 1` and a rate of at least
/// one individual and at most the smallest source island are required.
pub fn validate_archipelago(
    spec: &ArchipelagoSpec,
    populations: &[usize],
) -> Result<ArchConfig, SpecError> {
    let n = populations.len();
    let m = &spec.migration;
    let asynchronous = match spec.mode.as_str() {
        "" | "sync" => false,
        "async" => true,
        other => {
            return Err(err(
                "archipelago.mode",
                format!("unknown mode {other:?}; expected \"sync\" or \"async\""),
            ))
        }
    };
    if spec.topology != Topology::FreeForm && !spec.edges.is_empty() {
        return Err(err(
            "archipelago.edges",
            format!(
                "edges are only used with topology \"free-form\", not {:?}",
                spec.topology
            ),
        ));
    }
    for (k, e) in spec.edges.iter().enumerate() {
        let f = format!("archipelago.edges[{k}]");
        if e.source >= n {
            return Err(err(
                format!("{f}.source"),
                format!("island {} does not exist ({n} islands)", e.source),
            ));
        }
        if e.destination >= n {
            return Err(err(
                format!("{f}.destination"),
                format!("island {} does not exist ({n} islands)", e.destination),
            ));
        }
        if e.source == e.destination {
            return Err(err(
                format!("{f}.destination"),
                format!("an island cannot migrate to itself ({})", e.source),
            ));
        }
        if !(e.weight.is_finite() && (0.0..=1.0).contains(&e.weight)) {
            return Err(err(
                format!("{f}.weight"),
                format!(
                    "must be a migration probability in [0, 1], got {}",
                    e.weight
                ),
            ));
        }
        if spec.edges[..k]
            .iter()
            .any(|o| o.source == e.source && o.destination == e.destination)
        {
            return Err(err(
                f,
                format!("duplicate edge {} -> {}", e.source, e.destination),
            ));
        }
    }
    let edges = topology_edges(spec.topology, n, &spec.edges);
    if edges.is_empty() {
        return Ok(ArchConfig {
            n_islands: n,
            edges,
            migration: None,
            asynchronous,
        });
    }
    let migration = validate_migration(
        m,
        "archipelago.migration",
        spec.topology,
        &edges,
        populations,
    )?;
    Ok(ArchConfig {
        n_islands: n,
        edges,
        migration: Some(migration),
        asynchronous,
    })
}

/// Validates a migration policy `m` (given as `field`, e.g. `archipelago.migration`) over
/// `edges` (not empty) of `topology` for islands of the given populations: `interval >= 1` and
/// a rate of at least one individual and at most the smallest source island.
fn validate_migration(
    m: &MigrationSpec,
    field: &str,
    topology: Topology,
    edges: &[Edge],
    populations: &[usize],
) -> Result<MigrationConfig, SpecError> {
    if m.interval == 0 {
        return Err(err(
            format!("{field}.interval"),
            format!(
                "must be >= 1 with topology {:?} (use topology \"unconnected\" for no migration)",
                topology
            ),
        ));
    }
    let selection: SelectionPolicy = parse_kebab(
        &format!("{field}.selection"),
        &m.selection,
        "\"best\", \"best-kill\", \"random\"",
    )?;
    let replacement: ReplacementPolicy = parse_kebab(
        &format!("{field}.replacement"),
        &m.replacement,
        "\"worst\", \"fair\", \"random\", \"worst-plain\", \"fair-plain\"",
    )?;
    let kind = match m.kind.as_str() {
        "" | "p2p" => MigrationType::P2p,
        "broadcast" => MigrationType::Broadcast,
        other => {
            return Err(err(
                format!("{field}.type"),
                format!("unknown value {other:?}; expected \"p2p\" or \"broadcast\""),
            ))
        }
    };
    let handling = match m.handling.as_str() {
        "" | "preserve" => MigrantHandling::Preserve,
        "evict" => MigrantHandling::Evict,
        other => {
            return Err(err(
                format!("{field}.handling"),
                format!("unknown value {other:?}; expected \"preserve\" or \"evict\""),
            ))
        }
    };
    let mut sources: Vec<usize> = edges.iter().map(|e| e.source).collect();
    sources.sort_unstable();
    sources.dedup();
    let rate = if m.fraction != 0.0 {
        if m.migrants != 0 {
            return Err(err(
                format!("{field}.fraction"),
                "give either migrants (a count) or fraction, not both",
            ));
        }
        if !(m.fraction.is_finite() && m.fraction > 0.0 && m.fraction <= 1.0) {
            return Err(err(
                format!("{field}.fraction"),
                format!("must be in (0, 1], got {}", m.fraction),
            ));
        }
        let rate = MigrationRate::Fraction(m.fraction);
        for &s in &sources {
            if rate.count(populations[s]).unwrap_or(0) == 0 {
                return Err(err(
                    format!("{field}.fraction"),
                    format!(
                        "{} of island {s}'s population {} rounds to no migrant",
                        m.fraction, populations[s]
                    ),
                ));
            }
        }
        rate
    } else {
        if m.migrants == 0 {
            return Err(err(
                format!("{field}.migrants"),
                format!(
                    "must be >= 1 with topology {:?} (or give fraction)",
                    topology
                ),
            ));
        }
        for &s in &sources {
            if m.migrants as usize > populations[s] {
                return Err(err(
                    format!("{field}.migrants"),
                    format!(
                        "{} is larger than island {s} (population {})",
                        m.migrants, populations[s]
                    ),
                ));
            }
        }
        MigrationRate::Count(m.migrants as usize)
    };
    Ok(MigrationConfig {
        interval: u64::from(m.interval),
        rate,
        selection,
        replacement,
        kind,
        handling,
    })
}

/// The canonical JSON of a spec: compact, with the keys of every object sorted (independent of
/// serde_json's map features), so that key order in a job file never changes it.
pub fn canonical_json(spec: &JobSpec) -> String {
    fn write(v: &serde_json::Value, out: &mut String) {
        match v {
            serde_json::Value::Object(m) => {
                let mut keys: Vec<&String> = m.keys().collect();
                keys.sort();
                out.push('{');
                for (i, k) in keys.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push_str(&serde_json::Value::String((*k).clone()).to_string());
                    out.push(':');
                    write(&m[*k], out);
                }
                out.push('}');
            }
            serde_json::Value::Array(a) => {
                out.push('[');
                for (i, x) in a.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    write(x, out);
                }
                out.push(']');
            }
            other => out.push_str(&other.to_string()),
        }
    }
    let v = serde_json::to_value(spec).unwrap_or(serde_json::Value::Null);
    let mut out = String::new();
    write(&v, &mut out);
    out
}

/// The one spec hash of the workspace: SHA-256 (64 hex digits) of [`canonical_json`]. Any
/// change of the spec (seed, generations, a parameter, the name) changes it. Checkpoints carry
/// it; `ascent reproduce` stores it and compares it to decide whether a stored run is this
/// job's.
pub fn spec_hash(spec: &JobSpec) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(canonical_json(spec).as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The hash of what a spec computes: [`spec_hash`] of the spec with its `name` cleared. The
/// name only labels the job (logs, run directory); two specs with the same compute hash give
/// the same result bit for bit.
pub fn compute_hash(spec: &JobSpec) -> String {
    let mut s = spec.clone();
    s.name.clear();
    spec_hash(&s)
}

/// Builds an [`AlgorithmSpec`] from a name and a parameter table (JSON form
/// `{"algorithm": name, ..params}`).
pub fn algorithm_spec(
    name: &str,
    params: &BTreeMap<String, serde_json::Value>,
) -> Result<AlgorithmSpec, String> {
    let mut obj = serde_json::Map::new();
    obj.insert("algorithm".into(), serde_json::Value::String(name.into()));
    for (k, v) in params {
        if k == "algorithm" {
            return Err(
                "params.algorithm: the algorithm is named by `algorithm`, not params".into(),
            );
        }
        obj.insert(k.clone(), v.clone());
    }
    serde_json::from_value(serde_json::Value::Object(obj)).map_err(|e| e.to_string())
}

impl JobSpec {
    /// [`JobSpec::validate_with`] under the default [`crate::limits::Limits`].
    pub fn validate(&self) -> Result<ValidJob, SpecError> {
        self.validate_with(&crate::limits::Limits::default())
    }

    /// Checks every field against the caps in `limits` and prepares the job; errors name the
    /// field.
    pub fn validate_with(&self, limits: &crate::limits::Limits) -> Result<ValidJob, SpecError> {
        // The caps first: they are cheap, and a huge dimension or population must be refused
        // before anything of that size is allocated.
        self.check_caps(limits)?;
        let problem_pb = self.problem.to_pb();
        let info = problem::problem_info(&self.problem)?;
        let dim = info.bounds.dim();
        if dim > limits.max_dimension as usize {
            return Err(err(
                "problem",
                format!(
                    "the decision vector has dimension {dim}, must be <= {} (--max-dimension)",
                    limits.max_dimension
                ),
            ));
        }
        // Stages.
        let stages_in: Vec<StageSpec> = if self.stages.is_empty() {
            vec![StageSpec {
                start_generation: 0,
                objectives: info.default_objectives.clone(),
                ..Default::default()
            }]
        } else {
            self.stages.clone()
        };
        let mut stages = Vec::with_capacity(stages_in.len());
        for (i, s) in stages_in.iter().enumerate() {
            let field = format!("stages[{i}]");
            if i == 0 && s.start_generation != 0 {
                return Err(err(
                    format!("{field}.start_generation"),
                    format!(
                        "the first stage must start at 0, got {}",
                        s.start_generation
                    ),
                ));
            }
            if i > 0 && s.start_generation <= stages_in[i - 1].start_generation {
                return Err(err(
                    format!("{field}.start_generation"),
                    format!(
                        "must be greater than the previous stage's ({}), got {}",
                        stages_in[i - 1].start_generation,
                        s.start_generation
                    ),
                ));
            }
            if s.objectives.is_empty() {
                return Err(err(
                    format!("{field}.objectives"),
                    "the objective list is empty",
                ));
            }
            if s.objectives.len() < 2 {
                return Err(err(
                    format!("{field}.objectives"),
                    format!(
                        "the algorithms are multi-objective: need at least 2 objectives, got {}",
                        s.objectives.len()
                    ),
                ));
            }
            let mut exprs = Vec::new();
            for (j, o) in s.objectives.iter().enumerate() {
                let e = ascent_moo::objective::parse(o, &info.raw_names)
                    .map_err(|m| err(format!("{field}.objectives[{j}]"), m))?;
                exprs.push(e);
            }
            let shrink = if s.shrink_bounds == 0.0 {
                if !s.shrink_mode.is_empty() && s.shrink_mode != "value" && s.shrink_mode != "range"
                {
                    return Err(err(
                        format!("{field}.shrink_mode"),
                        format!("must be \"value\" or \"range\", got {:?}", s.shrink_mode),
                    ));
                }
                None
            } else {
                if !(s.shrink_bounds.is_finite() && s.shrink_bounds > 0.0) {
                    return Err(err(
                        format!("{field}.shrink_bounds"),
                        format!(
                            "must be a finite number > 0 (or 0 = keep the bounds), got {}",
                            s.shrink_bounds
                        ),
                    ));
                }
                if i == 0 {
                    return Err(err(
                        format!("{field}.shrink_bounds"),
                        "the first stage has no previous best individual to shrink around; must be 0",
                    ));
                }
                let mode = match s.shrink_mode.as_str() {
                    "" | "value" => ShrinkMode::Value,
                    "range" => ShrinkMode::Range,
                    other => {
                        return Err(err(
                            format!("{field}.shrink_mode"),
                            format!("must be \"value\" or \"range\", got {other:?}"),
                        ))
                    }
                };
                Some(Shrink {
                    c: s.shrink_bounds,
                    mode,
                })
            };
            stages.push(ValidStage {
                start_generation: u64::from(s.start_generation),
                names: s.objectives.clone(),
                exprs,
                migration: None,
                shrink,
            });
        }
        // Stop rules.
        if self.stop.generations == 0 {
            return Err(err("stop.generations", "must be >= 1, got 0"));
        }
        if !self.stop.max_wall_time_s.is_finite() || self.stop.max_wall_time_s < 0.0 {
            return Err(err(
                "stop.max_wall_time_s",
                format!(
                    "must be a finite number >= 0, got {}",
                    self.stop.max_wall_time_s
                ),
            ));
        }
        // Reference point.
        let final_n_obj = stages.last().map(|s| s.exprs.len()).unwrap_or(0);
        if !self.reference_point.is_empty() {
            if self.reference_point.len() != final_n_obj {
                return Err(err(
                    "reference_point",
                    format!(
                        "has {} entries but the final stage has {final_n_obj} objectives",
                        self.reference_point.len()
                    ),
                ));
            }
            if let Some((i, v)) = self
                .reference_point
                .iter()
                .enumerate()
                .find(|(_, v)| !v.is_finite())
            {
                return Err(err(
                    format!("reference_point[{i}]"),
                    format!("is not finite ({v})"),
                ));
            }
        }
        // Archipelago.
        let arch = &self.archipelago;
        if arch.islands.is_empty() {
            return Err(err("archipelago.islands", "needs at least one island"));
        }
        let n_obj0 = stages[0].exprs.len();
        let mut islands = Vec::new();
        for (i, isl) in arch.islands.iter().enumerate() {
            let field = format!("archipelago.islands[{i}]");
            let spec = algorithm_spec(&isl.algorithm, &isl.params).map_err(|m| {
                if m.contains("unknown variant") {
                    err(format!("{field}.algorithm"), m)
                } else {
                    err(format!("{field}.params"), m)
                }
            })?;
            if isl.population < MIN_POPULATION {
                return Err(err(
                    format!("{field}.population"),
                    format!("must be >= {MIN_POPULATION}, got {}", isl.population),
                ));
            }
            let pop = isl.population as usize;
            // The algorithm checks its own parameters and population for every stage's n_obj.
            for (si, st) in stages.iter().enumerate() {
                spec.validate().map_err(|e| algo_err(&field, e))?;
                spec.validate_population(st.exprs.len(), pop).map_err(|e| {
                    let mut e = algo_err(&field, e);
                    if si > 0 {
                        e.message = format!("{} (for stage {si})", e.message);
                    }
                    e
                })?;
                // Deb's constrained domination: the constraint must be an objective of every
                // stage.
                if let AlgorithmSpec::Nsga2(p) = &spec {
                    if let Some(c) = p.constraint.filter(|&c| c >= st.exprs.len()) {
                        return Err(err(
                            format!("{field}.params.constraint"),
                            format!(
                                "objective index {c} is out of range: stage {si} has {} objectives ({}), indices 0 to {}",
                                st.exprs.len(),
                                st.names.join(", "),
                                st.exprs.len() - 1
                            ),
                        ));
                    }
                }
            }
            let seed = island_seed(self.seed, i);
            algo::build(&spec, &info.bounds, n_obj0, pop, seed).map_err(|e| algo_err(&field, e))?;
            islands.push(ValidIsland {
                algorithm: spec,
                population: pop,
                seed,
            });
        }
        let pops: Vec<usize> = islands.iter().map(|i| i.population).collect();
        let archipelago = validate_archipelago(arch, &pops)?;
        if archipelago.asynchronous && stages.len() > 1 {
            return Err(err(
                "archipelago.mode",
                format!(
                    "\"async\" supports a single stage (stage switches need every island at the same generation), got {} stages; use \"sync\"",
                    stages.len()
                ),
            ));
        }
        for (k, sm) in arch.stage_migration.iter().enumerate() {
            let field = format!("archipelago.stage_migration[{k}]");
            let i = sm.stage as usize;
            if i == 0 || i >= stages.len() {
                return Err(err(
                    format!("{field}.stage"),
                    format!(
                        "must name a later stage (1..{}), got {i}",
                        stages.len().saturating_sub(1)
                    ),
                ));
            }
            if arch.stage_migration[..k]
                .iter()
                .any(|o| o.stage == sm.stage)
            {
                return Err(err(
                    format!("{field}.stage"),
                    format!("stage {i} already has a migration policy"),
                ));
            }
            let m = &sm.migration;
            let field = format!("{field}.migration");
            if archipelago.migration.is_none() {
                return Err(err(
                    field,
                    "the topology has no edge: there is no migration to change",
                ));
            }
            stages[i].migration = Some(validate_migration(
                m,
                &field,
                arch.topology,
                &archipelago.edges,
                &pops,
            )?);
        }
        let on_poison = match self.on_poison.as_str() {
            "" | "worst" => OnPoison::Worst,
            "fail" => OnPoison::Fail,
            other => {
                return Err(err(
                    "on_poison",
                    format!("must be \"worst\" or \"fail\", got {other:?}"),
                ))
            }
        };
        let refine = match &self.refine {
            Some(r) => {
                if archipelago.asynchronous {
                    return Err(err(
                        "refine",
                        "a refinement needs archipelago.mode = \"sync\" (an async run has no common end to refine from)",
                    ));
                }
                Some(validate_refine(
                    r,
                    &info,
                    &stages[stages.len() - 1],
                    limits,
                )?)
            }
            None => None,
        };
        Ok(ValidJob {
            spec: self.clone(),
            problem_pb,
            info,
            islands,
            stages,
            archipelago,
            on_poison,
            refine,
        })
    }
}

/// Validates a `[refine]` section for a problem; errors name the field (`refine.evaluations`,
/// `refine.objective`, ...).
pub fn validate_refine(
    r: &RefineSpec,
    info: &ProblemInfo,
    last: &ValidStage,
    limits: &crate::limits::Limits,
) -> Result<RefineConfig, SpecError> {
    let algorithm = RefineAlgorithm::parse(&r.algorithm).ok_or_else(|| {
        err(
            "refine.algorithm",
            format!(
                "unknown algorithm {:?}; expected one of {}",
                r.algorithm,
                RefineAlgorithm::KNOWN
            ),
        )
    })?;
    if r.evaluations == 0 {
        return Err(err("refine.evaluations", "must be > 0, got 0"));
    }
    if r.evaluations > limits.max_evaluations {
        return Err(err(
            "refine.evaluations",
            format!(
                "must be <= {} (--max-evaluations), got {}",
                limits.max_evaluations, r.evaluations
            ),
        ));
    }
    if r.starts == 0 {
        return Err(err("refine.starts", "must be >= 1, got 0"));
    }
    let dim = info.bounds.dim() as u64;
    let share = r.evaluations / u64::from(r.starts);
    if share < 2 * dim {
        return Err(err(
            "refine.evaluations",
            format!(
                "{} evaluations for {} starts leave {share} per start, fewer than one poll of 2 x {dim} = {} points",
                r.evaluations,
                r.starts,
                2 * dim
            ),
        ));
    }
    if r.objective.trim().is_empty() {
        return Err(err(
            "refine.objective",
            "is missing: give an index into the final stage's objectives (e.g. 0) or an expression over the raw components",
        ));
    }
    let objective = refine_target("refine.objective", &r.objective, info, last)?;
    let constraint = if r.constraint.trim().is_empty() {
        None
    } else {
        Some(refine_target(
            "refine.constraint",
            &r.constraint,
            info,
            last,
        )?)
    };
    let finite = |field: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(err(
                format!("refine.{field}"),
                format!("must be finite, got {v}"),
            ))
        }
    };
    let initial_step = finite(
        "initial_step",
        r.initial_step.unwrap_or(refine::DEFAULT_INITIAL_STEP),
    )?;
    if !(initial_step > 0.0 && initial_step <= 1.0) {
        return Err(err(
            "refine.initial_step",
            format!("must be in (0, 1] (a fraction of each variable's range), got {initial_step}"),
        ));
    }
    let min_step = finite("min_step", r.min_step.unwrap_or(refine::DEFAULT_MIN_STEP))?;
    if !(min_step > 0.0 && min_step < initial_step) {
        return Err(err(
            "refine.min_step",
            format!("must be in (0, initial_step = {initial_step}), got {min_step}"),
        ));
    }
    let expansion = finite(
        "expansion",
        r.expansion.unwrap_or(refine::DEFAULT_EXPANSION),
    )?;
    if expansion < 1.0 {
        return Err(err(
            "refine.expansion",
            format!("must be >= 1, got {expansion}"),
        ));
    }
    let contraction = finite(
        "contraction",
        r.contraction.unwrap_or(algorithm.default_contraction()),
    )?;
    if !(contraction > 0.0 && contraction < 1.0) {
        return Err(err(
            "refine.contraction",
            format!("must be in (0, 1), got {contraction}"),
        ));
    }
    Ok(RefineConfig {
        algorithm,
        objective,
        constraint,
        evaluations: r.evaluations,
        starts: r.starts as usize,
        initial_step,
        min_step,
        expansion,
        contraction,
    })
}

impl JobSpec {
    /// The coordinator's caps ([`crate::limits::Limits`]) on sizes a job may ask for, checked
    /// before the problem or any island is built. Errors name the field and the flag, e.g.
    /// `archipelago.islands[0].population: must be <= 10000 (--max-population), got 20000`.
    pub fn check_caps(&self, limits: &crate::limits::Limits) -> Result<(), SpecError> {
        let arch = &self.archipelago;
        let n_islands = arch.islands.len();
        if n_islands > limits.max_islands as usize {
            return Err(err(
                "archipelago.islands",
                format!(
                    "must have <= {} islands (--max-islands), got {n_islands}",
                    limits.max_islands
                ),
            ));
        }
        for (i, isl) in arch.islands.iter().enumerate() {
            if isl.population > limits.max_population {
                return Err(err(
                    format!("archipelago.islands[{i}].population"),
                    format!(
                        "must be <= {} (--max-population), got {}",
                        limits.max_population, isl.population
                    ),
                ));
            }
        }
        // At most one edge per ordered pair of distinct islands (duplicates are refused later).
        let max_edges = n_islands.saturating_mul(n_islands.saturating_sub(1));
        if arch.edges.len() > max_edges {
            return Err(err(
                "archipelago.edges",
                format!(
                    "has {} edges, more than the {max_edges} distinct edges {n_islands} islands can have",
                    arch.edges.len()
                ),
            ));
        }
        if self.stop.generations > limits.max_generations {
            return Err(err(
                "stop.generations",
                format!(
                    "must be <= {} (--max-generations), got {}",
                    limits.max_generations, self.stop.generations
                ),
            ));
        }
        if self.stop.max_evaluations > limits.max_evaluations {
            return Err(err(
                "stop.max_evaluations",
                format!(
                    "must be <= {} (--max-evaluations), got {}",
                    limits.max_evaluations, self.stop.max_evaluations
                ),
            ));
        }
        if self.stop.max_evaluations == 0 {
            let total_pop: u128 = arch.islands.iter().map(|i| u128::from(i.population)).sum();
            let budget = total_pop * (u128::from(self.stop.generations) + 1);
            if budget > u128::from(limits.max_evaluations) {
                return Err(err(
                    "stop.generations",
                    format!(
                        "the job would make {budget} evaluations (islands' total population {total_pop} x (generations {} + 1)), must be <= {} (--max-evaluations); lower stop.generations or set stop.max_evaluations",
                        self.stop.generations, limits.max_evaluations
                    ),
                ));
            }
        }
        self.problem
            .check_dimension(limits.max_dimension)
            .map_err(|(field, message)| err(field, message))?;
        Ok(())
    }
}

fn algo_err(island_field: &str, e: algo::AlgoError) -> SpecError {
    match e {
        algo::AlgoError::InvalidParameter { field, message } => {
            if field == "population" {
                err(format!("{island_field}.population"), message)
            } else {
                err(format!("{island_field}.params.{field}"), message)
            }
        }
        algo::AlgoError::InvalidBounds(m) => err("problem.bounds", m),
        other => err(island_field.to_string(), other.to_string()),
    }
}

// ------------------------------------------------------------------------------------------
// Conversions to and from protobuf. `TryFrom<pb::X>` destructures every field so that a new
// proto field breaks the build here. (The problem part is in `ascent_problems::spec`.)
// ------------------------------------------------------------------------------------------

fn params_to_pb(
    params: &BTreeMap<String, serde_json::Value>,
) -> (BTreeMap<String, f64>, BTreeMap<String, String>) {
    let mut num = BTreeMap::new();
    let mut opt = BTreeMap::new();
    for (k, v) in params {
        match v {
            serde_json::Value::Number(n) => {
                num.insert(k.clone(), n.as_f64().unwrap_or(f64::NAN));
            }
            serde_json::Value::String(s) => {
                opt.insert(k.clone(), s.clone());
            }
            other => {
                opt.insert(k.clone(), other.to_string());
            }
        }
    }
    (num, opt)
}

fn params_from_pb(
    num: BTreeMap<String, f64>,
    opt: BTreeMap<String, String>,
) -> BTreeMap<String, serde_json::Value> {
    let mut out = BTreeMap::new();
    for (k, v) in num {
        // Integral values become JSON integers so that integer parameters deserialise.
        let j = if v.is_finite() && v.fract() == 0.0 && v.abs() < 9.0e15 {
            if v >= 0.0 {
                serde_json::Value::from(v as u64)
            } else {
                serde_json::Value::from(v as i64)
            }
        } else {
            serde_json::Number::from_f64(v)
                .map(serde_json::Value::Number)
                .unwrap_or(serde_json::Value::Null)
        };
        out.insert(k, j);
    }
    for (k, v) in opt {
        let j = match v.as_str() {
            "true" => serde_json::Value::Bool(true),
            "false" => serde_json::Value::Bool(false),
            _ => serde_json::Value::String(v),
        };
        out.insert(k, j);
    }
    out
}

fn migration_to_pb(m: &MigrationSpec) -> pb::MigrationPolicy {
    pb::MigrationPolicy {
        interval: u64::from(m.interval),
        migrants: u64::from(m.migrants),
        selection: m.selection.clone(),
        replacement: m.replacement.clone(),
        fraction: m.fraction,
        r#type: m.kind.clone(),
        handling: m.handling.clone(),
    }
}

/// `field` is the policy's path (`archipelago.migration`, `archipelago.stage_migration[0].migration`).
fn migration_from_pb(m: pb::MigrationPolicy, field: &str) -> Result<MigrationSpec, SpecError> {
    let pb::MigrationPolicy {
        interval,
        migrants,
        selection,
        replacement,
        fraction,
        r#type,
        handling,
    } = m;
    let or = |v: String, d: fn() -> String| if v.is_empty() { d() } else { v };
    Ok(MigrationSpec {
        interval: narrow(|| format!("{field}.interval"), interval, None)?,
        migrants: narrow(|| format!("{field}.migrants"), migrants, None)?,
        fraction,
        selection: or(selection, default_selection),
        replacement: or(replacement, default_replacement),
        kind: or(r#type, default_type),
        handling: or(handling, default_handling),
    })
}

impl From<&JobSpec> for pb::JobSpec {
    fn from(s: &JobSpec) -> Self {
        pb::JobSpec {
            name: s.name.clone(),
            problem: Some(s.problem.to_pb()),
            archipelago: Some(pb::Archipelago {
                islands: s
                    .archipelago
                    .islands
                    .iter()
                    .map(|i| {
                        let (params, options) = params_to_pb(&i.params);
                        pb::IslandSpec {
                            algorithm: Some(pb::AlgorithmSpec {
                                name: i.algorithm.clone(),
                                params,
                                options,
                            }),
                            population: u64::from(i.population),
                        }
                    })
                    .collect(),
                topology: match s.archipelago.topology {
                    Topology::Unconnected => pb::Topology::Unconnected,
                    Topology::Ring => pb::Topology::Ring,
                    Topology::FullyConnected => pb::Topology::FullyConnected,
                    Topology::RingTwoWay => pb::Topology::RingTwoWay,
                    Topology::Star => pb::Topology::Star,
                    Topology::FreeForm => pb::Topology::FreeForm,
                } as i32,
                migration: Some(migration_to_pb(&s.archipelago.migration)),
                edges: s
                    .archipelago
                    .edges
                    .iter()
                    .map(|e| pb::Edge {
                        source: e.source as u64,
                        destination: e.destination as u64,
                        weight: e.weight,
                    })
                    .collect(),
                mode: s.archipelago.mode.clone(),
                stage_migration: s
                    .archipelago
                    .stage_migration
                    .iter()
                    .map(|m| pb::StageMigration {
                        stage: u64::from(m.stage),
                        migration: Some(migration_to_pb(&m.migration)),
                    })
                    .collect(),
            }),
            stages: s
                .stages
                .iter()
                .map(|st| pb::Stage {
                    start_generation: u64::from(st.start_generation),
                    objectives: st.objectives.clone(),
                    shrink_bounds: st.shrink_bounds,
                    shrink_mode: st.shrink_mode.clone(),
                })
                .collect(),
            stop: Some(pb::StoppingRules {
                generations: u64::from(s.stop.generations),
                max_evaluations: s.stop.max_evaluations,
                max_wall_time_s: s.stop.max_wall_time_s,
            }),
            seed: s.seed,
            reference_point: s.reference_point.clone(),
            on_poison: if s.on_poison == "worst" {
                String::new()
            } else {
                s.on_poison.clone()
            },
            refine: s.refine.as_ref().map(|r| pb::RefineSpec {
                algorithm: r.algorithm.clone(),
                evaluations: r.evaluations,
                starts: u64::from(r.starts),
                objective: r.objective.clone(),
                constraint: r.constraint.clone(),
                initial_step: r.initial_step.unwrap_or(0.0),
                min_step: r.min_step.unwrap_or(0.0),
                expansion: r.expansion.unwrap_or(0.0),
                contraction: r.contraction.unwrap_or(0.0),
            }),
        }
    }
}

/// The `[refine]` section of a request: 0 (proto's unset) is the default of `starts` and of
/// the step parameters, an empty algorithm `rotating-search`.
fn refine_from_pb(r: pb::RefineSpec) -> Result<RefineSpec, SpecError> {
    let pb::RefineSpec {
        algorithm,
        evaluations,
        starts,
        objective,
        constraint,
        initial_step,
        min_step,
        expansion,
        contraction,
    } = r;
    let opt = |v: f64| (v != 0.0).then_some(v);
    Ok(RefineSpec {
        algorithm: if algorithm.is_empty() {
            default_refine_algorithm()
        } else {
            algorithm
        },
        evaluations,
        starts: if starts == 0 {
            default_starts()
        } else {
            narrow(|| "refine.starts".into(), starts, None)?
        },
        objective,
        constraint,
        initial_step: opt(initial_step),
        min_step: opt(min_step),
        expansion: opt(expansion),
        contraction: opt(contraction),
    })
}

impl TryFrom<pb::JobSpec> for JobSpec {
    type Error = SpecError;
    fn try_from(p: pb::JobSpec) -> Result<Self, SpecError> {
        JobSpec::from_pb(p, None)
    }
}

impl JobSpec {
    /// The spec of a request's `pb::JobSpec`. The proto's counts are uint64 and the spec's
    /// `u32` (the TOML job-file form; issue #27 item 6): a value that does not fit is refused
    /// naming the field ([`narrow`]), and with `limits` (the coordinator's caps) a capped
    /// field in the words of its cap, as [`JobSpec::check_caps`] refuses the smaller values
    /// above it: `stop.generations: must be <= 1000000 (--max-generations), got 4294967301`.
    pub fn from_pb(
        p: pb::JobSpec,
        limits: Option<&crate::limits::Limits>,
    ) -> Result<Self, SpecError> {
        let pb::JobSpec {
            name,
            problem,
            archipelago,
            stages,
            stop,
            seed,
            reference_point,
            on_poison,
            refine,
        } = p;
        let refine = refine.map(refine_from_pb).transpose()?;
        let problem = ProblemSpec::from_pb(
            problem.ok_or_else(|| err("problem", "is missing"))?,
            limits.map(|l| l.max_dimension),
        )?;
        let pb::Archipelago {
            islands,
            topology,
            migration,
            edges,
            mode,
            stage_migration,
        } = archipelago.ok_or_else(|| err("archipelago", "is missing"))?;
        let mut isl = Vec::with_capacity(islands.len());
        for (
            i,
            pb::IslandSpec {
                algorithm,
                population,
            },
        ) in islands.into_iter().enumerate()
        {
            let pb::AlgorithmSpec {
                name,
                params,
                options,
            } = algorithm
                .ok_or_else(|| err(format!("archipelago.islands[{i}].algorithm"), "is missing"))?;
            isl.push(IslandSpec {
                algorithm: name,
                population: narrow(
                    || format!("archipelago.islands[{i}].population"),
                    population,
                    limits.map(|l| (l.max_population, "--max-population")),
                )?,
                params: params_from_pb(params, options),
            });
        }
        let topology = match pb::Topology::try_from(topology) {
            Ok(pb::Topology::Unspecified) | Ok(pb::Topology::Unconnected) => Topology::Unconnected,
            Ok(pb::Topology::Ring) => Topology::Ring,
            Ok(pb::Topology::FullyConnected) => Topology::FullyConnected,
            Ok(pb::Topology::RingTwoWay) => Topology::RingTwoWay,
            Ok(pb::Topology::Star) => Topology::Star,
            Ok(pb::Topology::FreeForm) => Topology::FreeForm,
            Err(_) => {
                return Err(err(
                    "archipelago.topology",
                    format!("unknown topology value {topology}"),
                ))
            }
        };
        let migration = match migration {
            Some(m) => migration_from_pb(m, "archipelago.migration")?,
            None => MigrationSpec::default(),
        };
        let stages = stages
            .into_iter()
            .enumerate()
            .map(
                |(
                    i,
                    pb::Stage {
                        start_generation,
                        objectives,
                        shrink_bounds,
                        shrink_mode,
                    },
                )| {
                    Ok(StageSpec {
                        start_generation: narrow(
                            || format!("stages[{i}].start_generation"),
                            start_generation,
                            None,
                        )?,
                        objectives,
                        shrink_bounds,
                        shrink_mode,
                    })
                },
            )
            .collect::<Result<_, SpecError>>()?;
        let pb::StoppingRules {
            generations,
            max_evaluations,
            max_wall_time_s,
        } = stop.ok_or_else(|| err("stop", "is missing (stop.generations is required)"))?;
        let generations = narrow(
            || "stop.generations".into(),
            generations,
            limits.map(|l| (l.max_generations, "--max-generations")),
        )?;
        let stage_migration = stage_migration
            .into_iter()
            .enumerate()
            .map(|(k, pb::StageMigration { stage, migration })| {
                let field = format!("archipelago.stage_migration[{k}]");
                Ok(StageMigration {
                    stage: narrow(|| format!("{field}.stage"), stage, None)?,
                    migration: match migration {
                        Some(m) => migration_from_pb(m, &format!("{field}.migration"))?,
                        None => MigrationSpec::default(),
                    },
                })
            })
            .collect::<Result<_, SpecError>>()?;
        Ok(JobSpec {
            name,
            seed,
            reference_point,
            problem,
            archipelago: ArchipelagoSpec {
                islands: isl,
                topology,
                migration,
                edges: edges
                    .into_iter()
                    .map(
                        |pb::Edge {
                             source,
                             destination,
                             weight,
                         }| Edge {
                            // Out-of-range indices are refused by the topology check, which
                            // names the edge: "island 4294967296 does not exist (2 islands)".
                            source: usize::try_from(source).unwrap_or(usize::MAX),
                            destination: usize::try_from(destination).unwrap_or(usize::MAX),
                            weight,
                        },
                    )
                    .collect(),
                mode: if mode.is_empty() {
                    default_mode()
                } else {
                    mode
                },
                stage_migration,
            },
            stages,
            stop: StopSpec {
                generations,
                max_evaluations,
                max_wall_time_s,
            },
            on_poison: if on_poison.is_empty() {
                default_on_poison()
            } else {
                on_poison
            },
            refine,
        })
    }
}

/// Parses a TOML job file.
pub fn from_toml(text: &str) -> Result<JobSpec, String> {
    toml::from_str(text).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ascent_shared::Bounds;

    pub(crate) fn zdt1_spec() -> JobSpec {
        from_toml(
            r#"
            name = "t"
            seed = 7
            reference_point = [11.0, 11.0]
            [problem.benchmark]
            name = "zdt1"
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 20
            params = { cr = 0.9 }
            [stop]
            generations = 3
            "#,
        )
        .unwrap()
    }

    /// Any u64 seed survives the spec files (issue #27: a seed >= 2^63 made spec.toml fail, and
    /// the job vanished on restart): TOML and JSON round trips at 2^63 - 1, 2^63 + 1 and
    /// 2^64 - 1; a seed that fits stays an integer (spec files and hashes unchanged); a
    /// negative or non-numeric seed is refused with a message naming it.
    #[test]
    fn any_u64_seed_round_trips_through_the_spec_files() {
        for seed in [0, 7, i64::MAX as u64, (1u64 << 63) + 1, u64::MAX] {
            let mut s = zdt1_spec();
            s.seed = seed;
            let t = toml::to_string_pretty(&s).unwrap();
            assert_eq!(from_toml(&t).unwrap(), s, "{t}");
            let j = serde_json::to_string(&s).unwrap();
            assert_eq!(serde_json::from_str::<JobSpec>(&j).unwrap(), s);
            let v = serde_json::to_value(&s).unwrap();
            assert_eq!(v["seed"].is_u64(), seed <= i64::MAX as u64, "{v}");
        }
        let base = toml::to_string_pretty(&zdt1_spec()).unwrap();
        for (seed, want) in [("-1", "negative"), ("\"x12\"", "not an integer")] {
            let t = base.replace("seed = 7", &format!("seed = {seed}"));
            let e = from_toml(&t).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("seed"), "{seed}: {e}");
        }
    }

    /// A g06 job (objectives f and v) with a `[refine]` section; `refine` is its body.
    fn g06_refine_spec(refine: &str) -> Result<JobSpec, String> {
        from_toml(&format!(
            r#"
            name = "g06"
            seed = 3
            [problem.benchmark]
            name = "g06"
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 20
            [stop]
            generations = 5
            [refine]
            {refine}
            "#
        ))
    }

    /// `[refine]`: objective and constraint by index into the final stage's objectives or as
    /// expressions, defaults, protobuf and JSON round trips.
    #[test]
    fn refine_section_validates_and_round_trips() {
        let s = g06_refine_spec("evaluations = 400\nobjective = 0\nconstraint = 1\nstarts = 2")
            .unwrap();
        let r = s.refine.as_ref().unwrap();
        assert_eq!((r.objective.as_str(), r.constraint.as_str()), ("0", "1"));
        let v = s.validate().unwrap();
        let c = v.refine.as_ref().unwrap();
        assert_eq!(c.objective.text(), "f");
        assert_eq!(c.constraint.as_ref().unwrap().text(), "v");
        assert_eq!((c.evaluations, c.starts), (400, 2));
        assert_eq!(c.initial_step, ascent_moo::refine::DEFAULT_INITIAL_STEP);
        assert_eq!(
            c.algorithm,
            ascent_moo::refine::RefineAlgorithm::RotatingSearch
        );
        assert_eq!(c.contraction, 0.95);
        assert_eq!(JobSpec::try_from(pb::JobSpec::from(&s)).unwrap(), s);
        let j = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<JobSpec>(&j).unwrap(), s);
        let t = toml::to_string_pretty(&s).unwrap();
        assert_eq!(from_toml(&t).unwrap(), s, "{t}");
        let s = g06_refine_spec(
            "algorithm = \"pattern-search\"\nevaluations = 400\nobjective = \"f\"\nconstraint = \"g1 + g2\"\ninitial_step = 0.25\nmin_step = 1e-6",
        )
        .unwrap();
        let c = s.validate().unwrap().refine.unwrap();
        assert_eq!(c.contraction, 0.5, "pattern-search's default");
        assert_eq!(c.constraint.unwrap().text(), "g1 + g2");
        assert_eq!((c.initial_step, c.min_step), (0.25, 1e-6));
        assert_eq!(JobSpec::try_from(pb::JobSpec::from(&s)).unwrap(), s);
        assert!(zdt1_spec().validate().unwrap().refine.is_none());
    }

    /// NSGA-II's `params.constraint` (Deb's constrained domination) must index an objective
    /// of every stage; set, it reaches the algorithm spec; through protobuf it stays an integer.
    #[test]
    fn nsga2_constraint_index_is_checked_against_every_stage() {
        let t = |c: &str, stages: &str| {
            from_toml(&format!(
                r#"
                name = "c"
                [problem.benchmark]
                name = "constr"
                [[archipelago.islands]]
                algorithm = "nsga2"
                population = 20
                params = {{ constraint = {c} }}
                {stages}
                [stop]
                generations = 3
                "#
            ))
            .unwrap()
        };
        let three = "[[stages]]\nstart_generation = 0\nobjectives = [\"f1\", \"f2\", \"v\"]";
        let s = t("2", three);
        let v = s.validate().unwrap();
        match &v.islands[0].algorithm {
            AlgorithmSpec::Nsga2(p) => assert_eq!(p.constraint, Some(2)),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            JobSpec::try_from(pb::JobSpec::from(&s))
                .unwrap()
                .validate()
                .unwrap()
                .islands[0]
                .algorithm,
            v.islands[0].algorithm
        );
        // The default objectives of constr are f1, f2: index 2 is out of range.
        let e = t("2", "").validate().unwrap_err();
        assert_eq!(e.field, "archipelago.islands[0].params.constraint", "{e}");
        assert!(
            e.message.contains("stage 0 has 2 objectives (f1, f2)"),
            "{e}"
        );
        let two_stages =
            format!("{three}\n[[stages]]\nstart_generation = 2\nobjectives = [\"f1\", \"f2\"]");
        let e = t("2", &two_stages).validate().unwrap_err();
        assert!(e.message.contains("stage 1"), "{e}");
        let e = t("-1", three).validate().unwrap_err();
        assert_eq!(e.field, "archipelago.islands[0].params", "{e}");
    }

    /// Bad `[refine]` values are refused with an error naming the field.
    #[test]
    fn bad_refine_values_name_the_field() {
        let cases: &[(&str, &str, &str)] = &[
            (
                "evaluations = 400\nobjective = 2",
                "refine.objective",
                "out of range",
            ),
            (
                "evaluations = 400\nobjective = 0\nconstraint = 7",
                "refine.constraint",
                "out of range",
            ),
            (
                "evaluations = 400\nobjective = \"f9\"",
                "refine.objective",
                "f9",
            ),
            (
                "evaluations = 400\nobjective = \"\"",
                "refine.objective",
                "missing",
            ),
            (
                "evaluations = 400\nobjective = 0\nconstraint = \"q\"",
                "refine.constraint",
                "q",
            ),
            (
                "evaluations = 0\nobjective = 0",
                "refine.evaluations",
                "> 0",
            ),
            (
                "evaluations = 3\nobjective = 0",
                "refine.evaluations",
                "fewer than one poll",
            ),
            (
                "evaluations = 400\nobjective = 0\nstarts = 0",
                "refine.starts",
                ">= 1",
            ),
            (
                "evaluations = 400\nobjective = 0\nalgorithm = \"cma-es\"",
                "refine.algorithm",
                "pattern-search",
            ),
            (
                "evaluations = 400\nobjective = 0\ninitial_step = 1.5",
                "refine.initial_step",
                "(0, 1]",
            ),
            (
                "evaluations = 400\nobjective = 0\ninitial_step = 0.0",
                "refine.initial_step",
                "(0, 1]",
            ),
            (
                "evaluations = 400\nobjective = 0\nmin_step = 0.5",
                "refine.min_step",
                "initial_step",
            ),
            (
                "evaluations = 400\nobjective = 0\nexpansion = 0.5",
                "refine.expansion",
                ">= 1",
            ),
            (
                "evaluations = 400\nobjective = 0\ncontraction = 1.0",
                "refine.contraction",
                "(0, 1)",
            ),
            (
                "evaluations = 400\nobjective = 0\ncontraction = nan",
                "refine.contraction",
                "finite",
            ),
        ];
        for (body, field, needle) in cases {
            let e = g06_refine_spec(body).unwrap().validate().unwrap_err();
            assert_eq!(&e.field, field, "{body}: {e}");
            assert!(e.to_string().contains(needle), "{body}: {e}");
        }
        // Parse-time errors: a negative index, an unknown key, a missing budget.
        for (body, needle) in [
            ("evaluations = 400\nobjective = -1", "negative"),
            ("evaluations = 400\nobjective = 0\nstep = 0.1", "step"),
            ("objective = 0", "evaluations"),
        ] {
            let e = g06_refine_spec(body).unwrap_err().to_string();
            assert!(e.contains(needle), "{body}: {e}");
        }
        // Async archipelagos have no common end to refine from.
        let mut s = g06_refine_spec("evaluations = 400\nobjective = 0").unwrap();
        s.archipelago.mode = "async".into();
        assert_eq!(s.validate().unwrap_err().field, "refine");
    }

    #[test]
    fn toml_round_trips_through_protobuf() {
        let s = zdt1_spec();
        let p = pb::JobSpec::from(&s);
        let back = JobSpec::try_from(p).unwrap();
        assert_eq!(back, s);
        s.validate().unwrap();
    }

    #[test]
    fn validation_names_the_field() {
        let mut s = zdt1_spec();
        s.archipelago.islands[0].population = 2;
        let e = s.validate().unwrap_err();
        assert_eq!(e.field, "archipelago.islands[0].population", "{e}");
        let mut s = zdt1_spec();
        s.archipelago.islands[0].algorithm = "simplex".into();
        assert_eq!(
            s.validate().unwrap_err().field,
            "archipelago.islands[0].algorithm"
        );
        let mut s = zdt1_spec();
        s.stop.generations = 0;
        assert_eq!(s.validate().unwrap_err().field, "stop.generations");
        let mut s = zdt1_spec();
        s.stages = vec![StageSpec {
            start_generation: 0,
            objectives: vec![],
            ..Default::default()
        }];
        assert_eq!(s.validate().unwrap_err().field, "stages[0].objectives");
        let mut s = zdt1_spec();
        s.stages = vec![StageSpec {
            start_generation: 0,
            objectives: vec!["f1".into(), "f9".into()],
            ..Default::default()
        }];
        assert_eq!(s.validate().unwrap_err().field, "stages[0].objectives[1]");
        let mut s = zdt1_spec();
        let mut b = Bounds::uniform(30, 0.0, 1.0);
        b.lower[3] = 2.0;
        s.problem.bounds = Some(b.clone());
        assert!(s.validate().unwrap_err().to_string().contains("lower[3]"));
        b.lower[3] = f64::NAN;
        s.problem.bounds = Some(b);
        assert!(s.validate().unwrap_err().to_string().contains("lower[3]"));
    }

    #[test]
    fn ascent_tables_round_trip_through_protobuf() {
        let s = from_toml(
            r#"
            seed = 1
            [problem.ascent]
            phase = "acceleration"
            parameter_set = "alpha-phi"
            nodes = 8
            constraints = { q_max_pa = 95000.0, n_a_max_g = 1.0 }
            bounds = { alpha_deg = [0.0, 3.5] }
            [[archipelago.islands]]
            algorithm = "moead"
            population = 24
            params = { decomposition = "pbi", neighbours = 10, preserve_diversity = false }
            [stop]
            generations = 1
            "#,
        )
        .unwrap();
        let p = pb::JobSpec::from(&s);
        match &p.problem.as_ref().unwrap().kind {
            Some(pb::problem_spec::Kind::Ascent(a)) => {
                assert_eq!(a.phase, "acceleration");
                assert_eq!(a.nodes, 8);
                assert_eq!(a.constraints.get("q_max_pa"), Some(&95000.0));
                assert!(a.config_json.contains("alpha_deg"), "{}", a.config_json);
            }
            other => panic!("{other:?}"),
        }
        let back = JobSpec::try_from(p).unwrap();
        assert_eq!(back, s);
        // Unknown simulator settings are refused, naming the section.
        let mut bad = s.clone();
        bad.problem
            .ascent
            .as_mut()
            .unwrap()
            .insert("warp_drive".into(), serde_json::Value::Bool(true));
        let e = bad.validate().unwrap_err();
        assert_eq!(e.field, "problem.ascent", "{e}");
        assert!(e.message.contains("warp_drive"), "{e}");
    }

    /// The caps of `Limits` (defaults documented in limits.rs and docs/reliability.md): each
    /// refusal names the field and the flag that sets the cap.
    #[test]
    fn caps_refuse_oversized_jobs_naming_the_field_and_flag() {
        use crate::limits::Limits;
        let lim = Limits::default();
        let check = |s: &JobSpec, field: &str, needle: &str| {
            let e = s.validate_with(&lim).unwrap_err();
            assert_eq!(e.field, field, "{e}");
            assert!(e.to_string().contains(needle), "{e}");
        };
        let mut s = zdt1_spec();
        s.archipelago.islands[0].population = 20_000;
        check(
            &s,
            "archipelago.islands[0].population",
            "must be <= 10000 (--max-population), got 20000",
        );
        let mut s = zdt1_spec();
        s.archipelago.islands = vec![s.archipelago.islands[0].clone(); 65];
        check(
            &s,
            "archipelago.islands",
            "must have <= 64 islands (--max-islands), got 65",
        );
        let mut s = zdt1_spec();
        s.stop.generations = 1_000_001;
        check(&s, "stop.generations", "(--max-generations), got 1000001");
        let mut s = zdt1_spec();
        s.stop.max_evaluations = 1_000_000_001;
        check(&s, "stop.max_evaluations", "(--max-evaluations)");
        // No explicit budget: population 20 x (generations + 1) = 20 x 1,000,001 > 1e7.
        let small = Limits {
            max_evaluations: 10_000_000,
            ..Limits::default()
        };
        let mut s = zdt1_spec();
        s.stop.generations = 1_000_000;
        let e = s.validate_with(&small).unwrap_err();
        assert_eq!(e.field, "stop.generations", "{e}");
        assert!(e.message.contains("20000020 evaluations"), "{e}");
        // The same job passes with an explicit budget under the cap.
        s.stop.max_evaluations = 10_000;
        s.validate_with(&small).unwrap();
        let mut s = zdt1_spec();
        s.problem.benchmark.as_mut().unwrap().dim = 10_001;
        check(&s, "problem.benchmark.dim", "(--max-dimension), got 10001");
        let mut s = zdt1_spec();
        s.problem.bounds = Some(Bounds::uniform(10_001, 0.0, 1.0));
        check(&s, "problem.bounds.lower", "has 10001 entries");
        // Ascent nodes, nested or not, are capped before the simulator sizes anything.
        let mut a = AscentSpec::new();
        a.insert("phase".into(), serde_json::json!("acceleration"));
        a.insert("nodes".into(), serde_json::json!(1_000_000_000u64));
        let mut s = zdt1_spec();
        s.problem.benchmark = None;
        s.problem.ascent = Some(a);
        check(&s, "problem.ascent.nodes", "(--max-dimension)");
        // A cap below the problem's own dimension refuses it after the build (ZDT1: 30).
        let tiny = Limits {
            max_dimension: 10,
            ..Limits::default()
        };
        let e = zdt1_spec().validate_with(&tiny).unwrap_err();
        assert_eq!(e.field, "problem", "{e}");
        assert!(e.message.contains("dimension 30"), "{e}");
        // More free-form edges than ordered pairs of islands.
        let mut s = zdt1_spec();
        s.archipelago.topology = Topology::FreeForm;
        s.archipelago.edges = vec![
            Edge {
                source: 0,
                destination: 0,
                weight: 1.0,
            };
            3
        ];
        check(&s, "archipelago.edges", "has 3 edges");
        // At the caps, accepted.
        let mut s = zdt1_spec();
        s.archipelago.islands[0].population = 10_000;
        s.stop.generations = 1;
        s.validate_with(&lim).unwrap();
    }

    /// The proto's counts are uint64 (issue #27 item 6: uint32 fields kept the low 32 bits, so
    /// 2^32 + 5 generations ran as 5). A value beyond u32 is refused naming the field: in the
    /// words of the field's cap, with the coordinator's (flag-set) limits, else with u32's bound.
    #[test]
    fn counts_beyond_u32_are_refused_naming_the_field_and_cap() {
        use crate::limits::Limits;
        const HIGH: u64 = 1 << 32;
        let lim = Limits {
            max_generations: 500,
            ..Limits::default()
        };
        let check = |edit: &dyn Fn(&mut pb::JobSpec), field: &str, with: &str, without: &str| {
            let mut p = pb::JobSpec::from(&zdt1_spec());
            edit(&mut p);
            let e = JobSpec::from_pb(p.clone(), Some(&lim)).unwrap_err();
            assert_eq!((e.field.as_str(), e.message.as_str()), (field, with), "{e}");
            let e = JobSpec::try_from(p).unwrap_err();
            assert_eq!(
                (e.field.as_str(), e.message.as_str()),
                (field, without),
                "{e}"
            );
        };
        check(
            &|p| p.stop.as_mut().unwrap().generations = HIGH + 5,
            "stop.generations",
            "must be <= 500 (--max-generations), got 4294967301",
            "must be <= 4294967295, got 4294967301",
        );
        check(
            &|p| p.archipelago.as_mut().unwrap().islands[0].population = HIGH + 20,
            "archipelago.islands[0].population",
            "must be <= 10000 (--max-population), got 4294967316",
            "must be <= 4294967295, got 4294967316",
        );
        check(
            &|p| match &mut p.problem.as_mut().unwrap().kind {
                Some(pb::problem_spec::Kind::Benchmark(b)) => b.n_obj = HIGH + 2,
                other => panic!("{other:?}"),
            },
            "problem.benchmark.n_obj",
            "must be <= 10000 (--max-dimension), got 4294967298",
            "must be <= 4294967295, got 4294967298",
        );
        let migration = |p: &mut pb::JobSpec| {
            p.archipelago
                .as_mut()
                .unwrap()
                .stage_migration
                .push(pb::StageMigration {
                    stage: 1,
                    migration: Some(pb::MigrationPolicy {
                        interval: 1,
                        migrants: HIGH + 1,
                        ..Default::default()
                    }),
                })
        };
        check(
            &migration,
            "archipelago.stage_migration[0].migration.migrants",
            "must be <= 4294967295, got 4294967297",
            "must be <= 4294967295, got 4294967297",
        );
        // u32::MAX itself fits; the caps then refuse it as before.
        let mut p = pb::JobSpec::from(&zdt1_spec());
        p.stop.as_mut().unwrap().generations = u64::from(u32::MAX);
        let s = JobSpec::from_pb(p, Some(&lim)).unwrap();
        let e = s.validate_with(&lim).unwrap_err();
        assert_eq!(e.field, "stop.generations", "{e}");
        assert!(e.message.contains("got 4294967295"), "{e}");
        // Ascent nodes travel whole into the table, where the dimension cap refuses them.
        let mut a = AscentSpec::new();
        a.insert("phase".into(), serde_json::json!("acceleration"));
        a.insert("nodes".into(), serde_json::json!(8));
        let mut s = zdt1_spec();
        s.problem.benchmark = None;
        s.problem.ascent = Some(a);
        let mut p = pb::JobSpec::from(&s);
        match &mut p.problem.as_mut().unwrap().kind {
            Some(pb::problem_spec::Kind::Ascent(a)) => a.nodes = HIGH + 8,
            other => panic!("{other:?}"),
        }
        let e = JobSpec::from_pb(p, Some(&lim))
            .unwrap()
            .validate_with(&lim)
            .unwrap_err();
        assert_eq!(e.field, "problem.ascent.nodes", "{e}");
        assert!(e.message.contains("got 4294967304"), "{e}");
    }

    #[test]
    fn bad_bounds_name_the_entry() {
        let check = |b: Bounds, field: &str, needle: &str| {
            let mut s = zdt1_spec();
            s.problem.bounds = Some(b);
            let e = s.validate().unwrap_err();
            assert_eq!(e.field, field, "{e}");
            assert!(e.message.contains(needle), "{e}");
        };
        let mut b = Bounds::uniform(30, 0.0, 1.0);
        b.upper[4] = f64::INFINITY;
        check(b, "problem.bounds.upper[4]", "must be finite, got inf");
        let mut b = Bounds::uniform(30, 0.0, 1.0);
        b.lower[2] = f64::NAN;
        check(b, "problem.bounds.lower[2]", "must be finite, got NaN");
        let mut b = Bounds::uniform(30, 0.0, 1.0);
        b.lower[3] = 2.0;
        check(
            b,
            "problem.bounds.lower[3]",
            "must be <= upper[3] = 1, got 2",
        );
        let mut b = Bounds::uniform(30, 0.0, 1.0);
        b.upper.pop();
        check(
            b,
            "problem.bounds.upper",
            "has 29 entries but problem.bounds.lower has 30",
        );
        check(
            Bounds {
                lower: vec![],
                upper: vec![],
            },
            "problem.bounds",
            "dimension is 0",
        );
        check(
            Bounds::uniform(3, 0.0, 1.0),
            "problem.bounds",
            "has dimension 3 but the problem has 30",
        );
    }

    #[test]
    fn island_seeds_are_distinct_and_reproducible() {
        assert_eq!(island_seed(1, 0), island_seed(1, 0));
        assert_ne!(island_seed(1, 0), island_seed(1, 1));
        assert_ne!(island_seed(1, 0), island_seed(2, 0));
    }
}
