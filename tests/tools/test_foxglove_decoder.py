"""Every bag this project writes opens in Foxglove: decoded by Foxglove's own libraries
(@mcap/core, @foxglove/rosmsg 5.0.5, @foxglove/rosmsg2-serialization 3.1.0, through
tools/foxglove/decode.mjs), message for message, with the values this project wrote. The
`up --record` and split recordings of the live graph are checked in tests/nodes/test_graph.py.
These tests never skip: without Node they fail."""

import numpy as np
import yaml

from planetary_ros.bag import BagReader, BagWriter
from planetary_ros.bag.recover import recover_bag
from planetary_ros.gears.config import load_config
from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.runs.daq_import import import_file
from planetary_ros.runs.import_map import load_map
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.cli import REPO
from tests.helpers.foxglove import assert_foxglove_reads, foxglove_decode
from tests.helpers.sample_bag import (
    CONFIG_YAML,
    SAMPLE_BLOCKS,
    SIGNALS,
    T0,
    signal_block,
    write_sample,
)


def test_the_sample_bags_and_every_message_type_decode(tmp_path):
    sample = tmp_path / "sample"
    write_sample(sample)  # every project message type, and a foreign one
    got = assert_foxglove_reads(sample)
    assert {
        "planetary_rig_msgs/msg/SignalBlock",
        "planetary_rig_msgs/msg/EncoderBlock",
        "planetary_rig_msgs/msg/RigInfo",
    } <= set(got["schemas"])
    for name in ("rig_clean", "rig_measured_like"):
        assert_foxglove_reads(REPO / "bags" / name)


def test_a_simulated_bag_decodes_with_the_values_written(tmp_path):
    bag = tmp_path / "sim"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=0.3, accuracy_grade=6, seed=1), bag)
    got = assert_foxglove_reads(bag)
    info = got["topics"]["/rig/rig_info"]["first"]
    assert info["config_name"] == "rig"
    assert [s["sun_teeth"] for s in info["stages"]] == [27, 36]
    assert [e["translational"] for e in info["law"][:5]] == ["TE", "TS", "TE", "TS", "TE"]
    signals = foxglove_decode(bag, all_of="/rig/signals")["topics"]["/rig/signals"]
    assert [int(m["sequence"]) for m in signals["all"]] == list(range(3))  # uint64: a string
    assert signals["first"]["sample_rate_hz"] == 25600.0


def test_a_recovered_bag_decodes(tmp_path):
    path = tmp_path / "killed"
    writer = BagWriter(path, config_yaml=CONFIG_YAML, config_name="sample", chunk_size=64 * 1024)
    writer.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
    for seq in range(30):
        writer.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq)
    writer.flush()
    writer._stream.close()  # no close(): a SIGKILL
    fixed = tmp_path / "fixed"
    recover_bag(path, fixed)
    got = assert_foxglove_reads(fixed)
    first = got["topics"][SIGNALS]["first"]
    assert first["channel_names"] == signal_block(0).channel_names
    assert np.allclose(first["data"], signal_block(0).data.reshape(-1)[:64])


def test_a_split_recording_decodes_file_by_file(tmp_path):
    path = tmp_path / "split"
    with BagWriter(path, config_yaml=CONFIG_YAML, split_size_bytes=20_000, chunk_size=4096) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        for seq in range(SAMPLE_BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq * 100_000_000)
    files = sorted(path.glob("*.mcap"))
    assert len(files) >= 3
    counts = [foxglove_decode(f)["topics"][SIGNALS]["count"] for f in files]
    assert sum(counts) == SAMPLE_BLOCKS and min(counts) > 0
    assert_foxglove_reads(path)


def test_an_imported_recording_decodes(tmp_path):
    fs, n = 25600.0, 25600
    t = np.arange(n) / fs
    csv = tmp_path / "run.csv"
    table = np.column_stack([t, np.sin(2 * np.pi * 666 * t), np.cos(2 * np.pi * 603 * t)])
    np.savetxt(csv, table, delimiter=",", header="time_s,a1,a2", comments="", fmt="%.9g")
    channels = [
        {"source": s, "name": name, "unit": "m/s^2", "quantity": "acceleration"}
        for s, name in (("a1", "sun1_acc_x"), ("a2", "sun2_acc_x"))
    ]
    m = tmp_path / "map.yaml"
    m.write_text(yaml.safe_dump({"channels": channels, "time_column": "time_s"}))
    out = tmp_path / "bag"
    import_file(csv, load_config("rig"), load_map(m), out)
    got = assert_foxglove_reads(out)
    first = got["topics"]["/rig/signals"]["first"]
    ours = SignalBlockData.from_message(
        BagReader(out).decode(next(iter(BagReader(out).messages(["/rig/signals"]))))
    )
    assert first["channel_names"] == ["sun1_acc_x", "sun2_acc_x"]
    assert first["data"] == ours.data.reshape(-1)[:64].tolist()
