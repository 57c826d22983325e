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

import functools
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from planetary_ros.dsp.errors import WindowError


@dataclass(frozen=True)
class ToneFit:
    """Fitted tones.

    Attributes:
        frequency_hz: the frequencies asked for [Hz].
        amplitude: peak amplitude of each, in the signal's unit ((channels, m) for a
            multi-channel fit).
        phase_rad: phase of each (cosine reference at the window's first sample).
        resolved: False where a frequency lies too close to another to be separated.
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    phase_rad: np.ndarray
    resolved: np.ndarray


def _dirichlet(d: np.ndarray, n: int) -> np.ndarray:
    """sum_{k=0}^{n-1} exp(i d k), exactly, also where d is a multiple of 2 pi."""
    half = np.sin(d / 2)
    small = np.abs(half) < 1e-12
    safe = np.where(small, 1.0, half)
    value = np.exp(0.5j * d * (n - 1)) * np.sin(n * d / 2) / safe
    return np.where(
        small, n * np.exp(0.5j * d * (n - 1)) * np.sign(np.cos(d / 2)) ** (n - 1), value
    )


def _hann_dtft(d: np.ndarray, n: int) -> np.ndarray:
    """sum_k w_k exp(i d k) of the symmetric Hann window, w_k = 1/2 - cos(2 pi k/(n-1))/2."""
    theta = 2 * np.pi / (n - 1)
    return (
        0.5 * _dirichlet(d, n) - 0.25 * _dirichlet(d + theta, n) - 0.25 * _dirichlet(d - theta, n)
    )


@functools.lru_cache(maxsize=64)
def _block_for(n: int) -> int:
    """A block length for :func:`_dtft`: the divisor of ``n`` nearest 256 within 128-512
    (the signal then cuts into rows without a copy; a fast FFT length always has one), or
    256."""
    divisors = [b for b in range(128, 513) if n % b == 0]
    return min(divisors, key=lambda b: abs(b - 256)) if divisors else 256


@functools.lru_cache(maxsize=16)
def _dtft_phasors(w_bytes: bytes, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """:func:`_dtft`'s cos and sin tables for the frequencies ``w_bytes`` (float64
    rad/sample) over ``n`` samples: the basis (2 m, block) within a block and the turn
    (m, rows) of each block's start, and the block. Cached: they are most of a fit's
    transcendental functions, and a stream asks for the same lines over the same length
    every window (an order-tracked window's lines are fixed orders)."""
    w = np.frombuffer(w_bytes, dtype=np.float64)
    block = _block_for(n)
    rows = n // block
    phase = np.outer(w, np.arange(block))
    basis = np.concatenate([np.cos(phase), np.sin(phase)])  # (2 m, block)
    turn = w[:, None] * (block * np.arange(rows))[None, :]
    oc, os_ = np.cos(turn), np.sin(turn)  # exp(-i w block a) = oc - i os_
    for a in (basis, oc, os_):
        a.flags.writeable = False
    return basis, oc, os_, block


def _dtft(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """sum_k x_k exp(-i w k) at each w for each row of ``x`` (C, n), shape (m, C).

    With k = block a + b, exp(-i w k) = exp(-i w block a) exp(-i w b): one real matrix
    product of the cos and sin of w b with the signal cut into rows of ``block`` samples
    (all channels at once), then a short sum over a with exp(-i w block a), so only
    m (n / block + block) exponentials are evaluated (:func:`_dtft_phasors`, once per set
    of frequencies). Real arithmetic throughout: a complex product would first copy the
    signal to complex."""
    c, n = x.shape
    w = np.ascontiguousarray(w, dtype=np.float64)
    basis, oc, os_, block = _dtft_phasors(w.tobytes(), n)
    m = w.size
    rows = n // block
    main = rows * block
    inner = (basis @ x[:, :main].reshape(c * rows, block).T).reshape(2 * m, c, rows)
    cos_part, sin_part = inner[:m], inner[m:]
    # (cos_part - i sin_part)(oc - i os_), summed over a.
    real = np.einsum("mca,ma->mc", cos_part, oc) - np.einsum("mca,ma->mc", sin_part, os_)
    imag = -np.einsum("mca,ma->mc", cos_part, os_) - np.einsum("mca,ma->mc", sin_part, oc)
    out = real + 1j * imag
    if main < n:
        out += np.exp(-1j * np.outer(w, np.arange(main, n))) @ x[:, main:].T
    return out


@functools.lru_cache(maxsize=8)
def _hann(n: int) -> np.ndarray:
    """The symmetric Hann window of the fit (cached: windows repeat in a stream)."""
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / (n - 1))
    w.flags.writeable = False
    return w


@functools.lru_cache(maxsize=16)
def _hann_gram(w_bytes: bytes, n: int) -> np.ndarray:
    """The Gram matrix of the Hann-weighted fit of cos/sin at the frequencies ``w_bytes``
    (float64 rad/sample) plus a constant over ``n`` samples, from the window's closed-form
    DTFT. Cached: a stream asks for the same lines over the same length every window (an
    order-tracked window's lines are fixed orders)."""
    w = np.frombuffer(w_bytes, dtype=np.float64)
    m = w.size
    dm = w[:, None] - w[None, :]
    dp = w[:, None] + w[None, :]
    wm, wp, w1 = _hann_dtft(dm, n), _hann_dtft(dp, n), _hann_dtft(w, n)
    g = np.empty((2 * m + 1, 2 * m + 1))
    g[:m, :m] = 0.5 * (wm.real + wp.real)
    g[m : 2 * m, m : 2 * m] = 0.5 * (wm.real - wp.real)
    cs = 0.5 * (wp.imag - wm.imag)  # sum w cos(a_i) sin(a_j)
    g[:m, m : 2 * m] = cs
    g[m : 2 * m, :m] = cs.T
    g[:m, 2 * m] = g[2 * m, :m] = w1.real
    g[m : 2 * m, 2 * m] = g[2 * m, m : 2 * m] = w1.imag
    g[2 * m, 2 * m] = _hann_dtft(np.zeros(1), n)[0].real
    g.flags.writeable = False
    return g


def _hann_normal_equations(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The Hann-weighted least-squares fit of cos/sin at ``w`` [rad/sample] plus a constant
    to each row of ``x`` (C, n), coefficients (2 m + 1, C), by its normal equations: the
    Gram matrix in closed form (:func:`_hann_gram`; no n x m design matrix, one for every
    channel), the right side from one windowed DTFT per frequency. Same solution as the
    weighted least squares, at a fraction of the cost."""
    n = x.shape[-1]
    g = _hann_gram(np.ascontiguousarray(w, dtype=np.float64).tobytes(), n)
    wx = x * _hann(n)
    spectrum = _dtft(wx, w)
    rhs = np.concatenate([spectrum.real, -spectrum.imag, wx.sum(axis=-1)[None, :]])
    return linalg.solve(g, rhs, assume_a="sym")


def tone_amplitudes(
    x: np.ndarray,
    sample_rate_hz: float,
    frequencies_hz: np.ndarray | list[float],
    window: str = "hann",
) -> ToneFit:
    """Joint window-weighted least-squares amplitudes of tones at known frequencies.

    Args:
        x: samples, shape (n,) or (channels, n): the fit of every channel shares one
            Gram matrix, and amplitudes and phases come back shaped (channels, m).
        sample_rate_hz: sample rate [Hz].
        frequencies_hz: tone frequencies, each in (0, Nyquist) [Hz].
        window: weighting window (Hann default).

    Raises:
        WindowError: a frequency outside (0, Nyquist), or too few samples.
    """
    x = np.asarray(x, dtype=np.float64)
    single = x.ndim == 1
    x = np.atleast_2d(x)
    freqs = np.asarray(frequencies_hz, dtype=np.float64).reshape(-1)
    nyquist = sample_rate_hz / 2
    bad = freqs[(freqs <= 0) | (freqs >= nyquist)]
    if bad.size:
        raise WindowError.at(
            "tone frequency [Hz]", float(bad[0]), f"must lie in (0, {nyquist:g}) Hz"
        )
    n = x.shape[-1]
    if n < 16:
        raise WindowError.at("samples", n, "too few to fit tones (16)")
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
    w_rad = 2 * np.pi * freqs[keep] / sample_rate_hz  # rad per sample
    if window == "hann":
        coef = _hann_normal_equations(x, w_rad)
    else:
        from scipy import signal  # not at import: 0.65 s of every start, for Hann's sake

        t = np.arange(n)
        sw = np.sqrt(signal.get_window(window, n, fftbins=False))
        phase = np.outer(t, w_rad)
        design = np.concatenate([np.cos(phase), np.sin(phase), np.ones((n, 1))], axis=1)
        coef, *_ = linalg.lstsq(design * sw[:, None], (x * sw).T, lapack_driver="gelsy")
    m = len(keep)
    a, b = coef[:m].T, coef[m : 2 * m].T
    amp = np.zeros((x.shape[0], freqs.size))
    ph = np.zeros((x.shape[0], freqs.size))
    amp[:, keep] = np.hypot(a, b)
    ph[:, keep] = np.arctan2(-b, a)
    for i in np.flatnonzero(~resolved):
        j = min(keep, key=lambda k: abs(freqs[k] - freqs[i]))
        amp[:, i], ph[:, i] = amp[:, j], ph[:, j]
    if single:
        amp, ph = amp[0], ph[0]
    return ToneFit(freqs, amp, ph, resolved)
