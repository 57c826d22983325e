"""The ``bag_recorder`` node: topics, as serialized bytes, straight into a bag.

Raw subscriptions hand over the CDR bytes as they came off the wire; they go through
:class:`planetary_ros.bag.BagWriter` unchanged, with each topic's offered QoS and type hash
(the bag layout of docs/bags.md). Topics are found on the graph every half second, so
publishers that start late are recorded too. The chunk in progress is flushed every
``flush_period_s``: a recorder killed outright (SIGKILL) leaves a bag that reads back up to
its last flushed chunk. SIGINT and SIGTERM close the bag (index, metadata.yaml).

Every numbered topic (signal and encoder blocks) is checked as it arrives: a jump in its
sequence is logged at once as the blocks missing, counted in the recorder's diagnostics, and
written into the bag when it closes (:mod:`planetary_ros.bag.lost`), so ``info`` and ``up``
report it. A loss at the tail has no later block to reveal it: the recorder holds what it
got against the source's own count (``last_sequence`` in its diagnostics), logs a numbered
topic silent for ``TAIL_STALL_S`` while the source reports newer blocks, and at close
counts what never came as a gap. What the recorder can ride out is the publishers'
history: the simulator keeps ``history_s`` of blocks for a reader that has not
acknowledged them (docs/interfaces.md).

Parameters: :data:`PARAMETERS` (``ros2 param describe`` shows each; docs/interfaces.md).
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Callable
from dataclasses import replace

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node

from planetary_ros.bag.errors import BagError
from planetary_ros.bag.lost import LOST_RECORD, SequenceTracker, lost_record
from planetary_ros.bag.metadata import SOURCE_RECORD
from planetary_ros.bag.writer import BagWriter
from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.msgs import qos as msgqos
from planetary_ros.msgs.blocks import SEQUENCED, header_sequence
from planetary_ros.msgs.topics import DIAGNOSTICS, ENCODERS, RECORDED, RIG_INFO, SIGNALS
from planetary_ros.nodes.diagnostics import ERROR, OK, QuietStatus, publish_status
from planetary_ros.nodes.errors import ParameterError
from planetary_ros.nodes.graph_types import (
    READER_DEPTH,
    message_class,
    new_publishers,
    offered_profile,
    subscription_profile,
)
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, exit_process, run_node
from planetary_ros.nodes.qos import RELIABLE, to_rclpy

NAME = "bag_recorder"
STATUS = "/bag_recorder"
#: A numbered topic silent this long while its publisher reports newer blocks has stopped
#: delivering [s].
TAIL_STALL_S = 3.0
PARAMETERS = (
    Param("out", "", "the bag directory to create (required; must not exist)"),
    Param("topics", [t.name for t in RECORDED], "topics to record"),
    Param("config", "", "gear set to store in the bag (the rig info carries it too)"),
    Param("flush_period_s", 1.0, "finish the chunk in progress this often [s]", above=0.0),
    Param("split_size_mb", 0.0, "new storage file at this size [MB] (0: never)", 0.0),
    Param("split_duration_s", 0.0, "new storage file after this long [s] (0: never)", 0.0),
    Param(
        "source",
        "",
        "where the data come from, a JSON object of strings written as the bag's "
        "planetary_rig_source record ('': the simulator)",
    ),
)

#: The rig's own topics: types and offered QoS known in advance, so they are subscribed
#: before their publishers exist and the first block is recorded too.
KNOWN = {
    RIG_INFO.name: (RIG_INFO.msgtype, msgqos.LATCHED),
    SIGNALS.name: (SIGNALS.msgtype, msgqos.BLOCKS),
    ENCODERS.name: (ENCODERS.msgtype, msgqos.BLOCKS),
}


class BagRecorder(Node):
    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        out, config = p["out"], p["config"]
        self.wanted = list(p["topics"])
        split_mb, split_s = p["split_size_mb"], p["split_duration_s"]
        if not out:
            raise ParameterError.of("parameter out", "the bag directory to create is required")
        cfg = load_config(config) if config else None
        self.bag = BagWriter(
            out,
            config_yaml=cfg.to_yaml() if cfg else None,
            config_name=cfg.name if cfg else "",
            split_size_bytes=round(split_mb * 1e6),
            split_duration_ns=round(split_s * 1e9),
        )
        if p["source"]:
            try:
                record = json.loads(p["source"])
                self.bag.add_metadata(SOURCE_RECORD, record)
            except (ValueError, AttributeError, BagError) as exc:
                raise ParameterError.at(
                    "parameter source", p["source"], f"a JSON object of strings ({exc})"
                ) from exc
        self.received: dict[str, int] = {}
        self.failed = ""
        self.trackers: dict[str, SequenceTracker] = {}
        self._topic_subs: dict[str, object] = {}
        self._diag = self.create_publisher(DiagnosticArray, DIAGNOSTICS.name, RELIABLE)
        # The source's own count of what it published: a loss at the tail shows no later
        # block to reveal it, so the recorder holds what it got against what was sent.
        self.published_last: int | None = None
        self._heard: dict[str, float] = {}
        self._started = time.monotonic()
        self._stalled: set[str] = set()
        self._published: set[str] = set()  # numbered topics seen with a publisher
        self.create_subscription(DiagnosticArray, DIAGNOSTICS.name, self._on_diag, RELIABLE)
        self.create_timer(1.0, self._diagnose)
        self._quiet = QuietStatus(self, self._diagnose)
        self.create_timer(1.0, self._check_tail)
        for topic, (msgtype, profile) in KNOWN.items():
            if topic in self.wanted:
                qos = to_rclpy(replace(profile, depth=READER_DEPTH))
                self._subscribe(topic, msgtype, [profile], qos)
        self.create_timer(0.5, self._discover)
        self.create_timer(p["flush_period_s"], lambda: self._store(self.bag.flush))
        self._discover()
        self.get_logger().info(f"recording {', '.join(self.wanted)} to {out}")

    def _discover(self) -> None:
        for topic, msgtype, infos in new_publishers(self, self.wanted, self._topic_subs):
            self._subscribe(
                topic,
                msgtype,
                [offered_profile(i.qos_profile) for i in infos],
                subscription_profile([i.qos_profile for i in infos]),
            )

    def _subscribe(self, topic: str, msgtype: str, offered: list, qos: object) -> None:
        try:
            cls = message_class(msgtype)
            self.bag.add_topic(topic, msgtype, offered)
        except InputError as exc:
            self.get_logger().warning(f"not recording {topic}: {exc}")
            self._topic_subs[topic] = None
            return
        self.received[topic] = 0
        if msgtype in SEQUENCED:
            self.trackers[topic] = SequenceTracker(topic)
        self._topic_subs[topic] = self.create_subscription(
            cls,
            topic,
            lambda raw, topic=topic: self._write(topic, raw),
            qos,
            raw=True,
            event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=lambda info, topic=topic: self.get_logger().warning(
                    f"{topic}: a publisher's QoS does not match this recorder's "
                    f"(policy {info.last_policy_kind}): its messages are not recorded"
                )
            ),
        )

    def _store(self, action: Callable[[], None]) -> bool:
        """Run one call on the bag; a storage that refuses data (a full disk) stops the
        recorder with status 1, leaving what reads back. Whether it went through."""
        if self.failed:
            return False
        try:
            action()
        except BagError as exc:
            self.failed = str(exc)
            self.get_logger().error(self.failed)
            self.stop.exit_code = 1
            self.stop()
            return False
        return True

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            for kv in status.values:
                if kv.key == "last_sequence":  # the newest report: a source started again
                    with contextlib.suppress(ValueError):  # counts from 0 again
                        self.published_last = int(kv.value)

    def _check_tail(self) -> None:
        """A numbered topic that has stopped delivering while its publisher reports newer
        blocks: logged once, within ``TAIL_STALL_S`` (the range is settled at close)."""
        for topic in self.trackers:
            if topic not in self._published and self.count_publishers(topic):
                self._published.add(topic)
        if self.published_last is None:
            return
        now = time.monotonic()
        for topic, tracker in self.trackers.items():
            if not self._held_to_source(topic):
                continue
            last = -1 if tracker.last is None else tracker.last
            quiet = now - self._heard.get(topic, self._started)
            if self.published_last > last and quiet > TAIL_STALL_S:
                if topic not in self._stalled:
                    self._stalled.add(topic)
                    self.get_logger().error(
                        f"{topic}: nothing received for {quiet:.1f} s while its publisher "
                        f"reports blocks up to {self.published_last}: blocks from {last + 1} "
                        "missing"
                    )
            else:
                self._stalled.discard(topic)

    def _held_to_source(self, topic: str) -> bool:
        """Whether a numbered topic is held against the source's count: one seen with a
        publisher, or with a message (the encoders of a source without a tacho are
        subscribed to all the same)."""
        return topic in self._published or self.trackers[topic].loss.received > 0

    def _write(self, topic: str, raw: bytes) -> None:
        if not self._store(lambda: self.bag.write(topic, raw, time.time_ns())):
            return
        self.received[topic] += 1
        if topic != DIAGNOSTICS.name:  # every node's status, once a second: not the stream
            self._quiet.heard()
        now = time.monotonic()
        quiet = now - self._heard.get(topic, now)
        self._heard[topic] = now
        if quiet > TAIL_STALL_S and topic in self.trackers:
            # After a cut link or a stalled source: how long the stream took to come back.
            self.get_logger().warning(f"{topic}: receiving again after {quiet:.1f} s of silence")
        tracker = self.trackers.get(topic)
        if tracker is None:
            return
        before, restarts = tracker.last, tracker.loss.restarts
        try:
            gap = tracker.add(header_sequence(raw))
        except Exception as exc:  # a foreign publisher's malformed block: recorded as sent
            self.get_logger().warning(f"{topic}: no sequence in a block ({exc})")
            return
        if tracker.loss.restarts > restarts:
            self.get_logger().warning(
                f"{topic}: a new stream (block {tracker.last} after {before}): its source "
                "started again; recording it on"
            )
        if gap is not None:
            first, last = gap
            self.get_logger().error(
                f"{topic}: blocks {first}-{last} ({last - first + 1}) lost before the "
                f"recorder got them; {tracker.loss.lost} lost so far"
            )
            # Into the bag now, not only at close: a recorder killed later still says it.
            record = lost_record([t.loss for t in self.trackers.values()])
            self._store(lambda: self.bag.add_metadata(LOST_RECORD, record))

    def _diagnose(self) -> None:
        lost = {t: tr.loss.lost for t, tr in self.trackers.items()}
        values = {f"received {t}": str(n) for t, n in self.received.items()}
        values |= {f"lost {t}": str(n) for t, n in lost.items()}
        last = {t: -1 if tr.last is None else tr.last for t, tr in self.trackers.items()}
        values |= {f"last {t}": str(n) for t, n in last.items()}
        values["stalled"] = ", ".join(sorted(self._stalled))
        total = sum(lost.values())
        publish_status(
            self,
            self._diag,
            level=ERROR if total else OK,
            name=STATUS,
            message=f"{total} blocks lost" if total else "recording",
            hardware_id=str(self.bag.path),
            values=values,
        )

    def close(self) -> None:
        if self.published_last is not None:
            for topic, tracker in self.trackers.items():
                if not self._held_to_source(topic):
                    continue
                gap = tracker.tail(self.published_last)
                if gap is not None:
                    self.get_logger().error(
                        f"{topic}: blocks {gap[0]}-{gap[1]} never came, though their "
                        "publisher reported them sent"
                    )
        losses = [tr.loss for tr in self.trackers.values()]
        try:
            if not self.failed:
                self.bag.add_metadata(LOST_RECORD, lost_record(losses))
                summary = {loss.topic: loss.lost for loss in losses}
                self.bag.set_custom_data("lost_messages", json.dumps(summary))
            self.bag.close()
        except BagError as exc:
            self.get_logger().error(f"the bag is left unfinished: {exc}")
            self.stop.exit_code = 1
        counts = ", ".join(f"{t} {n}" for t, n in self.received.items())
        if self.failed:
            self.get_logger().error(f"stopped, {self.bag.path} left unfinished: {counts}")
        else:
            self.get_logger().info(f"closed {self.bag.path}: {counts}")
        for loss in losses:
            if loss.lost:
                self.get_logger().error(f"lost: {loss.describe()}")


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, BagRecorder, argv, finish=lambda node: node.close())


if __name__ == "__main__":
    exit_process(main())
