//! Helpers for end-to-end tests: building and locating the real binaries, spawning a
//! coordinator and workers on free loopback ports (`127.0.0.1:0`, the bound address is read
//! from the process's `listening on ADDR` line), a gRPC client, and running a job to its end.
//! Processes are killed when their handle drops.
//!
//! Clusters with tokens or TLS: [`Proc::spawn_with`] (environment variables, several stdout
//! lines such as `health on ADDR`), [`ClientAuth`] and [`connect_auth`] (token from
//! `ASCENT_TOKEN` / `ASCENT_TOKEN_FILE` with [`ClientAuth::from_env`], TLS CA and client
//! certificate). [`connect`] stays a plain, token-less client.
//!
//! Several hosts: [`netns::Net`] makes network namespaces connected by a bridge and starts the
//! binaries inside them (`ip netns exec`); [`result_hash`] fingerprints a job result.

use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use tonic::transport::Channel;

pub use ascent_net::AuthChannel;
pub use specs::zdt1_toml;

pub mod netns;
pub mod specs;

/// `target/<profile>`: the directory of the test executable's `deps/` parent.
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current exe");
    let deps = exe.parent().expect("exe dir");
    if deps.file_name().is_some_and(|n| n == "deps") {
        deps.parent().expect("profile dir").to_path_buf()
    } else {
        deps.to_path_buf()
    }
}

/// Builds the three binaries (once per process) and returns the directory holding them.
pub fn binaries() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = bin_dir();
        let profile = dir
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("debug")
            .to_string();
        let target = dir.parent().expect("target dir").to_path_buf();
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = ascent_net::cargo::nested_build(cargo);
        cmd.args([
            "--bins",
            "-p",
            "ascent-coordinator",
            "-p",
            "ascent-worker",
            "-p",
            "ascent-cli",
        ])
        .arg("--target-dir")
        .arg(&target)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
        // Same optimisation settings as this test executable, so that the binaries and the
        // in-process reference runs compile the simulator identically (`cargo test` builds
        // tests with the `test` profile into target/debug, `--release` with `release`).
        match profile.as_str() {
            "debug" => {
                cmd.args(["--profile", "test"]);
            }
            "release" => {
                cmd.arg("--release");
            }
            other => {
                cmd.args(["--profile", other]);
            }
        }
        let st = cmd.status().expect("run cargo build for the binaries");
        assert!(st.success(), "cargo build of the binaries failed");
        dir
    })
}

pub fn bin(name: &str) -> PathBuf {
    binaries().join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
}

/// A child process, killed (SIGKILL) on drop unless stopped otherwise.
pub struct Proc {
    pub child: Child,
    pub addr: String,
}

impl Proc {
    /// Starts `bin args.. --print-address` and waits for its `listening on ADDR` line.
    pub fn spawn(name: &str, args: &[String]) -> Proc {
        let mut child = Command::new(bin(name))
            .args(args)
            .arg("--print-address")
            .env(
                "RUST_LOG",
                std::env::var("RUST_LOG").unwrap_or_else(|_| "warn".into()),
            )
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap_or_else(|e| panic!("start {name}: {e}"));
        let out = child.stdout.take().expect("stdout");
        let mut line = String::new();
        std::io::BufReader::new(out)
            .read_line(&mut line)
            .expect("read address");
        let addr = line
            .trim()
            .strip_prefix("listening on ")
            .unwrap_or_else(|| panic!("{name} printed `{line}`"))
            .to_string();
        Proc { child, addr }
    }

    /// Starts `bin args.. --print-address` with extra environment variables `envs`, and reads
    /// `lines` lines of stdout (the first is `listening on ADDR`; e.g. `health on ADDR` follows
    /// with `--health-listen`). Variables of the tokens in this process's environment are not
    /// passed on unless given in `envs`.
    pub fn spawn_with(
        name: &str,
        args: &[String],
        envs: &[(&str, &str)],
        lines: usize,
    ) -> (Proc, Vec<String>) {
        let log = std::env::var("RUST_LOG").unwrap_or_else(|_| "warn".into());
        Self::spawn_cmd(command(name, &log, envs), name, args, lines)
    }

