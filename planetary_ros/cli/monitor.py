"""``planetary-rig monitor CONFIG --source ros --map MAP``: the live graph of ``up`` on a
real rig's data, a source node in the simulator's place (docs/monitor.md)."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from planetary_ros.cli.common import (
    add_foxglove_arguments,
    add_harmonics_argument,
    finite_float,
    foxglove_address,
    new_bag_path,
)
from planetary_ros.cli.up import report
from planetary_ros.errors import InputError

NAME = "monitor"
HELP = "the live graph on a real rig's ROS topics: analyser, recorder, live view"
#: The sources a rig's data can come from.
SOURCES = ("ros",)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help="the real rig's gear set: bundled name or YAML path")
    p.add_argument(
        "--source",
        required=True,
        help="where the data comes from: ros (the topics of the map's topics section)",
    )
    p.add_argument(
        "--map", required=True, help="import map (YAML): which topic and field is which channel"
    )
    p.add_argument(
        "--duration",
        type=finite_float,
        default=0.0,
        help="seconds of data (0, the default: until Ctrl-C)",
    )
    p.add_argument("--record", metavar="BAG", help="record the run to this bag directory")
    add_harmonics_argument(p)
    add_foxglove_arguments(p)


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.nodes.supervisor import NodeSpec
    from planetary_ros.nodes.up import run_up
    from planetary_ros.runs.import_map import load_map
    from planetary_ros.runs.request import RunRequest
    from planetary_ros.runs.topic_stream import stream_rate

    if args.source not in SOURCES:
        raise InputError.at("--source", args.source, f"expected one of {', '.join(SOURCES)}")
    if args.duration < 0:
        raise InputError.at("--duration", args.duration, "must be >= 0 s (0: until Ctrl-C)")
    # Everything that can be checked is, here, before any node starts.
    cfg = load_config(args.config)
    m = load_map(args.map)
    if not m.topics:
        raise InputError.of(f"{m.path}: topics", "missing: --source ros reads the map's topics")
    rate = stream_rate(m.topics, m.path)
    request = RunRequest(
        cfg, duration_s=args.duration or None, sample_rate_hz=rate, harmonics=args.harmonics
    )
    bag = new_bag_path(args.record) if args.record else None
    source = NodeSpec(
        "ros_source",
        {
            "config": str(Path(args.config).resolve())
            if Path(args.config).exists()
            else args.config,
            "map": str(Path(args.map).resolve()),
            "duration_s": float(args.duration),
            "harmonics": args.harmonics,
        },
    )
    topics = ", ".join(t.topic for t in m.topics)
    print(
        f"rig {cfg.name!r}: monitoring {topics} at {rate:g} Hz (ROS 2 domain "
        f"{os.environ.get('ROS_DOMAIN_ID', '0')})"
        + (f" for {args.duration:g} s" if args.duration else " until Ctrl-C")
        + (f", recording to {bag}" if bag else ""),
        flush=True,
    )
    # A tacho of the input shaft order-tracks every window; without one, each is read at
    # the config's speed, as `analyse` reads an imported file without edges.
    tracked = any(t.shaft == "input" for t in m.tachos)
    result = run_up(
        request,
        bag,
        foxglove=foxglove_address(args),
        source=source,
        analyser_params={"encoders": tracked},
        # The bag says where its data came from.
        recorder_params={
            "source": json.dumps(
                {
                    "source": args.source,
                    "map": str(Path(args.map).resolve()),
                    "topics": topics,
                    "config": cfg.name,
                }
            )
        },
    )
    return report(
        result, "of the rig's data (DATA LOST above; the source's log names the topic and the time)"
    )
