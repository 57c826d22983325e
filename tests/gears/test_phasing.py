"""Mesh phasing and the tuning law: the paper's Tables 3-8, and the law against its own physics
(phasor sums of the planet meshes, the paper's Eqs. 6-8) for any planet count."""

import cmath
import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planetary_ros.gears import geometry
from planetary_ros.gears.config import load_config
from planetary_ros.gears.phasing import (
    classify,
    predicted,
    stage_phasing,
    translational_lines_hz,
    tuning_factor,
)

TUNED_SP = (0.0, 0.75, 0.5, 0.25)
TUNED_RP = (0.0, 0.25, 0.5, 0.75)
IN_PHASE = (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("name", "table", "stage1", "stage2"),
    [
        ("model1", "Table 3", (TUNED_SP, TUNED_RP), (TUNED_SP, TUNED_RP)),
        ("model2", "Table 4", (IN_PHASE, IN_PHASE), (IN_PHASE, IN_PHASE)),
        ("model3", "Table 5", (TUNED_SP, TUNED_RP), (IN_PHASE, IN_PHASE)),
        ("rig", "Table 5", (TUNED_SP, TUNED_RP), (IN_PHASE, IN_PHASE)),
    ],
)
def test_mesh_phase_tables(name, table, stage1, stage2):
    cfg = load_config(name)
    for stage, (sp, rp) in zip(cfg.stages, (stage1, stage2), strict=True):
        ph = stage_phasing(stage)
        assert ph.sun_planet == sp, table
        assert ph.ring_planet == rp, table


TABLE_6 = {1: ("TE", "RS"), 2: ("TS", "RS"), 3: ("TE", "RS"), 4: ("TS", "RE"), 5: ("TE", "RS")}
IN_PHASE_LAW = dict.fromkeys(range(1, 6), ("TS", "RE"))


@pytest.mark.parametrize(
    ("name", "table", "stage1", "stage2"),
    [
        ("model1", "Table 6", TABLE_6, TABLE_6),
        ("model2", "Table 7", IN_PHASE_LAW, IN_PHASE_LAW),
        ("model3", "Table 8", TABLE_6, IN_PHASE_LAW),
        ("rig", "Table 8", TABLE_6, IN_PHASE_LAW),
    ],
)
def test_tuning_law_tables(name, table, stage1, stage2):
    got = {key: p.classes for key, p in predicted(load_config(name), 5).items()}
    want = {(1, h): v for h, v in stage1.items()} | {(2, h): v for h, v in stage2.items()}
    assert got == want, table


TABLE_1 = {
    # (k1 class, k2 class) -> TS/TE l1, TS/TE l2, RE/RS l1, RE/RS l2 (the paper's Table 1)
    ("0", "0"): ("TS", "TS", "RE", "RE"),
    ("0", "1"): ("TS", "TE", "RE", "RS"),
    ("0", "x"): ("TS", "TS", "RE", "RS"),
    ("1", "0"): ("TE", "TS", "RS", "RE"),
    ("1", "1"): ("TE", "TE", "RS", "RS"),
    ("1", "x"): ("TE", "TS", "RS", "RS"),
    ("x", "0"): ("TS", "TS", "RS", "RE"),
    ("x", "1"): ("TS", "TE", "RS", "RS"),
    ("x", "x"): ("TS", "TS", "RS", "RS"),
}


@pytest.mark.parametrize("planets", [4, 5, 6])
def test_coupled_law_is_table_1(planets):
    examples = {"0": [0], "1": [1, planets - 1], "x": list(range(2, planets - 1))}
    for (c1, c2), (t1, t2, r1, r2) in TABLE_1.items():
        for k1 in examples[c1]:
            for k2 in examples[c2]:
                assert classify(k1, planets).classes == (t1, r1)
                assert classify(k2, planets).classes == (t2, r2)


def _phasor_law(zs: int, planets: int, harmonic: int) -> tuple[str, str]:
    """The class from the physics: sums of the N planets' mesh-force phasors (Eqs. 6-8)."""
    gammas = [(zs * n / planets) % 1 for n in range(planets)]
    psis = [2 * math.pi * n / planets for n in range(planets)]
    rot = abs(sum(cmath.exp(-2j * math.pi * harmonic * g) for g in gammas))
    trans = max(
        abs(
            sum(
                cmath.exp(1j * (s * p - 2 * math.pi * harmonic * g))
                for g, p in zip(gammas, psis, strict=True)
            )
        )
        for s in (1, -1)
    )
    return ("TE" if trans > planets / 2 else "TS"), ("RE" if rot > planets / 2 else "RS")


