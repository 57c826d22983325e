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

from planetary_ros.dsp.judged_spectra import mark_of
from planetary_ros.report.mark_style import MARK_COLOUR, MARK_STYLE
from planetary_ros.report.output_files import write_pngs
from planetary_ros.report.plots import DPI, FIG_WIDTH_IN, png_bytes
from planetary_ros.runs.campbell import CampbellData, Crossing

STAGE_COLOUR = ("#4c72b0", "#dd8452", "#55a868", "#c44e52")
#: Frequency bins of the waterfall's common grid.
WATERFALL_BINS = 1500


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


def campbell_figure(data: CampbellData) -> RunUpFigure:
    lo, hi = data.speed_range_rpm
    span = max(hi - lo, 1.0)
    x0, x1 = max(0.0, lo - 0.1 * span), hi + 0.1 * span
    fig, ax = plt.subplots(figsize=(FIG_WIDTH_IN, 8.0), dpi=DPI)
    labelled = -math.inf
    for m in data.modes:
        ax.axhline(m.frequency_hz, color="0.75", lw=0.6, zorder=1)
        # Modes closer than a label's height share the first one's label.
        if m.frequency_hz - labelled < 0.012 * data.frequency_limit_hz:
            continue
        labelled = m.frequency_hz
        ax.text(
            x1,
            m.frequency_hz,
            f" {m.frequency_hz:.0f} Hz {m.kind}",
            fontsize=6,
            va="center",
            ha="left",
            color="0.35",
            clip_on=False,
        )
    xs = np.array([x0, x1])
    for ln in data.lines:
        ax.plot(
            xs,
            ln.hz_per_rpm * xs,
            color=STAGE_COLOUR[(ln.stage - 1) % 4],
            lw=1.0 if ln.sideband == 0 else 0.6,
            ls="-" if ln.sideband == 0 else "--",
            zorder=2,
        )
        if ln.sideband == 0:  # the sidebands run beside it, unlabelled
            ax.text(
                x1,
                ln.hz_per_rpm * x1,
                f"{ln.name} ",
                fontsize=7,
                ha="right",
                va="bottom",
                color=STAGE_COLOUR[(ln.stage - 1) % 4],
            )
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
                ax.scatter(
                    [w.input_speed_rpm],
                    [f],
                    s=size,
                    color=MARK_COLOUR[mark_of(cause)],
                    zorder=3,
                    edgecolors="none",
                )
    for c in data.crossings:
        ax.scatter(
            [c.speed_rpm],
            [c.frequency_hz],
            s=90,
            facecolors="black" if c.resonant else "none",
            edgecolors="black",
            lw=1.0,
            zorder=4,
            alpha=0.6,
        )
    ax.axvspan(lo, hi, color="0.95", zorder=0)
    ax.set_xlim(x0, x1)
    ax.set_ylim(0, data.frequency_limit_hz)
    ax.set_xlabel("input speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.grid(alpha=0.2)
    handles = [Line2D([], [], color=c, marker="o", lw=0, label=label) for m, c, label in MARK_STYLE]
    handles += [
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
            label="crossing, suppressed by the tuning",
        ),
    ]
    ax.legend(handles=handles, fontsize=7, loc="upper left", ncol=2)
    ax.set_title(
        f"{data.config_name}: Campbell diagram, {lo:.0f}-{hi:.0f} rpm (shaded); mesh orders "
        "(solid l f_m, dashed l f_m +/- f_c), natural frequencies, judged lines by cause",
        fontsize=9,
    )
    fig.subplots_adjust(left=0.07, right=0.80, top=0.94, bottom=0.07)
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return RunUpFigure("campbell.png", png, list(data.crossings), points, problems=problems)


