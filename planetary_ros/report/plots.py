"""Pictures of an analysed run, in the manner of the paper's Figs. 10-12 and 16-17.

- ``spectra.png``: per sun, the spectrum its lines were judged on (order-tracked when the
  analyser tracked: the same bins, the same levels as the table), translation from its
  housing accelerometer and rotation from the input encoder, and beside that the rotation
  of the sun from its own signal where the bag has the model's ``sun1_theta``. Amplitude is
  linear by default (dB on request) over the band that holds the signal's energy: to the
  highest judged line and to where 99 % of the power lies. Each judged line carries a short
  marker on its peak, coloured by its class and cause (report.mark_style), and a label
  with its name and frequency (``3f_m1-f_c1 1991 Hz``) in rows above the spectrum that
  never collide; the strongest lines the analysis did not judge are named too (order and
  nearby natural mode), so the dominant content is never hidden.
- ``harmonics.png``: per stage and direction, harmonics 1..L as bars of their measured level,
  coloured by measured cause, hatched where the law predicts suppression.
- ``time.png``: the first mesh periods of each judged accelerometer.
- ``compare.png`` (``compare``): both runs' spectra in panels of their own with their own
  markers, translation and rotation, and the level differences B - A per harmonic.

Every figure comes with the data it drew (:class:`Panel`: traces, markers, the label boxes
and marker positions in the PNG's pixels), so tests check what a picture shows.
"""

from __future__ import annotations

import base64
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.transforms import blended_transform_factory, offset_copy
from scipy.signal import resample_poly

from planetary_ros.dsp.judged_spectra import JudgedLine, MemberSpectrum
from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.dsp.unjudged import UnjudgedLine
from planetary_ros.report import visual_grammar
from planetary_ros.report.energy import judged_spectra, plotted_band_hz, unjudged_in
from planetary_ros.report.mark_style import (
    MARK_COLOUR,
    MARK_STYLE,
    SPECTRUM_COLOUR,
    UNJUDGED_COLOUR,
    UNJUDGED_LABEL,
)
from planetary_ros.report.output_files import write_pngs
from planetary_ros.runs.analyse import BagAnalysis
from planetary_ros.runs.compare import pair_entries
from planetary_ros.tuning_class import Direction

DPI = 100
FIG_WIDTH_IN = 12.0
PANEL_HEIGHT_IN = 3.3
LABEL_FONT_PT = visual_grammar.MIN_FONT_PT
#: Label rows above a spectrum at most (a label that fits none is left out).
MAX_LABEL_ROWS = 10
#: Gap kept between two labels of one row [px].
LABEL_GAP_PX = 6
#: Gap kept between a label and the panel's frame [px].
FRAME_GAP_PX = 3
#: The two runs' traces in ``compare.png`` (apart from the marks' colours).
COMPARE_COLOUR = {"A": "#4d4d4d", "B": "#8c564b"}


@dataclass
class Marker:
    """A marked line on a panel.

    Attributes:
        frequency_hz: where it sits [Hz].
        level: the height it is drawn at, in the panel's unit: the table's amplitude where
            the panel's channel judged the line (``from_table``), else the spectrum's peak.
        name: "3f_m1-f_c1"; label: what the figure prints ("3f_m1-f_c1 1991 Hz").
        mark: its mark class (report.mark_style), or "unjudged".
        stage, harmonic: the judged line's family and order (0 for an unjudged line).
        measured, predicted: classes ("TE", ...; "" where none).
        pixel: the marker's centre in the PNG's pixels (x right, y down), once drawn.
        anchor: the point (frequency, level) it marks, in the PNG's pixels; the triangle
            sits just above it.
        span_hz: a translational line suppressed in its channel: both its sidebands, |l f_m -
            f_c| and l f_m + f_c, which the marker (at l f_m, where the table puts the line)
            spans with a bar at the stronger one's level; neither stands out, so no one of
            them is the line.
    """

    frequency_hz: float
    level: float
    name: str
    label: str
    mark: str
    stage: int = 0
    harmonic: int = 0
    measured: str = ""
    predicted: str = ""
    from_table: bool = False
    pixel: tuple[float, float] | None = None
    anchor: tuple[float, float] | None = None
    span_hz: tuple[float, float] | None = None


@dataclass
class Panel:
    """What one axis shows: a trace, its markers, and where its labels landed."""

    title: str
    x: np.ndarray
    y: np.ndarray
    unit: str
    member: str = ""
    direction: str = ""
    channel: str = ""
    markers: list[Marker] = field(default_factory=list)
    #: Label boxes in the PNG's pixels (x0, y0, x1, y1; y down), once drawn.
    label_boxes: list[tuple[float, float, float, float]] = field(default_factory=list)
    #: The panel's x range as drawn [Hz or ms].
    xlim: tuple[float, float] = (0.0, 0.0)
    #: The y axis in the PNG: (low value, its pixel row, high value, its pixel row); values
    #: in dB re 1 unit when ``db``.
    y_axis_px: tuple[float, float, float, float] | None = None
    db: bool = False


