"""Torsional vibration from encoder edge timestamps (the time-interval method).

Each edge n of a shaft encoder sits at angle n * pitch; its time is a counter value over
the counter clock. So the edges give angle against time exactly at the edge instants.
The angle is interpolated (linearly: edges come every few microseconds, far denser than
any vibration of interest, and linear interpolation keeps the noise analysable) onto a
uniform grid, the mean-speed trend (a straight line in angle) is removed, and what is
left is the torsional vibration angle, whose velocity and acceleration spectra follow by
multiplying the calibrated amplitude spectrum by 2 pi f and (2 pi f)^2.

Quantisation floor: a counter of clock f_clk rounds each edge time, an error uniform over
one tick, std 1 / (f_clk sqrt 12); at shaft speed Omega that is an angle error
sigma = Omega / (f_clk sqrt 12) per edge, white. Linear interpolation between two edges
keeps 2/3 of its variance at a grid point. A calibrated amplitude spectrum of white noise
of std s reads on average 2 s sqrt(ENBW / N) per bin (rms), with ENBW = 1.5 bins for Hann.
At 2000 rpm and 80 MHz: sigma = 7.6e-7 rad, a floor of about 5e-9 rad per bin over 1 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_ros.dsp.errors import WindowError
from planetary_ros.dsp.spectrum import AmplitudeSpectrum, amplitude_spectrum


@dataclass(frozen=True)
class TorsionalSignal:
    """A shaft's vibration angle on a uniform grid, mean-speed trend removed.

    Attributes:
        start_s: time of the first sample [s] (in the encoder counter's time base).
        sample_rate_hz: grid rate [Hz].
        angle_rad: vibration angle [rad].
        mean_speed_hz: the removed trend's speed [rev/s].
        edges_per_second: edge rate [1/s].
    """

    start_s: float
    sample_rate_hz: float
    angle_rad: np.ndarray
    mean_speed_hz: float
    edges_per_second: float


def edge_times(ticks: np.ndarray, counter_clock_hz: float) -> np.ndarray:
    """Counter values -> seconds since the counter's epoch."""
    return np.asarray(ticks, dtype=np.float64) / counter_clock_hz


def torsional_vibration(
    first_edge_index: int,
    ticks: np.ndarray,
    counter_clock_hz: float,
    edges_per_revolution: int,
    sample_rate_hz: float,
) -> TorsionalSignal:
    """The vibration angle of a shaft from consecutive encoder edges.

    Args:
        first_edge_index: cumulative index of the first edge.
        ticks: counter value of each consecutive edge (strictly increasing).
        counter_clock_hz: counter clock [Hz].
        edges_per_revolution: lines x edges per line [-].
        sample_rate_hz: rate of the uniform output grid [Hz].

    Raises:
        WindowError: fewer than 3 edges or ticks that do not increase.
    """
    ticks = np.asarray(ticks, dtype=np.int64)
    if ticks.size < 3:
        raise WindowError.at("encoder: edges", ticks.size, "need at least 3")
    if np.any(np.diff(ticks) <= 0):
        raise WindowError("encoder: edge ticks do not increase")
    pitch = 2 * math.pi / edges_per_revolution
    t = edge_times(ticks, counter_clock_hz)
    angle = (first_edge_index + np.arange(ticks.size)) * pitch
    start = math.ceil(t[0] * sample_rate_hz) / sample_rate_hz
    n = math.floor((t[-1] - start) * sample_rate_hz) + 1
    grid = start + np.arange(n) / sample_rate_hz
    theta = np.interp(grid, t, angle)
    slope, intercept = np.polyfit(grid - grid[0], theta, 1)
    vibration = theta - (intercept + slope * (grid - grid[0]))
    return TorsionalSignal(
        start_s=float(start),
        sample_rate_hz=sample_rate_hz,
        angle_rad=vibration,
        mean_speed_hz=float(slope / (2 * math.pi)),
        edges_per_second=float((ticks.size - 1) / (t[-1] - t[0])),
    )


@dataclass(frozen=True)
class TorsionalSpectra:
    """Angle, angular velocity and angular acceleration amplitude spectra of a shaft."""

    angle: AmplitudeSpectrum  # rad
    velocity: AmplitudeSpectrum  # rad/s
    acceleration: AmplitudeSpectrum  # rad/s^2


def torsional_spectra(sig: TorsionalSignal, window: str = "hann") -> TorsionalSpectra:
    """Calibrated spectra of the vibration angle and its two derivatives."""
    angle = amplitude_spectrum(sig.angle_rad, sig.sample_rate_hz, window=window)
    w = 2 * math.pi * angle.frequency_hz

    def scaled(factor: np.ndarray) -> AmplitudeSpectrum:
        return AmplitudeSpectrum(
            angle.frequency_start_hz,
            angle.frequency_step_hz,
            angle.amplitude * factor,
            angle.window,
            angle.segments,
        )

    return TorsionalSpectra(angle, scaled(w), scaled(w * w))


def quantisation_floor_rad(
    speed_hz: float, counter_clock_hz: float, samples: int, enbw_bins: float = 1.5
) -> float:
    """Expected rms per-bin amplitude [rad] of the tick-quantisation noise in a calibrated
    angle spectrum of ``samples`` grid points (Hann: ENBW 1.5 bins); see the module text."""
    sigma = 2 * math.pi * speed_hz / (counter_clock_hz * math.sqrt(12))
    grid_sigma = sigma * math.sqrt(2.0 / 3.0)
    return 2 * grid_sigma * math.sqrt(enbw_bins / samples)
