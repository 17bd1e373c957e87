//! `gaits plan`: run the motion-matching gait planner open-loop over a command profile and
//! write the plan per 60 Hz frame (CSV and JSON) and its plots (plots.rs: footfall diagram and
//! commanded vs planned speed, drawn from the CSV).

use animal_gaits::gait::matching::SearchMethod;
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::{GaitSource, PLAN_RATE_HZ};
use animal_gaits::mocap::features::{ContactRule, Normalization, SwingWhen};
use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
use animal_gaits::robot::config::{RobotConfig, RobotFiles};
use animal_gaits::robot::LEG_NAMES;
use animal_gaits::Command;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Duration and end speed of the `ramp` profile.
const RAMP_DURATION: f64 = 30.0;
const RAMP_END_SPEED: f64 = 0.9;
/// Frames of the moving average used for the tracking figure.
const TRACKING_WINDOW: usize = 60;

#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// Motion data: a directory of .bvh clips (built into a database on the fly) or a database
    /// file written by --save-db.
    #[arg(long, default_value = "data")]
    mocap: PathBuf,
    #[command(flatten)]
    clips: crate::clips::ClipSelection,
    /// Robot name (a1, aliengo, laikago), looked up in --robots-dir; its [gait_transfer]
    /// robot_speed_per_dog_speed and stand.base_height scale the plan.
    #[arg(long)]
    robot: String,
    /// Folder holding the robot files.
    #[arg(long, default_value = "robots")]
    robots_dir: PathBuf,
    /// Command profile, robot units: `ramp` (vx 0 -> 0.9 m/s over 30 s), `const:VX,VY,WZ`
    /// (m/s, m/s, rad/s), or a CSV file with header `t,vx,vy,wz` (linear interpolation, held
    /// after its last row).
    #[arg(long)]
    command: String,
    /// Output folder: plan.csv, plan.json.
    #[arg(long)]
    out: PathBuf,
    /// Duration (s); default 30 for ramp, 20 for const, the last time of a CSV.
    #[arg(long)]
    duration: Option<f64>,
    /// Search method (both give the same plan): aabb (bounding boxes) or brute.
    #[arg(long, default_value = "aabb")]
    search: String,
    /// Also write the motion database (binary) to this file.
    #[arg(long)]
    save_db: Option<PathBuf>,
    /// Feature normalization: group (Holden's group-wise std, the default) or dimension
    /// (per-dimension z-scores).
    #[arg(long, default_value = "group")]
    normalization: String,
    /// Contact rule of the extracted footfalls: high-or-fast (swing if the foot is above 0.055 m
    /// or faster than 0.8 m/s, the default) or high-and-fast (the paper's wording).
    #[arg(long, default_value = "high-or-fast")]
    swing_when: String,
}

enum Profile {
    Ramp,
    Const([f64; 3]),
    Table(Vec<[f64; 4]>),
}

impl Profile {
    fn parse(spec: &str) -> Result<Profile, String> {
        if spec == "ramp" {
            return Ok(Profile::Ramp);
        }
        if let Some(v) = spec.strip_prefix("const:") {
            let xs: Result<Vec<f64>, _> = v.split(',').map(|x| x.trim().parse::<f64>()).collect();
            return match xs {
                Ok(x) if x.len() == 3 && x.iter().all(|v| v.is_finite()) => {
                    Ok(Profile::Const([x[0], x[1], x[2]]))
                }
                _ => Err(format!(
                    "--command {spec}: expected const:VX,VY,WZ with three numbers"
                )),
            };
        }
        let path = Path::new(spec);
        let text = std::fs::read_to_string(path).map_err(|e| {
            format!("--command {spec}: not 'ramp' or 'const:VX,VY,WZ', and cannot read it as a CSV file: {e}")
        })?;
        let mut rows = Vec::new();
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        match lines.next() {
            Some((_, h)) if h.split(',').map(str::trim).eq(["t", "vx", "vy", "wz"]) => {}
            _ => return Err(format!("{spec}:1: expected the header t,vx,vy,wz")),
        }
        for (i, l) in lines {
            let x: Result<Vec<f64>, _> = l.split(',').map(|x| x.trim().parse::<f64>()).collect();
            match x {
                Ok(x) if x.len() == 4 && x.iter().all(|v| v.is_finite()) => {
                    if rows.last().is_some_and(|r: &[f64; 4]| x[0] <= r[0]) {
                        return Err(format!("{spec}:{}: times must increase", i + 1));
                    }
                    rows.push([x[0], x[1], x[2], x[3]]);
                }
                _ => {
                    return Err(format!(
                        "{spec}:{}: expected four numbers t,vx,vy,wz",
                        i + 1
                    ))
                }
            }
        }
        if rows.is_empty() {
            return Err(format!("{spec}: no rows after the header"));
        }
        Ok(Profile::Table(rows))
    }

