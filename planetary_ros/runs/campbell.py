"""The Campbell diagram of a run through changing speed: the mesh-harmonic order lines
l f_m(speed) against the gear set's natural frequencies (``planetary-rig modes``), where
they cross within the run's speed range, and each judged line's level and class window by
window (runs.analyse_all records).

A crossing is where a harmonic meets a natural frequency of its own kind: the translational
sidebands meet translational modes, l f_m the rotational and the planet modes. It is
resonant (by the law, not by a measured level) where the tuning excites the harmonic in
that kind of mode: a TE harmonic at the one sideband it appears at (k = 1: l f_m + f_c,
k = N - 1: l f_m - f_c), an RE harmonic at rotational modes, a harmonic with both classes
suppressed (k not 0, 1, N - 1, N >= 4) at planet modes; harmless where the tuning
suppresses it. A repeated (degenerate) frequency of one kind is one mode of the diagram.
All lines are orders of the input shaft (fixed
ratios), so each is a straight line through the origin of the speed-frequency plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planetary_ros.dsp.unjudged import NaturalFrequency
from planetary_ros.gears.phasing import law
from planetary_ros.runs.analyse import natural_frequencies
from planetary_ros.runs.analyse_all import RunAnalysis, WindowRecord
from planetary_ros.tuning_class import excites_planet_modes, translational_sidebands


@dataclass(frozen=True)
class OrderLine:
    """A line of the diagram: frequency = ``hz_per_rpm`` x input speed.

    Attributes:
        stage, harmonic: the mesh family and l.
        sideband: 0 for l f_m (rotation), +1 / -1 for l f_m +/- f_c (translation).
        hz_per_rpm: its slope [Hz/rpm].
        predicted: the law's class in the line's direction ("TE", "RS", ...; "" if none).
    """

    stage: int
    harmonic: int
    sideband: int
    hz_per_rpm: float
    predicted: str

    @property
    def name(self) -> str:
        side = {0: "", 1: f"+f_c{self.stage}", -1: f"-f_c{self.stage}"}[self.sideband]
        return f"{self.harmonic}f_m{self.stage}{side}"

    @property
    def direction(self) -> str:
        return "rotational" if self.sideband == 0 else "translational"


@dataclass(frozen=True)
class Crossing:
    """Where an order line meets a natural frequency within the run's speeds.

    Attributes:
        line: the order line; speed_rpm, frequency_hz: the meeting point.
        mode: the natural mode (frequency, kind).
        resonant: the law excites the line in this kind of mode (see the module text).
    """

    line: OrderLine
    speed_rpm: float
    frequency_hz: float
    mode: NaturalFrequency
    resonant: bool

    @property
    def why(self) -> str:
        """What the law says of this meeting, in words (a planet mode is driven by a
        harmonic the law suppresses in both directions, so its rotational class alone
        would read as a contradiction)."""
        kind = self.mode.type
        if kind == "planet":
            return "TS RS: " + ("drives" if self.resonant else "spares") + " the planets' modes"
        if self.resonant:
            return f"{self.line.predicted}: excited in this mode's direction"
        return f"{self.line.predicted or 'not predicted'}: kept from this mode by the tuning"

    def to_dict(self) -> dict[str, object]:
        """As ``analyse --campbell --json`` prints it (docs/cli.md)."""
        return {
            "line": self.line.name,
            "stage": self.line.stage,
            "harmonic": self.line.harmonic,
            "direction": self.line.direction,
            "predicted": self.line.predicted,
            "speed_rpm": self.speed_rpm,
            "frequency_hz": self.frequency_hz,
            "mode_hz": self.mode.frequency_hz,
            "mode": self.mode.kind,
            "resonant": self.resonant,
        }


@dataclass
class CampbellData:
    """What the Campbell figure draws, and its crossings (checked on the data)."""

    config_name: str
    speed_range_rpm: tuple[float, float]
    lines: list[OrderLine]
    modes: list[NaturalFrequency]
    crossings: list[Crossing]
    records: list[WindowRecord] = field(repr=False, default_factory=list)
    frequency_limit_hz: float = 0.0


def distinct_modes(modes: list[NaturalFrequency], rel: float = 1e-3) -> list[NaturalFrequency]:
    """One of each repeated frequency of one kind (a degenerate pair of translational
    modes); modes of different kinds stay apart however close."""
    out: list[NaturalFrequency] = []
    for m in sorted(modes, key=lambda m: (m.kind, m.frequency_hz)):
        last = out[-1] if out else None
        if (
            last
            and last.kind == m.kind
            and abs(m.frequency_hz - last.frequency_hz) <= rel * m.frequency_hz
        ):
            continue
        out.append(m)
    return sorted(out, key=lambda m: m.frequency_hz)


def _tuning_factors(run: RunAnalysis) -> dict[tuple[int, int], tuple[int, int]]:
    """(stage, harmonic) -> (k, N), from the law of the bag's gear set (empty without it)."""
    if run.config is None:
        return {}
    harmonics = max((h for _, h, _ in run.tallies), default=0)
    return {
        (e.stage, e.harmonic): (e.k, run.config.stages[e.stage - 1].planets)
        for e in law(run.config, harmonics)
    }


