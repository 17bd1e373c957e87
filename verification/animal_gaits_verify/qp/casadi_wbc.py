"""Check (b), WBC: the whole-body QP rebuilt in CasADi from the dumped raw inputs alone.

Nothing of Rust's matrices is used. The dynamics come from Pinocchio at the dumped (q, v),
converted to the project's convention by conventions.py through dynamics.engine_results (which
applies T_pinocchio and the Ṫv bias correction):

    M(q) q̈ + b(q, v) + g(q) = Sᵀτ + Σ_i J_i(q)ᵀ f_i,      v = [ṗ_W, ω_B, q̇]

Decision variables q̈ (18, project coordinates) and f = (f_FR, f_FL, f_RR, f_RL) (world frame).
The cost is the documented sum of weighted least-squares tasks, each w·½‖residual‖²
(core/src/wbc/qp.rs and tasks.rs: the weight multiplies the squared residual once):

    ½ w_base ‖q̈[0:3] − a_lin‖² + ½ w_base ‖q̈[3:6] − a_ang‖²        (p̈_W and ω̇_B)
  + Σ_stance ½ w_stance ‖J_i q̈ + J̇_i v‖²                              (stance foot: no acceleration)
  + Σ_swing  ½ w_swing  ‖J_i q̈ + J̇_i v − a_i‖²                        (swing foot: the PD acceleration)
  + ½ w_force ‖f − f_ref‖² + ½ w_reg ‖q̈‖²

subject to
    (M q̈ + h − Σ J_iᵀ f_i)[0:6] = w_b                    the unactuated (floating-base) rows, h = b + g,
                                                          w_b the estimated external load (`base_wrench`)
    −τ_max ≤ (M q̈ + h − Σ J_iᵀ f_i)[6:18] ≤ τ_max        joint torques τ within limits
    ±f_x ± f_y ≤ μ f_z                                   friction pyramid
    c_i f_min ≤ f_z ≤ c_i f_max                          as variable bounds (c_i = 1 stance, 0 swing)

plus the implied bounds |f_x|, |f_y| ≤ μ c_i f_max (they follow from the two lines above, so the
feasible set is unchanged; for a swing foot they fix f = 0 as bounds, which an active-set solver
handles without degenerate pyramid rows). The solver is built once with (M, h, J, J̇v, task data)
as parameters and reused for every QP.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .. import conventions as cv
from .. import dynamics, engines, paths
from .casadi_common import (DEFAULT_PLUGINS, CasadiResult, friction_rows, plugin_options, quiet_stdout, run_qpsol,
                            solver_succeeded)
from .load import QpDump

N_ACC, N_FORCE, N_LEGS, N_JOINTS = 18, 12, 4, 12
STANDARD_GRAVITY = (0.0, 0.0, -9.81)  # what Rust's RobotModel uses (core/src/robot/model.rs)


@dataclass
class WbcDynamics:
    """Pinocchio's dynamics at one (q, v), in the project's convention."""

    M: np.ndarray           # (18, 18)
    h: np.ndarray           # (18,) b + g
    J: np.ndarray           # (4, 3, 18) feet, world linear velocity
    Jdot_v: np.ndarray      # (4, 3)
    total_mass: float


class PinocchioDynamics:
    """One Pinocchio model per robot, evaluated through dynamics.engine_results (conventions.py)."""

    def __init__(self, gravity=STANDARD_GRAVITY):
        self.gravity = tuple(float(g) for g in gravity)
        self._engines: dict[str, engines.PinocchioEngine] = {}

    def engine(self, robot: str) -> engines.PinocchioEngine:
        if robot not in self._engines:
            self._engines[robot] = engines.PinocchioEngine(paths.robot_urdf(robot), self.gravity)
        return self._engines[robot]

    def total_mass(self, robot: str) -> float:
        return self.engine(robot).total_mass

    def evaluate(self, robot: str, q, v) -> WbcDynamics:
        eng = self.engine(robot)
        res = dynamics.engine_results(eng, np.asarray(q, dtype=float), np.asarray(v, dtype=float))
        return WbcDynamics(M=res["M"], h=res["b"] + res["g"], J=res["foot_jac"], Jdot_v=res["foot_jdot_v"],
                           total_mass=eng.total_mass)


class WbcCasadi:
    """The WBC QP in CasADi, built once; `solve(dump, dyn)` sets the parameters and solves."""

    def __init__(self, plugin: str = DEFAULT_PLUGINS["wbc"], options: dict | None = None):
        self.plugin = plugin
        qdd = ca.SX.sym("qdd", N_ACC)
        f = ca.SX.sym("f", N_FORCE)
        M = ca.SX.sym("M", N_ACC, N_ACC)
        h = ca.SX.sym("h", N_ACC)
        J = [ca.SX.sym(f"J_{leg}", 3, N_ACC) for leg in cv.LEGS]
        jdot_v = ca.SX.sym("Jdot_v", 3, N_LEGS)
        stance = ca.SX.sym("stance", N_LEGS)          # 1 stance, 0 swing
        a_lin = ca.SX.sym("a_lin", 3)
        a_ang = ca.SX.sym("a_ang", 3)
        a_foot = ca.SX.sym("a_foot", 3, N_LEGS)
        f_ref = ca.SX.sym("f_ref", N_FORCE)
        base_wrench = ca.SX.sym("base_wrench", 6)     # the estimated external load on the base rows
        w_base, w_stance, w_swing, w_force, w_reg = (ca.SX.sym(n) for n in ("w_base", "w_stance", "w_swing", "w_force", "w_reg"))
        mu = ca.SX.sym("mu")

        feet = [f[3 * i:3 * i + 3] for i in range(N_LEGS)]
        cost = 0.5 * w_base * ca.sumsqr(qdd[0:3] - a_lin) + 0.5 * w_base * ca.sumsqr(qdd[3:6] - a_ang)
        for i in range(N_LEGS):
            foot_acc = J[i] @ qdd + jdot_v[:, i]
            # Exactly one of the two terms is on (stance[i] is 0 or 1).
            cost += stance[i] * 0.5 * w_stance * ca.sumsqr(foot_acc)
            cost += (1 - stance[i]) * 0.5 * w_swing * ca.sumsqr(foot_acc - a_foot[:, i])
        cost += 0.5 * w_force * ca.sumsqr(f - f_ref) + 0.5 * w_reg * ca.sumsqr(qdd)

        generalized = M @ qdd + h - sum(J[i].T @ feet[i] for i in range(N_LEGS))   # = Sᵀτ
        friction = []
        for fi in feet:
            friction += friction_rows(fi, mu)
        g = ca.vertcat(generalized[0:6] - base_wrench, generalized[6:18], *friction)
        self.n_eom, self.n_torque, self.n_friction = 6, N_JOINTS, 4 * N_LEGS

        p = ca.vertcat(ca.vec(M), h, *[ca.vec(Ji) for Ji in J], ca.vec(jdot_v), stance, a_lin, a_ang,
                       ca.vec(a_foot), f_ref, base_wrench, w_base, w_stance, w_swing, w_force, w_reg, mu)
        x = ca.vertcat(qdd, f)
        opts = plugin_options(plugin)
        opts.update(options or {})
        with quiet_stdout():
            self.solver = ca.qpsol("wbc_qp", plugin, {"x": x, "p": p, "f": cost, "g": g}, opts)
        self.cost = ca.Function("wbc_cost", [x, p], [cost])
        self.n_x, self.n_p = x.numel(), p.numel()

    @staticmethod
    def parameters(inputs: dict, dyn: WbcDynamics) -> np.ndarray:
        stance = np.asarray(inputs["contact"], dtype=float)
        w = inputs["weights"]
        # ca.vec stacks columns: pass every matrix column-major (order="F").
        return np.concatenate([
            dyn.M.ravel(order="F"), dyn.h,
            *[dyn.J[i].ravel(order="F") for i in range(N_LEGS)],
            np.asarray(dyn.Jdot_v).ravel(),              # (4, 3) row-major = the 3x4 columns, leg by leg
            stance, inputs["base_linear_acceleration"], inputs["base_angular_acceleration"],
            np.asarray(inputs["foot_acceleration"], dtype=float).ravel(),
            inputs["force_reference"], inputs.get("base_wrench", np.zeros(6)),
            [w["base"], w["stance"], w["swing"], w["force"], w["regularization"], inputs["friction_coefficient"]],
        ])

    def bounds(self, inputs: dict) -> dict:
        stance = np.asarray(inputs["contact"], dtype=float)
        mu, f_min, f_max = inputs["friction_coefficient"], inputs["force_min"], inputs["force_max"]
        tau_max = np.asarray(inputs["torque_limit"], dtype=float)
        lbx, ubx = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        for i in range(N_LEGS):
            k = N_ACC + 3 * i
            lbx[k + 2], ubx[k + 2] = stance[i] * f_min, stance[i] * f_max
            lbx[k:k + 2], ubx[k:k + 2] = -mu * stance[i] * f_max, mu * stance[i] * f_max
        lbg = np.concatenate([np.zeros(self.n_eom), -tau_max, np.full(self.n_friction, -np.inf)])
        ubg = np.concatenate([np.zeros(self.n_eom), tau_max, np.zeros(self.n_friction)])
        return {"lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}

    def solve(self, d: QpDump, dyn: WbcDynamics) -> CasadiResult:
        p = self.parameters(d.inputs, dyn)
        x, stats, wall = run_qpsol(self.solver, {"p": p, **self.bounds(d.inputs)})
        solved = solver_succeeded(self.plugin, stats) and bool(np.all(np.isfinite(x)))
        full = float(self.cost(x, p))
        constant = float(self.cost(np.zeros(self.n_x), p))  # the tasks' ½w‖b‖², dropped by the standard form
        return CasadiResult(forces=x[N_ACC:], qdd=x[:N_ACC], states=None, full_cost=full, constant=constant,
                            status=str(stats.get("return_status", stats.get("success"))), solved=solved,
                            iterations=int(stats.get("iter_count", -1) or -1),
                            solver_time=float(stats.get("t_wall_solver", wall)), wall_time=wall)
