"""``planetary-rig foxglove-layout [CONFIG]``: the Foxglove layout of a live run of a gear set."""

from __future__ import annotations

import argparse
from pathlib import Path

from planetary_ros.cli.common import CONFIG_HELP, finite_float
from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.errors import InputError
from planetary_ros.gears.sensors import SensorConfig

NAME = "foxglove-layout"
HELP = "print the Foxglove layout (spectra, judged lines, report, trends, diagnostics)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", default="rig", help=CONFIG_HELP + " (default: rig)")
    p.add_argument(
        "--harmonics",
        type=int,
        default=DEFAULT.harmonics,
        help="harmonics 1..L the analyser judges (default: every one in band at --sample-rate)",
    )
    rate = SensorConfig.sample_rate_hz
    p.add_argument(
        "--sample-rate",
        type=finite_float,
        default=rate,
        help=f"the rig's DAQ rate [Hz], which sets the harmonics in band ({rate:g})",
    )
    p.add_argument("--out", type=Path, help="write the layout to this file instead of printing it")
    p.add_argument("--force", action="store_true", help="let --out replace an existing file")


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.report.foxglove_layout import layout_json
    from planetary_ros.report.output_files import check_new, write_file

    if args.harmonics < 0:
        raise InputError.at("--harmonics", args.harmonics, "must be >= 1 (0: every one in band)")
    if not args.sample_rate > 0:
        raise InputError.at("--sample-rate", args.sample_rate, "must be > 0 Hz")
    if args.out is not None:  # refused before anything is built
        check_new(args.out, "--out", args.force)
    text = layout_json(load_config(args.config), args.harmonics, args.sample_rate)
    if args.out is None:
        print(text, end="")
        return 0
    write_file(args.out, text.encode(), "--out")
    print(f"layout: {args.out} (Foxglove: Layouts > Import from file)")
    return 0
