"""Blind walking on 5° slopes: the controller takes its heights from the ground its feet stand on
(core/src/reference/ground.rs), so it walks up and down a slope at 0.5 m/s without knowing it is
there. Measured against z = 0, the trunk's reference would fold the legs within a few strides
(before the ground plane: 5 of the robustness scorecard's 24 slope cells stood).

Each run: the sweep scenario walk_0.5 (0.5 m/s forward, 10 s with the stand-up) on a MuJoCo slope
rising (or falling) along +x; it must stand to the end and hold its trunk above the slope under it
as it does above flat ground: over the walking part, the largest deviation from the nominal height
at most HEIGHT_TOLERANCE more than in the same walk on flat ground (the A1's trot sags 4 cm on flat
ground already, a separate matter).

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from animal_gaits_verify import cosim, paths
from animal_gaits_verify.perturbations import parse_perturbations
from animal_gaits_verify.scenarios import load_scenario

WALK = paths.REPO_ROOT / "verification" / "sweeps" / "scenarios" / "walk_0.5.toml"
# m: how much more the trunk's height above the ground under it may deviate from the nominal
# stand.base_height on the slope than on flat ground (a stride's worth of slope, 0.15 m x tan 5°,
# is 1.3 cm: the feet's plane lags the trunk by up to a stride).
HEIGHT_TOLERANCE = 0.015

CASES = [("aliengo", "trot", 5.0), ("laikago", "motion_matching", -5.0), ("a1", "trot", 5.0)]


def largest_height_error(result, start: float, degrees: float) -> float:
    """Largest |trunk height above the slope under it - nominal| (m) from 1 s after walking starts."""
    walking = result.time >= start + 1.0
    x, z = result.column("base.p[1]"), result.column("base.p[3]")
    # The slope passes through the origin: its height under the trunk is x tan(angle).
    above_ground = z - x * math.tan(math.radians(degrees))
    return float(np.max(np.abs(above_ground[walking] - result.nominal_base_height)))


@pytest.mark.parametrize("robot, gait, degrees", CASES, ids=[f"{r}-{g}-{d:+g}deg" for r, g, d in CASES])
def test_walks_a_slope_blind_at_its_nominal_height_above_it(archive, robot, gait, degrees):
    scenario = load_scenario(str(WALK))
    start = cosim.walking_start(archive)
    duration = scenario.run_duration(start)
    profile = cosim.scenario_profile(scenario, start, duration, archive)
    slope = parse_perturbations([{"kind": "slope", "degrees": degrees, "direction": 0.0}], "test")
    result = cosim.run_cosim(robot, "mujoco", duration, profile, archive=archive, strings={"gait": gait},
                             perturbations=slope)
    assert result.first_fall() is None, f"{robot} fell at {result.first_fall()}"
    flat = cosim.run_cosim(robot, "mujoco", duration, profile, archive=archive, strings={"gait": gait})
    on_slope, on_flat = largest_height_error(result, start, degrees), largest_height_error(flat, start, 0.0)
    assert on_slope < on_flat + HEIGHT_TOLERANCE, (
        f"height error {on_slope:.4f} m on the slope, {on_flat:.4f} m on flat ground")
    # It did walk the slope: a metre or more along it.
    x = result.column("base.p[1]")
    assert abs(x[-1] - x[0]) > 1.0
