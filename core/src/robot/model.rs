//! The kinematic tree of a quadruped, built from a URDF: a floating trunk and four legs of three
//! revolute joints each. Links on fixed joints are merged into the moving body that carries them,
//! and their frames are kept as named frames (the feet among them).

use super::error::RobotError;
use super::spatial::SpatialInertia;
use super::urdf::{read_urdf, JointType, Limit, Origin, Urdf};
use super::{LEG_JOINT_PARTS, LEG_NAMES, NUM_BODIES, NUM_JOINTS, NUM_LEGS};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Standard gravity (m/s²), pointing along world −z. The one place this constant is written.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// A frame fixed to a moving body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFrame {
    pub name: String,
    pub body: usize,
    /// Pose of the frame in the body frame.
    pub pose: Origin,
}

/// Body 0 is the trunk; body `1 + 3*leg + part` is that leg's hip, thigh or calf, moved by
/// joint `3*leg + part` (velocity index `6 + 3*leg + part`).
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub name: String,
    pub source: PathBuf,
    pub body_names: Vec<String>,
    pub joint_names: Vec<String>,
    /// Parent body of each body (`parent[0]` is unused: the trunk floats).
    pub parent: [usize; NUM_BODIES],
    /// Pose of each body's joint frame in its parent body's frame at zero joint angle.
    pub joint_origin: [Origin; NUM_BODIES],
    /// Joint axis of each body, a unit vector in its own frame (unused for the trunk).
    pub axis: [Vector3<f64>; NUM_BODIES],
    /// Spatial inertia of each body, fixed children merged in, about the body's frame origin.
    pub inertia: [SpatialInertia; NUM_BODIES],
    pub limits: [Limit; NUM_JOINTS],
    /// The `<LEG>_foot` frames, in leg order.
    pub feet: [BodyFrame; NUM_LEGS],
    /// The feet's contact sphere radius (m): the largest of the `<LEG>_foot` links' `<collision>`
    /// spheres, whose centres the foot frames are; `None` if a foot link has no sphere.
    pub foot_radius: Option<f64>,
    /// Every link's frame (moving bodies and merged fixed links), by name.
    pub frames: Vec<BodyFrame>,
    pub total_mass: f64,
    /// Gravity in world coordinates.
    pub gravity: Vector3<f64>,
}

/// Index of the body moved by joint `j` (0..12).
#[inline]
pub const fn body_of_joint(j: usize) -> usize {
    1 + j
}

impl RobotModel {
    pub fn from_urdf_file(path: &Path) -> Result<Self, RobotError> {
        let urdf = read_urdf(path)?;
        Self::from_urdf(&urdf)
    }

