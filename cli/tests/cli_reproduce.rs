//! `ascent reproduce` end to end on a real local coordinator with two real workers: a small
//! catalogue where two cases fly the same job file. The computation is run once per seed and
//! stored for both cases (the copy names the case that ran it), a case with another job runs on
//! its own, a rerun reuses everything, and the report marks the shared wall time.

use std::path::{Path, PathBuf};
use std::process::Command;

fn ascent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
}

fn dir(test: &str) -> PathBuf {
    // Under the build's own temp dir (reused by every run), not the system's (issue #29).
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-reproduce-{test}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A short acceleration-phase job (21 or 28 individuals, 3 generations: 84 or 112 evaluations).
fn job(population: u32) -> String {
    format!(
        "name = \"t\"\nseed = 1\n[problem.ascent]\nphase = \"acceleration\"\n\
         parameter_set = \"alpha-phi\"\nnodes = 6\n[[archipelago.islands]]\n\
         algorithm = \"moead\"\npopulation = {population}\n[stop]\ngenerations = 3\n"
    )
}

fn catalogue(d: &Path) -> PathBuf {
    std::fs::write(d.join("same.toml"), job(21)).unwrap();
    std::fs::write(d.join("other.toml"), job(28)).unwrap();
    let mut text = String::from("[thesis]\ncpu_hours_per_run = 25.0\n");
    for (id, file) in [("A", "same.toml"), ("B", "same.toml"), ("C", "other.toml")] {
        text.push_str(&format!(
            "[[case]]\nid = \"{id}\"\nfile = \"{file}\"\nsets = [\"standard\"]\n\
             group = \"control-nodes\"\nsource = \"test\"\n"
        ));
    }
    let p = d.join("catalogue.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn stored(out: &Path, case: &str, seed: u64) -> serde_json::Value {
    let p = out
        .join("runs")
        .join(format!("{case}-{seed}"))
        .join("result.json");
    let t = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&t).unwrap()
}

#[test]
fn cases_flying_the_same_job_share_one_run() {
    let d = dir("share");
    let cat = catalogue(&d);
    let out = d.join("out");
    let run = |extra: &[&str]| {
        let o = ascent()
            .args(["reproduce", "--all", "--seeds", "7"])
            .arg("--catalogue")
            .arg(&cat)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "reproduce failed:\n{err}");
        err
    };
    let err = run(&[]);
    assert!(
        err.contains("B seed 7: the same computation as A"),
        "no sharing reported:\n{err}"
    );
    let (a, b, c) = (
        stored(&out, "A", 7),
        stored(&out, "B", 7),
        stored(&out, "C", 7),
    );
    for r in [&a, &b, &c] {
        assert_eq!(r["state"], "succeeded");
    }
    assert!(a.get("shared_from").is_none());
    assert!(c.get("shared_from").is_none());
    assert_eq!(b["shared_from"], "A");
    assert_eq!(b["case"], "B");
    assert_eq!(b["spec"]["name"], "B-7");
    assert_ne!(b["spec_hash"], a["spec_hash"]);
    // The same run: one job id, the same final population and evaluations.
    assert_eq!(b["job_id"], a["job_id"]);
    assert_eq!(b["individuals"], a["individuals"]);
    assert_eq!(a["evaluations"], 84);
    assert_eq!(c["evaluations"], 112);
    assert_ne!(c["job_id"], a["job_id"]);

    // A rerun runs nothing.
    let err = run(&["--dry-run"]);
    assert!(
        err.contains(
            "3 jobs selected: 3 stored and reused, 0 shared with another case's run, 0 to run"
        ),
        "{err}"
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        report.contains("run of A"),
        "report does not mark B's wall time"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// --max-jobs counts computations: with one allowed, A runs and B (the same computation) is
/// stored from it, C waits for the next invocation.
#[test]
fn max_jobs_counts_computations() {
    let d = dir("max");
    let cat = catalogue(&d);
    let out = d.join("out");
    let o = ascent()
        .args(["reproduce", "--all", "--seeds", "7", "--max-jobs", "1"])
        .arg("--catalogue")
        .arg(&cat)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(stored(&out, "B", 7)["shared_from"], "A");
    assert!(!out.join("runs").join("C-7").exists(), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}
