"""A recorder that cannot lose data without saying so: a stall the publishers' history covers
costs nothing; a longer one is a gap, logged, written into the bag, shown by `info`, and
turned by `up` into DATA LOST and exit status 3."""

import json
import os
import signal
import time

import pytest

from planetary_ros.bag import BagReader
from planetary_ros.bag.lost import LOST_RECORD
from planetary_ros.msgs import topics
from planetary_ros.nodes.up import EXIT_DATA_LOST, UpResult, _read_back, print_summary
from tests.helpers.cli import run_cli
from tests.helpers.processes import wait_for_stream

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]


def _stalled_recording(processes, tmp_path, seconds, history_s, stall_at_s, stall_s):
    bag = tmp_path / "bag"
    rec = processes.node("bag_recorder", f"out:={bag}", log=tmp_path / "rec.log")
    sim = processes.node(
        "rig_simulator",
        f"duration_s:={seconds:.1f}",
        f"history_s:={history_s:.1f}",
        "wait_for_subscribers:=1",
        "reference_channels:=false",
        log=tmp_path / "sim.log",
    )
    # The simulator holds its stream until the recorder matched, and logs when it starts.
    wait_for_stream(tmp_path / "sim.log")
    time.sleep(stall_at_s)
    os.kill(rec.pid, signal.SIGSTOP)
    try:
        time.sleep(stall_s)
    finally:
        os.kill(rec.pid, signal.SIGCONT)
    assert sim.wait(120) == 0, (tmp_path / "sim.log").read_text()[-2000:]
    time.sleep(2.0)  # the last blocks
    processes.stop(rec)
    assert rec.returncode == 0, (tmp_path / "rec.log").read_text()[-2000:]
    return bag


def _sequences(bag, topic):
    reader = BagReader(bag)
    return [reader.decode(m).sequence for m in reader.messages([topic])]


def test_a_stall_within_the_history_loses_nothing(processes, tmp_path):
    bag = _stalled_recording(processes, tmp_path, 12.0, 20.0, 3.0, 6.0)
    for topic in (topics.SIGNALS.name, topics.ENCODERS.name):
        assert _sequences(bag, topic) == list(range(240)), topic
    assert all(loss.lost == 0 for loss in BagReader(bag).losses)
    assert len(BagReader(bag).losses) == 2  # both numbered topics were checked


def test_a_longer_stall_is_a_gap_the_bag_and_info_and_up_report(processes, tmp_path):
    """With 1 s of history a 4 s stall loses about 3 s of blocks: the recorder logs the gap
    when it sees it, and the bag says exactly which sequence numbers are missing."""
    bag = _stalled_recording(processes, tmp_path, 10.0, 1.0, 2.0, 4.0)
    reader = BagReader(bag)
    losses = {loss.topic: loss for loss in reader.losses}
    for topic in (topics.SIGNALS.name, topics.ENCODERS.name):
        seqs = _sequences(bag, topic)
        missing = sorted(set(range(200)) - set(seqs))
        loss = losses[topic]
        assert loss.lost == len(missing) >= 20, (topic, loss)
        assert [s for a, b in loss.gaps for s in range(a, b + 1)] == missing
        assert loss.received == len(seqs)
    log = (tmp_path / "rec.log").read_text()
    assert "lost before the recorder got them" in log and "lost: /rig/signals" in log
    assert json.loads(reader.metadata.custom_data["lost_messages"])[topics.SIGNALS.name] > 0
    assert reader.metadata_records(LOST_RECORD)

    out = run_cli("info", str(bag))
    assert out.returncode == 0
    assert f"lost:      {topics.SIGNALS.name}: " in out.stdout
    assert "warning: the recording lost messages" in out.stderr
    got = json.loads(run_cli("info", str(bag), "--json").stdout)
    assert {d["topic"] for d in got["lost_messages"]} == {topics.SIGNALS.name, topics.ENCODERS.name}

    # `up` reads its bag back: the counts are the bag's and lost data is exit status 3.
    result = UpResult(0, bag, tmp_path)
    _read_back(bag, result)
    assert result.exit_code == EXIT_DATA_LOST
    assert result.recorded[topics.SIGNALS.name] == len(_sequences(bag, topics.SIGNALS.name))
    import io

    text = io.StringIO()
    print_summary(result, file=text)
    assert f"DATA LOST: {topics.SIGNALS.name}: " in text.getvalue()
