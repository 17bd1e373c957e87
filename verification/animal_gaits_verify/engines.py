"""Load one robot URDF into MuJoCo, Drake and Pinocchio, and evaluate it in each engine's OWN coordinates.

Nothing here converts to the project's convention (that is conventions.py). Each engine exposes:

    name, layout (a conventions.CoordinateLayout found by joint name), total_mass,
    evaluate(q_E, v_E, a_E) -> NativeQuantities

where a_E is the engine-coordinate acceleration at which the foot acceleration is evaluated
(the caller passes Ṫ_E v so that it corresponds to the project's vdot = 0).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .conventions import PROJECT_FOOT_FRAMES, PROJECT_JOINT_NAMES, CoordinateLayout
from .urdf import Urdf, read_urdf


@dataclass
class NativeQuantities:
    """One state evaluated by one engine, in that engine's coordinates (vectors of length nv_E)."""

    M: np.ndarray               # (nv, nv) mass matrix
    c: np.ndarray               # (nv,) Coriolis + centrifugal force only, no gravity
    g: np.ndarray               # (nv,) generalized gravity force, left-hand-side sign (M vdot + c + g = tau)
    foot_pos: np.ndarray        # (4, 3) world
    foot_jac: np.ndarray        # (4, 3, nv) world linear velocity of the foot point
    foot_acc: np.ndarray        # (4, 3) world classical acceleration of the foot point at vdot_E = a_E
    com: np.ndarray             # (3,) world
    com_inertia: np.ndarray     # (3, 3) about the COM, world axes
    body_pos: np.ndarray        # (nb, 3) link frame origins, world
    body_rot: np.ndarray        # (nb, 3, 3) link -> world


def default_body_names(urdf: Urdf) -> list[str]:
    """Root link, then the child link of each project joint (trunk, FR_hip, FR_thigh, FR_calf, ...)."""
    return [urdf.root_body] + [urdf.joints[n].child for n in PROJECT_JOINT_NAMES]


def _check_project_joints(urdf: Urdf) -> None:
    missing = [n for n in PROJECT_JOINT_NAMES if n not in urdf.joints]
    if missing:
        raise ValueError(f"{urdf.path}: joints missing: {missing}")


