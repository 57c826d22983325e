"""Reading bags: our own, rosbag2-layout bags from other writers, and bare ``.mcap`` files.

A path is read as

- a directory with ``metadata.yaml``: the storage files it lists (rosbag2, rosbags, ours);
- a directory without one (a recorder that never closed): every ``*.mcap`` in it;
- a file: one bare MCAP file.

Messages are decoded with types built from the bag's own ``ros2msg`` schemas, so a bag
needs no installed packages to be read. Files are read chunk by chunk (memory does not grow
with the bag). A file without a valid summary (truncated, a writer killed mid-run) is read
sequentially up to the damage: every complete chunk is recovered, and :attr:`BagReader.warnings`
says how much of the file could not be read. In a file whose summary reads, every chunk is
read by its index on its own: a corrupt chunk (a flipped bit fails its CRC or its
decompression) is skipped, counted in :attr:`BagReader.skipped_chunks` and named in a
warning, and every chunk after it is still read. :meth:`BagReader.verify` checks every chunk
without decoding a message (``info`` does).
"""

from __future__ import annotations

import dataclasses
import heapq
import os
import struct
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, ChunkIndex, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk
from rosbags.typesys import Stores, get_typestore
from zstandard import ZstdError

from planetary_ros.bag.errors import BagError
from planetary_ros.bag.lost import LOST_RECORD, TopicLoss, read_lost
from planetary_ros.bag.metadata import (
    CONFIG_RECORD,
    METADATA_FILE,
    ROSBAG2_KEY,
    ROSBAG2_RECORD,
    BagMetadata,
)
from planetary_ros.bag.read_ahead import read_ahead
from planetary_ros.errors import InputError, not_text
from planetary_ros.msgs.definitions import normalize_type, types_from_schema
from planetary_ros.msgs.qos import QosProfile, load_profiles


@dataclass
class TopicInfo:
    """A topic of a bag as its storage files describe it."""

    name: str
    msgtype: str
    schema: str
    message_count: int = 0
    offered_qos_profiles: list[QosProfile] = field(default_factory=list)
    type_hash: str = ""


@dataclass(frozen=True)
class RawMessage:
    """One message as stored: serialized CDR bytes and its times [ns]."""

    topic: str
    msgtype: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


@dataclass
class _File:
    path: Path
    healthy: bool
    size: int
    read_bytes: int = 0
    channels: dict[int, Channel] = field(default_factory=dict)
    schemas: dict[int, Schema] = field(default_factory=dict)
    metadata: list[Metadata] = field(default_factory=list)
    counts: dict[int, int] = field(default_factory=dict)
    #: The summary's chunk index in file order (empty: not chunked, or no summary).
    chunk_indexes: list[ChunkIndex] = field(default_factory=list)


# A damaged file ends in the middle of a record: these are what the MCAP library raises
# then (a short read surfaces as EndOfFile, a bad length or CRC as ValueError or struct.error,
# garbage compression as the codec's own error, which zstandard derives from Exception).
_DAMAGE = (McapError, EOFError, ValueError, struct.error, OSError, MemoryError, ZstdError)


@dataclass(frozen=True)
class _BadChunk:
    """A chunk that could not be read, and why."""

    index: ChunkIndex
    error: Exception


def _read_chunk(stream: Any, index: ChunkIndex) -> Chunk:
    """The chunk at ``index``, zstd-decompressed and its CRC checked (another compression
    comes as it is: ``breakup_chunk`` decompresses and checks those)."""
    stream.seek(index.chunk_start_offset + 1 + 8)  # past opcode and length
    chunk = Chunk.read(ReadDataStream(stream))
    if chunk.compression != "zstd":
        return chunk
    data = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    if chunk.uncompressed_crc != 0 and zlib.crc32(data) != chunk.uncompressed_crc:
        raise CRCValidationError(chunk.uncompressed_crc, zlib.crc32(data), chunk)
    # Checked: a CRC of 0 means "not computed", so breakup_chunk does not redo it.
    return dataclasses.replace(chunk, compression="", data=data, uncompressed_crc=0)


