"""Render a run of the robot with MuJoCo's offscreen renderer: an MP4 and a PNG image strip.

    files = render_run("aliengo", qpos, dt, Path("out/video"))   # [run.mp4, strip.png]

    gaits-video --csv out/cosim/aliengo-mujoco/cosim.csv --robot aliengo --out out/video

`qpos` rows are the project's configuration q (conventions.py): [x, y, z, qw, qx, qy, qz, 12 joint
angles FR, FL, RR, RL x hip, thigh, calf], one row every `dt` seconds. The robot is the MuJoCo
plant's model (plants/mujoco.py: the same URDF import and floor the co-simulation runs on), posed
at each row; the camera follows the trunk (render_scene.py).

OpenGL without a display: the first of these that can make a context is used, unless MUJOCO_GL
names one (then only that one is tried):
  egl     Mesa's EGL with its software rasterizer llvmpipe, no X server or GPU needed
          (Debian: libegl1, libegl-mesa0, libgl1-mesa-dri; `make render-deps`)
  osmesa  Mesa's OSMesa software off-screen library (Debian: libosmesa6; not installed here)
  glfw    a hidden window on $DISPLAY
Where none can, RenderUnavailable says why for each. One process keeps the first backend that
worked (PyOpenGL binds one platform per process).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

from . import conventions, paths

VIDEO_FPS = 30              # frames per second of the MP4 (rows are subsampled to it)
STRIP_FRAMES = 8            # frames in the image strip, evenly spaced over the run
STRIP_COLUMNS = 4           # the strip is STRIP_FRAMES / STRIP_COLUMNS rows of this many frames
FRAME_WIDTH, FRAME_HEIGHT = 640, 480  # pixels (multiples of 16, as H.264 macroblocks want)
STRIP_SCALE = 0.5           # strip frames are this fraction of the video frame size
MAX_SCENE_GEOMS = 2000      # the robot (<= 22 geoms) plus the floor grid (render_scene: 66 lines), with room
MP4_QUALITY = 7             # imageio-ffmpeg's 0..10 scale; ~0.4 MB per second of 640x480 walking (measured)

BACKENDS = ("egl", "osmesa", "glfw")


class RenderUnavailable(RuntimeError):
    """No OpenGL backend can make a context on this machine (the message says why for each)."""


class RenderInputError(ValueError):
    """Bad qpos, dt, CSV or robot: a user-facing one-line message."""


_backend_in_use: str | None = None


def _context_class(backend: str):
    """The GLContext class of a MuJoCo backend module (importing it selects PyOpenGL's platform)."""
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend == "glfw":
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise RuntimeError("no DISPLAY")
        from mujoco.glfw import GLContext
    else:
        raise RuntimeError(f"unknown backend (choose from {', '.join(BACKENDS)})")
    return GLContext


def open_gl_context(width: int, height: int):
    """(backend name, current GLContext) from the first backend that works; raises RenderUnavailable."""
    global _backend_in_use
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    candidates = [_backend_in_use] if _backend_in_use else [requested] if requested else list(BACKENDS)
    reasons = []
    for backend in candidates:
        # MuJoCo's egl and osmesa modules set PYOPENGL_PLATFORM for PyOpenGL, which reads it once,
        # at its import. Put it back afterwards, so that the next candidate can be tried and child
        # processes (a viewer, another renderer) do not inherit this process's choice.
        platform_before = os.environ.get("PYOPENGL_PLATFORM")
        try:
            context = _context_class(backend)(width, height)
            context.make_current()
        except Exception as err:  # an ImportError, OSError or GL error: all mean "not here"
            reasons.append(f"{backend}: {type(err).__name__}: {err}".strip())
            continue
        finally:
            if platform_before is None:
                os.environ.pop("PYOPENGL_PLATFORM", None)
            else:
                os.environ["PYOPENGL_PLATFORM"] = platform_before
        _backend_in_use = backend
        return backend, context
    how = "MUJOCO_GL=" + requested if requested and not _backend_in_use else ", ".join(candidates)
    raise RenderUnavailable(f"no OpenGL backend could make a context ({how} tried): " + "; ".join(reasons)
                            + ". Install Mesa's EGL (`make render-deps`) or set MUJOCO_GL.")


class OffscreenRenderer:
    """Offscreen frames of one MuJoCo model: an OpenGL context, an MjrContext with an offscreen
    buffer of the frame size, and a scene with the tracking camera and the floor grid."""

    def __init__(self, model, trunk_body: int, width: int = FRAME_WIDTH, height: int = FRAME_HEIGHT):
        import mujoco

        from . import render_scene

        self._mj = mujoco
        self.model, self.width, self.height = model, int(width), int(height)
        # The offscreen buffer is sized from the model's visual settings: make it fit the frame.
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), self.width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), self.height)
        self.backend, self._gl = open_gl_context(self.width, self.height)
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scene = mujoco.MjvScene(model, maxgeom=MAX_SCENE_GEOMS)
        self._option = mujoco.MjvOption()
        self._perturb = mujoco.MjvPerturb()
        self.camera = mujoco.MjvCamera()
        render_scene.paint(model)
        render_scene.tracking_camera(self.camera, model, trunk_body)
        self._trunk = int(trunk_body)
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._add_grid = render_scene.add_floor_grid

    def render(self, data) -> np.ndarray:
        """The current frame of `data` (kinematics already computed), (height, width, 3) uint8, top row first."""
        mj = self._mj
        self._gl.make_current()
        mj.mjv_updateScene(self.model, data, self._option, self._perturb, self.camera,
                           mj.mjtCatBit.mjCAT_ALL, self._scene)
        self._add_grid(self._scene, data.xpos[self._trunk])
        mj.mjr_render(self._rect, self._scene, self._con)
        mj.mjr_readPixels(self._rgb, None, self._rect, self._con)
        return np.flipud(self._rgb).copy()  # OpenGL's first row is the bottom one

    def close(self) -> None:
        if self._con is not None:
            self._gl.make_current()
            self._con.free()
            self._con = None
            self._gl.free()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def frame_rows(n_rows: int, dt: float, fps: float) -> np.ndarray:
    """Indices of the rows shown at `fps`: the row nearest to each frame time k / fps before the
    end of the run (n_rows * dt; the 1e-9 keeps a frame time that only rounding puts at the end out)."""
    duration = n_rows * dt
    times = np.arange(int(np.floor(duration * fps - 1e-9)) + 1) / fps
    return np.unique(np.minimum(np.rint(times / dt).astype(int), n_rows - 1))


