"""Read the Rust QP dumps (`<dir>/{mpc,wbc}.jsonl`, schema `animal_gaits.qp_dump.v1`).

One JSON object per line (the schema is documented in verification/README.md, "QP dumps"):

    {schema, kind: "mpc" | "wbc", id, time, robot, inputs: {...},
     standard_form: {form, n, m_eq, m_ineq, P: CSC (upper triangle), q, A: CSC, b},
     solution: {status, x, z, objective, iterations, solve_time}}

Standard form (Clarabel's): minimize ½xᵀPx + qᵀx  s.t.  A x + s = b,  s ∈ {0}^m_eq × R₊^m_ineq,
so rows [0, m_eq) are A x = b and rows [m_eq, m) are A x ≤ b. Every record is validated on
reading (shapes, CSC structure, P upper triangular, finite numbers); a malformed record raises
DumpFormatError naming the file and line, it is never skipped silently.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Iterator

import numpy as np
import scipy.sparse as sp

SCHEMA = "animal_gaits.qp_dump.v1"
KINDS = ("mpc", "wbc")
# Statuses for which Rust uses the solution (QpStatus::is_ok in core/src/qp/solver.rs).
OK_STATUSES = ("Solved", "AlmostSolved")


class DumpFormatError(ValueError):
    """A dump line that does not follow the schema."""


@dataclass
class QpDump:
    """One dumped QP: the raw inputs, the standard form Rust solved, and Rust's solution."""

    kind: str
    id: str
    time: float
    robot: str
    inputs: dict
    n: int
    m_eq: int
    m_ineq: int
    P_upper: sp.csc_matrix      # as dumped: upper triangle of P
    q: np.ndarray
    A: sp.csc_matrix
    b: np.ndarray
    status: str
    x: np.ndarray               # Rust's primal solution
    z: np.ndarray               # Rust's dual solution, one per row of A (Clarabel's sign: Px + q + Aᵀz = 0)
    objective: float            # Clarabel's obj_val = ½xᵀPx + qᵀx at x (no constant term)
    iterations: int
    solve_time: float           # s, Clarabel's solve time as measured by Rust
    source: str = ""            # "<file>:<line>"

    @property
    def m(self) -> int:
        return self.m_eq + self.m_ineq

    @cached_property
    def P(self) -> sp.csc_matrix:
        """The full symmetric P from its stored upper triangle."""
        upper = self.P_upper
        return (upper + sp.triu(upper, k=1).T).tocsc()

    def standard_objective(self, x) -> float:
        """½xᵀPx + qᵀx (the objective Clarabel reports; no constant term)."""
        x = np.asarray(x, dtype=float)
        return float(0.5 * x @ (self.P @ x) + self.q @ x)


def _csc(rec: dict, where: str) -> sp.csc_matrix:
    try:
        m, n = int(rec["m"]), int(rec["n"])
        colptr = np.asarray(rec["colptr"], dtype=np.int64)
        rowval = np.asarray(rec["rowval"], dtype=np.int64)
        nzval = np.asarray(rec["nzval"], dtype=float)
    except (KeyError, TypeError, ValueError) as err:
        raise DumpFormatError(f"{where}: bad CSC record ({err})") from err
    if colptr.shape != (n + 1,) or colptr[0] != 0 or np.any(np.diff(colptr) < 0):
        raise DumpFormatError(f"{where}: colptr must have n + 1 = {n + 1} non-decreasing entries starting at 0")
    nnz = int(colptr[-1])
    if rowval.shape != (nnz,) or nzval.shape != (nnz,):
        raise DumpFormatError(f"{where}: rowval/nzval must have colptr[n] = {nnz} entries")
    if nnz and (rowval.min() < 0 or rowval.max() >= m):
        raise DumpFormatError(f"{where}: row index outside [0, {m})")
    if not np.all(np.isfinite(nzval)):
        raise DumpFormatError(f"{where}: non-finite matrix entry")
    return sp.csc_matrix((nzval, rowval, colptr), shape=(m, n))


def _vector(values, length: int, where: str, name: str) -> np.ndarray:
    out = np.asarray(values, dtype=float)
    if out.shape != (length,):
        raise DumpFormatError(f"{where}: {name} has shape {out.shape}, expected ({length},)")
    if not np.all(np.isfinite(out)):
        raise DumpFormatError(f"{where}: {name} has non-finite entries")
    return out


