"""The Drake plant: robots/<name>.urdf in a discrete MultibodyPlant (SAP, point contact) on a floor.

What is added to the URDF (which has no floor and no friction of its own):
- the URDF's `floating` joint world -> trunk is left as Drake's free body (QuaternionFloatingJoint,
  Drake warns and engines.py filters that known warning);
- the 12 JointActuators come from the URDF's <transmission>s (reduction 1, no rotor inertia); in
  discrete mode Drake clamps the actuation to each actuator's effort limit, which Drake reads from
  the joint's <limit effort>: the same limits as the MuJoCo plant's ctrlrange;
- time step = the FMU's communication step (1/480 s), discrete_contact_approximation "sap",
  contact_model "point" (the URDF has no hydroelastic properties, so point contact is what
  "hydroelastic_with_fallback" would also give; saying it makes the choice explicit);
- a floor half-space at z = 0 with Coulomb friction mu = the TOML's `[contact] friction_coefficient`
  (static = dynamic), and the same mu replaced onto every robot collision geometry: Drake combines
  friction harmonically (2 mu1 mu2 / (mu1 + mu2)), so equal values give exactly mu, as the MuJoCo
  plant's max rule does;
- no self-collision (all robot geometries filtered against each other), as in the MuJoCo plant;
- point-contact stiffness and dissipation: not in the URDF, so Drake estimates them from its
  penetration allowance (default 1 mm); `contact_parameters()` reports what it used.

A PlantSetup (plants/setup.py; default: all of the above unchanged) changes the plant: the friction
coefficient; the terrain (terrain.py) as the `floor` half space posed (tilted or lowered), a `step`
box, and a grid of `rough_<i>_<j>` boxes (Drake has no height field, and point contact treats a mesh
as its convex hull); each payload a body `payload_<k>` with a point mass, welded to the trunk at its
offset (trunk frame) before Finalize; the motor strength as the actuators' effort limits (set before
Finalize) times the scale and the applied actuation times the scale (the FMU's tau, clamped to the
URDF effort, then scaled); the trunk's mass and rotational inertia about its COM as parameters in
the context (RigidBody.SetSpatialInertiaInBodyFrame, COM kept). All terrain is on the world body, so
every terrain contact counts as floor contact. At run time set_external_force(f_W) sets an
ExternallyAppliedSpatialForce on the trunk at its COM through the applied spatial force input port.

State <-> FMU inputs, by joint name through engines.drake_layout (the same layout the dynamics
comparison uses): Drake's q = [qw qx qy qz, x y z, joints], v = [w_WB (WORLD), v_WBo (WORLD),
joint rates]. The FMU wants base.w in BODY axes, so base.w = R_WBᵀ w_WB; base.v = v_WBo as is.
conventions.T_drake(R) is the map v_drake = T v_project; it is orthogonal (a permutation and a
rotation), so v_project = Tᵀ v_drake.
"""

from __future__ import annotations

import logging

import numpy as np

from ..conventions import LEGS, PROJECT_JOINT_NAMES, T_drake, project_q_to_engine, quaternion_wxyz_to_rotation
from ..engines import drake_layout
from ..terrain import Terrain, terrain_for
from ..urdf import read_urdf
from .mujoco import RECORD_NAMES, record_row, take_robot_facts, urdf_effort_limits, urdf_foot_collisions
from .plant import Sensors
from .setup import PlantSetup


class _HalfSpaceDeformableWarning(logging.Filter):
    """Drake warns once per plant that a rigid half space gets no deformable contact; the plant has
    no deformable bodies, so the warning says nothing about this model. Other warnings still show."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "half spaces are not currently supported for deformable contact" not in record.getMessage()


_drake_logger = logging.getLogger("drake")
if not any(isinstance(f, _HalfSpaceDeformableWarning) for f in _drake_logger.filters):
    _drake_logger.addFilter(_HalfSpaceDeformableWarning())


class DrakePlant:
    name = "drake"

    def __init__(self, robot: str, dt: float, setup: PlantSetup | None = None):
        from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, ProximityProperties, RoleAssign
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
        from pydrake.systems.analysis import Simulator
        from pydrake.systems.framework import DiagramBuilder

        urdf_path = take_robot_facts(self, robot, dt, setup)
        setup = self.setup
        urdf = read_urdf(urdf_path)
        feet = urdf_foot_collisions(urdf_path)
        efforts = urdf_effort_limits(urdf_path)

        builder = DiagramBuilder()
        plant_config = MultibodyPlantConfig(time_step=self.dt, discrete_contact_approximation="sap",
                                            contact_model="point")
        self._plant_config = plant_config
        plant, scene_graph = AddMultibodyPlant(plant_config, builder)
        Parser(plant).AddModels(str(urdf_path))
        friction = CoulombFriction(self.friction, self.friction)
        self.terrain = terrain_for(setup.terrain, "drake")
        register_terrain(plant, self.terrain, friction)
        trunk = plant.GetBodyByName(urdf.root_body)
        weld_payloads(plant, trunk, setup.payloads)
        if setup.zero_gravity:
            plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
        motor_scale = setup.motor_strength_scale
        if motor_scale != 1.0:
            for a in plant.GetJointActuatorIndices():
                actuator = plant.get_joint_actuator(a)
                actuator.set_effort_limit(actuator.effort_limit() * motor_scale)
        plant.Finalize()

        inspector = scene_graph.model_inspector()
        robot_geometries = [g for b in range(1, plant.num_bodies())
                            for g in plant.GetCollisionGeometriesForBody(plant.get_body(_body_index(b)))]
        for g in robot_geometries:
            props = ProximityProperties(inspector.GetProximityProperties(g))
            props.UpdateProperty("material", "coulomb_friction", friction)
            scene_graph.AssignRole(plant.get_source_id(), g, props, RoleAssign.kReplace)
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeWithin(GeometrySet(robot_geometries)))

        diagram = builder.Build()
        self.plant, self.diagram = plant, diagram
        self.simulator = Simulator(diagram)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.layout = drake_layout(plant, urdf)
        self._nq, self._nv = plant.num_positions(), plant.num_velocities()

        # Actuation vector entries by joint name (Drake indexes it by input_start()).
        self._u_index = np.empty(len(PROJECT_JOINT_NAMES), dtype=int)
        self.effort_limits = np.empty(len(PROJECT_JOINT_NAMES))
        by_joint = {}
        for a in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(a)
            by_joint[actuator.joint().name()] = actuator
        for k, joint in enumerate(PROJECT_JOINT_NAMES):
            if joint not in by_joint:
                raise ValueError(f"{urdf_path}: joint {joint} has no <transmission> (Drake made no actuator for it)")
            if not np.isclose(by_joint[joint].effort_limit(), efforts[joint] * motor_scale):
                raise ValueError(f"{urdf_path}: Drake's effort limit of {joint} is {by_joint[joint].effort_limit()}, "
                                 f"the URDF's {efforts[joint]} x motor strength {motor_scale}")
            self._u_index[k] = by_joint[joint].input_start()
            # The clamp on the commanded (FMU) torque: the URDF's effort, as in the MuJoCo plant.
            self.effort_limits[k] = efforts[joint]
        self.motor_strength_scale = motor_scale
        self._u = np.zeros(plant.num_actuated_dofs())
        self._actuation = plant.get_actuation_input_port().FixValue(self.plant_context, self._u)

        self.trunk = trunk
        scale_trunk_in_context(plant, self.plant_context, trunk, setup.trunk_mass_scale, setup.trunk_inertia_scale)
        self._applied_force = plant.get_applied_spatial_force_input_port().FixValue(self.plant_context, [])
        self.external_force = np.zeros(3)
        self._foot_frames = [plant.GetBodyByName(f"{leg}_foot").body_frame() for leg in LEGS]
        self._foot_bodies = {plant.GetBodyByName(f"{leg}_foot").index(): i for i, leg in enumerate(LEGS)}
        self._foot_radius = np.array([r for _, r in feet.values()])
        self.total_mass = float(plant.CalcTotalMass(self.plant_context))
        self.weight = self.total_mass * float(np.linalg.norm(plant.gravity_field().gravity_vector()))
        self._floor_body = plant.world_body().index()
        self._steps = 0
        self.reset()

    @property
    def time(self) -> float:
        # n * dt, multiplied, never accumulated (as in cosim.py).
        return self._steps * self.dt

    def contact_parameters(self) -> dict[str, float | str]:
        """The contact model as Drake will use it (for the comparison report)."""
        c = self._plant_config
        return {
            "discrete_contact_approximation": c.discrete_contact_approximation,
            "contact_model": c.contact_model,
            "penetration_allowance_m": float(c.penetration_allowance),
            "stiction_tolerance_m_per_s": float(c.stiction_tolerance),
            # The URDF sets no point_contact_stiffness or dissipation, so Drake estimates both
            # from the penetration allowance; this is the time scale of that estimate.
            "penalty_method_time_scale_s": float(self.plant.get_contact_penalty_method_time_scale()),
            "friction_coefficient": self.friction,
        }

    def reset(self) -> None:
        """At rest in the TOML's crouch pose, trunk level above the origin, the lowest foot sphere
        touching the ground (z = 0 when flat); no external force."""
        q_project = np.zeros(19)
        q_project[3] = 1.0
        q_project[7:] = self.crouch
        self._set_state(q_project, np.zeros(18))
        q_project[2] = -float(np.min(self.foot_heights()))
        self._set_state(q_project, np.zeros(18))
        self._u[:] = 0.0
        self._actuation.GetMutableData().set_value(self._u)
        self.set_external_force(np.zeros(3))
        self._steps = 0
        self.context.SetTime(0.0)
        self.simulator.Initialize()

    def set_external_force(self, force_world) -> None:
        """A force (N, world frame) on the trunk at its COM for the following steps, until changed."""
        from pydrake.multibody.math import SpatialForce
        from pydrake.multibody.plant import ExternallyAppliedSpatialForce

        self.external_force = np.array(force_world, dtype=float).reshape(3)
        if not np.any(self.external_force):
            self._applied_force.GetMutableData().set_value([])
            return
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self.trunk.index()
        applied.p_BoBq_B = self.trunk.CalcCenterOfMassInBodyFrame(self.plant_context)
        applied.F_Bq_W = SpatialForce(np.zeros(3), self.external_force)
        self._applied_force.GetMutableData().set_value([applied])

    def _set_state(self, q_project: np.ndarray, v_project: np.ndarray) -> None:
        """Set the state from the project's convention (MuJoCo's: [p_W, quat, q], [pdot_W, w_B, qd])."""
        R = quaternion_wxyz_to_rotation(q_project[3:7])
        self.plant.SetPositions(self.plant_context, project_q_to_engine(q_project, self.layout))
        self.plant.SetVelocities(self.plant_context, T_drake(R, self.layout) @ v_project)

    def set_state(self, q_project, v_project) -> None:
        """Set an arbitrary state in the project's convention (used by the sensor-conversion test)."""
        self._set_state(np.asarray(q_project, dtype=float), np.asarray(v_project, dtype=float))

    def sensor_vector(self) -> np.ndarray:
        return self.sensors().vector()

    def sensors(self) -> Sensors:
        lay = self.layout
        q = self.plant.GetPositions(self.plant_context)
        v = self.plant.GetVelocities(self.plant_context)
        # Drake's discrete step does not keep the quaternion coordinates at unit norm (after hard
        # impacts the norm drifts by ~1e-3); Drake itself uses q / |q| as the orientation, and
        # that is what the FMU's attitude input is.
        quat = q[lay.base_quaternion_q:lay.base_quaternion_q + 4]
        quat = quat / np.linalg.norm(quat)
        v_project = T_drake(quaternion_wxyz_to_rotation(quat), lay).T @ v
        return Sensors(
            base_p=q[lay.base_position_q:lay.base_position_q + 3].copy(),
            base_quat=quat,
            base_v=v_project[0:3],
            base_w=v_project[3:6],
            q=q[list(lay.joint_q)].copy(),
            qd=v[list(lay.joint_v)].copy(),
        )

    def apply_torques(self, tau) -> None:
        """The FMU's torques (N.m, FR, FL, RR, RL x hip, thigh, calf), clamped to the URDF effort and
        times the motor strength (Drake's own clamp is the scaled effort, so it is the same clamp)."""
        tau = np.asarray(tau, dtype=float)
        if self.motor_strength_scale != 1.0:
            tau = np.clip(tau, -self.effort_limits, self.effort_limits) * self.motor_strength_scale
        self._u[self._u_index] = tau
        self._actuation.GetMutableData().set_value(self._u)

    def step(self) -> None:
        self._steps += 1
        self.simulator.AdvanceTo(self._steps * self.dt)

    def foot_positions(self) -> np.ndarray:
        """Centres of the foot spheres in world (4, 3), FR, FL, RR, RL."""
        W = self.plant.world_frame()
        origin = np.zeros((3, 1))
        return np.array([self.plant.CalcPointsPositions(self.plant_context, f, origin, W)[:, 0]
                         for f in self._foot_frames])

    def foot_heights(self) -> np.ndarray:
        """How far each foot sphere can drop straight down before it touches the ground (m;
        negative: penetration; the height of its lowest point above a flat floor), FR, FL, RR, RL."""
        return np.array([self.terrain.drop_to_contact(c, r) for c, r in zip(self.foot_positions(), self._foot_radius)])

    def contact_summary(self) -> tuple[np.ndarray, float]:
        """(ground normal force on each foot (4,) in N, ground normal force on non-foot bodies in N);
        every terrain geometry is on the world body, so contact with the world body is ground contact."""
        results = self.plant.get_contact_results_output_port().Eval(self.plant_context)
        forces = np.zeros(len(LEGS))
        other = 0.0
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if self._floor_body not in (a, b):
                continue
            robot_body = b if a == self._floor_body else a
            # The normal component of contact_force() (on B) along the contact normal, whichever body
            # Drake listed first; on the flat floor the normal is +-z, so this is |f_z| exactly.
            fz = abs(float(np.dot(info.contact_force(), info.point_pair().nhat_BA_W)))
            leg = self._foot_bodies.get(robot_body)
            if leg is None:
                other += fz
            else:
                forces[leg] += fz
        return forces, other

    @property
    def record_names(self) -> tuple[str, ...]:
        return RECORD_NAMES

    def record_values(self, out: np.ndarray | None = None) -> np.ndarray:
        """record()'s values in RECORD_NAMES order (the MuJoCo plant's columns, the same rules),
        written into `out` and returned, or a fresh array."""
        forces, other = self.contact_summary()
        R = self.plant.EvalBodyPoseInWorld(self.plant_context, self.trunk).rotation().matrix()
        feet = self.foot_positions()
        tilt = np.arccos(np.clip(R[2, 2], -1.0, 1.0))  # trunk z vs world z
        return record_row(out, tilt, np.sum(forces) / self.weight, other, feet, self._foot_radius, forces,
                          self.external_force)

    def record(self) -> dict[str, float]:
        return dict(zip(RECORD_NAMES, map(float, self.record_values())))


