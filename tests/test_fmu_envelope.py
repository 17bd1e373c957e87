"""The FMU outside the controller's envelope and at the edges of its interface, through fmpy.

A controller in a toolchain meets states its plans do not cover. Physically possible ones (a
calf past its limit, a tilted trunk, no foot on the ground) must give fmi2Warning, the `fault`
code, finite torques within the limits, and a way back; impossible ones (NaN, infinite times,
non-positive steps, a stop time that is no number) must give fmi2Error with a reason, and no
torque output may ever be NaN.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import math
import tomllib
import xml.etree.ElementTree as ET
from ctypes import c_char_p, c_double, c_int, c_uint

import numpy as np
import pytest

from animal_gaits_verify import fmu as fmu_mod
from conftest import fmi_status_of, fmu_messages
from animal_gaits_verify import paths
from animal_gaits_verify.conventions import LEG_JOINTS, LEGS

OK, WARNING, ERROR = 0, 1, 3
H = 1.0 / 480.0
FAULT_NONE, FAULT_JOINT, FAULT_TILT, FAULT_NO_FOOT = 0, 1, 2, 3


def robot_toml(robot: str = "a1") -> dict:
    return tomllib.loads((paths.ROBOTS_DIR / f"{robot}.toml").read_text())


def joint_limits(robot: str = "a1") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lower, upper, effort) per controller joint, FR, FL, RR, RL x hip, thigh, calf."""
    root = ET.parse(paths.ROBOTS_DIR / f"{robot}.urdf").getroot()
    by_name = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    names = [f"{leg}_{part}_joint" for leg in LEGS for part in LEG_JOINTS]
    lims = [by_name[n] for n in names]
    return (np.array([float(l.get("lower")) for l in lims]), np.array([float(l.get("upper")) for l in lims]),
            np.array([float(l.get("effort")) for l in lims]))


status_of = fmi_status_of
messages = fmu_messages


class Run:
    """One instance stepped with explicit sensors; every fmi2DoStep status is kept."""

    def __init__(self, archive, gait: str = "stand", reals: dict[str, float] | None = None):
        self.archive = archive
        self.fmu = archive.instantiate()
        self.t = 0.0
        cfg = robot_toml()
        self.q = np.array(cfg["stand"]["crouch_joint_angles"], dtype=float)
        self.qd = np.zeros(12)
        self.base_p = np.array([0.0, 0.0, cfg["stand"]["crouch_base_height"]])
        self.base_v = np.zeros(3)
        self.quat = np.array([1.0, 0.0, 0.0, 0.0])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.setString([archive.vr("gait")], [gait])
        if reals:
            self.fmu.setReal(archive.vrs(list(reals)), [float(v) for v in reals.values()])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.vr_q = archive.vrs([f"q[{k}]" for k in range(1, 13)])
        self.vr_qd = archive.vrs([f"qd[{k}]" for k in range(1, 13)])
        self.vr_p = archive.vrs([f"base.p[{k}]" for k in range(1, 4)])
        self.vr_v = archive.vrs([f"base.v[{k}]" for k in range(1, 4)])
        self.vr_quat = archive.vrs([f"base.quat[{k}]" for k in range(1, 5)])
        self.vr_tau = archive.vrs([f"tau[{k}]" for k in range(1, 13)])
        self.vr_fault = archive.vr("fault")

    def step(self) -> int:
        f = self.fmu
        f.setReal(self.vr_q + self.vr_qd + self.vr_p + self.vr_v + self.vr_quat,
                  list(self.q) + list(self.qd) + list(self.base_p) + list(self.base_v) + list(self.quat))
        status = status_of(f.fmi2DoStep, f.component, self.t, H, 1)
        if status <= WARNING:
            self.t += H
        return status

    def steps(self, seconds: float) -> list[int]:
        return [self.step() for _ in range(round(seconds / H))]

    def tau(self) -> np.ndarray:
        return np.array(self.fmu.getReal(self.vr_tau))

    def fault(self) -> int:
        return self.fmu.getInteger([self.vr_fault])[0]

    def close(self):
        self.fmu.freeInstance()


