"""Gear-set configs: bundled sets, inheritance, and every validation rule naming its key."""

import dataclasses
import math
import re
import typing

import pytest
import yaml

from planetary_ros.errors import InputError
from planetary_ros.gears import geometry
from planetary_ros.gears.config import BUNDLED, GearConfig, from_dict, load_config
from tests.helpers.cli import REPO


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_configs_load_and_round_trip(name):
    cfg = load_config(name)
    assert cfg.name == name
    again = from_dict(yaml.safe_load(cfg.to_yaml()), "round-trip")
    assert again.to_dict() == cfg.to_dict()


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_mesh_values_are_the_iso6336_values(name):
    for stage in load_config(name).stages:
        a = stage.pressure_angle_rad
        sp = geometry.sun_planet_geometry(stage.zs, stage.zp, stage.module_m, a)
        rp = geometry.ring_planet_geometry(stage.zr, stage.zp, stage.module_m, a)
        for mesh, geo, z1, z2 in (
            (stage.sun_mesh, sp, stage.zs, stage.zp),
            (stage.ring_mesh, rp, stage.zp, None),
        ):
            assert mesh.contact_ratio == pytest.approx(geo.contact_ratio, abs=6e-4)
            mean, p2p = geometry.iso6336_mesh_stiffness(
                z1, z2, geo.contact_ratio, stage.face_width_m
            )
            assert mesh.stiffness_mean_n_per_m == pytest.approx(mean, rel=6e-3)
            assert mesh.stiffness_peak_to_peak_n_per_m == pytest.approx(p2p, rel=6e-3)


def test_iso6336_reproduces_the_rig_figures_in_its_config():
    # config/rig.yaml's sources (ISO 6336-1, Method B): c' ~12.3 N/(mm um) sun-planet;
    # eps ~1.62 and ~1.90; mean ~4.5e8 and ~6.1e8 N/m.
    assert geometry.iso6336_single_pair_stiffness(27, 25) == pytest.approx(12.3, abs=0.05)
    sp = geometry.sun_planet_geometry(27, 25, 0.003, math.radians(20))
    rp = geometry.ring_planet_geometry(77, 25, 0.003, math.radians(20))
    assert sp.contact_ratio == pytest.approx(1.62, abs=0.01)
    assert rp.contact_ratio == pytest.approx(1.90, abs=0.03)
    assert geometry.iso6336_mesh_stiffness(27, 25, sp.contact_ratio, 0.025)[0] == pytest.approx(
        4.5e8, rel=0.02
    )


def test_base_inheritance_merges_stage_by_stage(tmp_path):
    variant = tmp_path / "variant.yaml"
    variant.write_text(
        "base: rig\nname: v\nstages:\n  - {}\n  - sun: {mass_kg: 5.5}\n"
        "operating: {input_speed_rpm: 1500.0}\n"
    )
    cfg = load_config(variant)
    rig = load_config("rig")
    assert cfg.stages[1].sun.mass_kg == 5.5
    assert cfg.stages[1].sun.teeth == rig.stages[1].sun.teeth
    assert cfg.stages[0] == rig.stages[0]
    assert cfg.operating.input_speed_rpm == 1500.0
    assert cfg.operating.load_torque_nm == rig.operating.load_torque_nm


def test_relative_base_path_and_loop(tmp_path):
    (tmp_path / "a.yaml").write_text("base: b.yaml\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\n")
    with pytest.raises(InputError, match="loops back"):
        load_config(tmp_path / "a.yaml")


