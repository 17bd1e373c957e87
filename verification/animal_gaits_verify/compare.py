"""`gaits-compare`: run the FMU on the same scenario in several plants and write an HTML report.

    gaits-compare --robot aliengo --scenario ramp --out out/compare/aliengo-ramp
    gaits-compare --robot all --scenario stand,const_0.8,ramp --out out/compare/all

For each robot x scenario x plant it runs `cosim.run_cosim` (same FMU, same parameters, same
command profile), then writes to --out:

- report.html: per robot and scenario, the plants side by side (velocity tracking as Kang et al.
  2021 Fig. 6a/b, position tracking as 6c, footfall diagrams as 6d, base height and sway), a
  metrics table per plant and their differences, the contact models of the plants, videos if
  animal_gaits_verify.video can render them; for several runs, a summary table first;
- metrics.json: the same figures (metrics.py) and the contact parameters;
- <robot>-<scenario>/*.png: the plots the report shows;
- <robot>-<scenario>/<plant>/summary.json: gaits-cosim's summary of each run (its tracking figure,
  planner_speed_rmse_ma60, is metrics.json's velocity_rmse_vs_planner: tracking.py).

Exit status: 0 every run survived, 1 a run fell or the FMU failed (the report is still written),
2 bad arguments or missing files.
"""

from __future__ import annotations

import argparse
import html
import json
import sys
import time
from pathlib import Path

import numpy as np

from . import metrics, paths, tracking
from .conventions import LEGS
from .cosim import CosimError, check_robot, parse_parameters, run_cosim, scenario_profile, walking_start
from .cosim_result import CosimResult
from .fmu import FmuArchive, FmuError, MissingFmuError
from .plants import PLANTS, make_plant
from .scenarios import ScenarioError, load_scenario, scenario_names

PLANT_COLORS = {"mujoco": "tab:blue", "drake": "tab:red"}

# What the report says about where the engines differ. The rigid-body model is the same to
# machine precision (test_dynamics.py: M, b, g, Jacobians agree to ~1e-15 after the coordinate
# maps), the FMU and its inputs are the same, so what differs is below.
CONTACT_MODEL_NOTES = [
    ("Normal contact",
     "MuJoCo: soft convex contact, the constraint force is a spring-damper set by solref (time constant, "
     "damping ratio) and solimp (impedance as a function of penetration); a foot sinks until that spring "
     "carries its load. Drake SAP: compliant point contact, a linear spring with dissipation whose parameters "
     "Drake estimates from its penetration allowance because the URDF sets none (penalty time scale below). "
     "Both allow penetration, by different laws: see 'stance penetration' in the tables."),
    ("Impacts",
     "The stiffer or less damped contact gives the higher peak normal force at touchdown ('contact force peak'); "
     "the mean load during stance is the same physics (weight and trunk acceleration) in both."),
    ("Friction",
     "Same coefficient on both sides (the robot TOML's friction_coefficient; MuJoCo takes the max of the two geoms, "
     "Drake the harmonic mean of equal values, both give mu). MuJoCo approximates the friction cone by a pyramid "
     "(condim 3, pyramidal cone, the defaults) and has no exact stiction: a foot under load creeps at a small speed. "
     "Drake SAP uses the exact (circular) cone with regularized stiction (slip below the stiction tolerance is "
     "allowed). Foot slip during stance is the measure of this difference."),
    ("Not contact",
     "Joint friction: MuJoCo turns the URDF's <dynamics friction> into frictionloss, Drake ignores it (only the A1 "
     "URDF has non-zero joint friction, 0.2 N.m, and damping 0.01). Integration: MuJoCo semi-implicit Euler, Drake "
     "SAP's implicit step; both at the FMU's 1/480 s. Everything downstream (velocity and position tracking, "
     "torques, gait) is the closed-loop response of the same controller to these differences."),
]

