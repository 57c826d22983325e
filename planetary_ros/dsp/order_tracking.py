"""Computed order tracking: signals resampled to shaft angle with the encoder.

Real drives wobble by 0.2-1 %: a mesh harmonic then smears over many FFT bins, and a
fixed-frequency reading loses 6-19 dB (../shared/notes/dsp-facts.md). With fixed gear
ratios every mesh harmonic is a fixed order of the input shaft (e.g. the rig's first mesh
is order 77 * 27 / 104 = 19.99 of sun 1). So the signal is read at uniform steps of shaft
angle, where harmonics are pure tones again at their exact orders.

The encoder's edges are uniform in angle, so the time at which the shaft passes each point
of a uniform angle grid is an interpolation of edge time against edge number (linear:
edges come every few microseconds, hundreds per period of the highest analysed harmonic).
The signal, uniform in time, is then evaluated at those instants by cubic B-spline
interpolation (``scipy.ndimage``'s recursive prefilter, then four weights a point, shared
by every channel: :func:`bspline_matrix`), the same interpolating cubic spline as
``CubicSpline`` on a uniform grid at a fraction of the cost: nothing is fitted on the
non-uniform side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse

from planetary_ros.dsp.harmonics import ToneFit, tone_amplitudes
from planetary_ros.dsp.torsional import edge_times
from planetary_ros.errors import InputError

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
        InputError: edges that do not increase (standstill or reversal), or that cover
            less than ``MIN_COVERAGE`` of the signal's span.
    """
    data = np.atleast_2d(np.asarray(data, dtype=np.float64))
    ticks = np.asarray(ticks, dtype=np.int64)
    if ticks.size < 2 or np.any(np.diff(ticks) <= 0):
        raise InputError(
            "order tracking: the encoder edges do not increase (standstill or reversal)"
        )
    n = data.shape[-1]
    t_edges = edge_times(ticks, counter_clock_hz)
    t_lo = max(start_s, float(t_edges[0]))
    t_hi = min(start_s + (n - 1) / sample_rate_hz, float(t_edges[-1]))
    span_s = (n - 1) / sample_rate_hz
    if not t_hi > t_lo or (t_hi - t_lo) < MIN_COVERAGE * span_s:
        covered = max(0.0, t_hi - t_lo) / span_s
        raise InputError(
            f"order tracking: the encoder edges cover only {100 * covered:.0f} % of the "
            "signal's span"
        )
    rev_edges = (first_edge_index + np.arange(ticks.size)) / edges_per_revolution
    rev_lo, rev_hi = np.interp([t_lo, t_hi], t_edges, rev_edges)
    mean_speed_hz = float((rev_hi - rev_lo) / (t_hi - t_lo))
    if samples_per_revolution is None:
        samples_per_revolution = sample_rate_hz / mean_speed_hz
    start = math.ceil(rev_lo * samples_per_revolution) / samples_per_revolution
    count = math.floor((rev_hi - start) * samples_per_revolution) + 1
    grid = start + np.arange(count) / samples_per_revolution
    # Fractional sample positions of the grid's instants; the B-spline coefficients of every
    # channel come from one prefilter pass.
    position = (np.interp(grid, rev_edges, t_edges) - start_s) * sample_rate_hz
    coefficients = ndimage.spline_filter1d(data, order=3, axis=-1, mode="mirror")
    resampled = (bspline_matrix(position, n) @ coefficients.T).T
    return AngleSignal(samples_per_revolution, start, resampled, mean_speed_hz)


def bspline_matrix(position: np.ndarray, n: int) -> sparse.csr_array:
    """The cubic B-spline evaluation at fractional sample ``position``s of a signal of ``n``
    samples as a sparse matrix (positions x n, four weights a row), mirror boundary as
    ``ndimage.map_coordinates(..., order=3, mode="mirror", prefilter=False)``: one matrix
    for every channel (the weights depend on the positions only), so the evaluation is a
    sparse product instead of a call per channel (4x faster on the rig's 8 channels)."""
    i = np.floor(position).astype(np.int64)
    t = position - i
    t2, t3 = t * t, t * t * t
    weights = np.stack(
        [(1 - t) ** 3 / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6],
        axis=1,
    )
    cols = i[:, None] + np.arange(-1, 3)[None, :]
    # Mirror about the end samples (positions lie in [0, n - 1], so only a neighbour of an
    # end falls outside): index -k is k, index n - 1 + k is n - 1 - k.
    cols = np.where(cols < 0, -cols, cols)
    cols = np.where(cols > n - 1, 2 * (n - 1) - cols, cols)
    # Straight to CSR: four entries a row, in order.
    indptr = np.arange(0, 4 * position.size + 1, 4)
    return sparse.csr_array((weights.ravel(), cols.ravel(), indptr), shape=(position.size, n))


def order_amplitudes(
    sig: AngleSignal, orders: np.ndarray | list[float], channel: int = 0
) -> ToneFit:
    """Amplitudes of a channel at exact orders of the shaft (tones per revolution)."""
    return tone_amplitudes(sig.data[channel], sig.samples_per_revolution, orders)
