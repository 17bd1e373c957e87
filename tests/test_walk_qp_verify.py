"""The QPs dumped by the MuJoCo walking runs (test_walk_mujoco.py, which runs
first) re-solved by OSQP and CasADi and KKT-checked, 100 % within the tolerances of
tolerances.py. Every second QP of each robot's 10 s forward trot is checked (about 1,800 QPs:
A1, Aliengo and Laikago, MPC and WBC), which keeps the CI time near a minute.
"""

from __future__ import annotations

import pytest

from animal_gaits_verify.qp import load

from conftest import assert_dumped_qps_pass, missing_prerequisite
from test_walk_mujoco import DUMP_ROOT, ROBOTS

EVERY = 2


@pytest.mark.parametrize("robot", ROBOTS)
def test_walking_qps_pass_every_check(robot):
    directory = DUMP_ROOT / robot
    if not all(load.dump_path(directory, k).is_file() for k in load.KINDS):
        missing_prerequisite(f"no walking QP dumps in {directory}: run tests/test_walk_mujoco.py first")
    assert_dumped_qps_pass(directory, EVERY, robot)
