//! More than one host (issue #27 item 8): the coordinator and two workers each in a network
//! namespace of its own, made by the test (`ascent_e2e::netns`: veth pairs on a bridge, one
//! /24 of 10.77.K.0, names `<role>.<id>.ascent.test` in each namespace's /etc/hosts), running
//! the real binaries through `ip netns exec`; the test process reaches them over the bridge.
//!
//! - `mutual_tls_between_hosts_by_name`: TLS everywhere (coordinator, workers, both directions
//!   mutual), every certificate issued for a host's name (the coordinator's also for its
//!   address): workers reach the coordinator by name, the coordinator reaches the workers by
//!   the names they advertise, the test client by address and by name.
//! - `partitioned_worker_re_registers_and_the_result_hash_is_unchanged`: one worker's cable is
//!   unplugged mid-job (its bridge port down) for longer than a lease, then plugged in again.
//!   The job's result hash equals an undisturbed run's, and the worker registers again.
//!
//! Where namespaces cannot be made (not root, no iproute2) each test prints `SKIPPED: ...` to
//! stderr and returns (`ASCENT_REQUIRE_NETNS=1` makes that a failure). Waits are bounded polls;
//! the figures printed (partition length, time to re-register) are measurements, not
//! assertions. Processes are killed, namespaces and files removed on drop, also on failure.

use ascent_coordinator::archipelago::run_spec_in_process;
use ascent_coordinator::spec::JobSpec;
use ascent_e2e::netns::{ip, net_or_skip, Net};
use ascent_e2e::{
    connect_auth, job, result_hash, run_job, strings, wait_for_workers_with, zdt1_toml,
    AuthChannel, ClientAuth, Proc, TestDir as Dir,
};
use ascent_proto::pb;
use std::io::BufRead;
use std::process::Stdio;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Upper bound of each test once the binaries are built.
const TEST_TIMEOUT: Duration = Duration::from_secs(150);

/// Every host has its own port space: fixed ports, known before the processes start (a worker
/// advertises its URL at start).
const COORDINATOR_PORT: u16 = 50051;
const WORKER_PORT: u16 = 50061;

const ROLES: [&str; 3] = ["coordinator", "worker-1", "worker-2"];

const CLIENT_TOKEN: &str = "client-token-netns-0123456789abcdef";
const WORKER_TOKEN: &str = "worker-token-netns-0123456789abcdef";

type Client = pb::coordinator_client::CoordinatorClient<AuthChannel>;

async fn bounded<F: std::future::Future<Output = ()>>(f: F) {
    ascent_e2e::binaries();
    tokio::time::timeout(TEST_TIMEOUT, f)
        .await
        .expect("test did not finish within its time bound");
}

async fn workers(c: &mut Client) -> Vec<pb::WorkerInfo> {
    c.list_workers(pb::ListWorkersRequest {})
        .await
        .expect("list workers")
        .into_inner()
        .workers
}

/// ZDT1 (10 variables) on a ring of two NSGA-II islands with migration.
fn ring(name: &str, generations: u32, seed: u64) -> JobSpec {
    job(&zdt1_toml(
        &format!("name = \"{name}\"\nseed = {seed}\nreference_point = [11.0, 11.0]"),
        10,
        &[("nsga2", 40), ("nsga2", 40)],
        "[archipelago]\ntopology = \"ring\"\nmigration = { interval = 5, migrants = 2 }",
        generations,
    ))
}

/// The result front: (island, f, x) of each member.
fn front_of(r: &pb::JobResult) -> Vec<(usize, Vec<f64>, Vec<f64>)> {
    r.front
        .iter()
        .map(|i| (i.island as usize, i.f.clone(), i.x.clone()))
        .collect()
}

