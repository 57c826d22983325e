"""The run request: one frozen, checked description of a simulation run that every command
and the simulator node build and hand on."""

import dataclasses
import re

import pytest

from planetary_ros.errors import InputError, named_as, shown
from planetary_ros.gears.config import from_dict, load_config
from planetary_ros.gears.kinematics import highest_analysed_line_hz, kinematics
from planetary_ros.gears.presets import accuracy_grade, measured_like, perfect
from planetary_ros.gears.profile import ramp
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.runs.request import MAX_DURATION_S, RunRequest

RIG = load_config("rig")
DAY = "must be in (0, 86400] s (a day; longer runs: several bags)"


def test_its_defaults_are_a_perfect_rig_at_the_sensors_rate_and_integrator():
    request = RunRequest(RIG)
    sensors, imperfections = request.settings()
    assert sensors == SensorConfig()
    assert imperfections == perfect().imperfections
    assert request.duration_s is None and request.profile is None
    assert request.operating_config == RIG


def test_it_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        RunRequest(RIG).seed = 3  # type: ignore[misc]


def test_measured_like_and_a_grade_take_the_presets_at_the_requests_rate():
    ml = RunRequest(RIG, measured_like=True, seed=5, sample_rate_hz=51200.0, integrator="rk4")
    sensors, imperfections = ml.settings()
    want = measured_like(5)
    assert imperfections == want.imperfections
    assert sensors == dataclasses.replace(want.sensors, sample_rate_hz=51200.0, integrator="rk4")
    graded = RunRequest(RIG, accuracy_grade=6, seed=2).settings()
    assert graded.imperfections == accuracy_grade(6, 2).imperfections


def test_a_configs_errors_section_applies_when_the_request_names_none():
    raw = RIG.to_dict()
    raw["errors"] = {"accuracy_grade": 7, "seed": 4}
    cfg = from_dict(raw)
    settings = RunRequest(cfg).settings()
    assert settings.imperfections.accuracy_grade == 7
    assert settings.imperfections.seed == 4
    assert settings.sensors == measured_like(4).sensors
    # One asked for in the request wins over the config's.
    assert RunRequest(cfg, accuracy_grade=5, seed=1).settings().imperfections.accuracy_grade == 5
    assert RunRequest(cfg, measured_like=True).settings().imperfections.accuracy_grade == 0


@pytest.mark.parametrize(
    ("fields", "line"),
    [
        ({"duration_s": 0.0}, f"duration_s: 0: {DAY}"),
        ({"duration_s": MAX_DURATION_S + 1}, f"duration_s: 86401: {DAY}"),
        ({"seed": -1}, "seed: -1: must be >= 0"),
        ({"accuracy_grade": 12}, "accuracy_grade: 12: must be an integer in 1..11"),
        (
            {"accuracy_grade": 6, "measured_like": True},
            "accuracy_grade: 6: cannot be combined with measured_like",
        ),
        ({"integrator": "euler"}, "integrator: 'euler': must be one of rk4, rk4-switch"),
        ({"sample_rate_hz": 2e6}, "sample_rate_hz: 2000000: must be in (0, 1e+06] Hz"),
        ({"sample_rate_hz": -1.0}, "sample_rate_hz: -1: must be in (0, 1e+06] Hz"),
        ({"harmonics": -1}, "harmonics: -1: must be >= 1 (0: every one in band)"),
    ],
)
def test_a_field_that_cannot_run_is_refused_by_name_with_its_value(fields, line):
    with pytest.raises(InputError) as caught:
        RunRequest(RIG, **fields)
    assert str(caught.value) == line
    assert caught.value.where == line.split(":")[0]


def test_the_rate_must_carry_every_analysed_line_at_the_fastest_speed():
    # Every harmonic in band (the default): only the first must fit.
    first = highest_analysed_line_hz(kinematics(RIG), 1)
    RunRequest(RIG, sample_rate_hz=2 * first + 1)
    with pytest.raises(InputError, match=r"\(harmonic 1 of the mesh frequency"):
        RunRequest(RIG, sample_rate_hz=2 * first)
    # A cap L asks the rate to carry harmonic L.
    top = highest_analysed_line_hz(kinematics(RIG), 5)
    RunRequest(RIG, sample_rate_hz=2 * top + 1, harmonics=5)  # carries harmonic 5
    at_limit = rf"^sample_rate_hz: {re.escape(shown(2 * top))}: must exceed twice"
    with pytest.raises(InputError, match=at_limit):
        RunRequest(RIG, sample_rate_hz=2 * top, harmonics=5)
    # A run-up to twice the speed doubles every line: the same rate no longer carries them.
    speed = RIG.operating.input_speed_rpm
    up = ramp(speed, 2 * speed, 5.0, RIG.operating.load_torque_nm)
    with pytest.raises(InputError, match=rf"at {2 * speed:g} rpm\)$"):
        RunRequest(RIG, profile=up, sample_rate_hz=2 * top + 1, harmonics=5)
    RunRequest(RIG, profile=up, sample_rate_hz=4 * top + 1, harmonics=5)
    # Fewer analysed harmonics ask less of the rate.
    RunRequest(RIG, sample_rate_hz=top, harmonics=2)


def test_a_layer_above_names_the_field_as_its_user_typed_it():
    with pytest.raises(InputError) as caught, named_as({"sample_rate_hz": "--sample-rate"}):
        RunRequest(RIG, sample_rate_hz=1000.0)
    assert str(caught.value).startswith("--sample-rate: 1000: must exceed twice")
    # An error of another field passes through as it was.
    with pytest.raises(InputError, match=r"^seed: -2:"), named_as({"sample_rate_hz": "x"}):
        RunRequest(RIG, seed=-2)


def test_the_simulator_runs_the_request_at_its_first_operating_point():
    load = RIG.operating.load_torque_nm
    request = RunRequest(RIG, duration_s=1.0, profile=ramp(1200.0, 1800.0, 1.0, load))
    sim = request.simulator()
    assert sim.cfg.operating.input_speed_rpm == 1200.0
    assert sim.cfg == request.operating_config
    assert sim.sensors == request.settings().sensors
