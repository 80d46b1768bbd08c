//! `ascent simulate` (fly one trajectory of the winged-cone simulator, or benchmark many) and
//! `ascent atmosphere` (print the US76 standard atmosphere).

use anyhow::{anyhow, bail, Context, Result};
use ascent_shared::ascent::{phase_name, AscentConfig, AscentProblem, Flight};
use ascent_shared::env::Us76;
use ascent_shared::objectives::RawObjectives;
use ascent_shared::phase::Phase;
use ascent_shared::propagation::Sample;
use ascent_shared::Bounds;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The benchmark decision vector (standard problem, acceleration phase, alpha-phi, 8 nodes):
/// `[E_hat_2..8, alpha_2..8 (rad), phi_2..8]`. See `shared/data/bench_x.json` and the README.
pub const BENCH_X_JSON: &str = include_str!("../../shared/data/bench_x.json");

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Flight phase: take-off, acceleration, pull-up or mission.
    #[arg(long, required_unless_present = "bench")]
    pub phase: Option<String>,
    /// Fly the reference guidance of the phase (MODEL.md "Reference guidance").
    #[arg(long, conflicts_with = "x", required_unless_present_any = ["x", "bench"])]
    pub reference: bool,
    /// Decision vector file: a JSON array or whitespace/comma-separated numbers.
    #[arg(long, value_name = "FILE")]
    pub x: Option<PathBuf>,
    /// Problem configuration (TOML): an ascent problem table, or a job file with [problem.ascent].
    #[arg(long, value_name = "JOB_OR_PROBLEM.toml")]
    pub config: Option<PathBuf>,
    /// Write the time history as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write a JSON summary (final state, extrema, fuel, payload, objectives).
    #[arg(long, value_name = "FILE")]
    pub summary_json: Option<PathBuf>,
    /// Fly N trajectories and print the evaluation rate: of the standard acceleration problem
    /// from the benchmark vector; with --phase P --reference, of that phase's reference
    /// guidance; with --x FILE (and --config JOB), of that vector (--guidance-mode and
    /// --integrator apply to all).
    #[arg(long, value_name = "N", conflicts_with_all = ["csv", "summary_json", "plots"])]
    pub bench: Option<usize>,
    /// Write the trajectory figures into DIR: altitude-velocity (with the q and Qdot limits),
    /// time-histories and controls-energy (controls against E_hat, nodes marked with --x).
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// With --plots: PNG instead of SVG.
    #[arg(long, requires = "plots")]
    pub png: bool,
    /// Integration step, s (default 0.2).
    #[arg(long, value_name = "S")]
    pub dt: Option<f64>,
    /// Guidance step, s (default 0.2).
    #[arg(long = "guidance-dt", value_name = "S")]
    pub guidance_dt: Option<f64>,
    /// When the guidance is evaluated: `hold` (once per guidance step, held; the thesis's
    /// method) or `continuous` (at every integrator stage; the guidance step is not used).
    #[arg(long = "guidance-mode", value_name = "hold|continuous")]
    pub guidance_mode: Option<String>,
    /// Fly with the trim-aware alpha limiter, holding back DEG of elevon authority (the job
    /// key `trim_limiter = { reserve_deg = DEG }`): every commanded alpha is cut back to where
    /// the elevons trim it. E.g. re-fly a stored result that flew untrimmed.
    #[arg(long = "trim-limiter", value_name = "DEG")]
    pub trim_limiter: Option<f64>,
    /// Judge trim with the slew tolerance DEG (the job key `trim_slew_tolerance = {
    /// attitude_deg = DEG }`, in (0, 1]): an untrimmed interval whose residual moment turns the
    /// vehicle by at most DEG of pitch attitude is a tolerated elevon slew, not untrimmed
    /// flight (p_trim and feasible ignore it; untrimmed_time_s still shows it).
    #[arg(long = "trim-slew-tolerance", value_name = "DEG")]
    pub trim_slew_tolerance: Option<f64>,
    /// How a continuous-mode flight is integrated: `rk4` (fixed steps of --dt) or `adaptive`
    /// (Dormand-Prince 5(4) with error control and dense output; needs --guidance-mode
    /// continuous).
    #[arg(long, value_name = "rk4|adaptive")]
    pub integrator: Option<String>,
    /// Relative tolerance of the adaptive integrator (default 1e-7).
    #[arg(long, value_name = "TOL", requires = "integrator")]
    pub tolerance: Option<f64>,
    /// Largest step of the adaptive integrator, s (default 10).
    #[arg(long = "max-step", value_name = "S", requires = "integrator")]
    pub max_step: Option<f64>,
    /// Largest interval between samples of the adaptive integrator, s (default 1).
    #[arg(long = "sample-dt", value_name = "S", requires = "integrator")]
    pub sample_dt: Option<f64>,
    /// Also re-fly the trajectory at half and a quarter of the steps and under small model
    /// perturbations (density +1 %, thrust point +-1 m, start mass +0.5 %) and print the
    /// changes and the verdict (robust: every change <= 1 % and feasibility unchanged).
    #[arg(long)]
    pub verify: bool,
}

