"""Stepping into a stand on dog data the planner was not tuned on: the standing feet keep a support.

Fold 1 of the MANN locomotion clips (`gaits-folds`' split of ../shared/mocap/manifest.csv into 4
folds) alone as the planner's database. Its slow data has no straight walk from standing: at the
start of the ramp (0 -> 0.9 m/s over 30 s) the plan takes four steps while turning right at up to
0.45 rad/s, then stands for about 2 s. On the dog's narrow track the last steps crossed the feet
(a front-left foot 2.5 cm right of the trunk's midline) and the trunk then yawed 0.27 rad over
them, so the stand rested on a sliver of support and the robot rolled over it 1-3 s later: five
of the six robot x plant pairs fell. A foot whose stance becomes a stand now goes to the standing
pose's width (core/src/locomotion.rs, `StandTail::stance_becomes_a_stand`).

The case: Laikago in MuJoCo through the ramp's first 10 s of walking (it fell at 8.9 s). It must
stand, the plan must hold at least one four-foot stand of STAND_SECONDS (else the case no longer
tests a stand), and at the middle of each such stand every foot must lie on its own side of the
trunk by at least the foot radius, in the trunk's heading frame. The fold manifests derive from
research-only data and are written to pytest's temporary folder, not into the repository.

Needs target/fmu/AnimalGaits.fmu (`make fmu`) and the MANN clips; missing: skipped locally, a
failure when CI is set.
"""

from __future__ import annotations

import numpy as np

from animal_gaits_verify import cosim, paths
from animal_gaits_verify.conventions import LEGS
from animal_gaits_verify import folds as folds_mod
from animal_gaits_verify.plants.mujoco import urdf_foot_collisions
from animal_gaits_verify.scenarios import load_scenario
from conftest import require_mann_clips

ROBOT, PLANT = "laikago", "mujoco"
# s of walking simulated: the plan's stand runs from about 4.5 to 6.5 s of walking (6.5 to 8.5 s
# of the run), and the fall came at 6.9 s of walking.
WALKING = 10.0
# s with all four feet planned down that count as a stand (the plan's steps here take 0.2-0.3 s).
STAND_SECONDS = 1.0
LEFT = {"FR": False, "FL": True, "RR": False, "RL": True}


def fold_manifest(directory):
    header, rows = folds_mod.read_manifest(paths.MANN_MANIFEST)
    folds = folds_mod.split(folds_mod.locomotion_clips(rows), 4)
    return folds_mod.write_folds(folds, header, directory, paths.MANN_MANIFEST)[0]


def stands(contact: np.ndarray, step: float) -> list[tuple[int, int]]:
    """Index ranges [a, b) where all four feet are planned down for at least STAND_SECONDS."""
    down = contact.all(axis=1)
    out, start = [], None
    for i, d in enumerate(np.append(down, False)):
        if d and start is None:
            start = i
        elif not d and start is not None:
            if (i - start) * step >= STAND_SECONDS:
                out.append((start, i))
            start = None
    return out


def test_a_stand_after_turning_steps_rests_on_feet_on_their_own_sides(archive, tmp_path):
    require_mann_clips()
    manifest = fold_manifest(tmp_path / "folds")
    scenario = load_scenario("ramp")
    start = cosim.walking_start(archive)
    profile = cosim.scenario_profile(scenario, start, scenario.run_duration(start), archive)
    strings = {"gait": "motion_matching", "mocap_dir": str(paths.MANN_DIR), "mocap_manifest": str(manifest)}
    result = cosim.run_cosim(ROBOT, PLANT, start + WALKING, profile, archive=archive, strings=strings)
    assert result.failure is None, result.failure
    assert result.first_fall() is None, f"{ROBOT} fell at {result.first_fall()} s"

    contact = np.column_stack([result.column(f"contact[{k}]") > 0.5 for k in range(1, 5)])
    walking = result.time >= start
    found = [(a, b) for a, b in stands(contact, result.step_size) if walking[a]]
    assert found, f"no stand of {STAND_SECONDS} s in the plan after walking starts: the case tests nothing"
    feet = urdf_foot_collisions(paths.robot_urdf(ROBOT))
    yaws = result.yaw_roll_pitch()[0]
    for a, b in found:
        i = (a + b) // 2
        yaw = yaws[i]
        left_axis = np.array([-np.sin(yaw), np.cos(yaw)])
        trunk = np.array([result.column("base.p[1]")[i], result.column("base.p[2]")[i]])
        for leg in LEGS:
            foot = np.array([result.column(f"plant.foot_x.{leg}")[i], result.column(f"plant.foot_y.{leg}")[i]])
            offset = float(left_axis @ (foot - trunk))
            on_its_side = offset if LEFT[leg] else -offset
            radius = feet[leg][1]
            assert on_its_side >= radius, (
                f"at {result.time[i]:.2f} s, in a {(b - a) * result.step_size:.1f} s stand, the {leg} foot is "
                f"{offset:+.3f} m beside the trunk (left positive): not on its own side by the foot radius {radius} m")
