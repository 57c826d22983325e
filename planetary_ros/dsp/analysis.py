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

from dataclasses import dataclass, field

import numpy as np

from planetary_ros.dsp.classify import (
    EXCITED,
    SUPPRESSED,
    LineLevel,
    Thresholds,
    classify_channel,
    robust_floor,
)
from planetary_ros.dsp.harmonics import tone_amplitudes
from planetary_ros.dsp.spectrum import amplitude_spectrum
from planetary_ros.dsp.torsional import quantisation_floor_rad, torsional_vibration
from planetary_ros.errors import InputError

#: Smallest level worth calling vibration, per quantity (used only when a channel shows no
#: detected line at all).
SIGNIFICANCE = {"acceleration": 1e-4, "angular_acceleration": 1e-2}
#: Resolution of a clean numerical channel (a real sensor's floor is far above).
RESOLUTION = {"acceleration": 1e-9}
#: Which encoder carries each central member's rotation.
SHAFT_OF = {"sun1": "input", "sun2": "input"}


@dataclass(frozen=True)
class StageLines:
    """A stage's nominal mesh and carrier frequencies [Hz]."""

    mesh_hz: float
    carrier_hz: float


@dataclass(frozen=True)
class RigLines:
    """What the analyser needs of the rig: nominal line frequencies and input speed."""

    stages: tuple[StageLines, ...]
    input_hz: float


@dataclass(frozen=True)
class Encoder:
    """One shaft encoder's edges over the window."""

    first_edge_index: int
    ticks: np.ndarray
    counter_clock_hz: float
    edges_per_revolution: int


@dataclass
class Entry:
    """One (mesh family, harmonic, member) judgement."""

    stage: int
    harmonic: int
    member: str
    translational: str
    rotational: str
    translational_channel: str
    rotational_channel: str
    translational_line: LineLevel
    rotational_line: LineLevel
    predicted_translational: str = ""
    predicted_rotational: str = ""
    agree: bool = False

    def to_dict(self) -> dict[str, object]:
        return {
            "stage": self.stage,
            "harmonic": self.harmonic,
            "member": self.member,
            "translational": self.translational,
            "rotational": self.rotational,
            "predicted_translational": self.predicted_translational,
            "predicted_rotational": self.predicted_rotational,
            "agree": self.agree,
            "translational_channel": self.translational_channel,
            "rotational_channel": self.rotational_channel,
            "translational_frequency_hz": self.translational_line.frequency_hz,
            "translational_amplitude": self.translational_line.amplitude,
            "translational_snr_db": self.translational_line.snr_db,
            "rotational_frequency_hz": self.rotational_line.frequency_hz,
            "rotational_amplitude": self.rotational_line.amplitude,
            "rotational_snr_db": self.rotational_line.snr_db,
        }


@dataclass
class WindowResult:
    """The analysis of one window."""

    entries: list[Entry] = field(default_factory=list)
    measured_input_hz: float = 0.0

    @property
    def all_agree(self) -> bool:
        return bool(self.entries) and all(e.agree for e in self.entries)

    @property
    def disagreements(self) -> int:
        return sum(not e.agree for e in self.entries)

    @property
    def indeterminate(self) -> int:
        return sum(e.translational.endswith("?") + e.rotational.endswith("?") for e in self.entries)


def _judge(
    x: np.ndarray,
    fs: float,
    lines: list[float],
    quantity: str,
    resolution: float,
    thresholds: Thresholds,
    differentiate: int = 0,
) -> list[LineLevel]:
    """Decide a channel's lines; ``differentiate`` = 2 turns an angle into an angular
    acceleration (amplitudes and floors times (2 pi f)^2)."""
    f = np.array(lines)
    gain = (2 * np.pi * f) ** differentiate
    fit = tone_amplitudes(x, fs, lines)
    spec = amplitude_spectrum(x, fs)
    floors = np.array([robust_floor(spec, fk, f, thresholds) for fk in f])
    return classify_channel(
        fit.amplitude * gain,
        floors * gain,
        f,
        resolution * gain,
        SIGNIFICANCE[quantity],
        thresholds,
    )


