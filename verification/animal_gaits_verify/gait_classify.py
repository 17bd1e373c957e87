"""Gait classification from footfalls (Hildebrand-style), independent of the planner.

Input: a contact sequence per foot (legs FR, FL, RR, RL, sampled at a fixed rate), e.g. the
``plan.csv`` written by ``gaits plan``. Nothing of the planner is used: only the contact columns,
and the commanded speed to group strides into speed bands.

Method, per stride of the left hind foot (RL), i.e. from one RL touchdown to the next (period T):

* a *touchdown* is the first frame of a stance run that follows a swing run; stance and swing
  runs shorter than ``MIN_RUN`` frames are first merged into their neighbours, shortest first
  (chatter);
* every other foot must touch down exactly once in the stride, otherwise the stride is
  ``irregular`` (starting, stopping, turning on the spot);
* hind phase h = (RR touchdown − RL touchdown) / T; lateral phase φ = (FL touchdown − RL
  touchdown) / T (the fore foot of the same side); diagonal phase δ = (FR touchdown − RL
  touchdown) / T (the fore foot of the other side: ≈ 0 in a trot, 0.5 in a pace, 0.75 in a
  lateral-sequence walk; gait_stats.py reports it, the labels below do not use it);
* hind pair symmetric (|h − 0.5| ≤ ``SYMMETRY_TOLERANCE``), then
  - φ within ``PHASE_TOLERANCE`` of 0 (or 1): ``pace`` (lateral couplets);
  - φ within ``PHASE_TOLERANCE`` of 0.5: ``trot`` (diagonal couplets);
  - φ in between, below 0.5: ``walk`` (lateral-sequence walk, φ ≈ 0.25);
  - φ in between, above 0.5: ``ds-walk`` (diagonal-sequence walk);
* hind pair not symmetric: ``asymmetric`` (canter, gallop or manoeuvring steps);
* a stride longer than ``MAX_STRIDE`` seconds is ``standing``.

Thresholds follow ../shared/notes/motion-matching-and-mocap.md (A.5: 0.5 ± 0.12 for the hind
pair, ± 0.12 for the lateral phase).

Command line: ``python -m animal_gaits_verify.gait_classify plan.csv [--bands 0,0.3,0.6,0.9]``.
"""

from __future__ import annotations

import argparse
import csv
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .conventions import LEGS
from .tracking import TRACKING_AVERAGE_SAMPLES, centred_moving_average

MIN_RUN = 3
SYMMETRY_TOLERANCE = 0.12
PHASE_TOLERANCE = 0.12
MAX_STRIDE = 3.0
GAITS = ("walk", "pace", "trot", "ds-walk", "asymmetric", "irregular", "standing")


@dataclass
class Stride:
    t_start: float
    t_end: float
    gait: str
    lateral_phase: float | None
    hind_phase: float | None
    duty_factor: dict[str, float]
    speed_command: float
    speed_planned: float | None
    diagonal_phase: float | None = None

    @property
    def period(self) -> float:
        return self.t_end - self.t_start


def debounce(x: np.ndarray, min_run: int = MIN_RUN) -> np.ndarray:
    """Flip interior runs shorter than ``min_run``, shortest first (runs at the ends are kept)."""
    x = np.asarray(x, dtype=bool).copy()
    while True:
        edges = np.flatnonzero(np.diff(x.astype(np.int8))) + 1
        starts = np.concatenate([[0], edges])
        ends = np.concatenate([edges, [len(x)]])
        short = [(b - a, a, b) for a, b in zip(starts, ends) if a > 0 and b < len(x) and b - a < min_run]
        if not short:
            return x
        _, a, b = min(short)
        x[a:b] = ~x[a:b]


def touchdowns(contact: np.ndarray) -> np.ndarray:
    """Indices where a swing run ends and a stance run starts."""
    c = np.asarray(contact, dtype=bool)
    return np.flatnonzero(~c[:-1] & c[1:]) + 1


