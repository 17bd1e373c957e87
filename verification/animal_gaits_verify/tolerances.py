"""The one file of tolerances for the verification suite. Every value carries its justification.

Error norms (used for every comparison; the same definition for every engine and robot):

    absolute:  e = max_i |x_i - r_i|                      (max over all entries of one state)
    relative:  e = max_i |x_i - r_i| / max(max_i |r_i|, floor)

The relative norm divides by the largest entry of the REFERENCE quantity at that state, not
entry by entry: entries of M, b or g that are zero by structure (e.g. a hip-to-other-leg
coupling) would make an entry-wise ratio meaningless. `floor` is a magnitude in SI units
below which the reference is considered "small" and the error is judged absolutely instead
(b is close to zero at small velocities, and a relative error of a near-zero vector says nothing).

The reported error of a quantity is the max of e over all states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tolerance:
    kind: str          # "relative" or "absolute"
    value: float
    floor: float = 0.0  # only for "relative"
    why: str = ""


def error(candidate, reference, tol: Tolerance) -> float:
    """The error of one state's quantity under the norm of `tol` (see the module docstring)."""
    candidate = np.asarray(candidate, dtype=float)
    reference = np.asarray(reference, dtype=float)
    if candidate.shape != reference.shape:
        raise ValueError(f"shape mismatch: {candidate.shape} vs {reference.shape}")
    diff = float(np.max(np.abs(candidate - reference))) if candidate.size else 0.0
    if tol.kind == "absolute":
        return diff
    scale = max(float(np.max(np.abs(reference))) if reference.size else 0.0, tol.floor)
    return diff / scale


_RUST_WHY = (
    "the issue asks for 1e-9 relative, and nothing argues for looser: the three engines agree to ~1e-14 "
    "and the Rust model was measured at <= 2e-14 from each of them, so any gap above 1e-9 is a Rust "
    "modelling or convention error, not round-off."
)

# Rust `gaits dynamics` against each engine (converted to the project's convention).
RUST_VS_ENGINE: dict[str, Tolerance] = {
    "total_mass": Tolerance("relative", 1e-12, 1.0,
        "the same decimal masses summed in f64 in a different order differ by a few ulp (1e-16); "
        "1e-12 still catches any missing or invented link (>= 1e-4 relative)."),
    "M": Tolerance("relative", 1e-9, 1.0, "M: " + _RUST_WHY + " max|M| is the total mass (13-25 kg), so the floor of 1 never binds."),
    "b": Tolerance("relative", 1e-9, 1.0, "b: " + _RUST_WHY + " Floor 1 N: b is quadratic in v and near zero at slow states."),
    "g": Tolerance("relative", 1e-9, 1.0, "g: " + _RUST_WHY + " max|g| = m|g| (130-250 N), so the floor never binds."),
    "foot_jdot_v": Tolerance("relative", 1e-9, 1.0,
        "J̇v is a velocity-squared term like b (tens of m/s^2 at 10 rad/s joint rates); same bound, "
        "floor 1 m/s^2 for slow states."),
    "com_inertia": Tolerance("relative", 1e-9, 1e-3,
        "same argument as M; floor 1e-3 kg m^2 is below the smallest composite inertia of these robots, so it does not bind."),
    "foot_pos": Tolerance("absolute", 1e-9,
        why="1 nm: positions are O(1 m) here (base within 1 m of the origin), so this is the 1e-9 relative bound; "
            "f64 chains of 4 transforms round off at ~1e-15 m."),
    "foot_jac": Tolerance("absolute", 1e-9,
        why="entries are lever arms in m (or 0/1), O(1), so absolute 1e-9 is the 1e-9 relative bound."),
    "com": Tolerance("absolute", 1e-9, why="1 nm, as for foot_pos."),
    "body_pos": Tolerance("absolute", 1e-9, why="1 nm, as for foot_pos."),
    "body_rot": Tolerance("absolute", 1e-9,
        why="rotation entries are in [-1, 1], so absolute is relative; 1e-9 as for the other quantities."),
}

