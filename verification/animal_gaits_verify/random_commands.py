"""Random velocity commands: a seeded piecewise-linear command profile for a whole run.

Until walking starts the command is zero. From then on a new target (vx, vy, wz), each component
uniform in its [min, max] (the perturbation's vx, vy, wz where given, else the FMU's declared
range of cmd.vx, cmd.vy, cmd.wz), is chosen every U(interval) s
(the first at the start of walking); the command ramps linearly from the previous target to the
new one over `ramp` s and is then held. Knots are in run time (s from the start of the run).
"""

from __future__ import annotations

import numpy as np

from .perturbations import RandomCommands
from .seeding import generator

COMMAND_NAMES = ("cmd.vx", "cmd.vy", "cmd.wz")


def command_ranges(archive) -> np.ndarray:
    """(3, 2) [min, max] of cmd.vx (m/s), cmd.vy (m/s), cmd.wz (rad/s) from the FMU's model description."""
    return np.array([[float(archive.variables[n].min), float(archive.variables[n].max)] for n in COMMAND_NAMES])


def target_ranges(spec: RandomCommands, declared: np.ndarray) -> np.ndarray:
    """(3, 2) [min, max] of the targets: the spec's vx, vy, wz where given, else `declared` (the
    FMU's); raises ValueError for a range outside the declared one (the FMU would clamp it)."""
    out = np.array(declared, dtype=float)
    for k, name in enumerate(COMMAND_NAMES):
        given = getattr(spec, name.removeprefix("cmd."))
        if given is None:
            continue
        if not (declared[k][0] <= given[0] and given[1] <= declared[k][1]):
            raise ValueError(f"random_commands.{name.removeprefix('cmd.')} = {list(given)} is outside the FMU's "
                             f"declared {name} range [{declared[k][0]:g}, {declared[k][1]:g}]")
        out[k] = given
    return out


def random_command_knots(spec: RandomCommands, ranges: np.ndarray, walking_start: float, duration: float,
                         seed: int) -> np.ndarray:
    """(K, 4) rows [t, vx, vy, wz] in run time, strictly increasing t, covering [0, duration]."""
    rng = generator(seed, "random_commands")
    lo, hi = np.asarray(ranges, dtype=float).T
    knots = [[0.0, 0.0, 0.0, 0.0]]
    previous = np.zeros(3)
    t = walking_start
    while t < duration:
        target = rng.uniform(lo, hi)
        if t > knots[-1][0]:
            knots.append([t, *previous])
        knots.append([t + spec.ramp, *target])
        previous = target
        t += rng.uniform(*spec.interval)
    return np.array(knots)
