"""The foundation's end-to-end run: signal blocks over DDS into a bag, verified on read-back.

Until the rig simulator, analyser and recorder nodes exist, this is what ``make run`` runs:
a source node publishes ``SignalBlock`` messages paced to the wall clock (synthetic tones,
labelled as such: no gear physics yet), a recording node takes them from a raw
subscription as serialized bytes and writes them through :mod:`planetary_ros.bag`, and the
bag is then read back and checked block by block. It exercises every piece the later nodes
stand on: the generated interfaces, Fast DDS on localhost, raw publish and subscribe, QoS
records and the bag layout.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from planetary_ros.bag import BagReader, BagWriter, SignalBlockData
from planetary_ros.bag import qos as bagqos
from planetary_ros.bag.blocks import SIGNAL_BLOCK
from planetary_ros.errors import InputError
from planetary_ros.nodes.qos import RECORDER

TOPIC = "/rig/signals"


@dataclass
class LoopbackConfig:
    """What the loopback run does.

    Attributes:
        duration_s: wall-clock time to stream [s].
        sample_rate_hz: per-channel sample rate [Hz].
        block_s: block duration [s].
        channels: number of channels.
        tones_hz: synthetic tone frequencies [Hz], one channel each (cycled).
    """

    duration_s: float = 20.0
    sample_rate_hz: float = 25600.0
    block_s: float = 0.1
    channels: int = 8
    tones_hz: tuple[float, ...] = (667.0, 604.0, 1334.0, 1208.0, 2001.0, 1812.0, 2668.0, 2416.0)

    def __post_init__(self) -> None:
        if not self.duration_s > 0:
            raise InputError(f"loopback duration {self.duration_s} s: must be > 0")
        if not self.sample_rate_hz > 0:
            raise InputError(f"loopback sample rate {self.sample_rate_hz} Hz: must be > 0")
        if not 0.001 <= self.block_s <= 1.0:
            raise InputError(f"loopback block duration {self.block_s} s: must be in [0.001, 1]")
        if self.channels < 1:
            raise InputError(f"loopback channels {self.channels}: must be >= 1")

    @property
    def samples_per_block(self) -> int:
        return max(1, round(self.sample_rate_hz * self.block_s))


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

    @property
    def ok(self) -> bool:
        return self.recorded == self.published and not self.missing and not self.mismatched


def synthetic_block(cfg: LoopbackConfig, seq: int, t0_ns: int) -> SignalBlockData:
    """Block ``seq``: unit tones, phase-continuous across blocks."""
    n = cfg.samples_per_block
    t = (seq * n + np.arange(n)) / cfg.sample_rate_hz
    tones = np.array([cfg.tones_hz[c % len(cfg.tones_hz)] for c in range(cfg.channels)])
    data = np.sin(2 * np.pi * tones[:, None] * t[None, :]).astype(np.float32)
    return SignalBlockData(
        stamp_ns=t0_ns + round(seq * n * 1e9 / cfg.sample_rate_hz),
        sequence=seq,
        sample_rate_hz=cfg.sample_rate_hz,
        channel_names=[f"synthetic_tone_{c}" for c in range(cfg.channels)],
        units=["m/s^2"] * cfg.channels,
        quantities=["acceleration"] * cfg.channels,
        data=data,
    )


class SyntheticSource(Node):
    """Publishes synthetic blocks paced to the wall clock; never skips a sequence number."""

    def __init__(self, cfg: LoopbackConfig, context: rclpy.Context) -> None:
        super().__init__("synthetic_source", context=context)
        self.cfg = cfg
        self.published = 0
        self.t0_ns = time.time_ns()
        self._start = time.monotonic()
        self._pub = self.create_publisher(self._msg_class(), TOPIC, RECORDER)
        self.create_timer(cfg.block_s / 2, self._tick)

    @staticmethod
    def _msg_class() -> type:
        from planetary_rig_msgs.msg import SignalBlock

        return SignalBlock

    def _tick(self) -> None:
        due = min(
            int((time.monotonic() - self._start) / self.cfg.block_s),
            int(self.cfg.duration_s / self.cfg.block_s),
        )
        while self.published < due:  # catch up after a stall rather than drop
            self._pub.publish(synthetic_block(self.cfg, self.published, self.t0_ns).to_cdr())
            self.published += 1

    @property
    def done(self) -> bool:
        return self.published >= int(self.cfg.duration_s / self.cfg.block_s)


class RawRecorder(Node):
    """Writes every block it receives, as serialized bytes, into a bag."""

    def __init__(self, bag: BagWriter, context: rclpy.Context) -> None:
        super().__init__("loopback_recorder", context=context)
        self.bag = bag
        self.received = 0
        bag.add_topic(TOPIC, SIGNAL_BLOCK, bagqos.RECORDER)
        from planetary_rig_msgs.msg import SignalBlock

        self.create_subscription(SignalBlock, TOPIC, self._on_block, RECORDER, raw=True)
        self.create_timer(1.0, bag.flush)

    def _on_block(self, raw: bytes) -> None:
        self.bag.write(TOPIC, raw, time.time_ns())
        self.received += 1


def run_loopback(cfg: LoopbackConfig, bag_path: Path) -> LoopbackResult:
    """Stream, record and verify. The bag is closed even when the run is interrupted.

    Raises:
        InputError: the bag path exists (see :class:`BagWriter`).
    """
    start = time.monotonic()
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    bag = BagWriter(bag_path, config_name="loopback")
    try:
        recorder = RawRecorder(bag, context)
        source = SyntheticSource(cfg, context)
        executor.add_node(recorder)
        executor.add_node(source)
        while not source.done:
            executor.spin_once(timeout_sec=0.05)
        deadline = time.monotonic() + 5.0
        while recorder.received < source.published and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        published = source.published
    finally:
        bag.close()
        executor.shutdown()
        rclpy.try_shutdown(context=context)
    return verify(cfg, bag_path, published, source.t0_ns, time.monotonic() - start)


def verify(
    cfg: LoopbackConfig, bag_path: Path, published: int, t0_ns: int, wall_s: float
) -> LoopbackResult:
    """Read the bag back and compare every block with what was sent."""
    reader = BagReader(bag_path)
    seen: set[int] = set()
    mismatched: list[int] = []
    for raw in reader.messages([TOPIC]):
        block = SignalBlockData.from_message(reader.decode(raw))
        seen.add(block.sequence)
        want = synthetic_block(cfg, block.sequence, t0_ns)
        if not np.array_equal(block.data, want.data) or block.stamp_ns != want.stamp_ns:
            mismatched.append(block.sequence)
    return LoopbackResult(
        bag=bag_path,
        published=published,
        recorded=reader.topics[TOPIC].message_count if TOPIC in reader.topics else 0,
        missing=sorted(set(range(published)) - seen),
        mismatched=mismatched,
        wall_s=wall_s,
        bag_bytes=sum(p.stat().st_size for p in bag_path.iterdir()),
    )
