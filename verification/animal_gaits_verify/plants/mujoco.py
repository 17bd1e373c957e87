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

A PlantSetup (plants/setup.py; default: all of the above unchanged) changes the model before
compile: the friction coefficient; the trunk body's mass and its full inertia (about its COM) scaled
through MjSpec; each payload a body `payload_<k>` (no joint, so welded) with a point mass at its
offset in the trunk frame (MuJoCo fuses it into the trunk body at compile: the trunk's mass, COM
and inertia then include it); the motor strength as every motor's gear (the FMU's tau is still clamped
to ctrlrange = +-effort, then multiplied by the gear: applied torque and clamp both scale); the
terrain (terrain.py) as the `floor` plane moved or tilted, a `step` box, and a `rough` hfield. All
terrain geoms count as floor for contact_summary(). At run time set_external_force(f_W) writes
data.xfrc_applied of the trunk (a force at the trunk body's COM, world frame).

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
from ..terrain import Terrain, terrain_for
from .plant import Sensors
from .setup import PlantSetup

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


def take_robot_facts(plant, robot: str, dt: float, setup: PlantSetup | None = None) -> Path:
    """Set what every plant takes from robots/<name>.toml (robot, dt, config, nominal_base_height,
    crouch, friction: the setup's if it overrides it) and the setup itself on `plant`; returns the
    robot's URDF path."""
    plant.robot = paths.robot_name(robot)
    plant.dt = float(dt)
    urdf, toml_path = robot_files(robot)
    plant.config = tomllib.loads(toml_path.read_text())
    plant.nominal_base_height = float(plant.config["stand"]["base_height"])
    plant.crouch = np.array(plant.config["stand"]["crouch_joint_angles"], dtype=float)
    plant.setup = setup or PlantSetup()
    toml_friction = float(plant.config["contact"]["friction_coefficient"])
    plant.friction = toml_friction if plant.setup.friction is None else float(plant.setup.friction)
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

    def __init__(self, robot: str, dt: float, setup: PlantSetup | None = None):
        import mujoco

        self._mj = mujoco
        urdf = take_robot_facts(self, robot, dt, setup)
        setup = self.setup
        efforts = urdf_effort_limits(urdf)
        feet = urdf_foot_collisions(urdf)

        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        spec.option.timestep = self.dt
        if setup.zero_gravity:
            spec.option.gravity = [0.0, 0.0, 0.0]
        foot_names = {name for name, _ in feet.values()}
        for geom in spec.geoms:
            geom.contype, geom.conaffinity = _ROBOT_CONTYPE, _ROBOT_CONAFFINITY
            if geom.name in foot_names:
                geom.friction = [self.friction, geom.friction[1], geom.friction[2]]
        self.terrain = terrain_for(setup.terrain, "mujoco")
        terrain_geoms = add_terrain(mujoco, spec, self.terrain, self.friction)
        trunk = free_body_of(mujoco, spec, urdf)
        scale_inertial(trunk, setup.trunk_mass_scale, setup.trunk_inertia_scale)
        for k, payload in enumerate(setup.payloads):
            body = trunk.add_body()
            body.name = f"payload_{k}"
            body.pos = list(payload.offset)
            body.mass = payload.mass
            # A point mass at the body origin. ipos must be given: left unset, MuJoCo 4.0.1 fuses
            # this jointless body into the trunk with its mass at twice the offset.
            body.ipos = [0.0, 0.0, 0.0]
            body.inertia = [0.0, 0.0, 0.0]
            body.explicitinertial = True
        for joint in PROJECT_JOINT_NAMES:
            if joint not in efforts:
                raise ValueError(f"{urdf}: joint {joint} has no <limit effort>")
            act = spec.add_actuator()
            act.name = f"{joint}_motor"
            act.target = joint
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            act.set_to_motor()
            act.gear = [setup.motor_strength_scale, 0, 0, 0, 0, 0]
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
        self._terrain_geoms = frozenset(model.geom(name).id for name in terrain_geoms)
        # Per geom: 1 if it is ground, and the leg whose foot it is (-1: not a foot), so that the
        # contacts of a step are sorted in bulk.
        self._is_ground_list = [g in self._terrain_geoms for g in range(model.ngeom)]
        foot_leg = {int(g): leg for leg, g in enumerate(self._foot_geoms)}
        self._foot_leg_list = [foot_leg.get(g, -1) for g in range(model.ngeom)]
        self._pyramidal = model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
        # The sensors as one gather from [qpos, qvel], in Sensors' field order.
        nq = model.nq
        self._sensor_index = np.concatenate([
            np.arange(self._qfree, self._qfree + 7), nq + np.arange(self._vfree, self._vfree + 6),
            self._qj, nq + self._vj])
        self.effort_limits = np.array([efforts[j] for j in PROJECT_JOINT_NAMES])
        self.total_mass = float(np.sum(model.body_mass))
        self.weight = self.total_mass * float(np.linalg.norm(model.opt.gravity))
        self.external_force = np.zeros(3)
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
        """At rest in the TOML's crouch pose, trunk level above the origin, the lowest foot sphere
        touching the ground (z = 0 when flat); no external force."""
        mj, m, d = self._mj, self.model, self.data
        mj.mj_resetData(m, d)
        d.qpos[self._qfree:self._qfree + 7] = [0, 0, 0, 1, 0, 0, 0]
        d.qpos[self._qj] = self.crouch
        mj.mj_kinematics(m, d)
        d.qpos[self._qfree + 2] = -float(np.min(self.foot_heights()))
        mj.mj_forward(m, d)
        self.set_external_force(np.zeros(3))

    def set_external_force(self, force_world) -> None:
        """A force (N, world frame) on the trunk at its COM for the following steps, until changed."""
        self.external_force = np.array(force_world, dtype=float).reshape(3)
        self.data.xfrc_applied[self.trunk_body, :3] = self.external_force
        self.data.xfrc_applied[self.trunk_body, 3:] = 0.0

    def set_state(self, q_project, v_project) -> None:
        """Set an arbitrary state in the project's convention (MuJoCo's free joint: the same)."""
        d = self.data
        q_project, v_project = np.asarray(q_project, dtype=float), np.asarray(v_project, dtype=float)
        d.qpos[self._qfree:self._qfree + 7] = q_project[0:7]
        d.qvel[self._vfree:self._vfree + 6] = v_project[0:6]
        d.qpos[self._qj] = q_project[7:]
        d.qvel[self._vj] = v_project[6:]
        self._mj.mj_forward(self.model, d)

    def sensor_vector(self) -> np.ndarray:
        """The sensors (plant.SENSOR_FIELDS order) gathered from qpos and qvel, a fresh array."""
        return np.concatenate([self.data.qpos, self.data.qvel])[self._sensor_index]

    def sensors(self) -> Sensors:
        return Sensors.from_vector(self.sensor_vector())

    def apply_torques(self, tau) -> None:
        self.data.ctrl[self._act] = np.asarray(tau, dtype=float)

    def step(self) -> None:
        self._mj.mj_step(self.model, self.data)

    def foot_heights(self) -> np.ndarray:
        """How far each foot sphere can drop straight down before it touches the ground (m;
        negative: penetration; the height of its lowest point above a flat floor), FR, FL, RR, RL."""
        centres = self.data.geom_xpos[self._foot_geoms]
        return np.array([self.terrain.drop_to_contact(c, r) for c, r in zip(centres, self._foot_radius)])

    def contact_summary(self) -> tuple[np.ndarray, float]:
        """(ground normal force on each foot (4,) in N, ground normal force on non-foot geoms in N);
        every terrain geom (floor plane, step box, rough hfield) is ground.

        The normal force of a contact is decoded from its constraint forces as mj_contactForce
        does: with pyramidal cones the sum over its 2 (dim - 1) pyramid edges (dim 1: its one
        frictionless row), with elliptic cones its first row; a contact beyond its margin
        (efc_address -1) carries none. Read in bulk and summed in a plain loop: a step has a
        handful of contacts, too few for array arithmetic to pay."""
        d = self.data
        forces, other = [0.0] * len(LEGS), 0.0
        if d.ncon == 0:
            return np.array(forces), other
        contacts = d.contact
        efc = d.efc_force.tolist()
        is_ground, foot_leg = self._is_ground_list, self._foot_leg_list
        for (g1, g2), address, dim in zip(contacts.geom.tolist(), contacts.efc_address.tolist(),
                                          contacts.dim.tolist()):
            if is_ground[g1] == is_ground[g2] or address < 0:
                continue  # not robot <-> ground (the contact filter allows nothing else), or no force
            rows = (2 * (dim - 1) if dim > 1 else 1) if self._pyramidal else 1
            normal = 0.0
            for k in range(address, address + rows):
                normal += efc[k]
            leg = foot_leg[g2 if is_ground[g1] else g1]
            if leg >= 0:
                forces[leg] += normal
            else:
                other += normal
        return np.array(forces), other

    @property
    def record_names(self) -> tuple[str, ...]:
        return RECORD_NAMES

    def record_values(self, out: np.ndarray | None = None) -> np.ndarray:
        """record()'s values in RECORD_NAMES order, without building the dict: written into `out`
        (a preallocated row, e.g. of the co-simulation loop's table) and returned, or a fresh array."""
        forces, other = self.contact_summary()
        d = self.data
        r22 = float(d.xmat[self.trunk_body, 8])  # R[2, 2]: trunk z axis vs world z
        centres = d.geom_xpos[self._foot_geoms]
        return record_row(out, np.arccos(min(max(r22, -1.0), 1.0)), sum(forces) / self.weight, other,
                          centres, self._foot_radius, forces, self.external_force)

    def record(self) -> dict[str, float]:
        return dict(zip(RECORD_NAMES, map(float, self.record_values())))


# The plant columns of every record (plant.py's list), in record_values() order.
RECORD_NAMES = (
    "plant.tilt", "plant.load_ratio", "plant.non_foot_force",
    *(f"plant.foot_{axis}.{leg}" for axis in ("z", "x", "y", "fz") for leg in LEGS),
    *(f"plant.push_f{axis}" for axis in "xyz"),
)


def record_row(out: np.ndarray | None, tilt: float, load_ratio: float, non_foot_force: float,
               foot_centres: np.ndarray, foot_radius, foot_forces, push_force) -> np.ndarray:
    """One record in RECORD_NAMES order, written into `out` (or a fresh array) and returned: the
    layout both plants share. foot_centres (4, 3) world, foot_radius a scalar or (4,) (the foot z
    column is the sphere's lowest point), foot_forces (4,) N, push_force (3,) N."""
    row = np.empty(len(RECORD_NAMES)) if out is None else out
    row[0] = tilt
    row[1] = load_ratio
    row[2] = non_foot_force
    row[3:7] = foot_centres[:, 2] - foot_radius
    row[7:11] = foot_centres[:, 0]
    row[11:15] = foot_centres[:, 1]
    row[15:19] = foot_forces
    row[19:22] = push_force
    return row


def free_body_of(mujoco, spec, urdf: Path):
    """The MjSpec body that carries the free joint (the URDF's floating joint's child: the trunk)."""
    bodies = [b for b in spec.bodies if any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in b.joints)]
    if len(bodies) != 1:
        raise ValueError(f"{urdf}: expected one free joint (the URDF floating joint), found {len(bodies)}")
    return bodies[0]


