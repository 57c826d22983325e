"""ISO 1328-1:2013 flank tolerances of a gear set, and gear deviations drawn within them.

This module owns what a flank tolerance class A means for the rig's gears, so a user can
name errors ("class 6") instead of choosing micrometres:

- :func:`tolerances`: the ISO 1328-1:2013 tolerance formulas (clause 5.3, "Tolerance
  values"), at class 5 times the class step sqrt(2)^(A - 5) (clause 5.2), in metres. The
  formulas take m_n, d and b in mm and give um:
  single pitch ``f_pT = (0.001 d + 0.4 m_n + 5)``, total cumulative pitch
  ``F_pT = (0.002 d + 0.55 sqrt(d) + 0.7 m_n + 12)``, total profile
  ``F_alphaT = (3.2 sqrt(m_n) + 0.22 sqrt(d) + 0.7)``, total helix
  ``F_betaT = (0.07 sqrt(d) + 0.45 sqrt(b) + 4.5)``, and radial runout ``F_rT = 0.9 F_pT``
  (the 2013 edition's runout tolerance, given in its annex). Unrounded by default, so each
  class is exactly sqrt(2) times the previous; ``rounded=True`` applies the edition's
  rounding rule (> 10 um: nearest 1 um; 5-10 um: nearest 0.5 um; < 5 um: nearest 0.1 um).
- :func:`draw_gear`: one gear "as made" in that class, tooth by tooth, from a seeded
  numpy Generator: the deviations a measuring machine would report (single pitch f_p per
  tooth, cumulative pitch F_p,k, runout F_r from an eccentricity, profile F_alpha per
  tooth), each filling half to all of its tolerance, so the gear is of that class and not
  of a finer one.
- :func:`pin_position_tolerance_m` and :func:`draw_pins`: the carrier's planet-pin
  position errors, which ISO 1328-1 does not cover.

Turning these deviations into transmission-error terms of the mesh table is
:mod:`planetary_ros.gears.imperfections`' job.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_ros.gears.config import GearConfig, Stage
from planetary_ros.gears.errors import ModelError

#: The flank tolerance classes of ISO 1328-1:2013 (clause 5.2): 1 (finest) to 11.
CLASSES = range(1, 12)
#: Cumulative-pitch orders kept as transmission-error terms (orders 1..K of the gear's turn
#: relative to the carrier). Runout puts most of the variance into order 1 and the
#: long-wave pitch error falls as 1/k^2, so few orders hold most of it: over 30 seeds of
#: the rig's gears at class 6, orders 1..3 / 4 / 6 / 8 hold 94 / 95 / 97 / 98 % of the
#: drawn cumulative pitch variance on average (the rest is tooth-to-tooth scatter, spread
#: flat up to order z/2). Each order is a sine per mesh per RK4 half step: K = 4 keeps
#: the graded run at about 2.5x the clean run's cost (K = 6: 4x).
FOURIER_ORDERS = 4
#: Share of F_pT given to the long-wave (Brownian) part of the cumulative pitch; runout
#: takes the rest.
LONG_WAVE_SHARE = 0.3


@dataclass(frozen=True)
class GearTolerances:
    """ISO 1328-1:2013 tolerances of one gear at one flank tolerance class (SI units).

    Attributes:
        gear: which gear ("sun1", "planet1", "ring2", ...; one entry for all planets of a
            stage: they share the geometry).
        teeth: tooth count z.
        module_m: normal module m_n (spur gears: the module) [m].
        reference_diameter_m: d = m_n z [m].
        face_width_m: b [m].
        accuracy_class: flank tolerance class A (1..11).
        single_pitch_m: f_pT [m].
        cumulative_pitch_m: total cumulative pitch F_pT [m].
        total_profile_m: F_alphaT [m].
        helix_m: total helix F_betaT [m].
        runout_m: radial runout F_rT [m].
    """

    gear: str
    teeth: int
    module_m: float
    reference_diameter_m: float
    face_width_m: float
    accuracy_class: int
    single_pitch_m: float
    cumulative_pitch_m: float
    total_profile_m: float
    helix_m: float
    runout_m: float


def class_step(accuracy_class: int) -> float:
    """sqrt(2)^(A - 5): ISO 1328-1:2013's step between neighbouring classes (clause 5.2)."""
    return math.sqrt(2.0) ** (accuracy_class - 5)


