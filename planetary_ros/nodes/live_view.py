"""The live terminal view of ``planetary-rig up``: a small node that listens to the tuning
reports and /diagnostics, and a screen (:class:`LiveScreen`, no ROS) that renders them to
whatever terminal it is given.

The screen is built for 80x24 first: a headline (run time and time left, the analysed
window, the sources' health), the harmonic table of ``analyse`` (report.harmonic_table, one
layout everywhere), the verdict per stage and direction, the trend of every excited line's
level over the last reports as a sparkline, and a one-line legend. A wider terminal gets the
table's depth and channel columns and the trend as a column of the table.
"""

from __future__ import annotations

import math
import time
from collections import deque

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from planetary_rig_msgs.msg import TuningReport
from rich.console import Console, ConsoleOptions, Group, RenderResult
from rich.table import Table
from rich.text import Text

from planetary_ros.msgs.topics import DIAGNOSTICS, NAMESPACE, TUNING_REPORT
from planetary_ros.nodes.qos import RELIABLE
from planetary_ros.report.harmonic_table import (
    Row,
    cells,
    columns,
    fit,
    hidden_note,
    legend_lines,
    r_unit,
)

#: The diagnostics status names of the rig's two sources of figures (their nodes' names).
SIMULATOR_STATUS = f"{NAMESPACE}/rig_simulator"
ANALYSER_STATUS = f"{NAMESPACE}/spectrum_analyser"
#: Reports a trend remembers (one a second by default: the last minute).
TREND_REPORTS = 60
#: A trend spans at least this many dB, so a steady line draws flat, not as noise.
TREND_MIN_SPAN_DB = 6.0
SPARK = "▁▂▃▄▅▆▇█"
#: A trend's characters at most, and the fewest worth showing.
TREND_WIDTH = 16
MIN_TREND = 4
#: The narrowest terminal the table fits whole.
MIN_WIDTH = 80
#: From this width on, the legend explains every code in full (three lines at 160).
FULL_LEGEND = 160
#: Where the cause and agreement sit among a row's cells (report.harmonic_table.cells).
CAUSE_CELL, OK_CELL = 6, 11
#: How a verdict is shown: green where the law holds, red where another law explains more.
VERDICT_STYLE = {"confirmed": "green", "contradicted": "bold red", "inconclusive": "yellow"}
#: A cause in the table: error-excited lines stand apart (blue, as the paper's Fig. 16b).
CAUSE_STYLE = {"err": "blue", "mis": "bold red"}


def sparkline(levels_db: list[float], width: int) -> str:
    """The last ``width`` levels as block characters over their own range (at least
    :data:`TREND_MIN_SPAN_DB`); a level not measured is a space."""
    tail = levels_db[-width:]
    finite = [x for x in tail if math.isfinite(x)]
    if not finite:
        return " " * len(tail)
    low, top = min(finite), max(finite)
    if top - low < TREND_MIN_SPAN_DB:
        mid = (top + low) / 2
        low, top = mid - TREND_MIN_SPAN_DB / 2, mid + TREND_MIN_SPAN_DB / 2
    span = top - low
    return "".join(
        SPARK[min(len(SPARK) - 1, int((x - low) / span * len(SPARK)))] if math.isfinite(x) else " "
        for x in tail
    )


def _excited_level_db(row: Row) -> tuple[str, float] | None:
    """The direction a row's line is excited in and its level: where it is excited against
    the law (the line the row is about), else where it is measured excited, else where it
    is predicted so."""
    t, r = row.measured.split()
    pt, pr = row.predicted.split()
    t_err, r_err = row.cause_t == "error", row.cause_r == "error"
    choices = (
        (t_err, row.t_amplitude, "T"),
        (r_err, row.r_amplitude, "R"),
        (t == "TE", row.t_amplitude, "T"),
        (r == "RE", row.r_amplitude, "R"),
        (pt == "TE", row.t_amplitude, "T"),
        (pr == "RE", row.r_amplitude, "R"),
    )
    for excited, amplitude, tag in choices:
        if excited:
            db = 20 * math.log10(amplitude) if amplitude > 0 else math.nan
            return tag, db
    return None


