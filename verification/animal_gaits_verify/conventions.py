"""Coordinate conventions: the project's, each engine's, and the explicit maps between them.

The project's convention (the Rust side; it is MuJoCo's free-joint convention):

    q (19) = [p_W (3), quat_wxyz (4, trunk -> world), 12 joint angles]
    v (18) = [pdot_W (3, trunk-origin velocity in WORLD axes), omega_B (3, in TRUNK axes), 12 joint rates]
    joints ordered FR, FL, RR, RL x hip, thigh, calf.

Every engine uses some other ordering or frame. For each engine E there is a matrix T_E(q) with

    v_E = T_E(q) v

and, because power is coordinate-free (tau_E . v_E = tau . v), generalized forces map with the
transpose. So, with the engine's equations of motion M_E vdot_E + c_E + g_E = tau_E:

    M = T_Eᵀ M_E T_E            g = T_Eᵀ g_E            J = J_E T_E
    b = T_Eᵀ (c_E + M_E Ṫ_E v)   because vdot_E = T_E vdot + Ṫ_E v

The Ṫ_E v term is the only subtle one. It is zero for MuJoCo (T is a constant permutation) and
for Drake (see Tdot_v_drake), but not for Pinocchio, whose base linear velocity is in body axes:
leaving it out gives a ~33 % error in b (robots-and-simulators.md, section 3.1).

For the same reason a project-frame vdot = 0 is vdot_E = Ṫ_E v in engine E; the foot bias
acceleration J̇v must be evaluated in each engine at that acceleration, not at vdot_E = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEGS = ("FR", "FL", "RR", "RL")
LEG_JOINTS = ("hip", "thigh", "calf")
PROJECT_JOINT_NAMES = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in LEG_JOINTS)
PROJECT_FOOT_FRAMES = tuple(f"{leg}_foot" for leg in LEGS)

NQ, NV = 19, 18
# Slices of the project's q and v.
Q_POS, Q_QUAT, Q_JOINTS = slice(0, 3), slice(3, 7), slice(7, 19)
V_LIN, V_ANG, V_JOINTS = slice(0, 3), slice(3, 6), slice(6, 18)


@dataclass(frozen=True)
class CoordinateLayout:
    """Where the project's coordinates sit inside one engine's q and v (found by name, never assumed).

    joint_q / joint_v list, for each project joint in PROJECT_JOINT_NAMES order, the start index in
    the engine's q / v. joint_nq is 1, or 2 for a Pinocchio `continuous` joint stored as (cos, sin).
    """

    engine: str
    nq: int
    nv: int
    base_position_q: int        # start of p_W (3) in q
    base_quaternion_q: int      # start of the quaternion (4) in q
    quaternion_order: str       # "wxyz" or "xyzw"
    base_linear_v: int          # start of the base linear velocity (3) in v
    base_angular_v: int         # start of the base angular velocity (3) in v
    joint_q: tuple[int, ...]
    joint_v: tuple[int, ...]
    joint_nq: tuple[int, ...] = ()


def quaternion_wxyz_to_rotation(quat) -> np.ndarray:
    """Rotation matrix R (trunk -> world) of a quaternion (w, x, y, z); normalized first."""
    w, x, y, z = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def yaw_roll_pitch_wxyz(qw, qx, qy, qz):
    """ZYX Euler angles (yaw, roll, pitch) of quaternions (w, x, y, z), element-wise (arrays or floats)."""
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    roll = np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1.0, 1.0))
    return yaw, roll, pitch


def skew(w) -> np.ndarray:
    """[w]x, so that skew(w) @ u == cross(w, u)."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def project_q_to_engine(q, layout: CoordinateLayout) -> np.ndarray:
    """The engine's q for the project's q (reordering only; positions need no frame change)."""
    q = np.asarray(q, dtype=float)
    out = np.zeros(layout.nq)
    out[layout.base_position_q:layout.base_position_q + 3] = q[Q_POS]
    w, x, y, z = q[Q_QUAT] / np.linalg.norm(q[Q_QUAT])
    quat = [w, x, y, z] if layout.quaternion_order == "wxyz" else [x, y, z, w]
    out[layout.base_quaternion_q:layout.base_quaternion_q + 4] = quat
    joint_nq = layout.joint_nq or (1,) * len(layout.joint_q)
    for angle, iq, nq in zip(q[Q_JOINTS], layout.joint_q, joint_nq):
        if nq == 1:
            out[iq] = angle
        else:  # Pinocchio's unbounded revolute (continuous) joint stores (cos, sin)
            out[iq:iq + 2] = np.cos(angle), np.sin(angle)
    return out


def _velocity_map(layout: CoordinateLayout, linear_block: np.ndarray, angular_block: np.ndarray) -> np.ndarray:
    """T with v_E[lin] = linear_block @ pdot_W, v_E[ang] = angular_block @ omega_B, joints permuted."""
    T = np.zeros((layout.nv, NV))
    lin, ang = layout.base_linear_v, layout.base_angular_v
    T[lin:lin + 3, V_LIN] = linear_block
    T[ang:ang + 3, V_ANG] = angular_block
    for k, iv in enumerate(layout.joint_v):
        T[iv, 6 + k] = 1.0
    return T


