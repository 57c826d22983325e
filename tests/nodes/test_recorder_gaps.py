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


def test_a_subscription_that_stops_delivering_is_named_and_the_tail_counted(processes, tmp_path):
    """The publisher goes on reporting blocks in its diagnostics while none reach the
    recorder any more (a subscription that stopped delivering): the recorder says so within
    a few seconds, and at close writes the blocks that never came as a gap, which `info`
    and `up` report; no later block ever revealed them."""
    import numpy as np
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from planetary_rig_msgs.msg import SignalBlock
    from rclpy.signals import SignalHandlerOptions

    from planetary_ros.msgs import qos as msgqos
    from planetary_ros.msgs.blocks import SignalBlockData
    from planetary_ros.nodes.diagnostics import OK, publish_status
    from planetary_ros.nodes.qos import RELIABLE, to_rclpy
    from planetary_ros.nodes.up import shortfall
    from tests.helpers.processes import wait_for_subscribers

    bag = tmp_path / "bag"
    rec = processes.node("bag_recorder", f"out:={bag}", log=tmp_path / "rec.log")
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node("tail_source", namespace="rig", context=context)
        blocks = node.create_publisher(
            SignalBlock, topics.SIGNALS.relative, to_rclpy(msgqos.BLOCKS)
        )
        diag = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS.name, RELIABLE)
        assert wait_for_subscribers(topics.SIGNALS.name, 1)
        assert wait_for_subscribers(topics.DIAGNOSTICS.name, 1)
        for k in range(60):
            if k < 30:  # from block 30 on, nothing reaches the recorder
                b = SignalBlockData(
                    stamp_ns=k * 50_000_000,
                    sequence=k,
                    sample_rate_hz=1000.0,
                    channel_names=["sun1_acc_x"],
                    units=["m/s^2"],
                    quantities=["acceleration"],
                    data=np.zeros((1, 50)),
                )
                blocks.publish(b.to_cdr())
            if k % 10 == 9:
                publish_status(
                    node, diag, level=OK, name="/rig/tail_source", message="streaming",
                    hardware_id="rig", values={"last_sequence": str(k)},
                )  # fmt: skip
            time.sleep(0.05)
        log = tmp_path / "rec.log"
        deadline = time.monotonic() + 30
        while "nothing received for" not in log.read_text():
            assert time.monotonic() < deadline, log.read_text()
            time.sleep(0.2)
        blocks.wait_for_all_acked(rclpy.duration.Duration(seconds=5))
        diag.wait_for_all_acked(rclpy.duration.Duration(seconds=5))
    finally:
        rclpy.try_shutdown(context=context)
    processes.stop(rec)
    assert rec.returncode == 0, (tmp_path / "rec.log").read_text()[-2000:]
    text = (tmp_path / "rec.log").read_text()
    assert "/rig/signals: nothing received for" in text
    assert "reports blocks up to 59: blocks from 30 missing" in text
    assert "/rig/signals: blocks 30-59 never came" in text
    (loss,) = [x for x in BagReader(bag).losses if x.topic == topics.SIGNALS.name]
    assert (loss.received, loss.gaps) == (30, [(30, 59)])
    out = run_cli("info", str(bag))
    assert f"lost:      {topics.SIGNALS.name}: 30 of 60 lost in 1 gap (sequence 30-59)" in (
        out.stdout
    )
    # `up` holds the bag against the source's count too; here the bag already says it.
    result = UpResult(0, bag, tmp_path, source="tail_source")
    result.diagnostics = {"/rig/tail_source": {"last_sequence": "59"}}
    _read_back(bag, result)
    assert result.exit_code == EXIT_DATA_LOST
    assert shortfall(result, loss) is None


def test_up_counts_what_the_source_published_beyond_what_the_bag_holds():
    """A recorder killed before it could write the tail: the bag holds 168 blocks and names
    no gap, the simulator reported 600 published; `up` calls the rest lost."""
    from planetary_ros.bag.lost import TopicLoss
    from planetary_ros.nodes.up import shortfall

    result = UpResult(0, None, None)
    result.diagnostics = {"/rig/rig_simulator": {"last_sequence": "599"}}
    result.recorded = {topics.SIGNALS.name: 168}
    short = shortfall(result, TopicLoss(topics.SIGNALS.name, 168))
    assert short is not None and short.gaps == [(168, 599)] and short.lost == 432
    assert short.describe() == "/rig/signals: 432 of 600 lost in 1 gap (sequence 168-599)"
    # A middle gap the recorder saw, and the tail it could not: 0-99 and 118-185 held.
    seen = TopicLoss(topics.SIGNALS.name, 168, [(100, 117)])
    assert shortfall(result, seen).gaps == [(100, 117), (186, 599)]
    # Everything there, or the source's count unknown: nothing short.
    result.recorded = {topics.SIGNALS.name: 600}
    assert shortfall(result, TopicLoss(topics.SIGNALS.name, 600)) is None
    result.diagnostics = {}
    assert shortfall(result, None) is None
