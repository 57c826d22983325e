"""What the commands share: the one-line argparse error, the exit status of bad input,
the config argument, a new bag path, and running a node in this process."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, NoReturn

from planetary_ros.errors import EXIT_USAGE, InputError

CONFIG_HELP = "bundled config (model1, model2, model3, rig) or a YAML path"


def finite_float(text: str) -> float:
    """An option's number, finite: NaN passes every range check (``--duration nan`` ran
    forever) and no duration, rate or size is infinite."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number")
    return value


class CliParser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line (argparse prints usage + error)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def add_window_argument(p: argparse.ArgumentParser, default_s: float | None = None) -> None:
    """``--window S``, the analysis window, defaulting to the analysis's own (or
    ``default_s``, a caller's own default)."""
    from planetary_ros.dsp.settings import DEFAULT

    default_s = DEFAULT.window_s if default_s is None else default_s
    p.add_argument(
        "--window",
        type=finite_float,
        default=default_s,
        help=f"analysis window [s] ({default_s:g})",
    )


def harmonics(text: str) -> int:
    """``--harmonics``'s type: a cap L >= 1 on the harmonics judged."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 1")
    return value


def add_harmonics_argument(p: argparse.ArgumentParser) -> None:
    """``--harmonics L``: judge harmonics 1..L of each mesh frequency at most (default:
    every harmonic whose lines lie in the analysed band)."""
    p.add_argument(
        "--harmonics",
        type=harmonics,
        default=0,
        metavar="L",
        help="judge harmonics 1..L of each mesh frequency at most (default: every harmonic "
        "whose lines lie under 0.4 of the sample rate)",
    )


def new_bag_path(path: str) -> Path:
    """A bag path that does not exist yet, its parent directories made.

    Raises:
        InputError: the path exists.
    """
    bag = Path(path)
    if bag.exists():
        raise InputError(f"{bag}: already exists; refusing to overwrite a bag")
    if not bag.parent.is_dir():
        try:
            bag.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{bag}: cannot make its folder ({exc.strerror or exc})") from exc
    return bag


def warn(warnings: list[str]) -> None:
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)


def run_node(name: str, params: dict[str, Any]) -> int:
    """Run one node in this process (play, record), its parameters as the supervisor
    passes them."""
    import importlib

    from planetary_ros.nodes.supervisor import NodeSpec

    module = importlib.import_module(f"planetary_ros.nodes.{name}")
    argv = NodeSpec(name, params).command()[3:]  # from --ros-args on
    return int(module.main(["planetary-rig", *argv]))


def add_foxglove_arguments(p: argparse.ArgumentParser) -> None:
    """``--foxglove [PORT]`` and ``--host``: the live bridge to Foxglove."""
    p.add_argument(
        "--foxglove",
        nargs="?",
        type=int,
        const=8765,
        metavar="PORT",
        help="serve the topics to Foxglove over a WebSocket (port 8765 if not given)",
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address the Foxglove bridge binds (127.0.0.1; another exposes the rig's data)",
    )


def foxglove_address(args: argparse.Namespace) -> tuple[str, int] | None:
    """(host, port) of the Foxglove bridge, or None without ``--foxglove``.

    Raises:
        InputError: a port out of range.
    """
    if args.foxglove is None:
        return None
    if not 0 < args.foxglove < 65536:
        raise InputError.at("--foxglove", args.foxglove, "a port must be in 1..65535")
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        warn([f"--host {args.host}: the Foxglove bridge is reachable from other machines"])
    return args.host, args.foxglove


def add_graph_arguments(p: argparse.ArgumentParser, source: str = "simulator") -> None:
    """Where the graph runs: ``--nodes`` (which of it on this host), what a split side
    waits for, and the network (docs/network.md). ``source``: what the source role is
    called in the help."""
    from planetary_ros.nodes.network import RANGES, TRANSPORTS
    from planetary_ros.nodes.side import PEER_TIMEOUT_S, ROLES

    g = p.add_argument_group("hosts and network (docs/network.md)")
    g.add_argument(
        "--nodes",
        default="all",
        metavar="ROLE,...",
        help=f"the nodes this host runs, of {', '.join(ROLES)} (all: every one; the "
        f"{source} on one host and analyser,recorder,view on another split the graph)",
    )
    g.add_argument(
        "--wait-for",
        default="analyser,recorder",
        metavar="ROLE,...",
        help="with --nodes simulator: the other host's nodes the stream waits for "
        "(analyser,recorder; none: stream at once)",
    )
    g.add_argument(
        "--peer-timeout",
        type=finite_float,
        default=PEER_TIMEOUT_S,
        metavar="S",
        help=f"longest wait for the other host's side, to appear or come back [s] "
        f"({PEER_TIMEOUT_S:g})",
    )
    g.add_argument(
        "--network",
        default="localhost",
        help=f"{' or '.join(RANGES)}: DDS stays on this machine (the default) or reaches "
        "the hosts of the local subnet",
    )
    g.add_argument(
        "--peer",
        action="append",
        default=[],
        metavar="HOST",
        help="another host to discover by unicast (repeatable; ROS_STATIC_PEERS)",
    )
    g.add_argument("--domain", type=int, help="ROS domain id (default: ROS_DOMAIN_ID, else 0)")
    g.add_argument(
        "--history",
        type=finite_float,
        metavar="S",
        help="seconds of blocks the source keeps for a reader that has not acknowledged "
        "them (20): the longest link cut recovered whole",
    )
    g.add_argument(
        "--transport",
        help=f"Fast DDS transport: {', '.join(TRANSPORTS)} (default: default on localhost, "
        "udp-mtu on a subnet)",
    )


def graph_side(args: argparse.Namespace):
    """The side and network of the graph the options name.

    Raises:
        InputError: a role, peer, domain or transport refused.
    """
    from planetary_ros.nodes.network import Network
    from planetary_ros.nodes.side import parse_side

    side = parse_side(
        args.nodes,
        record=bool(args.record),
        foxglove=args.foxglove is not None,
        wait_for=args.wait_for,
        peer_timeout_s=args.peer_timeout,
    )
    network = Network(args.network, tuple(args.peer), args.domain, args.transport)
    return side, network


def history_param(args: argparse.Namespace) -> dict[str, float]:
    """The source's ``history_s`` parameter of ``--history`` (none: the node's default).

    Raises:
        InputError: a history out of the node's range.
    """
    from planetary_ros.nodes.rig_outputs import HISTORY

    if args.history is None:
        return {}
    if not HISTORY.above < args.history <= HISTORY.at_most:
        raise InputError.at(
            "--history", args.history, f"must be in ({HISTORY.above:g}, {HISTORY.at_most:g}] s"
        )
    return {"history_s": float(args.history)}


def json_with_rows(data: dict[str, Any], rows: str) -> str:
    """``data`` as indented JSON, but each item of the list ``data[rows]`` on one line of
    its own: a whole run's per-window records are most of its JSON, and indenting them
    goes through json's pure-Python encoder (five times slower than its compact C one; a
    10-minute run's records took 1.5 s). The same value as ``json.dumps(data, indent=2)``
    for any reader."""
    import json

    items = data[rows]
    mark = f"\x00{rows}\x00"  # a string no record holds
    head = json.dumps({**data, rows: mark}, indent=2)
    body = ",\n".join("    " + json.dumps(item) for item in items)
    return head.replace(json.dumps(mark), f"[\n{body}\n  ]" if items else "[]", 1)
