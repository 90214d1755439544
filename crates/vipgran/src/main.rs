//! The `vipgran` command line: simulate, render, analyse and validate dense granular gases
//! (Puzyrev et al., Sci. Rep. 2021). Each subcommand lives in its own file; the libraries
//! (`dem-core`, `render`, `density`, `tracking`, `formats`) do the work.

mod bench;
mod calibrate_cmd;
mod camera_cmd;
mod config_cmd;
mod density_cmd;
mod export_cmd;
mod footage;
mod inputs;
mod outputs;
mod render_cmd;
mod run_cmd;
mod simulate;
mod sweep_cmd;
mod track_cmd;
mod trajectory_args;
mod truth_cmd;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "vipgran",
    version,
    about = "Density and velocity profiles of dense granular gases, validated against simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The whole pipeline: simulate, render, analyse, compare with truth, figures and report.
    Run(run_cmd::Args),
    /// Simulate rods in the vibrated box and write trajectory.h5.
    Simulate(simulate::Args),
    /// Render a trajectory as the bottom and front cameras see it, into frames.h5.
    Render(render_cmd::Args),
    /// Ground-truth density and velocity profiles of a trajectory.
    Truth(truth_cmd::Args),
    /// Shadow-density profiles of footage (synthetic or real).
    Density(density_cmd::Args),
    /// Velocity profiles of footage by sparse feature tracking.
    Track(track_cmd::Args),
    /// Grid search of the tracking parameters against ground truth.
    Calibrate(calibrate_cmd::Args),
    /// camera.toml from the footage: the pistons' faces found and their drive fitted.
    Camera(camera_cmd::Args),
    /// Print the embedded default configuration, or check a configuration file.
    Config(config_cmd::Args),
    /// Measure the simulation's speed in particle-steps per second.
    Bench(bench::Args),
    /// A trajectory's frames for OVITO (extended XYZ) or ParaView (VTK).
    Export(export_cmd::Args),
    /// Run a grid of configurations locally or as a Slurm job array, and collect them.
    Sweep(sweep_cmd::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => run_cmd::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Render(a) => render_cmd::run(a),
        Command::Truth(a) => truth_cmd::run(a),
        Command::Density(a) => density_cmd::run(a),
        Command::Track(a) => track_cmd::run(a),
        Command::Calibrate(a) => calibrate_cmd::run(a),
        Command::Camera(a) => camera_cmd::run(a),
        Command::Config(a) => config_cmd::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Export(a) => export_cmd::run(a),
        Command::Sweep(a) => sweep_cmd::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
