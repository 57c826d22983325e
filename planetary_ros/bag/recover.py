"""``planetary-rig recover``: a damaged or unfinished bag rewritten as a whole one.

What :class:`planetary_ros.bag.reader.BagReader` can read of a truncated or corrupt MCAP
file (every record up to the damage: in practice every finished chunk) is written to a new
bag with the same topics, types and schemas (the bag's own, so types not installed here
survive), offered QoS, type hashes, log and publish times, the rig config and the other
metadata records: the job of ``mcap recover``, in the rosbag2 layout.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

from planetary_ros.bag.metadata import CONFIG_RECORD, ROSBAG2_RECORD
from planetary_ros.bag.reader import BagReader
from planetary_ros.bag.writer import BagWriter

#: Records the writer writes itself.
_OWN_RECORDS = {CONFIG_RECORD, ROSBAG2_RECORD, "ROS_DISTRO"}


@dataclass
class RecoverResult:
    """What was recovered."""

    out: Path
    messages: int
    topics: dict[str, int] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


def recover_bag(src: str | Path, out: str | Path) -> RecoverResult:
    """Copy every readable message of ``src`` into a new, closed bag ``out``.

    Raises:
        BagError: ``src`` is not a bag or MCAP file, or ``out`` exists.
    """
    reader = BagReader(src)
    config = reader.config
    counts: dict[str, int] = {}
    bag = BagWriter(
        out,
        config_yaml=config[1] if config else None,
        config_name=config[0] if config else "",
    )
    try:
        with bag:
            for name in reader.record_names():
                if name not in _OWN_RECORDS:
                    for record in reader.metadata_records(name):
                        bag.add_metadata(name, record)
            for topic in reader.topics.values():
                bag.add_topic(
                    topic.name,
                    topic.msgtype,
                    topic.offered_qos_profiles,
                    schema=topic.schema,
                    type_hash=topic.type_hash,
                )
                counts[topic.name] = 0
            for m in reader.messages():
                bag.write(m.topic, m.data, m.log_time_ns, m.publish_time_ns)
                counts[m.topic] += 1
    except BaseException:  # a full disk, Ctrl-C: no half copy that looks whole
        shutil.rmtree(bag.path, ignore_errors=True)
        raise
    return RecoverResult(Path(out), sum(counts.values()), counts, list(reader.warnings))
