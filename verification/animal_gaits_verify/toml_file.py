"""The package's TOML files (scenarios, perturbations, sweep grids): reading them with one kind of
error (the file's path and what is wrong with it, raised as the caller's own exception class), and
writing values back as TOML text (a sweep cell's rerun file, the motion-fold grid)."""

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


def toml_value(value) -> str:
    """`value` (bool, int, float, str, list or dict of those) as TOML text; a dict as an inline table."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as TOML")