def _bad(tmp_path, override: str) -> str:
    path = tmp_path / "bad.yaml"
    path.write_text("base: rig\n" + override)
    with pytest.raises(InputError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    assert "\n" not in message
    return message


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        (
            "stages:\n  - ring: {teeth: 78}\n",
            "stages[0].ring.teeth: 78: Zr must equal Zs + 2 Zp = 77",
        ),
        (
            "stages:\n  - {sun: {teeth: 28}, ring: {teeth: 78}}\n",
            "stages[0].planets: 4: 4 equally spaced planets cannot be assembled: "
            "(Zs + Zr)/N = 106/4",
        ),
        ("stages:\n  - planets: 7\n", "stages[0].planets: 7: "),
        (
            "stages:\n  - {sun: {teeth: 8}, ring: {teeth: 58}, planet: {teeth: 25}, planets: 6}\n",
            "neighbouring planets collide",
        ),
        (
            "stages:\n  - sun: {mass_kg: 0.0}\n",
            "stages[0].sun.mass_kg: 0: must be in [0.001, 100000] kg",
        ),
        (
            "stages:\n  - {}\n  - planet: {inertia_kg_m2: -1.0}\n",
            "stages[1].planet.inertia_kg_m2: -1: must be in [1e-07, 100000] kg m^2",
        ),
        (
            "stages:\n  - carrier: {bearing_stiffness_n_per_m: 0}\n",
            "stages[0].carrier.bearing_stiffness_n_per_m: 0: must be in [1000, 1e+12] N/m",
        ),
        (
            "stages:\n  - sun_mesh: {half_backlash_m: -1.0e-4}\n",
            "stages[0].sun_mesh.half_backlash_m: -0.0001: must be in [0, 0.001] m",
        ),
        (
            "stages:\n  - ring_mesh: {contact_ratio: 2.3}\n",
            "stages[0].ring_mesh.contact_ratio: 2.3: a spur mesh has 1 < eps < 2",
        ),
        (
            "stages:\n  - sun_mesh: {stiffness_mean_n_per_m: 0}\n",
            "stages[0].sun_mesh.stiffness_mean_n_per_m: 0: must be in [100000, 1e+11] N/m",
        ),
        (
            "stages:\n  - sun_mesh: {stiffness_peak_to_peak_n_per_m: 9.0e+8}\n",
            "single-contact stiffness",
        ),
        (
            "stages:\n  - sun_mesh: {damping_ratio: 1.5}\n",
            "stages[0].sun_mesh.damping_ratio: 1.5: a damping ratio must be in [0, 1)",
        ),
        (
            "operating: {input_speed_rpm: -5}\n",
            "operating.input_speed_rpm: -5: must be in [10, 10000] rpm",
        ),
        ("operating: {input_speed_rpm: 50000}\n", "operating.input_speed_rpm: 50000"),
        (
            "operating: {load_torque_nm: -1}\n",
            "operating.load_torque_nm: -1: must be in [0, 20000] N m",
        ),
        ("operating: {speed: 3}\n", "operating.speed: 3: unknown key"),
        ("stages:\n  - sun: {teeth: 27.5}\n", "stages[0].sun.teeth: 27.5: must be an integer"),
        (
            "stages:\n  - sun: {mass_kg: heavy}\n",
            "stages[0].sun.mass_kg: 'heavy': must be a number",
        ),
        (
            "stages:\n  - carrier: {teeth: 3}\n",
            "stages[0].carrier.teeth: 3: a carrier has no teeth",
        ),
        (
            "stages:\n  - {}\n  - ring: {torsional_stiffness_nm_per_rad: 100.0}\n",
            "stages[1].ring.torsional_stiffness_nm_per_rad: 100: only the held ring",
        ),
        (
            "stages:\n  - ring: {torsional_stiffness_nm_per_rad: 0}\n",
            "stages[0].ring.torsional_stiffness_nm_per_rad: 0: must be in [10, 1e+12] N m/rad",
        ),
        (
            "stages:\n  - pressure_angle_deg: 50\n",
            "stages[0].pressure_angle_deg: 50: must be in (0, 45)",
        ),
        (
            "shafts:\n  sun1_sun2: {torsional_stiffness_nm_per_rad: 0}\n",
            "shafts.sun1_sun2.torsional_stiffness_nm_per_rad: 0: must be in [10, 1e+12] N m/rad",
        ),
        (
            "drive: {stiffness_nm_per_rad: -1}\n",
            "drive.stiffness_nm_per_rad: -1: must be in [10, 1e+12] N m/rad",
        ),
        # A repeated key is refused, or the second would replace the first silently; a
        # YAML error is one line, not YAML's several with a caret.
        (
            "operating:\n  input_speed_rpm: 1000.0\n  input_speed_rpm: 2000.0\n",
            "key 'input_speed_rpm' appears twice (lines 3 and 4)",
        ),
        ("operating: [1, 2\n", "not valid YAML: line 3, column 1: expected ','"),
        # Absurd values are refused here, where the key is known, not later as tracebacks.
        ("stages:\n  - sun: {mass_kg: 1.0e-300}\n", "sun.mass_kg: 1e-300: must be in [0.001,"),
        ("stages:\n  - {module_m: 1.0e-300}\n", "stages[0].module_m: 1e-300: must be in"),
        ("drive: {stiffness_nm_per_rad: 1.0e+300}\n", "stiffness_nm_per_rad: 1e+300: must be in"),
        ("base2: x\n", "base2: 'x': unknown key"),
    ],
)
def test_every_rule_names_file_key_and_value(tmp_path, override, needle):
    assert needle in _bad(tmp_path, override)