@dataclass
class Figure:
    """One PNG and the panels it drew."""

    name: str
    png: bytes
    panels: list[Panel]
    #: The figure's size in pixels (width, height).
    size_px: tuple[int, int] = (0, 0)
    #: What it breaks of the visual grammar (report.visual_grammar.check; none: nothing).
    problems: list[str] = field(default_factory=list)

    def data_uri(self) -> str:
        return "data:image/png;base64," + base64.b64encode(self.png).decode()


# -- what the panels hold ---------------------------------------------------------------


def line_name(line: JudgedLine, rotational_hz: float, direction: Direction) -> str:
    """A judged line's name in the paper's terms: ``l f_m`` for rotation, the sideband
    ``l f_m +/- f_c`` the translation was read at, and ``l f_m±f_c`` for a translational
    line suppressed in its channel (both sidebands at the floor: :attr:`Marker.span_hz`)."""
    base = f"{line.harmonic}f_m{line.stage}"
    if direction is Direction.ROTATIONAL or abs(line.frequency_hz - rotational_hz) < 1e-6:
        return base
    if _both_sidebands(line, direction):
        return f"{base}±f_c{line.stage}"
    sign = "+" if line.frequency_hz > rotational_hz else "-"
    return f"{base}{sign}f_c{line.stage}"


def _both_sidebands(line: JudgedLine, direction: Direction) -> bool:
    """A translational line measured suppressed: the stronger of its two sidebands is the
    stronger of two floors, which differs from one accelerometer to the next, so the
    figure marks the pair, not one of them."""
    return direction is Direction.TRANSLATIONAL and line.measured.endswith("S")


def _judged_markers(spec: MemberSpectrum, analysis: BagAnalysis) -> list[Marker]:
    """A marker per judged line, at the table's amplitude where this spectrum's channel
    judged it, else (a rotational line judged from the torque sensor) on the spectrum."""
    rot_hz = {
        (e.stage, e.harmonic): e.rotational.line.frequency_hz
        for e in analysis.result.entries
        if e.member == spec.member
    }
    f = spec.frequency_hz
    out = []
    for line in spec.lines:
        name = line_name(line, rot_hz[(line.stage, line.harmonic)], spec.direction)
        own = line.channel == spec.channel and math.isfinite(line.amplitude)
        level = line.amplitude if own else _peak_near(f, spec.amplitude, line.frequency_hz)
        at_hz, span = line.frequency_hz, None
        if _both_sidebands(line, spec.direction):
            at_hz = rot_hz[(line.stage, line.harmonic)]
            f_c = abs(line.frequency_hz - at_hz)
            span = (abs(at_hz - f_c), at_hz + f_c)
        out.append(
            Marker(
                at_hz,
                float(level),
                name,
                f"{name} {at_hz:.0f} Hz",
                line.mark,
                line.stage,
                line.harmonic,
                line.measured,
                line.predicted,
                own,
                span_hz=span,
            )
        )
    return out


def _peak_near(f: np.ndarray, a: np.ndarray, frequency_hz: float) -> float:
    i = int(np.argmin(np.abs(f - frequency_hz)))
    return float(np.max(a[max(i - 1, 0) : i + 2]))


def _unjudged_markers(
    f: np.ndarray, a: np.ndarray, judged: list[float], analysis: BagAnalysis, top_hz: float
) -> list[Marker]:
    return [
        Marker(u.frequency_hz, u.amplitude, u.order, _unjudged_label(u), "unjudged")
        for u in unjudged_in(f, a, judged, analysis, top_hz)
    ]


def _unjudged_label(u: UnjudgedLine) -> str:
    mode = f" ({u.mode.split(' Hz')[0]} Hz mode)" if u.mode else ""
    return f"{u.order or '?'} {u.frequency_hz:.0f} Hz{mode}"


def _title(analysis: BagAnalysis, what: str, step_hz: float, window: str, tracked: bool) -> str:
    r = analysis.result
    t0 = analysis.window_start_s
    return (
        f"{what} | window {t0:.2f}-{t0 + analysis.window_s:.2f} s, resolution "
        f"{step_hz:.2f} Hz, {window}, peak amplitude, {r.measured_input_hz * 60:.1f} rpm"
        + (", order-tracked" if tracked else "")
    )