class LiveScreen:
    """What the live view shows, from the reports and diagnostics it is given; a rich
    renderable that lays itself out for the console's width and height.

    Args:
        config: gear set name, for the headline.
        duration_s: the run's length (0: until Ctrl-C).
        window_s: the analysis window, for the message before the first report.
        source: the node that streams the rig's signals (the simulator, or a source of a
            real rig's data), whose diagnostics give the run's time.
    """

    def __init__(
        self,
        config: str = "",
        duration_s: float = 0.0,
        window_s: float = 2.0,
        source: str = "rig_simulator",
    ) -> None:
        self.source_status = f"{NAMESPACE}/{source}"
        self.source = source.replace("_", " ")
        self.config = config
        self.duration_s = duration_s
        self.window_s = window_s
        self.reports = 0
        self.last: TuningReport | None = None
        self.diag: dict[str, dict[str, str]] = {}
        #: When each node's diagnostics last came [s, monotonic clock].
        self.heard: dict[str, float] = {}
        self.trends: dict[tuple[int, int, str], tuple[str, deque[float]]] = {}

    def on_report(self, msg: TuningReport) -> None:
        self.reports += 1
        self.last = msg
        for row in (Row.from_message(e) for e in msg.entries):
            level = _excited_level_db(row)
            if level is None:
                continue
            key = (row.stage, row.harmonic, row.member)
            self.trends.setdefault(key, (level[0], deque(maxlen=TREND_REPORTS)))[1].append(level[1])

    def on_diag(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()
        for s in msg.status:
            self.diag[s.name] = {kv.key: kv.value for kv in s.values} | {"_message": s.message}
            self.heard[s.name] = now

    # -- text --------------------------------------------------------------------------

    def _duration_s(self) -> float:
        """The run's length: this side's, else the one the source says (a source on
        another host), else 0 (until stopped)."""
        if self.duration_s > 0:
            return self.duration_s
        try:
            return float(self.diag[self.source_status]["duration_s"])
        except (KeyError, ValueError):
            return 0.0

    def _simulated_s(self) -> float | None:
        try:
            return float(self.diag[self.source_status]["simulated_s"])
        except (KeyError, ValueError):
            return None

    def timeline(self) -> str:
        """Run time, time left and the analysed window, in the data's time."""
        sim = self._simulated_s()
        window = self._window()
        if sim is not None and window is not None:
            # Diagnostics come once a second, reports four times: the run is at least as
            # far as the window it reported.
            sim = max(sim, window[1])
        parts = [self.config or "rig"]
        if sim is None:
            parts.append("starting")
        elif self._duration_s() > 0:
            duration = self._duration_s()
            left = max(duration - sim, 0.0)
            parts.append(f"{sim:.1f} of {duration:g} s, {left:.1f} s left")
        else:
            parts.append(f"{sim:.1f} s (until Ctrl-C)")
        if window is not None:
            speed = getattr(self.last, "input_speed_rpm", 0.0)
            at = f" at {speed:.0f} rpm" if speed > 0 else ""
            parts.append(f"window {window[0]:.1f}-{window[1]:.1f} s{at}")
        set_rpm = self.diag.get(self.source_status, {}).get("set_speed_rpm")
        if set_rpm and window is not None and abs(float(set_rpm) - speed) >= 1.0:
            parts.append(f"set {float(set_rpm):.0f} rpm")  # a run-up: the drive is ahead
        parts.append(f"reports {self.reports}")
        return "  ".join(parts)

    def _window(self) -> tuple[float, float] | None:
        if self.last is None:
            return None
        try:
            t0 = int(self.diag[self.source_status]["stream_start_ns"])
        except (KeyError, ValueError):
            return None

        def s(t: object) -> float:
            return (t.sec * 1_000_000_000 + t.nanosec - t0) / 1e9

        return s(self.last.window_start), s(self.last.window_end)

    def headline(self) -> str:
        """The sources' health, one line (also what ``up`` prints every 2 s to a log)."""
        sim = self.diag.get(self.source_status, {})
        ana = self.diag.get(ANALYSER_STATUS, {})
        return (
            f"sim {_num(sim, 'real_time_factor', '.2f')}x real time, lag "
            f"{_num(sim, 'lag_s', '.2f')} s, {sim.get('blocks_published', '-')} blocks | "
            f"analyser {_num(ana, 'report_latency_ms', '.0f')} ms, gaps {ana.get('gaps', '-')}, "
            f"bad {ana.get('bad_blocks', '-')}"
        )

    def waiting(self) -> str:
        """What the view waits for, before the first report."""
        sim = self._simulated_s()
        if sim is None:
            return f"waiting for the {self.source} (its first diagnostics)"
        return (
            f"waiting for the first {self.window_s:g} s analysis window: "
            f"{min(sim, self.window_s):.1f} s of signal so far"
        )

    def verdicts(self, width: int = 10_000) -> Text:
        """The verdict per stage and direction, broken between verdicts (never inside one)
        to lines of ``width``."""
        if self.last is None or not self.last.verdicts:
            return Text("verdict: -")
        head = Text("verdict ")
        head.append(self.last.verdict or "-", VERDICT_STYLE.get(self.last.verdict, "bold"))
        head.append(":")
        phrases = [head]
        for v in self.last.verdicts:
            phrase = Text(f"{v.stage}{v.direction[0].upper()} ")
            phrase.append(v.verdict, VERDICT_STYLE.get(v.verdict, ""))
            phrase.append(f" {v.margin:+.2f}")
            phrases.append(phrase)
        return _packed(phrases, width)

    # -- layout ------------------------------------------------------------------------

    def rows(self) -> list[Row]:
        return [] if self.last is None else [Row.from_message(e) for e in self.last.entries]

    def table(self, rows: list[Row], width: int) -> Table:
        """The harmonic table for ``width`` columns: the wide columns where they fit, and
        each excited line's trend in what is left (at least :data:`MIN_TREND` characters)."""
        unit = r_unit(rows)
        wide = _table_width(rows, True, unit) + 3 + TREND_WIDTH <= width
        room = width - _table_width(rows, wide, unit) - 3  # a space, "T ", the sparkline
        trend = min(room, TREND_WIDTH) if room >= MIN_TREND else 0
        t = Table(box=None, padding=(0, 1, 0, 0), pad_edge=False, header_style="bold")
        for c in columns(rows, wide):
            t.add_column(Text(c.header), justify="right" if c.right else "left", no_wrap=True)
        if trend:
            t.add_column(Text("trend"), no_wrap=True)
        for row in rows:
            values: list[Text] = [Text(v) for v in cells(row, wide, unit)]
            cause = values[CAUSE_CELL]
            values[CAUSE_CELL] = Text()
            for i, code in enumerate(str(cause).split("/")):
                values[CAUSE_CELL].append(("/" if i else "") + code, CAUSE_STYLE.get(code, ""))
            values[OK_CELL].stylize("green" if row.agree else "bold red")
            if trend:
                values.append(Text(self._trend(row, trend)))
            t.add_row(*values)
        return t

    def _trend(self, row: Row, width: int) -> str:
        found = self.trends.get((row.stage, row.harmonic, row.member))
        if found is None:
            return ""
        return f"{found[0]} {sparkline(list(found[1]), width)}"

    def renderable(self, console: Console, width: int, height: int) -> Group:
        parts: list[object] = [
            Text(self.timeline(), overflow="fold"),
            Text(self.headline(), style="dim", overflow="fold"),
        ]
        if self.last is None:
            parts += [Text(""), Text(self.waiting(), style="bold yellow", overflow="fold")]
            return Group(*parts)
        if width < MIN_WIDTH:
            note = f"the table needs {MIN_WIDTH} columns (this terminal has {width}): widen it"
            verdicts = self.verdicts(width)
            return Group(*parts, verdicts, Text(note, style="bold yellow", overflow="fold"))
        verdicts = self.verdicts(width)
        legend = Text("\n".join(legend_lines(width, FULL_LEGEND)), style="dim")
        # What the table leaves: its header takes a line.
        fixed = sum(_lines(console, x, width) for x in (*parts, verdicts, legend)) + 1
        rows = self.rows()
        shown, hidden = fit(rows, max(height - fixed, 1))
        parts.append(self.table(shown, width))
        if hidden:
            bad = sum(not r.agree for r in hidden)
            what = f"{bad} disagreeing" if bad else "as predicted"
            parts.append(
                Text(
                    hidden_note(hidden, what, width),
                    style="bold red" if bad else "dim",
                    no_wrap=True,
                )
            )
        parts += [verdicts, legend]
        return Group(*parts)

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.renderable(console, options.max_width, options.height or console.size.height)


def _packed(phrases: list[Text], width: int, sep: str = "  ") -> Text:
    """``phrases`` joined by ``sep``, a line broken only between two of them, so that none
    is split across lines (one longer than ``width`` keeps a line of its own)."""
    out = Text()
    used = 0
    for i, phrase in enumerate(phrases):
        if i and used + len(sep) + len(phrase) > width:
            out.append("\n")
            used = 0
        elif i:
            out.append(sep)
            used += len(sep)
        out.append_text(phrase)
        used += len(phrase)
    return out


def _num(values: dict[str, str], key: str, fmt: str) -> str:
    """A diagnostics value as a number in ``fmt``, "-" where missing or not yet a number
    (the analyser's latency is NaN before its first report)."""
    try:
        value = float(values[key])
    except (KeyError, ValueError):
        return "-"
    return format(value, fmt) if math.isfinite(value) else "-"


def _table_width(rows: list[Row], wide: bool, unit: str) -> int:
    cols = columns(rows, wide)
    body = [cells(r, wide, unit) for r in rows]
    return sum(max([len(c.header)] + [len(b[i]) for b in body]) for i, c in enumerate(cols)) + (
        len(cols) - 1
    )


def _lines(console: Console, text: Text, width: int) -> int:
    """Lines ``text`` takes on ``console`` wrapped at ``width``."""
    return len(text.wrap(console, max(width, 1)))


class LiveView:
    """The node: collects reports and diagnostics into its :class:`LiveScreen`."""

    def __init__(
        self,
        context: rclpy.Context,
        config: str = "",
        duration_s: float = 0.0,
        window_s: float = 2.0,
        source: str = "rig_simulator",
    ) -> None:
        self.node = rclpy.create_node("live_view", context=context)
        self.screen = LiveScreen(config, duration_s, window_s, source)
        sub = self.node.create_subscription
        sub(TuningReport, TUNING_REPORT.name, self.screen.on_report, RELIABLE)
        sub(DiagnosticArray, DIAGNOSTICS.name, self.screen.on_diag, RELIABLE)

    @property
    def reports(self) -> int:
        return self.screen.reports

    @property
    def last(self) -> TuningReport | None:
        return self.screen.last

    @property
    def diag(self) -> dict[str, dict[str, str]]:
        return self.screen.diag

    @property
    def heard(self) -> dict[str, float]:
        return self.screen.heard

    def headline(self) -> str:
        return f"{self.screen.timeline()} | {self.screen.headline()}"

    def render(self) -> LiveScreen:
        return self.screen
