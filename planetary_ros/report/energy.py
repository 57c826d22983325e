"""Where a run's energy lies, for every picture and table of it: the band the spectra are
drawn over, and per judged channel the share of its power the judged lines hold and the
strongest lines they leave out, named (dsp.unjudged). No drawing here: ``analyse`` prints it
without loading matplotlib."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planetary_ros.dsp.judged_spectra import MemberSpectrum, member_spectra, shown_band_hz
from planetary_ros.dsp.unjudged import LINE_HALF_WIDTH_BINS, UnjudgedLine, strongest_unjudged
from planetary_ros.runs.analyse import BagAnalysis

#: Unjudged lines shown per channel, and the least share of the channel's power one must
#: hold; one that fits no order and no mode (a noise floor's tallest bin, most often) more.
UNJUDGED_COUNT = 3
UNJUDGED_MIN_SHARE = 0.01
UNNAMED_MIN_SHARE = 0.05


@dataclass(frozen=True)
class ChannelContent:
    """What one judged spectrum holds besides its judged lines.

    Attributes:
        channel, unit: the spectrum's signal and amplitude unit.
        judged_share: share of its power (in the plotted band) at the judged lines.
        unjudged: its strongest unjudged lines worth naming, strongest first.
    """

    channel: str
    unit: str
    judged_share: float
    unjudged: tuple[UnjudgedLine, ...]


def judged_spectra(analysis: BagAnalysis) -> list[MemberSpectrum]:
    """Every judged member's spectra to Nyquist, with their lines."""
    members = tuple(dict.fromkeys(e.member for e in analysis.result.entries))
    return member_spectra(analysis.result, members, analysis.sample_rate_hz / 2)


def plotted_band_hz(analysis: BagAnalysis, specs: list[MemberSpectrum]) -> float:
    """The band the spectra are drawn to (dsp.judged_spectra.shown_band_hz, as the live
    spectra are published)."""
    return shown_band_hz(analysis.result, specs, analysis.sample_rate_hz / 2)


def worth_naming(u: UnjudgedLine) -> bool:
    return u.power_share >= (UNJUDGED_MIN_SHARE if u.order or u.mode else UNNAMED_MIN_SHARE)


def unjudged_in(
    f: np.ndarray, a: np.ndarray, judged_hz: list[float], analysis: BagAnalysis, top_hz: float
) -> list[UnjudgedLine]:
    """The strongest unjudged lines of one spectrum within ``top_hz`` worth naming."""
    if analysis.lines is None:
        return []
    keep = f <= top_hz
    found = strongest_unjudged(f[keep], a[keep], judged_hz, analysis.lines, analysis.modes)
    return [u for u in found[:UNJUDGED_COUNT] if worth_naming(u)]


def _judged_share(f: np.ndarray, a: np.ndarray, judged_hz: list[float]) -> float:
    power = a.astype(np.float64) ** 2
    total = float(power.sum()) or 1.0
    step = float(f[1] - f[0]) if f.size > 1 else 1.0
    at = np.zeros(f.size, dtype=bool)
    for hz in judged_hz:
        i = round((hz - f[0]) / step)
        at[max(i - LINE_HALF_WIDTH_BINS, 0) : i + LINE_HALF_WIDTH_BINS + 1] = True
    return float(power[at].sum()) / total


def channel_contents(analysis: BagAnalysis) -> list[ChannelContent]:
    """Per judged spectrum (once per channel): the judged lines' share of its power and
    the strongest lines they leave out, within the plotted band."""
    specs = judged_spectra(analysis)
    top = plotted_band_hz(analysis, specs)
    out: dict[str, ChannelContent] = {}
    for spec in specs:
        if spec.channel in out:
            continue
        judged = [ln.frequency_hz for s in specs if s.channel == spec.channel for ln in s.lines]
        f, a = spec.frequency_hz, spec.amplitude.astype(np.float64)
        keep = f <= top
        out[spec.channel] = ChannelContent(
            spec.channel,
            spec.unit,
            _judged_share(f[keep], a[keep], judged),
            tuple(unjudged_in(f, a, judged, analysis, top)),
        )
    return list(out.values())
