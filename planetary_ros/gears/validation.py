"""Physical validation of a built config: every rule names the key and the value.

The rules are what a gear designer checks before anything runs: the tooth-count identity
Zr = Zs + 2 Zp (unless profile shift is given), assembly of N equally spaced planets
((Zs + Zr)/N integer), planets clearing each other, positive masses, inertias and
stiffnesses, contact ratios a spur mesh can have, non-negative backlash, and an operating
point in range. Tooth-count rules live in :mod:`planetary_ros.gears.geometry`, so the CLI,
the nodes and the analyser all use the same checks.
"""

from __future__ import annotations

from typing import Any

from planetary_ros.gears import geometry
from planetary_ros.gears.config import GearConfig, Member, Mesh, Stage
from planetary_ros.gears.errors import ModelError

#: Operating ranges of the emulated rig [rpm], [N m]. The floor is the slowest steady speed
#: a test rig's drive holds (servo drives are rated down to about 1 % of a base speed of
#: 1000-3000 rpm): at 10 rpm a 2 s window still holds a third of an input revolution and
#: the rig's encoder gives 680 edges a second, where 1e-300 rpm, which is positive, gives
#: none and fails only later, in the analysis.
MIN_INPUT_SPEED_RPM = 10.0
MAX_INPUT_SPEED_RPM = 10_000.0
MAX_LOAD_TORQUE_NM = 20_000.0
INPUT_SPEED_RULE = f"must be in [{MIN_INPUT_SPEED_RPM:g}, {MAX_INPUT_SPEED_RPM:g}] rpm"


def check_input_speed(speed_rpm: float, where: str) -> None:
    """Refuse an input speed a rig cannot run at steadily (NaN included), naming ``where``:
    the one rule of a config's operating point, a profile's knots and a speed given for
    data without an encoder.

    Raises:
        ModelError: ``where: speed: must be in [10, 10000] rpm``.
    """
    if not MIN_INPUT_SPEED_RPM <= speed_rpm <= MAX_INPUT_SPEED_RPM:
        raise ModelError.at(where, speed_rpm, INPUT_SPEED_RULE)


def _fail(cfg: GearConfig, key: str, value: Any, why: str) -> ModelError:
    return ModelError.at(f"{cfg.source}: {key}", value, why)


#: Plausible ranges [low, high] of each kind of value, in its SI unit: wide enough for a
#: bench gearbox and a wind-turbine stage alike, narrow enough that a typing error (a mass of
#: 1e-300 kg, a drive stiffness of 1e300 N m/rad, modes near 1e100 Hz) is refused by name
#: rather than met as a failed integration. Zero is allowed where the key says ">= 0".
RANGES: dict[str, tuple[float, float, str]] = {
    "mass_kg": (1e-3, 1e5, "kg"),
    "inertia_kg_m2": (1e-7, 1e5, "kg m^2"),
    "bearing_stiffness_n_per_m": (1e3, 1e12, "N/m"),
    "torsional_stiffness_nm_per_rad": (1e1, 1e12, "N m/rad"),
    "bending_stiffness_n_per_m": (1e3, 1e12, "N/m"),
    "stiffness_mean_n_per_m": (1e5, 1e11, "N/m"),
    "stiffness_peak_to_peak_n_per_m": (0.0, 1e11, "N/m"),
    "half_backlash_m": (0.0, 1e-3, "m"),
    "module_m": (1e-4, 0.1, "m"),
    "face_width_m": (1e-3, 2.0, "m"),
    "torsional_damping_nms_per_rad": (0.0, 1e8, "N m s/rad"),
    "bending_damping_ns_per_m": (0.0, 1e9, "N s/m"),
    "damping_nms_per_rad": (0.0, 1e8, "N m s/rad"),
    "shaft_damping_nms_per_rad": (0.0, 1e8, "N m s/rad"),
    "stiffness_nm_per_rad": (1e1, 1e12, "N m/rad"),
    "shaft_stiffness_nm_per_rad": (1e1, 1e12, "N m/rad"),
}


