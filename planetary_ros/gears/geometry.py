"""Involute spur-gear geometry of a planetary stage: tooth-count rules, contact ratios,
ISO 6336-1 mesh stiffness, and the sun-ring mesh phase from the contact geometry.

These are the one place the tooth-count checks live (config validation and the tuning
command both call :func:`tooth_count_problems`). Profile shift enters the tooth-count
identity and clearance only; the contact-ratio and stiffness formulas are those of
unshifted gears (x = 0), which is what every bundled config uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: ISO 6336-1 (Method B) coefficients C1..C9 of the theoretical single-pair stiffness of
#: solid spur gears, q' = C1 + C2/zn1 + C3/zn2 + C4 x1 + ... [mm um / N]; c'_th = 1/q'.
ISO6336_C = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)
#: ISO 6336-1 correction factors for the single-pair stiffness: C_M (theoretical to
#: measured, 0.8) and C_B (basic rack, 0.975 for the standard 20 deg profile, ha = 1, hf = 1.25).
ISO6336_CM = 0.8
ISO6336_CB = 0.975


@dataclass(frozen=True)
class ToothCountProblem:
    """A violated tooth-count rule: the key (relative to the stage), the value, why."""

    key: str
    value: object
    why: str


def tooth_count_problems(
    zs: int, zr: int, zp: int, planets: int, shifted: bool = False, planet_shift: float = 0.0
) -> list[ToothCountProblem]:
    """The tooth-count rules a stage with N equally spaced planets must meet.

    - Zr = Zs + 2 Zp (concentric sun and ring) unless profile shift is given;
    - assembly: (Zs + Zr) / N is an integer (Parker & Lin 2004);
    - neighbouring planets clear: 2 a sin(pi/N) > d_a,planet, i.e.
      (Zs + Zp) sin(pi/N) > Zp + 2 + 2 x_p (the module cancels).
    """
    problems = []
    if not shifted and zr != zs + 2 * zp:
        problems.append(
            ToothCountProblem(
                "ring.teeth", zr, f"Zr must equal Zs + 2 Zp = {zs + 2 * zp} (or give profile_shift)"
            )
        )
    if (zs + zr) % planets:
        problems.append(
            ToothCountProblem(
                "planets",
                planets,
                f"{planets} equally spaced planets cannot be assembled: (Zs + Zr)/N = "
                f"{zs + zr}/{planets} is not an integer",
            )
        )
    if (zs + zp) * math.sin(math.pi / planets) <= zp + 2 + 2 * planet_shift:
        problems.append(
            ToothCountProblem(
                "planets",
                planets,
                f"neighbouring planets collide: (Zs + Zp) sin(pi/N) = "
                f"{(zs + zp) * math.sin(math.pi / planets):.2f} must exceed Zp + 2 = {zp + 2}",
            )
        )
    return problems


@dataclass(frozen=True)
class MeshGeometry:
    """Line-of-action geometry of one mesh [m].

    Attributes:
        base_pitch_m: p_b = pi m cos(alpha).
        contact_length_m: length of the path of contact g_alpha.
        approach_m: part of g_alpha before the pitch point (driving member's sense).
    """

    base_pitch_m: float
    contact_length_m: float
    approach_m: float

    @property
    def contact_ratio(self) -> float:
        return self.contact_length_m / self.base_pitch_m


def sun_planet_geometry(zs: int, zp: int, module_m: float, alpha_rad: float) -> MeshGeometry:
    """External mesh, sun driving the planet (carrier frame): approach is set by the driven
    planet's tip circle, recess by the sun's."""
    rs, rp = module_m * zs / 2, module_m * zp / 2
    ras, rap = rs + module_m, rp + module_m
    rbs, rbp = rs * math.cos(alpha_rad), rp * math.cos(alpha_rad)
    approach = math.sqrt(rap**2 - rbp**2) - rp * math.sin(alpha_rad)
    recess = math.sqrt(ras**2 - rbs**2) - rs * math.sin(alpha_rad)
    pb = math.pi * module_m * math.cos(alpha_rad)
    return MeshGeometry(pb, approach + recess, approach)


def ring_planet_geometry(zr: int, zp: int, module_m: float, alpha_rad: float) -> MeshGeometry:
    """Internal mesh, planet driving the ring (carrier frame): approach is set by the driven
    ring's tip circle (radius r_r - m, inside its pitch circle), recess by the planet's.
    A ring so small that its tip circle falls inside its base circle has contact from the
    base circle's tangent point on (the involute starts there)."""
    rr, rp = module_m * zr / 2, module_m * zp / 2
    rar, rap = rr - module_m, rp + module_m
    rbr, rbp = rr * math.cos(alpha_rad), rp * math.cos(alpha_rad)
    approach = rr * math.sin(alpha_rad) - math.sqrt(max(rar**2 - rbr**2, 0.0))
    recess = math.sqrt(rap**2 - rbp**2) - rp * math.sin(alpha_rad)
    pb = math.pi * module_m * math.cos(alpha_rad)
    return MeshGeometry(pb, approach + recess, approach)


def iso6336_single_pair_stiffness(z1: int, z2: int | None) -> float:
    """ISO 6336-1 single-pair stiffness c' = c'_th C_M C_B [N/(mm um)] for x = 0.

    ``z2 = None`` is an internal gear, taken as z -> infinity (the standard's note for
    internal gears; an approximation).
    """
    c = ISO6336_C
    q = c[0] + c[1] / z1 + (c[2] / z2 if z2 else 0.0)
    return ISO6336_CM * ISO6336_CB / q


def iso6336_mesh_stiffness(
    z1: int, z2: int | None, contact_ratio: float, face_width_m: float
) -> tuple[float, float]:
    """(mean, peak-to-peak) mesh stiffness [N/m] of a spur mesh from ISO 6336-1.

    The mean is the standard's c_gamma_alpha b = c' (0.75 eps + 0.25) b. The rectangular
    wave is taken to sit at the single-pair stiffness c' b during single contact, so the
    double-contact level follows from the mean: k_double = c' b + (mean - c' b)/(eps - 1),
    i.e. a peak-to-peak of 0.75 c' b whatever eps (a double contact a little under twice
    a single one, as the standard's 0.75 factor implies).
    """
    # c' [N/(mm um)] times b [mm] is N/um, i.e. 1e6 N/m.
    c_single = iso6336_single_pair_stiffness(z1, z2) * (face_width_m * 1e3) * 1e6
    mean = c_single * (0.75 * contact_ratio + 0.25)
    return mean, (mean - c_single) / (contact_ratio - 1.0)


def sun_ring_phase(zs: int, zr: int, zp: int, module_m: float, alpha_rad: float) -> float:
    """Phase of the ring-planet mesh cycle relative to the sun-planet mesh cycle on the
    same planet [cycles in 0..1), from the contact geometry (docs/model.md, "Mesh phasing").

    A new tooth pair enters each mesh one approach length before it reaches the pitch
    point. On the planet, the sun drives one flank and the ring is driven by the other, and
    the two pitch points lie half a planet turn apart; with unshifted teeth (thickness half
    a pitch) the pitch-point passages of the two flanks differ by (Zp - 1)/2 mesh cycles.
    Hence gamma_rs = (Zp - 1)/2 + (g_a,sun - g_a,ring) / p_b (mod 1).
    """
    sp = sun_planet_geometry(zs, zp, module_m, alpha_rad)
    rp = ring_planet_geometry(zr, zp, module_m, alpha_rad)
    return ((zp - 1) / 2 + (sp.approach_m - rp.approach_m) / sp.base_pitch_m) % 1.0