    fn default_duration(&self) -> f64 {
        match self {
            Profile::Ramp => RAMP_DURATION,
            Profile::Const(_) => 20.0,
            Profile::Table(r) => r.last().map_or(0.0, |r| r[0]),
        }
    }

    fn at(&self, t: f64) -> Command {
        let c = match self {
            Profile::Ramp => [
                RAMP_END_SPEED * (t / RAMP_DURATION).clamp(0.0, 1.0),
                0.0,
                0.0,
            ],
            Profile::Const(c) => *c,
            Profile::Table(rows) => {
                let k = rows.partition_point(|r| r[0] <= t);
                if k == 0 {
                    [rows[0][1], rows[0][2], rows[0][3]]
                } else if k == rows.len() {
                    let r = rows[k - 1];
                    [r[1], r[2], r[3]]
                } else {
                    let (a, b) = (rows[k - 1], rows[k]);
                    let s = (t - a[0]) / (b[0] - a[0]);
                    [1, 2, 3].map(|i| a[i] + s * (b[i] - a[i]))
                }
            }
        };
        Command {
            vx: c[0],
            vy: c[1],
            wz: c[2],
        }
    }
}

#[derive(Serialize)]
struct MatchOut {
    time: f64,
    clip: String,
    clip_frame: usize,
    cost: f32,
    transition: bool,
}

#[derive(Serialize)]
struct PlanOut {
    schema: &'static str,
    robot: String,
    mocap: String,
    command: String,
    /// Robot speed per dog speed ([gait_transfer] robot_speed_per_dog_speed).
    speed_scale: f64,
    /// Robot seconds per dog second ([gait_transfer] robot_seconds_per_dog_second).
    time_scale: f64,
    height_scale: f64,
    /// The robot's half stance width (m) transferred from the dog's.
    stance_half_width: f64,
    frame_rate: f64,
    database: DbOut,
    tracking_rmse_vx: f64,
    tracking_window_frames: usize,
    columns: Vec<String>,
    frames: Vec<Vec<f64>>,
    matches: Vec<MatchOut>,
}

#[derive(Serialize)]
struct DbOut {
    clips: usize,
    frames: usize,
    feature_rows: usize,
    searchable_rows: usize,
    seconds_to_obtain: f64,
    source: &'static str,
}

