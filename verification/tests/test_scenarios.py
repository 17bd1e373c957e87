"""Scenario files (verification/scenarios/*.toml) parse, mean what they say, and bad files fail
with a message that names the file and what was expected. No FMU needed except where the
archive fixture is used (range check against the FMU's cmd.* variables)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from animal_gaits_verify import cosim, scenarios
from animal_gaits_verify.fmu import Command

EXPECTED = {"stand", "const_0.8", "ramp", "turn", "sideways", "mixed_60s"}


def test_every_shipped_scenario_parses():
    assert EXPECTED <= set(scenarios.scenario_names())
    for name in scenarios.scenario_names():
        sc = scenarios.load_scenario(name)
        assert sc.name == name and sc.duration > 0 and sc.description
        assert sc.knots[0, 0] == 0.0


def test_ramp_is_the_papers_fig6_profile_relative_to_the_start_of_walking():
    sc = scenarios.load_scenario("ramp")
    start = 2.0  # rise 1.5 s + start delay 0.5 s
    profile = cosim.scenario_profile(sc, start)
    assert sc.run_duration(start) == pytest.approx(start + 30.0)
    assert profile.at(0.0) == Command()
    assert profile.at(start) == Command()
    assert profile.at(start + 15.0).vx == pytest.approx(0.45)
    assert profile.at(start + 30.0).vx == pytest.approx(0.9)
    assert profile.at(start + 100.0).vx == pytest.approx(0.9)  # held after the last knot
    assert not profile.is_stand
    # A shorter run scales the knot times: the ramp still ends at 0.9 m/s.
    short = cosim.scenario_profile(sc, start, duration=start + 10.0)
    assert short.at(start + 5.0).vx == pytest.approx(0.45)
    assert short.at(start + 10.0).vx == pytest.approx(0.9)


def test_stand_scenario_runs_the_stand_gait():
    profile = cosim.scenario_profile(scenarios.load_scenario("stand"), 1.5)
    assert profile.is_stand


def test_mixed_scenario_interpolates_between_knots():
    sc = scenarios.load_scenario("mixed_60s")
    start = 1.5
    profile = cosim.scenario_profile(sc, start)
    k = sc.knots
    for (t0, *c0), (t1, *c1) in zip(k[:-1], k[1:]):
        mid = profile.at(start + 0.5 * (t0 + t1))
        assert np.allclose([mid.vx, mid.vy, mid.wz], 0.5 * (np.array(c0) + np.array(c1)))


def test_the_command_syntax_still_works():
    ramp = cosim.parse_profile("ramp:0.6", duration=10.0, walking_start=2.0)
    assert ramp.at(2.0) == Command() and ramp.at(10.0).vx == pytest.approx(0.6)
    assert cosim.parse_profile("0.3,0,0.1", 5.0, 1.5).at(3.0) == Command(0.3, 0.0, 0.1)
    assert cosim.parse_profile("stand", 5.0, 1.5).is_stand


BAD_FILES = {
    "no_duration": ('knots = [[0.0, 0.1, 0.0, 0.0]]\n', "expected `duration` = a positive number"),
    "negative_duration": ('duration = -1.0\nknots = [[0.0, 0.1, 0.0, 0.0]]\n', "expected `duration`"),
    "no_knots": ('duration = 5.0\n', "expected `knots`"),
    "short_row": ('duration = 5.0\nknots = [[0.0, 0.1, 0.0]]\n', "knot 1 is [0.0, 0.1, 0.0]; expected [t, vx, vy, wz]"),
    "text_in_row": ('duration = 5.0\nknots = [[0.0, "fast", 0.0, 0.0]]\n', "expected [t, vx, vy, wz]"),
    "first_not_zero": ('duration = 5.0\nknots = [[1.0, 0.1, 0.0, 0.0]]\n', "the first knot must be at t = 0"),
    "not_increasing": ('duration = 5.0\nknots = [[0.0, 0.1, 0.0, 0.0], [2.0, 0.2, 0, 0], [2.0, 0.3, 0, 0]]\n',
                       "knot times must increase strictly; knot 3 (t = 2)"),
    "after_end": ('duration = 5.0\nknots = [[0.0, 0.1, 0.0, 0.0], [6.0, 0.2, 0, 0]]\n', "after the end of the scenario"),
    "unknown_key": ('duration = 5.0\nspeed = 3\nknots = [[0.0, 0.1, 0.0, 0.0]]\n', "unknown key(s) speed"),
    "not_toml": ('duration = = 5\n', "not valid TOML"),
    "bad_gait": ('duration = 5.0\ngait = 3\nknots = [[0.0, 0.1, 0.0, 0.0]]\n', "expected `gait`"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_files_name_the_file_and_what_was_expected(tmp_path: Path, case):
    text, expected = BAD_FILES[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    with pytest.raises(scenarios.ScenarioError) as err:
        scenarios.load_scenario(str(path))
    assert str(path) in str(err.value)
    assert expected in str(err.value)


def test_unknown_names_and_missing_files_are_clear():
    with pytest.raises(scenarios.ScenarioError, match="unknown scenario 'nope' .*available: .*ramp"):
        scenarios.load_scenario("nope")
    with pytest.raises(scenarios.ScenarioError, match="scenario file not found: .*missing.toml"):
        scenarios.load_scenario("/nonexistent/missing.toml")


def test_cli_rejects_a_bad_scenario_with_exit_status_2(tmp_path: Path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('duration = 5.0\nknots = [[0.0, 0.1]]\n')
    assert cosim.main(["--scenario", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gaits-cosim: error: ") and str(path) in err[0]


def test_scenario_speeds_are_checked_against_the_fmu(archive, tmp_path: Path):
    path = tmp_path / "too_fast.toml"
    path.write_text('duration = 5.0\nknots = [[0.0, 0.0, 0.0, 0.0], [5.0, 9.0, 0.0, 0.0]]\n')
    with pytest.raises(cosim.CosimError, match=r"cmd.vx = 9.0 is outside \["):
        cosim.scenario_profile(scenarios.load_scenario(str(path)), 1.5, archive=archive)
    for name in scenarios.scenario_names():
        cosim.scenario_profile(scenarios.load_scenario(name), 1.5, archive=archive)


def test_walking_starts_when_the_fmu_parameters_say(archive):
    """Knot times count from cosim.walking_start(), read from the FMU's parameters; the FMU's own
    first swing (some but not all of the contact outputs at 1; they are all 0 while standing)
    must come after that moment and within one trot
    half-period (0.25 s) of it, for the default and for a changed locomotion.start_delay."""
    default = cosim.walking_start(archive)
    assert default == pytest.approx(float(archive.variables["stand.rise_time"].start)
                                    + float(archive.variables["locomotion.start_delay"].start))
    for delay in (None, 0.1):
        parameters = {"stand.rise_time": 0.5} | ({} if delay is None else {"locomotion.start_delay": delay})
        start = cosim.walking_start(archive, parameters)
        run = cosim.run_cosim("aliengo", "mujoco", start + 0.6, Command(0.2, 0.0, 0.0), parameters,
                              archive=archive, progress=False, strings={"gait": "trot"})
        assert run.failure is None, run.failure
        contact = np.stack([run.column(f"contact[{i}]") for i in range(1, 5)], axis=1)
        stance = np.sum(contact > 0.5, axis=1)
        first_swing = run.time[np.argmax((stance > 0) & (stance < 4))]
        assert start <= first_swing <= start + 0.25, (delay, start, first_swing)