def _measured_sidebands(run: RunAnalysis, stage: int, harmonic: int) -> set[int]:
    """Without the gear set: the side the windows measured stronger most often."""
    votes = [
        1 if r.translational_frequency_hz > r.frequency_hz else -1
        for w in run.records
        for r in w.lines
        if (r.stage, r.harmonic) == (stage, harmonic)
    ]
    return {1 if sum(votes) >= 0 else -1} if votes else {1, -1}


def campbell(run: RunAnalysis, frequency_limit_hz: float | None = None) -> CampbellData:
    """The diagram of a run analysed window by window.

    Raises:
        ValueError: a run without windows or without its rig's lines.
    """
    if not run.records or run.lines is None:
        raise ValueError("campbell: the run has no analysed windows")
    speeds = [w.input_speed_rpm for w in run.records]
    lo, hi = min(speeds), max(speeds)
    rpm0 = run.lines.input_hz * 60.0
    predicted = {
        (t.stage, t.harmonic): (
            str(t.predicted_translational or ""),
            str(t.predicted_rotational or ""),
        )
        for t in run.tallies.values()
    }
    harmonics = sorted({(t.stage, t.harmonic) for t in run.tallies.values()})
    factors = _tuning_factors(run)
    lines = []
    resonant_with: dict[OrderLine, set[str]] = {}
    for stage, harmonic in harmonics:
        st = run.lines.stages[stage - 1]
        pt, pr = predicted.get((stage, harmonic), ("", ""))
        kn = factors.get((stage, harmonic))
        sides = translational_sidebands(*kn) if kn else _measured_sidebands(run, stage, harmonic)
        for side in (0, -1, 1):
            f = harmonic * st.mesh_hz + side * st.carrier_hz
            ln = OrderLine(stage, harmonic, side, abs(f) / rpm0, pr if side == 0 else pt)
            lines.append(ln)
            excites = set()
            if side == 0:
                if pr.endswith("E"):
                    excites.add("rotational")
                if kn and excites_planet_modes(*kn):
                    excites.add("planet")
            elif pt.endswith("E") and side in sides:
                excites.add("translational")
            resonant_with[ln] = excites
    # To the band the windows judged in: a harmonic chosen at the run's lowest speed leaves
    # the band at its highest and is indeterminate there, which says nothing of the gears.
    judged_top = max(
        (
            max(r.frequency_hz, r.translational_frequency_hz)
            for w in run.records
            for r in w.lines
            if not r.translational_cause == r.rotational_cause == "indeterminate"
        ),
        default=math.inf,
    )
    top = frequency_limit_hz or min(
        1.2 * max(ln.hz_per_rpm for ln in lines) * hi, 1.05 * judged_top
    )
    modes = distinct_modes([m for m in natural_frequencies(run.config) if m.frequency_hz <= top])
    crossings = []
    for ln in lines:
        # l f_m meets the rotational and the planet modes; its sidebands the translational.
        meets = ("rotational", "planet") if ln.sideband == 0 else ("translational",)
        for m in modes:
            speed = m.frequency_hz / ln.hz_per_rpm
            kind = m.type
            if lo <= speed <= hi and kind in meets:
                crossings.append(Crossing(ln, speed, m.frequency_hz, m, kind in resonant_with[ln]))
    crossings.sort(key=lambda c: (c.speed_rpm, c.frequency_hz))
    return CampbellData(run.config_name, (lo, hi), lines, modes, crossings, run.records, top)
