"""Gait statistics from footfalls (issue #16): the dog's, the plan's and the plant's, per speed band
and per gait, by one set of definitions.

Input: one recording sampled at a fixed rate (`Footfalls`): time (s), the stance flag of each foot
(legs FR, FL, RR, RL), the body's horizontal speed (m/s), and optionally its displacement across
the heading (m, for the sway) and the vertical force on each foot (N, for the impulse share).
Strides, their gait and their phases come from gait_classify (Hildebrand-style: one stride per
cycle of the left hind foot, RL, after its chatter filter); this module adds the figures below and
groups the strides. Nothing of the planner is used.

Per stride (`StrideRecord`):

* period T (s, RL touchdown to RL touchdown) and stride frequency 1/T (Hz);
* duty factor per leg: the fraction of the stride that leg is in stance (gait_classify);
* lateral phase (FL touchdown − RL touchdown) / T and diagonal phase (FR − RL) / T, in [0, 1):
  a lateral-sequence walk has 0.25 / 0.75, a pace 0 / 0.5, a trot 0.5 / 0;
* speed: the mean over the stride of the body's horizontal speed, the speed the stride is banded
  by. It is the speed the body had, not a command, so that the dog (which has no command) and the
  robot are banded alike;
* sway amplitude (m): half the peak-to-peak, within the stride, of the side-to-side motion
  (metrics.sway_of_lateral: the displacement across the heading minus its 1 s moving average);
* vertical impulse of the fore feet and of all four (N s): sums of force × sample time.

Per speed band and gait (`GroupStats`; bands are metrics.SPEED_BANDS, robot m/s, assigned by
gait_classify.band_index, the rule of the metrics' gait bands; gait "all" pools every measured gait
of the band): stride frequency 1 / mean period; mean duty factor per leg; circular mean phases;
the stride-to-stride coefficient of variation of the period and of the duty factor
(`successive_cv`); mean sway amplitude; fore share of vertical impulse (sum of the fore impulses /
sum of the totals); mean speed and its Froude number v² / (g h), h the hip height of the body
measured (`robot_hip_height`; the dog's: dog_footfalls.py).

Only the gaits of MEASURED_GAITS enter the figures: an `irregular` stride (a foot with no or two
touchdowns in it: starting, stopping, turning on the spot) has no phases, and a `standing` one
(longer than gait_classify.MAX_STRIDE) is no stride; both are counted (GroupStats.skipped).

The dog's motion is scaled to a robot before it is banded (`Scaling`): at equal Froude number
(dynamic similarity, Alexander & Jayes 1983: speeds × sqrt(h_robot / h_dog), frequencies ×
sqrt(h_dog / h_robot), lengths × h_robot / h_dog), or by the robot's motion-matching transfer (the
planner's own mapping, robots/<name>.toml [gait_transfer]: speeds × k, times × s, lengths × k s).
Froude numbers do not change under the first and do under the second.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np

from . import gait_classify, metrics, paths
from .conventions import LEGS
from .toml_file import read_toml
from .urdf import read_urdf

# m/s², standard gravity: the plants' and the Rust model's (qp/casadi_wbc.STANDARD_GRAVITY).
GRAVITY = 9.81
FORE_LEGS = ("FR", "FL")
HIND_LEGS = ("RR", "RL")
MEASURED_GAITS = ("walk", "pace", "trot", "ds-walk", "asymmetric")
ALL_GAITS = "all"
# Two strides are consecutive if one starts where the other ends, to within this much of a
# sample (times are sample times, so equal ones differ by round-off only).
CONSECUTIVE_TOLERANCE = 1e-6  # s

# The dog's fore share of vertical impulse cannot come from motion capture (no forces). Published
# force-plate figure: in steady-state locomotion dogs support 56-64 % of their body weight with the
# forelimbs (Walter & Carrier 2009, "Rapid acceleration in dogs: ground forces and body posture
# dynamics", J. Exp. Biol. 212:1930-1939, which compares that range, from steady trotting and
# galloping, with the 43 % of a rapid acceleration). Over a steady stride the vertical impulse of
# all feet equals weight × period, so the share of weight supported is the share of impulse.
DOG_FORE_IMPULSE_SHARE = 0.60
DOG_FORE_IMPULSE_SHARE_RANGE = (0.56, 0.64)
DOG_FORE_IMPULSE_SHARE_SOURCE = ("Walter & Carrier 2009, J. Exp. Biol. 212:1930: forelimbs support 56-64 % of "
                                 "body weight in steady-state locomotion (midpoint 0.60)")


@dataclass(frozen=True)
class Footfalls:
    """One recording at a fixed sample rate. Arrays are (N,); `contacts` and `vertical_force` map
    each leg of LEGS to one."""

    time: np.ndarray                                   # s
    contacts: dict[str, np.ndarray]                    # bool, stance
    speed: np.ndarray                                  # m/s, horizontal speed of the body
    lateral: np.ndarray | None = None                  # m, displacement across the heading
    vertical_force: dict[str, np.ndarray] | None = None  # N, per foot
    segment: str = ""                                  # which recording (strides never pair across)

    @property
    def step(self) -> float:
        """Sample time (s)."""
        return float(self.time[1] - self.time[0])


@dataclass(frozen=True)
class StrideRecord:
    segment: str
    t_start: float                       # s
    t_end: float                         # s
    gait: str                            # gait_classify.GAITS
    speed: float                         # m/s, mean over the stride
    duty_factor: dict[str, float]        # per leg, stance fraction
    lateral_phase: float | None          # (FL − RL touchdown) / T
    diagonal_phase: float | None         # (FR − RL touchdown) / T
    sway_amplitude: float | None = None  # m, half peak-to-peak
    fore_impulse: float | None = None    # N s, FR + FL
    total_impulse: float | None = None   # N s, all four feet

    @property
    def period(self) -> float:
        return self.t_end - self.t_start

    @property
    def frequency(self) -> float:
        return 1.0 / self.period

    @property
    def measured(self) -> bool:
        return self.gait in MEASURED_GAITS


def _float(x) -> float | None:
    return None if x is None else float(x)


def sway_amplitude(sway: np.ndarray) -> float:
    """Half the peak-to-peak of a side-to-side motion (m)."""
    return 0.5 * float(np.max(sway) - np.min(sway))


def vertical_impulse(force: np.ndarray, step: float) -> float:
    """∫ F dt (N s) of a force sampled every `step` s (rectangle rule: the samples are block means
    or held values)."""
    return float(np.sum(force) * step)


def stride_records(footfalls: Footfalls) -> list[StrideRecord]:
    """Every stride of the recording (gait_classify.classify_strides), with this module's figures."""
    f = footfalls
    t = np.asarray(f.time, dtype=float)
    classified = gait_classify.classify_strides(t, f.contacts, np.asarray(f.speed, dtype=float))
    sway = metrics.sway_of_lateral(np.asarray(f.lateral, dtype=float), f.step) if f.lateral is not None else None
    out = []
    for s in classified:
        i0, i1 = np.searchsorted(t, [s.t_start, s.t_end])
        window = slice(i0, i1 + 1)  # both touchdowns: the stride's whole swing of the sway
        fore = total = None
        if f.vertical_force is not None:
            inside = slice(i0, i1)
            fore = sum(vertical_impulse(f.vertical_force[leg][inside], f.step) for leg in FORE_LEGS)
            total = sum(vertical_impulse(f.vertical_force[leg][inside], f.step) for leg in LEGS)
        out.append(StrideRecord(
            segment=f.segment, t_start=float(s.t_start), t_end=float(s.t_end), gait=s.gait, speed=float(s.speed_command),
            duty_factor=dict(s.duty_factor), lateral_phase=_float(s.lateral_phase), diagonal_phase=_float(s.diagonal_phase),
            sway_amplitude=sway_amplitude(sway[window]) if sway is not None else None,
            fore_impulse=fore, total_impulse=total))
    return out