# Metric rows of the report tables: (label, key, subkey, unit, scale).
TABLE_ROWS = [
    ("survived (fall time)", "survived", None, "", 1.0),
    ("velocity RMSE vs command, vx", "velocity_rmse_vs_command", "vx", "m/s", 1.0),
    ("velocity RMSE vs command, vy", "velocity_rmse_vs_command", "vy", "m/s", 1.0),
    ("velocity RMSE vs command, wz", "velocity_rmse_vs_command", "wz", "rad/s", 1.0),
    ("velocity RMSE vs motion matching, vx", "velocity_rmse_vs_planner", "vx", "m/s", 1.0),
    ("position RMSE vs ref.p (xy)", "position_rmse_xy_m", None, "mm", 1e3),
    ("drift from the commanded path at the end", "drift_from_commanded_path_m", None, "m", 1.0),
    ("base height mean", "base_height_m", "mean", "m", 1.0),
    ("base height min", "base_height_m", "min", "m", 1.0),
    ("sway RMS (lateral displacement, 1 s high-pass)", "sway_rms_m", None, "mm", 1e3),
    ("roll RMS", "roll_rms_rad", None, "rad", 1.0),
    ("foot slip in planned stance, mean", "foot_slip_m_per_s", "mean", "m/s", 1.0),
    ("foot slip in planned stance, p95", "foot_slip_m_per_s", "p95", "m/s", 1.0),
    ("planned stance with the foot loaded", "planned_stance_in_contact", None, "", 1.0),
    ("mean |tau|", "mean_abs_tau_Nm", None, "N.m", 1.0),
    ("peak |tau| / effort limit", "peak_tau_over_limit", None, "", 1.0),
    ("contact force peak", "contact_force_peak_N", None, "N", 1.0),
    ("contact force peak / weight", "contact_force_peak_over_weight", None, "", 1.0),
    ("stance penetration, mean", "stance_penetration_mm", "mean", "mm", 1.0),
    ("stance penetration, max", "stance_penetration_mm", "max", "mm", 1.0),
]
DIFFERENCE_ROWS = [
    ("velocity RMSE vs command, vx", "velocity_rmse_vs_command_vx", "m/s", "closed loop"),
    ("velocity RMSE vs motion matching, vx", "velocity_rmse_vs_planner_vx", "m/s", "closed loop"),
    ("position RMSE (xy)", "position_rmse_xy_m", "m", "closed loop"),
    ("drift from the commanded path", "drift_from_commanded_path_m", "m", "closed loop"),
    ("base height mean", "base_height_mean_m", "m", "contact (penetration) + closed loop"),
    ("sway RMS", "sway_rms_m", "m", "closed loop"),
    ("foot slip mean", "foot_slip_mean_m_per_s", "m/s", "contact (friction cone, stiction)"),
    ("mean |tau|", "mean_abs_tau_Nm", "N.m", "closed loop (+ A1 joint friction)"),
    ("contact force peak", "contact_force_peak_N", "N", "contact (stiffness, dissipation)"),
    ("stance penetration mean", "stance_penetration_mean_mm", "mm", "contact (normal compliance)"),
    ("RMS of vx(t) difference", "rms_vx_difference_m_per_s", "m/s", "time series"),
    ("RMS of base height(t) difference", "rms_base_height_difference_m", "m", "time series"),
    ("final xy position difference", "final_position_difference_m", "m", "time series"),
    ("plant foot-contact agreement", "plant_contact_agreement", "", "time series (fraction of samples)"),
    ("RMS of torque difference", "rms_tau_difference_Nm", "N.m", "time series"),
]


class CompareError(Exception):
    """A user-facing error: one line, exit status 2."""


def split_list(text: str, what: str) -> list[str]:
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        raise CompareError(f"bad {what} {text!r}: expected a comma-separated list")
    return items


# ---- plots --------------------------------------------------------------------------------------

def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    """Lay out, write at the report's resolution and close a figure; returns its path."""
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    _pyplot().close(fig)
    return path


def _shade_walking(ax, result: CosimResult) -> None:
    ax.axvline(metrics.walk_start(result), color="0.6", ls=":", lw=1)


