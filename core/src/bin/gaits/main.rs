//! `gaits`: the Animal Gaits command-line tool.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod clips;
mod dynamics;
mod plan;
mod plots;
mod qp_bench;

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
    /// Serve timed solves of dumped QPs by the controller's own solvers, one request per stdin
    /// line ("mpc|wbc <record index> <solver> <repeats>"), one JSON line each on stdout: the
    /// benchmark driver interleaves them with other solvers (python -m animal_gaits_verify.bench_qp).
    QpBench(qp_bench::QpBenchArgs),
    /// Build a motion database from a folder of BVH clips and save it (binary), so that loading
    /// skips parsing. `make fmu` packs the one built from data/ as the FMU's default motion.
    Database {
        /// Folder of BVH clips.
        #[arg(long, default_value = "data")]
        mocap: PathBuf,
        #[command(flatten)]
        clips: clips::ClipSelection,
        /// Also write what was kept of each clip and why the rest was dropped (JSON).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Print what a build kept of each clip and why it dropped the rest.
fn print_report(r: &animal_gaits::mocap::database::BuildReport) {
    use animal_gaits::mocap::database::Selection;
    let how = match r.selection {
        Selection::Manifest => "the manifest's usable ranges",
        Selection::Classifier => "the frame classifier",
        Selection::AllFrames => "every frame (--all-frames)",
    };
    eprintln!("frames chosen by {how}:");
    for c in &r.clips {
        let mut line = format!(
            "  {:28} kept {:6.1} s of {:6.1} s ({} of {} frames)",
            c.clip,
            c.kept_seconds,
            c.frames as f64 * r.frame_time,
            c.kept_frames,
            c.frames
        );
        if c.bridged_frames > 0 {
            line += &format!(", {} bridged", c.bridged_frames);
        }
        if !c.dropped.is_empty() {
            let why: Vec<String> = c
                .dropped
                .iter()
                .map(|d| format!("{} {:.1} s", d.reason, d.seconds))
                .collect();
            line += &format!("; dropped: {}", why.join(", "));
        }
        eprintln!("{line}");
    }
    let (kept, all) = (r.kept_frames(), r.clip_frames());
    eprintln!(
        "  total: kept {:.1} s of {:.1} s ({kept} of {all} frames) from {} clips (clips with nothing usable: {})",
        kept as f64 * r.frame_time,
        all as f64 * r.frame_time,
        r.clips_used,
        r.clips_skipped.len()
    );
    if let Some(c) = &r.classifier {
        let (g, t) = (&c.geometry, &c.thresholds);
        eprintln!(
            "  classifier: legs {:.3} m fore, {:.3} m hind; standing hips {:.3} m, shoulders {:.3} m, spine {:.3} m ({} frames); walking height >= {:.3} / {:.3} m, lying < {:.3} m, pitch {:.1} to {:.1} deg, roll <= {:.1} deg, clearance {:.3} m, flight <= {} frames",
            g.leg_length[0],
            g.leg_length[2],
            g.standing_hip_height,
            g.standing_shoulder_height,
            g.spine_length,
            g.standing_frames,
            t.walking_hip_height,
            t.walking_shoulder_height,
            t.lying_trunk_height,
            -t.pitch_down_max.to_degrees(),
            t.pitch_up_max.to_degrees(),
            t.roll_max.to_degrees(),
            t.ground_clearance,
            t.flight_frames
        );
    }
}

fn build_database(
    mocap: &std::path::Path,
    manifest: Option<&std::path::Path>,
    all_frames: bool,
    report_file: Option<&std::path::Path>,
    out: &std::path::Path,
) -> Result<(), String> {
    use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
    let start = std::time::Instant::now();
    let options = DatabaseOptions {
        all_frames,
        ..Default::default()
    };
    let (db, report) =
        MotionDatabase::build(mocap, manifest, &options).map_err(|e| e.to_string())?;
    print_report(&report);
    if let Some(file) = report_file {
        let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        std::fs::write(file, json).map_err(|e| format!("{}: cannot write: {e}", file.display()))?;
    }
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
        Command::QpBench(args) => qp_bench::run(args),
        Command::Database {
            mocap,
            clips,
            report,
            out,
        } => build_database(
            mocap,
            clips.manifest.as_deref(),
            clips.all_frames,
            report.as_deref(),
            out,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
