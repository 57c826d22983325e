"""How a run is judged: the one home of the analysis defaults.

The window length, the hop between live reports, the harmonics judged and the members
whose motion is read are written here once; the CLI's options, the analyser node's
parameters, the rig info's law and the streaming analyser all take their defaults from
:data:`DEFAULT`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from planetary_ros.tuning_class import MEMBERS


@dataclass(frozen=True)
class Thresholds:
    """Decision thresholds (:mod:`planetary_ros.dsp.classify` says what each buys)."""

    snr_db: float = 10.0
    excited_within_db: float = 40.0
    suppressed_below_db: float = 50.0
    expected_within_db: float = 30.0
    floor_half_width_hz: float = 40.0
    guard_bins: int = 3


@dataclass(frozen=True)
class AnalysisSettings:
    """Attributes:
    window_s: analysis window [s] (its resolution is 1 / window_s).
    hop_s: interval between live reports [s].
    harmonics: the cap L on the harmonics judged of every stage's mesh frequency
        (1..L); 0 judges every harmonic in band.
    band_fraction: the analysed band's edge as a fraction of the sample rate [-]: a
        harmonic is judged where its lines (l f_m + f_c the highest) lie under it. A
        DAQ's anti-alias filter attenuates what lies above (the emulator's corner is
        0.4 of its rate; delta-sigma DAQs pass to 0.45).
    members: central members judged.
    thresholds: the classifier's decision thresholds.
    """

    window_s: float = 2.0
    hop_s: float = 0.25
    harmonics: int = 0
    band_fraction: float = 0.4
    members: tuple[str, ...] = MEMBERS
    thresholds: Thresholds = field(default_factory=Thresholds)


DEFAULT = AnalysisSettings()