#[derive(Debug, clap::Args)]
pub struct AtmosphereArgs {
    /// Geometric altitudes, m (0 to 1,000,000).
    #[arg(required = true, value_name = "ALT_M", allow_negative_numbers = true)]
    pub altitudes: Vec<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run_atmosphere(a: AtmosphereArgs) -> Result<()> {
    let atm = Us76::new();
    let mut rows = Vec::new();
    for &h in &a.altitudes {
        if !h.is_finite() || !(0.0..=1.0e6).contains(&h) {
            bail!("altitude {h} m is outside the US76 range 0 to 1,000,000 m");
        }
        let s = atm.sample(h);
        rows.push(serde_json::json!({
            "alt_m": h,
            "temperature_k": s.temperature_k,
            "pressure_pa": s.pressure_pa,
            "density_kg_m3": s.density_kg_m3,
            "speed_of_sound_m_s": s.speed_of_sound_m_s,
        }));
    }
    let mut out = std::io::stdout().lock();
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&rows)?)?;
    } else {
        writeln!(
            out,
            "{:>12} {:>10} {:>14} {:>14} {:>10}",
            "alt [m]", "T [K]", "p [Pa]", "rho [kg/m3]", "a [m/s]"
        )?;
        for r in &rows {
            writeln!(
                out,
                "{:>12.1} {:>10.3} {:>14.6e} {:>14.6e} {:>10.3}",
                r["alt_m"].as_f64().unwrap_or(f64::NAN),
                r["temperature_k"].as_f64().unwrap_or(f64::NAN),
                r["pressure_pa"].as_f64().unwrap_or(f64::NAN),
                r["density_kg_m3"].as_f64().unwrap_or(f64::NAN),
                r["speed_of_sound_m_s"].as_f64().unwrap_or(f64::NAN),
            )?;
        }
    }
    Ok(())
}

/// Parses a decision vector: a JSON array, a JSON object with the vector under `x` (the
/// `best.json` that `ascent result --out` writes), or numbers separated by whitespace and/or
/// commas.
pub fn parse_vector(text: &str) -> Result<Vec<f64>> {
    let t = text.trim();
    if t.starts_with('{') {
        let v: serde_json::Value =
            serde_json::from_str(t).context("decision vector file is not valid JSON")?;
        let x = v.get("x").ok_or_else(|| {
            anyhow!("the JSON object has no `x` (the decision vector, as in best.json)")
        })?;
        let v: Vec<f64> = serde_json::from_value(x.clone())
            .context("`x` of the JSON object is not an array of numbers")?;
        return Ok(v);
    }
    if t.starts_with('[') {
        let v: Vec<f64> =
            serde_json::from_str(t).context("decision vector is not a JSON array of numbers")?;
        return Ok(v);
    }
    let mut v = Vec::new();
    for tok in t.split(|c: char| c.is_whitespace() || c == ',') {
        if tok.is_empty() {
            continue;
        }
        let x: f64 = tok
            .parse()
            .map_err(|_| anyhow!("`{tok}` in the decision vector is not a number"))?;
        v.push(x);
    }
    if v.is_empty() {
        bail!("decision vector is empty");
    }
    Ok(v)
}

