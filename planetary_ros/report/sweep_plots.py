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
from planetary_ros.report import visual_grammar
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
    """Per stage and direction, the level of each harmonic the law predicts excited, and of
    each it predicts suppressed that gear errors excited at some point (dotted, its error-
    excited points ringed), against speed, per design and load (mean over seeds), each line
    named at its end. Colours are the stage's shades, light to dark by harmonic; line styles
    the designs' and loads'. A rotational line is in its channel's unit (rad/s^2 from the
    encoder, N m from a torque sensor): one line per unit, never a level in one joined to a
    level in the other. ``drawn`` holds each line's (speed, dB) points by (design, load,
    stage, direction, harmonic, unit)."""
    rows = _ok(table)
    designs = sorted({r["design"] for r in rows})
    stages = sorted({r["stage"] for r in rows})
    loads = sorted({r["load_nm"] for r in rows})
    n = max(len(stages), 1)
    font = visual_grammar.MIN_FONT_PT
    height_in = 3.8 * n + 0.7
    fig, grid = plt.subplots(n, 2, figsize=(FIG_WIDTH_IN, height_in), dpi=DPI, squeeze=False)
    fig.subplots_adjust(
        left=0.07,
        right=0.86,
        top=1 - 0.7 / height_in,
        bottom=0.45 / height_in,
        wspace=0.42,
        hspace=0.4,
    )
    drawn: dict[tuple, list[tuple[float, float]]] = {}
    styles = ("-", "--", "-.", (0, (5, 1, 1, 1)))
    for row_i, stage in enumerate(stages):
        for col, direction in enumerate(("translational", "rotational")):
            ax = grid[row_i, col]
            # (design, load, harmonic, unit) -> speed -> dB per seed
            series: dict[tuple, dict[float, list[float]]] = defaultdict(lambda: defaultdict(list))
            errors: dict[int, set[float]] = defaultdict(set)
            predicted: dict[int, bool] = {}
            for r in rows:
                if r["stage"] != stage or (direction == "rotational" and r["member"] != "sun1"):
                    continue  # the suns share the input shaft's rotation
                if r[f"{direction}_cause"] == "error":
                    errors[r["harmonic"]].add(r["speed_rpm"])
                predicted.setdefault(r["harmonic"], r[f"predicted_{direction}"].endswith("E"))
                amp = r[f"{direction}_amplitude"]
                unit = "m/s^2" if direction == "translational" else r.get("rotational_unit")
                if amp and amp > 0:
                    key = (r["design"], r["load_nm"], r["harmonic"], unit or "rad/s^2")
                    series[key][r["speed_rpm"]].append(20 * math.log10(amp))
            shown = sorted(k for k in series if predicted[k[2]] or errors[k[2]])
            units = sorted({k[3] for k in shown})
            harmonics = sorted({k[2] for k in shown})
            ends = []
            for design, load, harmonic, unit in shown:
                by_speed = series[(design, load, harmonic, unit)]
                speeds = sorted(by_speed)
                mean = [float(np.mean(by_speed[s])) for s in speeds]
                t = 0.65 * harmonics.index(harmonic) / max(len(harmonics) - 1, 1)
                colour = visual_grammar.stage_shade(stage, 0.65 - t)
                style = styles[(designs.index(design) * len(loads) + loads.index(load)) % 4]
                ax.plot(
                    speeds,
                    mean,
                    style if predicted[harmonic] else ":",
                    marker="o",
                    ms=3,
                    color=colour,
                )
                ringed = [
                    (s, m) for s, m in zip(speeds, mean, strict=True) if s in errors[harmonic]
                ]
                if ringed:
                    (ring,) = ax.plot(
                        *zip(*ringed, strict=True),
                        "o",
                        ms=7,
                        mfc="none",
                        mec=MARK_COLOUR["error"],
                        mew=1.2,
                    )
                    visual_grammar.as_cause(ring)
                drawn[(design, load, stage, direction, harmonic, unit)] = list(
                    zip(speeds, mean, strict=True)
                )
                tag = (f"{design} " if len(designs) > 1 else "") + (
                    f"{load:g} N m " if len(loads) > 1 else ""
                )
                kind = "" if predicted[harmonic] else " error-excited"
                per_unit = f" [{unit}]" if len(units) > 1 else ""
                ends.append((mean[-1], f"{tag}l={harmonic}{kind}{per_unit}", colour))
            ax.set_title(f"stage {stage}, {direction}", fontsize=font + 1, loc="left")
            if not shown:
                visual_grammar.empty(
                    ax,
                    f"no harmonic of stage {stage} is predicted excited in {direction[:-2]}ion, "
                    "and none was excited by gear errors",
                )
                continue
            ax.set_xlabel("input speed [rpm]", fontsize=font)
            unit_text = units[0] if len(units) == 1 else "its channel's unit [at the line's end]"
            ax.set_ylabel(f"dB re 1 {unit_text}", fontsize=font)
            ax.tick_params(labelsize=font)
            ax.grid(alpha=0.25)
            ax.margins(x=0.03)
            _, dropped = visual_grammar.end_labels(ax, ends, font)
            visual_grammar.dropped_note(ax, dropped)
    fig.suptitle(
        visual_grammar.wrap(
            fig,
            "sweep: harmonic level against speed per design and load (mean over seeds); "
            "dotted, ringed: excited by gear errors though predicted suppressed"
            + (f"; line styles: {', '.join(designs)}" if len(designs) > 1 else ""),
            10,
        ),
        fontsize=10,
        y=1 - 0.12 / height_in,
    )
    problems: list[str] = []
    png = png_bytes(fig, problems)
    return SweepFigure("levels.png", png, drawn, problems)


