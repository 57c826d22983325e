"""The shipped Foxglove layout: what `planetary-rig foxglove-layout` prints, a layout Foxglove
imports (its panels' config keys), and every message path in it read from a recorded run by
Foxglove's own decoder and Foxglove's path grammar (tools/foxglove/layout_check.mjs). These
tests never skip: without Node they fail."""

import json

import pytest

from planetary_ros.gears.config import load_config
from planetary_ros.msgs import topics
from planetary_ros.report.foxglove_layout import foxglove_layout, layout_paths
from tests.helpers.cli import REPO, run_cli
from tests.helpers.foxglove import run_client

SHIPPED = REPO / "config" / "foxglove" / "rig.json"
CHECKER = REPO / "tools" / "foxglove" / "layout_check.mjs"
PANEL_TYPES = {"Plot", "Table", "StateTransitions", "DiagnosticSummary"}
#: Foxglove's Plot panel config (PlotConfig) and series (PlotPath) keys.
PLOT_KEYS = {"paths", "showLegend", "legendDisplay", "showXAxisLabels", "xAxisVal", "isSynced"}
X_AXIS_VALUES = {"timestamp", "index", "custom", "currentCustom"}


def _check(layout_file, bag) -> dict:
    return run_client(CHECKER, str(layout_file), str(bag), timeout=180)[1]


def _leaves(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _leaves(node["first"]) + _leaves(node["second"])


def test_the_shipped_layout_is_what_the_command_prints(tmp_path):
    out = run_cli("foxglove-layout")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == json.loads(SHIPPED.read_text())
    written = tmp_path / "layout.json"
    assert run_cli("foxglove-layout", "rig", "--out", str(written)).returncode == 0
    assert written.read_text() == SHIPPED.read_text()
    again = run_cli("foxglove-layout", "rig", "--out", str(written))  # never over a file unasked
    assert again.returncode == 2 and "already exists" in again.stderr
    assert run_cli("foxglove-layout", "rig", "--out", str(written), "--force").returncode == 0


def test_the_layout_is_foxglove_s_layout_format():
    layout = json.loads(SHIPPED.read_text())
    assert set(layout) == {"configById", "globalVariables", "userNodes", "playbackConfig", "layout"}
    panels = layout["configById"]
    assert sorted(_leaves(layout["layout"])) == sorted(panels)  # every panel placed, once
    for pid, config in panels.items():
        assert pid.split("!")[0] in PANEL_TYPES, pid
        # Every panel titled, for Foxglove and Lichtblick.
        assert config["foxglovePanelTitle"] == config["lichtblickPanelTitle"] != "", pid
        if pid.startswith("Plot!"):
            assert set(config) >= PLOT_KEYS, pid
            assert config["xAxisVal"] in X_AXIS_VALUES
            for series in config["paths"]:
                assert {"value", "enabled", "timestampMethod"} <= set(series)
                assert series["timestampMethod"] in {"receiveTime", "headerStamp"}
            if config["xAxisVal"] == "currentCustom":
                assert config["xAxisPath"]["value"].endswith(".frequencies_hz[:]")
    spectra = [p for p in panels if p.startswith("Plot!sun")]
    assert len(spectra) == 4  # both suns, translation and rotation
    # The suns' rotation is the input shaft's: each panel says it shows the other's spectrum.
    assert "the same spectrum as sun2's" in panels["Plot!sun1-rotational"]["foxglovePanelTitle"]
    assert "the same spectrum as sun1's" in panels["Plot!sun2-rotational"]["foxglovePanelTitle"]


def test_no_trend_wears_a_cause_colour_but_the_error_points():
    from planetary_ros.report.visual_grammar import CAUSE_COLOURS

    layout = json.loads(SHIPPED.read_text())
    for pid in ("Plot!trend-translational", "Plot!trend-rotational"):
        for series in layout["configById"][pid]["paths"]:
            error = '{cause=="error"}' in series["value"]
            assert (series["color"] in CAUSE_COLOURS) is error, series
            assert series["showLine"] is not error


def test_the_trend_follows_the_gear_set_s_law():
    """The trend panels name the harmonics the law predicts excited, so another gear set gets
    other paths: the 3-/5-planet set's stage 2 excites other harmonics than the rig's."""
    rig = layout_paths(foxglove_layout(load_config("rig"), 5)).series
    other = layout_paths(
        foxglove_layout(load_config(str(REPO / "config/examples/rig_3_5_planets.yaml")), 5)
    ).series
    assert rig["Plot!trend-translational"] != other["Plot!trend-translational"]

    def split(paths):
        error = [p for p in paths if '{cause=="error"}' in p]
        return len(paths) - len(error), len(error)

    # TE at l = 1, 3, 5 of stage 1; the other 7 of the 10 only where gear errors excite them.
    assert split(rig["Plot!trend-translational"]) == (3, 7)
    # RE at l = 4 of stage 1 and every l of stage 2; l = 1, 2, 3, 5 of stage 1 error points.
    assert split(rig["Plot!trend-rotational"]) == (6, 4)


def test_the_checker_catches_a_path_that_reads_nothing_and_one_that_does_not_parse(tmp_path):
    layout = json.loads(SHIPPED.read_text())
    panel = layout["configById"]["Plot!sun1-translational"]
    panel["paths"][0]["value"] = "/rig/spectrum/sun1_translational.no_such_field[:]"
    layout["configById"]["Table!entries"]["topicPath"] = "/rig/tuning_report.entries[1:"
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(layout))
    got = _check(broken, REPO / "bags" / "rig_clean")
    assert any("entries[1:" in e for e in got["errors"])
    (bad,) = [p for p in got["paths"] if "no_such_field" in p["path"]]
    assert bad["matched"] == 0


