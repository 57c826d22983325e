"""`up` when a node dies: a crashed analyser is started again while the simulator and the
recorder go on (the bag whole, reports again after the restart); a crashed recorder ends
the run, named with its signal, the others stopped and what was flushed readable."""

import os
import signal
import time

import pytest

from planetary_ros.bag import BagReader
from planetary_ros.msgs import topics
from tests.helpers.processes import child_pid, wait_for_stream

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]


def test_a_killed_analyser_is_started_again_and_the_recording_goes_on(processes, tmp_path):
    bag = tmp_path / "run"
    up = processes.cli("up", "rig", "--duration", "16", "--record", str(bag))
    wait_for_stream(tmp_path / "run.logs" / "rig_simulator.log")
    time.sleep(5.0)
    os.kill(child_pid(up.pid, "spectrum_analyser"), signal.SIGKILL)
    killed_ns = time.time_ns()
    out, err = up.communicate(timeout=120)
    assert up.returncode == 0, err
    assert "node spectrum_analyser killed by SIGKILL (status 137)" in err
    assert "starting it again in 1 s (1 of 5)" in err
    log = (tmp_path / "run.logs" / "spectrum_analyser.log").read_text()
    assert "started again" in log
    reader = BagReader(bag)
    seqs = [reader.decode(m).sequence for m in reader.messages([topics.SIGNALS.name])]
    assert seqs == list(range(320))  # 16 s of 50 ms blocks: the recording never stopped
    stamps = [reader.decode(m).header.stamp for m in reader.messages([topics.TUNING_REPORT.name])]
    after = [s for s in stamps if s.sec * 10**9 + s.nanosec > killed_ns + 3 * 10**9]
    assert len(after) >= 8, len(after)  # the new analyser judges again (4 a second)
    assert "DATA LOST" not in out


def test_a_killed_recorder_ends_the_run_named_and_leaves_what_it_flushed(processes, tmp_path):
    bag = tmp_path / "run"
    up = processes.cli("up", "rig", "--duration", "30", "--record", str(bag))
    wait_for_stream(tmp_path / "run.logs" / "rig_simulator.log")
    time.sleep(4.0)
    os.kill(child_pid(up.pid, "bag_recorder"), signal.SIGKILL)
    t = time.monotonic()
    _, err = up.communicate(timeout=60)
    assert time.monotonic() - t < 20  # the run ends, it does not stream on for 26 s
    assert up.returncode == 137, err
    assert "planetary-rig: error: node bag_recorder killed by SIGKILL (status 137)" in err
    reader = BagReader(bag)  # unfinished: read up to its last flushed chunk
    assert reader.damaged
    seqs = [reader.decode(m).sequence for m in reader.messages([topics.SIGNALS.name])]
    assert len(seqs) >= 20 and seqs == list(range(len(seqs)))  # 1 s flushed at least


def test_a_second_analyser_of_the_same_name_stops_and_says_how_to_name_it(processes, tmp_path):
    """A second analyser of one name would join silently and double every report in the bag
    and in `up`: it stops with status 2 and says how to name it apart (`__node:=...`)."""
    first = processes.node("spectrum_analyser", "config:=rig", log=tmp_path / "a1.log")
    time.sleep(3.0)
    second = processes.node("spectrum_analyser", "config:=rig", log=tmp_path / "a2.log")
    assert second.wait(60) == 2
    log = (tmp_path / "a2.log").read_text()
    assert "another node /rig/spectrum_analyser is on the graph" in log
    assert "__node:=spectrum_analyser_2" in log
    assert first.poll() is None  # the first goes on


def test_a_stalled_simulator_catches_up_without_skipping_a_block(processes, tmp_path):
    """A simulator stalled for 2 s (SIGSTOP) says it cannot keep up, sends the late blocks,
    says it caught up, and the bag has every block in order: a stall costs time, not data."""
    bag = tmp_path / "run"
    up = processes.cli("up", "rig", "--duration", "10", "--record", str(bag))
    log = tmp_path / "run.logs" / "rig_simulator.log"
    wait_for_stream(log)
    time.sleep(3.0)
    sim = child_pid(up.pid, "rig_simulator")
    os.kill(sim, signal.SIGSTOP)
    try:
        time.sleep(2.0)
    finally:
        os.kill(sim, signal.SIGCONT)
    _, err = up.communicate(timeout=120)
    assert up.returncode == 0, err
    text = log.read_text()
    assert "cannot keep up:" in text and "catching up (no block is skipped)" in text
    assert "caught up after" in text
    reader = BagReader(bag)
    for topic in (topics.SIGNALS.name, topics.ENCODERS.name):
        seqs = [reader.decode(m).sequence for m in reader.messages([topic])]
        assert seqs == list(range(200)), topic


def test_an_analyser_that_stops_on_bad_input_is_not_started_again(processes, tmp_path):
    """Status 2 is bad input, which a restart cannot mend: `up` does not start again an
    analyser that exited with it (here a namesake already on the graph), since one started
    again without its name check would double the reports."""
    log = tmp_path / "other.log"
    other = processes.node("spectrum_analyser", "config:=rig", log=log)
    # Up before `up` starts (a fixed 3 s was too short on a loaded machine: rclpy's import
    # alone can take that), then a second for discovery.
    deadline = time.monotonic() + 60
    while "analysing 'rig'" not in (log.read_text() if log.exists() else ""):
        assert time.monotonic() < deadline and other.poll() is None, "the first analyser"
        time.sleep(0.2)
    time.sleep(1.0)
    up = processes.cli("up", "rig", "--duration", "20")
    _, err = up.communicate(timeout=120)
    assert up.returncode == 2, err
    assert "node spectrum_analyser exited with status 2" in err
    assert "starting it again" not in err
    assert other.poll() is None