# --- Froude number and scaling -----------------------------------------------------------------

def froude_number(speed: float, hip_height: float) -> float:
    """Fr = v² / (g h): speed (m/s), hip height h (m)."""
    return speed * speed / (GRAVITY * hip_height)


def speed_at_froude(froude: float, hip_height: float) -> float:
    """The speed (m/s) of Froude number `froude` for hip height h (m): sqrt(Fr g h)."""
    return math.sqrt(froude * GRAVITY * hip_height)


@dataclass(frozen=True)
class Scaling:
    """Dog motion to robot units: robot (m/s) per dog (m/s), robot s per dog s, robot m per dog m."""

    name: str
    robot_speed_per_dog_speed: float
    robot_seconds_per_dog_second: float
    robot_length_per_dog_length: float


def froude_scaling(dog_hip_height: float, robot_hip_height: float) -> Scaling:
    """Equal Froude number: speeds × sqrt(h_r / h_d), times × sqrt(h_r / h_d) (frequencies ×
    sqrt(h_d / h_r)), lengths × h_r / h_d."""
    ratio = robot_hip_height / dog_hip_height
    return Scaling("froude", math.sqrt(ratio), math.sqrt(ratio), ratio)


def transfer_scaling(robot: str) -> Scaling:
    """The planner's own mapping of the dog onto `robot` (core gait/transfer.rs, from
    robots/<robot>.toml [gait_transfer]): speeds × k, times × s, lengths × k s."""
    table = read_toml(paths.robots_dir() / f"{robot}.toml", ValueError)["gait_transfer"]
    k, s = float(table["robot_speed_per_dog_speed"]), float(table["robot_seconds_per_dog_second"])
    return Scaling("transfer", k, s, k * s)


