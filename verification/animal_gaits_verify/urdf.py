"""A small URDF reader, independent of every engine.

It gives the verification its own view of the file: joint order and limits (to draw states),
the fixed offsets of frames that MuJoCo fuses away (feet), and the total mass summed
directly from the <inertial> elements (to catch an engine that invents mass).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def rpy_to_rotation(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed axes x, y, z) to a rotation matrix: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def _vec(text: str | None, default=(0.0, 0.0, 0.0)) -> np.ndarray:
    return np.array([float(x) for x in text.split()]) if text else np.array(default, dtype=float)


@dataclass
class Joint:
    name: str
    type: str
    parent: str
    child: str
    xyz: np.ndarray
    rotation: np.ndarray          # child frame -> parent frame at zero joint angle
    lower: float | None = None
    upper: float | None = None
    axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))  # URDF's default

    @property
    def movable(self) -> bool:
        return self.type not in ("fixed",)


@dataclass
class Urdf:
    path: Path
    name: str
    joints: dict[str, Joint] = field(default_factory=dict)   # in file order
    link_masses: dict[str, float] = field(default_factory=dict)
    root: str = ""

    @property
    def actuated_joint_names(self) -> list[str]:
        """One-degree-of-freedom joints (revolute, continuous, prismatic), in file order."""
        return [j.name for j in self.joints.values() if j.type in ("revolute", "continuous", "prismatic")]

    @property
    def floating_joint(self) -> Joint | None:
        return next((j for j in self.joints.values() if j.type == "floating"), None)

    @property
    def root_body(self) -> str:
        """The floating body: the child of the `floating` joint, else the root link."""
        joint = self.floating_joint
        return joint.child if joint is not None else self.root

    @property
    def total_mass(self) -> float:
        """Sum of <inertial><mass> over all links: what every engine must report."""
        return float(sum(self.link_masses.values()))

    def parent_joint(self, link: str) -> Joint | None:
        return next((j for j in self.joints.values() if j.child == link), None)

    def offset_to_moving_ancestor(self, link: str) -> tuple[str, np.ndarray, np.ndarray]:
        """(ancestor, R, p): the nearest ancestor of `link` (or itself) that is not welded to its
        parent, and the constant pose of `link` in it (rotation R, position p).

        MuJoCo fuses fixed-joint children into their parent body (fusestatic), so frames like
        `<LEG>_foot` exist there only as (calf body, fixed offset)."""
        rotation, position = np.eye(3), np.zeros(3)
        while True:
            joint = self.parent_joint(link)
            if joint is None or joint.type != "fixed":
                return link, rotation, position
            # pose of link in joint.parent = joint origin composed with current pose
            position = joint.xyz + joint.rotation @ position
            rotation = joint.rotation @ rotation
            link = joint.parent

    def joint_position(self, name: str, angles: dict[str, float] | None = None) -> np.ndarray:
        """Position of joint `name`'s origin in the root body's frame, with the revolute joints
        above it at `angles` (rad, by joint name; 0 if absent)."""
        angles = angles or {}
        joint = self.joints[name]
        position = joint.xyz.copy()
        link = joint.parent
        while link != self.root_body:
            above = self.parent_joint(link)
            if above is None:
                raise ValueError(f"{name}: {link} is not below the root body {self.root_body}")
            turn = axis_angle_rotation(above.axis, angles.get(above.name, 0.0)) if above.type in ("revolute", "continuous") else np.eye(3)
            position = above.xyz + above.rotation @ (turn @ position)
            link = above.parent
        return position


def axis_angle_rotation(axis, angle: float) -> np.ndarray:
    """Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def read_urdf(path: str | Path) -> Urdf:
    path = Path(path)
    root = ET.parse(path).getroot()
    urdf = Urdf(path=path, name=root.get("name", path.stem))
    for link in root.findall("link"):
        mass = link.find("inertial/mass")
        urdf.link_masses[link.get("name")] = float(mass.get("value")) if mass is not None else 0.0
    for j in root.findall("joint"):
        origin = j.find("origin")
        limit = j.find("limit")
        joint = Joint(
            name=j.get("name"),
            type=j.get("type"),
            parent=j.find("parent").get("link"),
            child=j.find("child").get("link"),
            xyz=_vec(origin.get("xyz") if origin is not None else None),
            rotation=rpy_to_rotation(_vec(origin.get("rpy") if origin is not None else None)),
        )
        axis = j.find("axis")
        if axis is not None and axis.get("xyz"):
            joint.axis = _vec(axis.get("xyz"))
        if limit is not None and j.get("type") in ("revolute", "prismatic"):
            joint.lower, joint.upper = float(limit.get("lower", "nan")), float(limit.get("upper", "nan"))
        urdf.joints[joint.name] = joint
    children = {j.child for j in urdf.joints.values()}
    roots = [name for name in urdf.link_masses if name not in children]
    urdf.root = roots[0] if roots else ""
    return urdf