def _decompressed_chunks(path: Path, indexes: list[ChunkIndex]) -> Iterator[Chunk | _BadChunk]:
    """The chunks at ``indexes``, each read on its own (:func:`_read_chunk`), a corrupt one
    as a :class:`_BadChunk`: the part of reading that releases the GIL, for a reader thread
    (:func:`read_ahead`)."""
    with path.open("rb") as stream:
        for index in indexes:
            try:
                yield _read_chunk(stream, index)
            except _DAMAGE as exc:
                yield _BadChunk(index, exc)


def _chunk_messages(chunk: Chunk, channel_ids: set[int]) -> list[Message]:
    """A chunk's messages of ``channel_ids``, all or none: a chunk that breaks part way is
    a corrupt chunk (no message of it is handed out twice or half)."""
    return [
        r
        for r in breakup_chunk(chunk, validate_crc=True)
        if isinstance(r, Message) and r.channel_id in channel_ids
    ]


class BagReader:
    """Read a bag directory or a bare MCAP file.

    Args:
        path: bag directory or ``.mcap`` file.

    Raises:
        BagError: the path does not exist, holds no MCAP file, or is not MCAP at all.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.warnings: list[str] = []
        self.metadata: BagMetadata | None = None
        if not self.path.exists():
            raise BagError(f"{self.path}: no such bag")
        if self.path.is_dir():
            files = []
            if (self.path / METADATA_FILE).is_file():
                try:
                    self.metadata = BagMetadata.read(self.path)
                except BagError as exc:  # the data are in the storage files: read those
                    self.warnings.append(f"{exc}; reading the storage files directly")
                else:
                    files = [self.path / f.path for f in self.metadata.files]
                    missing = [str(f) for f in files if not f.is_file()]
                    if missing:
                        raise BagError(
                            f"{self.path}: {METADATA_FILE} lists missing files {missing}"
                        )
            if self.metadata is None:
                files = sorted(self.path.glob("*.mcap"), key=_split_index)
                had = (self.path / METADATA_FILE).is_file()
                if not files:
                    what = "an unreadable" if had else "no"
                    raise BagError(f"{self.path}: {what} metadata.yaml and no .mcap file")
                if not had:
                    self.warnings.append(
                        f"{self.path}: no {METADATA_FILE} (the recorder did not close the "
                        f"bag); reading {len(files)} storage file(s) directly"
                    )
        else:
            files = [self.path]
        if self.path.is_dir():  # a disk that filled at a split leaves a file with nothing in it
            empty = [f for f in files if f.is_file() and f.stat().st_size == 0]
            for f in empty:
                self.warnings.append(f"{f}: an empty storage file (0 bytes), skipped")
            files = [f for f in files if f not in empty]
            if not files:
                raise BagError(f"{self.path}: its storage files are all empty")
        self._files = [self._open(f) for f in files]
        self.topics = self._collect_topics()
        #: Corrupt chunks met while reading, by (file, byte offset): each skipped once.
        self.skipped_chunks: dict[tuple[Path, int], str] = {}
        self._store = get_typestore(Stores.EMPTY)
        self._registered: set[str] = set()

    # -- opening ------------------------------------------------------------------------

    def _open(self, path: Path) -> _File:
        size = path.stat().st_size
        if size == 0:
            raise BagError(f"{path}: an empty file (0 bytes), not an MCAP file")
        with path.open("rb") as stream:
            try:
                reader = make_reader(stream)
                summary = reader.get_summary()
            except _DAMAGE as exc:
                if isinstance(exc, McapError) and "magic" in str(exc).lower():
                    raise BagError(f"{path}: not an MCAP file ({exc})") from exc
                summary = None
            if summary is not None and summary.statistics is not None:
                f = _File(path, True, size, read_bytes=size)
                f.channels = dict(summary.channels)
                f.schemas = dict(summary.schemas)
                f.counts = dict(summary.statistics.channel_message_counts)
                f.chunk_indexes = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
                try:
                    f.metadata = list(reader.iter_metadata())
                except _DAMAGE:
                    f.metadata = []
                return f
        return self._scan_damaged(path, size)

    def _scan_damaged(self, path: Path, size: int) -> _File:
        f = _File(path, False, size)
        for record, offset in self._stream_records(f):
            f.read_bytes = offset
            if isinstance(record, Schema):
                f.schemas[record.id] = record
            elif isinstance(record, Channel):
                f.channels[record.id] = record
            elif isinstance(record, Message):
                f.counts[record.channel_id] = f.counts.get(record.channel_id, 0) + 1
            elif isinstance(record, Metadata):
                f.metadata.append(record)
        lost = size - f.read_bytes
        self.warnings.append(
            f"{path}: damaged or unfinished MCAP file; read {f.read_bytes} of {size} bytes, "
            f"{lost} bytes ({100.0 * lost / max(size, 1):.1f} %) after the last complete record "
            f"could not be read; {sum(f.counts.values())} messages recovered"
        )
        return f

    @staticmethod
    def _stream_records(f: _File) -> Iterator[tuple[Any, int]]:
        """Records of a damaged file in file order, with the offset after each, until damage."""
        with f.path.open("rb") as stream:
            reader = StreamReader(stream, validate_crcs=True)
            it = reader.records
            while True:
                try:
                    record = next(it)
                except StopIteration:
                    return
                except _DAMAGE:
                    return
                yield record, stream.tell()

    def _collect_topics(self) -> dict[str, TopicInfo]:
        topics: dict[str, TopicInfo] = {}
        for f in self._files:
            for cid, ch in f.channels.items():
                schema = f.schemas.get(ch.schema_id)
                if schema is None:
                    self.warnings.append(
                        f"{f.path}: topic {ch.topic!r} skipped: no schema (not a ROS 2 topic)"
                    )
                    continue
                if schema.encoding != "ros2msg" or ch.message_encoding != "cdr":
                    self.warnings.append(
                        f"{f.path}: topic {ch.topic!r} skipped: {schema.encoding}/"
                        f"{ch.message_encoding} is not ros2msg/cdr"
                    )
                    continue
                try:
                    text = schema.data.decode()
                except UnicodeDecodeError as exc:
                    self.warnings.append(
                        f"topic {ch.topic!r} skipped: its schema is corrupt "
                        f"({not_text(f.path, exc)})"
                    )
                    continue
                info = topics.get(ch.topic)
                if info is None:
                    info = topics[ch.topic] = TopicInfo(
                        name=ch.topic,
                        msgtype=normalize_type(schema.name),
                        schema=text,
                        offered_qos_profiles=self._profiles(f, ch),
                        type_hash=ch.metadata.get("topic_type_hash", ""),
                    )
                info.message_count += f.counts.get(cid, 0)
        return topics

    def _profiles(self, f: _File, ch: Channel) -> list[QosProfile]:
        """A channel's offered QoS; a record that does not parse is warned of, not fatal."""
        try:
            return load_profiles(ch.metadata.get("offered_qos_profiles"))
        except InputError as exc:
            self.warnings.append(f"{f.path}: topic {ch.topic!r}: {exc}; QoS taken as default")
            return []

    # -- what the bag holds -------------------------------------------------------------

    @property
    def damaged(self) -> bool:
        """True when some file could not be read to its end, or a chunk read so far was
        corrupt (:meth:`verify` reads them all)."""
        return any(not f.healthy for f in self._files) or bool(self.skipped_chunks)

    def verify(self) -> int:
        """Read and check every chunk of the files whose summary reads (CRC, compression,
        records), decoding no message; a corrupt one is counted and warned of as reading
        would. Returns the number of corrupt chunks found."""
        for f in self._files:
            if not f.healthy:
                continue
            indexes = f.chunk_indexes
            if not indexes:
                continue
            chunks = read_ahead(lambda f=f, i=indexes: _decompressed_chunks(f.path, i), 4)
            for index, item in zip(indexes, chunks, strict=True):
                if isinstance(item, _BadChunk):
                    self._skip(f, index, item.error)
                    continue
                try:
                    for _ in breakup_chunk(item, validate_crc=True):
                        pass
                except _DAMAGE as exc:
                    self._skip(f, index, exc)
        return len(self.skipped_chunks)

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics.values())

    def record_names(self) -> list[str]:
        """Names of the MCAP Metadata records, each once, in file order."""
        return list(dict.fromkeys(m.name for f in self._files for m in f.metadata))

    def metadata_records(self, name: str) -> list[dict[str, str]]:
        """The MCAP Metadata records of that name, in file order."""
        return [dict(m.metadata) for f in self._files for m in f.metadata if m.name == name]

    @property
    def losses(self) -> list[TopicLoss]:
        """What the recording lost, per numbered topic, as its recorder wrote it when it
        closed the bag (:mod:`planetary_ros.bag.lost`); empty for other bags."""
        out: dict[str, TopicLoss] = {}
        for record in self.metadata_records(LOST_RECORD):  # a split bag: each file's, last wins
            out.update({loss.topic: loss for loss in read_lost(record)})
        return list(out.values())

    @property
    def config(self) -> tuple[str, str] | None:
        """(config_name, config_yaml) stored by our writer, or None."""
        records = self.metadata_records(CONFIG_RECORD)
        if not records:
            return None
        return records[-1].get("config_name", ""), records[-1].get("config_yaml", "")

    @property
    def rosbag2_metadata(self) -> str | None:
        """The last ``rosbag2`` metadata record's YAML, or None."""
        records = self.metadata_records(ROSBAG2_RECORD)
        return records[-1].get(ROSBAG2_KEY) if records else None

    # -- messages -----------------------------------------------------------------------

    def messages(
        self, topics: Iterable[str] | None = None, log_time_order: bool = True
    ) -> Iterator[RawMessage]:
        """Messages of the given topics (all by default), file by file, each in log-time order
        (file order for a damaged file).

        ``log_time_order=False`` reads in file order: each topic's messages in the order
        they were written, which is all a reader of blocks by sequence number needs, one
        chunk in memory at a time and no heap over every message. It walks the chunk index
        itself: mcap 1.6's own file-order read (``iter_messages(log_time_order=False)``)
        decompresses every chunk before it yields the first message (memory grows with the
        bag: docs/bags.md), and its record-by-record stream reader checks a second CRC over
        every byte. Chunks are
        read and decompressed on a second thread, a few ahead (:mod:`read_ahead`).

        CRCs are checked: a corrupt chunk in a file whose summary reads must not pass as
        data. It is skipped with a warning, and the chunks after it are read.
        """
        wanted = set(topics) if topics is not None else None
        for f in self._files:
            names = {
                cid: ch.topic
                for cid, ch in f.channels.items()
                if ch.topic in self.topics and (wanted is None or ch.topic in wanted)
            }
            if not names:
                continue
            if not f.healthy:
                for record, _ in self._stream_records(f):
                    if isinstance(record, Message) and record.channel_id in names:
                        yield self._raw(names[record.channel_id], record)
                continue
            count = 0
            try:
                for msg in self._indexed_messages(f, set(names), log_time_order):
                    count += 1
                    yield self._raw(names[msg.channel_id], msg)
            except _DAMAGE as exc:  # an unchunked file's records: mcap's reader stops there
                self._corrupt(f, count, exc)

    def _indexed_messages(
        self, f: _File, channel_ids: set[int], log_time_order: bool
    ) -> Iterator[Message]:
        """A healthy file's messages of ``channel_ids`` through its chunk index, each chunk
        read on its own (a corrupt one skipped): chunk by chunk in file order, or merged by
        log time over the chunks whose times overlap (as mcap's reader does, one chunk's
        messages held per overlap). A file without chunks goes through mcap's reader."""
        every = f.chunk_indexes
        if not every:
            with f.path.open("rb") as stream:
                reader = make_reader(stream, validate_crcs=True)
                topics = list({f.channels[c].topic for c in channel_ids})
                for _, _, msg in reader.iter_messages(topics=topics):
                    if msg.channel_id in channel_ids:
                        yield msg
            return
        # A chunk that holds none of them is skipped (an empty index says nothing).
        indexes = [
            index
            for index in every
            if not index.message_index_offsets or channel_ids & index.message_index_offsets.keys()
        ]
        if log_time_order:
            indexes.sort(key=lambda c: (c.message_start_time, c.chunk_start_offset))
        heap: list[tuple[int, int, int, Message]] = []
        for k, item in enumerate(read_ahead(lambda: _decompressed_chunks(f.path, indexes), 4)):
            if isinstance(item, _BadChunk):
                self._skip(f, item.index, item.error)
                continue
            try:
                messages = _chunk_messages(item, channel_ids)
            except _DAMAGE as exc:
                self._skip(f, indexes[k], exc)
                continue
            if not log_time_order:
                yield from messages
                continue
            # Every message before this chunk's first time is due: no later chunk has one.
            start = indexes[k].message_start_time
            while heap and heap[0][0] < start:
                yield heapq.heappop(heap)[3]
            for j, m in enumerate(messages):
                heapq.heappush(heap, (m.log_time, k, j, m))
        while heap:
            yield heapq.heappop(heap)[3]

    def _skip(self, f: _File, index: ChunkIndex, exc: Exception) -> None:
        key = (f.path, index.chunk_start_offset)
        if key in self.skipped_chunks:
            return
        span = (index.message_end_time - index.message_start_time) / 1e9
        self.skipped_chunks[key] = str(exc)
        self.warnings.append(
            f"{f.path}: corrupt chunk at byte {index.chunk_start_offset} ({exc}); its "
            f"{span:.2f} s of messages from log time {index.message_start_time} ns are "
            "skipped, the file's other chunks read"
        )

    def _corrupt(self, f: _File, count: int, exc: Exception) -> None:
        self.warnings.append(
            f"{f.path}: corrupt data after {count} messages ({exc}); "
            "the rest of the file is not read"
        )

    def _raw(self, topic: str, msg: Message) -> RawMessage:
        return RawMessage(
            topic, self.topics[topic].msgtype, msg.log_time, msg.publish_time, msg.data
        )

    def decode(self, message: RawMessage) -> Any:
        """Deserialize a message with the types of the bag's own schemas.

        Raises:
            BagError: the bytes do not decode as the topic's type.
        """
        msgtype = message.msgtype
        if msgtype not in self._registered:
            info = self.topics[message.topic]
            types = types_from_schema(msgtype, info.schema)
            self._store.register({k: v for k, v in types.items() if k not in self._store.fielddefs})
            self._registered.add(msgtype)
        try:
            return self._store.deserialize_cdr(message.data, msgtype)
        except Exception as exc:  # rosbags raises plain errors on short buffers
            raise BagError(
                f"{self.path}: message on {message.topic!r} at {message.log_time_ns} ns does "
                f"not decode as {msgtype}: {exc}"
            ) from exc

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: object) -> None:
        return None


def _split_index(path: Path) -> tuple[int, str]:
    """Sort ``name_0.mcap, name_1.mcap, ..., name_10.mcap`` by split number."""
    stem = path.stem
    tail = stem.rsplit("_", 1)[-1]
    return (int(tail) if tail.isdigit() else 0, stem)