def plot_velocity(results: list[CosimResult], out: Path) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(3, len(results), figsize=(6.5 * len(results), 8), sharex=True, squeeze=False)
    labels = (("vx", "forward vx (m/s)"), ("vy", "lateral vy (m/s)"), ("wz", "yaw rate wz (rad/s)"))
    for col, r in enumerate(results):
        t60, v60, smooth = metrics.smoothed_velocity(r)
        cmd, mm = metrics.command(r), metrics.planner_velocity(r)
        _, mm_smooth = metrics.smoothed_planner_velocity(r)
        for k, (_, label) in enumerate(labels):
            ax = axes[k, col]
            ax.plot(t60, v60[:, k], color=PLANT_COLORS.get(r.plant, "k"), alpha=0.25, lw=0.8, label="achieved (60 Hz)")
            ax.plot(t60, smooth[:, k], color=PLANT_COLORS.get(r.plant, "k"), lw=1.6,
                    label=f"achieved, {tracking.TRACKING_AVERAGE_SAMPLES}-sample moving average")
            ax.plot(r.time, mm[:, k], color="tab:orange", alpha=0.35, lw=0.8, label="motion matching (mm.v)")
            ax.plot(t60, mm_smooth[:, k], color="tab:orange", lw=1.6,
                    label=f"motion matching, {tracking.TRACKING_AVERAGE_SAMPLES}-sample moving average")
            ax.plot(r.time, cmd[:, k], color="k", ls="--", lw=1, label="command")
            _shade_walking(ax, r)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0, col].set_title(f"{r.robot} on {r.plant}: velocity tracking (Fig. 6a/b)")
        axes[-1, col].set_xlabel("time (s)")
    axes[0, 0].legend(loc="upper left", fontsize=7)
    return _save(fig, out / "velocity.png")


def plot_position(results: list[CosimResult], out: Path) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(3, len(results), figsize=(6.5 * len(results), 8), squeeze=False)
    for col, r in enumerate(results):
        c = PLANT_COLORS.get(r.plant, "k")
        path = metrics.commanded_path(r)
        for k, name in enumerate(("x", "y")):
            ax = axes[k, col]
            ax.plot(r.time, path[:, k], color="0.5", ls=":", lw=1.5, label="commanded path (integrated command)")
            ax.plot(r.time, r.column(f"ref.p[{k + 1}]"), color="k", ls="--", lw=1, label="reference ref.p")
            ax.plot(r.time, r.column(f"base.p[{k + 1}]"), color=c, lw=1.2, label="achieved base.p")
            _shade_walking(ax, r)
            ax.set(ylabel=f"{name} (m)", xlabel="time (s)")
            ax.grid(alpha=0.3)
        ax = axes[2, col]
        ax.plot(path[:, 0], path[:, 1], color="0.5", ls=":", lw=1.5, label="commanded path")
        ax.plot(r.column("ref.p[1]"), r.column("ref.p[2]"), color="k", ls="--", lw=1, label="reference")
        ax.plot(r.column("base.p[1]"), r.column("base.p[2]"), color=c, lw=1.2, label="achieved")
        ax.set(xlabel="x (m)", ylabel="y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        axes[0, col].set_title(f"{r.robot} on {r.plant}: position tracking (Fig. 6c)")
        axes[0, col].legend(loc="upper left", fontsize=7)
    return _save(fig, out / "position.png")


def _runs(mask: np.ndarray, t: np.ndarray, h: float) -> list[tuple[float, float]]:
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(t[a], (b - a) * h) for a, b in zip(edges[::2], edges[1::2])]


def plot_footfalls(results: list[CosimResult], weights: list[float], out: Path) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(len(results), 1, figsize=(13, 2.2 * len(results) + 0.6), squeeze=False)
    for row, (r, weight) in enumerate(zip(results, weights)):
        ax = axes[row, 0]
        planned, touching = metrics.planned_contacts(r), metrics.plant_contacts(r, weight)
        for i, leg in enumerate(LEGS):
            y = len(LEGS) - 1 - i
            ax.broken_barh(_runs(planned[:, i], r.time, r.step_size), (y + 0.05, 0.4), color="0.55")
            ax.broken_barh(_runs(touching[:, i], r.time, r.step_size), (y + 0.5, 0.4),
                           color=PLANT_COLORS.get(r.plant, "k"))
        ax.set_yticks([len(LEGS) - 1 - i + 0.5 for i in range(len(LEGS))], LEGS)
        ax.set_xlim(r.time[0], r.time[-1] + r.step_size)
        ax.set_title(f"{r.robot} on {r.plant}: footfalls (Fig. 6d); grey = planned stance (FMU contact), "
                     f"colour = foot loaded in the plant (> {metrics.PLANT_CONTACT_FRACTION:.0%} of the weight)",
                     fontsize=9)
        ax.set_xlabel("time (s)")
    return _save(fig, out / "footfalls.png")


