"""Check (b), MPC: the convex single-rigid-body MPC rebuilt in CasADi from the dumped raw inputs.

Nothing of Rust's matrices is used. The model is the documented one (core/src/mpc/model.rs,
Di Carlo et al. 2018, the paper's eq. 2): state x = [Θ (roll, pitch, yaw), p (COM, world),
ω (world), v (COM velocity, world)], input u = the four feet's world-frame forces, and per step k

    Θ̇ = R_z(ψ_k)ᵀ ω,   ṗ = v,   ω̇ = I_W,k⁻¹ Σ_i r_k,i × f_i,   v̇ = Σ_i f_i / m + g,
    I_W,k = R_z(ψ_k) I_B R_z(ψ_k)ᵀ,

discretized by forward Euler, x_{k+1} = x_k + dt ẋ(x_k, u_k). Here the dynamics are written with
cross products and a linear solve with I_W, not with Rust's [r]× blocks and precomputed inverse.

The formulation is CONDENSED (single shooting): the states are expressions of x_0 and the forces,
so the decision variables are only u_0..u_{N-1} (Rust's is sparse, states and forces, with the
dynamics as equality rows). Different variables, different constraint matrix, same optimum.

    minimize   Σ_{k=1..N} ½‖x_k − x_ref,k‖²_Q + Σ_{k=0..N-1} ½ R ‖u_k‖²
    subject to ±f_x ± f_y ≤ μ f_z                       (friction pyramid, every foot and step)
               c_k,i f_min ≤ f_z ≤ c_k,i f_max             (variable bounds; c = 1 stance, 0 swing)
               |roll_k|, |pitch_k| ≤ roll_pitch_limit     (k = 1..N)

plus the implied variable bounds |f_x|, |f_y| ≤ μ c f_max (they follow from the first two lines;
for a swing foot they fix f = 0 as bounds). The standard form drops the constant
½ Σ_k x_ref,kᵀ Q x_ref,k (its q = −Q x_ref), so that constant is subtracted before comparing
objectives. The solver (DAQP by default, see casadi_common.py) is built once per horizon length, with
all inputs as parameters.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .casadi_common import (DEFAULT_PLUGINS, CasadiResult, friction_rows, plugin_options, quiet_stdout, run_qpsol,
                            solver_succeeded)
from .load import QpDump

NX, NU, N_LEGS = 12, 12, 4


def rotation_z(psi):
    c, s = ca.cos(psi), ca.sin(psi)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def srb_derivative(x, u, psi, feet_from_com, mass, inertia_body, gravity, disturbance):
    """ẋ of the linearized single rigid body (model.rs) at yaw ψ, feet at r_i from the COM, with the
    estimated constant accelerations the model misses (disturbance.rs: linear then angular, world)."""
    Rz = rotation_z(psi)
    inertia_world = Rz @ inertia_body @ Rz.T
    omega, vel = x[6:9], x[9:12]
    torque, force = 0, 0
    for i in range(N_LEGS):
        fi = u[3 * i:3 * i + 3]
        torque += ca.cross(feet_from_com[3 * i:3 * i + 3], fi)
        force += fi
    return ca.vertcat(Rz.T @ omega, vel, ca.solve(inertia_world, torque) + disturbance[3:6],
                      force / mass + gravity + disturbance[0:3])


class MpcCasadi:
    """The condensed MPC for horizon N, built once; `solve(dump)` sets the parameters and solves."""

    def __init__(self, horizon: int, plugin: str = DEFAULT_PLUGINS["mpc"], options: dict | None = None):
        self.N = N = horizon
        self.plugin = plugin
        U = ca.SX.sym("U", NU, N)
        x0 = ca.SX.sym("x0", NX)
        x_ref = ca.SX.sym("x_ref", NX, N)           # column k-1 is x_ref,k
        feet = ca.SX.sym("foot_from_com", 3 * N_LEGS, N)
        yaw = ca.SX.sym("yaw", N)
        mass = ca.SX.sym("mass")
        inertia = ca.SX.sym("inertia_body", 3, 3)
        gravity = ca.SX.sym("gravity", 3)
        disturbance = ca.SX.sym("disturbance", 6)
        Q = ca.SX.sym("Q", NX)
        R = ca.SX.sym("R")
        mu = ca.SX.sym("mu")
        dt = ca.SX.sym("dt")

        cost = 0
        rows = []
        states = []
        x = x0
        for k in range(N):
            u = U[:, k]
            for i in range(N_LEGS):
                fi = u[3 * i:3 * i + 3]
                rows += friction_rows(fi, mu)
            x = x + dt * srb_derivative(x, u, yaw[k], feet[:, k], mass, inertia, gravity, disturbance)   # x_{k+1}
            states.append(x)
            e = x - x_ref[:, k]
            cost += 0.5 * ca.dot(Q * e, e) + 0.5 * R * ca.sumsqr(u)
            rows += [x[0], x[1]]                   # roll_{k+1}, pitch_{k+1}
        self.rows_per_step = 4 * N_LEGS + 2
        p = ca.vertcat(x0, ca.vec(x_ref), ca.vec(feet), yaw, mass, ca.vec(inertia), gravity, disturbance, Q, R, mu, dt)
        w = ca.vec(U)
        opts = plugin_options(plugin)
        opts.update(options or {})
        with quiet_stdout():
            self.solver = ca.qpsol("mpc_qp", plugin, {"x": w, "p": p, "f": cost, "g": ca.vertcat(*rows)}, opts)
        self.cost = ca.Function("mpc_cost", [w, p], [cost])
        self.rollout = ca.Function("mpc_states", [w, p], [ca.horzcat(*states)])
        self.n_x = w.numel()

    def parameters(self, inputs: dict) -> np.ndarray:
        N = self.N
        # ca.vec stacks columns: x_ref as NX x N with column k-1 = x_ref,k is the (N, NX) array row-major.
        return np.concatenate([
            inputs["x0"], np.asarray(inputs["x_ref"], dtype=float).ravel(),
            np.asarray(inputs["foot_from_com"], dtype=float).reshape(N, 3 * N_LEGS).ravel(),
            inputs["yaw"], [inputs["body"]["mass"]],
            np.asarray(inputs["body"]["inertia_body"], dtype=float).ravel(order="F"),
            inputs["gravity"], inputs.get("disturbance", np.zeros(6)), inputs["state_weights"], [inputs["force_weight"]],
            [inputs["friction_coefficient"]], [inputs["dt"]],
        ])

    def bounds(self, inputs: dict) -> dict:
        N = self.N
        contact = np.asarray(inputs["contact"], dtype=float)          # (N, 4)
        mu, f_min, f_max = inputs["friction_coefficient"], inputs["force_min"], inputs["force_max"]
        lim = inputs["roll_pitch_limit"]
        lbx, ubx = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        for k in range(N):
            for i in range(N_LEGS):
                j = NU * k + 3 * i
                lbx[j + 2], ubx[j + 2] = contact[k, i] * f_min, contact[k, i] * f_max
                lbx[j:j + 2], ubx[j:j + 2] = -mu * contact[k, i] * f_max, mu * contact[k, i] * f_max
        step_l = np.concatenate([np.full(4 * N_LEGS, -np.inf), [-lim, -lim]])
        step_u = np.concatenate([np.zeros(4 * N_LEGS), [lim, lim]])
        return {"lbx": lbx, "ubx": ubx, "lbg": np.tile(step_l, N), "ubg": np.tile(step_u, N)}

    def solve(self, d: QpDump) -> CasadiResult:
        inputs = d.inputs
        p = self.parameters(inputs)
        w, stats, wall = run_qpsol(self.solver, {"p": p, **self.bounds(inputs)})
        solved = solver_succeeded(self.plugin, stats) and bool(np.all(np.isfinite(w)))
        Q = np.asarray(inputs["state_weights"], dtype=float)
        x_ref = np.asarray(inputs["x_ref"], dtype=float)
        constant = float(0.5 * np.sum(Q * x_ref * x_ref))
        return CasadiResult(forces=w.reshape(self.N, NU), qdd=None,
                            states=np.asarray(self.rollout(w, p), dtype=float).T,
                            full_cost=float(self.cost(w, p)), constant=constant,
                            status=str(stats.get("return_status", stats.get("success"))), solved=solved,
                            iterations=int(stats.get("iter_count", -1) or -1),
                            solver_time=float(stats.get("t_wall_solver", wall)), wall_time=wall)


def horizon_of(d: QpDump) -> int:
    return len(d.inputs["yaw"])
