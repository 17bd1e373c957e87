"""Perturbations as data: what a run does to the robot, its world or its sensors, never told to the FMU.

A perturbation is a small TOML table with a `kind`; a scenario file (or a file given to
`gaits-cosim --perturbation`) holds them as `[[perturbation]]` tables, a sweep grid as a list of
inline tables. `parse_perturbations(tables, source)` checks them strictly and returns a
`Perturbations` value; every key has the default written in its dataclass below.

    [[perturbation]]
    kind = "push"
    start = 2.0        # s after walking starts
    direction = 90.0   # degrees in the trunk's heading frame: 0 forward, 90 left
    impulse = 5.0      # N.s, horizontal
    duration = 0.1     # s

Who applies what (cosim.run_cosim): the plant (plants/setup.py PlantSetup) builds model errors,
payloads, friction and terrain into the engine; the run loop applies pushes as an external force
on the trunk (push_schedule.py), feeds the FMU through a sensor model (sensor_model.py: noise,
bias, latency), replaces the command profile by random commands (random_commands.py) and sets the
FMU's mocap String parameters for `data`.

Units are SI; angles in TOML are degrees where the key says so (`direction`, `degrees`) and radians
elsewhere. Frames: world is z-up; the trunk's heading frame is the world frame turned by the
trunk's yaw; the trunk frame is the URDF trunk link's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Union


class PerturbationError(ValueError):
    """A perturbation table that cannot be used; the message names the source and the table."""


@dataclass(frozen=True)
class Push:
    """A constant horizontal force impulse / duration on the trunk at its centre of mass, from
    `start` s after walking starts (cosim_result.walking_start) for `duration` s. `direction` is in
    degrees in the trunk's heading frame at the push's start (0 forward, 90 left)."""

    start: float = 2.0        # s after walking starts
    direction: float = 90.0   # deg, heading frame
    impulse: float = 5.0      # N.s
    duration: float = 0.1     # s


@dataclass(frozen=True)
class ModelError:
    """The plant differs from the model the FMU assumes: trunk mass and rotational inertia (about
    the trunk's COM) scaled, and the motors' torque scaled (the torque the plant applies and the
    plant's effort clamp; the FMU's commanded torque is unchanged)."""

    trunk_mass_scale: float = 1.0
    trunk_inertia_scale: float = 1.0
    motor_strength_scale: float = 1.0


@dataclass(frozen=True)
class Payload:
    """A point mass welded to the trunk at `offset` (m, trunk frame)."""

    mass: float = 2.0                                    # kg
    offset: tuple[float, float, float] = (0.0, 0.0, 0.05)  # m, trunk frame


@dataclass(frozen=True)
class Friction:
    """Coulomb friction coefficient of the ground and of the feet (both engines then use exactly it)."""

    coefficient: float = 0.4


@dataclass(frozen=True)
class SensorNoise:
    """White Gaussian noise (sigma, per plant step, per component) and constant biases (added to
    every component) on what the FMU measures. Attitude noise and bias are a small rotation vector
    (rad, trunk frame) applied to base.quat: quat ⊗ exp(delta)."""

    gyro_sigma: float = 0.0            # rad/s on base.w (trunk frame)
    gyro_bias: float = 0.0             # rad/s
    attitude_sigma: float = 0.0        # rad
    attitude_bias: float = 0.0         # rad
    velocity_sigma: float = 0.0        # m/s on base.v (world frame)
    velocity_bias: float = 0.0         # m/s
    encoder_sigma: float = 0.0         # rad on q
    encoder_bias: float = 0.0          # rad
    joint_velocity_sigma: float = 0.0  # rad/s on qd


@dataclass(frozen=True)
class Latency:
    """The FMU sees the plant's sensors of `steps` plant steps ago (the first `steps` steps see the
    initial sensors)."""

    steps: int = 2


@dataclass(frozen=True)
class Slope:
    """A plane ground through the robot's start, rising by `degrees` along `direction` (degrees in
    world, 0 = uphill along +x; negative `degrees` = downhill)."""

    degrees: float = 5.0
    direction: float = 0.0


@dataclass(frozen=True)
class Step:
    """A level step of `height` m (negative: a step down) whose edge is a line at x = `position`
    (m, world, along +x from the trunk's start), across y."""

    height: float = 0.03
    position: float = 0.5


@dataclass(frozen=True)
class Rough:
    """A smooth random height field of peak `amplitude` m and `wavelength` m (terrain.py), from its
    own `seed` (independent of the run's seed)."""

    amplitude: float = 0.01
    wavelength: float = 0.3
    seed: int = 0


@dataclass(frozen=True)
class RandomCommands:
    """A new velocity target every U(interval) s, reached by a linear ramp of `ramp` s, uniform
    within [min, max] per component: `vx`, `vy` (m/s, heading frame) and `wz` (rad/s) if given,
    each inside the FMU's declared range, else the FMU's declared cmd.vx/vy/wz [min, max]; seeded
    from the run's seed. Replaces the command profile for the whole run (random_commands.py)."""

    interval: tuple[float, float] = (3.0, 8.0)  # s
    ramp: float = 1.0                           # s
    vx: tuple[float, float] | None = None       # m/s
    vy: tuple[float, float] | None = None       # m/s
    wz: tuple[float, float] | None = None       # rad/s


@dataclass(frozen=True)
class MotionData:
    """The FMU String parameters mocap_dir / mocap_manifest for the motion-matching planner
    (paths relative to the working directory, as for --mocap-dir)."""

    mocap_dir: str | None = None
    manifest: str | None = None


Terrain = Union[Slope, Step, Rough]
Perturbation = Union[Push, ModelError, Payload, Friction, SensorNoise, Latency, Slope, Step, Rough,
                     RandomCommands, MotionData]

KINDS: dict[str, type] = {
    "push": Push, "model": ModelError, "payload": Payload, "friction": Friction,
    "sensor_noise": SensorNoise, "latency": Latency, "slope": Slope, "step": Step, "rough": Rough,
    "random_commands": RandomCommands, "data": MotionData,
}
_KIND_OF = {cls: kind for kind, cls in KINDS.items()}
# Kinds that may appear more than once in a run (they add up); every other kind at most once, and
# at most one terrain kind (slope, step and rough are each a whole ground).
REPEATABLE = frozenset({"push", "payload"})
TERRAIN_KINDS = frozenset({"slope", "step", "rough"})


def kind_of(item: Perturbation) -> str:
    return _KIND_OF[type(item)]


@dataclass(frozen=True)
class Perturbations:
    """Every perturbation of one run, in the order given, with where each came from (`origins`:
    "<source> [[perturbation]] <n>", for messages). Empty = the nominal run."""

    items: tuple[Perturbation, ...] = ()
    origins: tuple[str, ...] = ()

    def __post_init__(self):
        if len(self.origins) != len(self.items):
            raise ValueError("Perturbations: one origin per item")
        _check_multiplicity(self.items, self.origins)

    def __add__(self, other: "Perturbations") -> "Perturbations":
        return Perturbations(self.items + other.items, self.origins + other.origins)

    def __bool__(self) -> bool:
        return bool(self.items)

    def of_kind(self, kind: str) -> tuple:
        return tuple(p for p in self.items if kind_of(p) == kind)

    def _single(self, kind: str):
        found = self.of_kind(kind)
        return found[0] if found else None

    # The perturbations of one kind: pushes and payloads may repeat, every other kind is given
    # at most once (None when absent).
    pushes = property(lambda self: self.of_kind("push"))
    payloads = property(lambda self: self.of_kind("payload"))
    model = property(lambda self: self._single("model"))
    friction = property(lambda self: self._single("friction"))
    sensor_noise = property(lambda self: self._single("sensor_noise"))
    latency = property(lambda self: self._single("latency"))
    random_commands = property(lambda self: self._single("random_commands"))
    data = property(lambda self: self._single("data"))

    @property
    def terrain(self) -> Terrain | None:
        found = [p for p in self.items if kind_of(p) in TERRAIN_KINDS]
        return found[0] if found else None


def _check_multiplicity(items, origins) -> None:
    seen: dict[str, str] = {}
    for item, origin in zip(items, origins):
        kind = kind_of(item)
        group = "terrain (slope, step or rough)" if kind in TERRAIN_KINDS else kind
        if kind in REPEATABLE:
            continue
        if group in seen:
            raise PerturbationError(f"{origin}: a second {group} perturbation (the first is {seen[group]}); "
                                    f"only push and payload may be given more than once")
        seen[group] = origin


def parse_perturbations(tables: list[dict], source: str) -> Perturbations:
    """Check `[[perturbation]]` tables (dicts as tomllib reads them) and build their Perturbations.
    `source` names where they came from (a file path, or e.g. "sweep grid cell 3") in every error."""
    if not isinstance(tables, list):
        raise PerturbationError(f"{source}: expected `perturbation` to be a list of tables "
                                f"([[perturbation]]), got {type(tables).__name__}")
    items, origins = [], []
    for index, table in enumerate(tables, start=1):
        origin = f"{source} [[perturbation]] {index}"
        items.append(parse_perturbation(table, origin))
        origins.append(origin)
    return Perturbations(tuple(items), tuple(origins))


def parse_perturbation(table: dict, origin: str) -> Perturbation:
    """One table -> its dataclass; raises PerturbationError naming `origin`."""
    if not isinstance(table, dict):
        raise PerturbationError(f"{origin}: expected a table with a `kind`, got {table!r}")
    kind = table.get("kind")
    if kind not in KINDS:
        raise PerturbationError(f"{origin}: unknown kind {kind!r} (expected one of {', '.join(KINDS)})")
    cls = KINDS[kind]
    names = [f.name for f in fields(cls)]
    unknown = sorted(set(table) - set(names) - {"kind"})
    if unknown:
        raise PerturbationError(f"{origin}: unknown key(s) {', '.join(unknown)} for kind {kind!r} "
                                f"(expected {', '.join(names)})")
    values = {}
    for name in names:
        if name in table:
            values[name] = _CONVERT[kind][name](table[name], f"{origin}: {kind}.{name}")
    item = cls(**values)
    _CHECK[kind](item, f"{origin}: {kind}")
    return item


# ---- value conversion: TOML value -> Python value of the right type, or a clear error ------------

def _number(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PerturbationError(f"{what} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise PerturbationError(f"{what} must be finite, got {value!r}")
    return float(value)


def _integer(value, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise PerturbationError(f"{what} must be an integer, got {value!r}")
    return int(value)


def _text(value, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise PerturbationError(f"{what} must be a non-empty string, got {value!r}")
    return value


def _numbers(n: int):
    def convert(value, what: str) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != n:
            raise PerturbationError(f"{what} must be a list of {n} numbers, got {value!r}")
        return tuple(_number(v, what) for v in value)
    return convert


_CONVERT = {
    kind: {f.name: {"int": _integer, "str | None": _text}.get(str(f.type), _number) for f in fields(cls)}
    for kind, cls in KINDS.items()
}
_CONVERT["payload"]["offset"] = _numbers(3)
_CONVERT["random_commands"]["interval"] = _numbers(2)
for _component in ("vx", "vy", "wz"):
    _CONVERT["random_commands"][_component] = _numbers(2)


# ---- range checks, per kind ------------------------------------------------------------------------

def _require(condition: bool, what: str, expected: str, value) -> None:
    if not condition:
        raise PerturbationError(f"{what} must be {expected}, got {value!r}")


def _check_push(p: Push, what: str) -> None:
    _require(p.start >= 0.0, f"{what}.start", ">= 0 s (after walking starts)", p.start)
    _require(0.0 <= p.impulse <= 200.0, f"{what}.impulse", "in [0, 200] N.s", p.impulse)
    _require(0.0 < p.duration <= 10.0, f"{what}.duration", "in (0, 10] s", p.duration)


def _check_model(p: ModelError, what: str) -> None:
    for name in ("trunk_mass_scale", "trunk_inertia_scale", "motor_strength_scale"):
        value = getattr(p, name)
        _require(0.0 < value <= 10.0, f"{what}.{name}", "in (0, 10]", value)


def _check_payload(p: Payload, what: str) -> None:
    _require(0.0 < p.mass <= 100.0, f"{what}.mass", "in (0, 100] kg", p.mass)
    _require(math.hypot(*p.offset) <= 1.0, f"{what}.offset", "within 1 m of the trunk origin", list(p.offset))


def _check_friction(p: Friction, what: str) -> None:
    _require(0.0 < p.coefficient <= 5.0, f"{what}.coefficient", "in (0, 5]", p.coefficient)


def _check_sensor_noise(p: SensorNoise, what: str) -> None:
    for f in fields(p):
        value = getattr(p, f.name)
        if f.name.endswith("_sigma"):
            _require(value >= 0.0, f"{what}.{f.name}", ">= 0", value)
    _require(abs(p.attitude_bias) <= 0.5, f"{what}.attitude_bias", "a small rotation, |bias| <= 0.5 rad",
             p.attitude_bias)
    _require(p.attitude_sigma <= 0.5, f"{what}.attitude_sigma", "a small rotation, <= 0.5 rad", p.attitude_sigma)


def _check_latency(p: Latency, what: str) -> None:
    _require(0 <= p.steps <= 10_000, f"{what}.steps", "an integer in [0, 10000] plant steps", p.steps)


def _check_slope(p: Slope, what: str) -> None:
    _require(abs(p.degrees) < 45.0, f"{what}.degrees", "in (-45, 45) degrees", p.degrees)


def _check_step(p: Step, what: str) -> None:
    _require(p.height != 0.0 and abs(p.height) <= 0.5, f"{what}.height", "non-zero, within [-0.5, 0.5] m", p.height)
    _require(abs(p.position) <= 100.0, f"{what}.position", "within [-100, 100] m", p.position)


def _check_rough(p: Rough, what: str) -> None:
    _require(0.0 < p.amplitude <= 0.2, f"{what}.amplitude", "in (0, 0.2] m", p.amplitude)
    _require(0.05 <= p.wavelength <= 10.0, f"{what}.wavelength", "in [0.05, 10] m", p.wavelength)
    _require(p.seed >= 0, f"{what}.seed", ">= 0", p.seed)


def _check_random_commands(p: RandomCommands, what: str) -> None:
    lo, hi = p.interval
    _require(0.0 < lo <= hi, f"{what}.interval", "[min, max] s with 0 < min <= max", list(p.interval))
    _require(0.0 < p.ramp <= lo, f"{what}.ramp", f"in (0, interval min = {lo:g}] s", p.ramp)
    for name in ("vx", "vy", "wz"):
        bounds = getattr(p, name)
        if bounds is not None:
            _require(bounds[0] <= bounds[1], f"{what}.{name}", "[min, max] with min <= max", list(bounds))


def _check_data(p: MotionData, what: str) -> None:
    _require(p.mocap_dir is not None or p.manifest is not None, what, "given at least one of mocap_dir, manifest",
             {})


_CHECK = {
    "push": _check_push, "model": _check_model, "payload": _check_payload, "friction": _check_friction,
    "sensor_noise": _check_sensor_noise, "latency": _check_latency, "slope": _check_slope, "step": _check_step,
    "rough": _check_rough, "random_commands": _check_random_commands, "data": _check_data,
}


def load_perturbation_file(path) -> Perturbations:
    """The `[[perturbation]]` tables of a TOML file (its only key)."""
    from pathlib import Path

    from .toml_file import read_toml

    path = Path(path).expanduser()
    if not path.is_file():
        raise PerturbationError(f"perturbation file not found: {path}")
    data = read_toml(path, PerturbationError)
    unknown = sorted(set(data) - {"perturbation"})
    if unknown:
        raise PerturbationError(f"{path}: unknown key(s) {', '.join(unknown)} (a perturbation file holds "
                                f"[[perturbation]] tables only)")
    return parse_perturbations(data.get("perturbation", []), str(path))
