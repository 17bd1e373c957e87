//! The skeleton of a BVH file in the project's world frame, and its forward kinematics.
//!
//! **Units and axes.** BVH values are centimetres ([`BVH_UNIT_M`]) in a Y-up frame. They are mapped
//! to the project's z-up world by the proper rotation `C = Rx(+90°)`:
//! `(x, y, z)_bvh -> (x, -z, y)_world`. BVH X stays world x, BVH up (Y) becomes world z and
//! BVH Z becomes world -y. A rotation about a BVH axis becomes the rotation by the same angle
//! about the mapped axis (`R_world = C·R_bvh·Cᵀ`), so a joint's Euler channels are applied, in the
//! order the file lists them, about world-mapped axes: Xrotation about +x, Yrotation about +z,
//! Zrotation about -y. With this mapping the MANN heading formula `atan2(-f_z, f_x)` (BVH) is the
//! ordinary yaw `atan2(f_y, f_x)` (world), positive counter-clockwise seen from above.
//!
//! **Root OFFSET quirk.** In the MANN clips the root position channels are already absolute and the
//! ROOT OFFSET differs per capture session; adding it would lift the dog by up to 0.5 m. So the
//! ROOT OFFSET is ignored whenever the root has position channels (it is used as a constant root
//! position only when it has none). All other OFFSETs and the End Site offsets are used, in metres.
//!
//! **Key points.** The four feet are the End Sites of `RightHand` (FR), `LeftHand` (FL),
//! `RightFoot` (RR) and `LeftFoot` (RL), in the project's leg order. The *trunk centre* is the
//! midpoint of the hip joints (`LeftUpLeg`, `RightUpLeg`) and shoulder joints (`LeftArm`,
//! `RightArm`); the *heading* is the yaw of the spine vector from the hip-joint midpoint to the
//! shoulder-joint midpoint (steadier than the pelvis yaw, which wobbles 7–16° with the gait).

use super::bvh::{Bvh, Channel};
use super::MocapError;
use crate::robot::NUM_LEGS;
use nalgebra::{Unit, UnitQuaternion, Vector3};

/// Metres per BVH unit (the MANN clips are in centimetres).
pub const BVH_UNIT_M: f64 = 0.01;

/// Joints whose End Site is the foot, in the project's leg order FR, FL, RR, RL.
pub const FOOT_JOINTS: [&str; NUM_LEGS] = ["RightHand", "LeftHand", "RightFoot", "LeftFoot"];
/// Hip joints (right, left) and shoulder joints (right, left) that define trunk centre and heading.
pub const HIP_JOINTS: [&str; 2] = ["RightUpLeg", "LeftUpLeg"];
pub const SHOULDER_JOINTS: [&str; 2] = ["RightArm", "LeftArm"];

/// Map a BVH-frame vector (file units) to the world frame in metres.
pub fn bvh_to_world(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], -v[2], v[1]) * BVH_UNIT_M
}

/// The world axis a BVH rotation channel turns about.
fn world_axis(channel: Channel) -> Unit<Vector3<f64>> {
    match channel.axis() {
        0 => Vector3::x_axis(),
        1 => Vector3::z_axis(),
        _ => -Vector3::y_axis(),
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonJoint {
    pub name: String,
    pub parent: Option<usize>,
    /// Offset from the parent joint, world axes, metres (zero for the root: see the quirk above).
    pub offset: Vector3<f64>,
    /// Rotation channels in file order: (index in the motion row, world axis).
    pub rotation_channels: Vec<(usize, Channel)>,
    /// End Site offset, world axes, metres.
    pub end_site: Option<Vector3<f64>>,
}

/// Indices of the joints the planner needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyJoints {
    /// Joints whose End Site is the foot, FR, FL, RR, RL.
    pub feet: [usize; NUM_LEGS],
    pub hips: [usize; 2],
    pub shoulders: [usize; 2],
}

/// A skeleton in world axes and metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    pub joints: Vec<SkeletonJoint>,
    /// Motion-row indices of the root X, Y, Z position channels (BVH axes), if present.
    pub root_position_channels: Option<[usize; 3]>,
    /// The root position used when the root has no position channels (world, m).
    pub root_rest_position: Vector3<f64>,
    pub num_channels: usize,
    pub key: KeyJoints,
}

