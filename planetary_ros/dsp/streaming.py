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

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from planetary_ros.dsp.analysis import Encoder, RigLines, WindowResult, analyse_window, compare

_NS = 1_000_000_000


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


@dataclass
class EdgeBuffer:
    """Consecutive edges of one shaft in its counter's time base."""

    clock_hz: float
    epoch_ns: int
    per_rev: int
    first_index: int | None = None
    ticks: deque = field(default_factory=deque)  # arrays of consecutive edge ticks
    covered_until_ns: int = 0


class StreamingAnalyser:
    """Analyse a live or replayed stream of signal and encoder blocks.

    Args:
        rig: nominal line frequencies and input speed (from the rig info).
        predicted: the law to compare against, {(stage, harmonic): (T, R)}, or None.
        window_s: analysis window [s] (>= 1 s for 1 Hz resolution).
        hop_s: report interval [s].
        members: central members to judge.
        harmonics: harmonics 1..L of every stage.
    """

    def __init__(
        self,
        rig: RigLines,
        predicted: dict | None = None,
        window_s: float = 2.0,
        hop_s: float = 0.25,
        members: tuple[str, ...] = ("sun1", "sun2"),
        harmonics: int = 5,
    ) -> None:
        self.rig = rig
        self.predicted = predicted
        self.window_s = window_s
        self.hop_s = hop_s
        self.members = members
        self.harmonics = harmonics
        self.gaps = 0
        self.bad_blocks = 0
        self._reset_signals()
        self._edges: dict[str, EdgeBuffer] = {}
        self._pending: list[tuple[int, int, np.ndarray]] = []  # hops awaiting encoders

    def _reset_signals(self) -> None:
        self._names: list[str] | None = None
        self._fs = 0.0
        self._buffer: np.ndarray | None = None
        self._total = 0  # samples since the (re)start
        self._start_ns = 0  # time of sample 0 since the (re)start
        self._last_seq: int | None = None
        self._pending = []

    # -- input --------------------------------------------------------------------------

    def add_signals(
        self,
        sequence: int,
        stamp_ns: int,
        sample_rate_hz: float,
        names: list[str],
        data: np.ndarray,
    ) -> list[StreamReport]:
        """Feed one signal block (channels x samples); returns the reports it completed."""
        data = np.asarray(data, dtype=np.float64)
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
            self._buffer = np.zeros((len(names), self._n_window))
            self._start_ns = stamp_ns
        self._last_seq = sequence
        reports: list[StreamReport] = []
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
                self._pending.append((start_ns, end_ns, self._buffer.copy()))
                reports += self._try_pending()
        return reports

    def _push(self, chunk: np.ndarray) -> None:
        """Append samples to the window buffer (oldest drop out)."""
        assert self._buffer is not None
        k = chunk.shape[1]
        if k >= self._n_window:
            self._buffer[:] = chunk[:, -self._n_window :]
        elif k:
            self._buffer[:, :-k] = self._buffer[:, k:]
            self._buffer[:, -k:] = chunk

    def add_encoders(
        self,
        counter_clock_hz: float,
        counter_epoch_ns: int,
        window_end_ticks: int,
        shafts: list[tuple[str, int, int, np.ndarray]],
    ) -> list[StreamReport]:
        """Feed one encoder block: (shaft, edges per revolution, first edge index, ticks) per
        shaft, covering counter ticks up to ``window_end_ticks``."""
        for shaft, per_rev, first, ticks in shafts:
            buf = self._edges.get(shaft)
            if buf is None or buf.clock_hz != counter_clock_hz or buf.epoch_ns != counter_epoch_ns:
                buf = self._edges[shaft] = EdgeBuffer(counter_clock_hz, counter_epoch_ns, per_rev)
            ticks = np.asarray(ticks, dtype=np.int64)
            if ticks.size:
                if buf.first_index is None:
                    buf.first_index = int(first)
                buf.ticks.append(ticks)
            buf.covered_until_ns = counter_epoch_ns + round(
                window_end_ticks * _NS / counter_clock_hz
            )
            self._trim(buf)
        return self._try_pending()

    def _trim(self, buf: EdgeBuffer) -> None:
        """Keep edges no older than one window (plus a block) before the newest coverage."""
        keep_from_ns = buf.covered_until_ns - round((self.window_s + 1.0) * _NS)
        while buf.ticks:
            head = buf.ticks[0]
            head_end_ns = buf.epoch_ns + round(int(head[-1]) * _NS / buf.clock_hz)
            if head_end_ns >= keep_from_ns:
                break
            buf.ticks.popleft()
            assert buf.first_index is not None
            buf.first_index += head.size

    # -- analysis -----------------------------------------------------------------------

    def _try_pending(self) -> list[StreamReport]:
        reports = []
        while (
            self._pending
            and self._edges
            and all(b.covered_until_ns >= self._pending[0][1] for b in self._edges.values())
        ):
            start_ns, end_ns, data = self._pending.pop(0)
            reports.append(self._analyse(start_ns, end_ns, data))
        return reports

    def _analyse(self, start_ns: int, end_ns: int, data: np.ndarray) -> StreamReport:
        assert self._names is not None
        signals = {n: data[i] for i, n in enumerate(self._names)}
        encoders = {
            shaft: window_edges(buf, start_ns, end_ns) for shaft, buf in self._edges.items()
        }
        start_s = None
        if "input" in self._edges:  # order-track against the input encoder
            start_s = (start_ns - self._edges["input"].epoch_ns) / _NS
        result = analyse_window(
            signals,
            self._fs,
            encoders,
            self.rig,
            self.members,
            self.harmonics,
            signal_start_s=start_s,
        )
        if self.predicted is not None:
            compare(result, self.predicted)
        return StreamReport(start_ns, end_ns, result, self.gaps)


def window_edges(buf: EdgeBuffer, start_ns: int, end_ns: int) -> Encoder:
    """The edges of one shaft whose times lie in [start_ns, end_ns): the one rule both the
    streaming and the offline analysis use."""
    ticks = np.concatenate(list(buf.ticks)) if buf.ticks else np.zeros(0, np.int64)
    lo = int(np.ceil((start_ns - buf.epoch_ns) * buf.clock_hz / _NS))
    hi = int(np.ceil((end_ns - buf.epoch_ns) * buf.clock_hz / _NS))
    i0 = int(np.searchsorted(ticks, lo, side="left"))
    i1 = int(np.searchsorted(ticks, hi, side="left"))
    return Encoder((buf.first_index or 0) + i0, ticks[i0:i1], buf.clock_hz, buf.per_rev)
