//! `gaits`: the Animal Gaits command-line tool.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod dynamics;
mod plan;
mod plots;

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
    /// and JSON, and its plots (footfalls.png, speed.png) when the verification package is installed.
    Plan(plan::PlanArgs),
    /// Build a motion database from a folder of BVH clips and save it (binary), so that loading
    /// skips parsing. `make fmu` packs the one built from data/ as the FMU's default motion.
    Database {
        /// Folder of BVH clips.
        #[arg(long, default_value = "data")]
        mocap: PathBuf,
        /// Optional manifest of usable frame ranges (format of ../shared/mocap/manifest.csv).
        #[arg(long)]
        manifest: Option<PathBuf>,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
}

fn build_database(
    mocap: &std::path::Path,
    manifest: Option<&std::path::Path>,
    out: &std::path::Path,
) -> Result<(), String> {
    use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
    let start = std::time::Instant::now();
    let (db, _) = MotionDatabase::build(mocap, manifest, &DatabaseOptions::default())
        .map_err(|e| e.to_string())?;
    let built = start.elapsed().as_secs_f64();
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    }
    db.save(out).map_err(|e| e.to_string())?;
    eprintln!(
        "gaits database: {} frames from {} built in {built:.2} s -> {}",
        db.num_frames(),
        mocap.display(),
        out.display()
    );
    Ok(())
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
        Command::Database {
            mocap,
            manifest,
            out,
        } => build_database(mocap, manifest.as_deref(), out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
