"""Computed order tracking: signals resampled to shaft angle with the encoder.

Real drives wobble by 0.2-1 %: a mesh harmonic then smears over many FFT bins, and a
fixed-frequency reading of it loses several dB (tests/dsp/test_order_tracking.py: more
than 5 dB at a 1 % wobble, where the tracked reading keeps 0.2 dB). With fixed gear
ratios every mesh harmonic is a fixed order of the input shaft (e.g. the rig's first mesh
is order 77 * 27 / 104 = 19.99 of sun 1). So the signal is read at uniform steps of shaft
angle, where harmonics are pure tones again at their exact orders.

The encoder's edges are uniform in angle, so the time at which the shaft passes each point
of a uniform angle grid is an interpolation of edge time against edge number (linear:
edges come every few microseconds, hundreds per period of the highest analysed harmonic):
:func:`angle_grid`. Being uniform in edge number, the edge pair around a grid point is
found by arithmetic, not by a search. The same instants give the shaft's torsional
vibration on that grid (:meth:`AngleGrid.torsion_rad`: the time-interval method read in
the angle domain), so one grid serves the accelerometers and the torsion of a window.

The signal, uniform in time, is evaluated at those instants by cubic B-spline
interpolation (the recursive prefilter, then four weights a point, shared by every
channel: :func:`resample`), the same interpolating cubic spline as ``CubicSpline`` on a
uniform grid at a fraction of the cost: nothing is fitted on the non-uniform side. It is
one compiled loop (numba, as the integrator) because the alternative, ``ndimage``'s
prefilter and a sparse product, costs several times as much (docs/analysis.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import fft as sp_fft

from planetary_ros.dsp.errors import WindowError
from planetary_ros.dsp.harmonics import ToneFit, tone_amplitudes

#: Smallest share of the signal's span the encoder edges must cover: they start a few
#: microseconds into a window; more missing means lost edges.
MIN_COVERAGE = 0.99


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


@dataclass(frozen=True)
class AngleGrid:
    """The instants at which a shaft passes a uniform grid of angles.

    Attributes:
        samples_per_revolution: grid density [1/rev].
        start_revolution: shaft angle of the first grid point [rev].
        time_s: instant of each grid point [s], in the encoder counter's time base.
        mean_speed_hz: mean shaft speed over the span the edges and the signal share
            [rev/s].
    """

    samples_per_revolution: float
    start_revolution: float
    time_s: np.ndarray
    mean_speed_hz: float

    @property
    def size(self) -> int:
        return self.time_s.size

    def torsion_rad(self) -> np.ndarray:
        """The shaft's vibration angle at each grid point [rad], mean-speed trend removed.

        The shaft is at grid angle theta_j at instant t_j; its trend there is a + Omega t_j
        (least squares over the grid), so the vibration angle is theta_j - a - Omega t_j:
        the time-interval method's angle against time, sampled uniformly in angle (what an
        order-tracked spectrum of the torsion needs). Edge-time quantisation enters as in
        :func:`planetary_ros.dsp.torsional.quantisation_floor_rad`: each t_j is a linear
        interpolation between two rounded edge times."""
        theta = self.start_revolution + np.arange(self.size) / self.samples_per_revolution
        t = self.time_s - self.time_s[0]
        # Closed-form straight-line fit: polyfit's lstsq is far dearer for two numbers.
        t_mean, theta_mean = t.mean(), theta.mean()
        dt = t - t_mean
        slope = float(dt @ (theta - theta_mean)) / float(dt @ dt)
        return (2 * math.pi) * (theta - theta_mean - slope * dt)


def _check_edges(ticks: np.ndarray) -> np.ndarray:
    ticks = np.asarray(ticks)
    if ticks.dtype.kind not in "iu":
        ticks = ticks.astype(np.int64)
    if ticks.size < 2 or bool(np.any(ticks[1:] <= ticks[:-1])):
        raise WindowError(
            "order tracking: the encoder edges do not increase (standstill or reversal)"
        )
    return ticks


def _span_revolutions(
    first_edge_index: int,
    ticks: np.ndarray,
    counter_clock_hz: float,
    edges_per_revolution: int,
    start_s: float,
    end_s: float,
) -> tuple[float, float, float]:
    """The shaft angle [rev] at both ends of the span the edges and [start_s, end_s]
    share, and the mean speed over it [rev/s]."""
    clock = counter_clock_hz
    t_lo = max(start_s, float(ticks[0]) / clock)
    t_hi = min(end_s, float(ticks[-1]) / clock)
    span_s = end_s - start_s
    # A window's first and last edges lie up to an edge interval inside it: microseconds
    # for an encoder, a revolution for a once-a-revolution tacho.
    interval_s = float(ticks[-1] - ticks[0]) / clock / (ticks.size - 1)
    if not t_hi > t_lo or (t_hi - t_lo) < MIN_COVERAGE * span_s - 2 * interval_s:
        covered = max(0.0, t_hi - t_lo) / span_s
        raise WindowError(
            f"order tracking: the encoder edges cover only {100 * covered:.0f} % of the "
            "signal's span"
        )

    def revolution_at(t_s: float) -> float:
        at = t_s * clock
        k = int(np.searchsorted(ticks, ticks.dtype.type(math.floor(at)), side="right")) - 1
        k = min(max(k, 0), ticks.size - 2)
        lo, hi = float(ticks[k]), float(ticks[k + 1])
        return (first_edge_index + k + (at - lo) / (hi - lo)) / edges_per_revolution

    rev_lo, rev_hi = revolution_at(t_lo), revolution_at(t_hi)
    return rev_lo, rev_hi, (rev_hi - rev_lo) / (t_hi - t_lo)


def angle_grid(
    first_edge_index: int,
    ticks: np.ndarray,
    counter_clock_hz: float,
    edges_per_revolution: int,
    start_s: float,
    end_s: float,
    samples_per_revolution: float,
    fast_length: bool = False,
) -> AngleGrid:
    """The uniform angle grid over the span [start_s, end_s] that the edges also cover.

    Args:
        first_edge_index: cumulative index of the first edge (its angle is index / edges
            per revolution).
        ticks: counter value of each consecutive edge.
        counter_clock_hz: counter clock [Hz].
        edges_per_revolution: lines x edges per line [-].
        start_s, end_s: the signal's first and last sample instants [s], in the counter's
            time base.
        samples_per_revolution: grid density [1/rev].
        fast_length: end the grid at the longest length whose FFT is fast (a few tenths of
            a percent shorter): a length with a large prime factor (51198 = 2 x 3 x 7 x 23
            x 53) costs several times a 7-smooth one (51030).

    Raises:
        WindowError: edges that do not increase (standstill or reversal), or that cover
            less than ``MIN_COVERAGE`` of the span.
    """
    ticks = _check_edges(ticks)
    rev_lo, rev_hi, mean_speed_hz = _span_revolutions(
        first_edge_index, ticks, counter_clock_hz, edges_per_revolution, start_s, end_s
    )
    spr = samples_per_revolution
    start = math.ceil(rev_lo * spr) / spr
    count = math.floor((rev_hi - start) * spr) + 1
    if fast_length:
        # Not real=True: that gives 5-smooth lengths only (50625 for 51198, a percent
        # shorter), where pocketfft's rFFT is as fast at the 7- and 11-smooth ones (51030).
        count = sp_fft.prev_fast_len(count, real=False)
    if spr > SPARSE_EDGES * edges_per_revolution:
        time_s = _sparse_instants(
            ticks, first_edge_index, edges_per_revolution, start, spr, count, counter_clock_hz
        )
    else:
        time_s = _grid_instants(
            ticks,
            float(first_edge_index),
            float(edges_per_revolution),
            start,
            spr,
            count,
            counter_clock_hz,
        )
    return AngleGrid(spr, start, time_s, float(mean_speed_hz))


#: Grid points an edge interval over which the edges are a tacho's rather than an encoder's:
#: between them the angle is a cubic spline of the edge times, not a straight line.
SPARSE_EDGES = 4


def _sparse_instants(
    ticks: np.ndarray,
    first_edge_index: int,
    edges_per_revolution: int,
    start_revolution: float,
    samples_per_revolution: float,
    count: int,
    counter_clock_hz: float,
) -> np.ndarray:
    """The grid's instants [s] from edges far apart (a tacho of one or a few dozen pulses a
    revolution): the interpolating cubic spline of edge time against edge number. A straight
    line between pulses a revolution apart bends the angle of a shaft that speeds up by
    about (acceleration x interval^2 / 8): on a run-up it moves order 300 by half a radian
    once a revolution, and the spline's error is smaller by the square of the interval."""
    from scipy.interpolate import CubicSpline

    q = (start_revolution + np.arange(count) / samples_per_revolution) * edges_per_revolution
    index = np.arange(ticks.size, dtype=np.float64) + first_edge_index
    if ticks.size < 4:
        return np.interp(q, index, ticks / counter_clock_hz)
    return CubicSpline(index, ticks / counter_clock_hz)(q)


