"""Keyboard -> velocity command, for `gaits-cosim --viewer`.

    limits = CommandLimits.from_archive(archive)     # the FMU's min/max of cmd.vx, cmd.vy, cmd.wz
    command = apply_key(KEY_UP, Command(), limits)   # Command(vx=VX_STEP)

Keys are GLFW key codes, as MuJoCo's viewer passes them to `key_callback` (it calls it on key
press, with the code only: no modifiers, no release). The bindings:

    Up / Down        forward speed cmd.vx  +/- VX_STEP   (m/s)
    Left / Right     sideways speed cmd.vy +/- VY_STEP   (m/s; the FMU's +vy is to the LEFT)
    ,  /  .          turning rate cmd.wz   +/- WZ_STEP   (rad/s; "<" turns left = counter-clockwise)
    Home             zero command

The keys were chosen because MuJoCo's viewer binds none of them itself (its letters and digits
toggle rendering flags and geom groups, Space pauses, Backspace resets the simulation).
Every other key leaves the command as it is. Each result is clamped to the FMU's range.
"""

from __future__ import annotations

from dataclasses import dataclass

from .fmu import Command

# GLFW key codes (GLFW/glfw3.h; the `glfw` package's KEY_* constants, which test_keymap checks).
KEY_RIGHT = 262
KEY_LEFT = 263
KEY_DOWN = 264
KEY_UP = 265
KEY_HOME = 268
KEY_COMMA = 44
KEY_PERIOD = 46

# Steps per key press: ten presses from standing reach 1 m/s and 2 rad/s, and a press changes
# the trot's speed by an amount that is visible in the viewer within a stride.
VX_STEP = 0.1   # m/s
VY_STEP = 0.1   # m/s
WZ_STEP = 0.2   # rad/s

# Commands are rounded to this after each step, so that repeated presses land on multiples of the
# step (0.1 + 0.1 + 0.1 is 0.30000000000000004 in floating point) and the overlay shows them clean.
COMMAND_RESOLUTION_DIGITS = 9

# key -> (command field, signed step); KEY_HOME is handled apart (it zeroes every field).
KEY_STEPS: dict[int, tuple[str, float]] = {
    KEY_UP: ("vx", +VX_STEP),
    KEY_DOWN: ("vx", -VX_STEP),
    KEY_LEFT: ("vy", +VY_STEP),
    KEY_RIGHT: ("vy", -VY_STEP),
    KEY_COMMA: ("wz", +WZ_STEP),
    KEY_PERIOD: ("wz", -WZ_STEP),
}

KEY_HELP = (
    ("Up / Down", f"forward speed +/- {VX_STEP:g} m/s"),
    ("Left / Right", f"sideways speed +/- {VY_STEP:g} m/s"),
    (", / .", f"turn left / right {WZ_STEP:g} rad/s"),
    ("Home", "stop (zero command)"),
)

# The FMU's input variable of each command field.
FIELD_VARIABLES = {"vx": "cmd.vx", "vy": "cmd.vy", "wz": "cmd.wz"}


@dataclass(frozen=True)
class CommandLimits:
    """The closed range [lo, hi] of each command field, with its unit."""

    lo: Command
    hi: Command
    units: tuple[str, str, str] = ("m/s", "m/s", "rad/s")

    @classmethod
    def from_archive(cls, archive) -> "CommandLimits":
        """The min/max the FMU's modelDescription declares for cmd.vx, cmd.vy and cmd.wz."""
        lo, hi, units = {}, {}, []
        for field, name in FIELD_VARIABLES.items():
            v = archive.variables[name]
            if v.min is None or v.max is None:
                raise ValueError(f"the FMU declares no min/max for {name}: the keyboard cannot clamp it")
            lo[field], hi[field] = float(v.min), float(v.max)
            units.append(v.unit or "")
        return cls(Command(**lo), Command(**hi), tuple(units))

    def clamp(self, command: Command) -> Command:
        return Command(*(min(max(getattr(command, f), getattr(self.lo, f)), getattr(self.hi, f))
                         for f in FIELD_VARIABLES))


def apply_key(key: int, command: Command, limits: CommandLimits) -> Command:
    """The command after pressing `key` (a GLFW key code); unbound keys return `command` itself."""
    if key == KEY_HOME:
        return Command()
    if key not in KEY_STEPS:
        return command
    field, step = KEY_STEPS[key]
    values = {f: getattr(command, f) for f in FIELD_VARIABLES}
    values[field] = round(values[field] + step, COMMAND_RESOLUTION_DIGITS)
    return limits.clamp(Command(**values))


def overlay_text(command: Command, limits: CommandLimits) -> tuple[str, str]:
    """(labels, values): the two columns of the on-screen command box, one line per field."""
    labels, values = [], []
    for (field, name), unit in zip(FIELD_VARIABLES.items(), limits.units):
        labels.append(name)
        values.append(f"{getattr(command, field):+.2f} {unit}  "
                      f"[{getattr(limits.lo, field):g}, {getattr(limits.hi, field):g}]")
    return "\n".join(labels), "\n".join(values)


def help_text() -> tuple[str, str]:
    """(keys, actions): the two columns of the key help box."""
    return "\n".join(k for k, _ in KEY_HELP), "\n".join(a for _, a in KEY_HELP)
