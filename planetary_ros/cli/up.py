"""``planetary-rig up [CONFIG]``: the live ROS 2 graph with its live view and a summary."""

from __future__ import annotations

import argparse
import os
import sys
from typing import TYPE_CHECKING

from planetary_ros.cli.common import (
    add_foxglove_arguments,
    add_graph_arguments,
    finite_float,
    foxglove_address,
    graph_side,
    history_param,
    new_bag_path,
)
from planetary_ros.cli.simulate import OPTIONS as RUN_OPTIONS
from planetary_ros.cli.simulate import add_run_arguments, request_of
from planetary_ros.errors import InputError

if TYPE_CHECKING:
    from planetary_ros.nodes.up import UpResult

NAME = "up"
HELP = "the live ROS 2 graph: rig simulator, spectrum analyser, recorder, live view"
#: The run request's fields as ``up``'s options: those of ``simulate``.
OPTIONS = RUN_OPTIONS


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", nargs="?", default="rig", help="gear set (default: rig)")
    p.add_argument(
        "--duration", type=finite_float, default=20.0, help="seconds (20; 0: until Ctrl-C)"
    )
    p.add_argument("--record", metavar="BAG", help="record the run to this bag directory")
    add_run_arguments(p)
    add_foxglove_arguments(p)
    add_graph_arguments(p)


def _duration(seconds: float) -> float | None:
    """``--duration``'s seconds as the run request's: 0 is until Ctrl-C (None).

    Raises:
        InputError: a negative duration.
    """
    if seconds < 0:
        raise InputError.at("--duration", seconds, "must be >= 0 s (0: until Ctrl-C)")
    return seconds or None


def run(args: argparse.Namespace) -> int:
    from planetary_ros.nodes.up import run_up

    # The whole run is checked here, in one line, before any node starts.
    request = request_of(args, _duration(args.duration))
    side, network = graph_side(args)
    simulator_params = history_param(args)
    bag = new_bag_path(args.record) if args.record else None
    cfg = request.operating_config
    print(
        f"rig {cfg.name!r} live on ROS 2 ({network.describe(os.environ)})"
        + (f", here: {', '.join(sorted(side.roles))}" if side.split else "")
        + (
            f" for {args.duration:g} s"
            if args.duration and side.source_here
            else ""
            if side.split
            else " until Ctrl-C"
        )
        + (f", recording to {bag}" if bag else ""),
        flush=True,
    )
    if args.foxglove is not None:
        print(
            f"Foxglove: open ws://{args.host}:{args.foxglove} in Foxglove (Open connection, "
            "Foxglove WebSocket)",
            flush=True,
        )
    result = run_up(
        request,
        bag,
        foxglove=foxglove_address(args),
        side=side,
        network=network,
        simulator_params=simulator_params,
    )
    return report(result, "the rig published (DATA LOST above; the recorder's log says when)")


def report(result: UpResult, lost_what: str) -> int:
    """A run's end as ``up`` and ``monitor`` print it: the failed node or the bag that did
    not read back, the summary, the blocks the bag misses (``lost_what``: of what, and where
    to look); the exit status."""
    from planetary_ros.nodes.up import print_summary

    if result.failed_node:
        how, _, tail = result.failure.partition("\n")
        print(f"planetary-rig: error: node {result.failed_node} {how}", file=sys.stderr)
        if tail:
            print(tail, file=sys.stderr)
    elif result.failure:  # the bag could not be read back
        print(f"planetary-rig: error: {result.failure}", file=sys.stderr)
    print_summary(result)
    if result.lost:
        lost = sum(loss.lost for loss in result.lost)
        print(f"planetary-rig: error: the bag misses {lost} blocks {lost_what}", file=sys.stderr)
    return result.exit_code
