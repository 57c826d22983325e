"""Offline tuning analysis of one window of rig signals: which mesh harmonics excite the
central members' translation and rotation, judged from the signals, then held against the
predicted law.

Translation is read from a member's housing accelerometer (x), at both fixed-frame lines of
each harmonic, l f_m + f_c and |l f_m - f_c|, whichever is stronger (the analyser does not
ask the law which side to look at). Rotation is read from the torsional vibration of the
shaft that carries the member, from its encoder's edge times. Frequencies come from the rig
description scaled by the speed the input encoder measured.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from planetary_ros.dsp.causes import Cause, cause_of, count, depths_db
from planetary_ros.dsp.channels import (
    SHAFT_OF,
    TORQUE_OF,
    rotational_quantity,
    rotational_unit,
    translational_channel,
)
from planetary_ros.dsp.classify import (
    LineLevel,
    LineState,
    Thresholds,
    classify_channel,
    robust_floors,
)
from planetary_ros.dsp.errors import SignalError
from planetary_ros.dsp.harmonics import tone_amplitudes
from planetary_ros.dsp.lines import RigLines, StageLines, judged_harmonics
from planetary_ros.dsp.order_tracking import angle_grid, resample
from planetary_ros.dsp.settings import DEFAULT, MEMBERS, AnalysisSettings
from planetary_ros.dsp.spectrum import AmplitudeSpectrum, amplitude_spectrum
from planetary_ros.dsp.torsional import TorsionalSignal, quantisation_floor_rad, torsional_vibration
from planetary_ros.dsp.verdict import Observation, StageVerdict, Verdict, VerdictSettings, judge
from planetary_ros.tuning_class import Direction, PredictedLaw, TuningClass

__all__ = [
    "MEMBERS",
    "Encoder",
    "Entry",
    "Judgement",
    "RigLines",
    "StageLines",
    "WindowResult",
    "analyse_window",
    "compare",
    "judged_channels",
    "rotational_unit",
    "translational_channel",
]

#: Smallest level worth calling vibration, per quantity (used only when a channel shows no
#: detected line at all).
SIGNIFICANCE = {"acceleration": 1e-4, "angular_acceleration": 1e-2, "torque": 1e-3}
#: Resolution of a clean numerical channel (a real sensor's floor is far above).
RESOLUTION = {"acceleration": 1e-9, "torque": 1e-9}


def judged_channels(members: tuple[str, ...]) -> tuple[str, ...]:
    """The sampled channels a judgement of ``members`` reads: their accelerometers and the
    torque sensors on their shafts (the encoders come as edges, not samples)."""
    torques = [TORQUE_OF[s] for s in dict.fromkeys(SHAFT_OF[m] for m in members) if s in TORQUE_OF]
    return tuple(translational_channel(m) for m in members) + tuple(torques)


@dataclass(frozen=True)
class Encoder:
    """One shaft encoder's edges over the window."""

    first_edge_index: int
    ticks: np.ndarray
    counter_clock_hz: float
    edges_per_revolution: int