/// The front of the in-process run of `spec` (the archipelago, migrations included, without
/// network; coordinator/src/archipelago.rs).
fn in_process_front(spec: &JobSpec) -> Vec<(usize, Vec<f64>, Vec<f64>)> {
    run_spec_in_process(spec)
        .expect("in-process run")
        .front()
        .into_iter()
        .map(|(island, i)| (island, i.f, i.x))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// TLS with the hosts' names
// ---------------------------------------------------------------------------------------------

/// A CA and leaf certificates (PEM) issued by it.
struct Ca {
    pem: String,
    issuer: rcgen::Issuer<'static, rcgen::KeyPair>,
}

impl Ca {
    fn new() -> Self {
        use rcgen::{BasicConstraints, CertificateParams, DnType, IsCa, Issuer, KeyPair};
        let key = KeyPair::generate().expect("ca key");
        let mut params = CertificateParams::new(Vec::<String>::new()).expect("ca params");
        params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
        params
            .distinguished_name
            .push(DnType::CommonName, "ascent netns test CA");
        let cert = params.self_signed(&key).expect("ca cert");
        Ca {
            pem: cert.pem(),
            issuer: Issuer::new(params, key),
        }
    }

    /// A certificate and key for `names` (DNS names; strings that parse as IP addresses become
    /// IP SANs).
    fn leaf(&self, names: &[&str]) -> (String, String) {
        use rcgen::{CertificateParams, DnType, KeyPair};
        let key = KeyPair::generate().expect("key");
        let mut p = CertificateParams::new(strings(names)).expect("params");
        p.distinguished_name.push(DnType::CommonName, names[0]);
        let cert = p.signed_by(&key, &self.issuer).expect("sign");
        (cert.pem(), key.serialize_pem())
    }
}

/// One TLS connection attempt to `url` verifying the server certificate for `domain` (the URL's
/// host when `None`), presenting `identity`; returns the outcome of ListJobs.
async fn list_jobs_over_tls(
    url: &str,
    domain: Option<&str>,
    ca: &str,
    identity: &(String, String),
) -> Result<usize, String> {
    use tonic::transport::{Certificate, ClientTlsConfig, Endpoint, Identity};
    let mut tls = ClientTlsConfig::new()
        .ca_certificate(Certificate::from_pem(ca))
        .identity(Identity::from_pem(&identity.0, &identity.1));
    if let Some(d) = domain {
        tls = tls.domain_name(d);
    }
    let ch = Endpoint::from_shared(url.to_string())
        .map_err(|e| e.to_string())?
        .connect_timeout(Duration::from_secs(5))
        .timeout(Duration::from_secs(10))
        .tls_config(tls)
        .map_err(|e| e.to_string())?
        .connect()
        .await
        .map_err(|e| format!("{e:?}"))?;
    pb::coordinator_client::CoordinatorClient::new(ch)
        .list_jobs(pb::ListJobsRequest {})
        .await
        .map(|r| r.into_inner().jobs.len())
        .map_err(|e| format!("{e:?}"))
}

/// Mutual TLS between three hosts, by name. The coordinator's certificate names it and its
/// address, each worker's only its name; one client certificate serves the coordinator (toward
/// the workers), the workers (toward the coordinator) and the test. Workers register with
/// `https://coordinator.<id>.ascent.test` and advertise `https://worker-N.<id>.ascent.test`,
/// so every hop resolves a name through the namespace's /etc/hosts and verifies it against a
/// certificate. The job equals the in-process run bit for bit and both workers evaluated part
/// of it without a failure. From the test host: the coordinator's address verifies (IP SAN),
/// its name verifies, another host's name (a valid certificate of the same CA, for another
/// host) is refused. The CLI run inside a worker's namespace lists the job by name.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mutual_tls_between_hosts_by_name() {
    let Some(net) = net_or_skip("netns::mutual_tls_between_hosts_by_name", &ROLES) else {
        return;
    };
    bounded(async {
        let dir = Dir::new("netns-tls");
        let hosts = &net.hosts;
        let ca = Ca::new();
        let ca_file = dir.file_arg("ca.pem", &ca.pem);
        let (cert, key) = ca.leaf(&[&hosts[0].name, &hosts[0].ip]);
        let (co_cert, co_key) = (dir.file_arg("co.pem", &cert), dir.file_arg("co.key", &key));
        let client = ca.leaf(&["ascent-client"]);
        let (cl_cert, cl_key) = (
            dir.file_arg("cl.pem", &client.0),
            dir.file_arg("cl.key", &client.1),
        );
        let co_url = format!("https://{}:{COORDINATOR_PORT}", hosts[0].name);
        let (_co, _) = net.spawn(
            0,
            "ascent-coordinator",
            &strings(&[
                "--listen",
                &format!("{}:{COORDINATOR_PORT}", hosts[0].ip),
                "--run-dir",
                &dir.s("runs"),
                "--chunk-size",
                "2",
                "--tls-cert",
                &co_cert,
                "--tls-key",
                &co_key,
                "--tls-client-ca",
                &ca_file,
                "--worker-tls-ca",
                &ca_file,
                "--worker-tls-cert",
                &cl_cert,
                "--worker-tls-key",
                &cl_key,
            ]),
            &[],
            1,
        );
        let mut advertised = Vec::new();
        let mut procs: Vec<Proc> = Vec::new();
        for (i, host) in hosts.iter().enumerate().skip(1) {
            let (cert, key) = ca.leaf(&[&host.name]);
            let (w_cert, w_key) = (
                dir.file_arg(&format!("w{i}.pem"), &cert),
                dir.file_arg(&format!("w{i}.key"), &key),
            );
            let url = format!("https://{}:{WORKER_PORT}", host.name);
            let (w, _) = net.spawn(
                i,
                "ascent-worker",
                &strings(&[
                    "--listen",
                    &format!("{}:{WORKER_PORT}", host.ip),
                    "--threads",
                    "1",
                    "--coordinator",
                    &co_url,
                    "--advertise",
                    &url,
                    "--tls-cert",
                    &w_cert,
                    "--tls-key",
                    &w_key,
                    "--tls-client-ca",
                    &ca_file,
                    "--tls-ca",
                    &ca_file,
                    "--tls-client-cert",
                    &cl_cert,
                    "--tls-client-key",
                    &cl_key,
                ]),
                &[],
                1,
            );
            procs.push(w);
            advertised.push(url);
        }
        // The test host has no name for the coordinator: it connects to the address, which the
        // coordinator's certificate also names.
        let auth = ClientAuth {
            tls_ca_pem: Some(ca.pem.clone()),
            client_cert_pem: Some(client.clone()),
            ..ClientAuth::default()
        };
        let by_ip = format!("https://{}:{COORDINATOR_PORT}", hosts[0].ip);
        let mut c = connect_auth(&by_ip, &auth).await;
        wait_for_workers_with(&mut c, 2).await;
        let spec = ring("netns-tls", 12, 11);
        let (r, _) = run_job(&mut c, &spec, |_| {}).await;
        assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
        assert_eq!(
            front_of(&r),
            in_process_front(&spec),
            "front differs from the in-process run"
        );
        let ws = workers(&mut c).await;
        let mut listed: Vec<String> = ws.iter().map(|w| w.address.clone()).collect();
        listed.sort();
        assert_eq!(listed, advertised, "{ws:?}");
        for w in &ws {
            assert!(w.healthy && w.evaluations > 0 && w.failures == 0, "{w:?}");
        }
        println!(
            "netns TLS: hosts {:?}; job {} succeeded, result hash {}; workers {:?}",
            hosts
                .iter()
                .map(|h| format!("{} = {}", h.name, h.ip))
                .collect::<Vec<_>>(),
            r.job_id,
            result_hash(&r),
            ws.iter()
                .map(|w| (w.address.as_str(), w.evaluations))
                .collect::<Vec<_>>()
        );
        // Name checks from the test host, over the coordinator's address.
        let by_name = list_jobs_over_tls(&by_ip, Some(&hosts[0].name), &ca.pem, &client).await;
        assert_eq!(by_name, Ok(1), "verified as {}", hosts[0].name);
        let other = list_jobs_over_tls(&by_ip, Some(&hosts[1].name), &ca.pem, &client).await;
        let e = other.expect_err("the coordinator's certificate passed for a worker's name");
        println!("netns TLS: as {}: refused: {e}", hosts[1].name);
        // The CLI inside worker-1's host reaches the coordinator by name.
        let out = net
            .command(1, "ascent", "warn", &[])
            .args([
                "list",
                "--coordinator",
                &co_url,
                "--tls-ca",
                &ca_file,
                "--tls-cert",
                &cl_cert,
                "--tls-key",
                &cl_key,
            ])
            .stdin(Stdio::null())
            .output()
            .expect("run ascent list");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && stdout.contains("netns-tls"),
            "ascent list: {}\n{stdout}{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        drop(procs);
    })
    .await;
}

