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
- ISO 1328-1 flank tolerance class (``accuracy_grade``, :mod:`.accuracy`): every gear
  drawn tooth by tooth within its class. A gear's cumulative pitch deviation F_p(theta)
  repeats once per turn of the gear relative to the carrier; its orders 1..K enter a mesh
  as ``cos(alpha) A_k sin(k theta + phi_k)`` (transverse pitch on the reference circle to
  the line of action), theta being the body angle of the flank in contact at that mesh.
  Each gear's profile error adds a mesh-frequency sinusoid, and each carrier pin's
  position error (tangential e_t, radial e_r) a constant ``-(e_t cos(alpha) -+ e_r
  sin(alpha))`` to both meshes of its planet (the planet's nominal centre moved by the
  pin error: a term with w = 0);
- drive speed ripple: the motor's speed swings by ``speed_ripple`` (relative) at
  ``speed_ripple_hz``, which moves every nominal angle and the mesh frequencies with it
  (see :func:`planetary_ros.gears.dynamics.profile_clock`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_ros.gears.accuracy import GearSetErrors, check_class, draw_gear_set
from planetary_ros.gears.dynamics import (
    M_BEARING,
    M_CENTRAL,
    M_FREQUENCY,
    M_PHASE,
    M_PSI0,
    M_SIGN_PLANET,
    M_SIN_ALPHA,
)
from planetary_ros.gears.errors import ModelError
from planetary_ros.gears.model import Model
from planetary_ros.gears.validation import MAX_PIN_POSITION_ERROR_M


@dataclass(frozen=True)
class Imperfections:
    """Gear errors and drive ripple (all zero: a perfect gear set at constant speed).

    Attributes:
        sun_eccentricity_m, planet_eccentricity_m, ring_eccentricity_m: E per gear [m].
        profile_error_m: tooth profile error amplitude at the mesh frequency [m].
        profile_spread: relative spread of the profile error between gear pairs [-].
        speed_ripple: peak relative speed deviation of the drive [-], e.g. 0.01.
        speed_ripple_hz: frequency of the ripple [Hz].
        seed: seed of the random angles, phases and spreads, and of the graded draw.
        accuracy_grade: ISO 1328-1:2013 flank tolerance class of every gear, 1..11
            (0: none); adds to the errors above.
        pin_position_error_m: the carrier pins' position tolerance with a grade [m]
            (None: :func:`.accuracy.pin_position_tolerance_m` of the grade).
    """

    sun_eccentricity_m: float = 0.0
    planet_eccentricity_m: float = 0.0
    ring_eccentricity_m: float = 0.0
    profile_error_m: float = 0.0
    profile_spread: float = 0.0
    speed_ripple: float = 0.0
    speed_ripple_hz: float = 0.0
    seed: int = 0
    accuracy_grade: int = 0
    pin_position_error_m: float | None = None

    def __post_init__(self) -> None:
        if self.accuracy_grade != 0:
            check_class(self.accuracy_grade, "imperfections.accuracy_grade")
        pin = self.pin_position_error_m
        if pin is not None and not 0 <= pin <= MAX_PIN_POSITION_ERROR_M:
            raise ModelError.at(
                "imperfections.pin_position_error_m",
                pin,
                f"must be in [0, {MAX_PIN_POSITION_ERROR_M:g}] m",
            )
        for key in (
            "sun_eccentricity_m",
            "planet_eccentricity_m",
            "ring_eccentricity_m",
            "profile_error_m",
            "profile_spread",
            "speed_ripple_hz",
        ):
            if getattr(self, key) < 0:
                raise ModelError.at(f"imperfections.{key}", getattr(self, key), "must be >= 0")
        if not 0 <= self.speed_ripple < 0.5:
            raise ModelError.at(
                "imperfections.speed_ripple", self.speed_ripple, "must be in [0, 0.5)"
            )
        if self.speed_ripple > 0 and not self.speed_ripple_hz > 0:
            raise ModelError.at(
                "imperfections.speed_ripple_hz", self.speed_ripple_hz, "must be > 0 with a ripple"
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
    tables = []
    if imp.any_gear_error:
        tables.append(_named_terms(model, imp))
    if imp.accuracy_grade:
        errors = draw_gear_set(model.cfg, imp.accuracy_grade, imp.seed, imp.pin_position_error_m)
        tables.append(graded_terms(model, errors))
    if not tables:
        model.mesh_errors = np.zeros((model.meshes.shape[0], 0, 3))
        return
    model.mesh_errors = np.concatenate(tables, axis=1)


@dataclass(frozen=True)
class _MeshPlace:
    """Where mesh j sits: its stage, its central member, its planet."""

    stage: int
    kind: str  # "sun" or "ring"
    planet: int  # index within the stage
    central_hz: float
    planet_hz: float
    carrier_hz: float


def _place(model: Model, j: int) -> _MeshPlace:
    d = model.dofs
    central = int(model.meshes[j, M_CENTRAL])
    stage = next(
        i for i in range(len(d.stage_base)) if d.stage_base[i] <= central < d.stage_base[i] + 9
    )
    kind = "sun" if central == d.member(stage, "sun") else "ring"
    first = sum(model.dofs.planets[:stage])
    planet = int(model.meshes[j, M_BEARING]) - first
    sk = model.kin.stages[stage]
    return _MeshPlace(
        stage,
        kind,
        planet,
        sk.sun_hz if kind == "sun" else sk.ring_hz,
        sk.planet_hz,
        sk.carrier_hz,
    )


def _constant(value: float) -> tuple[float, float, float]:
    """A constant transmission error as a term a sin(0 tau + phi)."""
    return (abs(value), 0.0, math.copysign(math.pi / 2, value))


def graded_terms(model: Model, errors: GearSetErrors) -> np.ndarray:
    """(M, 2K + 2, 3) terms of a graded gear set: K cumulative-pitch orders of the central
    gear and K of the planet, the pair's profile error, the planet's pin error.

    Body angle of the flank in contact: the contact sits on the line of centres, at the
    planet's direction psi_n(tau) from the central gear and at psi_n + pi (sun side) or
    psi_n (ring side) from the planet, so a gear turning at Omega relative to the carrier
    meets it at theta = psi_n0 + offset - (Omega - Omega_c) tau, and order k of F_p gives
    ``A_k sin(k (Omega - Omega_c) tau - k (psi_n0 + offset) - phi_k + pi)``. A planet
    tooth ahead on the planet's body closes the sun mesh and opens the ring mesh: the
    planet's terms carry the mesh's planet sign, as its rotation does in L.
    """
    meshes = model.meshes
    k_orders = max(g.order_amplitude_m.size for stage in errors.gears for g in stage.values())
    table = np.zeros((meshes.shape[0], 2 * k_orders + 2, 3))
    for j in range(meshes.shape[0]):
        at = _place(model, j)
        stage = model.cfg.stages[at.stage]
        cos_a = math.cos(stage.pressure_angle_rad)
        psi0 = meshes[j, M_PSI0]
        gears = errors.gears[at.stage]
        central = gears[at.kind]
        planet = gears[f"planet{at.planet}"]
        sign = meshes[j, M_SIGN_PLANET]
        w_c = 2 * math.pi * at.carrier_hz
        rows = (
            (central, 2 * math.pi * at.central_hz - w_c, 0.0, 1.0, 0),
            (
                planet,
                2 * math.pi * at.planet_hz - w_c,
                math.pi if at.kind == "sun" else 0.0,
                sign,
                k_orders,
            ),
        )
        for gear, w_rel, offset, s, col in rows:
            for k, (a, phi) in enumerate(
                zip(gear.order_amplitude_m, gear.order_phase_rad, strict=True), start=1
            ):
                table[j, col + k - 1] = (
                    cos_a * a,
                    k * w_rel,
                    -k * (psi0 + offset) - phi + math.pi + (0.0 if s > 0 else math.pi),
                )
        # Profile: the two flanks' mesh-frequency sinusoids added as phasors.
        flank = 0 if at.kind == "sun" else 1
        phasor = central.profile_amplitude_m * np.exp(1j * central.profile_phase_rad[0])
        phasor += planet.profile_amplitude_m * np.exp(1j * planet.profile_phase_rad[flank])
        table[j, 2 * k_orders] = (
            abs(phasor),
            2 * math.pi * meshes[j, M_FREQUENCY],
            -2 * math.pi * meshes[j, M_PHASE] + float(np.angle(phasor)),
        )
        pins = errors.pins[at.stage]
        # The planet's centre moved by the pin error e: L changes by -d . e, with d the
        # line of action: d . t = cos(alpha), d . r = -sin(signed alpha).
        e_t = pins.tangential_m[at.planet]
        e_r = pins.radial_m[at.planet]
        table[j, 2 * k_orders + 1] = _constant(-(e_t * cos_a - e_r * meshes[j, M_SIN_ALPHA]))
    return table


def _named_terms(model: Model, imp: Imperfections) -> np.ndarray:
    """(M, 3, 3): the eccentricities and the profile error named in micrometres."""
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
    return table
