"""The generated planetary_rig_msgs classes: import, serialise, interoperate with the bag
layer's serialiser, and travel over DDS between processes."""

import array
import json

import numpy as np
import pytest

from planetary_ros.msgs.blocks import SIGNAL_BLOCK, SignalBlockData
from planetary_ros.msgs.definitions import installed
from tests.helpers.ros_procs.blocks import CHANNELS, SAMPLES, block_data, digest

pytestmark = pytest.mark.ros

ALL_TYPES = [
    "SignalBlock",
    "EncoderEdges",
    "EncoderBlock",
    "StageInfo",
    "TuningLawEntry",
    "RigInfo",
    "HarmonicEntry",
    "StageVerdict",
    "TuningReport",
    "SpectrumLine",
    "Spectrum",
]


def _filled(msgs, name):
    """A message of every type with non-default values in its fields."""
    m = getattr(msgs, name)()
    if name == "SignalBlock":
        m.header.frame_id = "housing"
        m.sequence = 2**40 + 3
        m.sample_rate_hz = 25600.0
        m.samples_per_channel = 3
        m.channel_names = ["a", "b"]
        m.units = ["m/s^2", "N*m"]
        m.quantities = ["acceleration", "torque"]
        m.data = array.array("f", [1.5, -2.0, 3.25, 0.0, 1e-30, 7.0])
    elif name == "EncoderEdges":
        m.shaft = "input"
        m.lines_per_revolution = 1024
        m.edges_per_line = 4
        m.direction = -1
        m.first_edge_index = -5
        m.edge_ticks = array.array("Q", [1, 2**40, 2**63])
    elif name == "EncoderBlock":
        m.sequence = 7
        m.counter_clock_hz = 80e6
        m.counter_epoch.sec = 12
        m.window_start_ticks = 10
        m.window_end_ticks = 2**50
        m.shafts = [_filled(msgs, "EncoderEdges")]
    elif name == "StageInfo":
        m.stage = 2
        m.sun_teeth, m.ring_teeth, m.planet_teeth, m.planets = 36, 76, 20, 4
        m.carrier_speed_rpm = -123.5
        m.mesh_frequency_hz = 604.0
        m.planet_angles_rad = [0.0, 1.5707963267948966]
        m.sun_planet_phases = [0.0, 0.75]
        m.ring_planet_phases = [0.0, 0.25]
        m.sun_ring_phase = 0.3
    elif name == "TuningLawEntry":
        m.stage, m.harmonic, m.k = 1, 4, 0
        m.translational, m.rotational = "TS", "RE"
    elif name == "RigInfo":
        m.config_name = "rig"
        m.config_yaml = "stages: []\n"
        m.stages = [_filled(msgs, "StageInfo")]
        m.input_speed_rpm = 2000.0
        m.law = [_filled(msgs, "TuningLawEntry")]
    elif name == "HarmonicEntry":
        m.stage, m.harmonic, m.member = 1, 3, "sun1"
        m.translational, m.rotational = "T?", "RS"
        m.translational_snr_db = 31.5
        m.agree = True
        m.translational_cause, m.rotational_cause = "error", "suppressed"
        m.translational_depth_db = -18.5
    elif name == "StageVerdict":
        m.stage, m.direction, m.verdict = 2, "rotational", "confirmed"
        m.score, m.direction_score = 0.93, 1.0
        m.alternative_planets, m.alternative_residue, m.alternative_score = 4, 2, 0.66
        m.margin = 0.27
    elif name == "TuningReport":
        m.window_end.sec = 3
        m.resolution_hz = 1.0
        m.entries = [_filled(msgs, "HarmonicEntry")]
        m.indeterminate_count = 1
        m.all_agree = True
        m.verdicts = [_filled(msgs, "StageVerdict")]
        m.verdict = "confirmed"
    elif name == "SpectrumLine":
        m.stage, m.harmonic, m.frequency_hz = 2, 3, 1812.5
        m.amplitude, m.amplitude_db, m.unit, m.channel = 0.1, -20.0, "m/s^2", "sun1_acc_x"
        m.measured, m.predicted, m.cause, m.mark = "TE", "TS", "error", "error"
    elif name == "Spectrum":
        m.member, m.direction = "sun1", "translational"
        m.channel, m.unit, m.window = "sun1_acc_x", "m/s^2", "hann"
        m.order_tracked, m.speed_rpm = True, 2000.0
        m.frequency_step_hz = 0.5
        m.amplitudes = array.array("f", [0.0, 1.0, 2.0])
        m.frequencies_hz = array.array("f", [0.0, 0.5, 1.0])
        m.amplitudes_db = array.array("f", [-300.0, 0.0, 6.0])
        m.lines = [_filled(msgs, "SpectrumLine")]
        m.error_db = array.array("f", [-1.0, 0.0, 6.0])
    return m


