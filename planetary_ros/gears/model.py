"""Assembly of the lumped-parameter two-stage model (the paper's Section 3, Eqs. 9-23) into flat
arrays for the compiled right-hand side.

Frames and signs (docs/model.md, "Frames"): every translation, of central members and of
planets alike, is a small displacement in the fixed frame (the paper's common oxy frame of
Section 2) from the member's nominal position; every rotation is a small angle about the
nominal rotation, counter-clockwise positive (the input's sense). Planets' nominal centres
turn with the carrier, psi_n(t) = psi_n + Omega_c t, so the mesh and bearing directions
turn with time, the mass matrix is diagonal and constant, and the planets' centripetal
load m_p R Omega_c^2 appears as a rotating force. The paper writes planets in the carrier
frame, where the same physics shows as Coriolis and centripetal terms (Eqs. 16, 17).

Mesh deflection along the line of action (the paper's Eqs. 10-12 in these coordinates):

    sun-planet n:  L = d_s . (u_s - u_p) + r_bs theta_s + r_bp theta_p,
                   d_s = (-sin(psi_n - alpha), cos(psi_n - alpha))
    ring-planet n: L = d_r . (u_r - u_p) + r_br theta_r - r_bp theta_p,
                   d_r = (-sin(psi_n + alpha), cos(psi_n + alpha))

L > 0 is the loaded flank in contact for the design torque flow (sun drives planets, the
ring reacts). The force is Eqs. (9) and (13): F = k(t) f(L, b) + c dL/dt while in contact,
zero inside the backlash dead zone |L| <= b, and k(t) the rectangular single/double
contact wave of the mesh, delayed by the planet's mesh phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planetary_ros.gears.config import GearConfig, Member, Stage

# The table layouts live in dynamics.py, the compiled kernel's own file: numba's on-disk
# cache is keyed to that file alone, so a layout change there recompiles the kernel.
from planetary_ros.gears.dynamics import BEARING_COLS, CONSTANT_PROFILE, MESH_COLS, System
from planetary_ros.gears.kinematics import Kinematics, StageKinematics, kinematics
from planetary_ros.gears.phasing import stage_phasing

MEMBERS = ("sun", "ring", "carrier")


@dataclass(frozen=True)
class Dofs:
    """Where each member's coordinates sit in the state vector."""

    stage_base: tuple[int, ...]
    planets: tuple[int, ...]
    load: int
    count: int

    def member(self, stage: int, name: str) -> int:
        """First dof (x) of a central member; +1 is y, +2 is theta."""
        return self.stage_base[stage] + 3 * MEMBERS.index(name)

    def planet(self, stage: int, n: int) -> int:
        return self.stage_base[stage] + 9 + 3 * n

    def names(self) -> list[str]:
        out = []
        for i, base in enumerate(self.stage_base):
            for m in MEMBERS:
                out += [f"{m}{i + 1}_x", f"{m}{i + 1}_y", f"{m}{i + 1}_theta"]
            for n in range(self.planets[i]):
                out += [
                    f"planet{i + 1}{n + 1}_x",
                    f"planet{i + 1}{n + 1}_y",
                    f"planet{i + 1}{n + 1}_theta",
                ]
            assert len(out) == base + 9 + 3 * self.planets[i]
        out.append("load_theta")
        return out


@dataclass
class Model:
    """A config assembled for simulation: everything the compiled RHS needs, in arrays.

    Attributes:
        mass: diagonal of the mass matrix [kg or kg m^2], one per dof.
        meshes: (M, MESH_COLS) mesh table.
        bearings: (P, BEARING_COLS) planet-bearing table.
        springs: (S, 4) two-point springs: shafts, supports, drive, load shaft.
        force_dof, force_value: constant external forces (static input torque, load).
        input_dof, output_dof: the input (sun 1) and output (last carrier) rotations.
        inertial: J Omega per dof (nominal angular momentum; 0 for translations), for the
            pseudo-force of a varying nominal speed.
        mesh_errors: (M, E, 3) transmission-error terms a sin(w tau + phi) per mesh
            (E = 0 without gear errors: the compiled loop then skips them).
        ripple: (eps, w) of the drive's speed ripple.
        profile: (K, 4) set speed and load knots in model time (gears.profile; one
            constant row by default).
    """

    cfg: GearConfig
    kin: Kinematics
    dofs: Dofs
    mass: np.ndarray
    meshes: np.ndarray
    bearings: np.ndarray
    springs: np.ndarray
    force_dof: np.ndarray
    force_value: np.ndarray
    input_dof: int
    output_dof: int
    inertial: np.ndarray
    mesh_errors: np.ndarray
    ripple: np.ndarray
    profile: np.ndarray = field(default_factory=lambda: CONSTANT_PROFILE.copy())

    @property
    def n(self) -> int:
        return self.dofs.count

    def system(self) -> System:
        """The arrays the compiled right-hand side reads (after any gear errors applied)."""
        return System(
            1.0 / self.mass,
            self.meshes,
            self.bearings,
            self.springs,
            self.force_dof,
            self.force_value,
            self.inertial,
            self.mesh_errors,
            self.ripple,
            self.profile,
        )


