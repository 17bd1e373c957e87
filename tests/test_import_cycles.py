"""tools/check_import_cycles.py: passes on a clean tree and fails, naming the cycle, once a cycle is
planted (two Rust modules using each other; two Python modules importing each other, one of them
inside a function)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from animal_gaits_verify import paths

SCRIPT = paths.REPO_ROOT / "tools" / "check_import_cycles.py"

RUST_TREE = {
    "lib.rs": "pub mod gains;\npub mod control;\npub mod wbc;\npub use control::Controller;\n",
    "gains.rs": "/// Used by crate::control (a comment, not a dependency).\npub const KP: f64 = 1.0;\n",
    "control.rs": ("use crate::gains::KP;\nuse crate::wbc::N_WBC;\n\n"
                   "pub struct Controller;\n\nimpl Controller {\n    pub fn gain(&self) -> f64 {\n"
                   "        KP * N_WBC as f64 + crate::wbc::tasks::weight()\n    }\n}\n\n"
                   "#[cfg(test)]\nmod tests {\n    use super::*;\n}\n"),
    # A facade: the re-export of the tasks' item and the tasks' use of N_WBC make no cycle.
    "wbc/mod.rs": "pub mod tasks;\npub use tasks::weight;\npub const N_WBC: usize = 30;\n",
    "wbc/tasks.rs": "use super::N_WBC;\n\npub fn weight() -> f64 {\n    N_WBC as f64\n}\n",
}
PYTHON_TREE = {
    "__init__.py": '"""A package."""\n',
    "record.py": "import numpy as np\n\nVALUE = np.pi\n",
    "loop.py": "from . import record\nfrom .view import show\n\n\ndef run():\n    return show(record.VALUE)\n",
    "view.py": "def show(x):\n    return x\n",
}


def write_tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def check(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=60)


def test_clean_trees_pass(tmp_path):
    rust = write_tree(tmp_path / "crate" / "src", RUST_TREE)
    python = write_tree(tmp_path / "pkg", PYTHON_TREE)
    run = check("--rust", str(rust), "--python", str(python))
    assert run.returncode == 0, run.stdout + run.stderr
    assert "no cycle" in run.stdout


# Planted cycles: (which tree, the files replaced in it, the cycle the check must name).
PLANTED_CYCLES = {
    # Through the lib.rs re-export, to the file that defines Controller.
    "two Rust modules using each other": ("rust", {
        "gains.rs": "use crate::Controller;\n\npub const KP: f64 = 1.0;\npub fn of(_: &Controller) {}\n",
    }, "src/control.rs -> src/gains.rs -> src/control.rs"),
    "a Rust cycle through super in a nested module": ("rust", {
        "wbc/mod.rs": "pub mod tasks;\npub const N_WBC: usize = tasks::SIZE;\n",
        "wbc/tasks.rs": "use super::N_WBC;\n\npub const SIZE: usize = 30;\npub fn weight() -> f64 {\n    N_WBC as f64\n}\n",
    }, "src/wbc/mod.rs -> src/wbc/tasks.rs -> src/wbc/mod.rs"),
    "two Python modules importing each other, one inside a function": ("python", {
        "view.py": "def show(x):\n    from .loop import run\n\n    return x if run else None\n",
    }, "pkg/loop.py -> pkg/view.py -> pkg/loop.py"),
}


@pytest.mark.parametrize("name", PLANTED_CYCLES)
def test_a_planted_cycle_fails_and_is_named(tmp_path, name):
    language, replaced, cycle = PLANTED_CYCLES[name]
    base, folder = (RUST_TREE, tmp_path / "crate" / "src") if language == "rust" else (PYTHON_TREE, tmp_path / "pkg")
    tree = write_tree(folder, {**base, **replaced})
    run = check(f"--{language}", str(tree))
    assert run.returncode == 1, run.stdout + run.stderr
    assert cycle in run.stdout, run.stdout


def test_the_verification_package_has_no_cycle():
    run = check("--python", str(paths.REPO_ROOT / "verification" / "animal_gaits_verify"))
    assert run.returncode == 0, run.stdout + run.stderr