def spectrum_panels(analysis: BagAnalysis) -> list[Panel]:
    """Per judged member: translation, rotation from the input encoder, and rotation from
    the member's own angle where the bag has it; each with its markers."""
    wide = judged_spectra(analysis)
    top = plotted_band_hz(analysis, wide)
    # Members whose rotation is one shaft's (both suns turn with the input): one panel.
    sharing: dict[str, list[str]] = {}
    for spec in wide:
        if spec.direction is Direction.ROTATIONAL:
            sharing.setdefault(spec.channel, []).append(spec.member)
    panels = []
    shown: set[str] = set()
    for spec in wide:
        f, a = spec.frequency_hz, spec.amplitude.astype(np.float64)
        keep = f <= top
        t = spec.direction is Direction.TRANSLATIONAL
        markers = _judged_markers(spec, analysis)
        judged = [m.frequency_hz for m in markers]
        if t:
            what = f"{spec.member} translation: housing accelerometer {spec.channel}"
        else:
            who = sharing[spec.channel]
            what = f"{' and '.join(who)} rotation: input encoder (angular acceleration" + (
                ", their shared shaft)" if len(who) > 1 else ")"
            )
        unjudged = _unjudged_markers(f, a, judged, analysis, top)
        if spec.channel not in shown:
            shown.add(spec.channel)
            panels.append(
                Panel(
                    _title(analysis, what, spec.frequency_step_hz, spec.window, spec.order_tracked),
                    f[keep],
                    a[keep],
                    spec.unit,
                    spec.member,
                    str(spec.direction),
                    spec.channel,
                    markers + unjudged,
                    xlim=(0.0, top),
                )
            )
        own = analysis.result.spectra.get(f"{spec.member}_theta")
        if not t and own is not None:
            f2 = own.frequency_start_hz + own.frequency_step_hz * np.arange(own.amplitude.size)
            f2, a2 = f2[1:], np.asarray(own.amplitude[1:], dtype=np.float64)
            keep2 = f2 <= top
            marks = [
                replace(m, level=_peak_near(f2, a2, m.frequency_hz), from_table=False)
                for m in markers
            ]
            unjudged2 = _unjudged_markers(f2, a2, judged, analysis, top)
            what2 = (
                f"{spec.member} rotation: its own angle {spec.member}_theta (model; marked with "
                "the classes judged from the encoder)"
            )
            panels.append(
                Panel(
                    _title(analysis, what2, own.frequency_step_hz, own.window, spec.order_tracked),
                    f2[keep2],
                    a2[keep2],
                    "rad/s^2",
                    spec.member,
                    "rotational",
                    f"{spec.member}_theta",
                    marks + unjudged2,
                    xlim=(0.0, top),
                )
            )
    return panels


def time_panels(analysis: BagAnalysis, periods: int = 6) -> list[Panel]:
    """The first ``periods`` periods of the slowest mesh of each judged accelerometer."""
    entries = analysis.result.entries
    f_mesh = min(e.rotational.line.frequency_hz for e in entries if e.harmonic == 1)
    n = int(periods / f_mesh * analysis.sample_rate_hz)
    panels = []
    for channel in dict.fromkeys(e.translational.channel for e in entries):
        whole = analysis.signals[channel]
        x = whole[:n]
        t_ms = 1e3 * np.arange(x.size) / analysis.sample_rate_hz
        rms = float(np.sqrt(np.mean((whole - whole.mean()) ** 2)))
        title = (
            f"{channel}: first {periods} periods of the slowest mesh ({f_mesh:.1f} Hz) from "
            f"{analysis.window_start_s:.2f} s | window peak {np.max(np.abs(whole)):#.3g}, "
            f"RMS {rms:#.3g} m/s^2"
        )
        panels.append(Panel(title, t_ms, x, "m/s^2", channel=channel))
    return panels


# -- drawing ------------------------------------------------------------------------------


def _to_png_px(fig: matplotlib.figure.Figure, xy: tuple[float, float]) -> tuple[float, float]:
    """Display coordinates (origin bottom left) as PNG pixels (origin top left)."""
    return float(xy[0]), float(fig.bbox.height - xy[1])


def _label_rows(
    ax: plt.Axes, renderer: object, markers: list[Marker]
) -> tuple[list[int], list[tuple[float, float]], float]:
    """Rows for the markers' labels so that none overlaps another: greedily, each label in
    the first row (from the top) where it clears its neighbours by LABEL_GAP_PX.
    Returns each label's row (-1: none fits in MAX_LABEL_ROWS; the marker stays unlabelled),
    its (left, right) in display px and a row's height in px."""
    probe = ax.text(0, 0, "Hg", fontsize=LABEL_FONT_PT)
    height = probe.get_window_extent(renderer).height + 2
    probe.remove()
    x0, x1 = ax.get_window_extent(renderer).x0, ax.get_window_extent(renderer).x1
    ends: list[float] = []  # per row, the right end of its last label
    rows, spans = [0] * len(markers), [(0.0, 0.0)] * len(markers)
    order = sorted(range(len(markers)), key=lambda i: markers[i].frequency_hz)
    for i in order:
        m = markers[i]
        t = ax.text(0, 0, m.label, fontsize=LABEL_FONT_PT)
        w = t.get_window_extent(renderer).width
        t.remove()
        cx = ax.transData.transform((m.frequency_hz, 0))[0]
        left = min(max(cx - w / 2, x0 + FRAME_GAP_PX), x1 - FRAME_GAP_PX - w)
        row = next((r for r, end in enumerate(ends) if end + LABEL_GAP_PX <= left), None)
        if row is None:
            if len(ends) < MAX_LABEL_ROWS:
                ends.append(-math.inf)
                row = len(ends) - 1
            else:  # no row free: this marker goes unlabelled rather than over another
                rows[i] = -1
                continue
        ends[row] = left + w
        rows[i], spans[i] = row, (left, left + w)
    return rows, spans, height


