"""Pictures of a run through changing speed (a run-up, a coast-down, speed steps):

- ``campbell.png``: the mesh-harmonic order lines against speed (l f_m for rotation, its
  carrier sidebands l f_m +/- f_c for translation), the natural frequencies as horizontal
  lines labelled with their mode type, the crossings inside the run's speeds circled (filled
  where the law excites the harmonic in the mode's direction: a resonance), and at every
  window a dot on each judged line coloured by its measured cause (report.mark_style), its
  size by its level over the floor: the tuning class along each line.
- ``levels.png``: each judged line's level against speed, per stage and direction, dots
  coloured by cause, with the crossings' speeds dotted.
- ``waterfall.png``: the judged spectra (order-tracked, per window) against speed, in dB.

Each figure comes with the data it drew (:class:`RunUpFigure`), so tests check it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.transforms import blended_transform_factory

from planetary_ros.dsp.judged_spectra import mark_of
from planetary_ros.dsp.unjudged import NaturalFrequency
from planetary_ros.report import visual_grammar
from planetary_ros.report.mark_style import MARK_COLOUR, MARK_STYLE
from planetary_ros.report.output_files import write_pngs
from planetary_ros.report.plots import DPI, FIG_WIDTH_IN, png_bytes
from planetary_ros.runs.campbell import CampbellData, Crossing

#: Frequency bins of the waterfall's common grid.
WATERFALL_BINS = 1500
#: A window whose median level stands this far over the run's median [dB] is flagged
#: (a start transient, a speed the drive could not hold).
RAISED_FLOOR_DB = 6.0
#: Short names of the modes' types in the Campbell diagram's labels.
MODE_SHORT = {"rotational": "R", "translational": "T", "planet": "P"}
FONT = visual_grammar.MIN_FONT_PT


@dataclass
class RunUpFigure:
    """A PNG and what it drew: the crossings marked and the points per line."""

    name: str
    png: bytes
    crossings: list[Crossing] = field(default_factory=list)
    #: Per line name ("3f_m1-f_c1", "2f_m2"): (speed rpm, frequency Hz, mark) per window.
    points: dict[str, list[tuple[float, float, str]]] = field(default_factory=dict)
    #: The waterfall's images per channel: (frequency grid Hz, speeds rpm, dB per row).
    images: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)
    #: What it breaks of the visual grammar (report.visual_grammar.check).
    problems: list[str] = field(default_factory=list)
    #: The labels drawn (mode groups, order lines, crossings, flags), for the tests.
    labels: list[str] = field(default_factory=list)


def _mode_label(group: list[NaturalFrequency]) -> str:
    """ "1610, 1614 Hz T s2, P s1": the frequencies of modes too close for a label each, and
    their types and stages, short."""
    kinds = []
    for m in group:
        stage = m.kind.split("stage ")[-1] if "stage" in m.kind else ""
        kinds.append(MODE_SHORT.get(m.type, m.type) + (f" s{stage}" if stage else ""))
    freqs = ", ".join(f"{m.frequency_hz:.0f}" for m in group)
    return f"{freqs} Hz {', '.join(dict.fromkeys(kinds))}"


def _head(fig_height_in: float, handles: list, title_in: float = 0.35) -> float:
    rows = visual_grammar.legend_rows(FIG_WIDTH_IN, handles)
    return (title_in + rows * visual_grammar.LEGEND_ROW_IN + 0.25) / fig_height_in


def _cause_handles(marks: set[str], marker: str = "o") -> list[Line2D]:
    out = []
    for mark, colour, label in MARK_STYLE:
        if mark in marks:
            h = Line2D([], [], color=colour, marker=marker, lw=0, label=label)
            visual_grammar.as_cause(h)
            out.append(h)
    return out


def _edge_labels(
    fig: matplotlib.figure.Figure,
    ax: plt.Axes,
    items: list[tuple[float, float, str, str]],
    x_edge: float,
    y_edge: float,
) -> tuple[list[str], int]:
    """Labels of lines through the origin (slope Hz/rpm) where they leave the axes: along the
    top edge for those that leave it there, down the right edge for the rest, placed apart
    (:func:`visual_grammar.place_apart`). ``items``: (slope, unused, text, colour).
    Returns the labels drawn and how many found no room."""
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    probe = ax.text(0, 0, "Hg", fontsize=FONT)
    h = probe.get_window_extent(renderer).height + 2
    top, right = [], []
    for slope, _, text, colour in items:
        x_top = y_edge / slope
        (right if x_top > x_edge else top).append((slope, text, colour))
    drawn, dropped = [], 0
    widths = []
    for _, text, _ in top:
        probe.set_text(text)
        widths.append(probe.get_window_extent(renderer).width + 4)
    probe.remove()
    # Along the top: x positions apart by the widest label.
    want = [ax.transData.transform((y_edge / sl, y_edge))[0] for sl, _, _ in top]
    at = visual_grammar.place_apart(want, max(widths, default=0.0), box.x0, box.x1)
    for (_, text, colour), x in zip(top, at, strict=True):
        if x is None:
            dropped += 1
            continue
        xd = ax.transData.inverted().transform((x, box.y1))[0]
        ax.text(
            xd,
            1.005,
            text,
            transform=blended_transform_factory(ax.transData, ax.transAxes),
            fontsize=FONT,
            color=colour,
            ha="center",
            va="bottom",
        )
        drawn.append(text)
    want = [ax.transData.transform((x_edge, sl * x_edge))[1] for sl, _, _ in right]
    at = visual_grammar.place_apart(want, h, box.y0, box.y1)
    for (_, text, colour), y in zip(right, at, strict=True):
        if y is None:
            dropped += 1
            continue
        yd = ax.transData.inverted().transform((box.x1, y))[1]
        ax.text(
            0.995,
            yd,
            text,
            transform=blended_transform_factory(ax.transAxes, ax.transData),
            fontsize=FONT,
            color=colour,
            ha="right",
            va="center",
            bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.2},
        )
        drawn.append(text)
    return drawn, dropped


def campbell_figure(data: CampbellData) -> RunUpFigure:
    """The order lines, the natural frequencies (each labelled: modes closer than a label
    share one), the crossings and each window's judged lines by cause."""
    lo, hi = data.speed_range_rpm
    span = max(hi - lo, 1.0)
    x0, x1 = max(0.0, lo - 0.1 * span), hi + 0.1 * span
    top_hz = data.frequency_limit_hz
    height_in = 9.0
    marks = {
        mark_of(c)
        for w in data.records
        for r in w.lines
        for c in (r.translational_cause, r.rotational_cause)
    }
    handles = [
        h
        for stage in (1, 2)
        for h in (
            Line2D(
                [],
                [],
                color=visual_grammar.stage_shade(stage, 0.0),
                lw=1.3,
                label=f"stage {stage} l f_m (rotation)",
            ),
            Line2D(
                [],
                [],
                color=visual_grammar.stage_shade(stage, 0.55),
                lw=0.9,
                ls=(0, (1, 1.5)),
                label=f"stage {stage} l f_m ± f_c (translation)",
            ),
        )
    ] + [
        Line2D(
            [],
            [],
            color="0.75",
            lw=0.8,
            label="natural frequency (R rotational, T translational, P planet mode; s1, s2: stage)",
        ),
        *_cause_handles(marks),
        Line2D(
            [],
            [],
            color="black",
            marker="o",
            lw=0,
            alpha=0.6,
            ms=9,
            label="crossing, excited in the mode's direction",
        ),
        Line2D(
            [],
            [],
            color="black",
            marker="o",
            lw=0,
            mfc="none",
            ms=9,
            label="crossing, kept from the mode by the tuning",
        ),
    ]
    fig = plt.figure(figsize=(FIG_WIDTH_IN, height_in), dpi=DPI)
    ax = fig.add_axes((0.07, 0.06, 0.70, 1 - 0.06 - _head(height_in, handles) - 0.03))
    ax.set_xlim(x0, x1)
    ax.set_ylim(0, top_hz)
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    label_px = FONT * DPI / 72 * 1.35
    labels: list[str] = []
    # Natural frequencies: each labelled in the right margin, a leader to its line.
    for m in data.modes:
        ax.axhline(m.frequency_hz, color="0.75", lw=0.6, zorder=1)
    want = [ax.transData.transform((x1, m.frequency_hz))[1] for m in data.modes]
    at = visual_grammar.place_apart(want, label_px, box.y0, box.y1)
    dx = 0.04 * (x1 - x0)
    for m, y in zip(data.modes, at, strict=True):
        if y is None:
            continue
        text = _mode_label([m])
        yd = ax.transData.inverted().transform((box.x1, y))[1]
        ax.annotate(
            text,
            xy=(x1, m.frequency_hz),
            xytext=(x1 + dx, yd),
            annotation_clip=False,
            fontsize=FONT,
            va="center",
            ha="left",
            color="0.3",
            arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.5, "shrinkA": 0, "shrinkB": 0},
        )
        labels.append(text)
    left_out = sum(y is None for y in at)
    xs = np.array([x0, x1])
    for ln in data.lines:
        rot = ln.sideband == 0
        ax.plot(
            xs,
            ln.hz_per_rpm * xs,
            zorder=2,
            color=visual_grammar.stage_shade(ln.stage, 0.0 if rot else 0.55),
            lw=1.3 if rot else 0.9,
            ls="-" if rot else (0, (1, 1.5)),
        )
    drawn, dropped = _edge_labels(
        fig,
        ax,
        [
            (ln.hz_per_rpm, 0.0, ln.name, visual_grammar.stage_shade(ln.stage, 0.0))
            for ln in data.lines
            if ln.sideband == 0
        ],
        x1,
        top_hz,
    )
    labels += drawn
    points: dict[str, list[tuple[float, float, str]]] = {}
    for w in data.records:
        first = w.lines[0].member if w.lines else ""
        for r in w.lines:
            name = f"{r.harmonic}f_m{r.stage}"
            side = r.translational_frequency_hz - r.frequency_hz
            t_name = name + (f"+f_c{r.stage}" if side > 0 else f"-f_c{r.stage}" if side < 0 else "")
            dots = [
                (
                    f"{t_name} {r.member}",
                    r.translational_frequency_hz,
                    r.translational_cause,
                    r.translational_snr_db,
                )
            ]
            if r.member == first:  # the suns share the input shaft's rotation: once
                dots.append((name, r.frequency_hz, r.rotational_cause, r.rotational_snr_db))
            for key, f, cause, snr in dots:
                points.setdefault(key, []).append((w.input_speed_rpm, f, mark_of(cause)))
                size = 4 + 0.6 * max(0.0, snr if math.isfinite(snr) else 0.0)
                dot = ax.scatter(
                    [w.input_speed_rpm],
                    [f],
                    s=size,
                    color=MARK_COLOUR[mark_of(cause)],
                    zorder=3,
                    edgecolors="none",
                )
                visual_grammar.as_cause(dot)
    for c in data.crossings:
        ax.scatter(
            [c.speed_rpm],
            [c.frequency_hz],
            s=90,
            lw=1.0,
            zorder=4,
            alpha=0.6,
            facecolors="black" if c.resonant else "none",
            edgecolors="black",
        )
    ax.axvspan(lo, hi, color="0.95", zorder=0)
    ax.set_xlabel("input speed [rpm]", fontsize=FONT + 1)
    ax.set_ylabel("frequency [Hz]", fontsize=FONT + 1)
    ax.tick_params(labelsize=FONT)
    ax.grid(alpha=0.2)
    visual_grammar.dropped_note(ax, dropped + left_out, "order or mode labels", corner="left")
    fig.suptitle(
        visual_grammar.wrap(
            fig,
            f"{data.config_name}: Campbell diagram, {lo:.0f}-{hi:.0f} rpm (shaded): mesh orders, "
            "natural frequencies, the judged lines of each window by cause (size: SNR)",
            10,
        ),
        fontsize=10,
        y=1 - 0.1 / height_in,
    )
    visual_grammar.legend(fig, handles, top_in=0.35)
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return RunUpFigure(
        "campbell.png", png, list(data.crossings), points, problems=problems, labels=labels
    )


