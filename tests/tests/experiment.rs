//! `ascent experiment` end to end against a real coordinator with two real workers (processes):
//! three variants of a ZDT1 archipelago (isolated islands, a ring with migration, one island of
//! the same total size) x three seeds at a budget of 1,800 evaluations. The first run stores nine
//! runs and writes EXPERIMENT.md (the table with p-values and the plain statement that nothing
//! can be significant with three seeds) and the figure; a second run runs nothing (resumed);
//! `--dry-run` lists the plan; an edited variant reruns that variant only (on the local
//! coordinator and workers the command starts itself). Bad files fail with messages naming the
//! field, before anything runs.

use ascent_e2e::{bin, zdt1_toml, Cluster, TestDir};
use std::path::Path;
use std::process::{Command, Output};
use std::time::Instant;

/// The base job: ZDT1 (10 variables) with a fixed reference point, three NSGA-II islands of 20.
fn base_job() -> String {
    zdt1_toml(
        "name = \"zdt1\"\nseed = 1\nreference_point = [11.0, 11.0]",
        10,
        &[("nsga2", 20), ("nsga2", 20), ("nsga2", 20)],
        "",
        10,
    )
}

const EXPERIMENT: &str = r#"
name = "e2e"
description = "Migration on a ring of three NSGA-II islands on ZDT1."
seeds = [11, 12, 13]
budget = 1800
baseline = "isolated"
hv_levels = [100.0, 1000.0]
base = "base.toml"

[[variant]]
name = "isolated"
archipelago.topology = "unconnected"

[[variant]]
name = "ring"
archipelago.topology = "ring"
archipelago.migration = { interval = 3, migrants = 2, selection = "best", replacement = "worst" }

[[variant]]
name = "one-island"
archipelago.islands = [{ algorithm = "nsga2", population = 60 }]
"#;