@dataclass
class _Layout:
    """Where a spectrum's labels go and the y range its data need (before the y axis is
    set): label rows and spans in display px, a row's height, the axes' height, and the
    data's low and top (dB or linear) and the labels' share of the height."""

    rows: list[int]
    spans: list[tuple[float, float]]
    row_px: float
    ax_px: float
    low: float
    top: float
    zone: float


def _level(v: float, db: bool) -> float:
    return 20 * math.log10(max(v, 1e-300)) if db else v


def _lay_out(
    fig: matplotlib.figure.Figure, ax: plt.Axes, p: Panel, db: bool, colour: str
) -> _Layout:
    """The trace and its axes' decoration, and the layout its markers and labels need."""
    renderer = fig.canvas.get_renderer()
    y = 20 * np.log10(np.maximum(p.y, 1e-300)) if db else p.y
    ax.plot(p.x, y, lw=0.7, color=colour, zorder=1)
    if p.xlim[1] <= p.xlim[0]:
        p.xlim = (0.0, float(p.x[-1]) if p.x.size else 1.0)
    ax.set_xlim(*p.xlim)
    width_px = ax.get_window_extent(renderer).width
    ax.set_title(visual_grammar.wrap(fig, p.title, 8, width_px), fontsize=8, loc="left")
    ax.set_ylabel(f"dB re 1 {p.unit}" if db else p.unit, fontsize=8)
    ax.tick_params(labelsize=visual_grammar.MIN_FONT_PT)
    ax.grid(alpha=0.25)
    finite = y[np.isfinite(y)]
    low = float(np.percentile(finite, 1)) - 6 if db else 0.0
    top = max([float(finite.max())] + [_level(m.level, db) for m in p.markers])
    rows, spans, row_px = _label_rows(ax, renderer, p.markers)
    n_rows = (max(rows) + 1) if rows else 0
    ax_px = ax.get_window_extent(renderer).height
    zone = min((n_rows * row_px + 14) / ax_px, 0.75)  # labels' share of the axes' height
    return _Layout(rows, spans, row_px, ax_px, low, top, zone)


def _mark_up(
    fig: matplotlib.figure.Figure,
    ax: plt.Axes,
    p: Panel,
    db: bool,
    lay: _Layout,
    scale: tuple[float, float, float] | None = None,
) -> None:
    """The y axis (``scale`` = (low, top, label zone) where two runs share one), then the
    markers and their labels in the rows above the spectrum."""
    renderer = fig.canvas.get_renderer()
    low, top, zone = scale or (lay.low, lay.top, lay.zone)
    high = low + (top - low) / (1 - zone) * 1.02
    ax.set_ylim(low, high)
    p.db = db
    p.y_axis_px = (
        low,
        _to_png_px(fig, ax.transData.transform((p.xlim[0], low)))[1],
        high,
        _to_png_px(fig, ax.transData.transform((p.xlim[0], high)))[1],
    )
    to_axes = blended_transform_factory(ax.transData, ax.transAxes)
    above = offset_copy(ax.transData, fig=fig, y=5, units="points")
    for m, row, (left, right) in zip(p.markers, lay.rows, lay.spans, strict=True):
        judged = m.mark != "unjudged"
        colour = MARK_COLOUR[m.mark] if judged else UNJUDGED_COLOUR
        shape = "v" if judged else "x"
        y = _level(m.level, db)
        # A white rim keeps a triangle seen where it sits on a trace or another leader.
        edge = {"mec": "white", "mew": 0.6, "ms": 7} if judged else {"mew": 1.5, "ms": 6}
        drawn = ax.plot(
            [m.frequency_hz], [y], shape, color=colour, transform=above, zorder=4, **edge
        )
        if m.span_hz is not None:  # both sidebands, under the stronger one's level
            drawn += ax.plot(
                m.span_hz, [y, y], "|-", color=colour, lw=1.2, ms=5, zorder=4, transform=above
            )
        m.pixel = _to_png_px(fig, above.transform((m.frequency_hz, y)))
        m.anchor = _to_png_px(fig, ax.transData.transform((m.frequency_hz, y)))
        if row < 0:
            if judged:
                visual_grammar.as_cause(*drawn)
            continue
        y_frac = 1 - ((row + 1) * lay.row_px + FRAME_GAP_PX) / lay.ax_px
        cx = (left + right) / 2
        x_data = ax.transData.inverted().transform((cx, 0))[0]
        # On white: a leader that passes behind another row's label does not cross its text.
        text = ax.text(
            x_data,
            y_frac,
            m.label,
            transform=to_axes,
            fontsize=LABEL_FONT_PT,
            color=colour,
            ha="center",
            va="bottom",
            zorder=5,
            bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.3},
        )
        # A leader from the label down to its marker.
        leader = ax.annotate(
            "",
            xy=(m.frequency_hz, y),
            xycoords=above,
            xytext=(x_data, y_frac),
            textcoords=to_axes,
            arrowprops={
                "arrowstyle": "-",
                "color": colour,
                "lw": 0.4,
                "alpha": 0.6,
                "shrinkA": 0,
                "shrinkB": 4,
            },
        )
        if judged:
            visual_grammar.as_cause(*drawn, text, leader)
        box = text.get_window_extent(renderer)
        x0, y0 = _to_png_px(fig, (box.x0, box.y1))
        x1, y1 = _to_png_px(fig, (box.x1, box.y0))
        p.label_boxes.append((x0, y0, x1, y1))
    visual_grammar.dropped_note(ax, sum(r < 0 for r in lay.rows))


