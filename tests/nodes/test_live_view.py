"""The live view as a terminal shows it: rendered by rich into consoles of fixed sizes (80x24,
the smallest terminal a user has, and 200x50), fed the reports a real analysis of the sample
bags makes. At 80 columns no amplitude may be cut to `0.000...` nor a header to `rad/s...`,
and before the first report the view says what it waits for instead of showing a table of
dashes."""

import io
import re

import pytest

from planetary_ros.dsp.streaming import StreamReport
from planetary_ros.report.harmonic_table import Row, cells, r_unit
from planetary_ros.runs.analyse import analyse_bag
from tests.helpers.cli import REPO

pytestmark = pytest.mark.ros

SECOND_NS = 1_000_000_000


def _screen(bag: str, reports: int = 8, simulated_s: float = 9.0):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from planetary_ros.nodes.live_view import ANALYSER_STATUS, SIMULATOR_STATUS, LiveScreen
    from planetary_ros.nodes.spectrum_analyser import report_message

    analysis = analyse_bag(REPO / "bags" / bag)
    screen = LiveScreen("rig", 60.0, 2.0)
    t0 = 1_700_000_000 * SECOND_NS
    # Values as wide as a long run makes them.
    sim = {
        "simulated_s": f"{simulated_s:.3f}",
        "stream_start_ns": str(t0),
        "real_time_factor": "0.999",
        "lag_s": "0.004",
        "blocks_published": "172800",
    }
    ana = {"report_latency_ms": "151.3", "gaps": "12", "bad_blocks": "3"}
    status = [
        DiagnosticStatus(name=name, values=[KeyValue(key=k, value=v) for k, v in d.items()])
        for name, d in ((SIMULATOR_STATUS, sim), (ANALYSER_STATUS, ana))
    ]
    screen.on_diag(DiagnosticArray(status=status))
    for k in range(reports):
        start = t0 + k * SECOND_NS
        report = StreamReport(start, start + 2 * SECOND_NS, analysis.result, 0)
        screen.on_report(report_message(report, "rig"))
    return screen, analysis


def _render(screen, width: int, height: int) -> list[str]:
    from rich.console import Console

    console = Console(
        width=width, height=height, file=io.StringIO(), record=True, color_system=None
    )
    console.print(screen)
    return console.export_text().rstrip("\n").split("\n")


def _row_lines(lines: list[str]) -> dict[tuple[str, str, str], str]:
    """Table lines by (stage, l, member)."""
    out = {}
    for line in lines:
        m = re.match(r"\s*(\d+)\s+(\d+)\s+[\d.]+\s+(\S+)\s", line)
        if m:
            out[m.groups()] = line
    return out


@pytest.mark.parametrize("bag", ["rig_clean", "rig_measured_like"])
@pytest.mark.parametrize(("width", "height"), [(80, 24), (200, 50)])
def test_the_view_fits_the_terminal_and_cuts_no_number(bag, width, height):
    screen, analysis = _screen(bag)
    lines = _render(screen, width, height)
    assert len(lines) <= height, "\n".join(lines)
    assert max(len(line) for line in lines) <= width
    text = "\n".join(lines)
    assert "…" not in text and "..." not in text, text  # rich's ellipsis: a cut cell
    rows = [Row.from_entry(e) for e in analysis.result.entries]
    shown = _row_lines(lines)
    unit = r_unit(rows)
    for row in rows:
        key = (str(row.stage), str(row.harmonic), row.member)
        if key not in shown:
            continue
        # Every cell whole, in the table's order, on its row's line.
        pattern = r"\s+".join(re.escape(c) for c in cells(row, width >= 160, unit))
        assert re.search(pattern, shown[key]), (cells(row, width >= 160, unit), shown[key])
    header = next(line for line in lines if line.lstrip().startswith("st "))
    for name in ("f [Hz]", "member", "pred", "meas", "cause", "T m/s^2", "R rad/s^2", "ok"):
        assert name in header
    # The run's time, the window's time, the sources' health (one line each) and the verdict.
    assert (
        lines[1]
        == "sim 1.00x real time, lag 0.00 s, 172800 blocks | analyser 151 ms, gaps 12, bad 3"
    )
    assert lines[2].startswith("st l f [Hz] member")
    assert "9.0 of 60 s, 51.0 s left" in lines[0]
    assert "window 7.0-9.0 s at 2000 rpm" in lines[0]
    verdict = next(line for line in lines if line.startswith("verdict "))
    assert verdict.split()[1].rstrip(":") in ("confirmed", "inconclusive"), verdict
    legend = "\n".join(lines[-3:])
    assert all(code in legend for code in ("TE/TS", "tun", "err", "mis", "sup", "SNR"))
    if width == 200:
        assert len(shown) == len(rows)  # a big terminal shows every row
    hidden = len(rows) - len(shown)
    if hidden:
        note = next(line for line in lines if line.startswith(f"+{hidden} rows"))
        disagreeing = [r for r in rows if not r.agree]
        # A short terminal keeps every disagreement: the rows it leaves out agree.
        for r in disagreeing:
            assert (str(r.stage), str(r.harmonic), r.member) in shown
        assert "(as predicted) not shown" in note


def test_through_a_run_up_the_view_shows_where_the_drive_is_set_ahead_of_the_window():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from planetary_ros.nodes.live_view import SIMULATOR_STATUS

    screen, _ = _screen("rig_clean")
    status = screen.diag[SIMULATOR_STATUS] | {"set_speed_rpm": "2150.0"}
    values = [KeyValue(key=k, value=v) for k, v in status.items() if not k.startswith("_")]
    screen.on_diag(DiagnosticArray(status=[DiagnosticStatus(name=SIMULATOR_STATUS, values=values)]))
    line = _render(screen, 80, 24)[0]
    assert "window 7.0-9.0 s at 2000 rpm" in line and "set 2150 rpm" in line


