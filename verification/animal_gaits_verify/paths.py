"""Where things are: the repo root, the robot descriptions and the Rust binary.

Everything is located relative to this file, so the package works from any working directory
as long as it is used from the repo checkout (``pip install -e verification``).
"""

from __future__ import annotations

import os
from pathlib import Path

# verification/animal_gaits_verify/paths.py -> parents[2] is the repo root.
REPO_ROOT = Path(__file__).resolve().parents[2]
ROBOTS_DIR = REPO_ROOT / "robots"
REPORT_DIR = REPO_ROOT / "target" / "verification"
DEFAULT_BINARY = REPO_ROOT / "target" / "release" / "gaits"
ROBOT_NAMES = ("a1", "aliengo", "laikago")
# The MANN dog clips (research-only licence): read in place from ../shared, never copied here.
MANN_DIR = REPO_ROOT.parent / "shared" / "mocap" / "mann-dog"
MANN_MANIFEST = REPO_ROOT.parent / "shared" / "mocap" / "manifest.csv"


class MissingBinaryError(FileNotFoundError):
    """The Rust `gaits` binary is not built (or GAITS_BIN points nowhere)."""


class MissingRobotError(FileNotFoundError):
    """A robot URDF is not where it should be."""


def gaits_binary() -> Path:
    """Path of the Rust `gaits` binary: $GAITS_BIN if set, else <repo>/target/release/gaits.

    Raises MissingBinaryError with the build command if the file does not exist.
    """
    env = os.environ.get("GAITS_BIN")
    path = Path(env).expanduser().resolve() if env else DEFAULT_BINARY
    if not path.is_file():
        source = "GAITS_BIN" if env else "the default location"
        raise MissingBinaryError(
            f"Rust binary not found at {path} ({source}). "
            f"Build it with `cargo build --release` in {REPO_ROOT}, or set GAITS_BIN."
        )
    return path


def robots_dir() -> Path:
    """<repo>/robots, unless $GAITS_ROBOTS_DIR overrides it (used to try candidate URDFs)."""
    env = os.environ.get("GAITS_ROBOTS_DIR")
    return Path(env).expanduser().resolve() if env else ROBOTS_DIR


def robot_urdf(robot: str) -> Path:
    """URDF of a robot given by name (resolved in robots_dir()) or by a path ending in .urdf."""
    path = Path(robot).expanduser().resolve() if robot.endswith(".urdf") else robots_dir() / f"{robot}.urdf"
    if not path.is_file():
        raise MissingRobotError(f"robot URDF not found: {path}")
    return path


def robot_name(robot: str) -> str:
    """The short name of a robot given by name or path (a1, aliengo, ...)."""
    return Path(robot).stem if robot.endswith(".urdf") else robot


def research_output_error(out: Path, what: str) -> str | None:
    """Files derived from the research-only motion capture (../shared/mocap) may sit inside the
    repository only under target/, which git ignores: the message refusing `out` for `what`, or
    None where `out` may be written."""
    out = Path(out).resolve()
    root = REPO_ROOT.resolve()
    if out.is_relative_to(root) and not out.is_relative_to(root / "target"):
        return (f"--out {out}: inside the repository {what} go under target/ only "
                "(derived from research-only motion capture)")
    return None
