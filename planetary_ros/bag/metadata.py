"""The rosbag2 bag metadata (``metadata.yaml``, version 9) and the MCAP records that carry it.

rosbag2 keeps the same YAML in two places: the ``metadata.yaml`` file beside the storage
files, written at close, and an MCAP Metadata record named ``rosbag2`` (key
``serialized_metadata``) inside each storage file. The rig config travels as a second
Metadata record, so a bag is analysable on its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from planetary_ros.bag.errors import BagError
from planetary_ros.errors import InputError, not_text
from planetary_ros.msgs.qos import QosProfile, load_profiles

VERSION = 9
ROSBAG2_RECORD = "rosbag2"
ROSBAG2_KEY = "serialized_metadata"
CONFIG_RECORD = "planetary_rig_config"
#: Where a run's data came from when not from the simulator (``monitor``: the source, the
#: map, the topics or the device and its channels; ``import``: the file and the map).
SOURCE_RECORD = "planetary_rig_source"
IMPORT_RECORD = "planetary_rig_import"
METADATA_FILE = "metadata.yaml"


@dataclass
class TopicMetadata:
    """One topic of a bag: what rosbag2 records of it, and its message count."""

    name: str
    type: str
    offered_qos_profiles: list[QosProfile] = field(default_factory=list)
    type_description_hash: str = ""
    serialization_format: str = "cdr"
    message_count: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "topic_metadata": {
                "name": self.name,
                "type": self.type,
                "serialization_format": self.serialization_format,
                "offered_qos_profiles": [p.to_dict() for p in self.offered_qos_profiles],
                "type_description_hash": self.type_description_hash,
            },
            "message_count": self.message_count,
        }


@dataclass
class FileMetadata:
    """One storage file of a bag."""

    path: str
    starting_time_ns: int = 0
    duration_ns: int = 0
    message_count: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "path": self.path,
            "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
            "duration": {"nanoseconds": self.duration_ns},
            "message_count": self.message_count,
        }


@dataclass
class BagMetadata:
    """The content of ``rosbag2_bagfile_information``."""

    topics: list[TopicMetadata] = field(default_factory=list)
    files: list[FileMetadata] = field(default_factory=list)
    starting_time_ns: int = 0
    duration_ns: int = 0
    message_count: int = 0
    compression_format: str = ""
    compression_mode: str = ""
    custom_data: dict[str, str] = field(default_factory=dict)
    ros_distro: str = "jazzy"
    storage_identifier: str = "mcap"
    version: int = VERSION

    def to_dict(self) -> dict[str, Any]:
        return {
            "version": self.version,
            "storage_identifier": self.storage_identifier,
            "duration": {"nanoseconds": self.duration_ns},
            "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
            "message_count": self.message_count,
            "topics_with_message_count": [t.to_dict() for t in self.topics],
            "compression_format": self.compression_format,
            "compression_mode": self.compression_mode,
            "relative_file_paths": [f.path for f in self.files],
            "files": [f.to_dict() for f in self.files],
            "custom_data": dict(self.custom_data),
            "ros_distro": self.ros_distro,
        }

    def dump(self) -> str:
        """The YAML of the inner mapping, as in the ``rosbag2`` MCAP record."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    def write(self, directory: Path) -> None:
        """Write ``metadata.yaml`` atomically (a reader never sees half a file); a write that
        fails (a full disk) leaves no temporary file beside the bag.

        Raises:
            OSError: the file could not be written.
        """
        text = yaml.safe_dump({"rosbag2_bagfile_information": self.to_dict()}, sort_keys=False)
        tmp = directory / (METADATA_FILE + ".tmp")
        try:
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(directory / METADATA_FILE)
        except OSError:
            tmp.unlink(missing_ok=True)
            raise

    @classmethod
    def from_dict(cls, info: dict[str, Any], source: str) -> BagMetadata:
        """Parse ``rosbag2_bagfile_information`` (versions 5-9).

        Raises:
            BagError: a required key is missing; the message names ``source`` and the key.
        """
        try:
            topics = []
            for entry in info.get("topics_with_message_count") or []:
                meta = entry["topic_metadata"]
                topics.append(
                    TopicMetadata(
                        name=meta["name"],
                        type=meta["type"],
                        offered_qos_profiles=load_profiles(meta.get("offered_qos_profiles")),
                        type_description_hash=meta.get("type_description_hash", "") or "",
                        serialization_format=meta.get("serialization_format", "cdr"),
                        message_count=int(entry.get("message_count", 0)),
                    )
                )
            files = [
                FileMetadata(
                    path=f["path"],
                    starting_time_ns=int(f["starting_time"]["nanoseconds_since_epoch"]),
                    duration_ns=int(f["duration"]["nanoseconds"]),
                    message_count=int(f["message_count"]),
                )
                for f in info.get("files") or []
            ]
            if not files:
                files = [FileMetadata(path=p) for p in info["relative_file_paths"]]
            return cls(
                topics=topics,
                files=files,
                starting_time_ns=int(info["starting_time"]["nanoseconds_since_epoch"]),
                duration_ns=int(info["duration"]["nanoseconds"]),
                message_count=int(info["message_count"]),
                compression_format=info.get("compression_format", "") or "",
                compression_mode=info.get("compression_mode", "") or "",
                custom_data=dict(info.get("custom_data") or {}),
                ros_distro=info.get("ros_distro", "") or "",
                storage_identifier=info.get("storage_identifier", ""),
                version=int(info["version"]),
            )
        except InputError:  # a bad QoS record: its own message names it
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise BagError(
                f"{source}: rosbag2_bagfile_information: missing or bad key {exc}"
            ) from exc

    @classmethod
    def read(cls, directory: Path) -> BagMetadata:
        """Read ``<directory>/metadata.yaml``.

        Raises:
            BagError: unreadable YAML or missing keys.
        """
        path = directory / METADATA_FILE
        try:
            data = yaml.safe_load(path.read_text(encoding="utf-8"))
        except UnicodeDecodeError as exc:
            raise BagError(not_text(path, exc)) from exc
        except (OSError, yaml.YAMLError) as exc:
            raise BagError(f"{path}: cannot read: {' '.join(str(exc).split())}") from exc
        if not isinstance(data, dict) or "rosbag2_bagfile_information" not in data:
            raise BagError(f"{path}: key 'rosbag2_bagfile_information' missing")
        return cls.from_dict(data["rosbag2_bagfile_information"], str(path))
