"""ISO 1328-1:2013 tolerances, gears drawn within them, and a graded run of the rig."""

import math

import numpy as np
import pytest

from planetary_ros.errors import InputError
from planetary_ros.gears import equilibrium
from planetary_ros.gears.accuracy import (
    FOURIER_ORDERS,
    draw_gear_set,
    gear_set_tolerances,
    pin_position_tolerance_m,
    round_iso_um,
    tolerances,
)
from planetary_ros.gears.config import from_dict, load_config
from planetary_ros.gears.dynamics import M_BACKLASH, M_CENTRAL
from planetary_ros.gears.equilibrium import static_equilibrium
from planetary_ros.gears.imperfections import Imperfections, apply
from planetary_ros.gears.model import assemble
from planetary_ros.gears.presets import accuracy_grade
from planetary_ros.gears.simulator import Simulator

RIG = load_config("rig")


def test_tolerances_of_the_rig_sun_are_the_formulas_by_hand():
    # Sun 1: m_n = 3 mm, z = 27, d = 81 mm, b = 25 mm; class 5, then class 7 (x 2).
    t = tolerances(27, 0.003, 0.025, 5)
    assert t.reference_diameter_m == pytest.approx(0.081)
    assert t.single_pitch_m == pytest.approx((0.081 + 1.2 + 5) * 1e-6)  # 6.281 um
    assert t.cumulative_pitch_m == pytest.approx((0.162 + 0.55 * 9 + 2.1 + 12) * 1e-6)
    assert t.total_profile_m == pytest.approx((3.2 * math.sqrt(3) + 0.22 * 9 + 0.7) * 1e-6)
    assert t.helix_m == pytest.approx((0.07 * 9 + 0.45 * 5 + 4.5) * 1e-6)  # 7.38 um
    assert t.runout_m == pytest.approx(0.9 * t.cumulative_pitch_m)
    t7 = tolerances(27, 0.003, 0.025, 7)
    assert t7.single_pitch_m == pytest.approx(2 * t.single_pitch_m)


def test_each_class_is_sqrt2_times_the_previous():
    for a in range(1, 11):
        fine, coarse = tolerances(77, 0.003, 0.025, a), tolerances(77, 0.003, 0.025, a + 1)
        for key in ("single_pitch_m", "cumulative_pitch_m", "total_profile_m", "helix_m"):
            assert getattr(coarse, key) / getattr(fine, key) == pytest.approx(math.sqrt(2))


def test_rounding_follows_the_standard_and_bad_classes_are_refused():
    assert (round_iso_um(12.4), round_iso_um(7.3), round_iso_um(3.14)) == (12.0, 7.5, 3.1)
    assert tolerances(27, 0.003, 0.025, 5, rounded=True).single_pitch_m == pytest.approx(6.5e-6)
    for bad in (0, 12, "6", True):
        with pytest.raises(InputError, match=r"must be an integer in 1\.\.11"):
            tolerances(27, 0.003, 0.025, bad)


def test_every_gear_of_the_rig_has_its_tolerances():
    names = [t.gear for t in gear_set_tolerances(RIG, 6)]
    assert names == ["sun1", "planet1", "ring1", "sun2", "planet2", "ring2"]
    # The pin tolerance is f_pT of the pin circle (2 a = 156 mm for stage 1).
    assert pin_position_tolerance_m(RIG.stages[0], 5) == pytest.approx(6.356e-6)


@pytest.mark.parametrize("grade", [3, 6, 9])
def test_drawn_gears_respect_their_tolerances(grade):
    for seed in range(5):
        errors = draw_gear_set(RIG, grade, seed)
        for stage in errors.gears:
            for g in stage.values():
                tol = g.tolerances
                assert g.single_pitch_m.size == tol.teeth
                assert abs(g.single_pitch_m.sum()) < 1e-15  # one turn closes
                np.testing.assert_allclose(
                    np.cumsum(g.single_pitch_m)[:-1], g.cumulative_pitch_m[1:], atol=1e-15
                )
                assert np.abs(g.single_pitch_m).max() <= tol.single_pitch_m * (1 + 1e-9)
                assert g.cumulative_range_m <= tol.cumulative_pitch_m * (1 + 1e-9)
                assert g.runout_m <= tol.runout_m
                assert np.all(g.profile_m <= tol.total_profile_m)
                # Of this class, not of a much finer one.
                assert g.cumulative_range_m >= 0.5 * tol.cumulative_pitch_m / math.sqrt(2)
        for pins in errors.pins:
            assert np.abs(pins.tangential_m).max() <= pins.tolerance_m
            assert np.abs(pins.radial_m).max() <= pins.tolerance_m


def test_low_orders_hold_most_of_the_cumulative_pitch():
    kept = [
        g.kept_variance
        for seed in range(10)
        for stage in draw_gear_set(RIG, 6, seed).gears
        for g in stage.values()
    ]
    assert np.mean(kept) > 0.9
    g = draw_gear_set(RIG, 6, 0).gears[0]["ring"]
    assert g.order_amplitude_m.size == FOURIER_ORDERS
    theta = 2 * np.pi * np.arange(g.tolerances.teeth) / g.tolerances.teeth
    residual = g.cumulative_pitch_m - g.cumulative_pitch_m.mean() - g.truncated(theta)
    assert np.var(residual) == pytest.approx((1 - g.kept_variance) * np.var(g.cumulative_pitch_m))


