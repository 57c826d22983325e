"""The streaming analyser: blocks of any size in any rhythm in, a report at every hop out.

Signal samples go into a ring buffer per channel one window long; encoder edges are kept
for the same span of time. Every ``hop_s`` of signal (counted in samples from the start of
the stream, so block sizes do not matter) the analyser runs the offline window analysis,
:func:`planetary_ros.dsp.analysis.analyse_window`, on exactly the samples and edges an
offline analysis of that window would see. Memory is constant: one window of samples and
edges. A sequence gap (a lost block) is counted, the buffers are cleared, and analysis
restarts once a full window has arrived after it; so does a change of channels or rate.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from planetary_ros.dsp.analysis import (
    Encoder,
    RigLines,
    WindowResult,
    analyse_window,
    compare,
    translational_channel,
)
from planetary_ros.dsp.errors import SignalError, WindowError
from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.dsp.verdict import VerdictSettings
from planetary_ros.tuning_class import PredictedLaw

_NS = 1_000_000_000
#: Finished windows kept while the encoders lag (then the oldest are dropped and counted).
MAX_PENDING = 8


@dataclass
class StreamReport:
    """One hop's analysis.

    Attributes:
        window_start_ns, window_end_ns: the analysed span [start, end) of the signals.
        result: the judgement, compared with the law when one was given.
        gaps: sequence gaps seen since the stream began.
    """

    window_start_ns: int
    window_end_ns: int
    result: WindowResult
    gaps: int


class ShaftEdges(Protocol):
    """One encoder block's edges of one shaft, as the analyser reads them (an
    ``EncoderEdges`` message's data has these).

    Attributes:
        shaft: "input" or "output".
        edges_per_revolution: lines times edges per line.
        first_edge_index: cumulative index of the first edge.
        ticks: counter value at each edge.
    """

    @property
    def shaft(self) -> str: ...
    @property
    def edges_per_revolution(self) -> int: ...
    @property
    def first_edge_index(self) -> int: ...
    @property
    def ticks(self) -> np.ndarray: ...


@dataclass(frozen=True)
class PendingWindow:
    """A finished window of samples waiting for the encoders to cover it."""

    start_ns: int
    end_ns: int
    data: np.ndarray
    names: list[str]
    sample_rate_hz: float


#: Tolerance of a window boundary in counter ticks: stamps are whole nanoseconds, so a
#: sample instant (e.g. 39062.5 ns apart at 25.6 kHz) is off by up to 0.5 ns, 0.04 tick at
#: 80 MHz; a tenth of a tick absorbs that.
_TICK_TOLERANCE = 0.1


def _ticks_at(ns: int, epoch_ns: int, clock_hz: float) -> int:
    """The counter window boundary at time ``ns``: edges latched before ``ns`` have ticks
    below it. It is floor(t f_clk), the rule the DAQ's encoder blocks end their windows by
    (an edge on the tick of a boundary that falls mid-tick goes to the next block), with a
    tenth-of-a-tick tolerance for the nanosecond rounding of stamps. Exact integer
    arithmetic for an integer clock (80 or 102.4 MHz are exact in float, their products
    with nanoseconds are not). Rounding up instead would put a window's end past the
    encoder block that covers it, and every report would wait for the next block."""
    if float(clock_hz).is_integer():
        return ((ns - epoch_ns) * int(clock_hz) + int(_TICK_TOLERANCE * _NS)) // _NS
    return int(np.floor((ns - epoch_ns) * clock_hz / _NS + _TICK_TOLERANCE))


@dataclass
class EdgeBuffer:
    """Consecutive edges of one shaft in its counter's time base, held in one contiguous
    array: a window's edges are a slice of it, not a join of its blocks (fresh memory and
    a copy every window).

    Attributes:
        clock_hz, epoch_ns: the counter (time of tick 0).
        per_rev: edges per revolution.
        first_index: cumulative index of the oldest edge held.
        covered_until_ticks: the counter window end of the newest block (exclusive).
    """

    clock_hz: float
    epoch_ns: int
    per_rev: int
    first_index: int | None = None
    covered_until_ticks: int = 0
    _store: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    _lo: int = 0  # held edges are _store[_lo:_hi]
    _hi: int = 0
    _next_index: int | None = None
    _last_tick: int = -1

    @property
    def ticks(self) -> np.ndarray:
        """The held edges' ticks, oldest first (a view: valid until the next extend)."""
        return self._store[self._lo : self._hi]

    def extend(
        self,
        clock_hz: float,
        epoch_ns: int,
        per_rev: int,
        first_index: int,
        ticks: np.ndarray,
        window_end_ticks: int,
    ) -> bool:
        """Append a block's edges; False (and nothing appended) when they do not continue
        the held ones: another counter, a lost block, or ticks going back (a replay)."""
        ticks = np.asarray(ticks)
        same_counter = (clock_hz, epoch_ns, per_rev) == (self.clock_hz, self.epoch_ns, self.per_rev)
        if not same_counter:
            return False
        if ticks.size:
            if self._next_index is not None and int(first_index) != self._next_index:
                return False
            if int(ticks[0]) <= self._last_tick:
                return False
            if self.first_index is None:
                self.first_index = int(first_index)
            self._append(ticks)
            self._next_index = int(first_index) + ticks.size
            self._last_tick = int(ticks[-1])
        if window_end_ticks < self.covered_until_ticks:
            return False
        self.covered_until_ticks = int(window_end_ticks)
        return True

    def _append(self, ticks: np.ndarray) -> None:
        k = ticks.size
        if self._hi + k > self._store.size:
            # Move what is held to the front of a new array (a new one: windows already
            # handed out keep their views), with room for as much again.
            held = self._hi - self._lo
            store = np.empty(max(2 * (held + k), 1 << 16), np.int64)
            store[:held] = self._store[self._lo : self._hi]
            self._store, self._lo, self._hi = store, 0, held
        self._store[self._hi : self._hi + k] = ticks  # uint64 counter values into int64
        self._hi += k

    def covers(self, end_ns: int) -> bool:
        """Whether every edge latched before ``end_ns`` has arrived."""
        return _ticks_at(end_ns, self.epoch_ns, self.clock_hz) <= self.covered_until_ticks

    def trim_before(self, ns: int) -> None:
        """Drop the edges latched before ``ns`` (the newest is always kept)."""
        limit = _ticks_at(ns, self.epoch_ns, self.clock_hz)
        drop = int(np.searchsorted(self.ticks, limit, side="left"))
        drop = min(drop, self._hi - self._lo - 1)
        if drop > 0:
            assert self.first_index is not None
            self._lo += drop
            self.first_index += drop