/// World positions of the points the planner uses, for one pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KeyPoints {
    /// Feet (End Sites), FR, FL, RR, RL (m).
    pub feet: [Vector3<f64>; NUM_LEGS],
    /// The root (Hips) joint (m).
    pub root: Vector3<f64>,
    /// Midpoint of the hip and shoulder joints (m).
    pub trunk_centre: Vector3<f64>,
    /// Yaw of the spine vector (rad), in (-π, π].
    pub heading: f64,
}

crate::snapshot::snapshot_fields!(KeyPoints {
    feet,
    root,
    trunk_centre,
    heading,
});

impl Skeleton {
    /// The skeleton of a parsed file; fails if it lacks the joints the planner needs, or animates
    /// positions of a joint other than the root.
    pub fn from_bvh(bvh: &Bvh) -> Result<Skeleton, MocapError> {
        let mut joints = Vec::with_capacity(bvh.joints.len());
        let mut root_position_channels = None;
        let mut root_rest_position = Vector3::zeros();
        for (i, j) in bvh.joints.iter().enumerate() {
            let mut rot = Vec::new();
            let mut pos = [None; 3];
            for (k, &c) in j.channels.iter().enumerate() {
                if c.is_rotation() {
                    rot.push((j.first_channel + k, c));
                } else {
                    pos[c.axis()] = Some(j.first_channel + k);
                }
            }
            let has_pos = pos.iter().any(|p| p.is_some());
            if i == 0 {
                if has_pos {
                    match pos {
                        [Some(x), Some(y), Some(z)] => root_position_channels = Some([x, y, z]),
                        _ => {
                            return Err(MocapError::Skeleton {
                                file: bvh.file.clone(),
                                message: format!(
                                "line {}: root '{}' must have all three position channels or none",
                                j.line, j.name
                            ),
                            })
                        }
                    }
                } else {
                    root_rest_position = bvh_to_world(j.offset);
                }
            } else if has_pos {
                return Err(MocapError::Skeleton {
                    file: bvh.file.clone(),
                    message: format!(
                        "line {}: joint '{}' has position channels; only the root may",
                        j.line, j.name
                    ),
                });
            }
            joints.push(SkeletonJoint {
                name: j.name.clone(),
                parent: j.parent,
                offset: if i == 0 {
                    Vector3::zeros()
                } else {
                    bvh_to_world(j.offset)
                },
                rotation_channels: rot,
                end_site: j.end_site.map(bvh_to_world),
            });
        }
        Skeleton::new(
            joints,
            root_position_channels,
            root_rest_position,
            bvh.num_channels,
            &bvh.file,
        )
    }

