"""`monitor --source ros`: a real rig's drivers (another process, publishing a simulated
run's channels as Float32MultiArray blocks with a once-a-revolution tacho made from its
input encoder, and one channel as sensor_msgs/Imu per sample) analysed live, order-tracked
by the tacho, as `analyse` reads the original run with its encoder; a message the driver
never sent counted and named; and drivers that leave before the run's duration end it."""

import math
import re

import numpy as np
import pytest
import yaml

from planetary_ros.bag import BagReader
from planetary_ros.gears.config import load_config
from planetary_ros.msgs import topics
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.daq_import import import_file
from planetary_ros.runs.import_map import load_map
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]

#: A rate a Python driver keeps up with one Imu message a sample at.
RATE = 6400.0


@pytest.fixture(scope="module")
def rig_run(tmp_path_factory):
    """3 s of the rig at 6.4 kHz, and the map of the driver's topics."""
    tmp = tmp_path_factory.mktemp("monitor")
    bag = tmp / "orig"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=3.0, sample_rate_hz=RATE), bag)
    m = {
        "topics": [
            {
                "topic": "/daq/block",
                "sample_rate_hz": RATE,
                "rows": [
                    {"row": 0, "name": "sun2_acc_x", "unit": "m/s^2", "quantity": "acceleration"},
                    {"row": 1, "name": "input_torque", "unit": "N*m", "quantity": "torque"},
                    {"row": 2, "name": "input_tacho", "unit": "V", "quantity": "other"},
                ],
            },
            {
                "topic": "/imu/sun1",
                "sample_rate_hz": RATE,
                "fields": [
                    {
                        "field": "linear_acceleration.x",
                        "name": "sun1_acc_x",
                        "unit": "m/s^2",
                        "quantity": "acceleration",
                    }
                ],
            },
        ],
        "tachos": [{"source": "input_tacho", "shaft": "input", "pulses_per_revolution": 1}],
    }
    path = tmp / "map.yaml"
    path.write_text(yaml.safe_dump(m))
    return bag, path


def _monitor(processes, rig_run, out, *driver_args):
    bag, map_path = rig_run
    driver = processes.start(
        "-m", "tests.helpers.foreign_publisher", str(bag), "--block-s", "0.1", *driver_args
    )
    monitor = processes.cli(
        "monitor",
        "rig",
        "--source",
        "ros",
        "--map",
        str(map_path),
        "--record",
        str(out),
        "--duration",
        "2.9",
    )
    stdout, stderr = monitor.communicate(timeout=240)
    processes.stop(driver)
    return monitor.returncode, stdout, stderr


def test_a_foreign_driver_s_topics_read_as_analyse_reads_the_run(processes, rig_run, tmp_path):
    out = tmp_path / "live"
    code, stdout, stderr = _monitor(processes, rig_run, out)
    assert code == 0, stderr
    assert "DATA LOST" not in stdout
    reader = BagReader(out)
    reports = [reader.decode(m) for m in reader.messages([topics.TUNING_REPORT.name])]
    assert reports, stdout
    first = reports[0]  # the window of the run's first 2 s, as `analyse` reads it
    want = {(e.stage, e.harmonic, e.member): e for e in analyse_bag(rig_run[0]).result.entries}
    assert len(first.entries) == len(want) >= 10
    plain = 0
    for e in first.entries:
        o = want[e.stage, e.harmonic, e.member]
        assert e.translational == o.translational.measured, (e.stage, e.harmonic, e.member)
        # Lines over their floor; one at it reads the noise under it, which the tacho's
        # grid samples apart from the encoder's (up to 0.19 dB measured).
        if o.translational.line.snr_db >= 20:
            plain += 1
            db = 20 * math.log10(e.translational_amplitude / o.translational.line.amplitude)
            assert abs(db) <= 0.1, (e.stage, e.harmonic, e.member, db)
    assert plain >= 5
    # Order-tracked by the tacho's pulses: the speed measured. Rotation is not judged from
    # one pulse a revolution: what is judged is the torque sensor's.
    assert first.input_speed_rpm == pytest.approx(2000.0, rel=1e-3)
    judged = [e for e in first.entries if e.rotational != "R?"]
    assert judged and {e.rotational_channel for e in judged} == {"input_torque"}
    assert sum(1 for _ in reader.messages([topics.ENCODERS.name])) >= 25
    info = reader.decode(next(iter(reader.messages([topics.RIG_INFO.name]))))
    assert info.config_name == "rig"
    # The bag says where its data came from.
    (record,) = reader.metadata_records("planetary_rig_source")
    assert record == {
        "source": "ros",
        "map": str(rig_run[1].resolve()),
        "topics": "/daq/block, /imu/sun1",
        "sample_rate_hz": f"{RATE:.6f}",
        "config": "rig",
    }


