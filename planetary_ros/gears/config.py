"""Gear-set configs: typed dataclasses, YAML with ``base:`` inheritance, validation.

A config is a YAML mapping in SI units (docs/config.md lists every key). ``base: NAME`` (a
bundled config) or ``base: PATH`` (relative to the file) is loaded first and the file's
keys are deep-merged over it, so a variant states only what differs. Every key is known:
an unknown key, a value of the wrong type or an impossible value is a
:class:`~planetary_ros.gears.errors.ModelError` naming the file, the dotted key and the value.

The arrangement is the paper's (Section 3.1, Fig. 5): ring 1 held, sun 1 = sun 2 = input,
carrier 1 = ring 2, carrier 2 = output. A one-stage config is ring held, sun input,
carrier output.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from planetary_ros.errors import not_text
from planetary_ros.gears.errors import ModelError
from planetary_ros.paths import config_dir
from planetary_ros.yaml_files import load_yaml

CONFIG_DIR = config_dir()
BUNDLED = ("model1", "model2", "model3", "rig")


@dataclass(frozen=True)
class Member:
    """One central member or the planet of a stage.

    Attributes:
        teeth: number of teeth (None for the carrier).
        mass_kg: mass [kg].
        inertia_kg_m2: polar mass moment of inertia [kg m^2].
        bearing_stiffness_n_per_m: translational support stiffness, x and y [N/m] (the
            planet's: its bearing on the carrier pin).
        torsional_stiffness_nm_per_rad: torsional support to the housing [N m/rad]; only the
            held ring has one.
    """

    mass_kg: float
    inertia_kg_m2: float
    bearing_stiffness_n_per_m: float
    teeth: int | None = None
    torsional_stiffness_nm_per_rad: float = 0.0


@dataclass(frozen=True)
class Mesh:
    """One mesh type of a stage (all N sun-planet meshes, or all N ring-planet meshes).

    Attributes:
        stiffness_mean_n_per_m: mean mesh stiffness [N/m] (ISO 6336-1 c_gamma_alpha * b).
        stiffness_peak_to_peak_n_per_m: rectangular-wave fluctuation between single and
            double tooth contact [N/m] (ISO 6336-1 single-pair stiffness c' * b).
        contact_ratio: transverse contact ratio epsilon_alpha [-], 1 < eps < 2.
        damping_ratio: mesh damping ratio zeta [-]; c = 2 zeta sqrt(k m_eq).
        half_backlash_m: half backlash b of Eq. (9) [m].
    """

    stiffness_mean_n_per_m: float
    stiffness_peak_to_peak_n_per_m: float
    contact_ratio: float
    damping_ratio: float
    half_backlash_m: float


@dataclass(frozen=True)
class ProfileShift:
    """Profile shift coefficients x [-]; non-zero ones allow Zr != Zs + 2 Zp."""

    sun: float = 0.0
    planet: float = 0.0
    ring: float = 0.0


@dataclass(frozen=True)
class Stage:
    """One planetary stage.

    Attributes:
        planets: number of equally spaced planets N.
        module_m: transverse module [m].
        pressure_angle_deg: pressure angle alpha [deg].
        face_width_m: face width [m].
        bearing_damping_ratio: damping ratio of every support and planet bearing [-].
    """

    planets: int
    module_m: float
    pressure_angle_deg: float
    face_width_m: float
    sun: Member
    ring: Member
    carrier: Member
    planet: Member
    sun_mesh: Mesh
    ring_mesh: Mesh
    bearing_damping_ratio: float
    profile_shift: ProfileShift = field(default_factory=ProfileShift)

    @property
    def zs(self) -> int:
        return int(self.sun.teeth or 0)

    @property
    def zr(self) -> int:
        return int(self.ring.teeth or 0)

    @property
    def zp(self) -> int:
        return int(self.planet.teeth or 0)

    @property
    def pressure_angle_rad(self) -> float:
        return math.radians(self.pressure_angle_deg)

    @property
    def center_distance_m(self) -> float:
        """Sun-planet centre distance (operating = reference for zero net shift) [m]."""
        return self.module_m * (self.zs + self.zp) / 2

    def base_radius_m(self, member: str) -> float:
        """Base circle radius of "sun", "planet" or "ring" [m]."""
        teeth = {"sun": self.zs, "planet": self.zp, "ring": self.zr}[member]
        return self.module_m * teeth / 2 * math.cos(self.pressure_angle_rad)


@dataclass(frozen=True)
class Shaft:
    """A connecting shaft of Eqs. (22)-(23).

    Attributes:
        torsional_stiffness_nm_per_rad, torsional_damping_nms_per_rad: k and c of T.
        bending_stiffness_n_per_m, bending_damping_ns_per_m: k_b and c_b of F_bx, F_by.
    """

    torsional_stiffness_nm_per_rad: float
    torsional_damping_nms_per_rad: float
    bending_stiffness_n_per_m: float
    bending_damping_ns_per_m: float


@dataclass(frozen=True)
class Shafts:
    """The two connecting shafts of the paper's arrangement."""

    sun1_sun2: Shaft
    carrier1_ring2: Shaft


@dataclass(frozen=True)
class Operating:
    """Operating point: input speed [rpm] and load torque on the output [N m]."""

    input_speed_rpm: float
    load_torque_nm: float


@dataclass(frozen=True)
class Drive:
    """The speed-controlled drive motor: a torsional spring-damper from the input shaft to a
    reference angle turning at the set speed (its speed loop).

    Attributes:
        stiffness_nm_per_rad: loop stiffness [N m/rad].
        damping_nms_per_rad: loop damping [N m s/rad].
    """

    stiffness_nm_per_rad: float
    damping_nms_per_rad: float


@dataclass(frozen=True)
class Load:
    """The load dynamometer: a constant torque (``operating.load_torque_nm``) on its rotor,
    which turns with the output carrier through the torque-sensing load shaft.

    Attributes:
        inertia_kg_m2: dynamometer rotor inertia [kg m^2].
        shaft_stiffness_nm_per_rad, shaft_damping_nms_per_rad: the load shaft [N m/rad],
            [N m s/rad]; the output torque sensor reads its torque.
    """

    inertia_kg_m2: float
    shaft_stiffness_nm_per_rad: float
    shaft_damping_nms_per_rad: float


@dataclass(frozen=True)
class Errors:
    """Gear errors the gear set is made with (used when a run names none itself).

    Attributes:
        accuracy_grade: ISO 1328-1:2013 flank tolerance class of every gear, 1..11 (0:
            perfect gears); :mod:`planetary_ros.gears.accuracy` draws them.
        pin_position_error_m: the carrier pins' position tolerance [m], tangential and
            radial (None: the grade's own, :func:`.accuracy.pin_position_tolerance_m`).
        seed: seed of the draw and of the sensor noise.
    """

    accuracy_grade: int = 0
    pin_position_error_m: float | None = None
    seed: int = 0


@dataclass(frozen=True)
class GearConfig:
    """A whole gear set and its operating point."""

    name: str
    stages: tuple[Stage, ...]
    operating: Operating
    drive: Drive
    load: Load
    shafts: Shafts | None = None
    errors: Errors | None = None
    description: str = ""
    source: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The resolved config as plain data (YAML-ready, no ``base``)."""
        data = dataclasses.asdict(self)
        data.pop("source")
        data["stages"] = list(data["stages"])
        for optional in ("shafts", "errors"):
            if data[optional] is None:
                data.pop(optional)
        return data

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)


# -- loading ------------------------------------------------------------------------------


def resolve_path(name_or_path: str | Path) -> Path:
    """A bundled name ("rig") or a YAML path -> the file.

    Raises:
        ModelError: neither a bundled name nor an existing file.
    """
    text = str(name_or_path)
    if text in BUNDLED:
        return CONFIG_DIR / f"{text}.yaml"
    path = Path(text)
    if path.is_file():
        return path
    raise ModelError.at("config", text, f"not a bundled config ({', '.join(BUNDLED)}) nor a file")


def _load_raw(path: Path, chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    path = path.resolve()
    if path in chain:
        raise ModelError(f"{path}: base: inheritance loops back to itself")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ModelError(not_text(path, exc)) from exc
    except OSError as exc:
        raise ModelError(f"{path}: cannot read: {exc.strerror}") from exc
    data = load_yaml(text, path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ModelError(f"{path}: top level must be a mapping, not {type(data).__name__}")
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ModelError.at(f"{path}: base", base, "must be a config name or path")
    base_path = CONFIG_DIR / f"{base}.yaml" if base in BUNDLED else (path.parent / base)
    if not base_path.is_file():
        raise ModelError.at(f"{path}: base", base, "no such bundled config or file")
    return deep_merge(_load_raw(base_path, (*chain, path)), data)


def deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``: mappings merge key by key; lists merge item by item
    (so a variant can change stage 2 alone, and the base's further items stay); anything
    else is replaced."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        elif isinstance(value, list) and isinstance(out.get(key), list):
            merged = list(out[key])
            for i, item in enumerate(value):
                if i < len(merged) and isinstance(item, dict) and isinstance(merged[i], dict):
                    merged[i] = deep_merge(merged[i], item)
                elif i < len(merged):
                    merged[i] = copy.deepcopy(item)
                else:
                    merged.append(copy.deepcopy(item))
            out[key] = merged
        else:
            out[key] = copy.deepcopy(value)
    return out


def load_config(name_or_path: str | Path) -> GearConfig:
    """Load, inherit, build and validate a config.

    Raises:
        ModelError: naming the file, the dotted key and the value.
    """
    path = resolve_path(name_or_path)
    raw = _load_raw(path)
    raw.setdefault("name", path.stem)
    return from_dict(raw, str(path))


def from_dict(raw: dict[str, Any], source: str = "<config>") -> GearConfig:
    """Build and validate a config from plain data (after inheritance)."""
    raw = dict(raw)
    raw["source"] = source
    cfg = _build(GearConfig, raw, "", source)
    from planetary_ros.gears.validation import validate

    validate(cfg)
    return cfg


# -- the schema walker: dataclass fields are the schema -----------------------------------


def _err(source: str, key: str, value: Any, why: str) -> ModelError:
    return ModelError.at(f"{source}: {key}", value, why)


def _build(cls: type, data: Any, prefix: str, source: str) -> Any:
    if not isinstance(data, dict):
        raise _err(source, prefix or "(top level)", data, "must be a mapping")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        key = f"{prefix}.{unknown[0]}" if prefix else unknown[0]
        raise _err(source, key, data[unknown[0]], f"unknown key (known: {', '.join(fields)})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        key = f"{prefix}.{name}" if prefix else name
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ModelError(f"{source}: {key}: missing")
            continue
        kwargs[name] = _value(hints[name], data[name], key, source)
    return cls(**kwargs)


def _value(hint: Any, value: Any, key: str, source: str) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _value(inner, value, key, source)
    if origin is tuple:
        if not isinstance(value, list) or not value:
            raise _err(source, key, value, "must be a non-empty list")
        return tuple(_value(args[0], v, f"{key}[{i}]", source) for i, v in enumerate(value))
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, key, source)
    if hint is bool:
        if not isinstance(value, bool):
            raise _err(source, key, value, "must be true or false")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _err(source, key, value, "must be an integer")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _err(source, key, value, "must be a number")
        if not math.isfinite(value):
            raise _err(source, key, value, "must be finite")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise _err(source, key, value, "must be a string")
        return value
    raise TypeError(f"config schema: unsupported type {hint!r} at {key}")  # a bug, not input
