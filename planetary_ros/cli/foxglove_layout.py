"""``planetary-rig foxglove-layout [CONFIG]``: the Foxglove layout of a live run of a gear set."""

from __future__ import annotations

import argparse
from pathlib import Path

from planetary_ros.cli.common import CONFIG_HELP
from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.errors import InputError

NAME = "foxglove-layout"
HELP = "print the Foxglove layout (spectra, judged lines, report, trends, diagnostics)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", default="rig", help=CONFIG_HELP + " (default: rig)")
    p.add_argument(
        "--harmonics",
        type=int,
        default=DEFAULT.harmonics,
        help=f"harmonics 1..L the analyser judges ({DEFAULT.harmonics})",
    )
    p.add_argument("--out", type=Path, help="write the layout to this file instead of printing it")


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.report.foxglove_layout import layout_json

    if args.harmonics < 1:
        raise InputError(f"--harmonics {args.harmonics}: must be >= 1")
    text = layout_json(load_config(args.config), args.harmonics)
    if args.out is None:
        print(text, end="")
        return 0
    try:
        args.out.write_text(text)
    except OSError as exc:
        raise InputError(f"{args.out}: cannot write the layout: {exc.strerror}") from None
    print(f"layout: {args.out} (Foxglove: Layouts > Import from file)")
    return 0