def check_class(accuracy_class: object, where: str = "accuracy class") -> int:
    """The class as an int.

    Raises:
        ModelError: not an integer in 1..11.
    """
    if isinstance(accuracy_class, bool) or not isinstance(accuracy_class, int):
        raise ModelError.at(where, accuracy_class, "must be an integer in 1..11")
    if accuracy_class not in CLASSES:
        raise ModelError.at(where, accuracy_class, "must be an integer in 1..11")
    return accuracy_class


def round_iso_um(value_um: float) -> float:
    """ISO 1328-1:2013's rounding of a calculated tolerance [um]: > 10 um to the nearest
    um, 5 to 10 um to the nearest 0.5 um, < 5 um to the nearest 0.1 um."""
    if value_um > 10.0:
        return float(round(value_um))
    if value_um >= 5.0:
        return round(value_um * 2.0) / 2.0
    return round(value_um, 1)


def tolerances(
    teeth: int,
    module_m: float,
    face_width_m: float,
    accuracy_class: int,
    *,
    gear: str = "",
    rounded: bool = False,
) -> GearTolerances:
    """The tolerances of one gear (ISO 1328-1:2013 clause 5.3 formulas; see the module).

    ``rounded`` applies the standard's rounding (:func:`round_iso_um`) to each value, the
    runout to 0.9 of the unrounded F_pT; unrounded (the default) keeps the exact sqrt(2)
    step between classes.

    Raises:
        ModelError: a class outside 1..11.
    """
    check_class(accuracy_class)
    m = module_m * 1e3
    d = m * teeth
    b = face_width_m * 1e3
    step = class_step(accuracy_class)
    f_pt = (0.001 * d + 0.4 * m + 5.0) * step
    cap_f_pt = (0.002 * d + 0.55 * math.sqrt(d) + 0.7 * m + 12.0) * step
    f_alpha = (3.2 * math.sqrt(m) + 0.22 * math.sqrt(d) + 0.7) * step
    f_beta = (0.07 * math.sqrt(d) + 0.45 * math.sqrt(b) + 4.5) * step
    f_r = 0.9 * cap_f_pt
    values = [f_pt, cap_f_pt, f_alpha, f_beta, f_r]
    if rounded:
        values = [round_iso_um(v) for v in values]
    um = [v * 1e-6 for v in values]
    return GearTolerances(gear, teeth, module_m, d * 1e-3, face_width_m, accuracy_class, *um)


def _stage_gears(stage: Stage) -> dict[str, int]:
    return {"sun": stage.zs, "planet": stage.zp, "ring": stage.zr}


def gear_set_tolerances(
    cfg: GearConfig, accuracy_class: int, *, rounded: bool = False
) -> list[GearTolerances]:
    """Tolerances of every gear of ``cfg``: sun, planet, ring of each stage."""
    out = []
    for i, stage in enumerate(cfg.stages):
        for name, teeth in _stage_gears(stage).items():
            out.append(
                tolerances(
                    teeth,
                    stage.module_m,
                    stage.face_width_m,
                    accuracy_class,
                    gear=f"{name}{i + 1}",
                    rounded=rounded,
                )
            )
    return out


@dataclass(frozen=True)
class GearDeviations:
    """One drawn gear: what a gear measuring machine would report, tooth by tooth.

    Attributes:
        tolerances: the class's tolerances the draw respects.
        single_pitch_m: f_p,i, i = 1..z: deviation of pitch i (tooth i-1 to tooth i) [m];
            they sum to zero over the turn.
        cumulative_pitch_m: F_p,k, k = 0..z-1: position of tooth k's flank along the
            reference circle relative to tooth 0 (the running sum of f_p) [m].
        profile_m: total profile deviation F_alpha of each tooth's loaded flank [m].
        eccentricity_m: offset e of the teeth's centre from the axis [m]; runout 2 e.
        eccentricity_angle_rad: direction of that offset on the gear body [rad].
        order_amplitude_m, order_phase_rad: orders 1..K of F_p over one turn,
            F_p(theta) ~ sum A_k sin(k theta + phi_k) (theta: body angle of the flank).
        kept_variance: share of F_p's variance (about its mean) that orders 1..K hold.
        profile_phase_rad: phase of the profile error's mesh-frequency sinusoid on this
            gear's loaded flank (the planet: sun-side flank, ring-side flank).
    """

    tolerances: GearTolerances
    single_pitch_m: np.ndarray
    cumulative_pitch_m: np.ndarray
    profile_m: np.ndarray
    eccentricity_m: float
    eccentricity_angle_rad: float
    order_amplitude_m: np.ndarray
    order_phase_rad: np.ndarray
    kept_variance: float
    profile_phase_rad: tuple[float, ...]

    @property
    def runout_m(self) -> float:
        """Radial runout F_r of the drawn gear (a ball probe sees 2 e) [m]."""
        return 2.0 * self.eccentricity_m

    @property
    def cumulative_range_m(self) -> float:
        """Total cumulative pitch deviation F_p = max - min of F_p,k [m]."""
        return float(np.ptp(self.cumulative_pitch_m))

    @property
    def profile_amplitude_m(self) -> float:
        """Mesh-frequency amplitude of this gear's profile error: half the teeth's mean
        F_alpha (a sinusoid's peak-to-peak is the total deviation) [m]."""
        return float(np.mean(self.profile_m)) / 2.0

    def truncated(self, theta_rad: np.ndarray) -> np.ndarray:
        """F_p at body angles ``theta_rad`` from orders 1..K alone [m]."""
        k = np.arange(1, self.order_amplitude_m.size + 1)
        arg = np.outer(theta_rad, k) + self.order_phase_rad
        return np.sin(arg) @ self.order_amplitude_m


