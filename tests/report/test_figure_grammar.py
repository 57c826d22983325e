"""Every figure kind keeps the visual grammar (report.visual_grammar.check, on the figure as
saved: no text outside the canvas or over another, none under 8 pt, no cause colour on a
non-cause artist), drawn as a user gets it: on both sample bags, on a run-up analysed as
``analyse --campbell`` does and on a sweep; and what each figure says where it used to be
silent or ambiguous."""

import math

import numpy as np
import pytest

from planetary_ros.cli.analyse import RUN_UP_HOP_S, WATERFALL_BINS
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.gears.config import load_config
from planetary_ros.gears.profile import ramp
from planetary_ros.report import plots, run_up, sweep_plots
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.analyse_all import analyse_whole_bag
from planetary_ros.runs.campbell import campbell
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from planetary_ros.runs.sweep import SweepSettings, run_sweep, sweep_points
from tests.helpers.cli import REPO

pytestmark = pytest.mark.timeout(900)

SAMPLES = ("rig_clean", "rig_measured_like")
CFG = load_config("rig")


@pytest.fixture(scope="module")
def samples():
    return {name: analyse_bag(REPO / "bags" / name) for name in SAMPLES}


@pytest.fixture(scope="module")
def run_up_data(tmp_path_factory):
    """An 8 s run-up from 1000 to 2500 rpm (1 s held), every harmonic in band."""
    path = tmp_path_factory.mktemp("grammar") / "up"
    profile = ramp(1000, 2500, 7.0, CFG.operating.load_torque_nm, hold_s=1.0)
    simulate_to_bag(RunRequest(CFG, duration_s=8.0, profile=profile), path)
    run = analyse_whole_bag(
        path, AnalysisSettings(), keep_spectra=(math.inf, WATERFALL_BINS), hop_s=RUN_UP_HOP_S
    )
    return run, campbell(run)


@pytest.fixture(scope="module")
def sweep_table(tmp_path_factory):
    settings = SweepSettings(duration_s=2.1, sample_rate_hz=12_800.0, window_s=2.0)
    points = sweep_points(["rig"], [1800.0, 2000.0, 2200.0], None, [0], settings, True)
    return run_sweep(points, tmp_path_factory.mktemp("sweep"), serial=True).table


@pytest.mark.parametrize("db", [False, True], ids=["linear", "db"])
def test_the_figures_of_a_run_keep_the_grammar(samples, db):
    for name, analysis in samples.items():
        for fig in plots.figures(analysis, db=db):
            assert fig.problems == [], (name, fig.name, fig.problems[:5])


def test_compare_keeps_the_grammar(samples):
    fig = plots.compare_figure(
        samples["rig_clean"], samples["rig_measured_like"], "bags/rig_clean (rig)",
        "bags/rig_measured_like (rig)",
    )  # fmt: skip
    assert fig.problems == [], fig.problems[:5]


def test_the_run_up_figures_keep_the_grammar(run_up_data):
    _, data = run_up_data
    figs = run_up.run_up_figures(data)
    assert [f.name for f in figs] == ["campbell.png", "levels.png", "waterfall.png"]
    for fig in figs:
        assert fig.problems == [], (fig.name, fig.problems[:5])


def test_the_sweep_figures_keep_the_grammar(sweep_table):
    for fig in sweep_plots.sweep_figures(sweep_table):
        assert fig.problems == [], (fig.name, fig.problems[:5])


def test_a_suppressed_translational_line_is_marked_at_the_tables_place_in_every_panel(samples):
    """Both sidebands of a line suppressed in translation are floors: the marker sits at
    l f_m, as the table's f column, the same in the sun 1 and sun 2 panels, with a bar
    across the two sidebands; an excited one at the sideband its label names."""
    analysis = samples["rig_measured_like"]
    panels = [p for p in plots.spectrum_panels(analysis) if p.direction == "translational"]
    table = {(e.stage, e.harmonic, e.member): e for e in analysis.result.entries}
    where: dict[tuple[int, int], set[float]] = {}
    spans = 0
    for p in panels:
        for m in p.markers:
            if m.mark == "unjudged":
                continue
            e = table[(m.stage, m.harmonic, p.member)]
            if str(e.translational.measured) == "TS":
                assert "±f_c" in m.name and m.frequency_hz == e.rotational.line.frequency_hz
                low, high = m.span_hz
                f_c = abs(e.translational.line.frequency_hz - e.rotational.line.frequency_hz)
                assert (low, high) == pytest.approx((m.frequency_hz - f_c, m.frequency_hz + f_c))
                where.setdefault((m.stage, m.harmonic), set()).add(round(m.frequency_hz, 6))
                spans += 1
            else:
                assert m.span_hz is None
                assert m.frequency_hz == e.translational.line.frequency_hz
    assert spans >= 10
    assert all(len(v) == 1 for v in where.values()), where


def test_the_run_up_is_read_in_overlapping_windows_and_its_figures_say_what_they_leave(
    run_up_data,
):
    run, data = run_up_data
    assert run.windows == 13  # an 8 s run in 2 s windows every 0.5 s (end to end: 4)
    starts = [w.start_s for w in run.records]
    assert np.allclose(np.diff(starts), RUN_UP_HOP_S, atol=0.01)
    # The diagram stops at the band the windows judged in, not above the sample rate.
    assert data.frequency_limit_hz < 0.5 * 25_600
    water = run_up.waterfall_figure(data)
    f, _, _ = water.images["sun1_acc_x"]
    tops = [w.spectra["sun1_acc_x"] for w in run.records]
    assert f[-1] == pytest.approx(min(s[0] + s[1] * (s[2].size - 1) for s in tops))
    assert f[-1] > 9 * 666.3  # 9 f_m1 and its sidebands inside
    campbell_fig = run_up.campbell_figure(data)
    # Every natural frequency named (or counted as left out): none silently.
    named = [lbl for lbl in campbell_fig.labels if " Hz " in lbl]
    assert len(named) == len(data.modes)


def test_a_planet_mode_crossing_says_the_law_drives_it(run_up_data):
    _, data = run_up_data
    planet = [c for c in data.crossings if c.mode.type == "planet" and c.resonant]
    assert planet, "the rig's run-up crosses a planet mode with a both-suppressed harmonic"
    for c in planet:
        assert c.why == "TS RS: drives the planets' modes"
        assert c.line.predicted == "RS"  # the rotational class alone reads as suppressed


def test_the_sweep_table_names_the_rotational_channel_and_unit(sweep_table):
    rows = sweep_table.to_pylist()
    assert {r["rotational_channel"] for r in rows} >= {"input_encoder"}
    for r in rows:
        unit = {"input_encoder": "rad/s^2", "input_torque": "N m"}[r["rotational_channel"]]
        assert r["rotational_unit"] == unit
