"""Writing bags in the rosbag2 (Jazzy) MCAP layout, without rclpy.

A bag is a directory ``<name>/`` holding ``<name>_0.mcap`` (and ``<name>_1.mcap``, ...
when split by size or duration) and, once closed, ``metadata.yaml`` (version 9). Each MCAP
file has profile ``ros2``, one ``ros2msg`` schema per type (from the installed ``.msg``
files), ``cdr`` channels whose metadata carries ``offered_qos_profiles`` and
``topic_type_hash``, zstd-compressed chunks, a ``rosbag2`` Metadata record at open and at
close, and the rig config as a Metadata record: every file reads on its own.

The file is written unbuffered: every finished chunk is handed to the OS at once, so a
writer that is killed leaves a file readable up to its last finished chunk
(:meth:`BagWriter.flush` finishes one on demand).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from mcap.writer import CompressionType, Writer

from planetary_ros import __version__
from planetary_ros.bag.errors import BagError
from planetary_ros.bag.metadata import (
    CONFIG_RECORD,
    ROSBAG2_KEY,
    ROSBAG2_RECORD,
    BagMetadata,
    FileMetadata,
    TopicMetadata,
)
from planetary_ros.msgs.blocks import validate
from planetary_ros.msgs.definitions import (
    MessageDefinitions,
    installed,
    normalize_type,
    rosbag2_schema,
)
from planetary_ros.msgs.qos import RELIABLE, QosProfile, dump_profiles

#: rosbag2's default MCAP chunk size.
DEFAULT_CHUNK_SIZE = 768 * 1024
LIBRARY = f"planetary_ros {__version__}"

_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "": CompressionType.NONE}


class _UnbufferedFile:
    """A file that hands every write to the OS at once.

    mcap's Writer wraps a raw file in a BufferedWriter, which would hold the last chunk back
    from a killed process; this object is not a RawIOBase, so the Writer uses it as it is.
    """

    def __init__(self, path: Path) -> None:
        self._raw = open(path, "xb", buffering=0)  # noqa: SIM115 (closed in close())

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        while view:
            n = self._raw.write(view)
            view = view[n:]
        return len(data)

    def tell(self) -> int:
        return self._raw.tell()

    def flush(self) -> None:
        """Nothing is buffered here; durability against power loss needs fsync, not this."""

    def close(self) -> None:
        self._raw.close()


@dataclass
class _Topic:
    channel_id: int
    meta: TopicMetadata


class BagWriter:
    """Write one bag directory.

    Args:
        path: the bag directory to create; it must not exist.
        config_yaml: the rig config (YAML text) to store inside the bag, or None.
        config_name: the config's name ("rig", a path, ...), stored beside it.
        chunk_size: uncompressed chunk size [bytes] at which a chunk is finished.
        compression: chunk compression, "zstd" (default), "lz4" or "" for none.
        definitions: where message definitions come from (default: the installed ones).
        split_size_bytes: start a new storage file ``<name>_<k>.mcap`` once the current
            one has this many bytes (0: never), as ``ros2 bag record --max-bag-size``.
        split_duration_ns: ... or once it spans this long in log time (0: never).

    Raises:
        BagError: the path exists, or an option is invalid. Nothing on disk is touched then.

    Use as a context manager; the bag is closed (metadata.yaml written) on exit, also when
    the block raised, so nothing already written is lost.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        config_yaml: str | None = None,
        config_name: str = "",
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: str = "zstd",
        definitions: MessageDefinitions | None = None,
        split_size_bytes: int = 0,
        split_duration_ns: int = 0,
    ) -> None:
        self.path = Path(path)
        if compression not in _COMPRESSION:
            raise BagError.at("bag compression", compression, "expected zstd, lz4 or ''")
        if chunk_size <= 0:
            raise BagError.at("bag chunk_size", chunk_size, "must be > 0")
        if split_size_bytes < 0 or split_duration_ns < 0:
            split = (split_size_bytes, split_duration_ns)
            raise BagError.at("bag split [bytes, ns]", split, "must be >= 0")
        if self.path.exists() or self.path.is_symlink():
            raise BagError(f"{self.path}: already exists; refusing to overwrite a bag")
        self._defs = definitions or installed()
        self._compression = compression
        self._chunk_size = chunk_size
        self._split_size = split_size_bytes
        self._split_ns = split_duration_ns
        self._config = (config_name, config_yaml)
        self._records: list[tuple[str, dict[str, str]]] = []  # repeated in every file
        self._custom: dict[str, str] = {}
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._schema_text: dict[str, str] = {}  # schemas given with add_topic
        self._start_ns: int | None = None
        self._end_ns = 0
        self._count = 0
        self._closed = False
        #: Why the storage stopped taking data (a full disk): the bag is left as it is.
        self._failed: str | None = None
        self._done_files: list[FileMetadata] = []

        parent = self.path.parent
        if not parent.is_dir():
            raise BagError(f"{self.path}: parent directory {parent} does not exist")
        try:
            self.path.mkdir()
        except FileExistsError as exc:
            raise BagError(f"{self.path}: already exists; refusing to overwrite a bag") from exc
        except OSError as exc:
            raise BagError(f"{self.path}: cannot create the bag ({exc.strerror or exc})") from exc
        try:
            self._open_file(0)
        except OSError as exc:  # a full disk, no permission: no empty bag left behind
            shutil.rmtree(self.path, ignore_errors=True)
            raise BagError(f"{self.path}: cannot write the bag ({exc.strerror or exc})") from exc

    def _open_file(self, index: int) -> None:
        """Start storage file ``index``: header, records, and every declared topic again
        (each file of a split bag reads on its own)."""
        self._file_name = f"{self.path.name}_{index}.mcap"
        self._file_start_ns: int | None = None
        self._file_end_ns = 0
        self._file_count = 0
        self._stream = _UnbufferedFile(self.path / self._file_name)
        self._writer = Writer(
            self._stream, chunk_size=self._chunk_size, compression=_COMPRESSION[self._compression]
        )
        self._writer.start(profile="ros2", library=LIBRARY)
        self._writer.add_metadata("ROS_DISTRO", {"ROS_DISTRO": "jazzy"})
        self._write_rosbag2_record()
        name, text = self._config
        if text is not None:
            self._writer.add_metadata(CONFIG_RECORD, {"config_name": name, "config_yaml": text})
        for record, data in self._records:
            self._writer.add_metadata(record, data)
        self._schemas = {}
        for topic in self._topics.values():
            topic.channel_id = self._register(topic.meta)

    def _register(self, meta: TopicMetadata) -> int:
        """Schema and channel of a topic in the current file."""
        if meta.type not in self._schemas:
            given = self._schema_text.get(meta.type)
            text = rosbag2_schema(given) if given else self._defs.schema(meta.type)
            self._schemas[meta.type] = self._writer.register_schema(
                name=meta.type, encoding="ros2msg", data=text.encode()
            )
        return self._writer.register_channel(
            topic=meta.name,
            message_encoding="cdr",
            schema_id=self._schemas[meta.type],
            metadata={
                "offered_qos_profiles": dump_profiles(meta.offered_qos_profiles),
                "topic_type_hash": meta.type_description_hash,
            },
        )

    def _finish_file(self) -> None:
        try:
            self._writer.flush()
            self._write_rosbag2_record()
            self._writer.finish()
        finally:
            self._stream.close()
        self._done_files.append(self._current_file())

    def _current_file(self) -> FileMetadata:
        start = self._file_start_ns or 0
        duration = self._file_end_ns - start if self._file_count else 0
        return FileMetadata(self._file_name, start, duration, self._file_count)

    def _maybe_split(self, log_time_ns: int) -> None:
        if not self._file_count:
            return
        too_big = self._split_size and self._stream.tell() >= self._split_size
        assert self._file_start_ns is not None
        too_long = self._split_ns and log_time_ns - self._file_start_ns >= self._split_ns
        if too_big or too_long:
            self._finish_file()
            self._open_file(len(self._done_files))

    # -- topics -------------------------------------------------------------------------

    def add_topic(
        self,
        topic: str,
        msgtype: str,
        qos: QosProfile | list[QosProfile] = RELIABLE,
        *,
        schema: str | None = None,
        type_hash: str | None = None,
    ) -> None:
        """Declare a topic before writing to it.

        Args:
            topic: the topic name, e.g. "/rig/signals".
            msgtype: its type, "pkg/msg/Type" (or "pkg/Type").
            qos: the QoS profile(s) its publishers offered.
            schema, type_hash: the type's ros2msg schema text and RIHS01 hash, when they
                come from elsewhere than the installed definitions (copying a bag of types
                not installed here); both or neither.

        Raises:
            BagError: unknown type, or the topic was declared with another type.
        """
        self._check_open()
        msgtype = normalize_type(msgtype)
        if topic in self._topics:
            if self._topics[topic].meta.type != msgtype:
                raise BagError(
                    f"topic {topic!r}: declared as {self._topics[topic].meta.type}, not {msgtype}"
                )
            return
        if not topic.startswith("/"):
            raise BagError.at("topic", topic, "a topic name must start with '/'")
        profiles = [qos] if isinstance(qos, QosProfile) else list(qos)
        if (schema is None) != (type_hash is None):
            raise BagError.at("topic", topic, "give both schema and type_hash, or neither")
        if schema is not None:
            self._schema_text[msgtype] = schema
        meta = TopicMetadata(
            name=topic,
            type=msgtype,
            offered_qos_profiles=profiles,
            type_description_hash=type_hash
            if type_hash is not None
            else self._defs.type_hash(msgtype),
        )
        self._topics[topic] = _Topic(self._register(meta), meta)

    # -- messages -----------------------------------------------------------------------

    def write(
        self,
        topic: str,
        message: bytes | bytearray | memoryview | Any,
        log_time_ns: int,
        publish_time_ns: int | None = None,
    ) -> None:
        """Append one message.

        Args:
            topic: a declared topic.
            message: serialized CDR bytes (as a raw subscription delivers them), or a
                message object of the topic's type from :func:`serialize`'s typestore.
            log_time_ns: receive time [ns since the epoch].
            publish_time_ns: send time [ns]; defaults to ``log_time_ns``.

        Raises:
            BagError: undeclared topic, a message of another type, or a closed bag.
        """
        self._check_open()
        entry = self._topics.get(topic)
        if entry is None:
            raise BagError.at("topic", topic, "not declared with add_topic")
        if isinstance(message, (bytes, bytearray, memoryview)):
            data = bytes(message)
        else:
            data = self.serialize(entry.meta.type, message)
        if log_time_ns < 0:
            raise BagError.at(f"topic {topic!r}: log time [ns]", log_time_ns, "must be >= 0")
        try:
            self._maybe_split(log_time_ns)
            self._writer.add_message(
                channel_id=entry.channel_id,
                log_time=int(log_time_ns),
                data=data,
                publish_time=int(log_time_ns if publish_time_ns is None else publish_time_ns),
                sequence=0,
            )
        except OSError as exc:
            raise self._fail(exc) from exc
        entry.meta.message_count += 1
        self._count += 1
        self._file_count += 1
        self._file_start_ns = (
            log_time_ns if self._file_start_ns is None else min(self._file_start_ns, log_time_ns)
        )
        self._file_end_ns = max(self._file_end_ns, log_time_ns)
        self._start_ns = log_time_ns if self._start_ns is None else min(self._start_ns, log_time_ns)
        self._end_ns = max(self._end_ns, log_time_ns)

    def serialize(self, msgtype: str, message: Any) -> bytes:
        """CDR bytes of a message object of ``msgtype``.

        Raises:
            BagError: the object is not of that type.
        """
        got = getattr(message, "__msgtype__", type(message).__name__)
        if got != msgtype:
            raise BagError(f"message of type {got!r} written to a topic of type {msgtype!r}")
        validate(msgtype, message)
        return bytes(self._defs.typestore(msgtype).serialize_cdr(message, msgtype))

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Add an MCAP Metadata record (string keys and values), e.g. run settings.

        Raises:
            BagError: a reserved name, non-string content, or a closed bag.
        """
        self._check_open()
        if name in (ROSBAG2_RECORD, CONFIG_RECORD):
            raise BagError(f"metadata record {name!r} is written by the bag layer itself")
        if not all(isinstance(k, str) and isinstance(v, str) for k, v in data.items()):
            raise BagError.at("metadata record", name, "keys and values must be strings")
        try:
            self._writer.add_metadata(name, dict(data))
        except OSError as exc:
            raise self._fail(exc) from exc
        self._records.append((name, dict(data)))

    def set_custom_data(self, key: str, value: str) -> None:
        """A ``custom_data`` entry of ``metadata.yaml`` (and of the rosbag2 record), written
        when the bag closes."""
        self._check_open()
        if not (isinstance(key, str) and isinstance(value, str)) or key == "chunk_compression":
            raise BagError.at("custom_data", key, "string keys and values, not chunk_compression")
        self._custom[key] = value

    def flush(self) -> None:
        """Finish the chunk in progress and hand it to the OS (survives a killed process)."""
        self._check_open()
        try:
            self._writer.flush()
        except OSError as exc:
            raise self._fail(exc) from exc

    def _fail(self, exc: OSError) -> BagError:
        """The storage refused data (ENOSPC, EFBIG, EIO): the bag stays as written so far
        (every chunk before this one reads back); nothing more is written to it."""
        self._failed = exc.strerror or str(exc)
        return BagError(
            f"{self.path}: cannot write the bag ({self._failed}) after {self._count} messages; "
            "what was written before the last chunk reads back (`planetary-rig recover`)"
        )

    # -- closing ------------------------------------------------------------------------

    @property
    def metadata(self) -> BagMetadata:
        """The bag's metadata as it stands now (true counts)."""
        start = self._start_ns or 0
        duration = self._end_ns - start if self._count else 0
        return BagMetadata(
            topics=[t.meta for t in self._topics.values()],
            files=[*self._done_files, *([] if self._closed else [self._current_file()])],
            starting_time_ns=start,
            duration_ns=duration,
            message_count=self._count,
            compression_format="",
            compression_mode="",
            custom_data={"chunk_compression": self._compression or "none", **self._custom},
        )

    def _write_rosbag2_record(self) -> None:
        self._writer.add_metadata(ROSBAG2_RECORD, {ROSBAG2_KEY: self.metadata.dump()})

    def close(self) -> None:
        """Finish the MCAP file (summary and index) and write ``metadata.yaml``. Idempotent."""
        if self._closed:
            return
        if self._failed is not None:  # finishing would write again: leave it as it is
            self._closed = True
            self._stream.close()
            return
        try:
            try:
                self._finish_file()
            finally:
                self._closed = True  # the finished file is listed once, not as the current one
            self.metadata.write(self.path)
        except OSError as exc:
            self._stream.close()
            raise self._fail(exc) from exc

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f"{self.path}: bag is closed")
        if self._failed is not None:
            raise BagError(f"{self.path}: cannot write the bag ({self._failed})")

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