def scale_inertial(body, mass_scale: float, inertia_scale: float) -> None:
    """Scale a body's mass and its rotational inertia about its COM (both representations MjSpec
    may hold: principal `inertia` and `fullinertia`), leaving the COM where it is."""
    if mass_scale != 1.0:
        body.mass = body.mass * mass_scale
    if inertia_scale != 1.0:
        body.inertia = [x * inertia_scale for x in body.inertia]
        body.fullinertia = [x * inertia_scale for x in body.fullinertia]


def add_terrain(mujoco, spec, terrain: Terrain, friction: float) -> list[str]:
    """Add the terrain's geometry to the world body (floor contact bits, the given friction); returns
    the names of the geoms added (all of them are ground)."""
    geoms = []

    def ground_geom(name: str):
        geom = spec.worldbody.add_geom()
        geom.name = name
        geom.friction = [friction, geom.friction[1], geom.friction[2]]
        geom.contype, geom.conaffinity = _FLOOR_CONTYPE, _FLOOR_CONAFFINITY
        geoms.append(name)
        return geom

    floor = ground_geom("floor")
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 1.0]  # infinite plane
    plane = terrain.plane
    if plane.normal != (0.0, 0.0, 1.0) or plane.point != (0.0, 0.0, 0.0):
        floor.pos = list(plane.point)
        floor.quat = list(quaternion_z_to(np.asarray(plane.normal)))
    for box in terrain.boxes:
        geom = ground_geom(box.name)
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.pos = list(box.centre)
        geom.size = list(box.half_size)
    if terrain.grid is not None:
        grid = terrain.grid
        low, high = float(np.min(grid.heights)), float(np.max(grid.heights))
        field = spec.add_hfield()
        field.name = "rough"
        field.nrow, field.ncol = grid.heights.shape
        half_x, half_y = 0.5 * (grid.x_max - grid.x0), 0.5 * (grid.y_max - grid.y0)
        # size: x and y half extents, elevation range, base thickness below the lowest point.
        field.size = [half_x, half_y, high - low, 0.5]
        # MuJoCo rescales the samples to [0, 1] itself; rows run along +y, columns along +x.
        field.userdata = list(((grid.heights - low) / (high - low)).ravel())
        geom = ground_geom("rough")
        geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
        geom.hfieldname = "rough"
        geom.pos = [grid.x0 + half_x, grid.y0 + half_y, low]
    return geoms


def quaternion_z_to(normal: np.ndarray) -> np.ndarray:
    """The (w, x, y, z) quaternion of the shortest rotation taking world z to the unit `normal`."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, normal)
    s, c = np.linalg.norm(axis), float(np.dot(z, normal))
    if s < 1e-15:
        return np.array([1.0, 0.0, 0.0, 0.0])
    angle = np.arctan2(s, c)
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis / s])