@njit(cache=True, nogil=True)
def _grid_instants(
    ticks: np.ndarray,
    first_edge_index: float,
    edges_per_revolution: float,
    start_revolution: float,
    samples_per_revolution: float,
    count: int,
    counter_clock_hz: float,
) -> np.ndarray:
    """The instant [s] of each of ``count`` grid points: its edge number, its two edges
    by arithmetic (edges are uniform in angle), its instant linear between their times
    (what ``np.interp`` of edge time against edge angle gives, tested; one pass instead of
    six array expressions)."""
    out = np.empty(count)
    last = ticks.size - 2
    for j in range(count):
        q = (start_revolution + j / samples_per_revolution) * edges_per_revolution
        q -= first_edge_index
        k = min(max(math.floor(q), 0), last)
        t0 = float(ticks[k])
        t1 = float(ticks[k + 1])
        out[j] = (t0 + (q - k) * (t1 - t0)) / counter_clock_hz
    return out


def resample(
    grid: AngleGrid, data: np.ndarray, start_s: float, sample_rate_hz: float
) -> np.ndarray:
    """Channels (rows of ``data``, sample i at start_s + i / rate) at the grid's instants,
    shape (channels, grid points): the cubic B-spline interpolant of every channel (one
    compiled pass: :func:`_bspline_resample`)."""
    data = np.atleast_2d(np.asarray(data, dtype=np.float64))
    if data.shape[-1] < 4:
        raise WindowError.at("order tracking: samples", data.shape[-1], "need at least 4")
    position = (grid.time_s - start_s) * sample_rate_hz
    # Rounding can put the last instant a hair past the last sample.
    np.clip(position, 0.0, data.shape[-1] - 1.0, out=position)
    return _bspline_resample(data, position)


