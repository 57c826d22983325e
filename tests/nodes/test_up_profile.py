"""`up --profile`: the live rig follows a run-up, and the analyser's reports say the speed
each window was read at, so a report can be placed on the run-up."""

import itertools

import numpy as np
import pytest

from planetary_ros.bag import BagReader
from planetary_ros.msgs import topics

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]


def test_the_live_rig_runs_up_and_each_report_names_its_speed(processes, tmp_path):
    profile = tmp_path / "up.yaml"
    profile.write_text("ramp: {start_rpm: 1500, end_rpm: 2000, duration_s: 6}\n")
    bag = tmp_path / "run"
    up = processes.cli(
        "up", "rig", "--duration", "8", "--profile", str(profile), "--record", str(bag)
    )
    _, err = up.communicate(timeout=180)
    assert up.returncode == 0, err
    reader = BagReader(bag)
    reports = [reader.decode(m) for m in reader.messages([topics.TUNING_REPORT.name])]
    assert len(reports) >= 12
    # The stream starts with the recorder's first block (every block from 0 is recorded);
    # the analyser's first window may start later on a busy machine.
    first = reader.decode(next(iter(reader.messages([topics.SIGNALS.name]))))
    assert first.sequence == 0
    t0 = first.header.stamp.sec + first.header.stamp.nanosec / 1e9
    for r in reports:
        start = r.window_start.sec + r.window_start.nanosec / 1e9 - t0
        # Each 2 s window at the profile's mean speed over it (the stream starts at t0).
        t = np.linspace(start, start + 2.0, 401)
        expected = float(np.mean(np.interp(t, [0.0, 6.0], [1500.0, 2000.0])))
        assert r.input_speed_rpm == pytest.approx(expected, abs=8.0), start
        f_m1 = next(e.frequency_hz for e in r.entries if (e.stage, e.harmonic) == (1, 1))
        assert f_m1 == pytest.approx(666.25 * r.input_speed_rpm / 2000.0, rel=1e-3)
    info = reader.decode(next(iter(reader.messages([topics.RIG_INFO.name]))))
    assert info.input_speed_rpm == 1500.0  # the rig info is the first operating point
    # The simulator's diagnostics carry the set speed as it runs up.
    set_rpm = [
        float(kv.value)
        for m in reader.messages([topics.DIAGNOSTICS.name])
        for s in reader.decode(m).status
        if s.name.endswith("rig_simulator")
        for kv in s.values
        if kv.key == "set_speed_rpm"
    ]
    assert set_rpm[0] < 1700 and set_rpm[-1] == 2000.0
    assert all(b >= a for a, b in itertools.pairwise(set_rpm))


def test_up_refuses_a_bad_profile_in_one_line_before_starting(processes, tmp_path):
    profile = tmp_path / "bad.yaml"
    profile.write_text("ramp: {start_rpm: 1500}\n")
    up = processes.cli("up", "rig", "--duration", "5", "--profile", str(profile))
    _, err = up.communicate(timeout=60)
    assert up.returncode == 2
    assert err.strip().splitlines() == [f"planetary-rig: error: {profile}: ramp: end_rpm: missing"]