def test_a_narrow_terminal_is_told_to_widen_not_shown_cut_numbers():
    screen, _ = _screen("rig_clean")
    lines = _render(screen, 60, 20)
    text = "\n".join(lines)
    assert "…" not in text
    assert "the table needs 80 columns (this terminal has 60): widen it" in text.replace("\n", " ")
    assert max(len(line) for line in lines) <= 60


def test_a_short_terminal_names_the_disagreements_it_cannot_show():
    """Every row disagreeing and too few lines for them all: the note says so, in words."""
    screen, _ = _screen("rig_measured_like")
    for e in screen.last.entries:
        e.agree = False
    lines = _render(screen, 80, 20)
    note = next(line for line in lines if line.startswith("+"))
    assert re.match(r"\+\d+ rows \(\d+ disagreeing\) not shown: ", note), note
    assert len(lines) <= 20


def test_every_excited_line_has_a_trend():
    screen, analysis = _screen("rig_measured_like", reports=10)
    lines = _render(screen, 120, 40)
    shown = _row_lines(lines)
    for e in analysis.result.entries:
        excited = any("E" in f"{j.measured}{j.predicted}" for j in (e.translational, e.rotational))
        line = shown[(str(e.stage), str(e.harmonic), e.member)]
        spark = re.search(r"[TR] ([▁▂▃▄▅▆▇█]+)\s*$", line)
        assert bool(spark) == excited, line
        if spark:  # a steady level: the same block throughout, one per report
            assert len(spark.group(1)) == 10 and len(set(spark.group(1))) == 1


def test_the_trend_follows_a_rising_level():
    from planetary_ros.nodes.live_view import sparkline

    assert sparkline([-40.0, -30.0, -20.0, -10.0], 8) == "▁▃▆█"
    assert sparkline([-20.0] * 5, 3) == "▅▅▅"
    assert sparkline([float("nan"), -20.0], 8) == " ▅"


def test_before_the_first_report_the_view_says_what_it_waits_for():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from planetary_ros.nodes.live_view import SIMULATOR_STATUS, LiveScreen

    screen = LiveScreen("rig", 30.0, 2.0)
    assert "waiting for the rig simulator" in "\n".join(_render(screen, 80, 24))
    status = DiagnosticStatus(
        name=SIMULATOR_STATUS, values=[KeyValue(key="simulated_s", value="1.300")]
    )
    screen.on_diag(DiagnosticArray(status=[status]))
    lines = _render(screen, 80, 24)
    assert "1.3 of 30 s, 28.7 s left" in lines[0]
    assert any(
        "waiting for the first 2 s analysis window: 1.3 s of signal so far" in x for x in lines
    )


def test_a_view_on_another_host_than_the_source_shows_the_source_s_duration():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from planetary_ros.nodes.live_view import SIMULATOR_STATUS, LiveScreen

    screen = LiveScreen("rig", 0.0, 2.0)  # the consumers' side does not know the duration
    values = {"simulated_s": "4.000", "duration_s": "30"}
    status = DiagnosticStatus(
        name=SIMULATOR_STATUS, values=[KeyValue(key=k, value=v) for k, v in values.items()]
    )
    screen.on_diag(DiagnosticArray(status=[status]))
    assert "4.0 of 30 s, 26.0 s left" in screen.timeline()
    values["duration_s"] = "0"  # a run until stopped
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    screen.on_diag(DiagnosticArray(status=[status]))
    assert "4.0 s (until Ctrl-C)" in screen.timeline()


def test_before_the_first_report_the_headline_shows_no_nan():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from planetary_ros.nodes.live_view import ANALYSER_STATUS, LiveScreen

    screen = LiveScreen("rig", 30.0, 2.0)
    status = DiagnosticStatus(
        name=ANALYSER_STATUS, values=[KeyValue(key="report_latency_ms", value="nan")]
    )
    screen.on_diag(DiagnosticArray(status=[status]))
    line = screen.headline()
    assert "nan" not in line and "analyser - ms" in line, line


@pytest.mark.parametrize(("width", "height"), [(80, 24), (100, 30), (160, 40)])
def test_no_phrase_of_the_view_is_broken_across_lines(width, height):
    """The verdicts break between verdicts, the legend between its lines, a hidden row is
    named as its line (``sun1 2f_m1``), and nothing reads ``nan``."""
    from planetary_ros.report.harmonic_table import legend_lines

    screen, _ = _screen("rig_measured_like")
    lines = _render(screen, width, height)
    text = "\n".join(lines)
    assert len(lines) <= height and "nan" not in text
    for v in screen.last.verdicts:
        phrase = f"{v.stage}{v.direction[0].upper()} {v.verdict} {v.margin:+.2f}"
        assert any(phrase in line for line in lines), (phrase, text)
    for legend_line in legend_lines(width):  # whole sentences, the long legend from 160
        assert legend_line in lines, (legend_line, text)
    hidden = [line for line in lines if "not shown:" in line]
    assert hidden or height >= 40, text  # 30 rows do not fit 24 or 30 lines
    for line in hidden:
        assert re.search(r"not shown: sun\d \d+f_m\d", line), line
    # The row whose rotation is excited against the law trends its rotation.
    row = next(line for line in lines if line.startswith(" 1 1  666.3 sun1"))
    assert "tun/err" in row and " R " in row, row