def parse_record(record: dict, where: str = "<record>") -> QpDump:
    """Validate one decoded JSON object and turn it into a QpDump."""
    if record.get("schema") != SCHEMA:
        raise DumpFormatError(f"{where}: schema {record.get('schema')!r}, expected {SCHEMA!r}")
    kind = record.get("kind")
    if kind not in KINDS:
        raise DumpFormatError(f"{where}: kind {kind!r} is not one of {KINDS}")
    try:
        sf, sol = record["standard_form"], record["solution"]
        n, m_eq, m_ineq = int(sf["n"]), int(sf["m_eq"]), int(sf["m_ineq"])
    except (KeyError, TypeError, ValueError) as err:
        raise DumpFormatError(f"{where}: missing field ({err})") from err
    P = _csc(sf["P"], f"{where}: P")
    A = _csc(sf["A"], f"{where}: A")
    if P.shape != (n, n):
        raise DumpFormatError(f"{where}: P is {P.shape}, expected ({n}, {n})")
    if A.shape != (m_eq + m_ineq, n):
        raise DumpFormatError(f"{where}: A is {A.shape}, expected ({m_eq + m_ineq}, {n})")
    if sp.tril(P, k=-1).nnz:
        raise DumpFormatError(f"{where}: P has entries below the diagonal (must be stored as its upper triangle)")
    m = m_eq + m_ineq
    status = str(sol.get("status"))
    # A failed solve keeps the previous x and z (QpSolver::solve copies them only on success), so
    # finiteness is required of them only when the status says they are this QP's solution.
    x = np.asarray(sol["x"], dtype=float)
    z = np.asarray(sol["z"], dtype=float)
    if x.shape != (n,) or z.shape != (m,):
        raise DumpFormatError(f"{where}: solution x/z have shapes {x.shape}/{z.shape}, expected ({n},)/({m},)")
    if status in OK_STATUSES and not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        raise DumpFormatError(f"{where}: status {status} with a non-finite solution")
    return QpDump(
        kind=kind, id=str(record.get("id")), time=float(record.get("time", np.nan)),
        robot=str(record.get("robot")), inputs=record.get("inputs") or {},
        n=n, m_eq=m_eq, m_ineq=m_ineq, P_upper=P,
        q=_vector(sf["q"], n, where, "q"), A=A, b=_vector(sf["b"], m, where, "b"),
        status=status, x=x, z=z, objective=float(sol.get("objective", np.nan)),
        iterations=int(sol.get("iterations", -1)), solve_time=float(sol.get("solve_time", np.nan)),
        source=where,
    )


def dump_path(directory: str | Path, kind: str) -> Path:
    return Path(directory) / f"{kind}.jsonl"


def count_records(path: str | Path) -> int:
    """Number of non-empty lines (records) in a dump file, without parsing them."""
    with open(path, "rb") as f:
        return sum(1 for line in f if line.strip())


def iter_lines(path: str | Path, every: int = 1, limit: int | None = None) -> Iterator[tuple[str, str]]:
    """(where, line) of every `every`-th record (the 1st, (every+1)-th, ...) of a .jsonl file, at
    most `limit` of them; `where` is "<file>:<line>". Nothing is decoded here."""
    if every < 1:
        raise ValueError("every must be >= 1")
    path = Path(path)
    taken = 0
    index = -1
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, start=1):
            if not line.strip():
                continue
            index += 1
            if index % every:
                continue
            if limit is not None and taken >= limit:
                return
            taken += 1
            yield f"{path}:{lineno}", line


def parse_line(where: str, line: str) -> QpDump:
    """Decode and validate one line; a file named mpc.jsonl / wbc.jsonl must hold that kind only."""
    try:
        record = json.loads(line)
    except json.JSONDecodeError as err:
        raise DumpFormatError(f"{where}: not JSON ({err})") from err
    dump = parse_record(record, where)
    stem = Path(where.rsplit(":", 1)[0]).stem
    if stem in KINDS and dump.kind != stem:
        raise DumpFormatError(f"{where}: kind {dump.kind!r} in {stem}.jsonl")
    return dump


def iter_dump(path: str | Path, every: int = 1, limit: int | None = None) -> Iterator[QpDump]:
    """The selected records of one .jsonl file (see iter_lines), decoded and validated."""
    for where, line in iter_lines(path, every, limit):
        yield parse_line(where, line)


def selected_count(path: str | Path, every: int = 1, limit: int | None = None) -> int:
    """How many records iter_dump(path, every, limit) yields (for progress bars)."""
    total = count_records(path)
    picked = (total + every - 1) // every
    return picked if limit is None else min(picked, limit)


def available_kinds(directory: str | Path) -> list[str]:
    return [k for k in KINDS if dump_path(directory, k).is_file()]
