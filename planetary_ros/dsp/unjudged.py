"""What the judged lines leave out: the strongest spectral lines the analysis did not judge,
each named by the order it is and the natural mode it sits near, and the band that holds a
signal's energy.

A clean run of the rig at 25.6 kHz puts about 87 % of a sun accelerometer's power near
6 kHz (the sideband 9 f_m1 - f_c1 on the 5992 Hz translational mode), far above the judged
harmonics 1..5. A
picture or a table that shows only the judged lines hides that; this module finds such
lines from the spectrum alone and names them by the mesh orders l f_m +/- k f_c and shaft
orders that fit, and by the nearest natural frequency given to it (the modes reach the DSP
layer as numbers, as the law does).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from planetary_ros.dsp.analysis import RigLines

#: A named order fits a peak within this many bins (or this fraction of its frequency: a
#: speed that wanders within the window).
ORDER_TOLERANCE_BINS = 2.0
ORDER_TOLERANCE_REL = 2e-4
#: A peak is "near" a natural mode within this fraction of the mode's frequency (inside
#: its half-power band 2 zeta f_n at the model's 1-2 % damping ratios); the name gives the
#: distance, since a dense spectrum of modes puts many peaks near one.
MODE_TOLERANCE_REL = 0.015
#: Highest mesh harmonic and carrier sideband order tried when naming a peak (planetary
#: sidebands reach multiples of the planet count times f_c).
MAX_HARMONIC = 40
MAX_SIDEBAND = 12
#: A peak's power: its bin and this many on either side (a Hann window's main lobe).
LINE_HALF_WIDTH_BINS = 2
#: Highest input shaft order named (beyond it, any peak is some order of the shaft).
MAX_SHAFT_ORDER = 10


@dataclass(frozen=True)
class NaturalFrequency:
    """A natural mode as the namer takes it: frequency [Hz], a description
    ("translational, stage 1") and its type alone ("translational", "rotational",
    "planet")."""

    frequency_hz: float
    kind: str
    type: str = ""


@dataclass(frozen=True)
class UnjudgedLine:
    """A spectral line the analysis did not judge.

    Attributes:
        frequency_hz: the peak's bin [Hz].
        amplitude: its peak amplitude, in the spectrum's unit.
        power_share: its share of the spectrum's power (the peak and two bins either side).
        order: the mesh or shaft order it fits ("9f_m1-f_c1", "3f_in"), "" where none does.
        mode: the natural mode it sits near and how far ("5992 Hz translational, stage 2,
            -0.1 %"), "" if none.
    """

    frequency_hz: float
    amplitude: float
    power_share: float
    order: str
    mode: str

    @property
    def name(self) -> str:
        parts = [self.order or "no mesh order"]
        if self.mode:
            parts.append(f"near mode {self.mode}")
        return ", ".join(parts)


def order_name(frequency_hz: float, lines: RigLines, tolerance_hz: float) -> str:
    """The mesh order l f_m +/- k f_c nearest ``frequency_hz`` within ``tolerance_hz`` (the
    simpler one of two as near), else a low shaft order n f_in, "" where none is."""
    best: tuple[float, int, int, str] | None = None
    for s, st in enumerate(lines.stages, start=1):
        for harmonic in range(1, MAX_HARMONIC + 1):
            for k in range(-MAX_SIDEBAND, MAX_SIDEBAND + 1):
                f = harmonic * st.mesh_hz + k * st.carrier_hz
                err = abs(f - frequency_hz)
                if err <= tolerance_hz:
                    sign = "+" if k > 0 else "-"
                    side = "" if k == 0 else f"{sign}{abs(k) if abs(k) > 1 else ''}f_c{s}"
                    cand = (round(err, 3), abs(k), harmonic, f"{harmonic}f_m{s}{side}")
                    if best is None or cand[:3] < best[:3]:
                        best = cand
    if best is not None:
        return best[3]
    n = round(frequency_hz / lines.input_hz) if lines.input_hz > 0 else 0
    if 1 <= n <= MAX_SHAFT_ORDER and abs(n * lines.input_hz - frequency_hz) <= tolerance_hz:
        return f"{n}f_in"
    return ""


def mode_name(frequency_hz: float, modes: list[NaturalFrequency]) -> str:
    """The natural mode nearest ``frequency_hz`` within :data:`MODE_TOLERANCE_REL`."""
    tol = MODE_TOLERANCE_REL
    near = [m for m in modes if abs(m.frequency_hz - frequency_hz) <= tol * m.frequency_hz]
    if not near:
        return ""
    m = min(near, key=lambda m: abs(m.frequency_hz - frequency_hz))
    off = 100 * (frequency_hz - m.frequency_hz) / m.frequency_hz
    return f"{m.frequency_hz:.0f} Hz {m.kind}, {off:+.1f} %"


def strongest_unjudged(
    frequency_hz: np.ndarray,
    amplitude: np.ndarray,
    judged_hz: list[float],
    lines: RigLines,
    modes: list[NaturalFrequency] | None = None,
    count: int = 5,
) -> list[UnjudgedLine]:
    """The ``count`` strongest peaks of a spectrum that are none of ``judged_hz`` (within
    two bins), strongest first, each named."""
    f = np.asarray(frequency_hz, dtype=np.float64)
    a = np.asarray(amplitude, dtype=np.float64)
    step = float(f[1] - f[0]) if f.size > 1 else 1.0
    total = float(np.sum(a**2)) or 1.0
    peaks, _ = find_peaks(a)
    judged = np.asarray(judged_hz, dtype=np.float64)
    if judged.size:
        near = np.min(np.abs(f[peaks, None] - judged[None, :]), axis=1) <= 2 * step
        peaks = peaks[~near]
    peaks = peaks[np.argsort(a[peaks])[::-1]]
    out: list[UnjudgedLine] = []
    for i in peaks:
        if len(out) == count:
            break
        # One line, not its skirt: a peak within 3 bins of a stronger one is that one's.
        if any(abs(f[i] - u.frequency_hz) <= 3 * step for u in out):
            continue
        tol = max(ORDER_TOLERANCE_BINS * step, ORDER_TOLERANCE_REL * f[i])
        w = LINE_HALF_WIDTH_BINS
        share = float(np.sum(a[max(i - w, 0) : i + w + 1] ** 2)) / total
        out.append(
            UnjudgedLine(
                float(f[i]),
                float(a[i]),
                share,
                order_name(float(f[i]), lines, tol),
                mode_name(float(f[i]), modes or []),
            )
        )
    return out
