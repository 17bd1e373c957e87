"""Plots of a ``gaits plan`` run, read from its ``plan.csv``.

* ``footfalls.png``: the footfall diagram (stance bars per foot FR, FL, RR, RL over time, as in
  the paper's Fig. 6(d)), with the gait of each stride from :mod:`gait_classify` written above.
* ``speed.png``: commanded vs planned forward speed (raw and 60-frame moving average), plus
  sideways speed and yaw rate, as in Fig. 6(a)/(b).

Usage: ``python -m animal_gaits_verify.plan_plots OUT_DIR [--window T0,T1]`` (OUT_DIR holds plan.csv).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import gait_classify as gc  # noqa: E402
from .conventions import LEGS  # noqa: E402
from .tracking import TRACKING_AVERAGE_SAMPLES, centred_moving_average  # noqa: E402

GAIT_COLOURS = {"walk": "tab:green", "pace": "tab:orange", "trot": "tab:blue", "ds-walk": "tab:olive",
                "asymmetric": "tab:red", "irregular": "tab:gray", "standing": "lightgray"}


def stance_runs(t: np.ndarray, c: np.ndarray):
    """(start time, duration) of each stance run."""
    c = np.asarray(c, dtype=bool)
    edges = np.flatnonzero(np.diff(c.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(c)]])
    dt = t[1] - t[0] if len(t) > 1 else 1 / 60
    return [(t[a], (b - a) * dt) for a, b in zip(starts, ends) if c[a]]


def plot(out_dir: str | Path, window: tuple[float, float] | None = None) -> list[Path]:
    out_dir = Path(out_dir)
    d = gc.read_plan_csv(out_dir / "plan.csv")
    t = d["t"]
    strides = gc.classify_plan(out_dir / "plan.csv")
    t0, t1 = window if window else (t[0], t[-1])

    fig, ax = plt.subplots(figsize=(14, 3.2))
    for row, leg in enumerate(LEGS):
        ax.broken_barh(stance_runs(t, d[f"contact_{leg}"] > 0.5), (row - 0.35, 0.7), color="black")
    for s in strides:
        if s.t_end < t0 or s.t_start > t1:
            continue
        ax.axvspan(s.t_start, s.t_end, ymin=0.94, ymax=1.0, color=GAIT_COLOURS.get(s.gait, "gray"))
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in GAIT_COLOURS.values()]
    # Below the time axis: above the plot it would cover the title.
    ax.legend(handles, GAIT_COLOURS.keys(), ncol=7, loc="upper center", bbox_to_anchor=(0.5, -0.3), fontsize=8)
    ax.set_yticks(range(4), LEGS)
    ax.set_ylim(-0.6, 4.0)
    ax.invert_yaxis()
    ax.set_xlim(t0, t1)
    ax.set_xlabel("time (s)")
    ax.set_title("Planned footfalls (black = stance); stride gait from the footfall phase lags")
    fig.tight_layout()
    p1 = out_dir / "footfalls.png"
    fig.savefig(p1, dpi=120)
    plt.close(fig)

    fig, axs = plt.subplots(3, 1, figsize=(12, 7), sharex=True)
    axs[0].plot(t, d["cmd_vx"], "k--", label="command")
    axs[0].plot(t, d["vx"], color="tab:blue", alpha=0.35, lw=0.8, label="planned")
    axs[0].plot(t, centred_moving_average(d["vx"], TRACKING_AVERAGE_SAMPLES), color="tab:blue",
                label=f"planned, {TRACKING_AVERAGE_SAMPLES}-frame moving average")
    axs[0].set_ylabel("forward (m/s)")
    axs[0].legend(fontsize=8)
    axs[0].set_title(f"Commanded vs planned speed (RMSE of the moving average {gc.tracking_rmse(out_dir / 'plan.csv'):.3f} m/s)")
    axs[1].plot(t, d["cmd_vy"], "k--")
    axs[1].plot(t, d["vy"], color="tab:orange")
    axs[1].set_ylabel("sideways (m/s)")
    axs[2].plot(t, d["cmd_wz"], "k--")
    axs[2].plot(t, d["wz"], color="tab:green")
    axs[2].set_ylabel("yaw rate (rad/s)")
    axs[2].set_xlabel("time (s)")
    axs[2].set_xlim(t0, t1)
    fig.tight_layout()
    p2 = out_dir / "speed.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return [p1, p2]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir")
    ap.add_argument("--window", help="T0,T1: time range to show")
    a = ap.parse_args(argv)
    window = tuple(float(x) for x in a.window.split(",")) if a.window else None
    for p in plot(a.out_dir, window):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