def _utilisation(rng: np.random.Generator) -> float:
    """How much of a tolerance a gear of the class uses: half to all of it (a gear using
    less than 1/sqrt(2) of every tolerance would be of the finer class)."""
    return float(rng.uniform(0.5, 1.0))


def draw_gear(
    tol: GearTolerances,
    pressure_angle_rad: float,
    rng: np.random.Generator,
    flanks: int = 1,
    orders: int = FOURIER_ORDERS,
) -> GearDeviations:
    """Draw one gear of ``tol``'s class.

    The cumulative pitch F_p,k is the sum of three parts, as measured gears show:
    runout (an eccentricity e = F_r / 2, F_r half to all of F_rT, at a random angle: once
    per turn, amplitude e / cos(alpha) along the reference circle since the involute flank
    moves by e tan(alpha) for a radial offset e), a long-wave error (a Brownian bridge: the
    running sum of independent pitch increments made periodic, :data:`LONG_WAVE_SHARE` of
    F_pT), and tooth-to-tooth spacing scatter (independent tooth positions, scaled so the
    largest |f_p| is half to all of f_pT). If the sum's range exceeds a draw of half to
    all of F_pT, the whole sequence is scaled down to it: F_p, f_p and F_r stay within
    their tolerances. Profile: each tooth's F_alpha is 80-100 % of the gear's draw (half to
    all of F_alphaT), with one random phase per loaded flank.
    """
    z = tol.teeth
    theta = 2.0 * math.pi * np.arange(z) / z
    e = _utilisation(rng) * tol.runout_m / 2.0
    beta = float(rng.uniform(0.0, 2.0 * math.pi))
    runout = e / math.cos(pressure_angle_rad) * np.sin(theta + beta)
    steps = rng.standard_normal(z)
    walk = np.cumsum(steps) - np.arange(1, z + 1) / z * steps.sum()  # periodic bridge
    walk *= LONG_WAVE_SHARE * tol.cumulative_pitch_m / max(np.ptp(walk), 1e-300)
    scatter = rng.standard_normal(z)
    low = runout + walk
    target_fp = _utilisation(rng) * tol.single_pitch_m
    sigma = _scatter_scale(low, scatter, target_fp)
    cumulative = low + sigma * scatter
    target_range = _utilisation(rng) * tol.cumulative_pitch_m
    scale = min(1.0, target_range / max(np.ptp(cumulative), 1e-300))
    cumulative = (cumulative - cumulative[0]) * scale
    e *= scale
    # f_p,i = F_p,i - F_p,i-1 (index 0 is pitch 1; pitch z closes the turn on tooth 0).
    single = np.diff(np.append(cumulative, cumulative[0]))
    profile = _utilisation(rng) * tol.total_profile_m * rng.uniform(0.8, 1.0, z)
    phases = tuple(float(p) for p in rng.uniform(0.0, 2.0 * math.pi, flanks))
    amp, phase, kept = _orders(cumulative, orders)
    return GearDeviations(tol, single, cumulative, profile, e, beta, amp, phase, kept, phases)


def _scatter_scale(low: np.ndarray, scatter: np.ndarray, target: float) -> float:
    """sigma with max |diff(low + sigma scatter)| = target (bisection; 0 if the low
    orders alone reach it)."""

    def peak(s: float) -> float:
        c = low + s * scatter
        return float(np.max(np.abs(np.diff(np.append(c, c[0])))))

    if peak(0.0) >= target:
        return 0.0
    lo, hi = 0.0, 1.0
    while peak(hi) < target:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if peak(mid) < target else (lo, mid)
    return lo


