"""Computed order tracking: signals resampled to shaft angle with the encoder.

Real drives wobble by 0.2-1 %: a mesh harmonic then smears over many FFT bins, and a
fixed-frequency reading loses 6-19 dB (../shared/notes/dsp-facts.md). With fixed gear
ratios every mesh harmonic is a fixed order of the input shaft (e.g. the rig's first mesh
is order 77 * 27 / 104 = 19.99 of sun 1). So the shaft angle at each sample time is taken
from the encoder edges, the signal is interpolated (cubic) onto a uniform angle grid, and
harmonics are read at their exact orders there, where they are pure tones again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from planetary_ros.dsp.harmonics import ToneFit, tone_amplitudes
from planetary_ros.dsp.torsional import edge_times
from planetary_ros.errors import InputError


@dataclass(frozen=True)
class AngleSignal:
    """A signal on a uniform shaft-angle grid.

    Attributes:
        samples_per_revolution: grid density [1/rev].
        start_revolution: shaft angle of the first sample [rev].
        data: samples, shape (channels, n).
        mean_speed_hz: mean shaft speed over the span [rev/s].
    """

    samples_per_revolution: float
    start_revolution: float
    data: np.ndarray
    mean_speed_hz: float

    @property
    def revolutions(self) -> float:
        return self.data.shape[-1] / self.samples_per_revolution


def shaft_angle_rev(
    times_s: np.ndarray,
    first_edge_index: int,
    ticks: np.ndarray,
    counter_clock_hz: float,
    edges_per_revolution: int,
    stride: int = 1,
) -> np.ndarray:
    """Shaft angle [rev] at ``times_s`` (counter time base), from the edges, by cubic
    interpolation of angle against edge time. ``stride`` > 1 uses every stride-th edge
    (and the last) as a knot: enough where edges come far faster than the samples."""
    ticks = np.asarray(ticks)
    idx = np.arange(0, ticks.size, max(1, stride))
    if idx[-1] != ticks.size - 1:
        idx = np.append(idx, ticks.size - 1)
    t_edges = edge_times(ticks[idx], counter_clock_hz)
    rev = (first_edge_index + idx) / edges_per_revolution
    if times_s.min() < t_edges[0] or times_s.max() > t_edges[-1]:
        raise InputError("order tracking: signal samples outside the encoder's edge span")
    return CubicSpline(t_edges, rev)(times_s)


def resample_to_angle(
    data: np.ndarray,
    sample_times_s: np.ndarray,
    angle_rev: np.ndarray,
    samples_per_revolution: float | None = None,
) -> AngleSignal:
    """Interpolate channels sampled at ``sample_times_s`` (with shaft angle ``angle_rev``
    there) onto a uniform angle grid.

    Args:
        data: samples, shape (channels, n) or (n,).
        sample_times_s: their times [s].
        angle_rev: the shaft angle at those times [rev], increasing.
        samples_per_revolution: grid density (default: the mean samples per revolution,
            which keeps the band the signal has).

    Raises:
        InputError: the shaft does not turn monotonically forward.
    """
    data = np.atleast_2d(np.asarray(data, dtype=np.float64))
    if np.any(np.diff(angle_rev) <= 0):
        raise InputError(
            "order tracking: the shaft angle does not increase (standstill or reversal)"
        )
    span = angle_rev[-1] - angle_rev[0]
    duration = sample_times_s[-1] - sample_times_s[0]
    if samples_per_revolution is None:
        samples_per_revolution = (angle_rev.size - 1) / span
    start = math.ceil(angle_rev[0] * samples_per_revolution) / samples_per_revolution
    n = math.floor((angle_rev[-1] - start) * samples_per_revolution) + 1
    grid = start + np.arange(n) / samples_per_revolution
    resampled = CubicSpline(angle_rev, data, axis=1)(grid)
    return AngleSignal(samples_per_revolution, start, resampled, span / duration)


def order_amplitudes(
    sig: AngleSignal, orders: np.ndarray | list[float], channel: int = 0
) -> ToneFit:
    """Amplitudes of a channel at exact orders of the shaft (tones per revolution)."""
    return tone_amplitudes(sig.data[channel], sig.samples_per_revolution, orders)