@dataclass(frozen=True)
class Judgement:
    """One direction of one (mesh family, harmonic, member): the class the signals show, the
    channel and line it was read from, and, once held against the law (:func:`compare`), the
    law's class, the cause and the depth.

    A direction is judged as a whole, so code about "a direction" takes one of these instead
    of picking a field of each kind by name. It is frozen so that an analysed window keeps its
    measurement while a comparison builds its own."""

    measured: TuningClass
    #: The channel the class was read from ("" where the window has none: no encoder).
    channel: str
    line: LineLevel
    #: The law's class; None where no law was compared or it does not cover the harmonic.
    predicted: TuningClass | None = None
    cause: Cause | None = None
    #: dB under the family's tuning-excited lines in the same channel (dsp.causes); None
    #: where the channel has none, or no law was compared.
    depth_db: float | None = None
    #: A translational judgement's two fixed-frame lines (l f_m + f_c, |l f_m - f_c|), of
    #: which ``line`` is the stronger; None for rotation, which has no carrier sideband.
    sidebands: tuple[LineLevel, LineLevel] | None = None

    @classmethod
    def of_line(
        cls,
        direction: Direction,
        channel: str,
        line: LineLevel,
        sidebands: tuple[LineLevel, LineLevel] | None = None,
    ) -> Judgement:
        """The measured judgement of ``line``: its class in ``direction``, not yet compared."""
        return cls(
            TuningClass.of(direction, line.state.excited), channel, line, sidebands=sidebands
        )

    @property
    def sideband_db(self) -> float | None:
        """How far the upper sideband stands over the lower [dB] (the sign says which side
        the line is on); None without two measured sidebands."""
        if self.sidebands is None:
            return None
        up, low = (ln.amplitude for ln in self.sidebands)
        if not (up > 0 and low > 0):
            return None
        return 20 * float(np.log10(up / low))

    def held_against(
        self, predicted: TuningClass | None, sidebands: frozenset[int] = frozenset()
    ) -> Judgement:
        """This measurement with the law's class and the cause they make (the depth waits
        for every line of the channel: :func:`compare`); ``sidebands``: the side(s) the law
        puts a translational excitation on (:func:`planetary_ros.dsp.causes.cause_of`)."""
        cause = cause_of(self.measured, predicted, sidebands, self.sideband_db)
        return self._with(predicted, cause, None)

    def _with(
        self, predicted: TuningClass | None, cause: Cause | None, depth_db: float | None
    ) -> Judgement:
        # The constructor, not dataclasses.replace: a window compares a hundred of these,
        # and replace costs several times as much.
        return Judgement(
            self.measured, self.channel, self.line, predicted, cause, depth_db, self.sidebands
        )

    @property
    def agrees(self) -> bool:
        """Indeterminate (neither agrees nor disagrees), or the class the law predicts."""
        return not self.measured.determinate or self.measured == self.predicted


@dataclass(frozen=True)
class Entry:
    """One (mesh family, harmonic, member): its translational and rotational judgement.
    Frozen: an analysis builds it measured, a comparison builds a compared one beside it."""

    stage: int
    harmonic: int
    member: str
    translational: Judgement
    rotational: Judgement
    #: Every determinate class is the predicted one (:func:`compare`; True where the law
    #: does not cover the harmonic, False before any law is compared).
    agree: bool = False

    def judgement(self, direction: Direction) -> Judgement:
        """The judgement of ``direction``."""
        return self.translational if direction == Direction.TRANSLATIONAL else self.rotational

    def judgements(self) -> tuple[tuple[Direction, Judgement], tuple[Direction, Judgement]]:
        """(direction, judgement), translational then rotational."""
        t, r = Direction.TRANSLATIONAL, Direction.ROTATIONAL
        return (t, self.translational), (r, self.rotational)

    def to_dict(self) -> dict[str, object]:
        def num(x: float | None) -> float | None:  # JSON has no NaN: unmeasured is null
            return None if x is None or x != x else x

        t, r = self.translational, self.rotational
        return {
            "stage": self.stage,
            "harmonic": self.harmonic,
            "member": self.member,
            "translational": str(t.measured),
            "rotational": str(r.measured),
            "predicted_translational": str(t.predicted or ""),
            "predicted_rotational": str(r.predicted or ""),
            "agree": self.agree,
            "translational_cause": str(t.cause or ""),
            "rotational_cause": str(r.cause or ""),
            "translational_depth_db": num(t.depth_db),
            "rotational_depth_db": num(r.depth_db),
            "translational_channel": t.channel,
            "rotational_channel": r.channel,
            "translational_frequency_hz": num(t.line.frequency_hz),
            "translational_amplitude": num(t.line.amplitude),
            "translational_snr_db": num(t.line.snr_db),
            "translational_sideband_db": num(t.sideband_db),
            "rotational_frequency_hz": num(r.line.frequency_hz),
            "rotational_amplitude": num(r.line.amplitude),
            "rotational_snr_db": num(r.line.snr_db),
        }


