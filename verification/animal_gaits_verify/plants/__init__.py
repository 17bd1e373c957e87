"""Simulated robots ("plants") that the FMU controls in `gaits-cosim`.

A plant is small on purpose, so that another simulator (Drake) can implement it too:

    plant = make_plant("mujoco", "aliengo", dt=1/480)
    plant.reset()                       # crouched, feet just touching the floor, at rest
    sensors = plant.sensors()           # the FMU's inputs, in the FMU's conventions
    plant.apply_torques(tau)            # 12 joint torques, FR, FL, RR, RL x hip, thigh, calf
    plant.step()                        # advance by dt
    plant.record()                      # extra plant-side columns for the CSV ({name: float})

Plants: "mujoco" (plants/mujoco.py, soft convex contact) and "drake" (plants/drake.py, discrete
MultibodyPlant with SAP and compliant point contact).

`Sensors` is what the FMU measures, converted by the plant explicitly, joint by joint by NAME:
base_p (trunk origin, world), base_quat (w, x, y, z; base -> world), base_v (trunk-origin
linear velocity, WORLD frame), base_w (angular velocity, BODY frame, as a gyro), q and qd.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass
class Sensors:
    base_p: np.ndarray      # (3,) m, world
    base_quat: np.ndarray   # (4,) w, x, y, z, base -> world
    base_v: np.ndarray      # (3,) m/s, world
    base_w: np.ndarray      # (3,) rad/s, body
    q: np.ndarray           # (12,) rad
    qd: np.ndarray          # (12,) rad/s


class Plant(Protocol):
    name: str               # simulator, e.g. "mujoco"
    robot: str
    dt: float
    time: float
    nominal_base_height: float  # the robot TOML's stand.base_height

    def reset(self) -> None: ...
    def sensors(self) -> Sensors: ...
    def apply_torques(self, tau: np.ndarray) -> None: ...
    def step(self) -> None: ...
    def record(self) -> dict[str, float]: ...

    # Also present on every plant: effort_limits (12,) N.m in FR, FL, RR, RL x hip, thigh, calf
    # order, and record() columns plant.tilt, plant.load_ratio, plant.non_foot_force (floor normal
    # force on every robot geometry that is not a foot, summed, N) and,
    # per leg, plant.foot_{x,y,z}.<LEG> (m; z = lowest point of the foot sphere) and
    # plant.foot_fz.<LEG> (floor normal force, N).


PLANTS = ("mujoco", "drake")


class UnknownPlantError(ValueError):
    pass


def make_plant(kind: str, robot: str, dt: float) -> Plant:
    """A plant of the given simulator for a robot of robots/ (by name)."""
    if kind == "mujoco":
        from .mujoco import MujocoPlant

        return MujocoPlant(robot, dt)
    if kind == "drake":
        from .drake import DrakePlant

        return DrakePlant(robot, dt)
    raise UnknownPlantError(f"unknown plant {kind!r} (available: {', '.join(PLANTS)})")
