"""Load and step the Animal Gaits FMU (target/fmu/AnimalGaits.fmu) with fmpy's FMU2Slave.

    archive = FmuArchive()                    # reads modelDescription.xml, extracts once
    ctrl = archive.controller("aliengo")      # instantiate, parameters, setup, init
    ctrl.initialize(sensors, start_time=0.0, stop_time=5.0)
    tau = ctrl.step(t, h, sensors)            # set inputs(t) -> fmi2DoStep(t, h) -> get tau
    ctrl.close()
    archive.close()

With `FmuArchive(reuse_instances=True)` (the sweep's workers), `ctrl.close()` does not free the
instance: it is terminated, put back to its just-instantiated state by fmi2Reset and kept, and the
next `archive.controller(...)` with the same instance name and logging flag gets it back, with the
new robot, parameters and strings (set again by `initialize`, as on a fresh instance). This saves
the library load and fmi2Instantiate per run; the default (False) frees every instance on close.

Value references are looked up by name in the modelDescription, never assumed. The FMU's
inputs are described by `Sensors` (plants/__init__.py) plus a `Command`; their conventions are the
FMU's: base.p world, base.quat (w, x, y, z) base -> world, base.v world, base.w body, q and qd in
the order FR, FL, RR, RL x hip, thigh, calf.

Log messages of every instance created here are collected per instance name (`LogMessage`),
through fmpy's C proxy, which formats the FMU's "%s" + argument calls.
"""

from __future__ import annotations

import os
import shutil
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import paths

DEFAULT_FMU = paths.REPO_ROOT / "target" / "fmu" / "AnimalGaits.fmu"

# The FMU's input groups, in the order of `input_vector`: (name, number of elements).
INPUT_GROUPS = (
    ("cmd.vx", 1), ("cmd.vy", 1), ("cmd.wz", 1),
    ("base.p", 3), ("base.quat", 4), ("base.v", 3), ("base.w", 3),
    ("q", 12), ("qd", 12),
)
# Outputs: the torques first, then the controller's diagnostics.
TAU_GROUPS = (("tau", 12),)
DIAGNOSTIC_GROUPS = (
    ("contact", 4), ("f_mpc", 12), ("ref.p", 3), ("ref.v", 3),
    ("mpc.solve_time", 1), ("wbc.solve_time", 1), ("mm.v", 3),
    ("load.force", 3), ("load.torque", 3), ("velocity.bias", 3),
)
OUTPUT_GROUPS = TAU_GROUPS + DIAGNOSTIC_GROUPS
# Integer outputs: status codes (-1 not solved yet), counters and the fault code (0 none).
INTEGER_OUTPUT_NAMES = ("mpc.status", "mpc.iterations", "wbc.status", "wbc.iterations",
                        "fallbacks", "fault")

STATUS_LABELS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")


class MissingFmuError(FileNotFoundError):
    """The FMU has not been built (or ANIMAL_GAITS_FMU points nowhere)."""


def scalar_names(groups) -> list[str]:
    """`cmd.vx`, ..., `base.p[1]`, ..., `qd[12]`: the structured names of the groups' scalars."""
    return [name if n == 1 else f"{name}[{k}]" for name, n in groups for k in range(1, n + 1)]


INPUT_NAMES = scalar_names(INPUT_GROUPS)
REAL_OUTPUT_NAMES = scalar_names(OUTPUT_GROUPS)
# Every output, in the order FmuController.step returns them: the Reals, then the Integers.
OUTPUT_NAMES = REAL_OUTPUT_NAMES + list(INTEGER_OUTPUT_NAMES)
N_TAU = 12


def fmu_path(path: str | Path | None = None) -> Path:
    """The FMU to use: `path`, else $ANIMAL_GAITS_FMU, else <repo>/target/fmu/AnimalGaits.fmu.

    Raises MissingFmuError (saying how to build it) if the file does not exist.
    """
    env = os.environ.get("ANIMAL_GAITS_FMU")
    chosen = Path(path) if path is not None else Path(env) if env else DEFAULT_FMU
    chosen = chosen.expanduser().resolve()
    if not chosen.is_file():
        raise MissingFmuError(f"FMU not found at {chosen}: run `make fmu` in {paths.REPO_ROOT}")
    return chosen