@dataclass
class WindowResult:
    """The analysis of one window."""

    entries: list[Entry] = field(default_factory=list)
    measured_input_hz: float = 0.0
    #: Further accelerometers read at the translational lines (l f_m + f_c, |l f_m - f_c|
    #: for each stage and harmonic in turn), for display.
    channel_levels: dict[str, list[LineLevel]] = field(default_factory=dict)
    #: The verdict on the law per stage and direction (in the result :func:`compare` gives).
    verdicts: list[StageVerdict] = field(default_factory=list)
    #: Every rotational channel's judged lines, by (stage, harmonic): the verdict weighs
    #: them all, while an entry shows the one its class came from.
    rotation_levels: dict[str, dict[tuple[int, int], LineLevel]] = field(default_factory=dict)
    #: The spectrum each channel was judged on (``keep_spectra``), in Hz and the judged
    #: quantity's unit: accelerometers in m/s^2, ``<shaft>_encoder`` as angular acceleration
    #: (rad/s^2), torque in N m. Order-tracked windows give it on the tracked grid, its
    #: bins uniform in orders and scaled to Hz at the window's mean speed.
    spectra: dict[str, AmplitudeSpectrum] = field(default_factory=dict)
    #: Whether the window was order-tracked (the spectra are then of the tracked signals).
    order_tracked: bool = False
    #: The analysed band's edge [Hz]: a line above it is not judged (0: not analysed).
    band_edge_hz: float = 0.0

    def observations(self) -> list[Observation]:
        """Every judged line of every channel, once (the verdict's evidence)."""
        out: dict[tuple[int, int, str, str, int], Observation] = {}
        for e in self.entries:
            t, r = e.translational, e.rotational
            # Both sidebands where they were read: the side a line is on is evidence too.
            for side, line in zip((1, -1), t.sidebands or (), strict=False):
                key = (e.stage, e.harmonic, Direction.TRANSLATIONAL, t.channel)
                out[*key, side] = Observation(*key, line, SIGNIFICANCE["acceleration"], side)
            if r.channel and r.channel not in self.rotation_levels:
                key = (e.stage, e.harmonic, Direction.ROTATIONAL, r.channel)
                out[*key, 0] = Observation(*key, r.line, _significance(key[3]))
        for channel, levels in self.rotation_levels.items():
            for (stage, harmonic), line in levels.items():
                key = (stage, harmonic, Direction.ROTATIONAL, channel)
                out[*key, 0] = Observation(*key, line, _significance(channel))
        return list(out.values())

    @property
    def all_agree(self) -> bool:
        return bool(self.entries) and all(e.agree for e in self.entries)

    @property
    def disagreements(self) -> int:
        return sum(not e.agree for e in self.entries)

    @property
    def causes(self) -> list[Cause | None]:
        """Every judged class's cause, translational then rotational, entry by entry."""
        return [j.cause for e in self.entries for _, j in e.judgements()]

    def verdict_json(self) -> dict[str, object]:
        """Causes and verdicts as ``analyse --json`` and ``compare --json`` give them."""
        return {
            "causes": count(self.causes),
            "verdict": [v.to_dict() for v in self.verdicts],
            "run_verdict": str(self.verdict or ""),
        }

    @property
    def verdict(self) -> Verdict | None:
        """The run's verdict in one word: contradicted if any stage and direction is,
        confirmed if all are, else inconclusive (None: no law compared)."""
        if not self.verdicts:
            return None
        got = {v.verdict for v in self.verdicts}
        if Verdict.CONTRADICTED in got:
            return Verdict.CONTRADICTED
        return Verdict.CONFIRMED if got == {Verdict.CONFIRMED} else Verdict.INCONCLUSIVE

    @property
    def indeterminate(self) -> int:
        return sum(not j.measured.determinate for e in self.entries for _, j in e.judgements())


@dataclass(frozen=True)
class _Family:
    """Harmonic ``harmonic`` of stage ``stage``'s mesh frequency."""

    stage: int
    harmonic: int
    lines: StageLines


