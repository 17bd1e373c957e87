"""`gaits-cosim`: run the Animal Gaits FMU against a simulated robot and write what happened.

    gaits-cosim --robot aliengo --plant mujoco --duration 5 --command stand --out out/run1
    gaits-cosim --robot aliengo --plant drake --scenario ramp --out out/ramp-drake

Each communication step of h = the FMU's DefaultExperiment stepSize (1/480 s):

    sensors(t) -> fmi2SetReal(inputs) -> fmi2DoStep(t, h) -> fmi2GetReal(tau)
               -> plant.apply_torques(tau) -> plant.step()  (t -> t + h)

so the torques computed from the state at t act over [t, t + h]. Times are t = n h (multiplied,
never accumulated). The robot starts crouched (the TOML's crouch_joint_angles, feet just touching
the floor) and at rest.

Perturbations (perturbations.py; `[[perturbation]]` tables of the scenario, and of each
`--perturbation FILE.toml`) are applied without telling the FMU: the plant is built with them
(plants/setup.py), pushes act as an external force on the trunk (push_schedule.py), the FMU's
sensor inputs go through a sensor model (sensor_model.py), random commands replace the command
profile (random_commands.py) and `data` sets the mocap String parameters. `--seed N` seeds the
random ones. The CSV's FMU-input columns are what the FMU saw; the plant.* columns the plant's truth
(plant.push_f{x,y,z}: the external force, N, world frame).

Output folder: cosim.csv (one row per step: time, every FMU input, every FMU output, plant state),
base_height.png, torques.png and summary.json (also printed).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import paths, viewer
from .cosim_result import CosimResult, falls, walking_start
from .fmu import INPUT_NAMES, N_TAU, OUTPUT_NAMES, Command, FmuArchive, FmuError, MissingFmuError
from .fmu_choices import alternatives, check_choice, repository_choices
from .perturbations import MotionData, PerturbationError, Perturbations, load_perturbation_file
from .plants import PLANTS, PlantSetup, UnknownPlantError, make_plant
from .plants.plant import Sensors, sensor_slice
from .push_schedule import PushSchedule
from .random_commands import command_ranges, random_command_knots, target_ranges
from .scenarios import Scenario, ScenarioError, load_scenario, scenario_names
from .sensor_model import SensorModel

DEFAULT_DURATION = 5.0
BASE_QUAT = sensor_slice("base_quat")


@dataclass(frozen=True)
class CommandProfile:
    """A velocity command as a function of run time: piecewise linear through knots (times in s
    from the start of the run, strictly increasing), held before the first and after the last.
    A constant command is one knot; `--command ramp` and scenarios (scenarios.py) are several."""

    times: tuple[float, ...] = (0.0,)
    commands: tuple[Command, ...] = (Command(),)

    @classmethod
    def constant(cls, command: Command) -> "CommandProfile":
        return cls((0.0,), (command,))

    @classmethod
    def from_knots(cls, knots: np.ndarray) -> "CommandProfile":
        """From (K, 4) rows [t, vx, vy, wz] in run time."""
        return cls(tuple(float(t) for t in knots[:, 0]), tuple(Command(*map(float, k[1:4])) for k in knots))

    def at(self, t: float) -> Command:
        return Command(*map(float, self.vector_at(t)))

    def vector_at(self, t: float) -> np.ndarray:
        """(vx, vy, wz) at run time t, the values of at(t)."""
        if len(self.times) == 1:
            return self._table[0]
        return np.array([np.interp(t, self.times, self._table[:, k]) for k in range(3)])

    @property
    def _table(self) -> np.ndarray:
        # (K, 3) knots; built once (the dataclass is frozen, so it is kept in __dict__ directly).
        table = self.__dict__.get("_knot_table")
        if table is None:
            table = np.array([[c.vx, c.vy, c.wz] for c in self.commands], dtype=float)
            object.__setattr__(self, "_knot_table", table)
        return table

    @property
    def is_stand(self) -> bool:
        return all(c == Command() for c in self.commands)


class CosimError(Exception):
    """A user-facing error: printed as one line, exit status 2."""


def parse_profile(text: str, duration: float, walking_start: float, archive: FmuArchive | None = None) -> CommandProfile:
    """`stand`, `VX,VY,WZ`, or `ramp[:VMAX]` (forward speed from 0 when locomotion starts to VMAX,
    default 0.9 m/s, at the end of the run)."""
    t = text.strip().lower()
    if t.startswith("ramp"):
        _, sep, vmax_text = t.partition(":")
        try:
            vmax = float(vmax_text) if sep else 0.9
        except ValueError:
            raise CosimError(f"bad --command {text!r}: expected ramp or ramp:VMAX (m/s)") from None
        parse_command(f"{vmax},0,0", archive)  # range check
        start = walking_start
        return CommandProfile((start, max(duration, start + 1e-3)), (Command(), Command(vmax, 0.0, 0.0)))
    return CommandProfile.constant(parse_command(text, archive))


def scenario_profile(scenario: Scenario, walking_start: float, duration: float | None = None,
                     archive: FmuArchive | None = None) -> CommandProfile:
    """The command profile of a scenario for a run that starts walking at `walking_start` (knots count
    from there; see walking_start()), time-scaled to a total run
    `duration` if given; every knot is range-checked against the FMU's cmd.* variables."""
    try:
        knots = scenario.absolute_knots(walking_start, duration)
    except ScenarioError as err:
        raise CosimError(str(err)) from None
    if archive is not None:
        for row in knots:
            check_command_range(Command(*row[1:4]), archive, f"scenario {scenario.path}")
    return CommandProfile.from_knots(knots)