def _draw_spectrum(
    fig: matplotlib.figure.Figure, ax: plt.Axes, p: Panel, db: bool, colour: str = SPECTRUM_COLOUR
) -> None:
    """A spectrum with its markers and labels (the label rows above it)."""
    _mark_up(fig, ax, p, db, _lay_out(fig, ax, p, db, colour))


def _legend_handles(panels: list[Panel], traces: dict[str, str] | None = None) -> list[Line2D]:
    """The legend of spectra: the traces, the classes their markers wear, the
    both-sidebands bar and the unjudged cross where drawn."""
    markers = [m for p in panels for m in p.markers]
    marks = {m.mark for m in markers}
    traces = traces or {"spectrum": SPECTRUM_COLOUR}
    handles = [Line2D([], [], color=c, lw=1, label=name) for name, c in traces.items()]
    for mark, c, label in MARK_STYLE:
        if mark in marks:
            h = Line2D([], [], color=c, marker="v", lw=0, label=label)
            visual_grammar.as_cause(h)
            handles.append(h)
    if any(m.span_hz for m in markers):
        handles.append(
            Line2D(
                [],
                [],
                color="0.3",
                marker="|",
                lw=1.2,
                label="l f_m±f_c: suppressed in translation, both sidebands under the bar",
            )
        )
    if "unjudged" in marks:
        unknown = any(m.label.startswith("?") for m in markers if m.mark == "unjudged")
        label = UNJUDGED_LABEL + (" (?: no mesh or shaft order fits)" if unknown else "")
        handles.append(Line2D([], [], color=UNJUDGED_COLOUR, marker="x", lw=0, label=label))
    return handles


#: The head of a figure of spectra above its legend: the title [in].
TITLE_IN = 0.35


def _head_in(handles: list[Line2D]) -> float:
    """The room above the first panel: the title, the legend's rows and a gap [in]."""
    rows = visual_grammar.legend_rows(FIG_WIDTH_IN, handles)
    return TITLE_IN + rows * visual_grammar.LEGEND_ROW_IN + 0.3


def png_bytes(fig: matplotlib.figure.Figure, problems: list[str] | None = None) -> bytes:
    """The figure as PNG (closed after); what it breaks of the visual grammar is added to
    ``problems`` (report.visual_grammar)."""
    png, found = visual_grammar.save(fig, DPI)
    if problems is not None:
        problems.extend(found)
    return png


def _stack(
    n: int, head_in: float = 0.9, last_in: float | None = None
) -> tuple[matplotlib.figure.Figure, list[plt.Axes]]:
    """A figure of ``n`` panels under a head of ``head_in`` inches (title and legend), the
    last ``last_in`` high where given, laid out before anything is drawn, so label rows are
    measured on the final axes."""
    heights = [PANEL_HEIGHT_IN] * n
    if last_in is not None:
        heights[-1] = last_in
    height = head_in + sum(heights) + 0.5
    fig = plt.figure(figsize=(FIG_WIDTH_IN, height), dpi=DPI)
    top = 1 - head_in / height
    axes = fig.subplots(n, 1, squeeze=False, gridspec_kw={"height_ratios": heights})[:, 0]
    fig.subplots_adjust(left=0.07, right=0.985, top=top, bottom=0.5 / height, hspace=0.55)
    return fig, list(axes)


def spectra_figure(analysis: BagAnalysis, db: bool = False) -> Figure:
    panels = spectrum_panels(analysis)
    handles = _legend_handles(panels)
    fig, axes = _stack(len(panels), _head_in(handles))
    for ax, p in zip(axes, panels, strict=True):
        _draw_spectrum(fig, ax, p, db)
    axes[-1].set_xlabel("frequency [Hz]", fontsize=8)
    fig.suptitle(
        f"{analysis.config_name}: spectra the analyser judged, judged lines marked by class "
        "and cause",
        fontsize=10,
        y=1 - 0.12 / fig.get_figheight(),
    )
    visual_grammar.legend(fig, handles, top_in=TITLE_IN)
    size = (round(fig.bbox.width), round(fig.bbox.height))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return Figure("spectra.png", png, panels, size, problems)


