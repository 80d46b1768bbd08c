//! `ascent-load`: load benchmarks against a running coordinator (issue 7, "Faults" item 6).
//! Prints figures; asserts nothing about time (deploy/load/load.sh starts the processes and
//! runs both scenarios).
//!
//! ```text
//! ascent-load fairness --coordinator URL [--jobs 20] [--pid COORDINATOR_PID]
//! ascent-load watchers --coordinator URL [--clients 1000] [--poll-interval-s 1]
//!                      [--window-s 20] [--connections 0] [--problem ascent|zdt1]
//!                      [--pid COORDINATOR_PID]
//! ```
//!
//! `fairness`: submits `--jobs` small ZDT1 NSGA-II jobs (populations 24-40, 50-100
//! generations) at once, follows each with WatchJob and prints per-job wall time, generations/s,
//! evaluations/s, time to the first generation and the longest gap between two of the job's
//! progress events, then the spread across jobs and the coordinator's peak RSS (VmHWM).
//!
//! `watchers`: submits one long evaluation job, measures its evaluations/s over `--window-s`
//! from the evaluation counter (GetJob, 4 Hz, one client), then starts `--clients` clients
//! (half GetJob pollers, one request per `--poll-interval-s` each, half WatchJob streams
//! reading every event), measures again, stops the clients and measures a third time. Prints
//! the rates and the ratio of the loaded rate to the mean of the two unloaded ones. Each client
//! has its own connection unless `--connections K` multiplexes them over K connections.

use ascent_proto::pb;
use ascent_proto::pb::coordinator_client::CoordinatorClient;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tonic::transport::{Channel, Endpoint};

type Client = CoordinatorClient<Channel>;

struct Opts {
    scenario: String,
    url: String,
    jobs: usize,
    clients: usize,
    poll_interval_s: f64,
    window_s: f64,
    connections: usize,
    problem: String,
    pid: Option<u32>,
}

fn usage() -> ! {
    eprintln!(
        "usage: ascent-load fairness|watchers --coordinator URL [--jobs N] [--clients N] \
         [--poll-interval-s S] [--window-s S] [--connections K] [--problem ascent|zdt1] [--pid PID]"
    );
    std::process::exit(2)
}

fn parse() -> Opts {
    let mut a = std::env::args().skip(1);
    let scenario = a.next().unwrap_or_else(|| usage());
    let mut o = Opts {
        scenario,
        url: "http://127.0.0.1:50051".into(),
        jobs: 20,
        clients: 1000,
        poll_interval_s: 1.0,
        window_s: 20.0,
        connections: 0,
        problem: "ascent".into(),
        pid: None,
    };
    while let Some(k) = a.next() {
        let v = a.next().unwrap_or_else(|| usage());
        let num = |v: &str| -> f64 { v.parse().unwrap_or_else(|_| usage()) };
        match k.as_str() {
            "--coordinator" => o.url = v,
            "--jobs" => o.jobs = num(&v) as usize,
            "--clients" => o.clients = num(&v) as usize,
            "--poll-interval-s" => o.poll_interval_s = num(&v),
            "--window-s" => o.window_s = num(&v),
            "--connections" => o.connections = num(&v) as usize,
            "--problem" => o.problem = v,
            "--pid" => o.pid = Some(num(&v) as u32),
            _ => usage(),
        }
    }
    o
}

fn endpoint(url: &str) -> Endpoint {
    Endpoint::from_shared(url.to_string())
        .unwrap_or_else(|e| {
            eprintln!("bad URL {url}: {e}");
            std::process::exit(2)
        })
        .tcp_nodelay(true)
        .connect_timeout(Duration::from_secs(10))
}

async fn connect(url: &str) -> Result<Client, tonic::transport::Error> {
    let ch = endpoint(url).connect().await?;
    Ok(CoordinatorClient::new(ch)
        .max_decoding_message_size(ascent_proto::MAX_MESSAGE_BYTES)
        .max_encoding_message_size(ascent_proto::MAX_MESSAGE_BYTES))
}

