"""Speed and load profiles: built, read from files (one clear line for bad input), and
followed by the model: a constant profile changes nothing, the clock integrates the set
speed, the load torque follows a load step."""

import numpy as np
import pytest

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.gears.dynamics import clock_at
from planetary_ros.gears.profile import Profile, constant, load_profile, ramp, steps
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator

CFG = load_config("rig")
LOAD = CFG.operating.load_torque_nm
SENSORS = SensorConfig(sample_rate_hz=12800)


def test_the_clock_integrates_the_set_speed():
    p = ramp(1000, 2000, 2.0, LOAD, hold_s=1.0)
    table = p.clock_table(origin_s=0.5)
    t = np.linspace(0, 5, 5001)
    tau = clock_at(t, table, 0.0, 1.0)
    # tau' is the set speed over the first one, from profile time 0 (model time 0.5).
    speed = np.interp(t - 0.5, p.time_s, p.speed_rpm) / 1000
    expected = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))))
    assert np.allclose(tau, expected, atol=1e-9)


def test_a_constant_profile_changes_no_sample():
    a = Simulator(CFG, SENSORS).next_block(2000)
    b = Simulator(CFG, SENSORS, profile=constant(CFG.operating.input_speed_rpm, LOAD))
    bb = b.next_block(2000)
    assert np.array_equal(a.data, bb.data)
    assert all(
        np.array_equal(x.ticks, y.ticks) for x, y in zip(a.encoders, bb.encoders, strict=True)
    )


def test_the_load_torque_follows_a_load_step():
    p = steps([(0.0, 2000.0, LOAD), (0.5, 2000.0, 0.5 * LOAD)], ramp_s=0.1)
    sim = Simulator(CFG, SENSORS, profile=p)
    block = sim.next_block(round(2.0 * SENSORS.sample_rate_hz))
    torque = block.channel("output_torque")
    t = block.start_s + np.arange(torque.size) / SENSORS.sample_rate_hz
    before = torque[(t > 0.1) & (t < 0.45)].mean()
    after = torque[(t > 1.2) & (t < 2.0)].mean()
    assert before == pytest.approx(LOAD, rel=0.02)
    assert after == pytest.approx(0.5 * LOAD, rel=0.02)


def test_the_model_starts_at_the_profiles_first_operating_point():
    sim = Simulator(CFG, SENSORS, profile=ramp(1200, 2000, 4.0, LOAD))
    assert sim.cfg.operating.input_speed_rpm == 1200
    assert sim.model.kin.input_hz == pytest.approx(20.0)


def test_steps_become_ramps_that_end_before_the_next_step():
    p = steps([(0.0, 1000.0, LOAD), (1.0, 1500.0, LOAD), (1.2, 2000.0, LOAD)], ramp_s=0.5)
    assert p.time_s == (0.0, 1.0, 1.1, 1.2, 1.7)
    assert p.speed_rpm == (1000.0, 1000.0, 1500.0, 1500.0, 2000.0)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("ramp: {start_rpm: 1000, end_rpm: 2500}", r"p.yaml: ramp: duration_s: missing"),
        ("ramp: {start_rpm: 1000, end_rpm: 2500, duration_s: 10, speed: 3}",
         r"p.yaml: ramp: 'speed': unknown key"),
        ("ramp: {start_rpm: -5, end_rpm: 2500, duration_s: 10}",
         r"knot 0 speed_rpm: -5: must be in \[10, 10000\] rpm"),
        ("spin: {}", r"p.yaml: 'spin': not a profile kind"),
        ("table: {time_s: [0, 2, 1], speed_rpm: [1, 2, 3], load_nm: [1, 1, 1]}",
         r"p.yaml: knot 2 time_s: 1: times must increase"),
        ("steps: {points: [{at_s: 0}, {at_s: 1, speed_rpm: nan}]}",
         r"p.yaml: steps: points\[1\]: speed_rpm: 'nan': must be a number"),
        ("constant: {speed_rpm: 1000, load_nm: 1e9}",
         r"knot 0 load_nm: 1000000000: must be in \[0, 20000\]"),
    ],
)  # fmt: skip
def test_a_bad_profile_file_is_one_line_naming_the_file_key_and_value(tmp_path, text, message):
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as err:
        load_profile(path, CFG)
    assert "\n" not in str(err.value)


def test_a_csv_table_profile(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("# a run-up\ntime_s,speed_rpm,load_nm\n0,1000,500\n10,2500,500\n")
    p = load_profile(path, CFG)
    assert p == Profile((0.0, 10.0), (1000.0, 2500.0), (500.0, 500.0), str(path))
    path.write_text("time_s,speed_rpm,load_nm\n0,1000,500\n\n# a comment\n10,fast,500\n")
    with pytest.raises(InputError, match=r"p.csv: row 5 speed_rpm: 'fast': not a number"):
        load_profile(path, CFG)
