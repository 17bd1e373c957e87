//! A small URDF reader (links, joints, inertials, origins, axes, limits) that keeps line numbers.
//!
//! Why not `urdf-rs`: it fills a missing `<inertial>` with zeros by serde default, so "a link
//! with no inertial" cannot be told from a massless one, and it drops source positions, so its
//! errors cannot name the line. Errors here always name the file, the line and what was expected.

use super::error::{Location, RobotError};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::path::{Path, PathBuf};

/// A rigid transform from a child frame to its parent frame: `x_parent = rotation * x_child + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Origin {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Origin {
    pub fn identity() -> Self {
        Origin {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }
    /// Composition: `self` maps B->A, `other` maps C->B; the result maps C->A.
    pub fn compose(&self, other: &Origin) -> Origin {
        Origin {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Pose of the inertial (COM) frame in the link frame.
    pub origin: Origin,
    pub mass: f64,
    /// Rotational inertia about the COM, in the inertial frame's axes.
    pub inertia: Matrix3<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub name: String,
    pub inertial: Option<Inertial>,
    /// Radius (m) of the link's first `<collision>` sphere, if it has one (a foot's).
    pub collision_sphere_radius: Option<f64>,
    pub line: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    pub parent: String,
    pub child: String,
    /// Pose of the joint (= child link) frame in the parent link frame at zero joint angle.
    pub origin: Origin,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    pub limit: Option<Limit>,
    pub line: u32,
}

#[derive(Debug, Clone)]
pub struct Urdf {
    pub file: PathBuf,
    pub robot_name: String,
    pub robot_line: u32,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

impl Urdf {
    pub fn at(&self, line: u32) -> Location {
        Location {
            file: self.file.clone(),
            line,
        }
    }
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.links.iter().find(|l| l.name == name)
    }
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }
    /// Joints whose parent is `link`, in file order.
    pub fn child_joints<'a>(&'a self, link: &'a str) -> impl Iterator<Item = &'a Joint> + 'a {
        self.joints.iter().filter(move |j| j.parent == link)
    }
}

/// Read and parse a URDF file.
pub fn read_urdf(path: &Path) -> Result<Urdf, RobotError> {
    let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_urdf(&text, path)
}

/// Parse URDF text; `file` is used in error messages only.
pub fn parse_urdf(text: &str, file: &Path) -> Result<Urdf, RobotError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| RobotError::NotXml {
        file: file.to_path_buf(),
        line: e.pos().row,
        message: e.to_string(),
    })?;
    let p = Parser { doc: &doc, file };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(p.err(
            root,
            format!(
                "expected a <robot> root element, found <{}>",
                root.tag_name().name()
            ),
        ));
    }
    let robot_name = p.attr(root, "name")?.to_string();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in root.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => links.push(p.link(node)?),
            "joint" => joints.push(p.joint(node)?),
            _ => {} // transmissions, gazebo/drake extensions, materials: not needed by the model
        }
    }
    for (i, l) in links.iter().enumerate() {
        if links[..i].iter().any(|o| o.name == l.name) {
            return Err(RobotError::urdf(
                p.loc_line(l.line),
                format!("duplicate link name '{}'", l.name),
            ));
        }
    }
    for (i, j) in joints.iter().enumerate() {
        if joints[..i].iter().any(|o| o.name == j.name) {
            return Err(RobotError::urdf(
                p.loc_line(j.line),
                format!("duplicate joint name '{}'", j.name),
            ));
        }
        for (role, name) in [("parent", &j.parent), ("child", &j.child)] {
            if !links.iter().any(|l| &l.name == name) {
                return Err(RobotError::urdf(
                    p.loc_line(j.line),
                    format!(
                        "joint '{}' names {role} link '{name}', which is not defined",
                        j.name
                    ),
                ));
            }
        }
    }
    Ok(Urdf {
        file: file.to_path_buf(),
        robot_name,
        robot_line: p.line(root),
        links,
        joints,
    })
}

struct Parser<'a, 'input> {
    doc: &'a roxmltree::Document<'input>,
    file: &'a Path,
}

type Node<'a, 'input> = roxmltree::Node<'a, 'input>;

