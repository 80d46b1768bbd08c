//! End-to-end test of `ascent dashboard` in a real headless browser (issue #29): a real
//! coordinator and two workers, a live ascent job, the real `ascent dashboard` process, and
//! Debian's `chromium --headless` loading its pages (`--dump-dom` for the DOM, `--screenshot`
//! for the picture kept as a CI artefact in `target/ci-artifacts/`).
//!
//! Checked: the job list and the job page load; the job page has its figures as inline SVG
//! (hypervolume history, the archipelago graph with one arrow per edge of the ring); while the
//! job runs the page reloads itself and its generation and hypervolume figure change between
//! two loads; once the job has ended the page stops reloading and shows the front, the best
//! individual's trajectory figures and its verification verdict. A second test, without a
//! browser: the client token is sent, an unknown job id is a 404 page naming the id, and a
//! dashboard whose coordinator cannot be reached serves a 503 page saying so, again and again.
//!
//! Without chromium the test fails when `CI` is set (`.ci/run` installs it) and otherwise
//! prints a note and passes.

use ascent_e2e::{bin_dir, job, strings, Cluster, Proc, TestDir};
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tonic::transport::Channel;

/// The chromium executable: `$CHROMIUM`, else `chromium` or `chromium-browser` on the PATH.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| [d.join("chromium"), d.join("chromium-browser")])
        .find(|p| p.is_file())
}

/// Headless chromium with a profile directory of its own (removed at the end).
struct Browser {
    exe: PathBuf,
    profile: TestDir,
}

impl Browser {
    /// Runs chromium on `url` with `args` (up to 90 s); returns its stdout.
    fn run(&self, url: &str, args: &[String]) -> String {
        let mut child = Command::new(&self.exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-dev-shm-usage",
                "--hide-scrollbars",
                "--no-first-run",
            ])
            .arg(format!("--user-data-dir={}", self.profile.0.display()))
            .args(args)
            .arg(url)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("start {}: {e}", self.exe.display()));
        let mut out = child.stdout.take().expect("stdout");
        let reader = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = out.read_to_string(&mut s);
            s
        });
        let t0 = Instant::now();
        let status = loop {
            if let Some(st) = child.try_wait().expect("wait for chromium") {
                break st;
            }
            if t0.elapsed() > Duration::from_secs(90) {
                let _ = child.kill();
                let _ = child.wait();
                panic!("chromium did not finish within 90 s on {url}");
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let stdout = reader.join().expect("chromium stdout");
        if !status.success() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                let _ = e.read_to_string(&mut err);
            }
            panic!("chromium failed ({status}) on {url}: {err}");
        }
        stdout
    }

    /// The DOM after loading `url` (its meta refresh does not fire before the dump).
    fn dom(&self, url: &str) -> String {
        let dom = self.run(url, &["--dump-dom".to_string()]);
        assert!(dom.contains("</html>"), "no document from {url}: {dom}");
        dom
    }

    /// A PNG screenshot of `url` (1400 px wide, `height` px high) into `path`.
    fn screenshot(&self, url: &str, path: &Path, height: u32) {
        let _ = std::fs::remove_file(path);
        self.run(
            url,
            &[
                format!("--screenshot={}", path.display()),
                format!("--window-size=1400,{height}"),
            ],
        );
        let png = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            png.len() > 10_000 && png.starts_with(b"\x89PNG"),
            "{} is not a screenshot ({} bytes)",
            path.display(),
            png.len()
        );
    }
}

/// `GET path` on `addr` with a plain HTTP/1.1 request: (status, body).
fn http_get(addr: &str, path: &str) -> (u16, String) {
    let mut s = std::net::TcpStream::connect(addr).expect("connect to the dashboard");
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut r = String::new();
    s.read_to_string(&mut r).expect("read the answer");
    let status = r
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no status line in {r}"));
    let body = r.split_once("\r\n\r\n").map(|b| b.1).unwrap_or("");
    (status, body.to_string())
}

/// The text of the table cell with `id`, tags left out.
fn text_of(dom: &str, id: &str) -> String {
    let key = format!("id=\"{id}\">");
    let start = dom
        .find(&key)
        .unwrap_or_else(|| panic!("no element #{id} in {dom}"))
        + key.len();
    let rest = &dom[start..];
    let cell = &rest[..rest.find("</td>").unwrap_or(rest.len())];
    let mut text = String::new();
    let mut in_tag = false;
    for ch in cell.chars() {
        match ch {
            '<' => in_tag = true,
            '>' => in_tag = false,
            c if !in_tag => text.push(c),
            _ => {}
        }
    }
    text
}