def _in_range(cfg: GearConfig, key: str, value: float, zero: bool = False) -> None:
    """``value`` in the plausible range of its kind (the last part of ``key``); with
    ``zero``, 0 too (a support that is absent). NaN fails every comparison: refused."""
    low, high, unit = RANGES[key.rsplit(".", 1)[-1]]
    if zero and value == 0:
        return
    if not low <= value <= high:
        if low == 0:
            why = f"must be in [0, {high:g}] {unit}"
        else:
            why = f"must be in [{low:g}, {high:g}] {unit}" + (" or 0" if zero else "")
        raise _fail(cfg, key, value, why)


def _positive(cfg: GearConfig, key: str, value: float) -> None:
    _in_range(cfg, key, value)


def _non_negative(cfg: GearConfig, key: str, value: float) -> None:
    _in_range(cfg, key, value, zero=True)


def _ratio(cfg: GearConfig, key: str, value: float) -> None:
    if not 0 <= value < 1:
        raise _fail(cfg, key, value, "a damping ratio must be in [0, 1)")


def _member(cfg: GearConfig, key: str, m: Member, has_teeth: bool) -> None:
    if has_teeth:
        if m.teeth is None:
            raise ModelError(f"{cfg.source}: {key}.teeth: missing")
        if m.teeth < 3:
            raise _fail(cfg, f"{key}.teeth", m.teeth, "must be an integer >= 3")
    elif m.teeth is not None:
        raise _fail(cfg, f"{key}.teeth", m.teeth, "a carrier has no teeth")
    _positive(cfg, f"{key}.mass_kg", m.mass_kg)
    _positive(cfg, f"{key}.inertia_kg_m2", m.inertia_kg_m2)
    _positive(cfg, f"{key}.bearing_stiffness_n_per_m", m.bearing_stiffness_n_per_m)
    _non_negative(cfg, f"{key}.torsional_stiffness_nm_per_rad", m.torsional_stiffness_nm_per_rad)


def _mesh(cfg: GearConfig, key: str, m: Mesh) -> None:
    _positive(cfg, f"{key}.stiffness_mean_n_per_m", m.stiffness_mean_n_per_m)
    _non_negative(cfg, f"{key}.stiffness_peak_to_peak_n_per_m", m.stiffness_peak_to_peak_n_per_m)
    if not 1 < m.contact_ratio < 2:
        raise _fail(cfg, f"{key}.contact_ratio", m.contact_ratio, "a spur mesh has 1 < eps < 2")
    k_min = m.stiffness_mean_n_per_m - (m.contact_ratio - 1) * m.stiffness_peak_to_peak_n_per_m
    if not k_min > 0:
        raise _fail(
            cfg,
            f"{key}.stiffness_peak_to_peak_n_per_m",
            m.stiffness_peak_to_peak_n_per_m,
            f"single-contact stiffness mean - (eps - 1) * p2p = {k_min:.3g} N/m must be > 0",
        )
    _ratio(cfg, f"{key}.damping_ratio", m.damping_ratio)
    _non_negative(cfg, f"{key}.half_backlash_m", m.half_backlash_m)


def _stage(cfg: GearConfig, i: int, s: Stage) -> None:
    key = f"stages[{i}]"
    if s.planets < 2:
        raise _fail(cfg, f"{key}.planets", s.planets, "must be an integer >= 2")
    _positive(cfg, f"{key}.module_m", s.module_m)
    if not 0 < s.pressure_angle_deg < 45:
        raise _fail(cfg, f"{key}.pressure_angle_deg", s.pressure_angle_deg, "must be in (0, 45)")
    _positive(cfg, f"{key}.face_width_m", s.face_width_m)
    for name in ("sun", "ring", "planet"):
        _member(cfg, f"{key}.{name}", getattr(s, name), True)
    _member(cfg, f"{key}.carrier", s.carrier, False)
    _mesh(cfg, f"{key}.sun_mesh", s.sun_mesh)
    _mesh(cfg, f"{key}.ring_mesh", s.ring_mesh)
    _ratio(cfg, f"{key}.bearing_damping_ratio", s.bearing_damping_ratio)
    for problem in geometry.tooth_count_problems(
        s.zs,
        s.zr,
        s.zp,
        s.planets,
        shifted=any((s.profile_shift.sun, s.profile_shift.planet, s.profile_shift.ring)),
        planet_shift=s.profile_shift.planet,
    ):
        raise _fail(cfg, f"{key}.{problem.key}", problem.value, problem.why)
    # Supports: only the held ring 1 is tied to the housing in torsion.
    for name in ("sun", "carrier", "planet") + (("ring",) if i > 0 else ()):
        value = getattr(s, name).torsional_stiffness_nm_per_rad
        if value != 0:
            raise _fail(
                cfg,
                f"{key}.{name}.torsional_stiffness_nm_per_rad",
                value,
                "only the held ring of stage 1 has a torsional support; must be 0",
            )
    if i == 0:
        _positive(
            cfg, f"{key}.ring.torsional_stiffness_nm_per_rad", s.ring.torsional_stiffness_nm_per_rad
        )