def plot_height_sway(results: list[CosimResult], out: Path) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for r in results:
        c = PLANT_COLORS.get(r.plant, "k")
        _, roll, pitch = r.yaw_roll_pitch()
        axes[0].plot(r.time, r.base_height, color=c, lw=1, label=r.plant)
        axes[1].plot(r.time, metrics.sway(r) * 1e3, color=c, lw=1, label=r.plant)
        axes[2].plot(r.time, np.degrees(roll), color=c, lw=1, label=f"{r.plant} roll")
        axes[2].plot(r.time, np.degrees(pitch), color=c, lw=1, ls="--", label=f"{r.plant} pitch")
    r0 = results[0]
    axes[0].axhline(r0.nominal_base_height, color="k", ls="--", lw=1, label="nominal (TOML stand.base_height)")
    axes[0].set(ylabel="trunk height (m)", title=f"{r0.robot}: base height and sway, plants overlaid")
    axes[1].set(ylabel="lateral sway (mm)")
    axes[2].set(ylabel="roll / pitch (deg)", xlabel="time (s)")
    for ax in axes:
        _shade_walking(ax, r0)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=7, ncol=4)
    return _save(fig, out / "height_sway.png")


# ---- video --------------------------------------------------------------------------------------

def qpos_rows(result: CosimResult) -> np.ndarray:
    """[x, y, z, qw, qx, qy, qz, 12 joint angles] per sample, from the FMU input columns."""
    names = ([f"base.p[{k}]" for k in (1, 2, 3)] + [f"base.quat[{k}]" for k in (1, 2, 3, 4)]
             + [f"q[{k}]" for k in range(1, 13)])
    return np.column_stack([result.column(n) for n in names])


def render_videos(result: CosimResult, out: Path) -> tuple[list[Path], str | None]:
    """(files, None), or ([], why not) when animal_gaits_verify.video is missing or has no GL."""
    try:
        from .video import RenderUnavailable, render_run
    except ImportError as err:
        return [], f"video unavailable: animal_gaits_verify.video cannot be imported ({err})"
    try:
        out.mkdir(parents=True, exist_ok=True)
        return [Path(f) for f in render_run(result.robot, qpos_rows(result), result.step_size, out)], None
    except RenderUnavailable as err:
        return [], f"video unavailable: {err}"


# ---- report -------------------------------------------------------------------------------------

def _get(m: dict, key: str, sub: str | None):
    v = m.get(key)
    return v.get(sub) if isinstance(v, dict) and sub is not None else v


def _fmt(v, scale: float = 1.0) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, (int, float)):
        x = v * scale
        return f"{x:.4g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"
    return html.escape(str(v))


def metrics_table(runs: list[dict]) -> str:
    head = "".join(f"<th>{html.escape(m['plant'])}</th>" for m in runs)
    rows = []
    for label, key, sub, unit, scale in TABLE_ROWS:
        cells = []
        for m in runs:
            v = _get(m, key, sub)
            if key == "survived":
                text = "yes" if v else f"NO (fell at {_fmt(m.get('fall_time_s'))} s; FMU: {_fmt(m.get('fmu_failure'))})"
            else:
                text = _fmt(v, scale)
            cells.append(f"<td>{text}</td>")
        rows.append(f"<tr><th>{label}</th><td>{unit}</td>{''.join(cells)}</tr>")
    for key, label in (("gait_bands_planned", "classified gait, planned footfalls"),
                       ("gait_bands_plant", "classified gait, plant footfalls")):
        if any(key in m for m in runs):
            cells = []
            for m in runs:
                bands = m.get(key, [])
                cells.append("<td>" + "<br>".join(
                    f"{b['band'][0]:g}–{b['band'][1]:g} m/s: {b['majority'] or '–'} ({b['strides']} strides)"
                    for b in bands) + "</td>")
            rows.append(f"<tr><th>{label}</th><td>per speed band</td>{''.join(cells)}</tr>")
    return f"<table><tr><th>metric</th><th>unit</th>{head}</tr>{''.join(rows)}</table>"


