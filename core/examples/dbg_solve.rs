use animal_gaits::locomotion::JointOutput;
use animal_gaits::{Command, Controller, ControllerSettings, GaitChoice, Sensors, StandSettings};
use std::path::Path;
fn main() {
    let settings = ControllerSettings { stand: StandSettings { rise_time: 0.2, ..Default::default() }, gait: GaitChoice::Trot, joint_output: JointOutput::Held, qp_dump_dir: None };
    let mut c = Controller::load_with_settings(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots"), "aliengo", settings).unwrap();
    let s = Sensors { base_position_world: [0.0, 0.0, c.config().stand.base_height - 0.0], base_quat_wxyz: [1.0, 0.0, 0.0, 0.0], q: c.config().stand.joint_angles, ..Default::default() };
    let cmd = Command { vx: 0.5, vy: 0.0, wz: 0.0 };
    for k in 0..960 {
        let t = k as f64 / 480.0;
        c.step(t, &s, &cmd).unwrap();
        let d = c.diagnostics();
        if k % 16 == 0 && t > 0.7 { println!("t={t:.3} mpc {:?} {} {:.2}ms | wbc {:?} {} {:.2}ms", d.mpc.status, d.mpc.iterations, d.mpc.solve_time*1e3, d.wbc.status, d.wbc.iterations, d.wbc.solve_time*1e3); }
    }
}