def levels_figure(data: CampbellData) -> RunUpFigure:
    """Each judged line's level over its floor against speed, per stage and direction."""
    stages = sorted({r.stage for w in data.records for r in w.lines})
    fig, grid = plt.subplots(
        len(stages), 2, figsize=(FIG_WIDTH_IN, 3.4 * len(stages) + 0.6), dpi=DPI, squeeze=False
    )
    points: dict[str, list[tuple[float, float, str]]] = {}
    for row, stage in enumerate(stages):
        for col, direction in enumerate(("translational", "rotational")):
            ax = grid[row, col]
            series: dict[tuple[int, str], list[tuple[float, float, str]]] = {}
            for w in data.records:
                for r in w.lines:
                    if r.stage != stage or (
                        direction == "rotational" and r.member != w.lines[0].member
                    ):
                        continue
                    snr = (
                        r.translational_snr_db
                        if direction == "translational"
                        else r.rotational_snr_db
                    )
                    cause = (
                        r.translational_cause
                        if direction == "translational"
                        else r.rotational_cause
                    )
                    series.setdefault((r.harmonic, r.member), []).append(
                        (w.input_speed_rpm, snr, mark_of(cause))
                    )
            for (harmonic, member), pts in sorted(series.items()):
                x = [p[0] for p in pts]
                y = [p[1] for p in pts]
                ax.plot(x, y, lw=0.6, color="0.6", zorder=1)
                ax.scatter(x, y, s=12, c=[MARK_COLOUR[p[2]] for p in pts], zorder=2)
                tag = "" if direction == "rotational" else f" {member}"
                ax.annotate(
                    f"l={harmonic}{tag}",
                    (x[-1], y[-1]),
                    fontsize=6,
                    xytext=(3, 0),
                    textcoords="offset points",
                )
                points[f"stage {stage} {direction} l={harmonic}{tag}"] = pts
            for c in data.crossings:
                if c.line.stage == stage and c.line.direction == direction and c.resonant:
                    ax.axvline(c.speed_rpm, color="black", ls=":", lw=0.7)
            ax.set_title(
                f"stage {stage}, {direction}: level of each harmonic against speed "
                "(dotted: resonant crossings)",
                fontsize=8,
            )
            ax.set_xlabel("input speed [rpm]", fontsize=8)
            ax.set_ylabel("SNR [dB over the local floor]", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.25)
    fig.suptitle(
        f"{data.config_name}: judged lines through the run, coloured by cause", fontsize=10
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return RunUpFigure("levels.png", png, list(data.crossings), points, problems=problems)


def waterfall_figure(data: CampbellData) -> RunUpFigure | None:
    """The judged spectra against speed (needs the records' spectra)."""
    channels = [
        c for c in ("sun1_acc_x", "input_encoder") if data.records and c in data.records[0].spectra
    ]
    if not channels:
        return None
    fig, axes = plt.subplots(1, len(channels), figsize=(FIG_WIDTH_IN, 6.0), dpi=DPI, squeeze=False)
    images: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for ax, channel in zip(axes[0], channels, strict=True):
        rows = [w for w in data.records if channel in w.spectra]
        # Each window's bins are orders scaled by its own speed: its own Hz axis, brought
        # onto one grid (to the lowest top of them, and the diagram's band).
        tops = [
            w.spectra[channel][0] + w.spectra[channel][1] * (w.spectra[channel][2].size - 1)
            for w in rows
        ]
        f = np.linspace(0.0, min(min(tops), data.frequency_limit_hz), WATERFALL_BINS)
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
        fig.colorbar(mesh, ax=ax, label="dB re 1 " + ("m/s^2" if "acc" in channel else "rad/s^2"))
        for ln in data.lines:
            if ln.direction == ("translational" if "acc" in channel else "rotational"):
                s = np.array([speeds.min(), speeds.max()])
                ax.plot(ln.hz_per_rpm * s, s, color="white", lw=0.4, alpha=0.5)
        ax.set_xlim(f[0], f[-1])
        ax.set_xlabel("frequency [Hz] (each window at its mean speed)")
        ax.set_ylabel("input speed [rpm]")
        ax.set_title(f"{channel}: judged spectra against speed", fontsize=9)
    fig.suptitle(f"{data.config_name}: waterfall (order-tracked windows)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return RunUpFigure("waterfall.png", png, list(data.crossings), images=images, problems=problems)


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
