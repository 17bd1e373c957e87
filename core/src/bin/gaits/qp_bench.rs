//! `gaits qp-bench DIR`: time the controller's own QP solvers on dumped QPs, one request at a time,
//! so that a benchmark driver (verification/animal_gaits_verify/bench_qp.py) can interleave them
//! with other solvers on the same QPs under the same load.
//!
//! It loads the `inputs` of every record of `DIR/mpc.jsonl` and `DIR/wbc.jsonl` (schema
//! `animal_gaits.qp_dump.v1`) and prints one JSON line describing them: the record counts and the
//! solver names of each kind (`MpcSolver::NAMES`, `WbcSolver::NAMES`, so a new solver variant is
//! benchmarked without a change here). Then it answers requests on stdin, one line each:
//!
//! ```text
//! mpc <record index> <solver name> <repeats>
//! wbc <record index> <solver name> <repeats>
//! quit
//! ```
//!
//! with one JSON line on stdout: `{kind, index, solver, status, iterations, times, min, median, x,
//! mass, gravity}` (times in s; `x` the standard-form solution of the last repeat; the robot's mass
//! and |g|, for the force scale m|g|), or `{error}` for a request it cannot serve (the server goes
//! on). The header also names each kind's `default` solver (the controller's default settings).
//!
//! What is timed: the wall time of the controller's `solve` call alone (`Mpc::solve`,
//! `Wbc::solve`): it formulates the QP from the inputs (and the dynamics, for the WBC) and solves
//! it, as each control tick does. Not timed: reading the request, building the solver (once per
//! kind and solver, from the first record asked for, as the controller builds it once), and the
//! WBC's rigid-body dynamics at the record's (q, v), which the controller computes before the
//! solve for other users too.

use animal_gaits::mpc::{Mpc, MpcInputs, MpcSolver};
use animal_gaits::robot::kinematics::{ConfigVector, VelocityVector};
use animal_gaits::wbc::{Wbc, WbcInputs, WbcSolver};
use animal_gaits::{DynamicsWorkspace, RobotModel};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The schema of the first line this command prints.
const SCHEMA: &str = "animal_gaits.qp_bench.v1";

#[derive(clap::Args)]
pub struct QpBenchArgs {
    /// Folder with mpc.jsonl and/or wbc.jsonl (QP dumps).
    pub dir: PathBuf,
    /// Folder holding the robot files (the WBC's dynamics come from <robots-dir>/<robot>.urdf).
    #[arg(long, default_value = "robots")]
    pub robots_dir: PathBuf,
}

/// The part of a dump record this command uses (the standard form and solution are skipped).
#[derive(Deserialize)]
struct Record<I> {
    time: f64,
    robot: String,
    inputs: I,
}

#[derive(Serialize)]
struct KindInfo {
    records: usize,
    solvers: &'static [&'static str],
    default: &'static str,
}

#[derive(Serialize)]
struct Header {
    schema: &'static str,
    dir: String,
    mpc: KindInfo,
    wbc: KindInfo,
}

#[derive(Serialize)]
struct Reply<'a> {
    kind: &'a str,
    index: usize,
    solver: &'a str,
    status: animal_gaits::qp::QpStatus,
    iterations: u32,
    times: Vec<f64>,
    min: f64,
    median: f64,
    x: &'a [f64],
    mass: f64,
    gravity: f64,
}

fn load<I: DeserializeOwned>(path: &Path) -> Result<Vec<Record<I>>, String> {
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line).map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))
        })
        .collect()
}

/// The controller's solvers of one kind, built on first use, and the robots' models.
struct Server {
    robots_dir: PathBuf,
    mpc_records: Vec<Record<MpcInputs>>,
    wbc_records: Vec<Record<WbcInputs>>,
    mpcs: HashMap<&'static str, Mpc>,
    wbcs: HashMap<&'static str, Wbc>,
    models: HashMap<String, RobotModel>,
    dynamics: DynamicsWorkspace,
}

