"""A run through changing speed: the profile drives the model, every window is read at its
own speed, and the Campbell diagram's crossings are where an order line meets a natural
frequency."""

import math

import numpy as np
import pytest

from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.gears.config import load_config
from planetary_ros.gears.kinematics import kinematics
from planetary_ros.gears.modes import natural_modes
from planetary_ros.gears.profile import constant, ramp
from planetary_ros.report.run_up import campbell_figure, levels_figure, waterfall_figure
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.analyse_all import analyse_whole_bag
from planetary_ros.runs.campbell import campbell
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag

CFG = load_config("rig")
LOAD = CFG.operating.load_torque_nm
RATE_HZ = 12800.0
CHANNELS = ["sun1_acc_x", "sun1_acc_y", "sun2_acc_x", "sun2_acc_y", "input_torque", "output_torque"]
#: The run-up: 1 s at 1000 rpm, then 100 rpm/s to 2500 rpm.
RUN_UP = ramp(1000, 2500, 15.0, LOAD, hold_s=1.0)
FIVE = AnalysisSettings(harmonics=5)
#: A line within this fraction of a natural frequency of its direction is at a resonance.
NEAR_MODE = 0.10


@pytest.fixture(scope="module")
def run_up(tmp_path_factory):
    path = tmp_path_factory.mktemp("runup") / "up"
    request = RunRequest(CFG, duration_s=16.0, profile=RUN_UP, sample_rate_hz=RATE_HZ)
    simulate_to_bag(request, path, channels=CHANNELS)
    return path


@pytest.fixture(scope="module")
def run(run_up):
    # Harmonics 1..5: above the nominal 2000 rpm the highest harmonics in band leave it
    # (indeterminate there), and the crossings below are counted on these five.
    return analyse_whole_bag(run_up, FIVE, keep_spectra=(math.inf, 500))


def test_each_window_is_read_at_the_speed_the_profile_set(run):
    assert run.windows == 8
    for w in run.records:
        t = np.linspace(w.start_s, w.end_s, 2001)
        set_rpm = float(np.mean(RUN_UP.at(t)[0]))
        assert w.input_speed_rpm == pytest.approx(set_rpm, abs=0.5), (w.start_s, set_rpm)
        # Each window's lines are at its own speed: l f_m scales with it.
        f_m1 = kinematics(CFG).stages[0].mesh_hz * w.input_speed_rpm / CFG.operating.input_speed_rpm
        line = next(r for r in w.lines if (r.stage, r.harmonic) == (1, 1))
        assert line.frequency_hz == pytest.approx(f_m1, rel=1e-6)


def _near_resonance(data, stage: int, harmonic: int, direction: str, speed: float) -> bool:
    return any(
        (c.line.stage, c.line.harmonic, c.line.direction) == (stage, harmonic, direction)
        and abs(c.speed_rpm - speed) <= NEAR_MODE * speed
        for c in data.crossings
    )


def test_run_up_levels_follow_constant_speed_runs_away_from_resonances(run, tmp_path):
    """The order-tracked levels of the excited harmonics in the run-up's windows at 1400,
    1800 and 2200 rpm equal those of constant-speed runs there within 1 dB, wherever no
    natural frequency of the line's direction lies within 10 %; the classes are the law's."""
    data = campbell(run)
    predicted = {(t.stage, t.harmonic, t.member): t for t in run.tallies.values()}
    compared = skipped = 0
    for speed in (1400, 1800, 2200):
        bag = tmp_path / f"c{speed}"
        steady_run = RunRequest(
            CFG, duration_s=2.2, profile=constant(speed, LOAD), sample_rate_hz=RATE_HZ
        )
        simulate_to_bag(steady_run, bag, channels=CHANNELS)
        steady = {(e.stage, e.harmonic, e.member): e for e in analyse_bag(bag, FIVE).result.entries}
        w = min(run.records, key=lambda w: abs(w.input_speed_rpm - speed))
        assert w.input_speed_rpm == pytest.approx(speed, abs=1.0)
        for r in w.lines:
            key = (r.stage, r.harmonic, r.member)
            p = predicted[key]
            assert (r.translational, r.rotational) == (
                str(p.predicted_translational),
                str(p.predicted_rotational),
            ), (speed, key)
            e = steady[key]
            for direction, amp, snr, cls, ref in (
                (
                    "translational",
                    r.translational_amplitude,
                    r.translational_snr_db,
                    r.translational,
                    e.translational.line.amplitude,
                ),
                (
                    "rotational",
                    r.rotational_amplitude,
                    r.rotational_snr_db,
                    r.rotational,
                    e.rotational.line.amplitude,
                ),
            ):
                if not cls.endswith("E") or snr < 20:
                    continue
                if _near_resonance(data, r.stage, r.harmonic, direction, speed):
                    skipped += 1
                    continue
                assert abs(20 * math.log10(amp / ref)) < 1.0, (speed, key, direction)
                compared += 1
    assert compared >= 20 and skipped >= 4  # both sides of the rule are exercised


