//! The pages of `ascent dashboard` ([`crate::dashboard`]), rendered from what the coordinator
//! returned: pure functions of their arguments (no I/O), every text from a job (names,
//! messages, ids, algorithm names) escaped with [`esc`]. Figures are inline SVG drawn by the
//! `ascent-plots` crate through the same code that writes `ascent result --plots` files
//! ([`crate::figures`]), captured in memory with [`ascent_plots::capture_svg`].
//!
//! What a job page shows depends on what the coordinator gives: a running job has its
//! progress events (GetJob's last event, WatchJob's replay) but no individuals, so its page
//! has the hypervolume history, the islands' progress and the archipelago with the migrations
//! so far; the front, the island populations, an ascent job's best flight and its verification
//! come with the result (GetResult), once the job has ended.

use crate::figures;
use ascent_coordinator::rundir::state_name;
use ascent_plots::{CapturedSvg, Format, GraphEdge};
use ascent_proto::pb;
use std::fmt::Write as _;
use std::path::Path;

/// An HTML document.
#[derive(Debug, Clone)]
pub struct Page(pub String);

/// Everything known about one job when its page is made.
#[derive(Debug, Clone, Default)]
pub struct JobView {
    pub summary: pb::JobSummary,
    pub spec: Option<pb::JobSpec>,
    /// GetJob's latest event.
    pub last: Option<pb::ProgressEvent>,
    /// The job's events so far (running jobs; empty once the result is there).
    pub events: Vec<pb::ProgressEvent>,
    /// GetResult, once the job has ended.
    pub result: Option<pb::JobResult>,
    /// Notes shown at the top of the page (e.g. an incomplete replay).
    pub notes: Vec<String>,
}

