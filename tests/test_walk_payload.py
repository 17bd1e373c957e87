"""Walking with a payload the controller is not told of. The MPC estimates the constant load its
single-rigid-body model misses from its own one-step prediction errors and adds it to its dynamics
and to the WBC's floating-base rows (core/src/mpc/disturbance.rs), so the trunk holds its height and
the robot keeps walking; the FMU reports the estimate (outputs load.force, load.torque).

Each case: the sweep scenario walk_0.5 (0.5 m/s forward, 10 s with the stand-up) with the robustness
scorecard's payload, 3 kg 5 cm ahead of and above the trunk origin (25 % of the A1's mass, 14 % of
Aliengo's), and the same walk without it. Before the estimate the A1 fell in 3 of the 4 scorecard
cells with this payload, its trunk 3 cm low within 0.8 s of walking. The run must stand, its mean
trunk height over the walk must be within PAYLOAD_HEIGHT_DIFFERENCE of the unloaded walk's, and the
estimated vertical load must have grown by the payload's weight within PAYLOAD_LOAD_RATIO.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import numpy as np
import pytest

from animal_gaits_verify import cosim, paths
from animal_gaits_verify.perturbations import parse_perturbations
from animal_gaits_verify.scenarios import load_scenario
from animal_gaits_verify.tolerances import PAYLOAD_HEIGHT_DIFFERENCE, PAYLOAD_LOAD_RATIO

WALK = paths.REPO_ROOT / "verification" / "sweeps" / "scenarios" / "walk_0.5.toml"
PAYLOAD = {"kind": "payload", "mass": 3.0, "offset": [0.05, 0.0, 0.05]}
GRAVITY = 9.81
# s after walking starts: the estimate's time constant is the MPC horizon (0.7 s), so 3 s is past
# four of them.
SETTLED = 3.0

CASES = [("a1", "mujoco"), ("a1", "drake"), ("aliengo", "mujoco")]


def walk_means(result, start: float) -> tuple[float, float]:
    """Mean trunk height (m) and mean estimated vertical load (N) once the estimate has settled."""
    settled = result.time >= start + SETTLED
    return (float(np.mean(result.column("base.p[3]")[settled])),
            float(np.mean(result.column("load.force[3]")[settled])))


@pytest.mark.parametrize("robot, plant", CASES, ids=[f"{r}-{p}" for r, p in CASES])
def test_walks_with_an_unknown_payload_at_its_height_and_reports_it(archive, robot, plant):
    scenario = load_scenario(str(WALK))
    start = cosim.walking_start(archive)
    duration = scenario.run_duration(start)
    profile = cosim.scenario_profile(scenario, start, duration, archive)
    loaded = cosim.run_cosim(robot, plant, duration, profile, archive=archive,
                             perturbations=parse_perturbations([PAYLOAD], "test"))
    assert loaded.first_fall() is None, f"{robot} fell at {loaded.first_fall()} with the payload"
    assert loaded.first_fault() is None, f"fault {loaded.first_fault()}"
    unloaded = cosim.run_cosim(robot, plant, duration, profile, archive=archive)
    (z_loaded, load_loaded), (z_unloaded, load_unloaded) = walk_means(loaded, start), walk_means(unloaded, start)
    assert abs(z_loaded - z_unloaded) < PAYLOAD_HEIGHT_DIFFERENCE, (
        f"trunk at {z_loaded:.4f} m with the payload, {z_unloaded:.4f} m without")
    ratio = (load_unloaded - load_loaded) / (PAYLOAD["mass"] * GRAVITY)
    lo, hi = PAYLOAD_LOAD_RATIO
    assert lo < ratio < hi, (
        f"estimated load {load_loaded:.1f} N with the payload, {load_unloaded:.1f} N without: "
        f"{ratio:.2f} of its weight")
