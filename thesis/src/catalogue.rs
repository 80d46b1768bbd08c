//! The job catalogue (`examples/jobs/thesis/catalogue.toml`): the thesis's cases, their job
//! files, sets and the thesis's own numbers (`[thesis]`, `[case.thesis]`), and the thesis's seeds.
//!
//! Depends on nothing else in this crate.

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The thesis's three seeds (section 7.1).
pub const THESIS_SEEDS: [u64; 3] = [3176319168, 3747925739, 1501949093];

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