def harmonics_figure(analysis: BagAnalysis) -> Figure:
    """Per stage and direction, harmonics 1..L as bars of each line's level over its local
    floor (SNR: one scale for accelerometers, encoders and torque sensors alike, and one
    scale for every panel), rising from the floor (0 dB) up, or down where the line is under
    it; one bar per member where the members have signals of their own (translation, left
    to right as the panel's title names them) and one where they share the shaft
    (rotation); colour = the measured line's cause, hatched = predicted suppressed, the
    measured class written over the bar, the detection threshold dashed."""
    entries = analysis.result.entries
    stages = sorted({e.stage for e in entries})
    head_in = 1.15
    fig, grid = plt.subplots(
        len(stages),
        2,
        figsize=(FIG_WIDTH_IN, 3.2 * len(stages) + head_in),
        dpi=DPI,
        squeeze=False,
        sharey=True,
    )
    panels: list[Panel] = []
    specs = judged_spectra(analysis)
    threshold = DEFAULT.thresholds.snr_db
    drawn: list[tuple[plt.Axes, dict[str, list[JudgedLine]], int, Direction]] = []
    for row, stage in enumerate(stages):
        for col, direction in enumerate((Direction.TRANSLATIONAL, Direction.ROTATIONAL)):
            series: dict[str, dict[int, JudgedLine]] = {}
            for spec in specs:
                if spec.direction is not direction:
                    continue
                key = spec.channel if direction is Direction.TRANSLATIONAL else "shaft"
                for line in spec.lines:
                    if line.stage == stage:
                        series.setdefault(key, {})[line.harmonic] = line
            ordered = {k: [v[h] for h in sorted(v)] for k, v in series.items()}
            drawn.append((grid[row, col], ordered, stage, direction))
    levels = [
        ln.snr_db
        for _, series, _, _ in drawn
        for ls in series.values()
        for ln in ls
        if math.isfinite(ln.snr_db)
    ]
    low = min(0.0, 10 * math.floor((min(levels, default=0.0) - 5) / 10))
    top = max([*levels, threshold]) + 8
    for ax, *_ in drawn:
        ax.set_ylim(low, top)  # one scale for every panel, set before the bars are measured
    fig.subplots_adjust(
        left=0.06,
        right=0.99,
        bottom=0.07,
        hspace=0.45,
        wspace=0.06,
        top=1 - head_in / fig.get_figheight(),
    )
    for ax, series, stage, direction in drawn:
        _bars(fig, ax, series, stage, direction, threshold, panels)
    fig.suptitle(
        f"{analysis.config_name}: mesh harmonics per stage and direction, level over the local "
        "floor; colour: measured cause, hatched: predicted suppressed",
        fontsize=10,
        y=1 - 0.1 / fig.get_figheight(),
    )
    handles: list = [visual_grammar.cause_patch(m, label) for m, _, label in MARK_STYLE]
    handles.append(
        Patch(facecolor="white", edgecolor="black", hatch="///", label="predicted suppressed")
    )
    handles.append(
        Line2D(
            [],
            [],
            color="black",
            ls="--",
            lw=0.8,
            label=f"SNR {threshold:g} dB: excited needs this and a level within "
            f"{DEFAULT.thresholds.excited_within_db:g} dB of the channel's strongest line",
        )
    )
    visual_grammar.legend(fig, handles, top_in=0.35)
    size = (round(fig.bbox.width), round(fig.bbox.height))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return Figure("harmonics.png", png, panels, size, problems)


def _bars(
    fig: matplotlib.figure.Figure,
    ax: plt.Axes,
    series: dict[str, list[JudgedLine]],
    stage: int,
    direction: Direction,
    threshold_db: float,
    panels: list[Panel],
) -> None:
    """One panel's bars, from the floor (0 dB), with the measured class over each bar where
    it fits the bar's width (the rest counted in the panel's corner)."""
    renderer = fig.canvas.get_renderer()
    width = 0.8 / max(len(series), 1)
    low = ax.get_ylim()[0]
    harmonics = sorted({ln.harmonic for ls in series.values() for ln in ls})
    ax.set_xlim(min(harmonics, default=1) - 0.6, max(harmonics, default=1) + 0.6)
    bar_px = abs(ax.transData.transform((width * 0.9, 0))[0] - ax.transData.transform((0, 0))[0])
    dropped = 0
    for k, ls in enumerate(series.values()):
        x = np.array([ln.harmonic for ln in ls]) + (k - (len(series) - 1) / 2) * width
        levels = np.array([ln.snr_db if math.isfinite(ln.snr_db) else low for ln in ls])
        for xi, lv, ln in zip(x, levels, ls, strict=True):
            (bar,) = ax.bar(
                xi,
                lv,
                width * 0.9,
                bottom=0.0,
                color=MARK_COLOUR[ln.mark],
                hatch="///" if ln.predicted.endswith("S") else "",
                edgecolor="black",
                lw=0.4,
            )
            visual_grammar.as_cause(bar)
            text = ax.text(
                xi,
                max(lv, 0.0) + 1,
                ln.measured,
                ha="center",
                va="bottom",
                fontsize=visual_grammar.MIN_FONT_PT,
            )
            if text.get_window_extent(renderer).width > bar_px + 2:
                text.remove()
                dropped += 1
        channels = ", ".join(dict.fromkeys(ln.channel for ln in ls))
        panels.append(
            Panel(
                f"stage {stage} {direction}: {channels}",
                np.array([ln.harmonic for ln in ls], dtype=float),
                levels,
                "dB",
                direction=str(direction),
                channel=channels,
                markers=[_bar_marker(ln) for ln in ls],
            )
        )
    visual_grammar.dropped_note(ax, dropped, "class labels")
    ax.axhline(threshold_db, color="black", ls="--", lw=0.8)
    ax.axhline(0.0, color="black", lw=0.6)
    names = [", ".join(dict.fromkeys(ln.channel for ln in ls)) for ls in series.values()]
    order = " | ".join(names) if len(names) > 1 else names[0] if names else "no line"
    where = "bars left to right: " if len(names) > 1 else ""
    ax.set_title(f"stage {stage}, {direction} ({where}{order})", fontsize=9)
    ax.set_xlabel(f"harmonic l of f_m{stage}", fontsize=visual_grammar.MIN_FONT_PT)
    if ax.get_subplotspec().is_first_col():
        ax.set_ylabel("SNR [dB over the local floor]", fontsize=visual_grammar.MIN_FONT_PT)
    ax.set_xticks(harmonics)
    ax.tick_params(labelsize=visual_grammar.MIN_FONT_PT)
    ax.grid(axis="y", alpha=0.25)