    /// [`Proc::spawn_with`] of a prepared command (e.g. [`netns::Net::command`]: the binary
    /// inside a network namespace). Its stderr is the command's (inherited unless set).
    pub fn spawn_cmd(
        mut cmd: Command,
        name: &str,
        args: &[String],
        lines: usize,
    ) -> (Proc, Vec<String>) {
        let mut child = cmd
            .args(args)
            .arg("--print-address")
            .stdout(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("start {name}: {e}"));
        let out = child.stdout.take().expect("stdout");
        let mut reader = std::io::BufReader::new(out);
        let mut got = Vec::new();
        for _ in 0..lines.max(1) {
            let mut line = String::new();
            reader.read_line(&mut line).expect("read stdout");
            got.push(line.trim().to_string());
        }
        let addr = got[0]
            .strip_prefix("listening on ")
            .unwrap_or_else(|| panic!("{name} printed `{}`", got[0]))
            .to_string();
        (Proc { child, addr }, got)
    }

    pub fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// SIGKILL, as a crash would.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGTERM and wait (up to 10 s) for the exit; returns whether it exited successfully.
    pub fn terminate(&mut self) -> bool {
        let pid = self.child.id().to_string();
        let _ = Command::new("kill").args(["-TERM", &pid]).status();
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(10) {
            if let Ok(Some(st)) = self.child.try_wait() {
                return st.success();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.kill();
        false
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.kill();
    }
}

/// `bin name` with `RUST_LOG=log`, without the token variables of this process's environment
/// ([`TOKEN_VARIABLES`]), then with `envs`.
pub fn command(name: &str, log: &str, envs: &[(&str, &str)]) -> Command {
    let mut cmd = Command::new(bin(name));
    cmd.env("RUST_LOG", log);
    for v in TOKEN_VARIABLES {
        cmd.env_remove(v);
    }
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd
}

/// A test's temporary directory ([`temp_dir`]), removed when dropped.
pub struct TestDir(pub PathBuf);

impl TestDir {
    pub fn new(tag: &str) -> Self {
        TestDir(temp_dir(tag))
    }

    /// Writes `content` to `name` in the directory; returns its path.
    pub fn file(&self, name: &str, content: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, content).expect("write test file");
        p
    }

    /// [`TestDir::file`], the path as a command-line argument.
    pub fn file_arg(&self, name: &str, content: &str) -> String {
        self.file(name, content).display().to_string()
    }

    /// The path of `name` in the directory, as a command-line argument.
    pub fn s(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Owned copies of string literals (command-line arguments).
pub fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// A fresh temporary directory.
pub fn temp_dir(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "ascent-e2e-{}-{tag}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A coordinator and its workers.
pub struct Cluster {
    pub coordinator: Proc,
    pub workers: Vec<Proc>,
    pub run_dir: PathBuf,
}

/// Stops the processes, then removes the run directory (a test run used to leave a
/// directory per cluster in the system temp dir, issue #29).
impl Drop for Cluster {
    fn drop(&mut self) {
        for w in &mut self.workers {
            w.kill();
        }
        self.coordinator.kill();
        let _ = std::fs::remove_dir_all(&self.run_dir);
    }
}

/// Starts one worker (`--threads threads`) that registers with `coordinator` (if given).
pub fn start_worker(coordinator: Option<&str>, threads: usize) -> Proc {
    let mut args = vec![
        "--listen".into(),
        "127.0.0.1:0".into(),
        "--threads".into(),
        threads.to_string(),
    ];
    if let Some(c) = coordinator {
        args.push("--coordinator".into());
        args.push(c.into());
    }
    Proc::spawn("ascent-worker", &args)
}

/// Starts a worker of one thread that registers with the coordinator at `url`, with `extra`
/// flags and environment variables `envs` ([`Proc::spawn_with`]: token variables of this
/// process are not passed on).
pub fn start_worker_with(url: &str, extra: &[&str], envs: &[(&str, &str)]) -> Proc {
    let args: Vec<String> = [
        "--listen",
        "127.0.0.1:0",
        "--threads",
        "1",
        "--coordinator",
        url,
    ]
    .iter()
    .chain(extra)
    .map(|s| s.to_string())
    .collect();
    Proc::spawn_with("ascent-worker", &args, envs, 1).0
}

impl Cluster {
    /// A coordinator with `n_workers` registered workers of `threads` threads each; returns once
    /// every worker is registered and healthy.
    pub async fn start(n_workers: usize, threads: usize, extra_args: &[&str]) -> Cluster {
        let run_dir = temp_dir("runs");
        let mut args: Vec<String> = vec![
            "--listen".into(),
            "127.0.0.1:0".into(),
            "--run-dir".into(),
            run_dir.display().to_string(),
        ];
        args.extend(extra_args.iter().map(|s| s.to_string()));
        let coordinator = Proc::spawn("ascent-coordinator", &args);
        let url = coordinator.url();
        let workers = (0..n_workers)
            .map(|_| start_worker(Some(&url), threads))
            .collect();
        let c = Cluster {
            coordinator,
            workers,
            run_dir,
        };
        c.wait_for_workers(n_workers).await;
        c
    }

    /// `n_workers` workers that do not register, passed to the coordinator as `--worker URL`.
    pub async fn start_static(n_workers: usize, threads: usize) -> Cluster {
        Self::start_static_with(n_workers, threads, &[]).await
    }

    /// [`Cluster::start_static`] with extra coordinator arguments. Static workers never expire
    /// from the coordinator's listing (registered ones do, 10 s after their last lease renewal).
    pub async fn start_static_with(
        n_workers: usize,
        threads: usize,
        extra_args: &[&str],
    ) -> Cluster {
        let run_dir = temp_dir("runs");
        let workers: Vec<Proc> = (0..n_workers)
            .map(|_| start_worker(None, threads))
            .collect();
        let mut args: Vec<String> = vec![
            "--listen".into(),
            "127.0.0.1:0".into(),
            "--run-dir".into(),
            run_dir.display().to_string(),
        ];
        for w in &workers {
            args.push("--worker".into());
            args.push(w.url());
        }
        args.extend(extra_args.iter().map(|s| s.to_string()));
        let coordinator = Proc::spawn("ascent-coordinator", &args);
        let c = Cluster {
            coordinator,
            workers,
            run_dir,
        };
        c.wait_for_workers(n_workers).await;
        c
    }

    pub async fn client(&self) -> CoordinatorClient<Channel> {
        connect(&self.coordinator.url()).await
    }

    /// Waits (up to 30 s) until `n` workers are healthy.
    pub async fn wait_for_workers(&self, n: usize) {
        let mut c = self.client().await;
        let t0 = Instant::now();
        loop {
            let ws = c
                .list_workers(pb::ListWorkersRequest {})
                .await
                .expect("list workers")
                .into_inner()
                .workers;
            if ws.iter().filter(|w| w.healthy).count() >= n {
                return;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "workers did not register: {ws:?}"
            );
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

/// Environment variables that configure tokens in the binaries.
pub const TOKEN_VARIABLES: [&str; 6] = [
    "ASCENT_CLIENT_TOKEN",
    "ASCENT_CLIENT_TOKEN_FILE",
    "ASCENT_WORKER_TOKEN",
    "ASCENT_WORKER_TOKEN_FILE",
    "ASCENT_TOKEN",
    "ASCENT_TOKEN_FILE",
];

/// How a test client authenticates: a bearer token, and TLS (CA of the server, optional client
/// certificate and key, all PEM).
#[derive(Clone, Default)]
pub struct ClientAuth {
    pub token: Option<String>,
    pub tls_ca_pem: Option<String>,
    pub client_cert_pem: Option<(String, String)>,
}

impl ClientAuth {
    /// A token only.
    pub fn token(t: &str) -> Self {
        Self {
            token: Some(t.into()),
            ..Self::default()
        }
    }

    /// The token of `ASCENT_TOKEN_FILE` or `ASCENT_TOKEN` (as the `ascent` CLI reads it).
    pub fn from_env() -> Self {
        let file = std::env::var_os("ASCENT_TOKEN_FILE").map(PathBuf::from);
        let token = ascent_net::auth::load_token(file.as_deref(), "ASCENT_TOKEN")
            .expect("token from ASCENT_TOKEN_FILE / ASCENT_TOKEN")
            .map(|t| t.expose().to_string());
        Self {
            token,
            ..Self::default()
        }
    }
}

/// One attempt to connect with `auth` (no retry).
pub async fn try_connect_auth(
    url: &str,
    auth: &ClientAuth,
) -> Result<CoordinatorClient<AuthChannel>, String> {
    let mut ep = tonic::transport::Endpoint::from_shared(url.to_string())
        .map_err(|e| e.to_string())?
        .connect_timeout(Duration::from_secs(5))
        .timeout(Duration::from_secs(60));
    if let Some(ca) = &auth.tls_ca_pem {
        let mut tls = tonic::transport::ClientTlsConfig::new()
            .ca_certificate(tonic::transport::Certificate::from_pem(ca));
        if let Some((cert, key)) = &auth.client_cert_pem {
            tls = tls.identity(tonic::transport::Identity::from_pem(cert, key));
        }
        ep = ep.tls_config(tls).map_err(|e| e.to_string())?;
    }
    let ch = ep.connect().await.map_err(|e| format!("{e:?}"))?;
    let token = auth
        .token
        .as_deref()
        .map(|t| ascent_net::auth::Token::new(t, "test token").expect("test token"));
    Ok(CoordinatorClient::new(AuthChannel::new(ch, token.as_ref()))
        .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
        .max_encoding_message_size(usize::MAX))
}

/// Connects with `auth`, retrying for up to 20 s while the server starts.
pub async fn connect_auth(url: &str, auth: &ClientAuth) -> CoordinatorClient<AuthChannel> {
    let t0 = Instant::now();
    loop {
        match try_connect_auth(url, auth).await {
            Ok(c) => return c,
            Err(e) => {
                assert!(t0.elapsed() < Duration::from_secs(20), "connect {url}: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
        }
    }
}

/// Waits (up to 30 s) until `n` workers are healthy, asking with `client`.
pub async fn wait_for_workers_with(client: &mut CoordinatorClient<AuthChannel>, n: usize) {
    let t0 = Instant::now();
    loop {
        let ws = client
            .list_workers(pb::ListWorkersRequest {})
            .await
            .expect("list workers")
            .into_inner()
            .workers;
        if ws.iter().filter(|w| w.healthy).count() >= n {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "workers did not register: {ws:?}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

pub async fn connect(url: &str) -> CoordinatorClient<Channel> {
    let t0 = Instant::now();
    loop {
        match CoordinatorClient::connect(url.to_string()).await {
            Ok(c) => {
                return c
                    .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
                    .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
            }
            Err(e) => {
                assert!(t0.elapsed() < Duration::from_secs(20), "connect {url}: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
        }
    }
}

/// Submits a job, follows WatchJob to the end (calling `on_event` for each event) and fetches
/// the result.
pub async fn run_job<T>(
    client: &mut CoordinatorClient<T>,
    spec: &ascent_coordinator::spec::JobSpec,
    mut on_event: impl FnMut(&pb::ProgressEvent),
) -> (pb::JobResult, Vec<pb::ProgressEvent>)
where
    T: tonic::client::GrpcService<tonic::body::Body>,
    T::Error: Into<tonic::codegen::StdError>,
    T::ResponseBody: tonic::codegen::Body<Data = tonic::codegen::Bytes> + Send + 'static,
    <T::ResponseBody as tonic::codegen::Body>::Error: Into<tonic::codegen::StdError> + Send,
{
    let id = client
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(spec)),
            ..Default::default()
        })
        .await
        .expect("submit")
        .into_inner()
        .job_id;
    let mut stream = client
        .watch_job(pb::JobId { job_id: id.clone() })
        .await
        .expect("watch")
        .into_inner();
    let mut events = Vec::new();
    while let Some(ev) = stream.message().await.expect("event") {
        on_event(&ev);
        events.push(ev);
    }
    let result = client
        .get_result(pb::JobId { job_id: id })
        .await
        .expect("result")
        .into_inner();
    (result, events)
}

/// SHA-256 (hex) of everything in a job result that the spec and seed determine: the result
/// with the fields of this particular run cleared (job id, wall and coordinator times, run
/// directory, message, dispatch statistics, restart counters), prost-encoded (deterministic:
/// maps are ordered). Two runs of a reproducible job have the same hash exactly when their
/// populations, fronts (every bit of x, f and raw), migration logs, hypervolume histories,
/// evaluation counts, shrinks, verifications and quarantine lists are identical.
pub fn result_hash(r: &pb::JobResult) -> String {
    use prost::Message;
    use sha2::Digest;
    let mut r = r.clone();
    r.job_id.clear();
    r.wall_time_s = 0.0;
    r.run_dir.clear();
    r.message.clear();
    r.coordinator_time_s = 0.0;
    r.dispatch = None;
    r.restarts = 0;
    r.resumed_from_generation = 0;
    sha2::Sha256::digest(r.encode_to_vec())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Parses a TOML job spec (panics on error: test input).
pub fn job(toml: &str) -> ascent_coordinator::spec::JobSpec {
    ascent_coordinator::spec::from_toml(toml).expect("test job spec")
}

/// Runs `spec` in process, without network: the archipelago's one generation loop
/// ([`ascent_coordinator::archipelago::Run`], through `run_spec_in_process`) with the same
/// seeds, evaluating with the problem code the workers run. Returns the result front's
/// objective and decision vectors (in result order). Ignores wall-time and evaluation-budget
/// rules.
pub fn direct_run(spec: &ascent_coordinator::spec::JobSpec) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let front = ascent_coordinator::archipelago::run_spec_in_process(spec)
        .expect("in-process run")
        .front();
    (
        front.iter().map(|(_, i)| i.f.clone()).collect(),
        front.iter().map(|(_, i)| i.x.clone()).collect(),
    )
}
