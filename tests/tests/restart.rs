//! End-to-end tests of coordinator restarts and run-directory write failures (issue 7, Faults 4
//! and 5) with real processes: the coordinator is killed with SIGKILL mid-job and restarted on
//! the same address and run directory; the job resumes from its checkpoint under the same id and
//! its result equals an uninterrupted run bit for bit (populations, front, migrations,
//! hypervolume history, evaluations); a finished job's result is served again; a checkpoint of
//! another format version is refused with a clear message; a full disk (/dev/full) and a run
//! directory replaced by a file mid-job are reported while the job completes and the
//! coordinator keeps serving. Workers are given to the coordinator with `--worker URL`, so the
//! restarted coordinator finds them without re-registration.

use ascent_coordinator::jobs::is_terminal;
use ascent_coordinator::spec::JobSpec;
use ascent_e2e::{connect, job, run_job, start_worker, temp_dir, zdt1_toml, Proc};
use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tonic::transport::Channel;

/// A coordinator on `listen` with static workers, and its run directory.
struct Setup {
    coordinator: Proc,
    workers: Vec<Proc>,
    run_dir: PathBuf,
    /// The coordinator's `--checkpoint-interval-s`.
    checkpoint_interval_s: f64,
}

/// Checkpoints at every generation boundary (`--checkpoint-interval-s 0`): most tests here
/// kill or break the coordinator at a given generation and check what the checkpoints of the
/// generations around it hold.
const EVERY_BOUNDARY: f64 = 0.0;

fn spawn_coordinator(
    listen: &str,
    run_dir: &Path,
    workers: &[Proc],
    checkpoint_interval_s: f64,
) -> Proc {
    let mut args: Vec<String> = vec![
        "--listen".into(),
        listen.into(),
        "--run-dir".into(),
        run_dir.display().to_string(),
        "--checkpoint-interval-s".into(),
        checkpoint_interval_s.to_string(),
    ];
    for w in workers {
        args.push("--worker".into());
        args.push(w.url());
    }
    Proc::spawn("ascent-coordinator", &args)
}

impl Setup {
    async fn start(n_workers: usize) -> Setup {
        Setup::start_with(n_workers, EVERY_BOUNDARY).await
    }

    async fn start_with(n_workers: usize, checkpoint_interval_s: f64) -> Setup {
        let run_dir = temp_dir("restart");
        let workers: Vec<Proc> = (0..n_workers).map(|_| start_worker(None, 1)).collect();
        let coordinator =
            spawn_coordinator("127.0.0.1:0", &run_dir, &workers, checkpoint_interval_s);
        let s = Setup {
            coordinator,
            workers,
            run_dir,
            checkpoint_interval_s,
        };
        s.wait_for_workers().await;
        s
    }

    async fn client(&self) -> CoordinatorClient<Channel> {
        connect(&self.coordinator.url()).await
    }

