//! The experiment file of `ascent experiment` ([`crate::experiment`]): parsed and checked into
//! an [`Experiment`] (the base job, the variants' overrides, seeds, budget, baseline, levels)
//! and planned as variant x seed jobs ([`Experiment::plan`]).
//!
//! Must never: panic on a bad file (every error names the field or the variant).

use anyhow::{anyhow, bail, Context, Result};
use ascent_spec::{self as spec, JobSpec};
use ascent_thesis::plan::{self, PlannedJob};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Command-line replacements of the file's `seeds` and `budget`.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    pub seeds: Option<Vec<u64>>,
    pub budget: Option<u64>,
}

/// The experiment file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    base: Option<toml::Value>,
    seeds: Option<Vec<toml::Value>>,
    budget: Option<toml::Value>,
    baseline: Option<String>,
    #[serde(default)]
    hv_levels: Vec<f64>,
    #[serde(default)]
    alpha: Option<f64>,
    #[serde(default, rename = "variant")]
    variants: Vec<toml::Table>,
}

/// One variant: its name, the job keys it overrides, and its job at seed 0 (checked).
#[derive(Debug, Clone)]
pub struct Variant {
    pub name: String,
    pub description: String,
    /// The overriding keys, as written (for the report).
    pub overrides: toml::Table,
    /// The variant's job before the seed is set (name, budget and generations applied).
    pub job: JobSpec,
}

/// A parsed and checked experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub path: PathBuf,
    pub name: String,
    pub description: String,
    /// Where the base job came from: the file path, or `inline`.
    pub base_source: String,
    pub seeds: Vec<u64>,
    /// Evaluations per run.
    pub budget: u64,
    pub baseline: String,
    pub hv_levels: Vec<f64>,
    /// Significance level of the reported tests (default 0.05).
    pub alpha: f64,
    pub variants: Vec<Variant>,
}

/// Keys a variant may not set: the experiment sets them.
const RESERVED: [(&str, &str); 3] = [
    ("seed", "the seeds are the experiment's `seeds`"),
    ("stop.generations", "the experiment's `budget` sets it"),
    ("stop.max_evaluations", "the experiment's `budget` sets it"),
];

/// Merges `over` into `base`: tables key by key (recursively), any other value replaced.
pub fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Every leaf of a table with its key path (`["archipelago", "migration", "interval"]`), a
/// non-table value or an empty table being a leaf, in key order.
fn leaves(t: &toml::Table) -> Vec<(Vec<String>, toml::Value)> {
    let mut out = Vec::new();
    for (k, v) in t {
        match v {
            toml::Value::Table(inner) if !inner.is_empty() => {
                for (mut path, leaf) in leaves(inner) {
                    path.insert(0, k.clone());
                    out.push((path, leaf));
                }
            }
            _ => out.push((vec![k.clone()], v.clone())),
        }
    }
    out
}

/// The table holding only `value` at `path`: `{a = {b = value}}`.
fn single_key(path: &[String], value: &toml::Value) -> toml::Table {
    let mut v = value.clone();
    for k in path.iter().rev() {
        let mut t = toml::Table::new();
        t.insert(k.clone(), v);
        v = toml::Value::Table(t);
    }
    match v {
        toml::Value::Table(t) => t,
        _ => toml::Table::new(),
    }
}

/// The overrides of a variant as `dotted.key = value` lines (values in inline TOML).
pub fn override_lines(t: &toml::Table) -> Vec<String> {
    leaves(t)
        .into_iter()
        .map(|(path, v)| format!("{} = {v}", path.join(".")))
        .collect()
}

/// Whether `path` (dotted) is set in `t`.
fn has_path(t: &toml::Table, path: &str) -> bool {
    let mut cur = t;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        match cur.get(*p) {
            None => return false,
            Some(_) if i + 1 == parts.len() => return true,
            Some(toml::Value::Table(inner)) => cur = inner,
            Some(_) => return false,
        }
    }
    false
}

/// A job from a TOML table (the job file format), errors as `spec::from_toml`'s.
fn job_from_table(t: &toml::Table) -> std::result::Result<JobSpec, String> {
    let text = toml::to_string(t).map_err(|e| e.to_string())?;
    spec::from_toml(&text)
}

