"""Foreign topics, live, into signal blocks on the DAQ's clock: what a ROS source publishes
in the simulator's place when the analysis watches a real rig.

The import map's ``topics`` section (:mod:`.foreign_topics`, docs/import.md) says which
topic and field is which channel. Live, messages arrive one at a time, the topics
interleaved in any order, and a network may drop, delay or reorder them. So every message
is placed on the DAQ's sample grid by its stamp (sample index = (stamp - origin) x rate,
rounded; the origin is the latest of the topics' first stamps, as an import starts its
topics together) rather than by its arrival, and a block of
``block_samples`` samples of every channel is handed on, with the next sequence number,
once every topic has filled it.

Nothing missing is papered over. A block that a topic has left holes in, once that topic
has delivered ``max_pending`` blocks further on (or has gone silent, :meth:`TopicStream.stall`,
while another delivered on), is given up: its sequence number is skipped
(the analyser and the recorder see a gap, as in the simulator's stream), and what was
missing is counted and named per topic (samples, messages, time ranges). A message for a
block already handed on or given up is late; one whose samples are already held is a
duplicate; one older than its topic's newest is out of order (kept where its block is
still open). A message without a header stamp (``std_msgs`` MultiArrays have none) is
placed right after its topic's previous one, unless it and the next were both sent over
half a message later, where the messages between it and the previous one are lost; so it
is held until the next one comes (:meth:`TopicStream.release` when none does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.foreign_topics import (
    TopicMap,
    block_rows,
    field_value,
    has_stamp,
    stamp_ns_of,
)
from planetary_ros.runs.gaps import add_gap, index_runs

_NS = 1_000_000_000
#: Blocks a topic may deliver past a hole of its own before the hole is taken as lost
#: (messages reordered on the way arrive within this).
MAX_PENDING_BLOCKS = 8
#: Weight of each message in the running mean of a topic's stamp offset [-].
OFFSET_WEIGHT = 0.01
#: Blocks one topic may lead another that is still delivering, before what the slower one
#: has not delivered is given up (memory: this many blocks are held open).
MAX_LAG_BLOCKS = 600
#: Stamps further than this from the sending clock are on another clock [s] (where the
#: stream mixes stamped and header-less topics).
REBASE_S = 1.0
#: How long such a topic is watched before the stream starts, its least gap taken [s].
REBASE_HOLD_S = 0.5


@dataclass
class TopicLosses:
    """What one topic's stream lacked or carried twice.

    Attributes:
        topic: its name.
        messages: messages taken.
        lost_samples: samples of blocks given up that it did not deliver.
        lost_messages: those in messages (its samples a message; per-sample topics: one).
        late: messages for blocks already handed on or given up.
        duplicate: messages whose samples were already held.
        out_of_order: messages older than the topic's newest, still in time.
        bad_stamps: messages stamped further ahead of the topic than the stream holds.
        gaps_ns: the time ranges it did not deliver, (first, last sample) [ns].
    """

    topic: str
    messages: int = 0
    lost_samples: int = 0
    lost_messages: int = 0
    late: int = 0
    duplicate: int = 0
    out_of_order: int = 0
    bad_stamps: int = 0
    gaps_ns: list[tuple[int, int]] = field(default_factory=list)

    def describe(self) -> str:
        """``/daq/block: 1 message (50 samples) lost at 1.200-1.249 s, 2 late``."""
        parts = []
        if self.lost_samples:
            parts.append(
                f"{self.lost_messages} message(s) ({self.lost_samples} samples) lost"
                + (f" in {len(self.gaps_ns)} gap(s)" if len(self.gaps_ns) > 1 else "")
            )
        for name in ("late", "duplicate", "out_of_order", "bad_stamps"):
            n = getattr(self, name)
            if n:
                parts.append(f"{n} {name.replace('_', ' ')}")
        return f"{self.topic}: " + (", ".join(parts) if parts else "complete")


@dataclass
class _Block:
    data: np.ndarray  # channels x samples
    filled: list[np.ndarray]  # per topic: which samples it delivered


def check_fields(map_path: str, i: int, t: TopicMap, cls: type, type_name: str) -> None:
    """Refuse, before a message comes, a map whose fields the topic's type does not have:
    its field paths (a message of one value a sample), or its array field (blocks).

    Raises:
        RunError: naming the map key, the path and the type.
    """
    blank = cls()
    paths = [t.array_field] if t.blocks else [c.field for c in t.channels]
    for j, path in enumerate(paths):
        try:
            value = field_value(blank, path)
            if not t.blocks:
                float(value)  # one number a sample
        except (AttributeError, TypeError, ValueError):
            key = f"topics[{i}].array_field" if t.blocks else f"topics[{i}].fields[{j}].field"
            raise RunError.at(
                f"{map_path}: {key}", path, f"not a numeric field of {type_name}"
            ) from None


def stream_rate(topics: tuple[TopicMap, ...], map_path: str) -> float:
    """The one sample rate of a live stream's topics: every topic must say it (live, a rate
    cannot wait for the stamps of the whole run).

    Raises:
        RunError: a topic without ``sample_rate_hz``, or topics of different rates.
    """
    rates = []
    for i, t in enumerate(topics):
        if t.sample_rate_hz is None:
            raise RunError.of(
                f"{map_path}: topics[{i}].sample_rate_hz", "missing: a live topic needs it"
            )
        rates.append(t.sample_rate_hz)
    if max(rates) - min(rates) > 1e-9 * max(rates):
        listed = ", ".join(f"{r:.6g}" for r in rates)
        raise RunError(f"{map_path}: topics sample at different rates ({listed} Hz)")
    return float(rates[0])


class TopicStream:
    """Messages of the map's topics in, signal blocks on the DAQ's clock out."""

    def __init__(
        self,
        topics: tuple[TopicMap, ...],
        map_path: str,
        block_samples: int,
        max_pending: int = MAX_PENDING_BLOCKS,
    ) -> None:
        self.topics = topics
        self.map_path = map_path
        self.rate_hz = stream_rate(topics, map_path)
        self.block = int(block_samples)
        self.max_pending = max_pending
        rows, start = [], 0
        for t in topics:
            rows.append(range(start, start + len(t.channels)))
            start += len(t.channels)
        self._rows = rows
        chans = [c for t in topics for c in t.channels]
        self.channel_names = [c.name for c in chans]
        self.units = [c.unit for c in chans]
        self.quantities = [c.quantity for c in chans]
        self._scales = [np.array([c.scale for c in t.channels])[:, None] for t in topics]
        self.origin_ns: int | None = None
        self.next_block = 0
        self._pending: dict[int, _Block] = {}
        self._newest = [-1] * len(topics)
        self._per_message = [0] * len(topics)
        self.losses = [TopicLosses(t.topic) for t in topics]
        self.blocks_out = 0
        self._held: list[tuple[int, np.ndarray, int]] = []
        self._last_placed: dict[int, tuple[int, int]] = {}
        # Per header-less topic, its newest message, placed once the next one has come.
        self._unstamped: dict[int, tuple[np.ndarray, int]] = {}
        self._prev_sent: dict[int, int] = {}  # per header-less topic, its last sending [ns]
        self._stalled: set[int] = set()
        self._offset: dict[int, float] = {}
        self._stamp_gap: dict[int, int] = {}
        self._stamp_sent: dict[int, int] = {}  # its first message's receipt [ns]
        self._latest_receipt = 0  # of any topic's message, before the start [ns]
        #: Per stamped topic put onto the header-less topics' clock, what was added [ns].
        self.rebased_ns: dict[int, int] = {}

    def _values(self, i: int, msg: Any) -> np.ndarray:
        """A message's samples of topic ``i``'s channels, (channels, n), scaled."""
        t = self.topics[i]
        if t.blocks:
            rows = block_rows(msg, t, self.map_path)
            wanted = [c.row for c in t.channels]
            if max(wanted) >= rows.shape[0]:
                raise RunError.at(
                    f"{self.map_path}: topics[{i}] row", max(wanted), f"blocks have {rows.shape[0]}"
                )
            return rows[wanted] * self._scales[i]
        try:
            values = [float(field_value(msg, c.field)) for c in t.channels]
        except (AttributeError, TypeError, ValueError) as exc:
            raise RunError(
                f"{self.map_path}: topics[{i}] {t.topic}: {exc} (the map's field paths, each "
                "a number)"
            ) from exc
        return np.array(values)[:, None] * self._scales[i]

    def add(self, i: int, msg: Any, receive_ns: int) -> list[SignalBlockData]:
        """Take one message of topic ``i`` (sent or received at ``receive_ns``: its time
        where it has no header); the blocks it completes (or gives up and completes
        after)."""
        values = self._values(i, msg)
        n = values.shape[1]
        if n == 0:  # an empty block: nothing to place
            return []
        if self.origin_ns is None:
            self._latest_receipt = max(self._latest_receipt, receive_ns)
        if has_stamp(msg):
            stamp = stamp_ns_of(msg, receive_ns)
            if self.origin_ns is None:
                # How far its stamps are from the clock header-less topics are timed by:
                # the least over the messages before the start (the first ones of a
                # player or driver starting up come late).
                gap = receive_ns - round(n * _NS / self.rate_hz) - stamp
                self._stamp_gap[i] = min(self._stamp_gap.get(i, gap), gap)
                self._stamp_sent.setdefault(i, receive_ns)
            return self._enter(i, values, stamp + self.rebased_ns.get(i, 0))
        if i not in self._last_placed:
            # A DAQ sends a block once its last sample is in: its first came n samples
            # before.
            first = receive_ns - round(n * _NS / self.rate_hz)
            self._last_placed[i] = (first, n)  # (its time, the next sample's position)
            self._prev_sent[i] = receive_ns
            return self._enter(i, values, first)
        held = self._unstamped.get(i)
        self._unstamped[i] = (values, receive_ns)
        if held is None:
            return []
        return self._enter(i, held[0], self._placed(i, *held, receive_ns))

    def period_s(self, i: int) -> float:
        """The samples of topic ``i``'s last message, in seconds (0: none yet)."""
        return self._per_message[i] / self.rate_hz

    def release(self, i: int) -> list[SignalBlockData]:
        """Topic ``i`` has gone quiet: the header-less message it holds is placed by its
        own sending alone (:meth:`_placed`)."""
        held = self._unstamped.pop(i, None)
        if held is None:
            return []
        return self._enter(i, held[0], self._placed(i, *held))

    def _enter(self, i: int, values: np.ndarray, stamp: int) -> list[SignalBlockData]:
        if self.origin_ns is None:
            return self._start(i, values, stamp)
        return self._take(i, values, stamp)

    def _placed(
        self, i: int, values: np.ndarray, sent_ns: int, next_sent_ns: int | None = None
    ) -> int:
        """The time of a message without a header stamp (a MultiArray block): right after
        the topic's previous message, as a DAQ's stream runs, unless it and the message
        after it were both sent over half a message later than that, and it came over
        half a message later than its predecessor, where the messages between are lost
        (to the nearest whole message). One late sending alone is a delay: a block held up
        on the way, whose successor comes on time; so is a driver falling behind by a
        little each message (each sent only a little over a message after the last), which
        no loss makes. ``sent_ns`` is the publisher's clock, as its stamps would be: a
        topic of this kind is aligned with stamped topics only to its publisher's
        latency."""
        n = values.shape[1]
        # Sample positions from the topic's first message, in integers: nanoseconds since
        # 1970 in a float are 256 ns apart, which moved every block by a fraction of a
        # sample until one overlapped the last.
        anchor_ns, expected = self._last_placed[i]
        sent = (sent_ns - anchor_ns) * self.rate_hz / _NS - n
        late = sent - expected
        # A lost message leaves a step of two messages' time in the sending; a driver
        # that falls behind bit by bit (its own work between messages, a loaded host)
        # grows late without one.
        step = (sent_ns - self._prev_sent.get(i, sent_ns)) * self.rate_hz / _NS - n
        self._prev_sent[i] = sent_ns
        late = min(late, step)
        if next_sent_ns is not None:
            # The next one, n samples on, if this one sits right after the previous. Sent
            # hard on this one's heels, the two are a burst after a stall, which tells
            # nothing of a loss.
            gap = (next_sent_ns - sent_ns) * self.rate_hz / _NS
            after = (next_sent_ns - anchor_ns) * self.rate_hz / _NS - n - (expected + n)
            late = min(late, after) if gap >= n / 2 else 0.0
        whole = round(late / n) if late > n / 2 else 0
        placed = expected + whole * n
        self._last_placed[i] = (anchor_ns, placed + n)
        return anchor_ns + round(placed * _NS / self.rate_hz)

    def _start(self, i: int, values: np.ndarray, stamp: int) -> list[SignalBlockData]:
        """Hold messages until every topic has sent one; the stream then starts at the
        latest of their first samples (as an import starts its topics together), and what
        a topic sent before it is not part of the run."""
        self._held.append((i, values, stamp))
        first: dict[int, int] = {}
        for j, _, t in self._held:
            first[j] = min(first.get(j, t), t)
        if len(first) < len(self.topics):
            return []
        if len(self._stamp_gap) < len(self.topics):
            # Header-less topics are timed by their sending; stamped ones whose stamps lie
            # seconds from that clock (a bag played again, a DAQ clock not set) go onto it,
            # by the least gap over their first REBASE_HOLD_S, or the two kinds would
            # never meet.
            far = [j for j, gap in self._stamp_gap.items() if abs(gap) > REBASE_S * _NS]
            # Watched by every topic's messages: one that falls silent does not hold it.
            watched = [self._latest_receipt - self._stamp_sent[j] for j in far]
            if any(w < REBASE_HOLD_S * _NS for w in watched):
                return []
            for j in far:
                self.rebased_ns[j] = self._stamp_gap[j]
            held = [(j, v, t + self.rebased_ns.get(j, 0)) for j, v, t in self._held]
            first = {j: t + self.rebased_ns.get(j, 0) for j, t in first.items()}
            self._held = held
        self.origin_ns = max(first.values())
        out = []
        for j, v, t in sorted(self._held, key=lambda m: m[2]):
            out += self._take(j, v, t)
        self._held = []
        return out

    def _take(self, i: int, values: np.ndarray, stamp: int) -> list[SignalBlockData]:
        assert self.origin_ns is not None
        self._stalled.discard(i)
        loss = self.losses[i]
        loss.messages += 1
        n = values.shape[1]
        self._per_message[i] = self._per_message[i] or n
        at = (stamp - self.origin_ns) * self.rate_hz / _NS
        newest = self._newest[i]
        # Stamps sit off the DAQ's grid by the stamping's own offset (a running mean of
        # where they fall against where the messages were placed) and jitter about it.
        offset = self._offset.get(i, at - round(at))
        first = round(at - offset)
        if newest >= 0:
            # A topic's messages come in order: one within half a message (0.75 of a sample
            # for a message a sample) of where the last one ended continues it, whatever
            # jitter its stamps carry. A stamp far beyond anything the stream can hold is
            # the stamp's fault, not the data's: counted, not taken.
            if abs(at - offset - (newest + 1)) < max(0.75, n / 2):
                first = newest + 1
            elif first - newest > MAX_LAG_BLOCKS * self.block:
                loss.bad_stamps += 1
                return self._ready()
        # A plain mean over the first messages, then a running one.
        weight = max(OFFSET_WEIGHT, 1.0 / loss.messages)
        self._offset[i] = offset + weight * (at - first - offset)
        older = first + n - 1 <= newest
        if first < 0:  # before the stream's start
            if first + n <= 0:
                return []
            values, first = values[:, -first:], 0
            n = values.shape[1]
        open_from = self.next_block * self.block
        if first < open_from:
            loss.late += 1
            if first + n <= open_from:
                return self._ready()
            values, first = values[:, open_from - first :], open_from
            n = values.shape[1]
        repeated = False
        at = 0
        while at < n:
            k, j = divmod(first + at, self.block)
            take = min(n - at, self.block - j)
            blk = self._pending.get(k) or self._open(k)
            mask = blk.filled[i][j : j + take]
            repeated |= bool(mask.any())
            fresh = ~mask
            rows = self._rows[i]
            blk.data[rows.start : rows.stop, j : j + take][:, fresh] = values[:, at : at + take][
                :, fresh
            ]
            blk.filled[i][j : j + take] = True
            at += take
        if repeated:
            loss.duplicate += 1
        elif older:
            loss.out_of_order += 1
        self._newest[i] = max(self._newest[i], first + n - 1)
        return self._ready()

    def _open(self, k: int) -> _Block:
        blk = _Block(
            np.full((len(self.channel_names), self.block), np.nan),
            [np.zeros(self.block, dtype=bool) for _ in self.topics],
        )
        self._pending[k] = blk
        return blk

    def stall(self, i: int) -> list[SignalBlockData]:
        """Topic ``i`` has gone silent (its publisher stopped, or its link): what it left
        open is given up as soon as the others have moved on, not when it speaks again.
        Its next message ends the stall."""
        self._stalled.add(i)
        return self.release(i) + self._ready()

    def _moved_on(self, i: int, k: int) -> bool:
        """Topic ``i`` is past block ``k`` by the reordering allowance: what it left open
        there is not coming."""
        return self._newest[i] >= (k + 1 + self.max_pending) * self.block

    def _ready(self) -> list[SignalBlockData]:
        out = []
        while True:
            k = self.next_block
            blk = self._pending.get(k)
            if blk is not None and all(m.all() for m in blk.filled):
                out.append(self._hand_on(k, blk))
            else:
                # A block is given up where every topic that left it open has moved on
                # past it or has stalled while another moved on; a topic that merely lags
                # (its messages queued behind the others') is waited for, up to MAX_LAG.
                holes = [
                    i for i in range(len(self.topics)) if blk is None or not blk.filled[i].all()
                ]
                someone = any(self._moved_on(j, k) for j in range(len(self.topics)))
                given_up = all(self._moved_on(i, k) or i in self._stalled for i in holes)
                lagging = max(self._newest) >= (k + 1 + MAX_LAG_BLOCKS) * self.block
                if not ((someone and given_up) or lagging):
                    return out
                self._give_up(k, blk)
            self._pending.pop(k, None)
            self.next_block += 1

    def finish(self) -> list[SignalBlockData]:
        """The stream has ended: the whole blocks still open handed on, the holes before
        them given up; open blocks after the last whole one are where the stream stopped,
        not losses."""
        out = []
        for i in list(self._unstamped):
            out += self.release(i)
        whole = [k for k, b in self._pending.items() if all(m.all() for m in b.filled)]
        last = max(whole, default=self.next_block - 1)
        while self.next_block <= last:
            blk = self._pending.pop(self.next_block, None)
            if blk is not None and all(m.all() for m in blk.filled):
                out.append(self._hand_on(self.next_block, blk))
            else:
                self._give_up(self.next_block, blk)
            self.next_block += 1
        self._pending.clear()
        return out

    def _hand_on(self, k: int, blk: _Block) -> SignalBlockData:
        self.blocks_out += 1
        return SignalBlockData(
            stamp_ns=self._time_ns(k * self.block),
            sequence=k,
            sample_rate_hz=self.rate_hz,
            channel_names=list(self.channel_names),
            units=list(self.units),
            quantities=list(self.quantities),
            data=blk.data,
        )

    def _give_up(self, k: int, blk: _Block | None) -> None:
        """Count and name what each topic did not deliver of block ``k``."""
        for i, loss in enumerate(self.losses):
            mask = blk.filled[i] if blk is not None else np.zeros(self.block, dtype=bool)
            missing = np.flatnonzero(~mask)
            if missing.size == 0:
                continue
            loss.lost_samples += missing.size
            loss.lost_messages = math.ceil(loss.lost_samples / max(self._per_message[i], 1))
            for a, b in index_runs(missing):
                lo = self._time_ns(k * self.block + a)
                hi = self._time_ns(k * self.block + b)
                add_gap(loss.gaps_ns, lo, hi, _NS / self.rate_hz)

    def _time_ns(self, sample: int) -> int:
        return (self.origin_ns or 0) + round(sample * _NS / self.rate_hz)