/// `VmHWM` and `VmRSS` of a process (kB), from /proc/<pid>/status.
fn rss_kb(pid: u32) -> Option<(u64, u64)> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| -> Option<u64> {
        s.lines()
            .find(|l| l.starts_with(name))?
            .split_whitespace()
            .nth(1)?
            .parse()
            .ok()
    };
    Some((field("VmHWM:")?, field("VmRSS:")?))
}

fn print_rss(label: &str, pid: Option<u32>) {
    if let Some(pid) = pid {
        match rss_kb(pid) {
            Some((hwm, rss)) => println!(
                "coordinator memory {label}: VmHWM {:.1} MiB, VmRSS {:.1} MiB",
                hwm as f64 / 1024.0,
                rss as f64 / 1024.0
            ),
            None => println!("coordinator memory {label}: /proc/{pid}/status unreadable"),
        }
    }
}

fn zdt1_job(i: usize) -> pb::JobSpec {
    let pop = 24 + 4 * (i % 5);
    let gens = 50 + 10 * (i % 6);
    let spec = ascent_coordinator::spec::from_toml(&format!(
        r#"
        name = "load-{i:02}"
        seed = {seed}
        reference_point = [11.0, 11.0]
        [problem.benchmark]
        name = "zdt1"
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = {pop}
        [stop]
        generations = {gens}
        "#,
        seed = 1000 + i
    ))
    .expect("built-in job spec");
    pb::JobSpec::from(&spec)
}

fn long_job(problem: &str) -> pb::JobSpec {
    let text = match problem {
        "zdt1" => r#"
            name = "load-watched-zdt1"
            seed = 5
            reference_point = [11.0, 11.0]
            [problem.benchmark]
            name = "zdt1"
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 64
            [stop]
            generations = 1000000
            "#
        .to_string(),
        _ => r#"
            name = "load-watched-ascent"
            seed = 5
            [problem.ascent]
            phase = "acceleration"
            parameter_set = "alpha-phi"
            nodes = 8
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 32
            [stop]
            generations = 100000
            "#
        .to_string(),
    };
    let spec = ascent_coordinator::spec::from_toml(&text).expect("built-in job spec");
    pb::JobSpec::from(&spec)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        return f64::NAN;
    }
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct JobRun {
    name: String,
    population: u64,
    generations: u32,
    evaluations: u64,
    state: i32,
    first_gen_s: f64,
    wall_s: f64,
    max_gap_s: f64,
}

