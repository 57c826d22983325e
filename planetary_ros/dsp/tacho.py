"""Shaft angle from a tacho: a pulse channel (one or N pulses a revolution) turned into the
edge times the order tracker reads as it reads an encoder's.

Many rigs carry a once-per-revolution pickup (an optical reflector, a key-phasor) or a
gear-tooth pickup of N pulses a revolution instead of an encoder. Each pulse marks a known
shaft angle, so the instants of its edges are edges of an encoder of N lines
(:mod:`planetary_ros.dsp.order_tracking` interpolates the angle between them). Two things
decide how well the pulses measure the angle:

- **One edge per pulse.** A slow edge with noise on it crosses a single threshold several
  times; a Schmitt trigger (the level must rise over ``threshold + hysteresis / 2`` after it
  has been under ``threshold - hysteresis / 2``) counts it once.
- **Edge times finer than a sample.** At 25.6 kHz a sample is 39 us, 1/1000 of a
  revolution at 1500 rpm: the 300th order would move by a third of a cycle. The instant is
  where the signal crosses the threshold, interpolated linearly between the two samples
  that straddle it, which a pickup's edge (rising over several samples, as the DAQ's
  anti-alias filter leaves it) gives to a small fraction of a sample; where noise makes
  an edge cross it several times, the mean of those crossings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planetary_ros.dsp.errors import SignalError


@dataclass(frozen=True)
class TachoSettings:
    """How a pulse channel is read.

    Attributes:
        pulses_per_revolution: pulses a revolution of the shaft [-].
        threshold: the level an edge crosses, in the channel's values (None: halfway
            between its 1st and 99th percentiles).
        hysteresis: the band around the threshold a level must leave to count as the next
            edge, in the channel's values (None: a fifth of that span).
        rising: time the rising edges (False: the falling ones).
    """

    pulses_per_revolution: int = 1
    threshold: float | None = None
    hysteresis: float | None = None
    rising: bool = True


def _levels(x: np.ndarray, settings: TachoSettings) -> tuple[float, float]:
    """(threshold, hysteresis) of ``settings``, the missing ones from the signal's span."""
    lo, hi = np.percentile(x, [1.0, 99.0])
    threshold = 0.5 * (lo + hi) if settings.threshold is None else settings.threshold
    hysteresis = 0.2 * (hi - lo) if settings.hysteresis is None else settings.hysteresis
    return float(threshold), float(hysteresis)


def pulse_times(
    signal: np.ndarray, sample_rate_hz: float, settings: TachoSettings, start_s: float = 0.0
) -> np.ndarray:
    """The instants [s] of the pulses' edges (sample i at ``start_s + i / rate``).

    Raises:
        SignalError: a signal that never crosses the threshold band (no pulse), or a
            negative hysteresis.
    """
    x = np.asarray(signal, dtype=np.float64)
    threshold, hysteresis = _levels(x, settings)
    if not hysteresis >= 0:
        raise SignalError.at("tacho hysteresis", hysteresis, "must be >= 0")
    sign = 1.0 if settings.rising else -1.0
    edges, _ = _trigger(sign * x, sign * threshold, hysteresis)
    return start_s + edges / sample_rate_hz


def _trigger(x: np.ndarray, threshold: float, hysteresis: float) -> tuple[np.ndarray, int | None]:
    """The rising edges of ``x`` [samples, fractional], and the last sample under the band
    where the trigger ends low (an edge may still be rising there; None: it ends high).

    Raises:
        SignalError: ``x`` never leaves the band.
    """
    upper, lower = threshold + hysteresis / 2, threshold - hysteresis / 2
    # The trigger's state after each sample: 1 over the band, 0 under it, held in between.
    marks = np.flatnonzero((x > upper) | (x < lower))
    if marks.size == 0:
        raise SignalError.at(
            "tacho", f"{x.min():g}..{x.max():g}", f"never leaves {lower:g}..{upper:g}"
        )
    high = x[marks] > upper
    # An edge: the first mark over the band after a mark under it.
    edge = high[1:] & ~high[:-1]
    left, rise = marks[:-1][edge], marks[1:][edge]
    # Its instant: the mean of the threshold's upward crossings between the two (one on a
    # clean edge; on a noisy one the noise moves the crossings either way), each
    # interpolated between its two samples.
    k = np.flatnonzero((x[:-1] <= threshold) & (x[1:] > threshold))
    at = k + (threshold - x[k]) / (x[k + 1] - x[k])
    total = np.concatenate(([0.0], np.cumsum(at)))
    lo, hi = np.searchsorted(k, left), np.searchsorted(k, rise)
    low_end = None if high[-1] else int(marks[-1])
    return (total[hi] - total[lo]) / (hi - lo), low_end