# Half extent (m) in x and y of the floor box used instead of a HalfSpace under the rough grid.
FLOOR_BOX_HALF_EXTENT = 50.0


def register_terrain(plant, terrain: Terrain, friction) -> None:
    """The terrain's geometry on the world body (proximity role, the given CoulombFriction)."""
    from pydrake.geometry import Box, HalfSpace
    from pydrake.math import RigidTransform

    world = plant.world_body()
    plane = terrain.plane
    if terrain.grid is not None:
        # Drake 1.51 crashes (segmentation fault while registering) with a HalfSpace and more than
        # about 45 boxes on the world body, so under a box grid the level floor is a large box.
        assert plane.normal == (0.0, 0.0, 1.0), "a box grid lies on a level floor"
        half = (FLOOR_BOX_HALF_EXTENT, FLOOR_BOX_HALF_EXTENT, 0.5)
        floor = Box(*(2 * h for h in half))
        X_WG = RigidTransform([plane.point[0], plane.point[1], plane.point[2] - half[2]])
        plant.RegisterCollisionGeometry(world, X_WG, floor, "floor", friction)
    else:
        if plane.normal == (0.0, 0.0, 1.0) and plane.point == (0.0, 0.0, 0.0):
            X_WG = RigidTransform()
        else:
            X_WG = HalfSpace.MakePose(np.asarray(plane.normal), np.asarray(plane.point))
        plant.RegisterCollisionGeometry(world, X_WG, HalfSpace(), "floor", friction)
    for box in terrain.boxes:
        size = [2 * h for h in box.half_size]
        plant.RegisterCollisionGeometry(world, RigidTransform(list(box.centre)), Box(*size), box.name, friction)
    if terrain.grid is not None:
        grid = terrain.grid
        bottom = float(np.min(grid.heights)) - 0.5
        for (i, j), top in np.ndenumerate(grid.heights):
            X_WB = RigidTransform([grid.x0 + j * grid.cell, grid.y0 + i * grid.cell, 0.5 * (float(top) + bottom)])
            box = Box(grid.cell, grid.cell, float(top) - bottom)
            plant.RegisterCollisionGeometry(world, X_WB, box, f"rough_{i}_{j}", friction)