def add_edges(
    buffers: dict[str, EdgeBuffer],
    clock_hz: float,
    epoch_ns: int,
    edges: ShaftEdges,
    window_end_ticks: int,
) -> bool:
    """Append one block's edges of a shaft to its buffer, starting the buffer anew when
    they do not continue it. Returns True when it was started anew."""
    per_rev = edges.edges_per_revolution
    args = (clock_hz, epoch_ns, per_rev, edges.first_edge_index, edges.ticks, window_end_ticks)
    buf = buffers.get(edges.shaft)
    if buf is not None and buf.extend(*args):
        return False
    buf = buffers[edges.shaft] = EdgeBuffer(clock_hz, epoch_ns, per_rev)
    buf.extend(*args)
    return True


class StreamingAnalyser:
    """Analyse a live or replayed stream of signal and encoder blocks.

    Args:
        rig: nominal line frequencies and input speed (from the rig info).
        predicted: the law to compare against, or None.
        settings: window, hop [s], harmonics, members and thresholds.
        channels: the signal channels to hold (default: all; reports carry the held ones).
            A whole-bag analysis holds only the judged accelerometers.
        keep_spectra: keep in each report the spectra its lines were judged on (for live
            plots; :attr:`planetary_ros.dsp.analysis.WindowResult.spectra`).
    """

    def __init__(
        self,
        rig: RigLines,
        predicted: PredictedLaw | None = None,
        settings: AnalysisSettings = DEFAULT,
        channels: tuple[str, ...] | None = None,
        keep_spectra: bool = False,
        encoders: bool = True,
    ) -> None:
        self.rig = rig
        # False: the stream has no encoders (a rig without them); each window is read at
        # the rig's nominal speed the moment it is full, as the offline analysis reads an
        # imported file without edges.
        self.encoders = encoders
        self.keep_spectra = keep_spectra
        self.channels = None if channels is None else frozenset(channels)
        self.predicted = predicted
        self.settings = settings
        # The channels every window reads (the torque sensors only where a stream has them).
        self._needed = tuple(translational_channel(m) for m in settings.members)
        self.judge = WindowJudge(rig, predicted, settings, keep_spectra)
        self.gaps = 0
        self.bad_blocks = 0
        self._reset_signals()
        self._edges: dict[str, EdgeBuffer] = {}
        # Finished windows awaiting encoder coverage; they survive a signal restart.
        self._pending: list[PendingWindow] = []
        self.encoder_restarts = 0
        self.failed_windows = 0
        self.dropped_windows = 0
        self.last_error = ""

    @property
    def window_s(self) -> float:
        return self.settings.window_s

    @property
    def hop_s(self) -> float:
        return self.settings.hop_s

    def _reset_signals(self) -> None:
        self._names: list[str] | None = None
        self._fs = 0.0
        self._buffer: np.ndarray | None = None
        self._total = 0  # samples since the (re)start
        self._start_ns = 0  # time of sample 0 since the (re)start
        self._last_seq: int | None = None

    # -- input --------------------------------------------------------------------------

    def add_signals(
        self,
        sequence: int,
        stamp_ns: int,
        sample_rate_hz: float,
        names: list[str],
        data: np.ndarray,
    ) -> list[StreamReport]:
        """Feed one signal block (channels x samples); returns the reports it completed
        (:meth:`feed_signals`, each window judged here).
        """
        return self._judged(self.feed_signals(sequence, stamp_ns, sample_rate_hz, names, data))

    def feed_signals(
        self,
        sequence: int,
        stamp_ns: int,
        sample_rate_hz: float,
        names: list[str],
        data: np.ndarray,
    ) -> list[WindowJob]:
        """Feed one signal block (channels x samples); returns the windows it completed, to
        be judged by :attr:`judge` (here or on another process).

        Raises:
            SignalError: a rate that is not finite and positive, or too low for a window and
                a hop of at least one sample each, data that are not channels x samples, or
                a block without a judged member's accelerometer, which no window of the
                stream could be judged without (the block is refused; the stream's state is
                untouched).
        """
        data = np.asarray(data)
        if data.ndim != 2 or data.shape[0] != len(names):
            raise SignalError.at(
                f"signal block {sequence}: data shape", data.shape, f"for {len(names)} channels"
            )
        if self.channels is not None:
            rows = [i for i, name in enumerate(names) if name in self.channels]
            names = [names[i] for i in rows]
            data = data[rows]
        # float32 (a DAQ's, a bag's) is held as it came; anything else as float64.
        data = np.asarray(data)
        if data.dtype != np.float32:
            data = data.astype(np.float64, copy=False)
        if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
            raise SignalError.at(
                f"signal block {sequence}: sample rate [Hz]", sample_rate_hz, "must be > 0"
            )
        missing = [c for c in self._needed if c not in names] if names != self._names else []
        if missing:  # (a layout already taken had them all)
            raise SignalError.at(
                f"signal block {sequence}: channel", missing[0], "not in the block: it is judged"
            )
        if round(self.hop_s * sample_rate_hz) < 1:
            raise SignalError.at(
                f"signal block {sequence}: sample rate [Hz]",
                sample_rate_hz,
                f"too slow for a {self.hop_s:g} s hop",
            )
        if self._last_seq is not None and sequence != self._last_seq + 1:
            if sequence > self._last_seq + 1:
                self.gaps += sequence - self._last_seq - 1
            self._reset_signals()
        if self._names is not None and (names != self._names or sample_rate_hz != self._fs):
            self._reset_signals()
        if self._names is None:
            self._names = list(names)
            self._fs = sample_rate_hz
            self._n_window = round(self.window_s * sample_rate_hz)
            self._n_hop = round(self.hop_s * sample_rate_hz)
            self._buffer = np.zeros((len(names), self._n_window), dtype=data.dtype)
            self._head = 0  # ring position of the oldest sample
            self._start_ns = stamp_ns
        self._last_seq = sequence
        assert self._buffer is not None
        if data.dtype != self._buffer.dtype and data.dtype == np.float64:
            self._buffer = self._buffer.astype(np.float64)  # never narrow what comes
        jobs: list[WindowJob] = []
        n = data.shape[1]
        done = 0
        while done < n:
            # Copy up to the next report boundary (the first full window, then every hop).
            if self._total < self._n_window:
                to_boundary = self._n_window - self._total
            else:
                to_boundary = self._n_hop - (self._total - self._n_window) % self._n_hop
            take = min(n - done, to_boundary)
            self._push(data[:, done : done + take])
            done += take
            self._total += take
            if self._total >= self._n_window and (self._total - self._n_window) % self._n_hop == 0:
                end_ns = self._start_ns + round(self._total * _NS / self._fs)
                start_ns = self._start_ns + round((self._total - self._n_window) * _NS / self._fs)
                assert self._buffer is not None
                self._pending.append(
                    PendingWindow(start_ns, end_ns, self._window(), list(self._names), self._fs)
                )
                if len(self._pending) > MAX_PENDING:  # encoders stopped: drop the oldest
                    self._pending.pop(0)
                    self.dropped_windows += 1
                jobs += self._ready()
        return jobs

    def _push(self, chunk: np.ndarray) -> None:
        """Append samples to the ring buffer (the oldest are overwritten): no shifting of a
        window's samples per block."""
        assert self._buffer is not None
        k = chunk.shape[1]
        n = self._n_window
        if k >= n:
            self._buffer[:] = chunk[:, -n:]
            self._head = 0
            return
        first = min(k, n - self._head)
        self._buffer[:, self._head : self._head + first] = chunk[:, :first]
        self._buffer[:, : k - first] = chunk[:, first:]
        self._head = (self._head + k) % n

    def _window(self) -> np.ndarray:
        """The buffer's samples oldest first (a copy: the window of a pending report)."""
        assert self._buffer is not None
        return np.concatenate((self._buffer[:, self._head :], self._buffer[:, : self._head]), 1)

    def add_encoders(
        self,
        counter_clock_hz: float,
        counter_epoch_ns: int,
        window_end_ticks: int,
        shafts: Iterable[ShaftEdges],
    ) -> list[StreamReport]:
        """Feed one encoder block (:meth:`feed_encoders`); returns the reports it completed,
        each window judged here."""
        return self._judged(
            self.feed_encoders(counter_clock_hz, counter_epoch_ns, window_end_ticks, shafts)
        )

    def feed_encoders(
        self,
        counter_clock_hz: float,
        counter_epoch_ns: int,
        window_end_ticks: int,
        shafts: Iterable[ShaftEdges],
    ) -> list[WindowJob]:
        """Feed one encoder block, covering counter ticks up to ``window_end_ticks``
        (exclusive). Edges that do not continue the held ones (a lost block, another
        counter, a replay) start the shaft's buffer anew.

        Raises:
            SignalError: a counter clock that is not finite and positive, or a block without
                the input shaft, against which every window is order-tracked (the block is
                refused; the stream's state is untouched).
        """
        if not (math.isfinite(counter_clock_hz) and counter_clock_hz > 0):
            raise SignalError.at(
                "encoder block: counter clock [Hz]", counter_clock_hz, "must be > 0"
            )
        shafts = list(shafts)
        names = [e.shaft for e in shafts]
        if "input" not in names:
            raise SignalError.at("encoder block: shafts", names, "none is the 'input' shaft")
        for edges in shafts:
            had = edges.shaft in self._edges
            restarted = add_edges(
                self._edges, counter_clock_hz, counter_epoch_ns, edges, window_end_ticks
            )
            self.encoder_restarts += int(restarted and had)
            self._edges[edges.shaft].trim_before(self._oldest_needed_ns() - _NS // 2)
        return self._ready()

    def _oldest_needed_ns(self) -> int:
        """Start of the oldest window still to be analysed (pending or the next one)."""
        starts = [p.start_ns for p in self._pending]
        if self._names is not None:
            # The next report's window: it ends at the next hop boundary after the samples
            # held (reports fall at n_window + k n_hop samples).
            nxt = 0
            if self._total >= self._n_window:
                hops_done = (self._total - self._n_window) // self._n_hop
                nxt = (hops_done + 1) * self._n_hop
            starts.append(self._start_ns + round(nxt * _NS / self._fs))
        return min(starts) if starts else -(2**62)

    # -- analysis -----------------------------------------------------------------------

    def _ready(self) -> list[WindowJob]:
        """The pending windows the encoders now cover, oldest first, as jobs."""
        jobs = []
        while (
            self._pending
            and (self._edges or not self.encoders)
            and all(
                b.covers(last_sample_ns(self._pending[0].end_ns, self._pending[0].sample_rate_hz))
                for b in self._edges.values()
            )
        ):
            jobs.append(self._job(self._pending.pop(0)))
        return jobs

    def _judged(self, jobs: list[WindowJob]) -> list[StreamReport]:
        reports = []
        for job in jobs:
            try:
                reports.append(self.judge(job))
            except WindowError as exc:  # a window the analysis cannot judge: count, go on
                self.failed_windows += 1
                self.last_error = str(exc)
        return reports

    def _job(self, window: PendingWindow) -> WindowJob:
        start_ns, end_ns, fs = window.start_ns, window.end_ns, window.sample_rate_hz
        encoders = {
            shaft: window_edges(buf, start_ns, end_ns, fs) for shaft, buf in self._edges.items()
        }
        start_s = None
        if "input" in self._edges:  # order-track against the input encoder
            start_s = (start_ns - self._edges["input"].epoch_ns) / _NS
        return WindowJob(
            start_ns, end_ns, window.data, tuple(window.names), fs, encoders, start_s, self.gaps
        )


@dataclass(frozen=True)
class WindowJob:
    """One finished window and everything its judgement needs besides the rig: what
    :class:`WindowJudge` reads, picklable, so that a window of a whole bag can be judged on
    another process while the bag is read on.

    Attributes:
        start_ns, end_ns: the window's span [start, end) of the signals.
        data: the held channels' samples (channels x samples, as they came: float32 from
            a bag), ``names`` their channels.
        encoders: each shaft's edges latched in the window.
        signal_start_s: the first sample in the input encoder's counter time base (None:
            no encoder, the window is read at the rig's nominal speed).
        gaps: sequence gaps seen in the stream up to this window.
    """

    start_ns: int
    end_ns: int
    data: np.ndarray
    names: tuple[str, ...]
    sample_rate_hz: float
    encoders: dict[str, Encoder]
    signal_start_s: float | None
    gaps: int


@dataclass(frozen=True)
class WindowJudge:
    """The judgement of one window (:func:`planetary_ros.dsp.analysis.analyse_window`,
    compared with the law where one is given): the same function whether the stream's
    own process or a worker calls it, so a window's report does not depend on where it was
    made."""

    rig: RigLines
    predicted: PredictedLaw | None
    settings: AnalysisSettings
    keep_spectra: bool

    @functools.cached_property
    def _verdict_settings(self) -> VerdictSettings:
        return VerdictSettings.from_thresholds(self.settings.thresholds)

    def __call__(self, job: WindowJob) -> StreamReport:
        """The window's report.

        Raises:
            WindowError: a window the analysis cannot judge.
        """
        # Samples are widened here, not when buffered: a window held or sent is half the
        # size, and float32 to float64 is exact.
        signals = {n: job.data[i].astype(np.float64) for i, n in enumerate(job.names)}
        result = analyse_window(
            signals,
            job.sample_rate_hz,
            job.encoders,
            self.rig,
            self.settings,
            signal_start_s=job.signal_start_s,
            keep_spectra=self.keep_spectra,
        )
        if self.predicted is not None:
            result = compare(result, self.predicted, self._verdict_settings)
        return StreamReport(job.start_ns, job.end_ns, result, job.gaps)


def last_sample_ns(end_ns: int, sample_rate_hz: float) -> int:
    """The instant of the last sample of a window that ends (exclusive) at ``end_ns``. The
    edges a window needs end there: a DAQ's encoder block covers the counter up to its
    signal block's last sample, and the edges after it come with the next block: asking
    for edges up to ``end_ns`` would hold every report for the next block."""
    return end_ns - round(_NS / sample_rate_hz)


def window_edges(buf: EdgeBuffer, start_ns: int, end_ns: int, sample_rate_hz: float) -> Encoder:
    """The edges of one shaft latched from the window's first sample (``start_ns``) to its
    last (:func:`last_sample_ns`): the one rule both the streaming and the offline analysis
    use."""
    lo = _ticks_at(start_ns, buf.epoch_ns, buf.clock_hz)
    hi = _ticks_at(last_sample_ns(end_ns, sample_rate_hz), buf.epoch_ns, buf.clock_hz)
    ticks = buf.ticks
    i0 = int(np.searchsorted(ticks, lo, side="left"))
    i1 = int(np.searchsorted(ticks, hi, side="left"))
    return Encoder((buf.first_index or 0) + i0, ticks[i0:i1], buf.clock_hz, buf.per_rev)