class PulseTracker:
    """:func:`pulse_times` over a stream of blocks: the trigger's state and an edge that
    spans two blocks carry over, so block sizes change no edge.

    Where the settings give no threshold or hysteresis, they are set once from the first
    ``estimate_s`` of the stream (its 1st and 99th percentiles) and then held: a threshold
    that moved with each block would move the edges with it. Edges come out in stream
    samples (fractional), counted from the stream's first sample.
    """

    def __init__(
        self, sample_rate_hz: float, settings: TachoSettings, estimate_s: float = 1.0
    ) -> None:
        self.rate_hz = sample_rate_hz
        self.settings = settings
        self._estimate = max(1, round(estimate_s * sample_rate_hz))
        self._held: list[np.ndarray] = []
        self._held_from = 0
        self._fixed: TachoSettings | None = None
        if settings.threshold is not None and settings.hysteresis is not None:
            self._fixed = settings
        self._tail = np.empty(0)
        self._tail_from = 0
        #: Every edge before this stream sample has been handed out (an edge after it may
        #: still be rising).
        self.settled_until = 0

    def add(self, x: np.ndarray, first_sample: int) -> np.ndarray:
        """The edges (stream samples) that block ``x``, starting at stream sample
        ``first_sample``, completes (none while the first ``estimate_s`` is held for the
        threshold). A tacho at rest through that first stretch sets its threshold in the
        noise: give ``threshold`` and ``hysteresis`` where a run may start at a standstill."""
        x = np.asarray(x, dtype=np.float64)
        if self._fixed is None:
            held = sum(h.size for h in self._held)
            if not self._held or self._held_from + held != first_sample:
                # The estimate's samples must be one stretch: after a hole it starts anew.
                self._held, self._held_from = [], first_sample
            self._held.append(x)
            if sum(h.size for h in self._held) < self._estimate:
                return np.empty(0)
            whole = np.concatenate(self._held)
            self._held = []
            threshold, hysteresis = _levels(whole, self.settings)
            self._fixed = TachoSettings(
                self.settings.pulses_per_revolution, threshold, hysteresis, self.settings.rising
            )
            return self._edges(whole, self._held_from)
        return self._edges(x, first_sample)

    def restart(self) -> None:
        """A hole in the stream: no edge spans it."""
        self._tail = np.empty(0)
        self._held = []

    def _edges(self, x: np.ndarray, first_sample: int) -> np.ndarray:
        st = self._fixed
        assert st is not None
        if self._tail.size and self._tail_from + self._tail.size == first_sample:
            x, first_sample = np.concatenate((self._tail, x)), self._tail_from
        sign = 1.0 if st.rising else -1.0
        try:
            edges, low_end = _trigger(sign * x, sign * st.threshold, st.hysteresis)
        except SignalError:  # a stretch inside the band: the trigger's state holds
            edges, low_end = np.empty(0), None
        # Carry what an edge across the boundary needs: from the last sample under the
        # band, if the trigger ends low.
        if low_end is not None:
            self._tail, self._tail_from = x[low_end:], first_sample + low_end
        else:
            self._tail, self._tail_from = np.empty(0), first_sample + x.size
        self.settled_until = self._tail_from
        return edges + first_sample
