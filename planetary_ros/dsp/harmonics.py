"""Amplitudes of tones at known frequencies, estimated at the exact frequency.

Mesh harmonics of two stages and their carrier sidebands can lie within 20 Hz of one
another, so reading the nearest FFT bin is not good enough (Hann scalloping alone costs up
to 1.42 dB). :func:`tone_amplitudes` fits every known tone jointly by window-weighted least
squares: the model sum of a_k cos(2 pi f_k t) + b_k sin(2 pi f_k t), weighted by the Hann
window so that tones the caller did not list leak as little as through a Hann spectrum.
Without noise and with every tone listed the fit is exact; a listed tone costs nothing
when it is absent. Frequencies closer than about half a bin of the window cannot be told
apart and are reported as not resolved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg, signal

from planetary_ros.errors import InputError


@dataclass(frozen=True)
class ToneFit:
    """Fitted tones.

    Attributes:
        frequency_hz: the frequencies asked for [Hz].
        amplitude: peak amplitude of each, in the signal's unit.
        phase_rad: phase of each (cosine reference at the window's first sample).
        resolved: False where a frequency lies too close to another to be separated.
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    phase_rad: np.ndarray
    resolved: np.ndarray


def tone_amplitudes(
    x: np.ndarray,
    sample_rate_hz: float,
    frequencies_hz: np.ndarray | list[float],
    window: str = "hann",
) -> ToneFit:
    """Joint window-weighted least-squares amplitudes of tones at known frequencies.

    Args:
        x: samples.
        sample_rate_hz: sample rate [Hz].
        frequencies_hz: tone frequencies, each in (0, Nyquist) [Hz].
        window: weighting window (Hann default).

    Raises:
        InputError: a frequency outside (0, Nyquist), or too few samples.
    """
    x = np.asarray(x, dtype=np.float64)
    freqs = np.asarray(frequencies_hz, dtype=np.float64).reshape(-1)
    nyquist = sample_rate_hz / 2
    bad = freqs[(freqs <= 0) | (freqs >= nyquist)]
    if bad.size:
        raise InputError(f"tone frequency {bad[0]:g} Hz: must lie in (0, {nyquist:g}) Hz")
    if x.size < 16:
        raise InputError(f"{x.size} samples: too few to fit tones")
    n = x.size
    duration = n / sample_rate_hz
    # Tones closer than half the window's resolution are merged into the first of them.
    order = np.argsort(freqs)
    resolved = np.ones(freqs.size, dtype=bool)
    keep: list[int] = []
    for i in order:
        if keep and freqs[i] - freqs[keep[-1]] < 0.5 / duration:
            resolved[i] = False
            resolved[keep[-1]] = False
            continue
        keep.append(int(i))
    t = np.arange(n) / sample_rate_hz
    sw = np.sqrt(signal.get_window(window, n, fftbins=False))
    phase = 2 * np.pi * np.outer(t, freqs[keep])
    design = np.concatenate([np.cos(phase), np.sin(phase), np.ones((n, 1))], axis=1)
    coef, *_ = linalg.lstsq(design * sw[:, None], x * sw, lapack_driver="gelsy")
    m = len(keep)
    a, b = coef[:m], coef[m : 2 * m]
    amp = np.zeros(freqs.size)
    ph = np.zeros(freqs.size)
    amp[keep] = np.hypot(a, b)
    ph[keep] = np.arctan2(-b, a)
    for i in np.flatnonzero(~resolved):
        j = min(keep, key=lambda k: abs(freqs[k] - freqs[i]))
        amp[i], ph[i] = amp[j], ph[j]
    return ToneFit(freqs, amp, ph, resolved)
