"""`gaits-cosim --viewer`: the co-simulation in MuJoCo's interactive viewer, steered from the keyboard.

    gaits-cosim --viewer --robot aliengo            # until the window is closed

The loop is gaits-cosim's (cosim.py): each communication step h the plant's sensors go to the FMU,
fmi2DoStep(t, h), and its torques act on the MuJoCo plant over [t, t + h]. The viewer is
`mujoco.viewer.launch_passive` on the plant's own model and data: it draws and takes input in its
own thread, this loop steps and calls `sync()` about SYNC_RATE times a second (wall clock).

Pacing: simulated time is kept at or behind wall-clock time (sleeping when ahead); when the FMU and
the plant are slower than real time the run goes as fast as it can. The real-time factor
(simulated / wall-clock seconds) is shown on screen and printed at the end.

Keys (keymap.py): the viewer calls `key_callback` with the GLFW key code on each press; the new
command is applied from the next step on. The command, time and real-time factor are shown with
the viewer's `set_texts` overlay (mujoco 3.3+), the key help in the bottom-left corner.

Screenshot (`--screenshot PATH --screenshot-after S`): when simulated time reaches S the loop stops
stepping, lets the viewer draw that state, and captures the X screen the viewer is on with Pillow's
ImageGrab (XCB), cropped to the viewer's window: the real window contents, overlay text included,
not a re-render. The passive viewer has no read-pixels API, and its GL context lives in its own
thread. The window is MuJoCo's choice, 2/3 of the screen in each dimension (853x533 on a 1280x800
screen), and its place is the window manager's: x11_window.py finds it on the screen by this
process's id, so the image is the view whatever the screen's size (a capture of the whole screen
was the view in its top-left corner and black around it under Xvfb). Where the window cannot be
found the image is the whole screen, and the JSON says so. A JSON file beside it (PATH with suffix
.json) records the time, the command, the window's rectangle on the screen and the viewer's 3D
viewport (in the window's pixels) at that moment.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import keymap, render_scene, x11_window
from .cosim_result import CosimResult, walking_start
from .fmu import INPUT_NAMES, N_TAU, OUTPUT_NAMES, Command, FmuArchive, FmuError, input_vector

SYNC_RATE = 60.0            # viewer syncs per wall-clock second: smooth to the eye, cheap to draw
# Before a screenshot: wall-clock time given to the viewer's thread to draw the synced state (it
# renders at the display's refresh; a few frames at 60 Hz, with margin for a loaded machine).
SCREENSHOT_DRAW_WAIT = 0.5  # s
# After the run: how long to wait for the viewer's thread to close its window.
CLOSE_WAIT = 5.0            # s


class ViewerError(Exception):
    """A user-facing error of the viewer mode (one line, exit status 2)."""


class KeyboardCommand:
    """The current velocity command, changed by key presses from the viewer's thread."""

    def __init__(self, limits: keymap.CommandLimits, initial: Command = Command()):
        self.limits = limits
        self._command = limits.clamp(initial)
        self._lock = threading.Lock()
        self.presses: list[tuple[int, Command]] = []   # (key, command after it), bound keys only

    def on_key(self, key: int) -> None:
        with self._lock:
            new = keymap.apply_key(int(key), self._command, self.limits)
            if new is not self._command:
                self.presses.append((int(key), new))
            self._command = new

    @property
    def command(self) -> Command:
        with self._lock:
            return self._command


@dataclass
class ViewerRun:
    """What a viewer session did: enough for gaits-cosim's CSV and summary when --out is given."""

    robot: str
    step_size: float
    sim_time: float = 0.0
    wall_time: float = 0.0
    closed_by_user: bool = False
    failure: str | None = None
    screenshot: Path | None = None
    presses: list = field(default_factory=list)
    time: list = field(default_factory=list)
    inputs: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    plant_columns: dict = field(default_factory=dict)

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("nan")


def x_display() -> str:
    """The X display the viewer opens on; raises ViewerError without a usable one.

    GLFW is initialized here, in this thread, to find out: the viewer's thread initializes it
    again (a no-op then), and where that fails MuJoCo's error handler would end the process."""
    import glfw

    display = os.environ.get("DISPLAY", "")
    if not display:
        raise ViewerError("--viewer needs a display: DISPLAY is not set (headless: run under `xvfb-run -a`)")
    reporting, glfw.ERROR_REPORTING = glfw.ERROR_REPORTING, "raise"
    try:
        if not glfw.init():
            raise ViewerError(f"--viewer cannot use the display {display!r}: GLFW could not initialize")
    except glfw.GLFWError as err:
        raise ViewerError(f"--viewer cannot use the display {display!r}: {err}") from None
    finally:
        glfw.ERROR_REPORTING = reporting
    return display


