//! The plan: which cases and seeds are selected ([`Selection`]) and the job each one submits
//! ([`PlannedJob`], [`plan_job`]), with the spec hashes that identify it.
//!
//! Depends on [`crate::catalogue`].

use crate::catalogue::{Case, Catalogue, THESIS_SEEDS};
use anyhow::{anyhow, bail, Context, Result};
use ascent_spec::{self as spec, JobSpec};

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
    /// The selection of `ascent reproduce`'s flags: `quick` (set `quick`), else `all` (set
    /// `standard`), else `set`, else only the `cases`; `seeds` as [`parse_seeds`] reads them
    /// (default: the thesis's three, or its first with `quick`).
    pub fn choose(
        set: Option<&str>,
        all: bool,
        quick: bool,
        cases: &[String],
        seeds: Option<&str>,
    ) -> Result<Selection> {
        let set = if quick {
            Some("quick".to_string())
        } else if all {
            Some("standard".to_string())
        } else if let Some(s) = set {
            Some(s.to_string())
        } else if cases.is_empty() {
            bail!("choose what to run: --set NAME, --all, --quick or --case ID");
        } else {
            None
        };
        let seeds = match seeds {
            Some(s) => parse_seeds(s)?,
            None if quick => vec![THESIS_SEEDS[0]],
            None => THESIS_SEEDS.to_vec(),
        };
        Ok(Selection {
            set,
            quick,
            seeds,
            cases: cases.to_vec(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{catalogue_in, TempDir, ACC_JOB};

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
