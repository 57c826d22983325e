"""``planetary-rig compare A B``: two runs side by side, harmonic by harmonic.

Each bag is analysed as ``analyse`` does (:func:`planetary_ros.runs.analyse.analyse_bag`);
entries are paired by (mesh family, harmonic, member). For each pair: the measured classes
of both runs, their predicted classes, the level difference in dB (B against A, at each
run's own line frequencies: two gear sets have different mesh frequencies), and whether
the classes differ where the laws say they should. Use it for simulated against measured,
or for two tuning designs (model1 against model3: the second stage flips between
translational and rotational excitation).
"""

from __future__ import annotations

import math
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planetary_ros.dsp.analysis import Entry
from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.runs.analyse import BagAnalysis, analyse_bag
from planetary_ros.runs.window_pool import forked_pool, worker_lost


def _db(b: float, a: float) -> float | None:
    if a > 0 and b > 0:
        return 20.0 * math.log10(b / a)
    return None


@dataclass
class PairedEntry:
    """One (family, harmonic, member) in both runs."""

    a: Entry
    b: Entry

    @property
    def key(self) -> tuple[int, int, str]:
        return (self.a.stage, self.a.harmonic, self.a.member)

    @property
    def classes_equal(self) -> bool:
        """No class differs where both runs determined it (an indeterminate class, e.g. the
        rotation of a run without encoders, is not a difference)."""
        pairs = (
            (self.a.translational.measured, self.b.translational.measured),
            (self.a.rotational.measured, self.b.rotational.measured),
        )
        return all(x == y for x, y in pairs if x.determinate and y.determinate)

    @property
    def predicted_equal(self) -> bool:
        a, b = self.a, self.b
        return (a.translational.predicted, a.rotational.predicted) == (
            b.translational.predicted,
            b.rotational.predicted,
        )

    def floor_against_floor(self, direction: str) -> bool:
        """The line is suppressed in both runs in ``direction`` ("translational" or
        "rotational"): its level difference compares one floor with another and says
        little of the gears (the figure greys it, the table puts it in brackets)."""
        return all(str(e.judgement(direction).measured).endswith("S") for e in (self.a, self.b))

    @property
    def as_predicted(self) -> bool:
        """Both runs agree with their own law (so any difference is the predicted one)."""
        return self.a.agree and self.b.agree

    def to_dict(self) -> dict[str, Any]:
        a, b = self.a, self.b
        at, ar, bt, br = a.translational, a.rotational, b.translational, b.rotational
        return {
            "stage": a.stage,
            "harmonic": a.harmonic,
            "member": a.member,
            "a_translational": str(at.measured),
            "a_rotational": str(ar.measured),
            "b_translational": str(bt.measured),
            "b_rotational": str(br.measured),
            "a_predicted_translational": str(at.predicted or ""),
            "a_predicted_rotational": str(ar.predicted or ""),
            "b_predicted_translational": str(bt.predicted or ""),
            "b_predicted_rotational": str(br.predicted or ""),
            "a_translational_frequency_hz": at.line.frequency_hz,
            "b_translational_frequency_hz": bt.line.frequency_hz,
            "a_rotational_frequency_hz": ar.line.frequency_hz,
            "b_rotational_frequency_hz": br.line.frequency_hz,
            "translational_db_difference": _db(bt.line.amplitude, at.line.amplitude),
            # Only levels of one channel compare (an encoder's rad/s^2 against a torque's
            # N m says nothing).
            "rotational_db_difference": _db(br.line.amplitude, ar.line.amplitude)
            if ar.channel == br.channel
            else None,
            "translational_floor_against_floor": self.floor_against_floor("translational"),
            "rotational_floor_against_floor": self.floor_against_floor("rotational"),
            "classes_equal": self.classes_equal,
            "predicted_equal": self.predicted_equal,
            "as_predicted": self.as_predicted,
        }


@dataclass
class Comparison:
    """Two analysed runs and their paired entries."""

    a: BagAnalysis
    b: BagAnalysis
    a_path: Path
    b_path: Path
    pairs: list[PairedEntry] = field(default_factory=list)

    @property
    def classes_differ(self) -> int:
        return sum(not p.classes_equal for p in self.pairs)

    @property
    def predicted_differ(self) -> int:
        return sum(not p.predicted_equal for p in self.pairs)

    @property
    def differences_as_predicted(self) -> bool:
        """Every pair agrees with its own law in both runs, with determinate classes where
        the laws differ: the runs differ exactly where, and how, the laws say."""
        return all(p.as_predicted for p in self.pairs) and all(
            all(j.measured.determinate for e in (p.a, p.b) for _, j in e.judgements())
            for p in self.pairs
            if not p.predicted_equal
        )

    def to_json(self) -> dict[str, Any]:
        def run(path: Path, r: BagAnalysis) -> dict[str, Any]:
            return {
                "bag": str(path),
                "config": r.config_name,
                "measured_input_speed_rpm": r.result.measured_input_hz * 60,
                "all_agree": r.result.all_agree,
                "disagreements": r.result.disagreements,
                "indeterminate": r.result.indeterminate,
                **r.result.verdict_json(),
                "warnings": r.warnings,
            }

        return {
            "a": run(self.a_path, self.a),
            "b": run(self.b_path, self.b),
            "entries": [p.to_dict() for p in self.pairs],
            "summary": {
                "entries": len(self.pairs),
                "classes_differ": self.classes_differ,
                "predicted_differ": self.predicted_differ,
                "differences_as_predicted": self.differences_as_predicted,
            },
        }


def compare_bags(
    a: str | Path, b: str | Path, settings: AnalysisSettings = DEFAULT, workers: int = 1
) -> Comparison:
    """Analyse both bags and pair their entries (those present in both). With ``workers``
    > 1, B is analysed on a forked process while this one analyses A (the same function
    on each: the same result as one after the other, in half the time on two cores)."""
    if workers > 1:
        # Forked before either bag's reader thread starts (a fork copies only this thread).
        with forked_pool(1) as pool:
            later = pool.submit(analyse_bag, b, settings)
            ra = analyse_bag(a, settings)
            try:
                rb = later.result()
            except BrokenProcessPool as exc:
                raise worker_lost(f"analysing {str(b)!r}", "run again") from exc
    else:
        ra, rb = analyse_bag(a, settings), analyse_bag(b, settings)
    return Comparison(ra, rb, Path(a), Path(b), pair_entries(ra, rb))


def pair_entries(a: BagAnalysis, b: BagAnalysis) -> list[PairedEntry]:
    """The entries present in both runs, paired by (family, harmonic, member), in A's order."""
    by_key = {(e.stage, e.harmonic, e.member): e for e in b.result.entries}
    return [
        PairedEntry(e, by_key[(e.stage, e.harmonic, e.member)])
        for e in a.result.entries
        if (e.stage, e.harmonic, e.member) in by_key
    ]