# Engine against engine (both converted to the project's convention). This guards the engine
# loading and the conventions.py transforms themselves: if it fails, Rust results are not judged.
_ENGINE_VALUE = 1e-11
_ENGINE_WHY = (
    "the notes measured <= 1e-15 on 5 states; over 200 random states per robot (velocities up to 10 rad/s) "
    "the worst observed was 5.6e-14 (com_inertia via Drake, whose inertia about the world origin loses "
    "~m r^2 / I * eps when shifted to the COM) and 1.7e-14 for b, so 1e-11 leaves a margin of ~200, while a "
    "convention error (e.g. the missing Ṫv term, ~0.3) is 10 orders larger."
)
ENGINE_VS_ENGINE: dict[str, Tolerance] = {
    name: Tolerance(t.kind, _ENGINE_VALUE, t.floor, _ENGINE_WHY) for name, t in RUST_VS_ENGINE.items()
}
ENGINE_VS_ENGINE["total_mass"] = Tolerance("relative", 1e-12, 1.0, RUST_VS_ENGINE["total_mass"].why)

# Self-test sizes (not tolerances, but kept here with the bounds they must exceed).
SELF_TEST_M_PERTURBATION = 1e-6
SELF_TEST_M_PERTURBATION_WHY = (
    "an absolute 1e-6 kg m^2 change of one M entry is a relative 1e-6/25 >= 4e-8 change, 40x the 1e-9 bound: "
    "the check must fail; if it did not, the comparison would be vacuous."
)

# Finite-difference checks of the DEFINITIONS of J̇v and b in the project's convention (tests only):
# central differences along the constant-v motion with step h.
FINITE_DIFFERENCE_STEP = 1e-5
FINITE_DIFFERENCE = Tolerance("relative", 1e-6, 1.0,
    "a central difference with h = 1e-5 s has truncation error ~h^2 |x'''| ~ 1e-10 * O(1e3) and round-off "
    "~1e-16/h = 1e-11, so 1e-6 is safe; a wrong convention (e.g. the missing Ṫv term) gives O(0.1).")


# ============================================================================================
# QP verification (animal_gaits_verify.qp, `gaits-verify qp`): Rust's dumped MPC and WBC QPs
# re-solved by OSQP and by an independent CasADi formulation, and Rust's KKT residuals.
# Added as a separate section; nothing above is changed.
#
# Error norms (qp/verify.py, qp/kkt.py):
#   forces     max_i |f_i - f_ref,i| / (m |g|)    over every force entry of the QP (MPC: all u_k,
#              WBC: f), m = the robot's mass (MPC: inputs.body.mass; WBC: Pinocchio's total mass)
#   qdd        max_i |(M (q̈ - q̈_ref))_i| / (m |g|)  the generalized force that the acceleration
#              difference corresponds to, M from Pinocchio (N on base-linear rows, N·m elsewhere)
#   objective  |J - J_rust| / max(1, |J_rust|, |J|), J = ½xᵀPx + qᵀx (the constant-free objective
#              Clarabel reports and stops on; floor 1 in cost units against near-zero objectives)
#   KKT        relative residuals as defined in qp/kkt.py
#
# What Rust's solver can promise (core/src/qp/solver.rs; Clarabel 0.11.1, info.rs): it stops when
#   ‖Ax + s - b‖∞ ≤ 1e-7 max(1, ‖b‖∞ + ‖x‖∞ + ‖s‖∞),  ‖Px + q + Aᵀz‖∞ ≤ 1e-7 max(1, ‖q‖∞ + ‖x‖∞ + ‖z‖∞),
#   and |pobj - dobj| ≤ 1e-7  OR  ≤ 1e-7 max(1, min(|pobj|, |dobj|)),
# or, as AlmostSolved (which Rust also uses), at the reduced 5e-5 gap / 1e-4 feasibility.
# ============================================================================================

@dataclass(frozen=True)
class QpTolerance:
    """A QP check's bound: `error <= value` passes. `unit` names what the error is measured in
    (or relative to); `floor` is the magnitude below which a relative error becomes absolute."""

    kind: str       # "relative" (to the scale named in `unit`) or "absolute"
    value: float
    unit: str
    why: str
    floor: float = 0.0


