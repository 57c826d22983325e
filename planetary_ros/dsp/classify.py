"""Three-state classification of mesh harmonics: excited, suppressed or indeterminate.

The judgement uses the measured signals only: a line's amplitude at its exact frequency,
a robust noise floor around it, and the strongest detected line of the same channel.

- Noise floor: the median amplitude of the calibrated spectrum within +-``floor_half_width_hz``
  of the line, leaving out ``guard_bins`` around every known line (so the tones being judged
  and their neighbours do not raise it); never below the channel's resolution (the sensor's
  own floor, e.g. an encoder's quantisation floor).
- Detected: amplitude / floor >= ``snr_db`` (10 dB). For white noise the amplitude at a
  line is Rayleigh distributed and the median floor is 1.18 sigma, so noise alone crosses
  10 dB with probability exp(-(3.16 * 1.18)^2 / 2), about 1e-3 per line;
  tests/dsp/test_classify.py measures it by Monte Carlo.
- Channels are judged in acceleration (translation from accelerometers; rotation as angular
  acceleration, the angle spectrum times (2 pi f)^2), where excited harmonics of a channel
  span about 30 dB and suppressed ones sit 30-90 dB under them (clean runs of the four
  bundled gear sets).
- Excited: detected and within ``excited_within_db`` (40 dB) of the channel's strongest
  detected line.
- Suppressed: detected but more than ``suppressed_below_db`` (50 dB) under that line; or not
  detected while an excited tone, expected within ``expected_within_db`` (30 dB) of the
  strongest, would have been (the detection limit lies under that level). A channel with no
  detected line holds no excitation: its lines are suppressed when the detection limit is
  under ``significance`` (the smallest level worth calling vibration for the quantity).
- Indeterminate: everything in between, reported as such and counted.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from planetary_ros.dsp.settings import Thresholds
from planetary_ros.dsp.spectrum import AmplitudeSpectrum


class LineState(StrEnum):
    """The decision on one line of one channel."""

    EXCITED = "E"
    SUPPRESSED = "S"
    INDETERMINATE = "?"

    @property
    def excited(self) -> bool | None:
        """True, False, or None where the line could not be told either way."""
        return None if self is LineState.INDETERMINATE else self is LineState.EXCITED


@dataclass(frozen=True)
class LineLevel:
    """One measured line: amplitude, floor, SNR and the decision."""

    frequency_hz: float
    amplitude: float
    floor: float
    snr_db: float
    state: LineState


@functools.lru_cache(maxsize=32)
def _floor_bins(
    start_hz: float,
    step_hz: float,
    nbins: int,
    freqs_bytes: bytes,
    known_bytes: bytes,
    half_width_hz: float,
    guard_bins: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bins each floor reads: (index (lines, bins) clipped into the spectrum, which of
    them count, how many per line). Cached: a stream's windows ask for the same lines on
    the same bins (an order-tracked window's lines are fixed orders)."""
    freqs = np.frombuffer(freqs_bytes, dtype=np.float64)
    known = np.frombuffer(known_bytes, dtype=np.float64)
    half = int(np.ceil(half_width_hz / step_hz))
    guard = (guard_bins + 0.5) * step_hz
    centre = np.round((freqs - start_hz) / step_hz).astype(np.int64)
    index = centre[:, None] + np.arange(-half, half + 1)[None, :]  # (lines, 2 half + 1)
    bins_hz = start_hz + step_hz * index
    use = (index >= 0) & (index < nbins)
    use &= np.abs(bins_hz - freqs[:, None]) <= half_width_hz
    if known.size:
        near_known = np.abs(bins_hz[..., None] - known[None, None, :]) <= guard
        use &= ~near_known.any(axis=-1)
    counts = use.sum(axis=-1)
    index = np.clip(index, 0, nbins - 1)
    for a in (index, use, counts):
        a.flags.writeable = False
    return index, use, counts


