"""Simulated robots ("plants") that the FMU controls in `gaits-cosim`.

A plant is small on purpose, so that another simulator (Drake) can implement it too:

    plant = make_plant("mujoco", "aliengo", dt=1/480)
    plant.reset()                       # crouched, feet just touching the floor, at rest
    sensors = plant.sensors()           # the FMU's inputs, in the FMU's conventions
    plant.apply_torques(tau)            # 12 joint torques, FR, FL, RR, RL x hip, thigh, calf
    plant.step()                        # advance by dt
    plant.record()                      # extra plant-side columns for the CSV ({name: float})
    plant.set_external_force(f_world)   # N on the trunk at its COM, world frame, until changed

`make_plant(kind, robot, dt, setup)` takes a PlantSetup (plants/setup.py: friction, trunk mass and
inertia, payloads, motor strength, terrain, built from perturbations.Perturbations); without one
the plant is the nominal robot on the flat floor z = 0.

Plants: "mujoco" (plants/mujoco.py, soft convex contact) and "drake" (plants/drake.py, discrete
MultibodyPlant with SAP and compliant point contact).

`Sensors` is what the FMU measures, converted by the plant explicitly, joint by joint by NAME:
base_p (trunk origin, world), base_quat (w, x, y, z; base -> world), base_v (trunk-origin
linear velocity, WORLD frame), base_w (angular velocity, BODY frame, as a gyro), q and qd.
"""

from __future__ import annotations

from .plant import Plant, Sensors
from .setup import PlantSetup

__all__ = ["PLANTS", "Plant", "PlantSetup", "Sensors", "UnknownPlantError", "make_plant"]

PLANTS = ("mujoco", "drake")


class UnknownPlantError(ValueError):
    pass


def make_plant(kind: str, robot: str, dt: float, setup: PlantSetup | None = None) -> Plant:
    """A plant of the given simulator for a robot of robots/ (by name), built as `setup` says
    (default: the nominal robot on a flat floor)."""
    if kind == "mujoco":
        from .mujoco import MujocoPlant

        return MujocoPlant(robot, dt, setup)
    if kind == "drake":
        from .drake import DrakePlant

        return DrakePlant(robot, dt, setup)
    raise UnknownPlantError(f"unknown plant {kind!r} (available: {', '.join(PLANTS)})")
