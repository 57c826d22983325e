"""The end-to-end run ``make run`` runs until the full live graph exists.

A rig node streams the simulated rig (:class:`planetary_ros.gears.simulator.Simulator`)
over Fast DDS on localhost, paced to the wall clock: signal blocks and encoder blocks on
``/rig/signals`` and ``/rig/encoders``, rig info latched on ``/rig/rig_info``. A recording
node takes all three from raw subscriptions, as serialized bytes, and writes them through
:mod:`planetary_ros.bag`. The bag is then read back and every block compared with what
was sent. There is no live analysis yet; that is the spectrum analyser's job.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from planetary_ros.bag import BagReader, BagWriter
from planetary_ros.bag import qos as bagqos
from planetary_ros.bag.blocks import ENCODER_BLOCK, SIGNAL_BLOCK
from planetary_ros.bag.msgdefs import installed
from planetary_ros.bag.riginfo import RIG_INFO, rig_info_message
from planetary_ros.bag.sim_bag import ENCODERS, RIGINFO, SIGNALS, encoder_block, signal_block
from planetary_ros.errors import InputError
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.simulator import Simulator
from planetary_ros.nodes.qos import LATCHED, RECORDER


@dataclass
class LoopbackResult:
    """What the run produced and what reading the bag back found."""

    bag: Path
    published: int
    recorded: int
    missing: list[int] = field(default_factory=list)
    mismatched: list[int] = field(default_factory=list)
    wall_s: float = 0.0
    bag_bytes: int = 0
    late_blocks: int = 0

    @property
    def ok(self) -> bool:
        return self.recorded == self.published and not self.missing and not self.mismatched


def _msg_types() -> tuple[type, type, type]:
    from planetary_rig_msgs.msg import EncoderBlock, RigInfo, SignalBlock

    return SignalBlock, EncoderBlock, RigInfo


class RigSource(Node):
    """Publishes the simulated rig paced to the wall clock; never skips a sequence number
    (a late block is sent late and counted)."""

    def __init__(
        self, cfg: GearConfig, duration_s: float, block_s: float, context: rclpy.Context
    ) -> None:
        super().__init__("rig_simulator", context=context)
        signal_t, encoder_t, info_t = _msg_types()
        self.sim = Simulator(cfg)
        self.block_samples = round(block_s * self.sim.sensors.sample_rate_hz)
        self.block_s = self.block_samples / self.sim.sensors.sample_rate_hz
        self.total = round(duration_s / self.block_s)
        self.t0_ns = time.time_ns()
        self.sent_digests: dict[int, str] = {}
        self.published = 0
        self.late = 0
        self._start = time.monotonic()
        self._signals = self.create_publisher(signal_t, SIGNALS, RECORDER)
        self._encoders = self.create_publisher(encoder_t, ENCODERS, RECORDER)
        self._info = self.create_publisher(info_t, RIGINFO, LATCHED)
        store = installed().typestore(RIG_INFO)
        self._info.publish(bytes(store.serialize_cdr(rig_info_message(cfg, self.t0_ns), RIG_INFO)))
        self.create_timer(self.block_s / 4, self._tick)

    def _tick(self) -> None:
        due = min(self.total, int((time.monotonic() - self._start) / self.block_s))
        if due - self.published > 1:
            self.late += 1
        while self.published < due:
            seq = self.published
            block = self.sim.next_block(self.block_samples)
            raw = signal_block(block, seq, self.t0_ns).to_cdr()
            self.sent_digests[seq] = hashlib.sha256(raw).hexdigest()
            self._signals.publish(raw)
            self._encoders.publish(encoder_block(block, seq, self.t0_ns, self.sim).to_cdr())
            self.published += 1

    @property
    def done(self) -> bool:
        return self.published >= self.total


class RawRecorder(Node):
    """Writes every message of the rig's topics, as serialized bytes, into a bag."""

    def __init__(self, bag: BagWriter, context: rclpy.Context) -> None:
        super().__init__("bag_recorder", context=context)
        self.bag = bag
        self.received = {SIGNALS: 0, ENCODERS: 0, RIGINFO: 0}
        signal_t, encoder_t, info_t = _msg_types()
        for topic, msgtype, cls, profile, qos in (
            (SIGNALS, SIGNAL_BLOCK, signal_t, bagqos.RECORDER, RECORDER),
            (ENCODERS, ENCODER_BLOCK, encoder_t, bagqos.RECORDER, RECORDER),
            (RIGINFO, RIG_INFO, info_t, bagqos.LATCHED, LATCHED),
        ):
            bag.add_topic(topic, msgtype, profile)
            self.create_subscription(
                cls, topic, lambda raw, topic=topic: self._on(topic, raw), qos, raw=True
            )
        self.create_timer(1.0, bag.flush)

    def _on(self, topic: str, raw: bytes) -> None:
        self.bag.write(topic, raw, time.time_ns())
        self.received[topic] += 1


def run_loopback(
    cfg: GearConfig, duration_s: float, bag_path: Path, block_s: float = 0.1
) -> LoopbackResult:
    """Stream, record and verify. The bag is closed even when the run is interrupted.

    Raises:
        InputError: a non-positive duration, or an existing bag path.
    """
    if not duration_s > 0:
        raise InputError(f"--duration {duration_s}: must be > 0 s")
    start = time.monotonic()
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    bag = BagWriter(bag_path, config_yaml=cfg.to_yaml(), config_name=cfg.name)
    try:
        recorder = RawRecorder(bag, context)
        source = RigSource(cfg, duration_s, block_s, context)
        executor.add_node(recorder)
        executor.add_node(source)
        while not source.done:
            executor.spin_once(timeout_sec=0.01)
        deadline = time.monotonic() + 5.0
        while (
            recorder.received[SIGNALS] < source.published
            or recorder.received[ENCODERS] < source.published
        ) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        bag.close()
        executor.shutdown()
        rclpy.try_shutdown(context=context)
    return verify(bag_path, source, time.monotonic() - start)


def verify(bag_path: Path, source: RigSource, wall_s: float) -> LoopbackResult:
    """Read the bag back and compare every signal block with what was sent."""
    reader = BagReader(bag_path)
    seen: set[int] = set()
    mismatched = []
    for raw in reader.messages([SIGNALS]):
        seq = int(reader.decode(raw).sequence)
        seen.add(seq)
        if hashlib.sha256(raw.data).hexdigest() != source.sent_digests.get(seq):
            mismatched.append(seq)
    return LoopbackResult(
        bag=bag_path,
        published=source.published,
        recorded=reader.topics[SIGNALS].message_count if SIGNALS in reader.topics else 0,
        missing=sorted(set(range(source.published)) - seen),
        mismatched=mismatched,
        wall_s=wall_s,
        bag_bytes=sum(p.stat().st_size for p in bag_path.iterdir()),
        late_blocks=source.late,
    )