#: The cubic B-spline's pole: its interpolation prefilter is 6 / (z + 4 + 1/z).
_POLE = math.sqrt(3.0) - 2.0


@njit(cache=True, nogil=True)  # nogil: a bag's reader thread runs meanwhile
def _bspline_resample(data: np.ndarray, position: np.ndarray) -> np.ndarray:
    """The cubic B-spline interpolant of each row of ``data`` (C, n) at fractional sample
    ``position``s, mirror boundary, shape (C, positions).

    Coefficients: the causal and anticausal recursions with the mirror initial values
    (Unser's, as ``ndimage.spline_filter1d(..., order=3, mode="mirror")``, equal to 1e-12,
    tested); the causal start's sum stops where the pole's powers fall under 1e-18 (ndimage
    sums all n terms of a series that underflows after a few dozen). They are kept
    sample-major, (n, C), so the recursions run over every channel at once and a point's
    four coefficients of all channels lie together. Evaluation: a point's four weights
    computed once for every channel."""
    z = _POLE
    gain = (1.0 - z) * (1.0 - 1.0 / z)
    channels, n = data.shape
    co = np.empty((n, channels))
    z_n_1 = z ** (n - 1)
    for c in range(channels):
        first = data[c, 0] + z_n_1 * data[c, n - 1]
        z_i = z
        for i in range(1, n - 1):
            first += z_i * (data[c, i] + z_n_1 * data[c, n - 1 - i])
            z_i *= z
            if abs(z_i) < 1e-18 and abs(z_n_1) < 1e-18:
                break
        co[0, c] = gain * first / (1.0 - z_n_1 * z_n_1)
    for i in range(1, n):
        for c in range(channels):
            co[i, c] = gain * data[c, i] + z * co[i - 1, c]
    for c in range(channels):
        co[n - 1, c] = (z * co[n - 2, c] + co[n - 1, c]) * z / (z * z - 1.0)
    for i in range(n - 2, -1, -1):
        for c in range(channels):
            co[i, c] = z * (co[i + 1, c] - co[i, c])
    out = np.empty((channels, position.size))
    for j in range(position.size):
        p = position[j]
        i = math.floor(p)
        t = p - i
        t2 = t * t
        t3 = t2 * t
        w0 = (1 - t) ** 3 / 6
        w1 = (3 * t3 - 6 * t2 + 4) / 6
        w2 = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6
        w3 = t3 / 6
        # Mirror about the end samples: index -k is k, index n - 1 + k is n - 1 - k.
        c0, c1, c2, c3 = i - 1, i, i + 1, i + 2
        if c0 < 0:
            c0 = -c0
        if c2 > n - 1:
            c2 = 2 * (n - 1) - c2
        if c3 > n - 1:
            c3 = 2 * (n - 1) - c3
        for c in range(channels):
            out[c, j] = w0 * co[c0, c] + w1 * co[c1, c] + w2 * co[c2, c] + w3 * co[c3, c]
    return out