def _level_series(
    data: CampbellData, stage: int, direction: str
) -> dict[tuple[int, str], list[tuple[float, float, str]]]:
    """(harmonic, member) -> (speed rpm, SNR dB, mark) per window, of one stage and
    direction (rotation once: the suns share the input shaft)."""
    series: dict[tuple[int, str], list[tuple[float, float, str]]] = {}
    for w in data.records:
        for r in w.lines:
            if r.stage != stage or (direction == "rotational" and r.member != w.lines[0].member):
                continue
            t = direction == "translational"
            snr = r.translational_snr_db if t else r.rotational_snr_db
            cause = r.translational_cause if t else r.rotational_cause
            series.setdefault((r.harmonic, r.member), []).append(
                (w.input_speed_rpm, snr, mark_of(cause))
            )
    return series


def levels_figure(data: CampbellData) -> RunUpFigure:
    """Each judged line's level over its floor against speed, per stage and direction: the
    lines excited in some window in the stage's shades, labelled at their ends, those
    never excited nor missing pale; dots by cause; the resonant crossings of the drawn lines
    ringed on them and named where there is room."""
    stages = sorted({r.stage for w in data.records for r in w.lines})
    marks = {
        mark_of(c)
        for w in data.records
        for r in w.lines
        for c in (r.translational_cause, r.rotational_cause)
    }
    handles = [
        *_cause_handles(marks),
        Line2D(
            [],
            [],
            color=visual_grammar.FLOOR_COLOUR,
            lw=1.0,
            label="never measured excited nor missing: suppressed or indeterminate throughout",
        ),
        Line2D(
            [],
            [],
            color="black",
            marker="o",
            mfc="none",
            lw=0,
            ms=7,
            label="resonant crossing on a labelled line (line × mode)",
        ),
    ]
    height_in = 4.2 * len(stages) + 0.4
    fig, grid = plt.subplots(
        len(stages), 2, figsize=(FIG_WIDTH_IN, height_in), dpi=DPI, squeeze=False
    )
    fig.subplots_adjust(
        left=0.06,
        right=0.91,
        bottom=0.45 / height_in,
        top=1 - _head(height_in, handles) - 0.04,
        wspace=0.3,
        hspace=0.45,
    )
    points: dict[str, list[tuple[float, float, str]]] = {}
    labels: list[str] = []
    for row, stage in enumerate(stages):
        for col, direction in enumerate(("translational", "rotational")):
            ax = grid[row, col]
            series = _level_series(data, stage, direction)
            excited = [
                k
                for k, pts in sorted(series.items())
                if any(p[2] in ("tuning", "error", "missing") for p in pts)
            ]
            ends = []
            for (harmonic, member), pts in sorted(series.items()):
                x = [p[0] for p in pts]
                y = [p[1] for p in pts]
                tag = "" if direction == "rotational" else f" {member}"
                points[f"stage {stage} {direction} l={harmonic}{tag}"] = pts
                lit = (harmonic, member) in excited
                t = 0.6 * excited.index((harmonic, member)) / max(len(excited) - 1, 1) if lit else 0
                colour = (
                    visual_grammar.stage_shade(stage, t) if lit else visual_grammar.FLOOR_COLOUR
                )
                ax.plot(x, y, lw=1.0 if lit else 0.6, color=colour, zorder=2 if lit else 1)
                dots = ax.scatter(
                    x,
                    y,
                    s=12 if lit else 5,
                    c=[MARK_COLOUR[p[2]] for p in pts],
                    zorder=3,
                    edgecolors="none",
                )
                visual_grammar.as_cause(dots)
                if lit:
                    ends.append((y[-1], f"{harmonic}f_m{stage}{tag}", colour))
            ax.set_xlabel("input speed [rpm]", fontsize=FONT)
            ax.set_ylabel("SNR [dB over the local floor]", fontsize=FONT)
            ax.tick_params(labelsize=FONT)
            ax.grid(alpha=0.25)
            ax.set_title(
                f"stage {stage}, {direction}: level of each harmonic against speed",
                fontsize=FONT + 1,
                loc="left",
            )
            if not series:
                visual_grammar.empty(ax, f"no stage {stage} line judged in {direction}")
                continue
            ax.margins(x=0.02)
            names, dropped = visual_grammar.end_labels(ax, ends, FONT)
            labels += names
            drawn_lines = {(h, stage) for h, _ in excited}
            crossing = [
                c
                for c in data.crossings
                if c.resonant
                and c.line.stage == stage
                and c.line.direction == direction
                and (c.line.harmonic, stage) in drawn_lines
            ]
            # A ring where each resonant crossing falls on its line, named beside it where
            # there is room.
            taken = visual_grammar.Room(fig)
            for c in sorted(crossing, key=lambda c: c.speed_rpm):
                at_db = [
                    float(np.interp(c.speed_rpm, [p[0] for p in pts], [p[1] for p in pts]))
                    for (h, _), pts in series.items()
                    if h == c.line.harmonic and (h, _) in excited
                ]
                ax.scatter(
                    [c.speed_rpm] * len(at_db),
                    at_db,
                    s=40,
                    facecolors="none",
                    edgecolors="black",
                    lw=0.9,
                    zorder=4,
                )
                text = f"{c.line.name} × {c.mode.frequency_hz:.0f} Hz"
                if taken.put(ax, c.speed_rpm, max(at_db), text, fontsize=FONT, color="0.15"):
                    labels.append(text)
                else:
                    dropped += 1
            taken.note(ax, dropped)
    fig.suptitle(
        f"{data.config_name}: judged lines through the run ({len(data.records)} windows), "
        "coloured by cause",
        fontsize=10,
        y=1 - 0.1 / height_in,
    )
    visual_grammar.legend(fig, handles, top_in=0.35)
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return RunUpFigure(
        "levels.png", png, list(data.crossings), points, problems=problems, labels=labels
    )