    pub fn from_urdf(u: &Urdf) -> Result<Self, RobotError> {
        // Every link but the world link must carry mass: a link without <inertial> is almost always
        // a mistake, and engines disagree on what it means (MuJoCo gives it mass from its geometry).
        for link in &u.links {
            if link.name != "world" && link.inertial.is_none() {
                return Err(RobotError::structure(
                    u.at(link.line),
                    format!("link '{}' has no <inertial>: expected <inertial> with <mass> and <inertia> on every link", link.name),
                ));
            }
        }
        for j in &u.joints {
            match j.kind {
                JointType::Continuous => {
                    return Err(RobotError::structure(
                        u.at(j.line),
                        format!("joint '{}' is 'continuous': expected 'revolute' with position limits (Pinocchio gives continuous joints two coordinates)", j.name),
                    ))
                }
                JointType::Prismatic | JointType::Planar => {
                    return Err(RobotError::structure(
                        u.at(j.line),
                        format!("joint '{}' has type {:?}: expected only revolute leg joints, fixed joints and one floating base", j.name, j.kind),
                    ))
                }
                _ => {}
            }
        }
        let expected: Vec<String> = LEG_NAMES
            .iter()
            .flat_map(|leg| {
                LEG_JOINT_PARTS
                    .iter()
                    .map(move |part| format!("{leg}_{part}_joint"))
            })
            .collect();
        for j in u.joints.iter().filter(|j| j.kind == JointType::Revolute) {
            if !expected.contains(&j.name) {
                return Err(RobotError::structure(
                    u.at(j.line),
                    format!("unknown joint '{}': expected the revolute joints to be exactly <LEG>_{{hip,thigh,calf}}_joint for LEG in FR, FL, RR, RL", j.name),
                ));
            }
        }

        // The root: either a parentless trunk, or a 'world' link with one floating joint to the trunk.
        let is_child = |name: &str| u.joints.iter().any(|j| j.child == name);
        let roots: Vec<_> = u.links.iter().filter(|l| !is_child(&l.name)).collect();
        if roots.len() != 1 {
            let names: Vec<_> = roots.iter().map(|l| l.name.as_str()).collect();
            return Err(RobotError::structure(
                u.at(u.robot_line),
                format!(
                    "expected exactly one root link, found {}: {:?}",
                    roots.len(),
                    names
                ),
            ));
        }
        let trunk_name = if roots[0].name == "world" {
            let fj: Vec<_> = u.child_joints("world").collect();
            if fj.len() != 1 || fj[0].kind != JointType::Floating {
                return Err(RobotError::structure(
                    u.at(roots[0].line),
                    "link 'world' must have exactly one child joint, of type 'floating', to the trunk",
                ));
            }
            fj[0].child.clone()
        } else {
            roots[0].name.clone()
        };
        if let Some(j) = u
            .joints
            .iter()
            .find(|j| j.kind == JointType::Floating && j.parent != "world")
        {
            return Err(RobotError::structure(
                u.at(j.line),
                format!(
                    "joint '{}': a floating joint is allowed only from 'world' to the trunk",
                    j.name
                ),
            ));
        }

        let mut body_names = vec![trunk_name.clone()];
        let mut parent = [0usize; NUM_BODIES];
        let mut joint_origin = [Origin::identity(); NUM_BODIES];
        let mut axis = [Vector3::zeros(); NUM_BODIES];
        let mut limits: Vec<Limit> = Vec::with_capacity(NUM_JOINTS);
        let mut joint_names = Vec::with_capacity(NUM_JOINTS);
        for (leg_index, leg) in LEG_NAMES.iter().enumerate() {
            let mut parent_link = trunk_name.clone();
            for (part_index, part) in LEG_JOINT_PARTS.iter().enumerate() {
                let jname = format!("{leg}_{part}_joint");
                let j = u.joint(&jname).ok_or_else(|| {
                    RobotError::structure(
                        u.at(u.robot_line),
                        format!("missing joint '{jname}': expected the 4-leg tree trunk -> <LEG>_hip_joint -> <LEG>_thigh_joint -> <LEG>_calf_joint for LEG in FR, FL, RR, RL"),
                    )
                })?;
                if j.kind != JointType::Revolute {
                    return Err(RobotError::structure(
                        u.at(j.line),
                        format!("joint '{jname}' has type {:?}: expected 'revolute'", j.kind),
                    ));
                }
                if j.parent != parent_link {
                    return Err(RobotError::structure(
                        u.at(j.line),
                        format!(
                            "joint '{jname}' has parent link '{}': expected '{parent_link}'",
                            j.parent
                        ),
                    ));
                }
                let limit = j.limit.clone().ok_or_else(|| {
                    RobotError::structure(
                        u.at(j.line),
                        format!("joint '{jname}' has no <limit lower upper effort velocity>"),
                    )
                })?;
                if limit.lower >= limit.upper || limit.effort <= 0.0 || limit.velocity <= 0.0 {
                    return Err(RobotError::structure(
                        u.at(j.line),
                        format!("joint '{jname}': expected lower < upper and positive effort and velocity limits"),
                    ));
                }
                let b = body_names.len();
                parent[b] = if part_index == 0 { 0 } else { b - 1 };
                joint_origin[b] = j.origin;
                axis[b] = j.axis;
                body_names.push(j.child.clone());
                joint_names.push(jname);
                limits.push(limit);
                parent_link = j.child.clone();
                debug_assert_eq!(b, 1 + 3 * leg_index + part_index);
            }
        }

        // Attach every link to its moving body, merging fixed children (depth-first from each body).
        let mut inertia = [SpatialInertia::zero(); NUM_BODIES];
        let mut frames = Vec::new();
        for (b, bname) in body_names.iter().enumerate() {
            let mut stack = vec![(bname.clone(), Origin::identity())];
            while let Some((lname, pose)) = stack.pop() {
                let link = u.link(&lname).expect("links were checked to exist");
                let inl = link.inertial.as_ref().expect("inertials were checked");
                let local = SpatialInertia::from_com(
                    inl.mass,
                    &inl.origin.translation,
                    &(inl.origin.rotation * inl.inertia * inl.origin.rotation.transpose()),
                );
                inertia[b] =
                    inertia[b] + local.expressed_in_parent(&pose.rotation, &pose.translation);
                frames.push(BodyFrame {
                    name: lname.clone(),
                    body: b,
                    pose,
                });
                for j in u.child_joints(&lname) {
                    match j.kind {
                        JointType::Fixed => stack.push((j.child.clone(), pose.compose(&j.origin))),
                        JointType::Revolute if body_names.contains(&j.child) => {}
                        _ => {
                            return Err(RobotError::structure(
                                u.at(j.line),
                                format!("joint '{}' of type {:?} under link '{lname}' is not part of the expected 4-leg tree", j.name, j.kind),
                            ))
                        }
                    }
                }
            }
        }
        let mut feet = Vec::with_capacity(NUM_LEGS);
        for (leg_index, leg) in LEG_NAMES.iter().enumerate() {
            let fname = format!("{leg}_foot");
            let calf = 1 + 3 * leg_index + 2;
            let f = frames
                .iter()
                .find(|f| f.name == fname)
                .cloned()
                .ok_or_else(|| {
                    RobotError::structure(
                        u.at(u.robot_line),
                        format!(
                            "missing link '{fname}': expected a foot link fixed to '{}'",
                            body_names[calf]
                        ),
                    )
                })?;
            if f.body != calf {
                return Err(RobotError::structure(
                    u.at(u.link(&fname).map(|l| l.line).unwrap_or(u.robot_line)),
                    format!(
                        "link '{fname}' is attached to '{}': expected it fixed to '{}'",
                        body_names[f.body], body_names[calf]
                    ),
                ));
            }
            feet.push(f);
        }
        let total_mass = inertia.iter().map(|i| i.mass).sum();
        let foot_radius = LEG_NAMES
            .iter()
            .map(|leg| {
                u.link(&format!("{leg}_foot"))
                    .and_then(|l| l.collision_sphere_radius)
            })
            .try_fold(0.0f64, |r, leg| leg.map(|l| r.max(l)));
        Ok(RobotModel {
            name: u.robot_name.clone(),
            source: u.file.clone(),
            body_names,
            joint_names,
            parent,
            joint_origin,
            axis,
            inertia,
            limits: limits.try_into().expect("12 limits"),
            feet: feet.try_into().expect("4 feet"),
            foot_radius,
            frames,
            total_mass,
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        })
    }

    pub fn frame(&self, name: &str) -> Option<&BodyFrame> {
        self.frames.iter().find(|f| f.name == name)
    }
}