@st.composite
def stages(draw):
    planets = draw(st.sampled_from([3, 4, 5]))
    zp = draw(st.integers(10, 60))
    zs = draw(st.integers(8, 120))
    zr = zs + 2 * zp
    if (zs + zr) % planets:
        zs += planets - (zs + zr) % planets  # nudge into assembly: Zs + Zr = 2 Zs + 2 Zp
        zr = zs + 2 * zp
    return zs, zr, zp, planets


@settings(max_examples=300, deadline=None)
@given(stages(), st.integers(1, 12))
def test_law_equals_phasor_sums_for_any_valid_stage(stage, harmonic):
    zs, zr, _, planets = stage
    if (zs + zr) % planets:
        return
    k = tuning_factor(harmonic, zs, planets)
    assert k == (-harmonic * zr) % planets  # equivalent form under assembly
    assert classify(k, planets).classes == tuple(_phasor_law(zs, planets, harmonic))
    # Sun and ring phases of each planet coincide under assembly (Parker & Lin sign).
    for n in range(planets):
        assert (zs * n / planets + zr * n / planets) % 1 == pytest.approx(0, abs=1e-9) or (
            (zs * n / planets + zr * n / planets) % 1 == pytest.approx(1, abs=1e-9)
        )


def _involute(rb: float, start: float, r: float, sense: int) -> tuple[complex, complex]:
    """(point at radius ``r``, point of tangency on the base circle) of the involute of the
    base circle ``rb`` that leaves it at polar angle ``start``: the end of a taut string
    unwound from the circle in ``sense`` (+1 counter-clockwise, -1 clockwise)."""
    roll = math.sqrt(r * r / (rb * rb) - 1.0)
    touch = rb * cmath.exp(1j * (start + sense * roll))
    return touch - sense * 1j * roll * touch, touch


def _circle_crossings(centre: complex, radius: float, a: complex, b: complex) -> list[float]:
    """Parameters s of the points a + s (b - a) that lie on the circle."""
    d, f = b - a, a - centre
    qa = abs(d) ** 2
    qb = 2 * (f.real * d.real + f.imag * d.imag)
    qc = abs(f) ** 2 - radius**2
    disc = qb * qb - 4 * qa * qc
    if disc < 0:
        return []
    return [(-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)]


def _foot(c: complex, a: complex, b: complex) -> tuple[float, float]:
    """(parameter s of the foot of the perpendicular from c on a + s (b - a), its length)."""
    d = b - a
    s = ((c - a).real * d.real + (c - a).imag * d.imag) / abs(d) ** 2
    return s, abs(a + s * d - c)


