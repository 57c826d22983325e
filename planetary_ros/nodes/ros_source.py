"""The ``ros_source`` node: a real rig's ROS drivers in the simulator's place.

Subscribes to the topics the import map's ``topics`` section names (docs/import.md,
docs/monitor.md), each with the type its publisher has on the graph (resolved at run time
from the installed interfaces) and a QoS matched to that publisher's (reliable where it
is reliable, best effort where it is not), and republishes them as the graph's own
stream, in its namespace (default ``/rig``): ``signals`` (SignalBlock, one sequence, on the
DAQ's clock: :mod:`planetary_ros.runs.topic_stream`), ``encoders`` where the map names a
tacho channel (its pulses as the shaft's edges: :class:`planetary_ros.dsp.tacho.PulseTracker`)
and ``rig_info`` (RigInfo of the config, latched), with ``/diagnostics`` every second:
blocks published, and per topic the messages taken and lost, late, repeated or out of
order. What a topic did not deliver is
a skipped sequence number (the analyser and the recorder see a gap) and is logged with
its time range.

Parameters: :data:`PARAMETERS`. The source holds its subscriptions until its own
subscribers (the analyser, the recorder) have matched, so they see its first block; it
stops after ``duration_s`` of data, or with status 3 once no mapped topic has had a
publisher for ``topic_wait_s`` (the rig's drivers gone: what they sent is handed on).
"""

from __future__ import annotations

import time

import rclpy
from rclpy.node import Node

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.nodes.diagnostics import DONE, ERROR, OK, WARN, publish_status
from planetary_ros.nodes.graph_types import message_class, subscription_profile
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, exit_process, run_node
from planetary_ros.nodes.rig_outputs import CONFIG, HISTORY, STREAM, Absence, Away, RigOutputs
from planetary_ros.runs.import_map import load_map
from planetary_ros.runs.topic_stream import TopicStream, check_fields, stream_rate

NAME = "ros_source"
_NS = 1_000_000_000
#: Messages a foreign topic's subscription queues: a per-sample topic at 25.6 kHz for 4 s,
#: which the source may take behind the others' (its callbacks are the dearer).
DEPTH = 100_000
#: A topic silent this long while another delivers has stalled [s]: what it left open is
#: given up and named, and the stream goes on without it.
STALL_S = 2.0
#: A header-less topic quiet this long (or two of its messages' length, if longer) has sent
#: its last message for now [s].
RELEASE_S = 0.25
#: Messages taken from one topic's queue a tick (10 ms).
BATCH = 5_000
#: How often the mapped topics' publishers are counted [s].
CHECK_S = 0.1
#: The run's status when the rig's drivers left the graph and did not come back (as an
#: openDAQ device that stays away: the data they sent is whole, the run is short).
EXIT_DRIVERS_GONE = 3


def _unused(msg: object) -> None:
    """The subscriptions' callback, which no executor calls (:meth:`RosSource._drain`)."""


PARAMETERS = (
    CONFIG,
    Param("map", "", "the import map whose topics section names the rig's topics"),
    *STREAM,
    Param(
        "topic_wait_s",
        20.0,
        "longest wait for every mapped topic's publisher, and for the drivers to come back "
        "once all have left [s]",
        0.0,
    ),
    HISTORY,
)


