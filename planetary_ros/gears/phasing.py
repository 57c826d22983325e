"""Mesh phasing and the phase-tuning law (the paper's Section 2, Table 1; Parker & Lin 2004).

This module is the single source of the law of a gear set (the rule from k to classes is
:func:`planetary_ros.tuning_class.classify`): the CLI's ``tuning``, the rig info the nodes
publish, and the analyser's comparison all call :func:`law` (or :func:`predicted`, the same
law keyed for the comparison).

Conventions (docs/model.md):

- Planets are numbered n = 1..N in the carrier's sense of rotation, planet 1 at
  psi_1 = 0, psi_n = 2 pi (n - 1) / N.
- Sun-planet phase gamma_sn = mod(Zs psi_n / 2 pi, 1): mesh n runs gamma_sn mesh periods
  behind mesh 1, k_sn(t) = k_s(t - gamma_sn T_m).
- Ring-planet phase, as the paper's Tables 3-5 list it: gamma_rn = mod(Zr psi_n / 2 pi, 1).
  Parker & Lin write -Zr psi_n / 2 pi; under the assembly condition (Zs + Zr)/N integer,
  their value equals gamma_sn, i.e. all meshes of planet n lag planet 1's by the same
  time. The model uses that lag: k_rn(t) = k_r(t - gamma_sn T_m - gamma_rs T_m).
- gamma_rs, the ring mesh relative to the sun mesh on one planet, comes from the contact
  geometry (:func:`planetary_ros.gears.geometry.sun_ring_phase`).

The law (the paper's Eqs. 6-8, Table 1): with k = mod(l Zs, N), harmonic l of a stage's mesh
frequency excites the central members' rotation when k = 0 (RE, else RS) and their
translation when k = 1 or N - 1 (TE, else TS). In two stages each mesh-frequency family
keeps its own stage's k in every central member (Table 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planetary_ros.gears import geometry
from planetary_ros.gears.config import GearConfig, Stage
from planetary_ros.tuning_class import Prediction, TuningClass, classify, tuning_factor

__all__ = [
    "LawEntry",
    "StagePhasing",
    "classify",
    "law",
    "planet_angles",
    "predicted",
    "stage_phasing",
    "translational_lines_hz",
    "tuning_factor",
]


@dataclass(frozen=True)
class StagePhasing:
    """Mesh phases of one stage.

    Attributes:
        planet_angles_rad: psi_n [rad].
        sun_planet: gamma_sn [cycles in 0..1).
        ring_planet: gamma_rn in the paper's convention [cycles in 0..1).
        sun_ring: gamma_rs [cycles in 0..1).
    """

    planet_angles_rad: tuple[float, ...]
    sun_planet: tuple[float, ...]
    ring_planet: tuple[float, ...]
    sun_ring: float


@dataclass(frozen=True)
class LawEntry:
    """Predicted class of harmonic ``harmonic`` of stage ``stage``'s mesh frequency."""

    stage: int
    harmonic: int
    k: int
    translational: TuningClass  # TE or TS
    rotational: TuningClass  # RE or RS
    planets: int = 0

    @property
    def prediction(self) -> Prediction:
        return Prediction(self.translational, self.rotational, self.k, self.planets)

    def to_dict(self) -> dict[str, object]:
        return {
            "stage": self.stage,
            "harmonic": self.harmonic,
            "k": self.k,
            "translational": str(self.translational),
            "rotational": str(self.rotational),
        }


def planet_angles(planets: int) -> tuple[float, ...]:
    """Equally spaced planet positions psi_n [rad]."""
    return tuple(2 * math.pi * n / planets for n in range(planets))


def _frac(x: float) -> float:
    # Exact for the rational phases of equally spaced planets: round away float noise.
    return round(x % 1.0, 12) % 1.0


def stage_phasing(stage: Stage) -> StagePhasing:
    n = stage.planets
    psi = planet_angles(n)
    return StagePhasing(
        planet_angles_rad=psi,
        sun_planet=tuple(_frac(stage.zs * j / n) for j in range(n)),
        ring_planet=tuple(_frac(stage.zr * j / n) for j in range(n)),
        sun_ring=geometry.sun_ring_phase(
            stage.zs, stage.zr, stage.zp, stage.module_m, stage.pressure_angle_rad
        ),
    )


def law(cfg: GearConfig, harmonics: int) -> list[LawEntry]:
    """The predicted law for harmonics 1..``harmonics`` of every stage's mesh frequency."""
    entries = []
    for i, stage in enumerate(cfg.stages, start=1):
        for order in range(1, harmonics + 1):
            k = tuning_factor(order, stage.zs, stage.planets)
            p = classify(k, stage.planets)
            entries.append(LawEntry(i, order, k, p.translational, p.rotational, stage.planets))
    return entries


def predicted(cfg: GearConfig, harmonics: int) -> dict[tuple[int, int], Prediction]:
    """The law keyed by (stage, harmonic): what the analysis is compared against."""
    return {(e.stage, e.harmonic): e.prediction for e in law(cfg, harmonics)}


def translational_lines_hz(
    harmonic: int, mesh_hz: float, carrier_hz: float, k: int, planets: int
) -> tuple[float, ...]:
    """Where a fixed-frame sensor sees harmonic l's translational excitation [Hz]; empty for TS.

    The net translational force of harmonic l rotates in the carrier frame at l f_m:
    forward (in the carrier's sense) when l Zs = 1 (mod N), backward when l Zs = -1. A
    fixed sensor adds the carrier's rotation: l f_m + f_c forward, |l f_m - f_c| backward.
    For N = 2 both hold at once (a force along one line), so both lines appear.
    """
    lines = []
    if (k - 1) % planets == 0:
        lines.append(harmonic * mesh_hz + carrier_hz)
    if (k + 1) % planets == 0:
        lines.append(abs(harmonic * mesh_hz - carrier_hz))
    return tuple(lines)