def weld_payloads(plant, trunk, payloads) -> None:
    """Each payload a body with a point mass at its origin, welded to the trunk at its offset."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import SpatialInertia, UnitInertia

    for k, payload in enumerate(payloads):
        inertia = SpatialInertia(payload.mass, np.zeros(3), UnitInertia(0.0, 0.0, 0.0))
        body = plant.AddRigidBody(f"payload_{k}", trunk.model_instance(), inertia)
        plant.WeldFrames(trunk.body_frame(), body.body_frame(), RigidTransform(list(payload.offset)))


def scale_trunk_in_context(plant, context, trunk, mass_scale: float, inertia_scale: float) -> None:
    """The trunk's mass and rotational inertia about its COM scaled, as parameters in the context."""
    if mass_scale == 1.0 and inertia_scale == 1.0:
        return
    from pydrake.multibody.tree import SpatialInertia

    M_BBo_B = trunk.CalcSpatialInertiaInBodyFrame(context)
    p_BoBcm_B = M_BBo_B.get_com()
    I_BBcm_B = M_BBo_B.Shift(p_BoBcm_B).CalcRotationalInertia()
    scaled = SpatialInertia.MakeFromCentralInertia(M_BBo_B.get_mass() * mass_scale, p_BoBcm_B,
                                                   I_BBcm_B * inertia_scale)
    trunk.SetSpatialInertiaInBodyFrame(context, scaled)


def _body_index(i: int):
    from pydrake.multibody.tree import BodyIndex

    return BodyIndex(i)
