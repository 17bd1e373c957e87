//! `gaits`: the Animal Gaits command-line tool.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod dynamics;
mod plan;

#[derive(Parser)]
#[command(name = "gaits", version, about = "Animal Gaits: quadruped controller tools", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate the rigid-body dynamics (M, b, g, feet, COM) for a batch of states.
    ///
    /// Input JSON: {"states": [{"q": [19], "v": [18]}, ...]} with q = [p_world, quat w x y z,
    /// 12 joints FR FL RR RL x hip thigh calf] and v = [v_world (linear, world frame), w_body
    /// (angular, trunk frame), 12 joint rates]. The output schema is documented in
    /// verification/README.md ("animal_gaits.dynamics.v1").
    Dynamics {
        /// Robot name (a1, aliengo, laikago; looked up as <robots-dir>/<name>.urdf) or a path to a .urdf file.
        #[arg(long)]
        robot: String,
        /// JSON file with the states to evaluate.
        #[arg(long)]
        states: PathBuf,
        /// Where to write the results (JSON).
        #[arg(long)]
        out: PathBuf,
        /// Folder holding the robot files.
        #[arg(long, default_value = "robots")]
        robots_dir: PathBuf,
    },
    /// Run the motion-matching gait planner open-loop over a command profile and write the plan
    /// (per 60 Hz frame: time, command, planned speed, contacts FR FL RR RL, base height) as CSV
    /// and JSON. Plot it with `python -m animal_gaits_verify.plan_plots <out>`.
    Plan(plan::PlanArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Dynamics {
            robot,
            states,
            out,
            robots_dir,
        } => dynamics::run(robot, states, out, robots_dir),
        Command::Plan(args) => plan::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