    /// A skeleton from its parts; finds the key joints (`file` is for the error message).
    pub fn new(
        joints: Vec<SkeletonJoint>,
        root_position_channels: Option<[usize; 3]>,
        root_rest_position: Vector3<f64>,
        num_channels: usize,
        file: &std::path::Path,
    ) -> Result<Skeleton, MocapError> {
        let find = |name: &str, needs_site: bool| -> Result<usize, MocapError> {
            let i = joints
                .iter()
                .position(|j| j.name == name)
                .ok_or_else(|| MocapError::Skeleton {
                    file: file.to_path_buf(),
                    message: format!("no joint named '{name}' (the planner needs the feet {FOOT_JOINTS:?}, hips {HIP_JOINTS:?} and shoulders {SHOULDER_JOINTS:?})"),
                })?;
            if needs_site && joints[i].end_site.is_none() {
                return Err(MocapError::Skeleton {
                    file: file.to_path_buf(),
                    message: format!("joint '{name}' has no End Site (the foot is its End Site)"),
                });
            }
            Ok(i)
        };
        let key = KeyJoints {
            feet: [
                find(FOOT_JOINTS[0], true)?,
                find(FOOT_JOINTS[1], true)?,
                find(FOOT_JOINTS[2], true)?,
                find(FOOT_JOINTS[3], true)?,
            ],
            hips: [find(HIP_JOINTS[0], false)?, find(HIP_JOINTS[1], false)?],
            shoulders: [
                find(SHOULDER_JOINTS[0], false)?,
                find(SHOULDER_JOINTS[1], false)?,
            ],
        };
        for (i, j) in joints.iter().enumerate() {
            let ok = match j.parent {
                None => i == 0,
                Some(p) => p < i,
            };
            if !ok {
                return Err(MocapError::Skeleton {
                    file: file.to_path_buf(),
                    message: format!("joint '{}' is not ordered after its parent", j.name),
                });
            }
        }
        Ok(Skeleton {
            joints,
            root_position_channels,
            root_rest_position,
            num_channels,
            key,
        })
    }

    pub fn num_joints(&self) -> usize {
        self.joints.len()
    }

    /// Whether `other` has the same joints, hierarchy, channel layout and bone offsets
    /// (tolerance 1e-6 m; the root offset is not compared, see the quirk). Err says what differs.
    pub fn check_same_layout(&self, other: &Skeleton) -> Result<(), String> {
        if self.joints.len() != other.joints.len() {
            return Err(format!(
                "{} joints instead of {}",
                other.joints.len(),
                self.joints.len()
            ));
        }
        if self.num_channels != other.num_channels
            || self.root_position_channels != other.root_position_channels
        {
            return Err(format!(
                "{} channels per frame instead of {}",
                other.num_channels, self.num_channels
            ));
        }
        for (a, b) in self.joints.iter().zip(&other.joints) {
            if a.name != b.name {
                return Err(format!(
                    "joint '{}' where '{}' was expected",
                    b.name, a.name
                ));
            }
            if a.parent != b.parent {
                return Err(format!("joint '{}' has a different parent", a.name));
            }
            if a.rotation_channels != b.rotation_channels {
                return Err(format!("joint '{}' has different channels", a.name));
            }
            if (a.offset - b.offset).amax() > 1e-6 {
                return Err(format!(
                    "joint '{}' has OFFSET {:?} m instead of {:?} m",
                    a.name,
                    b.offset.as_slice(),
                    a.offset.as_slice()
                ));
            }
            match (a.end_site, b.end_site) {
                (None, None) => {}
                (Some(x), Some(y)) if (x - y).amax() <= 1e-6 => {}
                _ => return Err(format!("joint '{}' has a different End Site", a.name)),
            }
        }
        Ok(())
    }

    /// Root position (world, m) and local joint rotations (world axes; the root's is its global
    /// orientation) of one motion row.
    pub fn pose_from_row(
        &self,
        row: &[f64],
        root_position: &mut Vector3<f64>,
        rotations: &mut [UnitQuaternion<f64>],
    ) {
        *root_position = match self.root_position_channels {
            Some([x, y, z]) => bvh_to_world([row[x], row[y], row[z]]),
            None => self.root_rest_position,
        };
        for (j, q) in self.joints.iter().zip(rotations.iter_mut()) {
            let mut r = UnitQuaternion::identity();
            for &(k, c) in &j.rotation_channels {
                r *= UnitQuaternion::from_axis_angle(&world_axis(c), row[k].to_radians());
            }
            *q = r;
        }
    }

    /// Forward kinematics: global joint positions and orientations from a pose.
    pub fn forward_kinematics(
        &self,
        root_position: &Vector3<f64>,
        rotations: &[UnitQuaternion<f64>],
        positions: &mut [Vector3<f64>],
        orientations: &mut [UnitQuaternion<f64>],
    ) {
        for (i, j) in self.joints.iter().enumerate() {
            match j.parent {
                None => {
                    positions[i] = *root_position;
                    orientations[i] = rotations[i];
                }
                Some(p) => {
                    positions[i] = positions[p] + orientations[p] * j.offset;
                    orientations[i] = orientations[p] * rotations[i];
                }
            }
        }
    }

