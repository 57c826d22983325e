"""``planetary-rig identify``: which planet count and residue each stage's signals show.

For foreign data and assembly checks: the bag is analysed as ``analyse`` does (its mesh and
carrier frequencies from the rig info or ``--config``), and every law a stage could have
had (k = mod(l r, N), :mod:`planetary_ros.dsp.verdict`) is scored on the signals alone;
the tooth counts are never read. r and N - r give the same classes and are told apart by
the side of their translational lines (l f_m + f_c or |l f_m - f_c|); laws with equal
lines over the judged harmonics cannot be told apart by any measurement: a candidate lists
its equivalents.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.dsp.verdict import Candidate, VerdictSettings, evidence, ranked
from planetary_ros.runs.analyse import analyse_bag

#: What every identification says once: r and N - r are told apart by sidebands alone.
MIRROR_NOTE = (
    "r and N - r give the same classes (a law's mirror image) and are told apart only by "
    "the sideband their translational lines sit on; laws listed as equivalent cannot be "
    "told apart"
)


@dataclass
class StageIdentity:
    """The candidates of one stage, best first."""

    stage: int
    mesh_frequency_hz: float
    candidates: list[Candidate]

    @property
    def best(self) -> Candidate | None:
        return self.candidates[0] if self.candidates else None

    @property
    def margin(self) -> float | None:
        """The best candidate's score over the next one's (how clearly it stands out)."""
        if len(self.candidates) < 2:
            return None
        return self.candidates[0].score - self.candidates[1].score

    def to_dict(self, top: int) -> dict[str, Any]:
        best = self.best
        return {
            "stage": self.stage,
            "mesh_frequency_hz": self.mesh_frequency_hz,
            "best": None if best is None else {"planets": best.planets, "residue": best.residue},
            "margin": None if self.margin is None else round(self.margin, 4),
            "candidates": [c.to_dict() for c in self.candidates[:top]],
        }


@dataclass
class Identification:
    """What the signals of a bag show of each stage."""

    config_name: str
    window_s: float
    stages: list[StageIdentity]
    warnings: list[str] = field(default_factory=list)

    def to_json(self, top: int = 10) -> dict[str, Any]:
        return {
            "config": self.config_name,
            "window_s": self.window_s,
            "stages": [s.to_dict(top) for s in self.stages],
            "note": MIRROR_NOTE,
            "warnings": self.warnings,
        }


def identify_bag(
    path: str | Path,
    settings: AnalysisSettings = DEFAULT,
    config: str | None = None,
    max_planets: int = VerdictSettings().max_planets,
) -> Identification:
    """Rank every candidate law of every stage of a bag on its signals.

    Raises:
        BagError: as :func:`planetary_ros.runs.analyse.analyse_bag`.
    """
    analysis = analyse_bag(path, settings, config=config)
    vs = VerdictSettings.from_thresholds(settings.thresholds, max_planets=max_planets)
    mesh = {e.stage: e.rotational.line.frequency_hz / e.harmonic for e in analysis.result.entries}
    stages = [
        StageIdentity(ev.stage, mesh.get(ev.stage, float("nan")), ranked(ev, max_planets))
        for ev in evidence(analysis.result.observations(), vs)
    ]
    return Identification(analysis.config_name, analysis.window_s, stages, analysis.warnings)
