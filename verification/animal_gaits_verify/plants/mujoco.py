"""The MuJoCo plant: robots/<name>.urdf loaded through MjSpec, standing on a floor.

What is added to the URDF (which has no actuators, no friction and no floor):
- the URDF's `floating` joint world -> trunk becomes MuJoCo's free joint (nothing to do);
- `compiler.inertiafromgeom = false`: every mass comes from the file's <inertial>s, none from
  collision geometry (robots-and-simulators.md section 3.5);
- one <motor> per actuated joint, gear 1, ctrlrange = +-the URDF's <limit effort>;
- a floor plane at z = 0; the TOML's `[contact] friction_coefficient` as the sliding friction of
  the feet and of the floor (MuJoCo takes the max of the two geoms);
- contacts robot <-> floor only (contype/conaffinity bits), no self-collision;
- timestep = the FMU's communication step (1/480 s), MuJoCo's defaults otherwise (Euler,
  pyramidal cone, Newton).

State <-> FMU inputs, explicitly and by joint name (MuJoCo's free joint: qpos = [p_W, quat wxyz],
qvel = [v_W of the body origin, w_B]; the trunk body origin is the URDF trunk link origin):
base.p = qpos[0:3], base.quat = qpos[3:7], base.v = qvel[0:3] (world), base.w = qvel[3:6] (body),
q / qd = qpos / qvel of <LEG>_{hip,thigh,calf}_joint.
"""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .. import paths
from ..conventions import LEGS, PROJECT_JOINT_NAMES
from .plant import Sensors

# Contact filter: robot geoms collide with the floor only.
_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 2, 1
_FLOOR_CONTYPE, _FLOOR_CONAFFINITY = 1, 2


def robot_files(robot: str) -> tuple[Path, Path]:
    """robots/<robot>.urdf and .toml (raises paths.MissingRobotError if absent)."""
    urdf = paths.robot_urdf(robot)
    toml_path = urdf.with_suffix(".toml")
    if not toml_path.is_file():
        raise paths.MissingRobotError(f"robot TOML not found: {toml_path}")
    return urdf, toml_path


def take_robot_facts(plant, robot: str, dt: float) -> Path:
    """Set what every plant takes from robots/<name>.toml (robot, dt, config, nominal_base_height,
    crouch, friction) on `plant`; returns the robot's URDF path."""
    plant.robot = paths.robot_name(robot)
    plant.dt = float(dt)
    urdf, toml_path = robot_files(robot)
    plant.config = tomllib.loads(toml_path.read_text())
    plant.nominal_base_height = float(plant.config["stand"]["base_height"])
    plant.crouch = np.array(plant.config["stand"]["crouch_joint_angles"], dtype=float)
    plant.friction = float(plant.config["contact"]["friction_coefficient"])
    return urdf


def urdf_effort_limits(urdf: Path) -> dict[str, float]:
    """<limit effort> of every joint that has one."""
    root = ET.parse(urdf).getroot()
    return {j.get("name"): float(j.find("limit").get("effort"))
            for j in root.iter("joint") if j.find("limit") is not None and j.find("limit").get("effort")}


def urdf_foot_collisions(urdf: Path) -> dict[str, tuple[str, float]]:
    """For each leg, the name and sphere radius of the <collision> of link <LEG>_foot."""
    root = ET.parse(urdf).getroot()
    links = {link.get("name"): link for link in root.iter("link")}
    feet = {}
    for leg in LEGS:
        link = links.get(f"{leg}_foot")
        collision = link.find("collision") if link is not None else None
        sphere = collision.find("geometry/sphere") if collision is not None else None
        if sphere is None or not collision.get("name"):
            raise ValueError(f"{urdf}: link {leg}_foot has no named sphere <collision>")
        feet[leg] = (collision.get("name"), float(sphere.get("radius")))
    return feet