class MujocoEngine:
    """MuJoCo via MjSpec.from_file, with the URDF's floating joint kept as a free joint."""

    name = "mujoco"

    def __init__(self, urdf_path: str | Path, gravity, body_names=None, foot_frames=PROJECT_FOOT_FRAMES):
        import mujoco

        self._mj = mujoco
        self.urdf = read_urdf(urdf_path)
        _check_project_joints(self.urdf)
        spec = mujoco.MjSpec.from_file(str(urdf_path))
        # Links without <inertial> would otherwise get mass from their collision geometry at
        # density 1000 (the A1 thigh_shoulder cylinders add 0.676 kg): take masses from the file only.
        spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        self.model = spec.compile()
        self.model.opt.gravity[:] = np.asarray(gravity, dtype=float)
        # Contacts do not enter M, bias or kinematics; switching them off keeps mj_forward pure dynamics.
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self.data = mujoco.MjData(self.model)
        m = self.model

        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise ValueError(f"{urdf_path}: MuJoCo found {len(free)} free joints (the base would be welded to the world)")
        self.root_body_id = int(m.jnt_bodyid[free[0]])
        qadr, dadr = int(m.jnt_qposadr[free[0]]), int(m.jnt_dofadr[free[0]])
        self.layout = CoordinateLayout(
            engine=self.name, nq=m.nq, nv=m.nv,
            base_position_q=qadr, base_quaternion_q=qadr + 3, quaternion_order="wxyz",
            base_linear_v=dadr, base_angular_v=dadr + 3,
            joint_q=tuple(int(m.joint(n).qposadr[0]) for n in PROJECT_JOINT_NAMES),
            joint_v=tuple(int(m.joint(n).dofadr[0]) for n in PROJECT_JOINT_NAMES),
        )
        self.total_mass = float(np.sum(m.body_mass))
        # fusestatic merges fixed-joint children (feet, imu, rotors) into their parent body, so every
        # requested frame is found as (moving ancestor body, fixed offset) from the URDF itself.
        self.body_names = list(body_names) if body_names is not None else default_body_names(self.urdf)
        self._bodies = [self._attached(name) for name in self.body_names]
        self._feet = [self._attached(name) for name in foot_frames]

    def _attached(self, link: str):
        ancestor, rotation, position = self.urdf.offset_to_moving_ancestor(link)
        return int(self.model.body(ancestor).id), rotation, position

    def _forward(self, q, v, gravity_on: bool):
        m, d = self.model, self.data
        gravity = m.opt.gravity.copy()
        if not gravity_on:
            m.opt.gravity[:] = 0.0
        d.qpos[:], d.qvel[:], d.qacc[:] = q, v, 0.0
        d.ctrl[:] = 0.0
        self._mj.mj_forward(m, d)
        m.opt.gravity[:] = gravity

    def evaluate(self, q, v, a) -> NativeQuantities:
        mj, m, d = self._mj, self.model, self.data
        nv = m.nv
        # Gravity is split off by evaluating twice, not by subtracting, so c is not the small
        # difference of two large numbers: qfrc_bias = c(q, v) with gravity off, = g(q) at v = 0.
        self._forward(q, np.zeros(nv), gravity_on=True)
        g = d.qfrc_bias.copy()
        self._forward(q, v, gravity_on=False)
        c = d.qfrc_bias.copy()
        M = np.zeros((nv, nv))
        mj.mj_fullM(m, d, M)

        foot_pos, foot_jac, foot_acc = [], [], []
        for body, _, offset in self._feet:
            point = d.xpos[body] + d.xmat[body].reshape(3, 3) @ offset
            jacp, jacp_dot = np.zeros((3, nv)), np.zeros((3, nv))
            mj.mj_jac(m, d, jacp, None, point, body)
            mj.mj_jacDot(m, d, jacp_dot, None, point, body)
            foot_pos.append(point)
            foot_jac.append(jacp)
            foot_acc.append(jacp @ a + jacp_dot @ v)

        com = d.subtree_com[self.root_body_id].copy()
        com_inertia = np.zeros((3, 3))
        for b in range(1, m.nbody):
            R = d.ximat[b].reshape(3, 3)
            r = d.xipos[b] - com
            com_inertia += R @ np.diag(m.body_inertia[b]) @ R.T + m.body_mass[b] * (r @ r * np.eye(3) - np.outer(r, r))

        body_pos, body_rot = [], []
        for body, rotation, offset in self._bodies:
            R = d.xmat[body].reshape(3, 3)
            body_pos.append(d.xpos[body] + R @ offset)
            body_rot.append(R @ rotation)
        return NativeQuantities(M, c, g, np.array(foot_pos), np.array(foot_jac), np.array(foot_acc),
                                com, com_inertia, np.array(body_pos), np.array(body_rot))


class _KnownDrakeUrdfWarnings(logging.Filter):
    """Drop the two Drake URDF warnings that are expected for the project's files (documented in
    robots-and-simulators.md 3.5): `floating` becomes a free body, which is what we want, and joint
    friction is ignored, which does not enter M, b or g. Any other Drake warning still shows."""

    EXPECTED = ("specified as type floating", "non-zero value for the 'friction' attribute")

    def filter(self, record: logging.LogRecord) -> bool:
        return not any(text in record.getMessage() for text in self.EXPECTED)


_drake_logger = logging.getLogger("drake")
if not any(isinstance(f, _KnownDrakeUrdfWarnings) for f in _drake_logger.filters):
    _drake_logger.addFilter(_KnownDrakeUrdfWarnings())


