"""Walking with a biased velocity measurement. The planted feet's kinematics show the error of the
measured base velocity, which the controller estimates and takes off before it reads the velocity
(core/src/leg_odometry.rs); the FMU reports the estimate (output velocity.bias).

Each case: the sweep scenario turn_8s (0.3 m/s and 0.5 rad/s) with the robustness scorecard's
sensor_bias (0.05 m/s on each world axis of base.v, 0.02 rad of attitude, 0.01 rad/s of gyro and
0.005 rad of encoder bias). Without the estimate the A1 fell at 7.7 s in MuJoCo and in Drake: the
MPC held the biased velocity on the plan, the trunk drifted sideways off the feet, and a left foot
stepped across the right one. The run must stand, and over the last 3 s of the turn the estimate
must be within LEG_ODOMETRY_ERROR of the true bias on each axis; without the bias, of zero.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import numpy as np
import pytest

from animal_gaits_verify import cosim, paths
from animal_gaits_verify.perturbations import parse_perturbations
from animal_gaits_verify.scenarios import load_scenario
from animal_gaits_verify.tolerances import LEG_ODOMETRY_ERROR

TURN = paths.REPO_ROOT / "verification" / "sweeps" / "scenarios" / "turn_8s.toml"
VELOCITY_BIAS = 0.05
SENSOR_BIAS = {"kind": "sensor_noise", "gyro_bias": 0.01, "attitude_bias": 0.02,
               "velocity_bias": VELOCITY_BIAS, "encoder_bias": 0.005}
# s before the scenario's end: the estimate's time constant is the MPC horizon (0.7 s), and the
# turn starts 1 s into the scenario, so this window is past seven of them.
WINDOW = 3.0

CASES = [("a1", "mujoco", True), ("a1", "drake", True), ("a1", "mujoco", False)]


@pytest.mark.parametrize("robot, plant, biased", CASES,
                         ids=[f"{r}-{p}-{'biased' if b else 'unbiased'}" for r, p, b in CASES])
def test_turns_on_a_biased_velocity_and_estimates_the_bias(archive, robot, plant, biased):
    scenario = load_scenario(str(TURN))
    start = cosim.walking_start(archive)
    duration = scenario.run_duration(start)
    profile = cosim.scenario_profile(scenario, start, duration, archive)
    perturbations = parse_perturbations([SENSOR_BIAS], "test") if biased else None
    result = cosim.run_cosim(robot, plant, duration, profile, archive=archive, perturbations=perturbations)
    assert result.first_fall() is None, f"{robot} fell at {result.first_fall()}"
    assert result.first_fault() is None, f"fault {result.first_fault()}"
    end = start + scenario.duration
    window = (result.time >= end - WINDOW) & (result.time < end)
    truth = VELOCITY_BIAS if biased else 0.0
    for axis in (1, 2, 3):
        estimate = float(np.mean(result.column(f"velocity.bias[{axis}]")[window]))
        assert abs(estimate - truth) < LEG_ODOMETRY_ERROR, (
            f"velocity.bias[{axis}] {estimate:.4f} m/s over the last {WINDOW} s, the truth {truth} m/s")