def order_track(
    data: np.ndarray,
    start_s: float,
    sample_rate_hz: float,
    first_edge_index: int,
    ticks: np.ndarray,
    counter_clock_hz: float,
    edges_per_revolution: int,
    samples_per_revolution: float | None = None,
) -> AngleSignal:
    """Channels sampled uniformly in time, resampled onto a uniform shaft-angle grid.

    Args:
        data: samples, shape (channels, n) or (n,); sample i at start_s + i / rate.
        start_s: time of the first sample [s] in the encoder counter's time base.
        sample_rate_hz: the signal's sample rate [Hz].
        first_edge_index: cumulative index of the first edge (its angle is index / edges
            per revolution).
        ticks: counter value of each consecutive edge.
        counter_clock_hz: counter clock [Hz].
        edges_per_revolution: lines x edges per line [-].
        samples_per_revolution: grid density (default: the mean samples per revolution,
            which keeps the signal's band).

    Raises:
        WindowError: edges that do not increase (standstill or reversal), or that cover
            less than ``MIN_COVERAGE`` of the signal's span.
    """
    data = np.atleast_2d(np.asarray(data, dtype=np.float64))
    end_s = start_s + (data.shape[-1] - 1) / sample_rate_hz
    if samples_per_revolution is None:
        ticks = _check_edges(ticks)
        *_, mean_speed_hz = _span_revolutions(
            first_edge_index, ticks, counter_clock_hz, edges_per_revolution, start_s, end_s
        )
        samples_per_revolution = sample_rate_hz / mean_speed_hz
    grid = angle_grid(
        first_edge_index,
        ticks,
        counter_clock_hz,
        edges_per_revolution,
        start_s,
        end_s,
        samples_per_revolution,
    )
    resampled = resample(grid, data, start_s, sample_rate_hz)
    return AngleSignal(
        grid.samples_per_revolution, grid.start_revolution, resampled, grid.mean_speed_hz
    )


def order_amplitudes(
    sig: AngleSignal, orders: np.ndarray | list[float], channel: int = 0
) -> ToneFit:
    """Amplitudes of a channel at exact orders of the shaft (tones per revolution)."""
    return tone_amplitudes(sig.data[channel], sig.samples_per_revolution, orders)