// ---------------------------------------------------------------------------------------------
// A partitioned worker
// ---------------------------------------------------------------------------------------------

/// Lines of a process's stderr with the time each was read, echoed to this process's stderr.
#[derive(Clone, Default)]
struct Log(Arc<Mutex<Vec<(Instant, String)>>>);

impl Log {
    fn follow(&self, proc: &mut Proc) {
        let err = proc.child.stderr.take().expect("piped stderr");
        let lines = self.0.clone();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(err).lines() {
                let Ok(line) = line else { break };
                eprintln!("{line}");
                lines
                    .lock()
                    .unwrap()
                    .push((Instant::now(), strip_ansi(&line)));
            }
        });
    }

    /// Times of the lines that contain every one of `needles`.
    fn times(&self, needles: &[&str]) -> Vec<Instant> {
        self.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, l)| needles.iter().all(|n| l.contains(n)))
            .map(|(t, _)| *t)
            .collect()
    }
}

fn strip_ansi(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// When the partition of a host began (the link is down) and ended (just before the link is
/// set up again).
#[derive(Default)]
struct Partition {
    down: Option<Instant>,
    up: Option<Instant>,
}

/// Unplugs bridge `port` now and plugs it in again after `length` (in a thread, so that the
/// job's event stream is not held up).
fn partition(port: String, length: Duration, p: Arc<Mutex<Partition>>) {
    ip(&["link", "set", &port, "down"]).expect("link down");
    p.lock().unwrap().down = Some(Instant::now());
    std::thread::spawn(move || {
        std::thread::sleep(length);
        // Taken before the command: nothing can cross the link before this instant.
        p.lock().unwrap().up = Some(Instant::now());
        ip(&["link", "set", &port, "up"]).expect("link up");
    });
}

/// Seconds from `a` to `b`.
fn secs(a: Instant, b: Instant) -> f64 {
    b.saturating_duration_since(a).as_secs_f64()
}

/// Worker-1 of two is cut off mid-job (at generation 5 of 80: its bridge port down) for 15 s,
/// longer than a lease (10 s), then connected again. Tokens protect both roles (the hosts
/// listen on non-loopback addresses). Each batch takes 40 ms longer on the workers
/// (`ASCENT_WORKER_FAULTS=delay-ms=40`), so the job's pace is set by the delay rather than by
/// the machine's load: about 16 s undisturbed, long enough for worker-1 to come back mid-job.
/// The chunks it held are reassigned (deadline 2 s) and the job goes on with worker-2. After
/// the link is up, the worker registers again (the coordinator logs `worker registered` for its
/// address after the link came up) and is listed healthy. The job's result hash equals that
/// of an undisturbed run of the same spec and seed on the same hosts afterwards, in which
/// worker-1 evaluates again, and its front equals the in-process run (migrations included).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn partitioned_worker_re_registers_and_the_result_hash_is_unchanged() {
    let Some(net) = net_or_skip(
        "netns::partitioned_worker_re_registers_and_the_result_hash_is_unchanged",
        &ROLES,
    ) else {
        return;
    };
    bounded(partitioned_worker_run(&net)).await;
}

