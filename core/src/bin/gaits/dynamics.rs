//! `gaits dynamics`: rigid-body quantities for a batch of states (schema: verification/README.md).

use animal_gaits::robot::dynamics::{composite_body, DynamicsWorkspace};
use animal_gaits::robot::kinematics::{ConfigVector, VelocityVector, NQ, NV};
use animal_gaits::RobotModel;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StatesFile {
    states: Vec<StateIn>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StateIn {
    q: Vec<f64>,
    v: Vec<f64>,
}

#[derive(Serialize)]
struct DynamicsOut {
    schema: &'static str,
    robot: String,
    urdf: String,
    gravity: [f64; 3],
    total_mass: f64,
    nq: usize,
    nv: usize,
    joint_names: Vec<String>,
    foot_frames: Vec<String>,
    body_names: Vec<String>,
    results: Vec<StateOut>,
}

#[derive(Serialize)]
struct StateOut {
    #[serde(rename = "M")]
    m: Vec<Vec<f64>>,
    b: Vec<f64>,
    g: Vec<f64>,
    com: [f64; 3],
    com_inertia: [[f64; 3]; 3],
    foot_pos: Vec<[f64; 3]>,
    foot_jac: Vec<Vec<Vec<f64>>>,
    foot_jdot_v: Vec<[f64; 3]>,
    body_pos: Vec<[f64; 3]>,
    body_rot: Vec<[[f64; 3]; 3]>,
}

fn resolve_urdf(robot: &str, robots_dir: &Path) -> PathBuf {
    if robot.ends_with(".urdf") {
        PathBuf::from(robot)
    } else {
        robots_dir.join(format!("{robot}.urdf"))
    }
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}
fn m3(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

pub fn run(robot: &str, states: &Path, out: &Path, robots_dir: &Path) -> Result<(), String> {
    let urdf = resolve_urdf(robot, robots_dir);
    if !urdf.is_file() {
        return Err(format!(
            "robot '{robot}': no URDF at {} (give a1, aliengo or laikago, or a path to a .urdf file; --robots-dir sets the folder)",
            urdf.display()
        ));
    }
    let model = RobotModel::from_urdf_file(&urdf).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(states)
        .map_err(|e| format!("{}: cannot read: {e}", states.display()))?;
    let input: StatesFile = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}: {e} (expected {{\"states\": [{{\"q\": [19 numbers], \"v\": [18 numbers]}}]}})",
            states.display()
        )
    })?;
    let mut ws = DynamicsWorkspace::new();
    let mut results = Vec::with_capacity(input.states.len());
    for (i, s) in input.states.iter().enumerate() {
        if s.q.len() != NQ || s.v.len() != NV {
            return Err(format!(
                "{}: state {i}: expected q of {NQ} and v of {NV} numbers, found {} and {}",
                states.display(),
                s.q.len(),
                s.v.len()
            ));
        }
        if s.q.iter().chain(&s.v).any(|x| !x.is_finite()) {
            return Err(format!(
                "{}: state {i}: q and v must be finite",
                states.display()
            ));
        }
        let qn = (s.q[3] * s.q[3] + s.q[4] * s.q[4] + s.q[5] * s.q[5] + s.q[6] * s.q[6]).sqrt();
        if (qn - 1.0).abs() > 1e-6 {
            return Err(format!("{}: state {i}: quaternion (q[3..7], w x y z) has norm {qn}, expected a unit quaternion", states.display()));
        }
        let q = ConfigVector::from_column_slice(&s.q);
        let v = VelocityVector::from_column_slice(&s.v);
        ws.update_all(&model, &q, &v);
        let k = &ws.kinematics;
        let body = composite_body(&model, k);
        results.push(StateOut {
            m: (0..NV)
                .map(|r| (0..NV).map(|c| ws.mass_matrix[(r, c)]).collect())
                .collect(),
            b: ws.bias.iter().copied().collect(),
            g: ws.gravity.iter().copied().collect(),
            com: v3(&body.com_world),
            com_inertia: m3(&body.inertia_world),
            foot_pos: ws.foot_position.iter().map(v3).collect(),
            foot_jac: ws
                .foot_jacobian
                .iter()
                .map(|j| {
                    (0..3)
                        .map(|r| (0..NV).map(|c| j[(r, c)]).collect())
                        .collect()
                })
                .collect(),
            foot_jdot_v: ws.foot_jdot_v.iter().map(v3).collect(),
            body_pos: k.position.iter().map(v3).collect(),
            body_rot: k.rotation.iter().map(m3).collect(),
        });
    }
    let output = DynamicsOut {
        schema: "animal_gaits.dynamics.v1",
        robot: model.name.clone(),
        urdf: urdf.display().to_string(),
        gravity: v3(&model.gravity),
        total_mass: model.total_mass,
        nq: NQ,
        nv: NV,
        joint_names: model.joint_names.clone(),
        foot_frames: model.feet.iter().map(|f| f.name.clone()).collect(),
        body_names: model.body_names.clone(),
        results,
    };
    let json = serde_json::to_string(&output).map_err(|e| e.to_string())?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    }
    std::fs::write(out, json).map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
    eprintln!(
        "gaits dynamics: {} states of robot '{}' -> {}",
        output.results.len(),
        output.robot,
        out.display()
    );
    Ok(())
}