def _families(rig: RigLines, harmonics: tuple[int, ...]) -> list[_Family]:
    return [
        _Family(i + 1, h, st)
        for i, (st, top) in enumerate(zip(rig.stages, harmonics, strict=True))
        for h in range(1, top + 1)
    ]


@dataclass(frozen=True)
class _Channels:
    """Signals to judge at a set of lines: rows of ``x`` at rate ``rate`` (per second, or per
    revolution when order-tracked), the lines in the same unit, ``hz_per_unit`` turning them
    into Hz, and the channel's resolution (its sensor's floor)."""

    x: np.ndarray
    rate: float
    lines: list[float]
    hz_per_unit: float
    resolution: float


def _judge(
    channels: _Channels,
    quantity: str,
    thresholds: Thresholds,
    edge_hz: float,
    differentiate: int = 0,
    keep: tuple[dict[str, AmplitudeSpectrum], list[str]] | None = None,
) -> list[list[LineLevel]]:
    """Decide the lines of each channel (row): one tone fit, one spectrum and one choice of
    floor bins for them all. ``differentiate`` = 2 turns an angle into an angular
    acceleration (amplitudes and floors times (2 pi f)^2). Reported frequencies are in Hz.
    A line above ``edge_hz`` (the band's edge, or the encoder's Nyquist) is measured but
    indeterminate: the anti-alias filter has attenuated it by an amount not known here.
    ``keep`` = (spectra, row names) stores each row's spectrum in Hz and the judged unit."""
    x = np.atleast_2d(channels.x)
    lines, hz_per_unit = channels.lines, channels.hz_per_unit
    f = np.array(lines)
    hz = f * hz_per_unit
    gain = (2 * np.pi * hz) ** differentiate
    fit = tone_amplitudes(x, channels.rate, lines)
    spec = amplitude_spectrum(x, channels.rate)
    th = replace(thresholds, floor_half_width_hz=thresholds.floor_half_width_hz / hz_per_unit)
    floors = robust_floors(spec, f, f, th)
    if keep is not None:
        _keep_spectra(spec, hz_per_unit, differentiate, *keep)
    out = []
    for c in range(x.shape[0]):
        levels = classify_channel(
            fit.amplitude[c] * gain,
            floors[c] * gain,
            hz,
            channels.resolution * gain,
            SIGNIFICANCE[quantity],
            thresholds,
        )
        # Lines too close to tell apart in this window: their amplitude is shared, not known.
        judged = fit.resolved & (hz <= edge_hz)
        out.append(
            [
                level if ok else replace(level, state=LineState.INDETERMINATE)
                for level, ok in zip(levels, judged, strict=True)
            ]
        )
    return out


def _keep_spectra(
    spec: AmplitudeSpectrum,
    hz_per_unit: float,
    differentiate: int,
    spectra: dict[str, AmplitudeSpectrum],
    names: list[str],
) -> None:
    """Store each row of ``spec`` under its name, on a Hz axis, differentiated as judged."""
    start_hz = spec.frequency_start_hz * hz_per_unit
    step_hz = spec.frequency_step_hz * hz_per_unit
    amp = np.atleast_2d(spec.amplitude)
    if differentiate:
        hz = start_hz + step_hz * np.arange(amp.shape[-1])
        amp = amp * (2 * np.pi * hz) ** differentiate
    for name, row in zip(names, amp, strict=True):
        spectra[name] = AmplitudeSpectrum(start_hz, step_hz, row, spec.window, spec.segments)


def _check_members(
    signals: dict[str, np.ndarray], encoders: dict[str, Encoder] | None, members: tuple[str, ...]
) -> None:
    """Every member has its accelerometer (and, where encoders are given, its shaft's).

    Raises:
        SignalError: naming the missing channel or shaft.
    """
    for member in members:
        if translational_channel(member) not in signals:
            raise SignalError.at(
                f"analysis of {member}: channel",
                translational_channel(member),
                "not in the signals",
            )
        if encoders is not None and SHAFT_OF.get(member) not in encoders:
            raise SignalError.at(
                f"analysis of {member}: encoder", SHAFT_OF.get(member), "no such shaft's edges"
            )


