//! The FMU's parameters as the controller's settings: the robot files, the gait source, the
//! joint output, the QP solvers, the QP dump, the motion data and the tunable gains and weights.
//! Every choice is parsed by its core enum, so the names the FMU accepts are the core's.

use crate::resources;
use crate::simulation::Simulation;
use crate::status::{CallResult, Failure};
use crate::variables::{self, alternatives, vr, StringVariable};
use animal_gaits::controller::MotionData;
use animal_gaits::locomotion::JointOutput;
use animal_gaits::mpc::MpcSolver;
use animal_gaits::wbc::WbcSolver;
use animal_gaits::{Controller, ControllerSettings, GaitChoice, StandSettings};
use std::ffi::CStr;
use std::path::{Path, PathBuf};

/// The controller the parameters of `sim` describe, with the robot files from `resources`.
pub(crate) fn build_controller(
    sim: &Simulation,
    resources: Option<&Path>,
) -> CallResult<Controller> {
    let robot = sim.string(vr::ROBOT).to_owned();
    let robots_dir = robots_dir(resources)?;
    if !robots_dir.join(format!("{robot}.toml")).is_file() {
        return Err(Failure::error(format!(
            "robot \"{robot}\" not found in {} (available: {})",
            robots_dir.display(),
            resources::available_robots(&robots_dir).join(", ")
        )));
    }
    let settings = controller_settings(sim, resources)?;
    let mut controller =
        Controller::load_with_settings(&robots_dir, &robot, settings).map_err(|e| {
            Failure::error(format!(
                "cannot build the controller for robot \"{robot}\": {e}"
            ))
        })?;
    apply_tunables(&mut controller, &sim.reals)?;
    Ok(controller)
}

/// Everything but the tunables, which [`apply_tunables`] hands over.
fn controller_settings(
    sim: &Simulation,
    resources: Option<&Path>,
) -> CallResult<ControllerSettings> {
    let stand = StandSettings {
        bandwidth: sim.reals[vr::STAND_BANDWIDTH as usize],
        damping_ratio: sim.reals[vr::STAND_DAMPING_RATIO as usize],
        rise_time: sim.reals[vr::STAND_RISE_TIME as usize],
        start_delay: sim.reals[vr::LOCOMOTION_START_DELAY as usize],
    };
    let gait = parse_choice(sim, &variables::GAIT, GaitChoice::parse)?;
    let joint_output = parse_choice(sim, &variables::JOINT_OUTPUT, JointOutput::parse)?;
    let wbc_solver = parse_choice(sim, &variables::WBC_SOLVER, WbcSolver::parse)?;
    let mpc_solver = parse_choice(sim, &variables::MPC_SOLVER, MpcSolver::parse)?;
    let dump = sim.string(vr::QP_DUMP_DIR);
    let qp_dump_dir = (!dump.is_empty()).then(|| PathBuf::from(dump));
    let motion = if gait == GaitChoice::MotionMatching {
        Some(motion_data(sim, resources)?)
    } else {
        None
    };
    Ok(ControllerSettings {
        stand,
        gait,
        joint_output,
        wbc_solver,
        mpc_solver,
        qp_dump_dir,
        motion,
    })
}

/// The tunable parameters' values handed to the controller (checked against their ranges there).
pub(crate) fn apply_tunables(
    controller: &mut Controller,
    reals: &[f64; vr::N_REALS],
) -> CallResult {
    let at = |v: u32| reals[v as usize];
    controller
        .set_stand_gains(at(vr::STAND_BANDWIDTH), at(vr::STAND_DAMPING_RATIO))
        .map_err(|e| Failure::error(e.to_string()))?;
    controller
        .set_wbc_weights(animal_gaits::wbc::WbcWeights {
            base: at(vr::WBC_WEIGHT_BASE),
            swing: at(vr::WBC_WEIGHT_SWING),
            force: at(vr::WBC_WEIGHT_FORCE),
            ..Default::default()
        })
        .map_err(|e| Failure::error(e.to_string()))
}

/// The choice that the value of `variable` names, or an error naming the parameter and what it
/// accepts: `name = "value": expected a or b`.
fn parse_choice<T>(
    sim: &Simulation,
    variable: &StringVariable,
    parse: fn(&str) -> Option<T>,
) -> CallResult<T> {
    let value = sim.string(variable.vr);
    parse(value).ok_or_else(|| {
        Failure::error(format!(
            "{} = \"{value}\": expected {}",
            variable.name,
            alternatives(&variable.choice_names())
        ))
    })
}

