"""Signal blocks from a DAQ device's sample stream: the channels aligned on the device's own
clock (each sample placed by its domain tick, never by when it arrived), one sequence from
the first sample every channel has, and what the device did not deliver (a disconnect, a
dropped packet) counted and named as the time range it spans.

The device's reader (:mod:`planetary_ros.runs.daq_device`) turns ticks into sample
indices; this module owns what happens after: blocks, holes, repeats. It knows nothing of
openDAQ and nothing of ROS.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.runs.gaps import add_gap, index_runs

_NS = 1_000_000_000
#: Blocks a channel may lag the most advanced one before what it left open is given up: a
#: device's channels come in the same packets, read one after the other.
HOLD_BLOCKS = 8


@dataclass
class DeviceLosses:
    """What the device's stream lacked or carried twice.

    Attributes:
        source: the device (its connection string).
        packets: pieces placed (a channel's samples of one read, split where its ticks
            jump).
        lost_samples: sample instants given up, any channel missing there.
        late: samples for blocks already handed on or given up.
        duplicate: samples at instants a channel had already delivered.
        gaps_ns: the time ranges not delivered, (first, last sample) [ns since the epoch].
    """

    source: str
    packets: int = 0
    lost_samples: int = 0
    late: int = 0
    duplicate: int = 0
    gaps_ns: list[tuple[int, int]] = field(default_factory=list)

    def describe(self, rate_hz: float) -> str:
        """``daq.nd://host: 51282 samples (2.000 s) lost in 1 gap, 12 duplicate``."""
        parts = []
        if self.lost_samples:
            n = len(self.gaps_ns)
            parts.append(
                f"{self.lost_samples} samples ({self.lost_samples / rate_hz:.3f} s) lost in "
                f"{n} gap{'s' if n != 1 else ''}"
            )
        for name in ("late", "duplicate"):
            if getattr(self, name):
                parts.append(f"{getattr(self, name)} {name}")
        return f"{self.source}: " + (", ".join(parts) if parts else "complete")


@dataclass
class _Block:
    data: np.ndarray  # channels x samples, SI
    filled: np.ndarray  # channels x samples, bool


