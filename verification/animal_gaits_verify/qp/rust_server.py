"""A client of `gaits qp-bench DIR` (core/src/bin/gaits/qp_bench.rs): one long-lived process that
solves a dumped QP with one of the controller's own solvers per request and answers with the wall
time of the controller's solve call, measured in Rust, and the standard-form solution."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from .. import paths


class RustServerError(RuntimeError):
    """The server refused a request or stopped."""


class RustServer:
    def __init__(self, directory: str | Path, binary: str | Path | None = None, robots_dir: str | Path | None = None):
        binary = Path(binary) if binary else paths.gaits_binary()
        robots = Path(robots_dir) if robots_dir else paths.robots_dir()
        self.process = subprocess.Popen(
            [str(binary), "qp-bench", str(directory), "--robots-dir", str(robots)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        line = self.process.stdout.readline()
        if not line:
            self.process.wait()
            raise RustServerError(f"{binary} qp-bench {directory} exited with {self.process.returncode} before its header")
        self.header = json.loads(line)

    def solvers(self, kind: str) -> list[str]:
        return list(self.header[kind]["solvers"])

    def default(self, kind: str) -> str:
        return self.header[kind]["default"]

    def records(self, kind: str) -> int:
        return int(self.header[kind]["records"])

    def solve(self, kind: str, index: int, solver: str, repeats: int) -> dict:
        self.process.stdin.write(f"{kind} {index} {solver} {repeats}\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            raise RustServerError(f"gaits qp-bench stopped (exit code {self.process.poll()})")
        reply = json.loads(line)
        if "error" in reply:
            raise RustServerError(reply["error"])
        return reply

    def close(self) -> None:
        if self.process.poll() is None:
            try:
                self.process.stdin.write("quit\n")
                self.process.stdin.close()
            except BrokenPipeError:
                pass
            self.process.wait(timeout=10)

    def __enter__(self) -> "RustServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