def _state(prefix: str, line: LineLevel) -> str:
    return prefix + {EXCITED: "E", SUPPRESSED: "S"}.get(line.state, "?")


def analyse_window(
    signals: dict[str, np.ndarray],
    sample_rate_hz: float,
    encoders: dict[str, Encoder],
    rig: RigLines,
    members: tuple[str, ...] = ("sun1", "sun2"),
    harmonics: int = 5,
    thresholds: Thresholds | None = None,
) -> WindowResult:
    """Judge harmonics 1..``harmonics`` of every stage's mesh frequency in every member.

    Raises:
        InputError: a member without its accelerometer channel or shaft encoder.
    """
    th = thresholds or Thresholds()
    enc_in = encoders.get("input")
    if enc_in is None:
        raise InputError("analysis: no 'input' encoder in the window")
    torsion = {
        shaft: torsional_vibration(
            e.first_edge_index, e.ticks, e.counter_clock_hz, e.edges_per_revolution, sample_rate_hz
        )
        for shaft, e in encoders.items()
    }
    scale = torsion["input"].mean_speed_hz / rig.input_hz
    fam = [(i + 1, h, st) for i, st in enumerate(rig.stages) for h in range(1, harmonics + 1)]
    result = WindowResult(measured_input_hz=torsion["input"].mean_speed_hz)
    rot_cache: dict[str, list[LineLevel]] = {}
    for member in members:
        channel = f"{member}_acc_x"
        if channel not in signals:
            raise InputError(f"analysis: no channel {channel!r} for member {member}")
        shaft = SHAFT_OF.get(member)
        if shaft not in torsion:
            raise InputError(f"analysis: no encoder on the {shaft} shaft for member {member}")
        t_lines = []
        for _, h, st in fam:
            f = h * st.mesh_hz * scale
            t_lines += [f + st.carrier_hz * scale, abs(f - st.carrier_hz * scale)]
        t_levels = _judge(
            signals[channel],
            sample_rate_hz,
            t_lines,
            "acceleration",
            RESOLUTION["acceleration"],
            th,
        )
        if shaft not in rot_cache:
            sig = torsion[shaft]
            e = encoders[shaft]
            resolution = quantisation_floor_rad(
                sig.mean_speed_hz, e.counter_clock_hz, sig.angle_rad.size
            )
            r_lines = [h * st.mesh_hz * scale for _, h, st in fam]
            rot_cache[shaft] = _judge(
                sig.angle_rad,
                sig.sample_rate_hz,
                r_lines,
                "angular_acceleration",
                resolution,
                th,
                differentiate=2,
            )
        r_levels = rot_cache[shaft]
        for k, (stage, h, _) in enumerate(fam):
            plus, minus = t_levels[2 * k], t_levels[2 * k + 1]
            t_line = plus if plus.amplitude >= minus.amplitude else minus
            result.entries.append(
                Entry(
                    stage=stage,
                    harmonic=h,
                    member=member,
                    translational=_state("T", t_line),
                    rotational=_state("R", r_levels[k]),
                    translational_channel=channel,
                    rotational_channel=f"{shaft}_encoder",
                    translational_line=t_line,
                    rotational_line=r_levels[k],
                )
            )
    return result


def compare(result: WindowResult, predicted: dict[tuple[int, int], tuple[str, str]]) -> None:
    """Fill in the predicted classes and agreement of every entry: an entry agrees when
    every determinate measured class equals its prediction (an indeterminate class neither
    agrees nor disagrees; :attr:`WindowResult.indeterminate` counts them)."""
    for e in result.entries:
        pt, pr = predicted[(e.stage, e.harmonic)]
        e.predicted_translational, e.predicted_rotational = pt, pr
        e.agree = all(
            measured.endswith("?") or measured == want
            for measured, want in ((e.translational, pt), (e.rotational, pr))
        )
