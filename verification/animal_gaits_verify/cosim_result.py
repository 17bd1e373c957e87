"""The record of one co-simulation run (CosimResult: time, FMU inputs and outputs, plant state),
its standing and fall rules and the figures of summary.json; the run loop is cosim.py's, the live
viewer's is viewer.py's, and both build one of these.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import tracking
from .conventions import LEGS, yaw_roll_pitch_wxyz
from .fmu import INPUT_NAMES, N_TAU, OUTPUT_NAMES, FmuArchive

# Standing acceptance: after the rise the trunk holds its nominal height (the TOML's
# stand.base_height: trunk level, feet tangent to the floor, rigid contact) within 1 cm. The
# measured offset in MuJoCo is ~0.6 mm (foot penetration of the soft contact plus PD sag).
STANDING_HEIGHT_TOLERANCE = 0.01  # m
# The hold window starts this long after the rise ends (stand.rise_time), so the check sees the
# steady state, not the end of the quintic rise.
SETTLE_TIME = 0.5  # s
# A fall: the trunk tilted by more than this, or the trunk or a leg (not a foot) pressed on the
# floor with more than NON_FOOT_FORCE_LIMIT (column plant.non_foot_force). The threshold is not
# zero because MuJoCo reports the A1's calf cylinders grazing the floor just above a loaded foot
# with 0.0 N (measured: 29 to 53 such contact steps in a ramp, all below 0.05 N); a thigh or trunk
# that lands carries tens of newtons (a stumbling A1's thigh: 77 N).
FALL_TILT = 0.5  # rad (~29 degrees)
NON_FOOT_FORCE_LIMIT = 1.0  # N

# The tracking metrics skip this much gait start-up after walking starts (walking_start()).
TRACKING_SKIP = 1.0  # s

# Why a run ended standing or not (CosimResult.first_fall): the two halves of the fall rule, and
# an FMU call that failed (the run stops there).
FALL_CAUSE_TILT = "tilt"
FALL_CAUSE_NON_FOOT_CONTACT = "non_foot_contact"
FALL_CAUSE_FMU_ERROR = "fmu_error"


def walking_start(archive: FmuArchive, parameters: dict[str, float] | None = None) -> float:
    """When the FMU starts walking: stand.rise_time + locomotion.start_delay, each the run's value in
    `parameters` or else the FMU's default from its model description (one source of truth: the
    FMU's parameter table, core/src/params.rs)."""
    parameters = parameters or {}
    return sum(parameters.get(name, float(archive.variables[name].start))
               for name in ("stand.rise_time", "locomotion.start_delay"))


def falls(tilt, non_foot_force):
    """The fall rule: a trunk tilt (rad) beyond FALL_TILT or a non-foot body pressing on the floor
    with more than NON_FOOT_FORCE_LIMIT (N); element-wise on arrays."""
    return (tilt > FALL_TILT) | (non_foot_force > NON_FOOT_FORCE_LIMIT)


