"""The integrators: rk4-switch converges at RK4's order where fixed RK4 does not; its law
lines at 2 steps a sample against the converged run on the rig, model 1 and a 3-/5-planet
set; contact losses under a light load; the choice validated."""

import dataclasses

import numpy as np
import pytest

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.gears.presets import measured_like
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator
from planetary_ros.runs.convergence import at_load, from_state, study, three_and_five_planets

#: Physical suppressed lines: the measured-like gear errors without the drive's ripple
#: (which would smear every line) and without sensor noise.
ERRORS = dataclasses.replace(measured_like(0).imperfections, speed_ripple=0.0)


def _state_after(start: Simulator, integrator: str, substeps: int, samples: int) -> np.ndarray:
    sim = from_state(start, SensorConfig(integrator=integrator, substeps=substeps))
    sim.next_block(samples)
    return sim.q.copy()


def test_switch_steps_converge_at_fourth_order_where_fixed_steps_do_not():
    # The coordinates after 10 ms from one state. A stiffness jump inside a fixed step
    # costs RK4 an O(h) local error at each of the rig's 13 000 switches a second: its
    # state converges at first order. Steps that end on the switches keep the fourth.
    start = Simulator(load_config("rig"))
    ref = _state_after(start, "rk4-switch", 32, 256)
    scale = np.abs(ref).max()

    def error(integrator, substeps):
        return np.abs(_state_after(start, integrator, substeps, 256) - ref).max() / scale

    switch = [error("rk4-switch", s) for s in (2, 4)]
    fixed = [error("rk4", s) for s in (2, 4)]
    assert switch[0] / switch[1] > 10  # 2^4 = 16 at fourth order
    assert fixed[0] / fixed[1] < 4
    assert switch[0] < fixed[0] / 4


@pytest.mark.parametrize(
    ("name", "excited_pct"), [("rig", 0.2), ("model1", 0.2), ("3/5 planets", 0.25)]
)
def test_law_lines_at_two_steps_a_sample_against_the_converged_run(name, excited_pct):
    cfg = three_and_five_planets() if name == "3/5 planets" else load_config(name)
    rows, _ = study(cfg, [("rk4-switch", 2), ("rk4", 2), ("rk4", 8)], 1.0, ERRORS)
    switch, fixed, fixed_fine = rows
    assert switch.worst_excited_pct <= excited_pct
    assert switch.suppressed_max_db <= 1.0
    # Fixed RK4 at 2 steps a sample (what sweeps run) and at 8 (the reference first set
    # for the simulator) are further from the converged lines than rk4-switch at 2.
    assert switch.worst_excited_pct < fixed.worst_excited_pct
    assert switch.suppressed_max_db <= fixed.suppressed_max_db
    if name != "3/5 planets":  # on the 3/5 set fixed RK4 at 8 is within 0.06 %
        assert switch.worst_excited_pct < fixed_fine.worst_excited_pct


def test_light_load_contact_losses_match_the_converged_run():
    light = at_load(load_config("rig"), 10.0)  # 2.5 % of the rig's load: meshes open
    rows, converged = study(light, [("rk4-switch", 2)], 1.0, ERRORS)
    assert converged > 1000
    assert rows[0].contact_losses == pytest.approx(converged, rel=0.03)


def test_an_unknown_integrator_is_refused_in_one_line():
    with pytest.raises(InputError, match=r"^integrator: 'euler': must be one of rk4, rk4-switch$"):
        SensorConfig(integrator="euler")


def test_a_long_step_finds_every_switch_and_stays_in_its_buffer():
    # At 10 000 rpm and a 1 ms step (a 1 kHz internal rate) each mesh switches up to seven
    # times a step: the instants are all there, in order, within cut_capacity's buffer.
    from planetary_ros.gears.dynamics import (
        M_EPS,
        M_FREQUENCY,
        M_PHASE,
        cut_capacity,
        switching_instants,
    )
    from planetary_ros.gears.profile import constant

    sim = Simulator(load_config("rig"), profile=constant(10_000.0, 50.0), settle_s=0.0)
    system, h = sim._system, 1e-3
    cuts = np.empty(cut_capacity(system.meshes, system.profile, system.ripple, h))
    for ta in (0.0, 0.1234567):
        n = switching_instants(ta, ta + h, ta, ta + h, system.meshes, cuts)
        expected = set()
        for f, phase, eps in system.meshes[:, [M_FREQUENCY, M_PHASE, M_EPS]]:
            for k in range(
                int(np.floor(ta * f - phase)) - 1, int(np.ceil((ta + h) * f - phase)) + 1
            ):
                for x in (k, k + eps - 1.0):
                    t = (x + phase) / f
                    if ta < t < ta + h:
                        expected.add(round(t, 12))
        assert n == len(expected) > 2 * system.meshes.shape[0] + 1
        assert n < cuts.size
        assert np.all(np.diff(cuts[:n]) > 0)
        np.testing.assert_allclose(cuts[:n], sorted(expected), atol=1e-11)


def test_switches_follow_the_clock_on_a_ramp_with_ripple():
    # The instants are where tau(t) f - gamma crosses a switch, tau the clock of a run-up
    # with a 5 % drive ripple: model time and the clock part, so taking one for the other
    # moves every instant. Each is held against the root of the exact clock; taking tau as
    # linear across a 0.2 ms step moves one by up to tau'' h^2 / (8 tau'): tau'' reaches
    # 68 s^-1 here (the ramp's 60 and the ripple's 8), 3e-7 s.
    from scipy.optimize import brentq

    from planetary_ros.gears.dynamics import (
        M_EPS,
        M_FREQUENCY,
        M_PHASE,
        clock_at,
        cut_capacity,
        switching_instants,
    )
    from planetary_ros.gears.profile import ramp

    table = ramp(1000.0, 4000.0, 0.05, 100.0).clock_table(0.0)
    meshes = Simulator(load_config("rig"), settle_s=0.0)._system.meshes
    eps, w = 0.05, 2 * np.pi * 20.0
    h = 2e-4

    def clock(t: float) -> float:
        return float(clock_at(np.array([t]), table, eps, w)[0])

    capacity = cut_capacity(meshes, table, np.array([eps, w]), h)
    for ta in (0.0101, 0.0307, 0.0499):
        tb = ta + h
        tau_a, tau_b = clock(ta), clock(tb)
        assert tau_a != pytest.approx(ta, abs=1e-4)
        cuts = np.empty(10 * capacity)
        n = switching_instants(ta, tb, tau_a, tau_b, meshes, cuts)
        expected = set()
        for f, phase, e in meshes[:, [M_FREQUENCY, M_PHASE, M_EPS]]:
            first, last = np.floor(tau_a * f - phase), np.ceil(tau_b * f - phase)
            for k in range(int(first) - 1, int(last) + 1):
                for x in (k, k + e - 1.0):
                    g = lambda t, x=x, f=f, phase=phase: clock(t) * f - phase - x  # noqa: E731
                    if g(ta) < 0 < g(tb):
                        expected.add(round(brentq(g, ta, tb, xtol=1e-14), 9))
        assert n == len(expected) < capacity
        np.testing.assert_allclose(cuts[:n], sorted(expected), rtol=0, atol=4e-7)
