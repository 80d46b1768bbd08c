//! Runs the built `ascent` binary: `ascent atmosphere` against the US Standard Atmosphere 1976
//! tables, `ascent simulate --reference --summary-json` (fields present and finite) and the
//! error path (clear message, exit code 2).

use std::path::PathBuf;
use std::process::Command;

fn ascent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
}

fn tmp(name: &str) -> PathBuf {
    // Under the build's own temp dir (one per test binary, reused by every run), not the
    // system's, where each run used to leave one (issue #29).
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-simulate");
    std::fs::create_dir_all(&dir).unwrap();
    // A file of an earlier run must not stand in for one this run fails to write.
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    let _ = std::fs::remove_dir_all(&p);
    p
}

/// US76 (NOAA/NASA/USAF 1976) at 0 m and 11,000 m geometric: T 288.15 / 216.77 K, p 101,325 /
/// 22,700 Pa, rho 1.225 / 0.3648 kg/m^3 (shared/data/us76_reference.csv), a = sqrt(1.4 R T) with
/// R = 287.05287 J/(kg K): 340.294 / 295.15 m/s. Tolerance 0.1 % (the table's 4 digits).
#[test]
fn val_us76_atmosphere_json() {
    let out = ascent()
        .args(["atmosphere", "0", "11000", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let expect = [
        (0.0, 288.15, 101_325.0, 1.225, 340.294),
        (11_000.0, 216.77, 22_700.0, 0.3648, 295.15),
    ];
    for (r, (h, t, p, rho, a)) in rows.iter().zip(expect) {
        let g = |k: &str| r[k].as_f64().unwrap();
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert_eq!(g("alt_m"), h);
        assert!(rel(g("temperature_k"), t) < 1e-3, "{r}");
        assert!(rel(g("pressure_pa"), p) < 1e-3, "{r}");
        assert!(rel(g("density_kg_m3"), rho) < 1e-3, "{r}");
        assert!(rel(g("speed_of_sound_m_s"), a) < 1e-3, "{r}");
    }
}

#[test]
fn simulate_reference_summary_has_finite_fields() {
    let summary = tmp("acc_summary.json");
    let csv = tmp("acc.csv");
    let out = ascent()
        .args([
            "simulate",
            "--phase",
            "acceleration",
            "--reference",
            "--summary-json",
        ])
        .arg(&summary)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert!(v["stop_reason"].is_string(), "{v}");
    for k in [
        "flight_time_s",
        "final_alt_m",
        "final_vel_m_s",
        "final_gamma_deg",
        "final_mass_kg",
        "fuel_kg",
        "max_q_pa",
        "max_qdot_w_m2",
        "max_axial_g",
    ] {
        assert!(v[k].as_f64().is_some_and(f64::is_finite), "{k}: {v}");
    }
    for k in ["f1", "f2", "f3", "f4", "f5", "f6", "f7"] {
        assert!(
            v["objectives"][k].as_f64().is_some_and(f64::is_finite),
            "{k}: {v}"
        );
    }
    assert!(v["fuel_kg"].as_f64().unwrap() > 0.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,h_m,V_m_s,gamma_deg,alpha_deg,elevon_deg,eps_T_deg,phi,"));
    assert!(header.ends_with("n_a_g,m_kg,E_hat"));
    let n_cols = header.split(',').count();
    assert_eq!(n_cols, 16);
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 10);
    assert!(rows.iter().all(|r| r.split(',').count() == n_cols));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("f1="), "{stdout}");
}

#[test]
fn errors_are_clear_with_exit_code_2() {
    let out = ascent()
        .args(["simulate", "--phase", "orbit", "--reference"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown phase"), "{err}");

    let x = tmp("bad_x.txt");
    std::fs::write(&x, "0.1, 0.2, nope").unwrap();
    let out = ascent()
        .args(["simulate", "--phase", "acceleration", "--x"])
        .arg(&x)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope"));

    std::fs::write(&x, "0.1 0.2 0.3").unwrap();
    let out = ascent()
        .args(["simulate", "--phase", "acceleration", "--x"])
        .arg(&x)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("length 3"), "{err}");

    let out = ascent()
        .args(["atmosphere", "-5", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside"));

    let cfg = tmp("bad.toml");
    std::fs::write(&cfg, "phase = \"acceleration\"\nnodez = 8\n").unwrap();
    let out = ascent()
        .args([
            "simulate",
            "--phase",
            "acceleration",
            "--reference",
            "--config",
        ])
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nodez"));
}

/// `--x` with a job file's [problem.ascent] table: the decision vector of the standard problem
/// (bench vector) is accepted and flown.
#[test]
fn simulate_x_with_job_config() {
    let cfg = tmp("job.toml");
    std::fs::write(
        &cfg,
        "name = \"t\"\n[problem.ascent]\nphase = \"acceleration\"\nparameter_set = \"alpha-phi\"\nnodes = 8\n",
    )
    .unwrap();
    let x = tmp("x.json");
    std::fs::write(&x, include_str!("../../shared/data/bench_x.json")).unwrap();
    let summary = tmp("x_summary.json");
    let out = ascent()
        .args(["simulate", "--phase", "acceleration", "--x"])
        .arg(&x)
        .arg("--config")
        .arg(&cfg)
        .arg("--summary-json")
        .arg(&summary)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(v["guidance"], "decision-vector");
    assert!(v["objectives"]["f4"].as_f64().is_some_and(f64::is_finite));
}

/// The end-to-end mission of examples/jobs/mission.toml re-flown from a `best.json`-shaped
/// object (`{"x": [...]}`, what `ascent result --out` writes): one `mission` leg, the switches
/// listed in time order (the acceleration begins at the take-off's end energy, 350 m and
/// 220 m/s: within 1 % of 27.6 kJ/kg), and an object without `x` is a clear error.
#[test]
fn simulate_end_to_end_mission_from_best_json() {
    let d = |v: f64| v.to_radians();
    let mut x = vec![0.33, 0.66, d(10.0), d(12.0), d(10.0)];
    x.extend([0.01, 0.05, 0.15, 0.3, 0.6, 0.9]);
    x.extend([5.0, 2.0, 1.0, 0.5, 0.5, 1.0, 2.0].map(d));
    x.extend([0.1, 0.3, 0.5, 0.7, 1.0]);
    x.extend([10.0, 20.0, 20.0, 15.0, 5.0].map(d));
    x.extend([20.5, 2500.0]);
    let best = tmp("best.json");
    std::fs::write(
        &best,
        serde_json::json!({ "x": x, "f": [0.0, 0.0] }).to_string(),
    )
    .unwrap();
    let summary = tmp("mission_summary.json");
    let job = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/jobs/mission.toml");
    let out = ascent()
        .args(["simulate", "--phase", "mission", "--config", job, "--x"])
        .arg(&best)
        .arg("--summary-json")
        .arg(&summary)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(v["legs"].as_array().unwrap().len(), 1);
    assert_eq!(v["legs"][0]["phase"], "mission");
    let ev = v["events"].as_array().unwrap();
    assert!(!ev.is_empty(), "{v}");
    assert_eq!(ev[0]["event"], "acceleration");
    let t: Vec<f64> = ev.iter().map(|e| e["t_s"].as_f64().unwrap()).collect();
    assert!(t.windows(2).all(|w| w[0] < w[1]), "{t:?}");
    let (h, vel) = (
        ev[0]["alt_m"].as_f64().unwrap(),
        ev[0]["vel_m_s"].as_f64().unwrap(),
    );
    let e = 9.80665 * h + 0.5 * vel * vel;
    let e_to = 9.80665 * 350.0 + 0.5 * 220.0 * 220.0;
    assert!((e / e_to - 1.0).abs() < 0.01, "h {h} V {vel}");
    assert!(v["payload_kg"].as_f64().is_some());

    std::fs::write(&best, "{\"f\": [0.0]}").unwrap();
    let out = ascent()
        .args(["simulate", "--phase", "mission", "--config", job, "--x"])
        .arg(&best)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no `x`"), "{err}");
}

/// `--trim-limiter DEG` re-flies a stored result with the trim-aware alpha limiter: the best
/// mission individual of docs/results/mission/3176319168 (made before the limiter, re-flown with
/// its own job, studies/mission-no-limiter.toml) flies 415.8 s untrimmed (its README); with a
/// 1 deg reserve the steering never asks the elevons for more than they trim in the hypersonic
/// climb, leaving under 1 % of that (a fold of the trim near Mach 3, where the elevon slews
/// between branches). The summary records the reserve; a reserve outside [0, 20) deg is a
/// clear CLI error.
#[test]
fn simulate_trim_limiter_refly_of_a_stored_mission() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let job = format!("{root}/examples/jobs/studies/mission-no-limiter.toml");
    let best = format!("{root}/docs/results/mission/3176319168/best.json");
    let fly = |extra: &[&str], name: &str| {
        let summary = tmp(name);
        let out = ascent()
            .args([
                "simulate", "--phase", "mission", "--config", &job, "--x", &best,
            ])
            .args(extra)
            .arg("--summary-json")
            .arg(&summary)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        v
    };
    let off = fly(&[], "lim_off.json");
    let t_off = off["untrimmed_time_s"].as_f64().unwrap();
    assert!((t_off - 415.8).abs() < 0.5, "untrimmed {t_off} s");
    assert!(off["trim_limiter_reserve_deg"].is_null());
    let on = fly(&["--trim-limiter", "1"], "lim_on.json");
    let t_on = on["untrimmed_time_s"].as_f64().unwrap();
    assert!(t_on < 0.01 * t_off, "untrimmed {t_on} s with the limiter");
    assert_eq!(on["trim_limiter_reserve_deg"], 1.0);
    assert!(
        on["max_residual_moment_nm"].as_f64().unwrap()
            < off["max_residual_moment_nm"].as_f64().unwrap()
    );

    let out = ascent()
        .args([
            "simulate",
            "--phase",
            "mission",
            "--config",
            &job,
            "--x",
            &best,
            "--trim-limiter",
            "25",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--trim-limiter"), "{err}");
}