@dataclass
class CosimResult:
    robot: str
    plant: str
    step_size: float
    nominal_base_height: float
    rise_time: float
    walking_start: float                  # s, rise_time + the FMU's locomotion.start_delay
    time: np.ndarray                      # (N,)
    inputs: np.ndarray                    # (N, len(INPUT_NAMES))
    outputs: np.ndarray                   # (N, len(OUTPUT_NAMES))
    plant_columns: dict[str, np.ndarray] = field(default_factory=dict)
    effort_limits: np.ndarray | None = None
    gait: str = "stand"
    # The FMU's error if a step failed (the arrays then stop before that step).
    failure: str | None = None

    def column(self, name: str) -> np.ndarray:
        if name in INPUT_NAMES:
            return self.inputs[:, INPUT_NAMES.index(name)]
        if name in OUTPUT_NAMES:
            return self.outputs[:, OUTPUT_NAMES.index(name)]
        return self.plant_columns[name]

    @property
    def tau(self) -> np.ndarray:
        """The joint torques (N, 12): the first outputs."""
        return self.outputs[:, :N_TAU]

    @property
    def base_height(self) -> np.ndarray:
        return self.column("base.p[3]")

    def fallen(self) -> np.ndarray:
        """(N,) bool: the fall rule (falls()) per sample."""
        zeros = np.zeros_like(self.time)
        return falls(self.plant_columns.get("plant.tilt", zeros), self.plant_columns.get("plant.non_foot_force", zeros))

    def first_fall(self) -> tuple[float, str] | None:
        """(run time in s, cause) of the first sample that meets the fall rule (fallen(); cause
        FALL_CAUSE_TILT, or FALL_CAUSE_NON_FOOT_CONTACT when only the contact half holds), or of the
        FMU's failure (FALL_CAUSE_FMU_ERROR, at the step that failed) if that came first; None if
        the run stood to its end."""
        fallen = self.fallen()
        if np.any(fallen):
            k = int(np.argmax(fallen))
            tilt = self.plant_columns.get("plant.tilt", np.zeros_like(self.time))
            return float(self.time[k]), FALL_CAUSE_TILT if tilt[k] > FALL_TILT else FALL_CAUSE_NON_FOOT_CONTACT
        if self.failure is not None:
            return float(len(self.time) * self.step_size), FALL_CAUSE_FMU_ERROR
        return None

    def first_fault(self) -> tuple[float, int] | None:
        """(run time in s, code) of the first step whose FMU `fault` output is non-zero (the
        controller holding for a fault), or None."""
        fault = self.column("fault") if len(self.time) else np.zeros(0)
        if not np.any(fault != 0):
            return None
        k = int(np.argmax(fault != 0))
        return float(self.time[k]), int(fault[k])

    def peak_torque_ratio(self) -> float | None:
        """max over steps and joints of |tau| / the joint's effort limit (None without limits or steps)."""
        if self.effort_limits is None or not len(self.time):
            return None
        return float(np.max(np.abs(self.tau) / self.effort_limits))

    def summary(self) -> dict:
        z, t = self.base_height, self.time
        hold = t >= self.rise_time + SETTLE_TIME
        tilt = self.plant_columns.get("plant.tilt", np.zeros_like(t))
        fell = bool(np.any(self.fallen()))
        out = {
            "robot": self.robot,
            "plant": self.plant,
            "steps": int(len(t)),
            "step_size": self.step_size,
            "duration": float(len(t) * self.step_size),
            "nominal_base_height": self.nominal_base_height,
            "final_base_height": float(z[-1]),
            "max_tilt": float(np.max(tilt)),
            "fell": fell or self.failure is not None,
            "failure": self.failure,
            "hold_window": [float(self.rise_time + SETTLE_TIME), float(len(t) * self.step_size)],
            "tolerance": STANDING_HEIGHT_TOLERANCE,
        }
        out.update(self.locomotion_summary())
        if np.any(hold) and self.gait == "stand":
            err = z[hold] - self.nominal_base_height
            out.update({
                "hold_mean_error": float(np.mean(err)),
                "hold_max_abs_error": float(np.max(np.abs(err))),
                "within_tolerance": bool(np.max(np.abs(err)) <= STANDING_HEIGHT_TOLERANCE),
            })
        return out

    def tracking_window(self) -> np.ndarray:
        """Samples where locomotion has run for TRACKING_SKIP seconds."""
        return self.time >= self.walking_start + TRACKING_SKIP

    def base_frame_velocity(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(vx, vy) of the trunk in its heading frame and the yaw rate, per sample."""
        yaw, _, _ = self.yaw_roll_pitch()
        vxw, vyw = self.column("base.v[1]"), self.column("base.v[2]")
        c, s = np.cos(yaw), np.sin(yaw)
        return c * vxw + s * vyw, -s * vxw + c * vyw, self.column("base.w[3]")

    def yaw_roll_pitch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The trunk's yaw, roll and pitch (rad) per sample, from base.quat."""
        return yaw_roll_pitch_wxyz(*(self.column(f"base.quat[{k}]") for k in range(1, 5)))

    def planner_speed_rmse(self, window: np.ndarray | None = None) -> list[float]:
        """The paper's tracking metric (tracking.planner_tracking_rmse) of the robot's (vx, vy, wz),
        heading frame, against the planner's speed in force (FMU output mm.v), over `window`
        (default: the tracking window)."""
        planned = np.column_stack([self.column(f"mm.v[{k}]") for k in (1, 2, 3)])
        return tracking.planner_tracking_rmse(self.time, self.step_size, np.column_stack(self.base_frame_velocity()),
                                              planned, self.tracking_window() if window is None else window)

    def locomotion_summary(self) -> dict:
        """Velocity tracking, bands and solver figures over the tracking window."""
        w = self.tracking_window()
        if not np.any(w) or self.gait == "stand":
            return {}
        vx, vy, wz = self.base_frame_velocity()
        cmd = np.column_stack([self.column("cmd.vx"), self.column("cmd.vy"), self.column("cmd.wz")])[w]
        z = self.base_height[w]
        tilt = self.plant_columns.get("plant.tilt", np.zeros_like(self.time))[w]
        mpc_t = self.column("mpc.solve_time")[w]
        wbc_t = self.column("wbc.solve_time")[w]
        return {
            "gait": self.gait,
            "tracking_window": [float(self.time[w][0]), float(self.time[-1] + self.step_size)],
            "mean_command": [float(x) for x in cmd.mean(axis=0)],
            "mean_velocity": [float(np.mean(vx[w])), float(np.mean(vy[w])), float(np.mean(wz[w]))],
            "planner_speed_rmse_ma60": self.planner_speed_rmse(),
            "base_height_range": [float(np.min(z)), float(np.max(z))],
            "max_tilt_walking": float(np.max(tilt)),
            "fallbacks": int(self.column("fallbacks")[-1]),
            # Steps at which the FMU held for a fault (its `fault` output non-zero), and the codes.
            "fault_steps": int(np.count_nonzero(self.column("fault"))),
            "fault_codes": sorted({int(c) for c in self.column("fault") if c != 0}),
            "mpc_solve_time_p50_p99": [float(np.percentile(mpc_t, 50)), float(np.percentile(mpc_t, 99))],
            "wbc_solve_time_p50_p99": [float(np.percentile(wbc_t, 50)), float(np.percentile(wbc_t, 99))],
        }

    def write_csv(self, path: Path) -> None:
        names = ["time", *INPUT_NAMES, *OUTPUT_NAMES, *self.plant_columns]
        table = np.column_stack([self.time, self.inputs, self.outputs, *self.plant_columns.values()])
        np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.17g")

    @classmethod
    def read_run(cls, directory: str | Path) -> "CosimResult":
        """A run written by `gaits-cosim --out DIRECTORY` (cosim.csv and summary.json) read back. The
        walking start comes from summary.json's tracking window (so a stand-only run, which has
        none, is refused) and the rise time from its hold window; effort limits are not recorded."""
        import json

        directory = Path(directory)
        summary = json.loads((directory / "summary.json").read_text())
        if "tracking_window" not in summary:
            raise ValueError(f"{directory}: summary.json has no tracking window (a standing run?)")
        with (directory / "cosim.csv").open() as f:
            header = f.readline().strip().split(",")
        table = np.loadtxt(directory / "cosim.csv", delimiter=",", skiprows=1, ndmin=2)
        column = {name: k for k, name in enumerate(header)}
        plant = [name for name in header if name.startswith("plant.")]
        return cls(
            robot=summary["robot"], plant=summary["plant"], step_size=float(summary["step_size"]),
            nominal_base_height=float(summary["nominal_base_height"]),
            rise_time=float(summary["hold_window"][0]) - SETTLE_TIME,
            walking_start=float(summary["tracking_window"][0]) - TRACKING_SKIP,
            time=table[:, column["time"]],
            inputs=table[:, [column[n] for n in INPUT_NAMES]], outputs=table[:, [column[n] for n in OUTPUT_NAMES]],
            plant_columns={name: table[:, column[name]] for name in plant},
            gait=summary.get("gait", "default"), failure=summary.get("failure"))

    def plot(self, out_dir: Path) -> list[Path]:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        files = []
        fig, (ax, ax_err) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, height_ratios=[2, 1])
        nominal, tol = self.nominal_base_height, STANDING_HEIGHT_TOLERANCE
        hold_start = self.rise_time + SETTLE_TIME
        ax.axhspan(nominal - tol, nominal + tol, color="tab:green", alpha=0.15, label=f"nominal ± {tol * 100:g} cm")
        ax.axhline(nominal, color="tab:green", ls="--", lw=1, label=f"nominal {nominal:.4f} m")
        ax.plot(self.time, self.base_height, color="tab:blue", label="base.p[3] (trunk origin z)")
        ax.set(ylabel="height (m)", title=f"{self.robot} on {self.plant}: base height")
        ax.legend(loc="lower right", fontsize=8)
        error_mm = (self.base_height - nominal) * 1000
        ax_err.axhspan(-tol * 1000, tol * 1000, color="tab:green", alpha=0.15)
        ax_err.axhline(0, color="tab:green", ls="--", lw=1)
        ax_err.plot(self.time, error_mm, color="tab:blue")
        hold = self.time >= hold_start
        if np.any(hold):
            span = max(float(np.max(np.abs(error_mm[hold]))), tol * 1000) * 1.3
            ax_err.set_ylim(-span, span)
        ax_err.set(xlabel="time (s)", ylabel="height - nominal (mm)")
        for a in (ax, ax_err):
            a.axvspan(hold_start, self.time[-1], color="0.92", zorder=0)
            a.grid(alpha=0.3)
        ax_err.text(hold_start, ax_err.get_ylim()[0], " hold window", va="bottom", fontsize=8, color="0.4")
        fig.tight_layout()
        files.append(out_dir / "base_height.png")
        fig.savefig(files[-1], dpi=120)
        plt.close(fig)

        fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
        for leg_index, (ax, leg) in enumerate(zip(axes, LEGS)):
            for k, part in enumerate(("hip", "thigh", "calf")):
                j = 3 * leg_index + k
                ax.plot(self.time, self.outputs[:, j], lw=1, label=f"{leg}_{part}")
                if self.effort_limits is not None and k == 0:
                    ax.axhline(self.effort_limits[j], color="0.5", ls=":", lw=1)
                    ax.axhline(-self.effort_limits[j], color="0.5", ls=":", lw=1)
            ax.set_ylabel("tau (N.m)")
            ax.legend(loc="upper right", fontsize=7, ncol=3)
            ax.grid(alpha=0.3)
        axes[0].set_title(f"{self.robot} on {self.plant}: joint torques (dotted: effort limit)")
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        files.append(out_dir / "torques.png")
        fig.savefig(files[-1], dpi=120)
        plt.close(fig)
        return files