_FLAG_WHY = "a flag (0 ok, 1 not): {what}; any failure fails the run."
_FORCE_WHY = (
    "1e-4 m|g| (0.013 N for A1 to 0.025 N for Laikago): the project's requirement for the QP solutions "
    "(mpc-wbc-anchors.md section 6; core/src/qp/solver.rs states that its 1e-7 tolerances meet it with three "
    "orders to spare). The two references agree with each other to <= 6e-6 m|g| (casadi-vs-osqp), so the bound "
    "is spent on Rust's own accuracy. Clarabel at its 1e-7 gap tolerances does NOT meet it everywhere: the cost is "
    "flat along the forces (MPC R = 1e-5, WBC force weight 1e-3) and the gap stop is loose (MPC: the absolute 1e-7 "
    "at |J| = 34-90; WBC: relative to |J| = 1e5..1e8, the objective without its constant), so forces end up to "
    "6.6e-4 m|g| (MPC) and 1.7e-2 m|g| (WBC on Clarabel) from the optimum; the WBC's active-set solver is exact "
    "(1e-13). The optimum is unique (P >= 1e-5 I on the forces), so the bound is NOT loosened: with "
    "tol_gap_abs = 1e-9 and tol_gap_rel = 1e-10 (+1.5 iterations) all 1,485 QPs of a three-robot corpus pass, "
    "worst 4.2e-5 m|g| (README, 'QP checks')."
)
_QDD_WHY = (
    "q̈ mixes m/s^2 and rad/s^2 and light legs make raw joint accelerations 100x more sensitive than the "
    "trunk's, so q̈ is compared as the generalized force M Δq̈ it corresponds to (Pinocchio's M). The EoM "
    "rows tie M q̈ to Jᵀf, so a solution within the force bound has M Δq̈ within about (lever arm <= 0.5 m) x "
    "that bound: the same 1e-4 m|g| (N or N·m) is used. Same caveat as the forces for Rust's WBC accuracy."
)
QP_TOLERANCES: dict[str, QpTolerance] = {
    "rust-status": QpTolerance("absolute", 0.0, "flag", _FLAG_WHY.format(
        what="Rust's status is Solved or AlmostSolved (the statuses whose solution the controller uses); "
             "for any other status x and z are the previous solve's, so no other check is run on that QP")),
    "osqp-status": QpTolerance("absolute", 0.0, "flag", _FLAG_WHY.format(
        what="OSQP reports 'solved'; a reference that did not converge cannot judge Rust")),
    "casadi-status": QpTolerance("absolute", 0.0, "flag", _FLAG_WHY.format(
        what="the CasADi solver (DAQP for the MPC, qpOASES for the WBC) reports success")),
    # Rust's solution against each reference: forces, max over all entries, in units of the weight m|g|.
    "osqp-solution": QpTolerance("relative", 1e-4, "m|g|", _FORCE_WHY),
    "casadi-solution": QpTolerance("relative", 1e-4, "m|g|", _FORCE_WHY),
    # WBC accelerations, as the generalized force M Δq̈ they correspond to (N, N·m), in units of m|g|.
    "osqp-qdd": QpTolerance("relative", 1e-4, "m|g| via M", _QDD_WHY),
    "casadi-qdd": QpTolerance("relative", 1e-4, "m|g| via M", _QDD_WHY),
    # The two references against each other (forces): isolates the formulation from Rust's solver.
    "casadi-vs-osqp": QpTolerance("relative", 3e-5, "m|g|", (
        "OSQP stops at eps 1e-10 on a dual residual relative to ‖q‖, ‖Px‖, ‖Aᵀy‖ (up to 1e3 in the WBC), and the "
        "WBC cost's curvature along f is only the force weight 1e-3: OSQP's forces are then good to ~1e-3 N "
        "(measured <= 5.3e-6 m|g| = 1.3e-3 N; the active-set solvers are exact to round-off). 3e-5 m|g| keeps a margin of 5 and is "
        "still 3x tighter than the Rust bound; a formulation error (a wrong sign, weight or frame) moves the "
        "solution by far more (the self-tests move it by 1e-2 m|g| with a 2 cm reference change).")),
    "osqp-objective": QpTolerance("relative", 1e-6, "max(1,|J|)", (
        "J = ½xᵀPx + qᵀx, the constant-free objective that Clarabel reports and stops on; relative to "
        "max(1, |J_rust|, |J_ref|) because Clarabel's own rule bounds the gap by 1e-7 max(1, |J|) (floor 1 in cost "
        "units: a near-zero objective is then judged absolutely, as Clarabel's tol_gap_abs = 1e-7 does). 1e-6 is "
        "10x that bound (measured <= 4e-8). Note: relative to |J| = 1e5..1e8 for the WBC this is a loose absolute "
        "bound (1e-1..1e2), which is why the solution itself is compared too."), 1.0),
    "casadi-objective": QpTolerance("relative", 1e-6, "max(1,|J|)", (
        "as osqp-objective; the CasADi cost is the documented one with its constant (MPC ½Σ x_refᵀQx_ref; WBC the "
        "tasks' ½w‖b‖² = the cost at x = 0), which is subtracted before comparing."), 1.0),
    "kkt-primal": QpTolerance("relative", 1e-6, "max(1,|b|,|Ax|)", (
        "Clarabel stops at ‖Ax + s − b‖∞ <= 1e-7 max(1, ‖b‖ + ‖x‖ + ‖s‖), at most ~3e-7 in this normalization for "
        "these QPs; 1e-6 is the 'constraint violation 1e-6' of the requirement made scale-free (rows are in N, "
        "N·m, rad, m, m/s). Measured <= 1e-11."), 1.0),
    "kkt-dual": QpTolerance("relative", 1e-6, "max(1,|Px|,|q|,|A'z|)", (
        "Clarabel stops at ‖Px + q + Aᵀz‖∞ <= 1e-7 max(1, ‖q‖ + ‖x‖ + ‖z‖); ‖z‖ is left out here because on the "
        "degenerate swing-foot rows (the WBC's zero force bounds on Clarabel; the MPC pins swing forces by equalities) "
        "an interior point's z drifts to 1e6..1e7, which would make the bound meaningless. Measured <= 3e-9."),
        1.0),
    "kkt-complementarity": QpTolerance("relative", 1e-6, "max(1,|J|)", (
        "Σ s_i z_i over the inequality rows is the duality gap when the dual residual is zero; Clarabel stops at "
        "gap <= 1e-7 max(1, |J|) (5e-5 for AlmostSolved, which Rust also uses): 1e-6 allows 10x. Measured <= 3e-7 "
        "(the AlmostSolved WBC QP), <= 1e-7 otherwise."), 1.0),
    "kkt-dual-sign": QpTolerance("relative", 1e-12, "max(1,|z_in|)", (
        "an interior-point iterate keeps z strictly inside the cone, so Clarabel's inequality multipliers are "
        "positive (measured: always), and the WBC's active-set solver returns z = 0 on inactive rows and z >= 0 on "
        "active ones by its termination rule; 1e-12 of ‖z_in‖ only admits round-off. A negative one means a sign-convention "
        "error (z of A x <= b must be >= 0)."), 1.0),
}

