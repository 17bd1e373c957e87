"""The plant interface: what a simulated robot measures (Sensors) and what it offers (Plant). The
simulators (mujoco.py, drake.py) implement it; the package (__init__.py) chooses one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


# The fields of Sensors and their sizes, in the order of Sensors.vector() (the order of the FMU's
# measured inputs after the three command components).
SENSOR_FIELDS = (("base_p", 3), ("base_quat", 4), ("base_v", 3), ("base_w", 3), ("q", 12), ("qd", 12))
SENSOR_SIZE = sum(n for _, n in SENSOR_FIELDS)


def sensor_slice(name: str) -> slice:
    """Where field `name` sits in a Sensors.vector()."""
    k = 0
    for field, n in SENSOR_FIELDS:
        if field == name:
            return slice(k, k + n)
        k += n
    raise KeyError(f"Sensors has no field {name!r}")


@dataclass
class Sensors:
    base_p: np.ndarray      # (3,) m, world
    base_quat: np.ndarray   # (4,) w, x, y, z, base -> world
    base_v: np.ndarray      # (3,) m/s, world
    base_w: np.ndarray      # (3,) rad/s, body
    q: np.ndarray           # (12,) rad
    qd: np.ndarray          # (12,) rad/s

    @classmethod
    def from_vector(cls, v: np.ndarray) -> "Sensors":
        """The fields as views of one (SENSOR_SIZE,) vector in SENSOR_FIELDS order (no copies: the
        caller hands over the vector)."""
        fields, k = {}, 0
        for name, n in SENSOR_FIELDS:
            fields[name] = v[k:k + n]
            k += n
        return cls(**fields)

    def vector(self) -> np.ndarray:
        """All fields in one (SENSOR_SIZE,) vector, SENSOR_FIELDS order."""
        return np.concatenate([getattr(self, name) for name, _ in SENSOR_FIELDS])


class Plant(Protocol):
    name: str               # simulator, e.g. "mujoco"
    robot: str
    dt: float
    time: float
    nominal_base_height: float  # the robot TOML's stand.base_height

    def reset(self) -> None: ...
    def sensors(self) -> Sensors: ...
    def sensor_vector(self) -> np.ndarray: ...  # (SENSOR_SIZE,) the sensors, a fresh array each call
    def apply_torques(self, tau: np.ndarray) -> None: ...
    def step(self) -> None: ...
    def record(self) -> dict[str, float]: ...
    # record() as one array in the order of record_names (what the co-simulation loop stores),
    # written into `out` when given (no allocation per step) and returned.
    record_names: tuple[str, ...]
    def record_values(self, out: np.ndarray | None = None) -> np.ndarray: ...
    def set_external_force(self, force_world: np.ndarray) -> None: ...  # N, world, on the trunk COM

    # Also present on every plant: effort_limits (12,) N.m in FR, FL, RR, RL x hip, thigh, calf
    # order, and record() columns plant.tilt, plant.load_ratio, plant.non_foot_force (floor normal
    # force on every robot geometry that is not a foot, summed, N) and,
    # per leg, plant.foot_{x,y,z}.<LEG> (m; z = lowest point of the foot sphere) and
    # plant.foot_fz.<LEG> (floor normal force, N), and plant.push_f{x,y,z} (the external force on the
    # trunk, N, world frame). "Floor" is every terrain geometry; foot_heights() (4,) is each foot's
    # clearance above the local ground (m), and `terrain` (terrain.Terrain) the ground built.
