"""``planetary-rig analyse BAG``: which mesh harmonics excite which motion, against the law;
one window (table, JSON, figures, HTML report) or every window of the run (``--all``)."""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

from planetary_ros.cli.common import (
    add_harmonics_argument,
    add_window_argument,
    finite_float,
    json_with_rows,
    warn,
)
from planetary_ros.dsp.causes import count
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.errors import InputError

if TYPE_CHECKING:
    from planetary_ros.dsp.analysis import WindowResult
    from planetary_ros.runs.analyse import BagAnalysis

NAME = "analyse"
HELP = "which mesh harmonics excite which motion, against the law"
#: The library's fields as the options that set them (errors name the option).
OPTIONS = {
    "window_s": "--window",
    "speed_rpm": "--speed-rpm",
    "config": "--config",
    "plots": "--plots",
    "report": "--report",
    "campbell": "--campbell",
    "workers": "--workers",
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", help="bag directory or .mcap file (e.g. from simulate)")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_window_argument(p)
    add_harmonics_argument(p)
    p.add_argument(
        "--all", action="store_true", help="every window of the run (a tally), in constant memory"
    )
    p.add_argument("--plots", metavar="DIR", help="write spectra and time views (PNG) here")
    p.add_argument("--report", metavar="FILE", help="write a self-contained HTML report")
    p.add_argument(
        "--db", action="store_true", help="plot spectra in dB re 1 unit (default: linear)"
    )
    p.add_argument(
        "--campbell",
        metavar="DIR",
        help="every window of a run through changing speed: Campbell, levels and waterfall "
        "figures (PNG) here, and the crossings of mesh orders with natural frequencies",
    )
    p.add_argument(
        "--force", action="store_true", help="let --report and --plots replace existing files"
    )
    p.add_argument("--config", help="gear set, where the bag has no rig info (or to override)")
    p.add_argument(
        "--workers",
        type=int,
        help="processes judging the windows of --all and --campbell beside the one reading "
        "the bag (0: the reader judges them; default: one per core beyond two, the "
        "reader's); the result is the same for any number",
    )
    p.add_argument(
        "--speed-rpm",
        type=finite_float,
        help="input speed of data without an input encoder [rpm] (default: the config's)",
    )


def _workers(args: argparse.Namespace) -> int:
    from planetary_ros.runs.window_pool import default_workers

    if args.workers is None:
        return default_workers()
    if not 0 <= args.workers <= 256:
        raise InputError.at("--workers", args.workers, "must be in 0..256")
    return args.workers


def run(args: argparse.Namespace) -> int:
    settings = AnalysisSettings(window_s=args.window, harmonics=args.harmonics)
    if args.campbell:
        return _campbell(args, settings)
    if args.all:
        return _whole_run(args, settings)
    from planetary_ros.runs.analyse import analyse_bag

    analysis = analyse_bag(args.bag, settings, config=args.config, speed_rpm=args.speed_rpm)
    warn(analysis.warnings)
    if args.plots or args.report:
        _write_figures(args, analysis)
    if args.json:
        from planetary_ros.report.energy import channel_contents

        data = analysis.to_json()
        data["judged_power"] = [
            {"channel": c.channel, "judged_share": round(c.judged_share, 4)}
            for c in channel_contents(analysis)
        ]
        print(json.dumps(data, indent=2))
        return 0
    r = analysis.result
    print(
        f"{analysis.config_name}: {analysis.window_s:g} s window at "
        f"{analysis.sample_rate_hz:g} Hz, input {r.measured_input_hz * 60:.1f} rpm "
        + ("(encoder)" if analysis.encoders else "(nominal: no encoder)")
    )
    print_table(r)
    print_content(analysis)
    print_verdicts(r)
    return 0


def print_content(analysis: BagAnalysis) -> None:
    """What the judged lines leave out, per judged spectrum: their share of its power and
    the strongest lines not judged, named (order, nearby natural mode)."""
    from planetary_ros.report.energy import channel_contents

    print("not judged (strongest lines of each judged spectrum, in the plotted band):")
    for c in channel_contents(analysis):
        head = f"  {c.channel}: the judged lines hold {100 * c.judged_share:.0f} % of its power"
        if not c.unjudged:
            print(head + "; no other line holds 1 %")
            continue
        print(head + "; strongest others:")
        for u in c.unjudged:
            print(
                f"    {u.frequency_hz:8.1f} Hz  {u.amplitude:9.3g} {c.unit:<7} "
                f"{100 * u.power_share:3.0f} %  {u.name}"
            )


#: What the wide table's last columns mean (the rest: harmonic_table.LEGEND).
DEPTH_LEGEND = "depth: dB under the family's tuning-excited lines in the same channel."


#: Rows the text table shows at most: every harmonic in band makes 50-70 rows, so the
#: rows as predicted are left out first (``--json`` has them all).
MAX_ROWS = 40


def print_table(r: WindowResult, width: int | None = None, max_rows: int = MAX_ROWS) -> None:
    """The judged lines (one table layout: report.harmonic_table) and their legend; the
    depths and channels where the terminal is wide. Beyond ``max_rows`` the rows as
    predicted are left out first, as the live view does, and a line names them."""
    from planetary_ros.report.harmonic_table import LEGEND, Row, fit, hidden_note, text_lines

    width = shutil.get_terminal_size().columns if width is None else width
    wide = width >= 120
    shown, hidden = fit([Row.from_entry(e) for e in r.entries], max_rows)
    for line in text_lines(shown, wide=wide):
        print(line)
    if hidden:
        bad = sum(not row.agree for row in hidden)
        what = f"{bad} disagreeing" if bad else "as predicted"
        print(hidden_note(hidden, what, max(width, 80)) + " (--json: all)")
    print(textwrap.fill(LEGEND + (" " + DEPTH_LEGEND if wide else ""), min(width, 100)))


def print_verdicts(r: WindowResult) -> None:
    """The classes' summary and the verdict per stage and direction, last."""
    causes = count(r.causes)
    print(
        f"classes as predicted: {r.all_agree} ({r.disagreements} entries differ; classes: "
        f"{causes['error']} error-excited, {causes['missing']} missing, "
        f"{r.indeterminate} indeterminate)"
    )
    if not r.verdicts:
        return
    print(
        "verdict per stage and direction (score: how well the direction's levels separate as "
        "the law says, 1 perfect, 0.5 no evidence; against the best rival: another residue r "
        "of the N planets, or errors alone; levels in dB under the channel's strongest line):"
    )
    for v in r.verdicts:
        alt = v.best_alternative
        if alt is None:
            other = "none"
        elif alt.errors_alone:
            other = f"errors alone {alt.direction_scores.get(v.direction, alt.score):.2f}"
        else:
            other = f"N={alt.planets} r={alt.residue} {alt.direction_scores[v.direction]:.2f}"
        print(
            f"  stage {v.stage} {v.direction:<13} {v.verdict:<12} score "
            f"{v.direction_score:.2f}  best rival {other:<17} margin {v.margin:+.2f}"
        )
        if v.deciding:
            print("      decided by: " + "; ".join(d.describe() for d in v.deciding))
    print(f"verdict: {r.verdict}")


def _write_figures(args: argparse.Namespace, analysis: BagAnalysis) -> None:
    from planetary_ros.report.html_report import write_report
    from planetary_ros.report.output_files import check_new
    from planetary_ros.report.plots import figures, write_figures

    if args.report:  # refused before any figure is drawn or written
        check_new(Path(args.report), "--report", args.force)
    figs = figures(analysis, db=args.db)
    if args.plots:
        for path in write_figures(figs, args.plots, args.force):
            print(f"plot: {path}", file=sys.stderr)
    if args.report:
        report = write_report(analysis, figs, args.bag, args.report, args.force)
        print(f"report: {report}", file=sys.stderr)


#: Bins each window's spectra keep for the waterfall (pooled by their maximum).
WATERFALL_BINS = 2000
#: A run through changing speed is read in windows this far apart [s], overlapping: a 2 s
#: window end to end gives an 8 s run-up 4 speeds, every 0.5 s 13.
RUN_UP_HOP_S = 0.5


def _campbell(args: argparse.Namespace, settings: AnalysisSettings) -> int:
    from planetary_ros.report.output_files import check_new
    from planetary_ros.report.run_up import run_up_figures, write_run_up
    from planetary_ros.runs.analyse_all import analyse_whole_bag
    from planetary_ros.runs.campbell import campbell

    for name in ("campbell.png", "levels.png", "waterfall.png"):  # refused before the work
        check_new(Path(args.campbell) / name, "--campbell", args.force)
    run_ = analyse_whole_bag(
        args.bag,
        settings,
        config=args.config,
        keep_spectra=(math.inf, WATERFALL_BINS),
        speed_rpm=args.speed_rpm,
        hop_s=RUN_UP_HOP_S,
        workers=_workers(args),
    )
    warn(run_.warnings)
    data = campbell(run_)
    for path in write_run_up(run_up_figures(data), args.campbell, args.force):
        print(f"plot: {path}", file=sys.stderr)
    if args.json:
        crossings = [c.to_dict() for c in data.crossings]
        print(json_with_rows({**run_.to_json(), "crossings": crossings}, "per_window"))
        return 0
    lo, hi = data.speed_range_rpm
    print(
        f"{run_.config_name}: {run_.windows} windows of {run_.window_s:g} s, {lo:.0f}-{hi:.0f} rpm"
    )
    resonant = [c for c in data.crossings if c.resonant]
    print(
        "resonant crossings: a mesh harmonic meets a natural frequency of the kind its tuning "
        f"excites ({len(data.crossings) - len(resonant)} more where the tuning keeps it from "
        "that mode; all in --json):"
    )
    for c in resonant:
        print(
            f"  {c.speed_rpm:7.0f} rpm  {c.line.name:<11} meets the "
            f"{c.mode.frequency_hz:.0f} Hz {c.mode.kind} mode ({c.why})"
        )
    if not resonant:
        print("  none")
    return 0


def _whole_run(args: argparse.Namespace, settings: AnalysisSettings) -> int:
    from planetary_ros.runs.analyse_all import analyse_whole_bag

    run_ = analyse_whole_bag(
        args.bag, settings, config=args.config, speed_rpm=args.speed_rpm, workers=_workers(args)
    )
    warn(run_.warnings)
    if args.json:
        print(json_with_rows(run_.to_json(), "per_window"))
        return 0
    print(
        f"{run_.config_name}: {run_.windows} windows of {run_.window_s:g} s, "
        f"{run_.windows_all_agree} agree with the law throughout, {run_.gaps} gaps"
    )
    for t in run_.tallies.values():
        tr = " ".join(f"{k}:{v}" for k, v in sorted(t.translational.items()))
        ro = " ".join(f"{k}:{v}" for k, v in sorted(t.rotational.items()))
        print(
            f"  stage {t.stage} l={t.harmonic} {t.member}: predicted "
            f"{t.predicted_translational or ''} {t.predicted_rotational or ''}; "
            f"measured {tr} | {ro}; agree in {t.agree}"
        )
    for (stage, direction), c in run_.verdicts.items():
        tally = " ".join(f"{k}:{v}" for k, v in sorted(c.items()))
        print(f"  verdict stage {stage} {direction}: {tally} (windows)")
    return 0
