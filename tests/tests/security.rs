//! End-to-end tests of authentication, TLS and transport limits (issue 7, "Security"; see
//! docs/deploy.md "Tokens and TLS"): real `ascent-coordinator`, `ascent-worker` and `ascent`
//! processes on loopback. Certificates are generated in the test with rcgen. Every wait is
//! bounded; processes are killed and temporary directories removed on drop.
//!
//! References: gRPC status codes (grpc/grpc doc/statuscodes.md: UNAUTHENTICATED for missing or
//! invalid credentials, PERMISSION_DENIED for a caller without permission, OUT_OF_RANGE as
//! tonic reports an over-limit message); job results are compared bit for bit with an
//! in-process run of the same spec (`direct_run`), as in tests/tests/service.rs.

use ascent_coordinator::spec::JobSpec;
use ascent_e2e::{
    command, connect_auth, direct_run, job, run_job, start_worker_with, strings, try_connect_auth,
    wait_for_workers_with, zdt1_toml, AuthChannel, ClientAuth, Proc, TestDir as Dir,
};
use ascent_proto::pb;
use std::process::Stdio;
use std::time::{Duration, Instant};

const CLIENT_TOKEN: &str = "client-token-e2e-0123456789abcdef";
const WORKER_TOKEN: &str = "worker-token-e2e-0123456789abcdef";

/// A coordinator on 127.0.0.1:0 with `args`, `envs`; reads `lines` stdout lines.
fn coordinator(
    dir: &Dir,
    args: &[&str],
    envs: &[(&str, &str)],
    lines: usize,
) -> (Proc, Vec<String>) {
    let mut a = strings(&["--listen", "127.0.0.1:0", "--run-dir"]);
    a.push(dir.s("runs"));
    a.extend(strings(args));
    Proc::spawn_with("ascent-coordinator", &a, envs, lines)
}

/// A coordinator with both tokens given as files.
fn token_coordinator(dir: &Dir, extra: &[&str]) -> Proc {
    let c = dir.file("client.token", &format!("{CLIENT_TOKEN}\n"));
    let w = dir.file("worker.token", &format!("{WORKER_TOKEN}\n"));
    let (c, w) = (c.display().to_string(), w.display().to_string());
    let mut args = vec!["--client-token-file", &c, "--worker-token-file", &w];
    args.extend_from_slice(extra);
    coordinator(dir, &args, &[], 1).0
}

fn zdt1(generations: u32) -> JobSpec {
    job(&zdt1_toml(
        "name = \"e2e-security-zdt1\"\nseed = 5\nreference_point = [11.0, 11.0]",
        10,
        &[("nsga2", 16)],
        "",
        generations,
    ))
}

/// Runs `spec` through `client` and checks the result equals the in-process run bit for bit.
async fn job_matches_direct_run(
    client: &mut pb::coordinator_client::CoordinatorClient<ascent_e2e::AuthChannel>,
    spec: &JobSpec,
) {
    let (r, _) = tokio::time::timeout(Duration::from_secs(120), run_job(client, spec, |_| {}))
        .await
        .expect("job ended within 120 s");
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
    let (f, x) = direct_run(spec);
    let rf: Vec<Vec<f64>> = r.front.iter().map(|i| i.f.clone()).collect();
    let rx: Vec<Vec<f64>> = r.front.iter().map(|i| i.x.clone()).collect();
    assert_eq!(rf, f, "front objectives differ from the in-process run");
    assert_eq!(
        rx, x,
        "front decision vectors differ from the in-process run"
    );
}

fn get_job_req() -> pb::JobId {
    pb::JobId {
        job_id: "no-such-job".into(),
    }
}

fn submit_req() -> pb::SubmitJobRequest {
    pb::SubmitJobRequest {
        spec: Some(pb::JobSpec::from(&zdt1(2))),
        ..Default::default()
    }
}

type Client = pb::coordinator_client::CoordinatorClient<AuthChannel>;

