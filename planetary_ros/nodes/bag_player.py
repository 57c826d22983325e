"""The ``bag_player`` node: a bag's messages back onto topics, raw, in their own rhythm.

Messages are published as the stored CDR bytes, at their recorded log times scaled by
``1 / rate``, each topic with the QoS its publishers offered when it was recorded (rig
info stays transient-local for late joiners). Bags from our recorder, from ``simulate`` and
rosbag2-layout bags of other writers play alike; a topic whose type has no Python interface
here is skipped with a warning.

Parameters: :data:`PARAMETERS` (``ros2 param describe`` shows each; docs/interfaces.md).
Messages of transient-local topics before ``start_offset_s`` (the rig info) are still sent
at once; ``wait_for_subscribers`` holds playback for at most 30 s.
"""

from __future__ import annotations

import time
from collections.abc import Iterator

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from planetary_ros.bag.reader import BagReader, RawMessage
from planetary_ros.errors import InputError
from planetary_ros.msgs.topics import CLOCK
from planetary_ros.nodes.errors import ParameterError
from planetary_ros.nodes.gate import SubscriberGate, stop_when_acked
from planetary_ros.nodes.graph_types import message_class
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, exit_process, run_node
from planetary_ros.nodes.qos import RELIABLE, to_rclpy

NAME = "bag_player"
_NS = 1_000_000_000
# A string-array parameter cannot default to an empty list (rclpy cannot tell its type),
# so the lists default to one empty string, read as none.
PARAMETERS = (
    Param("bag", "", "the bag to play (required)"),
    Param("rate", 1.0, "playback speed (2.0: twice as fast)", above=0.0),
    Param("loop", False, "start over at the end"),
    Param("publish_clock", False, "publish /clock from the recorded times"),
    Param("start_offset_s", 0.0, "skip the first seconds of the bag [s]", 0.0),
    Param("topics", [""], "only these topics (empty: all)"),
    Param("remap", [""], "FROM:=TO topic renames"),
    Param("wait_for_subscribers", 0, "hold playback until every topic has this many", 0),
)


def parse_remaps(entries: list[str]) -> dict[str, str]:
    """``["/a:=/b", ...]`` -> {"/a": "/b"}.

    Raises:
        ParameterError: an entry without ``:=``.
    """
    out = {}
    for entry in entries:
        if ":=" not in entry:
            raise ParameterError.at("parameter remap", entry, "expected FROM:=TO")
        a, b = entry.split(":=", 1)
        out[a.strip()] = b.strip()
    return out


class BagPlayer(Node):
    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        path, self.rate, self.loop = p["bag"], p["rate"], p["loop"]
        self.offset_ns = round(p["start_offset_s"] * _NS)
        only = [t for t in p["topics"] if t]
        remap = parse_remaps([r for r in p["remap"] if r])
        if not path:
            raise ParameterError.of("parameter bag", "the bag to play is required")
        self.reader = BagReader(path)
        self._warned = 0
        self._warn()
        self._pubs = {}
        self._latched: set[str] = set()  # topics whose messages matter to late joiners
        for name, info in self.reader.topics.items():
            if only and name not in only:
                continue
            try:
                cls = message_class(info.msgtype)
            except InputError as exc:
                self.get_logger().warning(f"not playing {name}: {exc}")
                continue
            profile = info.offered_qos_profiles[0] if info.offered_qos_profiles else None
            qos = to_rclpy(profile) if profile else RELIABLE
            if profile is not None and profile.durability == "transient_local":
                self._latched.add(name)
            self._pubs[name] = self.create_publisher(cls, remap.get(name, name), qos)
        if not self._pubs:
            raise ParameterError(f"{path}: no topic to play")
        clock = p["publish_clock"]
        self._clock_pub = self.create_publisher(Clock, CLOCK.name, RELIABLE) if clock else None
        self._gate = SubscriberGate(self, list(self._pubs.values()), p["wait_for_subscribers"])
        self.published = 0
        self.loops = 0
        self._done_at: int | None = None
        self._begin()
        self.create_timer(0.001, self._tick)

    def _warn(self) -> None:
        """Log the reader's warnings not yet logged: a corrupt chunk is found as it is read."""
        for w in self.reader.warnings[self._warned :]:
            self.get_logger().warning(w)
        self._warned = len(self.reader.warnings)

    def _begin(self) -> None:
        self._messages: Iterator[RawMessage] = iter(self.reader.messages(list(self._pubs)))
        self._next: RawMessage | None = next(self._messages, None)
        self._origin_ns: int | None = None
        self._wall0 = time.monotonic_ns()
        self._played_this_pass = False

    def _tick(self) -> None:
        if self._gate.waiting:
            if not self._gate.ready():
                return
            self._wall0 = time.monotonic_ns()  # playback's clock starts now
        now = time.monotonic_ns()
        while self._next is not None:
            m = self._next
            if self._origin_ns is None:
                self._origin_ns = m.log_time_ns
            rel = m.log_time_ns - self._origin_ns
            if rel < self.offset_ns:
                if m.topic in self._latched:  # rig info and the like: still sent, at once
                    self._pubs[m.topic].publish(m.data)
                self._next = next(self._messages, None)
                continue
            if self._wall0 + (rel - self.offset_ns) / self.rate > now:
                return
            self._pubs[m.topic].publish(m.data)
            self._played_this_pass = True
            if self._clock_pub is not None:
                msg = Clock()
                msg.clock.sec, msg.clock.nanosec = divmod(m.log_time_ns, _NS)
                self._clock_pub.publish(msg)
            self.published += 1
            self._next = next(self._messages, None)
            self._warn()
        if self.loop and self._played_this_pass:
            self.loops += 1
            self._begin()
        elif self.loop:
            raise ParameterError(
                f"parameter start_offset_s {self.offset_ns / _NS:g}: nothing to play after it"
            )
        elif self._done_at is None:
            self.get_logger().info(f"played {self.published} messages")
            self._done_at = now
            stop_when_acked(list(self._pubs.values()), self.stop)


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, BagPlayer, argv)


if __name__ == "__main__":
    exit_process(main())