fn ascent(args: &[&str], file: &Path, out: &Path, url: Option<&str>) -> Output {
    let mut c = Command::new(bin("ascent"));
    c.arg("experiment")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(args);
    for v in ["ASCENT_COORDINATOR", "ASCENT_TOKEN", "ASCENT_TOKEN_FILE"] {
        c.env_remove(v);
    }
    if let Some(u) = url {
        c.args(["--coordinator", u]);
    }
    c.output().expect("run ascent experiment")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn experiment_runs_resumes_and_reports() {
    let dir = TestDir::new("experiment");
    dir.file("base.toml", &base_job());
    let file = dir.file("exp.toml", EXPERIMENT);
    let out = dir.0.join("out");
    let cluster = Cluster::start(2, 1, &[]).await;
    let url = cluster.coordinator.url();

    // The plan, before anything is stored: 9 runs, each listed with its hash, all to run.
    let o = ascent(&["--dry-run"], &file, &out, None);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert_eq!(
        err.matches("-> to run (nothing stored)").count(),
        9,
        "{err}"
    );
    assert!(
        err.contains(
            "ring           seed         12:   30 generations, budget 1800 evaluations, spec "
        ),
        "{err}"
    );
    assert!(err.contains("3 variants x 3 seeds = 9 runs of 1800 evaluations: 0 stored and reused, 0 shared with another variant's run, 9 to run"), "{err}");
    assert!(!out.join("runs").exists(), "a dry run stored something");

    let t0 = Instant::now();
    let o = ascent(&[], &file, &out, Some(&url));
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    eprintln!("first run: {:.1} s", t0.elapsed().as_secs_f64());
    for v in ["isolated", "ring", "one-island"] {
        for s in [11, 12, 13] {
            let p = out
                .join("runs")
                .join(format!("{v}-{s}"))
                .join("result.json");
            let r: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            assert_eq!(r["state"], "succeeded", "{}", p.display());
            // Equal evaluations: the budget stops every variant at 1,800.
            assert_eq!(r["evaluations"], 1800, "{}", p.display());
            assert_eq!(r["spec"]["stop"]["max_evaluations"], 1800);
            assert!(!r["evaluation_history"].as_array().unwrap().is_empty());
        }
    }
    let ring: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("runs/ring-11/result.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(ring["migration_edges"].as_array().unwrap().len(), 3);

    let md = std::fs::read_to_string(out.join("EXPERIMENT.md")).unwrap();
    for needle in [
        "# Experiment `e2e`",
        "## Union hypervolume at E\\* = 1800 evaluations",
        "| variant | islands | population | seeds | mean | sd | min | max | U | p | A12 / r | vs baseline |",
        "| `isolated` | 3 | 60 | 3 |",
        "| `one-island` | 1 | 60 | 3 |",
        "baseline",
        // Three seeds against three: the exact test cannot go below p = 0.1, and says so.
        "With 3 seeds per variant no difference can be significant at 0.05",
        "with 3 against 3 seeds no p below 0.100 is possible",
        "## Evaluations to reach a union hypervolume",
        "| 1000 | `ring` | 0/3 | never |",
        "strictly feasible share",
        "migrants offered / accepted per run",
        "| `isolated` | 100.0 % | 3/3 |",
    ] {
        assert!(md.contains(needle), "EXPERIMENT.md lacks {needle:?}:\n{md}");
    }
    // One test line per compared variant and measure, with U and p (0.1 at best).
    let p_cells: Vec<f64> = md
        .lines()
        .filter(|l| l.contains("not significant"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let k = cells
                .iter()
                .position(|c| c.contains("not significant"))
                .unwrap();
            // "0.100 (Holm 0.100)": the comparison's p, then Holm's over the family.
            assert!(cells[k - 2].contains("(Holm "), "{l}");
            let p = cells[k - 2].split_whitespace().next().unwrap();
            p.parse::<f64>().unwrap_or_else(|_| panic!("p cell in {l}"))
        })
        .collect();
    assert!(p_cells.len() >= 2, "{md}");
    assert!(
        p_cells.iter().all(|p| (0.1..=1.0).contains(p)),
        "{p_cells:?}"
    );
    assert!(!md.contains("**significant**"), "{md}");
    let svg = std::fs::read_to_string(out.join("hypervolume.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("one-island (3 seeds)"));
    assert!(out.join("hypervolume.png").is_file());
    assert!(std::fs::read_to_string(out.join("hypervolume-bands.csv"))
        .unwrap()
        .starts_with("variant,evaluations,min,mean,max\nisolated,"));

    // Resumed: nothing runs again; the dry run says every run is stored.
    let o = ascent(&[], &file, &out, Some(&url));
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("9 stored and reused, 0 shared with another variant's run, 0 to run"),
        "{err}"
    );
    assert!(!err.contains("submitting"), "{err}");
    let o = ascent(&["--dry-run"], &file, &out, None);
    assert_eq!(stderr(&o).matches("-> stored, reused").count(), 9);

    // An edited variant is another spec: only its three runs are to run.
    let edited = dir.file(
        "exp.toml",
        &EXPERIMENT.replace("interval = 3, migrants = 2", "interval = 3, migrants = 3"),
    );
    let o = ascent(&["--dry-run"], &edited, &out, None);
    let err = stderr(&o);
    assert!(
        err.contains("6 stored and reused, 0 shared with another variant's run, 3 to run"),
        "{err}"
    );
    assert_eq!(
        err.matches("-> to run (the stored run is of another spec")
            .count(),
        3,
        "{err}"
    );
    // Run without --coordinator: the local coordinator and two workers that `ascent
    // experiment` starts itself run the three, the other six stay as stored.
    let job_id = |v: &str| -> serde_json::Value {
        let p = out.join("runs").join(v).join("result.json");
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(p).unwrap()).unwrap()
            ["job_id"]
            .clone()
    };
    let (ring_before, isolated_before) = (job_id("ring-12"), job_id("isolated-12"));
    drop(cluster);
    let o = ascent(&[], &edited, &out, None);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("experiment: local coordinator at"), "{err}");
    assert_eq!(err.matches(": succeeded in ").count(), 3, "{err}");
    assert_ne!(job_id("ring-12"), ring_before);
    assert_eq!(job_id("isolated-12"), isolated_before);
    let md = std::fs::read_to_string(out.join("EXPERIMENT.md")).unwrap();
    assert!(md.contains("9 of 9 runs stored"), "{md}");
    assert!(md.contains("archipelago.migration.migrants = 3"), "{md}");
}

/// Bad files fail before anything runs, naming the field (no coordinator is needed: the
/// checks come first).
#[test]
fn bad_experiment_files_name_the_field() {
    let dir = TestDir::new("experiment-bad");
    dir.file("base.toml", &base_job());
    let out = dir.0.join("out");
    let cases = [
        (
            EXPERIMENT.replace(
                "archipelago.topology = \"ring\"",
                "archipelago.topolgy = \"ring\"",
            ),
            "variant `ring`: `archipelago.topolgy`: unknown field `topolgy`",
        ),
        (
            EXPERIMENT.replace("interval = 3,", "interval = 0,"),
            "variant `ring`: the job is invalid: archipelago.migration.interval",
        ),
        (
            EXPERIMENT.replace("seeds = [11, 12, 13]", "seeds = []"),
            "seeds: no seed given",
        ),
        (
            EXPERIMENT.replace("baseline = \"isolated\"", "baseline = \"isolatd\""),
            "baseline `isolatd` is not a variant (variants: `isolated`, `ring`, `one-island`)",
        ),
        (
            EXPERIMENT.replace("budget = 1800", "budget = 0"),
            "budget: 0 is not a positive number of evaluations",
        ),
    ];
    for (text, want) in cases {
        let file = dir.file("bad.toml", &text);
        let o = ascent(&["--dry-run"], &file, &out, None);
        let err = stderr(&o);
        assert!(!o.status.success(), "accepted:\n{text}");
        assert!(err.contains(want), "want {want:?}, got:\n{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!out.exists());
}
