"""The fall rule of `CosimResult.summary()` and `metrics.fall_time`: a trunk tilt beyond FALL_TILT,
or a non-foot body pressing on the floor with more than NON_FOOT_FORCE_LIMIT (a graze below it,
as MuJoCo reports for calf cylinders beside a loaded foot, is not a fall)."""

import numpy as np
import pytest

from animal_gaits_verify import metrics
from animal_gaits_verify.cosim_result import FALL_TILT, NON_FOOT_FORCE_LIMIT, CosimResult
from animal_gaits_verify.fmu import INPUT_NAMES, OUTPUT_NAMES


def result(tilt: np.ndarray, non_foot_force: np.ndarray) -> CosimResult:
    n = len(tilt)
    inputs = np.zeros((n, len(INPUT_NAMES)))
    inputs[:, INPUT_NAMES.index("base.p[3]")] = 0.4
    return CosimResult(robot="a1", plant="test", step_size=0.01, nominal_base_height=0.4, rise_time=0.0,
                       walking_start=0.0, time=np.arange(n) * 0.01, inputs=inputs,
                       outputs=np.zeros((n, len(OUTPUT_NAMES))),
                       plant_columns={"plant.tilt": tilt, "plant.non_foot_force": non_foot_force})


@pytest.mark.parametrize("tilt, force, fall_at", [
    (0.1, 0.0, None),
    (0.1, 0.5 * NON_FOOT_FORCE_LIMIT, None),      # a graze
    (0.1, 77.0, 0.5),                             # a thigh on the floor
    (FALL_TILT + 0.01, 0.0, 0.5),                 # tipped over
])
def test_fall_rule(tilt, force, fall_at):
    t_tilt, t_force = np.full(100, 0.05), np.zeros(100)
    t_tilt[50:], t_force[50:] = tilt, force
    r = result(t_tilt, t_force)
    assert r.summary()["fell"] == (fall_at is not None)
    assert metrics.fall_time(r) == (None if fall_at is None else pytest.approx(fall_at))
