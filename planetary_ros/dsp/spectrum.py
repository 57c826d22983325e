"""Calibrated amplitude spectra: a sinusoid of amplitude A reads A (peak) in its unit.

scipy does the work: ``scipy.signal.welch`` with ``scaling="spectrum"`` gives the power of
a tone as A^2 / 2 at its bin for any window, so sqrt(2 P) is the calibrated peak amplitude,
with Welch averaging over segments; ``scipy.signal.ZoomFFT`` gives a finer grid over a
band. Hann is the default window (1.5 bins ENBW, 1.42 dB worst scalloping, -31.5 dB first
sidelobe); flat-top reads a tone's amplitude within 0.01 dB anywhere between bins at the
cost of a +-5-bin main lobe (Harris, "On the use of windows for harmonic analysis with the
discrete Fourier transform", Proc. IEEE 66, 1978; docs/analysis.md).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import fft as sp_fft

from planetary_ros.dsp.errors import SignalError

WINDOWS = ("hann", "flattop", "blackmanharris", "boxcar")


@dataclass(frozen=True)
class AmplitudeSpectrum:
    """Peak amplitude per bin on a uniform frequency axis.

    Attributes:
        frequency_start_hz, frequency_step_hz: bin i is at start + i * step [Hz].
        amplitude: peak amplitude per bin, in the signal's unit; shape (bins,) or
            (channels, bins) for a multi-channel signal.
        window: window name.
        segments: number of averaged segments.
    """

    frequency_start_hz: float
    frequency_step_hz: float
    amplitude: np.ndarray
    window: str
    segments: int

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.frequency_start_hz + self.frequency_step_hz * np.arange(self.amplitude.size)

    def at(self, frequency_hz: float) -> float:
        """The amplitude of the bin nearest ``frequency_hz``."""
        i = round((frequency_hz - self.frequency_start_hz) / self.frequency_step_hz)
        return float(self.amplitude[int(np.clip(i, 0, self.amplitude.size - 1))])


@functools.lru_cache(maxsize=16)
def _window(window: str, n: int) -> np.ndarray:
    """A periodic (FFT) window, cached: a stream asks for the same one every hop. Hann,
    the default, is computed here: importing ``scipy.signal`` for it costs 0.65 s of every
    command's start (it is imported where Welch, zoom or another window need it)."""
    if window == "hann":
        w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    else:
        from scipy import signal

        w = signal.get_window(window, n)
    w.flags.writeable = False
    return w


@functools.lru_cache(maxsize=16)
def _window_sum(window: str, n: int) -> float:
    return float(_window(window, n).sum())


def _check(window: str, fs: float) -> None:
    if window not in WINDOWS:
        raise SignalError.at("window", window, f"expected one of {', '.join(WINDOWS)}")
    if not fs > 0:
        raise SignalError.at("sample rate [Hz]", fs, "must be > 0 Hz")


def amplitude_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    window: str = "hann",
    segment_s: float | None = None,
    overlap: float = 0.5,
) -> AmplitudeSpectrum:
    """Calibrated amplitude spectrum of ``x``, Welch-averaged over segments.

    Args:
        x: samples, shape (n,) or (channels, n) (the mean is removed per segment).
        sample_rate_hz: sample rate [Hz].
        window: "hann" (default), "flattop", "blackmanharris" or "boxcar".
        segment_s: segment length [s] (default: the whole signal, one segment).
        overlap: segment overlap fraction [0, 1).

    Raises:
        SignalError: unknown window, bad rate, segment or overlap.
    """
    _check(window, sample_rate_hz)
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[-1]
    nperseg = n if segment_s is None else round(segment_s * sample_rate_hz)
    if not 8 <= nperseg <= n:
        raise SignalError.at("segment [samples]", nperseg, f"needs 8 to {n} (the signal)")
    if not 0 <= overlap < 1:
        raise SignalError.at("overlap", overlap, "must be in [0, 1)")
    noverlap = round(overlap * nperseg)
    if nperseg == n:
        # One segment: the windowed FFT itself (welch's result, without its per-call setup).
        w = _window(window, nperseg)
        # In place where it can be: each (channels, n) temporary is a pass over memory.
        centred = x - x.mean(axis=-1, keepdims=True)
        centred *= w
        amp = np.abs(sp_fft.rfft(centred, axis=-1, overwrite_x=True))
        amp *= 2.0 / _window_sum(window, nperseg)
        # Welch's one-sided scaling does not double DC (nor Nyquist): keep its numbers.
        amp[..., 0] /= np.sqrt(2.0)
        if nperseg % 2 == 0:
            amp[..., -1] /= np.sqrt(2.0)
        return AmplitudeSpectrum(0.0, sample_rate_hz / nperseg, amp, window, 1)
    from scipy import signal

    f, p = signal.welch(
        x,
        axis=-1,
        fs=sample_rate_hz,
        window=window,
        nperseg=nperseg,
        noverlap=noverlap,
        detrend="constant",
        scaling="spectrum",
        return_onesided=True,
    )
    segments = 1 + (n - nperseg) // (nperseg - noverlap)
    return AmplitudeSpectrum(float(f[0]), float(f[1] - f[0]), np.sqrt(2.0 * p), window, segments)


def zoom_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    band_hz: tuple[float, float],
    points: int,
    window: str = "hann",
) -> AmplitudeSpectrum:
    """Calibrated amplitude spectrum on ``points`` bins over ``band_hz`` (ZoomFFT): a finer
    look at closely spaced lines, e.g. a mesh harmonic and its carrier sidebands."""
    _check(window, sample_rate_hz)
    lo, hi = band_hz
    if not 0 <= lo < hi <= sample_rate_hz / 2:
        raise SignalError.at(
            "zoom band [Hz]", band_hz, f"must lie in [0, {sample_rate_hz / 2:g}] Hz"
        )
    from scipy import signal

    x = np.asarray(x, dtype=np.float64)
    w = signal.get_window(window, x.size, fftbins=True)
    zoom = signal.ZoomFFT(x.size, [lo, hi], m=points, fs=sample_rate_hz, endpoint=False)
    spec = zoom((x - x.mean()) * w)
    return AmplitudeSpectrum(lo, (hi - lo) / points, 2.0 * np.abs(spec) / w.sum(), window, 1)


def energy_band_hz(frequency_hz: np.ndarray, amplitude: np.ndarray, share: float = 0.99) -> float:
    """The frequency below which ``share`` of the spectrum's power lies [Hz]."""
    power = np.cumsum(np.asarray(amplitude, dtype=np.float64) ** 2)
    if power[-1] <= 0:
        return float(frequency_hz[-1])
    return float(frequency_hz[min(np.searchsorted(power, share * power[-1]), power.size - 1)])