def waterfall_figure(data: CampbellData) -> RunUpFigure | None:
    """The judged spectra against speed over their whole band (needs the records'
    spectra), the order lines measured excited in some window drawn and named (translation
    at its sideband, rotation at l f_m), and a window whose floor stands over the run's
    flagged."""
    channels = [
        c for c in ("sun1_acc_x", "input_encoder") if data.records and c in data.records[0].spectra
    ]
    if not channels:
        return None
    height_in = 6.6
    fig, axes = plt.subplots(
        1, len(channels), figsize=(FIG_WIDTH_IN, height_in), dpi=DPI, squeeze=False
    )
    fig.subplots_adjust(left=0.07, right=0.97, bottom=0.1, top=1 - 1.05 / height_in, wspace=0.3)
    images: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    labels: list[str] = []
    # The lines measured excited in some window (translation at the side it was read).
    excited: set[tuple[int, int, int]] = set()
    for w in data.records:
        for r in w.lines:
            if r.translational_cause in ("tuning", "error"):
                side = 1 if r.translational_frequency_hz > r.frequency_hz else -1
                excited.add((r.stage, r.harmonic, side))
            if r.rotational_cause in ("tuning", "error"):
                excited.add((r.stage, r.harmonic, 0))
    for ax, channel in zip(axes[0], channels, strict=True):
        rows = [w for w in data.records if channel in w.spectra]
        # Each window's bins are orders scaled by its own speed: its own Hz axis, brought
        # onto one grid, to the lowest top of them: every window's whole band.
        tops = [
            w.spectra[channel][0] + w.spectra[channel][1] * (w.spectra[channel][2].size - 1)
            for w in rows
        ]
        f = np.linspace(0.0, min(tops), WATERFALL_BINS)
        z = np.array([_on_grid(f, *w.spectra[channel]) for w in rows])
        speeds = np.array([w.input_speed_rpm for w in rows])
        images[channel] = (f, speeds, z)
        order = np.argsort(speeds)
        mesh = ax.pcolormesh(
            f,
            speeds[order],
            z[order],
            shading="nearest",
            cmap="viridis",
            vmin=np.percentile(z, 5),
            vmax=z.max(),
        )
        bar = fig.colorbar(mesh, ax=ax, pad=0.02)
        bar.set_label("dB re 1 " + ("m/s^2" if "acc" in channel else "rad/s^2"), fontsize=FONT)
        bar.ax.tick_params(labelsize=FONT)
        ax.set_xlim(f[0], f[-1])
        # Every row whole, the first and last too (each is drawn about its speed).
        gap = float(np.min(np.diff(np.sort(speeds)))) / 2 if speeds.size > 1 else 50.0
        ax.set_ylim(speeds.min() - gap, speeds.max() + gap)
        s = np.array(ax.get_ylim())
        translational = "acc" in channel
        shown = [
            ln
            for ln in data.lines
            if ln.direction == ("translational" if translational else "rotational")
            and (ln.stage, ln.harmonic, ln.sideband) in excited
            and ln.hz_per_rpm * s[0] < f[-1]
        ]
        for ln in shown:
            ax.plot(ln.hz_per_rpm * s, s, color="white", lw=0.8, alpha=0.9, ls=(0, (4, 3)))
        # Each named where it leaves the picture (the top, or the right edge), where free.
        room = visual_grammar.Room(fig)
        dropped = 0
        for ln in sorted(shown, key=lambda ln: ln.hz_per_rpm):
            x_top = ln.hz_per_rpm * s[1]
            x, y = (x_top, s[1]) if x_top <= f[-1] else (f[-1], f[-1] / ln.hz_per_rpm)
            if room.put(
                ax, x, y, ln.name, fontsize=FONT, color=visual_grammar.stage_shade(ln.stage, 0.0)
            ):
                labels.append(ln.name)
            else:
                dropped += 1
        # A window whose floor stands over the run's: said, not left to the eye.
        medians = np.median(z, axis=1)
        run_median = float(np.median(medians))
        first = data.records[0]
        for speed, med, w in zip(speeds, medians, rows, strict=True):
            if med - run_median >= RAISED_FLOOR_DB:
                start = ", the run's start" if w.start_s < first.end_s else ""
                text = f"floor {med - run_median:+.0f} dB{start}"
                if room.put(ax, f[0], speed, text, fontsize=FONT, color="black"):
                    labels.append(text)
                else:
                    dropped += 1
        room.note(ax, dropped, "labels")
        ax.set_xlabel("frequency [Hz] (each window at its mean speed)", fontsize=FONT)
        ax.set_ylabel("input speed [rpm]", fontsize=FONT)
        ax.tick_params(labelsize=FONT)
        ax.set_title(
            visual_grammar.wrap(
                fig,
                f"{channel}: judged spectra against speed (dashed: the lines measured excited; "
                "floor +N dB: a window's median over the run's, at the start a transient?)",
                FONT + 1,
                ax.get_window_extent(fig.canvas.get_renderer()).width * 1.2,
            ),
            fontsize=FONT + 1,
            loc="left",
        )
    fig.suptitle(
        f"{data.config_name}: waterfall of {len(data.records)} order-tracked windows",
        fontsize=10,
        y=1 - 0.1 / height_in,
    )
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return RunUpFigure(
        "waterfall.png", png, list(data.crossings), images=images, problems=problems, labels=labels
    )


def _on_grid(f: np.ndarray, start_hz: float, step_hz: float, amplitude: np.ndarray) -> np.ndarray:
    """A window's spectrum [dB] at the grid's frequencies."""
    own = start_hz + step_hz * np.arange(amplitude.size)
    return np.interp(f, own, 20 * np.log10(np.maximum(amplitude.astype(np.float64), 1e-12)))


def run_up_figures(data: CampbellData) -> list[RunUpFigure]:
    figs = [campbell_figure(data), levels_figure(data)]
    water = waterfall_figure(data)
    return figs + ([water] if water is not None else [])


def write_run_up(figs: list[RunUpFigure], directory: str | Path, force: bool = False) -> list[Path]:
    """The figures as PNGs in ``directory`` (made if missing), none written if one would
    replace a file and not ``force``.

    Raises:
        ReportError: an existing file (without ``force``), or one that cannot be written.
    """
    return write_pngs([(f.name, f.png) for f in figs], directory, "campbell", force)
