"""The keyboard -> velocity command mapping of `gaits-cosim --viewer` (keymap.py).

Pure functions; the limits come from the packed FMU's modelDescription (the `archive` fixture),
and one test builds its own limits so the clamping is checked against known numbers.
"""

from __future__ import annotations

import pytest

from animal_gaits_verify import keymap
from animal_gaits_verify.fmu import Command
from animal_gaits_verify.keymap import (KEY_COMMA, KEY_DOWN, KEY_HOME, KEY_LEFT, KEY_PERIOD, KEY_RIGHT, KEY_UP,
                                        VX_STEP, VY_STEP, WZ_STEP, CommandLimits, apply_key)

# Small limits (not the FMU's) so that a few presses reach them.
LIMITS = CommandLimits(lo=Command(-0.25, -0.15, -0.5), hi=Command(0.35, 0.15, 0.5))


def press(keys, command=Command(), limits=LIMITS) -> Command:
    for key in keys:
        command = apply_key(key, command, limits)
    return command


def test_key_codes_are_glfw_codes():
    glfw = pytest.importorskip("glfw")  # the pinned lock installs it (mujoco.viewer needs it)
    assert (KEY_UP, KEY_DOWN, KEY_LEFT, KEY_RIGHT, KEY_HOME, KEY_COMMA, KEY_PERIOD) == (
        glfw.KEY_UP, glfw.KEY_DOWN, glfw.KEY_LEFT, glfw.KEY_RIGHT, glfw.KEY_HOME, glfw.KEY_COMMA, glfw.KEY_PERIOD)


def test_each_key_steps_its_own_field_with_the_fmu_sign_conventions():
    assert press([KEY_UP]) == Command(VX_STEP, 0, 0)
    assert press([KEY_DOWN]) == Command(-VX_STEP, 0, 0)
    assert press([KEY_LEFT]) == Command(0, VY_STEP, 0)       # +vy is to the left
    assert press([KEY_RIGHT]) == Command(0, -VY_STEP, 0)
    assert press([KEY_COMMA]) == Command(0, 0, WZ_STEP)      # "<": counter-clockwise, +wz
    assert press([KEY_PERIOD]) == Command(0, 0, -WZ_STEP)


def test_repeated_presses_land_on_multiples_of_the_step():
    assert press([KEY_UP] * 3) == Command(0.3, 0, 0)         # not 0.30000000000000004
    assert press([KEY_UP] * 3 + [KEY_DOWN]) == Command(0.2, 0, 0)


def test_steps_clamp_to_the_limits_and_come_back():
    assert press([KEY_UP] * 10).vx == 0.35
    assert press([KEY_DOWN] * 10).vx == -0.25
    assert press([KEY_LEFT] * 10).vy == 0.15
    assert press([KEY_PERIOD] * 10).wz == -0.5
    # From the limit, one press the other way leaves it.
    assert press([KEY_UP] * 10 + [KEY_DOWN]).vx == pytest.approx(0.35 - VX_STEP)


def test_home_zeroes_and_unbound_keys_change_nothing():
    moving = press([KEY_UP, KEY_LEFT, KEY_COMMA])
    assert moving == Command(VX_STEP, VY_STEP, WZ_STEP)
    assert apply_key(KEY_HOME, moving, LIMITS) == Command()
    for unbound in (32, 65, 48, 259, 290):  # Space, A, 0, Backspace, F1: the viewer's own keys
        assert apply_key(unbound, moving, LIMITS) is moving


def test_limits_are_the_fmu_model_description_ranges(archive):
    limits = CommandLimits.from_archive(archive)
    for field, name in keymap.FIELD_VARIABLES.items():
        v = archive.variables[name]
        assert getattr(limits.lo, field) == float(v.min) < 0 < getattr(limits.hi, field) == float(v.max)
    top = press([KEY_UP] * 100, limits=limits)
    assert top.vx == float(archive.variables["cmd.vx"].max)
    assert press([KEY_COMMA] * 100, limits=limits).wz == float(archive.variables["cmd.wz"].max)


def test_overlay_shows_every_field_with_value_unit_and_range():
    labels, values = keymap.overlay_text(Command(0.3, -0.1, 0.2), LIMITS)
    assert labels.splitlines() == ["cmd.vx", "cmd.vy", "cmd.wz"]
    lines = values.splitlines()
    assert lines[0].startswith("+0.30 m/s") and "[-0.25, 0.35]" in lines[0]
    assert lines[1].startswith("-0.10 m/s")
    assert lines[2].startswith("+0.20 rad/s")
    keys, actions = keymap.help_text()
    assert len(keys.splitlines()) == len(actions.splitlines()) == len(keymap.KEY_HELP)