def analyse_window(
    signals: dict[str, np.ndarray],
    sample_rate_hz: float,
    encoders: dict[str, Encoder],
    rig: RigLines,
    settings: AnalysisSettings = DEFAULT,
    *,
    signal_start_s: float | None = None,
    level_channels: tuple[str, ...] = (),
    keep_spectra: bool = False,
    angle_channels: tuple[str, ...] = (),
) -> WindowResult:
    """Judge harmonics 1..``settings.harmonics`` of every stage's mesh frequency in every
    member of ``settings.members``.

    With ``signal_start_s`` (the first sample's time in the input encoder's counter time
    base) the window is order-tracked: signals and torsion are resampled to input-shaft
    angle and read at their exact orders, so a wandering speed does not smear them.
    Without it, lines are read at fixed frequencies scaled by the measured mean speed.
    ``level_channels`` (further accelerometers) are read at the same translational lines
    into :attr:`WindowResult.channel_levels`, for display; they do not enter the entries.
    ``keep_spectra`` keeps the spectra the lines were judged on (:attr:`WindowResult.spectra`).
    ``angle_channels`` (angles in rad, e.g. a model's own ``sun1_theta``) are resampled with
    the rest and kept, with ``keep_spectra``, as angular-acceleration spectra beside the
    encoder's; they are shown, never judged.

    Without an input encoder (accelerometers alone, as many measured files are), lines are
    read at the rig's nominal speed, unsmeared only if the speed held steady, and every
    rotational class is indeterminate (no torsion measured; its channel "").

    Raises:
        SignalError: a member without its accelerometer channel, or encoders without the
            input shaft's.
    """
    members, th = settings.members, settings.thresholds
    enc_in = encoders.get("input")
    if enc_in is None and encoders:
        raise SignalError("analysis: encoders but none on the 'input' shaft")
    if enc_in is None:
        return _translation_only(signals, sample_rate_hz, rig, settings, keep_spectra)
    _check_members(signals, encoders, members)
    fam = _families(rig, judged_harmonics(rig, sample_rate_hz, settings))
    edge_hz = settings.band_fraction * sample_rate_hz
    # Every line as an order of the input shaft (fixed ratios): the same numbers every
    # window, whatever the speed.
    t_orders = []
    for f_ in fam:
        f = f_.harmonic * f_.lines.mesh_hz
        c = f_.lines.carrier_hz
        t_orders += [(f + c) / rig.input_hz, abs(f - c) / rig.input_hz]
    r_orders = [f_.harmonic * f_.lines.mesh_hz / rig.input_hz for f_ in fam]
    # Every accelerometer is read at the same lines: one batch (one fit, one spectrum).
    accel = list(dict.fromkeys([translational_channel(m) for m in members] + list(level_channels)))
    accel = [c for c in accel if c in signals]
    shafts = sorted({SHAFT_OF[m] for m in members})
    torques = [TORQUE_OF[s] for s in shafts if TORQUE_OF.get(s) in signals]
    # float64 once here (the blocks are float32): the resampling takes it as it is. The
    # torque rows ride along (one resampling), to be read at the rotational lines.
    angles = [c for c in angle_channels if c in signals] if keep_spectra else []
    x = np.stack([signals[c] for c in accel + torques + angles], dtype=np.float64)
    if signal_start_s is not None:
        translation, rotation, speed_hz = _order_tracked(
            x, sample_rate_hz, enc_in, rig, signal_start_s, t_orders, r_orders
        )
    else:
        translation, rotation, speed_hz = _fixed_frequency(
            x, sample_rate_hz, enc_in, t_orders, r_orders
        )
    if angles:
        shown = translation.x[len(translation.x) - len(angles) :]
        translation = replace(translation, x=translation.x[: len(translation.x) - len(angles)])
    translation, torque = _split_torque(translation, len(accel), r_orders, speed_hz)
    for shaft in shafts:
        if shaft not in rotation:
            e = encoders[shaft]
            sig = _torsion(e, sample_rate_hz)
            floor = quantisation_floor_rad(
                sig.mean_speed_hz, e.counter_clock_hz, sig.angle_rad.size
            )
            r_hz = [o * speed_hz for o in r_orders]
            rotation[shaft] = _Channels(sig.angle_rad, sig.sample_rate_hz, r_hz, 1.0, floor)
    result = WindowResult(
        measured_input_hz=speed_hz,
        order_tracked=signal_start_s is not None,
        band_edge_hz=edge_hz,
    )
    spectra = result.spectra if keep_spectra else None
    if angles:
        spec = amplitude_spectrum(shown, translation.rate)
        _keep_spectra(spec, translation.hz_per_unit, 2, result.spectra, angles)

    def keep(names: list[str]) -> tuple[dict[str, AmplitudeSpectrum], list[str]] | None:
        return None if spectra is None else (spectra, names)

    t_levels = _judge(translation, "acceleration", th, edge_hz, keep=keep(accel))
    t_of = dict(zip(accel, t_levels, strict=True))
    result.channel_levels = {c: t_of[c] for c in level_channels if c in t_of}
    rot_of = {
        shaft: _judge(
            rotation[shaft],
            "angular_acceleration",
            th,
            # Edges sample the torsion at their count a revolution: Nyquist is half of it.
            min(edge_hz, 0.5 * encoders[shaft].edges_per_revolution * speed_hz),
            differentiate=2,
            keep=keep([f"{shaft}_encoder"]),
        )[0]
        for shaft in shafts
    }
    torque_of = (
        dict(zip(torques, _judge(torque, "torque", th, edge_hz, keep=keep(torques)), strict=True))
        if torques
        else {}
    )
    for shaft in shafts:
        result.rotation_levels[f"{shaft}_encoder"] = _by_family(fam, rot_of[shaft])
        if TORQUE_OF.get(shaft) in torque_of:
            result.rotation_levels[TORQUE_OF[shaft]] = _by_family(fam, torque_of[TORQUE_OF[shaft]])
    for member in members:
        shaft = SHAFT_OF[member]
        r_lines, r_channels = _rotation_lines(
            rot_of[shaft], f"{shaft}_encoder", torque_of.get(TORQUE_OF.get(shaft, ""))
        )
        result.entries += _entries(
            member, fam, t_of[translational_channel(member)], r_lines, r_channels
        )
    return result