def assert_safe_torques(tau: np.ndarray) -> None:
    effort = joint_limits()[2]
    assert np.all(np.isfinite(tau)), tau
    assert np.all(np.abs(tau) <= effort + 1e-9), (tau, effort)


def test_the_defaults_are_an_operating_point(archive):
    """Every input at its start value (as a master that connects nothing feeds them): finite torques,
    no error, for 10 s."""
    fmu = archive.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    tau_vrs = archive.vrs([f"tau[{k}]" for k in range(1, 13)])
    for n in range(round(10.0 / H)):
        assert status_of(fmu.fmi2DoStep, fmu.component, n * H, H, 1) == OK, messages(fmu)[-3:]
        if n % 480 == 0:
            assert_safe_torques(np.array(fmu.getReal(tau_vrs)))
    assert fmu.getInteger([archive.vr("fault")]) == [FAULT_NONE]
    fmu.freeInstance()


def test_a_calf_past_its_limit_holds_then_recovers_and_walks(archive):
    run = Run(archive, gait="trot", reals={"stand.rise_time": 0.5, "locomotion.start_delay": 0.2})
    lower, upper, _ = joint_limits()
    assert all(s == OK for s in run.steps(1.0))
    calf = 2  # FR calf
    run.q[calf] = lower[calf] - 0.3
    statuses = run.steps(0.2)
    assert set(statuses) == {WARNING}, statuses
    assert run.fault() == FAULT_JOINT
    assert_safe_torques(run.tau())
    logged = messages(run.fmu)
    assert sum("fault 1" in m for m in logged) == 1, "logged once, when the hold begins"
    # The hold pushes the calf back towards its limit.
    assert run.tau()[calf] > 0.0
    # Back inside the limits: after the recovery time the controller rises, then walks again.
    run.q[calf] = robot_toml()["stand"]["crouch_joint_angles"][calf]
    statuses = run.steps(0.6)
    assert statuses[-1] == OK and run.fault() == FAULT_NONE
    run.steps(0.5 + 0.2 + 0.3)
    # The hold and the rise report no MPC solve (status -1, not solved); walking again, it solves.
    # (Not its iteration count: the default active set reports 0 changes when no row is active.)
    status = run.fmu.getInteger([archive.vr("mpc.status")])[0]
    assert status == 0, f"the MPC solves again after the rise (status {status})"
    seen_swing = False
    for _ in range(240):
        run.step()
        contact = run.fmu.getReal(archive.vrs([f"contact[{k}]" for k in range(1, 5)]))
        seen_swing |= min(contact) == 0.0
    assert seen_swing, "the trot lifts feet again"
    run.close()


def test_a_tilted_trunk_holds(archive):
    run = Run(archive)
    run.steps(0.5)
    angle = math.radians(40.0)  # beyond the MPC's 30 degree bound
    run.quat = np.array([math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0])
    assert set(run.steps(0.1)) == {WARNING}
    assert run.fault() == FAULT_TILT
    assert_safe_torques(run.tau())
    run.quat = np.array([1.0, 0.0, 0.0, 0.0])
    run.steps(0.6)
    assert run.fault() == FAULT_NONE
    run.close()


def test_no_foot_on_the_ground_holds(archive):
    """A robot in free fall (every foot moves with the trunk): after 0.5 s the controller holds."""
    run = Run(archive)
    run.steps(0.5)
    statuses = []
    for _ in range(round(0.7 / H)):
        run.base_v[2] -= 9.81 * H
        run.base_p[2] += run.base_v[2] * H
        statuses.append(run.step())
    assert statuses[round(0.3 / H)] == OK, "a short flight is no fault"
    assert statuses[-1] == WARNING
    assert run.fault() == FAULT_NO_FOOT
    assert_safe_torques(run.tau())
    run.close()


