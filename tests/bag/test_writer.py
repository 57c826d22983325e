"""BagWriter: the rosbag2 layout written (metadata, MCAP records, schemas, splits), and
what it refuses."""

import hashlib

import pytest
import yaml

from planetary_ros.bag import BagError, BagReader, BagWriter
from planetary_ros.bag.metadata import CONFIG_RECORD
from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.msgs.definitions import SCHEMA_SEPARATOR, installed
from planetary_ros.msgs.errors import MessageError
from tests.helpers.sample_bag import (
    CHATTER,
    CONFIG_YAML,
    ENCODERS,
    RIG_INFO,
    SAMPLE_BLOCKS,
    SIGNALS,
    T0,
    encoder_block,
    signal_block,
)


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
    assert counts == {RIG_INFO: 1, SIGNALS: SAMPLE_BLOCKS, ENCODERS: SAMPLE_BLOCKS, CHATTER: 5}
    assert info["message_count"] == 1 + 2 * SAMPLE_BLOCKS + 5
    assert info["files"][0]["message_count"] == info["message_count"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == T0
    last = T0 + (SAMPLE_BLOCKS - 1) * 50_000_000 + 2000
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
        assert closing["message_count"] == 1 + 2 * SAMPLE_BLOCKS + 5
        assert records[CONFIG_RECORD]["config_yaml"] == CONFIG_YAML


def test_schema_holds_installed_msg_text_and_dependencies(sample):
    from mcap.reader import make_reader

    with (sample / "sample_0.mcap").open("rb") as f:
        schemas = {s.name: s.data.decode() for s in make_reader(f).get_summary().schemas.values()}
    text = schemas["planetary_rig_msgs/msg/RigInfo"]
    own = installed().text("planetary_rig_msgs/msg/RigInfo")
    assert text.startswith(own)  # comments included, as installed
    # Delimiters name a type as its field does, as rosbag2 writes them (Foxglove matches
    # exactly): pkg/Type, never pkg/msg/Type.
    for dep in (
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "planetary_rig_msgs/StageInfo",
        "planetary_rig_msgs/TuningLawEntry",
    ):
        assert text.count(f"{SCHEMA_SEPARATOR}\nMSG: {dep}\n") == 1
    assert "/msg/" not in "".join(line for line in text.splitlines() if line.startswith("MSG:"))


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
        with pytest.raises(MessageError, match=r"message type: 'nosuch_msgs/msg/Thing': unknown"):
            bag.add_topic("/x", "nosuch_msgs/msg/Thing")
        with pytest.raises(MessageError, match="expected 'pkg/msg/Type'"):
            bag.add_topic("/x", "NotAType")
        bag.add_topic("/y", "std_msgs/msg/String")
        with pytest.raises(BagError, match="not declared"):
            bag.write("/z", b"\x00\x01\x00\x00", T0)
    assert BagReader(tmp_path / "b").topics["/y"].message_count == 0


def test_block_data_length_mismatch_is_a_clear_error(tmp_path):
    good = signal_block(0)
    with pytest.raises(MessageError, match=r"data shape: \(2, 1280\): does not match 3 channels"):
        SignalBlockData(**{**good.__dict__, "data": good.data[:2]})
    msg = good.to_message()
    msg.data = msg.data[:-1]
    with pytest.raises(
        MessageError, match=r"3839 samples in data, expected 3 channels x 1280 samples"
    ):
        SignalBlockData.from_message(msg)
    with BagWriter(tmp_path / "b") as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        with pytest.raises(MessageError, match="3839 samples in data"):
            bag.write(SIGNALS, msg, T0)
        bag.write(SIGNALS, good.to_message(), T0)
    assert BagReader(tmp_path / "b").topics[SIGNALS].message_count == 1


def test_message_of_wrong_type_is_refused(tmp_path):
    with BagWriter(tmp_path / "b") as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        with pytest.raises(BagError, match="EncoderBlock"):
            bag.write(SIGNALS, encoder_block(0).to_message(), T0)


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
        for seq in range(SAMPLE_BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq * 100_000_000)
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = meta["relative_file_paths"]
    assert len(files) >= 3 and files[0] == "split_0.mcap" and files[1] == "split_1.mcap"
    assert sum(f["message_count"] for f in meta["files"]) == SAMPLE_BLOCKS
    for name in files:  # each storage file has its header, schema, channel and records
        with (path / name).open("rb") as f:
            reader = make_reader(f)
            assert {c.topic for c in reader.get_summary().channels.values()} == {SIGNALS}
            names = {m.name for m in reader.iter_metadata()}
            assert {"rosbag2", CONFIG_RECORD, "run"} <= names
    reader = BagReader(path)
    seqs = [SignalBlockData.from_message(reader.decode(m)).sequence for m in reader.messages()]
    assert seqs == list(range(SAMPLE_BLOCKS))
    assert reader.topics[SIGNALS].message_count == SAMPLE_BLOCKS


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


def test_metadata_written_to_a_full_disk_leaves_no_temporary_file(tmp_path, sample):
    """``metadata.yaml`` is written through ``metadata.yaml.tmp`` and a rename; on a full
    disk the temporary file is made (an inode) but its text is not, and it must not stay
    beside the bag. The disk is a filled tmpfs where the test may mount one, else the
    writing process may write no byte (RLIMIT_FSIZE 0: EFBIG, the same path)."""
    import errno
    import resource
    import signal
    import subprocess
    import sys

    from tests.helpers.full_disk import small_disk

    code = (
        "import sys, yaml\n"
        "from pathlib import Path\n"
        "from planetary_ros.bag.metadata import METADATA_FILE, BagMetadata\n"
        "src, out = Path(sys.argv[1]), Path(sys.argv[2])\n"
        "info = yaml.safe_load((src / METADATA_FILE).read_text())['rosbag2_bagfile_information']\n"
        "try:\n"
        "    BagMetadata.from_dict(info, str(src)).write(out)\n"
        "except OSError as exc:\n"
        "    sys.exit(exc.errno)\n"
    )

    def no_bytes() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (0, 0))

    with small_disk(tmp_path, 1) as disk:
        if disk.mounted:
            disk.fill()
        before = {p.name for p in disk.path.iterdir()}
        done = subprocess.run(
            [sys.executable, "-c", code, str(sample), str(disk.path)],
            preexec_fn=None if disk.mounted else no_bytes,
            timeout=120,
            check=False,
        )
        assert done.returncode == (errno.ENOSPC if disk.mounted else errno.EFBIG)
        assert {p.name for p in disk.path.iterdir()} == before
