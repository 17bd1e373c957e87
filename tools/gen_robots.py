#!/usr/bin/env python3
"""Generate robots/<name>.urdf and robots/<name>.toml from unitree-facts.json.

Usage (from the repository root):

    python3 tools/gen_robots.py                 # write robots/{a1,aliengo,laikago}.{urdf,toml}
    python3 tools/gen_robots.py --check         # exit 1 if the files in robots/ are not up to date
    python3 tools/gen_robots.py --facts PATH    # another facts file (default ../shared/robots/unitree-facts.json)

Relative paths are taken relative to the repository root (the parent of tools/), not the
current directory. Standard library only (Python 3.11). The output is deterministic: no
timestamps and no absolute paths, so regenerating an unchanged json gives identical files.

What the generator does, per robot, with the json's PRIMARY parameter set (its top-level
values; the "variants" are never read):

* URDF of primitives that MuJoCo, Drake and Pinocchio all load unchanged: a `world` link and a
  `floating_base` joint of type floating to `trunk`; every link except `world` carries a full
  inertial with positive mass; the massless `<LEG>_thigh_shoulder` links are dropped and their
  collision cylinder is moved onto `<LEG>_hip`; thigh/calf collision boxes become cylinders
  along the link; every actuated joint is `revolute` with limits (Aliengo's `continuous` thigh
  gets the xacro range -120..240 deg); one SimpleTransmission per actuated joint.
* TOML of controller-side facts (stand and crouch poses, the FK base height, the gait-transfer
  factors, contact and swing parameters), with a comment naming the source of each value and,
  for our choices, this robot's own result; the runs behind them are logged in docs/tuning.md.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FACTS = "../shared/robots/unitree-facts.json"  # relative to REPO_ROOT
DEFAULT_OUT = "robots"  # relative to REPO_ROOT

ROBOTS = ("a1", "aliengo", "laikago")
LEGS = ("FR", "FL", "RR", "RL")
PARTS = ("hip", "thigh", "calf")
LEG_WORDS = {"FR": "front right", "FL": "front left", "RR": "rear right", "RL": "rear left"}

# ---- controller-side values (each with its source; the TOML repeats the source) ----------------
STAND_POSE = {
    # (hip, thigh, calf) for every leg
    "a1": ((0.0, 0.9, -1.8),
           "MuJoCo Menagerie unitree_a1 keyframe \"home\" (= motion_imitation INIT_MOTOR_ANGLES), "
           "as recorded in unitree-facts.json standing_poses"),
    "aliengo": ((0.0, 0.67, -1.3),
                "unitreerobotics/unitree_ros unitree_controller/src/body.cpp stand(), "
                "as recorded in unitree-facts.json standing_poses"),
    "laikago": ((0.0, 0.67, -1.3),
                "unitreerobotics/unitree_ros unitree_controller/src/body.cpp stand(), "
                "as recorded in unitree-facts.json standing_poses"),
}
# Trunk heights with the feet touching that ../shared/notes/robots-and-simulators.md section 6
# lists for the stand poses above; the generator's FK must reproduce them (4 decimals).
EXPECTED_BASE_HEIGHT = {"a1": 0.2686, "aliengo": 0.4245, "laikago": 0.4245}

CROUCH_POSE = (0.0, 1.25, -2.5)  # our choice, every leg of every robot
CROUCH_MARGIN = 0.05  # rad: distance kept from a joint limit if the crouch pose must be moved

# [gait_transfer]: robot speed per dog speed ((m/s)/(m/s)), the same for every robot.
ROBOT_SPEED_PER_DOG_SPEED = 0.4
FRICTION = 0.6
FORCE_MIN = 0.0
FORCE_MAX = {"a1": 200.0, "aliengo": 650.0, "laikago": 650.0}
LIFT_HEIGHT = {"a1": 0.06, "aliengo": 0.08, "laikago": 0.08}
# Period of the fixed-period trot gait source (s); our choice, with this robot's own result.
TROT_PERIOD = {
    "a1": (0.4, "0.4 s for the A1: in MuJoCo at 0.8 m/s, 0.5 s sagged the trunk 6 cm until the calf scraped the floor,",
                "0.45 s 4.4 cm, 0.4 s 3.1 cm with no scrape"),
    "aliengo": (0.5, "0.5 s"),
    "laikago": (0.5, "0.5 s"),
}
# [gait_transfer]: robot seconds per dog second (s/s), and robot half stance width per the dog's
# half stance width times the height factor (m/m); each with this robot's own result (the runs:
# docs/tuning.md).
ROBOT_SECONDS_PER_DOG_SECOND = {
    "a1": (0.7, "0.7 for the A1, whose 0.27 m trunk gives a pace's lateral pairs a sqrt(h/g) = 0.165 s fall time:",
                "over A1 x {MuJoCo, Drake} x {0.8 m/s, ramp}, 1.0 survives 0 of 4 runs, 0.85 1 of 4, 0.65 to 0.75 all 4;",
                "0.7 sits mid-band"),
    "aliengo": (1.0, "1.0: the dog's timing, as the paper keeps it"),
    "laikago": (1.0, "1.0: the dog's timing, as the paper keeps it"),
}
ROBOT_HALF_WIDTH_PER_SCALED_DOG_HALF_WIDTH = {
    "a1": (1.0, "1.0: in MuJoCo over the six runs of docs/tuning.md, 3 of 6 survive at 1.0 and 1 of 6 at 0.5"),
    "aliengo": (0.5, "0.5: in MuJoCo over the six runs of docs/tuning.md, 2 of 6 survive at 1.0 (the trunk sagged",
                     "until a calf over-extended), 6 of 6 at 0.5 and at 0.7"),
    "laikago": (0.5, "0.5: in MuJoCo over the six runs of docs/tuning.md, 5 of 6 survive at 1.0 and 6 of 6 at 0.5"),
}

# Aliengo's thigh joints are `continuous` in the source URDF; its const.xacro defines
# thigh_position_min/max = -120/240 deg (unused there). We use that range for a revolute joint.
ALIENGO_THIGH_XACRO_KEY = ("unitree_ros const.xacro (deg)", "thigh_defined_but_unused")
ALIENGO_THIGH_RANGE_DEG = (-120.0, 240.0)


# ---- small helpers --------------------------------------------------------------------------------
def f(x) -> str:
    """Full-precision float text (shortest repr that round-trips)."""
    return repr(float(x))


def vec(v) -> str:
    return " ".join(f(x) for x in v)


def check_comment(text: str) -> str:
    if "--" in text or text.endswith("-"):
        raise ValueError(f"text cannot go into an XML comment: {text!r}")
    return text


def rot(axis, q):
    """Rotation matrix about a unit axis by angle q (Rodrigues)."""
    x, y, z = axis
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(q), math.sin(q)
    C = 1.0 - c
    return (
        (c + x * x * C, x * y * C - z * s, x * z * C + y * s),
        (y * x * C + z * s, c + y * y * C, y * z * C - x * s),
        (z * x * C - y * s, z * y * C + x * s, c + z * z * C),
    )


def matvec(R, v):
    return tuple(sum(R[i][k] * v[k] for k in range(3)) for i in range(3))


def matmul(A, B):
    return tuple(tuple(sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def rel_for_header(path: Path) -> str:
    """Path written into generated files: relative to the repo root, never absolute."""
    try:
        rel = os.path.relpath(path.resolve(), REPO_ROOT)
    except ValueError:
        rel = path.name
    rel = rel.replace(os.sep, "/")
    return path.name if os.path.isabs(rel) else rel


# ---- facts access ---------------------------------------------------------------------------------
class Robot:
    def __init__(self, name: str, facts: dict):
        self.name = name
        self.r = facts["robots"][name]
        self.base = self.r["base"]
        self.primary_source = self.r["primary_source"]
        self.commit = self._source_commit(facts)
        self.limits = {}  # joint name -> (lower, upper) as written into the URDF
        self.notes = []  # per-robot deviations, for the headers

    @staticmethod
    def _source_commit(facts: dict) -> str:
        for s in facts.get("sources", []):
            if s.get("id") == "unitree_ros":
                return s["commit"].split()[0]
        raise KeyError("sources[id=unitree_ros].commit missing from the facts json")

    def leg(self, leg):
        return self.r["legs"][leg]

    def joint(self, leg, part):
        return self.leg(leg)["joints"][f"{leg}_{part}_joint"]

    def foot_radius(self, leg):
        cols = [c for c in self.leg(leg)["links"][f"{leg}_foot"]["collision"] if c["type"] == "sphere"]
        assert len(cols) == 1, "expected one foot sphere"
        return float(cols[0]["radius"])

    def foot_in_trunk(self, leg, q):
        """Foot-sphere centre in the trunk frame at joint angles q = (hip, thigh, calf)."""
        joints = self.leg(leg)["joints"]
        chain = [joints[f"{leg}_{p}_joint"] for p in PARTS] + [joints[f"{leg}_foot_fixed"]]
        R = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
        p = (0.0, 0.0, 0.0)
        for j, angle in zip(chain, list(q) + [None]):
            assert not any(j.get("origin_rpy_in_parent", [0, 0, 0])), "non-zero joint rpy unsupported"
            p = add(p, matvec(R, j["origin_xyz_in_parent"]))
            if angle is not None:
                R = matmul(R, rot(j["axis"], angle))
        return p

    def base_height(self, pose):
        """Trunk-origin height, trunk level, lowest foot sphere tangent to z = 0."""
        return max(-self.foot_in_trunk(leg, pose[leg])[2] + self.foot_radius(leg) for leg in LEGS)


# ---- URDF -----------------------------------------------------------------------------------------
def inertial_xml(link: dict, ind: str) -> list[str]:
    m = float(link["mass"])
    if not m > 0.0:
        raise ValueError("every link needs a positive mass")
    I = link["inertia_about_com"]
    com = link.get("com", [0.0, 0.0, 0.0])
    return [
        f"{ind}<inertial>",
        f'{ind}  <origin xyz="{vec(com)}" rpy="0 0 0"/>',
        f'{ind}  <mass value="{f(m)}"/>',
        f'{ind}  <inertia ixx="{f(I["ixx"])}" ixy="{f(I["ixy"])}" ixz="{f(I["ixz"])}" '
        f'iyy="{f(I["iyy"])}" iyz="{f(I["iyz"])}" izz="{f(I["izz"])}"/>',
        f"{ind}</inertial>",
    ]


def collision_xml(name: str, geom: str, xyz, rpy, ind: str) -> list[str]:
    return [
        f'{ind}<collision name="{name}">',
        f'{ind}  <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>',
        f"{ind}  <geometry>",
        f"{ind}    {geom}",
        f"{ind}  </geometry>",
        f"{ind}</collision>",
    ]


def link_collisions(link_name: str, link: dict, kind: str, ind: str) -> list[str]:
    """Primitive collisions of one link; thigh/calf boxes become cylinders along the link."""
    out = []
    for i, c in enumerate(link.get("collision", [])):
        name = f"{link_name}_collision" if i == 0 else f"{link_name}_collision_{i}"
        t = c["type"]
        if t == "cylinder":
            geom = f'<cylinder radius="{f(c["radius"])}" length="{f(c["length"])}"/>'
            out += collision_xml(name, geom, c["xyz"], c["rpy"], ind)
        elif t == "sphere":
            geom = f'<sphere radius="{f(c["radius"])}"/>'
            out += collision_xml(name, geom, c["xyz"], c["rpy"], ind)
        elif t == "box" and kind in ("thigh", "calf"):
            length, a, b = (float(s) for s in c["size"])
            # The source box has its long side (size x) rotated onto the link's -z axis by
            # rpy (0, pi/2, 0). A URDF cylinder's axis is its own z, so rpy 0 puts it along the link.
            assert abs(abs(float(c["rpy"][1])) - math.pi / 2) < 1e-6 and c["rpy"][0] == 0 and c["rpy"][2] == 0, \
                f"{link_name}: unexpected box orientation"
            geom = f'<cylinder radius="{f(min(a, b) / 2.0)}" length="{f(length)}"/>'
            out += collision_xml(name, geom, c["xyz"], (0.0, 0.0, 0.0), ind)
        elif t == "box" and kind == "trunk":
            geom = f'<box size="{vec(c["size"])}"/>'
            out += collision_xml(name, geom, c["xyz"], c["rpy"], ind)
        else:
            raise ValueError(f"{link_name}: unsupported collision type {t}")
    return out


def joint_xml(name, jtype, parent, child, xyz, ind, axis=None, limit=None, dyn=None) -> list[str]:
    out = [
        f'{ind}<joint name="{name}" type="{jtype}">',
        f'{ind}  <origin xyz="{vec(xyz)}" rpy="0 0 0"/>',
        f'{ind}  <parent link="{parent}"/>',
        f'{ind}  <child link="{child}"/>',
    ]
    if axis is not None:
        out.append(f'{ind}  <axis xyz="{vec(axis)}"/>')
    if limit is not None:
        lo, hi, eff, vel = limit
        out.append(f'{ind}  <limit lower="{f(lo)}" upper="{f(hi)}" effort="{f(eff)}" velocity="{f(vel)}"/>')
    if dyn is not None:
        out.append(f'{ind}  <dynamics damping="{f(dyn["damping"])}" friction="{f(dyn["friction"])}"/>')
    out.append(f"{ind}</joint>")
    return out


def transmission_xml(leg, part, ind) -> list[str]:
    return [
        f'{ind}<transmission name="{leg}_{part}_tran">',
        f"{ind}  <type>transmission_interface/SimpleTransmission</type>",
        f'{ind}  <joint name="{leg}_{part}_joint">',
        f"{ind}    <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>",
        f"{ind}  </joint>",
        f'{ind}  <actuator name="{leg}_{part}_motor">',
        f"{ind}    <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>",
        f"{ind}    <mechanicalReduction>1</mechanicalReduction>",
        f"{ind}  </actuator>",
        f"{ind}</transmission>",
    ]


def actuated_limit(rb: Robot, facts: dict, leg: str, part: str, j: dict):
    jname = f"{leg}_{part}_joint"
    if j["type"] == "revolute":
        lo, hi = j["position_limits_rad"]
    elif j["type"] == "continuous":
        if not (rb.name == "aliengo" and part == "thigh"):
            raise ValueError(f"{rb.name} {jname}: continuous joint with no documented range")
        src, key = ALIENGO_THIGH_XACRO_KEY
        deg = tuple(float(x) for x in rb.r["other_limit_sources"][src][key])
        assert deg == ALIENGO_THIGH_RANGE_DEG, f"aliengo xacro thigh range changed: {deg}"
        lo, hi = math.radians(deg[0]), math.radians(deg[1])
    else:
        raise ValueError(f"{jname}: unexpected actuated joint type {j['type']}")
    rb.limits[jname] = (float(lo), float(hi))
    return (lo, hi, j["effort_limit_Nm"], j["velocity_limit_rad_s"])


def urdf_header(rb: Robot, facts_rel: str, total_mass: float) -> list[str]:
    name = rb.name
    has_shoulder = any(f"{leg}_thigh_shoulder" in rb.leg(leg)["links"] for leg in LEGS)
    has_rotors = any(f"{leg}_hip_rotor" in rb.leg(leg)["links"] for leg in LEGS)
    extras = sorted(rb.base.get("fixed_extra_links", {}))
    lines = [
        f"GENERATED FILE: do not edit. Generated by tools/gen_robots.py from {facts_rel}",
        f"(robot \"{name}\"); regenerate by running tools/gen_robots.py from the repository root.",
        "Parameter set: the json's PRIMARY set (its top-level values), not any of its \"variants\".",
        f"Primary source: {rb.primary_source}.",
        f"Source commit: unitreerobotics/unitree_ros {rb.commit}.",
        "",
        "Conventions:",
        "  Frames: trunk frame x forward, y left, z up; its origin is the trunk link origin, not the COM.",
        "  Legs in the order FR, FL, RR, RL; joints per leg in the order hip (abduction, axis +x),",
        "  thigh (axis +y), calf (knee, axis +y). Zero angles = straight legs pointing down; a positive",
        "  thigh angle swings the leg backward; calf angles are negative (knees point backward).",
        "  Every joint origin has rpy 0. <LEG>_foot origin = centre of the foot contact sphere.",
        "  SI units (m, kg, kg*m^2, rad, N*m, rad/s); inertias about the link COM in link axes.",
        "  Every link except world has a full inertial with positive mass (safe with MuJoCo",
        "  inertiafromgeom); numbers are copied from the json at full precision.",
        f"  Total mass {f(round(total_mass, 9))} kg (json total_mass_from_urdf {f(rb.r['total_mass_from_urdf'])}).",
        "",
        "Differences from the source URDF (deliberate):",
        "  world link plus joint floating_base (type floating) world to trunk: MuJoCo makes it a free",
        "  joint, Pinocchio a FreeFlyer, Drake a free body (with a warning).",
    ]
    if "base" in str(rb.base.get("urdf_root_link", "")) and rb.base.get("urdf_root_link") != "trunk":
        lines.append("  The source's massless dummy root link base (fixed to trunk at identity) is omitted.")
    if has_shoulder:
        lines += [
            "  The source's massless collision-only <LEG>_thigh_shoulder links are NOT created (MuJoCo would",
            "  give them mass from geometry); their collision cylinder sits on <LEG>_hip at the",
            "  <LEG>_hip_fixed offset instead.",
        ]
    lines += [
        "  Meshes replaced by primitives: trunk box; cylinders on hip, thigh and calf (the source's",
        "  thigh and calf boxes become cylinders along the link with the box length and radius = half",
        "  the smaller cross-section side, same origin, rpy 0 so that the cylinder axis runs along the",
        "  link; the box's rpy (0, pi/2, 0) would lay a cylinder across it); sphere feet. No visual elements.",
    ]
    if extras:
        for e in extras:
            jn = e[:-5] + "_joint" if e.endswith("_link") else e + "_joint"
            lines.append(f"  {e} is fixed to trunk at its origin by joint {jn} (the json names no joint;"
                         " unitree_ros uses this name).")
    if has_rotors:
        lines += [
            "  Rotor bodies <LEG>_hip_rotor, <LEG>_thigh_rotor, <LEG>_calf_rotor are rigid links on the",
            "  source's fixed joints (not armature), inertials only, no collision geometry.",
        ]
    lines += rb.notes
    lines += [
        "  One SimpleTransmission per actuated joint (actuator <LEG>_<part>_motor, reduction 1): Drake",
        "  creates its 12 actuators from these. Effort and velocity limits and dynamics are the json's.",
    ]
    return ["<!--"] + [("  " + check_comment(s)) if s else "" for s in lines] + ["-->"]


def build_urdf(rb: Robot, facts: dict, facts_rel: str) -> tuple[str, float]:
    name = rb.name
    base = rb.base
    total = float(base["mass"]) + sum(float(x["mass"]) for x in base.get("fixed_extra_links", {}).values())
    total += sum(float(l["mass"]) for leg in LEGS for ln, l in rb.leg(leg)["links"].items()
                 if not ln.endswith("_thigh_shoulder"))

    if name == "aliengo":
        rb.notes += [
            "  Aliengo thigh joints are continuous in the source (Pinocchio would give them nq 2 each);",
            "  here they are revolute with the const.xacro range thigh_position_min/max = -120 deg .. 240 deg",
            f"  = [{f(math.radians(-120.0))}, {f(math.radians(240.0))}] rad, which the source xacro defines but",
            "  does not use.",
        ]

    body = []
    I1, I2 = "  ", "    "
    body.append(f'<robot name="{name}">')
    body += [
        f"{I1}<!-- Conventions: x forward, y left, z up. Leg order FR, FL, RR, RL. Joint order per leg:",
        f"{I1}     hip (axis +x), thigh (axis +y), calf (axis +y). Generated by tools/gen_robots.py. -->",
        f'{I1}<link name="world"/>',
        f'{I1}<joint name="floating_base" type="floating">',
        f'{I1}  <parent link="world"/>',
        f'{I1}  <child link="trunk"/>',
        f"{I1}</joint>",
        "",
        f"{I1}<!-- Trunk: origin = trunk link origin (COM offset in the inertial). -->",
        f'{I1}<link name="trunk">',
    ]
    body += inertial_xml(base, I2)
    trunk_box = {"type": "box", "size": base["collision_box_size_lwh"],
                 "xyz": base["collision_box_center"], "rpy": [0.0, 0.0, 0.0]}
    body += link_collisions("trunk", {"collision": [trunk_box]}, "trunk", I2)
    body.append(f"{I1}</link>")

    for lname, link in base.get("fixed_extra_links", {}).items():
        assert link.get("attached_to", "trunk").startswith("trunk"), lname
        jname = lname[:-5] + "_joint" if lname.endswith("_link") else lname + "_joint"
        body.append("")
        body += joint_xml(jname, "fixed", "trunk", lname, (0.0, 0.0, 0.0), I1)
        body.append(f'{I1}<link name="{lname}">')
        body += inertial_xml(link, I2)
        body.append(f"{I1}</link>")

    for leg in LEGS:
        L = rb.leg(leg)
        joints, links = L["joints"], L["links"]
        side = "+" if leg[1] == "L" else "-"
        hip_xyz = joints[f"{leg}_hip_joint"]["origin_xyz_in_parent"]
        body += [
            "",
            f"{I1}<!-- Leg {leg} ({LEG_WORDS[leg]}): {leg}_hip_joint (abduction, axis +x) trunk to {leg}_hip at",
            f"{I1}     ({vec(hip_xyz)}); {leg}_thigh_joint (axis +y) {leg}_hip to {leg}_thigh, thigh offset on the",
            f"{I1}     {side}y side; {leg}_calf_joint (knee, axis +y) {leg}_thigh to {leg}_calf; {leg}_foot_fixed to",
            f"{I1}     {leg}_foot (foot sphere centre). x forward, y left, z up; legs FR, FL, RR, RL;",
            f"{I1}     joints hip, thigh, calf. -->",
        ]
        # shoulder collisions to move onto the hip link
        shoulder_cols = []
        for jn, j in joints.items():
            if j["type"] == "fixed" and j["child"].endswith("_thigh_shoulder"):
                assert j["parent"] == f"{leg}_hip", jn
                sl = links[j["child"]]
                assert float(sl.get("mass", 0.0)) == 0.0
                for c in sl["collision"]:
                    shoulder_cols.append(dict(c, xyz=list(add(j["origin_xyz_in_parent"], c["xyz"]))))
        for jn, j in joints.items():
            child = j["child"]
            if child.endswith("_thigh_shoulder"):
                continue
            part = next((p for p in PARTS if jn == f"{leg}_{p}_joint"), None)
            if part is not None:
                lim = actuated_limit(rb, facts, leg, part, j)
                body += joint_xml(jn, "revolute", j["parent"], child, j["origin_xyz_in_parent"], I1,
                                  axis=j["axis"], limit=lim, dyn=j.get("urdf_dynamics"))
            else:
                assert j["type"] == "fixed", f"{jn}: unexpected joint type {j['type']}"
                body += joint_xml(jn, "fixed", j["parent"], child, j["origin_xyz_in_parent"], I1)
            link = links[child]
            kind = child[len(leg) + 1:]
            body.append(f'{I1}<link name="{child}">')
            body += inertial_xml(link, I2)
            if kind in ("hip", "thigh", "calf", "foot"):
                body += link_collisions(child, link, kind, I2)
                if kind == "hip" and shoulder_cols:
                    body += [f"{I2}<!-- collision of the source's massless {leg}_thigh_shoulder link, "
                             f"at the {leg}_hip_fixed offset -->"]
                    body += link_collisions(f"{leg}_thigh_shoulder", {"collision": shoulder_cols}, "hip", I2)
            body.append(f"{I1}</link>")
        for part in PARTS:
            body += transmission_xml(leg, part, I1)
    body.append("</robot>")

    head = urdf_header(rb, facts_rel, total)
    return "\n".join(head + body) + "\n", total


# ---- TOML -----------------------------------------------------------------------------------------
def crouch_pose(rb: Robot):
    """CROUCH_POSE per leg, moved inside the joint limits (with CROUCH_MARGIN) where needed."""
    pose, changes, margins = {}, [], []
    for leg in LEGS:
        q = []
        for part, val in zip(PARTS, CROUCH_POSE):
            lo, hi = rb.limits[f"{leg}_{part}_joint"]
            v = val
            if v < lo:
                v = lo + CROUCH_MARGIN
            elif v > hi:
                v = hi - CROUCH_MARGIN
            if v != val:
                changes.append(f"{leg}_{part}_joint {val} -> {v:.6f} (limits [{lo:.6f}, {hi:.6f}])")
            margins.append(min(v - lo, hi - v))
            q.append(v)
        pose[leg] = tuple(q)
    return pose, changes, min(margins)


def check_inside(rb: Robot, pose, what):
    for leg in LEGS:
        for part, v in zip(PARTS, pose[leg]):
            lo, hi = rb.limits[f"{leg}_{part}_joint"]
            if not lo <= v <= hi:
                raise ValueError(f"{rb.name} {what}: {leg}_{part}_joint = {v} outside [{lo}, {hi}]")


def comment_lines(notes) -> list[str]:
    """`notes` (one line each) as TOML comment lines, the last ending with a full stop."""
    lines = [f"# {n}" for n in notes]
    if lines:
        lines[-1] += "."
    return lines


def toml_array(pose, ind="  ") -> list[str]:
    rows = [f"{ind}{', '.join(f(x) for x in pose[leg])},  # {leg}" for leg in LEGS]
    return ["["] + rows + ["]"]


def build_toml(rb: Robot, facts: dict, facts_rel: str):
    name = rb.name
    q_stand, stand_src = STAND_POSE[name]
    stand = {leg: q_stand for leg in LEGS}
    check_inside(rb, stand, "stand pose")
    # cross-check the pose against the facts json
    listed = [p for p in rb.r["standing_poses"]
              if all(tuple(float(x) for x in p["joint_angles_rad"][leg]) == q_stand for leg in LEGS)]
    if not listed:
        raise ValueError(f"{name}: stand pose {q_stand} is not among the json's standing_poses")
    h = rb.base_height(stand)
    h_json = float(listed[0]["trunk_height_feet_touching_m"])
    for ref, label in ((h_json, "json standing_poses"), (EXPECTED_BASE_HEIGHT[name], "notes section 6")):
        if abs(round(h, 4) - ref) > 1e-9:
            raise ValueError(f"{name}: FK base height {h:.6f} does not reproduce {label} value {ref}")

    crouch, changes, crouch_margin = crouch_pose(rb)
    h_crouch = rb.base_height(crouch)

    crouch_note = ("inside every joint limit of this robot, unchanged (smallest distance to a limit "
                   f"{crouch_margin:.4f} rad)") if not changes else \
        (f"moved inside the limits with a {CROUCH_MARGIN} rad margin: " + "; ".join(changes))

    time_factor, *time_notes = ROBOT_SECONDS_PER_DOG_SECOND[name]
    width_factor, *width_notes = ROBOT_HALF_WIDTH_PER_SCALED_DOG_HALF_WIDTH[name]
    trot_period, *trot_notes = TROT_PERIOD[name]

    L = []
    L += [
        f"# GENERATED FILE: do not edit. Generated by tools/gen_robots.py from {facts_rel}",
        f"# (robot \"{name}\"); regenerate with `python3 tools/gen_robots.py` from the repository root.",
        "# Parameter set: the json's PRIMARY set (its top-level values), not any of its \"variants\".",
        f"# Primary source: {rb.primary_source}.",
        f"# Source commit: unitreerobotics/unitree_ros {rb.commit}.",
        "#",
        f"# Controller-side facts for robots/{name}.urdf (read by core/src/robot/config.rs).",
        "# SI units. Joint arrays hold 12 angles in rad, legs FR, FL, RR, RL, each hip, thigh, calf.",
        "",
        "# Robot name (the URDF's <robot name>).",
        f'name = "{name}"',
        "# URDF of the same robot, relative to this file.",
        f'urdf = "{name}.urdf"',
        "",
        "[stand]",
        "# Nominal standing pose, joints in order FR, FL, RR, RL x hip, thigh, calf (rad).",
        f"# Source: {stand_src}.",
        "joint_angles = " + toml_array(stand)[0],
        *toml_array(stand)[1:],
        "# Start pose the standing controller rises from: our choice (0, 1.25, -2.5) per leg,",
        f"# {crouch_note}.",
        "crouch_joint_angles = " + toml_array(crouch)[0],
        *toml_array(crouch)[1:],
        "# Trunk-origin height above the ground (m) at crouch_joint_angles with the feet touching, by the same",
        "# forward kinematics as base_height: with the crouch pose, the FMU's default inputs (an operating point).",
        f"crouch_base_height = {f(h_crouch)}",
        "# Nominal trunk-origin height above the ground (m) at joint_angles with the feet touching: computed",
        "# by forward kinematics in tools/gen_robots.py (trunk level, lowest foot sphere tangent to z = 0,",
        f"# rigid contact); reproduces {EXPECTED_BASE_HEIGHT[name]} of notes/robots-and-simulators.md section 6.",
        f"base_height = {f(h)}",
        "",
        "[gait_transfer]",
        "# Robot speed per dog speed ((m/s) per (m/s)), forward and sideways, for the motion-matching transfer:",
        "# k ~= 0.4 from ../shared/notes/motion-matching-and-mocap.md (\"Scaling check\": maps the MANN dog's",
        "# walk/pace/trot speeds onto the paper's robot ranges walk [0, 0.3], pace [0.3, 0.6], trot [0.6, 0.9] m/s).",
        f"robot_speed_per_dog_speed = {f(ROBOT_SPEED_PER_DOG_SPEED)}",
        "# Robot seconds per second of the dog's motion (s per s: its footfall timing runs this many times as long;",
        "# yaw rates scale by the inverse): our choice, tuning log in docs/tuning.md.",
        *comment_lines(time_notes),
        f"robot_seconds_per_dog_second = {f(time_factor)}",
        "# Robot half stance width per the dog's half stance width times the height factor (m per m): where the",
        "# feet go sideways before the Raibert feedback. Our choice, tuning log in docs/tuning.md.",
        *comment_lines(width_notes),
        f"robot_half_width_per_scaled_dog_half_width = {f(width_factor)}",
        "",
        "[contact]",
        "# Foot-ground Coulomb friction coefficient: our choice.",
        f"friction_coefficient = {f(FRICTION)}",
        "# Lower bound on each foot's vertical contact force (N): Kang, Zimmermann, Coros, IROS 2021.",
        f"force_min = {f(FORCE_MIN)}",
        *([
            "# Upper bound on each foot's vertical contact force (N): our choice for the A1, below what its 33.5 N.m",
            "# knee holds at the standing pose (33.5 / (0.2 m * sin 0.9) = 214 N). Over A1 x {MuJoCo, Drake} x",
            "# {0.8 m/s, ramp} x robot_seconds_per_dog_second {0.65, 0.7, 0.75}: 9 of 12 runs survive with the paper's",
            "# 650 N, 12 of 12 with 200 N (docs/tuning.md).",
        ] if name == "a1" else [
            "# Upper bound on each foot's vertical contact force (N): Kang, Zimmermann, Coros, IROS 2021.",
        ]),
        f"force_max = {f(FORCE_MAX[name])}",
        "",
        "[swing]",
        f"# Swing-foot apex height above the lift-off height (m): our choice ({f(LIFT_HEIGHT[name])} for this robot's size).",
        f"lift_height = {f(LIFT_HEIGHT[name])}",
        "",
        "[trot]",
        "# Period of the fixed-period trot gait source (s; duty factor 0.5): our choice, tuning log in docs/tuning.md.",
        *comment_lines(trot_notes),
        f"period = {f(trot_period)}",
    ]
    return "\n".join(L) + "\n", h, h_crouch, changes


# ---- main -----------------------------------------------------------------------------------------
def resolve(p: str) -> Path:
    path = Path(p)
    return path if path.is_absolute() else REPO_ROOT / path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--facts", default=DEFAULT_FACTS,
                    help=f"facts json, relative to the repo root (default {DEFAULT_FACTS})")
    ap.add_argument("--out", default=DEFAULT_OUT, help=f"output folder, relative to the repo root (default {DEFAULT_OUT})")
    ap.add_argument("--check", action="store_true", help="do not write; exit 1 if any output file differs")
    args = ap.parse_args(argv)

    facts_path = resolve(args.facts)
    out_dir = resolve(args.out)
    facts = json.loads(facts_path.read_text(encoding="utf-8"))
    facts_rel = rel_for_header(facts_path)

    stale = []
    for name in ROBOTS:
        rb = Robot(name, facts)
        urdf, total = build_urdf(rb, facts, facts_rel)
        toml, h, h_crouch, changes = build_toml(rb, facts, facts_rel)
        json_total = float(rb.r["total_mass_from_urdf"])
        if abs(total - json_total) > 1e-9:
            raise ValueError(f"{name}: sum of link masses {total} != total_mass_from_urdf {json_total}")
        for text in (urdf, toml):
            if str(REPO_ROOT) in text or str(facts_path.resolve()) in text:
                raise ValueError(f"{name}: absolute path in generated output")
        print(f"{name:8s} base_height {h:.6f} m (rounded {h:.4f}, expected {EXPECTED_BASE_HEIGHT[name]}); "
              f"crouch height {h_crouch:.4f} m; total mass {total:.6f} kg (json {json_total})"
              + ("; crouch adjusted: " + "; ".join(changes) if changes else "; crouch inside limits"))
        for fname, text in ((f"{name}.urdf", urdf), (f"{name}.toml", toml)):
            target = out_dir / fname
            if args.check:
                if not target.exists() or target.read_text(encoding="utf-8") != text:
                    stale.append(fname)
            else:
                out_dir.mkdir(parents=True, exist_ok=True)
                target.write_text(text, encoding="utf-8")
    if args.check:
        if stale:
            print("out of date: " + ", ".join(stale), file=sys.stderr)
            return 1
        print("robots/ is up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
