"""run_cosim(stop_after_fall=S): the run ends S seconds after the first sample of the fall rule, and
up to there it is the full run, bit for bit (the sweeps use it so that a fallen robot is not
simulated to the end of its scenario).

The case: the A1 walking at 0.5 m/s with the default gait in MuJoCo is pushed sideways with 40 N s
(a change of trunk velocity of about 3 m/s, five times the robustness target's 0.6 m/s) 1 s after
walking starts, and falls; a standing A1 never falls, so its run is whole.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import numpy as np

from animal_gaits_verify import cosim
from animal_gaits_verify.fmu import OUTPUT_NAMES, Command
from animal_gaits_verify.perturbations import Perturbations, Push

# Outputs that are wall-clock measurements, never equal between two runs.
CLOCKS = [k for k, name in enumerate(OUTPUT_NAMES) if name.endswith(".solve_time")]


PUSH = Perturbations((Push(start=1.0, direction=90.0, impulse=40.0, duration=0.1),), ("test push",))


def test_a_run_stops_half_a_second_after_the_fall_and_equals_the_full_run_until_then(archive):
    def run(**kw):
        return cosim.run_cosim("a1", "mujoco", 6.0, Command(0.5, 0.0, 0.0), archive=archive, perturbations=PUSH,
                               **kw)
    full = run()
    fall = full.first_fall()
    assert fall is not None, "the A1 stands a 40 N s side push: choose another falling case for this test"
    assert fall[0] < 5.4, f"the fall at {fall[0]} s leaves no 0.5 s of the run after it"
    stopped = run(stop_after_fall=0.5)
    assert stopped.first_fall() == fall
    n = len(stopped.time)
    fall_step = int(round(fall[0] / full.step_size))
    assert n == fall_step + 1 + int(round(0.5 / full.step_size))
    keep = [k for k in range(len(OUTPUT_NAMES)) if k not in CLOCKS]
    assert np.array_equal(stopped.outputs[:, keep], full.outputs[:n, keep])
    assert np.array_equal(stopped.inputs, full.inputs[:n])
    for name, column in stopped.plant_columns.items():
        assert np.array_equal(column, full.plant_columns[name][:n]), name


def test_a_run_that_stands_is_whole(archive):
    result = cosim.run_cosim("a1", "mujoco", 3.0, archive=archive, stop_after_fall=0.5)
    assert result.first_fall() is None
    assert len(result.time) == int(round(3.0 / result.step_size))
