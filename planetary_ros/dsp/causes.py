"""Why a judged line is what it is: the cause beside the class, and its depth.

A measured class alone says too little about data from a real gear set: gear errors excite
harmonics the tuning suppresses (the paper's Section 4.4, Figs. 15-16, where the error-excited
lines are marked apart from the tuning-excited ones). Holding each measured class against its
prediction names the cause:

==============  ==================  ============  =====================================
cause           predicted           measured      reading
==============  ==================  ============  =====================================
tuning          excited             excited       the tuning excites it, as the law says
error           suppressed          excited       present though the tuning cancels it:
                                                  gear errors or another non-ideal source
missing         excited             suppressed    the law's excitation is absent: a real
                                                  disagreement
suppressed      suppressed          suppressed    cancelled, as predicted
indeterminate   either              ?             the signals could not tell
==============  ==================  ============  =====================================

The depth of a line is its level in dB under the strongest tuning-excited line of its own
mesh family (stage) in the same channel, or, where the family has none in that channel, under
the channel's strongest tuning-excited line of any family: how far an error-excited line
sits below what the tuning produces. It is None where the channel has no tuning-excited line.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from enum import StrEnum
from typing import Protocol

from planetary_ros.tuning_class import TuningClass


class Cause(StrEnum):
    """The reading of one measured class against its prediction."""

    TUNING = "tuning"
    ERROR = "error"
    MISSING = "missing"
    SUPPRESSED = "suppressed"
    INDETERMINATE = "indeterminate"


#: How far a translational line's other sideband must stand over the one the law drives for
#: the line to count as error-excited [dB]: on the bundled rig a tuning-excited line's
#: driven side leads by 64-117 dB clean, 12-72 dB measured-like and -7 to +34 dB at ISO
#: classes 5-8, while error-excited lines differ by a median of 3-5 dB (docs/analysis.md,
#: "Sidebands").
SIDEBAND_DB = 10.0


def cause_of(
    measured: TuningClass,
    predicted: TuningClass | None,
    sidebands: frozenset[int] = frozenset(),
    sideband_db: float | None = None,
) -> Cause | None:
    """The cause of a measured class; None where the law does not predict the line. A
    translational line the law drives on one side (``sidebands``: +1 l f_m + f_c, -1
    |l f_m - f_c|) whose other side stands :data:`SIDEBAND_DB` over it (``sideband_db``: the
    upper over the lower) is not the tuning's excitation, whatever its level: gear errors."""
    if predicted is None:
        return None
    if not measured.determinate:
        return Cause.INDETERMINATE
    excited = measured.excited
    if predicted.excited:
        if not excited:
            return Cause.MISSING
        if len(sidebands) == 1 and sideband_db is not None:
            (side,) = sidebands
            if side * sideband_db < -SIDEBAND_DB:
                return Cause.ERROR
        return Cause.TUNING
    return Cause.ERROR if excited else Cause.SUPPRESSED


class JudgedLine(Protocol):
    """What the depth needs of a line: its channel, family, amplitude and cause."""

    @property
    def channel(self) -> str: ...
    @property
    def stage(self) -> int: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def cause(self) -> Cause | None: ...


def depths_db(lines: list[JudgedLine]) -> list[float | None]:
    """The depth of each line [dB, <= 0 for lines under the reference] (module docstring)."""
    family_ref: dict[tuple[str, int], float] = {}
    channel_ref: dict[str, float] = {}
    for ln in lines:
        if ln.cause is Cause.TUNING and ln.amplitude > 0:
            key = (ln.channel, ln.stage)
            family_ref[key] = max(family_ref.get(key, 0.0), ln.amplitude)
            channel_ref[ln.channel] = max(channel_ref.get(ln.channel, 0.0), ln.amplitude)
    out: list[float | None] = []
    for ln in lines:
        ref = family_ref.get((ln.channel, ln.stage)) or channel_ref.get(ln.channel)
        if ref is None or not ln.amplitude > 0 or math.isnan(ln.amplitude):
            out.append(None)
        else:
            out.append(20 * math.log10(ln.amplitude / ref))
    return out


def count(causes: Iterable[Cause | None]) -> dict[str, int]:
    """How many lines have each cause, every cause named (0 where none)."""
    out = {c.value: 0 for c in Cause}
    for c in causes:
        if c is not None:
            out[c.value] += 1
    return out