#: Largest pin position tolerance accepted [m] (0.1 mm: a carrier that would not assemble).
MAX_PIN_POSITION_ERROR_M = 1e-4


def _errors(cfg: GearConfig) -> None:
    errors = cfg.errors
    assert errors is not None
    if not 0 <= errors.accuracy_grade <= 11:
        raise _fail(
            cfg,
            "errors.accuracy_grade",
            errors.accuracy_grade,
            "must be an ISO 1328-1 flank tolerance class 1..11 (0: none)",
        )
    pin = errors.pin_position_error_m
    if pin is not None and not 0 <= pin <= MAX_PIN_POSITION_ERROR_M:
        raise _fail(
            cfg,
            "errors.pin_position_error_m",
            pin,
            f"must be in [0, {MAX_PIN_POSITION_ERROR_M:g}] m",
        )
    if errors.seed < 0:
        raise _fail(cfg, "errors.seed", errors.seed, "must be >= 0")


def validate(cfg: GearConfig) -> None:
    """Raise the first violated rule as a ModelError naming key and value."""
    if not 1 <= len(cfg.stages) <= 2:
        raise _fail(cfg, "stages", f"{len(cfg.stages)} stages", "one or two stages are supported")
    for i, stage in enumerate(cfg.stages):
        _stage(cfg, i, stage)
    if len(cfg.stages) == 2 and cfg.shafts is None:
        raise ModelError(f"{cfg.source}: shafts: missing (two stages need both shafts)")
    if len(cfg.stages) == 1 and cfg.shafts is not None:
        raise _fail(cfg, "shafts", "given", "a one-stage config has no connecting shafts")
    if cfg.shafts is not None:
        for name in ("sun1_sun2", "carrier1_ring2"):
            shaft = getattr(cfg.shafts, name)
            key = f"shafts.{name}"
            _positive(
                cfg, f"{key}.torsional_stiffness_nm_per_rad", shaft.torsional_stiffness_nm_per_rad
            )
            _positive(cfg, f"{key}.bending_stiffness_n_per_m", shaft.bending_stiffness_n_per_m)
            _non_negative(
                cfg, f"{key}.torsional_damping_nms_per_rad", shaft.torsional_damping_nms_per_rad
            )
            _non_negative(cfg, f"{key}.bending_damping_ns_per_m", shaft.bending_damping_ns_per_m)
    op = cfg.operating
    check_input_speed(op.input_speed_rpm, f"{cfg.source}: operating.input_speed_rpm")
    if not 0 <= op.load_torque_nm <= MAX_LOAD_TORQUE_NM:
        raise _fail(
            cfg,
            "operating.load_torque_nm",
            op.load_torque_nm,
            f"must be in [0, {MAX_LOAD_TORQUE_NM:g}] N m",
        )
    if cfg.errors is not None:
        _errors(cfg)
    _positive(cfg, "drive.stiffness_nm_per_rad", cfg.drive.stiffness_nm_per_rad)
    _non_negative(cfg, "drive.damping_nms_per_rad", cfg.drive.damping_nms_per_rad)
    _positive(cfg, "load.inertia_kg_m2", cfg.load.inertia_kg_m2)
    _positive(cfg, "load.shaft_stiffness_nm_per_rad", cfg.load.shaft_stiffness_nm_per_rad)
    _non_negative(cfg, "load.shaft_damping_nms_per_rad", cfg.load.shaft_damping_nms_per_rad)