    async fn wait_for_workers(&self) {
        let mut c = self.client().await;
        let t0 = Instant::now();
        loop {
            let ws = c
                .list_workers(pb::ListWorkersRequest {})
                .await
                .expect("list workers")
                .into_inner()
                .workers;
            if ws.iter().filter(|w| w.healthy).count() >= self.workers.len() {
                return;
            }
            assert!(t0.elapsed() < Duration::from_secs(30), "workers: {ws:?}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    /// SIGKILL the coordinator, then start it again on the same address and run directory.
    async fn kill_and_restart(&mut self) {
        let addr = self.coordinator.addr.clone();
        self.coordinator.kill();
        let t0 = Instant::now();
        loop {
            // The port may take a moment to be free again.
            let probe = std::net::TcpListener::bind(&addr);
            if probe.is_ok() || t0.elapsed() > Duration::from_secs(10) {
                break;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        self.coordinator = spawn_coordinator(
            &addr,
            &self.run_dir,
            &self.workers,
            self.checkpoint_interval_s,
        );
        assert_eq!(self.coordinator.addr, addr, "same address");
        self.wait_for_workers().await;
    }
}

impl Drop for Setup {
    fn drop(&mut self) {
        self.coordinator.kill();
        for w in &mut self.workers {
            w.kill();
        }
        let _ = std::fs::remove_dir_all(&self.run_dir);
    }
}

/// Sends `sig` (e.g. `-STOP`, `-CONT`) to every process of `procs`.
fn signal_all(procs: &[Proc], sig: &str) {
    for p in procs {
        let st = std::process::Command::new("kill")
            .args([sig, &p.child.id().to_string()])
            .status()
            .expect("run kill");
        assert!(st.success(), "kill {sig}");
    }
}

async fn submit(c: &mut CoordinatorClient<Channel>, spec: &JobSpec) -> String {
    c.submit_job(pb::SubmitJobRequest {
        spec: Some(pb::JobSpec::from(spec)),
        ..Default::default()
    })
    .await
    .expect("submit")
    .into_inner()
    .job_id
}

/// Follows the job's events until `stop(event)` is true or the stream ends (bounded: 120 s).
async fn watch_until(
    c: &mut CoordinatorClient<Channel>,
    id: &str,
    mut stop: impl FnMut(&pb::ProgressEvent) -> bool,
) -> Vec<pb::ProgressEvent> {
    let mut stream = c
        .watch_job(pb::JobId { job_id: id.into() })
        .await
        .expect("watch")
        .into_inner();
    let mut events = Vec::new();
    let t0 = Instant::now();
    while let Some(ev) = tokio::time::timeout(Duration::from_secs(120), stream.message())
        .await
        .expect("event within 120 s")
        .expect("event")
    {
        let done = stop(&ev);
        events.push(ev);
        if done {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "job too slow");
    }
    events
}

async fn result(c: &mut CoordinatorClient<Channel>, id: &str) -> pb::JobResult {
    c.get_result(pb::JobId { job_id: id.into() })
        .await
        .expect("result")
        .into_inner()
}

/// Every population member's bits, island by island.
fn population_bits(r: &pb::JobResult) -> Vec<(u32, Vec<u64>)> {
    r.populations
        .iter()
        .map(|p| {
            (
                p.island,
                p.individuals
                    .iter()
                    .flat_map(|i| i.x.iter().chain(&i.f).chain(&i.raw).map(|v| v.to_bits()))
                    .collect(),
            )
        })
        .collect()
}

fn front_bits(r: &pb::JobResult) -> Vec<(u32, Vec<u64>)> {
    r.front
        .iter()
        .map(|i| {
            (
                i.island,
                i.x.iter().chain(&i.f).map(|v| v.to_bits()).collect(),
            )
        })
        .collect()
}

fn history_bits(r: &pb::JobResult) -> Vec<(u32, u32, u64, Vec<u64>)> {
    r.hypervolume_history
        .iter()
        .map(|h| {
            (
                h.generation,
                h.stage,
                h.union.to_bits(),
                h.islands.iter().map(|v| v.to_bits()).collect(),
            )
        })
        .collect()
}

fn assert_same_run(resumed: &pb::JobResult, clean: &pb::JobResult) {
    assert_eq!(
        resumed.state,
        pb::JobState::Succeeded as i32,
        "{}",
        resumed.message
    );
    assert_eq!(
        population_bits(resumed),
        population_bits(clean),
        "populations"
    );
    assert_eq!(front_bits(resumed), front_bits(clean), "front");
    assert_eq!(resumed.migrations, clean.migrations, "migration log");
    assert_eq!(
        history_bits(resumed),
        history_bits(clean),
        "hypervolume history"
    );
    assert_eq!(resumed.evaluations, clean.evaluations, "evaluations");
    assert_eq!(
        shrink_bits(resumed),
        shrink_bits(clean),
        "bounds-shrink records"
    );
    assert_eq!(resumed.generations, clean.generations);
    assert_eq!(resumed.hypervolume.to_bits(), clean.hypervolume.to_bits());
    assert_eq!(resumed.reference_point, clean.reference_point);
}

/// Every bounds-shrink record (JobResult.shrinks) as bits.
fn shrink_bits(r: &pb::JobResult) -> Vec<Vec<u64>> {
    r.shrinks
        .iter()
        .map(|s| {
            let mut v = vec![
                u64::from(s.stage),
                u64::from(s.generation),
                u64::from(s.island),
                u64::from(s.feasible),
            ];
            for part in [&s.x, &s.raw, &s.lower, &s.upper] {
                v.extend(part.iter().map(|x| x.to_bits()));
            }
            v
        })
        .collect()
}

/// The ring's one shrink (stage 1 at generation 40, C = 0.2) is recorded: its centre lies in
/// its box, the box is Eq 5.49's (x -/+ 0.2|x| clipped to [0, 1], or +-0.2 for x = 0), and every
/// final member lies inside it.
fn assert_ring3_shrink(r: &pb::JobResult) {
    assert_eq!(r.shrinks.len(), 1, "one shrink");
    let s = &r.shrinks[0];
    assert_eq!((s.stage, s.generation), (1, 40));
    assert_eq!(s.x.len(), 30);
    assert_eq!(s.raw.len(), r.raw_names.len());
    for (j, &x) in s.x.iter().enumerate() {
        let half = if x == 0.0 { 0.2 } else { 0.2 * x.abs() };
        assert_eq!(s.lower[j], (x - half).max(0.0).min(x), "lower {j}");
        assert_eq!(s.upper[j], (x + half).min(1.0).max(x), "upper {j}");
    }
    for p in &r.populations {
        for i in &p.individuals {
            assert!(
                i.x.iter()
                    .zip(s.lower.iter().zip(&s.upper))
                    .all(|(v, (lo, hi))| lo <= v && v <= hi),
                "island {} member outside the shrunk box",
                p.island
            );
        }
    }
}

/// Sync ZDT1 ring of three islands of different algorithms, with best-kill migration (refills
/// pending at checkpoints) and a second stage that shrinks the bounds.
fn ring3(generations: u32) -> JobSpec {
    job(&zdt1_toml(
        "name = \"e2e-restart-ring3\"\nseed = 404\nreference_point = [11.0, 11.0]",
        0,
        &[("nsga2", 20), ("moead", 21), ("nsga2-tabu", 16)],
        r#"
        [archipelago]
        topology = "ring"
        migration = { interval = 3, migrants = 2, selection = "best-kill", replacement = "fair" }
        [[stages]]
        start_generation = 0
        objectives = ["f1", "f2"]
        [[stages]]
        start_generation = 40
        objectives = ["f1", "f2"]
        shrink_bounds = 0.2
        "#,
        generations,
    ))
}

/// Runs `spec` cleanly, then again with a SIGKILL of the coordinator once generation `kill_at`
/// is reported, a restart on the same address and run directory, and compares. Returns the
/// resumed run's result.
async fn kill_resume_compare(spec: JobSpec, kill_at: u32) -> pb::JobResult {
    kill_resume_compare_with(spec, kill_at, EVERY_BOUNDARY).await
}

/// [`kill_resume_compare`] with the coordinator's `--checkpoint-interval-s`.
async fn kill_resume_compare_with(
    spec: JobSpec,
    kill_at: u32,
    checkpoint_interval_s: f64,
) -> pb::JobResult {
    let mut s = Setup::start_with(2, checkpoint_interval_s).await;
    let mut c = s.client().await;
    let (clean, _) = run_job(&mut c, &spec, |_| {}).await;
    assert_eq!(
        clean.state,
        pb::JobState::Succeeded as i32,
        "{}",
        clean.message
    );
    assert_eq!(clean.restarts, 0);
    let id = submit(&mut c, &spec).await;
    let seen = watch_until(&mut c, &id, |e| e.generation >= kill_at).await;
    let last = seen.last().expect("events");
    assert!(
        last.state != pb::JobState::Succeeded as i32,
        "the job finished before the kill: make it longer"
    );
    // The event above only says the job was running when it was sent. So that the job cannot
    // finish between the check and the kill, the workers are paused (SIGSTOP) first; the
    // job's state is then asked for, the coordinator killed, and the workers resumed.
    signal_all(&s.workers, "-STOP");
    let summary = c
        .get_job(pb::JobId { job_id: id.clone() })
        .await
        .expect("get job")
        .into_inner()
        .summary
        .expect("summary");
    // The generation reached at the kill: the job may have gone past `kill_at` between the
    // event and the pause (the stream lags on a loaded machine).
    let (state, gen_at_kill) = (summary.state, summary.generation);
    s.coordinator.kill();
    signal_all(&s.workers, "-CONT");
    assert!(
        !is_terminal(pb::JobState::try_from(state).unwrap_or_default()),
        "the job ended (state {state}) before the kill: make it longer"
    );
    s.kill_and_restart().await;
    let mut c = s.client().await;
    // The finished job still serves its result.
    let again = result(&mut c, &clean.job_id).await;
    assert_same_run(&again, &clean);
    // The interrupted job resumes under its id and ends like the clean run.
    let events = watch_until(&mut c, &id, |_| false).await;
    let resumed = result(&mut c, &id).await;
    assert_same_run(&resumed, &clean);
    assert_eq!(resumed.restarts, 1, "{}", resumed.message);
    // Checkpoints are written in the background and skipped while one is in flight, so the
    // last one written may be a few generations before the kill, never after it.
    assert!(
        resumed.resumed_from_generation <= gen_at_kill + 1,
        "resumed from {}, killed at generation {gen_at_kill}",
        resumed.resumed_from_generation
    );
    eprintln!(
        "killed after generation {kill_at}, resumed from the checkpoint of generation {}: {}",
        resumed.resumed_from_generation, resumed.message
    );
    assert!(
        events.iter().any(|e| e
            .message
            .contains("resumed from the checkpoint of generation")),
        "no resume event"
    );
    resumed
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_coordinator_resumes_sync_ring_bit_for_bit() {
    let r = kill_resume_compare(ring3(80), 30).await;
    assert_ring3_shrink(&r);
}

/// A seed above 2^63 - 1 (valid uint64 on the wire, beyond TOML's integers): the job's spec
/// files are written (the seed as a decimal string in spec.toml), so after a kill -9 the job is
/// still there and resumes bit for bit (issue #27: it used to vanish, NOT_FOUND after the
/// restart, its checkpoint orphaned).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn seed_above_2_pow_63_survives_a_killed_coordinator() {
    let mut spec = ring3(80);
    spec.seed = (1u64 << 63) + 1;
    let r = kill_resume_compare(spec, 30).await;
    assert_ring3_shrink(&r);
}

/// `client_job_id` deduplicates across a restart (issue #27 item 7: it was kept in memory
/// only, so a resubmission after a restart created a duplicate job). A job submitted with a
/// key, the coordinator killed (-9) mid-job and restarted: the same key and spec give the same
/// job id (one job listed), which resumes and finishes; the same key with another spec gets
/// ALREADY_EXISTS naming the job.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn client_job_id_deduplicates_across_a_restart() {
    let mut s = Setup::start(1).await;
    let mut c = s.client().await;
    let spec = ring3(80);
    let req = |spec: &JobSpec| pb::SubmitJobRequest {
        spec: Some(pb::JobSpec::from(spec)),
        client_job_id: "nightly-7".into(),
    };
    let id = c
        .submit_job(req(&spec))
        .await
        .expect("submit")
        .into_inner()
        .job_id;
    watch_until(&mut c, &id, |e| e.generation >= 5).await;
    s.kill_and_restart().await;
    let mut c = s.client().await;
    let again = c
        .submit_job(req(&spec))
        .await
        .expect("resubmit")
        .into_inner()
        .job_id;
    assert_eq!(
        again, id,
        "the same key and spec after a restart: the same job"
    );
    let jobs = c
        .list_jobs(pb::ListJobsRequest {})
        .await
        .expect("list")
        .into_inner()
        .jobs;
    assert_eq!(jobs.len(), 1, "{jobs:?}");
    let other = ring3(81);
    let st = c.submit_job(req(&other)).await.expect_err("another spec");
    assert_eq!(st.code(), tonic::Code::AlreadyExists, "{st:?}");
    assert!(st.message().contains(&id), "{st:?}");
    watch_until(&mut c, &id, |_| false).await;
    let r = result(&mut c, &id).await;
    assert_eq!(r.state, pb::JobState::Succeeded as i32, "{}", r.message);
}

/// With the default checkpoint interval (1 s) a fast job checkpoints only some boundaries (the
/// final message counts those within the interval); killed mid-run, it resumes from the last
/// checkpoint written, redoes the generations since, and still ends bit for bit like the
/// uninterrupted run.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn checkpoint_interval_spaces_checkpoints_and_resume_stays_bit_identical() {
    let r = kill_resume_compare_with(ring3(120), 80, 1.0).await;
    assert_ring3_shrink(&r);
    let within = r
        .message
        .split("checkpoints (")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse::<u64>().ok())
        .unwrap_or_else(|| panic!("no checkpoint count in {:?}", r.message));
    assert!(
        within > 0 && r.message.contains("within 1 s of the last one"),
        "every boundary was checkpointed: {}",
        r.message
    );
}

/// Killed after the shrink (generation 40): the record comes back from the checkpoint.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_after_the_shrink_resumes_with_its_record() {
    let r = kill_resume_compare(ring3(90), 60).await;
    assert_ring3_shrink(&r);
    assert!(
        r.resumed_from_generation > 40,
        "resumed from {}",
        r.resumed_from_generation
    );
}

/// A short ascent job (thesis standard problem, acceleration phase) killed after generation 2.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_coordinator_resumes_ascent_job_bit_for_bit() {
    let spec = job(r#"
        name = "e2e-restart-ascent"
        seed = 3176319168
        [problem.ascent]
        phase = "acceleration"
        parameter_set = "alpha-phi"
        nodes = 4
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 16
        [[archipelago.islands]]
        algorithm = "moead"
        population = 21
        [archipelago]
        topology = "ring"
        migration = { interval = 2, migrants = 2 }
        [[stages]]
        start_generation = 0
        objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf"]
        [stop]
        generations = 12
        "#);
    kill_resume_compare(spec, 4).await;
}

/// A checkpoint whose format version was changed is refused: the job is FAILED with a message
/// naming the checkpoint and both versions; the coordinator keeps serving.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn checkpoint_of_another_format_version_is_refused() {
    let mut s = Setup::start(1).await;
    let mut c = s.client().await;
    let spec = ring3(200);
    let id = submit(&mut c, &spec).await;
    watch_until(&mut c, &id, |e| e.generation >= 5).await;
    let path = s.run_dir.join(&id).join("checkpoint.json");
    // Checkpoints are written in the background: wait (bounded) for the first one.
    let t0 = Instant::now();
    while !path.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no checkpoint written"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let addr = s.coordinator.addr.clone();
    s.coordinator.kill();
    let text = std::fs::read_to_string(&path).expect("checkpoint written");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("checkpoint is JSON");
    let version = v["format_version"].as_u64().expect("format_version");
    v["format_version"] = serde_json::json!(version + 1);
    std::fs::write(&path, serde_json::to_vec(&v).expect("json")).expect("rewrite");
    s.coordinator = spawn_coordinator(&addr, &s.run_dir, &s.workers, s.checkpoint_interval_s);
    let mut c = s.client().await;
    let r = result(&mut c, &id).await;
    assert_eq!(r.state, pb::JobState::Failed as i32, "{}", r.message);
    let want = format!(
        "format version {} is not this coordinator's version {version}",
        version + 1
    );
    assert!(r.message.contains(&want), "{}", r.message);
    assert!(r.message.contains("checkpoint.json"), "{}", r.message);
    let summary = c
        .get_job(pb::JobId { job_id: id.clone() })
        .await
        .expect("get job")
        .into_inner()
        .summary
        .expect("summary");
    assert_eq!(summary.state, pb::JobState::Failed as i32);
    assert!(summary.message.contains(&want), "{}", summary.message);
    // The refused checkpoint is left in place, unread.
    assert!(path.exists());
    s.wait_for_workers().await;
    let (other, _) = run_job(&mut c, &ring3(3), |_| {}).await;
    assert_eq!(
        other.state,
        pb::JobState::Succeeded as i32,
        "{}",
        other.message
    );
}