#: The tuning map's columns: translation per sun (each has its own accelerometer), and the
#: rotation the suns share (the input shaft's: sun 1's row holds it).
MAP_COLUMNS = (("translational", "sun1"), ("translational", "sun2"), ("rotational", "sun1"))


def tuning_map_figure(table: pa.Table) -> SweepFigure:
    """Per design and stage, the measured class of every harmonic at every speed, coloured
    by its cause: translation of each sun, and the shared rotation. ``drawn`` holds each
    cell's mark by (design, stage, direction, member, speed, harmonic)."""
    rows = _ok(table)
    keys = sorted({(r["design"], r["stage"]) for r in rows})
    n = max(len(keys), 1)
    font = visual_grammar.MIN_FONT_PT
    head_in = 0.9
    fig, axes = plt.subplots(
        n,
        len(MAP_COLUMNS),
        figsize=(FIG_WIDTH_IN, 2.8 * n + head_in + 0.2),
        dpi=DPI,
        squeeze=False,
    )
    cells: dict[tuple, str] = {}
    for i, (design, stage) in enumerate(keys):
        for col, (direction, member) in enumerate(MAP_COLUMNS):
            ax = axes[i, col]
            mine = [
                r
                for r in rows
                if r["design"] == design and r["stage"] == stage and r["member"] == member
            ]
            speeds = sorted({r["speed_rpm"] for r in mine})
            harmonics = sorted({r["harmonic"] for r in mine})
            if not mine:
                visual_grammar.empty(ax, f"no {member} line of stage {stage} in the table")
                continue
            shown: dict[tuple, tuple[str, str]] = {}
            for r in mine:
                mark = mark_of(r[f"{direction}_cause"])
                key = (design, stage, direction, member, r["speed_rpm"], r["harmonic"])
                # Several seeds or loads at one cell: the worst (a disagreement) shows.
                if cells.get(key) in ("missing", "error") and mark not in ("missing", "error"):
                    continue
                cells[key] = mark
                shown[key] = (mark, r[direction])
            for key, (mark, measured) in shown.items():
                x, y = speeds.index(key[4]), harmonics.index(key[5])
                rect = plt.Rectangle((x - 0.45, y - 0.45), 0.9, 0.9, color=MARK_COLOUR[mark])
                ax.add_patch(rect)
                visual_grammar.as_cause(rect)
                ax.text(x, y, measured, ha="center", va="center", fontsize=font, color="white")
            ax.set_xlim(-0.5, len(speeds) - 0.5)
            ax.set_ylim(-0.5, len(harmonics) - 0.5)
            ax.set_yticks(range(len(harmonics)), [f"l={h}" for h in harmonics], fontsize=font)
            # Speed labels level, every k-th one where all would not fit side by side.
            renderer = fig.canvas.get_renderer()
            probe = ax.text(0, 0, f"{max(speeds):g}", fontsize=font)
            label_px = probe.get_window_extent(renderer).width + 6
            probe.remove()
            cell_px = ax.get_window_extent(renderer).width / max(len(speeds), 1)
            step = max(1, math.ceil(label_px / cell_px))
            ticks = list(range(0, len(speeds), step))
            ax.set_xticks(ticks, [f"{speeds[k]:g}" for k in ticks], fontsize=font)
            what = f"{member} translation" if direction == "translational" else "rotation"
            ax.set_title(f"{design}, stage {stage}: {what}", fontsize=font + 1)
            ax.set_xlabel("input speed [rpm]", fontsize=font)
    handles = [visual_grammar.cause_patch(m, label) for m, _, label in MARK_STYLE]
    fig.suptitle(
        "sweep: tuning map, the measured class of each harmonic by its cause",
        fontsize=10,
        y=1 - 0.08 / fig.get_figheight(),
    )
    fig.subplots_adjust(
        left=0.05,
        right=0.99,
        bottom=0.45 / fig.get_figheight(),
        wspace=0.25,
        hspace=0.55,
        top=1 - head_in / fig.get_figheight(),
    )
    visual_grammar.legend(fig, handles, top_in=0.3)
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
