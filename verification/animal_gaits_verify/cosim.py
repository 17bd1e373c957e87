"""`gaits-cosim`: run the Animal Gaits FMU against a simulated robot and write what happened.

    gaits-cosim --robot aliengo --plant mujoco --duration 5 --command stand --out out/run1

Each communication step of h = the FMU's DefaultExperiment stepSize (1/480 s):

    sensors(t) -> fmi2SetReal(inputs) -> fmi2DoStep(t, h) -> fmi2GetReal(tau)
               -> plant.apply_torques(tau) -> plant.step()  (t -> t + h)

so the torques computed from the state at t act over [t, t + h]. Times are t = n h (multiplied,
never accumulated). The robot starts crouched (the TOML's crouch_joint_angles, feet just touching
the floor) and at rest.

Output folder: cosim.csv (one row per step: time, every FMU input, every FMU output, plant state),
base_height.png, torques.png and summary.json (also printed).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import paths
from .fmu import INPUT_NAMES, OUTPUT_NAMES, Command, FmuArchive, FmuError, MissingFmuError, input_vector
from .plants import PLANTS, UnknownPlantError, make_plant

# Acceptance of issue #3: after the rise the trunk holds its nominal height (the TOML's
# stand.base_height: trunk level, feet tangent to the floor, rigid contact) within 1 cm. The
# measured offset in MuJoCo is ~0.6 mm (foot penetration of the soft contact plus PD sag).
STANDING_HEIGHT_TOLERANCE = 0.01  # m
# The hold window starts this long after the rise ends (stand.rise_time), so the check sees the
# steady state, not the end of the quintic rise.
SETTLE_TIME = 0.5  # s
# A fall: the trunk tilted by more than this, or the trunk or a leg (not a foot) touched the floor.
FALL_TILT = 0.5  # rad (~29 degrees)

DEFAULT_DURATION = 5.0


class CosimError(Exception):
    """A user-facing error: printed as one line, exit status 2."""


@dataclass
class CosimResult:
    robot: str
    plant: str
    step_size: float
    nominal_base_height: float
    rise_time: float
    time: np.ndarray                      # (N,)
    inputs: np.ndarray                    # (N, len(INPUT_NAMES))
    outputs: np.ndarray                   # (N, len(OUTPUT_NAMES))
    plant_columns: dict[str, np.ndarray] = field(default_factory=dict)
    effort_limits: np.ndarray | None = None

    def column(self, name: str) -> np.ndarray:
        if name in INPUT_NAMES:
            return self.inputs[:, INPUT_NAMES.index(name)]
        if name in OUTPUT_NAMES:
            return self.outputs[:, OUTPUT_NAMES.index(name)]
        return self.plant_columns[name]

    @property
    def base_height(self) -> np.ndarray:
        return self.column("base.p[3]")

    def summary(self) -> dict:
        z, t = self.base_height, self.time
        hold = t >= self.rise_time + SETTLE_TIME
        tilt = self.plant_columns.get("plant.tilt", np.zeros_like(t))
        contact = self.plant_columns.get("plant.trunk_or_leg_contact", np.zeros_like(t))
        fell = bool(np.max(tilt) > FALL_TILT or np.any(contact > 0))
        out = {
            "robot": self.robot,
            "plant": self.plant,
            "steps": int(len(t)),
            "step_size": self.step_size,
            "duration": float(len(t) * self.step_size),
            "nominal_base_height": self.nominal_base_height,
            "final_base_height": float(z[-1]),
            "max_tilt": float(np.max(tilt)),
            "fell": fell,
            "hold_window": [float(self.rise_time + SETTLE_TIME), float(len(t) * self.step_size)],
            "tolerance": STANDING_HEIGHT_TOLERANCE,
        }
        if np.any(hold):
            err = z[hold] - self.nominal_base_height
            out.update({
                "hold_mean_error": float(np.mean(err)),
                "hold_max_abs_error": float(np.max(np.abs(err))),
                "within_tolerance": bool(np.max(np.abs(err)) <= STANDING_HEIGHT_TOLERANCE),
            })
        return out

    def write_csv(self, path: Path) -> None:
        names = ["time", *INPUT_NAMES, *OUTPUT_NAMES, *self.plant_columns]
        table = np.column_stack([self.time, self.inputs, self.outputs, *self.plant_columns.values()])
        np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.17g")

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
        for leg_index, (ax, leg) in enumerate(zip(axes, ("FR", "FL", "RR", "RL"))):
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


def parse_command(text: str, archive: FmuArchive | None = None) -> Command:
    """`stand` (zero velocity) or `VX,VY,WZ` in m/s, m/s, rad/s (checked against the FMU's ranges)."""
    if text.strip().lower() == "stand":
        return Command()
    parts = text.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        vx, vy, wz = (float(p) for p in parts)
    except ValueError:
        raise CosimError(f"bad --command {text!r}: expected 'stand' or VX,VY,WZ (e.g. 0.3,0,0)") from None
    command = Command(vx, vy, wz)
    if archive is not None:
        for name, value in (("cmd.vx", vx), ("cmd.vy", vy), ("cmd.wz", wz)):
            v = archive.variables[name]
            lo, hi = float(v.min), float(v.max)
            if not (np.isfinite(value) and lo <= value <= hi):
                raise CosimError(f"bad --command {text!r}: {name} = {value} is outside [{lo}, {hi}] {v.unit}")
    return command


def parse_parameters(items: list[str], archive: FmuArchive) -> dict[str, float]:
    """NAME=VALUE pairs for Real parameters of the FMU (e.g. stand.kp=100), range-checked."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        v = archive.variables.get(name)
        if not sep or v is None or v.causality != "parameter" or v.type != "Real":
            real = sorted(n for n, x in archive.variables.items() if x.causality == "parameter" and x.type == "Real")
            raise CosimError(f"bad --param {item!r}: expected NAME=VALUE with NAME one of {', '.join(real)}")
        try:
            x = float(value)
        except ValueError:
            raise CosimError(f"bad --param {item!r}: {value!r} is not a number") from None
        if not (np.isfinite(x) and float(v.min) <= x <= float(v.max)):
            raise CosimError(f"bad --param {item!r}: outside [{v.min}, {v.max}] {v.unit}")
        out[name] = x
    return out


def check_robot(robot: str) -> str:
    try:
        paths.robot_urdf(robot)
    except paths.MissingRobotError:
        available = sorted(p.stem for p in paths.robots_dir().glob("*.urdf"))
        raise CosimError(f"unknown robot {robot!r} (available: {', '.join(available)})") from None
    return paths.robot_name(robot)


def run_cosim(robot: str, plant: str = "mujoco", duration: float = DEFAULT_DURATION,
              command: Command = Command(), parameters: dict[str, float] | None = None,
              fmu: str | Path | None = None, archive: FmuArchive | None = None,
              progress: bool = False) -> CosimResult:
    """One closed-loop run; raises CosimError, MissingFmuError or FmuError."""
    robot = check_robot(robot)
    if not (duration > 0 and np.isfinite(duration)):
        raise CosimError(f"bad --duration {duration}: must be a positive number of seconds")
    own_archive = archive is None
    archive = archive or FmuArchive(fmu)
    try:
        h = archive.step_size
        try:
            sim = make_plant(plant, robot, h)
        except UnknownPlantError as err:
            raise CosimError(str(err)) from None
        parameters = dict(parameters or {})
        rise_time = parameters.get("stand.rise_time", float(archive.variables["stand.rise_time"].start))
        n_steps = int(round(duration / h))
        times = np.arange(n_steps) * h
        inputs = np.empty((n_steps, len(INPUT_NAMES)))
        outputs = np.empty((n_steps, len(OUTPUT_NAMES)))
        columns: dict[str, list[float]] = {}
        controller = archive.controller(robot, parameters, instance_name=f"cosim_{robot}")
        try:
            sensors = sim.sensors()
            controller.initialize(sensors, command, start_time=0.0, stop_time=n_steps * h)
            from tqdm import tqdm

            for n in tqdm(range(n_steps), desc=f"{robot}/{plant}", unit="step", disable=not progress,
                          mininterval=0.5, leave=False):
                t = times[n]
                sensors = sim.sensors()
                inputs[n] = input_vector(command, sensors)
                for key, value in sim.record().items():
                    columns.setdefault(key, []).append(value)
                tau = controller.step(t, h, sensors, command)
                outputs[n] = tau
                sim.apply_torques(tau)
                sim.step()
        finally:
            controller.close()
        efforts = getattr(sim, "model", None)
        return CosimResult(
            robot=robot, plant=plant, step_size=h, nominal_base_height=sim.nominal_base_height,
            rise_time=rise_time, time=times, inputs=inputs, outputs=outputs,
            plant_columns={k: np.asarray(v, dtype=float) for k, v in columns.items()},
            effort_limits=efforts.actuator_ctrlrange[:, 1].copy() if efforts is not None else None,
        )
    finally:
        if own_archive:
            archive.close()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gaits-cosim",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Co-simulate the Animal Gaits FMU (target/fmu/AnimalGaits.fmu, built by `make fmu`)\n"
                    "with a simulated robot. The robot starts crouched with its feet on the floor and the\n"
                    "FMU stands it up. Writes cosim.csv (time, FMU inputs, FMU outputs, plant state),\n"
                    "base_height.png, torques.png and summary.json to --out. Exit status: 0 done,\n"
                    "1 the FMU failed, 2 bad arguments or missing files.",
        epilog="example:\n  gaits-cosim --robot aliengo --plant mujoco --duration 5 --command stand --out out/run1",
    )
    parser.add_argument("--robot", default="a1", help="robot of robots/: a1, aliengo or laikago (default a1)")
    parser.add_argument("--plant", default="mujoco", help=f"simulator: {', '.join(PLANTS)} (default mujoco)")
    parser.add_argument("--duration", type=float, default=DEFAULT_DURATION,
                        help=f"simulated time in seconds (default {DEFAULT_DURATION:g})")
    parser.add_argument("--command", default="stand",
                        help="'stand' (zero velocity), or VX,VY,WZ in m/s, m/s, rad/s, base frame (default stand)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="set a Real FMU parameter, e.g. stand.kp=100 (repeatable)")
    parser.add_argument("--out", default=None,
                        help="output folder (default out/cosim/<robot>-<plant> in the repository)")
    parser.add_argument("--fmu", default=None,
                        help="the FMU file (default $ANIMAL_GAITS_FMU or target/fmu/AnimalGaits.fmu)")
    parser.add_argument("--no-plots", action="store_true", help="write the CSV and summary only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        robot = check_robot(args.robot)
        if args.plant not in PLANTS:
            raise CosimError(f"unknown plant {args.plant!r} (available: {', '.join(PLANTS)})")
        parse_command(args.command)  # syntax, before the FMU is opened
        archive = FmuArchive(args.fmu)
        try:
            command = parse_command(args.command, archive)
            parameters = parse_parameters(args.param, archive)
            result = run_cosim(robot, args.plant, args.duration, command, parameters, archive=archive,
                               progress=not args.quiet)
        finally:
            archive.close()
    except (CosimError, MissingFmuError) as err:
        print(f"gaits-cosim: error: {err}", file=sys.stderr)
        return 2
    except FmuError as err:
        print(f"gaits-cosim: the FMU failed: {err}", file=sys.stderr)
        return 1

    out_dir = Path(args.out) if args.out else paths.REPO_ROOT / "out" / "cosim" / f"{robot}-{args.plant}"
    out_dir.mkdir(parents=True, exist_ok=True)
    result.write_csv(out_dir / "cosim.csv")
    files = [out_dir / "cosim.csv"]
    if not args.no_plots:
        files += result.plot(out_dir)
    summary = result.summary()
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    files.append(out_dir / "summary.json")
    print(json.dumps(summary, indent=2))
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