impl<'a, 'input> Parser<'a, 'input> {
    fn line(&self, node: Node) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }
    fn loc_line(&self, line: u32) -> Location {
        Location {
            file: self.file.to_path_buf(),
            line,
        }
    }
    fn err(&self, node: Node, message: String) -> RobotError {
        RobotError::urdf(self.loc_line(self.line(node)), message)
    }
    fn attr<'n>(&self, node: Node<'n, 'input>, name: &str) -> Result<&'n str, RobotError> {
        node.attribute(name).ok_or_else(|| {
            self.err(
                node,
                format!(
                    "<{}> is missing the attribute '{name}'",
                    node.tag_name().name()
                ),
            )
        })
    }
    fn child<'n>(&self, node: Node<'n, 'input>, tag: &str) -> Option<Node<'n, 'input>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }
    fn number(&self, node: Node, attr: &str, text: &str) -> Result<f64, RobotError> {
        let v: f64 = text.trim().parse().map_err(|_| {
            self.err(
                node,
                format!(
                    "<{}> attribute '{attr}': expected a number, found '{text}'",
                    node.tag_name().name()
                ),
            )
        })?;
        if !v.is_finite() {
            return Err(self.err(
                node,
                format!(
                    "<{}> attribute '{attr}': expected a finite number, found '{text}'",
                    node.tag_name().name()
                ),
            ));
        }
        Ok(v)
    }
    fn number_attr(&self, node: Node, attr: &str) -> Result<f64, RobotError> {
        let text = self.attr(node, attr)?;
        self.number(node, attr, text)
    }
    fn vector3(
        &self,
        node: Node,
        attr: &str,
        default: Option<Vector3<f64>>,
    ) -> Result<Vector3<f64>, RobotError> {
        let Some(text) = node.attribute(attr) else {
            return default.ok_or_else(|| {
                self.err(
                    node,
                    format!(
                        "<{}> is missing the attribute '{attr}' (three numbers)",
                        node.tag_name().name()
                    ),
                )
            });
        };
        let parts: Vec<&str> = text.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(self.err(
                node,
                format!(
                    "<{}> attribute '{attr}': expected three numbers, found '{text}'",
                    node.tag_name().name()
                ),
            ));
        }
        let mut v = Vector3::zeros();
        for (k, part) in parts.iter().enumerate() {
            v[k] = self.number(node, attr, part)?;
        }
        Ok(v)
    }
    fn origin(&self, parent: Node) -> Result<Origin, RobotError> {
        let Some(node) = self.child(parent, "origin") else {
            return Ok(Origin::identity());
        };
        let xyz = self.vector3(node, "xyz", Some(Vector3::zeros()))?;
        let rpy = self.vector3(node, "rpy", Some(Vector3::zeros()))?;
        Ok(Origin {
            rotation: rpy_to_matrix(rpy),
            translation: xyz,
        })
    }
    fn link(&self, node: Node) -> Result<Link, RobotError> {
        let name = self.attr(node, "name")?.to_string();
        let inertial = match self.child(node, "inertial") {
            None => None,
            Some(inode) => {
                let origin = self.origin(inode)?;
                let mnode = self.child(inode, "mass").ok_or_else(|| {
                    self.err(
                        inode,
                        format!("link '{name}': <inertial> has no <mass value=...>"),
                    )
                })?;
                let mass = self.number_attr(mnode, "value")?;
                let inode2 = self.child(inode, "inertia").ok_or_else(|| {
                    self.err(
                        inode,
                        format!("link '{name}': <inertial> has no <inertia ixx.. izz>"),
                    )
                })?;
                let mut c = [0.0; 6];
                for (k, a) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                    .iter()
                    .enumerate()
                {
                    c[k] = self.number_attr(inode2, a)?;
                }
                let inertia = Matrix3::new(c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5]);
                if mass < 0.0 {
                    return Err(self.err(
                        mnode,
                        format!("link '{name}': expected a mass >= 0, found {mass}"),
                    ));
                }
                Some(Inertial {
                    origin,
                    mass,
                    inertia,
                })
            }
        };
        let mut collision_sphere_radius = None;
        for c in node.children().filter(|n| n.has_tag_name("collision")) {
            let sphere = self
                .child(c, "geometry")
                .and_then(|g| self.child(g, "sphere"));
            if let Some(sphere) = sphere {
                let r = self.number_attr(sphere, "radius")?;
                if !(r > 0.0 && r.is_finite()) {
                    return Err(self.err(
                        sphere,
                        format!("link '{name}': expected a sphere radius > 0, found {r}"),
                    ));
                }
                collision_sphere_radius = Some(r);
                break;
            }
        }
        Ok(Link {
            name,
            inertial,
            collision_sphere_radius,
            line: self.line(node),
        })
    }
    fn joint(&self, node: Node) -> Result<Joint, RobotError> {
        let name = self.attr(node, "name")?.to_string();
        let type_text = self.attr(node, "type")?;
        let kind = match type_text {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" => JointType::Floating,
            "planar" => JointType::Planar,
            other => {
                return Err(self.err(node, format!(
                    "joint '{name}': expected type revolute, continuous, prismatic, fixed, floating or planar, found '{other}'"
                )))
            }
        };
        let link_ref = |tag: &str| -> Result<String, RobotError> {
            let n = self
                .child(node, tag)
                .ok_or_else(|| self.err(node, format!("joint '{name}' has no <{tag} link=...>")))?;
            Ok(self.attr(n, "link")?.to_string())
        };
        let parent = link_ref("parent")?;
        let child = link_ref("child")?;
        let origin = self.origin(node)?;
        let axis = match self.child(node, "axis") {
            Some(a) => self.vector3(a, "xyz", None)?,
            None => Vector3::x(),
        };
        let axis = if matches!(
            kind,
            JointType::Revolute | JointType::Continuous | JointType::Prismatic
        ) {
            let n = axis.norm();
            if n < 1e-12 {
                return Err(self.err(
                    node,
                    format!("joint '{name}': expected a non-zero <axis xyz>"),
                ));
            }
            axis / n
        } else {
            axis
        };
        let limit = match self.child(node, "limit") {
            None => None,
            Some(l) => Some(Limit {
                lower: l
                    .attribute("lower")
                    .map(|t| self.number(l, "lower", t))
                    .transpose()?
                    .unwrap_or(0.0),
                upper: l
                    .attribute("upper")
                    .map(|t| self.number(l, "upper", t))
                    .transpose()?
                    .unwrap_or(0.0),
                effort: self.number_attr(l, "effort")?,
                velocity: self.number_attr(l, "velocity")?,
            }),
        };
        Ok(Joint {
            name,
            kind,
            parent,
            child,
            origin,
            axis,
            limit,
            line: self.line(node),
        })
    }
}

/// URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn rpy_to_matrix(rpy: Vector3<f64>) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z).into_inner()
}
