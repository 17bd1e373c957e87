//! A robot held at its standing pose (sensors frozen, no physics): the open-loop locomotion tests
//! and benches drive the controller with it.
#![allow(dead_code)]

use animal_gaits::{Controller, ControllerSettings, GaitChoice, Sensors, StandSettings};
use std::path::{Path, PathBuf};

pub fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

/// The default settings with a 0.2 s rise, so that `gait` starts early.
pub fn quick_rise(gait: GaitChoice) -> ControllerSettings {
    ControllerSettings {
        stand: StandSettings {
            rise_time: 0.2,
            ..Default::default()
        },
        gait,
        ..Default::default()
    }
}

/// At rest in the standing pose: trunk level at the standing height above the world origin,
/// joints at the standing angles, every velocity zero.
pub fn standing_sensors(c: &Controller) -> Sensors {
    Sensors {
        base_position_world: [0.0, 0.0, c.config().stand.base_height],
        base_quat_wxyz: [1.0, 0.0, 0.0, 0.0],
        q: c.config().stand.joint_angles,
        ..Default::default()
    }
}
