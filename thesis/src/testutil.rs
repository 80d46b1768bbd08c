//! Test helpers shared by the unit tests of the crate's modules (a temporary directory, a
//! small catalogue, an acceleration job). Depends on [`crate::catalogue`] only.

use crate::catalogue::Catalogue;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes the temporary directories of one test process.
static NEXT_DIR: AtomicU64 = AtomicU64::new(0);

/// A temporary directory removed on drop.
pub(crate) struct TempDir(pub PathBuf);

impl TempDir {
    pub(crate) fn new(tag: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!(
            "ascent-repro-test-{tag}-{}-{}",
            std::process::id(),
            NEXT_DIR.fetch_add(1, Ordering::Relaxed)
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
