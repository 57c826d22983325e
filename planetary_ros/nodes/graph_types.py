"""What a generic recorder or player needs of the ROS graph: message classes by type name,
and QoS profiles converted between rclpy and the bag layer's records.

rclpy needs a message class even for a raw (bytes) subscription or publisher; the class
is imported from the type name, as ``ros2 bag`` does through rosidl's type support.
"""

from __future__ import annotations

import importlib
from collections.abc import Container
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.topic_endpoint_info import TopicEndpointInfo

from planetary_ros.errors import InputError
from planetary_ros.msgs import qos as msgqos
from planetary_ros.msgs.definitions import normalize_type


def message_class(msgtype: str) -> Any:
    """The rclpy message class of ``pkg/msg/Type``.

    Raises:
        InputError: the package's Python interfaces are not installed.
    """
    pkg, kind, name = normalize_type(msgtype).split("/")
    try:
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ImportError, AttributeError) as exc:
        raise InputError.at("message type", msgtype, "no Python interface installed") from exc


def new_publishers(
    node: Node, wanted: list[str], seen: Container[str]
) -> list[tuple[str, str, list[TopicEndpointInfo]]]:
    """(topic, type, publishers) of every wanted topic not yet ``seen`` that has publishers
    on the graph now: what a recorder or a bridge subscribes to next."""
    out = []
    for topic, types in node.get_topic_names_and_types():
        if topic in seen or topic not in wanted:
            continue
        infos = node.get_publishers_info_by_topic(topic)
        if infos:
            out.append((topic, types[0], infos))
    return out


def offered_profile(qos: QoSProfile) -> msgqos.QosProfile:
    """A publisher's offered QoS as the bag records it (durations left at their defaults)."""
    return msgqos.QosProfile(
        history=qos.history.name.lower(),
        depth=int(qos.depth),
        reliability=qos.reliability.name.lower(),
        durability=qos.durability.name.lower(),
        liveliness=qos.liveliness.name.lower(),
    )


#: A recording reader's queue [messages]: after a stall the publishers' history (30 s of
#: 50 ms blocks, 600) arrives at once, faster than the callbacks take it; a shallower queue
#: drops the oldest before they are written.
READER_DEPTH = msgqos.RECORDER.depth


def subscription_profile(offered: list[QoSProfile]) -> QoSProfile:
    """A QoS that matches every offered profile and loses nothing it can avoid: reliable
    and transient-local only when every publisher offers it (rosbag2's adaptive rule),
    with a deep queue."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(
        q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered
    )
    return QoSProfile(
        depth=READER_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )
