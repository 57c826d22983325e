"""``planetary-rig monitor CONFIG --source ros|opendaq:CONNECTION --map MAP``: the live
graph of ``up`` on a real rig's data, a source node in the simulator's place
(docs/monitor.md)."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from planetary_ros.cli.common import (
    add_foxglove_arguments,
    add_graph_arguments,
    add_harmonics_argument,
    finite_float,
    foxglove_address,
    graph_side,
    history_param,
    new_bag_path,
)
from planetary_ros.cli.up import report
from planetary_ros.errors import InputError
from planetary_ros.nodes.supervisor import NodeSpec

NAME = "monitor"
HELP = "the live graph on a real rig's ROS topics or DAQ device: analyser, recorder, view"
#: The sources a rig's data can come from.
SOURCES = ("ros", "opendaq:CONNECTION")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help="the real rig's gear set: bundled name or YAML path")
    p.add_argument(
        "--source",
        required=True,
        help="where the data comes from: ros (the topics of the map's topics section) or "
        "opendaq:CONNECTION (an openDAQ device, e.g. opendaq:daq.nd://192.168.1.20, its "
        "channels named by the map's device section)",
    )
    p.add_argument(
        "--map",
        required=True,
        help="import map (YAML): which topic field or device channel is which rig channel",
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
    add_graph_arguments(p, source="source")


def _ros(m) -> tuple[float, NodeSpec, str, dict]:
    """The ROS source: the rate from the map's topics."""
    from planetary_ros.runs.topic_stream import stream_rate

    if not m.topics:
        raise InputError.of(f"{m.path}: topics", "missing: --source ros reads the map's topics")
    rate = stream_rate(m.topics, m.path)
    topics = ", ".join(t.topic for t in m.topics)
    spec = NodeSpec("ros_source", {})
    return rate, spec, topics, {"topics": topics}


def _opendaq(args: argparse.Namespace, m, connection: str) -> tuple[float, NodeSpec, str, dict]:
    """The openDAQ source: the device asked here, before any node starts, whether it answers
    and has the map's channels; the rate is its clock's."""
    from planetary_ros.runs.daq_device import DaqDevice

    if not m.device:
        raise InputError.of(
            f"{m.path}: device", "missing: --source opendaq reads the map's device section"
        )
    if not connection:
        raise InputError.at("--source", args.source, "expected opendaq:CONNECTION")
    device = DaqDevice(connection, m.device, m.path)
    try:
        rate = device.rate_hz
    finally:
        device.close()
    chans = ", ".join(str(c.source) for c in m.device)
    spec = NodeSpec("opendaq_source", {"connection": connection})
    return rate, spec, f"{connection} ({chans})", {"device": connection, "channels": chans}


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.nodes.up import run_up
    from planetary_ros.runs.import_map import load_map
    from planetary_ros.runs.request import RunRequest

    kind, _, connection = args.source.partition(":")
    if kind not in ("ros", "opendaq") or (kind == "ros" and args.source != "ros"):
        raise InputError.at("--source", args.source, f"expected one of {', '.join(SOURCES)}")
    if args.duration < 0:
        raise InputError.at("--duration", args.duration, "must be >= 0 s (0: until Ctrl-C)")
    # Everything that can be checked is, here, before any node starts.
    cfg = load_config(args.config)
    m = load_map(args.map)
    side, network = graph_side(args)
    if kind == "ros":
        rate, spec, what, record = _ros(m)
    elif side.source_here:
        rate, spec, what, record = _opendaq(args, m, connection)
    else:  # the device is the rig host's: its side asks it
        spec, what = NodeSpec("opendaq_source", {}), f"{connection} (on the rig's host)"
        rate, record = None, {"device": connection}
    request = RunRequest(
        cfg,
        duration_s=args.duration or None,
        sample_rate_hz=rate or RunRequest.sample_rate_hz,
        harmonics=args.harmonics,
    )
    bag = new_bag_path(args.record) if args.record else None
    source = NodeSpec(
        spec.name,
        spec.params
        | {
            # The file it was read from (a bundled name's too), for the node's own reading.
            "config": str(Path(cfg.source).resolve()),
            "map": str(Path(args.map).resolve()),
            "duration_s": float(args.duration),
            "harmonics": args.harmonics,
        }
        | history_param(args),
    )
    print(
        f"rig {cfg.name!r}: monitoring {what}"
        + (f" at {rate:.6g} Hz" if rate else "")
        + f" (ROS 2 {network.describe(os.environ)})"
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
        side=side,
        network=network,
        recorder_params={
            "source": json.dumps(
                {"source": args.source, "map": str(Path(args.map).resolve())}
                | record
                | ({"sample_rate_hz": f"{rate:.6f}"} if rate else {})
                | {"config": cfg.name}
            )
        },
    )
    return report(
        result,
        "of the rig's data (DATA LOST above; the source's log names the "
        + ("topic" if kind == "ros" else "device")
        + " and the time)",
    )