/// Reads a problem configuration: either an ascent problem table, or a job file whose
/// `[problem.ascent]` table (phase, parameter_set, nodes, constraints) and optional
/// `[problem.bounds]` are used.
pub fn load_config(path: &Path) -> Result<(AscentConfig, Option<Bounds>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let value: toml::Value =
        toml::from_str(&text).with_context(|| format!("parsing {} as TOML", path.display()))?;
    if let Some(problem) = value.get("problem") {
        let ascent = problem.get("ascent").ok_or_else(|| {
            anyhow!(
                "{}: the job's [problem] has no [problem.ascent] table",
                path.display()
            )
        })?;
        let cfg: AscentConfig = ascent
            .clone()
            .try_into()
            .with_context(|| format!("{}: [problem.ascent]", path.display()))?;
        let bounds: Option<Bounds> = match problem.get("bounds") {
            Some(b) => Some(
                b.clone()
                    .try_into()
                    .with_context(|| format!("{}: [problem.bounds]", path.display()))?,
            ),
            None => None,
        };
        return Ok((cfg, bounds));
    }
    let cfg: AscentConfig = value
        .try_into()
        .with_context(|| format!("{}: ascent problem configuration", path.display()))?;
    Ok((cfg, None))
}

fn apply_steps(cfg: &mut AscentConfig, a: &SimulateArgs) -> Result<()> {
    if let Some(dt) = a.dt {
        if !(dt.is_finite() && dt > 0.0) {
            bail!("--dt must be a positive number of seconds, got {dt}");
        }
        cfg.propagation.integration_dt_s = dt;
    }
    if let Some(dt) = a.guidance_dt {
        if !(dt.is_finite() && dt > 0.0) {
            bail!("--guidance-dt must be a positive number of seconds, got {dt}");
        }
        cfg.propagation.guidance_dt_s = dt;
    }
    if let Some(m) = &a.guidance_mode {
        cfg.propagation.guidance_mode = ascent_shared::guidance::GuidanceMode::parse(m)
            .map_err(|e| anyhow!("--guidance-mode: {e}"))?;
    }
    if let Some(r) = a.trim_limiter {
        // Range checked with the problem ("trim_limiter.reserve_deg"); named here for the CLI.
        if !(r.is_finite() && (0.0..20.0).contains(&r)) {
            bail!("--trim-limiter must be an elevon reserve in [0, 20) deg, got {r}");
        }
        cfg.trim_limiter =
            Some(ascent_shared::guidance::closed_loop::TrimLimiter { reserve_deg: r });
    }
    if let Some(d) = a.trim_slew_tolerance {
        // Range checked with the problem ("trim_slew_tolerance.attitude_deg"); named here too.
        if !(d.is_finite() && d > 0.0 && d <= 1.0) {
            bail!("--trim-slew-tolerance must be a pitch attitude in (0, 1] deg, got {d}");
        }
        cfg.trim_slew_tolerance =
            Some(ascent_shared::ascent::TrimSlewTolerance { attitude_deg: d });
    }
    if let Some(i) = &a.integrator {
        cfg.propagation.integrator = ascent_shared::propagation::Integrator::parse(i)
            .map_err(|e| anyhow!("--integrator: {e}"))?;
    }
    for (flag, v, field) in [
        (
            "--tolerance",
            a.tolerance,
            &mut cfg.propagation.adaptive.tolerance,
        ),
        (
            "--max-step",
            a.max_step,
            &mut cfg.propagation.adaptive.max_step_s,
        ),
        (
            "--sample-dt",
            a.sample_dt,
            &mut cfg.propagation.adaptive.sample_dt_s,
        ),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                bail!("{flag} must be a positive number, got {v}");
            }
            *field = v;
        }
    }
    Ok(())
}