def difference_table(diff: dict) -> str:
    a, b = diff["plants"]
    rows = [f"<tr><th>{label}</th><td>{unit}</td><td>{_fmt(diff.get(key))}</td><td>{origin}</td></tr>"
            for label, key, unit, origin in DIFFERENCE_ROWS]
    return (f"<table><tr><th>{html.escape(b)} − {html.escape(a)}</th><th>unit</th><th>value</th>"
            f"<th>where it comes from</th></tr>{''.join(rows)}</table>")


def contact_section(parameters: dict[str, dict]) -> str:
    params = "".join(f"<li><b>{html.escape(p)}</b>: <code>{html.escape(json.dumps(v))}</code></li>"
                     for p, v in parameters.items())
    notes = "".join(f"<li><b>{html.escape(k)}.</b> {html.escape(v)}</li>" for k, v in CONTACT_MODEL_NOTES)
    return (f"<h2>Contact models and what differs</h2><ul>{params}</ul>"
            "<p>The rigid-body model is identical in both engines (same URDF; M, b, g and foot Jacobians agree to "
            "~1e-15, see test_dynamics.py), and the same FMU receives the same kind of inputs. The differences "
            "between the plants therefore come from:</p>"
            f"<ul>{notes}</ul>")


CSS = """body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em}
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 8px;text-align:left;
font-size:13px;vertical-align:top}img{max-width:100%;border:1px solid #ddd;margin:4px 0}
.bad{color:#b00;font-weight:bold}.note{color:#555}"""


def write_report(out: Path, sections: list[dict], parameters: dict, summary_rows: list[dict], title: str) -> Path:
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
             f"<style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"
             f"<p class='note'>Generated by gaits-compare on {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}. "
             "Tracking figures use the window from one second after walking starts (dotted line in the plots: "
             f"walking starts); velocities are averaged to {tracking.TRACKING_RATE_HZ:g} Hz and smoothed over "
             f"{tracking.TRACKING_AVERAGE_SAMPLES} samples, as in Kang et al. 2021, Fig. 6.</p>"]
    if len(summary_rows) > 1:
        parts.append("<h2>Summary</h2><table><tr><th>robot</th><th>scenario</th><th>plant</th><th>survived</th>"
                     "<th>vx RMSE vs command (m/s)</th><th>vx RMSE vs motion matching (m/s)</th>"
                     "<th>base height mean (m)</th><th>foot slip mean (m/s)</th><th>mean |tau| (N.m)</th>"
                     "<th>contact force peak (N)</th><th>wall time (s)</th></tr>")
        for s in summary_rows:
            m = s["metrics"]
            ok = m["survived"]
            parts.append(
                f"<tr><td>{s['robot']}</td><td>{s['scenario']}</td><td>{m['plant']}</td>"
                f"<td class='{'' if ok else 'bad'}'>{'yes' if ok else 'NO, fell at ' + _fmt(m.get('fall_time_s'))}</td>"
                f"<td>{_fmt(_get(m, 'velocity_rmse_vs_command', 'vx'))}</td>"
                f"<td>{_fmt(_get(m, 'velocity_rmse_vs_planner', 'vx'))}</td>"
                f"<td>{_fmt(_get(m, 'base_height_m', 'mean'))}</td>"
                f"<td>{_fmt(_get(m, 'foot_slip_m_per_s', 'mean'))}</td>"
                f"<td>{_fmt(m.get('mean_abs_tau_Nm'))}</td><td>{_fmt(m.get('contact_force_peak_N'))}</td>"
                f"<td>{s['wall_time_s']:.1f}</td></tr>")
        parts.append("</table>")
    for sec in sections:
        parts.append(f"<h2>{html.escape(sec['robot'])}, scenario {html.escape(sec['scenario'])}</h2>"
                     f"<p>{html.escape(sec['description'])} — gait: {html.escape(sec['gait'])}, "
                     f"{sec['duration']:g} s simulated.</p>")
        for img in sec["images"]:
            parts.append(f"<img src='{html.escape(img)}' alt='{html.escape(Path(img).stem)}'>")
        parts.append("<h3>Metrics</h3>" + metrics_table(sec["metrics"]))
        if sec.get("difference"):
            parts.append("<h3>Differences between the engines</h3>" + difference_table(sec["difference"]))
        for plant, (files, why) in sec["videos"].items():
            if why:
                parts.append(f"<p class='note'>{html.escape(plant)}: {html.escape(why)}</p>")
            for f in files:
                rel = html.escape(str(f))
                if f.endswith((".mp4", ".webm")):
                    parts.append(f"<p>{html.escape(plant)}:</p><video controls width='640' src='{rel}'></video>")
                else:
                    parts.append(f"<p>{html.escape(plant)}:</p><img src='{rel}' alt='{html.escape(plant)} video'>")
    parts.append(contact_section(parameters))
    parts.append("</body></html>")
    path = out / "report.html"
    path.write_text("\n".join(parts))
    return path


