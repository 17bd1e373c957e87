//! `robots/<name>.toml`: the controller-side facts a URDF cannot hold.

use super::error::RobotError;
use super::NUM_JOINTS;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    pub name: String,
    /// URDF file name, relative to the TOML file's folder.
    pub urdf: String,
    pub stand: StandConfig,
    pub gait_transfer: GaitTransferConfig,
    pub contact: ContactConfig,
    pub swing: SwingConfig,
    pub trot: TrotConfig,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StandConfig {
    /// Standing joint angles (rad), FR, FL, RR, RL × hip, thigh, calf.
    pub joint_angles: [f64; NUM_JOINTS],
    /// The crouched pose the standing controller rises from (rad).
    pub crouch_joint_angles: [f64; NUM_JOINTS],
    /// Trunk-origin height above flat ground at `crouch_joint_angles`, feet touching (m).
    pub crouch_base_height: f64,
    /// Nominal trunk-origin height above flat ground at `joint_angles` (m).
    pub base_height: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GaitTransferConfig {
    /// Robot speed per dog speed ((m/s)/(m/s)), forward and sideways: what the motion-matching
    /// output's speeds are multiplied by.
    pub robot_speed_per_dog_speed: f64,
    /// Robot seconds per second of the dog's motion (s/s): the dog's footfall timing runs this
    /// many times as long on the robot (below 1: faster stepping, shorter strides).
    pub robot_seconds_per_dog_second: f64,
    /// Robot half stance width per dog half stance width scaled by the height factor (m/m): where
    /// the motion-matching footholds go sideways, before the Raibert feedback.
    pub robot_half_width_per_scaled_dog_half_width: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    pub friction_coefficient: f64,
    /// Vertical force bounds per stance foot (N).
    pub force_min: f64,
    pub force_max: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SwingConfig {
    /// Peak foot lift above the touchdown height (m).
    pub lift_height: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrotConfig {
    /// Period of the fixed-period trot gait source (s).
    pub period: f64,
}

impl RobotConfig {
    pub fn from_file(path: &Path) -> Result<Self, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parse the text of a robot TOML; `path` names it in errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, RobotError> {
        let cfg: RobotConfig = toml::from_str(text).map_err(|e| RobotError::Config {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        cfg.validate(path)?;
        Ok(cfg)
    }

    fn validate(&self, path: &Path) -> Result<(), RobotError> {
        let bad = |message: String| {
            Err(RobotError::Config {
                file: path.to_path_buf(),
                message,
            })
        };
        let c = &self.contact;
        if !(c.friction_coefficient > 0.0 && c.force_min >= 0.0 && c.force_max > c.force_min) {
            return bad(
                "contact: expected friction_coefficient > 0 and 0 <= force_min < force_max".into(),
            );
        }
        if !(self.stand.base_height > 0.0
            && self.swing.lift_height > 0.0
            && self.gait_transfer.robot_speed_per_dog_speed > 0.0
            && self.gait_transfer.robot_seconds_per_dog_second > 0.0
            && self
                .gait_transfer
                .robot_half_width_per_scaled_dog_half_width
                > 0.0
            && self.trot.period > 0.0)
        {
            return bad("expected positive stand.base_height, swing.lift_height, gait_transfer.robot_speed_per_dog_speed, gait_transfer.robot_seconds_per_dog_second, gait_transfer.robot_half_width_per_scaled_dog_half_width and trot.period".into());
        }
        if self
            .stand
            .joint_angles
            .iter()
            .chain(&self.stand.crouch_joint_angles)
            .any(|a| !a.is_finite())
        {
            return bad("stand: joint angles must be finite".into());
        }
        Ok(())
    }
}

/// A robot's two files, found by name in a robots folder.
#[derive(Debug, Clone)]
pub struct RobotFiles {
    pub urdf: PathBuf,
    pub config: PathBuf,
}

impl RobotFiles {
    /// `<dir>/<name>.toml` and the URDF it names.
    pub fn in_dir(dir: &Path, name: &str) -> Result<Self, RobotError> {
        let config = dir.join(format!("{name}.toml"));
        if !config.is_file() {
            return Err(RobotError::Config {
                file: config,
                message: format!("no such robot '{name}': expected {name}.toml in this folder (robots shipped: a1, aliengo, laikago)"),
            });
        }
        let cfg = RobotConfig::from_file(&config)?;
        Ok(RobotFiles {
            urdf: dir.join(&cfg.urdf),
            config,
        })
    }
}