def T_mujoco(R: np.ndarray, layout: CoordinateLayout) -> np.ndarray:
    """v_mj = T_mujoco v. MuJoCo's free joint is the project's convention (pdot_W, omega_B), so T is
    only the joint permutation (identity for a URDF in FR, FL, RR, RL order). R is unused; it is taken
    for a uniform signature."""
    return _velocity_map(layout, np.eye(3), np.eye(3))


def T_drake(R: np.ndarray, layout: CoordinateLayout) -> np.ndarray:
    """v_dk = T_drake v. Drake's QuaternionFloatingJoint velocity is [omega_W, v_WBo_W]: both in world
    axes, so omega_W = R omega_B and the linear part is pdot_W unchanged."""
    return _velocity_map(layout, np.eye(3), R)


def T_pinocchio(R: np.ndarray, layout: CoordinateLayout) -> np.ndarray:
    """v_pin = T_pinocchio v. Pinocchio's FreeFlyer velocity is [v_B, omega_B]: the trunk-origin
    velocity in BODY axes, v_B = Rᵀ pdot_W; omega_B unchanged. (Legs are ordered FL, FR, RL, RR.)"""
    return _velocity_map(layout, R.T, np.eye(3))


def Tdot_v_mujoco(R: np.ndarray, v, layout: CoordinateLayout) -> np.ndarray:
    """Ṫ_mujoco v = 0: T_mujoco is constant."""
    return np.zeros(layout.nv)


def Tdot_v_drake(R: np.ndarray, v, layout: CoordinateLayout) -> np.ndarray:
    """Ṫ_drake v = 0. The only varying block is omega_W = R omega_B, and
    d/dt(R) omega_B = R [omega_B]x omega_B = R (omega_B x omega_B) = 0."""
    return np.zeros(layout.nv)


def Tdot_v_pinocchio(R: np.ndarray, v, layout: CoordinateLayout) -> np.ndarray:
    """Ṫ_pinocchio v: with Ṙ = R [omega_B]x, d/dt(Rᵀ) = -[omega_B]x Rᵀ, so the linear rows give
    -omega_B x (Rᵀ pdot_W); angular and joint rows are constant (zero)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(layout.nv)
    omega_b = v[V_ANG]
    out[layout.base_linear_v:layout.base_linear_v + 3] = -np.cross(omega_b, R.T @ v[V_LIN])
    return out


def mass_matrix_to_project(M_engine: np.ndarray, T: np.ndarray) -> np.ndarray:
    """M = Tᵀ M_E T."""
    return T.T @ M_engine @ T


def generalized_force_to_project(f_engine: np.ndarray, T: np.ndarray) -> np.ndarray:
    """f = Tᵀ f_E (power equivalence); used for g."""
    return T.T @ f_engine


def bias_to_project(c_engine: np.ndarray, M_engine: np.ndarray, T: np.ndarray, Tdot_v: np.ndarray) -> np.ndarray:
    """b = Tᵀ (c_E + M_E Ṫv): Coriolis/centrifugal force in project coordinates. The M_E Ṫv part is
    the inertial force of the acceleration the coordinate change itself introduces."""
    return T.T @ (c_engine + M_engine @ Tdot_v)


def jacobian_to_project(J_engine: np.ndarray, T: np.ndarray) -> np.ndarray:
    """J = J_E T (maps the project's v to the same world-frame point velocity)."""
    return J_engine @ T


ENGINE_VELOCITY_MAPS = {
    "mujoco": (T_mujoco, Tdot_v_mujoco),
    "drake": (T_drake, Tdot_v_drake),
    "pinocchio": (T_pinocchio, Tdot_v_pinocchio),
}


def quaternion_multiply(a, b) -> np.ndarray:
    """Hamilton product a ⊗ b of (w, x, y, z) quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def integrate_constant_velocity(q, v, t: float) -> np.ndarray:
    """q(t) for the motion with the project's v held constant (vdot = 0), from q(0) = q.

    In the project's coordinates that motion is: pdot_W constant (straight line), omega_B constant
    (R(t) = R(0) exp(t [omega_B]x), the body-frame increment multiplied on the right), joints linear.
    It is the motion along which J̇v and b are defined, so finite differences along it check those
    definitions without trusting any engine's convention."""
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    out = q.copy()
    out[Q_POS] = q[Q_POS] + t * v[V_LIN]
    rotvec = t * v[V_ANG]
    angle = np.linalg.norm(rotvec)
    axis = rotvec / angle if angle > 0 else np.zeros(3)
    increment = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])
    out[Q_QUAT] = quaternion_multiply(q[Q_QUAT], increment)
    out[Q_JOINTS] = q[Q_JOINTS] + t * v[V_JOINTS]
    return out