def test_a_seed_draws_the_same_gears_and_another_seed_others():
    a, b, c = draw_gear_set(RIG, 6, 1), draw_gear_set(RIG, 6, 1), draw_gear_set(RIG, 6, 2)
    np.testing.assert_array_equal(
        a.gears[0]["sun"].cumulative_pitch_m, b.gears[0]["sun"].cumulative_pitch_m
    )
    assert not np.array_equal(
        a.gears[0]["sun"].cumulative_pitch_m, c.gears[0]["sun"].cumulative_pitch_m
    )
    assert not np.array_equal(a.gears[0]["planet0"].profile_m, a.gears[0]["planet1"].profile_m)


def test_graded_terms_enter_the_mesh_table_with_pin_offsets():
    model = assemble(RIG)
    apply(model, Imperfections(accuracy_grade=6, seed=1, pin_position_error_m=5e-6))
    table = model.mesh_errors
    assert table.shape == (16, 2 * FOURIER_ORDERS + 2, 3)
    constant = table[:, -1]
    assert np.all(constant[:, 1] == 0.0)  # the pin error: omega = 0
    offset = constant[:, 0] * np.sin(constant[:, 2])
    assert np.abs(offset).max() <= 5e-6 * (math.cos(0.35) + math.sin(0.35)) + 1e-12
    assert np.abs(offset).max() > 0.5e-6
    # The planet's tangential error moves both its meshes alike, the radial one oppositely:
    # a planet's sun and ring meshes differ by 2 e_r sin(alpha) at most.
    pins = draw_gear_set(RIG, 6, 1, 5e-6).pins[0]
    sun_minus_ring = offset[0] - offset[1]
    assert sun_minus_ring == pytest.approx(-2 * pins.radial_m[0] * math.sin(math.radians(20)))


def test_a_config_errors_section_names_a_grade_in_range():
    raw = RIG.to_dict()
    raw["errors"] = {"accuracy_grade": 7, "seed": 4}
    assert from_dict(raw).errors.accuracy_grade == 7
    raw["errors"] = {"accuracy_grade": 12}
    with pytest.raises(InputError, match=r"f.yaml: errors.accuracy_grade: 12: must be"):
        from_dict(raw, "f.yaml")


def test_a_grade_6_run_of_the_rig_completes_and_counts_contact_losses():
    sensors, imp = accuracy_grade(6, seed=0)
    sim = Simulator(RIG, sensors, settle_s=0.1, imperfections=imp)
    blocks = [sim.next_block(2560) for _ in range(5)]
    data = np.concatenate([b.data for b in blocks], axis=1)
    assert np.all(np.isfinite(data))
    losses = blocks[-1].contact_losses
    assert losses.shape == (16,) and np.all(losses >= 0)
    # Class-6 errors (um) beyond the ~1 um working deflection: the meshes do lose contact.
    assert losses.sum() > 0
    # The torque still flows: the output torque averages the load.
    torque = sim.channels.index(next(c for c in sim.channels if c.name == "output_torque"))
    assert np.mean(data[torque]) == pytest.approx(RIG.operating.load_torque_nm, rel=0.05)


def test_a_perfect_rig_loses_no_contact():
    sim = Simulator(RIG, settle_s=0.1)
    block = [sim.next_block(2560) for _ in range(3)][-1]
    assert block.contact_losses.sum() == 0


@pytest.mark.parametrize(("name", "grade"), [("rig", 6), ("rig", 8), ("rig", 11), ("model3", 6)])
def test_graded_gear_sets_start_from_a_static_state_that_balances(name, grade):
    """Every seed starts (seeds 100-114 of these once failed: a planet on the edge of
    contact opened and closed pass after pass), from a state that is static: the forces
    balance to 1e-9 of the largest mesh load, every loaded mesh sits on its flank
    (L >= b), every mesh off it carries nothing, and each stage keeps a loaded path."""
    cfg = load_config(name)
    opened = 0
    for seed in range(100, 115):
        _, imp = accuracy_grade(grade, seed)
        model = assemble(cfg)
        apply(model, imp)
        eq = static_equilibrium(model)
        residual = equilibrium._state(equilibrium._undamped(model), eq.q)[0]
        assert np.abs(residual).max() <= 1e-9 * eq.mesh_force_n.max()
        gap = eq.mesh_deflection_m - model.meshes[:, M_BACKLASH]
        open_ = eq.mesh_force_n == 0
        opened += bool(open_.any())
        assert np.all(gap[open_] < 0)  # off the flank, carrying nothing
        assert np.all(gap[~open_] >= -1e-12)  # on the flank, pushing
        assert np.all(eq.mesh_force_n[~open_] > -1e-2)
        central = model.meshes[:, M_CENTRAL]
        assert all((~open_[central == c]).any() for c in np.unique(central))
    assert opened > 0  # graded errors open some meshes at rest
