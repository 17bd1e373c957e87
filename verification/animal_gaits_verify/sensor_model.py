"""What the FMU measures, made from what the plant measures: noise, bias and latency.

The co-simulation loop passes every plant reading (plants.Sensors, the true state in the FMU's
conventions) through one SensorModel and gives the FMU its output; the CSV's FMU-input columns are
then what the FMU saw, the plant.* columns the truth.

At plant step n the FMU sees noisy(true[n - k]): the reading of k = latency steps ago (the first k
steps see the initial reading), then white Gaussian noise drawn for step n plus constant biases:

- base.w (rad/s, trunk frame) + gyro_bias + N(0, gyro_sigma) per axis;
- base.quat ⊗ exp(delta), delta = attitude_bias + N(0, attitude_sigma) per axis (rad, trunk frame);
- base.v (m/s, world frame) + velocity_bias + N(0, velocity_sigma) per axis;
- q (rad) + encoder_bias + N(0, encoder_sigma), qd (rad/s) + N(0, joint_velocity_sigma) per joint;
- base.p is passed through unchanged.

The noise comes from a numpy Generator seeded by the run's seed (seeding.generator), drawn in a
fixed order every step whatever the sigmas, so the same seed gives the same noise sequence.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace

import numpy as np

from .conventions import quaternion_multiply
from .perturbations import Latency, SensorNoise
from .plants.plant import Sensors
from .seeding import generator

# Draws per step: gyro 3, attitude 3, velocity 3, encoders 12, joint velocities 12.
_DRAWS = (3, 3, 3, 12, 12)


def rotation_vector_to_quaternion(rotvec: np.ndarray) -> np.ndarray:
    """exp of a rotation vector (rad) as a (w, x, y, z) quaternion."""
    angle = float(np.linalg.norm(rotvec))
    if angle == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * rotvec / angle])


class SensorModel:
    """Noise, bias and latency between the plant and the FMU (see the module doc)."""

    def __init__(self, noise: SensorNoise | None = None, latency: Latency | None = None, seed: int = 0):
        self.noise = noise or SensorNoise()
        self.latency_steps = latency.steps if latency else 0
        self._rng = generator(seed, "sensor_noise")
        self._history: deque[Sensors] = deque()

    @property
    def is_noiseless(self) -> bool:
        return self.noise == SensorNoise()

    def initial(self, true: Sensors) -> Sensors:
        """The reading given at fmi2ExitInitializationMode: the initial state with the biases, no
        white noise and no delay (it draws nothing, so the per-step noise sequence starts at step 0)."""
        if self.is_noiseless:
            return true
        return self._biased(true, [np.zeros(n) for n in _DRAWS])

    def observe(self, true: Sensors) -> Sensors:
        """The reading the FMU gets at this plant step, given the plant's true reading now; call once
        per step."""
        if not self._history:
            self._history.extend([true] * self.latency_steps)
        self._history.append(true)
        delayed = self._history.popleft()
        if self.is_noiseless:
            return delayed
        return self._biased(delayed, [self._rng.standard_normal(n) for n in _DRAWS])

    def _biased(self, s: Sensors, z: list[np.ndarray]) -> Sensors:
        """`s` with the biases and sigma-scaled unit normal draws `z` applied."""
        n = self.noise
        gyro, attitude, velocity, encoder, joint_velocity = z
        delta = n.attitude_bias + n.attitude_sigma * attitude
        quat = quaternion_multiply(s.base_quat, rotation_vector_to_quaternion(delta))
        return replace(
            s,
            base_quat=quat / np.linalg.norm(quat),
            base_w=s.base_w + n.gyro_bias + n.gyro_sigma * gyro,
            base_v=s.base_v + n.velocity_bias + n.velocity_sigma * velocity,
            q=s.q + n.encoder_bias + n.encoder_sigma * encoder,
            qd=s.qd + n.joint_velocity_sigma * joint_velocity,
        )