def scaled(strides: list[StrideRecord], scaling: Scaling) -> list[StrideRecord]:
    """The strides in robot units: times, speeds and sway scaled; duty factors and phases (fractions
    of a stride) and the impulse share unchanged (the impulses themselves are left unscaled)."""
    s, k, length = (scaling.robot_seconds_per_dog_second, scaling.robot_speed_per_dog_speed,
                    scaling.robot_length_per_dog_length)
    return [replace(r, t_start=r.t_start * s, t_end=r.t_end * s, speed=r.speed * k,
                    sway_amplitude=None if r.sway_amplitude is None else r.sway_amplitude * length)
            for r in strides]


def robot_hip_height(robot: str) -> float:
    """The robot's hip height (m) for its Froude number: the mean height above the floor of the four
    thigh (hip pitch) joints in its standing pose, i.e. robots/<robot>.toml stand.base_height (trunk
    origin, trunk level) plus each thigh joint's height in the trunk frame at stand.joint_angles
    (URDF forward kinematics). The thigh joint is the dog's hip joint: the leg swings about it."""
    toml = read_toml(paths.robots_dir() / f"{robot}.toml", ValueError)
    urdf = read_urdf(paths.robot_urdf(robot))
    angles = dict(zip((f"{leg}_{j}_joint" for leg in LEGS for j in ("hip", "thigh", "calf")),
                      toml["stand"]["joint_angles"]))
    heights = [urdf.joint_position(f"{leg}_thigh_joint", angles)[2] for leg in LEGS]
    return float(toml["stand"]["base_height"] + np.mean(heights))


# --- aggregation --------------------------------------------------------------------------------

def circular_mean_phase(phases) -> float | None:
    """Mean of phases (fractions of a cycle) on the circle, in [0, 1): a pace's 0.98 and 0.02
    average to 0, not 0.5."""
    p = np.asarray([x for x in phases if x is not None], dtype=float)
    if not p.size:
        return None
    angle = math.atan2(np.mean(np.sin(2 * np.pi * p)), np.mean(np.cos(2 * np.pi * p)))
    return (angle / (2 * np.pi)) % 1.0


def coefficient_of_variation(values) -> float | None:
    """std / mean (sample std, ddof 1) of all the values; None for fewer than two."""
    x = np.asarray(values, dtype=float)
    return float(np.std(x, ddof=1) / np.mean(x)) if x.size >= 2 else None


def successive_cv(values, pairs: list[tuple[int, int]]) -> float | None:
    """Stride-to-stride coefficient of variation: sqrt(mean over consecutive pairs (i, j) of
    (x_j − x_i)² / 2) / mean(x). For independent strides it estimates std / mean as the plain CV
    does, but a steady change across the group (a ramp accelerating through a band) hardly enters
    it (von Neumann's mean square successive difference). None without a pair."""
    if not pairs:
        return None
    x = np.asarray(values, dtype=float)
    d = np.array([x[j] - x[i] for i, j in pairs])
    return float(math.sqrt(np.mean(d * d) / 2.0) / np.mean(x))


def consecutive_pairs(strides: list[StrideRecord]) -> list[tuple[int, int]]:
    """Index pairs (i, i+1) of strides of one segment where the second starts as the first ends."""
    return [(i, i + 1) for i in range(len(strides) - 1)
            if strides[i].segment == strides[i + 1].segment
            and abs(strides[i + 1].t_start - strides[i].t_end) <= CONSECUTIVE_TOLERANCE]