# ---- command line -------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gaits-compare",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Run the Animal Gaits FMU on the same scenario in several simulators and write\n"
                    "report.html (plots side by side, metrics, engine differences, contact models),\n"
                    "metrics.json and the plots to --out. Exit status: 0 every run survived, 1 a run fell\n"
                    "or the FMU failed (the report is still written), 2 bad arguments or missing files.",
        epilog="examples:\n  gaits-compare --robot aliengo --scenario ramp\n"
               "  gaits-compare --robot all --scenario stand,const_0.8,ramp --out out/compare/all",
    )
    parser.add_argument("--robot", default="aliengo",
                        help=f"robot(s), comma-separated, or 'all' ({', '.join(paths.ROBOT_NAMES)}; default aliengo)")
    parser.add_argument("--scenario", default="ramp",
                        help=f"scenario(s), comma-separated: names of verification/scenarios ({', '.join(scenario_names())}) "
                             "or .toml files (default ramp)")
    parser.add_argument("--plants", default=",".join(PLANTS), help=f"simulators, comma-separated (default {','.join(PLANTS)})")
    parser.add_argument("--duration", type=float, default=None,
                        help="total simulated seconds per run (default: stand-up + the scenario's duration; a different "
                             "value time-scales the scenario's knots)")
    parser.add_argument("--gait", default=None,
                        help="FMU gait source (default: the scenario's gait if it names one, stand for a zero command, "
                             "else the FMU's default)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="set a Real FMU parameter, e.g. stand.bandwidth=50 (repeatable)")
    parser.add_argument("--out", default=None, help="output folder (default out/compare/<robot>-<scenario>)")
    parser.add_argument("--fmu", default=None, help="the FMU file (default $ANIMAL_GAITS_FMU or target/fmu/AnimalGaits.fmu)")
    parser.add_argument("--no-video", action="store_true", help="do not try to render videos")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        robots = list(paths.ROBOT_NAMES) if args.robot.strip() == "all" else [
            check_robot(r) for r in split_list(args.robot, "--robot")]
        scenarios = [load_scenario(s) for s in split_list(args.scenario, "--scenario")]
        plants = split_list(args.plants, "--plants")
        for p in plants:
            if p not in PLANTS:
                raise CompareError(f"unknown plant {p!r} in --plants (available: {', '.join(PLANTS)})")
        if args.duration is not None and not (np.isfinite(args.duration) and args.duration > 0):
            raise CompareError(f"bad --duration {args.duration}: must be a positive number of seconds")
        archive = FmuArchive(args.fmu)
    except (CompareError, CosimError, ScenarioError, MissingFmuError) as err:
        print(f"gaits-compare: error: {err}", file=sys.stderr)
        return 2

    default_name = f"{args.robot.replace(',', '_')}-{args.scenario.replace(',', '_')}".replace("/", "_")
    out = Path(args.out) if args.out else paths.REPO_ROOT / "out" / "compare" / default_name
    out.mkdir(parents=True, exist_ok=True)
    sections, summary_rows, all_metrics = [], [], []
    parameters_of_plants: dict[str, dict] = {}
    any_bad = False
    n_runs, i_run = len(robots) * len(scenarios) * len(plants), 0
    try:
        try:
            parameters = parse_parameters(args.param, archive)
        except CosimError as err:
            print(f"gaits-compare: error: {err}", file=sys.stderr)
            return 2
        start = walking_start(archive, parameters)
        for robot in robots:
            weights = {}
            for p in plants:
                plant = make_plant(p, robot, archive.step_size)
                weights[p] = plant.weight
                parameters_of_plants.setdefault(p, plant.contact_parameters())
            for sc in scenarios:
                try:
                    duration = args.duration or sc.run_duration(start)
                    profile = scenario_profile(sc, start, duration, archive)
                except CosimError as err:
                    print(f"gaits-compare: error: {err}", file=sys.stderr)
                    return 2
                gait = args.gait or sc.gait
                strings = {"gait": gait} if gait else {}
                fmu_default_gait = str(archive.variables["gait"].start)
                results, run_metrics = [], []
                for p in plants:
                    i_run += 1
                    if not args.quiet:
                        print(f"[{i_run}/{n_runs}] {robot} / {sc.name} / {p}: {duration:g} s simulated", file=sys.stderr)
                    t0 = time.perf_counter()
                    r = run_cosim(robot, p, duration, profile, parameters, archive=archive,
                                  progress=not args.quiet, strings=strings, perturbations=sc.perturbations)
                    wall = time.perf_counter() - t0
                    m = metrics.run_metrics(r, weights[p])
                    m.update({"scenario": sc.name, "wall_time_s": wall,
                              "wall_time_per_simulated_s": wall / max(m["simulated_s"], 1e-9)})
                    any_bad |= not m["survived"]
                    results.append(r)
                    run_metrics.append(m)
                    all_metrics.append(m)
                    summary_rows.append({"robot": robot, "scenario": sc.name, "metrics": m, "wall_time_s": wall})
                sub = out / f"{robot}-{sc.name}"
                sub.mkdir(exist_ok=True)
                for r in results:
                    (sub / r.plant).mkdir(exist_ok=True)
                    (sub / r.plant / "summary.json").write_text(json.dumps(r.summary(), indent=2) + "\n")
                images = [plot_velocity(results, sub), plot_position(results, sub),
                          plot_footfalls(results, [weights[p] for p in plants], sub), plot_height_sway(results, sub)]
                videos = {}
                if not args.no_video:
                    for r in results:
                        files, why = render_videos(r, sub / r.plant)
                        videos[r.plant] = ([str(f.relative_to(out)) if f.is_relative_to(out) else str(f)
                                            for f in files], why)
                difference = None
                if len(results) >= 2:
                    difference = metrics.engine_differences(results[0], results[1], weights[plants[0]],
                                                            run_metrics[0], run_metrics[1])
                    difference.update({"robot": robot, "scenario": sc.name})
                sections.append({
                    "robot": robot, "scenario": sc.name, "description": sc.description,
                    "gait": results[0].gait if results[0].gait != "default" else f"the FMU's default ({fmu_default_gait})",
                    "duration": duration,
                    "images": [str(p.relative_to(out)) for p in images],
                    "metrics": run_metrics, "difference": difference, "videos": videos,
                })
    except FmuError as err:
        print(f"gaits-compare: the FMU failed: {err}", file=sys.stderr)
        return 1
    finally:
        archive.close()

    title = f"Animal Gaits: {', '.join(robots)} on {', '.join(plants)}, scenario {', '.join(s.name for s in scenarios)}"
    report = write_report(out, sections, parameters_of_plants, summary_rows, title)
    (out / "metrics.json").write_text(json.dumps({
        "runs": all_metrics,
        "differences": [s["difference"] for s in sections if s["difference"]],
        "contact_parameters": parameters_of_plants,
    }, indent=2) + "\n")
    for s in summary_rows:
        m = s["metrics"]
        rmse = _get(m, "velocity_rmse_vs_command", "vx")
        print(f"{s['robot']:8s} {s['scenario']:10s} {m['plant']:7s} "
              f"{'survived' if m['survived'] else 'FELL at ' + _fmt(m.get('fall_time_s')) + ' s':>16s}  "
              f"vx RMSE {_fmt(rmse)} m/s  wall {s['wall_time_s']:.1f} s")
    print(f"wrote {report} and {out / 'metrics.json'}")
    return 1 if any_bad else 0


if __name__ == "__main__":
    sys.exit(main())