def _orders(cumulative: np.ndarray, orders: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Orders 1..K of a periodic sequence over one turn as amplitude and phase of
    A_k sin(k theta + phi_k), and the share of its variance they hold."""
    z = cumulative.size
    k_max = min(orders, (z - 1) // 2)
    spectrum = np.fft.rfft(cumulative - cumulative.mean())
    x = spectrum[1 : k_max + 1]
    amp = 2.0 * np.abs(x) / z
    phase = np.angle(x) + math.pi / 2.0  # cos(a + p) = sin(a + p + pi/2)
    total = float(np.var(cumulative))
    kept = float(np.sum(amp**2) / 2.0 / total) if total > 0 else 1.0
    return amp, phase, min(kept, 1.0)


def pin_position_tolerance_m(stage: Stage, accuracy_class: int) -> float:
    """The carrier's pin position tolerance at flank class A [m], tangential and radial.

    ISO 1328-1 has no carrier tolerance. A carrier's pins are bored by indexing, like the
    teeth of a gear on the pin circle, so this takes the single-pitch tolerance f_pT of
    ISO 1328-1:2013 at that circle (d = 2a, the module of the stage): 6.4 um at class 5 and
    9.0 um at class 6 for the rig (a = 78 mm), inside the few to ~10 um usual for precision
    carriers of this size. Pin position error is the main cause of unequal load sharing in
    planetary sets (Bodas and Kahraman 2004, JSME Int. J. C 47(3) 908-915; Ligata, Kahraman
    and Singh 2008, ASME J. Mech. Des. 130 041701).
    """
    m = stage.module_m * 1e3
    d = 2.0 * stage.center_distance_m * 1e3
    return (0.001 * d + 0.4 * m + 5.0) * class_step(check_class(accuracy_class)) * 1e-6


@dataclass(frozen=True)
class PinErrors:
    """Planet-pin position errors of one carrier, per planet [m]: tangential (positive in
    the carrier's sense of rotation) and radial (positive outwards)."""

    tolerance_m: float
    tangential_m: np.ndarray
    radial_m: np.ndarray


def draw_pins(planets: int, tolerance_m: float, rng: np.random.Generator) -> PinErrors:
    """Each pin uniformly within +-tolerance, tangentially and radially."""
    return PinErrors(
        tolerance_m,
        rng.uniform(-tolerance_m, tolerance_m, planets),
        rng.uniform(-tolerance_m, tolerance_m, planets),
    )


@dataclass(frozen=True)
class GearSetErrors:
    """Every gear and carrier of a gear set drawn at one class.

    Attributes:
        accuracy_class: flank tolerance class A.
        seed: the draw's seed.
        gears: per stage, "sun", "ring" and "planet<n>" (n = 0..N-1) deviations.
        pins: per stage, the carrier's pin errors.
    """

    accuracy_class: int
    seed: int
    gears: tuple[dict[str, GearDeviations], ...]
    pins: tuple[PinErrors, ...]


def draw_gear_set(
    cfg: GearConfig,
    accuracy_class: int,
    seed: int,
    pin_position_error_m: float | None = None,
) -> GearSetErrors:
    """Draw every gear of ``cfg`` (each planet its own) and every carrier's pins.

    ``pin_position_error_m`` overrides the pin tolerance of :func:`pin_position_tolerance_m`
    (0: perfect carriers).
    """
    check_class(accuracy_class)
    rng = np.random.default_rng(seed)
    gears = []
    pins = []
    for i, stage in enumerate(cfg.stages):
        alpha = stage.pressure_angle_rad
        tols = {t.gear[:-1]: t for t in gear_set_tolerances(cfg, accuracy_class)[3 * i : 3 * i + 3]}
        stage_gears = {
            "sun": draw_gear(tols["sun"], alpha, rng),
            "ring": draw_gear(tols["ring"], alpha, rng),
        }
        for n in range(stage.planets):
            stage_gears[f"planet{n}"] = draw_gear(tols["planet"], alpha, rng, flanks=2)
        gears.append(stage_gears)
        tol = (
            pin_position_tolerance_m(stage, accuracy_class)
            if pin_position_error_m is None
            else pin_position_error_m
        )
        pins.append(draw_pins(stage.planets, tol, rng))
    return GearSetErrors(accuracy_class, seed, tuple(gears), tuple(pins))