class RosSource(Node):
    """Republishes a rig's foreign topics as the graph's signal blocks."""

    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, namespace="rig", context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        if not p["map"]:
            raise InputError.at("parameter map", "", "an import map with a topics section")
        self.cfg = load_config(p["config"])
        self.map = load_map(p["map"])
        if not self.map.topics:
            raise InputError.at(f"{self.map.path}: topics", None, "the map needs a topics section")
        self.rate_hz = stream_rate(self.map.topics, self.map.path)
        block = max(1, round(p["block_duration_s"] * self.rate_hz))
        self.stream = TopicStream(self.map.topics, self.map.path, block)
        self.topic_wait_s = p["topic_wait_s"]
        # A tacho channel of the topics: its pulses become the shaft's encoder edges.
        self.out = RigOutputs(
            self, self.cfg, p, self.rate_hz, block, list(self.stream.channel_names),
            self.map.tachos,
        )  # fmt: skip
        self._subs: list = []
        # The subscriptions live on a node no executor spins: this node's timer takes
        # their messages in batches. rclpy's executor costs a wait a callback, which holds
        # a per-sample topic to a few thousand messages a second.
        self._reader = rclpy.create_node(f"{NAME}_reader", namespace="rig", context=context)
        self._gate_opened: float | None = None
        self._start: float | None = None
        self._done = False
        self._reported: dict[str, int] = {}
        self._heard: dict[int, float] = {}
        #: Since when some topic has delivered without a pause of every topic (None: all
        #: are silent now): a topic's silence counts as a stall from then on only.
        self._delivering_since: float | None = None
        self._stalled_logged: set[int] = set()
        self._rebase_logged = False
        #: The drivers' absence (no mapped topic with a publisher).
        self._drivers = Absence(self.topic_wait_s)
        self.create_timer(0.01, self._tick)
        self.create_timer(CHECK_S, self._watch_publishers)
        self.create_timer(1.0, self._diagnose)
        self.get_logger().info(
            f"{self.cfg.name}: {len(self.map.topics)} topic(s) of {self.map.path}, "
            f"{self.rate_hz:g} Hz, {self.stream.block} samples a block"
        )

    # -- start: the publishers of every mapped topic, then the subscriptions -------------

    def _tick(self) -> None:
        if self._done:
            self.out.stop_when_acked(self.stop)
            return
        if self._subs:
            self._drain()
            self._check_stalls()
            return
        if not self.out.gate.ready():
            return
        if self._gate_opened is None:
            self._gate_opened = time.monotonic()  # the wait for topics starts now
        found = dict(self.get_topic_names_and_types())
        # A topic with a subscriber only is on the graph too: it needs a publisher.
        missing = [
            t.topic
            for t in self.map.topics
            if t.topic not in found or self.count_publishers(t.topic) == 0
        ]
        if missing:
            if time.monotonic() - self._gate_opened > self.topic_wait_s:
                raise InputError.at(
                    f"{self.map.path}: topics",
                    missing[0],
                    f"no publisher within {self.topic_wait_s:g} s",
                )
            return
        for i, t in enumerate(self.map.topics):
            kind = found[t.topic][0]
            cls = message_class(kind)
            check_fields(self.map.path, i, t, cls, kind)
            # rosbag2's rule, as the recorder's (reliable only where every publisher is),
            # with a queue for a per-sample topic taken behind the others.
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(t.topic)]
            qos = subscription_profile(offered)
            qos.depth = DEPTH
            self._subs.append(self._reader.create_subscription(cls, t.topic, _unused, qos))
            self.get_logger().info(f"{t.topic}: {kind}, {qos.reliability.name.lower()}")
        self._start = time.monotonic()

    # -- the stream ----------------------------------------------------------------------

    def _on_message(self, i: int, msg: object, info: dict) -> None:
        if self._done:
            return
        self._heard[i] = time.monotonic()
        # A message without a header stamp is timed by when its publisher sent it (its
        # clock, as its stamps would be), not by when this process got to it.
        sent_ns = int(info.get("source_timestamp") or self.get_clock().now().nanoseconds)
        try:
            blocks = self.stream.add(i, msg, sent_ns)
        except InputError as exc:  # a message the map cannot read: the map's fault
            self.get_logger().error(str(exc))
            self.stop.exit_code = 2
            self.stop()
            return
        if self.stream.rebased_ns and not self._rebase_logged:
            self._rebase_logged = True
            for j, gap in self.stream.rebased_ns.items():
                self.get_logger().warning(
                    f"{self.map.topics[j].topic}: header stamps {gap / 1e9:+.3f} s from the "
                    "clock the header-less topics are sent by (a bag played again, or a DAQ "
                    "clock not set): placed on that clock by the least gap of its first 0.5 s"
                )
        self._publish(blocks)
        self._log_losses()

    def _drain(self) -> None:
        """Take every message queued on each subscription (at most ``BATCH`` a topic a
        tick, so a busy topic does not hold the others up)."""
        for i, sub in enumerate(self._subs):
            for _ in range(BATCH):
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    break
                self._on_message(i, *taken)
                if self._done or self.stop.requested:
                    return

    def destroy_node(self) -> None:
        self._reader.destroy_node()
        super().destroy_node()

    def _check_stalls(self) -> None:
        """A header-less topic's last message is placed once the topic has been quiet for
        ``RELEASE_S`` (it waits for the next to tell a delay from a loss); a topic silent
        for ``STALL_S`` while another delivers has stalled."""
        now = time.monotonic()
        for i, heard in self._heard.items():
            if now - heard > max(RELEASE_S, 2 * self.stream.period_s(i)):
                self._publish(self.stream.release(i))
        if self.stream.origin_ns is None and self._heard and self._start is not None:
            # The stream starts once every topic has sent: one that never does, while
            # another delivers, is named rather than waited for without end.
            quiet = [t.topic for i, t in enumerate(self.map.topics) if i not in self._heard]
            if quiet and now - self._start > self.topic_wait_s:
                raise InputError.at(
                    f"{self.map.path}: topics",
                    quiet[0],
                    f"no message within {self.topic_wait_s:g} s while the others deliver",
                )
        if not self._heard or now - max(self._heard.values()) > STALL_S:
            self._delivering_since = None
            return  # all silent: the rig paused, nothing to give up
        if self._delivering_since is None:
            self._delivering_since = now
        for i in range(len(self.map.topics)):
            # Silent while the others deliver: not through a pause of them all (a stalled
            # link or driver), after which one topic may come back a moment before another.
            heard = max(self._heard.get(i, self._start or now), self._delivering_since)
            if now - heard > STALL_S and i not in self._stalled_logged:
                self._stalled_logged.add(i)
                self.get_logger().warning(
                    f"{self.map.topics[i].topic}: silent for {now - heard:.1f} s while the "
                    "others deliver: its missing data is given up"
                )
                self._publish(self.stream.stall(i))
                self._log_losses()
            elif now - heard <= STALL_S:
                self._stalled_logged.discard(i)

    def _watch_publishers(self) -> None:
        """Log the rig's drivers leaving the graph (no mapped topic has a publisher) and
        coming back; end the run if they stay away ``topic_wait_s``, handing on what they
        sent, rather than wait without end for data that will not come (a driver stopped
        short of ``duration_s``, a bag played to its end). Topics whose publishers are there
        but silent are a paused rig: waited for. Drivers that have just left are not gone
        while what they sent is still being taken (their last messages are acknowledged
        once queued here, not once taken: a per-sample topic's queue may hold seconds).
        Counted from the subscriptions on, until the run is done."""
        if not self._subs or self._done:
            return
        now = time.monotonic()
        recent = bool(self._heard) and now - max(self._heard.values()) <= STALL_S
        there = recent or any(self.count_publishers(t.topic) > 0 for t in self.map.topics)
        change, away_s = self._drivers.update(now, there)
        if change is Away.GONE:
            self.get_logger().warning(
                f"no publisher of the map's topics after {self._data_s():.3f} s of data: "
                f"waiting up to {self.topic_wait_s:g} s for the rig's drivers to come back"
            )
        elif change is Away.BACK:
            self.get_logger().info(f"the map's topics have publishers again after {away_s:.1f} s")
        elif change is Away.GIVEN_UP:
            self.stop.exit_code = EXIT_DRIVERS_GONE
            self._finish()
            self.get_logger().error(
                f"no publisher of the map's topics for more than {self.topic_wait_s:g} s: the "
                f"run ends after {self._data_s():.3f} s of data"
            )

    def _data_s(self) -> float:
        return self.out.published * self.out.block_s

    def _publish(self, blocks: list) -> None:
        for b in blocks:
            if self._done:
                return
            if self.out.send(b, self.stream.origin_ns or 0):
                self._finish(final=False)

    def _finish(self, final: bool = True) -> None:
        """The run's data is in: what is still open handed on, what is lost named."""
        if self._done:
            return
        if final:
            self._publish(self.stream.finish())
        self._done = True
        self._log_losses(final=True)
        self._diagnose()

    def _log_losses(self, final: bool = False) -> None:
        """A line for each new gap, and at the end one for each topic that was not whole
        (late and repeated messages, counted in the diagnostics too)."""
        for loss in self.stream.losses:
            fresh = loss.lost_samples > self._reported.get(loss.topic, 0)
            if fresh or (final and not loss.describe().endswith("complete")):
                self._reported[loss.topic] = loss.lost_samples
                gaps = ", ".join(
                    f"{self._s(a):.3f}-{self._s(b):.3f} s" for a, b in loss.gaps_ns[-3:]
                )
                self.get_logger().warning(loss.describe() + (f" (at {gaps})" if gaps else ""))

    def _s(self, t_ns: int) -> float:
        """A time of the stream [s from its first sample]."""
        return (t_ns - (self.stream.origin_ns or 0)) / _NS

    def _diagnose(self) -> None:
        data_s = self._data_s()
        wall = time.monotonic() - self._start if self._start else 0.0
        lost = sum(x.lost_samples for x in self.stream.losses)
        values = {
            "blocks_published": str(self.out.published),
            "last_sequence": str(self.out.last_sequence),
            DONE: "true" if self._done else "false",
            "simulated_s": f"{data_s:.3f}",
            "real_time_factor": f"{data_s / wall:.3f}" if wall > 0 else "0",
            "stream_start_ns": str(self.stream.origin_ns or 0),
            "lost_samples": str(lost),
        }
        for loss in self.stream.losses:
            values[f"{loss.topic} messages"] = str(loss.messages)
            values[f"{loss.topic} lost"] = str(loss.lost_messages)
            values[f"{loss.topic} late"] = str(loss.late)
            values[f"{loss.topic} duplicate"] = str(loss.duplicate)
            values[f"{loss.topic} out_of_order"] = str(loss.out_of_order)
        # Away while the run goes on; a run ended by its duration says its losses.
        away = self._drivers.given_up or (self._drivers.since_s is not None and not self._done)
        if not self._subs:
            message = "waiting for the rig's topics"
        elif self._drivers.given_up:
            message = "the rig's drivers left the graph: the run ended short"
        elif away:
            message = "the rig's drivers left the graph: waiting for them"
        elif lost:
            message = "; ".join(x.describe() for x in self.stream.losses)
        else:
            message = "streaming"
        publish_status(
            self,
            self.out.diag,
            level=ERROR if away else WARN if lost else OK,
            name=self.get_fully_qualified_name(),
            message=message,
            hardware_id=self.cfg.name,
            values=values,
        )


def _finish(node: RosSource) -> None:
    node._finish()


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, RosSource, argv, finish=_finish)


if __name__ == "__main__":
    exit_process(main())