/// HTML text with `& < > " '` escaped (safe in element text and quoted attributes).
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A URL path segment: unreserved characters kept, every other byte percent-encoded.
fn path_segment(s: &str) -> String {
    let mut out = String::new();
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

/// True for the states a job does not leave.
pub fn is_terminal(state: i32) -> bool {
    matches!(
        pb::JobState::try_from(state),
        Ok(pb::JobState::Succeeded | pb::JobState::Failed | pb::JobState::Cancelled)
    )
}

/// A number for a table: six significant digits, `-` when not finite.
fn num(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s.is_empty() || s == "-" {
            "0".into()
        } else {
            s.to_string()
        }
    } else {
        format!("{v:.5e}")
    }
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| num(*x)).collect();
    format!("[{}]", parts.join(", "))
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1300px}\
table{border-collapse:collapse;margin:.5em 0 1em}td,th{border:1px solid #ccc;padding:.25em .6em;\
text-align:left}th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums}\
figure{margin:1em 0;border:1px solid #ddd;padding:.5em}figure svg{max-width:100%;height:auto}\
#archipelago svg{max-width:720px}\
figcaption{color:#555;font-size:.9em}.note{background:#fff7d6;border:1px solid #e6d27a;\
padding:.5em}.error{background:#fde2e2;border:1px solid #e08a8a;padding:.5em}\
.state-running,.state-queued,.state-waiting-for-workers{color:#1f6fb4}.state-succeeded{color:#2c8a2c}\
.state-failed,.state-cancelled{color:#b02020}";

/// A whole document; `refresh_s` adds a reload every so many seconds.
fn document(title: &str, refresh_s: Option<u32>, body: &str) -> Page {
    let refresh = refresh_s
        .map(|s| format!("<meta http-equiv=\"refresh\" content=\"{s}\">"))
        .unwrap_or_default();
    Page(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">{refresh}\
         <title>{}</title><style>{STYLE}</style></head>\n<body>\n{body}\n</body></html>\n",
        esc(title)
    ))
}

fn state_cell(state: i32) -> String {
    let s = state_name(state);
    format!("<span class=\"state-{s}\">{s}</span>")
}

/// `/`: the coordinator's jobs; reloads while any of them has not ended.
pub fn index_page(coordinator: &str, jobs: &[pb::JobSummary], refresh_s: u32) -> Page {
    let mut b = format!(
        "<h1>Ascent jobs</h1>\n<p>Coordinator <code>{}</code>: {} job{}.</p>\n",
        esc(coordinator),
        jobs.len(),
        if jobs.len() == 1 { "" } else { "s" }
    );
    if jobs.is_empty() {
        b.push_str("<p>No jobs yet: <code>ascent submit JOB.toml</code> starts one.</p>\n");
    } else {
        b.push_str(
            "<table id=\"jobs\"><tr><th>id</th><th>name</th><th>state</th><th>generation</th>\
             <th>evaluations</th><th>hypervolume</th><th>wall time (s)</th><th>message</th></tr>\n",
        );
        for j in jobs {
            let _ = writeln!(
                b,
                "<tr><td><a href=\"/jobs/{}\">{}</a></td><td>{}</td><td>{}</td><td class=\"n\">{}</td>\
                 <td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{:.1}</td><td>{}</td></tr>",
                path_segment(&j.job_id),
                esc(&j.job_id),
                esc(&j.name),
                state_cell(j.state),
                j.generation,
                j.evaluations,
                num(j.hypervolume),
                j.wall_time_s,
                esc(&j.message)
            );
        }
        b.push_str("</table>\n");
    }
    let running = jobs.iter().any(|j| !is_terminal(j.state));
    if running {
        let _ = writeln!(
            b,
            "<p>This page reloads every {refresh_s} s while a job runs.</p>"
        );
    }
    document("Ascent jobs", running.then_some(refresh_s), &b)
}

/// A 404 page naming what was not found (`what`, e.g. "job 7f3a").
pub fn not_found_page(what: &str, coordinator: &str) -> Page {
    document(
        "Not found",
        None,
        &format!(
            "<h1>Not found</h1>\n<p class=\"error\" id=\"error\">No {} on the coordinator \
             <code>{}</code>.</p>\n<p><a href=\"/\">All jobs</a></p>",
            esc(what),
            esc(coordinator)
        ),
    )
}

/// The page shown when the coordinator cannot be reached; it retries by reloading.
pub fn unreachable_page(coordinator: &str, error: &str, refresh_s: u32) -> Page {
    document(
        "Coordinator unreachable",
        Some(refresh_s.max(5)),
        &format!(
            "<h1>Coordinator unreachable</h1>\n<p class=\"error\" id=\"error\">Cannot reach the \
             coordinator at <code>{}</code>: {}</p>\n<p>Is <code>ascent-coordinator</code> \
             running there, and are <code>--coordinator</code>, the token and the TLS options \
             right? This page tries again every {} s.</p>",
            esc(coordinator),
            esc(error),
            refresh_s.max(5)
        ),
    )
}

/// Any other error.
pub fn error_page(title: &str, message: &str) -> Page {
    document(
        title,
        None,
        &format!(
            "<h1>{}</h1>\n<p class=\"error\" id=\"error\">{}</p>\n<p><a href=\"/\">All jobs</a></p>",
            esc(title),
            esc(message)
        ),
    )
}

/// One inline figure (`id` for the element), or the error that stopped it.
fn figure(out: &mut String, id: &str, caption: &str, svg: Result<String, String>) {
    match svg {
        Ok(svg) => {
            let _ = writeln!(
                out,
                "<figure id=\"{id}\">{svg}<figcaption>{}</figcaption></figure>",
                esc(caption)
            );
        }
        Err(e) => {
            let _ = writeln!(
                out,
                "<p class=\"error\" id=\"{id}\">{}: {}</p>",
                esc(caption),
                esc(&e)
            );
        }
    }
}

/// Runs `draw` (code that writes figure files into a directory) with its figures captured as
/// SVG text; the directory is the empty path, so nothing is created.
fn captured<T>(draw: impl FnOnce(&Path) -> anyhow::Result<T>) -> Result<Vec<CapturedSvg>, String> {
    let (r, svgs) = ascent_plots::capture_svg(|| draw(Path::new("")));
    r.map(|_| svgs).map_err(|e| format!("{e:#}"))
}

/// The archipelago's edges (from the spec's topology, the way the coordinator builds them)
/// with the migrants offered and accepted along each, summed over `records`; a record along an
/// edge the topology does not have adds that edge.
pub fn archipelago_edges(
    spec: Option<&pb::JobSpec>,
    n_islands: usize,
    records: &[pb::MigrationRecord],
) -> Vec<(GraphEdge, u32)> {
    let topology: Vec<(usize, usize)> = spec
        .cloned()
        .and_then(|s| ascent_spec::JobSpec::try_from(s).ok())
        .map(|s| {
            ascent_moo::archipelago::topology_edges(
                s.archipelago.topology,
                n_islands,
                &s.archipelago.edges,
            )
            .into_iter()
            .map(|e| (e.source, e.destination))
            .collect()
        })
        .unwrap_or_default();
    let mut edges: Vec<(GraphEdge, u32)> = topology
        .into_iter()
        .map(|(source, destination)| {
            (
                GraphEdge {
                    source,
                    destination,
                    ..Default::default()
                },
                0,
            )
        })
        .collect();
    for m in records {
        let (s, d) = (m.source as usize, m.destination as usize);
        if s >= n_islands || d >= n_islands {
            continue;
        }
        let k = match edges
            .iter()
            .position(|(e, _)| e.source == s && e.destination == d)
        {
            Some(k) => k,
            None => {
                edges.push((
                    GraphEdge {
                        source: s,
                        destination: d,
                        ..Default::default()
                    },
                    0,
                ));
                edges.len() - 1
            }
        };
        let (e, n) = &mut edges[k];
        e.offered += u64::from(m.count);
        e.accepted += u64::from(m.accepted);
        *n += 1;
    }
    edges
}

/// The name of a topology ("ring-two-way").
fn topology_name(t: i32) -> String {
    pb::Topology::try_from(t)
        .map(|t| {
            t.as_str_name()
                .trim_start_matches("TOPOLOGY_")
                .to_ascii_lowercase()
                .replace('_', "-")
        })
        .unwrap_or_else(|_| format!("topology {t}"))
}

/// One island's row data.
struct IslandRow {
    algorithm: String,
    population: u64,
    progress: Option<pb::IslandProgress>,
    final_hv: Option<f64>,
}

fn island_rows(v: &JobView, n: usize) -> Vec<IslandRow> {
    let specs = v
        .spec
        .as_ref()
        .and_then(|s| s.archipelago.as_ref())
        .map(|a| a.islands.clone())
        .unwrap_or_default();
    (0..n)
        .map(|i| {
            let s = specs.get(i);
            IslandRow {
                algorithm: s
                    .and_then(|s| s.algorithm.as_ref())
                    .map(|a| a.name.clone())
                    .unwrap_or_default(),
                population: s.map(|s| s.population).unwrap_or(0),
                progress: v
                    .last
                    .as_ref()
                    .and_then(|e| e.islands.iter().find(|p| p.island as usize == i).cloned()),
                final_hv: v.result.as_ref().and_then(|r| {
                    r.populations
                        .iter()
                        .find(|p| p.island as usize == i)
                        .map(|p| p.hypervolume)
                }),
            }
        })
        .collect()
}

fn summary_section(b: &mut String, v: &JobView) {
    let s = &v.summary;
    let total = v
        .spec
        .as_ref()
        .and_then(|s| s.stop.as_ref())
        .map(|s| s.generations)
        .unwrap_or(0);
    let last = v.last.clone().unwrap_or_default();
    let (hv, reference, objectives) = match &v.result {
        Some(r) => (
            r.hypervolume,
            r.reference_point.clone(),
            r.objectives.clone(),
        ),
        None => (
            s.hypervolume,
            last.reference_point.clone(),
            last.objectives.clone(),
        ),
    };
    let _ = writeln!(
        b,
        "<table id=\"summary\">\n<tr><th>state</th><td id=\"state\">{}</td></tr>\n\
         <tr><th>generation</th><td id=\"generation\">{}</td></tr>\n\
         <tr><th>evaluations</th><td id=\"evaluations\">{}</td></tr>\n\
         <tr><th>evaluations/s</th><td>{}</td></tr>\n\
         <tr><th>wall time (s)</th><td>{:.1}</td></tr>\n\
         <tr><th>hypervolume</th><td id=\"hypervolume\">{}</td></tr>\n\
         <tr><th>reference point</th><td>{}</td></tr>\n\
         <tr><th>objectives</th><td>{}</td></tr>\n\
         <tr><th>stage</th><td>{}</td></tr>\n\
         <tr><th>feasible (union)</th><td>{}</td></tr>\n\
         <tr><th>message</th><td id=\"message\">{}</td></tr>\n</table>",
        state_cell(s.state),
        if total > 0 {
            format!("{} of {total}", s.generation)
        } else {
            s.generation.to_string()
        },
        s.evaluations,
        num(last.evaluations_per_second),
        s.wall_time_s,
        num(hv),
        nums(&reference),
        esc(&objectives.join(", ")),
        last.stage,
        last.feasible,
        esc(&s.message)
    );
    if total > 0 && !is_terminal(s.state) {
        let _ = writeln!(
            b,
            "<p><progress max=\"{total}\" value=\"{}\"></progress></p>",
            u64::from(s.generation).min(total)
        );
    }
}

fn islands_section(b: &mut String, rows: &[IslandRow], ended: bool) {
    b.push_str(
        "<h2>Islands</h2>\n<table id=\"islands\"><tr><th>island</th><th>algorithm</th>\
        <th>population</th><th>generation</th><th>hypervolume</th><th>feasible</th>\
        <th>diversity</th><th>best per objective</th></tr>\n",
    );
    for (i, r) in rows.iter().enumerate() {
        let p = r.progress.clone().unwrap_or_default();
        let hv = match (ended, r.final_hv, &r.progress) {
            (true, Some(h), _) => h,
            (_, _, Some(p)) => p.hypervolume,
            (_, Some(h), None) => h,
            _ => f64::NAN,
        };
        let _ = writeln!(
            b,
            "<tr><td class=\"n\">{i}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
            esc(&r.algorithm),
            r.population,
            p.generation,
            num(hv),
            p.feasible,
            num(p.diversity),
            nums(&p.best)
        );
    }
    b.push_str(
        "</table>\n<p>Hypervolume of each island's non-dominated set for the current \
        stage's objectives (the figure above has its history).</p>\n",
    );
}

fn archipelago_section(
    b: &mut String,
    v: &JobView,
    rows: &[IslandRow],
    records: &[pb::MigrationRecord],
) {
    let n = rows.len();
    let edges = archipelago_edges(v.spec.as_ref(), n, records);
    let arch = v.spec.as_ref().and_then(|s| s.archipelago.as_ref());
    let _ = writeln!(
        b,
        "<h2>Archipelago</h2>\n<p>{} island{}, topology {}{}; {} migration{} so far.</p>",
        n,
        if n == 1 { "" } else { "s" },
        esc(&arch
            .map(|a| topology_name(a.topology))
            .unwrap_or_else(|| "unknown".into())),
        arch.and_then(|a| a.migration.as_ref())
            .filter(|m| m.interval > 0)
            .map(|m| format!(
                ", every {} generations ({} migrants, {} / {})",
                m.interval,
                if m.fraction > 0.0 {
                    format!("{} of the population", num(m.fraction))
                } else {
                    m.migrants.to_string()
                },
                esc(&m.selection),
                esc(&m.replacement)
            ))
            .unwrap_or_default(),
        records.len(),
        if records.len() == 1 { "" } else { "s" }
    );
    let labels: Vec<String> = rows
        .iter()
        .map(|r| {
            let hv = r
                .progress
                .as_ref()
                .map(|p| p.hypervolume)
                .or(r.final_hv)
                .unwrap_or(f64::NAN);
            format!("{} ({}), hv {}", r.algorithm, r.population, num(hv))
        })
        .collect();
    let graph: Vec<GraphEdge> = edges.iter().map(|(e, _)| *e).collect();
    let title = format!("Archipelago: {}", v.summary.job_id);
    let svg = captured(|dir| {
        ascent_plots::archipelago_graph(
            &dir.join("archipelago.svg"),
            &title,
            &labels,
            &graph,
            Format::Svg,
        )
        .map_err(anyhow::Error::from)
    })
    .map(|mut s| s.pop().map(|c| c.svg).unwrap_or_default());
    figure(
        b,
        "archipelago",
        "Islands (nodes) and migration edges (arrows), labelled offered/accepted migrants.",
        svg,
    );
    if !edges.is_empty() {
        b.push_str(
            "<table id=\"edges\"><tr><th>source</th><th>destination</th>\
            <th>migrations</th><th>offered</th><th>accepted</th></tr>\n",
        );
        for (e, k) in &edges {
            let _ = writeln!(
                b,
                "<tr><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{k}</td>\
                 <td class=\"n\">{}</td><td class=\"n\">{}</td></tr>",
                e.source, e.destination, e.offered, e.accepted
            );
        }
        b.push_str("</table>\n");
    }
}

fn front_section(b: &mut String, r: &pb::JobResult) {
    let svgs = captured(|dir| figures::result_figures(dir, r, &[], Format::Svg));
    let scatter = svgs.map(|s| {
        s.into_iter()
            .find(|c| c.path.to_string_lossy().starts_with("objective-scatter"))
            .map(|c| c.svg)
    });
    let _ = writeln!(
        b,
        "<h2>Front and island populations</h2>\n<p>{} non-dominated individuals of the union \
         ({} feasible); {} islands of {} individuals in all.</p>",
        r.front.len(),
        r.front.iter().filter(|i| i.feasible).count(),
        r.populations.len(),
        r.populations
            .iter()
            .map(|p| p.individuals.len())
            .sum::<usize>()
    );
    match scatter {
        Ok(Some(svg)) => figure(
            b,
            "front",
            "Final population of each island in objective space; black rings: the union's \
             non-dominated front.",
            Ok(svg),
        ),
        Ok(None) => {
            let _ = writeln!(
                b,
                "<p class=\"note\" id=\"front\">No scatter for {} objectives (2 to {} can be \
                 drawn).</p>",
                r.objectives.len(),
                ascent_plots::MAX_OBJECTIVES
            );
        }
        Err(e) => figure(b, "front", "Objective scatter", Err(e)),
    }
}

fn ascent_section(b: &mut String, r: &pb::JobResult) {
    let best = match crate::export::best_flight(r) {
        Ok(Some(best)) => best,
        Ok(None) => return,
        Err(e) => {
            let _ = writeln!(
                b,
                "<h2>Best individual</h2>\n<p class=\"error\">{}</p>",
                esc(&format!("{e:#}"))
            );
            return;
        }
    };
    let _ = writeln!(
        b,
        "<h2>Best individual</h2>\n<p>Front index {}, island {}: f = {} (feasible {}); the {}. \
         Re-flown by the dashboard's simulator.</p>",
        best.index,
        best.individual.island,
        nums(&best.individual.f),
        best.individual.feasible,
        esc(crate::export::BEST_RULE)
    );
    for why in &best.flight.evaluation.infeasible_reasons {
        let _ = writeln!(b, "<p>not feasible: {}</p>", esc(why));
    }
    let label = format!("best of {}", r.job_id);
    match captured(|dir| {
        figures::trajectory_figures(
            dir,
            &label,
            &best.problem,
            &best.flight,
            Some(&best.individual.x),
            Format::Svg,
        )
    }) {
        Ok(svgs) => {
            for c in svgs {
                let stem = c
                    .path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let caption = match stem.as_str() {
                    "altitude-velocity" => {
                        "Altitude against velocity, with the q and Qdot limits of the US76 \
                         atmosphere."
                    }
                    "time-histories" => "Time histories of the controls and path quantities.",
                    _ => "Controls against the normalised energy E_hat, with the guidance nodes.",
                };
                figure(b, &format!("trajectory-{stem}"), caption, Ok(c.svg));
            }
        }
        Err(e) => figure(b, "trajectory", "Trajectory figures", Err(e)),
    }
}

fn verification_section(b: &mut String, r: &pb::JobResult) {
    if r.verification.is_empty() {
        return;
    }
    let _ = writeln!(
        b,
        "<h2>Verification</h2>\n<p>Fitness version {}; relative changes of {} against the \
         nominal flight.</p>\n<table id=\"verification\"><tr><th>role</th><th>f</th>\
         <th>nominal feasible</th><th>max change</th><th>robust</th><th>verdict</th></tr>",
        r.fitness_version,
        esc(&r.verification_quantities.join(", "))
    );
    for v in &r.verification {
        let f = v
            .individual
            .as_ref()
            .map(|i| nums(&i.f))
            .unwrap_or_default();
        let _ = writeln!(
            b,
            "<tr><td>{}</td><td>{f}</td><td>{}</td><td class=\"n\">{:.3} %</td><td>{}</td>\
             <td class=\"verdict\">{}</td></tr>",
            esc(&v.role),
            v.nominal_feasible,
            100.0 * v.max_change,
            v.robust,
            esc(&v.verdict)
        );
        for re in &v.reflights {
            let _ = writeln!(
                b,
                "<tr><td></td><td colspan=\"5\">{}: {} (feasible {})</td></tr>",
                esc(&re.name),
                crate::service::fmt_changes(&re.changes),
                re.feasible
            );
        }
    }
    b.push_str("</table>\n");
}

/// `/jobs/<id>`: everything the coordinator gives about one job; reloads every `refresh_s`
/// seconds until the job has ended.
pub fn job_page(coordinator: &str, v: &JobView, refresh_s: u32) -> Page {
    let id = &v.summary.job_id;
    let ended = is_terminal(v.summary.state);
    let mut b = format!(
        "<p><a href=\"/\">All jobs</a> &middot; coordinator <code>{}</code></p>\n\
         <h1>Job {} <small>{}</small></h1>\n",
        esc(coordinator),
        esc(id),
        esc(&v.summary.name)
    );
    for n in &v.notes {
        let _ = writeln!(b, "<p class=\"note\">{}</p>", esc(n));
    }
    if !ended {
        let _ = writeln!(
            b,
            "<p>The job is running: this page reloads every {refresh_s} s.</p>"
        );
    }
    summary_section(&mut b, v);

    // The islands: from the result once there, else from the spec.
    let n_islands = v
        .result
        .as_ref()
        .map(|r| r.populations.len())
        .filter(|&n| n > 0)
        .or_else(|| {
            v.spec
                .as_ref()
                .and_then(|s| s.archipelago.as_ref())
                .map(|a| a.islands.len())
        })
        .unwrap_or(0);
    let rows = island_rows(v, n_islands);

    // Hypervolume history: the result's per-generation history, else the events so far.
    let partial;
    let (r_for_history, events): (&pb::JobResult, &[pb::ProgressEvent]) = match &v.result {
        Some(r) => (r, &[]),
        None => {
            partial = pb::JobResult {
                job_id: id.clone(),
                populations: vec![pb::IslandPopulation::default(); n_islands],
                reference_point: v
                    .last
                    .as_ref()
                    .map(|e| e.reference_point.clone())
                    .unwrap_or_default(),
                ..Default::default()
            };
            (&partial, &v.events)
        }
    };
    b.push_str("<h2>Hypervolume</h2>\n");
    let svg = captured(|dir| figures::hypervolume_figure(dir, r_for_history, events, Format::Svg))
        .map(|mut s| s.pop().map(|c| c.svg).unwrap_or_default());
    figure(
        &mut b,
        "hypervolume-history",
        "Hypervolume against generation, per island and for the union; dashed lines: \
         migrations.",
        svg,
    );
    islands_section(&mut b, &rows, ended);

    let records: Vec<pb::MigrationRecord> = match &v.result {
        Some(r) => r.migrations.clone(),
        None => v
            .events
            .iter()
            .flat_map(|e| e.migrations.iter().cloned())
            .collect(),
    };
    archipelago_section(&mut b, v, &rows, &records);

    match &v.result {
        Some(r) => {
            front_section(&mut b, r);
            ascent_section(&mut b, r);
            verification_section(&mut b, r);
        }
        None => {
            b.push_str(
                "<h2>Front and island populations</h2>\n<p class=\"note\" id=\"front\">The \
                 coordinator gives the individuals (the front, each island's population, an \
                 ascent job's best flight and its verification) with the result, once the job \
                 has ended; while it runs, the islands' table above has each island's best \
                 value per objective, hypervolume and feasible count.</p>\n",
            );
        }
    }
    document(
        &format!("Ascent job {id}"),
        (!ended).then_some(refresh_s),
        &b,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(id: &str, name: &str, state: pb::JobState, message: &str) -> pb::JobSummary {
        pb::JobSummary {
            job_id: id.into(),
            name: name.into(),
            state: state as i32,
            generation: 3,
            evaluations: 120,
            hypervolume: 97.5,
            message: message.into(),
            ..Default::default()
        }
    }

    /// Names, messages and ids reach the page escaped; a running job makes the list reload.
    #[test]
    fn index_escapes_and_refreshes() {
        let jobs = [
            summary(
                "a1",
                "<script>alert(1)</script>",
                pb::JobState::Running,
                "x & \"y\"",
            ),
            summary("b/2", "ok", pb::JobState::Succeeded, ""),
        ];
        let p = index_page("http://127.0.0.1:1", &jobs, 4).0;
        assert!(!p.contains("<script>"), "{p}");
        assert!(p.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
        assert!(p.contains("x &amp; &quot;y&quot;"));
        assert!(p.contains("href=\"/jobs/b%2F2\""));
        assert!(p.contains("<meta http-equiv=\"refresh\" content=\"4\">"));
        let done = index_page("c", &jobs[1..], 4).0;
        assert!(!done.contains("http-equiv"));
    }

    #[test]
    fn error_pages_escape() {
        let p = not_found_page("job <b>x</b>", "http://c").0;
        assert!(p.contains("No job &lt;b&gt;x&lt;/b&gt; on the coordinator"));
        let p = unreachable_page("http://c", "Unavailable: <nope>", 2).0;
        assert!(p.contains("&lt;nope&gt;") && p.contains("content=\"5\""));
    }

    fn ring_spec(n: usize, topology: pb::Topology) -> pb::JobSpec {
        let toml = ascent_e2e::zdt1_toml(
            "name = \"t\"\nseed = 1",
            4,
            &vec![("nsga2", 8); n],
            "[archipelago]\ntopology = \"ring\"\n[archipelago.migration]\ninterval = 2\nmigrants = 1",
            5,
        );
        let mut s = pb::JobSpec::from(&ascent_spec::from_toml(&toml).unwrap());
        s.archipelago.as_mut().unwrap().topology = topology as i32;
        s
    }

    /// The graph has one arrow (polyline) per topology edge and the edges sum the records.
    #[test]
    fn graph_has_one_edge_per_topology_edge() {
        for (topology, n, expected) in [
            (pb::Topology::Ring, 4, 4),
            (pb::Topology::RingTwoWay, 4, 8),
            (pb::Topology::FullyConnected, 3, 6),
            (pb::Topology::Star, 5, 8),
            (pb::Topology::Unconnected, 3, 0),
        ] {
            let spec = ring_spec(n, topology);
            let rec = |s, d, c, a| pb::MigrationRecord {
                generation: 2,
                source: s,
                destination: d,
                count: c,
                accepted: a,
            };
            let records = if expected > 0 {
                vec![rec(0, 1, 2, 1), rec(0, 1, 2, 2)]
            } else {
                vec![]
            };
            let edges = archipelago_edges(Some(&spec), n, &records);
            assert_eq!(edges.len(), expected, "{topology:?}");
            if expected > 0 {
                let (e, k) = edges
                    .iter()
                    .find(|(e, _)| e.source == 0 && e.destination == 1)
                    .unwrap();
                assert_eq!((e.offered, e.accepted, *k), (4, 3, 2));
            }
            let v = JobView {
                summary: summary("j<1>", "n", pb::JobState::Running, ""),
                spec: Some(spec),
                ..Default::default()
            };
            let p = job_page("c", &v, 2).0;
            let start = p.find("<figure id=\"archipelago\">").expect("graph figure");
            let end = start + p[start..].find("</figure>").unwrap();
            assert_eq!(
                p[start..end].matches("<polyline").count(),
                expected,
                "{topology:?}"
            );
            assert!(p.contains("<figure id=\"hypervolume-history\">"));
            assert!(p.contains("Job j&lt;1&gt;"));
            assert!(p.contains("http-equiv=\"refresh\" content=\"2\""));
        }
    }
}
