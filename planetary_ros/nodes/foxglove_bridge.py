"""The ``foxglove_bridge`` node: the graph's topics, live, to Foxglove over a WebSocket.

As ROS's own foxglove_bridge does, messages go out raw: each topic becomes a channel of the
official Foxglove SDK (``foxglove-sdk``) with its ``ros2msg`` schema (written as rosbag2
writes it, the form Foxglove parses) and ``cdr`` encoding, and each message's CDR bytes
are forwarded unchanged. The server binds 127.0.0.1 unless told otherwise; another host is
said loudly, since it makes the rig's data reachable from other machines.

A viewer never slows the rig. The bridge subscribes as the recorder does (reliable where
every publisher offers it, with a deep queue: best effort lost whole 50 ms encoder blocks on
a busy machine), its callbacks only append to a bounded queue, so the bridge itself never
lags, and a thread of its own hands the queue to the SDK, which keeps a bounded backlog per
client and drops the oldest data there: a slow viewer is dropped to, never waited for.
What the queue cannot take is dropped and counted, per topic, in /diagnostics. With
``clock`` the sim time of /clock goes to Foxglove's time capability.

Parameters: :data:`PARAMETERS` (docs/interfaces.md).
"""

from __future__ import annotations

import collections
import ipaddress
import threading
import time

import foxglove
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from foxglove.websocket import Capability, Client, ServerListener
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.topics import (
    CLOCK,
    DIAGNOSTICS,
    ENCODERS,
    NAMESPACE,
    RIG_INFO,
    SIGNALS,
    SPECTRA,
    TUNING_REPORT,
)
from planetary_ros.nodes.diagnostics import OK, WARN, publish_status
from planetary_ros.nodes.errors import ParameterError
from planetary_ros.nodes.graph_types import message_class, new_publishers, subscription_profile
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, run_node
from planetary_ros.nodes.qos import RELIABLE

NAME = "foxglove_bridge"
#: The diagnostics status of this node.
STATUS = f"{NAMESPACE}/{NAME}"
DEFAULT_PORT = 8765
FORWARDED = [t.name for t in (SIGNALS, ENCODERS, RIG_INFO, TUNING_REPORT, *SPECTRA, DIAGNOSTICS)]
PARAMETERS = (
    Param("port", DEFAULT_PORT, "WebSocket port (0: any free port)", 0, 65535),
    Param("host", "127.0.0.1", "address to bind (another than loopback exposes the rig)"),
    Param("topics", FORWARDED, "topics to forward"),
    Param("clock", False, "send /clock's sim time to Foxglove's time capability"),
    Param("queue", 4096, "messages held for the SDK before new ones are dropped", at_least=1),
)