def check_command_range(command: Command, archive: FmuArchive, what: str) -> None:
    """Raise CosimError if a component is outside the FMU's [min, max] for it."""
    for name, value in (("cmd.vx", command.vx), ("cmd.vy", command.vy), ("cmd.wz", command.wz)):
        v = archive.variables[name]
        lo, hi = float(v.min), float(v.max)
        if not (np.isfinite(value) and lo <= value <= hi):
            raise CosimError(f"bad {what}: {name} = {value} is outside [{lo}, {hi}] {v.unit}")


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
        check_command_range(command, archive, f"--command {text!r}")
    return command


def parse_parameters(items: list[str], archive: FmuArchive) -> dict[str, float]:
    """NAME=VALUE pairs for Real parameters of the FMU (e.g. stand.bandwidth=50), range-checked."""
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


def data_strings(data: MotionData | None, strings: dict[str, str]) -> dict[str, str]:
    """`strings` with the mocap String parameters of a `data` perturbation (absolute paths); a
    different value already in `strings` is an error."""
    out = dict(strings)
    if data is None:
        return out
    for key, value in (("mocap_dir", data.mocap_dir), ("mocap_manifest", data.manifest)):
        if value is None:
            continue
        path = str(Path(value).expanduser().resolve())
        if key in out and out[key] != path:
            raise CosimError(f"the data perturbation sets {key} = {path}, but {out[key]} was also given")
        out[key] = path
    return out