@dataclass(frozen=True)
class Command:
    """Velocity command, base frame."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


def input_vector(command: Command, sensors) -> np.ndarray:
    """The FMU inputs in INPUT_NAMES order, from a command and a plants.Sensors."""
    return np.concatenate([
        [command.vx, command.vy, command.wz],
        sensors.base_p, sensors.base_quat, sensors.base_v, sensors.base_w, sensors.q, sensors.qd,
    ]).astype(float)


# ---- logging ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class LogMessage:
    instance: str
    status: int
    category: str
    message: str

    def __str__(self) -> str:
        return f"[{STATUS_LABELS[self.status] if 0 <= self.status < 6 else self.status}] {self.category}: {self.message}"


_LOGS: dict[str, list[LogMessage]] = {}
_CALLBACKS = None


def _log_callback(_env, instance_name, status, category, message):
    name = instance_name.decode("utf-8", "replace") if instance_name else ""
    entry = LogMessage(name, int(status), category.decode("utf-8", "replace") if category else "",
                       message.decode("utf-8", "replace") if message else "")
    if name in _LOGS:
        _LOGS[name].append(entry)
    else:  # an instance not created here: print, like fmpy's default logger
        print(entry)


def callbacks():
    """One fmi2CallbackFunctions for every instance, logging into the per-instance lists.

    fmpy's proxy keeps a single Python logger for the process, so there is one dispatcher, which
    routes by instance name.
    """
    global _CALLBACKS
    if _CALLBACKS is None:
        from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        from fmpy.logging import addLoggerProxy

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(_log_callback)
        # allocateMemory, freeMemory, stepFinished stay NULL (canNotUseMemoryManagementFunctions).
        addLoggerProxy(byref(cb))
        _CALLBACKS = cb
    return _CALLBACKS


def log_of(instance_name: str) -> list[LogMessage]:
    """The messages of an instance created by FmuArchive.instantiate (live list)."""
    return _LOGS.setdefault(instance_name, [])


# ---- the archive and its instances ---------------------------------------------------------------

class FmuArchive:
    """One FMU file: its model description, extracted once, and a factory of FMU2Slave instances."""

    def __init__(self, path: str | Path | None = None, reuse_instances: bool = False):
        from fmpy import extract, read_model_description

        self.path = fmu_path(path)
        self.model_description = read_model_description(str(self.path), validate=True)
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.unzip_dir = Path(extract(str(self.path)))
        self.guid = self.model_description.guid
        self.model_identifier = self.model_description.coSimulation.modelIdentifier
        self._instances = 0
        # Closed controllers kept for reuse (fmi2Reset), by (instance name, logging on).
        self.reuse_instances = reuse_instances
        self._idle: dict[tuple[str | None, bool], list[FmuController]] = {}

    @property
    def step_size(self) -> float:
        """The FMU's designed communication step (DefaultExperiment stepSize)."""
        return float(self.model_description.defaultExperiment.stepSize)

    def vr(self, name: str) -> int:
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise KeyError(f"the FMU has no variable {name!r}") from None

    def vrs(self, names) -> list[int]:
        return [self.vr(n) for n in names]

    def slave(self, instance_name: str | None = None, guid: str | None = None):
        """An FMU2Slave (library loaded, not instantiated) with a unique instance name."""
        from fmpy.fmi2 import FMU2Slave

        self._instances += 1
        name = instance_name or f"animal_gaits_{self._instances}"
        log_of(name).clear()
        return FMU2Slave(guid=guid or self.guid, unzipDirectory=str(self.unzip_dir),
                         modelIdentifier=self.model_identifier, instanceName=name)

    def instantiate(self, instance_name: str | None = None, logging_on: bool = False, guid: str | None = None):
        """An instantiated FMU2Slave whose log goes to log_of(its instance name)."""
        fmu = self.slave(instance_name, guid)
        fmu.instantiate(loggingOn=logging_on, callbacks=callbacks())
        return fmu

    def controller(self, robot: str, parameters: dict[str, float] | None = None,
                   instance_name: str | None = None, logging_on: bool = False,
                   strings: dict[str, str] | None = None,
                   booleans: dict[str, bool] | None = None) -> "FmuController":
        """A controller for `robot`: a new instance, or with reuse_instances an idle one of the same
        instance name and logging flag, already reset by fmi2Reset."""
        idle = self._idle.get((instance_name, logging_on))
        if idle:
            controller = idle.pop()
            controller.rebind(robot, parameters or {}, strings or {}, booleans)
            return controller
        return FmuController(self, robot, parameters or {}, instance_name, logging_on, strings or {},
                             booleans, pool_key=(instance_name, logging_on) if self.reuse_instances else None)

    def keep_idle(self, controller: "FmuController") -> None:
        """Called by a pooled controller's close(), after its fmi2Reset."""
        self._idle.setdefault(controller.pool_key, []).append(controller)

    @property
    def idle_instances(self) -> int:
        return sum(len(v) for v in self._idle.values())

    def close(self) -> None:
        """Free the idle instances, then delete the extracted files."""
        for controllers in self._idle.values():
            for controller in controllers:
                controller.free()
        self._idle.clear()
        shutil.rmtree(self.unzip_dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class FmuError(RuntimeError):
    """An FMI call failed; the message includes the FMU's own log lines for it."""


class FmuController:
    """The FMU as the controller of a plant: parameters, initialization and the step loop."""

    def __init__(self, archive: FmuArchive, robot: str, parameters: dict[str, float],
                 instance_name: str | None, logging_on: bool, strings: dict[str, str] | None = None,
                 booleans: dict[str, bool] | None = None, pool_key: tuple | None = None):
        self.archive = archive
        # Set: close() resets the instance and hands it back to the archive instead of freeing it.
        self.pool_key = pool_key
        self.rebind(robot, parameters, strings or {}, booleans)
        self.input_vrs = archive.vrs(INPUT_NAMES)
        self.output_vrs = archive.vrs(REAL_OUTPUT_NAMES)
        self.integer_output_vrs = archive.vrs(INTEGER_OUTPUT_NAMES)
        self.fmu = archive.instantiate(instance_name, logging_on=logging_on)
        self.instance_name = self.fmu.instanceName
        self.log = log_of(self.instance_name)
        self._freed = False
        self._raw: _RawStep | None = None
        self._idle = False

    def rebind(self, robot: str, parameters: dict[str, float], strings: dict[str, str],
               booleans: dict[str, bool] | None) -> None:
        """What initialize() will set: the robot, Real parameters, strings and booleans."""
        self.robot = robot
        self.parameters = dict(parameters)
        self.strings = dict(strings)
        # The co-simulation reports solve times, so it asks for them (the FMU's default is 0,
        # which keeps its outputs bit-reproducible).
        self.booleans = {"report_solve_times": True} if booleans is None else dict(booleans)
        self._idle = False

    def _call(self, what: str, f, *args):
        from fmpy.fmi1 import FMICallException

        seen = len(self.log)
        try:
            return f(*args)
        except FMICallException as err:
            lines = "; ".join(m.message for m in self.log[seen:]) or "no log message"
            raise FmuError(f"{what}: {err} ({lines})") from err

    def initialize(self, sensors, command: Command = Command(), start_time: float = 0.0,
                   stop_time: float | None = None) -> None:
        """fmi2SetupExperiment, parameters, fmi2EnterInitializationMode, inputs, fmi2ExitInitializationMode."""
        fmu = self.fmu
        self._call("fmi2SetupExperiment", fmu.setupExperiment, None, start_time, stop_time)
        self._call("set robot", fmu.setString, [self.archive.vr("robot")], [self.robot])
        for name, value in self.strings.items():
            self._call(f"set {name}", fmu.setString, [self.archive.vr(name)], [value])
        for name, flag in self.booleans.items():
            self._call(f"set {name}", fmu.setBoolean, [self.archive.vr(name)], [bool(flag)])
        if self.parameters:
            names = list(self.parameters)
            self._call(f"set {', '.join(names)}", fmu.setReal, self.archive.vrs(names),
                       [float(self.parameters[n]) for n in names])
        self._call("fmi2EnterInitializationMode", fmu.enterInitializationMode)
        self._call("set inputs", fmu.setReal, self.input_vrs, list(input_vector(command, sensors)))
        self._call("fmi2ExitInitializationMode", fmu.exitInitializationMode)

    def step(self, t: float, h: float, sensors, command: Command = Command()) -> np.ndarray:
        """Inputs at t -> fmi2DoStep(t, h) -> all outputs (OUTPUT_NAMES: the torques to apply over
        [t, t + h] first, then the diagnostics)."""
        return self.step_inputs(t, h, input_vector(command, sensors)).copy()

    def step_inputs(self, t: float, h: float, inputs: np.ndarray) -> np.ndarray:
        """step() from the input vector itself (INPUT_NAMES order), through the FMI functions
        called directly with arrays built once (fmpy's wrappers convert lists on every call, a
        fifth of the co-simulation loop). Returns a view of the outputs that the next call
        overwrites."""
        if self._raw is None:
            self._raw = _RawStep(self)
        return self._raw.step(t, h, inputs)

    def close(self) -> None:
        """fmi2Terminate (if legal) and fmi2FreeInstance; safe to call twice. A pooled controller
        (FmuArchive(reuse_instances=True)) is reset by fmi2Reset and kept by its archive instead;
        if the reset fails, it is freed."""
        if self._freed or self._idle:
            return
        from fmpy.fmi1 import FMICallException

        try:
            self.fmu.terminate()
        except FMICallException:
            pass  # not allowed after an error; freeing and fmi2Reset are
        if self.pool_key is not None:
            try:
                self.fmu.reset()
            except FMICallException:
                pass  # fall through to free it
            else:
                # The next run's messages start from an empty log, as on a fresh instance.
                self.log.clear()
                self._idle = True
                self.archive.keep_idle(self)
                return
        self.free()

    def free(self) -> None:
        """fmi2FreeInstance; safe to call twice."""
        if self._freed:
            return
        self.fmu.freeInstance()
        self._freed = True
        self._idle = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _RawStep:
    """fmi2SetReal(inputs), fmi2DoStep, fmi2GetReal and fmi2GetInteger(outputs) of one instance on
    ctypes arrays allocated once; a status above fmi2Warning raises FmuError with the FMU's log
    lines, as fmpy's wrappers (which FmuController uses everywhere else) do."""

    def __init__(self, controller: "FmuController"):
        from ctypes import c_double, c_int, c_uint

        self.controller = controller
        functions = controller.fmu._functions
        self.set_real, self.do_step = functions["fmi2SetReal"], functions["fmi2DoStep"]
        self.get_real, self.get_integer = functions["fmi2GetReal"], functions["fmi2GetInteger"]
        self.component = controller.fmu.component
        n_in, n_real, n_int = len(controller.input_vrs), len(controller.output_vrs), len(controller.integer_output_vrs)
        self.input_vrs = (c_uint * n_in)(*controller.input_vrs)
        self.real_vrs = (c_uint * n_real)(*controller.output_vrs)
        self.integer_vrs = (c_uint * n_int)(*controller.integer_output_vrs)
        self.inputs = (c_double * n_in)()
        self.reals = (c_double * n_real)()
        self.integers = (c_int * n_int)()
        self.inputs_view = np.ctypeslib.as_array(self.inputs)
        self.reals_view = np.ctypeslib.as_array(self.reals)
        self.integers_view = np.ctypeslib.as_array(self.integers)
        self.outputs = np.empty(n_real + n_int)
        self.n_in, self.n_real, self.n_int = n_in, n_real, n_int

    def _check(self, status: int, what: str, function: str, seen: int) -> None:
        """Raise FmuError for fmi2Discard or worse, worded as FmuController._call words fmpy's error."""
        if status > 1:
            from fmpy.fmi1 import FMICallException

            lines = "; ".join(m.message for m in self.controller.log[seen:]) or "no log message"
            raise FmuError(f"{what}: {FMICallException(function, status)} ({lines})")

    def step(self, t: float, h: float, inputs: np.ndarray) -> np.ndarray:
        seen, c = len(self.controller.log), self.component
        self.inputs_view[:] = inputs
        self._check(self.set_real(c, self.input_vrs, self.n_in, self.inputs), "set inputs", "fmi2SetReal", seen)
        self._check(self.do_step(c, t, h, 1), f"fmi2DoStep(t={t})", "fmi2DoStep", seen)
        self._check(self.get_real(c, self.real_vrs, self.n_real, self.reals), "get outputs", "fmi2GetReal", seen)
        self._check(self.get_integer(c, self.integer_vrs, self.n_int, self.integers), "get Integer outputs",
                    "fmi2GetInteger", seen)
        self.outputs[:self.n_real] = self.reals_view
        self.outputs[self.n_real:] = self.integers_view
        return self.outputs