class FoxgloveBridge(Node):
    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        self.wanted = list(p["topics"])
        host = p["host"]
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = host == "localhost"
        caps = [Capability.Time] if p["clock"] else []
        #: The last message of each latched topic (the rig info): sent again when a client
        #: subscribes, as a late ROS subscriber would get it.
        self._latched: dict[str, bytes] = {}
        try:
            self.server = foxglove.start_server(
                name="planetary_ros",
                host=host,
                port=p["port"],
                capabilities=caps,
                server_listener=_Resend(self),
            )
        except Exception as exc:  # the SDK raises its own error type for a bind failure
            raise ParameterError.at(
                "parameter port", p["port"], f"cannot listen on {host} ({exc})"
            ) from exc
        self.port = self.server.port
        if not loopback:
            self.get_logger().warning(
                f"Foxglove bridge bound to {host}:{self.port}: the rig's data are reachable "
                "from other machines"
            )
        self.channels: dict[str, foxglove.Channel] = {}
        self.forwarded: dict[str, int] = {}
        self.dropped: dict[str, int] = {}
        self._subs: dict[str, object] = {}
        self._queue: collections.deque = collections.deque()
        self._limit = p["queue"]
        self._wake = threading.Condition()
        self._running = True
        self._thread = threading.Thread(target=self._forward, name="foxglove", daemon=True)
        self._thread.start()
        if p["clock"]:
            self.create_subscription(Clock, CLOCK.name, self._on_clock, QoSProfile(depth=10))
        self._diag = self.create_publisher(DiagnosticArray, DIAGNOSTICS.name, RELIABLE)
        self.create_timer(0.5, self._discover)
        self.create_timer(1.0, self._diagnose)
        self._discover()
        self.get_logger().info(f"Foxglove bridge on ws://{host}:{self.port} for {self.wanted}")

    def _discover(self) -> None:
        for topic, msgtype, infos in new_publishers(self, self.wanted, self._subs):
            qos = subscription_profile([i.qos_profile for i in infos])
            self._subscribe(topic, msgtype, qos)

    def _subscribe(self, topic: str, msgtype: str, qos: QoSProfile) -> None:
        try:
            cls = message_class(msgtype)
            schema = installed().schema(msgtype)
        except Exception as exc:  # no interface or no .msg: not forwardable
            self.get_logger().warning(f"not forwarding {topic}: {exc}")
            self._subs[topic] = None
            return
        self.channels[topic] = foxglove.Channel(
            topic,
            schema=foxglove.Schema(name=msgtype, encoding="ros2msg", data=schema.encode()),
            message_encoding="cdr",
        )
        self.forwarded[topic] = self.dropped[topic] = 0
        latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        callback = self._on_latched if latched else self._enqueue
        self._subs[topic] = self.create_subscription(
            cls, topic, lambda raw, topic=topic: callback(topic, raw), qos, raw=True
        )

    def _on_latched(self, topic: str, raw: bytes) -> None:
        self._latched[topic] = raw
        self._enqueue(topic, raw)

    def resend(self, topic: str) -> None:
        """A client subscribed: the latched topic's last message again."""
        raw = self._latched.get(topic)
        if raw is not None:
            self._enqueue(topic, raw)

    def _enqueue(self, topic: str, raw: bytes) -> None:
        if len(self._queue) >= self._limit:
            self.dropped[topic] += 1
            return
        self._queue.append((topic, raw, time.time_ns()))
        with self._wake:
            self._wake.notify()

    def _forward(self) -> None:
        while self._running:
            with self._wake:
                if not self._queue:
                    self._wake.wait(0.2)
            while self._queue:
                topic, raw, stamp = self._queue.popleft()
                self.channels[topic].log(raw, log_time=stamp)
                self.forwarded[topic] += 1

    def _on_clock(self, msg: Clock) -> None:
        self.server.broadcast_time(msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    def _diagnose(self) -> None:
        values = {"port": str(self.port)}
        for topic in self.forwarded:
            values[f"forwarded {topic}"] = str(self.forwarded[topic])
            values[f"dropped {topic}"] = str(self.dropped[topic])
        dropped = sum(self.dropped.values())
        publish_status(
            self,
            self._diag,
            level=WARN if dropped else OK,
            name=STATUS,
            message=f"{dropped} messages dropped" if dropped else "forwarding",
            hardware_id="foxglove",
            values=values,
        )

    def close(self) -> None:
        self._running = False
        self._thread.join(timeout=2.0)
        self.server.stop()
        counts = ", ".join(
            f"{t} {self.forwarded[t]} (dropped {self.dropped[t]})" for t in self.forwarded
        )
        self.get_logger().info(f"Foxglove bridge closed: {counts}")


class _Resend(ServerListener):
    """Hands the latched topics' last messages to clients that subscribe late."""

    def __init__(self, bridge: FoxgloveBridge) -> None:
        self.bridge = bridge

    def on_subscribe(self, client: Client, channel: object) -> None:
        # The server counts the subscription once this callback has returned: resend after.
        threading.Timer(0.2, self.bridge.resend, (channel.topic,)).start()


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, FoxgloveBridge, argv, finish=lambda node: node.close())


if __name__ == "__main__":
    raise SystemExit(main())
