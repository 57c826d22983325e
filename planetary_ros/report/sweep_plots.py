"""Figures of a sweep's table (runs.sweep): ``levels.png``, the level of every predicted-
excited harmonic against speed, per design, load, stage and direction (the mean over
seeds, in dB); ``tuning_map.png``, per design and stage, the measured class
of each harmonic at each speed, coloured by cause (report.mark_style), so where a design's
tuning holds and where gear errors or resonances break it shows at a glance."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pyarrow as pa

from planetary_ros.dsp.judged_spectra import mark_of
from planetary_ros.report.mark_style import MARK_COLOUR, MARK_STYLE
from planetary_ros.report.output_files import write_file
from planetary_ros.report.plots import DPI, FIG_WIDTH_IN, png_bytes


class SweepFigure(NamedTuple):
    """A sweep's PNG, what it drew (per key: its points or its cell's mark) and what it
    breaks of the visual grammar (report.visual_grammar.check)."""

    name: str
    png: bytes
    drawn: dict
    problems: list[str]


def _ok(table: pa.Table) -> list[dict]:
    return [r for r in table.to_pylist() if not r["error"] and r["stage"] is not None]


def levels_figure(table: pa.Table) -> SweepFigure:
    rows = _ok(table)
    designs = sorted({r["design"] for r in rows})
    stages = sorted({r["stage"] for r in rows})
    n = max(len(stages), 1)
    fig, grid = plt.subplots(n, 2, figsize=(FIG_WIDTH_IN, 3.4 * n + 0.6), dpi=DPI, squeeze=False)
    drawn: dict[tuple, list[tuple[float, float]]] = {}
    styles = ("-", "--", ":", "-.")
    for row_i, stage in enumerate(stages):
        for col, direction in enumerate(("translational", "rotational")):
            ax = grid[row_i, col]
            loads = sorted({r["load_nm"] for r in rows})
            for d_i, (design, load) in enumerate((d, w) for d in designs for w in loads):
                series: dict[int, dict[float, list[float]]] = defaultdict(lambda: defaultdict(list))
                for r in rows:
                    if r["design"] != design or r["stage"] != stage or r["load_nm"] != load:
                        continue
                    if not r[f"predicted_{direction}"].endswith("E"):
                        continue
                    if direction == "rotational" and r["member"] != "sun1":
                        continue  # the suns share the input shaft's rotation
                    amp = r[f"{direction}_amplitude"]
                    if amp and amp > 0:
                        series[r["harmonic"]][r["speed_rpm"]].append(20 * math.log10(amp))
                for harmonic, by_speed in sorted(series.items()):
                    speeds = sorted(by_speed)
                    mean = [float(np.mean(by_speed[s])) for s in speeds]
                    tag = f"{design}" + (f" {load:g} N m" if len(loads) > 1 else "")
                    ax.plot(
                        speeds, mean, styles[d_i % 4], marker="o", ms=3, label=f"{tag} l={harmonic}"
                    )
                    drawn[(design, load, stage, direction, harmonic)] = list(
                        zip(speeds, mean, strict=True)
                    )
            ax.set_title(f"stage {stage}, {direction}: predicted-excited harmonics", fontsize=8)
            ax.set_xlabel("input speed [rpm]", fontsize=8)
            ax.set_ylabel(
                "dB re 1 " + ("m/s^2" if direction == "translational" else "rad/s^2 (or N m)"),
                fontsize=8,
            )
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.25)
            if ax.lines:
                ax.legend(fontsize=6, ncol=2)
    fig.suptitle(
        "sweep: harmonic level against speed per design and load (mean over seeds)", fontsize=10
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return SweepFigure("levels.png", png, drawn, problems)


def tuning_map_figure(table: pa.Table) -> SweepFigure:
    rows = _ok(table)
    keys = sorted({(r["design"], r["stage"]) for r in rows})
    n = max(len(keys), 1)
    fig, axes = plt.subplots(n, 2, figsize=(FIG_WIDTH_IN, 2.6 * n + 0.8), dpi=DPI, squeeze=False)
    cells: dict[tuple, str] = {}
    for i, (design, stage) in enumerate(keys):
        for col, direction in enumerate(("translational", "rotational")):
            ax = axes[i, col]
            mine = [
                r
                for r in rows
                if r["design"] == design and r["stage"] == stage and r["member"] == "sun1"
            ]
            speeds = sorted({r["speed_rpm"] for r in mine})
            harmonics = sorted({r["harmonic"] for r in mine})
            for r in mine:
                cause = r[f"{direction}_cause"]
                mark = mark_of(cause)
                x, y = speeds.index(r["speed_rpm"]), harmonics.index(r["harmonic"])
                # Several seeds or loads at one cell: the worst (a disagreement) shows.
                key = (design, stage, direction, r["speed_rpm"], r["harmonic"])
                if cells.get(key) in ("missing", "error") and mark not in ("missing", "error"):
                    continue
                cells[key] = mark
                ax.add_patch(plt.Rectangle((x - 0.45, y - 0.45), 0.9, 0.9, color=MARK_COLOUR[mark]))
                ax.text(x, y, r[direction], ha="center", va="center", fontsize=6, color="white")
            ax.set_xlim(-0.5, len(speeds) - 0.5)
            ax.set_ylim(-0.5, len(harmonics) - 0.5)
            ax.set_xticks(range(len(speeds)), [f"{s:g}" for s in speeds], fontsize=6, rotation=90)
            ax.set_yticks(range(len(harmonics)), [f"l={h}" for h in harmonics], fontsize=7)
            ax.set_title(
                f"{design}, stage {stage}, {direction} (sun1): measured class by cause", fontsize=8
            )
            ax.set_xlabel("input speed [rpm]", fontsize=7)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, label=label) for _, c, label in MARK_STYLE]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=7, frameon=False)
    fig.suptitle("sweep: tuning map", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return SweepFigure("tuning_map.png", png, cells, problems)


def sweep_figures(table: pa.Table) -> list[SweepFigure]:
    if not _ok(table):
        return []
    return [levels_figure(table), tuning_map_figure(table)]


def write_sweep_figures(figs: list[SweepFigure], directory: Path) -> list[Path]:
    """The figures into ``directory`` (made), replacing earlier ones (a rerun's table
    holds every point)."""
    return [write_file(Path(directory) / f.name, f.png, "sweep figures") for f in figs]
