"""planetary_ros.bag: the rosbag2 layout written, and read back by three independent readers."""

import hashlib
import io

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetary_ros.bag import BagError, BagReader, BagWriter, SignalBlockData
from planetary_ros.bag.blocks import EncoderBlockData
from planetary_ros.bag.metadata import CONFIG_RECORD
from planetary_ros.bag.msgdefs import SCHEMA_SEPARATOR, installed
from tests.bag_samples import (
    CHATTER,
    CONFIG_YAML,
    ENCODERS,
    RIG_INFO,
    SIGNALS,
    T0,
    encoder_block,
    signal_block,
    write_sample,
)

BLOCKS = 20


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "sample"
    write_sample(path, BLOCKS)
    return path


def test_layout_is_rosbag2_directory(sample):
    assert sorted(p.name for p in sample.iterdir()) == ["metadata.yaml", "sample_0.mcap"]


def test_metadata_yaml_carries_jazzy_fields_with_true_counts(sample):
    info = yaml.safe_load((sample / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy"
    assert info["relative_file_paths"] == ["sample_0.mcap"]
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }
    assert counts == {RIG_INFO: 1, SIGNALS: BLOCKS, ENCODERS: BLOCKS, CHATTER: 5}
    assert info["message_count"] == 1 + 2 * BLOCKS + 5
    assert info["files"][0]["message_count"] == info["message_count"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == T0
    last = T0 + (BLOCKS - 1) * 50_000_000 + 2000
    assert info["duration"]["nanoseconds"] == last - T0
    for t in info["topics_with_message_count"]:
        meta = t["topic_metadata"]
        assert meta["serialization_format"] == "cdr"
        assert meta["type_description_hash"] == installed().type_hash(meta["type"])
        assert meta["offered_qos_profiles"][0]["history"] == "keep_last"
    qos = {
        t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
        for t in info["topics_with_message_count"]
    }
    assert qos[RIG_INFO]["durability"] == "transient_local"
    assert qos[SIGNALS]["reliability"] == "best_effort"


def test_mcap_records_follow_the_ros2_profile(sample):
    from mcap.reader import make_reader

    with (sample / "sample_0.mcap").open("rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        for ch in summary.channels.values():
            assert set(ch.metadata) == {"offered_qos_profiles", "topic_type_hash"}
            assert ch.metadata["topic_type_hash"].startswith("RIHS01_")
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        records = {m.name: m.metadata for m in reader.iter_metadata()}
        assert "serialized_metadata" in records["rosbag2"]
        closing = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
        assert closing["message_count"] == 1 + 2 * BLOCKS + 5
        assert records[CONFIG_RECORD]["config_yaml"] == CONFIG_YAML


def test_schema_holds_installed_msg_text_and_dependencies(sample):
    from mcap.reader import make_reader

    with (sample / "sample_0.mcap").open("rb") as f:
        schemas = {s.name: s.data.decode() for s in make_reader(f).get_summary().schemas.values()}
    text = schemas["planetary_rig_msgs/msg/RigInfo"]
    own = installed().text("planetary_rig_msgs/msg/RigInfo")
    assert text.startswith(own)  # comments included, as installed
    for dep in (
        "std_msgs/msg/Header",
        "builtin_interfaces/msg/Time",
        "planetary_rig_msgs/msg/StageInfo",
        "planetary_rig_msgs/msg/TuningLawEntry",
    ):
        assert text.count(f"{SCHEMA_SEPARATOR}\nMSG: {dep}\n") == 1


def test_our_reader_reads_back_equal(sample):
    reader = BagReader(sample)
    assert reader.warnings == []
    assert not reader.damaged
    assert reader.config == ("sample", CONFIG_YAML)
    assert {t: i.message_count for t, i in reader.topics.items()} == {
        RIG_INFO: 1,
        SIGNALS: BLOCKS,
        ENCODERS: BLOCKS,
        CHATTER: 5,
    }
    signals = [SignalBlockData.from_message(reader.decode(m)) for m in reader.messages([SIGNALS])]
    assert [b.sequence for b in signals] == list(range(BLOCKS))
    for b in signals:
        want = signal_block(b.sequence)
        np.testing.assert_array_equal(b.data, want.data)
        assert (b.stamp_ns, b.channel_names, b.units) == (
            want.stamp_ns,
            want.channel_names,
            want.units,
        )
    encoders = [
        EncoderBlockData.from_message(reader.decode(m)) for m in reader.messages([ENCODERS])
    ]
    for e in encoders:
        want = encoder_block(e.sequence)
        assert e.window_start_ticks == want.window_start_ticks
        for got_shaft, want_shaft in zip(e.shafts, want.shafts, strict=True):
            np.testing.assert_array_equal(got_shaft.edge_ticks, want_shaft.edge_ticks)
            assert got_shaft.first_edge_index == want_shaft.first_edge_index
    (info,) = [reader.decode(m) for m in reader.messages([RIG_INFO])]
    assert info.stages[0].sun_teeth == 27
    np.testing.assert_array_equal(info.stages[0].sun_planet_phases, [0.0, 0.75, 0.5, 0.25])
    texts = [reader.decode(m).data for m in reader.messages([CHATTER])]
    assert texts == [f"hello {i}" for i in range(5)]


def test_messages_come_out_in_log_time_order(sample):
    times = [m.log_time_ns for m in BagReader(sample).messages()]
    assert times == sorted(times)


def test_file_order_gives_every_message_and_each_topic_in_its_order(tmp_path):
    """The file-order read (chunk by chunk on a reader thread) yields what the log-time
    read does, each topic in the order written, on a bag of many small chunks."""
    path = tmp_path / "many"
    with BagWriter(path, chunk_size=4 * 1024) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        bag.add_topic(ENCODERS, "planetary_rig_msgs/msg/EncoderBlock")
        for seq in range(BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + 2 * seq)
            bag.write(ENCODERS, encoder_block(seq).to_cdr(), T0 + 2 * seq + 1)
    reader = BagReader(path)
    by_time = [(m.topic, m.log_time_ns, bytes(m.data)) for m in reader.messages()]
    by_file = [(m.topic, m.log_time_ns, bytes(m.data)) for m in reader.messages(None, False)]
    assert by_file == by_time and len(by_file) == 2 * BLOCKS
    only = [m.log_time_ns for m in reader.messages([ENCODERS], log_time_order=False)]
    assert only == [T0 + 2 * s + 1 for s in range(BLOCKS)]
    assert reader.warnings == []


def test_rosbags_anyreader_reads_back_equal(sample):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    # An empty default store: every type must come from the bag's own schemas.
    with AnyReader([sample], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        assert reader.message_count == 1 + 2 * BLOCKS + 5
        seqs = []
        for conn, _, raw in reader.messages([c for c in reader.connections if c.topic == SIGNALS]):
            msg = reader.deserialize(raw, conn.msgtype)
            block = SignalBlockData.from_message(msg)
            np.testing.assert_array_equal(block.data, signal_block(block.sequence).data)
            seqs.append(block.sequence)
        assert seqs == list(range(BLOCKS))
        (conn,) = [c for c in reader.connections if c.topic == RIG_INFO]
        assert conn.digest == installed().type_hash("planetary_rig_msgs/msg/RigInfo")


def test_mcap_ros2_decoder_reads_back_equal(sample):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    seqs, strings = [], []
    with (sample / "sample_0.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            if channel.topic == SIGNALS:
                data = np.asarray(msg.data, dtype=np.float32).reshape(3, msg.samples_per_channel)
                np.testing.assert_array_equal(data, signal_block(msg.sequence).data)
                seqs.append(msg.sequence)
            elif channel.topic == CHATTER:
                strings.append(msg.data)
            elif channel.topic == ENCODERS:
                assert (
                    list(msg.shafts[0].edge_ticks)
                    == encoder_block(msg.sequence).shafts[0].edge_ticks.tolist()
                )
    assert seqs == list(range(BLOCKS))
    assert strings == [f"hello {i}" for i in range(5)]


def test_reads_bare_mcap_file(sample):
    reader = BagReader(sample / "sample_0.mcap")
    assert reader.metadata is None
    assert reader.topics[SIGNALS].message_count == BLOCKS
    assert reader.config == ("sample", CONFIG_YAML)


def test_reads_rosbag2_layout_bag_from_rosbags_writer(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    String = store.types["std_msgs/msg/String"]
    path = tmp_path / "foreign"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        for i in range(7):
            writer.write(
                conn, T0 + i, store.serialize_cdr(String(data=f"m{i}"), "std_msgs/msg/String")
            )
    reader = BagReader(path)
    assert reader.warnings == []
    assert reader.metadata is not None and reader.metadata.message_count == 7
    assert [reader.decode(m).data for m in reader.messages()] == [f"m{i}" for i in range(7)]
    assert reader.config is None


def test_unfinished_bag_is_read_up_to_its_last_complete_chunk(tmp_path):
    path = tmp_path / "killed"
    writer = BagWriter(path, chunk_size=64 * 1024)
    writer.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
    for seq in range(30):
        writer.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq)
    writer.flush()
    for seq in range(30, 33):  # still in the open chunk when the "process dies"
        writer.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq)
    # No close(): what a SIGKILL leaves (the OS has every write already).
    reader = BagReader(path)
    assert reader.damaged
    assert any("no metadata.yaml" in w for w in reader.warnings)
    got = [SignalBlockData.from_message(reader.decode(m)).sequence for m in reader.messages()]
    assert got == list(range(30))
    writer._stream.close()


# -- errors -------------------------------------------------------------------------------


def _tree_digest(path):
    h = hashlib.sha256()
    for p in sorted(path.rglob("*")):
        h.update(str(p.relative_to(path)).encode())
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


def test_refuses_to_overwrite_existing_bag_and_leaves_it_untouched(sample):
    before = _tree_digest(sample)
    with pytest.raises(BagError, match="already exists"):
        BagWriter(sample)
    assert _tree_digest(sample) == before


def test_refuses_to_overwrite_an_existing_file(tmp_path):
    target = tmp_path / "notes.txt"
    target.write_text("keep me")
    with pytest.raises(BagError, match="already exists"):
        BagWriter(target)
    assert target.read_text() == "keep me"


def test_unknown_type_is_a_clear_error(tmp_path):
    with BagWriter(tmp_path / "b") as bag:
        with pytest.raises(BagError, match=r"unknown message type 'nosuch_msgs/msg/Thing'"):
            bag.add_topic("/x", "nosuch_msgs/msg/Thing")
        with pytest.raises(BagError, match="expected 'pkg/msg/Type'"):
            bag.add_topic("/x", "NotAType")
        bag.add_topic("/y", "std_msgs/msg/String")
        with pytest.raises(BagError, match="not declared"):
            bag.write("/z", b"\x00\x01\x00\x00", T0)
    assert BagReader(tmp_path / "b").topics["/y"].message_count == 0


def test_block_data_length_mismatch_is_a_clear_error(tmp_path):
    good = signal_block(0)
    with pytest.raises(BagError, match=r"data shape \(2, 1280\) does not match 3 channels"):
        SignalBlockData(**{**good.__dict__, "data": good.data[:2]})
    msg = good.to_message()
    msg.data = msg.data[:-1]
    with pytest.raises(BagError, match=r"3839 samples in data, expected 3 channels x 1280 samples"):
        SignalBlockData.from_message(msg)
    with BagWriter(tmp_path / "b") as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        with pytest.raises(BagError, match="3839 samples in data"):
            bag.write(SIGNALS, msg, T0)
        bag.write(SIGNALS, good.to_message(), T0)
    assert BagReader(tmp_path / "b").topics[SIGNALS].message_count == 1


def test_message_of_wrong_type_is_refused(tmp_path):
    with BagWriter(tmp_path / "b") as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        with pytest.raises(BagError, match="EncoderBlock"):
            bag.write(SIGNALS, encoder_block(0).to_message(), T0)


def test_reader_errors_name_the_path(tmp_path):
    with pytest.raises(BagError, match="no such bag"):
        BagReader(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match=r"no metadata\.yaml and no \.mcap"):
        BagReader(tmp_path / "empty")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not an mcap file at all")
    with pytest.raises(BagError, match="not an MCAP file"):
        BagReader(junk)


def test_metadata_records_of_the_user_are_kept_and_reserved_names_refused(tmp_path):
    with BagWriter(tmp_path / "b") as bag:
        bag.add_metadata("my_run", {"operator": "rig engineer", "note": "baseline"})
        with pytest.raises(BagError, match="written by the bag layer itself"):
            bag.add_metadata("rosbag2", {"serialized_metadata": "x"})
        with pytest.raises(BagError, match="keys and values must be strings"):
            bag.add_metadata("bad", {"n": 3})
    assert BagReader(tmp_path / "b").metadata_records("my_run") == [
        {"operator": "rig engineer", "note": "baseline"}
    ]


@pytest.fixture(scope="module")
def chunked(tmp_path_factory):
    """A bag of 40 signal blocks in many small chunks, and the file's bytes."""
    path = tmp_path_factory.mktemp("chunked") / "c"
    with BagWriter(path, chunk_size=32 * 1024) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        for seq in range(40):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq)
    return (path / "c_0.mcap").read_bytes()


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(cut=st.floats(0.0, 1.0))
def test_a_bag_cut_anywhere_reads_without_crashing(tmp_path, chunked, cut):
    from mcap.reader import make_reader

    n = int(cut * len(chunked))
    path = tmp_path / f"cut_{n}.mcap"
    path.write_bytes(chunked[:n])
    # What a healthy reader sees of the full chunks before the cut.
    with io.BytesIO(chunked) as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    complete = sum(1 for c in chunks for _ in [0] if c.chunk_start_offset + c.chunk_length <= n)
    try:
        reader = BagReader(path)
    except BagError as exc:
        assert n < 200, exc  # only a cut inside the header leaves nothing to read
        return
    got = [SignalBlockData.from_message(reader.decode(m)).sequence for m in reader.messages()]
    assert got == list(range(len(got)))  # a prefix, in order, nothing invented
    per_chunk = 40 / len(chunks)
    assert len(got) >= int(complete * per_chunk) - 1


@pytest.mark.parametrize(
    "split", [{"split_size_bytes": 20_000}, {"split_duration_ns": 300_000_000}]
)
def test_a_split_bag_lists_every_file_and_each_file_reads_on_its_own(tmp_path, split):
    from mcap.reader import make_reader

    path = tmp_path / "split"
    with BagWriter(
        path, config_yaml=CONFIG_YAML, config_name="sample", chunk_size=4096, **split
    ) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        bag.add_metadata("run", {"seed": "7"})
        for seq in range(BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq * 100_000_000)
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = meta["relative_file_paths"]
    assert len(files) >= 3 and files[0] == "split_0.mcap" and files[1] == "split_1.mcap"
    assert sum(f["message_count"] for f in meta["files"]) == BLOCKS
    for name in files:  # each storage file has its header, schema, channel and records
        with (path / name).open("rb") as f:
            reader = make_reader(f)
            assert {c.topic for c in reader.get_summary().channels.values()} == {SIGNALS}
            names = {m.name for m in reader.iter_metadata()}
            assert {"rosbag2", CONFIG_RECORD, "run"} <= names
    reader = BagReader(path)
    seqs = [SignalBlockData.from_message(reader.decode(m)).sequence for m in reader.messages()]
    assert seqs == list(range(BLOCKS))
    assert reader.topics[SIGNALS].message_count == BLOCKS


def test_recover_rewrites_what_a_killed_writer_left_as_a_whole_bag(tmp_path):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from planetary_ros.bag.recover import recover_bag

    path = tmp_path / "killed"
    writer = BagWriter(path, config_yaml=CONFIG_YAML, config_name="sample", chunk_size=64 * 1024)
    writer.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
    writer.add_metadata("run", {"seed": "7"})
    for seq in range(30):
        writer.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq, T0 + seq - 5)
    writer.flush()
    writer.write(SIGNALS, signal_block(30).to_cdr(), T0 + 30)  # lost with the open chunk
    writer._stream.close()  # no close(): a SIGKILL
    fixed = tmp_path / "fixed"
    result = recover_bag(path, fixed)
    assert result.messages == 30 and result.warnings
    reader = BagReader(fixed)
    assert not reader.warnings and not reader.damaged
    assert (fixed / "metadata.yaml").is_file()
    msgs = list(reader.messages())
    assert [SignalBlockData.from_message(reader.decode(m)).sequence for m in msgs] == list(
        range(30)
    )
    assert [m.publish_time_ns - m.log_time_ns for m in msgs] == [-5] * 30
    assert reader.config == ("sample", CONFIG_YAML)
    assert reader.metadata_records("run") == [{"seed": "7"}]
    assert reader.topics[SIGNALS].type_hash == installed().type_hash(
        "planetary_rig_msgs/msg/SignalBlock"
    )
    with AnyReader([fixed], default_typestore=get_typestore(Stores.EMPTY)) as any_reader:
        assert any_reader.message_count == 30


def test_recover_keeps_a_type_that_is_not_installed_here(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    from rosbags.typesys.msg import get_types_from_msg

    from planetary_ros.bag.recover import recover_bag

    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("float64 torque_nm\nuint32 count", "rig_lab/msg/Dyno"))
    dyno = store.types["rig_lab/msg/Dyno"]
    src = tmp_path / "lab"
    with Writer(src, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/dyno", "rig_lab/msg/Dyno", typestore=store)
        for i in range(50):
            raw = store.serialize_cdr(dyno(torque_nm=400.0 + i, count=i), "rig_lab/msg/Dyno")
            writer.write(conn, T0 + i, raw)
    fixed = tmp_path / "fixed"
    result = recover_bag(src, fixed)
    assert result.messages == 50
    reader = BagReader(fixed)
    assert reader.topics["/dyno"].msgtype == "rig_lab/msg/Dyno"
    assert [reader.decode(m).count for m in reader.messages()] == list(range(50))


def corrupt_middle_chunk(mcap):
    """Flip 8 bytes in the middle of the file's middle chunk (its summary still reads)."""
    from mcap.reader import make_reader

    data = bytearray(mcap.read_bytes())
    with mcap.open("rb") as f:
        chunks = sorted(
            make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset
        )
    bad = chunks[len(chunks) // 2]
    middle = bad.chunk_start_offset + bad.chunk_length // 2
    data[middle : middle + 8] = bytes(8 ^ b for b in data[middle : middle + 8])
    mcap.write_bytes(bytes(data))


def test_a_corrupt_chunk_is_not_read_as_data(tmp_path):
    """A file whose summary reads but one of whose chunks is corrupt: the reader stops at
    that chunk with a warning (CRCs checked), never returns the altered bytes."""
    path = tmp_path / "c"
    with BagWriter(path, chunk_size=8 * 1024) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        for seq in range(BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq)
    mcap = path / "c_0.mcap"
    corrupt_middle_chunk(mcap)
    for log_time_order in (True, False):  # mcap's reader, and ours on a reader thread
        reader = BagReader(path)
        got = [
            SignalBlockData.from_message(reader.decode(m))
            for m in reader.messages(None, log_time_order)
        ]
        assert [b.sequence for b in got] == list(range(len(got))) and len(got) < BLOCKS
        for b in got:
            np.testing.assert_array_equal(b.data, signal_block(b.sequence).data)
        assert any("corrupt data" in w for w in reader.warnings)


def test_analyse_all_reports_a_corrupt_chunk_it_stopped_at(tmp_path):
    """The whole-run analysis reads the bag as it goes: a corrupt chunk found half-way is in
    its warnings (they were taken before reading)."""
    import shutil

    from planetary_ros.bag.analyse_run import analyse_whole_bag
    from tests.conftest import REPO

    bag = tmp_path / "rig_clean"
    shutil.copytree(REPO / "bags" / "rig_clean", bag)
    mcap = bag / "rig_clean_0.mcap"
    corrupt_middle_chunk(mcap)
    run = analyse_whole_bag(bag)
    assert any("corrupt data" in w for w in run.warnings), run.warnings


def test_a_bag_that_cannot_be_started_leaves_no_directory(tmp_path, monkeypatch):
    """A full disk when the first file opens: one BagError, and no empty bag directory
    that a rerun would take for an existing bag."""
    from planetary_ros.bag import writer

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(writer, "_UnbufferedFile", full)
    with pytest.raises(BagError, match=r"cannot write the bag \(No space left"):
        BagWriter(tmp_path / "b")
    assert not (tmp_path / "b").exists()