class DeviceStream:
    """Blocks of ``block`` samples of every channel, from samples placed by index (counted
    from the reader's first sample, at ``zero_ns``).

    Args:
        source: the device, for the loss record.
        rate_hz: the device's sample rate (its domain's) [Hz].
        tick_ns: nanoseconds of one sample index (``1e9 / rate_hz``, exact from the
            domain's tick resolution and step).
        names, units, quantities: the rig channels, in the order ``add`` numbers them.
        block: samples a block.
    """

    def __init__(
        self,
        source: str,
        rate_hz: float,
        tick_ns: float,
        names: list[str],
        units: list[str],
        quantities: list[str],
        block: int,
    ) -> None:
        self.rate_hz = rate_hz
        self.tick_ns = tick_ns
        self.channel_names, self.units, self.quantities = names, units, quantities
        self.block = block
        self.losses = DeviceLosses(source)
        self._first: list[int | None] = [None] * len(names)
        self._newest: list[int] = [-1] * len(names)
        #: The time of sample index 0 [ns since the epoch] (the reader's first sample).
        self.zero_ns = 0
        self.origin: int | None = None  # sample index of block 0's first sample
        self._next = 0  # the block to hand on next
        self._pending: dict[int, _Block] = {}
        self._early: list[tuple[int, int, np.ndarray]] = []  # before every channel came

    @property
    def origin_ns(self) -> int | None:
        """The first sample's time [ns since the epoch]."""
        return None if self.origin is None else self.time_ns(self.origin)

    def time_ns(self, index: int) -> int:
        """The time of sample ``index`` [ns since the epoch]."""
        return self.zero_ns + round(index * self.tick_ns)

    def add_read(self, pieces: list[tuple[int, int, np.ndarray]]) -> list[SignalBlockData]:
        """Place one read of the device, every channel's piece ``(channel, first index,
        values)``, then hand on what it completes: a channel's piece is never taken for
        late because another's of the same read ran ahead of it (a long read after a
        stall or a reconnect)."""
        for channel, first, values in pieces:
            self._add(channel, first, values)
        return self._hand_on(final=False)

    def add(self, channel: int, first_index: int, values: np.ndarray) -> list[SignalBlockData]:
        """Place samples of one channel, consecutive from index ``first_index``;
        return the blocks this completes or gives up on, in order."""
        self._add(channel, first_index, values)
        return self._hand_on(final=False)

    @property
    def waiting_for(self) -> list[str]:
        """The channels that have sent nothing yet (the stream starts once all have)."""
        return [n for n, f in zip(self.channel_names, self._first, strict=True) if f is None]

    def _add(self, channel: int, first_index: int, values: np.ndarray) -> None:
        n = len(values)
        if n == 0:
            return
        self.losses.packets += 1
        if self._first[channel] is None:
            self._first[channel] = first_index
        self._newest[channel] = max(self._newest[channel], first_index + n - 1)
        if self.origin is None:
            self._early.append((channel, first_index, values))
            if any(f is None for f in self._first):
                return  # the stream starts where every channel has
            self.origin = max(f for f in self._first if f is not None)
            early, self._early = self._early, []
            for args in early:
                self._place(*args, early=True)
        else:
            self._place(channel, first_index, values)

    def _place(
        self, channel: int, first_index: int, values: np.ndarray, early: bool = False
    ) -> None:
        start = first_index - (self.origin or 0)
        values = np.asarray(values, dtype=np.float64)
        if start < 0:  # before the stream's first common sample
            if not early:  # a clock gone back (a device restarted): late, not placed
                self.losses.late += min(len(values), -start)
            values, start = values[-start:], 0
        handed_on = self._next * self.block
        if len(values) and start < handed_on:  # for blocks already handed on or given up
            late = min(len(values), handed_on - start)
            self.losses.late += late
            values, start = values[late:], start + late
        end = start + len(values)
        if end <= start:
            return
        for k in range(start // self.block, (end - 1) // self.block + 1):
            blk = self._pending.get(k)
            if blk is None:
                shape = (len(self.channel_names), self.block)
                blk = self._pending[k] = _Block(np.zeros(shape), np.zeros(shape, dtype=bool))
            a, b = max(start, k * self.block), min(end, (k + 1) * self.block)
            at = slice(a - k * self.block, b - k * self.block)
            self.losses.duplicate += int(np.count_nonzero(blk.filled[channel, at]))
            blk.data[channel, at] = values[a - start : b - start]
            blk.filled[channel, at] = True

    def finish(self) -> list[SignalBlockData]:
        """The last blocks: complete ones handed on, what is left open given up."""
        return self._hand_on(final=True)

    def _hand_on(self, final: bool) -> list[SignalBlockData]:
        out: list[SignalBlockData] = []
        if self.origin is None:
            return out
        newest = max(self._newest) - self.origin
        # At the end, the block still filling is where the run stopped, not a loss.
        last = max(self._pending, default=-1)
        while True:
            blk = self._pending.get(self._next)
            if blk is not None and blk.filled.all():
                out.append(self._block(self._next, blk))
            elif (final and self._next < last) or (
                newest >= (self._next + 1 + HOLD_BLOCKS) * self.block
            ):
                later = [k for k in self._pending if k > self._next]
                if blk is None and not later:
                    break
                if blk is None:  # a hole of whole blocks: given up at once
                    upto = min(later)
                    self._give_up(self._next, upto - self._next)
                    self._next = upto
                    continue
                self._give_up_block(self._next, blk)
            else:
                break
            self._pending.pop(self._next, None)
            self._next += 1
        if final:
            self._pending.clear()
        return out

    def _block(self, k: int, blk: _Block) -> SignalBlockData:
        return SignalBlockData(
            stamp_ns=self.time_ns(self.origin + k * self.block),
            sequence=k,
            sample_rate_hz=self.rate_hz,
            channel_names=list(self.channel_names),
            units=list(self.units),
            quantities=list(self.quantities),
            data=blk.data,
        )

    def _give_up(self, k: int, blocks: int) -> None:
        """Blocks ``k`` .. ``k + blocks - 1``, of which nothing came."""
        start = (self.origin or 0) + k * self.block
        self._gap(start, start + blocks * self.block - 1)

    def _give_up_block(self, k: int, blk: _Block) -> None:
        """What block ``k`` lacks: each run of instants some channel did not deliver."""
        missing = np.flatnonzero(~blk.filled.all(axis=0))
        if missing.size == 0:
            return
        start = (self.origin or 0) + k * self.block
        for a, b in index_runs(missing):
            self._gap(start + a, start + b)

    def _gap(self, first: int, last: int) -> None:
        """Samples ``first`` .. ``last`` lost: one range with the one
        before if they touch."""
        self.losses.lost_samples += last - first + 1
        add_gap(self.losses.gaps_ns, self.time_ns(first), self.time_ns(last), self.tick_ns)