@dataclass
class GroupStats:
    band: tuple[float, float]            # robot m/s, [low, high)
    gait: str                            # a gait of MEASURED_GAITS, or ALL_GAITS
    strides: int
    seconds: float                       # s, summed periods
    speed: float                         # m/s, mean stride speed
    froude: float                        # of `speed`, at the hip height given to aggregate()
    stride_frequency: float              # Hz, 1 / mean period
    duty_factor: dict[str, float]        # per leg, mean
    lateral_phase: float | None          # circular mean
    diagonal_phase: float | None         # circular mean
    cv_period: float | None              # successive_cv of the period
    cv_duty_factor: float | None         # successive_cv of the duty factor, mean over legs
    cv_period_overall: float | None      # coefficient_of_variation of the period
    consecutive_pairs: int
    sway_amplitude: float | None         # m, mean
    fore_impulse_share: float | None     # sum fore / sum total
    gait_counts: dict[str, int] = field(default_factory=dict)  # strides per gait
    skipped: dict[str, int] = field(default_factory=dict)      # irregular / standing strides (ALL_GAITS only)

    @property
    def duty_factor_fore(self) -> float:
        return float(np.mean([self.duty_factor[leg] for leg in FORE_LEGS]))

    @property
    def duty_factor_hind(self) -> float:
        return float(np.mean([self.duty_factor[leg] for leg in HIND_LEGS]))

    @property
    def majority_gait(self) -> str:
        return max(self.gait_counts, key=self.gait_counts.get) if self.gait_counts else self.gait


def group_stats(strides: list[StrideRecord], band: tuple[float, float], gait: str, hip_height: float,
                pairs: list[tuple[int, int]]) -> GroupStats:
    """The figures of one group of strides; `pairs` index consecutive strides within it."""
    period = np.array([s.period for s in strides])
    speed = float(np.mean([s.speed for s in strides]))
    duty = {leg: np.array([s.duty_factor[leg] for s in strides]) for leg in LEGS}
    cv_duty = [successive_cv(duty[leg], pairs) for leg in LEGS]
    sway = [s.sway_amplitude for s in strides if s.sway_amplitude is not None]
    impulses = [(s.fore_impulse, s.total_impulse) for s in strides if s.total_impulse]
    return GroupStats(
        band=band, gait=gait, strides=len(strides), seconds=float(np.sum(period)), speed=speed,
        froude=froude_number(speed, hip_height), stride_frequency=float(1.0 / np.mean(period)),
        duty_factor={leg: float(np.mean(duty[leg])) for leg in LEGS},
        lateral_phase=circular_mean_phase(s.lateral_phase for s in strides),
        diagonal_phase=circular_mean_phase(s.diagonal_phase for s in strides),
        cv_period=successive_cv(period, pairs),
        cv_duty_factor=float(np.mean(cv_duty)) if pairs else None,
        cv_period_overall=coefficient_of_variation(period),
        consecutive_pairs=len(pairs),
        sway_amplitude=float(np.mean(sway)) if sway else None,
        fore_impulse_share=(sum(f for f, _ in impulses) / sum(t for _, t in impulses)) if impulses else None,
        gait_counts=dict(Counter(s.gait for s in strides)),
    )


def aggregate(strides: list[StrideRecord], hip_height: float,
              edges=metrics.SPEED_BANDS) -> list[GroupStats]:
    """Per band (gait_classify.band_index of each stride's speed) the ALL_GAITS group, then one
    group per measured gait present, in MEASURED_GAITS order; bands without a measured stride are
    left out. `strides` in recording order (consecutive strides are found in it)."""
    bands = [gait_classify.band_index(s.speed, edges) for s in strides]
    pairs = consecutive_pairs(strides)
    out = []
    for b, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        in_band = [i for i, x in enumerate(bands) if x == b]
        skipped = Counter(strides[i].gait for i in in_band if not strides[i].measured)
        for gait in (ALL_GAITS, *MEASURED_GAITS):
            members = [i for i in in_band if strides[i].measured and (gait == ALL_GAITS or strides[i].gait == gait)]
            if not members:
                continue
            where = {i: k for k, i in enumerate(members)}
            group_pairs = [(where[i], where[j]) for i, j in pairs if i in where and j in where]
            stats = group_stats([strides[i] for i in members], (lo, hi), gait, hip_height, group_pairs)
            if gait == ALL_GAITS:
                stats.skipped = dict(skipped)
            out.append(stats)
    return out


def relative_difference(robot: float | None, dog: float | None) -> float | None:
    """(robot − dog) / dog: the acceptance figure of stride frequency and duty factor (within ±0.15)."""
    return None if robot is None or dog is None or dog == 0 else (robot - dog) / dog


def variability_ratio(robot: float | None, dog: float | None, fixed_trot: float | None) -> float | None:
    """|robot − dog| / |fixed trot − dog| of a stride-to-stride CV: below 1 the robot's variability
    is closer to the dog's than the fixed trot's is (the issue's acceptance figure)."""
    if robot is None or dog is None or fixed_trot is None or fixed_trot == dog:
        return None
    return abs(robot - dog) / abs(fixed_trot - dog)