def test_campbell_crossings_are_where_an_order_line_meets_a_natural_frequency(run):
    """Recomputed here from the law's k, the modes and the kinematics: l f_m meets the
    rotational modes (resonant for RE) and the planet modes (resonant where both classes
    are suppressed, k not 0, 1, N - 1); l f_m + f_c (k = 1) or l f_m - f_c (k = N - 1)
    meets the translational modes (resonant for TE, at that sideband only)."""
    from planetary_ros.gears.phasing import law

    data = campbell(run)
    lo, hi = data.speed_range_rpm
    kin = kinematics(CFG)
    rpm0 = CFG.operating.input_speed_rpm
    k_of = {(e.stage, e.harmonic): e.k for e in law(CFG, 5)}
    modes = {}  # one per (kind, frequency): degenerate pairs once
    for m in run_modes():
        if m.frequency_hz <= data.frequency_limit_hz:
            modes.setdefault((m.kind.split(",")[0], round(m.frequency_hz, 1)), m)
    expected = {}
    for s, st in enumerate(kin.stages, start=1):
        n = CFG.stages[s - 1].planets
        for harmonic in range(1, 6):
            k = k_of[(s, harmonic)]
            for side in (0, -1, 1):
                f0 = abs(harmonic * st.mesh_hz + side * st.carrier_hz)
                for (kind, _), m in modes.items():
                    if (side == 0) != (kind in ("rotational", "planet")):
                        continue
                    speed = m.frequency_hz / f0 * rpm0
                    if not lo <= speed <= hi:
                        continue
                    resonant = (
                        (kind == "rotational" and k == 0)
                        or (kind == "planet" and n >= 4 and k not in (0, 1, n - 1))
                        or (
                            kind == "translational"
                            and ((k == 1 and side == 1) or (k == n - 1 and side == -1))
                        )
                    )
                    expected[(s, harmonic, side, round(m.frequency_hz, 1), kind)] = resonant
    got = {
        (
            c.line.stage,
            c.line.harmonic,
            c.line.sideband,
            round(c.mode.frequency_hz, 1),
            c.mode.kind.split(",")[0],
        ): c.resonant
        for c in data.crossings
    }
    assert got == expected and len(got) > 20
    assert sum(got.values()) >= 10 and not all(got.values())
    for c in data.crossings:
        assert c.line.hz_per_rpm * c.speed_rpm == pytest.approx(c.frequency_hz, rel=1e-9)
        assert c.frequency_hz == c.mode.frequency_hz
    fig = campbell_figure(data)
    assert fig.crossings == data.crossings and fig.png.startswith(b"\x89PNG")
    # The tuning class along each line: a dot per window on every judged line.
    assert len(fig.points["1f_m1"]) == run.windows
    marks = {m for pts in fig.points.values() for (_, _, m) in pts}
    assert {"tuning", "suppressed"} <= marks


def run_modes():
    from planetary_ros.runs.analyse import natural_frequencies

    assert natural_modes(CFG)
    return natural_frequencies(CFG)


def test_levels_and_waterfall_figures_draw_every_window(run):
    data = campbell(run)
    levels = levels_figure(data)
    assert all(len(pts) == run.windows for pts in levels.points.values())
    assert len(levels.points) == 2 * 5 * 2 + 2 * 5  # T per sun and l, R per l, 2 stages
    water = waterfall_figure(data)
    assert water is not None and water.png.startswith(b"\x89PNG")
    # On the common grid each window's strongest line near 5 f_m1 - f_c1 (TE, k = 3) sits
    # at that order at the window's own speed: the bins are each window's, not the first's.
    f, speeds, z = water.images["sun1_acc_x"]
    kin = kinematics(CFG)
    st = kin.stages[0]
    pooled = {w.input_speed_rpm: w.spectra["sun1_acc_x"][1] for w in run.records}
    for speed, row in zip(speeds, z, strict=True):
        scale = speed / CFG.operating.input_speed_rpm
        line = (5 * st.mesh_hz - st.carrier_hz) * scale
        near = np.abs(f - line) < 0.03 * line
        # Within the window's own pooled bin (and a grid step): a first window's axis
        # for every window would put 2400 rpm's line 2.3x off.
        tol = pooled[speed] + (f[1] - f[0])
        assert abs(f[near][np.argmax(row[near])] - line) <= tol, speed