# OSQP settings for check (a). eps 1e-10 (abs and rel): at 1e-9 OSQP's WBC forces are good only to 9e-3 N,
# at 1e-10 to 9e-4 N (measured against qpOASES on the same matrices); the cost is ~10 % more iterations.
# sigma (OSQP's proximal regularization of x, default 1e-6) is 1e-8: it must be small against the smallest
# curvature of P, the MPC's force weight R = 1e-5 (in OSQP's scaled variables even less); at the default, OSQP
# reported 'solved' on walking MPC QPs at forces 7.6e-3 m|g| from the optimum with an objective 4e-5 ABOVE Rust's
# (CasADi/DAQP agreed with Rust), i.e. it stopped early along the flat force directions; at 1e-8 it agrees to 4e-7 m|g|.

# Polishing is off. On the trot QPs it never succeeded (the WBC's swing-foot rows are linearly dependent: 6 active
# rows on 3 variables), so the ADMM accuracy was what the comparison got anyway. On the motion-matching MPC QPs
# of the standing start (all four feet down over the horizon) it "succeeds" on a wrong active-set guess: 11 of
# 210 sampled QPs of the MANN ramp came out 2.7e-4 m|g| from both Rust and CasADi (which agree to 6e-5), while
# the unpolished ADMM solution of the same QPs is within 2.7e-6 m|g| of Rust (measured on every 40th QP and on
# the worst one).
OSQP_SETTINGS = dict(eps_abs=1e-10, eps_rel=1e-10, sigma=1e-8, polishing=False, max_iter=200000, verbose=False)


# ============================================================================================
# Drake plant and plant comparison (plants/drake.py, gaits-compare; tests test_drake_plant.py,
# test_compare.py). Added as a separate section; nothing above is changed.
# ============================================================================================

# The Drake plant's Sensors against the MuJoCo plant's for the same set state, and foot positions /
# velocities of the two for that state (kinematics only, no stepping).
PLANT_SENSORS_AGREE = 1e-12
PLANT_SENSORS_AGREE_WHY = (
    "both plants hold the same state in different coordinates (a reordering and one rotation of w): "
    "the round trip costs a few roundings of O(1) numbers, ~1e-15; 1e-12 admits that and nothing else.")