def _is_error_trend(p: dict) -> bool:
    return '{cause=="error"}' in p["path"]


@pytest.mark.ros
@pytest.mark.timeout(240)
def test_every_path_of_the_layout_reads_a_recorded_run(processes, tmp_path):
    """A clean run: every path reads every message, but the error points, which read none
    (no line is excited against the law); the spectra reach past the highest judged line."""
    bag = tmp_path / "run"
    up = processes.cli("up", "rig", "--duration", "6", "--record", str(bag))
    assert up.wait(180) == 0, up.stderr.read()
    got = _check(SHIPPED, bag)
    assert not got["errors"], got["errors"]
    errors = [p for p in got["paths"] if _is_error_trend(p)]
    assert errors and all(p["matched"] == 0 and p["messages"] >= 3 for p in errors)
    got["paths"] = [p for p in got["paths"] if not _is_error_trend(p)]
    x = {p["panel"]: p["max"] for p in got["paths"] if p["role"] == "x"}
    for t in ("translational", "rotational"):  # 0.4 of 25.6 kHz, at most to Nyquist
        for sun in ("sun1", "sun2"):
            assert 10_240.0 <= x[f"Plot!{sun}-{t}"] <= 12_800.0, (sun, t, x)
    expected_kind = {
        "x": ["number"],
        "series": ["number"],
        "table": ["array"],
        "state": ["string"],
        "topic": ["object"],
    }
    for p in got["paths"]:
        assert p["messages"] >= 3, p  # a run of 6 s: a spectrum a second, reports 4 a second
        assert p["matched"] == p["messages"], p  # every message has what the path names
        assert p["kinds"] == expected_kind[p["role"]], p
        assert p.get("length_mismatches", 0) == 0, p  # series and x pair index by index
    by_path = {p["path"]: p for p in got["paths"]}
    for t in topics.SPECTRA:
        assert (
            by_path[f"{t.name}.amplitudes_db[:]"]["finite"]
            == by_path[f"{t.name}.frequencies_hz[:]"]["finite"]
        )
        # The clean rig has tuning-excited lines in each spectrum, marked; no error marks.
        assert by_path[f"{t.name}.tuning_db[:]"]["finite"] > 0
        assert by_path[f"{t.name}.error_db[:]"]["finite"] == 0
    trends = [p for p in got["paths"] if p["panel"].startswith("Plot!trend")]
    assert trends and all(p["finite"] == p["messages"] for p in trends)


@pytest.mark.ros
@pytest.mark.timeout(240)
def test_the_error_points_show_a_line_gear_errors_excite(processes, tmp_path):
    """A measured-like run at 12.8 kHz (gear errors), with the layout made for that rate:
    every path but the error points reads every message; the error points read the lines
    the law suppresses in the windows where they are excited, and nothing else; the spectra
    reach the rig's strongest line, 9 f_m1 - f_c1 at 5988 Hz, above the analysed band
    (5.12 kHz), where they used to stop."""
    bag, layout = tmp_path / "run", tmp_path / "layout.json"
    made = run_cli("foxglove-layout", "rig", "--sample-rate", "12800", "--out", str(layout))
    assert made.returncode == 0, made.stderr
    up = processes.cli(
        "up",
        "rig",
        "--duration",
        "6",
        "--sample-rate",
        "12800",
        "--measured-like",
        "--record",
        str(bag),
    )
    assert up.wait(180) == 0, up.stderr.read()
    got = _check(layout, bag)
    assert not got["errors"], got["errors"]
    for p in got["paths"]:
        if not _is_error_trend(p):
            assert p["matched"] == p["messages"] >= 3, p
    x = {p["panel"]: p["max"] for p in got["paths"] if p["role"] == "x"}
    for t in ("translational", "rotational"):
        for sun in ("sun1", "sun2"):
            assert 6000.0 <= x[f"Plot!{sun}-{t}"] <= 6400.0, (sun, t, x)
    errors = [p for p in got["paths"] if _is_error_trend(p)]
    assert sum(p["matched"] for p in errors) > 0, errors
    for p in errors:
        assert p["finite"] == p["matched"] and p["kinds"] in ([], ["number"]), p
