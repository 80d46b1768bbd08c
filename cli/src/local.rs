//! The local cluster that `ascent demo` and `ascent reproduce` start: one coordinator and N
//! workers on loopback, found next to this executable (built under `cargo run`), stopped when
//! dropped (workers first, then the coordinator). Also the signal handling that stops it on
//! the way out.

use anyhow::{anyhow, bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A local coordinator and its workers, stopped when dropped.
pub struct LocalCluster {
    /// The coordinator's URL (`http://127.0.0.1:PORT`).
    pub url: String,
    // Dropped in order: workers first, then the coordinator, then a temporary run dir.
    workers: Vec<ChildGuard>,
    coordinator: Option<ChildGuard>,
    temporary_run_dir: Option<PathBuf>,
}

impl Drop for LocalCluster {
    fn drop(&mut self) {
        self.workers.clear();
        self.coordinator = None;
        if let Some(d) = &self.temporary_run_dir {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

impl LocalCluster {
    /// Starts a coordinator on 127.0.0.1 (any port) with its run directories under `run_dir`
    /// (a temporary directory, removed on drop, when `None`) and `workers` workers of
    /// `threads` threads each. `who` labels the progress lines (`demo`, `reproduce`).
    pub fn start(
        who: &str,
        run_dir: Option<&Path>,
        workers: usize,
        threads: usize,
    ) -> Result<Self> {
        let coord_bin = sibling_binary("ascent-coordinator")?;
        let worker_bin = sibling_binary("ascent-worker")?;
        let (dir, temporary_run_dir) = match run_dir {
            Some(d) => (d.to_path_buf(), None),
            None => {
                let d = std::env::temp_dir().join(format!("ascent-{who}-{}", std::process::id()));
                (d.clone(), Some(d))
            }
        };
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let (coord, caddr) = spawn_with_address(
            &coord_bin,
            &[
                "--listen".into(),
                "127.0.0.1:0".into(),
                "--run-dir".into(),
                dir.display().to_string(),
            ],
            "ascent-coordinator",
        )?;
        let url = format!("http://{caddr}");
        let mut cluster = LocalCluster {
            url: url.clone(),
            workers: Vec::new(),
            coordinator: Some(coord),
            temporary_run_dir,
        };
        eprintln!("{who}: local coordinator at {url}");
        for _ in 0..workers {
            let (g, waddr) = spawn_with_address(
                &worker_bin,
                &[
                    "--listen".into(),
                    "127.0.0.1:0".into(),
                    "--coordinator".into(),
                    url.clone(),
                    "--threads".into(),
                    threads.to_string(),
                ],
                "ascent-worker",
            )?;
            eprintln!("{who}: local worker at http://{waddr}");
            cluster.workers.push(g);
        }
        Ok(cluster)
    }
}

/// Finds a sibling binary of the current executable (e.g. `ascent-worker` next to `ascent`).
pub fn sibling_binary(name: &str) -> Result<PathBuf> {
    if let Ok(p) = find_sibling(name) {
        return Ok(p);
    }
    build_siblings_under_cargo()?;
    find_sibling(name)
}

/// Under `cargo run` (which sets `CARGO` and `CARGO_MANIFEST_DIR`), builds the coordinator and
/// worker binaries with the same profile as this executable, so that
/// `cargo run --release --bin ascent -- demo` works on a fresh clone.
fn build_siblings_under_cargo() -> Result<()> {
    let (Some(cargo), Some(manifest_dir)) = (
        std::env::var_os("CARGO"),
        std::env::var_os("CARGO_MANIFEST_DIR"),
    ) else {
        return Ok(());
    };
    let exe = std::env::current_exe().context("cannot locate the current executable")?;
    let profile = exe
        .parent()
        .and_then(|d| d.file_name())
        .and_then(|n| n.to_str())
        .unwrap_or("debug")
        .to_string();
    eprintln!(
        "demo: building ascent-coordinator and ascent-worker ({profile} profile) with cargo ..."
    );
    // The same packages as the end-to-end tests build (tests/src/lib.rs), in the shell's
    // environment: the demo, `cargo build --release` and `cargo test --release` then share
    // their artefacts instead of rebuilding each other's (issue #29).
    let mut cmd = ascent_net::cargo::nested_build(cargo);
    cmd.current_dir(manifest_dir).args([
        "--bins",
        "-p",
        "ascent-coordinator",
        "-p",
        "ascent-worker",
        "-p",
        "ascent-cli",
    ]);
    match profile.as_str() {
        "debug" => {}
        "release" => {
            cmd.arg("--release");
        }
        other => {
            cmd.args(["--profile", other]);
        }
    }
    let status = cmd
        .status()
        .context("cannot run cargo to build the servers")?;
    if !status.success() {
        bail!("building ascent-coordinator and ascent-worker failed ({status})");
    }
    Ok(())
}

fn find_sibling(name: &str) -> Result<PathBuf> {
    let exe = std::env::current_exe().context("cannot locate the current executable")?;
    let mut dirs = vec![];
    if let Some(d) = exe.parent() {
        dirs.push(d.to_path_buf());
        if let Some(p) = d.parent() {
            dirs.push(p.to_path_buf());
        }
    }
    for d in &dirs {
        let p = d.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
        if p.is_file() {
            return Ok(p);
        }
    }
    bail!(
        "cannot find `{name}` next to {} (build it with `cargo build --release -p ascent-coordinator -p ascent-worker`, or install both binaries beside `ascent`)",
        exe.display()
    )
}

/// Resolves when the process is asked to stop: Ctrl-C (SIGINT) or, on Unix, SIGTERM (what
/// `kill`, systemd and container runtimes send). Returns the signal's name. Callers return an
/// error from there, so that the local coordinator and workers ([`ChildGuard`]) are stopped
/// on the way out rather than left running.
pub async fn interrupted() -> &'static str {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        if let Ok(mut term) = signal(SignalKind::terminate()) {
            tokio::select! {
                _ = tokio::signal::ctrl_c() => return "SIGINT",
                _ = term.recv() => return "SIGTERM",
            }
        }
    }
    let _ = tokio::signal::ctrl_c().await;
    "SIGINT"
}

/// A child process killed (SIGTERM first) when dropped.
pub struct ChildGuard(Child);

impl Drop for ChildGuard {
    fn drop(&mut self) {
        #[cfg(unix)]
        {
            let pid = self.0.id().to_string();
            let _ = Command::new("kill").args(["-TERM", &pid]).status();
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_secs(3) {
                if let Ok(Some(_)) = self.0.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts `bin args.. --print-address` and returns the child and its `listening on ADDR`.
pub fn spawn_with_address(bin: &Path, args: &[String], name: &str) -> Result<(ChildGuard, String)> {
    use std::io::BufRead;
    let mut child = Command::new(bin)
        .args(args)
        .arg("--print-address")
        // Keep the live progress readable: the children log warnings only (unless RUST_LOG).
        .env(
            "RUST_LOG",
            std::env::var("RUST_LOG").unwrap_or_else(|_| "warn".into()),
        )
        // Local servers (demo, reproduce) run on loopback without tokens: tokens meant for
        // another cluster in this shell's environment must not switch authentication on here.
        .env_remove("ASCENT_CLIENT_TOKEN")
        .env_remove("ASCENT_CLIENT_TOKEN_FILE")
        .env_remove("ASCENT_WORKER_TOKEN")
        .env_remove("ASCENT_WORKER_TOKEN_FILE")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .with_context(|| format!("cannot start {}", bin.display()))?;
    let stdout = child.stdout.take().context("no stdout")?;
    let guard = ChildGuard(child);
    let mut line = String::new();
    std::io::BufReader::new(stdout).read_line(&mut line)?;
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .ok_or_else(|| anyhow!("{name} did not report its address (got `{}`)", line.trim()))?
        .to_string();
    Ok((guard, addr))
}
