//! `tlo2m`: topological local object occupancy maps for homing navigation, and the simulator
//! they are evaluated in.

mod args;
mod cmd;
mod progress;
mod util;

use clap::{Parser, Subcommand};

/// tlo2m: a sparse visual memory of the path a robot walked, and the simulator to test it in.
#[derive(Parser)]
#[command(name = "tlo2m", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render one panorama (RGB, depth, semantics) of a scene.
    Render(cmd::render::Args),
    /// Inspect a scene: summary JSON or a top-down plan.
    #[command(subcommand)]
    Scene(cmd::scene::Command),
    /// Record an outbound episode as a sequence.
    Record(cmd::record::Args),
    /// Export a recorded sequence as a TUM RGB-D folder (pinhole views, odometry).
    ExportTum(cmd::export_tum::Args),
    /// Evaluate against the simulator's ground truth.
    #[command(subcommand)]
    Eval(cmd::eval::Command),
    /// Build and draw the object occupancy map (O2M) of one panorama.
    O2m(cmd::o2m::Args),
    /// Time the kernels on a fixed seeded workload.
    Perf(cmd::perf::Args),
    /// Build the datasets the learned networks are trained on.
    #[command(subcommand)]
    Dataset(cmd::dataset::Command),
    /// Train the learned networks φ and ψ.
    #[command(subcommand)]
    Train(cmd::train::Command),
    /// Walk out and home in one scene with one method.
    Home(cmd::home::Args),
    /// The homing benchmark (paper Table I) over seeded episodes.
    Bench(Box<cmd::bench::Args>),
    /// Build a TLO2M map file from a recorded sequence, or draw one.
    #[command(subcommand)]
    Map(cmd::map::Command),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(a) => cmd::render::run(a),
        Command::Scene(c) => cmd::scene::run(c),
        Command::Record(a) => cmd::record::run(a),
        Command::ExportTum(a) => cmd::export_tum::run(a),
        Command::Eval(c) => cmd::eval::run(c),
        Command::O2m(a) => cmd::o2m::run(a),
        Command::Perf(a) => cmd::perf::run(a),
        Command::Dataset(c) => cmd::dataset::run(c),
        Command::Train(c) => cmd::train::run(c),
        Command::Home(a) => cmd::home::run(a),
        Command::Bench(a) => cmd::bench::run(*a),
        Command::Map(c) => cmd::map::run(c),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The chain of causes on one line, outermost first, leaving out a cause that the message
/// before it already spells out (library errors often print their source themselves).
fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out.replace('\n', " ")
}
