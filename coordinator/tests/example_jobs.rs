//! Every job file shipped under `examples/jobs/` (the thesis catalogue included) parses and
//! passes the coordinator's own validation, so that a spec or simulator change that breaks a
//! shipped job fails here rather than in a user's `ascent submit` or `ascent reproduce`.

use ascent_coordinator::spec::from_toml;
use std::path::{Path, PathBuf};

fn job_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            job_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml")
            && p.file_name().is_some_and(|n| n != "catalogue.toml")
        {
            out.push(p);
        }
    }
}

#[test]
fn every_example_job_file_validates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/jobs");
    let mut files = Vec::new();
    job_files(&root, &mut files);
    assert!(
        files.len() >= 60,
        "expected the examples and the thesis catalogue, found {} files",
        files.len()
    );
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        match from_toml(&text)
            .map_err(|e| e.to_string())
            .and_then(|s| s.validate().map_err(|e| e.to_string()))
        {
            Ok(_) => {}
            Err(e) => failures.push(format!("{}: {e}", f.display())),
        }
    }
    assert!(
        failures.is_empty(),
        "invalid job files:\n{}",
        failures.join("\n")
    );
}

/// Every case of the thesis catalogue names a job file that exists.
#[test]
fn thesis_catalogue_files_exist() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/jobs/thesis");
    let text = std::fs::read_to_string(dir.join("catalogue.toml")).expect("catalogue.toml");
    let cat: toml::Value = toml::from_str(&text).expect("catalogue.toml parses");
    let cases = cat
        .get("case")
        .and_then(|c| c.as_array())
        .expect("[[case]] entries");
    assert!(cases.len() >= 60, "{} cases", cases.len());
    for c in cases {
        let id = c.get("id").and_then(|v| v.as_str()).expect("case id");
        let file = c.get("file").and_then(|v| v.as_str()).expect("case file");
        assert!(dir.join(file).is_file(), "case {id}: {file} missing");
    }
}