def _entry_delay_from_tooth_flanks(zs, zr, zp, module, alpha):
    """The delay, in mesh cycles, from a tooth pair entering the sun-planet mesh to one
    entering the ring-planet mesh of the same planet, from the planet's involute flanks
    drawn in the carrier frame; None where the contact geometry is not the plain one
    (the driven gear's tip reaches past the line of action's tangent point).

    Carrier frame, planet centre at 0, sun and ring centre on the -x axis: the sun-planet
    pitch point at (-r_p, 0), the ring-planet one at (r_p, 0). The sun turns
    counter-clockwise, so the planet turns clockwise; the sun pushes each planet tooth's
    trailing (counter-clockwise) flank and each leading (clockwise) flank pushes the ring.
    Teeth half a pitch thick on the pitch circle. Each mesh's line of action is that flank
    family's normal at its pitch point; a pair enters where the driven gear's tip circle
    cuts it (planet tip for the sun mesh, ring tip for the ring mesh). The planet angle at
    which a flank reaches each entry point gives the two meshes' entry instants.
    """
    rp, rs, rr = module * zp / 2, module * zs / 2, module * zr / 2
    rbp, rbs, rbr = (r * math.cos(alpha) for r in (rp, rs, rr))
    centre = complex(-(rs + rp), 0.0)
    pitch = 2 * math.pi / zp

    def start(sense, at):  # the flank's base-circle start for a pitch-circle crossing at `at`
        return at - cmath.phase(_involute(rbp, 0.0, rp, sense)[0])

    turn_at_entry = {}
    for mesh, sense, flank_at, pitch_point, driven_centre, driven_tip, base in (
        ("sun", -1, pitch / 4, complex(-rp, 0.0), 0j, rp + module, rbs),
        ("ring", +1, -pitch / 4, complex(rp, 0.0), centre, rr - module, rbr),
    ):
        st = start(sense, flank_at)
        # The flank of this family through the pitch point, and its normal there.
        turned = st + cmath.phase(pitch_point) - cmath.phase(_involute(rbp, st, rp, sense)[0])
        touch = _involute(rbp, turned, rp, sense)[1]
        s_other, distance = _foot(centre, touch, pitch_point)
        assert distance == pytest.approx(base, rel=1e-9)  # the common tangent of both gears
        # s = 0 at the planet's tangent point, 1 at the pitch point, s_other at the other
        # gear's: the sun pair enters beyond the pitch point, the ring pair before it.
        lo, hi = (1.0, s_other) if mesh == "sun" else (0.0, 1.0)
        at = [
            s
            for s in _circle_crossings(driven_centre, driven_tip, touch, pitch_point)
            if lo <= s <= hi
        ]
        if len(at) != 1:
            return None
        entry = touch + at[0] * (pitch_point - touch)
        flank = _involute(rbp, st, abs(entry), sense)[0]
        # The planet has turned clockwise by this much (modulo one tooth) when a flank of
        # this family reaches the entry point.
        turn_at_entry[mesh] = (cmath.phase(flank) - cmath.phase(entry)) % pitch
    return ((turn_at_entry["ring"] - turn_at_entry["sun"]) / pitch) % 1.0


@settings(max_examples=300, deadline=None)
@given(
    stages(),
    st.sampled_from([0.001, 0.003, 0.005]),
    st.floats(math.radians(14.5), math.radians(25)),
)
def test_sun_ring_phase_is_the_delay_from_a_sun_pair_to_a_ring_pair_entering(stage, module, alpha):
    """The model delays a planet's ring-planet stiffness cycle behind its sun-planet one by
    gamma_rs mesh periods: a ring pair must enter that long after a sun pair. Here the
    delay is found from the planet's tooth flanks alone, for any valid stage, module and
    pressure angle, and the closed form must equal it (to rounding)."""
    zs, zr, zp, _ = stage
    want = _entry_delay_from_tooth_flanks(zs, zr, zp, module, alpha)
    assume(want is not None)
    got = geometry.sun_ring_phase(zs, zr, zp, module, alpha)
    assert 0 <= got < 1
    assert (got - want + 0.5) % 1 - 0.5 == pytest.approx(0, abs=1e-9), (got, want)


@pytest.mark.parametrize(("stage", "documented"), [(0, 0.688), (1, 0.159)])
def test_rig_sun_ring_phases_are_the_documented_ones(stage, documented):
    """docs/model.md gives the rig's two phases; both the model's and the flanks' agree."""
    s = load_config("rig").stages[stage]
    args = (s.zs, s.zr, s.zp, s.module_m, s.pressure_angle_rad)
    assert stage_phasing(s).sun_ring == pytest.approx(documented, abs=5e-4)
    assert _entry_delay_from_tooth_flanks(*args) == pytest.approx(documented, abs=5e-4)


def test_sun_ring_phase_follows_planet_tooth_parity():
    # With identical approach lengths the phase is (Zp - 1)/2 mod 1: shifting the planet by
    # one tooth (and the ring by two) moves it by about half a cycle.
    a = math.radians(20)
    odd = geometry.sun_ring_phase(27, 77, 25, 0.003, a)
    even = geometry.sun_ring_phase(27, 79, 26, 0.003, a)
    assert (even - odd) % 1 == pytest.approx(0.5, abs=0.05)


def test_translational_lines_sit_on_one_side_of_the_mesh_harmonic():
    f_m, f_c = 666.35, 8.654
    assert translational_lines_hz(1, f_m, f_c, 1, 4) == (f_m + f_c,)
    assert translational_lines_hz(1, f_m, f_c, 3, 4) == (f_m - f_c,)
    assert translational_lines_hz(2, f_m, f_c, 2, 4) == ()
    assert translational_lines_hz(4, f_m, f_c, 0, 4) == ()
    assert translational_lines_hz(1, f_m, f_c, 1, 2) == (f_m + f_c, f_m - f_c)
