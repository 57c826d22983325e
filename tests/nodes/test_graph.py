"""The node suite over real DDS (localhost, the pytest run's domain): ``planetary-rig up``
with a recorded bag, replay into a fresh analyser, a recorder killed outright, bad
parameters. Every process a test starts is stopped by PID in a finally."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from planetary_ros.bag import BagReader
from planetary_ros.gears import load_config
from planetary_ros.msgs import topics
from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.runs import RunRequest
from tests.helpers.cli import run_cli
from tests.helpers.foxglove import assert_foxglove_reads
from tests.helpers.processes import wait_for_subscribers

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]

SIGNALS, ENCODERS, RIGINFO = topics.SIGNALS.name, topics.ENCODERS.name, topics.RIG_INFO.name
REPORTS = topics.TUNING_REPORT.name


@pytest.fixture(scope="module")
def live_run(tmp_path_factory):
    """``planetary-rig up rig --duration 10 --record BAG`` as a user runs it."""
    from planetary_ros.nodes.up import run_up

    bag = tmp_path_factory.mktemp("up") / "run"
    result = run_up(RunRequest(load_config("rig"), duration_s=10.0), bag, live=False)
    return result, bag


def _reports(path):
    reader = BagReader(path)
    return reader, [reader.decode(m) for m in reader.messages([REPORTS])]


def test_up_records_every_block_and_reports_that_agree_with_the_law(live_run):
    result, bag = live_run
    assert result.exit_code == 0, result.failure
    assert all(code == 0 for code in result.node_exit.values()), result.node_exit
    reader = BagReader(bag)
    assert not reader.warnings
    seqs = [reader.decode(m).sequence for m in reader.messages([SIGNALS])]
    assert seqs == list(range(200))  # 10 s of 50 ms blocks, none lost, block 0 included
    enc = [reader.decode(m).sequence for m in reader.messages([ENCODERS])]
    assert enc == seqs
    assert reader.topics[RIGINFO].message_count == 1
    assert reader.topics["/diagnostics"].message_count >= 10
    # The bag states the QoS the simulator offered: reliable, 20 s of 50 ms blocks kept.
    for topic in (SIGNALS, ENCODERS):
        (offered,) = reader.topics[topic].offered_qos_profiles
        assert (offered.reliability, offered.history, offered.depth) == (
            "reliable",
            "keep_last",
            400,
        )
    _, reports = _reports(bag)
    assert len(reports) >= 30  # (10 s - 2 s window) / 0.25 s hop
    # Stopped once the consumers said they held everything: every report the view got is
    # in the bag, and the recorder's last log line came through its process's exit.
    assert result.drained
    assert len(reports) == result.reports
    assert "closed " in (bag.parent / f"{bag.name}.logs" / "bag_recorder.log").read_text()
    # The simulator's stream started once, when its audience had matched (not also before).
    sim_log = (bag.parent / f"{bag.name}.logs" / "rig_simulator.log").read_text()
    assert sim_log.count("stream started") == 1, sim_log
    for r in reports:
        # Every harmonic in band (15 and 16 a family at 25.6 kHz), both suns; none excited
        # against the law (a weak high harmonic may read as missing), no verdict against it.
        assert len(r.entries) == 62
        causes = {c for e in r.entries for c in (e.translational_cause, e.rotational_cause)}
        assert "error" not in causes
        assert "contradicted" not in {v.verdict for v in r.verdicts}
        assert r.gaps_detected == 0
    # Foxglove's own decoders read every message the recorder wrote (schemas as rosbag2's).
    assert_foxglove_reads(bag)
    channels = {(e.translational_channel, e.rotational_channel) for e in reports[-1].entries}
    # The torque decides the high harmonics the encoder's floor leaves indeterminate.
    assert {("sun1_acc_x", "input_encoder"), ("sun2_acc_x", "input_encoder")} <= channels
    assert channels <= {
        (f"sun{i}_acc_x", r) for i in (1, 2) for r in ("input_encoder", "input_torque")
    }


def test_live_bag_opens_with_rosbags_and_mcap_and_decodes_completely(live_run):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    _, bag = live_run
    ours = BagReader(bag)
    with AnyReader([bag], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        count = 0
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            count += 1
        assert count == ours.message_count
    decoded = 0
    with next(bag.glob("*.mcap")).open("rb") as f:
        for _ in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            decoded += 1
    assert decoded == ours.message_count


def test_playing_the_bag_into_a_fresh_analyser_reproduces_the_live_reports(
    live_run, tmp_path, processes
):
    _, bag = live_run
    _, live = _reports(bag)
    replay = tmp_path / "replay"
    processes.node("spectrum_analyser")
    processes.node("bag_recorder", f"out:={replay}", f"topics:=[{REPORTS}]")
    # The recorder finds the report topic on the graph: play once it has, or a slow start
    # of its process would lose the first reports.
    assert wait_for_subscribers(REPORTS, 1)
    player = processes.node(
        "bag_player",
        f"bag:={bag}",
        f"topics:=[{SIGNALS}, {ENCODERS}, {RIGINFO}]",
        "wait_for_subscribers:=1",
    )
    assert player.wait(60) == 0
    time.sleep(2.0)
    processes.stop_all()  # the recorder closes its bag
    _, replayed = _reports(replay)
    by_window = {(r.window_start.sec, r.window_start.nanosec): r for r in replayed}
    matched = 0
    for r in live:
        again = by_window.get((r.window_start.sec, r.window_start.nanosec))
        if again is None:
            continue
        matched += 1
        for a, b in zip(r.entries, again.entries, strict=True):
            assert (a.translational, a.rotational) == (b.translational, b.rotational)
            assert a.translational_amplitude == pytest.approx(b.translational_amplitude, rel=1e-9)
            assert a.rotational_amplitude == pytest.approx(b.rotational_amplitude, rel=1e-9)
    assert matched >= len(live) - 2, (matched, len(live))


def test_a_recorder_killed_mid_run_leaves_a_bag_analyse_reads_with_a_warning(tmp_path, processes):
    bag = tmp_path / "killed"
    processes.node("rig_simulator", "duration_s:=8.0", "wait_for_subscribers:=1")
    rec = processes.node("bag_recorder", f"out:={bag}", "flush_period_s:=0.5")
    deadline = time.monotonic() + 60
    # Until a few flushed chunks hold more than one analysis window of blocks.
    while time.monotonic() < deadline:
        mcap = next(bag.glob("*.mcap"), None) if bag.exists() else None
        if mcap is not None and mcap.stat().st_size > 6_000_000:
            break
        time.sleep(0.2)
    rec.send_signal(signal.SIGKILL)
    rec.wait(10)
    processes.stop_all()
    assert not (bag / "metadata.yaml").exists()
    out = run_cli("analyse", str(bag), "--json", timeout=120)
    assert out.returncode == 0, out.stderr
    import json

    report = json.loads(out.stdout)
    assert any("did not close the bag" in w for w in report["warnings"])
    assert report["disagreements"] == 0
    blocks = [
        SignalBlockData.from_message(BagReader(bag).decode(m)).sequence
        for m in BagReader(bag).messages([SIGNALS])
    ]
    assert blocks == list(range(len(blocks))) and len(blocks) >= 40


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--sample-rate", "1000"], ("--sample-rate: 1000: must exceed twice",)),
        (
            ["--sample-rate", "5000", "--harmonics", "5"],
            ("--sample-rate: 5000: must exceed twice",),
        ),
        (["--duration", "-1"], ("--duration: -1: must be >= 0",)),
        (["--accuracy-grade", "3", "--seed", "-4"], ("--seed: -4: must be >= 0",)),
        (["--config-typo"], ("unrecognized arguments", "--config-typo")),
    ],
)
def test_bad_parameters_give_one_error_line_and_exit_status_2(tmp_path, processes, args, words):
    """A bad parameter is a usage error: exit status 2 and one line on stderr that names it
    (argparse's own for an option it does not know), not a traceback or a node's log: the
    run request is checked whole before any node starts."""
    proc = processes.cli("up", "rig", "--record", str(tmp_path / "b"), *args)
    _, err = proc.communicate(timeout=120)
    lines = err.strip().splitlines()
    assert proc.returncode == 2, err
    assert len(lines) == 1, lines
    assert all(w in lines[0] for w in words), lines


def test_an_unknown_config_is_refused_before_any_node_starts(tmp_path):
    out = run_cli("up", "no_such_rig", "--duration", "5", timeout=60)
    assert out.returncode == 2
    assert "no_such_rig" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_a_node_that_refuses_its_parameters_stops_the_others():
    """The run request is checked before any node starts; a parameter of the simulator's
    own (its history) is the node's to refuse, and the graph stops."""
    from planetary_ros.nodes.up import run_up

    request = RunRequest(load_config("rig"), duration_s=5.0)
    result = run_up(request, None, live=False, simulator_params={"history_s": -1.0})
    assert result.failed_node == "rig_simulator"
    assert result.exit_code == 2
    assert "parameter history_s: -1: must be in (0, 600]" in result.failure
    # The others were stopped cleanly by SIGINT (exit 0), not killed.
    assert {k: v for k, v in result.node_exit.items() if k != "rig_simulator"} == {
        "spectrum_analyser": 0
    }


def test_ctrl_c_stops_every_node_and_closes_the_bag(tmp_path, processes):
    bag = tmp_path / "interrupted"
    # Its own process group, as a shell gives a foreground job: Ctrl-C reaches all of it.
    proc = processes.cli(
        *("up", "rig", "--duration", "0", "--record", str(bag)),
        stdout=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:  # until some blocks are on disk
        mcap = next(bag.glob("*.mcap"), None) if bag.exists() else None
        if mcap is not None and mcap.stat().st_size > 3_000_000:
            break
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C sends: to the whole group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert (bag / "metadata.yaml").is_file()  # closed cleanly, not recovered
    reader = BagReader(bag)
    assert not reader.warnings
    seqs = [reader.decode(m).sequence for m in reader.messages([SIGNALS])]
    assert seqs == list(range(len(seqs))) and len(seqs) > 10


def test_the_recorder_splits_by_duration(tmp_path, processes):
    bag = tmp_path / "split"
    sim = processes.node("rig_simulator", "duration_s:=3.0", "wait_for_subscribers:=1")
    rec = processes.node("bag_recorder", f"out:={bag}", "split_duration_s:=1.0")
    assert sim.wait(90) == 0
    time.sleep(1.0)
    processes.stop(rec)
    files = sorted(p.name for p in bag.glob("*.mcap"))
    assert len(files) >= 3, files
    reader = BagReader(bag)
    seqs = [reader.decode(m).sequence for m in reader.messages([SIGNALS])]
    assert seqs == list(range(60))
    assert_foxglove_reads(bag)


def test_the_player_plays_a_bag_of_another_writer_with_its_timing_and_remapped(tmp_path, processes):
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    from std_msgs.msg import String

    store = get_typestore(Stores.ROS2_JAZZY)
    path = tmp_path / "foreign"
    t0 = 1_700_000_000_000_000_000
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        for i in range(10):  # 10 messages 0.2 s apart
            msg = store.types["std_msgs/msg/String"](data=f"m{i}")
            writer.write(
                conn, t0 + i * 200_000_000, store.serialize_cdr(msg, "std_msgs/msg/String")
            )
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    got: list[tuple[float, str]] = []
    try:
        node = rclpy.create_node("player_probe", context=context)
        node.create_subscription(
            String, "/renamed", lambda m: got.append((time.monotonic(), m.data)), 10
        )
        player = processes.node(
            "bag_player",
            f"bag:={path}",
            "rate:=2.0",
            "remap:=['/chatter:=/renamed']",
            "wait_for_subscribers:=1",
        )
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + 60
        while len(got) < 10 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert player.wait(30) == 0
    finally:
        rclpy.try_shutdown(context=context)
    assert [d for _, d in got] == [f"m{i}" for i in range(10)]
    span = got[-1][0] - got[0][0]
    # 1.8 s of recording at rate 2: about 0.9 s, never faster, and far from rate 1's 1.8 s.
    assert 0.65 < span < 1.5, span


def _children(pid):
    with open(f"/proc/{pid}/task/{pid}/children") as f:
        return [int(c) for c in f.read().split()]


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_up_stopped_by_a_signal_leaves_no_node_running(tmp_path, sig, processes):
    proc = processes.cli(
        *("up", "rig", "--duration", "0", "--record", str(tmp_path / "b")),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    nodes = []
    try:
        deadline = time.monotonic() + 60
        while len(nodes) < 3 and time.monotonic() < deadline:
            nodes = _children(proc.pid)
            time.sleep(0.2)
        assert len(nodes) == 3
        time.sleep(3.0)
        proc.send_signal(sig)
        proc.wait(60)
        deadline = time.monotonic() + 30
        while any(_alive(n) for n in nodes) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(_alive(n) for n in nodes)
    finally:
        processes.stop(proc)
        for n in nodes:  # only if the test failed: these are this test's own children
            if _alive(n):
                os.kill(n, signal.SIGKILL)
    if sig == signal.SIGTERM:
        assert proc.returncode == 130  # stopped as by Ctrl-C
        assert (tmp_path / "b" / "metadata.yaml").is_file()


def test_the_analyser_counts_bad_blocks_and_keeps_analysing(tmp_path, processes):
    """Malformed bytes, a wrong channel count, another rate and a wrong unit mid-stream,
    a rate too slow for a hop, then the rig again: the analyser logs, counts, skips and
    reports on the good stream."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from planetary_rig_msgs.msg import SignalBlock, TuningReport
    from rclpy.signals import SignalHandlerOptions

    from planetary_ros.nodes.qos import RECORDER, RELIABLE

    ana = processes.node("spectrum_analyser", "config:=rig", log=tmp_path / "ana.log")
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    reports, diag = [], {}
    try:
        node = rclpy.create_node("bad_block_probe", context=context)
        pub = node.create_publisher(SignalBlock, "/rig/signals", RECORDER)
        node.create_subscription(TuningReport, "/rig/tuning_report", reports.append, RELIABLE)

        def on_diag(msg):
            for st in msg.status:
                if st.name == "/rig/spectrum_analyser":
                    diag.update({kv.key: kv.value for kv in st.values})

        node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, RELIABLE)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + 60
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        good = np.zeros((1, 100), np.float32)
        bad = [
            b"\x00\x01\x00\x00garbage",
            SignalBlockData(1, 0, 1000.0, ["sun1_acc_x"], ["m/s^2"], ["acceleration"], good),
            SignalBlockData(
                1,
                1,
                1000.0,
                ["a", "b"],
                ["m/s^2"] * 2,
                ["acceleration"] * 2,
                np.zeros((2, 100), np.float32),
            ),
            SignalBlockData(1, 2, 2000.0, ["sun1_acc_x"], ["m/s^2"], ["acceleration"], good),
            SignalBlockData(1, 3, 1000.0, ["sun1_acc_x"], ["g"], ["acceleration"], good),
            SignalBlockData(1, 10, 0.5, ["sun1_acc_x"], ["m/s^2"], ["acceleration"], good),
        ]
        for b in bad:
            pub.publish(b if isinstance(b, bytes) else b.to_cdr())
            executor.spin_once(timeout_sec=0.05)
        # Then the rig itself: a new publisher, sequence from 0.
        sim = processes.node("rig_simulator", "duration_s:=4.0", "wait_for_subscribers:=1")
        while sim.poll() is None and time.monotonic() < deadline + 60:
            executor.spin_once(timeout_sec=0.1)
        end = time.monotonic() + 3.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
        assert ana.poll() is None, (tmp_path / "ana.log").read_text()  # still running
        processes.stop_all()
    finally:
        rclpy.try_shutdown(context=context)
    assert int(diag["bad_blocks"]) >= 4  # bytes, channels changed, rate changed, unit, rate
    assert reports and all(r.all_agree for r in reports)
    assert ana.returncode == 0


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_node_stopped_while_it_imports_exits_cleanly(tmp_path, sig):
    """A stop that reaches a node process during its imports (the supervisor stopping a
    graph whose other node failed at once) is a clean stop, exit 0, with nothing made: not
    a death by the signal (-2), which the run would count as a failure. The signal is sent
    between the package's import and the node's own, as the supervisor's would land."""
    out = tmp_path / "bag"
    code = (
        "import os, signal, sys\n"
        "import planetary_ros.nodes\n"
        f"os.kill(os.getpid(), {int(sig)})\n"
        "from planetary_ros.nodes.bag_recorder import main\n"
        f"sys.exit(main(['bag_recorder', '--ros-args', '-p', 'out:={out}']))\n"
    )
    env = dict(os.environ, PLANETARY_ROS_NODE="1")
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert not out.exists()
