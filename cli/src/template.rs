//! `ascent job template [--phase P]`: prints an annotated TOML job file that `ascent submit`
//! accepts (checked by the tests: each template parses and validates with the coordinator's
//! job-spec parser).

use anyhow::{bail, Result};

#[derive(Debug, clap::Args)]
pub struct TemplateArgs {
    /// Problem of the template: take-off, acceleration, pull-up, mission or zdt1.
    #[arg(long, default_value = "acceleration")]
    pub phase: String,
}

const ARCHIPELAGO_NOTE: &str = r#"# Topologies: unconnected (no migration), ring (i -> i+1), ring-two-way, fully-connected,
# star (island 0 is the hub), free-form (with [[archipelago.edges]] source/destination/weight).
# mode = "sync" (default, reproducible: same spec + seed = same result) or "async".
"#;

const STOP: &str = r#"
[stop]
generations = GENERATIONS  # required, >= 1: generations after the initial population
max_evaluations = 0        # 0 = no budget
max_wall_time_s = 0.0      # 0 = no limit (a limit makes the result timing-dependent)
"#;

fn ascent_template(phase: &str) -> String {
    // (what, nodes, parameter set, bounds, objectives, generations, comment)
    let (what, nodes, bounds, objectives, generations) = match phase {
        "take-off" => (
            "take-off from the runway at 170 m/s to 350 m, 220 m/s, 25 deg (thesis Table 7.12)",
            4,
            "{ alpha_deg = [0.0, 12.0], phi = [0.5, 2.0] }",
            r#"["f1", "f2"]"#,
            50,
        ),
        "acceleration" => (
            "atmospheric acceleration from 350 m, 220 m/s to 48 km, 7 km/s: the standard problem of section 7.1",
            8,
            "{ alpha_deg = [0.0, 3.5], phi = [0.4, 1.0] }",
            r#"["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim"]"#,
            50,
        ),
        "pull-up" => (
            "pull-up from 48 km, 7 km/s to the ISS altitude of 408 km (thesis Table 7.16)",
            6,
            "{ alpha_deg = [0.0, 12.0], phi = [0.0, 2.0] }",
            r#"["f2", "f4"]"#,
            50,
        ),
        _ => (
            "the whole mission: take-off, acceleration and pull-up flown in sequence; the decision vector is the three phases' vectors one after the other",
            6,
            "{ alpha_deg = [0.0, 12.0], phi = [0.0, 2.0] }",
            r#"["f2", "f4"]"#,
            20,
        ),
    };
    let mission_tables = if phase == "mission" {
        r#"
# Per-phase settings of the mission (phase = "mission" only): parameter_set, nodes, bounds,
# initial_controls, fixed_ftvc. Absent keys take the top-level value, then the phase default.
[problem.ascent.take_off]
nodes = 4
bounds = { alpha_deg = [0.0, 12.0], phi = [0.5, 2.0] }
[problem.ascent.acceleration]
nodes = 8
bounds = { alpha_deg = [0.0, 3.5], phi = [0.4, 1.0] }
[problem.ascent.pull_up]
nodes = 6
"#
    } else {
        ""
    };
    format!(
        r#"# Ascent job: {what}.
# Submit with `ascent submit THIS.toml --watch`; every key is described in docs/jobs.md.
name = "{phase}"
# Seed of every random choice (island seeds derive from it).
seed = 1
# Hypervolume reference point for the final stage's objectives; absent = automatic (the nadir of
# the first non-dominated set + 10 %, stated in the progress events).
# reference_point = [1.0, 1.0]

[problem.ascent]
phase = "{phase}"            # take-off, acceleration, pull-up or mission
# Table 4.1 set: alpha-phi, alpha-phi-eps, alpha-phi-ftvc, alpha-ft, alpha-ft-eps, alpha-ft-ftvc,
# alpha-law, alpha-law-eps, alpha-law-ftvc.
parameter_set = "alpha-phi"
nodes = {nodes}                  # guidance nodes including the fixed first node
# Path constraints (section 5.3.3): dynamic pressure, heat rate, aerodynamic load factor.
constraints = {{ q_max_pa = 95000.0, qdot_max_w_m2 = 8000000.0, n_a_max_g = 1.0 }}
# Control bounds (alpha in degrees; phi the equivalence ratio).
bounds = {bounds}
# Further settings (see the simulator's AscentConfig): initial_controls, initial_state, target,
# propagation = {{ guidance_dt_s = 0.2, integration_dt_s = 0.2 }}, aero, fixed_ftvc, objectives.
{mission_tables}
[archipelago]
{ARCHIPELAGO_NOTE}topology = "unconnected"
mode = "sync"

[[archipelago.islands]]
algorithm = "nsga2"          # nsga2 nsga2-tabu nsga2-tabu-reintro moead moead-sequential
population = 40              # >= 8; NSGA-II: a multiple of 4
params = {{ cr = 0.95, eta_c = 10.0, m = 0.01, eta_m = 50.0 }}

# Objectives (expressions over the raw names: c_E, p_Emon, c_fm, p_fm, c_Q, p_q, p_qdot, p_na,
# p_nf, p_gamma, c_pl, f1..f7 of Table 7.1, ...). Later [[stages]] switch objectives at a
# generation, re-scoring the population from the stored raw values.
[[stages]]
start_generation = 0
objectives = {objectives}
{}"#,
        STOP.replace("GENERATIONS", &generations.to_string())
    )
}

fn zdt1_template() -> String {
    format!(
        r#"# Ascent job: ZDT1 (30 variables), two islands in a ring with migration.
# Submit with `ascent submit THIS.toml --watch`; every key is described in docs/jobs.md.
# The true front's hypervolume against (11, 11) is 120 + 2/3.
name = "zdt1"
seed = 42
reference_point = [11.0, 11.0]

[problem.benchmark]
name = "zdt1"                # zdt1 zdt2 zdt3 zdt4 zdt6 dtlz1 dtlz2
dim = 30                     # 0 or absent = conventional dimension
# n_obj = 2                  # DTLZ only: number of objectives

[archipelago]
{ARCHIPELAGO_NOTE}topology = "ring"
mode = "sync"
# Every `interval` generations each island sends `migrants` of its best to its neighbours,
# which replace their worst.
migration = {{ interval = 10, migrants = 2, selection = "best", replacement = "worst" }}

[[archipelago.islands]]
algorithm = "nsga2"          # nsga2 nsga2-tabu nsga2-tabu-reintro moead moead-sequential
population = 40              # >= 8; NSGA-II: a multiple of 4
params = {{ cr = 0.95, eta_c = 10.0, m = 0.01, eta_m = 50.0 }}

[[archipelago.islands]]
algorithm = "moead"
population = 40
# MOEA/D: weight_generation (grid, low-discrepancy, random), decomposition (tchebycheff,
# weighted, pbi), neighbours, cr, f, eta_m, realb, limit, preserve_diversity.
params = {{ neighbours = 20, cr = 1.0, f = 0.5 }}

[[stages]]
start_generation = 0
objectives = ["f1", "f2"]
{}"#,
        STOP.replace("GENERATIONS", "100")
    )
}

/// The template text of `phase`.
pub fn template(phase: &str) -> Result<String> {
    match phase {
        "zdt1" => Ok(zdt1_template()),
        "take-off" | "acceleration" | "pull-up" | "mission" => Ok(ascent_template(phase)),
        other => {
            bail!("unknown template `{other}` (take-off, acceleration, pull-up, mission or zdt1)")
        }
    }
}

pub fn run_template(a: TemplateArgs) -> Result<()> {
    print!("{}", template(&a.phase)?);
    Ok(())
}
