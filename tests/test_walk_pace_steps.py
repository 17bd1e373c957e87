"""Closed loop, default gait (motion matching on the packed synthetic data), MuJoCo: step commands
into the pace band and the 60 s mixed scenario.

The ramp scenarios accelerate slowly (0.03 m/s²). A step command, as a user gives one on the
command line, starts the pace at once, and the lateral pairs then sway the trunk from side to
side. With the dog's stance width taken as is
(`[gait_transfer] robot_half_width_per_scaled_dog_half_width` 1.0) the Aliengo fell in 4 s to 6 s of walking at 0.4, 0.5 and 0.6 m/s (a stance calf over-extended after
the trunk sagged), and in the mixed scenario at 12.2 s; Laikago fell at 0.6 m/s. With 0.5 they walk
(docs/tuning.md gives the measurements).

Asserts: no fall (no FMU error, no trunk or leg on the floor) and a mean forward speed within 20 %
of the command, for all three robots (the A1 fell at steps to 0.5 and 0.6 m/s before the MPC's COM
reference swayed over the support, reference/lateral_sway.rs).
About 15 s of wall time. Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally,
a failure when CI is set.
"""

from __future__ import annotations

import numpy as np
import pytest

from animal_gaits_verify import cosim
from animal_gaits_verify import fmu as fmu_mod

from conftest import assert_walked, run_scenario

STEP_RUN_DURATION = 12.0  # s: the 2 s stand-up + 10 s of walking (the falls came at 5.3 s to 7.6 s)
STEP_SPEEDS = (0.4, 0.5, 0.6)  # m/s: the pace band of the packed data on these robots
SPEED_TOLERANCE = 0.20  # relative to the command, as in test_walk_mujoco.py


@pytest.mark.parametrize("robot", ["a1", "aliengo", "laikago"])
@pytest.mark.parametrize("speed", STEP_SPEEDS)
def test_step_into_the_pace_band(archive, robot, speed):
    result = cosim.run_cosim(robot, "mujoco", STEP_RUN_DURATION, fmu_mod.Command(speed, 0.0, 0.0),
                             archive=archive)
    assert_walked(result, f"{robot} {speed} m/s")
    mean_vx = result.summary()["mean_velocity"][0]
    assert mean_vx == pytest.approx(speed, rel=SPEED_TOLERANCE), (robot, speed, mean_vx)


def test_aliengo_mixed_scenario(archive):
    result, duration = run_scenario(archive, "aliengo", "mixed_60s")
    assert_walked(result, "aliengo mixed_60s", duration)
    assert np.all(np.isfinite(result.tau))
