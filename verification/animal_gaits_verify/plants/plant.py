"""The plant interface: what a simulated robot measures (Sensors) and what it offers (Plant). The
simulators (mujoco.py, drake.py) implement it; the package (__init__.py) chooses one.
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
    def set_external_force(self, force_world: np.ndarray) -> None: ...  # N, world, on the trunk COM

    # Also present on every plant: effort_limits (12,) N.m in FR, FL, RR, RL x hip, thigh, calf
    # order, and record() columns plant.tilt, plant.load_ratio, plant.non_foot_force (floor normal
    # force on every robot geometry that is not a foot, summed, N) and,
    # per leg, plant.foot_{x,y,z}.<LEG> (m; z = lowest point of the foot sphere) and
    # plant.foot_fz.<LEG> (floor normal force, N), and plant.push_f{x,y,z} (the external force on the
    # trunk, N, world frame). "Floor" is every terrain geometry; foot_heights() (4,) is each foot's
    # clearance above the local ground (m), and `terrain` (terrain.Terrain) the ground built.
