"""Reading the package's TOML files (scenarios, perturbations, sweep grids) with one kind of error:
the file's path and what is wrong with it, raised as the caller's own exception class."""

from __future__ import annotations

import tomllib
from pathlib import Path


def read_toml(path: Path, error: type[Exception]) -> dict:
    """The tables of the TOML file at `path`; raises `error` naming the file if it is not valid
    TOML (or not UTF-8 text)."""
    try:
        return tomllib.loads(Path(path).read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise error(f"{path}: not valid TOML: {err}") from None
