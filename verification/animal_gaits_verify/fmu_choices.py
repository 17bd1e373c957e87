"""The names the FMU's choice parameters accept (`gait`, `joint_output`, `wbc_solver`,
`mpc_solver`), read from the descriptions in its modelDescription.xml, never written here.

The FMU writes each such description from the core enum's own names, in the form
`what: a (does x), b (does y) or c (does z)`; `choice_names` reads the names back. The names are
thus defined once, in Rust, and a run against another FMU gets that FMU's names.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

from . import paths

CHOICE_PARAMETERS = ("gait", "joint_output", "wbc_solver", "mpc_solver")
# The model description of the FMU this tree builds (`make fmu` packs the same file).
REPOSITORY_MODEL_DESCRIPTION = paths.REPO_ROOT / "modelDescription.xml"


def choice_names(description: str) -> tuple[str, ...]:
    """The names listed by a choice description `what: a (x), b (y) or c (z)`: the words outside
    the parentheses after the first ': ' (parenthesised text may hold commas and 'or')."""
    head, sep, listing = description.partition(": ")
    if not sep:
        raise ValueError(f"not a choice description (no 'what: ' head): {description!r}")
    outside, depth = [], 0
    for ch in listing:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif depth == 0:
            outside.append(ch)
    names = tuple(n for n in re.split(r",|\bor\b", "".join(outside)) if n.strip())
    names = tuple(n.strip() for n in names)
    if not names or not all(re.fullmatch(r"[a-z][a-z0-9_]*", n) for n in names):
        raise ValueError(f"not a choice description {description!r}: names {names}")
    return names


def alternatives(names) -> str:
    """`a`, `a or b`, `a, b or c` (as the FMU's messages list them)."""
    names = list(names)
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"


def choices_of(variables) -> dict[str, tuple[str, ...]]:
    """{parameter: names} from a name -> variable mapping whose values have a `description`
    (fmpy's ScalarVariable, as in FmuArchive.variables)."""
    return {name: choice_names(variables[name].description) for name in CHOICE_PARAMETERS if name in variables}


def repository_choices(path: Path = REPOSITORY_MODEL_DESCRIPTION) -> dict[str, tuple[str, ...]]:
    """{parameter: names} from the repository's modelDescription.xml ({} if it is missing), for
    help texts that must not need a built FMU."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return {}
    descriptions = {v.get("name"): v.get("description", "") for v in root.iter("ScalarVariable")}
    return {name: choice_names(descriptions[name]) for name in CHOICE_PARAMETERS if name in descriptions}


def check_choice(parameter: str, value: str, variables) -> None:
    """Raise ValueError naming the accepted names if `value` is not one of `parameter`'s."""
    names = choice_names(variables[parameter].description)
    if value not in names:
        raise ValueError(f"{parameter} = {value!r}: expected {alternatives(names)}")
