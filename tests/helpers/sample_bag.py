"""A small bag with every project message type, written by the bag layer, for the tests."""

from pathlib import Path

import numpy as np
from mcap.reader import make_reader

from planetary_ros.bag import BagWriter
from planetary_ros.msgs.blocks import EncoderBlockData, EncoderEdgesData, SignalBlockData
from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.qos import LATCHED, RELIABLE, SENSOR_DATA

T0 = 1_700_000_000_000_000_000
SAMPLE_BLOCKS = 20  # signal and encoder blocks of the sample bag
BLOCK_NS = 50_000_000  # 50 ms blocks
CONFIG_YAML = "name: sample\nstages:\n- planets: 4\n"

SIGNALS = "/rig/signals"
ENCODERS = "/rig/encoders"
RIG_INFO = "/rig/rig_info"
REPORTS = "/rig/tuning_report"
CHATTER = "/chatter"


def signal_block(seq: int) -> SignalBlockData:
    rng = np.random.default_rng(seq)
    return SignalBlockData(
        stamp_ns=T0 + seq * BLOCK_NS,
        sequence=seq,
        sample_rate_hz=25600.0,
        channel_names=["sun1_acc_x", "sun1_acc_y", "input_torque"],
        units=["m/s^2", "m/s^2", "N*m"],
        quantities=["acceleration", "acceleration", "torque"],
        data=rng.standard_normal((3, 1280)).astype(np.float32),
    )


def encoder_block(seq: int) -> EncoderBlockData:
    start = seq * 4_000_000
    ticks = np.arange(start + 7, start + 4_000_000, 3_911, dtype=np.uint64)
    return EncoderBlockData(
        stamp_ns=T0 + seq * BLOCK_NS,
        sequence=seq,
        counter_clock_hz=80e6,
        counter_epoch_ns=T0,
        window_start_ticks=start,
        window_end_ticks=start + 4_000_000,
        shafts=[
            EncoderEdgesData("input", 1024, 4, 1, seq * ticks.size, ticks),
            EncoderEdgesData("output", 1024, 4, 1, 0, ticks[::9]),
        ],
    )


def rig_info():
    types = installed().typestore("planetary_rig_msgs/msg/RigInfo").types
    stage = types["planetary_rig_msgs/msg/StageInfo"](
        stage=1,
        sun_teeth=27,
        ring_teeth=77,
        planet_teeth=25,
        planets=4,
        sun_speed_rpm=2000.0,
        carrier_speed_rpm=519.2,
        ring_speed_rpm=0.0,
        planet_speed_rpm=-1247.0,
        mesh_frequency_hz=666.3,
        carrier_frequency_hz=8.65,
        planet_angles_rad=np.array([0.0, np.pi / 2, np.pi, 3 * np.pi / 2]),
        sun_planet_phases=np.array([0.0, 0.75, 0.5, 0.25]),
        ring_planet_phases=np.array([0.0, 0.25, 0.5, 0.75]),
        sun_ring_phase=0.0,
    )
    law = types["planetary_rig_msgs/msg/TuningLawEntry"](
        stage=1, harmonic=1, k=3, translational="TE", rotational="RS"
    )
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=T0 // 10**9, nanosec=0), frame_id=""
    )
    return types["planetary_rig_msgs/msg/RigInfo"](
        header=header,
        config_name="sample",
        config_yaml=CONFIG_YAML,
        stages=[stage],
        input_speed_rpm=2000.0,
        output_speed_rpm=100.0,
        input_torque_nm=20.0,
        load_torque_nm=400.0,
        ratio=20.0,
        law=[law],
    )


def chatter(i: int):
    types = installed().typestore("std_msgs/msg/String").types
    return types["std_msgs/msg/String"](data=f"hello {i}")


def write_sample(path: Path, blocks: int = 20) -> None:
    """Write the sample bag: 1 rig info, ``blocks`` signal and encoder blocks, 5 strings."""
    with BagWriter(path, config_yaml=CONFIG_YAML, config_name="sample") as bag:
        bag.add_topic(RIG_INFO, "planetary_rig_msgs/msg/RigInfo", LATCHED)
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock", SENSOR_DATA)
        bag.add_topic(ENCODERS, "planetary_rig_msgs/msg/EncoderBlock", SENSOR_DATA)
        bag.add_topic(CHATTER, "std_msgs/msg/String", RELIABLE)
        bag.write(RIG_INFO, rig_info(), T0)
        for seq in range(blocks):
            t = T0 + seq * BLOCK_NS
            bag.write(SIGNALS, signal_block(seq).to_cdr(), t + 1000, t)
            bag.write(ENCODERS, encoder_block(seq).to_message(), t + 2000, t)
            if seq % 4 == 0:
                bag.write(CHATTER, chatter(seq // 4), t + 3000)


def corrupt_middle_chunk(mcap, bits: int = 64):
    """Flip ``bits`` bits (one, or the 8 bytes) in the middle of the file's middle chunk (its
    summary still reads); returns that chunk's index entry."""
    data = bytearray(mcap.read_bytes())
    with mcap.open("rb") as f:
        chunks = sorted(
            make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset
        )
    bad = chunks[len(chunks) // 2]
    middle = bad.chunk_start_offset + bad.chunk_length // 2
    if bits == 1:
        data[middle] ^= 0x10
    else:
        data[middle : middle + 8] = bytes(0xFF ^ b for b in data[middle : middle + 8])
    mcap.write_bytes(bytes(data))
    return bad