def run_cosim(robot: str, plant: str = "mujoco", duration: float = DEFAULT_DURATION,
              command: Command | CommandProfile = Command(), parameters: dict[str, float] | None = None,
              fmu: str | Path | None = None, archive: FmuArchive | None = None,
              progress: bool = False, strings: dict[str, str] | None = None,
              perturbations: Perturbations | None = None, seed: int = 0,
              stop_after_fall: float | None = None) -> CosimResult:
    """One closed-loop run; raises CosimError, MissingFmuError or FmuError.

    `strings` sets String parameters (gait, joint_output, qp_dump_dir, mocap_dir); without a
    `gait`, a zero command runs the `stand` gait and any other command the FMU's default gait.
    `perturbations` are applied as the module doc says (random_commands replaces `command`);
    `seed` (an integer >= 0) seeds the sensor noise and the random commands. With
    `stop_after_fall` (s), the run ends that long after the first sample of the fall rule
    (cosim_result.CosimResult.fallen()), which a sweep needs to know and no more."""
    perturbations = perturbations or Perturbations()
    profile = command if isinstance(command, CommandProfile) else CommandProfile.constant(command)
    strings = data_strings(perturbations.data, dict(strings or {}))
    robot = check_robot(robot)
    if not (duration > 0 and np.isfinite(duration)):
        raise CosimError(f"bad --duration {duration}: must be a positive number of seconds")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise CosimError(f"bad --seed {seed!r}: must be an integer >= 0")
    own_archive = archive is None
    archive = archive or FmuArchive(fmu)
    try:
        h = archive.step_size
        try:
            sim = make_plant(plant, robot, h, PlantSetup.from_perturbations(perturbations))
        except UnknownPlantError as err:
            raise CosimError(str(err)) from None
        parameters = dict(parameters or {})
        rise_time = parameters.get("stand.rise_time", float(archive.variables["stand.rise_time"].start))
        start = walking_start(archive, parameters)
        if perturbations.random_commands is not None:
            spec = perturbations.random_commands
            try:
                ranges = target_ranges(spec, command_ranges(archive))
            except ValueError as err:
                raise CosimError(str(err)) from None
            profile = CommandProfile.from_knots(random_command_knots(spec, ranges, start, duration, seed))
        if "gait" not in strings and profile.is_stand:
            strings["gait"] = "stand"
        sensor_model = SensorModel(perturbations.sensor_noise, perturbations.latency, seed)
        # Without noise or latency the FMU sees the plant's readings as they are.
        sensors_exact = sensor_model.is_noiseless and sensor_model.latency_steps == 0
        pushes = PushSchedule(perturbations.pushes, start, h)
        n_steps = int(round(duration / h))
        times = np.arange(n_steps) * h
        inputs = np.empty((n_steps, len(INPUT_NAMES)))
        outputs = np.empty((n_steps, len(OUTPUT_NAMES)))
        plant_values = np.empty((n_steps, len(sim.record_names)))
        failure = None
        names = sim.record_names
        tilt_column, non_foot_column = names.index("plant.tilt"), names.index("plant.non_foot_force")
        end_step = None  # with stop_after_fall: the step at which the run stops, once it fell
        controller = archive.controller(robot, parameters, instance_name=f"cosim_{robot}", strings=strings)
        try:
            controller.initialize(sensor_model.initial(sim.sensors()), profile.at(0.0), start_time=0.0,
                                  stop_time=n_steps * h)
            from tqdm import tqdm

            for n in tqdm(range(n_steps), desc=f"{robot}/{plant}", unit="step", disable=not progress,
                          mininterval=0.5, leave=False):
                t = times[n]
                truth = sim.sensor_vector()
                if pushes.pushes:
                    force = pushes.force_at(n, truth[BASE_QUAT])
                    if not np.array_equal(force, sim.external_force):
                        sim.set_external_force(force)
                inputs[n, :3] = profile.vector_at(t)
                inputs[n, 3:] = truth if sensors_exact else sensor_model.observe(Sensors.from_vector(truth)).vector()
                sim.record_values(plant_values[n])
                if stop_after_fall is not None and end_step is None and falls(
                        plant_values[n, tilt_column], plant_values[n, non_foot_column]):
                    end_step = n + 1 + int(round(stop_after_fall / h))
                if end_step is not None and n >= end_step:
                    n_steps = n
                    break
                try:
                    out = controller.step_inputs(t, h, inputs[n])
                except FmuError as err:
                    # Keep what ran: the run so far is returned with the failure recorded.
                    failure = str(err)
                    n_steps = n
                    break
                outputs[n] = out
                sim.apply_torques(out[:N_TAU])
                sim.step()
        finally:
            controller.close()
        times, inputs, outputs = times[:n_steps], inputs[:n_steps], outputs[:n_steps]
        return CosimResult(
            robot=robot, plant=plant, step_size=h, nominal_base_height=sim.nominal_base_height,
            rise_time=rise_time, walking_start=start, time=times, inputs=inputs, outputs=outputs, gait=strings.get("gait", "default"), failure=failure,
            plant_columns={name: plant_values[:n_steps, k] for k, name in enumerate(sim.record_names)},
            effort_limits=np.array(sim.effort_limits, dtype=float),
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
        epilog="examples:\n  gaits-cosim --robot aliengo --plant mujoco --duration 5 --command stand --out out/run1\n"
               "  gaits-cosim --robot aliengo --plant drake --scenario ramp --out out/ramp-drake\n"
               "  gaits-cosim --robot a1 --scenario push_walk --seed 3 --out out/push",
    )
    parser.add_argument("--robot", default="a1", help="robot of robots/: a1, aliengo or laikago (default a1)")
    parser.add_argument("--plant", default="mujoco", help=f"simulator: {', '.join(PLANTS)} (default mujoco)")
    parser.add_argument("--duration", type=float, default=None,
                        help=f"simulated time in seconds (default {DEFAULT_DURATION:g}; with --scenario: stand-up + "
                             "the scenario's duration; a different value time-scales the scenario; with --viewer: "
                             "until the window is closed)")
    what = parser.add_mutually_exclusive_group()
    what.add_argument("--command", default=None,
                      help="'stand' (zero velocity), VX,VY,WZ in m/s, m/s, rad/s, base frame, or ramp[:VMAX] "
                           "(forward speed from 0 when walking starts to VMAX, default 0.9, at the end; default stand)")
    what.add_argument("--scenario", default=None, metavar="NAME|FILE",
                      help=f"command profile from verification/scenarios/NAME.toml ({', '.join(scenario_names())}) "
                           "or a .toml file; knot times count from the start of walking")
    choices = repository_choices()

    def listed(parameter: str) -> str:
        names = choices.get(parameter)
        return alternatives(names) if names else "see its description in modelDescription.xml"

    parser.add_argument("--gait", default=None,
                        help=f"FMU gait source: {listed('gait')} (default: the scenario's gait if it "
                             "names one, stand for a zero command, else the FMU's default)")
    parser.add_argument("--joint-output", default=None,
                        help=f"FMU joint_output: {listed('joint_output')}, the WBC torque held or plus a joint PD "
                             "(default: the FMU's)")
    parser.add_argument("--qp-dump-dir", default=None, help="FMU qp_dump_dir: write every MPC and WBC QP here")
    parser.add_argument("--mocap-dir", default=None, help="FMU mocap_dir: BVH clips for the motion-matching gait")
    parser.add_argument("--mocap-manifest", default=None, help="FMU mocap_manifest: usable frame ranges of those clips")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="set a Real FMU parameter, e.g. stand.bandwidth=50 (repeatable)")
    parser.add_argument("--perturbation", action="append", default=[], metavar="FILE.toml",
                        help="apply the [[perturbation]] tables of FILE (pushes, model error, payload, friction, "
                             "sensor noise, latency, terrain, random commands, data; see "
                             "verification/scenarios/README.md), after the scenario's own (repeatable)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the random perturbations (sensor noise, random commands; default 0)")
    parser.add_argument("--stop-after-fall", type=float, default=None, metavar="S",
                        help="end the run S seconds after the robot falls (the fall rule of summary.json's "
                             "`fell`; default: run to the end)")
    parser.add_argument("--out", default=None,
                        help="output folder (default out/cosim/<robot>-<plant> in the repository)")
    parser.add_argument("--fmu", default=None,
                        help="the FMU file (default $ANIMAL_GAITS_FMU or target/fmu/AnimalGaits.fmu)")
    parser.add_argument("--no-plots", action="store_true", help="write the CSV and summary only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    viewer.add_arguments(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        viewer.check_flags_need_viewer(args)
        robot = check_robot(args.robot)
        if args.plant not in PLANTS:
            raise CosimError(f"unknown plant {args.plant!r} (available: {', '.join(PLANTS)})")
        if args.stop_after_fall is not None and not (args.stop_after_fall >= 0 and np.isfinite(args.stop_after_fall)):
            raise CosimError(f"bad --stop-after-fall {args.stop_after_fall}: must be a number of seconds >= 0")
        if args.duration is not None and not (args.duration > 0 and np.isfinite(args.duration)):
            raise CosimError(f"bad --duration {args.duration}: must be a positive number of seconds")
        scenario = load_scenario(args.scenario) if args.scenario else None
        perturbations = scenario.perturbations if scenario is not None else Perturbations()
        for path in args.perturbation:
            perturbations = perturbations + load_perturbation_file(path)
        if args.seed < 0:
            raise CosimError(f"bad --seed {args.seed}: must be an integer >= 0")
        if args.viewer and perturbations:
            raise CosimError("--viewer runs without perturbations; drop --perturbation or use a scenario "
                             "without [[perturbation]] tables")
        command_text = args.command or "stand"
        if scenario is None:
            parse_profile(command_text, args.duration or DEFAULT_DURATION, 0.0)  # syntax, before the FMU is opened
        archive = FmuArchive(args.fmu)
        try:
            parameters = parse_parameters(args.param, archive)
            start = walking_start(archive, parameters)
            if scenario is not None:
                duration = args.duration or scenario.run_duration(start)
                command = scenario_profile(scenario, start, duration, archive)
            else:
                duration = args.duration or DEFAULT_DURATION
                command = parse_profile(command_text, duration, start, archive)
            gait = args.gait or (scenario.gait if scenario is not None else None)
            strings = {k: v for k, v in (("gait", gait), ("joint_output", args.joint_output),
                                         ("qp_dump_dir", args.qp_dump_dir), ("mocap_dir", args.mocap_dir),
                                         ("mocap_manifest", args.mocap_manifest))
                       if v is not None}
            for key in ("qp_dump_dir", "mocap_dir", "mocap_manifest"):
                if key in strings:
                    strings[key] = str(Path(strings[key]).resolve())
            for key in ("gait", "joint_output"):
                if key in strings:
                    try:
                        check_choice(key, strings[key], archive.variables)
                    except ValueError as err:
                        raise CosimError(f"bad --{key.replace('_', '-')}: {err}") from None
            if args.viewer:
                return viewer.main(args, archive, command, parameters, strings)
            result = run_cosim(robot, args.plant, duration, command, parameters, archive=archive,
                               progress=not args.quiet, strings=strings, perturbations=perturbations,
                               seed=args.seed, stop_after_fall=args.stop_after_fall)
        finally:
            archive.close()
    except (CosimError, MissingFmuError, ScenarioError, PerturbationError, viewer.ViewerError) as err:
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
    if result.failure:
        print(f"gaits-cosim: the FMU failed at t = {result.time[-1] + result.step_size if len(result.time) else 0:.4f} s: "
              f"{result.failure}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
