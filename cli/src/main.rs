//! `ascent`: the command-line tool of Ascent.
//!
//! Subcommands are grouped by module: `simulate` and `atmosphere` fly the simulator locally
//! (module [`simulate`]); the service commands (`submit`, `watch`, `result`, `list`, `cancel`,
//! `demo`) talk to a coordinator (module [`service`]); `dashboard` serves a web view of a
//! coordinator's jobs (module [`dashboard`]).

use clap::{Parser, Subcommand};

mod dashboard;
mod dashboard_html;
mod experiment;
mod experiment_figure;
mod experiment_file;
mod experiment_report;
mod export;
mod figures;
mod local;
mod plot;
mod progress;
mod reproduce;
mod service;
mod simulate;
mod stats;
mod template;

/// Ascent: island-model multi-objective optimisation of space-plane ascent trajectories.
#[derive(Debug, Parser)]
#[command(name = "ascent", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Fly one trajectory of the winged-cone simulator (or benchmark many).
    Simulate(simulate::SimulateArgs),
    /// Print the US76 standard atmosphere at the given geometric altitudes (m).
    Atmosphere(simulate::AtmosphereArgs),
    /// Submit a job file (TOML) to a coordinator.
    Submit(service::SubmitArgs),
    /// Follow a job's progress events until it ends.
    Watch(service::WatchArgs),
    /// Fetch a job's result (and write its files with --out DIR).
    Result(service::ResultArgs),
    /// List the coordinator's jobs.
    List(service::ListArgs),
    /// Cancel a job.
    Cancel(service::IdArgs),
    /// List the coordinator's workers.
    Workers(service::ListArgs),
    /// Start a coordinator and two workers on loopback and run the default job.
    Demo(service::DemoArgs),
    /// Serve a web view of the coordinator's jobs (figures, islands, migrations) on --listen.
    Dashboard(dashboard::DashboardArgs),
    /// Job files: `ascent job template` prints an annotated job file.
    #[command(subcommand)]
    Job(JobCommand),
    /// Run the thesis's experiments of the job catalogue and write DIR/REPORT.md (resumable).
    Reproduce(reproduce::ReproduceArgs),
    /// Run a policy experiment stated in one file (variants x seeds at one budget) and write
    /// EXPERIMENT.md with rank tests against the baseline (resumable).
    Experiment(experiment::ExperimentArgs),
    /// Figures from stored files: `ascent plot hypervolume` draws hypervolume histories.
    #[command(subcommand)]
    Plot(plot::PlotCommand),
    /// Measure the round-trip latency of EvaluateBatch against a worker.
    BenchRpc(service::BenchRpcArgs),
}

#[derive(Debug, Subcommand)]
enum JobCommand {
    /// Print an annotated TOML job file that `ascent submit` accepts.
    Template(template::TemplateArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(a) => simulate::run_simulate(a),
        Command::Atmosphere(a) => simulate::run_atmosphere(a),
        Command::Submit(a) => service::run_submit(a),
        Command::Watch(a) => service::run_watch(a),
        Command::Result(a) => service::run_result(a),
        Command::List(a) => service::run_list(a),
        Command::Cancel(a) => service::run_cancel(a),
        Command::Workers(a) => service::run_workers(a),
        Command::Demo(a) => service::run_demo(a),
        Command::Dashboard(a) => dashboard::run_dashboard(a),
        Command::Reproduce(a) => reproduce::run_reproduce(a),
        Command::Experiment(a) => experiment::run_experiment(a),
        Command::Plot(c) => plot::run_plot(c),
        Command::BenchRpc(a) => service::run_bench_rpc(a),
        Command::Job(JobCommand::Template(a)) => template::run_template(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