def test_a_quaternion_slightly_off_unit_is_normalised_with_a_warning(archive):
    run = Run(archive)
    run.steps(0.1)
    reference = run.tau()
    run.quat = np.array([1.002, 0.0, 0.0, 0.0])
    assert run.step() == WARNING
    assert any("normalised" in m for m in messages(run.fmu))
    run.quat = np.array([1.02, 0.0, 0.0, 0.0])  # 2 %: not a measured orientation
    assert run.step() == ERROR
    assert any("unit quaternion" in m for m in messages(run.fmu))
    assert np.all(np.isfinite(run.tau())) and np.all(np.isfinite(reference))
    run.close()


def test_a_command_out_of_range_is_clamped_with_a_warning(archive):
    run = Run(archive)
    vx = archive.vr("cmd.vx")
    assert status_of(run.fmu.fmi2SetReal, run.fmu.component, (c_uint * 1)(vx), 1, (c_double * 1)(1.5000001)) == WARNING
    assert run.fmu.getReal([vx]) == [1.5]
    assert any("cmd.vx" in m and "clamped" in m for m in messages(run.fmu))
    assert run.step() == OK
    run.close()


@pytest.mark.parametrize("tc,h", [(math.inf, H), (-math.inf, H), (math.nan, H), (0.0, 0.0), (0.0, -H),
                                  (0.0, math.nan), (0.0, math.inf), (1e308, 1e308)],
                         ids=["tc+inf", "tc-inf", "tc-nan", "h0", "h-neg", "h-nan", "h-inf", "end-overflow"])
def test_times_that_are_no_step_are_errors_and_no_nan_torque_is_emitted(archive, tc, h):
    run = Run(archive)
    run.steps(0.05)
    before = run.tau()
    assert status_of(run.fmu.fmi2DoStep, run.fmu.component, tc, h, 1) == ERROR
    assert any("fmi2DoStep" in m and ("finite" in m or "positive" in m) for m in messages(run.fmu)), messages(run.fmu)
    after = run.tau()  # readable in the error state, for debugging
    assert np.all(np.isfinite(after)) and np.array_equal(after, before)
    run.close()


@pytest.mark.parametrize("tolerance,stop", [(None, math.nan), (None, math.inf), (math.nan, None), (-1e-3, None)],
                         ids=["stop-nan", "stop-inf", "tol-nan", "tol-negative"])
def test_setup_experiment_refuses_what_is_no_number(archive, tolerance, stop):
    fmu = archive.instantiate()
    args = (fmu.component, int(tolerance is not None), 0.0 if tolerance is None else tolerance, 0.0,
            int(stop is not None), 0.0 if stop is None else stop)
    assert status_of(fmu.fmi2SetupExperiment, *args) == ERROR
    assert any("fmi2SetupExperiment" in m for m in messages(fmu))
    fmu.freeInstance()


def test_an_unknown_log_category_is_a_warning_and_ignored(archive):
    fmu = archive.instantiate()
    cats = (c_char_p * 2)(b"logNoSuchThing", b"logEvents")
    assert status_of(fmu.fmi2SetDebugLogging, fmu.component, 1, 2, cats) == WARNING
    assert any("logNoSuchThing" in m and "ignored" in m for m in messages(fmu))
    fmu.setupExperiment(startTime=0.0)  # still usable: no error state
    fmu.freeInstance()


def test_a_tunable_parameter_changed_mid_run_acts_and_a_fixed_one_is_refused(archive):
    runs = []
    for change in (False, True):
        run = Run(archive)
        run.steps(0.3)
        if change:
            assert status_of(run.fmu.fmi2SetReal, run.fmu.component, (c_uint * 1)(archive.vr("stand.bandwidth")), 1,
                             (c_double * 1)(80.0)) == OK
        run.q = run.q + 0.02  # a pose error the gains act on
        run.step()
        runs.append(run.tau())
        delay = archive.vr("locomotion.start_delay")
        assert status_of(run.fmu.fmi2SetReal, run.fmu.component, (c_uint * 1)(delay), 1, (c_double * 1)(1.0)) == ERROR
        run.close()
    assert not np.array_equal(runs[0], runs[1])
    # bandwidth 35.6 -> 80 rad/s on the same error: the impedance grows (the sign of the change follows the error).
    assert np.sum(np.abs(runs[1])) > np.sum(np.abs(runs[0]))


