"""Aggregate per-QP measurements into the QP verification report (JSON and a printed table)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Measurement:
    """One check on one QP."""

    check: str
    kind: str
    qp_id: str
    error: float
    tolerance: float
    unit: str = ""
    detail: dict = field(default_factory=dict)
    source: str = ""        # "<file>:<line>" of the dump record (ids repeat across robots/runs)

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.error)) and self.error <= self.tolerance


@dataclass
class Row:
    check: str
    kind: str
    count: int
    passed: int
    max_error: float
    p99_error: float
    p50_error: float
    worst_id: str
    worst_source: str
    tolerance: float | None      # None when the tolerance is per QP (e.g. scaled by the robot's mass)
    unit: str
    failed_ids: list[str]

    @property
    def pass_rate(self) -> float:
        return self.passed / self.count if self.count else 1.0

    @property
    def ok(self) -> bool:
        return self.passed == self.count


# Display order of the checks.
CHECK_ORDER = (
    "rust-status", "osqp-status", "osqp-solution", "osqp-qdd", "osqp-objective",
    "casadi-status", "casadi-solution", "casadi-qdd", "casadi-objective", "casadi-vs-osqp",
    "kkt-primal", "kkt-dual", "kkt-complementarity", "kkt-dual-sign",
)


def _order(check: str) -> int:
    return CHECK_ORDER.index(check) if check in CHECK_ORDER else len(CHECK_ORDER)


def aggregate(measurements: list[Measurement], max_failed_ids: int = 20) -> list[Row]:
    groups: dict[tuple[str, str], list[Measurement]] = {}
    for m in measurements:
        groups.setdefault((m.check, m.kind), []).append(m)
    rows = []
    for (check, kind), ms in sorted(groups.items(), key=lambda kv: (kv[0][1], _order(kv[0][0]), kv[0][0])):
        # Non-finite errors (a solver that produced nothing) rank as the worst.
        errors = np.array([m.error if np.isfinite(m.error) else np.inf for m in ms])
        ratio = np.array([m.error / m.tolerance if m.tolerance > 0 else (0.0 if m.error <= 0 else np.inf)
                          for m in ms])
        ratio = np.where(np.isfinite(errors), ratio, np.inf)
        worst = int(np.argmax(ratio)) if len(ms) else 0
        tols = {m.tolerance for m in ms}
        finite = errors[np.isfinite(errors)]
        rows.append(Row(
            check=check, kind=kind, count=len(ms), passed=sum(m.passed for m in ms),
            max_error=float(np.max(errors)) if len(errors) else 0.0,
            p99_error=float(np.quantile(finite, 0.99)) if len(finite) else math.inf,
            p50_error=float(np.median(finite)) if len(finite) else math.inf,
            worst_id=ms[worst].qp_id, worst_source=ms[worst].source, tolerance=tols.pop() if len(tols) == 1 else None, unit=ms[0].unit,
            failed_ids=[m.qp_id for m in ms if not m.passed][:max_failed_ids],
        ))
    return rows


def _fmt(v: float | None) -> str:
    if v is None:
        return "per-QP"
    if not np.isfinite(v):
        return "inf"
    return f"{v:.2e}"


def format_table(rows: list[Row]) -> str:
    header = ("check", "kind", "count", "pass", "rate", "max", "p99", "tol", "unit", "worst QP")
    lines = [tuple(header)]
    for r in rows:
        lines.append((r.check, r.kind, str(r.count), str(r.passed), f"{100 * r.pass_rate:.1f}%",
                      _fmt(r.max_error), _fmt(r.p99_error), _fmt(r.tolerance), r.unit,
                      r.worst_id + ("" if r.ok else "  FAIL")))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    out = []
    for k, line in enumerate(lines):
        out.append("  ".join(cell.ljust(widths[i]) if i in (0, 1, 8, 9) else cell.rjust(widths[i])
                             for i, cell in enumerate(line)).rstrip())
        if k == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def _finite(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


def report_dict(rows: list[Row], meta: dict, measurements: list[Measurement] | None = None) -> dict:
    out = {
        "schema": "animal_gaits.qp_report.v1",
        "passed": all(r.ok for r in rows),
        **meta,
        "checks": [{**{k: _finite(v) for k, v in asdict(r).items()}, "pass_rate": r.pass_rate} for r in rows],
    }
    if measurements is not None:
        out["failures"] = [
            {"check": m.check, "kind": m.kind, "id": m.qp_id, "source": m.source, "error": _finite(m.error), "tolerance": m.tolerance,
             "detail": {k: _finite(v) for k, v in m.detail.items()}}
            for m in measurements if not m.passed
        ][:500]
    return out


def write_json(path: Path, data: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, default=_finite) + "\n")
    return path