/// The first line of a TOML parse error that says what is wrong (the rest is a snippet of
/// the generated text, which the user did not write).
fn toml_reason(e: &str) -> String {
    e.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .filter(|l| !l.starts_with("TOML parse error") && !l.starts_with('|'))
        .filter(|l| !l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .collect::<Vec<_>>()
        .join("; ")
}

/// A seed of `seeds`: a non-negative integer, or a decimal string for seeds above 2^63 - 1.
fn parse_seed(v: &toml::Value, k: usize) -> Result<u64> {
    match v {
        toml::Value::Integer(i) if *i >= 0 => Ok(*i as u64),
        toml::Value::String(s) => s
            .trim()
            .parse::<u64>()
            .map_err(|_| anyhow!("seeds[{k}]: \"{s}\" is not an integer in [0, 2^64)")),
        other => bail!("seeds[{k}]: {other} is not a seed (a non-negative integer)"),
    }
}

/// Total population of a job's islands.
pub fn total_population(job: &JobSpec) -> u64 {
    job.archipelago
        .islands
        .iter()
        .map(|i| u64::from(i.population))
        .sum()
}

/// The generations that spend `budget` evaluations at `population` per generation after
/// the initial population: ceil(budget / population) (at least 1). The budget stops the run at
/// the first generation whose evaluations reach it, which this never cuts short when every
/// generation evaluates the whole population.
pub fn generations_for(budget: u64, population: u64) -> u32 {
    let p = population.max(1);
    (budget.div_ceil(p)).clamp(1, u64::from(u32::MAX)) as u32
}

impl Experiment {
    pub fn load(path: &Path, over: &Overrides) -> Result<Experiment> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the experiment file {}", path.display()))?;
        Self::parse_with(&text, path, over)
    }

    /// Parses and checks an experiment; `path` locates a base job given as a path.
    #[cfg(test)]
    pub fn parse(text: &str, path: &Path) -> Result<Experiment> {
        Self::parse_with(text, path, &Overrides::default())
    }

    /// [`Experiment::parse`] with the seeds and budget of `over` where given.
    pub fn parse_with(text: &str, path: &Path, over: &Overrides) -> Result<Experiment> {
        let at = path.display();
        let mut f: ExperimentFile =
            toml::from_str(text).map_err(|e| anyhow!("{at}: {}", toml_reason(&e.to_string())))?;
        if let Some(s) = &over.seeds {
            f.seeds = Some(
                s.iter()
                    .map(|&s| toml::Value::String(s.to_string()))
                    .collect(),
            );
        }
        if let Some(b) = over.budget {
            let b = i64::try_from(b).map_err(|_| anyhow!("--budget {b}: too large"))?;
            f.budget = Some(toml::Value::Integer(b));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let name = f
            .name
            .clone()
            .or_else(|| {
                path.file_stem()
                    .and_then(|s| s.to_str())
                    .map(str::to_string)
            })
            .unwrap_or_else(|| "experiment".into());
        // Base job.
        let (base, base_source) = match &f.base {
            None => bail!("{at}: `base` is missing: give a job file (base = \"job.toml\") or an inline [base] table"),
            Some(toml::Value::String(p)) => {
                let bp = dir.join(p);
                let t = std::fs::read_to_string(&bp).with_context(|| {
                    format!("{at}: base: cannot read the job file {}", bp.display())
                })?;
                let table: toml::Table = toml::from_str(&t).map_err(|e| {
                    anyhow!("{at}: base: {}: {}", bp.display(), toml_reason(&e.to_string()))
                })?;
                (table, p.clone())
            }
            Some(toml::Value::Table(t)) => (t.clone(), "inline".to_string()),
            Some(other) => bail!(
                "{at}: base: expected a job file path or a table, found {}",
                other.type_str()
            ),
        };
        job_from_table(&base).map_err(|e| anyhow!("{at}: base: {}", toml_reason(&e)))?;
        // Seeds, budget, baseline.
        let seeds = match &f.seeds {
            None => bail!("{at}: `seeds` is missing (e.g. seeds = [1, 2, 3, 4, 5])"),
            Some(v) if v.is_empty() => bail!("{at}: seeds: no seed given"),
            Some(v) => v
                .iter()
                .enumerate()
                .map(|(k, s)| parse_seed(s, k).map_err(|e| anyhow!("{at}: {e}")))
                .collect::<Result<Vec<u64>>>()?,
        };
        for (k, s) in seeds.iter().enumerate() {
            if seeds[..k].contains(s) {
                bail!("{at}: seeds: {s} appears twice");
            }
        }
        let budget = match &f.budget {
            None => {
                bail!("{at}: `budget` is missing: the evaluations per run (e.g. budget = 10000)")
            }
            Some(toml::Value::Integer(b)) if *b > 0 => *b as u64,
            Some(other) => bail!("{at}: budget: {other} is not a positive number of evaluations"),
        };
        for (k, l) in f.hv_levels.iter().enumerate() {
            if !l.is_finite() {
                bail!("{at}: hv_levels[{k}]: {l} is not a finite hypervolume");
            }
        }
        let alpha = f.alpha.unwrap_or(0.05);
        if !(alpha > 0.0 && alpha < 1.0) {
            bail!("{at}: alpha: {alpha} is not a significance level in (0, 1)");
        }
        if f.variants.is_empty() {
            bail!("{at}: no [[variant]]: an experiment compares at least one variant with its baseline");
        }
        // Variants.
        let mut variants: Vec<Variant> = Vec::new();
        for (k, v) in f.variants.iter().enumerate() {
            let vname = match v.get("name") {
                Some(toml::Value::String(s)) if !s.trim().is_empty() => s.trim().to_string(),
                Some(_) => bail!("{at}: variant {}: `name` must be a non-empty string", k + 1),
                None => bail!("{at}: variant {}: no `name`", k + 1),
            };
            let who = format!("{at}: variant `{vname}`");
            if let Some(o) = variants
                .iter()
                .find(|o| o.name == vname || plan::run_key(&o.name, 0) == plan::run_key(&vname, 0))
            {
                bail!(
                    "{who}: the name is taken (by variant `{}`; names must differ in letters, digits, `.`, `_` or `-`)",
                    o.name
                );
            }
            let description = match v.get("description") {
                None => String::new(),
                Some(toml::Value::String(s)) => s.clone(),
                Some(_) => bail!("{who}: `description` must be a string"),
            };
            let mut overrides = v.clone();
            overrides.remove("name");
            overrides.remove("description");
            for (key, why) in RESERVED {
                if has_path(&overrides, key) {
                    bail!("{who}: `{key}` cannot be set by a variant ({why})");
                }
            }
            let mut merged = base.clone();
            merge(&mut merged, &overrides);
            let mut job = match job_from_table(&merged) {
                Ok(j) => j,
                Err(e) => {
                    // Name the key: the first override that fails on its own.
                    let culprit = leaves(&overrides).into_iter().find_map(|(path, v)| {
                        let mut m = base.clone();
                        merge(&mut m, &single_key(&path, &v));
                        job_from_table(&m).err().map(|e| (path.join("."), e))
                    });
                    match culprit {
                        Some((p, e)) => bail!("{who}: `{p}`: {}", toml_reason(&e)),
                        None => bail!("{who}: {}", toml_reason(&e)),
                    }
                }
            };
            let population = total_population(&job);
            if budget < population {
                bail!(
                    "{who}: budget {budget} is below the {population} evaluations of the initial population; give at least a few generations' worth"
                );
            }
            apply_budget(&mut job, budget);
            job.name = format!("{name}-{vname}");
            job.validate()
                .map_err(|e| anyhow!("{who}: the job is invalid: {e}"))?;
            if job.reference_point.is_empty() {
                bail!(
                    "{who}: `reference_point` is empty: with an automatic reference point every run's hypervolume is against its own point and the runs cannot be compared; set reference_point in the base job"
                );
            }
            variants.push(Variant {
                name: vname,
                description,
                overrides,
                job,
            });
        }
        let baseline = match &f.baseline {
            None => bail!(
                "{at}: `baseline` is missing: name the variant the others are compared with (one of {})",
                names(&variants)
            ),
            Some(b) => b.clone(),
        };
        let Some(base_variant) = variants.iter().find(|v| v.name == baseline) else {
            bail!(
                "{at}: baseline `{baseline}` is not a variant (variants: {})",
                names(&variants)
            );
        };
        let objectives = |j: &JobSpec| j.stages.last().map(|s| s.objectives.clone());
        for v in &variants {
            if v.job.reference_point != base_variant.job.reference_point {
                bail!(
                    "{at}: variant `{}`: reference_point {:?} differs from the baseline's {:?}: hypervolumes against different points cannot be compared",
                    v.name, v.job.reference_point, base_variant.job.reference_point
                );
            }
            if objectives(&v.job) != objectives(&base_variant.job) {
                bail!(
                    "{at}: variant `{}`: the final stage's objectives differ from the baseline's: their hypervolumes cannot be compared",
                    v.name
                );
            }
        }
        Ok(Experiment {
            path: path.to_path_buf(),
            name,
            description: f.description.unwrap_or_default(),
            base_source,
            seeds,
            budget,
            baseline,
            hv_levels: f.hv_levels,
            alpha,
            variants,
        })
    }

    /// The jobs: every variant at every seed, variant by variant.
    pub fn plan(&self) -> Vec<PlannedJob> {
        let mut v = Vec::new();
        for var in &self.variants {
            for &seed in &self.seeds {
                let mut job = var.job.clone();
                job.seed = seed;
                job.name = format!("{}-{}-{seed}", self.name, var.name);
                v.push(PlannedJob {
                    case: var.name.clone(),
                    seed,
                    hash: spec::spec_hash(&job),
                    compute_hash: spec::compute_hash(&job),
                    spec: job,
                });
            }
        }
        v
    }
}

/// `experiment-<name>`, the name's characters other than letters, digits, `.`, `_` and `-`
/// replaced by `_` (as in the stored runs' directory names).
pub fn default_out(name: &str) -> String {
    let key = plan::run_key(name, 0);
    format!("experiment-{}", key.strip_suffix("-0").unwrap_or(&key))
}

fn names(v: &[Variant]) -> String {
    v.iter()
        .map(|v| format!("`{}`", v.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Sets the budget: `stop.max_evaluations` and the generations it takes ([`generations_for`]),
/// the stages scaled with them.
pub fn apply_budget(job: &mut JobSpec, budget: u64) {
    let g = generations_for(budget, total_population(job));
    plan::scale_generations(job, g);
    job.stop.max_evaluations = budget;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An inline base job: two NSGA-II islands of 20 on ZDT1.
    const BASE: &str = r#"
[base]
name = "zdt1"
seed = 1
reference_point = [11.0, 11.0]
[base.problem.benchmark]
name = "zdt1"
[base.archipelago]
topology = "unconnected"
[[base.archipelago.islands]]
algorithm = "nsga2"
population = 20
[[base.archipelago.islands]]
algorithm = "nsga2"
population = 20
[base.stop]
generations = 10
"#;

    fn file(body: &str) -> String {
        format!("{body}\n{BASE}")
    }

    fn parse(text: &str) -> Result<Experiment> {
        Experiment::parse(text, Path::new("/nonexistent/exp.toml"))
    }

    const GOOD: &str = r#"
name = "t"
seeds = [1, 2, 3]
budget = 400
baseline = "plain"
hv_levels = [100.0]
[[variant]]
name = "plain"
[[variant]]
name = "ring"
archipelago.topology = "ring"
archipelago.migration = { interval = 2, migrants = 2 }
[[variant]]
name = "one"
description = "one island of 40"
archipelago.islands = [{ algorithm = "nsga2", population = 40 }]
"#;

    /// Variants merge into the base; the budget sets max_evaluations and the generations per
    /// total population; the plan is variant x seed with distinct spec hashes.
    #[test]
    fn variants_merge_and_the_budget_sets_generations() {
        let e = parse(&file(GOOD)).unwrap_or_else(|e| panic!("{e:#}"));
        assert_eq!(e.seeds, vec![1, 2, 3]);
        assert_eq!(e.variants.len(), 3);
        let ring = &e.variants[1].job;
        assert_eq!(ring.archipelago.islands.len(), 2);
        assert_eq!(ring.archipelago.migration.interval, 2);
        assert_eq!(ring.archipelago.migration.selection, "best");
        assert_eq!(ring.stop.max_evaluations, 400);
        assert_eq!(ring.stop.generations, 10);
        let one = &e.variants[2].job;
        assert_eq!(one.archipelago.islands.len(), 1);
        assert_eq!(one.stop.generations, 10);
        assert_eq!(e.variants[2].description, "one island of 40");
        let plan = e.plan();
        assert_eq!(plan.len(), 9);
        assert_eq!(plan[3].case, "ring");
        assert_eq!(plan[3].spec.seed, 1);
        assert_eq!(plan[3].spec.name, "t-ring-1");
        let mut hashes: Vec<&str> = plan.iter().map(|j| j.hash.as_str()).collect();
        hashes.sort_unstable();
        hashes.dedup();
        assert_eq!(hashes.len(), 9);
        // Command-line seeds and budget replace the file's.
        let o = Experiment::parse_with(
            &file(GOOD),
            Path::new("/nonexistent/exp.toml"),
            &Overrides {
                seeds: Some(vec![9]),
                budget: Some(80),
            },
        )
        .unwrap();
        assert_eq!(o.seeds, vec![9]);
        assert_eq!(o.variants[2].job.stop.generations, 2);
        assert_eq!(o.plan().len(), 3);
        // The same file plans the same hashes (resumable).
        let again = parse(&file(GOOD)).unwrap().plan();
        assert_eq!(again[4].hash, plan[4].hash);
        assert_eq!(generations_for(401, 40), 11);
        assert_eq!(default_out("zdt1 / ring"), "experiment-zdt1___ring");
        assert_eq!(generations_for(10, 40), 1);
    }

    fn err(text: &str) -> String {
        format!("{:#}", parse(text).expect_err("should fail"))
    }

    /// Bad input names the field or variant, and never panics.
    #[test]
    fn bad_input_names_the_field() {
        let e = err(&file(&GOOD.replace(
            "archipelago.topology = \"ring\"",
            "archipelago.topolgy = \"ring\"",
        )));
        assert!(
            e.contains("variant `ring`")
                && e.contains("archipelago.topolgy")
                && e.contains("unknown field"),
            "{e}"
        );
        let e = err(&file(&GOOD.replace("seeds = [1, 2, 3]", "seeds = []")));
        assert!(e.contains("seeds: no seed given"), "{e}");
        let e = err(&file(&GOOD.replace("seeds = [1, 2, 3]\n", "")));
        assert!(e.contains("`seeds` is missing"), "{e}");
        let e = err(&file(
            &GOOD.replace("baseline = \"plain\"", "baseline = \"none\""),
        ));
        assert!(e.contains("baseline `none` is not a variant"), "{e}");
        let e = err(&file(&GOOD.replace("interval = 2", "interval = 0")));
        assert!(e.contains("variant `ring`: the job is invalid"), "{e}");
        let e = err(&file(
            &GOOD.replace("name = \"ring\"", "name = \"ring\"\nseed = 4"),
        ));
        assert!(e.contains("`seed` cannot be set by a variant"), "{e}");
        let e = err(&file(&GOOD.replace(
            "name = \"ring\"",
            "name = \"ring\"\nstop.max_evaluations = 4",
        )));
        assert!(e.contains("`stop.max_evaluations` cannot be set"), "{e}");
        let e = err(&file(&GOOD.replace("name = \"one\"", "name = \"plain\"")));
        assert!(e.contains("the name is taken"), "{e}");
        let e = err(&file(&GOOD.replace("budget = 400", "budget = -3")));
        assert!(e.contains("budget: -3"), "{e}");
        let e = err(&file(&GOOD.replace("budget = 400", "budget = 30")));
        assert!(
            e.contains("variant `plain`: budget 30 is below the 40 evaluations"),
            "{e}"
        );
        let e = err(&file(&GOOD.replace("budget = 400", "budgte = 400")));
        assert!(e.contains("unknown field `budgte`"), "{e}");
        let e = err(&file(&GOOD.replace("seeds = [1, 2, 3]", "seeds = [1, -2]")));
        assert!(e.contains("seeds[1]"), "{e}");
        let e = err(&file(&GOOD.replace(
            "name = \"ring\"",
            "name = \"ring\"\nreference_point = [5.0, 5.0]",
        )));
        assert!(e.contains("differs from the baseline"), "{e}");
        let e = err(GOOD);
        assert!(e.contains("`base` is missing"), "{e}");
        let e = err(&format!("base = \"missing.toml\"\n{GOOD}"));
        assert!(e.contains("cannot read the job file"), "{e}");
    }
}
