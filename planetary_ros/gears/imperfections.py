"""Gear errors and drive speed ripple: what makes a simulated run look measured.

All are off by default and, when on, deterministic for a seed. Each gear error enters as a
transmission error along the mesh's line of action, added to the deflection L of the
meshes it touches (the standard way to excite a lumped gear model by errors):

- eccentricity (or radial run-out) E of a gear at a random angle beta: its centre sits E
  off its axis and turns with it, so a mesh n sees E sin((Omega_gear - Omega_c) tau +
  beta - psi_n -+ alpha), once per turn of the gear relative to the carrier; a planet's
  enters both its meshes with the planet's sign;
- tooth profile error: a sinusoid at the mesh frequency with amplitude spread from gear
  pair to gear pair (``profile_spread``, relative) and a random phase per pair, so the
  planets no longer carry identical errors, as on a real gear set;
- drive speed ripple: the motor's speed swings by ``speed_ripple`` (relative) at
  ``speed_ripple_hz``, which moves every nominal angle and the mesh frequencies with it
  (see :func:`planetary_ros.gears.dynamics.nominal_clock`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_ros.errors import InputError
from planetary_ros.gears.dynamics import (
    M_BEARING,
    M_CENTRAL,
    M_FREQUENCY,
    M_PHASE,
    M_PSI0,
    M_SIN_ALPHA,
)
from planetary_ros.gears.model import Model


@dataclass(frozen=True)
class Imperfections:
    """Gear errors and drive ripple (all zero: a perfect gear set at constant speed).

    Attributes:
        sun_eccentricity_m, planet_eccentricity_m, ring_eccentricity_m: E per gear [m].
        profile_error_m: tooth profile error amplitude at the mesh frequency [m].
        profile_spread: relative spread of the profile error between gear pairs [-].
        speed_ripple: peak relative speed deviation of the drive [-], e.g. 0.01.
        speed_ripple_hz: frequency of the ripple [Hz].
        seed: seed of the random angles, phases and spreads.
    """

    sun_eccentricity_m: float = 0.0
    planet_eccentricity_m: float = 0.0
    ring_eccentricity_m: float = 0.0
    profile_error_m: float = 0.0
    profile_spread: float = 0.0
    speed_ripple: float = 0.0
    speed_ripple_hz: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for key in (
            "sun_eccentricity_m",
            "planet_eccentricity_m",
            "ring_eccentricity_m",
            "profile_error_m",
            "profile_spread",
            "speed_ripple_hz",
        ):
            if getattr(self, key) < 0:
                raise InputError(f"imperfections.{key}: {getattr(self, key)!r}: must be >= 0")
        if not 0 <= self.speed_ripple < 0.5:
            raise InputError(
                f"imperfections.speed_ripple: {self.speed_ripple!r}: must be in [0, 0.5)"
            )
        if self.speed_ripple > 0 and not self.speed_ripple_hz > 0:
            raise InputError(
                f"imperfections.speed_ripple_hz: {self.speed_ripple_hz!r}: "
                "must be > 0 with a ripple"
            )

    @property
    def any_gear_error(self) -> bool:
        return any(
            (
                self.sun_eccentricity_m,
                self.planet_eccentricity_m,
                self.ring_eccentricity_m,
                self.profile_error_m,
            )
        )


def apply(model: Model, imp: Imperfections) -> None:
    """Write the transmission-error table and the ripple of ``imp`` into ``model``."""
    model.ripple[:] = (imp.speed_ripple, 2 * math.pi * imp.speed_ripple_hz)
    if not imp.any_gear_error:
        model.mesh_errors = np.zeros((model.meshes.shape[0], 0, 3))
        return
    rng = np.random.default_rng(imp.seed)
    d = model.dofs
    kin = model.kin
    meshes = model.meshes
    table = np.zeros((meshes.shape[0], 3, 3))
    # One random angle per gear, one phase and spread per mesh.
    gear_angle: dict[tuple, float] = {}

    def angle(key: tuple) -> float:
        if key not in gear_angle:
            gear_angle[key] = float(rng.uniform(0, 2 * math.pi))
        return gear_angle[key]

    for j in range(meshes.shape[0]):
        central = int(meshes[j, M_CENTRAL])
        stage = next(
            i for i in range(len(d.stage_base)) if d.stage_base[i] <= central < d.stage_base[i] + 9
        )
        kind = "sun" if central == d.member(stage, "sun") else "ring"
        sk = kin.stages[stage]
        w_c = 2 * math.pi * sk.carrier_hz
        psi0 = meshes[j, M_PSI0]
        signed_alpha = math.asin(meshes[j, M_SIN_ALPHA])
        base_phase = -psi0 - signed_alpha
        central_hz = sk.sun_hz if kind == "sun" else sk.ring_hz
        ecc = imp.sun_eccentricity_m if kind == "sun" else imp.ring_eccentricity_m
        table[j, 0] = (
            ecc,
            2 * math.pi * central_hz - w_c,
            angle((stage, kind)) + base_phase,
        )
        planet = int(meshes[j, M_BEARING])
        # The planet term enters L with a minus: a phase of pi.
        table[j, 1] = (
            imp.planet_eccentricity_m,
            2 * math.pi * sk.planet_hz - w_c,
            angle((stage, "planet", planet)) + base_phase + math.pi,
        )
        amp = imp.profile_error_m * max(0.0, 1.0 + imp.profile_spread * rng.standard_normal())
        table[j, 2] = (
            amp,
            2 * math.pi * meshes[j, M_FREQUENCY],
            -2 * math.pi * meshes[j, M_PHASE] + float(rng.uniform(0, 2 * math.pi)),
        )
    model.mesh_errors = table
