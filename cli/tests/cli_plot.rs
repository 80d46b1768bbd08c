//! `ascent plot hypervolume`: series are the generation-by-generation mean of their files over
//! the generations all files have (checked exactly through --csv-out; hand-made inputs whose
//! means are exact in binary floating point), the figure carries the labels, and bad input
//! names the option and the file.

use std::path::PathBuf;
use std::process::Command;

fn ascent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
}

fn dir(test: &str) -> PathBuf {
    // Under the build's own temp dir (reused by every run), not the system's (issue #29).
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-plot-{test}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn series_are_means_over_common_generations() {
    let d = dir("mean");
    // `ascent submit --out` layout (union, island_k) and experiment.sh layout (union_hypervolume).
    std::fs::write(
        d.join("a.csv"),
        "generation,union,island_0\n0,1.0,1.0\n1,2.0,1.5\n2,4.0,3.0\n",
    )
    .unwrap();
    std::fs::write(
        d.join("b.csv"),
        "generation,union_hypervolume,feasible\n0,3.0,0\n1,3.0,0\n",
    )
    .unwrap();
    let out = ascent()
        .args(["plot", "hypervolume", "--reference-point", "1,10"])
        .arg("--series")
        .arg(format!(
            "both={},{}",
            d.join("a.csv").display(),
            d.join("b.csv").display()
        ))
        .arg("--series")
        .arg(format!("a={}", d.join("a.csv").display()))
        .arg("--csv-out")
        .arg(d.join("mean.csv"))
        .arg("--out")
        .arg(d.join("hv.svg"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(d.join("mean.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows[0], ["generation", "both (mean of 2)", "a"]);
    let num = |s: &str| -> Option<f64> { (!s.is_empty()).then(|| s.parse().unwrap()) };
    // Generation 2 is only in a.csv: the mean series stops at 1, series `a` goes on.
    let got: Vec<(u64, Option<f64>, Option<f64>)> = rows[1..]
        .iter()
        .map(|r| (r[0].parse().unwrap(), num(&r[1]), num(&r[2])))
        .collect();
    assert_eq!(
        got,
        [
            (0, Some(2.0), Some(1.0)),
            (1, Some(2.5), Some(2.0)),
            (2, None, Some(4.0))
        ]
    );
    let svg = std::fs::read_to_string(d.join("hv.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    assert!(svg.contains("both (mean of 2)"), "legend label missing");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_input_names_the_option_and_file() {
    let d = dir("bad");
    std::fs::write(d.join("h.csv"), "generation,union\n0,1.0\n1,x\n").unwrap();
    let run = |series: String, extra: &[&str]| {
        let out = ascent()
            .args(["plot", "hypervolume", "--series", &series])
            .args(extra)
            .arg("--out")
            .arg(d.join("x.svg"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "must fail with exit code 2");
        String::from_utf8(out.stderr).unwrap()
    };
    let h = d.join("h.csv").display().to_string();
    let e = run(format!("l={h}"), &[]);
    assert!(
        e.contains("--series") && e.contains("line 3") && e.contains("`union`"),
        "{e}"
    );
    let e = run(format!("l={h}"), &["--column", "island_0"]);
    assert!(e.contains("--column") && e.contains("island_0"), "{e}");
    let e = run(h.clone(), &[]);
    assert!(e.contains("LABEL=FILE"), "{e}");
    let e = run(format!("l={}/missing.csv", d.display()), &[]);
    assert!(
        e.contains("cannot read") && e.contains("missing.csv"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}
