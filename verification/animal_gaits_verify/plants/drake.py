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
from ..urdf import read_urdf
from .plant import Sensors
from .mujoco import take_robot_facts, urdf_effort_limits, urdf_foot_collisions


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

    def __init__(self, robot: str, dt: float):
        from pydrake.geometry import (CollisionFilterDeclaration, GeometrySet, HalfSpace, ProximityProperties,
                                      RoleAssign)
        from pydrake.math import RigidTransform
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
        from pydrake.systems.analysis import Simulator
        from pydrake.systems.framework import DiagramBuilder

        urdf_path = take_robot_facts(self, robot, dt)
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
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "floor", friction)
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
            if not np.isclose(by_joint[joint].effort_limit(), efforts[joint]):
                raise ValueError(f"{urdf_path}: Drake's effort limit of {joint} is {by_joint[joint].effort_limit()}, "
                                 f"the URDF's {efforts[joint]}")
            self._u_index[k] = by_joint[joint].input_start()
            self.effort_limits[k] = by_joint[joint].effort_limit()
        self._u = np.zeros(plant.num_actuated_dofs())
        self._actuation = plant.get_actuation_input_port().FixValue(self.plant_context, self._u)

        self.trunk = plant.GetBodyByName(urdf.root_body)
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
        """At rest in the TOML's crouch pose, trunk level, the lowest foot sphere touching z = 0."""
        q_project = np.zeros(19)
        q_project[3] = 1.0
        q_project[7:] = self.crouch
        self._set_state(q_project, np.zeros(18))
        lowest = float(np.min(self.foot_positions()[:, 2] - self._foot_radius))
        q_project[2] = -lowest
        self._set_state(q_project, np.zeros(18))
        self._u[:] = 0.0
        self._actuation.GetMutableData().set_value(self._u)
        self._steps = 0
        self.context.SetTime(0.0)
        self.simulator.Initialize()

    def _set_state(self, q_project: np.ndarray, v_project: np.ndarray) -> None:
        """Set the state from the project's convention (MuJoCo's: [p_W, quat, q], [pdot_W, w_B, qd])."""
        R = quaternion_wxyz_to_rotation(q_project[3:7])
        self.plant.SetPositions(self.plant_context, project_q_to_engine(q_project, self.layout))
        self.plant.SetVelocities(self.plant_context, T_drake(R, self.layout) @ v_project)

    def set_state(self, q_project, v_project) -> None:
        """Set an arbitrary state in the project's convention (used by the sensor-conversion test)."""
        self._set_state(np.asarray(q_project, dtype=float), np.asarray(v_project, dtype=float))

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
        self._u[self._u_index] = np.asarray(tau, dtype=float)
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
        """Lowest point of each foot sphere above the floor (negative: penetration), FR, FL, RR, RL."""
        return self.foot_positions()[:, 2] - self._foot_radius

    def contact_summary(self) -> tuple[np.ndarray, float]:
        """(floor normal force on each foot (4,) in N, floor normal force on non-foot bodies in N)."""
        results = self.plant.get_contact_results_output_port().Eval(self.plant_context)
        forces = np.zeros(len(LEGS))
        other = 0.0
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if self._floor_body not in (a, b):
                continue
            robot_body = b if a == self._floor_body else a
            # The floor's normal is +z; contact_force() acts on B: its z part is the normal force
            # (negated when the robot is A), whichever body Drake listed first.
            fz = abs(float(info.contact_force()[2]))
            leg = self._foot_bodies.get(robot_body)
            if leg is None:
                other += fz
            else:
                forces[leg] += fz
        return forces, other

    def record(self) -> dict[str, float]:
        forces, other = self.contact_summary()
        R = self.plant.EvalBodyPoseInWorld(self.plant_context, self.trunk).rotation().matrix()
        feet = self.foot_positions()
        heights = feet[:, 2] - self._foot_radius
        return {
            "plant.tilt": float(np.arccos(np.clip(R[2, 2], -1.0, 1.0))),  # trunk z axis vs world z
            "plant.load_ratio": float(np.sum(forces) / self.weight),
            "plant.non_foot_force": float(other),
            **{f"plant.foot_z.{leg}": float(z) for leg, z in zip(LEGS, heights)},
            **{f"plant.foot_x.{leg}": float(p[0]) for leg, p in zip(LEGS, feet)},
            **{f"plant.foot_y.{leg}": float(p[1]) for leg, p in zip(LEGS, feet)},
            **{f"plant.foot_fz.{leg}": float(f) for leg, f in zip(LEGS, forces)},
        }


def _body_index(i: int):
    from pydrake.multibody.tree import BodyIndex

    return BodyIndex(i)