class MujocoPlant:
    name = "mujoco"

    def __init__(self, robot: str, dt: float):
        import mujoco

        self._mj = mujoco
        urdf = take_robot_facts(self, robot, dt)
        efforts = urdf_effort_limits(urdf)
        feet = urdf_foot_collisions(urdf)

        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        spec.option.timestep = self.dt
        foot_names = {name for name, _ in feet.values()}
        for geom in spec.geoms:
            geom.contype, geom.conaffinity = _ROBOT_CONTYPE, _ROBOT_CONAFFINITY
            if geom.name in foot_names:
                geom.friction = [self.friction, geom.friction[1], geom.friction[2]]
        floor = spec.worldbody.add_geom()
        floor.name = "floor"
        floor.type = mujoco.mjtGeom.mjGEOM_PLANE
        floor.size = [0.0, 0.0, 1.0]  # infinite plane
        floor.friction = [self.friction, floor.friction[1], floor.friction[2]]
        floor.contype, floor.conaffinity = _FLOOR_CONTYPE, _FLOOR_CONAFFINITY
        for joint in PROJECT_JOINT_NAMES:
            if joint not in efforts:
                raise ValueError(f"{urdf}: joint {joint} has no <limit effort>")
            act = spec.add_actuator()
            act.name = f"{joint}_motor"
            act.target = joint
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            act.set_to_motor()
            act.gear = [1.0, 0, 0, 0, 0, 0]
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [-efforts[joint], efforts[joint]]
        self.model = model = spec.compile()
        self.data = mujoco.MjData(model)

        free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise ValueError(f"{urdf}: expected one free joint (the URDF floating joint), found {len(free)}")
        self._qfree = int(model.jnt_qposadr[free[0]])
        self._vfree = int(model.jnt_dofadr[free[0]])
        self.trunk_body = int(model.jnt_bodyid[free[0]])
        self._qj = np.array([model.joint(n).qposadr[0] for n in PROJECT_JOINT_NAMES])
        self._vj = np.array([model.joint(n).dofadr[0] for n in PROJECT_JOINT_NAMES])
        self._act = np.array([model.actuator(f"{n}_motor").id for n in PROJECT_JOINT_NAMES])
        self._foot_geoms = np.array([model.geom(name).id for name, _ in feet.values()])
        self._foot_radius = np.array([r for _, r in feet.values()])
        self._floor = model.geom("floor").id
        self.effort_limits = np.array([efforts[j] for j in PROJECT_JOINT_NAMES])
        self.total_mass = float(np.sum(model.body_mass))
        self.weight = self.total_mass * float(np.linalg.norm(model.opt.gravity))
        self.reset()

    @property
    def time(self) -> float:
        return float(self.data.time)

    def contact_parameters(self) -> dict[str, float | str | list[float]]:
        """The contact model as MuJoCo will use it (for the comparison report)."""
        mj, m = self._mj, self.model
        foot = int(self._foot_geoms[0])
        return {
            "cone": mj.mjtCone(m.opt.cone).name,
            "solver": mj.mjtSolver(m.opt.solver).name,
            "integrator": mj.mjtIntegrator(m.opt.integrator).name,
            "impratio": float(m.opt.impratio),
            "solref_foot": [float(x) for x in m.geom_solref[foot]],
            "solimp_foot": [float(x) for x in m.geom_solimp[foot]],
            "condim_foot": int(m.geom_condim[foot]),
            "friction_coefficient": self.friction,
        }

    def reset(self) -> None:
        """At rest in the TOML's crouch pose, trunk level, the lowest foot sphere touching z = 0."""
        mj, m, d = self._mj, self.model, self.data
        mj.mj_resetData(m, d)
        d.qpos[self._qfree:self._qfree + 7] = [0, 0, 0, 1, 0, 0, 0]
        d.qpos[self._qj] = self.crouch
        mj.mj_kinematics(m, d)
        lowest = float(np.min(d.geom_xpos[self._foot_geoms, 2] - self._foot_radius))
        d.qpos[self._qfree + 2] = -lowest
        mj.mj_forward(m, d)

    def set_state(self, q_project, v_project) -> None:
        """Set an arbitrary state in the project's convention (MuJoCo's free joint: the same)."""
        d = self.data
        q_project, v_project = np.asarray(q_project, dtype=float), np.asarray(v_project, dtype=float)
        d.qpos[self._qfree:self._qfree + 7] = q_project[0:7]
        d.qvel[self._vfree:self._vfree + 6] = v_project[0:6]
        d.qpos[self._qj] = q_project[7:]
        d.qvel[self._vj] = v_project[6:]
        self._mj.mj_forward(self.model, d)

    def sensors(self) -> Sensors:
        d, qf, vf = self.data, self._qfree, self._vfree
        return Sensors(
            base_p=d.qpos[qf:qf + 3].copy(),
            base_quat=d.qpos[qf + 3:qf + 7].copy(),
            base_v=d.qvel[vf:vf + 3].copy(),
            base_w=d.qvel[vf + 3:vf + 6].copy(),
            q=d.qpos[self._qj].copy(),
            qd=d.qvel[self._vj].copy(),
        )

    def apply_torques(self, tau) -> None:
        self.data.ctrl[self._act] = np.asarray(tau, dtype=float)

    def step(self) -> None:
        self._mj.mj_step(self.model, self.data)

    def foot_heights(self) -> np.ndarray:
        """Lowest point of each foot sphere above the floor (negative: penetration), FR, FL, RR, RL."""
        return self.data.geom_xpos[self._foot_geoms, 2] - self._foot_radius

    def contact_summary(self) -> tuple[np.ndarray, float]:
        """(floor normal force on each foot (4,) in N, floor normal force on non-foot geoms in N)."""
        mj, m, d = self._mj, self.model, self.data
        forces, other = np.zeros(len(LEGS)), 0.0
        force = np.zeros(6)
        foot_leg = {int(g): i for i, g in enumerate(self._foot_geoms)}
        for i in range(d.ncon):
            c = d.contact[i]
            pair = {int(c.geom1), int(c.geom2)}
            if self._floor not in pair:
                continue
            mj.mj_contactForce(m, d, i, force)  # force[0]: normal component in the contact frame
            (robot_geom,) = pair - {self._floor}
            if robot_geom in foot_leg:
                forces[foot_leg[robot_geom]] += force[0]
            else:
                other += force[0]
        return forces, other

    def record(self) -> dict[str, float]:
        forces, other = self.contact_summary()
        R = self.data.xmat[self.trunk_body].reshape(3, 3)
        centres = self.data.geom_xpos[self._foot_geoms]
        feet = self.foot_heights()
        return {
            "plant.tilt": float(np.arccos(np.clip(R[2, 2], -1.0, 1.0))),  # trunk z axis vs world z
            "plant.load_ratio": float(np.sum(forces) / self.weight),
            "plant.non_foot_force": float(other),
            **{f"plant.foot_z.{leg}": float(z) for leg, z in zip(LEGS, feet)},
            **{f"plant.foot_x.{leg}": float(p[0]) for leg, p in zip(LEGS, centres)},
            **{f"plant.foot_y.{leg}": float(p[1]) for leg, p in zip(LEGS, centres)},
            **{f"plant.foot_fz.{leg}": float(f) for leg, f in zip(LEGS, forces)},
        }