def test_profile_shift_allows_non_standard_tooth_counts(tmp_path):
    path = tmp_path / "shifted.yaml"
    path.write_text(
        "base: rig\nstages:\n  - {ring: {teeth: 79}, profile_shift: {planet: 0.3}, planets: 2}\n"
    )
    cfg = load_config(path)
    assert cfg.stages[0].zr == 79


def test_missing_key_and_bad_files_are_named(tmp_path):
    path = tmp_path / "partial.yaml"
    path.write_text("name: partial\nstages: []\n")
    with pytest.raises(InputError, match=r"partial.yaml: stages: \[\]: must be a non-empty list"):
        load_config(path)
    path.write_text("name: partial\n")
    with pytest.raises(InputError, match=r"partial.yaml: stages: missing"):
        load_config(path)
    path.write_text("stages: [unclosed\n")
    with pytest.raises(InputError, match="not valid YAML"):
        load_config(path)
    with pytest.raises(InputError, match="'nosuch': not a bundled config"):
        load_config("nosuch")
    path.write_text("base: nosuch\n")
    with pytest.raises(InputError, match="base: 'nosuch': no such bundled config or file"):
        load_config(path)


def test_one_stage_config(tmp_path):
    path = tmp_path / "one.yaml"
    rig = yaml.safe_load(load_config("rig").to_yaml())
    rig["stages"] = rig["stages"][:1]
    del rig["shafts"]
    path.write_text(yaml.safe_dump(rig))
    cfg = load_config(path)
    assert len(cfg.stages) == 1 and cfg.shafts is None
    rig["shafts"] = yaml.safe_load(load_config("rig").to_yaml())["shafts"]
    path.write_text(yaml.safe_dump(rig))
    with pytest.raises(InputError, match="a one-stage config has no connecting shafts"):
        load_config(path)


def _schema_keys(cls: type, prefix: str = "") -> list[str]:
    """Every dotted key of the config schema (the dataclasses are the schema)."""
    hints = typing.get_type_hints(cls)
    keys = []
    for f in dataclasses.fields(cls):
        if f.name == "source":  # set by the loader, not a key
            continue
        hint, key = hints[f.name], prefix + f.name
        inner = [a for a in typing.get_args(hint) if dataclasses.is_dataclass(a)]
        if dataclasses.is_dataclass(hint):
            keys += _schema_keys(hint, key + ".")
        elif inner and typing.get_origin(hint) is tuple:
            keys += _schema_keys(inner[0], key + "[].")
        elif inner:
            keys += _schema_keys(inner[0], key + ".")
        else:
            keys.append(key)
    return keys


def test_docs_list_every_config_key_and_no_other():
    text = (REPO / "docs" / "config.md").read_text().split("## Keys", 1)[1].split("\n## ", 1)[0]
    documented = re.findall(r"^\| `([\w.\[\]]+)` \|", text, flags=re.MULTILINE)
    assert sorted(documented) == sorted(_schema_keys(GearConfig))


def test_the_docs_example_variant_loads(tmp_path):
    text = (REPO / "docs" / "config.md").read_text()
    example = text.split("```yaml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "variant.yaml"
    path.write_text(example)
    cfg = load_config(path)
    rig = load_config("rig")
    assert cfg.operating.load_torque_nm == 800.0
    assert cfg.stages[0] == rig.stages[0]
    assert cfg.stages[1].sun_mesh.damping_ratio == 0.05
    assert cfg.stages[1].ring_mesh == rig.stages[1].ring_mesh


def test_yaml_merge_keys_are_not_taken_for_repeated_keys(tmp_path):
    path = tmp_path / "merged.yaml"
    path.write_text(
        "base: rig\nx-speed: &op {input_speed_rpm: 1500.0}\noperating:\n  <<: *op\n"
        "  load_torque_nm: 100.0\n"
    )
    with pytest.raises(InputError, match="x-speed"):  # the anchor's key is unknown, not twice
        load_config(path)
