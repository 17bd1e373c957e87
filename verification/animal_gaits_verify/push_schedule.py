"""Pushes in run time: which external force acts on the trunk at each plant step.

A push (perturbations.Push) starts `start` s after walking starts and lasts `duration` s, rounded to
whole plant steps (at least one); its constant force is impulse / (steps * dt), so the impulse given
is exactly the one asked for. Its direction is fixed when it starts: `direction` degrees from the
trunk's heading (its yaw at that step, from the true base.quat), counter-clockwise, horizontal,
world frame. Pushes that overlap add up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .conventions import yaw_roll_pitch_wxyz
from .perturbations import Push


@dataclass(frozen=True)
class ScheduledPush:
    first_step: int     # plant step at which the force starts
    steps: int          # number of plant steps it acts
    force: float        # N, magnitude
    direction: float    # rad, from the heading at first_step


def schedule(push: Push, walking_start: float, dt: float) -> ScheduledPush:
    steps = max(1, int(round(push.duration / dt)))
    return ScheduledPush(first_step=int(round((walking_start + push.start) / dt)), steps=steps,
                         force=push.impulse / (steps * dt), direction=math.radians(push.direction))


class PushSchedule:
    """The external force (N, world frame) on the trunk COM per plant step."""

    def __init__(self, pushes: tuple[Push, ...], walking_start: float, dt: float):
        self.pushes = [schedule(p, walking_start, dt) for p in pushes]
        self._world_directions: dict[int, np.ndarray] = {}

    def force_at(self, step: int, base_quat: np.ndarray) -> np.ndarray:
        """The force over plant step `step` (t = step dt); `base_quat` (w, x, y, z, trunk -> world)
        is the trunk's true attitude now, used to fix a push's direction at its first step."""
        force = np.zeros(3)
        for k, push in enumerate(self.pushes):
            if not (push.first_step <= step < push.first_step + push.steps):
                continue
            if k not in self._world_directions:
                yaw = float(yaw_roll_pitch_wxyz(*base_quat)[0])
                angle = yaw + push.direction
                self._world_directions[k] = np.array([math.cos(angle), math.sin(angle), 0.0])
            force += push.force * self._world_directions[k]
        return force
