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
    if not settings.rising:
        x, threshold = -x, -threshold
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
    return start_s + (total[hi] - total[lo]) / (hi - lo) / sample_rate_hz