def screen_capture(display: str, path: Path, info: dict) -> Path:
    """This process's window on the X screen (the whole screen where it is not found) as PNG at
    `path`, and `info` as JSON beside it."""
    from PIL import ImageGrab

    screen = ImageGrab.grab(xdisplay=display)
    window = x11_window.window_rect(display)
    if window is None:
        print(f"gaits-cosim --viewer: the viewer's window was not found on {display}: the screenshot is the whole "
              "screen", file=sys.stderr)
        image, capture = screen, "X screen via Pillow ImageGrab (XCB); the viewer's window not found"
    else:
        x, y, width, height = window
        image = screen.crop((x, y, x + width, y + height))
        capture = "the viewer's window on the X screen via Pillow ImageGrab (XCB)"
    path.parent.mkdir(parents=True, exist_ok=True)
    image.save(path)
    path.with_suffix(".json").write_text(json.dumps({
        **info, "capture": capture, "screen_size": list(screen.size),
        "window": list(window) if window is not None else None, "image_size": list(image.size),
    }, indent=2) + "\n")
    return path


class Overlay:
    """The on-screen text, set from a thread of its own: the viewer's `set_texts` returns only
    once the viewer has drawn a frame (tens of ms with a software renderer), which would hold up
    the simulation loop. The loop calls `update` (cheap); the thread hands the latest texts over."""

    def __init__(self, viewer, keys: KeyboardCommand, gait: str):
        import mujoco

        self._viewer, self._keys, self._gait = viewer, keys, gait
        self._font = mujoco.mjtFontScale.mjFONTSCALE_150
        self._grid = mujoco.mjtGridPos
        self._status = (0.0, float("nan"))
        self._changed = threading.Event()
        self._stop = threading.Event()
        self._shown: list | None = None
        self._thread = threading.Thread(target=self._loop, name="gaits-viewer-overlay", daemon=True)
        self._thread.start()

    def texts(self) -> list:
        t, rtf = self._status
        labels, values = keymap.overlay_text(self._keys.command, self._keys.limits)
        help_keys, help_actions = keymap.help_text()
        return [
            (self._font, self._grid.mjGRID_TOPLEFT, labels, values),
            (self._font, self._grid.mjGRID_TOPRIGHT, "time\nreal time\ngait", f"{t:.2f} s\nx{rtf:.2f}\n{self._gait}"),
            (self._font, self._grid.mjGRID_BOTTOMLEFT, help_keys, help_actions),
        ]

    def update(self, t: float, rtf: float) -> None:
        self._status = (t, rtf)
        self._changed.set()

    def show_now(self) -> None:
        """Set the current texts from the calling thread (blocks until the viewer drew them)."""
        self._viewer.set_texts(self.texts())

    def _loop(self) -> None:
        while not self._stop.is_set():
            if self._changed.wait(0.1):
                self._changed.clear()
                texts = self.texts()
                if texts != self._shown and not self._stop.is_set():
                    self._viewer.set_texts(texts)
                    self._shown = texts

    def close(self) -> None:
        self._stop.set()
        self._thread.join(CLOSE_WAIT)