def _significance(rotational_channel: str) -> float:
    return SIGNIFICANCE[rotational_quantity(rotational_channel)]


def _split_torque(
    channels: _Channels, n_accel: int, r_orders: list[float], speed_hz: float
) -> tuple[_Channels, _Channels | None]:
    """The accelerometer rows, and the torque rows after them at the rotational lines (in
    the accelerometers' unit: orders when order-tracked, Hz when not)."""
    if channels.x.shape[0] == n_accel:
        return channels, None
    r_lines = [o * speed_hz / channels.hz_per_unit for o in r_orders]
    accel = replace(channels, x=channels.x[:n_accel])
    torque = _Channels(
        channels.x[n_accel:], channels.rate, r_lines, channels.hz_per_unit, RESOLUTION["torque"]
    )
    return accel, torque


def _by_family(fam: list[_Family], levels: list[LineLevel]) -> dict[tuple[int, int], LineLevel]:
    return {(f_.stage, f_.harmonic): ln for f_, ln in zip(fam, levels, strict=True)}


def _rotation_lines(
    encoder: list[LineLevel], encoder_channel: str, torque: list[LineLevel] | None
) -> tuple[list[LineLevel], list[str]]:
    """Each rotational line as the encoder judges it, or, where the encoder's floor leaves
    it indeterminate and the shaft's torque sensor can tell, as the torque judges it."""
    if torque is None:
        return encoder, [encoder_channel] * len(encoder)
    lines, channels = [], []
    for enc, tq in zip(encoder, torque, strict=True):
        undecided = LineState.INDETERMINATE
        use_torque = enc.state is undecided and tq.state is not undecided
        lines.append(tq if use_torque else enc)
        channels.append(TORQUE_OF["input"] if use_torque else encoder_channel)
    return lines, channels