def _bar_marker(ln: JudgedLine) -> Marker:
    name = f"{ln.harmonic}f_m{ln.stage}"
    return Marker(
        ln.frequency_hz,
        ln.snr_db,
        name,
        name,
        ln.mark,
        ln.stage,
        ln.harmonic,
        ln.measured,
        ln.predicted,
        True,
    )


#: Points drawn per sample in ``time.png``: the band-limited curve between the samples.
TIME_UPSAMPLING = 8


def _band_limited(whole: np.ndarray, n: int, factor: int) -> np.ndarray:
    """The first ``n`` samples of ``whole`` as the band-limited signal they sample, at
    ``factor`` points a sample (a polyphase filter over a margin of the samples after
    them): content near Nyquist, drawn sample to sample, is a jagged line whose peaks are
    not the signal's."""
    margin = min(whole.size - n, 64)
    dense = resample_poly(whole[: n + margin], factor, 1)
    return dense[: (n - 1) * factor + 1]


def time_figure(analysis: BagAnalysis) -> Figure:
    panels = time_panels(analysis)
    fig, axes = _stack(len(panels), head_in=0.6)
    font = visual_grammar.MIN_FONT_PT
    for ax, p in zip(axes, panels, strict=True):
        dense = _band_limited(analysis.signals[p.channel], p.x.size, TIME_UPSAMPLING)
        t = np.linspace(p.x[0], p.x[-1], dense.size)
        ax.plot(t, dense, lw=0.7, color="0.2", zorder=2)
        ax.plot(p.x, p.y, ".", ms=2.5, color=visual_grammar.TRACE_COLOURS["A"], zorder=3)
        p.xlim = (float(p.x[0]), float(p.x[-1]))
        ax.set_xlim(*p.xlim)
        ax.set_title(p.title, fontsize=font + 1, loc="left")
        ax.set_ylabel(p.unit, fontsize=font)
        ax.tick_params(labelsize=font)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [ms]", fontsize=font)
    fig.suptitle(
        f"{analysis.config_name}: accelerometers in time (dots: the samples; line: the "
        "band-limited signal they sample)",
        fontsize=10,
    )
    size = (round(fig.bbox.width), round(fig.bbox.height))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return Figure("time.png", png, panels, size, problems)


def figures(analysis: BagAnalysis, db: bool = False) -> list[Figure]:
    """The run's figures: spectra, harmonic bars, time views."""
    return [spectra_figure(analysis, db), harmonics_figure(analysis), time_figure(analysis)]


#: B - A per line in compare.png: translation and rotation (apart from the cause colours).
DIFFERENCE_COLOUR = {"dT dB": "#17becf", "dR dB": "#bcbd22"}
#: One line's row of the differences panel [in].
DIFFERENCE_ROW_IN = 0.2