def run_viewer(robot: str, archive: FmuArchive, *, duration: float | None = None, initial: Command = Command(),
               parameters: dict[str, float] | None = None, strings: dict[str, str] | None = None,
               screenshot: Path | None = None, screenshot_after: float = 0.0, record: bool = False,
               realtime: bool = True) -> ViewerRun:
    """Run the FMU against the MuJoCo plant in the passive viewer until the window is closed or
    `duration` simulated seconds have passed. Raises ViewerError or FmuError (at initialization)."""
    display = x_display()
    import mujoco
    import mujoco.viewer

    from .plants.mujoco import MujocoPlant

    h = archive.step_size
    plant = MujocoPlant(robot, h)
    render_scene.paint(plant.model)
    keys = KeyboardCommand(keymap.CommandLimits.from_archive(archive), initial)
    strings = dict(strings or {})
    gait = strings.get("gait", str(archive.variables["gait"].start))
    run = ViewerRun(robot=plant.robot, step_size=h)
    controller = archive.controller(plant.robot, parameters or {}, instance_name=f"viewer_{plant.robot}", strings=strings)
    try:
        controller.initialize(plant.sensors(), keys.command, start_time=0.0,
                              stop_time=None if duration is None else duration)
        threads_before = set(threading.enumerate())
        viewer = mujoco.viewer.launch_passive(plant.model, plant.data, key_callback=keys.on_key,
                                              show_left_ui=False, show_right_ui=False)
        viewer_threads = [t for t in threading.enumerate() if t not in threads_before]
        overlay = None
        try:
            with viewer.lock():
                render_scene.tracking_camera(viewer.cam, plant.model, plant.trunk_body)
            overlay = Overlay(viewer, keys, gait)
            sync = ViewerSync(viewer, plant, overlay)
            n_steps = None if duration is None else int(round(duration / h))
            n = 0
            start = time.perf_counter()
            paused = 0.0            # wall-clock seconds spent on screenshots, left out of the factor
            next_sync = start
            taken = screenshot is None
            while viewer.is_running() and (n_steps is None or n < n_steps):
                t = n * h
                if not taken and t >= screenshot_after:
                    pause_start = time.perf_counter()
                    rtf = t / max(pause_start - start - paused, 1e-9)
                    sync(t, rtf)
                    overlay.show_now()
                    time.sleep(SCREENSHOT_DRAW_WAIT)
                    run.screenshot = screen_capture(display, Path(screenshot), {
                        "time": t, "command": vars(keys.command), "robot": plant.robot, "gait": gait,
                        "viewport": [viewer.viewport.left, viewer.viewport.bottom, viewer.viewport.width,
                                     viewer.viewport.height] if viewer.viewport is not None else None,
                        "display": display,
                    })
                    taken = True
                    paused += time.perf_counter() - pause_start
                    next_sync = time.perf_counter()
                sensors = plant.sensors()
                command = keys.command
                if record:
                    run.time.append(t)
                    run.inputs.append(input_vector(command, sensors))
                    for key, value in plant.record().items():
                        run.plant_columns.setdefault(key, []).append(value)
                try:
                    out = controller.step(t, h, sensors, command)
                except FmuError as err:
                    run.failure = str(err)
                    if record:  # keep the arrays aligned: the failed step has no outputs
                        run.time.pop(), run.inputs.pop()
                        for column in run.plant_columns.values():
                            column.pop()
                    break
                if record:
                    run.outputs.append(out)
                plant.apply_torques(out[:N_TAU])
                plant.step()
                n += 1
                if n == 1:  # the loop runs: say so (the Xvfb test starts typing on this line)
                    print(f"gaits-cosim --viewer: running {plant.robot} ({gait}); "
                          + "; ".join(f"{k}: {a}" for k, a in keymap.KEY_HELP) + "; close the window to stop",
                          flush=True)
                now = time.perf_counter()
                if realtime:
                    ahead = n * h - (now - start - paused)
                    if ahead > 0:
                        time.sleep(ahead)
                        now = time.perf_counter()
                if now >= next_sync:
                    sync(n * h, n * h / max(now - start - paused, 1e-9))
                    next_sync = now + 1.0 / SYNC_RATE
            run.sim_time = n * h
            run.wall_time = time.perf_counter() - start - paused
            run.closed_by_user = not viewer.is_running()
            if not taken:
                raise ViewerError(f"the run ended at t = {run.sim_time:.3f} s, before --screenshot-after "
                                  f"{screenshot_after:g} s: no screenshot was taken")
        finally:
            if overlay is not None:
                overlay.close()
            viewer.close()
            # Let the viewer's thread free its window and GL context before the process goes on
            # (and, at exit, GLFW's atexit terminate runs): else X reports GLXBadDrawable.
            for thread in viewer_threads:
                thread.join(CLOSE_WAIT)
    finally:
        controller.close()
    run.presses = list(keys.presses)
    return run


class ViewerSync:
    """Hands the simulation's state to the viewer, with the overlay and the floor grid around
    the trunk. The grid is redrawn only when the trunk enters another grid cell, as that takes the
    viewer's lock, which waits for the frame being drawn."""

    def __init__(self, viewer, plant, overlay: Overlay):
        self.viewer, self.plant, self.overlay = viewer, plant, overlay
        self._grid_cell = None

    def __call__(self, t: float, rtf: float) -> None:
        trunk = self.plant.data.xpos[self.plant.trunk_body]
        cell = render_scene.grid_cell(trunk)
        if cell != self._grid_cell:
            with self.viewer.lock():
                self.viewer.user_scn.ngeom = 0
                render_scene.add_floor_grid(self.viewer.user_scn, trunk)
            self._grid_cell = cell
        self.overlay.update(t, rtf)
        self.viewer.sync()


def result_of(run: ViewerRun, archive: FmuArchive, plant_kind: str, parameters: dict[str, float], gait: str):
    """The session as a CosimResult (for cosim.csv and summary.json)."""
    from .plants.mujoco import MujocoPlant

    rise = (parameters or {}).get("stand.rise_time", float(archive.variables["stand.rise_time"].start))
    plant = MujocoPlant(run.robot, run.step_size)
    n = len(run.outputs)
    return CosimResult(
        robot=run.robot, plant=plant_kind, step_size=run.step_size, nominal_base_height=plant.nominal_base_height,
        rise_time=rise, walking_start=walking_start(archive, parameters), time=np.asarray(run.time[:n], dtype=float),
        inputs=np.asarray(run.inputs[:n], dtype=float).reshape(n, len(INPUT_NAMES)),
        outputs=np.asarray(run.outputs, dtype=float).reshape(n, len(OUTPUT_NAMES)),
        plant_columns={k: np.asarray(v[:n], dtype=float) for k, v in run.plant_columns.items()},
        effort_limits=plant.model.actuator_ctrlrange[:, 1].copy(), gait=gait, failure=run.failure,
    )


def add_arguments(parser) -> None:
    """The viewer's flags of gaits-cosim."""
    group = parser.add_argument_group("interactive viewer (--viewer)")
    group.add_argument("--viewer", action="store_true",
                       help="run in MuJoCo's viewer, in real time, steered from the keyboard: "
                            + "; ".join(f"{k}: {a}" for k, a in keymap.KEY_HELP)
                            + ". Runs until the window is closed unless --duration is given; "
                              "--command is the initial command; writes --out only if given")
    group.add_argument("--screenshot", default=None, metavar="PATH",
                       help="with --viewer: save a PNG capture of the viewer's window (and PATH.json) "
                            "at --screenshot-after")
    group.add_argument("--screenshot-after", type=float, default=None, metavar="S",
                       help="simulated time in seconds of the screenshot (default: at the start)")
    group.add_argument("--as-fast-as-possible", action="store_true",
                       help="with --viewer: do not slow down to real time")


def check_flags_need_viewer(args) -> None:
    """Raises ViewerError where a viewer-only flag is given without --viewer."""
    if not args.viewer:
        given = [flag for flag, value in (("--screenshot", args.screenshot), ("--screenshot-after", args.screenshot_after),
                                          ("--as-fast-as-possible", args.as_fast_as_possible or None))
                 if value is not None]
        if given:
            raise ViewerError(f"{', '.join(given)}: only with --viewer")


def main(args, archive: FmuArchive, profile, parameters: dict[str, float], strings: dict[str, str]) -> int:
    """gaits-cosim --viewer, after cosim.main parsed the common arguments (`profile`: the parsed
    --command) and opened the FMU. Raises ViewerError on bad arguments."""
    if args.plant != "mujoco":
        raise ViewerError(f"--viewer shows the MuJoCo plant; --plant {args.plant} cannot be viewed")
    if args.screenshot_after is not None and args.screenshot is None:
        raise ViewerError("--screenshot-after needs --screenshot PATH")
    after = 0.0 if args.screenshot_after is None else args.screenshot_after
    if not (np.isfinite(after) and after >= 0):
        raise ViewerError(f"bad --screenshot-after {args.screenshot_after}: must be >= 0 s")
    if len(profile.times) != 1:
        raise ViewerError("--viewer takes the command from the keyboard: the initial --command is stand or VX,VY,WZ "
                          "(not a ramp or a --scenario)")
    initial = profile.commands[0]
    if args.duration is not None and not (np.isfinite(args.duration) and args.duration > 0):
        raise ViewerError(f"bad --duration {args.duration}: must be a positive number of seconds")
    run = run_viewer(args.robot, archive, duration=args.duration, initial=initial, parameters=parameters,
                     strings=strings, screenshot=Path(args.screenshot) if args.screenshot else None,
                     screenshot_after=after, record=args.out is not None,
                     realtime=not args.as_fast_as_possible)
    print(f"gaits-cosim --viewer: {run.robot}, {run.sim_time:.2f} s simulated in {run.wall_time:.2f} s "
          f"(real-time factor {run.real_time_factor:.2f}{', paced to real time' if not args.as_fast_as_possible else ''}), "
          f"{len(run.presses)} command changes, final command {vars(run.presses[-1][1]) if run.presses else vars(initial)}"
          + (", window closed" if run.closed_by_user else ""))
    if run.screenshot:
        print(f"wrote {run.screenshot} and {run.screenshot.with_suffix('.json')}")
    if args.out is not None and not run.outputs:
        print(f"gaits-cosim --viewer: no step ran: nothing written to {args.out}", file=sys.stderr)
    elif args.out is not None:
        out_dir = Path(args.out)
        out_dir.mkdir(parents=True, exist_ok=True)
        result = result_of(run, archive, args.plant, parameters, strings.get("gait", str(archive.variables["gait"].start)))
        result.write_csv(out_dir / "cosim.csv")
        summary = {**result.summary(), "real_time_factor": run.real_time_factor, "window_closed": run.closed_by_user,
                   "key_presses": [{"key": k, "command": vars(c)} for k, c in run.presses]}
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        print(f"wrote {out_dir / 'cosim.csv'}, {out_dir / 'summary.json'}")
    if run.failure:
        print(f"gaits-cosim: the FMU failed at t = {run.sim_time:.4f} s: {run.failure}", file=sys.stderr)
        return 1
    return 0