pub fn run_simulate(a: SimulateArgs) -> Result<()> {
    if let Some(n) = a.bench {
        return run_bench(n, &a);
    }
    let phase_arg = a
        .phase
        .as_deref()
        .ok_or_else(|| anyhow!("--phase is required"))?;
    let phase = ascent_shared::ascent::parse_phase(phase_arg)?;
    let (mut cfg, bounds) = match &a.config {
        Some(p) => {
            let (cfg, bounds) = load_config(p)?;
            let text = std::fs::read_to_string(p)?;
            let explicit = text.lines().any(|l| l.trim_start().starts_with("phase"));
            if explicit && ascent_shared::ascent::parse_phase(&cfg.phase)? != phase {
                bail!(
                    "--phase {} conflicts with phase = \"{}\" in {}",
                    phase_name(phase),
                    cfg.phase,
                    p.display()
                );
            }
            (cfg, bounds)
        }
        None => (AscentConfig::for_phase(phase), None),
    };
    cfg.phase = phase_name(phase).to_string();
    apply_steps(&mut cfg, &a)?;
    let cfg_verify = cfg.clone();
    let bounds_verify = bounds.clone();
    let mut problem = AscentProblem::new(cfg)?;
    if let Some(b) = bounds {
        problem = problem.with_bounds(b)?;
    }
    let started = Instant::now();
    let mut x_flown = None;
    let flight = if a.reference {
        problem.fly_reference()
    } else {
        let path =
            a.x.as_ref()
                .ok_or_else(|| anyhow!("give --reference or --x FILE"))?;
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading decision vector {}", path.display()))?;
        let x = parse_vector(&text).with_context(|| path.display().to_string())?;
        let f = problem.fly(&x)?;
        x_flown = Some(x);
        f
    };
    let wall_ms = started.elapsed().as_secs_f64() * 1e3;
    if let Some(p) = &a.csv {
        write_csv(p, &flight)?;
    }
    let summary = summary_json(&problem, &flight, a.reference);
    if let Some(p) = &a.summary_json {
        std::fs::write(p, serde_json::to_string_pretty(&summary)? + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
    }
    print_human(&problem, &flight, a.reference, wall_ms);
    if a.verify {
        let v = match &x_flown {
            Some(x) => ascent_shared::verification::verify(&cfg_verify, bounds_verify.as_ref(), x)?,
            None => ascent_shared::verification::verify_reference(&cfg_verify)?,
        };
        print_verification(&v);
    }
    if let Some(dir) = &a.plots {
        let fmt = if a.png {
            ascent_plots::Format::Png
        } else {
            ascent_plots::Format::Svg
        };
        let label = if a.reference {
            "reference guidance"
        } else {
            "decision vector"
        };
        let files = crate::figures::trajectory_figures(
            dir,
            label,
            &problem,
            &flight,
            x_flown.as_deref(),
            fmt,
        )?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// Fuel burnt over all legs, kg.
fn fuel_kg(flight: &Flight) -> f64 {
    let first = flight.samples().next().map(|s| s.mass_kg);
    let last = flight.samples().last().map(|s| s.mass_kg);
    match (first, last) {
        (Some(a), Some(b)) => a - b,
        _ => 0.0,
    }
}

fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

pub(crate) fn summary_json(
    problem: &AscentProblem,
    flight: &Flight,
    reference: bool,
) -> serde_json::Value {
    let ev = &flight.evaluation;
    let raw: RawObjectives = ev.raw_objectives();
    let samples: Vec<&Sample> = flight.samples().collect();
    let t0 = samples.first().map(|s| s.t_s).unwrap_or(0.0);
    let last = samples.last();
    let max_of = |f: fn(&Sample) -> f64| {
        samples
            .iter()
            .map(|s| f(s))
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let gamma_max_deg = max_of(|s| s.gamma_rad).to_degrees();
    // The untrimmed intervals, each with the pitch attitude its residual moment turns the
    // vehicle by (what the trim slew tolerance judges; reported with or without one).
    let intervals = ascent_shared::objectives::untrimmed_intervals(
        samples
            .iter()
            .map(|s| ascent_shared::ascent::track_point(s)),
    );
    let slew_tol_deg = problem.config().trim_slew_tolerance.map(|t| t.attitude_deg);
    let untrimmed_intervals: Vec<serde_json::Value> = intervals
        .iter()
        .map(|iv| {
            let deg = iv.attitude.to_degrees();
            serde_json::json!({
                "start_s": iv.start_s - t0,
                "end_s": iv.end_s - t0,
                "max_residual_moment_nm": iv.max_nm,
                "attitude_deg": deg,
                "tolerated": slew_tol_deg.is_some_and(|t| iv.attitude <= t.to_radians()),
            })
        })
        .collect();
    let alt_max = max_of(|s| s.alt_m);
    let payload_applies = matches!(problem.phase(), Phase::PullUp | Phase::Mission);
    let mut objectives = serde_json::Map::new();
    for (n, v) in raw.f_values() {
        objectives.insert(n.to_string(), finite_or_null(v));
    }
    let mut composed = serde_json::Map::new();
    for (e, v) in problem.objective_set().0.iter().zip(&ev.objectives) {
        composed.insert(e.text().to_string(), finite_or_null(*v));
    }
    let mut rawmap = serde_json::Map::new();
    for (n, v) in ascent_shared::objectives::RAW_NAMES.iter().zip(&ev.raw) {
        rawmap.insert(n.to_string(), finite_or_null(*v));
    }
    let legs: Vec<serde_json::Value> = flight
        .legs
        .iter()
        .map(|l| {
            let f = &l.trajectory.final_sample;
            serde_json::json!({
                "phase": phase_name(l.phase),
                "stop_reason": l.trajectory.stop_reason,
                "final_time_s": f.t_s,
                "final_alt_m": f.alt_m,
                "final_vel_m_s": f.vel_m_s,
                "final_gamma_deg": f.gamma_rad.to_degrees(),
                "final_mass_kg": f.mass_kg,
                "liftoff_vel_m_s": l.trajectory.liftoff_vel_m_s,
                "max_alt_m": l.trajectory.max_alt_m,
                "max_gamma_deg": l.trajectory.max_gamma_rad.to_degrees(),
                "untrimmed_time_s": l.trajectory.untrimmed_time_s,
                "max_residual_moment_nm": l.trajectory.max_residual_moment_nm,
            })
        })
        .collect();
    serde_json::json!({
        "phase": phase_name(problem.phase()),
        "guidance": if reference { "reference" } else { "decision-vector" },
        "stop_reason": ev.stop_reason,
        "feasible": ev.feasible,
        "infeasible_reasons": ev.infeasible_reasons,
        "fitness_version": ascent_shared::objectives::FITNESS_VERSION,
        "flight_time_s": last.map(|s| s.t_s - t0).unwrap_or(0.0),
        "final_alt_m": finite_or_null(raw.h_f_m),
        "final_vel_m_s": finite_or_null(raw.v_f_m_s),
        "final_gamma_deg": finite_or_null(raw.gamma_f_deg),
        "final_mass_kg": finite_or_null(raw.m_f_kg),
        "final_e_hat": finite_or_null(raw.e_hat_f),
        "fuel_kg": finite_or_null(fuel_kg(flight)),
        "max_q_pa": finite_or_null(raw.max_q_pa),
        "max_qdot_w_m2": finite_or_null(raw.max_qdot_w_m2),
        "max_axial_g": finite_or_null(raw.max_n_a_g),
        "max_gamma_deg": finite_or_null(gamma_max_deg),
        "max_alt_m": finite_or_null(alt_max),
        "untrimmed_time_s": finite_or_null(raw.t_untrimmed_s),
        "max_residual_moment_nm": finite_or_null(raw.max_m_res_nm),
        "p_trim": finite_or_null(raw.p_trim),
        "payload_kg": if payload_applies { finite_or_null(raw.payload_kg) } else { serde_json::Value::Null },
        "circularisation_dv_m_s": if payload_applies { finite_or_null(raw.dv_circ_m_s) } else { serde_json::Value::Null },
        "aero_rudder_increments": problem.config().aero.include_rudder_increments,
        "guidance_dt_s": problem.config().propagation.guidance_dt_s,
        "guidance_mode": problem.config().propagation.guidance_mode.name(),
        "trim_limiter_reserve_deg": problem.config().trim_limiter.map(|l| l.reserve_deg),
        "trim_slew_tolerance_deg": slew_tol_deg,
        "untrimmed_intervals": untrimmed_intervals,
        "integration_dt_s": problem.config().propagation.integration_dt_s,
        "objectives": objectives,
        "composed_objectives": composed,
        "raw": rawmap,
        "legs": legs,
        "events": mission_events(flight),
        "samples": samples.len(),
    })
}

/// The end-to-end mission's switches (`[mission]`): `{ t_s, event, alt_m, vel_m_s }` with
/// event `acceleration` / `pull-up` (the leg that begins) or `engine cut-off`; empty otherwise.
fn mission_events(flight: &Flight) -> Vec<serde_json::Value> {
    let samples: Vec<_> = flight.samples().collect();
    flight
        .events
        .iter()
        .map(|e| {
            let s = samples
                .iter()
                .find(|s| s.t_s >= e.t_s - 1e-9)
                .or(samples.last());
            serde_json::json!({
                "t_s": e.t_s,
                "event": mission_event_name(e.what),
                "alt_m": s.map(|s| s.alt_m),
                "vel_m_s": s.map(|s| s.vel_m_s),
            })
        })
        .collect()
}

fn mission_event_name(what: usize) -> &'static str {
    match what {
        1 => "acceleration",
        2 => "pull-up",
        usize::MAX => "engine cut-off",
        _ => "leg",
    }
}

fn print_human(problem: &AscentProblem, flight: &Flight, reference: bool, wall_ms: f64) {
    let ev = &flight.evaluation;
    let r = ev.raw_objectives();
    println!(
        "phase {} ({}), {} samples, {:.1} ms",
        phase_name(problem.phase()),
        if reference {
            "reference guidance"
        } else {
            "decision vector"
        },
        flight.samples().count(),
        wall_ms
    );
    for l in &flight.legs {
        let f = &l.trajectory.final_sample;
        println!(
            "  leg {:<12} stop {:<20} t {:>8.1} s  h {:>9.0} m  V {:>7.1} m/s  gamma {:>6.2} deg  m {:>8.0} kg",
            phase_name(l.phase),
            format!("{:?}", l.trajectory.stop_reason),
            f.t_s,
            f.alt_m,
            f.vel_m_s,
            f.gamma_rad.to_degrees(),
            f.mass_kg
        );
    }
    for e in mission_events(flight) {
        println!(
            "  {:<14} at t {:>8.1} s  h {:>9.0} m  V {:>7.1} m/s",
            e["event"].as_str().unwrap_or(""),
            e["t_s"].as_f64().unwrap_or(f64::NAN),
            e["alt_m"].as_f64().unwrap_or(f64::NAN),
            e["vel_m_s"].as_f64().unwrap_or(f64::NAN)
        );
    }
    println!(
        "  fuel {:.0} kg, max q {:.0} Pa, max Qdot {:.0} kW/m2, max n_a {:.3} g, untrimmed {:.1} s",
        fuel_kg(flight),
        r.max_q_pa,
        r.max_qdot_w_m2 / 1e3,
        r.max_n_a_g,
        r.t_untrimmed_s
    );
    if matches!(problem.phase(), Phase::PullUp | Phase::Mission) {
        println!(
            "  payload {:.0} kg (circularisation dV {:.1} m/s at {:.0} km)",
            r.payload_kg,
            r.dv_circ_m_s,
            problem.config().target.map_or(408_000.0, |t| t.alt_m) / 1e3
        );
    }
    let fs: Vec<String> = r
        .f_values()
        .iter()
        .map(|(n, v)| format!("{n}={v:.5}"))
        .collect();
    println!("  {}", fs.join(" "));
    if ev.feasible {
        println!("  feasible: true (target reached within tolerance, q, Qdot, n_a held, trimmed)");
    } else {
        println!("  feasible: false");
        for w in &ev.infeasible_reasons {
            println!("    - {w}");
        }
    }
}

/// Prints a verification table: one row per re-flight, the relative change of each quantity.
pub(crate) fn print_verification(v: &ascent_shared::verification::Verification) {
    use ascent_shared::verification::QUANTITIES;
    println!("verification (relative changes against the nominal flight):");
    let mut head = format!("  {:<16}", "re-flight");
    for (_, label, _) in QUANTITIES {
        head.push_str(&format!(" {label:>9}"));
    }
    head.push_str("  feasible");
    println!("{head}");
    for r in &v.reflights {
        let mut line = format!("  {:<16}", r.name);
        for c in &r.changes {
            line.push_str(&format!(" {:>8.3}%", 100.0 * c));
        }
        line.push_str(&format!(
            "  {}{}",
            r.flown.feasible,
            if r.feasible_unchanged {
                ""
            } else {
                " (changed)"
            }
        ));
        println!("{line}");
    }
    println!(
        "  verdict: {} (largest change {:.3} %)",
        v.verdict,
        100.0 * v.max_change
    );
}

/// Writes the time history of `flight` as CSV (one row per recorded sample).
pub(crate) fn write_csv(path: &Path, flight: &Flight) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(
        w,
        "t_s,h_m,V_m_s,gamma_deg,alpha_deg,elevon_deg,eps_T_deg,phi,T_N,D_N,L_N,q_Pa,Qdot_W_m2,n_a_g,m_kg,E_hat"
    )?;
    for s in flight.samples() {
        writeln!(
            w,
            "{:.3},{:.3},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.2},{:.2},{:.2},{:.2},{:.2},{:.5},{:.3},{:.7}",
            s.t_s,
            s.alt_m,
            s.vel_m_s,
            s.gamma_rad.to_degrees(),
            s.alpha_rad.to_degrees(),
            s.elevon_deg,
            s.eps_t_rad.to_degrees(),
            s.phi,
            s.thrust_n,
            s.drag_n,
            s.lift_n,
            s.q_pa,
            s.qdot_w_m2,
            s.n_a_g,
            s.mass_kg,
            s.e_hat
        )?;
    }
    w.flush()?;
    Ok(())
}

/// The benchmark decision vector.
pub fn bench_x() -> Result<Vec<f64>> {
    parse_vector(BENCH_X_JSON).context("shared/data/bench_x.json")
}

fn run_bench(n: usize, a: &SimulateArgs) -> Result<()> {
    if n == 0 {
        bail!("--bench needs at least 1 trajectory");
    }
    let (mut cfg, bounds) = match &a.config {
        Some(p) => load_config(p)?,
        None if a.reference => {
            let phase = a
                .phase
                .as_deref()
                .ok_or_else(|| anyhow!("--bench N --reference needs --phase P"))?;
            (
                AscentConfig::for_phase(ascent_shared::ascent::parse_phase(phase)?),
                None,
            )
        }
        None => {
            if a.x.is_none() && a.phase.as_deref().is_some_and(|p| p != "acceleration") {
                bail!("--bench without --reference or --x flies the standard acceleration-phase problem from the benchmark vector; drop --phase, use --phase acceleration, or add --reference");
            }
            (AscentConfig::default(), None)
        }
    };
    apply_steps(&mut cfg, a)?;
    let mut problem = AscentProblem::new(cfg)?;
    if let Some(b) = bounds {
        problem = problem.with_bounds(b)?;
    }
    let x = match (&a.x, a.reference) {
        (_, true) => None,
        (Some(path), false) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading decision vector {}", path.display()))?;
            Some(parse_vector(&text).with_context(|| path.display().to_string())?)
        }
        (None, false) => Some(bench_x()?),
    };
    let mut times_ms = Vec::with_capacity(n);
    let mut last = None;
    let mut steps = (0usize, 0usize, 0usize);
    let total = Instant::now();
    for _ in 0..n {
        let t = Instant::now();
        let ev = match &x {
            Some(x) => problem.evaluate(x)?,
            None => {
                let f = problem.fly_reference();
                steps = f.legs.iter().fold((0, 0, 0), |s, l| {
                    (
                        s.0 + l.trajectory.n_rk4_steps,
                        s.1 + l.trajectory.n_rejected_steps,
                        s.2 + l.trajectory.n_guidance_steps,
                    )
                });
                f.evaluation
            }
        };
        times_ms.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(ev);
    }
    let total_s = total.elapsed().as_secs_f64();
    times_ms.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        times_ms[n / 2]
    } else {
        0.5 * (times_ms[n / 2 - 1] + times_ms[n / 2])
    };
    if let Some(ev) = last {
        let r = ev.raw_objectives();
        let what = if a.reference {
            "reference guidance"
        } else if a.x.is_some() {
            "decision vector"
        } else {
            "bench vector"
        };
        println!(
            "{what}: stop {:?}, final V {:.1} m/s, h {:.0} m, t {:.1} s, fuel {:.1} kg, q_max {:.0} Pa, Qdot_max {:.0} W/m2, f1 {:.5} f2 {:.5} f4 {:.5}",
            ev.stop_reason, r.v_f_m_s, r.h_f_m, r.t_f_s, r.fuel_kg, r.max_q_pa, r.max_qdot_w_m2, r.f1, r.f2, r.f4
        );
        if a.reference {
            println!(
                "steps: {} accepted, {} rejected, {} samples",
                steps.0, steps.1, steps.2
            );
        }
    }
    println!("trajectories: {n}, total {total_s:.3} s");
    println!("median ms per trajectory: {median:.2}");
    println!("evaluations per second: {:.2}", n as f64 / total_s);
    Ok(())
}
