"""The rig's virtual sensors (the paper's Figs. 13-14): what each channel measures and how.

- Accelerometers on the bearing seats of both suns and of the output carrier, x and y in
  the fixed frame. Housing model: each seat is a mass-spring-damper per axis (mass
  ``housing_mass_kg``, natural frequency ``housing_frequency_hz``, damping ratio
  ``housing_damping_ratio``) driven by the force the member's bearing transmits,
  k_b u + c_b du/dt; the sensor reads the seat's acceleration. The seat does not feed back
  on the gears (the housing is far heavier than the bearing forces can move).
- Encoders on the input (sun 1) and output (last carrier) shafts: edge timestamps of a
  ``lines``-line encoder with ``edges_per_line`` edges per line, quantised to a
  ``counter_clock_hz`` counter (the time-interval method of real rigs).
- Input torque: the motor's torque on the input shaft. Output torque: the load shaft's.
- Reference channels: every central member's x, y and theta, straight from the model.

Every sampled channel is low-pass filtered at the model's internal rate (8th-order
Butterworth at 0.4 of the output rate, state carried across blocks) and then decimated:
the state is never sampled directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_ros.gears.errors import ModelError

#: The integrators (gears.dynamics.integrate_block): fixed RK4 steps, or RK4 steps that
#: also end on every mesh-stiffness switching instant (docs/model.md, "Integrators").
INTEGRATORS = ("rk4", "rk4-switch")


def check_integrator(name: str, where: str = "integrator") -> None:
    """Refuse an integrator not in :data:`INTEGRATORS`, naming ``where`` it was given.

    Raises:
        ModelError: ``where: 'name': must be one of rk4, rk4-switch``.
    """
    if name not in INTEGRATORS:
        raise ModelError.at(where, name, f"must be one of {', '.join(INTEGRATORS)}")


#: The fastest DAQ the model stands in for [Hz]: vibration DAQs sample at up to 204.8 kHz; a
#: rate above this is a typing error, not a test setup.
MAX_SAMPLE_RATE_HZ = 1e6


def check_sample_rate(rate_hz: float, where: str = "sample_rate_hz") -> None:
    """Refuse a DAQ rate outside (0, :data:`MAX_SAMPLE_RATE_HZ`] Hz: the one range of a
    sample rate (whether a rate carries the analysed lines is the run request's rule).

    Raises:
        ModelError: naming ``where`` and the rate.
    """
    if not 0 < rate_hz <= MAX_SAMPLE_RATE_HZ:
        raise ModelError.at(where, rate_hz, f"must be in (0, {MAX_SAMPLE_RATE_HZ:g}] Hz")


@dataclass(frozen=True)
class SensorConfig:
    """Sensor and DAQ settings.

    Attributes:
        sample_rate_hz: DAQ output rate [Hz].
        substeps: integrator steps per output sample [-] (internal rate = substeps x rate).
        integrator: "rk4" (fixed steps) or "rk4-switch" (each step also cut at every
            mesh-stiffness switching instant; docs/model.md, "Integrators").
        encoder_lines: encoder lines per revolution [-].
        edges_per_line: 4 = quadrature x4 decoding [-].
        counter_clock_hz: edge timestamp counter [Hz].
        housing_mass_kg, housing_frequency_hz, housing_damping_ratio: bearing-seat model.
        anti_alias_fraction: filter corner as a fraction of the output rate [-].
        accel_noise_m_s2, torque_noise_nm: white sensor noise, rms per sample (0: off).
        encoder_jitter_s: rms timing jitter of each edge before quantisation (0: off).
        noise_seed: seed of all sensor noise (each channel its own stream, so the noise
            does not depend on how the run is cut into blocks).
    """

    sample_rate_hz: float = 25600.0
    substeps: int = 2
    integrator: str = "rk4-switch"
    encoder_lines: int = 1024
    edges_per_line: int = 4
    counter_clock_hz: float = 80e6
    housing_mass_kg: float = 15.0
    housing_frequency_hz: float = 6000.0
    housing_damping_ratio: float = 0.05
    anti_alias_fraction: float = 0.4
    accel_noise_m_s2: float = 0.0
    torque_noise_nm: float = 0.0
    encoder_jitter_s: float = 0.0
    noise_seed: int = 0

    def __post_init__(self) -> None:
        check_sample_rate(self.sample_rate_hz)
        if self.substeps < 1:
            raise ModelError.at("substeps", self.substeps, "must be >= 1")
        check_integrator(self.integrator)
        if self.encoder_lines < 1:
            raise ModelError.at("encoder_lines", self.encoder_lines, "must be >= 1")
        if self.edges_per_line not in (1, 2, 4):
            raise ModelError.at("edges_per_line", self.edges_per_line, "must be 1, 2 or 4")
        if not self.counter_clock_hz > 0:
            raise ModelError.at("counter_clock_hz", self.counter_clock_hz, "must be > 0")
        for key in ("accel_noise_m_s2", "torque_noise_nm", "encoder_jitter_s"):
            if getattr(self, key) < 0:
                raise ModelError.at(key, getattr(self, key), "must be >= 0")
        if not 0 < self.anti_alias_fraction < 0.5:
            raise ModelError.at(
                "anti_alias_fraction", self.anti_alias_fraction, "must be in (0, 0.5)"
            )

    @property
    def internal_rate_hz(self) -> float:
        return self.sample_rate_hz * self.substeps


@dataclass(frozen=True)
class Channel:
    """One sampled output channel."""

    name: str
    unit: str
    quantity: str


def anti_alias_sos(cfg: SensorConfig) -> np.ndarray:
    """The decimation filter at the internal rate (identity when substeps == 1)."""
    from scipy import signal  # here: scipy.signal costs every process that imports us a second

    if cfg.substeps == 1:
        return np.array([[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]])
    return signal.butter(
        8, cfg.anti_alias_fraction * cfg.sample_rate_hz, fs=cfg.internal_rate_hz, output="sos"
    )


def housing_sos(cfg: SensorConfig) -> np.ndarray:
    """Seat acceleration per transmitted force, H(s) = s^2 / (m s^2 + c s + k), at the
    internal rate.

    First-order-hold discretisation (the force is piecewise linear between steps), then
    scaled to the continuous gain at 1 kHz: the FOH shape matches H within 0.01 dB from
    100 Hz to 5 kHz but carries a constant 0.4 dB offset for this biproper H, which the
    scale removes. (A bilinear transform errs by 0.35 dB at 3.3 kHz, prewarped at the
    resonance by -0.8 dB everywhere below it.)
    """
    from scipy import signal

    wn = 2 * math.pi * cfg.housing_frequency_hz
    m = cfg.housing_mass_kg
    b, a = [1.0 / m, 0.0, 0.0], [1.0, 2 * cfg.housing_damping_ratio * wn, wn * wn]
    bd, ad, _ = signal.cont2discrete((b, a), 1.0 / cfg.internal_rate_hz, method="foh")
    bd = np.squeeze(bd)
    w_ref = 2 * math.pi * 1000.0
    h_cont = abs(np.polyval(b, 1j * w_ref) / np.polyval(a, 1j * w_ref))
    _, h_disc = signal.freqz(bd, ad, worN=[1000.0], fs=cfg.internal_rate_hz)
    return signal.tf2sos(bd * h_cont / abs(h_disc[0]), ad)


class StreamFilter:
    """A cascade of second-order sections over many channels, its state kept between calls."""

    def __init__(self, sos: np.ndarray, channels: int) -> None:
        from scipy.signal import sosfilt

        self._sosfilt = sosfilt
        self.sos = np.asarray(sos, dtype=np.float64)
        self.zi = np.zeros((self.sos.shape[0], channels, 2))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Filter ``x`` of shape (channels, samples)."""
        y, self.zi = self._sosfilt(self.sos, x, axis=1, zi=self.zi)
        return y


@dataclass
class EncoderEdges:
    """Edges of one shaft encoder within a block's counter window.

    Attributes:
        shaft: shaft name.
        first_edge_index: cumulative index of the first edge.
        ticks: counter value of each edge (uint64), all in [window_start, window_end).
        window_start_ticks, window_end_ticks: the counter window the block covers; the next
            block's window starts where this one ends.
    """

    shaft: str
    first_edge_index: int
    ticks: np.ndarray
    window_start_ticks: int = 0
    window_end_ticks: int = 0


class EncoderModel:
    """Edge times of a shaft from its absolute angle at the internal rate.

    The shaft's absolute angle is its nominal turn plus the model's vibration angle. Edge
    n sits at angle n * pitch; its time is found by linear interpolation between internal
    samples (the error, about theta'' dt^2 / 8, is orders below the counter's quantisation)
    and latched by the counter clock (floor, as a counter does). A block's window is
    [previous end, floor(t_end * clock)): an edge latched at the window's end tick belongs to
    the next block, so every edge lies in exactly one window and windows join.
    """

    def __init__(
        self,
        shaft: str,
        speed_hz: float,
        cfg: SensorConfig,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.shaft = shaft
        self.jitter_s = cfg.encoder_jitter_s
        self.rng = rng
        self.omega = 2 * math.pi * speed_hz
        self.pitch = 2 * math.pi / (cfg.encoder_lines * cfg.edges_per_line)
        self.clock = cfg.counter_clock_hz
        self._last_t: float | None = None
        self._last_angle = 0.0
        self._next_edge: int | None = None
        self._pending = np.zeros(0, dtype=np.uint64)  # latched at or after the last window end
        self._pending_first = 0
        self._window_end: int | None = None

    def edges(
        self, t: np.ndarray, vibration_rad: np.ndarray, tau: np.ndarray | None = None
    ) -> EncoderEdges:
        """Edges latched in the window that ends at ``t[-1]``; ``tau`` is the nominal-time
        clock at ``t`` (default ``t``: constant speed)."""
        angle = self.omega * (t if tau is None else tau) + vibration_rad
        if self._last_t is None:
            self._window_end = math.floor(t[0] * self.clock)
        else:
            t = np.concatenate(([self._last_t], t))
            angle = np.concatenate(([self._last_angle], angle))
        if self._next_edge is None:
            self._next_edge = math.ceil(angle[0] / self.pitch)
            self._pending_first = self._next_edge
        last = math.floor(angle[-1] / self.pitch)
        new = np.zeros(0, dtype=np.uint64)
        if last >= self._next_edge:
            targets = np.arange(self._next_edge, last + 1, dtype=np.float64) * self.pitch
            i = np.clip(np.searchsorted(angle, targets, side="left"), 1, angle.size - 1)
            a0, a1 = angle[i - 1], angle[i]
            frac = (targets - a0) / (a1 - a0)
            times = t[i - 1] + frac * (t[i] - t[i - 1])
            if self.jitter_s > 0 and self.rng is not None:
                times = times + self.jitter_s * self.rng.standard_normal(times.size)
            new = np.floor(times * self.clock).astype(np.uint64)
            self._next_edge = last + 1
        ticks = np.concatenate((self._pending, new))
        start = self._window_end
        end = math.floor(float(t[-1]) * self.clock)
        inside = int(np.searchsorted(ticks, np.uint64(end), side="left"))
        block = EncoderEdges(self.shaft, self._pending_first, ticks[:inside], start, end)
        self._pending = ticks[inside:]
        self._pending_first += inside
        self._window_end = end
        self._last_t = float(t[-1])
        self._last_angle = float(angle[-1])
        return block