async fn fairness(o: &Opts) -> Result<(), String> {
    let mut c = connect(&o.url).await.map_err(|e| e.to_string())?;
    print_rss("before the jobs", o.pid);
    let specs: Vec<pb::JobSpec> = (0..o.jobs).map(zdt1_job).collect();
    let t0 = Instant::now();
    // Submit all at once (one task per job, each with its own connection).
    let mut set = tokio::task::JoinSet::new();
    for (i, spec) in specs.iter().cloned().enumerate() {
        let url = o.url.clone();
        set.spawn(async move {
            let mut c = connect(&url).await.map_err(|e| e.to_string())?;
            let name = spec.name.clone();
            let population = spec
                .archipelago
                .as_ref()
                .map_or(0, |a| a.islands[0].population);
            let id = c
                .submit_job(pb::SubmitJobRequest {
                    spec: Some(spec),
                    client_job_id: format!("load-fairness-{i}-{}", std::process::id()),
                })
                .await
                .map_err(|e| format!("submit {name}: {e}"))?
                .into_inner()
                .job_id;
            let mut stream = c
                .watch_job(pb::JobId { job_id: id.clone() })
                .await
                .map_err(|e| format!("watch {name}: {e}"))?
                .into_inner();
            let mut first_gen_s = f64::NAN;
            let mut last_t = t0.elapsed().as_secs_f64();
            let mut max_gap_s: f64 = 0.0;
            let mut last = None;
            while let Some(ev) = stream.message().await.map_err(|e| e.to_string())? {
                let t = t0.elapsed().as_secs_f64();
                if ev.generation >= 1 && first_gen_s.is_nan() {
                    first_gen_s = t;
                }
                max_gap_s = max_gap_s.max(t - last_t);
                last_t = t;
                last = Some(ev);
            }
            let wall_s = t0.elapsed().as_secs_f64();
            let last = last.ok_or_else(|| format!("{name}: no event"))?;
            Ok::<JobRun, String>(JobRun {
                name,
                population,
                generations: last.generation,
                evaluations: last.evaluations,
                state: last.state,
                first_gen_s,
                wall_s,
                max_gap_s,
            })
        });
    }
    let mut runs = Vec::new();
    while let Some(r) = set.join_next().await {
        runs.push(r.map_err(|e| e.to_string())??);
    }
    let total_s = t0.elapsed().as_secs_f64();
    runs.sort_by(|a, b| a.name.cmp(&b.name));
    println!(
        "\n{:<8} {:>4} {:>5} {:>7} {:>10} {:>8} {:>9} {:>8} {:>9} {:>8}",
        "job",
        "pop",
        "gens",
        "evals",
        "state",
        "wall_s",
        "first_g_s",
        "gen/s",
        "evals/s",
        "max_gap"
    );
    let mut walls = Vec::new();
    let mut gps = Vec::new();
    let mut eps = Vec::new();
    let mut gaps = Vec::new();
    let mut ok = 0;
    for r in &runs {
        let state = pb::JobState::try_from(r.state)
            .map(|s| {
                s.as_str_name()
                    .trim_start_matches("JOB_STATE_")
                    .to_lowercase()
            })
            .unwrap_or_else(|_| r.state.to_string());
        if r.state == pb::JobState::Succeeded as i32 {
            ok += 1;
        }
        let g = f64::from(r.generations) / r.wall_s;
        let e = r.evaluations as f64 / r.wall_s;
        walls.push(r.wall_s);
        gps.push(g);
        eps.push(e);
        gaps.push(r.max_gap_s);
        println!(
            "{:<8} {:>4} {:>5} {:>7} {:>10} {:>8.2} {:>9.2} {:>8.2} {:>9.1} {:>8.2}",
            r.name,
            r.population,
            r.generations,
            r.evaluations,
            state,
            r.wall_s,
            r.first_gen_s,
            g,
            e,
            r.max_gap_s
        );
    }
    let minmax = |v: &[f64]| {
        (
            v.iter().cloned().fold(f64::INFINITY, f64::min),
            v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (wmin, wmax) = minmax(&walls);
    let (gmin, gmax) = minmax(&gps);
    let (emin, emax) = minmax(&eps);
    let (_, gapmax) = minmax(&gaps);
    let total_evals: u64 = runs.iter().map(|r| r.evaluations).sum();
    println!(
        "\nfairness: {ok}/{} jobs succeeded in {total_s:.2} s",
        runs.len()
    );
    println!(
        "  completion time: min {wmin:.2} s, median {:.2} s, max {wmax:.2} s (max/min {:.2})",
        median(&mut walls.clone()),
        wmax / wmin
    );
    println!(
        "  generations/s per job: min {gmin:.2}, median {:.2}, max {gmax:.2} (max/min {:.2})",
        median(&mut gps.clone()),
        gmax / gmin
    );
    println!(
        "  evaluations/s per job: min {emin:.1}, median {:.1}, max {emax:.1} (max/min {:.2}); all jobs {:.1}",
        median(&mut eps.clone()),
        emax / emin,
        total_evals as f64 / total_s
    );
    println!(
        "  longest gap between two progress events of one job: {gapmax:.2} s (of {total_s:.2} s)"
    );
    print_rss("after the jobs", o.pid);
    if let Some(pid) = o.pid {
        if let Some((hwm, _)) = rss_kb(pid) {
            println!(
                "coordinator peak RSS (VmHWM): {:.1} MiB",
                hwm as f64 / 1024.0
            );
        }
    }
    // Leave the coordinator as found: nothing to cancel, every job is terminal.
    let _ = c.list_jobs(pb::ListJobsRequest {}).await;
    Ok(())
}

/// Samples the job's evaluation counter at 4 Hz for `window_s`; returns evaluations/s between
/// the first and the last sample that saw a change of generation.
async fn eval_rate(c: &mut Client, id: &str, window_s: f64) -> Result<f64, String> {
    let sample = |c: &mut Client| {
        let mut c = c.clone();
        let id = id.to_string();
        async move {
            let s = c
                .get_job(pb::JobId { job_id: id })
                .await
                .map_err(|e| e.to_string())?
                .into_inner()
                .summary
                .ok_or("no summary")?;
            if ascent_coordinator::jobs::is_terminal(
                pb::JobState::try_from(s.state).unwrap_or_default(),
            ) {
                return Err(format!("the watched job ended early: {}", s.message));
            }
            Ok::<(Instant, u64), String>((Instant::now(), s.evaluations))
        }
    };
    let t_end = Instant::now() + Duration::from_secs_f64(window_s);
    let (_, e0) = sample(c).await?;
    // Align to a change of the counter (it moves in whole generations).
    let (t_first, e_first) = loop {
        let (t, e) = sample(c).await?;
        if e != e0 {
            break (t, e);
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let (mut t_last, mut e_last) = (t_first, e_first);
    // Until the window is over and the counter moved at least once more (a generation may
    // take longer than a short window on a loaded machine); at most 10 windows.
    let t_give_up = Instant::now() + Duration::from_secs_f64(10.0 * window_s);
    while (Instant::now() < t_end || e_last == e_first) && Instant::now() < t_give_up {
        tokio::time::sleep(Duration::from_millis(250)).await;
        let (t, e) = sample(c).await?;
        if e != e_last {
            t_last = t;
            e_last = e;
        }
    }
    let dt = (t_last - t_first).as_secs_f64();
    if dt <= 0.0 {
        return Err("no progress in the window".into());
    }
    Ok((e_last - e_first) as f64 / dt)
}

struct Load {
    stop: Arc<AtomicBool>,
    handles: Vec<tokio::task::JoinHandle<()>>,
    polls: Arc<AtomicU64>,
    events: Arc<AtomicU64>,
    errors: Arc<AtomicU64>,
    first_error: Arc<std::sync::Mutex<Option<String>>>,
    watching: Arc<AtomicU64>,
}

async fn start_load(o: &Opts, id: &str) -> Result<Load, String> {
    let stop = Arc::new(AtomicBool::new(false));
    let polls = Arc::new(AtomicU64::new(0));
    let events = Arc::new(AtomicU64::new(0));
    let errors = Arc::new(AtomicU64::new(0));
    let watching = Arc::new(AtomicU64::new(0));
    let first_error = Arc::new(std::sync::Mutex::new(None));
    // Connections: one per client, or `connections` shared ones.
    let mut shared: HashMap<usize, Client> = HashMap::new();
    for k in 0..o.connections {
        shared.insert(k, connect(&o.url).await.map_err(|e| e.to_string())?);
    }
    let mut handles = Vec::with_capacity(o.clients);
    for i in 0..o.clients {
        let client = if o.connections > 0 {
            shared[&(i % o.connections)].clone()
        } else {
            // Connect here (sequentially), so that every client is connected when the
            // measurement starts; a failed connection counts as an error.
            match connect(&o.url).await {
                Ok(c) => c,
                Err(e) => {
                    errors.fetch_add(1, Ordering::Relaxed);
                    first_error
                        .lock()
                        .map(|mut g| g.get_or_insert(format!("connect: {e}")).clone())
                        .ok();
                    continue;
                }
            }
        };
        let (stop, polls, events, errors, first_error, watching) = (
            stop.clone(),
            polls.clone(),
            events.clone(),
            errors.clone(),
            first_error.clone(),
            watching.clone(),
        );
        let id = id.to_string();
        let interval = Duration::from_secs_f64(o.poll_interval_s);
        let note = move |e: String| {
            errors.fetch_add(1, Ordering::Relaxed);
            if let Ok(mut g) = first_error.lock() {
                g.get_or_insert(e);
            }
        };
        let watcher = i % 2 == 1;
        handles.push(tokio::spawn(async move {
            let mut c = client;
            if watcher {
                let mut stream = match c.watch_job(pb::JobId { job_id: id }).await {
                    Ok(s) => s.into_inner(),
                    Err(e) => return note(format!("watch: {e}")),
                };
                watching.fetch_add(1, Ordering::Relaxed);
                while !stop.load(Ordering::Relaxed) {
                    match stream.message().await {
                        Ok(Some(_)) => {
                            events.fetch_add(1, Ordering::Relaxed);
                        }
                        Ok(None) => break,
                        Err(e) => return note(format!("watch stream: {e}")),
                    }
                }
                watching.fetch_sub(1, Ordering::Relaxed);
            } else {
                // Spread the first polls over one interval.
                let offset = interval.mul_f64((i as f64 * 0.618_033_988_7) % 1.0);
                tokio::time::sleep(offset).await;
                let mut tick = tokio::time::interval(interval);
                tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
                while !stop.load(Ordering::Relaxed) {
                    tick.tick().await;
                    match c.get_job(pb::JobId { job_id: id.clone() }).await {
                        Ok(_) => {
                            polls.fetch_add(1, Ordering::Relaxed);
                        }
                        Err(e) => note(format!("get_job: {e}")),
                    }
                }
            }
        }));
    }
    Ok(Load {
        stop,
        handles,
        polls,
        events,
        errors,
        first_error,
        watching,
    })
}

async fn watchers(o: &Opts) -> Result<(), String> {
    let mut c = connect(&o.url).await.map_err(|e| e.to_string())?;
    let id = c
        .submit_job(pb::SubmitJobRequest {
            spec: Some(long_job(&o.problem)),
            client_job_id: String::new(),
        })
        .await
        .map_err(|e| format!("submit: {e}"))?
        .into_inner()
        .job_id;
    println!(
        "watchers: job {id} ({} problem), {} clients ({} GetJob pollers every {} s, {} WatchJob streams), {}",
        o.problem,
        o.clients,
        o.clients.div_ceil(2),
        o.poll_interval_s,
        o.clients / 2,
        if o.connections == 0 {
            "one connection per client".to_string()
        } else {
            format!("over {} shared connections", o.connections)
        }
    );
    // Warm-up: the first generations include the initial population and connection set-up.
    let _ = eval_rate(&mut c, &id, 3.0).await?;
    let before = eval_rate(&mut c, &id, o.window_s).await?;
    println!("  evaluations/s without clients: {before:.1}");
    print_rss("without clients", o.pid);
    let t_start = Instant::now();
    let load = start_load(o, &id).await?;
    println!(
        "  {} clients started in {:.2} s ({} watching)",
        load.handles.len(),
        t_start.elapsed().as_secs_f64(),
        load.watching.load(Ordering::Relaxed)
    );
    tokio::time::sleep(Duration::from_secs(2)).await;
    let p0 = load.polls.load(Ordering::Relaxed);
    let e0 = load.events.load(Ordering::Relaxed);
    let t0 = Instant::now();
    let with = eval_rate(&mut c, &id, o.window_s).await?;
    let dt = t0.elapsed().as_secs_f64();
    let polls = (load.polls.load(Ordering::Relaxed) - p0) as f64 / dt;
    let evs = (load.events.load(Ordering::Relaxed) - e0) as f64 / dt;
    let watching = load.watching.load(Ordering::Relaxed);
    println!(
        "  evaluations/s with clients: {with:.1} (GetJob {polls:.0}/s answered, {evs:.0} events/s delivered, {watching} streams open, {} errors)",
        load.errors.load(Ordering::Relaxed)
    );
    if let Ok(g) = load.first_error.lock() {
        if let Some(e) = g.as_ref() {
            println!("  first client error: {e}");
        }
    }
    print_rss("with clients", o.pid);
    load.stop.store(true, Ordering::Relaxed);
    for h in &load.handles {
        h.abort();
    }
    drop(load);
    tokio::time::sleep(Duration::from_secs(2)).await;
    let after = eval_rate(&mut c, &id, o.window_s).await?;
    println!("  evaluations/s after the clients left: {after:.1}");
    let base = 0.5 * (before + after);
    let ratio = with / base;
    println!(
        "  ratio with/without clients: {ratio:.3} ({:+.1} %; issue 7 asks for a slowdown of at most 10 %)",
        (ratio - 1.0) * 100.0
    );
    let _ = c.cancel_job(pb::JobId { job_id: id }).await;
    Ok(())
}

#[tokio::main]
async fn main() {
    let o = parse();
    let r = match o.scenario.as_str() {
        "fairness" => fairness(&o).await,
        "watchers" => watchers(&o).await,
        _ => usage(),
    };
    if let Err(e) = r {
        eprintln!("ascent-load {}: {e}", o.scenario);
        std::process::exit(1);
    }
}