PLANT_FOOT_KINEMATICS_AGREE = 1e-12
PLANT_FOOT_KINEMATICS_AGREE_WHY = (
    "foot positions (m) and velocities (m/s) from the same state: the rigid-body models agree to ~1e-15 "
    "(test_dynamics.py), so 1e-12 fails on any joint-mapping or frame error, which is O(0.1).")
# One step of free flight (no contact) with the same joint torques in both plants.
PLANT_FREE_FLIGHT_STEP = 1e-6
PLANT_FREE_FLIGHT_STEP_WHY = (
    "both take a semi-implicit Euler step of the same dynamics (M, b, g identical to ~1e-15) at h = 1/480 s, "
    "and differ only in how the quaternion is integrated (MuJoCo: exponential map; Drake: qdot = N(q) v then "
    "normalization), a difference of O(h^2 |w|^2) = 4e-6 * |w|^2 in the orientation and far less in the rest; "
    "with |w| <= 0.5 rad/s this is < 1e-6, and a torque applied to the wrong joint changes velocities by "
    "h tau / I = O(1e-2).")
# Drake standing: the same acceptance as the MuJoCo plant (cosim_result.STANDING_HEIGHT_TOLERANCE, 1 cm) and
# the load carried by the feet.
DRAKE_STANDING_LOAD = 0.01
DRAKE_STANDING_LOAD_WHY = (
    "at rest the feet carry the weight; 1 % admits the residual motion of the PD after the rise (the MuJoCo "
    "plant's standing test uses the same 1 %).")
# Short ramp in gaits-compare (test_compare.py): the smoothed forward velocity against the command.
COMPARE_RAMP_VX_RMSE = 0.1
COMPARE_RAMP_VX_RMSE_WHY = (
    "a sanity bound, not a performance claim: 0.1 m/s is 11 % of the ramp's top speed; measured 0.047 m/s in "
    "both plants for Aliengo's 30 s ramp with motion matching (the planner's speed lags the command; against "
    "the planner the robot is within 0.01 m/s); a robot that stumbles or stands still misses by > 0.2 m/s.")
COMPARE_ENGINES_VX_RMSE_DIFFERENCE = 0.05
COMPARE_ENGINES_VX_RMSE_DIFFERENCE_WHY = (
    "the same controller on the same rigid-body model: the engines' velocity-tracking errors differ by the "
    "contact models' effect only, measured < 1e-3 m/s; 0.05 m/s (half the sanity bound) fails if one plant "
    "tracks and the other does not.")

# Closed-loop motion matching: RMSE (m/s) of the robot's forward speed against the
# planner's (FMU output mm.v[1]), both averaged over 60 frames, on Aliengo's 30 s MANN ramp in MuJoCo.
# The paper reports 0.0656 m/s for this metric and the issue asks to stay below it; measured
# 0.0070 m/s. 0.02 m/s is about 3x the measurement, room for the MPC rewrite under way, yet a
# robot that lags its plan by a steady 0.02 m/s (a third of the paper's figure) fails.
MOTION_MATCHING_SPEED_RMSE = 0.02

# Walking with a payload the controller is not told of (tests/test_walk_payload.py): the MPC's
# disturbance estimate (core/src/mpc/disturbance.rs) holds the trunk's height, and reports the load.
PAYLOAD_HEIGHT_DIFFERENCE = 0.01
PAYLOAD_HEIGHT_DIFFERENCE_WHY = (
    "m, mean trunk height over the walk with the payload against the same walk without it. Without "
    "the estimate a 3 kg payload (25 % of the A1's mass) sagged the A1 by 3 cm within 0.8 s; with it, "
    "measured 0.2-0.8 cm (A1 and Aliengo, MuJoCo and Drake; Aliengo's trunk stands higher with the "
    "payload, by 0.7-0.8 cm). 1 cm is a third of the old sag.")
PAYLOAD_LOAD_RATIO = (0.5, 2.0)
PAYLOAD_LOAD_RATIO_WHY = (
    "the estimated vertical load with the payload minus that without it (FMU output load.force[3]), per "
    "the payload's weight: the estimate is of everything the model misses, so it also holds the forces "
    "the WBC fails to deliver; measured 1.20 (Aliengo) and 1.35 (A1), both plants. A factor of 2 either way still "
    "fails an estimate of the wrong sign, of zero, or off by the mass ratio.")

