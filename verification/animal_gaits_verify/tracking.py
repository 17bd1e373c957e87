"""Speed tracking, the paper's metric (Kang et al. 2021, Fig. 6), defined here once.

Fig. 6 plots the commanded forward speed, the motion-matching planner's speed and the robot's speed,
"both with a moving average of 60". *Both* has two referents in that figure, the planner's speed and
the robot's: the command is a clean ramp drawn as it is, and both measured speeds carry the gait's
oscillation within a stride (the captured dog speeds up and slows down in every stride, and so does
the robot that follows it). So both are smoothed the same way, and the metric compares the two
smoothed curves. Smoothing only the robot's would leave the planner's own within-stride oscillation
in the error and call it a tracking error of the controller.

The metric, per axis (vx, vy in the trunk's heading frame, and the yaw rate wz):

1. both speeds are averaged down to TRACKING_RATE_HZ = 60 Hz (the motion-capture frame rate, core
   gait::plan::PLAN_RATE_HZ, which the FMU does not export): means over blocks of 1/60 s, 8 steps at
   480 Hz, each block stamped with its start time. Means, not every 8th sample: the trunk velocity
   ripples at the controller's own rates (the WBC's 120 Hz, multiples of 60 Hz), and point samples
   at 60 Hz would fold that ripple onto a constant offset that no moving average removes;
2. both 60 Hz series are smoothed by a centred moving average of TRACKING_AVERAGE_SAMPLES = 60
   samples (1 s, one or two strides);
3. the RMSE of (robot - planner) over the 60 Hz samples whose time lies in the tracking window
   (cosim_result.CosimResult.tracking_window: from one second after walking starts; metrics.py also
   ends it at a fall).

summary.json (`planner_speed_rmse_ma60`), metrics.json (`velocity_rmse_vs_planner`), the report and
the tests all use planner_tracking_rmse below.
"""

from __future__ import annotations

import numpy as np

TRACKING_RATE_HZ = 60.0
TRACKING_AVERAGE_SAMPLES = 60


def centred_moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Mean of the ``window`` samples around each sample (fewer at the ends)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    lo, hi = window // 2, window - window // 2
    csum = np.concatenate([[0.0], np.cumsum(x)])
    a = np.clip(np.arange(n) - lo, 0, n)
    b = np.clip(np.arange(n) + hi, 0, n)
    return (csum[b] - csum[a]) / (b - a)


def decimate(time: np.ndarray, x: np.ndarray, step_size: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, x) averaged over blocks of 1 / TRACKING_RATE_HZ (8 steps of 1/480 s); t = block start."""
    block = max(1, int(round(1.0 / (TRACKING_RATE_HZ * step_size))))
    n = len(x) // block * block
    return time[:n:block], x[:n].reshape(n // block, block, *x.shape[1:]).mean(axis=1)


def smooth(x: np.ndarray) -> np.ndarray:
    """The TRACKING_AVERAGE_SAMPLES moving average of each column of a 60 Hz series (n, k)."""
    return np.column_stack([centred_moving_average(x[:, k], TRACKING_AVERAGE_SAMPLES) for k in range(x.shape[1])])


def window_samples(t60: np.ndarray, time: np.ndarray, window: np.ndarray) -> np.ndarray:
    """The 60 Hz samples whose block start lies within the window (a mask over `time`)."""
    inside = time[window]
    return (t60 >= inside[0]) & (t60 <= inside[-1])


def planner_tracking_rmse(time: np.ndarray, step_size: float, achieved: np.ndarray, planned: np.ndarray,
                          window: np.ndarray) -> list[float]:
    """The metric of the module docstring: per column of the (N, 3) robot and planner speeds sampled
    at `time`, over the samples of the (N,) mask `window` (which must hold one sample at least)."""
    t60, robot60 = decimate(time, achieved, step_size)
    _, planner60 = decimate(time, planned, step_size)
    w60 = window_samples(t60, time, window)
    error = smooth(robot60)[w60] - smooth(planner60)[w60]
    return [float(np.sqrt(np.mean(error[:, k] ** 2))) for k in range(error.shape[1])]
