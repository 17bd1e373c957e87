"""Figures of one co-simulation run (CosimResult), the same for every plant: what `gaits-compare`
tabulates and plots.

Velocities are compared as in Kang et al. 2021, Fig. 6 (tracking.py): the trunk's velocity in its
heading frame is averaged down to 60 Hz and smoothed by a centred moving average of 60 samples (1 s);
against the motion-matching planner's speed (FMU output mm.v[1..3]), smoothed the same way, that is
the paper's metric (velocity_rmse_vs_planner); against the command (a clean profile, not smoothed)
it is velocity_rmse_vs_command. All tracking figures use the tracking window of the run
(CosimResult.tracking_window: from one second after walking starts), ended at a fall.
"""

from __future__ import annotations

import numpy as np

from . import gait_classify, tracking
from .conventions import LEGS
from .cosim_result import CosimResult

# A foot counts as touching the floor in the plant when it carries more than this fraction of the
# robot's weight: small enough to see a light touchdown (a quarter of the weight per foot is
# typical in stance), large enough to ignore the soft-contact force of a foot grazing the floor.
PLANT_CONTACT_FRACTION = 0.02
# Speed bands of the classified gait: the paper's walk [0, 0.3), pace [0.3, 0.6), trot [0.6, 0.9]
# m/s (the last band open above, for the ramp's top speed).
SPEED_BANDS = (0.0, 0.3, 0.6, 1.5)


def walk_start(result: CosimResult) -> float:
    return result.walking_start


def heading_velocity(result: CosimResult) -> np.ndarray:
    """(N, 3): vx, vy in the trunk's heading frame and the yaw rate, per sample."""
    return np.column_stack(result.base_frame_velocity())


def command(result: CosimResult) -> np.ndarray:
    return np.column_stack([result.column("cmd.vx"), result.column("cmd.vy"), result.column("cmd.wz")])


def planner_velocity(result: CosimResult) -> np.ndarray:
    """The motion-matching planner's (vx, vy, wz): FMU outputs mm.v[1..3]."""
    return np.column_stack([result.column(f"mm.v[{k}]") for k in (1, 2, 3)])