def _member_damping(zeta: float, k: float, m: float) -> float:
    return 2.0 * zeta * math.sqrt(k * m)


@dataclass
class _Tables:
    """The model's tables while they are filled, stage by stage."""

    mass: np.ndarray
    nominal: np.ndarray  # nominal angular speed of each rotational dof [rad/s]
    meshes: list[tuple] = field(default_factory=list)
    bearings: list[tuple] = field(default_factory=list)
    springs: list[tuple] = field(default_factory=list)
    force_dof: list[int] = field(default_factory=list)
    force_value: list[float] = field(default_factory=list)


def _dofs(cfg: GearConfig) -> Dofs:
    """Per stage sun, ring, carrier, then the planets, each x, y, theta; the load last."""
    bases, planets = [], []
    nxt = 0
    for stage in cfg.stages:
        bases.append(nxt)
        planets.append(stage.planets)
        nxt += 9 + 3 * stage.planets
    return Dofs(tuple(bases), tuple(planets), nxt, nxt + 1)


def _add_central_members(t: _Tables, dofs: Dofs, i: int, stage: Stage, sk: StageKinematics) -> None:
    """Sun, ring and carrier of stage ``i``: masses, nominal speeds, bearings to ground
    (x, y) and, where held, a torsional support."""
    zeta_b = stage.bearing_damping_ratio
    speeds = {"sun": sk.sun_hz, "ring": sk.ring_hz, "carrier": sk.carrier_hz}
    for name, m in _members(stage).items():
        d = dofs.member(i, name)
        t.mass[d : d + 2] = m.mass_kg
        t.mass[d + 2] = m.inertia_kg_m2
        t.nominal[d + 2] = 2 * math.pi * speeds[name]
        c = _member_damping(zeta_b, m.bearing_stiffness_n_per_m, m.mass_kg)
        t.springs.append((d, -1, m.bearing_stiffness_n_per_m, c))
        t.springs.append((d + 1, -1, m.bearing_stiffness_n_per_m, c))
        if m.torsional_stiffness_nm_per_rad > 0:
            ct = _member_damping(zeta_b, m.torsional_stiffness_nm_per_rad, m.inertia_kg_m2)
            t.springs.append((d + 2, -1, m.torsional_stiffness_nm_per_rad, ct))


def _members(stage: Stage) -> dict[str, Member]:
    return {"sun": stage.sun, "ring": stage.ring, "carrier": stage.carrier}


def _add_planets(t: _Tables, dofs: Dofs, i: int, stage: Stage, sk: StageKinematics) -> None:
    """The planets of stage ``i``: each on its carrier pin (a bearing row) and in mesh
    with the sun and the ring (two mesh rows, delayed by the planet's mesh phase)."""
    ph = stage_phasing(stage)
    members = _members(stage)
    omega_c = 2 * math.pi * sk.carrier_hz
    alpha = stage.pressure_angle_rad
    zeta_b = stage.bearing_damping_ratio
    rb = {name: stage.base_radius_m(name) for name in ("sun", "planet", "ring")}
    jp = stage.planet.inertia_kg_m2
    for n in range(stage.planets):
        p = dofs.planet(i, n)
        t.mass[p : p + 2] = stage.planet.mass_kg
        t.mass[p + 2] = jp
        t.nominal[p + 2] = 2 * math.pi * sk.planet_hz
        psi0 = ph.planet_angles_rad[n]
        kp = stage.planet.bearing_stiffness_n_per_m
        t.bearings.append(
            (
                p,
                dofs.member(i, "carrier"),
                stage.center_distance_m,
                omega_c,
                kp,
                _member_damping(zeta_b, kp, stage.planet.mass_kg),
                stage.planet.mass_kg,
                math.cos(psi0),
                math.sin(psi0),
            )
        )
        for kind, mesh in (("sun", stage.sun_mesh), ("ring", stage.ring_mesh)):
            jc = members[kind].inertia_kg_m2
            # Equivalent mass along the line of action of the two gears' rotations.
            m_eq = jc * jp / (jc * rb["planet"] ** 2 + jp * rb[kind] ** 2)
            phase = ph.sun_planet[n] + (ph.sun_ring if kind == "ring" else 0.0)
            t.meshes.append(
                (
                    dofs.member(i, kind),
                    p,
                    1.0 if kind == "sun" else -1.0,
                    rb[kind],
                    rb["planet"],
                    psi0,
                    omega_c,
                    mesh.stiffness_mean_n_per_m,
                    mesh.stiffness_peak_to_peak_n_per_m,
                    mesh.contact_ratio,
                    _member_damping(mesh.damping_ratio, mesh.stiffness_mean_n_per_m, m_eq),
                    mesh.half_backlash_m,
                    sk.mesh_hz,
                    phase % 1.0,
                    len(t.bearings) - 1,
                    # cos and sin of the signed pressure angle turning psi into the LOA.
                    math.cos(alpha),
                    (-1.0 if kind == "sun" else 1.0) * math.sin(alpha),
                )
            )


