"""``planetary-rig up [CONFIG]``: the live ROS 2 graph with its live view and a summary."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from planetary_ros.cli.common import (
    add_foxglove_arguments,
    finite_float,
    foxglove_address,
    new_bag_path,
)
from planetary_ros.cli.simulate import (
    add_error_arguments,
    add_integrator_argument,
    add_profile_argument,
)
from planetary_ros.errors import InputError
from planetary_ros.gears.sensors import SensorConfig

NAME = "up"
HELP = "the live ROS 2 graph: rig simulator, spectrum analyser, recorder, live view"


def add_arguments(p: argparse.ArgumentParser) -> None:
    rate = SensorConfig.sample_rate_hz
    p.add_argument("config", nargs="?", default="rig", help="gear set (default: rig)")
    p.add_argument(
        "--duration", type=finite_float, default=20.0, help="seconds (20; 0: until Ctrl-C)"
    )
    p.add_argument("--record", metavar="BAG", help="record the run to this bag directory")
    p.add_argument(
        "--sample-rate", type=finite_float, default=rate, help=f"DAQ rate [Hz] ({rate:g})"
    )
    add_error_arguments(p)
    add_profile_argument(p)
    add_integrator_argument(p)
    p.add_argument("--seed", type=int, default=0, help="seed of noise and errors (0)")
    add_foxglove_arguments(p)


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.profile import load_profile
    from planetary_ros.gears.sensors import MAX_SAMPLE_RATE_HZ
    from planetary_ros.nodes.up import print_summary, run_up

    cfg = load_config(args.config)
    if args.profile:  # refused here, in one line, before any node starts
        load_profile(args.profile, cfg)
    if not 1 <= args.sample_rate <= MAX_SAMPLE_RATE_HZ:  # the node checks it too, in its log
        raise InputError(
            f"--sample-rate {args.sample_rate:g}: must be in [1, {MAX_SAMPLE_RATE_HZ:g}] Hz"
        )
    if args.duration < 0:
        raise InputError(f"--duration {args.duration}: must be >= 0 s (0: until Ctrl-C)")
    bag = new_bag_path(args.record) if args.record else None
    print(
        f"rig {cfg.name!r} live on ROS 2 (localhost, domain "
        f"{os.environ.get('ROS_DOMAIN_ID', '0')})"
        + (f" for {args.duration:g} s" if args.duration else " until Ctrl-C")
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
        args.config,
        args.duration,
        bag,
        sample_rate_hz=args.sample_rate,
        measured_like=args.measured_like,
        accuracy_grade=args.accuracy_grade or 0,
        seed=args.seed,
        foxglove=foxglove_address(args),
        profile=Path(args.profile) if args.profile else None,
        integrator=args.integrator,
    )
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
        print(
            f"planetary-rig: error: the bag misses {lost} blocks the rig published "
            "(DATA LOST above; the recorder's log says when)",
            file=sys.stderr,
        )
    return result.exit_code