# Gait statistics (gait_stats.py, gaits-stats; issue #16's acceptance): the robot's stride frequency
# and duty factors, per speed band, against the dog's scaled to the robot.
GAIT_STATS_RELATIVE_TO_DOG = 0.15
GAIT_STATS_RELATIVE_TO_DOG_WHY = (
    "the issue's acceptance: within 15 % of the dog's in each band. The dog's own band means move by "
    "about that much between neighbouring bands (stride frequency 1.00 -> 1.35 Hz, hind duty factor "
    "0.64 -> 0.52 between the 0.3-0.6 and 0.6-1.5 m/s bands at equal Froude number, Aliengo), so a "
    "robot within it has the dog's timing for its band and not the next one's.")

# The README's FMI tool recipes (test_fmi_tools.py), run from the FMU's defaults or the A1's standing
# pose with constant inputs: the measured robot never moves, so at the end of the rise the standing
# law (core/src/stand_impedance.rs) pulls with its joint impedance Λ ω² (q_stand − q_start) and with
# the trunk's, Λ_b ω_b² times the trunk's height error above the feet (12 cm from the crouch).
FMI_TOOL_DRIVEN_TORQUE = 1.0
FMI_TOOL_DRIVEN_TORQUE_WHY = (
    "N·m, the largest |tau| of a 10 s run must exceed it: from the crouch the rise's impedance pulls the "
    "calves with about 12 N·m, and the weight alone needs a few N·m at the calves; a tool that reads "
    "torques from a failed FMU (ecos goes on and reads zeros) gets 0.")
FMI_START_VALUE_TORQUE_DIFFERENCE = 1.0
FMI_START_VALUE_TORQUE_DIFFERENCE_WHY = (
    "N·m, |tau(defaults) − tau(standing start values)| at the end of the rise, for each joint whose start "
    "angle differs: the impedance is 0 from the standing pose and pulls up from the crouch, with the "
    "gravity compensation of the two poses on top (measured: 12.5 to 12.8 N·m at the calves, which carry "
    "most of the trunk's pull, and 2.0 to 2.5 N·m at the thighs, where the trunk's pull and the joints' "
    "partly cancel); an FMU that ignored the start values gives a difference of 0.")
FMI_TOOL_EFFORT_LIMIT_ROUNDOFF = 1e-9
FMI_TOOL_EFFORT_LIMIT_ROUNDOFF_WHY = (
    "N·m a torque may exceed its URDF effort limit: the WBC QP holds its torque bounds to round-off (measured "
    "4.3e-14 N·m over the 33.5 N·m limit of the A1's calves while walking the fmpy cmd.vx ramp), "
    "and any real overshoot (a missing clamp, a wrong limit) is of the order of N·m.")


# ============================================================================================
# The QP bench (bench_qp.py, qp/peers.py; test tests/test_bench_qp.py): the settings each peer
# solver is raced with, the reference its accuracy is measured against, and the accuracy bound.
# Added as a separate section; nothing above is changed.
#
# Accuracy of a solver on one QP: max_i |f_i - f_ref,i| / (m |g|) over every force entry (MPC: all
# u_k, WBC: f), the norm of the "osqp-solution" check above, against BENCH_REFERENCE_CLARABEL.
# ============================================================================================

BENCH_REFERENCE_CLARABEL = dict(
    tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11, max_iter=200, presolve_enable=False, verbose=False)
BENCH_REFERENCE_CLARABEL_WHY = (
    "an interior point run to 1e-11 gap and feasibility (iterative refinement on, Clarabel's default), then "
    "polished on its active set (qp/reference.py, BENCH_POLISH): along the forces the cost is flat (R = 1e-5), so "
    "the interior point alone stopped up to 1.5e-5 m|g| from the optimum on the default gait's MPCs, where DAQP, "
    "OSQP and Rust agree to 4e-8; polished, every 6th MPC and 24th WBC of the trot and the motion-matching dumps "
    "is within 1e-12 m|g| of DAQP (138 of 140 polished; the 2 WBC QPs left are Clarabel's answer, 2e-14 from it). "
    "At 1e-12 one motion-matching WBC QP stalled at AlmostSolved; a QP whose Clarabel run does not end Solved is "
    "left out and counted. The same Rust core as Rust's Clarabel path, but the polish is not: the accuracy column "
    "of every solver, Rust's included, is measured against an exact active-set solution.")