@pytest.mark.parametrize("name", ALL_TYPES)
def test_generated_class_round_trips_through_rclpy_serialization(name):
    import planetary_rig_msgs.msg as msgs
    from rclpy.serialization import deserialize_message, serialize_message

    msg = _filled(msgs, name)
    back = deserialize_message(serialize_message(msg), type(msg))
    assert back == msg
    assert back != getattr(msgs, name)()  # the filled message is not all defaults


@pytest.mark.parametrize("name", ALL_TYPES)
def test_bag_layer_serialiser_and_rclpy_read_each_others_bytes(name):
    import planetary_rig_msgs.msg as msgs
    from rclpy.serialization import deserialize_message, serialize_message

    msgtype = f"planetary_rig_msgs/msg/{name}"
    store = installed().typestore(msgtype)
    msg = _filled(msgs, name)
    ours = store.deserialize_cdr(serialize_message(msg), msgtype)
    again = deserialize_message(bytes(store.serialize_cdr(ours, msgtype)), type(msg))
    assert again == msg


def test_type_hash_matches_what_rclpy_advertises():
    import rclpy
    from planetary_rig_msgs.msg import SignalBlock

    ours = installed().type_hash(SIGNAL_BLOCK)
    # The same hash computed by rosbags from the installed .msg text.
    assert installed().typestore(SIGNAL_BLOCK).hash_rihs01(SIGNAL_BLOCK) == ours
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("type_hash_probe", context=context)
        node.create_publisher(SignalBlock, "/test/type_hash", 1)
        (info,) = node.get_publishers_info_by_topic("/test/type_hash")
        assert str(info.topic_type_hash) == ours
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_signal_block_numpy_round_trip_through_rclpy():
    from planetary_rig_msgs.msg import SignalBlock
    from rclpy.serialization import deserialize_message

    data = block_data(3)
    block = SignalBlockData(
        stamp_ns=1_700_000_000_123_456_789,
        sequence=3,
        sample_rate_hz=51200.0,
        channel_names=[f"c{i}" for i in range(CHANNELS)],
        units=["m/s^2"] * CHANNELS,
        quantities=["acceleration"] * CHANNELS,
        data=data,
    )
    msg = deserialize_message(block.to_cdr(), SignalBlock)
    back = SignalBlockData.from_message(msg)
    assert back.stamp_ns == block.stamp_ns
    assert back.data.shape == (CHANNELS, SAMPLES)
    np.testing.assert_array_equal(back.data, data)


@pytest.mark.parametrize("mode", ["typed", "raw"])
@pytest.mark.timeout(120)
def test_blocks_cross_processes_over_dds_complete_and_equal(processes, mode):
    count = 40
    topic = f"/test/blocks_{mode}"
    sub = processes.start("-m", "tests.helpers.ros_procs.subscriber", topic, str(count), "60")
    pub = processes.start("-m", "tests.helpers.ros_procs.publisher", topic, str(count), mode)
    out, err = sub.communicate(timeout=90)
    assert sub.returncode == 0, err
    pub.wait(timeout=30)
    assert pub.returncode == 0, pub.stderr.read()
    got = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert [g["sequence"] for g in got] == list(range(count))
    for g in got:
        assert g["digest"] == digest(block_data(g["sequence"]).tobytes())
        assert (g["channels"], g["samples"]) == (CHANNELS, SAMPLES)
        assert g["frame_id"] == "housing"