fn median(times: &[f64]) -> f64 {
    let mut sorted = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

impl Server {
    fn model(&mut self, robot: &str) -> Result<&RobotModel, String> {
        if !self.models.contains_key(robot) {
            let urdf = self.robots_dir.join(format!("{robot}.urdf"));
            let model = RobotModel::from_urdf_file(&urdf)
                .map_err(|e| format!("robot '{robot}' ({}): {e}", urdf.display()))?;
            self.models.insert(robot.to_string(), model);
        }
        Ok(&self.models[robot])
    }

    fn serve(&mut self, request: &str) -> Result<String, String> {
        let words: Vec<&str> = request.split_whitespace().collect();
        let [kind, index, solver, repeats] = words[..] else {
            return Err(format!(
                "expected '<mpc|wbc> <record index> <solver> <repeats>', got '{request}'"
            ));
        };
        let index: usize = index
            .parse()
            .map_err(|_| format!("record index '{index}' is not a number"))?;
        let repeats: usize = repeats
            .parse()
            .ok()
            .filter(|&r| r >= 1)
            .ok_or_else(|| format!("repeats '{repeats}' must be a positive number"))?;
        let mut times = Vec::with_capacity(repeats);
        match kind {
            "mpc" => {
                let choice = MpcSolver::parse(solver).ok_or_else(|| {
                    format!("MPC solver '{solver}' is not one of {:?}", MpcSolver::NAMES)
                })?;
                let record = self.mpc_records.get(index).ok_or_else(|| {
                    format!(
                        "no mpc record {index}: the dump has {}",
                        self.mpc_records.len()
                    )
                })?;
                let mpc = self
                    .mpcs
                    .entry(choice.name())
                    .or_insert_with(|| Mpc::with_solver(&record.inputs, choice));
                let mut summary = Default::default();
                for _ in 0..repeats {
                    let start = Instant::now();
                    summary = mpc.solve(record.time, &record.inputs);
                    times.push(start.elapsed().as_secs_f64());
                }
                let g = record.inputs.gravity;
                let gravity = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
                let weight = (record.inputs.body.mass, gravity);
                reply(kind, index, solver, summary, times, &mpc.qp().x, weight)
            }
            "wbc" => {
                let choice = WbcSolver::parse(solver).ok_or_else(|| {
                    format!("WBC solver '{solver}' is not one of {:?}", WbcSolver::NAMES)
                })?;
                let robot = self
                    .wbc_records
                    .get(index)
                    .ok_or_else(|| {
                        format!(
                            "no wbc record {index}: the dump has {}",
                            self.wbc_records.len()
                        )
                    })?
                    .robot
                    .clone();
                self.model(&robot)?;
                let (model, record) = (&self.models[&robot], &self.wbc_records[index]);
                let q = ConfigVector::from_column_slice(&record.inputs.q);
                let v = VelocityVector::from_column_slice(&record.inputs.v);
                self.dynamics.update_all(model, &q, &v);
                let dynamics = &self.dynamics;
                let wbc = self
                    .wbcs
                    .entry(choice.name())
                    .or_insert_with(|| Wbc::with_solver(&record.inputs, dynamics, choice));
                let mut summary = Default::default();
                for _ in 0..repeats {
                    let start = Instant::now();
                    summary = wbc.solve(&record.inputs, dynamics);
                    times.push(start.elapsed().as_secs_f64());
                }
                let weight = (model.total_mass, model.gravity.norm());
                reply(kind, index, solver, summary, times, &wbc.qp().x, weight)
            }
            _ => Err(format!("kind '{kind}' is not mpc or wbc")),
        }
    }
}

fn reply(
    kind: &str,
    index: usize,
    solver: &str,
    summary: animal_gaits::qp::SolveSummary,
    times: Vec<f64>,
    x: &[f64],
    (mass, gravity): (f64, f64),
) -> Result<String, String> {
    let reply = Reply {
        kind,
        index,
        solver,
        status: summary.status,
        iterations: summary.iterations,
        min: times.iter().copied().fold(f64::INFINITY, f64::min),
        median: median(&times),
        times,
        x,
        mass,
        gravity,
    };
    serde_json::to_string(&reply).map_err(|e| e.to_string())
}

pub fn run(args: &QpBenchArgs) -> Result<(), String> {
    let mpc_records = load::<MpcInputs>(&args.dir.join("mpc.jsonl"))?;
    let wbc_records = load::<WbcInputs>(&args.dir.join("wbc.jsonl"))?;
    if mpc_records.is_empty() && wbc_records.is_empty() {
        return Err(format!(
            "{}: no records in mpc.jsonl or wbc.jsonl",
            args.dir.display()
        ));
    }
    let defaults = animal_gaits::ControllerSettings::default();
    let header = Header {
        schema: SCHEMA,
        dir: args.dir.display().to_string(),
        mpc: KindInfo {
            records: mpc_records.len(),
            solvers: &MpcSolver::NAMES,
            default: defaults.mpc_solver.name(),
        },
        wbc: KindInfo {
            records: wbc_records.len(),
            solvers: &WbcSolver::NAMES,
            default: defaults.wbc_solver.name(),
        },
    };
    let mut server = Server {
        robots_dir: args.robots_dir.clone(),
        mpc_records,
        wbc_records,
        mpcs: HashMap::new(),
        wbcs: HashMap::new(),
        models: HashMap::new(),
        dynamics: DynamicsWorkspace::new(),
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut say = |line: String| -> Result<(), String> {
        writeln!(out, "{line}")
            .and_then(|()| out.flush())
            .map_err(|e| format!("stdout: {e}"))
    };
    say(serde_json::to_string(&header).map_err(|e| e.to_string())?)?;
    for line in std::io::stdin().lock().lines() {
        let line = line.map_err(|e| format!("stdin: {e}"))?;
        let request = line.trim();
        if request.is_empty() {
            continue;
        }
        if request == "quit" {
            break;
        }
        let answer = server
            .serve(request)
            .unwrap_or_else(|message| serde_json::json!({ "error": message }).to_string());
        say(answer)?;
    }
    Ok(())
}
