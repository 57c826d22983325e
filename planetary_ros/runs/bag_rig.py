"""What a bag says about itself before its signals are read: its topics by type, and the
gear set it was recorded on (its rig info, its config record, or a config the user names).
"""

from __future__ import annotations

import contextlib

from planetary_ros.bag.errors import BagError
from planetary_ros.bag.reader import BagReader
from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.gears.config import load_config
from planetary_ros.msgs.riginfo import (
    RigDescription,
    rig_description,
    rig_from_config,
    rig_from_info,
)
from planetary_ros.msgs.topics import RIG_INFO


def topics_by_type(reader: BagReader) -> dict[str, list[str]]:
    """The bag's topic names per message type."""
    by_type: dict[str, list[str]] = {}
    for topic in reader.topics.values():
        by_type.setdefault(topic.msgtype, []).append(topic.name)
    return by_type


def bag_rig(
    reader: BagReader,
    by_type: dict[str, list[str]],
    config: str | None,
    harmonics: int = DEFAULT.harmonics,
) -> RigDescription:
    """The gear set a bag was recorded on: ``config`` when given, else its rig info, else
    its config record.

    Raises:
        BagError: none of the three.
    """
    if config is not None:
        cfg = load_config(config)
        return rig_description(cfg, harmonics)
    # Closed at once, not when collected: its reader thread is then gone before a whole-bag
    # analysis forks its workers (runs/window_pool.py).
    with contextlib.closing(reader.messages(by_type.get(RIG_INFO.msgtype, [])[:1])) as first:
        info = next(first, None)
    if info is not None:  # (a rig info topic whose message sits in a corrupt chunk: none)
        return rig_from_info(reader.decode(info))
    if reader.config is not None:
        return rig_from_config(*reader.config, str(reader.path), harmonics)
    raise BagError.of(
        "config", f"{reader.path} has no rig info topic and no config record: name its gear set"
    )
