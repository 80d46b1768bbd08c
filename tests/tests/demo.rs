//! `ascent demo` end to end: the CLI starts a coordinator and two workers on loopback (sibling
//! binaries), runs the default job (the thesis standard acceleration problem, shortened) and
//! writes the result files. Also `ascent submit --wait --json` against a running coordinator.

use ascent_e2e::{bin, Cluster, TestDir};
use std::process::Command;

#[test]
fn demo_runs_end_to_end() {
    let dir = TestDir::new("demo");
    let out = dir.0.clone();
    let o = Command::new(bin("ascent"))
        .args([
            "demo",
            "--generations",
            "5",
            "--population",
            "24",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("run ascent demo");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "ascent demo failed: {stderr}");
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("demo --json prints JSON");
    assert_eq!(r["state"], "succeeded", "{r}");
    assert_eq!(r["generations"], 5);
    assert_eq!(r["evaluations"], 24 * 6);
    assert!(r["front"].as_array().is_some_and(|f| !f.is_empty()));
    assert!(r["reference_point"]
        .as_array()
        .is_some_and(|p| p.len() == 2));
    // Live progress went to stderr, one line per generation.
    assert!(stderr.contains("gen    5"), "{stderr}");
    for f in [
        "result.json",
        "front.csv",
        "populations.json",
        "population-0.csv",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    // The figures (issue #29): the front, the hypervolume history, the best trajectory's h-V.
    for f in [
        "objective-scatter.svg",
        "hypervolume.svg",
        "altitude-velocity.svg",
    ] {
        let p = out.join("figures").join(f);
        let svg = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(svg.contains("<svg"), "{f} is no SVG");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Without --json the demo explains itself (issue #29): each objective's terms in words, what
/// `feasible` means and that nothing is expected to be feasible after a few generations, the
/// best individual's flight and why it is not feasible, where the files and figures are; the
/// job's final message is printed once.
#[test]
fn demo_explains_what_it_prints() {
    let dir = TestDir::new("demo-explain");
    let out = dir.0.clone();
    let o = Command::new(bin("ascent"))
        .args(["demo", "--generations", "2", "--population", "24", "--out"])
        .arg(&out)
        .output()
        .expect("run ascent demo");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "ascent demo failed: {stderr}");
    for want in [
        "What the demo shows:",
        "objective 1 (minimised): c_E+p_Emon: c_E = distance from the target energy",
        "p_trim = untrimmed flight",
        "feasible: the target state reached within its tolerances",
        "After 2 generations nothing is expected to be feasible",
        "the best individual's flight: stops at",
        "not feasible: acceleration:",
        "figures: ",
    ] {
        assert!(stderr.contains(want), "missing `{want}` in:\n{stderr}");
    }
    assert_eq!(
        stderr.matches("finished: 2 generations").count(),
        1,
        "the final message is printed once:\n{stderr}"
    );
    assert!(!stderr.contains("hypervolume history from"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

/// `ascent demo --job FILE` runs the file's own generations and population: the flags'
/// defaults (20 and 100) used to replace them silently, so a 500-generation study ran 20. A
/// ZDT1 file of 7 generations, population 12; then the same file with `--generations 3`.
#[test]
fn demo_job_file_keeps_its_generations_unless_overridden() {
    let dir = TestDir::new("demo-job");
    let out = dir.0.clone();
    let job = out.join("zdt1.toml");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(
        &job,
        "name = \"demo-job\"\nseed = 5\nreference_point = [11.0, 11.0]\n\
         [problem.benchmark]\nname = \"zdt1\"\n\
         [[archipelago.islands]]\nalgorithm = \"nsga2\"\npopulation = 12\n\
         [stop]\ngenerations = 7\n",
    )
    .unwrap();
    let run = |extra: &[&str]| -> serde_json::Value {
        let o = Command::new(bin("ascent"))
            .args(["demo", "--json", "--job"])
            .arg(&job)
            .args(extra)
            .arg("--out")
            .arg(out.join("o"))
            .output()
            .expect("run ascent demo");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).expect("demo --json prints JSON")
    };
    let r = run(&[]);
    assert_eq!(r["generations"], 7, "the file's stop.generations");
    assert_eq!(r["evaluations"], 12 * 8);
    let r = run(&["--generations", "3"]);
    assert_eq!(r["generations"], 3, "--generations given");
    assert_eq!(r["evaluations"], 12 * 4);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn submit_wait_json_prints_the_result() {
    let rt = tokio::runtime::Runtime::new().expect("runtime");
    let cluster = rt.block_on(Cluster::start(2, 1, &[]));
    let job = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/jobs/zdt1-nsga2.toml"
    );
    let o = Command::new(bin("ascent"))
        .args([
            "submit",
            job,
            "--wait",
            "--json",
            "--generations",
            "5",
            "--coordinator",
        ])
        .arg(cluster.coordinator.url())
        .output()
        .expect("run ascent submit");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON result");
    assert_eq!(r["state"], "succeeded");
    assert_eq!(r["evaluations"], 100 * 6);
    assert_eq!(r["reference_point"], serde_json::json!([11.0, 11.0]));
    let hv = r["hypervolume"].as_f64().expect("hypervolume");
    assert!(hv > 0.0 && hv < 120.0 + 2.0 / 3.0, "{hv}");
    let front = r["front"].as_array().expect("front");
    assert!(front
        .iter()
        .all(|i| i["x"].as_array().is_some_and(|x| x.len() == 30)));
    assert!(front
        .iter()
        .all(|i| i["f"].as_array().is_some_and(|f| f.len() == 2)));
    // The job is listed.
    let o = Command::new(bin("ascent"))
        .args(["list", "--coordinator"])
        .arg(cluster.coordinator.url())
        .output()
        .expect("run ascent list");
    assert!(String::from_utf8_lossy(&o.stdout).contains("zdt1-nsga2"));
}

/// The pids of the live (not zombie) child processes of `parent` (Linux /proc).
#[cfg(target_os = "linux")]
fn children_of(parent: u32) -> Vec<u32> {
    let mut v = Vec::new();
    for e in std::fs::read_dir("/proc").expect("/proc").flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        if let Some((state, ppid)) = stat_of(pid) {
            if ppid == parent && state != 'Z' {
                v.push(pid);
            }
        }
    }
    v
}

/// State and parent pid of a process (None when it is gone).
#[cfg(target_os = "linux")]
fn stat_of(pid: u32) -> Option<(char, u32)> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // "pid (comm) state ppid ...": comm may hold spaces, so split after the last ')'.
    let rest = &s[s.rfind(')')? + 1..];
    let mut f = rest.split_whitespace();
    let state = f.next()?.chars().next()?;
    let ppid = f.next()?.parse().ok()?;
    Some((state, ppid))
}

/// `kill PID` (SIGTERM, what systemd, container runtimes and shells send) stops `ascent
/// reproduce` and the local coordinator and two workers it started, instead of leaving them
/// running as orphans.
#[cfg(target_os = "linux")]
#[test]
fn sigterm_stops_reproduce_and_its_local_cluster() {
    use std::time::{Duration, Instant};
    let dir = TestDir::new("sigterm");
    let out = dir.0.clone();
    let catalogue = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/jobs/thesis/catalogue.toml"
    );
    let child = Command::new(bin("ascent"))
        .args([
            "reproduce",
            "--case",
            "CN3.6",
            "--seeds",
            "1",
            "--catalogue",
            catalogue,
            "--out",
        ])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start ascent reproduce");
    // Wait for the coordinator and both workers to be up.
    let t0 = Instant::now();
    let mut kids = children_of(child.id());
    while kids.len() < 3 {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the local cluster did not start: {kids:?}"
        );
        std::thread::sleep(Duration::from_millis(100));
        kids = children_of(child.id());
    }
    // Let the job be submitted, then ask the parent to stop.
    std::thread::sleep(Duration::from_secs(2));
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let o = child.wait_with_output().expect("wait for ascent reproduce");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stderr}");
    assert!(stderr.contains("interrupted by SIGTERM"), "{stderr}");
    // The children were stopped and reaped by their parent before it exited (an orphan would
    // live on, re-parented).
    let alive = |pids: &[u32]| -> Vec<u32> {
        pids.iter()
            .copied()
            .filter(|p| stat_of(*p).is_some_and(|(s, _)| s != 'Z'))
            .collect()
    };
    let t0 = Instant::now();
    while !alive(&kids).is_empty() && t0.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(100));
    }
    assert_eq!(
        alive(&kids),
        Vec::<u32>::new(),
        "the local coordinator and workers outlived their parent"
    );
    let _ = std::fs::remove_dir_all(&out);
}