    /// The key points from the output of [`Self::forward_kinematics`].
    pub fn key_points(
        &self,
        positions: &[Vector3<f64>],
        orientations: &[UnitQuaternion<f64>],
    ) -> KeyPoints {
        let k = &self.key;
        let site = |j: usize| {
            positions[j] + orientations[j] * self.joints[j].end_site.unwrap_or_else(Vector3::zeros)
        };
        let hip_mid = 0.5 * (positions[k.hips[0]] + positions[k.hips[1]]);
        let shoulder_mid = 0.5 * (positions[k.shoulders[0]] + positions[k.shoulders[1]]);
        let spine = shoulder_mid - hip_mid;
        KeyPoints {
            feet: [
                site(k.feet[0]),
                site(k.feet[1]),
                site(k.feet[2]),
                site(k.feet[3]),
            ],
            root: positions[0],
            trunk_centre: 0.5 * (hip_mid + shoulder_mid),
            heading: spine.y.atan2(spine.x),
        }
    }
}

/// Reusable buffers for forward kinematics of one skeleton (no allocation per call).
#[derive(Debug, Clone)]
pub struct FkScratch {
    pub positions: Vec<Vector3<f64>>,
    pub orientations: Vec<UnitQuaternion<f64>>,
}

impl FkScratch {
    pub fn new(num_joints: usize) -> Self {
        FkScratch {
            positions: vec![Vector3::zeros(); num_joints],
            orientations: vec![UnitQuaternion::identity(); num_joints],
        }
    }

    /// Forward kinematics of a pose, then its key points.
    pub fn key_points(
        &mut self,
        skeleton: &Skeleton,
        root_position: &Vector3<f64>,
        rotations: &[UnitQuaternion<f64>],
    ) -> KeyPoints {
        skeleton.forward_kinematics(
            root_position,
            rotations,
            &mut self.positions,
            &mut self.orientations,
        );
        skeleton.key_points(&self.positions, &self.orientations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_mapping_is_a_proper_rotation() {
        // BVH up (Y) is world z; BVH X stays x; BVH Z (dog's left in MANN when forward is -X) is -y.
        assert_eq!(bvh_to_world([0.0, 100.0, 0.0]), Vector3::new(0.0, 0.0, 1.0));
        assert_eq!(
            bvh_to_world([0.0, 0.0, 100.0]),
            Vector3::new(0.0, -1.0, 0.0)
        );
        let x = bvh_to_world([100.0, 0.0, 0.0]);
        let y = bvh_to_world([0.0, 100.0, 0.0]);
        let z = bvh_to_world([0.0, 0.0, 100.0]);
        assert!(
            (x.cross(&y) - z).norm() < 1e-12,
            "mapping must keep handedness"
        );
    }

    #[test]
    fn channel_rotation_matches_conjugation() {
        // R_world = C R_bvh Cᵀ for each axis: rotating the BVH vector then mapping equals mapping
        // then rotating about the mapped axis.
        let v = [3.0, -2.0, 5.0];
        for (axis, c) in [
            (Vector3::x_axis(), Channel::Xrotation),
            (Vector3::y_axis(), Channel::Yrotation),
            (Vector3::z_axis(), Channel::Zrotation),
        ] {
            let rb = UnitQuaternion::from_axis_angle(&axis, 0.7);
            let vb = rb * Vector3::new(v[0], v[1], v[2]);
            let lhs = bvh_to_world([vb.x, vb.y, vb.z]);
            let rw = UnitQuaternion::from_axis_angle(&world_axis(c), 0.7);
            let rhs = rw * bvh_to_world(v);
            assert!((lhs - rhs).norm() < 1e-12);
        }
    }
}