def classify_strides(t: np.ndarray, contacts: dict[str, np.ndarray], speed_command: np.ndarray,
                     speed_planned: np.ndarray | None = None) -> list[Stride]:
    """All strides of the left hind foot, classified."""
    t = np.asarray(t, dtype=float)
    c = {leg: debounce(contacts[leg]) for leg in LEGS}
    td = {leg: touchdowns(c[leg]) for leg in LEGS}
    ref = td["RL"]
    strides = []
    for i0, i1 in zip(ref[:-1], ref[1:]):
        t0, t1 = t[i0], t[i1]
        period = t1 - t0
        sel = slice(i0, i1)
        v_cmd = float(np.mean(speed_command[sel]))
        v_plan = float(np.mean(speed_planned[sel])) if speed_planned is not None else None
        duty = {leg: float(np.mean(c[leg][sel])) for leg in LEGS}
        if period > MAX_STRIDE:
            strides.append(Stride(t0, t1, "standing", None, None, duty, v_cmd, v_plan))
            continue
        inside = {leg: td[leg][(td[leg] >= i0) & (td[leg] < i1)] for leg in ("FR", "FL", "RR")}
        if any(len(v) != 1 for v in inside.values()):
            strides.append(Stride(t0, t1, "irregular", None, None, duty, v_cmd, v_plan))
            continue
        hind = (t[inside["RR"][0]] - t0) / period
        lateral = (t[inside["FL"][0]] - t0) / period
        diagonal = (t[inside["FR"][0]] - t0) / period
        if abs(hind - 0.5) > SYMMETRY_TOLERANCE:
            gait = "asymmetric"
        elif min(lateral, 1.0 - lateral) <= PHASE_TOLERANCE:
            gait = "pace"
        elif abs(lateral - 0.5) <= PHASE_TOLERANCE:
            gait = "trot"
        elif lateral < 0.5:
            gait = "walk"
        else:
            gait = "ds-walk"
        strides.append(Stride(t0, t1, gait, lateral, hind, duty, v_cmd, v_plan, diagonal))
    return strides


@dataclass
class Band:
    low: float
    high: float
    counts: Counter

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    @property
    def majority(self) -> str | None:
        return self.counts.most_common(1)[0][0] if self.counts else None

    def fraction(self, gait: str) -> float:
        return self.counts[gait] / self.total if self.total else 0.0


def band_index(speed: float, edges) -> int | None:
    """The band [edges[i], edges[i+1]) that holds `speed` (m/s), or None below the first edge or at
    or above the last. The one band rule of the classifier, the metrics and gait_stats.py."""
    for i, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        if lo <= speed < hi:
            return i
    return None


def by_band(strides: list[Stride], edges: list[float]) -> list[Band]:
    """Gait counts of the strides whose mean commanded speed falls in each band (band_index)."""
    bands = [Band(lo, hi, Counter()) for lo, hi in zip(edges[:-1], edges[1:])]
    for s in strides:
        i = band_index(s.speed_command, edges)
        if i is not None:
            bands[i].counts[s.gait] += 1
    return bands


def read_plan_csv(path: str | Path) -> dict[str, np.ndarray]:
    """The columns of a ``gaits plan`` CSV as arrays."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def classify_plan(path: str | Path) -> list[Stride]:
    d = read_plan_csv(path)
    contacts = {leg: d[f"contact_{leg}"] > 0.5 for leg in LEGS}
    return classify_strides(d["t"], contacts, d["cmd_vx"], d.get("vx"))


def tracking_rmse(path: str | Path, window: int = TRACKING_AVERAGE_SAMPLES) -> float:
    """How closely a plan follows its command: the RMSE between the commanded forward speed and the
    centred moving average (``window`` frames) of the planned forward speed. The closed-loop metric
    of the paper (robot against planner) is tracking.planner_tracking_rmse."""
    d = read_plan_csv(path)
    avg = centred_moving_average(d["vx"], window)
    return float(np.sqrt(np.mean((avg - d["cmd_vx"]) ** 2)))


def format_bands(bands: list[Band]) -> str:
    lines = [f"{'band (m/s)':>14} {'strides':>7}  " + " ".join(f"{g:>10}" for g in GAITS) + "  majority"]
    for b in bands:
        cells = " ".join(f"{b.counts[g]:>10d}" for g in GAITS)
        lines.append(f"{b.low:6.2f}-{b.high:<6.2f} {b.total:>8d}  {cells}  {b.majority}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plan_csv")
    ap.add_argument("--bands", default="0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0",
                    help="comma-separated commanded-speed band edges (m/s)")
    ap.add_argument("--strides", action="store_true", help="list every stride")
    a = ap.parse_args(argv)
    strides = classify_plan(a.plan_csv)
    if a.strides:
        for s in strides:
            lp = f"{s.lateral_phase:.2f}" if s.lateral_phase is not None else "  - "
            hp = f"{s.hind_phase:.2f}" if s.hind_phase is not None else "  - "
            df = " ".join(f"{leg}{s.duty_factor[leg]:.2f}" for leg in LEGS)
            print(f"{s.t_start:7.2f} T={s.period:.2f} v_cmd={s.speed_command:.3f} phi={lp} hind={hp} {df} {s.gait}")
    edges = [float(x) for x in a.bands.split(",")]
    print(format_bands(by_band(strides, edges)))
    print(f"tracking RMSE (60-frame moving average): {tracking_rmse(a.plan_csv):.4f} m/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