def _order_tracked(
    x: np.ndarray,
    sample_rate_hz: float,
    enc_in: Encoder,
    rig: RigLines,
    signal_start_s: float,
    t_orders: list[float],
    r_orders: list[float],
) -> tuple[_Channels, dict[str, _Channels], float]:
    """The accelerometers and the input shaft's torsion on one grid of input-shaft angle,
    their lines in orders (the same numbers every window, so the tone fit's Gram matrix
    is cached); and the mean input speed [Hz]."""
    grid = angle_grid(
        enc_in.first_edge_index,
        enc_in.ticks,
        enc_in.counter_clock_hz,
        enc_in.edges_per_revolution,
        signal_start_s,
        signal_start_s + (x.shape[-1] - 1) / sample_rate_hz,
        float(round(sample_rate_hz / rig.input_hz)),
        fast_length=True,
    )
    speed_hz = grid.mean_speed_hz
    tracked = resample(grid, x, signal_start_s, sample_rate_hz)
    rate = grid.samples_per_revolution
    floor = quantisation_floor_rad(speed_hz, enc_in.counter_clock_hz, grid.size)
    translation = _Channels(tracked, rate, t_orders, speed_hz, RESOLUTION["acceleration"])
    rotation = {"input": _Channels(grid.torsion_rad(), rate, r_orders, speed_hz, floor)}
    return translation, rotation, speed_hz


def _fixed_frequency(
    x: np.ndarray,
    sample_rate_hz: float,
    enc_in: Encoder,
    t_orders: list[float],
    r_orders: list[float],
) -> tuple[_Channels, dict[str, _Channels], float]:
    """The accelerometers as sampled and the input shaft's torsion on a uniform time grid,
    their lines in Hz at the speed the encoder measured; and that speed [Hz]."""
    sig = _torsion(enc_in, sample_rate_hz)
    speed_hz = sig.mean_speed_hz
    t_lines = [o * speed_hz for o in t_orders]
    translation = _Channels(x, sample_rate_hz, t_lines, 1.0, RESOLUTION["acceleration"])
    floor = quantisation_floor_rad(speed_hz, enc_in.counter_clock_hz, sig.angle_rad.size)
    r_hz = [o * speed_hz for o in r_orders]
    rotation = {"input": _Channels(sig.angle_rad, sig.sample_rate_hz, r_hz, 1.0, floor)}
    return translation, rotation, speed_hz


def _torsion(e: Encoder, sample_rate_hz: float) -> TorsionalSignal:
    """A shaft's torsion on a uniform time grid (the path without order tracking)."""
    return torsional_vibration(
        e.first_edge_index, e.ticks, e.counter_clock_hz, e.edges_per_revolution, sample_rate_hz
    )


def _entries(
    member: str,
    fam: list[_Family],
    t_levels: list[LineLevel],
    r_levels: list[LineLevel],
    rotational_channels: list[str],
) -> list[Entry]:
    """One member's entries: the stronger of each harmonic's two fixed-frame translational
    lines (the analyser does not ask the law which side), and its rotational line."""
    out = []
    for k, f_ in enumerate(fam):
        plus, minus = t_levels[2 * k], t_levels[2 * k + 1]
        t_line = plus if plus.amplitude >= minus.amplitude else minus
        out.append(
            Entry(
                stage=f_.stage,
                harmonic=f_.harmonic,
                member=member,
                translational=Judgement.of_line(
                    Direction.TRANSLATIONAL, translational_channel(member), t_line, (plus, minus)
                ),
                rotational=Judgement.of_line(
                    Direction.ROTATIONAL, rotational_channels[k], r_levels[k]
                ),
            )
        )
    return out


