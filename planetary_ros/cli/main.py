"""``planetary-rig``: the parser of every command, and the one place that turns bad input
into one line and exit status 2 (no traceback), a command aborted under it (a worker killed)
into one line and 1, Ctrl-C into 130 and a closed pipe into 0.
"""

from __future__ import annotations

import argparse
import sys

from planetary_ros.cli import (
    analyse,
    compare,
    foxglove_layout,
    identify,
    import_data,
    info,
    modes,
    monitor,
    play,
    record,
    recover,
    simulate,
    sweep,
    tuning,
    up,
)
from planetary_ros.cli.common import CliParser
from planetary_ros.errors import EXIT_FAILED, EXIT_USAGE, AbortedError, InputError, named_as
from planetary_ros.process_setup import keep_window_arrays_in_heap, one_blas_thread

#: The commands, in the order help lists them.
COMMANDS = (
    tuning,
    modes,
    simulate,
    analyse,
    identify,
    info,
    up,
    monitor,
    play,
    import_data,
    compare,
    recover,
    record,
    foxglove_layout,
    sweep,
)


def _version() -> str:
    """The installed distribution's version (the source tree's own when not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("planetary_ros")
    except PackageNotFoundError:
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = CliParser(
        prog="planetary-rig",
        description="The emulated two-stage planetary gearbox test rig (also: python -m "
        "planetary_ros).",
    )
    parser.add_argument("--version", action="version", version=f"planetary-rig {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=CliParser)
    for command in COMMANDS:
        p = sub.add_parser(command.NAME, help=command.HELP)
        command.add_arguments(p)
        # A library error names the field it was given; the command's OPTIONS say which
        # option set it, so the line names what the user typed.
        p.set_defaults(func=command.run, options=getattr(command, "OPTIONS", {}))
    return parser


def main(argv: list[str] | None = None) -> int:
    one_blas_thread()  # a caller that imported this module first; effective before numpy only
    keep_window_arrays_in_heap()  # window-sized arrays: no page faults every window
    args = build_parser().parse_args(argv)
    try:
        with named_as(args.options):
            return int(args.func(args))
    except InputError as exc:
        print(f"planetary-rig: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except AbortedError as exc:
        print(f"planetary-rig: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("planetary-rig: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `planetary-rig ... | head`: the reader has what it wanted
        sys.stdout = None  # no flush of the dead pipe at exit
        return 0
