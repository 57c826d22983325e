"""``planetary-rig record --out BAG [TOPIC ...]``: topics into a bag until Ctrl-C (the
``bag_recorder`` node, in this process)."""

from __future__ import annotations

import argparse

from planetary_ros.cli.common import finite_float, new_bag_path, run_node

NAME = "record"
HELP = "record topics to a bag until Ctrl-C"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    p.add_argument("topics", nargs="*", help="topics (default: the rig's and /diagnostics)")
    p.add_argument("--config", help="gear set to store in the bag")
    p.add_argument("--split-size-mb", type=finite_float, default=0.0, help="new file at this size")
    p.add_argument("--split-duration", type=finite_float, default=0.0, help="new file after S s")


def run(args: argparse.Namespace) -> int:
    bag = new_bag_path(args.out)
    params: dict = {"out": str(bag)}
    if args.topics:
        params["topics"] = args.topics
    if args.config:
        from planetary_ros.gears.config import load_config

        load_config(args.config)
        params["config"] = args.config
    if args.split_size_mb:
        params["split_size_mb"] = float(args.split_size_mb)
    if args.split_duration:
        params["split_duration_s"] = float(args.split_duration)
    return run_node("bag_recorder", params)