/// The inline figure `<figure id="id">...</figure>` of the page.
fn figure<'a>(dom: &'a str, id: &str) -> &'a str {
    let key = format!("<figure id=\"{id}\">");
    let start = dom
        .find(&key)
        .unwrap_or_else(|| panic!("no figure #{id} in the page"));
    let end = start + dom[start..].find("</figure>").expect("figure end");
    let f = &dom[start..end];
    assert!(f.contains("<svg"), "figure #{id} has no inline SVG");
    f
}

/// The completed generation shown on a job page ("12 of 1000000" -> 12).
fn generation(dom: &str) -> u32 {
    let t = text_of(dom, "generation");
    t.split_whitespace()
        .next()
        .and_then(|g| g.parse().ok())
        .unwrap_or_else(|| panic!("generation text `{t}`"))
}

/// The job's completed generation and state (GetJob).
async fn job_state(c: &mut CoordinatorClient<Channel>, id: &str) -> (u32, i32) {
    let s = c
        .get_job(pb::JobId { job_id: id.into() })
        .await
        .expect("get job")
        .into_inner()
        .summary
        .unwrap_or_default();
    (s.generation, s.state)
}

/// A ring of two islands (8 and 10) on the standard acceleration problem, stopped by wall time:
/// long enough to load its page twice while it runs, and then verified (it succeeds).
const LIVE_JOB: &str = r#"
name = "dashboard <live> & co"
seed = 29
[problem.ascent]
phase = "acceleration"
parameter_set = "alpha-phi"
nodes = 4
[[archipelago.islands]]
algorithm = "nsga2"
population = 8
[[archipelago.islands]]
algorithm = "moead"
population = 10
params = { neighbours = 5 }
[archipelago]
topology = "ring"
migration = { interval = 3, migrants = 2 }
[stop]
generations = 1000000
max_wall_time_s = 30
"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dashboard_in_headless_chromium_follows_a_live_job() {
    let Some(exe) = chromium() else {
        if std::env::var_os("CI").is_some() {
            panic!(
                "chromium is not installed (CI is set): the dashboard's browser test needs \
                 Debian's `chromium` package (apt-get install -y chromium; .ci/run installs it)"
            );
        }
        eprintln!(
            "note: dashboard browser test skipped: no chromium on the PATH (apt-get install -y \
             chromium, or set CHROMIUM); it fails instead when CI is set"
        );
        return;
    };
    // Build (or find) the binaries first, so that the time reported is the test's own.
    ascent_e2e::binaries();
    let t_start = Instant::now();
    let browser = Browser {
        exe,
        profile: TestDir::new("chromium"),
    };
    let artefacts = bin_dir().parent().expect("target dir").join("ci-artifacts");
    std::fs::create_dir_all(&artefacts).expect("artefact dir");

    let cluster = Cluster::start(2, 1, &[]).await;
    let curl = cluster.coordinator.url();
    let dash = dashboard(&curl, &["--refresh-s", "2"]);
    let base = format!("http://{}", dash.addr);

    let mut c = cluster.client().await;
    let id = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(pb::JobSpec::from(&job(LIVE_JOB))),
            ..Default::default()
        })
        .await
        .expect("submit")
        .into_inner()
        .job_id;
    // Wait for a few generations (and migrations) before the first look.
    let t0 = Instant::now();
    while job_state(&mut c, &id).await.0 < 4 {
        assert!(
            t0.elapsed() < Duration::from_secs(25),
            "the job made no progress"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }

    // The job list: the job, its escaped name, its state.
    let list = browser.dom(&format!("{base}/"));
    assert!(list.contains(&format!("href=\"/jobs/{id}\"")), "{list}");
    assert!(list.contains("dashboard &lt;live&gt; &amp; co"), "{list}");
    assert!(!list.contains("<live>"));
    assert!(list.contains("http-equiv=\"refresh\""));

    // The job page while the job runs: figures, reload, then a second load that has moved on.
    let url = format!("{base}/jobs/{id}");
    let first = browser.dom(&url);
    assert_eq!(text_of(&first, "state"), "running", "job ended too soon");
    assert!(first.contains("<meta http-equiv=\"refresh\" content=\"2\">"));
    let hv1 = figure(&first, "hypervolume-history").to_string();
    let graph = figure(&first, "archipelago");
    assert_eq!(
        graph.matches("<polyline").count(),
        2,
        "a ring of two islands has two edges"
    );
    assert!(first.contains("id=\"islands\""));
    assert!(first.contains("id=\"front\""));
    let g1 = generation(&first);
    let t_shot = Instant::now();
    browser.screenshot(&url, &artefacts.join("dashboard.png"), 2600);
    eprintln!(
        "screenshot {} ({:.1} s)",
        artefacts.join("dashboard.png").display(),
        t_shot.elapsed().as_secs_f64()
    );
    let t0 = Instant::now();
    while job_state(&mut c, &id).await.0 <= g1 + 2 {
        assert!(t0.elapsed() < Duration::from_secs(20), "the job stalled");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let second = browser.dom(&url);
    assert_eq!(text_of(&second, "state"), "running", "job ended too soon");
    let g2 = generation(&second);
    assert!(
        g2 > g1,
        "generation did not advance between loads: {g1} then {g2}"
    );
    assert_ne!(
        figure(&second, "hypervolume-history"),
        hv1,
        "the hypervolume figure did not change"
    );

    // The ended job: no reload, the front, the best flight's figures and its verification.
    let t0 = Instant::now();
    loop {
        let (_, state) = job_state(&mut c, &id).await;
        if state == pb::JobState::Succeeded as i32 {
            break;
        }
        assert!(
            ![pb::JobState::Failed as i32, pb::JobState::Cancelled as i32].contains(&state),
            "the job ended {state}"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(90),
            "the job did not end"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    let done = browser.dom(&url);
    assert_eq!(text_of(&done, "state"), "succeeded");
    assert!(!done.contains("http-equiv=\"refresh\""));
    figure(&done, "hypervolume-history");
    figure(&done, "front");
    assert_eq!(figure(&done, "archipelago").matches("<polyline").count(), 2);
    for f in [
        "trajectory-altitude-velocity",
        "trajectory-time-histories",
        "trajectory-controls-energy",
    ] {
        figure(&done, f);
    }
    assert!(
        done.contains("class=\"verdict\""),
        "no verification verdict"
    );
    browser.screenshot(&url, &artefacts.join("dashboard-ended.png"), 5200);

    eprintln!(
        "dashboard browser test: {:.1} s after the build",
        t_start.elapsed().as_secs_f64()
    );
}

/// `ascent dashboard --coordinator URL --listen 127.0.0.1:0` with `extra` flags.
fn dashboard(url: &str, extra: &[&str]) -> Proc {
    let mut a = strings(&["dashboard", "--coordinator", url, "--listen", "127.0.0.1:0"]);
    a.extend(strings(extra));
    Proc::spawn_with("ascent", &a, &[], 1).0
}

/// No browser needed: the dashboard sends the client token as the other client commands do
/// (with `--token-file` the list loads, without it the page says that the coordinator refused
/// the request); an unknown job id is a 404 page naming the id (escaped), an unknown page a
/// 404; a coordinator that cannot be reached gives a 503 page saying so, on every request.
#[test]
fn dashboard_tokens_and_error_pages() {
    let dir = TestDir::new("dash-token");
    let token = "client-token-dashboard-0123456789abcdef";
    let token_file = dir.file_arg("client.token", &format!("{token}\n"));
    let (co, _) = Proc::spawn_with(
        "ascent-coordinator",
        &strings(&["--listen", "127.0.0.1:0", "--run-dir", &dir.s("runs")]),
        &[
            ("ASCENT_CLIENT_TOKEN", token),
            (
                "ASCENT_WORKER_TOKEN",
                "worker-token-dashboard-0123456789abcdef",
            ),
        ],
        1,
    );
    let with = dashboard(&co.url(), &["--token-file", &token_file]);
    let (status, body) = http_get(&with.addr, "/");
    assert_eq!(status, 200, "{body}");
    assert!(body.contains("0 jobs"), "{body}");
    let (status, body) = http_get(&with.addr, "/jobs/no-such-job%3Cb%3E");
    assert_eq!(status, 404, "{body}");
    assert!(
        body.contains("No job no-such-job&lt;b&gt; on the coordinator"),
        "{body}"
    );
    let (status, _) = http_get(&with.addr, "/nowhere");
    assert_eq!(status, 404);

    let without = dashboard(&co.url(), &[]);
    let (status, body) = http_get(&without.addr, "/");
    assert_eq!(status, 502, "{body}");
    assert!(
        body.contains("The coordinator refused the request"),
        "{body}"
    );
    assert!(body.contains("Unauthenticated"), "{body}");

    let lost = dashboard("http://127.0.0.1:1", &[]);
    for path in ["/", "/jobs/x", "/"] {
        let (status, body) = http_get(&lost.addr, path);
        assert_eq!(status, 503, "{body}");
        assert!(
            body.contains("Cannot reach the coordinator at <code>http://127.0.0.1:1</code>"),
            "{body}"
        );
    }
}