def _translation_only(
    signals: dict[str, np.ndarray],
    sample_rate_hz: float,
    rig: RigLines,
    settings: AnalysisSettings,
    keep_spectra: bool = False,
) -> WindowResult:
    """The judgement of accelerometers alone, at the nominal lines (see analyse_window)."""
    fam = _families(rig, judged_harmonics(rig, sample_rate_hz, settings))
    t_lines = []
    for f_ in fam:
        f = f_.harmonic * f_.lines.mesh_hz
        t_lines += [f + f_.lines.carrier_hz, abs(f - f_.lines.carrier_hz)]
    _check_members(signals, None, settings.members)
    accel = [translational_channel(m) for m in settings.members]
    channels = _Channels(
        np.stack([signals[c] for c in accel]),
        sample_rate_hz,
        t_lines,
        1.0,
        RESOLUTION["acceleration"],
    )
    edge_hz = settings.band_fraction * sample_rate_hz
    result = WindowResult(measured_input_hz=rig.input_hz, band_edge_hz=edge_hz)
    keep = (result.spectra, accel) if keep_spectra else None
    levels = _judge(channels, "acceleration", settings.thresholds, edge_hz, keep=keep)
    unmeasured = [
        LineLevel(f_.harmonic * f_.lines.mesh_hz, 0.0, 0.0, float("nan"), LineState.INDETERMINATE)
        for f_ in fam
    ]
    for member, t_levels in zip(settings.members, levels, strict=True):
        result.entries += _entries(member, fam, t_levels, unmeasured, [""] * len(fam))
    return result


def compare(
    result: WindowResult,
    predicted: PredictedLaw,
    verdict_settings: VerdictSettings | None = None,
) -> WindowResult:
    """``result`` held against the law: a new result whose entries carry the predicted
    classes, agreement, causes and depths, with the verdict per stage and direction
    (:mod:`planetary_ros.dsp.verdict`, against the rivals of the law's own planet count).
    ``result`` stays as analysed (the two share its levels and
    spectra), so one analysis can be held against more than one law.

    An entry agrees when every determinate measured class equals its prediction (an
    indeterminate class neither agrees nor disagrees; :attr:`WindowResult.indeterminate`
    counts them). A harmonic the law does not cover (a rig info of fewer harmonics) is not
    predicted: its predicted classes and causes are None and it neither agrees nor
    disagrees."""
    held = []
    for e in result.entries:
        p = predicted.get((e.stage, e.harmonic))
        t = e.translational.held_against(
            p.translational if p else None, p.sidebands if p else frozenset()
        )
        r = e.rotational.held_against(p.rotational if p else None)
        held.append((e, t, r, p is None or (t.agrees and r.agrees)))
    # Depths over every judged line of a channel once: an entry whose rotation the torque
    # decided is measured against the torque channel's own tuning-excited lines.
    lines: dict[tuple[str, str, int, int], _DepthLine] = {}
    for e, t, r, _ in held:
        for d, j in ((Direction.TRANSLATIONAL, t), (Direction.ROTATIONAL, r)):
            lines[d, j.channel, e.stage, e.harmonic] = _DepthLine(
                j.channel, e.stage, j.line.amplitude, j.cause
            )
    for ch, levels in result.rotation_levels.items():
        for (stage, harmonic), ln in levels.items():
            p = predicted.get((stage, harmonic))
            measured = TuningClass.of(Direction.ROTATIONAL, ln.state.excited)
            cause = cause_of(measured, p.rotational if p else None)
            lines[Direction.ROTATIONAL, ch, stage, harmonic] = _DepthLine(
                ch, stage, ln.amplitude, cause
            )
    depth = dict(zip(lines, depths_db(list(lines.values())), strict=True))

    def with_depth(d: Direction, j: Judgement, e: Entry) -> Judgement:
        return j._with(j.predicted, j.cause, depth[d, j.channel, e.stage, e.harmonic])

    entries = [
        Entry(
            e.stage,
            e.harmonic,
            e.member,
            with_depth(Direction.TRANSLATIONAL, t, e),
            with_depth(Direction.ROTATIONAL, r, e),
            agree,
        )
        for e, t, r, agree in held
    ]
    verdicts = judge(result.observations(), predicted, verdict_settings)
    return replace(result, entries=entries, verdicts=verdicts)


@dataclass(frozen=True)
class _DepthLine:
    channel: str
    stage: int
    amplitude: float
    cause: Cause | None