/// A coordinator with both tokens ([`token_coordinator`]) in a fresh directory tagged `tag`,
/// and a client of it that authenticates with `auth`.
async fn token_client(tag: &str, auth: &ClientAuth) -> (Dir, Proc, Client) {
    let dir = Dir::new(tag);
    let co = token_coordinator(&dir, &[]);
    let c = connect_auth(&co.url(), auth).await;
    (dir, co, c)
}

/// The status of a call that must fail (`what`) with `code`.
fn refused<T: std::fmt::Debug>(
    r: Result<T, tonic::Status>,
    code: tonic::Code,
    what: &str,
) -> tonic::Status {
    let e = r.expect_err(what);
    assert_eq!(e.code(), code, "{e:?}");
    e
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn missing_token_is_unauthenticated() {
    let (_dir, _co, mut c) = token_client("sec-missing", &ClientAuth::default()).await;
    let unauthenticated = tonic::Code::Unauthenticated;
    let e = refused(c.get_job(get_job_req()).await, unauthenticated, "refused");
    assert!(e.message().contains("authorization"), "{}", e.message());
    refused(c.submit_job(submit_req()).await, unauthenticated, "refused");
    // The worker methods too.
    let renew = pb::RenewLeaseRequest {
        address: "http://127.0.0.1:1".into(),
    };
    refused(c.renew_lease(renew).await, unauthenticated, "refused");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn wrong_token_is_unauthenticated() {
    let wrong = ClientAuth::token("not-the-token-0123456789abcdef");
    let (_dir, co, mut c) = token_client("sec-wrong", &wrong).await;
    let e = refused(
        c.get_job(get_job_req()).await,
        tonic::Code::Unauthenticated,
        "refused",
    );
    assert!(e.message().contains("authorization"), "{}", e.message());
    // The right token passes authentication and reaches the service (NOT_FOUND).
    let mut ok = connect_auth(&co.url(), &ClientAuth::token(CLIENT_TOKEN)).await;
    let r = ok.get_job(get_job_req()).await;
    refused(r, tonic::Code::NotFound, "unknown job");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_token_on_submit_job_is_permission_denied() {
    let auth = ClientAuth::token(WORKER_TOKEN);
    let (_dir, _co, mut c) = token_client("sec-worker-submit", &auth).await;
    let denied = tonic::Code::PermissionDenied;
    let e = refused(c.submit_job(submit_req()).await, denied, "refused");
    assert!(e.message().contains("SubmitJob"), "{}", e.message());
    refused(c.list_jobs(pb::ListJobsRequest {}).await, denied, "refused");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn client_token_on_register_worker_is_permission_denied() {
    let auth = ClientAuth::token(CLIENT_TOKEN);
    let (_dir, _co, mut c) = token_client("sec-client-register", &auth).await;
    let register = pb::RegisterWorkerRequest {
        address: "http://127.0.0.1:1".into(),
        threads: 1,
    };
    let r = c.register_worker(register).await;
    let e = refused(r, tonic::Code::PermissionDenied, "refused");
    assert!(e.message().contains("RegisterWorker"), "{}", e.message());
    let ws = c
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers;
    assert!(ws.is_empty(), "nothing registered: {ws:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn token_cluster_runs_zdt1_end_to_end() {
    let dir = Dir::new("sec-cluster");
    let co = token_coordinator(&dir, &[]);
    let wt = dir.file("w.token", WORKER_TOKEN).display().to_string();
    let _w = start_worker_with(&co.url(), &["--worker-token-file", &wt], &[]);
    let mut c = connect_auth(&co.url(), &ClientAuth::token(CLIENT_TOKEN)).await;
    wait_for_workers_with(&mut c, 1).await;
    job_matches_direct_run(&mut c, &zdt1(5)).await;
    // The worker itself refuses an EvaluateBatch without the worker token.
    let w_addr = &_w.addr;
    let ch = tonic::transport::Endpoint::from_shared(format!("http://{w_addr}"))
        .expect("url")
        .connect()
        .await
        .expect("connect worker");
    let r = pb::evaluator_client::EvaluatorClient::new(ch)
        .evaluate_batch(pb::EvaluateBatchRequest::default())
        .await;
    refused(r, tonic::Code::Unauthenticated, "refused");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn request_above_the_message_limit_is_out_of_range() {
    let dir = Dir::new("sec-size");
    let (co, _) = coordinator(&dir, &["--max-message-bytes", "4096"], &[], 1);
    let mut c = connect_auth(&co.url(), &ClientAuth::default()).await;
    let mut spec = pb::JobSpec::from(&zdt1(2));
    spec.name = "x".repeat(8192);
    let r = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(spec),
            ..Default::default()
        })
        .await;
    refused(r, tonic::Code::OutOfRange, "too large");
    // A request under the limit still reaches the service.
    let r = c.get_job(get_job_req()).await;
    refused(r, tonic::Code::NotFound, "unknown job");
}

/// Runs `bin args` with `envs` (token variables of this process removed) and waits up to 20 s
/// for it to exit; returns (exit code, stdout, stderr). A process still running is killed and
/// reported as `None`.
fn run_to_exit(name: &str, args: &[&str], envs: &[(&str, &str)]) -> (Option<i32>, String, String) {
    let mut child = command(name, "warn", envs)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let t0 = Instant::now();
    let code = loop {
        if let Ok(Some(st)) = child.try_wait() {
            break st.code();
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = child.wait_with_output().expect("output");
    (
        code,
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn non_loopback_bind_without_auth_is_refused() {
    let dir = Dir::new("sec-bind");
    let runs = dir.s("runs");
    let (code, _, err) = run_to_exit(
        "ascent-coordinator",
        &["--listen", "0.0.0.0:0", "--run-dir", &runs],
        &[],
    );
    assert!(code.is_some_and(|c| c != 0), "exit {code:?}: {err}");
    assert!(
        err.contains("refusing to listen on 0.0.0.0:0 without authentication"),
        "{err}"
    );
    // One token is not enough for the coordinator: both roles must be protected.
    let (code, _, err) = run_to_exit(
        "ascent-coordinator",
        &["--listen", "0.0.0.0:0", "--run-dir", &runs],
        &[("ASCENT_CLIENT_TOKEN", CLIENT_TOKEN)],
    );
    assert!(code.is_some_and(|c| c != 0), "exit {code:?}: {err}");
    assert!(err.contains("--worker-token-file"), "{err}");
    let (code, _, err) = run_to_exit("ascent-worker", &["--listen", "0.0.0.0:0"], &[]);
    assert!(code.is_some_and(|c| c != 0), "exit {code:?}: {err}");
    assert!(
        err.contains("refusing to listen on 0.0.0.0:0 without authentication"),
        "{err}"
    );
    // With both tokens the same bind is accepted.
    let (co, _) = Proc::spawn_with(
        "ascent-coordinator",
        &strings(&["--listen", "0.0.0.0:0", "--run-dir", &runs]),
        &[
            ("ASCENT_CLIENT_TOKEN", CLIENT_TOKEN),
            ("ASCENT_WORKER_TOKEN", WORKER_TOKEN),
        ],
        1,
    );
    assert!(co.addr.starts_with("0.0.0.0:"), "{}", co.addr);
}

/// Token roles stay apart (issue #27 item 6). One token file for both roles stops the
/// coordinator at start, naming the problem; so does the client token alone, even on loopback,
/// where RegisterWorker and DeregisterWorker would otherwise be open to any local process.
#[test]
fn token_roles_must_stay_apart() {
    let dir = Dir::new("sec-roles");
    let runs = dir.s("runs");
    let one = dir
        .file("one", &format!("{CLIENT_TOKEN}\n"))
        .display()
        .to_string();
    let (code, _, err) = run_to_exit(
        "ascent-coordinator",
        &[
            "--listen",
            "127.0.0.1:0",
            "--run-dir",
            &runs,
            "--client-token-file",
            &one,
            "--worker-token-file",
            &one,
        ],
        &[],
    );
    assert!(code.is_some_and(|c| c != 0), "exit {code:?}: {err}");
    assert!(err.contains("are the same"), "{err}");
    let (code, _, err) = run_to_exit(
        "ascent-coordinator",
        &[
            "--listen",
            "127.0.0.1:0",
            "--run-dir",
            &runs,
            "--client-token-file",
            &one,
        ],
        &[],
    );
    assert!(code.is_some_and(|c| c != 0), "exit {code:?}: {err}");
    assert!(
        err.contains("only the client token") && err.contains("DeregisterWorker"),
        "{err}"
    );
}

#[test]
fn tokens_are_never_accepted_as_a_command_line_value() {
    for (name, args) in [
        ("ascent-coordinator", vec!["--client-token", CLIENT_TOKEN]),
        ("ascent-coordinator", vec!["--worker-token", WORKER_TOKEN]),
        ("ascent-coordinator", vec!["--token", CLIENT_TOKEN]),
        ("ascent-worker", vec!["--worker-token", WORKER_TOKEN]),
        ("ascent-worker", vec!["--token", WORKER_TOKEN]),
        ("ascent", vec!["list", "--token", CLIENT_TOKEN]),
    ] {
        let (code, _, err) = run_to_exit(name, &args, &[]);
        // clap's usage error: exit 2, "unexpected argument".
        assert_eq!(code, Some(2), "{name} {args:?}: {err}");
        assert!(
            err.contains("unexpected argument"),
            "{name} {args:?}: {err}"
        );
    }
    for name in ["ascent-coordinator", "ascent-worker"] {
        let (_, help, _) = run_to_exit(name, &["--help"], &[]);
        assert!(help.contains("-token-file <PATH>"), "{name}: {help}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tokens_are_read_from_files_and_from_the_environment() {
    let dir = Dir::new("sec-sources");
    let cfile = dir.file("client", &format!("{CLIENT_TOKEN}\n"));
    let cfile_s = cfile.display().to_string();
    // Coordinator: the client token through ASCENT_CLIENT_TOKEN_FILE (what LoadCredential and a
    // Secret volume give), the worker token as the ASCENT_WORKER_TOKEN value.
    let (co, _) = coordinator(
        &dir,
        &[],
        &[
            ("ASCENT_CLIENT_TOKEN_FILE", &cfile_s),
            ("ASCENT_WORKER_TOKEN", WORKER_TOKEN),
        ],
        1,
    );
    // A worker with its token in the environment registers.
    let _w = start_worker_with(&co.url(), &[], &[("ASCENT_WORKER_TOKEN", WORKER_TOKEN)]);
    let mut c = connect_auth(&co.url(), &ClientAuth::token(CLIENT_TOKEN)).await;
    wait_for_workers_with(&mut c, 1).await;
    // The CLI: token from ASCENT_TOKEN, from --token-file, from ASCENT_TOKEN_FILE; none fails.
    let url = co.url();
    let list = |envs: &[(&str, &str)], extra: &[&str]| {
        let mut a = vec!["workers", "--coordinator", &url];
        a.extend_from_slice(extra);
        run_to_exit("ascent", &a, envs)
    };
    let (code, out, err) = list(&[("ASCENT_TOKEN", CLIENT_TOKEN)], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("registered"), "{out}");
    let (code, _, err) = list(&[], &["--token-file", &cfile_s]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = list(&[("ASCENT_TOKEN_FILE", &cfile_s)], &[]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = list(&[], &[]);
    assert_ne!(code, Some(0));
    assert!(err.contains("Unauthenticated"), "{err}");
    // The harness's ClientAuth::from_env reads the same variables.
    std::env::set_var("ASCENT_TOKEN_FILE", &cfile_s);
    let auth = ClientAuth::from_env();
    std::env::remove_var("ASCENT_TOKEN_FILE");
    assert_eq!(auth.token.as_deref(), Some(CLIENT_TOKEN));
    // A bad token file stops the coordinator at start, naming the file.
    let short = dir.file("short", "abc\n").display().to_string();
    let runs = dir.s("runs2");
    let (code, _, err) = run_to_exit(
        "ascent-coordinator",
        &[
            "--listen",
            "127.0.0.1:0",
            "--run-dir",
            &runs,
            "--client-token-file",
            &short,
        ],
        &[],
    );
    assert!(code.is_some_and(|c| c != 0), "{err}");
    assert!(err.contains(&short) && err.contains("at least 16"), "{err}");
}

/// A CA, a server certificate for 127.0.0.1/localhost and a client certificate, all PEM.
struct Pki {
    ca: String,
    server: (String, String),
    client: (String, String),
}

fn pki() -> Pki {
    use rcgen::{BasicConstraints, CertificateParams, DnType, IsCa, Issuer, KeyPair};
    let ca_key = KeyPair::generate().expect("ca key");
    let mut ca_params = CertificateParams::new(Vec::<String>::new()).expect("ca params");
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    ca_params
        .distinguished_name
        .push(DnType::CommonName, "ascent test CA");
    let ca_cert = ca_params.self_signed(&ca_key).expect("ca cert");
    let issuer = Issuer::new(ca_params, ca_key);
    let leaf = |names: Vec<String>, cn: &str| {
        let key = KeyPair::generate().expect("key");
        let mut p = CertificateParams::new(names).expect("params");
        p.distinguished_name.push(DnType::CommonName, cn);
        let cert = p.signed_by(&key, &issuer).expect("sign");
        (cert.pem(), key.serialize_pem())
    };
    Pki {
        ca: ca_cert.pem(),
        server: leaf(
            vec!["127.0.0.1".into(), "localhost".into()],
            "ascent server",
        ),
        client: leaf(vec!["ascent-client".into()], "ascent client"),
    }
}

fn write_pki(dir: &Dir, p: &Pki) -> [String; 5] {
    let f = |n: &str, c: &str| dir.file(n, c).display().to_string();
    [
        f("ca.pem", &p.ca),
        f("server.pem", &p.server.0),
        f("server.key", &p.server.1),
        f("client.pem", &p.client.0),
        f("client.key", &p.client.1),
    ]
}

fn https(p: &Proc) -> String {
    format!("https://{}", p.addr)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tls_server_only_job_round_trip() {
    let dir = Dir::new("sec-tls");
    let p = pki();
    let [ca, cert, key, _, _] = write_pki(&dir, &p);
    let (co, _) = coordinator(&dir, &["--tls-cert", &cert, "--tls-key", &key], &[], 1);
    // The worker verifies the coordinator with --tls-ca; its own Evaluator stays plaintext.
    let _w = start_worker_with(&https(&co), &["--tls-ca", &ca], &[]);
    let auth = ClientAuth {
        tls_ca_pem: Some(p.ca.clone()),
        ..ClientAuth::default()
    };
    let mut c = connect_auth(&https(&co), &auth).await;
    wait_for_workers_with(&mut c, 1).await;
    job_matches_direct_run(&mut c, &zdt1(4)).await;
    // A plaintext client cannot talk to the TLS port.
    let mut plain = connect_auth_once_plain(&co.addr).await;
    assert!(plain.list_jobs(pb::ListJobsRequest {}).await.is_err());
    // The CLI with --tls-ca.
    let url = https(&co);
    let (code, out, err) = run_to_exit(
        "ascent",
        &["list", "--coordinator", &url, "--tls-ca", &ca],
        &[],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("e2e-security-zdt1"), "{out}");
}

/// A plaintext client to `addr` (connection may succeed at TCP level; calls fail on TLS).
async fn connect_auth_once_plain(
    addr: &str,
) -> pb::coordinator_client::CoordinatorClient<tonic::transport::Channel> {
    let ch = tonic::transport::Endpoint::from_shared(format!("http://{addr}"))
        .expect("url")
        .timeout(Duration::from_secs(5))
        .connect_lazy();
    pb::coordinator_client::CoordinatorClient::new(ch)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mutual_tls_refuses_a_client_without_a_certificate() {
    let dir = Dir::new("sec-mtls");
    let p = pki();
    let [ca, cert, key, _, _] = write_pki(&dir, &p);
    let (co, _) = coordinator(
        &dir,
        &[
            "--tls-cert",
            &cert,
            "--tls-key",
            &key,
            "--tls-client-ca",
            &ca,
        ],
        &[],
        1,
    );
    let without = ClientAuth {
        tls_ca_pem: Some(p.ca.clone()),
        ..ClientAuth::default()
    };
    // Without a client certificate the handshake or the first call fails.
    let refused = match try_connect_auth(&https(&co), &without).await {
        Err(_) => true,
        Ok(mut c) => c.list_jobs(pb::ListJobsRequest {}).await.is_err(),
    };
    assert!(refused, "a client without a certificate was served");
    let with = ClientAuth {
        tls_ca_pem: Some(p.ca.clone()),
        client_cert_pem: Some(p.client.clone()),
        ..ClientAuth::default()
    };
    let mut c = connect_auth(&https(&co), &with).await;
    c.list_jobs(pb::ListJobsRequest {})
        .await
        .expect("a client with a certificate is served");
}

/// Coordinator-to-worker mutual TLS (issue #27 item 7: the coordinator presented no client
/// certificate, so a worker that requires one refused it). A worker serving TLS with
/// `--tls-client-ca`, reached as a static https:// worker: with `--worker-tls-cert` and
/// `--worker-tls-key` the coordinator is admitted and a job runs to completion; without them
/// the same worker stays unhealthy.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn coordinator_presents_a_client_certificate_to_mutual_tls_workers() {
    let dir = Dir::new("sec-wmtls");
    let p = pki();
    let [ca, cert, key, ccert, ckey] = write_pki(&dir, &p);
    let (worker, _) = Proc::spawn_with(
        "ascent-worker",
        &strings(&[
            "--listen",
            "127.0.0.1:0",
            "--threads",
            "1",
            "--tls-cert",
            &cert,
            "--tls-key",
            &key,
            "--tls-client-ca",
            &ca,
        ]),
        &[],
        1,
    );
    let url = format!("https://{}", worker.addr);
    // Without a client certificate: the worker refuses the coordinator's calls.
    let plain = Dir::new("sec-wmtls-no");
    let (co_no, _) = coordinator(&plain, &["--worker", &url, "--worker-tls-ca", &ca], &[], 1);
    let mut c = connect_auth(&co_no.url(), &ClientAuth::default()).await;
    tokio::time::sleep(Duration::from_secs(3)).await;
    let ws = c
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers;
    assert!(
        ws.iter().all(|w| !w.healthy),
        "admitted without a certificate: {ws:?}"
    );
    drop(co_no);
    // With it: admitted, and a job runs.
    let (co, _) = coordinator(
        &dir,
        &[
            "--worker",
            &url,
            "--worker-tls-ca",
            &ca,
            "--worker-tls-cert",
            &ccert,
            "--worker-tls-key",
            &ckey,
        ],
        &[],
        1,
    );
    let mut c = connect_auth(&co.url(), &ClientAuth::default()).await;
    let (r, _) = run_job(&mut c, &zdt1(3), |_| {}).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_answers_in_plaintext_without_a_token() {
    use tonic_health::pb::health_check_response::ServingStatus;
    use tonic_health::pb::health_client::HealthClient;
    use tonic_health::pb::HealthCheckRequest;
    let dir = Dir::new("sec-health");
    let p = pki();
    let [_, cert, key, _, _] = write_pki(&dir, &p);
    let c = dir.file("client.token", CLIENT_TOKEN).display().to_string();
    let w = dir.file("worker.token", WORKER_TOKEN).display().to_string();
    let (co, lines) = coordinator(
        &dir,
        &[
            "--client-token-file",
            &c,
            "--worker-token-file",
            &w,
            "--tls-cert",
            &cert,
            "--tls-key",
            &key,
            "--health-listen",
            "127.0.0.1:0",
        ],
        &[],
        2,
    );
    let health_addr = lines[1]
        .strip_prefix("health on ")
        .unwrap_or_else(|| panic!("second line: {}", lines[1]))
        .to_string();
    let ch = tonic::transport::Endpoint::from_shared(format!("http://{health_addr}"))
        .expect("url")
        .timeout(Duration::from_secs(5))
        .connect()
        .await
        .expect("plaintext health port");
    let mut h = HealthClient::new(ch);
    for service in ["", "ascent.v1.Coordinator"] {
        let r = h
            .check(HealthCheckRequest {
                service: service.into(),
            })
            .await
            .expect("health without a token")
            .into_inner();
        assert_eq!(r.status, ServingStatus::Serving as i32, "{service}");
    }
    // The plaintext port serves health only.
    let ch = tonic::transport::Endpoint::from_shared(format!("http://{health_addr}"))
        .expect("url")
        .connect_lazy();
    let r = pb::coordinator_client::CoordinatorClient::new(ch)
        .list_jobs(pb::ListJobsRequest {})
        .await;
    refused(
        r,
        tonic::Code::Unimplemented,
        "not served on the health port",
    );
    // On the TLS port, health needs no token either, while the jobs do.
    let auth = ClientAuth {
        tls_ca_pem: Some(p.ca.clone()),
        ..ClientAuth::default()
    };
    let mut c = connect_auth(&https(&co), &auth).await;
    let r = c.list_jobs(pb::ListJobsRequest {}).await;
    refused(r, tonic::Code::Unauthenticated, "token");
    let tls = tonic::transport::ClientTlsConfig::new()
        .ca_certificate(tonic::transport::Certificate::from_pem(&p.ca));
    let ch = tonic::transport::Endpoint::from_shared(https(&co))
        .expect("url")
        .tls_config(tls)
        .expect("tls")
        .connect()
        .await
        .expect("tls connect");
    let r = HealthClient::new(ch)
        .check(HealthCheckRequest {
            service: String::new(),
        })
        .await
        .expect("health on the TLS port without a token")
        .into_inner();
    assert_eq!(r.status, ServingStatus::Serving as i32);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_registers_again_after_the_coordinator_restarts() {
    let dir = Dir::new("sec-reregister");
    let c = dir.file("client.token", CLIENT_TOKEN).display().to_string();
    let w = dir.file("worker.token", WORKER_TOKEN).display().to_string();
    let args = ["--client-token-file", &c, "--worker-token-file", &w];
    let (mut co, _) = coordinator(&dir, &args, &[], 1);
    let addr = co.addr.clone();
    let _worker = start_worker_with(&co.url(), &["--worker-token-file", &w], &[]);
    let auth = ClientAuth::token(CLIENT_TOKEN);
    wait_for_workers_with(&mut connect_auth(&co.url(), &auth).await, 1).await;
    co.kill();
    // A new coordinator on the same port knows no worker until the worker registers again.
    let mut a = strings(&["--listen", &addr, "--run-dir"]);
    a.push(dir.s("runs"));
    a.extend(strings(&args));
    let (co2, _) = Proc::spawn_with("ascent-coordinator", &a, &[], 1);
    assert_eq!(co2.addr, addr);
    let mut client = connect_auth(&co2.url(), &auth).await;
    wait_for_workers_with(&mut client, 1).await;
    let ws = client
        .list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list")
        .into_inner()
        .workers;
    assert_eq!(ws.len(), 1, "{ws:?}");
    assert_eq!(ws[0].origin, "registered");
}