def drake_layout(plant, urdf: Urdf, engine: str = "drake") -> CoordinateLayout:
    """Where the project's coordinates sit in a finalized Drake MultibodyPlant of `urdf` (by name).
    Shared by DrakeEngine and the Drake co-simulation plant (plants/drake.py)."""
    trunk = plant.GetBodyByName(urdf.root_body)
    if not trunk.is_floating_base_body():
        raise ValueError(f"{urdf.path}: Drake did not make {trunk.name()} a floating body")
    qs, vs = trunk.floating_positions_start(), trunk.floating_velocities_start_in_v()
    # QuaternionFloatingJoint: q = [qw qx qy qz, x y z], v = [w_W (3), v_W (3)].
    return CoordinateLayout(
        engine=engine, nq=plant.num_positions(), nv=plant.num_velocities(),
        base_position_q=qs + 4, base_quaternion_q=qs, quaternion_order="wxyz",
        base_linear_v=vs + 3, base_angular_v=vs,
        joint_q=tuple(plant.GetJointByName(n).position_start() for n in PROJECT_JOINT_NAMES),
        joint_v=tuple(plant.GetJointByName(n).velocity_start() for n in PROJECT_JOINT_NAMES),
    )


class DrakeEngine:
    """Drake MultibodyPlant (continuous) from the URDF; the floating joint becomes a free body."""

    name = "drake"

    def __init__(self, urdf_path: str | Path, gravity, body_names=None, foot_frames=PROJECT_FOOT_FRAMES):
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant
        from pydrake.multibody.tree import JacobianWrtVariable

        self._wrt_v = JacobianWrtVariable.kV
        self.urdf = read_urdf(urdf_path)
        _check_project_joints(self.urdf)
        plant = MultibodyPlant(time_step=0.0)
        # Gravity must be set before Finalize.
        plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity, dtype=float))
        # The URDF `floating` joint is left as a free body (QuaternionFloatingJoint): what we want.
        Parser(plant).AddModels(str(urdf_path))
        plant.Finalize()
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self.world = plant.world_frame()

        self.layout = drake_layout(plant, self.urdf)
        self.total_mass = float(plant.CalcTotalMass(self.context))
        self.body_names = list(body_names) if body_names is not None else default_body_names(self.urdf)
        self._bodies = [plant.GetBodyByName(n) for n in self.body_names]
        self._feet = [plant.GetBodyByName(n).body_frame() for n in foot_frames]
        from pydrake.multibody.tree import BodyIndex
        self._all_bodies = [BodyIndex(i) for i in range(1, plant.num_bodies())]  # 0 is the world

    def evaluate(self, q, v, a) -> NativeQuantities:
        plant, ctx, W = self.plant, self.context, self.world
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        M = plant.CalcMassMatrix(ctx)
        c = plant.CalcBiasTerm(ctx)                       # C(q, v) v only
        g = -plant.CalcGravityGeneralizedForces(ctx)      # Drake returns the right-hand-side force: -g

        foot_pos, foot_jac, foot_acc = [], [], []
        origin = np.zeros((3, 1))
        for frame in self._feet:
            foot_pos.append(plant.CalcPointsPositions(ctx, frame, origin, W)[:, 0])
            J = plant.CalcJacobianTranslationalVelocity(ctx, self._wrt_v, frame, origin, W, W)
            bias = plant.CalcBiasTranslationalAcceleration(ctx, self._wrt_v, frame, origin, W, W)[:, 0]
            foot_jac.append(J)
            foot_acc.append(J @ a + bias)

        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        # Spatial inertia of all bodies about the world origin, in world axes, shifted to the COM.
        inertia_W = plant.CalcSpatialInertia(ctx, W, self._all_bodies)
        com_inertia = inertia_W.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()

        poses = [plant.EvalBodyPoseInWorld(ctx, b) for b in self._bodies]
        return NativeQuantities(M, c, g, np.array(foot_pos), np.array(foot_jac), np.array(foot_acc), com,
                                com_inertia, np.array([X.translation() for X in poses]),
                                np.array([X.rotation().matrix() for X in poses]))