async fn partitioned_worker_run(net: &Net) {
    const LENGTH: Duration = Duration::from_secs(15);
    const GENERATIONS: u32 = 80;
    let dir = Dir::new("netns-part");
    let hosts = &net.hosts;
    let client_token = dir.file_arg("client.token", &format!("{CLIENT_TOKEN}\n"));
    let worker_token = dir.file_arg("worker.token", &format!("{WORKER_TOKEN}\n"));
    let co_url = format!("http://{}:{COORDINATOR_PORT}", hosts[0].ip);
    let mut cmd = net.command(0, "ascent-coordinator", "info", &[("NO_COLOR", "1")]);
    cmd.stderr(Stdio::piped());
    let (mut co, _) = Proc::spawn_cmd(
        cmd,
        "ascent-coordinator",
        &strings(&[
            "--listen",
            &format!("{}:{COORDINATOR_PORT}", hosts[0].ip),
            "--run-dir",
            &dir.s("runs"),
            "--client-token-file",
            &client_token,
            "--worker-token-file",
            &worker_token,
            "--chunk-size",
            "8",
            "--chunk-timeout-s",
            "2",
        ]),
        1,
    );
    let log = Log::default();
    log.follow(&mut co);
    let victim = format!("http://{}:{WORKER_PORT}", hosts[1].ip);
    let _workers: Vec<Proc> = (1..=2)
        .map(|i| {
            net.spawn(
                i,
                "ascent-worker",
                &strings(&[
                    "--listen",
                    &format!("{}:{WORKER_PORT}", hosts[i].ip),
                    "--threads",
                    "1",
                    "--coordinator",
                    &co_url,
                    "--worker-token-file",
                    &worker_token,
                ]),
                &[("ASCENT_WORKER_FAULTS", "delay-ms=40")],
                1,
            )
            .0
        })
        .collect();
    let registered_after = |after: Instant| {
        log.times(&["worker registered", &format!("address={victim}")])
            .into_iter()
            .find(|t| *t > after)
    };
    let victim_info = |ws: &[pb::WorkerInfo]| ws.iter().find(|w| w.address == victim).cloned();
    let mut c = connect_auth(&co_url, &ClientAuth::token(CLIENT_TOKEN)).await;
    wait_for_workers_with(&mut c, 2).await;

    // The disturbed run, followed from a task while this one watches worker-1.
    let spec = ring("netns-partition", GENERATIONS, 29);
    let cut = Arc::new(Mutex::new(Partition::default()));
    let t0 = Instant::now();
    let job = tokio::spawn({
        let (mut c, spec, cut) = (c.clone(), spec.clone(), cut.clone());
        let port = hosts[1].port.clone();
        async move {
            let mut cut_at = None;
            let (r, _) = run_job(&mut c, &spec, |ev| {
                if ev.generation >= 5 && cut_at.is_none() {
                    cut_at = Some(ev.generation);
                    partition(port.clone(), LENGTH, cut.clone());
                }
            })
            .await;
            (r, cut_at, Instant::now())
        }
    });
    // Until the link is up again and worker-1 has registered again and is listed healthy.
    let rejoined = loop {
        let up = cut.lock().unwrap().up;
        if let Some(again) = up.and_then(registered_after) {
            let ws = workers(&mut c).await;
            if let Some(w) = victim_info(&ws).filter(|w| w.healthy) {
                break (again, Instant::now(), w.evaluations, job.is_finished());
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(100),
            "worker-1 did not register again: {:?}",
            workers(&mut c).await
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    let (again, healthy_at, evals_at_rejoin, finished_before) = rejoined;
    let (disturbed, cut_at, ended) = job.await.expect("disturbed job task");
    assert_eq!(
        disturbed.state,
        pb::JobState::Succeeded as i32,
        "{}",
        disturbed.message
    );
    let (down, up) = {
        let p = cut.lock().unwrap();
        (p.down.expect("cut"), p.up.expect("reconnected"))
    };
    let expired = log
        .times(&["worker lease expired", &format!("address={victim}")])
        .into_iter()
        .find(|t| *t > down);
    let d = disturbed.dispatch.expect("dispatch stats");
    let evals_end = victim_info(&workers(&mut c).await).map_or(0, |w| w.evaluations);

    // The undisturbed run, both workers connected: worker-1 evaluates again.
    let t1 = Instant::now();
    let (clean, _) = run_job(&mut c, &spec, |_| {}).await;
    let clean_s = t1.elapsed().as_secs_f64();
    assert_eq!(
        clean.state,
        pb::JobState::Succeeded as i32,
        "{}",
        clean.message
    );
    let evals_clean = victim_info(&workers(&mut c).await).map_or(0, |w| w.evaluations);
    let (h_disturbed, h_clean) = (result_hash(&disturbed), result_hash(&clean));
    println!(
        "netns partition: worker-1 ({victim}) cut at generation {} of {GENERATIONS} for \
         {:.1} s (link down -> up); its lease expired {}; it registered again {:.2} s after the \
         link came up and was listed healthy {:.2} s after; {}; disturbed job {:.1} s \
         (chunk timeouts {}, retries {}), undisturbed {clean_s:.1} s (worker-1 evaluated {}); \
         result hash {h_disturbed} (disturbed) vs {h_clean} (undisturbed): {}",
        cut_at.unwrap_or(0),
        secs(down, up),
        expired.map_or("not seen".into(), |t| format!(
            "{:.2} s after the cut",
            secs(down, t)
        )),
        secs(up, again),
        secs(up, healthy_at),
        if finished_before {
            "the job had ended before".to_string()
        } else {
            format!(
                "it then evaluated {} vectors of the disturbed job",
                evals_end - evals_at_rejoin
            )
        },
        secs(t0, ended),
        d.timeouts,
        d.retries,
        evals_clean - evals_end,
        if h_disturbed == h_clean {
            "equal"
        } else {
            "DIFFERENT"
        }
    );
    assert_eq!(h_disturbed, h_clean, "the partition changed the result");
    assert_eq!(
        front_of(&disturbed),
        in_process_front(&spec),
        "front differs from the in-process run"
    );
    assert!(
        evals_clean > evals_end,
        "worker-1 evaluated nothing after it registered again"
    );
}
