"""The judged spectra a viewer draws: per central member and direction, the spectrum the
analyser judged that member's lines on, and those lines with their classes and causes.

A live plot wants more than amplitudes. It wants each judged line where it sits on the
spectrum, coloured by what the analysis made of it: excited as the law says (tuning), excited
against it (gear errors), suppressed as it says, or missing. :class:`MemberSpectrum` carries the
lines as records and also as marks on the spectrum's own bins, one array per mark class that
holds the spectrum's level (dB) at the line's bin and its two neighbours and NaN elsewhere.
Foxglove's Plot pairs the arrays of one message by index against one x-axis array, so marks on
the spectrum's own axis are the form it can colour (docs/foxglove.md).

Rotation of both suns is read from the input shaft (``SHAFT_OF``): their rotational spectra are
one spectrum, each with its own member's lines. A rotational line judged from the torque sensor
(where the encoder's floor could not tell) is marked on the encoder's spectrum at its frequency;
its record names the channel and unit its amplitude is in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_ros.dsp.analysis import (
    SHAFT_OF,
    Entry,
    WindowResult,
    rotational_unit,
    translational_channel,
)
from planetary_ros.dsp.causes import Cause
from planetary_ros.dsp.spectrum import energy_band_hz
from planetary_ros.tuning_class import Direction

#: The mark classes, in the order messages carry their arrays. "undecided": the line's class
#: is indeterminate, or the law does not predict it.
MARKS = ("tuning", "error", "suppressed", "missing", "undecided")
_MARK_OF = {
    Cause.TUNING: "tuning",
    Cause.ERROR: "error",
    Cause.SUPPRESSED: "suppressed",
    Cause.MISSING: "missing",
}
#: Levels are dB re 1 unit; an empty bin reads this rather than -inf (a plot's autoscale
#: would go with it).
FLOOR_DB = -300.0


@dataclass(frozen=True)
class JudgedLine:
    """One judged line of a member in one direction (a ``SpectrumLine`` message holds
    these fields under these names).

    Attributes:
        stage, harmonic: the mesh family (1-based) and harmonic order l.
        frequency_hz: where the line was read [Hz] (translation: the stronger of
            l f_m + f_c and |l f_m - f_c|).
        amplitude: its fitted peak amplitude, in ``unit`` of ``channel``.
        amplitude_db: 20 log10(amplitude / 1 unit) [dB].
        snr_db: against the local floor [dB].
        measured, predicted: classes ("TE", "RS", "T?", ...; predicted "" where not predicted).
        cause: "tuning", "error", "suppressed", "missing", "indeterminate", "" (not predicted).
        mark: which mark array carries it (:data:`MARKS`).
    """

    stage: int
    harmonic: int
    frequency_hz: float
    amplitude: float
    amplitude_db: float
    unit: str
    channel: str
    snr_db: float
    measured: str
    predicted: str
    cause: str
    mark: str


@dataclass(frozen=True)
class MemberSpectrum:
    """The spectrum one member's lines in one direction were judged on, to ``max_hz``.

    Attributes:
        member, direction, channel, unit: whose motion, which way, from which signal, and
            the unit of ``amplitude`` (m/s^2, or rad/s^2 for an encoder's angular acceleration).
        frequency_start_hz, frequency_step_hz: bin i is at start + i * step [Hz].
        amplitude: peak amplitude per bin.
        window: the window function.
        order_tracked: the bins are the order-tracked window's (uniform in orders of the input
            shaft, scaled to Hz at the window's mean speed).
        speed_hz: the window's mean input speed [Hz].
        lines: the member's judged lines in this direction.
    """

    member: str
    direction: Direction
    channel: str
    unit: str
    frequency_start_hz: float
    frequency_step_hz: float
    amplitude: np.ndarray
    window: str
    order_tracked: bool
    speed_hz: float
    lines: tuple[JudgedLine, ...]

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.frequency_start_hz + self.frequency_step_hz * np.arange(self.amplitude.size)

    @property
    def amplitude_db(self) -> np.ndarray:
        return level_db(self.amplitude)

    def marks_db(self, db: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Per mark class: the spectrum's level at each such line's bin and its neighbours
        (a short cap on the peak), NaN elsewhere; lines beyond the band leave no mark.
        ``db``: :attr:`amplitude_db` where the caller has it already."""
        db = self.amplitude_db if db is None else db
        out = {m: np.full(db.shape, np.nan, dtype=np.float32) for m in MARKS}
        for line in self.lines:
            i = round((line.frequency_hz - self.frequency_start_hz) / self.frequency_step_hz)
            if 0 <= i < db.size:
                sl = slice(max(i - 1, 0), min(i + 2, db.size))
                out[line.mark][sl] = db[sl]
        return out


def level_db(amplitude: np.ndarray | float) -> np.ndarray:
    """20 log10(amplitude / 1 unit) [dB], :data:`FLOOR_DB` where the amplitude is 0."""
    a = np.asarray(amplitude, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.maximum(20 * np.log10(a), FLOOR_DB).astype(np.float32)


def mark_of(cause: Cause | str | None) -> str:
    """The mark class of a cause (a Cause or its text; "" and None: undecided), the one
    mapping every picture colours by."""
    return _MARK_OF.get(cause, "undecided") if cause else "undecided"


def _line(e: Entry, direction: Direction) -> JudgedLine:
    j = e.judgement(direction)
    level, amplitude = j.line, j.line.amplitude
    return JudgedLine(
        stage=e.stage,
        harmonic=e.harmonic,
        frequency_hz=level.frequency_hz,
        amplitude=amplitude,
        amplitude_db=float(level_db(amplitude)) if math.isfinite(amplitude) else math.nan,
        unit="m/s^2" if direction is Direction.TRANSLATIONAL else rotational_unit(j.channel),
        channel=j.channel,
        snr_db=level.snr_db,
        measured=str(j.measured),
        predicted=str(j.predicted or ""),
        cause=str(j.cause or ""),
        mark=mark_of(j.cause),
    )


def member_spectra(
    result: WindowResult, members: tuple[str, ...], max_hz: float
) -> list[MemberSpectrum]:
    """Each member's translational and rotational spectrum with its judged lines, to
    ``max_hz`` (the lines beyond it are left out with the bins), from a result analysed
    with ``keep_spectra``; a direction whose signal the window lacks (no encoder: no
    rotation) is left out."""
    out = []
    for member in members:
        entries = [e for e in result.entries if e.member == member]
        for direction, channel in (
            (Direction.TRANSLATIONAL, translational_channel(member)),
            (Direction.ROTATIONAL, f"{SHAFT_OF[member]}_encoder"),
        ):
            spec = result.spectra.get(channel)
            if spec is None:
                continue
            # From bin 1: the mean is removed, and a differentiated spectrum's 0 Hz is 0 (a
            # plot's autoscale would follow its level down to the floor).
            keep = int((max_hz - spec.frequency_start_hz) / spec.frequency_step_hz) + 1
            lines = [_line(e, direction) for e in entries]
            top_hz = spec.frequency_start_hz + (min(keep, spec.amplitude.size) - 1) * (
                spec.frequency_step_hz
            )
            out.append(
                MemberSpectrum(
                    member=member,
                    direction=direction,
                    channel=channel,
                    unit="m/s^2" if direction is Direction.TRANSLATIONAL else "rad/s^2",
                    frequency_start_hz=spec.frequency_start_hz + spec.frequency_step_hz,
                    frequency_step_hz=spec.frequency_step_hz,
                    amplitude=np.asarray(spec.amplitude[1:keep], dtype=np.float32),
                    window=spec.window,
                    order_tracked=result.order_tracked,
                    speed_hz=result.measured_input_hz,
                    lines=tuple(ln for ln in lines if ln.frequency_hz <= top_hz),
                )
            )
    return out


#: A shown band ends this far past the highest judged line or the 99 % power frequency.
BAND_MARGIN = 1.05
#: Share of a signal's power a shown band holds at least.
POWER_SHARE = 0.99


def shown_band_hz(result: WindowResult, specs: list[MemberSpectrum], nyquist_hz: float) -> float:
    """The band a window's spectra are shown over, in the PNGs and the live spectra alike:
    past the highest judged line and past where 99 % of each accelerometer's (and a
    member's own angle's) power lies, to Nyquist at most. The encoder's angular
    acceleration is left out of the power rule: its quantisation floor rises as f^2 to
    Nyquist. (At 12.8 kHz the rig's strongest line, 9 f_m1 - f_c1 at 5988 Hz, lies above
    the analysed band, 0.4 of the rate: a spectrum cut there hides most of the power.)"""
    top = max((line.frequency_hz for s in specs for line in s.lines), default=0.0)
    for name, spec in result.spectra.items():
        if name.endswith("_acc_x") or name.endswith("_theta"):
            f = spec.frequency_start_hz + spec.frequency_step_hz * np.arange(spec.amplitude.size)
            top = max(top, energy_band_hz(f[1:], spec.amplitude[1:], POWER_SHARE))
    return min(BAND_MARGIN * top, nyquist_hz)
