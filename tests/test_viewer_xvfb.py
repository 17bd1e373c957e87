"""`gaits-cosim --viewer` in a real X server: Xvfb, MuJoCo's viewer window, keys typed with xdotool.

The keys go through X, GLFW and the viewer's key_callback like a person's; the test checks that
the command the FMU received changed as they said (cosim.csv, summary.json, the screenshot's
JSON), that the screenshot shows the robot (its painted colours: render_scene.py) and the
command overlay, and that it is the viewer's whole view, at two screen sizes and with the window
moved off the screen's origin. Needs the Debian packages xvfb and xdotool (`make render-deps`) and the packed
FMU; missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import contextlib
import json
import os
import select
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import missing_prerequisite

from animal_gaits_verify import keymap, render_scene

ROBOT = "a1"
# The keys, as xdotool names them, and their GLFW codes: three times faster, once left, once
# turning left.
KEYS = ("Up", "Up", "Up", "Left", "comma")
KEY_CODES = (keymap.KEY_UP, keymap.KEY_UP, keymap.KEY_UP, keymap.KEY_LEFT, keymap.KEY_COMMA)
EXPECTED_COMMAND = {"vx": 3 * keymap.VX_STEP, "vy": keymap.VY_STEP, "wz": keymap.WZ_STEP}
# The keys are typed 0.1 s apart once the loop runs; it is paced to real time (or slower), so by
# SCREENSHOT_AFTER of simulated time they have all arrived.
SCREENSHOT_AFTER = 3.0  # s
SCREEN = (960, 720)
TIMEOUT = 120  # s, for the whole viewer run on a loaded 2-core machine


@contextlib.contextmanager
def xvfb(size: tuple[int, int]):
    """A private Xvfb server with a screen of `size` (width, height); its display name (":N", a
    free number chosen by Xvfb)."""
    for tool in ("Xvfb", "xdotool"):
        if shutil.which(tool) is None:
            missing_prerequisite(f"{tool} not found (Debian packages xvfb, xdotool: `make render-deps`)")
    read_fd, write_fd = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", f"{size[0]}x{size[1]}x24",
                               "-nolisten", "tcp"], pass_fds=(write_fd,), stderr=subprocess.PIPE)
    os.close(write_fd)
    # Xvfb writes the number, then a newline, when it accepts clients; closing the pipe before the
    # newline is written makes it exit ("Cannot write display number").
    text = b""
    while not text.endswith(b"\n"):
        ready, _, _ = select.select([read_fd], [], [], 30)
        chunk = os.read(read_fd, 16) if ready else b""
        if not chunk:
            break
        text += chunk
    os.close(read_fd)
    number = text.decode().strip()
    if not number:
        server.kill()
        pytest.fail(f"Xvfb did not start: {server.stderr.read().decode(errors='replace')[-500:]}")
    try:
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(10)


@pytest.fixture(scope="module")
def xdisplay():
    with xvfb(SCREEN) as display:
        yield display


def viewer_env(display: str | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY")}
    if display:
        env["DISPLAY"] = display
    return env


def cosim(*args) -> list[str]:
    return [sys.executable, "-m", "animal_gaits_verify.cosim", "--robot", ROBOT, *args]


@contextlib.contextmanager
def started_viewer(args: list[str], env: dict[str, str]):
    """The viewer run `cosim(*args)`, yielded once its loop has run its first step (its first line
    says so); killed on the way out if it is still running."""
    run = subprocess.Popen(cosim(*args), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([run.stdout], [], [], TIMEOUT)
        first_line = run.stdout.readline() if ready else ""
        assert "running" in first_line, f"the viewer did not start: {first_line!r}"
        yield run
    finally:
        if run.poll() is None:
            run.kill()


def xdotool(env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["xdotool", *args], env=env, capture_output=True, text=True, timeout=60)


def test_keys_reach_the_fmu_and_the_screenshot_shows_robot_and_command(archive, xdisplay, tmp_path):
    shot, out = tmp_path / "viewer.png", tmp_path / "run"
    env = viewer_env(xdisplay)
    # No --duration: the run lasts until the window is closed (Ctrl+Q, the viewer's Quit) after
    # the screenshot.
    # Type once the loop has run its first step with the initial command.
    with started_viewer(["--viewer", "--screenshot", str(shot), "--screenshot-after", str(SCREENSHOT_AFTER),
                         "--out", str(out)], env) as run:
        typed = xdotool(env, "search", "--sync", "--name", "MuJoCo", "windowfocus", "--sync", "key", "--delay", "100",
                        *KEYS)
        deadline = time.monotonic() + TIMEOUT
        while not shot.with_suffix(".json").exists() and run.poll() is None and time.monotonic() < deadline:
            time.sleep(0.2)
        quit_ = xdotool(env, "search", "--name", "MuJoCo", "windowfocus", "--sync", "key", "ctrl+q")
        stdout, stderr = run.communicate(timeout=TIMEOUT)
    assert typed.returncode == 0, typed.stderr
    assert run.returncode == 0, stderr[-2000:]
    assert quit_.returncode == 0, quit_.stderr
    print(stdout.strip())

    # The command the FMU got: the keys' steps, in order, held to the end.
    summary = json.loads((out / "summary.json").read_text())
    assert [p["key"] for p in summary["key_presses"]] == list(KEY_CODES)
    header = (out / "cosim.csv").read_text().split("\n", 1)[0].split(",")
    table = np.loadtxt(out / "cosim.csv", delimiter=",", skiprows=1)
    commands = table[:, [header.index(f"cmd.{f}") for f in ("vx", "vy", "wz")]]
    changes = np.flatnonzero(np.any(np.diff(commands, axis=0) != 0, axis=1)) + 1
    visited = [tuple(commands[0])] + [tuple(commands[i]) for i in changes]
    # Each key's step, in the order typed, from the initial zero command.
    steps = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0), (3, 1, 0), (3, 1, 1)]
    expected = [(a * keymap.VX_STEP, b * keymap.VY_STEP, c * keymap.WZ_STEP) for a, b, c in steps]
    # The viewer's callback saw every key, in order, and produced each step's command.
    assert [tuple(p["command"].values()) for p in summary["key_presses"]] == [pytest.approx(e) for e in expected[1:]]
    # The FMU got them in that order from the initial command to the last (two keys between two
    # steps of 1/480 s, when the loop waited for the viewer, show as one change).
    position = [min((k for k, e in enumerate(expected) if c == pytest.approx(e)), default=-1) for c in visited]
    assert position[0] == 0 and position[-1] == len(expected) - 1 and -1 not in position, visited
    assert position == sorted(set(position)), visited
    assert tuple(commands[-1]) == pytest.approx(tuple(EXPECTED_COMMAND.values()))
    assert not summary["fell"]
    assert summary["window_closed"] and summary["duration"] >= SCREENSHOT_AFTER
    assert summary["real_time_factor"] <= 1.0 + 1e-3  # paced: never ahead of the wall clock

    # The screenshot: written at the requested time with the command of the keys.
    info = json.loads(shot.with_suffix(".json").read_text())
    assert info["time"] == pytest.approx(SCREENSHOT_AFTER, abs=archive.step_size)
    assert info["command"] == pytest.approx(EXPECTED_COMMAND)
    from PIL import Image

    image = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    assert info["screen_size"] == list(SCREEN)
    assert image.shape[:2] == (info["window"][3], info["window"][2])  # the viewer's window, not the screen
    # Robot pixels: the floor, the grid, the background and the text are grey, black or white;
    # only the robot is painted in saturated colours (orange trunk, blue and red legs).
    saturation = image.max(axis=2) - image.min(axis=2)
    robot_fraction = float(np.mean(saturation > 80))
    _, _, width, height = info["viewport"]
    assert robot_fraction > 0.01, f"robot covers {robot_fraction:.3%} of the screen"
    assert np.mean(np.all(np.abs(image - np.array(render_scene.TRUNK_RGBA[:3]) * 255) < 90, axis=2)) > 0.002
    # The command overlay in the viewport's top-left corner: white text on a dark box.
    corner = image[:height // 6, :width // 3]
    assert np.mean(corner.min(axis=2) > 200) > 0.005, "no overlay text in the top-left corner"


# Two screen sizes, and where the window is moved to on them before the screenshot (Xvfb has no
# window manager: the window opens at the origin, and stays where xdotool puts it).
SHOT_SCREENS = [((1280, 800), (0, 0)), ((1024, 768), (97, 61))]
SHOT_AFTER = 1.0  # s of simulated time, paced to real time: time for xdotool to move the window


@pytest.mark.parametrize("screen, position", SHOT_SCREENS, ids=[f"{w}x{h}" for (w, h), _ in SHOT_SCREENS])
def test_screenshot_is_the_whole_view(archive, screen, position, tmp_path):
    """The screenshot is the viewer's window, wherever it is and whatever the screen's size (the
    window is 2/3 of the screen: a capture of the screen was the view in a corner and black
    around it): the floor reaches the image's right and bottom edges."""
    shot = tmp_path / "viewer.png"
    with xvfb(screen) as display:
        env = viewer_env(display)
        with started_viewer(["--viewer", "--duration", str(SHOT_AFTER + 0.1), "--screenshot", str(shot),
                             "--screenshot-after", str(SHOT_AFTER)], env) as run:
            moved = xdotool(env, "search", "--sync", "--name", "MuJoCo", "windowmove", "--sync", *map(str, position))
            stdout, stderr = run.communicate(timeout=TIMEOUT)
    assert moved.returncode == 0, moved.stderr
    assert run.returncode == 0, stderr[-2000:]
    from PIL import Image

    image = np.asarray(Image.open(shot).convert("RGB"))
    height, width = image.shape[:2]
    # The sky is black, the floor (grey, with the grid) fills the lower part of the view: the
    # right third and the bottom third of the image are scene, and the floor reaches the last
    # column and the last row.
    scene = image.max(axis=2) > 0
    assert scene[:, -width // 3:].mean() > 0.5, f"right third {scene[:, -width // 3:].mean():.0%} non-black"
    assert scene[-height // 3:].mean() > 0.9, f"bottom third {scene[-height // 3:].mean():.0%} non-black"
    assert scene[height // 2:, -1].mean() > 0.9 and scene[-1].mean() > 0.9, "the floor does not reach the edges"
    # It is the window, found where xdotool moved it, and the 3D view fills the window.
    info = json.loads(shot.with_suffix(".json").read_text())
    assert info["screen_size"] == list(screen)
    assert info["window"] == [*position, width, height]
    assert info["viewport"] == [0, 0, width, height]


# (arguments, DISPLAY, the error's text). ":65000" is a display no server serves.
MISUSE = [
    (["--viewer"], None, "needs a display"),
    (["--viewer", "--duration", "1"], ":65000", "cannot use the display"),
    (["--viewer", "--screenshot-after", "1"], None, "--screenshot-after needs --screenshot"),
    (["--viewer", "--command", "ramp"], None, "keyboard"),
    (["--viewer", "--command", "9,0,0"], None, "outside"),
    (["--screenshot", "x.png"], None, "only with --viewer"),
]


def test_viewer_misuse_is_a_one_line_error(archive, tmp_path):
    for args, display, message in MISUSE:
        done = subprocess.run(cosim(*args), env=viewer_env(display), capture_output=True, text=True, timeout=60,
                              cwd=tmp_path)
        assert done.returncode == 2, (args, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], (args, done.stderr)
    assert list(tmp_path.iterdir()) == []  # nothing written (no MUJOCO_LOG.TXT of MuJoCo's error handler)