def _add_shafts(t: _Tables, cfg: GearConfig, dofs: Dofs) -> None:
    """The two stages' connecting shafts, sun 1 - sun 2 and carrier 1 - ring 2 (Eqs. 22,
    23): bending in x and y, torsion."""
    assert cfg.shafts is not None
    for (a, b), shaft in (
        (("sun", "sun"), cfg.shafts.sun1_sun2),
        (("carrier", "ring"), cfg.shafts.carrier1_ring2),
    ):
        da, db = dofs.member(0, a), dofs.member(1, b)
        t.springs.append((da, db, shaft.bending_stiffness_n_per_m, shaft.bending_damping_ns_per_m))
        t.springs.append(
            (da + 1, db + 1, shaft.bending_stiffness_n_per_m, shaft.bending_damping_ns_per_m)
        )
        t.springs.append(
            (
                da + 2,
                db + 2,
                shaft.torsional_stiffness_nm_per_rad,
                shaft.torsional_damping_nms_per_rad,
            )
        )


def _add_drive_and_load(
    t: _Tables, cfg: GearConfig, kin: Kinematics, dofs: Dofs, input_dof: int, output_dof: int
) -> None:
    """The motor's speed loop on the input and the dynamometer behind the output."""
    # Drive: the speed loop ties the input to a reference angle; the reference's offset
    # makes the loop deliver the static input torque with the input near 0.
    t.springs.append((input_dof, -1, cfg.drive.stiffness_nm_per_rad, cfg.drive.damping_nms_per_rad))
    t.force_dof.append(input_dof)
    t.force_value.append(kin.input_torque_nm)
    # Load: the dynamometer rotor behind the load shaft carries the constant load torque.
    t.mass[dofs.load] = cfg.load.inertia_kg_m2
    t.nominal[dofs.load] = 2 * math.pi * kin.output_hz
    t.springs.append(
        (
            output_dof,
            dofs.load,
            cfg.load.shaft_stiffness_nm_per_rad,
            cfg.load.shaft_damping_nms_per_rad,
        )
    )
    t.force_dof.append(dofs.load)
    t.force_value.append(-cfg.operating.load_torque_nm)


def assemble(cfg: GearConfig) -> Model:
    """Build the model of a config at its operating point."""
    kin = kinematics(cfg)
    dofs = _dofs(cfg)
    t = _Tables(np.zeros(dofs.count), np.zeros(dofs.count))
    for i, (stage, sk) in enumerate(zip(cfg.stages, kin.stages, strict=True)):
        _add_central_members(t, dofs, i, stage, sk)
        _add_planets(t, dofs, i, stage, sk)
    if len(cfg.stages) == 2:
        _add_shafts(t, cfg, dofs)
    input_dof = dofs.member(0, "sun") + 2
    output_dof = dofs.member(len(cfg.stages) - 1, "carrier") + 2
    _add_drive_and_load(t, cfg, kin, dofs, input_dof, output_dof)
    return Model(
        cfg=cfg,
        kin=kin,
        dofs=dofs,
        mass=t.mass,
        meshes=np.array(t.meshes, dtype=np.float64).reshape(-1, MESH_COLS),
        bearings=np.array(t.bearings, dtype=np.float64).reshape(-1, BEARING_COLS),
        springs=np.array(t.springs, dtype=np.float64).reshape(-1, 4),
        force_dof=np.array(t.force_dof, dtype=np.int64),
        force_value=np.array(t.force_value, dtype=np.float64),
        input_dof=input_dof,
        output_dof=output_dof,
        inertial=t.mass * t.nominal,
        mesh_errors=np.zeros((len(t.meshes), 0, 3)),
        ripple=np.zeros(2),
    )
