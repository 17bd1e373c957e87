"""The robot's footfalls for gait_stats.py: from a co-simulation (the planned stance the FMU outputs,
and the plant's loaded feet) and from an open-loop `gaits plan` CSV.

A co-simulation is taken at tracking.TRACKING_RATE_HZ (60 Hz block means, as metrics.gait_bands
does: gait_classify's chatter filter counts 60 Hz frames; a foot is down in a block if it is down in
most of it), from the start of walking to the end of the run or the first sample of the fall rule.
Per block: the trunk's horizontal speed in its heading frame (|(vx, vy)|, the speed the robot had),
its displacement across the heading (metrics.lateral_displacement of vy, for the sway) and, for the
plant, each foot's vertical force (block means, so the impulse sums are those of the 480 Hz steps).
The loaded feet are metrics.plant_contacts: more than PLANT_CONTACT_FRACTION of the weight, the
weight being the URDF's total mass times gait_stats.GRAVITY (a payload perturbation is not in it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import gait_classify, metrics, paths, tracking
from .conventions import LEGS
from .cosim_result import CosimResult
from .gait_stats import GRAVITY, Footfalls
from .urdf import read_urdf

PLANNED = "planned"
PLANT = "plant"


def robot_weight(robot: str) -> float:
    """m g (N): the URDF's total mass times gait_stats.GRAVITY."""
    return read_urdf(paths.robot_urdf(robot)).total_mass * GRAVITY


def walking_window(result: CosimResult) -> np.ndarray:
    """(N,) bool: from the start of walking to the end, or to the first sample of the fall rule."""
    window = result.time >= result.walking_start
    fell = np.flatnonzero(result.fallen())
    if len(fell):
        window &= result.time < result.time[fell[0]]
    return window


def cosim_footfalls(result: CosimResult, which: str, weight: float | None = None) -> Footfalls:
    """The footfalls of one run: `which` PLANNED (the FMU's contact outputs) or PLANT (loaded feet,
    with their vertical forces)."""
    if which not in (PLANNED, PLANT):
        raise ValueError(f"which = {which!r}: {PLANNED} or {PLANT}")
    w = walking_window(result)
    if not np.any(w):
        raise ValueError(f"{result.robot} on {result.plant}: no walking samples")
    weight = robot_weight(result.robot) if weight is None else weight
    down = metrics.planned_contacts(result) if which == PLANNED else metrics.plant_contacts(result, weight)
    vx, vy, _ = result.base_frame_velocity()
    lateral = metrics.lateral_displacement(vy, result.step_size)

    def at_60hz(x):
        return tracking.decimate(result.time[w], x[w], result.step_size)

    t, contacts = at_60hz(down.astype(float))
    _, speed = at_60hz(np.hypot(vx, vy))
    _, lateral60 = at_60hz(lateral)
    forces = None
    if which == PLANT:
        _, fz = at_60hz(metrics.foot_forces(result))
        forces = {leg: fz[:, i] for i, leg in enumerate(LEGS)}
    return Footfalls(time=t, contacts={leg: contacts[:, i] > 0.5 for i, leg in enumerate(LEGS)}, speed=speed,
                     lateral=lateral60, vertical_force=forces, segment=f"{result.robot}/{result.plant}/{which}")


def plan_footfalls(plan_csv: str | Path) -> Footfalls:
    """The footfalls of a `gaits plan` CSV (60 Hz): its contact columns, the planned speed |(vx, vy)|
    and the planned sideways displacement (the integral of vy); no forces."""
    d = gait_classify.read_plan_csv(plan_csv)
    t = d["t"]
    step = float(t[1] - t[0])
    return Footfalls(time=t, contacts={leg: d[f"contact_{leg}"] > 0.5 for leg in LEGS},
                     speed=np.hypot(d["vx"], d["vy"]), lateral=metrics.lateral_displacement(d["vy"], step),
                     segment=str(plan_csv))