def decimate(result: CosimResult, x: np.ndarray, time: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """tracking.decimate of x, sampled at `time` (default: the run's)."""
    return tracking.decimate(result.time if time is None else time, x, result.step_size)


def smoothed_velocity(result: CosimResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, achieved at TRACKING_RATE_HZ, its TRACKING_AVERAGE_SAMPLES moving average), each
    velocity (n, 3)."""
    t, v = decimate(result, heading_velocity(result))
    return t, v, tracking.smooth(v)


def smoothed_planner_velocity(result: CosimResult) -> tuple[np.ndarray, np.ndarray]:
    """(t, the planner's speed at TRACKING_RATE_HZ, smoothed as the robot's)."""
    t, v = decimate(result, planner_velocity(result))
    return t, tracking.smooth(v)


def fall_time(result: CosimResult) -> float | None:
    """First time the fall rule (CosimResult.fallen) holds."""
    bad = np.flatnonzero(result.fallen())
    return float(result.time[bad[0]]) if len(bad) else None


def planned_contacts(result: CosimResult) -> np.ndarray:
    """(N, 4) bool: the FMU's planned stance (outputs contact[1..4])."""
    return np.column_stack([result.column(f"contact[{k}]") > 0.5 for k in (1, 2, 3, 4)])


def plant_contacts(result: CosimResult, weight: float) -> np.ndarray:
    """(N, 4) bool: the plant's feet that carry more than PLANT_CONTACT_FRACTION of the weight."""
    return foot_forces(result) > PLANT_CONTACT_FRACTION * weight


def foot_forces(result: CosimResult) -> np.ndarray:
    return np.column_stack([result.plant_columns[f"plant.foot_fz.{leg}"] for leg in LEGS])


def foot_horizontal_speed(result: CosimResult) -> np.ndarray:
    """(N, 4) m/s: horizontal speed of each foot-sphere centre (central differences)."""
    out = []
    for leg in LEGS:
        x, y = result.plant_columns[f"plant.foot_x.{leg}"], result.plant_columns[f"plant.foot_y.{leg}"]
        out.append(np.hypot(np.gradient(x, result.step_size), np.gradient(y, result.step_size)))
    return np.column_stack(out)


def commanded_path(result: CosimResult) -> np.ndarray:
    """(N, 2) world xy of the path the command describes: from the trunk's position and heading
    when walking starts, the commanded (vx, vy) integrated in the commanded heading (wz integrated)."""
    t0 = walk_start(result)
    h = result.step_size
    yaw, _, _ = result.yaw_roll_pitch()
    cmd = command(result)
    start = int(np.searchsorted(result.time, t0))
    start = min(start, len(result.time) - 1)
    heading = yaw[start] + np.concatenate([[0.0], np.cumsum(cmd[:-1, 2]) * h])
    heading -= heading[start] - yaw[start]
    vx_w = np.cos(heading) * cmd[:, 0] - np.sin(heading) * cmd[:, 1]
    vy_w = np.sin(heading) * cmd[:, 0] + np.cos(heading) * cmd[:, 1]
    walking = result.time >= t0
    xy = np.column_stack([np.cumsum(vx_w * walking) * h, np.cumsum(vy_w * walking) * h])
    xy -= xy[start]
    p0 = np.array([result.column("base.p[1]")[start], result.column("base.p[2]")[start]])
    out = xy + p0
    out[:start] = np.column_stack([result.column("base.p[1]"), result.column("base.p[2]")])[:start]
    return out


# The sway is measured about the trunk's path averaged over this long (s): one to two strides, so
# the side-to-side motion within a stride stays and a turn or a drift across the heading does not.
SWAY_AVERAGE_S = 1.0


def lateral_displacement(sideways_velocity: np.ndarray, step_size: float) -> np.ndarray:
    """Displacement across the heading (m): the integral of the heading-frame sideways velocity
    (m/s) sampled every `step_size` s."""
    return np.cumsum(sideways_velocity) * step_size


def sway_of_lateral(lateral: np.ndarray, step_size: float) -> np.ndarray:
    """Side-to-side motion (m): a displacement across the heading minus its SWAY_AVERAGE_S centred
    moving average."""
    return lateral - tracking.centred_moving_average(lateral, int(round(SWAY_AVERAGE_S / step_size)))


def sway(result: CosimResult) -> np.ndarray:
    """Side-to-side motion of the trunk (m): sway_of_lateral of its displacement across the
    heading (the integral of the heading-frame vy)."""
    _, vy, _ = result.base_frame_velocity()
    return sway_of_lateral(lateral_displacement(vy, result.step_size), result.step_size)


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


def gait_bands(result: CosimResult, contacts: np.ndarray, window: np.ndarray) -> list[dict]:
    """Classified gait (gait_classify, Hildebrand phases) per commanded-speed band. The contacts are
    first taken to tracking.TRACKING_RATE_HZ (a foot is down in a 1/60 s block if it is down in most of it): the
    classifier's chatter filter counts frames of the 60 Hz motion data."""
    tw = result.time[window]
    t, down = decimate(result, contacts[window].astype(float), tw)
    _, speed = decimate(result, np.hypot(result.column("cmd.vx"), result.column("cmd.vy"))[window], tw)
    _, planned = decimate(result, np.hypot(result.column("mm.v[1]"), result.column("mm.v[2]"))[window], tw)
    strides = gait_classify.classify_strides(t, {leg: down[:, i] > 0.5 for i, leg in enumerate(LEGS)},
                                             speed, planned)
    out = []
    for band in gait_classify.by_band(strides, list(SPEED_BANDS)):
        out.append({"band": [band.low, band.high], "strides": band.total, "majority": band.majority,
                    "counts": dict(band.counts)})
    return out


def run_metrics(result: CosimResult, weight: float) -> dict:
    """Every figure of the comparison table for one run (SI units; see the module docstring)."""
    fell_at = fall_time(result)
    out: dict = {
        "robot": result.robot, "plant": result.plant, "gait": result.gait,
        "simulated_s": float(len(result.time) * result.step_size),
        "fmu_failure": result.failure,
        "fall_time_s": fell_at,
        "survived": fell_at is None and result.failure is None,
    }
    window = result.tracking_window()
    if fell_at is not None:
        window &= result.time < fell_at
    walking = result.time >= walk_start(result)
    if not np.any(window):
        return out
    t60, _, smooth = smoothed_velocity(result)
    w60 = tracking.window_samples(t60, result.time, window)
    _, cmd60 = decimate(result, command(result))
    _, mm60 = decimate(result, planner_velocity(result))
    axes = ("vx", "vy", "wz")
    out["velocity_rmse_vs_command"] = {a: rms(smooth[w60, k] - cmd60[w60, k]) for k, a in enumerate(axes)}
    out["velocity_rmse_vs_planner"] = dict(zip(axes, result.planner_speed_rmse(window)))
    out["planner_rmse_vs_command"] = {a: rms(mm60[w60, k] - cmd60[w60, k]) for k, a in enumerate(axes)}
    ref_xy = np.column_stack([result.column("ref.p[1]"), result.column("ref.p[2]")])
    base_xy = np.column_stack([result.column("base.p[1]"), result.column("base.p[2]")])
    out["position_rmse_xy_m"] = rms(np.linalg.norm(base_xy - ref_xy, axis=1)[window])
    out["position_error_final_m"] = float(np.linalg.norm(base_xy - ref_xy, axis=1)[window][-1])
    # ref.p is re-anchored to the measured trunk by the FMU, so it stays close; the drift from the
    # path the command itself describes is the figure that shows accumulated tracking error.
    out["drift_from_commanded_path_m"] = float(np.linalg.norm(base_xy - commanded_path(result), axis=1)[window][-1])
    z = result.base_height[window]
    out["base_height_m"] = {"mean": float(np.mean(z)), "min": float(np.min(z)), "max": float(np.max(z)),
                            "nominal": result.nominal_base_height}
    _, roll, pitch = result.yaw_roll_pitch()
    out["sway_rms_m"] = rms(sway(result)[window])
    out["roll_rms_rad"] = rms(roll[window])
    out["pitch_rms_rad"] = rms(pitch[window])

    planned = planned_contacts(result)
    touching = plant_contacts(result, weight)
    speed = foot_horizontal_speed(result)
    stance = planned & touching & window[:, None]
    out["foot_slip_m_per_s"] = {"mean": float(np.mean(speed[stance])) if np.any(stance) else None,
                                "p95": float(np.percentile(speed[stance], 95)) if np.any(stance) else None}
    planned_w = planned[window]
    out["planned_stance_in_contact"] = float(np.mean(touching[window][planned_w])) if np.any(planned_w) else None
    out["planned_swing_in_contact"] = float(np.mean(touching[window][~planned_w])) if np.any(~planned_w) else None

    tau = result.tau[window]
    out["mean_abs_tau_Nm"] = float(np.mean(np.abs(tau)))
    if result.effort_limits is not None:
        out["peak_tau_over_limit"] = float(np.max(np.abs(tau) / result.effort_limits))
    forces = foot_forces(result)[window]
    out["contact_force_peak_N"] = float(np.max(forces))
    out["contact_force_peak_over_weight"] = float(np.max(forces) / weight)
    out["contact_force_p99_N"] = float(np.percentile(forces[forces > 0], 99)) if np.any(forces > 0) else 0.0
    heights = np.column_stack([result.plant_columns[f"plant.foot_z.{leg}"] for leg in LEGS])[window]
    pressed = touching[window]
    out["stance_penetration_mm"] = {"mean": float(-np.mean(heights[pressed]) * 1e3) if np.any(pressed) else None,
                                    "max": float(-np.min(heights[pressed]) * 1e3) if np.any(pressed) else None}
    gait_window = walking & (result.time < fell_at if fell_at is not None else True)
    if result.gait != "stand":
        out["gait_bands_planned"] = gait_bands(result, planned, gait_window)
        out["gait_bands_plant"] = gait_bands(result, touching, gait_window)
    return out


def engine_differences(a: CosimResult, b: CosimResult, weight: float, metrics_a: dict, metrics_b: dict) -> dict:
    """How run b differs from run a (same robot, scenario and FMU): b - a of the headline figures,
    and time-series differences over the samples both ran."""
    n = min(len(a.time), len(b.time))
    window = a.tracking_window()[:n]
    for m in (metrics_a, metrics_b):
        if m.get("fall_time_s") is not None:
            window &= a.time[:n] < m["fall_time_s"]
    out: dict = {"plants": [a.plant, b.plant]}

    def diff(key, sub=None):
        x, y = metrics_a.get(key), metrics_b.get(key)
        if sub is not None:
            x, y = (x or {}).get(sub), (y or {}).get(sub)
        return None if x is None or y is None else float(y - x)

    out["velocity_rmse_vs_command_vx"] = diff("velocity_rmse_vs_command", "vx")
    out["velocity_rmse_vs_planner_vx"] = diff("velocity_rmse_vs_planner", "vx")
    out["position_rmse_xy_m"] = diff("position_rmse_xy_m")
    out["drift_from_commanded_path_m"] = diff("drift_from_commanded_path_m")
    out["base_height_mean_m"] = diff("base_height_m", "mean")
    out["sway_rms_m"] = diff("sway_rms_m")
    out["foot_slip_mean_m_per_s"] = diff("foot_slip_m_per_s", "mean")
    out["mean_abs_tau_Nm"] = diff("mean_abs_tau_Nm")
    out["contact_force_peak_N"] = diff("contact_force_peak_N")
    out["stance_penetration_mean_mm"] = diff("stance_penetration_mm", "mean")
    if np.any(window):
        va, vb = heading_velocity(a)[:n], heading_velocity(b)[:n]
        out["rms_vx_difference_m_per_s"] = rms((vb[:, 0] - va[:, 0])[window])
        out["rms_base_height_difference_m"] = rms((b.base_height[:n] - a.base_height[:n])[window])
        out["final_position_difference_m"] = float(np.linalg.norm(
            [b.column("base.p[1]")[n - 1] - a.column("base.p[1]")[n - 1],
             b.column("base.p[2]")[n - 1] - a.column("base.p[2]")[n - 1]]))
        ca, cb = plant_contacts(a, weight)[:n], plant_contacts(b, weight)[:n]
        out["plant_contact_agreement"] = float(np.mean(ca[window] == cb[window]))
        out["rms_tau_difference_Nm"] = rms((b.tau[:n] - a.tau[:n])[window])
    return out