/// Disk full mid-job (events.jsonl a symlink to /dev/full: ENOSPC), then the run directory
/// replaced by a regular file (ENOTDIR: checkpoint and result cannot be written; tests run as
/// root, so chmod would not stop the writes): the job completes with the same result as a clean
/// run, the events, the summary and the result message report the failures, and the coordinator
/// serves another job.
///
/// Needs /dev/full: ignored (visibly) off Linux, and fails on a Linux system without it rather
/// than passing without testing anything.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(not(target_os = "linux"), ignore = "needs /dev/full (Linux)")]
async fn disk_full_mid_job_is_reported_and_the_coordinator_keeps_serving() {
    assert!(
        Path::new("/dev/full").exists(),
        "this test needs /dev/full (ENOSPC on every write); it is missing"
    );
    let s = Setup::start(1).await;
    let mut c = s.client().await;
    let spec = ring3(150);
    let (clean, _) = run_job(&mut c, &spec, |_| {}).await;
    let id = submit(&mut c, &spec).await;
    let dir = s.run_dir.join(&id);
    let mut stage = 0;
    let events = watch_until(&mut c, &id, |e| {
        if stage == 0 && e.generation >= 3 {
            let ev = dir.join("events.jsonl");
            std::fs::remove_file(&ev).expect("rm events.jsonl");
            std::os::unix::fs::symlink("/dev/full", &ev).expect("symlink to /dev/full");
            stage = 1;
        } else if stage == 1 && e.message.contains("run directory write failed") {
            let moved = dir.with_extension("moved");
            std::fs::rename(&dir, &moved).expect("move run dir");
            std::fs::write(&dir, b"not a directory").expect("file in its place");
            stage = 2;
        }
        false
    })
    .await;
    assert_eq!(stage, 2, "the job ended before the faults were injected");
    let full = events
        .iter()
        .find(|e| e.message.contains("events.jsonl"))
        .expect("an event reports the events.jsonl failure");
    assert!(
        full.message.contains("No space left on device"),
        "{}",
        full.message
    );
    assert!(
        events.iter().any(|e| e.message.contains("(checkpoint in")),
        "no event reports the checkpoint failure"
    );
    let r = result(&mut c, &id).await;
    assert_same_run(&r, &clean);
    assert!(r.message.contains("write failures"), "{}", r.message);
    assert!(r.message.contains("served from memory"), "{}", r.message);
    let summary = c
        .get_job(pb::JobId { job_id: id.clone() })
        .await
        .expect("get job")
        .into_inner()
        .summary
        .expect("summary");
    assert!(
        summary.message.contains("run directory write failed")
            || summary.message.contains("write failures"),
        "{}",
        summary.message
    );
    // The coordinator keeps serving: another job runs in a fresh directory.
    let (other, _) = run_job(&mut c, &ring3(3), |_| {}).await;
    assert_eq!(
        other.state,
        pb::JobState::Succeeded as i32,
        "{}",
        other.message
    );
    assert!(
        !other.message.contains("write failures"),
        "{}",
        other.message
    );
    let _ = std::fs::remove_file(&dir);
    let _ = std::fs::remove_dir_all(dir.with_extension("moved"));
}