class PinocchioEngine:
    """Pinocchio from the URDF; its `floating` joint becomes a FreeFlyer (no root-joint argument needed)."""

    name = "pinocchio"

    def __init__(self, urdf_path: str | Path, gravity, body_names=None, foot_frames=PROJECT_FOOT_FRAMES):
        import pinocchio as pin

        self._pin = pin
        self.urdf = read_urdf(urdf_path)
        _check_project_joints(self.urdf)
        self.model = pin.buildModelFromUrdf(str(urdf_path))
        self.gravity = np.asarray(gravity, dtype=float)
        self.model.gravity.linear = self.gravity
        self.data = self.model.createData()
        model = self.model

        free_id = next((i for i, j in enumerate(model.joints) if j.shortname() == "JointModelFreeFlyer"), None)
        if free_id is None:
            raise ValueError(f"{urdf_path}: Pinocchio built no FreeFlyer root joint")
        base = model.joints[free_id]
        joints = [model.joints[model.getJointId(n)] for n in PROJECT_JOINT_NAMES]
        # FreeFlyer: q = [x y z, qx qy qz qw], v = [v_B (3), w_B (3)]. Legs sorted FL, FR, RL, RR.
        self.layout = CoordinateLayout(
            engine=self.name, nq=model.nq, nv=model.nv,
            base_position_q=base.idx_q, base_quaternion_q=base.idx_q + 3, quaternion_order="xyzw",
            base_linear_v=base.idx_v, base_angular_v=base.idx_v + 3,
            joint_q=tuple(j.idx_q for j in joints), joint_v=tuple(j.idx_v for j in joints),
            joint_nq=tuple(j.nq for j in joints),
        )
        self.total_mass = float(pin.computeTotalMass(model))
        self.body_names = list(body_names) if body_names is not None else default_body_names(self.urdf)
        self._bodies = [self._frame_id(n) for n in self.body_names]
        self._feet = [self._frame_id(n) for n in foot_frames]

    def _frame_id(self, link: str) -> int:
        fid = self.model.getFrameId(link, self._pin.FrameType.BODY)
        if fid >= self.model.nframes:
            raise ValueError(f"Pinocchio has no BODY frame {link!r}")
        return fid

    def evaluate(self, q, v, a) -> NativeQuantities:
        pin, model, data = self._pin, self.model, self.data
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T                  # crba fills only the upper triangle
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        # Coriolis with gravity switched off, so it is not nle - g (a difference of large numbers).
        model.gravity.linear = np.zeros(3)
        c = pin.rnea(model, data, q, v, np.zeros(model.nv)).copy()
        model.gravity.linear = self.gravity

        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        pin.computeJointJacobians(model, data, q)
        pin.forwardKinematics(model, data, q, v, a)       # a = Ṫv: see conventions.py
        pin.updateFramePlacements(model, data)
        foot_pos = [data.oMf[f].translation.copy() for f in self._feet]
        foot_jac = [pin.getFrameJacobian(model, data, f, LWA)[:3].copy() for f in self._feet]
        foot_acc = [pin.getFrameClassicalAcceleration(model, data, f, LWA).linear.copy() for f in self._feet]

        com = pin.centerOfMass(model, data, q).copy()
        pin.ccrba(model, data, q, v)                      # data.Ig: about the COM, world-aligned axes
        com_inertia = data.Ig.inertia.copy()
        pin.framesForwardKinematics(model, data, q)
        body_pos = [data.oMf[f].translation.copy() for f in self._bodies]
        body_rot = [data.oMf[f].rotation.copy() for f in self._bodies]
        return NativeQuantities(M, c, g, np.array(foot_pos), np.array(foot_jac), np.array(foot_acc), com,
                                com_inertia, np.array(body_pos), np.array(body_rot))


ENGINES = {"mujoco": MujocoEngine, "drake": DrakeEngine, "pinocchio": PinocchioEngine}


def load_engines(urdf_path, gravity, body_names=None, foot_frames=PROJECT_FOOT_FRAMES, names=tuple(ENGINES)):
    """All engines for one robot, keyed by name."""
    return {n: ENGINES[n](urdf_path, gravity, body_names, foot_frames) for n in names}
