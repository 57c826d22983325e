"""How a source (the simulator, the player) starts and ends its stream so that no one
misses a message: it holds the stream until its subscribers have matched, and it stops
only once they have acknowledged the last messages.
"""

from __future__ import annotations

import time

from rclpy.duration import Duration
from rclpy.node import Node

from planetary_ros.nodes.network import readers_may_be_remote
from planetary_ros.nodes.parameters import Param
from planetary_ros.nodes.process import Stop

#: Longest a source holds its stream for subscribers before starting anyway [s].
WAIT_LIMIT_S = 30.0
#: Longest a source waits for the acknowledgement of its last messages [s].
ACK_TIMEOUT_S = 5.0

#: The gate's parameters, as the rig's sources (simulator, a real rig's) declare them.
GATE = (
    Param("wait_for_subscribers", 0, "hold the stream until this many subscribers matched", 0),
    Param(
        "wait_for_nodes",
        "",
        "hold the stream until these nodes subscribe (comma-separated names: the consumers "
        "on another host)",
    ),
    Param(
        "subscriber_wait_s",
        WAIT_LIMIT_S,
        "longest hold for the subscribers before streaming anyway [s] (0: no limit)",
        0.0,
    ),
)


class SubscriberGate:
    """Holds a source (simulator, player) until each of its publishers has ``count``
    subscribers and a subscription of every node in ``nodes`` (names without namespace:
    the consumers on another host, whose number is not known here), so a graph's analyser
    and recorder see its first message; opens anyway after ``limit_s`` (0: never), with a
    warning. ``count`` 0 and no ``nodes``: open at once."""

    def __init__(
        self,
        node: Node,
        publishers: list,
        count: int,
        nodes: tuple[str, ...] = (),
        limit_s: float = WAIT_LIMIT_S,
    ) -> None:
        self.node = node
        self.publishers = publishers
        self.count = count
        self.nodes = tuple(nodes)
        self.limit_s = limit_s
        self._since = time.monotonic()

    @property
    def waiting(self) -> bool:
        return self.count > 0 or bool(self.nodes)

    def _subscribed(self, pub) -> bool:
        if pub.get_subscription_count() < self.count:
            return False
        if not self.nodes:
            return True
        names = {i.node_name for i in self.node.get_subscriptions_info_by_topic(pub.topic_name)}
        return all(n in names for n in self.nodes)

    def ready(self) -> bool:
        """True from the moment the gate opens."""
        if not self.waiting:
            return True
        matched = all(self._subscribed(p) for p in self.publishers)
        if not matched and (self.limit_s <= 0 or time.monotonic() - self._since <= self.limit_s):
            return False
        if not matched:
            who = ", ".join(self.nodes) or f"{self.count} subscribers"
            self.node.get_logger().warning(
                f"starting without {who}: not all matched within {self.limit_s:g} s"
            )
        self.count, self.nodes = 0, ()
        return True


def stop_when_acked(publishers: list, stop: Stop, status: object | None = None) -> None:
    """Stop once every subscriber has acknowledged the last messages (reliable QoS), or
    after ``ACK_TIMEOUT_S`` each: a fixed linger loses them on a loaded machine.

    ``status``: the source's ``/diagnostics`` publisher, whose last status says the
    stream is whole. A consumer on another host stops on that status (it cannot see the
    source's process end), and over a lossy link its repair may come after the last
    block's, so it is waited for too where the readers may be remote. Not on localhost,
    where nothing is lost and the supervisor sees the process end: its acknowledgement
    waits for Fast DDS's heartbeat (3 s by default), and every run's end would wait for
    it (docs/performance.md)."""
    waited = list(publishers)
    if status is not None and readers_may_be_remote():
        waited.append(status)
    for pub in waited:
        pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
    stop()


def gate_of(node: Node, publishers: list, params: dict) -> SubscriberGate:
    """The gate a source's :data:`GATE` parameters describe."""
    nodes = tuple(n.strip() for n in params["wait_for_nodes"].split(",") if n.strip())
    return SubscriberGate(
        node, publishers, params["wait_for_subscribers"], nodes, params["subscriber_wait_s"]
    )