def strip_rows(n_rows: int, count: int = STRIP_FRAMES) -> np.ndarray:
    """`count` row indices evenly spaced from the first row to the last."""
    return np.unique(np.rint(np.linspace(0, n_rows - 1, count)).astype(int))


def check_inputs(qpos, dt: float) -> np.ndarray:
    qpos = np.asarray(qpos, dtype=float)
    if qpos.ndim != 2 or qpos.shape[1] != conventions.NQ or len(qpos) == 0:
        raise RenderInputError(f"qpos must be (N, {conventions.NQ}) rows [x, y, z, qw, qx, qy, qz, 12 joint angles]; "
                               f"got shape {qpos.shape}")
    if not np.all(np.isfinite(qpos)):
        raise RenderInputError("qpos has non-finite values")
    if not (np.isfinite(dt) and dt > 0):
        raise RenderInputError(f"dt must be a positive number of seconds, got {dt}")
    return qpos


def label_frame(image, text: str):
    """A PIL image of the frame with `text` in its top-left corner (white on a dark box)."""
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(image)
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=max(12, img.height // 16))
    box = draw.textbbox((6, 4), text, font=font)
    draw.rectangle((box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3), fill=(20, 20, 20))
    draw.text((6, 4), text, fill=(255, 255, 255), font=font)
    return img


def write_strip(frames: list[tuple[float, np.ndarray]], path: Path, columns: int = STRIP_COLUMNS) -> Path:
    """The (time, frame) pairs as one PNG grid, each frame labelled with its time."""
    from PIL import Image

    tiles = []
    for t, frame in frames:
        tile = label_frame(frame, f"t = {t:.2f} s")
        w, h = tile.size
        tiles.append(tile.resize((int(w * STRIP_SCALE), int(h * STRIP_SCALE)), Image.LANCZOS))
    tw, th = tiles[0].size
    columns = min(columns, len(tiles))
    rows = -(-len(tiles) // columns)
    sheet = Image.new("RGB", (columns * tw, rows * th), (255, 255, 255))
    for i, tile in enumerate(tiles):
        sheet.paste(tile, ((i % columns) * tw, (i // columns) * th))
    sheet.save(path)
    return path


def render_run(robot: str, qpos: np.ndarray, dt: float, out_dir: Path, *, fps: float = VIDEO_FPS,
               strip_frames: int = STRIP_FRAMES, width: int = FRAME_WIDTH, height: int = FRAME_HEIGHT,
               mp4: bool = True, progress: bool = False) -> list[Path]:
    """Render `qpos` (rows every `dt` s) of `robot` to out_dir/run.mp4 (`mp4`) and out_dir/strip.png.

    Raises RenderUnavailable where no OpenGL backend exists, RenderInputError on bad input."""
    from tqdm import tqdm

    from .plants.mujoco import MujocoPlant

    qpos = check_inputs(qpos, dt)
    try:
        import mujoco  # noqa: F401  (with MUJOCO_GL set, this import loads that backend already)
    except Exception as err:
        raise RenderUnavailable(f"importing mujoco with MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} failed: "
                                f"{type(err).__name__}: {err}") from None
    try:
        plant = MujocoPlant(robot, dt)
    except paths.MissingRobotError as err:
        raise RenderInputError(str(err)) from None
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    video_rows = frame_rows(len(qpos), dt, fps) if mp4 else np.array([], dtype=int)
    strip = set(strip_rows(len(qpos), strip_frames).tolist())
    rows = sorted(set(video_rows.tolist()) | strip)
    in_video = set(video_rows.tolist())
    at_rest = np.zeros(conventions.NV)  # velocities do not show in a picture
    files, strip_images = [], []
    writer = None
    with OffscreenRenderer(plant.model, plant.trunk_body, width, height) as renderer:
        try:
            if mp4:
                import imageio_ffmpeg

                files.append(out_dir / "run.mp4")
                writer = imageio_ffmpeg.write_frames(str(files[-1]), (renderer.width, renderer.height), fps=fps,
                                                     codec="libx264", quality=MP4_QUALITY, macro_block_size=16)
                writer.send(None)  # start ffmpeg
            for i in tqdm(rows, desc=f"render {plant.robot}", unit="frame", disable=not progress, leave=False):
                plant.set_state(qpos[i], at_rest)
                frame = renderer.render(plant.data)
                if writer is not None and i in in_video:
                    writer.send(frame)
                if i in strip:
                    strip_images.append((i * dt, frame))
        finally:
            if writer is not None:
                writer.close()
    files.append(write_strip(strip_images, out_dir / "strip.png"))
    return files


# ---- the cosim CSV and the CLI ------------------------------------------------------------------

QPOS_COLUMNS = ([f"base.p[{k}]" for k in range(1, 4)] + [f"base.quat[{k}]" for k in range(1, 5)]
                + [f"q[{k}]" for k in range(1, 13)])


def qpos_from_cosim_csv(path: Path) -> tuple[np.ndarray, float]:
    """(qpos rows, dt) from a `gaits-cosim` cosim.csv: its FMU input columns base.p, base.quat, q."""
    path = Path(path)
    if not path.is_file():
        raise RenderInputError(f"no such CSV: {path}")
    with path.open() as f:
        header = f.readline().strip().split(",")
    missing = [c for c in ["time", *QPOS_COLUMNS] if c not in header]
    if missing:
        raise RenderInputError(f"{path} is not a gaits-cosim CSV: no column {', '.join(missing[:3])}"
                               + (" ..." if len(missing) > 3 else ""))
    columns = [header.index(c) for c in ["time", *QPOS_COLUMNS]]
    table = np.loadtxt(path, delimiter=",", skiprows=1, usecols=columns, ndmin=2)
    if len(table) < 2:
        raise RenderInputError(f"{path} has {len(table)} rows: need at least 2 to know the time step")
    steps = np.diff(table[:, 0])
    dt = float(np.median(steps))
    if not (dt > 0 and np.allclose(steps, dt, rtol=1e-6, atol=1e-12)):
        raise RenderInputError(f"{path}: the time column is not uniformly spaced")
    return table[:, 1:], dt


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gaits-video",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Render a gaits-cosim run (its cosim.csv: base.p, base.quat and q inputs of the FMU) with\n"
                    "MuJoCo's offscreen renderer, camera following the trunk: run.mp4 and strip.png (frames\n"
                    f"evenly spaced over the run). OpenGL: the first of {', '.join(BACKENDS)} that works, or\n"
                    "$MUJOCO_GL. Exit status: 0 done, 2 bad arguments or files, 3 no OpenGL backend.",
        epilog="example:\n  gaits-video --csv out/cosim/aliengo-mujoco/cosim.csv --robot aliengo --out out/video",
    )
    parser.add_argument("--csv", required=True, help="a gaits-cosim cosim.csv")
    parser.add_argument("--robot", required=True, help="robot of robots/ the run is of: a1, aliengo or laikago")
    parser.add_argument("--out", default=None, help="output folder (default: the CSV's folder)")
    parser.add_argument("--fps", type=float, default=VIDEO_FPS, help=f"video frame rate (default {VIDEO_FPS})")
    parser.add_argument("--strip-frames", type=int, default=STRIP_FRAMES,
                        help=f"frames in strip.png (default {STRIP_FRAMES})")
    parser.add_argument("--size", default=f"{FRAME_WIDTH}x{FRAME_HEIGHT}", help="frame WIDTHxHEIGHT in pixels, "
                        f"multiples of 16 (default {FRAME_WIDTH}x{FRAME_HEIGHT})")
    parser.add_argument("--no-mp4", action="store_true", help="write strip.png only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise RenderInputError(f"bad --size {text!r}: expected WIDTHxHEIGHT, e.g. 640x480") from None
    if w <= 0 or h <= 0 or w % 16 or h % 16:
        raise RenderInputError(f"bad --size {text!r}: width and height must be positive multiples of 16")
    return w, h


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if not (np.isfinite(args.fps) and args.fps > 0):
            raise RenderInputError(f"bad --fps {args.fps}: must be positive")
        if args.strip_frames < 1:
            raise RenderInputError(f"bad --strip-frames {args.strip_frames}: must be at least 1")
        width, height = parse_size(args.size)
        qpos, dt = qpos_from_cosim_csv(Path(args.csv))
        out_dir = Path(args.out) if args.out else Path(args.csv).parent
        files = render_run(args.robot, qpos, dt, out_dir, fps=args.fps, strip_frames=args.strip_frames,
                           width=width, height=height, mp4=not args.no_mp4, progress=not args.quiet)
    except RenderInputError as err:
        print(f"gaits-video: error: {err}", file=sys.stderr)
        return 2
    except RenderUnavailable as err:
        print(f"gaits-video: cannot render: {err}", file=sys.stderr)
        return 3
    print(f"rendered {len(qpos)} rows ({len(qpos) * dt:.2f} s) with OpenGL backend {_backend_in_use}: "
          + ", ".join(str(f) for f in files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