def test_outputs_are_bit_reproducible_and_solve_times_are_zero_by_default(archive):
    outputs = []
    names = [v for v in ("mpc.solve_time", "wbc.solve_time")]
    for _ in range(2):
        run = Run(archive, gait="trot", reals={"stand.rise_time": 0.1, "locomotion.start_delay": 0.0})
        run.steps(0.5)
        outputs.append((run.tau(), run.fmu.getReal(archive.vrs(names)),
                        run.fmu.getInteger(archive.vrs(["mpc.status", "mpc.iterations"]))))
        run.close()
    assert np.array_equal(outputs[0][0], outputs[1][0])
    assert outputs[0][1] == [0.0, 0.0] == outputs[1][1]
    # Solved (status 0), with the same iteration count (the active set's changes; 0 is possible).
    assert outputs[0][2] == outputs[1][2] and outputs[0][2][0] == 0 and outputs[0][2][1] >= 0
    fmu = archive.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setBoolean([archive.vr("report_solve_times")], [True])
    fmu.setString([archive.vr("gait")], ["trot"])
    fmu.setReal(archive.vrs(["stand.rise_time", "locomotion.start_delay"]), [0.1, 0.0])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for n in range(240):
        fmu.doStep(n * H, H)
    assert fmu.getReal(archive.vrs(names))[0] > 0.0
    fmu.freeInstance()


def test_status_codes_and_counters_are_integers_with_not_solved_yet(archive):
    md = ET.parse(archive.unzip_dir / "modelDescription.xml").getroot()
    types = {v.get("name"): [c.tag for c in v][0] for v in md.iter("ScalarVariable")}
    for name in ("mpc.status", "wbc.status", "mpc.iterations", "wbc.iterations", "fallbacks", "fault"):
        assert types[name] == "Integer", name
    units = {v.get("name"): [c for c in v][0].get("unit") for v in md.iter("ScalarVariable")}
    assert [units["mm.v[1]"], units["mm.v[2]"], units["mm.v[3]"]] == ["m/s", "m/s", "rad/s"]
    assert md.get("generationDateAndTime")
    assert "stands the robot up" not in md.get("description")
    fault = [v for v in md.iter("ScalarVariable") if v.get("name") == "fault"][0]
    for code in range(4):
        assert f"{code} " in fault.get("description")
    fmu = archive.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert fmu.getInteger(archive.vrs(["mpc.status", "wbc.status"])) == [-1, -1]
    fmu.freeInstance()


@pytest.mark.parametrize("name,value", [("base.p[3]", 1.7976931348623157e308), ("base.p[1]", 1e308),
                                        ("base.v[1]", 1e308), ("qd[4]", -1e300)])
def test_a_state_no_robot_can_be_in_is_an_error_not_a_nan(archive, name, value):
    """Finite but absurd measurements (an unscaled signal) would overflow the controller's
    arithmetic into NaN references: they are refused like NaN, naming the input."""
    run = Run(archive, gait="trot", reals={"stand.rise_time": 0.1, "locomotion.start_delay": 0.0})
    run.steps(0.2)
    run.fmu.setReal([archive.vr(name)], [value])
    f = run.fmu
    assert status_of(f.fmi2DoStep, f.component, run.t, H, 1) == ERROR
    assert any(name in m and "no measurement of a legged robot" in m for m in messages(f)), messages(f)[-3:]
    outputs = f.getReal(archive.vrs(fmu_mod.REAL_OUTPUT_NAMES))
    assert np.all(np.isfinite(outputs))
    run.close()
