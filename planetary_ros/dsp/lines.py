"""The lines a rig's analysis reads, as the rig describes them: each stage's nominal mesh and
carrier frequencies and the input speed (:class:`RigLines`), and how many harmonics of each
mesh frequency are judged at a sample rate (:func:`judged_harmonics`).

A module of its own, without numpy, scipy or numba: the rig info carries these, and its
publishers (the simulator, a real rig's source) need them without the analysis behind
them (0.5 s of the simulator's start-up).
"""

from __future__ import annotations

from dataclasses import dataclass

from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings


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


def judged_harmonics(
    rig: RigLines, sample_rate_hz: float, settings: AnalysisSettings = DEFAULT
) -> tuple[int, ...]:
    """How many harmonics of each stage's mesh frequency are judged: every l whose highest
    line, l f_m + f_c at the rig's nominal speed, lies under the band's edge
    (``settings.band_fraction`` of the sample rate), at most ``settings.harmonics`` where
    that caps them, and at least the first (a window whose speed puts a line above the edge
    reads it as indeterminate: :func:`planetary_ros.dsp.analysis._judge`)."""
    edge_hz = settings.band_fraction * sample_rate_hz
    out = []
    for st in rig.stages:
        n = max(1, int((edge_hz - abs(st.carrier_hz)) // st.mesh_hz))
        out.append(min(n, settings.harmonics) if settings.harmonics else n)
    return tuple(out)