def test_a_message_the_driver_never_sent_is_counted_and_named(processes, rig_run, tmp_path):
    out = tmp_path / "live"
    # Sample 4000 of the Imu topic (0.625 s) never sent: its whole signal block is lost.
    code, stdout, stderr = _monitor(processes, rig_run, out, "--drop-sample", "4000")
    assert code == 3, stderr  # the run went through, the bag misses data
    assert "DATA LOST: /rig/signals: 1 of" in stdout
    assert "/imu/sun1: 1 message(s) (1 samples) lost" in stdout
    # Named with its time in the stream (which starts where both topics have sent, the
    # block topic's first timed by its sending: within a few ms of the driver's t0).
    log = (out.parent / f"{out.name}.logs" / "ros_source.log").read_text()
    at = re.search(r"/imu/sun1: 1 message\(s\) \(1 samples\) lost \(at ([\d.]+)-([\d.]+) s\)", log)
    assert at is not None, log
    assert float(at[1]) == float(at[2]) == pytest.approx(4000 / RATE, abs=0.01)


def _foreign_bag(orig, path) -> dict:
    """The driver's channels as a rosbag2 recording of a DAQ's own driver would hold them,
    written with rosbags: two block topics of their own lengths and types, each message
    logged once its last sample is in; and the map of them."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from tests.helpers.foreign_publisher import IMU, ROWS, driver_channels

    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    rate, channels = driver_channels(str(orig))
    t0 = 1_777_888_800_000_000_000
    topics = (  # (topic, type, channels, samples a message)
        ("/daq/block", "std_msgs/msg/Float32MultiArray", ROWS, round(0.1 * rate)),
        ("/daq/acc", "std_msgs/msg/Float64MultiArray", (IMU,), round(0.05 * rate)),
    )
    messages = []
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, kind, names, n in topics:
            conn = writer.add_connection(topic, kind, typestore=store)
            rows = np.stack([channels[c] for c in names])
            for k in range(rows.shape[1] // n):
                dims = [
                    T["std_msgs/msg/MultiArrayDimension"](
                        label="channels", size=len(names), stride=len(names) * n
                    ),
                    T["std_msgs/msg/MultiArrayDimension"](label="samples", size=n, stride=n),
                ]
                msg = T[kind](
                    layout=T["std_msgs/msg/MultiArrayLayout"](dim=dims, data_offset=0),
                    data=rows[:, k * n : (k + 1) * n]
                    .reshape(-1)
                    .astype(np.float32 if "32" in kind else np.float64),
                )
                at = t0 + round((k + 1) * n * 1e9 / rate)
                messages.append((at, conn, store.serialize_cdr(msg, kind)))
        for at, conn, data in sorted(messages, key=lambda m: m[0]):
            writer.write(conn, at, data)
    unit = {"sun2_acc_x": "m/s^2", "input_torque": "N*m", "input_tacho": "V", IMU: "m/s^2"}
    quantity = {"m/s^2": "acceleration", "N*m": "torque", "V": "other"}
    return {
        "topics": [
            {
                "topic": topic,
                "sample_rate_hz": rate,
                "rows": [
                    {"row": r, "name": c, "unit": unit[c], "quantity": quantity[unit[c]]}
                    for r, c in enumerate(names)
                ],
            }
            for topic, _, names, _ in topics
        ],
        "tachos": [{"source": "input_tacho", "shaft": "input", "pulses_per_revolution": 1}],
    }


def _played_into_monitor(processes, lab, map_path, out, duration_s: float):
    """``monitor --source ros`` recording to ``out`` for ``duration_s``, and the foreign
    bag ``lab`` played into it once it subscribes (the monitor, the player)."""
    monitor = processes.cli(
        "monitor", "rig", "--source", "ros", "--map", str(map_path), "--record", str(out),
        "--duration", f"{duration_s:g}",
    )  # fmt: skip
    return monitor, processes.cli("play", str(lab), "--wait-for-subscribers", "1")


def test_a_foreign_bag_played_into_monitor_reads_as_import_then_analyse(
    processes, rig_run, tmp_path
):
    orig, _ = rig_run
    lab = tmp_path / "lab_bag"
    map_path = tmp_path / "lab.yaml"
    map_path.write_text(yaml.safe_dump(_foreign_bag(orig, lab)))
    # Offline: import, then analyse.
    imported = tmp_path / "imported"
    import_file(lab, load_config("rig"), load_map(map_path), imported)
    offline = analyse_bag(imported).result
    # Live: the bag played (its topics with their recorded types) into monitor.
    out = tmp_path / "live"
    monitor, player = _played_into_monitor(processes, lab, map_path, out, duration_s=2.9)
    _, stderr = monitor.communicate(timeout=240)
    processes.stop(player)
    assert monitor.returncode == 0, stderr
    reader = BagReader(out)
    reports = list(reader.messages([topics.TUNING_REPORT.name]))
    logs = {f.name: f.read_text()[-2000:] for f in (tmp_path / "live.logs").glob("*.log")}
    assert reports, (stderr, logs)
    first = reader.decode(reports[0])
    want = {(e.stage, e.harmonic, e.member): e for e in offline.entries}
    assert len(first.entries) == len(want) >= 10
    assert first.input_speed_rpm == pytest.approx(offline.measured_input_hz * 60, rel=1e-3)
    plain = 0
    for e in first.entries:
        o = want[e.stage, e.harmonic, e.member]
        assert e.translational == o.translational.measured, (e.stage, e.harmonic, e.member)
        assert e.rotational == o.rotational.measured, (e.stage, e.harmonic, e.member)
        if o.translational.line.snr_db >= 20:
            plain += 1
            db = 20 * math.log10(e.translational_amplitude / o.translational.line.amplitude)
            assert abs(db) <= 0.1, (e.stage, e.harmonic, e.member, db)
    assert plain >= 5


def test_drivers_that_leave_before_the_duration_end_the_run_short(processes, rig_run, tmp_path):
    """A bag of 3 s played into a monitor asked for 10 s: once the player has gone, the
    source waits its ``topic_wait_s`` (20 s) for the drivers to come back, then hands on
    what it holds and ends the run, status 3, the bag closed with every block they sent,
    rather than waiting for ever."""
    orig, _ = rig_run
    lab = tmp_path / "lab_bag"
    map_path = tmp_path / "lab.yaml"
    map_path.write_text(yaml.safe_dump(_foreign_bag(orig, lab)))
    out = tmp_path / "live"
    monitor, player = _played_into_monitor(processes, lab, map_path, out, duration_s=10.0)
    player.communicate(timeout=120)
    stdout, stderr = monitor.communicate(timeout=240)
    source = (tmp_path / "live.logs" / "ros_source.log").read_text()
    assert monitor.returncode == 3, (stdout, stderr, source)
    assert re.search(
        r"no publisher of the map's topics after \d+\.\d{3} s of data: waiting up to 20 s", source
    ), source
    ended = re.search(
        r"no publisher of the map's topics for more than 20 s: the run ends after ([\d.]+) s",
        source,
    )
    assert ended is not None, source
    reader = BagReader(out)
    blocks = reader.topics[topics.SIGNALS.name].message_count
    # Every block of the 3 s played (the last one partial, handed on at the end).
    assert blocks * 0.1 == pytest.approx(float(ended[1]))
    assert 29 <= blocks <= 30, blocks
    assert not [x for x in reader.losses if x.lost], [x.describe() for x in reader.losses]
    assert list(reader.messages([topics.TUNING_REPORT.name]))