def compare_figure(
    a: BagAnalysis, b: BagAnalysis, label_a: str, label_b: str, db: bool = False
) -> Figure:
    """Both runs' spectra, each in a panel of its own with its markers, per member and
    direction both judged (paired by member and direction, never by position: a run
    without encoders has no rotation), on one scale a pair, and the level differences
    B - A per line, a floor against a floor greyed and hatched."""
    pa = {(p.member, p.direction, p.channel): p for p in spectrum_panels(a)}
    pb = {(p.member, p.direction, p.channel): p for p in spectrum_panels(b)}
    keys = [k for k in pa if k in pb]
    diff = _differences(a, b)
    traces = {f"A: {label_a}": COMPARE_COLOUR["A"], f"B: {label_b}": COMPARE_COLOUR["B"]}
    handles = _legend_handles([pa[k] for k in keys] + [pb[k] for k in keys], traces)
    handles += [
        Patch(color=DIFFERENCE_COLOUR["dT dB"], label="dT dB: translation, B - A"),
        Patch(color=DIFFERENCE_COLOUR["dR dB"], label="dR dB: rotation, B - A"),
        Patch(
            facecolor=visual_grammar.FLOOR_COLOUR,
            edgecolor="0.55",
            hatch="////",
            label="suppressed in both runs: a floor against a floor, says little",
        ),
    ]
    last_in = max(PANEL_HEIGHT_IN, DIFFERENCE_ROW_IN * len(diff) + 0.9)
    fig, axes = _stack(2 * len(keys) + 1, _head_in(handles), last_in)
    panels = []
    for i, key in enumerate(keys):
        pair = (
            (axes[2 * i], pa[key], f"A: {label_a}", COMPARE_COLOUR["A"]),
            (axes[2 * i + 1], pb[key], f"B: {label_b}", COMPARE_COLOUR["B"]),
        )
        layouts = []
        for ax, p, tag, colour in pair:
            p.title = f"{tag} | {p.title}"
            layouts.append(_lay_out(fig, ax, p, db, colour))
        # Both on one scale: the lower floor, the higher peak, the deeper label zone.
        scale = (
            min(lay.low for lay in layouts),
            max(lay.top for lay in layouts),
            max(lay.zone for lay in layouts),
        )
        for (ax, p, _, _), lay in zip(pair, layouts, strict=True):
            _mark_up(fig, ax, p, db, lay, scale)
            panels.append(p)
        axes[2 * i + 1].sharex(axes[2 * i])
    _draw_differences(axes[-1], diff)
    panels.append(
        Panel("differences", np.arange(len(diff), dtype=float), np.zeros(len(diff)), "dB")
    )
    fig.suptitle(
        visual_grammar.wrap(fig, f"compare  A: {label_a}   B: {label_b}", 10),
        fontsize=10,
        y=1 - 0.12 / fig.get_figheight(),
    )
    visual_grammar.legend(fig, handles, top_in=TITLE_IN)
    size = (round(fig.bbox.width), round(fig.bbox.height))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return Figure("compare.png", png, panels, size, problems)


def _draw_differences(
    ax: plt.Axes, diff: list[tuple[str, float | None, float | None, bool, bool]]
) -> None:
    """B - A per line as horizontal bars, a row per line (its name readable at 8 pt), the
    floor-against-floor ones greyed and hatched."""
    font = visual_grammar.MIN_FONT_PT
    y = np.arange(len(diff))[::-1].astype(float)
    for k, name in enumerate(("dT dB", "dR dB")):
        for row, d in zip(y, diff, strict=True):
            value = d[1 + k]
            if value is None:
                continue
            floor = d[3 + k]
            ax.barh(
                row + (0.5 - k) * 0.4,
                value,
                0.38,
                color=visual_grammar.FLOOR_COLOUR if floor else DIFFERENCE_COLOUR[name],
                edgecolor="0.55" if floor else "none",
                hatch="////" if floor else None,
                lw=0.5,
            )
    ax.axvline(0, color="black", lw=0.6)
    ax.set_yticks(y, [d[0] for d in diff], fontsize=font)
    ax.set_ylim(-0.7, len(diff) - 0.3)
    ax.tick_params(axis="x", labelsize=font)
    ax.set_xlabel("B - A [dB]", fontsize=font)
    ax.set_title(
        "level difference per line, B minus A at each run's own line frequency (dT: "
        "translation, dR: rotation, same channel only); > 0: louder in B; grey, hatched: "
        "suppressed in both runs",
        fontsize=font,
        loc="left",
    )
    ax.grid(axis="x", alpha=0.25)


def _differences(
    a: BagAnalysis, b: BagAnalysis
) -> list[tuple[str, float | None, float | None, bool, bool]]:
    """(``member lf_ms``, dT dB, dR dB, T floor against floor, R floor against floor) per
    line both runs judged: B minus A (runs.compare, as the table and JSON have them)."""
    out = []
    for pair in pair_entries(a, b):
        d = pair.to_dict()
        out.append(
            (
                f"{d['member']} {d['harmonic']}f_m{d['stage']}",
                d["translational_db_difference"],
                d["rotational_db_difference"],
                d["translational_floor_against_floor"],
                d["rotational_floor_against_floor"],
            )
        )
    return out


def write_figures(figs: list[Figure], directory: str | Path, force: bool = False) -> list[Path]:
    """Each figure as a PNG in ``directory`` (made if missing), none written if one would
    replace a file and not ``force``.

    Raises:
        ReportError: an existing file (without ``force``), or one that cannot be written.
    """
    return write_pngs([(f.name, f.png) for f in figs], directory, "plots", force)