def robust_floors(
    spectrum: AmplitudeSpectrum,
    frequencies_hz: np.ndarray | list[float],
    known_hz: np.ndarray | list[float],
    thresholds: Thresholds,
) -> np.ndarray:
    """Median spectrum amplitude around each of ``frequencies_hz``, known lines and guards
    left out; shape (..., lines) for a spectrum of shape (..., bins): the bins each floor
    reads are chosen once for every channel, and every line's median comes from one sort
    (bins left out sort last as +inf; a line's median is the middle of its own count)."""
    amplitude = spectrum.amplitude
    nbins = amplitude.shape[-1]
    freqs = np.asarray(frequencies_hz, dtype=np.float64).reshape(-1)
    index, use, counts = _floor_bins(
        spectrum.frequency_start_hz,
        spectrum.frequency_step_hz,
        nbins,
        freqs.tobytes(),
        np.asarray(known_hz, dtype=np.float64).reshape(-1).tobytes(),
        # In orders the half width is 40 Hz over the window's speed, which differs in its
        # last digits from window to window: to 9 digits the cache holds (a bin that far
        # within its edge is in either way).
        float(f"{thresholds.floor_half_width_hz:.9g}"),
        thresholds.guard_bins,
    )
    values = np.where(use, amplitude[..., index], np.inf)
    values.sort(axis=-1)
    line = np.arange(freqs.size)
    lower = values[..., line, np.maximum(counts - 1, 0) // 2]
    upper = values[..., line, np.minimum(counts // 2, values.shape[-1] - 1)]
    out = 0.5 * (lower + upper)
    empty = counts == 0
    if empty.any():  # nothing left near the line: the whole spectrum's median
        out[..., empty] = np.median(amplitude, axis=-1)[..., None]
    return out


def robust_floor(
    spectrum: AmplitudeSpectrum,
    frequency_hz: float,
    known_hz: np.ndarray,
    thresholds: Thresholds,
) -> float:
    """Median spectrum amplitude around ``frequency_hz``, known lines and guards left out
    (one channel, one line: :func:`robust_floors`)."""
    return float(robust_floors(spectrum, [frequency_hz], known_hz, thresholds)[..., 0])


# The states as plain strings, for the array-wise decision (numpy holds them as str_), and
# back (a dict lookup: Enum's own call costs more than the decision, line by line).
_EXCITED, _SUPPRESSED, _INDETERMINATE = (s.value for s in LineState)
_STATE = {s.value: s for s in LineState}


def classify_channel(
    amplitudes: np.ndarray,
    floors: np.ndarray,
    frequencies_hz: np.ndarray,
    resolution: float,
    significance: float,
    thresholds: Thresholds | None = None,
) -> list[LineLevel]:
    """Decide every line of one channel.

    Args:
        amplitudes: exact-frequency amplitude of each line.
        floors: robust noise floor at each line.
        frequencies_hz: the lines' frequencies (reported back).
        resolution: the channel's own smallest meaningful amplitude (sensor floor).
        significance: the smallest level worth calling vibration for this quantity.
        thresholds: decision thresholds.
    """
    th = thresholds or Thresholds()
    amps = np.asarray(amplitudes, dtype=np.float64)
    limits = np.maximum(np.asarray(floors, dtype=np.float64), resolution)
    snr = 20 * np.log10(np.maximum(amps, 1e-300) / limits)
    detected = snr >= th.snr_db
    detect_limit = limits * 10 ** (th.snr_db / 20)
    if not detected.any():
        states = np.where(detect_limit <= significance, _SUPPRESSED, _INDETERMINATE)
    else:
        strongest = float(amps[detected].max())
        excited_bar = strongest * 10 ** (-th.excited_within_db / 20)
        weak_bar = strongest * 10 ** (-th.suppressed_below_db / 20)
        expected = strongest * 10 ** (-th.expected_within_db / 20)
        states = np.where(
            detected,
            np.where(
                amps >= excited_bar,
                _EXCITED,
                np.where(amps <= weak_bar, _SUPPRESSED, _INDETERMINATE),
            ),
            np.where(detect_limit <= expected, _SUPPRESSED, _INDETERMINATE),
        )
    return [
        LineLevel(f, a, lim, r, _STATE[state])
        for f, a, lim, r, state in zip(
            np.asarray(frequencies_hz, dtype=np.float64).tolist(),
            amps.tolist(),
            limits.tolist(),
            snr.tolist(),
            states.tolist(),
            strict=True,
        )
    ]