BENCH_ACCURACY = QpTolerance("relative", 1e-4, "m|g|", (
    "the verification's force bound (_FORCE_WHY): a solver whose forces are further from the optimum fails the "
    "verification, so its time is not a time for the same answer."))

BENCH_PEER_SETTINGS: dict[str, dict] = {
    # Rust's own Clarabel settings (core/src/qp/solver.rs SolverSettings::default_for_control): the same
    # core through Python, so its row measures the binding and the fresh setup per QP, not another method.
    "clarabel": dict(tol_gap_abs=1e-9, tol_gap_rel=1e-10, tol_feas=1e-7, max_iter=30, presolve_enable=False,
                     iterative_refinement_enable=False, verbose=False),
    # The verification's OSQP settings (OSQP_SETTINGS): at looser eps OSQP's forces miss the force bound.
    "osqp": dict(OSQP_SETTINGS),
    # DAQP: primal_tol is its allowed constraint violation (default 1e-6, in row units N, rad), as for the
    # CasADi check (qp/casadi_common.py); an active-set method is exact on the active set it stops at.
    "daqp": dict(primal_tol=1e-10),
    # PIQP (interior point, proximal): at its defaults (eps_abs 1e-8, eps_rel 1e-9 on the residuals) its forces
    # were 1.6e-4 m|g| off on a default-gait MPC, over the bound: the flat cost again. With the residuals at
    # 1e-10 and a duality-gap stop at 1e-12 they are 2e-8 m|g| off, at no measurable cost.
    "piqp": dict(verbose=False, eps_abs=1e-10, eps_rel=1e-10, check_duality_gap=True, eps_duality_gap_abs=1e-12,
                 eps_duality_gap_rel=1e-12),
    # ProxQP (proximal augmented Lagrangian): eps_abs 1e-9 (default 1e-5, too loose along the flat force
    # directions: forces off by ~1e-3 m|g|).
    "proxqp": dict(eps_abs=1e-9, eps_rel=0.0, verbose=False),
    # HPIPM through CasADi ('balance' mode): CasADi's interface gives HPIPM every infinite bound as a box
    # constraint at +-1e8 (its 'inf' option), whose complementarity mostly never reaches HPIPM's stop, so it
    # runs to its iteration limit on most MPCs (measured). It is raced with a budget of 35 iterations and its
    # answer at the limit is used, judged by the accuracy column: on every 12th MPC of the trot and the
    # motion-matching dumps the forces are within 3e-6 m|g| of the reference after 35 iterations (after 30:
    # up to 7e-5 m|g|; 40 changes nothing).
    "hpipm": dict(mode="balance", iter_max=35, warm_start=0),
}
# The reference's polish (qp/reference.py): the equality QP on Clarabel's active set, kept only if it passes
# these checks. regularization: the quasi-definite shift of the KKT matrix (removed again by the refinement
# steps; 1e-9 against P's smallest curvature 1e-5 and A's O(1..1e2) entries); feasibility: the largest
# inequality violation, relative to max(1, |b|) (the rows are in N, N·m, rad; 1e-9 of 250 N is 0.25 µN);
# dual_sign: the most negative multiplier of an active inequality, relative to max(1, |y|) (a wrongly active
# row has a clearly negative one); residual: the KKT residual after refinement, relative to max(1, |rhs|).
# rounds: active-set corrections tried (a wrongly classified row is one whose z and s are both near zero).
BENCH_POLISH = dict(regularization=1e-9, refinement_steps=5, feasibility=1e-9, dual_sign=1e-9, residual=1e-10, rounds=4)

# Leg odometry (tests/test_walk_sensor_bias.py): the error of the measured base velocity that the
# planted feet's kinematics show (core/src/leg_odometry.rs, FMU output velocity.bias).
LEG_ODOMETRY_ERROR = 0.015
LEG_ODOMETRY_ERROR_WHY = (
    "m/s, per world axis, the mean estimate over the last 3 s of the 8 s turn against the true error "
    "of base.v (the scorecard's sensor_bias: 0.05 m/s on each axis, or none). Measured on the A1 in "
    "MuJoCo: 0.003-0.010 off with the bias, 0.001-0.004 without it; the offset is the contacts' own "
    "creep and sinking (positive along the walk and vertically), the same with and without. 1.5 cm/s "
    "is 30 % of the bias and still 3 times the creep.")