/// Centred moving average over `w` samples (shrunk at the ends).
fn moving_average(x: &[f64], w: usize) -> Vec<f64> {
    let n = x.len();
    let (lo, hi) = (w / 2, w - w / 2);
    (0..n)
        .map(|i| {
            let a = i.saturating_sub(lo);
            let b = (i + hi).min(n);
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

pub fn run(args: &PlanArgs) -> Result<(), String> {
    let profile = Profile::parse(&args.command)?;
    let duration = args.duration.unwrap_or(profile.default_duration());
    if !(duration.is_finite() && duration > 0.0 && duration <= 3600.0) {
        return Err(format!("--duration {duration}: expected (0, 3600] s"));
    }
    let search = match args.search.as_str() {
        "aabb" => SearchMethod::BoundingBoxes,
        "brute" => SearchMethod::BruteForce,
        s => return Err(format!("--search {s}: expected aabb or brute")),
    };
    let files = RobotFiles::in_dir(&args.robots_dir, &args.robot).map_err(|e| e.to_string())?;
    let robot = RobotConfig::from_file(&files.config).map_err(|e| e.to_string())?;

    let t_db = Instant::now();
    let (db, source) = if args.mocap.is_file() {
        if args.clips.manifest.is_some() {
            return Err(
                "--manifest applies to a directory of clips, not to a database file".into(),
            );
        }
        (
            MotionDatabase::load(&args.mocap).map_err(|e| e.to_string())?,
            "loaded",
        )
    } else {
        let options = DatabaseOptions {
            all_frames: args.clips.all_frames,
            ..Default::default()
        };
        let (db, report) =
            MotionDatabase::build(&args.mocap, args.clips.manifest.as_deref(), &options)
                .map_err(|e| e.to_string())?;
        println!(
            "kept {:.1} s of {:.1} s of the clips ({:?}; `gaits database --report` lists why)",
            report.kept_frames() as f64 * report.frame_time,
            report.clip_frames() as f64 * report.frame_time,
            report.selection
        );
        (db, "built")
    };
    let db_seconds = t_db.elapsed().as_secs_f64();
    if let Some(p) = &args.save_db {
        db.save(p).map_err(|e| e.to_string())?;
    }
    let db = Arc::new(db);
    let normalization = match args.normalization.as_str() {
        "group" => Normalization::GroupWise,
        "dimension" => Normalization::PerDimension,
        s => return Err(format!("--normalization {s}: expected group or dimension")),
    };
    let swing_when = match args.swing_when.as_str() {
        "high-or-fast" => SwingWhen::HighOrFast,
        "high-and-fast" => SwingWhen::HighAndFast,
        s => {
            return Err(format!(
                "--swing-when {s}: expected high-or-fast or high-and-fast"
            ))
        }
    };
    let defaults = MotionMatchingSettings::default();
    let settings = MotionMatchingSettings {
        search,
        normalization,
        contact_rule: ContactRule {
            swing_when,
            ..defaults.contact_rule
        },
        ..defaults
    };
    let mut mm = MotionMatching::new(db.clone(), &robot, settings).map_err(|e| e.to_string())?;

    let n = (duration * PLAN_RATE_HZ).round() as usize + 1;
    let mut frames: Vec<Vec<f64>> = Vec::with_capacity(n);
    let mut matches = Vec::new();
    let mut last_match_time = f64::NEG_INFINITY;
    for k in 0..n {
        let t = k as f64 / PLAN_RATE_HZ;
        let cmd = profile.at(t);
        mm.update(t, &cmd);
        if let Some(m) = mm.last_match() {
            if m.time > last_match_time {
                last_match_time = m.time;
                matches.push(MatchOut {
                    time: m.time,
                    clip: if db.ranges[db.range_of(m.frame)].mirrored {
                        format!("{} (mirrored)", db.clip_names[m.clip])
                    } else {
                        db.clip_names[m.clip].clone()
                    },
                    clip_frame: m.frame - db.ranges[db.range_of(m.frame)].start as usize
                        + db.ranges[db.range_of(m.frame)].source_start as usize,
                    cost: m.cost,
                    transition: m.transition,
                });
            }
        }
        let p = mm.plan().at(t);
        let mut row = vec![
            t, cmd.vx, cmd.vy, cmd.wz, p.speed[0], p.speed[1], p.speed[2],
        ];
        row.extend(p.contact.iter().map(|&c| if c { 1.0 } else { 0.0 }));
        row.push(p.base_height);
        frames.push(row);
    }
    let vx: Vec<f64> = frames.iter().map(|r| r[4]).collect();
    let avg = moving_average(&vx, TRACKING_WINDOW);
    let rmse = (frames
        .iter()
        .zip(&avg)
        .map(|(r, a)| (a - r[1]).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();

    let mut columns: Vec<String> = ["t", "cmd_vx", "cmd_vy", "cmd_wz", "vx", "vy", "wz"]
        .map(String::from)
        .into();
    columns.extend(LEG_NAMES.map(|leg| format!("contact_{leg}")));
    columns.push("base_height".into());

    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("{}: cannot create: {e}", args.out.display()))?;
    let mut csv = columns.join(",");
    csv.push('\n');
    for r in &frames {
        for (i, x) in r.iter().enumerate() {
            if i > 0 {
                csv.push(',');
            }
            if (7..11).contains(&i) {
                let _ = write!(csv, "{}", *x as u8);
            } else {
                let _ = write!(csv, "{x:.6}");
            }
        }
        csv.push('\n');
    }
    let csv_path = args.out.join("plan.csv");
    std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let out = PlanOut {
        schema: "animal_gaits.plan.v1",
        robot: robot.name.clone(),
        mocap: args.mocap.display().to_string(),
        command: args.command.clone(),
        speed_scale: mm.transfer().robot_speed_per_dog_speed,
        time_scale: mm.transfer().robot_seconds_per_dog_second,
        height_scale: mm.transfer().height_scale,
        stance_half_width: mm.transfer().stance_half_width,
        frame_rate: PLAN_RATE_HZ,
        database: DbOut {
            clips: db.clip_names.len(),
            frames: db.num_frames(),
            feature_rows: db.features.len(),
            searchable_rows: mm.search_index().len(),
            seconds_to_obtain: db_seconds,
            source,
        },
        tracking_rmse_vx: rmse,
        tracking_window_frames: TRACKING_WINDOW,
        columns,
        frames,
        matches,
    };
    let json_path = args.out.join("plan.json");
    let json = serde_json::to_string(&out).map_err(|e| e.to_string())?;
    std::fs::write(&json_path, json).map_err(|e| format!("{}: {e}", json_path.display()))?;
    let transitions = out.matches.iter().filter(|m| m.transition).count();
    println!(
        "database {source} in {db_seconds:.3} s: {} clips, {} frames ({:.1} s), {} searchable rows",
        db.clip_names.len(),
        db.num_frames(),
        db.duration(),
        mm.search_index().len()
    );
    println!(
        "planned {duration} s: {} searches, {transitions} transitions; forward-speed tracking RMSE (moving average over {TRACKING_WINDOW} frames) {rmse:.4} m/s",
        out.matches.len()
    );
    println!("wrote {} and {}", csv_path.display(), json_path.display());
    crate::plots::write_plots(&args.out)
}
