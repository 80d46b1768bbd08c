//! `ascent job template` (every template parses with the coordinator's job-spec parser and
//! validates, the way `ascent submit` reads a job file) and `ascent simulate --plots DIR`
//! (the trajectory figures exist, are SVG, and carry their titles and legend labels).

use std::path::PathBuf;
use std::process::Command;

fn ascent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
}

fn tmp(name: &str) -> PathBuf {
    // Under the build's own temp dir (reused by every run), not the system's (issue #29).
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-template-plots");
    std::fs::create_dir_all(&dir).unwrap();
    // A file of an earlier run must not stand in for one this run fails to write.
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    let _ = std::fs::remove_dir_all(&p);
    p
}

#[test]
fn every_template_parses_and_validates() {
    for phase in ["take-off", "acceleration", "pull-up", "mission", "zdt1"] {
        let out = ascent()
            .args(["job", "template", "--phase", phase])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{phase}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            text.lines()
                .filter(|l| l.trim_start().starts_with('#'))
                .count()
                > 5
        );
        let spec = ascent_spec::from_toml(&text)
            .unwrap_or_else(|e| panic!("{phase}: template does not parse: {e}\n{text}"));
        let valid = spec
            .validate()
            .unwrap_or_else(|e| panic!("{phase}: template does not validate: {e}\n{text}"));
        // The protobuf form (what `ascent submit` sends) converts back to a spec with the same
        // protobuf form (TOML `10.0` and the protobuf double 10 compare equal only there).
        let sent = ascent_proto::pb::JobSpec::from(&spec);
        let back = ascent_spec::JobSpec::try_from(sent.clone()).unwrap();
        assert_eq!(ascent_proto::pb::JobSpec::from(&back), sent, "{phase}");
        back.validate().unwrap();
        if phase == "zdt1" {
            assert_eq!(valid.info.bounds.dim(), 30);
            assert_eq!(spec.archipelago.islands.len(), 2);
        } else {
            let a = spec.problem.ascent.as_ref().expect("ascent problem");
            assert_eq!(a["phase"], phase);
        }
    }
    // The template file is also accepted by `ascent submit`'s reader: an unreachable
    // coordinator is the only error left.
    let path = tmp("template.toml");
    let out = ascent()
        .args(["job", "template", "--phase", "acceleration"])
        .output()
        .unwrap();
    std::fs::write(&path, out.stdout).unwrap();
    let out = ascent()
        .arg("submit")
        .arg(&path)
        .args(["--coordinator", "http://127.0.0.1:9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot reach the coordinator"), "{err}");

    let out = ascent()
        .args(["job", "template", "--phase", "orbit"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown template"));
}

#[test]
fn simulate_reference_plots_writes_titled_svgs() {
    let dir = tmp("sim-plots");
    let out = ascent()
        .args([
            "simulate",
            "--phase",
            "acceleration",
            "--reference",
            "--plots",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |f: &str| {
        let t = std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(
            t.trim_start().starts_with("<svg") && t.trim_end().ends_with("</svg>"),
            "{f}"
        );
        t
    };
    let av = read("altitude-velocity.svg");
    for s in [
        "Altitude against velocity: reference guidance (acceleration)",
        "reference guidance (",
        "q = 95 kPa",
        "Qdot = 8 MW/m",
    ] {
        assert!(av.contains(s), "altitude-velocity.svg lacks {s:?}");
    }
    let th = read("time-histories.svg");
    assert!(th.contains("Time histories: reference guidance (acceleration)"));
    assert!(th.contains("reference guidance ("));
    let ce = read("controls-energy.svg");
    for s in [
        "Controls against E_hat",
        "α (deg)",
        "φ (-)",
        "control nodes",
    ] {
        assert!(ce.contains(s), "controls-energy.svg lacks {s:?}");
    }
    // PNG on request.
    let png = tmp("sim-plots-png");
    let out = ascent()
        .args([
            "simulate",
            "--phase",
            "take-off",
            "--reference",
            "--png",
            "--plots",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let b = std::fs::read(png.join("time-histories.png")).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    // --png needs --plots.
    let out = ascent()
        .args(["simulate", "--phase", "take-off", "--reference", "--png"])
        .output()
        .unwrap();
    assert!(!out.status.success());
}