/// `resources/robots`, where the robot files are.
pub(crate) fn robots_dir(resources: Option<&Path>) -> CallResult<PathBuf> {
    let Some(resources) = resources else {
        return Err(Failure::error(
            "no resource location: fmi2Instantiate got NULL for fmuResourceLocation and there is no resources \
             folder next to the binary, so the robot files cannot be found",
        ));
    };
    let dir = resources::robots_dir(resources);
    if !dir.is_dir() {
        return Err(Failure::error(format!(
            "the robot files are missing: {} is not a folder",
            dir.display()
        )));
    }
    Ok(dir)
}

/// A value of `robot` is a robot name and, if the packed files can be found now, one of them
/// (otherwise it is checked at initialization).
pub(crate) fn check_robot(value: &CStr, resources: Option<&Path>) -> CallResult {
    let name = value.to_str().unwrap_or("");
    if !resources::is_valid_robot_name(name) {
        return Err(Failure::error(format!(
            "robot = \"{}\" rejected: expected a robot name (letters, digits, '_', '-')",
            value.to_string_lossy()
        )));
    }
    if let Some(resources) = resources {
        let dir = resources::robots_dir(resources);
        let available = resources::available_robots(&dir);
        if dir.is_dir() && !available.iter().any(|r| r == name) {
            return Err(Failure::error(format!(
                "robot = \"{name}\" rejected: no such robot in {} (available: {})",
                dir.display(),
                available.join(", ")
            )));
        }
    }
    Ok(())
}

/// The motion-matching planner's motion: `mocap_dir` (a clip folder or a saved database), or
/// the default database packed in resources/motion/.
fn motion_data(sim: &Simulation, resources: Option<&Path>) -> CallResult<MotionData> {
    let dir = sim.string(vr::MOCAP_DIR);
    if dir.is_empty() {
        let Some(resources) = resources else {
            return Err(Failure::error("gait motion_matching: mocap_dir is empty and there is no resource location for the packed default motion"));
        };
        let db = resources::default_motion_database(resources);
        if !db.is_file() {
            return Err(Failure::error(format!(
                "gait motion_matching: the packed default motion {} is missing",
                db.display()
            )));
        }
        return Ok(MotionData::Database(db));
    }
    let path = PathBuf::from(dir);
    if path.is_file() {
        return Ok(MotionData::Database(path));
    }
    if !path.is_dir() {
        return Err(Failure::error(format!(
            "mocap_dir = \"{dir}\": no such folder or database file"
        )));
    }
    let manifest = sim.string(vr::MOCAP_MANIFEST);
    Ok(MotionData::Clips {
        dir: path,
        manifest: (!manifest.is_empty()).then(|| PathBuf::from(manifest)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each choice parameter lists exactly its enum's names, and its start value is one.
    #[test]
    fn choice_parameters_offer_exactly_their_enums_names() {
        let sorted = |names: &[&'static str]| {
            let mut v = names.to_vec();
            v.sort_unstable();
            v
        };
        for (variable, names) in [
            (&variables::GAIT, &GaitChoice::NAMES[..]),
            (&variables::JOINT_OUTPUT, &JointOutput::NAMES[..]),
            (&variables::WBC_SOLVER, &WbcSolver::NAMES[..]),
            (&variables::MPC_SOLVER, &MpcSolver::NAMES[..]),
        ] {
            assert_eq!(
                sorted(&variable.choice_names()),
                sorted(names),
                "{}",
                variable.name
            );
            assert!(names.contains(&variable.start), "{}", variable.name);
        }
        let choices = variables::STRING_VARIABLES
            .iter()
            .filter(|s| !s.choices.is_empty());
        assert_eq!(
            choices.count(),
            4,
            "a new choice parameter needs a row above"
        );
    }

    #[test]
    fn an_unknown_choice_names_the_accepted_ones() {
        let mut sim = Simulation::new();
        sim.strings[vr::GAIT as usize] = c"gallop".to_owned();
        let err = parse_choice(&sim, &variables::GAIT, GaitChoice::parse).unwrap_err();
        assert_eq!(
            err.message,
            "gait = \"gallop\": expected motion_matching, trot or stand"
        );
    }
}
