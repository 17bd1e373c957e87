"""gait_stats.py (issue #16): the statistics on synthetic footfalls with known answers, band
assignment, Froude arithmetic, the robot paths (a co-simulation folder and a plan CSV written
here), and the dog's figures on two real MANN clips.

Synthetic footfalls are built on an integer sample grid (1 kHz unless said): each foot's stance
starts and ends on a sample, so periods, duty factors and phases are exact and the known answers
hold to round-off (REL).

The real clips (../shared/mocap, read in place, cached under the test's tmp folder) are skipped
when missing, except under CI, where that fails.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from animal_gaits_verify import dog_footfalls, gait_classify, gait_stats, gait_stats_report, metrics, paths
from animal_gaits_verify import robot_footfalls
from animal_gaits_verify.conventions import LEGS
from animal_gaits_verify.cosim_result import CosimResult
from animal_gaits_verify.fmu import INPUT_NAMES, OUTPUT_NAMES
from conftest import require_mann_clips

REL = 1e-9
RATE = 1000  # samples per second


def synthetic(periods, duty, offsets, rate=RATE, speed=0.5, lateral_amplitude=None, forces=None):
    """Footfalls of consecutive strides. periods: samples per stride (ints); duty: per stride, the
    stance fraction of every foot (a float or a sequence); offsets: each leg's touchdown as a fraction
    of its stride (RL 0). Returns (Footfalls, per-stride stance samples)."""
    periods = np.asarray(periods, dtype=int)
    duty = np.broadcast_to(np.asarray(duty, dtype=float), periods.shape)
    starts = np.concatenate([[0], np.cumsum(periods)])
    n = int(starts[-1])
    contacts = {leg: np.zeros(n, dtype=bool) for leg in LEGS}
    stance = np.rint(duty * periods).astype(int)
    for i, (s, p, d) in enumerate(zip(starts[:-1], periods, stance)):
        for leg in LEGS:
            a = s + int(round(offsets[leg] * p))
            contacts[leg][a:min(a + d, n)] = True
    t = np.arange(n) / rate
    lateral = None
    if lateral_amplitude is not None:
        phase = np.interp(np.arange(n), starts, np.arange(len(starts)))  # strides, fractional
        lateral = lateral_amplitude * np.sin(2 * np.pi * phase)
    vertical = None
    if forces is not None:
        vertical = {leg: np.where(contacts[leg], forces[leg], 0.0) for leg in LEGS}
    return gait_stats.Footfalls(time=t, contacts=contacts, speed=np.full(n, speed), lateral=lateral,
                                vertical_force=vertical, segment="synthetic"), stance


WALK = {"RL": 0.0, "FL": 0.25, "RR": 0.5, "FR": 0.75}    # lateral-sequence walk
TROT = {"RL": 0.0, "FR": 0.0, "RR": 0.5, "FL": 0.5}
PACE = {"RL": 0.0, "FL": 0.0, "RR": 0.5, "FR": 0.5}


def only_group(footfalls, gait, hip_height=0.4):
    strides = gait_stats.stride_records(footfalls)
    groups = [g for g in gait_stats.aggregate(strides, hip_height) if g.gait == gait]
    assert len(groups) == 1, [(g.band, g.gait) for g in gait_stats.aggregate(strides, hip_height)]
    return strides, groups[0]


def phase_distance(a, b):
    """Distance on the unit circle of phases."""
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


# ------------------------------------------------------------------ known answers

def test_walk_1hz_duty_075_lateral_025():
    f, _ = synthetic([RATE] * 20, 0.75, WALK, speed=0.2)
    strides, g = only_group(f, "walk")
    # 20 cycles; the first RL stance starts the recording, so it is no touchdown (none before it
    # is seen): 19 touchdowns, 18 strides between them
    assert g.strides == 18
    assert g.stride_frequency == pytest.approx(1.0, rel=REL)
    for leg in LEGS:
        assert g.duty_factor[leg] == pytest.approx(0.75, rel=REL)
    assert g.lateral_phase == pytest.approx(0.25, abs=REL)
    assert g.diagonal_phase == pytest.approx(0.75, abs=REL)
    assert g.cv_period == pytest.approx(0.0, abs=REL) and g.cv_duty_factor == pytest.approx(0.0, abs=REL)
    assert g.consecutive_pairs == 17
    assert g.speed == pytest.approx(0.2, rel=REL)
    assert g.froude == pytest.approx(0.2 ** 2 / (gait_stats.GRAVITY * 0.4), rel=REL)


def test_trot_with_flight_duty_038():
    f, _ = synthetic([RATE // 2] * 30, 0.38, TROT, speed=0.8)
    down = np.column_stack([f.contacts[leg] for leg in LEGS])
    # the pattern has flight: 2 x (0.5 - 0.38) of each stride with no foot down
    assert np.mean(~down.any(axis=1)) == pytest.approx(0.24, abs=2 / RATE)
    _, g = only_group(f, "trot")
    assert g.stride_frequency == pytest.approx(2.0, rel=REL)
    assert g.duty_factor_fore == pytest.approx(0.38, rel=REL) and g.duty_factor_hind == pytest.approx(0.38, rel=REL)
    assert g.lateral_phase == pytest.approx(0.5, abs=REL)
    assert phase_distance(g.diagonal_phase, 0.0) < REL
    assert g.band == (metrics.SPEED_BANDS[2], metrics.SPEED_BANDS[3])


def test_pace_phases_average_on_the_circle():
    # FL touches down 0.02 of a stride before RL: lateral phase 0.98, a pace
    f, _ = synthetic([800] * 21, 0.6, {**PACE, "FL": 0.98}, speed=0.4)
    _, g = only_group(f, "pace")
    assert g.lateral_phase == pytest.approx(0.98, abs=REL)
    assert g.diagonal_phase == pytest.approx(0.5, abs=REL)
    # 0.98 and 0.02 average to 0 on the circle, not to 0.5
    assert phase_distance(gait_stats.circular_mean_phase([0.98, 0.02, 0.99, 0.01]), 0.0) < REL


def test_alternating_periods_give_the_exact_stride_to_stride_cv():
    eps = 0.05
    periods = [round(800 * (1 + eps)), round(800 * (1 - eps))] * 20
    f, _ = synthetic(periods, 0.4, TROT)
    strides, g = only_group(f, "trot")
    measured = np.array([s.period for s in strides])
    d = np.diff(measured)
    assert g.cv_period == pytest.approx(math.sqrt(np.mean(d ** 2) / 2) / np.mean(measured), rel=REL)
    # alternation by ±eps: successive differences of 2 eps T, so the CV is sqrt(2) eps
    assert g.cv_period == pytest.approx(math.sqrt(2) * eps, rel=1e-3)


def test_a_steady_ramp_of_stride_period_hardly_enters_the_stride_to_stride_cv():
    periods = np.linspace(1000, 600, 41).round().astype(int)  # 10 ms shorter every stride
    f, _ = synthetic(periods, 0.4, TROT)
    strides, g = only_group(f, "trot")
    assert g.cv_period_overall > 0.1                      # the ramp itself
    step = 0.010 / math.sqrt(2)                           # |ΔT| = 10 ms every stride
    assert g.cv_period == pytest.approx(step / np.mean([s.period for s in strides]), rel=1e-6)
    assert g.cv_period < 0.015


def test_jittered_gait_with_known_cv():
    """Independent jitter, CV 0.05 of period and of duty factor (each leg's stance inside the RL
    stride, so the duty factor of the stride is the generated one): the estimates come within 15 %
    of 0.05 over 400 strides (their standard error there is about 4 %)."""
    rng = np.random.default_rng(16)
    n = 400
    periods = np.rint(rng.normal(500, 25, n)).astype(int)
    duty = rng.normal(0.40, 0.02, n)
    f, stance = synthetic(periods, duty, TROT)
    strides, g = only_group(f, "trot")
    assert g.cv_period == pytest.approx(0.05, rel=0.15)
    assert g.cv_duty_factor == pytest.approx(0.05, rel=0.15)
    # and exactly what the generated strides give: the records are generated strides 1 to n - 2
    # (the first RL stance starts the recording, the last stride has no touchdown after it)
    generated = stance[1:-1] / periods[1:-1]
    assert [s.duty_factor["RL"] for s in strides] == pytest.approx(list(generated), rel=REL)


def test_sway_amplitude_and_fore_impulse_share():
    forces = {"FR": 120.0, "FL": 120.0, "RR": 80.0, "RL": 80.0}
    f, _ = synthetic([RATE] * 20, 0.75, WALK, lateral_amplitude=0.02, forces=forces)
    strides, g = only_group(f, "walk")
    # a sway at the stride frequency: its 1 s average is 0 away from the ends
    inner = [s.sway_amplitude for s in strides[1:-1]]
    assert inner == pytest.approx([0.02] * len(inner), rel=1e-3)
    # equal duty factors: the share is the fore force's share, 120 / (120 + 80)
    assert g.fore_impulse_share == pytest.approx(0.6, rel=REL)
    assert strides[3].total_impulse == pytest.approx(0.75 * (2 * 120 + 2 * 80), rel=REL)


def test_irregular_and_standing_strides_are_counted_not_measured():
    f, _ = synthetic([RATE] * 10, 0.75, WALK, speed=0.2)
    contacts = {leg: np.concatenate([f.contacts[leg], np.ones(4 * RATE, dtype=bool), f.contacts[leg]]) for leg in LEGS}
    n = len(contacts["RL"])
    joined = gait_stats.Footfalls(np.arange(n) / RATE, contacts, np.full(n, 0.2), segment="stop")
    strides = gait_stats.stride_records(joined)
    [g] = [x for x in gait_stats.aggregate(strides, 0.4) if x.gait == gait_stats.ALL_GAITS]
    assert g.skipped == {"standing": 1}
    # the first walk's 9 touchdowns and the one that starts the standing block bound 9 strides; the
    # second walk's stance continues the block's, so its 9 touchdowns bound 8
    assert g.strides == 17


def test_strides_pair_only_within_a_segment():
    a, _ = synthetic([RATE] * 6, 0.75, WALK, speed=0.2)
    b, _ = synthetic([RATE] * 6, 0.75, WALK, speed=0.2)
    b = gait_stats.Footfalls(b.time, b.contacts, b.speed, segment="other")  # same times, another recording
    strides = gait_stats.stride_records(a) + gait_stats.stride_records(b)
    assert len(gait_stats.consecutive_pairs(strides)) == 2 * (4 - 1)  # 4 strides in each


# ------------------------------------------------------------------ bands and Froude

@pytest.mark.parametrize("speed,band", [(0.0, 0), (0.299, 0), (0.3, 1), (0.599, 1), (0.6, 2), (1.49, 2),
                                        (1.5, None), (-0.01, None)])
def test_band_assignment_uses_the_metrics_bands(speed, band):
    assert metrics.SPEED_BANDS == (0.0, 0.3, 0.6, 1.5)
    assert gait_classify.band_index(speed, metrics.SPEED_BANDS) == band


def test_strides_go_to_the_band_of_their_speed():
    slow, _ = synthetic([RATE] * 6, 0.75, WALK, speed=0.25)
    fast, _ = synthetic([RATE // 2] * 6, 0.38, TROT, speed=0.65)
    fast = gait_stats.Footfalls(fast.time, fast.contacts, fast.speed, segment="fast")
    groups = gait_stats.aggregate(gait_stats.stride_records(slow) + gait_stats.stride_records(fast), 0.4)
    assert {(g.band, g.gait) for g in groups} == {((0.0, 0.3), "all"), ((0.0, 0.3), "walk"),
                                                   ((0.6, 1.5), "all"), ((0.6, 1.5), "trot")}


def test_froude_arithmetic():
    h_dog, h_robot = 0.39, 0.4245
    assert gait_stats.froude_number(1.0, h_dog) == pytest.approx(1.0 / (9.81 * 0.39), rel=REL)
    assert gait_stats.speed_at_froude(gait_stats.froude_number(0.7, h_robot), h_robot) == pytest.approx(0.7, rel=REL)
    s = gait_stats.froude_scaling(h_dog, h_robot)
    assert s.robot_speed_per_dog_speed == pytest.approx(math.sqrt(h_robot / h_dog), rel=REL)
    assert 1 / s.robot_seconds_per_dog_second == pytest.approx(math.sqrt(h_dog / h_robot), rel=REL)  # frequency
    assert s.robot_length_per_dog_length == pytest.approx(h_robot / h_dog, rel=REL)
    f, _ = synthetic([RATE] * 8, 0.75, WALK, speed=1.0, lateral_amplitude=0.02)
    dog = gait_stats.stride_records(f)
    robot = gait_stats.scaled(dog, s)
    for d, r in zip(dog, robot):
        assert gait_stats.froude_number(r.speed, h_robot) == pytest.approx(gait_stats.froude_number(d.speed, h_dog), rel=REL)
        assert r.frequency == pytest.approx(d.frequency * math.sqrt(h_dog / h_robot), rel=REL)
        assert r.duty_factor == d.duty_factor and r.lateral_phase == d.lateral_phase
        assert r.sway_amplitude == pytest.approx(d.sway_amplitude * h_robot / h_dog, rel=REL)


def test_transfer_scaling_and_hip_heights_from_the_robot_files():
    t = gait_stats.transfer_scaling("aliengo")
    assert (t.robot_speed_per_dog_speed, t.robot_seconds_per_dog_second) == (0.4, 1.0)
    assert gait_stats.transfer_scaling("a1").robot_seconds_per_dog_second == 0.7
    # the thigh joints of these robots sit level with the trunk origin at hip angle 0
    assert gait_stats.robot_hip_height("aliengo") == pytest.approx(0.42446229354825027, abs=1e-12)
    assert gait_stats.robot_hip_height("a1") == pytest.approx(0.2686439873082658, abs=1e-12)


def test_acceptance_figures():
    assert gait_stats.relative_difference(1.15, 1.0) == pytest.approx(0.15)
    assert gait_stats.variability_ratio(0.06, 0.08, 0.0) == pytest.approx(0.25)
    assert gait_stats.variability_ratio(0.06, 0.08, None) is None


# ------------------------------------------------------------------ robot paths

def fake_run(tmp_path, robot="aliengo", rate=480, seconds=12.0, walking_start=2.0):
    """A gaits-cosim folder of a trot at 2 Hz, duty 0.4, 0.45 m/s, fore feet 1.5 x the hind load."""
    n = int(seconds * rate)
    t = np.arange(n) / rate
    phase = ((t - walking_start) * 2.0) % 1.0
    down = {leg: np.where(t < walking_start, True, ((phase - TROT[leg]) % 1.0) < 0.4) for leg in LEGS}
    inputs = np.zeros((n, len(INPUT_NAMES)))
    outputs = np.zeros((n, len(OUTPUT_NAMES)))
    inputs[:, INPUT_NAMES.index("base.quat[1]")] = 1.0
    inputs[:, INPUT_NAMES.index("base.v[1]")] = np.where(t < walking_start, 0.0, 0.45)
    for k, leg in enumerate(LEGS):
        outputs[:, OUTPUT_NAMES.index(f"contact[{k + 1}]")] = down[leg]
    plant = {"plant.tilt": np.zeros(n), "plant.non_foot_force": np.zeros(n)}
    for leg in LEGS:
        plant[f"plant.foot_fz.{leg}"] = np.where(down[leg], 300.0 if leg in gait_stats.FORE_LEGS else 200.0, 0.0)
    result = CosimResult(robot=robot, plant="mujoco", step_size=1 / rate, nominal_base_height=0.42, rise_time=1.0,
                         walking_start=walking_start, time=t, inputs=inputs, outputs=outputs, plant_columns=plant,
                         gait="trot")
    run = tmp_path / "run"
    run.mkdir()
    result.write_csv(run / "cosim.csv")
    (run / "summary.json").write_text(json.dumps(result.summary()))
    return run


def test_cosim_folder_planned_and_plant_footfalls(tmp_path):
    run = CosimResult.read_run(fake_run(tmp_path))
    assert run.walking_start == pytest.approx(2.0) and run.gait == "trot"
    for which in (robot_footfalls.PLANNED, robot_footfalls.PLANT):
        f = robot_footfalls.cosim_footfalls(run, which)
        assert f.step == pytest.approx(1 / 60)
        _, g = only_group(f, "trot", gait_stats.robot_hip_height("aliengo"))
        assert g.band == (0.3, 0.6)
        assert g.speed == pytest.approx(0.45, rel=1e-9)
        assert g.stride_frequency == pytest.approx(2.0, rel=1e-9)
        assert g.duty_factor_fore == pytest.approx(0.4, abs=1 / 30)  # 60 Hz blocks: 1/30 of a stride
        if which == robot_footfalls.PLANT:
            assert g.fore_impulse_share == pytest.approx(0.6, abs=0.01)
        else:
            assert g.fore_impulse_share is None


def test_plan_csv_footfalls(tmp_path):
    f, _ = synthetic([30] * 40, 0.7, WALK, rate=60, speed=0.25)   # 2 Hz at 60 frames per second
    csv = tmp_path / "plan.csv"
    columns = {"t": f.time, "cmd_vx": f.speed, "cmd_vy": 0 * f.speed, "cmd_wz": 0 * f.speed, "vx": f.speed,
               "vy": 0 * f.speed, "wz": 0 * f.speed, **{f"contact_{leg}": f.contacts[leg].astype(int) for leg in LEGS},
               "base_height": 0 * f.speed + 0.4}
    np.savetxt(csv, np.column_stack(list(columns.values())), delimiter=",", header=",".join(columns), comments="",
               fmt="%.6f")
    _, g = only_group(robot_footfalls.plan_footfalls(csv), "walk")
    assert g.stride_frequency == pytest.approx(2.0, rel=1e-6)
    assert g.duty_factor_hind == pytest.approx(0.7, rel=1e-6)


def test_report_refuses_to_write_into_the_repository():
    with pytest.raises(gait_stats_report.ReportError):
        gait_stats_report.refuse_repository_output(paths.REPO_ROOT / "docs" / "stats")
    gait_stats_report.refuse_repository_output(paths.REPO_ROOT / "target" / "gait_stats")


def test_help_runs(capsys):
    with pytest.raises(SystemExit) as exit_info:
        gait_stats_report.main(["--help"])
    assert exit_info.value.code == 0
    assert "--run" in capsys.readouterr().out


# ------------------------------------------------------------------ the real dog

WALK_CLIP = "D1_047z_KAN01_005.bvh"       # walking 0.3-1.1 m/s with turns (manifest)
TROT_CLIP = "D1_009_KAN01_002.bvh"        # trot 1.9-2.0 m/s


@pytest.fixture(scope="module")
def real_segments(tmp_path_factory):
    require_mann_clips()
    return dog_footfalls.load_segments(paths.MANN_DIR, paths.MANN_MANIFEST, [WALK_CLIP, TROT_CLIP],
                                       cache_dir=tmp_path_factory.mktemp("dog-cache"))


def test_real_dog_walk_and_trot_are_plausible(real_segments):
    """The notes' figures (motion-matching-and-mocap.md A.4, A.7, C.3): hip joints 0.38-0.40 m high
    standing; a walk's duty factor 0.6-0.8 at 1.0-1.4 Hz; a trot near 2 Hz with the hind duty factor
    near 0.3 and the lateral phase near 0.5."""
    h = dog_footfalls.dog_hip_height(real_segments)
    assert 0.37 < h < 0.41
    strides = {clip: [r for s in real_segments if s.clip == clip for r in gait_stats.stride_records(s.footfalls())]
               for clip in (WALK_CLIP, TROT_CLIP)}
    wide = (0.0, 3.0)
    [walk] = [g for g in gait_stats.aggregate(strides[WALK_CLIP], h, wide) if g.gait == "walk"]
    assert walk.strides >= 15
    assert 0.6 <= walk.duty_factor_fore <= 0.8 and 0.6 <= walk.duty_factor_hind <= 0.8
    assert 0.7 <= walk.stride_frequency <= 1.4
    assert 0.1 <= walk.lateral_phase <= 0.35
    [trot] = [g for g in gait_stats.aggregate(strides[TROT_CLIP], h, wide) if g.gait == "trot"]
    assert trot.strides >= 5
    assert 1.6 <= trot.speed <= 2.3 and 1.7 <= trot.stride_frequency <= 2.4
    assert 0.15 <= trot.duty_factor_hind <= 0.45
    assert phase_distance(trot.lateral_phase, 0.5) <= 0.12
    assert 0.002 <= trot.sway_amplitude <= 0.05


def test_report_on_real_clips(real_segments, tmp_path):
    out = tmp_path / "report"
    code = gait_stats_report.main(["--clips", f"{WALK_CLIP},{TROT_CLIP}", "--out", str(out)])
    assert code == 0
    text = (out / "stats.md").read_text()
    assert "Fr 0.000–0.022" in text and "dog → aliengo, Froude" in text
    data = json.loads((out / "stats.json").read_text())
    assert data["dog_fore_impulse_share"]["value"] == gait_stats.DOG_FORE_IMPULSE_SHARE
    assert (out / "aliengo_stride_frequency.png").stat().st_size > 0
