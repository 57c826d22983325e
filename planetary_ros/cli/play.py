"""``planetary-rig play BAG``: a bag's messages back onto topics with their recorded timing
(the ``bag_player`` node, in this process; with ``--foxglove`` the ``foxglove_bridge`` node
beside it, as a child process, forwarding the bag's topics)."""

from __future__ import annotations

import argparse

from planetary_ros.cli.common import (
    add_foxglove_arguments,
    finite_float,
    foxglove_address,
    run_node,
)

NAME = "play"
HELP = "publish a bag's messages with their recorded timing"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", help="bag directory or .mcap file")
    p.add_argument("--rate", type=finite_float, default=1.0, help="speed factor (1)")
    p.add_argument("--loop", action="store_true", help="start over at the end")
    p.add_argument("--clock", action="store_true", help="publish /clock from the bag's times")
    p.add_argument("--start-offset", type=finite_float, default=0.0, help="skip the first seconds")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument("--remap", nargs="+", metavar="FROM:=TO", help="rename topics")
    p.add_argument(
        "--wait-for-subscribers",
        type=int,
        default=0,
        metavar="N",
        help="hold playback until every topic has N subscribers (at most 30 s)",
    )
    add_foxglove_arguments(p)


def run(args: argparse.Namespace) -> int:
    from planetary_ros.bag import BagReader

    reader = BagReader(args.bag)  # a bad path fails here, as one line
    foxglove = foxglove_address(args)
    params = {
        "bag": args.bag,
        "rate": float(args.rate),
        "loop": args.loop,
        "publish_clock": args.clock,
        "start_offset_s": float(args.start_offset),
        "wait_for_subscribers": args.wait_for_subscribers,
    }
    if args.topics:
        params["topics"] = args.topics
    if args.remap:
        params["remap"] = args.remap
    if foxglove is None:
        return run_node("bag_player", params)
    return _play_to_foxglove(params, foxglove, sorted(reader.topics), args)


def _play_to_foxglove(
    params: dict, foxglove: tuple[str, int], topics: list[str], args: argparse.Namespace
) -> int:
    """Play with the bridge beside the player: the bridge is one of the subscribers playback
    waits for, so a viewer sees the bag from its first message."""
    import sys
    import time
    from pathlib import Path

    from planetary_ros.nodes.supervisor import Graph, NodeSpec

    host, port = foxglove
    renamed = dict(r.split(":=", 1) for r in (args.remap or []) if ":=" in r)
    forwarded = [renamed.get(t, t) for t in (args.topics or topics)]
    if args.clock:
        forwarded.append("/clock")
    graph = Graph(Path("build/logs") / time.strftime("play-%Y%m%d-%H%M%S"))
    bridge = NodeSpec(
        "foxglove_bridge", {"host": host, "port": port, "topics": forwarded, "clock": args.clock}
    )
    graph.start(bridge)
    print(f"Foxglove: open ws://{host}:{port} in Foxglove (Foxglove WebSocket)", file=sys.stderr)
    params["wait_for_subscribers"] = max(1, int(params["wait_for_subscribers"]))
    try:
        return run_node("bag_player", params)
    finally:
        graph.stop()
