"""Closed loop: the motion-matching gait walks Aliengo in MuJoCo through the paper's ramp.

The FMU (gait = motion_matching, the MANN dog clips of ../shared/mocap) runs Aliengo for 30 s
while the forward command ramps from 0 (when walking starts) to 0.9 m/s. The run must not fall,
the robot must follow the planner's speed (FMU output mm.v) within the paper's metric
(tolerances.MOTION_MATCHING_SPEED_RMSE), and the MPC and WBC QPs it dumped must pass every
check of `gaits-verify qp` (every EVERY-th QP of each kind). Then each robot walks the turn
scenario on the same clips (about 3 s each).

Needs target/fmu/AnimalGaits.fmu (`make fmu`) and the clips. Missing: skipped locally, a
failure when CI is set.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from animal_gaits_verify import cosim, gait_classify, paths, tolerances, tracking
from animal_gaits_verify.conventions import LEGS
from animal_gaits_verify.qp import load

from conftest import assert_dumped_qps_pass, assert_walked, require_mann_clips, run_scenario
from test_walk_mujoco import VELOCITY_TOLERANCE

ROBOT = "aliengo"
DURATION = 30.0  # s: the paper's ramp
RAMP_TOP_SPEED = 0.9  # m/s
MANN_STRINGS = {"gait": "motion_matching", "mocap_dir": str(paths.MANN_DIR),
                "mocap_manifest": str(paths.MANN_MANIFEST)}
DUMP_DIR = paths.REPO_ROOT / "target" / "verification" / "qp_motion_matching_dumps"
# Every 8th QP: about 105 MPC and 420 WBC QPs of the 30 s run, a minute of checking on 2 cores.
EVERY = 8

_run: dict = {}


def ramp_run(archive) -> cosim.CosimResult:
    if "result" not in _run:
        require_mann_clips()
        shutil.rmtree(DUMP_DIR, ignore_errors=True)
        rise = float(archive.variables["stand.rise_time"].start)
        profile = cosim.parse_profile(f"ramp:{RAMP_TOP_SPEED}", DURATION, rise)
        strings = {**MANN_STRINGS, "qp_dump_dir": str(DUMP_DIR)}
        _run["result"] = cosim.run_cosim(ROBOT, "mujoco", DURATION, profile, archive=archive, strings=strings)
    return _run["result"]


def executed_gaits(result: cosim.CosimResult) -> str:
    """Footfall classes of the executed contact schedule (FMU output contact) per 0.1 m/s band."""
    stride = int(round(1.0 / (tracking.TRACKING_RATE_HZ * result.step_size)))
    t = result.time[::stride]
    contacts = {leg: result.column(f"contact[{k + 1}]")[::stride] > 0.5 for k, leg in enumerate(LEGS)}
    strides = gait_classify.classify_strides(t, contacts, result.column("cmd.vx")[::stride],
                                             result.column("mm.v[1]")[::stride])
    bands = gait_classify.by_band(strides, [round(0.1 * k, 1) for k in range(11)])
    return gait_classify.format_bands(bands)


def test_motion_matching_follows_the_ramp_without_falling(archive):
    result = ramp_run(archive)
    s = result.summary()
    rmse = s.get("planner_speed_rmse_ma60")
    print(f"\n{ROBOT} motion matching ramp: fell {s['fell']}, failure {s['failure']}, "
          f"planner-speed RMSE (vx, vy, wz) {rmse}, mean velocity {s.get('mean_velocity')} for "
          f"{s.get('mean_command')}, height {s.get('base_height_range')}, tilt {s.get('max_tilt_walking')}, "
          f"fallbacks {s.get('fallbacks')}\n{executed_gaits(result)}")
    assert result.failure is None, result.failure
    assert not s["fell"], s
    assert len(result.time) * result.step_size >= DURATION - result.step_size
    assert np.all(np.isfinite(result.tau))
    assert rmse[0] <= tolerances.MOTION_MATCHING_SPEED_RMSE, (rmse, tolerances.MOTION_MATCHING_SPEED_RMSE)
    # The ramp was really walked: the mean forward speed is the command's, within the trot tests'
    # band (a planner that stood still would be tracked perfectly).
    achieved, commanded = s["mean_velocity"][0], s["mean_command"][0]
    assert abs(achieved - commanded) <= VELOCITY_TOLERANCE * commanded, (achieved, commanded)


def test_motion_matching_qps_pass_every_check(archive):
    ramp_run(archive)
    if not all(load.dump_path(DUMP_DIR, k).is_file() for k in load.KINDS):
        pytest.fail(f"the motion-matching run dumped no QPs to {DUMP_DIR}")
    assert_dumped_qps_pass(DUMP_DIR, EVERY, f"{ROBOT} motion matching")


@pytest.mark.parametrize("robot", paths.ROBOT_NAMES)
def test_motion_matching_turns_on_the_mann_clips(archive, robot):
    # The turn scenario (0.3 m/s forward, 0.5 rad/s) on the MANN clips: there the dog lifts both
    # front feet while it turns, and before the support filter asked for a front and a hind foot
    # Aliengo and the A1 stood on their hind pairs, pitched forward and fell (at 5.9 s and 3.9 s).
    require_mann_clips()
    result, duration = run_scenario(archive, robot, "turn", MANN_STRINGS)
    assert_walked(result, f"{robot} turn", duration)
    s = result.summary()
    # It turned: the mean yaw rate is at least half the command (the dog's turning clips are
    # slower than 0.5 rad/s at this speed; measured 0.37 to 0.54 rad/s).
    assert s["mean_velocity"][2] >= 0.5 * s["mean_command"][2], (s["mean_velocity"], s["mean_command"])
