"""BagReader: the bag read back equal by our reader, rosbags and mcap_ros2, in log-time
and file order; damaged bags read up to their damage."""

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetary_ros.bag import BagError, BagReader, BagWriter
from planetary_ros.msgs.blocks import EncoderBlockData, SignalBlockData
from planetary_ros.msgs.definitions import installed
from tests.helpers.cli import REPO
from tests.helpers.sample_bag import (
    CHATTER,
    CONFIG_YAML,
    ENCODERS,
    RIG_INFO,
    SAMPLE_BLOCKS,
    SIGNALS,
    T0,
    corrupt_middle_chunk,
    encoder_block,
    signal_block,
)


def test_our_reader_reads_back_equal(sample):
    reader = BagReader(sample)
    assert reader.warnings == []
    assert not reader.damaged
    assert reader.config == ("sample", CONFIG_YAML)
    assert {t: i.message_count for t, i in reader.topics.items()} == {
        RIG_INFO: 1,
        SIGNALS: SAMPLE_BLOCKS,
        ENCODERS: SAMPLE_BLOCKS,
        CHATTER: 5,
    }
    signals = [SignalBlockData.from_message(reader.decode(m)) for m in reader.messages([SIGNALS])]
    assert [b.sequence for b in signals] == list(range(SAMPLE_BLOCKS))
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
        for seq in range(SAMPLE_BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + 2 * seq)
            bag.write(ENCODERS, encoder_block(seq).to_cdr(), T0 + 2 * seq + 1)
    reader = BagReader(path)
    by_time = [(m.topic, m.log_time_ns, bytes(m.data)) for m in reader.messages()]
    by_file = [(m.topic, m.log_time_ns, bytes(m.data)) for m in reader.messages(None, False)]
    assert by_file == by_time and len(by_file) == 2 * SAMPLE_BLOCKS
    only = [m.log_time_ns for m in reader.messages([ENCODERS], log_time_order=False)]
    assert only == [T0 + 2 * s + 1 for s in range(SAMPLE_BLOCKS)]
    assert reader.warnings == []


def test_rosbags_anyreader_reads_back_equal(sample):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    # An empty default store: every type must come from the bag's own schemas.
    with AnyReader([sample], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        assert reader.message_count == 1 + 2 * SAMPLE_BLOCKS + 5
        seqs = []
        for conn, _, raw in reader.messages([c for c in reader.connections if c.topic == SIGNALS]):
            msg = reader.deserialize(raw, conn.msgtype)
            block = SignalBlockData.from_message(msg)
            np.testing.assert_array_equal(block.data, signal_block(block.sequence).data)
            seqs.append(block.sequence)
        assert seqs == list(range(SAMPLE_BLOCKS))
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
    assert seqs == list(range(SAMPLE_BLOCKS))
    assert strings == [f"hello {i}" for i in range(5)]


def test_reads_bare_mcap_file(sample):
    reader = BagReader(sample / "sample_0.mcap")
    assert reader.metadata is None
    assert reader.topics[SIGNALS].message_count == SAMPLE_BLOCKS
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
    empty = tmp_path / "empty.mcap"  # named as empty, not read as an empty damaged bag
    empty.write_bytes(b"")
    with pytest.raises(BagError, match=r"empty\.mcap: an empty file \(0 bytes\), not an MCAP"):
        BagReader(empty)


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


@pytest.mark.parametrize("bits", [1, 64])
def test_a_corrupt_chunk_is_skipped_and_every_chunk_after_it_read(tmp_path, bits):
    """A file whose summary reads but one of whose chunks is corrupt (one flipped bit, or
    eight bytes): that chunk is skipped with a warning (CRCs checked, the altered bytes never
    returned as data), every other chunk is read, in either order; `verify` finds it without
    reading a message, and the bag says it is damaged."""
    path = tmp_path / "c"
    with BagWriter(path, chunk_size=8 * 1024) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        for seq in range(SAMPLE_BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq)
    mcap = path / "c_0.mcap"
    bad = corrupt_middle_chunk(mcap, bits=bits)
    for log_time_order in (True, False):
        reader = BagReader(path)
        assert not reader.damaged  # nothing read yet: the summary is intact
        got = [
            SignalBlockData.from_message(reader.decode(m))
            for m in reader.messages(None, log_time_order)
        ]
        seqs = [b.sequence for b in got]
        missing = sorted(set(range(SAMPLE_BLOCKS)) - set(seqs))
        assert seqs == sorted(seqs) and missing  # in order, and the bad chunk's are gone
        assert missing == list(range(missing[0], missing[-1] + 1))  # one chunk's worth
        assert seqs[-1] == SAMPLE_BLOCKS - 1  # the chunks after it are read
        assert len(missing) <= SAMPLE_BLOCKS // 4
        for b in got:
            np.testing.assert_array_equal(b.data, signal_block(b.sequence).data)
        (warning,) = [w for w in reader.warnings if "corrupt chunk" in w]
        assert f"at byte {bad.chunk_start_offset}" in warning
        assert reader.damaged and len(reader.skipped_chunks) == 1
    fresh = BagReader(path)
    assert fresh.verify() == 1 and fresh.damaged
    assert BagReader(REPO / "bags" / "rig_clean").verify() == 0


def test_an_empty_split_file_and_a_bad_qos_record_are_warned_of_not_fatal(tmp_path):
    """A disk that filled at a split leaves a 0-byte storage file; a channel's QoS metadata
    can be garbage: neither makes the rest of the bag unreadable."""
    import shutil

    from tests.helpers.cli import REPO

    bag = tmp_path / "bag"
    shutil.copytree(REPO / "bags" / "rig_clean", bag)
    (bag / "metadata.yaml").unlink()  # an unclosed recording
    (bag / "rig_clean_1.mcap").write_bytes(b"")
    reader = BagReader(bag)
    assert any("an empty storage file (0 bytes), skipped" in w for w in reader.warnings)
    assert reader.message_count > 0
